"""Linear blocks of Xcos's palette that blocksim's continuous section lacks: a dummy
continuous state and a state space whose state jumps at events."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError
from blocksim.blocks.continuous import StateSpace


class DummyState(Block):
    """A continuous state that nothing reads.

    Equation: x' = sin(t), x(0) = 0. No inputs or outputs: it only gives the diagram a
    continuous state, so that a solver paces the run (a diagram without one is stepped by
    events alone, and its zero crossings are looked for at those steps).
    Xcos: CLINDUMMY_f (the same derivative, cdummy.c).
    """

    type_name = "dummy_state"
    category = "continuous"
    xcos = "CLINDUMMY_f"

    def initial_continuous_state(self, p):
        return np.zeros(1)

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = math.sin(t)


class StateSpaceJump(StateSpace):
    """Continuous state space whose state jumps to an input at events.

    Equation: x' = A x + B u, y = C x + D u; at an activation of ``jump``, x = x_new (the
    second input), seen by the blocks evaluated after the event.
    Inputs: u, x_new (the state's size). Outputs: y.
    Parameters: A, B, C, D, x0 (as ``state_space``).
    Events: event input ``jump``.
    Xcos: TCLSS / TCLSS_f (tcslti4.c: x = u2 at its event).
    """

    type_name = "state_space_jump"
    category = "continuous"
    xcos = "TCLSS"

    def setup(self, p):
        super().setup(p)
        self.add_input("x_new", size=self.n)
        self.add_event_input("jump")

    @staticmethod
    def update(t, x, z, u, p, fired):
        for i in range(x.size):
            x[i] = u.x_new[i]


class StateSpaceFree(Block):
    """Continuous linear system without an input.

    Equation: x' = A x, y = C x, x(start) = x0.
    Outputs: y (the rows of C). Parameters: A (n x n), C (p x n), x0.
    Xcos: CLSS / CLSS_f with an empty B (no input port).
    """

    type_name = "state_space_free"
    category = "continuous"
    xcos = "CLSS"
    parameters = (
        Param("A", "matrix", doc="state matrix (n x n)"),
        Param("C", "matrix", doc="output matrix (p x n)"),
        Param("x0", "vector", 0.0, "initial state"),
    )

    def setup(self, p):
        A, C = np.asarray(p.A, dtype=float), np.asarray(p.C, dtype=float)
        if A.ndim != 2 or A.shape[0] != A.shape[1] or A.size == 0:
            raise ParameterError("A", f"A must be a square matrix, got shape {A.shape}")
        if C.shape[1] != A.shape[0]:
            raise ParameterError("C", f"C must have {A.shape[0]} columns, got {C.shape}")
        if np.size(p.x0) not in (1, A.shape[0]):
            raise ParameterError("x0", f"x0 must have {A.shape[0]} entries or 1")
        self.n = A.shape[0]
        self.add_output("y", size=C.shape[0], depends_on=())

    def initial_continuous_state(self, p):
        return np.broadcast_to(np.asarray(p.x0, dtype=float), (self.n,)).copy()

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for r in range(y.y.size):
            acc = 0.0
            for k in range(x.size):
                acc += p.C[r, k] * x[k]
            y.y[r] = acc

    @staticmethod
    def state_outputs(t, x, z, p, y):
        for r in range(y.y.size):
            acc = 0.0
            for k in range(x.size):
                acc += p.C[r, k] * x[k]
            y.y[r] = acc

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        for i in range(x.size):
            acc = 0.0
            for k in range(x.size):
                acc += p.A[i, k] * x[k]
            dx[i] = acc

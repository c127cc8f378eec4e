"""Discrete: clock, one-shot event, sample-and-hold, unit delay, square wave, discrete state
space."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.blocks.continuous import StateSpace


class Clock(Block):
    """Periodic event source.

    Equation: fires its event output at t_k = offset + k * period, k = 0, 1, 2, ... computed
    from the integer k (no drift, however many ticks). An event at exactly the final time is
    not executed (as in Xcos).
    Inputs/outputs: none; event output ``out``.
    Parameters: period > 0 [s], offset [s] (the first tick; Xcos calls it "init time"),
    sample_clock (an imported Xcos SampleCLK: under ``solver.semantics: xcos`` its ticks are
    offset + (k n) / d, n / d the period as a decimal fraction, as Xcos computes them, and
    all sample clocks fire as one source; ignored under exact semantics).
    Xcos: CLOCK_c / SampleCLK. Xcos's CLOCK_c defaults to period 0.1, init time 0.1; blocksim
    defaults to offset 0 (the first tick at the start), as SampleCLK does.
    """

    type_name = "clock"
    category = "discrete"
    xcos = "CLOCK_c"
    parameters = (
        Param("period", "float", doc="time between ticks", min=0, strict=True, unit="s"),
        Param("offset", "float", 0.0, "time of the first tick", unit="s"),
        Param("sample_clock", "bool", False, "an Xcos SampleCLK: under solver.semantics: "
              "xcos its ticks are rounded as Xcos computes them (docs/semantics.md)"),
    )

    def setup(self, p):
        self.add_event_output("out")

    def schedule(self, p):
        return [(0, p.period, p.offset)]

    # nothing to compute: the engine reads schedule() when compiling


class Event(Block):
    """One event, at a given time (a one-shot event source).

    Equation: fires its event output once, at t = ``time`` (not at all if ``time`` is before
    the start, or at or after the final time: an event at exactly the final time is not
    executed, as for a clock).
    Inputs/outputs: none; event output ``out``.
    Parameters: time [s].
    Xcos: EVTGEN_f (same; its parameter is "event time", default 0).
    """

    type_name = "event"
    category = "discrete"
    xcos = "EVTGEN_f"
    parameters = (Param("time", "float", 0.0, "time of the event", unit="s"),)

    def setup(self, p):
        self.add_event_output("out")

    def schedule(self, p):
        return [(0, np.inf, p.time)]


class SampleHold(Block):
    """Sample-and-hold (zero-order hold).

    Equation: at each activation y = u(t_k) (the input at that instant, after everything
    upstream of it has been computed for t_k); between activations y holds.
    Inputs: u (inherited size). Outputs: y (same size), direct feedthrough at the event.
    Parameters: initial (the output before the first activation, default 0).
    Events: event input ``in`` (required).
    Xcos: SAMPHOLD_m (same; Xcos's output before the first event is 0).
    """

    type_name = "samphold"
    category = "discrete"
    xcos = "SAMPHOLD_m"
    parameters = (Param("initial", "vector", 0.0, "output before the first activation"),)

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u")
        self.add_event_input("in")

    def initial_outputs(self, p):
        return [np.broadcast_to(p.initial, (self.sizes["y"],))]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = u.u[i]


class UnitDelay(Block):
    """Unit delay (one sample of memory).

    Equation: at activation k: y_k = z (the value stored at activation k-1), then z = u_k.
    Before the first activation y = initial.
    Inputs: u. Outputs: y (same size), *not* direct feedthrough (it breaks algebraic loops).
    Parameters: initial. Events: event input ``in``.
    Xcos: DOLLAR_m (same order: output, then update).
    """

    type_name = "unit_delay"
    category = "discrete"
    xcos = "DOLLAR_m"
    parameters = (Param("initial", "vector", 0.0, "initial state"),)

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u", depends_on=())
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.broadcast_to(p.initial, (self.sizes["u"],)).astype(float)

    def initial_outputs(self, p):
        return [self.initial_discrete_state(p)]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = z[i]

    @staticmethod
    def update(t, x, z, u, p, fired):
        for i in range(z.size):
            z[i] = u.u[i]


class SquareWave(Block):
    """Square wave driven by events: the output flips sign at each activation.

    Equation: z_0 = amplitude; at activation k: y_k = z_k, then z_(k+1) = -z_k. Between
    activations y holds; before the first one y = amplitude. So y = A up to the second
    activation, -A up to the third, and so on.
    Inputs: none. Outputs: y (size of ``amplitude``). Parameters: amplitude.
    Events: event input ``in``.
    Xcos: GENSQR_f (the same order: output, then update; its output before the first
    activation is the amplitude too).
    """

    type_name = "square_wave"
    category = "discrete"
    xcos = "GENSQR_f"
    parameters = (Param("amplitude", "vector", 1.0, "the value of the first half-wave"),)

    def setup(self, p):
        self.add_output("y", size=np.size(p.amplitude), depends_on=())
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.atleast_1d(np.asarray(p.amplitude, dtype=float)).copy()

    def initial_outputs(self, p):
        return [self.initial_discrete_state(p)]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = z[i]

    @staticmethod
    def update(t, x, z, u, p, fired):
        for i in range(z.size):
            z[i] = -z[i]


class DiscreteStateSpace(Block):
    """Discrete linear system in state-space form, updated at its activations.

    Equation: at activation k: y_k = C x_k + D u_k, then x_(k+1) = A x_k + B u_k;
    x_0 = x0. Between activations y holds; before the first one it is C x0.
    Inputs: u (size m, the columns of B). Outputs: y (size p, the rows of C); direct
    feedthrough only if D has a nonzero entry.
    Parameters: A (n x n), B (n x m), C (p x n), D (p x m, or 0), x0 (a number or n numbers).
    Events: event input ``in`` (required).
    Xcos: DLSS (same parameters, same order: output, then update) and DLR (a transfer function
    in z, which Xcos realises as this state space: the import takes its A, B, C, D). Before
    the first activation Xcos outputs C x0 + D u(start) (it evaluates the block at its
    initialisation); blocksim C x0, the same when D = 0.
    """

    type_name = "discrete_state_space"
    category = "discrete"
    xcos = "DLSS"
    parameters = StateSpace.parameters
    feedthrough_rules = StateSpace.feedthrough_rules

    def setup(self, p):
        StateSpace._setup_ports(self, p)
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.broadcast_to(np.asarray(p.x0, dtype=float), (self.n,)).copy()

    def initial_outputs(self, p):
        C = StateSpace._matrices(p)[2]
        return [C @ self.initial_discrete_state(p)]

    def derived(self, p):
        A, B, C, D = StateSpace._matrices(p)
        return {"A": A, "B": B, "C": C, "D": D, "feedthrough": self.feedthrough}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        n = z.size
        m = u.u.size
        for r in range(y.y.size):
            acc = 0.0
            for k in range(n):
                acc += p.C[r, k] * z[k]
            if p.feedthrough:
                for k in range(m):
                    acc += p.D[r, k] * u.u[k]
            y.y[r] = acc

    @staticmethod
    def update(t, x, z, u, p, fired):
        n = z.size
        m = u.u.size
        new = np.empty(n)
        for r in range(n):
            acc = 0.0
            for k in range(n):
                acc += p.A[r, k] * z[k]
            for k in range(m):
                acc += p.B[r, k] * u.u[k]
            new[r] = acc
        for r in range(n):
            z[r] = new[r]

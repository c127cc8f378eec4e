"""Signal routing: select an input by the event that fired, a relay between inputs, a
multiport switch (Xcos's Signal Routing palette)."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError


class SelectByEvent(Block):
    """Select an input by the event input that fired.

    Equation: at each activation, y = u<k>, k the highest-numbered event input that fired
    in this event; between activations y holds.
    Inputs: u1 ... u<n> (one size). Outputs: y (that size).
    Parameters: n (inputs and event inputs, >= 1), initial (the output before the first
    activation).
    Events: event inputs ``in1`` ... ``in<n>`` (any may be left unconnected).
    Xcos: SELECT_m / SELECT_f (the same rule: the highest bit of the fired events). Xcos
    also evaluates them at its initialisation with the "initial connected input", so that
    their output starts as that input's value; blocksim starts from ``initial``.
    """

    type_name = "select_by_event"
    category = "routing"
    xcos = "SELECT_m"
    parameters = (
        Param("n", "int", 2, "number of inputs and event inputs", min=1, max=62),
        Param("initial", "vector", 0.0, "output before the first activation"),
    )
    outputs_take_fired = True

    def setup(self, p):
        for k in range(p.n):
            self.add_input(f"u{k + 1}")
            self.add_event_input(f"in{k + 1}")
        self.event_inputs_optional = True
        self.add_output("y", size="u1")

    def initial_outputs(self, p):
        return [np.broadcast_to(p.initial, (self.sizes["y"],))]

    @staticmethod
    def outputs(t, x, z, u, p, y, fired):
        k = -1
        for i in range(len(fired)):
            if fired[i]:
                k = i
        if k >= 0:
            src = u[k]
            for i in range(y.y.size):
                y.y[i] = src[i]


class Relay(Block):
    """Relay: passes the input of the last event input that fired, continuously.

    Equation: y(t) = u<k>(t), k the highest-numbered event input that fired at the last
    event of the block (``initial`` before the first); y follows that input between events.
    Inputs: u1 ... u<n> (one size). Outputs: y (that size).
    Parameters: n (>= 1), initial (the input connected at the start, 1 .. n).
    Events: event inputs ``in1`` ... ``in<n>`` (any may be left unconnected).
    Xcos: RELAY_f (its "initial connected input").
    """

    type_name = "relay"
    category = "routing"
    xcos = "RELAY_f"
    parameters = (
        Param("n", "int", 2, "number of inputs and event inputs", min=1, max=62),
        Param("initial", "int", 1, "input connected at the start (1 .. n)", min=1),
    )
    outputs_take_fired = True

    def setup(self, p):
        if p.initial > p.n:
            raise ParameterError("initial", f"must be at most n = {p.n}, got {p.initial}")
        for k in range(p.n):
            self.add_input(f"u{k + 1}")
            self.add_event_input(f"in{k + 1}")
        self.event_inputs_optional = True
        self.add_output("y", size="u1")
        self.time_dependent = True        # follows its input between events (Xcos dep_t)

    def initial_discrete_state(self, p):
        return np.array([float(p.initial - 1)])

    @staticmethod
    def outputs(t, x, z, u, p, y, fired):
        k = int(z[0])
        for i in range(len(fired)):
            if fired[i]:
                k = i
        src = u[k]
        for i in range(y.y.size):
            y.y[i] = src[i]

    @staticmethod
    def update(t, x, z, u, p, fired):
        for i in range(len(fired)):
            if fired[i]:
                z[0] = float(i)


class MultiportSwitch(Block):
    """Multiport switch: passes the data input chosen by the control input.

    Equation: j = rule(c) (``int``: toward zero, ``round``: half away from zero, ``ceil``,
    ``floor``), then j = j + 1 - base, clamped to 1 .. n; y = u<j>.
    Inputs: c (size 1, the control), u1 ... u<n> (one size). Outputs: y (that size).
    Parameters: n (data inputs, >= 1), base (0: c = 0 selects u1; 1: c = 1 does), rule.
    Xcos: M_SWITCH (the same C arithmetic, mswitch.c).
    """

    type_name = "multiport_switch"
    category = "routing"
    xcos = "M_SWITCH"
    parameters = (
        Param("n", "int", 2, "number of data inputs", min=1),
        Param("base", "int", 1, "the control value that selects u1 (0 or 1)", min=0, max=1),
        Param("rule", "choice", "round", "how the control becomes an index",
              choices=("int", "round", "ceil", "floor")),
    )

    def setup(self, p):
        self.add_input("c", size=1)
        for k in range(p.n):
            self.add_input(f"u{k + 1}")
        self.add_output("y", size="u1")
        self._rule = ("int", "round", "ceil", "floor").index(p.rule)

    def check_sizes(self):
        sizes = {self.sizes[f"u{k + 1}"] for k in range(len(self.inputs) - 1)}
        if len(sizes) > 1:
            return f"the data inputs must have one size, got {sorted(sizes)}"
        return None

    def derived(self, p):
        return {"how": self._rule}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        c = u.c[0]
        if p.how == 0:
            j = math.floor(c) if c > 0 else math.ceil(c)
        elif p.how == 1:
            j = math.floor(c + 0.5) if c > 0 else math.ceil(c - 0.5)
        elif p.how == 2:
            j = math.ceil(c)
        else:
            j = math.floor(c)
        j = int(j) + 1 - p.base
        j = min(max(j, 1), p.n)
        src = u[j]
        for i in range(y.y.size):
            y.y[i] = src[i]

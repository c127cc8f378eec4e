"""Discrete: clock, one-shot event, sample-and-hold, unit delay."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param


class Clock(Block):
    """Periodic event source.

    Equation: fires its event output at t_k = offset + k * period, k = 0, 1, 2, ... computed
    from the integer k (no drift, however many ticks). An event at exactly the final time is
    not executed (as in Xcos).
    Inputs/outputs: none; event output ``out``.
    Parameters: period > 0 [s], offset [s] (the first tick; Xcos calls it "init time").
    Xcos: CLOCK_c / SampleCLK. Xcos's CLOCK_c defaults to period 0.1, init time 0.1; blocksim
    defaults to offset 0 (the first tick at the start), as SampleCLK does.
    """

    type_name = "clock"
    category = "discrete"
    xcos = "CLOCK_c"
    parameters = (
        Param("period", "float", doc="time between ticks", min=0, strict=True, unit="s"),
        Param("offset", "float", 0.0, "time of the first tick", unit="s"),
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


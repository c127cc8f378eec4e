"""Delays: continuous time delay and variable delay (histories kept by the engine)."""
from __future__ import annotations

import numpy as np

from engine.block import Block, Param


class TimeDelay(Block):
    """Continuous time delay.

    Equation: y(t) = u(t - delay) for t >= start + delay; y(t) = initial before.
    At t = start + delay the output is u(start) (the value after the events at the start).
    At the instant a delayed jump arrives the output is the value after the jump.
    Inputs: u. Outputs: y (same size), not direct feedthrough (breaks algebraic loops).
    Parameters: delay > 0 [s], initial (output while t < start + delay).
    History: kept by the engine (docs/semantics.md): exact for piecewise-constant inputs
    (from sample-holds), cubic within each solver step for continuous inputs; steps are capped
    at ``delay`` for continuous inputs so that every read falls inside the stored past.
    Old entries are dropped only when no read can reach them; nothing is lost silently.
    Xcos: TIME_DELAY (delay, initial input, buffer size). Xcos interpolates linearly in a
    fixed-size buffer and warns when it overflows; blocksim's history grows as needed, so there
    is no buffer-size parameter.
    """

    type_name = "time_delay"
    category = "delay"
    xcos = "TIME_DELAY"
    parameters = (
        Param("delay", "float", doc="the delay", min=0, strict=True, unit="s"),
        Param("initial", "vector", 0.0, "output before the delayed signal starts"),
    )

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u", depends_on=())
        self.time_dependent = True
        self.history_inputs = ["u"]
        self.max_history = p.delay
        self.min_history = p.delay

    def outputs(self, t, x, z, u, p, hist):
        v = hist[0].at(t - p.delay)
        if v is None:
            return (np.broadcast_to(p.initial, (self.sizes["y"],)),)
        return (v,)

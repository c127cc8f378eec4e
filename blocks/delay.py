"""Delays: continuous time delay and variable delay (histories kept by the engine)."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.block.helpers import history_at, history_is_piecewise, history_span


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

    def derived(self, p):
        return {"initial": np.array(fit(p.initial, self.sizes["y"]))}

    @staticmethod
    def outputs(t, x, z, u, p, y, H, lines):
        if not history_at(H, lines[0], t - p.delay, y.y):
            for j in range(y.y.size):
                y.y[j] = p.initial[j]


class VariableDelay(Block):
    """Variable time delay.

    Equation: y(t) = u(t - d(t)) with d = clip(delay input, 0, max_delay); y = initial while
    t - d is before the start of the run.
    When t - d falls at or after the end of the recorded past (inside the solver step being
    taken, e.g. d = 0 or d shorter than the step), the output is the current input u(t): so
    the block is direct feedthrough in both inputs. Before anything is recorded (at the start,
    and inside the first solver step) the output is ``initial`` for d > 0 and u(t) for d = 0.
    Inputs: u (any size), delay (size 1, the delay d(t) [s]). Outputs: y (size of u), direct
    feedthrough.
    Parameters: max_delay > 0 [s] (the delay is clamped to it; it bounds the history kept),
    initial (output before the delayed signal starts).
    History: kept by the engine, as for ``time_delay``; unlike it, solver steps are *not* capped
    at the delay (it may be 0), so with a delay shorter than the solver's step the output is
    u(t) rather than u(t - d) inside that step: set ``max_step`` below the smallest delay when
    that matters.
    Events: none.
    Xcos: VARIABLE_DELAY (inputs [u; delay], max delay, initial input, buffer size). Xcos
    interpolates linearly in a fixed-size buffer; blocksim's history grows as needed (no buffer
    size parameter).
    """

    type_name = "variable_delay"
    category = "delay"
    xcos = "VARIABLE_DELAY"
    parameters = (
        Param("max_delay", "float", doc="the largest delay", min=0, strict=True, unit="s"),
        Param("initial", "vector", 0.0, "output before the delayed signal starts"),
    )

    def setup(self, p):
        self.add_input("u")
        self.add_input("delay", size=1)
        self.add_output("y", size="u")
        self.time_dependent = True
        self.history_inputs = ["u"]
        self.max_history = p.max_delay

    #: under ``solver.semantics: xcos`` the delay input's history is kept too: Xcos's
    #: VARIABLE_DELAY has no direct feedthrough, so at an event it reads the delay input as it
    #: was before the event (docs/semantics.md, "Differences from Xcos")
    xcos_history_inputs = ("delay",)

    def derived(self, p):
        return {"initial": np.array(fit(p.initial, self.sizes["y"])),
                "delay_before_event": 1.0 if "delay" in self.history_inputs else 0.0}

    @staticmethod
    def outputs(t, x, z, u, p, y, H, lines):
        # d = min(max(delay, 0.0), max_delay) as Python's builtins evaluate it (NaN stays NaN)
        d = u.delay[0]
        if p.delay_before_event > 0.0:
            # Xcos: the delay input before this instant's event (its history holds the values
            # after each event, and this event's is stored after its outputs)
            k = len(lines) - 1
            dv = np.empty(1)
            dv[0] = d
            if history_is_piecewise(H, lines[k]) and history_at(H, lines[k], t, dv):
                d = dv[0]
        if 0.0 > d:
            d = 0.0
        if p.max_delay < d:
            d = p.max_delay
        tq = t - d
        first, last = history_span(H, lines[0])
        if first > last:
            # nothing recorded yet: the start of the run (or inside its first solver step)
            if d > 0:
                for j in range(y.y.size):
                    y.y[j] = p.initial[j]
            else:
                for j in range(y.y.size):
                    y.y[j] = u.u[j]
            return
        if tq >= last:
            for j in range(y.y.size):
                y.y[j] = u.u[j]
            return
        if not history_at(H, lines[0], tq, y.y):
            for j in range(y.y.size):
                y.y[j] = p.initial[j]

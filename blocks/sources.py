"""Sources: constant, time, step, ramp, pulse, sine, and a signal given by an expression of t."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Functions, Param, fit
from blocksim.engine.errors import ExpressionError, ParameterError
from blocksim.engine.diagram.expr import (KernelName, compile_expression, context_kernel_names,
                                          expression_functions, translate_expression)

#: a time within this many periods of a jump of a pulse counts as the jump
_PULSE_TOL = 1e-9


class Constant(Block):
    """Constant value.

    Equation: y = value (a number or a vector).
    Inputs: none. Outputs: y (size of ``value``).
    Parameters: value.
    Events: none; computed once at the start (rate "constant").
    Xcos: CONST_m (same).
    """

    type_name = "constant"
    category = "sources"
    xcos = "CONST_m"
    parameters = (Param("value", "vector", 1.0, "the constant (number or list)"),)

    def setup(self, p):
        self.add_output("y", size=int(np.size(p.value)))

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = p.value[i]


class Time(Block):
    """Simulation time.

    Equation: y = t. Inputs: none. Outputs: y (1). Xcos: TIME_f.
    """

    type_name = "time"
    category = "sources"
    xcos = "TIME_f"

    def setup(self, p):
        self.add_output("y", size=1)
        self.time_dependent = True

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = t


class Step(Block):
    """Step.

    Equation: y = before for t < time, y = after for t >= time (right-continuous: at
    t = time the output is ``after``).
    Outputs: y (size of ``after``). Parameters: time, before, after.
    Events: an event at ``time``; the output is computed at the start and at that event and
    held in between (``holds_output``), so the solver never sees the jump inside a step, not
    even at a stage evaluated at the event time (Xcos's STEP_FUNCTION is an event-driven
    superblock too).
    Xcos: STEP_FUNCTION / STEP.
    """

    type_name = "step"
    category = "sources"
    xcos = "STEP_FUNCTION"
    parameters = (
        Param("time", "float", 1.0, "step time [s]"),
        Param("before", "vector", 0.0, "value before the step"),
        Param("after", "vector", 1.0, "value from the step time on"),
    )

    def setup(self, p):
        n = max(np.size(p.before), np.size(p.after))
        if np.size(p.before) not in (1, n) or np.size(p.after) not in (1, n):
            raise ParameterError("after", "before and after must have the same size")
        self.add_output("y", size=n)
        self.add_event_output("jump")
        self.holds_output = True

    def schedule(self, p):
        return [(0, np.inf, p.time)]

    def derived(self, p):
        n = self.sizes["y"]
        return {"before": fit(p.before, n), "after": fit(p.after, n)}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if t >= p.time:
            for i in range(y.y.size):
                y.y[i] = p.after[i]
        else:
            for i in range(y.y.size):
                y.y[i] = p.before[i]


class Sine(Block):
    """Sine wave.

    Equation: y = amplitude * sin(frequency * t + phase) + bias (frequency in rad/s).
    Outputs: y (size of the broadcast parameters).
    Parameters: amplitude, frequency [rad/s], phase [rad], bias.
    Xcos: GENSIN_f (M sin(F t + P); blocksim adds ``bias``).
    """

    type_name = "sine"
    category = "sources"
    xcos = "GENSIN_f"
    parameters = (
        Param("amplitude", "vector", 1.0, "amplitude"),
        Param("frequency", "vector", 1.0, "angular frequency", unit="rad/s"),
        Param("phase", "vector", 0.0, "phase", unit="rad"),
        Param("bias", "vector", 0.0, "offset added to the sine"),
    )

    def setup(self, p):
        try:
            n = np.broadcast_shapes(*(np.shape(v) for v in p))
        except ValueError:
            raise ParameterError(None, "amplitude, frequency, phase and bias must have "
                                       "compatible sizes") from None
        self.add_output("y", size=int(np.prod(n)) if n else 1)
        self.time_dependent = True
        self.pure_time = True

    def derived(self, p):
        n = self.sizes["y"]
        return {k: fit(getattr(p, k), n) for k in ("amplitude", "frequency", "phase", "bias")}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = p.amplitude[i] * math.sin(p.frequency[i] * t + p.phase[i]) + p.bias[i]


class Signal(Block):
    """A signal given by an expression of t (and of the diagram's context).

    Equation: y = expr(t), e.g. ``10*sin(0.3*t)``; the context names are available.
    Arithmetic as numpy's: out of a function's domain the value is nan or inf (``1/t`` at
    t = 0 is inf), never an error.
    Outputs: y (size 1, or the size of a ``[a, b]`` vector expression).
    Parameters: expr (text), size (output size, default 1).
    Xcos: GENERIC / Scilab-expression sources (blocksim parses, never evaluates text).
    """

    type_name = "signal"
    category = "sources"
    parameters = (
        Param("expr", "expr", doc="expression in t, e.g. 10*sin(0.3*t)"),
        Param("size", "int", 1, "output size", min=1),
    )

    def setup(self, p):
        try:
            self.expr = compile_expression(p.expr, set(self.context) | {"t"})
        except ExpressionError as exc:
            raise ParameterError("expr", str(exc)) from None
        self.add_output("y", size=p.size)
        self.time_dependent = True
        self.pure_time = True          # (the expression language has no randomness)
        # context lists become arrays: ``k * 2`` must not repeat a Python list
        self.env = {k: _as_value(self.context[k]) for k in self.expr.names if k != "t"}
        self._gen = None

    def check_sizes(self):
        try:
            with np.errstate(all="ignore"):
                # t as a numpy float: arithmetic as the compute function's (1/t is inf at 0)
                n = np.size(self.expr.evaluate({**self.env, "t": np.float64(0.0)}))
        except (ExpressionError, ValueError, TypeError, ArithmeticError) as exc:
            return f"cannot evaluate the expression at t = 0: {exc}"
        if n not in (1, self.sizes["y"]):
            return (f"the expression gives {n} values, the output has size {self.sizes['y']} "
                    "(set the parameter 'size')")
        if self._generated()[0] is None:
            return ("the expression cannot be compiled (a context value it uses is not a "
                    "number or a flat list of numbers, or it combines vectors of different "
                    "sizes)")
        return None

    # the expression translated to source (the one implementation of both runs); context
    # values are data in ``p.ctx``, never literals of the source
    def _generated(self) -> tuple[Functions | None, np.ndarray]:
        if self._gen is None:
            fns, vals = None, np.zeros(0)
            ctx = context_kernel_names(self.env, "ctx")
            if ctx is not None:
                names, vals = ctx
                names["t"] = KernelName("t", 0)
                tr = translate_expression(self.expr, names)
                if tr is not None:
                    fns = expression_functions(tr, self.params.size, ("y.y[{i}] = _v",),
                                               "signal", False)
            self._gen = (fns, vals)
        return self._gen

    def derived(self, p):
        return {"ctx": self._generated()[1]}

    def functions(self):
        fns = self._generated()[0]
        if fns is None:
            raise ParameterError("expr", self.check_sizes() or "cannot be compiled")
        return fns


def _as_value(v):
    """A context value as the expression language wants it (lists become arrays)."""
    if isinstance(v, (list, tuple)):
        return np.asarray(v, dtype=float)
    return v


class Ramp(Block):
    """Ramp.

    Equation: y = initial for t < start; y = initial + slope * (t - start) for t >= start
    (continuous; its slope jumps at ``start``).
    Outputs: y (size of the broadcast parameters). Parameters: slope, start [s], initial.
    Events: the engine schedules an event at ``start`` (event output ``kink``) so the solver
    does not step over the change of slope.
    Xcos: RAMP (slope, start time, initial value; Xcos locates the start time with a zero
    crossing instead of an event).
    """

    type_name = "ramp"
    category = "sources"
    xcos = "RAMP"
    parameters = (
        Param("slope", "vector", 1.0, "slope from the start time on", unit="1/s"),
        Param("start", "float", 0.0, "start time of the ramp", unit="s"),
        Param("initial", "vector", 0.0, "value before the start time"),
    )

    def setup(self, p):
        n = max(np.size(p.slope), np.size(p.initial))
        if np.size(p.slope) not in (1, n) or np.size(p.initial) not in (1, n):
            raise ParameterError("slope", "slope and initial must have the same size (or 1)")
        self.add_output("y", size=n)
        self.add_event_output("kink")
        self.time_dependent = True

    def schedule(self, p):
        return [(0, np.inf, p.start)]

    def derived(self, p):
        n = self.sizes["y"]
        return {"slope": fit(p.slope, n), "initial": fit(p.initial, n)}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if t >= p.start:
            for i in range(y.y.size):
                y.y[i] = p.initial[i] + p.slope[i] * (t - p.start)
        else:
            for i in range(y.y.size):
                y.y[i] = p.initial[i]


class Pulse(Block):
    """Periodic rectangular pulse.

    Equation: y = amplitude for delay + k T <= t < delay + (k + width) T (k = 0, 1, ...,
    T = period), y = 0 otherwise (also before ``delay``). Right-continuous: at a rising time the
    output is already ``amplitude``, at a falling time already 0. Times within 1e-9 periods of
    a jump count as the jump (so that the event times ``delay + k T``, rounded, fall on the
    right side).
    Outputs: y (size of ``amplitude``).
    Parameters: amplitude, period > 0 [s], width (fraction of the period, 0 < width < 1),
    delay >= 0 [s] (time of the first rise).
    Events: two event outputs, ``rise`` (at delay + k T) and ``fall`` (at delay + (k + width)
    T): the engine fires them so the solver never steps over a jump; they can also activate
    other blocks (a sample-hold on ``rise``). The output is computed at the start and at these
    events only and held in between (``holds_output``), so an integrated pulse is exact to
    rounding: no solver stage sees the jump early.
    Xcos: PULSE_SC (amplitude, period, pulse width in % of the period, phase delay; blocksim
    takes the width as a fraction, and, like Xcos, outputs 0 before the phase delay).
    """

    type_name = "pulse"
    category = "sources"
    xcos = "PULSE_SC"
    parameters = (
        Param("amplitude", "vector", 1.0, "value during the pulse"),
        Param("period", "float", 1.0, "period", min=0, strict=True, unit="s"),
        Param("width", "float", 0.5, "pulse width as a fraction of the period", min=0,
              max=1, strict=True),
        Param("delay", "float", 0.0, "time of the first rise", min=0, unit="s"),
    )

    #: a time within this many periods of a jump counts as the jump
    TOL = _PULSE_TOL

    def setup(self, p):
        self.add_output("y", size=int(np.size(p.amplitude)))
        self.add_event_output("rise")
        self.add_event_output("fall")
        self.holds_output = True

    def schedule(self, p):
        return [(0, p.period, p.delay), (1, p.period, p.delay + p.width * p.period)]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        tau = (t - p.delay) / p.period
        high = False
        if not tau < -_PULSE_TOL:
            frac = tau - np.floor(tau + _PULSE_TOL)
            high = frac < p.width - _PULSE_TOL
        for i in range(y.y.size):
            # 0 * amplitude, not 0: a negative amplitude's low level is -0.0
            y.y[i] = p.amplitude[i] if high else 0.0 * p.amplitude[i]

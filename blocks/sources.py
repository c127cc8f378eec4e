"""Sources: constant, time, step, sine, and a signal given by an expression of t."""
from __future__ import annotations

import numpy as np

from engine.block import Block, Param
from engine.errors import ExpressionError, ParameterError
from engine.expr import compile_expression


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

    def outputs(self, t, x, z, u, p):
        return (p.value,)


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

    def outputs(self, t, x, z, u, p):
        return (np.array([t]),)


class Step(Block):
    """Step.

    Equation: y = before for t < time, y = after for t >= time (right-continuous: at
    t = time the output is ``after``).
    Outputs: y (size of ``after``). Parameters: time, before, after.
    Events: the engine schedules an event at ``time`` so the solver does not step over the
    jump (Xcos's STEP_FUNCTION does the same with an internal event).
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
        self.time_dependent = True

    def schedule(self, p):
        return [(0, np.inf, p.time)]

    def outputs(self, t, x, z, u, p):
        n = self.sizes["y"]
        v = p.after if t >= p.time else p.before
        return (np.broadcast_to(v, (n,)),)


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

    def outputs(self, t, x, z, u, p):
        return (p.amplitude * np.sin(p.frequency * t + p.phase) + p.bias,)


class Signal(Block):
    """A signal given by an expression of t (and of the diagram's context).

    Equation: y = expr(t), e.g. ``10*sin(0.3*t)``; the context names are available.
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
        self.env = {k: self.context[k] for k in self.expr.names if k != "t"}

    def outputs(self, t, x, z, u, p):
        env = dict(self.env)
        env["t"] = t
        return (np.broadcast_to(np.asarray(self.expr.evaluate(env), float),
                                (self.sizes["y"],)),)

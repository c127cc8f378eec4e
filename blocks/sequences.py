"""Sequences driven by events: counters, a sawtooth, a shift register and a discretized
delay (Xcos's Sources and Discrete palettes)."""
from __future__ import annotations

import math

import numpy as np

from blocksim.blocks.discrete import UnitDelay
from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError


class Counter(Block):
    """Integer counter between two bounds.

    Equation: a count c starts at 0; at each activation y = minimum + c (increment) or
    y = maximum - c (decrement), then c = (c + 1) mod (maximum - minimum + 1).
    Outputs: y (size 1). Parameters: minimum, maximum (integers, minimum <= maximum),
    direction (``increment`` or ``decrement``).
    Events: event input ``in``.
    Xcos: Counter (its rule 1 increments, 2 decrements).
    """

    type_name = "counter"
    category = "sequences"
    xcos = "Counter"
    parameters = (
        Param("minimum", "int", 1, "first value when counting up"),
        Param("maximum", "int", 2, "last value when counting up"),
        Param("direction", "choice", "increment", "count up or down",
              choices=("increment", "decrement")),
    )

    def setup(self, p):
        if p.maximum < p.minimum:
            raise ParameterError("maximum", f"must be at least minimum = {p.minimum}, got "
                                            f"{p.maximum}")
        self.add_output("y", size=1, depends_on=())
        self.add_event_input("in")
        self._up = p.direction == "increment"

    def derived(self, p):
        return {"up": self._up}

    def initial_discrete_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = p.minimum + z[0] if p.up else p.maximum - z[0]

    @staticmethod
    def update(t, x, z, u, p, fired):
        z[0] = float((1 + int(z[0])) % (p.maximum - p.minimum + 1))


class ModuloCounter(Block):
    """Counter modulo a base.

    Equation: at each activation y = c, then c = (c + 1) mod base; c starts at ``initial``.
    Outputs: y (size 1). Parameters: initial (>= 0), base (>= 1).
    Events: event input ``in``.
    Xcos: Modulo_Count (the same; Xcos's "Upper Limit" is the base).
    """

    type_name = "modulo_counter"
    category = "sequences"
    xcos = "Modulo_Count"
    parameters = (
        Param("initial", "int", 0, "initial count", min=0),
        Param("base", "int", 2, "the count runs over 0 .. base - 1", min=1),
    )

    def setup(self, p):
        self.add_output("y", size=1, depends_on=())
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.array([float(p.initial)])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = z[0]

    @staticmethod
    def update(t, x, z, u, p, fired):
        z[0] = float((1 + int(z[0])) % p.base)


class Sawtooth(Block):
    """Sawtooth: the time since the last activation.

    Equation: y(t) = t - t_k, t_k the time of the last activation (0 before the first);
    at an activation y = 0.
    Outputs: y (size 1, continuous). Events: event input ``in``.
    Xcos: SAWTOOTH_f (the same: 0 at its own event, t - t_k between).
    """

    type_name = "sawtooth"
    category = "sequences"
    xcos = "SAWTOOTH_f"
    outputs_take_fired = True

    def setup(self, p):
        self.add_output("y", size=1)
        self.add_event_input("in")
        self.time_dependent = True

    def initial_discrete_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y, fired):
        y.y[0] = 0.0 if fired[0] else t - z[0]

    @staticmethod
    def update(t, x, z, u, p, fired):
        z[0] = t


class ShiftRegister(Block):
    """Shift register: the input delayed by n activations.

    Equation: a register r of n values (``initial``); at each activation y = r[0], then r
    shifts by one toward r[0] and r[n-1] = u. So y is the input of n activations before.
    Inputs: u (size 1). Outputs: y (size 1, not direct feedthrough).
    Parameters: initial (the register, n >= 1 values).
    Events: event input ``in``.
    Xcos: REGISTER / REGISTER_f (the same buffer, delay4.c).
    """

    type_name = "shift_register"
    category = "sequences"
    xcos = "REGISTER"
    parameters = (Param("initial", "vector", 0.0, "the register's initial values"),)

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("y", size=1, depends_on=())
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.array(p.initial, dtype=float).reshape(-1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = z[0]

    @staticmethod
    def update(t, x, z, u, p, fired):
        n = z.size
        for i in range(n - 1):
            z[i] = z[i + 1]
        z[n - 1] = u.u[0]


class DiscreteDelay(Block):
    """Discretized delay: a shift register on a clock of its own.

    Equation: ticks at t_0 = ``first`` and t_(k+1) = t_k + period (added up); at each tick
    y = r[0], then r shifts and takes u: y is the input sampled n ticks before (n the
    register's length), so a delay of n periods.
    Inputs: u (size 1). Outputs: y (size 1, not direct feedthrough).
    Parameters: period (> 0) [s], initial (the register, n >= 1 values), first [s].
    Events: none (its clock is inside).
    Xcos: DELAY_f (a superblock: REGISTER_f on an EVTDLY_f fed back, whose ticks are added
    up as here).
    """

    type_name = "discrete_delay"
    category = "sequences"
    xcos = "DELAY_f"
    parameters = (
        Param("period", "float", 0.1, "discretization time step", min=0, strict=True, unit="s"),
        Param("initial", "vector", 0.0, "the register's initial values"),
        Param("first", "float", 0.0, "time of the first tick", unit="s"),
    )

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("y", size=1, depends_on=())
        self.activates_itself = True
        self.add_event_output("tick", fires="state", state=0)

    def initial_discrete_state(self, p):
        r = np.array(p.initial, dtype=float).reshape(-1)
        return np.concatenate(([p.first if p.first >= 0 else math.inf], r))

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = z[1]

    @staticmethod
    def update(t, x, z, u, p, fired):
        n = z.size
        for i in range(1, n - 1):
            z[i] = z[i + 1]
        z[n - 1] = u.u[0]
        z[0] = t + p.period


class InheritedUnitDelay(UnitDelay):
    """Unit delay activated with the blocks driving it (no event input).

    Equation: at each activation (those of the blocks driving u) y = z, then z = u; before
    the first y = initial. Inputs: u. Outputs: y (same size, not direct feedthrough).
    Parameters: initial. Events: none (inherited: u's driver must be discrete).
    Xcos: DOLLAR_m / DOLLAR / DOLLAR_f in their inheriting form (no event input).
    """

    type_name = "unit_delay_inherited"
    category = "sequences"
    xcos = "DOLLAR_m"

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u", depends_on=())

"""Discontinuities: quantizer, hysteresis (Xcos's Discontinuities and Signal Processing
palettes)."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.errors import ParameterError


class Quantizer(Block):
    """Quantizer: the input on a grid of steps.

    Equation: y = step * q(u / step), q rounding (half away from zero), truncation toward
    zero, floor or ceiling.
    Inputs: u. Outputs: y (same size). Parameters: step (> 0, one or one per element),
    method (``round``, ``trunc``, ``floor``, ``ceil``).
    Xcos: QUANT_f (its "Quantization Type" 1 round, 2 truncation, 3 floor, 4 ceil; no zero
    crossing, as in Xcos).
    """

    type_name = "quantizer"
    category = "discontinuities"
    xcos = "QUANT_f"
    parameters = (
        Param("step", "vector", 0.1, "quantization step", min=0, strict=True),
        Param("method", "choice", "round", "how a value goes to the grid",
              choices=("round", "trunc", "floor", "ceil")),
    )

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u")
        self._m = ("round", "trunc", "floor", "ceil").index(p.method)

    def derived(self, p):
        return {"step": fit(p.step, self.sizes["u"]), "how": self._m}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            s = p.step[i]
            v = u.u[i] / s
            if p.how == 0:
                q = math.floor(v + 0.5) if v >= 0 else -math.floor(-v + 0.5)
            elif p.how == 1:
                q = math.floor(v) if v >= 0 else -math.floor(-v)
            elif p.how == 2:
                q = math.floor(v)
            else:
                q = math.ceil(v)
            y.y[i] = s * q


class Hysteresis(Block):
    """Relay with hysteresis.

    Equation: the block is on from when u >= on until u <= off, off from when u <= off
    until u >= on (off at the start when off < u < on); y = on_value when on, off_value
    when off. The switching instants are located as zero crossings of u - on and u - off.
    Inputs: u (size 1). Outputs: y (size 1).
    Parameters: on, off (off <= on), on_value, off_value.
    Xcos: HYSTHERESIS (its mode rule, hystheresis.c). Without its zero crossings Xcos
    switches at the solver's evaluations; blocksim always locates them.
    """

    type_name = "hysteresis"
    category = "discontinuities"
    xcos = "HYSTHERESIS"
    parameters = (
        Param("on", "float", 1.0, "switch on at"),
        Param("off", "float", 0.0, "switch off at"),
        Param("on_value", "float", 1.0, "output when on"),
        Param("off_value", "float", 0.0, "output when off"),
    )

    def setup(self, p):
        if p.off > p.on:
            raise ParameterError("off", f"must be at most on = {p.on:g}, got {p.off:g}")
        self.add_input("u", size=1)
        self.add_output("y", size=1)

    @property
    def n_zero_crossings(self):
        return 2

    def initial_discrete_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = p.on_value if z[0] > 0.5 else p.off_value

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = u.u[0] - p.on
        g[1] = u.u[0] - p.off

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if u.u[0] >= p.on:
            z[0] = 1.0
        elif u.u[0] <= p.off:
            z[0] = 0.0

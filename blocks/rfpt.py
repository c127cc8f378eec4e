"""The Robust Fixed Point Transformation (RFPT) deformer (the paper's eqs. 7-8)."""
from __future__ import annotations

import math

from blocksim.engine.block.api import Block, Param
from blocksim.engine.block.helpers import bc


class RFPTDeformer(Block):
    """RFPT deformer: one step of the adaptive fixed-point iteration.

    Equation (eq. 7), element-wise::

        y = (y_prev + K_c) · (1 + B_c σ(A_c (response − desired))) − K_c

    with σ the saturation of eq. (8) (``sigma: sat``), or σ₂(x) = x/(1+|x|) (``sigma2``), or
    tanh. ``y_prev`` is the deformer's own output of the previous control cycle and
    ``response`` the realized response observed over that cycle (f(y_prev)). At the fixed point
    response = desired and y = y_prev. With ``enabled`` = 0 the block passes ``desired``
    through (the non-adaptive design, for comparison).
    Inputs: desired (q̈^Des_{n+1}), response (f(q̈^Req_n)), previous (q̈^Req_n); any size, all
    the same (size 1 broadcasts).
    Outputs: y (q̈^Req_{n+1}), direct feedthrough.
    Parameters: Kc (large, 1e8 in the paper), Bc (±1: the sign of df/dq̈^Req, −1 in the
    paper), Ac (small > 0, 1e-9), sigma (sat | sigma2 | tanh), enabled (1 or 0).
    Contractivity near the fixed point needs |1 + (K_c + y) B_c A_c f'| < 1.
    Events: none; it takes the activation of its inputs (sample-holds on the controller's
    clock), as a combinational block in Xcos does.
    """

    type_name = "rfpt_deformer"
    category = "domain"
    parameters = (
        Param("Kc", "float", 1e8, "the deformer's large offset K_c"),
        Param("Bc", "float", -1.0, "B_c: ±1, the sign of the response's slope"),
        Param("Ac", "float", 1e-9, "A_c: the small gain inside σ", min=0, strict=True),
        Param("sigma", "choice", "sat", "the sigmoid σ", choices=("sat", "sigma2", "tanh")),
        Param("enabled", "float", 1.0, "1: adaptive deformation, 0: pass 'desired' through",
              min=0, max=1),
    )

    def setup(self, p):
        self.add_input("desired")
        self.add_input("response")
        self.add_input("previous")
        self.add_output("y")

    def derived(self, p):
        # the sigmoid as a number (a constant of the compiled code): 0 sat, 1 sigma2, 2 tanh
        return {"sigma_kind": self.param("sigma").choices.index(p.sigma)}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if p.enabled == 0.0:               # the non-adaptive design: 'desired' through
            for i in range(y.y.size):
                y.y[i] = bc(u.desired, i)
            return
        for i in range(y.y.size):
            s = p.Ac * (bc(u.response, i) - bc(u.desired, i))
            if p.sigma_kind == 0:          # eq. (8): np.clip(s, -1, 1), NaN propagated
                if s < -1.0:
                    s = -1.0
                elif s > 1.0:
                    s = 1.0
            elif p.sigma_kind == 1:
                s = s / (1.0 + abs(s))
            else:
                s = math.tanh(s)
            y.y[i] = (bc(u.previous, i) + p.Kc) * (1.0 + p.Bc * s) - p.Kc

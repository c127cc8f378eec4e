"""Nonlinear: saturation, the paper's sigma functions, dead zone."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.block.helpers import bc, helper
from blocksim.engine.errors import ParameterError

#: modes of a piecewise-linear block with two breakpoints (kept in ``z``, one per element)
BELOW, LINEAR, ABOVE = -1.0, 0.0, 1.0


@helper
def piece(v, hi, lo, zc, z, i):
    """The piece of element ``i`` (the saturation's and the dead zone's): its mode while zero
    crossings hold it (``zc``), else where ``v`` lies (ABOVE for v >= hi, BELOW for v <= lo)."""
    if zc:
        return z[i]
    if v >= hi:
        return ABOVE
    if v <= lo:
        return BELOW
    return LINEAR


class _TwoBreakpoints(Block):
    """Shared machinery of saturation, sigma_sat and deadzone: a piecewise-linear function of
    each element with breakpoints ``lower < upper`` and three pieces (modes BELOW, LINEAR,
    ABOVE). With zero crossing, the mode of each element is kept in ``z``, frozen during a
    solver step and switched at the located crossing of ``u - upper`` or ``u - lower``.

    The subclasses write ``outputs``: the piece of element i is ``z[i]`` with zero crossing
    (``p.zc``), else the one ``u`` lies on (ABOVE for u >= upper, BELOW for u <= lower);
    ``p.upper``, ``p.lower`` are the limits fitted to the port size.
    """

    category = "nonlinear"

    def _limits(self, p):
        return p.upper, p.lower

    def _zc(self, p) -> bool:
        return bool(p.zero_crossing)

    def setup(self, p):
        upper, lower = self._limits(p)
        n = max(np.size(upper), np.size(lower))
        if np.size(upper) not in (1, n) or np.size(lower) not in (1, n):
            raise ParameterError("upper", "upper and lower must have the same size (or size 1)")
        if np.any(np.asarray(lower) >= np.asarray(upper)):
            raise ParameterError("upper", "upper must be greater than lower")
        self.zc = self._zc(p)
        self.add_input("u", size=None if n == 1 else n)
        self.add_output("y", size="u")

    @property
    def n(self):
        return self.sizes["u"]

    @property
    def n_zero_crossings(self):
        return 2 * self.n if self.zc else 0

    def initial_discrete_state(self, p):
        return np.zeros(self.n) if self.zc else np.zeros(0)

    def derived(self, p):
        upper, lower = self._limits(p)
        n = self.n
        return {"upper": fit(upper, n), "lower": fit(lower, n), "zc": self.zc}

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        n = p.upper.size
        v = u.u
        for i in range(min(n, g.size // 2)):     # no surfaces (g empty) without zero crossing
            vi = bc(v, i)
            g[i] = vi - p.upper[i]
            g[n + i] = vi - p.lower[i]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if not p.zc:
            return
        n = p.upper.size
        v = u.u
        for i in range(n):
            if fresh:
                vi = bc(v, i)
                if vi >= p.upper[i]:
                    z[i] = ABOVE
                elif vi <= p.lower[i]:
                    z[i] = BELOW
                else:
                    z[i] = LINEAR
            else:
                # from the crossing's direction, not from u: at the located instant u sits on
                # (or a rounding error from) the breakpoint, where its value cannot tell the side
                c_hi = crossed[i]
                c_lo = crossed[n + i]
                if c_lo < 0:
                    z[i] = BELOW
                elif c_hi > 0:
                    z[i] = ABOVE
                elif c_hi < 0 or c_lo > 0:
                    z[i] = LINEAR


class Saturation(_TwoBreakpoints):
    """Saturation.

    Equation: y = upper if u >= upper; y = u if lower < u < upper; y = lower if u <= lower
    (element-wise).
    Inputs: u (any size; or the size of vector limits). Outputs: y (same size), direct
    feedthrough.
    Parameters: upper, lower (numbers or vectors, upper > lower; defaults 1, -1),
    zero_crossing (bool, default true).
    Events: with ``zero_crossing``, two surfaces per element, u - upper and u - lower, and a
    mode per element (below / linear / above, in ``z``) frozen during each solver step: the
    solver integrates one smooth piece at a time, and the piece is switched at the located
    crossing. At the start and after events the mode is chosen from u (u >= upper: above,
    u <= lower: below). Without it the output is ``clip(u, lower, upper)`` at every evaluation.
    Xcos: SATURATION (same parameters, same modes and surfaces; Xcos calls them "upper limit",
    "lower limit", "zero crossing (0:no, 1:yes)").
    """

    type_name = "saturation"
    xcos = "SATURATION"
    parameters = (
        Param("upper", "vector", 1.0, "upper limit", finite=False),
        Param("lower", "vector", -1.0, "lower limit", finite=False),
        Param("zero_crossing", "bool", True, "locate the instants u crosses the limits"),
    )

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u
        out = y.y
        for i in range(out.size):
            vi = bc(v, i)
            hi = p.upper[i]
            lo = p.lower[i]
            m = piece(vi, hi, lo, p.zc, z, i)
            if m == ABOVE:
                out[i] = hi
            elif m == BELOW:
                out[i] = lo
            else:
                out[i] = vi

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        # on a limit the piece is the saturated one (u >= upper is ABOVE, as in outputs)
        v = u.u
        for i in range(D.shape[0]):
            m = piece(bc(v, i), p.upper[i], p.lower[i], p.zc, z, i)
            D[i, i if v.size > 1 else 0] = 1.0 if m == LINEAR else 0.0


class SigmaSat(Saturation):
    """The unit saturation σ of the paper's equation (8).

    Equation: σ(x) = -1 if x <= -1; σ(x) = x if -1 < x < 1; σ(x) = 1 if x >= 1 (element-wise).
    Inputs: u (any size). Outputs: y (same size), direct feedthrough.
    Parameters: zero_crossing (bool, default true): as ``saturation`` with the limits ±1.
    Events: with ``zero_crossing``, surfaces u - 1 and u + 1 per element and a frozen mode, as
    ``saturation``.
    Xcos: SATURATION with upper 1, lower -1 (Xcos has no separate block).
    """

    type_name = "sigma_sat"
    xcos = "SATURATION"
    parameters = (
        Param("zero_crossing", "bool", True, "locate the instants u crosses ±1"),
    )

    def _limits(self, p):
        return 1.0, -1.0


class Sigma2(Block):
    """The smooth saturation σ₂ of the paper.

    Equation: σ₂(x) = x / (1 + |x|) (element-wise): odd, increasing, slope 1 at 0, tends to ±1.
    It is continuously differentiable (its second derivative jumps at 0, which a solver
    handles without a zero crossing).
    Inputs: u (any size). Outputs: y (same size), direct feedthrough.
    Parameters: none. Events: none.
    Xcos: none (an EXPRESSION ``u1/(1+abs(u1))`` in Xcos).
    """

    type_name = "sigma2"
    category = "nonlinear"
    xcos = "EXPRESSION"

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u
        out = y.y
        for i in range(out.size):
            out[i] = v[i] / (1.0 + abs(v[i]))


class DeadZone(_TwoBreakpoints):
    """Dead zone (dead band).

    Equation: y = u - upper if u >= upper; y = 0 if lower < u < upper; y = u - lower if
    u <= lower (element-wise; y is continuous, its slope jumps at the breakpoints).
    Inputs: u (any size). Outputs: y (same size), direct feedthrough.
    Parameters: upper (end of the dead zone, default 0.5), lower (its start, default -0.5),
    zero_crossing (bool, default true).
    Events: as ``saturation``: surfaces u - upper and u - lower and a frozen mode per element.
    Xcos: DEADBAND (same; Xcos names the parameters "End of dead band" and "Start of dead
    band").
    """

    type_name = "deadzone"
    xcos = "DEADBAND"
    parameters = (
        Param("upper", "vector", 0.5, "end of the dead zone"),
        Param("lower", "vector", -0.5, "start of the dead zone"),
        Param("zero_crossing", "bool", True, "locate the instants u crosses the breakpoints"),
    )

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u
        out = y.y
        for i in range(out.size):
            vi = bc(v, i)
            hi = p.upper[i]
            lo = p.lower[i]
            m = piece(vi, hi, lo, p.zc, z, i)
            if m == ABOVE:
                out[i] = vi - hi
            elif m == BELOW:
                out[i] = vi - lo
            else:
                out[i] = 0.0

"""Nonlinear: saturation, the paper's sigma functions, dead zone."""
from __future__ import annotations

import numpy as np
from numba import njit

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.errors import ParameterError
from blocksim.engine.block.kernels import Kernel, bc

#: modes of a piecewise-linear block with two breakpoints (kept in ``z``, one per element)
BELOW, LINEAR, ABOVE = -1.0, 0.0, 1.0


class _TwoBreakpoints(Block):
    """Shared machinery of saturation, sigma_sat and deadzone: a piecewise-linear function of
    each element with breakpoints ``lower < upper`` and three pieces (modes BELOW, LINEAR,
    ABOVE). With zero crossing, the mode of each element is kept in ``z``, frozen during a
    solver step and switched at the located crossing of ``u - upper`` or ``u - lower``.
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

    def _piece(self, u, upper, lower, mode):
        """The output for input ``u`` on the piece ``mode`` (element-wise arrays)."""
        raise NotImplementedError

    def _outputs_kernel(self):
        """The subclass's outputs kernel (a module function below)."""
        raise NotImplementedError

    def kernel(self):
        if self.zc:
            return Kernel(outputs=self._outputs_kernel(),
                          zero_crossings=_twobp_zero_crossings,
                          select_modes=_twobp_select_modes)
        return Kernel(outputs=self._outputs_kernel())

    def kernel_params(self, p):
        """``[upper (n), lower (n), zero_crossing]``: the limits fitted to the port size."""
        upper, lower = self._limits(p)
        n = self.n
        return np.concatenate([fit(upper, n), fit(lower, n), [1.0 if self.zc else 0.0]])

    def _mode_of(self, u, upper, lower):
        """The piece ``u`` lies on: ABOVE for u >= upper, BELOW for u <= lower."""
        return np.where(u >= upper, ABOVE, np.where(u <= lower, BELOW, LINEAR))

    def outputs(self, t, x, z, u, p):
        upper, lower = self._limits(p)
        v = np.broadcast_to(u[0], (self.n,))
        mode = z if self.zc else self._mode_of(v, upper, lower)
        return (self._piece(v, upper, lower, mode),)

    def zero_crossings(self, t, x, z, u, p):
        upper, lower = self._limits(p)
        v = np.broadcast_to(u[0], (self.n,))
        return np.concatenate([v - upper, v - lower])

    def select_modes(self, t, x, z, u, p, crossed):
        if not self.zc:
            return z
        upper, lower = self._limits(p)
        v = np.broadcast_to(u[0], (self.n,))
        if crossed is None:
            return self._mode_of(v, upper, lower).astype(float)
        c_hi, c_lo = crossed[: self.n], crossed[self.n:]
        # from the crossing's direction, not from u: at the located instant u sits on (or a
        # rounding error from) the breakpoint, where its value cannot tell the side
        return np.where(c_lo < 0, BELOW,
                        np.where(c_hi > 0, ABOVE,
                                 np.where((c_hi < 0) | (c_lo > 0), LINEAR, z))).astype(float)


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

    def _piece(self, u, upper, lower, mode):
        return np.where(mode == ABOVE, upper, np.where(mode == BELOW, lower, u)) * np.ones(self.n)

    def _outputs_kernel(self):
        return _saturation_outputs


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

    def outputs(self, t, x, z, u, p):
        return (u[0] / (1.0 + np.abs(u[0])),)

    def kernel(self):
        return Kernel(outputs=_sigma2_outputs)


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

    def _piece(self, u, upper, lower, mode):
        return np.where(mode == ABOVE, u - upper,
                        np.where(mode == BELOW, u - lower, 0.0)) * np.ones(self.n)

    def _outputs_kernel(self):
        return _deadzone_outputs


# ---- compiled kernels (engine/kernels.py) ---------------------------------------------------
# p = [upper (n), lower (n), zero_crossing]; the mode of element i is z[i] with zero crossing,
# else the piece u lies on (ABOVE for u >= upper, BELOW for u <= lower).
@njit(cache=True)
def _piece(vi, hi, lo, zc, zi):
    """The piece of a two-breakpoint law element i is on: its mode with zero crossings, else
    ABOVE (1) for u >= upper, BELOW (-1) for u <= lower, 0 between."""
    if zc:
        return zi
    if vi >= hi:
        return 1.0
    if vi <= lo:
        return -1.0
    return 0.0


def _saturation_outputs(t, x, z, u, p, y):
    n = (p.size - 1) // 2
    zc = p[2 * n] != 0.0
    v = u[0]
    out = y[0]
    for i in range(n):
        vi = bc(v, i)
        hi = p[i]
        lo = p[n + i]
        m = _piece(vi, hi, lo, zc, z[i] if zc else 0.0)
        if m == 1.0:
            out[i] = hi
        elif m == -1.0:
            out[i] = lo
        else:
            out[i] = vi


def _deadzone_outputs(t, x, z, u, p, y):
    n = (p.size - 1) // 2
    zc = p[2 * n] != 0.0
    v = u[0]
    out = y[0]
    for i in range(n):
        vi = bc(v, i)
        hi = p[i]
        lo = p[n + i]
        m = _piece(vi, hi, lo, zc, z[i] if zc else 0.0)
        if m == 1.0:
            out[i] = vi - hi
        elif m == -1.0:
            out[i] = vi - lo
        else:
            out[i] = 0.0


def _twobp_zero_crossings(t, x, z, u, p, g):
    n = (p.size - 1) // 2
    v = u[0]
    for i in range(min(n, g.size // 2)):
        vi = bc(v, i)
        g[i] = vi - p[i]
        g[n + i] = vi - p[n + i]


def _twobp_select_modes(t, x, z, u, p, crossed, fresh):
    n = (p.size - 1) // 2
    if p[2 * n] == 0.0:
        return
    v = u[0]
    for i in range(n):
        if fresh:
            vi = bc(v, i)
            if vi >= p[i]:
                z[i] = 1.0
            elif vi <= p[n + i]:
                z[i] = -1.0
            else:
                z[i] = 0.0
        else:
            c_hi = crossed[i]
            c_lo = crossed[n + i]
            if c_lo < 0:
                z[i] = -1.0
            elif c_hi > 0:
                z[i] = 1.0
            elif c_hi < 0 or c_lo > 0:
                z[i] = 0.0


def _sigma2_outputs(t, x, z, u, p, y):
    v = u[0]
    out = y[0]
    for i in range(out.size):
        vi = bc(v, i)
        out[i] = vi / (1.0 + abs(vi))

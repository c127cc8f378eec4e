"""The one seam between the engine and the ODE solvers.

The engine needs four things from a solver: start (or restart) at ``(t, y)`` with a bound it
must not step past, take one step, give a dense output of the last step, and continue past a
bound that turned out to be harmless. :class:`Integrator` provides them over scipy's
``OdeSolver`` classes (LSODA, RK45, DOP853, Radau, BDF) and over :class:`RK4`, a fixed-step
classic Runge-Kutta written here (scipy has none; it is 40 lines and follows scipy's
``OdeSolver`` protocol so the rest of the engine cannot tell it apart).

Restarts. A clock tick that changes what the derivatives read is a discontinuity: the solver
must restart there. Xcos restarts LSodar cold (order 1, fresh history). Building a scipy solver
costs ~100 µs (it evaluates f, picks an initial step, allocates work arrays), which at the
paper's 1e-4 s clock would dominate a run, so :meth:`Integrator.restart` re-initialises the
existing object instead:

- LSODA: ``istate = 1`` on the same ODEPACK work arrays (LSODA then restarts at order 1 and
  chooses its own first step, exactly a cold restart), new ``tcrit``;
- RK45 / DOP853 / RK4: new ``t``, ``y`` and the first-same-as-last derivative ``f`` recomputed
  (the cache that must be refreshed after a jump, diffrax's ``made_jump``); the step size is
  kept rather than chosen afresh (error control shrinks it if the jump demands). So for RK45
  and DOP853 the steps after a restart can differ from a new solver's; LSODA, Radau, BDF and
  RK4 restart exactly as a new solver would (``tests/test_solvers.py``);
- Radau / BDF: a new solver object (their Jacobian and history would need several private
  fields reset; they are for stiff diagrams without fast clocks).

``benchmarks/restart.py`` measures the gain against building a new solver at every tick.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK45, OdeSolver, Radau
from scipy.integrate._ivp.base import DenseOutput

METHODS = ("LSODA", "RK45", "DOP853", "Radau", "BDF", "RK4", "RK8")


class SolverFailure(Exception):
    pass


class RK4(OdeSolver):
    """Classic fixed-step 4th-order Runge-Kutta in scipy's ``OdeSolver`` protocol.

    ``step`` is the step size; the last step before ``t_bound`` is shortened to land on it
    exactly (and a remainder below 1e-9 of a step is absorbed into the previous step). Dense
    output: cubic Hermite interpolation on the end values and derivatives (3rd order, C¹).
    """

    def __init__(self, fun, t0, y0, t_bound, step=1e-3, vectorized=False, **extraneous):
        super().__init__(fun, t0, y0, t_bound, vectorized)
        if not step > 0:
            raise ValueError("RK4 needs a positive step")
        self.h = float(step)
        self.f = self.fun(self.t, self.y)
        self._prev = None

    def _step_impl(self):
        t, y, f, h = self.t, self.y, self.f, self.h
        remaining = self.t_bound - t
        if remaining <= h * (1 + 1e-9):
            h = remaining
            t_new = self.t_bound
        else:
            t_new = t + h
        k1 = f
        k2 = self.fun(t + 0.5 * h, y + 0.5 * h * k1)
        k3 = self.fun(t + 0.5 * h, y + 0.5 * h * k2)
        k4 = self.fun(t_new, y + h * k3)
        y_new = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        f_new = self.fun(t_new, y_new)
        self._prev = (t, y, f, t_new, y_new, f_new)
        self.t, self.y, self.f = t_new, y_new, f_new
        return True, None

    def _dense_output_impl(self):
        t0, y0, f0, t1, y1, f1 = self._prev
        return HermiteDense(t0, t1, y0, f0, y1, f1)


class RK8(RK4):
    """Fixed-step 8th-order Runge-Kutta: the 12 stages and 8th-order weights of
    Dormand-Prince's DOP853 (scipy's tableau), without its error control; otherwise as
    :class:`RK4` (step landing, Hermite dense output)."""

    def __init__(self, fun, t0, y0, t_bound, step=1e-3, vectorized=False, **extraneous):
        from scipy.integrate._ivp import dop853_coefficients as dc
        super().__init__(fun, t0, y0, t_bound, step, vectorized)
        n = dc.N_STAGES
        self.A, self.B, self.C = dc.A[:n, :n], dc.B, dc.C[:n]

    def _step_impl(self):
        t, y, f, h = self.t, self.y, self.f, self.h
        remaining = self.t_bound - t
        if remaining <= h * (1 + 1e-9):
            h = remaining
            t_new = self.t_bound
        else:
            t_new = t + h
        K = np.empty((self.B.size, y.size))
        K[0] = f
        for s in range(1, self.B.size):
            K[s] = self.fun(t + self.C[s] * h, y + h * (self.A[s, :s] @ K[:s]))
        y_new = y + h * (self.B @ K)
        f_new = self.fun(t_new, y_new)
        self._prev = (t, y, f, t_new, y_new, f_new)
        self.t, self.y, self.f = t_new, y_new, f_new
        return True, None


class HermiteDense(DenseOutput):
    def __init__(self, t0, t1, y0, f0, y1, f1):
        super().__init__(t0, t1)
        self.y0, self.f0, self.y1, self.f1 = y0, f0, y1, f1
        self.h = t1 - t0

    def _call_impl(self, t):
        h = self.h
        if h == 0:
            return self.y1 if np.ndim(t) == 0 else np.repeat(self.y1[:, None], np.size(t), 1)
        s = (np.asarray(t) - self.t_old) / h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s * s * (3 - 2 * s)
        h11 = s * s * (s - 1)
        if np.ndim(s) == 0:
            return h00 * self.y0 + h10 * h * self.f0 + h01 * self.y1 + h11 * h * self.f1
        return (np.outer(self.y0, h00) + np.outer(self.f0, h10 * h) + np.outer(self.y1, h01)
                + np.outer(self.f1, h11 * h))


class NullSolver:
    """A system without continuous state: 'steps' jump in time (bounded by ``max_step``)."""

    def __init__(self, t0, t_bound, max_step):
        self.t = t0
        self.t_old = None
        self.t_bound = t_bound
        self.y = np.zeros(0)
        self.max_step = max_step
        self.status = "running"
        self.nfev = 0

    def step(self):
        self.t_old = self.t
        h = self.t_bound - self.t
        if h > self.max_step * (1 + 1e-9):
            h = self.max_step
            self.t = self.t + h
        else:
            self.t = self.t_bound
        if self.t >= self.t_bound:
            self.status = "finished"
        return None

    def dense_output(self):
        return lambda t: np.zeros(0)


class Integrator:
    """The engine's handle on one solver for one run."""

    def __init__(self, method: str, fun, n: int, rtol: float, atol: float,
                 max_step: float = math.inf, first_step: float | None = None,
                 step: float | None = None):
        if method not in METHODS:
            raise ValueError(f"unknown solver method {method!r}")
        self.method = method
        self.fun = fun
        self.n = n
        self.rtol, self.atol = rtol, atol
        self.max_step = max_step
        self.first_step = first_step
        self.step_size = step if step is not None else (
            max_step if math.isfinite(max_step) else 1e-3)
        self.s = None
        self.restarts = 0        # re-initialised after a discontinuity
        self.continuations = 0   # continued past a harmless event (hot)
        self.nsteps = 0
        self._nfev_done = 0

    # -- lifecycle ------------------------------------------------------------------------
    def _new(self, t, y, t_bound):
        if self.n == 0:
            return NullSolver(t, t_bound, self.max_step)
        m = self.method
        if m in ("RK4", "RK8"):
            cls = RK4 if m == "RK4" else RK8
            return cls(self.fun, t, y, t_bound, step=min(self.step_size, self.max_step))
        cls = {"LSODA": LSODA, "RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF}[m]
        kw = dict(rtol=self.rtol, atol=self.atol, max_step=self.max_step)
        if self.first_step is not None:
            kw["first_step"] = min(self.first_step, t_bound - t)
        return cls(self.fun, t, y, t_bound, **kw)

    def restart(self, t: float, y: np.ndarray, t_bound: float) -> None:
        """Cold start at ``(t, y)``: the derivative may have jumped at ``t``."""
        s = self.s
        y = np.array(y, dtype=float)
        if s is None or self.n == 0 or self.method in ("Radau", "BDF"):
            if s is not None:
                self._nfev_done += getattr(s, "nfev", 0)
            self.s = self._new(t, y, t_bound)
            self.restarts += s is not None
            return
        self.restarts += 1
        if self.method == "LSODA":
            ls = s._lsoda_solver
            integ = ls._integrator
            integ.call_args[3] = 1          # istate = 1: (re)start the problem
            integ.rwork[0] = t_bound        # tcrit for itask = 5
            ls._y = y.copy()
            ls.t = t
        else:                               # RK45, DOP853, RK4: refresh the FSAL derivative
            s.f = s.fun(t, y)
        s.t, s.y, s.t_bound = t, y, t_bound
        s.t_old = None
        s.direction = 1.0
        s.status = "running"

    def extend(self, t_bound: float) -> None:
        """Continue from the current point to a later bound (nothing jumped)."""
        s = self.s
        self.continuations += 1
        if isinstance(s, LSODA):
            s._lsoda_solver._integrator.rwork[0] = t_bound
        s.t_bound = t_bound
        s.status = "running"

    # -- stepping -------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.s.t

    @property
    def t_old(self) -> float:
        return self.s.t_old

    @property
    def y(self) -> np.ndarray:
        return self.s.y

    @property
    def t_bound(self) -> float:
        return self.s.t_bound

    def step(self) -> None:
        """One step; raises :class:`SolverFailure` with the solver's message."""
        s = self.s
        t_before = s.t
        try:
            msg = s.step()
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            # implicit methods factorise the Jacobian: non-finite values fail there
            raise SolverFailure(f"{type(exc).__name__}: {exc}") from None
        if s.status == "failed":
            raise SolverFailure(msg or "the solver failed")
        if not s.t > t_before:
            # LSODA reports success with a zero step once the state overflows, or near a
            # singularity where t + h rounds to t: never accept a step that does not advance
            raise SolverFailure(f"the step size underflowed at t = {t_before!r} (the state "
                                "grows without bound or the derivative is singular)")
        self.nsteps += 1
        # LSODA can stop a rounding error short of tcrit: land on the bound exactly
        if s.t < s.t_bound and s.t_bound - s.t <= 1e-12 * max(1.0, abs(s.t_bound)):
            s.y = self.dense()(s.t_bound)
            if isinstance(s, LSODA):
                s._lsoda_solver._y = s.y.copy()
                s._lsoda_solver.t = s.t_bound
            s.t = s.t_bound
            s.status = "finished"

    def dense(self):
        """Dense output of the last step: a callable ``t -> y``."""
        return self.s.dense_output()

    @property
    def nfev(self) -> int:
        return self._nfev_done + (getattr(self.s, "nfev", 0) if self.s is not None else 0)

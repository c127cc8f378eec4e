"""scipy's solvers behind the event loop's external-solver seam (engine/run/loop.py, FN[8]).

The loop needs four things from a solver it does not have itself: start (or restart) at
``(t, y)`` with a bound it must not step past, take one step, give a dense output of the last
step, and continue past a bound that turned out to be harmless. :class:`Integrator` provides
them over scipy's ``OdeSolver`` classes, for the interpreted engine's methods that are not the
loop's own (compile.model.SCIPY_METHODS, docs/solvers.md): ``LSODA`` (ODEPACK's, the method
Xcos's LSodar is a variant of) and the references ``scipy.RK45``, ``scipy.DOP853``,
``scipy.Radau`` and ``scipy.BDF`` that the loop's own methods of those names are tested
against.

Restarts. A clock tick that changes what the derivatives read is a discontinuity: the solver
must restart there. Xcos restarts LSodar cold (order 1, fresh history). Building a scipy solver
costs ~100 µs (it evaluates f, picks an initial step, allocates work arrays), which at the
paper's 1e-4 s clock would dominate a run, so :meth:`Integrator.restart` re-initialises the
existing object instead:

- LSODA: ``istate = 1`` on the same ODEPACK work arrays (LSODA then restarts at order 1 and
  chooses its own first step, exactly a cold restart), new ``tcrit``;
- RK45 / DOP853: new ``t``, ``y`` and the first-same-as-last derivative ``f`` recomputed
  (the cache that must be refreshed after a jump, diffrax's ``made_jump``); the step size is
  kept rather than chosen afresh (error control shrinks it if the jump demands). So the steps
  after a restart can differ from a new solver's; LSODA, Radau and BDF restart exactly as a
  new solver would (``tests/test_solvers.py``);
- Radau / BDF: a new solver object (their Jacobian and history would need several private
  fields reset; they are for stiff diagrams without fast clocks).

``benchmarks/restart.py`` measures the gain against building a new solver at every tick.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK45, Radau

#: scipy's classes by the method names that run them (compile.model.SCIPY_METHODS)
CLASSES = {"LSODA": LSODA, "scipy.RK45": RK45, "scipy.DOP853": DOP853, "scipy.Radau": Radau,
           "scipy.BDF": BDF}
METHODS = tuple(CLASSES)


class SolverFailure(Exception):
    pass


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
            raise ValueError("a solver needs a state (the loop paces a stateless diagram)")
        cls = CLASSES[self.method]
        kw = dict(rtol=self.rtol, atol=self.atol, max_step=self.max_step)
        if self.first_step is not None:
            kw["first_step"] = min(self.first_step, t_bound - t)
        return cls(self.fun, t, y, t_bound, **kw)

    def restart(self, t: float, y: np.ndarray, t_bound: float) -> None:
        """Cold start at ``(t, y)``: the derivative may have jumped at ``t``."""
        s = self.s
        y = np.array(y, dtype=float)
        if s is None or self.n == 0 or self.method in ("scipy.Radau", "scipy.BDF"):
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

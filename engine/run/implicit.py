"""Implicit step kernels for the compiled loop: variable-order BDF (NDF) and Radau IIA (order 5).

Both follow the algorithms of scipy.integrate's ``BDF`` and ``Radau`` (scipy/integrate/_ivp/bdf.py
and radau.py), which in turn follow Shampine & Reichelt, "The MATLAB ODE Suite" (1997), for the
NDF formulas, and Hairer & Wanner, "Solving Ordinary Differential Equations II", Sec. IV.8, for
Radau IIA. They are written here in numba's nopython subset, allocation-free: every array comes
from :func:`make_work` (``Work``) and every scalar that survives a step from one record
(``STATE_DTYPE``, the caller's ``S = np.zeros(1, STATE_DTYPE)``; fields are accessed as
``S[0]['name']`` so that the same text runs on a plain numpy record).

The same text runs compiled (``@njit(cache=True)``) and as plain Python (the engine's Python
mode, engine/run/pymode.py, or ``f.py_func``): only loops, scalar arithmetic, ``np.sqrt``,
``abs``, ``min`` and ``max`` are used.

Conventions
-----------
- Forward integration only (``t_bound > t``; a step with ``t_bound <= t`` returns t);
  ``h_abs`` is the step size; ``atol > 0`` (the error weights atol + rtol |y| divide).
- Deviations from scipy, all deliberate: LU factorisations are reused whenever the matrix is
  the same (same c or h, same Jacobian), so a restart with an unchanged step size keeps its
  LU; a Jacobian whose differences are not finite is discarded (the old one kept, the step
  halved) instead of poisoning the Newton matrix; Radau re-estimates the error of a failed
  first step after a start (Hairer's RADAU5 FIRST), not only of a rejected one; Radau's
  y_new is the collocation polynomial at the step's end (y + Z[2] to rounding), so that the
  dense output there returns it exactly.
- ``call_f(rhs, t, y, z, sig, P, H, out)`` (loop.SIG_RHS) writes f(t, y) into ``out``; ``z, sig, P, H``
  are passed through untouched.
- The BDF state is the difference array ``W.D`` (``D[0]`` is y); the argument ``y`` of
  :func:`bdf_step` is not read (it is there for a common step signature). Radau's state is the
  ``y`` passed in plus ``W.f0 = f(t, y)``, which :func:`radau_start` and :func:`radau_step`
  maintain: the caller must restart (``*_start``) whenever it changes y, t or the equations.
- Counters in the state: ``nfev`` counts every rhs evaluation including the n of each
  finite-difference Jacobian (scipy does not count those: its nfev ~ ``nfev - n * njev``),
  ``njev`` Jacobians, ``nlu`` LU factorisations (Radau: real and complex count one each, as in
  scipy), ``n_newton`` Newton iterations, ``n_rejected`` rejected step attempts (error test or
  Newton failure), ``n_steps`` accepted steps.
"""
import math

import numpy as np

try:
    PYTHON = __blocksim_python__        # noqa: F821  (set by engine.run.pymode)
except NameError:
    PYTHON = False
if PYTHON:
    from blocksim.engine.run.pymode import njit, hdesc as _hdesc, ptr as _ptr
else:
    import functools
    import numba
    from blocksim.engine.native.views import hdesc as _hdesc, ptr as _ptr
    # without reference counting, as the loop (engine/run/loop.py): every array is the
    # caller's, and nothing here allocates (numba refuses to compile an allocation then)
    njit = functools.partial(numba.njit, _nrt=False)

if PYTHON:
    def _div(a, b):
        """a / b as the compiled kernels divide: numba divides by a complex number with
        CPython's algorithm (_Py_c_quot), numpy's complex128 with another that rounds
        otherwise."""
        if isinstance(b, complex):
            return complex(a) / complex(b)
        return a / b
else:
    @njit(cache=True, inline='always')
    def _div(a, b):
        return a / b


@njit(cache=True, inline='always')
def _ipow(x, k):
    """x ** k for a whole k >= 0, as numba computes it (square and multiply), on both runs
    (Python's ``**`` calls libm's pow, which rounds otherwise)."""
    r = 1.0
    while k != 0:
        if k & 1:
            r *= x
        k >>= 1
        x *= x
    return r


EPS = 2.220446049250313e-16
BDF_NEWTON_MAXITER = 4
RADAU_NEWTON_MAXITER = 6
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0

# the records (numba-free, for engine/simulate.py): STATE_DTYPE, Work, make_work
from blocksim.engine.run.abi import (  # noqa: E402,F401
    MAX_ORDER, IMPLICIT_STATE_DTYPE as STATE_DTYPE, ImplicitWork as Work,
    make_implicit_work as make_work)


# ---- BDF / NDF coefficients (Shampine & Reichelt; scipy's kappa) -----------------------------
_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
_GAMMA = np.zeros(MAX_ORDER + 1)
for _k in range(1, MAX_ORDER + 1):
    _GAMMA[_k] = _GAMMA[_k - 1] + 1.0 / _k
_ALPHA = (1.0 - _KAPPA) * _GAMMA
_ERROR_CONST = _KAPPA * _GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)

# ---- Radau IIA (order 5) constants ----------------------------------------------------------
_S6 = 6.0 ** 0.5
_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
_MU_CRE = 3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))
_MU_CIM = -0.5 * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0))
# A = T diag(MU_REAL, MU_COMPLEX, conj) T^-1 (the eigen-decomposition of the inverse of the
# Radau IIA matrix), T and T^-1 to 17 digits (Hairer & Wanner)
_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
# the collocation polynomial: y(t_old + x h) = y_old + sum_k Q[k] x^(k+1), Q = P^T Z
_PD = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])


# ---- small helpers --------------------------------------------------------------------------
@njit(cache=True, inline='always')
def call_f(f, t, y, z, sig, P, H, out):
    """``f(t, y, z, sig, P, H, out)`` for ``f`` of the glue's derivatives' signature
    (loop.SIG_RHS; the surfaces' is the same), its vectors passed as pointers
    (engine.native.views.ptr) and the histories as their descriptor (views.hdesc); the
    arguments themselves in the plain-Python run."""
    f(t, _ptr(y), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H), _ptr(out))


@njit(cache=True)
def _rms(x, scale):
    """RMS norm of x / scale."""
    n = x.shape[0]
    s = 0.0
    for j in range(n):
        v = x[j] / scale[j]
        s += v * v
    return np.sqrt(s / max(n, 1))


@njit(cache=True)
def _min_step(t):
    """scipy's ``10 * |nextafter(t, inf) - t|``: ten ulps of t."""
    return 10.0 * abs(np.nextafter(t, np.inf) - t)


@njit(cache=True)
def _pow(x, e):
    """x ** e for x >= 0 and e < 0 with 0 ** e = inf (numba's ``**`` raises on 0 ** -e)."""
    if x == 0.0:
        return np.inf
    return x ** e


# ---- dense LU with partial pivoting, real and complex ---------------------------------------
# Written out here because numba's np.linalg (solve, inv) allocates its result and refactorises
# the matrix on every call, and scipy.linalg.lu_factor/lu_solve cannot be called from nopython
# code: the Newton iterations reuse one factorisation for many solves, so the factorisation is
# stored (in place, LAPACK getrf layout: unit-lower L below the diagonal, U on and above, the
# row interchanges in piv) and the solves work in place on the right-hand side.
@njit(cache=True)
def _lu_factor(A, piv):
    """In-place LU of A (real or complex) with partial pivoting, the pivot chosen by
    |re| + |im| (LAPACK's cabs1; |a| for a real matrix); returns False when a pivot is
    exactly zero. numba compiles one version per dtype."""
    n = A.shape[0]
    ok = True
    for k in range(n):
        p = k
        amax = abs(A[k, k].real) + abs(A[k, k].imag)
        for i in range(k + 1, n):
            a = abs(A[i, k].real) + abs(A[i, k].imag)
            if a > amax:
                amax = a
                p = i
        piv[k] = p
        if amax == 0.0:
            ok = False
            continue
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        inv = _div(1.0, A[k, k])
        for i in range(k + 1, n):
            A[i, k] *= inv
            lik = A[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= lik * A[k, j]
    return ok


@njit(cache=True)
def _lu_solve(A, piv, b):
    """Solve (LU) x = b in place (b becomes x), A and piv from _lu_factor (real or complex)."""
    n = A.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= A[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * b[j]
        b[i] = _div(s, A[i, i])


#: the complex system of Radau's transformed Newton iteration uses the same two functions
_lu_factor_c = _lu_factor
_lu_solve_c = _lu_solve


# ---- shared: initial step, Jacobian, spectral radius ----------------------------------------
@njit(cache=True)
def initial_step(rhs, t, y, f, t_bound, max_step, rtol, atol, order, z, sig, P, H, W, S):
    """scipy's select_initial_step (Hairer, Norsett & Wanner I, Sec. II.4): the first step for
    an error estimator of order ``order`` (BDF 1, Radau 3); f = f(t, y). One rhs evaluation."""
    st = S[0]
    st['rtol'] = rtol
    st['atol'] = atol
    n = y.shape[0]
    interval = abs(t_bound - t)
    if n == 0:
        return min(interval, max_step)
    if interval == 0.0:
        return 0.0
    sc = W.scale
    for j in range(n):
        sc[j] = atol + abs(y[j]) * rtol
    d0 = _rms(y, sc)
    d1 = _rms(f, sc)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = W.ytmp
    for j in range(n):
        y1[j] = y[j] + h0 * f[j]
    f1 = W.fv
    call_f(rhs, t + h0, y1, z, sig, P, H, f1)
    st['nfev'] += 1
    s = 0.0
    for j in range(n):
        v = (f1[j] - f[j]) / sc[j]
        s += v * v
    d2 = np.sqrt(s / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, interval, max_step)


@njit(cache=True)
def jacobian(rhs, t, y, f, z, sig, P, H, W, S):
    """Forward-difference Jacobian of f at (t, y) into W.J, f = f(t, y) given. The increment of
    column j is sqrt(eps) * max(|y_j|, atol / rtol) (away from zero), atol / rtol being the
    magnitude under which the tolerances call a component negligible (1e-5 when the state
    holds no tolerances yet); the divisor is the increment actually representable,
    (y_j + delta) - y_j. n rhs evaluations (counted in nfev), njev += 1. Returns False, and
    leaves W.J as it was, when a difference is not finite (f undefined near y)."""
    st = S[0]
    n = y.shape[0]
    rtol = st['rtol']
    atol = st['atol']
    if rtol > 0.0 and atol > 0.0:
        floor = atol / rtol
    else:
        floor = 1e-5
    sq = np.sqrt(EPS)
    yj = W.yj
    fj = W.fj
    J = W.J2
    finite = True
    for i in range(n):
        yj[i] = y[i]
    for j in range(n):
        yv = y[j]
        delta = sq * max(abs(yv), floor)
        if yv < 0.0:
            delta = -delta
        yj[j] = yv + delta
        delta = yj[j] - yv
        call_f(rhs, t, yj, z, sig, P, H, fj)
        inv = 1.0 / delta
        for i in range(n):
            v = (fj[i] - f[i]) * inv
            J[i, j] = v
            if not math.isfinite(v):
                finite = False
        yj[j] = yv
    st['nfev'] += n
    st['njev'] += 1
    if not finite:
        return False
    for i in range(n):
        for j in range(n):
            W.J[i, j] = J[i, j]
    st['have_jac'] = 1
    return True


@njit(cache=True)
def spectral_radius(W, n_iter):
    """An estimate of the spectral radius of W.J: the power iteration (n_iter products from a
    fixed start vector with all components 1, so the dominant mode is almost surely present),
    returning max(|J v|/|v| of the last iterate), bounded above by the infinity norm of J (a
    rigorous bound on rho(J)). The power iteration converges to |lambda_max| when one eigenvalue
    (or a real one) dominates; for a complex dominant pair it oscillates around |lambda| within
    the bound. For a stiffness decision (h * rho vs. the explicit method's stability
    boundary) that accuracy is enough."""
    J = W.J
    n = J.shape[0]
    if n == 0:
        return 0.0
    bound = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += abs(J[i, j])
        bound = max(bound, s)
    if bound == 0.0:
        return 0.0
    v = W.sv1
    w = W.sv2
    for i in range(n):
        v[i] = 1.0 / np.sqrt(n)
    est = 0.0
    for _ in range(max(n_iter, 1)):
        nw = 0.0
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += J[i, j] * v[j]
            w[i] = s
            nw += s * s
        nw = np.sqrt(nw)
        est = nw                      # |J v| with |v| = 1
        if nw == 0.0:
            # v in the null space: restart from another vector once
            for i in range(n):
                v[i] = (i + 1.0) / n
            continue
        for i in range(n):
            v[i] = w[i] / nw
    return min(est, bound)


# ---- BDF ------------------------------------------------------------------------------------
@njit(cache=True)
def _change_D(W, order, factor):
    """Rescale the differences D[:order+1] to the step size factor * h (scipy's change_D):
    D <- (R(factor) U)^T D with R_ij = prod_{m<=i} (m - 1 - factor j) / m, U = R(1)."""
    R = W.R
    U = W.U
    RU = W.RU
    D = W.D
    tmp = W.dtmp
    m = order + 1
    for j in range(m):
        R[0, j] = 1.0
        U[0, j] = 1.0
    for i in range(1, m):
        R[i, 0] = 0.0
        U[i, 0] = 0.0
        for j in range(1, m):
            R[i, j] = R[i - 1, j] * (i - 1 - factor * j) / i
            U[i, j] = U[i - 1, j] * (i - 1 - 1.0 * j) / i
    for i in range(m):
        for j in range(m):
            s = 0.0
            for k in range(m):
                s += R[i, k] * U[k, j]
            RU[i, j] = s
    n = D.shape[1]
    for c in range(n):
        for k in range(m):
            s = 0.0
            for i in range(m):
                s += RU[i, k] * D[i, c]
            tmp[k] = s
        for k in range(m):
            D[k, c] = tmp[k]


@njit(cache=True)
def bdf_start(rhs, t, y, f, h_abs, z, sig, P, H, W, S):
    """(Re)start BDF at (t, y), f = f(t, y), first step h_abs: order 1, D[0] = y, D[1] = h f.
    W.J is kept (a Jacobian of a nearby point is a good Newton matrix; a Newton failure
    re-evaluates it); only the first start, when there is none, evaluates one (as scipy's
    constructor does), with jac_current = 1. LU invalid."""
    st = S[0]
    D = W.D
    n = y.shape[0]
    for j in range(n):
        D[0, j] = y[j]
        D[1, j] = f[j] * h_abs
    for k in range(2, MAX_ORDER + 3):
        for j in range(n):
            D[k, j] = 0.0
    st['t'] = t
    st['t_old'] = t
    st['h_abs'] = h_abs
    st['h_last'] = h_abs
    st['order'] = 1
    st['n_equal_steps'] = 0
    st['lu_valid'] = 0
    st['jac_current'] = 0
    if st['have_jac'] == 0:
        if jacobian(rhs, t, y, f, z, sig, P, H, W, S):
            st['jac_current'] = 1


@njit(cache=True)
def _bdf_newton(rhs, t_new, c, tol, z, sig, P, H, W, S):
    """Simplified Newton for y = y_predict + d, c f(t_new, y) - psi - d = 0 with the stored
    LU of I - c J. Iterate in W.ytmp, d in W.dd. Returns (converged, n_iter)."""
    st = S[0]
    n = W.yp.shape[0]
    y = W.ytmp
    d = W.dd
    yp = W.yp
    psi = W.psi
    fv = W.fv
    dy = W.dy
    sc = W.scale
    for j in range(n):
        y[j] = yp[j]
        d[j] = 0.0
    dy_norm_old = -1.0
    rate = -1.0
    converged = False
    k = 0
    for k in range(BDF_NEWTON_MAXITER):
        call_f(rhs, t_new, y, z, sig, P, H, fv)
        st['nfev'] += 1
        st['n_newton'] += 1
        finite = True
        for j in range(n):
            if not math.isfinite(fv[j]):
                finite = False
                break
        if not finite:
            break
        for j in range(n):
            dy[j] = c * fv[j] - psi[j] - d[j]
        _lu_solve(W.LU, W.piv, dy)
        dy_norm = _rms(dy, sc)
        if dy_norm_old >= 0.0:
            rate = dy_norm / dy_norm_old if dy_norm_old > 0.0 else np.inf
        else:
            rate = -1.0
        if rate >= 0.0 and (rate >= 1.0 or
                            _ipow(rate, BDF_NEWTON_MAXITER - k) / (1.0 - rate) * dy_norm > tol):
            break
        for j in range(n):
            y[j] += dy[j]
            d[j] += dy[j]
        if dy_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dy_norm < tol):
            converged = True
            break
        dy_norm_old = dy_norm
    return converged, k + 1


@njit(cache=True)
def bdf_step(rhs, t, y, t_bound, max_step, rtol, atol, z, sig, P, H, W, S, ynew):
    """One accepted step of scipy's variable-order BDF (NDF) from t (the state is W.D; ``y``
    is not read). Returns t_new (<= t_bound, == t_bound when clipped) with y(t_new) in ynew and
    D ready for bdf_dense on [t, t_new], or t itself when the step size falls under ten ulps
    of t (failure; ynew untouched)."""
    st = S[0]
    D = W.D
    n = D.shape[1]
    st['rtol'] = rtol
    st['atol'] = atol
    newton_tol = max(10.0 * EPS / rtol, min(0.03, np.sqrt(rtol)))
    order = st['order']
    min_step = _min_step(t)
    h_abs = st['h_abs']
    if t_bound <= t or not h_abs > 0.0:
        return t                     # nowhere to go / no step size (D cannot be rescaled)
    if h_abs > max_step:
        _change_D(W, order, max_step / h_abs)
        h_abs = max_step
        st['n_equal_steps'] = 0
    elif h_abs < min_step:
        _change_D(W, order, min_step / h_abs)
        h_abs = min_step
        st['n_equal_steps'] = 0
    # (as scipy, the LU is kept here: I - c J of the previous c is still a Newton matrix)
    yp = W.yp
    psi = W.psi
    sc = W.scale
    d = W.dd
    n_iter = 0
    error_norm = 0.0
    t_new = t
    while True:
        if h_abs < min_step:
            st['h_abs'] = h_abs
            return t
        t_new = t + h_abs
        if t_new > t_bound:
            t_new = t_bound
            _change_D(W, order, abs(t_new - t) / h_abs)
            st['n_equal_steps'] = 0
            st['lu_valid'] = 0
        h = t_new - t
        h_abs = abs(h)
        for j in range(n):
            s = 0.0
            for k in range(order + 1):
                s += D[k, j]
            yp[j] = s
            sc[j] = atol + rtol * abs(s)
        a_o = _ALPHA[order]
        for j in range(n):
            s = 0.0
            for k in range(1, order + 1):
                s += D[k, j] * _GAMMA[k]
            psi[j] = s / a_o
        c = h / a_o
        converged = False
        while not converged:
            if st['lu_valid'] == 0:
                if not (st['lu_kind'] == 1 and st['lu_c'] == c
                        and st['lu_njev'] == st['njev']):
                    LU = W.LU
                    J = W.J
                    for i in range(n):
                        for j in range(n):
                            LU[i, j] = -c * J[i, j]
                        LU[i, i] += 1.0
                    ok = _lu_factor(LU, W.piv)
                    st['nlu'] += 1
                    st['lu_kind'] = 1 if ok else 0
                    st['lu_c'] = c
                    st['lu_njev'] = st['njev']
                    if not ok:
                        break              # singular I - c J: as a Newton failure
                st['lu_valid'] = 1
            converged, n_iter = _bdf_newton(rhs, t_new, c, newton_tol, z, sig, P, H, W, S)
            if not converged:
                if st['jac_current'] == 1:
                    break
                call_f(rhs, t_new, yp, z, sig, P, H, W.fv)
                st['nfev'] += 1
                st['jac_current'] = 1      # (also when f or J is undefined there: then the
                finite = True              #  old J stays and the step size is halved)
                for j in range(n):
                    if not math.isfinite(W.fv[j]):
                        finite = False
                if not (finite and jacobian(rhs, t_new, yp, W.fv, z, sig, P, H, W, S)):
                    break
                st['lu_valid'] = 0
        if not converged:
            h_abs *= 0.5
            _change_D(W, order, 0.5)
            st['n_equal_steps'] = 0
            st['lu_valid'] = 0
            st['n_rejected'] += 1
            continue
        safety = 0.9 * (2 * BDF_NEWTON_MAXITER + 1) / (2 * BDF_NEWTON_MAXITER + n_iter)
        ec = _ERROR_CONST[order]
        yv = W.ytmp
        s2 = 0.0
        for j in range(n):
            sc[j] = atol + rtol * abs(yv[j])
            e = ec * d[j] / sc[j]
            s2 += e * e
        error_norm = np.sqrt(s2 / n)
        if error_norm > 1.0:
            factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
            h_abs *= factor
            _change_D(W, order, factor)
            st['n_equal_steps'] = 0
            st['n_rejected'] += 1
            # as scipy: Newton converged, so the LU is kept although h (and c) changed
        else:
            break
    # accepted
    st['n_steps'] += 1
    st['n_equal_steps'] += 1
    st['t_old'] = t
    st['t'] = t_new
    st['h_abs_old'] = h_abs
    st['h_last'] = h_abs
    st['h_abs'] = h_abs
    st['jac_current'] = 0            # scipy: a Jacobian is "current" within one step only
    # D^{j+1} y_n = D^j y_n - D^j y_{n-1}; d = D^{order+1} y_n
    for j in range(n):
        D[order + 2, j] = d[j] - D[order + 1, j]
        D[order + 1, j] = d[j]
    for i in range(order, -1, -1):
        for j in range(n):
            D[i, j] += D[i + 1, j]
    for j in range(n):
        ynew[j] = D[0, j]
    if st['n_equal_steps'] < order + 1:
        return t_new
    # order selection among order - 1, order, order + 1 (scale: the accepted y)
    if order > 1:
        e = _ERROR_CONST[order - 1]
        s2 = 0.0
        for j in range(n):
            v = e * D[order, j] / sc[j]
            s2 += v * v
        f_m = _pow(np.sqrt(s2 / n), -1.0 / order)
    else:
        f_m = 0.0                          # inf error norm
    f_0 = _pow(error_norm, -1.0 / (order + 1))
    if order < MAX_ORDER:
        e = _ERROR_CONST[order + 1]
        s2 = 0.0
        for j in range(n):
            v = e * D[order + 2, j] / sc[j]
            s2 += v * v
        f_p = _pow(np.sqrt(s2 / n), -1.0 / (order + 2))
    else:
        f_p = 0.0
    best = f_m
    delta = -1
    if f_0 > best:
        best = f_0
        delta = 0
    if f_p > best:
        best = f_p
        delta = 1
    order += delta
    st['order'] = order
    factor = min(MAX_FACTOR, safety * best)
    st['h_abs'] = h_abs * factor
    _change_D(W, order, factor)
    st['n_equal_steps'] = 0
    st['lu_valid'] = 0
    return t_new


@njit(cache=True)
def bdf_dense(tq, W, S, out):
    """The interpolating polynomial of the last BDF step at tq (scipy's BdfDenseOutput: the
    differences as left by bdf_step, on the grid t - k h of the next step size). Exact at
    tq = t (the step's end): out = D[0] = the ynew bdf_step returned."""
    st = S[0]
    D = W.D
    n = D.shape[1]
    t = st['t']
    h = st['h_abs']
    order = st['order']
    for j in range(n):
        out[j] = D[0, j]
    p = 1.0
    for k in range(order):
        x = (tq - (t - h * k)) / (h * (1 + k))
        p *= x
        for j in range(n):
            out[j] += D[k + 1, j] * p


# ---- Radau IIA ------------------------------------------------------------------------------
@njit(cache=True)
def radau_start(rhs, t, y, f, h_abs, z, sig, P, H, W, S):
    """(Re)start Radau at (t, y), f = f(t, y), first step h_abs. Keeps W.J (the first start
    evaluates one, as scipy's constructor does); forgets the step controller's memory and the
    last dense output (the Newton start is zero), LU invalid; the first step re-estimates a
    failed error test as Hairer's RADAU5 does (FIRST)."""
    st = S[0]
    n = y.shape[0]
    for j in range(n):
        W.f0[j] = f[j]
        W.y_old[j] = y[j]
    st['t'] = t
    st['t_old'] = t
    st['h_abs'] = h_abs
    st['h_last'] = h_abs
    st['have_old'] = 0
    st['sol_valid'] = 0
    st['first_step'] = 1
    st['lu_valid'] = 0
    st['jac_current'] = 0
    if st['have_jac'] == 0:
        if jacobian(rhs, t, y, f, z, sig, P, H, W, S):
            st['jac_current'] = 1


@njit(cache=True)
def _radau_factor(h, W, S):
    """LU of MU_REAL/h I - J (real) and MU_COMPLEX/h I - J (complex); False if singular."""
    st = S[0]
    J = W.J
    n = J.shape[0]
    LU = W.LU
    LUc = W.LUc
    mr = _MU_REAL / h
    mc = complex(_MU_CRE / h, _MU_CIM / h)
    for i in range(n):
        for j in range(n):
            LU[i, j] = -J[i, j]
            LUc[i, j] = complex(-J[i, j], 0.0)
        LU[i, i] += mr
        LUc[i, i] += mc
    ok1 = _lu_factor(LU, W.piv)
    ok2 = _lu_factor_c(LUc, W.pivc)
    st['nlu'] += 2
    return ok1 and ok2


@njit(cache=True)
def _radau_newton(rhs, t, h, tol, z, sig, P, H, W, S):
    """Simplified Newton on the collocation system in the transformed variables W = T^-1 Z,
    from the Z in W.Z (the start), with the stored LUs. Returns (converged, n_iter, rate)."""
    st = S[0]
    Z = W.Z
    Wt = W.Wt
    F = W.F
    yc = W.yc
    ytmp = W.ytmp
    fv = W.fv
    dy = W.dy
    cv = W.cv
    sc = W.scale
    n = yc.shape[0]
    mr = _MU_REAL / h
    mcr = _MU_CRE / h
    mci = _MU_CIM / h
    for j in range(n):
        for i in range(3):
            Wt[i, j] = _TI[i, 0] * Z[0, j] + _TI[i, 1] * Z[1, j] + _TI[i, 2] * Z[2, j]
    dW_norm_old = -1.0
    rate = -1.0
    converged = False
    k = 0
    for k in range(RADAU_NEWTON_MAXITER):
        finite = True
        for i in range(3):
            for j in range(n):
                ytmp[j] = yc[j] + Z[i, j]
            call_f(rhs, t + h * _C[i], ytmp, z, sig, P, H, fv)
            for j in range(n):
                F[i, j] = fv[j]
                if not math.isfinite(fv[j]):
                    finite = False
        st['nfev'] += 3
        st['n_newton'] += 1
        if not finite:
            break
        for j in range(n):
            # f_real = F^T TI_REAL - M_real W0; f_complex = F^T (TI1 + i TI2) - M_c (W1 + i W2)
            dy[j] = (F[0, j] * _TI[0, 0] + F[1, j] * _TI[0, 1] + F[2, j] * _TI[0, 2]
                     - mr * Wt[0, j])
            fr = F[0, j] * _TI[1, 0] + F[1, j] * _TI[1, 1] + F[2, j] * _TI[1, 2]
            fi = F[0, j] * _TI[2, 0] + F[1, j] * _TI[2, 1] + F[2, j] * _TI[2, 2]
            # (mcr + i mci)(W1 + i W2)
            pr = mcr * Wt[1, j] - mci * Wt[2, j]
            pi = mcr * Wt[2, j] + mci * Wt[1, j]
            cv[j] = complex(fr - pr, fi - pi)
        _lu_solve(W.LU, W.piv, dy)
        _lu_solve_c(W.LUc, W.pivc, cv)
        s2 = 0.0
        for j in range(n):
            a = dy[j] / sc[j]
            b = cv[j].real / sc[j]
            c = cv[j].imag / sc[j]
            s2 += a * a + b * b + c * c
        dW_norm = np.sqrt(s2 / (3 * n))
        if dW_norm_old >= 0.0:
            rate = dW_norm / dW_norm_old if dW_norm_old > 0.0 else np.inf
        if rate >= 0.0 and (rate >= 1.0 or _ipow(rate, RADAU_NEWTON_MAXITER - k) / (1.0 - rate)
                            * dW_norm > tol):
            break
        for j in range(n):
            Wt[0, j] += dy[j]
            Wt[1, j] += cv[j].real
            Wt[2, j] += cv[j].imag
            for i in range(3):
                Z[i, j] = _T[i, 0] * Wt[0, j] + _T[i, 1] * Wt[1, j] + _T[i, 2] * Wt[2, j]
        if dW_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dW_norm < tol):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, rate


@njit(cache=True)
def _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old, have_old):
    """Gustafsson's predictive controller (Hairer & Wanner II, IV.8 (8.25)), as scipy's."""
    if have_old == 0 or error_norm == 0.0 or not h_abs_old > 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    return min(1.0, multiplier) * _pow(error_norm, -0.25)


@njit(cache=True)
def radau_step(rhs, t, y, t_bound, max_step, rtol, atol, z, sig, P, H, W, S, ynew):
    """One accepted step of scipy's Radau IIA (order 5) from (t, y) (f(t, y) in W.f0). Returns
    t_new (<= t_bound) with y(t_new) in ynew (ynew may be y itself), W.f0 = f(t_new, ynew) and
    the collocation polynomial for radau_dense on [t, t_new]; or t itself when the step size
    falls under ten ulps of t (failure; ynew untouched)."""
    st = S[0]
    n = y.shape[0]
    st['rtol'] = rtol
    st['atol'] = atol
    newton_tol = max(10.0 * EPS / rtol, min(0.03, np.sqrt(rtol)))
    yc = W.yc
    f0 = W.f0
    for j in range(n):
        yc[j] = y[j]
    min_step = _min_step(t)
    if t_bound <= t:
        return t
    h_abs_entry = st['h_abs']
    h_abs = h_abs_entry
    h_abs_old = st['h_abs_old']
    error_norm_old = st['error_norm_old']
    have_old = st['have_old']
    if h_abs > max_step:
        h_abs = max_step
        have_old = 0
    elif h_abs < min_step:
        h_abs = min_step
        have_old = 0
    Z = W.Z
    Q = W.Q
    sc = W.scale
    err = W.err
    fv = W.fv
    rejected = st['first_step'] == 1      # Hairer's FIRST: re-estimate a failed first step
    t_new = t
    h = 0.0
    n_iter = 0
    rate = -1.0
    error_norm = 0.0
    safety = 1.0
    while True:
        if h_abs < min_step:
            st['h_abs'] = h_abs
            return t
        t_new = t + h_abs
        if t_new > t_bound:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        # Newton start: the last step's collocation polynomial extrapolated, else zero
        if st['sol_valid'] == 1:
            h_old = st['t'] - st['t_old']
            for i in range(3):
                x = (t + h * _C[i] - st['t_old']) / h_old
                for j in range(n):
                    Z[i, j] = (W.y_old[j] + x * (Q[0, j] + x * (Q[1, j] + x * Q[2, j]))
                               - yc[j])
        else:
            for i in range(3):
                for j in range(n):
                    Z[i, j] = 0.0
        for j in range(n):
            sc[j] = atol + abs(yc[j]) * rtol
        converged = False
        while not converged:
            if st['lu_valid'] == 0:
                if not (st['lu_kind'] == 2 and st['lu_c'] == h
                        and st['lu_njev'] == st['njev']):
                    ok = _radau_factor(h, W, S)
                    st['lu_kind'] = 2 if ok else 0
                    st['lu_c'] = h
                    st['lu_njev'] = st['njev']
                    if not ok:
                        break
                st['lu_valid'] = 1
            converged, n_iter, rate = _radau_newton(rhs, t, h, newton_tol, z, sig, P, H,
                                                    W, S)
            if not converged:
                if st['jac_current'] == 1:
                    break
                st['jac_current'] = 1
                if not jacobian(rhs, t, yc, f0, z, sig, P, H, W, S):
                    break
                st['lu_valid'] = 0
                if st['sol_valid'] == 1:   # restore the Newton start the iteration used
                    h_old = st['t'] - st['t_old']
                    for i in range(3):
                        x = (t + h * _C[i] - st['t_old']) / h_old
                        for j in range(n):
                            Z[i, j] = (W.y_old[j] + x * (Q[0, j] + x * (Q[1, j] + x * Q[2, j]))
                                       - yc[j])
                else:
                    for i in range(3):
                        for j in range(n):
                            Z[i, j] = 0.0
        if not converged:
            h_abs *= 0.5
            st['lu_valid'] = 0
            st['n_rejected'] += 1
            continue
        # error estimate: (MU_REAL/h I - J)^-1 (f0 + Z^T E / h), in err; ZE kept in W.dy
        ZE = W.dy
        for j in range(n):
            ZE[j] = (Z[0, j] * _E[0] + Z[1, j] * _E[1] + Z[2, j] * _E[2]) / h
            err[j] = f0[j] + ZE[j]
        _lu_solve(W.LU, W.piv, err)
        s2 = 0.0
        for j in range(n):
            yn = yc[j] + Z[2, j]
            sc[j] = atol + max(abs(yc[j]), abs(yn)) * rtol
            v = err[j] / sc[j]
            s2 += v * v
        error_norm = np.sqrt(s2 / n)
        safety = 0.9 * (2 * RADAU_NEWTON_MAXITER + 1) / (2 * RADAU_NEWTON_MAXITER + n_iter)
        if rejected and error_norm > 1.0:
            ytmp = W.ytmp
            for j in range(n):
                ytmp[j] = yc[j] + err[j]
            call_f(rhs, t, ytmp, z, sig, P, H, fv)
            st['nfev'] += 1
            for j in range(n):
                err[j] = fv[j] + ZE[j]
            _lu_solve(W.LU, W.piv, err)
            error_norm = _rms(err, sc)
        if error_norm > 1.0:
            factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old, have_old)
            h_abs *= max(MIN_FACTOR, safety * factor)
            st['lu_valid'] = 0
            st['n_rejected'] += 1
            rejected = True
        else:
            break
    # accepted
    recompute_jac = n_iter > 2 and rate > 1e-3
    factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old, have_old)
    factor = min(MAX_FACTOR, safety * factor)
    if not recompute_jac and factor < 1.2:
        factor = 1.0
    else:
        st['lu_valid'] = 0
    # the collocation polynomial of this step: Q = P^T Z, based at y_old = y
    for j in range(n):
        W.y_old[j] = yc[j]
        for k in range(3):
            Q[k, j] = Z[0, j] * _PD[0, k] + Z[1, j] * _PD[1, k] + Z[2, j] * _PD[2, k]
    st['t_old'] = t
    st['t'] = t_new
    st['sol_valid'] = 1
    st['first_step'] = 0
    # y_new: the polynomial at x = 1 (= y + Z[2] up to rounding; this way radau_dense(t_new)
    # returns exactly ynew)
    radau_dense(t_new, W, S, ynew)
    call_f(rhs, t_new, ynew, z, sig, P, H, f0)
    st['nfev'] += 1
    if recompute_jac:
        st['jac_current'] = 1 if jacobian(rhs, t_new, ynew, f0, z, sig, P, H, W, S) else 0
    else:
        st['jac_current'] = 0
    st['h_abs_old'] = h_abs_entry         # as scipy (the step size the call started with)
    st['error_norm_old'] = error_norm
    st['have_old'] = 1
    st['h_last'] = h_abs
    st['h_abs'] = h_abs * factor
    st['n_steps'] += 1
    return t_new


@njit(cache=True)
def radau_dense(tq, W, S, out):
    """The collocation polynomial of the last Radau step at tq (scipy's RadauDenseOutput):
    y_old + sum_k Q[k] x^(k+1), x = (tq - t_old) / (t - t_old)."""
    st = S[0]
    t_old = st['t_old']
    hh = st['t'] - t_old
    Q = W.Q
    yo = W.y_old
    n = Q.shape[1]
    if hh == 0.0:
        for j in range(n):
            out[j] = yo[j]
        return
    x = (tq - t_old) / hh
    for j in range(n):
        out[j] = yo[j] + x * (Q[0, j] + x * (Q[1, j] + x * Q[2, j]))

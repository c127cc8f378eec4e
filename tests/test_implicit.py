"""The implicit step kernels (engine/run/implicit.py): BDF (NDF, orders 1-5) and Radau IIA 5.

Held to exact solutions (a stiff linear system through expm, a stiff scalar equation in closed
form), to scipy at tight tolerance (Robertson, Van der Pol mu = 1000), to scipy's own BDF/Radau
at the same tolerance (steps, evaluations, Jacobians, LUs: within 1.5x), and to their contract
(dense output, restarts, t_bound, failure, no allocation, plain-Python run). Run with ``-s``
to see the figures. The problems reach the kernels as the loop's glue does, first-class
functions from their compiled entries' addresses (:class:`Problem`): the kernels compile
once for that type (the file took 220-300 s on a fresh cache with a dispatcher type per
problem, 110 s so).
"""
import re

import numba
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from blocksim.engine.native.views import function_at, jit_address
from blocksim.engine.run import implicit as I
from blocksim.engine.run.loop import SIG_RHS

BDF, RADAU = 0, 1
# (first-class functions, as the loop passes the glue: numba calls the feature experimental;
# engine/run/loop.py silences the same warning for the loop's compile)
pytestmark = [pytest.mark.slow,   # (kernels compiled per problem)
              pytest.mark.filterwarnings(
    "ignore::numba.core.errors.NumbaExperimentalFeatureWarning")]
NAMES = {BDF: "BDF", RADAU: "Radau"}


def dummies():
    z = np.zeros(1)
    sig = np.zeros(1)
    P = np.zeros(1)
    H = (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1, 1)), np.zeros((1, 1), np.int64),
         np.zeros((1, 1)))
    return z, sig, P, H


# ---- problems -------------------------------------------------------------------------------
# (compiled with the glue's signature, whose vectors are pointers, and passed to the kernels
# as a first-class function made from the compiled entry's address, views.function_at)
_RHS_AT = function_at(numba.types.FunctionType(SIG_RHS))


class Problem:
    """A right-hand side: ``addr`` for the kernels, ``py_func`` for Python."""

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self.py_func = dispatcher.py_func
        self.addr = jit_address(dispatcher)


def problem(fn):
    return Problem(numba.njit(SIG_RHS)(fn))


class FirstClass:
    """A kernel module (implicit.py, or a fresh copy of it) with each kernel taking a
    :class:`Problem` where it takes rhs, called through a compiled wrapper that makes the
    first-class function."""

    RHS_FIRST = ("initial_step", "jacobian", "bdf_start", "bdf_step", "radau_start",
                 "radau_step", "call_f")

    def __init__(self, module):
        self.module = module
        self._calls = {}

    def __getattr__(self, name):
        fn = getattr(self.module, name)
        if name not in self.RHS_FIRST:
            return fn
        call = self._calls.get(name)
        if call is None:
            call = self._calls[name] = _wrap(fn)
        return lambda rhs, *args: call(rhs.addr, args)


def _wrap(kernel):
    @numba.njit
    def call(addr, args):
        return kernel(_RHS_AT(addr), *args)
    return call


K = FirstClass(I)


@problem
def rober(t, y, z, sig, P, H, out):
    out[0] = -0.04 * y[0] + 1e4 * y[1] * y[2]
    out[2] = 3e7 * y[1] * y[1]
    out[1] = -out[0] - out[2]


@problem
def vdp(t, y, z, sig, P, H, out):
    out[0] = y[1]
    out[1] = 1000.0 * (1.0 - y[0] * y[0]) * y[1] - y[0]


@problem
def scalar(t, y, z, sig, P, H, out):
    out[0] = -50.0 * (y[0] - np.cos(t))


def scalar_exact(t):
    a, b = 2500.0 / 2501.0, 50.0 / 2501.0
    return a * np.cos(t) + b * np.sin(t) - a * np.exp(-50.0 * t)


# y' = A y with eigenvalues -1, -1000, -1e5; A = V diag V^-1 (V well conditioned), in P
_V = np.array([[1.0, 0.5, 0.2], [0.3, 1.0, 0.4], [-0.2, 0.1, 1.0]])
A_LIN = _V @ np.diag([-1.0, -1000.0, -1e5]) @ np.linalg.inv(_V)
Y0_LIN = np.array([1.0, 2.0, -1.0])


@problem
def linear(t, y, z, sig, P, H, out):
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += P[3 * i + j] * y[j]
        out[i] = s


@problem
def nan_after_half(t, y, z, sig, P, H, out):
    if t > 0.5:
        out[0] = np.nan
    else:
        out[0] = -y[0]


# ---- the driver: what the loop does (no events) ---------------------------------------------
@numba.njit(cache=True)
def integrate(addr, method, t0, y0, tf, rtol, atol, period, z, sig, P, H, W, S, ts, ys,
              t_hist):
    """From t0 to tf; restart (*_start with the current step size) at every multiple of
    ``period`` when period > 0 (the segment's end is then t_bound). Dense samples at ts into
    ys, accepted step ends into t_hist. Returns (t_end, y_end, n_hist, n_restarts)."""
    rhs = _RHS_AT(addr)
    n = y0.shape[0]
    y = y0.copy()
    f = np.empty(n)
    ynew = np.empty(n)
    I.call_f(rhs, t0, y, z, sig, P, H, f)
    S[0]['nfev'] += 1
    order = 1 if method == 0 else 3
    h = I.initial_step(rhs, t0, y, f, tf, np.inf, rtol, atol, order, z, sig, P, H, W, S)
    if method == 0:
        I.bdf_start(rhs, t0, y, f, h, z, sig, P, H, W, S)
    else:
        I.radau_start(rhs, t0, y, f, h, z, sig, P, H, W, S)
    t = t0
    k = 0
    nh = 0
    n_restarts = 0
    seg = 1
    while t < tf:
        tb = tf
        if period > 0.0:
            tb = min(tf, t0 + seg * period)
        if method == 0:
            tn = I.bdf_step(rhs, t, y, tb, np.inf, rtol, atol, z, sig, P, H, W, S, ynew)
        else:
            tn = I.radau_step(rhs, t, y, tb, np.inf, rtol, atol, z, sig, P, H, W, S, ynew)
        if tn == t:
            return t, y, nh, n_restarts
        if nh < t_hist.shape[0]:
            t_hist[nh] = tn
        nh += 1
        while k < ts.shape[0] and ts[k] <= tn:
            if method == 0:
                I.bdf_dense(ts[k], W, S, ys[k])
            else:
                I.radau_dense(ts[k], W, S, ys[k])
            k += 1
        t = tn
        for j in range(n):
            y[j] = ynew[j]
        if period > 0.0 and t == tb and t < tf:
            seg += 1
            n_restarts += 1
            I.call_f(rhs, t, y, z, sig, P, H, f)
            S[0]['nfev'] += 1
            if method == 0:
                I.bdf_start(rhs, t, y, f, S[0]['h_abs'], z, sig, P, H, W, S)
            else:
                I.radau_start(rhs, t, y, f, S[0]['h_abs'], z, sig, P, H, W, S)
    return t, y, nh, n_restarts


def run(rhs, method, y0, tf, rtol, atol, ts=(), period=0.0, P=None, t0=0.0):
    z, sig, P0, H = dummies()
    P = P0 if P is None else np.ascontiguousarray(P, dtype=float)
    y0 = np.asarray(y0, dtype=float)
    W = I.make_work(y0.size)
    S = np.zeros(1, I.STATE_DTYPE)
    ts = np.asarray(ts, dtype=float)
    ys = np.full((ts.size, y0.size), np.nan)
    t_hist = np.zeros(200000)
    t, y, nh, nr = integrate(rhs.addr, method, t0, y0, tf, rtol, atol, period, z, sig, P, H,
                             W, S, ts, ys, t_hist)
    return dict(t=t, y=y, ys=ys, t_hist=t_hist[:nh], restarts=nr, S=S[0], W=W, n=y0.size)


def python_rhs(rhs, P=None):
    z, sig, P0, H = dummies()
    P = P0 if P is None else np.ascontiguousarray(P, dtype=float)

    def f(t, y):
        out = np.empty(y.shape[0])
        rhs.py_func(t, np.ascontiguousarray(y), z, sig, P, H, out)
        return out
    return f


def compare_with_scipy(label, r, sp, e_end, e_sp):
    """Print and check the counts against scipy's same method at the same tolerance."""
    s, n = r["S"], r["n"]
    nfev = s["nfev"] - n * s["njev"]          # scipy does not count its num_jac calls
    print(f"\n{label}: err/tol end {e_end:.3g} (scipy {e_sp:.3g}); steps {s['n_steps']} "
          f"(scipy {sp.t.size - 1}), nfev {nfev} + {n}x{s['njev']} for J (scipy {sp.nfev}), "
          f"njev {s['njev']} ({sp.njev}), nlu {s['nlu']} ({sp.nlu}), rejected "
          f"{s['n_rejected']}, Newton iterations {s['n_newton']}")
    assert s["n_steps"] <= 1.5 * (sp.t.size - 1)
    assert nfev <= 1.5 * sp.nfev
    assert s["njev"] <= 1.5 * sp.njev + 1
    assert s["nlu"] <= 1.5 * sp.nlu
    # the same algorithm: the step sequences agree but for rounding
    assert abs(s["n_steps"] - (sp.t.size - 1)) <= 0.1 * (sp.t.size - 1) + 2


def scaled_err(y, yref, rtol, atol):
    return float(np.max(np.abs(y - yref) / (atol + rtol * np.abs(yref))))


# ---- linear algebra, spectral radius, allocation --------------------------------------------
def test_lu_real_and_complex_against_numpy():
    rng = np.random.default_rng(1)
    for n in (1, 2, 5, 12):
        A = rng.standard_normal((n, n))
        if n > 1:
            A[0, 0] = 0.0                  # needs a row interchange
        b = rng.standard_normal(n)
        LU, piv = A.copy(), np.zeros(n, np.int64)
        assert I._lu_factor(LU, piv)
        x = b.copy()
        I._lu_solve(LU, piv, x)
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)
        Ac = A + 1j * rng.standard_normal((n, n))
        if n > 1:
            Ac[0, 0] = 0.0
        bc = b + 1j * rng.standard_normal(n)
        LUc = Ac.copy()
        assert I._lu_factor_c(LUc, piv)
        xc = bc.copy()
        I._lu_solve_c(LUc, piv, xc)
        np.testing.assert_allclose(xc, np.linalg.solve(Ac, bc), rtol=1e-10, atol=1e-12)
    S = np.zeros((3, 3))
    assert not I._lu_factor(S, np.zeros(3, np.int64))


def test_spectral_radius():
    W = I.make_work(3)
    W.J[:] = A_LIN
    rho = I.spectral_radius(W, 30)
    assert abs(rho - 1e5) / 1e5 < 1e-3
    W.J[:] = np.diag([-3.0, 2.0, 0.5])
    assert abs(I.spectral_radius(W, 60) - 3.0) < 1e-6
    W.J[:] = 0.0
    assert I.spectral_radius(W, 5) == 0.0


def test_jacobian_finite_differences():
    z, sig, P, H = dummies()
    W = I.make_work(3)
    S = np.zeros(1, I.STATE_DTYPE)
    S[0]['rtol'], S[0]['atol'] = 1e-6, 1e-10
    y = np.array([0.9, 2e-5, 0.1])
    f = np.empty(3)
    rober.py_func(0.0, y, z, sig, P, H, f)
    K.jacobian(rober, 0.0, y, f, z, sig, P, H, W, S)
    Jx = np.array([[-0.04, 1e4 * y[2], 1e4 * y[1]],
                   [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
                   [0.0, 6e7 * y[1], 0.0]])
    assert np.max(np.abs(W.J - Jx)) < 1e-5 * np.max(np.abs(Jx))
    assert S[0]['njev'] == 1 and S[0]['nfev'] == 3


def _fresh_module():
    """implicit.py compiled afresh, uncached (numba cannot inspect code loaded from its
    cache)."""
    import types
    src = open(I.__file__, encoding="utf-8").read().replace("cache=True", "cache=False")
    mod = types.ModuleType("blocksim.engine.run._implicit_nocache")
    mod.__file__ = I.__file__
    exec(compile(src, I.__file__, "exec"), mod.__dict__)
    return mod


def test_kernels_allocate_nothing():
    """No call into numba's allocator in the compiled kernels (their LLVM IR, callees
    included); the detector itself is checked on a function that allocates."""
    M = FirstClass(_fresh_module())
    z, sig, P, H = dummies()
    for method in (BDF, RADAU):
        W = M.make_work(1)
        S = np.zeros(1, M.STATE_DTYPE)
        y, f, ynew, out = np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1)
        scalar.py_func(0.0, y, z, sig, P, H, f)
        h = M.initial_step(scalar, 0.0, y, f, 1.0, np.inf, 1e-6, 1e-6, 1, z, sig, P, H, W, S)
        if method == BDF:
            M.bdf_start(scalar, 0.0, y, f, h, z, sig, P, H, W, S)
            t = M.bdf_step(scalar, 0.0, y, 1.0, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
            M.bdf_dense(0.5 * t, W, S, out)
        else:
            M.radau_start(scalar, 0.0, y, f, h, z, sig, P, H, W, S)
            t = M.radau_step(scalar, 0.0, y, 1.0, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
            M.radau_dense(0.5 * t, W, S, out)
        M.jacobian(scalar, 0.0, y, f, z, sig, P, H, W, S)
        M.spectral_radius(W, 3)

    def allocates(fn):
        irs = fn.inspect_llvm()
        assert irs and all(len(ir) > 1000 for ir in irs.values())
        return any(re.search(r"NRT_MemInfo_alloc|NRT_Allocate|NRT_MemInfo_new", ir)
                   for ir in irs.values())

    @numba.njit
    def control(n):
        return np.empty(n)
    control(3)
    assert allocates(control)
    M = M.module
    for fn in (M.initial_step, M.jacobian, M.bdf_start, M.bdf_step, M.bdf_dense,
               M.radau_start, M.radau_step, M.radau_dense, M.spectral_radius):
        assert not allocates(fn), fn.__name__


# ---- exact solutions ------------------------------------------------------------------------
@pytest.mark.parametrize("method", [BDF, RADAU])
@pytest.mark.parametrize("rtol", [1e-6, 1e-10])
def test_linear_stiff_system_exact(method, rtol):
    atol = rtol
    tf = 2.0
    ts = np.linspace(0.05, 1.95, 39)
    r = run(linear, method, Y0_LIN, tf, rtol, atol, ts=ts, P=A_LIN.ravel())
    assert r["t"] == tf
    exact = scipy.linalg.expm(A_LIN * tf) @ Y0_LIN
    e_end = scaled_err(r["y"], exact, rtol, atol)
    ex_s = np.array([scipy.linalg.expm(A_LIN * t) @ Y0_LIN for t in ts])
    e_dense = scaled_err(r["ys"], ex_s, rtol, atol)
    s = r["S"]
    sp = solve_ivp(python_rhs(linear, A_LIN.ravel()), (0.0, tf), Y0_LIN, method=NAMES[method],
                   rtol=rtol, atol=atol)
    compare_with_scipy(f"linear {NAMES[method]} rtol={rtol:g} (dense err/tol {e_dense:.3g})",
                       r, sp, e_end, scaled_err(sp.y[:, -1], exact, rtol, atol))
    assert e_end < 5.0
    assert e_dense < 10.0
    # a linear problem: the first Jacobian is exact, Newton never needs another
    assert s["njev"] == 1


@pytest.mark.parametrize("method", [BDF, RADAU])
@pytest.mark.parametrize("rtol", [1e-6, 1e-10])
def test_scalar_stiff_exact(method, rtol):
    atol = rtol
    tf = 10.0
    ts = np.linspace(0.01, 9.99, 101)
    r = run(scalar, method, [0.0], tf, rtol, atol, ts=ts)
    e_end = scaled_err(r["y"], np.array([scalar_exact(tf)]), rtol, atol)
    e_dense = scaled_err(r["ys"][:, 0], scalar_exact(ts), rtol, atol)
    sp = solve_ivp(python_rhs(scalar), (0.0, tf), [0.0], method=NAMES[method], rtol=rtol,
                   atol=atol)
    compare_with_scipy(f"scalar {NAMES[method]} rtol={rtol:g} (dense err/tol {e_dense:.3g})",
                       r, sp, e_end, scaled_err(sp.y[:, -1], np.array([scalar_exact(tf)]),
                                                rtol, atol))
    assert e_end < 5.0
    assert e_dense < 10.0


# ---- against scipy: Robertson and Van der Pol -----------------------------------------------
ROBER = dict(rhs=rober, y0=[1.0, 0.0, 0.0], tf=1e5, rtol=1e-6, atol=1e-10,
             ts=np.logspace(-5, 4.9, 40), ref_atol=1e-16)
VDP = dict(rhs=vdp, y0=[2.0, 0.0], tf=3000.0, rtol=1e-6, atol=1e-6,
           ts=np.linspace(15.0, 2985.0, 100), ref_atol=1e-12)
_REF = {}


def reference(name, p):
    if name not in _REF:
        _REF[name] = solve_ivp(python_rhs(p["rhs"]), (0.0, p["tf"]), p["y0"], method="Radau",
                               rtol=1e-12, atol=p["ref_atol"], dense_output=True)
    return _REF[name]


@pytest.mark.parametrize("method", [BDF, RADAU])
@pytest.mark.parametrize("name", ["robertson", "vanderpol"])
def test_against_scipy(name, method):
    p = ROBER if name == "robertson" else VDP
    rtol, atol, tf, ts = p["rtol"], p["atol"], p["tf"], p["ts"]
    ref = reference(name, p)
    assert ref.success
    sp = solve_ivp(python_rhs(p["rhs"]), (0.0, tf), p["y0"], method=NAMES[method], rtol=rtol,
                   atol=atol, dense_output=True)
    r = run(p["rhs"], method, p["y0"], tf, rtol, atol, ts=ts)
    s = r["S"]
    assert r["t"] == tf
    yref, ysref = ref.y[:, -1], ref.sol(ts).T
    e_end = scaled_err(r["y"], yref, rtol, atol)
    e_dense = scaled_err(r["ys"], ysref, rtol, atol)
    e_end_sp = scaled_err(sp.y[:, -1], yref, rtol, atol)
    e_dense_sp = scaled_err(sp.sol(ts).T, ysref, rtol, atol)
    compare_with_scipy(f"{name} {NAMES[method]} rtol={rtol:g} atol={atol:g} (dense max "
                       f"err/tol {e_dense:.3g}, scipy's {e_dense_sp:.3g})", r, sp, e_end,
                       e_end_sp)
    # accuracy: the global error of a code at this tolerance is the tolerance times the
    # problem's error amplification, which scipy's method at the same tolerance measures;
    # we allow that, doubled, plus the tolerance itself (Van der Pol's fast jumps amplify a
    # local error by ~100 in BDF's dense output)
    assert e_end <= 2.0 * e_end_sp + 1.0
    assert e_dense <= 2.0 * e_dense_sp + 1.0
    if method == RADAU:
        assert e_end < 2.0            # order 5: the global error is of the tolerance's size
    assert r["t_hist"].size == s["n_steps"]


# ---- dense output ---------------------------------------------------------------------------
@pytest.mark.parametrize("method", [BDF, RADAU])
def test_dense_output_midpoints_and_ends(method):
    """Midpoints of every step against the reference; tq = t_new gives the step's end state
    exactly; tq = t_old gives the previous step's end to rounding."""
    z, sig, P, H = dummies()
    p = VDP
    rtol, atol = p["rtol"], p["atol"]
    ref = reference("vanderpol", p)
    W = I.make_work(2)
    S = np.zeros(1, I.STATE_DTYPE)
    y = np.array(p["y0"])
    f = np.empty(2)
    vdp.py_func(0.0, y, z, sig, P, H, f)
    h = K.initial_step(vdp, 0.0, y, f, 100.0, np.inf, rtol, atol, 1 if method == BDF else 3,
                       z, sig, P, H, W, S)
    (K.bdf_start if method == BDF else K.radau_start)(vdp, 0.0, y, f, h, z, sig, P, H, W, S)
    step = K.bdf_step if method == BDF else K.radau_step
    dense = I.bdf_dense if method == BDF else I.radau_dense
    t, ynew, out = 0.0, np.empty(2), np.empty(2)
    worst_mid, worst_old = 0.0, 0.0
    mids, ymids = [], []
    while t < 100.0:
        tn = step(vdp, t, y, 100.0, np.inf, rtol, atol, z, sig, P, H, W, S, ynew)
        assert tn > t
        assert S[0]["t_old"] == t and S[0]["t"] == tn
        dense(tn, W, S, out)
        assert np.array_equal(out, ynew)
        dense(t, W, S, out)
        worst_old = max(worst_old, scaled_err(out, y, rtol, atol))
        dense(0.5 * (t + tn), W, S, out)
        mids.append(0.5 * (t + tn))
        ymids.append(out.copy())
        t = tn
        y[:] = ynew
    ymids = np.array(ymids)
    yr = ref.sol(np.array(mids)).T
    worst_mid = scaled_err(ymids, yr, rtol, atol)
    sp = solve_ivp(python_rhs(vdp), (0.0, 100.0), p["y0"], method=NAMES[method], rtol=rtol,
                   atol=atol, dense_output=True)
    sp_mid = scaled_err(sp.sol(np.array(mids)).T, yr, rtol, atol)
    print(f"\ndense {NAMES[method]} VdP [0, 100]: {len(mids)} midpoints, err/tol {worst_mid:.3g}"
          f" (scipy's dense output at the same points {sp_mid:.3g}); at t_old {worst_old:.3g}")
    assert worst_mid <= 2.0 * sp_mid + 1.0
    # at t_old the interpolant passes through the previous solution (BDF: the polynomial
    # interpolates the past values; Radau: y_old itself)
    assert worst_old < 1e-6


# ---- restarts -------------------------------------------------------------------------------
def scipy_restarted(fun, method, y0, tf, rtol, atol, period):
    """scipy's solver restarted every ``period`` (a new solver, first_step = the last step
    size): what a restart costs when nothing is kept."""
    from scipy.integrate import BDF as SBDF, Radau as SRadau
    cls = SBDF if method == BDF else SRadau
    t, y, h = 0.0, np.array(y0, dtype=float), None
    c = dict(nfev=0, njev=0, nlu=0, steps=0)
    k = 1
    while t < tf:
        tb = min(tf, k * period)
        s = cls(fun, t, y, tb, rtol=rtol, atol=atol,
                first_step=None if h is None else min(h, tb - t))
        while s.status == "running":
            s.step()
            c["steps"] += 1
        assert s.status == "finished"
        for key in ("nfev", "njev", "nlu"):
            c[key] += getattr(s, key)
        t, y, h = s.t, s.y.copy(), s.h_abs
        k += 1
    return y, c


@pytest.mark.parametrize("method", [BDF, RADAU])
@pytest.mark.parametrize("problem", ["linear", "robertson"])
def test_restart_every_millisecond(problem, method):
    """A restart every 1e-3 (as at a controller tick) on [0, 1]: the Jacobian is kept (far
    fewer evaluations than restarts), the accuracy is that of the run without restarts or,
    where restarting at order 1 a thousand times accumulates error (BDF on Robertson's slow
    components), that of scipy restarted the same way; prints the cost of a restart against
    scipy restarted (a new solver at each tick)."""
    if problem == "linear":
        kw = dict(rhs=linear, y0=Y0_LIN, tf=1.0, rtol=1e-6, atol=1e-6, P=A_LIN.ravel())
        exact = scipy.linalg.expm(A_LIN * 1.0) @ Y0_LIN
    else:
        kw = dict(rhs=rober, y0=[1.0, 0.0, 0.0], tf=1.0, rtol=1e-6, atol=1e-10)
        exact = reference("robertson_1", dict(ROBER, tf=1.0)).y[:, -1]
    rtol, atol = kw["rtol"], kw["atol"]
    base = run(kw["rhs"], method, kw["y0"], kw["tf"], rtol, atol, P=kw.get("P"))
    rr = run(kw["rhs"], method, kw["y0"], kw["tf"], rtol, atol, period=1e-3, P=kw.get("P"))
    assert rr["t"] == kw["tf"]
    nres = rr["restarts"]
    assert nres == 999
    ysp, csp = scipy_restarted(python_rhs(kw["rhs"], kw.get("P")), method, kw["y0"], kw["tf"],
                               rtol, atol, 1e-3)
    e0 = scaled_err(base["y"], exact, rtol, atol)
    e1 = scaled_err(rr["y"], exact, rtol, atol)
    esp = scaled_err(ysp, exact, rtol, atol)
    s0, s1, n = base["S"], rr["S"], rr["n"]
    per = {k: (s1[k] - s0[k]) / nres for k in ("n_steps", "nfev", "nlu", "njev")}
    print(f"\nrestarts {problem} {NAMES[method]}: {nres} restarts; err/tol {e1:.3g} (without "
          f"restarts {e0:.3g}, scipy restarted {esp:.3g}); steps {s1['n_steps']} (without "
          f"{s0['n_steps']}; scipy restarted {csp['steps']}), nfev {s1['nfev']} ({s0['nfev']}; "
          f"scipy {csp['nfev']} + {n}x{csp['njev']} for J), njev {s1['njev']} ({s0['njev']}; "
          f"scipy {csp['njev']}), nlu {s1['nlu']} ({s0['nlu']}; scipy {csp['nlu']}), rejected "
          f"{s1['n_rejected']}; per restart: {per['n_steps']:.2f} steps, {per['nfev']:.2f} rhs "
          f"evaluations (incl. the f at the tick), {per['nlu']:.2f} LUs, {per['njev']:.4f} "
          f"Jacobians; scipy per restart: {csp['steps'] / (nres + 1):.2f} steps, "
          f"{(csp['nfev'] + n * csp['njev']) / (nres + 1):.2f} rhs evaluations, "
          f"{csp['nlu'] / (nres + 1):.2f} LUs, {csp['njev'] / (nres + 1):.2f} Jacobians")
    assert e1 <= 2.0 * esp + 1.0
    if not (problem == "robertson" and method == BDF):
        assert e1 < max(3.0 * e0, 1.0)
    assert s1["njev"] <= nres / 20
    assert csp["njev"] >= nres
    assert s1["nfev"] - n * s1["njev"] <= 1.5 * (csp["nfev"] + nres)
    # every segment ends exactly on its boundary
    th = rr["t_hist"]
    ticks = np.arange(1, 1000) * 1e-3
    assert np.all(np.isin(ticks, th))


def test_restart_keeps_jacobian_and_resets_state():
    z, sig, P, H = dummies()
    W = I.make_work(3)
    S = np.zeros(1, I.STATE_DTYPE)
    y = np.array([1.0, 0.0, 0.0])
    f = np.empty(3)
    rober.py_func(0.0, y, z, sig, P, H, f)
    S[0]["rtol"], S[0]["atol"] = 1e-6, 1e-10
    K.bdf_start(rober, 0.0, y, f, 1e-4, z, sig, P, H, W, S)
    assert S[0]["njev"] == 1 and S[0]["jac_current"] == 1    # the first start evaluates J
    J0 = W.J.copy()
    ynew = np.empty(3)
    t = 0.0
    for _ in range(30):
        t = K.bdf_step(rober, t, y, 1.0, np.inf, 1e-6, 1e-10, z, sig, P, H, W, S, ynew)
        y[:] = ynew
    assert S[0]["order"] > 1
    J1 = W.J.copy()
    rober.py_func(t, y, z, sig, P, H, f)
    K.bdf_start(rober, t, y, f, 2e-3, z, sig, P, H, W, S)
    s = S[0]
    assert s["order"] == 1 and s["n_equal_steps"] == 0 and s["lu_valid"] == 0
    assert s["jac_current"] == 0 and s["h_abs"] == 2e-3 and s["t"] == t
    assert np.array_equal(W.D[0], y) and np.array_equal(W.D[1], f * 2e-3)
    assert not W.D[2:].any()
    assert np.array_equal(W.J, J1)
    K.radau_start(rober, t, y, f, 2e-3, z, sig, P, H, W, S)
    assert np.array_equal(W.J, J1) and S[0]["jac_current"] == 0 and S[0]["sol_valid"] == 0
    assert S[0]["have_old"] == 0 and S[0]["lu_valid"] == 0
    assert J0.shape == J1.shape


# ---- t_bound and failure --------------------------------------------------------------------
@pytest.mark.parametrize("method", [BDF, RADAU])
def test_never_past_t_bound(method):
    z, sig, P, H = dummies()
    step = K.bdf_step if method == BDF else K.radau_step
    start = K.bdf_start if method == BDF else K.radau_start
    W = I.make_work(1)
    S = np.zeros(1, I.STATE_DTYPE)
    y = np.array([0.0])
    f = np.empty(1)
    scalar.py_func(0.0, y, z, sig, P, H, f)
    start(scalar, 0.0, y, f, 1e-3, z, sig, P, H, W, S)
    ynew = np.empty(1)
    t = 0.0
    bounds = [0.0123, 0.5, 0.50000001, 2.0, 2.0 + 1e-13, 7.3]
    for tb in bounds:
        while t < tb:
            tn = step(scalar, t, y, tb, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
            assert t < tn <= tb
            t = tn
            y[:] = ynew
        assert t == tb
    # max_step caps the step
    while t < 8.0:
        tn = step(scalar, t, y, 8.0, 0.01, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
        assert tn - t <= 0.01 * (1 + 1e-12)
        t = tn
        y[:] = ynew
    assert abs(y[0] - scalar_exact(8.0)) < 1e-5


@pytest.mark.parametrize("method", [BDF, RADAU])
def test_failure_returns_t(method):
    """An rhs that is NaN beyond t = 0.5: every attempt from 0.5 fails to converge, the step
    size halves down to ten ulps and the step returns t itself, leaving ynew alone."""
    z, sig, P, H = dummies()
    step = K.bdf_step if method == BDF else K.radau_step
    start = K.bdf_start if method == BDF else K.radau_start
    W = I.make_work(1)
    S = np.zeros(1, I.STATE_DTYPE)
    y = np.array([1.0])
    f = np.empty(1)
    nan_after_half.py_func(0.5, y, z, sig, P, H, f)
    start(nan_after_half, 0.5, y, f, 0.1, z, sig, P, H, W, S)
    ynew = np.array([-7.0])
    assert step(nan_after_half, 0.5, y, 0.5, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S,
                ynew) == 0.5                 # t_bound == t: no step
    assert S[0]["nfev"] == S[0]["njev"] == 1 and ynew[0] == -7.0     # the start's J only
    tn = step(nan_after_half, 0.5, y, 1.0, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
    assert tn == 0.5
    assert ynew[0] == -7.0
    assert S[0]["h_abs"] < 10 * abs(np.nextafter(0.5, 1.0) - 0.5)
    assert S[0]["n_rejected"] > 40
    # integrating towards it from below stops short of 0.5, by failure, not by a NaN state
    S = np.zeros(1, I.STATE_DTYPE)
    y = np.array([1.0])
    nan_after_half.py_func(0.0, y, z, sig, P, H, f)
    start(nan_after_half, 0.0, y, f, 0.01, z, sig, P, H, W, S)
    t = 0.0
    for _ in range(100000):
        tn = step(nan_after_half, t, y, 1.0, np.inf, 1e-6, 1e-6, z, sig, P, H, W, S, ynew)
        if tn == t:
            break
        t = tn
        y[:] = ynew
    assert tn == t and t <= 0.5 and t > 0.5 - 1e-6
    assert np.isfinite(y[0]) and abs(y[0] - np.exp(-t)) < 1e-5


# ---- the same text as plain Python -----------------------------------------------------------
@pytest.mark.parametrize("method", [BDF, RADAU])
def test_plain_python_run_matches_compiled(method):
    from blocksim.engine.run.pymode import python_module
    mod = python_module(I.__file__, "blocksim.engine.run._implicit_python")
    assert not hasattr(mod.bdf_step, "py_func")     # really uncompiled
    z, sig, P, H = dummies()
    results = []
    for M, rhs in ((K, scalar), (mod, scalar.py_func)):
        W = M.make_work(1)
        S = np.zeros(1, M.STATE_DTYPE)
        y = np.array([0.0])
        f = np.empty(1)
        getattr(rhs, "py_func", rhs)(0.0, y, z, sig, P, H, f)
        h = M.initial_step(rhs, 0.0, y, f, 1.0, np.inf, 1e-8, 1e-8, 1 if method == BDF else 3,
                           z, sig, P, H, W, S)
        (M.bdf_start if method == BDF else M.radau_start)(rhs, 0.0, y, f, h, z, sig, P, H,
                                                          W, S)
        step = M.bdf_step if method == BDF else M.radau_step
        dense = M.bdf_dense if method == BDF else M.radau_dense
        t, ynew, out = 0.0, np.empty(1), np.empty(1)
        while t < 1.0:
            tn = step(rhs, t, y, 1.0, np.inf, 1e-8, 1e-8, z, sig, P, H, W, S, ynew)
            assert tn > t
            t = tn
            y[:] = ynew
        dense(0.999, W, S, out)
        results.append((t, y[0], out[0], S[0]["n_steps"], S[0]["nfev"], S[0]["njev"],
                        S[0]["nlu"], M.spectral_radius(W, 5)))
    a, b = results
    assert a[0] == b[0] and a[3:7] == b[3:7]
    np.testing.assert_allclose(a[1:3], b[1:3], rtol=1e-12)
    assert abs(a[7] - b[7]) <= 1e-12 * abs(a[7])


# ---- as the loop calls them: rhs a first-class function value ------------------------------
def test_kernels_with_first_class_rhs():
    """The loop passes rhs as a numba first-class function (FunctionType(SIG_RHS)), not as a
    dispatcher: the kernels compile and give the same numbers that way."""
    z, sig, P, H = dummies()
    W = I.make_work(2)
    S = np.zeros(1, I.STATE_DTYPE)
    ft = numba.types.FunctionType(SIG_RHS)

    @numba.njit(numba.float64(ft, numba.int64, numba.typeof(W), numba.typeof(S),
                              numba.typeof(H)))
    def drive(rhs, method, W, S, H):
        z = np.zeros(1)
        y = np.array([2.0, 0.0])
        f = np.empty(2)
        ynew = np.empty(2)
        I.call_f(rhs, 0.0, y, z, z, z, H, f)
        h = I.initial_step(rhs, 0.0, y, f, 10.0, np.inf, 1e-6, 1e-6, 1 + 2 * method, z, z, z,
                           H, W, S)
        if method == 0:
            I.bdf_start(rhs, 0.0, y, f, h, z, z, z, H, W, S)
        else:
            I.radau_start(rhs, 0.0, y, f, h, z, z, z, H, W, S)
        t = 0.0
        while t < 10.0:
            if method == 0:
                tn = I.bdf_step(rhs, t, y, 10.0, np.inf, 1e-6, 1e-6, z, z, z, H, W, S, ynew)
            else:
                tn = I.radau_step(rhs, t, y, 10.0, np.inf, 1e-6, 1e-6, z, z, z, H, W, S, ynew)
            if tn == t:
                break
            t = tn
            y[:] = ynew
        return y[0]

    for method in (BDF, RADAU):
        S[0] = np.zeros(1, I.STATE_DTYPE)[0]
        y_fc = drive(vdp.dispatcher, method, W, S, H)
        n_fc = S[0]["n_steps"]
        r = run(vdp, method, [2.0, 0.0], 10.0, 1e-6, 1e-6)
        assert n_fc == r["S"]["n_steps"]
        assert abs(y_fc - r["y"][0]) <= 1e-9 * abs(r["y"][0])

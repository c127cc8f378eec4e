"""The compiled kernels (engine/kernels.py) of the built-in blocks against their Python callbacks.

Every block type of nonlinear, continuous, discrete, delay, sinks, motor, friction (except the
expression-based friction_expr), control and rfpt: its kernels, jitted with numba, must compute
what the interpreted callbacks compute (to 1e-12 relative), for several parameter sets, random
inputs and states, size-1 broadcasting, limits active and inactive, every mode and choice.
"""

import numpy as np
import pytest

from blocksim.blocks import continuous, control, delay, discrete, friction, motor, nonlinear, rfpt, sinks
from blocksim.blocks.continuous import Integrator, StateSpace, TransferFunction
from blocksim.blocks.control import DCMotorInverse, PDTracking, PIDTracking
from blocksim.blocks.delay import TimeDelay, VariableDelay
from blocksim.blocks.discrete import Clock, SampleHold, UnitDelay
from blocksim.blocks.friction import DahlFriction, KarnoppFriction, LinearDrag, LuGreFriction, TissueFriction
from blocksim.blocks.motor import DCMotor, Inertia
from blocksim.blocks.nonlinear import DeadZone, Saturation, Sigma2, SigmaSat
from blocksim.blocks.rfpt import RFPTDeformer
from blocksim.blocks.sinks import Scope
from blocksim.engine.run.history import History
from blocksim.engine.block.kernels import Kernel, history_at, history_span
from blocksim.engine.block.registry import classes_in
from blocksim.engine.testing import instantiate, jit_kernel, kernel_derivatives, kernel_of, kernel_outputs, kernel_state_outputs, kernel_update

TOL = dict(rtol=1e-12, atol=1e-14)
E = np.zeros(0)
PARTS = ("outputs", "derivatives", "update", "zero_crossings", "select_modes")


def rng(seed=0):
    return np.random.default_rng(seed)


def arr(v):
    return np.atleast_1d(np.asarray(v, dtype=float))


# ---- comparing a kernel with its callback ---------------------------------------------------
def check_outputs(blk, p, *u, t=0.0, x=None, z=None):
    """Kernel outputs == Python outputs; returns the outputs (for non-triviality checks)."""
    xv = E if x is None else arr(x)
    zv = E if z is None else arr(z)
    ref = blk.outputs(t, xv.copy(), zv.copy(), tuple(arr(v) for v in u), p)
    got = kernel_outputs(blk, *u, t=t, x=xv, z=zv)
    assert len(got) == len(ref) == len(blk.outputs_)
    for g, r, o in zip(got, ref, blk.outputs_):
        r = np.broadcast_to(np.asarray(r, dtype=float).reshape(-1), (blk.sizes[o.name],))
        np.testing.assert_allclose(g, r, **TOL)
    k, _ = kernel_of(blk)
    if k.state_outputs is not None:     # the state ports alone, and nothing else
        so = kernel_state_outputs(blk, t=t, x=xv, z=zv)
        for s, r, o in zip(so, ref, blk.outputs_):
            if o.depends_on == ():
                r = np.broadcast_to(np.asarray(r, dtype=float).reshape(-1),
                                    (blk.sizes[o.name],))
                np.testing.assert_allclose(s, r, **TOL)
            else:
                assert np.isnan(s).all(), f"state_outputs wrote {o.name}"
    return got


def check_derivatives(blk, p, x, *u, t=0.0, z=None):
    zv = E if z is None else arr(z)
    ref = blk.derivatives(t, arr(x), zv.copy(), tuple(arr(v) for v in u), p)
    got = kernel_derivatives(blk, x, *u, t=t, z=zv)
    np.testing.assert_allclose(got, ref, **TOL)
    return got


def check_update(blk, p, x, z, *u, t=0.0, fired=()):
    rx, rz = blk.update(t, arr(x).copy() if np.size(x) else E, arr(z).copy() if np.size(z)
                        else E, tuple(arr(v) for v in u), p, fired)
    gx, gz = kernel_update(blk, x if np.size(x) else E, z if np.size(z) else E, *u, t=t,
                           fired=fired)
    np.testing.assert_allclose(gx, np.asarray(rx, dtype=float).reshape(-1), **TOL)
    np.testing.assert_allclose(gz, np.asarray(rz, dtype=float).reshape(-1), **TOL)
    return gx, gz


def check_zero_crossings(blk, p, *u, t=0.0, x=None, z=None):
    k, kp = kernel_of(blk)
    xv = E if x is None else arr(x)
    zv = E if z is None else arr(z)
    uu = tuple(arr(v) for v in u)
    ref = blk.zero_crossings(t, xv.copy(), zv.copy(), uu, p)
    g = np.full(blk.n_zero_crossings, np.nan)
    jit_kernel(k.zero_crossings)(float(t), xv.copy(), zv.copy(), uu, kp, g)
    np.testing.assert_allclose(g, ref, **TOL)
    return g


def check_select_modes(blk, p, *u, t=0.0, x=None, z=None, crossed=None):
    k, kp = kernel_of(blk)
    xv = E if x is None else arr(x)
    zv = E if z is None else arr(z)
    uu = tuple(arr(v) for v in u)
    c = None if crossed is None else np.asarray(crossed, dtype=np.int64)
    ref = blk.select_modes(t, xv.copy(), zv.copy(), uu, p, c)
    got = zv.copy()
    cc = np.zeros(blk.n_zero_crossings, np.int64) if c is None else c.copy()
    jit_kernel(k.select_modes)(float(t), xv.copy(), got, uu, kp, cc, c is None)
    np.testing.assert_array_equal(got, np.asarray(ref, dtype=float))
    return got


def modes(r, n):
    return r.choice([-1.0, 0.0, 1.0], size=n)


def crossings(r, n):
    return r.choice([-1, 0, 1], size=n).astype(np.int64)


# ---- coverage ---------------------------------------------------------------------------------
COVERED = {Saturation, SigmaSat, Sigma2, DeadZone, Integrator, TransferFunction, StateSpace,
           Clock, SampleHold, UnitDelay, TimeDelay, VariableDelay, Scope, DCMotor, Inertia,
           TissueFriction, LinearDrag, DahlFriction, LuGreFriction, KarnoppFriction,
           PDTracking, PIDTracking, DCMotorInverse, RFPTDeformer}


def test_every_block_of_these_modules_is_covered():
    classes = set()
    for mod in (nonlinear, continuous, discrete, delay, sinks, motor, friction, control, rfpt):
        classes |= set(classes_in(mod))
    classes -= {friction.FrictionExpr}          # the expression kernels live elsewhere
    assert classes == COVERED


def test_kernel_functions_are_plain_module_functions():
    """Plain (undecorated) functions, importable by ``module.name``; the same functions for
    any numeric parameter values (a sweep reuses the compiled code)."""
    cases = [
        (Saturation, {"u": 2, "y": 2}, dict(upper=2.0, lower=-1.0), dict(upper=5.0, lower=0.0)),
        (Integrator, {"u": 1, "y": 1}, dict(limits=True, upper=1.0), dict(limits=True, upper=3)),
        (TransferFunction, {}, dict(num=[1, 2], den=[1, 3, 2]), dict(num=[4, 1], den=[2, 3, 7])),
        (RFPTDeformer, {"desired": 1, "response": 1, "previous": 1, "y": 1},
         dict(Kc=1e8), dict(Kc=3.0)),
        (KarnoppFriction, {}, dict(Fc=1.0), dict(Fc=2.0)),
    ]
    for cls, sizes, v1, v2 in cases:
        b1, _ = instantiate(cls, sizes, **v1)
        b2, _ = instantiate(cls, sizes, **v2)
        k1, k2 = b1.kernel(), b2.kernel()
        for part in PARTS:
            f = getattr(k1, part)
            assert f is getattr(k2, part)
            if f is not None:
                assert not hasattr(f, "py_func")
                mod = __import__(f.__module__, fromlist=[f.__name__])
                assert getattr(mod, f.__name__) is f
        assert not np.array_equal(b1.kernel_params(b1.params), b2.kernel_params(b2.params))


# ---- nonlinear ----------------------------------------------------------------------------
TWO_BP_CASES = [
    (Saturation, 4, dict()),
    (Saturation, 3, dict(upper=[1.0, 2.0, 0.5], lower=[-1.0, 0.0, -3.0])),
    (Saturation, 3, dict(upper=[1.0, 2.0, 0.5], lower=-0.25)),
    (Saturation, 2, dict(upper=np.inf, lower=-0.3)),
    (SigmaSat, 5, dict()),
    (DeadZone, 4, dict()),
    (DeadZone, 3, dict(upper=[0.5, 1.0, 0.1], lower=[-0.5, 0.2, -2.0])),
]


@pytest.mark.parametrize("zc", [True, False])
@pytest.mark.parametrize("cls,n,vals", TWO_BP_CASES)
def test_two_breakpoint_blocks(cls, n, vals, zc):
    r = rng(n)
    blk, p = instantiate(cls, {"u": n, "y": n}, zero_crossing=zc, **vals)
    upper, lower = blk._limits(p)
    hit = set()
    for trial in range(12):
        u = 3.0 * r.standard_normal(n)
        if trial == 0:       # exactly on the breakpoints
            u = np.broadcast_to(np.where(np.arange(n) % 2, lower, upper), (n,)).copy()
            u[~np.isfinite(u)] = 0.0
        z = modes(r, n) if zc else None
        (y,) = check_outputs(blk, p, u, z=z)
        hit |= {int(m) for m in (z if zc else blk._mode_of(u, upper, lower))}
        if zc:
            check_zero_crossings(blk, p, u, z=z)
            check_select_modes(blk, p, u, z=z)
            check_select_modes(blk, p, u, z=z, crossed=crossings(r, 2 * n))
    assert hit == {-1, 0, 1} or cls is Saturation and np.isinf(upper)
    # size-1 input broadcast to vector limits (the interpreted block broadcasts it)
    if np.size(upper) > 1:
        for u1 in (-5.0, 0.3, 5.0):
            check_outputs(blk, p, [u1], z=modes(r, n) if zc else None)
            if zc:
                check_zero_crossings(blk, p, [u1], z=np.zeros(n))
                check_select_modes(blk, p, [u1], z=np.zeros(n))


def test_two_breakpoint_select_modes_every_crossing_combination():
    n = 9
    blk, p = instantiate(Saturation, {"u": n, "y": n}, upper=2.0, lower=-1.0)
    cr = np.array([[a, b] for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=np.int64)
    crossed = np.concatenate([cr[:, 0], cr[:, 1]])
    for z0 in (-1.0, 0.0, 1.0):
        got = check_select_modes(blk, p, np.linspace(-3, 3, n), z=np.full(n, z0),
                                 crossed=crossed)
        assert set(got) == {-1.0, 0.0, 1.0}


@pytest.mark.parametrize("n", [1, 6])
def test_sigma2(n):
    blk, p = instantiate(Sigma2, {"u": n, "y": n})
    for u in (rng(1).standard_normal(n) * 10, -np.ones(n), np.zeros(n)):
        check_outputs(blk, p, u)


# ---- continuous ---------------------------------------------------------------------------
INTEGRATOR_CASES = [
    ({"u": 1, "y": 1}, dict()),
    ({"u": 3, "y": 3}, dict(initial=[0.1, -0.2, 0.3])),
    ({"u": 3, "y": 3}, dict(limits=True, upper=1.0, lower=-0.5)),
    ({"u": 3, "y": 3}, dict(initial=[0.1, 0.2, 0.3], limits=True, upper=[1.0, 2.0, 0.5],
                           lower=[-1.0, 0.0, -3.0])),
    ({"u": 2, "x0": 2, "y": 2}, dict(reset=True)),
    ({"u": 3, "x0": 3, "y": 3}, dict(initial=[0.0, 0.5, 0.2], limits=True,
                                     upper=[1.0, 2.0, 0.5], lower=-0.5, reset=True)),
    ({"u": 2, "x0": 2, "y": 2}, dict(limits=True, upper=np.inf, lower=-1.0, reset=True)),
]


@pytest.mark.parametrize("sizes,vals", INTEGRATOR_CASES)
def test_integrator(sizes, vals):
    r = rng(len(vals))
    blk, p = instantiate(Integrator, sizes, **vals)
    n = blk.n
    k = blk.kernel()
    assert (k.update is not None) == bool(p.reset)
    assert (k.zero_crossings is not None) == bool(p.limits)
    moving = 0
    for trial in range(10):
        x = 2.0 * r.standard_normal(n)
        z = modes(r, n) if p.limits else E
        uin = [r.standard_normal(n)]
        if p.reset:
            uin.append(3.0 * r.standard_normal(n))
        check_outputs(blk, p, *uin, x=x, z=z)
        d = check_derivatives(blk, p, x, *uin, z=z)
        moving += np.count_nonzero(d)
        # size-1 input broadcast over the state
        check_derivatives(blk, p, x, [uin[0][0]], *uin[1:], z=z)
        if p.limits:
            check_zero_crossings(blk, p, *uin, x=x, z=z)
            check_zero_crossings(blk, p, [-0.7], *uin[1:], x=x, z=z)
            hi = np.broadcast_to(p.upper, (n,))
            lo = np.broadcast_to(p.lower, (n,))
            xa = np.where(np.arange(n) % 2, lo, hi)     # at the limits, pushing out or in
            xa = np.where(np.isfinite(xa), xa, 0.0)
            for du in (np.ones(n), -np.ones(n), r.standard_normal(n)):
                uu = [du] + uin[1:]
                check_select_modes(blk, p, *uu, x=xa, z=z)
                check_select_modes(blk, p, *uu, x=x, z=z)
                check_select_modes(blk, p, *uu, x=xa, z=z, crossed=crossings(r, 2 * n))
        if p.reset:
            for fired in ((True,), (False,)):
                gx, _ = check_update(blk, p, x, z, *uin, fired=fired)
            check_update(blk, p, x, z, uin[0], [uin[1][0]], fired=(True,))   # size-1 x0
    assert moving >= 3


def test_integrator_select_modes_every_transition():
    n = 8
    blk, p = instantiate(Integrator, {"u": n, "y": n}, limits=True, upper=1.0, lower=-1.0,
                         initial=0.0)
    du = np.array([1, -1] * 4, dtype=float)
    x = np.zeros(n)
    for z0 in (-1.0, 0.0, 1.0):
        for chi in (-1, 0, 1):
            for clo in (-1, 0, 1):
                crossed = np.concatenate([np.full(n, chi), np.full(n, clo)])
                check_select_modes(blk, p, du, x=x, z=np.full(n, z0), crossed=crossed)


TF_CASES = [
    dict(),
    dict(num=[2.0, 3.0], den=[1.0, 4.0, 5.0]),
    dict(num=[1.0, 2.0, 3.0], den=[2.0, 3.0, 4.0]),                 # biproper
    dict(num=[0.0, 1.5, -2.0], den=[0.0, 0.0, 3.0, 2.0, 1.0]),      # leading zeros
    dict(num=[1.0, -1.0, 0.5, 2.0], den=[0.5, 1.0, -2.0, 3.0, 4.0]),
    dict(num=3.0, den=2.0),                                          # pure gain
]


@pytest.mark.parametrize("vals", TF_CASES)
def test_transfer_function(vals):
    r = rng(7)
    blk, p = instantiate(TransferFunction, **vals)
    for _ in range(8):
        x = r.standard_normal(blk.order)
        u = r.standard_normal(1)
        (y,) = check_outputs(blk, p, u, x=x)
        assert y[0] != 0
        if blk.order:
            check_derivatives(blk, p, x, u)
        else:
            assert blk.kernel().derivatives is None


SS_CASES = [
    dict(A=[[0, 1], [-2, -3]], B=[0, 1], C=[[1, 0]]),                     # B row -> column
    dict(A=[[0, 1], [-2, -3]], B=[[0], [1]], C=[[1, 2]], D=[[0.5]], x0=[1, -1]),
    dict(A=[[-1, 2, 0], [0.5, -3, 1], [1, 1, -2]], B=[[1, 0], [0, 2], [1, -1]],
         C=[[1, 0, 1], [0, 1, 0], [2, -1, 3]], D=[[0, 1], [1, 0], [0.5, 0.5]]),
    dict(A=[[-1, 2, 0], [0.5, -3, 1], [1, 1, -2]], B=[[1, 0], [0, 2], [1, -1]],
         C=[[1, 0, 1], [0, 1, 0]]),
    dict(A=[[-4.0]], B=[[2.0]], C=[[3.0]], D=[[1.0]], x0=0.5),
]


@pytest.mark.parametrize("vals", SS_CASES)
def test_state_space(vals):
    r = rng(11)
    blk, p = instantiate(StateSpace, **vals)
    for _ in range(8):
        x = r.standard_normal(blk.n)
        u = r.standard_normal(blk.m)
        check_outputs(blk, p, u, x=x)
        check_derivatives(blk, p, x, u)


# ---- discrete, sinks ----------------------------------------------------------------------
def test_event_sources_and_scope_have_empty_kernels():
    for blk, _ in (instantiate(Clock, period=0.1), instantiate(Clock, period=2, offset=1),
                   instantiate(Scope, {"u": 3}), instantiate(Scope, {"u": 1}, name="s")):
        k = blk.kernel()
        assert isinstance(k, Kernel)
        assert all(getattr(k, part) is None for part in PARTS)


@pytest.mark.parametrize("n,initial", [(1, 0.0), (3, [1.0, 2.0, 3.0]), (4, 2.5)])
def test_samphold_and_unit_delay(n, initial):
    r = rng(n)
    s, ps = instantiate(SampleHold, {"u": n, "y": n}, initial=initial)
    d, pd = instantiate(UnitDelay, {"u": n, "y": n}, initial=initial)
    z0 = d.initial_discrete_state(pd)
    for _ in range(4):
        u = r.standard_normal(n)
        check_outputs(s, ps, u)
        check_outputs(d, pd, u, z=z0)
        z = r.standard_normal(n)
        check_outputs(d, pd, u, z=z)
        for fired in ((True,), ()):
            _, gz = check_update(d, pd, E, z, u, fired=fired)
            np.testing.assert_array_equal(gz, u)


# ---- delays -----------------------------------------------------------------------------------
def to_H(hists):
    """The engine's history layout (engine/kernels.py) of a list of History objects."""
    L = len(hists)
    K = max([len(h.t0) for h in hists] + [1])
    W = max((1 if h.pc else 4) * h.size for h in hists)
    t0, t1 = np.zeros((L, K)), np.zeros((L, K))
    vals = np.zeros((L, K, W))
    meta = np.zeros((L, 5), dtype=np.int64)
    fmeta = np.zeros((L, 2))
    for i, h in enumerate(hists):
        n = len(h.t0)
        nodes = 1 if h.pc else 4
        t0[i, :n] = h.t0
        if not h.pc:
            t1[i, :n] = h.t1
        vals[i, :n, :nodes * h.size] = h.vals[:n].reshape(n, nodes * h.size)
        meta[i] = (h.start, n, h._hint, h.size, 1 if h.pc else 0)
        fmeta[i] = (np.inf if h.max_delay is None else h.max_delay, h.ttol)
    return (t0, t1, vals, meta, fmeta)


def f_sig(t):
    return np.array([np.sin(3 * t) + 2.0, t * t - 1.0, np.cos(t) * 4.0])


def make_histories():
    """[piecewise constant (size 2), continuous (size 3), empty pc (size 2), continuous
    pruned (size 3, start > 0, compacted), pc size 3]"""
    a = History(2, True, None, capacity=4)
    for k, t in enumerate([0.0, 0.1, 0.25, 0.25, 0.4, 0.7, 0.7000000000001, 1.0, 1.3]):
        a.append_value(t, np.array([k + 1.0, -2.0 * k]))
    b = History(3, False, None, capacity=4)
    edges = [0.0, 0.05, 0.2, 0.2, 0.45, 0.5, 0.8, 1.1, 1.2]    # one zero-length segment
    for t0, t1 in zip(edges[:-1], edges[1:]):
        b.append_segment(t0, t1, *(f_sig(t0 + s * (t1 - t0)) for s in (0, 1 / 3, 2 / 3, 1)))
    c = History(2, True, 0.5)
    d = History(3, False, 0.3, capacity=4)
    for k in range(40):
        t0, t1 = 0.05 * k, 0.05 * (k + 1)
        d.append_segment(t0, t1, *(f_sig(t0 + s * (t1 - t0)) for s in (0, 1 / 3, 2 / 3, 1)))
        d.prune(t1)
    assert d.start > 0
    e = History(3, True, None)
    for k in range(6):
        e.append_value(0.3 * k, f_sig(0.3 * k))
    return [a, b, c, d, e]


def query_times(h):
    ts = [-1.0, -1e-11, 0.0, 5e-11, 2e-10, 1e9]
    for k in range(h.start, len(h.t0)):
        t = h.t0[k]
        ts += [t, t - 0.5e-10, t - 2e-10, t + 1e-13, t + 1e-3]
        if not h.pc:
            ts += [h.t1[k], h.t1[k] + 0.02]
    if len(h):
        ts += list(np.linspace(h.t_start, h.t_end + 0.1, 37))
    return ts


def test_history_at_and_span_mirror_history():
    hists = make_histories()
    H = to_H(hists)
    for line, h in enumerate(hists):
        first, last = history_span(H, line)
        if len(h):
            assert (first, last) == (h.t_start, h.t_end)
        else:
            assert first == np.inf and last == -np.inf
        nonempty = 0
        for tq in query_times(h) + list(rng(line).uniform(-0.1, 2.5, 40)):
            out = np.full(h.size, np.nan)
            try:
                ref = h.at(tq)
            except LookupError:
                # older than the kept window: the interpreted engine raises; the kernel
                # reads "before the start" (documented in the report)
                assert not history_at(H, line, tq, out)
                continue
            ok = history_at(H, line, tq, out)
            assert ok == (ref is not None), (line, tq)
            if ref is None:
                assert np.all(np.isnan(out))        # nothing written
            else:
                nonempty += 1
                np.testing.assert_allclose(out, ref, **TOL)
        assert nonempty or not len(h)


@pytest.mark.parametrize("initial", [[7.0, 8.0, 9.0], -3.0])
def test_time_delay(initial):
    hists = make_histories()
    H = to_H(hists)
    for line in (1, 3, 4):                # size-3 histories
        h = hists[line]
        blk, p = instantiate(TimeDelay, {"u": 3, "y": 3}, delay=0.15, initial=initial)
        seen_initial = seen_past = 0
        for t in [tq + 0.15 for tq in query_times(h)]:
            u = np.array([1e3, 2e3, 3e3])
            try:
                (ref,) = blk.outputs(t, E, E, (u,), p, (h,))
            except LookupError:
                continue
            (got,) = kernel_outputs(blk, u, t=t, H=H, lines=(line,))
            np.testing.assert_allclose(got, np.broadcast_to(ref, (3,)), **TOL)
            if np.array_equal(got, np.broadcast_to(np.asarray(initial, float), (3,))):
                seen_initial += 1
            else:
                seen_past += 1
        assert seen_past > 10 and (seen_initial > 0 or line == 3)


@pytest.mark.parametrize("initial", [[7.0, 8.0, 9.0], -3.0])
def test_variable_delay(initial):
    hists = make_histories()
    H = to_H(hists)
    empty = History(3, True, 1.0)
    Hs = [(H, (1,), hists[1]), (H, (3,), hists[3]), (H, (4,), hists[4]),
          (to_H([hists[0], empty]), (1,), empty)]
    r = rng(3)
    for HH, lines, h in Hs:
        blk, p = instantiate(VariableDelay, {"u": 3, "delay": 1, "y": 3}, max_delay=0.6,
                             initial=initial)
        kinds = set()
        ts = [0.0, 0.3, 0.7, 1.0, 1.2, 1.25, 2.0, 5.0] + list(r.uniform(0, 2.5, 20))
        if len(h):
            ts += [tk + 0.2 for tk in h.t0[h.start:]]
        for t in ts:
            for d in (-0.5, 0.0, 1e-12, 0.05, 0.2, 0.6, 3.0, r.uniform(0, 0.7)):
                u = r.standard_normal(3) * 100
                try:
                    (ref,) = blk.outputs(t, E, E, (u, np.array([d])), p, (h,))
                except LookupError:
                    continue
                (got,) = kernel_outputs(blk, u, [d], t=t, H=HH, lines=lines)
                ref = np.broadcast_to(ref, (3,))
                np.testing.assert_allclose(got, ref, **TOL)
                kinds.add("u" if np.array_equal(ref, u) else
                          "initial" if np.array_equal(ref, np.broadcast_to(
                              np.asarray(initial, float), (3,))) else "past")
        assert kinds == ({"u", "initial"} if not len(h) else
                         {"u", "past"} if h.start else {"u", "initial", "past"})


# ---- motor --------------------------------------------------------------------------------
@pytest.mark.parametrize("vals", [dict(), dict(R=2.0, L=0.1, Theta=0.02, b=0.3, K=0.05, m=1.0,
                                               g=9.81, S=0.5, nu=2.0)])
def test_dc_motor(vals):
    r = rng(5)
    blk, p = instantiate(DCMotor, **vals)
    for _ in range(10):
        x = r.standard_normal(3) * [3.0, 5.0, 0.1]
        U, Q = r.standard_normal(1) * 10, r.standard_normal(1) * 0.1
        check_outputs(blk, p, U, Q, x=x)
        check_derivatives(blk, p, x, U, Q)


def test_inertia():
    r = rng(6)
    for I in (0.5, 3e-3):
        blk, p = instantiate(Inertia, I=I, q0=1.0)
        for _ in range(5):
            x, T = r.standard_normal(2), r.standard_normal(1)
            check_outputs(blk, p, T, x=x)
            check_derivatives(blk, p, x, T)


# ---- friction -----------------------------------------------------------------------------
@pytest.mark.parametrize("n", [1, 4])
def test_static_friction_laws(n):
    r = rng(n)
    cases = [(TissueFriction, dict()), (TissueFriction, dict(Aw=10, Bw=1.5, Cw=5, Dw=0.7,
                                                             nu=0.5, S=0.2)),
             (LinearDrag, dict()), (LinearDrag, dict(C=3.0, nu=2.0, S=0.5))]
    for cls, vals in cases:
        blk, p = instantiate(cls, {"qd": n, "Q": n, "F": n}, **vals)
        for scale in (0.1, 2.0, 40.0):
            check_outputs(blk, p, r.standard_normal(n) * scale)
        check_outputs(blk, p, np.zeros(n))


@pytest.mark.parametrize("alpha", [1.0, 0.5, 2.5])
def test_dahl(alpha):
    r = rng(int(alpha * 10))
    blk, p = instantiate(DahlFriction, sigma0=1e3, Fc=2.0, alpha=alpha, nu=0.5, S=0.4)
    for qd in (-3.0, -0.01, 0.0, 0.02, 5.0):
        for phi in (-3.0, -2.0, -0.5, 0.0, 1.0, 2.0, 4.0):
            check_outputs(blk, p, [qd], x=[phi])
            check_derivatives(blk, p, [phi], [qd])
    check_derivatives(blk, p, r.standard_normal(1), r.standard_normal(1))


@pytest.mark.parametrize("vals", [dict(), dict(sigma0=1e3, sigma1=5.0, sigma2=0.0, Fc=0.5,
                                               Fs=2.0, vs=0.1, nu=0.5, S=0.4)])
def test_lugre(vals):
    r = rng(9)
    blk, p = instantiate(LuGreFriction, **vals)
    for _ in range(12):
        qd = r.standard_normal(1) * r.choice([1e-3, 0.1, 5.0])
        x = r.standard_normal(1) * 1e-5
        check_outputs(blk, p, qd, x=x)
        check_derivatives(blk, p, x, qd)
    check_outputs(blk, p, [0.0], x=[1e-5])


@pytest.mark.parametrize("applied", [False, True])
def test_karnopp(applied):
    blk, p = instantiate(KarnoppFriction, Fc=1.0, Fs=1.5, Fv=0.3, dv=1e-2, nu=0.5, S=0.4,
                         applied_force=applied)
    for qd in (-1.0, -0.05, -0.04, 0.0, 0.01, 0.05, 2.0):
        for z in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)):
            for fa in (-3.0, -1.2, -0.5, 0.0, 1.0, 1.2, 2.0):
                u = [[qd], [fa]] if applied else [[qd]]
                check_outputs(blk, p, *u, z=z)
                if not applied:
                    break
            check_zero_crossings(blk, p, *u, z=z)
            check_select_modes(blk, p, *u, z=z)
            for c in ((1, 0), (-1, 1), (0, -1), (0, 0)):
                check_select_modes(blk, p, *u, z=z, crossed=c)


# ---- control -------------------------------------------------------------------------------
@pytest.mark.parametrize("L", [2.0, 0.7])
def test_tracking_policies(L):
    r = rng(int(L * 10))
    for cls, k in ((PDTracking, 5), (PIDTracking, 6)):
        names = [i.name for i in cls("b", instantiate(cls)[1]).inputs]
        for n, one in ((1, ()), (3, ()), (3, (0, 3)), (3, (1, 2, 4))):
            sizes = {nm: (1 if i in one else n) for i, nm in enumerate(names)}
            sizes["qdd_des"] = n
            blk, p = instantiate(cls, sizes, Lambda=L)
            u = [r.standard_normal(sizes[nm]) for nm in names]
            (y,) = check_outputs(blk, p, *u)
            assert y.size == n and np.all(y != 0)
        assert len(names) == k


@pytest.mark.parametrize("vals", [dict(), dict(R=2.0, K=0.05, Theta=0.02, b=0.3, m=1.0,
                                               S=0.5, nu=2.0, C=0.0)])
def test_dc_motor_inverse(vals):
    r = rng(12)
    blk, p = instantiate(DCMotorInverse, **vals)
    for _ in range(10):
        check_outputs(blk, p, *(r.standard_normal(1) * s for s in (10.0, 3.0, 5.0)))


# ---- rfpt ----------------------------------------------------------------------------------
@pytest.mark.parametrize("sigma", ["sat", "sigma2", "tanh"])
@pytest.mark.parametrize("Kc,Ac", [(1e8, 1e-9), (3.0, 0.2)])
@pytest.mark.parametrize("enabled", [1.0, 0.0])
def test_rfpt(sigma, Kc, Ac, enabled):
    r = rng(4)
    for n, ones in ((1, ()), (4, ()), (4, ("desired",)), (4, ("response", "previous"))):
        sizes = {nm: (1 if nm in ones else n) for nm in ("desired", "response", "previous")}
        sizes["y"] = n
        for Bc in (-1.0, 1.0):
            blk, p = instantiate(RFPTDeformer, sizes, Kc=Kc, Bc=Bc, Ac=Ac, sigma=sigma,
                                 enabled=enabled)
            for scale in (0.1, 3.0, 1e10):         # 1e10 * Ac drives σ into its limits
                u = [r.standard_normal(sizes[nm]) * s for nm, s in
                     (("desired", scale), ("response", scale), ("previous", 1.0))]
                check_outputs(blk, p, *u)

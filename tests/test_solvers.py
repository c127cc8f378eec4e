"""Solvers: accuracy of every method in a diagram, and the engine/solver seam
(engine.solvers.Integrator, scipy's solvers behind the loop) tested directly, over each of
scipy's methods."""
import math
import textwrap

import numpy as np
import pytest
from scipy.integrate import BDF, DOP853, LSODA, RK45, Radau

import blocksim
from blocksim.engine.compile.model import SCIPY_METHODS, SOLVER_ALGORITHMS, SOLVER_METHODS
from blocksim.engine.native import codegen
from blocksim.engine.run.solvers import METHODS, Integrator

ADAPTIVE = ("auto", "RK45", "DOP853", "Radau", "BDF") + SCIPY_METHODS
SCIPY_CLASS = {"LSODA": LSODA, "scipy.RK45": RK45, "scipy.DOP853": DOP853,
               "scipy.Radau": Radau, "scipy.BDF": BDF}


def load(text):
    return blocksim.loads(textwrap.dedent(text), path="d.yaml")


def test_every_method_is_tested():
    assert set(METHODS) == set(SCIPY_CLASS) == set(SCIPY_METHODS)
    # a diagram's methods: the loop's own (both engines), and scipy's behind the seam
    assert set(SOLVER_METHODS) == set(codegen.METHODS) | set(SCIPY_METHODS)
    assert set(ADAPTIVE) == set(SOLVER_METHODS) - {"RK4", "RK8"}
    assert set(SOLVER_ALGORITHMS) == set(SOLVER_METHODS)


# ---- accuracy in a diagram -------------------------------------------------------------
OSC = load("""
    blocksim: 1
    blocks:
      i1: {type: integrator, initial: 1}
      i2: {type: integrator, initial: 0}
      g:  {type: gain, gain: -1}
    links:
      - i1.y -> i2.u
      - i2.y -> g.u
      - g.y -> i1.u
    solver: {final_time: 10}
    record: {signals: {x: i1.y, v: i2.y}}
    """)


def osc_error(**solver):
    r = blocksim.run(OSC, solver=solver)
    assert r.solver["method"] == solver["method"]
    assert r.t[-1] == 10.0
    return max(np.abs(r["x"] - np.cos(r.t)).max(), np.abs(r["v"] - np.sin(r.t)).max())


# global error over 10 s relative to rtol (measured: auto and RK45 1.1, DOP853 0.7, Radau
# 0.0025, BDF 68, LSODA 3.3; scipy's classes as the loop's own methods of their names): a
# factor ~30 of margin, and tighter rtol must give a smaller error
OSC_FACTOR = {"auto": 100, "RK45": 100, "DOP853": 100, "Radau": 10, "BDF": 1000, "LSODA": 100}


@pytest.mark.parametrize("method", ADAPTIVE)
def test_harmonic_oscillator(method):
    tight = osc_error(method=method, rtol=1e-9, atol=1e-12)
    factor = OSC_FACTOR[method.removeprefix("scipy.")]
    assert tight < factor * 1e-9
    loose = osc_error(method=method, rtol=1e-6, atol=1e-9)
    assert loose < factor * 1e-6
    assert tight < loose / 10            # rtol is used, not ignored


def test_harmonic_oscillator_rk4():
    # fixed step 1e-3 over 10 s: global error ~ T h^4 / 120 ~ 1e-13, plus rounding
    assert osc_error(method="RK4", step=1e-3) < 1e-11
    # fourth order: halving the step divides the error by ~16
    e1 = osc_error(method="RK4", step=2e-2)
    e2 = osc_error(method="RK4", step=1e-2)
    assert 13 < e1 / e2 < 19
    assert e2 < 1e-7


def test_harmonic_oscillator_rk8():
    # eighth order: halving the step divides the error by ~256 (DOP853's 8th-order weights)
    # (measured: 4.06e-10 at h = 0.4, 1.57e-12 at 0.2, ratio 259; RK4 at 0.2: 1.3e-4)
    e1 = osc_error(method="RK8", step=0.4)
    e2 = osc_error(method="RK8", step=0.2)
    assert 150 < e1 / e2 < 400, e1 / e2
    assert e2 < 1e-11


RAMP = load("""
    blocksim: 1
    blocks:
      c: {type: constant, value: 2.5}
      i: {type: integrator, initial: 1}
    links:
      - c.y -> i.u
    solver: {final_time: 7}
    record: {signals: {y: i.y}}
    """)


@pytest.mark.parametrize("method", SOLVER_METHODS)
def test_integrator_of_a_constant_is_exact(method):
    r = blocksim.run(RAMP, solver={"method": method, "step": 0.01})
    assert r.t[-1] == 7.0
    assert np.abs(r["y"] - (1 + 2.5 * r.t)).max() <= 1e-12 * 18.5


@pytest.mark.parametrize("method", SOLVER_METHODS)
def test_max_step_is_honoured(method):
    # default record mode: a sample after every accepted step, so the sample spacing is the
    # step size
    r = blocksim.run(OSC, solver={"method": method, "max_step": 0.05, "step": 0.2,
                                  "rtol": 1e-3, "atol": 1e-3})
    h = np.diff(r.t)
    assert h.max() <= 0.05 * (1 + 1e-12)
    assert h.max() >= 0.05 * 0.5            # (the cap binds at these loose tolerances)
    assert np.all(h > 0)


SAMPLED = load("""
    blocksim: 1
    blocks:
      src:  {type: sine, frequency: 2*pi*3, phase: 0.4}
      clk:  {type: clock, period: 1e-3}
      hold: {type: samphold}
      int:  {type: integrator}
    links:
      - src.y -> hold.u
      - hold.y -> int.u
    events:
      - clk -> hold
    solver: {final_time: 1}
    record: {signals: {x: int.y}}
    """)


@pytest.mark.parametrize("method", ["auto", "RK45", "LSODA"])
def test_integral_of_sampled_sine(method):
    r = blocksim.run(SAMPLED, solver={"method": method})
    t, x = r.t, r["x"]
    dt = 1e-3
    k = np.arange(1000)
    held = np.sin(2 * np.pi * 3 * (k * dt) + 0.4)
    cum = np.r_[0.0, np.cumsum(held * dt)]
    j = np.minimum(np.floor(t / dt + 1e-9).astype(int), 999)
    exact = cum[j] + held[j] * (t - j * dt)
    # a piecewise-constant input integrates exactly: only rounding is left
    assert np.abs(x - exact).max() < 1e-12
    assert r.stats.events == 1000
    assert r.stats.restarts == 999        # every tick after t = 0 changes the input


# ---- the Integrator contract -----------------------------------------------------------
def f_osc(t, y):
    return np.array([y[1], -y[0]])


def make(method, rtol=1e-8, atol=1e-10, **kw):
    return Integrator(method, f_osc, 2, rtol, atol, **kw)


def steps(integ, n):
    out = []
    for _ in range(n):
        integ.step()
        out.append((integ.t, integ.y.copy()))
    return out


@pytest.mark.parametrize("method", METHODS)
def test_integrator_builds_the_named_solver(method):
    integ = make(method)
    integ.restart(0.0, [1.0, 0.0], 1.0)
    assert type(integ.s) is SCIPY_CLASS[method]
    assert integ.restarts == 0            # the first start is not a restart


def test_integrator_rejects_unknown_method():
    with pytest.raises(ValueError, match="RK23"):
        Integrator("RK23", f_osc, 2, 1e-6, 1e-6)


RESTART_HOT = ("scipy.RK45", "scipy.DOP853")


@pytest.mark.parametrize("method", [m for m in METHODS if m not in RESTART_HOT])
def test_restart_equals_a_fresh_solver(method):
    a = make(method)
    a.restart(0.0, [1.0, 0.0], 5.0)
    steps(a, 7)
    t1, y1 = 2.0, np.array([0.3, -0.7])
    a.restart(t1, y1, 6.0)
    assert a.restarts == 1
    b = make(method)
    b.restart(t1, y1, 6.0)
    sa, sb = steps(a, 6), steps(b, 6)
    assert [t for t, _ in sa] == [t for t, _ in sb]
    assert all(np.array_equal(ya, yb) for (_, ya), (_, yb) in zip(sa, sb))


@pytest.mark.parametrize("method", RESTART_HOT)
def test_rk_restart_keeps_its_step_size_and_refreshes_its_derivative(method):
    """RK45/DOP853 restart like diffrax's made_jump: f recomputed at the new point, the step
    size kept (documented in engine/solvers.py), so no initial-step search at every tick."""
    a = make(method)
    a.restart(0.0, [1.0, 0.0], 5.0)
    steps(a, 7)
    h = a.s.h_abs
    t1, y1 = 2.0, np.array([0.3, -0.7])
    a.restart(t1, y1, 6.0)
    assert a.s.h_abs == h
    assert np.array_equal(a.s.f, a.s.fun(t1, y1))


@pytest.mark.parametrize("method", METHODS)
def test_restart_starts_from_the_new_point(method):
    """Whatever the step sizes, after a restart the solver solves the new problem."""
    a = make(method)
    a.restart(0.0, [1.0, 0.0], 5.0)
    steps(a, 7)
    t1, y1 = 2.0, np.array([0.3, -0.7])
    a.restart(t1, y1, 3.0)
    assert a.t == t1 and np.array_equal(a.y, y1)
    while a.t < 3.0:
        t_prev = a.t
        a.step()
        assert t_prev < a.t <= 3.0
    assert a.t == 3.0
    # exact: rotate y1 by 1 rad
    c, s = math.cos(1.0), math.sin(1.0)
    exact = np.array([c * y1[0] + s * y1[1], -s * y1[0] + c * y1[1]])
    assert np.abs(a.y - exact).max() < 1e-6


@pytest.mark.parametrize("method", METHODS)
def test_steps_land_on_the_bound_and_dense_output_matches(method):
    a = make(method)
    a.restart(0.0, [1.0, 0.0], 0.7321)
    prev_t, prev_y = a.t, a.y.copy()
    while a.t < 0.7321:
        a.step()
        d = a.dense()
        assert a.t_old == prev_t
        assert np.abs(d(a.t_old) - prev_y).max() < 1e-12
        assert np.abs(d(a.t) - a.y).max() < 1e-12
        tm = 0.5 * (a.t_old + a.t)
        assert np.abs(d(tm) - np.array([np.cos(tm), -np.sin(tm)])).max() < 1e-5
        prev_t, prev_y = a.t, a.y.copy()
    assert a.t == 0.7321                         # exactly on the bound, never past it


@pytest.mark.parametrize("method", METHODS)
def test_extend_continues_without_restart(method):
    a = make(method)
    a.restart(0.0, [1.0, 0.0], 1.0)
    while a.t < 1.0:
        a.step()
    n_before = a.nsteps
    a.extend(2.0)
    assert a.restarts == 0 and a.continuations == 1
    assert a.t == 1.0 and a.t_bound == 2.0
    a.step()
    h_after_extend = a.t - 1.0
    while a.t < 2.0:
        a.step()
    assert a.t == 2.0 and a.nsteps > n_before
    exact = np.array([np.cos(2.0), -np.sin(2.0)])
    assert np.abs(a.y - exact).max() < 1e-6
    # continuing: the step after extend() is not a cold start's first, tiny step
    c = make(method)
    c.restart(1.0, a.y, 2.0)
    c.step()
    assert h_after_extend > 3 * (c.t - 1.0)


@pytest.mark.parametrize("method", METHODS)
def test_integrator_max_step(method):
    a = make(method, rtol=1e-3, atol=1e-3, max_step=0.03)
    a.restart(0.0, [1.0, 0.0], 1.0)
    hs = []
    while a.t < 1.0:
        t0 = a.t
        a.step()
        hs.append(a.t - t0)
    assert max(hs) <= 0.03 * (1 + 1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_integrator_rtol_is_used(method):
    errs = []
    for rtol in (1e-5, 1e-9):
        a = make(method, rtol=rtol, atol=rtol * 1e-3)
        a.restart(0.0, [1.0, 0.0], 5.0)
        while a.t < 5.0:
            a.step()
        errs.append(np.abs(a.y - [np.cos(5.0), -np.sin(5.0)]).max())
    assert errs[1] < errs[0] / 30

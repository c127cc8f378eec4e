"""Nonlinear blocks: saturation, sigma_sat, sigma2, deadzone (unit and end to end)."""
from pathlib import Path

import numpy as np
import pytest
from scipy.special import lambertw

import blocksim
from blocksim.blocks.nonlinear import ABOVE, BELOW, LINEAR, DeadZone, Saturation, Sigma2, SigmaSat
from blocksim.engine.testing import instantiate
from blocksim.engine.errors import DiagramError, ParameterError

ROOT = Path(__file__).resolve().parents[1]
X0 = np.zeros(0)


make = instantiate   # a block from parameter values, port sizes set (engine.testing)


def sat_exact(t):
    """I(t) = int_0^t sat(2 sin(2 pi s)) ds (the closed form of tests/xcos/saturation_zc.sce)."""
    s = t - np.floor(t)
    F1 = (1 - np.cos(np.pi / 6)) / np.pi
    F5 = F1 + 1 / 3
    return np.select(
        [s <= 1 / 12, s <= 5 / 12, s <= 7 / 12, s <= 11 / 12],
        [(1 - np.cos(2 * np.pi * s)) / np.pi, F1 + (s - 1 / 12),
         F5 + (np.cos(5 * np.pi / 6) - np.cos(2 * np.pi * s)) / np.pi, F5 - (s - 7 / 12)],
        F1 + (np.cos(11 * np.pi / 6) - np.cos(2 * np.pi * s)) / np.pi)


def run_integral(block_yaml, solver="{rtol: 1e-10, atol: 1e-10, max_step: 1e-2, final_time: 2}"):
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  s: {{type: sine, amplitude: 2, frequency: 2*pi}}
  n: {block_yaml}
  i: {{type: integrator}}
links: [s.y -> n.u, n.y -> i.u]
solver: {solver}
record: {{every: 0.01, signals: {{y: n.y, i: i.y}}}}
""")
    return blocksim.run(d)


# ---- saturation ----------------------------------------------------------------------------
def test_saturation_without_zero_crossing_clips():
    blk, p = make(Saturation, {"u": 5, "y": 5}, upper=1, lower=-0.5, zero_crossing=False)
    assert blk.n_zero_crossings == 0 and blk.initial_discrete_state(p).size == 0
    (y,) = blk.outputs(0, X0, X0, (np.array([-2, -0.5, 0.3, 1, 4.0]),), p)
    assert y.tolist() == [-0.5, -0.5, 0.3, 1, 1]


def test_saturation_modes_surfaces_and_switching():
    blk, p = make(Saturation, {"u": 3, "y": 3}, upper=[1, 2, 3], lower=-1)
    assert blk.n_zero_crossings == 6
    u = (np.array([1.5, 0.0, -1.0]),)
    z = blk.select_modes(0, X0, blk.initial_discrete_state(p), u, p, None)
    assert z.tolist() == [ABOVE, LINEAR, BELOW]             # u <= lower is below
    g = blk.zero_crossings(0, X0, z, u, p)
    assert g.tolist() == [0.5, -2.0, -4.0, 2.5, 1.0, 0.0]   # u - upper, then u - lower
    # the mode is frozen: the output follows the piece, even past the limit
    (y,) = blk.outputs(0, X0, np.array([LINEAR, LINEAR, ABOVE]), (np.array([1.2, 2.5, 0.0]),), p)
    assert y.tolist() == [1.2, 2.5, 3.0]
    # at a located crossing the direction decides, not u (which sits on the limit)
    z = np.array([LINEAR, ABOVE, LINEAR])
    crossed = np.array([1, -1, 0, 0, 0, -1])
    un = (np.array([1.0, 2.0, -1.0]),)
    assert blk.select_modes(0, X0, z, un, p, crossed).tolist() == [ABOVE, LINEAR, BELOW]
    crossed = np.array([0, 0, 0, 0, 0, 1])
    z = np.array([LINEAR, ABOVE, BELOW])
    assert blk.select_modes(0, X0, z, un, p, crossed).tolist() == [LINEAR, ABOVE, LINEAR]


def test_saturation_bad_limits():
    with pytest.raises(ParameterError) as e:
        make(Saturation, upper=-1, lower=1)
    assert e.value.param == "upper"
    d = blocksim.loads("blocksim: 1\nblocks:\n  a: {type: constant}\n"
                       "  s: {type: saturation, upper: 0, lower: 0}\nlinks: [a.y -> s.u]\n")
    with pytest.raises(DiagramError, match="parameter 'upper': upper must be greater"):
        blocksim.run(d)


@pytest.mark.parametrize("zc", [True, False])
def test_saturation_integrated_matches_closed_form_and_xcos(zc):
    r = run_integral(f"{{type: saturation, upper: 1, lower: -1, zero_crossing: {zc}}}")
    t = r.t[:200]
    assert np.array_equal(r["y"][:200], np.clip(2 * np.sin(2 * np.pi * t), -1, 1))
    err = np.abs(r["i"] - sat_exact(r.t)).max()
    xcos = np.loadtxt(ROOT / "tests" / "xcos" / "saturation_zc.csv", delimiter=",")
    assert np.array_equal(xcos[:, 0], t)
    col = 5 if zc else 6                                    # Xcos at rtol = atol = 1e-10
    assert np.abs(r["i"][:200] - xcos[:, col]).max() < 1e-8
    if zc:
        assert r.stats.zero_crossings == 8                  # 4 kinks per period, 2 periods
        assert err < 1e-9
    else:
        assert r.stats.zero_crossings == 0
        assert err < 1e-8


def test_saturation_zero_crossing_beats_stepping_over_the_kinks():
    # loose tolerances, large steps: with the kinks located the error stays at the solver's;
    # without, every kink stepped over costs ~1e-4. (max_step must stay below the time between
    # two crossings of one surface: the engine checks signs at step ends only.)
    loose = "{method: RK45, rtol: 1e-4, atol: 1e-6, max_step: 0.1, final_time: 2}"
    on = run_integral("{type: saturation, upper: 1, lower: -1}", loose)
    off = run_integral("{type: saturation, upper: 1, lower: -1, zero_crossing: false}", loose)
    assert on.stats.zero_crossings == 8 and off.stats.zero_crossings == 0
    assert np.abs(on["i"] - sat_exact(on.t)).max() < 1e-5
    assert np.abs(off["i"] - sat_exact(off.t)).max() > 1e-4


# ---- sigma_sat -----------------------------------------------------------------------------
def test_sigma_sat_is_the_unit_saturation():
    blk, p = make(SigmaSat, {"u": 6, "y": 6}, zero_crossing=False)
    x = np.array([-3.0, -1.0, -0.999, 0.25, 1.0, 7.0])
    (y,) = blk.outputs(0, X0, X0, (x,), p)
    assert y.tolist() == [-1.0, -1.0, -0.999, 0.25, 1.0, 1.0]
    blk, p = make(SigmaSat, {"u": 2, "y": 2})
    assert blk.n_zero_crossings == 4
    z = blk.select_modes(0, X0, blk.initial_discrete_state(p), (np.array([1.0, -1.0]),), p,
                         None)
    assert z.tolist() == [ABOVE, BELOW]
    assert blk.zero_crossings(0, X0, z, (np.array([0.5, -2.0]),), p).tolist() == \
        [-0.5, -3.0, 1.5, -1.0]


def test_sigma_sat_integrated():
    r = run_integral("{type: sigma_sat}")
    assert r.stats.zero_crossings == 8
    assert np.abs(r["i"] - sat_exact(r.t)).max() < 1e-9


# ---- sigma2 --------------------------------------------------------------------------------
def test_sigma2_formula():
    blk, p = make(Sigma2, {"u": 5, "y": 5})
    x = np.array([-3.0, -0.5, 0.0, 0.5, 9.0])
    (y,) = blk.outputs(0, X0, X0, (x,), p)
    assert y.tolist() == [-0.75, -1 / 3, 0.0, 1 / 3, 0.9]


def test_sigma2_feedback_matches_lambert_w():
    # dx/dt = -sigma2(x), x(0) = 2: (1 + x)/x dx = -dt, so x e^x = 2 e^2 e^-t, x = W(2 e^(2 - t))
    d = blocksim.loads("""
blocksim: 1
blocks:
  i: {type: integrator, initial: 2}
  s: {type: sigma2}
  g: {type: gain, gain: -1}
links: [i.y -> s.u, s.y -> g.u, g.y -> i.u]
solver: {rtol: 1e-10, atol: 1e-12, final_time: 5}
record: {every: 0.25, signals: {x: i.y}}
""")
    r = blocksim.run(d)
    exact = lambertw(2 * np.exp(2 - r.t)).real
    assert np.abs(r["x"] - exact).max() < 1e-8


# ---- deadzone ------------------------------------------------------------------------------
def test_deadzone_pieces_and_modes():
    blk, p = make(DeadZone, {"u": 5, "y": 5}, zero_crossing=False)
    (y,) = blk.outputs(0, X0, X0, (np.array([-2, -0.5, 0.2, 0.5, 3.0]),), p)
    assert y.tolist() == [-1.5, 0.0, 0.0, 0.0, 2.5]
    blk, p = make(DeadZone, {"u": 1, "y": 1}, upper=1, lower=-2)
    assert blk.n_zero_crossings == 2
    (y,) = blk.outputs(0, X0, np.array([LINEAR]), (np.array([1.5]),), p)   # frozen: still 0
    assert y.tolist() == [0.0]
    (y,) = blk.outputs(0, X0, np.array([BELOW]), (np.array([-1.5]),), p)
    assert y.tolist() == [0.5]


def test_deadzone_integrated():
    # deadzone(u; -1, 1) = u - sat(u): its integral is that of 2 sin(2 pi t) minus I_sat
    r = run_integral("{type: deadzone, upper: 1, lower: -1}")
    exact = (1 - np.cos(2 * np.pi * r.t)) / np.pi - sat_exact(r.t)
    assert r.stats.zero_crossings == 8
    assert np.abs(r["i"] - exact).max() < 1e-9

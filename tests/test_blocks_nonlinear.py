"""Nonlinear blocks: saturation, sigma_sat, sigma2, deadzone (unit and end to end)."""
from pathlib import Path

import numpy as np
import pytest
from scipy.special import lambertw

import blocksim
from blocksim.blocks.nonlinear import ABOVE, BELOW, LINEAR, DeadZone, Saturation, Sigma2, SigmaSat
from blocksim.engine.testing import (call_outputs, call_select_modes, call_zero_crossings,
                                     instantiate)
from blocksim.engine.errors import DiagramError, ParameterError

ROOT = Path(__file__).resolve().parents[1]


make = instantiate   # a block from parameter values, port sizes set (engine.testing)
#: the block's one implementation both ways: as Python (the interpreted engine) and compiled
#: by numba with bounds checks (the compiled engine)
BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def out(blk, p, u, z=None, compiled=False):
    (y,) = call_outputs(blk, p, u, z=z, compiled=compiled)
    return y.tolist()


def modes(blk, p, u, z=None, crossed=None, compiled=False):
    z = blk.initial_discrete_state(p) if z is None else z
    return call_select_modes(blk, p, None, z, u, crossed=crossed, compiled=compiled).tolist()


def surfaces(blk, p, u, z, compiled=False):
    return call_zero_crossings(blk, p, None, z, u, compiled=compiled).tolist()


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
@BOTH
def test_saturation_without_zero_crossing_clips(compiled):
    blk, p = make(Saturation, {"u": 5, "y": 5}, upper=1, lower=-0.5, zero_crossing=False)
    assert blk.n_zero_crossings == 0 and blk.initial_discrete_state(p).size == 0
    assert out(blk, p, [-2, -0.5, 0.3, 1, 4.0], compiled=compiled) == [-0.5, -0.5, 0.3, 1, 1]
    blk, p = make(Saturation, {"u": 3, "y": 3}, upper=[1.0, 2.0, np.inf], lower=-0.25,
                  zero_crossing=False)
    assert out(blk, p, [1.5, 1.5, 1e300], compiled=compiled) == [1.0, 1.5, 1e300]
    assert out(blk, p, [-3.0, 0.0, -3.0], compiled=compiled) == [-0.25, 0.0, -0.25]


@BOTH
def test_saturation_modes_surfaces_and_switching(compiled):
    blk, p = make(Saturation, {"u": 3, "y": 3}, upper=[1, 2, 3], lower=-1)
    assert blk.n_zero_crossings == 6
    u = [1.5, 0.0, -1.0]
    z = modes(blk, p, u, compiled=compiled)
    assert z == [ABOVE, LINEAR, BELOW]                      # u <= lower is below
    assert modes(blk, p, [1.0, 2.0, -0.5], compiled=compiled) == [ABOVE, ABOVE, LINEAR]
    g = surfaces(blk, p, u, np.array(z), compiled=compiled)
    assert g == [0.5, -2.0, -4.0, 2.5, 1.0, 0.0]            # u - upper, then u - lower
    # the mode is frozen: the output follows the piece, even past the limit
    y = out(blk, p, [1.2, 2.5, 0.0], z=[LINEAR, LINEAR, ABOVE], compiled=compiled)
    assert y == [1.2, 2.5, 3.0]
    assert out(blk, p, [1.2, 2.5, 0.0], z=[BELOW, LINEAR, BELOW], compiled=compiled) == \
        [-1.0, 2.5, -1.0]
    # at a located crossing the direction decides, not u (which sits on the limit)
    z = [LINEAR, ABOVE, LINEAR]
    crossed = [1, -1, 0, 0, 0, -1]
    un = [1.0, 2.0, -1.0]
    assert modes(blk, p, un, z, crossed, compiled) == [ABOVE, LINEAR, BELOW]
    crossed = [0, 0, 0, 0, 0, 1]
    z = [LINEAR, ABOVE, BELOW]
    assert modes(blk, p, un, z, crossed, compiled) == [LINEAR, ABOVE, LINEAR]


@BOTH
def test_two_breakpoint_select_modes_every_crossing_combination(compiled):
    # element i sees the crossings (c_hi, c_lo) of u - upper and u - lower: falling through
    # lower wins, then rising through upper, then any move into the band; none keeps the mode
    combos = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)]
    n = len(combos)
    crossed = [a for a, _ in combos] + [b for _, b in combos]
    for cls in (Saturation, DeadZone):
        blk, p = make(cls, {"u": n, "y": n}, upper=2.0, lower=-1.0)
        for z0 in (BELOW, LINEAR, ABOVE):
            expected = [BELOW if c_lo < 0 else ABOVE if c_hi > 0 else
                        LINEAR if (c_hi < 0 or c_lo > 0) else z0 for c_hi, c_lo in combos]
            got = modes(blk, p, np.linspace(-3, 3, n), np.full(n, z0), crossed, compiled)
            assert got == expected


@BOTH
@pytest.mark.parametrize("cls", [Saturation, DeadZone])
def test_scalar_input_broadcast_to_vector_limits(cls, compiled):
    upper, lower = np.array([1.0, 2.0, 0.5]), np.array([-1.0, 0.0, -3.0])
    # the port has the limits' size; a 1-element input is broadcast (as the old interpreted
    # block broadcast it)
    blk, p = make(cls, {"y": 3}, upper=upper, lower=lower, zero_crossing=False)
    assert blk.sizes["u"] == 3
    law = (lambda v: np.clip(v, lower, upper)) if cls is Saturation else \
        (lambda v: v - np.clip(v, lower, upper))
    for u1 in (-5.0, 0.3, 1.5, 5.0):
        assert out(blk, p, [u1], compiled=compiled) == law(u1).tolist()
    blk, p = make(cls, {"y": 3}, upper=upper, lower=lower)
    assert modes(blk, p, [0.3], compiled=compiled) == [LINEAR, LINEAR, LINEAR]
    assert modes(blk, p, [0.75], compiled=compiled) == [LINEAR, LINEAR, ABOVE]
    assert modes(blk, p, [-2.0], compiled=compiled) == [BELOW, BELOW, LINEAR]
    assert surfaces(blk, p, [0.5], np.zeros(3), compiled=compiled) == \
        [-0.5, -1.5, 0.0, 1.5, 0.5, 3.5]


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
    # Xcos's own error plus blocksim's (measured: with zc 4.2e-9, Xcos's; without 1.0e-8,
    # Xcos's 3.5e-9 and the automatic method's 6.8e-9 stepping over the kinks)
    assert np.abs(r["i"][:200] - xcos[:, col]).max() < (1e-8 if zc else 1.5e-8)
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
@BOTH
def test_sigma_sat_is_the_unit_saturation(compiled):
    blk, p = make(SigmaSat, {"u": 6, "y": 6}, zero_crossing=False)
    x = [-3.0, -1.0, -0.999, 0.25, 1.0, 7.0]
    assert out(blk, p, x, compiled=compiled) == [-1.0, -1.0, -0.999, 0.25, 1.0, 1.0]
    blk, p = make(SigmaSat, {"u": 2, "y": 2})
    assert blk.n_zero_crossings == 4
    z = modes(blk, p, [1.0, -1.0], compiled=compiled)
    assert z == [ABOVE, BELOW]
    assert surfaces(blk, p, [0.5, -2.0], np.array(z), compiled=compiled) == \
        [-0.5, -3.0, 1.5, -1.0]
    assert out(blk, p, [0.5, -2.0], z=z, compiled=compiled) == [1.0, -1.0]   # frozen


def test_sigma_sat_integrated():
    r = run_integral("{type: sigma_sat}")
    assert r.stats.zero_crossings == 8
    assert np.abs(r["i"] - sat_exact(r.t)).max() < 1e-9


# ---- sigma2 --------------------------------------------------------------------------------
@BOTH
def test_sigma2_formula(compiled):
    blk, p = make(Sigma2, {"u": 5, "y": 5})
    x = [-3.0, -0.5, 0.0, 0.5, 9.0]
    assert out(blk, p, x, compiled=compiled) == [-0.75, -1 / 3, 0.0, 1 / 3, 0.9]
    blk, p = make(Sigma2, {"u": 1, "y": 1})
    assert out(blk, p, [-1.0], compiled=compiled) == [-0.5]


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
@BOTH
def test_deadzone_pieces_and_modes(compiled):
    blk, p = make(DeadZone, {"u": 5, "y": 5}, zero_crossing=False)
    assert out(blk, p, [-2, -0.5, 0.2, 0.5, 3.0], compiled=compiled) == \
        [-1.5, 0.0, 0.0, 0.0, 2.5]
    blk, p = make(DeadZone, {"u": 1, "y": 1}, upper=1, lower=-2)
    assert blk.n_zero_crossings == 2
    assert out(blk, p, [1.5], z=[LINEAR], compiled=compiled) == [0.0]    # frozen: still 0
    assert out(blk, p, [-1.5], z=[BELOW], compiled=compiled) == [0.5]
    assert out(blk, p, [0.5], z=[ABOVE], compiled=compiled) == [-0.5]
    assert modes(blk, p, [1.0], compiled=compiled) == [ABOVE]
    assert modes(blk, p, [-2.0], compiled=compiled) == [BELOW]
    assert surfaces(blk, p, [0.25], np.array([LINEAR]), compiled=compiled) == [-0.75, 2.25]


def test_deadzone_integrated():
    # deadzone(u; -1, 1) = u - sat(u): its integral is that of 2 sin(2 pi t) minus I_sat
    r = run_integral("{type: deadzone, upper: 1, lower: -1}")
    exact = (1 - np.cos(2 * np.pi * r.t)) / np.pi - sat_exact(r.t)
    assert r.stats.zero_crossings == 8
    assert np.abs(r["i"] - exact).max() < 1e-9

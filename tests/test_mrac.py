"""The paper reproduced: diagrams/mrac_master_slave.yaml against the paper's statements.

These are the numbers docs/reproduction.md reports. The dt = 1e-4 run (300,000 controller
ticks) runs on the compiled engine (blocksim.run's ``auto``: a few seconds; two and a half
minutes interpreted, and tests/test_compiled.py checks the two engines agree on this diagram);
it is run once for the module.
"""
from pathlib import Path

import numpy as np
import pytest

import blocksim

DIAGRAM = Path(__file__).resolve().parents[1] / "diagrams" / "mrac_master_slave.yaml"


def run(**overrides):
    sets = {k: str(v) for k, v in overrides.items() if k not in ("solver",)}
    return blocksim.run(DIAGRAM, set=sets, solver=overrides.get("solver"), check=False)


def slave_error_after(r, t0=5.0):
    k = r.t >= t0
    return np.abs(r["qM"] - r["qS"])[k].max()


@pytest.fixture(scope="module")
def fine():
    return run(dt=1e-4)


@pytest.fixture(scope="module")
def coarse():
    return run(dt=1e-3)


def test_master_tracks_the_nominal_trajectory(coarse):
    assert coarse.ok
    assert coarse.t[-1] == pytest.approx(30.0)
    e = np.abs(coarse["qN"] - coarse["qM"])
    assert e[coarse.t >= 5].max() < 0.02          # the surgeon's PD policy converges
    assert e[0] == 0.0 and e.max() > 0.3          # from rest, while q^N starts at 3 rad/s


def test_slave_tracks_the_master_at_1ms(coarse):
    err = slave_error_after(coarse)
    assert err < 0.12                               # the paper: "about ±0.1 rad" at 1e-3
    assert err > 0.03                               # (and not trivially zero)


@pytest.mark.slow
def test_slave_tracks_the_master_at_0_1ms_and_better(fine, coarse):
    assert fine.ok
    err_fine, err_coarse = slave_error_after(fine), slave_error_after(coarse)
    assert err_fine < 0.02
    assert err_fine < 0.3 * err_coarse              # the error shrinks with the cycle time


def test_without_the_rfpt_deformation_the_controller_does_not_track():
    r = run(dt=1e-3, adaptive=0, final_time=5)
    adaptive = run(dt=1e-3, final_time=5)
    e = np.abs(r["qM"] - r["qS"])
    e_ad = np.abs(adaptive["qM"] - adaptive["qS"])
    # it grows without bound: by orders of magnitude over the adaptive controller's error
    assert e[r.t >= 4].max() > 1e4 * e_ad[adaptive.t >= 4].max()
    assert e[-1] > 100 * e[np.searchsorted(r.t, 2.0)]


def test_without_deformation_over_the_papers_horizon_it_diverges_cleanly():
    """Over 30 s the non-adaptive error passes 1e30 rad. The run either ends normally with
    those (finite) values recorded, or, if a state overflows, stops with a message naming
    the time and the block and keeps what it recorded; it never crashes."""
    r = run(dt=1e-3, adaptive=0)
    e = np.abs(r["qM"] - r["qS"])
    if r.ok:
        assert e[-1] > 1e30 and np.isfinite(e[-1])
    else:
        assert "t = " in str(r.error) and "block '" in str(r.error)
        assert r.t.size > 1000 and r.t[-1] <= r.error.time


def test_tissue_slips_and_the_reference_material_does_not(coarse):
    v = np.abs(coarse["qdS"])
    order = np.argsort(v)
    v = v[order]
    f_tissue = np.abs(coarse["Q_ext"])[order]
    f_ref = np.abs(coarse["Q_ext_model"])[order]
    # bin by speed and compare neighbouring bins: the tissue's force falls over a range
    edges = np.linspace(0.2, v.max(), 25)
    idx = np.digitize(v, edges)
    tissue = np.array([f_tissue[idx == i].mean() for i in range(1, len(edges))])
    ref = np.array([f_ref[idx == i].mean() for i in range(1, len(edges))])
    assert np.all(np.diff(ref) > 0)                 # drag: monotone in the speed
    assert (np.diff(tissue) < 0).sum() >= 5         # tissue: falls with rising speed...
    assert tissue.argmax() not in (0, len(tissue) - 1)   # ...after a rising phase


def test_the_automatic_method_and_fixed_step_rk4_agree():
    """The same run with the automatic method at a tight tolerance, with the diagram's RK4 at
    one step per tick (h = dt) and with RK4 at 1e-4 s (ten steps per tick): they agree to
    1e-6 rad (measured 5.5e-10). At the paper's tolerances (1e-6) it takes the same steps,
    one per tick (the clock bounds them, not the error): the same run (measured: equal)."""
    tight = run(dt=1e-3, final_time=5, solver={"method": "auto", "rtol": 1e-10,
                                               "atol": 1e-12})
    rk4 = run(dt=1e-3, final_time=5)
    rk4_fine = run(dt=1e-3, final_time=5, solver={"method": "RK4", "step": 1e-4})
    paper = run(dt=1e-3, final_time=5, solver={"method": "auto"})
    assert rk4.solver["method"] == "RK4" and rk4.solver["step"] == 1e-3
    for r in (rk4, rk4_fine):
        assert tight.ok and r.ok and np.array_equal(tight.t, r.t)
        assert np.abs(tight["qS"] - r["qS"]).max() < 1e-6     # rad (|q^S| reaches 10)
        assert np.abs(tight["U"] - r["U"]).max() < 1e-4       # V (|U| reaches 140)
    assert np.abs(paper["qS"] - tight["qS"]).max() < 1e-6

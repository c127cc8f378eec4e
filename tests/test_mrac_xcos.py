"""The paper's diagram against Xcos itself (issue 12's acceptance): tests/xcos/mrac.sce builds
the same model from Xcos 6.1's palette (EXPRESSION, INTEGRAL_m, SAMPHOLD_m, SATURATION,
TIME_DELAY, CLOCK_c) and runs it with LSodar at atol = rtol = 1e-10; mrac_dt<dt>.csv is its
output at both cycle times. blocksim runs diagrams/mrac_master_slave.yaml compiled with
``--solver auto --rtol 1e-10 --atol 1e-10`` (its automatic method: Dormand-Prince 5(4), the
problem not being stiff).

How close is "as closely as LSodar allows": the master arm is a linear ODE driven by sines,
so its exact solution is known to 1e-13 (scipy's DOP853 at rtol 1e-13). LSodar's own error on
it is 8.8e-7 rad at dt = 1e-3 and 8.8e-6 rad at dt = 1e-4 (it restarts cold at each of the
300,000 ticks, and its error grows with them); blocksim's is 3.5e-12. The two runs differ by
exactly that much, on the master and the slave alike.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import blocksim
from blocksim.engine.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]


def _master_exact():
    A, w = 10.0, 0.3

    def f(t, y):
        qN, qdN, qddN = A * np.sin(w * t), A * w * np.cos(w * t), -A * w * w * np.sin(w * t)
        return [y[1], qddN + 4 * (qdN - y[1]) + 4 * (qN - y[0]) - 0.015 * y[1]]
    return solve_ivp(f, (0, 30), [0, 0], method="DOP853", rtol=1e-13, atol=1e-14,
                     dense_output=True).sol


@pytest.mark.parametrize("dt, lsodar_err", [("1e-3", 8.8e-7), ("1e-4", 8.8e-6)])
def test_the_papers_diagram_with_the_automatic_method_matches_xcos(dt, lsodar_err):
    X = np.loadtxt(ROOT / "tests" / "xcos" / f"mrac_dt{dt}.csv", delimiter=",", comments="#")
    assert X.shape == (3000, 5)                # t = 0, 0.01, ..., 29.99 (tf not executed)
    d = blocksim.load(ROOT / "diagrams" / "mrac_master_slave.yaml")
    notes = []
    m = blocksim.compile(d.with_overrides({"dt": float(dt)},
                                          {"method": "auto", "rtol": 1e-10, "atol": 1e-10}))
    r = simulate(m, engine="compiled", notice=notes.append)
    assert r.ok and r.solver["engine"] == "compiled" and notes == []
    assert r.stats.restarts == round(30 / float(dt)) - 1
    i = np.searchsorted(r.t, X[:, 0] - 1e-12)
    assert np.abs(r.t[i] - X[:, 0]).max() < 1e-12           # the same sample times
    exact = _master_exact()(X[:, 0])[0]
    xcos_err = np.abs(X[:, 1] - exact).max()
    ours = np.abs(r["qM"][i] - exact).max()
    assert 0.5 * lsodar_err < xcos_err < 1.5 * lsodar_err     # LSodar's own error (measured)
    assert ours < 1e-9                                         # measured 3.5e-12
    # the slave and the coil: blocksim and Xcos within LSodar's error (measured: q^S 7.9e-7 /
    # 8.7e-6 rad, qd^S 8.2e-7 / 8.6e-6 rad/s, Q_e 7.5e-8 / 8.3e-7 N m)
    for k, name, scale in ((1, "qM", 1.5), (2, "qS", 1.5), (3, "qdS", 1.5), (4, "Qe", 0.15)):
        assert np.abs(r[name][i] - X[:, k]).max() < scale * lsodar_err, name

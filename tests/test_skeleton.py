"""The Xcos skeleton case (../shared/xcos_skeleton.sce), against the closed form and Xcos."""
from pathlib import Path

import numpy as np

import blocksim

ROOT = Path(__file__).resolve().parents[1]


def test_skeleton_matches_closed_form_and_xcos():
    r = blocksim.run(ROOT / "diagrams" / "skeleton.yaml")
    t, y = r.t, r["y"]
    assert t.size == 1000                      # ticks 0 .. 0.999; the tick at tf is not run
    assert np.array_equal(t, np.arange(1000) * 1e-3)
    T, w = 0.01, 2 * np.pi * 5
    before = t < T - 1e-12
    assert np.all(y[before] == 0.0)
    err = np.abs(y[~before] - np.sin(w * (t[~before] - T) + 0.5)).max()
    assert err < 1e-12
    xcos = np.loadtxt(ROOT / "tests" / "xcos" / "skeleton.csv", delimiter=",")
    assert np.array_equal(xcos[:, 0], t)
    assert np.abs(xcos[:, 1] - y).max() < 1e-12

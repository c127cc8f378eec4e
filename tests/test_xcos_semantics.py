"""Xcos's rules that its files rely on, each measured in Xcos 6.1.1 (tests/xcos/*.sce write
the CSVs) and reproduced under ``semantics: xcos`` (docs/semantics.md, "What Xcos's
initialisation evaluates")."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import blocksim

HERE = Path(__file__).parent / "xcos"


def _initial_pass(engine, semantics):
    ref = np.loadtxt(HERE / "initial_pass.csv")
    d = blocksim.load(str(HERE / "initial_pass.yaml"))
    r = blocksim.run(d, engine=engine, solver={"semantics": semantics})
    return ref, np.c_[r.t, np.asarray(r["A"])]


@pytest.mark.parametrize("engine", ["interpreted",
                                    pytest.param("compiled", marks=pytest.mark.slow)])
def test_under_xcos_semantics_the_start_evaluates_a_discrete_blocks_readers(engine):
    """A gain of a square wave (amplitude 1) and of a unit delay (initial 3), both on a clock
    from 0.5: Xcos shows 2 and 30 from t = 0, as blocksim under semantics: xcos does, to the
    bit; then the same values at every tick of the recording clock."""
    ref, got = _initial_pass(engine, "xcos")
    assert got.shape == ref.shape
    assert np.array_equal(got[:, 1:], ref[:, 1:])
    assert np.abs(got[:, 0] - ref[:, 0]).max() < 1e-15
    assert got[0, 1] == 2 and got[0, 2] == 30


def test_under_exact_semantics_the_readers_wait_for_the_first_tick():
    ref, got = _initial_pass("interpreted", "exact")
    before = got[:, 0] < 0.5 - 1e-9
    assert np.all(got[before, 1:] == 0)            # blocksim's own: nothing computed yet
    assert np.array_equal(got[~before, 1:], ref[~before, 1:])

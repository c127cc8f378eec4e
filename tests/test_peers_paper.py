"""The peers' builds of the paper's model (benchmarks/peers_paper.py) compute blocksim's run.

A short span (50 ticks of 1e-3 s) with each peer's driver, against blocksim's run at the same
settings. Skipped when the peers' venv (benchmarks/.peers-venv, made by
``python benchmarks/peers.py``) is absent or lacks a peer. No timing is asserted.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

import peers  # noqa: E402
import peers_paper  # noqa: E402

VENV = BENCH / ".peers-venv"
SPAN = 0.05


def _python_with(module: str) -> Path:
    py = peers.venv_python(VENV)
    if not py.exists():
        pytest.skip(f"no peers' venv at {VENV} (python benchmarks/peers.py makes it)")
    r = subprocess.run([str(py), "-c", f"import {module}"], capture_output=True,
                       env=peers._clean_env())
    if r.returncode != 0:
        pytest.skip(f"{module} does not import in {VENV}")
    return py


@pytest.fixture(scope="module")
def blocksim_run():
    return peers_paper.run_blocksim(SPAN, repeats=1)


def _peer(peer: str, bs: dict, delay: str = "tau") -> dict:
    py = _python_with(peer)
    r = peers.run_peer(py, peer, dict(bs["params"], names=list(peers_paper.PARAMS),
                                      final_time=SPAN,
                                      pathsim_delay_scale=peers_paper.DELAY_SCALE[delay]),
                       600, peers_paper.DRIVERS)
    assert "error" not in r, r.get("error")
    assert len(r["t"]) == bs["t"].size == 51
    return r


def test_bdsim_with_its_holds_started_from_the_first_samples_is_blocksims_run(blocksim_run):
    r = _peer("bdsim", blocksim_run)
    d = peers_paper.compare(blocksim_run, r)
    assert d["qM"] < 1e-14 and d["qS"] < 1e-14
    assert d["U"] < 1e-10                     # U shifted by one sample (recorded before a tick)
    assert r["signals"]["U"][0] == pytest.approx(1.2, rel=1e-6)


def test_pathsims_delay_gives_zero_at_its_first_instant_and_otherwise_the_same_run(
        blocksim_run):
    bs = blocksim_run
    r = _peer("pathsim", bs)
    U, ref = np.asarray(r["signals"]["U"]), bs["signals"]["U"]
    assert U[0] == ref[0]                     # the tick at 0: the same voltage
    # at t = dt PathSim's Delay returns 0 where blocksim's time_delay returns u(0) = 1.2:
    # the deformer's output differs by 1.2 (1 + B_c sigma), sigma ~ 1e-8, and U by
    # (R / K) Theta times that (= 1 here)
    assert abs(U[1] - ref[1]) == pytest.approx(1.2, rel=1e-6)
    early = _peer("pathsim", bs, "early")      # the lookup moved past the stored sample
    d = peers_paper.compare(bs, early)
    assert d["qM"] < 1e-12 and d["qS"] < 1e-12 and d["U"] < 1e-9

"""Start-up (issue 15, "instant start"): what a compiled run imports, the coefficients it
takes without importing scipy.integrate, the console command's quick exit, the cache warm-up.
No timings here: benchmarks/startup.py measures them."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from blocksim.engine.compiled import codegen

ROOT = Path(__file__).resolve().parents[1]


def test_rk45_tableau_is_scipys():
    from scipy.integrate import RK45
    A, B, C, E, P, ns = codegen._tableau("RK45")
    assert ns == RK45.n_stages
    for mine, theirs in ((A, RK45.A), (B, RK45.B), (C, RK45.C), (E, RK45.E), (P, RK45.P)):
        assert mine.shape == theirs.shape
        assert np.array_equal(mine, theirs)          # the same doubles, bit for bit


def test_dop853_coefficients_are_scipys():
    from scipy.integrate._ivp import dop853_coefficients as dc
    codegen._DOP853.clear()
    saved = sys.modules.pop("scipy.integrate._ivp.dop853_coefficients")
    try:
        mine = codegen._dop853_coefficients()          # (read from scipy's file)
    finally:
        sys.modules["scipy.integrate._ivp.dop853_coefficients"] = saved
    assert mine is not dc
    for name in ("A", "B", "C", "E3", "E5", "D"):
        assert np.array_equal(getattr(mine, name), getattr(dc, name))
    assert mine.N_STAGES == dc.N_STAGES
    for method in ("DOP853", "RK8"):
        codegen._DOP853.clear()
        a = codegen._tableau(method)
        codegen._DOP853["mod"] = dc
        b = codegen._tableau(method)
        assert all(np.array_equal(x, y) for x, y in zip(a[:5], b[:5])) and a[5] == b[5]


def _env(tmp_path):
    return dict(os.environ, BLOCKSIM_CACHE_DIR=str(tmp_path / "cache"))


def test_compiled_run_does_not_import_scipy_integrate(tmp_path):
    code = ("import sys, blocksim\n"
            f"r = blocksim.run({str(ROOT / 'diagrams' / 'skeleton.yaml')!r}, engine='compiled')\n"
            "assert r.solver['engine'] == 'compiled', r.solver\n"
            "print(sorted(m for m in sys.modules if m.startswith(('scipy.integrate', "
            "'matplotlib', 'pandas', 'dask'))))\n")
    out = subprocess.run([sys.executable, "-c", code], env=_env(tmp_path), capture_output=True,
                         text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_console_command_exits_with_its_code_and_output(tmp_path):
    """``blocksim run`` ends without the interpreter's teardown (cli.entry): its output is
    complete, its files written, its exit code kept."""
    exe = Path(sys.executable).with_name("blocksim")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "blocksim.cli"]
    out = tmp_path / "o"
    r = subprocess.run(cmd + ["run", str(ROOT / "diagrams" / "skeleton.yaml"), "--out", str(out),
                              "--engine", "interpreted"], env=_env(tmp_path),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("ok: ") and r.stdout.endswith(")\n")
    assert json.loads((out / "run.json").read_text())["status"] == "ok"
    assert (out / "signals.csv").read_text().count("\n") > 10
    bad = tmp_path / "bad.yaml"
    bad.write_text("blocks: [\n")
    r = subprocess.run(cmd + ["run", str(bad)], env=_env(tmp_path), capture_output=True,
                       text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: ")

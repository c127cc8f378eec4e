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

from blocksim.engine.native import codegen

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


@pytest.mark.slow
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


def _matrix():
    rng = np.random.default_rng(3)
    data = rng.standard_normal((1001, 5)) * 10.0 ** rng.integers(-300, 300, (1001, 5))
    data[0, :] = [np.inf, -np.inf, np.nan, -0.0, 5e-324]
    return data


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork on this platform")
def test_csv_split_between_two_processes_is_the_same_text(tmp_path, monkeypatch):
    from blocksim.engine.output import results, shortest
    monkeypatch.setattr(shortest, "library", lambda: None)     # (repr's path: the split)
    data = _matrix()
    sig = {"a": data[:, 0], "v": data[:, 1:]}
    t = np.arange(data.shape[0]) * 0.1
    monkeypatch.setattr(results, "CSV_SPLIT_VALUES", 10**12)
    results.write_csv(tmp_path / "one.csv", t, sig)
    monkeypatch.setattr(results, "CSV_SPLIT_VALUES", 10)
    monkeypatch.setattr(results, "_can_fork", lambda: True)
    results.write_csv(tmp_path / "two.csv", t, sig)
    one = (tmp_path / "one.csv").read_text()
    assert one == (tmp_path / "two.csv").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.csv", "two.csv"]  # no .part
    rows = [ln.split(",") for ln in one.splitlines()[1:]]
    assert np.array_equal(np.array(rows, dtype=float)[:, 1:], data, equal_nan=True)
    # the child cannot write its half: this process writes it, the text is the same
    with open(tmp_path / "three.csv", "w", encoding="utf-8", newline="") as fh:
        fh.write(one.splitlines()[0] + "\n")
        results._write_rows_split(fh, results.signal_matrix(t, sig),
                                  tmp_path / "no-such-folder" / "x.part")
    assert (tmp_path / "three.csv").read_text() == one


_SPLIT_RUN = """
import sys, blocksim
from blocksim.engine.native import codegen
if {force}:
    codegen._split_ok = lambda plan: True
r = blocksim.run({diagram!r}, engine="compiled")
assert r.solver["engine"] == "compiled", r.solver
print(repr([r.t.tolist()] + [v.tolist() for v in r.signals.values()]))
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork on this platform")
@pytest.mark.slow
def test_glue_compiled_by_two_processes_is_the_same_code(tmp_path):
    """A new structure's glue compiled half in a forked child (codegen._exec_split): the run
    is the same as with one process compiling it all, and the child's functions are in
    numba's cache for the next run."""
    diagram = str(ROOT / "diagrams" / "skeleton.yaml")
    outs = []
    for force in (True, False):
        env = dict(os.environ, BLOCKSIM_CACHE_DIR=str(tmp_path / f"c{force}"))
        env.pop("NUMBA_CACHE_DIR", None)
        if not force:
            env["BLOCKSIM_SPLIT_COMPILE"] = "0"
        outs.append(subprocess.run([sys.executable, "-c", _SPLIT_RUN.format(
            force=force, diagram=diagram)], env=env, capture_output=True, text=True,
            check=True).stdout)
    assert outs[0] == outs[1]
    cached = {p.name.split(".")[1].split("-")[0]
              for p in (tmp_path / "cTrue" / "kernels" / "__pycache__").glob("*.nbi")}
    assert "_event_calls" in cached and "_rhs" in cached


@pytest.mark.slow
def test_cache_warm_compiles_the_diagrams_it_is_given(tmp_path, monkeypatch, capsys):
    from blocksim import cli
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.diagram.reader import load
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path / "cache"))
    # (numba's part here; the ahead-of-time libraries it also builds: tests/test_aot.py)
    monkeypatch.setenv("BLOCKSIM_AOT", "0")
    diagram = ROOT / "diagrams" / "skeleton.yaml"
    plan = codegen.generate(compile_diagram(load(diagram)))
    codegen._LOADED.pop(plan.key, None)
    assert not codegen.is_cached(plan)
    assert cli.main(["cache", "--warm", str(diagram)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("blocksim's bytecode: ") and "\nengine loop: " in out
    assert "skeleton.yaml: " in out
    # the bytecode of blocksim's modules is on disk (read even with PYTHONDONTWRITEBYTECODE)
    import importlib.util
    from blocksim.engine.output import ryu
    for mod in (cli, ryu):
        assert Path(importlib.util.cache_from_source(mod.__file__)).is_file()
    codegen._LOADED.pop(plan.key, None)
    assert codegen.is_cached(plan)                      # numba's files are on disk
    assert cli.main(["cache", "--warm", str(tmp_path / "none.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert [p.name for p in cli.shipped_diagrams()] == ["mrac_master_slave.yaml",
                                                        "skeleton.yaml"]


def test_the_warm_ups_bar_says_what_it_compiles_and_how_far_along(tmp_path, monkeypatch):
    """engine/native/warmup.py's bar, from a status file as the builders write it: the items
    done count their usual cost, one under way its time so far (at most 95 % of its cost),
    and the bar names what is being compiled."""
    import io
    import time as _time
    from blocksim.engine.native import warmup, warmlock
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("BLOCKSIM_WARM_STATUS", raising=False)
    t = _time.time()
    items = ["loop-c0.0.4.1.1.0.1.1.1.0.1.0.0", "glue-abc", "formatter"]
    warmlock._NAMES["abc"] = "mrac_master_slave.yaml"
    for kind, what, dt in (("start", items[1], -20.0), ("done", items[1], -14.0),
                           ("start", items[0], -15.0)):
        with open(warmlock.status_path(), "a") as fh:
            fh.write(json.dumps({"event": kind, "what": what, "t": t + dt, "pid": 1}) + "\n")
    bar = warmup.Bar(items, stream=io.StringIO())
    frac, running = bar.fraction(warmlock.read_status(), t)
    cost = warmup.COST
    assert frac == pytest.approx((cost["glue"] + 15.0) / (cost["glue"] + cost["loop-spec"]
                                                         + cost["formatter"]), rel=1e-6)
    assert running == ["the loop specialised to RK4"]
    with bar:
        _time.sleep(0.6)
    out = bar.stream.getvalue()
    assert "\r[" in out and "%" in out and "now: the loop specialised to RK4" in out
    assert warmlock.busy() is False           # (no background stage holds the lock)
    # the loop built by its own process (--kernel) while the glue's builder waited for it:
    # both say start and done; it counts once, and is no longer under way
    for kind, what, dt in (("start", items[0], -9.0), ("done", items[0], -2.0),
                           ("done", items[0], -1.0), ("start", items[2], -1.0)):
        with open(warmlock.status_path(), "a") as fh:
            fh.write(json.dumps({"event": kind, "what": what, "t": t + dt, "pid": 2}) + "\n")
    frac, running = bar.fraction(warmlock.read_status(), t)
    assert frac == pytest.approx((cost["glue"] + cost["loop-spec"] + 1.0) /
                                 (cost["glue"] + cost["loop-spec"] + cost["formatter"]),
                                 rel=1e-6)
    assert running == ["the CSV writer"]

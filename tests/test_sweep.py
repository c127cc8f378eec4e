"""Studies (engine/study/, engine/sweep_cli.py): designs, metrics, backends, resuming.

The diagrams are tiny (x' = a x, integrated by RK4 with a fixed step, so a run takes
milliseconds and its result is known: x(t) = x0 e^(a t)); one test runs the paper's diagram
for half a second through its study file.
"""
from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from blocksim import cli
from blocksim.engine.study import DaskBackend, ProcessBackend, SerialBackend, Study, StudyError, load_study, parse_dist, parse_values, run_study
from blocksim.engine.study.metrics import evaluate_metric

ROOT = Path(__file__).resolve().parents[1]

GROWTH = """
blocksim: 1
title: exponential growth
context: {a: 1, x0: 1, T: 0.1, final_time: 1}
blocks:
  int:   {type: integrator, initial: x0}
  g:     {type: gain, gain: a}
  delay: {type: time_delay, delay: T, initial: 0}
links:
  - int.y -> g.u, delay.u
  - g.y -> int.u
solver: {method: RK4, step: 1e-2, final_time: final_time}
record: {every: 0.01, signals: {x: int.y, xd: delay.y}}
"""

METRICS = (("x_end", "final(x)"), ("x_max", "max(after(0.5, abs(x)))"),
           ("area", "integral(x)"), ("x_rms", "rms(between(0.2, 0.8, x - xd))"))


@pytest.fixture
def growth(tmp_path) -> Path:
    p = tmp_path / "growth.yaml"
    p.write_text(GROWTH.lstrip())
    return p


def grid_study(path, **kw) -> Study:
    kw.setdefault("grid", (parse_values("x0", "1,2"), parse_values("a", "-1:2:3")))
    kw.setdefault("metrics", METRICS)
    return Study(str(path), **kw)


def run_cli(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


# -- the three backends give the same numbers ---------------------------------------------
@pytest.mark.slow
def test_grid_gives_the_same_metrics_serial_pool_and_dask(growth, tmp_path):
    study = grid_study(growth)
    assert study.n_runs == 6
    tables = {}
    for name, backend in (("serial", SerialBackend()), ("pool", ProcessBackend(2)),
                          ("dask", DaskBackend(local_workers=2))):
        rep = run_study(study, tmp_path / name, backend)
        assert rep.executed == 6 and rep.failed == 0 and not rep.interrupted
        df = pd.read_parquet(tmp_path / name / "runs.parquet")
        assert list(df.columns[:7]) == ["run", "x0", "a", "x_end", "x_max", "area", "x_rms"]
        tables[name] = df
    ref = tables["serial"]
    # the grid: first axis slowest
    assert ref["x0"].tolist() == [1, 1, 1, 2, 2, 2]
    assert ref["a"].tolist() == [-1, 0.5, 2, -1, 0.5, 2]
    assert (ref["status"] == "ok").all()
    # against the exact solution x0 e^(a t) (RK4, h = 1e-2: relative error ~1e-10)
    exact = ref["x0"] * np.exp(ref["a"])
    assert np.allclose(ref["x_end"], exact, rtol=1e-8, atol=0)
    exact_area = ref["x0"] * np.expm1(ref["a"]) / ref["a"]
    assert np.allclose(ref["area"], exact_area, rtol=1e-4)      # trapezoid, h = 1e-2
    for name in ("pool", "dask"):
        for col in ("run", "x0", "a", "x_end", "x_max", "area", "x_rms", "status"):
            assert tables[name][col].tolist() == ref[col].tolist(), (name, col)
    # the CSV copy holds the same doubles
    csv = pd.read_csv(tmp_path / "pool" / "runs.csv")
    assert csv["x_end"].tolist() == ref["x_end"].tolist()


@pytest.mark.slow
def test_the_study_is_shipped_once_not_reloaded(growth, tmp_path, monkeypatch):
    """Workers compile from the shipped Diagram: the YAML file may even be gone."""
    study = grid_study(growth)
    study.load_diagram()
    growth.unlink()
    rep = run_study(study, tmp_path / "out", ProcessBackend(2))
    assert rep.executed == 6 and rep.failed == 0


# -- failures ------------------------------------------------------------------------------
@pytest.mark.slow
def test_a_failing_run_is_recorded_and_the_others_go_on(growth, tmp_path, capsys):
    code, out, err = run_cli(capsys, "sweep", growth, "--grid", "a=-1,1e4",
                             "--grid", "T=0.1,-0.1", "--metric", "x_end=final(x)",
                             "--workers", "2", "--out", tmp_path / "out")
    assert code == 1                               # some run failed
    assert "4/4 runs done (1 ok, 3 failed)" in out
    df = pd.read_parquet(tmp_path / "out" / "runs.parquet").set_index(["a", "T"])
    assert df.loc[(-1, 0.1), "status"] == "ok"
    assert df.loc[(-1, 0.1), "x_end"] == pytest.approx(math.exp(-1), rel=1e-8)
    # a parameter the diagram rejects: the compile step's message
    for a in (-1, 1e4):
        row = df.loc[(a, -0.1)]
        assert row["status"] == "failed" and math.isnan(row["x_end"])
        assert "delay" in row["error"] and "block 'delay'" in row["error"]
    # a blow-up: the simulation's message, naming the time and the block
    row = df.loc[(1e4, 0.1)]
    assert row["status"] == "failed" and "block 'g'" in row["error"] and "t = " in row["error"]
    assert "run 1 failed" in err


# -- resuming ------------------------------------------------------------------------------
class Stop:
    """A progress callback that presses Ctrl-C after ``n`` finished runs."""

    def __init__(self, n):
        self.n, self.calls = n, 0

    def __call__(self, done, failed):
        self.calls += 1
        if self.calls >= self.n:
            raise KeyboardInterrupt


@pytest.mark.parametrize("backend", [SerialBackend, lambda: ProcessBackend(2)],
                         ids=["serial", "pool"])
@pytest.mark.slow
def test_resume_after_an_interruption_runs_only_the_missing_runs(growth, tmp_path, backend):
    study = grid_study(growth)
    out = tmp_path / "out"
    rep = run_study(study, out, backend(), progress=Stop(2))
    assert rep.interrupted and rep.executed == 2
    # the table on disk is consistent: exactly the finished runs, readable
    df = pd.read_parquet(out / "runs.parquet")
    assert sorted(df["run"]) == sorted(rep.executed_runs) and (df["status"] == "ok").all()
    assert len(pd.read_csv(out / "runs.csv")) == 2
    # a kill while writing the journal leaves a torn last line: that run is simply redone
    with open(out / "runs.jsonl", "a") as fh:
        fh.write('{"run": 5, "x0": 2')
    rep2 = run_study(study, out, SerialBackend())
    assert rep2.skipped == 2 and rep2.executed == 4
    assert sorted(rep2.executed_runs) == sorted(set(range(6)) - set(rep.executed_runs))
    full = pd.read_parquet(out / "runs.parquet")
    assert full["run"].tolist() == list(range(6)) and (full["status"] == "ok").all()
    ref = run_study(study, tmp_path / "ref", SerialBackend()).table
    assert full["x_end"].tolist() == ref["x_end"].tolist()
    # once more: nothing to do
    assert run_study(study, out, SerialBackend()).executed == 0


def test_resume_from_the_command_line_and_a_changed_study(growth, tmp_path, capsys):
    out = tmp_path / "out"
    base = ["sweep", growth, "--grid", "a=-1,0.5", "--grid", "x0=1:3:3",
            "--metric", "x_end=final(x)", "--workers", "1", "--out", out]
    # a first, partial sweep (only the runs of a = -1) ...
    code, _, _ = run_cli(capsys, *base[:2], "--grid", "a=-1", *base[4:])
    assert code == 0
    # ... is another study: it is not silently mixed in
    code, _, err = run_cli(capsys, *base)
    assert code == 2 and "another study" in err and "grid" in err
    code, stdout, _ = run_cli(capsys, *base, "--overwrite")
    assert code == 0 and "6 runs now" in stdout
    lines = (out / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text("\n".join(lines[:4]) + "\n")   # lose two runs
    code, stdout, _ = run_cli(capsys, *base)
    assert code == 0 and "2 runs now" in stdout and "4 done before" in stdout
    code, stdout, _ = run_cli(capsys, *base)
    assert "nothing to run" in stdout and "6 done before" in stdout
    info = json.loads((out / "study.json").read_text())
    assert info["n_runs"] == 6 and info["parameters"] == ["a", "x0"]


# -- random designs ------------------------------------------------------------------------
@pytest.mark.slow
def test_sweep_engine_option_runs_each_engine_with_the_same_metrics(growth, tmp_path,
                                                                    capsys):
    tables = {}
    for engine in ("interpreted", "compiled"):
        out = tmp_path / engine
        code, _, err = run_cli(capsys, "sweep", growth, "--grid", "a=-1,0.5", "--metric",
                               "x_end=final(x)", "--metric", "xd_end=final(xd)",
                               "--workers", "1", "--engine", engine, "--out", out)
        assert code == 0, err
        tables[engine] = pd.read_csv(out / "runs.csv")
        assert (tables[engine]["engine"] == engine).all()
    a, b = tables["interpreted"], tables["compiled"]
    np.testing.assert_allclose(b["x_end"], a["x_end"], rtol=1e-9)
    np.testing.assert_allclose(b["xd_end"], a["xd_end"], rtol=1e-9)
    np.testing.assert_allclose(a["x_end"], np.exp(np.array([-1.0, 0.5])), rtol=1e-6)


def test_random_parameters_come_from_the_seed(growth, tmp_path):
    dists = (parse_dist("a", "normal(0.5, 0.2)"), parse_dist("x0", "uniform(1, 3)"))
    s = Study(str(growth), grid=(parse_values("T", "0.1,0.2"),), dists=dists, samples=4,
              seed=7, metrics=(("x_end", "final(x)"),))
    assert s.n_runs == 8
    p1 = [s.run_params(i) for i in range(8)]
    assert p1 == [Study(str(growth), grid=s.grid, dists=dists, samples=4, seed=7
                        ).run_params(i) for i in range(8)]
    other = Study(str(growth), grid=s.grid, dists=dists, samples=4, seed=8)
    assert all(p1[i]["a"] != other.run_params(i)["a"] for i in range(8))
    # sample k draws the same values at every grid point (common random numbers)
    assert [p["a"] for p in p1[:4]] == [p["a"] for p in p1[4:]]
    assert len({p["a"] for p in p1[:4]}) == 4
    assert all(1 <= p["x0"] <= 3 for p in p1)
    # adding a distribution leaves the others' draws unchanged
    more = Study(str(growth), grid=s.grid, dists=dists[:1], samples=4, seed=7)
    assert [more.run_params(i)["a"] for i in range(8)] == [p["a"] for p in p1]
    # the runs use those values exactly
    rep = run_study(s, tmp_path / "mc", SerialBackend())
    df = rep.table
    assert df["a"].tolist() == [p["a"] for p in p1]
    assert df["sample"].tolist() == [0, 1, 2, 3] * 2
    assert np.allclose(df["x_end"], df["x0"] * np.exp(df["a"]), rtol=1e-8)


def test_seeded_sweep_from_the_command_line_reproduces(growth, tmp_path, capsys):
    args = ["sweep", growth, "--grid", "T=0.1,0.2", "--samples", "3", "--dist",
            "a=uniform(-1,1)", "--seed", "11", "--metric", "x_end=final(x)", "--workers", "1"]
    for d in ("r1", "r2"):
        assert run_cli(capsys, *args, "--out", tmp_path / d)[0] == 0
    t1 = pd.read_parquet(tmp_path / "r1" / "runs.parquet")
    t2 = pd.read_parquet(tmp_path / "r2" / "runs.parquet")
    assert t1["a"].tolist() == t2["a"].tolist() and t1["x_end"].tolist() == t2["x_end"].tolist()
    assert list(t1.columns[:4]) == ["run", "sample", "T", "a"]


# -- metrics ---------------------------------------------------------------------------------
def test_metric_functions_on_hand_made_signals():
    t = np.linspace(0, 10, 11)
    x = t.copy()                            # 0, 1, ..., 10
    v = np.stack([t, -t], axis=1)           # a vector signal
    env = {"x": x, "v": v}
    ctx = {"k": 2.0}

    def m(text):
        return evaluate_metric("m", text, t, env, ctx)

    assert m("max(x)") == 10 and m("min(x)") == 0 and m("mean(x)") == 5
    assert m("max(before(4, x))") == 4 and m("min(after(4, x))") == 4
    assert m("mean(between(2, 4, x))") == 3
    assert m("final(before(4.5, x))") == 4 and m("initial(after(2.5, x))") == 3
    assert m("rms(x)") == pytest.approx(math.sqrt(np.mean(x ** 2)))
    assert m("std(x)") == pytest.approx(np.std(x))
    assert m("integral(x)") == pytest.approx(50)
    assert m("integral(after(5, x))") == pytest.approx((100 - 25) / 2)
    assert m("at(2.5, x)") == 2.5 and m("argmax(abs(x - 3.2))") == 10
    assert m("argmin(abs(x - 3.2))") == 3
    assert m("max(norm(v))") == pytest.approx(10 * math.sqrt(2))
    assert m("max(v[1])") == 0 and m("k * final(x)") == 20
    assert m("max(x * (t >= 5))") == 10
    assert m("min(max(x, 3))") == 3        # two arguments: still elementwise
    assert math.isnan(m("max(after(20, x))"))
    with pytest.raises(Exception, match="one value per recorded sample"):
        m("abs(x)")
    with pytest.raises(Exception, match="2 values"):
        m("max(v)")


def test_metrics_and_names_are_checked_before_anything_runs(growth, tmp_path, capsys):
    out = tmp_path / "out"
    cases = [
        (["--metric", "e=max(abs(xx))"], "unknown name 'xx' (did you mean 'x'"),
        (["--metric", "e=abs(x)"], "one value per recorded sample"),
        (["--metric", "e=maxx(x)"], "unknown function 'maxx'"),
        (["--metric", "e=max(x"], "syntax error"),
        (["--grid", "aa=1,2"], "'aa' is not a context entry"),
        (["--grid", "a=1:2"], "START:STOP:N"),
        (["--grid", "a=1,2", "--set", "a=3"], "both set"),
        (["--dist", "a=gauss(0,1)", "--samples", "2"], "unknown distribution 'gauss'"),
        (["--dist", "a=uniform(0,1)"], "--samples"),
        (["--metric", "status=final(x)"], "reserved"),
        (["--grid", "a=1,2", "--metric", "a=final(x)"], "both a grid and a metric"),
    ]
    for extra, msg in cases:
        code, _, err = run_cli(capsys, "sweep", growth, *extra, "--workers", "1",
                               "--out", out)
        assert code == 2, (extra, err)
        assert err.startswith("error: ") and msg in err, (extra, err)
        assert not out.exists()                    # nothing ran, nothing written


def test_a_scipy_method_on_the_compiled_engine_is_refused_before_anything_runs(tmp_path,
                                                                                capsys):
    d = tmp_path / "lsoda.yaml"
    d.write_text(GROWTH.lstrip().replace("method: RK4, step: 1e-2", "method: LSODA"))
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, "sweep", d, "--grid", "a=1,2", "--metric", "e=final(x)",
                           "--workers", "1", "--engine", "compiled", "--out", out)
    assert code == 2 and "LSODA is ODEPACK's" in err and "'auto'" in err
    assert not out.exists()


# -- kept signals, study files, plots ---------------------------------------------------------
def test_keep_signals_decimated(growth, tmp_path):
    s = grid_study(growth, keep_signals=True, every=0.1)
    run_study(s, tmp_path / "out", SerialBackend())
    files = sorted((tmp_path / "out" / "signals").glob("run_*.npz"))
    assert [f.name for f in files] == [f"run_{i:06d}.npz" for i in range(6)]
    z = np.load(files[5])
    assert np.allclose(z["t"], np.linspace(0, 1, 11)) and z["x"].shape == (11,)
    assert z["x"][-1] == pytest.approx(2 * math.exp(2), rel=1e-8)
    assert not any((tmp_path / "out").glob("*.tmp*"))


def test_study_file_with_overrides_and_plots(growth, tmp_path, capsys):
    sub = tmp_path / "studies"
    sub.mkdir()
    study = sub / "growth_study.yaml"
    study.write_text(textwrap.dedent("""
        study: 1
        title: growth against a and x0
        diagram: ../growth.yaml          # relative to this file
        set: {final_time: 2}
        grid:
          a: -1:1:3                      # a range (not YAML's base-60 number)
          x0: [1, 2]
        metrics:
          x_end: final(x)
        out: results/growth
        """).lstrip())
    s = load_study(str(study))
    assert s.grid[0].values == (-1.0, 0.0, 1.0) and s.sets == (("final_time", 2),)
    import os
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        code, stdout, _ = run_cli(capsys, "sweep", study, "--set", "final_time=0.5",
                                  "--metric", "x_max=max(x)", "--workers", "1")
    finally:
        os.chdir(cwd)
    assert code == 0, stdout
    df = pd.read_parquet(tmp_path / "results" / "growth" / "runs.parquet")
    assert list(df.columns[:5]) == ["run", "a", "x0", "x_end", "x_max"]
    assert np.allclose(df["x_end"], df["x0"] * np.exp(0.5 * df["a"]), rtol=1e-8)
    d = tmp_path / "results" / "growth"
    code, stdout, _ = run_cli(capsys, "plot-sweep", d)                 # a heat map
    assert code == 0 and (d / "sweep_x_end.png").read_bytes()[:4] == b"\x89PNG"
    code, _, _ = run_cli(capsys, "plot-sweep", d, "--metric", "x_max", "--x", "a", "--by",
                         "x0", "--out", tmp_path / "line.png")
    assert code == 0 and (tmp_path / "line.png").stat().st_size > 1000
    code, _, err = run_cli(capsys, "plot-sweep", d, "--metric", "nope")
    assert code == 2 and "not one of the study's metrics" in err
    # errors in a study file name its line
    bad = sub / "bad.yaml"
    bad.write_text("study: 1\ndiagram: ../growth.yaml\ngrid:\n  a: 1:2\n")
    code, _, err = run_cli(capsys, "sweep", bad)
    assert code == 2 and "bad.yaml:4:" in err


def test_paper_study_file_parses_and_one_point_runs(tmp_path, capsys):
    s = load_study(str(ROOT / "diagrams" / "studies" / "friction_dt.yaml"))
    assert s.n_runs == 18 and s.params == ("dt", "Aw", "Cw")
    assert s.grid[0].values == (1e-4, 1e-3) and s.grid[1].values == (20.0, 30.0, 40.0)
    assert dict(s.sets)["final_time"] == 30
    assert dict(s.metrics)["e_after_5"] == "max(after(5, abs(qM - qS)))"
    code, stdout, err = run_cli(
        capsys, "sweep", ROOT / "diagrams" / "studies" / "friction_dt.yaml",
        "--set", "final_time=0.5", "--grid", "dt=1e-3", "--grid", "Aw=30", "--grid", "Cw=20,40",
        "--metric", "e_after_02=max(after(0.2, abs(qM - qS)))", "--out", tmp_path / "fdt",
        "--workers", "1")   # (in this process: each worker compiled the paper's structure)
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "fdt" / "runs.parquet")
    assert df["Cw"].tolist() == [20, 40] and (df["status"] == "ok").all()
    assert np.isfinite(df["e_after_02"]).all() and (df["e_after_02"] > 0).all()
    assert df["e_after_5"].isna().all()            # no sample after 5 s in a 0.5 s run


def test_grid_syntax():
    assert parse_values("a", "1:5:3").values == (1.0, 3.0, 5.0)
    assert parse_values("a", "1e-4:1e-2:3:log").values == pytest.approx((1e-4, 1e-3, 1e-2))
    assert parse_values("a", "1e-4, 2*pi").values == (1e-4, 2 * math.pi)
    assert parse_values("a", [1, "2"]).values == (1.0, 2.0)
    for bad in ("1:2", "1:2:0", "1:2:x", "x,y", "1,1", "-1:1:3:log"):
        with pytest.raises(StudyError):
            parse_values("a", bad)

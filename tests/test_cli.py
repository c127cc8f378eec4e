"""The command line and the result files (cli.py, engine/results.py, plotting.py, draw.py).

Most cases call ``cli.main(argv)`` in-process (fast); a few run the real console entry in a
subprocess (exit codes, no traceback, Ctrl-C).
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.compile.palette import default_registry

ROOT = Path(__file__).resolve().parents[1]
SKELETON = ROOT / "diagrams" / "skeleton.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(rows[0]))


def _samples(path) -> int:
    """The rows of a results CSV; 0 when there is none (or it is empty)."""
    try:
        return read_csv(path)[1].shape[0]
    except (OSError, IndexError, ValueError):
        return 0


def write(tmp_path, name, text):
    p = tmp_path / f"{name}.yaml"
    p.write_text(textwrap.dedent(text).lstrip())
    return p


# -- run ---------------------------------------------------------------------------------------
def test_run_skeleton_writes_the_three_files_matching_the_api(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, _ = run_cli(capsys, "run", SKELETON, "--out", out)
    assert code == 0
    assert "1000 samples" in stdout and str(out) in stdout
    header, data = read_csv(out / "signals.csv")
    assert header == ["t", "y", "held"]
    ref = blocksim.run(SKELETON)
    # repr() round-trips exactly: the CSV holds the very same doubles
    assert np.array_equal(data[:, 0], ref.t)
    assert np.array_equal(data[:, 1], ref["y"])
    assert np.array_equal(data[:, 2], ref["held"])
    npz = np.load(out / "signals.npz")
    assert sorted(npz.files) == ["held", "t", "y"]
    assert np.array_equal(npz["t"], ref.t) and np.array_equal(npz["y"], ref["y"])
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "ok" and info["error"] is None
    assert info["diagram"] == str(SKELETON)
    assert info["source_sha256"] == hashlib.sha256(SKELETON.read_bytes()).hexdigest()
    assert info["title"].startswith("Xcos skeleton")
    assert info["context"] == {"f": 5, "T": 0.01, "dt": 0.001}
    assert info["overrides"] == {}
    assert info["solver"]["method"] == "auto" and info["solver"]["final_time"] == 1.0
    assert info["solver"]["algorithm"] == "Dormand-Prince 5(4) <-> Radau IIA (5), automatic"
    assert info["statistics"]["recorded_samples"] == 1000
    assert info["statistics"]["events"] == ref.stats.events
    assert info["t_end"] == 1.0
    assert set(info["versions"]) >= {"blocksim", "python", "numpy", "scipy", "networkx",
                                     "yaml", "matplotlib"}
    assert info["command"][:2] == ["blocksim", "run"]
    assert info["wall_time"] > 0 and info["date"]


def test_default_output_directory_is_runs_stem(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = run_cli(capsys, "run", SKELETON, "--final-time", "0.1")
    assert code == 0
    assert (tmp_path / "runs" / "skeleton" / "signals.csv").is_file()
    assert "runs/skeleton" in stdout


def test_set_override_shifts_the_delay_and_is_recorded(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, _ = run_cli(capsys, "run", SKELETON, "--set", "T=0.02", "--out", out)
    assert code == 0
    _, data = read_csv(out / "signals.csv")
    t, y = data[:, 0], data[:, 1]
    assert np.all(y[t < 0.02 - 1e-12] == 0.0)
    after = t >= 0.02 - 1e-12
    assert np.abs(y[after] - np.sin(2 * np.pi * 5 * (t[after] - 0.02) + 0.5)).max() < 1e-12
    assert np.array_equal(y, blocksim.run(SKELETON, set={"T": "0.02"})["y"])
    info = json.loads((out / "run.json").read_text())
    assert info["overrides"] == {"T": 0.02}            # (read as the file would: a number)
    assert info["context"]["T"] == 0.02


def test_final_time_and_solver_options(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, _ = run_cli(capsys, "run", SKELETON, "--final-time", "0.5", "--solver", "rk45",
                         "--rtol", "1e-8", "--atol", "1e-9", "--max-step", "0.005",
                         "--out", out)
    assert code == 0
    _, data = read_csv(out / "signals.csv")
    assert data.shape[0] == 500 and data[-1, 0] == pytest.approx(0.499)
    s = json.loads((out / "run.json").read_text())["solver"]
    assert (s["method"], s["rtol"], s["atol"], s["max_step"], s["final_time"]) == \
        ("RK45", 1e-8, 1e-9, 0.005, 0.5)


def test_a_scipy_method_on_the_compiled_engine_exits_2_pointing_to_auto(tmp_path, capsys):
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, "run", SKELETON, "--solver", "LSODA", "--engine",
                           "compiled", "--out", out)
    assert code == 2 and not out.exists()                   # (refused before anything)
    assert err.count("\n") == 1 and "LSODA is ODEPACK's" in err and "'auto'" in err
    code, _, err = run_cli(capsys, "run", SKELETON, "--solver", "scipy.Radau", "--engine",
                           "compiled", "--out", out)
    assert code == 2 and "scipy.Radau" in err and "'Radau'" in err


def test_lsoda_runs_interpreted_on_the_auto_engine_with_a_notice_when_long(
        tmp_path, capsys, monkeypatch):
    from blocksim.engine import simulate as sim
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, "run", SKELETON, "--solver", "LSODA", "--out", out)
    assert code == 0 and "notice" not in err                # (a short run: no notice)
    s = json.loads((out / "run.json").read_text())["solver"]
    assert (s["method"], s["engine"]) == ("LSODA", "interpreted")
    assert s["algorithm"] == "ODEPACK's LSODA (Adams <-> BDF, automatic), through scipy"
    monkeypatch.setattr(sim, "AUTO_WORK", 1)               # (as if it were long)
    code, _, err = run_cli(capsys, "run", SKELETON, "--solver", "LSODA", "--out", out)
    notes = [ln for ln in err.splitlines() if ln.startswith("notice:")]
    assert code == 0 and len(notes) == 1
    assert "'auto'" in notes[0] and "running interpreted" in notes[0]


def test_solvers_lists_every_method_with_its_algorithm_and_engines(capsys):
    from blocksim.engine.compile.model import SCIPY_METHODS, SOLVER_ALGORITHMS
    code, out, _ = run_cli(capsys, "solvers")
    assert code == 0
    rows = {ln.split()[0]: ln for ln in out.splitlines()[1:] if not ln.startswith("(")}
    assert list(rows) == list(SOLVER_ALGORITHMS)
    for name, algo in SOLVER_ALGORITHMS.items():
        assert algo in rows[name]
        assert ("compiled" in rows[name]) == (name not in SCIPY_METHODS)
    assert "(the default)" in rows["auto"] and "(scipy.LSODA is LSODA)" in out
    # the run command's help names every method too
    help_text = " ".join(cli.build_parser()._subparsers._group_actions[0]
                         .choices["run"].format_help().split())
    for name in SOLVER_ALGORITHMS:
        assert name in help_text, name


def test_vector_signal_gets_one_column_per_element(tmp_path, capsys):
    p = write(tmp_path, "vec", """
        blocksim: 1
        blocks:
          c: {type: constant, value: [1.5, -2]}
          i: {type: integrator, initial: [0, 0]}
        links:
          - c.y -> i.u
        solver: {final_time: 1}
        record: {every: 0.25, signals: {x: i.y, c: c.y}}
        """)
    code, _, _ = run_cli(capsys, "run", p, "--out", tmp_path / "o")
    assert code == 0
    header, data = read_csv(tmp_path / "o" / "signals.csv")
    assert header == ["t", "x[0]", "x[1]", "c[0]", "c[1]"]
    assert np.allclose(data[:, 1], 1.5 * data[:, 0], atol=1e-9)
    assert np.allclose(data[:, 2], -2 * data[:, 0], atol=1e-9)
    npz = np.load(tmp_path / "o" / "signals.npz")
    assert npz["x"].shape == (data.shape[0], 2)


def test_plot_writes_a_png(tmp_path, capsys):
    out = tmp_path / "o"
    code, stdout, _ = run_cli(capsys, "run", SKELETON, "--plot", "--out", out)
    assert code == 0
    png = out / "signals.png"
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 20_000
    assert "signals.png" in stdout
    assert json.loads((out / "run.json").read_text())["plots"] == ["signals.png"]


# -- a run that fails --------------------------------------------------------------------------
BLOWUP = """
    blocksim: 1
    blocks:
      s: {type: signal, expr: 1/(1-t)}
      i: {type: integrator}
    links:
      - s.y -> i.u
    solver: {method: Radau, final_time: 2, rtol: 1e-3, atol: 1e-3}
    record: {every: 0.01, signals: {s: s.y, x: i.y}}
    """
# (Radau's step underflows at the pole, t = 1; RK45, and auto while non-stiff, step across it
# at this tolerance, as scipy's RK45 does: the stages never land near enough)


def test_failed_run_exits_1_and_keeps_the_partial_results(tmp_path, capsys):
    p = write(tmp_path, "blowup", BLOWUP)
    out = tmp_path / "o"
    code, stdout, err = run_cli(capsys, "run", p, "--out", out, "--plot")
    assert code == 1
    assert err.startswith("error: ")
    assert "t = 1" in err and "block 's'" in err
    assert "failed" in stdout
    header, data = read_csv(out / "signals.csv")
    assert header == ["t", "s", "x"]
    t = data[:, 0]
    assert t.size >= 100 and np.all(np.diff(t) > 0)
    assert 0.99 <= t[-1] <= 1.0                         # rows up to the failure, not beyond
    assert np.allclose(data[:100, 1], 1 / (1 - t[:100]), rtol=1e-12)
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed"
    assert info["error_block"] == "s" and info["error_time"] == pytest.approx(1.0)
    assert "step size underflowed" in info["error"]     # 1/(1-t): inf at the pole
    assert info["t_end"] <= 1.0
    assert (out / "signals.npz").is_file() and (out / "signals.png").is_file()


# -- bad input ---------------------------------------------------------------------------------
BAD = {
    "unknown_type": ("""
        blocksim: 1
        blocks:
          src: {type: sinus}
        """, 3, "src", None, ["unknown block type 'sinus'", "did you mean 'sine'"]),
    "unknown_parameter": ("""
        blocksim: 1
        blocks:
          src: {type: sine, amplitud: 2}
        """, 3, "src", None, ["unknown parameter 'amplitud'", "'amplitude'"]),
    "missing_parameter": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          d: {type: time_delay}
        links:
          - src.y -> d.u
        """, 4, "d", None, ["missing parameter 'delay'"]),
    "negative_delay": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          d:
            type: time_delay
            delay: -0.1
        links:
          - src.y -> d.u
        """, 6, "d", None, ["parameter 'delay' must be > 0", "-0.1"]),
    "zero_clock_period": ("""
        blocksim: 1
        blocks:
          clk: {type: clock, period: 0}
        """, 3, "clk", None, ["parameter 'period' must be > 0"]),
    "unknown_port": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          sc: {type: scope}
        links:
          - src.out -> sc.u
        """, 6, "src", "out", ["no output port 'out'", "its output ports are: y"]),
    "unconnected_input": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          g: {type: gain}
        """, 4, "g", "u", ["input is not connected"]),
    "input_driven_twice": ("""
        blocksim: 1
        blocks:
          a: {type: sine}
          b: {type: constant}
          sc: {type: scope}
        links:
          - a.y -> sc.u
          - b.y -> sc.u
        """, 8, "sc", "u", ["input driven twice", "a.y", "line 7"]),
    "size_mismatch": ("""
        blocksim: 1
        blocks:
          c: {type: constant, value: [1, 2, 3]}
          i: {type: integrator, initial: [0, 0]}
        links:
          - c.y -> i.u
        """, 6, "i", "u", ["size mismatch", "size 3", "expects 2"]),
    "algebraic_loop": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          s: {type: sum, signs: "+-"}
          g: {type: gain, gain: 2}
        links:
          - src.y -> s.u1
          - s.y -> g.u
          - g.y -> s.u2
        """, 4, "s", None, ["algebraic loop", "s.y -> g.u -> g.y -> s.u2 -> s.y"]),
    "duplicate_block": ("""
        blocksim: 1
        blocks:
          src: {type: sine}
          src: {type: constant}
        """, 4, None, None, ["duplicate key 'src'", "line 3"]),
    "yaml_syntax": ("""
        blocksim: 1
        blocks:
          src: {type: sine
          sc: {type: scope}
        """, 4, None, None, ["YAML syntax error"]),
}


@pytest.mark.parametrize("command", ["run", "validate"])
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_exits_2_naming_file_line_block_port(tmp_path, capsys, case, command):
    text, line, block, port, needles = BAD[case]
    p = write(tmp_path, case, text)
    code, stdout, err = run_cli(capsys, command, p, *(["--out", tmp_path / "o"]
                                                      if command == "run" else []))
    assert code == 2
    assert stdout == ""
    assert not (tmp_path / "o").exists()
    lines = err.splitlines()
    assert lines and all(ln.startswith("error: ") for ln in lines)
    where = f"{p}:{line}: "
    if block is not None:
        where += f"block '{block}'" + (f", port '{port}'" if port else "") + ": "
    hit = [ln for ln in lines if ln.startswith("error: " + where)]
    assert hit, f"no line starting with {where!r} in:\n{err}"
    for needle in needles:
        assert any(needle in ln for ln in hit), f"{needle!r} not in {hit}"


def test_unknown_set_name(tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", SKELETON, "--set", "Tdelay=3", "--out", tmp_path)
    assert code == 2
    assert f"error: {SKELETON}: --set Tdelay=3: no context entry 'Tdelay'" in err
    assert "the context has: f, T, dt" in err


def test_bad_options(tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", SKELETON, "--set", "T")
    assert code == 2 and "must read name=value" in err
    code, _, err = run_cli(capsys, "run", SKELETON, "--rtol", "-1")
    assert code == 2 and "--rtol" in err
    code, _, err = run_cli(capsys, "run", SKELETON, "--solver", "Euler", "--out", tmp_path)
    assert code == 2 and "unknown solver method 'Euler'" in err
    code, _, err = run_cli(capsys, "run", SKELETON, "--set", "T=2*(", "--out", tmp_path)
    assert code == 2 and "--set context 'T'" in err


def test_missing_file(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    for command in ("run", "validate", "draw"):
        code, _, err = run_cli(capsys, command, missing)
        assert code == 2
        assert err == f"error: {missing}: no such file\n"


# -- validate ----------------------------------------------------------------------------------
def test_validate_summary(capsys):
    code, out, _ = run_cli(capsys, "validate", SKELETON)
    assert code == 0
    assert out.startswith("ok: 4 blocks, 2 links, 1 activation links, 0 continuous states")
    assert "clocks: clk (every 0.001 s from 0 s)" in out


# -- blocks ------------------------------------------------------------------------------------
def test_blocks_lists_every_palette_type(capsys):
    code, out, _ = run_cli(capsys, "blocks")
    assert code == 0
    reg = default_registry()
    listed = {ln.split(" - ")[0].strip() for ln in out.splitlines()
              if ln.startswith("  ") and not ln.startswith("    ") and " - " in ln}
    assert listed == set(reg.names())
    for cat in {reg.get(n).category for n in reg.names()}:
        assert f"{cat}:" in out.splitlines()
    assert "gain (matrix; default 1)" in out
    assert "period (float; required; > 0; [s])" in out
    assert "event outputs: out" in out


def test_blocks_one_type_shows_its_docstring(capsys):
    code, out, _ = run_cli(capsys, "blocks", "gain")
    assert code == 0
    assert out.startswith("  gain - Gain.")
    assert "Equation: y = gain * u" in out and "inputs: u (inherited)" in out
    code, _, err = run_cli(capsys, "blocks", "gian")
    assert code == 2 and "did you mean 'gain'" in err


def test_blocks_markdown_reference(capsys):
    code, out, _ = run_cli(capsys, "blocks", "--markdown")
    assert code == 0
    assert out.startswith("# Block reference\n")
    for name in default_registry().names():
        assert f"### `{name}`" in out
    assert "| `delay` | float | required | > 0 | s |" in out


# -- draw --------------------------------------------------------------------------------------
def test_draw_writes_a_png(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run_cli(capsys, "draw", SKELETON)
    assert code == 0
    png = tmp_path / "runs" / "skeleton" / "diagram.png"
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 10_000
    fb = write(tmp_path, "feedback", """
        blocksim: 1
        blocks:
          ref: {type: step, time: 0.5}
          err: {type: sum, signs: "+-"}
          g:   {type: gain, gain: 2}
          int: {type: integrator}
          clk: {type: clock, period: 0.1}
          sh:  {type: samphold}
        links:
          - ref.y -> err.u1
          - err.y -> g.u
          - g.y -> int.u
          - int.y -> err.u2, sh.u
        events:
          - clk -> sh
        """)
    code, _, _ = run_cli(capsys, "draw", fb, "--out", tmp_path / "fb.png")
    assert code == 0 and (tmp_path / "fb.png").read_bytes()[:8] == PNG_MAGIC


def test_layout_is_left_to_right_with_feedback_removed():
    from blocksim.engine.output.draw import _Edge, layout
    edges = [_Edge("a", "y", "b", "u", False), _Edge("b", "y", "c", "u", False),
             _Edge("c", "y", "b", "u2", False), _Edge("k", "out", "c", "in", True)]
    pos, back = layout(["a", "b", "c", "k"], edges, frozenset({"k"}))
    assert back == {("c", "b")}
    assert pos["a"][0] < pos["b"][0] < pos["c"][0]
    assert pos["k"][1] > pos["c"][1] and pos["k"][0] == pytest.approx(pos["c"][0])


# -- progress bar ------------------------------------------------------------------------------
class FakeTTY:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_progress_bar_only_on_a_terminal_and_cleared():
    s = FakeTTY(True)
    bar = cli.Progress(s, delay=0.0)
    bar(0.5, 1.0)
    assert s.text.startswith("\r[") and "50%" in s.text
    bar.clear()
    assert s.text.endswith("\r") and s.text.rsplit("\r", 2)[1].strip() == ""
    quiet = FakeTTY(False)
    bar = cli.Progress(quiet, delay=0.0)
    bar(0.5, 1.0)
    bar.clear()
    assert quiet.text == ""
    late = FakeTTY(True)
    bar = cli.Progress(late, delay=60.0)
    bar(0.5, 1.0)
    assert late.text == ""                # short runs show nothing


# -- real processes ----------------------------------------------------------------------------
def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_subprocess_run_and_errors(tmp_path):
    exe = Path(sys.executable).with_name("blocksim")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "blocksim.cli"]
    r = subprocess.run(cmd + ["run", str(SKELETON), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=_env(), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""                  # no progress bar when stderr is not a terminal
    assert (tmp_path / "o" / "run.json").is_file()
    bad = write(tmp_path, "bad", BAD["algebraic_loop"][0])
    r = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(bad)], capture_output=True,
                       text=True, env=_env(), cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and f"{bad}:4: block 's': algebraic loop" in r.stderr
    blow = write(tmp_path, "blowup", BLOWUP)
    r = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(blow)], capture_output=True,
                       text=True, env=_env(), cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert (tmp_path / "runs" / "blowup" / "signals.csv").is_file()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.slow
def test_ctrl_c_writes_what_was_recorded_and_exits_130(tmp_path):
    p = write(tmp_path, "long", """
        blocksim: 1
        blocks:
          s: {type: sine}
          i: {type: integrator}
        links:
          - s.y -> i.u
        solver: {final_time: 1e5, max_step: 1e-4}
        record: {every: 0.01, signals: {x: i.y}}
        """)
    # the structure compiled here first (numba's cache on disk), so that the child's signal
    # lands in its run, not in its compile (which stops with nothing written)
    d = blocksim.loads(p.read_text().replace("final_time: 1e5", "final_time: 1"), path="w.yaml")
    blocksim.run(d, engine="compiled")
    # (a child started from a background shell may inherit SIGINT ignored: it restores
    # Python's)
    # into the run: its output folder is claimed (locked) before the run starts (on a busy
    # machine start-up alone can take more than a fixed sleep), then the structure's code
    # loads; a signal that lands before the run, or before its second sample (loading took
    # longer than the wait: the suite on two workers with a build beside them), leaves
    # nothing or one row written, and a child is started again, into a new folder, with
    # twice the wait
    for attempt, wait in enumerate((1.5, 3.0, 6.0, 12.0)):
        out = tmp_path / f"o{attempt}"
        code = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
                f"import cli; sys.exit(cli.main(['run', {str(p)!r}, '--out', {str(out)!r}]))")
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, env=_env(), cwd=tmp_path)
        try:
            deadline = time.monotonic() + 120
            while not (out / ".blocksim.lock").exists() and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(wait)
            proc.send_signal(signal.SIGINT)
            stdout, stderr = proc.communicate(timeout=60)
        finally:                # (a child that did not stop is not left running: a
            if proc.poll() is None:     # signal lost in numba's callbacks, before
                proc.kill()             # engine/native/interrupts.py, ran on for 20 min)
                proc.communicate()
        if _samples(out / "signals.csv") > 1:
            break
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted"
    _, data = read_csv(out / "signals.csv")
    assert 0 < data[-1, 0] < 1e5 and data.shape[0] > 1


def test_docs_blocks_md_is_the_current_palette():
    """docs/blocks.md is `blocksim blocks --markdown`; regenerate it when a block changes:
    blocksim blocks --markdown > docs/blocks.md"""
    import io
    from contextlib import redirect_stdout

    from blocksim.cli import main as cli_main

    buf = io.StringIO()
    with redirect_stdout(buf):
        assert cli_main(["blocks", "--markdown"]) == 0
    path = Path(__file__).resolve().parents[1] / "docs" / "blocks.md"
    assert buf.getvalue() == path.read_text(encoding="utf-8")


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)


def test_the_command_imports_nothing_heavy_before_its_own_handling():
    """``import blocksim.cli`` (what the ``blocksim`` script runs first, outside any handler)
    imports neither numpy nor the compile step: the package's API names are imported when
    first used (PEP 562), so a Ctrl-C in that time is the command's to report."""
    code = ("import sys, blocksim.cli\n"
            "print(sorted(m for m in ('numpy', 'blocksim.engine.compile.model', "
            "'blocksim.engine.simulate') if m in sys.modules))\n"
            "import blocksim\n"
            "print(blocksim.load.__module__, blocksim.Model.__name__)")
    p = _python(code)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == ["[]", "blocksim Model"]


def test_a_ctrl_c_before_the_commands_handling_is_one_line_and_130():
    """SIGINT while main still imports and parses (before its try): entry reports it in one
    line and exits 130, without Python's traceback. (The child puts Python's SIGINT handler
    back first: started from a background shell, as in CI, it inherits SIGINT ignored.)"""
    code = ("import os, signal, sys\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "import blocksim.cli as c\n"
            "real = c.build_parser\n"
            "def parser():\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    return real()\n"
            "c.build_parser = parser\n"
            "sys.argv = ['blocksim', 'validate', 'nothing.yaml']\n"
            "c.entry()\n")
    p = _python(code)
    assert p.returncode == 130
    assert "Traceback" not in p.stderr
    assert p.stderr.strip() == "error: interrupted (before the command began: nothing written)"

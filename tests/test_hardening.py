"""Hostile and careless input (issue 13): each case a clean error naming the file (and line),
exit 2, no traceback; the limits of docs/diagram-format.md hold."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.diagram import yamlio
from blocksim.engine.diagram.expr import MAX_DEPTH, MAX_LENGTH
from blocksim.engine.errors import DiagramError

BASE = "blocksim: 1\nblocks:\n  c: {type: constant, value: 1}\n"


def problem(text: str):
    """The one problem a diagram text has (its compile step included)."""
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(blocksim.loads(text, path="d.yaml"))
    assert len(exc.value.problems) >= 1
    return exc.value.problems[0]


def cli_error(capsys, tmp_path, text, *args):
    p = tmp_path / "d.yaml"
    p.write_text(text)
    code = cli.main(["validate" if not args else "run", str(p), *args,
                     *(["--out", str(tmp_path / "o")] if args else [])])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("error: ") and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("char", ["\x00", "\x1b"])
def test_a_control_character_is_named_with_its_line(char):
    p = problem(BASE + f"  d: {{type: constant, value: 2{char}}}\n")
    assert p.where.line == 4 and f"U+{ord(char):04X}" in p.message


def test_yaml_nested_past_the_limit_is_refused():
    deep = "[" * 500 + "1" + "]" * 500
    p = problem(BASE + f"  d: {{type: constant, value: {deep}}}\n")
    assert "nested" in p.message and str(yamlio.MAX_DEPTH) in p.message
    just = "[" * (yamlio.MAX_DEPTH + 2) + "1" + "]" * (yamlio.MAX_DEPTH + 2)
    p = problem(BASE + f"  d: {{type: constant, value: {just}}}\n")
    assert f"more than {yamlio.MAX_DEPTH} levels" in p.message and p.where.line == 4


@pytest.mark.parametrize("section", ["context", "figures"])
def test_an_alias_bomb_is_refused_quickly(section):
    lines = [f"{section}:", "  a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    prev = "a"
    for k in "bcdefghi":                       # 10^9 values once expanded
        lines.append(f"  {k}: &{k} [" + ", ".join([f"*{prev}"] * 10) + "]")
        prev = k
    t0 = time.perf_counter()
    p = problem(BASE + "\n".join(lines) + "\n")
    assert time.perf_counter() - t0 < 30        # (a guard against a hang, not a timing test)
    assert "more than 1,000,000 YAML values" in p.message


@pytest.mark.parametrize("expr, what", [
    ("-" * 900 + "1", f"nested more than {MAX_DEPTH} levels"),
    ("not " * 3000 + "1", f"at most {MAX_LENGTH:,}"),
    ("+".join(["1"] * 100_000), ""),
])
def test_huge_or_deep_expressions_are_refused(expr, what):
    p = problem("blocksim: 1\ncontext:\n  k: '" + expr + "'\nblocks:\n"
                "  c: {type: constant, value: k}\n")
    assert p.where.line == 3 and what in p.message


def test_a_huge_expression_in_a_parameter_is_refused():
    p = problem("blocksim: 1\nblocks:\n  c: {type: constant, value: '"
                + "+".join(["1"] * 100_000) + "'}\n")
    assert p.where.block == "c"


@pytest.mark.parametrize("setting, message", [
    ("start_time: null", "'start_time' must be a number, got nothing (null)"),
    ("max_step: null", "'max_step' must be a number, got nothing (null)"),
    ("max_step: 0/0", "'max_step': cannot evaluate: ZeroDivisionError"),
    ("max_step: 5e-324", "would take more than 1e+10 steps"),
    ("step: 1e-12", "would take more than 1e+10 steps"),
    ("rtol: true", "'rtol' must be a number, got True"),
])
def test_bad_solver_settings_are_reported_before_the_run(setting, message):
    p = problem(BASE + f"solver: {{{setting}}}\n")
    assert message in p.message and p.where.line == 4


@pytest.mark.parametrize("args, message", [
    (("--final-time", "1/0"), "'final_time' (given on the command line): cannot evaluate: "
                              "ZeroDivisionError"),
    (("--rtol", "10**400"), "'rtol' (given on the command line): cannot evaluate: "
                            "OverflowError"),
    (("--max-step", "1%0"), "'max_step' (given on the command line): cannot evaluate: "
                            "ZeroDivisionError"),
])
def test_bad_solver_options_are_reported_before_the_run(capsys, tmp_path, args, message):
    assert message in cli_error(capsys, tmp_path, BASE, *args)
    assert not (tmp_path / "o").exists()         # nothing ran


def test_an_empty_vector_parameter_is_refused():
    p = problem("blocksim: 1\nblocks:\n  s: {type: sine}\n"
                "  d: {type: time_delay, delay: 0.1, initial: []}\nlinks: [s.y -> d.u]\n")
    assert p.where.block == "d" and "initial" in p.message and "at least one number" in p.message


def test_a_boolean_is_not_a_format_version():
    p = problem(BASE.replace("blocksim: 1", "blocksim: true"))
    assert "format version True is not supported" in p.message


def test_set_reads_a_value_as_the_file_would(tmp_path, capsys):
    p = tmp_path / "d.yaml"
    p.write_text("blocksim: 1\ncontext: {zc: true, k: 2}\nblocks:\n  s: {type: sine}\n"
                 "  q: {type: saturation, zero_crossing: zc}\n  g: {type: gain, gain: k}\n"
                 "links: [s.y -> q.u, q.y -> g.u]\n")
    assert cli.main(["validate", str(p), "--set", "zc=false", "--set", "k=2*3"]) == 0
    assert cli.set_value("false") is False and cli.set_value("1e-3") == 1e-3
    assert cli.set_value("[1, 2]") == (1, 2) and cli.set_value("2*T") == "2*T"


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
def test_a_value_going_bad_between_steps_fails_the_run_at_its_time(engine):
    """No state, no event: one solver step spans the run, the grid samples are passes of
    their own; log(1 - t) is -inf at t = 1 and the run fails there, keeping what it had."""
    r = blocksim.run(blocksim.loads(
        "blocksim: 1\nblocks:\n  s: {type: signal, expr: 'log(1-t)'}\n"
        "solver: {final_time: 2}\nrecord: {signals: {y: s.y}, every: 0.1}\n", path="d.yaml"),
        engine=engine, check=False)
    assert r.status == "failed" and r.error.block == "s"
    assert r.error.time == pytest.approx(1.0, abs=1e-9) and r.t_end == pytest.approx(1.0)
    assert r.t.size == 11 and r["y"][-1] == -np.inf
    np.testing.assert_allclose(r["y"][:-1], np.log(1 - r.t[:-1]), rtol=1e-14)


# ---- results: checked before the run, never mixed with an earlier run's ----------------------
SLOW = ("blocksim: 1\nblocks:\n  s: {type: sine}\n  i: {type: integrator}\n"
        "links: [s.y -> i.u]\nsolver: {method: RK4, step: 1e-4, final_time: 1}\n"
        "record: {signals: {x: i.y}, every: 0.01}\n")


def write(tmp_path, text=SLOW):
    p = tmp_path / "d.yaml"
    p.write_text(text)
    return str(p)


def test_an_out_that_is_a_file_is_refused_before_the_run(tmp_path, capsys):
    (tmp_path / "o").write_text("not a folder")
    code = cli.main(["run", write(tmp_path), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "is a file, not a folder" in err
    assert (tmp_path / "o").read_text() == "not a folder"


def test_a_run_stopped_while_writing_never_leaves_the_earlier_runs_status(tmp_path, capsys,
                                                                          monkeypatch):
    import json
    from blocksim.engine.output import results
    out = tmp_path / "o"
    assert cli.main(["run", write(tmp_path), "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["status"] == "ok"

    def stopped(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(results, "write_npz", stopped)
    code = cli.main(["run", write(tmp_path), "--out", str(out)])
    assert code == 130
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "writing" and info["run_status"] == "ok"
    assert not list(out.glob(".*.tmp*"))               # no temporary file left behind


def test_no_space_left_is_exit_1_naming_the_file(tmp_path, capsys, monkeypatch):
    import errno
    from blocksim.engine.output import results

    def full(path, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    monkeypatch.setattr(results, "write_csv", full)
    code = cli.main(["run", write(tmp_path), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 1 and "No space left on device" in err and "signals.csv" in err


def test_two_runs_into_one_out_do_not_interleave(tmp_path, capsys):
    import fcntl
    out = tmp_path / "o"
    out.mkdir()
    with open(out / ".blocksim.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code = cli.main(["run", write(tmp_path), "--out", str(out)])
    assert code == 2 and "another blocksim run is writing" in capsys.readouterr().err
    assert not (out / "run.json").exists()


#: a plugin block that passes its input through and, once its run passes t = 0.6, writes the
#: file named by BLOCKSIM_TEST_MARK: the sign, for a test, that the run is in its loop
MARKER = """\
import os
from blocksim.engine.block import Block
_MARK = os.environ.get("BLOCKSIM_TEST_MARK")
_DONE = [False]
class Marker(Block):
    type_name = "test_marker"
    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("y", size=1)
    @staticmethod
    def outputs(t, x, z, u, p, y):
        if t > 0.6 and not _DONE[0] and _MARK:
            _DONE[0] = True
            with open(_MARK, "w") as fh:
                fh.write(repr(t))
        y.y[0] = u.u[0]
"""


def in_the_loop(tmp_path, argv, mark, timeout=120):
    """A ``blocksim`` child running a diagram with the :data:`MARKER` block, returned once
    the marker file says the run is past t = 0.6 (no sleep: the child says so itself)."""
    import os
    import subprocess
    import sys
    env = dict(os.environ, BLOCKSIM_TEST_MARK=str(mark))
    p = subprocess.Popen([sys.executable, "-m", "blocksim.cli", *argv], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + timeout
    while not (mark.exists() and mark.read_text()) and p.poll() is None:
        if time.monotonic() > deadline:
            p.kill()
            p.communicate()
            raise AssertionError("the run did not reach t = 0.6")
        time.sleep(0.01)
    return p


@pytest.mark.parametrize("signame, code", [("SIGTERM", 143), ("SIGHUP", 129)])
@pytest.mark.slow
def test_sigterm_and_sighup_stop_a_run_like_ctrl_c(tmp_path, signame, code):
    import json
    import os
    import signal
    (tmp_path / "marker.py").write_text(MARKER)
    text = ("blocksim: 1\nplugins: [marker.py]\nblocks:\n  s: {type: sine}\n"
            "  m: {type: test_marker}\n  i: {type: integrator}\n"
            "links: [s.y -> m.u, m.y -> i.u]\n"
            "solver: {method: RK4, step: 1e-4, final_time: 1000}\n"
            "record: {signals: {x: i.y}, every: 0.01}\n")
    out = tmp_path / "o"
    p = in_the_loop(tmp_path, ["run", write(tmp_path, text), "--engine", "interpreted",
                               "--out", str(out)], tmp_path / "mark")
    try:
        os.kill(p.pid, getattr(signal, signame))
        _, err = p.communicate(timeout=60)
    finally:                                            # (never left running)
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == code, err
    assert "interrupted at t = " in err and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    # (t_end: the last sample's time or later; the samples t = 0, 0.01, ..., 0.6 at least)
    assert info["status"] == "interrupted" and 0.6 <= info["t_end"] < 1000
    rows = (out / "signals.csv").read_text().count("\n") - 1
    assert rows == info["statistics"]["recorded_samples"] >= 61


def test_a_recording_too_large_for_memory_with_nowhere_to_stream_is_refused_first(monkeypatch):
    from blocksim.engine import simulate as simulate_mod
    from blocksim.engine.errors import SimulationError
    d = blocksim.loads("blocksim: 1\nblocks:\n  c: {type: clock, period: 1e-8}\n"
                       "  s: {type: sine}\n  h: {type: samphold}\nlinks: [s.y -> h.u]\n"
                       "events: [c -> h]\nsolver: {final_time: 10}\n"
                       "record: {on: c, signals: {y: h.y}}\n", path="d.yaml")
    t0 = time.perf_counter()
    with pytest.raises(SimulationError) as exc:          # (a run that cannot start)
        blocksim.run(d, engine="interpreted", record_dir=False)     # (nowhere to stream)
    assert "1,000,000,0" in str(exc.value) and "GiB" in str(exc.value)
    assert "no folder to stream it into" in str(exc.value)
    assert time.perf_counter() - t0 < 30
    monkeypatch.setattr(simulate_mod, "MAX_RECORDING_BYTES", 1000)   # the limit is the test
    with pytest.raises(SimulationError, match="record less often"):
        blocksim.run(d, final_time=1e-6, engine="interpreted", record_dir=False)


@pytest.mark.slow
def test_a_corrupted_compiled_cache_repairs_itself(tmp_path, monkeypatch):
    import warnings
    from pathlib import Path
    from blocksim.engine.native import codegen
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    skeleton = Path(__file__).resolve().parents[1] / "diagrams" / "skeleton.yaml"
    m = blocksim.compile(str(skeleton))
    codegen._LOADED.clear()                            # (compiled into this cache folder)
    assert blocksim.run(m, engine="compiled").solver["engine"] == "compiled"
    files = list((tmp_path / "kernels" / "__pycache__").glob("*.nbi"))
    assert files
    for f in files:
        f.write_text("garbage")                        # a crash while numba wrote its index
    codegen._LOADED.clear()                            # (as in a new process)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = blocksim.run(m, engine="compiled")
    assert r.solver["engine"] == "compiled", [str(x.message) for x in w]
    assert not [x for x in w if "compiled run stopped" in str(x.message)]
    assert all(f.read_bytes() != b"garbage" for f in files if f.exists())   # written anew


# ---- code a diagram names ----------------------------------------------------------------------
def test_a_module_outside_the_diagrams_folder_is_not_imported(tmp_path, capsys):
    p = tmp_path / "d.yaml"
    p.write_text('blocksim: 1\nblocks:\n  z: {type: "this:Foo"}\n')
    assert cli.main(["validate", str(p)]) == 2
    out = capsys.readouterr()
    assert "module 'this'" in out.err and "--trust-code" in out.err
    assert "Beautiful is better" not in out.out          # the Zen of Python was not printed


@pytest.mark.parametrize("where", ["absolute", "parent"])
def test_a_plugin_file_outside_the_diagrams_folder_needs_trust(tmp_path, capsys, where,
                                                               monkeypatch):
    (tmp_path / "lib").mkdir()
    (tmp_path / "d").mkdir()
    plugin = tmp_path / "lib" / "p.py"
    plugin.write_text("raise SystemExit('this plugin ran')\n")
    ref = str(plugin) if where == "absolute" else "../lib/p.py"
    d = tmp_path / "d" / "d.yaml"
    d.write_text(f"blocksim: 1\nplugins: [{ref}]\nblocks:\n  c: {{type: constant, value: 1}}\n")
    assert cli.main(["validate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "lies outside the diagram's folder" in err and "this plugin ran" not in err
    assert err.count("\n") == 1 and ":2:" in err            # one line, naming the line
    monkeypatch.delenv("BLOCKSIM_TRUST_CODE", raising=False)
    code = cli.main(["validate", str(d), "--trust-code"])    # asked: the file is imported
    assert code == 2 and "this plugin ran" in capsys.readouterr().err


def _descendants(pid: int) -> set[int]:
    """The pids below ``pid`` (Linux /proc)."""
    import glob
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        for f in glob.glob(f"/proc/{p}/task/*/children"):
            try:
                kids = [int(k) for k in open(f).read().split()]
            except (OSError, ValueError):
                continue
            for k in kids:
                if k not in out:
                    out.add(k)
                    todo.append(k)
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGKILL"])
@pytest.mark.slow
def test_a_sweep_stopped_leaves_no_worker_computing(tmp_path, signame):
    import os
    import signal
    import subprocess
    import sys
    if not os.path.isdir("/proc/self/task"):
        pytest.skip("needs Linux's /proc")
    d = tmp_path / "d.yaml"
    d.write_text(SLOW.replace("final_time: 1", "final_time: 200").replace(
        "i: {type: integrator}", "i: {type: integrator}\n  g: {type: gain, gain: k}").replace(
        "links: [s.y -> i.u]", "links: [s.y -> g.u, g.y -> i.u]").replace(
        "blocksim: 1\n", "blocksim: 1\ncontext: {k: 1}\n"))
    p = subprocess.Popen([sys.executable, "-m", "blocksim.cli", "sweep", str(d), "--grid",
                          "k=1,2,3,4", "--metric", "m=max(x)", "--workers", "2",
                          "--engine", "interpreted", "--out", str(tmp_path / "s")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    workers: set[int] = set()
    while time.monotonic() < deadline:
        workers = _descendants(p.pid)
        if len(workers) >= 3:                 # the forkserver and two workers
            break
        time.sleep(0.2)
    assert len(workers) >= 3, workers
    time.sleep(2.0)                           # computing
    try:
        os.kill(p.pid, getattr(signal, signame))
        p.communicate(timeout=60)
    finally:                                  # (never left running)
        if p.poll() is None:
            p.kill()
            p.communicate()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.2)
    assert not [w for w in workers if _alive(w)]
    if signame == "SIGTERM":
        assert p.returncode == 143


def test_a_sweeps_set_reads_a_value_as_the_file_would(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text("blocksim: 1\ncontext: {zc: true, k: 1}\nblocks:\n  s: {type: sine}\n"
                 "  q: {type: saturation, zero_crossing: zc}\n  g: {type: gain, gain: k}\n"
                 "  i: {type: integrator}\nlinks: [s.y -> q.u, q.y -> g.u, g.y -> i.u]\n"
                 "solver: {final_time: 0.2}\nrecord: {signals: {x: i.y}}\n")
    code = cli.main(["sweep", str(d), "--grid", "k=1,2", "--set", "zc=false", "--metric",
                     "m=max(x)", "--workers", "1", "--out", str(tmp_path / "s")])
    assert code == 0, capsys.readouterr().err


def _lines(v):
    """A read value with every line it carries (LMap/LSeq), for an exact comparison."""
    if isinstance(v, yamlio.LMap):
        return ("map", v.line, sorted((repr(k), v.lines[k], _lines(x)) for k, x in v.items()))
    if isinstance(v, yamlio.LSeq):
        return ("seq", v.line, list(v.lines), [_lines(x) for x in v])
    return (type(v).__name__, repr(v))


def test_libyaml_and_the_pure_python_reader_read_the_same():
    """yamlio reads with libyaml when PyYAML has it; the pure-Python reader it falls back to
    for errors must give the same values and lines for every file that reads."""
    if yamlio._CLoader is yamlio._Loader:
        pytest.skip("PyYAML without libyaml here")
    root = Path(__file__).resolve().parents[1]
    texts = [p.read_text() for p in sorted(root.glob("[bd]*/**/*.yaml"))]
    texts += ["a: &x {k: 1e-4, on: yes, t: 1:30, n: .nan, i: -0x1F}\nb: {<<: *x, k: 2}\n",
              "- [1, 2.5, true, ~, 'q', \"é\"]\n- {a: [ {b: 1} ]}\n", "", "# only a comment\n"]
    assert len(texts) > 10
    for text in texts:
        c = yamlio.load_yaml(text, "f.yaml")
        saved = yamlio._CLoader
        yamlio._CLoader = yamlio._Loader                    # (the pure-Python reader)
        try:
            py = yamlio.load_yaml(text, "f.yaml")
        finally:
            yamlio._CLoader = saved
        assert _lines(c) == _lines(py)


def test_an_error_is_the_pure_python_reader_s_message():
    """libyaml's messages do not name what they found: a file it refuses is read again by
    the pure-Python reader, whose message is the one reported."""
    cases = {"a: *nope\n": "undefined alias 'nope'", "a:\n\tb: 1\n": "a tab (column 1)",
             "a: 1\nb: é\x01\n": "U+0001 at column 5"}
    for text, part in cases.items():
        with pytest.raises(DiagramError) as e:
            yamlio.load_yaml(text, "f.yaml")
        assert part in str(e.value) and "f.yaml:" in str(e.value)

"""Nothing lost at the edges (issue 31, docs/reliability.md): signals at any instant, memory
running out, studies at scale, a compiled-code cache anywhere, stiff problems on explicit
methods, a full disk."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli

ROOT = Path(__file__).resolve().parents[1]
SKELETON = ROOT / "diagrams" / "skeleton.yaml"


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT.parent) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


# ---- the compiled-code cache wherever numba keeps it ------------------------------------------
@pytest.mark.slow
def test_a_corrupt_cache_under_numba_cache_dir_is_removed_and_compiled_again(tmp_path,
                                                                            monkeypatch):
    import warnings

    from numba.core import config

    from blocksim.engine.native import codegen
    from blocksim.engine.run import loop  # noqa: F401  (loaded from its usual cache first)
    numba_dir = tmp_path / "numba"
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path / "bs"))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(numba_dir))
    monkeypatch.setattr(config, "CACHE_DIR", str(numba_dir))
    m = blocksim.compile(str(SKELETON))
    codegen._LOADED.clear()
    assert blocksim.run(m, engine="compiled").solver["engine"] == "compiled"
    plan = codegen.generate(m)
    where = codegen._numba_cache_of(codegen.cache_dir() / "kernels" / f"bsk_{plan.key}.py")
    assert numba_dir in where.parents                  # (numba wrote it there)
    files = list(where.glob(f"bsk_{plan.key}*.nbi"))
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


# ---- studies at scale, and their arguments ------------------------------------------------------
GROWTH = """\
blocksim: 1
context: {a: 1, x0: 1}
blocks:
  int: {type: integrator, initial: x0}
  g:   {type: gain, gain: a}
links:
  - int.y -> g.u
  - g.y -> int.u
solver: {method: RK4, step: 1e-2, final_time: 0.2}
record: {every: 0.01, signals: {x: int.y}}
"""


def _sweep(capsys, tmp_path, *args, out=None):
    d = tmp_path / "growth.yaml"
    d.write_text(GROWTH)
    out = out or tmp_path / "o"
    code = cli.main(["sweep", str(d), "--workers", "1", "--metric", "e=final(x)",
                     "--out", str(out), *args])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err


def test_study_sizes_are_checked_before_anything_is_allocated(tmp_path, capsys, monkeypatch):
    import tracemalloc
    cases = [
        (["--grid", "a=1:2:1000000000"], "asks for 1,000,000,000 values"),
        (["--grid", "a=1:2:100000", "--grid", "x0=1:2:1000"],
         "the study has 100,000,000 runs (100,000 x 1,000)"),
        (["--dist", "a=uniform(0,1)", "--samples", "1000000000000"],
         "the study has 1,000,000,000,000 runs (1 grid point(s) x 1,000,000,000,000 samples)"),
    ]
    _sweep(capsys, tmp_path, *cases[0][0])                # (the modules imported first)
    tracemalloc.start()
    try:
        for extra, msg in cases:
            code, _, err = _sweep(capsys, tmp_path, *extra)
            assert code == 2 and err.startswith("error: ") and msg in err, (extra, err)
            assert "at most" in err
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # (the axis of 100,000 values, parsed and checked as Python floats: 9.1 MiB; the 1e9
    # values or 1e8 runs asked for would be gigabytes)
    assert peak < 32 * 2**20, peak
    monkeypatch.setenv("BLOCKSIM_MEMORY", "1M")            # what this process can get
    code, _, err = _sweep(capsys, tmp_path, "--grid", "a=1:2:10000")
    assert code == 2 and "its table would take about 9.77 MiB" in err, err
    assert "BLOCKSIM_MEMORY 1 MiB" in err
    assert not (tmp_path / "o").exists()                  # nothing written


def test_each_bad_study_argument_gets_a_clear_error(tmp_path, capsys):
    cases = [
        (["--seed", "-1", "--dist", "a=uniform(0,1)", "--samples", "2"],
         "argument --seed: must be >= 0, got -1"),
        (["--grid", "a=1,,2"], "grid 'a': value 2 of '1,,2' is empty"),
        (["--grid", "a=1,2,"], "grid 'a': value 3 of '1,2,' is empty"),
    ]
    for extra, msg in cases:
        code, _, err = _sweep(capsys, tmp_path, *extra)
        assert code == 2 and msg in err, (extra, err)
    (tmp_path / "growth.yaml").write_text(GROWTH)
    f = tmp_path / "s.yaml"
    f.write_text("study: 1\ndiagram: growth.yaml\nrandom:\n  samples: 2\n  seed: -1\n"
                 "  dist: {a: 'uniform(0, 1)'}\nmetrics: {e: final(x)}\n")
    code = cli.main(["sweep", str(f), "--workers", "1", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "the seed must be a whole number >= 0, got -1" in err, err
    assert not (tmp_path / "o").exists()


def test_a_study_s_out_is_locked_as_a_run_s(tmp_path, capsys):
    import fcntl
    out = tmp_path / "o"
    out.mkdir()
    with open(out / ".blocksim.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, _, err = _sweep(capsys, tmp_path, "--grid", "a=1,2", out=out)
    assert code == 2 and "another blocksim study or run is writing there" in err, err
    assert not (out / "study.json").exists()


def test_the_done_line_reports_only_a_table_of_this_study(tmp_path, capsys, monkeypatch):
    """A folder that comes to hold another study meanwhile (a writer that ignores the lock):
    one error line, exit 2, no "runs done"."""
    from blocksim.engine.study import store
    real = store.Store.write_table

    def write_table(self):
        real(self)
        info = self.dir / "study.json"
        other = json.loads(info.read_text())
        other["hash"] = "another study's"
        info.write_text(json.dumps(other))
    monkeypatch.setattr(store.Store, "write_table", write_table)
    code, out, err = _sweep(capsys, tmp_path, "--grid", "a=1,2")
    assert code == 2 and "runs done" not in out, out
    assert [line for line in err.splitlines() if line] == [
        f"error: {tmp_path / 'o'}: study.json no longer holds this study (another one wrote "
        "there meanwhile); run it again into its own --out"], err


@pytest.mark.slow
def test_two_identical_sweeps_into_one_out_compute_each_run_once(tmp_path):
    import re
    (tmp_path / "growth.yaml").write_text(GROWTH)
    cmd = [sys.executable, "-m", "blocksim.cli", "sweep", str(tmp_path / "growth.yaml"),
           "--grid", "a=-1:1:40", "--metric", "e=final(x)", "--workers", "1",
           "--engine", "interpreted", "--out", str(tmp_path / "o")]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=_env(), cwd=tmp_path) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    executed = 0
    for p, (out, err) in zip(procs, outs):
        assert "Traceback" not in err
        if p.returncode == 2:               # the lock held by the other
            assert "another blocksim study or run is writing there" in err, err
        else:
            assert p.returncode == 0, err
            assert "40/40 runs done" in out, out
            m = re.search(r"(\d+) runs? now", out)
            executed += int(m.group(1)) if m else 0
    assert executed == 40                    # every run computed once, by one of them
    rows = [json.loads(line) for line in (tmp_path / "o" / "runs.jsonl").read_text().splitlines()]
    assert sorted(r["run"] for r in rows) == list(range(40))


# ---- signals at any instant ------------------------------------------------------------------
def _run_child(args, timeout=300, preexec=None, **env):
    exe = Path(sys.executable).with_name("blocksim")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "blocksim.cli"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True,
                          env=_env(**env), timeout=timeout, preexec_fn=preexec)


def _info(out):
    return json.loads((out / "run.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("where, signame, code", [
    ("after-run", "SIGTERM", 143),     # the moment the run returns, before any result is written
    ("loop-end", "SIGHUP", 129),       # the moment the loop ends, before the results are made
    ("loop-end", "SIGINT", 130),
])
def test_a_signal_just_after_the_loop_writes_this_run_s_results_as_interrupted(
        tmp_path, where, signame, code):
    out = tmp_path / "o"
    out.mkdir()                          # an earlier run's results (f = 5), all ok
    (out / "run.json").write_text(json.dumps({"status": "ok", "context": {"f": 5}}))
    p = _run_child(["run", SKELETON, "--engine", "interpreted", "--out", out, "--set", "f=7",
                    "--final-time", "0.2"], BLOCKSIM_TEST_SIGNAL=f"{where}:{signame}")
    assert p.returncode == code, p.stderr
    assert "Traceback" not in p.stderr
    assert [line for line in p.stderr.splitlines() if line] == [
        "error: interrupted as the run ended (t = 0.2); its results written"]
    info = _info(out)
    assert info["status"] == "interrupted" and info["context"]["f"] == 7   # this run's
    assert info["t_end"] == 0.2 and info["statistics"]["recorded_samples"] == 200
    assert (out / "signals.csv").read_text().count("\n") == 201          # complete


@pytest.mark.parametrize("signame, code", [("SIGTERM", 143), ("SIGHUP", 129), ("SIGINT", 130)])
def test_a_signal_in_the_first_instant_is_the_command_s_own_line_and_code(tmp_path, signame,
                                                                        code):
    """The handlers are the command's first statements (cli.py, before its imports): the
    hook signals the process right after they are installed."""
    out = tmp_path / "o"
    p = _run_child(["run", SKELETON, "--out", out], BLOCKSIM_TEST_SIGNAL=f"early:{signame}")
    assert p.returncode == code, p.stderr
    assert p.stderr.strip() == "error: interrupted (before the command began: nothing written)"
    assert not out.exists()                   # the folder was never claimed: untouched


def test_importing_the_command_line_as_a_library_leaves_the_handlers_alone():
    code = ("import signal, blocksim.cli\n"
            "print(signal.getsignal(signal.SIGTERM) is signal.SIG_DFL, "
            "signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=_env(), timeout=60)
    assert p.stdout.split() == ["True", "True"], p.stderr


@pytest.mark.slow
def test_a_hangup_ignored_at_the_start_stays_ignored(tmp_path):
    """``nohup blocksim run ...``: the terminal closing does not stop the run."""
    out = tmp_path / "o"

    def ignore_hup():
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    p = _run_child(["run", SKELETON, "--engine", "interpreted", "--out", out,
                    "--final-time", "0.05"], preexec=ignore_hup,
                   BLOCKSIM_TEST_SIGNAL="after-run:SIGHUP")
    assert p.returncode == 0, p.stderr
    assert _info(out)["status"] == "ok"


def test_a_signal_while_the_folder_is_claimed_or_the_run_starts_says_so_in_run_json(tmp_path,
                                                                                 capsys,
                                                                                 monkeypatch):
    from blocksim.engine.output import results
    out = tmp_path / "o"
    assert cli.main(["run", str(SKELETON), "--engine", "interpreted", "--out", str(out),
                     "--final-time", "0.05"]) == 0
    real = results.mark_running

    def marked(*a, **k):                 # (a Ctrl-C as the folder is claimed)
        path = real(*a, **k)
        os.kill(os.getpid(), signal.SIGINT)
        return path
    monkeypatch.setattr(results, "mark_running", marked)
    code = cli.main(["run", str(SKELETON), "--engine", "interpreted", "--out", str(out),
                     "--set", "f=7"])
    err = capsys.readouterr().err
    assert code == 130 and "before the run recorded anything" in err, err
    info = _info(out)
    assert info["status"] == "interrupted" and info["context"]["f"] == 7
    assert info["statistics"]["recorded_samples"] == 0
    assert (out / "signals.csv").read_text().count("\n") == 1           # its header only


@pytest.mark.slow
def test_sigterm_in_a_compiled_streamed_run_keeps_every_chunk_and_the_csv_of_them(tmp_path):
    """The signal lands in the compiled loop: the parent waits for the recording's first
    chunk on disk (its ``t.npy`` past the header), then sends SIGTERM."""
    from blocksim.engine.run import recording
    out = tmp_path / "o"
    exe = Path(sys.executable).with_name("blocksim")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "blocksim.cli"]
    p = subprocess.Popen(cmd + ["run", str(SKELETON), "--engine", "compiled", "--set",
                                "dt=1e-5", "--final-time", "1000", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=_env(BLOCKSIM_MEMORY="4k"))     # (streamed from the start)
    t_file = out / f".recording.tmp{p.pid}" / "t.npy"
    try:
        deadline = time.monotonic() + 120
        while p.poll() is None and time.monotonic() < deadline:
            if t_file.exists() and t_file.stat().st_size > recording.NPY_HEADER:
                break
            time.sleep(0.01)
        assert p.poll() is None, p.communicate()
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=120)
    finally:                                            # (never left running)
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 143, err
    assert "Traceback" not in err and "partial results written" in err, err
    info = _info(out)
    assert info["status"] == "interrupted" and info["recording"]["streamed"] is True
    n = info["statistics"]["recorded_samples"]
    t, sig = recording.load(out / "recording")
    assert t.size == sig["y"].size == n > 100_000        # (a chunk: 16 MiB of samples)
    assert 0 < info["t_end"] < 1000 and t[-1] <= info["t_end"]
    np.testing.assert_allclose(np.diff(t[:1000]), 1e-5, rtol=1e-9)   # every tick, in order
    with open(out / "signals.csv") as fh:
        rows = sum(1 for _ in fh) - 1
    assert rows == n
    assert not list(out.glob(".recording.tmp*"))


# ---- memory: streamed recordings ---------------------------------------------------------------
VECTOR = """\
blocksim: 1
blocks:
  s: {type: sine, frequency: 7}
  c: {type: sine, frequency: 3, phase: 1}
  i: {type: integrator}
  m: {type: mux, sizes: 2}
links:
  - s.y -> i.u, m.u1
  - c.y -> m.u2
solver: {method: RK45, max_step: 0.02, final_time: 3}
record: {every: 0.001, decimate: 2, signals: {x: i.y, v: m.y}}
"""
STEPS = SKELETON.read_text().replace("  on: clk\n", "")       # (every step and event)


def _small_buffers(monkeypatch, rec_cap=None):
    """Recordings streamed in chunks of a few dozen samples (as a run too large for the
    memory would, in chunks of 16 MiB)."""
    from blocksim.engine import simulate as sim
    from blocksim.engine.native import codegen
    monkeypatch.setenv("BLOCKSIM_MEMORY", "4k")
    monkeypatch.setattr(sim, "STREAM_CHUNK_BYTES", 256)
    monkeypatch.setattr(sim, "STREAM_MIN_SAMPLES", 16)
    if rec_cap is not None:
        monkeypatch.setattr(codegen, "REC_CAP", rec_cap)


def _same(ref, got):
    assert got.status == ref.status
    np.testing.assert_array_equal(got.t, ref.t)
    assert set(got.keys()) == set(ref.keys())
    for k in ref.keys():
        np.testing.assert_array_equal(got[k], ref[k], err_msg=k)
    assert got.stats.recorded_samples == ref.stats.recorded_samples == ref.t.size
    assert got.stats.steps == ref.stats.steps and got.stats.events == ref.stats.events


def _streamed_case(case, monkeypatch, tmp_path, engine):
    text = {"clock": SKELETON.read_text(), "grid": VECTOR, "steps": STEPS}[case]
    m = blocksim.compile(blocksim.loads(text, path=str(tmp_path / "d.yaml")),
                         solver={"final_time": 0.3} if case != "grid" else None)
    ref = blocksim.run(m, engine=engine)
    assert ref.stream is None
    _small_buffers(monkeypatch, rec_cap=16 if case == "steps" else None)
    got = blocksim.run(m, engine=engine, record_dir=tmp_path / "rec")
    assert got.stream is not None and isinstance(got.t, np.memmap)
    assert got.stream.chunks >= 5 and got.stream.count == ref.t.size      # many chunks
    _same(ref, got)
    return ref, got


@pytest.mark.parametrize("case", ["clock", "grid", "steps"])
def test_a_streamed_recording_is_the_in_memory_one_exactly(case, monkeypatch, tmp_path):
    """On a clock (size known: streamed from the start), on a grid with a vector signal and
    decimation (a step covers several grid points: the loop keeps that room), and every
    step and event (in memory until the buffer would outgrow the memory, then streamed)."""
    ref, got = _streamed_case(case, monkeypatch, tmp_path, "interpreted")
    t, sig = __import__("blocksim.engine.run.recording", fromlist=["load"]).load(
        tmp_path / "rec")                                     # the files, as a user reads them
    np.testing.assert_array_equal(t, ref.t)
    for k in ref.keys():
        np.testing.assert_array_equal(sig[k], ref[k])
        np.testing.assert_array_equal(np.load(tmp_path / "rec" / got.stream.files[k],
                                              mmap_mode="r"), ref[k])


@pytest.mark.slow
@pytest.mark.parametrize("case", ["clock", "steps"])
def test_a_streamed_recording_is_the_in_memory_one_exactly_compiled(case, monkeypatch,
                                                                    tmp_path):
    ref, got = _streamed_case(case, monkeypatch, tmp_path, "compiled")
    assert got.solver["engine"] == "compiled"


def test_blocksim_run_returns_a_streamed_recording_as_read_only_maps_and_leaves_no_folder(
        monkeypatch, tmp_path):
    """No ``record_dir``: the stream goes to a temporary folder, removed once mapped; the
    arrays are memory maps of its files (read lazily), equal to the in-memory run's."""
    import tempfile
    m = blocksim.compile(str(SKELETON), solver={"final_time": 0.3})
    ref = blocksim.run(m, engine="interpreted")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    _small_buffers(monkeypatch)
    got = blocksim.run(m, engine="interpreted")
    assert got.stream is not None and got.stream.chunks >= 5
    for a in (got.t, got["y"], got["held"]):
        assert isinstance(a, np.memmap) and not a.flags.writeable
        assert Path(a.filename).parent.name.startswith("blocksim-recording-")
    assert list(tmp.iterdir()) == []                      # (the folder is gone: the maps stay)
    _same(ref, got)


def test_a_temporary_folder_held_in_memory_is_no_place_to_stream(monkeypatch):
    import tempfile

    from blocksim.engine.errors import SimulationError
    from blocksim.engine.run import recording
    if not (os.path.isdir("/dev/shm") and recording.memory_backed("/dev/shm")):
        pytest.skip("no tmpfs at /dev/shm")
    m = blocksim.compile(str(SKELETON), solver={"final_time": 0.3})
    monkeypatch.setattr(tempfile, "tempdir", "/dev/shm")
    _small_buffers(monkeypatch)
    with pytest.raises(SimulationError) as exc:
        blocksim.run(m, engine="interpreted")
    msg = str(exc.value)
    assert "the temporary folder /dev/shm is held in memory (tmpfs)" in msg, msg
    assert "record_dir=" in msg and "BLOCKSIM_MEMORY 4 KiB" in msg


def test_an_interrupted_streamed_run_keeps_what_it_recorded(monkeypatch, tmp_path):
    from blocksim.engine.run import recording
    m = blocksim.compile(str(SKELETON), solver={"final_time": 0.3})
    ref = blocksim.run(m, engine="interpreted")
    _small_buffers(monkeypatch)
    real, calls = recording.Stream.append, []

    def append(self, t, signals):
        calls.append(len(t))
        if len(calls) == 4:
            raise KeyboardInterrupt            # (a Ctrl-C as the third chunk goes out)
        return real(self, t, signals)
    monkeypatch.setattr(recording.Stream, "append", append)
    got = blocksim.run(m, engine="interpreted", check=False, record_dir=tmp_path / "rec")
    assert got.status == "interrupted"
    n = got.t.size
    assert sum(calls[:3]) <= n < ref.t.size
    np.testing.assert_array_equal(got.t, ref.t[:n])
    for k in ref.keys():
        np.testing.assert_array_equal(got[k], ref[k][:n])


def test_a_streamed_run_from_the_command_line_writes_the_same_csv(monkeypatch, tmp_path,
                                                                 capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    args = ["run", str(SKELETON), "--engine", "interpreted", "--final-time", "0.3"]
    assert cli.main(args + ["--out", str(a)]) == 0
    assert cli.main(args + ["--out", str(b)]) == 0          # (an earlier in-memory run's npz)
    _small_buffers(monkeypatch)
    assert cli.main(args + ["--out", str(b)]) == 0
    out = capsys.readouterr().out
    assert "recording" in out
    assert (a / "signals.csv").read_bytes() == (b / "signals.csv").read_bytes()
    assert not (b / "signals.npz").exists() and not list(b.glob(".recording.tmp*"))
    info = _info(b)
    assert info["status"] == "ok" and info["files"]["recording"] == "recording/"
    assert info["recording"]["streamed"] is True
    ref = np.load(a / "signals.npz")
    t, sig = __import__("blocksim.engine.run.recording", fromlist=["load"]).load(
        b / "recording")
    np.testing.assert_array_equal(t, ref["t"])
    for k in ("y", "held"):
        np.testing.assert_array_equal(sig[k], ref[k])
    monkeypatch.delenv("BLOCKSIM_MEMORY")
    assert cli.main(args + ["--out", str(b)]) == 0            # in memory again: no mix
    assert (b / "signals.npz").exists() and not (b / "recording").exists()


@pytest.mark.slow
def test_a_recording_the_address_space_cannot_hold_streams_or_is_refused_with_figures(
        tmp_path):
    """In a child under an address-space limit (``ulimit -v``: ``resource.setrlimit``) a
    little above what it uses: a recording of 46 MiB is streamed to the folder given, the
    same numbers as in memory, and refused, with the figures, where there is none."""
    code = f"""
import resource
import numpy as np
import blocksim
from blocksim.engine.errors import SimulationError
from blocksim.engine.run import memory
big = blocksim.compile({str(SKELETON)!r}, set={{"dt": 1e-6}}, solver={{"final_time": 2}})
ref = blocksim.run(big, engine="compiled")        # (in memory, before the limit)
assert ref.stream is None and ref.t.size == 2_000_000
need = 3 * 8 * ref.t.size
vm = memory._status()["VmSize"]
resource.setrlimit(resource.RLIMIT_AS, (vm + int(1.6 * need), resource.RLIM_INFINITY))
try:
    blocksim.run(big, engine="compiled", record_dir=False)
    print("not refused")
except SimulationError as exc:
    print("refused:", exc)
got = blocksim.run(big, engine="compiled", record_dir={str(tmp_path / "rec")!r})
print("streamed:", got.stream is not None, got.solver["engine"])
print("same:", np.array_equal(got.t, ref.t) and np.array_equal(got["y"], ref["y"])
      and np.array_equal(got["held"], ref["held"]))
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=_env(), timeout=300)
    assert p.returncode == 0, p.stderr
    assert "samples of 2 value(s) (45.8 MiB)" in p.stdout, p.stdout
    assert "address space (ulimit -v)" in p.stdout and "no folder to stream it into" in p.stdout
    assert "streamed: True compiled" in p.stdout and "same: True" in p.stdout
    assert "running interpreted" not in p.stderr        # (refused once, not redone as Python)


# ---- a full disk names the file -----------------------------------------------------------------
def _file_limit(limit):
    """A child whose files cannot grow past ``limit`` bytes (``ulimit -f``): its writes fail
    as on a full disk (EFBIG, no file name in the error)."""
    def set_limit():
        import resource
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


def test_a_write_that_fails_names_the_file_not_the_folder(tmp_path):
    out = tmp_path / "o"
    p = _run_child(["run", SKELETON, "--engine", "interpreted", "--out", out],
                   preexec=_file_limit(20_000))
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr
    line = [x for x in p.stderr.splitlines() if x.startswith("error:")]
    assert len(line) == 1 and f"{out / 'signals.csv'}: File too large" in line[0], p.stderr
    assert "the run itself succeeded" in line[0]
    assert _info(out)["status"] == "writing"            # (this run's, never an earlier one)


def test_a_streamed_recording_on_a_full_disk_fails_the_run_naming_its_file(tmp_path):
    out = tmp_path / "o"
    code = ("import sys\nimport blocksim.engine.simulate as s\n"
            "s.STREAM_CHUNK_BYTES, s.STREAM_MIN_SAMPLES = 256, 16\n"
            "from blocksim import cli\n"
            f"sys.exit(cli.main(['run', {str(SKELETON)!r}, '--engine', 'interpreted', "
            f"'--out', {str(out)!r}]))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=_env(BLOCKSIM_MEMORY="4k"), timeout=120,
                       preexec_fn=_file_limit(4_000))
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert f"cannot write the recording: {out}/.recording.tmp" in p.stderr, p.stderr
    assert ".npy: File too large" in p.stderr


# ---- a stiff problem on an explicit method --------------------------------------------------
STIFF = """\
blocksim: 1
context: {lam: 1e9}
blocks:
  c: {type: sine, phase: pi/2}
  s: {type: sum, signs: "+-"}
  g: {type: gain, gain: lam}
  x: {type: integrator}
links:
  - c.y -> s.u1
  - x.y -> s.u2
  - s.y -> g.u
  - g.y -> x.u
solver: {method: DOP853, final_time: 1e-5}
record: {signals: {x: x.y}}
"""


def _stiff_run(engine, method="DOP853", lam="1e9", **solver):
    import re
    import warnings

    from blocksim.engine.errors import StiffnessWarning
    m = blocksim.compile(blocksim.loads(STIFF, path="stiff.yaml"), set={"lam": lam},
                         solver={"method": method, **solver})
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = blocksim.run(m, engine=engine, check=False)
    found = [x for x in w if issubclass(x.category, StiffnessWarning)]
    lams = [float(re.search(r"\|λ\| ≈ ([0-9.e+-]+) 1/s", str(x.message)).group(1))
            for x in found]
    return r, found, lams


@pytest.mark.parametrize("engine, method", [
    pytest.param("interpreted", "DOP853",      # scipy's DOP853, the loop's test beside it
                 marks=pytest.mark.slow),
    ("interpreted", "RK45"),            # the loop's own, as Python
    pytest.param("compiled", "DOP853", marks=pytest.mark.slow),
    pytest.param("compiled", "RK45", marks=pytest.mark.slow),
])
def test_a_stiff_problem_on_an_explicit_method_is_warned_once_and_goes_on(engine, method):
    """x' = -λ (x - cos t), λ = 1e9: the explicit pair's steps sit at its stability
    boundary (h λ ≈ 6.1 for DOP853, 3.3 for RK45); Hairer's test says so, with |λ|."""
    r, found, lams = _stiff_run(engine, method)
    assert r.status == "ok" and r.t_end == 1e-5          # (it went on to the end)
    assert len(found) == 1, [str(x.message) for x in found]
    assert 0.7e9 < lams[0] < 1.3e9                       # the estimate: λ itself
    msg = str(found[0].message)
    assert f"solver {method}" in msg and "Radau, BDF or auto" in msg and "max_steps" in msg
    _, quiet, _ = _stiff_run(engine, method, lam="1")    # not stiff: no word
    assert not quiet


def test_the_stiffness_warning_is_a_warning_line_of_the_command(tmp_path, capsys):
    (tmp_path / "stiff.yaml").write_text(STIFF)
    code = cli.main(["run", str(tmp_path / "stiff.yaml"), "--engine", "interpreted",
                     "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 0
    assert [line for line in err.splitlines() if "stiff" in line][0].startswith(
        "warning: solver DOP853: the problem looks stiff at t = ")


@pytest.mark.parametrize("limit, why", [({"max_steps": 2_000}, "max_steps (2,000) reached"),
                                        ({"max_wall_time": 0.5}, "max_wall_time (0.5 s) passed")])
def test_max_steps_and_max_wall_time_stop_a_run_keeping_its_results(limit, why):
    r, found, _ = _stiff_run("interpreted", "RK45", final_time=1.0, **limit)
    assert r.status == "failed" and why in str(r.error), r.error
    assert "looks stiff" in str(r.error) and "implicit method" in str(r.error)
    assert 0 < r.t_end < 1e-3 and r.t.size > 1 and r.t[-1] <= r.t_end   # (results kept)
    if "max_steps" in limit:
        assert 2_000 <= r.stats.steps < 6_000          # (checked when the loop returns)
        assert r.t.size == r.stats.recorded_samples > 2_000


@pytest.mark.parametrize("setting, message", [
    ("max_steps: 1.5", "'max_steps' must be a whole number"),
    ("max_steps: 0", "'max_steps' must be > 0"),
    ("max_wall_time: -1", "'max_wall_time' must be > 0"),
])
def test_the_limits_are_checked_as_solver_settings(tmp_path, capsys, setting, message):
    (tmp_path / "d.yaml").write_text(STIFF.replace("final_time: 1e-5", f"final_time: 1e-5, "
                                                   f"{setting}"))
    assert cli.main(["validate", str(tmp_path / "d.yaml")]) == 2
    err = capsys.readouterr().err
    assert message in err and ":13:" in err, err

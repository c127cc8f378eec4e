"""Ahead-of-time libraries (engine/native/aot.py): a warm run loads the loop's and the
diagram's machine code with ctypes instead of numba, and computes exactly what the run
loaded by numba computes.

The comparisons are exact: both runs execute numba's code for the same functions compiled
for this CPU from the same IR, in the same process, on the same inputs; a difference would be
a wrong table (an array in the wrong slot) or a miscompile, never rounding. The specialised
loop is other IR (the same text with the configuration's integers as constants), but numba
compiles without fast-math flags, so LLVM neither reorders nor fuses a floating-point
operation: only integer branches and counts fold, and the float operations are the same.

The libraries are built here into a temporary cache (the loop's objects, general and
specialised, copied from this installation's cache when ``blocksim cache --warm`` made them,
else built: about a minute each).
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from longrun import VDP, default_sigint  # (tests/longrun.py)

import blocksim
from blocksim.engine.native import aot, codegen

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "diagrams" / "mrac_master_slave.yaml"
BELT = ROOT / "diagrams" / "examples" / "belt_stick_slip.yaml"

pytestmark = [pytest.mark.skipif(aot.compiler() is None, reason="no C compiler to link with"),
              pytest.mark.slow]   # (libraries built: minutes of compiling)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A blocksim cache holding the libraries of the diagrams used here."""
    d = tmp_path_factory.mktemp("aotcache")
    own = codegen.cache_dir() / "aot"
    old = os.environ.get("BLOCKSIM_CACHE_DIR")
    os.environ["BLOCKSIM_CACHE_DIR"] = str(d)
    try:
        (d / "aot").mkdir()
        key = aot.kernel_key()
        for name in (f"kernel_{key}.o", f"layout_{key}.json", f"shim_{key}.o"):
            if (own / name).exists():
                shutil.copy(own / name, d / "aot" / name)
        for p in [*own.glob(f"kernel_c*_{key}.o"), *own.glob(f"loop_c*_{key}.py"),
                  *own.glob(f"bsk_table_{key}.so"), *own.glob(f"bska_*_{key}.so"),
                  *own.glob(f"bskfmt_*_{key}.so")]:
            shutil.copy(p, d / "aot" / p.name)     # (and the table glue's libraries)
        # (the paper's libraries too, when `cache --warm` built them: the same file names
        # are the same sources, and its glue is then not compiled again here)
        from blocksim.engine.compile.model import compile_diagram
        plan = codegen.generate(compile_diagram(blocksim.load(PAPER)))
        for spec in (None, aot.specialisation(plan.C[0])):
            name = aot.library_path(plan.key, spec).name
            if (own / name).exists():
                shutil.copy(own / name, d / "aot" / name)
        vdp = d / "vdp.yaml"
        vdp.write_text(VDP.replace("FINAL", "1e8"))
        # (two processes, one per core; the table glue's libraries are built only when
        # `cache --warm` has not: the paper's kinds are the ones the tests here use; the
        # oscillator's and the belt's libraries with the general loop only: their
        # specialised loops (RK45; the belt's with zero crossings) were 108-232 s of
        # compiling, the longest part of the suite, and a specialised loop is the general
        # one's text with constants, which the paper's library runs here)
        table_built = (d / "aot" / aot.library_path(aot.TABLE).name).exists()
        was = {k: os.environ.get(k) for k in ("BLOCKSIM_TABLE_TIER", "BLOCKSIM_AOT_SPECIALISE")}
        os.environ["BLOCKSIM_TABLE_TIER"] = "0" if table_built else "1"
        try:
            first = aot.build_in_subprocess([PAPER], block=False)
            os.environ["BLOCKSIM_AOT_SPECIALISE"] = "0"
            second = aot.build_in_subprocess([vdp, BELT], block=False)
            assert aot.wait(first) == 0 and aot.wait(second) == 0
        finally:
            for k, v in was.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        yield d
    finally:
        if old is None:
            os.environ.pop("BLOCKSIM_CACHE_DIR", None)
        else:
            os.environ["BLOCKSIM_CACHE_DIR"] = old


def _run(path, monkeypatch, aot_on: bool, **kw):
    monkeypatch.setenv("BLOCKSIM_AOT", "1" if aot_on else "0")
    return blocksim.run(blocksim.load(path), engine="compiled", **kw)


def _same(a, b):
    assert a.status == b.status
    assert a.t.shape == b.t.shape and np.array_equal(a.t, b.t)
    assert a.signals.keys() == b.signals.keys()
    for k in a.signals:
        assert np.array_equal(a.signals[k], b.signals[k], equal_nan=True), k
    da, db = a.stats.as_dict(), b.stats.as_dict()
    da.pop("wall_time"), db.pop("wall_time")
    assert da == db


@pytest.mark.parametrize("method", ["RK4", "auto", "Radau", "BDF", "DOP853", "RK45"])
def test_the_paper_computes_the_same_loaded_ahead_of_time(cache, monkeypatch, method):
    kw = dict(final_time=1.0, solver={"method": method} if method == "RK4" else
              {"method": method, "rtol": 1e-8, "atol": 1e-8})
    a = _run(PAPER, monkeypatch, True, **kw)
    b = _run(PAPER, monkeypatch, False, **kw)
    assert a.solver["machine_code"] == "ahead-of-time"
    assert b.solver["machine_code"] == "numba"
    # the diagram's own configuration (RK4) has its specialised loop; the others run the
    # structure's library with the general loop (an explicit one names the loop it could get)
    assert a.solver["loop"] == ("specialised" if method == "RK4" else "general")
    assert ("loop_specialisation" in a.solver) == (method in ("RK4", "DOP853", "RK45"))
    assert a.ok and a.stats.events > 1000
    _same(a, b)


def test_zero_crossings_and_stuck_modes_compute_the_same(cache, monkeypatch):
    a = _run(BELT, monkeypatch, True)
    b = _run(BELT, monkeypatch, False)
    assert a.solver["machine_code"] == "ahead-of-time"
    assert a.solver["loop"] == "general"                # (built so by the fixture)
    assert a.solver["loop_specialisation"]              # (RK45 could have its own)
    assert a.ok and a.stats.zero_crossings > 10
    _same(a, b)


def test_a_warm_run_imports_no_numba(cache, tmp_path):
    """Nor networkx (the graphs' order remembered, engine/compile/order.py, from the second
    run on); its CSV is written by the formatter's library (engine/output/shortest.py)."""
    code = ("import sys\nsys.argv = ['blocksim', 'run', %r, '--out', %r]\n"
            "from blocksim import cli\n"
            "try:\n    cli.main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
            "from blocksim.engine.output import shortest\n"
            "print('NUMBA', 'numba' in sys.modules, 'NX', 'networkx' in sys.modules, "
            "'FMT', shortest._LIB[0] is not None)\n") % (str(PAPER), str(tmp_path / "o"))
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, "BLOCKSIM_AOT": "1"}, timeout=300)
        assert r.returncode == 0, r.stderr
    assert "NUMBA False NX False FMT True" in r.stdout
    info = json.loads((tmp_path / "o" / "run.json").read_text())
    assert info["status"] == "ok" and info["solver"]["machine_code"] == "ahead-of-time"


def test_ctrl_c_stops_a_run_loaded_ahead_of_time(cache, tmp_path):
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "blocksim.cli", "run", str(cache / "vdp.yaml"),
                          "--engine", "compiled", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "BLOCKSIM_AOT": "1"},
                         preexec_fn=default_sigint)
    deadline = time.monotonic() + 120
    while not (out / ".blocksim.lock").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(2.0)                                     # well into the kernel
    try:                        # (1e8 s: about 26 minutes uninterrupted; 1e6 s took 15.5 s)
        assert p.poll() is None
        t0 = time.monotonic()
        os.kill(p.pid, signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:                    # (a child that outlived a failed assert: not left running)
        if p.poll() is None:
            p.kill()
            p.communicate()
    took = time.monotonic() - t0
    print(f"exit {took:.3f} s after the signal")
    assert p.returncode == 130, err
    assert took < 5.0
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted" and info["solver"]["machine_code"] == "ahead-of-time"
    assert 10 < info["t_end"] < 1e8


def test_a_new_structure_gets_its_library_in_the_background(cache, tmp_path):
    path = tmp_path / "n.yaml"
    path.write_text(VDP.replace("FINAL", "5").replace('- u1"', '- u1**5"'))  # (a new one)
    # (the library with the general loop: the fixture built no specialised loop for RK45,
    # whose compile the build would otherwise wait for; the paper's edit below gets one)
    env = {**os.environ, "BLOCKSIM_AOT": "1", "BLOCKSIM_AOT_BACKGROUND": "1",
           "BLOCKSIM_AOT_SPECIALISE": "0"}

    def run(out):
        r = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(path), "--engine",
                            "compiled", "--out", str(out)], env=env, capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return json.loads((out / "run.json").read_text())["solver"]

    first = run(tmp_path / "o1")
    # (on the table glue's library, its kinds of call the adapters lack through numba)
    assert first["machine_code"] == "ahead-of-time" and first["tier"].startswith("first")
    lib = aot.library_path(first["structure"])
    deadline = time.monotonic() + 600
    while not lib.exists() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert lib.exists()
    second = run(tmp_path / "o2")
    assert second["machine_code"] == "ahead-of-time" and "tier" not in second
    a, b = np.load(tmp_path / "o1" / "signals.npz"), np.load(tmp_path / "o2" / "signals.npz")
    assert all(np.array_equal(a[k], b[k]) for k in a.files)
    assert not list(aot.directory().glob("*.lock"))        # (the build cleaned up)


#: a user's plugin outside the palette (a file beside the diagram): a friction whose
#: continuous state is a bristle's deflection, and a zero crossing where the speed changes
#: sign (the mode: the side it slides to)
PLUGIN = """
import math
import numpy as np
from blocksim.engine.block import Block, Param


class Bristle(Block):
    type_name = "aot_bristle"
    parameters = (Param("k", "float", 400.0), Param("Fc", "float", 1.0))

    def setup(self, p):
        self.add_input("v", size=1)
        self.add_output("F", size=1, depends_on=())

    def initial_continuous_state(self, p):
        return np.zeros(1)

    def initial_discrete_state(self, p):
        return np.ones(1)

    @property
    def n_zero_crossings(self):
        return 1

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.F[0] = -p.k * x[0]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = u.v[0] * (1.0 - p.k * x[0] / p.Fc * z[0])

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = u.v[0]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if fresh:
            z[0] = -1.0 if u.v[0] < 0 else 1.0
        elif crossed[0] != 0:
            z[0] = float(crossed[0])
"""


@pytest.mark.slow
def test_a_plugin_structure_is_warm_on_its_second_run_and_equal_to_its_python_run(cache,
                                                                                 tmp_path):
    """A diagram with a user's block gets its library as a shipped one does: the background
    build started by its first run loads the plugin file by itself (the generated code names
    it, with its hash), and the second run loads the library without numba."""
    (tmp_path / "bristle.py").write_text(PLUGIN)
    path = tmp_path / "d.yaml"
    path.write_text("blocksim: 1\nplugins: [bristle.py]\nblocks:\n"
                    "  v: {type: sine, amplitude: 0.2, frequency: 3.0}\n"
                    "  fr: {type: aot_bristle}\n  i: {type: integrator}\n"
                    "links: [v.y -> fr.v, fr.F -> i.u]\n"
                    "solver: {method: RK4, step: 1e-3, final_time: 4}\n"
                    "record: {signals: {F: fr.F, I: i.y}}\n")
    env = {**os.environ, "BLOCKSIM_AOT": "1", "BLOCKSIM_AOT_BACKGROUND": "1",
           "BLOCKSIM_AOT_SPECIALISE": "0"}      # (the general loop's library: no new loop)

    def run(out, engine="compiled"):
        r = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(path), "--engine",
                            engine, "--out", str(out)], env=env, capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return json.loads((out / "run.json").read_text())["solver"]

    first = run(tmp_path / "o1")       # (the table glue's library; the plugin's calls
    assert first["engine"] == "compiled" and first["tier"].startswith("first")  # numba's)
    lib = aot.library_path(first["structure"])
    deadline = time.monotonic() + 600
    while not lib.exists() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert lib.exists()
    second = run(tmp_path / "o2")
    assert second["machine_code"] == "ahead-of-time" and "tier" not in second
    assert run(tmp_path / "o3", "interpreted")["engine"] == "interpreted"
    a, b, c = (np.load(tmp_path / o / "signals.npz") for o in ("o1", "o2", "o3"))
    assert all(np.array_equal(a[k], b[k]) for k in a.files)
    assert np.max(np.abs(b["F"])) > 0.9                # (it slid: the bristle saturated)
    for k in b.files:       # (the same steps and crossings; as Python to rounding)
        np.testing.assert_allclose(b[k], c[k], rtol=0, atol=1e-12, err_msg=k)


def test_cache_warm_builds_the_libraries_of_the_diagrams_it_is_given(cache, capsys):
    from blocksim import cli
    from blocksim.engine.compile.model import compile_diagram
    skeleton = ROOT / "diagrams" / "skeleton.yaml"
    plan = codegen.generate(compile_diagram(blocksim.load(skeleton)))
    assert not aot.library_path(plan.key).exists()
    assert cli.main(["cache", "--warm", str(skeleton), "--wait"]) == 0
    out = capsys.readouterr().out
    assert "ahead-of-time libraries: " in out and "the rest: " in out
    assert f"{skeleton}: its library (the general loop)" in out
    assert aot.library_path(plan.key).exists() and aot.load(plan.key) is not None
    # (and its kinds of call for the table glue, by the background stage: --rest)
    from blocksim.engine.native import table
    model = compile_diagram(blocksim.load(skeleton))
    assert table.aot_addresses(table.generate(model)) is not None


def test_a_block_that_raises_in_a_library_reruns_interpreted(cache, tmp_path, monkeypatch):
    """numba's error status comes back through the library's entry: the run is redone
    interpreted, which names the block (as tests/test_compiled.py's numba-loaded case)."""
    (tmp_path / "raiser.py").write_text(
        "from blocksim.engine.block import Block\n\n"
        "class Raiser(Block):\n"
        "    type_name = 'raiser'\n"
        "    def setup(self, p):\n"
        "        self.add_input('u', size=1)\n"
        "        self.add_output('y', size=1)\n"
        "    @staticmethod\n"
        "    def outputs(t, x, z, u, p, y):\n"
        "        if t > 0.5:\n"
        "            raise ValueError('refuses')\n"
        "        y.y[0] = u.u[0]\n")
    d = tmp_path / "d.yaml"
    d.write_text("blocksim: 1\nplugins: [raiser.py]\nblocks:\n  s: {type: sine}\n"
                 "  r: {type: raiser}\n  i: {type: integrator}\n"
                 "links: [s.y -> r.u, r.y -> i.u]\n"
                 "solver: {method: RK4, step: 0.01, final_time: 1}\n"
                 "record: {signals: {y: i.y}}\n")
    monkeypatch.setenv("BLOCKSIM_AOT_SPECIALISE", "0")     # (its general library is enough)
    assert aot.build_in_subprocess([d]) == 0
    from blocksim.engine.compile.model import compile_diagram
    m = compile_diagram(blocksim.load(d))
    assert aot.load(codegen.generate(m).key) is not None
    monkeypatch.setenv("BLOCKSIM_AOT", "1")
    from blocksim.engine.simulate import simulate
    notes = []
    res = simulate(m, engine="compiled", notice=notes.append)
    assert len(notes) == 1 and "raised in the compiled run" in notes[0], notes
    assert "interpreted" in notes[0]
    assert res.status == "failed" and res.error.block == "r" and "refuses" in str(res.error)
    assert res.t.size > 40 and res.t[-1] <= 0.51
    # a study's rows on that library: the block's exception reaches Python, as it does
    # from rows through numba
    from blocksim.engine.compile.rebind import initial_signals
    from blocksim.engine.run.batch import Rows
    from blocksim.engine.simulate import prepare_run
    plan = codegen.generate(m)
    rows = Rows(aot.load(plan.key), prepare_run(m, plan))
    assert rows.machine_code == "ahead-of-time"
    one = lambda a: np.asarray(a, dtype=float).reshape(1, -1)  # noqa: E731
    with pytest.raises(ValueError, match="refuses"):
        rows.run(one(plan.P), one(m.x0), one(m.z0), one(initial_signals(m)))


def test_the_table_refuses_arrays_that_do_not_match_the_loop(cache):
    from blocksim.engine.compile.model import compile_diagram
    plan = codegen.generate(compile_diagram(blocksim.load(PAPER)))
    lib = aot.load(plan.key)
    assert lib is not None
    args = [None] * 9 + [np.zeros(3, np.float32)] + [0] * 200
    with pytest.raises(TypeError, match="not a"):
        lib.run(*args)


def test_the_tables_filled_in_c_are_the_ones_filled_in_python(cache, monkeypatch):
    """Library.run fills the loop's tables in Python on its first call (checking every
    array's dtype) and in C after it (the shim's bsk_marshal): on a run's own arguments the
    two give the same integers and floats, and the C filling refuses what the Python one
    does."""
    m = blocksim.compile(blocksim.load(PAPER), set={"final_time": "0.05"})
    plan = codegen.generate(m)
    lib = aot.load(plan.key, aot.specialisation(plan.C[0]))     # (the library a run loads)
    assert lib is not None and lib._marshal is not None
    seen = []
    inner = lib.run
    monkeypatch.setattr(lib, "run", lambda *a: (seen.append(a), inner(*a))[1])
    from blocksim.engine.simulate import simulate_compiled
    first = simulate_compiled(m, plan=plan)
    assert lib._leaves is not None and len(lib._leaves) > 50      # (learnt at the first call)
    args = seen[0]
    lib.I[:] = -1
    lib.F[:] = np.nan
    lib.fill(args)
    I_py, F_py = lib.I.copy(), lib.F.copy()
    lib.I[len(aot.GLUE):] = -1
    lib.F[:] = np.nan
    lib._marshal(args[len(aot.GLUE):], lib._leaves, lib._Ip, lib._Fp, len(aot.GLUE))
    assert np.array_equal(lib.I, I_py)
    assert np.array_equal(lib.F, F_py, equal_nan=True)
    assert I_py[len(aot.GLUE)] == args[len(aot.GLUE)].cfg.ctypes.data     # (a pointer)
    # the C filling refuses an array of another dtype, another rank, or one argument more
    structure = args[len(aot.GLUE)]
    for bad in (structure._replace(cfg=np.zeros(structure.cfg.shape, np.float64)),
                structure._replace(cfg=np.zeros((1, 1), structure.cfg.dtype))):
        with pytest.raises(TypeError, match="not a"):
            lib.run(*args[:len(aot.GLUE)], bad, *args[len(aot.GLUE) + 1:])
    with pytest.raises(TypeError, match="arguments"):
        lib.run(*args, 0)
    # and the runs it fills are the runs the Python filling gave
    again = simulate_compiled(m, plan=plan)
    assert np.array_equal(again["qS"], first["qS"]) and again.t.size == first.t.size > 40


def test_no_library_without_a_build(cache, monkeypatch):
    from blocksim.engine.compile.model import compile_diagram
    other = VDP.replace("FINAL", "1").replace('- u1"', '- u1**3"')     # (another structure)
    m = compile_diagram(blocksim.loads(other, path="x.yaml"))
    plan = codegen.generate(m)
    assert aot.load(plan.key) is None
    monkeypatch.setenv("BLOCKSIM_AOT", "0")
    assert aot.load(codegen.generate(compile_diagram(blocksim.load(PAPER))).key) is None


def test_the_specialised_loop_is_the_loops_text_with_its_configuration_as_constants():
    from blocksim.engine.native import aot_build
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.run import abi
    plan = codegen.generate(compile_diagram(blocksim.load(PAPER)))
    spec = aot.specialisation(plan.C[0])
    cfg = aot.parse_specialisation(spec)
    assert cfg == tuple(int(v) for v in plan.C[0]) and cfg[1] == abi.RK4
    text = aot_build.specialized_source(cfg)
    src = (ROOT / "engine" / "run" / "loop.py").read_text(encoding="utf-8").splitlines()
    out = text.splitlines()
    assert len(out) == len(src) and "C.cfg[0]." not in text
    changed = [(a, b) for a, b in zip(src, out) if a != b]
    assert len(changed) > 20
    assert all("C.cfg[0]." in a for a, _ in changed)
    assert "    METHOD = (0)" in out and "    NSTAGES = (4)" in out
    assert aot.specialisation(np.array([0, abi.AUTO] + [0] * 11)) is None      # (auto)
    with pytest.raises(ValueError):
        aot_build.specialized_source(cfg[:-1])


def test_a_new_explicit_structure_gets_its_specialised_library_in_the_background(cache,
                                                                               tmp_path):
    """The paper with one more block (a new structure of the paper's configuration): the
    first CLI run starts the background build, which links the new glue with the paper's
    specialised loop; the second run loads it and computes the same numbers."""
    text = PAPER.read_text(encoding="utf-8").replace(
        "\nlinks:\n",
        "\n  extra_gain: {type: gain, gain: 2.0}\nlinks:\n  - qN.y -> extra_gain.u\n", 1)
    path = tmp_path / "edited.yaml"
    path.write_text(text)
    env = {**os.environ, "BLOCKSIM_AOT": "1", "BLOCKSIM_AOT_BACKGROUND": "1"}

    def run(out):
        r = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(path), "--set",
                            "final_time=0.5", "--set", "dt=1e-3", "--engine", "compiled",
                            "--out", str(out)],
                           env=env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return json.loads((out / "run.json").read_text())["solver"]

    first = run(tmp_path / "o1")
    # (its first run on the table glue's library: the paper's kinds of call, and a gain)
    assert first["machine_code"] == "ahead-of-time" and first["loop"] == "general"
    assert first["tier"] == "first (a table of calls)"
    spec = first["loop_specialisation"]
    lib = aot.library_path(first["structure"], spec)
    deadline = time.monotonic() + 600
    while not lib.exists() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert lib.exists() and aot.library_path(first["structure"]).exists()
    second = run(tmp_path / "o2")
    assert second["machine_code"] == "ahead-of-time" and second["loop"] == "specialised"
    a, b = np.load(tmp_path / "o1" / "signals.npz"), np.load(tmp_path / "o2" / "signals.npz")
    assert a.files and all(np.array_equal(a[k], b[k]) for k in a.files)


def test_a_new_structures_first_run_loads_the_table_glue_without_numba(cache, tmp_path,
                                                                         monkeypatch):
    """The paper with two gains more, a structure never built: its first run is on the
    table glue's library with the adapters `cache --warm` built for the paper's kinds of
    call (and the fixture for the belt's and the oscillator's), without importing numba,
    and it computes what the table glue loaded through numba computes."""
    text = PAPER.read_text(encoding="utf-8").replace(
        "\nlinks:\n", "\n  tg1: {type: gain, gain: 2.0}\n  tg2: {type: gain, gain: -3.0}\n"
        "links:\n  - qN.y -> tg1.u\n  - tg1.y -> tg2.u\n", 1).replace(
        "    qS: motor.q\n", "    qS: motor.q\n    g2: tg2.y\n", 1)
    path = tmp_path / "edited.yaml"
    path.write_text(text)
    out = tmp_path / "o"
    code = ("import sys\nsys.argv = ['blocksim', 'run', %r, '--out', %r, '--set', "
            "'final_time=0.3', '--set', 'dt=1e-3', '--engine', 'compiled']\n"
            "from blocksim import cli\n"
            "try:\n    cli.main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
            "print('NUMBA', 'numba' in sys.modules)\n") % (str(path), str(out))
    env = {**os.environ, "BLOCKSIM_AOT": "1", "BLOCKSIM_AOT_BACKGROUND": "1"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert "NUMBA False" in r.stdout
    solver = json.loads((out / "run.json").read_text())["solver"]
    assert solver["machine_code"] == "ahead-of-time"
    assert solver["tier"] == "first (a table of calls)"
    from blocksim.engine.native import table
    from blocksim.engine.simulate import simulate_compiled
    m = blocksim.compile(blocksim.load(path), set={"final_time": "0.3", "dt": "1e-3"})
    tp = table.generate(m)
    assert table.aot_addresses(tp) is not None      # (what the run found)
    monkeypatch.setenv("BLOCKSIM_AOT", "0")         # (the same glue loaded through numba)
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    jit = simulate_compiled(m, first_tier=True)
    assert jit.solver["machine_code"] == "numba" and jit.solver["tier"] == solver["tier"]
    got = np.load(out / "signals.npz")
    assert set(got.files) >= {"qS", "g2"}
    for k in got.files:
        np.testing.assert_array_equal(got[k], jit[k], err_msg=k)
    np.testing.assert_array_equal(got["g2"], -6 * jit["qN"])


def test_a_studys_rows_on_the_library_compute_what_they_compute_through_numba(cache,
                                                                            monkeypatch):
    """The rows of a study (engine/run/batch.py) on the structure's library, its glue and
    its specialised loop called from run_rows through their addresses, give each row
    exactly what the rows through numba and the row's own single run give; a study's group
    takes the library when there is one, and moves to it when it appears."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.compile.rebind import Rebinder
    from blocksim.engine.run.batch import Rows
    from blocksim.engine.run.loop import OK
    from blocksim.engine.simulate import prepare_run, recorded, simulate_compiled
    from blocksim.engine.study import batched
    d = blocksim.load(PAPER).with_overrides({"final_time": 0.5})
    m = compile_diagram(d)
    plan = codegen.generate(m)
    lib = batched.library(plan)
    assert lib is not None and lib.spec is not None     # (the fixture built both)
    g = batched.Group(m, plan, lib)
    assert (g.rows.machine_code, g.rows.loop) == ("ahead-of-time", "specialised")
    rb = Rebinder(d, m, ("Aw", "Cw"))
    sets = [{"Aw": 30.0, "Cw": 30.0}, {"Aw": 21.5, "Cw": 37.25}, {"Aw": 38.0, "Cw": 24.0}]
    nums = [g.numbers(rb.bind(p)) for p in sets]
    P, X, Z, SIG = (np.stack([n[k] for n in nums]).reshape(len(sets), -1) for k in range(4))
    on_lib = g.rows.run(P, X, Z, SIG)
    jit = Rows(codegen.load_module(plan), prepare_run(m, plan))
    assert jit.machine_code == "numba"
    on_jit = jit.run(P, X, Z, SIG)
    status, samples, t_end, REC_T, REC_V = on_lib
    assert list(status) == [OK] * 3 and samples.min() > 400
    for a, b in zip(on_lib, on_jit):
        assert np.array_equal(a, b)
    assert not np.array_equal(REC_V[0], REC_V[1])       # (the parameters reached the rows)
    for k, p in enumerate(sets):
        one = simulate_compiled(compile_diagram(d.with_overrides(p)))
        n = int(samples[k])
        assert n == one.t.size and np.array_equal(REC_T[k, :n], one.t)
        sigs = recorded(g.setup.rec, REC_T[k, :n], REC_V[k, :, :n], copy=False)
        for name in one.signals:
            assert np.array_equal(sigs[name], one.signals[name]), name
    # a group made through numba moves to the library at its next look
    g2 = batched.Group(m, plan, codegen.load_module(plan))
    assert g2.rows.machine_code == "numba"
    monkeypatch.setattr(batched, "LIBRARY_LOOK_S", 0.0)
    g2.upgrade()
    assert (g2.rows.machine_code, g2.rows.loop) == ("ahead-of-time", "specialised")

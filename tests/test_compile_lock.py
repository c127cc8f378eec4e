"""Two processes that meet the same new structure at once compile it once
(engine/native/codegen.py, ``compiling``): the second waits for the first's compile and
loads its machine code from numba's cache (a study's workers, two test workers)."""
import json
import os
import subprocess
import sys
import time

import pytest

DIAGRAM = """
blocksim: 1
blocks:
  s: {type: sine, amplitude: 2.0, frequency: 3.0}
  g: {type: gain, gain: 1.5}
  i: {type: integrator, initial: 0.5}
  lag: {type: transfer_function, num: [1.0], den: [0.1, 1.0]}
links: [s.y -> g.u, g.y -> i.u, i.y -> lag.u]
record: {signals: {x: i.y, y: lag.y}}
solver: {method: RK45, final_time: 2.0}
"""

# (each process imports everything, then waits for the go file, so that both meet the
# structure at the same moment; it prints whether numba compiled the glue's derivatives,
# which the compiling process compiles itself, or loaded them from the cache)
CHILD = r"""
import json, os, sys, time
import blocksim
from blocksim.engine.native import codegen
from blocksim.engine.run import loop  # noqa: F401
m = blocksim.compile(blocksim.loads(sys.argv[1]))
plan = codegen.generate(m)
open(sys.argv[2] + ".ready." + str(os.getpid()), "w").close()
while not os.path.exists(sys.argv[2]):
    time.sleep(0.005)
mod = codegen.load_module(plan)
r = blocksim.run(m, engine="compiled")
st = mod._rhs.stats
print(json.dumps({"compiled": sum(st.cache_misses.values()), "loaded": sum(st.cache_hits.values()),
                  "x_end": float(r["x"][-1])}))
"""

pytestmark = pytest.mark.slow   # (new structures compiled)


def test_two_processes_compile_a_new_structure_once(tmp_path):
    env = {**os.environ, "BLOCKSIM_CACHE_DIR": str(tmp_path / "cache")}
    go = tmp_path / "go"
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, DIAGRAM, str(go)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    deadline = time.monotonic() + 300
    while len(list(tmp_path.glob("go.ready.*"))) < 2:
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs), \
            [p.communicate() for p in procs if p.poll() is not None]
        time.sleep(0.01)
    go.touch()
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        outs.append(json.loads(out.strip().splitlines()[-1]))
    # one compiled the derivatives, the other loaded them: without the lock both compile
    assert sorted((o["compiled"], o["loaded"]) for o in outs) == [(0, 1), (1, 0)], outs
    assert outs[0]["x_end"] == outs[1]["x_end"]       # (the same machine code)
    assert list((tmp_path / "cache" / "kernels").glob("bsk_*.lock"))


def test_a_compile_waits_for_the_lock_and_goes_on_after_its_deadline(tmp_path, monkeypatch):
    """A held lock is waited for, up to COMPILE_WAIT, then the process compiles anyway; a free
    one is taken and held until the compile is done."""
    fcntl = pytest.importorskip("fcntl")
    from blocksim.engine.native import codegen
    path = tmp_path / "bsk_x.py"
    lock = path.with_suffix(".lock")
    with open(lock, "a") as other:
        fcntl.flock(other, fcntl.LOCK_EX)       # (another open file: as another process)
        monkeypatch.setattr(codegen, "COMPILE_WAIT", 0.3)
        t0 = time.monotonic()
        with codegen.compiling(path):
            assert time.monotonic() - t0 >= 0.3
    with codegen.compiling(path):
        with open(lock, "a") as probe:          # (held now: another cannot take it)
            with pytest.raises(OSError):
                fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)
    with open(lock, "a") as probe:              # (and given back after)
        fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_a_file_system_without_locks_compiles_at_once(tmp_path, monkeypatch):
    """flock refused for another reason than a holder (ENOLCK: some network file systems):
    one attempt, then the compile goes on without the lock (no wait to its deadline)."""
    import errno
    fcntl = pytest.importorskip("fcntl")
    from blocksim.engine.native import codegen
    calls = []

    def refuse(fh, op):
        calls.append(op)
        raise OSError(errno.ENOLCK, "no locks available")
    monkeypatch.setattr(fcntl, "flock", refuse)
    entered = False
    with codegen.compiling(tmp_path / "bsk_y.py"):
        entered = True
    assert entered and len(calls) == 1

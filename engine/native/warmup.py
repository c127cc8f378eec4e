"""`blocksim cache --warm`: what it builds, in which processes and in what order, and how it
shows its progress (numba-free: it starts the processes that compile).

Two stages:

1. **The first runs** (the command waits for them): for each diagram given, the
   ahead-of-time library its first run loads (its glue linked with the loop specialised to
   its configuration when it has one, else with the general loop: engine/native/aot_build.py
   ``--first``), and the CSV writer; with no diagram given, the README's first run's
   (``diagrams/mrac_master_slave.yaml``). One builder per kind of loop, at normal priority;
   each compiles the CSV writer and the glue while each loop it needs (the longest item)
   compiles in a process of its own (``--kernel``), on the other core.
2. **The rest** (in the background at low priority; ``--wait`` waits for it): the general
   loop's object, every library of the diagrams (the shipped ones when none is given), the
   table glue's library and its adapters (``--rest``), and numba's own compile of the loop,
   of a study's rows and of each diagram's glue and table adapters, which a new structure's
   run through numba, the Python API and the sweeps load. One process
   (``python -m blocksim.engine.native.warmup --rest``) holds ``<cache>/warm.lock`` while it
   lasts: a process that must compile with numba waits for it first, saying so
   (engine/native/jit.py), and so does the test suite (tests/conftest.py), so that nothing
   is compiled twice; its output goes to ``<cache>/warm.log``.

The two stages start together: the second's processes run at low priority, so the first
stage has the cores it needs, and the second takes what is left. Without ahead-of-time
libraries (``BLOCKSIM_AOT=0``, no C compiler) everything is numba's, in the foreground, one
item after the other (:func:`numba_only`).

Progress: every builder appends a line per item started or done to ``<cache>/warm.status``
(``aot_build.progress``); the command draws a bar from it on stderr when stderr is a
terminal (or with ``--progress``): what is being compiled, how far along the stage is by the
items' usual cost (:data:`COST`), the time so far.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from blocksim.engine.native.paths import cache_dir
from blocksim.engine.native.warmlock import (WARMING, _NAMES, _kind, _label, busy, event,
                                             lock_path, read_status, status_path, wait)

#: what each item usually costs, in seconds of one core of our 2-core VM (benchmarks/
#: startup.py measures the warm-up's parts): the bar's weights
COST = {"loop-general": 60.0, "loop-spec": 30.0, "glue": 6.0, "formatter": 4.0,
        "table": 6.0, "adapters": 5.0, "numba-loop": 60.0, "rows": 28.0, "numba-glue": 6.0,
        "bytecode": 1.0}
class Bar:
    """The progress of a stage on stderr, from the status file (a thread, every 0.25 s):
    ``[#####.....] 42%  12 s  now: the loop specialised to RK4, the CSV writer``."""

    def __init__(self, items: list[str], stream=None, width: int = 28):
        self.items = items
        self.stream = stream or sys.stderr
        self.width = width
        self.t0 = time.time()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self.shown = False

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        if self.shown:
            self.stream.write("\r" + " " * (self.width + 100) + "\r")
            self.stream.flush()

    def fraction(self, events, now: float) -> tuple[float, list[str]]:
        total = sum(COST[_kind(w)] for w in self.items) or 1.0
        done, running = 0.0, []
        started, finished = {}, set()
        for e in events:            # (the file begins with this warm-up)
            if e.get("what") not in self.items or e["what"] in finished:
                continue            # (a builder that waited for another's item says it too)
            if e["event"] == "start":
                started[e["what"]] = e["t"]
            elif e["event"] == "done":
                started.pop(e["what"], None)
                finished.add(e["what"])
                done += COST[_kind(e["what"])]
        for what, t in started.items():
            done += min(now - t, 0.95 * COST[_kind(what)])
            running.append(_label(what))
        return min(done / total, 1.0), running

    def _loop(self):
        while not self._stop.wait(0.25):
            frac, running = self.fraction(read_status(), time.time())
            n = int(round(frac * self.width))
            text = (f"\r[{'#' * n}{'.' * (self.width - n)}] {100 * frac:3.0f}%  "
                    f"{time.time() - self.t0:4.0f} s  "
                    + (f"now: {', '.join(running)}" if running else ""))
            self.stream.write(text[:self.width + 100].ljust(self.width + 100))
            self.stream.flush()
            self.shown = True


# ---- the command ------------------------------------------------------------------------------
def _plans(files, report):
    """``(file, model, plan)`` of each diagram that compiles (its problems to ``report``)."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.errors import BlocksimError, DiagramError
    from blocksim.engine.native.codegen import Unsupported, generate
    out = []
    for f in files:
        try:
            if not Path(f).exists():
                raise BlocksimError(f"{f}: no such file")
            model = compile_diagram(load(f))
            plan = generate(model)
        except DiagramError as exc:
            for p in exc.problems:
                report(p)
            continue
        except BlocksimError as exc:
            report(exc)
            continue
        except Unsupported as exc:
            print(f"{f}: not compiled ({exc}; it runs interpreted)", flush=True)
            continue
        _NAMES[plan.key] = Path(f).name
        out.append((f, model, plan))
    return out


def _first_items(plans) -> tuple[list[str], list[str], list[str]]:
    """The first stage's items, and its diagrams by the loop their first run loads
    (specialised, general)."""
    from blocksim.engine.native import aot
    from blocksim.engine.output import shortest
    items, spec_files, general_files = [], [], []
    for f, _, plan in plans:
        spec = aot.specialisation(plan.C[0])
        if aot.library_path(plan.key, spec).exists():
            continue
        (spec_files if spec else general_files).append(str(f))
        if not aot.kernel_path(spec).exists():
            items.append(f"loop-{spec or 'general'}")
        items.append(f"glue-{plan.key}")
    if not shortest.library_path().exists():
        items.append("formatter")
    return list(dict.fromkeys(items)), spec_files, general_files


def _rest_items(plans) -> list[str]:
    from blocksim.engine.native import aot, codegen
    items = []
    if not aot.kernel_path().exists():
        items.append("loop-general")
    for _, _, plan in plans:
        spec = aot.specialisation(plan.C[0])
        if spec and not aot.kernel_path(spec).exists():
            items.append(f"loop-{spec}")
        if not aot.library_path(plan.key).exists() or (
                spec and not aot.library_path(plan.key, spec).exists()):
            items.append(f"glue-{plan.key}")
    if not aot.library_path(aot.TABLE).exists():
        items.append("table")
    if not _adapters_built([m for _, m, _ in plans]):
        items.append("adapters")
    if not _numba_cached("blocksim.engine.run.loop", "run_kernel"):
        items.append("numba-loop")
    if not _numba_cached("blocksim.engine.run.batch", "run_rows"):
        items.append("rows")
    for f, _, plan in plans:
        d = codegen._numba_cache_of(codegen.cache_dir() / "kernels" / f"bsk_{plan.key}.py")
        if not (d.is_dir() and any(d.glob(f"bsk_{plan.key}.*.nbi"))):
            items.append(f"numba-glue-{Path(f).name}")
    return list(dict.fromkeys(items))


def _adapters_built(models) -> bool:
    """Whether the adapter libraries hold every kind of call of ``models`` (a lookup, no
    compile)."""
    from blocksim.engine.native import aot, table
    from blocksim.engine.native.codegen import Unsupported
    libs = aot.adapter_libraries()
    for m in models:
        try:
            kinds = table.generate(m).kinds
        except Unsupported:
            continue
        if any(all(lib.get(k) is None for lib in libs) for k in kinds):
            return False
    return True


def _numba_cached(module: str, fn: str) -> bool:
    """Whether numba's cache holds ``module``'s function ``fn`` (found without importing the
    module: importing the loop compiles it)."""
    import importlib.util
    from blocksim.engine.native import codegen
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin:
        return False
    path = Path(spec.origin)
    d = codegen._numba_cache_of(path)
    return d.is_dir() and any(d.glob(f"{path.stem}.{fn}-*.nbi"))


def warm(files, *, wait_all: bool = False, show: bool | None = None,
         report=None) -> int:
    """``blocksim cache --warm [FILE ...] [--wait] [--progress]`` (cli.py): the two stages
    above. Returns the exit code (2 when a diagram cannot be read)."""
    from blocksim.engine.native import aot
    report = report or (lambda p: print(f"error: {p}", file=sys.stderr))
    t0 = time.perf_counter()
    shipped = _shipped()
    given = [str(f) for f in files]
    first_files = given or [str(f) for f in shipped if f.name == "mrac_master_slave.yaml"]
    rest_files = given or [str(f) for f in shipped]
    if show is None:
        show = sys.stderr.isatty()
    bad = []
    n = _bytecode()
    if n:
        print(f"blocksim's bytecode: {n} modules", flush=True)
    if busy():                  # (an earlier warm-up's background stage: it builds the same)
        wait(lambda text: print(f"note: {text}", file=sys.stderr, flush=True))
    plans = _plans(rest_files, lambda p: bad.append(p) or report(p))
    first = [p for p in plans if str(p[0]) in first_files]
    items, spec_files, general_files = _first_items(first)
    if not _rest_items(plans):          # (everything built: no background stage)
        plans = []
    if items or plans:                  # (a new warm-up's status; else the last one's stays)
        status_path().parent.mkdir(parents=True, exist_ok=True)
        status_path().write_text("")
    was = {k: os.environ.get(k) for k in ("BLOCKSIM_WARM_STATUS", WARMING)}
    os.environ["BLOCKSIM_WARM_STATUS"] = str(status_path())     # (the builders report there,
    os.environ[WARMING] = "1"                                   # and wait for no one)
    try:
        background = _start_rest([p[0] for p in plans], dict(os.environ)) if plans else None
        builders = []       # (one per kind of loop; the CSV writer in the first)
        for fs, fmt in ((spec_files, True), (general_files, not spec_files)):
            if fs or (fmt and "formatter" in items):
                args = ["--first"] + (["--with-formatter"] if fmt else []) + fs
                builders.append(aot.build_in_subprocess(args, block=False))
        with (Bar(items) if show and items else _Nothing()):
            codes = [aot.wait(b) for b in builders if b is not None]
    finally:
        for k, v in was.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for f, _, plan in first:
        spec = aot.specialisation(plan.C[0])
        built = aot.library_path(plan.key, spec).exists()
        loop = "its loop specialised to its configuration" if spec else "the general loop"
        print(f"{f}: {f'its library ({loop})' if built else 'no library: it loads through numba'}",
              flush=True)
    print(f"ahead-of-time libraries: {time.perf_counter() - t0:.1f} s"
          + ("" if not any(codes) else " (some not built: those runs load through numba)"),
          flush=True)
    rest = _rest_items(plans)           # (what the background stage has left, roughly)
    if background is not None:
        if wait_all:
            with (Bar(rest) if show else _Nothing()):
                background.wait()
            code = next((e.get("code", 0) for e in reversed(read_status())
                         if e.get("event") == "finished"), 0)
            print(f"the rest: {time.perf_counter() - t0:.1f} s"
                  + ("" if not code else f" (see {cache_dir() / 'warm.log'})"), flush=True)
        else:
            what = ", ".join(_label(w) for w in rest[:6]) + (", ..." if len(rest) > 6 else "")
            print(f"the rest in the background (pid {background.pid}, low priority: {what}); "
                  "`blocksim cache --warm --wait` waits for it", flush=True)
    print(f"warm: {time.perf_counter() - t0:.1f} s (the diagrams' code in {cache_dir()})",
          flush=True)
    return 2 if bad else 0


class _Nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _shipped() -> list[Path]:
    d = Path(__file__).resolve().parents[2] / "diagrams"
    return sorted(d.glob("*.yaml")) if d.is_dir() else []


def _start_rest(files, env):
    """The background stage, detached, at low priority, holding the lock."""
    log = open(cache_dir() / "warm.log", "w")
    env = dict(env, BLOCKSIM_SPLIT_COMPILE="0")
    try:
        return subprocess.Popen([sys.executable, "-m", "blocksim.engine.native.warmup",
                                 "--rest", *map(str, files)], env=env,
                                stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                start_new_session=True, preexec_fn=lambda: os.nice(10))
    finally:
        log.close()


def _rest_main(files) -> int:
    """The background stage (see the module docstring): the ahead-of-time rest in a builder
    process, numba's compiles here, meanwhile."""
    import fcntl
    from blocksim.engine.native import aot
    fh = open(lock_path(), "a")
    fcntl.flock(fh, fcntl.LOCK_EX)
    code = 0
    try:
        builder = aot.build_in_subprocess(["--rest", *files], block=False)
        try:
            code |= numba_part(files)
        finally:
            if builder is not None:
                code |= aot.wait(builder)
    finally:
        event("finished", "rest", code=code)
        fh.close()
    return code


def numba_part(files, say=None, report=None) -> int:
    """numba's compiles: the loop, a study's rows, each diagram's glue and the table glue's
    adapters of its kinds of call (``say(line)`` after each, in the foreground; a diagram's
    problems to ``report``). Returns 2 when a diagram could not be read."""
    from blocksim.engine.errors import BlocksimError, DiagramError
    t = time.perf_counter()
    event("start", "numba-loop")
    from blocksim.engine.run import loop  # noqa: F401  (compiled here, or loaded)
    event("done", "numba-loop")
    if say:
        say(f"engine loop: {time.perf_counter() - t:.1f} s")
    t = time.perf_counter()
    event("start", "rows")
    from blocksim.engine.run import batch  # noqa: F401  (a study's rows: `blocksim sweep`)
    event("done", "rows")
    if say:
        say(f"a study's rows: {time.perf_counter() - t:.1f} s")
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.native.codegen import Unsupported, generate, load_module
    code = 0
    for f in files:
        t = time.perf_counter()
        what = f"numba-glue-{Path(f).name}"
        event("start", what)
        try:
            model = compile_diagram(load(f))
            load_module(generate(model))
            warm_table(model)
        except Unsupported as exc:
            if say:
                say(f"{f}: not compiled ({exc}; it runs interpreted)")
            continue
        except DiagramError as exc:
            for p in exc.problems:
                (report or print)(p)
            code = 2
            continue
        except BlocksimError as exc:
            (report or print)(exc)
            code = 2
            continue
        finally:
            event("done", what)
        if say:
            say(f"{f}: {time.perf_counter() - t:.1f} s")
    return code


def warm_table(model) -> None:
    """The table glue and the adapters of ``model``'s calls through numba
    (engine/native/table.py): a diagram edited from this one then runs its first run without
    compiling, unless it makes a call of a kind none of these diagrams makes."""
    from blocksim.engine.native import table
    from blocksim.engine.native.codegen import Unsupported
    try:
        table.load(table.generate(model))
    except Unsupported:
        pass                    # (its edits run on the text glue's first tier)


def _bytecode() -> int:
    """Write the bytecode of blocksim's modules (``__pycache__``, as ``pip install`` does for
    a package it copies, but not for an editable one): with ``PYTHONDONTWRITEBYTECODE`` set,
    as on our CI machines, Python would otherwise compile their text at every start (0.2 s of
    a warm run there). Modules whose folder is read-only are left alone. Returns how many
    have their bytecode (written now, or already up to date)."""
    import compileall
    import py_compile
    root = Path(__file__).resolve().parents[2]
    count = 0
    for path in [root / "__init__.py", root / "cli.py", *(root / "engine").rglob("*.py"),
                 *(root / "blocks").rglob("*.py")]:
        try:
            if compileall.compile_file(str(path), quiet=2, invalidation_mode=
                                       py_compile.PycInvalidationMode.TIMESTAMP):
                count += 1
        except OSError:
            continue
    return count


def numba_only(files) -> int:
    """The warm-up without ahead-of-time libraries: numba's compiles, in the foreground."""
    t0 = time.perf_counter()
    files = [str(f) for f in files] or [str(f) for f in _shipped()]
    n = _bytecode()
    if n:
        print(f"blocksim's bytecode: {n} modules", flush=True)
    missing = [f for f in files if not Path(f).exists()]
    for f in missing:
        print(f"error: {f}: no such file", file=sys.stderr)
    code = numba_part([f for f in files if f not in missing],
                      say=lambda line: print(line, flush=True),
                      report=lambda p: print(f"error: {p}", file=sys.stderr))
    print(f"warm: {time.perf_counter() - t0:.1f} s (the diagrams' code in {cache_dir()})")
    return 2 if missing or code else 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--rest"]:
        sys.exit(_rest_main(sys.argv[2:]))
    sys.exit("usage: python -m blocksim.engine.native.warmup --rest DIAGRAM ...")

"""Ahead-of-time machine code for warm runs: the loop and a structure's glue in one shared library.

A warm run loaded through numba (its cache) pays for numba itself before the first tick: the
import (~0.2 s), and the refresh of every typing and lowering registry it does before it
loads a cached function (~0.3 s; it imports scipy.linalg among others), although the cached
machine code needs none of them. This module writes the same machine code as a shared library
once, and a warm run then loads it with ``ctypes`` without importing numba.

- **The loop** (``run_kernel``, engine/run/loop.py) is compiled once into an object file by
  numba's own ahead-of-time code generator (position-independent code for the host CPU),
  behind an entry point ``bsk_entry(table_i, table_f)`` that rebuilds the loop's arguments
  from two flat tables: addresses and sizes of the caller's arrays, and the settings.
- **A structure's glue** (engine/native/codegen.py's generated functions) is compiled into
  a second object, its functions exported under fixed names, and linked with the loop's
  object into ``bsk_<key>.so`` by the system's C compiler (``cc -shared``).
- The run (engine/simulate.py) passes the glue's addresses in the table: the loop calls them
  through numba's first-class function values, as it calls the JIT-compiled glue.
- **The loop specialised to a configuration.** A structure that runs an explicit method
  (RK4, RK8, RK45, DOP853) also gets a library whose loop is compiled for its configuration
  (the structure record's numbers, ``abi.STRUCTURE_DTYPE``: the method, the counts of
  surfaces, sources and delay lines, the recording's mode...) as constants: the same text,
  engine/run/loop.py, with each ``C.cfg[0].<field>`` replaced by its value
  (aot_build.specialized_source), so that LLVM drops the branches that configuration never
  takes and keeps what is left in registers (the paper's loop 11 % faster,
  docs/performance.md). Its object is shared by every structure of the same configuration
  (``kernel_<spec>_<key>.o``). A run loads the specialised library when there is one, else
  the general one: both compute the same numbers (tests/test_aot.py compares them exactly).
  Implicit methods keep the general loop: their time goes to Newton iterations and
  factorisations, and their specialised loop would cost about as long to compile as the
  general one.

- **The table glue** (engine/native/table_glue.py, the first run of a new structure) is
  linked with the general loop into ``bsk_table_<key>.so`` (:data:`TABLE`), and the adapters
  of the shipped diagrams' kinds of call into ``bska_<kinds>_<key>.so``, one exported
  function per kind (:func:`adapter_libraries`): a new structure made of those kinds runs
  its first run without numba.

Both objects are compiled by engine/native/aot_build.py (the loop's with
engine/native/aot_kernel.py, a file of the loop's key) in a separate process whose numba
cache is an empty directory (numba links what a function calls as LLVM IR, which a cached
function no longer has). Without a C compiler the libraries are not built and runs load
through numba as before.
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import numpy as np

from blocksim.engine.native.paths import cache_dir

#: the files whose text the loop's machine code depends on (a change rebuilds it)
_SOURCES = ("engine/run/loop.py", "engine/run/implicit.py", "engine/run/abi.py",
            "engine/native/views.py", "engine/native/aot_kernel.py")
_ROOT = Path(__file__).resolve().parents[2]
#: the key of the table glue's library (engine/native/table_glue.py: the loop with the
#: glue that reads its calls from a table, for every structure's first run)
TABLE = "table"
#: the glue functions, in the loop's order (loop.Glue), and their exported names
GLUE = ("_pass_init", "_pass_cont", "_pass_cont_fresh", "_rhs", "_surf", "_select_crossed",
        "_event_calls", "_event_updates", "_external")


# ---- names and places (numba-free) ----------------------------------------------------------
def enabled() -> bool:
    """Whether runs may use ahead-of-time libraries (``BLOCKSIM_AOT=0`` turns them off)."""
    return os.environ.get("BLOCKSIM_AOT", "1") != "0"


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.startswith(("flags", "Features")):
                    return hashlib.sha1(line.encode()).hexdigest()[:12]
    except OSError:
        pass
    import platform
    return platform.machine() + platform.processor()


_KEY = None


def kernel_key() -> str:
    """What the loop's machine code depends on: its sources, numba's version, this Python,
    this CPU's features (the code is compiled for the host CPU)."""
    global _KEY
    if _KEY is None:
        from importlib.metadata import version
        h = hashlib.sha256()
        for rel in _SOURCES:
            h.update((_ROOT / rel).read_bytes())
        h.update(f"{version('numba')} {sys.version_info[:2]} {_cpu()}".encode())
        _KEY = h.hexdigest()[:16]
    return _KEY


def directory() -> Path:
    return cache_dir() / "aot"


#: the methods whose runs get a loop specialised to their configuration (abi's codes: RK4,
#: RK8, RK45, DOP853)
SPECIALISED_METHODS = (0, 1, 2, 4)


def specialisation(cfg) -> str | None:
    """The name of the loop specialised to the structure record ``cfg`` (plan.C[0], in
    ``abi.STRUCTURE_DTYPE``'s order): ``c`` and its numbers, or None (the general loop; also
    with ``BLOCKSIM_AOT_SPECIALISE=0``, which builds and loads the general libraries only)."""
    vals = [int(v) for v in cfg]
    if vals[1] not in SPECIALISED_METHODS or \
            os.environ.get("BLOCKSIM_AOT_SPECIALISE", "1") == "0":
        return None
    return "c" + ".".join(str(v) for v in vals)


def parse_specialisation(spec: str) -> tuple[int, ...]:
    if not spec.startswith("c"):
        raise ValueError(f"not a loop specialisation: {spec!r}")
    return tuple(int(v) for v in spec[1:].split("."))


def library_path(plan_key: str, spec: str | None = None) -> Path:
    """The library of a structure, with the general loop or (``spec``) a specialised one."""
    name = plan_key if spec is None else f"{plan_key}-{spec}"
    return directory() / f"bsk_{name}_{kernel_key()}.so"


def kernel_path(spec: str | None = None) -> Path:
    """The loop's object: the general one, or the one specialised to ``spec``."""
    return directory() / (f"kernel_{kernel_key()}.o" if spec is None
                          else f"kernel_{spec}_{kernel_key()}.o")


def compiler() -> list[str] | None:
    """The C compiler that links the objects (``cc``, ``gcc`` or Python's own), or None."""
    for c in (os.environ.get("CC"), "cc", "gcc", (sysconfig.get_config_var("CC") or "").split()[0:1]):
        if isinstance(c, list):
            c = c[0] if c else None
        if c and shutil.which(c):
            return [shutil.which(c)]
    return None


def build_in_subprocess(files, block: bool = True):
    """Build the loop's object and ``files``' libraries in a new process whose numba cache is
    empty (numba links callees as LLVM IR, which cached functions no longer have)."""
    if compiler() is None:
        return None
    tmp = tempfile.mkdtemp(prefix="blocksim-aot-")
    cmd = [sys.executable, "-m", "blocksim.engine.native.aot_build", *map(str, files)]
    p = subprocess.Popen(cmd, env=_build_env(tmp), stdin=subprocess.DEVNULL)
    p.blocksim_tmp = tmp
    return wait(p) if block else p


def _build_env(tmp: str, **more) -> dict:
    """A build's environment: numba's cache an empty directory, everything in one process."""
    return dict(os.environ, NUMBA_CACHE_DIR=tmp, BLOCKSIM_LOOP_EAGER="0",
                BLOCKSIM_SPLIT_COMPILE="0", **more)


def _what(plan_key: str, spec: str | None) -> str:
    return plan_key if spec is None else f"{plan_key}-{spec}"


def build_structure(plan_key: str, spec: str | None = None) -> bool:
    """Build a structure's libraries now (its glue's text in the cache: a run or a load of
    it wrote it), in a process of its own, and wait (the benchmarks: a study's structure
    measured on its library). Returns whether they are there."""
    if compiler() is None:
        return False
    tmp = tempfile.mkdtemp(prefix="blocksim-aot-")
    try:
        subprocess.run([sys.executable, "-m", "blocksim.engine.native.aot_build", "--key",
                        _what(plan_key, spec)], env=_build_env(tmp), stdin=subprocess.DEVNULL,
                       check=False)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return library_path(plan_key, spec).exists()


#: a background build whose lock is older than this is taken to have died
LOCK_AGE_S = 900.0


def background_builds() -> bool:
    """Whether a run's structure can have its library built in the background: libraries
    on, ``BLOCKSIM_AOT_BACKGROUND`` not 0, a C compiler, and the loop's object built (the
    loop's object is `blocksim cache --warm`'s to build, a minute or two of CPU: without
    it, runs stay on numba rather than pay that unasked)."""
    return (enabled() and os.environ.get("BLOCKSIM_AOT_BACKGROUND", "1") != "0"
            and compiler() is not None
            and kernel_path().exists())


def build_in_background(plan_key: str, spec: str | None = None) -> bool:
    """Start building the library of a structure a run just compiled through numba (its glue
    is in the cache, or at least its text: engine/simulate.py's first tier), or ran on the
    general loop where a specialised one (``spec``) can be built, in a detached process at
    low priority, so that the next run of it loads without numba (5-15 s of one core; a
    configuration's first specialised loop another ~25 s); a no-op when there is one, one is
    being built, or :func:`background_builds` is False. Returns whether a build started."""
    import time
    if (not background_builds() or
            (library_path(plan_key).exists() and
             (spec is None or library_path(plan_key, spec).exists()))
            or not (cache_dir() / "kernels" / f"bsk_{plan_key}.py").exists()):
        return False
    d = directory()
    d.mkdir(parents=True, exist_ok=True)
    lock = d / f"bsk_{plan_key}.lock"
    for _ in range(2):
        try:
            os.close(os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            break
        except FileExistsError:
            try:
                if time.time() - lock.stat().st_mtime < LOCK_AGE_S:
                    return False
                lock.unlink()
            except OSError:
                return False
    else:
        return False
    tmp = tempfile.mkdtemp(prefix="blocksim-aot-")
    env = _build_env(tmp, BLOCKSIM_AOT_TMP=tmp, BLOCKSIM_AOT_LOCK=str(lock))
    try:
        subprocess.Popen([sys.executable, "-m", "blocksim.engine.native.aot_build", "--key",
                          _what(plan_key, spec)], env=env, stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True, preexec_fn=lambda: os.nice(10))
    except OSError:
        lock.unlink(missing_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)
        return False
    return True


def wait(p) -> int:
    """Wait for a build started by :func:`build_in_subprocess` (its exit code)."""
    try:
        return p.wait()
    finally:
        shutil.rmtree(p.blocksim_tmp, ignore_errors=True)


# ---- running (numba-free) -------------------------------------------------------------------
class Library:
    """A structure's ahead-of-time library: ``run(*loop_args)`` is ``loop.run_kernel``."""

    def __init__(self, path: Path, spec: str | None = None):
        key = kernel_key()
        #: the loop's specialisation (None: the general loop)
        self.spec = spec
        meta = json.loads((path.parent / f"layout_{key}.json").read_text())
        self.layout = meta["layout"]
        self.lib = ctypes.CDLL(str(path))
        self.entry = self.lib.bsk_entry
        self.entry.restype = ctypes.c_int32
        self.entry.argtypes = [ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_void_p),
                               ctypes.c_int64, ctypes.c_int64]
        self.glue = [ctypes.cast(getattr(self.lib, f"bsk_g{i}"), ctypes.c_void_p).value
                     for i in range(len(GLUE))]
        #: the loop's numba-convention entry (``run_kernel``'s arguments), what
        #: engine/run/batch.py's rows call through a first-class function value (None in a
        #: library without it: the rows then run through numba)
        loop = getattr(self.lib, "bsk_loop", None)
        self.loop = None if loop is None else ctypes.cast(loop, ctypes.c_void_p).value
        self.I = np.zeros(meta["n_i"], np.int64)
        self.F = np.zeros(meta["n_f"], np.float64)
        self._ret = ctypes.c_int64(0)
        self._exc = ctypes.c_void_p(None)
        # the tables filled in C (the shim's bsk_marshal, with the GIL held): the first
        # call fills them in Python, which checks every array's dtype, and gives each array
        # leaf the buffer format its array had, which the C filling then checks
        try:
            self._marshal = ctypes.PyDLL(str(path)).bsk_marshal
        except AttributeError:
            self._marshal = None
        else:
            self._marshal.restype = ctypes.c_ssize_t
            self._marshal.argtypes = [ctypes.py_object, ctypes.py_object, ctypes.c_void_p,
                                      ctypes.c_void_p, ctypes.c_ssize_t]
        self._leaves = None
        self._Ip, self._Fp = self.I.ctypes.data, self.F.ctypes.data

    def run(self, *args) -> None:
        """The loop on ``args`` (run_kernel's, the glue functions' places holding anything):
        the tables filled from them, checked against the loop's signature, then the call."""
        if self._leaves is not None:
            self._marshal(args[len(GLUE):], self._leaves, self._Ip, self._Fp, len(GLUE))
        else:
            self.fill(args)
        status = self.entry(ctypes.byref(self._ret), ctypes.byref(self._exc),
                            self._Ip, self._Fp)
        if status != 0:          # (numba's error status: a block's code raised; the
            # exception's text stays in the library, the interpreted rerun reports it)
            raise RuntimeError("a block's code raised in the compiled run")

    def fill(self, args) -> None:
        """The tables from ``args`` in Python (the reference for the C filling: tests/
        test_aot.py compares them), and the leaves the C filling checks against."""
        I, F, lay = self.I, self.F, self.layout
        ii = fi = li = 0
        leaves, learn = [], True
        stack = list(reversed(args[len(GLUE):]))
        for g in self.glue:
            I[ii] = g
            ii += 1
            li += 1
        while stack:
            v = stack.pop()
            if isinstance(v, tuple):
                stack.extend(reversed(v))
                continue
            kind = lay[li]
            li += 1
            if kind[0] == "arr":
                a = v
                if (not isinstance(a, np.ndarray) or a.ndim != kind[2]
                        or not a.flags.c_contiguous or _text(a.dtype) != kind[1]):
                    raise TypeError(f"aot: argument {li} is not a {kind[1]} array of "
                                    f"{kind[2]} dimension(s), C order")
                try:
                    leaves.append((0, a.ndim, a.itemsize, memoryview(a).format.encode()))
                except (ValueError, TypeError):     # (no buffer format: filled in Python)
                    learn = False
                I[ii] = a.ctypes.data
                I[ii + 1:ii + 1 + a.ndim] = a.shape
                ii += 1 + a.ndim
            elif kind[0] == "f8":
                leaves.append((1, 0, 8, b""))
                F[fi] = v
                fi += 1
            else:
                leaves.append((2, 0, 8, b""))
                I[ii] = v
                ii += 1
        if li != len(lay):
            raise TypeError("aot: the loop's arguments do not match its signature")
        if learn and self._marshal is not None and self._leaves is None:
            self._leaves = tuple(leaves)


_TEXTS: dict = {}


def _text(dt) -> str:
    t = _TEXTS.get(dt)
    if t is None:
        t = _TEXTS[dt] = dt.str if dt.fields is None else str(dt.descr)
    return t


_LOADED: dict = {}


class Adapters:
    """A library of the table glue's adapters (engine/native/table.py), one exported
    function ``bska_<kind>`` per kind of call: ``get(kind)`` is its address, or None."""

    def __init__(self, path: Path):
        self.lib = ctypes.CDLL(str(path))
        self._addrs: dict[str, int | None] = {}

    def get(self, kind: str) -> int | None:
        if kind not in self._addrs:
            try:
                fn = getattr(self.lib, f"bska_{kind}")
                self._addrs[kind] = ctypes.cast(fn, ctypes.c_void_p).value
            except AttributeError:
                self._addrs[kind] = None
        return self._addrs[kind]


_ADAPTER_LIBS: dict = {}


def adapters_path(name: str) -> Path:
    """An adapter library (``name``: the hash of the kinds it holds)."""
    return directory() / f"bska_{name}_{kernel_key()}.so"


def adapter_libraries() -> list[Adapters]:
    """The adapter libraries built for this loop (none when libraries are turned off)."""
    if not enabled() or not directory().is_dir():
        return []
    out = []
    for path in sorted(directory().glob(f"bska_*_{kernel_key()}.so")):
        lib = _ADAPTER_LIBS.get(path)
        if lib is None:
            try:
                lib = _ADAPTER_LIBS[path] = Adapters(path)
            except OSError:
                continue
        out.append(lib)
    return out


def load(plan_key: str, spec: str | None = None):
    """The ahead-of-time library of a structure: with the loop specialised to ``spec`` when
    there is one, else with the general loop; None when neither is built (or libraries are
    turned off)."""
    if not enabled():
        return None
    for s in ((spec, None) if spec is not None else (None,)):
        path = library_path(plan_key, s)   # (memo by file: the cache folder may change)
        lib = _LOADED.get(path)
        if lib is None:
            if not path.exists():
                continue
            try:
                lib = _LOADED[path] = Library(path, s)
            except (OSError, ValueError, KeyError, TypeError):
                continue
        return lib
    return None



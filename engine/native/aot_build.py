"""Building the ahead-of-time libraries (numba; see engine/native/aot.py).

Run as ``python -m blocksim.engine.native.aot_build [DIAGRAM ...]`` by
:func:`engine.native.aot.build_in_subprocess`, in a process whose numba cache is empty:
numba links what a function calls as LLVM IR, which a function loaded from its cache no
longer has. The loop's object is engine/native/aot_kernel.py's to build (its text is part of
the loop's key; this file's is not); here a structure's glue functions are compiled into an
object, one wrapper each, exported as ``bsk_g0`` ... ``bsk_g8``, and the system's C
compiler links it with the loop's object and the runtime shim into the structure's library;
also the table glue's library, the adapters' and the CSV writer's, and the two stages of
`blocksim cache --warm` (``--first``, ``--rest``: engine/native/warmup.py).
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

from blocksim.engine.native.aot import (GLUE, compiler, directory, kernel_key, kernel_path,
                                          library_path, specialisation)
from blocksim.engine.native.aot_kernel import (  # noqa: F401  (the loop's object: its file)
    _aot_library, _array_of, _build_shim, _building, _export, _finish, _flags, _write,
    build_kernel, entry_source, layout, specialized_loop, specialized_source)


def _missing(key: str, specs) -> tuple:
    return tuple(s for s in dict.fromkeys(specs) if not library_path(key, s).exists())


def build_glue(plan, d: Path, specs=None) -> None:
    """The shared libraries of ``plan``'s structure: with the general loop, and with the
    loop specialised to its configuration when it has one (``specs``: those of them; see
    :func:`link_glue`)."""
    from blocksim.engine.native import codegen
    every = (None, specialisation(plan.C[0]))
    todo = _missing(plan.key, every if specs is None else specs)
    if todo:
        later = set(_missing(plan.key, every)) - set(todo)   # (another stage's to link)
        link_glue(plan.key, lambda: _glue_module(codegen.write_source(plan)), d, todo,
                  keep=bool(later))


def build_glue_of_key(key: str, d: Path) -> None:
    """The shared libraries of the structure whose glue module the cache holds under
    ``key`` (a run through numba wrote it: kernels/bsk_<key>.py); ``key-spec`` adds the one
    with the loop specialised to ``spec``."""
    from blocksim.engine.native import codegen
    key, _, spec = key.partition("-")
    specs = _missing(key, (None, spec or None))
    if specs:
        path = codegen.cache_dir() / "kernels" / f"bsk_{key}.py"
        link_glue(key, lambda: _glue_module(path), d, specs)


def _glue_module(path: Path):
    """A structure's glue module executed without numba compiling its functions (each is
    compiled once, into the library's object, by :func:`link_glue`)."""
    from blocksim.engine.native import codegen, jit
    was, jit.SPLIT = jit.SPLIT, jit.Split(compile_only=())
    try:
        return codegen._exec(path.stem, path)
    finally:
        jit.SPLIT = was


def link_glue(key: str, mod, d: Path, specs=(None,), keep: bool = False) -> None:
    """The glue functions of ``mod`` (a module, or a function that makes it) compiled into
    an object (kept from an earlier build of the structure when it is there), linked with
    the loop's into the structure's library; one library per entry of ``specs`` (None: the
    general loop; else the loop specialised to it), from the one glue object: those whose
    loop is built first, then each missing loop is built and linked. ``keep``: the object
    stays for a library of the structure built later (`blocksim cache --warm`'s two
    stages)."""
    kkey = kernel_key()
    gobj = d / f"glue_{key}_{kkey}.o"
    with _building(gobj):
        specs = [s for s in specs if not library_path(key, s).exists()]
        if not specs:               # (another builder linked them meanwhile)
            return
        if not gobj.exists():
            glue_object(key, mod() if callable(mod) else mod, gobj)
        try:
            for spec in sorted(specs, key=lambda s: not kernel_path(s).exists()):
                if not kernel_path(spec).exists():
                    progress("start", f"loop-{spec or 'general'}")
                    build_kernel(d, spec)
                    progress("done", f"loop-{spec or 'general'}")
                _link(library_path(key, spec), [kernel_path(spec), gobj, d / f"shim_{kkey}.o"])
        finally:
            if not keep:
                gobj.unlink(missing_ok=True)


def glue_object(key: str, mod, out: Path) -> None:
    """The glue functions of ``mod`` compiled into the object ``out``, each behind its
    exported wrapper ``bsk_g<i>``."""
    from numba.core.compiler_lock import global_compiler_lock
    from blocksim.engine.run import loop
    sigs = (loop.SIG_PASS, loop.SIG_PASS, loop.SIG_PASS, loop.SIG_RHS, loop.SIG_SURF,
            loop.SIG_SELECT, loop.SIG_EVENT_CALLS, loop.SIG_EVENT_UPDATES, loop.SIG_EXT)
    progress("start", f"glue-{key}")
    with global_compiler_lock:
        ctx, library = _aot_library(f"bsk_{key}")
        exports: list = []
        for i, (name, sig) in enumerate(zip(GLUE, sigs)):
            fn = loop.none_ext if name == "_external" else getattr(mod, name)
            _compile_export(ctx, library, fn, sig, f"bsk_g{i}", exports)
        _write(out, _finish(library, exports))
    progress("done", f"glue-{key}")


def progress(event: str, what: str) -> None:
    """A line of `blocksim cache --warm`'s progress (``$BLOCKSIM_WARM_STATUS``, the status
    file engine/native/warmup.py reads), when it is watching."""
    path = os.environ.get("BLOCKSIM_WARM_STATUS")
    if not path:
        return
    import time
    line = json.dumps({"event": event, "what": what, "t": time.time(),
                       "pid": os.getpid()}) + "\n"
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line.encode())
        finally:
            os.close(fd)
    except OSError:
        pass


def _compile_export(ctx, library, fn, sig, symbol: str, exports: list) -> None:
    """``fn`` compiled for ``sig`` into ``library`` behind an exported wrapper ``symbol``
    (numba's calling convention, what a first-class function value calls)."""
    from numba import njit
    from numba.core.compiler import compile_extra
    from numba.core.registry import cpu_target
    args = ", ".join(f"a{j}" for j in range(len(sig.args)))
    # the function's body inlined into its exported wrapper (a call would be a second call
    # per pass, copying its by-value arguments again); a body that needs numba's runtime (an
    # allocation) cannot be inlined into this wrapper, which has none: it is called
    # (a glue function compiled with bounds checks, one a user's block function is inlined
    # into, keeps them in the wrapper it is inlined into)
    flags = _flags()
    flags.boundscheck = bool(getattr(fn, "targetoptions", {}).get("boundscheck"))

    def wrapped(d_):
        ns = {"_d": d_}
        exec(f"def _w({args}):\n    return _d({args})\n", ns)
        return compile_extra(cpu_target.typing_context, ctx, ns["_w"], sig.args,
                             sig.return_type, flags, locals={}, library=library)
    try:
        cres = wrapped(njit(inline="always")(getattr(fn, "py_func", fn)))
    except Exception:
        # (the glue's modules are executed without numba's JIT compile, _glue_module: a
        # function that needs numba's runtime, an allocation, is compiled by it first, with
        # its runtime, then linked in; compiled as the wrapper's callee it would inherit the
        # wrapper's flags, which have none)
        if hasattr(fn, "compile") and not fn.signatures:
            fn.compile(sig.args)
        cres = wrapped(fn)
    _export(library, cres, symbol, exports)


def _link(out: Path, objects) -> None:
    """``objects`` linked into the shared library ``out`` (written whole, then renamed)."""
    tmp = out.with_name(out.stem + f".tmp{os.getpid()}.so")
    try:
        subprocess.run(compiler() + ["-shared", "-o", str(tmp), *map(str, objects), "-lm"],
                       check=True, capture_output=True)
        ctypes.CDLL(str(tmp))   # (every symbol resolves: or this raises, no library)
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)


def build_table(d: Path) -> None:
    """The table glue's library (the general loop with engine/native/table_glue.py's
    functions as its glue), if missing."""
    from blocksim.engine.native.aot import TABLE
    if not library_path(TABLE).exists():
        from types import SimpleNamespace
        from blocksim.engine.native import table_glue
        link_glue(TABLE, SimpleNamespace(**table_glue.GLUE), d)


def build_adapters(d: Path, models) -> None:
    """A library of the table glue's adapters of ``models``' kinds of call that no adapter
    library holds yet (engine/native/table.py): linked with the runtime shim only, so it
    needs no loop (`blocksim cache --warm` builds it in its second builder, beside the
    general loop)."""
    from numba.core.compiler_lock import global_compiler_lock
    from blocksim.engine.native import table
    from blocksim.engine.native.aot import adapter_libraries, adapters_path
    from blocksim.engine.native.codegen import Unsupported
    have = adapter_libraries()
    kinds = {}
    for m in models:
        try:
            tp = table.generate(m)
        except Unsupported:
            continue
        for key, k in tp.kinds.items():
            if all(lib.get(key) is None for lib in have):
                kinds[key] = k
    if not kinds:
        return
    from blocksim.engine.native.table_abi import ADAPT
    name = hashlib.sha256(" ".join(sorted(kinds)).encode()).hexdigest()[:16]
    with global_compiler_lock:
        ctx, library = _aot_library(f"bska_{name}")
        exports: list = []
        for key, k in sorted(kinds.items()):
            _compile_export(ctx, library, table.module_of(k).adapter, ADAPT, f"bska_{key}",
                            exports)
        obj = d / f"adapters_{name}_{kernel_key()}.o"
        _write(obj, _finish(library, exports))
    if not (d / f"shim_{kernel_key()}.o").exists():
        _build_shim(d)
    try:
        _link(adapters_path(name), [obj, d / f"shim_{kernel_key()}.o"])
    finally:
        obj.unlink(missing_ok=True)


def build_formatter(d: Path) -> None:
    """The CSV writer's library (engine/output/ryu.py's ``format_rows`` behind the exported
    ``bskfmt_rows(data, rows, cols, out, size)``, engine/output/shortest.py), if missing:
    linked with the runtime shim only."""
    from numba.core import types
    from numba.core.compiler import compile_extra
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.registry import cpu_target
    from blocksim.engine.output import ryu, shortest
    out = shortest.library_path()
    if out.exists():
        return
    ns = {"format_rows": ryu.format_rows, "_a2": _array_of(types.float64[:, ::1]),
          "_a1": _array_of(types.uint8[::1])}
    exec("def bskfmt_rows(pdata, rows, cols, pout, size):\n"
         "    return format_rows(_a2(pdata, rows, cols), _a1(pout, size))\n", ns)
    with global_compiler_lock:
        ctx, library = _aot_library("bskfmt")
        exports: list = []
        cres = compile_extra(cpu_target.typing_context, ctx, ns["bskfmt_rows"],
                             (types.int64,) * 5, types.int64, _flags(), locals={},
                             library=library)
        _export(library, cres, "bskfmt_rows", exports)
        obj = d / f"fmt_{os.getpid()}_{kernel_key()}.o"   # (kept by a concurrent _prune)
        _write(obj, _finish(library, exports))
    if not (d / f"shim_{kernel_key()}.o").exists():
        _build_shim(d)
    try:
        _link(out, [obj, d / f"shim_{kernel_key()}.o"])
    finally:
        obj.unlink(missing_ok=True)


def _formatter(d: Path) -> int:
    """:func:`build_formatter`, a failure reported (the CSV is then written with ``repr``)."""
    try:
        build_formatter(d)
    except Exception as exc:
        print(f"aot: the CSV writer not built ({type(exc).__name__}: {exc})", file=sys.stderr)
        return 1
    return 0


def _prune(d: Path) -> None:
    """Remove what belongs to the versions of the loop this installation built before (its
    objects and libraries): each installation (the folder blocksim runs from) records the
    loop it builds for (``install_<hash>.key``), and a version another installation still
    records is kept (several installations, venvs or checkouts, may share a cache)."""
    key = kernel_key()
    root = str(Path(__file__).resolve().parents[2])
    mine = d / f"install_{hashlib.sha1(root.encode()).hexdigest()[:12]}.key"
    try:
        old = [k for k in mine.read_text().split() if k != key]
    except OSError:
        old = []
    _write(mine, key.encode())
    kept = set()
    for rec in d.glob("install_*.key"):
        try:
            kept.update(rec.read_text().split())
        except OSError:
            pass
    gone = [k for k in old if k not in kept]
    for p in d.iterdir():
        stem = p.name.rsplit(".", 1)[0]
        if p.suffix in (".o", ".so", ".json", ".py") and any(stem.endswith(k) for k in gone):
            try:
                p.unlink()
            except OSError:
                pass


def _table_on() -> bool:
    """Whether to build the table glue's libraries (``BLOCKSIM_TABLE_TIER=0``: the table tier
    off, as for engine/simulate.py)."""
    return os.environ.get("BLOCKSIM_TABLE_TIER", "1") != "0"


def _first(argv, d: Path) -> int:
    """``--first [--with-formatter] DIAGRAM ...``: the library each diagram's first run
    loads (its loop specialised to its configuration when it has one, else the general
    loop), the loops it needs built first, and the CSV writer; the glue objects are kept
    for the other libraries, which ``--rest`` links (`blocksim cache --warm`'s first
    stage, engine/native/warmup.py)."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.native.codegen import Unsupported, generate
    from blocksim.engine.native import aot
    formatter = argv[:1] == ["--with-formatter"]
    code = 0
    plans = []
    for f in argv[1:] if formatter else argv:
        try:
            plans.append((f, generate(compile_diagram(load(f)))))
        except Unsupported:
            continue
        except Exception as exc:    # (its first run loads through numba)
            print(f"aot: {f}: not built ({type(exc).__name__}: {exc})", file=sys.stderr)
            code = 1
    # the loops (the longest items) each in a process of its own, on the other core, while
    # this one compiles the CSV writer and the glue; linking waits for a loop's lock
    loops = []
    for spec in dict.fromkeys(specialisation(plan.C[0]) for _, plan in plans):
        if not kernel_path(spec).exists():
            loops.append(aot.build_in_subprocess(["--kernel", spec or "general"], block=False))
    if formatter:
        progress("start", "formatter")
        code |= _formatter(d)
        progress("done", "formatter")
    for f, plan in plans:
        try:
            build_glue(plan, d, (specialisation(plan.C[0]),))
        except Exception as exc:
            print(f"aot: {f}: not built ({type(exc).__name__}: {exc})", file=sys.stderr)
            code = 1
    for p in loops:
        if p is not None:
            code |= aot.wait(p)
    return code


def _kernel(spec: str | None, d: Path) -> int:
    """``--kernel SPEC|general``: the loop's object alone (:func:`_first`'s other process)."""
    if kernel_path(spec).exists():
        return 0
    progress("start", f"loop-{spec or 'general'}")
    build_kernel(d, spec)
    progress("done", f"loop-{spec or 'general'}")
    return 0


def _rest(argv, d: Path) -> int:
    """``--rest DIAGRAM ...``: what ``--first`` leaves (`blocksim cache --warm`'s second
    stage, in the background): the general loop, every library of the diagrams, the table
    glue's library and the adapters of the diagrams' kinds of call, the CSV writer if it is
    missing."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.native.codegen import Unsupported, generate
    code = 0
    if not kernel_path().exists():
        progress("start", "loop-general")
        try:
            build_kernel(d)
        except Exception as exc:        # (no library at all: every run loads through numba)
            print(f"aot: the loop's object not built ({type(exc).__name__}: {exc})",
                  file=sys.stderr)
            return 1
        _prune(d)
        progress("done", "loop-general")
    models = []
    for f in argv:
        try:
            models.append(compile_diagram(load(f)))
            build_glue(generate(models[-1]), d)
        except Unsupported:
            continue
        except Exception as exc:
            print(f"aot: {f}: not built ({type(exc).__name__}: {exc})", file=sys.stderr)
            code = 1
    if models and _table_on():
        try:
            progress("start", "table")
            build_table(d)
            progress("done", "table")
            progress("start", "adapters")
            build_adapters(d, models)
            progress("done", "adapters")
        except Exception as exc:
            print(f"aot: the table glue not built ({type(exc).__name__}: {exc})",
                  file=sys.stderr)
            code = 1
    return code | _formatter(d)


def _main(argv) -> int:
    """``python -m blocksim.engine.native.aot_build [DIAGRAM ...] [--key KEY ...]``: the
    loop's object, and a library per diagram's structure, or per structure key whose glue the
    cache holds (run by engine/native/aot.py in a process with an empty numba cache).
    ``--loops DIAGRAM ...``: only the specialised loops' objects of those diagrams, their
    adapters for the table glue and the CSV writer. ``--first`` and ``--rest``: the two
    stages of `blocksim cache --warm` (:func:`_first`, :func:`_rest`)."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.native.codegen import Unsupported, generate
    from blocksim.engine.diagram.reader import load
    d = directory()
    d.mkdir(parents=True, exist_ok=True)
    code = 0
    try:
        if argv[:1] == ["--first"]:
            return _first(argv[1:], d)
        if argv[:1] == ["--kernel"] and len(argv) == 2:
            return _kernel(None if argv[1] == "general" else argv[1], d)
        if argv[:1] == ["--rest"]:
            return _rest(argv[1:], d)
        if argv[:1] == ["--loops"]:
            models = []
            for f in argv[1:]:
                try:
                    models.append(compile_diagram(load(f)))
                    spec = specialisation(generate(models[-1]).C[0])
                    if spec is not None and not kernel_path(spec).exists():
                        build_kernel(d, spec)
                except Unsupported:
                    continue
                except Exception as exc:    # (the library build compiles it then, or runs
                    print(f"aot: {f}: its loop not built ({type(exc).__name__}: {exc})",
                          file=sys.stderr)  # stay on the general loop)
                    code = 1
            if models and _table_on():      # (the first runs of these diagrams' edits)
                try:
                    build_adapters(d, models)
                except Exception as exc:    # (those runs load the adapters through numba)
                    print(f"aot: the table glue's adapters not built ({type(exc).__name__}: "
                          f"{exc})", file=sys.stderr)
                    code = 1
            return code | _formatter(d)
        if not kernel_path().exists():
            try:
                build_kernel(d)
            except Exception as exc:    # (no library at all: every run loads through numba)
                print(f"aot: the loop's object not built ({type(exc).__name__}: {exc})",
                      file=sys.stderr)
                return 1
            _prune(d)
        it = iter(argv)
        models = []
        for f in it:
            try:
                if f == "--key":
                    build_glue_of_key(next(it), d)
                else:                   # (a library is never stale: its name holds both keys)
                    models.append(compile_diagram(load(f)))
                    build_glue(generate(models[-1]), d)
            except Unsupported:         # (it runs interpreted: nothing to build)
                continue
            except Exception as exc:    # (a structure that cannot be built loads through numba)
                print(f"aot: {f}: not built ({type(exc).__name__}: {exc})", file=sys.stderr)
                code = 1
        if models and _table_on():      # (the first runs of these diagrams' edits)
            try:
                build_table(d)
                build_adapters(d, models)
            except Exception as exc:    # (those runs load the table glue through numba)
                print(f"aot: the table glue not built ({type(exc).__name__}: {exc})",
                      file=sys.stderr)
                code = 1
        code |= _formatter(d)
    finally:                            # (a background build cleans up after itself)
        import shutil
        for var in ("BLOCKSIM_AOT_LOCK", "BLOCKSIM_AOT_TMP"):
            p = os.environ.get(var)
            if p:
                shutil.rmtree(p, ignore_errors=True) if os.path.isdir(p) else \
                    Path(p).unlink(missing_ok=True)
    return code


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))

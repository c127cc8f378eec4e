"""The loop's ahead-of-time object (numba; see engine/native/aot.py): what the loop's machine
code depends on besides the loop's own files, so this file is part of the loop's key
(``aot._SOURCES``) and engine/native/aot_build.py, which links glue and libraries with it, is
not (an edit there rebuilds no loop).

The loop (``run_kernel``) gets an entry point, ``bsk_entry(table_i, table_f)``, that rebuilds
its arguments from two flat tables (:func:`entry_source`); numba's own ahead-of-time code
generator compiles it (position-independent code for the host CPU), with the loop in numba's
calling convention as ``bsk_loop`` (what the rows of a study call); the runtime shim
(:data:`_SHIM`) gives the libraries the few runtime functions numba's code calls.
"""
from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sysconfig
from pathlib import Path

from blocksim.engine.native.aot import (_text, compiler, directory, kernel_key, kernel_path,
                                          parse_specialisation)


def specialized_source(cfg) -> str:
    """engine/run/loop.py's text with the structure record's numbers as constants: each
    ``C.cfg[0].<field>`` replaced by ``cfg``'s value of it (``abi.STRUCTURE_DTYPE``'s order),
    nothing else changed (the loop reads its configuration through these names only)."""
    import importlib.util
    import re
    from blocksim.engine.run.abi import STRUCTURE_DTYPE
    names = STRUCTURE_DTYPE.names
    if len(cfg) != len(names):
        raise ValueError(f"a configuration of {len(names)} numbers, got {len(cfg)}")
    path = importlib.util.find_spec("blocksim.engine.run.loop").origin
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    for name, v in zip(names, cfg):
        text = re.sub(r"\bC\.cfg\[0\]\." + name + r"\b", f"({int(v)})", text)
    if "C.cfg[0]." in text:
        raise ValueError("the loop reads a configuration field this does not know")
    return text


_SPECIALIZED: dict = {}


def specialized_loop(spec: str):
    """The loop module specialised to ``spec`` (:func:`specialized_source`), written next to
    the libraries (``loop_<spec>_<key>.py``: numba's cache and tracebacks need a file) and
    executed as a module of its own (made once per process)."""
    import sys
    import types
    mod = _SPECIALIZED.get(spec)
    if mod is not None:
        return mod
    text = specialized_source(parse_specialisation(spec))
    path = directory() / f"loop_{spec}_{kernel_key()}.py"
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        _write(path, text.encode())
    name = "blocksim.engine.run._loop_" + spec.replace(".", "_")
    mod = types.ModuleType(name)
    mod.__file__ = str(path)
    sys.modules[name] = mod
    exec(compile(text, str(path), "exec"), mod.__dict__)
    _SPECIALIZED[spec] = mod
    return mod


def entry_source() -> str:
    """The text of ``bsk_entry``: the tables read back into the loop's arguments."""
    from numba.core import types
    from blocksim.engine.run import loop
    lines = ["def bsk_entry(pi, pf):",
             "    I = _a_i8(pi, I_N)",
             "    F = _a_f8(pf, F_N)"]
    ptr_types = {}
    fn_types = {}
    counters = {"i": 0, "f": 0, "v": 0}

    def new_var():
        counters["v"] += 1
        return f"v{counters['v']}"

    def build(t):
        if isinstance(t, types.FunctionType):
            k = fn_types.setdefault(str(t), (len(fn_types), t))[0]
            v = new_var()
            lines.append(f"    {v} = _fn{k}(I[{counters['i']}])")
            counters["i"] += 1
            return v
        if isinstance(t, types.Array):
            k = ptr_types.setdefault(str(t), (len(ptr_types), t))[0]
            i = counters["i"]
            shape = ", ".join(f"I[{i + 1 + d}]" for d in range(t.ndim))
            v = new_var()
            lines.append(f"    {v} = _a{k}(I[{i}], {shape})")
            counters["i"] += 1 + t.ndim
            return v
        if isinstance(t, types.NamedTuple):
            parts = [build(e) for e in t.types]
            v = new_var()
            cls = t.instance_class
            key = f"_nt{len(names)}_{cls.__name__}"
            key = next((k for k, c in names.items() if c is cls), key)
            lines.append(f"    {v} = {key}({', '.join(parts)})")
            names[key] = cls
            return v
        if isinstance(t, types.BaseTuple):
            parts = [build(e) for e in t.types]
            v = new_var()
            lines.append(f"    {v} = ({', '.join(parts)},)")
            return v
        if t == types.float64:
            v = f"F[{counters['f']}]"
            counters["f"] += 1
            return v
        if t == types.int64:
            v = f"I[{counters['i']}]"
            counters["i"] += 1
            return v
        raise TypeError(f"aot: no table entry for {t}")

    names: dict = {}
    args = [build(a) for a in loop.RUN_SIG.args]
    lines.append(f"    run_kernel({', '.join(args)})")
    lines.append("    return 0")
    return "\n".join(lines) + "\n", names, ptr_types, fn_types, counters["i"], counters["f"]


def _array_of(aty):
    """An intrinsic ``(address, *shape) -> aty``: ``aty`` (a C-contiguous array type) over
    the memory at an address, with the given shape and no owner (no reference counting, as
    views.strip)."""
    from numba.core import types
    from numba.extending import intrinsic
    from numba.np.arrayobj import make_array, populate_array

    def typer(typingctx, addr, *shape):
        def codegen(context, builder, sig, args):
            intp = context.get_value_type(types.intp)
            itemsize = context.get_abi_sizeof(context.get_data_type(aty.dtype))
            data_t = context.get_data_type(aty.dtype).as_pointer()
            out = make_array(aty)(context, builder)
            dims = [context.cast(builder, v, ty, types.intp)
                    for v, ty in zip(args[1:], sig.args[1:])]
            strides = []
            acc = intp(itemsize)
            for d in reversed(dims):
                strides.insert(0, acc)
                acc = builder.mul(acc, d)
            populate_array(out, data=builder.inttoptr(args[0], data_t), shape=dims,
                           strides=strides, itemsize=intp(itemsize), meminfo=None)
            return out._getvalue()
        return aty(types.int64, *shape), codegen
    # (numba's intrinsics take a fixed number of arguments: one per dimension)
    if aty.ndim == 1:
        return intrinsic(lambda typingctx, addr, n0: typer(typingctx, addr, n0))
    if aty.ndim == 2:
        return intrinsic(lambda typingctx, addr, n0, n1: typer(typingctx, addr, n0, n1))
    return intrinsic(lambda typingctx, addr, n0, n1, n2: typer(typingctx, addr, n0, n1, n2))


def _intrinsics(ptr_types, fn_types):
    from numba.core import types
    from blocksim.engine.native.views import function_at
    ns = {}
    ns["_a_i8"] = _array_of(types.int64[::1])
    ns["_a_f8"] = _array_of(types.float64[::1])
    for _, (k, aty) in ptr_types.items():
        ns[f"_a{k}"] = _array_of(aty)
    for _, (k, fty) in fn_types.items():
        ns[f"_fn{k}"] = function_at(fty)
    return ns


def _aot_library(name: str):
    from numba.core.registry import cpu_target
    ctx = cpu_target.target_context.with_aot_codegen(name, cpu_name="host")
    return ctx, ctx.codegen().create_library(name)


def _flags():
    from numba.core.compiler import Flags
    flags = Flags()
    flags.no_compile = True
    flags.no_cpython_wrapper = True
    flags.no_cfunc_wrapper = True
    return flags


def _export(library, cres, symbol, exports):
    fn = cres.library.get_function(cres.fndesc.llvm_func_name)
    fn.name = symbol
    exports.append(symbol)


def _finish(library, exports) -> bytes:
    from llvmlite.binding import Linkage
    library.finalize()
    for fn in library.get_defined_functions():
        if fn.name not in exports:
            if fn.linkage in {Linkage.private, Linkage.internal}:
                fn.visibility = "default"
            else:
                fn.visibility = "hidden"
    return library.emit_native_object()


_SHIM = r"""
/* What numba's runtime gives its JIT code, for the ahead-of-time objects: the GIL and
   nextafter helpers, and the part of NRT (numba/core/runtime/nrt.cpp) that the inline
   reference counting of an array a block allocates calls: a MemInfo with its data in the
   same allocation, and its destruction at the last reference. */
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
typedef void (*dtor_t)(void *ptr, size_t size, void *info);
typedef struct { size_t refct; dtor_t dtor; void *dtor_info; void *data; size_t size;
                 void *external_allocator; } MemInfo;       /* NRT's layout */
void numba_gil_ensure(PyGILState_STATE *state) { *state = PyGILState_Ensure(); }
void numba_gil_release(PyGILState_STATE *state) { PyGILState_Release(*state); }
double numba_nextafter(double a, double b) { return nextafter(a, b); }
float numba_nextafterf(float a, float b) { return nextafterf(a, b); }
PyObject *numba_unpickle(const char *data, int n, const char *hashed) {
    (void)data; (void)n; (void)hashed;   /* an exception's details: the caller reruns the
                                            run through numba, which reports it */
    Py_INCREF(Py_None);
    return Py_None;
}
static void no_dtor(void *ptr, size_t size, void *info) { (void)ptr; (void)size; (void)info; }
void *NRT_MemInfo_alloc_aligned(size_t size, unsigned align) {
    if (align < 16) align = 16;
    char *base = (char *)malloc(sizeof(MemInfo) + size + align);
    if (!base) return NULL;
    MemInfo *mi = (MemInfo *)base;
    uintptr_t data = ((uintptr_t)(base + sizeof(MemInfo)) + align - 1) & ~(uintptr_t)(align - 1);
    mi->refct = 1; mi->dtor = no_dtor; mi->dtor_info = NULL; mi->data = (void *)data;
    mi->size = size; mi->external_allocator = NULL;
    return mi;
}
void *NRT_MemInfo_alloc_safe_aligned(size_t size, unsigned align) {
    return NRT_MemInfo_alloc_aligned(size, align);
}
void NRT_MemInfo_call_dtor(MemInfo *mi) {
    if (mi->dtor) mi->dtor(mi->data, mi->size, mi->dtor_info);
    free(mi);
}

/* The loop's tables from its arguments, what engine/native/aot.py's Library.run does in
   Python (numpy's .ctypes.data costs ~2.5 us an array, and the paper's run passes 84):
   called through ctypes.PyDLL (the GIL held). ``args``: the arguments after the glue's
   places, tuples flattened in order; ``leaves``: per leaf a tuple (kind, ndim, itemsize,
   format) with kind 0 an array (its data pointer then its shape into I; checked of that
   many dimensions, C-contiguous, of that item size and buffer format), 1 a float (into F),
   2 an integer (into I). Returns the next place in I, or -1 with a Python exception set
   (a TypeError naming the leaf). */
static int bsk_fill(PyObject *v, PyObject *leaves, Py_ssize_t *li, int64_t *I, double *F,
                    Py_ssize_t *ii, Py_ssize_t *fi) {
    if (PyTuple_Check(v)) {
        Py_ssize_t n = PyTuple_GET_SIZE(v);
        for (Py_ssize_t k = 0; k < n; k++)
            if (bsk_fill(PyTuple_GET_ITEM(v, k), leaves, li, I, F, ii, fi) < 0) return -1;
        return 0;
    }
    if (*li >= PyTuple_GET_SIZE(leaves)) {
        PyErr_SetString(PyExc_TypeError, "aot: more arguments than the loop's signature");
        return -1;
    }
    PyObject *leaf = PyTuple_GET_ITEM(leaves, *li);
    long kind = PyLong_AsLong(PyTuple_GET_ITEM(leaf, 0));
    (*li)++;
    if (kind == 1) {
        double d = PyFloat_AsDouble(v);
        if (d == -1.0 && PyErr_Occurred()) return -1;
        F[(*fi)++] = d;
        return 0;
    }
    if (kind == 2) {
        long long q = PyLong_AsLongLong(v);
        if (q == -1 && PyErr_Occurred()) return -1;
        I[(*ii)++] = (int64_t)q;
        return 0;
    }
    long ndim = PyLong_AsLong(PyTuple_GET_ITEM(leaf, 1));
    Py_ssize_t itemsize = PyLong_AsSsize_t(PyTuple_GET_ITEM(leaf, 2));
    const char *format = PyBytes_AsString(PyTuple_GET_ITEM(leaf, 3));
    if (format == NULL) return -1;
    Py_buffer b;
    if (PyObject_GetBuffer(v, &b, PyBUF_RECORDS_RO) < 0) return -1;
    int ok = b.ndim == ndim && b.itemsize == itemsize && b.format != NULL &&
             strcmp(b.format, format) == 0 && PyBuffer_IsContiguous(&b, 'C');
    if (ok) {
        I[(*ii)++] = (int64_t)(intptr_t)b.buf;
        for (int k = 0; k < b.ndim; k++) I[(*ii)++] = (int64_t)b.shape[k];
    }
    PyBuffer_Release(&b);
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "aot: argument %zd is not a C-order array of %ld "
                     "dimension(s) and format %s", *li, ndim, format);
        return -1;
    }
    return 0;
}

Py_ssize_t bsk_marshal(PyObject *args, PyObject *leaves, int64_t *I, double *F,
                       Py_ssize_t ii) {
    Py_ssize_t li = 0, fi = 0;
    if (bsk_fill(args, leaves, &li, I, F, &ii, &fi) < 0) return -1;
    if (li != PyTuple_GET_SIZE(leaves)) {
        PyErr_SetString(PyExc_TypeError, "aot: the loop's arguments do not match its signature");
        return -1;
    }
    return ii;
}
"""


# ---- building (numba) ---------------------------------------------------------------------
def _walk_types(t, out):
    from numba.core import types
    if isinstance(t, types.FunctionType):
        out.append(["fn"])
    elif isinstance(t, types.Array):
        out.append(["arr", _dtype_text(t.dtype), t.ndim])
    elif isinstance(t, types.BaseTuple):
        for e in t.types:
            _walk_types(e, out)
    elif t == types.float64:
        out.append(["f8"])
    elif t == types.int64:
        out.append(["i8"])
    else:
        raise TypeError(f"aot: no table entry for {t}")


def _dtype_text(dt) -> str:
    from numba.np.numpy_support import as_dtype
    return _text(as_dtype(dt))


def layout() -> list:
    from blocksim.engine.run import loop
    out: list = []
    for a in loop.RUN_SIG.args:
        _walk_types(a, out)
    return out


@contextlib.contextmanager
def _building(path: Path):
    """Held while this process builds ``path`` (an exclusive ``flock`` on its lock file in
    ``locks/``, which stays: a lock file removed could be another's): two builders that meet
    the same object (`blocksim cache --warm`'s stages, a run's background build) build it
    once, the second waiting, then finding it there."""
    try:
        import fcntl
        (path.parent / "locks").mkdir(exist_ok=True)
        fh = open(path.parent / "locks" / (path.name + ".lock"), "a")
    except (ImportError, OSError):
        yield
        return
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        fh.close()


def build_kernel(d: Path, spec: str | None = None) -> Path:
    """The loop's object file (the general loop, or the one specialised to ``spec``) and the
    runtime shim's, in ``d`` (returns the object's path), unless another process built it
    meanwhile."""
    obj = d / kernel_path(spec).name
    with _building(obj):
        if not obj.exists():
            return _build_kernel(d, spec)
        if not (d / f"shim_{kernel_key()}.o").exists():
            _build_shim(d)
        return obj


def _build_kernel(d: Path, spec: str | None = None) -> Path:
    from numba.core import types
    from numba.core.compiler import compile_extra
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.registry import cpu_target
    from blocksim.engine.run import loop
    src, names, ptr_types, fn_types, n_i, n_f = entry_source()
    ns = dict(names)
    ns.update(_intrinsics(ptr_types, fn_types))
    kernel = loop.run_kernel if spec is None else specialized_loop(spec).run_kernel
    ns.update(run_kernel=kernel, I_N=n_i, F_N=n_f)
    exec(compile(src, "<bsk_entry>", "exec"), ns)
    key = kernel_key()
    obj = d / kernel_path(spec).name
    with global_compiler_lock:
        ctx, library = _aot_library("bsk_kernel")
        exports: list = []
        cres = compile_extra(cpu_target.typing_context, ctx, ns["bsk_entry"],
                             (types.int64, types.int64), types.int64, _flags(), locals={},
                             library=library)
        _export(library, cres, "bsk_entry", exports)
        # the loop itself in numba's calling convention, what a first-class function value
        # calls (engine/run/batch.py's rows call it so): a wrapper that calls it, so that
        # the loop is not compiled a second time
        args = ", ".join(f"a{j}" for j in range(len(loop.RUN_SIG.args)))
        wns = {"_d": kernel}
        exec(f"def bsk_loop({args}):\n    _d({args})\n", wns)
        cres = compile_extra(cpu_target.typing_context, ctx, wns["bsk_loop"],
                             loop.RUN_SIG.args, loop.RUN_SIG.return_type, _flags(), locals={},
                             library=library)
        _export(library, cres, "bsk_loop", exports)
        _write(obj, _finish(library, exports))
    _build_shim(d)
    _write(d / f"layout_{key}.json", json.dumps({"layout": layout(), "n_i": n_i, "n_f": n_f}).encode())
    return obj


def _build_shim(d: Path) -> None:
    """The runtime shim's object (``shim_<key>.o``, :data:`_SHIM`)."""
    key = kernel_key()
    # (this process's own copy of the shim's text: `blocksim cache --warm` builds the loops
    # in two processes at once, and a compiler must not read a half-written file)
    c = d / f"shim.{os.getpid()}.c"
    c.write_text(_SHIM)
    cc = compiler()
    try:
        subprocess.run(cc + ["-c", "-fPIC", "-O2", "-I", sysconfig.get_paths()["include"],
                             str(c), "-o", str(d / f"shim_{key}.{os.getpid()}.o")],
                       check=True, capture_output=True)
        os.replace(d / f"shim_{key}.{os.getpid()}.o", d / f"shim_{key}.o")
    finally:
        c.unlink(missing_ok=True)



def _write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)

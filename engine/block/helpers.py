"""Helpers a block's compute functions may call, in either run.

Each is a plain Python function (what the interpreted engine calls) with a numba
implementation registered for the compiled engine (``numba.extending.overload``, the way numba
itself lets a library give one name two implementations; :func:`helper` does it for a
function of your own that several blocks share):

- ``bc(a, i)``: element ``i`` of ``a``, broadcasting a size-1 array;
- ``history_at(H, line, t_query, out)``: the delayed signal of history ``line`` at
  ``t_query`` written into ``out``; False (nothing written) before the history starts;
- ``history_span(H, line)``: ``(first, last)`` time the history holds, ``(inf, -inf)`` empty.

``H`` is the engine's: in the interpreted run a tuple of :class:`engine.run.history.History`
(the reference), in the compiled run its arrays (below). A block only passes it on.
"""
from __future__ import annotations

import numpy as np

# numba is imported when the compiled engine first compiles or loads through numba
# (:func:`register_numba`, called by engine/native/jit.py), not when a block module is
# imported: a warm run from ahead-of-time machine code (engine/native/aot.py), a validation
# or the interpreted run do not import it. Until then a helper is the plain function, and
# :func:`compiled` functions are too; registering makes them numba's.
_NUMBA = False
_PENDING_HELPERS: list = []
_PENDING_JIT: list = []


def register_numba() -> None:
    """Give numba the helpers: their overloads and the compiled functions (once)."""
    global _NUMBA
    if _NUMBA:
        return
    _NUMBA = True
    for fn in _PENDING_HELPERS:
        _overload(fn)
    _PENDING_HELPERS.clear()
    from numba import njit
    for g, name, fn, opts in _PENDING_JIT:
        g[name] = njit(cache=True, **opts)(fn)
    _PENDING_JIT.clear()
    from numba.extending import overload
    overload(history_is_piecewise)(lambda H, line: _history_is_piecewise_arrays)
    overload(history_at)(lambda H, line, tq, out: _history_at_arrays)
    overload(history_span)(lambda H, line: _history_span_arrays)


def _overload(fn, jit_options=None):
    import inspect
    from numba.extending import overload
    sig = inspect.signature(fn)
    # (numba wants the typing function's arguments by name, with the implementation's
    # defaults: they are given as the implementation's own, by name)
    defaults = {n: q.default for n, q in sig.parameters.items()
                if q.default is not inspect.Parameter.empty}
    params = ", ".join(f"{n}=_d[{n!r}]" if n in defaults else n for n in sig.parameters)
    ns = {"_impl": fn, "_d": defaults}
    exec(f"def _typing({params}):\n    return _impl\n", ns)
    overload(fn, jit_options=jit_options or {})(ns["_typing"])


def compiled(**opts):
    """``fn`` as a plain function until numba is registered, then (the module's global of the
    same name) ``njit(cache=True, **opts)(fn)``: for a function block code calls that must
    be numba's own when compiled (a numpy error model, say)::

        @compiled(error_model="numpy")
        def _divide(a, b): ...
    """
    def decorate(fn):
        if _NUMBA:
            from numba import njit
            return njit(cache=True, **opts)(fn)
        _PENDING_JIT.append((fn.__globals__, fn.__name__, fn, opts))
        return fn
    return decorate


# ---- the compiled engine's histories ------------------------------------------------------
def helper(fn):
    """Make ``fn`` a helper block code may call: the plain Python function in the Python run
    (pdb steps into it), and compiled by numba where a compiled block function calls it (an
    ``overload`` whose implementation is ``fn`` itself). Use it for code two blocks share::

        @helper
        def piece(v, hi, lo): ...
    """
    if _NUMBA:
        _overload(fn)
    else:
        _PENDING_HELPERS.append(fn)
    return fn


@helper
def bc(a, i):
    """Element ``i`` of ``a``, broadcasting a size-1 array (the interpreted ``fit``)."""
    return a[0] if a.size == 1 else a[i]


# Histories. ``H = (t0, t1, vals, meta, fmeta)``, one row per history line:
#   t0[l, k], t1[l, k]: start and end time of entry k (t1 unused for piecewise constant);
#   vals[l, k, node * size + j]: the entry's value(s) (1 node piecewise constant, 4 cubic);
#   meta[l] = (start, n, hint, size, piecewise_constant); fmeta[l] = (max_delay, ttol).
#   piecewise_constant: 0 no (cubic), 1 yes (exact), 2 yes, read as Xcos does
#   (``semantics: xcos``: linear from the run's last point before a jump, its t1, to it).
# The engine writes them; blocks only read through history_at (the same rules as
# engine.history.History.at, which is the reference).
@compiled()
def _hist_find(t0, meta, line, ts):
    start = meta[line, 0]
    n = meta[line, 1]
    k = meta[line, 2]
    if start <= k < n and t0[line, k] <= ts and (k + 1 == n or t0[line, k + 1] > ts):
        return k
    if start <= k + 1 < n and t0[line, k + 1] <= ts and (k + 2 == n or t0[line, k + 2] > ts):
        meta[line, 2] = k + 1
        return k + 1
    lo, hi = start, n       # bisect_right on t0[line, start:n]
    while lo < hi:
        mid = (lo + hi) // 2
        if ts < t0[line, mid]:
            hi = mid
        else:
            lo = mid + 1
    k = lo - 1
    meta[line, 2] = k if k > start else start
    return k


def history_at(H, line, tq, out):
    """Write the delayed signal at ``tq`` into ``out``; False before the history starts."""
    if type(H[0]) is np.ndarray:          # the loop's arrays (the plain-Python run)
        return _history_at_arrays(H, line, tq, out)
    v = H[line].at(tq)
    if v is None:
        return False
    out[:] = v
    return True


def history_span(H, line):
    """``(first, last)`` time the history of ``line`` holds, ``(inf, -inf)`` when empty."""
    if type(H[0]) is np.ndarray:
        return _history_span_arrays(H, line)
    h = H[line]
    first, last = h.t_start, h.t_end
    return (np.inf, -np.inf) if first is None else (first, last)


def history_is_piecewise(H, line):
    """Whether history ``line`` is piecewise constant (its source is constant or discrete)."""
    if type(H[0]) is np.ndarray:
        return _history_is_piecewise_arrays(H, line)
    return bool(H[line].pc)


def _history_is_piecewise_arrays(H, line):
    return H[3][line, 4] != 0


def _history_at_arrays(H, line, tq, out):
    """Write the delayed signal at ``tq`` into ``out``; False (nothing written) before the
    history starts."""
    t0, t1, vals, meta, fmeta = H
    start = meta[line, 0]
    n = meta[line, 1]
    size = meta[line, 3]
    ttol = fmeta[line, 1]
    ts = tq + max(ttol, 4.5e-16 * abs(tq))
    if n <= start or ts < t0[line, start]:
        return False
    k = _hist_find(t0, meta, line, ts)
    if meta[line, 4] == 2 and k + 1 < n:
        # semantics: xcos: Xcos's TIME_DELAY interpolates linearly between its buffer's
        # points, the last one before a jump (t1 of the entry after it) and the jump
        a = t1[line, k + 1]
        b = t0[line, k + 1]
        if a > -np.inf and a >= t0[line, k] and tq > a and b > a:
            for j in range(size):
                out[j] = ((b - tq) * vals[line, k, j] + (tq - a) * vals[line, k + 1, j]) / (b - a)
            return True
    if meta[line, 4] != 0:
        for j in range(size):
            out[j] = vals[line, k, j]
        return True
    a = t0[line, k]
    b = t1[line, k]
    h = b - a
    s = (tq - a) / h if h > 0 else 1.0
    if s < 0.0:
        s = 0.0
    if s >= 1.0:
        for j in range(size):
            out[j] = vals[line, k, 3 * size + j]
        return True
    l0 = -4.5 * (s - 1 / 3) * (s - 2 / 3) * (s - 1)
    l1 = 13.5 * s * (s - 2 / 3) * (s - 1)
    l2 = -13.5 * s * (s - 1 / 3) * (s - 1)
    l3 = 4.5 * s * (s - 1 / 3) * (s - 2 / 3)
    for j in range(size):
        out[j] = (l0 * vals[line, k, j] + l1 * vals[line, k, size + j]
                  + l2 * vals[line, k, 2 * size + j] + l3 * vals[line, k, 3 * size + j])
    return True


def _history_span_arrays(H, line):
    """(first, last) time the history of ``line`` holds, or (inf, -inf) when empty."""
    t0, t1, vals, meta, fmeta = H
    start = meta[line, 0]
    n = meta[line, 1]
    if n <= start:
        return np.inf, -np.inf
    last = t0[line, n - 1] if meta[line, 4] != 0 else t1[line, n - 1]
    return t0[line, start], last


# ---- generated source (expression blocks) ---------------------------------------------------
_SOURCES: dict[str, dict] = {}


class _NumpyMath:
    """``math`` for generated source run as Python: numpy's functions, which give nan or inf
    out of their domain as numba's ``math`` does compiled (Python's ``math`` raises)."""

    sin, cos, tan = np.sin, np.cos, np.tan
    asin, acos, atan, atan2 = np.arcsin, np.arccos, np.arctan, np.arctan2
    sinh, cosh, tanh = np.sinh, np.cosh, np.tanh
    exp, log, log10, sqrt, hypot = np.exp, np.log, np.log10, np.sqrt, np.hypot
    floor, ceil, copysign, isfinite, isnan = np.floor, np.ceil, np.copysign, np.isfinite, np.isnan
    pi, e, inf, nan = np.pi, np.e, np.inf, np.nan


_NUMPY_MATH = _NumpyMath()


def _no_jit(*args, **kwargs):
    """``njit`` in generated source run as Python: ``@njit`` and ``@njit(...)`` leave the
    function as it is."""
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda f: f


def source_namespace(source: str) -> dict:
    """The functions a block's generated source defines, as plain Python (made once per
    text). The source comes from blocksim's own translator (engine.diagram.expr), never from
    a diagram file as code."""
    ns = _SOURCES.get(source)
    if ns is None:
        ns = {"np": np, "math": _NUMPY_MATH, "bc": bc, "history_at": history_at,
              "history_span": history_span,
              "history_is_piecewise": history_is_piecewise, "njit": _no_jit}
        exec(compile(source, "<blocksim generated source>", "exec"), ns)
        for name, f in list(ns.items()):
            # the translator's helpers (_xk_*) have numpy's semantics compiled
            # (error_model="numpy": 1/0 is inf): as Python they compute on numpy floats
            if name.startswith("_xk_") and callable(f):
                ns[name] = (lambda f: lambda *a: f(*[np.float64(v) for v in a]))(f)
        _SOURCES[source] = ns
    return ns


def resolved(functions):
    """``functions`` (an :class:`engine.block.api.Functions`) with names of generated
    functions replaced by the functions themselves."""
    import dataclasses
    if not functions.source:
        return functions
    ns = source_namespace(functions.source)
    return dataclasses.replace(functions, **{
        f.name: ns[getattr(functions, f.name)] for f in dataclasses.fields(functions)
        if isinstance(getattr(functions, f.name), str) and f.name != "source"})

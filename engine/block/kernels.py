"""The kernel protocol: how a block takes part in the compiled engine (``--engine compiled``).

The interpreted engine calls a block's Python methods (:mod:`engine.block`). The compiled
engine (:mod:`engine.codegen`) fuses a whole diagram into one numba function; for that, each
block type also provides *kernels*: module-level functions in numba's nopython subset that
compute the same things on flat float64 arrays and write their results in place.

A block opts in by overriding :meth:`engine.block.Block.kernel`, which is called after the
compile step has resolved every port size and returns a :class:`Kernel` (or ``None``: the
diagram then runs interpreted, with a one-line notice naming the block). The signatures, with
``u`` a tuple of 1-D arrays (one per input port, in declaration order; ``()`` without inputs),
``y`` a tuple of 1-D arrays (one per output port: views into the signal vector), ``x`` and
``z`` the block's continuous and discrete state (views, possibly empty) and ``p`` the block's
flat parameter array (below):

``outputs(t, x, z, u, p, y)``
    write every output port, element by element (``for i in range(y[0].size): y[0][i] =
    ...``; a slice assignment ``y[0][:] = v`` works too but costs seconds of compile time,
    numba builds its broadcasting error messages). A block with ``history_inputs`` gets two more
    arguments, ``H`` (the engine's histories) and ``lines`` (a tuple of ints, one history per
    declared history input), and reads the past with :func:`history_at`.
``derivatives(t, x, z, u, p, dx)``
    write dx/dt into ``dx`` (same size as ``x``). With ``derivatives_use_outputs=True`` the
    signature is ``derivatives(t, x, z, u, p, y, dx)``: ``y`` holds the block's outputs
    computed from the same ``t, x, u`` (a motor's acceleration is its output and its
    state's derivative: computed once).
``state_outputs(t, x, z, p, y)`` (optional)
    write only the outputs declared with ``depends_on=()``. A block in a loop that its
    state breaks (a motor driving the friction that acts on it) is called twice per pass:
    once for its state outputs, once for the rest when its inputs are known; the first call
    uses this part, so the outputs that need the inputs are computed once.
``update(t, x, z, u, p, fired)``
    at an activation, change ``x`` and ``z`` in place (read everything you need before you
    write). ``fired`` is a tuple of booleans, one per event input (``()`` when inherited).
``zero_crossings(t, x, z, u, p, g)``
    write the block's surfaces into ``g``.
``select_modes(t, x, z, u, p, crossed, fresh)``
    choose the modes (in ``z``, in place). ``fresh`` is True at the start and after events
    (the interpreted ``crossed=None``); otherwise ``crossed`` is an int64 array (+1 rising,
    -1 falling, 0 none) per surface.

A kernel function calls only numpy/math functions numba supports, other module-level
``@njit`` functions (such as the helpers below), and module constants. Kernels are imported
by the generated module by ``module.name``, so they must be importable at module level.

Parameters. ``p`` is a float64 array built once per run by :meth:`Block.kernel_params`:
by default the block's *runtime* parameters (``float``, ``vector``, ``matrix``) flattened in
declaration order (a float is one entry, a vector its entries, a matrix its entries row by
row). A block overrides it to fit vectors to port sizes or to append structural numbers it
needs (a choice as its index, a size). Because parameters are data, a sweep or ``--set``
reuses the compiled code: only the structure (block types, links, sizes, call order, solver
method) is compiled.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit


@dataclass(frozen=True)
class Kernel:
    """A block's compiled kernels (any of them may be None: the block has no such part)."""

    outputs: Callable | None = None
    derivatives: Callable | None = None
    update: Callable | None = None
    zero_crossings: Callable | None = None
    select_modes: Callable | None = None
    #: the outputs with ``depends_on=()`` alone, ``(t, x, z, p, y)`` (see above)
    state_outputs: Callable | None = None
    #: ``derivatives`` takes the block's outputs: ``(t, x, z, u, p, y, dx)``
    derivatives_use_outputs: bool = False
    #: generated source defining the functions (for blocks whose code depends on their
    #: parameters, such as expressions): then the fields above hold the *names* (str) of
    #: functions defined in ``source``, which is compiled into the diagram's module
    source: str = ""
    #: the flat parameter array; None: ``Block.kernel_params`` builds it
    params: np.ndarray | None = None


def flatten_params(block) -> np.ndarray:
    """The default ``p`` of a block: its runtime parameters flattened in declaration order."""
    out = []
    for q in type(block).parameters:
        if q.runtime:
            out.append(np.asarray(getattr(block.params, q.name), dtype=float).reshape(-1))
    return np.concatenate(out) if out else np.zeros(0)


# ---- helpers for kernel authors -----------------------------------------------------------
@njit(cache=True, inline="always")
def bc(a, i):
    """Element ``i`` of ``a``, broadcasting a size-1 array (the interpreted ``fit``)."""
    return a[0] if a.size == 1 else a[i]


# Histories. ``H = (t0, t1, vals, meta, fmeta)``, one row per history line:
#   t0[l, k], t1[l, k]: start and end time of entry k (t1 unused for piecewise constant);
#   vals[l, k, node * size + j]: the entry's value(s) (1 node piecewise constant, 4 cubic);
#   meta[l] = (start, n, hint, size, piecewise_constant); fmeta[l] = (max_delay, ttol).
# The engine writes them; blocks only read through history_at (the same rules as
# engine.history.History.at, which is the reference).
@njit(cache=True)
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


@njit(cache=True)
def history_at(H, line, tq, out):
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
    if meta[line, 4] == 1:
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


@njit(cache=True)
def history_span(H, line):
    """(first, last) time the history of ``line`` holds, or (inf, -inf) when empty."""
    t0, t1, vals, meta, fmeta = H
    start = meta[line, 0]
    n = meta[line, 1]
    if n <= start:
        return np.inf, -np.inf
    last = t0[line, n - 1] if meta[line, 4] == 1 else t1[line, n - 1]
    return t0[line, start], last


_JITTED: dict = {}


def jitted(fn):
    """``fn`` compiled by numba (one dispatcher per function in a process; machine code
    cached on disk next to the function's module, or in numba's user cache when that is not
    writable), or ``fn`` itself when it already is a dispatcher."""
    if hasattr(fn, "py_func"):
        return fn
    d = _JITTED.get(fn)
    if d is None:
        d = _JITTED[fn] = njit(cache=True)(fn)
    return d

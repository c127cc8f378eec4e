"""Test a block on its own, without a simulator (for block authors).

    from blocksim.engine.testing import instantiate, call_outputs
    blk, p = instantiate(Gain, {"u": 2, "y": 2}, gain=3)
    (y,) = call_outputs(blk, p, [1.0, 2.0])                  # the Python run
    (y,) = call_outputs(blk, p, [1.0, 2.0], compiled=True)   # the same function, numba

``instantiate`` converts and checks parameter values as a diagram would (defaults filled in),
builds the block, and sets the port sizes the compile step would have resolved: the fixed
sizes the block declares, and those given in ``sizes`` for inherited ports. The ``call_*``
helpers build ``u``, ``y`` and ``p`` as the engines do (named tuples; ``p`` from
:meth:`Block.derived` too), call the block's one compute function, and return what it wrote.
With ``compiled=True`` the function is compiled by numba with bounds checking, as the
compiled engine compiles a plugin's: a block that runs compiled here runs compiled in a
diagram.
"""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, convert_param, make_params
from blocksim.engine.block.helpers import resolved
from blocksim.engine.block.records import layout, python_record, record


def instantiate(cls: type[Block], sizes: dict[str, int] | None = None, /,
                context: dict | None = None, **values):
    vals = {}
    for q in cls.parameters:
        v = convert_param(q, values.get(q.name, q.default))
        err = q.check_value(v)
        if err:
            raise ValueError(f"parameter '{q.name}' {err}")
        vals[q.name] = v
    unknown = set(values) - set(vals)
    if unknown:
        raise TypeError(f"unknown parameters for {cls.type_name}: {sorted(unknown)}")
    p = make_params(cls, vals)
    blk = cls("b", p, context=context or {})
    # ports declared with a fixed size get it; ``sizes`` gives (or overrides) the others
    declared = {port.name: port.size for port in blk.inputs + blk.outputs_
                if isinstance(port.size, int)}
    blk.sizes = {**declared, **dict(sizes or {})}
    return blk, p


_JIT: dict = {}


def function(blk, name: str, compiled: bool = False):
    """The block's compute function ``name`` (None if it has none), as Python or compiled
    (numba, bounds checked; memoised per function)."""
    fns = blk.functions()
    if not compiled:
        return getattr(resolved(fns), name)
    fn = getattr(fns, name)
    if fn is None:
        return None
    key = (fns.source, fn) if fns.source else fn
    j = _JIT.get(key)
    if j is None:
        from numba import njit
        from blocksim.engine.block.helpers import register_numba
        register_numba()
        if fns.source:      # generated source: compiled as the compiled engine does
            import math
            from blocksim.engine.block.helpers import bc, history_at, history_span
            ns = {"np": np, "math": math, "njit": njit, "bc": bc, "history_at": history_at,
                  "history_span": history_span}
            exec(compile(fns.source, "<blocksim generated source>", "exec"), ns)
            fn = ns[fn]
        else:               # (a user's plain helpers compiled too, as in a diagram)
            from blocksim.engine.native.jit import prepare
            prepare(fn, True)
        j = _JIT[key] = njit(boundscheck=True)(fn)
    return j


def numbers(blk):
    """``p`` as the block's compute functions receive it."""
    fields, P = layout(blk)
    return python_record(fields, P)


def inputs(blk, *u):
    vals = [np.atleast_1d(np.array(v, dtype=float)).reshape(-1) for v in u]
    names = [i.name for i in blk.inputs][:len(vals)]
    return record(names)(*vals)


def _outputs_tuple(blk, fill=0.0):
    return record(o.name for o in blk.outputs_)(
        *[np.full(blk.sizes.get(o.name, 1), fill) for o in blk.outputs_])


def _state(v):
    return np.zeros(0) if v is None else np.atleast_1d(np.array(v, dtype=float))


def call_outputs(blk, p=None, *u, t=0.0, x=None, z=None, H=None, lines=None,
                 compiled=False, fired=None):
    """The outputs (a tuple of arrays, one per port) at ``(t, x, z, u)``; ``fired``: the
    event inputs that fired, for a block whose outputs take them (default: none)."""
    y = _outputs_tuple(blk)
    fn = function(blk, "outputs", compiled)
    if fn is not None:
        args = (float(t), _state(x), _state(z), inputs(blk, *u), numbers(blk), y)
        args += (H, lines) if blk.history_inputs else ()
        if blk.outputs_take_fired:
            args += (tuple(bool(f) for f in (fired or (False,) * len(blk.event_inputs))),)
        fn(*args)
    return tuple(y)


def call_state_outputs(blk, p=None, t=0.0, x=None, z=None, compiled=False):
    """What ``state_outputs`` writes: the outputs, NaN where it must not write (the ports
    that depend on an input)."""
    y = _outputs_tuple(blk, np.nan)
    function(blk, "state_outputs", compiled)(float(t), _state(x), _state(z), numbers(blk), y)
    return tuple(y)


def call_derivatives(blk, p, x, *u, t=0.0, z=None, compiled=False):
    """dx/dt at ``(t, x, z, u)`` (the outputs first, for ``derivatives_use_outputs``)."""
    x = _state(x)
    dx = np.zeros(x.size)
    fn = function(blk, "derivatives", compiled)
    uu = inputs(blk, *u)
    if blk.functions().derivatives_use_outputs:
        y = call_outputs(blk, p, *u, t=t, x=x, z=z, compiled=compiled)
        fn(float(t), x, _state(z), uu, numbers(blk), record(o.name for o in blk.outputs_)(*y),
           dx)
    else:
        fn(float(t), x, _state(z), uu, numbers(blk), dx)
    return dx


def call_update(blk, p, x, z, *u, t=0.0, fired=(), compiled=False):
    """The new ``(x, z)`` after an activation (copies of the given states, changed)."""
    x, z = _state(x), _state(z)
    function(blk, "update", compiled)(float(t), x, z, inputs(blk, *u), numbers(blk),
                                      tuple(bool(f) for f in fired))
    return x, z


def call_zero_crossings(blk, p, x, z, *u, t=0.0, compiled=False):
    g = np.zeros(blk.n_zero_crossings)
    function(blk, "zero_crossings", compiled)(float(t), _state(x), _state(z),
                                              inputs(blk, *u), numbers(blk), g)
    return g


def call_select_modes(blk, p, x, z, *u, t=0.0, crossed=None, compiled=False):
    """The modes chosen (a copy of ``z``, changed); ``crossed=None``: fresh (at the start)."""
    z = _state(z)
    n = blk.n_zero_crossings
    c = np.zeros(n, dtype=np.int64) if crossed is None else np.asarray(crossed, np.int64)
    function(blk, "select_modes", compiled)(float(t), _state(x), z, inputs(blk, *u),
                                            numbers(blk), c, crossed is None)
    return z


def history_arrays(hists):
    """The loop's history arrays (engine/block/helpers.py) holding the entries of these
    :class:`engine.run.history.History` objects: the ``H`` to pass to a delay block's
    ``outputs`` with ``compiled=True`` (as Python, the History objects themselves do)."""
    L = len(hists)
    K = max([len(h.t0) for h in hists] + [1])
    W = max((1 if h.pc else 4) * h.size for h in hists)
    t0, t1 = np.zeros((L, K)), np.zeros((L, K))
    vals = np.zeros((L, K, W))
    meta = np.zeros((L, 5), dtype=np.int64)
    fmeta = np.zeros((L, 2))
    for i, h in enumerate(hists):
        n = len(h.t0)
        nodes = 1 if h.pc else 4
        t0[i, :n] = h.t0
        if not h.pc:
            t1[i, :n] = h.t1
        vals[i, :n, :nodes * h.size] = h.vals[:n].reshape(n, nodes * h.size)
        meta[i] = (h.start, n, h._hint, h.size, 1 if h.pc else 0)
        fmeta[i] = (np.inf if h.max_delay is None else h.max_delay, h.ttol)
    return (t0, t1, vals, meta, fmeta)

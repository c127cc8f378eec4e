"""Helpers for testing a block on its own, without a simulator (for block authors).

    from blocksim.engine.testing import instantiate, call_outputs
    blk, p = instantiate(Gain, {"u": 2, "y": 2}, gain=3)
    (y,) = call_outputs(blk, p, [1.0, 2.0])

``instantiate`` converts and checks parameter values as a diagram would (defaults filled in),
builds the block, and sets the port sizes the compile step would have resolved: the fixed
sizes the block declares, and those given in ``sizes`` for inherited ports.
"""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, convert_param, make_params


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


def _u(u):
    return tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in u)


def call_outputs(blk, p, *u, t=0.0, x=None, z=None):
    x = np.zeros(0) if x is None else np.asarray(x, dtype=float)
    z = np.zeros(0) if z is None else np.asarray(z, dtype=float)
    return blk.outputs(t, x, z, _u(u), p)


def call_derivatives(blk, p, x, *u, t=0.0, z=None):
    z = np.zeros(0) if z is None else np.asarray(z, dtype=float)
    return blk.derivatives(t, np.asarray(x, dtype=float), z, _u(u), p)


# ---- the compiled kernels (engine/kernels.py) -------------------------------------------
_JIT: dict = {}


def jit_kernel(fn):
    """A kernel function compiled with numba (memoised), or ``fn`` itself if it already is."""
    if hasattr(fn, "py_func"):
        return fn
    j = _JIT.get(fn)
    if j is None:
        from numba import njit
        j = _JIT[fn] = njit(fn)
    return j


def kernel_of(blk):
    """``(kernel, p)``: the block's Kernel (with its string-named functions resolved from its
    generated source) and its flat parameter array."""
    k = blk.kernel()
    if k is None:
        raise AssertionError(f"{blk.type_name} has no kernel")
    p = k.params if k.params is not None else blk.kernel_params(blk.params)
    if k.source:
        import math as _math
        from numba import njit
        from blocksim.engine.block import kernels as _kernels
        ns = {"np": np, "math": _math, "njit": njit, "bc": _kernels.bc,
              "history_at": _kernels.history_at}
        exec(compile(k.source, f"<kernel {blk.type_name}>", "exec"), ns)
        import dataclasses
        k = dataclasses.replace(k, **{f: ns[getattr(k, f)] for f in
                                      ("outputs", "derivatives", "update", "zero_crossings",
                                       "select_modes") if isinstance(getattr(k, f), str)})
    return k, np.ascontiguousarray(p, dtype=float)


def kernel_outputs(blk, *u, t=0.0, x=None, z=None, H=None, lines=None):
    """Call the block's compiled ``outputs`` kernel like :func:`call_outputs` would call the
    Python one; returns the list of output arrays."""
    k, p = kernel_of(blk)
    x = np.zeros(0) if x is None else np.array(x, dtype=float)
    z = np.zeros(0) if z is None else np.array(z, dtype=float)
    y = tuple(np.zeros(blk.sizes[o.name]) for o in blk.outputs_)
    fn = jit_kernel(k.outputs)
    if blk.history_inputs:
        fn(float(t), x, z, _u(u), p, y, H, lines)
    else:
        fn(float(t), x, z, _u(u), p, y)
    return list(y)


def kernel_derivatives(blk, x, *u, t=0.0, z=None):
    k, p = kernel_of(blk)
    x = np.array(x, dtype=float)
    z = np.zeros(0) if z is None else np.array(z, dtype=float)
    dx = np.zeros(x.size)
    if k.derivatives_use_outputs:       # the engine computes the outputs first
        y = tuple(kernel_outputs(blk, *u, t=t, x=x, z=z))
        jit_kernel(k.derivatives)(float(t), x, z, _u(u), p, y, dx)
    else:
        jit_kernel(k.derivatives)(float(t), x, z, _u(u), p, dx)
    return dx


def kernel_state_outputs(blk, t=0.0, x=None, z=None):
    """The compiled ``state_outputs``: the output arrays, NaN where it must not write (the
    ports that depend on an input)."""
    k, p = kernel_of(blk)
    x = np.zeros(0) if x is None else np.array(x, dtype=float)
    z = np.zeros(0) if z is None else np.array(z, dtype=float)
    y = tuple(np.full(blk.sizes[o.name], np.nan) for o in blk.outputs_)
    jit_kernel(k.state_outputs)(float(t), x, z, p, y)
    return list(y)


def kernel_update(blk, x, z, *u, t=0.0, fired=()):
    """The compiled ``update``: returns the new ``(x, z)`` (copies of the inputs, changed)."""
    k, p = kernel_of(blk)
    x = np.array(x, dtype=float)
    z = np.array(z, dtype=float)
    jit_kernel(k.update)(float(t), x, z, _u(u), p, tuple(bool(f) for f in fired))
    return x, z

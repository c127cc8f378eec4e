"""Helpers for testing a block on its own, without a simulator (for block authors).

    from engine.testing import instantiate, call_outputs
    blk, p = instantiate(Gain, {"u": 2, "y": 2}, gain=3)
    (y,) = call_outputs(blk, p, [1.0, 2.0])

``instantiate`` converts and checks parameter values as a diagram would (defaults filled in),
builds the block, and sets the port sizes the compile step would have resolved: the fixed
sizes the block declares, and those given in ``sizes`` for inherited ports.
"""
from __future__ import annotations

import numpy as np

from .block import Block, convert_param, make_params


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

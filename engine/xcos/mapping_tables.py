"""Xcos's lookup tables and random sources mapped to blocksim's ``blocks/tables.py`` and
``blocks/random.py`` (registered into :data:`mapping.MAPPERS`; docs/xcos.md's table)."""
from __future__ import annotations

import numpy as np

from blocksim.engine.xcos.mapping import Mapped, Unmapped, _plain, rule
from blocksim.engine.xcos.mapping_events import _inner_params


def _vec(v):
    return v if isinstance(v, list) else [v]


@rule("CURV_f", blocksim="time_table",
      how="x, y: the curve Xcos keeps in its model (its dialog is a drawing)")
def _curv_f(b, P):
    n = b.ints("integerParameters")
    r = b.real("realParameters")
    if n.size < 1 or r.size < 2 * int(n[0]):
        raise Unmapped("its model does not hold the curve's points")
    k = int(n[0])
    return Mapped("time_table", {"x": _plain(r[:k].tolist()) if k > 1 else [_plain(r[0])],
                                 "y": _plain(r[k:2 * k].tolist()) if k > 1 else
                                 [_plain(r[k])]}, [], ["y"])


@rule("LOOKUP_f", blocksim="lookup",
      how="x, y: the table Xcos keeps in its model (its dialog is a drawing); an ulp's "
          "difference in rounding (docs/blocks.md, lookup)")
def _lookup_f(b, P):
    r = b.real("realParameters")
    if r.size < 2 or r.size % 2:
        raise Unmapped("its model does not hold the table's points")
    k = r.size // 2
    return Mapped("lookup", {"x": [_plain(v) for v in r[:k]], "y": [_plain(v) for v in r[k:]]},
                  ["u"], ["y"])


@rule("INTRPLBLK_f", blocksim="lookup", how="x, y")
def _intrplblk(b, P):
    r = b.real("realParameters")
    k = r.size // 2
    x, y = P.value(0, r[:k]), P.value(1, r[k:])
    return Mapped("lookup", {"x": _vec(x), "y": _vec(y)}, ["u"], ["y"])


def _curve(c, Q) -> dict:
    method = Q.flag(0, 1)
    if method not in (0, 1):
        raise Unmapped(f"interpolation method {method} (a spline) is not mapped; 0 (steps) "
                       "and 1 (linear) are")
    ip = c.ints("integerParameters")
    r = c.real("realParameters")
    n = int(ip[0]) if ip.size else 0
    periodic = Q.text(3, "n").strip().strip("'\"").lower() == "y"
    try:
        x, y = _vec(Q.value(1)), _vec(Q.value(2))
    except Unmapped:
        if n < 1 or r.size < 2 * n:
            raise
        x, y = [_plain(v) for v in r[:n]], [_plain(v) for v in r[n:2 * n]]
    return {"x": x, "y": y, "order": method, "periodic": periodic}


@rule("CURVE_c", blocksim="curve", how="method 0 (steps) or 1 (linear), x, y, periodic")
def _curve_c(b, P):
    return Mapped("curve", _curve(b, P), [], ["y"], [], ["node"])


@rule("Sigbuilder", blocksim="curve",
      how="its inner CURVE_c's method 0 (steps) or 1 (linear), x, y, periodic")
def _sigbuilder(b, P):
    c, Q = _inner_params(b, "CURVE_c", P)
    m = Mapped("curve", _curve(c, Q), [], ["y"], [], ["node"])
    P.notes.extend(Q.notes)
    return m


@rule("RAND_m", blocksim="random",
      how="flag (0 uniform, 1 normal), A, B, seed: Xcos's generator and sequence; datatype 1")
def _rand_m(b, P):
    if P.flag(0, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")
    return _rand(b, P, 1)


@rule("RAND_f", blocksim="random", how="flag (0 uniform, 1 normal), A, B, seed")
def _rand_f(b, P):
    return _rand(b, P, 0)


def _rand(b, P, k0):
    flag = P.flag(k0, 0)
    if flag not in (0, 1):
        raise Unmapped("flag must be 0 (uniform) or 1 (normal)")
    r = b.real("realParameters")
    z = b.real("dState")
    n = r.size // 2
    if k0 == 0 and 1 < z.size <= r.size:   # RAND_f: dstate = [seed; 0*a(:)] (rpar may be longer)
        n = z.size - 1
    a = P.value(k0 + 1, r[:n])
    bb = P.value(k0 + 2, r[n:2 * n])
    seed = P.value(k0 + 3, z[:1] if z.size else [0])
    seed = _vec(seed)[0]
    if not float(seed).is_integer():
        raise Unmapped(f"seed {seed!r} must be an integer")
    if isinstance(a, list) and a and isinstance(a[0], list):
        a = [v for col in np.asarray(a, dtype=float).T.tolist() for v in col]  # column-major
    if isinstance(bb, list) and bb and isinstance(bb[0], list):
        bb = [v for col in np.asarray(bb, dtype=float).T.tolist() for v in col]
    return Mapped("random", {"distribution": "normal" if flag else "uniform", "A": a,
                             "B": bb, "seed": int(seed)}, [], ["y"], ["in"])

"""Xcos's Integer palette mapped to blocksim's ``blocks/logic.py``: CONVERT, the integer
datatypes of SUMMATION and CONST_m, INTMUL, BITSET/BITCLEAR, EXTRACTBITS, SHIFT, LOGIC and
the flip-flops (registered into :data:`mapping.MAPPERS`; docs/xcos.md's table)."""
from __future__ import annotations

import math
import re

import numpy as np

import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.mapping import MAPPERS, Mapped, Params, Rule, Unmapped, _plain, rule

#: Xcos's datatype numbers -> blocksim's type names (blocks/logic.py)
XCOS_TYPES = {1: "double", 2: "double", 3: "int32", 4: "int16", 5: "int8", 6: "uint32",
              7: "uint16", 8: "uint8"}
_BITS = {"int8": (8, True), "int16": (16, True), "int32": (32, True), "uint8": (8, False),
         "uint16": (16, False), "uint32": (32, False)}
_OVERFLOW = {0: "wrap", 1: "saturate", 2: "error"}


def _xtype(P: Params, i: int, default: int = 1, ints_only: bool = False) -> str:
    k = P.flag(i, default)
    name = XCOS_TYPES.get(k)
    if name is None or (ints_only and name == "double"):
        raise Unmapped(f"datatype {k} is not one of "
                       + ("3..8" if ints_only else "1, 3..8 (2, complex, is not mapped)"))
    if k == 2:
        raise Unmapped("the complex datatype (2) is not mapped")
    return name


def _overflow(P: Params, i: int) -> str:
    k = P.flag(i, 0)
    if k not in _OVERFLOW:
        raise Unmapped(f"overflow rule {k} is not 0, 1 or 2")
    return _OVERFLOW[k]


@rule("CONVERT", blocksim="int_convert",
      how="input_type, output_type (1 double, 3 int32, 4 int16, 5 int8, 6 uint32, 7 uint16, 8 uint8), "
          "overflow (0 wrap as Xcos's C code, 1 saturate, 2 error: the run stops)")
def _convert(b, P):
    return Mapped("int_convert", {"input_type": _xtype(P, 0), "output_type": _xtype(P, 1),
                                  "overflow": _overflow(P, 2)}, ["u"], ["y"])


_INT_CALL = re.compile(r"^\s*(u?int(?:8|16|32))\s*\((.*)\)\s*$", re.S)


def int_value(text: str, rename: dict):
    """``int8(215)`` and the like as Scilab computes them: truncated toward zero, then
    wrapped into the type's range (-41); (value, type name), or None for other text."""
    m = _INT_CALL.match(text or "")
    if not m:
        return None
    try:
        v = scilab.to_value(m.group(2), rename)
    except scilab.ScilabSyntaxError as exc:
        raise Unmapped(f"{text!r}: {exc}") from None
    if isinstance(v, str):
        raise Unmapped(f"{text!r}: an integer constant of a context expression is not mapped")
    bits, signed = _BITS[m.group(1)]
    a = np.trunc(np.asarray(v, dtype=float))
    r = np.mod(a, 2.0 ** bits)
    if signed:
        r = np.where(r >= 2.0 ** (bits - 1), r - 2.0 ** bits, r)
    return _plain(r.flatten(order="F")), m.group(1)


_const = MAPPERS["CONST_m"]


def _const_m(b, P):
    iv = int_value(P.text(0, ""), P.rename)
    if iv is None:
        return _const.fn(b, P)
    return Mapped("constant", {"value": iv[0]}, [], ["y"])


rule("CONST_m", "CONST", "CONST_f", blocksim=_const.blocksim,
     how=_const.how + "; an integer constant (int8(215)...) as Scilab converts it (-41)")(_const_m)

_sum = MAPPERS["SUMMATION"]


def _summation(b, P):
    if not (b.exprs and len(b.exprs) >= 2) or P.flag(0, 1) in (1, 2):
        return _sum.fn(b, P)
    typ = _xtype(P, 0, ints_only=True)
    n = len(b.port_list("in"))
    v = P.value(1, b.ints("integerParameters"))
    signs = v if isinstance(v, list) else ([1] * int(v) if n > 1 else [1])
    if len(signs) != n:
        raise Unmapped(f"{len(signs)} signs for {n} inputs")
    return Mapped("int_sum", {"signs": signs, "datatype": typ,
                              "overflow": _overflow(P, 2) if len(b.exprs) > 2 else "wrap"},
                  [f"u{k + 1}" for k in range(n)], ["y"])


MAPPERS["SUMMATION"] = Rule(_summation, _sum.blocksim + ", int_sum",
                            _sum.how + "; an integer datatype: int_sum (signs, datatype, overflow)")


@rule("INTMUL", blocksim="int_product", how="datatype, overflow (scalars)")
def _intmul(b, P):
    return Mapped("int_product", {"datatype": _xtype(P, 0, ints_only=True),
                                  "overflow": _overflow(P, 1)}, ["u1", "u2"], ["y"])


@rule("BITSET", "BITCLEAR", blocksim="bit_op", how="datatype, bit (its index, 0 the LSB)")
def _bitop(b, P):
    return Mapped("bit_op", {"op": "set" if b.gui == "BITSET" else "clear",
                             "datatype": _xtype(P, 0, ints_only=True), "bit": P.flag(1, 0)},
                  ["u"], ["y"])


@rule("EXTRACTBITS", blocksim="extract_bits",
      how="datatype, the field (1 upper half, 2 lower half, 3 n bits from the MSB, 4 n bits to "
          "the LSB, 5 [start, end]) as lo..hi, shift (treat as an integer)")
def _extractbits(b, P):
    typ = _xtype(P, 0, ints_only=True)
    n = _BITS[typ][0]
    rule_ = P.flag(1, 1)
    bit = P.value(2, [0])
    bits = bit if isinstance(bit, list) else [bit]
    shift = P.flag(3, 0) != 0
    if rule_ == 1:
        lo, hi = n // 2, n - 1
    elif rule_ == 2:
        lo, hi, shift = 0, n // 2 - 1, False
    elif rule_ == 3:
        lo, hi = n - int(bits[0]), n - 1
    elif rule_ == 4:
        lo, hi, shift = 0, int(bits[0]) - 1, False
    elif rule_ == 5:
        if len(bits) != 2:
            raise Unmapped("a range of bits needs [start, end]")
        lo, hi = int(bits[0]), int(bits[1])
    else:
        raise Unmapped(f"bits to extract {rule_} is not 1..5")
    return Mapped("extract_bits", {"datatype": typ, "lo": lo, "hi": hi, "shift": shift},
                  ["u"], ["y"])


@rule("SHIFT", blocksim="int_shift", how="datatype, n (left; negative: right), kind (0 "
      "arithmetic, 1 circular)")
def _shift(b, P):
    return Mapped("int_shift", {"datatype": _xtype(P, 0, ints_only=True), "n": P.flag(1, 1),
                                "kind": "circular" if P.flag(2, 0) == 1 else "arithmetic"},
                  ["u"], ["y"])


@rule("LOGIC", blocksim="logic_table",
      how="table (2^n rows of outputs), inherit (Accepts Inherited Events)")
def _logic(b, P):
    fb = None
    opar = b.values.get("objectsParameters")
    try:
        tab = P.value(0)
    except Unmapped:
        if opar and opar[0] == "list" and opar[1]:
            fb = np.asarray(opar[1][0][1], dtype=float)
        if fb is None:
            raise
        tab = _plain(fb)
    a = np.asarray(tab, dtype=float)
    if a.ndim < 2:
        a = a.reshape(-1, 1)
    rows, m = a.shape
    n = int(round(math.log2(rows))) if rows else -1
    inherit = P.flag(1, 0) == 1 and not b.port_list("evin")
    return Mapped("logic_table", {"table": [[_plain(v) for v in row] for row in a],
                                  "inherit": inherit},
                  [f"u{k + 1}" for k in range(n)], [f"y{j + 1}" for j in range(m)],
                  [] if inherit else ["in"])


def _dollar_initial(b) -> int:
    for x in (b.child.blocks if b.child else []):
        if x.gui == "DOLLAR_m":
            iv = int_value((x.exprs or [""])[0], {})
            if iv is not None:
                return 1 if iv[0] else 0
            z = x.real("dState")
            return 1 if z.size and z[0] else 0
    return 0


@rule("JKFLIPFLOP", blocksim="jk_flipflop", how="initial (its inner DOLLAR_m's)")
def _jk(b, P):
    return Mapped("jk_flipflop", {"initial": _dollar_initial(b)}, ["J", "clk", "K"],
                  ["Q", "nQ"])


@rule("SRFLIPFLOP", blocksim="sr_flipflop", how="initial (its inner DOLLAR_m's)")
def _sr(b, P):
    return Mapped("sr_flipflop", {"initial": _dollar_initial(b)}, ["S", "R"], ["Q", "nQ"])

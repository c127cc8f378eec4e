"""Xcos's Matrix palette mapped to blocksim's ``blocks/matrix.py`` (registered into
:data:`mapping.MAPPERS`; docs/xcos.md's table), and CONST_m's matrix values."""
from __future__ import annotations

import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.mapping import MAPPERS, Mapped, Unmapped, rule

_const = MAPPERS["CONST_m"]


def _row_literal(text: str) -> bool:
    """``[1 2 3]``: a Scilab matrix literal of one row and several columns."""
    try:
        n = scilab.parse(text)
    except scilab.ScilabSyntaxError:
        return False
    return n.kind == "matrix" and len(n.args) == 1 and len(n.args[0]) > 1


def _const_m(b, P):
    m = _const.fn(b, P)
    v = m.params.get("value")
    if m.type == "constant" and isinstance(v, list) and v and isinstance(v[0], list):
        return Mapped("matrix_constant", {"value": v}, [], ["y"], notes=m.notes)
    if m.type == "constant" and isinstance(v, list) and _row_literal(P.text(0, "")):
        return Mapped("matrix_constant", {"value": [v]}, [], ["y"], notes=m.notes)
    return m


rule("CONST_m", "CONST", "CONST_f", blocksim=_const.blocksim + ", matrix_constant",
     how=_const.how + "; a matrix (or a row [1 2 3]): matrix_constant, its shape kept")(_const_m)


def _double(P, i=0):
    if P.flag(i, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")


@rule("MATMUL", blocksim="mat_mul", how="rule (1 matrix, 2 elementwise, 3 by a scalar); "
      "datatype 1")
def _matmul(b, P):
    _double(P)
    r = {1: "matrix", 2: "elementwise", 3: "scalar"}.get(P.flag(1, 1))
    if r is None:
        raise Unmapped("the multiplication rule must be 1, 2 or 3")
    return Mapped("mat_mul", {"rule": r}, ["u1", "u2"], ["y"])


@rule("MATSUM", blocksim="mat_sum", how="along (0 all, 1 each column, 2 each line)")
def _matsum(b, P):
    _double(P)
    a = {0: "all", 1: "columns", 2: "rows"}.get(P.flag(1, 0))
    if a is None:
        raise Unmapped("sum along must be 0, 1 or 2")
    return Mapped("mat_sum", {"along": a}, ["u"], ["y"])


@rule("MATCATV", "MATCATH", blocksim="mat_cat", how="n (inputs); vertical / horizontal")
def _matcat(b, P):
    n = len(b.port_list("in"))
    return Mapped("mat_cat", {"n": n, "direction": "vertical" if b.gui == "MATCATV"
                              else "horizontal"}, [f"u{k + 1}" for k in range(n)], ["y"])


@rule("MATTRAN", blocksim="mat_transpose", how="datatype 1")
def _mattran(b, P):
    _double(P)
    return Mapped("mat_transpose", {}, ["u"], ["y"])


@rule("EXTRACT", blocksim="mat_extract", how="rows, columns (datatype 1)")
def _extract(b, P):
    _double(P)
    return Mapped("mat_extract", {"rows": P.value(1), "columns": P.value(2)}, ["u"], ["y"])


@rule("CUMSUM", blocksim="mat_cumsum",
      how="along (0 all: a vector's elements, 1 rows, 2 columns); datatype 1")
def _cumsum(b, P):
    _double(P)
    a = {0: "all", 1: "rows", 2: "columns"}.get(P.flag(1, 0))
    if a is None:
        raise Unmapped("sum along must be 0, 1 or 2")
    return Mapped("mat_cumsum", {"along": a}, ["u"], ["y"])


@rule("EXTTRI", blocksim="mat_triangle", how="part (1 lower, 2 upper, 3 diagonal)")
def _exttri(b, P):
    _double(P)
    part = {1: "lower", 2: "upper", 3: "diagonal"}.get(P.flag(1, 1))
    if part is None:
        raise Unmapped("the extraction type must be 1, 2 or 3")
    return Mapped("mat_triangle", {"part": part}, ["u"], ["y"])


@rule("MATBKSL", blocksim="mat_solve", how="y = A \\ B (datatype 1)")
def _matbksl(b, P):
    _double(P)
    return Mapped("mat_solve", {}, ["A", "B"], ["y"])


@rule("MATDIV", blocksim="mat_divide", how="y = A / B (datatype 1)")
def _matdiv(b, P):
    _double(P)
    return Mapped("mat_divide", {}, ["A", "B"], ["y"])


_FN = {"MATINV": "inv", "MATDET": "det", "MATEXPM": "expm", "MATPINV": "pinv",
       "MATDIAG": "diag"}


@rule(*_FN, blocksim="mat_function", how="inv, det, expm, pinv, diag (datatype 1)")
def _matfn(b, P):
    _double(P)
    return Mapped("mat_function", {"function": _FN[b.gui]}, ["u"], ["y"])


@rule("MATRESH", blocksim="mat_reshape", how="rows, cols (its output size; datatype 1)")
def _matresh(b, P):
    _double(P)
    out = P.value(2)
    out = out if isinstance(out, list) else [out]
    if len(out) != 2:
        raise Unmapped(f"output size {out!r} must be [rows cols]")
    return Mapped("mat_reshape", {"rows": int(out[0]), "cols": int(out[1])}, ["u"], ["y"])


@rule("MIN_f", "MAX_f", blocksim="vector_extremum", how="which: min (MIN_f), max (MAX_f)")
def _minmax_f(b, P):
    return Mapped("vector_extremum", {"which": "min" if b.gui == "MIN_f" else "max"}, ["u"],
                  ["y"])

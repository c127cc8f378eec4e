"""Scilab text for the export: numbers, vectors, matrices, polynomials, and blocksim
expressions written in Scilab's syntax (engine/xcos/export.py, engine/xcos/groups.py)."""
from __future__ import annotations

import ast
import math

import numpy as np


class ExportError(Exception):
    pass


def _num(v) -> str:
    v = float(v)
    if math.isinf(v):
        return "%inf" if v > 0 else "-%inf"
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def _vec(a, column=True) -> str:
    a = np.atleast_1d(np.asarray(a, dtype=float)).flatten()
    if a.size == 1:
        return _num(a[0])
    return "[" + (";" if column else " ").join(_num(x) for x in a) + "]"


def _mat(a) -> str:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    return "[" + ";".join(" ".join(_num(x) for x in row) for row in a) + "]"


def _poly(coefs, var="s") -> str:
    """Descending coefficients -> Scilab polynomial text."""
    c = [float(x) for x in np.atleast_1d(coefs)]
    n = len(c) - 1
    terms = []
    for i, a in enumerate(c):
        p = n - i
        if a == 0:
            continue
        t = _num(a) if p == 0 else (f"{_num(a)}*{var}" + (f"^{p}" if p > 1 else ""))
        terms.append(t)
    return "+".join(terms).replace("+-", "-") or "0"


_SCI_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}
_SCI_CMP = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
            ast.NotEq: "~="}
#: the functions Xcos's EXPRESSION compiles (no sqrt: write u^0.5)
_SCI_FUN = {"sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log",
            "log10", "abs", "sign", "floor", "ceil", "round", "min", "max"}


def scilab_expr(text: str, context: dict, rename: dict | None = None) -> str:
    """A blocksim expression (u1..un, context names) as Scilab text (context values inlined;
    ``rename``: names written as other names, ``t`` -> ``u1`` for a signal fed by TIME_f)."""
    rename = rename or {}

    def go(n):
        if isinstance(n, ast.Expression):
            return go(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return _num(n.value)
        if isinstance(n, ast.Name):
            if n.id in rename:
                return rename[n.id]
            if n.id in ("pi", "e", "inf"):
                return "%" + n.id
            if n.id in context:
                v = np.asarray(context[n.id], dtype=float)
                if v.size != 1:
                    raise ExportError(f"context value '{n.id}' is not a number")
                return f"({_num(v.flatten()[0])})"
            return n.id
        if isinstance(n, ast.BinOp) and type(n.op) in _SCI_OPS:
            return f"({go(n.left)}{_SCI_OPS[type(n.op)]}{go(n.right)})"
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            return f"({'-' if isinstance(n.op, ast.USub) else ''}{go(n.operand)})"
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.Not):
            return f"(~({go(n.operand)}))"
        if isinstance(n, ast.Compare) and len(n.ops) == 1 and type(n.ops[0]) in _SCI_CMP:
            return f"({go(n.left)}{_SCI_CMP[type(n.ops[0])]}{go(n.comparators[0])})"
        if isinstance(n, ast.BoolOp):
            op = "&" if isinstance(n.op, ast.And) else "|"
            return "(" + op.join(go(v) for v in n.values) + ")"
        if isinstance(n, ast.IfExp):
            # a if c else b, c a condition (1 or 0): the same value as Scilab arithmetic
            c = go(n.test)
            if not isinstance(n.test, (ast.Compare, ast.BoolOp, ast.UnaryOp)):
                c = f"({c}~=0)"
            return f"({c}*{go(n.body)}+(1-{c})*{go(n.orelse)})"
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "sqrt" \
                and len(n.args) == 1 and not n.keywords:
            return f"(({go(n.args[0])})^0.5)"
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in _SCI_FUN \
                and not n.keywords:
            return f"{n.func.id}({','.join(go(a) for a in n.args)})"
        raise ExportError(f"expression {text!r}: '{ast.unparse(n)}' has no Scilab form here")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExportError(f"expression {text!r}: {exc.msg}") from None
    return go(tree)

"""A small, safe expression language: parsed, checked against a whitelist, never ``eval``ed.

Used by the diagram context (``w: 2*pi*f``), by block parameters, and by the expression and
signal blocks (``u1 * sin(u2) + k``). The text is parsed with :mod:`ast`; only the node kinds
below are accepted, and the tree is turned into a tree of Python closures that is then called.
Nothing in the text can reach attributes, imports, builtins or any name not given to it.

Accepted:

- numbers, names, ``[a, b, c]`` (a vector), ``x[i]`` (an element, ``i`` a constant integer);
- ``+ - * / // % **``, unary ``- +``, comparisons ``< <= > >= == !=`` (1.0 or 0.0),
  ``and or not``, ``a if cond else b``;
- the functions in :data:`FUNCTIONS` and the constants ``pi``, ``e``, ``inf``.

Zero crossings. Compiled with ``zero_crossing=True``, every discontinuous operator (a
comparison, ``abs``, ``sign``, ``min``, ``max``, ``a if c else b`` through its condition,
``and``/``or``/``not`` through their comparisons) becomes a *surface*:
its switching function (for ``a < b``: ``a - b``; for ``abs(x)``: ``x``) is written to
``surfaces[i]`` and its branch is taken from ``modes[i]`` (``modes[i] > 0`` means "the argument
is positive"), so that the engine can freeze the branch during a solver step and switch it at the
located root, as Xcos's EXPRESSION block does. ``floor``, ``ceil`` and ``round`` get no surface (their
switching points are not one function's zeros); a solver steps over their jumps.
"""
from __future__ import annotations

import ast
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from .errors import ExpressionError

CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e, "inf": math.inf}


def _sat(x, lo=-1.0, hi=1.0):
    return np.clip(x, lo, hi)


def _sigma2(x):
    return x / (1.0 + np.abs(x))


#: name -> (function, min args, max args)
FUNCTIONS: dict[str, tuple[Callable, int, int]] = {
    "sin": (np.sin, 1, 1), "cos": (np.cos, 1, 1), "tan": (np.tan, 1, 1),
    "asin": (np.arcsin, 1, 1), "acos": (np.arccos, 1, 1), "atan": (np.arctan, 1, 1),
    "atan2": (np.arctan2, 2, 2), "sinh": (np.sinh, 1, 1), "cosh": (np.cosh, 1, 1),
    "tanh": (np.tanh, 1, 1), "exp": (np.exp, 1, 1), "log": (np.log, 1, 1),
    "log10": (np.log10, 1, 1), "sqrt": (np.sqrt, 1, 1), "abs": (np.abs, 1, 1),
    "sign": (np.sign, 1, 1), "min": (np.minimum, 2, 2), "max": (np.maximum, 2, 2),
    "floor": (np.floor, 1, 1), "ceil": (np.ceil, 1, 1), "round": (np.round, 1, 1),
    "hypot": (np.hypot, 2, 2), "sat": (_sat, 1, 3), "sigma2": (_sigma2, 1, 1),
    "float": (float, 1, 1),
}

#: functions that are discontinuous (or have a discontinuous derivative) in their argument
_DISCONTINUOUS = {"abs", "sign", "min", "max"}

_BINOPS = {
    ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b, ast.FloorDiv: lambda a, b: a // b,
    ast.Mod: lambda a, b: a % b, ast.Pow: lambda a, b: a ** b,
}
_CMPOPS = {
    ast.Lt: lambda a, b: a < b, ast.LtE: lambda a, b: a <= b, ast.Gt: lambda a, b: a > b,
    ast.GtE: lambda a, b: a >= b, ast.Eq: lambda a, b: a == b, ast.NotEq: lambda a, b: a != b,
}

_OP_TEXT = {ast.Is: "is", ast.IsNot: "is not", ast.In: "in", ast.NotIn: "not in"}

Env = Mapping[str, Any]
Node = Callable[[Env, Any, Any], Any]  # (env, modes, surfaces) -> value


def _as_float(v):
    if isinstance(v, (bool, np.bool_)):
        return 1.0 if v else 0.0
    if isinstance(v, np.ndarray) and v.dtype == bool:
        return v.astype(float)
    return v


@dataclass(frozen=True)
class Expression:
    """A compiled expression. Call :meth:`evaluate` with a mapping of its free names."""

    text: str
    names: frozenset[str]
    n_surfaces: int
    _root: Node

    def evaluate(self, env: Env, modes=None, surfaces=None):
        """Value of the expression; ``modes``/``surfaces`` only when compiled with zero crossings."""
        return _as_float(self._root(env, modes, surfaces))

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"Expression({self.text!r})"

    def __reduce__(self):
        # the closure tree does not pickle; the text does (recompiled, with the names it uses)
        return (_recompile, (self.text, tuple(sorted(self.names)), self.n_surfaces > 0))


class _Compiler:
    def __init__(self, text: str, allowed: set[str] | None, functions, zero_crossing: bool):
        self.text = text
        self.allowed = allowed
        self.functions = functions
        self.zc = zero_crossing
        self.names: set[str] = set()
        self.n_surf = 0
        #: blanks before the text (it is parsed stripped; columns count from the original)
        self.lead = len(text) - len(text.lstrip())

    def fail(self, node, msg):
        col = getattr(node, "col_offset", None)
        where = f" at column {col + 1 + self.lead}" if col is not None else ""
        raise ExpressionError(f"in expression '{self.text}'{where}: {msg}")

    def surface(self) -> int:
        i = self.n_surf
        self.n_surf += 1
        return i

    def build(self, node) -> Node:
        m = getattr(self, "n_" + type(node).__name__, None)
        if m is None:
            self.fail(node, f"'{type(node).__name__}' is not allowed "
                            "(only arithmetic, comparisons, conditionals and math functions)")
        return m(node)

    # -- leaves -------------------------------------------------------------------------
    def n_Expression(self, node):
        return self.build(node.body)

    def n_Constant(self, node):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(node, f"constant {v!r} is not a number")
        v = float(v)
        return lambda env, m, s: v

    def n_Name(self, node):
        name = node.id
        if name in CONSTANTS and (self.allowed is None or name not in self.allowed):
            v = CONSTANTS[name]
            return lambda env, m, s: v
        if self.allowed is not None and name not in self.allowed:
            self.fail(node, f"unknown name '{name}'" + _suggest(name, self.allowed))
        self.names.add(name)
        return lambda env, m, s: env[name]

    def n_List(self, node):
        items = [self.build(e) for e in node.elts]
        return lambda env, m, s: np.array([it(env, m, s) for it in items], dtype=float)

    n_Tuple = n_List

    def n_Subscript(self, node):
        val = self.build(node.value)
        idx = node.slice
        if not (isinstance(idx, ast.Constant) and isinstance(idx.value, int)
                and not isinstance(idx.value, bool)):
            if isinstance(idx, ast.UnaryOp) and isinstance(idx.op, ast.USub) and \
                    isinstance(idx.operand, ast.Constant) and isinstance(idx.operand.value, int):
                i = -idx.operand.value
            else:
                self.fail(node, "an index must be a constant integer, like u[0]")
        else:
            i = idx.value

        def sub(env, m, s):
            v = val(env, m, s)
            try:
                return np.asarray(v)[i]
            except IndexError:
                raise ExpressionError(f"in expression '{self.text}': index {i} out of range "
                                      f"for a value of size {np.size(v)}") from None
        return sub

    # -- operators ----------------------------------------------------------------------
    def n_BinOp(self, node):
        op = _BINOPS.get(type(node.op))
        if op is None:
            self.fail(node, f"operator {type(node.op).__name__} is not allowed")
        a, b = self.build(node.left), self.build(node.right)
        return lambda env, m, s: op(a(env, m, s), b(env, m, s))

    def n_UnaryOp(self, node):
        a = self.build(node.operand)
        if isinstance(node.op, ast.USub):
            return lambda env, m, s: -a(env, m, s)
        if isinstance(node.op, ast.UAdd):
            return a
        if isinstance(node.op, ast.Not):
            return lambda env, m, s: _as_float(np.logical_not(a(env, m, s)))
        self.fail(node, "operator not allowed")

    def n_Compare(self, node):
        if len(node.ops) != 1:
            self.fail(node, "chained comparisons are not allowed; use 'and'")
        op = type(node.ops[0])
        if op not in _CMPOPS:
            self.fail(node, f"operator '{_OP_TEXT.get(op, op.__name__)}' is not allowed "
                            "(comparisons are < <= > >= == !=)")
        a, b = self.build(node.left), self.build(node.comparators[0])
        cmp = _CMPOPS[op]
        if not self.zc:
            return lambda env, m, s: _as_float(cmp(a(env, m, s), b(env, m, s)))
        i = self.surface()
        # the switching function is a - b; the frozen mode says which side of zero we are on
        if op in (ast.Lt, ast.LtE):
            decide = lambda g_pos: not g_pos  # noqa: E731
        elif op in (ast.Gt, ast.GtE):
            decide = lambda g_pos: g_pos  # noqa: E731
        else:  # == and != have no side: evaluate directly, still expose the surface
            decide = None

        def zc_cmp(env, m, s):
            av, bv = a(env, m, s), b(env, m, s)
            g = av - bv
            if s is not None:
                s[i] = g
            if m is None or decide is None:
                return _as_float(cmp(av, bv))
            return 1.0 if decide(m[i] > 0) else 0.0
        return zc_cmp

    def n_BoolOp(self, node):
        vals = [self.build(v) for v in node.values]
        is_and = isinstance(node.op, ast.And)
        combine = np.logical_and if is_and else np.logical_or

        def boolop(env, m, s):
            if s is None:   # short-circuit while the operands are scalars
                out = None
                for v in vals:
                    x = v(env, m, s)
                    if out is None:
                        out = x
                    else:
                        out = combine(out, x)
                    if np.ndim(out) == 0 and bool(out) != is_and:
                        break
            else:           # zero crossings: keep every operand's surfaces current
                xs = [v(env, m, s) for v in vals]
                out = xs[0]
                for x in xs[1:]:
                    out = combine(out, x)
            return _as_float(np.asarray(np.asarray(out, dtype=bool), dtype=float)
                             if np.ndim(out) else bool(out))
        return boolop

    def n_IfExp(self, node):
        c, a, b = self.build(node.test), self.build(node.body), self.build(node.orelse)

        def ifexp(env, m, s):
            cv = c(env, m, s)
            if s is not None:  # keep every surface current, taken branch or not
                av, bv = a(env, m, s), b(env, m, s)
                return av if cv else bv
            if np.ndim(cv) == 0:
                return a(env, m, s) if cv else b(env, m, s)
            return np.where(cv, a(env, m, s), b(env, m, s))
        return ifexp

    def n_Call(self, node):
        if not isinstance(node.func, ast.Name):
            self.fail(node, "only plain function calls like sin(x) are allowed")
        fname = node.func.id
        if fname not in self.functions:
            self.fail(node, f"unknown function '{fname}'" + _suggest(fname, self.functions))
        if node.keywords:
            self.fail(node, "keyword arguments are not allowed")
        fn, lo, hi = self.functions[fname]
        if not lo <= len(node.args) <= hi:
            self.fail(node, f"{fname}() takes {lo}{'' if lo == hi else f' to {hi}'} "
                            f"argument(s), got {len(node.args)}")
        args = [self.build(a) for a in node.args]
        if self.zc and fname in _DISCONTINUOUS:
            return self._zc_call(fname, fn, args)
        if len(args) == 1:
            a0 = args[0]
            return lambda env, m, s: fn(a0(env, m, s))
        return lambda env, m, s: fn(*[a(env, m, s) for a in args])

    def _zc_call(self, fname, fn, args):
        i = self.surface()
        if fname in ("min", "max"):
            a, b = args
            pick_a = (lambda pos: not pos) if fname == "min" else (lambda pos: pos)

            def mm(env, m, s):
                av, bv = a(env, m, s), b(env, m, s)
                if s is not None:
                    s[i] = av - bv
                if m is None:
                    return fn(av, bv)
                return av if pick_a(m[i] > 0) else bv
            return mm
        a0 = args[0]
        if fname == "abs":
            def zabs(env, m, s):
                v = a0(env, m, s)
                if s is not None:
                    s[i] = v
                return fn(v) if m is None else (v if m[i] > 0 else -v)
            return zabs
        if fname == "sign":
            def zsign(env, m, s):
                v = a0(env, m, s)
                if s is not None:
                    s[i] = v
                return fn(v) if m is None else (1.0 if m[i] > 0 else -1.0)
            return zsign

        raise AssertionError(fname)  # pragma: no cover


def _suggest(name: str, options) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(options), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def compile_expression(text: str, allowed: set[str] | frozenset[str] | None = None,
                       zero_crossing: bool = False,
                       functions: Mapping[str, tuple[Callable, int, int]] | None = None
                       ) -> Expression:
    """Parse ``text`` and return an :class:`Expression`.

    ``allowed``: the names the expression may use (``None`` accepts any name, which is then
    listed in ``Expression.names``). Raises :class:`ExpressionError` with the column of the
    first offending piece.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"expression must be text, got {text!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        lead = len(text) - len(text.lstrip())
        col = exc.offset if exc.offset and exc.offset > 0 else len(text.strip()) + 1
        col = min(col, len(text.strip()) + 1) + lead
        what = "empty expression" if not text.strip() else exc.msg
        raise ExpressionError(f"in expression '{text}': syntax error at column {col}: "
                              f"{what}") from None
    c = _Compiler(text, set(allowed) if allowed is not None else None,
                  functions if functions is not None else FUNCTIONS, zero_crossing)
    root = c.build(tree)
    return Expression(text, frozenset(c.names), c.n_surf, root)


def _recompile(text, names, zero_crossing):
    return compile_expression(text, set(names) | set(CONSTANTS), zero_crossing)


def evaluate(text: str, env: Env | None = None) -> Any:
    """Compile and evaluate once (convenience for context values and parameters)."""
    env = env or {}
    return compile_expression(text, set(env)).evaluate(env)

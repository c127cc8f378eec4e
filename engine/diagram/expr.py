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

The compiled engine. :func:`translate_expression` turns a compiled expression into numba
source, element by element, with the same values (and, in zero-crossing mode, the same
surfaces and branches from the modes); :func:`expression_functions` builds the compute functions of a block
whose outputs are one expression (``signal``, ``expression``, ``friction_expr``). Names are
read from snippets the block gives (``p[3]``, ``u[0][i]``): context values are data in ``p``,
never literals in the source.
"""
from __future__ import annotations

import ast
import functools
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from blocksim.engine.errors import ExpressionError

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


#: limits on an expression's text and nesting (docs/diagram-format.md): the parser, the
#: evaluator and the translator recurse over the tree
MAX_LENGTH = 10_000
MAX_DEPTH = 100


def _check_depth(tree, text: str) -> None:
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ExpressionError(f"expression '{text[:40]}...' is nested more than "
                                  f"{MAX_DEPTH} levels deep; blocksim reads at most {MAX_DEPTH}")
        stack.extend((c, depth + 1) for c in ast.iter_child_nodes(node))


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
    if functions is None and len(text) <= MAX_LENGTH:
        # an Expression is immutable: one per (text, names, zero_crossing) and process (a
        # sweep compiles the same diagram's expressions for every run: 4.6 ms a run)
        return _compile_cached(text, frozenset(allowed) if allowed is not None else None,
                               bool(zero_crossing))
    return _compile_expression(text, allowed, zero_crossing, functions)


@functools.lru_cache(maxsize=4096)
def _compile_cached(text, allowed, zero_crossing):
    return _compile_expression(text, allowed, zero_crossing, None)


def _compile_expression(text, allowed, zero_crossing, functions) -> Expression:
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression of {len(text):,} characters: blocksim reads at most "
                              f"{MAX_LENGTH:,} (compute long sums in a block, or in steps of "
                              "the context)")
    try:
        tree = ast.parse(text.strip(), mode="eval")
        _check_depth(tree, text)
    except (RecursionError, MemoryError):
        raise ExpressionError(f"expression '{text[:40]}...' is nested too deeply: blocksim reads "
                              f"at most {MAX_DEPTH} levels") from None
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


# ---- translation to source (the expression blocks' compute functions) ------------------------
#
# An expression is translated *element-wise*: for an element index (a source snippet, "i" or
# a constant "2"), every node gives a scalar Python expression in numba's nopython subset,
# with the same value as element ``idx`` of the interpreted result (numpy broadcasting: a
# 0-d value or a 1-element array is the same for every index). Sizes are checked statically
# (all names' sizes are known when a block builds its kernel); what cannot be translated
# (sizes that do not broadcast, an index out of range, a list of vectors, a function of a
# custom table) gives None, and the block then returns no kernel.
#
# Arithmetic follows numpy semantics (division by zero gives inf/nan, ``%`` and ``//`` as
# np.remainder / np.floor_divide, ``**`` as np.power, round half to even), which is what the
# interpreted closures compute on arrays and numpy scalars; on plain Python floats the
# interpreted evaluation would raise ZeroDivisionError where the kernel gives inf/nan.

#: placeholder in generated sources for the hash that makes function names unique
KERNEL_ID = "@ID@"


@dataclass(frozen=True)
class KernelName:
    """How generated code reads one free name of an expression.

    ``code``: the source of the element ``{i}`` of the value, a template (``"u[0][{i}]"``,
    ``"p[3 + {i}]"``; no ``{i}`` for a 0-d value: ``"p[2]"``, ``"t"``) or a callable
    ``idx -> source``. ``size``: 0 for a 0-d scalar (a number), n >= 1 for a 1-D array of n
    elements (an input port of size 1 is a 1-element array: ``u1[0]`` is allowed).
    For a name of size <= 1 the index is always ``"0"``.
    """

    code: str | Callable[[str], str]
    size: int = 0

    def at(self, idx: str) -> str:
        if callable(self.code):
            return self.code(idx)
        return self.code.replace("{i}", idx)


class _NoKernel(Exception):
    """The expression cannot be translated (the block falls back to the interpreted engine)."""


def _bsize(*sizes: int) -> int:
    """The size of a numpy broadcast of values of these sizes (0: all 0-d)."""
    big = {s for s in sizes if s > 1}
    if len(big) > 1:
        raise _NoKernel("sizes do not broadcast")
    if big:
        return big.pop()
    return 1 if 1 in sizes else 0


def _f(v: float) -> str:
    if math.isinf(v):
        return "math.inf" if v > 0 else "(-math.inf)"
    if math.isnan(v):  # pragma: no cover - a literal cannot be nan
        return "math.nan"
    return repr(float(v))


class _Emit:
    """Emission state: the modes array (None: the true functions), helpers used."""

    def __init__(self, modes: str | None, helpers: set, tag: str):
        self.modes = modes
        self.helpers = helpers
        self.tag = tag

    def h(self, name: str) -> str:
        self.helpers.add(name)
        return _helper_name(name, self.tag)


def _helper_name(name: str, tag: str) -> str:
    return f"_xk_{tag}_{name}" if tag else f"_xk_{name}"


class _KNode:
    size = 0

    def emit(self, idx: str, e: _Emit) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def at(self, idx: str, e: _Emit) -> str:
        """Element ``idx`` (broadcasting: a value of size <= 1 is read at 0)."""
        return self.emit(idx if self.size > 1 else "0", e)


class _KConst(_KNode):
    def __init__(self, v):
        self.v = float(v)

    def emit(self, idx, e):
        return _f(self.v)


class _KName(_KNode):
    def __init__(self, kn: KernelName):
        self.kn = kn
        self.size = kn.size

    def emit(self, idx, e):
        return "(" + self.kn.at(idx) + ")"


class _KList(_KNode):
    def __init__(self, items):
        if not items or any(it.size != 0 for it in items):
            raise _NoKernel("a vector literal must list numbers")
        self.items = items
        self.size = len(items)

    def emit(self, idx, e):
        if idx.isdigit():
            return self.items[int(idx)].emit("0", e)
        out = self.items[-1].emit("0", e)
        for k in range(len(self.items) - 2, -1, -1):
            out = f"({self.items[k].emit('0', e)} if {idx} == {k} else {out})"
        return out


class _KIndex(_KNode):
    def __init__(self, val: _KNode, k: int):
        if val.size == 0 or not -val.size <= k < val.size:
            raise _NoKernel("index out of range")
        self.val, self.k = val, k % val.size

    def emit(self, idx, e):
        return self.val.emit(str(self.k), e)


class _KOp(_KNode):
    """An element-wise operator or function: ``fmt`` (a format of the arguments' sources)."""

    def __init__(self, fmt: Callable[..., str], args, helper: str | None = None):
        self.fmt, self.args, self.helper = fmt, args, helper
        self.size = _bsize(*(a.size for a in args))

    def emit(self, idx, e):
        parts = [a.at(idx, e) for a in self.args]
        if self.helper is not None:
            return f"{e.h(self.helper)}({', '.join(parts)})"
        return self.fmt(*parts)


class _KFloat(_KNode):
    def __init__(self, a):
        if a.size != 0:
            raise _NoKernel("float() of an array")
        self.a = a

    def emit(self, idx, e):
        return self.a.emit("0", e)


class _KZc(_KNode):
    """A discontinuous operator compiled with zero crossings: surface ``k``; with modes,
    the branch is read from ``modes[k]``."""

    def __init__(self, kind: str, k: int, args, plain: _KNode):
        self.kind, self.k, self.args, self.plain = kind, k, args, plain
        self.size = plain.size

    def surface(self) -> _KNode:
        if self.kind in ("abs", "sign"):
            return self.args[0]
        return _KOp(lambda a, b: f"({a} - {b})", self.args)

    def emit(self, idx, e):
        if e.modes is None or self.kind in ("==", "!="):
            return self.plain.emit(idx, e)
        pos = f"{e.modes}[{self.k}] > 0.0"
        if self.kind in ("<", "<="):
            return f"(1.0 * (not {pos}))"
        if self.kind in (">", ">="):
            return f"(1.0 * ({pos}))"
        if self.kind == "sign":
            return f"(1.0 if {pos} else -1.0)"
        if self.kind == "abs":
            v = self.args[0].at(idx, e)
            return f"({v} if {pos} else -{v})"
        a, b = (x.at(idx, e) for x in self.args)
        if self.kind == "min":
            return f"({b} if {pos} else {a})"
        return f"({a} if {pos} else {b})"  # max


_K_BINOPS = {
    ast.Add: lambda a, b: f"({a} + {b})", ast.Sub: lambda a, b: f"({a} - {b})",
    ast.Mult: lambda a, b: f"({a} * {b})", ast.Div: lambda a, b: f"({a} / {b})",
}
#: operators computed by a helper: numpy's semantics (no ZeroDivisionError under numba's
#: default error model, ``%`` and ``//`` as np.remainder / np.floor_divide)
_K_HELPER_BINOPS = {ast.FloorDiv: "fdiv", ast.Mod: "mod", ast.Div: "div", ast.Pow: "pow"}
_K_CMP = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
          ast.NotEq: "!="}
#: functions of the math module (numba's never raise: nan or inf out of the domain, as
#: numpy's); cheaper to compile than numpy ufuncs on scalars
_K_MATH = {
    "sin": "math.sin", "cos": "math.cos", "tan": "math.tan", "asin": "math.asin",
    "acos": "math.acos", "atan": "math.atan", "sinh": "math.sinh", "cosh": "math.cosh",
    "tanh": "math.tanh", "exp": "math.exp", "log": "math.log", "log10": "math.log10",
    "sqrt": "math.sqrt", "atan2": "math.atan2", "hypot": "math.hypot",
}
#: functions with a helper in the generated source (exact numpy semantics, signed zeros too;
#: numba's math.floor returns an int)
_K_HELPER_FUNCS = {"sign": "sign", "min": "min", "max": "max", "sigma2": "sg",
                   "floor": "floor", "ceil": "ceil", "round": "round", "sat": "clip"}

#: whole powers x ** n up to this n are multiplied out (helpers p1 .. p8)
WHOLE_POWER_MAX = 8


def _whole_power_source(n: int) -> str:
    """The helper ``p<n>``: x ** n multiplied out in the order numba's own ``x ** n`` takes
    for a literal n (square and multiply, numba's static_power_impl), so that the compiled
    and the interpreted engine agree to the bit: Python's ``**`` calls libm's pow, which
    rounds x ** 2 otherwise than x * x about once in a thousand arguments."""
    body, a, k, m = [], "x", 0, n
    while m:
        if m & 1:
            body.append(f"    r = {a}" if len(body) == k else f"    r = r * {a}")
        m >>= 1
        if m:
            k += 1
            body.append(f"    a{k} = {a} * {a}")
            a = f"a{k}"
    return ('\n@njit(error_model="numpy")\n'
            f"def _xk_TAG_p{n}(x):\n" + "\n".join(body) + "\n    return r\n")


#: the helpers' source (``_xk_TAG_`` becomes the helper's name prefix); LLVM inlines them.
#: Their names are fixed (no hash): every source defines them identically, so a module
#: holding several expression blocks' sources compiles each helper once.
_K_HELPERS = {
    "sg": """
@njit(error_model="numpy")
def _xk_TAG_sg(x):
    return x / (1.0 + abs(x))
""",
    "sign": """
@njit
def _xk_TAG_sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 if x == 0.0 else x
""",
    "min": """
@njit
def _xk_TAG_min(a, b):
    return a if (a < b or a != a) else b
""",
    "max": """
@njit
def _xk_TAG_max(a, b):
    return a if (a > b or a != a) else b
""",
    # np.clip: max with lo, then min with hi, nan propagated, ties keep x (signed zeros)
    "clip": """
@njit
def _xk_TAG_clip(x, lo, hi):
    m = x if (x != x or x >= lo) else lo
    return m if (m != m or m <= hi) else hi
""",
    "floor": """
@njit
def _xk_TAG_floor(x):
    return np.floor(x)
""",
    "ceil": """
@njit
def _xk_TAG_ceil(x):
    return np.ceil(x)
""",
    "round": """
@njit
def _xk_TAG_round(x):
    return np.rint(x)
""",
    "div": """
@njit(error_model="numpy")
def _xk_TAG_div(a, b):
    return a / b
""",
    "pow": """
@njit(error_model="numpy")
def _xk_TAG_pow(a, b):
    return a ** b
""",
    "fdiv": """
@njit(error_model="numpy")
def _xk_TAG_fdiv(a, b):
    if b == 0.0:
        return a / b
    mod = np.fmod(a, b)
    div = (a - mod) / b
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            div -= 1.0
    if div != 0.0:
        fl = np.floor(div)
        if div - fl > 0.5:
            fl += 1.0
        return fl
    return math.copysign(0.0, a / b)
""",
    "mod": """
@njit(error_model="numpy")
def _xk_TAG_mod(a, b):
    mod = np.fmod(a, b)
    if b == 0.0:
        return mod
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            mod += b
    else:
        mod = math.copysign(0.0, b)
    return mod
""",
}
_K_HELPERS.update({f"p{n}": _whole_power_source(n) for n in range(1, WHOLE_POWER_MAX + 1)})


class ExprKernel:
    """An expression translated for the compiled engine (:func:`translate_expression`).

    ``size``: 0 (a 0-d value) or the size n of the (1-D) value; ``n_surfaces`` as the
    interpreted expression's. :meth:`value` and :meth:`surface` give source snippets;
    :meth:`helpers_source` the helper functions they call (once per generated source).
    """

    def __init__(self, root: _KNode, surfaces: list[_KNode], tag: str):
        self.root = root
        self.surfaces = surfaces
        self.size = root.size
        self.n_surfaces = len(surfaces)
        self.tag = tag
        self.helpers: set[str] = set()

    def value(self, idx: str = "i", modes: str | None = None) -> str:
        """Element ``idx`` of the value; ``modes``: the name of the modes array (zero
        crossings: branches from ``modes[k] > 0``), None: the true functions."""
        return self.root.at(idx, _Emit(modes, self.helpers, self.tag))

    def surface(self, k: int, modes: str | None = None) -> str:
        """Surface ``k`` (its first element, as the interpreted ``np.ravel(g)[0]``)."""
        return self.surfaces[k].at("0", _Emit(modes, self.helpers, self.tag))

    def helpers_source(self) -> str:
        """The helpers used by the snippets given so far (call after emitting them)."""
        return kernel_helpers_source(self.helpers, self.tag)


def kernel_helpers_source(helpers, tag: str = "") -> str:
    """The source of the named helpers (``ExprKernel.helpers``) for snippets made with
    ``tag``: several translations with one tag share them."""
    return "".join(_K_HELPERS[h].replace("_xk_TAG_", _helper_name("", tag))
                   for h in sorted(helpers))


class _Translator:
    def __init__(self, expr: Expression, names: Mapping[str, KernelName]):
        self.expr = expr
        self.names = names
        self.zc = expr.n_surfaces > 0
        self.surfaces: list[_KNode] = []

    def build(self, node) -> _KNode:
        m = getattr(self, "k_" + type(node).__name__, None)
        if m is None:
            raise _NoKernel(type(node).__name__)
        return m(node)

    def k_Expression(self, node):
        return self.build(node.body)

    def k_Constant(self, node):
        return _KConst(node.value)

    def k_Name(self, node):
        name = node.id
        if name in self.expr.names:
            kn = self.names.get(name)
            if kn is None:
                raise _NoKernel(f"no source for the name {name!r}")
            if not isinstance(kn, KernelName):
                kn = KernelName(*kn)
            return _KName(kn)
        if name in CONSTANTS:
            return _KConst(CONSTANTS[name])
        raise _NoKernel(name)  # pragma: no cover - the compiler refused it

    def k_List(self, node):
        return _KList([self.build(e) for e in node.elts])

    k_Tuple = k_List

    def k_Subscript(self, node):
        val = self.build(node.value)
        idx = node.slice
        if isinstance(idx, ast.UnaryOp) and isinstance(idx.op, ast.USub):
            k = -idx.operand.value
        else:
            k = idx.value
        return _KIndex(val, int(k))

    def k_BinOp(self, node):
        a, b = self.build(node.left), self.build(node.right)
        op = type(node.op)
        if op is ast.Div and isinstance(b, _KConst) and b.v != 0.0:
            return _KOp(_K_BINOPS[op], [a, b])      # cannot raise: a plain division
        if (op is ast.Pow and isinstance(b, _KConst) and float(b.v).is_integer()
                and 0 < b.v <= WHOLE_POWER_MAX):
            # a small whole power: multiplied (1 ns where pow() takes 13 ns), by a helper
            # that both engines compute alike (_whole_power_source)
            return _KOp(None, [a], helper=f"p{int(b.v)}")
        if op in _K_HELPER_BINOPS:
            return _KOp(None, [a, b], helper=_K_HELPER_BINOPS[op])
        return _KOp(_K_BINOPS[op], [a, b])

    def k_UnaryOp(self, node):
        a = self.build(node.operand)
        if isinstance(node.op, ast.USub):
            return _KOp(lambda x: f"(-{x})", [a])
        if isinstance(node.op, ast.UAdd):
            return a
        return _KOp(lambda x: f"(1.0 * ({x} == 0.0))", [a])  # not

    def k_Compare(self, node):
        a, b = self.build(node.left), self.build(node.comparators[0])
        op = _K_CMP[type(node.ops[0])]
        plain = _KOp(lambda x, y: f"(1.0 * ({x} {op} {y}))", [a, b])
        if not self.zc:
            return plain
        return self._zc(op, [a, b], plain)

    def k_BoolOp(self, node):
        vals = [self.build(v) for v in node.values]
        # & and | of bools: no branches (cheaper to compile); the operands are pure
        join = " & " if isinstance(node.op, ast.And) else " | "
        return _KOp(lambda *xs: "(1.0 * (" + join.join(f"({x} != 0.0)" for x in xs) + "))",
                    vals)

    def k_IfExp(self, node):
        c, a, b = self.build(node.test), self.build(node.body), self.build(node.orelse)
        return _KOp(lambda cv, av, bv: f"({av} if {cv} != 0.0 else {bv})", [c, a, b])

    def k_Call(self, node):
        fname = node.func.id
        args = [self.build(a) for a in node.args]
        if fname == "float":
            return _KFloat(args[0])
        if fname in _K_MATH:
            fn = _K_MATH[fname]
            plain = _KOp(lambda *xs: f"{fn}({', '.join(xs)})", args)
        elif fname == "abs":
            plain = _KOp(lambda x: f"abs({x})", args)
        elif fname == "sat":
            full = args + [_KConst(-1.0), _KConst(1.0)][len(args) - 1:]
            plain = _KOp(None, full, helper="clip")
        elif fname in _K_HELPER_FUNCS:
            plain = _KOp(None, args, helper=_K_HELPER_FUNCS[fname])
        else:  # pragma: no cover - a custom function table
            raise _NoKernel(f"function {fname}")
        if self.zc and fname in _DISCONTINUOUS:
            return self._zc(fname, args, plain)
        return plain

    def _zc(self, kind, args, plain):
        # numbered after the arguments' surfaces, as _Compiler.surface() is called
        node = _KZc(kind, len(self.surfaces), args, plain)
        self.surfaces.append(node.surface())
        return node


def translate_expression(expr: Expression, names: Mapping[str, KernelName | tuple],
                         tag: str = "") -> ExprKernel | None:
    """Translate ``expr`` for the compiled engine, or None if it cannot be.

    ``names``: for every free name of the expression, how the generated code reads it (a
    :class:`KernelName` or a ``(code, size)`` tuple). ``tag`` goes into the helper functions'
    names (``_xk_<tag>_div``; without a tag ``_xk_div``). An expression
    compiled with ``zero_crossing=True`` (and at least one surface) translates in
    zero-crossing mode: pass ``modes`` to :meth:`ExprKernel.value` for the branches frozen in
    the modes, and use :meth:`ExprKernel.surface`.
    """
    try:
        tree = ast.parse(expr.text.strip(), mode="eval")
        t = _Translator(expr, names)
        root = t.build(tree)
    except _NoKernel:
        return None
    if len(t.surfaces) != expr.n_surfaces:  # pragma: no cover - a custom function table
        return None
    return ExprKernel(root, t.surfaces, tag)


def source_digest(source: str) -> str:
    """A hash of a generated source (16 hex digits), for the unique names in it."""
    import hashlib

    return hashlib.sha1(source.encode()).hexdigest()[:16]


def expression_functions(tr: ExprKernel, n: int, stores: tuple[str, ...], stem: str,
                         zero_crossing: bool):
    """The compute functions (:class:`engine.block.api.Functions`, as generated source) of a
    block whose output(s) are one expression: the one implementation both engines run.

    ``n``: the size the value is broadcast to (``fit``); ``stores``: the statements that
    write element ``{i}`` of the outputs from ``_v`` (element i of the value), e.g.
    ``"y[0][{i}] = _v"``. With ``zero_crossing`` (and surfaces) the outputs use the modes in
    ``z``, and the kernel has ``zero_crossings`` and ``select_modes`` (the interpreted
    Expression block's rules). Returns None if the value's size is neither 1 nor ``n``.
    """
    from blocksim.engine.block.api import Functions

    zc = zero_crossing and tr.n_surfaces > 0
    modes = "z" if zc else None
    if tr.size > 1 and tr.size != n:
        return None
    name = f"_{stem}_{KERNEL_ID}"
    lines = [f"def {name}_outputs(t, x, z, u, p, y):"]

    def store(idx):
        return ["    " + s.replace("{i}", idx) for s in stores]

    if tr.size <= 1:
        lines.append(f"    _v = {tr.value('0', modes)}")
        if n == 1:
            lines += store("0")
        else:
            lines.append(f"    for i in range({n}):")
            lines += ["    " + s for s in store("i")]
    elif n <= 4:
        for k in range(n):
            lines.append(f"    _v = {tr.value(str(k), modes)}")
            lines += store(str(k))
    else:
        lines.append(f"    for i in range({n}):")
        lines.append(f"        _v = {tr.value('i', modes)}")
        lines += ["    " + s for s in store("i")]
    fields = {"outputs": f"{name}_outputs"}
    if zc:
        ns = tr.n_surfaces
        lines.append(f"\n\ndef {name}_zero_crossings(t, x, z, u, p, g):")
        lines += [f"    g[{k}] = {tr.surface(k, 'z')}" for k in range(ns)]
        lines.append(f"\n\ndef {name}_select_modes(t, x, z, u, p, crossed, fresh):")
        lines.append("    if fresh:")
        lines += [f"        _s{k} = {tr.surface(k, None)}" for k in range(ns)]
        lines += [f"        z[{k}] = -1.0 if _s{k} < 0.0 else 1.0" for k in range(ns)]
        lines.append("    else:")
        lines.append(f"        for k in range({ns}):")
        lines.append("            if crossed[k] != 0:")
        lines.append("                z[k] = float(crossed[k])")
        fields["zero_crossings"] = f"{name}_zero_crossings"
        fields["select_modes"] = f"{name}_select_modes"
    source = tr.helpers_source() + "\n\n" + "\n".join(lines) + "\n"
    digest = source_digest(source)
    return Functions(source=source.replace(KERNEL_ID, digest),
                     **{k: v.replace(KERNEL_ID, digest) for k, v in fields.items()})


def context_kernel_names(env: Mapping[str, Any], field: str = "ctx"
                         ) -> tuple[dict[str, KernelName], np.ndarray] | None:
    """Context values as numbers of the block: names read from ``p.<field>[k]`` (sorted by
    name) and the vector to put in ``p`` under ``field`` (from ``Block.derived``); None for a
    value that is not numeric, 0-d or 1-D."""
    names: dict[str, KernelName] = {}
    vals: list[np.ndarray] = []
    k = 0
    for name in sorted(env):
        v = env[name]
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            return None
        if a.ndim == 0:
            names[name] = KernelName(f"p.{field}[{k}]", 0)
            k += 1
        elif a.ndim == 1 and a.size >= 1:
            names[name] = KernelName(f"p.{field}[{k} + {{i}}]", a.size)
            k += a.size
        else:
            return None
        vals.append(a.reshape(-1))
    return names, (np.concatenate(vals) if vals else np.zeros(0))

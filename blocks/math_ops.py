"""Math: gain, sum, product, math functions, expression, mux, demux."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.block.helpers import bc, compiled
from blocksim.engine.diagram.expr import (KernelName, compile_expression, context_kernel_names,
                                          expression_functions, translate_expression)
from blocksim.engine.errors import ExpressionError, ParameterError


@compiled(error_model="numpy")
def _divide(a, b):
    """a / b with numpy's semantics (inf or nan for b = 0) in both runs: compiled code's
    default error model would raise ZeroDivisionError."""
    return a / b


class Gain(Block):
    """Gain.

    Equation: y = gain * u (element-wise for a scalar or vector gain; matrix product for a
    matrix gain, y = K u; with ``multiply``, a one-row gain is a matrix too: y = k . u).
    Inputs: u. Outputs: y (size of u, or the number of rows of a matrix gain).
    Parameters: gain (number, vector or matrix), multiply (a one-row gain is a 1 x n matrix).
    Xcos: GAINBLK (Xcos's gain is a scalar or a matrix: a row [1 2 3] is 1 x 3, y = K u,
    which the import writes with ``multiply: true``).
    """

    type_name = "gain"
    category = "math"
    xcos = "GAINBLK"
    parameters = (Param("gain", "matrix", 1.0, "a number, a vector (element-wise) or a "
                                                "matrix (y = K u)"),
                  Param("multiply", "bool", False, "a one-row gain is a 1 x n matrix: "
                                                   "y = K u (one output)"))

    def setup(self, p):
        k = p.gain
        if k.size == 1 or (k.shape[0] == 1 and not p.multiply):
            self.matrix = False
            n = k.size
            self.add_input("u", size=None if n == 1 else n)
            self.add_output("y", size="u")
            self.k = k.reshape(-1) if n > 1 else float(k.reshape(-1)[0])
        else:
            self.matrix = True
            self.add_input("u", size=k.shape[1])
            self.add_output("y", size=k.shape[0])

    def derived(self, p):
        # p.gain stays the (2-D) matrix: one row (element-wise) or y.size rows of u.size
        return {"matrix": self.matrix}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.gain
        v = u.u
        out = y.y
        if p.matrix:
            nc = v.size
            for r in range(out.size):
                acc = 0.0
                for c in range(nc):
                    acc += k[r, c] * v[c]
                out[r] = acc
        elif k.shape[1] == 1:
            for i in range(out.size):
                out[i] = k[0, 0] * v[i]
        else:
            for i in range(out.size):
                out[i] = k[0, i] * v[i]

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        k = p.gain
        if p.matrix:
            D[:, :] = k
        else:
            for i in range(D.shape[0]):
                D[i, i] = k[0, 0] if k.shape[1] == 1 else k[0, i]


class Sum(Block):
    """Sum with signs.

    Equation: y = s_1 u_1 + s_2 u_2 + ... (scalar inputs broadcast to the common size).
    Inputs: u1, u2, ... (one per sign). Outputs: y.
    Parameters: signs (text of + and -, e.g. "+-", or a list like [1, -1]).
    Xcos: SUMMATION / BIGSOM_f (same; Xcos requires equal sizes, blocksim broadcasts size 1).
    """

    type_name = "sum"
    category = "math"
    xcos = "SUMMATION"
    parameters = (Param("signs", "list", ("+", "+"), 'signs of the inputs: "+-+" or [1, -1]'),)

    def setup(self, p):
        raw = p.signs
        if len(raw) == 1 and isinstance(raw[0], str):
            raw = tuple(raw[0].replace(" ", ""))
        signs = []
        for s in raw:
            if s in ("+", 1, 1.0, "1", "+1"):
                signs.append(1.0)
            elif s in ("-", -1, -1.0, "-1"):
                signs.append(-1.0)
            else:
                raise ParameterError("signs", f"each sign must be + or - (or 1/-1), got {s!r}")
        if not signs:
            raise ParameterError("signs", "needs at least one sign")
        self.signs = np.array(signs)
        for i in range(len(signs)):
            self.add_input(f"u{i + 1}")
        self.add_output("y")

    def derived(self, p):
        return {"signs": self.signs}          # one per input, +1.0 or -1.0

    @staticmethod
    def outputs(t, x, z, u, p, y):
        out = y.y
        for i in range(out.size):
            acc = p.signs[0] * bc(u[0], i)
            for j in range(1, len(u)):
                acc = acc + p.signs[j] * bc(u[j], i)
            out[i] = acc

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        col = 0                      # (an input of size 1 is broadcast to every row)
        for j in range(len(u)):
            for i in range(D.shape[0]):
                D[i, col + (i if u[j].size > 1 else 0)] = p.signs[j]
            col += u[j].size


# ---- helpers --------------------------------------------------------------------------------
def _int_entries(raw, name: str, context: dict) -> list[int]:
    """The entries of a ``list`` parameter as integers; an entry may be a context expression."""
    out = []
    for v in raw:
        if isinstance(v, str):
            try:
                v = compile_expression(v, set(context)).evaluate(
                    {k: _as_value(c) for k, c in context.items()})
            except ExpressionError as exc:
                raise ParameterError(name, str(exc)) from None
        if isinstance(v, (bool, np.bool_)) or np.ndim(v) != 0:
            raise ParameterError(name, f"each entry must be an integer, got {v!r}")
        fv = float(v)
        if not fv.is_integer():
            raise ParameterError(name, f"each entry must be an integer, got {v!r}")
        out.append(int(fv))
    return out


def _as_value(v):
    """A context value as the expression language wants it (lists become arrays)."""
    if isinstance(v, (list, tuple)):
        return np.asarray(v, dtype=float)
    return v


class Product(Block):
    """Product and quotient of the inputs, element-wise.

    Equation: y = u_1^{s_1} * u_2^{s_2} * ..., s_i = +1 (multiply, ``*``) or -1 (divide,
    ``/``), element-wise; inputs of size 1 are broadcast to the common size. With a single
    input and the op ``*`` the block multiplies the *elements* of its input together,
    y = u_1[0] * u_1[1] * ... (size 1); with ``/`` it gives 1 / that product.
    Inputs: u1, u2, ... (one per op). Outputs: y, direct feedthrough.
    Parameters: ops: the text of the ops, e.g. ``"*/"`` (u1 / u2), or a list of 1 / -1
    (as Xcos), or a single integer n >= 1: n inputs, all multiplied (n = 1: the product of the
    elements of the one input).
    Events: none. A division by zero gives inf, which the engine reports as a non-finite output.
    Xcos: PRODUCT (same parameter forms, Xcos writes the signs as [1;-1]). Xcos requires the
    inputs to have equal sizes; blocksim broadcasts inputs of size 1.
    """

    type_name = "product"
    category = "math"
    xcos = "PRODUCT"
    parameters = (Param("ops", "list", ("**",), 'per input: "*" multiply or "/" divide, e.g. '
                                                '"*/"; or a list like [1, -1]; or a count n'),)

    def setup(self, p):
        raw = p.ops
        ops: list[float] = []
        if len(raw) == 1 and isinstance(raw[0], str) and raw[0].strip().isdigit():
            raw = (int(raw[0]),)
        if len(raw) == 1 and isinstance(raw[0], str):
            raw = tuple(raw[0].replace(" ", ""))
        if len(raw) == 1 and not isinstance(raw[0], (str, bool)) and \
                isinstance(raw[0], (int, float)) and float(raw[0]).is_integer() and raw[0] >= 1:
            ops = [1.0] * int(raw[0])
        else:
            for s in raw:
                if s in ("*", 1, 1.0, "1", "+1") and not isinstance(s, bool):
                    ops.append(1.0)
                elif s in ("/", -1, -1.0, "-1") and not isinstance(s, bool):
                    ops.append(-1.0)
                else:
                    raise ParameterError("ops", f"each op must be * or / (or 1 / -1), got {s!r}")
        if not ops:
            raise ParameterError("ops", "needs at least one op")
        self.ops = np.array(ops)
        self.reduce = len(ops) == 1
        for i in range(len(ops)):
            self.add_input(f"u{i + 1}")
        self.add_output("y", size=1 if self.reduce else None)

    def derived(self, p):
        return {"ops": self.ops}              # one per input, 1.0 multiply, -1.0 divide

    @staticmethod
    def outputs(t, x, z, u, p, y):
        out = y.y
        if len(u) == 1:                       # the product of the elements of the one input
            v0 = u[0]
            v = 1.0
            for i in range(v0.size):
                v = v * v0[i]
            out[0] = v if p.ops[0] > 0 else _divide(1.0, v)
            return
        for i in range(out.size):
            v = bc(u[0], i)
            if p.ops[0] < 0:
                v = _divide(1.0, v)
            for j in range(1, len(u)):
                if p.ops[j] > 0:
                    v = v * bc(u[j], i)
                else:
                    v = _divide(v, bc(u[j], i))
            out[i] = v


#: the functions of ``mathfn``, in the order of their numbers (``p.function`` in the code)
_MATH_FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp",
                   "log", "log10", "sqrt", "abs", "sign", "square", "floor", "ceil")
(_SIN, _COS, _TAN, _ASIN, _ACOS, _ATAN, _SINH, _COSH, _TANH, _EXP, _LOG, _LOG10, _SQRT, _ABS,
 _SIGN, _SQUARE, _FLOOR, _CEIL) = range(len(_MATH_FUNCTIONS))
#: functions whose jump (sign) or kink (abs) at u = 0 gets a zero-crossing surface
_ZC_FUNCTIONS = ("abs", "sign")


class MathFunction(Block):
    """A mathematical function of the input, element-wise.

    Equation: y = f(u) for f one of sin cos tan asin acos atan sinh cosh tanh exp log (natural)
    log10 sqrt abs sign square (u²) floor ceil. Outside a function's domain (log of a negative
    number, sqrt(-1), asin(2)) the output is nan and the run stops with an error naming the
    block.
    Inputs: u (any size). Outputs: y (same size), direct feedthrough.
    Parameters: function (choice), zero_crossing (bool, default true; only for ``abs`` and
    ``sign``).
    Events: with ``zero_crossing`` and ``function: abs`` or ``sign``, one surface per element
    (u itself); the sign of u is a mode (in ``z``) frozen during each solver step and switched
    at the located crossing, so the solver never sees the kink / jump inside a step:
    y = mode * u (abs), y = mode (sign, so sign(0) is +1 or -1, the mode's side). ``floor``
    and ``ceil`` get no surface: the solver may step over their jumps (use a sample-hold or a
    fine ``max_step`` if that matters).
    Xcos: TrigFun (sin ... tanh), EXPBLK_m (with base e), LOGBLK_f, SQRT, ABS_VALUE and
    SIGNUM (both with zero crossing, as here), POWBLK_f (square = power 2), and the floor /
    ceil rules of INTEGER (which in Xcos can also have zero crossings; here they cannot).
    Xcos spreads these over several blocks; blocksim has one block with a ``function`` choice.
    """

    type_name = "mathfn"
    category = "math"
    xcos = "TrigFun"
    parameters = (
        Param("function", "choice", doc="the function", choices=_MATH_FUNCTIONS),
        Param("zero_crossing", "bool", True, "locate the kink of abs / the jump of sign"),
    )

    def setup(self, p):
        self.zc = bool(p.zero_crossing) and p.function in _ZC_FUNCTIONS
        self.add_input("u")
        self.add_output("y", size="u")

    @property
    def n_zero_crossings(self):
        return self.sizes["u"] if self.zc else 0

    def initial_discrete_state(self, p):
        return np.ones(self.sizes["u"]) if self.zc else np.zeros(0)

    def derived(self, p):
        # the function as its number (a constant of the compiled code); zc: abs / sign with
        # their modes in z
        return {"function": _MATH_FUNCTIONS.index(p.function), "zc": self.zc}

    # numpy's scalar functions, not math's: as Python, math raises where numpy gives nan or
    # inf (log(-1), exp(1000), sin(inf)); compiled, both are the same
    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u
        out = y.y
        n = out.size
        f = p.function
        if p.zc:                      # abs / sign with the modes in z
            if f == _ABS:
                for i in range(n):
                    out[i] = z[i] * v[i]
            else:
                for i in range(n):
                    out[i] = z[i]
            return
        if f == _SIN:
            for i in range(n):
                out[i] = np.sin(v[i])
        elif f == _COS:
            for i in range(n):
                out[i] = np.cos(v[i])
        elif f == _TAN:
            for i in range(n):
                out[i] = np.tan(v[i])
        elif f == _ASIN:
            for i in range(n):
                out[i] = np.arcsin(v[i])
        elif f == _ACOS:
            for i in range(n):
                out[i] = np.arccos(v[i])
        elif f == _ATAN:
            for i in range(n):
                out[i] = np.arctan(v[i])
        elif f == _SINH:
            for i in range(n):
                out[i] = np.sinh(v[i])
        elif f == _COSH:
            for i in range(n):
                out[i] = np.cosh(v[i])
        elif f == _TANH:
            for i in range(n):
                out[i] = np.tanh(v[i])
        elif f == _EXP:
            for i in range(n):
                out[i] = np.exp(v[i])
        elif f == _LOG:
            for i in range(n):
                out[i] = np.log(v[i])
        elif f == _LOG10:
            for i in range(n):
                out[i] = np.log10(v[i])
        elif f == _SQRT:
            for i in range(n):
                out[i] = np.sqrt(v[i])
        elif f == _ABS:
            for i in range(n):
                out[i] = abs(v[i])
        elif f == _SIGN:
            for i in range(n):
                vi = v[i]
                out[i] = 1.0 if vi > 0.0 else (-1.0 if vi < 0.0 else (0.0 if vi == 0.0 else vi))
        elif f == _SQUARE:
            for i in range(n):
                out[i] = v[i] * v[i]
        elif f == _FLOOR:
            for i in range(n):
                out[i] = np.floor(v[i])
        else:
            for i in range(n):
                out[i] = np.ceil(v[i])

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        v = u.u
        for i in range(g.size):
            g[i] = v[i]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if not p.zc:
            return
        v = u.u
        if fresh:
            for i in range(z.size):
                z[i] = -1.0 if v[i] < 0.0 else 1.0
        else:
            for i in range(z.size):
                if crossed[i] != 0:
                    z[i] = float(crossed[i])


class Expression(Block):
    """A mathematical expression of the inputs (and of the diagram's context).

    Equation: y = expr(u1, ..., un), e.g. ``u1 * sin(u2) + k`` with ``k`` from the context.
    Each input is an array (arithmetic is element-wise; an input of size 1 is a one-element
    array, which combines with anything) and ``u1[0]`` is its first element. The language is :mod:`engine.expr` (arithmetic, comparisons
    giving 1/0, ``and``/``or``/``not``, ``a if c else b``, the math functions, ``pi``, ``e``);
    it is parsed, never ``eval``-ed.
    Inputs: u1 .. un (n = ``inputs``; inherited sizes). Outputs: y (``size``), direct
    feedthrough.
    Parameters: inputs (n >= 1), expr (text), size (output size, default 1; a scalar result is
    broadcast), zero_crossing (bool, default false).
    Events: with ``zero_crossing: true`` every discontinuous operator (comparison, ``abs``,
    ``sign``, ``min``, ``max``, the condition of ``a if c else b``) becomes a surface; its branch
    is a mode kept in ``z``, frozen during each solver step and switched at the located root (so
    ``abs(u1)`` integrates as exactly as a smooth function). At the start and after events every
    mode is set from the sign of its surface (0 counts as positive); at a located crossing the
    crossed modes take the crossing's direction. Each surface must be a scalar: with vector
    inputs index them (``abs(u1[0])``). ``floor``/``ceil``/``round`` get no surface.
    Xcos: EXPRESSION (same idea: one surface per discontinuous operator when zero crossing is
    on). Xcos's expressions are Scilab text (``u1^2``, ``%pi``) and the inputs are scalars;
    blocksim's are Python-like (``u1**2``, ``pi``), inputs may be vectors, and zero crossing
    defaults to off (Xcos: on).
    """

    type_name = "expression"
    category = "math"
    xcos = "EXPRESSION"
    parameters = (
        Param("inputs", "int", 1, "number of inputs u1 .. un", min=1),
        Param("expr", "expr", doc="expression in u1 .. un and context names, e.g. u1*sin(u2)"),
        Param("size", "int", 1, "output size", min=1),
        Param("zero_crossing", "bool", False, "locate the switching of comparisons, abs, "
                                              "sign, min, max"),
    )

    def setup(self, p):
        self.in_names = [f"u{i + 1}" for i in range(p.inputs)]
        allowed = set(self.context) | set(self.in_names)
        try:
            self.expr = compile_expression(p.expr, allowed, zero_crossing=p.zero_crossing)
        except ExpressionError as exc:
            raise ParameterError("expr", str(exc)) from None
        for n in self.in_names:
            self.add_input(n)
        self.add_output("y", size=p.size)
        self.zc = bool(p.zero_crossing)
        self.env = {k: _as_value(self.context[k]) for k in self.expr.names
                    if k not in self.in_names}

    @property
    def n_zero_crossings(self):
        return self.expr.n_surfaces if self.zc else 0

    def check_sizes(self):
        # try the parsed expression once on zeros: a result of the wrong size, an index out
        # of range or a vector surface gets a message naming it before the run starts
        env = dict(self.env)
        env.update({n: np.zeros(self.sizes[n]) for n in self.in_names})
        try:
            with np.errstate(all="ignore"):
                z = self.initial_discrete_state(self.params)
                y = self.expr.evaluate(env, z if self.zc else None)
                if self.zc:
                    s = [0.0] * self.expr.n_surfaces
                    self.expr.evaluate(env, z, s)
                    for g in s:
                        if np.size(g) != 1:
                            raise ValueError(f"a surface has {np.size(g)} values")
        except ExpressionError as exc:
            return str(exc)
        except (ValueError, TypeError) as exc:
            if self.zc:
                return ("with zero_crossing every discontinuous operator must act on scalars "
                        f"(index vector inputs, e.g. abs(u1[0])): {exc}")
            return f"cannot evaluate the expression: {exc}"
        n = np.size(y)
        if n not in (1, self.sizes["y"]):
            return (f"the expression gives {n} values, the output has size {self.sizes['y']} "
                    "(set the parameter 'size')")
        built = self._build()
        if isinstance(built, str):
            return built
        return None

    def initial_discrete_state(self, p):
        return np.ones(self.expr.n_surfaces) if self.zc else np.zeros(0)

    # the compute functions: the expression translated to source (engine.diagram.expr), the
    # inputs read as u.u1[i], the context values as data, p.ctx[k] (never literals in the
    # source: a sweep of a context value changes numbers, not code)
    def _build(self):
        """``(Functions, ctx vector)`` for the resolved sizes, or a message why not."""
        key = tuple(sorted(self.sizes.items()))
        cached = getattr(self, "_built", None)
        if cached is not None and cached[0] == key:
            return cached[1]
        ctx = context_kernel_names(self.env, "ctx")
        if ctx is None:
            bad = sorted(k for k, v in self.env.items()
                         if context_kernel_names({k: v}, "ctx") is None)
            built = (f"the context value '{bad[0]}' is not a number or a vector of numbers, "
                     "which the expression block cannot use")
        else:
            names, vec = ctx
            for n in self.in_names:
                names[n] = KernelName(f"u.{n}[{{i}}]", self.sizes[n])
            tr = translate_expression(self.expr, names)
            fns = None if tr is None else expression_functions(
                tr, self.sizes["y"], ("y.y[{i}] = _v",), "expression", self.zc)
            built = ((fns, vec) if fns is not None else
                     f"the expression '{self.expr.text}' cannot be compiled with inputs of "
                     f"sizes {[self.sizes[n] for n in self.in_names]}")
        self._built = (key, built)
        return built

    def _built_or_raise(self):
        built = self._build()
        if isinstance(built, str):
            raise ParameterError("expr", built)
        return built

    def functions(self):
        return self._built_or_raise()[0]

    def derived(self, p):
        return {"ctx": self._built_or_raise()[1]}


def _sizes_param(raw, name: str, context: dict) -> tuple[int | None, list[int | None]]:
    """``sizes`` of mux / demux: one entry n -> (n, [None]*n); a list -> (len, sizes)."""
    vals = _int_entries(raw, name, context)
    if not vals:
        raise ParameterError(name, "needs a count or a list of sizes")
    if len(vals) == 1:
        if vals[0] < 1:
            raise ParameterError(name, f"the number of ports must be >= 1, got {vals[0]}")
        return vals[0], [None] * vals[0]
    out = []
    for v in vals:
        if v == 0:
            raise ParameterError(name, "a size must be >= 1 (or -1 for an inherited size)")
        out.append(v if v > 0 else None)
    return len(vals), out


class Mux(Block):
    """Multiplexer: concatenates its inputs into one vector.

    Equation: y = [u1; u2; ...; un].
    Inputs: u1 .. un. Outputs: y (size: the sum of the input sizes), direct feedthrough.
    Parameters: sizes: a count n (n inputs, each of inherited size) or a list of the input
    sizes, e.g. [2, 1, 3]; -1 in the list means "inherited". A one-entry list [n] is read as
    the count n, as Xcos reads a scalar. Entries may be context names.
    Events: none.
    Xcos: MUX (same parameter; Xcos's distinct negative sizes -1, -2 constrain inherited sizes
    to be equal or not, blocksim's -1 only means inherited).
    """

    type_name = "mux"
    category = "math"
    xcos = "MUX"
    parameters = (Param("sizes", "list", (2,), "number of inputs, or the list of input sizes"),)

    def setup(self, p):
        n, sizes = _sizes_param(p.sizes, "sizes", self.context)
        self.in_names = [f"u{i + 1}" for i in range(n)]
        for name, s in zip(self.in_names, sizes):
            self.add_input(name, size=s)
        names = self.in_names

        def total(known):
            vals = [known.get(k) for k in names]
            return None if any(v is None for v in vals) else sum(vals)
        self.add_output("y", size=total)

    def check_sizes(self):
        return None

    @staticmethod
    def outputs(t, x, z, u, p, y):
        out = y.y
        k = 0
        for j in range(len(u)):
            v = u[j]
            for i in range(v.size):
                out[k] = v[i]
                k += 1


class Demux(Block):
    """Demultiplexer: splits its input vector into parts.

    Equation: [y1; y2; ...; yn] = u.
    Inputs: u (size: the sum of the output sizes; inherited with a count).
    Outputs: y1 .. yn, direct feedthrough.
    Parameters: sizes: a count n (n equal parts of the inherited input: its size must be a
    multiple of n) or a list of the output sizes, e.g. [2, 1]. A one-entry list [n] is read as
    the count n (as Xcos reads a scalar). Entries may be context names.
    Events: none.
    Xcos: DEMUX (same parameter; with a scalar, Xcos leaves the output sizes to be inferred
    and needs them known elsewhere; blocksim splits the input into equal parts).
    """

    type_name = "demux"
    category = "math"
    xcos = "DEMUX"
    parameters = (Param("sizes", "list", (2,), "number of outputs, or the list of output "
                                               "sizes"),)

    def setup(self, p):
        n, sizes = _sizes_param(p.sizes, "sizes", self.context)
        if any(s is None for s in sizes) and not all(s is None for s in sizes):
            raise ParameterError("sizes", "with a list, every output size must be given "
                                          "(>= 1)")
        self.n = n
        self.equal = sizes[0] is None
        if self.equal:
            self.add_input("u")
            part = lambda known, n=n: (None if known.get("u") is None  # noqa: E731
                                       else max(known["u"] // n, 1))
            for i in range(n):
                self.add_output(f"y{i + 1}", size=part)
        else:
            self.add_input("u", size=sum(sizes))
            for i, s in enumerate(sizes):
                self.add_output(f"y{i + 1}", size=s)

    def check_sizes(self):
        if self.equal and self.sizes["u"] % self.n:
            return (f"the input has size {self.sizes['u']}, which does not split into "
                    f"{self.n} equal parts")
        return None

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u
        k = 0
        for j in range(len(y)):
            out = y[j]
            for i in range(out.size):
                out[i] = v[k]
                k += 1

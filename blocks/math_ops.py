"""Math: gain, sum, product, math functions, expression, mux, demux."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.errors import ExpressionError, ParameterError
from blocksim.engine.diagram.expr import KernelName, compile_expression, context_kernel_names, expression_kernel, translate_expression
from blocksim.engine.block.kernels import Kernel, bc


# ---- kernels (engine/kernels.py) -------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _divide(a, b):
    """a / b with numpy's semantics (inf or nan for b = 0, as the interpreted arrays)."""
    return a / b


def _gain_outputs(t, x, z, u, p, y):
    # p = the gain: one number, or one per element
    u0 = u[0]
    y0 = y[0]
    for i in range(y0.size):
        y0[i] = bc(p, i) * u0[i]


def _gain_matrix_outputs(t, x, z, u, p, y):
    # p = the matrix, row by row (y.size rows, u.size columns)
    u0 = u[0]
    y0 = y[0]
    nc = u0.size
    for r in range(y0.size):
        acc = 0.0
        for c in range(nc):
            acc += p[r * nc + c] * u0[c]
        y0[r] = acc


def _sum_outputs(t, x, z, u, p, y):
    # p = the signs, one per input
    y0 = y[0]
    for i in range(y0.size):
        acc = p[0] * bc(u[0], i)
        for j in range(1, len(u)):
            acc = acc + p[j] * bc(u[j], i)
        y0[i] = acc


def _product_outputs(t, x, z, u, p, y):
    # p = the ops, one per input (1: multiply, -1: divide)
    y0 = y[0]
    for i in range(y0.size):
        v = bc(u[0], i)
        if p[0] < 0:
            v = _divide(1.0, v)
        for j in range(1, len(u)):
            if p[j] > 0:
                v = v * bc(u[j], i)
            else:
                v = _divide(v, bc(u[j], i))
        y0[i] = v


def _product_reduce_outputs(t, x, z, u, p, y):
    # one input: the product of its elements (or 1 / it)
    u0 = u[0]
    v = 1.0
    for i in range(u0.size):
        v = v * u0[i]
    y[0][0] = v if p[0] > 0 else _divide(1.0, v)


def _mathfn_outputs(t, x, z, u, p, y):
    # p = [index of the function in _MATH_FUNCTIONS, 1 with zero crossings]
    u0 = u[0]
    y0 = y[0]
    n = y0.size
    f = int(p[0])
    if p[1] != 0.0:               # abs / sign with the modes in z
        if f == 13:
            for i in range(n):
                y0[i] = z[i] * u0[i]
        else:
            for i in range(n):
                y0[i] = z[i]
        return
    if f == 0:
        for i in range(n):
            y0[i] = math.sin(u0[i])
    elif f == 1:
        for i in range(n):
            y0[i] = math.cos(u0[i])
    elif f == 2:
        for i in range(n):
            y0[i] = math.tan(u0[i])
    elif f == 3:
        for i in range(n):
            y0[i] = math.asin(u0[i])
    elif f == 4:
        for i in range(n):
            y0[i] = math.acos(u0[i])
    elif f == 5:
        for i in range(n):
            y0[i] = math.atan(u0[i])
    elif f == 6:
        for i in range(n):
            y0[i] = math.sinh(u0[i])
    elif f == 7:
        for i in range(n):
            y0[i] = math.cosh(u0[i])
    elif f == 8:
        for i in range(n):
            y0[i] = math.tanh(u0[i])
    elif f == 9:
        for i in range(n):
            y0[i] = math.exp(u0[i])
    elif f == 10:
        for i in range(n):
            y0[i] = math.log(u0[i])
    elif f == 11:
        for i in range(n):
            y0[i] = math.log10(u0[i])
    elif f == 12:
        for i in range(n):
            y0[i] = math.sqrt(u0[i])
    elif f == 13:
        for i in range(n):
            y0[i] = abs(u0[i])
    elif f == 14:
        for i in range(n):
            v = u0[i]
            y0[i] = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else (0.0 if v == 0.0 else v))
    elif f == 15:
        for i in range(n):
            y0[i] = u0[i] * u0[i]
    elif f == 16:
        for i in range(n):
            y0[i] = np.floor(u0[i])
    else:
        for i in range(n):
            y0[i] = np.ceil(u0[i])


def _mathfn_zero_crossings(t, x, z, u, p, g):
    u0 = u[0]
    for i in range(g.size):
        g[i] = u0[i]


def _mathfn_select_modes(t, x, z, u, p, crossed, fresh):
    u0 = u[0]
    if fresh:
        for i in range(z.size):
            z[i] = -1.0 if u0[i] < 0.0 else 1.0
    else:
        for i in range(z.size):
            if crossed[i] != 0:
                z[i] = float(crossed[i])


def _mux_outputs(t, x, z, u, p, y):
    y0 = y[0]
    k = 0
    for j in range(len(u)):
        uj = u[j]
        for i in range(uj.size):
            y0[k] = uj[i]
            k += 1


def _demux_outputs(t, x, z, u, p, y):
    u0 = u[0]
    k = 0
    for j in range(len(y)):
        yj = y[j]
        for i in range(yj.size):
            yj[i] = u0[k]
            k += 1


class Gain(Block):
    """Gain.

    Equation: y = gain * u (element-wise for a scalar or vector gain; matrix product for a
    matrix gain, y = K u).
    Inputs: u. Outputs: y (size of u, or the number of rows of a matrix gain).
    Parameters: gain (number, vector or matrix).
    Xcos: GAINBLK (same).
    """

    type_name = "gain"
    category = "math"
    xcos = "GAINBLK"
    parameters = (Param("gain", "matrix", 1.0, "a number, a vector (element-wise) or a "
                                                "matrix (y = K u)"),)

    def setup(self, p):
        k = p.gain
        if k.size == 1 or k.shape[0] == 1:
            self.matrix = False
            n = k.size
            self.add_input("u", size=None if n == 1 else n)
            self.add_output("y", size="u")
            self.k = k.reshape(-1) if n > 1 else float(k.reshape(-1)[0])
        else:
            self.matrix = True
            self.add_input("u", size=k.shape[1])
            self.add_output("y", size=k.shape[0])

    def outputs(self, t, x, z, u, p):
        if self.matrix:
            return (p.gain @ u[0],)
        k = p.gain.reshape(-1)
        return ((k[0] if k.size == 1 else k) * u[0],)

    def kernel(self):
        return Kernel(outputs=_gain_matrix_outputs if self.matrix else _gain_outputs)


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

    def outputs(self, t, x, z, u, p):
        y = self.signs[0] * u[0]
        for s, v in zip(self.signs[1:], u[1:]):
            y = y + s * v
        return (fit(y, self.sizes["y"]),)

    def kernel(self):
        return Kernel(outputs=_sum_outputs)

    def kernel_params(self, p):
        return self.signs.astype(float)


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

    def outputs(self, t, x, z, u, p):
        if self.reduce:
            v = np.prod(u[0])
            return (np.array([v if self.ops[0] > 0 else 1.0 / v]),)
        y = u[0] if self.ops[0] > 0 else 1.0 / u[0]
        for s, v in zip(self.ops[1:], u[1:]):
            y = y * v if s > 0 else y / v
        return (fit(y, self.sizes["y"]),)

    def kernel(self):
        return Kernel(outputs=_product_reduce_outputs if self.reduce else _product_outputs)

    def kernel_params(self, p):
        return self.ops.astype(float)


_MATH_FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
    "atan": np.arctan, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh, "exp": np.exp,
    "log": np.log, "log10": np.log10, "sqrt": np.sqrt, "abs": np.abs, "sign": np.sign,
    "square": np.square, "floor": np.floor, "ceil": np.ceil,
}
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
        Param("function", "choice", doc="the function", choices=tuple(_MATH_FUNCTIONS)),
        Param("zero_crossing", "bool", True, "locate the kink of abs / the jump of sign"),
    )

    def setup(self, p):
        self.fn = _MATH_FUNCTIONS[p.function]
        self.zc = bool(p.zero_crossing) and p.function in _ZC_FUNCTIONS
        self.add_input("u")
        self.add_output("y", size="u")

    @property
    def n_zero_crossings(self):
        return self.sizes["u"] if self.zc else 0

    def initial_discrete_state(self, p):
        return np.ones(self.sizes["u"]) if self.zc else np.zeros(0)

    def outputs(self, t, x, z, u, p):
        if self.zc:
            return ((z * u[0]) if p.function == "abs" else z.copy(),)
        return (self.fn(u[0]),)

    def zero_crossings(self, t, x, z, u, p):
        return np.array(u[0], dtype=float)

    def select_modes(self, t, x, z, u, p, crossed):
        if not self.zc:
            return z
        if crossed is None:
            return np.where(u[0] < 0, -1.0, 1.0)
        return np.where(crossed != 0, crossed, z).astype(float)

    def kernel(self):
        if self.zc:
            return Kernel(outputs=_mathfn_outputs, zero_crossings=_mathfn_zero_crossings,
                          select_modes=_mathfn_select_modes)
        return Kernel(outputs=_mathfn_outputs)

    def kernel_params(self, p):
        return np.array([float(list(_MATH_FUNCTIONS).index(p.function)),
                         1.0 if self.zc else 0.0])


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
        # try the expression once on zeros: catches a result of the wrong size and vector
        # surfaces before the run starts
        u = tuple(np.zeros(self.sizes[n]) for n in self.in_names)
        try:
            with np.errstate(all="ignore"):
                z = self.initial_discrete_state(self.params)
                y = self._value(u, z)
                if self.zc:
                    for g in self._surfaces(u, z):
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
        return None

    def initial_discrete_state(self, p):
        return np.ones(self.expr.n_surfaces) if self.zc else np.zeros(0)

    def _env(self, u):
        env = dict(self.env)
        for n, v in zip(self.in_names, u):
            env[n] = v
        return env

    def _surfaces(self, u, z):
        """The surfaces with modes ``z`` (``None``: the true switching functions)."""
        s = [0.0] * self.expr.n_surfaces   # a list: a surface may come out as a 1-element array
        self.expr.evaluate(self._env(u), z, s)
        return s

    def _value(self, u, z):
        return self.expr.evaluate(self._env(u), z if self.zc else None)

    def outputs(self, t, x, z, u, p):
        return (fit(self._value(u, z), self.sizes["y"]),)

    def zero_crossings(self, t, x, z, u, p):
        return np.array([np.ravel(g)[0] for g in self._surfaces(u, z)], dtype=float)

    def select_modes(self, t, x, z, u, p, crossed):
        if not self.zc:
            return z
        if crossed is None:   # every branch from the true sign of its switching function
            s = np.array([np.ravel(g)[0] for g in self._surfaces(u, None)], dtype=float)
            return np.where(s < 0, -1.0, 1.0)
        return np.where(crossed != 0, crossed, z).astype(float)

    # the compiled engine: the expression translated; context values are data in p
    def _kernel_layout(self):
        env = {k: v for k, v in self.env.items() if k not in self.in_names}
        ctx = context_kernel_names(env, 0)
        if ctx is None:
            return None
        names, vals = ctx
        for k, n in enumerate(self.in_names):
            names[n] = KernelName(f"u[{k}][{{i}}]", self.sizes[n])
        return names, vals

    def kernel(self):
        lay = self._kernel_layout()
        if lay is None:
            return None
        tr = translate_expression(self.expr, lay[0])
        if tr is None:
            return None
        return expression_kernel(tr, self.sizes["y"], ("y[0][{i}] = _v",), "expression",
                                 self.zc)

    def kernel_params(self, p):
        lay = self._kernel_layout()
        return np.concatenate(lay[1]) if lay and lay[1] else np.zeros(0)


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

    def outputs(self, t, x, z, u, p):
        return (np.concatenate(u),)

    def kernel(self):
        return Kernel(outputs=_mux_outputs)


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
        self.cuts = None if self.equal else np.cumsum(sizes)[:-1]

    def check_sizes(self):
        if self.equal and self.sizes["u"] % self.n:
            return (f"the input has size {self.sizes['u']}, which does not split into "
                    f"{self.n} equal parts")
        return None

    def outputs(self, t, x, z, u, p):
        if self.equal:
            return tuple(np.split(u[0], self.n))
        return tuple(np.split(u[0], self.cuts))

    def kernel(self):
        return Kernel(outputs=_demux_outputs)

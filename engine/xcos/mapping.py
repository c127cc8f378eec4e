"""Which blocksim block each Xcos block becomes (the table of docs/xcos.md is generated from
:data:`MAPPERS`).

A mapper reads an Xcos block (its ``exprs``: the Scilab text of its dialog, translated by
:mod:`engine.xcos.scilab`; or, where the text cannot be translated, the values Xcos computed
into its model) and returns a :class:`Mapped`: the blocksim type, its parameters, and which
blocksim port each Xcos port (by its number) becomes. A block it cannot represent faithfully
raises :class:`Unmapped` with the reason; the importer then lists every such block and
imports nothing.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.xcosfile import XBlock


class Unmapped(Exception):
    pass


@dataclass
class Mapped:
    type: str
    params: dict = field(default_factory=dict)
    inputs: list = field(default_factory=list)      # blocksim input port of Xcos input k+1
    outputs: list = field(default_factory=list)
    ev_inputs: list = field(default_factory=list)
    ev_outputs: list = field(default_factory=list)
    notes: list = field(default_factory=list)


@dataclass(frozen=True)
class Rule:
    fn: Callable
    blocksim: str       # the blocksim type(s), for the table
    how: str            # parameters and what differs, for the table


MAPPERS: dict[str, Rule] = {}

#: Blocks the importer handles structurally (not a block of the YAML diagram)
STRUCTURAL = {
    "EVTDLY_c": "fed back to itself (through CLKSPLIT_f): a `clock` (period: the delay, "
                "offset: the initial event); fed by a clock (period P, offset o) and without "
                "an initial event: a `clock` (P, o + delay); otherwise not mapped",
    "END_c": "an `end` at the first activation of its event input: its own event fed back "
             "(its final simulation time), or a clock's first tick; anything else: not mapped",
    "SPLIT_f": "dissolved: a data link with several targets",
    "CLKSPLIT_f": "dissolved: an activation link with several targets",
    "SUPER_f": "a subsystem file (its blocks, its IN_f/OUT_f as ports); the context names it "
               "reads are passed as parameters",
    "DSUPER": "a masked superblock: a subsystem file whose parameters are the mask's (their "
              "values, Scilab text of the parent's context, at the use) and the parent's context",
    "IN_f": "an input port of the subsystem (its number: the port number)",
    "OUT_f": "an output port of the subsystem",
    "CLKINV_f": "an event input of the subsystem",
    "CLKOUTV_f": "an event output of the subsystem",
    "TOWS_c": "recorded signals: `record: {on: <its clock>, signals: {<variable name>: ...}}`",
    "CSCOPE": "recorded signal (named after the block) on its clock",
    "CMSCOPE": "recorded signals, one per input, on its clock",
    "AFFICH_m": "recorded signal on its clock",
}


def rule(*guis: str, blocksim: str, how: str):
    def deco(fn):
        for g in guis:
            MAPPERS[g] = Rule(fn, blocksim, how)
        return fn
    return deco


class Params:
    """Reads a block's dialog values: Scilab text translated, else the model's number."""

    #: the names a parameter may use (the context's, a mask's); None: any. A text that uses
    #: another name takes Xcos's value (as when it is not translated)
    known: set | None = None

    def __init__(self, b: XBlock, rename: dict):
        self.b = b
        self.rename = rename
        self.notes: list[str] = []

    def unknown_names(self, txt: str) -> set:
        if self.known is None:
            return set()
        try:
            names = scilab.names_in(scilab.parse_value(txt))
        except scilab.ScilabSyntaxError:
            return set()
        return {n for n in names if not n.startswith("%")} - set(self.known)

    def text(self, i: int, default: str | None = None) -> str:
        ex = self.b.exprs or []
        if i < len(ex):
            return ex[i]
        if default is None:
            raise Unmapped(f"its dialog has {len(ex)} values, expected at least {i + 1}")
        return default

    def value(self, i: int, fallback=None, what: str = ""):
        txt = self.text(i, None if fallback is None else "")
        if txt.strip():
            try:
                unknown = self.unknown_names(txt)
                if unknown:
                    raise scilab.ScilabSyntaxError(
                        f"{', '.join(sorted(unknown))} not defined by a context blocksim "
                        "translates")
                return scilab.to_value(txt, self.rename)
            except scilab.ScilabSyntaxError as exc:
                if fallback is None:
                    raise Unmapped(f"parameter {i + 1} {txt!r}: {exc}") from None
                self.notes.append(f"{what or 'parameter ' + str(i + 1)} {txt!r} is not "
                                  f"translated ({exc}): Xcos's value is used")
        if fallback is None:
            raise Unmapped(f"parameter {i + 1} is empty")
        return _plain(fallback)

    def number(self, i: int, fallback=None) -> float:
        v = self.value(i, fallback)
        if isinstance(v, (int, float)):
            return v
        try:
            return float(scilab.to_value(self.text(i)))
        except (scilab.ScilabSyntaxError, TypeError, ValueError):
            if fallback is not None:
                return float(np.asarray(fallback).flatten()[0])
            raise Unmapped(f"parameter {i + 1} {self.text(i)!r} must be a number here") \
                from None

    def flag(self, i: int, default: int = 0) -> int:
        try:
            txt = self.text(i, str(default))
            v = scilab.to_value(txt) if txt.strip() else default
            return int(float(v))
        except (scilab.ScilabSyntaxError, TypeError, ValueError):
            raise Unmapped(f"parameter {i + 1} {self.text(i)!r} must be a number") from None


def _plain(v):
    a = np.asarray(v, dtype=float)
    if a.ndim == 0 or a.size == 1:
        x = float(a.flatten()[0])
        return int(x) if x.is_integer() and abs(x) < 1e15 else x
    if a.ndim == 2 and min(a.shape) > 1:
        return [[_plain(x) for x in row] for row in a]
    return [_plain(x) for x in a.flatten()]


def _io(n_in: int, n_out: int, names_in=None, names_out=None):
    ins = names_in or (["u"] if n_in == 1 else [f"u{k + 1}" for k in range(n_in)])
    outs = names_out or (["y"] if n_out == 1 else [f"y{k + 1}" for k in range(n_out)])
    return ins, outs


def _n(b: XBlock, kind: str) -> int:
    return len(b.port_list(kind))


# ---- sources -------------------------------------------------------------------------------
@rule("CONST_m", "CONST", "CONST_f", blocksim="constant", how="value")
def _const(b, P):
    opar = b.values.get("objectsParameters")
    fb = b.real("realParameters")
    if opar and opar[0] == "list" and opar[1] and opar[1][0][0] == "double":
        fb = opar[1][0][1]
    return Mapped("constant", {"value": P.value(0, fb)}, [], ["y"])


@rule("GENSIN_f", blocksim="sine", how="amplitude, frequency (rad/s), phase")
def _sine(b, P):
    r = b.real("realParameters")
    return Mapped("sine", {"amplitude": P.value(0, r[0:1]), "frequency": P.value(1, r[1:2]),
                           "phase": P.value(2, r[2:3])}, [], ["y"])


@rule("TIME_f", blocksim="time", how="")
def _time(b, P):
    return Mapped("time", {}, [], ["y"])


@rule("RAMP", blocksim="ramp", how="slope, start, initial")
def _ramp(b, P):
    r = b.real("realParameters")
    return Mapped("ramp", {"slope": P.value(0, r[0:1]), "start": P.number(1, r[1:2]),
                           "initial": P.value(2, r[2:3])}, [], ["y"])


@rule("STEP_FUNCTION", blocksim="step", how="time, before, after (the inner STEP block's dialog)")
def _step(b, P):
    inner = [x for x in (b.child.blocks if b.child else []) if x.gui == "STEP"]
    if len(inner) != 1:
        raise Unmapped("a STEP_FUNCTION without its inner STEP block")
    s = inner[0]
    Q = Params(s, P.rename)
    Q.known = P.known
    r = s.real("realParameters")
    m = Mapped("step", {"time": Q.number(0, _step_time(s)),
                        "before": _vector(Q.value(1, r[:len(r) // 2] if len(r) else [0])),
                        "after": _vector(Q.value(2, r[len(r) // 2:] if len(r) else [1]))},
               [], ["y"])
    P.notes.extend(Q.notes)
    return m


def _vector(v):
    """A dialog's "vec" value: a matrix read as its elements, column by column (Scilab's
    v(:), as STEP stores it)."""
    if isinstance(v, list) and v and isinstance(v[0], list):
        return [x for col in zip(*v) for x in col]
    return v


def _step_time(s: XBlock):
    # STEP's firing (its first event) is its step time
    for p in s.port_list("evout"):
        if p.initial is not None:
            return [p.initial]
    return [1.0]


# ---- math ----------------------------------------------------------------------------------
@rule("GAINBLK", "GAIN_f", "GAINBLK_f", blocksim="gain", how="gain (a matrix K: y = K u)")
def _gain(b, P):
    r = b.real("realParameters")
    noted = len(P.notes)
    k = P.value(0, r)
    ins, outs = b.port_list("in"), b.port_list("out")
    m, q = (ins[0].size if ins else None), (outs[0].size if outs else None)
    if len(P.notes) > noted and m and q and m * q == r.size > 1:
        # Xcos's value is K(:), column-major: the ports' sizes give its shape
        k = [[_plain(x) for x in row] for row in r.reshape((q, m), order="F")]
    elif isinstance(k, list) and k and not isinstance(k[0], list) and len(k) > 1:
        # a vector (the translator reads [1 2 3] and [1;2;3] alike): Xcos's gain is a
        # matrix, a row or a column as its ports' sizes say
        if m == 1 and q == len(k):
            k = [[x] for x in k]
        elif m == len(k) and q == 1:
            k = [k]
    params = {"gain": k}
    if isinstance(k, list) and len(k) == 1 and isinstance(k[0], list) and len(k[0]) > 1:
        params["multiply"] = True          # one row: y = K u, one output
    return Mapped("gain", params, ["u"], ["y"])


def _signs_of(v, n):
    if isinstance(v, list):
        return v
    if isinstance(v, (int, float)):
        if v == 1 and n == 1:
            raise Unmapped("a one-input sum (of its input's elements) is not mapped")
        return [1] * int(v)
    raise Unmapped(f"signs {v!r} must be numbers")


@rule("SUMMATION", "BIGSOM_f", "SUM_f", blocksim="sum",
      how="signs (SUMMATION's datatype and saturation must be the defaults); BIGSOM_f weights "
          "other than 1/-1 give an expression (a weighted sum)")
def _sum(b, P):
    n = _n(b, "in")
    if b.gui == "SUM_f":
        signs = [1] * n
    elif b.gui == "SUMMATION" and b.exprs and len(b.exprs) >= 2:
        if P.flag(0, 1) != 1:
            raise Unmapped("only datatype 1 (double) is mapped")
        if len(b.exprs) > 2 and P.flag(2, 0) != 0:
            raise Unmapped("saturation on overflow is not mapped")
        signs = _signs_of(P.value(1, b.ints("integerParameters")), n)
    else:
        fb = b.real("realParameters") if b.gui == "BIGSOM_f" else b.ints("integerParameters")
        signs = _signs_of(P.value(0, fb), n)
    if len(signs) != n:
        raise Unmapped(f"{len(signs)} signs for {n} inputs")
    ins = [f"u{k + 1}" for k in range(n)]
    if all(s_ in (1, -1) for s_ in signs):
        return Mapped("sum", {"signs": signs}, ins, ["y"])
    # BIGSOM_f's weights are any numbers (or context expressions): a weighted sum
    expr = " + ".join(f"({w}) * u{k + 1}" for k, w in enumerate(signs))
    return Mapped("expression", {"inputs": n, "expr": expr}, ins, ["y"])


@rule("PRODUCT", "PROD_f", blocksim="product", how="ops (1 multiply, -1 divide)")
def _product(b, P):
    n = _n(b, "in")
    if b.gui == "PROD_f":
        ops = [1] * n
    else:
        v = P.value(0, b.ints("integerParameters"))
        ops = v if isinstance(v, list) else ([1] * int(v) if isinstance(v, (int, float))
                                             else None)
        if ops is None:
            raise Unmapped(f"ops {v!r} must be numbers")
    if len(ops) != n:
        raise Unmapped(f"{len(ops)} ops for {n} inputs")
    return Mapped("product", {"ops": ops}, [f"u{k + 1}" for k in range(n)], ["y"])


_TRIG = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh")


@rule("TrigFun", blocksim="mathfn", how="function (sin, cos, tan, asin, ..., tanh)")
def _trig(b, P):
    f = P.text(0).strip().strip('"').strip("'")
    if f not in _TRIG:
        raise Unmapped(f"function {f!r} is not mapped")
    return Mapped("mathfn", {"function": f}, ["u"], ["y"])


@rule("ABS_VALUE", blocksim="mathfn", how="function abs, zero crossing")
def _abs(b, P):
    return Mapped("mathfn", {"function": "abs", "zero_crossing": P.flag(0, 1) != 0},
                  ["u"], ["y"])


@rule("SIGNUM", blocksim="mathfn", how="function sign, zero crossing")
def _sign(b, P):
    return Mapped("mathfn", {"function": "sign", "zero_crossing": P.flag(0, 1) != 0},
                  ["u"], ["y"])


@rule("POWBLK_f", blocksim="expression", how="y = u1 ** a")
def _pow(b, P):
    a = P.value(0, b.real("realParameters") if b.real("realParameters").size else
                b.ints("integerParameters"))
    return Mapped("expression", {"inputs": 1, "expr": f"u1 ** ({a})"}, ["u1"], ["y"])


@rule("SINBLK_f", "COSBLK_f", "TANBLK_f", "ABSBLK_f", "SQRT", blocksim="mathfn",
      how="sin, cos, tan, abs (no zero crossing, as ABSBLK_f), sqrt (SQRT: datatype 1)")
def _fn_blocks(b, P):
    f = {"SINBLK_f": "sin", "COSBLK_f": "cos", "TANBLK_f": "tan", "ABSBLK_f": "abs",
         "SQRT": "sqrt"}[b.gui]
    if b.gui == "SQRT" and P.flag(0, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")
    params = {"function": f}
    if f == "abs":
        params["zero_crossing"] = False
    return Mapped("mathfn", params, ["u"], ["y"])


@rule("INVBLK", blocksim="expression", how="y = 1 / u1")
def _inv(b, P):
    return Mapped("expression", {"inputs": 1, "expr": "1 / u1"}, ["u1"], ["y"])


@rule("EXPBLK_m", blocksim="expression", how="y = a ** u1 (the base a)")
def _expblk(b, P):
    a = P.value(0, b.real("realParameters"))
    return Mapped("expression", {"inputs": 1, "expr": f"({a}) ** u1"}, ["u1"], ["y"])


@rule("LOGBLK_f", blocksim="expression", how="y = log(u1) / log(a) (the base a)")
def _logblk(b, P):
    a = P.value(0, b.real("realParameters"))
    return Mapped("expression", {"inputs": 1, "expr": f"log(u1) / log({a})"}, ["u1"], ["y"])


@rule("EXPRESSION", blocksim="expression",
      how="the Scilab expression translated (u1..un, context names), zero crossing")
def _expression(b, P):
    n = P.flag(0, 1)
    if n < 1:
        raise Unmapped("number of inputs must be at least 1")
    text = P.text(1)
    rename = dict(P.rename)
    if n == 1:
        rename.setdefault("u", "u1")
    try:
        expr = scilab.to_text(scilab.parse(text), rename)
    except scilab.ScilabSyntaxError as exc:
        raise Unmapped(f"expression {text!r}: {exc}") from None
    return Mapped("expression", {"inputs": n, "expr": expr,
                                 "zero_crossing": P.flag(2, 1) != 0},
                  [f"u{k + 1}" for k in range(n)], ["y"])


@rule("MUX", blocksim="mux", how="sizes (a count or the list of input sizes)")
def _mux(b, P):
    n = _n(b, "in")
    v = P.value(0, b.ints("integerParameters"))
    return Mapped("mux", {"sizes": v if isinstance(v, list) else [v]},
                  [f"u{k + 1}" for k in range(n)], ["y"])


@rule("DEMUX", blocksim="demux", how="sizes (a count or the list of output sizes)")
def _demux(b, P):
    n = _n(b, "out")
    v = P.value(0, b.ints("integerParameters"))
    return Mapped("demux", {"sizes": v if isinstance(v, list) else [v]},
                  ["u"], [f"y{k + 1}" for k in range(n)])


_REL = {0: "==", 1: "!=", 2: "<", 3: "<=", 4: ">", 5: ">="}


@rule("RELATIONALOP", blocksim="expression",
      how="u1 OP u2 (0 ==, 1 ~=, 2 <, 3 <=, 4 >, 5 >=), zero crossing")
def _rel(b, P):
    op = P.flag(0, 2)
    if op not in _REL:
        raise Unmapped(f"operator {op} is not one of 0..5")
    if len(b.exprs or []) > 2 and P.flag(2, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")
    return Mapped("expression", {"inputs": 2, "expr": f"u1 {_REL[op]} u2",
                                 "zero_crossing": P.flag(1, 0) != 0}, ["u1", "u2"], ["y"])


@rule("LOGICAL_OP", blocksim="expression",
      how="AND, OR, NAND, NOR, XOR of n >= 2 inputs, NOT of 1 (an input > 0 is true; 1/0 out; "
          "no zero crossing, as in Xcos)")
def _logical(b, P):
    n = P.flag(0, 2)
    op = P.flag(1, 0)
    if len(b.exprs or []) > 2 and P.flag(2, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")
    if len(b.exprs or []) > 3 and P.flag(3, 0) != 0:
        raise Unmapped("the bitwise rule is not mapped")
    terms = [f"(u{k + 1} > 0)" for k in range(n)]
    if op == 5:
        if n != 1:
            raise Unmapped("NOT takes one input")
        expr = "1 if u1 <= 0 else 0"
    elif n < 2:
        raise Unmapped(f"operator {op} over the elements of one input is not mapped")
    elif op in (0, 2):
        expr = f"1 if {' and '.join(terms)} else 0"
        expr = expr if op == 0 else f"1 - ({expr})"
    elif op in (1, 3):
        expr = f"1 if {' or '.join(terms)} else 0"
        expr = expr if op == 1 else f"1 - ({expr})"
    elif op == 4:
        expr = f"({' + '.join(terms)}) % 2"
    else:
        raise Unmapped(f"operator {op} is not one of 0..5")
    return Mapped("expression", {"inputs": n, "expr": expr},
                  [f"u{k + 1}" for k in range(n)], ["y"])


_SW = {0: ">=", 1: ">", 2: "!="}


@rule("SWITCH2_m", blocksim="expression",
      how="u1 if u2 RULE a else u3 (rule 0 >=, 1 >, 2 ~=), zero crossing")
def _switch2(b, P):
    if P.flag(0, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")
    rule_ = P.flag(1, 2)
    if rule_ not in _SW:
        raise Unmapped(f"rule {rule_} is not one of 0, 1, 2")
    a = P.value(2, b.real("realParameters"))
    return Mapped("expression", {"inputs": 3, "expr": f"u1 if u2 {_SW[rule_]} ({a}) else u3",
                                 "zero_crossing": P.flag(3, 1) != 0},
                  ["u1", "u2", "u3"], ["y"])


# ---- nonlinear ----------------------------------------------------------------------------
@rule("SATURATION", blocksim="saturation", how="upper, lower, zero crossing")
def _sat(b, P):
    r = b.real("realParameters")
    return Mapped("saturation", {"upper": P.value(0, r[0:1]), "lower": P.value(1, r[1:2]),
                                 "zero_crossing": P.flag(2, 1) != 0}, ["u"], ["y"])


@rule("DEADBAND", blocksim="deadzone", how="upper (end), lower (start), zero crossing")
def _dead(b, P):
    r = b.real("realParameters")
    return Mapped("deadzone", {"upper": P.value(0, r[0:1]), "lower": P.value(1, r[1:2]),
                               "zero_crossing": P.flag(2, 1) != 0}, ["u"], ["y"])


# ---- continuous ---------------------------------------------------------------------------
@rule("INTEGRAL_m", blocksim="integrator",
      how="initial, reset (re-initialization: input 2 and the event input), limits, upper, lower")
def _integral_m(b, P):
    reinit = P.flag(1, 0) != 0
    satur = P.flag(2, 0) != 0
    params = {"initial": P.value(0, b.real("state"))}
    if satur:
        r = b.real("realParameters")
        params.update(limits=True, upper=P.value(3, r[:len(r) // 2]),
                      lower=P.value(4, r[len(r) // 2:]))
    ins = ["u"]
    evin = []
    if reinit:
        params["reset"] = True
        ins.append("x0")
        evin = ["reset"]
    return Mapped("integrator", params, ins, ["y"], evin)


@rule("INTEGRAL_f", blocksim="integrator", how="initial")
def _integral_f(b, P):
    return Mapped("integrator", {"initial": P.value(0, b.real("state"))}, ["u"], ["y"])


@rule("CLSS", blocksim="state_space", how="A, B, C, D, x0")
def _clss(b, P):
    params = {}
    for i, k in enumerate(("A", "B", "C", "D", "x0")):
        params[k] = P.value(i)
        if params[k] == [] and k == "D":
            params[k] = 0
    if params["A"] == []:
        raise Unmapped("a CLSS without states (A = []) is not mapped")
    return Mapped("state_space", params, ["u"], ["y"])


@rule("CLR", blocksim="transfer_function",
      how="num, den: polynomials in s expanded to coefficients (else the state space Xcos built)")
def _clr(b, P):
    try:
        num = _poly(scilab.parse(P.text(0)), "s")
        den = _poly(scilab.parse(P.text(1)), "s")
    except (scilab.ScilabSyntaxError, _NotPoly) as exc:
        P.notes.append(f"num/den {P.text(0)!r} / {P.text(1)!r} not expanded ({exc}): the "
                       "state space Xcos computed is used")
        return _clr_as_ss(b)
    while len(num) > 1 and num[-1] == 0:
        num.pop()
    while len(den) > 1 and den[-1] == 0:
        den.pop()
    if len(num) > len(den):
        raise Unmapped("an improper transfer function (num of higher degree than den)")
    return Mapped("transfer_function", {"num": [_plain(c) for c in reversed(num)],
                                        "den": [_plain(c) for c in reversed(den)]},
                  ["u"], ["y"])


def _clr_as_ss(b):
    n = b.real("state").size
    r = b.real("realParameters")
    if r.size != n * n + 2 * n + 1:
        raise Unmapped("its model parameters are not [A(:); B; C; D]")
    A = r[:n * n].reshape((n, n), order="F")
    B = r[n * n:n * n + n].reshape((n, 1))
    C = r[n * n + n:n * n + 2 * n].reshape((1, n))
    D = r[-1]
    if n == 0:
        return Mapped("gain", {"gain": _plain(D)}, ["u"], ["y"])
    return Mapped("state_space", {"A": _plain(A) if n > 1 else [[_plain(A)]],
                                  "B": [[_plain(x)] for x in B.flatten()],
                                  "C": [[_plain(x) for x in C.flatten()]], "D": _plain(D),
                                  "x0": _plain(b.real("state"))}, ["u"], ["y"])


class _NotPoly(Exception):
    pass


def _poly(n: scilab.Node, var: str) -> list:
    """Coefficients (ascending powers) of a polynomial written in Scilab, numbers only."""
    k = n.kind
    if k == "num":
        return [n.value]
    if k == "name":
        if n.value == var:
            return [0.0, 1.0]
        if n.value == "%pi":
            return [np.pi]
        raise _NotPoly(f"name '{n.value}'")
    if k == "matrix" and len(n.args) == 1 and len(n.args[0]) == 1:
        return _poly(n.args[0][0], var)
    if k == "un" and n.value in "-+":
        p = _poly(n.args[0], var)
        return [-c for c in p] if n.value == "-" else p
    if k == "bin":
        a = _poly(n.args[0], var)
        if n.value == "**":
            e = _poly(n.args[1], var)
            if len(e) != 1 or not float(e[0]).is_integer() or not 0 <= e[0] <= 50:
                raise _NotPoly("a power that is not a small integer")
            out = [1.0]
            for _ in range(int(e[0])):
                out = list(np.polynomial.polynomial.polymul(out, a))
            return out
        b = _poly(n.args[1], var)
        if n.value in "+-":
            m = max(len(a), len(b))
            a = a + [0.0] * (m - len(a))
            b = b + [0.0] * (m - len(b))
            return [x + y if n.value == "+" else x - y for x, y in zip(a, b)]
        if n.value == "*":
            return list(np.polynomial.polynomial.polymul(a, b))
        if n.value == "/" and len(b) == 1 and b[0] != 0:
            return [x / b[0] for x in a]
    raise _NotPoly(f"'{n.kind}' is not a polynomial operation")


# ---- discrete and delays -------------------------------------------------------------------

@rule("DLSS", blocksim="discrete_state_space", how="A, B, C, D, x0 (output then update, at "
      "its activations)")
def _dlss(b, P):
    params = {}
    for i, k in enumerate(("A", "B", "C", "D", "x0")):
        params[k] = P.value(i)
        if params[k] == [] and k == "D":
            params[k] = 0
    if params["A"] == []:
        raise Unmapped("a DLSS without states (A = []) is not mapped")
    for k in ("A", "B", "C"):          # a scalar or a row where a matrix is read
        if not isinstance(params[k], list):
            params[k] = [[params[k]]]
        elif params[k] and not isinstance(params[k][0], list):
            params[k] = [params[k]] if k != "B" else [[v] for v in params[k]]
    return Mapped("discrete_state_space", params, ["u"], ["y"], ["in"])


@rule("DLR", blocksim="discrete_transfer_function",
      how="num, den: polynomials in z expanded to coefficients (the same realisation as "
          "Xcos's); else, or with a nonzero initial state, a `discrete_state_space` of the "
          "state space Xcos computed (its model: A, B, C, D, x0)")
def _dlr(b, P):
    try:
        num = _poly(scilab.parse(P.text(0)), "z")
        den = _poly(scilab.parse(P.text(1)), "z")
    except (scilab.ScilabSyntaxError, _NotPoly) as exc:
        P.notes.append(f"num/den {P.text(0)!r} / {P.text(1)!r} not expanded ({exc}): the "
                       "state space Xcos computed is used")
        return _dlr_as_ss(b, P)
    while len(num) > 1 and num[-1] == 0:
        num.pop()
    while len(den) > 1 and den[-1] == 0:
        den.pop()
    if len(num) > len(den):
        raise Unmapped("an improper transfer function (num of higher degree than den)")
    if np.any(b.real("dState") != 0) or not any(den):
        return _dlr_as_ss(b, P)
    return Mapped("discrete_transfer_function",
                  {"num": [_plain(c) for c in reversed(num)],
                   "den": [_plain(c) for c in reversed(den)]}, ["u"], ["y"], ["in"])


def _dlr_as_ss(b, P):
    n = b.real("dState").size
    r = b.real("realParameters")
    if n == 0 or r.size != n * n + 2 * n + 1:
        raise Unmapped("its model parameters are not [A(:); B; C; D] of a state space")
    A = r[:n * n].reshape((n, n), order="F")
    B = r[n * n:n * n + n].reshape((n, 1))
    C = r[n * n + n:n * n + 2 * n].reshape((1, n))
    P.notes.append(f"num/den {P.text(0, '')!r} / {P.text(1, '')!r}: the state space Xcos "
                   "computed is used")
    return Mapped("discrete_state_space",
                  {"A": [[_plain(x) for x in row] for row in A],
                   "B": [[_plain(x)] for x in B.flatten()],
                   "C": [[_plain(x) for x in C.flatten()]], "D": _plain(r[-1]),
                   "x0": _plain(b.real("dState"))}, ["u"], ["y"], ["in"])

@rule("SAMPHOLD_m", blocksim="samphold", how="")
def _samphold(b, P):
    return Mapped("samphold", {}, ["u"], ["y"], ["in"])


@rule("DOLLAR_m", "DOLLAR", "DOLLAR_f", blocksim="unit_delay",
      how="initial (with its event input; the inheriting form is not mapped)")
def _dollar(b, P):
    if len(b.exprs or []) > 1 and P.flag(1, 0) != 0:
        raise Unmapped("the inheriting form (no event input) is not mapped")
    if not b.port_list("evin"):
        raise Unmapped("a unit delay without an event input is not mapped")
    return Mapped("unit_delay", {"initial": P.value(0, b.real("dState"))}, ["u"], ["y"], ["in"])


@rule("GENSQR_f", blocksim="square_wave", how="Amplitude (its output flips at each activation)")
def _gensqr(b, P):
    if not b.port_list("evin"):
        raise Unmapped("a square wave without an event input is not mapped")
    return Mapped("square_wave", {"amplitude": P.value(0, b.real("dState"))}, [], ["y"],
                  ["in"])


@rule("SampleCLK", blocksim="clock", how="period (sample time), offset; sample_clock: true")
def _sampleclk(b, P):
    r = b.real("realParameters")
    return Mapped("clock", {"period": P.value(0, r[0:1]), "offset": P.value(1, r[1:2]),
                            "sample_clock": True}, [], [], [], ["out"])


@rule("CLOCK_c", blocksim="clock", how="period, offset (init time) of its inner EVTDLY_c")
def _clock_c(b, P):
    inner = [x for x in (b.child.blocks if b.child else []) if x.gui == "EVTDLY_c"]
    if len(inner) != 1:
        raise Unmapped("a CLOCK_c without its inner EVTDLY_c")
    e = inner[0]
    Q = Params(e, P.rename)
    Q.known = P.known
    r = e.real("realParameters")
    m = Mapped("clock", {"period": Q.value(0, r[0:1]), "offset": Q.value(1, r[1:2])},
               [], [], [], ["out"])
    P.notes.extend(Q.notes)
    return m


@rule("EVTGEN_f", blocksim="event", how="time (the event time)")
def _evtgen(b, P):
    fb = [p.initial for p in b.port_list("evout") if p.initial is not None] or [0.0]
    return Mapped("event", {"time": P.number(0, fb)}, [], [], [], ["out"])


@rule("TIME_DELAY", blocksim="time_delay", how="delay, initial (the buffer size is not needed)")
def _time_delay(b, P):
    r = b.real("realParameters")
    return Mapped("time_delay", {"delay": P.value(0, r[0:1]), "initial": P.value(1, r[1:2])},
                  ["u"], ["y"])


@rule("VARIABLE_DELAY", blocksim="variable_delay",
      how="max_delay, initial (inputs: u, then the delay)")
def _variable_delay(b, P):
    r = b.real("realParameters")
    return Mapped("variable_delay", {"max_delay": P.value(0, r[0:1]),
                                     "initial": P.value(1, r[1:2])}, ["u", "delay"], ["y"])


def yaml_value(v) -> str:
    """A parameter value as YAML flow text blocksim's reader reads back to the same value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v == float("inf"):
            return "inf"
        if v == float("-inf"):
            return "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(yaml_value(x) for x in v) + "]"
    raise TypeError(type(v))

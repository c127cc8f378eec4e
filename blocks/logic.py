"""Integers and logic (Xcos's Integer palette): type conversion with Xcos's overflow rules,
integer sums and products, bit operations, truth tables and flip-flops.

blocksim's signals are doubles; an integer-typed signal is a double holding an integer value
of its type's range (exact: every int32 and uint32 is a double). The integer blocks declare
their type and do what Xcos's C code does with that type: its wrap-around on overflow (the
C casts of convert.c, summation_i8n.c, ...), saturation or an error, and its bit
arithmetic. An error on overflow stops the run: the block's output is NaN, which the engine
reports naming the block (Xcos prints "overflow error" and stops).
"""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.helpers import helper
from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError

#: Xcos's datatypes (its dialogs' numbers: 1 double, 3 int32, 4 int16, 5 int8, 6 uint32,
#: 7 uint16, 8 uint8) -> (bits, signed)
TYPES = {"double": (0, True), "int32": (32, True), "int16": (16, True), "int8": (8, True),
         "uint32": (32, False), "uint16": (16, False), "uint8": (8, False)}
INT_TYPES = tuple(k for k in TYPES if k != "double")
XCOS_TYPES = {1: "double", 2: "double", 3: "int32", 4: "int16", 5: "int8", 6: "uint32",
              7: "uint16", 8: "uint8"}
RULES = ("wrap", "saturate", "error")


@helper
def wrap(v, bits, signed):
    """The integer ``v`` (a double) cast to a C integer of ``bits`` bits: modulo 2**bits,
    into the signed or unsigned range (what the C casts of Xcos's blocks give)."""
    m = 2.0 ** bits
    r = v - math.floor(v / m) * m
    if signed and r >= m / 2.0:
        r -= m
    return r


@helper
def type_range(bits, signed):
    m = 2.0 ** bits
    return (-m / 2.0, m / 2.0 - 1.0) if signed else (0.0, m - 1.0)


@helper
def convert_value(v, from_bits, to_bits, to_signed, rule):
    """One value converted as Xcos's convert.c does (bits 0: double)."""
    if to_bits == 0:
        return v
    lo, hi = type_range(to_bits, to_signed)
    if rule == 1:                               # saturate
        if v > hi:
            return hi
        if v < lo:
            return lo
        return float(int(v))
    if rule == 2:                               # error
        if v > hi or v < lo:
            return np.nan
        return float(int(v))
    k = 2.0 ** to_bits                          # nothing: convert.c's wrap-around
    w = v - float(int(v / k)) * k
    if to_signed:
        if abs(w) > k / 2.0 - 1.0:
            h = k / 2.0
            if w >= 0:
                w = -h + abs(w - float(int(w / h)) * h)
            else:
                w = -(-h + abs(w - float(int(w / h)) * h))
        return float(int(w))
    return wrap(float(int(w)), to_bits, False)


def _type(name: str) -> tuple[int, bool]:
    return TYPES[name]


class IntConvert(Block):
    """Type conversion with Xcos's overflow rules.

    Equation: y = the input converted from ``input_type`` to ``output_type``: to a double,
    exactly; to an integer type, truncated toward zero and, out of the type's range,
    ``wrap`` (Xcos's "nothing": its C arithmetic, convert.c), ``saturate`` (the range's
    bound) or ``error`` (the run stops, naming the block).
    Inputs: u. Outputs: y (same size).
    Parameters: input_type, output_type (double, int8, int16, int32, uint8, uint16,
    uint32), overflow.
    Xcos: CONVERT (its types 1 double, 3 int32, 4 int16, 5 int8, 6 uint32, 7 uint16, 8
    uint8; "Do on overflow" 0 nothing, 1 saturate, 2 error).
    """

    type_name = "int_convert"
    category = "integer"
    xcos = "CONVERT"
    parameters = (
        Param("input_type", "choice", "double", "input type", choices=tuple(TYPES)),
        Param("output_type", "choice", "int8", "output type", choices=tuple(TYPES)),
        Param("overflow", "choice", "wrap", "out of range", choices=RULES),
    )

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u")
        self._k = (_type(p.input_type), _type(p.output_type), RULES.index(p.overflow),
                   p.input_type == p.output_type)

    def derived(self, p):
        (fb, _), (tb, ts), rule, same = self._k
        return {"from_bits": fb, "to_bits": tb, "to_signed": ts, "rule": rule, "same": same}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            if p.same:
                y.y[i] = u.u[i]
            else:
                y.y[i] = convert_value(u.u[i], p.from_bits, p.to_bits, p.to_signed, p.rule)


def _int_params(default="int8"):
    return (Param("datatype", "choice", default, "the integer type", choices=INT_TYPES),)


class _IntBlock(Block):
    def _bits(self, p):
        bits, signed = _type(p.datatype)
        return {"bits": bits, "signed": signed}


class IntSum(_IntBlock):
    """Sum with signs of integer inputs.

    Equation: y = sum of s_k u_k, computed exactly, then on overflow ``wrap`` (Xcos's
    "nothing": C's wrap-around), ``saturate`` or ``error``; one input: the sum of its
    elements.
    Inputs: u1 ... u<n>. Outputs: y. Parameters: signs (+1/-1 per input), datatype, overflow.
    Xcos: SUMMATION with an integer datatype (summation_i8n.c, ..._i8s.c, ..._i8e.c).
    """

    type_name = "int_sum"
    category = "integer"
    xcos = "SUMMATION"
    parameters = (Param("signs", "list", [1, 1], "+1 or -1 per input"),) + _int_params() + (
        Param("overflow", "choice", "wrap", "out of range", choices=RULES),)

    def setup(self, p):
        signs = [int(s) for s in p.signs]
        if any(s not in (1, -1) for s in signs):
            raise ParameterError("signs", f"must be +1 or -1, got {list(p.signs)}")
        self._signs = np.array(signs, dtype=float)
        for k in range(len(signs)):
            self.add_input(f"u{k + 1}")
        self.add_output("y", size=(lambda s: 1) if len(signs) == 1 else None)

    def derived(self, p):
        return {**self._bits(p), "sign": self._signs, "rule": RULES.index(p.overflow)}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        lo, hi = type_range(p.bits, p.signed)
        n = len(u)
        if n == 1:
            acc = 0.0
            for j in range(u[0].size):
                acc = wrap(acc + u[0][j], p.bits, p.signed) if p.rule == 0 else acc + u[0][j]
            y.y[0] = _overflow(acc, lo, hi, p.bits, p.signed, p.rule)
            return
        for j in range(y.y.size):
            acc = 0.0
            for k in range(n):
                acc += p.sign[k] * u[k][j]
            y.y[j] = _overflow(acc, lo, hi, p.bits, p.signed, p.rule)


@helper
def _overflow(v, lo, hi, bits, signed, rule):
    if v < lo or v > hi:
        if rule == 0:
            return wrap(v, bits, signed)
        if rule == 1:
            return lo if v < lo else hi
        return np.nan
    return v


class IntProduct(_IntBlock):
    """Product of two integer scalars with an overflow rule.

    Equation: y = u1 u2, then on overflow ``wrap``, ``saturate`` or ``error``.
    Inputs: u1, u2 (size 1). Outputs: y (size 1). Parameters: datatype, overflow.
    Xcos: INTMUL (an integer matrix product; blocksim takes its 1 x 1 case).
    """

    type_name = "int_product"
    category = "integer"
    xcos = "INTMUL"
    parameters = _int_params() + (Param("overflow", "choice", "wrap", "out of range",
                                        choices=RULES),)

    def setup(self, p):
        self.add_input("u1", size=1)
        self.add_input("u2", size=1)
        self.add_output("y", size=1)

    def derived(self, p):
        return {**self._bits(p), "rule": RULES.index(p.overflow)}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        lo, hi = type_range(p.bits, p.signed)
        y.y[0] = _overflow(u.u1[0] * u.u2[0], lo, hi, p.bits, p.signed, p.rule)


@helper
def _to_unsigned(v, bits):
    return v if v >= 0 else v + 2.0 ** bits


@helper
def _from_unsigned(r, bits, signed):
    return wrap(r, bits, signed)


class BitOp(_IntBlock):
    """Set or clear one bit of an integer.

    Equation: y = u with bit ``bit`` (0: the least significant) set to 1 (``set``) or 0
    (``clear``), in the two's complement of the datatype.
    Inputs: u. Outputs: y (same size). Parameters: op (set, clear), datatype, bit.
    Xcos: BITSET / BITCLEAR (bit_set_8.c: u | 2^bit; bit_clear_8.c: u & ~2^bit).
    """

    type_name = "bit_op"
    category = "integer"
    xcos = "BITSET"
    parameters = (Param("op", "choice", "set", "set or clear the bit",
                        choices=("set", "clear")),) + _int_params() + (
        Param("bit", "int", 0, "index of the bit (0: least significant)", min=0, max=31),)

    def setup(self, p):
        if p.bit >= _type(p.datatype)[0]:
            raise ParameterError("bit", f"must be below {_type(p.datatype)[0]} for {p.datatype}")
        self.add_input("u")
        self.add_output("y", size="u")

    def derived(self, p):
        return {**self._bits(p), "set": p.op == "set"}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        b = 1 << p.bit
        for i in range(y.y.size):
            r = int(_to_unsigned(u.u[i], p.bits))
            r = (r | b) if p.set else (r & ~b)
            y.y[i] = _from_unsigned(float(r), p.bits, p.signed)


class ExtractBits(_IntBlock):
    """Extract a field of bits of an integer.

    Equation: m = u's two's complement with the bits outside ``lo`` .. ``hi`` cleared (0
    is the least significant), read in the type; with ``shift``, y = m >> lo (C's shift
    on the type: arithmetic for a signed one), else y = m.
    Inputs: u (size 1). Outputs: y (size 1). Parameters: datatype, lo, hi, shift.
    Xcos: EXTRACTBITS (extract_bit_8_UH0.c and the others: its upper half, lower half,
    range from the MSB, range to the LSB and range of bits are such fields; its "Treat
    Bit Field as an Integer" is ``shift``).
    """

    type_name = "extract_bits"
    category = "integer"
    xcos = "EXTRACTBITS"
    parameters = _int_params() + (
        Param("lo", "int", 0, "lowest bit of the field", min=0, max=31),
        Param("hi", "int", 0, "highest bit of the field", min=0, max=31),
        Param("shift", "bool", False, "move the field down to bit 0"),
    )

    def setup(self, p):
        n = _type(p.datatype)[0]
        if not 0 <= p.lo <= p.hi < n:
            raise ParameterError("hi", f"the bits {p.lo}..{p.hi} are not within 0..{n - 1}")
        self.add_input("u", size=1)
        self.add_output("y", size=1)

    def derived(self, p):
        return self._bits(p)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        mask = 0
        for b in range(p.lo, p.hi + 1):
            mask |= 1 << b
        m = _from_unsigned(float(int(_to_unsigned(u.u[0], p.bits)) & mask), p.bits,
                           p.signed)
        y.y[0] = math.floor(m / 2.0 ** p.lo) if p.shift else m


class IntShift(_IntBlock):
    """Shift or rotate the bits of an integer.

    Equation: n > 0: u << n (``arithmetic``) or rotated left by n (``circular``); n < 0:
    u >> -n, C's shift on the type (arithmetic for a signed type), or rotated right.
    Inputs: u. Outputs: y (same size). Parameters: datatype, n, kind.
    Xcos: SHIFT (shift_8_LA.c, shift_8_RA.c, shift_8_LC.c, shift_8_RC.c).
    """

    type_name = "int_shift"
    category = "integer"
    xcos = "SHIFT"
    parameters = _int_params() + (
        Param("n", "int", 1, "bits to shift left (negative: right)", min=-31, max=31),
        Param("kind", "choice", "arithmetic", "shift or rotate",
              choices=("arithmetic", "circular")),
    )

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size="u")

    def derived(self, p):
        return {**self._bits(p), "circular": p.kind == "circular"}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        top = 1 << (p.bits - 1)
        full = (1 << p.bits) - 1
        for i in range(y.y.size):
            v = u.u[i]
            if not p.circular:
                if p.n >= 0:
                    y.y[i] = wrap(v * 2.0 ** p.n, p.bits, p.signed)
                else:
                    y.y[i] = math.floor(v / 2.0 ** (-p.n))   # >> on the type
                continue
            r = int(_to_unsigned(v, p.bits))
            if p.n >= 0:
                for _ in range(p.n):
                    r = ((r << 1) & full) | (1 if r & top else 0)
            else:
                for _ in range(-p.n):
                    r = (r >> 1) | (top if r & 1 else 0)
            y.y[i] = _from_unsigned(float(r), p.bits, p.signed)


class LogicTable(Block):
    """Truth table: outputs looked up from which inputs are positive.

    Equation: k = sum over inputs i of (u_i > 0) 2^(i-1) (the first input is the least
    significant bit); output j is table[k, j].
    Inputs: u1 ... u<n> (size 1 each). Outputs: y1 ... y<m>.
    Parameters: table (2^n rows, m columns), inherit (no event input: activated with the
    blocks driving it).
    Events: event input ``in`` unless inherit.
    Xcos: LOGIC (logic.c; its "Accepts Inherited Events"). At its initialisation Xcos sets
    every output to the first input (flag 6); blocksim's outputs start at 0.
    """

    type_name = "logic_table"
    category = "integer"
    xcos = "LOGIC"
    parameters = (
        Param("table", "matrix", doc="the outputs: one row per input combination"),
        Param("inherit", "bool", False, "no event input"),
    )

    def setup(self, p):
        tab = np.asarray(p.table, dtype=float)
        rows, m = tab.shape
        n = int(round(math.log2(rows))) if rows > 0 else -1
        if rows < 2 or 2 ** n != rows:
            raise ParameterError("table", f"must have 2^n rows for n inputs, got {rows}")
        for k in range(n):
            self.add_input(f"u{k + 1}", size=1)
        for j in range(m):
            self.add_output(f"y{j + 1}", size=1)
        if not p.inherit:
            self.add_event_input("in")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = 0
        for i in range(len(u)):
            if u[i][0] > 0:
                k += 1 << i
        for j in range(len(y)):
            y[j][0] = p.table[k, j]


class JKFlipFlop(Block):
    """JK flip-flop, clocked on the falling edges of a signal.

    Equation: at a falling edge of clk (clk from > 0 to <= 0, as Xcos's EDGETRIGGER -1
    tests it against the value at the activation before), Q becomes: Q (J = K = 0), 0
    (J = 0, K = 1), 1 (J = 1, K = 0), not Q (J = K = 1); between edges Q holds. nQ = not Q.
    Inputs: J, clk, K (size 1 each; a value > 0 is true). Outputs: Q, nQ (1 or 0).
    Parameters: initial (Q before the first edge: 0 or 1).
    Events: none: activated with the blocks driving its inputs, which must be discrete.
    Xcos: JKFLIPFLOP (a superblock: EDGE_TRIGGER, a LOGIC truth table and a DOLLAR_m; the
    same outputs, int8 in Xcos).
    """

    type_name = "jk_flipflop"
    category = "integer"
    xcos = "JKFLIPFLOP"
    parameters = (Param("initial", "int", 0, "Q before the first edge", min=0, max=1),)

    def setup(self, p):
        for n in ("J", "clk", "K"):
            self.add_input(n, size=1)
        self.add_output("Q", size=1)
        self.add_output("nQ", size=1)

    def initial_discrete_state(self, p):
        return np.array([float(p.initial), 0.0])      # Q, clk at the activation before

    def initial_outputs(self, p):
        return [np.array([float(p.initial)]), np.array([1.0 - p.initial])]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        q = z[0]
        prev, c = z[1], u.clk[0]
        if (prev > 0.0 and c <= 0.0) or (prev >= 0.0 and c < 0.0):     # a falling edge
            j, k = u.J[0] > 0.0, u.K[0] > 0.0
            if j and k:
                q = 1.0 - q
            elif j:
                q = 1.0
            elif k:
                q = 0.0
        y.Q[0] = q
        y.nQ[0] = 1.0 - q

    @staticmethod
    def update(t, x, z, u, p, fired):
        q = z[0]
        prev, c = z[1], u.clk[0]
        if (prev > 0.0 and c <= 0.0) or (prev >= 0.0 and c < 0.0):
            j, k = u.J[0] > 0.0, u.K[0] > 0.0
            if j and k:
                q = 1.0 - q
            elif j:
                q = 1.0
            elif k:
                q = 0.0
        z[0] = q
        z[1] = c


class SRFlipFlop(Block):
    """SR flip-flop.

    Equation: at each activation, Q becomes 1 (S true, R false), 0 (R true, S false), holds
    (both false) or is 0 (both true: Xcos's table); nQ = not Q, except nQ = 0 too when both
    are true.
    Inputs: S, R (size 1 each; > 0 is true). Outputs: Q, nQ.
    Parameters: initial (Q before the first activation).
    Events: none: activated with the blocks driving its inputs.
    Xcos: SRFLIPFLOP (a superblock: a LOGIC truth table [0 1;1 0;1 0;1 0;0 1;0 1;0 0;0 0]
    on (S, R, Q) and a DOLLAR_m holding Q).
    """

    type_name = "sr_flipflop"
    category = "integer"
    xcos = "SRFLIPFLOP"
    parameters = (Param("initial", "int", 0, "Q before the first activation", min=0, max=1),)
    #: LOGIC's table, rows by (S + 2 Q_old + 4 R)? (the index: the first input least
    #: significant); columns Q, nQ
    TABLE = np.array([[0, 1], [1, 0], [1, 0], [1, 0], [0, 1], [0, 1], [0, 0], [0, 0]],
                     dtype=float)

    def setup(self, p):
        self.add_input("S", size=1)
        self.add_input("R", size=1)
        self.add_output("Q", size=1)
        self.add_output("nQ", size=1)

    def initial_discrete_state(self, p):
        return np.array([float(p.initial)])

    def initial_outputs(self, p):
        return [np.array([float(p.initial)]), np.array([1.0 - p.initial])]

    def derived(self, p):
        return {"table": self.TABLE}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = (1 if z[0] > 0.0 else 0) + (2 if u.S[0] > 0.0 else 0) + (4 if u.R[0] > 0.0 else 0)
        y.Q[0] = p.table[k, 0]
        y.nQ[0] = p.table[k, 1]

    @staticmethod
    def update(t, x, z, u, p, fired):
        k = (1 if z[0] > 0.0 else 0) + (2 if u.S[0] > 0.0 else 0) + (4 if u.R[0] > 0.0 else 0)
        z[0] = p.table[k, 0]

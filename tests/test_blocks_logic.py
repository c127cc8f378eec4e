"""The integer palette (blocks/logic.py): Xcos's conversions and overflow rules, bit
operations, truth tables and flip-flops, against values worked out by hand from Xcos's C
code (convert.c, bit_set_8.c, shift_8_LC.c, ...), as Python and compiled."""
import math

import numpy as np
import pytest

from blocksim.blocks.logic import (BitOp, ExtractBits, IntConvert, IntProduct, IntShift,
                                   IntSum, JKFlipFlop, LogicTable, SRFlipFlop)
from blocksim.engine.testing import call_outputs, call_update, instantiate

BOTH = pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=pytest.mark.slow)],
                               ids=["python", "compiled"])
_Z = np.zeros(0)


def _y(blk, p, *u, compiled, z=None):
    return call_outputs(blk, p, *(np.array(v, dtype=float) for v in u), z=z,
                        compiled=compiled)


@BOTH
def test_convert_wraps_saturates_and_stops_as_xcos(compiled):
    cases = [
        (("double", "int8", "wrap"), [215, -41, 127.5, 3.7, -3.7, 300, -129],
         [-41, -41, 0, 3, -3, 44, 127]),
        (("double", "int8", "saturate"), [215, -300, 3.7, -3.7], [127, -128, 3, -3]),
        (("double", "uint8", "wrap"), [-3, 256, 300.9, 255], [253, 0, 44, 255]),
        (("double", "uint8", "saturate"), [-3, 256, 7.9], [0, 255, 7]),
        (("int8", "uint8", "wrap"), [-3, 100], [253, 100]),
        (("int16", "int8", "wrap"), [300, -300, 127], [44, -44, 127]),
        (("int8", "double", "wrap"), [-41], [-41]),
        (("double", "int16", "error"), [40000, 5.5], [math.nan, 5]),
    ]
    for (a, b, rule), u, want in cases:
        blk, p = instantiate(IntConvert, {"u": len(u), "y": len(u)}, input_type=a,
                             output_type=b, overflow=rule)
        got = _y(blk, p, u, compiled=compiled)[0]
        assert np.array_equal(got, np.array(want, dtype=float), equal_nan=True), (a, b, rule)


@BOTH
def test_integer_sums_and_products_overflow_by_their_rule(compiled):
    blk, p = instantiate(IntSum, {"u1": 2, "u2": 2, "y": 2}, signs=[1, -1], datatype="int8")
    assert _y(blk, p, [100, -100], [-100, 100], compiled=compiled)[0].tolist() == [-56, 56]
    blk, p = instantiate(IntSum, {"u1": 1, "u2": 1, "y": 1}, signs=[1, 1], datatype="uint8",
                         overflow="saturate")
    assert _y(blk, p, [200], [100], compiled=compiled)[0].tolist() == [255]
    blk, p = instantiate(IntProduct, datatype="uint8")
    assert _y(blk, p, [100], [3], compiled=compiled)[0].tolist() == [44]
    blk, p = instantiate(IntProduct, datatype="int8", overflow="error")
    assert math.isnan(_y(blk, p, [100], [3], compiled=compiled)[0][0])


@BOTH
def test_bits_and_shifts_in_twos_complement(compiled):
    blk, p = instantiate(BitOp, {"u": 1, "y": 1}, op="set", datatype="int8", bit=7)
    assert _y(blk, p, [37], compiled=compiled)[0].tolist() == [37 - 128]
    blk, p = instantiate(BitOp, {"u": 1, "y": 1}, op="clear", datatype="int8", bit=5)
    assert _y(blk, p, [37], compiled=compiled)[0].tolist() == [5]
    blk, p = instantiate(ExtractBits, datatype="int8", lo=4, hi=7, shift=True)
    assert _y(blk, p, [-41], compiled=compiled)[0].tolist() == [-3]    # 0xD7 & 0xF0 >> 4
    blk, p = instantiate(ExtractBits, datatype="uint8", lo=2, hi=4, shift=True)
    assert _y(blk, p, [37], compiled=compiled)[0].tolist() == [1]      # 0b00100101
    blk, p = instantiate(IntShift, {"u": 2, "y": 2}, datatype="int8", n=-2)
    assert _y(blk, p, [-41, 37], compiled=compiled)[0].tolist() == [-11, 9]
    blk, p = instantiate(IntShift, {"u": 1, "y": 1}, datatype="int8", n=3, kind="circular")
    assert _y(blk, p, [-41], compiled=compiled)[0].tolist() == [-66]   # 0xD7 -> 0xBE
    blk, p = instantiate(IntShift, {"u": 1, "y": 1}, datatype="int8", n=-2, kind="circular")
    assert _y(blk, p, [37], compiled=compiled)[0].tolist() == [73]     # 0x25 -> 0x49


@BOTH
def test_truth_table_indexes_by_positive_inputs_first_least_significant(compiled):
    blk, p = instantiate(LogicTable, table=[[0, 0], [1, 0], [1, 0], [0, 1]], inherit=True)
    for u1, u2, want in ((0, 0, [0, 0]), (1, 0, [1, 0]), (-1, 5, [1, 0]), (2, 3, [0, 1])):
        assert [v[0] for v in _y(blk, p, [u1], [u2], compiled=compiled)] == want


def _clock_ff(blk, p, seq, compiled):
    z = blk.initial_discrete_state(p)
    out = []
    for u in seq:
        out.append([v[0] for v in _y(blk, p, *([v] for v in u), z=z, compiled=compiled)])
        _, z = call_update(blk, p, _Z, z, *(np.array([float(v)]) for v in u),
                           compiled=compiled)
    return out


@BOTH
def test_flipflops_follow_their_tables(compiled):
    blk, p = instantiate(JKFlipFlop)
    # (J, clk, K): falling edges of clk at steps 2, 4, 6, 8: set, hold, toggle, reset
    seq = [(1, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 0), (1, 1, 1), (1, 0, 1), (0, 1, 1),
           (0, -1, 1)]
    assert [q for q, _ in _clock_ff(blk, p, seq, compiled)] == [0, 1, 1, 1, 1, 0, 0, 0]
    blk, p = instantiate(SRFlipFlop)
    seq = [(0, 0), (1, 0), (0, 0), (0, 1), (0, 0), (1, 1)]
    assert _clock_ff(blk, p, seq, compiled) == [[0, 1], [1, 0], [1, 0], [0, 1], [0, 1],
                                                 [0, 0]]

"""Ryū (Ulf Adams, "Ryū: fast float-to-string conversion", PLDI 2018) in numba: each double
of the CSV's rows as the shortest text that reads back to it, laid out as Python's ``repr``.

Compiled only ahead of time, into the library engine/output/shortest.py loads (see there for
why blocksim writes this rather than calling ``repr``). Ryū is proven to give the digits of
a correctly rounded shortest conversion, which is what ``repr`` (David Gay's ``dtoa``, mode
0) gives; the layout is ``repr``'s: fixed notation for decimal exponents -4 < e <= 16, else
``d.ddde±XX``; ``inf``, ``-inf``, ``nan``, ``-0.0``. tests/test_shortest.py compares the two
byte for byte.

The tables (``5^i`` and ``2^k / 5^i`` to 125 significant bits) are computed here with
Python's integers. All arithmetic on the 64-bit words is unsigned (``np.uint64`` constants:
numba turns a mix of unsigned and signed integers into floats); the 64 x 128-bit products are
made of 32-bit halves.
"""
from __future__ import annotations

import numpy as np
from numba import njit

POW5_INV_BITCOUNT = 125
POW5_BITCOUNT = 125
_MASK64 = (1 << 64) - 1


def _tables() -> tuple[np.ndarray, np.ndarray]:
    """``POW5_SPLIT[i]``: 5^i to POW5_BITCOUNT bits (i < 326, rows low and high 64 bits);
    ``POW5_INV_SPLIT[q]``: floor(2^(bits(5^q) - 1 + POW5_INV_BITCOUNT) / 5^q) + 1 (q < 342)."""
    split = np.zeros((326, 2), np.uint64)
    for i in range(326):
        p = 5 ** i
        s = p.bit_length() - POW5_BITCOUNT
        v = p >> s if s >= 0 else p << -s
        split[i] = (v & _MASK64, v >> 64)
    inv = np.zeros((342, 2), np.uint64)
    for q in range(342):
        p = 5 ** q
        v = (1 << (p.bit_length() - 1 + POW5_INV_BITCOUNT)) // p + 1
        inv[q] = (v & _MASK64, v >> 64)
    return split, inv


POW5_SPLIT, POW5_INV_SPLIT = _tables()

_U32 = np.uint64(0xFFFFFFFF)
_S32 = np.uint64(32)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_TEN = np.uint64(10)
_HUNDRED = np.uint64(100)
_FIVE = np.uint64(5)


@njit(cache=False, nogil=True)
def _pow5bits(e):
    """The bit length of 5^e (0 <= e <= 3528)."""
    return ((e * 1217359) >> 19) + 1


@njit(cache=False, nogil=True)
def _log10_pow2(e):
    return (e * 78913) >> 18


@njit(cache=False, nogil=True)
def _log10_pow5(e):
    return (e * 732923) >> 20


@njit(cache=False, nogil=True)
def _pow5_factor(v):
    n = 0
    while v % _FIVE == _ZERO:
        v = v // _FIVE
        n += 1
    return n


@njit(cache=False, nogil=True)
def _mul128(a, b):
    """The 128-bit product of two 64-bit words, as (high, low), from 32-bit halves."""
    a0 = a & _U32
    a1 = a >> _S32
    b0 = b & _U32
    b1 = b >> _S32
    p00 = a0 * b0
    p01 = a0 * b1
    p10 = a1 * b0
    mid = p10 + (p00 >> _S32)
    mid2 = p01 + (mid & _U32)
    high = a1 * b1 + (mid >> _S32) + (mid2 >> _S32)
    return high, (mid2 << _S32) | (p00 & _U32)


@njit(cache=False, nogil=True)
def _mul_shift(m, lo, hi, j):
    """(m * (hi * 2^64 + lo)) >> j for 64 < j < 128, m < 2^56."""
    high0, _ = _mul128(m, lo)              # (of m * lo only the high word counts)
    high1, low1 = _mul128(m, hi)
    s = high0 + low1
    if s < high0:
        high1 += _ONE
    d = np.uint64(j - 64)
    return (high1 << (np.uint64(64) - d)) | (s >> d)


@njit(cache=False, nogil=True)
def _mul_shift_all(mv, mm_shift, lo, hi, j):
    """The value, the upper and the lower bound of the interval (4 m2, 4 m2 + 2 and
    4 m2 - 1 - mm_shift) times the table's entry, shifted by ``j``."""
    return (_mul_shift(mv, lo, hi, j), _mul_shift(mv + np.uint64(2), lo, hi, j),
            _mul_shift(mv - _ONE - mm_shift, lo, hi, j))


@njit(cache=False, nogil=True)
def _drop_digit(vr, vp, vm):
    """The value and the bounds with their last decimal digit dropped, and the value's."""
    return vr // _TEN, vp // _TEN, vm // _TEN, vr % _TEN


@njit(cache=False, nogil=True)
def _decimal(mantissa, exponent):
    """Ryū's shortest decimal ``output * 10**e10`` of the finite, non-zero double with IEEE
    fields ``mantissa``, ``exponent`` (returns ``output, e10``)."""
    if exponent == 0:
        e2 = 1 - 1023 - 52 - 2
        m2 = mantissa
    else:
        e2 = exponent - 1023 - 52 - 2
        m2 = (_ONE << np.uint64(52)) | mantissa
    accept = (m2 & _ONE) == _ZERO
    mv = np.uint64(4) * m2
    mm_shift = np.uint64(1) if (mantissa != _ZERO or exponent <= 1) else _ZERO
    vm_tz = False
    vr_tz = False
    if e2 >= 0:
        q = _log10_pow2(e2) - (1 if e2 > 3 else 0)
        e10 = q
        k = POW5_INV_BITCOUNT + _pow5bits(q) - 1
        i = -e2 + q + k
        vr, vp, vm = _mul_shift_all(mv, mm_shift, POW5_INV_SPLIT[q, 0],
                                    POW5_INV_SPLIT[q, 1], i)
        if q <= 21:
            if mv % _FIVE == _ZERO:
                vr_tz = _pow5_factor(mv) >= q
            elif accept:
                vm_tz = _pow5_factor(mv - _ONE - mm_shift) >= q
            elif _pow5_factor(mv + np.uint64(2)) >= q:
                vp -= _ONE
    else:
        q = _log10_pow5(-e2) - (1 if -e2 > 1 else 0)
        e10 = q + e2
        i = -e2 - q
        k = _pow5bits(i) - POW5_BITCOUNT
        j = q - k
        vr, vp, vm = _mul_shift_all(mv, mm_shift, POW5_SPLIT[i, 0], POW5_SPLIT[i, 1], j)
        if q <= 1:
            vr_tz = True
            if accept:
                vm_tz = mm_shift == _ONE
            else:
                vp -= _ONE
        elif q < 63:
            # mv has at least q trailing zero bits
            vr_tz = (mv & ((_ONE << np.uint64(q)) - _ONE)) == _ZERO
    removed = 0
    last = _ZERO
    if vm_tz or vr_tz:
        while vp // _TEN > vm // _TEN:
            vm_tz = vm_tz and vm % _TEN == _ZERO
            vr_tz = vr_tz and last == _ZERO
            vr, vp, vm, last = _drop_digit(vr, vp, vm)
            removed += 1
        if vm_tz:
            while vm % _TEN == _ZERO:
                vr_tz = vr_tz and last == _ZERO
                vr, vp, vm, last = _drop_digit(vr, vp, vm)
                removed += 1
        if vr_tz and last == _FIVE and vr % np.uint64(2) == _ZERO:
            last = np.uint64(4)           # round half to even: the exact value ends in 50...0
        up = (vr == vm and (not accept or not vm_tz)) or last >= _FIVE
    else:
        round_up = False
        if vp // _HUNDRED > vm // _HUNDRED:
            round_up = vr % _HUNDRED >= np.uint64(50)
            vr = vr // _HUNDRED
            vp = vp // _HUNDRED
            vm = vm // _HUNDRED
            removed += 2
        while vp // _TEN > vm // _TEN:
            round_up = vr % _TEN >= _FIVE
            vr = vr // _TEN
            vp = vp // _TEN
            vm = vm // _TEN
            removed += 1
        up = vr == vm or round_up
    if up:
        vr += _ONE
    return vr, e10 + removed


@njit(cache=False, nogil=True)
def _put(out, n, text):
    for c in text:
        out[n] = c
        n += 1
    return n


_INF = np.frombuffer(b"inf", np.uint8)
_NAN = np.frombuffer(b"nan", np.uint8)
_ZERO_TEXT = np.frombuffer(b"0.0", np.uint8)


@njit(cache=False, nogil=True)
def write_double(x, out, n):
    """``repr(x)``'s text written into ``out`` from ``n`` (at most 24 bytes); returns the end."""
    bits = np.uint64(np.float64(x).view(np.uint64))
    mantissa = bits & ((_ONE << np.uint64(52)) - _ONE)
    exponent = np.int64((bits >> np.uint64(52)) & np.uint64(0x7FF))
    negative = (bits >> np.uint64(63)) != _ZERO
    if exponent == 0x7FF:
        if mantissa != _ZERO:
            return _put(out, n, _NAN)
        if negative:
            out[n] = 45                               # '-'
            n += 1
        return _put(out, n, _INF)
    if negative:
        out[n] = 45
        n += 1
    if exponent == 0 and mantissa == _ZERO:
        return _put(out, n, _ZERO_TEXT)
    digits, e10 = _decimal(mantissa, exponent)
    # the digits, most significant first, at out[n .. n + olength)
    olength = 1
    p = digits // _TEN
    while p != _ZERO:
        olength += 1
        p = p // _TEN
    decpt = olength + e10                             # where the decimal point goes
    if -4 < decpt <= 16:                              # fixed notation, as repr
        if decpt <= 0:                                # 0.000ddd
            out[n] = 48
            out[n + 1] = 46
            n += 2
            for _ in range(-decpt):
                out[n] = 48
                n += 1
            return _digits(out, n, olength, digits)
        if decpt < olength:                           # ddd.ddd
            end = n + olength + 1
            k = end
            while k > n:
                k -= 1
                if k - n == decpt:
                    out[k] = 46
                else:
                    out[k] = 48 + np.int64(digits % _TEN)
                    digits = digits // _TEN
            return end
        end = _digits(out, n, olength, digits)      # ddd000.0
        for _ in range(decpt - olength):
            out[end] = 48
            end += 1
        out[end] = 46
        out[end + 1] = 48
        return end + 2
    if olength > 1:                                   # d.ddde±XX
        end = n + olength + 1
        k = end
        while k > n + 2:
            k -= 1
            out[k] = 48 + np.int64(digits % _TEN)
            digits = digits // _TEN
        out[n + 1] = 46
    else:                                             # de±XX
        end = n + 1
    out[n] = 48 + np.int64(digits)
    e = decpt - 1
    out[end] = 101
    out[end + 1] = 45 if e < 0 else 43
    end += 2
    if e < 0:
        e = -e
    if e >= 100:
        out[end] = 48 + e // 100
        out[end + 1] = 48 + (e // 10) % 10
        out[end + 2] = 48 + e % 10
        return end + 3
    out[end] = 48 + e // 10
    out[end + 1] = 48 + e % 10
    return end + 2


@njit(cache=False, nogil=True)
def _digits(out, n, olength, digits):
    """The ``olength`` decimal digits of ``digits`` at ``out[n:]``; returns the end."""
    end = n + olength
    k = end
    while k > n:
        k -= 1
        out[k] = 48 + np.int64(digits % _TEN)
        digits = digits // _TEN
    return end


@njit(cache=False, nogil=True)
def format_rows(data, out):
    """The CSV rows of ``data`` (2-D float64): values separated by ``,``, rows ended by a
    newline, written into ``out`` (uint8, at least ``data.shape[0] * row_bytes(ncols)``
    long: engine/output/shortest.row_bytes). Returns the number of bytes written."""
    n = 0
    rows, cols = data.shape
    for r in range(rows):
        for c in range(cols):
            if c:
                out[n] = 44                           # ','
                n += 1
            n = write_double(data[r, c], out, n)
        out[n] = 10
        n += 1
    return n

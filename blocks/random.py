"""Random numbers drawn at events, with Xcos's own generator (Xcos's RAND_m and RAND_f):
the same seed gives the same sequence as Xcos."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.block.helpers import helper
from blocksim.engine.errors import ParameterError

# Scilab's urand (modules/elementary_functions/src/fortran/urand.f, Forsythe, Malcolm and
# Moler's linear congruential generator) on 32-bit integers, as Xcos runs it: the word
# length it finds is 2**31, so m2 = 2**30, and its products wrap modulo 2**32
_M2 = 1 << 30
_IA = 8 * int(math.floor(_M2 * math.atan(1.0) / 8.0 + 0.5)) + 5
_IC = 2 * int(math.floor(_M2 * (0.5 - math.sqrt(3.0) / 6.0) + 0.5)) + 1
_MIC = (_M2 - _IC) + _M2
_S = 0.5 / _M2


@helper
def _wrap(v):
    """``v`` as a 32-bit signed integer (two's complement wrap-around)."""
    return ((v + 2147483648) % 4294967296) - 2147483648


@helper
def urand(iy):
    """One step of Scilab's urand: (the number in [0, 1), the new seed)."""
    iy = _wrap(iy * _IA)
    if iy > _MIC:
        iy = _wrap((iy - _M2) - _M2)
    iy = _wrap(iy + _IC)
    if int(iy / 2) > _M2:
        iy = _wrap((iy - _M2) - _M2)
    if iy < 0:
        iy = _wrap((iy + _M2) + _M2)
    return iy * _S, iy


@helper
def draw(z, normal):
    """New values into z[1:], from the seed in z[0] (Xcos's rndblk_m flags 2 and 4:
    uniform on [0, 1), or normal by Marsaglia's polar method); the seed left in z[0]."""
    iy = int(z[0])
    for i in range(1, z.size):
        if not normal:
            z[i], iy = urand(iy)
        else:
            while True:
                a, iy = urand(iy)
                b, iy = urand(iy)
                sr = 2.0 * a - 1.0
                si = 2.0 * b - 1.0
                tl = sr * sr + si * si
                if tl <= 1.0:
                    break
            z[i] = sr * math.sqrt(-2.0 * math.log(tl) / tl)
    z[0] = float(iy)


class Random(Block):
    """Random numbers, a new draw at each activation.

    Equation: y = A + B w, w a vector of draws, uniform on [0, 1) or standard normal; a
    draw is made at the start (its values are the output before the first activation and
    at it) and after each activation, so the k-th activation outputs the k-th draw.
    Inputs: none. Outputs: y (the size of A).
    Parameters: distribution (``uniform``: A the minimum, A + B the maximum; ``normal``:
    A the mean, B the standard deviation), A, B (one value, or one per element), seed
    (an integer; the generator's state is a discrete state of the run).
    Events: event input ``in``.
    Xcos: RAND_m / RAND_f, with Xcos's generator: Scilab's urand (a linear congruential
    generator on 32-bit integers) and, for the normal law, Marsaglia's polar method on
    pairs of its draws, as rndblk_m.c does, so a seed gives Xcos's sequence
    (tests/test_xcos_palette.py compares them). Xcos's complex datatype is not taken.
    """

    type_name = "random"
    category = "sources"
    xcos = "RAND_m"
    parameters = (
        Param("distribution", "choice", "uniform", "the law of w",
              choices=("uniform", "normal")),
        Param("A", "vector", 0.0, "minimum (uniform) or mean (normal)"),
        Param("B", "vector", 1.0, "width (uniform) or standard deviation (normal)"),
        Param("seed", "int", 0, "the generator's seed", min=-2**31, max=2**31 - 1),
    )

    def setup(self, p):
        n = max(np.size(p.A), np.size(p.B))
        if np.size(p.A) not in (1, n) or np.size(p.B) not in (1, n):
            raise ParameterError("B", "A and B must have the same size")
        self.n = n
        self.add_output("y", size=n, depends_on=())
        self.add_event_input("in")
        self._normal = p.distribution == "normal"

    def derived(self, p):
        return {"A": fit(p.A, self.n), "B": fit(p.B, self.n), "normal": self._normal}

    def initial_discrete_state(self, p):
        z = np.zeros(self.n + 1)
        z[0] = float(p.seed)
        draw(z, self._normal)
        return z

    def initial_outputs(self, p):
        z = self.initial_discrete_state(p)
        return [fit(p.A, self.n) + fit(p.B, self.n) * z[1:]]

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = p.A[i] + p.B[i] * z[i + 1]

    @staticmethod
    def update(t, x, z, u, p, fired):
        draw(z, p.normal)

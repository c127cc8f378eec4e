"""Math: gain, sum."""
from __future__ import annotations

import numpy as np

from engine.block import Block, Param
from engine.errors import ParameterError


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
        return (np.broadcast_to(y, (self.sizes["y"],)),)

"""Lookup tables: a function of time given by points, a function of the input given by
points, and Xcos's signal builder curve (its Lookup Tables and Sources palettes)."""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError


def _points(p, increasing: str):
    x = np.asarray(p.x, dtype=float).reshape(-1)
    y = np.asarray(p.y, dtype=float).reshape(-1)
    if x.size != y.size:
        raise ParameterError("y", f"x and y must have the same size, got {x.size} and {y.size}")
    if x.size > 1 and np.any(np.diff(x) < 0):
        raise ParameterError("x", f"x must be {increasing}")
    return x, y


class TimeTable(Block):
    """A function of time given by points: linear between them, constant beyond them.

    Equation: y(t) = y_1 for t <= x_1, y_n for t >= x_n, and between x_i <= t < x_(i+1)
    y = y_i + (t - x_i) (y_(i+1) - y_i) / (x_(i+1) - x_i) (y_i at a repeated x).
    Outputs: y (size 1). Parameters: x (increasing times), y (as many values).
    Xcos: CURV_f (the same arithmetic, Scilab's intp.f; its curve is drawn in a dialog and
    kept in the model, which is where the importer reads it).
    """

    type_name = "time_table"
    category = "tables"
    xcos = "CURV_f"
    parameters = (
        Param("x", "vector", doc="times, increasing", unit="s"),
        Param("y", "vector", doc="the values at those times"),
    )

    def setup(self, p):
        _points(p, "non-decreasing")
        self.add_output("y", size=1)
        self.time_dependent = True
        self.pure_time = True

    @staticmethod
    def outputs(t, x, z, u, p, y):
        xs, ys = p.x, p.y
        n = xs.size
        if n == 1 or t <= xs[0]:
            y.y[0] = ys[0]
        elif t >= xs[n - 1]:
            y.y[0] = ys[n - 1]
        else:
            i = 1
            while not t < xs[i]:
                i += 1
            k = i - 1
            if xs[k + 1] == xs[k]:
                y.y[0] = ys[k]
            else:
                y.y[0] = ys[k] + (t - xs[k]) * ((ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k]))


class Lookup(Block):
    """A function of the input given by points: linear between them, extended by the end
    segments beyond them.

    Equation: with i the first index >= 2 such that u <= x_i (n if none),
    y = y_(i-1) + (y_i - y_(i-1)) / (x_i - x_(i-1)) (u - x_(i-1)); one point: y = y_1.
    Inputs: u (size 1). Outputs: y (size 1). Parameters: x (increasing), y.
    Xcos: INTRPLBLK_f (this arithmetic, intrpl.f) and LOOKUP_f (lookup.f: the same
    segments, its formula y_i - (x_i - u) (y_i - y_(i-1)) / (x_i - x_(i-1)) rounds
    differently, by an ulp).
    """

    type_name = "lookup"
    category = "tables"
    xcos = "INTRPLBLK_f"
    parameters = (
        Param("x", "vector", doc="input points, increasing"),
        Param("y", "vector", doc="the values at those points"),
    )

    def setup(self, p):
        x, _ = _points(p, "increasing")
        if x.size > 1 and np.any(np.diff(x) == 0):
            raise ParameterError("x", "x must be increasing (no repeated point)")
        self.add_input("u", size=1)
        self.add_output("y", size=1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        xs, ys = p.x, p.y
        n = xs.size
        v = u.u[0]
        if n == 1:
            y.y[0] = ys[0]
            return
        i = 1
        while i < n - 1 and not v <= xs[i]:
            i += 1
        y.y[0] = ys[i - 1] + ((ys[i] - ys[i - 1]) / (xs[i] - xs[i - 1])) * (v - xs[i - 1])


class Curve(Block):
    """A signal given by points in time, stepwise or linear, with an event at each point.

    Equation: 0 before the first point, y_n after the last; between t_i <= t < t_(i+1),
    y = y_i (``order`` 0) or the line through the two points (order 1). An event at each
    point (``node``), the next programmed at each as t + (t_(i+1) - t_i); with ``periodic``
    the points repeat with period t_n - t_1 (the first point of a period is the last of
    the one before).
    Outputs: y (size 1). Parameters: x (increasing times), y, order (0 or 1), periodic.
    Events: event output ``node`` (the block is activated by it: the solver restarts at the
    points).
    Xcos: Sigbuilder / CURVE_c (curve_c.c's arithmetic and events; its spline methods,
    order 2 and above, are not mapped).
    """

    type_name = "curve"
    category = "tables"
    xcos = "Sigbuilder"
    parameters = (
        Param("x", "vector", doc="times of the points, increasing", unit="s"),
        Param("y", "vector", doc="the values at those times"),
        Param("order", "int", 1, "0: steps, 1: linear", min=0, max=1),
        Param("periodic", "bool", False, "repeat the points"),
    )

    def setup(self, p):
        x, _ = _points(p, "non-decreasing")
        self.add_output("y", size=1)
        self.add_event_output("node", fires="state", state=0)
        self.activates_itself = True
        self.time_dependent = True
        first = [v for v in x if v >= 0]
        self._first = first[0] if first else math.inf

    def initial_discrete_state(self, p):
        # the next point's time, the index of the last point fired, the periods begun
        return np.array([self._first, 0.0, 0.0])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        xs, ys = p.x, p.y
        n = xs.size
        if p.periodic and z[2] > 0:
            t = t - (z[2] - 1.0) * (xs[n - 1] - xs[0])
        k = n - 1
        for i in range(n):
            if t < xs[i]:
                k = i - 1
                break
        if k < 0:
            y.y[0] = 0.0
        elif k >= n - 1:
            y.y[0] = ys[n - 1]
        elif p.order == 0:
            y.y[0] = ys[k]
        else:
            y.y[0] = (ys[k + 1] - ys[k]) * (t - xs[k]) / (xs[k + 1] - xs[k]) + ys[k]

    @staticmethod
    def update(t, x, z, u, p, fired):
        n = p.x.size
        i = int(z[1])
        if i == n - 1 and p.periodic:
            i = 0
        if i < n - 1:
            z[0] = t + (p.x[i + 1] - p.x[i])
            z[1] = float(i + 1)
        if int(z[1]) == 1:
            z[2] += 1.0

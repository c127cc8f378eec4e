"""Continuous: integrator (with optional limits and reset)."""
from __future__ import annotations

import numpy as np

from engine.block import Block, Param
from engine.errors import ParameterError

FREE, HIGH, LOW = 0.0, 1.0, -1.0


class Integrator(Block):
    """Integrator, with optional limits and reset.

    Equation: dx/dt = u, y = x, x(start) = initial.
    With ``limits: true``: lower <= x <= upper; while x sits at a limit and u pushes it
    outward, dx/dt = 0 (no wind-up); it leaves the limit as soon as u changes sign. Two
    zero-crossing surfaces per element locate the instants exactly (x - upper, x - lower when
    free; u when held at a limit).
    With ``reset: true``: an event input ``reset`` and a second input ``x0``: at each reset
    event x = x0 (readers activated by the same event see the state before the reset).
    Inputs: u (and x0 with reset). Outputs: y (size of ``initial`` or of u), not direct
    feedthrough.
    Parameters: initial, limits (bool), upper, lower, reset (bool).
    Xcos: INTEGRAL_m (same semantics: "with re-initialization", "with saturation").
    """

    type_name = "integrator"
    category = "continuous"
    xcos = "INTEGRAL_m"
    parameters = (
        Param("initial", "vector", 0.0, "initial state"),
        Param("limits", "bool", False, "clamp the state between lower and upper"),
        Param("upper", "vector", np.inf, "upper limit (with limits)"),
        Param("lower", "vector", -np.inf, "lower limit (with limits)"),
        Param("reset", "bool", False, "add a reset event input and an x0 input"),
    )

    def setup(self, p):
        n = np.size(p.initial)
        self.add_input("u", size=None if n == 1 else n)
        if p.reset:
            self.add_input("x0", size=None if n == 1 else n)
            self.add_event_input("reset")
        self.add_output("y", size="u", depends_on=())
        if p.limits:
            if np.any(np.asarray(p.lower) >= np.asarray(p.upper)):
                raise ParameterError("lower", "lower must be below upper")
            if np.any(p.initial > p.upper) or np.any(p.initial < p.lower):
                raise ParameterError("initial", "initial must lie between lower and upper")

    @property
    def n(self):
        return self.sizes["y"]

    @property
    def n_zero_crossings(self):
        return 2 * self.n if self.params.limits else 0

    def initial_continuous_state(self, p):
        return np.broadcast_to(p.initial, (self.n,)).astype(float)

    def initial_discrete_state(self, p):
        return np.zeros(self.n) if p.limits else np.zeros(0)

    def outputs(self, t, x, z, u, p):
        if p.limits:
            return (np.where(z == HIGH, p.upper, np.where(z == LOW, p.lower, x)),)
        return (x,)

    def derivatives(self, t, x, z, u, p):
        if p.limits:
            return np.where(z == FREE, u[0], 0.0) * np.ones(self.n)
        return u[0] * np.ones(self.n)

    def zero_crossings(self, t, x, z, u, p):
        du = np.broadcast_to(u[0], (self.n,))
        g_hi = np.where(z == FREE, x - p.upper, np.where(z == HIGH, du, -1.0))
        g_lo = np.where(z == FREE, x - p.lower, np.where(z == LOW, du, 1.0))
        return np.concatenate([g_hi, g_lo])

    def select_modes(self, t, x, z, u, p, crossed):
        du = np.broadcast_to(u[0], (self.n,))
        hi = np.broadcast_to(p.upper, (self.n,))
        lo = np.broadcast_to(p.lower, (self.n,))
        if crossed is None:
            return np.where((x >= hi) & (du > 0), HIGH,
                            np.where((x <= lo) & (du < 0), LOW, FREE))
        c_hi, c_lo = crossed[: self.n], crossed[self.n:]
        znew = z.copy()
        for i in range(self.n):
            if z[i] == FREE:
                if c_hi[i] > 0:
                    znew[i] = HIGH if du[i] > 0 else FREE
                elif c_lo[i] < 0:
                    znew[i] = LOW if du[i] < 0 else FREE
            elif z[i] == HIGH and c_hi[i] < 0:
                znew[i] = FREE
            elif z[i] == LOW and c_lo[i] > 0:
                znew[i] = FREE
        return znew

    def update(self, t, x, z, u, p, fired):
        if p.reset and fired and fired[0]:
            x = np.broadcast_to(u[1], (self.n,)).astype(float)
            if p.limits:
                x = np.clip(x, p.lower, p.upper)
        return x, z

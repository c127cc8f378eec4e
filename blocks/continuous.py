"""Continuous: integrator (with optional limits and reset), transfer function, state space."""
from __future__ import annotations

import dataclasses

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.block.helpers import bc
from blocksim.engine.errors import ParameterError

#: the integrator's modes (in z, one per element; constants of the compiled code)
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
        Param("upper", "vector", np.inf, "upper limit (with limits)", finite=False),
        Param("lower", "vector", -np.inf, "lower limit (with limits)", finite=False),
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

    def derived(self, p):
        # the limits fitted to the state size (infinite, and unused, without limits)
        n = self.n
        if p.limits:
            return {"upper": np.array(fit(p.upper, n)), "lower": np.array(fit(p.lower, n))}
        return {"upper": np.full(n, np.inf), "lower": np.full(n, -np.inf)}

    def functions(self):
        # the x0 input exists only with reset, the modes only with limits
        f = super().functions()
        return dataclasses.replace(
            f, update=f.update if self.params.reset else None,
            zero_crossings=f.zero_crossings if self.params.limits else None,
            select_modes=f.select_modes if self.params.limits else None)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if p.limits:
            for i in range(x.size):
                # at a limit its value, exactly; free, the state, which a step may carry past
                # a limit by rounding before the crossing is located: never beyond it
                if z[i] == HIGH or x[i] > p.upper[i]:
                    y.y[i] = p.upper[i]
                elif z[i] == LOW or x[i] < p.lower[i]:
                    y.y[i] = p.lower[i]
                else:
                    y.y[i] = x[i]
        else:
            for i in range(x.size):
                y.y[i] = x[i]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        if p.limits:
            for i in range(x.size):
                dx[i] = bc(u.u, i) if z[i] == FREE else 0.0
        else:
            for i in range(x.size):
                dx[i] = bc(u.u, i)

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        # held at a limit (mode HIGH or LOW): neither the state nor the output moves
        for i in range(x.size):
            free = not p.limits or z[i] == FREE
            B[i, i if u.u.size > 1 else 0] = 1.0 if free else 0.0
            C[i, i] = 1.0 if free else 0.0

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        # only with limits: g[i] for the upper limit, g[n + i] for the lower
        n = x.size
        for i in range(n):
            if z[i] == FREE:
                g[i] = x[i] - p.upper[i]
                g[n + i] = x[i] - p.lower[i]
            else:
                du = bc(u.u, i)
                g[i] = du if z[i] == HIGH else -1.0
                g[n + i] = du if z[i] == LOW else 1.0

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        # only with limits; each element's new mode depends on its own old mode alone
        n = x.size
        for i in range(n):
            du = bc(u.u, i)
            if fresh:
                if x[i] >= p.upper[i] and du > 0:
                    z[i] = HIGH
                elif x[i] <= p.lower[i] and du < 0:
                    z[i] = LOW
                else:
                    z[i] = FREE
            elif z[i] == FREE:
                if crossed[i] > 0:
                    z[i] = HIGH if du > 0 else FREE
                elif crossed[n + i] < 0:
                    z[i] = LOW if du < 0 else FREE
            elif z[i] == HIGH and crossed[i] < 0:
                z[i] = FREE
            elif z[i] == LOW and crossed[n + i] > 0:
                z[i] = FREE
            # held at a limit, the state is the limit itself (set, not integrated onto it:
            # the located crossing lies within the root finder's tolerance past it)
            if z[i] == HIGH:
                x[i] = p.upper[i]
            elif z[i] == LOW:
                x[i] = p.lower[i]

    @staticmethod
    def update(t, x, z, u, p, fired):
        # only with reset (the x0 input; fired[0] is the reset event)
        if fired[0]:
            for i in range(x.size):
                v = bc(u.x0, i)
                if p.limits:
                    # np.clip(v, lower, upper): NaN stays NaN
                    if v < p.lower[i]:
                        v = p.lower[i]
                    if v > p.upper[i]:
                        v = p.upper[i]
                x[i] = v


def _strip_leading_zeros(v: np.ndarray) -> np.ndarray:
    nz = np.nonzero(v)[0]
    return v[nz[0]:] if nz.size else v[-1:]


def proper_ratio(num, den, improper: str) -> tuple[np.ndarray, np.ndarray]:
    """num and den without leading zeros, checked: a zero denominator and a numerator of
    higher degree (``improper`` says why that cannot run) are parameter errors."""
    num = _strip_leading_zeros(np.asarray(num, dtype=float))
    den = _strip_leading_zeros(np.asarray(den, dtype=float))
    if not np.any(den):
        raise ParameterError("den", "the denominator must not be zero")
    if num.size > den.size:
        raise ParameterError("num", f"the transfer function is improper (numerator degree "
                                    f"{num.size - 1} > denominator degree {den.size - 1}"
                                    f"){improper}")
    return num, den


class TransferFunction(Block):
    """Transfer function (SISO, proper), realised in controllable canonical form.

    Equation: Y(s) / U(s) = (b_0 s^m + ... + b_m) / (a_0 s^n + ... + a_n), m <= n, coefficients
    in descending powers of s (leading zeros are ignored). Realisation (after dividing by a_0,
    with the numerator padded to n + 1 coefficients b_0 .. b_n):
    dx_1/dt = -a_1 x_1 - ... - a_n x_n + u, dx_k/dt = x_{k-1} (k = 2 .. n),
    y = (b_1 - a_1 b_0) x_1 + ... + (b_n - a_n b_0) x_n + b_0 u, x(start) = 0.
    A denominator of degree 0 makes a pure gain (no state).
    Inputs: u (size 1). Outputs: y (size 1); direct feedthrough only if deg num = deg den
    (b_0 != 0): a strictly proper transfer function breaks algebraic loops.
    Parameters: num, den (lists of numbers; deg num <= deg den, den not all zero).
    Events: none.
    Xcos: CLR (numerator and denominator as polynomials in s; same realisation idea and
    feedthrough rule, zero initial state). Xcos's CLR can be given a SIMO numerator; blocksim's
    is SISO.
    """

    type_name = "transfer_function"
    category = "continuous"
    xcos = "CLR"
    feedthrough_rules = {"y": "direct feedthrough only if deg num = deg den (not for the "
                              "default 1/(s + 1))"}
    parameters = (
        Param("num", "vector", 1.0, "numerator coefficients, descending powers of s"),
        Param("den", "vector", (1.0, 1.0), "denominator coefficients, descending powers of s"),
    )

    def setup(self, p):
        num, den = proper_ratio(p.num, p.den, "; blocksim cannot differentiate its input")
        self.order = den.size - 1
        self.feedthrough = num.size == den.size and bool(num[0])
        self.add_input("u", size=1)
        self.add_output("y", size=1, depends_on=None if self.feedthrough else ())

    def _coefficients(self, p):
        """(a_1..a_n, c_1..c_n, d) from the runtime values of num and den."""
        num = _strip_leading_zeros(np.asarray(p.num, dtype=float))
        den = _strip_leading_zeros(np.asarray(p.den, dtype=float))
        a = den[1:] / den[0]
        b = np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
        return a, b[1:] - a * b[0], b[0]

    def initial_continuous_state(self, p):
        return np.zeros(self.order)

    def derived(self, p):
        """``a`` (a_1..a_n), ``c`` (c_1..c_n), ``d``; ``direct``: y has the d u term."""
        a, c, d = self._coefficients(p)
        return {"a": a, "c": c, "d": float(d), "direct": bool(self.feedthrough or not self.order)}

    def functions(self):
        f = super().functions()
        return f if self.order else dataclasses.replace(f, derivatives=None)   # a pure gain

    @staticmethod
    def outputs(t, x, z, u, p, y):
        acc = 0.0
        for k in range(x.size):
            acc += p.c[k] * x[k]
        if p.direct:
            acc = acc + p.d * u.u[0]
        y.y[0] = acc

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        n = x.size
        acc = 0.0
        for k in range(n):
            acc += p.a[k] * x[k]
        dx[0] = u.u[0] - acc
        for k in range(1, n):
            dx[k] = x[k - 1]

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        n = x.size
        for k in range(n):
            A[0, k] = -p.a[k]
            C[0, k] = p.c[k]
        for k in range(1, n):
            A[k, k - 1] = 1.0
        if n:
            B[0, 0] = 1.0
        if p.direct:
            D[0, 0] = p.d


class StateSpace(Block):
    """Continuous linear system in state-space form.

    Equation: dx/dt = A x + B u, y = C x + D u, x(start) = x0.
    Inputs: u (size m, the columns of B). Outputs: y (size p, the rows of C); direct
    feedthrough only if D has a nonzero entry (decided from D's value when the diagram is
    compiled).
    Parameters: A (n x n), B (n x m; for one input a row [b_1, ..., b_n] is read as the
    column), C (p x n), D (p x m, or 0 for zeros: the default), x0 (initial state, a number for
    all or n numbers; default 0).
    Events: none.
    Xcos: CLSS (same parameters; Xcos also decides feedthrough from D).
    """

    type_name = "state_space"
    category = "continuous"
    xcos = "CLSS"
    feedthrough_rules = {"y": "direct feedthrough only if D has a nonzero entry (D = 0 by "
                              "default)"}
    parameters = (
        Param("A", "matrix", doc="state matrix (n x n)"),
        Param("B", "matrix", doc="input matrix (n x m)"),
        Param("C", "matrix", doc="output matrix (p x n)"),
        Param("D", "matrix", 0.0, "feedthrough matrix (p x m), 0 for none"),
        Param("x0", "vector", 0.0, "initial state"),
    )

    def setup(self, p):
        self._setup_ports(p)

    def _setup_ports(self, p):
        """The sizes from (A, B, C, D) and x0, the ports u and y (shared with the discrete
        state space, blocks/discrete.py)."""
        A, B, C, D = StateSpace._matrices(p)
        n, m, q = A.shape[0], B.shape[1], C.shape[0]
        if np.size(p.x0) not in (1, n):
            raise ParameterError("x0", f"x0 must have {n} entries (the size of A) or 1, got "
                                       f"{np.size(p.x0)}")
        self.n, self.m, self.p = n, m, q
        self.feedthrough = bool(np.any(D))
        self.add_input("u", size=m)
        self.add_output("y", size=q, depends_on=None if self.feedthrough else ())

    @staticmethod
    def _matrices(p):
        A, B, C, D = (np.asarray(v, dtype=float) for v in (p.A, p.B, p.C, p.D))
        if A.ndim != 2 or A.shape[0] != A.shape[1] or A.size == 0:
            raise ParameterError("A", f"A must be a square matrix, got shape {A.shape}")
        n = A.shape[0]
        if B.shape[0] != n and B.shape == (1, n):
            B = B.T
        if B.shape[0] != n:
            raise ParameterError("B", f"B must have {n} rows (as A), got shape {B.shape}")
        if C.shape[1] != n:
            raise ParameterError("C", f"C must have {n} columns (as A), got shape {C.shape}")
        if D.size == 1 and D.reshape(-1)[0] == 0:
            D = np.zeros((C.shape[0], B.shape[1]))
        if D.shape != (C.shape[0], B.shape[1]):
            raise ParameterError("D", f"D must be {C.shape[0]} x {B.shape[1]} (rows of C x "
                                      f"columns of B), got shape {D.shape}")
        return A, B, C, D

    def initial_continuous_state(self, p):
        return np.broadcast_to(np.asarray(p.x0, dtype=float), (self.n,)).copy()

    def derived(self, p):
        """The matrices as the equations read them (B as n x m, D as p x m); ``feedthrough``."""
        A, B, C, D = self._matrices(p)
        return {"A": A, "B": B, "C": C, "D": D, "feedthrough": self.feedthrough}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        n = x.size
        m = u.u.size
        for r in range(y.y.size):
            acc = 0.0
            for k in range(n):
                acc += p.C[r, k] * x[k]
            if p.feedthrough:
                acc2 = 0.0
                for k in range(m):
                    acc2 += p.D[r, k] * u.u[k]
                acc = acc + acc2
            y.y[r] = acc

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        n = x.size
        m = u.u.size
        for r in range(n):
            acc = 0.0
            for k in range(n):
                acc += p.A[r, k] * x[k]
            acc2 = 0.0
            for k in range(m):
                acc2 += p.B[r, k] * u.u[k]
            dx[r] = acc + acc2

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        A[:, :] = p.A
        B[:, :] = p.B
        C[:, :] = p.C
        if p.feedthrough:
            D[:, :] = p.D

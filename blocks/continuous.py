"""Continuous: integrator (with optional limits and reset), transfer function, state space."""
from __future__ import annotations

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.errors import ParameterError
from blocksim.engine.block.kernels import Kernel, bc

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

    def kernel(self):
        # the x0 input exists only with reset: the update kernel reads u[1]
        return Kernel(outputs=_integrator_outputs, derivatives=_integrator_derivatives,
                      update=_integrator_update if self.params.reset else None,
                      zero_crossings=_integrator_zero_crossings if self.params.limits else None,
                      select_modes=_integrator_select_modes if self.params.limits else None)

    def kernel_params(self, p):
        """``[upper (n), lower (n), limits, reset]`` (the limits fitted to the state size)."""
        n = self.n
        if p.limits:
            hi, lo = fit(p.upper, n), fit(p.lower, n)
        else:
            hi, lo = np.full(n, np.inf), np.full(n, -np.inf)
        return np.concatenate([hi, lo, [float(bool(p.limits)), float(bool(p.reset))]])


def _strip_leading_zeros(v: np.ndarray) -> np.ndarray:
    nz = np.nonzero(v)[0]
    return v[nz[0]:] if nz.size else v[-1:]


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
    parameters = (
        Param("num", "vector", 1.0, "numerator coefficients, descending powers of s"),
        Param("den", "vector", (1.0, 1.0), "denominator coefficients, descending powers of s"),
    )

    def setup(self, p):
        num = _strip_leading_zeros(np.asarray(p.num, dtype=float))
        den = _strip_leading_zeros(np.asarray(p.den, dtype=float))
        if not np.any(den):
            raise ParameterError("den", "the denominator must not be zero")
        if num.size > den.size:
            raise ParameterError("num", f"the transfer function is improper (numerator degree "
                                        f"{num.size - 1} > denominator degree {den.size - 1}); "
                                        "blocksim cannot differentiate its input")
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

    def outputs(self, t, x, z, u, p):
        a, c, d = self._coefficients(p)
        y = c @ x if self.order else 0.0
        if self.feedthrough or (not self.order):
            y = y + d * u[0][0]
        return (np.array([y]),)

    def derivatives(self, t, x, z, u, p):
        a, _, _ = self._coefficients(p)
        dx = np.empty(self.order)
        if self.order:
            dx[0] = u[0][0] - a @ x
            dx[1:] = x[:-1]
        return dx

    def kernel(self):
        if self.order:
            return Kernel(outputs=_tf_outputs, derivatives=_tf_derivatives)
        return Kernel(outputs=_tf_outputs)

    def kernel_params(self, p):
        """``[order, direct, d, a_1..a_n, c_1..c_n]`` (direct: y has the d u term)."""
        a, c, d = self._coefficients(p)
        direct = self.feedthrough or not self.order
        return np.concatenate([[float(self.order), 1.0 if direct else 0.0, d], a, c])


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
    parameters = (
        Param("A", "matrix", doc="state matrix (n x n)"),
        Param("B", "matrix", doc="input matrix (n x m)"),
        Param("C", "matrix", doc="output matrix (p x n)"),
        Param("D", "matrix", 0.0, "feedthrough matrix (p x m), 0 for none"),
        Param("x0", "vector", 0.0, "initial state"),
    )

    def setup(self, p):
        A, B, C, D = self._matrices(p)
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

    def outputs(self, t, x, z, u, p):
        A, B, C, D = self._matrices(p)
        y = C @ x
        if self.feedthrough:
            y = y + D @ u[0]
        return (y,)

    def derivatives(self, t, x, z, u, p):
        A, B, C, D = self._matrices(p)
        return A @ x + B @ u[0]

    def kernel(self):
        return Kernel(outputs=_ss_outputs, derivatives=_ss_derivatives)

    def kernel_params(self, p):
        """``[n, m, q, feedthrough, A, B, C, D]`` (matrices row by row, B as n x m)."""
        A, B, C, D = self._matrices(p)
        return np.concatenate([[float(self.n), float(self.m), float(self.p),
                                1.0 if self.feedthrough else 0.0],
                               A.reshape(-1), B.reshape(-1), C.reshape(-1), D.reshape(-1)])


# ---- compiled kernels (engine/kernels.py) ---------------------------------------------------
# integrator: p = [upper (n), lower (n), limits, reset]; modes z: FREE 0, HIGH 1, LOW -1
def _integrator_outputs(t, x, z, u, p, y):
    n = x.size
    out = y[0]
    if p[2 * n] != 0.0:
        for i in range(n):
            if z[i] == 1.0:
                out[i] = p[i]
            elif z[i] == -1.0:
                out[i] = p[n + i]
            else:
                out[i] = x[i]
    else:
        for i in range(n):
            out[i] = x[i]


def _integrator_derivatives(t, x, z, u, p, dx):
    n = x.size
    v = u[0]
    if p[2 * n] != 0.0:
        for i in range(n):
            dx[i] = bc(v, i) if z[i] == 0.0 else 0.0
    else:
        for i in range(n):
            dx[i] = bc(v, i)


def _integrator_zero_crossings(t, x, z, u, p, g):
    n = x.size
    if p[2 * n] == 0.0:
        return
    v = u[0]
    for i in range(n):
        du = bc(v, i)
        if z[i] == 0.0:
            g[i] = x[i] - p[i]
            g[n + i] = x[i] - p[n + i]
        else:
            g[i] = du if z[i] == 1.0 else -1.0
            g[n + i] = du if z[i] == -1.0 else 1.0


def _integrator_select_modes(t, x, z, u, p, crossed, fresh):
    n = x.size
    if p[2 * n] == 0.0:
        return
    v = u[0]
    for i in range(n):
        du = bc(v, i)
        if fresh:
            if x[i] >= p[i] and du > 0:
                z[i] = 1.0
            elif x[i] <= p[n + i] and du < 0:
                z[i] = -1.0
            else:
                z[i] = 0.0
        elif z[i] == 0.0:
            if crossed[i] > 0:
                z[i] = 1.0 if du > 0 else 0.0
            elif crossed[n + i] < 0:
                z[i] = -1.0 if du < 0 else 0.0
        elif z[i] == 1.0 and crossed[i] < 0:
            z[i] = 0.0
        elif z[i] == -1.0 and crossed[n + i] > 0:
            z[i] = 0.0


def _integrator_update(t, x, z, u, p, fired):
    # only with reset (the x0 input is u[1]); fired[0] is the reset event
    n = x.size
    if p[2 * n + 1] == 0.0 or not fired[0]:
        return
    x0 = u[1]
    limits = p[2 * n] != 0.0
    for i in range(n):
        v = bc(x0, i)
        if limits:
            # np.clip(v, lower, upper) = minimum(maximum(v, lower), upper), NaN-propagating
            lo = p[n + i]
            hi = p[i]
            if v < lo:
                v = lo
            if v > hi:
                v = hi
        x[i] = v


# transfer function: p = [order, direct, d, a_1..a_n, c_1..c_n]
def _tf_outputs(t, x, z, u, p, y):
    n = int(p[0])
    acc = 0.0
    for k in range(n):
        acc += p[3 + n + k] * x[k]
    if p[1] != 0.0:
        acc = acc + p[2] * u[0][0]
    y[0][0] = acc


def _tf_derivatives(t, x, z, u, p, dx):
    n = int(p[0])
    acc = 0.0
    for k in range(n):
        acc += p[3 + k] * x[k]
    dx[0] = u[0][0] - acc
    for k in range(1, n):
        dx[k] = x[k - 1]


# state space: p = [n, m, q, feedthrough, A (n x n), B (n x m), C (q x n), D (q x m)]
def _ss_outputs(t, x, z, u, p, y):
    n = int(p[0])
    m = int(p[1])
    q = int(p[2])
    ic = 4 + n * n + n * m
    idd = ic + q * n
    v = u[0]
    out = y[0]
    for r in range(q):
        acc = 0.0
        for k in range(n):
            acc += p[ic + r * n + k] * x[k]
        if p[3] != 0.0:
            acc2 = 0.0
            for k in range(m):
                acc2 += p[idd + r * m + k] * v[k]
            acc = acc + acc2
        out[r] = acc


def _ss_derivatives(t, x, z, u, p, dx):
    n = int(p[0])
    m = int(p[1])
    ib = 4 + n * n
    v = u[0]
    for r in range(n):
        acc = 0.0
        for k in range(n):
            acc += p[4 + r * n + k] * x[k]
        acc2 = 0.0
        for k in range(m):
            acc2 += p[ib + r * m + k] * v[k]
        dx[r] = acc + acc2

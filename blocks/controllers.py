"""Discrete controllers: PID, integrator and transfer function in z, sampled by a clock."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from blocksim.engine.block.api import Block, Param, fit
from blocksim.engine.block.helpers import bc, helper
from blocksim.engine.errors import ParameterError
from blocksim.blocks.continuous import _strip_leading_zeros, proper_ratio
from blocksim.blocks.discrete import DiscreteStateSpace

METHODS = ("forward_euler", "backward_euler", "trapezoidal")
#: the share of this sample's input in this sample's output, per method: y_k = x_k + c K T u_k
METHOD_WEIGHT = {"forward_euler": 0.0, "backward_euler": 1.0, "trapezoidal": 0.5}
ANTI_WINDUP = ("none", "clamping", "back_calculation")
NO_WINDUP, CLAMPING, BACK_CALCULATION = 0, 1, 2


@helper
def pid_terms(xi, xf, e, kp, ki, kd, N, Ts, ci, cf, lower, upper, aw, Kb):
    """One sample of the PID: ``(v, u, w, d)``, the unlimited and the limited output, the
    integrator's input and the derivative term, from the states ``xi`` (integrator) and
    ``xf`` (filter) and the error ``e`` (the equations: :class:`DiscretePID`)."""
    if math.isinf(N):
        d = (kd * e - xf) / Ts
    else:
        d = N * (kd * e - xf) / (1.0 + N * Ts * cf)
    w = ki * e
    v0 = kp * e + xi + d
    v = v0 + Ts * ci * w
    if aw == 1:                                   # clamping: no integration outward
        if (v > upper and w > 0.0) or (v < lower and w < 0.0):
            w = 0.0
            v = v0
    elif aw == 2 and (v > upper or v < lower):    # back-calculation, solved for this sample
        lim = upper if v > upper else lower
        a = Ts * ci * Kb
        v = (v + a * lim) / (1.0 + a)
        w = w + Kb * (lim - v)
    u = lower if v < lower else (upper if v > upper else v)
    return v, u, w, d


class DiscretePID(Block):
    """Discrete PID controller with derivative filter, output limits and anti-windup.

    Equation, at each activation k (period ``Ts``; ``e`` the input)::

        parallel:  v = Kp e + I + D,            ideal:  v = Kp (e + I' + D')
        I: the integral of Ki e (Simulink's Ts/(z-1), Ts z/(z-1), Ts/2 (z+1)/(z-1) for
           forward Euler, backward Euler, trapezoidal: ``integrator_method``)
        D: Kd N / (1 + N F(z)), F the same integrators (``filter_method``); N = inf: no
           filter, the backward difference Kd (e_k - e_(k-1)) / Ts
        u = min(max(v, lower), upper)

    In state form (x_I, x_D the integrator's and the filter's states; c = 0, 1, 1/2 for the
    three methods)::

        D_k = N (Kd e_k - x_D) / (1 + N Ts c_D),  x_D <- x_D + Ts D_k
        I_k = x_I + Ts c_I w_k,                   x_I <- x_I + Ts w_k,   w_k = Ki e_k

    The ideal form is the parallel one with Kp, Kp Ki, Kp Kd (Simulink's P (1 + I/s + D
    N s/(s + N)); MATLAB's ``pidstd`` has Ti = 1/Ki, Td = Kd).
    Anti-windup (``anti_windup``): ``clamping`` stops the integration (w = 0) while v lies
    beyond a limit and w pushes it further; ``back_calculation`` integrates w = Ki e + Kb
    (u - v) (with a backward Euler or trapezoidal integrator v depends on w: the two are
    solved together, exactly, for the sample); ``none`` integrates Ki e.
    Reset (``reset``): ``initial`` adds an event input ``reset``: at it both states return to
    I0 and D0; ``bumpless`` adds it and an input ``track``: at it x_I becomes track - Kp e -
    D (the filter keeps its state), so the output goes on from ``track`` without a jump (the
    switch from manual to automatic). A reset event is an activation: the output is computed
    at it too (reset on the sampling clock's ticks for a sampled reset).
    Inputs: e (size 1); with ``reset: bumpless`` also track. Outputs: u (size 1), direct
    feedthrough from e (the Kp e term; also for Kp = 0, which a sweep may change).
    Parameters: Kp, Ki [1/s], Kd [s], N [1/s] (inf: no filter), Ts > 0 [s] (the period of
    the clock on ``in``; another period there is a warning before the run), form,
    integrator_method, filter_method, lower, upper (±inf: none), anti_windup, Kb [1/s], I0,
    D0, reset. With a forward Euler filter N Ts must be below 2 (else the filter is
    unstable: an error).
    Events: event input ``in`` (the sampling clock, required); ``reset`` (with ``reset``).
    Xcos: none (its PID block is continuous; a discrete PID is built there from DLR,
    SATURATION and sums). Simulink: Discrete PID Controller (Discrete-time PID Controller),
    the same equations, state initial conditions, limits and anti-windup methods; its
    external reset is ``reset: initial``; its tracking mode is close to ``bumpless``.
    """

    type_name = "discrete_pid"
    category = "discrete"
    doc_example = {"Ts": 1e-3}
    sample_time_param = "Ts"
    parameters = (
        Param("Kp", "float", 1.0, "proportional gain"),
        Param("Ki", "float", 1.0, "integral gain (ideal form: 1/Ti)", unit="1/s"),
        Param("Kd", "float", 0.0, "derivative gain (ideal form: Td)", unit="s"),
        Param("N", "float", 100.0, "derivative filter coefficient (inf: no filter)", min=0,
              strict=True, unit="1/s", finite=False),
        Param("Ts", "float", doc="sample time: the period of the clock on the event input",
              min=0, strict=True, unit="s"),
        Param("form", "choice", "parallel", "parallel: Kp + Ki I + Kd D; ideal: "
              "Kp (1 + Ki I + Kd D)", choices=("parallel", "ideal")),
        Param("integrator_method", "choice", "forward_euler", "the integral's "
              "discretisation", choices=METHODS),
        Param("filter_method", "choice", "forward_euler", "the derivative filter's "
              "discretisation", choices=METHODS),
        Param("lower", "float", -math.inf, "lower output limit", finite=False),
        Param("upper", "float", math.inf, "upper output limit", finite=False),
        Param("anti_windup", "choice", "none", "what the integrator does while the output "
              "is limited", choices=ANTI_WINDUP),
        Param("Kb", "float", 1.0, "back-calculation gain", min=0, unit="1/s"),
        Param("I0", "float", 0.0, "initial integrator state"),
        Param("D0", "float", 0.0, "initial filter state"),
        Param("reset", "choice", "none", "a reset event input: to I0, D0 (initial) or "
              "bumpless to the track input", choices=("none", "initial", "bumpless")),
    )

    def setup(self, p):
        if not p.lower < p.upper:
            raise ParameterError("lower", f"lower must be below upper, got lower {p.lower:g}, "
                                          f"upper {p.upper:g}")
        if p.filter_method == "forward_euler" and math.isfinite(p.N) and p.N * p.Ts >= 2:
            raise ParameterError("N", f"with a forward Euler filter N Ts must be below 2 (the "
                                      f"filter's pole 1 - N Ts is outside the unit circle), "
                                      f"got N Ts = {p.N * p.Ts:g}: use filter_method: "
                                      "backward_euler, a smaller N, or N: inf (no filter)")
        self.add_input("e", size=1, doc="error (set point minus measurement)")
        if p.reset == "bumpless":
            self.add_input("track", size=1, doc="the output to go on from at a reset")
        self.add_output("u", size=1, depends_on=("e",), doc="control signal")
        self.add_event_input("in")
        if p.reset != "none":
            self.add_event_input("reset")

    def initial_discrete_state(self, p):
        return np.array([p.I0, p.D0], dtype=float)

    def derived(self, p):
        """The parallel gains ``kp, ki, kd``, the methods' weights ``ci, cf`` and the
        anti-windup method ``aw`` (0 none, 1 clamping, 2 back-calculation)."""
        ideal = p.form == "ideal"
        return {"kp": p.Kp, "ki": p.Kp * p.Ki if ideal else p.Ki,
                "kd": p.Kp * p.Kd if ideal else p.Kd,
                "ci": METHOD_WEIGHT[p.integrator_method],
                "cf": METHOD_WEIGHT[p.filter_method],
                "aw": ANTI_WINDUP.index(p.anti_windup)}

    def functions(self):
        f = super().functions()
        cls = type(self)
        update = {"none": cls.update, "initial": cls.update_reset,
                  "bumpless": cls.update_bumpless}[self.params.reset]
        return dataclasses.replace(f, update=update)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v, out, w, d = pid_terms(z[0], z[1], u.e[0], p.kp, p.ki, p.kd, p.N, p.Ts, p.ci, p.cf,
                                 p.lower, p.upper, p.aw, p.Kb)
        y.u[0] = out

    @staticmethod
    def update(t, x, z, u, p, fired):
        v, out, w, d = pid_terms(z[0], z[1], u.e[0], p.kp, p.ki, p.kd, p.N, p.Ts, p.ci, p.cf,
                                 p.lower, p.upper, p.aw, p.Kb)
        z[0] = z[0] + p.Ts * w
        z[1] = z[1] + p.Ts * d

    @staticmethod
    def update_reset(t, x, z, u, p, fired):
        # fired: (in, reset); a reset at a tick wins over the tick's integration
        if fired[1]:
            z[0] = p.I0
            z[1] = p.D0
        elif fired[0]:
            v, out, w, d = pid_terms(z[0], z[1], u.e[0], p.kp, p.ki, p.kd, p.N, p.Ts, p.ci,
                                     p.cf, p.lower, p.upper, p.aw, p.Kb)
            z[0] = z[0] + p.Ts * w
            z[1] = z[1] + p.Ts * d

    @staticmethod
    def update_bumpless(t, x, z, u, p, fired):
        v, out, w, d = pid_terms(z[0], z[1], u.e[0], p.kp, p.ki, p.kd, p.N, p.Ts, p.ci, p.cf,
                                 p.lower, p.upper, p.aw, p.Kb)
        if fired[0]:
            z[1] = z[1] + p.Ts * d
        if fired[1]:
            z[0] = u.track[0] - p.kp * u.e[0] - d
        elif fired[0]:
            z[0] = z[0] + p.Ts * w


class DiscreteIntegrator(Block):
    """Discrete-time integrator (forward Euler, backward Euler or trapezoidal), with limits.

    Equation, at each activation k (period ``Ts``; c = 0, 1, 1/2 for the three methods)::

        y_k = sat(x_k + c K Ts u_k)
        x_(k+1) = sat(x_k + K Ts u_k)            forward Euler
                  y_k                            backward Euler
                  y_k + K Ts/2 u_k               trapezoidal

    sat clamps between ``lower`` and ``upper`` (±inf: no limit); x_0 = initial. Transfer
    functions without limits: K Ts/(z - 1), K Ts z/(z - 1), K Ts/2 (z + 1)/(z - 1).
    With ``reset: true``: an event input ``reset`` and an input ``x0``: at a reset event the
    state becomes sat(x0) (readers activated by the same event see the output before the
    reset, as for the continuous ``integrator``).
    Inputs: u (and x0 with reset). Outputs: y (size of ``initial`` or of u); **direct
    feedthrough for backward Euler and trapezoidal** (y_k holds c K Ts u_k), not for forward
    Euler: only a forward Euler integrator breaks an algebraic loop.
    Parameters: K (gain), Ts > 0 [s] (the period of the clock on ``in``; another period there
    is a warning before the run), method, initial,
    lower, upper, reset (bool).
    Events: event input ``in`` (required); ``reset`` with reset.
    Xcos: none (a DLR 1/(z-1) with a gain; Xcos's DOLLAR_m holds a sample). Simulink:
    Discrete-Time Integrator, the same three methods, equations and limits (its "Limit
    output"); its external reset with an external initial condition is ``reset: true``, and
    there the output at the reset instant is the reset value, here the value before it.
    """

    type_name = "discrete_integrator"
    category = "discrete"
    sample_time_param = "Ts"
    feedthrough_rules = {"y": "direct feedthrough for the backward_euler and trapezoidal "
                              "methods, not for forward_euler (the default)"}
    parameters = (
        Param("K", "float", 1.0, "gain"),
        Param("Ts", "float", doc="sample time: the period of the clock on the event input",
              min=0, strict=True, unit="s"),
        Param("method", "choice", "forward_euler", "the integration rule", choices=METHODS),
        Param("initial", "vector", 0.0, "initial state"),
        Param("lower", "vector", -math.inf, "lower limit", finite=False),
        Param("upper", "vector", math.inf, "upper limit", finite=False),
        Param("reset", "bool", False, "add a reset event input and an x0 input"),
    )

    def setup(self, p):
        n = np.size(p.initial)
        if np.any(np.asarray(p.lower) >= np.asarray(p.upper)):
            raise ParameterError("lower", "lower must be below upper")
        self.add_input("u", size=None if n == 1 else n)
        if p.reset:
            self.add_input("x0", size=None if n == 1 else n)
        direct = p.method != "forward_euler"
        self.add_output("y", size="u", depends_on=("u",) if direct else ())
        self.add_event_input("in")
        if p.reset:
            self.add_event_input("reset")

    @property
    def n(self):
        return self.sizes["y"]

    def initial_discrete_state(self, p):
        x = np.broadcast_to(np.asarray(p.initial, dtype=float), (self.n,)).copy()
        return np.clip(x, fit(p.lower, self.n), fit(p.upper, self.n))

    def initial_outputs(self, p):
        return [self.initial_discrete_state(p)]

    def derived(self, p):
        """``c`` (this sample's share), ``fe`` (forward Euler: the state is clamped), the
        limits fitted to the size."""
        n = self.n
        return {"c": METHOD_WEIGHT[p.method], "fe": p.method == "forward_euler",
                "lower": np.array(fit(p.lower, n), dtype=float),
                "upper": np.array(fit(p.upper, n), dtype=float)}

    def functions(self):
        f = super().functions()
        return dataclasses.replace(f, update=type(self).update_reset if self.params.reset
                                   else f.update)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(z.size):
            y.y[i] = _clamp(z[i] + p.c * p.K * p.Ts * bc(u.u, i), p.lower[i], p.upper[i])

    @staticmethod
    def update(t, x, z, u, p, fired):
        for i in range(z.size):
            z[i] = _integrated(z[i], p.K * p.Ts * bc(u.u, i), p.c, p.fe, p.lower[i],
                               p.upper[i])

    @staticmethod
    def update_reset(t, x, z, u, p, fired):
        # fired: (in, reset); a reset at a tick wins over the tick's integration
        for i in range(z.size):
            if fired[1]:
                z[i] = _clamp(bc(u.x0, i), p.lower[i], p.upper[i])
            elif fired[0]:
                z[i] = _integrated(z[i], p.K * p.Ts * bc(u.u, i), p.c, p.fe, p.lower[i],
                                   p.upper[i])


@helper
def _clamp(v, lower, upper):
    return lower if v < lower else (upper if v > upper else v)


@helper
def _integrated(z, du, c, fe, lower, upper):
    """The next state of one element of discrete_integrator: the sample's output (z + c du,
    clamped) plus the rest of the increment; forward Euler clamps the state itself."""
    nxt = _clamp(z + c * du, lower, upper) + (1.0 - c) * du
    return _clamp(nxt, lower, upper) if fe else nxt


def companion(num, den):
    """(A, B, C, D) of num(z)/den(z) (descending powers, proper) in the controllable
    canonical form Scilab's ``cont_frm`` builds for DLR: x_(k+1) = A x_k + B u_k with the
    last row of A the negated denominator (ascending), B = e_n, C = b - a b_0, D = b_0."""
    num = _strip_leading_zeros(np.asarray(num, dtype=float))
    den = _strip_leading_zeros(np.asarray(den, dtype=float))
    n = den.size - 1
    a = den / den[0]
    b = np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    if n:
        A[:-1, 1:] = np.eye(n - 1)
        A[-1, :] = -a[:0:-1]
        B[-1, 0] = 1.0
    C = (b[:0:-1] - a[:0:-1] * b[0]).reshape(1, n)
    return A, B, C, np.array([[b[0]]])


class DiscreteTransferFunction(Block):
    """Discrete transfer function (SISO, proper) in z, updated at its activations.

    Equation: Y(z) / U(z) = (b_0 z^m + ... + b_m) / (a_0 z^n + ... + a_n), m <= n,
    coefficients in descending powers of z (leading zeros are ignored), zero initial state.
    Realisation (Scilab's ``cont_frm``, as Xcos's DLR): x_(k+1) = A x_k + B u_k, y_k = C x_k
    + D u_k with A the companion matrix whose last row is -(a_n .. a_1)/a_0, B = e_n, C_j =
    (b_(n+1-j) - a_(n+1-j) b_0)/a_0 (numerator padded to n + 1 terms), D = b_0/a_0: at
    activation k the output, then the update, as ``discrete_state_space`` (which runs it).
    Between activations y holds; before the first one it is 0.
    Inputs: u (size 1). Outputs: y (size 1); direct feedthrough only if deg num = deg den
    (b_0 != 0): a strictly proper one breaks algebraic loops (1/(z - 0.5) is a delay
    and a pole).
    Parameters: num, den (lists of numbers in z, descending; den not all zero).
    Events: event input ``in`` (required).
    Xcos: DLR (num(z), den(z) as polynomials; the same realisation, so the same numbers to
    the last bit; before the first activation Xcos outputs D u(start), blocksim 0).
    Simulink: Discrete Transfer Fcn (coefficients in descending powers of z, as here).
    """

    type_name = "discrete_transfer_function"
    category = "discrete"
    xcos = "DLR"
    feedthrough_rules = {"y": "direct feedthrough only if deg num = deg den (not for the "
                              "default 1/(z - 1))"}
    parameters = (
        Param("num", "vector", 1.0, "numerator coefficients, descending powers of z"),
        Param("den", "vector", (1.0, -1.0), "denominator coefficients, descending powers "
              "of z"),
    )

    def setup(self, p):
        num, den = proper_ratio(p.num, p.den, ": its output would depend on future inputs")
        self.n = den.size - 1
        self.feedthrough = num.size == den.size and bool(num[0])
        self.add_input("u", size=1)
        self.add_output("y", size=1, depends_on=None if self.feedthrough else ())
        self.add_event_input("in")

    def initial_discrete_state(self, p):
        return np.zeros(self.n)

    def initial_outputs(self, p):
        return [np.zeros(1)]

    def derived(self, p):
        A, B, C, D = companion(p.num, p.den)
        return {"A": A, "B": B, "C": C, "D": D, "feedthrough": self.feedthrough}

    # the state space's own functions, on the matrices derived() gives
    outputs = staticmethod(DiscreteStateSpace.outputs)
    update = staticmethod(DiscreteStateSpace.update)

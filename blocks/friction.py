"""Friction laws at a motor axle: the friction library.

Every law has the same interface, so they are interchangeable in a diagram (the ``tissue``
block of ``diagrams/mrac_master_slave.yaml``): input ``qd`` (angular velocity at the motor axle
[rad/s]), outputs ``Q`` (torque on the axle [N·m]) and ``F`` (force at the tool [N], opposing
the motion); parameters ``nu`` (gear ratio) and ``S`` (arm length [m]) map between the two: the
tool speed is v = ν S q̇ and the torque of a force F is Q = ν S F.

Here, as Python blocks: the paper's tissue (eq. 4), linear drag (eq. 2), a one-line law
(``friction_expr``), Dahl, LuGre and Karnopp. Coulomb + viscous and Stribeck are YAML
subsystems in ``blocks/library/`` (``type: coulomb_viscous``, ``type: stribeck``), and
``examples/plugins/my_friction.py`` is a user's Python file (``plugins:``); nothing of this is
special-cased in the engine. ``docs/compose-a-block.md`` shows how to write another one.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.diagram.expr import (KernelName, compile_expression, context_kernel_names,
                                          expression_functions, translate_expression)
from blocksim.engine.errors import ExpressionError, ParameterError


class _AxleFriction(Block):
    category = "friction"
    _common = (
        Param("nu", "float", 0.1, "gear ratio (tool speed v = ν S q̇)"),
        Param("S", "float", 0.05, "arm length", unit="m"),
    )

    def setup(self, p):
        self.add_input("qd", doc="angular velocity at the motor axle [rad/s]")
        self.add_output("Q", size="qd", doc="torque on the motor axle", unit="N·m")
        self.add_output("F", size="qd", doc="force at the tool", unit="N")


class TissueFriction(_AxleFriction):
    """The soft tissue's drag (the paper's eq. 4), which shows slipping.

    Equation, with the tool-side speed variable w = ν q̇ (as printed in the paper)::

        F_w = −( C_w σ₂(w / D_w) − A_w (w / D_w)³ / (1 + (w / B_w)⁴) ),   σ₂(x) = x/(1+|x|)
        Q_ext = ν S F_w

    The force opposes the motion and, over a range of speeds, *falls* as the speed rises (the
    slipping of wet tissue); the reference material (``linear_drag``) does not.
    Inputs: qd [rad/s]. Outputs: Q (torque on the axle) [N·m], F (force F_w) [N].
    Parameters: Aw [N], Bw, Dw [the paper's unit s/rad: speeds in rad/s of ν q̇], Cw [N],
    nu, S. Defaults: the paper's "drastic friction" case Aw = Cw = 30 N, Bw = Dw = 0.2.
    """

    type_name = "tissue_friction"
    parameters = (
        Param("Aw", "float", 30.0, "slipping amplitude", unit="N"),
        Param("Bw", "float", 0.2, "speed scale of the slipping decay", min=0, strict=True),
        Param("Cw", "float", 30.0, "saturating drag amplitude", unit="N"),
        Param("Dw", "float", 0.2, "speed scale of the drag", min=0, strict=True),
    ) + _AxleFriction._common

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.nu * p.S
        for i in range(y.F.size):
            w = p.nu * u.qd[i]
            r = w / p.Dw
            f = -(p.Cw * (r / (1.0 + abs(r))) - p.Aw * r ** 3 / (1.0 + (w / p.Bw) ** 4))
            y.F[i] = f
            y.Q[i] = k * f


class LinearDrag(_AxleFriction):
    """Linear (viscous) drag of the reference material (the paper's eq. 2).

    Equation: v = ν S q̇ (tool speed), F = −C v, Q = ν S F = −C ν² S² q̇.
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N].
    Parameters: C [N·s/m] (the paper's C_id = 1.2e4), nu, S.
    """

    type_name = "linear_drag"
    parameters = (Param("C", "float", 1.2e4, "linear drag coefficient", unit="N·s/m"),) \
        + _AxleFriction._common

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.nu * p.S
        for i in range(y.F.size):
            f = -p.C * (k * u.qd[i])
            y.F[i] = f
            y.Q[i] = k * f


class FrictionExpr(_AxleFriction):
    """A static friction law written as one expression of the tool speed: one line of YAML.

    Equation: v = ν S q̇, F = expr(v, qd, context names), Q = ν S F. For example
    ``{type: friction_expr, F: "-(Fc*sign(v) + Fv*v)", zero_crossing: true, nu: nu, S: S}``
    with ``Fc``, ``Fv`` from the diagram's context (write the minus sign: F opposes motion).
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N] (direct feedthrough).
    Parameters: F (expression text in ``v`` [m/s], ``qd`` [rad/s] and context names),
    zero_crossing (bool, default false), nu, S.
    Events: with ``zero_crossing: true`` every discontinuous operator (``sign``, ``abs``,
    comparisons, ``min``/``max``, the condition of ``a if c else b``) gets a surface, located
    by the engine, exactly as in the ``expression`` block (whose language this is).
    Xcos: none (an EXPRESSION between two gains, packaged with the friction interface). The
    ``expression`` block writes the same law as ``-(Fc*sign(u1) + Fv*u1)`` with input v.
    """

    type_name = "friction_expr"
    parameters = (
        Param("F", "expr", doc="the force [N] as an expression of v [m/s], qd and context "
                               "names, e.g. -(Fc*sign(v) + Fv*v)"),
        Param("zero_crossing", "bool", False, "locate the switching of sign, abs, "
                                              "comparisons, min, max"),
    ) + _AxleFriction._common

    def setup(self, p):
        super().setup(p)
        allowed = set(self.context) | {"v", "qd"}
        try:
            self.expr = compile_expression(p.F, allowed, zero_crossing=p.zero_crossing)
        except ExpressionError as exc:
            raise ParameterError("F", str(exc)) from None
        self.zc = bool(p.zero_crossing)
        self.env = {k: _as_value(self.context[k]) for k in self.expr.names
                    if k not in ("v", "qd")}
        self._fns = {}          # qd's size -> the generated Functions (None: not computable)

    @property
    def n_zero_crossings(self):
        return self.expr.n_surfaces if self.zc else 0

    def check_sizes(self):
        if self.zc and self.sizes.get("qd", 1) != 1:
            return "with zero_crossing the input qd must have size 1"
        if self._functions() is None:
            return f"parameter 'F': {self._cannot()}"
        return None

    def initial_discrete_state(self, p):
        return np.ones(self.expr.n_surfaces) if self.zc else np.zeros(0)

    def derived(self, p):
        # the context values the expression reads: data of the run, read as p.ctx[k]
        lay = self._layout()
        return {"ctx": lay[1]} if lay is not None and lay[1].size else {}

    # the one implementation: the expression translated to source (engine.diagram.expr),
    # which both engines run; the names it reads: qd = u.qd, v = ν S qd, context = p.ctx
    def _layout(self):
        ctx = context_kernel_names(self.env, "ctx")
        if ctx is None:
            return None
        names, vals = ctx
        n = self.sizes.get("qd", 1)
        names["qd"] = KernelName("u.qd[{i}]", n)
        names["v"] = KernelName("p.nu * p.S * u.qd[{i}]", n)
        return names, vals

    def _functions(self):
        n = self.sizes.get("qd", 1)
        if n not in self._fns:
            lay = self._layout()
            tr = None if lay is None else translate_expression(self.expr, lay[0])
            self._fns[n] = None if tr is None else expression_functions(
                tr, n, ("y.Q[{i}] = p.nu * p.S * _v", "y.F[{i}] = _v"), "friction_expr",
                self.zc)
        return self._fns[n]

    def _cannot(self) -> str:
        return (f"the expression cannot be computed for qd of size "
                f"{self.sizes.get('qd', 1)}: its values must be numbers or flat lists of "
                f"one size (or size 1), a list [..] must list numbers, float() takes a "
                f"number")

    def functions(self):
        fns = self._functions()
        if fns is None:
            raise ParameterError("F", self._cannot())
        return fns


def _as_value(v):
    return np.asarray(v, dtype=float) if isinstance(v, (list, tuple)) else v


class DahlFriction(_AxleFriction):
    """Dahl's dynamic friction (Dahl 1968): a force that builds up like a spring, then saturates.

    Equation, with v = ν S q̇ and the internal friction force φ (state, φ(0) = F0)::

        dφ/dt = σ₀ v · |1 − (φ/Fc) sgn v|^α · sgn(1 − (φ/Fc) sgn v)
        F = −φ,   Q = ν S F

    With α = 1 this is dφ/dt = σ₀ (v − |v| φ / Fc); at constant v > 0 from φ(0) = 0,
    φ(t) = Fc (1 − exp(−σ₀ v t / Fc)), so F → −Fc (Coulomb) after a "distance" Fc/σ₀.
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N] (no direct feedthrough: F is the state, so
    the block breaks algebraic loops).
    Parameters: sigma0 (rest stiffness σ₀ [N/m]), Fc (Coulomb force [N]), alpha (shape, α > 0),
    F0 (initial force [N]), nu, S.
    Reference: P. R. Dahl, "A solid friction model", The Aerospace Corporation, TOR-0158
    (3107-18)-1, 1968. Xcos: none.
    """

    type_name = "dahl_friction"
    parameters = (
        Param("sigma0", "float", 1e5, "rest stiffness", min=0, strict=True, unit="N/m"),
        Param("Fc", "float", 1.0, "Coulomb force", min=0, strict=True, unit="N"),
        Param("alpha", "float", 1.0, "shape exponent", min=0, strict=True),
        Param("F0", "float", 0.0, "initial friction force", unit="N"),
    ) + _AxleFriction._common

    def setup(self, p):
        self.add_input("qd", size=1, doc="angular velocity at the motor axle [rad/s]")
        self.add_output("Q", size=1, depends_on=(), doc="torque on the motor axle", unit="N·m")
        self.add_output("F", size=1, depends_on=(), doc="force at the tool", unit="N")

    def initial_continuous_state(self, p):
        return np.array([p.F0])

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        v = p.nu * p.S * u.qd[0]
        r = 1.0 - x[0] / p.Fc * np.sign(v)
        if p.alpha == 1.0:
            dx[0] = p.sigma0 * v * r
        else:
            dx[0] = p.sigma0 * v * abs(r) ** p.alpha * np.sign(r)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        f = -x[0]
        y.Q[0] = p.nu * p.S * f
        y.F[0] = f


def stribeck_curve(v, Fc, Fs, vs, Fv=0.0):
    """The Stribeck friction magnitude g(v) sgn v + Fv v, g(v) = Fc + (Fs − Fc) exp(−(v/vs)²)."""
    return np.sign(v) * (Fc + (Fs - Fc) * np.exp(-(v / vs) ** 2)) + Fv * v


class LuGreFriction(_AxleFriction):
    """The LuGre dynamic friction model (Canudas de Wit, Olsson, Åström, Lischinsky 1995).

    Equation, with v = ν S q̇ and the mean bristle deflection z [m] (state, z(0) = z0)::

        g(v)  = Fc + (Fs − Fc) exp(−(v/vs)²)          (the Stribeck curve)
        dz/dt = v − σ₀ |v| z / g(v)
        F     = −(σ₀ z + σ₁ dz/dt + σ₂ v),   Q = ν S F

    At a constant velocity z settles at g(v) sgn(v)/σ₀, and F at −(g(v) sgn v + σ₂ v): the
    Stribeck curve (``type: stribeck`` with Fv = σ₂). Around v = 0 the bristles act as a
    stiff spring (pre-sliding displacement), so stiction needs no switching.
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N] (direct feedthrough, through σ₁ and σ₂).
    Parameters: sigma0 [N/m], sigma1 [N·s/m], sigma2 (viscous) [N·s/m], Fc, Fs [N],
    vs [m/s], z0 [m], nu, S. Defaults: the paper's example (σ₀ = 1e5, σ₁ = √1e5, σ₂ = 0.4,
    Fc = 1, Fs = 1.5, vs = 0.001).
    Reference: C. Canudas de Wit, H. Olsson, K. J. Åström, P. Lischinsky, "A new model for
    control of systems with friction", IEEE Trans. Automatic Control 40(3):419-425, 1995.
    Xcos: none.
    """

    type_name = "lugre_friction"
    parameters = (
        Param("sigma0", "float", 1e5, "bristle stiffness", min=0, strict=True, unit="N/m"),
        Param("sigma1", "float", 1e5 ** 0.5, "bristle damping", min=0, unit="N·s/m"),
        Param("sigma2", "float", 0.4, "viscous coefficient", min=0, unit="N·s/m"),
        Param("Fc", "float", 1.0, "Coulomb force", min=0, strict=True, unit="N"),
        Param("Fs", "float", 1.5, "stiction force", min=0, strict=True, unit="N"),
        Param("vs", "float", 1e-3, "Stribeck velocity", min=0, strict=True, unit="m/s"),
        Param("z0", "float", 0.0, "initial bristle deflection", unit="m"),
    ) + _AxleFriction._common

    def setup(self, p):
        self.add_input("qd", size=1, doc="angular velocity at the motor axle [rad/s]")
        self.add_output("Q", size=1, doc="torque on the motor axle", unit="N·m")
        self.add_output("F", size=1, doc="force at the tool", unit="N")

    def initial_continuous_state(self, p):
        return np.array([p.z0])

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        v = p.nu * p.S * u.qd[0]
        g = p.Fc + (p.Fs - p.Fc) * math.exp(-(v / p.vs) ** 2)
        dx[0] = v - p.sigma0 * abs(v) * x[0] / g

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = p.nu * p.S * u.qd[0]
        g = p.Fc + (p.Fs - p.Fc) * math.exp(-(v / p.vs) ** 2)
        dz = v - p.sigma0 * abs(v) * x[0] / g
        f = -(p.sigma0 * x[0] + p.sigma1 * dz + p.sigma2 * v)
        y.Q[0] = p.nu * p.S * f
        y.F[0] = f


class KarnoppFriction(_AxleFriction):
    """Karnopp's stick–slip friction (Karnopp 1985), with a stick velocity band.

    Equation, with v = ν S q̇ and the band |v| < Δv counted as "stuck"::

        slipping, |v| ≥ Δv:  F = −(Fc sgn v + Fv v)
        sticking, |v| < Δv:  F = −sat(Fa, Fs)      with the applied force Fa (input, optional)
                             F = −Fs v / Δv         without it (the default)

    Karnopp's model holds the body at rest by balancing the applied force Fa (up to the
    stiction force Fs) inside the band, and needs Fa as an input: set
    ``applied_force: true`` to get an input ``Fa`` [N] (the tool-side force of everything but
    friction, positive along v). A friction block in the MRAC diagram has only the velocity,
    so by default the band is a stiff damper that reaches ±Fs at the band's edges: it stops
    a body whose driving force is below Fs within Δv of rest, and releases it with the drop
    from Fs to Fc (the stick–slip jump) once the force exceeds Fs.
    Inputs: qd [rad/s] (and Fa [N] with ``applied_force``). Outputs: Q [N·m], F [N].
    Parameters: Fc, Fs [N], Fv [N·s/m], dv (band half-width Δv [m/s]), applied_force, nu, S.
    Events: two zero-crossing surfaces, v − Δv and v + Δv: the zone (slip −, stick, slip +)
    is a mode frozen during each solver step and switched at the located crossing. With
    ``applied_force``, two more, Fa − Fs and Fa + Fs: whether the stuck body's applied force
    is within the stiction force, so that breakaway is located too (a corner of sat(Fa, Fs)
    inside a step would otherwise be stepped over, its time off by the step's error).
    Reference: D. Karnopp, "Computer simulation of stick-slip friction in mechanical dynamic
    systems", ASME J. Dynamic Systems, Measurement, and Control 107(1):100-103, 1985.
    Xcos: none.
    """

    type_name = "karnopp_friction"
    parameters = (
        Param("Fc", "float", 1.0, "Coulomb (sliding) force", min=0, unit="N"),
        Param("Fs", "float", 1.5, "stiction (breakaway) force", min=0, unit="N"),
        Param("Fv", "float", 0.0, "viscous coefficient", min=0, unit="N·s/m"),
        Param("dv", "float", 1e-4, "stick band half-width", min=0, strict=True, unit="m/s"),
        Param("applied_force", "bool", False, "add an input Fa: the applied force [N]"),
    ) + _AxleFriction._common

    def setup(self, p):
        self.add_input("qd", size=1, doc="angular velocity at the motor axle [rad/s]")
        if p.applied_force:
            self.add_input("Fa", size=1, doc="applied tool-side force, positive along v [N]")
        self.add_output("Q", size=1, doc="torque on the motor axle", unit="N·m")
        self.add_output("F", size=1, doc="force at the tool", unit="N")

    @property
    def n_zero_crossings(self):
        return 4 if self.params.applied_force else 2

    def initial_discrete_state(self, p):
        return np.ones(4 if p.applied_force else 2)

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        v = p.nu * p.S * u.qd[0]
        g[0] = v - p.dv
        g[1] = v + p.dv

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if fresh:                          # the zone from the sign of each surface
            v = p.nu * p.S * u.qd[0]
            z[0] = -1.0 if v - p.dv < 0 else 1.0
            z[1] = -1.0 if v + p.dv < 0 else 1.0
        else:
            for i in range(2):
                if crossed[i] != 0:
                    z[i] = float(crossed[i])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = p.nu * p.S * u.qd[0]
        if z[0] > 0:                       # above the band: slipping forward
            f = -(p.Fc + p.Fv * v)
        elif z[1] < 0:                     # below the band: slipping backward
            f = -(-p.Fc + p.Fv * v)
        else:                              # in the band: a stiff damper
            f = -p.Fs * v / p.dv
        y.Q[0] = p.nu * p.S * f
        y.F[0] = f

    @staticmethod
    def outputs_applied_force(t, x, z, u, p, y):
        """``outputs`` with the input Fa (``applied_force: true``)."""
        v = p.nu * p.S * u.qd[0]
        if z[0] > 0:
            f = -(p.Fc + p.Fv * v)
        elif z[1] < 0:
            f = -(-p.Fc + p.Fv * v)
        elif z[2] > 0:                     # in the band, Fa above +Fs: breaking away
            f = -p.Fs
        elif z[3] < 0:                     # in the band, Fa below -Fs
            f = p.Fs
        else:                              # in the band: balances Fa exactly
            f = -u.Fa[0]
        y.Q[0] = p.nu * p.S * f
        y.F[0] = f

    @staticmethod
    def zero_crossings_applied_force(t, x, z, u, p, g):
        v = p.nu * p.S * u.qd[0]
        g[0] = v - p.dv
        g[1] = v + p.dv
        g[2] = u.Fa[0] - p.Fs
        g[3] = u.Fa[0] + p.Fs

    @staticmethod
    def select_modes_applied_force(t, x, z, u, p, crossed, fresh):
        if fresh:
            v = p.nu * p.S * u.qd[0]
            z[0] = -1.0 if v - p.dv < 0 else 1.0
            z[1] = -1.0 if v + p.dv < 0 else 1.0
            z[2] = -1.0 if u.Fa[0] - p.Fs < 0 else 1.0
            z[3] = -1.0 if u.Fa[0] + p.Fs < 0 else 1.0
        else:
            for i in range(4):
                if crossed[i] != 0:
                    z[i] = float(crossed[i])

    def functions(self):
        # the input Fa exists only with applied_force: the outputs that read it
        fns = super().functions()
        if self.params.applied_force:
            fns = dataclasses.replace(
                fns, outputs=KarnoppFriction.outputs_applied_force,
                zero_crossings=KarnoppFriction.zero_crossings_applied_force,
                select_modes=KarnoppFriction.select_modes_applied_force)
        return fns

"""Actuators: a plain DC motor, the paper's motor-driven arm (eq. 3) and a rigid inertia."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from blocksim.engine.block.api import Block, Param


class PlainDCMotor(Block):
    """DC motor: voltage in, speed and angle out (armature circuit and rotor, no load arm).

    Equation (SI)::

        L di/dt = V - R i - K w
        J dw/dt = K i - b w - T_load
          dθ/dt = w

    State: x = [θ, w, i], initial values theta0, w0, i0 (default 0). Steady state at a
    constant V (no load): w = K V / (K² + b R); time constants L/R (electrical) and about
    J R / (K² + b R) (mechanical). Transfer function V -> w: K / ((L s + R)(J s + b) + K²).
    Inputs: V (armature voltage [V]); with ``load: true`` also T_load (load torque on the
    shaft [N·m], opposing the motion when positive).
    Outputs: theta [rad], w [rad/s], i [A], T [N·m] (electromagnetic torque K i); none is
    direct feedthrough (all come from the state), so a controller fed by w and driving V is
    not an algebraic loop.
    Parameters: R [Ω], L [H], K [N·m/A = V·s/rad], J [kg·m²], b [N·m·s/rad], load (bool),
    theta0, w0, i0. Defaults: a small 12 V permanent-magnet motor (R = 1 Ω, L = 0.5 mH,
    K = 0.02 N·m/A, J = 2e-5 kg·m², b = 1e-5 N·m·s/rad): 48.8 rad/s per volt at no load
    (5590 rpm at 12 V), stall torque 0.24 N·m and 12 A at 12 V, L/R = 0.5 ms, mechanical
    time constant 49 ms.
    Xcos: none (built there from integrators and gains, or Modelica's electrical library).
    Simulink: Simscape Electrical's DC Motor with its electrical and mechanical ports
    reduced to a voltage input and a speed output. The paper's arm (a point mass on a lever,
    a load-torque input that must be wired) is ``dc_motor``.
    """

    type_name = "dc_motor_plain"
    category = "domain"
    parameters = (
        Param("R", "float", 1.0, "armature resistance", min=0, strict=True, unit="Ω"),
        Param("L", "float", 0.5e-3, "armature inductance", min=0, strict=True, unit="H"),
        Param("K", "float", 0.02, "torque constant (= back-EMF constant)", unit="N·m/A"),
        Param("J", "float", 2e-5, "rotor (and load) inertia", min=0, strict=True,
              unit="kg·m²"),
        Param("b", "float", 1e-5, "viscous friction", min=0, unit="N·m·s/rad"),
        Param("load", "bool", False, "add a load-torque input T_load"),
        Param("theta0", "float", 0.0, "initial angle", unit="rad"),
        Param("w0", "float", 0.0, "initial speed", unit="rad/s"),
        Param("i0", "float", 0.0, "initial current", unit="A"),
    )

    def setup(self, p):
        self.add_input("V", size=1, doc="armature voltage [V]")
        if p.load:
            self.add_input("T_load", size=1, doc="load torque [N·m]")
        self.add_output("theta", size=1, depends_on=(), doc="shaft angle", unit="rad")
        self.add_output("w", size=1, depends_on=(), doc="shaft speed", unit="rad/s")
        self.add_output("i", size=1, depends_on=(), doc="armature current", unit="A")
        self.add_output("T", size=1, depends_on=(), doc="electromagnetic torque K i",
                        unit="N·m")

    def initial_continuous_state(self, p):
        return np.array([p.theta0, p.w0, p.i0])

    def functions(self):
        f = super().functions()
        cls = type(self)
        return dataclasses.replace(f, derivatives=cls.derivatives_loaded if self.params.load
                                   else cls.derivatives)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.theta[0] = x[0]
        y.w[0] = x[1]
        y.i[0] = x[2]
        y.T[0] = p.K * x[2]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = x[1]
        dx[1] = (p.K * x[2] - p.b * x[1]) / p.J
        dx[2] = (u.V[0] - p.R * x[2] - p.K * x[1]) / p.L

    @staticmethod
    def derivatives_loaded(t, x, z, u, p, dx):
        dx[0] = x[1]
        dx[1] = (p.K * x[2] - p.b * x[1] - u.T_load[0]) / p.J
        dx[2] = (u.V[0] - p.R * x[2] - p.K * x[1]) / p.L


class DCMotor(Block):
    """DC-motor-driven arm with a point mass at its end (the paper's eq. 3).

    Equation (all at the motor axle, SI)::

        q̈  = (Q_e + Q_ext − b q̇ − m g S sin(ν q)) / Θ
        Q̇_e = (−R Q_e − K² q̇ + K U) / L

    State: x = [q, q̇, Q_e], initial values q0, qd0, Qe0 (default 0).
    Inputs: U (control voltage [V]), Q_ext (external torque on the axle [N·m]).
    Outputs: q [rad], qd [rad/s], qdd [rad/s²], Qe [N·m] (electromagnetic torque).
    Feedthrough: q, qd, Qe come from the state; qdd depends on Q_ext directly but not on U
    (U acts on Q̇_e only), so a friction law fed by qd and feeding Q_ext is not a loop.
    Parameters: R [Ω], L [H], Theta [kg·m²], b [N·m·s/rad], K [N·m/A = V·s/rad], m [kg],
    g [m/s²], S [m] (arm length), nu (gear ratio), q0, qd0, Qe0. Defaults: the paper's
    values (R = 1, L = 0.5, Θ = 0.01, b = 0.1, K = 0.01, m = 0.01, g = 9.81, S = 0.05, ν = 0.1).
    Xcos: none (the paper built it from integrators and gains); this block is the same
    equations in one place. A plain motor (no arm, no load input to wire) is
    ``dc_motor_plain``.
    """

    type_name = "dc_motor"
    category = "domain"
    parameters = (
        Param("R", "float", 1.0, "coil resistance", min=0, strict=True, unit="Ω"),
        Param("L", "float", 0.5, "coil inductance", min=0, strict=True, unit="H"),
        Param("Theta", "float", 0.01, "rotor inertia", min=0, strict=True, unit="kg·m²"),
        Param("b", "float", 0.1, "viscous friction of the axle", unit="N·m·s/rad"),
        Param("K", "float", 0.01, "torque coefficient", unit="N·m/A"),
        Param("m", "float", 0.01, "point mass at the arm's end", unit="kg"),
        Param("g", "float", 9.81, "gravitational acceleration", unit="m/s²"),
        Param("S", "float", 0.05, "arm length", unit="m"),
        Param("nu", "float", 0.1, "gear ratio (tool angle = ν q)"),
        Param("q0", "float", 0.0, "initial angle", unit="rad"),
        Param("qd0", "float", 0.0, "initial angular velocity", unit="rad/s"),
        Param("Qe0", "float", 0.0, "initial electromagnetic torque", unit="N·m"),
    )

    def setup(self, p):
        self.add_input("U", size=1, doc="control voltage [V]")
        self.add_input("Q_ext", size=1, doc="external torque on the axle [N·m]")
        self.add_output("q", size=1, depends_on=(), doc="axle angle", unit="rad")
        self.add_output("qd", size=1, depends_on=(), doc="axle angular velocity", unit="rad/s")
        self.add_output("qdd", size=1, depends_on=("Q_ext",),
                        doc="axle angular acceleration", unit="rad/s²")
        self.add_output("Qe", size=1, depends_on=(), doc="electromagnetic torque", unit="N·m")

    def initial_continuous_state(self, p):
        return np.array([p.q0, p.qd0, p.Qe0])

    derivatives_use_outputs = True      # q̈ is an output and a derivative: computed once

    @staticmethod
    def outputs(t, x, z, u, p, y):
        q, qd, qe = x[0], x[1], x[2]
        y.q[0] = q
        y.qd[0] = qd
        y.qdd[0] = (qe + u.Q_ext[0] - p.b * qd - p.m * p.g * p.S * math.sin(p.nu * q)) / p.Theta
        y.Qe[0] = qe

    @staticmethod
    def state_outputs(t, x, z, p, y):
        y.q[0] = x[0]
        y.qd[0] = x[1]
        y.Qe[0] = x[2]

    @staticmethod
    def derivatives(t, x, z, u, p, y, dx):
        dx[0] = x[1]
        dx[1] = y.qdd[0]
        dx[2] = (-p.R * x[2] - p.K * p.K * x[1] + p.K * u.U[0]) / p.L

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        # x = [q, q̇, Q_e], u = [U, Q_ext], y = [q, q̇, q̈, Q_e]
        dqdd_dq = -p.m * p.g * p.S * p.nu * math.cos(p.nu * x[0]) / p.Theta
        A[0, 1] = 1.0
        A[1, 0] = dqdd_dq
        A[1, 1] = -p.b / p.Theta
        A[1, 2] = 1.0 / p.Theta
        A[2, 1] = -p.K * p.K / p.L
        A[2, 2] = -p.R / p.L
        B[1, 1] = 1.0 / p.Theta
        B[2, 0] = p.K / p.L
        C[0, 0] = 1.0
        C[1, 1] = 1.0
        C[2, 0] = dqdd_dq
        C[2, 1] = -p.b / p.Theta
        C[2, 2] = 1.0 / p.Theta
        C[3, 2] = 1.0
        D[2, 1] = 1.0 / p.Theta


class Inertia(Block):
    """A rigid body turning about an axle: q̈ = T / I, integrated twice.

    Equation: q̈ = T / I, with state x = [q, q̇] (initial q0, qd0).
    Inputs: T (total torque [N·m]). Outputs: q, qd (from the state), qdd (= T/I, direct
    feedthrough from T).
    Parameters: I > 0 [kg·m²], q0, qd0.
    Xcos: two INTEGRAL_m and a GAINBLK 1/I.
    """

    type_name = "inertia"
    category = "domain"
    parameters = (
        Param("I", "float", doc="moment of inertia", min=0, strict=True, unit="kg·m²"),
        Param("q0", "float", 0.0, "initial angle", unit="rad"),
        Param("qd0", "float", 0.0, "initial angular velocity", unit="rad/s"),
    )

    def setup(self, p):
        self.add_input("T", size=1, doc="torque [N·m]")
        self.add_output("q", size=1, depends_on=(), unit="rad")
        self.add_output("qd", size=1, depends_on=(), unit="rad/s")
        self.add_output("qdd", size=1, unit="rad/s²")

    def initial_continuous_state(self, p):
        return np.array([p.q0, p.qd0])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.q[0] = x[0]
        y.qd[0] = x[1]
        y.qdd[0] = u.T[0] / p.I

    @staticmethod
    def state_outputs(t, x, z, p, y):
        y.q[0] = x[0]
        y.qd[0] = x[1]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = x[1]
        dx[1] = u.T[0] / p.I

"""Kinematic tracking policies and the approximate inverse model of the paper (eqs. 1, 5, 6)."""
from __future__ import annotations

import math

from blocksim.engine.block.api import Block, Param
from blocksim.engine.block.helpers import bc


class PDTracking(Block):
    """Kinematically prescribed PD-type tracking (the paper's eq. 1: the surgeon).

    Equation: (d/dt + Λ)² (q_ref − q) = 0, i.e.::

        q̈_des = q̈_ref + 2Λ (q̇_ref − q̇) + Λ² (q_ref − q)

    (the paper prints q̇^N where q̈^N is meant; MODEL.md fixes it).
    Inputs: q_ref, qd_ref, qdd_ref, q, qd. Outputs: qdd_des. Direct feedthrough.
    Parameters: Lambda > 0 [1/s] (Λ_M = 2 in the paper).
    """

    type_name = "pd_tracking"
    category = "domain"
    parameters = (Param("Lambda", "float", 2.0, "time-exponent Λ", min=0, strict=True,
                        unit="1/s"),)

    def setup(self, p):
        for n in ("q_ref", "qd_ref", "qdd_ref", "q", "qd"):
            self.add_input(n)
        self.add_output("qdd_des", unit="rad/s²")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        # the inputs broadcast as numpy does (size 1 repeats)
        L = p.Lambda
        for i in range(y.qdd_des.size):
            y.qdd_des[i] = (bc(u.qdd_ref, i) + 2 * L * (bc(u.qd_ref, i) - bc(u.qd, i))
                            + L * L * (bc(u.q_ref, i) - bc(u.q, i)))


class PIDTracking(Block):
    """Kinematically prescribed PID-type tracking (the paper's eq. 5: the slave's policy).

    Equation: (d/dt + Λ)³ ∫(q_ref − q) = 0, i.e.::

        q̈_des = q̈_ref + Λ³ e_I + 3Λ² (q_ref − q) + 3Λ (q̇_ref − q̇),  e_I = ∫ (q_ref − q) dt

    Inputs: q_ref, qd_ref, qdd_ref, q, qd, e_int (the error integral, from an integrator).
    Outputs: qdd_des. Direct feedthrough.
    Parameters: Lambda > 0 [1/s] (Λ_S = 1 in the paper).
    """

    type_name = "pid_tracking"
    category = "domain"
    parameters = (Param("Lambda", "float", 1.0, "time-exponent Λ", min=0, strict=True,
                        unit="1/s"),)

    def setup(self, p):
        for n in ("q_ref", "qd_ref", "qdd_ref", "q", "qd", "e_int"):
            self.add_input(n)
        self.add_output("qdd_des", unit="rad/s²")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        # the inputs broadcast as numpy does (size 1 repeats)
        L = p.Lambda
        L3 = L ** 3
        for i in range(y.qdd_des.size):
            y.qdd_des[i] = (bc(u.qdd_ref, i) + L3 * bc(u.e_int, i)
                            + 3 * L * L * (bc(u.q_ref, i) - bc(u.q, i))
                            + 3 * L * (bc(u.qd_ref, i) - bc(u.qd, i)))


class DCMotorInverse(Block):
    """Approximate (order-reduced) inverse model of the DC motor (the paper's eq. 6).

    The controller's model: the reference material's linear drag instead of the tissue,
    Q̂_ext = −C ν² S² q̇, and Q̇_e ≈ 0 (the electric part is taken as fast)::

        Q_e^Des = Θ q̈_req + b q̇ + m g S sin(ν q) − Q̂_ext
        U       = (R / K) Q_e^Des + K q̇

    Inputs: qdd_req (the acceleration to realize), q, qd (the measured state).
    Outputs: U [V], Qe_des [N·m]. Direct feedthrough.
    Parameters: the motor's R, K, Theta, b, m, g, S, nu (as in ``dc_motor``, defaults the
    paper's) and C, the drag coefficient of the model's external torque (C_id = 1.2e4 N·s/m;
    0 for a model without external torque).
    """

    type_name = "dc_motor_inverse"
    category = "domain"
    parameters = (
        Param("R", "float", 1.0, "coil resistance", unit="Ω"),
        Param("K", "float", 0.01, "torque coefficient", unit="N·m/A"),
        Param("Theta", "float", 0.01, "rotor inertia", unit="kg·m²"),
        Param("b", "float", 0.1, "viscous friction", unit="N·m·s/rad"),
        Param("m", "float", 0.01, "point mass", unit="kg"),
        Param("g", "float", 9.81, "gravitational acceleration", unit="m/s²"),
        Param("S", "float", 0.05, "arm length", unit="m"),
        Param("nu", "float", 0.1, "gear ratio"),
        Param("C", "float", 1.2e4, "drag coefficient of the modelled external torque",
              unit="N·s/m"),
    )

    def setup(self, p):
        for n in ("qdd_req", "q", "qd"):
            self.add_input(n, size=1)
        self.add_output("U", size=1, unit="V")
        self.add_output("Qe_des", size=1, unit="N·m")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        qdd, q, qd = u.qdd_req[0], u.q[0], u.qd[0]
        q_ext_model = -p.C * p.nu * p.nu * p.S * p.S * qd
        qe_des = p.Theta * qdd + p.b * qd + p.m * p.g * p.S * math.sin(p.nu * q) - q_ext_model
        y.U[0] = (p.R / p.K) * qe_des + p.K * qd
        y.Qe_des[0] = qe_des

"""Friction laws at a motor axle: the paper's soft tissue (eq. 4) and linear drag (eq. 2).

Every law here has the same interface, so they are interchangeable in a diagram:
input ``qd`` (angular velocity at the motor axle [rad/s]), outputs ``Q`` (torque on the axle
[N·m]) and ``F`` (force at the tool [N]); parameters ``nu`` (gear ratio) and ``S`` (arm
length [m]) map between the two: the tool speed is v = ν S q̇ and the torque of a force F is
Q = ν S F.
"""
from __future__ import annotations

import numpy as np

from engine.block import Block, Param


def sigma2(x):
    """σ₂(x) = x / (1 + |x|)."""
    return x / (1.0 + np.abs(x))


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

    def force(self, v, p):  # pragma: no cover - abstract
        raise NotImplementedError

    def outputs(self, t, x, z, u, p):
        f = self.force(p.nu * p.S * u[0], p)
        return (p.nu * p.S * f, f)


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

    def outputs(self, t, x, z, u, p):
        w = p.nu * u[0]
        r = w / p.Dw
        f = -(p.Cw * sigma2(r) - p.Aw * r ** 3 / (1.0 + (w / p.Bw) ** 4))
        return (p.nu * p.S * f, f)


class LinearDrag(_AxleFriction):
    """Linear (viscous) drag of the reference material (the paper's eq. 2).

    Equation: v = ν S q̇ (tool speed), F = −C v, Q = ν S F = −C ν² S² q̇.
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N].
    Parameters: C [N·s/m] (the paper's C_id = 1.2e4), nu, S.
    """

    type_name = "linear_drag"
    parameters = (Param("C", "float", 1.2e4, "linear drag coefficient", unit="N·s/m"),) \
        + _AxleFriction._common

    def force(self, v, p):
        return -p.C * v

"""An elasto-plastic friction block with a continuous state: the worked example of
docs/compose-a-block.md (section 5), a user's file (no change to blocksim).

Use it from a diagram with ``type: bristle_friction.py:ElastoPlastic`` (the file beside the
diagram) or ``plugins: [bristle_friction.py]`` and ``type: elasto_plastic``.
"""
import math

import numpy as np

from blocksim.engine.block import Block, Param
from blocksim.engine.errors import ParameterError


def steady_force(v, Fc, Fs, vs):
    """The force of steady sliding at speed v (Stribeck): Fc + (Fs - Fc) exp(-(v/vs)^2) [N].
    A plain module-level helper: both compute functions call it, and the compiled engine
    compiles it with them."""
    return Fc + (Fs - Fc) * math.exp(-(v / vs) ** 2)


def plastic_share(z, v, z_ba, z_max):
    """Dupont's alpha(z, v): 0 while the bristle's deflection z is elastic (|z| <= z_ba, or
    the motion unloads it: v and z of opposite signs), 1 once it slides (|z| >= z_max), and
    in between a linear rise (Dupont et al. take a half sine; the linear rise gives the
    example's test its closed form)."""
    if z * v <= 0.0 or abs(z) <= z_ba:
        return 0.0
    if abs(z) >= z_max:
        return 1.0
    return (abs(z) - z_ba) / (z_max - z_ba)


def bristle_rate(z, v, p):
    """dz/dt = v - alpha(z, v) |v| z / z_max(v), z_max = f_ss(v) / sigma0."""
    z_max = steady_force(v, p.Fc, p.Fs, p.vs) / p.sigma0
    return v - plastic_share(z, v, p.z_ba, z_max) * abs(v) * z / z_max


class ElastoPlastic(Block):
    """Elasto-plastic friction (Dupont, Hayward, Armstrong, Altpeter, IEEE TAC 47(5), 2002)
    at a motor axle: a bristle of deflection z sticks elastically below z_ba (no drift under
    a small oscillating force, which LuGre's bristle has) and slides above.

    Equation: v = nu S qd, dz/dt = v - alpha(z, v) |v| z / z_max(v),
    z_max(v) = (Fc + (Fs - Fc) exp(-(v/vs)^2)) / sigma0,
    F = -(sigma0 z + sigma1 dz/dt + sigma2 v), Q = nu S F.
    Inputs: qd [rad/s]. Outputs: Q [N m], F [N], z [m] (the deflection, for plots and tests).
    Parameters: sigma0 [N/m], sigma1 [N s/m], sigma2 [N s/m], Fc, Fs [N], vs [m/s],
    z_ba [m] (the elastic deflection, below Fc / sigma0), nu, S [m].
    State: z (continuous, one per element of qd), from 0.
    """

    type_name = "elasto_plastic"
    category = "friction"
    parameters = (
        Param("sigma0", "float", 1e5, "bristle stiffness", min=0, strict=True, unit="N/m"),
        Param("sigma1", "float", 300.0, "bristle damping", min=0, unit="N·s/m"),
        Param("sigma2", "float", 50.0, "viscous coefficient", min=0, unit="N·s/m"),
        Param("Fc", "float", 10.0, "Coulomb force", min=0, strict=True, unit="N"),
        Param("Fs", "float", 15.0, "static (breakaway) force", min=0, strict=True, unit="N"),
        Param("vs", "float", 0.01, "Stribeck speed", min=0, strict=True, unit="m/s"),
        Param("z_ba", "float", 5e-5, "elastic deflection (breakaway)", min=0, unit="m"),
        Param("nu", "float", 0.1, "gear ratio"),
        Param("S", "float", 0.05, "arm length", unit="m"),
    )

    def setup(self, p):
        if not p.z_ba < p.Fc / p.sigma0:
            raise ParameterError(f"must be below Fc / sigma0 = {p.Fc / p.sigma0:g} m (the "
                                 "deflection where sliding starts)", "z_ba")
        self.add_input("qd")
        self.add_output("Q", size="qd")
        self.add_output("F", size="qd")
        self.add_output("z", size="qd", depends_on=())

    def initial_continuous_state(self, p):
        return np.zeros(self.sizes["qd"])       # one bristle per element of qd

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.nu * p.S
        for i in range(y.F.size):
            v = k * u.qd[i]
            f = -(p.sigma0 * x[i] + p.sigma1 * bristle_rate(x[i], v, p) + p.sigma2 * v)
            y.F[i] = f
            y.Q[i] = k * f
            y.z[i] = x[i]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        k = p.nu * p.S
        for i in range(dx.size):
            dx[i] = bristle_rate(x[i], k * u.qd[i], p)

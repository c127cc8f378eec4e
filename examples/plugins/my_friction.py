"""A user's friction block, written in their own file (no change to blocksim).

Use it from a diagram with ``plugins: [path/to/my_friction.py]`` (relative to the diagram)
and ``type: my_coulomb_viscous``, or directly with ``type: path/to/my_friction.py:CoulombViscous``.

It is the Coulomb + viscous law of the built-in library (``blocks/library/coulomb_viscous.yaml``,
a YAML subsystem), written as a Python class with the block API of ``engine/block.py``; the
tests check that both give the same trajectory.
"""
import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.block.kernels import Kernel


class CoulombViscous(Block):
    """Coulomb + viscous friction at a motor axle, with a zero crossing at v = 0.

    Equation: v = ν S q̇, F = −(Fc sgn v + Fv v), Q = ν S F.
    Inputs: qd [rad/s]. Outputs: Q [N·m], F [N].
    Parameters: Fc [N], Fv [N·s/m], nu, S [m].
    Events: one surface, v; the sign of v is a mode (in z) frozen during each solver step.
    Reference: Armstrong-Hélouvry, Dupont, Canudas de Wit, Automatica 30(7), 1994.
    """

    type_name = "my_coulomb_viscous"
    category = "friction"
    parameters = (
        Param("Fc", "float", 10.0, "Coulomb force", min=0, unit="N"),
        Param("Fv", "float", 100.0, "viscous coefficient", min=0, unit="N·s/m"),
        Param("nu", "float", 0.1, "gear ratio"),
        Param("S", "float", 0.05, "arm length", unit="m"),
    )

    def setup(self, p):
        self.add_input("qd", size=1)
        self.add_output("Q", size=1)
        self.add_output("F", size=1)

    @property
    def n_zero_crossings(self):
        return 1

    def initial_discrete_state(self, p):
        return np.ones(1)          # the mode: +1 (v > 0) or -1

    def zero_crossings(self, t, x, z, u, p):
        return np.array([p.nu * p.S * u[0][0]])

    def select_modes(self, t, x, z, u, p, crossed):
        if crossed is None:        # at the start and after events: from the sign of v
            return np.where(self.zero_crossings(t, x, z, u, p) < 0, -1.0, 1.0)
        return np.where(crossed != 0, crossed, z).astype(float)

    def outputs(self, t, x, z, u, p):
        v = p.nu * p.S * u[0]
        f = -(p.Fc * z[0] + p.Fv * v)
        return (p.nu * p.S * f, f)

    # -- for the compiled engine (engine/kernels.py): the same three functions on flat
    # arrays, written in place; p is [Fc, Fv, nu, S] (the parameters in declaration order)
    def kernel(self):
        return Kernel(outputs=_outputs, zero_crossings=_surfaces, select_modes=_modes)


def _outputs(t, x, z, u, p, y):
    v = p[2] * p[3] * u[0][0]
    f = -(p[0] * z[0] + p[1] * v)
    y[0][0] = p[2] * p[3] * f
    y[1][0] = f


def _surfaces(t, x, z, u, p, g):
    g[0] = p[2] * p[3] * u[0][0]


def _modes(t, x, z, u, p, crossed, fresh):
    if fresh:
        z[0] = -1.0 if p[2] * p[3] * u[0][0] < 0 else 1.0
    elif crossed[0] != 0:
        z[0] = float(crossed[0])

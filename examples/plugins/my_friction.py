"""A user's friction block, written in their own file (no change to blocksim).

Use it from a diagram with ``plugins: [path/to/my_friction.py]`` (relative to the diagram)
and ``type: my_coulomb_viscous``, or directly with ``type: path/to/my_friction.py:CoulombViscous``.

It is the Coulomb + viscous law of the built-in library (``blocks/library/coulomb_viscous.yaml``,
a YAML subsystem), written as a Python class with the block API of ``engine/block/api.py``:
what it computes is written once, as static methods that both engines run (the compiled one
compiles them with numba); the tests check that the three ways give the same trajectory.
"""
import numpy as np

from blocksim.engine.block.api import Block, Param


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

    # -- what it computes: written into the last argument (u, y, p by name) --------------
    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = p.nu * p.S * u.qd[0]                 # the surface: v

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if fresh:                  # at the start and after events: from the sign of v
            z[0] = -1.0 if p.nu * p.S * u.qd[0] < 0 else 1.0
        elif crossed[0] != 0:      # v crossed zero during the step: the side it went to
            z[0] = float(crossed[0])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = p.nu * p.S * u.qd[0]
        f = -(p.Fc * z[0] + p.Fv * v)
        y.Q[0] = p.nu * p.S * f
        y.F[0] = f

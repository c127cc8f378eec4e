"""A tissue-cutting law that latches a mode at a zero crossing: docs/compose-a-block.md's
second worked example, a user's file (no change to blocksim).

Use it from a diagram with ``type: tissue_cutting.py:TissueCutting`` (the file beside it).
"""
import numpy as np

from blocksim.engine.block import Block, Param


class TissueCutting(Block):
    """The tool first presses the tissue elastically; once the force reaches the tissue's
    cutting threshold the tissue is cut, for good: from then on the tool meets the cutting
    force and a viscous drag.

    Equation: v = nu S qd; before the cut the tissue's deflection d (a continuous state,
    dd/dt = v, from 0) gives F = -(k d + c v); the cut happens when k |d| reaches F_cut (a
    zero crossing, located by the engine); after it F = -(F_cut tanh(v / v_cut) + c_cut v)
    (the cutting force, its sign smoothed over v_cut), and d no longer changes. Q = nu S F.
    Inputs: qd [rad/s] (size 1). Outputs: Q [N m], F [N], cut (0 before, 1 after).
    Parameters: k [N/m], c [N s/m], F_cut [N], c_cut [N s/m], v_cut [m/s], nu, S [m].
    Events: one surface, k |d| - F_cut; the mode z[0] (0 intact, 1 cut) latches at its
    rising crossing and is never reset, at events either.
    """

    type_name = "tissue_cutting"
    category = "friction"
    parameters = (
        Param("k", "float", 2e4, "tissue stiffness", min=0, strict=True, unit="N/m"),
        Param("c", "float", 50.0, "tissue damping", min=0, unit="N·s/m"),
        Param("F_cut", "float", 20.0, "cutting threshold force", min=0, strict=True, unit="N"),
        Param("c_cut", "float", 200.0, "drag while cutting", min=0, unit="N·s/m"),
        Param("v_cut", "float", 1e-3, "speed the cutting force's sign is smoothed over",
              min=0, strict=True, unit="m/s"),
        Param("nu", "float", 0.1, "gear ratio"),
        Param("S", "float", 0.05, "arm length", unit="m"),
    )

    def setup(self, p):
        self.add_input("qd", size=1)
        self.add_output("Q", size=1)
        self.add_output("F", size=1)
        self.add_output("cut", size=1, depends_on=())

    def initial_continuous_state(self, p):
        return np.zeros(1)                  # d, the tissue's deflection

    def initial_discrete_state(self, p):
        return np.zeros(1)                  # the mode: 0 intact, 1 cut

    @property
    def n_zero_crossings(self):
        return 1

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = p.k * abs(x[0]) - p.F_cut    # rises through 0 when the tissue gives way

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        # fresh (the start, and after each event that changes what the solver reads): from
        # the signals, but a cut tissue stays cut; crossed[0] = +1: it rose through 0
        if fresh:
            if p.k * abs(x[0]) >= p.F_cut:
                z[0] = 1.0
        elif crossed[0] > 0:
            z[0] = 1.0

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.nu * p.S
        v = k * u.qd[0]
        if z[0] == 0.0:
            f = -(p.k * x[0] + p.c * v)
        else:
            f = -(p.F_cut * np.tanh(v / p.v_cut) + p.c_cut * v)
        y.F[0] = f
        y.Q[0] = k * f
        y.cut[0] = z[0]

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = p.nu * p.S * u.qd[0] if z[0] == 0.0 else 0.0

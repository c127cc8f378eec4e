"""Bode, step and pole-zero plots of a linear model, drawn by python-control on matplotlib
figures of their own (an Agg canvas, no pyplot: nothing global changes), written as PNG."""
from __future__ import annotations

from pathlib import Path

import numpy as np

KINDS = ("bode", "step", "pz")


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)           # (python-control asks the canvas for a renderer)
    return fig


def plot(sys, kinds, out_dir: Path, title: str = "", omega=None) -> list[Path]:
    """Write ``bode.png``, ``step.png``, ``pz.png`` (the ``kinds`` asked) of ``sys`` (a
    ``control.StateSpace``) into ``out_dir``; the paths written."""
    import control
    out_dir = Path(out_dir)
    ny, nu = sys.noutputs, sys.ninputs
    if omega is None:
        # a decade beyond the slowest and the fastest pole (python-control's own range
        # leaves out the slow pole of the paper's slave, 0.004 rad/s)
        mags = np.abs(sys.poles())
        mags = mags[mags > 1e-12]
        if mags.size:
            omega = np.logspace(np.log10(mags.min()) - 1, np.log10(mags.max()) + 1, 400)
    written = []
    for kind in kinds:
        if kind == "bode":
            fig = _figure((6.4 + 2.4 * (nu - 1), 2.4 + 2.6 * ny))
            axs = np.array(fig.subplots(2 * ny, nu, sharex=True, squeeze=False))
            # the phase nearest 0 at the lowest frequency (python-control counts the
            # uncontrollable integrators of the other states, which start it at -270)
            control.bode_plot(sys, omega, ax=axs, title=title or None, initial_phase=0)
        elif kind == "step":
            fig = _figure((6.4 + 2.4 * (nu - 1), 1.4 + 2.2 * ny))
            axs = np.array(fig.subplots(ny, nu, sharex=True, squeeze=False))
            control.step_response(sys).plot(ax=axs, title=title or None)
        elif kind == "pz":
            fig = _figure((6.4, 4.8))
            ax = fig.subplots()
            # each channel on its own: the zeros of a non-square system need slycot
            channels = [sys[i, j] for i in range(ny) for j in range(nu)] if ny * nu > 1 \
                else [sys]
            for ch, (i, j) in zip(channels, [(i, j) for i in range(ny) for j in range(nu)]):
                ch.name = f"{sys.input_labels[j]} -> {sys.output_labels[i]}"
            control.pole_zero_plot(channels, ax=ax, title=title or None)
        else:
            raise ValueError(f"unknown plot '{kind}' (one of {', '.join(KINDS)})")
        path = out_dir / f"{kind}.png"
        fig.savefig(path, dpi=100, bbox_inches="tight")
        written.append(path)
    return written

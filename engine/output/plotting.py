"""Plots of recorded signals: an observer of a finished run, outside the engine.

Uses matplotlib's object API (``Figure`` + Agg canvas, never ``pyplot``), so it needs no
display, changes no global state, and works the same from the CLI, tests and notebooks.

One figure holds up to :data:`PER_PAGE` signals, one axes each, sharing the time axis
``t [s]``; more signals go to further pages (``signals-2.png``, ...). Each axes is titled with
the recorded name and what it records (``y = delay.y``); a vector signal has one line per
element. Signals of event-driven blocks (held between activations) are drawn as steps, as
an Xcos scope shows them.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

PER_PAGE = 6


def _unit_of(model, spec) -> str:
    """The unit of a recorded output port, if its block declares one (``OutputPort.unit``)."""
    if model is None:
        return ""
    try:
        port = model.blocks[spec.block].block.outputs_[spec.port]
    except (IndexError, AttributeError):
        return ""
    return getattr(port, "unit", "") or ""


def _is_held(model, spec) -> bool:
    if model is None:
        return False
    from blocksim.engine.compile.model import CONST, DISC
    return model.blocks[spec.block].rate in (CONST, DISC)


def plot_signals(result, out_dir: str | os.PathLike, model=None, stem: str = "signals",
                 title: str | None = None) -> list[Path]:
    """Write the plot pages of ``result``'s recorded signals into ``out_dir``.

    Returns the PNG paths written (none when nothing was recorded).
    """
    from matplotlib.figure import Figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = list(result.signals)
    if not names:
        return []
    specs = {r.name: r for r in model.record} if model is not None else {}
    if title is None:
        title = model.diagram.title if model is not None else ""
    if result.status != "ok":
        title = f"{title} [{result.status} at t = {result.t_end:.6g}]"
    t = np.asarray(result.t, dtype=float)
    pages = [names[i:i + PER_PAGE] for i in range(0, len(names), PER_PAGE)]
    paths = []
    for k, page in enumerate(pages):
        fig = Figure(figsize=(9, 1.2 + 2.1 * len(page)), layout="constrained")
        axes = fig.subplots(len(page), 1, sharex=True, squeeze=False)[:, 0]
        for ax, name in zip(axes, page):
            y = np.asarray(result.signals[name], dtype=float)
            y2 = y.reshape(-1, 1) if y.ndim <= 1 else y.reshape(y.shape[0], -1)
            spec = specs.get(name)
            style = "steps-post" if spec is not None and _is_held(model, spec) else "default"
            for j in range(y2.shape[1]):
                label = f"{name}[{j}]" if y2.shape[1] > 1 else name
                ax.plot(t, y2[:, j], drawstyle=style, lw=1.2, label=label,
                        marker="." if t.size < 40 else None)
            head = name if spec is None or spec.ref == name else f"{name} = {spec.ref}"
            ax.set_title(head, loc="left", fontsize=10)
            unit = _unit_of(model, spec) if spec is not None else ""
            ax.set_ylabel(f"{name} [{unit}]" if unit else name)
            ax.grid(True, alpha=0.3)
            if y2.shape[1] > 1:
                ax.legend(loc="best", fontsize=8)
            if t.size:
                ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1)
        axes[-1].set_xlabel("t [s]")
        page_title = title + (f" ({k + 1}/{len(pages)})" if len(pages) > 1 else "")
        if page_title:
            fig.suptitle(page_title, fontsize=11)
        path = out / (f"{stem}.png" if k == 0 else f"{stem}-{k + 1}.png")
        fig.savefig(path, dpi=110)
        paths.append(path)
    return paths


__all__ = ["plot_signals", "PER_PAGE"]

"""The figures a diagram declares (engine.diagram.figures), drawn from a result with matplotlib."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from blocksim.engine.diagram.figures import FigureSpec, matches  # noqa: F401


def _title(fig: FigureSpec, context: Mapping[str, Any]) -> str:
    class _Fmt(dict):
        def __missing__(self, key):
            return "{" + key + "}"
    vals = _Fmt({k: (f"{v:g}" if isinstance(v, float) else v) for k, v in context.items()})
    return fig.title.format_map(vals)


def draw_figure(fig: FigureSpec, result, context: Mapping[str, Any],
                path: str | os.PathLike) -> Path:
    """Draw one declared figure from a run's result into ``path`` (PNG)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    env = {k: v for k, v in context.items()}
    env.update({k: np.asarray(v, dtype=float) for k, v in result.signals.items()})
    env["t"] = np.asarray(result.t, dtype=float)
    f = Figure(figsize=fig.size, constrained_layout=True)
    FigureCanvasAgg(f)
    axes = f.subplots(len(fig.panels), 1, squeeze=False)[:, 0]
    for ax, panel in zip(axes, fig.panels):
        for ln in panel.lines:
            y = np.asarray(ln.y.evaluate(env), dtype=float)
            # a vector signal (rows: the times; an imported Xcos scope's input): one curve
            # per element, labelled label[k]
            cols = y.shape[1] if y.ndim == 2 and y.shape[0] == env["t"].size else 0
            y = y if cols else np.broadcast_to(y, env["t"].shape)
            x = env["t"] if ln.x is None else np.asarray(ln.x.evaluate(env), dtype=float)
            if cols:
                x = x if x.shape == y.shape else np.broadcast_to(
                    x.reshape(x.shape[0], -1)[:, :1] if x.ndim == 2 else x[:, None], y.shape)
                for k in range(cols):
                    ax.plot(x[:, k], y[:, k], label=f"{ln.label}[{k + 1}]" if cols > 1
                            else ln.label, linewidth=1.0)
            else:
                x = x if ln.x is None else np.broadcast_to(x, y.shape)
                ax.plot(x, y, label=ln.label, linewidth=1.0)
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        if panel.title:
            ax.set_title(panel.title, fontsize=10)
        if panel.xlim:
            ax.set_xlim(*panel.xlim)
        if panel.ylim:
            ax.set_ylim(*panel.ylim)
        if panel.logy:
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
        if len(ax.get_lines()) > 1:
            ax.legend(fontsize=8, loc="best")
    title = _title(fig, context)
    if result.status != "ok":
        title += f"  [{result.status} at t = {result.t_end:.6g}]"
    f.suptitle(title, fontsize=11)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    f.savefig(out, dpi=110)
    return out


def draw_figures(figs, result, context, out_dir) -> list[Path]:
    """Draw every figure whose ``context`` this run matches; returns the files written."""
    return [draw_figure(fg, result, context, Path(out_dir) / f"{fg.name}.png")
            for fg in figs if matches(fg, context)]

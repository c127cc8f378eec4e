"""``blocksim plot-sweep``: a metric against the study's parameters, from ``runs.parquet``.

- one axis (``--x``): the metric against it, one line per value of ``--by`` (if given);
  when ``--x`` is a random parameter, a scatter plot;
- two axes (``--x``, ``--y``): a heat map, each cell annotated with its value, failed or
  missing runs left blank and marked; one panel per value of ``--by``.

The title is the study's (a study file's ``title:``, else the diagram's), the metric's axis
or colour bar reads ``name = expression``; ``--log`` makes the x axis and/or the metric's
scale logarithmic (by default a positive parameter spread over 50x or more gets a log axis).

Without options: one grid parameter gives a line; two give a heat map; three a heat map of the
first two per value of the third (``--by``). Runs that share the plotted coordinates (random
samples, parameters left out) are averaged, and the title says so. Matplotlib's object API
only (no ``pyplot``), as in :mod:`engine.plotting`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from blocksim.engine.study.design import StudyError
from blocksim.engine.study.store import read_runs


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _logish(vals) -> bool:
    vals = np.asarray([v for v in vals if np.isfinite(v)], dtype=float)
    return vals.size > 2 and vals.min() > 0 and vals.max() / vals.min() >= 50


LOG_AXES = ("x", "metric", "none")


def parse_log(text: str | None) -> set[str] | None:
    """``--log``: None (automatic), or the set of axes named (``x``, ``metric``; ``none``)."""
    if text is None:
        return None
    names = {t.strip() for t in text.split(",") if t.strip()}
    bad = names - set(LOG_AXES)
    if bad or not names or ("none" in names and len(names) > 1):
        raise StudyError(f"--log {text}: give x, metric or x,metric (or none for linear "
                         "axes)")
    return set() if names == {"none"} else names


def metric_label(metric: str, text: str | None, width: int = 60) -> str:
    """``name = expression``, wrapped over lines of about ``width`` characters."""
    import textwrap
    if not text or text == metric:
        return metric
    return "\n".join(textwrap.wrap(f"{metric} = {text}", width)) or metric


def plot_sweep(out_dir, metric: str | None = None, x: str | None = None,
               y: str | None = None, by: str | None = None, out: str | None = None,
               log: str | None = None) -> Path:
    """Draw the plot into ``out`` (default ``DIR/sweep_<metric>.png``); returns the path.
    ``log``: ``x``, ``metric``, ``x,metric`` or ``none`` (default: a positive parameter
    spread over 50x or more gets a log axis, a metric over 20x a log colour scale)."""
    fig, metric = sweep_figure(out_dir, metric, x, y, by, log)
    path = Path(out) if out else Path(out_dir) / f"sweep_{metric}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def sweep_figure(out_dir, metric: str | None = None, x: str | None = None,
                 y: str | None = None, by: str | None = None, log: str | None = None):
    """The figure :func:`plot_sweep` saves, and the metric it plots."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    logs = parse_log(log)
    df, info = read_runs(out_dir)
    params = list(info.get("parameters") or [])
    metrics = list(info.get("metrics") or [])
    definition = info.get("definition", {})
    grid = list(definition.get("grid", {}))
    randoms = list(definition.get("dists", {}))
    if not metrics:
        raise StudyError(f"{out_dir}: the study has no metrics to plot")
    metric = metric or metrics[0]
    for what, name, options in (("metric", metric, metrics), ("--x", x, params),
                                ("--y", y, params), ("--by", by, params)):
        if name is not None and name not in options:
            raise StudyError(f"{what} '{name}' is not one of the study's "
                             f"{'metrics' if what == 'metric' else 'parameters'}: "
                             f"{', '.join(options) or 'none'}")
    if x is None:
        free = [p for p in grid if p not in (y, by)] or [p for p in params if p not in (y, by)]
        if not free:
            raise StudyError("the study varies no parameter to plot against")
        x = free[0]
        if y is None and by is None:
            rest = [p for p in grid if p != x]
            if rest:
                y = rest[0]
            if len(rest) >= 2:
                by = rest[1]
    ok = df[df["status"] == "ok"]
    n_failed = int((df["status"] != "ok").sum())
    used = [p for p in (x, y, by) if p is not None]
    averaged = [p for p in params if p not in used]
    note = []
    if averaged:
        note.append(f"mean over {', '.join(averaged)}")
    if n_failed:
        note.append(f"{n_failed} failed run{'s' if n_failed > 1 else ''} left out")
    title = info.get("title") or Path(out_dir).name
    metric_text = metric_label(metric, (definition.get("metrics") or {}).get(metric))
    by_vals = sorted(df[by].unique()) if by is not None else [None]

    if y is None:                                     # a line (or scatter) plot
        fig = Figure(figsize=(7.5, 4.8), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        for bv in by_vals:
            sub = ok if bv is None else ok[ok[by] == bv]
            label = None if bv is None else f"{by} = {_fmt(bv)}"
            if x in randoms:
                ax.plot(sub[x], sub[metric], ".", ms=4, label=label)
            else:
                g = sub.groupby(x)[metric]
                m = g.mean()
                line, = ax.plot(m.index, m.values, "o-", label=label)
                if averaged and g.size().max() > 1:
                    ax.fill_between(m.index, g.min().values, g.max().values, alpha=0.15,
                                    color=line.get_color())
        ax.set_xlabel(x)
        ax.set_ylabel(metric_text)
        if (_logish(df[x]) if logs is None else "x" in logs):
            _log_axis(ax.set_xscale, df[x], f"--x {x}")
        if logs is not None and "metric" in logs:
            _log_axis(ax.set_yscale, ok[metric], f"the metric {metric}")
        ax.grid(True, alpha=0.3)
        if by is not None:
            ax.legend(fontsize=8)
        if averaged and x not in randoms:
            note.append("band: min to max")
        fig.suptitle(title + (f"\n({'; '.join(note)})" if note else ""), fontsize=10)
    else:                                             # heat map(s)
        xs, ys = sorted(df[x].unique()), sorted(df[y].unique())
        n = len(by_vals)
        fig = Figure(figsize=(min(4.6 * n + 1.2, 16), 4.4), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, n, squeeze=False)[0]
        tables = []
        for bv in by_vals:
            sub = ok if bv is None else ok[ok[by] == bv]
            piv = sub.groupby([y, x])[metric].mean().unstack(x).reindex(index=ys, columns=xs)
            tables.append(piv.to_numpy(dtype=float))
        for ax, bv, tab in zip(axes, by_vals, tables):
            # each panel its own colour scale (the panels of a --by may differ tenfold)
            finite = tab[np.isfinite(tab)]
            vmin, vmax = (finite.min(), finite.max()) if finite.size else (0.0, 1.0)
            norm = None
            want = (finite.size and vmin > 0 and vmax / vmin >= 20) if logs is None else \
                "metric" in logs
            if want:
                if not (finite.size and vmin > 0):
                    raise StudyError(f"--log metric: {metric} has values <= 0 (or none), "
                                     "which a log scale cannot show")
                from matplotlib.colors import LogNorm
                norm = LogNorm(vmin, vmax)
            im = ax.imshow(np.ma.masked_invalid(tab), origin="lower", aspect="auto",
                           cmap="viridis", norm=norm, vmin=None if norm else vmin,
                           vmax=None if norm else vmax)
            ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs])
            ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys])
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            if bv is not None:
                ax.set_title(f"{by} = {_fmt(bv)}", fontsize=10)
            mid = (math.log(vmin * vmax) / 2 if norm else (vmin + vmax) / 2)
            for (i, j), v in np.ndenumerate(tab):
                if np.isfinite(v):
                    bright = (math.log(v) if norm else v) > mid
                    ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=8,
                            color="black" if bright else "white")
                else:
                    ax.text(j, i, "failed\nor missing", ha="center", va="center",
                            fontsize=7, color="red")
            last = bv is None or bv == by_vals[-1]
            fig.colorbar(im, ax=ax, label=metric_text if last else None, shrink=0.9)
        fig.suptitle(f"{title}: {metric}" + (f"\n({'; '.join(note)})" if note else ""),
                     fontsize=10)
    return fig, metric


def _log_axis(set_scale, values, what: str) -> None:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0 or v.min() <= 0:
        raise StudyError(f"--log: {what} has values <= 0 (or none), which a log axis cannot "
                         "show")
    set_scale("log")


__all__ = ["plot_sweep"]

"""Figures declared in a diagram (its ``figures:`` section), drawn from a run's results.

A diagram can say which pictures tell its story, so that ``blocksim run FILE --plot`` draws
them next to the plain signal plots::

    figures:
      fig01:
        title: "Fig. 1: master tracking, dt = {dt} s"    # {name}: a context value
        context: {dt: 1e-4}                              # drawn from a run with these values
        panels:
          - ylabel: "q [rad]"
            lines: {"q^N": qN, "q^M": qM}                 # label: expression of recorded names
          - ylabel: "q^N - q^M [rad]"
            lines: {error: qN - qM}
      fig03:
        panels:
          - {xlabel: "q [rad]", ylabel: "dq/dt [rad/s]",
             lines: {master: {x: qM, y: qdM}, slave: {x: qS, y: qdS}}}

- ``lines``: label -> expression over the recorded signal names, ``t`` and the context
  (parsed by :mod:`engine.expr`, never evaluated as Python), or ``{x: ..., y: ...}`` for a
  curve against something other than time. ``xlabel`` defaults to ``t [s]``.
- ``context``: the figure belongs to a run whose context has these values; without it, the
  figure is drawn from every run. ``blocksim run FILE --figures`` makes every run the figures
  need (the file's own and one per distinct ``context``) and draws them all.
- optional per panel: ``xlim``, ``ylim``, ``logy``; per figure: ``size: [w, h]`` (inches).
"""
from __future__ import annotations


from dataclasses import dataclass
from typing import Any, Mapping


from blocksim.engine.errors import ExpressionError, Problem, Where
from blocksim.engine.diagram.expr import compile_expression

PANEL_KEYS = ("lines", "xlabel", "ylabel", "x", "xlim", "ylim", "logy", "title")
FIGURE_KEYS = ("title", "context", "panels", "size")


@dataclass(frozen=True)
class Line:
    label: str
    x: Any          # compiled Expression or None (time)
    y: Any


@dataclass(frozen=True)
class Panel:
    lines: tuple[Line, ...]
    xlabel: str
    ylabel: str
    title: str
    xlim: tuple | None
    ylim: tuple | None
    logy: bool


@dataclass(frozen=True)
class FigureSpec:
    name: str
    title: str
    context: Mapping[str, Any]
    panels: tuple[Panel, ...]
    size: tuple[float, float]
    line: int | None


def parse_figures(raw: Mapping[str, Any] | None, lines: Mapping[str, int], path: str | None,
                  names: set[str]) -> tuple[list[FigureSpec], list[Problem]]:
    """Check a ``figures:`` section against the recorded ``names`` (plus ``t`` and context)."""
    figs: list[FigureSpec] = []
    probs: list[Problem] = []
    if not raw:
        return figs, probs
    allowed = set(names) | {"t"}

    def bad(line, msg):
        probs.append(Problem(Where(path, line), msg))

    for fname, spec in raw.items():
        line = lines.get(fname)
        if not isinstance(spec, Mapping):
            bad(line, f"figure '{fname}' must be a mapping with 'panels'")
            continue
        for k in spec:
            if k not in FIGURE_KEYS:
                bad(line, f"figure '{fname}': unknown key '{k}' (keys: {', '.join(FIGURE_KEYS)})")
        ctx = spec.get("context") or {}
        if not isinstance(ctx, Mapping):
            bad(line, f"figure '{fname}': 'context' must be a mapping name: value")
            ctx = {}
        panels_raw = spec.get("panels")
        if not isinstance(panels_raw, (list, tuple)) or not panels_raw:
            bad(line, f"figure '{fname}' needs a list of 'panels'")
            continue
        panels = []
        for i, pr in enumerate(panels_raw):
            if not isinstance(pr, Mapping) or not isinstance(pr.get("lines"), Mapping):
                bad(line, f"figure '{fname}', panel {i + 1}: needs 'lines' (label: expression)")
                continue
            for k in pr:
                if k not in PANEL_KEYS:
                    bad(line, f"figure '{fname}', panel {i + 1}: unknown key '{k}'")
            px = pr.get("x")
            ls = []
            for label, ex in pr["lines"].items():
                try:
                    if isinstance(ex, Mapping):
                        xe = compile_expression(str(ex.get("x", "t")), allowed | set(ctx), )
                        ye = compile_expression(str(ex["y"]), allowed | set(ctx))
                    else:
                        xe = compile_expression(str(px), allowed) if px is not None else None
                        ye = compile_expression(str(ex), allowed)
                except (ExpressionError, KeyError) as exc:
                    bad(line, f"figure '{fname}', line '{label}': {exc}")
                    continue
                ls.append(Line(str(label), xe, ye))
            panels.append(Panel(tuple(ls), str(pr.get("xlabel", "t [s]" if px is None else "")),
                                str(pr.get("ylabel", "")), str(pr.get("title", "")),
                                tuple(pr["xlim"]) if pr.get("xlim") else None,
                                tuple(pr["ylim"]) if pr.get("ylim") else None,
                                bool(pr.get("logy", False))))
        size = tuple(spec.get("size", (8.0, 2.6 * len(panels) + 1.0)))
        figs.append(FigureSpec(str(fname), str(spec.get("title", fname)), dict(ctx),
                               tuple(panels), size, line))
    return figs, probs


def matches(fig: FigureSpec, context: Mapping[str, Any], tol: float = 1e-12) -> bool:
    """Does a run with this (evaluated) context provide the figure's data?"""
    for k, v in fig.context.items():
        if k not in context:
            return False
        try:
            if abs(float(context[k]) - float(v)) > tol * max(1.0, abs(float(v))):
                return False
        except (TypeError, ValueError):
            if context[k] != v:
                return False
    return True

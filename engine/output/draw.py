"""A picture of a compiled diagram (matplotlib, object API, no ``pyplot``).

Blocks are labelled boxes (name, type), coloured by palette section; event sources (clocks)
carry a clock face. Data links are solid black arrows from an output port (right edge) to an
input port (left edge), labelled with both port names; activation links are dashed red
arrows from an event output (bottom edge) to an event input (top edge), as Xcos draws them.

Layout: a layered drawing, left to right. The block graph (data and activation links) is
made acyclic by dropping the back edges of a depth-first search (feedback links), its
topological generations (networkx) are the columns, and a few barycenter sweeps order the
blocks inside each column to reduce crossings. Feedback links are routed around below the
blocks they skip.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import numpy as np

DX, DY = 3.2, 1.9          # column and row spacing (data units, ~1 inch each)
BW = 1.7                   # box width
COLORS = {"sources": "#d6e6f7", "math": "#eeeeee", "continuous": "#fbf1c7",
          "discrete": "#e6dcf5", "delay": "#fde3cc", "sinks": "#d9f0d3",
          "nonlinear": "#f7d6e6", "clock": "#f9c9c3"}
DATA_COLOR, EVENT_COLOR = "#222222", "#d62728"


@dataclass
class _Edge:
    src: str
    sport: str
    dst: str
    dport: str
    event: bool


def _resolve(port, names):
    if port is not None:
        return port
    return names[0] if names else "?"


def diagram_edges(model) -> list[_Edge]:
    """Every connection of the diagram, with port names resolved (``a -> b`` as ``a.y -> b.u``)."""
    edges = []
    # the links between leaf blocks, after subsystems are flattened
    for links, event in ((model.links, False), (model.events, True)):
        for link in links:
            sb = model.block(link.src.block).block
            sp = _resolve(link.src.port, sb.event_outputs if event else
                          [o.name for o in sb.outputs_])
            for dst in link.dsts:
                db = model.block(dst.block).block
                dp = _resolve(dst.port, db.event_inputs if event else
                              [i.name for i in db.inputs])
                edges.append(_Edge(link.src.block, sp, dst.block, dp, event))
    return edges


def back_edges(g: nx.DiGraph, order: list) -> set[tuple]:
    """Edges closing a cycle in a depth-first search started from the sources (in ``order``)."""
    state: dict = {}
    back = set()
    roots = [n for n in order if g.in_degree(n) == 0] + order
    for root in roots:
        if root in state:
            continue
        stack = [(root, iter(g.successors(root)))]
        state[root] = 1   # on the stack
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                continue
            s = state.get(nxt)
            if s == 1:
                back.add((node, nxt))
            elif s is None:
                state[nxt] = 1
                stack.append((nxt, iter(g.successors(nxt))))
    return back


def layout(names: list[str], edges: list[_Edge], event_sources: frozenset = frozenset()
           ) -> tuple[dict[str, tuple[float, float]], set[tuple]]:
    """Positions (box centres) of the blocks, and the set of feedback (back) edges.

    ``event_sources`` (blocks with event outputs and no data ports: clocks) are left out of the
    columns and put in a row above the blocks they activate, as Xcos diagrams show them.
    """
    layered = [n for n in names if n not in event_sources]
    g = nx.DiGraph()
    g.add_nodes_from(layered)
    g.add_edges_from((e.src, e.dst) for e in edges
                     if e.src != e.dst and e.src in g and e.dst in g)
    back = back_edges(g, layered)
    dag = g.copy()
    dag.remove_edges_from(back)
    layers = [sorted(gen, key=names.index) for gen in nx.topological_generations(dag)]
    rank = {n: i for layer in layers for i, n in enumerate(layer)}
    for sweep in range(4):   # barycenter ordering, down then up
        seq = layers[1:] if sweep % 2 == 0 else layers[-2::-1]
        for layer in seq:
            def bary(n):
                nb = list(dag.predecessors(n) if sweep % 2 == 0 else dag.successors(n))
                return np.mean([rank[m] for m in nb]) if nb else rank[n]
            layer.sort(key=lambda n: (bary(n), names.index(n)))
            for i, n in enumerate(layer):
                rank[n] = i
    pos = {n: (k * DX, ((len(layer) - 1) / 2 - i) * DY)
           for k, layer in enumerate(layers) for i, n in enumerate(layer)}
    # event sources: a row above, each over the mean of its targets, without overlaps
    top = max((p[1] for p in pos.values()), default=0.0) + DY
    want = []
    for n in names:
        if n not in event_sources:
            continue
        xs = [pos[e.dst][0] for e in edges if e.src == n and e.dst in pos]
        want.append((float(np.mean(xs)) if xs else 0.0, names.index(n), n))
    last = -np.inf
    for x, _, n in sorted(want):
        x = max(x, last + BW + 0.6)
        pos[n] = (x, top)
        last = x
    return pos, back


def draw_diagram(model, path: str | os.PathLike, title: str | None = None) -> Path:
    """Draw ``model``'s diagram into the PNG (or any matplotlib format) at ``path``."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Patch
    from matplotlib.path import Path as MPath

    names = [cb.name for cb in model.blocks]
    edges = diagram_edges(model)
    clocks = frozenset(cb.name for cb in model.blocks if cb.block.event_outputs and
                       not cb.block.inputs and not cb.block.outputs_)
    pos, back = layout(names, edges, clocks)

    info = {}
    for cb in model.blocks:
        b = cb.block
        nport = max(len(b.inputs), len(b.outputs_), 1)
        h = max(0.9, 0.38 * nport + 0.35)
        is_clock = cb.name in clocks
        cat = "clock" if is_clock else type(b).category
        info[cb.name] = dict(block=b, h=h, clock=is_clock, cat=cat)

    def in_pt(n, port, event):
        x, y = pos[n]
        b, h = info[n]["block"], info[n]["h"]
        names_ = b.event_inputs if event else [i.name for i in b.inputs]
        k, m = (names_.index(port), len(names_)) if port in names_ else (0, 1)
        if event:
            return (x - BW / 2 + BW * (k + 1) / (m + 1), y + h / 2)
        return (x - BW / 2, y + h / 2 - h * (k + 1) / (m + 1))

    def out_pt(n, port, event):
        x, y = pos[n]
        b, h = info[n]["block"], info[n]["h"]
        names_ = b.event_outputs if event else [o.name for o in b.outputs_]
        k, m = (names_.index(port), len(names_)) if port in names_ else (0, 1)
        if event:
            return (x - BW / 2 + BW * (k + 1) / (m + 1), y - h / 2)
        return (x + BW / 2, y + h / 2 - h * (k + 1) / (m + 1))

    xs = [p[0] for p in pos.values()] or [0.0]
    ys = [p[1] for p in pos.values()] or [0.0]
    hmax = max((i["h"] for i in info.values()), default=1.0)
    x0, x1 = min(xs) - BW, max(xs) + BW
    y0, y1 = min(ys) - hmax / 2 - 0.6 - 0.35 * len(back), max(ys) + hmax / 2 + 0.6
    w_in, h_in = (x1 - x0) * 0.9 + 0.4, (y1 - y0) * 0.9 + 1.0
    fig = Figure(figsize=(max(w_in, 5.0), max(h_in, 3.0)), layout="constrained")
    ax = fig.add_subplot()
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.axis("off")

    for n, (x, y) in pos.items():
        i = info[n]
        h = i["h"]
        box = FancyBboxPatch((x - BW / 2, y - h / 2), BW, h, boxstyle="round,pad=0.02,"
                             "rounding_size=0.08", fc=COLORS.get(i["cat"], "#ffffff"),
                             ec="#333333", lw=1.6 if i["clock"] else 1.2, zorder=2)
        ax.add_patch(box)
        ax.text(x, y + 0.1, n, ha="center", va="center", fontsize=10, weight="bold", zorder=4)
        ax.text(x, y - 0.18, i["block"].type_name, ha="center", va="center", fontsize=8,
                style="italic", color="#444444", zorder=4)
        if i["clock"]:   # a small clock face in the corner
            cx, cy, r = x + BW / 2 - 0.22, y + h / 2 - 0.22, 0.14
            ax.add_patch(Circle((cx, cy), r, fc="white", ec=EVENT_COLOR, lw=1.2, zorder=5))
            ax.plot([cx, cx], [cy, cy + 0.8 * r], color=EVENT_COLOR, lw=1.1, zorder=6)
            ax.plot([cx, cx + 0.6 * r], [cy, cy], color=EVENT_COLOR, lw=1.1, zorder=6)
        b = i["block"]
        for ip in b.inputs:   # port names inside the box edges
            px, py = in_pt(n, ip.name, False)
            ax.text(px + 0.06, py, ip.name, ha="left", va="center", fontsize=7, color="#1f4e9c",
                    zorder=4)
        for op in b.outputs_:
            px, py = out_pt(n, op.name, False)
            ax.text(px - 0.06, py, op.name, ha="right", va="center", fontsize=7,
                    color="#1f4e9c", zorder=4)
        for name_ in b.event_inputs:
            px, py = in_pt(n, name_, True)
            ax.plot([px], [py], marker="v", color=EVENT_COLOR, ms=6, zorder=5)
        for name_ in b.event_outputs:
            px, py = out_pt(n, name_, True)
            ax.plot([px], [py], marker="v", color=EVENT_COLOR, ms=6, zorder=5)

    bottom = min(ys) - hmax / 2 - 0.35
    n_back = 0
    for e in edges:
        a = out_pt(e.src, e.sport, e.event)
        z = in_pt(e.dst, e.dport, e.event)
        color = EVENT_COLOR if e.event else DATA_COLOR
        ls = "--" if e.event else "-"
        if (e.src, e.dst) in back or e.src == e.dst:
            # feedback: out to the right, down below the blocks, left, up, into the port
            yb = bottom - 0.35 * n_back
            n_back += 1
            if e.event:
                verts = [a, (a[0], yb), (z[0], yb), (z[0], z[1] + 0.3), z]
            else:
                verts = [a, (a[0] + 0.25, a[1]), (a[0] + 0.25, yb), (z[0] - 0.25, yb),
                         (z[0] - 0.25, z[1]), z]
            p = MPath(verts, [MPath.MOVETO] + [MPath.LINETO] * (len(verts) - 1))
            arrow = FancyArrowPatch(path=p, arrowstyle="-|>", mutation_scale=12, color=color,
                                    ls=ls, lw=1.2, zorder=3)
            mid = ((verts[2][0] + verts[3][0]) / 2, yb)
        else:
            rad = 0.15 if e.event and e.src not in clocks else 0.0
            arrow = FancyArrowPatch(a, z, arrowstyle="-|>", mutation_scale=12, color=color,
                                    ls=ls, lw=1.2, connectionstyle=f"arc3,rad={rad}",
                                    shrinkA=0, shrinkB=1, zorder=3)
            # the middle of arc3's quadratic Bezier curve
            dx, dy = z[0] - a[0], z[1] - a[1]
            mid = ((a[0] + z[0]) / 2 + 0.5 * rad * dy, (a[1] + z[1]) / 2 - 0.5 * rad * dx)
        ax.add_patch(arrow)
        ax.text(mid[0], mid[1] + 0.12, f"{e.sport} \u2192 {e.dport}", ha="center", va="bottom",
                fontsize=7, color=color, zorder=4,
                bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8))

    cats = sorted({i["cat"] for i in info.values()})
    handles = [Line2D([], [], color=DATA_COLOR, lw=1.2, label="data link"),
               Line2D([], [], color=EVENT_COLOR, lw=1.2, ls="--", label="activation link")]
    handles += [Patch(fc=COLORS.get(c, "#ffffff"), ec="#333333",
                      label="clock (event source)" if c == "clock" else c) for c in cats]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, -0.01), ncol=4,
              fontsize=8, frameon=False)
    ax.set_title(title if title is not None else model.diagram.title, fontsize=11)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


__all__ = ["draw_diagram", "layout", "diagram_edges", "back_edges"]

"""A picture of a diagram (``blocksim draw``): laid out by Graphviz's ``dot``, drawn with
matplotlib (object API, no ``pyplot``).

Blocks are boxes with their ports as fields (inputs on the left, outputs on the right,
event inputs on top, event outputs below, as Xcos draws them), coloured by palette section,
with the name, the type and the parameters the diagram sets (``Kp = 0.05``, ``±12 V`` for
symmetric limits, a clock's period); a sum shows its signs on its inputs. Data links are
solid black, activation links dashed red, each drawn along the spline ``dot`` routed around
the boxes; a recorded signal's name labels its link. Ports nothing is linked to stay quiet:
data ports in grey, event ports left out.

A diagram that does not compile is drawn too, from what can be built of it (each block the
compile step can build has its real ports; one it cannot, the ports its links name): the
blocks and ports a problem names are outlined in red, an algebraic loop (found here on the
port graph, from each block's declared feedthrough) is drawn in red, and the problems are
listed below the drawing.

Layout: ``dot`` (Graphviz, a maintained layered layout with ports and spline routing) run
as a program on the DOT text (``-Tjson``: node boxes, port fields and edge splines). Without
it, a built-in layered layout (networkx generations, barycentre ordering, feedback links
routed below) draws the same boxes with straight links, and the command says so.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx
import numpy as np

DX, DY = 3.2, 1.9          # built-in layout: column and row spacing (data units, ~1 inch each)
BW = 1.7                   # built-in layout: box width
COLORS = {"sources": "#d6e6f7", "math": "#eeeeee", "continuous": "#fbf1c7",
          "discrete": "#e6dcf5", "delay": "#fde3cc", "sinks": "#d9f0d3",
          "nonlinear": "#f7d6e6", "clock": "#f9c9c3", "domain": "#dcefe9",
          "friction": "#efe6d3"}
DATA_COLOR, EVENT_COLOR, BAD_COLOR, QUIET_COLOR = "#222222", "#d62728", "#e00000", "#9a9a9a"
PORT_COLOR = "#1f4e9c"
FONT = "DejaVu Sans"       # matplotlib's own font, so that dot measures what is drawn
FONT_SIZE = 9.0
MAX_PARAM_LINES = 6
DOT_TIMEOUT = 30.0


@dataclass
class _Edge:
    src: str
    sport: str
    dst: str
    dport: str
    event: bool
    label: str = ""
    bad: bool = False          # a problem names it (a port that does not exist) or a loop


@dataclass
class Box:
    """A block as drawn: its ports, the text inside, and what is wrong with it."""

    name: str
    type_name: str
    category: str
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    event_inputs: list[str] = field(default_factory=list)
    event_outputs: list[str] = field(default_factory=list)
    #: per output, the inputs it depends on directly (None: all), as the block declares
    depends: dict = field(default_factory=dict)
    params: list[str] = field(default_factory=list)
    port_text: dict = field(default_factory=dict)      # port name -> shown text (a sum's sign)
    recorded: dict = field(default_factory=dict)       # output name -> recorded names
    clock: bool = False
    built: bool = True
    bad: bool = False
    bad_ports: set = field(default_factory=set)


@dataclass
class Sketch:
    title: str
    boxes: dict
    edges: list
    problems: list = field(default_factory=list)        # texts, listed under the drawing
    loop: set = field(default_factory=set)              # block names in an algebraic loop


# ---- from a diagram to a sketch ------------------------------------------------------------
def _fmt_value(v, unit: str = "") -> str:
    u = f" {unit}" if unit else ""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return f"{float(v):.4g}{u}"
    if isinstance(v, np.ndarray):
        if v.size == 1:
            return f"{float(v.reshape(-1)[0]):.4g}{u}"
        if v.ndim == 1 and v.size <= 4:
            return "[" + ", ".join(f"{float(x):.3g}" for x in v) + "]" + u
        return "x".join(str(n) for n in v.shape) + " matrix" if v.ndim == 2 else \
            f"{v.size} values"
    if isinstance(v, (list, tuple)):
        text = "[" + ", ".join(_fmt_value(x) for x in v) + "]"
    else:
        text = str(v)
    return text if len(text) <= 28 else text[:25] + "..."


def param_lines(cls, values: dict, given) -> list[str]:
    """``name = value`` for the parameters the diagram sets (``given``), in the class's
    order; symmetric limits as ``±X``; at most MAX_PARAM_LINES lines."""
    out = []
    names = [q.name for q in cls.parameters if q.name in given and q.name in values]
    units = {q.name: q.unit for q in cls.parameters}
    done = set()
    for lo, hi in (("lower", "upper"),):
        if lo in names and hi in names:
            a, b = values[lo], values[hi]
            try:
                if np.all(np.asarray(a, float) == -np.asarray(b, float)):
                    out.append(f"±{_fmt_value(b, units[hi])}")
                    done |= {lo, hi}
            except (TypeError, ValueError):
                pass
    for n in names:
        if n in done or (cls.type_name == "sum" and n == "signs"):
            continue
        out.append(f"{n} = {_fmt_value(values[n], units.get(n, ''))}")
    if len(out) > MAX_PARAM_LINES:
        out = out[:MAX_PARAM_LINES - 1] + [f"(+{len(out) - MAX_PARAM_LINES + 1} more)"]
    return out


def _box_of(name: str, blk, cls, spec) -> Box:
    values = dict(blk.params._asdict()) if hasattr(blk.params, "_asdict") else {}
    b = Box(name, cls.type_name, "clock" if (blk.event_outputs and not blk.inputs and
                                             not blk.outputs_) else cls.category,
            [i.name for i in blk.inputs], [o.name for o in blk.outputs_],
            list(blk.event_inputs), list(blk.event_outputs),
            {o.name: o.depends_on for o in blk.outputs_},
            param_lines(cls, values, getattr(spec, "params", {}) or {}))
    b.clock = b.category == "clock"
    signs = getattr(blk, "signs", None) if cls.type_name == "sum" else None
    if signs is not None and len(signs) == len(b.inputs):
        b.port_text = {p: "\u2212" if s < 0 else "+" for p, s in zip(b.inputs, signs)}
    return b


def sketch(diagram, problems=()) -> Sketch:
    """What of ``diagram`` can be drawn: every block the compile step's own stages (context,
    subsystems, ``build_block``) can build, with its declared ports and feedthrough; the
    others as boxes with the ports their links name. ``problems``: the compile step's, if
    it failed (their blocks and ports are marked)."""
    from blocksim.engine.compile.model import build_block, evaluate_context
    from blocksim.engine.compile.palette import default_registry
    from blocksim.engine.compile.subsystems import flatten
    from blocksim.engine.errors import ProblemList

    scratch = ProblemList()              # (the problems are the compile step's, given)
    failed: set = set()
    context = evaluate_context(diagram, scratch, failed)
    semantics = str(dict(diagram.solver).get("semantics", "exact"))
    flat = flatten(diagram, context, failed, default_registry(), scratch)
    boxes: dict[str, Box] = {}
    for fb in flat.blocks:
        built = build_block(fb, semantics, lambda line, msg: None)
        if built is not None:
            boxes[fb.name] = _box_of(fb.name, built[0], fb.cls, fb.spec)
        else:
            boxes[fb.name] = Box(fb.name, fb.cls.type_name, fb.cls.category, built=False)
    unknown = set()
    for spec in diagram.blocks:          # a block whose type is unknown: flatten dropped it
        if spec.name not in boxes and not any(n.startswith(spec.name + ".") for n in boxes):
            boxes[spec.name] = Box(spec.name, str(spec.type), "misc", built=False)
            unknown.add(spec.name)
    records: dict[tuple[str, str | None], list[str]] = {}
    for rname, ref in flat.record:
        records.setdefault((ref.block, ref.port), []).append(rname)

    edges = []
    for links, event in ((flat.links, False), (flat.events, True)):
        for link in links:
            if link.src is None:
                continue
            for dst in link.dsts:
                e = _edge(boxes, link.src, dst, event)
                if e is None:
                    continue
                if not event:
                    e.label = ", ".join(records.get((e.src, e.sport), []) or
                                        records.get((e.src, None), []))
                edges.append(e)
    for links, event in ((diagram.links, False), (diagram.events, True)):
        for link in links:               # (the links of the blocks flatten dropped)
            for dst in link.dsts:
                if link.src.block in unknown or dst.block in unknown:
                    e = _edge(boxes, link.src, dst, event)
                    if e is not None:
                        edges.append(e)
    linked = {(e.src, e.sport) for e in edges if not e.event}
    for (block, port), names in records.items():
        b = boxes.get(block)
        if b is None or not b.outputs:
            continue
        port = port if port is not None else b.outputs[0]
        if port in b.outputs and (block, port) not in linked:
            b.recorded[port] = names         # (a linked one labels its link)
    sk = Sketch(diagram.title or Path(diagram.path or "diagram").stem, boxes, edges)
    for p in problems:
        sk.problems.append(str(p))
        w = getattr(p, "where", None)
        if w is not None and w.block in boxes:
            boxes[w.block].bad = True
            if w.port:
                boxes[w.block].bad_ports.add(w.port)
    for e in edges:
        if e.sport in boxes[e.src].bad_ports or e.dport in boxes[e.dst].bad_ports:
            e.bad = True
    mark_loops(sk)
    return sk


def _edge(boxes, src, dst, event) -> _Edge | None:
    if src.block not in boxes or dst.block not in boxes:
        return None
    sb, db = boxes[src.block], boxes[dst.block]
    souts = sb.event_outputs if event else sb.outputs
    dins = db.event_inputs if event else db.inputs
    sp = src.port if src.port is not None else (souts[0] if len(souts) == 1 else "?")
    dp = dst.port if dst.port is not None else (dins[0] if len(dins) == 1 else "?")
    bad = False
    for b, port, ports in ((sb, sp, souts), (db, dp, dins)):
        if port not in ports:
            if b.built:                  # a port the block does not have: shown, in red
                b.bad_ports.add(port)
                bad = True
            ports.append(port)
    return _Edge(src.block, sp, dst.block, dp, event, bad=bad)


def mark_loops(sk: Sketch) -> None:
    """Mark the links and blocks of every algebraic loop: cycles of the port graph (a link
    from an output to an input; inside a block, an input to each output that depends on it
    directly, as the block declares; a block that could not be built: every input to every
    output)."""
    g = nx.DiGraph()
    for e in sk.edges:
        if not e.event:
            g.add_edge(("o", e.src, e.sport), ("i", e.dst, e.dport), edge=e)
    for b in sk.boxes.values():
        for out in b.outputs:
            deps = b.depends.get(out, None)
            for i in (b.inputs if deps is None else deps):
                g.add_edge(("i", b.name, i), ("o", b.name, out))
    for comp in nx.strongly_connected_components(g):
        if len(comp) < 2:
            continue
        sub = g.subgraph(comp)
        for a, z, data in sub.edges(data=True):
            if "edge" in data:
                data["edge"].bad = True
        sk.loop |= {n[1] for n in comp}
    if sk.loop and not any("algebraic loop" in p for p in sk.problems):
        sk.problems.append("algebraic loop through " + ", ".join(sorted(sk.loop)))


# ---- sketch from a compiled model (the ports it resolved) -----------------------------------
def diagram_edges(model) -> list[_Edge]:
    """Every connection of a compiled model, with port names resolved (``a -> b`` as
    ``a.y -> b.u``)."""
    edges = []
    for links, event in ((model.links, False), (model.events, True)):
        for link in links:
            sb = model.block(link.src.block).block
            names = sb.event_outputs if event else [o.name for o in sb.outputs_]
            sp = link.src.port if link.src.port is not None else (names[0] if names else "?")
            for dst in link.dsts:
                db = model.block(dst.block).block
                dn = db.event_inputs if event else [i.name for i in db.inputs]
                dp = dst.port if dst.port is not None else (dn[0] if dn else "?")
                edges.append(_Edge(link.src.block, sp, dst.block, dp, event))
    return edges


# ---- layout by Graphviz's dot ---------------------------------------------------------------
def dot_program() -> str | None:
    """The path of Graphviz's ``dot`` (``BLOCKSIM_DOT`` overrides; empty: none)."""
    env = os.environ.get("BLOCKSIM_DOT")
    if env is not None:
        return env or None
    return shutil.which("dot")


def _rec(text: str) -> str:
    """``text`` escaped for a record label."""
    out = []
    for ch in text:
        if ch in "{}|<>\"\\ ":
            out.append("\\" + ch if ch != " " else "\\ ")
        else:
            out.append(ch)
    return "".join(out)


def _id(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _used_ports(sk: Sketch):
    used = set()
    for e in sk.edges:
        used.add((e.src, "eo" if e.event else "o", e.sport))
        used.add((e.dst, "ei" if e.event else "i", e.dport))
    return used


def _fields(b: Box, used) -> list[tuple[str, str, str]]:
    """The record fields of ``b`` in dot's order: (kind, port, text)."""
    f = [("i", p, b.port_text.get(p, p)) for p in b.inputs]
    f += [("ei", p, "") for p in b.event_inputs if (b.name, "ei", p) in used]
    f += [("body", "", "")]
    f += [("eo", p, "") for p in b.event_outputs if (b.name, "eo", p) in used]
    f += [("o", p, f"{p} \u2192 {', '.join(b.recorded[p])}" if p in b.recorded else p)
          for p in b.outputs]
    return f


def body_lines(b: Box) -> list[tuple[str, str]]:
    """(text, style) lines inside a box: name, type, parameters."""
    lines = [(b.name, "name"), (b.type_name, "type")]
    lines += [(p, "param") for p in b.params]
    return lines


def dot_source(sk: Sketch) -> str:
    used = _used_ports(sk)
    out = ["digraph blocksim {", "  rankdir=LR; splines=spline; nodesep=0.35; ranksep=0.55;",
           f'  node [shape=record, fontname="{FONT}", fontsize={FONT_SIZE:g}, margin="0.06,0.03"];',
           f'  edge [fontname="{FONT}", fontsize={FONT_SIZE - 1:g}, arrowsize=0.7];']
    for b in sk.boxes.values():
        fl = _fields(b, used)
        ins = [x for x in fl if x[0] == "i"]
        outs = [x for x in fl if x[0] == "o"]
        evi = [x for x in fl if x[0] == "ei"]
        evo = [x for x in fl if x[0] == "eo"]
        # the body's text: dot sizes the field for it (the same font as the drawing)
        body = "\\n".join(_rec(t) for t, _ in body_lines(b))
        mid = []
        if evi:
            mid.append("{" + "|".join(f"<ei_{k}> " for k in range(len(evi))) + "}")
        mid.append(body)
        if evo:
            mid.append("{" + "|".join(f"<eo_{k}> " for k in range(len(evo))) + "}")
        parts = []
        if ins:
            parts.append("{" + "|".join(f"<i_{k}> {_rec(t)}" for k, (_, _, t) in
                                        enumerate(ins)) + "}")
        parts.append("{" + "|".join(mid) + "}")
        if outs:
            parts.append("{" + "|".join(f"<o_{k}> {_rec(t)}" for k, (_, _, t) in
                                        enumerate(outs)) + "}")
        out.append(f"  {_id(b.name)} [label=\"{{{'|'.join(parts)}}}\"];")
    back = feedback_edges(sk)
    for k, e in enumerate(sk.edges):
        sb, db = sk.boxes[e.src], sk.boxes[e.dst]
        if e.event:
            used_eo = [p for p in sb.event_outputs if (sb.name, "eo", p) in used]
            used_ei = [p for p in db.event_inputs if (db.name, "ei", p) in used]
            tail = f"eo_{used_eo.index(e.sport)}:s"
            head = f"ei_{used_ei.index(e.dport)}:n"
        else:
            tail = f"o_{sb.outputs.index(e.sport)}:e"
            head = f"i_{db.inputs.index(e.dport)}:w"
        attrs = [f'id="e{k}"']
        if e.label:
            attrs.append(f'label={_id(e.label)}')
        if e.event:
            attrs.append("style=dashed")
        if k in back:
            # a feedback link goes out to the right first, through a point one rank past its
            # source: dot then routes its way back around the boxes, not through its source
            out.append(f'  "__fb{k}" [shape=point, width=0.01, height=0.01, label=""];')
            out.append(f'  {_id(e.src)}:{tail} -> "__fb{k}" [id="e{k}a", arrowhead=none];')
            out.append(f'  "__fb{k}" -> {_id(e.dst)}:{head} [{", ".join(attrs)}];')
        else:
            out.append(f"  {_id(e.src)}:{tail} -> {_id(e.dst)}:{head} [{', '.join(attrs)}];")
    out.append("}")
    return "\n".join(out) + "\n"


def feedback_edges(sk: Sketch) -> set[int]:
    """Indices of the data links that close a cycle of the block graph (a depth-first search
    from the sources, in the diagram's order): the feedback links."""
    names = list(sk.boxes)
    g = nx.DiGraph()
    g.add_nodes_from(names)
    g.add_edges_from((e.src, e.dst) for e in sk.edges if not e.event and e.src != e.dst)
    back = back_edges(g, names)
    return {k for k, e in enumerate(sk.edges) if not e.event and (e.src, e.dst) in back}


@dataclass
class Geometry:
    """Positions in points (y up): the bounding box, each box's field rectangles (in the
    order of :func:`_fields`), each edge's cubic Bezier points and arrow tip, label places."""

    bb: tuple
    fields: dict
    splines: list
    labels: list


def dot_layout(sk: Sketch, program: str) -> Geometry:
    """Run ``dot -Tjson`` on the sketch; raises OSError or ValueError if it fails."""
    src = dot_source(sk)
    proc = subprocess.run([program, "-Tjson"], input=src, capture_output=True, text=True,
                          timeout=DOT_TIMEOUT)
    if proc.returncode != 0:
        raise ValueError(f"dot failed: {proc.stderr.strip()[:300]}")
    d = json.loads(proc.stdout)
    bb = tuple(float(v) for v in d["bb"].split(","))
    objs = d.get("objects", [])
    fields = {}
    for o in objs:
        rects = [tuple(float(v) for v in r.split(",")) for r in o.get("rects", "").split()]
        fields[o["name"]] = rects
    n = len(sk.edges)
    splines, labels = [([], None)] * n, [None] * n
    first: dict[int, list] = {}
    for e in d.get("edges", []):          # (in dot's order: matched by the id given them)
        eid = str(e.get("id", ""))
        if not eid.startswith("e"):
            continue
        if eid.endswith("a"):             # the first leg of a feedback link
            first[int(eid[1:-1])] = _parse_spline(e.get("pos", ""))[0]
            continue
        k = int(eid[1:])
        if 0 <= k < n:
            splines[k] = _parse_spline(e.get("pos", ""))
            lp = e.get("lp")
            labels[k] = tuple(float(v) for v in lp.split(",")) if lp else None
    for k, pts in first.items():          # one path: the first leg, then the second
        if 0 <= k < n and pts:
            splines[k] = (pts + splines[k][0][1:], splines[k][1])
    return Geometry(bb, fields, splines, labels)


def _parse_spline(pos: str):
    """dot's ``pos`` of an edge: ``e,x,y`` (the arrow tip) and the Bezier points."""
    tip, pts = None, []
    for tok in pos.split():
        if tok.startswith("e,"):
            _, x, y = tok.split(",")
            tip = (float(x), float(y))
        elif tok.startswith("s,"):
            continue
        else:
            x, y = tok.split(",")[:2]
            pts.append((float(x), float(y)))
    return pts, tip


# ---- drawing ---------------------------------------------------------------------------------
def _legend_handles(sk: Sketch, cats):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    h = [Line2D([], [], color=DATA_COLOR, lw=1.2, label="data link"),
         Line2D([], [], color=EVENT_COLOR, lw=1.2, ls="--", label="activation link")]
    if any(e.bad for e in sk.edges) or any(b.bad for b in sk.boxes.values()):
        h.append(Line2D([], [], color=BAD_COLOR, lw=2.2, label="problem / algebraic loop"))
    h += [Patch(fc=COLORS.get(c, "#ffffff"), ec="#333333",
                label="clock (event source)" if c == "clock" else c) for c in sorted(cats)]
    return h


def _problem_text(sk: Sketch) -> list[str]:
    import textwrap
    lines = []
    for p in sk.problems[:6]:
        lines += textwrap.wrap(p, 150) or [""]
    if len(sk.problems) > 6:
        lines.append(f"... and {len(sk.problems) - 6} more problems")
    return lines


def render_dot(sk: Sketch, geo: Geometry, path, title: str) -> None:
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch
    from matplotlib.path import Path as MPath

    x0, y0, x1, y1 = geo.bb
    pad = 14.0
    probs = _problem_text(sk)
    top_in, bottom_in = 0.45, 0.45 + 0.16 * len(probs)
    w_in = (x1 - x0 + 2 * pad) / 72
    h_in = (y1 - y0 + 2 * pad) / 72
    W, H = max(w_in, 6.0), h_in + top_in + bottom_in
    fig = Figure(figsize=(W, H))
    ax = fig.add_axes([(W - w_in) / 2 / W, bottom_in / H, w_in / W, h_in / H])
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.axis("off")
    used = _used_ports(sk)
    for b in sk.boxes.values():
        rects = geo.fields.get(b.name) or []
        fl = _fields(b, used)
        if len(rects) != len(fl):
            continue
        xs = [r[0] for r in rects] + [r[2] for r in rects]
        ys = [r[1] for r in rects] + [r[3] for r in rects]
        bx0, bx1, by0, by1 = min(xs), max(xs), min(ys), max(ys)
        red = b.bad or b.name in sk.loop
        ax.add_patch(FancyBboxPatch((bx0, by0), bx1 - bx0, by1 - by0,
                                    boxstyle="round,pad=0,rounding_size=4",
                                    fc=COLORS.get(b.category, "#ffffff"),
                                    ec=BAD_COLOR if red else "#333333",
                                    lw=2.2 if red else (1.5 if b.clock else 1.0), zorder=2))
        for (kind, port, text), (rx0, ry0, rx1, ry1) in zip(fl, rects):
            cy = (ry0 + ry1) / 2
            if kind == "body":
                _body_text(ax, b, (rx0 + rx1) / 2, ry0, ry1)
            elif kind in ("i", "o"):
                linked = (b.name, kind, port) in used or port in b.recorded
                bad = port in b.bad_ports
                color = BAD_COLOR if bad else (PORT_COLOR if linked else QUIET_COLOR)
                ax.text(rx0 + 3 if kind == "i" else rx1 - 3, cy, text,
                        ha="left" if kind == "i" else "right", va="center",
                        fontsize=FONT_SIZE - 0.5, color=color, zorder=4, family=FONT,
                        weight="bold" if b.port_text.get(port) else "normal")
            else:                       # an event port (linked: the others are left out)
                px = (rx0 + rx1) / 2
                py = ry1 if kind == "ei" else ry0
                ax.plot([px], [py - 2.5 if kind == "ei" else py + 2.5], marker="v", ms=5,
                        color=EVENT_COLOR, zorder=5)
        if b.clock:
            cx, cy, r = bx1 - 8, by1 - 8, 5
            from matplotlib.patches import Circle
            ax.add_patch(Circle((cx, cy), r, fc="white", ec=EVENT_COLOR, lw=1.0, zorder=5))
            ax.plot([cx, cx], [cy, cy + 0.8 * r], color=EVENT_COLOR, lw=0.9, zorder=6)
            ax.plot([cx, cx + 0.6 * r], [cy, cy], color=EVENT_COLOR, lw=0.9, zorder=6)
    for e, (pts, tip), lp in zip(sk.edges, geo.splines, geo.labels):
        if len(pts) < 4:
            continue
        color = BAD_COLOR if e.bad else (EVENT_COLOR if e.event else DATA_COLOR)
        codes = [MPath.MOVETO] + [MPath.CURVE4] * (len(pts) - 1)
        n = 1 + 3 * ((len(pts) - 1) // 3)
        ax.add_patch(FancyArrowPatch(path=MPath(pts[:n], codes[:n]), arrowstyle="-",
                                     color=color, lw=2.0 if e.bad else 1.1,
                                     ls="--" if e.event else "-", zorder=3))
        if tip is not None:
            ax.add_patch(FancyArrowPatch(pts[n - 1], tip, arrowstyle="-|>", mutation_scale=9,
                                         color=color, lw=1.0, shrinkA=0, shrinkB=0, zorder=3))
        if e.label and lp is not None:
            ax.text(lp[0], lp[1], e.label, ha="center", va="center", fontsize=FONT_SIZE - 1,
                    color=color, style="italic", zorder=4, family=FONT)
    cats = {b.category for b in sk.boxes.values()}
    fig.legend(handles=_legend_handles(sk, cats), loc="lower left",
               ncol=max(2, min(6, int(W / 1.6))), fontsize=8,
               frameon=False, bbox_to_anchor=(0.01, (0.16 * len(probs) + 0.02) / H))
    for k, line in enumerate(probs):
        fig.text(0.01, (0.16 * (len(probs) - k) - 0.1) / H, line, fontsize=7.5,
                 color=BAD_COLOR, family=FONT, va="bottom")
    fig.suptitle(title, fontsize=11, y=1 - 0.12 / H, va="top")
    fig.savefig(path, dpi=110)


def _body_text(ax, b: Box, x, y0, y1) -> None:
    lines = body_lines(b)
    step = (y1 - y0) / (len(lines) + 0.0)
    for k, (text, style) in enumerate(lines):
        y = y1 - step * (k + 0.5)
        kw = dict(name=dict(weight="bold", fontsize=FONT_SIZE),
                  type=dict(style="italic", fontsize=FONT_SIZE - 1, color="#444444"),
                  param=dict(fontsize=FONT_SIZE - 1, color="#222222"))[style]
        ax.text(x, y, text, ha="center", va="center", zorder=4, family=FONT, **kw)


# ---- the built-in layout (without Graphviz) --------------------------------------------------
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
    """Built-in layout: positions (box centres) of the blocks, and the feedback (back) edges.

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


def render_builtin(sk: Sketch, path, title: str) -> None:
    """The drawing without Graphviz: layered boxes, straight links, feedback routed below."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch
    from matplotlib.path import Path as MPath

    names = list(sk.boxes)
    edges = sk.edges
    clocks = frozenset(n for n, b in sk.boxes.items() if b.clock)
    pos, back = layout(names, edges, clocks)
    used = _used_ports(sk)
    info = {}
    for n, b in sk.boxes.items():
        nport = max(len(b.inputs), len(b.outputs), 1)
        nline = 2 + len(b.params)
        info[n] = dict(h=max(0.9, 0.38 * nport + 0.35, 0.24 * nline + 0.3))

    def in_pt(n, port, event):
        x, y = pos[n]
        b, h = sk.boxes[n], info[n]["h"]
        names_ = [p for p in b.event_inputs if (n, "ei", p) in used] if event else b.inputs
        k, m = (names_.index(port), len(names_)) if port in names_ else (0, 1)
        if event:
            return (x - BW / 2 + BW * (k + 1) / (m + 1), y + h / 2)
        return (x - BW / 2, y + h / 2 - h * (k + 1) / (m + 1))

    def out_pt(n, port, event):
        x, y = pos[n]
        b, h = sk.boxes[n], info[n]["h"]
        names_ = [p for p in b.event_outputs if (n, "eo", p) in used] if event else b.outputs
        k, m = (names_.index(port), len(names_)) if port in names_ else (0, 1)
        if event:
            return (x - BW / 2 + BW * (k + 1) / (m + 1), y - h / 2)
        return (x + BW / 2, y + h / 2 - h * (k + 1) / (m + 1))

    xs = [p[0] for p in pos.values()] or [0.0]
    ys = [p[1] for p in pos.values()] or [0.0]
    hmax = max((i["h"] for i in info.values()), default=1.0)
    probs = _problem_text(sk)
    x0, x1 = min(xs) - BW, max(xs) + BW
    y0, y1 = min(ys) - hmax / 2 - 0.6 - 0.35 * len(back), max(ys) + hmax / 2 + 0.6
    w_in, h_in = (x1 - x0) * 0.9 + 0.4, (y1 - y0) * 0.9 + 1.0 + 0.16 * len(probs)
    fig = Figure(figsize=(max(w_in, 5.0), max(h_in, 3.0)), layout="constrained")
    ax = fig.add_subplot()
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.axis("off")
    for n, (x, y) in pos.items():
        b, h = sk.boxes[n], info[n]["h"]
        red = b.bad or n in sk.loop
        ax.add_patch(FancyBboxPatch((x - BW / 2, y - h / 2), BW, h, boxstyle="round,pad=0.02,"
                                    "rounding_size=0.08", fc=COLORS.get(b.category, "#ffffff"),
                                    ec=BAD_COLOR if red else "#333333",
                                    lw=2.2 if red else (1.6 if b.clock else 1.2), zorder=2))
        lines = body_lines(b)
        for k, (text, style) in enumerate(lines):
            yy = y + (len(lines) - 1) / 2 * 0.22 - 0.22 * k
            kw = dict(name=dict(weight="bold", fontsize=10),
                      type=dict(style="italic", fontsize=8, color="#444444"),
                      param=dict(fontsize=7.5))[style]
            ax.text(x, yy, text, ha="center", va="center", zorder=4, **kw)
        if b.clock:
            cx, cy, r = x + BW / 2 - 0.22, y + h / 2 - 0.22, 0.14
            ax.add_patch(Circle((cx, cy), r, fc="white", ec=EVENT_COLOR, lw=1.2, zorder=5))
        for ip in b.inputs:
            px, py = in_pt(n, ip, False)
            c = BAD_COLOR if ip in b.bad_ports else (PORT_COLOR if (n, "i", ip) in used
                                                     else QUIET_COLOR)
            ax.text(px + 0.06, py, b.port_text.get(ip, ip), ha="left", va="center",
                    fontsize=7, color=c, zorder=4)
        for op in b.outputs:
            px, py = out_pt(n, op, False)
            c = BAD_COLOR if op in b.bad_ports else (PORT_COLOR if (n, "o", op) in used
                                                     else QUIET_COLOR)
            ax.text(px - 0.06, py, op, ha="right", va="center", fontsize=7, color=c, zorder=4)
    bottom = min(ys) - hmax / 2 - 0.35
    n_back = 0
    for e in edges:
        a = out_pt(e.src, e.sport, e.event)
        z = in_pt(e.dst, e.dport, e.event)
        color = BAD_COLOR if e.bad else (EVENT_COLOR if e.event else DATA_COLOR)
        ls = "--" if e.event else "-"
        if (e.src, e.dst) in back or e.src == e.dst:
            yb = bottom - 0.35 * n_back
            n_back += 1
            verts = ([a, (a[0], yb), (z[0], yb), (z[0], z[1] + 0.3), z] if e.event else
                     [a, (a[0] + 0.25, a[1]), (a[0] + 0.25, yb), (z[0] - 0.25, yb),
                      (z[0] - 0.25, z[1]), z])
            p = MPath(verts, [MPath.MOVETO] + [MPath.LINETO] * (len(verts) - 1))
            arrow = FancyArrowPatch(path=p, arrowstyle="-|>", mutation_scale=12, color=color,
                                    ls=ls, lw=1.2, zorder=3)
        else:
            rad = 0.15 if e.event and e.src not in clocks else 0.0
            arrow = FancyArrowPatch(a, z, arrowstyle="-|>", mutation_scale=12, color=color,
                                    ls=ls, lw=1.2, connectionstyle=f"arc3,rad={rad}",
                                    shrinkA=0, shrinkB=1, zorder=3)
        ax.add_patch(arrow)
    cats = {b.category for b in sk.boxes.values()}
    ax.legend(handles=_legend_handles(sk, cats), loc="upper left", bbox_to_anchor=(0, -0.01),
              ncol=4, fontsize=8, frameon=False)
    for k, line in enumerate(probs):
        fig.text(0.01, 0.01 + 0.16 * (len(probs) - 1 - k) / max(h_in, 3.0), line,
                 fontsize=7.5, color=BAD_COLOR)
    ax.set_title(title, fontsize=11)
    fig.savefig(path, dpi=110)


# ---- entry point -----------------------------------------------------------------------------
def draw_diagram(model_or_diagram, path: str | os.PathLike, title: str | None = None,
                 problems=(), notice=None) -> Path:
    """Draw a compiled model's diagram, or a diagram that did not compile (with the compile
    step's ``problems``), into the PNG (or any matplotlib format) at ``path``. ``notice``
    receives one line when Graphviz's ``dot`` is missing (the built-in layout is used)."""
    diagram = getattr(model_or_diagram, "diagram", model_or_diagram)
    sk = sketch(diagram, problems)
    title = title if title is not None else sk.title
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    program = dot_program()
    geo = None
    if program is not None:
        try:
            geo = dot_layout(sk, program)
        except (OSError, ValueError, subprocess.SubprocessError) as exc:
            if notice is not None:
                notice(f"Graphviz's dot failed ({exc}); drawn with the built-in layout")
    elif notice is not None:
        notice("Graphviz's dot is not installed (apt-get install graphviz, brew install "
               "graphviz or conda install graphviz): links are drawn straight, with the "
               "built-in layout")
    if geo is not None:
        render_dot(sk, geo, out, title)
    else:
        render_builtin(sk, out, title)
    return out


__all__ = ["draw_diagram", "sketch", "layout", "diagram_edges", "back_edges", "dot_source",
           "dot_program", "mark_loops", "Sketch", "Box"]

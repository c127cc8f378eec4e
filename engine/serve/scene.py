"""The diagram as the page draws it: levels of blocks, ports and links, positions, and each
block's parameters with their values, units and documentation.

The compiled model holds leaf blocks only (subsystems flattened, names scoped:
``tissue.law``). The page shows one *level* at a time, as Xcos opens a superblock: level
``""`` is the file's own blocks, a subsystem instance among them a box of kind
``subsystem`` that opens its level (``"tissue"``), where the subsystem's ports appear as
port boxes (``in:qd``, ``out:Q``, Xcos's IN_f and OUT_f). A link between two leaves is drawn
at every level that holds both ends (under their ancestors there), and not inside a box.
Ports of a subsystem box carry the names its file declares (``subsystem: inputs:``).

Positions come from :func:`engine.output.draw.layout` (the layered layout ``blocksim draw``
uses), in its units (a column is ``DX`` wide), which the page scales.
"""
from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from blocksim.engine.output.draw import BW, _Edge, diagram_edges, layout

#: pixels per layout unit (draw.py's boxes are BW = 1.7 units wide)
SCALE = 70.0


def jsonable(v: Any) -> Any:
    """A parameter's or context entry's value as JSON (an array of one element as a number,
    non-finite floats as text: JSON has no inf or nan)."""
    if isinstance(v, np.ndarray):
        if v.size == 1:
            return jsonable(v.reshape(-1)[0].item())
        return [jsonable(x) for x in v.tolist()]
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    if isinstance(v, (bool, int, float, str)) or v is None:
        return v
    return str(v)


def _text(v: Any) -> str:
    """A value as written in the file, as text."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    return str(v)


def _children(prefix: str, names: list[str]) -> list[str]:
    """The ids of the immediate children of level ``prefix`` (leaves and subsystems), in the
    order their first leaf comes."""
    out, seen = [], set()
    for n in names:
        if prefix and not n.startswith(prefix + "."):
            continue
        rest = n[len(prefix) + 1:] if prefix else n
        head = rest.split(".", 1)[0]
        cid = f"{prefix}.{head}" if prefix else head
        if cid not in seen:
            seen.add(cid)
            out.append(cid)
    return out


def _ancestor(prefix: str, leaf: str) -> str | None:
    """The child of level ``prefix`` that holds ``leaf``, or None if ``leaf`` is outside."""
    if prefix and not leaf.startswith(prefix + "."):
        return None
    rest = leaf[len(prefix) + 1:] if prefix else leaf
    head = rest.split(".", 1)[0]
    return f"{prefix}.{head}" if prefix else head


class _Groups:
    """The subsystem instances of a flattened diagram: their files and declared ports."""

    def __init__(self, flat_blocks):
        self.files: dict[str, str] = {}         # scoped instance -> its file
        self.used_at: dict[str, tuple] = {}     # scoped instance -> (parent file, line)
        for fb in flat_blocks:
            for use in fb.origin.chain:
                self.files.setdefault(use.instance, use.file)
                self.used_at.setdefault(use.instance, (use.parent_file, use.line))
        self._specs: dict[str, Any] = {}

    def spec(self, group: str):
        if group not in self._specs:
            from blocksim.engine.compile.subsystems import load_subsystem
            try:
                self._specs[group] = load_subsystem(self.files[group]).subsystem
            except Exception:     # (a file changed or vanished since: leaf port names)
                self._specs[group] = None
        return self._specs[group]

    def port(self, group: str, leaf: str, port: str, kind: str) -> str | None:
        """The name of ``group``'s port of ``kind`` (``inputs``, ``outputs``,
        ``event_inputs``, ``event_outputs``) that reaches the leaf port ``leaf.port``."""
        spec = self.spec(group)
        if spec is None:
            return None
        local = leaf[len(group) + 1:]
        head, _, rest = local.partition(".")
        inner = f"{group}.{head}"
        for sp in getattr(spec, kind):
            for ref in sp.refs:
                if ref.block != head:
                    continue
                if not rest:                       # a leaf of this subsystem
                    if ref.port is None or ref.port == port:
                        return sp.name
                elif inner in self.files:          # a port of a subsystem inside it
                    if ref.port is None or self.port(inner, leaf, port, kind) == ref.port:
                        return sp.name
        return None


def _jsonable_param(q, raw, value, line) -> dict:
    return {"name": q.name, "kind": q.kind, "text": None if raw is None else _text(raw),
            "value": jsonable(value), "unit": q.unit, "doc": q.doc,
            "bounds": q.bounds_text(), "min": q.min, "max": q.max, "strict": q.strict,
            "line": line}


def block_values(model) -> dict[str, dict[str, Any]]:
    """Each leaf block's parameter values (what its ``p`` holds), by block and name."""
    out = {}
    for cb in model.blocks:
        vals = {}
        for q in type(cb.block).parameters:
            vals[q.name] = jsonable(getattr(cb.params, q.name, None))
        out[cb.name] = vals
    return out


def build_scene(model, flat_blocks, registry=None) -> dict[str, Any]:
    """The page's picture of ``model`` (see the module): levels, blocks and their docs."""
    from blocksim.engine.block.palette_doc import palette_text
    from blocksim.engine.compile.subsystems import show_path

    names = [cb.name for cb in model.blocks]
    flat = {fb.name: fb for fb in flat_blocks}
    groups = _Groups(flat_blocks)
    edges = diagram_edges(model)
    blk = {cb.name: cb.block for cb in model.blocks}

    blocks: dict[str, dict] = {}
    docs: dict[str, str] = {}
    for cb in model.blocks:
        cls = type(cb.block)
        fb = flat.get(cb.name)
        raw = dict(fb.spec.params) if fb is not None else {}
        plines = dict(fb.spec.param_lines) if fb is not None else {}
        params = [_jsonable_param(q, raw.get(q.name), getattr(cb.params, q.name, None),
                                  plines.get(q.name)) for q in cls.parameters]
        if cls.type_name not in docs:
            try:
                docs[cls.type_name] = palette_text(registry, cls) if registry is not None \
                    else (cls.__doc__ or "")
            except Exception:      # (a user's class with an odd docstring: its raw text)
                docs[cls.type_name] = cls.__doc__ or ""
        blocks[cb.name] = {
            "name": cb.name, "type": cls.type_name, "category": getattr(cls, "category", ""),
            "file": show_path(fb.origin.file) if fb is not None else model.diagram.path,
            "line": cb.line, "plugin": fb.plugin if fb is not None else None,
            "params": params,
            "inputs": [i.name for i in cb.block.inputs],
            "outputs": [o.name for o in cb.block.outputs_],
            "event_inputs": list(cb.block.event_inputs),
            "event_outputs": list(cb.block.event_outputs)}

    levels = {}
    pending = [""]
    while pending:
        prefix = pending.pop(0)
        levels[prefix] = _level(prefix, names, edges, blk, groups, model)
        pending += [n["id"] for n in levels[prefix]["nodes"] if n["kind"] == "subsystem"]
    subsystems = {g: {"file": show_path(f), "used_at": groups.used_at.get(g)}
                  for g, f in groups.files.items()}
    return {"title": model.diagram.title, "file": model.diagram.path, "levels": levels,
            "blocks": blocks, "docs": docs, "subsystems": subsystems}


def _level(prefix, names, edges, blk, groups, model) -> dict:
    """One level: its nodes (with ports and positions) and links."""
    kids = _children(prefix, names)
    leaf = {n for n in names}
    nodes: dict[str, dict] = {}
    for cid in kids:
        if cid in leaf:
            b = blk[cid]
            nodes[cid] = {"id": cid, "label": cid.rsplit(".", 1)[-1], "kind": "block",
                          "type": b.type_name, "category": getattr(type(b), "category", ""),
                          "inputs": [i.name for i in b.inputs],
                          "outputs": [o.name for o in b.outputs_],
                          "event_inputs": list(b.event_inputs),
                          "event_outputs": list(b.event_outputs),
                          "clock": bool(b.event_outputs and not b.inputs and not b.outputs_)}
        else:
            spec = groups.spec(cid)
            f = groups.files.get(cid) or ""
            declared = {k: [sp.name for sp in getattr(spec, k)] if spec is not None else []
                        for k in ("inputs", "outputs", "event_inputs", "event_outputs")}
            nodes[cid] = {"id": cid, "label": cid.rsplit(".", 1)[-1], "kind": "subsystem",
                          "type": os.path.splitext(os.path.basename(f))[0].split("#")[-1],
                          "category": getattr(spec, "category", "") or "subsystem",
                          **declared, "clock": False}
    links, seen = [], set()

    def end(leafname, port, kind):
        """The node id and port at this level of a leaf port (None: outside this level)."""
        a = _ancestor(prefix, leafname)
        if a is None:
            return None
        if a == leafname:
            return a, port
        name = groups.port(a, leafname, port, kind) or \
            f"{leafname[len(a) + 1:]}.{port}"
        lst = nodes[a][kind]
        if name not in lst:
            lst.append(name)
        return a, name

    for e in edges:
        skind = "event_outputs" if e.event else "outputs"
        dkind = "event_inputs" if e.event else "inputs"
        sa, da = _ancestor(prefix, e.src), _ancestor(prefix, e.dst)
        if sa is not None and sa == da and sa not in leaf:
            continue                              # inside a subsystem box
        s = end(e.src, e.sport, skind)
        d = end(e.dst, e.dport, dkind)
        if prefix and (sa is None) != (da is None):
            # a link that crosses this level's boundary: its end at the level's port box
            if sa is None and d is not None:
                pname = groups.port(prefix, e.dst, e.dport, dkind) or f"{e.src}.{e.sport}"
                pid = f"{prefix}.in:{pname}" if not e.event else f"{prefix}.evin:{pname}"
                nodes.setdefault(pid, _port_node(pid, pname, "in", e.event))
                s = (pid, pname)
            elif da is None and s is not None:
                pname = groups.port(prefix, e.src, e.sport, skind) or f"{e.dst}.{e.dport}"
                pid = f"{prefix}.out:{pname}" if not e.event else f"{prefix}.evout:{pname}"
                nodes.setdefault(pid, _port_node(pid, pname, "out", e.event))
                d = (pid, pname)
        if s is None or d is None:
            continue
        key = (s, d, e.event)
        if key in seen:
            continue
        seen.add(key)
        links.append({"src": s[0], "sport": s[1], "dst": d[0], "dport": d[1],
                      "event": e.event, "leaf_src": f"{e.src}.{e.sport}",
                      "leaf_dst": f"{e.dst}.{e.dport}"})
    order = list(nodes)
    ledges = [_Edge(lk["src"], lk["sport"], lk["dst"], lk["dport"], lk["event"])
              for lk in links]
    clocks = frozenset(n for n, v in nodes.items() if v["clock"])
    pos, back = layout(order, ledges, clocks)
    for lk in links:
        lk["back"] = (lk["src"], lk["dst"]) in back or lk["src"] == lk["dst"]
    for n, v in nodes.items():
        x, y = pos[n]
        nport = max(len(v["inputs"]), len(v["outputs"]), 1)
        h = max(0.9, 0.38 * nport + 0.35)
        w = BW if v["kind"] != "port" else 0.9
        v.update(x=round((x - w / 2) * SCALE, 1), y=round(-(y + h / 2) * SCALE, 1),
                 w=round(w * SCALE, 1), h=round(h * SCALE, 1))
    if nodes:
        x0 = min(v["x"] for v in nodes.values())
        y0 = min(v["y"] for v in nodes.values())
        for v in nodes.values():
            v["x"] = round(v["x"] - x0 + 20, 1)
            v["y"] = round(v["y"] - y0 + 20, 1)
    width = max((v["x"] + v["w"] for v in nodes.values()), default=0) + 20
    height = max((v["y"] + v["h"] for v in nodes.values()), default=0) + 20
    return {"id": prefix, "nodes": list(nodes.values()), "links": links,
            "width": width, "height": height}


def _port_node(pid: str, name: str, side: str, event: bool) -> dict:
    """A subsystem's port inside its level (Xcos's IN_f / OUT_f, CLKINV_f / CLKOUTV_f)."""
    if side == "in":
        ins, outs = [], ([] if event else [name])
        evi, evo = [], ([name] if event else [])
    else:
        ins, outs = ([] if event else [name]), []
        evi, evo = ([name] if event else []), []
    return {"id": pid, "label": name, "kind": "port", "type": f"{side}put port",
            "category": "port", "inputs": ins, "outputs": outs, "event_inputs": evi,
            "event_outputs": evo, "clock": False}


__all__ = ["build_scene", "block_values", "jsonable", "SCALE"]

"""blocksim diagram -> an Xcos 6.1 file (``blocksim export diagram.yaml --out model.xcos``).

The diagram is compiled first (so subsystems are flattened, parameters evaluated and checked),
then each leaf block is written as the Xcos block it mirrors, with its dialog values
(``exprs``) as Scilab text of the evaluated numbers. The block elements are copies of
templates written by Xcos itself (``templates.xml``, engine/xcos/templates.py); Xcos's
``scicos_simulate`` re-evaluates every model from its ``exprs``. Fan-out becomes SPLIT_f /
CLKSPLIT_f blocks, each recorded signal a TOWS_c (named after it) on the recording clock
(``record: every: P``: a CLOCK_c of its own). The paper's domain blocks, which Xcos has no
block for, become groups of palette blocks (EXPRESSION, INTEGRAL_m, SATURATION, TIME_f:
engine/xcos/groups.py). The solver is written as the Xcos solver nearest it (xcos_solver).
A block type without an Xcos equivalent, or a value Xcos cannot take, is an error naming the
block; nothing is written then.
"""
from __future__ import annotations

import copy
import itertools
import math
import xml.etree.ElementTree as ET

import numpy as np

from blocksim.engine.errors import DiagramError, Problem, Where
from blocksim.engine.xcos.groups import GROUPS, Group
from blocksim.engine.xcos.scitext import (  # noqa: F401  (scilab_expr: the export's API)
    ExportError, _mat, _num, _poly, _vec, scilab_expr)
from blocksim.engine.xcos.templates import load as load_templates


def _block_exprs(cb, model) -> tuple[str, list[str]]:
    """(gui, exprs) of a compiled block."""
    t = cb.block.type_name
    p = cb.params
    g = lambda k: getattr(p, k)      # noqa: E731
    if t == "constant":
        return "CONST_m", [_vec(g("value"))]
    if t == "sine":
        if np.any(np.asarray(g("bias")) != 0):
            raise ExportError("a sine with a bias has no GENSIN_f form")
        return "GENSIN_f", [_vec(g("amplitude")), _vec(g("frequency")), _vec(g("phase"))]
    if t == "time":
        return "TIME_f", []
    if t == "step":
        return "STEP_FUNCTION", [_num(g("time")), _vec(g("before")), _vec(g("after"))]
    if t == "ramp":
        return "RAMP", [_vec(g("slope")), _num(g("start")), _vec(g("initial"))]
    if t == "gain":
        k = np.asarray(g("gain"), dtype=float)
        return "GAINBLK", [_mat(k) if k.ndim == 2 else _vec(k), "0"]
    if t == "sum":
        signs = getattr(cb.block, "signs", None)
        if signs is None:
            signs = g("signs")
        s = [1 if (x in ("+", 1, 1.0)) else -1 for x in np.atleast_1d(signs)]
        return "SUMMATION", ["1", _vec(s), "0"]
    if t == "product":
        ops = getattr(cb.block, "ops", None)
        if ops is None:
            ops = g("ops")
        o = [1 if x in ("*", 1, 1.0) else -1 for x in np.atleast_1d(ops)]
        if len(o) != len(cb.block.inputs):
            raise ExportError("a one-input product has no PRODUCT form")
        return "PRODUCT", [_vec(o)]
    if t == "mathfn":
        f = g("function")
        zc = "1" if g("zero_crossing") else "0"
        if f in ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh"):
            return "TrigFun", [f]
        if f == "abs":
            return "ABS_VALUE", [zc]
        if f == "sign":
            return "SIGNUM", [zc]
        if f == "sqrt":                 # (EXPRESSION's compiler has no sqrt)
            return "SQRT", ["1"]
        expr = {"square": "u1^2"}.get(f, f"{f}(u1)")
        return "EXPRESSION", ["1", expr, "0"]
    if t == "expression":
        n = len(cb.block.inputs)
        return "EXPRESSION", [str(n), scilab_expr(g("expr"), dict(model.context)),
                              "1" if g("zero_crossing") else "0"]
    if t == "mux":
        return "MUX", [_vec([cb.block.sizes[i] for i in _names(cb.block.inputs)])]
    if t == "demux":
        return "DEMUX", [_vec([cb.block.sizes[o.name] for o in cb.block.outputs_])]
    if t == "integrator":
        lim = bool(g("limits"))
        return "INTEGRAL_m", [_vec(g("initial")), "1" if g("reset") else "0", "1" if lim else "0",
                              _vec(g("upper")) if lim else "1", _vec(g("lower")) if lim else "-1"]
    if t == "state_space":
        return "CLSS", [_mat(g("A")), _mat(g("B")), _mat(g("C")), _mat(g("D")), _vec(g("x0"))]
    if t == "discrete_state_space":
        return "DLSS", [_mat(g("A")), _mat(g("B")), _mat(g("C")), _mat(g("D")), _vec(g("x0"))]
    if t == "transfer_function":
        return "CLR", [_poly(g("num")), _poly(g("den"))]
    if t == "discrete_transfer_function":
        return "DLR", [_poly(g("num"), "z"), _poly(g("den"), "z")]
    if t == "saturation":
        return "SATURATION", [_vec(g("upper")), _vec(g("lower")), "1" if g("zero_crossing") else "0"]
    if t == "deadzone":
        return "DEADBAND", [_vec(g("upper")), _vec(g("lower")), "1" if g("zero_crossing") else "0"]
    if t == "clock":
        # CLOCK_c, not SampleCLK: its ticks are t0 + k period exactly, as blocksim's (measured:
        # SampleCLK's differ from k * period by one ulp at 144 of 1000 ticks of 1e-3 s)
        return "CLOCK_c", [_num(g("period")), _num(g("offset"))]
    if t == "event":
        return "EVTGEN_f", [_num(g("time"))]
    if t == "unit_delay":
        return "DOLLAR_m", [_vec(g("initial")), "0"]
    if t == "samphold":
        if np.any(np.asarray(g("initial")) != 0):
            raise ExportError("a sample-hold with a nonzero initial output has no SAMPHOLD_m form")
        return "SAMPHOLD_m", ["1"]
    if t == "time_delay":
        return "TIME_DELAY", [_num(g("delay")), _vec(g("initial")), "65536"]
    if t == "variable_delay":
        return "VARIABLE_DELAY", [_num(g("max_delay")), _vec(g("initial")), "65536"]
    raise ExportError(f"block type '{t}' has no Xcos equivalent in the export")


class _Writer:
    def __init__(self):
        self.templates = load_templates()
        self.root = ET.Element("root")
        ET.SubElement(self.root, "mxCell", id="0:1:0")
        ET.SubElement(self.root, "mxCell", id="0:2:0", parent="0:1:0")
        self.links: list[ET.Element] = []
        self.ids = itertools.count(1)
        self.x = 0

    def new_id(self) -> str:
        return f"blocksim:{next(self.ids)}"

    def block(self, gui: str, exprs: list[str], label: str, n_in: int, n_out: int,
              n_evin: int, n_evout: int, size: int = -1) -> dict:
        """A block from its template; its data ports of ``size`` rows (-1: inherited, the
        size Xcos finds; a TIME_f feeding a one-input EXPRESSION needs 1, as neither
        says)."""
        t = self.templates.get(gui)
        if t is None:
            raise ExportError(f"no template for Xcos block {gui}")
        el = copy.deepcopy(t[0])
        bid = self.new_id()
        el.set("id", bid)
        el.set("parent", "0:2:0")
        el.set("value", label)
        _set_exprs(el, exprs)
        for c in list(el):
            if c.tag == "mxGeometry":
                c.set("x", str(float(self.x)))
                c.set("y", "0.0")
        self._relabel_inner(el)
        if gui == "CLOCK_c":
            self._set_inner(el, "EVTDLY_c", exprs, [float(exprs[0]), float(exprs[1])],
                            float(exprs[1]))
            _set_exprs(el, [])
        if gui == "STEP_FUNCTION":
            self._set_inner(el, "STEP", exprs, None, float(exprs[0]))
            _set_exprs(el, [])
        self.x += 80
        self.root.append(el)
        ports = {"in": [], "out": [], "evin": [], "evout": []}
        tmpl = {k: [p for p in t[1:] if p.tag == tag] for k, tag in
                (("in", "ExplicitInputPort"), ("out", "ExplicitOutputPort"),
                 ("evin", "ControlPort"), ("evout", "CommandPort"))}
        tags = {"in": "ExplicitInputPort", "out": "ExplicitOutputPort", "evin": "ControlPort",
                "evout": "CommandPort"}
        for kind, n in (("in", n_in), ("out", n_out), ("evin", n_evin), ("evout", n_evout)):
            for k in range(n):
                src = tmpl[kind][min(k, len(tmpl[kind]) - 1)] if tmpl[kind] else None
                p = copy.deepcopy(src) if src is not None else ET.Element(tags[kind])
                pid = self.new_id()
                p.set("id", pid)
                p.set("parent", bid)
                p.set("ordering", str(k + 1))
                if kind in ("in", "out"):
                    for a in ("dataLines", "dataColumns", "dataType"):
                        p.attrib.pop(a, None)
                    p.set("dataType", "REAL_MATRIX")
                    p.set("dataLines", str(size))
                    p.set("dataColumns", "1")
                self.root.append(p)
                ports[kind].append(pid)
        return ports

    def _set_inner(self, el, gui, exprs, rpar, firing):
        """CLOCK_c and STEP_FUNCTION keep their dialog in an inner block (EVTDLY_c, STEP):
        its exprs, rpar, and its firing (the initial state of its command port)."""
        inner = el.find("SuperBlockDiagram").find("mxGraphModel").find("root")
        for b in inner:
            if b.get("interfaceFunctionName") != gui:
                continue
            _set_exprs(b, exprs)
            for c in b:
                if c.get("as") == "realParameters" and rpar is not None:
                    for c2 in list(c):
                        c.remove(c2)
                    c.set("height", "1")
                    c.set("width", str(len(rpar)))
                    for k, v in enumerate(rpar):
                        ET.SubElement(c, "data", line="0", column=str(k), realPart=repr(v))
            for p in inner:
                if p.tag == "CommandPort" and p.get("parent") == b.get("id"):
                    p.set("initialState", repr(firing))

    def _relabel_inner(self, el):
        """Fresh ids inside a template's own diagram (CLOCK_c), kept consistent."""
        inner = el.find("SuperBlockDiagram")
        if inner is None:
            return
        mapping = {}
        for c in inner.iter():
            if c.get("id") is not None:
                mapping[c.get("id")] = self.new_id()
        for c in inner.iter():
            for a in ("id", "parent", "source", "target"):
                if c.get(a) in mapping:
                    c.set(a, mapping[c.get(a)])

    def link(self, kind: str, src: str, dst: str):
        tag = "ExplicitLink" if kind == "data" else "CommandControlLink"
        ln = ET.Element(tag, id=self.new_id(), parent="0:2:0", source=src, target=dst,
                        style="", value="")
        g = ET.SubElement(ln, "mxGeometry", {"as": "geometry"})
        ET.SubElement(g, "Array", {"as": "points"})
        self.links.append(ln)

    def fan(self, kind: str, src: str, dsts: list[str]):
        if len(dsts) == 1:
            self.link(kind, src, dsts[0])
            return
        if kind == "data":
            sp = self.block("SPLIT_f", [], "", 1, len(dsts), 0, 0)
            self.link(kind, src, sp["in"][0])
            for o, d in zip(sp["out"], dsts):
                self.link(kind, o, d)
            return
        sp = self.block("CLKSPLIT_f", [], "", 0, 0, 1, 2)
        self.link(kind, src, sp["evin"][0])
        self.link(kind, sp["evout"][0], dsts[0])
        self.fan(kind, sp["evout"][1], dsts[1:])


def xcos_solver(solver) -> tuple[int, float, str]:
    """(Xcos solver number, its maximum step size, what it is) for blocksim's solver settings:
    auto and LSODA -> LSodar (0), BDF -> CVODE BDF/Newton (1), RK4 -> Xcos's fixed-step
    Runge-Kutta 4 (6: its step is the maximum step size, so the RK4 step); the adaptive
    Runge-Kutta and implicit methods (RK45, DOP853, Radau, scipy's) and RK8 have no adaptive
    counterpart in Xcos (its Dormand-Prince and implicit RK are fixed-step): LSodar at the
    diagram's tolerances."""
    method = str(solver.get("method") or "auto")
    hmax = float(solver.get("max_step") or 0.0)
    hmax = hmax if math.isfinite(hmax) else 0.0
    if method == "RK4":
        step = solver.get("step")
        if step is None or not math.isfinite(float(step)):
            step = hmax
        return 6, float(step), f"Runge-Kutta 4(5) (fixed step {float(step):g})"
    if method == "BDF":
        return 1, hmax, "CVODE BDF/Newton"
    if method in ("auto", "LSODA"):
        return 0, hmax, "LSodar"
    return 0, hmax, f"LSodar (Xcos has no adaptive {method})"


def _used_outputs(model) -> dict[int, set[str]]:
    idx = model.by_name
    used: dict[int, set[str]] = {}
    for ln in model.links:
        sb = model.blocks[idx[ln.src.block]]
        used.setdefault(sb.index, set()).add(ln.src.port or sb.block.outputs_[0].name)
    for spec in model.record:
        cb = model.blocks[spec.block]
        used.setdefault(cb.index, set()).add(cb.block.outputs_[spec.port].name)
    return used


def export_model(model) -> bytes:
    """The .xcos XML of a compiled model (raises DiagramError naming every block that cannot
    be exported)."""
    w = _Writer()
    probs = []
    path = model.diagram.path
    # ports[block index]: "in" the Xcos input ports each blocksim input feeds (a list: a
    # group may read an input in several blocks), "out" the Xcos port of each output
    ports = {}
    data: dict[str, list[str]] = {}
    shared: dict = {}
    used = _used_outputs(model)
    rm = dict(model.record_mode)
    for cb in model.blocks:
        blk = cb.block
        try:
            build = GROUPS.get(blk.type_name)
            if build is not None:
                g = Group(w, cb, used.get(cb.index, set()), data, shared)
                build(g, model)
                ports[cb.index] = g.ports()
                continue
            gui, exprs = _block_exprs(cb, model)
        except ExportError as exc:
            probs.append(Problem(Where(path, cb.line, cb.name), f"export: {exc}"))
            continue
        p = w.block(gui, exprs, cb.name, len(blk.inputs), len(blk.outputs_),
                    len(blk.event_inputs), len(blk.event_outputs))
        p["in"] = [[x] for x in p["in"]]
        ports[cb.index] = p
    if rm.get("on") is None and not rm.get("every"):
        probs.append(Problem(Where(path, model.diagram.record_line),
                             "export: the recorded signals need a clock (record: on: CLOCK, "
                             "or every: PERIOD), which the TOWS_c blocks Xcos records with "
                             "are activated by"))
    if probs:
        raise DiagramError(probs)
    idx = model.by_name
    for ln in model.links:
        sb = model.blocks[idx[ln.src.block]]
        so = [o.name for o in sb.block.outputs_].index(ln.src.port) if ln.src.port else 0
        src = ports[sb.index]["out"][so]
        for d in ln.dsts:
            db = model.blocks[idx[d.block]]
            di = list(_names(db.block.inputs)).index(d.port) if d.port else 0
            data.setdefault(src, []).extend(ports[db.index]["in"][di])
    ev: dict[str, list[str]] = {}
    for ln in model.events:
        sb = model.blocks[idx[ln.src.block]]
        so = sb.block.event_outputs.index(ln.src.port) if ln.src.port else 0
        src = ports[sb.index]["evout"][so]
        for d in ln.dsts:
            db = model.blocks[idx[d.block]]
            di = db.block.event_inputs.index(d.port) if d.port else 0
            ev.setdefault(src, []).append(ports[db.index]["evin"][di])
    # the recorders: one TOWS_c per recorded signal, on its recording clock
    tf = float(model.solver["final_time"])
    t0 = float(model.solver.get("start_time") or 0.0)
    several = len(rm.get("on_all", ())) > 1
    every_clock = None
    if rm.get("on") is None:            # record: every: P -> a CLOCK_c(P, start time)
        if int(rm.get("decimate", 1)) != 1:
            raise DiagramError([Problem(Where(path, model.diagram.record_line),
                                        "export: record: every with decimate has no TOWS_c "
                                        "form: record every (decimate x period) instead")])
        per = float(rm["every"])
        every_clock = (w.block("CLOCK_c", [_num(per), _num(t0)], "record_every", 0, 0, 0, 1)
                       ["evout"][0], per, t0)
    for spec in model.record:
        if several and getattr(spec, "on", None) is None:
            raise DiagramError([Problem(Where(path, model.diagram.record_line),
                                        f"export: recorded signal '{spec.name}' is sampled on "
                                        "several clocks; a TOWS_c has one: give it its own "
                                        "({from: ..., on: CLOCK})")])
        if every_clock is not None:
            csrc, per, off = every_clock
        else:
            clock_block, clock_out = spec.on if getattr(spec, "on", None) else rm["on"]
            per = off = None
            cb = model.blocks[clock_block]
            for eo, period, offset in cb.block.schedule(cb.params):
                if eo == clock_out:
                    per, off = period, offset
            csrc = ports[clock_block]["evout"][clock_out]
        n_ticks = int((tf - max(off, t0)) / per) + 2 if per and math.isfinite(per) else 2
        tw = w.block("TOWS_c", [str(n_ticks), spec.name.replace(".", "_"), "0"], spec.name,
                     1, 0, 1, 0)
        src = ports[spec.block]["out"][spec.port]
        data.setdefault(src, []).append(tw["in"][0])
        ev.setdefault(csrc, []).append(tw["evin"][0])
    for src, dsts in data.items():
        if dsts:
            w.fan("data", src, dsts)
    for src, dsts in ev.items():
        w.fan("event", src, dsts)
    s = model.solver
    code, hmax, _ = xcos_solver(s)
    top = ET.Element("XcosDiagram", {
        "debugLevel": "0", "finalIntegrationTime": repr(tf),
        "integratorAbsoluteTolerance": repr(float(s["atol"])),
        "integratorRelativeTolerance": repr(float(s["rtol"])),
        "toleranceOnTime": repr(float(s.get("time_tolerance") or 1e-10)),
        "maxIntegrationTimeInterval": "100001.0",
        "maximumStepSize": repr(hmax),
        "realTimeScaling": "0.0", "solver": repr(float(code)), "background": "-1", "gridEnabled": "1",
        "title": model.diagram.title or "blocksim"})
    ET.SubElement(top, "Array", {"as": "context", "scilabClass": "String[]"})
    g = ET.SubElement(top, "mxGraphModel", {"as": "model"})
    for ln in w.links:
        w.root.append(ln)
    g.append(w.root)
    ET.SubElement(top, "mxCell", {"as": "defaultParent", "id": "0:2:0", "parent": "0:1:0"})
    ET.indent(top)
    return b'<?xml version="1.0" ?>\n' + ET.tostring(top, encoding="utf-8")


def _set_exprs(el, exprs):
    for i, c in enumerate(list(el)):
        if c.get("as") == "exprs":
            el.remove(c)
            if exprs:
                s = ET.Element("ScilabString", {"as": "exprs", "height": str(len(exprs)),
                                                "width": "1"})
                for k, e in enumerate(exprs):
                    ET.SubElement(s, "data", line=str(k), column="0", value=e)
            else:
                s = ET.Element("ScilabDouble", {"as": "exprs", "height": "0", "width": "0"})
            el.insert(i, s)
            return


def _names(ports):
    return [getattr(p, "name", p) for p in ports]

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


def _element_wise(p) -> bool:
    """A gain of several elements in one row, element-wise (blocks/math_ops.py's Gain)."""
    k = np.asarray(p.gain, dtype=float)
    return k.size > 1 and (k.ndim < 2 or k.shape[0] == 1) and not getattr(p, "multiply", False)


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
        if _element_wise(p):        # (Xcos's GAINBLK multiplies matrices)
            return "GAINBLK", [_mat(np.diag(k.ravel())), "0"]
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


class _Level:
    """One diagram level of the file: the top, or a superblock's inside (``path``: the
    subsystem instance, ``a.b``)."""

    def __init__(self, path: str, layer: str, top: str):
        self.path, self.layer = path, layer
        self.root = ET.Element("root")
        ET.SubElement(self.root, "mxCell", id=top)
        ET.SubElement(self.root, "mxCell", id=layer, parent=top)
        self.links: list[ET.Element] = []
        self.x = 0
        self.ports = {"in": 0, "out": 0, "evin": 0, "evout": 0}     # its superblock's


class _Writer:
    def __init__(self):
        self.templates = load_templates()
        self.ids = itertools.count(1)
        self.levels = {"": _Level("", "0:2:0", "0:1:0")}
        self.level = ""                        # where blocks are written now
        self.port_level: dict[str, str] = {}   # port id -> its level
        self.crossing: dict = {}               # (port, level, kind) -> its port there

    @property
    def root(self):
        return self.levels[self.level].root

    @property
    def links(self):
        return self.levels[self.level].links

    @property
    def x(self):
        return self.levels[self.level].x

    @x.setter
    def x(self, v):
        self.levels[self.level].x = v

    def enter(self, path: str):
        """Write into the level of subsystem ``path`` (made, with its parents, when new)."""
        if path not in self.levels:
            parent = path.rsplit(".", 1)[0] if "." in path else ""
            self.enter(parent)
            sid = self.new_id()
            self.levels[path] = _Level(path, sid + ":layer", sid + ":top")
        self.level = path

    def sb_port(self, path: str, kind: str) -> str:
        """A new port of the superblock of ``path`` (its id: made now, written later)."""
        lv = self.levels[path]
        lv.ports[kind] += 1
        return f"{lv.layer}:{kind}{lv.ports[kind]}"

    def route(self, kind: str, src: str, dst: str, out: dict):
        """The links from port ``src`` to port ``dst`` across the levels between them: up
        through OUT_f / CLKOUTV_f, down through IN_f / CLKINV_f, each crossing made once per
        source (``out``: (level, kind, source) -> targets, for fan())."""
        ls, ld = self.port_level[src], self.port_level[dst]
        ev = kind == "event"
        while not (ld == ls or ld.startswith(ls + ".") or ls == ""):
            key = (src, ls, "up")
            if key not in self.crossing:
                self.enter(ls)
                blk = self.block("CLKOUTV_f" if ev else "OUT_f", None, "", 0 if ev else 1, 0,
                                 1 if ev else 0, 0, port_no=self.levels[ls].ports[
                                     "evout" if ev else "out"] + 1)
                out.setdefault((ls, kind, src), []).append(blk["evin" if ev else "in"][0])
                self.crossing[key] = self.sb_port(ls, "evout" if ev else "out")
                self.port_level[self.crossing[key]] = ls.rsplit(".", 1)[0] if "." in ls \
                    else ""
            src = self.crossing[key]
            ls = self.port_level[src]
        while ls != ld:
            rest = ld[len(ls) + 1:] if ls else ld
            child = (ls + "." if ls else "") + rest.split(".", 1)[0]
            key = (src, child, "down")
            if key not in self.crossing:
                port = self.sb_port(child, "evin" if ev else "in")
                self.port_level[port] = ls
                out.setdefault((ls, kind, src), []).append(port)
                self.enter(child)
                blk = self.block("CLKINV_f" if ev else "IN_f", None, "", 0, 0 if ev else 1, 0,
                                 1 if ev else 0, port_no=self.levels[child].ports[
                                     "evin" if ev else "in"])
                self.crossing[key] = blk["evout" if ev else "out"][0]
            src = self.crossing[key]
            ls = child
        out.setdefault((ld, kind, src), []).append(dst)

    def superblocks(self):
        """The SUPER_f of every subsystem level, in its parent, with the ports routing made."""
        tags = {"in": "ExplicitInputPort", "out": "ExplicitOutputPort", "evin": "ControlPort",
                "evout": "CommandPort"}
        for path in sorted(self.levels, key=lambda p: -p.count(".")):
            if not path:
                continue
            lv = self.levels[path]
            self.enter(path.rsplit(".", 1)[0] if "." in path else "")
            el = copy.deepcopy(self.templates["SUPER_f"][0])
            for c in list(el):
                if c.tag == "SuperBlockDiagram":
                    el.remove(c)
            bid = lv.layer[:-len(":layer")]
            el.set("id", bid)
            el.set("parent", self.levels[self.level].layer)
            el.set("value", path.rsplit(".", 1)[-1])
            for c in el:
                if c.tag == "mxGeometry":
                    c.set("x", str(float(self.x)))
                    c.set("y", "0.0")
            self.x += 80
            sub = ET.SubElement(el, "SuperBlockDiagram", {"as": "child", "background": "-1",
                                                          "gridEnabled": "1",
                                                          "title": path.rsplit(".", 1)[-1]})
            ET.SubElement(sub, "Array", {"as": "context", "scilabClass": "String[]"})
            gm = ET.SubElement(sub, "mxGraphModel", {"as": "model"})
            for ln in lv.links:
                lv.root.append(ln)
            gm.append(lv.root)
            ET.SubElement(sub, "mxCell", {"as": "defaultParent", "id": lv.layer,
                                          "parent": bid + ":top"})
            self.root.append(el)
            for kind in ("in", "out", "evin", "evout"):
                for k in range(lv.ports[kind]):
                    p = ET.SubElement(self.root, tags[kind], id=f"{lv.layer}:{kind}{k + 1}",
                                      parent=bid, ordering=str(k + 1))
                    if kind in ("in", "out"):
                        p.set("dataType", "REAL_MATRIX")
                        p.set("dataLines", "-1")
                        p.set("dataColumns", "1")
        self.level = ""

    def new_id(self) -> str:
        return f"blocksim:{next(self.ids)}"

    def block(self, gui: str, exprs: list[str] | None, label: str, n_in: int, n_out: int,
              n_evin: int, n_evout: int, size: int = -1, numbers: list | None = None,
              port_no: int | None = None) -> dict:
        """A block from its template; its data ports of ``size`` rows (-1: inherited, the
        size Xcos finds; a TIME_f feeding a one-input EXPRESSION needs 1, as neither
        says)."""
        t = self.templates.get(gui)
        if t is None:
            raise ExportError(f"no template for Xcos block {gui}")
        el = copy.deepcopy(t[0])
        bid = self.new_id()
        el.set("id", bid)
        el.set("parent", self.levels[self.level].layer)
        el.set("value", label)
        if port_no is not None:             # IN_f, OUT_f, CLKINV_f, CLKOUTV_f: its number
            exprs = [str(port_no)] + _exprs_of(el)[1:]
            for c in el:
                if c.get("as") == "integerParameters":
                    for d in c.iter("data"):
                        d.set("value", str(port_no))
        _set_exprs(el, exprs)
        for c in list(el):
            if c.tag == "mxGeometry":
                c.set("x", str(float(self.x)))
                c.set("y", "0.0")
        self._relabel_inner(el)
        if gui == "CLOCK_c":
            nums = numbers or exprs         # (the dialog may hold context expressions)
            self._set_inner(el, "EVTDLY_c", exprs, [float(nums[0]), float(nums[1])],
                            float(nums[1]))
            _set_exprs(el, [])
        if gui == "STEP_FUNCTION":
            self._set_inner(el, "STEP", exprs, None, float((numbers or exprs)[0]))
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
                self.port_level[pid] = self.level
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
        ln = ET.Element(tag, id=self.new_id(), parent=self.levels[self.level].layer,
                        source=src, target=dst, style="", value="")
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
    # the top diagram's blocks as written (their parameters' expressions of the context)
    raw = {spec.name: spec.params for spec in model.diagram.blocks}
    for cb in model.blocks:
        blk = cb.block
        w.enter(_level_of(cb.name))         # a subsystem's blocks: inside its superblock
        try:
            build = GROUPS.get(blk.type_name)
            if build is not None:
                g = Group(w, cb, used.get(cb.index, set()), data, shared)
                build(g, model)
                ports[cb.index] = g.ports()
                continue
            gui, exprs = _block_exprs(cb, model)
            numbers = list(exprs)
            exprs = _with_expressions(cb, exprs, raw)
        except ExportError as exc:
            probs.append(Problem(Where(path, cb.line, cb.name), f"export: {exc}"))
            continue
        p = w.block(gui, exprs, cb.name.rsplit(".", 1)[-1], len(blk.inputs), len(blk.outputs_),
                    len(blk.event_inputs), len(blk.event_outputs), numbers=numbers)
        p["in"] = [[x] for x in p["in"]]
        ports[cb.index] = p
    if rm.get("on") is None and not rm.get("every"):
        probs.append(Problem(Where(path, model.diagram.record_line),
                             "export: the recorded signals need a clock (record: on: CLOCK, "
                             "or every: PERIOD), which the TOWS_c blocks Xcos records with "
                             "are activated by"))
    w.enter("")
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
    w.enter("")
    hops: dict = {}
    for kind, links in (("data", data), ("event", ev)):
        for src, dsts in links.items():
            for d in dsts:
                w.route(kind, src, d, hops)
    for (level, kind, src), dsts in hops.items():
        w.enter(level)
        w.fan(kind, src, dsts)
    w.superblocks()                     # (after every link and split of their insides)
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
    ctx = ET.SubElement(top, "Array", {"as": "context", "scilabClass": "String[]"})
    ctx_values = dict(model.diagram.context)
    ctx_values.update(getattr(model.diagram, "overrides", None) or {})     # --set
    for line in context_script(ctx_values):
        ET.SubElement(ctx, "add", value=line)
    g = ET.SubElement(top, "mxGraphModel", {"as": "model"})
    top_level = w.levels[""]
    for ln in top_level.links:
        top_level.root.append(ln)
    g.append(top_level.root)
    ET.SubElement(top, "mxCell", {"as": "defaultParent", "id": "0:2:0", "parent": "0:1:0"})
    ET.indent(top)
    return b'<?xml version="1.0" ?>\n' + ET.tostring(top, encoding="utf-8")


def _level_of(name: str) -> str:
    """The subsystem instance a compiled block belongs to (``tissue.law``: ``tissue``)."""
    return name.rsplit(".", 1)[0] if "." in name else ""


def _exprs_of(el) -> list[str]:
    for c in el:
        if c.get("as") == "exprs":
            return [d.get("value", "") for d in c.iter("data")]
    return []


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


#: the dialog position of each parameter written as it is (Scilab text of its expression)
DIRECT = {"constant": {"value": 0}, "sine": {"amplitude": 0, "frequency": 1, "phase": 2},
          "gain": {"gain": 0}, "integrator": {"initial": 0, "upper": 3, "lower": 4},
          "saturation": {"upper": 0, "lower": 1}, "deadzone": {"upper": 0, "lower": 1},
          "time_delay": {"delay": 0, "initial": 1},
          "variable_delay": {"max_delay": 0, "initial": 1},
          "ramp": {"slope": 0, "start": 1, "initial": 2},
          "step": {"time": 0, "before": 1, "after": 2},
          "clock": {"period": 0, "offset": 1}, "unit_delay": {"initial": 0}}


def _with_expressions(cb, exprs: list[str], raw: dict) -> list[str]:
    """The dialog values of a top-level block with its context expressions kept (``2*k``
    where the YAML says ``2*k``), so that the Xcos file reads like the diagram; a value whose
    expression has no Scilab form, or a block inside a subsystem (whose expressions are of
    the subsystem's parameters), keeps the evaluated number."""
    params = raw.get(cb.name)
    where = DIRECT.get(cb.block.type_name)
    if params is None or where is None:
        return exprs
    out = list(exprs)
    for k, i in where.items():
        v = params.get(k)
        if not isinstance(v, str) or i >= len(out):
            continue
        if k in ("upper", "lower") and cb.block.type_name == "integrator" and \
                not bool(getattr(cb.params, "limits", False)):
            continue                      # (placeholders of the dialog without limits)
        if cb.block.type_name == "gain" and _element_wise(cb.params):
            continue                      # (written as the diagonal matrix: _block_exprs)
        try:
            out[i] = scilab_expr(v, {})
        except ExportError:
            pass
    return out


def context_script(context) -> list[str]:
    """The diagram's context as Scilab assignments, one a line, each after the names it uses
    (blocksim's context may be written in any order; Scilab runs it top to bottom)."""
    import ast
    items = dict(context)
    text = {}
    deps = {}
    for k, v in items.items():
        if isinstance(v, str):
            text[k] = scilab_expr(v, {})
            try:
                deps[k] = {n.id for n in ast.walk(ast.parse(v, mode="eval"))
                           if isinstance(n, ast.Name)} & set(items)
            except SyntaxError:
                deps[k] = set()
        elif isinstance(v, (list, tuple)):
            text[k] = _vec(v, column=False)
            deps[k] = set()
        else:
            text[k] = _num(v)
            deps[k] = set()
    out, done = [], set()
    while len(done) < len(items):
        ready = [k for k in items if k not in done and deps[k] <= done] or \
            [k for k in items if k not in done][:1]
        for k in ready:
            out.append(f"{k} = {text[k]}")
            done.add(k)
    return out

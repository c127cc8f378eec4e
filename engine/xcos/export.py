"""blocksim diagram -> an Xcos 6.1 file (``blocksim export diagram.yaml --out model.xcos``).

The diagram is compiled first (so subsystems are flattened, parameters evaluated and checked),
then each leaf block is written as the Xcos block it mirrors, with its dialog values
(``exprs``) as Scilab text of the evaluated numbers. The block elements are copies of
templates written by Xcos itself (``templates.xml``, engine/xcos/templates.py); Xcos's
``scicos_simulate`` re-evaluates every model from its ``exprs``. Fan-out becomes SPLIT_f /
CLKSPLIT_f blocks, each recorded signal a TOWS_c (named after it) on the recording clock.
A block type without an Xcos equivalent, or a value Xcos cannot take, is an error naming the
block; nothing is written then.
"""
from __future__ import annotations

import ast
import copy
import itertools
import math
import xml.etree.ElementTree as ET

import numpy as np

from blocksim.engine.errors import DiagramError, Problem, Where
from blocksim.engine.xcos.templates import load as load_templates


class ExportError(Exception):
    pass


def _num(v) -> str:
    v = float(v)
    if math.isinf(v):
        return "%inf" if v > 0 else "-%inf"
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def _vec(a, column=True) -> str:
    a = np.atleast_1d(np.asarray(a, dtype=float)).flatten()
    if a.size == 1:
        return _num(a[0])
    return "[" + (";" if column else " ").join(_num(x) for x in a) + "]"


def _mat(a) -> str:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    return "[" + ";".join(" ".join(_num(x) for x in row) for row in a) + "]"


def _poly(coefs, var="s") -> str:
    """Descending coefficients -> Scilab polynomial text."""
    c = [float(x) for x in np.atleast_1d(coefs)]
    n = len(c) - 1
    terms = []
    for i, a in enumerate(c):
        p = n - i
        if a == 0:
            continue
        t = _num(a) if p == 0 else (f"{_num(a)}*{var}" + (f"^{p}" if p > 1 else ""))
        terms.append(t)
    return "+".join(terms).replace("+-", "-") or "0"


_SCI_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}
_SCI_CMP = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
            ast.NotEq: "~="}
#: the functions Xcos's EXPRESSION compiles (no sqrt: write u^0.5)
_SCI_FUN = {"sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log",
            "log10", "abs", "sign", "floor", "ceil", "round", "min", "max"}


def scilab_expr(text: str, context: dict) -> str:
    """A blocksim expression (u1..un, context names) as Scilab text (context values inlined)."""
    def go(n):
        if isinstance(n, ast.Expression):
            return go(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return _num(n.value)
        if isinstance(n, ast.Name):
            if n.id in ("pi", "e", "inf"):
                return "%" + n.id
            if n.id in context:
                v = np.asarray(context[n.id], dtype=float)
                if v.size != 1:
                    raise ExportError(f"context value '{n.id}' is not a number")
                return f"({_num(v.flatten()[0])})"
            return n.id
        if isinstance(n, ast.BinOp) and type(n.op) in _SCI_OPS:
            return f"({go(n.left)}{_SCI_OPS[type(n.op)]}{go(n.right)})"
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            return f"({'-' if isinstance(n.op, ast.USub) else ''}{go(n.operand)})"
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.Not):
            return f"(~({go(n.operand)}))"
        if isinstance(n, ast.Compare) and len(n.ops) == 1 and type(n.ops[0]) in _SCI_CMP:
            return f"({go(n.left)}{_SCI_CMP[type(n.ops[0])]}{go(n.comparators[0])})"
        if isinstance(n, ast.BoolOp):
            op = "&" if isinstance(n.op, ast.And) else "|"
            return "(" + op.join(go(v) for v in n.values) + ")"
        if isinstance(n, ast.IfExp):
            # a if c else b, c a condition (1 or 0): the same value as Scilab arithmetic
            c = go(n.test)
            if not isinstance(n.test, (ast.Compare, ast.BoolOp, ast.UnaryOp)):
                c = f"({c}~=0)"
            return f"({c}*{go(n.body)}+(1-{c})*{go(n.orelse)})"
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "sqrt" \
                and len(n.args) == 1 and not n.keywords:
            return f"(({go(n.args[0])})^0.5)"
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in _SCI_FUN \
                and not n.keywords:
            return f"{n.func.id}({','.join(go(a) for a in n.args)})"
        raise ExportError(f"expression {text!r}: '{ast.unparse(n)}' has no Scilab form here")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExportError(f"expression {text!r}: {exc.msg}") from None
    return go(tree)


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
              n_evin: int, n_evout: int) -> dict:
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
                    p.set("dataLines", "-1")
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


def export_model(model) -> bytes:
    """The .xcos XML of a compiled model (raises DiagramError naming every block that cannot
    be exported)."""
    w = _Writer()
    probs = []
    path = model.diagram.path
    ports = {}
    rm = dict(model.record_mode)
    for cb in model.blocks:
        try:
            gui, exprs = _block_exprs(cb, model)
        except ExportError as exc:
            probs.append(Problem(Where(path, cb.line, cb.name), f"export: {exc}"))
            continue
        blk = cb.block
        ports[cb.index] = w.block(gui, exprs, cb.name, len(blk.inputs), len(blk.outputs_),
                                  len(blk.event_inputs), len(blk.event_outputs))
    if rm.get("on") is None:
        probs.append(Problem(Where(path, model.diagram.record_line),
                             "export: the recorded signals need a clock (record: on: CLOCK), "
                             "which the TOWS_c blocks Xcos records with are activated by"))
    if probs:
        raise DiagramError(probs)
    idx = model.by_name
    data: dict[str, list[str]] = {}
    for ln in model.links:
        sb = model.blocks[idx[ln.src.block]]
        so = [o.name for o in sb.block.outputs_].index(ln.src.port) if ln.src.port else 0
        src = ports[sb.index]["out"][so]
        for d in ln.dsts:
            db = model.blocks[idx[d.block]]
            di = list(_names(db.block.inputs)).index(d.port) if d.port else 0
            data.setdefault(src, []).append(ports[db.index]["in"][di])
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
    for spec in model.record:
        if several and getattr(spec, "on", None) is None:
            raise DiagramError([Problem(Where(path, model.diagram.record_line),
                                        f"export: recorded signal '{spec.name}' is sampled on "
                                        "several clocks; a TOWS_c has one: give it its own "
                                        "({from: ..., on: CLOCK})")])
        clock_block, clock_out = spec.on if getattr(spec, "on", None) else rm["on"]
        per = off = None
        cb = model.blocks[clock_block]
        for eo, period, offset in cb.block.schedule(cb.params):
            if eo == clock_out:
                per, off = period, offset
        n_ticks = int((tf - max(off, t0)) / per) + 2 if per and math.isfinite(per) else 2
        csrc = ports[clock_block]["evout"][clock_out]
        tw = w.block("TOWS_c", [str(n_ticks), spec.name.replace(".", "_"), "0"], spec.name,
                     1, 0, 1, 0)
        src = ports[spec.block]["out"][spec.port]
        data.setdefault(src, []).append(tw["in"][0])
        ev.setdefault(csrc, []).append(tw["evin"][0])
    for src, dsts in data.items():
        w.fan("data", src, dsts)
    for src, dsts in ev.items():
        w.fan("event", src, dsts)
    s = model.solver
    top = ET.Element("XcosDiagram", {
        "debugLevel": "0", "finalIntegrationTime": repr(tf),
        "integratorAbsoluteTolerance": repr(float(s["atol"])),
        "integratorRelativeTolerance": repr(float(s["rtol"])),
        "toleranceOnTime": repr(float(s.get("time_tolerance") or 1e-10)),
        "maxIntegrationTimeInterval": "100001.0",
        "maximumStepSize": repr(float(s["max_step"]) if math.isfinite(s["max_step"]) else 0.0),
        "realTimeScaling": "0.0", "solver": "0.0", "background": "-1", "gridEnabled": "1",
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

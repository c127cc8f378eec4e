"""An Xcos diagram (as read by :mod:`engine.xcos.xcosfile`) written as blocksim YAML.

One YAML text for the diagram, and one per superblock (a subsystem file, used by the parent
with ``type: <file>``). Split blocks are dissolved into links with several targets; the
sinks (TOWS_c, scopes, displays) become recorded signals on their clock; the context script
becomes the context; ``finalIntegrationTime`` and the tolerances become the solver settings.
Every block that cannot be mapped is collected with its path in the diagram, and then
:class:`ImportError_` lists them all: a diagram is imported whole or not at all.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field

import blocksim.engine.xcos.display as display
import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.mapping import MAPPERS, STRUCTURAL, Mapped, Params, Unmapped
from blocksim.engine.xcos.mapping import Rule
from blocksim.engine.xcos.palette_names import XCOS_BLOCKS
from blocksim.engine.xcos.xcosfile import XBlock, XDiagram
from blocksim.engine.xcos.yamltext import Block, Commented, EmitError, Flow, dump

SINKS = display.SINKS
#: blocks that run code of their own (a Scilab function, C or Fortran), which blocksim's
#: translator does not read
CODE_BLOCKS = {"scifunc_block_m", "scifunc_block", "CBLOCK", "CBLOCK4", "c_block",
               "fortran_block", "GENERIC", "generic_block", "generic_block2", "generic_block3",
               "DEBUG", "DEBUG_SCICOS", "SUPER_f_code"}
#: why a block of Xcos's palette has no mapping yet, where that is more than time
NOT_YET = {g: "its output is computed from its input at the solver's previous call (Xcos's "
              f"{c}.c keeps it between calls), so it follows the solver's steps"
           for g, c in (("DERIV", "deriv"), ("BACKLASH", "backlash"),
                        ("RATELIMITER", "ratelimiter"))}
MODELICA_SOLVERS = {100: "IDA", 101: "DDaskr (Newton)", 102: "DDaskr (GMRes)"}
SPLITS = ("SPLIT_f", "CLKSPLIT_f", "IMPSPLIT_f")
#: Xcos's goto/from pairs (a link drawn by tag): dissolved like split blocks
FROMS = {"FROM": "GOTO", "CLKFROM": "CLKGOTO"}
TAGS = ("FROM", "GOTO", "CLKFROM", "CLKGOTO", "GotoTagVisibility", "CLKGotoTagVisibility")
PORT_BLOCKS = ("IN_f", "OUT_f", "CLKINV_f", "CLKOUTV_f")
#: Xcos's solver numbers (scs_m.props.tol(6)) -> blocksim method (Xcos's automatic and Adams
#: solvers -> blocksim's automatic method, compiled; ``LSODA`` is ODEPACK's, interpreted only)
SOLVERS = {0: ("auto", "LSodar"), 1: ("BDF", "CVODE BDF/Newton"),
           2: ("BDF", "CVODE BDF/functional"), 3: ("auto", "CVODE Adams/Newton"),
           4: ("auto", "CVODE Adams/functional"), 5: ("RK45", "Dormand-Prince"),
           6: ("RK45", "Runge-Kutta 4(5)"), 7: ("Radau", "implicit Runge-Kutta"),
           8: ("Radau", "Crank-Nicolson")}


def _Rule(fn):
    return Rule(lambda b, P: fn(b, P), "clock", "")


#: what Xcos takes for a diagram attribute the file does not give (ScicosParameters)
XCOS_DEFAULTS = {"finalIntegrationTime": 1.0e5, "integratorAbsoluteTolerance": 1e-6,
                 "integratorRelativeTolerance": 1e-6, "toleranceOnTime": 1e-10,
                 "solver": 1.0}
_POSITIVE = ("finalIntegrationTime", "integratorRelativeTolerance",
             "integratorAbsoluteTolerance", "toleranceOnTime", "maximumStepSize",
             "maxIntegrationTimeInterval")
_JAVA_DOUBLE = re.compile(r"[-+]?(NaN|Infinity|(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)[dDfF]?")


class ImportError_(Exception):
    """The diagram cannot be imported: ``problems`` lists (path, message) for every block."""

    def __init__(self, source: str, problems: list[tuple[str, str]], unmapped=(),
                 refusals=()):
        self.source = source
        self.problems = problems
        self.unmapped = list(unmapped)     # the interface functions with no mapping
        self.refusals = set(refusals)      # "modelica", "code": why no mapping can exist
        super().__init__("\n".join(f"{source}: block '{p}': {m}" for p, m in problems))


@dataclass
class Imported:
    main: str
    subsystems: dict            # file name -> YAML text
    notes: list = field(default_factory=list)
    n_blocks: int = 0
    sinks: list = field(default_factory=list)   # (Xcos block id, gui, recorded signal names)


_BAD = re.compile(r"[^A-Za-z0-9_]")


def _name_of(label: str) -> str:
    n = _BAD.sub("_", label.strip())[:40].strip("_")
    if n and n[0].isdigit():
        n = "b_" + n
    return n


class _Level:
    """One diagram level (the top or a superblock's inside)."""

    def __init__(self, tr: "_Translator", xd: XDiagram, path: str, visible: list[str],
                 is_sub: bool):
        self.tr, self.xd, self.path, self.visible, self.is_sub = tr, xd, path, visible, is_sub
        self.names: dict[str, str] = {}        # block id -> yaml name
        self.mapped: dict[str, Mapped] = {}    # block id -> mapping
        self.port: dict[str, tuple[XBlock, str, int]] = {}
        self.src_of: dict[str, str] = {}
        self.figures: dict = {}
        #: a subsystem's name -> {its event output k: the inner "block.port" firing it}
        self.sub_evouts: dict[str, dict[int, str]] = {}
        self.evouts: dict[int, str] = {}        # this level's own, when it is a subsystem

    def where(self, b: XBlock) -> str:
        n = self.names.get(b.id) or b.label or b.gui
        return f"{self.path}{n} ({b.gui})"

    def problem(self, b: XBlock, msg: str):
        self.tr.problems.append((self.where(b), msg))

    def run(self) -> dict:
        xd = self.xd
        self.tr.notes.extend(f"{self.path}{n}" for n in xd.notes)
        used = set()
        counts: dict[str, int] = {}
        for b in xd.blocks:
            for p in b.ports:
                self.port[p.id] = (b, p.kind, p.ordering)
            if b.gui in SPLITS or b.gui in TAGS or (self.is_sub and b.gui in PORT_BLOCKS):
                continue
            if b.gui in display.ANNOTATIONS:
                continue
            base = display.name_of(b.label, b)
            if not base or base in used:
                stem = base or _name_of(b.gui.lower()) or "block"
                counts[stem] = counts.get(stem, 0) + 1
                base = f"{stem}{counts[stem]}"
                while base in used:
                    counts[stem] += 1
                    base = f"{stem}{counts[stem]}"
            used.add(base)
            self.names[b.id] = base
        for ln in xd.links:
            s, t = ln.source, ln.target
            if s in self.port and self.port[s][1] in ("in", "evin"):
                s, t = t, s                      # a link drawn from its target
            self.src_of[t] = s
        self.zero_inputs: dict = {}
        self.ignored = self.unconnected()
        rename = {}
        blocks_yaml = []
        records, rec_clocks, sinks = [], set(), []
        self.skip_evin: set[str] = set()
        order = [b for b in xd.blocks if b.gui not in ("EVTDLY_c", "END_c")] + \
            [b for b in xd.blocks if b.gui == "EVTDLY_c"] + \
            [b for b in xd.blocks if b.gui == "END_c"]      # after the clocks that feed them
        for b in order:
            self.tr.n_blocks += 1
            if b.gui in FROMS and self.goto_of(b) is None:
                self.problem(b, f"its tag {_tag(b)!r} has no {FROMS[b.gui]} in the same diagram "
                                "level (a scoped or global tag across superblocks is not "
                                "mapped)")
                continue
            if b.gui in SPLITS or b.gui in TAGS or (self.is_sub and b.gui in PORT_BLOCKS):
                continue
            why = self.unmappable(b)
            if why:
                self.problem(b, why)
                continue
            if b.id in self.ignored:
                self.tr.notes.append(f"{self.where(b)}: {self.ignored[b.id]}: Xcos ignores the "
                                     "block (\"Block is ignored because of undefined "
                                     "input(s)\"), and so does the import")
                continue
            if b.gui in display.ANNOTATIONS:
                text = display.annotation_text(b)
                if text:
                    self.tr.annotations.append(f"{self.path}{text}" if not self.path else
                                               f"{self.path.rstrip('/')}: {text}")
                continue
            if b.gui in SINKS:
                sinks.append(b)
                continue
            if b.gui in ("SUPER_f", "DSUPER") or (
                    b.gui not in MAPPERS and b.sim == "csuper" and b.child is not None
                    and not b.exprs):
                # (an Xcos composite without a mapping of its own, PID or DLATCH: its inner
                # diagram, which holds its dialog's values, becomes the subsystem)
                self.superblock(b, blocks_yaml)
                continue
            if b.gui in PORT_BLOCKS:
                # a superblock's inside saved as a diagram (the palette's *_internal files):
                # Xcos simulates it (measured: no error); an input reads 0, as a blocksim
                # subsystem run on its own holds its inputs at 0, an output is not kept
                if b.gui == "IN_f":
                    m = Mapped("constant", {"value": 0}, [], ["y"])
                    self.mapped[b.id] = m
                    blocks_yaml.append((self.names[b.id], Commented(
                        Flow(type="constant", value=0), above=f"Xcos IN_f {self.port_number(b)}"
                        " outside a superblock: an input of the diagram, held at 0")))
                elif b.gui == "CLKINV_f":
                    # (its event never comes: the blocks it activates never run, as in Xcos)
                    self.mapped[b.id] = Mapped("event", {"time": 1e300}, [], [], [], ["out"])
                    blocks_yaml.append((self.names[b.id], Commented(
                        Flow(type="event", time=1e300), above=f"Xcos CLKINV_f "
                        f"{self.port_number(b)} outside a superblock: an event that never "
                        "comes")))
                self.tr.notes.append(f"{self.where(b)}: a superblock's port outside a "
                                     "superblock" + ({"IN_f": ": an input held at 0",
                                                      "CLKINV_f": ": an event input that is "
                                                                  "never activated"}
                                                     .get(b.gui, ": ignored")))
                continue
            r = MAPPERS.get(b.gui)
            if b.gui == "EVTDLY_c":
                r = _Rule(self.event_delay)
            elif b.gui == "END_c":
                r = _Rule(self.end_c)
            if r is None:
                self.tr.unmapped.append(b.gui)
                self.problem(b, "no blocksim mapping for this Xcos block"
                             + (" (a superblock's port block)" if b.gui in STRUCTURAL else "")
                             + (f": {NOT_YET[b.gui]}" if b.gui in NOT_YET else ""))
                continue
            P = Params(b, rename)
            P.known = set(self.visible) | {k for k, _ in getattr(self, "inner_context", [])}
            try:
                m = r.fn(b, P)
            except Unmapped as exc:
                self.problem(b, str(exc))
                continue
            if b.gui == "DEMUX" and len(m.params.get("sizes", ())) == 1:
                sizes = self.demux_sizes(b)
                if sizes:
                    m.params["sizes"] = sizes
                    m.notes.append(f"output sizes {sizes}: the sizes Xcos infers from the "
                                   "blocks they feed")
            m.notes.extend(P.notes)
            self.mapped[b.id] = m
            for note in m.notes:
                self.tr.notes.append(f"{self.where(b)}: {note}")
            label = f" '{b.label}'" if b.label else ""
            blocks_yaml.append((self.names[b.id], Commented(Flow(type=m.type, **m.params),
                                                            above=f"Xcos {b.gui}{label}")))
        # an unconnected input Xcos accepts reads 0 (a constant of its size)
        self.zeros: dict = {}
        used = set(self.names.values())
        for bid, ports in self.zero_inputs.items():
            if bid not in self.mapped:
                continue
            for k, size in sorted(ports.items()):
                n = f"{self.names[bid]}_u{k}_zero"
                while n in used:
                    n += "_"
                used.add(n)
                self.zeros[(bid, k)] = n
                value = [0] * size if size and size > 1 else 0
                blocks_yaml.append((n, Commented(Flow(type="constant", value=value),
                                                 above=f"input {k} of {self.names[bid]}: not "
                                                       "connected in Xcos, which reads 0")))
                self.tr.notes.append(f"{self.path}{self.names[bid]}: input {k} is not "
                                     "connected: it reads 0, as in Xcos")
        for b in sinks:                   # after every block is mapped: they read its ports
            self.sink(b, records, rec_clocks)
        links, events, sub_in, sub_out, sub_evin = self.connections()
        self.evouts = {}
        for k, (src, is_event) in sub_out.items():
            if is_event:
                n, _, pn = src.partition(".")
                clk = self.clock_name(n, pn)
                self.evouts[k] = clk + ("" if clk != n else f".{pn}")
        return self.emit(blocks_yaml, links, events, records, rec_clocks, sub_in, sub_out,
                         sub_evin)

    def unconnected(self) -> dict:  # (and self.zero_inputs: block id -> {input: size})
        """The blocks Xcos ignores: a data input not connected, or driven by an ignored block
        (measured: Xcos warns and simulates the rest; docs/semantics.md)."""
        ignored: dict[str, str] = {}
        changed = True
        while changed:
            changed = False
            for b in self.xd.blocks:
                if b.id in ignored or b.gui in SPLITS or b.gui in TAGS or \
                        b.gui in display.ANNOTATIONS:
                    continue
                if any(p.implicit for p in b.ports):
                    continue                # a Modelica block: refused as one
                for p in b.port_list("in"):
                    d = self.raw_driver(p.id)
                    if d is None and p.ordering not in self.zero_inputs.get(b.id, {}) and \
                            self.size_known(b, p):
                        self.zero_inputs.setdefault(b.id, {})[p.ordering] = p.size
                        continue
                    if d is None or d[0].id in ignored:
                        ignored[b.id] = f"input {p.ordering} is not connected" if d is None \
                            else f"input {p.ordering} is driven by an ignored block"
                        changed = True
                        break
        return ignored

    def size_known(self, b: XBlock, p) -> bool:
        """Xcos keeps a block with an unconnected input whose size it can tell (a fixed size,
        or a size variable a connected input of the block shares) and that input reads
        0; any other unconnected input makes it ignore the block (measured, semantics.md)."""
        size = -1 if p.size is None else p.size      # (Xcos leaves out a size of -1)
        if b.gui in ("SUPER_f", "DSUPER") or size == 0:
            return False
        if size > 0:
            return True
        return any(q is not p and q.kind == "in" and (-1 if q.size is None else q.size) == size
                   and self.raw_driver(q.id) is not None for q in b.ports)

    def event_delay(self, b: XBlock, P: Params) -> Mapped:
        """EVTDLY_c: a clock when it is one (see STRUCTURAL in mapping.py)."""
        d = P.value(0, b.real("realParameters")[0:1])
        firing = [p.initial for p in b.port_list("evout")]
        firing = firing[0] if firing and firing[0] is not None else -1.0
        ins = b.port_list("evin")
        src = self.raw_driver(ins[0].id) if ins else None
        if src is None:
            raise Unmapped("its event input is not connected (an event delay that never fires)")
        sb, _, _ = src
        self.skip_evin.add(b.id)
        if sb is b:
            if firing < 0:
                raise Unmapped("fed back to itself without an initial event: it never fires")
            return Mapped("clock", {"period": d, "offset": P.value(1, [firing])}, [], [], [],
                          ["out"])
        m = self.mapped.get(sb.id)
        if m is not None and m.type == "clock" and firing < 0:
            o = m.params.get("offset", 0)
            off = o + d if isinstance(o, (int, float)) and isinstance(d, (int, float)) \
                else f"({o}) + ({d})"
            return Mapped("clock", {"period": m.params["period"], "offset": off}, [], [], [],
                          ["out"])
        self.skip_evin.discard(b.id)
        raise Unmapped("an event delay fed by anything but a clock (or with an initial event "
                       "besides one) is not mapped")

    def end_c(self, b: XBlock, P: Params) -> Mapped:
        """END_c: the run stops at the first activation of its event input: its own event
        (at its initial firing time) fed back, as the palette draws it, or a clock's first
        tick."""
        ins = b.port_list("evin")
        src = self.raw_driver(ins[0].id) if ins else None
        firing = [p.initial for p in b.port_list("evout")]
        t = firing[0] if firing and firing[0] is not None and firing[0] >= 0 else None
        if src is not None and src[0] is not b:
            m = self.mapped.get(src[0].id)
            o = m.params.get("offset", 0) if m is not None and m.type == "clock" else None
            if not isinstance(o, (int, float)):
                raise Unmapped("an END_c activated by anything but its own event or a clock "
                               "is not mapped")
            t = o
        elif src is None or t is None:
            raise Unmapped("an END_c whose event input is never activated is not mapped")
        else:
            t = P.value(0, [t])
        self.skip_evin.add(b.id)
        return Mapped("end", {"time": t}, [], [], [], [])

    def raw_driver(self, port_id: str, depth: int = 0):
        """The (block, kind, order) of the port driving ``port_id``, through split blocks."""
        src = self.src_of.get(port_id)
        if src is None or src not in self.port or depth > 10_000:
            return None
        b, kind, order = self.port[src]
        through = self.through(b)
        if through is not False:
            return self.raw_driver(through, depth + 1) if through else None
        return b, kind, order

    def demux_sizes(self, b: XBlock) -> list | None:
        """A DEMUX given a count: Xcos leaves its output sizes to what they feed. Each
        output's size where a port it reaches fixes it (a port of a known size; a sum's
        other input or its output; a superblock's input, inside), the last one the rest of
        the input's, or None."""
        outs = b.port_list("out")
        sizes = [p.size if p.size and p.size > 0 else self.fed_size(self.xd, p.id, 0)
                 for p in outs]
        ins = b.port_list("in")
        src = self.src_of.get(ins[0].id) if ins else None
        total = self.port_size(self.xd, src) if src else None
        unknown = [k for k, v in enumerate(sizes) if not v]
        if len(unknown) == 1 and total:
            sizes[unknown[0]] = total - sum(v for v in sizes if v)
        if any(not v or v < 1 for v in sizes) or (total and sum(sizes) != total):
            return None
        return sizes

    @staticmethod
    def port_size(xd: XDiagram, pid: str) -> int | None:
        for blk in xd.blocks:
            for q in blk.ports:
                if q.id == pid:
                    return q.size if q.size and q.size > 0 else None
        return None

    def fed_size(self, xd: XDiagram, out_id: str, depth: int) -> int | None:
        """The size an output port takes from the input ports it feeds (see demux_sizes)."""
        if depth > 8:
            return None
        ports = {q.id: (blk, q) for blk in xd.blocks for q in blk.ports}
        targets = [ln.target if ln.source == out_id else ln.source for ln in xd.links
                   if out_id in (ln.source, ln.target)]
        for t in targets:
            if t not in ports:
                continue
            blk, q = ports[t]
            if q.kind != "in":
                continue
            if q.size and q.size > 0:
                return q.size
            if blk.gui in SPLITS:
                for o in blk.port_list("out"):
                    v = self.fed_size(xd, o.id, depth + 1)
                    if v:
                        return v
            elif blk.gui in ("SUM_f", "SUMMATION", "BIGSOM_f"):
                for o in blk.port_list("out"):
                    if o.size and o.size > 0:
                        return o.size
                for other in blk.port_list("in"):
                    if other is q:
                        continue
                    src = next((ln.source if ln.target == other.id else ln.target
                                for ln in xd.links if other.id in (ln.source, ln.target)), None)
                    v = self.port_size(xd, src) if src else None
                    if v:
                        return v
                for o in blk.port_list("out"):
                    v = self.fed_size(xd, o.id, depth + 1)
                    if v:
                        return v
            elif blk.gui == "SUPER_f" and blk.child is not None:
                k = q.ordering
                for inner in blk.child.blocks:
                    if inner.gui == "IN_f" and self.port_number(inner) == k:
                        for o in inner.port_list("out"):
                            v = (o.size if o.size and o.size > 0 else
                                 self.fed_size(blk.child, o.id, depth + 1))
                            if v:
                                return v
        return None

    def through(self, b: XBlock):
        """The input port a split block or a FROM passes on (None: it has none), or False
        for any other block."""
        if b.gui in SPLITS:
            ins = b.port_list("in") + b.port_list("evin")
            return ins[0].id if ins else None
        if b.gui in FROMS:
            g = self.goto_of(b)
            ins = (g.port_list("in") + g.port_list("evin")) if g is not None else []
            return ins[0].id if ins else None
        return False

    def goto_of(self, b: XBlock):
        if not hasattr(self, "_gotos"):
            self._gotos = {(g.gui, _tag(g)): g for g in self.xd.blocks
                           if g.gui in FROMS.values()}
        return self._gotos.get((FROMS[b.gui], _tag(b)))

    # -- ports and links ---------------------------------------------------------------------
    def port_name(self, b: XBlock, kind: str, order: int) -> str | None:
        m = self.mapped.get(b.id)
        if m is not None:
            lst = {"in": m.inputs, "out": m.outputs, "evin": m.ev_inputs,
                   "evout": m.ev_outputs}[kind]
            if 1 <= order <= len(lst):
                return lst[order - 1]
            return None
        if b.gui in ("SUPER_f", "DSUPER"):
            return {"in": "in", "out": "out", "evin": "evin", "evout": "evout"}[kind] + str(order)
        return None

    def driver(self, port_id: str, depth: int = 0):
        """What drives an input port: ("block", name, port) / ("subin", k) / None."""
        src = self.src_of.get(port_id)
        if src is None or depth > 10_000:
            return None
        if src not in self.port:
            return None
        b, kind, order = self.port[src]
        through = self.through(b)
        if through is not False:
            return self.driver(through, depth + 1) if through else None
        if self.is_sub and b.gui in ("IN_f", "CLKINV_f"):
            return ("subin", self.port_number(b))
        name = self.names.get(b.id)
        pn = self.port_name(b, kind, order)
        if name is None or pn is None:
            return None
        return ("block", name, pn)

    def port_number(self, b: XBlock) -> int:
        try:
            return int(float((b.exprs or ["1"])[0]))
        except ValueError:
            return int(b.ints("integerParameters")[0]) if b.ints("integerParameters").size else 1

    def connections(self):
        data: dict[str, list[str]] = {}
        ev: dict[str, list[str]] = {}
        sub_in: dict[int, list[str]] = {}
        sub_evin: dict[int, list[str]] = {}
        sub_out: dict[int, str] = {}
        for b in self.xd.blocks:
            if b.id not in self.mapped and b.gui not in ("SUPER_f", "DSUPER"):
                if self.is_sub and b.gui in ("OUT_f", "CLKOUTV_f"):
                    for p in b.port_list("in") + b.port_list("evin"):
                        d = self.driver(p.id)
                        if d is None and self.unmapped_driver(p.id):
                            continue
                        if d is None or d[0] != "block":
                            self.problem(b, "an output port not driven by a block")
                        else:
                            sub_out[self.port_number(b)] = (f"{d[1]}.{d[2]}",
                                                            b.gui == "CLKOUTV_f")
                continue
            name = self.names.get(b.id)
            for kind in ("in", "evin"):
                if kind == "evin" and b.id in self.skip_evin:
                    continue
                for p in b.port_list(kind):
                    pn = self.port_name(b, kind, p.ordering)
                    if pn is None:
                        self.problem(b, f"its {'event ' if kind == 'evin' else ''}input "
                                        f"{p.ordering} has no blocksim port")
                        continue
                    d = self.driver(p.id)
                    target = f"{name}.{pn}"
                    if d is None and kind == "in" and (b.id, p.ordering) in self.zeros:
                        d = ("block", self.zeros[(b.id, p.ordering)], "y")
                    if d is None:
                        continue        # reported by blocksim's compile step, with the port
                    if d[0] == "subin":
                        (sub_evin if kind == "evin" else sub_in).setdefault(d[1], []).append(
                            target)
                        continue
                    src = f"{d[1]}.{d[2]}"
                    (ev if kind == "evin" else data).setdefault(src, []).append(target)
        return data, ev, sub_in, sub_out, sub_evin

    # -- special blocks ------------------------------------------------------------------------
    def unmappable(self, b: XBlock) -> str:
        """Why a block can never be imported (Modelica, its own code), or ""."""
        eq = b.values.get("equations")
        modelica = any(p.implicit for p in b.ports) or (
            eq is not None and eq[0] == "tlist" and len(eq[1]) > 1)
        if modelica:
            self.tr.refusals.add("modelica")
            return ("a Modelica (implicit) block: blocksim has no acausal equations or DAE "
                    "solver (Xcos compiles it with Modelica and runs IDA)")
        if b.gui in CODE_BLOCKS:
            self.tr.refusals.add("code")
            return ("a block running its own Scilab, C or Fortran code, which blocksim does "
                    "not translate or run")
        if b.gui not in XCOS_BLOCKS and b.gui not in MAPPERS and b.gui not in SINKS:
            self.tr.refusals.add("code")
            return (f"not one of Xcos's own blocks: a toolbox's block (simulation function "
                    f"{b.sim or '?'!r}), running the toolbox's own code")
        return ""

    def sink(self, b: XBlock, records: list, clocks: set):
        spec = SINKS[b.gui]
        ins = b.port_list("in")
        base = self.names[b.id]
        if b.gui == "TOWS_c":
            var = b.exprs[1] if b.exprs and len(b.exprs) > 1 else "A"
            names = [display.name_of(var) or base]
        else:
            names = display.signal_names(base, spec, len(ins))
        if spec.note:
            self.tr.notes.append(f"{self.where(b)}: {spec.note}")
        if not names:
            return
        clock = None
        for p in b.port_list("evin"):
            d = self.driver(p.id)
            if d is not None and d[0] == "block":
                clock = self.clock_name(d[1], d[2])
                clocks.add(clock)
            elif d is not None:
                self.problem(b, "a sink activated from a superblock's event input is not mapped")
            elif self.unmapped_driver(p.id):
                return
        kept = []
        for p, n in zip(ins, names):
            d = self.driver(p.id)
            if d is None:
                if not self.unmapped_driver(p.id):
                    self.problem(b, f"input {p.ordering} is not connected")
                continue
            if d[0] == "subin":
                self.problem(b, "a sink fed straight from a superblock input is not mapped")
                continue
            taken = {r[0] for r in records}
            k, unique = 2, n
            while unique in taken:
                unique, k = f"{n}_{k}", k + 1
            records.append((unique, f"{d[1]}.{d[2]}", b, clock))
            kept.append(unique)
        fig = display.figure_of(b, spec, kept, display.plain_text(b.label) or base) \
            if len(kept) == len(names) else None
        if fig is not None:
            self.figures[base] = fig
        if kept:
            prefix = self.path.replace("/", ".")
            self.tr.sinks.append((b.id, b.gui, [prefix + n for n in kept]))

    def clock_name(self, name: str, port: str) -> str:
        """What ``record: on:`` names for an event source: the block, or for a subsystem's
        event output the inner source that fires it (``sub.clock.out``, as flattened)."""
        m = re.fullmatch(r"evout(\d+)", port)
        if name in self.sub_evouts and m and int(m.group(1)) in self.sub_evouts[name]:
            return f"{name}.{self.sub_evouts[name][int(m.group(1))]}"
        return name

    def unmapped_driver(self, port_id: str) -> bool:
        """Is the port driven by a block that was not imported (already reported)?"""
        d = self.raw_driver(port_id)
        return d is not None and d[0].id not in self.mapped and d[0].gui not in (
            "SUPER_f", "DSUPER", "IN_f", "CLKINV_f")

    def superblock(self, b: XBlock, blocks_yaml: list):
        if b.child is None:
            self.problem(b, "a superblock without its inner diagram")
            return
        mask = []                    # (parameter name, its value in the parent's scope)
        if b.gui == "DSUPER":
            mask = self.mask_of(b)
            if mask is None:
                return
        elif b.exprs:
            self.problem(b, "a superblock with a dialog of its own is not mapped")
            return
        name = self.names[b.id]
        inner_ctx = []
        try:
            inner_ctx = scilab.context_entries(b.child.context)
        except scilab.ScilabSyntaxError as exc:
            self.tr.notes.append(f"{self.where(b)}: its context script is not translated "
                                 f"({exc}): its blocks take the values Xcos saved")
        names = list(dict.fromkeys(self.visible + [k for k, _ in mask]))
        lvl = _Level(self.tr, b.child, f"{self.path}{name}/", names, True)
        lvl.inner_context = inner_ctx
        lvl.mask = {k for k, _ in mask}
        doc = lvl.run()
        self.sub_evouts[name] = dict(lvl.evouts)
        fname = self.tr.sub_file(self.path + name)
        self.tr.subsystems[fname] = doc
        values = dict(mask)
        spec = Flow(type=fname)
        for k in names:
            spec[k] = values[k] if k in values else k
        label = f" '{b.label}'" if b.label else ""
        blocks_yaml.append((name, Commented(spec, above=f"Xcos {b.gui}{label}: the subsystem "
                                            f"{fname}" + (" (a masked superblock)" if mask
                                                          else ""))))
        self.mapped[b.id] = Mapped("subsystem",
                                   inputs=[f"in{k + 1}" for k in range(len(b.port_list('in')))],
                                   outputs=[f"out{k + 1}" for k in
                                            range(len(b.port_list('out')))],
                                   ev_inputs=[f"evin{k + 1}" for k in
                                              range(len(b.port_list('evin')))],
                                   ev_outputs=[f"evout{k + 1}" for k in
                                               range(len(b.port_list('evout')))])

    def mask_of(self, b: XBlock):
        """A masked superblock's parameters: [(name, value)], the values translated."""
        ex = b.values.get("exprs")
        try:
            vals = [str(v) for v in ex[1][0][1].flatten(order="F")]
            names = [str(v) for v in ex[1][1][1][0][1].flatten(order="F")]
        except (TypeError, IndexError, AttributeError, KeyError):
            self.problem(b, "a masked superblock whose mask cannot be read")
            return None
        if len(vals) != len(names):
            self.problem(b, f"its mask has {len(names)} names and {len(vals)} values")
            return None
        out = []
        for k, v in zip(names, vals):
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", k):
                self.problem(b, f"mask parameter name {k!r} is not a valid name")
                return None
            try:
                out.append((k, scilab.to_value(v)))
            except scilab.ScilabSyntaxError as exc:
                self.problem(b, f"mask parameter {k} = {v!r}: {exc}")
                return None
        return out

    # -- data --------------------------------------------------------------------------------
    def emit(self, blocks_yaml, links, events, records, rec_clocks, sub_in, sub_out,
             sub_evin) -> dict:
        """The level's YAML document as data (written by engine/xcos/yamltext.py)."""
        tr = self.tr
        doc = {"blocksim": 1, "title": str(self.xd.title or tr.title)}
        if self.is_sub:
            sub = {"doc": "Xcos superblock " + self.path.rstrip("/")}
            if self.visible:
                params = {}
                for k in self.visible:
                    what = "mask parameter" if k in getattr(self, "mask", ()) else \
                        "context of the parent"
                    params[k] = Flow(doc=what)
                sub["parameters"] = Commented(params, after="the mask's, and the context "
                                              "names of the diagram that uses it")
            if sub_in:
                sub["inputs"] = {f"in{k}": list(sub_in[k]) for k in sorted(sub_in)}
            outs = {k: v for k, v in sub_out.items() if not v[1]}
            evouts = {k: v for k, v in sub_out.items() if v[1]}
            if outs:
                sub["outputs"] = {f"out{k}": outs[k][0] for k in sorted(outs)}
            if sub_evin:
                sub["event_inputs"] = {f"evin{k}": list(sub_evin[k]) for k in sorted(sub_evin)}
            if evouts:
                sub["event_outputs"] = {f"evout{k}": evouts[k][0] for k in sorted(evouts)}
            doc["subsystem"] = sub
            ctx = getattr(self, "inner_context", [])
        else:
            ctx = tr.context
        if ctx:
            doc["context"] = Commented(dict(ctx), after="the Xcos context script")
        doc["blocks"] = Flow() if not blocks_yaml else dict(blocks_yaml)
        if links:
            doc["links"] = Block(f"{s} -> {', '.join(ts)}" for s, ts in links.items())
        if events:
            doc["events"] = Block(f"{s} -> {', '.join(ts)}" for s, ts in events.items())
        if not self.is_sub:
            doc["solver"] = tr.solver_data()
        if records:
            rec = {}
            several = not self.is_sub and len(rec_clocks) > 1
            if not self.is_sub and len(rec_clocks) == 1:
                rec["on"] = sorted(rec_clocks)[0]
            signals = {}
            seen = set()
            for n, ref, b, clk in records:
                if n in seen:
                    self.problem(b, f"a second sink records the name '{n}'")
                    continue
                seen.add(n)
                val = Flow({"from": ref, "on": clk}) if several and clk else ref
                signals[n] = Commented(val, after=f"Xcos {b.gui}")
            rec["signals"] = Commented(signals, after="each on the clock of its Xcos sink"
                                       if several else "")
            doc["record"] = rec
        if not self.is_sub and tr.annotations:
            doc = {k: doc[k] for k in ("blocksim", "title")} | {
                "description": "\n".join(tr.annotations)} | {
                k: v for k, v in doc.items() if k not in ("blocksim", "title")}
        if self.figures:
            doc["figures"] = Commented(self.figures, after="the Xcos scopes")
        return doc


class _Translator:
    def __init__(self, xd: XDiagram, source: str, sub_file):
        self.xd = xd
        self.source = source
        self.sub_file = sub_file
        self.title = xd.title
        self.problems: list = []
        self.notes: list = []
        self.subsystems: dict = {}
        self.n_blocks = 0
        self.context = []
        self.display_name = os.path.basename(source)
        self.annotations: list[str] = []      # the TEXT_f texts
        self.unmapped: list[str] = []         # interface functions with no mapping
        self.refusals: set[str] = set()       # "modelica", "code", "solver"
        self.sinks: list = []                 # (Xcos block id, gui, recorded names)

    def prop(self, key: str, default: float | None) -> float | None:
        """An XcosDiagram attribute as a number (Java's Double.toString text); missing: the
        default Xcos takes; unreadable: a problem naming the attribute."""
        text = self.xd.props.get(key)
        if text is None:
            return default
        if not _JAVA_DOUBLE.fullmatch(text.strip()):
            self.problems.append(("(diagram)", f"attribute {key}={text!r} is not a number"))
            return default
        v = float(text.strip().rstrip("dDfF"))
        if key in _POSITIVE and not (v > 0 and math.isfinite(v)):
            if key == "finalIntegrationTime" or v != 0:
                self.problems.append(("(diagram)", f"attribute {key}={text!r} must be a "
                                                   "positive finite number"))
            return default
        return v

    def solver_data(self) -> Commented:
        tf = self.prop("finalIntegrationTime", XCOS_DEFAULTS["finalIntegrationTime"])
        kind = self.prop("solver", XCOS_DEFAULTS["solver"])
        kind = int(kind) if kind is not None and float(kind).is_integer() else -1
        if kind not in SOLVERS:
            if kind in MODELICA_SOLVERS:
                self.refusals.add("modelica")
            self.problems.append(("(diagram)", f"Xcos solver {kind} ({MODELICA_SOLVERS[kind]},"
                                               " for implicit Modelica blocks) has no blocksim "
                                               "equivalent" if kind in MODELICA_SOLVERS else
                                  f"unknown Xcos solver {kind}"))
            kind = 0
        method, xname = SOLVERS[kind]
        s = {"method": method, "final_time": _num(tf),
             "semantics": Commented("xcos", after="Xcos's numbers where blocksim's exact "
                                    "semantics differ (docs/semantics.md); exact: blocksim's")}
        for key, name in (("integratorRelativeTolerance", "rtol"),
                          ("integratorAbsoluteTolerance", "atol"),
                          ("toleranceOnTime", "time_tolerance"),
                          ("maximumStepSize", "max_step")):
            v = self.prop(key, XCOS_DEFAULTS.get(key))
            if v is not None and v > 0:
                s[name] = _num(v)
        if kind == 6 and s.get("max_step"):
            # Xcos's "Runge-Kutta 4(5)" is the classical RK4 at a fixed step, the maximum
            # step size (docs/xcos.md, the export's solver table)
            s["method"] = "RK4"
            s["step"] = s.pop("max_step")
            xname = "Runge-Kutta 4(5), fixed step"
        self.prop("maxIntegrationTimeInterval", None)      # checked, not used
        self.prop("realTimeScaling", None)
        return Commented(s, after=f"Xcos: {xname} (solver {kind})")

    def run(self) -> Imported:
        try:
            self.context = scilab.context_entries(self.xd.context)
        except scilab.ScilabSyntaxError as exc:
            self.context = []
            self.notes.append(f"the context script is not translated ({exc}): the parameters "
                              "that use its names take the values Xcos computed and saved in "
                              "each block")
        top = _Level(self, self.xd, "", [k for k, _ in self.context], False)
        doc = top.run()
        if self.problems:
            raise ImportError_(self.source, self.problems, self.unmapped, self.refusals)
        header = [f"Imported from {self.display_name} by `blocksim import` ({self.n_blocks} "
                  "Xcos blocks).",
                  "Semantics: xcos (solver.semantics): Xcos's numbers where blocksim's exact "
                  "semantics differ (docs/semantics.md)."]
        try:
            text = dump(doc, header, self.source)
            subs = {f: dump(d, [f"Imported from {self.display_name}: a superblock."], f)
                    for f, d in self.subsystems.items()}
        except EmitError as exc:
            raise ImportError_(self.source, [("(output)", f"{exc}; nothing is written (a bug "
                                              "of blocksim's importer)")]) from None
        return Imported(text, subs, self.notes, self.n_blocks, self.sinks)


def _tag(b: XBlock) -> str:
    """A GOTO's or FROM's tag (its first dialog value, a Scilab string or a bare word)."""
    t = (b.exprs or [""])[0].strip()
    return t[1:-1] if len(t) >= 2 and t[0] == t[-1] and t[0] in "'\"" else t


def _num(v: float):
    return int(v) if float(v).is_integer() and abs(v) < 1e15 else v


def translate(xd: XDiagram, source: str, sub_file) -> Imported:
    """``sub_file(path)``: the file name a superblock at ``path`` is written to."""
    return _Translator(xd, source, sub_file).run()

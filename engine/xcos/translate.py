"""An Xcos diagram (as read by :mod:`engine.xcos.xcosfile`) written as blocksim YAML.

One YAML text for the diagram, and one per superblock (a subsystem file, used by the parent
with ``type: <file>``). Split blocks are dissolved into links with several targets; the
sinks (TOWS_c, scopes, displays) become recorded signals on their clock; the context script
becomes the context; ``finalIntegrationTime`` and the tolerances become the solver settings.
Every block that cannot be mapped is collected with its path in the diagram, and then
:class:`ImportError_` lists them all: a diagram is imported whole or not at all.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.mapping import MAPPERS, STRUCTURAL, Mapped, Params, Unmapped, yaml_value
from blocksim.engine.xcos.mapping import Rule
from blocksim.engine.xcos.xcosfile import XBlock, XDiagram

SINKS = ("TOWS_c", "CSCOPE", "CMSCOPE", "AFFICH_m")
SPLITS = ("SPLIT_f", "CLKSPLIT_f", "IMPSPLIT_f")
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


class ImportError_(Exception):
    """The diagram cannot be imported: ``problems`` lists (path, message) for every block."""

    def __init__(self, source: str, problems: list[tuple[str, str]]):
        self.source = source
        self.problems = problems
        super().__init__("\n".join(f"{source}: block '{p}': {m}" for p, m in problems))


@dataclass
class Imported:
    main: str
    subsystems: dict            # file name -> YAML text
    notes: list = field(default_factory=list)
    n_blocks: int = 0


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
        self.lines: list[str] = []

    def where(self, b: XBlock) -> str:
        n = self.names.get(b.id) or b.label or b.gui
        return f"{self.path}{n} ({b.gui})"

    def problem(self, b: XBlock, msg: str):
        self.tr.problems.append((self.where(b), msg))

    def run(self) -> str:
        xd = self.xd
        used = set()
        counts: dict[str, int] = {}
        for b in xd.blocks:
            for p in b.ports:
                self.port[p.id] = (b, p.kind, p.ordering)
            if b.gui in SPLITS or (self.is_sub and b.gui in PORT_BLOCKS):
                continue
            base = _name_of(b.label)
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
        rename = {}
        blocks_yaml = []
        records, rec_clocks, sinks = [], set(), []
        self.skip_evin: set[str] = set()
        order = [b for b in xd.blocks if b.gui != "EVTDLY_c"] + \
            [b for b in xd.blocks if b.gui == "EVTDLY_c"]   # after the clocks that feed them
        for b in order:
            self.tr.n_blocks += 1
            if b.gui in SPLITS or (self.is_sub and b.gui in PORT_BLOCKS):
                continue
            if b.gui in SINKS:
                sinks.append(b)
                continue
            if b.gui in ("SUPER_f", "DSUPER"):
                self.superblock(b, blocks_yaml)
                continue
            if b.gui in PORT_BLOCKS:
                self.problem(b, "a port block outside a superblock")
                continue
            r = MAPPERS.get(b.gui)
            if b.gui == "EVTDLY_c":
                r = _Rule(self.event_delay)
            if r is None:
                self.problem(b, "no blocksim mapping for this Xcos block"
                             + (" (a superblock's port block)" if b.gui in STRUCTURAL else ""))
                continue
            P = Params(b, rename)
            try:
                m = r.fn(b, P)
            except Unmapped as exc:
                self.problem(b, str(exc))
                continue
            m.notes.extend(P.notes)
            self.mapped[b.id] = m
            for note in m.notes:
                self.tr.notes.append(f"{self.where(b)}: {note}")
            params = "".join(f", {k}: {yaml_value(v)}" for k, v in m.params.items())
            label = f" '{b.label}'" if b.label else ""
            blocks_yaml.append(f"  # Xcos {b.gui}{label}")
            blocks_yaml.append(f"  {self.names[b.id]}: {{type: {m.type}{params}}}")
        for b in sinks:                   # after every block is mapped: they read its ports
            self.sink(b, records, rec_clocks)
        links, events, sub_in, sub_out, sub_evin = self.connections()
        out = []
        return self.emit(out, blocks_yaml, links, events, records, rec_clocks, sub_in,
                         sub_out, sub_evin)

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

    def raw_driver(self, port_id: str, depth: int = 0):
        """The (block, kind, order) of the port driving ``port_id``, through split blocks."""
        src = self.src_of.get(port_id)
        if src is None or src not in self.port or depth > 10_000:
            return None
        b, kind, order = self.port[src]
        if b.gui in SPLITS:
            ins = b.port_list("in") + b.port_list("evin")
            return self.raw_driver(ins[0].id, depth + 1) if ins else None
        return b, kind, order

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
        if b.gui in SPLITS:
            ins = b.port_list("in") + b.port_list("evin")
            return self.driver(ins[0].id, depth + 1) if ins else None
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
    def sink(self, b: XBlock, records: list, clocks: set):
        ins = b.port_list("in")
        if b.gui == "TOWS_c":
            var = (b.exprs or ["", "A"])[1] if b.exprs and len(b.exprs) > 1 else "A"
            names = [_name_of(var) or self.names[b.id]]
        elif len(ins) == 1:
            names = [self.names[b.id]]
        else:
            names = [f"{self.names[b.id]}_{k + 1}" for k in range(len(ins))]
        clock = None
        for p in b.port_list("evin"):
            d = self.driver(p.id)
            if d is not None and d[0] == "block":
                clock = d[1]
                clocks.add(d[1])
            elif d is not None:
                self.problem(b, "a sink activated from a superblock's event input is not mapped")
        for p, n in zip(ins, names):
            d = self.driver(p.id)
            if d is None:
                self.problem(b, f"input {p.ordering} is not connected")
                continue
            if d[0] == "subin":
                self.problem(b, "a sink fed straight from a superblock input is not mapped")
                continue
            records.append((n, f"{d[1]}.{d[2]}", b, clock))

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
            self.problem(b, f"its context: {exc}")
        names = list(dict.fromkeys(self.visible + [k for k, _ in mask]))
        lvl = _Level(self.tr, b.child, f"{self.path}{name}/", names, True)
        lvl.inner_context = inner_ctx
        lvl.mask = {k for k, _ in mask}
        text = lvl.run()
        fname = self.tr.sub_file(self.path + name)
        self.tr.subsystems[fname] = text
        values = dict(mask)
        passed = "".join(f", {k}: {yaml_value(values[k]) if k in values else k}" for k in names)
        blocks_yaml.append(f"  # Xcos {b.gui}{(' ' + repr(b.label)) if b.label else ''}: "
                           f"the subsystem {fname}"
                           + (" (a masked superblock)" if mask else ""))
        blocks_yaml.append(f"  {name}: {{type: {yaml_value(fname)}{passed}}}")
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
            if not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", k):
                self.problem(b, f"mask parameter name {k!r} is not a valid name")
                return None
            try:
                out.append((k, scilab.to_value(v)))
            except scilab.ScilabSyntaxError as exc:
                self.problem(b, f"mask parameter {k} = {v!r}: {exc}")
                return None
        return out

    # -- text --------------------------------------------------------------------------------
    def emit(self, out, blocks_yaml, links, events, records, rec_clocks, sub_in, sub_out,
             sub_evin) -> str:
        tr = self.tr
        out.append("blocksim: 1")
        title = self.xd.title or tr.title
        out.append(f"title: {yaml_value(title)}")
        if self.is_sub:
            out.append("subsystem:")
            out.append(f"  doc: {yaml_value('Xcos superblock ' + self.path.rstrip('/'))}")
            if self.visible:
                out.append("  parameters:   # the mask's, and the context names of the diagram "
                           "that uses it")
                for k in self.visible:
                    what = "mask parameter" if k in getattr(self, "mask", ()) else \
                        "context of the parent"
                    out.append(f"    {k}: {{doc: {what}}}")
            if sub_in:
                out.append("  inputs:")
                for k in sorted(sub_in):
                    out.append(f"    in{k}: {yaml_value(sub_in[k])}")
            outs = {k: v for k, v in sub_out.items() if not v[1]}
            evouts = {k: v for k, v in sub_out.items() if v[1]}
            if outs:
                out.append("  outputs:")
                for k in sorted(outs):
                    out.append(f"    out{k}: {outs[k][0]}")
            if sub_evin:
                out.append("  event_inputs:")
                for k in sorted(sub_evin):
                    out.append(f"    evin{k}: {yaml_value(sub_evin[k])}")
            if evouts:
                out.append("  event_outputs:")
                for k in sorted(evouts):
                    out.append(f"    evout{k}: {evouts[k][0]}")
            ctx = getattr(self, "inner_context", [])
        else:
            ctx = tr.context
        if ctx:
            out.append("context:            # the Xcos context script")
            for k, v in ctx:
                out.append(f"  {k}: {yaml_value(v)}")
        out.append("blocks:")
        out.extend(blocks_yaml or ["  {}"])
        if not blocks_yaml:
            out[-2] = "blocks: {}"
            out.pop()
        if links:
            out.append("links:")
            for s, ts in links.items():
                out.append(f"  - {s} -> {', '.join(ts)}")
        if events:
            out.append("events:")
            for s, ts in events.items():
                out.append(f"  - {s} -> {', '.join(ts)}")
        if not self.is_sub:
            out.extend(tr.solver_lines())
        if records:
            out.append("record:")
            several = not self.is_sub and len(rec_clocks) > 1
            if not self.is_sub and len(rec_clocks) == 1:
                out.append(f"  on: {sorted(rec_clocks)[0]}")
            out.append("  signals:" + ("          # each on the clock of its Xcos sink"
                                       if several else ""))
            seen = set()
            for n, ref, b, clk in records:
                if n in seen:
                    self.problem(b, f"a second sink records the name '{n}'")
                    continue
                seen.add(n)
                val = f"{{from: {ref}, on: {clk}}}" if several and clk else ref
                out.append(f"    {n}: {val}        # Xcos {b.gui}")
        return "\n".join(out) + "\n"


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

    def solver_lines(self) -> list[str]:
        p = self.xd.props

        def num(k, default=None):
            try:
                return float(p[k])
            except (KeyError, ValueError):
                return default
        tf = num("finalIntegrationTime", 30.0)
        kind = int(num("solver", 0) or 0)
        if kind not in SOLVERS:
            self.problems.append(("(diagram)", f"Xcos solver {kind} (IDA, for implicit "
                                               "Modelica blocks) has no blocksim equivalent"))
            kind = 0
        method, xname = SOLVERS[kind]
        s = [f"solver:              # Xcos: {xname} (solver {kind})",
             f"  method: {method}", f"  final_time: {yaml_value(_num(tf))}",
             "  semantics: xcos     # Xcos's numbers where blocksim's exact semantics differ "
             "(docs/semantics.md); exact: blocksim's"]
        for key, name in (("integratorRelativeTolerance", "rtol"),
                          ("integratorAbsoluteTolerance", "atol"),
                          ("toleranceOnTime", "time_tolerance")):
            v = num(key)
            if v is not None and v > 0:
                s.append(f"  {name}: {yaml_value(_num(v))}")
        h = num("maximumStepSize")
        if h is not None and h > 0:
            s.append(f"  max_step: {yaml_value(_num(h))}")
        return s

    def run(self) -> Imported:
        try:
            self.context = scilab.context_entries(self.xd.context)
        except scilab.ScilabSyntaxError as exc:
            self.problems.append(("(context)", str(exc)))
        top = _Level(self, self.xd, "", [k for k, _ in self.context], False)
        text = top.run()
        if self.problems:
            raise ImportError_(self.source, self.problems)
        return Imported(text, self.subsystems, self.notes, self.n_blocks)


def _num(v: float):
    return int(v) if float(v).is_integer() and abs(v) < 1e15 else v


def translate(xd: XDiagram, source: str, sub_file) -> Imported:
    """``sub_file(path)``: the file name a superblock at ``path`` is written to."""
    return _Translator(xd, source, sub_file).run()

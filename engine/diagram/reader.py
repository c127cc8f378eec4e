"""The diagram file: reading, checking its shape, and the immutable description it becomes.

A diagram is a YAML mapping::

    blocksim: 1                      # format version (required)
    title: Sampled sine through a delay
    context:                         # named parameters; numbers or expressions of earlier ones
      f: 5
      w: 2*pi*f
    blocks:                          # name -> type and parameters
      src:   {type: sine, amplitude: 1, frequency: w, phase: 0.5}
      clk:   {type: clock, period: 1e-3, offset: 0}
      hold:  {type: samphold}
      delay: {type: time_delay, delay: 0.01, initial: 0}
    links:                           # output port -> one or more input ports
      - src.y -> hold.u
      - hold.y -> delay.u
    events:                          # activation links, clock -> blocks (event ports)
      - clk -> hold
    solver: {method: auto, rtol: 1e-6, atol: 1e-6, max_step: 1e-2, final_time: 1}
    record:                          # what is kept, and under which names
      on: clk                        # or `every: 1e-3`, or nothing: every solver step and event
      signals: {y: delay.y}

Reading produces a :class:`Diagram`: frozen, with every value still as written (expressions
are evaluated by the compile step, against the context after ``--set`` overrides), and with the
line of every piece so that later errors can point at it.
"""
from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass, field, replace
from blocksim.engine.frozen import FrozenDict
from typing import Any, Mapping

from blocksim.engine.errors import DiagramError, ProblemList, Where
from blocksim.engine.diagram.yamlio import LMap, LSeq, colon_hint, load_yaml

FORMAT_VERSION = 1
TOP_KEYS = ("blocksim", "title", "description", "subsystem", "plugins", "library", "context",
            "blocks", "links", "events", "solver", "record", "figures")
SUBSYSTEM_KEYS = ("doc", "category", "parameters", "inputs", "outputs", "event_inputs",
                  "event_outputs")
SUB_PARAM_KEYS = ("default", "doc", "unit")
SOLVER_KEYS = ("method", "rtol", "atol", "max_step", "first_step", "step", "final_time",
               "start_time", "time_tolerance", "chatter_window", "chatter_count", "semantics",
               "max_steps", "max_wall_time")
RECORD_KEYS = ("on", "every", "signals", "decimate")

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class SubParam:
    """A parameter a subsystem file declares (its "mask"): a default (raw) and a description."""

    name: str
    default: Any                       # raw value (number, list, expression text) or REQUIRED
    doc: str
    unit: str
    line: int | None

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass(frozen=True)
class SubPort:
    """A port of a subsystem: an input maps to one or more inner inputs, an output to one inner
    output (``refs`` has one element); event ports likewise."""

    name: str
    refs: tuple["PortRef", ...]
    doc: str
    line: int | None


@dataclass(frozen=True)
class SubsystemSpec:
    """The ``subsystem:`` section: what a diagram file offers when used as a block."""

    doc: str
    category: str
    parameters: tuple[SubParam, ...]
    inputs: tuple[SubPort, ...]
    outputs: tuple[SubPort, ...]
    event_inputs: tuple[SubPort, ...]
    event_outputs: tuple[SubPort, ...]
    line: int | None

    def param(self, name: str) -> SubParam | None:
        return next((q for q in self.parameters if q.name == name), None)


REQUIRED = type("REQUIRED", (), {"__repr__": lambda self: "REQUIRED"})()


@dataclass(frozen=True)
class PortRef:
    """``block.port`` as written; ``port`` is None when only the block was named."""

    block: str
    port: str | None
    line: int | None

    def __str__(self) -> str:
        return self.block if self.port is None else f"{self.block}.{self.port}"


@dataclass(frozen=True)
class BlockSpec:
    name: str
    type: str
    params: Mapping[str, Any]          # raw values (numbers, expression texts, lists)
    line: int | None
    param_lines: Mapping[str, int]


@dataclass(frozen=True)
class LinkSpec:
    src: PortRef
    dsts: tuple[PortRef, ...]
    line: int | None


@dataclass(frozen=True)
class Diagram:
    """A diagram as read from a file: immutable, values unevaluated, lines remembered."""

    path: str | None
    source_hash: str
    title: str
    context: Mapping[str, Any]
    context_lines: Mapping[str, int]
    blocks: tuple[BlockSpec, ...]
    links: tuple[LinkSpec, ...]
    events: tuple[LinkSpec, ...]
    solver: Mapping[str, Any]
    solver_lines: Mapping[str, int]
    record_mode: Mapping[str, Any]
    record: tuple[tuple[str, PortRef], ...]
    record_line: int | None = None
    #: recorded name -> the clock it is sampled on (``{from: a.y, on: clk}``), if not all
    record_clocks: Mapping[str, str] = field(default_factory=lambda: FrozenDict({}))
    overrides: Mapping[str, Any] = field(default_factory=lambda: FrozenDict({}))
    #: how messages name where the overrides came from: ``--set`` (the command line) or
    #: ``set=`` (the Python API)
    overrides_from: str = "--set"
    #: the ``figures:`` section as written (checked by the compile step, engine/figures.py)
    figures: Mapping[str, Any] = field(default_factory=lambda: FrozenDict({}))
    figure_lines: Mapping[str, int] = field(default_factory=lambda: FrozenDict({}))
    #: the ``subsystem:`` section (ports and parameters offered when used as a block), or None
    subsystem: SubsystemSpec | None = None
    #: ``plugins:``: Python files (as written, relative to this file) and their lines
    plugins: tuple[tuple[str, int | None], ...] = ()
    #: ``library:``: folders searched for subsystems named by type (as written) and their lines
    library: tuple[tuple[str, int | None], ...] = ()

    @property
    def folder(self) -> str:
        """The folder relative paths in this file are taken from."""
        if self.path and not self.path.startswith("<"):
            return os.path.dirname(os.path.abspath(self.path))
        return os.getcwd()

    def where(self, line: int | None = None, block: str | None = None,
              port: str | None = None) -> Where:
        return Where(self.path, line, block, port)

    def block(self, name: str) -> BlockSpec | None:
        for b in self.blocks:
            if b.name == name:
                return b
        return None

    def with_overrides(self, overrides: Mapping[str, Any] | None = None,
                       solver: Mapping[str, Any] | None = None,
                       given_by: str | None = None) -> "Diagram":
        """A new diagram whose context entries (and solver settings) are replaced
        (``given_by``: ``--set`` or ``set=``, for messages)."""
        new_over = dict(self.overrides)
        new_over.update(overrides or {})
        new_solver = dict(self.solver)
        given = {k: v for k, v in (solver or {}).items() if v is not None}
        new_solver.update(given)
        # a setting given on the command line has no line in the file
        lines = {k: v for k, v in self.solver_lines.items() if k not in given}
        return replace(self, overrides=FrozenDict(new_over),
                       overrides_from=given_by or self.overrides_from,
                       solver=FrozenDict(new_solver),
                       solver_lines=FrozenDict(lines))


def load(path: str | os.PathLike) -> Diagram:
    """Read and shape-check a diagram file. Raises :class:`DiagramError` listing all problems."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise DiagramError([_problem(path, None, f"cannot read the file: {exc.strerror}")])
    except UnicodeDecodeError as exc:
        raise DiagramError([_problem(path, None, f"cannot read the file: not UTF-8 text (byte "
                                                 f"0x{exc.object[exc.start]:02x} at position "
                                                 f"{exc.start})")]) from None
    return loads(text, path)


def _problem(path, line, msg):
    from blocksim.engine.errors import Problem
    return Problem(Where(path, line), msg)


def loads(text: str, path: str | None = "<string>") -> Diagram:
    """Read a diagram from YAML text (``path`` is used in messages). Every section is read
    and every problem collected before :class:`DiagramError` lists them all."""
    data = load_yaml(text, path)
    if not isinstance(data, LMap):
        raise DiagramError([_problem(path, getattr(data, "line", 1),
                                     "a diagram must be a YAML mapping with 'blocksim', "
                                     "'blocks', 'links', ...")])
    probs = ProblemList()
    _check_sections(data, path, probs)
    context, context_lines = _read_context(data, path, probs)
    blocks = _read_blocks(data, path, probs)
    links = _read_links(data, "links", path, probs)
    events = _read_links(data, "events", path, probs)
    solver, solver_lines = _read_solver(data, path, probs)
    rec = _read_record(data, path, probs)
    figs = _read_figures(data, path, probs)
    subsystem = _read_subsystem(data, path, probs)
    plugins = _read_paths(data, "plugins", path, probs, ".py")
    library = _read_paths(data, "library", path, probs, None)
    title = data.get("title") or (os.path.splitext(os.path.basename(path))[0] if path
                                  else "diagram")
    probs.raise_if_any()
    return Diagram(
        path=path, source_hash=hashlib.sha256(text.encode()).hexdigest(), title=str(title),
        context=FrozenDict(context), context_lines=FrozenDict(context_lines),
        blocks=tuple(blocks), links=tuple(links), events=tuple(events),
        solver=FrozenDict(solver), solver_lines=FrozenDict(solver_lines),
        record_mode=FrozenDict(rec.mode), record=tuple(rec.signals),
        record_line=rec.line, record_clocks=FrozenDict(rec.clocks),
        figures=FrozenDict({k: _freeze(v) for k, v in figs.items()}),
        figure_lines=FrozenDict({k: figs.line_of(k) for k in figs}),
        subsystem=subsystem, plugins=plugins, library=library)


def _check_sections(data: LMap, path, probs: ProblemList) -> None:
    """Known top-level sections, and the format version."""
    for k in data:
        if k not in TOP_KEYS:
            probs.add(Where(path, data.line_of(k)), f"unknown section '{k}'" + _near(k, TOP_KEYS)
                      + f"; sections are: {', '.join(TOP_KEYS)}")
    version = data.get("blocksim")
    if version is None:
        probs.add(Where(path, data.line), f"missing format version: add 'blocksim: "
                                          f"{FORMAT_VERSION}' at the top")
    elif isinstance(version, bool) or version != FORMAT_VERSION:
        probs.add(Where(path, data.line_of("blocksim")),
                  f"format version {version!r} is not supported (this blocksim reads "
                  f"version {FORMAT_VERSION})")


def _read_context(data: LMap, path, probs: ProblemList) -> tuple[dict, dict]:
    """The context: name -> value as written, and name -> line."""
    ctx_raw = data.get("context") or LMap()
    context, context_lines = {}, {}
    if not isinstance(ctx_raw, LMap):
        probs.add(Where(path, data.line_of("context")),
                  "'context' must be a mapping of name: value")
        return context, context_lines
    for k, v in ctx_raw.items():
        if not isinstance(k, str) or not _NAME.match(k):
            probs.add(Where(path, ctx_raw.line_of(k)), f"context name {k!r} is not a valid name "
                                                       "(letters, digits, _; not starting with a "
                                                       "digit)")
            continue
        if isinstance(v, (LMap,)) or v is None:
            probs.add(Where(path, ctx_raw.line_of(k)), f"context '{k}' must be a number, a list "
                                                       "or an expression")
            continue
        context[k] = _freeze(v)
        context_lines[k] = ctx_raw.line_of(k)
    return context, context_lines


def _read_blocks(data: LMap, path, probs: ProblemList) -> list[BlockSpec]:
    """The blocks, each with its type, parameters as written and their lines."""
    W = lambda line=None, block=None: Where(path, line, block)  # noqa: E731
    blocks_raw = data.get("blocks")
    blocks: list[BlockSpec] = []
    if blocks_raw is None:
        probs.add(W(data.line), "missing section 'blocks'")
        return blocks
    if not isinstance(blocks_raw, LMap):
        probs.add(W(data.line_of("blocks")), "'blocks' must be a mapping of name: {type: ..., "
                                             "parameters...}")
        return blocks
    for name, spec in blocks_raw.items():
        line = blocks_raw.line_of(name)
        if not isinstance(name, str) or not _NAME.match(name):
            probs.add(W(line), f"block name {name!r} is not a valid name (letters, digits, "
                               "_; not starting with a digit)" + colon_hint(name, spec))
            continue
        if isinstance(spec, str):
            spec_map = LMap(type=spec)
            spec_map.line = line
            spec_map.lines["type"] = line
            spec = spec_map
        if not isinstance(spec, LMap):
            probs.add(W(line, name), "a block must be a mapping with 'type' and its "
                                     "parameters")
            continue
        btype = spec.get("type")
        if not isinstance(btype, str):
            hint = "".join(colon_hint(k) for k in spec if str(k).startswith("type:"))
            probs.add(W(spec.line_of("type") if "type" in spec else line, name),
                      "missing 'type' (the block's kind from the palette, e.g. gain)" + hint)
            continue
        params = {k: _freeze(v) for k, v in spec.items() if k != "type"}
        plines = {k: spec.line_of(k) for k in params}
        blocks.append(BlockSpec(name, btype, FrozenDict(params), line,
                                FrozenDict(plines)))
    return blocks


def _read_solver(data: LMap, path, probs: ProblemList) -> tuple[dict, dict]:
    """The solver settings as written, and their lines."""
    solver_raw = data.get("solver") or LMap()
    solver, solver_lines = {}, {}
    if not isinstance(solver_raw, LMap):
        probs.add(Where(path, data.line_of("solver")), "'solver' must be a mapping (method, "
                                                       "rtol, atol, max_step, final_time, ...)")
        return solver, solver_lines
    for k, v in solver_raw.items():
        if k not in SOLVER_KEYS:
            probs.add(Where(path, solver_raw.line_of(k)), f"unknown solver setting '{k}'" +
                      _near(k, SOLVER_KEYS) + f"; settings are: {', '.join(SOLVER_KEYS)}")
            continue
        solver[k] = _freeze(v)
        solver_lines[k] = solver_raw.line_of(k)
    return solver, solver_lines


@dataclass
class _Record:
    """The ``record:`` section as read: the signals (name, port), the mode (``on``,
    ``every``, ``decimate``), the signals that have a clock of their own, its line."""
    signals: list = field(default_factory=list)
    mode: dict = field(default_factory=dict)
    clocks: dict = field(default_factory=dict)
    line: int | None = None


def _read_record(data: LMap, path, probs: ProblemList) -> _Record:
    W = lambda line=None: Where(path, line)  # noqa: E731
    rec_raw = data.get("record") or LMap()
    if isinstance(rec_raw, LSeq):  # short form: a list of block.port (named as written)
        r2 = LMap(signals=LMap({str(v): v for v in rec_raw}))
        r2.line = rec_raw.line
        r2["signals"].lines = {str(v): rec_raw.line_of(i) for i, v in enumerate(rec_raw)}
        rec_raw = r2
    rec = _Record(line=getattr(rec_raw, "line", None))
    if not isinstance(rec_raw, LMap):
        probs.add(W(data.line_of("record")), "'record' must be a mapping with 'signals' "
                                             "(name: block.port) and optionally 'on' or 'every'")
        return rec
    for k, v in rec_raw.items():
        if k not in RECORD_KEYS:
            probs.add(W(rec_raw.line_of(k)), f"unknown record setting '{k}'" +
                      _near(k, RECORD_KEYS))
        elif k != "signals":
            rec.mode[k] = _freeze(v)
    if "on" in rec.mode and "every" in rec.mode:
        probs.add(W(rec_raw.line_of("every")), "record: give either 'on' (a clock) or "
                                               "'every' (a sample period), not both")
    sig = rec_raw.get("signals") or LMap()
    if isinstance(sig, LSeq):
        s2 = LMap({str(v): v for v in sig})
        s2.lines = {str(v): sig.line_of(i) for i, v in enumerate(sig)}
        sig = s2
    if not isinstance(sig, LMap):
        probs.add(W(rec_raw.line_of("signals")), "record signals must be a mapping "
                                                 "name: block.port")
        return rec
    for rname, ref in sig.items():
        rl = sig.line_of(rname)
        if not isinstance(rname, str) or not rname.strip():
            probs.add(W(rl), f"recorded name {rname!r} must be text")
            continue
        if rname == "t":
            probs.add(W(rl), "'t' is reserved for the time column; pick another name")
            continue
        if isinstance(ref, LMap):        # {from: block.port, on: clock}
            bad = [k for k in ref if k not in ("from", "on")]
            if bad or "from" not in ref:
                probs.add(W(rl), f"recorded signal '{rname}': give {{from: block.port, "
                                 "on: clock}} (on: optional)")
                continue
            if "on" in ref:
                if not isinstance(ref["on"], str):
                    probs.add(W(rl), f"recorded signal '{rname}': 'on' must name a clock")
                    continue
                rec.clocks[rname] = ref["on"]
            ref = ref["from"]
        pr = _parse_ref(ref, rl, path, probs)
        if pr is not None:
            rec.signals.append((rname, pr))
    return rec


def _read_figures(data: LMap, path, probs: ProblemList) -> LMap:
    figs = data.get("figures") or LMap()
    if not isinstance(figs, LMap):
        probs.add(Where(path, data.line_of("figures")), "'figures' must be a mapping name: "
                                                        "{title, panels, ...}")
        return LMap()
    return figs


def _read_paths(data: LMap, key: str, path, probs: ProblemList, ext: str | None):
    raw = data.get(key)
    if raw is None:
        return ()
    if isinstance(raw, str):
        raw2 = LSeq([raw])
        raw2.line = data.line_of(key)
        raw2.lines = [data.line_of(key)]
        raw = raw2
    if not isinstance(raw, LSeq):
        probs.add(Where(path, data.line_of(key)), f"'{key}' must be a list of paths")
        return ()
    out = []
    for i, v in enumerate(raw):
        line = raw.line_of(i)
        if not isinstance(v, str) or not v.strip():
            probs.add(Where(path, line), f"{key}: {v!r} is not a path")
            continue
        if ext and not v.endswith(ext):
            probs.add(Where(path, line), f"{key}: '{v}' must be a {ext} file")
            continue
        out.append((v.strip(), line))
    return tuple(out)


def _read_subsystem(data: LMap, path, probs: ProblemList) -> SubsystemSpec | None:
    raw = data.get("subsystem")
    if raw is None:
        return None
    line = data.line_of("subsystem")
    if not isinstance(raw, LMap):
        probs.add(Where(path, line), "'subsystem' must be a mapping with 'parameters', "
                                     "'inputs' and 'outputs'")
        return None
    for k in raw:
        if k not in SUBSYSTEM_KEYS:
            probs.add(Where(path, raw.line_of(k)), f"unknown subsystem setting '{k}'" +
                      _near(k, SUBSYSTEM_KEYS) + f"; settings are: {', '.join(SUBSYSTEM_KEYS)}")
    params = []
    praw = raw.get("parameters") or LMap()
    if not isinstance(praw, LMap):
        probs.add(Where(path, raw.line_of("parameters")),
                  "subsystem 'parameters' must be a mapping name: default (or name: "
                  "{default: ..., doc: ...})")
        praw = LMap()
    for name, v in praw.items():
        pl = praw.line_of(name)
        if not isinstance(name, str) or not _NAME.match(name):
            probs.add(Where(path, pl), f"parameter name {name!r} is not a valid name")
            continue
        doc, unit, default = "", "", v
        if isinstance(v, LMap):
            for k in v:
                if k not in SUB_PARAM_KEYS:
                    probs.add(Where(path, v.line_of(k)), f"parameter '{name}': unknown key "
                              f"'{k}'{_near(k, SUB_PARAM_KEYS)}; keys are: "
                              f"{', '.join(SUB_PARAM_KEYS)}")
            doc, unit = str(v.get("doc", "") or ""), str(v.get("unit", "") or "")
            default = v["default"] if "default" in v else REQUIRED
        if default is None:
            default = REQUIRED
        if isinstance(default, LMap):
            probs.add(Where(path, pl), f"parameter '{name}': the default must be a number, a "
                                       "list or an expression")
            continue
        params.append(SubParam(name, REQUIRED if default is REQUIRED else _freeze(default),
                               doc, unit, pl))

    def ports(key, kind):
        out = []
        r = raw.get(key) or LMap()
        if not isinstance(r, LMap):
            probs.add(Where(path, raw.line_of(key)), f"subsystem '{key}' must be a mapping "
                      f"port: inner port (or port: {{{'to' if kind == 'in' else 'from'}: ..., "
                      "doc: ...}})")
            return ()
        for name, v in r.items():
            pl = r.line_of(name)
            if not isinstance(name, str) or not _NAME.match(name):
                probs.add(Where(path, pl), f"port name {name!r} is not a valid name")
                continue
            doc = ""
            key2 = "to" if kind == "in" else "from"
            if isinstance(v, LMap):
                extra = set(v) - {key2, "doc"}
                if extra or key2 not in v:
                    probs.add(Where(path, pl), f"port '{name}': write {{{key2}: <inner port>, "
                                               "doc: ...}")
                    continue
                doc, v = str(v.get("doc") or ""), v[key2]
            if isinstance(v, str):
                items = [x for x in re.split(r"[,\s]+", v.strip().strip("[]")) if x]
            elif isinstance(v, LSeq):
                items = list(v)
            else:
                probs.add(Where(path, pl), f"port '{name}': {v!r} is not an inner port "
                                           "reference like block.port")
                continue
            refs = [r_ for r_ in (_parse_ref(x, pl, path, probs) for x in items) if r_]
            if not refs:
                probs.add(Where(path, pl), f"port '{name}' must name an inner port")
                continue
            if kind == "out" and len(refs) != 1:
                probs.add(Where(path, pl), f"output port '{name}' must name exactly one inner "
                                           "output")
                continue
            out.append(SubPort(name, tuple(refs), doc, pl))
        return tuple(out)

    ins, outs = ports("inputs", "in"), ports("outputs", "out")
    eins, eouts = ports("event_inputs", "in"), ports("event_outputs", "out")
    for group in ((ins, outs), (eins, eouts)):
        seen: dict[str, int | None] = {}
        for p_ in group[0] + group[1]:
            if p_.name in seen:
                probs.add(Where(path, p_.line), f"port name '{p_.name}' is used twice (also "
                                                f"line {seen[p_.name]})")
            seen[p_.name] = p_.line
    return SubsystemSpec(str(raw.get("doc") or ""), str(raw.get("category") or "library"),
                         tuple(params), ins, outs, eins, eouts, line)


_ARROW = re.compile(r"\s*->\s*")


def _read_links(data: LMap, key: str, path, probs: ProblemList) -> list[LinkSpec]:
    raw = data.get(key)
    out: list[LinkSpec] = []
    if raw is None:
        return out
    if not isinstance(raw, LSeq):
        probs.add(Where(path, data.line_of(key)),
                  f"'{key}' must be a list of 'from -> to' links")
        return out
    for i, item in enumerate(raw):
        line = raw.line_of(i)
        if isinstance(item, str):
            parts = _ARROW.split(item.strip())
            if len(parts) != 2 or not parts[0] or not parts[1]:
                probs.add(Where(path, line), f"link '{item}' must read 'block.port -> "
                                             "block.port' (several targets separated by commas)")
                continue
            src_txt, dst_txt = parts
            dst_list = [d for d in re.split(r"[,\s]+", dst_txt.strip().strip("[]")) if d]
        elif isinstance(item, LMap):
            extra = set(item) - {"from", "to"}
            if extra or "from" not in item or "to" not in item:
                probs.add(Where(path, line), "a link mapping needs exactly 'from' and 'to'")
                continue
            src_txt = item["from"]
            dst = item["to"]
            dst_list = list(dst) if isinstance(dst, LSeq) else [dst]
        else:
            probs.add(Where(path, line), f"link {item!r} must be text 'a.y -> b.u' or a "
                                         "mapping {from: a.y, to: [b.u, c.u]}")
            continue
        src = _parse_ref(src_txt, line, path, probs)
        dsts = [d for d in (_parse_ref(d, line, path, probs) for d in dst_list) if d]
        if src is not None and dsts:
            out.append(LinkSpec(src, tuple(dsts), line))
    return out


def _parse_ref(txt, line, path, probs: ProblemList) -> PortRef | None:
    if not isinstance(txt, str):
        probs.add(Where(path, line), f"{txt!r} is not a port reference like block.port")
        return None
    t = txt.strip()
    parts = t.split(".")
    if all(_NAME.match(p) for p in parts):
        # a scoped path: ``sub.inner.port`` is block ``sub.inner``, port ``port``; the compile
        # step also reads it as block ``sub.inner.port`` without port when that is a block
        if len(parts) == 1:
            return PortRef(parts[0], None, line)
        return PortRef(".".join(parts[:-1]), parts[-1], line)
    probs.add(Where(path, line), f"'{t}' is not a port reference like block.port "
                                 "(or sub.block.port inside a subsystem)")
    return None


def _freeze(v):
    if isinstance(v, LSeq):
        return tuple(_freeze(x) for x in v)
    if isinstance(v, LMap):
        return FrozenDict({k: _freeze(x) for k, x in v.items()})
    return v


def _near(name, options) -> str:
    import difflib
    close = difflib.get_close_matches(str(name), list(options), n=2, cutoff=0.6)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""

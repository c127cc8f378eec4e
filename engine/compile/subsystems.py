"""Subsystems (Xcos's masked superblocks), user Python blocks, and flattening them away.

A diagram file with a ``subsystem:`` section declares the ports and parameters it offers when
another diagram uses it as a block::

    subsystem:
      doc: Coulomb + viscous friction
      parameters:                        # the mask: name -> default (or {default, doc, unit})
        Fc: {default: 10, doc: Coulomb force, unit: N}
      inputs:  {qd: speed.u}             # port -> inner input(s)   (or {to: [a.u, b.u], doc})
      outputs: {Q: torque.y, F: law.y}   # port -> one inner output (or {from: law.y, doc})

and a parent uses it by path or by name (``type: ../lib/coulomb.yaml``, ``type: stribeck``).
The compile step calls :func:`flatten`, which replaces every subsystem instance by its blocks,
renamed with the instance's path (``tissue.law``), and rewrites every link, activation link and
recorded signal to leaf ports, so that the model holds leaf blocks only and a subsystem costs
nothing at run time.

Type resolution, for a block's ``type:`` in a file F (in this order):

1. ``file.py:Class`` (relative to F) or ``package.module:Class``: a user Python class;
2. a path ending in ``.yaml``/``.yml``: a subsystem file, relative to F;
3. a type of the palette, including the classes of F's ``plugins:`` (and its users' plugins);
4. ``name`` or ``folder/name``: the subsystem file ``name.yaml`` in the first folder of the
   search path that has one: F's ``library:`` folders (relative to F), then the search path of
   the file that uses F, then the folders of the environment variable ``BLOCKSIM_PATH``
   (separated by ``os.pathsep``), then the built-in library ``blocks/library/``.

Scoping. Inside a subsystem, expressions see its parameters and its own ``context:`` only,
never the parent's context: a parent passes values explicitly (``Fc: Fc_tissue``), evaluated in
the parent's scope. A ref ``a.b.c`` names port ``c`` of block ``a.b``; ``tissue.F`` is the port
``F`` of subsystem ``tissue`` (its inner output), and a path may reach inside a subsystem
(``tissue.law.y``), for recording say. A problem found inside a subsystem names the inner file
and line, and then the chain of uses: ``... (in subsystem 'tissue' (lib.yaml:12) used at
d.yaml:40)``.
"""
from __future__ import annotations

import difflib
import importlib.util
import os
import re
from dataclasses import dataclass, field
from typing import Any

from blocksim.engine.block.api import Block
from blocksim.engine.diagram.reader import Diagram, PortRef, SubPort, load
from blocksim.engine.errors import DiagramError, ExpressionError, ProblemList, Where
from blocksim.engine.block.registry import PluginError, Registry, load_class, load_plugin_file, plugin_classes

ENV_PATH = "BLOCKSIM_PATH"
SUBSYSTEM_EXTS = (".yaml", ".yml")
_LIB_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def builtin_library() -> str:
    """The folder of the subsystems shipped with blocksim (``blocks/library``)."""
    spec = importlib.util.find_spec("blocksim.blocks")     # locates the package without importing it
    if spec is not None and spec.submodule_search_locations:
        return os.path.join(list(spec.submodule_search_locations)[0], "library")
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "blocks", "library")


def show_path(path: str | None) -> str | None:
    """A path as messages show it: relative to the current folder when below it."""
    if not path or path.startswith("<"):
        return path
    try:
        rel = os.path.relpath(path)
    except ValueError:  # pragma: no cover - another drive on Windows
        return path
    return path if rel.startswith("..") else rel


# ---- where things come from ----------------------------------------------------------------
@dataclass(frozen=True)
class Use:
    """One subsystem instance: ``instance`` (its scoped name) of ``file``, used in
    ``parent_file`` at ``line``."""

    instance: str
    file: str | None
    parent_file: str | None
    line: int | None


@dataclass(frozen=True)
class Origin:
    """The file a piece of a flattened diagram comes from, and the chain of subsystem uses
    that brought it in (innermost first)."""

    file: str | None
    chain: tuple[Use, ...] = ()

    def where(self, line=None, block=None, port=None) -> Where:
        return Where(self.file, line, block, port)

    def note(self, line: int | None = None) -> str:
        """`` (in subsystem 'a' (a.yaml:3) used at top.yaml:7, ...)``, or ``""`` at the top."""
        if not self.chain:
            return ""
        parts = []
        for k, u in enumerate(self.chain):
            ln = line if k == 0 else self.chain[k - 1].line
            loc = f"{u.file}:{ln}" if ln else f"{u.file}"
            parts.append(f"in subsystem '{u.instance}' ({loc}) used at {u.parent_file}"
                         + (f":{u.line}" if u.line else ""))
        return " (" + ", ".join(parts) + ")"

    def add(self, probs: ProblemList, line, msg, block=None, port=None) -> None:
        probs.add(self.where(line, block, port), msg + self.note(line))


@dataclass(frozen=True)
class FRef:
    """A leaf port after flattening: ``block`` is the scoped name; ``line``/``origin`` say
    where the reference was written (for problems about its port)."""

    block: str
    port: str | None
    line: int | None
    origin: Origin

    def __str__(self) -> str:
        return self.block if self.port is None else f"{self.block}.{self.port}"


@dataclass
class FlatBlock:
    name: str                    # scoped name, e.g. "tissue.law"
    spec: Any                    # the BlockSpec as written (local name)
    cls: type[Block]
    origin: Origin
    scope: dict                  # evaluated names its parameters may use
    failed: set                  # names of the scope that could not be evaluated
    plugin: str | None = None    # file of a user class, for messages


@dataclass
class FlatLink:
    src: FRef | None             # None: the source had a problem (already reported)
    dsts: tuple[FRef, ...]
    line: int | None
    origin: Origin

    def __str__(self) -> str:
        return f"{self.src} -> {', '.join(map(str, self.dsts))}"


@dataclass
class Flat:
    """A diagram with its subsystems expanded: leaf blocks, links between leaf ports."""

    blocks: list[FlatBlock] = field(default_factory=list)
    links: list[FlatLink] = field(default_factory=list)
    events: list[FlatLink] = field(default_factory=list)
    record: list[tuple[str, FRef]] = field(default_factory=list)
    #: leaf inputs (scoped block, port or None) whose missing driver is already reported
    attempted: set = field(default_factory=set)
    attempted_ev: set = field(default_factory=set)
    #: scoped names of blocks that exist but could not be built (no further messages)
    failed: set = field(default_factory=set)
    #: scoped block name -> scoped names of the subsystems it sits in (for scopes' names)
    prefix: dict = field(default_factory=dict)


# ---- subsystem instances -------------------------------------------------------------------
@dataclass
class _Sub:
    name: str                           # scoped instance name
    diagram: Diagram
    table: dict                         # inner local name -> entry
    origin: Origin                      # of the inner file
    maps: dict                          # kind -> port name -> list[FRef] | None (broken)
    driven: set = field(default_factory=set)    # (kind, port) driven by the parent


_KIND_PORTS = {"in": "inputs", "out": "outputs", "evin": "event_inputs",
               "evout": "event_outputs"}
_KIND_TEXT = {"in": "input", "out": "output", "evin": "event input", "evout": "event output"}

_SUB_CACHE: dict[tuple[str, float], Diagram] = {}
#: subsystems that exist only in memory (an Xcos file's superblocks, engine/xcos), by path
_VIRTUAL: dict[str, Diagram] = {}


def register_virtual(path: str, d: Diagram) -> None:
    """Make ``path`` (a name no real file has, e.g. ``model.zcos#super1.yaml``) read as
    ``d``: the importer's superblocks, which have no file of their own."""
    _VIRTUAL[os.path.abspath(path)] = d


def load_subsystem(path: str) -> Diagram:
    """Read a subsystem file once per version (a Diagram is immutable, so it can be shared)."""
    path = os.path.abspath(path)
    if path in _VIRTUAL:
        return _VIRTUAL[path]
    try:
        key = (path, os.stat(path).st_mtime)
    except OSError:
        return load(path)        # raises the DiagramError "cannot read the file"
    d = _SUB_CACHE.get(key)
    if d is None:
        d = load(show_path(path))
        _SUB_CACHE[key] = d
    return d


def default_search_path() -> tuple[str, ...]:
    """``BLOCKSIM_PATH``'s folders, then the built-in library."""
    env = tuple(os.path.abspath(p) for p in os.environ.get(ENV_PATH, "").split(os.pathsep) if p)
    return env + (builtin_library(),)


def search_path(d: Diagram, inherited: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Where ``d`` looks for subsystems named by type (see the module docstring)."""
    own = tuple(os.path.abspath(os.path.join(d.folder, p)) for p, _ in d.library)
    return own + (inherited or default_search_path())


def find_in_library(name: str, path: tuple[str, ...]) -> str | None:
    if not _LIB_NAME.match(name):
        return None
    for folder in path:
        for ext in SUBSYSTEM_EXTS:
            cand = os.path.join(folder, *name.split("/")) + ext
            if os.path.isfile(cand):
                return cand
    return None


def library_names(path: tuple[str, ...]) -> list[str]:
    """Every subsystem name the search path offers (``name`` or ``folder/name``)."""
    names = []
    for folder in path:
        if not os.path.isdir(folder):
            continue
        for root, _, files in os.walk(folder):
            for f in sorted(files):
                stem, ext = os.path.splitext(f)
                if ext in SUBSYSTEM_EXTS:
                    rel = os.path.relpath(os.path.join(root, stem), folder)
                    n = rel.replace(os.sep, "/")
                    if _LIB_NAME.match(n) and n not in names:
                        names.append(n)
    return names


def file_registry(d: Diagram, parent: Registry, origin: Origin, probs: ProblemList) -> Registry:
    """``parent`` plus the block classes of ``d``'s ``plugins:`` files."""
    if not d.plugins:
        return parent
    reg = parent.copy()
    reg.broken_plugins = list(getattr(parent, "broken_plugins", []))
    for rel, line in d.plugins:
        path = os.path.abspath(os.path.join(d.folder, rel))
        try:
            mod = load_plugin_file(path)
            for cls in plugin_classes(mod, show_path(path)):
                reg.add_plugin(cls, show_path(path))
        except PluginError as exc:
            origin.add(probs, line, f"plugins: {exc}")
            reg.broken_plugins.append(path)
    return reg


# ---- flattening ----------------------------------------------------------------------------
def flatten(diagram: Diagram, context: dict, failed: set, registry: Registry,
            probs: ProblemList) -> Flat:
    """Expand every subsystem of ``diagram`` (whose evaluated context is ``context``)."""
    flat = Flat()
    origin = Origin(diagram.path)
    top_path = os.path.abspath(diagram.path) if diagram.path and \
        not diagram.path.startswith("<") else None
    table, maps = _expand(diagram, "", context, failed, registry, search_path(diagram),
                          origin, (top_path,) if top_path else (), flat, probs)
    if diagram.subsystem is not None:      # a subsystem run on its own: inputs held at 0
        for sp in diagram.subsystem.inputs:
            name = f"{sp.name}@input"
            flat.blocks.append(FlatBlock(name, _StandaloneSpec(name, sp.line), ZeroInput,
                                         origin, {}, set()))
            dsts = maps["in"].get(sp.name)
            if dsts:
                flat.links.append(FlatLink(FRef(name, "y", sp.line, origin), tuple(dsts),
                                           sp.line, origin))
    return flat


@dataclass(frozen=True)
class _StandaloneSpec:
    name: str
    line: int | None
    type: str = "subsystem_input"
    params: Any = field(default_factory=dict)
    param_lines: Any = field(default_factory=dict)


class ZeroInput(Block):
    """The input of a subsystem validated or run on its own: a constant 0 (size 1)."""

    type_name = "subsystem_input"
    category = "internal"

    def setup(self, p):
        self.add_output("y", size=1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = 0.0


def _expand(d: Diagram, prefix: str, scope: dict, failed: set, parent_reg: Registry,
            spath: tuple[str, ...], origin: Origin, stack: tuple[str, ...], flat: Flat,
            probs: ProblemList) -> dict:
    """Add ``d``'s blocks (names prefixed), links and records to ``flat``; return its table
    local name -> ("leaf", scoped name) | ("sub", _Sub) | ("failed", None)."""
    reg = file_registry(d, parent_reg, origin, probs)
    table: dict[str, tuple[str, Any]] = {}
    subs: list[tuple[Any, _Sub]] = []
    for spec in d.blocks:
        if spec.name in table:    # only possible for diagrams built in code
            origin.add(probs, spec.line, "duplicate block name", spec.name)
            continue
        scoped = prefix + spec.name
        kind, obj, plugin = _resolve_type(spec, d, reg, spath, origin, probs)
        if kind == "leaf":
            table[spec.name] = ("leaf", scoped)
            flat.blocks.append(FlatBlock(scoped, spec, obj, origin, scope, failed, plugin))
            flat.prefix[scoped] = prefix
            continue
        if kind == "sub":
            sub = _instantiate(spec, obj, scoped, d, scope, failed, reg, spath, origin, stack,
                               flat, probs)
            if sub is not None:
                table[spec.name] = ("sub", sub)
                subs.append((spec, sub))
                continue
        table[spec.name] = ("failed", None)
        flat.failed.add(scoped)

    for links, kinds, out in ((d.links, ("out", "in"), flat.links),
                              (d.events, ("evout", "evin"), flat.events)):
        for link in links:
            src = _resolve(table, link.src, kinds[0], origin, probs)
            dsts = []
            for ref in link.dsts:
                r = _resolve(table, ref, kinds[1], origin, probs)
                if r:
                    dsts.extend(r)
            if src is not None and len(src) != 1:   # pragma: no cover - outputs map to one
                src = None
            if dsts:
                out.append(FlatLink(src[0] if src else None, tuple(dsts), link.line, origin))

    maps = {k: {} for k in _KIND_PORTS}
    if d.subsystem is not None:       # this file's own ports -> leaf ports
        for kind, attr in _KIND_PORTS.items():
            for sp in getattr(d.subsystem, attr):
                maps[kind][sp.name] = _port_targets(table, sp, kind, origin, probs)

    # subsystem ports nobody drives: one message at the use, not one per inner input
    for spec, sub in subs:
        sd = sub.diagram.subsystem
        for kind, ports, attempted in (("in", sd.inputs, flat.attempted),
                                       ("evin", sd.event_inputs, flat.attempted_ev)):
            for sp in ports:
                if (kind, sp.name) in sub.driven:
                    continue
                targets = sub.maps[kind].get(sp.name) or []
                attempted.update((r.block, r.port) for r in targets)
                if kind == "in":
                    origin.add(probs, spec.line, f"input '{sp.name}' of subsystem "
                               f"'{spec.name}' is not connected (add a link '... -> "
                               f"{spec.name}.{sp.name}')", prefix + spec.name, sp.name)
                else:
                    origin.add(probs, spec.line, f"event input '{sp.name}' of subsystem "
                               f"'{spec.name}' is not activated (add an event link "
                               f"'clock -> {spec.name}.{sp.name}' under 'events:')",
                               prefix + spec.name, sp.name)

    for rname, ref in d.record:
        r = _resolve(table, ref, "out", origin, probs)
        if r:
            flat.record.append((prefix + rname, r[0]))
    return table, maps


def _resolve_type(spec, d: Diagram, reg: Registry, spath, origin: Origin, probs):
    """-> ("leaf", class, plugin file) | ("sub", path, None) | (None, None, None)."""
    t = spec.type
    if ":" in t:
        try:
            cls, where = load_class(t, d.folder)
        except PluginError as exc:
            origin.add(probs, spec.param_lines.get("type", spec.line), f"type '{t}': {exc}",
                       spec.name)
            return None, None, None
        return "leaf", cls, show_path(where)
    if t.endswith(SUBSYSTEM_EXTS):
        return "sub", os.path.abspath(os.path.join(d.folder, t)), None
    cls = reg.get(t)
    if cls is not None and getattr(cls, "subsystem_file", None):
        return "sub", os.path.abspath(cls.subsystem_file), None
    if cls is not None:
        origin_ = reg.origin.get(t, "")
        return "leaf", cls, origin_ if origin_.endswith(".py") else None
    path = find_in_library(t, spath)
    if path is not None:
        return "sub", path, None
    if getattr(reg, "broken_plugins", None):
        return None, None, None     # probably defined by the plugin that failed (reported)
    close = reg.suggest(t) + difflib.get_close_matches(t, library_names(spath), n=3,
                                                        cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close[:3])}?" if close else \
        "; `blocksim blocks` lists the palette"
    note = "".join(f"; note: {e}" for e in reg.load_errors)
    origin.add(probs, spec.line, f"unknown block type '{t}'{hint}{note}", spec.name)
    return None, None, None


def _instantiate(spec, path: str, scoped: str, parent: Diagram, pscope: dict, pfailed: set,
                 reg: Registry, spath, porigin: Origin, stack, flat: Flat, probs) -> _Sub | None:
    from blocksim.engine.compile.values import _compile_value, _names_used, evaluate_entries

    if path in stack:
        cycle = " -> ".join(show_path(p) for p in stack[stack.index(path):] + (path,))
        porigin.add(probs, spec.line, f"subsystem files use each other in a circle: {cycle}",
                    spec.name)
        return None
    try:
        d = load_subsystem(path)
    except DiagramError as exc:
        for p in exc.problems:
            use = Use(scoped, p.where.file, porigin.file, spec.line)
            probs.add(p.where, p.message + Origin(p.where.file, (use,) + porigin.chain)
                      .note(p.where.line))
        return None
    sd = d.subsystem
    if sd is None:
        porigin.add(probs, spec.line, f"'{spec.type}' ({show_path(path)}) is a diagram, not a "
                    "subsystem: add a 'subsystem:' section declaring its inputs, outputs and "
                    "parameters", spec.name)
        return None
    origin = Origin(d.path, (Use(scoped, d.path, porigin.file, spec.line),) + porigin.chain)

    # bind the parameters: values written at the use, evaluated in the parent's scope
    ok = True
    raw: dict[str, Any] = {}
    lines: dict[str, Any] = {}
    declared = [q.name for q in sd.parameters]
    for k, v in spec.params.items():
        line = spec.param_lines.get(k, spec.line)
        if k not in declared:
            close = difflib.get_close_matches(k, declared, n=2, cutoff=0.5)
            hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
            porigin.add(probs, line, f"unknown parameter '{k}' for subsystem '{spec.type}'"
                        f"{hint}; its parameters are: {', '.join(declared) or 'none'}",
                        spec.name)
            ok = False
            continue
        if _names_used(v) & pfailed:
            ok = False
            continue
        try:
            fn, _ = _compile_value(v, set(pscope))
            val = fn(pscope)
        except (ExpressionError, ValueError, TypeError, ArithmeticError) as exc:
            porigin.add(probs, line, f"parameter '{k}': {exc}", spec.name)
            ok = False
            continue
        raw[k] = _as_raw(val)
        lines[k] = ("use", line)
    for q in sd.parameters:
        if q.name in raw or q.name in spec.params:
            continue
        if q.required:
            porigin.add(probs, spec.line, f"missing parameter '{q.name}' of subsystem "
                        f"'{spec.type}'" + (f" ({q.doc})" if q.doc else ""), spec.name)
            ok = False
            continue
        raw[q.name] = q.default
        lines[q.name] = ("def", q.line)
    if not ok:
        return None
    for k, v in d.context.items():
        if k in raw or k in declared:
            origin.add(probs, d.context_lines.get(k), f"context '{k}' has the name of a "
                       "parameter of the subsystem")
            continue
        raw[k] = v
        lines[k] = ("ctx", d.context_lines.get(k))

    def add(k, msg):
        kind, line = lines.get(k, ("ctx", None))
        if kind == "use":
            porigin.add(probs, line, msg, spec.name)
        else:
            origin.add(probs, line, msg)

    def label(k):
        return "context" if lines.get(k, ("ctx",))[0] == "ctx" else "parameter"

    failed: set[str] = set()
    scope = evaluate_entries(raw, add, failed, label)
    table, maps = _expand(d, scoped + ".", scope, failed, reg, search_path(d, spath), origin,
                          stack + (path,), flat, probs)
    return _Sub(scoped, d, table, origin, maps)


def _as_raw(v):
    """An evaluated value as an entry the scope evaluation accepts again."""
    if isinstance(v, list):
        return tuple(_as_raw(x) for x in v)
    return v


def _port_targets(table, sp: SubPort, kind: str, origin: Origin, probs) -> list[FRef] | None:
    out: list[FRef] = []
    for ref in sp.refs:
        r = _resolve(table, ref, kind, origin, probs)
        if r is None:
            return None
        out.extend(r)
    return out


def _resolve(table: dict, ref: PortRef, kind: str, origin: Origin, probs,
             parts: list[str] | None = None, text: str | None = None) -> list[FRef] | None:
    """A reference written in one file -> the leaf ports it means (None: reported, or a
    failed block). ``kind``: "in", "out", "evin", "evout"."""
    if parts is None:
        parts = ref.block.split(".") + ([ref.port] if ref.port is not None else [])
        text = str(ref)
    name, rest = parts[0], parts[1:]
    ent = table.get(name)
    if ent is None:
        close = difflib.get_close_matches(name, list(table), n=3, cutoff=0.5)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        origin.add(probs, ref.line, f"'{text}': no block named '{name}'{hint}")
        return None
    tag, obj = ent
    if tag == "failed":
        return None
    if tag == "leaf":
        if len(rest) > 1:
            origin.add(probs, ref.line, f"'{text}': block '{name}' is not a subsystem")
            return None
        return [FRef(obj, rest[0] if rest else None, ref.line, origin)]
    sub: _Sub = obj
    ports = getattr(sub.diagram.subsystem, _KIND_PORTS[kind])
    pnames = [p.name for p in ports]
    if not rest:
        if len(ports) != 1:
            what = _KIND_TEXT[kind]
            msg = f"has no {what} port" if not ports else \
                f"has several {what} ports ({', '.join(pnames)}): write {name}.<port>"
            origin.add(probs, ref.line, f"subsystem {msg}", name)
            return None
        rest = [pnames[0]]
    if len(rest) == 1 and rest[0] in pnames:
        if kind in ("in", "evin"):
            sub.driven.add((kind, rest[0]))
        targets = sub.maps[kind].get(rest[0])
        return None if targets is None else list(targets)
    if rest[0] in sub.table and (len(rest) > 1 or rest[0] not in pnames):
        inner = _resolve(sub.table, ref, kind, origin, probs, rest, text)
        return inner
    what = _KIND_TEXT[kind]
    close = difflib.get_close_matches(rest[0], pnames, n=2, cutoff=0.5)
    hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
    origin.add(probs, ref.line, f"no {what} port '{rest[0]}' on subsystem "
               f"'{name}' ({show_path(sub.diagram.path)}); {hint}its {what} ports are: "
               f"{', '.join(pnames) or 'none'}", name, rest[0])
    return None

"""The palette: every installed block type, the subsystems of the library folders, and a
diagram's own plugins.

The engine does not import the concrete blocks: blocksim's palette (``blocksim.blocks``) is
found like any other, through the ``blocksim.blocks`` entry point group, and imported by name
only when the package metadata is missing (a bare checkout).
"""
from __future__ import annotations

import importlib
import os
import re
from importlib import metadata

from blocksim.engine.block.api import REQUIRED, Block, Param
from blocksim.engine.block.registry import (ENTRY_POINT_GROUP, PluginError, Registry,
                                            class_problem, classes_in, load_class,
                                            trusted_roots)
from blocksim.engine.diagram.reader import Diagram, load
from blocksim.engine.errors import DiagramError, ProblemList
from blocksim.engine.compile.subsystems import Origin, builtin_library, default_search_path, file_registry, find_in_library, library_names, load_subsystem, search_path, show_path

#: the built-in palette's module (its entry point is ``builtin``)
BUILTIN_PALETTE = "blocksim.blocks"


_DEFAULT: Registry | None = None


def default_registry() -> Registry:
    """All installed block types (built-in palette and entry-point plugins), loaded once."""
    global _DEFAULT
    if _DEFAULT is None:
        reg = Registry()
        found_builtin = False
        try:
            eps = metadata.entry_points(group=ENTRY_POINT_GROUP)
        except Exception:  # pragma: no cover - broken metadata
            eps = []
        for ep in eps:
            try:
                obj = ep.load()
                classes = classes_in(obj)
                for c in classes:
                    problem = class_problem(c)
                    if problem:
                        raise PluginError(problem)
            except BaseException as exc:  # noqa: BLE001 - an installed package's bug
                if isinstance(exc, KeyboardInterrupt):
                    raise
                dist = getattr(getattr(ep, "dist", None), "name", None)
                reg.load_errors.append(
                    f"entry point '{ep.name}' ({ep.value}"
                    + (f", package {dist}" if dist else "") + ") of group "
                    f"{ENTRY_POINT_GROUP} failed to load: {type(exc).__name__}: {exc}")
                continue
            for c in classes:
                if c.type_name in reg and reg.get(c.type_name) is not c:
                    reg.load_errors.append(
                        f"entry point '{ep.name}': type '{c.type_name}' is already defined by "
                        f"{reg.origin[c.type_name]}; kept that one")
                    continue
                reg.add(c, f"entry point {ep.name}")
            found_builtin |= ep.name == "builtin"
        if not found_builtin:
            reg.add_module(importlib.import_module(BUILTIN_PALETTE), BUILTIN_PALETTE)
        # the subsystems shipped in blocks/library are palette types too (documentation-only
        # classes: the compile step flattens their files)
        add_library_types(reg, (builtin_library(),))
        _DEFAULT = reg
    return _DEFAULT


def palette_registry(diagram_path: str | None = None, registry: Registry | None = None
                     ) -> Registry:
    """The palette ``blocksim blocks`` shows: the installed types, the subsystems of the
    search path (as documentation-only classes) and, with ``diagram_path``, that diagram's
    plugins and library folders. Problems loading the diagram's plugins raise DiagramError."""
    reg = (registry or default_registry()).copy()
    spath = default_search_path()
    if diagram_path is not None:
        d = load(diagram_path)
        with trusted_roots((d.folder,) + spath):
            return _with_diagram(reg, d)
    add_library_types(reg, spath)
    return reg


def _with_diagram(reg: Registry, d: Diagram) -> Registry:
    """The palette with ``d``'s plugins and library folders."""
    probs = ProblemList()
    reg = file_registry(d, reg, Origin(d.path), probs)
    for spec in d.blocks:          # classes named directly, type: file.py:Class
        if ":" in spec.type:
            try:
                cls, where = load_class(spec.type, d.folder)
                reg.add_plugin(cls, show_path(where))
            except PluginError as exc:
                Origin(d.path).add(probs, spec.line, f"type '{spec.type}': {exc}", spec.name)
    probs.raise_if_any()
    add_library_types(reg, search_path(d))
    return reg


def add_library_types(reg: Registry, spath: tuple[str, ...]) -> None:
    """Add the subsystems of the folders ``spath`` (not already types) as palette entries."""
    for name in library_names(spath):
        if name in reg:
            continue
        path = find_in_library(name, spath)
        try:
            d = load_subsystem(path)
        except DiagramError:
            continue
        if d.subsystem is not None:
            reg._types[name] = subsystem_doc_class(name, d)
            reg.origin[name] = show_path(path)


def subsystem_doc_class(name: str, d: Diagram) -> type[Block]:
    """A Block class describing a subsystem file (ports, parameters, doc) for the palette
    listing only: the compile step never instantiates it (it flattens the file)."""
    sd = d.subsystem
    params = []
    for q in sd.parameters:
        default = q.default
        if isinstance(default, str):        # an expression default: shown as text
            params.append(Param(q.name, "expr", default, q.doc, unit=q.unit))
        elif isinstance(default, tuple):
            params.append(Param(q.name, "vector", list(default), q.doc, unit=q.unit))
        elif q.required:
            params.append(Param(q.name, "float", REQUIRED, q.doc, unit=q.unit))
        else:
            params.append(Param(q.name, "float", default, q.doc, unit=q.unit))

    def setup(self, p):
        for sp in sd.inputs:
            self.add_input(sp.name, doc=sp.doc)
        for sp in sd.outputs:
            self.add_output(sp.name, doc=sp.doc)
        for sp in sd.event_inputs:
            self.add_event_input(sp.name)
        for sp in sd.event_outputs:
            self.add_event_output(sp.name)

    doc = (sd.doc or d.title or name).strip()
    doc += f"\n\nSubsystem file: {show_path(d.path)} (flattened by the compile step)."
    cname = "Subsystem_" + re.sub(r"\W", "_", name)
    return type(cname, (Block,), {
        "type_name": name, "category": sd.category, "parameters": tuple(params),
        "__doc__": doc, "setup": setup, "__module__": __name__,
        "subsystem_file": os.path.abspath(d.path)})

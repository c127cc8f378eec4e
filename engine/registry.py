"""The palette: block types by name.

The engine does not import the concrete blocks. Block types come from the entry-point group
``blocksim.blocks`` (each entry point is a module or a callable returning block classes);
blocksim's own palette (the ``blocks`` package) registers itself there in ``pyproject.toml``
and is imported directly when the package metadata is missing (running from a bare checkout).
"""
from __future__ import annotations

import difflib
import importlib
import inspect
from importlib import metadata
from types import ModuleType
from typing import Iterable

from .block import Block

ENTRY_POINT_GROUP = "blocksim.blocks"


class Registry:
    def __init__(self, classes: Iterable[type[Block]] = ()):
        self._types: dict[str, type[Block]] = {}
        self.origin: dict[str, str] = {}
        for c in classes:
            self.add(c)

    def add(self, cls: type[Block], origin: str = "") -> None:
        if not (inspect.isclass(cls) and issubclass(cls, Block)) or not cls.type_name:
            raise TypeError(f"{cls!r} is not a Block subclass with a type_name")
        self._types[cls.type_name] = cls
        self.origin[cls.type_name] = origin or cls.__module__

    def add_module(self, mod: ModuleType, origin: str = "") -> None:
        for c in classes_in(mod):
            self.add(c, origin or mod.__name__)

    def get(self, name: str) -> type[Block] | None:
        return self._types.get(name)

    def suggest(self, name: str) -> list[str]:
        return difflib.get_close_matches(name, list(self._types), n=3, cutoff=0.5)

    def names(self) -> list[str]:
        return sorted(self._types)

    def __contains__(self, name: str) -> bool:
        return name in self._types

    def copy(self) -> "Registry":
        r = Registry()
        r._types = dict(self._types)
        r.origin = dict(self.origin)
        return r


def classes_in(obj) -> list[type[Block]]:
    """Block classes exported by a module (its ``PALETTE`` list if any) or returned by a call."""
    if isinstance(obj, ModuleType):
        pal = getattr(obj, "PALETTE", None)
        if pal is not None:
            return list(pal)
        return [v for v in vars(obj).values()
                if inspect.isclass(v) and issubclass(v, Block) and v.type_name
                and v.__module__ == obj.__name__]
    if inspect.isclass(obj) and issubclass(obj, Block):
        return [obj]
    if callable(obj):
        return list(obj())
    return list(obj)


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
            obj = ep.load()
            for c in classes_in(obj):
                reg.add(c, f"entry point {ep.name}")
            found_builtin |= ep.name == "builtin"
        if not found_builtin:
            reg.add_module(importlib.import_module("blocks"), "blocks")
        _DEFAULT = reg
    return _DEFAULT

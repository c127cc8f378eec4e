"""The palette: block types by name, and user blocks written in Python (plugins).

The engine does not import the concrete blocks. Block types come from the entry-point group
``blocksim.blocks`` (each entry point is a module or a callable returning block classes);
blocksim's own palette (the ``blocks`` package) registers itself there in ``pyproject.toml``
and is imported directly when the package metadata is missing (running from a bare checkout).
An entry point that fails to load does not stop blocksim: it is kept in
:attr:`Registry.load_errors` and named in the "unknown block type" message of a diagram that
uses one of its types (and by ``blocksim blocks``).

A diagram adds block classes of its own with ``plugins: [my_blocks.py]`` (files relative to the
diagram: every :class:`~engine.block.Block` subclass with a ``type_name`` in the file, or the
file's ``PALETTE`` list) or names one class directly, ``type: my_blocks.py:MyBlock`` or
``type: package.module:MyBlock``. :func:`load_plugin_file` and :func:`load_class` do the
importing; every failure is a :class:`PluginError` naming the file (and line, when Python
gives one), which the compile step reports at the diagram line that asked for it.
"""
from __future__ import annotations

import difflib
import hashlib
import importlib
import importlib.util
import inspect
import os
import contextlib
import contextvars
import re
import sys
import traceback
from importlib import metadata
from types import ModuleType
from typing import Iterable

from blocksim.engine.block.api import Block
from blocksim.engine.errors import BlocksimError

ENTRY_POINT_GROUP = "blocksim.blocks"
_TYPE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


#: where a diagram being read may take Python code from (engine/compile sets it for the run
#: of the compile step: the top diagram's folder, the library folders); None: no diagram is
#: being read (a program's own call), anywhere. BLOCKSIM_TRUST_CODE=1 (``--trust-code``) lifts
#: the limit. docs/reliability.md, "Code a diagram names".
TRUSTED_ROOTS: contextvars.ContextVar = contextvars.ContextVar("blocksim_trusted_roots",
                                                               default=None)
TRUST_ENV = "BLOCKSIM_TRUST_CODE"


@contextlib.contextmanager
def trusted_roots(folders):
    """Read a diagram whose code may come from these folders (and their subfolders) only."""
    token = TRUSTED_ROOTS.set(tuple(os.path.realpath(f) for f in folders if f))
    try:
        yield
    finally:
        TRUSTED_ROOTS.reset(token)


def _inside(path: str, roots) -> bool:
    real = os.path.realpath(path)
    return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


def _refuse_untrusted(what: str, path: str | None) -> None:
    roots = TRUSTED_ROOTS.get()
    if roots is None or os.environ.get(TRUST_ENV) == "1":
        return
    if path is not None and _inside(path, roots):
        return
    raise PluginError(f"{what} lies outside the diagram's folder and the library folders: "
                      "blocksim runs no code from there unless asked (--trust-code, or "
                      f"{TRUST_ENV}=1; docs/reliability.md)", path)


class PluginError(BlocksimError):
    """A Python block file or class that cannot be used; ``file``/``line`` say where."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None):
        self.file = file
        self.line = line
        super().__init__(message)


class Registry:
    def __init__(self, classes: Iterable[type[Block]] = ()):
        self._types: dict[str, type[Block]] = {}
        self.origin: dict[str, str] = {}
        #: entry points that could not be loaded: "entry point 'x' (mod:fn): error"
        self.load_errors: list[str] = []
        for c in classes:
            self.add(c)

    def add(self, cls: type[Block], origin: str = "") -> None:
        problem = class_problem(cls)
        if problem:
            raise TypeError(problem)
        self._types[cls.type_name] = cls
        self.origin[cls.type_name] = origin or cls.__module__

    def add_plugin(self, cls: type[Block], origin: str) -> None:
        """Add a user class; a type name already taken by another class is a PluginError."""
        problem = class_problem(cls)
        if problem:
            raise PluginError(problem, origin)
        have = self._types.get(cls.type_name)
        if have is not None and have is not cls:
            raise PluginError(f"{cls.__name__} declares type_name '{cls.type_name}', which is "
                              f"already the type of {have.__module__}.{have.__qualname__} "
                              f"(from {self.origin.get(cls.type_name)}); pick another "
                              "type_name", origin)
        self._types[cls.type_name] = cls
        self.origin[cls.type_name] = origin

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
        r.load_errors = list(self.load_errors)
        return r


def class_problem(cls) -> str | None:
    """Why ``cls`` cannot be a block type (None if it can)."""
    if not inspect.isclass(cls) or not issubclass(cls, Block):
        return f"{cls!r} is not a block class (a subclass of engine.block.Block)"
    if not cls.type_name:
        return (f"class {cls.__name__} has no type_name (set the class attribute "
                f"type_name = \"my_block\", the name diagrams use as type:)")
    if not isinstance(cls.type_name, str) or not _TYPE_NAME.match(cls.type_name):
        return (f"class {cls.__name__}: type_name {cls.type_name!r} is not a valid name "
                "(letters, digits, _; not starting with a digit)")
    return None


def is_user_code(fn) -> bool:
    """Whether a block's compute function (or a function it calls) is a user's: its module
    is not part of blocksim (a plugin file, a ``module:Class`` block, a plugin package)."""
    mod = getattr(getattr(fn, "py_func", fn), "__module__", None) or ""
    return not (mod == "blocksim" or mod.startswith("blocksim."))


# ---- user Python files -------------------------------------------------------------------
_PLUGIN_CACHE: dict[tuple[str, float], ModuleType] = {}


def _error_line(exc: BaseException, path: str) -> int | None:
    if isinstance(exc, SyntaxError) and exc.filename and \
            os.path.abspath(exc.filename) == path:
        return exc.lineno
    line = None
    for fr in traceback.extract_tb(exc.__traceback__):
        if fr.filename and os.path.abspath(fr.filename) == path:
            line = fr.lineno
    return line


def load_plugin_file(path: str) -> ModuleType:
    """Import a Python file of block classes (once per file version); PluginError if it fails."""
    path = os.path.abspath(path)
    _refuse_untrusted(f"plugin file {path}", path)
    try:
        mtime = os.stat(path).st_mtime
    except OSError as exc:
        raise PluginError(f"plugin file {path} cannot be read: {exc.strerror}", path) from None
    mod = _PLUGIN_CACHE.get((path, mtime))
    if mod is not None:
        return mod
    stem = re.sub(r"\W", "_", os.path.splitext(os.path.basename(path))[0])
    name = f"blocksim_plugin_{stem}_{hashlib.sha1(path.encode()).hexdigest()[:8]}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - not a .py file
        raise PluginError(f"plugin file {path} is not a Python module", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod      # so that classes defined in it pickle (sweeps)
    try:
        spec.loader.exec_module(mod)
    except BaseException as exc:  # noqa: BLE001 - a user's file: report whatever it raises
        sys.modules.pop(name, None)
        if isinstance(exc, KeyboardInterrupt):
            raise
        line = _error_line(exc, path)
        where = f"{path}:{line}" if line else path
        raise PluginError(f"plugin file {where} failed to import: {type(exc).__name__}: "
                          f"{exc}", path, line) from None
    _PLUGIN_CACHE[(path, mtime)] = mod
    return mod


def file_digest(path: str) -> str:
    """The hash of a file's bytes that names the code compiled from it (16 hex digits of
    its SHA-256): part of the key of every structure that calls a function defined in it
    (engine/native/codegen.py)."""
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()[:16]


def plugin_module(name: str, path: str, digest: str) -> ModuleType:
    """The module of a user's block code for the generated glue (engine/native/codegen.py,
    ``import_lines``): the one this process has (it read the diagram), else the module of
    that name if it imports (a ``module:Class`` block), else the plugin file ``path``
    loaded (a process that did not read the diagram: the background build of a
    structure's library, engine/native/aot.py). It was named by a run of a diagram that
    asked for it, as the diagram's own code. ImportError when the file's hash is no longer
    ``digest``: the plugin was edited after its structure's code was generated, and its
    library would hold other code than its key names."""
    mod = sys.modules.get(name)
    if mod is None:
        if name.startswith("blocksim_plugin_"):
            try:
                mod = load_plugin_file(path)
            except PluginError as exc:
                raise ImportError(str(exc)) from None
        else:
            mod = importlib.import_module(name)
    file = getattr(mod, "__file__", None) or path
    try:
        now = file_digest(file)
    except OSError as exc:
        raise ImportError(f"{file}: {exc.strerror}") from None
    if now != digest:
        raise ImportError(f"{file} changed since this code was generated for it (a run "
                          "of its diagram generates it again)")
    return mod


def plugin_classes(mod: ModuleType, path: str) -> list[type[Block]]:
    """The block classes a plugin file offers (its ``PALETTE`` list, or every Block subclass
    with a type_name defined in it); PluginError when there are none or one is broken."""
    pal = getattr(mod, "PALETTE", None)
    if pal is not None:
        classes = list(pal)
        for c in classes:
            problem = class_problem(c)
            if problem:
                raise PluginError(f"plugin file {path}: PALETTE: {problem}", path)
        return classes
    mine = [v for v in vars(mod).values()
            if inspect.isclass(v) and issubclass(v, Block) and v.__module__ == mod.__name__]
    classes = [c for c in mine if c.type_name]
    if not classes:
        unnamed = [c.__name__ for c in mine]
        why = (f"; {', '.join(unnamed)} {'has' if len(unnamed) == 1 else 'have'} no type_name "
               "(set the class attribute type_name = \"my_block\")") if unnamed else \
            " (a subclass of engine.block.Block with a type_name)"
        raise PluginError(f"plugin file {path} defines no block type{why}", path)
    for c in classes:
        problem = class_problem(c)
        if problem:
            raise PluginError(f"plugin file {path}: {problem}", path)
    return classes


def load_class(spec: str, folder: str) -> tuple[type[Block], str]:
    """``file.py:Class`` (relative to ``folder``) or ``package.module:Class`` -> (class, origin)."""
    mod_txt, _, cls_name = spec.rpartition(":")
    if not mod_txt or not cls_name:
        raise PluginError(f"'{spec}' must read file.py:Class or module:Class")
    if mod_txt.endswith(".py"):
        path = os.path.abspath(os.path.join(folder, mod_txt))
        mod = load_plugin_file(path)
        origin = path
    else:
        _check_module(mod_txt)
        try:
            mod = importlib.import_module(mod_txt)
        except BaseException as exc:  # noqa: BLE001
            if isinstance(exc, KeyboardInterrupt):
                raise
            raise PluginError(f"module '{mod_txt}' failed to import: {type(exc).__name__}: "
                              f"{exc}", getattr(exc, "filename", None) or mod_txt) from None
        origin = getattr(mod, "__file__", None) or mod_txt
    cls = getattr(mod, cls_name, None)
    if cls is None:
        have = [k for k, v in vars(mod).items() if inspect.isclass(v) and issubclass(v, Block)
                and v.__module__ == mod.__name__]
        hint = difflib.get_close_matches(cls_name, have, n=2, cutoff=0.5)
        raise PluginError(f"{origin} has no class '{cls_name}'" +
                          (f" (did you mean {' or '.join(repr(h) for h in hint)}?)" if hint
                           else f"; its block classes: {', '.join(have) or 'none'}"), origin)
    problem = class_problem(cls)
    if problem:
        raise PluginError(f"{origin}: {problem}", origin)
    return cls, origin


def _check_module(name: str) -> None:
    """``module:Class`` while a diagram is read: the module must be an installed blocksim
    plugin (a ``blocksim.blocks`` entry point) or lie in a trusted folder; it is located
    without importing it (its top-level package's file), so nothing runs before the check."""
    if TRUSTED_ROOTS.get() is None or os.environ.get(TRUST_ENV) == "1":
        return
    top = name.split(".")[0]
    try:
        eps = metadata.entry_points(group=ENTRY_POINT_GROUP)
    except Exception:  # pragma: no cover - broken metadata
        eps = []
    if any(ep.value.split(":")[0].split(".")[0] == top for ep in eps):
        return
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        return             # (the import fails with its own message)
    where = spec.origin if spec.origin not in (None, "built-in", "frozen") else None
    if where is None and spec.submodule_search_locations:
        where = list(spec.submodule_search_locations)[0]
    _refuse_untrusted(f"module '{name}' ({where or 'built in'}; not a blocksim plugin)",
                      where)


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

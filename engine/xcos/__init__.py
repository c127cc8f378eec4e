"""Xcos interop: read .xcos/.zcos files as blocksim diagrams (docs/xcos.md)."""
from __future__ import annotations

import os
import re

from blocksim.engine.diagram.reader import Diagram, load, loads
from blocksim.engine.errors import DiagramError, Problem, Where
from blocksim.engine.xcos.translate import ImportError_, Imported, translate
from blocksim.engine.xcos.xcosfile import XcosError, read
# palettes mapped in modules of their own: each registers its rules into mapping.MAPPERS
from blocksim.engine.xcos import mapping_events, mapping_palette, mapping_tables  # noqa: F401
from blocksim.engine.xcos import mapping_logic, mapping_matrix  # noqa: F401  (in this order)

XCOS_EXTS = (".xcos", ".zcos")


def is_xcos(path) -> bool:
    return os.fspath(path).lower().endswith(XCOS_EXTS)


def _one_line(text: str) -> str:
    """A message from an untrusted file on one line: control characters shown escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _fail(path, msg):
    raise DiagramError([Problem(Where(os.fspath(path), None), _one_line(msg))])


_UNSAFE_NAME = re.compile(r"[^A-Za-z0-9_.#-]")


def safe_file_name(name: str) -> str:
    """A file name made of ``[A-Za-z0-9_.#-]`` (every other character ``_``): the subsystem
    files an import writes are named after the Xcos file, whose name may hold anything (a
    newline, a ``:`` that would make ``type:`` name a Python class, a ``/``)."""
    return _UNSAFE_NAME.sub("_", name).lstrip(".") or "_"


def import_file(path, sub_file=None) -> Imported:
    """Translate ``path`` to YAML texts (raises DiagramError naming every problem).
    ``sub_file(p)``: the file name of the superblock at path ``p`` (made safe)."""
    path = os.fspath(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    namer = sub_file or (lambda p: f"{stem}.{p.replace('/', '.')}.yaml")
    try:
        xd = read(path)
        imp = translate(xd, path, lambda p: safe_file_name(namer(p)))
        imp.notes = [_one_line(n) for n in imp.notes]
        return imp
    except XcosError as exc:
        msg = str(exc)
        _fail(path, msg[len(path) + 2:] if msg.startswith(path + ": ") else msg)
    except ImportError_ as exc:
        err = DiagramError([Problem(Where(path, None, _one_line(p)), _one_line(m))
                            for p, m in exc.problems])
        err.xcos_unmapped, err.xcos_refusals = exc.unmapped, exc.refusals   # (the corpus table)
        raise err from None
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, RecursionError,
            OverflowError) as exc:
        # a file whose structure the reader did not foresee (tests/test_xcos_fuzz.py): one
        # line naming the file, never a traceback
        _fail(path, f"not a valid Xcos diagram ({type(exc).__name__}: {exc})"[:500])


def load_xcos(path) -> Diagram:
    """An Xcos file as a blocksim Diagram (its superblocks as in-memory subsystem files,
    named ``<file>#<superblock>.yaml`` in messages)."""
    from blocksim.engine.compile import subsystems
    path = os.fspath(path)
    base = safe_file_name(os.path.basename(path))
    imp = import_file(path, lambda p: f"{base}#{p.replace('/', '.')}.yaml")
    folder = os.path.dirname(os.path.abspath(path))
    for fname, text in imp.subsystems.items():
        full = os.path.join(folder, fname)
        subsystems.register_virtual(full, loads(text, full))
    return loads(imp.main, path)


def load_any(path) -> Diagram:
    """A diagram file: YAML, or Xcos (.xcos/.zcos) imported on the fly."""
    return load_xcos(path) if is_xcos(path) else load(path)


__all__ = ["is_xcos", "import_file", "load_xcos", "load_any", "Imported", "XCOS_EXTS",
           "safe_file_name"]

"""The named tuples a block's compute functions receive: ``p`` (its numbers), ``u`` and ``y``
(its ports), and how ``p`` is laid out in the run's flat parameter array.

A record class is a ``collections.namedtuple`` identified by its field names alone
(``record(("R", "L"))``): one class for every block with those names, defined in this module
under a name that encodes the fields (``R_1R1L``), so that numba's on-disk cache, which
pickles the types of a compiled function's arguments, finds the class again in a new process
(``__getattr__`` below makes it on demand). The interpreted engine passes the same classes,
holding numpy views and Python numbers.

``p`` in the compiled engine: every float and array of a block lives in one flat float64
array ``P`` of the run (so a sweep changes data, not code); the generated glue builds the
block's record from views of ``P`` (:func:`glue_record`), and ints and bools are literals of
the generated text (they are structure).
"""
from __future__ import annotations

import collections
import functools
import keyword
import math
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

_MODULE = sys.modules[__name__]


@functools.lru_cache(maxsize=4096)
def _encode(fields: tuple[str, ...]) -> str:
    return "R_" + "".join(f"{len(f)}{f}" for f in fields)


def _decode(name: str) -> tuple[str, ...]:
    s, out, i = name[2:], [], 0
    while i < len(s):
        j = i
        while s[j].isdigit():
            j += 1
        n = int(s[i:j])
        out.append(s[j:j + n])
        i = j + n
    return tuple(out)


def field_problem(name: str) -> str | None:
    """Why ``name`` cannot be a field of a record (a port or parameter name), or None."""
    if not name.isidentifier() or keyword.iskeyword(name):
        return f"'{name}' is not a valid Python name"
    if name.startswith("_"):
        return f"'{name}' starts with an underscore"
    return None


def record(fields) -> type:
    """The named-tuple class with these field names (made once per process)."""
    fields = tuple(fields)
    cls = _BY_FIELDS.get(fields)
    if cls is not None:
        return cls
    name = _encode(fields)
    cls = _MODULE.__dict__.get(name)
    if cls is None:
        cls = collections.namedtuple(name, fields)
        cls.__module__ = __name__
        setattr(_MODULE, name, cls)
    _BY_FIELDS[fields] = cls
    return cls


_BY_FIELDS: dict[tuple, type] = {}


def __getattr__(name: str):       # a class named in numba's cache, in a fresh process
    if name.startswith("R_"):
        return record(_decode(name))
    raise AttributeError(name)


# ---- a block's numbers ------------------------------------------------------------------
@dataclass(frozen=True)
class Field:
    """One entry of ``p``: ``kind`` is ``f`` (float), ``v`` (1-D array), ``m`` (2-D array),
    ``i`` (int) or ``b`` (bool); floats and arrays occupy ``size`` entries of ``P`` from
    ``offset`` (relative to the block's start), ints and bools are ``value``."""

    name: str
    kind: str
    offset: int = 0
    shape: tuple[int, ...] = ()
    value: Any = None

    @property
    def size(self) -> int:
        return math.prod(self.shape) if self.kind in "vm" else (1 if self.kind == "f" else 0)


def numbers(block) -> dict[str, Any]:
    """The block's numbers by name: its float, vector, matrix, int and bool parameters, then
    :meth:`Block.derived` (which may replace them), converted (floats, float arrays)."""
    vals: dict[str, Any] = {}
    for q in type(block).parameters:
        if q.kind in ("float", "vector", "matrix", "int", "bool"):
            vals[q.name] = getattr(block.params, q.name)
    vals.update(block.derived(block.params))
    return vals


def layout(block) -> tuple[list[Field], np.ndarray]:
    """``(fields, P)``: the block's record layout and its part of the flat parameter array
    (read-only; the one the compile step kept, :func:`freeze`, once the block is built)."""
    kept = block.__dict__.get("_bsk_frozen")
    if kept is not None:
        return kept[0]
    return _layout(block)


def functions_of(block):
    """``block.functions()``, the one the compile step kept (:func:`freeze`) once the block
    is built."""
    kept = block.__dict__.get("_bsk_frozen")
    if kept is not None:
        return kept[1]
    return block.functions()


def python_record_of(block):
    """``p`` of a block for the interpreted engine (:func:`python_record` of its layout),
    made once for a built block (its part of ``P`` is read-only, and so are the views)."""
    kept = block.__dict__.get("_bsk_frozen")
    if kept is None:
        return python_record(*_layout(block))
    if len(kept) == 2:
        kept = block.__dict__["_bsk_frozen"] = kept + (python_record(*kept[0]),)
    return kept[2]


def freeze(block) -> None:
    """Keep the built block's layout and functions (the compile step, once its sizes are
    resolved: a compiled model does not change, and its code generation, schedule and
    rebinding asked for both ~4 times per block, 1.6 ms of the paper's 2.8 ms of generating
    its plan). ``derived()`` and ``functions()`` are then called once per built block, as
    engine/block/api.py says they may be."""
    lay = _layout(block)
    lay[1].setflags(write=False)
    block.__dict__["_bsk_frozen"] = ((tuple(lay[0]), lay[1]), block.functions())


def _layout(block) -> tuple[list[Field], np.ndarray]:
    fields, parts, off = [], [], 0
    for name, v in numbers(block).items():
        if isinstance(v, (bool, np.bool_)):
            fields.append(Field(name, "b", value=bool(v)))
            continue
        if isinstance(v, (int, np.integer)):
            fields.append(Field(name, "i", value=int(v)))
            continue
        a = np.asarray(v, dtype=float)
        if a.ndim == 0:
            f = Field(name, "f", off)
        elif a.ndim == 1:
            f = Field(name, "v", off, a.shape)
        elif a.ndim == 2:
            f = Field(name, "m", off, a.shape)
        else:
            raise ValueError(f"'{name}': a number, a vector or a matrix, got {a.ndim} dimensions")
        fields.append(f)
        parts.append(a.reshape(-1))
        off += f.size
    P = np.concatenate(parts) if parts else np.zeros(0)
    return fields, np.ascontiguousarray(P, dtype=float)


def python_record(fields: list[Field], P: np.ndarray):
    """``p`` for the interpreted engine: Python floats, views of ``P``, ints and bools."""
    vals = []
    for f in fields:
        if f.kind == "f":
            vals.append(float(P[f.offset]))
        elif f.kind == "v":
            vals.append(P[f.offset:f.offset + f.size])
        elif f.kind == "m":
            vals.append(P[f.offset:f.offset + f.size].reshape(f.shape))
        else:
            vals.append(f.value)
    return record(f.name for f in fields)(*vals)


def glue_record(fields: list[Field], base: int, cls_name: str, P: str = "P") -> str:
    """The source that builds ``p`` in the generated glue, the block's part of ``P``
    starting at ``base``."""
    args = []
    for f in fields:
        o = base + f.offset
        if f.kind == "f":
            args.append(f"{P}[{o}]")
        elif f.kind == "v":
            args.append(f"_V({P}, {o}, {o + f.size})")
        elif f.kind == "m":
            args.append(f"_V2({P}, {o}, {f.shape[0]}, {f.shape[1]})")
        else:
            args.append(repr(f.value))
    return f"{cls_name}({', '.join(args)})"

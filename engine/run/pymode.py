"""The plain-Python run: the loop (engine/run/loop.py) and a diagram's generated glue executed
as Python, with the numba-only pieces replaced by what they mean.

``njit`` leaves a function as it is, ``jitted`` returns a block's own function, ``view``,
``view2``, ``row`` and ``strip`` are numpy slices, ``ptr``, ``hdesc`` and ``hist`` give their
argument back. Nothing else changes: the text that runs is the text numba compiles, so both
runs follow one implementation of the step semantics.
"""
from __future__ import annotations

import sys
import types

import numpy as np


def njit(*args, **kwargs):
    """``@njit`` and ``@njit(...)`` as Python: the function itself (the expression
    translator's helpers, ``_xk_*``, compute on numpy floats: numpy's semantics, 1/0 = inf,
    as their compiled ``error_model="numpy"``)."""
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return _as_python(args[0])
    return _as_python


def _as_python(f):
    if getattr(f, "__name__", "").startswith("_xk_"):
        def on_numpy_floats(*a, _f=f):
            return _f(*[np.float64(v) for v in a])
        return on_numpy_floats
    return f


def jitted(fn, boundscheck: bool = False, inline: bool = False):
    return getattr(fn, "py_func", fn)


def view(a, start, stop):
    return a[start:stop]


def view2(a, start, rows, cols):
    return a[start:start + rows * cols].reshape(rows, cols)


def row(a, i):
    return a[i]


def strip(a):
    return a


def ptr(a):
    return a



def hdesc(H):
    return H


def hist(H):
    return H


#: stand-ins for the signatures the compiled text names (types in numba, unused here)
SIG_PASS = SIG_RHS = SIG_SURF = SIG_SELECT = SIG_EVENT_CALLS = SIG_EVENT_UPDATES = None
SIG_EXT = None

_MODULES: dict[str, types.ModuleType] = {}


def python_module(path: str, name: str, source: str | None = None) -> types.ModuleType:
    """The file ``path`` (or ``source``, reported as ``path`` in tracebacks) executed as a
    plain-Python module ``name``: a module that reads ``__blocksim_python__`` takes the pieces
    above instead of numba's. Made once per name in a process."""
    mod = _MODULES.get(name)
    if mod is not None:
        return mod
    if source is None:
        with open(path, encoding="utf-8") as fh:
            source = fh.read()
    mod = types.ModuleType(name)
    mod.__file__ = path
    mod.__blocksim_python__ = True
    sys.modules[name] = mod
    exec(compile(source, path, "exec"), mod.__dict__)
    _MODULES[name] = mod
    return mod


def loop():
    """The event loop (engine/run/loop.py) as Python (found without importing it: importing
    it compiles it)."""
    import importlib.util
    path = importlib.util.find_spec("blocksim.engine.run.loop").origin
    return python_module(path, "blocksim.engine.run._loop_python")


def implicit_module():
    """The implicit kernels (engine/run/implicit.py) as Python, for the loop as Python: they
    call the diagram's derivative function, which is Python there."""
    import importlib.util
    path = importlib.util.find_spec("blocksim.engine.run.implicit").origin
    return python_module(path, "blocksim.engine.run._implicit_python")

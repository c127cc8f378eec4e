"""How the compiled engine compiles a block's compute functions.

Built-in blocks' functions are compiled as they are (their tests hold them to their
equations); a plugin's (any block whose module is not part of blocksim) with numba's bounds
checking, so that a write past a port, a state or a parameter raises an IndexError instead of
corrupting another block's signal: the run then restarts interpreted, where the same function
raises in Python and the error names the block, its file and line. Bounds checks cost a
comparison per element access: the paper's diagram with every block checked
(``BLOCKSIM_BOUNDSCHECK=1``, which the generated text records, so it has its own cache entry)
ran its 300,000 ticks warm in 0.135-0.139 s against 0.130-0.138 s unchecked, within this
machine's noise (docs/performance.md); built-in blocks stay unchecked by default because their
tests hold them to their equations, and a larger diagram may lose vectorisation to the checks.
"""
from __future__ import annotations

from numba import njit

_JITTED: dict = {}


def jitted(fn, boundscheck: bool = False):
    """``fn`` compiled by numba (one dispatcher per function and mode in a process; machine
    code cached on disk next to the function's module, or in numba's user cache when that is
    not writable), or ``fn`` itself when it already is a dispatcher."""
    if hasattr(fn, "py_func"):
        return fn
    d = _JITTED.get((fn, boundscheck))
    if d is None:
        d = _JITTED[(fn, boundscheck)] = njit(cache=True, boundscheck=boundscheck)(fn)
    return d

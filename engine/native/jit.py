"""How the compiled engine compiles a block's compute functions.

Built-in blocks' functions are compiled as they are (their tests hold them to their
equations); a plugin's (any block whose module is not part of blocksim) with numba's bounds
checking, so that a write past a port, a state or a parameter raises an IndexError instead of
corrupting another block's signal: the run then restarts interpreted, where the same function
raises in Python and the error names the block, its file and line. numba applies the checks
of the function it compiles to what is inlined into it, so the generated glue functions a
plugin's function is inlined into are compiled with bounds checks too
(engine/native/codegen.py). ``BLOCKSIM_BOUNDSCHECK=1`` checks every block, ``=0`` none (it
is in the generated text, so each has its own cache entry); what the checks cost is measured
by benchmarks/startup.py (docs/compose-a-block.md). A plugin's plain module-level helpers
are compiled as numba overloads (:func:`prepare`).
"""
from __future__ import annotations

from blocksim.engine.native import warmlock

warmlock.wait_for_warmup()  # (`blocksim cache --warm` compiling in the background: not twice)

from numba import njit  # noqa: E402

from blocksim.engine.block.helpers import register_numba  # noqa: E402

register_numba()          # (the helpers' overloads: before anything here compiles block code)

_JITTED: dict = {}


def jitted(fn, boundscheck: bool = False, inline: bool = False):
    """``fn`` compiled by numba (one dispatcher per function and mode in a process; machine
    code cached on disk next to the function's module, or in numba's user cache when that is
    not writable), or ``fn`` itself when it already is a dispatcher. ``inline``: the
    dispatcher the glue inlines at numba's IR level (compiled where it is inlined). A user's
    function gets its plain helpers compiled too (:func:`prepare`)."""
    if hasattr(fn, "py_func"):
        return fn
    d = _JITTED.get((fn, boundscheck, inline))
    if d is None:
        from blocksim.engine.native import usercode
        # (numba's cache key leaves the bounds checks out: only a function's own mode is
        # cached, checked for a user's, unchecked for ours, so neither loads the other's)
        cache = prepare(fn, boundscheck) and boundscheck == usercode.is_user(fn)
        opts = {"inline": "always"} if inline else {"cache": cache}
        d = _JITTED[(fn, boundscheck, inline)] = njit(boundscheck=boundscheck, **opts)(fn)
    return d


_PREPARED: set = set()


def prepare(fn, boundscheck: bool = False) -> bool:
    """Before numba compiles a user's ``fn``: the plain module-level functions it calls
    (engine/native/usercode.py, ``helpers_of``) given to numba as overloads whose
    implementation is the function itself (what :func:`engine.block.helpers.helper` does),
    bounds-checked like ``fn``; numba knows them from then on, in this process. Returns
    whether ``fn``'s machine code may be cached on disk (its helpers in its own file:
    numba checks a cached function against its own file only)."""
    from blocksim.engine.native import usercode
    if not usercode.is_user(fn):
        return True
    from blocksim.engine.block.helpers import _overload
    for h in usercode.helpers_of(fn):
        if h not in _PREPARED and not _typed(h):
            _overload(h, {"boundscheck": True} if boundscheck else {})
        _PREPARED.add(h)
    return usercode.one_file(fn)


def _typed(fn) -> bool:
    """Whether numba can already type a call of ``fn`` (an ``overload`` of it exists)."""
    from numba.core.registry import cpu_target
    try:
        cpu_target.typing_context.resolve_value_type(fn)
        return True
    except Exception:  # noqa: BLE001 - (numba: "cannot determine Numba type")
        return False


class Split:
    """While a glue module is executed with its compile shared by two processes
    (engine/native/codegen.py, ``_exec_split``): the functions this process compiles
    (``compile_only``) or leaves to the other (``skip``), and those it left (``deferred``:
    compiled after the other process is done, from numba's cache)."""

    def __init__(self, compile_only=None, skip=()):
        self.compile_only = compile_only
        self.skip = set(skip)
        self.deferred: list = []

    def compiles(self, name: str) -> bool:
        if self.compile_only is not None:
            return name in self.compile_only
        return name not in self.skip


SPLIT: Split | None = None


def glue(sig, nrt: bool = True, boundscheck: bool = False):
    """``@njit(sig, cache=True)`` for a generated glue function: compiled now, unless a
    shared compile (:class:`Split`) leaves it to the other process (then compiled later, from
    the cache). ``nrt=False``: without numba's reference counting (a function that calls the
    parts of a split one and allocates nothing); ``boundscheck``: a function a user's block
    function is inlined into."""
    def decorate(fn):
        opts = {} if nrt else {"_nrt": False}
        if boundscheck:
            opts["boundscheck"] = True
        if SPLIT is not None and not SPLIT.compiles(fn.__name__):
            d = njit(cache=True, **opts)(fn)
            SPLIT.deferred.append((d, sig))
            return d
        return njit(sig, cache=True, **opts)(fn)
    return decorate

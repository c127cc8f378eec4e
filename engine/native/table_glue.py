"""The table glue: the eight functions the event loop calls (engine/run/loop.py's ``FN``),
written once for every diagram, which read what to call from a table instead of being
generated per structure (engine/native/table.py builds the table, docs/architecture.md,
"The table tier").

Compiled by numba once per installation and cached next to this file, like the loop. A new
structure then needs no numba compile of its own, except for the *adapters* of the calls no
structure had before: an adapter is one call of the text glue (a block's function on views
of the state, signal and parameter vectors) with the bounds of its views read from the
table; it is compiled once per call *kind* (the call's text with its numbers taken out) and
cached, so a diagram edited by a block of a kind already seen compiles nothing.

The table is int64 words at the start of ``P`` (the parameters follow it):

- word 0: where the parameters start (the table's length);
- words 1..8: where each list's entries start, words 9..16 where they end, for the lists
  :data:`LISTS` in that order;
- an entry: :data:`WORDS` words, ``addr`` (the adapter's entry), ``o`` (where its offsets
  are in the table), ``kind`` (0: always, 1: an event's call, 2: a mode choice), ``mask``
  and ``rec`` (an event's call runs when ``M & mask`` or a sample is due), ``stamp`` (a
  pure function of time: called only when ``sig[stamp] != t``, -1: always), ``lo``, ``hi``
  (a mode choice runs when ``dirs[lo:hi]`` has a crossing).

The entries are the text glue's statements (codegen.Stmt) in the text glue's order, so a
run on the table makes the same calls in the same order on the same values as a run on the
text glue (tests/test_first_tier.py compares them exactly).
"""
from __future__ import annotations

from numba import njit, types

from blocksim.engine.native.table import LISTS, WORDS
from blocksim.engine.native.views import at, function_at, ints, ivec
from blocksim.engine.run.loop import (SIG_EVENT_CALLS, SIG_EVENT_UPDATES, SIG_PASS, SIG_RHS,
                                      SIG_SELECT, SIG_SURF, _f8, _hd, _i1, _p)
from blocksim.engine.native.table_abi import ADAPT  # noqa: E402  (an adapter's signature)

assert ADAPT == types.void(_f8, _p, _p, _p, _p, _hd, types.CPointer(types.int64),
                           types.int64, _p, _i1)   # (the loop's types)
_adapter = function_at(types.FunctionType(ADAPT))


@njit(inline="always")
def _run(k, M, rec, t, x, z, sig, P, Hd, f, dirs):
    T = ints(P)
    if dirs is None:        # (a call that chooses no mode: an array of the right type)
        dirs = ivec(T, 1)
    e = T[1 + k]
    end = T[1 + len(LISTS) + k]
    ran = False
    while e < end:
        kind = T[e + 2]
        go = True
        if kind == 1:
            go = (M & T[e + 3]) != 0 or (T[e + 4] != 0 and rec)
        elif kind == 2:
            go = False
            for j in range(T[e + 6], T[e + 7]):
                if dirs[j] != 0:
                    go = True
                    break
        if go:
            s = T[e + 5]
            if s < 0:
                _adapter(T[e])(t, x, z, sig, P, Hd, at(T, T[e + 1]), M, f, dirs)
            elif sig[s] != t:
                _adapter(T[e])(t, x, z, sig, P, Hd, at(T, T[e + 1]), M, f, dirs)
                sig[s] = t
            ran = True
        e += WORDS
    return ran


@njit(SIG_PASS, cache=True, _nrt=False)
def pass_init(t, x, z, sig, P, Hd):
    _run(0, 0, False, t, x, z, sig, P, Hd, x, None)


@njit(SIG_PASS, cache=True, _nrt=False)
def pass_cont(t, x, z, sig, P, Hd):
    _run(1, 0, False, t, x, z, sig, P, Hd, x, None)


@njit(SIG_PASS, cache=True, _nrt=False)
def pass_cont_fresh(t, x, z, sig, P, Hd):
    _run(2, 0, False, t, x, z, sig, P, Hd, x, None)


@njit(SIG_RHS, cache=True, _nrt=False)
def rhs(t, y, z, sig, P, Hd, dx):
    _run(3, 0, False, t, y, z, sig, P, Hd, dx, None)


@njit(SIG_SURF, cache=True, _nrt=False)
def surf(t, x, z, sig, P, Hd, g):
    _run(4, 0, False, t, x, z, sig, P, Hd, g, None)


@njit(SIG_SELECT, cache=True, _nrt=False)
def select_crossed(t, x, z, sig, P, Hd, dirs):
    _run(5, 0, False, t, x, z, sig, P, Hd, x, dirs)


@njit(SIG_EVENT_CALLS, cache=True, _nrt=False)
def event_calls(M, rec, t, x, z, sig, P, Hd):
    _run(6, M, rec, t, x, z, sig, P, Hd, x, None)
    return M       # (no forwarded sources in a table: engine/native/table.py refuses them)


@njit(SIG_EVENT_UPDATES, cache=True, _nrt=False)
def event_updates(M, t, x, z, sig, P, Hd):
    return _run(7, M, False, t, x, z, sig, P, Hd, x, None)


#: in the loop's order (engine/simulate.py passes them as the text glue's)
FUNCTIONS = (pass_init, pass_cont, pass_cont_fresh, rhs, surf, select_crossed, event_calls,
             event_updates)
#: the same under the text glue's names (engine/native/aot_build.py links them so)
GLUE = dict(zip(("_pass_init", "_pass_cont", "_pass_cont_fresh", "_rhs", "_surf",
                 "_select_crossed", "_event_calls", "_event_updates"), FUNCTIONS))

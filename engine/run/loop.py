"""The event loop: the one implementation of the step semantics (docs/semantics.md).

The same code runs two ways. Compiled, it is numba machine code, compiled once per
installation and cached by numba next to this file; as plain Python
(:func:`engine.run.pymode.python_module` executes this file again with ``njit`` doing
nothing), it is the interpreted engine: a Python traceback into a block's own code, pdb
works, and scipy's solvers are reachable. What belongs to one diagram comes in as arguments:
the functions :mod:`engine.native.codegen` generates for it (``FN``: the output passes,
the derivatives, the zero-crossing surfaces and mode choice, the event's calls and updates,
and ``FN[8]``, the seam to an external solver), passed as numba first-class functions when
compiled. Everything else comes in by name (the records below): the diagram's structure
(``Structure``: a record of sizes and modes, the delay lines, the solver's tableau), the
run's arrays (``Arrays``, ``Recording``, ``Clocks``, ``Breaks``, ``Work``), its numbers
(``Settings``) and its *state* (``STATE_DTYPE``: time, step size, flags and counters, one
record that survives a pause; the loop returns to its caller every so many events, for the
progress bar and Ctrl-C). The status codes are :class:`Status`.
Every array belongs to the caller, the solver's work arrays too, and is used here without
its reference count (``run_kernel``): the loop allocates nothing, and returns with status
GROW when a history line or the recording needs more room.

Solvers. Every method of blocksim's own is the loop's and runs both ways, the same arithmetic
in the same order: RK4 and RK8 (fixed step), RK45 and DOP853 (scipy's Dormand-Prince pairs,
their step control and dense output), Radau and BDF (engine/run/implicit.py, as Python too in
the plain-Python run), and ``auto``, the automatic method (RK45 while non-stiff, Radau while
stiff). The plain-Python run alone can take a scipy solver instead (``LSODA``, ODEPACK's, and
the ``scipy.*`` references), reached through ``FN[8]``, the *external solver* seam (``EXT_*``
operations: restart, extend, step, dense output; engine/run/solvers.py). A whole power is
written as a product here and in engine/run/implicit.py: numba multiplies ``x ** 2`` out where
Python calls libm's pow, which rounds otherwise, and the two runs would part in the last bit.
"""
import warnings

import numba
import numpy as np
from numba import types
from numba.core.errors import NumbaExperimentalFeatureWarning

# first-class function types are "experimental" in numba 0.68; the loop relies on them by
# design (tests/test_compiled.py holds both runs to each other), so the warning numba prints
# at every compile of this module is not news for a user
warnings.filterwarnings("ignore", category=NumbaExperimentalFeatureWarning)

try:
    PYTHON = __blocksim_python__        # noqa: F821  (set by engine.run.pymode)
except NameError:
    PYTHON = False
if PYTHON:      # (the implicit kernels as Python too: they call the Python glue's f)
    from blocksim.engine.run.pymode import implicit_module
    implicit = implicit_module()
else:
    from blocksim.engine.run import implicit
from blocksim.engine.run.abi import (  # noqa: F401  (the loop's records and codes)
    AUTO, AUTO_STIFF, BDF, BREAK_OVERFLOW, CHATTER, COUNTERS, DOP853, EXT_DENSE, EXT_EXTEND,
    EXT_RESTART, EXT_STEP, EXTERNAL, GROW, NONFINITE, OK, PAUSED, RADAU, RK4, RK45, RK8, ROOM,
    STATE_DTYPE, STEP_UNDERFLOW, STRUCTURE_DTYPE, Arrays, Breaks, Clocks, Glue, Recording,
    Settings, Status, Structure, Work)
if PYTHON:
    from blocksim.engine.run.pymode import (njit, hdesc as _hdesc, ptr as _ptr, row as _row,
                                            strip as _strip)
else:
    import functools
    from blocksim.engine.native.views import (hdesc as _hdesc, ptr as _ptr, row as _row,
                                                strip as _strip)
    # no reference counting: every array the loop touches is its caller's (run_kernel), and
    # nothing here allocates (numba refuses to compile an allocation then). With it, every
    # call of a function that is not inlined increfs and decrefs each array it is passed,
    # even the stripped arrays, which have no owner (docs/performance.md gives the cost)
    njit = functools.partial(numba.njit, _nrt=False)

_f8 = types.float64
_a1 = types.float64[::1]
_i1 = types.int64[::1]
_a2 = types.float64[:, ::1]
_a3 = types.float64[:, :, ::1]
_i2 = types.int64[:, ::1]
_p = types.CPointer(types.float64)
#: the histories: (t0, t1, vals, meta, fmeta), see engine/block/helpers.py
H_TYPE = types.Tuple((_a2, _a2, _a3, _i2, _a2))
_hd = types.UniTuple(types.intp, 10)
#: signatures of the generated functions (engine/native/codegen.py): the vectors (the
#: state x or y, z, the signals, the parameters, dx, g) as pointers to their data
#: (engine.native.views.ptr), the histories as their descriptor (views.hdesc; the glue
#: makes the arrays again where it reads them, views.hist); the _call_* functions below
#: pass them so
SIG_PASS = types.void(_f8, _p, _p, _p, _p, _hd)
SIG_RHS = types.void(_f8, _p, _p, _p, _p, _hd, _p)
SIG_SURF = types.void(_f8, _p, _p, _p, _p, _hd, _p)
SIG_SELECT = types.void(_f8, _p, _p, _p, _p, _hd, _i1)
#: (returns the event's sources with those its blocks forwarded: docs/semantics.md, "Events
#: that blocks fire")
SIG_EVENT_CALLS = types.int64(types.int64, types.boolean, _f8, _p, _p, _p, _p, _hd)
SIG_EVENT_UPDATES = types.boolean(types.int64, _f8, _p, _p, _p, _p, _hd)
#: the external solver: ``ext(op, t, y, t_bound, out) -> float`` (EXT_* below)
SIG_EXT = types.float64(types.int64, _f8, _a1, _f8, _a1)
_FT = [types.FunctionType(s) for s in (SIG_PASS, SIG_PASS, SIG_PASS, SIG_RHS, SIG_SURF,
                                        SIG_SELECT, SIG_EVENT_CALLS, SIG_EVENT_UPDATES,
                                        SIG_EXT)]
_rec = types.Array(numba.from_dtype(STRUCTURE_DTYPE), 1, "C")
_state = types.Array(numba.from_dtype(STATE_DTYPE), 1, "C")
RUN_SIG = types.void(
    *_FT,
    types.NamedTuple((_rec, _i2, _a2, _a1, _a1, _a1, _a2), Structure),
    types.NamedTuple((_a1, _a1, _a1, _a1, _a2, _a1, _i1), Arrays),
    H_TYPE,
    types.NamedTuple((_a1, _a2, _i1), Recording),
    types.NamedTuple((_i1, _a1, _a1, _a1, _a1, _i1, _i1), Clocks),
    types.NamedTuple((_a2, _i1, _i1, _a1), Breaks),
    types.NamedTuple((_a2, _a1, _a1, _a1, _a2, _a1, _a1, _a1, _a1, _a1, _a1, _a2, _a2), Work),
    types.NamedTuple((_f8,) * 9 + (types.int64, types.int64, _f8, types.int64, types.int64),
                     Settings),
    _state,
    numba.typeof(implicit.make_work(2)),
    types.Array(numba.from_dtype(implicit.STATE_DTYPE), 1, "C"))



# the generated functions of a diagram without zero crossings or updates (engine/native/codegen.py
# uses these instead of compiling empty ones for each diagram)
@njit(SIG_SURF, cache=True)
def none_surf(t, x, z, sig, P, H, g):
    pass


@njit(SIG_SELECT, cache=True)
def none_select(t, x, z, sig, P, H, dirs):
    pass


@njit(SIG_EVENT_UPDATES, cache=True)
def none_updates(M, t, x, z, sig, P, H):
    return False


@njit(SIG_EXT, cache=True)
def none_ext(op, t, y, t_bound, out):
    """No external solver (the compiled run: its methods are the loop's own)."""
    return np.nan


# the calls of the generated functions: their vectors as pointers (views.ptr: one word each
# instead of an array's seven), the histories as their descriptor (views.hdesc: 10 words
# instead of 47); the arrays themselves in the plain-Python run
@njit(cache=True, inline='always')
def _call_pass(f, t, x, z, sig, P, H):
    f(t, _ptr(x), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H))


@njit(cache=True, inline='always')
def _call_f(f, t, y, z, sig, P, H, out):
    """The derivatives (out = dx) or the surfaces (out = g)."""
    f(t, _ptr(y), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H), _ptr(out))


@njit(cache=True, inline='always')
def _call_select(f, t, x, z, sig, P, H, dirs):
    f(t, _ptr(x), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H), dirs)


@njit(cache=True, inline='always')
def _call_event(f, M, rec, t, x, z, sig, P, H):
    return f(M, rec, t, _ptr(x), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H))


@njit(cache=True, inline='always')
def _call_updates(f, M, t, x, z, sig, P, H):
    return f(M, t, _ptr(x), _ptr(z), _ptr(sig), _ptr(P), _hdesc(H))


@njit(cache=True, inline='always')
def _sgn(v):
    return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


@njit(cache=True, inline='always')
def _finite(x, sig):
    """Whether x and sig are all finite: an or of element tests without an early exit (a
    sum's chain of dependent adds cost 50 ns for the paper's 40 values at every event;
    element tests with an early exit took 18-28 ns for 34 values in a micro-benchmark,
    these 11-16 ns)."""
    bad = False
    for i in range(x.size):
        bad |= not abs(x[i]) < np.inf
    for i in range(sig.size):
        bad |= not abs(sig[i]) < np.inf
    return not bad


#: the implicit kernels' work arrays, by name (engine/run/implicit.py's Work; checked below)
_WORK_FIELDS = ('D', 'J', 'J2', 'LU', 'piv', 'LUc', 'pivc', 'yp', 'psi', 'dd', 'fv', 'dy', 'scale', 'ytmp', 'yj', 'fj', 'f0', 'yc', 'y_old', 'err', 'cv', 'Z', 'F', 'Wt', 'Q', 'R', 'U', 'RU', 'dtmp', 'sv1', 'sv2')
assert implicit.Work._fields == _WORK_FIELDS, "engine/run/implicit.py's Work changed: update _strip_work"


@njit(cache=True, inline='always')
def _strip_work(W):
    """The implicit kernels' work arrays without reference counts (views.strip): the
    inlined solver step passes them on, and 31 atomic reference-count operations each way
    per step cost the paper's run 1.7x (measured)."""
    return implicit.Work(
        _strip(W.D),
        _strip(W.J),
        _strip(W.J2),
        _strip(W.LU),
        _strip(W.piv),
        _strip(W.LUc),
        _strip(W.pivc),
        _strip(W.yp),
        _strip(W.psi),
        _strip(W.dd),
        _strip(W.fv),
        _strip(W.dy),
        _strip(W.scale),
        _strip(W.ytmp),
        _strip(W.yj),
        _strip(W.fj),
        _strip(W.f0),
        _strip(W.yc),
        _strip(W.y_old),
        _strip(W.err),
        _strip(W.cv),
        _strip(W.Z),
        _strip(W.F),
        _strip(W.Wt),
        _strip(W.Q),
        _strip(W.R),
        _strip(W.U),
        _strip(W.RU),
        _strip(W.dtmp),
        _strip(W.sv1),
        _strip(W.sv2))


# ---- histories -----------------------------------------------------------------------------
@njit(cache=True)
def _hist_compact(H, l):
    """Move the live entries of line ``l`` to the front of its arrays."""
    t0, t1, vals, meta, fmeta = H
    start = meta[l, 0]
    live = meta[l, 1] - start
    for k in range(live):
        t0[l, k] = t0[l, start + k]
        t1[l, k] = t1[l, start + k]
        for j in range(vals.shape[2]):
            vals[l, k, j] = vals[l, start + k, j]
    hint = meta[l, 2] - start
    meta[l, 2] = hint if hint > 0 else 0
    meta[l, 0] = 0
    meta[l, 1] = live


@njit(cache=True, inline='always')
def _room(H, n_lines, st, rec_t, rec_on):
    """Whether every history line and the recording have ROOM free entries, compacting a
    line whose live part is at most half its arrays; False: the caller grows them (the
    loop allocates nothing, so its arrays carry no reference counts)."""
    t0, t1, vals, meta, fmeta = H
    cap = t0.shape[1]
    for l in range(n_lines):
        if cap - meta[l, 1] < ROOM:
            if meta[l, 1] - meta[l, 0] > cap // 2:
                return False
            _hist_compact(H, l)
    if rec_on and rec_t.size - st.n_rec < ROOM + st.rec_room:
        return False
    return True


@njit(cache=True, inline='always')
def _hist_slot(H, l, st):
    """The next free entry of line ``l``, or -1 (and st.overflow set) when there is none:
    not reached, _room keeps ROOM free, but a write past the arrays would corrupt memory."""
    t0, t1, vals, meta, fmeta = H
    n = meta[l, 1]
    if n < t0.shape[1]:
        return n
    if meta[l, 0] > 0:
        _hist_compact(H, l)
        return meta[l, 1]
    st.overflow = 2
    return -1


@njit(cache=True, inline='always')
def _mark_point(st, t, ttol):
    """A point of the run (an event, a solver step's start when there are states): the
    points Xcos's delay buffers sample at; a piecewise-constant entry keeps the last one
    before it (its t1), where ``semantics: xcos`` starts the linear ramp to its value."""
    if t > st.t_point + ttol:
        st.t_point_prev = st.t_point
        st.t_point = t


@njit(cache=True, inline='always')
def _hist_append_value(H, l, t, sig, src, size, st):
    t0, t1, vals, meta, fmeta = H
    n = meta[l, 1]
    if n > 0 and t0[l, n - 1] == t:        # same instant: the later value wins
        for j in range(size):
            vals[l, n - 1, j] = sig[src + j]
        return
    i = _hist_slot(H, l, st)
    if i < 0:
        return
    for j in range(size):
        vals[l, i, j] = sig[src + j]
    t0[l, i] = t
    t1[l, i] = st.t_point if st.t_point < t - fmeta[l, 1] else st.t_point_prev
    meta[l, 1] = i + 1


@njit(cache=True)
def _hist_append_segment(H, l, a, b, v0, v1, v2, v3, size, st):
    i = _hist_slot(H, l, st)
    if i < 0:
        return
    t0, t1, vals, meta, fmeta = H
    for j in range(size):
        vals[l, i, j] = v0[j]
        vals[l, i, size + j] = v1[j]
        vals[l, i, 2 * size + j] = v2[j]
        vals[l, i, 3 * size + j] = v3[j]
    t0[l, i] = a
    t1[l, i] = b
    meta[l, 1] = i + 1


@njit(cache=True, inline='always')
def _hist_prune(H, l, now):
    t0, t1, vals, meta, fmeta = H
    md = fmeta[l, 0]
    if not md < np.inf:
        return
    horizon = now - md * (1 + 1e-9) - 1e-12
    n = meta[l, 1]
    k = meta[l, 0]
    if meta[l, 4] != 0:
        while k + 1 < n and t0[l, k + 1] <= horizon:
            k += 1
    else:
        while k < n - 1 and t1[l, k] < horizon:
            k += 1
    meta[l, 0] = k


# ---- recording -----------------------------------------------------------------------------
@njit(cache=True, inline='always')
def _take(t, sig, rec_idx, rec_t, rec_v, st, dec):
    st.rec_count += 1
    if dec != 1 and (st.rec_count - 1) % dec:
        return
    n = st.n_rec
    if n >= rec_t.size:         # (not reached: _room keeps ROOM free; the caller checks)
        st.overflow = 1
        return
    rec_t[n] = t
    for j in range(rec_idx.size):
        rec_v[j, n] = sig[rec_idx[j]]       # (one row per recorded entry)
    st.n_rec = n + 1


# ---- the solver step -----------------------------------------------------------------------
@njit(cache=True)
def _rms(v):
    s = 0.0
    for i in range(v.size):
        s += v[i] * v[i]
    return np.sqrt(s / v.size) if v.size else 0.0


@njit(cache=True)
def _initial_step(FN, C, t0, y0, t_bound, max_step, f0, rtol, atol, z, sig, P, H, st, tmp, f1,
                  order):
    _rhs = FN.rhs
    # scipy.integrate._ivp.common.select_initial_step for an error estimator of ``order``
    if y0.size == 0:
        return np.inf
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    d0 = 0.0
    d1 = 0.0
    for i in range(y0.size):
        sc = atol + abs(y0[i]) * rtol
        v = y0[i] / sc
        d0 += v * v
        v = f0[i] / sc
        d1 += v * v
    d0 = np.sqrt(d0 / y0.size)
    d1 = np.sqrt(d1 / y0.size)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(y0.size):
        tmp[i] = y0[i] + h0 * f0[i]
    _call_f(_rhs, t0 + h0, tmp, z, sig, P, H, f1)
    st.rhs_evaluations += 1
    d2 = 0.0
    for i in range(y0.size):
        sc = atol + abs(y0[i]) * rtol
        v = (f1[i] - f0[i]) / sc
        d2 += v * v
    d2 = np.sqrt(d2 / y0.size) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / (order + 1))
    return min(100 * h0, h1, interval, max_step)


@njit(cache=True, inline='always')
def _is_implicit(METHOD, st):
    """Whether the step is the implicit kernels' (BDF, Radau, or the automatic method while
    it is in its stiff phase)."""
    return METHOD == BDF or METHOD == RADAU or (METHOD == AUTO and st.stiff == 1)


@njit(cache=True)
def _settle_phase(FN, C, t, x, K, st, z, sig, P, H, IW, IS):
    """The automatic method enters the phase its last step decided (2: stiff, 3: non-stiff),
    at (t, x), the end of that step: BDF starts with the step size the explicit pair had and
    f(t, x) in K[0] (FSAL); the explicit pair starts with BDF's step size."""
    if st.stiff == 2:
        st.stiff = 1
        st.method_switches += 1
        IS[0].h_abs = st.h_abs
        if AUTO_STIFF == RADAU:
            implicit.radau_start(FN.rhs, t, x, _row(K, 0), st.h_abs, z, sig, P, H, IW, IS)
        else:
            implicit.bdf_start(FN.rhs, t, x, _row(K, 0), st.h_abs, z, sig, P, H, IW, IS)
    elif st.stiff == 3:
        st.stiff = 0
        st.method_switches += 1
        st.n_stiff = 0
        st.n_nonstiff = 0
        st.f_valid = 0


@njit(cache=True, inline='always')
def _restart(FN, C, t, x, t_target, K, st, z, sig, P, H, tmp, fb, fresh, rtol, atol,
             max_step, first_step):
    """(Re)start the solver at (t, x) after a discontinuity, keeping what is still valid: the
    step size (all methods), the Jacobian (the implicit ones; a stale one is a good Newton
    matrix and a failing Newton iteration evaluates a new one), the automatic method's phase.
    ``fresh``: the run's first start, which chooses the first step."""
    _rhs = FN.rhs
    METHOD = C.cfg[0].method
    n = x.size
    if st.stiff == 3:
        st.stiff = 0
        st.method_switches += 1
    elif st.stiff == 2:
        st.stiff = 1
        st.method_switches += 1
    st.f_valid = 0
    if n == 0:
        return
    if METHOD == EXTERNAL:
        FN.external(EXT_RESTART, t, x, t_target, x)
        return
    if METHOD == RK4 or METHOD == RK8:
        return
    _call_f(_rhs, t, x, z, sig, P, H, _row(K, 0))
    st.rhs_evaluations += 1
    st.f_valid = 1
    if fresh:
        if first_step > 0:
            st.h_abs = min(first_step, t_target - t)
        else:
            order = 4                   # (scipy's error-estimator orders)
            if METHOD == DOP853:
                order = 7
            elif METHOD == BDF:
                order = 1
            elif METHOD == RADAU:
                order = 3
            st.h_abs = _initial_step(FN, C, t, x, t_target, max_step, _row(K, 0), rtol,
                                     atol, z, sig, P, H, st, tmp, fb, order)


@njit(cache=True)
def _restart_implicit(FN, C, t, x, K, st, z, sig, P, H, IW, IS, max_step):
    """The implicit kernels' part of a restart (after _restart, which put f(t, x) in K[0]);
    apart so that the explicit methods' calls never pass the kernels' work arrays (a tuple
    of 30 arrays: their reference counts cost more than an explicit step)."""
    METHOD = C.cfg[0].method
    IS[0].h_abs = min(st.h_abs, max_step)
    if METHOD == RADAU or (METHOD == AUTO and AUTO_STIFF == RADAU):
        implicit.radau_start(FN.rhs, t, x, _row(K, 0), IS[0].h_abs, z, sig, P, H, IW, IS)
    else:
        implicit.bdf_start(FN.rhs, t, x, _row(K, 0), IS[0].h_abs, z, sig, P, H, IW, IS)


@njit(cache=True, inline='always')
def _step(FN, C, t, y, t_bound, K, ynew, tmp, st, h_fixed, rtol, atol, max_step, z, sig, P, H,
          IW, IS, Q):
    """One step from (t, y) towards t_bound. K[0] holds f(t, y) when st.f_valid; on return
    ynew holds the new state, K the stages (K[NSTAGES] = f(t_new, ynew) for the embedded
    pairs) and the returned t_new > t, or t_new = t for a failed step (step size underflow)."""
    _rhs = FN.rhs
    METHOD = C.cfg[0].method
    NSTAGES = C.cfg[0].n_stages
    RK_A = C.rk_a
    RK_B = C.rk_b
    RK_C = C.rk_c
    n = y.size
    if n == 0:
        hh = t_bound - t
        if hh > max_step * (1 + 1e-9):
            return t + max_step
        return t_bound
    if METHOD == EXTERNAL:
        t_new = FN.external(EXT_STEP, t, y, t_bound, ynew)
        return t_new if t_new == t_new else t       # NaN: the solver failed
    if _is_implicit(METHOD, st):
        return _step_implicit(FN, C, t, y, t_bound, K, ynew, st, rtol, atol, max_step,
                              z, sig, P, H, IW, IS, Q)
    if st.f_valid == 0:
        _call_f(_rhs, t, y, z, sig, P, H, _row(K, 0))
        st.rhs_evaluations += 1
        st.f_valid = 1
    if METHOD == RK4 or METHOD == RK8:     # fixed step: RK4 (classic) or RK8 (DOP853's 8th)
        h = h_fixed
        remaining = t_bound - t
        if remaining <= h * (1 + 1e-9):
            h = remaining
            t_new = t_bound
        else:
            t_new = t + h
        if METHOD == RK4:
            k1 = _row(K, 0)
            for i in range(n):
                tmp[i] = y[i] + 0.5 * h * k1[i]
            _call_f(_rhs, t + 0.5 * h, tmp, z, sig, P, H, _row(K, 1))
            for i in range(n):
                tmp[i] = y[i] + 0.5 * h * K[1, i]
            _call_f(_rhs, t + 0.5 * h, tmp, z, sig, P, H, _row(K, 2))
            for i in range(n):
                tmp[i] = y[i] + h * K[2, i]
            _call_f(_rhs, t_new, tmp, z, sig, P, H, _row(K, 3))
            st.rhs_evaluations += 3
            for i in range(n):
                ynew[i] = y[i] + (h / 6.0) * (k1[i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
        else:
            for s in range(1, NSTAGES):
                for i in range(n):
                    acc = 0.0
                    for j in range(s):
                        acc += RK_A[s, j] * K[j, i]
                    tmp[i] = y[i] + h * acc
                _call_f(_rhs, t + RK_C[s] * h, tmp, z, sig, P, H, _row(K, s))
            st.rhs_evaluations += NSTAGES - 1
            for i in range(n):
                acc = 0.0
                for j in range(NSTAGES):
                    acc += RK_B[j] * K[j, i]
                ynew[i] = y[i] + h * acc
        st.f_valid = 0       # f(t_new) is computed when something needs it
        return t_new
    return _step_embedded(FN, C, t, y, t_bound, K, ynew, tmp, st, rtol, atol, max_step,
                          z, sig, P, H)


@njit(cache=True)
def _step_embedded(FN, C, t, y, t_bound, K, ynew, tmp, st, rtol, atol, max_step, z, sig, P,
                   H):
    """An adaptive step of an embedded explicit pair, scipy's RungeKutta._step_impl: the
    Dormand-Prince 5(4) pair (RK45, and the automatic method's non-stiff phase) or DOP853
    with its 5th and 3rd order estimators. After an accepted step, Hairer's stiffness test
    (h·|Δf|/|Δy| between the last stage and the new end point against the pair's stability
    boundary, 3.25 or DOP853's 6.1): 15 times of late switch the automatic method to its
    stiff phase, and make the driver warn on RK45 and DOP853 (``st.n_stiff``,
    ``st.stiffness`` the last |Δf|/|Δy|)."""
    _rhs = FN.rhs
    METHOD = C.cfg[0].method
    NSTAGES = C.cfg[0].n_stages
    RK_A = C.rk_a
    RK_B = C.rk_b
    RK_C = C.rk_c
    RK_E = C.rk_e
    n = y.size
    is853 = METHOD == DOP853
    exponent = -1.0 / 8.0 if is853 else -1.0 / 5.0
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    h_abs = st.h_abs
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    while True:
        if h_abs < min_step:
            return t
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        for s in range(1, NSTAGES):
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += RK_A[s, j] * K[j, i]
                tmp[i] = y[i] + acc * h
            _call_f(_rhs, t + RK_C[s] * h, tmp, z, sig, P, H, _row(K, s))
        for i in range(n):
            acc = 0.0
            for j in range(NSTAGES):
                acc += K[j, i] * RK_B[j]
            ynew[i] = y[i] + h * acc
        _call_f(_rhs, t + h, ynew, z, sig, P, H, _row(K, NSTAGES))
        st.rhs_evaluations += NSTAGES
        if is853:
            e5 = 0.0
            e3 = 0.0
            for i in range(n):
                a5 = 0.0
                a3 = 0.0
                for j in range(NSTAGES + 1):
                    a5 += K[j, i] * RK_E[j]
                    a3 += K[j, i] * RK_E[NSTAGES + 1 + j]
                sc = atol + max(abs(y[i]), abs(ynew[i])) * rtol
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = h_abs * e5 / np.sqrt((e5 + 0.01 * e3) * n)
        else:
            err = 0.0
            for i in range(n):
                acc = 0.0
                for j in range(NSTAGES + 1):
                    acc += K[j, i] * RK_E[j]
                sc = atol + max(abs(y[i]), abs(ynew[i])) * rtol
                e = acc * h / sc
                err += e * e
            err = np.sqrt(err / n)
        if err < 1:
            if err == 0:
                factor = 10.0
            else:
                factor = min(10.0, 0.9 * err ** exponent)
            if rejected:
                factor = min(1.0, factor)
            if METHOD == AUTO or METHOD == RK45 or is853:
                # Hairer's test: tmp is the last stage's point (c = 1), K[NSTAGES - 1] its f;
                # |df|/|dy| estimates |lambda| along the step, against the pair's stability
                # boundary (DOPRI5 3.25, DOP853 6.1); RK45 and DOP853 only count (the run's
                # driver warns, engine/simulate.py), the automatic method switches
                num = 0.0
                den = 0.0
                for i in range(n):
                    dk = K[NSTAGES, i] - K[NSTAGES - 1, i]
                    dd = ynew[i] - tmp[i]
                    num += dk * dk
                    den += dd * dd
                if den > 0 and h_abs * np.sqrt(num / den) > (6.1 if is853 else 3.25):
                    st.n_nonstiff = 0
                    st.n_stiff += 1
                    st.stiffness = np.sqrt(num / den)
                    if METHOD == AUTO and st.n_stiff >= 15:
                        st.stiff = 2            # (becomes 1 at the end of this step)
                else:
                    st.n_nonstiff += 1
                    if st.n_nonstiff >= 6:
                        st.n_stiff = 0
            h_abs *= factor
            break
        h_abs *= max(0.2, 0.9 * err ** exponent)
        rejected = True
    st.h_abs = h_abs
    return t_new


@njit(cache=True)
def _step_implicit(FN, C, t, y, t_bound, K, ynew, st, rtol, atol, max_step, z, sig, P, H,
                   IW, IS, Q):
    """A step of the implicit kernels (engine/run/implicit.py), their counters added to the
    run's. The automatic method checks every 50 steps whether the problem is still stiff:
    when the explicit pair would have been stable at the largest step its stiff member took
    in those 50 (h·ρ(J) below half the pair's stability boundary 3.25, ρ by power iteration
    on a Jacobian at the current point) it switches back. The largest, not the last: after
    each clock tick the step shrinks while a fast mode's transient is resolved, which is no
    sign that the problem stopped being stiff (switching there made the DC motor example
    thrash, 1,647 switches in 20,000 ticks)."""
    _rhs = FN.rhs
    METHOD = C.cfg[0].method
    nfev0 = IS[0].nfev
    njev0 = IS[0].njev
    nlu0 = IS[0].nlu
    if METHOD == RADAU or (METHOD == AUTO and AUTO_STIFF == RADAU):
        t_new = implicit.radau_step(_rhs, t, y, t_bound, max_step, rtol, atol, z, sig, P, H,
                                    IW, IS, ynew)
    else:
        t_new = implicit.bdf_step(_rhs, t, y, t_bound, max_step, rtol, atol, z, sig, P, H,
                                  IW, IS, ynew)
    if METHOD == AUTO and t_new > t:
        st.n_stiff += 1
        st.h_window = max(st.h_window, t_new - t)
        if st.n_stiff >= 50:
            if IS[0].njev == njev0:         # a Jacobian at the new point, for the test
                _call_f(_rhs, t_new, ynew, z, sig, P, H, _row(K, 1))
                IS[0].nfev += 1
                implicit.jacobian(_rhs, t_new, ynew, _row(K, 1), z, sig, P, H, IW, IS)
            st.n_stiff = 0
            rho = implicit.spectral_radius(IW, 20)
            if st.h_window * rho < 0.5 * 3.25:
                st.stiff = 3                    # (becomes 0 at the end of this step)
            st.h_window = 0.0
    st.rhs_evaluations += IS[0].nfev - nfev0
    st.jacobians += IS[0].njev - njev0
    st.lu_decompositions += IS[0].nlu - nlu0
    st.h_abs = IS[0].h_abs
    if t_new > t:       # the step's dense output, where _dense reads it (Q, n x 7)
        n = y.size
        if METHOD == BDF or (METHOD == AUTO and AUTO_STIFF == BDF):
            for k in range(IS[0].order + 1):
                for i in range(n):
                    Q[i, k] = IW.D[k, i]
        else:
            for i in range(n):
                Q[i, 0] = IW.y_old[i]
                Q[i, 1] = IW.Q[0, i]
                Q[i, 2] = IW.Q[1, i]
                Q[i, 3] = IW.Q[2, i]
    return t_new


@njit(cache=True)
def _dense(FN, C, tq, out, a, b, ya, yb, K, fb, Q, st, IS):
    """The last step's dense output at tq: cubic Hermite (fixed step; fb = f(b)), scipy's
    RK45 quartic or DOP853 7th-degree interpolant (Q, filled by _prepare_dense), or the
    implicit kernels' polynomial."""
    METHOD = C.cfg[0].method
    n = ya.size
    h = b - a
    if n == 0:
        return
    if METHOD == EXTERNAL:
        FN.external(EXT_DENSE, tq, ya, b, out)
        return
    stiff_auto = METHOD == AUTO and (st.stiff == 1 or st.stiff == 3)
    if METHOD == BDF or (stiff_auto and AUTO_STIFF == BDF):
        # implicit.bdf_dense's polynomial, on the differences _step_implicit copied into Q
        t = IS[0].t
        hh = IS[0].h_abs
        for i in range(n):
            out[i] = Q[i, 0]
        pr = 1.0
        for k in range(IS[0].order):
            pr *= (tq - (t - hh * k)) / (hh * (1 + k))
            for i in range(n):
                out[i] += Q[i, k + 1] * pr
        return
    if METHOD == RADAU or stiff_auto:
        # implicit.radau_dense's polynomial: y_old in Q[:, 0], its coefficients in Q[:, 1:4]
        t_old = IS[0].t_old
        hh = IS[0].t - t_old
        xq = (tq - t_old) / hh if hh != 0.0 else 0.0
        for i in range(n):
            out[i] = Q[i, 0] + xq * (Q[i, 1] + xq * (Q[i, 2] + xq * Q[i, 3]))
        return
    if METHOD == RK45 or METHOD == AUTO:
        x = (tq - a) / h
        for i in range(n):
            acc = 0.0
            pw = x
            for j in range(4):
                acc += Q[i, j] * pw
                pw *= x
            out[i] = ya[i] + h * acc
        return
    if METHOD == DOP853:
        x = (tq - a) / h
        for i in range(n):
            acc = 0.0
            for k in range(7):
                acc += Q[i, 6 - k]
                if k % 2 == 0:
                    acc *= x
                else:
                    acc *= 1 - x
            out[i] = ya[i] + acc
        return
    if h == 0:
        for i in range(n):
            out[i] = yb[i]
        return
    s = (tq - a) / h
    r2 = (1 - s) * (1 - s)
    h00 = (1 + 2 * s) * r2
    h10 = s * r2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    f0 = _row(K, 0)
    for i in range(n):
        out[i] = h00 * ya[i] + h10 * h * f0[i] + h01 * yb[i] + h11 * h * fb[i]


@njit(cache=True)
def _prepare_dense(FN, C, a, b, ya, yb, K, fb, Q, st, z, sig, P, H, tmp):
    """Make the last step's dense output available (f at its end, RK45's Q, DOP853's three
    extra stages and F; the implicit methods have theirs already)."""
    _rhs = FN.rhs
    METHOD = C.cfg[0].method
    NSTAGES = C.cfg[0].n_stages
    RK_A = C.rk_a
    RK_C = C.rk_c
    RK_P = C.rk_p
    n = yb.size
    if n == 0 or METHOD == EXTERNAL or _is_implicit(METHOD, st) or st.stiff == 3:
        return
    if METHOD == RK45 or METHOD == AUTO:
        for i in range(n):
            for j in range(4):
                acc = 0.0
                for s in range(NSTAGES + 1):
                    acc += K[s, i] * RK_P[s, j]
                Q[i, j] = acc
        return
    if METHOD == DOP853:
        h = b - a
        for s in range(NSTAGES + 1, NSTAGES + 4):
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += K[j, i] * RK_A[s, j]
                tmp[i] = ya[i] + acc * h
            _call_f(_rhs, a + RK_C[s] * h, tmp, z, sig, P, H, _row(K, s))
        st.rhs_evaluations += 3
        for i in range(n):
            dy = yb[i] - ya[i]
            Q[i, 0] = dy
            Q[i, 1] = h * K[0, i] - dy
            Q[i, 2] = 2 * dy - h * (K[NSTAGES, i] + K[0, i])
            for r in range(4):
                acc = 0.0
                for s in range(NSTAGES + 4):
                    acc += RK_P[r, s] * K[s, i]
                Q[i, 3 + r] = h * acc
        # the extra stages left the signals at an interior point: back to the step's end,
        # where the loop expects them (the embedded pairs' last f is at the end)
        _call_pass(FN.pass_cont, b, yb, z, sig, P, H)
        st.output_passes += 1
        return
    if st.f_valid == 0:
        _call_f(_rhs, b, yb, z, sig, P, H, fb)
        st.rhs_evaluations += 1
        st.f_valid = 2      # fb is f(b): the next step takes it as its first stage


@njit(cache=True, inline='always')
def _earliest_break(bq, bqh, bqt):
    best = -1
    tb = np.inf
    cap = bq.shape[1]
    for l in range(bq.shape[0]):
        if bqh[l] < bqt[l]:
            v = bq[l, bqh[l] % cap]
            if v < tb:
                tb = v
                best = l
    return best


@njit(cache=True, inline='always')
def _push_break(l, t, bq, bqh, bqt, lb_delay):
    d = lb_delay[l]
    if not d == d:       # NaN: this line makes no breakpoints
        return True
    cap = bq.shape[1]
    if bqt[l] - bqh[l] >= cap:
        return False
    bq[l, bqt[l] % cap] = t + d
    bqt[l] += 1
    return True


@njit(cache=True, inline='always')
def _program(N_SRC, per, off, cnext, seq, z, t, ttol):
    """The sources a block fires at the time in one of its discrete states (period NaN,
    offset: the state's index): their next times from those states, a time before now
    meaning none (as Xcos's negative delay); True if one changed (docs/semantics.md,
    "Events that blocks fire")."""
    changed = False
    for s in range(N_SRC):
        if per[s] != per[s]:
            v = z[int(off[s])]
            if v < t - ttol:
                v = np.inf
            if v != cnext[s]:
                cnext[s] = v
                if v < np.inf:
                    top = 0
                    for q in range(N_SRC):
                        if seq[q] > top:
                            top = seq[q]
                    seq[s] = top + 1      # queued now: after the events already due
                changed = True
    return changed


@njit(cache=True, inline='always')
def _next_event(FN, C, ck, cnext, bq, bqh, bqt, ttol):
    N_SRC = C.cfg[0].n_sources
    tmin = np.inf
    for s in range(N_SRC):
        if cnext[s] < tmin:
            tmin = cnext[s]
    l = _earliest_break(bq, bqh, bqt)
    if l >= 0:
        tb = bq[l, bqh[l] % bq.shape[1]]
        if tb < tmin - ttol:
            return tb, 0
    M = 0
    if tmin < np.inf:
        for s in range(N_SRC):
            if cnext[s] - tmin <= ttol:
                M |= 1 << s
    return tmin, M


@njit(cache=True, inline='always')
def _is_grid_point(t, st, rec_every, t0, ttol, consume):
    tg = t0 + st.rec_k * rec_every
    if abs(tg - t) <= ttol:
        if consume:
            st.rec_k += 1
        return True
    return False


@njit(cache=True, inline='always')
def _sample_point(FN, C, t, sig, rec_idx, rec_t, rec_v, st, rec_dec, rec_every, t0, ttol):
    REC_MODE = C.cfg[0].rec_mode
    if rec_idx.size == 0:
        return
    if REC_MODE == 0:
        _take(t, sig, rec_idx, rec_t, rec_v, st, rec_dec)
    elif REC_MODE == 1 and _is_grid_point(t, st, rec_every, t0, ttol, True):
        _take(t0 + (st.rec_k - 1) * rec_every, sig, rec_idx, rec_t, rec_v, st, rec_dec)


@njit(cache=True, inline='always')
def _after_point(FN, C, t, x, sig, H, dl_last):
    LINES = C.lines
    N_LINES = C.cfg[0].n_lines
    for l in range(N_LINES):
        if not LINES[l, 0]:
            for j in range(LINES[l, 2]):
                dl_last[l, j] = sig[LINES[l, 1] + j]
        _hist_prune(H, l, t)
    return _finite(x, sig)


@njit(cache=True)
def _reselect_all(FN, C, t, x, z, sig, P, H, g, zc_sign, st):
    _pass_cont_fresh = FN.pass_cont_fresh
    _surf = FN.surf
    N_ZC = C.cfg[0].n_zc
    if N_ZC == 0:
        return
    _call_pass(_pass_cont_fresh, t, x, z, sig, P, H)
    st.output_passes += 1
    _call_f(_surf, t, x, z, sig, P, H, g)
    for i in range(N_ZC):
        zc_sign[i] = _sgn(g[i])


@njit(cache=True)
def _switch(FN, C, t, x, z, sig, P, H, dirs, zb, st):
    _pass_cont = FN.pass_cont
    _select_crossed = FN.select_crossed
    _call_pass(_pass_cont, t, x, z, sig, P, H)
    st.output_passes += 1
    for i in range(z.size):
        zb[i] = z[i]
    _call_select(_select_crossed, t, x, z, sig, P, H, dirs)
    changed = False
    for i in range(z.size):
        if zb[i] != z[i]:
            changed = True
    if changed:
        _call_pass(_pass_cont, t, x, z, sig, P, H)
        st.output_passes += 1
    return changed


@njit(cache=True)
def _g_at(FN, C, tq, xq, a, b, xa, yb, K, fb, Q, z, sig, P, H, st, gq, IS):
    _pass_cont = FN.pass_cont
    _surf = FN.surf
    st.root_find_evaluations += 1
    _dense(FN, C, tq, xq, a, b, xa, yb, K, fb, Q, st, IS)
    _call_pass(_pass_cont, tq, xq, z, sig, P, H)
    st.output_passes += 1
    _call_f(_surf, tq, xq, z, sig, P, H, gq)


@njit(cache=True)
def _locate(FN, C, a, b_loc, g_b, dirs, xq, xa, yb, K, fb, Q, b_step, zc_sign, z, sig, P, H,
            st, gq, IS):
    """Earliest crossing in (a, b_loc]: Illinois on the dense output (Run._locate). Fills
    dirs; returns t_c just past the root."""
    _pass_cont = FN.pass_cont
    _surf = FN.surf
    N_ZC = C.cfg[0].n_zc
    t_c = b_loc
    for i in range(N_ZC):
        s_lo = zc_sign[i]
        if not (s_lo != 0 and _sgn(g_b[i]) != s_lo):
            continue
        lo, hi = a, t_c
        if hi < b_loc:
            _g_at(FN, C, hi, xq, a, b_step, xa, yb, K, fb, Q, z, sig, P, H, st, gq, IS)
            if _sgn(gq[i]) == s_lo:
                continue
        _g_at(FN, C, lo, xq, a, b_step, xa, yb, K, fb, Q, z, sig, P, H, st, gq, IS)
        f_lo = gq[i]
        _g_at(FN, C, hi, xq, a, b_step, xa, yb, K, fb, Q, z, sig, P, H, st, gq, IS)
        f_hi = gq[i]
        if _sgn(f_lo) != s_lo:
            t_c = lo
            continue
        xtol = 1e-12 * max(1.0, abs(hi))
        side = 0
        for _ in range(200):
            if hi - lo <= xtol:
                break
            tm = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
            if not (lo < tm < hi):
                tm = 0.5 * (lo + hi)
            _g_at(FN, C, tm, xq, a, b_step, xa, yb, K, fb, Q, z, sig, P, H, st, gq, IS)
            fm = gq[i]
            if _sgn(fm) == s_lo:
                lo, f_lo = tm, fm
                if side == -1:
                    f_hi *= 0.5
                side = -1
            else:
                hi, f_hi = tm, fm
                if side == 1:
                    f_lo *= 0.5
                side = 1
        t_c = hi
    _dense(FN, C, t_c, xq, a, b_step, xa, yb, K, fb, Q, st, IS)
    _call_pass(_pass_cont, t_c, xq, z, sig, P, H)
    st.output_passes += 1
    _call_f(_surf, t_c, xq, z, sig, P, H, gq)
    for i in range(N_ZC):
        dirs[i] = 0
        if zc_sign[i] != 0 and _sgn(gq[i]) != zc_sign[i]:
            dirs[i] = 1 if zc_sign[i] < 0 else -1
    return t_c


@njit(cache=True)
def _per_step(FN, C, a, b, b_step, xa, yb, K, fb, Q, end_is_event, z, sig, P, H, dl_last, node1,
              node2, rec_idx, rec_t, rec_v, st, rec_dec, rec_every, t0, ttol, tmp, IS):
    """Work on an accepted step [a, b] (b <= b_step, the solver's step end). Returns NaN,
    or the time of a grid sample whose values are not finite (the run fails there)."""
    LINES = C.lines
    _pass_cont = FN.pass_cont
    N_LINES = C.cfg[0].n_lines
    N_CONT_LINES = C.cfg[0].n_cont_lines
    REC_MODE = C.cfg[0].rec_mode
    interior = False
    if N_CONT_LINES and b > a:
        h = b - a
        for which in range(2):
            tm = a + (1 / 3 if which == 0 else 2 / 3) * h
            _dense(FN, C, tm, tmp, a, b_step, xa, yb, K, fb, Q, st, IS)
            _call_pass(_pass_cont, tm, tmp, z, sig, P, H)
            st.output_passes += 1
            for l in range(N_LINES):
                if not LINES[l, 0]:
                    for j in range(LINES[l, 2]):
                        if which == 0:
                            node1[l, j] = sig[LINES[l, 1] + j]
                        else:
                            node2[l, j] = sig[LINES[l, 1] + j]
        interior = True
    if rec_idx.size and REC_MODE == 1:
        # Recorder.grid_between(a, b, include_end=False): consecutive grid indices
        k = st.rec_k
        nrec = st.n_rec
        while True:
            tg = t0 + k * rec_every
            if tg < a - ttol:
                k += 1
                continue
            if tg <= a + ttol and k > 0 and nrec > 0 and abs(rec_t[nrec - 1] - tg) <= ttol:
                k += 1
                continue
            break
        k_first = k
        while t0 + k * rec_every < b - ttol:
            k += 1
        st.rec_k = k
        for kk in range(k_first, k):
            tg = min(max(t0 + kk * rec_every, a), b)
            _dense(FN, C, tg, tmp, a, b_step, xa, yb, K, fb, Q, st, IS)
            _call_pass(_pass_cont, tg, tmp, z, sig, P, H)
            st.output_passes += 1
            _take(tg, sig, rec_idx, rec_t, rec_v, st, rec_dec)
            if not _finite(tmp, sig):
                return tg           # a sample went non-finite: the run fails at its time
            interior = True
    if b != b_step:
        _dense(FN, C, b, tmp, a, b_step, xa, yb, K, fb, Q, st, IS)
    else:
        for i in range(yb.size):
            tmp[i] = yb[i]
    if interior:
        _call_pass(_pass_cont, b, tmp, z, sig, P, H)
        st.output_passes += 1
    if N_CONT_LINES and b > a:
        for l in range(N_LINES):
            if not LINES[l, 0]:
                sz = LINES[l, 2]
                src = LINES[l, 1]
                _hist_append_segment(H, l, a, b, dl_last[l], node1[l], node2[l],
                                         sig[src:src + sz], sz, st)
                for j in range(sz):
                    dl_last[l, j] = sig[src + j]
    if rec_idx.size and not end_is_event:
        if REC_MODE == 0:
            _take(b, sig, rec_idx, rec_t, rec_v, st, rec_dec)
        elif REC_MODE == 1 and _is_grid_point(b, st, rec_every, t0, ttol, True):
            _take(t0 + (st.rec_k - 1) * rec_every, sig, rec_idx, rec_t, rec_v,
                                 st, rec_dec)
    for l in range(N_LINES):
        _hist_prune(H, l, b)
    return np.nan


@njit(cache=True, inline='always')
def _event(FN, C, t, M, A, H, R, CK, B, g, settings, st, last):
    """The event of the sources in ``M`` at ``t`` (docs/semantics.md, "At an event, in
    order"); ``last``: the last of the instant's events (its default sample is taken)."""
    LINES = C.lines
    _pass_cont = FN.pass_cont
    _event_calls = FN.event_calls
    _event_updates = FN.event_updates
    N_ZC = C.cfg[0].n_zc
    N_SRC = C.cfg[0].n_sources
    N_LINES = C.cfg[0].n_lines
    REC_MODE = C.cfg[0].rec_mode
    REC_ON_SRC = C.cfg[0].rec_on_source
    CRITICAL_MASK = C.cfg[0].critical_mask
    HAS_UPDATES = C.cfg[0].has_updates
    N_PROG = C.cfg[0].n_programmed
    REC_ON_MAYBE = C.cfg[0].rec_on_maybe
    x, z, sig, P = A.x, A.z, A.sig, A.P
    dl_last, zc_sign = A.dl_last, A.zc_sign
    rec_t, rec_v, rec_idx = R.t, R.values, R.index
    ck, cnext, per, off, den, seq = CK.count, CK.next, CK.period, CK.offset, CK.den, CK.seq
    bq, bqh, bqt, lb_delay = B.queue, B.head, B.tail, B.delay
    ttol, t0 = settings.ttol, settings.t0
    rec_every, rec_dec = settings.rec_every, settings.rec_decimate
    st.events += 1
    for s in range(N_SRC):
        if M & (1 << s):
            ck[s] += 1
            if per[s] < np.inf:
                cnext[s] = off[s] + (ck[s] * per[s]) / den[s]
            else:
                cnext[s] = np.inf
                if N_PROG and per[s] != per[s]:
                    z[int(off[s])] = np.inf     # a state's time, consumed
    rec_active = rec_idx.size > 0
    # (REC_ON_MAYBE: the recording clocks and the sources whose blocks may forward one)
    take_maybe = rec_active and REC_MODE == 2 and (M & REC_ON_MAYBE) != 0
    keeps = rec_dec == 1 or st.rec_count % rec_dec == 0
    recording = rec_active and keeps and (
        take_maybe or REC_MODE == 0 or
        (REC_MODE == 1 and _is_grid_point(t, st, rec_every, t0, ttol, False)))
    # the event's blocks add the sources they fire at this activation (IFTHEL_f's)
    M = _call_event(_event_calls, M, recording, t, x, z, sig, P, H)
    st.output_passes += 1
    take_on = rec_active and REC_MODE == 2 and (M & REC_ON_SRC) != 0   # a mask of clocks
    if take_on:
        _take(t, sig, rec_idx, rec_t, rec_v, st, rec_dec)
    has_upd = False
    if HAS_UPDATES:         # (a call of an empty function costs ~10 ns: not at every tick)
        has_upd = _call_updates(_event_updates, M, t, x, z, sig, P, H)
    if N_PROG:
        _program(N_SRC, per, off, cnext, seq, z, t, ttol)
    crit = (M & CRITICAL_MASK) != 0
    if crit and (has_upd or N_ZC):
        _reselect_all(FN, C, t, x, z, sig, P, H, g, zc_sign, st)
        _call_pass(_pass_cont, t, x, z, sig, P, H)
        st.output_passes += 1
    for l in range(N_LINES):
        if LINES[l, 0] and (M & LINES[l, 3]) != 0:
            _hist_append_value(H, l, t, sig, LINES[l, 1], LINES[l, 2], st)
            if not _push_break(l, t, bq, bqh, bqt, lb_delay):
                st.status = BREAK_OVERFLOW
                return
    while True:
        l = _earliest_break(bq, bqh, bqt)
        if l < 0 or bq[l, bqh[l] % bq.shape[1]] > t + ttol:
            break
        bqh[l] += 1
        crit = True
    if not _after_point(FN, C, t, x, sig, H, dl_last):
        st.status = NONFINITE
        st.t_fail = t
        return
    if last:
        _sample_point(FN, C, t, sig, rec_idx, rec_t, rec_v, st, rec_dec, rec_every, t0,
                                     ttol)
    _mark_point(st, t, ttol)
    st.cold = 1 if crit else 0
    return


@njit(cache=True, inline='always')
def _events(FN, C, t, M, A, H, R, CK, B, g, settings, st):
    """The event of the sources in ``M``: one event (blocksim), or under semantics: xcos
    one event per source (per group) in Xcos's event queue order: by tick time, then
    first queued first, all at the time of the first (docs/semantics.md). The arrays come
    in their records (loop.Arrays, Recording, Clocks, Breaks), the numbers in Settings."""
    cnext, seq, grp = CK.next, CK.seq, CK.group
    N_SRC = C.cfg[0].n_sources
    xcos = C.cfg[0].xcos_order != 0 and M != 0
    left = M
    cold = 0
    while True:
        one = left
        if xcos:
            best = -1
            for s in range(N_SRC):
                if left & (1 << s):
                    if best < 0 or cnext[s] < cnext[best] or (cnext[s] == cnext[best]
                                                              and seq[s] < seq[best]):
                        best = s
            one = 0
            for s in range(N_SRC):
                if (left & (1 << s)) and grp[s] == grp[best]:
                    one |= 1 << s
            top = 0
            for s in range(N_SRC):
                if seq[s] > top:
                    top = seq[s]
            for s in range(N_SRC):
                if one & (1 << s):
                    seq[s] = top + 1
        left &= ~one
        _event(FN, C, t, one, A, H, R, CK, B, g, settings, st, left == 0)
        if st.cold:
            cold = 1
        if st.status != OK or left == 0:
            break
    st.cold = cold


# ---- the run -------------------------------------------------------------------------------
#: compiled when this module is imported (with its signature), unless BLOCKSIM_LOOP_EAGER=0:
#: the process that builds the ahead-of-time library (engine/native/aot.py) compiles it
#: there, for itself
_EAGER = PYTHON or __import__("os").environ.get("BLOCKSIM_LOOP_EAGER", "1") != "0"


@(njit(RUN_SIG, cache=True) if _EAGER else njit(cache=True))
def run_kernel(f0, f1, f2, f3, f4, f5, f6, f7, f8, C, arrays, H, rec, clocks, breaks, work,
               settings, S, IW, IS):
    """Run from the state in the arguments until the end, a failure, ``max_events`` events
    or a buffer that must grow; the state's ``status`` says which (OK, PAUSED, GROW or a
    failure code). The arguments: the glue functions (f0..f8, see Glue), then the records
    above. Every array belongs to the caller and is used here through a view without a
    reference count (views.strip): numba's reference counting is an atomic operation on each
    array a call or a tuple passes, about 400 per controller cycle on the paper's diagram,
    which cost more than the diagram's own arithmetic."""
    C = Structure(_strip(C.cfg), _strip(C.lines), _strip(C.rk_a), _strip(C.rk_b),
                  _strip(C.rk_c), _strip(C.rk_e), _strip(C.rk_p))
    H = (_strip(H[0]), _strip(H[1]), _strip(H[2]), _strip(H[3]), _strip(H[4]))
    P, x, z, sig = _strip(arrays.P), _strip(arrays.x), _strip(arrays.z), _strip(arrays.sig)
    dl_last, zc_sign = _strip(arrays.dl_last), _strip(arrays.zc_sign)
    dirs = _strip(arrays.dirs)
    rec_t, rec_v, rec_idx = _strip(rec.t), _strip(rec.values), _strip(rec.index)
    ck, cnext = _strip(clocks.count), _strip(clocks.next)
    per, off = _strip(clocks.period), _strip(clocks.offset)
    den, seq, grp = _strip(clocks.den), _strip(clocks.seq), _strip(clocks.group)
    bq, bqh = _strip(breaks.queue), _strip(breaks.head)
    bqt, lb_delay = _strip(breaks.tail), _strip(breaks.delay)
    K, ynew, tmp, fb = _strip(work.K), _strip(work.ynew), _strip(work.tmp), _strip(work.fb)
    Q, xa, xq, g = _strip(work.Q), _strip(work.xa), _strip(work.xq), _strip(work.g)
    gq, sg, zb = _strip(work.gq), _strip(work.sg), _strip(work.zb)
    node1, node2 = _strip(work.node1), _strip(work.node2)
    # the same arrays, stripped, in their records (for the functions that take them so)
    A = Arrays(P, x, z, sig, dl_last, zc_sign, dirs)
    R = Recording(rec_t, rec_v, rec_idx)
    CK = Clocks(ck, cnext, per, off, den, seq, grp)
    B = Breaks(bq, bqh, bqt, lb_delay)
    t0, tf, ttol = settings.t0, settings.tf, settings.ttol
    h_fixed, rtol, atol = settings.h_fixed, settings.rtol, settings.atol
    max_step, first_step = settings.max_step, settings.first_step
    rec_every, rec_dec, max_events = (settings.rec_every, settings.rec_decimate,
                                      settings.max_events)
    chatter_window, chatter_count = settings.chatter_window, settings.chatter_count
    max_work = settings.max_work
    S = _strip(S)
    IS = _strip(IS)
    IW = _strip_work(IW)
    st = S[0]
    work0 = st.rhs_evaluations + st.output_passes
    # an event strictly before the final time is executed (as in Xcos); one within rounding
    # of it (a tick k * period computed an ulp below tf) is the final time's, and is not
    t_last = tf - 16.0 * (np.nextafter(tf, np.inf) - tf)
    LINES = C.lines
    FN = Glue(f0, f1, f2, f3, f4, f5, f6, f7, f8)
    _pass_init = FN.pass_init
    _pass_cont = FN.pass_cont
    _surf = FN.surf
    N_ZC = C.cfg[0].n_zc
    METHOD = C.cfg[0].method
    NSTAGES = C.cfg[0].n_stages
    N_LINES = C.cfg[0].n_lines
    N_CONT_LINES = C.cfg[0].n_cont_lines
    N_PROG = C.cfg[0].n_programmed
    N_SRC = C.cfg[0].n_sources
    reprogrammed = False
    NEED_STEP_PASS = C.cfg[0].need_step_pass
    GRID_ONLY = C.cfg[0].grid_only
    REC_MODE = C.cfg[0].rec_mode
    n = x.size
    rec_on = rec_idx.size > 0
    events_done = 0
    t = st.t

    if st.phase == 0:
        # -- the start (Run._run before its loop) --
        _call_pass(_pass_init, t, x, z, sig, P, H)
        st.output_passes += 1
        if N_ZC:
            _call_f(_surf, t, x, z, sig, P, H, g)
            for i in range(N_ZC):
                zc_sign[i] = _sgn(g[i])
        t_ev, M = _next_event(FN, C, ck, cnext, bq, bqh, bqt, ttol)
        start_ev = M != 0 and t_ev <= t + ttol and t_ev < t_last
        if start_ev:
            _events(FN, C, t, M, A, H, R, CK, B, g, settings, st)
            if st.status == BREAK_OVERFLOW:
                return
        for l in range(N_LINES):
            if LINES[l, 0]:
                _hist_append_value(H, l, t, sig, LINES[l, 1], LINES[l, 2], st)
                if not _push_break(l, t, bq, bqh, bqt, lb_delay):
                    st.status = BREAK_OVERFLOW
                    return
        if not _after_point(FN, C, t, x, sig, H, dl_last):
            st.status = NONFINITE
            st.t_fail = t
            return
        if not start_ev:
            _sample_point(FN, C, t, sig, rec_idx, rec_t, rec_v, st, rec_dec,
                                         rec_every, t0, ttol)
        _mark_point(st, t, ttol)
        st.cold = 1
        st.phase = 1
        st.fresh_start = 1

    while True:
        if st.resume == 0 and not _room(H, N_LINES, st, rec_t, rec_on):
            st.t = t
            st.status = GROW
            return
        t_ev, M = _next_event(FN, C, ck, cnext, bq, bqh, bqt, ttol)
        executes = t_ev < t_last
        t_target = t_ev if executes else tf
        if t_target > t:
            # -- _integrate_to --
            # (the first step has the room checked above: nothing is appended in between)
            room_checked = st.resume == 0
            if st.resume:     # back from growing a buffer in the middle of the steps
                st.resume = 0
            elif st.cold:
                _restart(FN, C, t, x, t_target, K, st, z, sig, P, H, tmp, fb,
                         st.fresh_start == 1, rtol, atol, max_step, first_step)
                if n and _is_implicit(METHOD, st):
                    _restart_implicit(FN, C, t, x, K, st, z, sig, P, H, IW, IS, max_step)
                if not st.fresh_start:
                    st.restarts += 1
                st.fresh_start = 0
            else:
                st.continuations += 1
                if METHOD == EXTERNAL and n:
                    FN.external(EXT_EXTEND, t, x, t_target, x)
            while t < t_target:
                if not room_checked and not _room(H, N_LINES, st, rec_t, rec_on):
                    st.t = t
                    st.resume = 1
                    st.status = GROW
                    return
                room_checked = False
                a = t
                if n:
                    _mark_point(st, a, ttol)
                b = _step(FN, C, t, x, t_target, K, ynew, tmp, st, h_fixed, rtol, atol,
                          max_step, z, sig, P, H, IW, IS, Q)
                if not b > a:
                    st.status = STEP_UNDERFLOW
                    st.t_fail = a
                    st.t = a
                    return
                st.steps += 1
                for i in range(n):
                    xa[i] = x[i]
                if not _finite(ynew, sig[:0]):
                    for i in range(n):
                        x[i] = ynew[i]
                    st.status = NONFINITE
                    st.t_fail = b
                    st.t = b
                    return
                end_is_event = b >= t_target and t_target < tf
                dense_ready = False
                if (GRID_ONLY and end_is_event
                        and t0 + st.rec_k * rec_every >= b - ttol):
                    # only a grid recorder, and its next point is this step's end, which is
                    # an event: the event records it (post-event values) and nothing needs
                    # the outputs or the dense output before (the interpreted engine passes
                    # the outputs at b here and records nothing: same result, one pass and
                    # one evaluation of f fewer per grid point)
                    for l in range(N_LINES):
                        _hist_prune(H, l, b)
                elif NEED_STEP_PASS and not (GRID_ONLY and
                                             t0 + st.rec_k * rec_every > b + ttol):
                    _call_pass(_pass_cont, b, ynew, z, sig, P, H)
                    st.output_passes += 1
                    if N_ZC:
                        _call_f(_surf, b, ynew, z, sig, P, H, g)
                        any_left = False
                        for i in range(N_ZC):
                            sg[i] = _sgn(g[i])
                            if zc_sign[i] == 0 and sg[i] != 0:
                                any_left = True
                        if any_left:
                            _prepare_dense(FN, C, a, b, xa, ynew, K, fb, Q, st, z, sig, P, H, tmp)
                            dense_ready = True
                            if b > a:
                                tq = a + 1e-3 * (b - a)
                                _dense(FN, C, tq, xq, a, b, xa, ynew, K, fb, Q, st, IS)
                                _call_pass(_pass_cont, tq, xq, z, sig, P, H)
                                _call_f(_surf, tq, xq, z, sig, P, H, gq)
                                st.output_passes += 1
                                for i in range(N_ZC):
                                    if zc_sign[i] == 0 and _sgn(g[i]) != 0 and _sgn(gq[i]) != 0:
                                        sg[i] = _sgn(gq[i])
                                _call_pass(_pass_cont, b, ynew, z, sig, P, H)
                                st.output_passes += 1
                            for i in range(N_ZC):
                                left = zc_sign[i] == 0 and _sgn(g[i]) != 0
                                dirs[i] = int(sg[i]) if left else 0
                                if left:
                                    zc_sign[i] = sg[i]
                            if _switch(FN, C, a, x, z, sig, P, H, dirs, zb, st):
                                _restart(FN, C, a, x, t_target, K, st, z, sig, P, H,
                                         tmp, fb, False, rtol, atol, max_step, first_step)
                                if _is_implicit(METHOD, st):
                                    _restart_implicit(FN, C, a, x, K, st, z, sig, P, H, IW,
                                                      IS, max_step)
                                st.restarts += 1
                                continue
                            _call_pass(_pass_cont, b, ynew, z, sig, P, H)
                            st.output_passes += 1
                        crossed = False
                        for i in range(N_ZC):
                            if zc_sign[i] != 0 and sg[i] != zc_sign[i]:
                                crossed = True
                        b_loc = b
                        if not crossed and b > a:
                            if not dense_ready:
                                _prepare_dense(FN, C, a, b, xa, ynew, K, fb, Q, st, z, sig, P, H, tmp)
                                dense_ready = True
                            tm = 0.5 * (a + b)
                            _dense(FN, C, tm, xq, a, b, xa, ynew, K, fb, Q, st, IS)
                            _call_pass(_pass_cont, tm, xq, z, sig, P, H)
                            _call_f(_surf, tm, xq, z, sig, P, H, gq)
                            st.output_passes += 1
                            for i in range(N_ZC):
                                if zc_sign[i] != 0 and _sgn(gq[i]) != zc_sign[i]:
                                    crossed = True
                            if crossed:
                                b_loc = tm
                                for i in range(N_ZC):
                                    g[i] = gq[i]
                            else:
                                _call_pass(_pass_cont, b, ynew, z, sig, P, H)
                                st.output_passes += 1
                        if crossed:
                            if not dense_ready:
                                _prepare_dense(FN, C, a, b, xa, ynew, K, fb, Q, st, z, sig, P, H, tmp)
                                dense_ready = True
                            t_c = _locate(FN, C, a, b_loc, g, dirs, xq, xa, ynew, K, fb, Q, b,
                                          zc_sign, z, sig, P, H, st, gq, IS)
                            st.zero_crossings += 1
                            if t_c < b:
                                bad = _per_step(FN, C, a, t_c, b, xa, ynew, K, fb, Q, False, z,
                                                sig, 
                                          P, H, dl_last, node1, node2, rec_idx, rec_t, rec_v,
                                          st, rec_dec, rec_every, t0, ttol, tmp, IS)
                                if bad == bad:
                                    for i in range(n):
                                        x[i] = tmp[i]
                                    st.status = NONFINITE
                                    st.t_fail = bad
                                    st.t = bad
                                    return
                            else:
                                bad = _per_step(FN, C, a, b, b, xa, ynew, K, fb, Q,
                                                end_is_event, z, 
                                          sig, P, H, dl_last, node1, node2, rec_idx, rec_t,
                                          rec_v, st, rec_dec, rec_every, t0, ttol, tmp, IS)
                                if bad == bad:
                                    for i in range(n):
                                        x[i] = tmp[i]
                                    st.status = NONFINITE
                                    st.t_fail = bad
                                    st.t = bad
                                    return
                            # x_c: the state at t_c (the interpreted engine's dense(t_c))
                            _dense(FN, C, t_c, xq, a, b, xa, ynew, K, fb, Q, st, IS)
                            _switch(FN, C, t_c, xq, z, sig, P, H, dirs, zb, st)
                            _call_f(_surf, t_c, xq, z, sig, P, H, g)
                            for i in range(N_ZC):
                                zc_sign[i] = _sgn(g[i])
                            for i in range(n):
                                x[i] = xq[i]
                            t = t_c
                            if not _after_point(FN, C, t, x, sig, H, dl_last):
                                st.status = NONFINITE
                                st.t_fail = t
                                st.t = t
                                return
                            # chattering: many crossings, each within the window of the
                            # one before (a true sign(v) creeping at ever later instants)
                            if t_c - st.t_last_crossing <= chatter_window:
                                st.n_same += 1
                            else:
                                st.n_same = 0
                            st.t_last_crossing = t_c
                            if st.n_same >= chatter_count:
                                st.status = CHATTER
                                st.t_fail = t
                                st.t = t
                                return
                            _restart(FN, C, t, x, t_target, K, st, z, sig, P, H,
                                     tmp, fb, False, rtol, atol, max_step, first_step)
                            if _is_implicit(METHOD, st):
                                _restart_implicit(FN, C, t, x, K, st, z, sig, P, H, IW, IS,
                                                  max_step)
                            st.restarts += 1
                            if N_PROG and _program(N_SRC, per, off, cnext, seq, z, t, ttol):
                                # a block fired an event at the crossing (Xcos's ZCROSS_f):
                                # the next event is computed again, from here
                                reprogrammed = True
                                break
                            continue
                    if N_CONT_LINES or REC_MODE == 1:
                        if not dense_ready:
                            _prepare_dense(FN, C, a, b, xa, ynew, K, fb, Q, st, z, sig, P, H, tmp)
                            dense_ready = True
                    bad = _per_step(FN, C, a, b, b, xa, ynew, K, fb, Q, end_is_event, z, sig, P,
                                    H, 
                              dl_last, node1, node2, rec_idx, rec_t, rec_v, st, rec_dec,
                              rec_every, t0, ttol, tmp, IS)
                    if bad == bad:
                        for i in range(n):
                            x[i] = tmp[i]
                        st.status = NONFINITE
                        st.t_fail = bad
                        st.t = bad
                        return
                    if not _finite(ynew, sig):
                        for i in range(n):
                            x[i] = ynew[i]
                        st.status = NONFINITE
                        st.t_fail = b
                        st.t = b
                        return
                for i in range(n):
                    x[i] = ynew[i]
                t = b
                # the first stage of the next step: the embedded pairs have it (FSAL), a
                # fixed-step method has it when the dense output computed it
                if METHOD == RK45 or METHOD == DOP853 or (METHOD == AUTO and
                                                          (st.stiff == 0 or st.stiff == 2)):
                    for i in range(n):
                        K[0, i] = K[NSTAGES, i]
                elif st.f_valid == 2:
                    for i in range(n):
                        K[0, i] = fb[i]
                    st.f_valid = 1
                if st.stiff >= 2:     # the automatic method changes phase here
                    _settle_phase(FN, C, t, x, K, st, z, sig, P, H, IW, IS)
                if st.rhs_evaluations + st.output_passes - work0 > max_work:
                    st.t = t        # a pause in the middle of the steps (Ctrl-C, progress)
                    st.resume = 1 if t < t_target else 0
                    st.status = PAUSED
                    return
            if reprogrammed:
                reprogrammed = False
                st.t = t
                continue
            t = t_target
        if not executes:
            break
        t = t_ev
        st.t = t
        if M == 0:
            # -- _breakpoint --
            while True:
                l = _earliest_break(bq, bqh, bqt)
                if l < 0 or bq[l, bqh[l] % bq.shape[1]] > t + ttol:
                    break
                bqh[l] += 1
            st.breakpoints += 1
            _reselect_all(FN, C, t, x, z, sig, P, H, g, zc_sign, st)
            _call_pass(_pass_cont, t, x, z, sig, P, H)
            st.output_passes += 1
            if not _after_point(FN, C, t, x, sig, H, dl_last):
                st.status = NONFINITE
                st.t_fail = t
                return
            _sample_point(FN, C, t, sig, rec_idx, rec_t, rec_v, st, rec_dec,
                                         rec_every, t0, ttol)
            st.cold = 1
            continue
        _events(FN, C, t, M, A, H, R, CK, B, g, settings, st)
        if st.status != OK:
            return
        events_done += 1
        if events_done >= max_events:
            st.status = PAUSED
            return
    t = tf
    st.t = tf
    if rec_on and REC_MODE == 0 and (st.n_rec == 0 or rec_t[st.n_rec - 1] < tf):
        _call_pass(_pass_cont, tf, x, z, sig, P, H)
        st.output_passes += 1
        _take(tf, sig, rec_idx, rec_t, rec_v, st, rec_dec)
    st.phase = 2
    return


# ---- the cache's dependencies ----------------------------------------------------------------
def _dependencies_hash() -> str:
    """A hash of the files whose compiled code this module's cached functions contain besides
    their own (numba links its callees' machine code into the caller's)."""
    import hashlib
    from blocksim.engine.native import views
    h = hashlib.sha256()
    for mod in (implicit, views):
        with open(mod.__file__, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:24]


def _check_cache_dependencies() -> None:
    """numba keys a cached function on its own file's time stamp only: after a change to
    engine/run/implicit.py alone (an editable install, a git pull), the cached run_kernel
    would still run the old kernels. A stamp next to numba's cache records the dependencies'
    hash; when the code came from the cache and the stamp differs (or is missing), every
    cached function of this module is dropped and run_kernel compiled again."""
    import os
    cache = getattr(run_kernel, "_cache", None)
    path = getattr(cache, "_cache_path", None)
    if not path:
        return
    stamp = os.path.join(path, "loop.dependencies")
    want = _dependencies_hash()
    try:
        with open(stamp, encoding="ascii") as fh:
            have = fh.read().strip()
    except OSError:
        have = None
    if not _cache_is_stale(have, want, sum(run_kernel.stats.cache_hits.values())):
        if have != want:
            _write_stamp(stamp, want)
        return
    for obj in list(globals().values()):
        c = getattr(obj, "_cache", None)
        if isinstance(obj, numba.core.registry.CPUDispatcher) and c is not None:
            try:
                c.flush()
            except OSError:
                pass
    run_kernel.recompile()
    _write_stamp(stamp, want)


def _cache_is_stale(have, want, cache_hits: int) -> bool:
    """Whether the code must be compiled again: it was loaded from the cache (not compiled
    now from the current sources) and the dependencies recorded with it differ from the
    current ones, or none were recorded (a cache older than the stamp)."""
    return cache_hits > 0 and have != want


def _write_stamp(stamp: str, want: str) -> None:
    import os
    try:
        tmp = f"{stamp}.{os.getpid()}"
        with open(tmp, "w", encoding="ascii") as fh:
            fh.write(want + "\n")
        os.replace(tmp, stamp)
    except OSError:          # (a read-only installation: nothing to record, nothing stale)
        pass


if not PYTHON:
    _check_cache_dependencies()

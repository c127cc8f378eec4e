"""The compiled loop's records, codes and sizes, without numba (engine/run/loop.py's ABI).

What the loop's caller builds and reads (engine/simulate.py), what the ahead-of-time library
is called with (engine/native/aot.py), and what the loop itself uses as constants: the
records of its arguments (named tuples of arrays), the dtypes of its structure and state
records, the solver methods and the status codes. numpy only, so that a run loaded from
ahead-of-time machine code imports no numba.
"""
import collections
import enum

import numpy as np

# ---- the loop's arguments, by name ---------------------------------------------------------
#: the structure of a diagram's run, one record (engine/native/codegen.py fills it)
STRUCTURE_DTYPE = np.dtype([(n, np.int64) for n in (
    "n_zc", "method", "n_stages", "n_sources", "n_lines", "n_cont_lines", "need_step_pass",
    "grid_only", "rec_mode", "rec_on_source", "critical_mask", "xcos_order", "has_updates",
    "n_programmed", "rec_on_maybe")],
    align=True)
#: what a run carries from one call of the loop to the next (a pause, a buffer grown): its
#: progress, flags and counters, one record (field names of the counters are Stats's);
#: ``rec_room``: free recording entries kept beyond ROOM (a streamed grid recording: the
#: most grid points one step covers, engine/simulate.py); ``stiffness``: the last |Δf|/|Δy|
#: of an explicit pair's stiffness test that found the step at the stability boundary
STATE_DTYPE = np.dtype(
    [(n, np.int64) for n in ("phase", "cold", "f_valid", "n_rec", "rec_count", "rec_k",
                             "n_same", "status", "fresh_start", "resume", "overflow",
                             "stiff", "n_stiff", "n_nonstiff", "rec_room")]
    + [(n, np.float64) for n in ("t", "h_abs", "t_last_crossing", "t_fail", "h_window",
                                 "t_point", "t_point_prev", "stiffness")]
    + [(n, np.int64) for n in ("steps", "rhs_evaluations", "output_passes", "events",
                               "restarts", "continuations", "zero_crossings", "breakpoints",
                               "root_find_evaluations", "jacobians", "lu_decompositions",
                               "method_switches")], align=True)
COUNTERS = STATE_DTYPE.names[-12:]
#: the diagram's generated functions (FN); the loop receives them one by one (numba passes
#: first-class functions as arguments, not inside a tuple) and names them here
Glue = collections.namedtuple("Glue", "pass_init pass_cont pass_cont_fresh rhs surf "
                                      "select_crossed event_calls event_updates external")
#: the structure: its record, the delay lines (piecewise constant, source, size, clocks'
#: mask), the Runge-Kutta tableau (A, B, C, E, and P, RK45's dense output)
Structure = collections.namedtuple("Structure", "cfg lines rk_a rk_b rk_c rk_e rk_p")
#: the arrays of the run: parameters, states, signals, delay lines' last values,
#: zero-crossing signs and directions
Arrays = collections.namedtuple("Arrays", "P x z sig dl_last zc_sign dirs")
#: the recording: times, values (one row per recorded signal entry: its samples are
#: contiguous, what the results hand out without a copy), signal indices
Recording = collections.namedtuple("Recording", "t values index")
#: the clocks: tick counters, next tick times, periods, offsets, divisors (tick k at
#: offset + k * period / divisor; 1, but Xcos's SampleCLK under semantics: xcos), and for
#: Xcos's event order: when each source's next tick was queued, and its group (sources of
#: one group fire together)
Clocks = collections.namedtuple("Clocks", "count next period offset den seq group")
#: the breakpoint queues of delay lines: times, heads, tails, each line's delay (NaN: none)
Breaks = collections.namedtuple("Breaks", "queue head tail delay")
#: the solver's work arrays, owned by the caller so that they survive a pause
Work = collections.namedtuple("Work", "K ynew tmp fb Q xa xq g gq sg zb node1 node2")
#: the numbers of a run
Settings = collections.namedtuple("Settings", "t0 tf ttol h_fixed rtol atol max_step "
                                              "first_step rec_every rec_decimate max_events "
                                              "chatter_window chatter_count max_work")

#: free entries a history line and the recording keep between two checks (a step appends
#: at most one entry per line and records at most two samples outside the "every" grid,
#: whose buffer is sized for the whole run; an event appends one and records two)
ROOM = 8


#: the external solver's operations: restart cold at (t, y) with the bound t_bound; extend
#: the bound; take one step (the new state into ``out``, returns the new time, NaN if the
#: solver failed); write the last step's dense output at ``t`` into ``out``
EXT_RESTART, EXT_EXTEND, EXT_STEP, EXT_DENSE = 0, 1, 2, 3
#: the solver methods the loop knows (C[0][1]); EXTERNAL: scipy's, through FN[8] (the
#: interpreted engine's alone); AUTO: the automatic method ``auto``, Dormand-Prince 5(4)
#: while non-stiff, Radau IIA (5) while stiff (AUTO_STIFF)
RK4, RK8, RK45, EXTERNAL, DOP853, BDF, RADAU, AUTO = 0, 1, 2, 3, 4, 5, 6, 7
#: the automatic method's stiff member (docs/solvers.md: why Radau IIA rather than BDF)
AUTO_STIFF = RADAU


# status codes (the state's ``status``; Status names them for Python)
OK, NONFINITE, STEP_UNDERFLOW, CHATTER, PAUSED, BREAK_OVERFLOW, GROW = 0, 1, 2, 3, 4, 5, 6


class Status(enum.IntEnum):
    """Why the loop returned: done, a failure, a pause, or a buffer to grow."""

    OK = OK
    NONFINITE = NONFINITE
    STEP_UNDERFLOW = STEP_UNDERFLOW
    CHATTER = CHATTER
    PAUSED = PAUSED
    BREAK_OVERFLOW = BREAK_OVERFLOW
    GROW = GROW


# ---- the implicit kernels' records (engine/run/implicit.py) --------------------------------
#: BDF's highest order (the difference table holds MAX_ORDER + 3 rows)
MAX_ORDER = 5
IMPLICIT_STATE_DTYPE = np.dtype(
    [(n, np.float64) for n in ("t", "t_old", "h_abs", "h_abs_old", "error_norm_old", "rtol",
                               "atol", "h_last", "lu_c")]
    + [(n, np.int64) for n in ("order", "n_equal_steps", "jac_current", "lu_valid",
                               "have_jac", "have_old", "sol_valid", "first_step", "lu_kind",
                               "lu_njev", "nfev", "njev", "nlu", "n_newton", "n_rejected",
                               "n_steps")],
    align=True)
"""The solver's scalars. ``t``/``t_old``: end/start of the last accepted step (the dense
output's interval); ``h_abs``: the step to try next; ``h_last``: the last accepted step;
``h_abs_old``/``error_norm_old``/``have_old``: Radau's step-controller memory (valid when
``have_old``); ``rtol``/``atol``: the tolerances of the last call (the Jacobian's increment uses
them); ``order``/``n_equal_steps``: BDF; ``jac_current``: W.J was evaluated within the current
step attempt (BDF) / at the current point (Radau); ``lu_valid``: the stored LU(s) match the
method's current matrix; ``have_jac``: W.J holds a Jacobian at all (the first ``*_start``
evaluates one); ``sol_valid``: Radau's last dense output can extrapolate the Newton start;
``first_step``: the first Radau step after a start (error re-estimate as Hairer's RADAU5);
``lu_kind``/``lu_c``/``lu_njev``: what W.LU (and W.LUc) factorise: kind 1 = BDF's I - c J with
c = lu_c, kind 2 = Radau's MU/h I - J with h = lu_c, 0 = nothing, of the Jacobian number
lu_njev: a factorisation is redone only when its matrix differs (so a restart that keeps the
step size keeps the LU too). Whoever writes W.J other than through :func:`jacobian` (an
analytic Jacobian) must count it (``njev += 1``) or set ``lu_kind = 0``."""

ImplicitWork = collections.namedtuple("ImplicitWork", (
    "D", "J", "J2", "LU", "piv", "LUc", "pivc",
    "yp", "psi", "dd", "fv", "dy", "scale", "ytmp", "yj", "fj",
    "f0", "yc", "y_old", "err", "cv",
    "Z", "F", "Wt", "Q",
    "R", "U", "RU", "dtmp", "sv1", "sv2"))


def make_implicit_work(n):
    """Every array both methods need for ``n`` states (allocated once, by the caller)."""
    m = MAX_ORDER + 1
    return ImplicitWork(
        D=np.zeros((MAX_ORDER + 3, n)), J=np.zeros((n, n)), J2=np.zeros((n, n)),
        LU=np.zeros((n, n)), piv=np.zeros(n, np.int64),
        LUc=np.zeros((n, n), np.complex128), pivc=np.zeros(n, np.int64),
        yp=np.zeros(n), psi=np.zeros(n), dd=np.zeros(n), fv=np.zeros(n), dy=np.zeros(n),
        scale=np.zeros(n), ytmp=np.zeros(n), yj=np.zeros(n), fj=np.zeros(n),
        f0=np.zeros(n), yc=np.zeros(n), y_old=np.zeros(n), err=np.zeros(n),
        cv=np.zeros(n, np.complex128),
        Z=np.zeros((3, n)), F=np.zeros((3, n)), Wt=np.zeros((3, n)), Q=np.zeros((3, n)),
        R=np.zeros((m, m)), U=np.zeros((m, m)), RU=np.zeros((m, m)), dtmp=np.zeros(m),
        sv1=np.zeros(n), sv2=np.zeros(n))



"""The hybrid scheduler: continuous integration between events, Xcos's order at events.

Everything that changes during a run lives in :class:`Run` (time, states, held outputs in the
signal vector, clock counters, delay histories, zero-crossing signs); the :class:`Model` is
only read. The exact semantics are written down in ``docs/semantics.md``; in short:

*Start* (``t0``): held outputs of event-driven blocks take their initial values; constant and
continuous blocks are evaluated in the compiled order (zero-crossing blocks choose their modes
first); then the events due at ``t0`` are processed.

*Between events*: the solver integrates from the current time to the next event time (or the
final time) and never steps past it. The derivative function evaluates only the continuous
blocks that feed blocks with continuous state; event-driven outputs stay as they were
latched. After each accepted step the continuous outputs are evaluated at the step's end (when
something needs them: recording, zero crossings, delays); a zero-crossing surface that changed
sign is located on the dense output, the step is cut there, modes are switched and the solver
restarts.

*At an event* (all clock ticks within ``time_tolerance`` of the earliest are simultaneous):

1. the clocks that fired advance their integer counters (tick k is at ``offset + k*period``);
2. outputs, in the compiled order, of every block activated by these clocks (explicitly, or by
   inheritance) and of every continuous block: readers see the values of this instant
   (a sample-and-hold fed by ``u`` shows ``u(t)``, a unit delay still its old state);
3. recorders on these clocks take their sample;
4. state updates of the activated blocks, in the compiled order (a reset sets ``x``);
5. if anything the continuous part reads has changed (a *critical* event), modes are chosen
   again, continuous outputs re-evaluated, and the solver restarts cold at ``t``; otherwise it
   continues where it was (hot);
6. histories of delayed signals take the post-event value; the default recorder takes a sample.

An event at exactly the final time is not executed (as in Xcos).
"""
from __future__ import annotations

import heapq
import math
import time as _time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from blocksim.engine.compile.model import CONST, CONT, DISC, Model, continuous_upstream
from blocksim.engine.errors import SimulationError
from blocksim.engine.block.helpers import resolved
from blocksim.engine.block.records import layout, python_record, record
from blocksim.engine.run.history import History
from blocksim.engine.run.recording import Recorder
from blocksim.engine.run.result import Result, Stats
from blocksim.engine.run.solvers import Integrator, SolverFailure


@dataclass
class _Plan:
    calls: list
    updates: list
    critical: bool
    record_on: bool
    pc_lines: list


class Run:
    """One run of a model. Create, then call :meth:`run` once."""

    def __init__(self, model: Model, final_time: float | None = None,
                 progress: Callable[[float, float], None] | None = None):
        self.m = m = model
        s = m.solver
        self.t0 = float(s["start_time"])
        self.tf = float(final_time if final_time is not None else s["final_time"])
        if not self.tf > self.t0:
            raise SimulationError(f"final time {self.tf:g} must be after the start time "
                                  f"{self.t0:g}")
        self.ttol = float(s["time_tolerance"])
        self.progress = progress
        self.stats = Stats()
        self.t = self.t0
        self.x = m.x0.copy()
        self.z = m.z0.copy()
        self.sig = np.zeros(m.n_sig)
        self.rec = Recorder(m, self.t0)
        self._plans: dict[frozenset, _Plan] = {}
        self._current = None   # the call being evaluated (for error messages)

        blocks = m.blocks
        self.hist: dict[int, tuple[History, ...]] = {}
        self.lines: list[tuple[Any, History]] = []
        for dl in m.delay_lines:
            h = History(dl.size, dl.piecewise_constant, dl.max_delay,
                        time_tolerance=float(s["time_tolerance"]))
            self.lines.append((dl, h))
        for bi in {dl.block for dl in m.delay_lines}:
            self.hist[bi] = tuple(h for dl, h in self.lines if dl.block == bi)
        self.cont_lines = [(dl, h) for dl, h in self.lines if not dl.piecewise_constant]
        self.dl_last = [None] * len(self.lines)

        # each block's one set of compute functions (engine/block/api.py), called here as
        # Python: p is its numbers, u and y named tuples of views into the signal vector
        # (made once: the signal vector lives as long as the run)
        self.fns = [resolved(cb.block.functions()) for cb in blocks]
        self.p = [python_record(*layout(cb.block)) for cb in blocks]
        self.u = [record(i.name for i in cb.block.inputs)(*[self.sig[sl] for sl in cb.in_src])
                  for cb in blocks]
        self.y = [record(o.name for o in cb.block.outputs_)(*[self.sig[sl] for sl in cb.out])
                  for cb in blocks]

        def call_tuple(c):
            cb = blocks[c.block]
            fns = self.fns[c.block]
            fn = fns.outputs
            hist = self.hist.get(c.block)
            if fns.state_outputs is not None and all(
                    cb.block.outputs_[j].depends_on == () for j in c.ports):
                fn = fns.state_outputs       # the first of a block's two calls in a loop
                hist = False
            return (c.block, fn, self.p[c.block], tuple(cb.in_src),
                    tuple((j, cb.out[j]) for j in c.ports), _or_none(cb.x), _or_none(cb.z),
                    hist, self.u[c.block], self.y[c.block])

        self.all_calls = [call_tuple(c) for c in m.calls]
        rate = [cb.rate for cb in blocks]
        self.cont_calls = [ct for ct in self.all_calls if rate[ct[0]] == CONT]
        self.init_calls = [ct for ct in self.all_calls if rate[ct[0]] in (CONST, CONT)
                           or blocks[ct[0]].block.holds_output]
        self.rhs_calls = [ct for ct in self.cont_calls if ct[0] in m.rhs_blocks]
        full = {c[0] for c in self.rhs_calls if c[1] is self.fns[c[0]].outputs}
        self.deriv = []
        for cb in blocks:
            if cb.x.stop > cb.x.start:
                f = self.fns[cb.index]
                if f.derivatives is None:
                    raise SimulationError("the block has a continuous state but no "
                                          "derivatives()", None, cb.name)
                # with derivatives_use_outputs the derivatives read the block's outputs:
                # computed here when the pass has not (a block with a state_outputs call)
                pre = f.outputs if f.derivatives_use_outputs and cb.index not in full else None
                self.deriv.append((cb.index, f.derivatives, self.p[cb.index],
                                   tuple(cb.in_src), cb.x, cb.z, self.u[cb.index],
                                   self.y[cb.index] if f.derivatives_use_outputs else None, pre))
        self.zc_blocks = []
        nzc = 0
        for cb in blocks:
            n = cb.block.n_zero_crossings
            if n:
                self.zc_blocks.append((cb.index, self.fns[cb.index], self.p[cb.index],
                                       tuple(cb.in_src), cb.x, cb.z, slice(nzc, nzc + n),
                                       self.u[cb.index]))
                nzc += n
        self.n_zc = nzc
        self.zc_sign = np.zeros(nzc)
        self.zc_set = {b[0] for b in self.zc_blocks}

        # continuous-relevant blocks: what an event must not change without a restart
        self.relevant = continuous_upstream(blocks, set(m.rhs_blocks) | self.zc_set)

        # max step: the solver's, and no longer than the shortest delay of a continuous signal
        max_step = float(s["max_step"])
        for dl, _ in self.cont_lines:
            md = getattr(blocks[dl.block].block, "min_history", None)
            if md:
                max_step = min(max_step, md)
        if self.x.size == 0 and (self.cont_lines or self.n_zc) and math.isinf(max_step):
            # no state to pace the steps, yet a continuous signal's history is sampled per
            # step and surfaces are checked per step: without a max_step, take 1000 steps over
            # the run (docs/semantics.md)
            max_step = (self.tf - self.t0) / 1000.0
        self.max_step = max_step
        self.integ = Integrator(s["method"], self._rhs, self.x.size, s["rtol"], s["atol"],
                                max_step, s.get("first_step"), s.get("step"))
        self.need_step_pass = bool(self.n_zc or self.cont_lines or
                                   (self.rec.active and self.rec.mode != "on"))
        # with only a grid recorder, a step needs the outputs only when a grid point is due
        self.grid_only = not (self.n_zc or self.cont_lines) and self.rec.active and \
            self.rec.mode == "every"

        # clocks
        self.sources = []   # [(src key, period, offset)]
        for cb in blocks:
            if cb.block.event_outputs:
                for eo, period, offset in cb.block.schedule(cb.params):
                    self.sources.append(((cb.index, eo), float(period), float(offset)))
        self.k = {}
        self.next_t = {}
        for key, period, offset in self.sources:
            k = 0 if math.isinf(period) else max(0, math.ceil((self.t0 - offset) / period - 1e-9))
            if math.isinf(period) and offset < self.t0 - self.ttol:
                continue   # a one-shot event before the start
            self.k[key] = k
            self.next_t[key] = _tick(k, period, offset)
        self.period = {key: (p, o) for key, p, o in self.sources}

        # a fixed delay of a piecewise-constant signal that feeds the continuous part jumps at
        # t_event + delay: the solver must restart there (a breakpoint), not step over it
        self.breaks: list[float] = []
        self.line_break = {}
        for k, (dl, _) in enumerate(self.lines):
            blk = blocks[dl.block].block
            if dl.piecewise_constant and dl.block in self.relevant and \
                    blk.min_history is not None and blk.min_history == blk.max_history:
                self.line_break[k] = blk.min_history

    # -- evaluation -----------------------------------------------------------------------
    def _pass(self, calls, t, x):
        sig, z = self.sig, self.z
        self.stats.output_passes += 1
        c = None
        try:
            for c in calls:
                _, fn, p, ins, outs, xs, zs, hist, u, y = c
                xv = _EMPTY if xs is None else x[xs]   # (most blocks have no state: no view)
                zv = _EMPTY if zs is None else z[zs]
                if hist is False:
                    fn(t, xv, zv, p, y)
                elif hist is None:
                    fn(t, xv, zv, u, p, y)
                else:
                    fn(t, xv, zv, u, p, y, hist, _LINES[len(hist)])
        except SimulationError:
            raise
        except Exception as exc:
            raise self._block_error(c[0] if c else None, "outputs", exc, t) from exc

    def _checked_pass(self, calls, t, x, select_modes=False):
        """:meth:`_pass` at the start, choosing the modes first (``select_modes``)."""
        for c in calls:
            if select_modes and c[0] in self.zc_set:
                self._select(c[0], t, x, None)
            self._pass((c,), t, x)

    def _block_error(self, bi, what, exc, t):
        if bi is None:
            return SimulationError(f"{what}: {type(exc).__name__}: {exc}", t)
        cb = self.m.blocks[bi]
        where = _user_frame(exc)
        return SimulationError(f"{cb.block.type_name}.{what}() raised "
                               f"{type(exc).__name__}: {exc}{where}", t, cb.name)

    def _rhs(self, t, y):
        self.stats.rhs_evaluations += 1
        self._pass(self.rhs_calls, t, y)
        sig, z = self.sig, self.z
        dx = np.empty(y.size)
        bi = None
        try:
            for bi, fn, p, ins, xs, zs, u, yb, pre in self.deriv:
                if yb is None:
                    fn(t, y[xs], z[zs], u, p, dx[xs])
                else:
                    if pre is not None:
                        pre(t, y[xs], z[zs], u, p, yb)
                    fn(t, y[xs], z[zs], u, p, yb, dx[xs])
        except Exception as exc:
            raise self._block_error(bi, "derivatives", exc, t) from exc
        return dx

    def _surfaces(self, t, x):
        g = np.empty(self.n_zc)
        sig, z = self.sig, self.z
        bi = None
        try:
            for bi, fns, p, ins, xs, zs, gs, u in self.zc_blocks:
                fns.zero_crossings(t, x[xs], z[zs], u, p, g[gs])
        except Exception as exc:
            raise self._block_error(bi, "zero_crossings", exc, t) from exc
        return g

    def _select(self, bi, t, x, crossed):
        cb = self.m.blocks[bi]
        fresh = crossed is None
        if fresh:
            crossed = np.zeros(cb.block.n_zero_crossings, dtype=np.int64)
        try:
            self.fns[bi].select_modes(t, x[cb.x], self.z[cb.z], self.u[bi], self.p[bi],
                                      np.asarray(crossed, dtype=np.int64), fresh)
        except Exception as exc:
            raise self._block_error(bi, "select_modes", exc, t) from exc

    def _reselect_all(self, t, x):
        """Choose every mode afresh from the current signals (start, after critical events)."""
        if not self.n_zc:
            return
        for c in self.cont_calls:
            if c[0] in self.zc_set:
                self._select(c[0], t, x, None)
            self._pass((c,), t, x)
        g = self._surfaces(t, x)
        self.zc_sign = np.sign(g)

    # -- checks ---------------------------------------------------------------------------
    def _check_finite(self, t, x):
        s = float(np.sum(x)) + float(np.sum(self.sig))
        if s - s == 0.0:   # finite sum: every entry finite (NaN/Inf make s - s NaN)
            return
        # the first block, in the compiled order, whose output is bad while its inputs and
        # its own state are fine produced the bad value
        for c in self.all_calls:
            cb = self.m.blocks[c[0]]
            for j, sl in c[4]:
                v = self.sig[sl]
                if not np.all(np.isfinite(v)):
                    ins_ok = all(np.all(np.isfinite(self.sig[s_])) for s_ in c[3])
                    own_ok = np.all(np.isfinite(x[cb.x]))
                    if ins_ok and own_ok:
                        raise SimulationError(f"output '{cb.block.outputs_[j].name}' is "
                                              f"{_fmt(v)} (its inputs are finite)", t, cb.name,
                                              cb.block.outputs_[j].name)
        for cb in self.m.blocks:
            if cb.x.stop > cb.x.start and not np.all(np.isfinite(x[cb.x])):
                raise SimulationError("its continuous state became non-finite "
                                      f"({_fmt(x[cb.x])}); the system is unstable or "
                                      "the solver diverged", t, cb.name)
        for c in self.all_calls:
            cb = self.m.blocks[c[0]]
            for j, sl in c[4]:
                if not np.all(np.isfinite(self.sig[sl])):
                    raise SimulationError(f"output '{cb.block.outputs_[j].name}' is "
                                          f"{_fmt(self.sig[sl])}", t, cb.name,
                                          cb.block.outputs_[j].name)

    # -- events ---------------------------------------------------------------------------
    def _plan(self, fired: frozenset, recording: bool) -> _Plan:
        """What an event of these clocks computes (cached per set of clocks).

        Outputs are computed for the activated blocks and for the continuous blocks they read
        (transitively), plus, when a sample is taken at this event, the recorded blocks and
        what they read. Other continuous outputs are not needed at the event: the solver
        evaluates what it reads.
        """
        key = (fired, recording)
        p = self._plans.get(key)
        if p is not None:
            return p
        blocks = self.m.blocks
        act = {cb.index for cb in blocks if cb.activators & fired}
        targets = set(act)
        if recording:
            targets |= {r.block for r in self.m.record}
        # continuous blocks upstream of a target, through continuous blocks (held outputs of
        # discrete blocks that are not activated keep their value)
        need = {b for b in continuous_upstream(blocks, targets) if blocks[b].rate == CONT}
        calls = [c for c in self.all_calls if c[0] in act or c[0] in need]
        order = {}
        for i, c in enumerate(self.m.calls):
            order.setdefault(c.block, i)
        upd = []
        for cb in sorted((blocks[i] for i in act), key=lambda cb: order.get(cb.index, 1 << 30)):
            if cb.block.has_update:
                flags = tuple(any(src in fired for src in srcs) for srcs in cb.event_in)
                upd.append((cb.index, self.fns[cb.index].update, self.p[cb.index],
                            self.u[cb.index], cb.x, cb.z, flags))
        critical = any(i in self.relevant for i in act) or \
            any(src[0] in self.relevant for src in fired)
        if not critical:
            for i in self.relevant:
                if any(src in act for src in blocks[i].in_src_block):
                    critical = True
                    break
        on = self.rec.on
        record_on = recording and self.rec.mode == "on" and on in fired
        pc_lines = [k for k, (dl, _) in enumerate(self.lines)
                    if dl.piecewise_constant and blocks[blocks[dl.block].in_src_block[dl.input]]
                    .index in act]
        p = _Plan(calls, upd, critical, record_on, pc_lines)
        self._plans[key] = p
        return p

    def _next_event(self):
        """The next event time and the clocks firing then (empty for a breakpoint)."""
        tmin = min(self.next_t.values()) if self.next_t else math.inf
        if self.breaks and self.breaks[0] < tmin - self.ttol:
            return self.breaks[0], frozenset()
        fired = frozenset(k for k, v in self.next_t.items() if v - tmin <= self.ttol)
        return tmin, fired

    def _push_break(self, k, t):
        d = self.line_break.get(k)
        if d is not None:
            heapq.heappush(self.breaks, t + d)

    def _breakpoint(self, t):
        """A delayed jump arrives: evaluate at ``t`` and restart the solver there."""
        while self.breaks and self.breaks[0] <= t + self.ttol:
            heapq.heappop(self.breaks)
        self.stats.breakpoints += 1
        self._reselect_all(t, self.x)
        self._pass(self.cont_calls, t, self.x)
        self._after_point(t, self.x)
        self._sample_point(t)
        return True

    def _sample_point(self, t):
        """The default and grid recorders at a point where the values are final."""
        rec = self.rec
        if rec.active and rec.mode == "steps":
            rec.take(t, self.sig)
        elif rec.active and rec.mode == "every" and rec.is_grid_point(t, self.ttol):
            rec.take(rec.grid_time(rec._k - 1), self.sig)

    def _event(self, t, fired, first=False):
        self.stats.events += 1
        for key in fired:
            self.k[key] += 1
            period, offset = self.period[key]
            nt = _tick(self.k[key], period, offset)
            if math.isinf(nt):
                del self.next_t[key]
            else:
                self.next_t[key] = nt
        rec = self.rec
        take_on = rec.active and rec.mode == "on" and rec.on in fired
        recording = rec.active and rec.keeps_next() and (
            take_on or rec.mode == "steps" or
            (rec.mode == "every" and rec.is_grid_point(t, self.ttol, consume=False)))
        plan = self._plan(fired, recording)
        x = self.x
        if first:
            self._checked_pass(plan.calls, t, x)
        else:
            self._pass(plan.calls, t, x)
        if take_on:   # (a dropped sample of a decimated recording still counts)
            rec.take(t, self.sig)
        if plan.updates:
            sig, z = self.sig, self.z
            for bi, fn, p, u, xs, zs, flags in plan.updates:
                try:
                    fn(t, x[xs], z[zs], u, p, flags)      # in place
                except Exception as exc:
                    raise self._block_error(bi, "update", exc, t) from exc
        if plan.critical and (plan.updates or self.n_zc):
            self._reselect_all(t, x)
            self._pass(self.cont_calls, t, x)
        for k in plan.pc_lines:
            dl, h = self.lines[k]
            h.append_value(t, self.sig[dl.src])
            self._push_break(k, t)
        while self.breaks and self.breaks[0] <= t + self.ttol:   # coincides with this event
            heapq.heappop(self.breaks)
            plan = _Plan(plan.calls, plan.updates, True, plan.record_on, plan.pc_lines)
        self._after_point(t, x)
        self._sample_point(t)
        return plan.critical

    def _after_point(self, t, x):
        """Bookkeeping at a point where the signal vector is final (post-event values)."""
        for k, (dl, h) in enumerate(self.lines):
            if not dl.piecewise_constant:
                self.dl_last[k] = self.sig[dl.src].copy()
            h.prune(t)
        self._check_finite(t, x)

    # -- stepping -------------------------------------------------------------------------
    def _per_step(self, a, b, dense, end_is_event):
        """Work on an accepted step [a, b]: delay segments, grid samples, end values."""
        interior = False
        if self.cont_lines and b > a:
            h = b - a
            nodes = []
            for frac in (1 / 3, 2 / 3):
                tm = a + frac * h
                self._pass(self.cont_calls, tm, dense(tm))
                nodes.append([self.sig[dl.src].copy() for dl, _ in self.cont_lines])
            interior = True
        rec = self.rec
        if rec.active and rec.mode == "every":
            for tg in rec.grid_between(a, b, include_end=False, ttol=self.ttol):
                self._pass(self.cont_calls, tg, dense(tg))
                rec.take(tg, self.sig)
                interior = True
        xb = dense(b) if dense is not None and b != self.integ.t else self.integ.y
        if interior:
            self._pass(self.cont_calls, b, xb)
        if self.cont_lines and b > a:
            i = 0
            for k, (dl, hist) in enumerate(self.lines):
                if dl.piecewise_constant:
                    continue
                hist.append_segment(a, b, self.dl_last[k], nodes[0][i], nodes[1][i],
                                    self.sig[dl.src])
                self.dl_last[k] = self.sig[dl.src].copy()
                i += 1
        if rec.active and not end_is_event:
            if rec.mode == "steps":
                rec.take(b, self.sig)
            elif rec.mode == "every" and rec.is_grid_point(b, self.ttol):
                rec.take(rec.grid_time(rec._k - 1), self.sig)   # the grid's own time
        for _, hist in self.lines:
            hist.prune(b)

    def _locate(self, a, b, dense, g_b):
        """Earliest zero crossing in (a, b]: returns (t_c, directions) with t_c just past it."""
        signs = self.zc_sign
        newsign = np.sign(g_b)
        crossed = np.nonzero((signs != 0) & (newsign != signs))[0]

        def g_at(t):
            self.stats.root_find_evaluations += 1
            xt = dense(t)
            self._pass(self.cont_calls, t, xt)
            return self._surfaces(t, xt)

        t_c = b
        for i in crossed:
            lo, hi = a, t_c
            s_lo = signs[i]
            if hi < b:   # an earlier crossing already cut the interval: still crossed at hi?
                if np.sign(g_at(hi)[i]) == s_lo:
                    continue
            # Illinois (modified regula falsi) keeping a bracket [lo, hi], hi past the root
            f_lo = g_at(lo)[i]
            f_hi = g_at(hi)[i]
            if np.sign(f_lo) != s_lo:   # already crossed at a: take a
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
                fm = g_at(tm)[i]
                if np.sign(fm) == s_lo:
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
        x_c = dense(t_c)
        self._pass(self.cont_calls, t_c, x_c)
        g_c = self._surfaces(t_c, x_c)
        dirs = np.zeros(self.n_zc, dtype=int)
        for i in range(self.n_zc):
            if signs[i] != 0 and np.sign(g_c[i]) != signs[i]:
                dirs[i] = 1 if signs[i] < 0 else -1
        return t_c, x_c, dirs

    def _integrate_to(self, t_target, cold):
        integ = self.integ
        if integ.s is None or cold:
            integ.restart(self.t, self.x, t_target)
        else:
            integ.extend(t_target)
        stats = self.stats
        last_progress = _time.monotonic()
        n_same, t_last_c = 0, None
        while integ.t < t_target:
            try:
                integ.step()
            except SolverFailure as exc:
                raise SimulationError(f"solver {integ.method} failed: {exc}", integ.t,
                                      self._stiffest_block(integ.t, integ.y)) from None
            stats.steps += 1
            a, b = integ.t_old, integ.t
            xb = integ.y
            if not np.all(np.isfinite(xb)):
                self._check_finite(b, xb)
            end_is_event = b >= t_target and t_target < self.tf
            if self.need_step_pass and not (
                    self.grid_only and self.rec.grid_time(self.rec._k) > b + self.ttol):
                self._pass(self.cont_calls, b, xb)
                dense = None
                if self.n_zc:
                    g = self._surfaces(b, xb)
                    sg = np.sign(g)
                    left_zero = (self.zc_sign == 0) & (sg != 0)
                    if left_zero.any():
                        # a surface that sat exactly on zero has left it: its block chooses
                        # the mode it should have had since the step began; if that changes
                        # the mode, the step is redone from its start. The direction it left
                        # in is read early in the step (it may have crossed back by its end)
                        if b > a:
                            tq = a + 1e-3 * (b - a)
                            xq = integ.dense()(tq)
                            self._pass(self.cont_calls, tq, xq)
                            sq = np.sign(self._surfaces(tq, xq))
                            sg = np.where(left_zero & (sq != 0), sq, sg)
                            self._pass(self.cont_calls, b, xb)
                        dirs0 = np.where(left_zero, sg, 0).astype(int)
                        self.zc_sign[left_zero] = sg[left_zero]
                        if self._switch(a, self.x, dirs0):
                            integ.restart(a, self.x, t_target)
                            continue
                        self._pass(self.cont_calls, b, xb)
                    crossed = (self.zc_sign != 0) & (sg != self.zc_sign)
                    b_loc, g_loc = b, g
                    if not crossed.any() and b > a:
                        # a surface may have crossed twice inside the step: look at its middle
                        dense = integ.dense()
                        tm = 0.5 * (a + b)
                        xm = dense(tm)
                        self._pass(self.cont_calls, tm, xm)
                        gm = self._surfaces(tm, xm)
                        if np.any((self.zc_sign != 0) & (np.sign(gm) != self.zc_sign)):
                            b_loc, g_loc = tm, gm
                            crossed = np.array([True])
                        else:
                            self._pass(self.cont_calls, b, xb)
                    if crossed.any():
                        dense = integ.dense()
                        t_c, x_c, dirs = self._locate(a, b_loc, dense, g_loc)
                        stats.zero_crossings += 1
                        if t_c < b:
                            self._per_step(a, t_c, dense, end_is_event=False)
                        else:
                            self._per_step(a, b, dense, end_is_event=end_is_event)
                        self._switch(t_c, x_c, dirs)
                        self.zc_sign = np.sign(self._surfaces(t_c, x_c))
                        self.t, self.x = t_c, np.array(x_c, dtype=float)
                        self._after_point(t_c, self.x)
                        n_same = n_same + 1 if t_c == t_last_c else 0
                        t_last_c = t_c
                        if n_same > 50:
                            raise SimulationError("zero crossings chatter: more than 50 at "
                                                  "the same instant (modes keep switching)",
                                                  t_c, self._zc_owner(dirs))
                        integ.restart(t_c, self.x, t_target)
                        continue
                if self.cont_lines or (self.rec.active and self.rec.mode == "every"):
                    dense = integ.dense()
                self._per_step(a, b, dense, end_is_event)
                self._check_finite(b, xb)
            self.t, self.x = b, xb
            if self.progress is not None and stats.steps % 256 == 0:
                now = _time.monotonic()
                if now - last_progress > 0.1:
                    self.progress(b, self.tf)
                    last_progress = now
        self.x = np.array(self.x, dtype=float)
        self.t = t_target

    def _switch(self, t, x, dirs) -> bool:
        """Let the blocks whose surfaces crossed (``dirs``) choose modes at ``(t, x)``;
        re-evaluate the continuous outputs if a mode changed. Returns whether one did."""
        self._pass(self.cont_calls, t, x)
        z_before = self.z.copy()
        for bi, _, _, _, _, _, gs, _ in self.zc_blocks:
            d = dirs[gs]
            if d.any():
                self._select(bi, t, x, d)
        changed = not np.array_equal(z_before, self.z)
        if changed:
            self._pass(self.cont_calls, t, x)
        return changed

    def _zc_owner(self, dirs):
        for bi, _, _, _, _, _, gs, _ in self.zc_blocks:
            if np.any(dirs[gs]):
                return self.m.blocks[bi].name
        return None

    def _stiffest_block(self, t, y):
        """The block to blame for a solver failure: the state that moves fastest, or, when
        what drives it comes from a stateless source (1/(1-t) near its pole), that source."""
        try:
            y = np.asarray(y, dtype=float)
            dx = self._rhs(t, y)
            scale = np.abs(dx) / (1.0 + np.abs(y))
            i = int(np.nanargmax(np.where(np.isfinite(scale), scale, np.inf)))
            blocks = self.m.blocks
            owner = next(cb for cb in blocks if cb.x.start <= i < cb.x.stop)
            cur, seen = owner, {owner.index}
            while cur.in_src:
                mags = [float(np.max(np.abs(self.sig[s]))) if s.stop > s.start else 0.0
                        for s in cur.in_src]
                src = blocks[cur.in_src_block[int(np.argmax(mags))]]
                if src.index in seen or src.x.stop > src.x.start:
                    return owner.name        # a loop through states: the state's block
                seen.add(src.index)
                cur = src
            return cur.name if cur is not owner else owner.name
        except Exception:
            return None

    # -- the run --------------------------------------------------------------------------
    def run(self) -> Result:
        wall0 = _time.perf_counter()
        status, error = "ok", None
        with np.errstate(all="ignore"):
            try:
                self._run()
            except SimulationError as exc:
                status, error = "failed", exc
            except KeyboardInterrupt:
                status = "interrupted"
                error = SimulationError("interrupted", self.t)
        st = self.stats
        st.wall_time = _time.perf_counter() - wall0
        st.restarts = self.integ.restarts
        st.continuations = self.integ.continuations
        t, sigs = self.rec.arrays()
        st.recorded_samples = int(t.size)
        return Result(t=t, signals=sigs, stats=st, status=status, error=error, t_end=self.t,
                      solver={**dict(self.m.solver), "final_time": self.tf,
                              "max_step_used": self.max_step},
                      context=dict(self.m.context))

    def _run(self):
        t = self.t0
        m = self.m
        for cb in m.blocks:
            if cb.rate == DISC:
                init = cb.block.initial_outputs(cb.params)
                if init is not None:
                    for j, v in enumerate(init):
                        self.sig[cb.out[j]] = np.asarray(v, dtype=float).reshape(-1)
        self._checked_pass(self.init_calls, t, self.x, select_modes=True)
        if self.n_zc:
            self.zc_sign = np.sign(self._surfaces(t, self.x))
        t_ev, fired = self._next_event()
        if fired and t_ev <= t + self.ttol and t_ev < self.tf - self.ttol:
            self._event(t, fired, first=True)
        # initial history entries and sample
        for k, (dl, h) in enumerate(self.lines):
            if dl.piecewise_constant:
                h.append_value(t, self.sig[dl.src])
                self._push_break(k, t)
        self._after_point(t, self.x)
        if not (fired and t_ev <= t + self.ttol and t_ev < self.tf - self.ttol):
            self._sample_point(t)   # (the event at the start took it already)
        rec = self.rec
        cold = True
        if self.progress is not None:
            self.progress(t, self.tf)
        first_seen: set = set()
        last_progress = _time.monotonic()
        while True:
            t_ev, fired = self._next_event()
            executes = t_ev < self.tf - self.ttol
            t_target = t_ev if executes else self.tf
            if t_target > self.t:
                self._integrate_to(t_target, cold)
            if not executes:
                break
            self.t = t_ev
            if not fired:
                cold = self._breakpoint(t_ev)
                continue
            first = fired not in first_seen
            first_seen.add(fired)
            cold = self._event(t_ev, fired, first=first)
            if self.progress is not None and self.stats.events % 512 == 0:
                now = _time.monotonic()
                if now - last_progress > 0.1:
                    self.progress(t_ev, self.tf)
                    last_progress = now
        self.t = self.tf
        if rec.active and rec.mode == "steps" and (not rec.times or rec.times[-1] < self.tf):
            self._pass(self.cont_calls, self.tf, self.x)
            rec.take(self.tf, self.sig)
        if self.progress is not None:
            self.progress(self.tf, self.tf)


_EMPTY = np.zeros(0)
_EMPTY.flags.writeable = False


def _or_none(sl: slice):
    """A state slice, or None when it is empty (the pass then hands the block _EMPTY)."""
    return sl if sl.stop > sl.start else None


def _tick(k: int, period: float, offset: float) -> float:
    """Time of tick ``k``: from the integer count, never by accumulation (no drift)."""
    return offset if k == 0 else offset + k * period


#: the ``lines`` argument of a block with histories: its own, numbered from 0
_LINES = tuple(tuple(range(n)) for n in range(17))


def _user_frame(exc: BaseException) -> str:
    """`` (at file:line)`` of the innermost frame of ``exc``'s traceback outside blocksim's
    engine: where in a block's own code it was raised ('' if none)."""
    import os
    engine_dir = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    where = ""
    tb = exc.__traceback__
    while tb is not None:
        f = os.path.abspath(tb.tb_frame.f_code.co_filename)
        if not f.startswith(engine_dir + os.sep):
            where = f" (at {f}:{tb.tb_lineno})"
        tb = tb.tb_next
    return where


def _fmt(v) -> str:
    v = np.asarray(v)
    if v.size == 1:
        return f"{float(v.reshape(-1)[0])}"
    return np.array2string(v, precision=4)

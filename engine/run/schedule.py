"""What a run of a model will do, decided once before it starts: the schedule.

From an immutable :class:`Model` and a final time, :class:`Schedule` works out everything
structural that the event loop (:mod:`engine.run.loop`, the one implementation of the step
semantics of ``docs/semantics.md``) needs: which output calls each pass makes (the start, the
continuous outputs, the cone the derivatives read), which blocks have states and surfaces,
what an event of any set of simultaneous clocks computes (its *plan*: the activated blocks
and the continuous ones they read, and whether it is *critical*, changing what the solver
reads), the clocks and their first ticks, the delay lines and the breakpoints their jumps
make, the recorder, the step bound. :mod:`engine.native.codegen` writes the diagram's glue
functions from it.

After a run has failed, the schedule also says who is to blame: it evaluates the blocks in
Python on the arrays the loop left (:meth:`Schedule.check_finite`,
:meth:`Schedule.stiffest_block`), calling the same block functions the loop calls.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from blocksim.engine.compile.model import CONST, CONT, Model, continuous_upstream
from blocksim.engine.errors import SimulationError
from blocksim.engine.block.helpers import resolved
from blocksim.engine.block.records import functions_of, python_record_of, record
from blocksim.engine.run.recording import Recorder


@dataclass
class _Plan:
    calls: list
    updates: list
    critical: bool
    record_on: bool
    pc_lines: list


class Schedule:
    """The structural decisions for one run of ``model`` up to ``final_time``."""

    def __init__(self, model: Model, final_time: float | None = None):
        self.m = m = model
        s = m.solver
        self.t0 = float(s["start_time"])
        self.tf = float(final_time if final_time is not None else s["final_time"])
        for cb in m.blocks:       # a block that ends the run (Xcos's END_c): the earliest end
            end = cb.block.final_time(cb.params)
            if end is not None and self.t0 < float(end) < self.tf:
                self.tf = float(end)
        if not self.tf > self.t0:
            raise SimulationError(f"final time {self.tf:g} must be after the start time "
                                  f"{self.t0:g}")
        self.ttol = float(s["time_tolerance"])
        self.t = self.t0
        self.x = m.x0.copy()
        self.z = m.z0.copy()
        self.sig = np.zeros(m.n_sig)
        self.rec = Recorder(m, self.t0)
        self._plans: dict[frozenset, _Plan] = {}
        self._current = None   # the call being evaluated (for error messages)

        blocks = m.blocks
        # the delay lines (pairs (line, None): the loop keeps the histories in its arrays,
        # ``self.H`` once a run has set it, for blame); per block, its lines' numbers
        self.lines: list[tuple[Any, None]] = [(dl, None) for dl in m.delay_lines]
        self.hist: dict[int, tuple[int, ...]] = {}
        for li, (dl, _) in enumerate(self.lines):
            self.hist[dl.block] = self.hist.get(dl.block, ()) + (li,)
        self.cont_lines = [(dl, h) for dl, h in self.lines if not dl.piecewise_constant]
        self.H = None

        # each block's one set of compute functions (engine/block/api.py), called here as
        # Python: p is its numbers, u and y named tuples of views into the signal vector
        # (made once: the signal vector lives as long as the run)
        # (made when first read: only blame after a failure evaluates the blocks here; a
        # compiled run's plan needs none of them, a third of a schedule's cost)
        self.fns = [resolved(functions_of(cb.block)) for cb in blocks]
        self.p = _PerBlock(lambda i: python_record_of(blocks[i].block), len(blocks))
        self.u = _PerBlock(lambda i: record(j.name for j in blocks[i].block.inputs)(
            *[self.sig[sl] for sl in blocks[i].in_src]), len(blocks))
        self.y = _PerBlock(lambda i: record(o.name for o in blocks[i].block.outputs_)(
            *[self.sig[sl] for sl in blocks[i].out]), len(blocks))

        def call_tuple(c):
            cb = blocks[c.block]
            fns = self.fns[c.block]
            fn = fns.outputs
            hist = self.hist.get(c.block)
            if fns.state_outputs is not None and all(
                    cb.block.outputs_[j].depends_on == () for j in c.ports):
                fn = fns.state_outputs       # the first of a block's two calls in a loop
                hist = False
            return (c.block, fn, None, tuple(cb.in_src),
                    tuple((j, cb.out[j]) for j in c.ports), _or_none(cb.x), _or_none(cb.z),
                    hist, None, None)          # (p, u, y: self.p, self.u, self.y)

        self.all_calls = [call_tuple(c) for c in m.calls]
        rate = [cb.rate for cb in blocks]
        self.cont_calls = [ct for ct in self.all_calls if rate[ct[0]] == CONT]
        # under semantics: xcos the start also evaluates the discrete blocks without a state
        # or an event input of their own (the combinational readers of a discrete block, which
        # inherit its activation), as Xcos's initialisation does: before the first tick a
        # gain of a unit delay shows its initial output times the gain (docs/semantics.md)
        xcos_init = s.get("semantics") == "xcos"
        self.init_calls = [ct for ct in self.all_calls if rate[ct[0]] in (CONST, CONT)
                           or blocks[ct[0]].block.holds_output
                           or (xcos_init and blocks[ct[0]].z.stop == blocks[ct[0]].z.start
                               and not blocks[ct[0]].block.event_inputs)]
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
                self.deriv.append((cb.index, f.derivatives, None, tuple(cb.in_src), cb.x,
                                   cb.z, None, bool(f.derivatives_use_outputs), pre))
        self.zc_blocks = []
        nzc = 0
        for cb in blocks:
            n = cb.block.n_zero_crossings
            if n:
                self.zc_blocks.append((cb.index, self.fns[cb.index], None,
                                       tuple(cb.in_src), cb.x, cb.z, slice(nzc, nzc + n),
                                       None))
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
        self.need_step_pass = bool(self.n_zc or self.cont_lines or
                                   (self.rec.active and self.rec.mode != "on"))
        # with only a grid recorder, a step needs the outputs only when a grid point is due
        self.grid_only = not (self.n_zc or self.cont_lines) and self.rec.active and \
            self.rec.mode == "every"

        # clocks, and the event outputs blocks fire (docs/semantics.md, "Events that blocks
        # fire"): at their activations (period and offset inf: never scheduled) or at the
        # time in a discrete state (period NaN, offset: the state's index in z)
        self.sources = []   # [(src key, period, offset)]
        self.forwarded = {}  # src key -> the EventOutput of a source fired at activations
        programmed = {}
        for cb in blocks:
            if cb.block.event_outputs:
                for eo, period, offset in cb.block.schedule(cb.params):
                    if cb.block.event_output_kind(eo).fires == "schedule":
                        self.sources.append(((cb.index, eo), float(period), float(offset)))
                for eo in range(len(cb.block.event_outputs)):
                    kind = cb.block.event_output_kind(eo)
                    if kind.fires == "activation":
                        self.sources.append(((cb.index, eo), math.inf, math.inf))
                        self.forwarded[(cb.index, eo)] = kind
                    elif kind.fires == "state":
                        slot = cb.z.start + kind.state
                        self.sources.append(((cb.index, eo), math.nan, float(slot)))
                        programmed[(cb.index, eo)] = slot
        self.programmed = programmed
        self.k = {}
        self.next_t = {}
        for key, slot in programmed.items():
            t1 = float(m.z0[slot])
            self.k[key] = 0
            self.next_t[key] = t1 if t1 >= self.t0 - self.ttol else math.inf
        for key, period, offset in self.sources:
            if key in self.forwarded or key in programmed:
                continue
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
        z = self.z
        c = None
        try:
            for c in calls:
                bi, fn, _, ins, outs, xs, zs, hist, _, _ = c
                p, u, y = self.p[bi], self.u[bi], self.y[bi]
                xv = _EMPTY if xs is None else x[xs]   # (most blocks have no state: no view)
                zv = _EMPTY if zs is None else z[zs]
                if hist is False:
                    fn(t, xv, zv, p, y)
                elif self.m.blocks[bi].block.outputs_take_fired:
                    fn(t, xv, zv, u, p, y, (False,) * len(self.m.blocks[bi].event_in))
                elif hist is None:
                    fn(t, xv, zv, u, p, y)
                else:
                    fn(t, xv, zv, u, p, y, self.H, hist)
        except SimulationError:
            raise
        except Exception as exc:
            raise self._block_error(c[0] if c else None, "outputs", exc, t) from exc

    def _block_error(self, bi, what, exc, t):
        if bi is None:
            return SimulationError(f"{what}: {type(exc).__name__}: {exc}", t)
        cb = self.m.blocks[bi]
        where = _user_frame(exc)
        return SimulationError(f"{cb.block.type_name}.{what}() raised "
                               f"{type(exc).__name__}: {exc}{where}", t, cb.name)

    def _rhs(self, t, y):
        self._pass(self.rhs_calls, t, y)
        return self._derivatives(t, y, self.deriv)

    def _select_fresh(self, bi, t, x):
        """Block ``bi`` chooses its modes from its inputs, as at the start and after an
        event (``fresh``): engine/analysis, at an operating point it moved to."""
        cb = self.m.blocks[bi]
        crossed = np.zeros(cb.block.n_zero_crossings, dtype=np.int64)
        try:
            self.fns[bi].select_modes(t, x[cb.x], self.z[cb.z], self.u[bi], self.p[bi],
                                      crossed, True)
        except Exception as exc:
            raise self._block_error(bi, "select_modes", exc, t) from exc

    def _derivatives(self, t, y, entries):
        """dx/dt of the blocks of ``entries`` (items of ``self.deriv``) from the signals as
        they are (0 for the other states): engine/analysis reads one block's or all."""
        z = self.z
        dx = np.zeros(y.size)
        bi = None
        try:
            for bi, fn, _, ins, xs, zs, _, use_y, pre in entries:
                p, u = self.p[bi], self.u[bi]
                yb = self.y[bi] if use_y else None
                if yb is None:
                    fn(t, y[xs], z[zs], u, p, dx[xs])
                else:
                    if pre is not None:
                        pre(t, y[xs], z[zs], u, p, yb)
                    fn(t, y[xs], z[zs], u, p, yb, dx[xs])
        except Exception as exc:
            raise self._block_error(bi, "derivatives", exc, t) from exc
        return dx

    def _check_finite(self, t, x):
        """Raise the error naming the block that made a non-finite value."""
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
        self._check_states(t, x)
        for c in self.all_calls:
            cb = self.m.blocks[c[0]]
            for j, sl in c[4]:
                if not np.all(np.isfinite(self.sig[sl])):
                    raise SimulationError(f"output '{cb.block.outputs_[j].name}' is "
                                          f"{_fmt(self.sig[sl])}", t, cb.name,
                                          cb.block.outputs_[j].name)

    def _check_states(self, t, x):
        for cb in self.m.blocks:
            if cb.x.stop > cb.x.start and not np.all(np.isfinite(x[cb.x])):
                raise SimulationError("its continuous state became non-finite "
                                      f"({_fmt(x[cb.x])}); the system is unstable or "
                                      "the solver diverged", t, cb.name)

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
                upd.append((cb.index, self.fns[cb.index].update, None, None, cb.x, cb.z,
                            flags))                     # (p, u: self.p, self.u)
        critical = any(i in self.relevant for i in act) or \
            any(src[0] in self.relevant for src in fired)
        if not critical:
            for i in self.relevant:
                if any(src in act for src in blocks[i].in_src_block):
                    critical = True
                    break
        record_on = recording and self.rec.mode == "on" and \
            any(on in fired for on in self.rec.on_all)
        pc_lines = [k for k, (dl, _) in enumerate(self.lines)
                    if dl.piecewise_constant and blocks[blocks[dl.block].in_src_block[dl.input]]
                    .index in act]
        p = _Plan(calls, upd, critical, record_on, pc_lines)
        self._plans[key] = p
        return p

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
_EMPTY = np.zeros(0)


class _PerBlock:
    """A list of per-block values, each made by ``make(i)`` when first read."""

    __slots__ = ("_make", "_v")

    def __init__(self, make, n: int):
        self._make, self._v = make, [None] * n

    def __getitem__(self, i: int):
        v = self._v[i]
        if v is None:
            v = self._v[i] = self._make(i)
        return v

    def __len__(self) -> int:
        return len(self._v)
_EMPTY.flags.writeable = False


def _or_none(sl: slice):
    """A state slice, or None when it is empty (the pass then hands the block _EMPTY)."""
    return sl if sl.stop > sl.start else None


def _tick(k: int, period: float, offset: float) -> float:
    """Time of tick ``k``: from the integer count, never by accumulation (no drift)."""
    return offset if k == 0 else offset + k * period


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

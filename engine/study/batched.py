"""A chunk of a study's runs on one worker: rebound to compiled structures, run as rows.

For each run of the chunk, :class:`engine.compile.rebind.Rebinder` makes its model from the
worker's compiled base model (the context entries and blocks its parameters reach, nothing
else) and says its structure. Runs of one structure form a :class:`Group`: one generated and
compiled module, one set of run arrays (engine/simulate.py's ``prepare_run``), and the rows'
numbers (``P``, initial states, initial signals), run by engine/run/batch.py in one call of
compiled code. The metrics are then reduced from each row's recording with numpy (the same
:func:`evaluate_metric` on the same samples as a single run's).

Exactness. A row's arrays are those a single run of its parameter set would have: its ``P``
is the group's with the rebuilt blocks' parts written again (each block's layout, as the
code generator lays it out), its states and initial signals likewise, every other array a
copy of the group's. The first row rebound into a group on a worker is also compiled and
generated the full way and everything compared (``P``, states, signals, the module's key,
the structure's numbers, every run array); a difference turns rebinding off on that worker
(a notice on stderr) and every run is compiled as before. Runs the rebinding cannot take (a
parameter the compile step rejects, a structure the compiled engine does not run, the
interpreted engine), and rows that fail in the loop, run the per-run way
(engine/study/worker.py's ``run_task``), which gives the message that blames a block.
"""
from __future__ import annotations

import sys
import time
from collections import OrderedDict
from typing import Any

import numpy as np

#: structures kept per worker (a grid over dt has one per value)
GROUPS = 8


#: seconds between two looks for a structure's ahead-of-time library while its rows run
#: through numba (its background build may have finished)
LIBRARY_LOOK_S = 2.0


def library(plan):
    """The ahead-of-time library of ``plan``'s structure (with its specialised loop when
    there is one) that the rows can call, or None (engine/native/aot.py)."""
    from blocksim.engine.native import aot
    lib = aot.load(plan.key, aot.specialisation(plan.C[0]))
    return lib if lib is not None and lib.loop is not None else None


class Group:
    """One structure on a worker: its model, plan, compiled code (its ahead-of-time
    library, else its glue module loaded by numba) and run arrays."""

    def __init__(self, model, plan, code):
        from blocksim.engine.compile.rebind import initial_signals, offsets
        from blocksim.engine.run.batch import Rows
        from blocksim.engine.simulate import prepare_run
        self.model, self.plan = model, plan
        self.setup = prepare_run(model, plan)
        self.rows = Rows(code, self.setup)
        self.looked = time.monotonic()
        self.offsets = offsets(model)
        self.P0 = np.ascontiguousarray(plan.P)
        self.sig0 = initial_signals(model)
        self.verified = False

    def upgrade(self) -> None:
        """Rows running through numba move to the structure's ahead-of-time library once
        it is built (a look every :data:`LIBRARY_LOOK_S` seconds): the same numbers, the
        specialised loop."""
        if self.rows.machine_code == "numba" and (
                time.monotonic() - self.looked >= LIBRARY_LOOK_S):
            self.looked = time.monotonic()
            lib = library(self.plan)
            if lib is not None:
                self.rows.use(lib)

    def numbers(self, bound):
        """The row's (P, x0, z0, initial signals) on this structure: the group's, with the
        rebound blocks' parts computed from the rebuilt instances."""
        from blocksim.engine.compile.model import DISC
        from blocksim.engine.block.records import layout
        P = self.P0.copy()
        x0 = self.model.x0.astype(float).copy()
        z0 = self.model.z0.astype(float).copy()
        sig = self.sig0.copy()
        for bi in bound.rebuilt:
            cb, new = self.model.blocks[bi], bound.model.blocks[bi]
            a, b = self.offsets[bi]
            p = layout(new.block)[1]
            if p.size != b - a:
                raise ValueError("internal: a rebound block's parameters changed size")
            P[a:b] = p
            x0[cb.x] = bound.model.x0[new.x]
            z0[cb.z] = bound.model.z0[new.z]
            if cb.rate == DISC:
                init = new.block.initial_outputs(new.params)
                if init is not None:
                    for j, v in enumerate(init):
                        sig[cb.out[j]] = np.asarray(v, dtype=float).reshape(-1)
        return P, x0, z0, sig


def _same_run(a, b) -> str | None:
    """What differs between two runs' arrays (engine/simulate.py's prepare_run), or None."""
    def eq(u, v):
        u, v = np.asarray(u), np.asarray(v)
        if u.dtype.names:
            return u.shape == v.shape and u.tobytes() == v.tobytes()
        return u.shape == v.shape and u.dtype == v.dtype and np.array_equal(u, v,
                                                                            equal_nan=True)
    for name in ("arrays", "clocks", "breaks", "structure", "work"):
        ta, tb = getattr(a, name), getattr(b, name)
        for f in ta._fields:
            if not eq(getattr(ta, f), getattr(tb, f)):
                return f"{name}.{f}"
    for k, (u, v) in enumerate(zip(a.H, b.H)):
        if not eq(u, v):
            return f"H[{k}]"
    for name in ("rec_idx", "rec_t", "S", "IS"):
        if not eq(getattr(a, name), getattr(b, name)):
            return name
    if tuple(a.settings._replace(max_work=0)) != tuple(b.settings._replace(max_work=0)):
        return "settings"
    return None


class Batcher:
    """A worker's rebinding and groups for one study (engine/study/worker.py keeps one)."""

    def __init__(self, payload, base_model, varied):
        from blocksim.engine.compile.rebind import Rebinder
        self.p = payload
        self.rebinder = Rebinder(payload.diagram, base_model, varied)
        self.groups: OrderedDict = OrderedDict()
        self.off = False              # rebinding turned off (a verification failed)
        self.runs = 1                 # the runs of the chunk being run

    def warm_up(self) -> None:
        """Make the base structure's group now (its module loaded, its arrays made), and
        load the rows' compiled code: start-up, not the first chunk, pays for it."""
        import blocksim.engine.run.batch  # noqa: F401  (numba loads run_rows from its cache)
        m = self.rebinder.model
        ctx = m.context
        params = {k: ctx[k] for k in self.rebinder.varied if isinstance(ctx[k], float)}
        if len(params) == len(self.rebinder.varied):
            bound = _bind(self.rebinder, params)
            if bound is not None:
                self._group(bound, params)

    def _group(self, bound, params):
        """The group of ``bound``'s structure (made now from a full compile of the row when
        new; None: this structure runs the per-run way)."""
        key = bound.key
        if key in self.groups:
            self.groups.move_to_end(key)
            return self.groups[key]
        from blocksim.engine.compile.model import compile_diagram
        from blocksim.engine.native.codegen import Unsupported, generate, load_module
        from blocksim.engine.simulate import auto_watch
        g = None
        try:
            if key == self.rebinder.base_key:
                model = self.rebinder.model
            else:
                model = compile_diagram(self.p.diagram.with_overrides(params))
            plan = generate(model)
            if self.p.engine == "compiled" or (      # (auto: the chunk's runs to come)
                    self.p.engine == "auto" and auto_watch(plan, runs=self.runs) is None):
                lib = library(plan)
                if lib is not None:
                    g = Group(model, plan, lib)
                else:
                    g = Group(model, plan, load_module(plan))
                    # (its library, built in the background as a `blocksim run` does: the
                    # rows move to it when it is there, and the structure's next study
                    # starts on it)
                    from blocksim.engine.native import aot
                    aot.build_in_background(plan.key, aot.specialisation(plan.C[0]))
        except Unsupported:
            g = None
        except Exception:            # the row's compile step or generation fails: per run
            return None
        self.groups[key] = g
        while len(self.groups) > GROUPS:
            self.groups.popitem(last=False)
        return g

    def _verify(self, g: Group, bound, params, numbers) -> bool:
        """The row compiled the full way gives the same run as the rebound one."""
        from blocksim.engine.compile.model import compile_diagram
        from blocksim.engine.native.codegen import generate
        from blocksim.engine.simulate import prepare_run
        why = None
        try:
            m = compile_diagram(self.p.diagram.with_overrides(params))
            plan = generate(m)
            full = prepare_run(m, plan)
            if plan.key != g.plan.key:
                why = "the generated code"
            else:
                row = g.setup
                P, x0, z0, sig = numbers
                saved = (row.arrays.P.copy(), row.arrays.x.copy(), row.arrays.z.copy(),
                         row.arrays.sig.copy())
                row.arrays.P[:], row.arrays.x[:], row.arrays.z[:], row.arrays.sig[:] = \
                    P, x0, z0, sig
                try:
                    why = _same_run(full, row)
                finally:
                    (row.arrays.P[:], row.arrays.x[:], row.arrays.z[:],
                     row.arrays.sig[:]) = saved
        except Exception as exc:      # the full compile fails where the rebinding did not
            why = f"{type(exc).__name__}: {exc}"
        if why is not None:
            print(f"blocksim sweep: rebinding parameters differs from compiling them "
                  f"({why}); every run is compiled on this worker", file=sys.stderr)
            self.off = True
            return False
        g.verified = True
        return True

    def run(self, tasks, run_task) -> list[dict[str, Any]]:
        """The rows of ``tasks`` (``(index, params)`` each); ``run_task(task)`` runs one the
        per-run way (engine/study/worker.py's)."""
        done: list[dict[str, Any]] = []
        pending: dict[int, list] = {}        # id(group) -> [(task, bound, numbers, t_bind)]
        groups: dict[int, Group] = {}
        self.runs = max(1, len(tasks))
        for task in tasks:
            index, params = task
            t0 = time.perf_counter()
            bound = None if self.off else _bind(self.rebinder, params)
            g = None if bound is None else self._group(bound, params)
            if g is None:
                done.append(run_task(task))
                continue
            numbers = g.numbers(bound)
            if not g.verified and not self._verify(g, bound, params, numbers):
                done.append(run_task(task))
                continue
            pending.setdefault(id(g), []).append((task, bound, numbers,
                                                  time.perf_counter() - t0))
            groups[id(g)] = g
        for gid, items in pending.items():
            done.extend(self._run_group(groups[gid], items, run_task))
        return done

    def _run_group(self, g: Group, items, run_task) -> list[dict[str, Any]]:
        from blocksim.engine.simulate import recorded
        from blocksim.engine.study.metrics import MetricError, decimate, evaluate_metric
        from blocksim.engine.run.loop import OK
        P = np.stack([it[2][0] for it in items])
        X = np.stack([it[2][1] for it in items]).reshape(len(items), -1)
        Z = np.stack([it[2][2] for it in items]).reshape(len(items), -1)
        SIG = np.stack([it[2][3] for it in items]).reshape(len(items), -1)
        g.upgrade()
        t0 = time.perf_counter()
        status, samples, t_end, REC_T, REC_V = g.rows.run(P, X, Z, SIG)
        share = (time.perf_counter() - t0) / len(items)
        rec = g.setup.rec
        out = []
        for k, (task, bound, _, t_bind) in enumerate(items):
            index, params = task
            if status[k] != OK:              # the per-run way names the block
                out.append(run_task(task))
                continue
            t1 = time.perf_counter()
            n = int(samples[k])
            t = REC_T[k, :n]
            sigs = recorded(rec, t, REC_V[k, :, :n], copy=False)
            row: dict[str, Any] = {"run": index, "status": "ok", "error": None,
                                   "compile_time": t_bind, "t_end": float(g.setup.tf),
                                   "engine": "compiled"}
            metrics = {name: float("nan") for name, _ in self.p.metrics}
            try:
                for name, text in self.p.metrics:
                    metrics[name] = evaluate_metric(name, text, t, sigs, bound.model.context)
            except MetricError as exc:
                row["status"], row["error"] = "failed", str(exc)
            if self.p.keep_signals:
                ts, ss = decimate(t, sigs, self.p.every)
                row["signals"] = (np.array(ts), {k2: np.array(v) for k2, v in ss.items()})
            row["metrics"] = metrics
            row["params"] = params
            row["wall_time"] = share + t_bind + time.perf_counter() - t1
            out.append(row)
        return out


def _bind(rebinder, params):
    try:
        return rebinder.bind(params)
    except Exception:                 # anything unexpected: the compile step will say
        return None


__all__ = ["Batcher", "Group", "GROUPS"]

"""A compiled model with other values of some context entries, without compiling again.

A study runs one diagram with many parameter sets. The compile step (engine/compile/model.py)
costs 5-15 ms for the paper's diagram and code generation another 2-5 ms, while the run
itself is 25 ms at dt = 1e-3: repeating both for every parameter set costs more than half a
run. Most parameter sets change numbers only: the values of ``P`` (the run's flat parameter
array), the initial states, the initial outputs of discrete blocks. :class:`Rebinder` makes
the model of a parameter set from a compiled one by redoing only what those numbers depend
on:

1. the context entries that depend (transitively) on the varied names, in dependency order,
   with the same compiled expressions the compile step evaluates (``values._compile_value``);
2. the blocks whose parameters' texts (as written, or their defaults) use one of those
   entries, built again by the compile step's own :func:`build_block` in the new context;
3. everything else is the compiled model's: links, sizes, order, rates, layout.

What a rebuilt block declares besides its numbers (its ports and sizes, its functions and
their source, its ints and bools, its states' sizes, its clocks' periods, its delays, its
zero crossings: :func:`structure`), the solver settings and the recording's ``every`` are
the row's *structure*: :meth:`Rebinder.bind` returns it as a key, and a caller runs the row
on a model of that structure only (engine/study/batch.py groups rows by it; a structure not
seen yet is compiled the full way once). The blocks are not asked which context entries they
read: a block depends on the context through the texts of its parameters (an expression
block's ``expr`` names what it reads). Diagrams with subsystems (nested scopes) and a
subsystem file run on its own are not rebound (:class:`Unbindable`): their rows are compiled.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping

import numpy as np

from blocksim.engine.block.records import functions_of, layout
from blocksim.engine.compile.model import (DISC, STAMP_NONE, Model, _solver_settings, build_block,
                                           time_stamps)
from blocksim.engine.compile.values import _compile_value, _names_used
from blocksim.engine.errors import ExpressionError, ProblemList
from blocksim.engine.frozen import FrozenDict


class Unbindable(Exception):
    """The model cannot be rebound (the message says why); compile each parameter set."""


@dataclasses.dataclass(frozen=True)
class Bound:
    """One parameter set on a compiled model: the row's model (the compiled one with the
    rebuilt blocks, states and context), which blocks were rebuilt, and the structure key."""

    model: Model
    rebuilt: tuple[int, ...]          # block indices
    key: tuple


def structure(blk, params) -> tuple:
    """Everything of a block instance the compile step, the schedule and the code generator
    read, except the values of its floats and arrays (which go into ``P``, the states and
    the initial outputs): equal for two instances means the same generated code and the
    same run arrays apart from those numbers."""
    fields, _ = layout(blk)
    fns = functions_of(blk)
    kern = tuple((f, fn if isinstance(fn, str) or fn is None
                  else (getattr(getattr(fn, "py_func", fn), "__module__", None),
                        getattr(getattr(fn, "py_func", fn), "__qualname__", repr(fn))))
                 for f in ("outputs", "state_outputs", "derivatives", "update",
                           "zero_crossings", "select_modes")
                 for fn in (getattr(fns, f),))
    x0 = np.asarray(blk.initial_continuous_state(params), dtype=float)
    z0 = np.asarray(blk.initial_discrete_state(params), dtype=float)
    init = blk.initial_outputs(params)
    return (type(blk), tuple(fields), kern, bool(fns.derivatives_use_outputs), fns.source,
            tuple((i.name, i.size) for i in blk.inputs),
            tuple((o.name, o.size, o.depends_on) for o in blk.outputs_),
            tuple(sorted(blk.sizes.items())), tuple(sorted(blk.shapes.items())),
            tuple(blk.event_inputs), tuple(blk.event_outputs),
            tuple(sorted(blk.event_output_kinds.items())), blk.final_time(params),
            bool(blk.time_dependent), bool(blk.activates_itself),
            bool(getattr(blk, "pure_time", False)),
            bool(blk.holds_output), tuple(blk.history_inputs), blk.max_history,
            blk.min_history, int(blk.n_zero_crossings), bool(blk.has_update),
            getattr(blk, "records_as", None), getattr(blk, "semantics", None),
            tuple(tuple(float(v) for v in s) for s in blk.schedule(params))
            if blk.event_outputs else (),
            x0.size, z0.size,
            None if init is None else tuple(np.size(v) for v in init))


def _same(a, b) -> bool:
    """Two evaluated context values are the same value (NaN: never, so it is redone)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return a == b
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return False


class Rebinder:
    """Parameter sets of ``varied`` context names on ``model`` (compiled from ``diagram``)."""

    def __init__(self, diagram, model: Model, varied):
        from blocksim.engine.compile.palette import default_registry
        from blocksim.engine.compile.subsystems import flatten
        if diagram.subsystem is not None:
            raise Unbindable("a subsystem file run on its own")
        self.diagram, self.model = diagram, model
        self.varied = tuple(varied)
        raw = dict(diagram.context)
        raw.update(diagram.overrides)
        unknown = [v for v in self.varied if v not in raw]
        if unknown:
            raise Unbindable(f"no context entry {unknown[0]!r}")
        names = set(raw)
        self._fn, deps = {}, {}
        for k, v in raw.items():
            try:
                self._fn[k], deps[k] = _compile_value(v, names)
            except ExpressionError as exc:
                raise Unbindable(f"context '{k}': {exc}") from None
        # the entries a varied name reaches, in the compile step's order (a topological one)
        reached = set(self.varied)
        grew = True
        while grew:
            grew = False
            for k, ds in deps.items():
                if k not in reached and ds & reached:
                    reached.add(k)
                    grew = True
        self.reached = frozenset(reached)
        order, done = [], set(self.varied)
        pending = [k for k in raw if k in reached and k not in done]
        while pending:
            ready = [k for k in pending if not (deps[k] & reached) - done]
            if not ready:
                raise Unbindable("context entries refer to each other in a circle")
            for k in ready:
                order.append(k)
                done.add(k)
            pending = [k for k in pending if k not in done]
        self._order = tuple(order)
        # the blocks whose parameters' texts name a reached entry (the others stay as built)
        probs = ProblemList()
        flat = flatten(diagram, dict(model.context), set(), default_registry(), probs)
        if probs:
            raise Unbindable("the diagram does not flatten again")
        if any("." in fb.name for fb in flat.blocks) or \
                len(flat.blocks) != len(model.blocks):
            raise Unbindable("a diagram with subsystems (nested scopes)")
        self._flat = {fb.name: fb for fb in flat.blocks}
        self.blocks: list[int] = []
        for cb in model.blocks:
            fb = self._flat[cb.name]
            used = set()
            for q in fb.cls.parameters:
                used |= _names_used(fb.spec.params.get(q.name, q.default))
            if used & reached:
                self.blocks.append(cb.index)
        self._solver_uses = any(_names_used(v) & reached for v in diagram.solver.values())
        self._every_uses = bool(_names_used(diagram.record_mode.get("every")) & reached)
        self._base_solver = dict(model.solver)
        self._base_every = model.record_mode.get("every")
        self.base_key = self._key([(cb.index, structure(cb.block, cb.params))
                                   for cb in (model.blocks[i] for i in self.blocks)],
                                  self._base_solver, self._base_every)

    @staticmethod
    def _key(parts, solver, every) -> tuple:
        return (tuple(parts), tuple(sorted(solver.items(), key=lambda kv: kv[0])), every)

    def context(self, params: Mapping[str, float]) -> dict[str, Any] | None:
        """The evaluated context of a parameter set (None if an entry fails: the compile
        step then says why)."""
        ctx = dict(self.model.context)
        for k in self.varied:       # (as an override given as a number evaluates)
            ctx[k] = _compile_value(params[k], set())[0](ctx)
        try:
            for k in self._order:
                ctx[k] = self._fn[k](ctx)
        except (ArithmeticError, ValueError, TypeError, ExpressionError):
            return None
        return ctx

    def bind(self, params: Mapping[str, float]) -> Bound | None:
        """The row's model, or None when the compile step must see it (an entry or a block
        that does not evaluate, a parameter out of range: the compile step's message)."""
        ctx = self.context(params)
        if ctx is None:
            return None
        m = self.model
        semantics = m.solver["semantics"]
        blocks = list(m.blocks)
        x0, z0 = m.x0.copy(), m.z0.copy()
        parts = []
        problems = []
        for bi in self.blocks:
            cb = m.blocks[bi]
            fb = dataclasses.replace(self._flat[cb.name], scope=ctx)
            built = build_block(fb, semantics, lambda line, msg: problems.append(msg))
            if built is None:
                return None
            blk, params_b = built
            blk.sizes = dict(cb.block.sizes)
            blk.shapes = dict(cb.block.shapes)     # (the compile step's, as the sizes)
            try:
                if blk.check_sizes():
                    return None
                s = structure(blk, params_b)
                xb = np.asarray(blk.initial_continuous_state(params_b), dtype=float).reshape(-1)
                zb = np.asarray(blk.initial_discrete_state(params_b), dtype=float).reshape(-1)
            except Exception:      # a block's own error: the compile step names it
                return None
            if xb.size != cb.x.stop - cb.x.start or zb.size != cb.z.stop - cb.z.start:
                return None
            x0[cb.x], z0[cb.z] = xb, zb
            parts.append((bi, s))
            blocks[bi] = dataclasses.replace(cb, block=blk, params=params_b)
        solver, every = self._base_solver, self._base_every
        if self._solver_uses:
            probs = ProblemList()
            solver = _solver_settings(self.diagram, ctx, probs)
            if probs:
                return None
        if self._every_uses:
            try:
                every = float(_compile_value(self.diagram.record_mode["every"], set(ctx))[0](ctx))
            except (ExpressionError, ValueError, TypeError, ArithmeticError):
                return None
            if not every > 0 or not math.isfinite(every):
                return None
        key = self._key(parts, solver, every)
        row = dataclasses.replace(m, context=FrozenDict(ctx), blocks=blocks, x0=x0, z0=z0,
                                  diagram=self.diagram.with_overrides(params))
        return Bound(row, tuple(self.blocks), key)


def parameters(model: Model, blocks=None, P: np.ndarray | None = None,
               offsets=None) -> np.ndarray:
    """The run's flat parameter array ``P`` of ``model`` (as engine/native/codegen.py lays
    it out: each block's :func:`layout`, in block order); with ``P``, ``blocks`` and their
    ``offsets`` (:func:`offsets`), ``P`` with only those blocks' parts computed again."""
    if P is None or blocks is None:
        parts = [layout(cb.block)[1] for cb in model.blocks]
        return np.ascontiguousarray(np.concatenate(parts) if parts else np.zeros(0))
    out = P.copy()
    for bi in blocks:
        a, b = offsets[bi]
        p = layout(model.blocks[bi].block)[1]
        if p.size != b - a:
            raise ValueError("the block's parameters changed size")
        out[a:b] = p
    return out


def offsets(model: Model) -> list[tuple[int, int]]:
    """Each block's ``(start, stop)`` in ``P``."""
    off, out = 0, []
    for cb in model.blocks:
        n = sum(f.size for f in layout(cb.block)[0])
        out.append((off, off + n))
        off += n
    return out


def initial_signals(model: Model) -> np.ndarray:
    """The signal vector a run starts from: zeros, each discrete block's initial outputs, and
    after the ``n_sig`` signals the time stamps of the pure functions of time
    (engine/compile/model.py, ``time_stamps``) at "never" (engine/simulate.py's runs start
    from it)."""
    stamps = time_stamps(model)
    sig = np.zeros(max(model.n_sig, 0) + len(stamps))
    sig[model.n_sig:] = STAMP_NONE       # (the pure functions of time: not computed yet)
    for cb in model.blocks:
        if cb.rate == DISC:
            init = cb.block.initial_outputs(cb.params)
            if init is not None:
                for j, v in enumerate(init):
                    sig[cb.out[j]] = np.asarray(v, dtype=float).reshape(-1)
    return sig


#: this process's rebinders of models run with ``set=`` (:func:`with_values`), by the model
#: (weakly: a Model is not hashable) and the names set
_REBINDERS: dict[tuple, tuple] = {}


def with_values(model: Model, values: Mapping[str, Any] | None = None,
                solver: Mapping[str, Any] | None = None) -> Model:
    """``model`` with other values of some context entries (and solver settings): what
    compiling its diagram with them gives (``model.diagram.with_overrides(values, solver)``),
    made without compiling where only numbers change (the blocks that read the names are
    built again, :class:`Rebinder`; ``Model.run(set=...)``, as Simulink's tunable
    parameters). A value that changes the structure, or that the compile step refuses, is
    compiled the full way (its :class:`DiagramError` says why); so are other solver
    settings, which the compile step reads (the semantics builds blocks, the time tolerance
    checks clocks). The first rebinding of a model is checked against a full compile (the
    parameters, states and initial signals), as a study's first row is."""
    from blocksim.engine.compile.model import compile_diagram
    values = dict(values or {})
    if solver:
        return compile_diagram(model.diagram.with_overrides(values, solver, given_by="set="))
    if not values:
        return model
    entry = _rebinder(model, tuple(sorted(values)))
    if entry is not None:
        rebinder, state = entry
        try:
            bound = rebinder.bind(values)
        except Exception:           # anything unexpected: the compile step says what
            bound = None
        if bound is not None and bound.key == rebinder.base_key:
            if not state["checked"]:
                full = compile_diagram(model.diagram.with_overrides(values, given_by="set="))
                state["checked"] = True
                if not _same_numbers(bound.model, full):
                    state["off"] = True
                    return full
            _remember(bound.model, model)
            return bound.model
    return compile_diagram(model.diagram.with_overrides(values, given_by="set="))


#: the models :func:`with_values` rebound, by id: (the model, the one it was rebound from),
#: weakly
_FROM: dict[int, tuple] = {}


def _remember(model: Model, base: Model) -> None:
    import weakref
    if len(_FROM) > 256:
        for k in [k for k, (ref, _) in _FROM.items() if ref() is None]:
            del _FROM[k]
    _FROM[id(model)] = (weakref.ref(model), weakref.ref(base))


def rebound_from(model: Model) -> Model | None:
    """The model that :func:`with_values` rebound ``model`` from (the same structure, other
    numbers: engine/simulate.py runs it on that model's generated glue), or None."""
    hit = _FROM.get(id(model))
    return hit[1]() if hit is not None and hit[0]() is model else None


def _rebinder(model: Model, names: tuple[str, ...]):
    """The (rebinder, state) of ``model`` for the context names ``names``, made once; None
    when the model cannot be rebound (or a check found a difference)."""
    import weakref
    key = (id(model), names)
    hit = _REBINDERS.get(key)
    if hit is not None and hit[0]() is model:
        return None if hit[1] is None or hit[1][1]["off"] else hit[1]
    try:
        entry = (Rebinder(model.diagram, model, names), {"checked": False, "off": False})
    except Unbindable:
        entry = None
    except Exception:       # (a diagram the rebinder cannot read again: compiled instead)
        entry = None
    if len(_REBINDERS) > 64:
        for k in [k for k, (ref, _) in _REBINDERS.items() if ref() is None]:
            del _REBINDERS[k]
    _REBINDERS[key] = (weakref.ref(model), entry)
    return entry


def _same_numbers(a: Model, b: Model) -> bool:
    """Two models of one structure give the run the same numbers: parameters, states,
    initial signals and context."""
    def eq(u, v):
        u, v = np.asarray(u), np.asarray(v)
        return u.shape == v.shape and np.array_equal(u, v, equal_nan=True)
    try:
        return (eq(parameters(a), parameters(b)) and eq(a.x0, b.x0) and eq(a.z0, b.z0)
                and eq(initial_signals(a), initial_signals(b))
                and set(a.context) == set(b.context)
                and all(_same(a.context[k], b.context[k]) or a.context[k] is b.context[k]
                        for k in a.context))
    except Exception:
        return False


__all__ = ["Rebinder", "Bound", "Unbindable", "structure", "parameters", "offsets",
           "initial_signals", "with_values", "rebound_from"]

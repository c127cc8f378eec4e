"""Evaluating a diagram around an operating point, with inputs cut in: what
engine/analysis/linearize.py and trim.py share (docs/linearize.md).

An :class:`Evaluator` holds the model with one slot per input after its signals (a cut
input port reads its slot; the readers of a signal input read the signal plus its slot) and
evaluates it through the engine's own Python pass (engine/run/schedule.py: ``_pass`` and
``_derivatives``, the block functions the run calls): nonlinearly, and linearly, block by
block (each block's declared ``jacobians`` or numerical ones, engine/analysis/numdiff.py),
joined along the links in the compiled order.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from blocksim.engine.block.helpers import resolved
from blocksim.engine.block.records import functions_of
from blocksim.engine.compile.model import CONT, CONST, Model
from blocksim.engine.errors import DiagramError, Problem, SimulationError, Where


@dataclass(frozen=True)
class Point:
    """An operating point: the time, the states and the model's signal vector (whose held and
    constant outputs the linearization keeps)."""

    t: float
    x: np.ndarray
    z: np.ndarray
    signals: np.ndarray


@dataclass(frozen=True)
class Port:
    """A ``BLOCK.PORT`` of an input or output list, resolved in a model."""

    text: str
    block: int
    kind: str                 # "out" (a signal) or "in" (an input port)
    index: int                # the port's index among the block's outputs or inputs
    sl: slice                 # the signal it names (out) or its driver's (in)
    size: int

    @property
    def names(self) -> list[str]:
        return [self.text] if self.size == 1 else [f"{self.text}[{i}]" for i in range(self.size)]


# -- names ------------------------------------------------------------------------------------
def state_names(model: Model) -> list[str]:
    """``block.i`` for each continuous state, in the model's order."""
    out = []
    for cb in model.blocks:
        out += [f"{cb.name}.{i}" for i in range(cb.x.stop - cb.x.start)]
    return out


def _where(model: Model, bi: int | None = None, port: str | None = None) -> Where:
    if bi is None:
        return Where(model.diagram.path)
    cb = model.blocks[bi]
    return Where(model.diagram.path, cb.line, cb.name, port)


def resolve(model: Model, text: str, what: str = "input") -> Port:
    """``BLOCK.PORT`` (or ``BLOCK`` of one output) as a :class:`Port`; a DiagramError naming
    the file and the block otherwise."""
    name, _, port = text.rpartition(".")
    if not name or name not in model.by_name:
        name, port = (text, None) if text in model.by_name or not name else (name, port)
    bi = model.by_name.get(name)
    if bi is None:
        from difflib import get_close_matches
        close = get_close_matches(name, list(model.by_name), n=3, cutoff=0.5)
        hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
        raise DiagramError(Problem(_where(model), f"--{what} {text}: no block '{name}'{hint}"))
    cb = model.blocks[bi]
    outs = [o.name for o in cb.block.outputs_]
    ins = [i.name for i in cb.block.inputs]
    ports = (f"its outputs: {', '.join(outs) or 'none'}; its inputs: {', '.join(ins) or 'none'}")
    if port is None:
        if len(outs) != 1:
            raise DiagramError(Problem(_where(model, bi), f"--{what} {text}: name a port "
                                                          f"({ports})"))
        port = outs[0]
    if port in outs:
        if port in ins:
            raise DiagramError(Problem(_where(model, bi, port), f"--{what} {text}: the block has "
                                       "an input and an output of that name"))
        j = outs.index(port)
        sl = cb.out[j]
        return Port(text, bi, "out", j, sl, sl.stop - sl.start)
    if port in ins:
        k = ins.index(port)
        sl = cb.in_src[k]
        return Port(text, bi, "in", k, sl, sl.stop - sl.start)
    raise DiagramError(Problem(_where(model, bi, port), f"--{what} {text}: no port '{port}' "
                                                        f"({ports})"))


# -- the operating point ----------------------------------------------------------------------
def initial_point(model: Model) -> Point:
    """The start: the initial states, the modes chosen from them, the outputs of the start's
    pass (docs/semantics.md, "At the start", before its events)."""
    from blocksim.engine.compile.rebind import initial_signals
    from blocksim.engine.run.schedule import Schedule
    run = Schedule(model)
    run.sig[:] = initial_signals(model)[:model.n_sig]
    x = model.x0.astype(float).copy()
    t = run.t0
    # (a delay's output at the start reads its history, which only a run has: left at 0)
    calls = [c for c in run.init_calls if not model.blocks[c[0]].block.history_inputs]
    run._pass(calls, t, x)
    if run.zc_blocks:
        for b in run.zc_blocks:
            run._select_fresh(b[0], t, x)
        run._pass(calls, t, x)
    return Point(t, x, run.z.copy(), run.sig.copy())


def point_at(model: Model, t: float, engine: str = "auto") -> Point:
    """The state at time ``t`` of a run of ``model`` (the run's held outputs as it left them:
    an event exactly at ``t`` is not executed, docs/semantics.md)."""
    from blocksim.engine.simulate import simulate
    t0 = float(model.solver["start_time"])
    if t == t0:
        return initial_point(model)
    if not t > t0:
        raise SimulationError(f"--at {t:g}: before the start time {t0:g}", t)
    res = simulate(model, final_time=t, engine=engine)
    if res.error is not None:
        raise res.error
    f = res.final
    return Point(float(t), f["x"].copy(), f["z"].copy(), f["signals"].copy())


# -- the diagram with its inputs cut in -------------------------------------------------------
class Evaluator:
    """The model with one slot per input after its signals, evaluated through the engine's
    Python pass (engine/run/schedule.py) at a point, nonlinearly (:meth:`evaluate`) and
    linearly (:meth:`linearize`). Not thread-safe: it owns one Schedule's arrays."""

    def __init__(self, model: Model, inputs: Sequence[str], outputs: Sequence[str]):
        from blocksim.engine.run.schedule import Schedule
        self.model = model
        self.inputs = [resolve(model, s, "input") for s in inputs]
        self.outputs = [resolve(model, s, "output") for s in outputs]
        seen = set()
        for p in self.inputs:
            if (p.block, p.kind, p.index) in seen:
                raise DiagramError(Problem(_where(model, p.block), f"--input {p.text} is "
                                                                   "given twice"))
            seen.add((p.block, p.kind, p.index))
        blocks = [dataclasses.replace(cb, in_src=list(cb.in_src)) for cb in model.blocks]
        n = model.n_sig
        self.slots: list[slice] = []
        self.cut: set[tuple[int, int]] = set()
        for p in self.inputs:                         # cut ports first: they keep their slot
            sl = slice(n, n + p.size)
            self.slots.append(sl)
            n += p.size
            if p.kind == "in":
                self.cut.add((p.block, p.index))
                blocks[p.block].in_src[p.index] = sl
        #: signal inputs: (slot, driver's signal, driver block, its output port)
        self.adds = []
        for p, sl in zip(self.inputs, self.slots):
            if p.kind == "out":
                for cb in blocks:
                    for k, src in enumerate(cb.in_src):
                        if (cb.index, k) not in self.cut and src == p.sl:
                            cb.in_src[k] = sl
                self.adds.append((sl, p.sl, p.block, p.index))
        self.n_w = n - model.n_sig
        self.cm = dataclasses.replace(model, blocks=blocks, n_sig=n)
        self.run = run = Schedule(self.cm)
        cont = set(model.rhs_blocks) | {cb.index for cb in model.blocks if cb.rate == CONT}
        self.evaluated = {cb.index for cb in model.blocks
                          if (cb.rate == CONST or cb.index in cont)
                          and not cb.block.holds_output and not cb.block.history_inputs}
        self.calls = [c for c in run.all_calls if c[0] in self.evaluated]
        self.deriv = {e[0]: e for e in run.deriv}
        self.jac_kind: dict[str, str] = {}
        self.numeric_error = {"A": 0.0, "B": 0.0, "C": 0.0, "D": 0.0}
        # the pass, cut after each call that writes a signal input's driver
        self.segments: list[tuple[list, list]] = []
        self.pre_adds = []
        written = {}
        for i, c in enumerate(self.calls):
            for j, _ in c[4]:
                written[(c[0], j)] = i
        at = {}
        for a in self.adds:
            i = written.get((a[2], a[3]))
            if i is None:
                self.pre_adds.append(a)
            else:
                at.setdefault(i, []).append(a)
        start = 0
        for i in sorted(at):
            self.segments.append((self.calls[start:i + 1], at[i]))
            start = i + 1
        self.segments.append((self.calls[start:], []))

    # -- the point -----------------------------------------------------------------------
    def input_values(self, point: Point) -> np.ndarray:
        """The inputs' values at ``point`` without perturbation: a cut port reads its
        driver's value, a signal input adds 0."""
        w = np.zeros(self.n_w)
        for p, sl in zip(self.inputs, self.slots):
            if p.kind == "in":
                w[sl.start - self.model.n_sig:sl.stop - self.model.n_sig] = point.signals[p.sl]
        return w

    def set_point(self, point: Point) -> None:
        run = self.run
        run.sig[:self.model.n_sig] = point.signals
        run.sig[self.model.n_sig:] = 0.0
        run.z[:] = point.z
        self.t = float(point.t)

    def evaluate(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """dx/dt at ``(x, w)``, the signals left in ``self.run.sig``."""
        run, n0 = self.run, self.model.n_sig
        sig = run.sig
        for p, sl in zip(self.inputs, self.slots):
            if p.kind == "in":
                sig[sl] = w[sl.start - n0:sl.stop - n0]
        for sl, src, _, _ in self.pre_adds:
            sig[sl] = sig[src] + w[sl.start - n0:sl.stop - n0]
        for calls, adds in self.segments:
            run._pass(calls, self.t, x)
            for sl, src, _, _ in adds:
                sig[sl] = sig[src] + w[sl.start - n0:sl.stop - n0]
        return run._derivatives(self.t, x, list(self.deriv.values()))

    def output_values(self) -> np.ndarray:
        sig = self.run.sig
        return np.concatenate([sig[self._out_slice(p)] for p in self.outputs]) \
            if self.outputs else np.zeros(0)

    def _out_slice(self, p: Port) -> slice:
        if p.kind == "out" or (p.block, p.index) in self.cut:
            return p.sl
        return self.cm.blocks[p.block].in_src[p.index]     # what it reads (maybe perturbed)

    def select_modes(self, x: np.ndarray, w: np.ndarray) -> bool:
        """Choose the zero-crossing blocks' modes afresh at ``(x, w)`` (as after an event);
        True if one changed."""
        run = self.run
        before = run.z.copy()
        self.evaluate(x, w)
        for b in run.zc_blocks:
            if b[0] in self.evaluated:
                run._select_fresh(b[0], self.t, x)
        self.evaluate(x, w)
        return not np.array_equal(before, run.z)

    # -- structure -----------------------------------------------------------------------
    def _sources(self, cb) -> list[int | None]:
        """Per input of block ``cb`` (of the cut model): the block driving it, None for a
        slot."""
        owner = self._owner()
        return [owner.get(sl.start) for sl in cb.in_src]

    def _owner(self) -> dict[int, int]:
        if not hasattr(self, "_owners"):
            self._owners = {}
            for cb in self.cm.blocks:
                for sl in cb.out:
                    self._owners[sl.start] = cb.index
            for sl, _, drv, _ in self.adds:
                self._owners[sl.start] = -1 - drv          # (a perturbed copy of drv's signal)
        return self._owners

    def check_paths(self) -> set[int]:
        """The blocks the states or inputs reach (live); refuses a sampled block or a delay on
        a path from them to a derivative or an output."""
        cm = self.cm
        blocks = cm.blocks
        srcs = [self._sources(cb) for cb in blocks]
        has_x = {cb.index for cb in blocks if cb.x.stop > cb.x.start}
        # live: a state or an input reaches it (a slot: None or a perturbed copy, < 0)
        live = set(has_x)
        changed = True
        while changed:
            changed = False
            for cb in blocks:
                if cb.index not in live and any(s is None or s < 0 or s in live
                                                for s in srcs[cb.index]):
                    live.add(cb.index)
                    changed = True
        # matter: its outputs reach a derivative or a requested output
        matter = set(has_x)
        for p in self.outputs:
            s = self._owner().get(self._out_slice(p).start)
            if s is not None:
                matter.add(s if s >= 0 else -1 - s)
        stack = list(matter)
        while stack:
            for s in srcs[stack.pop()]:
                if s is not None:
                    s = s if s >= 0 else -1 - s
                    if s not in matter:
                        matter.add(s)
                        stack.append(s)
        for bi in sorted(live & matter - self.evaluated):
            cb = blocks[bi]
            blk = cb.block
            if blk.history_inputs:
                why = (f"{blk.type_name} reads its input's past: a delay has no finite linear "
                       "model; for the linearization replace it by a Pade approximant (a "
                       "transfer_function block)")
            else:
                clocks = sorted({blocks[a[0]].name for a in cb.activators})
                cut = next((f"{r.name}.{r.block.inputs[k].name}" for r in blocks
                            for k, s in enumerate(srcs[r.index]) if s == bi), None)
                why = (f"{blk.type_name} is sampled (clock {', '.join(clocks) or 'its own'}): "
                       "blocksim linearizes the continuous part only; cut the path at a port "
                       "it drives" + (f" (--input {cut})" if cut else ""))
            raise DiagramError(Problem(_where(self.model, bi), f"cannot linearize through it: "
                                                               f"{why}"))
        return live

    # -- block Jacobians -----------------------------------------------------------------
    def _block_jacobians(self, bi: int, x: np.ndarray):
        """(A_b, B_b, C_b, D_b) of block ``bi`` at the point in its stacked ports."""
        run = self.run
        cb = self.cm.blocks[bi]
        blk = cb.block
        nb = cb.x.stop - cb.x.start
        mb = sum(sl.stop - sl.start for sl in cb.in_src)
        qb = sum(sl.stop - sl.start for sl in cb.out)
        fns = resolved(functions_of(blk))
        if fns.jacobians is not None:
            A, B, C, D = np.zeros((nb, nb)), np.zeros((nb, mb)), np.zeros((qb, nb)), \
                np.zeros((qb, mb))
            try:
                fns.jacobians(self.t, x[cb.x], run.z[cb.z], run.u[bi], run.p[bi], A, B, C, D)
            except Exception as exc:
                raise run._block_error(bi, "jacobians", exc, self.t) from exc
            self.jac_kind[cb.name] = "declared"
            return A, B, C, D
        from blocksim.engine.analysis.numdiff import jacobian
        calls = [c for c in self.calls if c[0] == bi]
        entry = self.deriv.get(bi)
        sig = run.sig
        saved = sig.copy()
        xw = x.copy()

        def F(v):
            xw[cb.x] = v[:nb]
            off = nb
            for sl in cb.in_src:
                k = sl.stop - sl.start
                sig[sl] = v[off:off + k]
                off += k
            run._pass(calls, self.t, xw)
            dx = run._derivatives(self.t, xw, [entry])[cb.x] if entry is not None \
                else np.zeros(0)
            return np.concatenate([dx] + [sig[sl] for sl in cb.out])

        v0 = np.concatenate([x[cb.x]] + [sig[sl] for sl in cb.in_src])
        try:
            J, E = jacobian(F, v0)
        finally:
            sig[:] = saved
        self.jac_kind[cb.name] = "numerical"
        for key, blk_err in (("A", E[:nb, :nb]), ("B", E[:nb, nb:]), ("C", E[nb:, :nb]),
                             ("D", E[nb:, nb:])):
            if blk_err.size:
                self.numeric_error[key] = max(self.numeric_error[key], float(blk_err.max()))
        return J[:nb, :nb], J[:nb, nb:], J[nb:, :nb], J[nb:, nb:]

    def linearize(self, x: np.ndarray, w: np.ndarray):
        """(A, B, C, D) at ``(x, w)`` of the point set by :meth:`set_point`."""
        self.evaluate(x, w)
        live = self.check_paths()
        cm = self.cm
        n, nw, N = cm.n_x, self.n_w, cm.n_sig
        Sx, Sw = np.zeros((N, n)), np.zeros((N, nw))
        n0 = self.model.n_sig
        for p, sl in zip(self.inputs, self.slots):
            if p.kind == "in":
                Sw[sl, sl.start - n0:sl.stop - n0] = np.eye(p.size)
        eye_w = np.eye(nw)

        def add(sl, src):
            Sx[sl] = Sx[src]
            Sw[sl] = Sw[src] + eye_w[sl.start - n0:sl.stop - n0]

        for sl, src, _, _ in self.pre_adds:
            add(sl, src)
        J: dict[int, tuple] = {}
        self.jac_kind = {}
        self.numeric_error = {"A": 0.0, "B": 0.0, "C": 0.0, "D": 0.0}
        for calls, adds in self.segments:
            for c in calls:
                bi = c[0]
                if bi not in live:
                    continue
                if bi not in J:
                    J[bi] = self._block_jacobians(bi, x)
                _, _, Cb, Db = J[bi]
                cb = cm.blocks[bi]
                Ux = np.vstack([Sx[sl] for sl in cb.in_src]) if cb.in_src else np.zeros((0, n))
                Uw = np.vstack([Sw[sl] for sl in cb.in_src]) if cb.in_src else np.zeros((0, nw))
                roff = _offsets(cb.out)
                coff = _offsets(cb.in_src)
                for j, sl in c[4]:
                    rows = slice(roff[j], roff[j + 1])
                    dep = cb.block.outputs_[j].depends_on
                    Dj = Db[rows].copy()
                    if dep is not None:         # declared independent: exactly 0
                        keep = np.zeros(Dj.shape[1], dtype=bool)
                        for name in dep:
                            k = cb.block.in_index(name)
                            keep[coff[k]:coff[k + 1]] = True
                        Dj[:, ~keep] = 0.0
                    Sx[sl] = Dj @ Ux
                    Sx[sl, cb.x] += Cb[rows]
                    Sw[sl] = Dj @ Uw
            for sl, src, _, _ in adds:
                add(sl, src)
        A, B = np.zeros((n, n)), np.zeros((n, nw))
        for bi, e in self.deriv.items():
            if bi not in live:
                continue
            if bi not in J:
                J[bi] = self._block_jacobians(bi, x)
            Ab, Bb, _, _ = J[bi]
            cb = cm.blocks[bi]
            Ux = np.vstack([Sx[sl] for sl in cb.in_src]) if cb.in_src else np.zeros((0, n))
            Uw = np.vstack([Sw[sl] for sl in cb.in_src]) if cb.in_src else np.zeros((0, nw))
            A[cb.x] = Bb @ Ux
            A[cb.x, cb.x] += Ab
            B[cb.x] = Bb @ Uw
        rows_x = [Sx[self._out_slice(p)] for p in self.outputs]
        rows_w = [Sw[self._out_slice(p)] for p in self.outputs]
        C = np.vstack(rows_x) if rows_x else np.zeros((0, n))
        D = np.vstack(rows_w) if rows_w else np.zeros((0, nw))
        self.evaluate(x, w)              # (the signals of the point, for the caller)
        return A, B, C, D


def _offsets(slices) -> list[int]:
    out = [0]
    for sl in slices:
        out.append(out[-1] + sl.stop - sl.start)
    return out


# -- helpers of the API ---------------------------------------------------------------------
def _as_model(model) -> Model:
    if isinstance(model, Model):
        return model
    import blocksim
    return blocksim.compile(model)


def _values(ports: list[Port], given, what: str, model: Model) -> dict[int, np.ndarray]:
    """``given`` (a mapping name -> value, or a sequence in port order) as per-port arrays."""
    if given is None:
        return {}
    if not isinstance(given, Mapping):
        flat = np.asarray(given, dtype=float).reshape(-1)
        if flat.size != sum(p.size for p in ports):
            raise ValueError(f"{what}: {flat.size} values for {sum(p.size for p in ports)} "
                             "entries")
        out, off = {}, 0
        for i, p in enumerate(ports):
            out[i] = flat[off:off + p.size]
            off += p.size
        return out
    out = {}
    texts = [p.text for p in ports]
    for k, v in given.items():
        if k not in texts:
            raise DiagramError(Problem(_where(model), f"{what} {k}: not among the "
                                                      f"{'inputs' if what == 'u' else 'outputs'}"
                                                      f" ({', '.join(texts) or 'none'})"))
        i = texts.index(k)
        out[i] = np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (ports[i].size,))
    return out


def _state_index(model: Model, names, what: str) -> list[int]:
    """State names ``block.i``, or ``block`` for all its states, as indices."""
    all_names = state_names(model)
    out = []
    for name in names:
        if name in all_names:
            out.append(all_names.index(name))
            continue
        cb = model.blocks[model.by_name[name]] if name in model.by_name else None
        if cb is None or cb.x.stop == cb.x.start:
            raise DiagramError(Problem(_where(model), f"{what} {name}: no such state (the "
                                                      f"states: {', '.join(all_names)})"))
        out += list(range(cb.x.start, cb.x.stop))
    return out


def states_from(model: Model, given, x: np.ndarray) -> np.ndarray:
    """``x`` with the states ``given`` (a vector of all, or values by state name) replaced."""
    x = x.astype(float).copy()
    if isinstance(given, Mapping):
        for name, v in given.items():
            idx = _state_index(model, [name], "x")
            x[idx] = np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (len(idx),))
        return x
    v = np.asarray(given, dtype=float).reshape(-1)
    if v.size != x.size:
        raise ValueError(f"x: {v.size} values for {x.size} states")
    return v.copy()

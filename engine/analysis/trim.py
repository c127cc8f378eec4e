"""Equilibria of a diagram's continuous part (Xcos's steadycos, Simulink's ``findop``):
docs/linearize.md.

    tr = trim(model, inputs=["motor.U"], u={"motor.U": 0.3}, outputs=["motor.q"])
    tr.x, tr.u, tr.y, tr.dx, tr.success

As in steadycos: the states are free unless fixed (``fixed_states``), the inputs fixed at
their values unless freed (``free_inputs``), the outputs free unless given a target (``y``),
and every derivative must vanish unless freed (``free_derivatives``: a motor turning at a
constant speed has a free angle's derivative). The unknowns solve ``dx/dt = 0`` (those not
freed) and ``y = target`` by scipy's ``least_squares`` (trust region reflective), with the
Jacobian of the linear model (engine/analysis/evaluate.py: exact where the blocks declare
it). Modes of zero-crossing blocks are chosen afresh at the solution; if one changed, it is
solved again with the new modes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from blocksim.engine.analysis.evaluate import (Evaluator, Point, _as_model, _state_index,
                                               _values, _where, initial_point, point_at,
                                               state_names, states_from)
from blocksim.engine.errors import DiagramError, Problem

#: rounds of "solve, then choose the modes afresh" before giving up
MODE_ROUNDS = 10


@dataclass
class TrimResult:
    x: np.ndarray
    w: np.ndarray            # the inputs' values (a signal input: the offset added to it)
    y: np.ndarray
    dx: np.ndarray
    residual: float          # the largest |dx/dt| or |y - target| that must vanish
    success: bool
    message: str
    nfev: int
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    point: Point | None = None

    @property
    def u(self) -> np.ndarray:
        return self.w

    def as_dict(self) -> dict[str, Any]:
        return {"success": self.success, "message": self.message,
                "residual": self.residual, "evaluations": self.nfev,
                "x": dict(zip(self.states, map(float, self.x))),
                "u": dict(zip(self.inputs, map(float, self.w))),
                "y": dict(zip(self.outputs, map(float, self.y))),
                "dx": dict(zip(self.states, map(float, self.dx)))}


def trim_evaluator(ev: Evaluator, x: np.ndarray, w: np.ndarray, *,
                   fixed_states: Mapping[str, Any] | Sequence[str] | None = None,
                   free_inputs: Iterable[str] = (), y: Mapping[str, Any] | None = None,
                   free_derivatives: Iterable[str] = (), tol: float = 1e-9) -> TrimResult:
    """The equilibrium from ``(x, w)`` for the evaluator's inputs and outputs (at its point)."""
    from scipy.optimize import least_squares
    model = ev.model
    x, w = x.astype(float).copy(), w.astype(float).copy()
    fixed: list[int] = []
    if fixed_states:
        names = list(fixed_states)
        fixed = _state_index(model, names, "fixed state")
        if isinstance(fixed_states, Mapping):
            for name in names:
                v = fixed_states[name]
                if v is not None:
                    idx = _state_index(model, [name], "fixed state")
                    x[idx] = np.broadcast_to(np.asarray(v, dtype=float).reshape(-1),
                                             (len(idx),))
    xfree = np.array([i for i in range(model.n_x) if i not in set(fixed)], dtype=int)
    texts = [p.text for p in ev.inputs]
    wfree = []
    for name in free_inputs:
        if name not in texts:
            raise DiagramError(Problem(_where(model), f"free input {name}: not among the "
                                                      f"inputs ({', '.join(texts) or 'none'})"))
        sl = ev.slots[texts.index(name)]
        wfree += list(range(sl.start - model.n_sig, sl.stop - model.n_sig))
    wfree = np.array(wfree, dtype=int)
    dfree = set(_state_index(model, list(free_derivatives), "free derivative"))
    drows = np.array([i for i in range(model.n_x) if i not in dfree], dtype=int)
    targets = _values(ev.outputs, y, "y", model)
    trows, tval, off = [], [], 0
    for i, p in enumerate(ev.outputs):
        if i in targets:
            trows += list(range(off, off + p.size))
            tval += list(targets[i])
        off += p.size
    trows, tval = np.array(trows, dtype=int), np.array(tval, dtype=float)
    nfev = [0]

    def unpack(v):
        x[xfree] = v[:xfree.size]
        w[wfree] = v[xfree.size:]

    def residual(v):
        unpack(v)
        nfev[0] += 1
        dx = ev.evaluate(x, w)
        yv = ev.output_values()
        return np.concatenate([dx[drows], yv[trows] - tval])

    def jac(v):
        unpack(v)
        A, B, C, D = ev.linearize(x, w)
        top = np.hstack([A[np.ix_(drows, xfree)], B[np.ix_(drows, wfree)]])
        bottom = np.hstack([C[np.ix_(trows, xfree)], D[np.ix_(trows, wfree)]])
        return np.vstack([top, bottom])

    message, ok = "nothing to solve", True
    for _ in range(MODE_ROUNDS):
        v0 = np.concatenate([x[xfree], w[wfree]])
        if v0.size and (drows.size or trows.size):
            sol = least_squares(residual, v0, jac=jac, method="trf", x_scale="jac",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
            unpack(sol.x)
            message = sol.message
        if not ev.select_modes(x, w):
            break
    else:
        message, ok = f"the modes kept changing after {MODE_ROUNDS} solutions", False
    dx = ev.evaluate(x, w)
    yv = ev.output_values()
    r = np.concatenate([dx[drows], yv[trows] - tval])
    res = float(np.max(np.abs(r))) if r.size else 0.0
    success = ok and res <= tol
    if not success and ok:
        message = f"{message} (residual {res:.3g} > {tol:g}: no equilibrium there, or " \
                  "another start is needed)"
    point = Point(ev.t, x.copy(), ev.run.z.copy(), ev.run.sig[:model.n_sig].copy())
    return TrimResult(x.copy(), w.copy(), yv, dx, res, success, message, nfev[0],
                      state_names(model), [n for p in ev.inputs for n in p.names],
                      [n for p in ev.outputs for n in p.names], point)


def trim(model, *, inputs: Iterable[str] = (), outputs: Iterable[str] = (),
         u: Mapping[str, Any] | Sequence[float] | None = None,
         y: Mapping[str, Any] | None = None,
         x0: Mapping[str, Any] | Sequence[float] | None = None,
         fixed_states: Mapping[str, Any] | Sequence[str] | None = None,
         free_inputs: Iterable[str] = (), free_derivatives: Iterable[str] = (),
         at: float | None = None, point: Point | None = None, engine: str = "auto",
         tol: float = 1e-9) -> TrimResult:
    """An equilibrium of ``model`` (a Model, Diagram or file) for the inputs ``inputs``
    (``BLOCK.PORT``, as :func:`engine.analysis.linearize.linear_model`'s) at the values ``u``
    (default: the operating point's), with the outputs ``outputs`` (targets ``y``), from the
    start guess ``x0`` (default: the state at ``at`` of a run, or the initial state)."""
    model = _as_model(model)
    if point is None:
        point = point_at(model, float(at), engine) if at is not None else initial_point(model)
    ev = Evaluator(model, list(inputs), list(outputs))
    ev.set_point(point)
    w = ev.input_values(point)
    for i, v in _values(ev.inputs, u, "u", model).items():
        sl = ev.slots[i]
        w[sl.start - model.n_sig:sl.stop - model.n_sig] = v
    x = point.x.astype(float).copy()
    if x0 is not None:
        x = states_from(model, x0, x)
    return trim_evaluator(ev, x, w, fixed_states=fixed_states, free_inputs=free_inputs, y=y,
                          free_derivatives=free_derivatives, tol=tol)

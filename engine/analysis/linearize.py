"""The linear model of a diagram's continuous part around an operating point (Xcos's lincos,
Simulink's ``linearize``): docs/linearize.md.

    lm = linear_model(model, inputs=["motor.U"], outputs=["motor.qd", "motor.q"], at=10.0)
    lm.A, lm.B, lm.C, lm.D, lm.states          # numpy, names "block.i"
    sys = linearize(model, inputs=[...], outputs=[...], at=10.0)   # a control.StateSpace

**Inputs** are where a perturbation ``w`` enters, named ``BLOCK.PORT``:

- an *output* port (a signal): ``w`` is added to the signal, every reader sees it, loops
  stay closed (Simulink's "input perturbation");
- an *input* port: the port is cut open and reads ``u0 + w`` instead of its driver, whose
  other readers are untouched (Simulink's "open-loop input"; a superblock's input port in
  Xcos's lincos, which replaces the signal).

**Outputs**: an output port is its signal; an input port is the value its driver gives it (at
a cut port, the loop's return: input and output at one port give the loop transfer function).

**How**: block by block, as Simulink does. Each continuous (or constant) block that the
states or the inputs reach is linearized on its own, ``(A_b, B_b, C_b, D_b)`` in its stacked
ports, from its declared ``jacobians`` (engine/block/api.py) or numerically
(engine/analysis/numdiff.py) by evaluating the block through the engine's own Python pass
(engine/run/schedule.py: ``Schedule._pass`` and ``Schedule._derivatives``, the functions the
run calls); then the diagram's matrices follow from its links in the compiled order (no
algebraic loops: each signal's sensitivity is known before a reader needs it). Modes of
zero-crossing blocks are frozen at the operating point's (a saturation on its limit is the
saturated piece). Sampled (discrete) blocks and time delays on a path from the perturbations
to the derivatives or the outputs are refused, naming the block.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from blocksim.engine.analysis.evaluate import (Evaluator, Point, _as_model, _values,
                                               initial_point, point_at, state_names,
                                               states_from)
from blocksim.engine.analysis.trim import trim_evaluator
from blocksim.engine.errors import SimulationError


@dataclass
class LinearModel:
    """dx = A dx + B du, dy = C dx + D du around ``point``; ``x0``, ``u0``, ``y0`` its values.
    ``error``: the largest estimated error of each matrix's numerical entries (0 where every
    block declared its Jacobians); ``jacobians``: per linearized block, ``declared`` or
    ``numerical``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    point: Point
    u0: np.ndarray
    y0: np.ndarray
    dx0: np.ndarray
    error: dict[str, float] = field(default_factory=dict)
    jacobians: dict[str, str] = field(default_factory=dict)

    @property
    def x0(self) -> np.ndarray:
        return self.point.x

    def state_space(self, name: str | None = None):
        """A ``control.StateSpace`` with the state, input and output names, each ``.``
        written ``/`` (python-control keeps the dot for a subsystem's signal in its
        ``interconnect``): ``motor/U``, ``motor/0``, as Simulink names blocks by path."""
        control = _control()
        def n(names):
            return [s.replace(".", "/") for s in names]
        return control.StateSpace(self.A, self.B, self.C, self.D, states=n(self.states),
                                  inputs=n(self.inputs), outputs=n(self.outputs), name=name)

    def as_dict(self) -> dict[str, Any]:
        """The matrices, names, operating point and errors, as JSON-ready values."""
        def m(a):
            return [[float(v) for v in row] for row in np.atleast_2d(a)] if a.size else []
        return {"A": m(self.A), "B": m(self.B), "C": m(self.C), "D": m(self.D),
                "states": self.states, "inputs": self.inputs, "outputs": self.outputs,
                "t": self.point.t, "x0": self.x0.tolist(), "u0": self.u0.tolist(),
                "y0": self.y0.tolist(), "dx0": self.dx0.tolist(),
                "error": self.error, "jacobians": self.jacobians}


def _control():
    try:
        import control
    except ImportError:
        raise ImportError("blocksim's linear models as control.StateSpace need python-control: "
                          "pip install 'blocksim[control]'") from None
    return control


def linear_model(model, *, inputs: Iterable[str], outputs: Iterable[str],
                 at: float | None = None, point: Point | None = None,
                 x: Mapping[str, Any] | Sequence[float] | None = None,
                 u: Mapping[str, Any] | Sequence[float] | None = None,
                 steady: bool | Mapping[str, Any] = False,
                 engine: str = "auto") -> LinearModel:
    """The linear model of ``model``'s continuous part from ``inputs`` to ``outputs``
    (``BLOCK.PORT`` texts, see the module docstring) around an operating point: ``point``,
    else the state at time ``at`` of a run (``engine``), else the start; with ``steady`` an
    equilibrium found from there (:func:`engine.analysis.trim.trim`, ``steady`` may be the
    mapping of its options). ``x``: the states (a vector, or values by state name ``block.i``
    or ``block``; default the point's); ``u``: the inputs' values (default: what the point
    gives them).
    ``model``: a Model, a Diagram or a file."""
    model = _as_model(model)
    inputs, outputs = list(inputs), list(outputs)
    x_given, given_point = x, point
    if point is None:
        point = point_at(model, float(at), engine) if at is not None else initial_point(model)
    ev = Evaluator(model, inputs, outputs)
    ev.set_point(point)
    w = ev.input_values(point)
    for i, v in _values(ev.inputs, u, "u", model).items():
        sl = ev.slots[i]
        w[sl.start - model.n_sig:sl.stop - model.n_sig] = v
    x = point.x.astype(float).copy()
    if x_given is not None:
        x = states_from(model, x_given, x)
        point = Point(point.t, x.copy(), point.z, point.signals)
    if steady:
        opts = dict(steady) if isinstance(steady, Mapping) else {}
        tr = trim_evaluator(ev, x, w, **opts)
        if not tr.success:
            raise SimulationError(f"no steady state found: {tr.message}", point.t)
        x, w = tr.x, tr.w
        point = Point(point.t, x.copy(), ev.run.z.copy(), ev.run.sig[:model.n_sig].copy())
    elif ev.run.zc_blocks and at is None and given_point is None:
        ev.select_modes(x, w)
    A, B, C, D = ev.linearize(x, w)
    dx0 = ev.evaluate(x, w)
    return LinearModel(A, B, C, D, state_names(model),
                       [n for p in ev.inputs for n in p.names],
                       [n for p in ev.outputs for n in p.names], point, w.copy(),
                       ev.output_values(), dx0, dict(ev.numeric_error), dict(ev.jac_kind))


def linearize(model, *, inputs: Iterable[str], outputs: Iterable[str], **options):
    """:func:`linear_model` as a ``control.StateSpace`` (python-control), with the state
    names ``block.i`` and the inputs' and outputs' names."""
    lm = linear_model(model, inputs=inputs, outputs=outputs, **options)
    return lm.state_space()

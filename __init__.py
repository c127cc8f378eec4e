"""blocksim's Python API (for notebooks and scripts).

    import blocksim
    d = blocksim.load("diagrams/skeleton.yaml")          # read and check the file
    r = blocksim.run(d, set={"f": 2}, final_time=2.0)    # compile, run
    r["y"], r.t, r.stats

``load`` returns an immutable :class:`engine.diagram.Diagram`; ``compile`` turns it into a
:class:`engine.compile.Model` that can be run many times (``simulate``), in parallel too.
"""
from __future__ import annotations

from typing import Any, Mapping

from blocksim.engine.compile.model import Model, compile_diagram
from blocksim.engine.diagram.reader import Diagram, load, loads
from blocksim.engine.errors import BlocksimError, DiagramError, SimulationError
from blocksim.engine.run.result import Result
from blocksim.engine.simulate import simulate

__all__ = ["load", "loads", "compile", "run", "simulate", "Diagram", "Model", "Result",
           "BlocksimError", "DiagramError", "SimulationError"]


def compile(diagram: Diagram | str, set: Mapping[str, Any] | None = None,  # noqa: A001
            solver: Mapping[str, Any] | None = None) -> Model:
    """Compile a diagram (or a file path) with context overrides and solver settings."""
    if not isinstance(diagram, Diagram):
        diagram = load(diagram)
    if set or solver:
        diagram = diagram.with_overrides(set, solver)
    return compile_diagram(diagram)


def run(diagram: Diagram | Model | str, set: Mapping[str, Any] | None = None,  # noqa: A001
        final_time: float | None = None, solver: Mapping[str, Any] | None = None,
        check: bool = True, engine: str = "auto") -> Result:
    """Compile (unless given a model) and run once. With ``check`` a failed run raises
    :class:`SimulationError` (its partial results are on ``exc.result``). ``engine``:
    ``auto`` (compiled for long runs or when cached), ``compiled`` or ``interpreted``."""
    import warnings
    model = diagram if isinstance(diagram, Model) else compile(diagram, set, solver)
    res = simulate(model, final_time=final_time, engine=engine,
                   notice=lambda msg: warnings.warn(msg, stacklevel=3))
    if check and res.error is not None:
        res.error.result = res
        raise res.error
    return res

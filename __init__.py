"""blocksim's Python API (for notebooks and scripts).

    import blocksim
    d = blocksim.load("diagrams/skeleton.yaml")          # read and check the file
    r = blocksim.run(d, set={"f": 2}, final_time=2.0)    # compile, run
    r["y"], r.t, r.stats

``load`` returns an immutable :class:`Diagram`; ``compile`` turns it into a :class:`Model`,
which runs many times, with other values of its context each time, without compiling again::

    m = blocksim.compile("diagrams/skeleton.yaml")
    runs = [m.run(set={"f": f}, final_time=2.0) for f in (1, 2, 5)]

Every parameter after the first is keyword-only; an argument either takes effect or is refused
with a message.
"""
from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any, Callable, Mapping

if TYPE_CHECKING:
    from blocksim.engine.compile.model import Model
    from blocksim.engine.diagram.reader import Diagram
    from blocksim.engine.run.result import Result

__all__ = ["load", "loads", "compile", "run", "simulate", "linearize", "trim", "Diagram",
           "Model", "Result", "BlocksimError", "DiagramError", "SimulationError"]

#: the API's names and the modules that define them, imported when a name is first used
#: (PEP 562): ``import blocksim.cli``, the ``blocksim`` command, imports nothing heavy
#: (numpy, the compile step) before its own handling of Ctrl-C and of errors is in place
_LAZY = {"Model": "blocksim.engine.compile.model",
         "compile_diagram": "blocksim.engine.compile.model",
         "Diagram": "blocksim.engine.diagram.reader",
         "BlocksimError": "blocksim.engine.errors",
         "DiagramError": "blocksim.engine.errors",
         "SimulationError": "blocksim.engine.errors",
         "Result": "blocksim.engine.run.result",
         "simulate": "blocksim.engine.simulate",
         "linearize": "blocksim.engine.analysis.linearize",    # docs/linearize.md
         "trim": "blocksim.engine.analysis.trim"}


def __getattr__(name: str):
    where = _LAZY.get(name)
    if where is None:
        raise AttributeError(f"module 'blocksim' has no attribute {name!r}")
    import importlib
    value = getattr(importlib.import_module(where), name)
    globals()[name] = value
    return value


def __dir__():
    # the API, not the names this module imports for its own use (os, math, typing's)
    return sorted(__all__)


def load(path: str | os.PathLike) -> Diagram:
    """Read and check a diagram file: YAML, or an Xcos file (``.xcos``, ``.zcos``) imported
    as ``blocksim import`` would. Raises :class:`DiagramError` listing every problem (file,
    line, block, port)."""
    if os.fspath(path).lower().endswith((".xcos", ".zcos")):
        from blocksim.engine.xcos import load_xcos
        return load_xcos(path)
    from blocksim.engine.diagram.reader import load as _load
    return _load(path)


def loads(text: str, *, path: str | None = "<string>") -> Diagram:
    """Read a diagram from YAML text; ``path`` names it in messages (and is the folder its
    plugins and subsystems are looked for in)."""
    from blocksim.engine.diagram.reader import loads as _loads
    return _loads(text, path)


def compile(diagram: Diagram | Model | str | os.PathLike, *,  # noqa: A001
            set: Mapping[str, Any] | None = None,  # noqa: A002
            solver: Mapping[str, Any] | None = None) -> Model:
    """Compile a diagram (or a file path) with other values of context entries (``set``) and
    solver settings (``solver``); the :class:`Model` runs many times (``model.run``). Given
    a Model, the model with those values (``Model.run``'s ``set``: rebound when only numbers
    change)."""
    from blocksim.engine.compile.model import Model, compile_diagram
    from blocksim.engine.compile.rebind import with_values
    set_, solver = _overrides(set, solver)
    if isinstance(diagram, Model):
        return with_values(diagram, set_, solver)
    d = _diagram(diagram)
    if set_ or solver:
        d = d.with_overrides(set_, solver, given_by="set=")
    return compile_diagram(d)


def run(diagram: Diagram | Model | str | os.PathLike, *,
        set: Mapping[str, Any] | None = None,  # noqa: A002
        final_time: float | None = None, solver: Mapping[str, Any] | None = None,
        engine: str = "auto", check: bool = True,
        progress: Callable[[float, float], None] | None = None,
        record_dir: str | os.PathLike | None = None) -> Result:
    """Run a diagram, a file or a compiled :class:`Model` once and return its
    :class:`Result` (``r["y"]``, ``r.t``, ``r.stats``, ``r.context``: the values used).

    ``set``: values of context entries for this run (on a Model: applied without compiling
    again when only numbers change, as :meth:`Model.run`). ``final_time``: simulate until
    then (over ``solver``'s and the file's). ``solver``: solver settings (``method``,
    ``rtol``, ``atol``, ``max_step``, ...). ``engine``: ``auto`` (the default everywhere:
    compiled or interpreted, whichever costs less, counting the compile once per process and
    the runs still to come; docs/solvers.md, "Engines"), ``compiled`` or ``interpreted``
    (the reference, where a block's code runs as Python). ``check``: a failed run raises
    :class:`SimulationError` (its partial results on ``exc.result``); otherwise
    ``r.status`` and ``r.error`` say. ``progress``: called with ``(t, final_time)``.
    ``record_dir``: a recording too large for the memory this process can get is streamed
    to disk there (default: a temporary folder, removed once its files are mapped), and the
    result's arrays are read-only memory maps of its files, read as they are used
    (docs/reliability.md, "Memory")."""
    import warnings

    from blocksim.engine.compile.model import Model
    from blocksim.engine.simulate import simulate
    if final_time is not None and (isinstance(final_time, bool)
                                   or not isinstance(final_time, (int, float))):
        raise TypeError(f"final_time must be a number, got {final_time!r}")
    if final_time is not None and not math.isfinite(final_time):
        raise ValueError(f"final_time must be finite, got {final_time!r}")
    if not isinstance(check, bool):
        raise TypeError(f"check must be True or False, got {check!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a function of (t, final_time), got {progress!r}")
    model = compile(diagram, set=set, solver=solver)
    res = simulate(model, final_time=None if final_time is None else float(final_time),
                   engine=engine, progress=progress,
                   notice=lambda msg: warnings.warn(msg, stacklevel=3),
                   record_dir=record_dir)
    _library_for_next_time(res)
    if check and res.error is not None:
        res.error.result = res
        raise res.error
    return res


def _library_for_next_time(res) -> None:
    """A run whose machine code numba loaded (or that ran on the general loop where a
    specialised one can be built) starts its structure's ahead-of-time library's build in
    the background, as ``blocksim run`` and the sweeps do (engine/native/aot.py; a no-op
    when it is built, being built, or ``BLOCKSIM_AOT_BACKGROUND=0``): the next process
    loads it without importing numba (0.6 s of its first run)."""
    solver = res.solver
    spec = solver.get("loop_specialisation")
    if solver.get("engine") == "compiled" and (solver.get("machine_code") == "numba" or (
            spec and solver.get("loop") == "general")):
        from blocksim.engine.native import aot
        aot.build_in_background(solver["structure"], spec)


def _diagram(diagram) -> Diagram:
    from blocksim.engine.diagram.reader import Diagram
    if isinstance(diagram, Diagram):
        return diagram
    if isinstance(diagram, (str, os.PathLike)):
        return load(diagram)
    raise TypeError(f"expected a Diagram, a Model or a file path, got "
                    f"{type(diagram).__name__}")


def _overrides(set_, solver) -> tuple[dict, dict]:
    """``set`` and ``solver`` checked: mappings with text keys, solver settings by name."""
    from blocksim.engine.diagram.reader import SOLVER_KEYS
    out = []
    for what, given in (("set", set_), ("solver", solver)):
        if given is None:
            out.append({})
            continue
        if not isinstance(given, Mapping):
            raise TypeError(f"{what} must be a mapping of name: value (a dict), got "
                            f"{type(given).__name__}")
        bad = [k for k in given if not isinstance(k, str)]
        if bad:
            raise TypeError(f"{what}: the names must be text, got {bad[0]!r}")
        out.append(dict(given))
    unknown = [k for k in out[1] if k not in SOLVER_KEYS]
    if unknown:
        import difflib
        close = difflib.get_close_matches(unknown[0], SOLVER_KEYS, n=2, cutoff=0.6)
        hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
        raise ValueError(f"solver: unknown setting {unknown[0]!r}{hint}; settings are: "
                         f"{', '.join(SOLVER_KEYS)}")
    return out[0], out[1]

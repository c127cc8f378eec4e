"""Run a compiled model on the engine asked for: the one entry point above both engines
(``engine.run.interpreted``, the reference, and ``engine.compiled``, one numba kernel)."""
from __future__ import annotations

import math
from typing import Callable

from blocksim.engine.compile.model import Model
from blocksim.engine.compiled.codegen import (Plan, Unsupported, generate, is_cached,
                                              simulate_compiled)
from blocksim.engine.errors import SimulationError
from blocksim.engine.run.interpreted import Run
from blocksim.engine.run.result import Result


def simulate(model: Model, final_time: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             engine: str = "interpreted", notice: Callable[[str], None] | None = None
             ) -> Result:
    """Run a compiled model once. The model is not changed; run it again for another run.

    ``engine``: ``interpreted`` (the reference), ``compiled`` (one numba kernel,
    :mod:`engine.compiled.codegen`; falls back to the interpreted engine with a notice when
    the diagram cannot compile) or ``auto`` (compiled when the run is long enough to pay for
    compiling, or already cached).
    """
    return run_model(model, final_time, progress, engine, notice)


def run_interpreted(model: Model, final_time: float | None = None,
                    progress: Callable[[float, float], None] | None = None) -> Result:
    res = Run(model, final_time, progress).run()
    res.solver["engine"] = "interpreted"
    return res


ENGINES = ("auto", "compiled", "interpreted")
#: ``auto`` compiles when the run is long enough to pay for it (or the code is cached):
#: work = calls per pass x (clock ticks + 4 x solver steps); the interpreted engine costs
#: ~7 µs per unit on the paper's diagram, compiling a new structure ~10-15 s
AUTO_WORK = 2_000_000


def expected_work(plan: Plan) -> float:
    run = plan.run
    span = run.tf - run.t0
    ticks = sum(span / p for _, p, _ in run.sources if math.isfinite(p) and p > 0)
    steps = 0.0
    if plan.run.m.n_x:
        s = plan.run.m.solver
        if plan.method in ("RK4", "RK8"):
            h = s.get("step") or (run.max_step if math.isfinite(run.max_step) else 1e-3)
            steps = span / min(float(h), run.max_step)
        elif math.isfinite(run.max_step):
            steps = span / run.max_step
    return len(run.all_calls) * (ticks + 4 * steps)


def run_model(model: Model, final_time: float | None = None,
              progress: Callable[[float, float], None] | None = None, engine: str = "auto",
              notice: Callable[[str], None] | None = None) -> Result:
    """Run on the engine asked for. ``compiled`` falls back to the interpreted engine with a
    one-line notice when the diagram cannot be compiled; ``auto`` compiles when the run is
    long (:data:`AUTO_WORK`) or its code is cached, and says so when it would have compiled
    but cannot."""
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r} (one of {', '.join(ENGINES)})")
    if engine == "interpreted":
        return run_interpreted(model, final_time, progress)
    try:
        plan = generate(model, final_time)
    except Unsupported as exc:
        if notice is not None and (engine == "compiled" or _long(model, final_time)):
            notice(f"compiled engine not used: {exc}; running interpreted")
        return run_interpreted(model, final_time, progress)
    if engine == "auto" and not (is_cached(plan) or expected_work(plan) >= AUTO_WORK):
        return run_interpreted(model, final_time, progress)
    try:
        return simulate_compiled(model, final_time, progress, plan=plan)
    except Exception as exc:  # a block raised, or numba cannot compile its code (numba's
        # errors carry no block): the interpreted engine reruns the diagram from the same
        # functions and names the block, never a wrong answer
        if notice is not None:
            notice(f"the compiled run stopped ({_short(exc)}); running interpreted")
        return run_interpreted(model, final_time, progress)


def _short(exc: BaseException) -> str:
    """One line for a notice: the exception's first line, and for numba's compile errors the
    file and line of the code it could not compile (a block's own file)."""
    import re
    text = str(exc).strip()
    first = text.splitlines()[0] if text else ""
    if type(exc).__module__.startswith("numba"):
        places = re.findall(r'File "([^"]+)", line (\d+)', text)
        users = [f"{f}:{n}" for f, n in places if "blocksim generated" not in f
                 and "/engine/" not in f and "bsk_" not in f]
        first = re.sub(r"\x1b\[[0-9;]*m", "", first)
        if users:
            return f"{type(exc).__name__} in {users[-1]}: {first[:200]}"
        return f"{type(exc).__name__}: {first[:200]}"
    return f"{type(exc).__name__}: {first[:300]}"


def _long(model, final_time) -> bool:
    try:
        run = Run(model, final_time)
    except SimulationError:
        return False
    span = run.tf - run.t0
    ticks = sum(span / p for _, p, _ in run.sources if math.isfinite(p) and p > 0)
    return len(run.all_calls) * ticks >= AUTO_WORK

"""Run a compiled model: the one event loop (engine/run/loop.py) driven compiled by numba or
as plain Python (the interpreted engine), with the arrays of the run made and read here."""
from __future__ import annotations

import math
import os
import sys
import time as _time
from pathlib import Path
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from blocksim.engine.compile.model import (CHATTER_WINDOW, SOLVER_ALGORITHMS, Model,
                                          interpreted_only)
from blocksim.engine.compile.rebind import initial_signals
from blocksim.engine.native import codegen
from blocksim.engine.native import interrupts as _interrupts
from blocksim.engine.native.interrupts import guard
from blocksim.engine.native.codegen import (Plan, Unsupported, generate, is_cached,
                                              load_module, load_python, python_path)
from blocksim.engine.errors import (DiagramError, Problem, SimulationError, StiffnessWarning,
                                    Where)
from blocksim.engine.run import abi, pymode
from blocksim.engine.run import memory as _memory
from blocksim.engine.run import recording as _recording
from blocksim.engine.run.result import Result, Stats
from blocksim.engine.run.schedule import Schedule


#: the most memory the recording buffers may take, found before the run (a clock of period
#: 1e-8 over 10 s recorded at every tick would need 7.45 GiB per signal)
MAX_RECORDING_BYTES = 4 * 2**30


def simulate(model: Model, *, final_time: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             engine: str = "auto", notice: Callable[[str], None] | None = None,
             first_tier: bool = False, record_dir=None) -> Result:
    """Run a compiled model once. The model is not changed; run it again for another run.

    ``engine``: ``auto`` (the default, as everywhere: compiled or interpreted by their
    measured costs, counting the compile once per process and the runs still to come,
    :func:`auto_watch`; interpreted, with a notice, when the diagram cannot compile),
    ``interpreted`` (the reference) or ``compiled`` (one numba kernel,
    :mod:`engine.native.codegen`; a DiagramError when the diagram cannot compile).
    ``progress(t, final_time)`` is called as the run goes, ``notice(text)`` with what the
    user should know (a fallback). ``first_tier``: see :func:`simulate_compiled`.
    ``record_dir``: where a recording that does not fit in memory is streamed
    (:class:`_Recording`; default: a temporary folder, removed once its arrays are mapped).
    """
    return run_model(model, final_time=final_time, progress=progress, engine=engine,
                     notice=notice, first_tier=first_tier, record_dir=record_dir)


def run_interpreted(model: Model, *, final_time: float | None = None,
                    progress: Callable[[float, float], None] | None = None,
                    notice: Callable[[str], None] | None = None, record_dir=None) -> Result:
    """The plain-Python run (the interpreted engine, the reference): the one loop of
    engine/run/loop.py and the diagram's glue run as Python, so that a block's own code runs
    as written, its tracebacks point into it and pdb works there; scipy's solvers are
    reached through the loop's external-solver seam."""
    return simulate_compiled(model, final_time=final_time, progress=progress, python=True,
                             notice=notice, record_dir=record_dir)


ENGINES = ("auto", "compiled", "interpreted")
#: a run whose :func:`expected_work` from its clocks alone is this much (about 7 s
#: interpreted) is worth a notice when it cannot run compiled
AUTO_WORK = 2_000_000


#: a first run on the table glue (engine/native/table.py) compiles nothing of its
#: structure but runs its kernel about 3x slower than the full glue, the text glue's first
#: tier compiles its glue (2-4 s) and runs at about 1.6x: the table is quicker up to about
#: five times the paper's run (4e7 units of :func:`expected_work`, 0.45 s more kernel)
TABLE_WORK = 2e8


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


#: the auto engine's costs (docs/solvers.md, "Engines"; ``python benchmarks/api_loop.py``
#: prints what they add up to), in seconds, each paid once per process or per structure:
#: importing numba (both engines: the interpreted loop imports it too); numba loading its
#: registries and the compiled loop from its cache; a structure's machine code from numba's
#: cache or its ahead-of-time library (which needs no numba); compiling a new structure's glue
#: (a base and a part per call of a block; ``blocksim run``'s first tier, which compiles next
#: to nothing of the structure, in their place); and the interpreted loop made from its text
NUMBA_IMPORT_S = 0.2
NUMBA_LOAD_S = 0.4
LOAD_S = 0.05
AOT_LOAD_S = 0.02
COMPILE_S = 2.5
COMPILE_CALL_S = 0.3
FIRST_TIER_S = 1.5
PY_LOOP_S = 0.05
#: the interpreted engine's least cost per unit of :func:`expected_work` (the paper's
#: diagram under RK4: 3.5 us; one with an adaptive solver costs up to 100 times more, which
#: only the run's measured progress shows) and the compiled kernel's speed-up (100-1,000x)
INTERPRETED_UNIT_S = 3e-6
SPEEDUP = 100.0


class _Seen:
    """What this process has measured of a structure (by its glue's key): its runs, and the
    interpreted loop's seconds per simulated second on its last interpreted run."""

    __slots__ = ("runs", "rate")

    def __init__(self):
        self.runs, self.rate = 0, None


_SEEN: dict[str, _Seen] = {}


def compile_cost(plan: Plan, *, first_tier: bool = False) -> float:
    """The seconds this process needs before ``plan``'s structure runs compiled: nothing
    once its machine code is loaded here; loading its ahead-of-time library, or numba's
    cached code (and numba, once per process); else compiling it."""
    from blocksim.engine.native import aot
    if plan.key in codegen._LOADED:
        return 0.0
    if aot.enabled():
        spec = aot.specialisation(plan.C[0])
        paths = [aot.library_path(plan.key, s) for s in dict.fromkeys((spec, None))]
        if any(p in aot._LOADED for p in paths):
            return 0.0
        if any(p.exists() for p in paths):
            return AOT_LOAD_S
    numba = ((0.0 if "numba" in sys.modules else NUMBA_IMPORT_S)
             + (0.0 if "blocksim.engine.run.loop" in sys.modules else NUMBA_LOAD_S))
    if is_cached(plan):
        return numba + LOAD_S
    if first_tier and aot.background_builds():
        return numba + FIRST_TIER_S
    return numba + COMPILE_S + COMPILE_CALL_S * len(plan.run.all_calls)


def interpreted_cost(plan: Plan) -> float:
    """The seconds this process needs before ``plan``'s structure runs interpreted: numba's
    import and the interpreted loop, each once per process (a scipy method, which only the
    interpreted engine has, never comes here: :func:`run_model` runs it interpreted)."""
    s = 0.0 if "numba" in sys.modules else NUMBA_IMPORT_S
    if "blocksim.engine.run._loop_python" not in sys.modules:
        s += PY_LOOP_S
    return s


def auto_watch(plan: Plan, *, runs: int | None = None, first_tier: bool = False):
    """The ``auto`` engine's choice for a run of ``plan``: None to run compiled, else the
    watch of an interpreted run (for :func:`simulate_compiled`), which stops it as soon as
    its measured pace says that compiling costs less.

    The rule: compiled when ``K + n T / SPEEDUP < S + n T``: K and S the seconds before the
    structure runs compiled or interpreted in this process (:func:`compile_cost`: nothing once
    loaded; :func:`interpreted_cost`), T the interpreted loop's seconds for the run, n the
    runs still to come (``runs``; by default one more than this process has made of the
    structure, so that a loop compiles once it has spent on interpreted runs what compiling
    costs). T is the structure's last interpreted run here, scaled to this run's span, else
    the least :func:`expected_work` can cost; the interpreted loop is timed at each of its
    pauses and stops once its projected seconds pass the rule's bound, and the run is done
    compiled."""
    seen = _SEEN.get(plan.key)
    n = runs if runs is not None else 1 + (seen.runs if seen is not None else 0)
    k = compile_cost(plan, first_tier=first_tier)
    setup = interpreted_cost(plan)
    span = plan.run.tf - plan.run.t0
    known = seen is not None and seen.rate is not None
    t = seen.rate * span if known else expected_work(plan) * INTERPRETED_UNIT_S
    gain = n * (1.0 - 1.0 / SPEEDUP)
    if gain * t + setup > k:
        return None
    bound = (k - setup) / gain    # (the loop's seconds past which compiling is cheaper)
    t0 = plan.run.t0

    def watch(t_now: float, elapsed: float, looping: float) -> bool:
        # (the loop's pace since it began, projected over the run, once it has run 0.1 s or
        # a tenth of the run; the seconds before the loop began are spent either way)
        done = (t_now - t0) / span if span > 0 else 1.0
        if looping > bound:
            return True
        if done <= 0 or (looping < 0.1 and done < 0.1):
            return False
        return looping / done > bound
    return watch


def _count(plan_key: str, python: bool, looping: float, span: float) -> None:
    """A run of the structure ``plan_key`` done (``python``: on the interpreted engine, whose
    loop's seconds per simulated second it keeps)."""
    seen = _SEEN.get(plan_key)
    if seen is None:
        seen = _SEEN[plan_key] = _Seen()
    seen.runs += 1
    if python and span > 0:
        seen.rate = looping / span


def run_model(model: Model, *, final_time: float | None = None,
              progress: Callable[[float, float], None] | None = None, engine: str = "auto",
              notice: Callable[[str], None] | None = None,
              first_tier: bool = False, record_dir=None) -> Result:
    """Run on the engine asked for. ``compiled`` raises a :class:`DiagramError` when the
    diagram cannot be compiled (a user's code numba refuses: the block, file and line,
    engine/native/usercode.py); ``auto`` runs compiled or interpreted by their costs
    (:func:`auto_watch`), and says so when a long run would have compiled but cannot. A
    compiled run in which a block raises is redone interpreted (a notice), which names the
    block."""
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r} (one of {', '.join(ENGINES)})")
    if engine == "interpreted":
        return run_interpreted(model, final_time=final_time, progress=progress, notice=notice,
                               record_dir=record_dir)
    check_engine(model, engine)
    why = interpreted_only(model.solver["method"])
    if why is not None:     # (scipy's: the interpreted engine's alone, never another method)
        if notice is not None and _long(model, final_time):
            notice(why + "; running interpreted")
        return run_interpreted(model, final_time=final_time, progress=progress, notice=notice,
                               record_dir=record_dir)
    try:
        plan = _plan(model, final_time)
    except Unsupported as exc:
        if engine == "compiled":        # (asked for: never run otherwise without saying so)
            from blocksim.engine.errors import DiagramError, Problem, Where
            raise DiagramError(Problem(Where(model.diagram.path), f"the compiled engine "
                                       f"cannot run this diagram: {exc}; --engine "
                                       "interpreted runs it")) from None
        if notice is not None and _long(model, final_time):
            notice(f"compiled engine not used: {exc}; running interpreted")
        return run_interpreted(model, final_time=final_time, progress=progress, notice=notice,
                               record_dir=record_dir)
    if engine == "auto":
        watch = auto_watch(plan, first_tier=first_tier)
        if watch is not None:       # (cheaper interpreted, as far as is known: watched)
            r = simulate_compiled(model, final_time=final_time, progress=progress,
                                  python=True, watch=watch, notice=notice,
                                  record_dir=record_dir)
            if r is not None:
                return r
    with guard() as interrupts:     # (a Ctrl-C in numba's callbacks from C: never lost)
        try:
            return simulate_compiled(model, final_time=final_time, progress=progress,
                                     plan=plan, first_tier=first_tier, notice=notice,
                                     record_dir=record_dir)
        except SimulationError:    # (a run that cannot start: the same as Python)
            raise
        except Exception as exc:  # a block raised, or numba cannot compile its code (numba's
            # errors carry no block): the interpreted engine reruns the diagram from the
            # same functions and names the block, never a wrong answer; but an error that
            # follows a Ctrl-C numba dropped is the Ctrl-C's (engine/native/interrupts.py)
            interrupts.check()
            refused = _refusal(exc, model)   # (a user's code numba cannot compile: its
            if refused is not None:          # block, file and line; `compiled` stops there)
                if engine == "compiled":
                    raise refused from None
                if notice is not None:
                    notice(f"{refused.problems[0]}; running interpreted")
                return run_interpreted(model, final_time=final_time, progress=progress)
            if notice is not None:
                notice(f"the compiled run stopped ({_short(exc)}); running interpreted")
            return run_interpreted(model, final_time=final_time, progress=progress, notice=notice,
                                   record_dir=record_dir)


def check_engine(model: Model, engine: str) -> None:
    """Raise :class:`DiagramError` (the file and the line of ``solver.method``) when
    ``engine`` cannot run the model's solver method: a scipy method on the compiled engine,
    which would otherwise be another algorithm (docs/solvers.md, "Names")."""
    why = interpreted_only(model.solver["method"])
    if why is not None and engine == "compiled":
        line = model.diagram.solver_lines.get("method")
        raise DiagramError(Problem(Where(model.diagram.path, line), why))


#: the structures (glue keys) whose plans :func:`_plan` derives, each checked once against
#: a plan generated the full way: True when they were the same
_DERIVED: dict[str, bool] = {}


def _plan(model: Model, final_time: float | None) -> Plan:
    """The compiled run's plan of ``model``: generated, or, for a model that ``Model.run(set=
    ...)`` rebound from another (engine/compile/rebind.py, ``rebound_from``: the same
    structure), the other's plan with this model's schedule and parameters (its text is the
    structure's; writing it again costs 2-4 ms, a run of a short diagram's kernel). Checked
    once per structure against the plan generated the full way."""
    import dataclasses

    from blocksim.engine.compile.rebind import parameters, rebound_from
    base = rebound_from(model)
    if base is None:
        return generate(model, final_time)
    bp = generate(base, final_time)
    plan = dataclasses.replace(bp, run=Schedule(model, final_time), P=parameters(model))
    ok = _DERIVED.get(bp.key)
    if ok is None:
        full = generate(model, final_time)
        ok = _DERIVED[bp.key] = (full.key == plan.key and full.method == plan.method
                                 and np.array_equal(full.P, plan.P)
                                 and len(full.C) == len(plan.C)
                                 and all(np.array_equal(a, b) for a, b in zip(full.C, plan.C)))
    return plan if ok else generate(model, final_time)


def _refusal(exc: BaseException, model):
    from blocksim.engine.native.usercode import refusal
    return refusal(exc, model)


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
        run = Schedule(model, final_time)
    except SimulationError:
        return False
    span = run.tf - run.t0
    ticks = sum(span / p for _, p, _ in run.sources if math.isfinite(p) and p > 0)
    return len(run.all_calls) * ticks >= AUTO_WORK



#: the interpreted loop pauses after this many events (the compiled one after
#: codegen.CHUNK_EVENTS): 0.05-0.2 s of events, for the progress bar and the auto engine's
#: watch (:func:`auto_watch`); a pause resumes exactly where it stopped
PY_CHUNK_EVENTS = 1_000

#: the loop's work budget per call, as adapted by the last run of each structure (plan key)
_BUDGETS: dict[tuple[str, bool], int] = {}


def _machine_code(model, final_time, plan, first_tier):
    """The compiled run's code: ``(plan, lib, loop, mod, glue, tier, spec)``
    (simulate_compiled)."""
    lib = loop = mod = glue = None
    tier = None
    from blocksim.engine.native import aot
    spec = aot.specialisation(plan.C[0])
    lib = aot.load(plan.key, spec)  # (a library built ahead of time: no numba)
    if lib is None:
        if first_tier and not is_cached(plan) and aot.background_builds():
            codegen.write_source(plan)          # (what the background build compiles)
            full = plan
            if (expected_work(full) <= TABLE_WORK
                    and os.environ.get("BLOCKSIM_TABLE_TIER", "1") != "0"):
                from blocksim.engine.native import table
                try:                # (the table glue: no compile but new call kinds')
                    tp = table.generate(model, final_time)
                except Unsupported:
                    tp = None
                if tp is not None:  # (its library and adapters, else through numba)
                    addrs = table.aot_addresses(tp)
                    lib = aot.load(aot.TABLE) if addrs is not None else None
                    plan = table.load(tp, addrs if lib is not None else None)
                    if lib is None:
                        from blocksim.engine.native.table_glue import FUNCTIONS as glue
                    else:
                        glue = (None,) * 8
            if glue is None:        # (the text glue without inlining)
                plan = generate(model, final_time, inline=False)
            tier = ("text" if glue is None else "table", full.key)
        if glue is None:
            mod = load_module(plan)
        if lib is None:
            from blocksim.engine.run import loop as loop
    return plan, lib, loop, mod, glue, tier, spec


def simulate_compiled(model: Model, *, final_time: float | None = None,
                      progress: Callable[[float, float], None] | None = None,
                      plan: Plan | None = None, python: bool = False,
                      first_tier: bool = False,
                      watch: Callable[[float, float], bool] | None = None,
                      notice: Callable[[str], None] | None = None,
                      record_dir=None) -> Result | None:
    """Run ``model`` in the one event loop (engine/run/loop.py): compiled by numba (raises
    :class:`Unsupported` before running if it cannot), or, with ``python``, the same loop and
    the same glue as plain Python (the interpreted engine: every solver method).

    ``first_tier`` (``blocksim run``): a structure whose glue is not compiled yet, when its
    library can be built in the background (engine/native/aot.py, ``background_builds``),
    runs on the table glue (engine/native/table.py: nothing of the structure compiled,
    its kernel about 3x slower), through its ahead-of-time library when the adapters of its
    kinds of call are built, else through numba; a run longer than :data:`TABLE_WORK`, or
    one the table does not take, on the text glue without inlining (compiled, its kernel
    about 1.6x slower). The full glue's text is written for the background build, whose
    library the structure's next run loads. The same calls, in the same order, on the same
    values: the same numbers.

    ``watch(t, seconds, looping)`` (the ``auto`` engine's, :func:`auto_watch`) is asked at
    each of the loop's pauses, with the simulated time reached, the seconds spent and those
    spent in the loop: True stops the run, which then returns None.

    ``notice``: where a warning goes (:class:`StiffnessWarning`); ``record_dir``: see
    :func:`simulate`."""
    wall0 = _time.perf_counter()
    if plan is None:
        plan = generate(model, final_time, python=python)
    key = plan.key                  # (the structure's: a first tier runs another plan)
    lib = loop = mod = glue = None
    tier = spec = None
    if python:
        mod = load_python(plan)
        loop = pymode.loop()
    else:
        with guard():           # (a Ctrl-C while machine code loads: never lost)
            plan, lib, loop, mod, glue, tier, spec = _machine_code(model, final_time, plan,
                                                                   first_tier)
    r = prepare_run(model, plan, python, record_dir=record_dir)
    m, t0, tf, recording, state = r.m, r.t0, r.tf, r.recording, r.state
    x, z, sig, P = r.x, r.z, r.sig, r.P
    # (what the loop's returns replace: grown buffers, the adapted work budget)
    H, rec_t, rec_v, settings, budget = r.H, r.rec_t, r.rec_v, r.settings, r.budget
    holder = [H]          # the history arrays the external solver's f reads (they may grow)
    ext = (_external(plan, m, z, sig, P, holder, state, r.h_fixed) if python
           else None if lib is not None else loop.none_ext)
    if lib is not None:
        glue = (None,) * 8
    elif glue is None:
        glue = (mod._pass_init, mod._pass_cont, mod._pass_cont_fresh, mod._rhs, mod._surf,
                mod._select_crossed, mod._event_calls, mod._event_updates)
    status, error = "ok", None
    last_progress = _time.monotonic()
    if progress is not None:
        progress(t0, tf)
    if python:
        mod._bind(z, sig, P)                # (engine/native/codegen.py: _bound)
    quiet = np.errstate(all="ignore")   # (nan and inf are checked for, as in numba)
    quiet.__enter__()
    interrupts = _interrupts.current()
    loop0 = _time.perf_counter()
    solver_watch = _Watch(m, plan.method, notice, wall0, ext)
    try:
        while True:
            c0 = _time.perf_counter()
            (lib.run if lib is not None else loop.run_kernel)(
                *glue, ext, r.structure, r.arrays, H, abi.Recording(rec_t, rec_v, r.rec_idx),
                r.clocks, r.breaks, r.work, settings, r.S_loop, r.IW, r.IS_loop)
            interrupts.check()    # (a Ctrl-C numba dropped while it loaded or bound the code)
            code = int(state.status)
            if state.overflow:     # (never seen; run_model reruns it interpreted)
                raise RuntimeError("internal: a " + ("recording" if state.overflow == 1
                                                     else "history") + " buffer overflowed")
            if code in (abi.GROW, abi.PAUSED):
                solver_watch(state)  # (a stiff problem on an explicit method; limits)
            if code == abi.GROW:  # a history line or the recording is full: double it
                state.status = abi.OK
                if recording.short(rec_t, state):     # (or stream it: _Recording)
                    rec_t, rec_v = recording.room(rec_t, rec_v, state)
                H, rec_t, rec_v = _grow(H, rec_t, rec_v, int(state.n_rec), r.L)
                holder[0] = H
                continue
            if code == abi.PAUSED:  # report progress, then go on
                state.status = abi.OK
                spent = _time.perf_counter() - c0
                if spent < 0.02 and budget < 1 << 40:
                    budget *= 2
                elif spent > 0.1 and budget > 1000:
                    budget //= 2
                settings = settings._replace(max_work=budget)
                if progress is not None and _time.monotonic() - last_progress > 0.1:
                    progress(float(state.t), tf)
                    last_progress = _time.monotonic()
                if watch is not None and watch(float(state.t), _time.perf_counter() - wall0,
                                               _time.perf_counter() - loop0):
                    status = "stopped"
                    break
                continue
            if code == 0:
                solver_watch.warn(state)     # (a run too short to pause is warned too)
            if code != 0:
                r.run.H = H
                error = _failure(r.run, code, float(state.t_fail), x, z, sig, plan.method,
                                 r.dirs,
                                 getattr(ext, "failure", None),
                                 (settings.chatter_count, settings.chatter_window))
                status = "failed"
            break
    except KeyboardInterrupt:
        interrupts.handled()
        status = "interrupted"
        if state.n_rec:       # (as Python the state's time moves only at the loop's returns)
            state.t = max(float(state.t), float(rec_t[int(state.n_rec) - 1]))
        error = SimulationError("interrupted", float(state.t))
    except SimulationError as exc:        # (the external solver's f, blamed by the run;
        status, error = "failed", exc     # a limit; a recording that cannot go on)
        if exc.time is not None:
            state.t = exc.time
    except MemoryError:                   # (a buffer grown past what the process can get)
        status, error = "failed", SimulationError(
            "out of memory: a buffer of the run could not grow (this process can get "
            f"{_memory.available().describe()})", float(state.t))
    except Exception as exc:
        if not python:
            raise                          # (the caller reruns it as Python, naming the block)
        status, error = "failed", _block_failure(plan, exc)
        if error.time is not None:
            state.t = error.time           # (the state's time moves at the loop's returns)
    finally:
        quiet.__exit__(None, None, None)
        if python:
            mod._unbind(sig)
    if status == "stopped":
        _BUDGETS[plan.key, python] = budget
        recording.discard()
        return None
    # the results from the arrays the loop left: a signal that lands here (the loop's end)
    # makes the run "interrupted" with all it computed, and the results are made again
    # (every step below can be redone: a streamed chunk is written at its own offset)
    while True:
        try:
            _BUDGETS[plan.key, python] = budget
            _interrupts.test_signal("loop-end")
            if status == "interrupted" and error is None:
                error = SimulationError("interrupted", float(state.t))
            final = dict(zip(abi.STATE_DTYPE.names, r.S.tolist()[0]))  # (one read: ~3 us)
            st = Stats(**{k: int(final[k]) for k in abi.COUNTERS})
            n = int(final["n_rec"])
            try:
                t, out, stream = recording.finish(rec_t, rec_v, n)
            except SimulationError as exc:    # (the recording's last chunk not written)
                status, error = "failed", exc
                t, out, stream = recording.finish(rec_t, rec_v, n, write=False)
            st.recorded_samples = t.size
            st.wall_time = _time.perf_counter() - wall0
            if status == "ok":
                _count(key, python, _time.perf_counter() - loop0, tf - t0)
            if progress is not None and status == "ok":
                progress(tf, tf)
            last = {"x": x.copy(), "z": z.copy(), "signals": sig[:m.n_sig].copy()}
            return _result(t, out, stream, st, status, error, final, tf, m, r.max_step, python,
                           lib, tier, plan, spec, last)
        except KeyboardInterrupt:
            interrupts.handled()
            if status == "ok":
                status, error = "interrupted", None


def _result(t, out, stream, st, status, error, final, tf, m, max_step, python, lib, tier,
            plan, spec, last) -> Result:
    return Result(t=t, signals=out, stats=st, status=status, error=error, stream=stream,
                  t_end=float(final["t"]) if status != "ok" else tf, final=last,
                  solver={**dict(m.solver), "final_time": tf, "max_step_used": max_step,
                          "algorithm": SOLVER_ALGORITHMS.get(m.solver["method"], ""),
                          "engine": "interpreted" if python else "compiled",
                          **({} if python else {"machine_code": "numba" if lib is None
                                                else "ahead-of-time",
                                                "structure": tier[1] if tier else plan.key,
                                                "loop": "general" if lib is None or
                                                lib.spec is None else "specialised",
                                                **({"loop_specialisation": spec}
                                                   if spec else {})}),
                          **({"tier": "first (a table of calls)" if tier[0] == "table"
                              else "first (no block inlined)", "tier_structure": plan.key}
                             if tier else {})},
                  context=dict(m.context))


def prepare_run(model: Model, plan: Plan, python: bool = False,
                budget: int | None = None, record_dir=False) -> RunArrays:
    """The arrays and records of one run of ``model`` in the loop (engine/run/loop.py),
    made as the loop expects them: states, signals, histories, clocks, breakpoint queues,
    recording buffers, the solver's work arrays, the settings and the state record.
    simulate_compiled runs one; engine/run/batch.py runs many rows of one structure on
    copies of them. The records are engine/run/abi.py's (numba-free).

    ``record_dir``: where a recording too large for memory streams (:class:`_Recording`;
    None: a temporary folder; False, the default: nowhere, such a recording is refused).
    A run whose arrays this process cannot get is refused with the figures."""
    try:
        return _prepare_run(model, plan, python, budget, record_dir)
    except MemoryError:
        raise SimulationError("not enough memory for the run's arrays (this process can "
                              f"get {_memory.available().describe()})", plan.run.t0) from None


@dataclass
class RunArrays:
    """The arrays and records of one run in the loop, as :func:`prepare_run` makes them
    (the loop's arguments are engine/run/abi.py's records of them)."""
    run: Any                 # the plan's schedule (engine/run/schedule.py)
    m: Model
    t0: float
    tf: float
    x: np.ndarray            # continuous states
    z: np.ndarray            # discrete states
    sig: np.ndarray          # signals
    P: np.ndarray            # parameters
    H: tuple                 # the delay lines' histories (t0, t1, values, meta, fmeta)
    L: int                   # how many delay lines
    rec: Any                 # the schedule's recording plan
    recording: Any           # where the samples go (:class:`_Recording`)
    rec_t: np.ndarray        # the recording's buffers: times, values (a row per entry)
    rec_v: np.ndarray
    rec_idx: np.ndarray
    S: np.ndarray            # the loop's state record (abi.STATE_DTYPE), carried across its
    state: Any               # returns; ``state`` the same memory read by name
    S_loop: Any              # what the loop is given (a record view as Python)
    IS: np.ndarray           # the implicit kernels' scalars (abi.IMPLICIT_STATE_DTYPE)
    IS_loop: Any
    IW: Any                  # the implicit kernels' work arrays
    work: Any                # the solver's work arrays (abi.Work), kept across pauses
    structure: Any           # abi.Structure
    arrays: Any              # abi.Arrays
    clocks: Any              # abi.Clocks
    breaks: Any              # abi.Breaks
    dirs: np.ndarray         # the zero-crossing surfaces' directions
    settings: Any            # abi.Settings
    budget: int              # the work between the loop's pauses
    max_step: float
    h_fixed: float           # a fixed-step method's step


def _prepare_run(model, plan, python, budget, record_dir) -> RunArrays:
    run, m, s = plan.run, model, model.solver
    t0, tf = run.t0, run.tf
    x = m.x0.astype(float).copy()
    z = m.z0.astype(float).copy()
    sig = initial_signals(m)
    H, L, width = _histories(run, m)
    dl_last = np.zeros((max(L, 1), width // 4))
    ck, cnext, per, off = _clock_arrays(run)
    breaks = _break_queues(run, L, per)
    rec = run.rec
    rec_idx = rec.index.astype(np.int64) if rec.active else np.zeros(0, dtype=np.int64)
    recording = _Recording(rec, run, m, rec_idx.size, _recording_capacity(rec, t0, tf),
                           record_dir)
    rec_t, rec_v = recording.buffers()       # (rec_v: a row per entry, engine/run/abi.py)
    # the state carried across the loop's returns (its progress, flags, counters): a record
    S = np.zeros(1, abi.STATE_DTYPE)
    state = S.view(np.recarray)[0]          # (the same memory, read by name here)
    state.rec_room = recording.rec_room
    state.t = t0
    state.t_last_crossing = np.nan
    state.t_point = state.t_point_prev = -np.inf
    zc_sign = np.zeros(max(run.n_zc, 1))
    max_step = float(run.max_step)
    step = s.get("step")
    h_fixed = float(step) if step is not None else (max_step if math.isfinite(max_step)
                                                    else 1e-3)
    h_fixed = min(h_fixed, max_step)
    # the loop pauses after this much work (f evaluations + output passes) within steps, so
    # that Ctrl-C and the progress bar are served between its calls; adapted by
    # simulate_compiled so that a call lasts 20-100 ms whatever a pass costs; a structure
    # run again (a sweep) starts with the budget its last run ended with (each call of the
    # loop costs ~1 ms of numba resolving the glue's function addresses)
    budget = (_BUDGETS.get((plan.key, python), 2_000 if python else 20_000)
              if budget is None else budget)
    P = np.ascontiguousarray(plan.P)
    n, nz = m.n_x, run.n_zc
    mx = max([dl.size for dl, _ in run.lines] or [1])
    work = abi.Work(np.zeros((plan.C[0][2] + 4, n)), np.zeros(n), np.zeros(n), np.zeros(n),
                    np.zeros((n, 7)), np.zeros(n), np.zeros(n), np.zeros(nz), np.zeros(nz),
                    np.zeros(nz), np.zeros(z.size), np.zeros((max(L, 1), mx)),
                    np.zeros((max(L, 1), mx)))
    cfg = np.zeros(1, abi.STRUCTURE_DTYPE)
    for name, v in zip(abi.STRUCTURE_DTYPE.names, plan.C[0]):
        cfg[name] = v
    structure = abi.Structure(cfg.view(np.recarray) if python else cfg, *plan.C[1:])
    dirs = np.zeros(nz, dtype=np.int64)
    arrays = abi.Arrays(P, x, z, sig, dl_last, zc_sign, dirs)
    den, seq, grp = _xcos_clocks(m, run, ck, cnext, per, off)
    clocks = abi.Clocks(ck, cnext, per, off, den, seq, grp)
    settings = _settings(s, run, rec, h_fixed, max_step, budget, python)
    IS = np.zeros(1, abi.IMPLICIT_STATE_DTYPE)
    return RunArrays(
        run=run, m=m, t0=t0, tf=tf, x=x, z=z, sig=sig, P=P, H=H, L=L, rec=rec,
        recording=recording, rec_t=rec_t, rec_v=rec_v, rec_idx=rec_idx, S=S, state=state,
        # (the plain-Python loop reads the records by name, through their record views)
        S_loop=S.view(np.recarray) if python else S, IS=IS,
        IS_loop=IS.view(np.recarray) if python else IS, IW=abi.make_implicit_work(n),
        work=work, structure=structure, arrays=arrays, clocks=clocks, breaks=breaks,
        dirs=dirs, settings=settings, budget=budget, max_step=max_step, h_fixed=h_fixed)


def _histories(run, m) -> tuple[tuple, int, int]:
    """The delay lines' history arrays (t0, t1, values, meta, fmeta: engine/run/history.py),
    how many lines, and the values' row width."""
    L = len(run.lines)
    width = 4 * max([dl.size for dl, _ in run.lines] or [1])
    cap = codegen.HIST_CAP
    H = (np.zeros((max(L, 1), cap)), np.zeros((max(L, 1), cap)),
         np.zeros((max(L, 1), cap, width)), np.zeros((max(L, 1), 5), dtype=np.int64),
         np.zeros((max(L, 1), 2)))
    for li, (dl, _) in enumerate(run.lines):
        H[3][li, 3] = dl.size
        H[3][li, 4] = (2 if m.solver.get("semantics") == "xcos" else 1) \
            if dl.piecewise_constant else 0
        H[4][li, 0] = np.inf if dl.max_delay is None else float(dl.max_delay)
        H[4][li, 1] = run.ttol
    return H, L, width


def _clock_arrays(run):
    """Each event source's tick count, next time, period and offset."""
    S = len(run.sources)
    ck = np.zeros(max(S, 1), dtype=np.int64)
    cnext = np.full(max(S, 1), np.inf)
    per = np.full(max(S, 1), np.inf)
    off = np.zeros(max(S, 1))
    for i, (key, period, offset) in enumerate(run.sources):
        per[i], off[i] = period, offset
        if key in run.k:
            ck[i] = run.k[key]
            cnext[i] = run.next_t[key]
    return ck, cnext, per, off


def _break_queues(run, L: int, per: np.ndarray):
    """The delay lines' queues of breakpoints (a delayed discontinuity ahead), each long
    enough for the ticks of the fastest clock within its delay."""
    finite = per[np.isfinite(per)]
    lb = np.full(max(L, 1), np.nan)
    bcap = 16
    for li, d in run.line_break.items():
        lb[li] = d
        bcap = max(bcap, 16 + 2 * len(run.sources) +
                   (int(math.ceil(d / finite.min())) * 2 if finite.size else 0))
    return abi.Breaks(np.zeros((max(L, 1), bcap)), np.zeros(max(L, 1), dtype=np.int64),
                      np.zeros(max(L, 1), dtype=np.int64), lb)


def _recording_capacity(rec, t0: float, tf: float) -> int:
    """The recording buffers' first length: the "every" grid and a clock's ticks fit from
    the start (abi.ROOM kept free); otherwise they grow."""
    if rec.mode == "every":
        ncap = int((tf - t0) / float(rec.every)) + 4
    elif rec.mode == "on":
        ncap = rec.clock_capacity(t0, tf)
    else:
        ncap = codegen.REC_CAP
    return max(16, ncap // max(rec.decimate, 1) + 4 + 2 * abi.ROOM)


def _settings(s, run, rec, h_fixed: float, max_step: float, budget: int, python: bool):
    """The loop's settings record (abi.Settings) from the solver settings."""
    cw = s.get("chatter_window")
    chatter_window = float(cw) if cw is not None else \
        CHATTER_WINDOW * max(1.0, abs(run.tf - run.t0))
    first_step = float(s["first_step"]) if s.get("first_step") is not None else -1.0
    every = float(rec.every) if rec.mode == "every" else 0.0
    return abi.Settings(run.t0, run.tf, run.ttol, h_fixed, float(s["rtol"]), float(s["atol"]),
                        max_step, first_step, every, int(max(rec.decimate, 1)),
                        PY_CHUNK_EVENTS if python else codegen.CHUNK_EVENTS,
                        chatter_window, int(s.get("chatter_count") or 100), budget)


#: a streamed recording's buffers in memory: about this many bytes (times and values); the
#: loop returns to Python when they are full, once a chunk of ~1 ms of writing
STREAM_CHUNK_BYTES = 16 * 2**20
#: the fewest samples a streamed recording's buffers hold
STREAM_MIN_SAMPLES = 1024
#: a recording of more bytes than this is checked against the memory this process can get
#: before it is allocated (reading the limits costs ~0.1 ms)
CHECK_MEMORY_BYTES = 8 * 2**20


class _Recording:
    """The recording's buffers and where they go: kept in memory (a grown buffer doubles),
    or, when they would not fit the memory this process can get (:mod:`engine.run.memory`:
    half of it, and at most :data:`MAX_RECORDING_BYTES`), streamed to disk: the loop records
    into buffers of :data:`STREAM_CHUNK_BYTES`, and each time they are full (the loop's GROW
    return) all but their last sample go to the files of an
    :class:`engine.run.recording.Stream`, the last staying where the loop reads it. A run
    streams from its start when the size is known beforehand (``record: every`` or ``on``),
    or from the growth that would not fit (the default recording: every step and event).
    Where it cannot stream (``record_dir=False``, a temporary folder held in memory, a grid
    recording whose steps are unbounded) the run is refused before it starts, or fails when
    the recording outgrows the memory, keeping the samples taken, with the figures."""

    def __init__(self, rec, run, m, entries: int, ncap: int, record_dir):
        self.rec, self.entries, self.record_dir = rec, entries, record_dir
        self.sample_bytes = (entries + 1) * 8
        self.stream = None
        self.temporary = False
        self.final_base = None
        self.rec_room = 0
        self.ncap = ncap
        self._run, self._m = run, m
        need = ncap * self.sample_bytes
        if entries and (need > CHECK_MEMORY_BYTES or need > MAX_RECORDING_BYTES
                        or "BLOCKSIM_MEMORY" in os.environ):
            room = self.memory_room()
            if need > room:
                why = self.why_not(run, m, need)
                if why is not None:
                    raise SimulationError(
                        f"the recording would hold {ncap:,} samples of {entries} value(s) "
                        f"({_memory.size(need)}); {self._limits(room)}, and it cannot be "
                        f"streamed to disk: {why}; record less often (record: every: ..., "
                        "decimate: ...) or a shorter run", run.t0)
                self.ncap = self.chunk()
                self.streaming = True
                return
        self.streaming = False

    def _limits(self, room: int) -> str:
        return (f"a recording is kept in memory up to {_memory.size(room)} (half of what this "
                f"process can get, {self._avail.describe()}, and at most "
                f"{_memory.size(MAX_RECORDING_BYTES)})")

    def memory_room(self) -> int:
        self._avail = _memory.available()
        have = self._avail.bytes
        return MAX_RECORDING_BYTES if have is None else min(MAX_RECORDING_BYTES, have // 2)

    def why_not(self, run, m, need: int = 0) -> str | None:
        """Why this recording (of ``need`` bytes, when known) cannot be streamed, or None
        (and then ``rec_room`` is set)."""
        d = self.record_dir
        if d is False:
            return "this run has no folder to stream it into"
        if d is None:
            import tempfile
            d = tempfile.gettempdir()
            if _recording.memory_backed(d):
                return (f"the temporary folder {d} is held in memory (tmpfs); give a folder "
                        "on a disk (record_dir=, or blocksim run's --out)")
        import shutil
        where = Path(d)
        while not where.exists() and where != where.parent:
            where = where.parent
        try:
            free = shutil.disk_usage(where).free
        except OSError:
            free = None
        if free is not None and need > free:
            return (f"{d} has {_memory.size(free)} free, the recording needs "
                    f"{_memory.size(need)} (its CSV more)")
        if self.rec.mode == "every":
            # a step of the solver covers at most this many grid points: the loop records
            # them in one go, so the buffers keep that much room (the loop's st.rec_room)
            span = run.tf - run.t0
            L = span
            if math.isfinite(run.max_step):
                L = min(L, run.max_step)
            if m.n_x and m.solver["method"] in ("RK4", "RK8"):    # (prepare_run's h)
                h = m.solver.get("step")
                L = min(L, float(h) if h is not None else
                        run.max_step if math.isfinite(run.max_step) else 1e-3)
            for _, period, offset in run.sources:
                if math.isfinite(period) and period > 0:
                    L = min(L, max(period, offset - run.t0))
            k = int(math.ceil(L / float(self.rec.every))) + 2
            if k * self.sample_bytes > STREAM_CHUNK_BYTES * 4:
                return (f"a step may cover {k:,} points of the grid (record: every: "
                        f"{self.rec.every:g}; steps up to {L:g} s); set solver max_step, or "
                        "record on a clock")
            self.rec_room = k
        return None

    def chunk(self) -> int:
        return max(STREAM_MIN_SAMPLES, STREAM_CHUNK_BYTES // self.sample_bytes) + self.rec_room + \
            2 * abi.ROOM + 16

    def buffers(self):
        return np.zeros(self.ncap), np.zeros((self.entries, self.ncap))

    def short(self, rec_t, state) -> bool:
        return rec_t.size - int(state.n_rec) < abi.ROOM + self.rec_room

    def room(self, rec_t, rec_v, state):
        """Room in the buffers the loop records into (its GROW return): kept for ``_grow``
        to double when that fits the memory, else streamed (all but the last sample written
        out, the last moved to the start); a recording that cannot stream stops the run."""
        n = int(state.n_rec)
        if self.stream is None and not self.streaming:
            new = (2 * rec_t.size + 16) * self.sample_bytes
            if (new <= CHECK_MEMORY_BYTES and "BLOCKSIM_MEMORY" not in os.environ) or \
                    new <= self.memory_room():
                return rec_t, rec_v                           # (_grow doubles them)
            why = self.why_not(self._run, self._m)
            if why is not None:
                raise SimulationError(
                    f"the recording outgrew the memory: {n:,} samples of {self.entries} "
                    f"value(s) kept, more would take {_memory.size(new)}; "
                    f"{self._limits(self.memory_room())}, and it cannot be streamed to disk: "
                    f"{why}; record less often (record: every: ..., decimate: ...)",
                    float(state.t))
            self.streaming = True
            self.ncap = self.chunk()
            new_t, new_v = self.buffers()
        else:
            new_t, new_v = rec_t, rec_v
        if n > 1:
            self.flush(rec_t, rec_v, n - 1)
        if n:
            new_t[0] = rec_t[n - 1]             # (the loop reads the last sample's time)
            new_v[:, 0] = rec_v[:, n - 1]
            state.n_rec = 1
        return new_t, new_v

    def open(self) -> None:
        import tempfile
        d = self.record_dir
        try:
            if d is None:
                d = tempfile.mkdtemp(prefix="blocksim-recording-")
                self.temporary = True
            self.stream = _recording.Stream(d, {sp.name: sp.size for sp in self.rec.specs})
        except OSError as exc:
            raise SimulationError(f"cannot write the recording: {exc.filename or d}: "
                                  f"{exc.strerror or exc}") from None

    def discard(self) -> None:
        """A run stopped to be done again (the auto engine's switch): no files left of a
        temporary stream (a folder given is written again by the next run)."""
        if self.stream is not None:
            try:
                self.stream.close()
            except OSError:
                pass
            if self.temporary:
                import shutil
                shutil.rmtree(self.stream.folder, ignore_errors=True)
            self.stream = None

    def flush(self, rec_t, rec_v, m: int) -> None:
        """The first ``m`` samples of the buffers to the files."""
        if self.stream is None:
            self.open()
        t = rec_t[:m]
        try:
            self.stream.append(t, recorded(self.rec, t, rec_v[:, :m]))
        except OSError as exc:
            raise SimulationError(f"cannot write the recording: {exc.filename}: "
                                  f"{exc.strerror or exc}; the samples before are in "
                                  f"{self.stream.folder}") from None

    def finish(self, rec_t, rec_v, n: int, write: bool = True):
        """``(t, signals, stream)`` of the run: the buffers' arrays, or the stream's files
        (its last chunk written, then mapped). Can be done again (a signal that lands in
        it): the last chunk goes to the same place."""
        if not self.streaming:
            if rec_t.size > n + n // 4 + 64:   # (a buffer much larger than what it holds)
                rec_t, rec_v = rec_t[:n].copy(), np.ascontiguousarray(rec_v[:, :n])
            t = rec_t[:n]
            return t, recorded(self.rec, t, rec_v[:, :n]), None
        if self.stream is None:
            self.open()
        st = self.stream
        if not st.closed:
            if write:
                if self.final_base is None:
                    self.final_base = st.count
                st.count = self.final_base
                self.flush(rec_t, rec_v, n)
            try:
                st.close()
            except OSError:
                pass
        t, out = st.arrays()
        if self.temporary:              # (the maps keep the data; the disk space goes with
            import shutil               # the arrays)
            shutil.rmtree(st.folder, ignore_errors=True)
        return t, out, st


class _Watch:
    """What the driver checks each time the loop returns (a pause, a buffer grown): a run on
    an explicit method whose steps keep meeting the stability boundary (Hairer's test,
    :data:`STIFF_STEPS` in a row: a stiff problem) gets one warning with the estimate;
    the solver settings ``max_steps`` and ``max_wall_time`` stop the run (failed, its
    results kept) once passed."""

    def __init__(self, m, method: str, notice, wall0: float, ext=None):
        s = m.solver
        self.ext = ext                  # (scipy's DOP853, the plain-Python run: its steps)
        self.method = method
        self.explicit = method in ("RK45", "DOP853") and m.n_x > 0
        self.notice = notice
        self.warned = None
        self.max_steps = s.get("max_steps")
        self.max_wall = s.get("max_wall_time")
        self.tf = float(s["final_time"])
        self.wall0 = wall0

    def __call__(self, state) -> None:
        self.warn(state)
        self.limits(state)

    def warn(self, state) -> None:
        if self.explicit and self.warned is None and state.n_stiff >= STIFF_STEPS:
            t, lam = float(state.t), float(state.stiffness)
            h = float(getattr(self.ext, "h_last", 0.0) or state.h_abs)
            left = f"; at this rate {(self.tf - t) / h:.3g} more steps to t = {self.tf:g}" \
                if h > 0 and t < self.tf else ""
            self.warned = (f"the problem looks stiff (|λ| ≈ {lam:.3g} 1/s against steps of "
                           f"{h:.3g} s)")
            if self.notice is not None:
                self.notice(StiffnessWarning(
                    f"solver {self.method}: the problem looks stiff at t = {t:.6g}: "
                    f"{STIFF_STEPS} steps in a row at the method's stability boundary "
                    f"(Hairer's test: |λ| ≈ {lam:.3g} 1/s, steps of {h:.3g} s{left}). An "
                    "implicit method (solver method: Radau, BDF or auto) takes far fewer "
                    "steps; the run goes on (the solver settings max_steps and max_wall_time "
                    "stop it)"))

    def limits(self, state) -> None:
        why = None
        if self.max_steps is not None and state.steps >= self.max_steps:
            why = f"max_steps ({int(self.max_steps):,}) reached after {int(state.steps):,} steps"
        elif self.max_wall is not None and \
                _time.perf_counter() - self.wall0 > self.max_wall:
            why = (f"max_wall_time ({self.max_wall:g} s) passed after "
                   f"{int(state.steps):,} steps")
        if why is not None:
            raise SimulationError(f"solver {self.method} stopped: {why}"
                                  + (f"; {self.warned}: use an implicit method (Radau, BDF "
                                     "or auto)" if self.warned else ""), float(state.t))


#: steps in a row (fewer than 6 others between) at an explicit method's stability boundary
#: before the stiffness warning: Hairer's DOPRI5/DOP853 codes stop at 15 (their "the problem
#: seems to become stiff"); blocksim warns and goes on
STIFF_STEPS = 15


def recorded(rec, t: np.ndarray, data: np.ndarray, copy: bool = True) -> dict:
    """The recorded signals by name from the recording's rows (``data``, one row per
    recorded entry, a column per sample at the times ``t``); a signal of one clock among
    several is NaN at the others' ticks. A signal of size 1 is its row, a view (the loop
    wrote it contiguous: no copy, where a transposing copy took 0.85 ms of the paper's run
    at dt = 1e-3); a vector signal is ``(samples, size)``, copied contiguous (``copy=False``:
    a strided view, a study's metrics)."""
    out, col = {}, 0
    for spec in rec.specs:
        if spec.size == 1:
            v = data[col]
        else:
            v = data[col:col + spec.size].T
            if copy:
                v = v.copy()
        out[spec.name] = v
        col += spec.size
    return rec.by_clock(t, out)


def _grow(H, rec_t, rec_v, nrec: int, n_lines: int):
    """Double what is short of room (loop._room): the history arrays, keeping their
    entries, or the recording buffers, keeping the samples taken."""
    from blocksim.engine.run.abi import ROOM
    t0, t1, vals, meta, fmeta = H
    cap = t0.shape[1]
    if n_lines and (cap - meta[:n_lines, 1]).min() < ROOM:
        nt0, nt1 = np.zeros((t0.shape[0], 2 * cap)), np.zeros((t0.shape[0], 2 * cap))
        nv = np.zeros((t0.shape[0], 2 * cap, vals.shape[2]))
        nt0[:, :cap], nt1[:, :cap], nv[:, :cap] = t0, t1, vals
        H = (nt0, nt1, nv, meta, fmeta)
    if rec_t.size - nrec < ROOM:
        ncap = 2 * rec_t.size + 16
        nt, nv = np.zeros(ncap), np.zeros((rec_v.shape[0], ncap))
        nt[:nrec], nv[:, :nrec] = rec_t[:nrec], rec_v[:, :nrec]
        rec_t, rec_v = nt, nv
    return H, rec_t, rec_v


def _failure(run: Schedule, code: int, t: float, x, z, sig, method: str, dirs,
             solver_message: str | None, chatter=(100, 0.0)) -> SimulationError:
    """The error for the loop's failure ``code``, blamed on a block (engine.run.schedule)."""
    run.sig[:] = sig[:run.m.n_sig]     # (past them: the time stamps, codegen's)
    run.z[:] = z
    if code == 1:
        try:
            with np.errstate(all="ignore"):
                x = np.asarray(x, dtype=float)
                if not np.all(np.isfinite(x)):
                    # the outputs at the failed state itself: a block that makes nan or inf
                    # from finite inputs is to blame, else the state that diverged
                    try:
                        run._pass(run.cont_calls, t, x)
                    except SimulationError:
                        pass
                run._check_finite(t, x)
        except SimulationError as exc:
            return exc
        return SimulationError("a value became non-finite", t)
    if code == 2:
        why = solver_message or (f"the step size underflowed at t = {t!r} (the state grows "
                                 "without bound or the derivative is singular)")
        return SimulationError(f"solver {method} failed: {why}", t, run._stiffest_block(t, x))
    if code == 3:
        count, window = chatter
        return SimulationError(
            f"zero crossings chatter: {count} in a row, each within {window:.3g} s of the one "
            "before (a mode that switches back at once, as a Coulomb sign(v) at rest does: the "
            "run would creep on). Remedy: a law with a stuck mode (karnopp_friction with "
            "applied_force: true balances the applied force while stuck), a smooth law "
            "(tanh(v/eps)), or, if the switching is real, the solver settings chatter_count "
            "and chatter_window", t, run._zc_owner(dirs))
    return SimulationError("a breakpoint queue overflowed (internal limit)", t)


class _External:
    """The loop's external-solver seam (engine/run/loop.py, ``FN[8]``) over scipy's solvers
    (engine/run/solvers.py's Integrator), for the plain-Python run: the loop says when to
    restart, extend, step and read the dense output; f is the diagram's generated ``_rhs``."""

    def __init__(self, plan, model, rhs, z, sig, P, holder, state, h_fixed):
        # (scipy.integrate, imported here: only the plain-Python run of scipy's methods needs
        # it, and importing it takes longer than the paper's whole compiled run)
        from blocksim.engine.run.solvers import Integrator, SolverFailure
        self._failure_type = SolverFailure
        s = model.solver
        self._rhs = rhs             # the glue's derivatives, as Python
        self.failure = None         # the solver's message when a step failed
        self._state = state
        self._z, self._sig, self._P, self._holder = z, sig, P, holder
        self._dx = np.zeros(model.n_x)
        self.integ = Integrator(plan.method, self._f, model.n_x, s["rtol"], s["atol"],
                                plan.run.max_step, s.get("first_step"),
                                s.get("step") or h_fixed)
        self._dense = None
        lp = pymode.loop()
        self._ops = (lp.EXT_RESTART, lp.EXT_EXTEND, lp.EXT_STEP)
        self._hairer = plan.method == "DOP853"
        self.h_last = 0.0

    def _stiffness_test(self, solver) -> None:
        """Hairer's test after an accepted step of scipy's DOP853, as the loop's own
        (engine/run/loop.py, _step_embedded): |Δf|/|Δy| between its last stage (c = 1) and
        the new point, times h, against 6.1; the counts and the estimate into the state."""
        K, h = solver.K, solver.t - solver.t_old
        last = K.shape[0] - 2                    # (the last stage, at c = 1)
        y_stage = solver.y_old + h * (solver.A[last, :last] @ K[:last])
        num = float(np.sum((K[-1] - K[last]) ** 2))
        den = float(np.sum((solver.y - y_stage) ** 2))
        st = self._state
        self.h_last = abs(h)
        if den > 0 and abs(h) * math.sqrt(num / den) > 6.1:
            st.n_nonstiff = 0
            st.n_stiff += 1
            st.stiffness = math.sqrt(num / den)
        else:
            st.n_nonstiff += 1
            if st.n_nonstiff >= 6:
                st.n_stiff = 0

    def _f(self, t, y):
        self._state.rhs_evaluations += 1
        self._rhs(t, np.asarray(y, dtype=float), self._z, self._sig, self._P, self._holder[0],
                  self._dx)
        return self._dx.copy()

    def __call__(self, op, t, y, t_bound, out):
        restart, extend, step = self._ops
        integ = self.integ
        if op == restart:
            integ.restart(t, np.array(y, dtype=float), t_bound)
            self._dense = None
            return 0.0
        if op == extend:
            integ.extend(t_bound)
            return 0.0
        if op == step:
            try:
                integ.step()
            except self._failure_type as exc:
                self.failure = str(exc)
                return np.nan
            self._dense = None
            if self._hairer:
                self._stiffness_test(integ.s)
            out[:] = integ.y
            return float(integ.t)
        if self._dense is None:
            self._dense = integ.dense()
        out[:] = self._dense(t)
        return 0.0


def _external(plan, model, z, sig, P, holder, state, h_fixed):
    if plan.C[0][1] != 3 or model.n_x == 0:
        return pymode.loop().none_ext
    return _External(plan, model, load_python(plan)._rhs, z, sig, P, holder, state, h_fixed)


def _block_failure(plan: Plan, exc: BaseException) -> SimulationError:
    """A block's code raised in the plain-Python run: the error names the block (the glue's
    line says which: ``# b<index>``), the function, the time and where in its own code."""
    import linecache
    import re
    path = python_path(plan)
    bi, t, what = None, None, None
    tb = exc.__traceback__
    while tb is not None:
        f = tb.tb_frame
        if f.f_code.co_filename == path:
            m = re.search(r"# b(\d+)\s*$", linecache.getline(path, tb.tb_lineno))
            if m:
                bi, t = int(m.group(1)), f.f_locals.get("t")
        elif bi is not None and what is None:
            what = f.f_code.co_name
        tb = tb.tb_next
    err = plan.run._block_error(bi, what or "outputs", exc, t)
    err.__cause__ = exc                    # (raise err: the traceback into the block's code)
    return err


def _xcos_clocks(m, run, ck, cnext, per, off):
    """The clocks' divisors, queue order and groups (abi.Clocks). Under semantics: xcos a
    clock imported from Xcos's SampleCLK (``sample_clock``) ticks at offset + (k n) / d, n / d
    its period as a decimal fraction, as Xcos's M_freq computes it (counter / den), where
    blocksim's ticks are offset + k * period: 0.05 + 3/10 = 0.35, 0.05 + 3 * 0.1 =
    0.35000000000000003; all of them are one group (Xcos drives them from one block)."""
    from fractions import Fraction
    n = ck.size
    den = np.ones(n)
    seq = np.arange(n, dtype=np.int64)
    grp = np.arange(n, dtype=np.int64)
    if m.solver.get("semantics") != "xcos":
        return den, seq, grp
    first = None
    for i, (key, period, offset) in enumerate(run.sources):
        cb = m.blocks[key[0]]
        if not getattr(cb.params, "sample_clock", False) or not math.isfinite(period):
            continue
        if first is None:
            first = i
        grp[i] = first
        f = Fraction(repr(period))
        if f.denominator < 2 ** 40 and f.numerator < 2 ** 40:
            per[i], den[i] = float(f.numerator), float(f.denominator)
            if key in run.k:
                cnext[i] = off[i] + (ck[i] * per[i]) / den[i]
    return den, seq, grp

"""The Python API: every argument takes effect or is refused with a message; a compiled Model
runs itself with other context values, rebound without compiling again; one default engine,
``auto``, which chooses by cost (engine/simulate.py, ``auto_watch``; docs/solvers.md)."""
from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine import simulate as sim
from blocksim.engine.compile import model as model_mod
from blocksim.engine.errors import DiagramError
from blocksim.engine.native.codegen import generate

ROOT = Path(__file__).resolve().parents[1]
SKELETON = ROOT / "diagrams" / "skeleton.yaml"


def same_run(a, b):
    assert a.status == b.status == "ok"
    assert np.array_equal(a.t, b.t)
    assert set(a.keys()) == set(b.keys())
    for k in a.keys():
        assert np.array_equal(a[k], b[k]), k


@pytest.fixture
def compiles(monkeypatch):
    """Counts the full compiles (``compile_diagram``) made from now on."""
    calls = []
    real = model_mod.compile_diagram

    def counted(*a, **kw):
        calls.append(a[0])
        return real(*a, **kw)
    monkeypatch.setattr(model_mod, "compile_diagram", counted)
    return calls


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
def test_set_on_a_compiled_model_gives_what_a_fresh_compile_of_that_value_gives(engine):
    d = blocksim.load(SKELETON)
    m = blocksim.compile(d)
    base = m.run(final_time=0.2, engine=engine)
    for f in (2.0, 7.5):
        r = m.run(set={"f": f}, final_time=0.2, engine=engine)
        fresh = blocksim.run(blocksim.compile(d, set={"f": f}), final_time=0.2, engine=engine)
        same_run(r, fresh)                    # (the same code on the same numbers: exact)
        assert r.context["f"] == f and r.solver["engine"] == engine
        assert not np.array_equal(r["held"], base["held"])     # (set took effect)
        same_run(blocksim.run(m, set={"f": f}, final_time=0.2, engine=engine), r)
    assert m.context["f"] == 5 and blocksim.run(m, final_time=0.2, engine=engine)["held"] \
        .tolist() == base["held"].tolist()     # (the model itself is unchanged)
    if engine == "compiled":    # (the rebound runs took the model's plan, checked once)
        assert sim._DERIVED.get(generate(m, 0.2).key) is True


def test_model_run_rebinds_numbers_without_compiling_after_one_checked_compile(compiles):
    m = blocksim.compile(SKELETON)
    del compiles[:]
    for f in (1.0, 2.0, 3.0, 4.0):
        r = m.run(set={"f": f}, final_time=0.05, engine="interpreted")
        assert r.context["f"] == f and r.context["T"] == 0.01
    assert len(compiles) == 1                # (the first rebinding, checked against it)
    # a name that changes the structure (the delay's length) is compiled, each time
    for T in (0.02, 0.03):
        r = m.run(set={"T": T}, final_time=0.05, engine="interpreted")
        fresh = blocksim.run(blocksim.compile(SKELETON, set={"T": T}), final_time=0.05,
                             engine="interpreted")
        same_run(r, fresh)
        assert r.context["T"] == T
    assert len(compiles) == 1 + 2 + 2


def test_a_clock_period_set_on_a_model_takes_effect():
    m = blocksim.compile(SKELETON)
    r = m.run(set={"dt": 2e-3}, final_time=0.1, engine="interpreted")
    assert np.allclose(np.diff(r.t), 2e-3, rtol=0, atol=1e-12) and r.t.size == 50
    same_run(r, blocksim.run(SKELETON, set={"dt": 2e-3}, final_time=0.1, engine="interpreted"))


def test_solver_settings_on_a_compiled_model_take_effect():
    m = blocksim.compile(SKELETON)
    r = m.run(solver={"method": "RK4", "step": 1e-3}, final_time=0.1, engine="interpreted")
    assert r.solver["method"] == "RK4" and r.solver["step"] == 1e-3
    fresh = blocksim.run(SKELETON, solver={"method": "RK4", "step": 1e-3}, final_time=0.1,
                         engine="interpreted")
    same_run(r, fresh)
    assert m.solver["method"] == "auto"


def test_compile_of_a_model_with_set_is_the_model_with_those_values():
    m = blocksim.compile(SKELETON)
    m2 = blocksim.compile(m, set={"f": 3})
    assert m2.context["f"] == 3 and m.context["f"] == 5
    assert blocksim.compile(m) is m


def test_wrong_arguments_are_refused_with_a_message():
    m = blocksim.compile(SKELETON)
    with pytest.raises(TypeError, match="positional"):
        blocksim.run(m, {"f": 2})                          # noqa: the old positional set
    with pytest.raises(TypeError, match="sett"):
        blocksim.run(m, sett={"f": 2})
    with pytest.raises(TypeError, match="set must be a mapping"):
        m.run(set=[("f", 2)])
    with pytest.raises(ValueError, match="'metod' \\(did you mean 'method'\\?\\)"):
        m.run(solver={"metod": "RK4"})
    with pytest.raises(TypeError, match="final_time must be a number"):
        m.run(final_time="2")
    with pytest.raises(ValueError, match="final_time must be finite"):
        m.run(final_time=float("inf"))
    with pytest.raises(ValueError, match="unknown engine 'fast'"):
        m.run(engine="fast", final_time=0.01)
    with pytest.raises(TypeError, match="check must be True or False"):
        m.run(check="no", final_time=0.01)
    with pytest.raises(DiagramError) as exc:
        m.run(set={"ff": 2})
    assert "no context entry 'ff'" in str(exc.value) and "'f'" in str(exc.value)
    with pytest.raises(TypeError, match="Diagram, a Model or a file path"):
        blocksim.run(42)


PUBLIC = [blocksim.load, blocksim.loads, blocksim.compile, blocksim.run, sim.simulate,
          sim.run_model, sim.run_interpreted, sim.simulate_compiled, model_mod.Model.run]


@pytest.mark.parametrize("fn", PUBLIC, ids=lambda f: f.__qualname__)
def test_the_public_api_is_keyword_only_after_the_first_parameter_and_documented(fn):
    params = list(inspect.signature(fn).parameters.values())    # (Model.run: self first)
    assert all(p.kind is p.KEYWORD_ONLY for p in params[1:]), fn
    assert fn.__doc__ and len(fn.__doc__.split()) > 15


def test_one_default_engine_everywhere():
    from blocksim import cli
    from blocksim.engine.study.worker import Payload
    from blocksim.engine.analysis.linearize import linear_model
    for fn in (blocksim.run, sim.simulate, sim.run_model, model_mod.Model.run, linear_model,
               blocksim.trim):
        assert inspect.signature(fn).parameters["engine"].default == "auto", fn
    commands = cli.build_parser()._subparsers._group_actions[0].choices
    engines = {name: a.default for name, sp in commands.items() for a in sp._actions
               if a.dest == "engine"}
    assert engines == {"run": "auto", "sweep": "auto", "serve": "auto", "linearize": "auto",
                       "trim": "auto"}
    assert Payload.__dataclass_fields__["engine"].default == "auto"


def test_an_xcos_file_loads_through_the_api():
    d = blocksim.load(ROOT / "tests" / "xcos_files" / "continuous.xcos")
    assert d.blocks and d.solver.get("semantics") == "xcos"


# ---- the auto engine's rule (engine/simulate.py, auto_watch) ------------------------------
def _plan(final_time=1.0):
    return generate(blocksim.compile(SKELETON), final_time)


def test_auto_compiles_a_loop_once_its_interpreted_runs_have_cost_what_compiling_costs(
        monkeypatch):
    plan = _plan()
    monkeypatch.setattr(sim, "compile_cost", lambda plan, first_tier=False: 1.0)
    monkeypatch.setattr(sim, "interpreted_cost", lambda plan: 0.0)
    monkeypatch.setitem(sim._SEEN, plan.key, sim._Seen())
    seen = sim._SEEN[plan.key]
    seen.rate = 0.3                     # s per simulated second, measured: 0.3 s a run here
    choices = []
    for _ in range(5):
        choices.append("compiled" if sim.auto_watch(plan) is None else "interpreted")
        seen.runs += 1
    # n runs to come (one more than made): compiled once 0.99 n 0.3 > 1, at the fourth
    assert choices == ["interpreted"] * 3 + ["compiled"] * 2
    assert sim.auto_watch(plan, runs=4) is None and sim.auto_watch(plan, runs=3) is not None


def test_an_interpreted_run_is_stopped_once_its_pace_says_compiling_is_cheaper(monkeypatch):
    plan = _plan(final_time=1.0)
    monkeypatch.setattr(sim, "compile_cost", lambda plan, first_tier=False: 1.09)
    monkeypatch.setattr(sim, "interpreted_cost", lambda plan: 0.1)
    monkeypatch.setitem(sim._SEEN, plan.key, sim._Seen())
    watch = sim.auto_watch(plan)          # (no measurement yet: the least estimate, 0.01 s)
    assert watch is not None              # the loop's bound: (1.09 - 0.1) / 0.99 = 1 s
    # watch(t reached, seconds spent, seconds in the loop): the loop's pace over the run
    assert not watch(0.05, 0.3, 0.05)           # (no pace yet: under 0.1 s and a tenth)
    assert watch(0.1, 0.5, 0.2)                 # projected 0.2 / 0.1 = 2 s
    assert not watch(0.5, 0.9, 0.45)            # projected 0.9 s (the setup: spent)
    assert watch(0.95, 1.3, 1.01)               # (the loop ran past the bound)
    # where the interpreted engine's own start costs more than loading the compiled code,
    # a run is compiled however short
    monkeypatch.setattr(sim, "interpreted_cost", lambda plan: 0.5)
    monkeypatch.setattr(sim, "compile_cost", lambda plan, first_tier=False: 0.4)
    assert sim.auto_watch(plan) is None


def test_auto_runs_compiled_when_the_structure_is_loaded_and_stops_a_costly_interpreted_run(
        monkeypatch):
    m = blocksim.compile(SKELETON)
    sim.simulate(m, final_time=0.01, engine="compiled")          # (loaded in this process)
    assert sim.simulate(m, final_time=0.05).solver["engine"] == "compiled"
    # a structure that costs 1e3 s to compile runs interpreted; one that costs 0.02 s is
    # stopped at the interpreted loop's first pause (1,000 events) and runs compiled
    m2 = blocksim.compile(SKELETON, set={"f": 3})
    monkeypatch.setattr(sim, "interpreted_cost", lambda plan: 0.0)
    monkeypatch.setattr(sim, "compile_cost", lambda plan, first_tier=False: 1e3)
    monkeypatch.setattr(sim, "_SEEN", {})
    assert sim.simulate(m2, final_time=0.2).solver["engine"] == "interpreted"
    monkeypatch.setattr(sim, "compile_cost", lambda plan, first_tier=False: 0.02)
    monkeypatch.setattr(sim, "_SEEN", {})
    monkeypatch.setattr(sim, "INTERPRETED_UNIT_S", 0.0)     # (the estimate says: interpreted)
    r = sim.simulate(m2, final_time=3.0)
    assert r.solver["engine"] == "compiled"
    same_run(r, sim.simulate(m2, final_time=3.0, engine="compiled"))

"""The compiled engine against the interpreted one (the reference), diagram by diagram.

Every example diagram, and small diagrams that exercise each part of the loop (solvers, zero
crossings, continuous and piecewise-constant delays, breakpoints, every recording mode,
decimation, failures), is run both ways. Both engines run the same method (the loop's own:
docs/solvers.md, "Names") with the same arithmetic in the same order, so they take the same
steps and what can differ is rounding in a block's own code (Python's ``x ** 3`` calls libm's
pow where numba multiplies). Agreement: the same sample times exactly and values within
1e-9 absolute + 1e-9 relative; on each method, the same steps and counters
(test_each_method_takes_the_same_steps_on_both_engines).
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine import simulate as simulate_mod
from blocksim.engine.native import codegen
from blocksim.engine.simulate import simulate, simulate_compiled

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-9


def both(model, final_time=None):
    ri = simulate(model, final_time=final_time, engine="interpreted")
    rc = simulate_compiled(model, final_time=final_time)
    assert rc.solver["engine"] == "compiled"
    return ri, rc


def assert_same(ri, rc, tol=TOL, same_steps=True):
    assert ri.status == rc.status, (ri.error, rc.error)
    assert ri.t.size == rc.t.size, (ri.t.size, rc.t.size)
    np.testing.assert_allclose(rc.t, ri.t, rtol=0, atol=1e-12)
    for k in ri.keys():
        a, b = ri[k], rc[k]
        np.testing.assert_allclose(b, a, rtol=tol, atol=tol, err_msg=k)
    assert ri.stats.events == rc.stats.events
    assert ri.stats.zero_crossings == rc.stats.zero_crossings
    if same_steps:
        assert ri.stats.steps == rc.stats.steps


def model_of(text, **kw):
    return blocksim.compile(blocksim.loads(textwrap.dedent(text)), **kw)


def test_skeleton_both_ways():
    m = blocksim.compile(blocksim.load(ROOT / "diagrams" / "skeleton.yaml"),
                         solver={"method": "RK45"})
    assert_same(*both(m), tol=1e-7, same_steps=False)


@pytest.mark.slow
def test_mrac_both_ways_one_second():
    m = blocksim.compile(blocksim.load(ROOT / "diagrams" / "mrac_master_slave.yaml"),
                         set={"final_time": 0.5})
    ri, rc = both(m)
    assert_same(ri, rc)
    assert np.max(np.abs(rc["qS"])) > 0.5      # a real trajectory, not zeros
    # a parameter change reuses the compiled code and changes the answer like the reference
    m2 = blocksim.compile(blocksim.load(ROOT / "diagrams" / "mrac_master_slave.yaml"),
                          set={"final_time": 0.5, "Kc": -2000})
    p1, p2 = codegen.generate(m), codegen.generate(m2)
    assert p1.key == p2.key and not np.array_equal(p1.P, p2.P)
    ri2, rc2 = both(m2)
    assert_same(ri2, rc2)
    assert np.max(np.abs(rc2["U"] - rc["U"])) > 1e-3


PLANT = """
blocksim: 1
blocks:
  src:   {type: sine, amplitude: 2, frequency: 3}
  sat:   {type: saturation, upper: 1.2, lower: -0.7}
  integ: {type: integrator, limits: true, upper: 0.3, lower: -0.25}
  k:     {type: gain, gain: 4}
  clk:   {type: clock, period: 0.01}
  hold:  {type: samphold}
  delay: {type: time_delay, delay: 0.05}
  cdel:  {type: time_delay, delay: 0.03}
  sum:   {type: sum, signs: "+-"}
  lag:   {type: transfer_function, num: [1], den: [0.1, 1]}
links:
  - src.y -> sat.u
  - sat.y -> integ.u
  - integ.y -> k.u
  - k.y -> hold.u
  - hold.y -> delay.u
  - delay.y -> sum.u1
  - cdel.y -> sum.u2
  - src.y -> cdel.u
  - sum.y -> lag.u
events:
  - clk -> hold
solver: {method: METHOD, rtol: 1e-8, atol: 1e-10, max_step: 0.01, step: 1e-3, final_time: 3}
"""


@pytest.mark.parametrize("method", ["RK4", "RK8", "RK45"])
@pytest.mark.parametrize("record", ["signals: {x: integ.y, d: delay.y, y: lag.y, s: sat.y}",
                                    "every: 0.004\n  signals: {x: integ.y, y: lag.y}",
                                    "on: clk\n  decimate: 3\n  signals: {x: integ.y, d: sum.y}"])
@pytest.mark.slow
def test_zero_crossings_delays_and_recording(method, record):
    text = PLANT.replace("METHOD", method) + "record:\n  " + record + "\n"
    ri, rc = both(model_of(text))
    assert_same(ri, rc)
    assert rc.stats.zero_crossings >= 4            # the integrator hits both limits


@pytest.mark.parametrize("method", ["RK4", "RK45"])
@pytest.mark.slow
def test_buffers_that_grow_and_pauses_give_the_same_run(method, monkeypatch):
    """The loop allocates nothing: a full history line or recording returns to Python,
    which doubles it and resumes (in the middle of the steps, too), and the loop pauses every
    CHUNK_EVENTS events. Tiny buffers and a pause every 3 events must give the very same
    run as the defaults (the same arithmetic: exact equality)."""
    text = PLANT.replace("METHOD", method) + ("record:\n  signals: {x: integ.y, d: delay.y, "
                                              "c: cdel.y, y: lag.y}\n")
    m = model_of(text)
    ref = simulate_compiled(m)
    calls, grown = [], []
    from blocksim.engine.run import loop as cloop
    real_run, real_grow = cloop.run_kernel, simulate_mod._grow

    def counting(*a):
        calls.append(1)
        return real_run(*a)

    def growing(H, rec_t, rec_v, nrec, n_lines):
        out = real_grow(H, rec_t, rec_v, nrec, n_lines)
        grown.append(("hist" if out[0][0].shape != H[0].shape else "") +
                     ("rec" if out[1].size != rec_t.size else ""))
        return out
    monkeypatch.setattr(codegen, "HIST_CAP", 16)
    monkeypatch.setattr(codegen, "REC_CAP", 16)
    monkeypatch.setattr(codegen, "CHUNK_EVENTS", 3)
    monkeypatch.setattr(cloop, "run_kernel", counting)
    monkeypatch.setattr(simulate_mod, "_grow", growing)
    got = simulate_compiled(m)
    assert any("hist" in g for g in grown) and sum("rec" in g for g in grown) >= 5, grown
    assert len(calls) >= 300 // 3        # (a growth restarts the count of 3 events)
    assert got.status == ref.status == "ok"
    np.testing.assert_array_equal(got.t, ref.t)
    for k in ref.keys():
        np.testing.assert_array_equal(got[k], ref[k], err_msg=k)
    assert got.stats.steps == ref.stats.steps
    assert got.stats.rhs_evaluations == ref.stats.rhs_evaluations
    assert got.stats.zero_crossings == ref.stats.zero_crossings >= 4
    assert ref.t.size > 1000             # the recording grew from 16 several times


@pytest.mark.parametrize("loop", [False, True])
@pytest.mark.slow
def test_a_motor_in_and_out_of_the_derivatives_cone(loop):
    """The motor's derivatives take its outputs (derivatives_use_outputs): with the friction
    loop its outputs are in the derivatives' pass (the first call through state_outputs);
    driven by constants they are not, and the pass computes them for the derivatives."""
    text = """
    blocksim: 1
    blocks:
      U:      {type: constant, value: 3}
      Q:      {type: constant, value: -0.02}
      motor:  {type: dc_motor}
      tissue: {type: tissue_friction}
    links:
      - U.y -> motor.U
      - LINK
      - motor.qd -> tissue.qd
    solver: {method: RK4, step: 1e-3, final_time: 2}
    record: {signals: {q: motor.q, qdd: motor.qdd, Q: tissue.Q}}
    """.replace("LINK", "tissue.Q -> motor.Q_ext" if loop else "Q.y -> motor.Q_ext")
    ri, rc = both(model_of(text))
    assert_same(ri, rc)
    assert np.ptp(rc["q"]) > 0.04 and np.ptp(rc["qdd"]) > 0.01     # it turns


@pytest.mark.slow
def test_breakpoints_of_a_delayed_jump_feeding_the_plant():
    text = """
    blocksim: 1
    blocks:
      src:   {type: sine, frequency: 7}
      clk:   {type: clock, period: 0.013}
      hold:  {type: samphold}
      delay: {type: time_delay, delay: 0.0071}
      integ: {type: integrator}
    links:
      - src.y -> hold.u
      - hold.y -> delay.u
      - delay.y -> integ.u
    events:
      - clk -> hold
    solver: {method: RK45, rtol: 1e-9, atol: 1e-12, final_time: 1}
    record: {on: clk, signals: {x: integ.y, d: delay.y}}
    """
    ri, rc = both(model_of(text))
    assert ri.stats.breakpoints > 50
    assert rc.stats.breakpoints == ri.stats.breakpoints
    assert_same(ri, rc, tol=1e-7, same_steps=False)


@pytest.mark.slow
def test_a_failure_keeps_what_was_computed():
    text = """
    blocksim: 1
    blocks:
      one:   {type: constant, value: 1}
      loop:  {type: sum, signs: "++"}
      integ: {type: integrator, initial: 1}
      sq:    {type: product, ops: "**"}
    links:
      - integ.y -> sq.u1
      - integ.y -> sq.u2
      - sq.y -> loop.u1
      - one.y -> loop.u2
      - loop.y -> integ.u
    solver: {method: RK4, step: 1e-3, final_time: 5}
    record: {signals: {x: integ.y}}
    """
    ri, rc = both(model_of(text))
    assert ri.status == rc.status == "failed"
    assert rc.t.size == ri.t.size > 100
    np.testing.assert_allclose(rc["x"], ri["x"], rtol=1e-9, equal_nan=True)
    assert str(rc.error) == str(ri.error)


def _counters(r):
    d = r.stats.as_dict()
    d.pop("wall_time")
    return d


ROBERTSON = ROOT / "diagrams" / "examples" / "robertson.yaml"


@pytest.mark.parametrize("method, diagram", [
    *((m, "plant") for m in codegen.METHODS), *((m, "robertson") for m in ("auto", "Radau",
                                                                          "BDF"))])
@pytest.mark.slow
def test_each_method_takes_the_same_steps_on_both_engines(method, diagram):
    """One name, one algorithm (docs/solvers.md): the interpreted engine runs the loop's own
    method as Python, the implicit kernels too, with the compiled engine's arithmetic, so both
    take the same steps, the same f evaluations, Jacobians and factorisations, and the values
    agree to rounding (measured: to the bit). On the plant (zero crossings, delays, 100 ticks
    in 1 s) and on Robertson (stiff: auto switches to Radau there)."""
    if diagram == "plant":
        m = model_of(PLANT.replace("METHOD", method).replace("final_time: 3", "final_time: 1")
                     + "record: {signals: {x: integ.y, y: lag.y, d: delay.y}}\n")
    else:
        m = blocksim.compile(blocksim.load(ROBERTSON), solver={"method": method})
    notes = []
    rc = simulate(m, engine="compiled", notice=notes.append)
    assert rc.ok and rc.solver["engine"] == "compiled" and notes == []
    ri = simulate(m, engine="interpreted")
    assert ri.ok and ri.solver["engine"] == "interpreted"
    assert _counters(ri) == _counters(rc)
    assert np.array_equal(ri.t, rc.t)
    for k in rc.keys():
        np.testing.assert_allclose(ri[k], rc[k], rtol=1e-12, atol=1e-15, err_msg=k)
    assert rc.solver["algorithm"] == ri.solver["algorithm"]
    if diagram == "plant":
        assert rc.stats.zero_crossings >= 3 and rc.stats.events == 100
    else:
        assert rc.stats.jacobians > 0
        assert rc.stats.method_switches == (1 if method == "auto" else 0)


@pytest.mark.parametrize("method", ["auto", "RK45", "DOP853", "Radau", "BDF"])
@pytest.mark.slow
def test_each_adaptive_method_agrees_with_scipys_to_the_tolerance(method):
    """The loop's own methods against scipy's, an independent implementation (scipy's
    classes; ODEPACK's LSODA for auto), on the interpreted engine, which alone runs them:
    equal to the tolerance, not to the digit."""
    text = (PLANT.replace("final_time: 3", "final_time: 1")
            + "record: {every: 0.01, signals: {x: integ.y}}\n")
    ref = "LSODA" if method == "auto" else f"scipy.{method}"
    rc = simulate(model_of(text.replace("METHOD", method)), engine="compiled")
    rs = simulate(model_of(text.replace("METHOD", ref)), engine="interpreted")
    assert rc.ok and rs.ok and rs.solver["method"] == ref
    assert np.array_equal(rc.t, rs.t)                  # the grid: times the code sets
    # rtol 1e-8, atol 1e-10 on |x| <= 0.3 with zero crossings and delays: measured on [0, 1]
    # 1.2e-8 (auto against LSODA), 8.5e-9 (BDF), 2.7e-12 (Radau), 9.4e-14 (RK45), 2.8e-16
    # (DOP853)
    assert np.abs(rc["x"] - rs["x"]).max() < 1e-6
    assert rc.stats.zero_crossings >= 3 and rs.stats.events == rc.stats.events == 100


def pyonly_diagram(folder: Path, name: str = "pyonly") -> Path:
    """A diagram whose plugin block (``<name>.py``, type ``twice_<name>``) numba cannot
    compile: its outputs are twice its input, through Python's json (in ``folder``)."""
    (folder / f"{name}.py").write_text(textwrap.dedent(f"""
        import json
        from blocksim.engine.block import Block
        class Twice(Block):
            type_name = "twice_{name}"
            def setup(self, p):
                self.add_input("u")
                self.add_output("y", size="u")
            @staticmethod
            def outputs(t, x, z, u, p, y):
                k = float(json.loads("2"))      # Python only: numba has no json
                for i in range(y.y.size):
                    y.y[i] = k * u.u[i]
    """))
    d = folder / "d.yaml"
    d.write_text(textwrap.dedent(f"""
        blocksim: 1
        plugins: [{name}.py]
        blocks:
          s: {{type: sine}}
          k: {{type: "{name}.py:Twice"}}
        links: [s.y -> k.u]
        solver: {{method: RK4, step: 0.01, final_time: 1}}
        record: {{signals: {{y: k.y, s: s.y}}}}
    """))
    return d


def test_a_block_numba_cannot_compile_is_refused_compiled_and_runs_interpreted_on_auto(
        tmp_path, monkeypatch):
    d = pyonly_diagram(tmp_path)
    model = blocksim.compile(blocksim.load(d))
    with pytest.raises(blocksim.DiagramError) as exc:      # (compiled: never silently not)
        simulate(model, engine="compiled")
    assert exc.value.problems[0].where.block == "k"
    assert "numba cannot compile outputs()" in str(exc.value) and "pyonly.py:" in str(exc.value)
    notes = []
    monkeypatch.setattr(simulate_mod, "auto_watch", lambda *a, **k: None)  # (auto: compiled)
    res = simulate(model, engine="auto", notice=notes.append)
    assert res.ok and res.solver["engine"] == "interpreted"
    assert len(notes) == 1 and "interpreted" in notes[0] and "pyonly.py" in notes[0], notes
    assert "block 'k'" in notes[0]
    np.testing.assert_allclose(res["y"], 2 * res["s"], rtol=0, atol=1e-15)


@pytest.mark.slow
def test_cache_is_keyed_by_structure_only(tmp_path, monkeypatch):
    base = ROOT / "diagrams" / "skeleton.yaml"
    m1 = blocksim.compile(blocksim.load(base), set={"f": 7}, solver={"method": "RK4"})
    m2 = blocksim.compile(blocksim.load(base), set={"T": 0.02}, solver={"method": "RK4"})
    m3 = blocksim.compile(blocksim.load(base), solver={"method": "RK45"})
    k1, k2, k3 = (codegen.generate(m).key for m in (m1, m2, m3))
    assert k1 == k2            # parameter values are data
    assert k1 == k3            # so is the solver method (a number the loop reads)
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    plan = codegen.generate(m1)
    codegen._LOADED.pop(plan.key, None)
    assert not codegen.is_cached(plan)
    r = simulate_compiled(m1, plan=plan)
    assert r.ok and (tmp_path / "kernels" / f"bsk_{plan.key}.py").exists()
    assert codegen.is_cached(plan)


@pytest.mark.parametrize("way", ["expression", "subsystem", "python"])
@pytest.mark.slow
def test_friction_three_ways_both_engines(tmp_path, way, monkeypatch):
    """The friction bench of test_friction_library (zero crossings of a Coulomb law written as
    an expression, a YAML subsystem, and the user plugin, written once)."""
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")   # (the plugin is outside the diagram folder)
    from test_friction_library import BENCH, THREE_WAYS
    plugins, law = THREE_WAYS[way]
    text = textwrap.dedent(BENCH.format(plugins=plugins, law=law))
    text = text.replace("solver: {", "solver: {method: RK45, ")
    f = tmp_path / "bench.yaml"
    f.write_text(text)
    m = blocksim.compile(blocksim.load(f))
    notes = []
    rc = simulate(m, engine="compiled", notice=notes.append)
    assert not notes and rc.solver["engine"] == "compiled"
    ri = simulate(m, engine="interpreted")
    assert ri.stats.zero_crossings >= 3
    assert_same(ri, rc, tol=1e-6, same_steps=False)


@pytest.mark.slow
def test_peers_benchmark_diagram_both_ways():
    m = blocksim.compile(blocksim.load(ROOT / "benchmarks" / "peers_diagram.yaml"),
                         solver={"final_time": 0.5})
    assert_same(*both(m))


def raiser_diagram(folder: Path, type_name: str = "raiser") -> Path:
    """A diagram whose plugin block raises past t = 0.5 (in ``folder``)."""
    (folder / "raiser.py").write_text(textwrap.dedent(f"""
        from blocksim.engine.block import Block

        class Raiser(Block):
            type_name = "{type_name}"
            def setup(self, p):
                self.add_input("u", size=1)
                self.add_output("y", size=1)
            @staticmethod
            def outputs(t, x, z, u, p, y):
                if t > 0.5:
                    raise ValueError("refuses")
                y.y[0] = u.u[0]
    """))
    d = folder / "d.yaml"
    d.write_text(textwrap.dedent(f"""
        blocksim: 1
        plugins: [raiser.py]
        blocks:
          s: {{type: sine}}
          r: {{type: {type_name}}}
          i: {{type: integrator}}
        links: [s.y -> r.u, r.y -> i.u]
        solver: {{method: RK4, step: 0.01, final_time: 1}}
        record: {{signals: {{y: i.y}}}}
    """))
    return d


@pytest.mark.slow
def test_a_block_that_raises_in_the_compiled_run_reruns_interpreted(tmp_path):
    """numba's exceptions name no block: the engine says so in one line and reruns the
    diagram on the interpreted engine, which names it."""
    d = raiser_diagram(tmp_path)
    notes = []
    res = simulate(blocksim.compile(blocksim.load(d)), engine="compiled", notice=notes.append)
    assert len(notes) == 1 and "refuses" in notes[0] and "interpreted" in notes[0]
    assert res.status == "failed" and res.error.block == "r" and "refuses" in str(res.error)
    assert res.t.size > 40 and res.t[-1] <= 0.51


def test_compiled_refuses_a_diagram_its_engine_cannot_run_and_auto_runs_it(monkeypatch):
    """A structure the compiled engine does not take (codegen.Unsupported): asked for
    ``compiled``, an error saying so (never a run on another engine without it); ``auto``
    runs it interpreted."""
    model = blocksim.compile(str(ROOT / "diagrams" / "skeleton.yaml"))
    real = simulate_mod.generate

    def generate(m, final_time=None, python=False, inline=True):
        if not python:
            raise codegen.Unsupported("a reason the compiled engine has")
        return real(m, final_time, python=python, inline=inline)
    monkeypatch.setattr(simulate_mod, "generate", generate)
    with pytest.raises(blocksim.DiagramError) as exc:
        simulate(model, engine="compiled")
    assert "cannot run this diagram: a reason the compiled engine has" in str(exc.value)
    assert "--engine interpreted" in str(exc.value)
    r = simulate(model, engine="auto")
    assert r.ok and r.solver["engine"] == "interpreted"

"""Validation: every problem a user can make is reported with its place and a clear message.

Each test reads a diagram with blocksim.loads(text, "d.yaml"), compiles it, and checks the
DiagramError's problems: file, line, block, port (engine.errors.Where) and the message.
"""
import textwrap

import numpy as np
import pytest

import blocksim
from blocksim.engine.block.api import Block
from blocksim.engine.compile.model import compile_diagram
from blocksim.engine.errors import DiagramError, Where
from blocksim.engine.compile.palette import default_registry
from blocksim.engine.simulate import simulate


def problems(text, registry=None, overrides=None):
    text = textwrap.dedent(text).lstrip("\n")
    with pytest.raises(DiagramError) as exc:
        d = blocksim.loads(text, path="d.yaml")
        if overrides:
            d = d.with_overrides(overrides)
        compile_diagram(d, registry)
    probs = exc.value.problems
    assert probs, "a DiagramError without problems"
    assert str(exc.value) == "\n".join(str(p) for p in probs)
    return probs


def one(text, **kw):
    probs = problems(text, **kw)
    assert len(probs) == 1, "\n".join(map(str, probs))
    return probs[0]


def compiles(text, registry=None):
    return compile_diagram(blocksim.loads(textwrap.dedent(text).lstrip("\n"), path="d.yaml"),
                           registry)


# ---- blocks and parameters -------------------------------------------------------------
def test_unknown_block_type_suggests_nearest():
    p = one("""
        blocksim: 1
        blocks:
          a: {type: gian}
        """)
    assert p.where == Where("d.yaml", 3, "a", None)
    assert p.message.startswith("unknown block type 'gian'; did you mean 'gain'")
    assert str(p).startswith("d.yaml:3: block 'a': unknown block type 'gian'")


def test_unknown_block_type_without_near_name():
    p = one("""
        blocksim: 1
        blocks:
          a: {type: qqqqqqqq}
        """)
    assert "unknown block type 'qqqqqqqq'" in p.message
    assert "blocksim blocks" in p.message and "did you mean" not in p.message


def test_unknown_parameter_suggests_and_lists():
    p = one("""
        blocksim: 1
        blocks:
          c:
            type: constant
            valeu: 1
          s: {type: scope}
        links:
          - c.y -> s.u
        """)
    assert p.where == Where("d.yaml", 5, "c", None)          # the parameter's own line
    assert "unknown parameter 'valeu' for type 'constant' (did you mean 'value'?)" \
        in p.message
    assert p.message.endswith("its parameters are: value")


def test_missing_required_parameter():
    p = one("""
        blocksim: 1
        blocks:
          clk: {type: clock}
        """)
    assert p.where == Where("d.yaml", 3, "clk", None)
    assert p.message.startswith("missing parameter 'period'")


@pytest.mark.parametrize("value, what", [
    ("fast", "got the text 'fast'"),
    ("'1 s'", "got the text '1 s'"),
])
def test_text_where_a_number_is_needed(value, what):
    p = one(f"""
        blocksim: 1
        blocks:
          clk:
            type: clock
            period: {value}
        """)
    assert p.where == Where("d.yaml", 5, "clk", None)
    assert p.message.startswith("parameter 'period' must be a number")
    assert what in p.message


def test_wrong_parameter_type():
    probs = problems("""
        blocksim: 1
        blocks:
          clk: {type: clock, period: [1, 2]}
          c:   {type: constant}
          i:   {type: integrator, limits: 2}
        links:
          - c.y -> i.u
        """)
    assert [(p.where.line, p.where.block) for p in probs] == [(3, "clk"), (5, "i")]
    assert probs[0].message == "parameter 'period': must be a number, got [1, 2]"
    assert probs[1].message == "parameter 'limits': must be true/false (or 1/0), got 2"


@pytest.mark.parametrize("block, param, value, msg", [
    ("time_delay", "delay", -1, "parameter 'delay' must be > 0, got -1"),
    ("time_delay", "delay", 0, "parameter 'delay' must be > 0, got 0"),
    ("clock", "period", 0, "parameter 'period' must be > 0, got 0"),
    ("clock", "period", -0.5, "parameter 'period' must be > 0, got -0.5"),
])
def test_out_of_range(block, param, value, msg):
    inputs = block == "time_delay"
    text = f"""
        blocksim: 1
        blocks:
          src: {{type: constant}}
          b:
            type: {block}
            {param}: {value}
        """ + ("""
        links:
          - src.y -> b.u
        """ if inputs else "")
    p = one(text)
    assert p.where == Where("d.yaml", 6, "b", None)
    assert p.message == msg


def test_block_setup_error_points_at_its_parameter():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          i:
            type: integrator
            limits: true
            upper: 0
            lower: 1
        links:
          - c.y -> i.u
        """)
    assert p.where == Where("d.yaml", 8, "i", None)
    assert "lower must be below upper" in p.message


# ---- links -----------------------------------------------------------------------------
def test_unknown_port_lists_the_ports():
    probs = problems("""
        blocksim: 1
        blocks:
          c: {type: constant}
          g: {type: gain}
          s: {type: scope}
        links:
          - c.y -> g.x
          - g.y -> s.u
        """)
    p = probs[0]
    assert p.where == Where("d.yaml", 7, "g", "x")
    assert p.message == "no input port 'x' on gain block; its input ports are: u"
    # (g.u is indeed left open)
    assert [q.where for q in probs[1:]] == [Where("d.yaml", 4, "g", "u")]


def test_unknown_output_port():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          g: {type: gain}
        links:
          - c.out -> g.u
        """)
    assert p.where == Where("d.yaml", 6, "c", "out")
    assert p.message == "no output port 'out' on constant block; its output ports are: y"


def test_unknown_block_in_a_link():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          gain1: {type: gain}
        links:
          - c.y -> gain2.u, gain1.u
        """)
    assert p.where.file == "d.yaml" and p.where.line == 6
    assert p.message == "'gain2.u': no block named 'gain2'; did you mean 'gain1'?"


def test_input_left_unconnected():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          s: {type: sum, signs: "++-"}
        links:
          - c.y -> s.u1, s.u3
        """)
    assert p.where == Where("d.yaml", 4, "s", "u2")
    assert p.message.startswith("input is not connected")
    assert "s.u2" in p.message


def test_input_driven_twice():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          d: {type: constant}
          g: {type: gain}
        links:
          - c.y -> g.u
          - d.y -> g.u
        """)
    assert p.where == Where("d.yaml", 8, "g", "u")
    assert p.message == "input driven twice: by d.y here and by c.y (line 7)"


def test_no_false_unconnected_input_after_a_source_problem():
    """A link whose source has its own problem does not also make its target 'unconnected'."""
    for src in ("{type: constantt}", "{type: constant, value: zz}"):
        p = one(f"""
            blocksim: 1
            blocks:
              c: {src}
              g: {{type: gain}}
              s: {{type: scope}}
            links:
              - c.y -> g.u
              - g.y -> s.u
            """)
        assert p.where.block == "c"
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          h: {type: samphold}
          s: {type: scope}
        links:
          - c.y -> h.u
          - h.y -> s.u
        events:
          - clk -> h
        """)
    assert p.message.startswith("'clk': no block named 'clk'")


def test_size_mismatch():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant, value: [1, 2, 3]}
          g: {type: gain, gain: [1, 2]}
          s: {type: scope}
        links:
          - c.y -> g.u
          - g.y -> s.u
        """)
    assert p.where == Where("d.yaml", 7, "g", "u")
    assert p.message == "size mismatch: c.y has size 3, the input expects 2"


def test_sizes_inherited_through_a_chain():
    m = compiles("""
        blocksim: 1
        blocks:
          c: {type: constant, value: [1, 2, 3]}
          g: {type: gain, gain: 2}
          i: {type: integrator}
          s: {type: scope}
        links:
          - c.y -> g.u
          - g.y -> i.u
          - i.y -> s.u
        """)
    assert m.n_x == 3 and m.n_sig == 9


# ---- algebraic loops -------------------------------------------------------------------
def test_algebraic_loop_prints_the_cycle():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          s: {type: sum}
          g: {type: gain, gain: 0.5}
        links:
          - c.y -> s.u1
          - g.y -> s.u2
          - s.y -> g.u
        """)
    assert p.where.file == "d.yaml" and p.where.block in ("s", "g")
    assert p.message.startswith("algebraic loop")
    cycle = p.message.split(": ", 1)[1].split(". ")[0]
    assert cycle in ("s.y -> g.u -> g.y -> s.u2 -> s.y", "g.y -> s.u2 -> s.y -> g.u -> g.y")


def test_two_loops_are_two_problems():
    probs = problems("""
        blocksim: 1
        blocks:
          a: {type: gain}
          b: {type: gain}
        links:
          - a.y -> a.u
          - b.y -> b.u
        """)
    assert sorted(p.where.block for p in probs) == ["a", "b"]
    assert all(p.message.startswith("algebraic loop") for p in probs)
    assert {p.message.split(": ", 1)[1].split(". ")[0] for p in probs} == \
        {"a.y -> a.u -> a.y", "b.y -> b.u -> b.y"}


@pytest.mark.parametrize("breaker, extra", [
    ("{type: integrator, initial: 1}", ""),
    ("{type: unit_delay, initial: 1}", "\n        events:\n          - clk -> brk"),
    ("{type: time_delay, delay: 0.1}", ""),
])
def test_loop_through_state_is_not_algebraic(breaker, extra):
    m = compiles(f"""
        blocksim: 1
        blocks:
          clk: {{type: clock, period: 0.1}}
          c:   {{type: constant}}
          s:   {{type: sum, signs: "+-"}}
          brk: {breaker}
        links:
          - c.y -> s.u1
          - brk.y -> s.u2
          - s.y -> brk.u{extra}
        solver: {{final_time: 0.5}}
        """)
    r = simulate(m, engine="interpreted")
    assert r.status == "ok"


class TwoOutputs(Block):
    """y_dep = 2u (direct feedthrough), y_nodep = t + 1 (no feedthrough)."""

    type_name = "test_two_outputs"

    def setup(self, p):
        self.add_input("u")
        self.add_output("y_dep", size=1, depends_on=("u",))
        self.add_output("y_nodep", size=1, depends_on=())
        self.time_dependent = True

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y_dep[0] = 2 * u.u[0]
        y.y_nodep[0] = t + 1.0


def registry_with(cls):
    reg = default_registry().copy()
    reg.add(cls)
    assert cls.type_name not in default_registry()       # the copy is separate
    return reg


def test_no_false_loop_with_per_output_feedthrough():
    reg = registry_with(TwoOutputs)
    text = """
        blocksim: 1
        blocks:
          a: {type: test_two_outputs}
          b: {type: gain, gain: 3}
        links:
          - a.y_nodep -> b.u
          - b.y -> a.u
        solver: {final_time: 1}
        record: [a.y_dep, a.y_nodep]
        """
    m = compiles(text, reg)
    # a is evaluated in two calls: y_nodep first, y_dep after b
    assert [(c.block, c.ports) for c in m.calls] == [(0, (1,)), (1, (0,)), (0, (0,))]
    r = simulate(m, engine="interpreted")
    assert np.array_equal(r["a.y_nodep"], r.t + 1)
    assert np.array_equal(r["a.y_dep"], 6 * (r.t + 1))
    # wired through the feedthrough output it is a loop
    p = one(text.replace("a.y_nodep -> b.u", "a.y_dep -> b.u"), registry=reg)
    assert "a.y_dep -> b.u -> b.y -> a.u -> a.y_dep" in p.message


# ---- file level ------------------------------------------------------------------------
def test_duplicate_block_names():
    p = one("""
        blocksim: 1
        blocks:
          a: {type: constant}
          b: {type: constant}
          a: {type: gain}
        """)
    assert p.where == Where("d.yaml", 5, None, None)
    assert p.message == "duplicate key 'a' (first defined at line 3)"


def test_yaml_syntax_error_has_a_line():
    p = one("""
        blocksim: 1
        blocks:
          a: {type: constant
          b: {type: gain}
        """)
    assert p.where.file == "d.yaml" and p.where.line in (3, 4)
    assert p.message.startswith("YAML syntax error")


def test_missing_format_version():
    p = one("""
        blocks:
          a: {type: constant}
        """)
    assert p.where == Where("d.yaml", 1)
    assert p.message == "missing format version: add 'blocksim: 1' at the top"


def test_unsupported_format_version():
    p = one("""
        blocksim: 2
        blocks: {}
        """)
    assert p.where.line == 1 and "format version 2 is not supported" in p.message


def test_unknown_section():
    p = one("""
        blocksim: 1
        blocks: {}
        solvr: {method: RK45}
        """)
    assert p.where == Where("d.yaml", 3)
    assert p.message.startswith("unknown section 'solvr' (did you mean 'solver'?)")
    assert "sections are: blocksim, title" in p.message


def test_unknown_solver_method():
    p = one("""
        blocksim: 1
        blocks: {}
        solver:
          rtol: 1e-6
          method: RK23
        """)
    assert p.where == Where("d.yaml", 5)
    assert p.message == ("unknown solver method 'RK23'; choose one of auto, RK45, DOP853, "
                         "Radau, BDF, RK4, RK8, LSODA, scipy.RK45, scipy.DOP853, scipy.Radau, "
                         "scipy.BDF")


def test_solver_method_case_insensitive():
    m = compiles("""
        blocksim: 1
        blocks: {}
        solver: {method: rk45}
        """)
    assert m.solver["method"] == "RK45"


@pytest.mark.parametrize("given, method", [("AUTO", "auto"), ("lsoda", "LSODA"),
                                           ("scipy.LSODA", "LSODA"),
                                           ("SciPy.radau", "scipy.Radau")])
def test_solver_method_names_and_their_one_alias(given, method):
    m = compiles(f"""
        blocksim: 1
        blocks: {{}}
        solver: {{method: {given}}}
        """)
    assert m.solver["method"] == method


def test_bad_solver_settings():
    probs = problems("""
        blocksim: 1
        blocks: {}
        solver:
          rtol: 0
          max_step: -1
          final_time: 0
        """)
    assert [(p.where.line, p.message) for p in probs] == [
        (4, "solver setting 'rtol' must be > 0, got 0"),
        (5, "solver setting 'max_step' must be > 0, got -1"),
        (6, "final_time (0) must be after start_time (0)")]


def test_context_cycle():
    p = one("""
        blocksim: 1
        context:
          a: b + 1
          b: 2 * a
        blocks: {}
        """)
    assert p.where.file == "d.yaml" and p.where.line in (3, 4)
    assert p.message.startswith("context entries refer to each other in a circle: ")
    assert p.message.split(": ", 1)[1] in ("a -> b -> a", "b -> a -> b")


def test_context_error_is_reported_once():
    """A failing context entry is one problem, not also 'unknown name' where it is used."""
    p = one("""
        blocksim: 1
        context:
          a: 1/0
          b: a + 1
        blocks:
          c: {type: constant, value: b}
        """)
    assert p.where == Where("d.yaml", 3)
    assert p.message == "context 'a': cannot evaluate: float division by zero"


def test_context_values_reach_parameters():
    m = compiles("""
        blocksim: 1
        context:
          f: 5
          w: 2*pi*f
        blocks:
          s: {type: sine, frequency: w}
        """)
    assert m.block("s").params.frequency[0] == pytest.approx(2 * np.pi * 5, abs=0)
    assert m.context["w"] == 2 * np.pi * 5


def test_unknown_set_name():
    p = one("""
        blocksim: 1
        context:
          gain_k: 1
        blocks:
          a: {type: constant, value: gain_k}
        """, overrides={"gain_kk": 2})
    assert p.where == Where("d.yaml")
    assert p.message == ("--set gain_kk=2: no context entry 'gain_kk' (did you mean "
                         "'gain_k'?); the context has: gain_k")


def test_set_override_is_used_and_checked():
    text = textwrap.dedent("""
        blocksim: 1
        context:
          T: 0.1
        blocks:
          clk: {type: clock, period: T}
        """)
    d = blocksim.loads(text, path="d.yaml")
    assert compile_diagram(d.with_overrides({"T": 0.25})).block("clk").params.period == 0.25
    assert compile_diagram(d).block("clk").params.period == 0.1     # d is unchanged
    with pytest.raises(DiagramError) as exc:
        compile_diagram(d.with_overrides({"T": -1}))
    assert exc.value.problems[0].message == ("parameter 'period' must be > 0, got -1 (the "
                                             "value of --set T=-1; line 6 reads period: T)")
    assert exc.value.problems[0].where == Where("d.yaml", None, "clk")


def test_event_input_not_activated():
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
          h: {type: samphold}
          s: {type: scope}
        links:
          - c.y -> h.u
          - h.y -> s.u
        """)
    assert p.where == Where("d.yaml", 4, "h", "in")
    assert p.message.startswith("event input 'in' is not activated")


def test_unknown_event_port():
    p = one("""
        blocksim: 1
        blocks:
          clk: {type: clock, period: 1}
          c: {type: constant}
          h: {type: samphold}
        links:
          - c.y -> h.u
        events:
          - clk.tick -> h
        """)
    assert p.where == Where("d.yaml", 9, "clk", "tick")
    assert p.message == ("no event output port 'tick' on clock block; its event output ports "
                         "are: out")


def test_record_problems():
    probs = problems("""
        blocksim: 1
        blocks:
          c: {type: constant}
        record:
          signals: {y: cc.y, z: c.w}
        """)
    assert [(p.where.line, p.where.block, p.where.port) for p in probs] == \
        [(5, None, None), (5, "c", "w")]
    assert probs[0].message == "'cc.y': no block named 'cc'; did you mean 'c'?"
    p = one("""
        blocksim: 1
        blocks:
          c: {type: constant}
        record:
          on: clk
          signals: {y: c.y}
        """)
    assert p.message == "record: 'on: clk' must name a clock block"


def test_several_problems_at_once():
    probs = problems("""
        blocksim: 1
        blocks:
          a:   {type: gian}
          clk: {type: clock, period: 0}
          g:   {type: gain}
          d:   {type: time_delay, delay: -2}
        links:
          - a.y -> d.u
        """)
    got = [(p.where.line, p.where.block, p.where.port) for p in probs]
    assert got == [(3, "a", None), (4, "clk", None), (6, "d", None), (5, "g", "u")]
    assert "unknown block type 'gian'" in probs[0].message
    assert "'period' must be > 0" in probs[1].message
    assert "'delay' must be > 0" in probs[2].message
    assert "not connected" in probs[3].message


def test_load_reports_several_shape_problems_at_once():
    with pytest.raises(DiagramError) as exc:
        blocksim.loads(textwrap.dedent("""
            blocksim: 1
            blokcs: {}
            blocks:
              1a: {type: constant}
            links:
              - a.y => b.u
            solver: {methd: RK45}
            """).lstrip("\n"), path="d.yaml")
    msgs = [(p.where.line, p.message.split(" (")[0].split(";")[0]) for p in exc.value.problems]
    assert msgs == [(2, "unknown section 'blokcs'"),
                    (4, "block name '1a' is not a valid name"),
                    (6, "link 'a.y => b.u' must read 'block.port -> block.port'"),
                    (7, "unknown solver setting 'methd'")]


def test_missing_file():
    with pytest.raises(DiagramError) as exc:
        blocksim.load("/nonexistent/dir/d.yaml")
    assert exc.value.problems[0].where.file == "/nonexistent/dir/d.yaml"
    assert "cannot read the file" in exc.value.problems[0].message


@pytest.mark.parametrize("param", [
    dict(kind="float"), dict(kind="float", min=0.0), dict(kind="float", min=0.0, strict=True),
    dict(kind="float", max=1.0), dict(kind="float", max=1.0, strict=True),
    dict(kind="float", min=-1.0, max=1.0, finite=False), dict(kind="int", min=1)])
def test_a_scalars_check_is_the_arrays(param):
    """check_value takes a Python float or int without numpy (a study's rebinding checks
    every rebuilt block's parameters); its verdict and text are the array path's, here
    compared on the bounds, on either side of them, and on NaN and infinities."""
    from blocksim.engine.block.api import Param
    p = Param("x", **param)
    values = [0.0, -0.0, 1.0, -1.0, 0.5, 2.0, -2.0, 5e-324, 1e308, float("nan"),
              float("inf"), float("-inf"), 0, 1, -1, 3]
    for v in values:
        want = p.check_value(np.array([v], dtype=float))
        got = p.check_value(v)
        if want is None:
            assert got is None, v
        else:   # (the texts name the value: the array's repr, the scalar's own)
            assert got is not None and got.split(", got")[0] == want.split(", got")[0], v
            assert (f"got {v:g}" if isinstance(v, float) else f"got {v!r}") in got
    assert sum(p.check_value(v) is not None for v in values) >= 3

"""Math blocks: product, mathfn, expression, mux, demux (unit and end to end)."""
import math

import numpy as np
import pytest

import blocksim
from blocksim.blocks.math_ops import Demux, Expression, MathFunction, Mux, Product
from blocksim.engine.testing import instantiate
from blocksim.engine.errors import DiagramError, ParameterError


make = instantiate   # a block from parameter values, port sizes set (engine.testing)


def out(blk, p, *u, t=0.0, z=None):
    z = np.zeros(0) if z is None else np.asarray(z, dtype=float)
    return blk.outputs(t, np.zeros(0), z, tuple(np.atleast_1d(np.asarray(v, float)) for v in u),
                       p)


def diagram(blocks, links, solver="{final_time: 1}", record="{}"):
    return blocksim.loads(f"blocksim: 1\nblocks:\n{blocks}\nlinks: {links}\n"
                          f"solver: {solver}\nrecord: {record}\n")


# ---- product -------------------------------------------------------------------------------
def test_product_multiplies_and_divides_elementwise():
    blk, p = make(Product, {"u1": 2, "u2": 2, "y": 2}, ops="*/")
    assert [i.name for i in blk.inputs] == ["u1", "u2"]
    (y,) = out(blk, p, [2.0, 3.0], [4.0, 8.0])
    assert np.array_equal(y, [0.5, 0.375])
    blk, p = make(Product, {"u1": 1, "u2": 3, "u3": 3, "y": 3}, ops=[1, -1, 1])
    (y,) = out(blk, p, [2.0], [4.0, 8.0, -1.0], [1.0, 2.0, 3.0])
    assert np.array_equal(y, [0.5, 0.5, -6.0])          # size-1 u1 broadcast
    blk, p = make(Product, {"u1": 1, "u2": 1, "u3": 1, "y": 1}, ops=3)
    assert len(blk.inputs) == 3
    assert out(blk, p, 2.0, 3.0, 5.0)[0][0] == 30.0


def test_product_with_one_input_multiplies_its_elements():
    blk, p = make(Product, {"u1": 3, "y": 1}, ops=1)
    assert out(blk, p, [2.0, 3.0, 4.0])[0].tolist() == [24.0]
    blk, p = make(Product, {"u1": 3, "y": 1}, ops="/")
    assert out(blk, p, [2.0, 3.0, 4.0])[0].tolist() == [1 / 24]


@pytest.mark.parametrize("ops", ["*+", [1, 2], [], "x"])
def test_product_bad_ops(ops):
    with pytest.raises(ParameterError) as e:
        make(Product, ops=ops)
    assert e.value.param == "ops"


def test_product_bad_ops_in_a_diagram_names_the_parameter():
    d = diagram("  a: {type: constant, value: 2}\n  p: {type: product, ops: '*%'}",
                "[a.y -> p.u1, a.y -> p.u2]")
    with pytest.raises(DiagramError, match=r"parameter 'ops'.*\*.*/"):
        blocksim.run(d)


def test_product_end_to_end():
    d = diagram("  a: {type: constant, value: [2, 3]}\n  b: {type: sine, frequency: 1, bias: 2}\n"
                "  p: {type: product, ops: '/*'}",
                "[a.y -> p.u1, b.y -> p.u2]",
                record="{every: 0.25, signals: {y: p.y}}")
    r = blocksim.run(d)
    s = np.sin(r.t) + 2
    assert np.allclose(r["y"], np.c_[s / 2, s / 3], rtol=1e-14, atol=0)


# ---- mathfn --------------------------------------------------------------------------------
REFERENCE = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "log10": math.log10, "sqrt": math.sqrt,
    "abs": abs, "sign": lambda v: math.copysign(1.0, v) if v else 0.0,
    "square": lambda v: v * v, "floor": math.floor, "ceil": math.ceil,
}


@pytest.mark.parametrize("fn", sorted(REFERENCE))
def test_mathfn_matches_the_math_module(fn):
    u = np.array([0.3, 0.75, -0.4, 0.0]) if fn not in ("log", "log10", "sqrt") else \
        np.array([0.3, 0.75, 2.5, 1.0])
    blk, p = make(MathFunction, {"u": 4, "y": 4}, function=fn, zero_crossing=False)
    (y,) = out(blk, p, u)
    assert np.allclose(y, [REFERENCE[fn](v) for v in u], rtol=1e-15, atol=0)
    assert blk.n_zero_crossings == 0


def test_mathfn_abs_and_sign_with_zero_crossing_use_frozen_modes():
    blk, p = make(MathFunction, {"u": 3, "y": 3}, function="abs")
    assert blk.n_zero_crossings == 3
    z = blk.initial_discrete_state(p)
    u = (np.array([-2.0, 0.0, 3.0]),)
    z = blk.select_modes(0.0, np.zeros(0), z, u, p, None)
    assert z.tolist() == [-1.0, 1.0, 1.0]                  # 0 counts as positive
    assert np.array_equal(blk.zero_crossings(0.0, np.zeros(0), z, u, p), u[0])
    # frozen: a small overshoot past 0 inside a step keeps the branch (y = mode * u)
    (y,) = blk.outputs(0.0, np.zeros(0), z, (np.array([0.1, -0.1, 3.0]),), p)
    assert y.tolist() == [-0.1, -0.1, 3.0]
    z2 = blk.select_modes(0.0, np.zeros(0), z, u, p, np.array([1, 0, -1]))
    assert z2.tolist() == [1.0, 1.0, -1.0]
    blk, p = make(MathFunction, {"u": 2, "y": 2}, function="sign")
    (y,) = blk.outputs(0.0, np.zeros(0), np.array([-1.0, 1.0]), (np.array([0.5, 0.0]),), p)
    assert y.tolist() == [-1.0, 1.0]


def test_mathfn_unknown_function_is_a_diagram_error():
    d = diagram("  a: {type: constant, value: 2}\n  f: {type: mathfn, function: sinus}",
                "[a.y -> f.u]")
    with pytest.raises(DiagramError, match="parameter 'function'.*'sin'"):
        blocksim.run(d)


@pytest.mark.parametrize("zc", [True, False])
def test_mathfn_abs_of_sine_integrated(zc):
    d = diagram("  s: {type: sine, frequency: 1}\n"
                f"  f: {{type: mathfn, function: abs, zero_crossing: {str(zc).lower()}}}\n"
                "  i: {type: integrator}",
                "[s.y -> f.u, f.y -> i.u]", solver="{rtol: 1e-10, atol: 1e-12, final_time: 10}",
                record="{every: 0.5, signals: {i: i.y}}")
    r = blocksim.run(d)
    t = r.t
    k = np.floor(t / np.pi)
    exact = 2 * k + 1 - np.cos(t - k * np.pi)
    if zc:
        assert r.stats.zero_crossings == 3                 # at pi, 2 pi, 3 pi
        assert np.abs(r["i"] - exact).max() < 1e-7
    else:
        assert r.stats.zero_crossings == 0
        assert np.abs(r["i"] - exact).max() < 1e-5


# ---- expression ----------------------------------------------------------------------------
def test_expression_evaluates_inputs_and_context():
    blk, p = make(Expression, {"u1": 1, "u2": 1, "y": 1}, context={"k": 0.5, "v": [1.0, 2.0]},
                  inputs=2, expr="u1 * sin(u2) + k * v[1]")
    assert [i.name for i in blk.inputs] == ["u1", "u2"]
    assert blk.check_sizes() is None
    (y,) = out(blk, p, 3.0, 0.7)
    assert y[0] == pytest.approx(3 * math.sin(0.7) + 1.0, rel=1e-15)
    assert blk.n_zero_crossings == 0


def test_expression_vector_inputs_and_output_size():
    blk, p = make(Expression, {"u1": 3, "y": 3}, expr="2 * u1 + u1[0]", size=3)
    assert blk.check_sizes() is None
    (y,) = out(blk, p, [1.0, 2.0, 3.0])
    assert y.tolist() == [3.0, 5.0, 7.0]
    blk, p = make(Expression, {"u1": 3, "y": 1}, expr="2 * u1")
    assert "set the parameter 'size'" in blk.check_sizes()


def test_expression_zero_crossing_surfaces_and_modes():
    blk, p = make(Expression, {"u1": 1, "u2": 1, "y": 1}, inputs=2,
                  expr="abs(u1) if u2 > 1 else 0", zero_crossing=True)
    assert blk.n_zero_crossings == 2                      # abs, and the comparison
    z = blk.initial_discrete_state(p)
    assert z.tolist() == [1.0, 1.0]
    u = (np.array([-3.0]), np.array([1.0]))               # u2 - 1 == 0 -> mode +1
    z = blk.select_modes(0.0, np.zeros(0), z, u, p, None)
    assert sorted(z.tolist()) == [-1.0, 1.0]
    s = blk.zero_crossings(0.0, np.zeros(0), z, u, p)
    assert sorted(s.tolist()) == [-3.0, 0.0]
    assert out(blk, p, -3.0, 1.0, z=z)[0][0] == 3.0       # frozen u2 > 1 branch taken
    # frozen modes: u1 overshoots to +0.5 while its abs-mode still says negative
    i_abs = int(np.argmin(np.abs(s + 3.0)))
    assert out(blk, p, 0.5, 5.0, z=z)[0][0] == -0.5
    crossed = np.zeros(2, dtype=int)
    crossed[i_abs] = 1
    z2 = blk.select_modes(0.0, np.zeros(0), z, (np.array([0.0]), np.array([5.0])), p, crossed)
    assert z2[i_abs] == 1.0 and z2[1 - i_abs] == z[1 - i_abs]


def test_expression_zero_crossing_needs_scalar_surfaces():
    blk, p = make(Expression, {"u1": 2, "y": 2}, expr="abs(u1)", size=2, zero_crossing=True)
    assert "scalars" in blk.check_sizes()
    blk, p = make(Expression, {"u1": 2, "y": 1}, expr="abs(u1[1])", zero_crossing=True)
    assert blk.check_sizes() is None


def test_expression_errors_name_the_parameter():
    with pytest.raises(ParameterError) as e:
        make(Expression, expr="u1 + u2")                   # only one input
    assert e.value.param == "expr" and "u2" in str(e.value)
    d = diagram("  a: {type: constant, value: 2}\n  e: {type: expression, expr: '__import__(1)'}",
                "[a.y -> e.u1]")
    with pytest.raises(DiagramError, match="parameter 'expr'"):
        blocksim.run(d)


@pytest.mark.parametrize("text", ["abs(u1)", "u1 if u1 > 0 else -u1", "max(u1, -u1)"])
def test_expression_abs_of_sine_integrated_with_zero_crossing(text):
    d = diagram("  s: {type: sine, frequency: 1}\n"
                f"  e: {{type: expression, expr: '{text}', zero_crossing: true}}\n"
                "  i: {type: integrator}",
                "[s.y -> e.u1, e.y -> i.u]", solver="{rtol: 1e-10, atol: 1e-12, final_time: 10}",
                record="{every: 0.5, signals: {i: i.y}}")
    r = blocksim.run(d)
    t = r.t
    k = np.floor(t / np.pi)
    exact = 2 * k + 1 - np.cos(t - k * np.pi)
    assert r.stats.zero_crossings == 3
    assert np.abs(r["i"] - exact).max() < 1e-7


# ---- mux / demux ---------------------------------------------------------------------------
def test_mux_concatenates():
    blk, p = make(Mux, {"u1": 2, "u2": 1, "u3": 3}, sizes=[2, 1, 3])
    assert [i.size for i in blk.inputs] == [2, 1, 3]
    assert blk.outputs_[0].size({"u1": 2, "u2": 1, "u3": 3}) == 6
    (y,) = out(blk, p, [1, 2], [3], [4, 5, 6])
    assert y.tolist() == [1, 2, 3, 4, 5, 6]
    blk, p = make(Mux, sizes=3)
    assert [i.size for i in blk.inputs] == [None, None, None]
    assert blk.outputs_[0].size({"u1": 2, "u2": None, "u3": 1}) is None


def test_demux_splits():
    blk, p = make(Demux, {"u": 5, "y1": 2, "y2": 3}, sizes=[2, 3])
    assert blk.inputs[0].size == 5
    y1, y2 = out(blk, p, [1, 2, 3, 4, 5])
    assert y1.tolist() == [1, 2] and y2.tolist() == [3, 4, 5]
    blk, p = make(Demux, {"u": 6, "y1": 2, "y2": 2, "y3": 2}, sizes=3)
    assert blk.outputs_[0].size({"u": 6}) == 2
    assert blk.check_sizes() is None
    assert [v.tolist() for v in out(blk, p, [1, 2, 3, 4, 5, 6])] == [[1, 2], [3, 4], [5, 6]]
    blk.sizes = {"u": 5}
    assert "3 equal parts" in blk.check_sizes()


def test_mux_demux_round_trip():
    d = diagram("  n: {type: constant, value: [1, 2, 3]}\n  s: {type: sine, frequency: 2}\n"
                "  t: {type: time}\n"
                "  m: {type: mux, sizes: [3, -1, 1]}\n  d: {type: demux, sizes: [1, 3, 1]}\n"
                "  m2: {type: mux, sizes: 2}\n  d2: {type: demux, sizes: 2}",
                "[n.y -> m.u1, s.y -> m.u2, t.y -> m.u3, m.y -> d.u, d.y1 -> m2.u1,"
                " d.y2 -> m2.u2, m2.y -> d2.u]",
                record="{every: 0.1, signals: {m: m.y, a: d.y1, b: d.y2, c: d.y3, "
                       "e: d2.y1, f: d2.y2}}")
    r = blocksim.run(d)
    t = r.t
    assert r["m"].shape == (t.size, 5)
    assert np.array_equal(r["m"], np.c_[np.ones_like(t), 2 + 0 * t, 3 + 0 * t, np.sin(2 * t), t])
    assert np.array_equal(r["a"], np.ones_like(t))
    assert np.array_equal(r["b"], np.c_[2 + 0 * t, 3 + 0 * t, np.sin(2 * t)])
    assert np.array_equal(r["c"], t)
    assert np.array_equal(r["e"], np.c_[np.ones_like(t), 2 + 0 * t])
    assert np.array_equal(r["f"], np.c_[3 + 0 * t, np.sin(2 * t)])


def test_mux_demux_size_errors():
    d = diagram("  n: {type: constant, value: [1, 2, 3]}\n  d: {type: demux, sizes: 2}",
                "[n.y -> d.u]")
    with pytest.raises(DiagramError, match="2 equal parts"):
        blocksim.run(d)
    d = diagram("  n: {type: constant, value: [1, 2, 3]}\n  m: {type: mux, sizes: [2, 2]}",
                "[n.y -> m.u1, n.y -> m.u2]")
    with pytest.raises(DiagramError, match="size mismatch"):
        blocksim.run(d)
    d = diagram("  n: {type: constant, value: [1, 2, 3]}\n  m: {type: mux, sizes: [2, 0]}",
                "[n.y -> m.u1, n.y -> m.u2]")
    with pytest.raises(DiagramError, match="parameter 'sizes'"):
        blocksim.run(d)

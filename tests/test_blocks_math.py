"""Math blocks: gain, sum, product, mathfn, expression, mux, demux (unit and end to end)."""
import math

import numpy as np
import pytest

import blocksim
from blocksim.blocks.math_ops import Demux, Expression, Gain, MathFunction, Mux, Product, Sum
from blocksim.engine.testing import (call_outputs, call_select_modes, call_zero_crossings,
                                     function, instantiate, numbers)
from blocksim.engine.errors import DiagramError, ParameterError


make = instantiate   # a block from parameter values, port sizes set (engine.testing)
#: every closed-form test runs the block's one implementation both ways: as Python (the
#: interpreted engine) and compiled by numba with bounds checks (the compiled engine)
BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def out(blk, p, *u, t=0.0, z=None, compiled=False):
    return call_outputs(blk, p, *u, t=t, z=z, compiled=compiled)


def diagram(blocks, links, solver="{final_time: 1}", record="{}"):
    return blocksim.loads(f"blocksim: 1\nblocks:\n{blocks}\nlinks: {links}\n"
                          f"solver: {solver}\nrecord: {record}\n")


# ---- gain ----------------------------------------------------------------------------------
@BOTH
@pytest.mark.parametrize("gain, u, expected", [
    (2.5, [1.0], [2.5]),
    (-1.5, [1.0, -2.0, 0.5, 4.0], [-1.5, 3.0, -0.75, -6.0]),           # a scalar on a vector
    ([1.0, -2.0, 3.0], [2.0, 0.5, -1.0], [2.0, -1.0, -3.0]),           # element-wise
    ([[1.0, -2.0, 3.0]], [2.0, 0.5, -1.0], [2.0, -1.0, -3.0]),         # one row: element-wise
    ([[1.0, 2.0, 3.0], [-4.0, 5.0, 0.5]], [1.0, -2.0, 4.0], [9.0, -12.0]),   # y = K u
    ([[1.0], [-2.0], [3.0]], [2.0], [2.0, -4.0, 6.0]),
    ([[0.5, -1.0], [2.0, 0.25]], [4.0, 2.0], [0.0, 8.5]),
])
def test_gain(gain, u, expected, compiled):
    blk, p = make(Gain, {"u": len(u), "y": len(expected)}, gain=gain)
    (y,) = out(blk, p, u, compiled=compiled)
    assert y.tolist() == expected


@BOTH
def test_a_one_row_gain_with_multiply_is_a_row_times_the_input(compiled):
    """Xcos's GAINBLK [1 -2 3] is a 1 x 3 matrix: y = K u, one output."""
    blk, p = make(Gain, {"u": 3, "y": 1}, gain=[[1.0, -2.0, 3.0]], multiply=True)
    (y,) = out(blk, p, [2.0, 0.5, -1.0], compiled=compiled)
    assert y.tolist() == [2.0 - 1.0 - 3.0]


# ---- sum -----------------------------------------------------------------------------------
@BOTH
@pytest.mark.parametrize("signs, u, expected", [
    ("+-", ([1.0, 2.0, 3.0], [0.5]), [0.5, 1.5, 2.5]),                # size 1 broadcast
    ("+-+", ([1.0, 2.0], [3.0, 5.0], [0.25, 0.5]), [-1.75, -2.5]),
    ([1, -1], ([2.0], [1.0, 2.0, 3.0, 4.0]), [1.0, 0.0, -1.0, -2.0]),
    ("-", ([1.0, -2.0, 3.0],), [-1.0, 2.0, -3.0]),
    ("--", ([1.0], [2.0]), [-3.0]),
    ("+ - + -", ([1.0], [1.0, 2.0], [10.0], [0.5, 0.25]), [9.5, 8.75]),
])
def test_sum(signs, u, expected, compiled):
    sizes = {f"u{i + 1}": len(v) for i, v in enumerate(u)}
    blk, p = make(Sum, {**sizes, "y": len(expected)}, signs=signs)
    assert [i.name for i in blk.inputs] == list(sizes)
    (y,) = out(blk, p, *u, compiled=compiled)
    assert y.tolist() == expected


def test_sum_bad_signs():
    with pytest.raises(ParameterError) as e:
        make(Sum, signs="+*")
    assert e.value.param == "signs"


# ---- product -------------------------------------------------------------------------------
@BOTH
def test_product_multiplies_and_divides_elementwise(compiled):
    blk, p = make(Product, {"u1": 2, "u2": 2, "y": 2}, ops="*/")
    assert [i.name for i in blk.inputs] == ["u1", "u2"]
    (y,) = out(blk, p, [2.0, 3.0], [4.0, 8.0], compiled=compiled)
    assert np.array_equal(y, [0.5, 0.375])
    blk, p = make(Product, {"u1": 1, "u2": 3, "u3": 3, "y": 3}, ops=[1, -1, 1])
    (y,) = out(blk, p, [2.0], [4.0, 8.0, -1.0], [1.0, 2.0, 3.0], compiled=compiled)
    assert np.array_equal(y, [0.5, 0.5, -6.0])          # size-1 u1 broadcast
    blk, p = make(Product, {"u1": 1, "u2": 1, "u3": 1, "y": 1}, ops=3)
    assert len(blk.inputs) == 3
    assert out(blk, p, 2.0, 3.0, 5.0, compiled=compiled)[0][0] == 30.0
    blk, p = make(Product, {"u1": 1, "u2": 2, "y": 2}, ops="/*")   # 1 / u1 first
    assert out(blk, p, [4.0], [2.0, -6.0], compiled=compiled)[0].tolist() == [0.5, -1.5]
    blk, p = make(Product, {"u1": 2, "u2": 2, "y": 2}, ops="//")
    assert out(blk, p, [4.0, 1.0], [2.0, -0.5], compiled=compiled)[0].tolist() == [0.125,
                                                                                   -2.0]


@BOTH
def test_product_with_one_input_multiplies_its_elements(compiled):
    blk, p = make(Product, {"u1": 3, "y": 1}, ops=1)
    assert out(blk, p, [2.0, 3.0, 4.0], compiled=compiled)[0].tolist() == [24.0]
    blk, p = make(Product, {"u1": 3, "y": 1}, ops="/")
    assert out(blk, p, [2.0, 3.0, 4.0], compiled=compiled)[0].tolist() == [1 / 24]


@BOTH
def test_product_division_by_zero_gives_inf_or_nan_as_numpy(compiled):
    # numpy's semantics in both runs (the compiled default would raise ZeroDivisionError)
    with np.errstate(divide="ignore", invalid="ignore"):
        blk, p = make(Product, {"u1": 3, "u2": 3, "y": 3}, ops="*/")
        (y,) = out(blk, p, [1.0, -2.0, 0.0], [0.0, 0.0, 0.0], compiled=compiled)
        assert y[0] == np.inf and y[1] == -np.inf and np.isnan(y[2])
        blk, p = make(Product, {"u1": 2, "u2": 2, "y": 2}, ops="/*")
        assert out(blk, p, [0.0, -0.0], [1.0, 1.0], compiled=compiled)[0].tolist() == \
            [np.inf, -np.inf]
        blk, p = make(Product, {"u1": 2, "y": 1}, ops="/")
        assert out(blk, p, [3.0, 0.0], compiled=compiled)[0].tolist() == [np.inf]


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


@BOTH
@pytest.mark.parametrize("fn", sorted(REFERENCE))
def test_mathfn_matches_the_math_module(fn, compiled):
    u = np.array([0.3, 0.75, -0.4, 0.0]) if fn not in ("log", "log10", "sqrt") else \
        np.array([0.3, 0.75, 2.5, 1.0])
    blk, p = make(MathFunction, {"u": 4, "y": 4}, function=fn, zero_crossing=False)
    (y,) = out(blk, p, u, compiled=compiled)
    assert np.allclose(y, [REFERENCE[fn](v) for v in u], rtol=1e-15, atol=0)
    assert blk.n_zero_crossings == 0


@BOTH
@pytest.mark.parametrize("fn, u, expected", [
    ("log", [-1.0, 0.0], [np.nan, -np.inf]),
    ("log10", [-2.0, 0.0], [np.nan, -np.inf]),
    ("sqrt", [-1.0, 4.0], [np.nan, 2.0]),
    ("asin", [2.0, 1.0], [np.nan, math.pi / 2]),
    ("acos", [-1.5, 1.0], [np.nan, 0.0]),
    ("exp", [1000.0, -1000.0], [np.inf, 0.0]),
    ("cosh", [1000.0, 0.0], [np.inf, 1.0]),
    ("sinh", [-1000.0, 0.0], [-np.inf, 0.0]),
    ("sign", [-0.0, -3.0], [0.0, -1.0]),
    ("floor", [-1.5, 2.0], [-2.0, 2.0]),
    ("ceil", [-1.5, 2.25], [-1.0, 3.0]),
])
def test_mathfn_outside_the_domain_gives_nan_or_inf(fn, u, expected, compiled):
    # numpy's values in both runs (Python's math would raise): the engine then stops the run
    # with the block's name
    blk, p = make(MathFunction, {"u": 2, "y": 2}, function=fn, zero_crossing=False)
    with np.errstate(all="ignore"):
        (y,) = out(blk, p, u, compiled=compiled)
    assert np.array_equal(y, expected, equal_nan=True)


@BOTH
def test_mathfn_abs_and_sign_with_zero_crossing_use_frozen_modes(compiled):
    blk, p = make(MathFunction, {"u": 3, "y": 3}, function="abs")
    assert blk.n_zero_crossings == 3
    z = blk.initial_discrete_state(p)
    assert z.tolist() == [1.0, 1.0, 1.0]
    u = [-2.0, 0.0, 3.0]
    z = call_select_modes(blk, p, None, z, u, compiled=compiled)
    assert z.tolist() == [-1.0, 1.0, 1.0]                  # 0 counts as positive
    assert call_zero_crossings(blk, p, None, z, u, compiled=compiled).tolist() == u
    # frozen: a small overshoot past 0 inside a step keeps the branch (y = mode * u)
    (y,) = out(blk, p, [0.1, -0.1, 3.0], z=z, compiled=compiled)
    assert y.tolist() == [-0.1, -0.1, 3.0]
    z2 = call_select_modes(blk, p, None, z, u, crossed=[1, 0, -1], compiled=compiled)
    assert z2.tolist() == [1.0, 1.0, -1.0]
    blk, p = make(MathFunction, {"u": 2, "y": 2}, function="sign")
    (y,) = out(blk, p, [0.5, 0.0], z=[-1.0, 1.0], compiled=compiled)
    assert y.tolist() == [-1.0, 1.0]
    # zero_crossing off (or a function without a jump): no surfaces, no modes
    blk, p = make(MathFunction, {"u": 2, "y": 2}, function="sign", zero_crossing=False)
    assert blk.n_zero_crossings == 0 and blk.initial_discrete_state(p).size == 0
    assert out(blk, p, [0.5, 0.0], compiled=compiled)[0].tolist() == [1.0, 0.0]
    blk, p = make(MathFunction, {"u": 2, "y": 2}, function="sin")
    assert blk.n_zero_crossings == 0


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
@BOTH
def test_expression_evaluates_inputs_and_context(compiled):
    blk, p = make(Expression, {"u1": 1, "u2": 1, "y": 1}, context={"k": 0.5, "v": [1.0, 2.0]},
                  inputs=2, expr="u1 * sin(u2) + k * v[1]")
    assert [i.name for i in blk.inputs] == ["u1", "u2"]
    assert blk.check_sizes() is None
    (y,) = out(blk, p, 3.0, 0.7, compiled=compiled)
    assert y[0] == pytest.approx(3 * math.sin(0.7) + 1.0, rel=1e-15)
    assert blk.n_zero_crossings == 0


@BOTH
def test_expression_vector_inputs_and_output_size(compiled):
    blk, p = make(Expression, {"u1": 3, "y": 3}, expr="2 * u1 + u1[0]", size=3)
    assert blk.check_sizes() is None
    (y,) = out(blk, p, [1.0, 2.0, 3.0], compiled=compiled)
    assert y.tolist() == [3.0, 5.0, 7.0]
    blk, p = make(Expression, {"u1": 1, "y": 4}, expr="u1 + 1", size=4)   # broadcast
    assert out(blk, p, [2.0], compiled=compiled)[0].tolist() == [3.0] * 4
    blk, p = make(Expression, {"u1": 3, "y": 1}, expr="2 * u1")
    assert "set the parameter 'size'" in blk.check_sizes()


CTX = {"k": 0.75, "w": [2.0, -3.0], "unused": 1.0}


def _u(n, seed):
    v = np.random.default_rng(seed).normal(0.0, 2.0, n)
    v[::3] = [0.0, 0.5, -1.5, 2.0][: v[::3].size]        # exact zeros and ties
    return v


@BOTH
@pytest.mark.parametrize("text, sizes, n, numpy", [
    ("u1 * sin(u2) + k", [3, 1], 3, lambda u1, u2, k, w: u1 * np.sin(u2) + k),
    ("[u1[0], u2[0] * k, w[1]]", [3, 1], 3, lambda u1, u2, k, w: [u1[0], u2[0] * k, w[1]]),
    ("u1 % 2 - u1 // 2 + u1 ** 2 / (1 + abs(u1))", [6], 6,      # a loop (n > 4)
     lambda u1, k, w: np.remainder(u1, 2) - np.floor_divide(u1, 2) + u1 ** 2 / (1 + abs(u1))),
    ("(u1 if u1 > k else -u1) + w[0]", [5], 5,                 # element-wise condition
     lambda u1, k, w: np.where(u1 > k, u1, -u1) + w[0]),
    ("u1[0] * u2[1] - u1[1] * u2[0]", [2, 2], 1,
     lambda u1, u2, k, w: u1[0] * u2[1] - u1[1] * u2[0]),
    ("u1 + u2 + u3", [1, 1, 1], 4, lambda u1, u2, u3, k, w: np.full(4, u1 + u2 + u3)),
    ("sat(u1, -k, k) + (u2 > 0 and u2 < k) - (u2 == 0) + (not u2 >= 1)", [4, 1], 4,
     lambda u1, u2, k, w: np.clip(u1, -k, k) + ((u2 > 0) & (u2 < k)) - (u2 == 0)
     + (~(u2 >= 1))),
    ("atan2(u1, w[0]) + hypot(u1, k) + sigma2(u1) + min(u1, k) + max(u1, -k)", [2], 2,
     lambda u1, k, w: np.arctan2(u1, w[0]) + np.hypot(u1, k) + u1 / (1 + abs(u1))
     + np.minimum(u1, k) + np.maximum(u1, -k)),
])
def test_expression_values(text, sizes, n, numpy, compiled):
    names = [f"u{i + 1}" for i in range(len(sizes))]
    blk, p = make(Expression, {**dict(zip(names, sizes)), "y": n}, context=CTX,
                  inputs=len(sizes), expr=text, size=n)
    assert blk.check_sizes() is None
    for seed in range(4):
        u = [_u(s, seed * 10 + j) for j, s in enumerate(sizes)]
        with np.errstate(all="ignore"):
            (y,) = out(blk, p, *u, compiled=compiled)
            exact = np.broadcast_to(np.asarray(numpy(*u, CTX["k"], np.array(CTX["w"])),
                                               dtype=float).reshape(-1), (n,))
        np.testing.assert_allclose(y, exact, rtol=1e-14, atol=1e-15)


@BOTH
def test_expression_zero_crossing_surfaces_and_modes(compiled):
    blk, p = make(Expression, {"u1": 1, "u2": 1, "y": 1}, inputs=2,
                  expr="abs(u1) if u2 > 1 else 0", zero_crossing=True)
    assert blk.n_zero_crossings == 2                      # abs, and the comparison
    z = blk.initial_discrete_state(p)
    assert z.tolist() == [1.0, 1.0]
    u = (-3.0, 1.0)                                       # u2 - 1 == 0 -> mode +1
    z = call_select_modes(blk, p, None, z, *u, compiled=compiled)
    assert sorted(z.tolist()) == [-1.0, 1.0]
    s = call_zero_crossings(blk, p, None, z, *u, compiled=compiled)
    assert sorted(s.tolist()) == [-3.0, 0.0]
    assert out(blk, p, -3.0, 1.0, z=z, compiled=compiled)[0][0] == 3.0   # frozen u2 > 1 taken
    # frozen modes: u1 overshoots to +0.5 while its abs-mode still says negative
    i_abs = int(np.argmin(np.abs(s + 3.0)))
    assert out(blk, p, 0.5, 5.0, z=z, compiled=compiled)[0][0] == -0.5
    crossed = np.zeros(2, dtype=int)
    crossed[i_abs] = 1
    z2 = call_select_modes(blk, p, None, z, 0.0, 5.0, crossed=crossed, compiled=compiled)
    assert z2[i_abs] == 1.0 and z2[1 - i_abs] == z[1 - i_abs]
    # the comparison's mode freezes the condition: u2 = 0.5 < 1, but its mode says "above"
    z3 = np.ones(2)
    z3[i_abs] = -1.0
    assert out(blk, p, -2.0, 0.5, z=z3, compiled=compiled)[0][0] == 2.0


@BOTH
def test_expression_zero_crossing_max_min_sign(compiled):
    blk, p = make(Expression, {"u1": 1, "y": 1}, context={"k": 2.0},
                  expr="max(u1, k) + sign(u1)", zero_crossing=True)
    assert blk.n_zero_crossings == 2
    z = call_select_modes(blk, p, None, blk.initial_discrete_state(p), 3.0, compiled=compiled)
    assert z.tolist() == [1.0, 1.0]
    assert call_zero_crossings(blk, p, None, z, 3.0, compiled=compiled).tolist() == [1.0, 3.0]
    assert out(blk, p, 3.0, z=z, compiled=compiled)[0].tolist() == [4.0]
    # frozen: u1 = 1.5 < k but max keeps u1, sign keeps +1
    assert out(blk, p, 1.5, z=z, compiled=compiled)[0].tolist() == [2.5]
    assert out(blk, p, 1.5, z=[-1.0, -1.0], compiled=compiled)[0].tolist() == [1.0]


def test_expression_context_values_are_numbers_not_code():
    # the context values are p.ctx (sorted by name), not literals of the generated source:
    # two blocks with the same text and other values share one source
    a, pa = make(Expression, {"u1": 2, "y": 2}, context={"b": [1.0, 2.0], "a": 3.0},
                 expr="a * u1 + b")
    b, pb = make(Expression, {"u1": 2, "y": 2}, context={"b": [-1.0, 0.5], "a": 7.25},
                 expr="a * u1 + b")
    assert numbers(a).ctx.tolist() == [3.0, 1.0, 2.0]         # a, then b
    assert numbers(b).ctx.tolist() == [7.25, -1.0, 0.5]
    assert a.functions() == b.functions()
    assert "7.25" not in b.functions().source
    for compiled in (False, True):
        assert out(a, pa, [0.5, -1.0], compiled=compiled)[0].tolist() == [2.5, -1.0]
        assert out(b, pb, [2.0, 1.0], compiled=compiled)[0].tolist() == [13.5, 7.75]
    assert function(a, "outputs", True) is function(b, "outputs", True)   # compiled once
    c, _ = make(Expression, {"u1": 2, "y": 2}, context={"a": 1.0}, expr="a * cos(u1)")
    assert c.functions().outputs != a.functions().outputs   # another structure, another name


def test_expression_without_context_has_an_empty_ctx():
    blk, p = make(Expression, {"u1": 1, "y": 1}, expr="u1 * pi")
    assert numbers(blk).ctx.size == 0
    assert out(blk, p, 2.0, compiled=True)[0][0] == 2 * math.pi


def test_expression_context_value_that_is_not_numeric():
    blk, p = make(Expression, {"u1": 1, "y": 1}, context={"m": [[1.0, 2.0], [3.0, 4.0]]},
                  expr="u1 + m[0][1]")
    msg = blk.check_sizes()
    assert msg and "'m'" in msg
    with pytest.raises(ParameterError):
        blk.functions()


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
@BOTH
def test_mux_concatenates(compiled):
    blk, p = make(Mux, {"u1": 2, "u2": 1, "u3": 3, "y": 6}, sizes=[2, 1, 3])
    assert [i.size for i in blk.inputs] == [2, 1, 3]
    assert blk.outputs_[0].size({"u1": 2, "u2": 1, "u3": 3}) == 6
    (y,) = out(blk, p, [1, 2], [3], [4, 5, 6], compiled=compiled)
    assert y.tolist() == [1, 2, 3, 4, 5, 6]
    blk, p = make(Mux, sizes=3)
    assert [i.size for i in blk.inputs] == [None, None, None]
    assert blk.outputs_[0].size({"u1": 2, "u2": None, "u3": 1}) is None
    blk.sizes = {"u1": 1, "u2": 4, "u3": 1, "y": 6}
    (y,) = out(blk, p, [-1], [1, 2, 3, 4], [9], compiled=compiled)
    assert y.tolist() == [-1, 1, 2, 3, 4, 9]
    blk, p = make(Mux, {"u1": 4, "u2": 2, "y": 6}, sizes=[-1, 2])
    assert out(blk, p, [1, 2, 3, 4], [5, 6], compiled=compiled)[0].tolist() == [1, 2, 3, 4, 5, 6]


@BOTH
def test_demux_splits(compiled):
    blk, p = make(Demux, {"u": 5, "y1": 2, "y2": 3}, sizes=[2, 3])
    assert blk.inputs[0].size == 5
    y1, y2 = out(blk, p, [1, 2, 3, 4, 5], compiled=compiled)
    assert y1.tolist() == [1, 2] and y2.tolist() == [3, 4, 5]
    blk, p = make(Demux, {"u": 6, "y1": 2, "y2": 2, "y3": 2}, sizes=3)
    assert blk.outputs_[0].size({"u": 6}) == 2
    assert blk.check_sizes() is None
    assert [v.tolist() for v in out(blk, p, [1, 2, 3, 4, 5, 6], compiled=compiled)] == \
        [[1, 2], [3, 4], [5, 6]]
    blk, p = make(Demux, {"u": 6, "y1": 2, "y2": 1, "y3": 3}, sizes=[2, 1, 3])
    assert [v.tolist() for v in out(blk, p, [1, 2, 3, 4, 5, 6], compiled=compiled)] == \
        [[1, 2], [3], [4, 5, 6]]
    blk, p = make(Demux, {"u": 3, "y1": 3}, sizes=[1])
    assert [v.tolist() for v in out(blk, p, [7, 8, 9], compiled=compiled)] == [[7, 8, 9]]
    blk.sizes = {"u": 5}
    blk, p = make(Demux, {"u": 6}, sizes=3)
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

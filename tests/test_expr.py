"""engine.expr: the safe expression language."""
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blocksim.engine.errors import ExpressionError
from blocksim.engine.diagram.expr import compile_expression, evaluate


def ev(text, **env):
    return compile_expression(text, set(env)).evaluate(env)


# ---- what is accepted ------------------------------------------------------------------
@pytest.mark.parametrize("text, value", [
    ("1 + 2*3 - 4/8", 6.5),
    ("-2**2", -4.0),
    ("7 // 2 + 7 % 3", 4.0),
    ("(1 + 2) * (3 - 5) / 4", -1.5),
    ("2 ** -1", 0.5),
    ("+3 - -3", 6.0),
    ("1e-3 * 1000", 1.0),
])
def test_arithmetic(text, value):
    assert evaluate(text) == value


def test_constants_and_functions():
    assert evaluate("pi") == math.pi and evaluate("e") == math.e
    assert evaluate("inf") == math.inf
    assert evaluate("sin(pi/2) + cos(0)") == 2.0
    assert evaluate("atan2(1, 1)") == math.pi / 4
    assert evaluate("hypot(3, 4)") == 5.0
    assert evaluate("sqrt(16) + exp(0) + log(e) + log10(100)") == 8.0
    assert evaluate("min(2, 3) + max(2, 3) + abs(-4) + sign(-2)") == 8.0
    assert evaluate("floor(2.7) + ceil(2.2) + round(2.5)") == 7.0     # round half to even
    assert evaluate("sat(3) + sat(-3) + sat(0.5, 0, 0.2)") == 0.2
    assert evaluate("sigma2(1)") == 0.5
    assert evaluate("tanh(0) + sinh(0) + cosh(0) + tan(0) + asin(0) + acos(1) + atan(0)") \
        == 1.0


def test_names_from_the_environment():
    assert ev("k * x + 1", k=2.0, x=3.0) == 7.0
    e = compile_expression("a * b + c", None)
    assert e.names == frozenset({"a", "b", "c"})
    # a context name shadows a constant of the same name
    assert ev("e + 1", e=10.0) == 11.0


def test_comparisons_are_numbers():
    for text, v in (("1 < 2", 1.0), ("2 <= 1", 0.0), ("3 > 2", 1.0), ("2 >= 2", 1.0),
                    ("1 == 1", 1.0), ("1 != 1", 0.0), ("not 0", 1.0), ("not 2", 0.0)):
        r = evaluate(text)
        assert r == v and isinstance(r, float), text
    assert evaluate("(2 > 1) + (1 == 1) + (1 != 1)") == 2.0


def test_conditionals_and_boolean_operators():
    assert ev("x if x > 0 else -x", x=-3.0) == 3.0
    assert ev("x if x > 0 else -x", x=2.0) == 2.0
    assert ev("1 < x and x < 2", x=1.5) == 1.0
    assert ev("1 < x and x < 2", x=2.5) == 0.0
    assert ev("x < 0 or x > 1", x=2.0) == 1.0
    assert ev("x < 0 or x > 1", x=0.5) == 0.0
    # short-circuit: the second operand is not evaluated when the first decides
    assert ev("x == 0 or 1 / x > 0", x=0.0) == 1.0
    assert ev("x != 0 and 1 / x > 0", x=0.0) == 0.0


def test_vectors_and_indexing():
    u = np.array([1.0, 5.0, 7.0])
    assert np.array_equal(ev("[u[0] * 2, u[-1], 3]", u=u), [2.0, 7.0, 3.0])
    assert np.array_equal(ev("2 * u + 1", u=u), [3.0, 11.0, 15.0])
    assert ev("[1, 2, 3][1]") == 2.0
    assert np.array_equal(ev("u if u > 2 else 0", u=u), [0.0, 5.0, 7.0])
    assert np.array_equal(ev("u > 2 and u < 6", u=u), [0.0, 1.0, 0.0])
    assert np.array_equal(ev("u < 2 or u > 6", u=u), [1.0, 0.0, 1.0])
    assert np.array_equal(ev("not (u > 2)", u=u), [1.0, 0.0, 0.0])
    with pytest.raises(ExpressionError, match="index 5 out of range"):
        ev("u[5]", u=u)


# ---- what is rejected ------------------------------------------------------------------
@pytest.mark.parametrize("text, col, what", [
    ("x.real", 1, "'Attribute' is not allowed"),
    ("1 + x.real", 5, "'Attribute' is not allowed"),
    ("(1).real", 1, "'Attribute' is not allowed"),
    ("__import__('os')", 1, "unknown function '__import__'"),
    ("lambda q: q", 1, "'Lambda' is not allowed"),
    ("foo(1)", 1, "unknown function 'foo'"),
    ("2 * flor(x)", 5, "unknown function 'flor' (did you mean 'floor'"),
    ("sin(x=1)", 1, "keyword arguments are not allowed"),
    ("x + 'abc'", 5, "constant 'abc' is not a number"),
    ("True + x", 1, "constant True is not a number"),
    ("x + y", 5, "unknown name 'y'"),
    ("sin", 1, "unknown name 'sin'"),
    ("sin(1, 2)", 1, "sin() takes 1 argument(s), got 2"),
    ("x[x]", 1, "an index must be a constant integer"),
    ("x[1:2]", 1, "an index must be a constant integer"),
    ("1 < x < 2", 1, "chained comparisons are not allowed"),
    ("x @ x", 1, "operator MatMult is not allowed"),
    ("x is x", 1, "operator 'is' is not allowed"),
    ("x in x", 1, "operator 'in' is not allowed"),
    ("[q for q in x]", 1, "'ListComp' is not allowed"),
    ("{1: 2}", 1, "'Dict' is not allowed"),
    ("f'{x}'", 1, "'JoinedStr' is not allowed"),
    ("  x.real", 3, "'Attribute' is not allowed"),     # columns of the text as written
])
def test_rejected_constructs(text, col, what):
    with pytest.raises(ExpressionError) as exc:
        compile_expression(text, {"x"})
    msg = str(exc.value)
    assert msg.startswith(f"in expression '{text}' at column {col}: ")
    assert what in msg


@pytest.mark.parametrize("text, col", [("import os", 1), ("x = 1", 3), ("x +", 4),
                                       ("x if", 5), ("", 1)])
def test_syntax_errors_have_a_column(text, col):
    with pytest.raises(ExpressionError) as exc:
        compile_expression(text, {"x"})
    assert re.search(rf"syntax error at column {col}\b", str(exc.value)), str(exc.value)


def test_non_text_is_rejected():
    with pytest.raises(ExpressionError, match="must be text"):
        compile_expression(3.0)


def test_nothing_outside_the_environment_is_reachable():
    # names are looked up in the given mapping only: no builtins, no globals
    e = compile_expression("x", None)
    with pytest.raises(KeyError):
        e.evaluate({})
    for text in ("open", "print", "globals", "np", "math"):
        with pytest.raises(ExpressionError, match="unknown name"):
            compile_expression(text, set())


# ---- zero crossings --------------------------------------------------------------------
def test_zero_crossing_modes_freeze_the_branch():
    e = compile_expression("u if u > 2 else -u", {"u"}, zero_crossing=True)
    assert e.n_surfaces == 1
    s = np.full(1, np.nan)
    # without modes: the plain value, surface written
    assert e.evaluate({"u": 3.0}, None, s) == 3.0 and s[0] == 1.0
    # a frozen mode picks the branch whatever the value
    assert e.evaluate({"u": 1.0}, np.array([1.0]), s) == 1.0 and s[0] == -1.0
    assert e.evaluate({"u": 3.0}, np.array([-1.0]), s) == -3.0 and s[0] == 1.0


def test_zero_crossing_functions():
    e = compile_expression("abs(u) + max(u, 1) + min(u, 0) + sign(u)", {"u"},
                           zero_crossing=True)
    assert e.n_surfaces == 4
    s = np.zeros(4)
    # modes say every argument is positive: abs -> u, max -> u, min -> 0, sign -> 1
    assert e.evaluate({"u": 0.5}, np.ones(4), s) == 0.5 + 0.5 + 0.0 + 1.0
    assert np.array_equal(s, [0.5, -0.5, 0.5, 0.5])
    # modes say negative: abs -> -u, max -> 1, min -> u, sign -> -1
    assert e.evaluate({"u": 0.5}, -np.ones(4), s) == -0.5 + 1.0 + 0.5 - 1.0
    # without modes the value is the plain one
    assert e.evaluate({"u": -2.0}, None, s) == 2.0 + 1.0 - 2.0 - 1.0
    assert np.array_equal(s, [-2.0, -3.0, -2.0, -2.0])


def test_zero_crossing_comparisons():
    e = compile_expression("(u < 1) + (u >= 3) + (u == 2)", {"u"}, zero_crossing=True)
    assert e.n_surfaces == 3
    s = np.zeros(3)
    # < and >= follow the mode; == has no side and is evaluated directly
    assert e.evaluate({"u": 2.0}, np.array([-1.0, 1.0, -1.0]), s) == 1.0 + 1.0 + 1.0
    assert np.array_equal(s, [1.0, -1.0, 0.0])
    assert e.evaluate({"u": 2.0}, np.array([1.0, -1.0, 1.0]), s) == 0.0 + 0.0 + 1.0


def test_zero_crossing_writes_every_surface():
    # the branch not taken, and operands after a deciding one, still update their surfaces
    e = compile_expression("(abs(u) if u > 0 else sign(u - 1)) + (u > 5 and u < 7)",
                           {"u"}, zero_crossing=True)
    assert e.n_surfaces == 5
    s = np.full(5, np.nan)
    e.evaluate({"u": -1.0}, None, s)
    assert np.array_equal(s, [-1.0, -1.0, -2.0, -6.0, -8.0])
    assert compile_expression("floor(u) + ceil(u) + round(u)", {"u"},
                              zero_crossing=True).n_surfaces == 0


# ---- property: the compiled value is Python's ------------------------------------------
NAMES = ("a", "b", "c")
leaf = st.one_of(
    st.sampled_from(NAMES),
    st.floats(min_value=-1e3, max_value=1e3, allow_nan=False).map(repr),
    st.integers(min_value=0, max_value=20).map(str),
)


def _combine(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "%", "//"]), children)
        .map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        children.map(lambda x: f"-{x}"),
        st.tuples(children, st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), children)
        .map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(children, children, children)
        .map(lambda t: f"({t[0]} if {t[1]} else {t[2]})"),
    )


texts = st.recursive(leaf, _combine, max_leaves=12)
values = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@settings(max_examples=400, deadline=None)
@given(texts, values, values, values)
def test_compiled_value_equals_python(text, a, b, c):
    env = {"a": a, "b": b, "c": c}
    try:
        expected = float(eval(text, {"__builtins__": {}}, dict(env)))  # noqa: S307
    except (ZeroDivisionError, OverflowError) as exc:
        with pytest.raises(type(exc)):
            compile_expression(text, set(NAMES)).evaluate(env)
        return
    got = compile_expression(text, set(NAMES)).evaluate(env)
    assert isinstance(got, float)
    if math.isnan(expected):
        assert math.isnan(got)
    else:
        assert got == expected

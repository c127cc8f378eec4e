"""engine.expr's translation to numba source: translated == interpreted, element by element.

Every expression of a list is translated, and all of them are pasted into one generated
function (one numba compile), evaluated at many random points (negatives, zeros, exact ties
for floor/round, size-1 broadcasting, infinities) and compared with the interpreted closures.
"""
import math
import warnings

import numpy as np
import pytest
from numba import njit

from blocksim.engine.diagram.expr import _K_HELPERS, KernelName, compile_expression, kernel_helpers_source, translate_expression
from blocksim.engine.block import helpers

RTOL, ATOL = 1e-12, 1e-14

#: the free names and how generated code reads them: u = (u1, u2), p = [a, b, c0, c1, c2]
NAMES = {
    "u1": KernelName("u[0][{i}]", 3),       # an input of size 3
    "u2": KernelName("u[1][{i}]", 1),       # an input of size 1 (a 1-element array)
    "a": KernelName("p[0]", 0),             # context numbers (0-d)
    "b": KernelName("p[1]", 0),
    "c": KernelName("p[2 + {i}]", 3),       # a context vector
    "t": KernelName("t", 0),
}
ALLOWED = set(NAMES)

EXPRS = [
    # arithmetic
    "a + b * u1 - c / 2", "u1 / a", "a / b", "u1 / c", "u1 // a", "a // b", "u1 // c",
    "u1 % c", "a % b", "-u1 % 3", "u1 % -2.5", "c // -0.5", "a ** 2", "u1 ** b",
    "abs(a) ** b", "2 ** -a", "-a ** 2", "+u1 - -c", "a*b - (a - b)*(u2 + 1)",
    "1e-3 * u1 + 7 // 2 + 7 % 3", "u2 * u1 / (1 + a*a)", "(u1 - c) ** 3",
    "a * sin(b * t) + t ** 2 - t // 0.3 + t % 0.3",
    # comparisons, and/or/not, if-else
    "u1 < a", "a <= b", "u1 > c", "a >= u2", "u1 == c", "a != b", "(u1 > 0) + (c < 0)",
    "u1 == 0", "u2 != 0", "a > 0 and b > 0", "u1 > 0 or c > 0", "not u1", "not (a < b)",
    "a and b", "u1 and a or c", "a > 0 and b > 0 and u1 > 0", "not a or not b",
    "a or u1", "u1 if u1 > 0 else -u1", "a if b else u1", "u1 if c > a else c",
    "(a if a > b else b) * u2", "1 if t > 0.5 else 0", "u2 if u2 else a",
    "(u1 > a) * 2 - (c <= b)",
    # every function
    "sin(u1) + cos(c) + tan(a)", "asin(sat(u1)) + acos(sat(a, -1, 1)) + atan(c)",
    "asin(u1)", "acos(c)", "atan2(u1, c)", "atan2(a, b)", "atan2(u2, a)",
    "sinh(a) + cosh(u1) - tanh(c)", "exp(u1) + log(abs(c) + 1)", "log(u1)",
    "log10(abs(u1))", "log10(c)", "sqrt(u1)", "sqrt(abs(c))", "abs(u1 - c)", "abs(a)",
    "sign(u1)", "sign(a - b)", "1 / sign(-u1)", "min(u1, c)", "max(a, u1)",
    "min(a, b) + max(a, b)", "1 / min(a, -b)", "1 / max(u1, -c)", "floor(u1 * 1.5)",
    "ceil(c * 1.5)", "round(u1 + 0.5)", "round(a * 2) / 2", "round(c)", "floor(a)",
    "ceil(-b)", "hypot(u1, c)", "hypot(a, b)", "sat(u1)", "sat(c, a)", "sat(u1, a, b)",
    "sat(u1, -0.5, 0.5)", "sigma2(u1)", "sigma2(a * b)", "float(a) + float(u1[1])",
    "pi * e + inf * 0", "min(a, inf) - max(b, -inf)", "e", "pi", "inf", "2", "-inf",
    "exp(a * 300)", "1 / (a - a)",
    # vectors and subscripts
    "[a, b, t]", "[u1[0], u1[-1], c[1]]", "[a, b, t][1]", "[1, 2, 3][-1] * u1",
    "u1[0] * c", "(u1 * c)[2]", "(u1 + [1, 2, 3])[1]", "[a, sin(b), u2[0]] * u1",
    "[a, b, t] if a > 0 else u1", "u2[0] + u2[-1]", "[a > b, a < b, a == b]",
    "(u1 if a > 0 else c)[1]", "[a, b, 3] // [b, 2, a]", "-[a, b, t]",
]

ZC_EXPRS = [
    "abs(u2)", "abs(a - 1) + sign(b)", "a if a > b else -b", "a < b", "a <= b", "a >= b",
    "a == b", "a != b", "u1 > a", "not (a > 0) or b < 0 and t > 0.5", "abs(abs(a) - 1)",
    "sign(a) * abs(u1)", "max(min(a, b), 0) + (u1[0] > a)", "min(u1, c) + max(a, u2)",
    "sat(a) + sigma2(b) + floor(a) + round(b)", "u1 if u1[0] > 0 else c", "abs(u1)",
    "sign(c)", "-(a*sign(u1[1]) + b*u1[1])", "u1[2] if abs(u1[2]) < 1 else 1 / u1[2]",
    "1 if a > 0 and b > 0 else (2 if a < 0 or b == 0 else 3)", "max(u1[0], min(a, b))",
    "(u2 > 0) * abs(c - 1)",
]

POOL = np.array([0.0, -0.0, 1.0, -1.0, 2.5, -2.5, 0.5, -0.5, 3.0, -3.0, 0.75, 1.5, -1.5])


def draw(rng, n):
    """Values with ties and zeros, random reals and, rarely, infinities."""
    v = np.where(rng.random(n) < 0.5, rng.choice(POOL, n), rng.normal(0.0, 2.0, n))
    inf = rng.random(n) < 0.02
    return np.where(inf, np.inf * np.sign(rng.normal(size=n)), v)


def env_of(u1, u2, p, t, numpy_scalars=True):
    a, b = p[0], p[1]
    if not numpy_scalars:
        a, b, t = float(a), float(b), float(t)
    return {"u1": u1, "u2": u2, "a": a, "b": b, "c": p[2:5].copy(), "t": t}


def interp(expr, env, modes=None, surfaces=None):
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return expr.evaluate(env, modes, surfaces)


def size_of(tr):
    return max(tr.size, 1)


#: every helper, compiled once for the whole module (generated functions share them)
helpers.register_numba()     # (bc's numba implementation, as the compiled engine registers it)
_NS = {"np": np, "math": math, "njit": njit, "bc": helpers.bc}
exec(kernel_helpers_source(set(_K_HELPERS)), _NS)
CHUNK = 10


def build(entries, zc=False):
    """Functions computing every entry (ExprKernel, Expression), CHUNK entries per numba
    function: ``out[j, 1]`` the value element by element (constant indices), ``out[j, 0]``
    the same in a loop over i (for vector literals, whose runtime index differs); with
    ``zc``: ``out[j, 2]`` the value with the modes ``z[j]``, ``gz[j]`` the surfaces with the
    modes, ``gf[j]`` the true surfaces (no modes)."""
    fns = []
    texts = {id(tr): e.text for tr, e in entries}
    entries = [tr for tr, _ in entries]
    for lo in range(0, len(entries), CHUNK):
        lines = ["def f(t, u, p, z, out, gz, gf):"]
        for j, tr in enumerate(entries[lo:lo + CHUNK], lo):
            n = size_of(tr)
            if n > 1 and "[" in texts[id(tr)]:   # a runtime index: vector literals differ
                lines.append(f"    for i in range({n}):")
                lines.append(f"        out[{j}, 0, i] = {tr.value('i')}")
            for k in range(n):
                lines.append(f"    out[{j}, 1, {k}] = {tr.value(str(k))}")
            if zc:
                zj = f"z[{j}]"
                for k in range(n):
                    lines.append(f"    out[{j}, 2, {k}] = {tr.value(str(k), zj)}")
                for k in range(tr.n_surfaces):
                    lines.append(f"    gz[{j}, {k}] = {tr.surface(k, zj)}")
                    lines.append(f"    gf[{j}, {k}] = {tr.surface(k, None)}")
        ns = dict(_NS)
        exec(compile("\n".join(lines) + "\n", "<test kernels>", "exec"), ns)
        fns.append(njit(ns["f"]))

    def run(*args):
        for fn in fns:
            fn(*args)
    return run


def close(k, i):
    return np.allclose(k, i, rtol=RTOL, atol=ATOL, equal_nan=True)


def as_row(v, n):
    v = np.ravel(np.asarray(v, dtype=float))
    return np.broadcast_to(v, (n,)) if v.size == 1 else v


@pytest.mark.slow
def test_translated_equals_interpreted():
    exprs = [compile_expression(s, ALLOWED) for s in EXPRS]
    trs = [translate_expression(e, NAMES) for e in exprs]
    bad = [s for s, tr in zip(EXPRS, trs) if tr is None]
    assert not bad, f"not translated: {bad}"
    f = build(list(zip(trs, exprs)))
    rng = np.random.default_rng(1)
    J = len(trs)
    out = np.zeros((J, 3, 3))
    checked = 0
    for draw_no in range(150):
        u1, u2, p = draw(rng, 3), draw(rng, 1), draw(rng, 5)
        t = float(abs(rng.normal(0.0, 1.0))) if draw_no % 5 else 0.5
        out[:] = 0.0
        f(t, (u1, u2), p, np.zeros((1, 1)), out, np.zeros((1, 1)), np.zeros((1, 1)))
        for numpy_scalars in (True, False):
            env = env_of(u1, u2, p, np.float64(t), numpy_scalars)
            for j, (s, e, tr) in enumerate(zip(EXPRS, exprs, trs)):
                try:
                    ref = interp(e, env)
                except (ZeroDivisionError, OverflowError):
                    continue   # plain Python floats raise where numpy gives inf / nan
                if isinstance(ref, complex):
                    continue   # (-8.0) ** 0.5 with Python floats
                n = size_of(tr)
                ref = as_row(ref, n)
                assert ref.size == n, s
                if "**" in s and np.isneginf(np.r_[u1, u2, p]).any():
                    continue   # numpy's own power: (-inf) ** 0.5 is nan, C pow gives inf
                for row in ((0, 1) if n > 1 and "[" in s else (1,)):
                    assert close(out[j, row, :n], ref), \
                        (s, row, out[j, row, :n], ref, u1, u2, p, t)
                checked += 1
    assert checked > 0.8 * 2 * 150 * J


@pytest.mark.slow
def test_zero_crossing_mode_values_and_surfaces():
    exprs = [compile_expression(s, ALLOWED, zero_crossing=True) for s in ZC_EXPRS]
    trs = [translate_expression(e, NAMES) for e in exprs]
    assert all(tr is not None for tr in trs)
    for e, tr in zip(exprs, trs):
        assert tr.n_surfaces == e.n_surfaces
    S = max(e.n_surfaces for e in exprs)
    f = build(list(zip(trs, exprs)), zc=True)
    rng = np.random.default_rng(2)
    J = len(trs)
    out = np.zeros((J, 3, 3))
    gz = np.zeros((J, S))
    gf = np.zeros((J, S))
    for _ in range(150):
        u1, u2, p = draw(rng, 3), draw(rng, 1), draw(rng, 5)
        t = float(abs(rng.normal(0.0, 1.0)))
        z = np.where(rng.random((J, S)) < 0.5, -1.0, 1.0)
        f(t, (u1, u2), p, z, out, gz, gf)
        env = env_of(u1, u2, p, np.float64(t))
        for j, (s, e, tr) in enumerate(zip(ZC_EXPRS, exprs, trs)):
            n, ns = size_of(tr), e.n_surfaces
            m = z[j, :ns].copy()
            ref_free = as_row(interp(e, env), n)                 # modes None: true values
            ref_moded = as_row(interp(e, env, m), n)             # branches from the modes
            sz, sf = [0.0] * ns, [0.0] * ns
            interp(e, env, m, sz)
            interp(e, env, None, sf)
            sz = np.array([np.ravel(g)[0] for g in sz])
            sf = np.array([np.ravel(g)[0] for g in sf])
            assert close(out[j, 1, :n], ref_free), s
            if n > 1 and "[" in s:
                assert close(out[j, 0, :n], ref_free), s
            assert close(out[j, 2, :n], ref_moded), (s, out[j, 2, :n], ref_moded, m)
            assert close(gz[j, :ns], sz), (s, gz[j, :ns], sz)
            assert close(gf[j, :ns], sf), (s, gf[j, :ns], sf)


def test_zero_crossing_numbering_follows_the_interpreter():
    # in _Compiler's order: the condition of an if-else first, then the branches; an
    # operator's arguments before the operator
    e = compile_expression("max(abs(a) - 1, sign(b)) if a < b else u2", ALLOWED,
                           zero_crossing=True)
    tr = translate_expression(e, NAMES, tag="N")
    assert e.n_surfaces == tr.n_surfaces == 4
    assert tr.surface(0) == "((p[0]) - (p[1]))"  # a < b
    assert tr.surface(1) == "(p[0])"             # abs(a)
    assert tr.surface(2) == "(p[1])"             # sign(b)
    assert "z[1]" in tr.surface(3, "z") and "z[" not in tr.surface(3)   # max(...)
    assert "z[0]" in tr.value("0", "z") and "z[" not in tr.value("0")
    assert "_xk_N_max" in tr.value("0") and "_xk_N_max" in tr.helpers_source()


def test_helpers_match_numpy_exactly():
    """//, %, min, max, sign, round on a grid with signed zeros, infinities and nan
    (compared bit for bit, signs of zeros included)."""
    grid = [0.0, -0.0, 1.0, -1.0, 2.5, -2.5, 3.0, -7.3, 0.5, -0.5, 1.5, -1.5, np.inf,
            -np.inf, np.nan, 1e300, 5.0, 1e-300, 7.0, -2.0]
    texts = ["a // b", "a % b", "min(a, b)", "max(a, b)", "sign(a)", "round(a)", "a / b",
             "sat(a, b, 1)", "sigma2(a)", "floor(a)", "ceil(a)", "abs(a)", "a ** b"]
    exprs = [compile_expression(s, ALLOWED) for s in texts]
    trs = [translate_expression(e, NAMES) for e in exprs]
    f = build(list(zip(trs, exprs)))
    out = np.zeros((len(trs), 3, 3))
    dummy = np.zeros((1, 1))
    u = (np.zeros(3), np.zeros(1))
    for a in grid:
        for b in grid:
            p = np.array([a, b, 0.0, 0.0, 0.0])
            f(0.0, u, p, dummy, out, dummy, dummy)
            env = {"a": np.float64(a), "b": np.float64(b)}
            for j, (s, e) in enumerate(zip(texts, exprs)):
                ref = float(interp(e, env))
                got = out[j, 1, 0]
                if s == "a ** b" and a == -np.inf:
                    continue   # numpy's own power: (-inf) ** 0.5 is nan, C pow gives inf
                same = (np.isnan(ref) and np.isnan(got)) or \
                    (ref == got and np.signbit(ref) == np.signbit(got))
                assert same, (s, a, b, got, ref)


def test_whole_powers_are_numbas_own_products_as_python_too():
    """``x ** n`` for a literal whole n up to 8 becomes the helper p<n>, whose plain-Python
    run (the interpreted engine) gives numba's ``x ** n`` bit for bit; Python's ``**`` on the
    same numbers (libm's pow) would differ in the last bit for most x once n >= 3."""
    from blocksim.engine.diagram.expr import WHOLE_POWER_MAX
    x = np.concatenate([np.random.default_rng(7).standard_normal(20_000) * 7,
                        [0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, 1e-200, 1e200]])

    @njit
    def numba_powers(v, out):
        for i in range(v.size):
            out[0, i], out[1, i], out[2, i], out[3, i] = v[i] ** 1, v[i] ** 2, v[i] ** 3, v[i] ** 4
            out[4, i], out[5, i], out[6, i], out[7, i] = v[i] ** 5, v[i] ** 6, v[i] ** 7, v[i] ** 8
    want = np.zeros((WHOLE_POWER_MAX, x.size))
    numba_powers(x, want)
    pows = 0
    with np.errstate(over="ignore"):        # (1e200 ** 2: inf, as compiled)
        for n in range(1, WHOLE_POWER_MAX + 1):
            ns = {"njit": lambda **kw: (lambda f: f)}
            exec(_K_HELPERS[f"p{n}"].replace("_xk_TAG_", "_xk_"), ns)
            got = np.array([ns[f"_xk_p{n}"](np.float64(v)) for v in x])
            assert np.array_equal(got, want[n - 1], equal_nan=True), n
            pows += int((np.array([np.float64(v) ** n for v in x]) != want[n - 1]).sum())
    assert pows > 1000                  # (what the helpers are for)
    tr = translate_expression(compile_expression("(u1 - c) ** 3 + a ** 2", ALLOWED), NAMES)
    assert "**" not in tr.value() and "p3(" in tr.value() and "p2(" in tr.value()


def test_names_shadowing_constants_and_all_literals():
    e = compile_expression("e * pi + inf", {"e"})
    tr = translate_expression(e, {"e": KernelName("p[0]")}, tag="S")
    assert "p[0]" in tr.value() and "math.inf" in tr.value()
    e = compile_expression("e * pi", set())
    assert translate_expression(e, {}, tag="S").value() == f"({math.e!r} * {math.pi!r})"


@pytest.mark.parametrize("text", [
    "u1 + d",            # sizes 3 and 2 do not broadcast
    "u1[3]", "c[-4]",    # index out of range
    "a[0]",              # index of a number
    "u1[0][0]",
    "[u1, a]",           # a vector literal of vectors
    "[u2, a]",
    "float(u1)", "float(u2)",   # float() of an array (numpy refuses a 1-element array)
    "u1 if a > 0 else d",
])
def test_untranslatable_gives_none(text):
    names = dict(NAMES, d=KernelName("p[9 + {i}]", 2))
    e = compile_expression(text, ALLOWED | {"d"})
    assert translate_expression(e, names) is None


def test_missing_name_gives_none():
    e = compile_expression("a * q", {"a", "q"})
    assert translate_expression(e, {"a": KernelName("p[0]")}) is None


def test_name_as_a_callable_and_tuples():
    e = compile_expression("k * 2 + w[1]", {"k", "w"})
    tr = translate_expression(e, {"k": ("p[0]", 0), "w": (lambda i: f"q[{i}]", 2)})
    assert tr.size == 0 and tr.value() == "(((p[0]) * 2.0) + (q[1]))"

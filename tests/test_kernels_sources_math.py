"""The compiled kernels of the sources, the math blocks and friction_expr == their Python
callbacks (engine/kernels.py protocol), on several parameter sets and random inputs."""
import inspect

import numpy as np
import pytest

import blocksim.blocks.math_ops as math_ops
import blocksim.blocks.sources as sources
from blocksim.blocks.friction import FrictionExpr
from blocksim.blocks.math_ops import Demux, Expression, Gain, MathFunction, Mux, Product, Sum
from blocksim.blocks.sources import Constant, Pulse, Ramp, Signal, Sine, Step, Time
from blocksim.engine.block.api import Block
from blocksim.engine.testing import instantiate, jit_kernel, kernel_of, kernel_outputs

RTOL, ATOL = 1e-12, 1e-14
rng = np.random.default_rng(7)


def rand(n, zeros=True):
    """Random values of both signs, some exact zeros and ties (0.5, -1.5)."""
    v = rng.normal(0.0, 2.0, n)
    if zeros:
        pick = rng.random(n) < 0.25
        v = np.where(pick, rng.choice([0.0, 0.5, -1.5, 2.0, -3.0], n), v)
    return v


def _u(u):
    return tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in u)


class Compiled:
    """A block's kernels compiled once (a generated source is exec'ed once per instance)."""

    def __init__(self, blk, p):
        self.blk, self.p = blk, p
        self.raw = blk.kernel()               # names of the generated functions
        self.k, self.kp = kernel_of(blk)
        self.fn = {f: jit_kernel(getattr(self.k, f)) for f in
                   ("outputs", "zero_crossings", "select_modes") if getattr(self.k, f)}

    def outputs(self, t, u, z=None):
        blk = self.blk
        z = np.zeros(0) if z is None else np.asarray(z, dtype=float)
        y = tuple(np.full(blk.sizes[o.name], np.nan) for o in blk.outputs_)
        self.fn["outputs"](float(t), np.zeros(0), z.copy(), _u(u), self.kp, y)
        return y

    def check(self, t, u, z=None):
        """Kernel outputs == Python outputs; returns the outputs."""
        y = self.outputs(t, u, z)
        zz = np.zeros(0) if z is None else np.asarray(z, dtype=float)
        ref = self.blk.outputs(t, np.zeros(0), zz.copy(), _u(u), self.p)
        assert len(ref) == len(y)
        for a, b in zip(y, ref):
            b = np.asarray(b, dtype=float)
            assert b.size == a.size, (a, b)
            np.testing.assert_allclose(a, b.reshape(-1), rtol=RTOL, atol=ATOL,
                                       err_msg=f"{self.blk.type_name} t={t} u={u} z={z}")
        return y

    def check_zc(self, u, z):
        """zero_crossings with the modes z, select_modes fresh and after crossings."""
        blk, p = self.blk, self.p
        u = _u(u)
        z = np.asarray(z, dtype=float)
        n = blk.n_zero_crossings
        assert n == z.size > 0
        g = np.full(n, np.nan)
        self.fn["zero_crossings"](0.0, np.zeros(0), z.copy(), u, self.kp, g)
        np.testing.assert_allclose(g, blk.zero_crossings(0.0, np.zeros(0), z.copy(), u, p),
                                   rtol=RTOL, atol=ATOL)
        zk = z.copy()
        self.fn["select_modes"](0.0, np.zeros(0), zk, u, self.kp, np.zeros(n, np.int64), True)
        assert np.array_equal(zk, blk.select_modes(0.0, np.zeros(0), z.copy(), u, p, None))
        crossed = rng.integers(-1, 2, n).astype(np.int64)
        zk = z.copy()
        self.fn["select_modes"](0.0, np.zeros(0), zk, u, self.kp, crossed, False)
        assert np.array_equal(zk, blk.select_modes(0.0, np.zeros(0), z.copy(), u, p, crossed))


def compiled(cls, port_sizes=None, /, context=None, **values):
    blk, p = instantiate(cls, port_sizes or {}, context=context, **values)
    return Compiled(blk, p)


def modes(n):
    return np.where(rng.random(n) < 0.5, -1.0, 1.0)


# ---- every block class has a kernel -----------------------------------------------------------
@pytest.mark.parametrize("mod", [sources, math_ops])
def test_every_block_class_overrides_kernel(mod):
    classes = [c for _, c in inspect.getmembers(mod, inspect.isclass)
               if issubclass(c, Block) and c.__module__ == mod.__name__ and c.type_name]
    assert len(classes) >= 7
    for c in classes:
        assert c.kernel is not Block.kernel, c.type_name


# ---- sources ----------------------------------------------------------------------------------
TIMES = [0.0, 0.1, 0.3, 0.7, 1.0, 1.5, 2.25, 3.7, 10.0]


@pytest.mark.parametrize("value", [2.5, [1.0, -2.0, 3.5, 0.25]])
def test_constant(value):
    c = compiled(Constant, value=value)
    for t in TIMES:
        c.check(t, ())


def test_time():
    c = compiled(Time)
    for t in TIMES + [-1.5, 1e9]:
        assert c.check(t, ())[0][0] == t


@pytest.mark.parametrize("params, n", [
    (dict(time=0.3, before=[1.0, 2.0], after=5.0), 2),
    (dict(time=-1.0, before=2.0, after=[3.0, 4.0, -5.0]), 3),
    (dict(time=1.5, before=[-1.0, 0.5, 2.0], after=[4.0, -3.0, 1.0]), 3),
    (dict(time=0.0, before=-7.0, after=7.0), 1),
])
def test_step(params, n):
    c = compiled(Step, {"y": n}, **params)
    T = params["time"]
    seen = set()
    for t in TIMES + [T, T - 1e-12, T + 1e-12, T - 1.0, T + 1.0]:
        seen.add(tuple(c.check(t, ())[0]))
    assert len(seen) == 2 or np.size(params["before"]) == np.size(params["after"]) == 1 and \
        params["before"] == params["after"]


@pytest.mark.parametrize("params", [
    {},
    dict(amplitude=[1.0, 2.0, -3.0], frequency=2.5, phase=[0.1, -0.2, 0.3], bias=-1.0),
    dict(amplitude=2.0, frequency=[1.0, 3.0], phase=0.5, bias=[0.25, -0.75]),
    dict(amplitude=[0.5], frequency=[7.0], phase=[-1.0], bias=[2.0]),
])
def test_sine(params):
    c = compiled(Sine, **params)
    for t in TIMES + list(rng.uniform(-5, 50, 10)):
        c.check(t, ())


@pytest.mark.parametrize("params", [
    dict(slope=[1.0, -2.0], start=0.5, initial=3.0),
    dict(slope=2.0, start=0.0, initial=[1.0, 2.0, -3.0]),
    dict(slope=[0.5, -0.25, 4.0], start=1.5, initial=[1.0, 0.0, -1.0]),
    dict(slope=-3.0, start=-1.0, initial=0.5),
])
def test_ramp(params):
    c = compiled(Ramp, **params)
    s = params["start"]
    for t in TIMES + [s, s - 1e-13, s + 1e-13, s - 2.0, s + 2.0]:
        c.check(t, ())


@pytest.mark.parametrize("params", [
    dict(amplitude=[1.0, -2.0], period=0.3, width=0.25, delay=0.1),
    dict(amplitude=3.0, period=1.0, width=0.5, delay=0.0),
    dict(amplitude=[0.5, 1.5, -2.5], period=0.7, width=0.9, delay=2.0),
])
def test_pulse(params):
    c = compiled(Pulse, **params)
    T, w, d = params["period"], params["width"], params["delay"]
    ts = [0.0, d - 1e-3, d * 0.5]
    for k in range(8):
        for e in (d + k * T, d + (k + w) * T):
            ts += [e, e - 1e-12, e + 1e-12, e - 1e-6, e + 1e-6, e + 0.01 * T]
    levels = set()
    for t in ts + list(rng.uniform(0.0, 6.0, 20)):
        levels.add(tuple(c.check(t, ())[0]))
    assert len(levels) == 2       # both levels seen


SIGNALS = [
    ("k*sin(w[1]*t) + t**2", 1),
    ("[t, -t, k]", 3),
    ("sat(t - 1, -k, k)", 2),            # a scalar broadcast to size 2
    ("t // 0.25 + t % 0.25 - round(t * 3) / 3", 1),
    ("1 if t > k else -1", 1),
    ("w * t + e", 2),                     # a vector context value; e (context) shadows e
    ("exp(-t) * cos(2*pi*t) + floor(t) - ceil(t) + hypot(t, k) + atan2(t, -k)", 1),
    ("[abs(t - 1), sign(t - 1), min(t, k), max(t, k), sigma2(t) + sqrt(t)]", 5),
]


@pytest.mark.parametrize("text, n", SIGNALS)
def test_signal(text, n):
    ctx = {"k": 1.25, "w": [2.0, -3.0], "e": 0.5}
    c = compiled(Signal, {"y": n}, context=ctx, expr=text, size=n)
    for t in TIMES + [1.25, 0.25, 0.5]:
        c.check(t, ())


def test_signal_context_values_are_parameters_not_code():
    a = compiled(Signal, {"y": 1}, context={"k": 1.25, "w": [2.0, 3.0]},
                 expr="k*sin(w[1]*t)")
    b = compiled(Signal, {"y": 1}, context={"k": -4.0, "w": [5.0, 0.5]},
                 expr="k*sin(w[1]*t)")
    assert a.raw.source == b.raw.source and a.raw.outputs == b.raw.outputs
    assert list(a.kp) == [1.25, 2.0, 3.0] and list(b.kp) == [-4.0, 5.0, 0.5]
    assert "1.25" not in a.raw.source
    for t in (0.3, 1.7):
        a.check(t, ())
        b.check(t, ())
    other = compiled(Signal, {"y": 1}, context={"k": 1.0}, expr="k*cos(t)")
    assert other.raw.outputs != a.raw.outputs      # a different structure, a different name


# ---- math -------------------------------------------------------------------------------------
@pytest.mark.parametrize("gain, nu, ny", [
    (2.5, 1, 1), (-1.5, 4, 4), ([1.0, -2.0, 3.0], 3, 3), ([[1.0, -2.0, 3.0]], 3, 3),
    ([[1.0, 2.0, 3.0], [-4.0, 5.0, 0.5]], 3, 2), ([[1.0], [-2.0], [3.0]], 1, 3),
    ([[0.5, -1.0], [2.0, 0.25]], 2, 2),
])
def test_gain(gain, nu, ny):
    c = compiled(Gain, {"u": nu, "y": ny}, gain=gain)
    for _ in range(6):
        c.check(0.0, [rand(nu)])


@pytest.mark.parametrize("signs, sizes", [
    ("+-", [3, 1]), ("+-+", [2, 2, 2]), ([1, -1], [1, 4]), ("-", [3]), ("--", [1, 1]),
    ("+ - + -", [1, 2, 1, 2]),
])
def test_sum(signs, sizes):
    n = max(sizes)
    sz = {f"u{i + 1}": s for i, s in enumerate(sizes)}
    c = compiled(Sum, {**sz, "y": n}, signs=signs)
    for _ in range(6):
        c.check(0.0, [rand(s) for s in sizes])


@pytest.mark.parametrize("ops, sizes", [
    ("*/", [3, 3]), ([1, -1, 1], [1, 3, 3]), ("/*", [1, 2]), ("/", [3]), ("*", [4]),
    (3, [2, 1, 2]), ("**", [1, 1]), ("//", [2, 2]),
])
def test_product(ops, sizes):
    reduce_ = len(sizes) == 1
    n = 1 if reduce_ else max(sizes)
    sz = {f"u{i + 1}": s for i, s in enumerate(sizes)}
    c = compiled(Product, {**sz, "y": n}, ops=ops)
    for _ in range(8):
        with np.errstate(divide="ignore", invalid="ignore"):
            c.check(0.0, [rand(s) for s in sizes])    # zeros: inf / nan as numpy's


@pytest.mark.parametrize("zc", [False, True])
def test_mathfn_every_function(zc):
    for fn in math_ops._MATH_FUNCTIONS:
        c = compiled(MathFunction, {"u": 5, "y": 5}, function=fn, zero_crossing=zc)
        assert c.blk.zc == (zc and fn in ("abs", "sign"))
        for _ in range(4):
            u = np.r_[rand(4), rng.uniform(-1, 1)]       # acos/asin: in and out of domain
            z = modes(5) if c.blk.zc else None
            with np.errstate(all="ignore"):
                c.check(0.0, [u], z)
            if c.blk.zc:
                c.check_zc([u], z)


@pytest.mark.parametrize("text, sizes, n, zc", [
    ("u1 * sin(u2) + k", [3, 1], 3, False),
    ("[u1[0], u2[0] * k, w[1]]", [3, 1], 3, False),
    ("u1 % 2 - u1 // 2 + u1 ** 2 / (1 + abs(u1))", [6], 6, False),   # loop (n > 4)
    ("(u1 if u1 > k else -u1) + w[0]", [5], 5, False),
    ("u1[0] * u2[1] - u1[1] * u2[0]", [2, 2], 1, False),
    ("u1 + u2 + u3", [1, 1, 1], 4, False),               # a scalar broadcast to 4
    ("abs(u1[0]) if u1[1] > 0 else -u2[0]", [2, 1], 1, True),
    ("max(u1[0], k) - min(u2[0], -k) + sign(u1[2])", [3, 1], 1, True),
    ("sat(u1, -k, k) + (u2 > 0 and u2 < k) - (u2 == 0) + (not u2 >= 1)", [4, 1], 4, True),
    ("abs(u1)", [1], 3, True),
    ("u1 * k", [3], 3, True),                             # zero_crossing without surfaces
])
def test_expression(text, sizes, n, zc):
    ctx = {"k": 0.75, "w": [2.0, -3.0], "unused": 1.0}
    sz = {f"u{i + 1}": s for i, s in enumerate(sizes)}
    c = compiled(Expression, {**sz, "y": n}, context=ctx, inputs=len(sizes), expr=text,
                 size=n, zero_crossing=zc)
    ns = c.blk.n_zero_crossings
    assert (c.k.zero_crossings is not None) == (ns > 0)
    for _ in range(8):
        u = [rand(s) for s in sizes]
        z = modes(ns) if zc else None
        with np.errstate(all="ignore"):
            c.check(0.0, u, z)
            if ns:
                c.check_zc(u, z)


def test_expression_params_are_the_context_values():
    c = compiled(Expression, {"u1": 2, "y": 2}, context={"b": [1.0, 2.0], "a": 3.0},
                 expr="a * u1 + b")
    assert list(c.kp) == [3.0, 1.0, 2.0]       # sorted by name: a, then b
    c.check(0.0, [[0.5, -1.0]])


@pytest.mark.parametrize("spec, sizes", [
    ([2], [3, 1]), ([2, 1, 3], [2, 1, 3]), ([3], [1, 1, 1]), ([-1, 2], [4, 2]),
])
def test_mux(spec, sizes):
    sz = {f"u{i + 1}": s for i, s in enumerate(sizes)}
    c = compiled(Mux, {**sz, "y": sum(sizes)}, sizes=spec)
    for _ in range(3):
        c.check(0.0, [rand(s) for s in sizes])


@pytest.mark.parametrize("spec, n", [([2], 4), ([2, 1, 3], 6), ([3], 6), ([1], 3)])
def test_demux(spec, n):
    outs = spec if len(spec) > 1 else [n // spec[0]] * spec[0]
    sz = {"u": n, **{f"y{i + 1}": s for i, s in enumerate(outs)}}
    c = compiled(Demux, sz, sizes=spec)
    for _ in range(3):
        c.check(0.0, [rand(n)])


# ---- friction_expr ----------------------------------------------------------------------------
@pytest.mark.parametrize("text, n, zc", [
    ("-(Fc*sign(v) + Fv*v)", 1, True),
    ("-(Fc*sign(v) + Fv*v)", 3, False),
    ("-k*v*abs(qd) if v > 0 else -sat(qd*100)", 2, False),
    ("-(Fc*sigma2(v / 0.01) + Fv*v) if abs(v) < 1 else -Fc*sign(v)", 1, True),
])
def test_friction_expr(text, n, zc):
    ctx = {"Fc": 1.5, "Fv": 0.25, "k": 3.0}
    c = compiled(FrictionExpr, {"qd": n, "Q": n, "F": n}, context=ctx, F=text,
                 zero_crossing=zc, nu=0.3, S=0.07)
    assert list(c.kp[:2]) == [0.3, 0.07]
    ns = c.blk.n_zero_crossings
    for _ in range(8):
        u = [rand(n) * 20]
        z = modes(ns) if zc else None
        c.check(0.0, u, z)
        if ns:
            c.check_zc(u, z)


def test_kernel_outputs_helper_agrees():
    # the engine.testing helper path (kernel_of + jit) on a source kernel and a plain one
    blk, p = instantiate(Expression, {"u1": 2, "y": 2}, context={"k": 2.0}, expr="u1 * k")
    assert np.allclose(kernel_outputs(blk, [1.0, -3.0])[0], [2.0, -6.0])
    blk, p = instantiate(Sum, {"u1": 2, "u2": 2, "y": 2}, signs="+-")
    assert np.allclose(kernel_outputs(blk, [1.0, -3.0], [0.5, 0.5])[0], [0.5, -3.5])

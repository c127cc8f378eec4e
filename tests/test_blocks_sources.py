"""Sources: constant, time, step, sine, signal, ramp, pulse (unit and end to end).

The unit tests call each block's one compute function as Python and compiled by numba
(``engine.testing``) and compare with closed forms."""
import inspect
import math

import numpy as np
import pytest

import blocksim
import blocksim.blocks.sources as sources
from blocksim.blocks.sources import Constant, Pulse, Ramp, Signal, Sine, Step, Time
from blocksim.engine.block.api import Block
from blocksim.engine.testing import call_outputs, instantiate, numbers
from blocksim.engine.errors import DiagramError, ParameterError

make = instantiate   # a block from parameter values, port sizes set (engine.testing)
BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
TIMES = [0.0, 0.1, 0.3, 0.7, 1.0, 1.5, 2.25, 3.7, 10.0]


def y(blk, p, t, compiled=False):
    (out,) = call_outputs(blk, p, t=t, compiled=compiled)
    return out


def test_every_source_has_one_outputs_function():
    classes = [c for _, c in inspect.getmembers(sources, inspect.isclass)
               if issubclass(c, Block) and c.__module__ == sources.__name__ and c.type_name]
    assert len(classes) == 7
    for c in classes:
        assert not hasattr(c, "kernel") and not hasattr(c, "kernel_params"), c.type_name
        assert c.outputs is not Block.outputs or c.functions is not Block.functions, c


@BOTH
def test_constant_and_time(compiled):
    blk, p = make(Constant, value=[1, 2.5])
    assert blk.outputs_[0].size == 2 and y(blk, p, 3.0, compiled).tolist() == [1, 2.5]
    blk, p = make(Constant, value=-4.25)
    assert y(blk, p, 0.0, compiled).tolist() == [-4.25]
    blk, p = make(Time)
    assert blk.time_dependent
    for t in TIMES + [-1.5, 1e9, 1.25]:
        assert y(blk, p, t, compiled).tolist() == [t]


@BOTH
def test_step_is_right_continuous_and_scheduled(compiled):
    blk, p = make(Step, time=0.5, before=[0, 1], after=2)
    assert blk.outputs_[0].size == 2
    assert y(blk, p, 0.4999, compiled).tolist() == [0, 1]
    assert y(blk, p, 0.5, compiled).tolist() == [2, 2]
    assert y(blk, p, 7.0, compiled).tolist() == [2, 2]
    assert blk.schedule(p) == [(0, math.inf, 0.5)]
    with pytest.raises(ParameterError):
        make(Step, before=[1, 2], after=[1, 2, 3])


@BOTH
@pytest.mark.parametrize("params, before, after", [
    (dict(time=0.3, before=[1.0, 2.0], after=5.0), [1.0, 2.0], [5.0, 5.0]),
    (dict(time=-1.0, before=2.0, after=[3.0, 4.0, -5.0]), [2.0] * 3, [3.0, 4.0, -5.0]),
    (dict(time=1.5, before=[-1.0, 0.5, 2.0], after=[4.0, -3.0, 1.0]), [-1.0, 0.5, 2.0],
     [4.0, -3.0, 1.0]),
    (dict(time=0.0, before=-7.0, after=7.0), [-7.0], [7.0]),
])
def test_step_values_broadcast(params, before, after, compiled):
    blk, p = make(Step, **params)
    T = params["time"]
    for t in TIMES + [T, T - 1e-12, T + 1e-12, T - 1.0, T + 1.0]:
        assert y(blk, p, t, compiled).tolist() == (after if t >= T else before), t


@BOTH
@pytest.mark.parametrize("params", [
    {},
    dict(amplitude=[1, 2], frequency=3, phase=0.5, bias=-1),
    dict(amplitude=[1.0, 2.0, -3.0], frequency=2.5, phase=[0.1, -0.2, 0.3], bias=-1.0),
    dict(amplitude=2.0, frequency=[1.0, 3.0], phase=0.5, bias=[0.25, -0.75]),
    dict(amplitude=[0.5], frequency=[7.0], phase=[-1.0], bias=[2.0]),
])
def test_sine(params, compiled):
    blk, p = make(Sine, **params)
    full = {"amplitude": 1.0, "frequency": 1.0, "phase": 0.0, "bias": 0.0, **params}
    a, f, ph, b = np.broadcast_arrays(*(np.atleast_1d(np.asarray(full[k], dtype=float))
                                        for k in ("amplitude", "frequency", "phase", "bias")))
    assert blk.outputs_[0].size == a.size and blk.time_dependent
    for t in TIMES + [-5.0, 0.7, 42.5]:
        exact = [a[i] * math.sin(f[i] * t + ph[i]) + b[i] for i in range(a.size)]
        np.testing.assert_allclose(y(blk, p, t, compiled), exact, rtol=1e-15, atol=1e-15)


@BOTH
def test_signal_uses_t_and_context_values_and_lists(compiled):
    blk, p = make(Signal, context={"k": 2.0, "v": [1.0, 3.0]}, expr="k * t + v", size=2)
    assert blk.check_sizes() is None
    # a context list is a vector: k*t + v adds element-wise (a Python list would concatenate)
    assert y(blk, p, 0.5, compiled).tolist() == [2.0, 4.0]
    assert y(blk, p, -1.0, compiled).tolist() == [-1.0, 1.0]
    blk, p = make(Signal, context={"v": [1.0, 3.0]}, expr="2 * v")
    assert "set the parameter 'size'" in blk.check_sizes()


CTX = {"k": 1.25, "w": [2.0, -3.0], "e": 0.5}
#: (text, size, closed form of t): every operator and function of the language
SIGNALS = [
    ("k*sin(w[1]*t) + t**2", 1, lambda t: [1.25 * math.sin(-3.0 * t) + t * t]),
    ("[t, -t, k]", 3, lambda t: [t, -t, 1.25]),
    ("sat(t - 1, -k, k)", 2, lambda t: [min(max(t - 1, -1.25), 1.25)] * 2),   # broadcast
    ("t // 0.25 + t % 0.25 - round(t * 3) / 3", 1,
     lambda t: [t // 0.25 + t % 0.25 - round(t * 3) / 3]),
    ("1 if t > k else -1", 1, lambda t: [1.0 if t > 1.25 else -1.0]),
    ("w * t + e", 2, lambda t: [2.0 * t + 0.5, -3.0 * t + 0.5]),   # e (context) shadows e
    ("exp(-t) * cos(2*pi*t) + floor(t) - ceil(t) + hypot(t, k) + atan2(t, -k)", 1,
     lambda t: [math.exp(-t) * math.cos(2 * math.pi * t) + math.floor(t) - math.ceil(t)
                + math.hypot(t, 1.25) + math.atan2(t, -1.25)]),
    ("[abs(t - 1), sign(t - 1), min(t, k), max(t, k), sigma2(t) + sqrt(t)]", 5,
     lambda t: [abs(t - 1), (t > 1) - (t < 1), min(t, 1.25), max(t, 1.25),
                t / (1 + abs(t)) + math.sqrt(t)]),
    ("t / (t - 1) + (t >= 1.5 and not t > 3) * 10 + (t < 0.2 or t == 1)", 1,
     lambda t: [(t / (t - 1) if t != 1 else math.inf) + (1.5 <= t <= 3) * 10
                + (t < 0.2 or t == 1)]),
]


@BOTH
@pytest.mark.parametrize("text, n, exact", SIGNALS, ids=[s[0] for s in SIGNALS])
def test_signal_values(text, n, exact, compiled):
    blk, p = make(Signal, context=CTX, expr=text, size=n)
    assert blk.check_sizes() is None
    env = {k: np.asarray(v, dtype=float) for k, v in CTX.items()}
    for t in TIMES + [1.25, 0.25, 0.5, 2.0]:
        with np.errstate(all="ignore"):
            got = y(blk, p, t, compiled)
        np.testing.assert_allclose(got, exact(t), rtol=1e-14, atol=1e-15, err_msg=f"t={t}")
        # ... and the expression language's own (interpreted) evaluation
        with np.errstate(all="ignore"):
            ref = np.broadcast_to(blk.expr.evaluate({**env, "t": np.float64(t)}), (n,))
        np.testing.assert_allclose(got, ref, rtol=1e-15, atol=1e-15, err_msg=f"t={t}")


@BOTH
def test_signal_division_by_zero_is_inf_not_an_error(compiled):
    blk, p = make(Signal, expr="1/t")
    assert blk.check_sizes() is None
    with np.errstate(divide="ignore"):
        assert y(blk, p, 0.0, compiled).tolist() == [math.inf]
    assert y(blk, p, 0.5, compiled).tolist() == [2.0]


@BOTH
@pytest.mark.parametrize("text, t, exact", [
    ("sqrt(t - 1)", 0.0, math.nan), ("log(t)", 0.0, -math.inf), ("log(t)", -1.0, math.nan),
    ("asin(t)", 2.0, math.nan), ("exp(1000 * t)", 2.0, math.inf),
    ("(t - 1) ** 0.5", 0.0, math.nan),
])
def test_signal_out_of_domain_is_nan_or_inf_not_an_error(text, t, exact, compiled):
    # numpy's semantics (what the interpreted expression computes), in both runs
    blk, p = make(Signal, expr=text)
    assert blk.check_sizes() is None
    with np.errstate(all="ignore"):
        got = y(blk, p, t, compiled)[0]
    assert got == exact or (math.isnan(exact) and math.isnan(got))


def test_signal_context_values_are_parameters_not_code():
    a, _ = make(Signal, context={"k": 1.25, "w": [2.0, 3.0]}, expr="k*sin(w[1]*t)")
    b, _ = make(Signal, context={"k": -4.0, "w": [5.0, 0.5]}, expr="k*sin(w[1]*t)")
    fa, fb = a.functions(), b.functions()
    assert fa.source and fa.source == fb.source and fa.outputs == fb.outputs
    assert "1.25" not in fa.source
    assert numbers(a).ctx.tolist() == [1.25, 2.0, 3.0]
    assert numbers(b).ctx.tolist() == [-4.0, 5.0, 0.5]
    for compiled in (False, True):
        for t in (0.3, 1.7):
            assert y(a, None, t, compiled)[0] == pytest.approx(1.25 * math.sin(3.0 * t),
                                                                rel=1e-15)
            assert y(b, None, t, compiled)[0] == pytest.approx(-4.0 * math.sin(0.5 * t),
                                                                rel=1e-15)
    other, _ = make(Signal, context={"k": 1.0}, expr="k*cos(t)")
    assert other.functions().outputs != fa.outputs   # a different structure, another name


def test_signal_context_value_that_cannot_be_compiled():
    blk, _ = make(Signal, context={"M": [[1.0, 2.0], [3.0, 4.0]]}, expr="M[0][1] * t")
    assert "cannot be compiled" in blk.check_sizes()


def test_signal_errors_are_diagram_errors():
    d = blocksim.loads("blocksim: 1\nblocks:\n  s: {type: signal, expr: 'sin(w*t)'}\n")
    with pytest.raises(DiagramError, match="parameter 'expr'.*unknown name 'w'"):
        blocksim.run(d)
    d = blocksim.loads("blocksim: 1\ncontext: {v: [1, 2]}\nblocks:\n"
                       "  s: {type: signal, expr: 'v*t'}\n")
    with pytest.raises(DiagramError, match="gives 2 values"):
        blocksim.run(d)


def test_signal_end_to_end():
    d = blocksim.loads("""
blocksim: 1
context: {w: 3, v: [1, 2]}
blocks:
  s: {type: signal, expr: 'v * sin(w * t)', size: 2}
solver: {final_time: 1}
record: {every: 0.1, signals: {y: s.y}}
""")
    r = blocksim.run(d)
    s = np.sin(3 * r.t)
    assert np.allclose(r["y"], np.c_[s, 2 * s], rtol=1e-15, atol=1e-16)


# ---- ramp ----------------------------------------------------------------------------------
@BOTH
def test_ramp_values_and_schedule(compiled):
    blk, p = make(Ramp, slope=[2, -1], start=1.5, initial=3)
    assert blk.outputs_[0].size == 2 and blk.event_outputs == ["kink"]
    assert y(blk, p, 0.0, compiled).tolist() == [3, 3]
    assert y(blk, p, 1.5, compiled).tolist() == [3, 3]
    assert y(blk, p, 2.0, compiled).tolist() == [4, 2.5]
    assert blk.schedule(p) == [(0, math.inf, 1.5)]
    with pytest.raises(ParameterError) as e:
        make(Ramp, slope=[1, 2], initial=[1, 2, 3])
    assert e.value.param == "slope"


@BOTH
@pytest.mark.parametrize("params", [
    dict(slope=[1.0, -2.0], start=0.5, initial=3.0),
    dict(slope=2.0, start=0.0, initial=[1.0, 2.0, -3.0]),
    dict(slope=[0.5, -0.25, 4.0], start=1.5, initial=[1.0, 0.0, -1.0]),
    dict(slope=-3.0, start=-1.0, initial=0.5),
])
def test_ramp_values_broadcast(params, compiled):
    blk, p = make(Ramp, **params)
    s0 = params["start"]
    k, y0 = np.broadcast_arrays(np.atleast_1d(params["slope"]).astype(float),
                                np.atleast_1d(params["initial"]).astype(float))
    for t in TIMES + [s0, s0 - 1e-13, s0 + 1e-13, s0 - 2.0, s0 + 2.0]:
        exact = [y0[i] + k[i] * (t - s0) if t >= s0 else y0[i] for i in range(k.size)]
        assert y(blk, p, t, compiled).tolist() == exact, t


@pytest.mark.parametrize("method", ["auto", "RK45", "DOP853", "LSODA"])
def test_ramp_integrated(method):
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  r: {{type: ramp, slope: 2, start: 0.7, initial: -1}}
  i: {{type: integrator}}
links: [r.y -> i.u]
solver: {{method: {method}, rtol: 1e-10, atol: 1e-12, final_time: 2}}
record: {{every: 0.1, signals: {{y: r.y, i: i.y}}}}
""")
    r = blocksim.run(d)
    t = r.t
    assert r.stats.events == 1
    assert np.abs(r["y"] - np.where(t < 0.7, -1.0, -1 + 2 * (t - 0.7))).max() < 1e-12
    exact = -t + np.where(t < 0.7, 0.0, (t - 0.7) ** 2)
    assert np.abs(r["i"] - exact).max() < 1e-9


# ---- pulse ---------------------------------------------------------------------------------
@BOTH
def test_pulse_values_on_both_sides_of_each_jump(compiled):
    blk, p = make(Pulse, amplitude=[2, -1], period=0.1, width=0.3, delay=0.25)
    assert blk.event_outputs == ["rise", "fall"]
    assert blk.schedule(p) == [(0, 0.1, 0.25), (1, 0.1, 0.25 + 0.3 * 0.1)]
    assert y(blk, p, 0.0, compiled).tolist() == [0, 0]
    assert y(blk, p, 0.2499, compiled).tolist() == [0, 0]
    for k in range(200):            # at the engine's (rounded) event times
        rise = 0.25 + k * 0.1
        fall = (0.25 + 0.3 * 0.1) + k * 0.1
        assert y(blk, p, rise, compiled).tolist() == [2, -1], k
        assert y(blk, p, fall, compiled).tolist() == [0, 0], k
        assert y(blk, p, rise + 0.015, compiled).tolist() == [2, -1], k
        assert y(blk, p, fall - 1e-6, compiled).tolist() == [2, -1], k
        assert y(blk, p, fall + 0.05, compiled).tolist() == [0, 0], k
        assert y(blk, p, rise - 1e-6, compiled).tolist() == [0, 0], k


@BOTH
@pytest.mark.parametrize("params", [
    dict(amplitude=[1.0, -2.0], period=0.3, width=0.25, delay=0.1),
    dict(amplitude=3.0, period=1.0, width=0.5, delay=0.0),
    dict(amplitude=[0.5, 1.5, -2.5], period=0.7, width=0.9, delay=2.0),
])
def test_pulse_levels(params, compiled):
    blk, p = make(Pulse, **params)
    T, w, d = params["period"], params["width"], params["delay"]
    amp = np.atleast_1d(params["amplitude"]).astype(float)
    low = (0.0 * amp).tolist()          # signed zeros, as the amplitude's
    jumps = [d + (k + f) * T for k in range(20) for f in (0.0, w)]
    for t in [0.0, d - 1e-3, d * 0.5] + list(np.linspace(0.0, 6.0, 97)):
        if min(abs(t - j) for j in jumps) < 1e-6:
            continue                    # the jumps themselves: below
        tau = (t - d) / T
        high = tau >= 0 and tau - math.floor(tau) < w
        assert y(blk, p, t, compiled).tolist() == (amp.tolist() if high else low), t
    for k in range(8):
        rise, fall = d + k * T, d + (k + w) * T
        assert y(blk, p, rise, compiled).tolist() == amp.tolist()
        assert y(blk, p, fall, compiled).tolist() == low
        assert y(blk, p, rise - 1e-6, compiled).tolist() == low
        assert y(blk, p, fall - 1e-6, compiled).tolist() == amp.tolist()


@pytest.mark.parametrize("bad", [dict(period=0), dict(width=0), dict(width=1),
                                 dict(delay=-1)])
def test_pulse_parameter_errors(bad):
    key = next(iter(bad))
    d = blocksim.loads(f"blocksim: 1\nblocks:\n  p: {{type: pulse, {key}: {bad[key]}}}\n")
    with pytest.raises(DiagramError, match=f"parameter '{key}'"):
        blocksim.run(d)


def pulse_integral(t, a, T, w, d):
    """Integral from 0 to t of the pulse (closed form)."""
    s = np.maximum(t - d, 0.0)
    k = np.floor(s / T)
    return a * (k * w * T + np.minimum(s - k * T, w * T))


@pytest.mark.parametrize("method", ["auto", "RK45", "LSODA"])
def test_pulse_integrated(method):
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  p: {{type: pulse, amplitude: 3, period: 0.4, width: 0.25, delay: 0.15}}
  i: {{type: integrator}}
links: [p.y -> i.u]
solver: {{method: {method}, rtol: 1e-10, atol: 1e-12, final_time: 3}}
record: {{every: 0.05, signals: {{y: p.y, i: i.y}}}}
""")
    r = blocksim.run(d)
    assert r.stats.events == 15                   # 8 rises (0.15 ... 2.95), 7 falls
    exact = pulse_integral(r.t, 3, 0.4, 0.25, 0.15)
    # the pulse holds its output between its own events, so the integral of a piecewise
    # constant is exact to rounding (a wrong edge would cost >= 3 * 0.05)
    assert np.abs(r["i"] - exact).max() < 1e-12


def test_pulse_events_activate_other_blocks():
    d = blocksim.loads("""
blocksim: 1
blocks:
  p: {type: pulse, period: 0.5, width: 0.2, delay: 0.1}
  t: {type: time}
  up: {type: samphold, initial: -1}
  down: {type: samphold, initial: -1}
links: [t.y -> up.u, t.y -> down.u]
events: [p.rise -> up, p.fall -> down]
solver: {final_time: 2}
record: {signals: {up: up.y, down: down.y}}
""")
    r = blocksim.run(d)
    assert np.allclose(r["up"][-1], 1.6, rtol=0, atol=1e-12)
    assert np.allclose(r["down"][-1], 1.7, rtol=0, atol=1e-12)
    assert sorted(set(np.round(r["up"], 12))) == [-1, 0.1, 0.6, 1.1, 1.6]

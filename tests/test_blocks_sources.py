"""Sources: constant, time, step, sine, signal, ramp, pulse (unit and end to end)."""
import math

import numpy as np
import pytest

import blocksim
from blocksim.blocks.sources import Constant, Pulse, Ramp, Signal, Sine, Step, Time
from blocksim.engine.testing import instantiate
from blocksim.engine.errors import DiagramError, ParameterError

Z0 = np.zeros(0)


make = instantiate   # a block from parameter values, port sizes set (engine.testing)


def y(blk, p, t):
    return blk.outputs(t, Z0, Z0, (), p)[0]


def test_constant_and_time():
    blk, p = make(Constant, value=[1, 2.5])
    assert blk.outputs_[0].size == 2 and y(blk, p, 3.0).tolist() == [1, 2.5]
    blk, p = make(Time)
    assert blk.time_dependent and y(blk, p, 1.25).tolist() == [1.25]


def test_step_is_right_continuous_and_scheduled():
    blk, p = make(Step, time=0.5, before=[0, 1], after=2)
    assert blk.outputs_[0].size == 2
    assert y(blk, p, 0.4999).tolist() == [0, 1]
    assert y(blk, p, 0.5).tolist() == [2, 2]
    assert blk.schedule(p) == [(0, math.inf, 0.5)]
    with pytest.raises(ParameterError):
        make(Step, before=[1, 2], after=[1, 2, 3])


def test_sine():
    blk, p = make(Sine, amplitude=[1, 2], frequency=3, phase=0.5, bias=-1)
    assert blk.outputs_[0].size == 2
    v = math.sin(3 * 0.7 + 0.5)
    assert np.allclose(y(blk, p, 0.7), [v - 1, 2 * v - 1], rtol=1e-15, atol=0)


def test_signal_uses_t_and_context_values_and_lists():
    blk, p = make(Signal, context={"k": 2.0, "v": [1.0, 3.0]}, expr="k * t + v", size=2)
    assert blk.check_sizes() is None
    # a context list is a vector: k*t + v adds element-wise (a Python list would concatenate)
    assert y(blk, p, 0.5).tolist() == [2.0, 4.0]
    blk, p = make(Signal, context={"v": [1.0, 3.0]}, expr="2 * v")
    assert "set the parameter 'size'" in blk.check_sizes()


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
def test_ramp_values_and_schedule():
    blk, p = make(Ramp, slope=[2, -1], start=1.5, initial=3)
    assert blk.outputs_[0].size == 2 and blk.event_outputs == ["kink"]
    assert y(blk, p, 0.0).tolist() == [3, 3]
    assert y(blk, p, 1.5).tolist() == [3, 3]
    assert y(blk, p, 2.0).tolist() == [4, 2.5]
    assert blk.schedule(p) == [(0, math.inf, 1.5)]
    with pytest.raises(ParameterError) as e:
        make(Ramp, slope=[1, 2], initial=[1, 2, 3])
    assert e.value.param == "slope"


@pytest.mark.parametrize("method", ["LSODA", "RK45", "DOP853"])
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
def test_pulse_values_on_both_sides_of_each_jump():
    blk, p = make(Pulse, amplitude=[2, -1], period=0.1, width=0.3, delay=0.25)
    assert blk.event_outputs == ["rise", "fall"]
    assert blk.schedule(p) == [(0, 0.1, 0.25), (1, 0.1, 0.25 + 0.3 * 0.1)]
    assert y(blk, p, 0.0).tolist() == [0, 0]
    assert y(blk, p, 0.2499).tolist() == [0, 0]
    for k in range(200):            # at the engine's (rounded) event times
        rise = 0.25 + k * 0.1
        fall = (0.25 + 0.3 * 0.1) + k * 0.1
        assert y(blk, p, rise).tolist() == [2, -1], k
        assert y(blk, p, fall).tolist() == [0, 0], k
        assert y(blk, p, rise + 0.015).tolist() == [2, -1], k
        assert y(blk, p, fall - 1e-6).tolist() == [2, -1], k
        assert y(blk, p, fall + 0.05).tolist() == [0, 0], k
        assert y(blk, p, rise - 1e-6).tolist() == [0, 0], k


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


@pytest.mark.parametrize("method", ["LSODA", "RK45"])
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

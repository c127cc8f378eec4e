"""Step-response metrics of studies (engine/study/metrics.py) against closed forms: a first-
order lag (rise time tau ln 9, settling time tau ln 50) and a second-order system (overshoot
exp(-zeta pi / sqrt(1 - zeta^2)); rise and settling times solved on the analytic response)."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from blocksim.engine.study.metrics import MetricError, evaluate_metric

ZETA, WN = 0.3, 10.0
WD = WN * math.sqrt(1 - ZETA ** 2)


def second_order(t):
    phi = math.acos(ZETA)
    return 1 - np.exp(-ZETA * WN * t) / math.sqrt(1 - ZETA ** 2) * np.sin(WD * t + phi)


def metric(text, t, **signals):
    return evaluate_metric("m", text, t, signals, {"tau": 0.2})


def test_first_order_lag_rise_and_settling_times():
    tau, A = 0.2, 3.0
    t = np.linspace(0, 3, 30001)
    y = A * (1 - np.exp(-t / tau))
    # yfinal: the last sample (within 1e-6 of A); given exactly, the closed forms hold tighter
    assert metric("rise_time(y, 3)", t, y=y) == pytest.approx(tau * math.log(9), abs=1e-8)
    assert metric("settling_time(y, 3)", t, y=y) == pytest.approx(tau * math.log(50), abs=1e-8)
    assert metric("rise_time(y)", t, y=y) == pytest.approx(tau * math.log(9), abs=1e-6)
    assert metric("settling_time(y, 3, 0, 0.05)", t, y=y) == pytest.approx(tau * math.log(20),
                                                                            abs=1e-8)
    # 0-100 %: never reaches 100 % exactly before the end
    assert metric("rise_time(y, 3, 0, 0.05, 0.95)", t, y=y) == pytest.approx(
        tau * math.log(19), abs=1e-8)
    assert metric("overshoot(y, 3)", t, y=y) == 0.0
    assert metric("steady_state_error(y, 3)", t, y=y) == pytest.approx(A * math.exp(-15),
                                                                        rel=1e-6)


def test_second_order_overshoot_rise_and_settling_against_the_analytic_response():
    t = np.linspace(0, 3, 30001)
    y = second_order(t)
    os_exact = 100 * math.exp(-ZETA * math.pi / math.sqrt(1 - ZETA ** 2))     # 37.23 %
    assert metric("overshoot(y, 1)", t, y=y) == pytest.approx(os_exact, abs=1e-5)
    t10 = brentq(lambda s: second_order(s) - 0.1, 0, math.pi / WD)
    t90 = brentq(lambda s: second_order(s) - 0.9, 0, math.pi / WD)
    # (linear interpolation between samples 1e-4 apart: 2e-8 s measured; none: 1e-4)
    assert metric("rise_time(y, 1)", t, y=y) == pytest.approx(t90 - t10, abs=1e-7)
    # the last time |y - 1| = 0.02: bracket it on a fine grid of the analytic response
    fine = np.linspace(0, 3, 3_000_001)
    k = np.flatnonzero(np.abs(second_order(fine) - 1) > 0.02)[-1]
    ts = brentq(lambda s: abs(second_order(s) - 1) - 0.02, fine[k], fine[k + 1])
    assert metric("settling_time(y, 1)", t, y=y) == pytest.approx(ts, abs=1e-6)
    # undershoot of a response that dips first: y = 1 - (1 + 2t) e^-t has its minimum
    # 1 - 2 e^-1/2 at t = 1/2
    t2 = np.linspace(0, 30, 300001)
    nmp = 1 - (1 + 2 * t2) * np.exp(-t2)
    assert metric("undershoot(y, 1)", t2, y=nmp) == pytest.approx(
        100 * (2 * math.exp(-0.5) - 1), abs=1e-6)


def test_a_falling_step_a_step_at_a_later_time_and_an_initial_offset():
    tau = 0.2
    t = np.linspace(0, 4, 40001)
    # from 5 down to 2 starting at t = 1: relative to yi = 5, yf = 2
    y = np.where(t < 1, 5.0, 2 + 3 * np.exp(-(t - 1) / tau))
    assert metric("rise_time(after(1, y), 2, 5)", t, y=y) == pytest.approx(tau * math.log(9),
                                                                            abs=1e-8)
    assert metric("settling_time(after(1, y), 2, 5)", t, y=y) == pytest.approx(
        tau * math.log(50), abs=1e-8)
    assert metric("overshoot(after(1, y), 2, 5)", t, y=y) == 0.0


def test_edge_cases_give_nan_or_an_error():
    t = np.linspace(0, 1, 11)
    assert math.isnan(metric("overshoot(y)", t, y=np.zeros(11)))           # yf = yi
    assert math.isnan(metric("settling_time(y, 1)", t, y=t / 2))            # never settles
    assert metric("settling_time(y, 1)", t, y=np.ones(11)) == 0.0           # settled at once
    assert math.isnan(metric("rise_time(y, 2)", t, y=t))                    # never reaches 90 %
    with pytest.raises(MetricError, match="limits"):
        metric("rise_time(y, 1, 0, 0.9, 0.1)", t, y=t)
    with pytest.raises(MetricError, match="threshold"):
        metric("settling_time(y, 1, 0, 0)", t, y=t)

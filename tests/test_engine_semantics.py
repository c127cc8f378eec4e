"""The scheduler's semantics (engine/simulate.py docstring), one sentence at a time.

Every test here runs a whole diagram and compares with an exact solution or an independent
computation.
"""
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
XCOS = ROOT / "tests" / "xcos"


def load(text):
    return blocksim.loads(textwrap.dedent(text), path="d.yaml")


def run(text, check=True, **kw):
    return blocksim.run(load(text), check=check, **kw)


# ---- clocks ----------------------------------------------------------------------------
def test_clock_ticks_exact_after_a_million_ticks():
    """Tick k at k*1e-4 from an integer k: bit-identical to np.arange(n)*1e-4 after 10^6
    ticks (a running sum would be off by ~1e-9 by then), and the held time is the tick time."""
    r = run("""
        blocksim: 1
        blocks:
          clk:  {type: clock, period: 1e-4}
          tm:   {type: time}
          hold: {type: samphold}
        links:
          - tm.y -> hold.u
        events:
          - clk -> hold
        solver: {final_time: 100.00005}
        record:
          on: clk
          signals: {held: hold.y}
        """)
    n = 1_000_001
    assert r.t.size == n
    assert np.array_equal(r.t, np.arange(n) * 1e-4)
    assert np.array_equal(r["held"], r.t)
    assert r.stats.events == n
    assert r.t[-1] == 100.0


CLOCK = """
    blocksim: 1
    blocks:
      clk:  {{type: clock, period: {period}, offset: {offset}}}
      tm:   {{type: time}}
      hold: {{type: samphold, initial: -7}}
    links:
      - tm.y -> hold.u
    events:
      - clk -> hold
    solver: {{final_time: {tf}, start_time: {t0}}}
    record:
      signals: {{held: hold.y}}
    """


@pytest.mark.parametrize("period, offset, t0, tf, first_k", [
    (0.1, 0.05, 0.0, 1.0, 0),      # offset: first tick at the offset
    (0.1, 0.25, 0.0, 1.0, 0),
    (0.1, -0.05, 0.0, 1.0, 1),     # a negative offset: the first tick after the start
    (0.1, 0.0, 0.5, 1.5, 5),       # a later start: ticks keep their k*period grid
])
def test_clock_offsets(period, offset, t0, tf, first_k):
    r = run(CLOCK.format(period=period, offset=offset, t0=t0, tf=tf))
    assert r.t[0] == t0
    # default recording: a sample after every event; ticks are where `held` changes
    k = np.arange(first_k, first_k + 100)
    ticks = offset + k * period
    ticks = ticks[ticks < tf - 1e-10]
    changed = r.t[np.r_[True, np.diff(r["held"]) != 0]]
    changed = changed[changed > t0] if ticks[0] > t0 else changed
    assert np.array_equal(changed, ticks)
    # held = the tick time exactly, and the initial output before the first tick
    held_at = r["held"][np.isin(r.t, ticks)]
    assert np.array_equal(np.unique(held_at), ticks)
    assert np.all(r["held"][r.t < ticks[0]] == -7.0)
    assert r.stats.events == ticks.size


COUNTER = """
    blocksim: 1
    blocks:
      clk: {{type: clock, period: 0.25}}
      one: {{type: constant, value: 1}}
      cnt: {{type: unit_delay, initial: 0}}
      add: {{type: sum}}
    links:
      - cnt.y -> add.u1
      - one.y -> add.u2
      - add.y -> cnt.u
    events:
      - clk -> cnt
    solver: {{final_time: {tf}}}
    record: {{signals: {{n: add.y}}}}
    """


# (1 + 1e-11: the tick at 1 is strictly before the final time, so it runs, as Xcos runs every
# event before tf; it lies within the time tolerance, which merges events, not the end)
@pytest.mark.parametrize("tf, n_events", [(1.0, 4), (1.0 + 1e-11, 5), (1.1, 5), (0.9, 4)])
def test_event_at_final_time_not_executed(tf, n_events):
    r = run(COUNTER.format(tf=tf))
    assert r.stats.events == n_events
    assert r.t[-1] == tf
    # add.y = (number of updates so far) + 1: the last sample shows the executed count
    assert r["n"][-1] == n_events


# ---- sample-and-hold, delays -----------------------------------------------------------
def test_samphold_of_sine_equals_sine_at_ticks():
    r = run("""
        blocksim: 1
        blocks:
          src:  {type: sine, amplitude: 1.5, frequency: 7, phase: 0.3, bias: 0.1}
          clk:  {type: clock, period: 1e-3}
          hold: {type: samphold}
        links:
          - src.y -> hold.u
        events:
          - clk -> hold
        solver: {final_time: 1}
        record:
          on: clk
          signals: {y: hold.y}
        """)
    assert r.t.size == 1000
    exact = 1.5 * np.sin(7 * r.t + 0.3) + 0.1
    assert np.abs(r["y"] - exact).max() <= 1e-15


DELAY_SINE = """
    blocksim: 1
    blocks:
      src: {{type: sine, frequency: 3, phase: 0.2}}
      dly: {{type: time_delay, delay: {T}, initial: 0.5}}
      int: {{type: integrator}}
    links:
      - src.y -> dly.u
      - dly.y -> int.u
    solver: {{method: {method}, rtol: 1e-9, atol: 1e-12, max_step: {hmax}, final_time: 3}}
    record: {{signals: {{y: dly.y, x: int.y}}}}
    """


@pytest.mark.parametrize("method", ["auto", "RK45", "LSODA"])
@pytest.mark.parametrize("T, hmax", [(0.3, 0.1), (0.3, 0.02), (1e-3, 0.1)])
@pytest.mark.slow
def test_time_delay_of_continuous_sine(T, hmax, method):
    r = run(DELAY_SINE.format(T=T, method=method, hmax=hmax))
    t, y = r.t, r["y"]
    # reads within the time tolerance (1e-10) of the start read the start (engine/history.py)
    before = t < T - 1e-10
    assert before.sum() >= 2
    assert np.all(y[before] == 0.5)
    # steps are capped at the delay for a continuous input, even below max_step
    h = min(hmax, T)
    assert r.solver["max_step_used"] == h
    assert np.diff(t).max() <= h * (1 + 1e-9)
    # The history of a continuous input is a cubic through 4 nodes per solver step, so its
    # error is bounded by the step, not by rtol: max|f''''|/4! * max|s(s-1/3)(s-2/3)(s-1)|
    # * h^4 = 81/24 * 0.01235 * h^4 (4.2e-6 at h = 0.1; RK45 takes such steps here, as the
    # sine is not a state its error control sees, and so does auto, non-stiff here; LSODA's
    # steps are shorter: 4e-7).
    bound = 81 / 24 * 0.01235 * h ** 4 + 1e-8
    after = t >= T
    err = np.abs(y[after] - np.sin(3 * (t[after] - T) + 0.2)).max()
    assert err < bound
    if T < hmax or method == "LSODA":
        assert err < 1e-6
    x_exact = np.where(t < T, 0.5 * t,
                       0.5 * T + (np.cos(0.2) - np.cos(3 * (t - T) + 0.2)) / 3)
    assert np.abs(r["x"] - x_exact).max() < max(bound * 3, 1e-7)


def test_feedback_through_time_delay_runs():
    """x' = -x(t - 1), x = 1 before: no algebraic loop; solved by the method of steps."""
    r = run("""
        blocksim: 1
        blocks:
          int: {type: integrator, initial: 1}
          dly: {type: time_delay, delay: 1, initial: 1}
          neg: {type: gain, gain: -1}
        links:
          - int.y -> dly.u
          - dly.y -> neg.u
          - neg.y -> int.u
        solver: {rtol: 1e-10, atol: 1e-12, final_time: 4}
        record: {signals: {x: int.y}}
        """)
    P = np.polynomial.Polynomial
    pieces, prev = [], P([1.0])          # x on [k, k+1] in s = t - k; prev = x(t - 1)
    x0 = 1.0
    for _ in range(4):
        p = (-prev).integ(lbnd=0, k=x0)
        pieces.append(p)
        prev, x0 = p, p(1.0)
    t = r.t
    k = np.minimum(np.floor(t).astype(int), 3)
    exact = np.array([pieces[ki](ti - ki) for ki, ti in zip(k, t)])
    assert np.abs(r["x"] - exact).max() < 1e-7
    assert abs(r["x"][-1] - pieces[3](1.0)) < 1e-7


# ---- order at an event -----------------------------------------------------------------
ORDER = """
    blocksim: 1
    blocks:
      src:  {type: sine, amplitude: 1, frequency: 2*pi, phase: 0.5}
      clk:  {type: clock, period: 0.1}
      hold: {type: samphold}
      dly:  {type: unit_delay, initial: 0}
      one:  {type: constant, value: 1}
      zero: {type: constant, value: 0}
      int:  {type: integrator, reset: true}
    links:
      - src.y -> hold.u
      - hold.y -> dly.u
      - one.y -> int.u
      - zero.y -> int.x0
    events:
      - clk -> [hold, dly, int.reset]
    solver: {final_time: 1}
    record:
      on: clk
      signals: {hold: hold.y, dly: dly.y, int: int.y}
    """


def test_order_at_an_event():
    r = run(ORDER)
    assert r.t.size == 10
    # the hold sees the new value; the unit delay shows the old one (0 at the first tick)
    assert np.abs(r["hold"] - np.sin(2 * np.pi * r.t + 0.5)).max() <= 1e-15
    assert r["dly"][0] == 0.0
    assert np.array_equal(r["dly"][1:], r["hold"][:-1])
    # a reader on the reset event sees the state before the reset: 0.1 after each reset
    assert r["int"][0] == 0.0
    assert np.abs(r["int"][1:] - 0.1).max() <= 1e-12
    # the same values as Xcos (tests/xcos/samphold_unitdelay_order.csv, same clock)
    xc = np.loadtxt(XCOS / "samphold_unitdelay_order.csv", delimiter=",")
    assert np.array_equal(r.t, xc[:, 0])
    assert np.abs(r["hold"] - xc[:, 1]).max() <= 1e-12
    assert np.abs(r["dly"] - xc[:, 2]).max() <= 1e-12
    xr = np.loadtxt(XCOS / "integral_reinit.csv", delimiter=",")
    assert xr[xr[:, 0] == 2][0, 2] == 0.5      # Xcos: pre-reset state on the reset event


def test_reset_takes_effect_at_the_event():
    """Default recording samples after the event: the post-reset state."""
    r = run(ORDER.replace("on: clk\n", ""))
    at_ticks = np.isin(r.t, np.arange(1, 10) * 0.1)
    assert at_ticks.sum() == 9
    assert np.all(r["int"][at_ticks] == 0.0)
    k = np.minimum(np.floor(r.t / 0.1 + 1e-9), 9)      # (no tick at the final time)
    assert np.abs(r["int"] - (r.t - k * 0.1)).max() < 1e-12


# ---- failures --------------------------------------------------------------------------
POLE = """
    blocksim: 1
    blocks:
      s:   {type: signal, expr: '1/(1-t)'}
      int: {type: integrator}
    links:
      - s.y -> int.u
    solver: {final_time: 2}
    record: {signals: {x: int.y}}
    """      # the integral of 1/(1-t): the source's pole at t = 1 ends the run


def test_division_by_zero_fails_with_time_and_block():
    r = run(POLE, check=False)
    assert r.status == "failed"
    e = r.error
    assert e.block == "s"
    assert abs(e.time - 1.0) < 1e-9
    assert "t = 1" in str(e) and "block 's'" in str(e)
    # the data up to the failure is kept
    assert r.t.size > 10
    assert r.t[-1] <= e.time and r.t[-1] > 0.999
    assert np.all(np.isfinite(r["x"]))
    ok = r.t < 0.999                  # (beyond, see test_recorded_times_increase_to_a_blowup)
    assert ok.sum() > 10
    assert np.abs(r["x"][ok] + np.log1p(-r.t[ok])).max() < 1e-3
    # run(..., check=True) raises it, with the partial result attached
    with pytest.raises(blocksim.SimulationError) as exc:
        blocksim.run(load(r"""
            blocksim: 1
            blocks:
              s:   {type: signal, expr: '1/(1-t)'}
              int: {type: integrator}
            links:
              - s.y -> int.u
            solver: {final_time: 2}
            record: {signals: {x: int.y}}
            """))
    assert exc.value.result.status == "failed"


@pytest.mark.parametrize("method", ["RK45", "RK4"])
def test_unstable_loop_fails_naming_the_integrator(method):
    r = run(f"""
        blocksim: 1
        blocks:
          int: {{type: integrator, initial: 1}}
          g:   {{type: gain, gain: 1000}}
        links:
          - int.y -> g.u
          - g.y -> int.u
        solver: {{final_time: 2, method: {method}, step: 1e-2}}
        record: {{signals: {{x: int.y}}}}
        """, check=False)
    assert r.status == "failed"
    assert r.error.block == "int"
    assert 0.6 < r.error.time < 1.2          # e^(1000 t) overflows near t = 0.71
    assert 0 < r.t.size and r.t[-1] <= r.error.time
    assert np.all(np.isfinite(r["x"]))


UNSTABLE_SCRIPT = """
import blocksim
r = blocksim.run(blocksim.loads('''
blocksim: 1
blocks:
  int: {type: integrator, initial: 1}
  g:   {type: gain, gain: 1000}
links:
  - int.y -> g.u
  - g.y -> int.u
solver: {final_time: 2, method: METHOD}
record: {signals: {x: int.y}}
''', path='d.yaml'), check=False)
print(r.status, r.error.block if r.error else None)
"""


def test_unstable_loop_lsoda_fails_instead_of_hanging():
    out = _run_script(UNSTABLE_SCRIPT.replace("METHOD", "LSODA"), timeout=120)
    assert out.split() == ["failed", "int"]


def test_recorded_times_increase_to_a_blowup():
    r = run(POLE, check=False)
    assert r.status == "failed"
    assert np.all(np.diff(r.t) > 0)
    assert r["x"].max() < -np.log(np.finfo(float).eps) + 1


@pytest.mark.parametrize("method", ["BDF", "Radau"])
@pytest.mark.slow
def test_unstable_loop_implicit_solvers_fail_cleanly(method):
    out = _run_script(UNSTABLE_SCRIPT.replace("METHOD", method), timeout=120)
    assert out.split() == ["failed", "int"]


def _run_script(code, timeout):
    """Run a snippet in a fresh interpreter (so a hang cannot hang the test suite)."""
    try:
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           timeout=timeout, cwd=ROOT)
    except subprocess.TimeoutExpired:
        raise AssertionError(f"the run did not end within {timeout} s") from None
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout


def test_nan_from_a_source_names_the_source():
    r = run("""
        blocksim: 1
        blocks:
          s:   {type: signal, expr: 'sqrt(1-t)'}
          int: {type: integrator}
        links:
          - s.y -> int.u
        solver: {final_time: 2}
        record: {signals: {x: int.y}}
        """, check=False)
    assert r.status == "failed"
    assert r.t.size > 0 and r.t[-1] <= r.error.time
    assert r.error.block == "s"


# ---- models are immutable --------------------------------------------------------------
RERUN = """
    blocksim: 1
    blocks:
      src:  {type: sine, frequency: 5}
      clk:  {type: clock, period: 1e-2}
      hold: {type: samphold}
      dly:  {type: time_delay, delay: 0.05}
      cd:   {type: time_delay, delay: 0.03}
      ud:   {type: unit_delay, initial: 3}
      int:  {type: integrator, limits: true, upper: 0.05, lower: -0.05}
      sum:  {type: sum}
    links:
      - src.y -> hold.u
      - hold.y -> dly.u
      - dly.y -> ud.u
      - src.y -> cd.u
      - cd.y -> sum.u1
      - ud.y -> sum.u2
      - sum.y -> int.u
    events:
      - clk -> [hold, ud]
    solver: {final_time: 1}
    record:
      signals: {x: int.y, d: dly.y, c: cd.y, u: ud.y}
    """


def test_model_runs_twice_identically():
    m = blocksim.compile(load(RERUN))
    x0, z0 = m.x0.copy(), m.z0.copy()
    r1 = simulate(m, engine="interpreted")
    r2 = simulate(m, engine="interpreted")
    assert r1.status == r2.status == "ok"
    assert np.array_equal(r1.t, r2.t)
    for k in r1.keys():
        assert np.array_equal(r1[k], r2[k]), k
    assert r1.stats.zero_crossings == r2.stats.zero_crossings > 0
    assert np.array_equal(m.x0, x0) and np.array_equal(m.z0, z0)
    # two final times from one model: the same ticks up to the shorter one
    text = RERUN.replace("signals:", "on: clk\n      signals:")
    m = blocksim.compile(load(text))
    short = simulate(m, final_time=0.5, engine="interpreted")
    long = simulate(m, final_time=1.0, engine="interpreted")
    again = simulate(m, final_time=0.5, engine="interpreted")
    assert short.t.size == 50 and long.t.size == 100
    assert np.array_equal(short.t, long.t[:50])
    for k in ("d", "u"):                       # discrete and held: identical
        assert np.array_equal(short[k], long[k][:50])
    assert np.abs(short["x"] - long["x"][:50]).max() < 1e-9
    assert np.array_equal(short["x"], again["x"])


# ---- zero crossings --------------------------------------------------------------------
def test_integrator_limit_clamps_exactly():
    r = run("""
        blocksim: 1
        blocks:
          one: {type: constant, value: 1}
          int: {type: integrator, limits: true, upper: 0.5}
        links:
          - one.y -> int.u
        solver: {final_time: 1}
        record: {signals: {y: int.y}}
        """)
    t, y = r.t, r["y"]
    assert r.stats.zero_crossings >= 1
    assert np.all(y[t >= 0.5] == 0.5)
    assert np.abs(y[t < 0.5] - t[t < 0.5]).max() <= 1e-12
    # the crossing was located (a sample at t = 0.5 to 1e-10), not stepped over
    assert np.abs(t - 0.5).min() < 1e-10
    assert y.max() == 0.5
    xc = np.loadtxt(XCOS / "integral_limits.csv", delimiter=",")
    r2 = run("""
        blocksim: 1
        blocks:
          one: {type: constant, value: 1}
          int: {type: integrator, limits: true, upper: 0.5, lower: -1}
          rd:  {type: clock, period: 0.05}
        links:
          - one.y -> int.u
        solver: {final_time: 1}
        record: {on: rd, signals: {y: int.y}}
        """)
    # (Xcos logs the tick 14*0.05 at 0.7: it merged with its step event there)
    assert np.abs(r2.t - xc[:, 0]).max() <= 2e-16
    assert np.abs(r2["y"] - xc[:, 1]).max() <= 1e-12


# ---- stats -----------------------------------------------------------------------------
def test_stats():
    r = run("""
        blocksim: 1
        blocks:
          c:    {type: constant, value: 1}
          clk:  {type: clock, period: 0.1}
          rd:   {type: clock, period: 0.03}
          hold: {type: samphold}
          int:  {type: integrator}
        links:
          - c.y -> hold.u
          - hold.y -> int.u
        events:
          - clk -> hold
        solver: {final_time: 1}
        record: {on: rd, signals: {y: int.y}}
        """)
    s = r.stats
    clk_ticks, rd_ticks, common = 10, 34, 4        # 0.1k < 1, 0.03k < 1, both: 0, .3, .6, .9
    assert s.events == clk_ticks + rd_ticks - common
    # every tick of the hold's clock (after t = 0) changes the integrator's input: a cold
    # restart each; the reader's own ticks change nothing the solver reads: hot
    assert s.restarts == clk_ticks - 1
    assert s.continuations == rd_ticks - common
    assert s.recorded_samples == rd_ticks == r.t.size
    assert s.steps >= s.events - 1
    assert s.rhs_evaluations > s.steps
    assert s.zero_crossings == 0
    assert 0 < s.wall_time < 60
    assert np.abs(r["y"] - r.t).max() <= 1e-12          # held 1 from t = 0: y = t


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
def test_an_event_just_before_the_final_time_is_executed(engine):
    """Xcos executes every event strictly before the final time; only one at the final time
    itself (up to rounding) is not: 5e-11 before it, inside the time tolerance, is before."""
    text = """
        blocksim: 1
        blocks:
          clk: {type: clock, period: 0.05}
          one: {type: constant, value: 1}
          n:   {type: unit_delay}
          s:   {type: sum, signs: [1, 1]}
        links: [one.y -> s.u1, n.y -> s.u2, s.y -> n.u]
        events: [clk -> n]
        solver: {final_time: FINAL}
        record: {signals: {count: n.y}}
        """
    before = run(text.replace("FINAL", repr(1.05 + 5e-11)), engine=engine)
    at = run(text.replace("FINAL", "1.05"), engine=engine)
    assert before.stats.events == 22 and at.stats.events == 21     # ticks 0, 0.05, ..., 1.05

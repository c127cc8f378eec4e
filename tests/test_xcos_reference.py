"""blocksim against the Xcos reference runs in tests/xcos (docs/xcos-reference.md).

Each test builds the diagram of one ``tests/xcos/<case>.sce`` in blocksim YAML and compares the
recorded values with the CSV Xcos wrote. Tolerances follow the semantics: discrete and held
values are compared to 1e-12 (Xcos's own values are exact to rounding); integrals of smooth
signals to what the solver tolerance allows. Where blocksim differs from Xcos on purpose, the
difference itself is asserted, with a comment saying why.

The skeleton case is in tests/test_skeleton.py.
"""
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.compile.palette import default_registry

XCOS = Path(__file__).resolve().parent / "xcos"
EXACT = 1e-12


def csv(name):
    return np.loadtxt(XCOS / f"{name}.csv", delimiter=",", ndmin=2)


def run(text, **kw):
    r = blocksim.run(blocksim.loads(text, path="case.yaml"), **kw)
    assert r.status == "ok"
    return r


# ---- b. clock_edges --------------------------------------------------------------------
CLOCK = """
blocksim: 1
blocks:
  clk: {{type: clock, period: 0.1, offset: {offset}}}
  tm:  {{type: time}}
  hold: {{type: samphold}}
links:
  - tm.y -> hold.u
events:
  - clk -> hold
solver: {{final_time: {tf}}}
record:
  on: clk
  signals: {{time_f: tm.y, held: hold.y}}
"""


@pytest.mark.parametrize("run_no, tf", [(1, 1.0), (2, 1.05)])
@pytest.mark.parametrize("offset", [0.0, 0.05])
def test_clock_edges(run_no, tf, offset):
    ref = csv("clock_edges")
    ref = ref[(ref[:, 0] == run_no) & (ref[:, 1] == offset)]
    r = run(CLOCK.format(offset=offset, tf=tf))
    # same ticks, bit for bit: t0 + k*period from an integer k; the tick at tf is not run
    assert r.t.size == ref.shape[0]
    assert np.array_equal(r.t, ref[:, 2])
    assert np.array_equal(r["time_f"], ref[:, 3])
    assert np.array_equal(r["held"], ref[:, 3])     # the hold sees the tick time itself
    k = np.arange(r.t.size)
    expect = np.where(k == 0, offset, offset + k * 0.1)
    assert np.array_equal(r.t, expect)


# ---- c. samphold_unitdelay_order -------------------------------------------------------
ORDER = """
blocksim: 1
blocks:
  src:  {type: sine, amplitude: 1, frequency: 2*pi, phase: 0.5}
  clk:  {type: clock, period: 0.1}
  other: {type: clock, period: 0.1}
  hold: {type: samphold}
  dly:  {type: unit_delay, initial: 0}
links:
  - src.y -> hold.u
  - hold.y -> dly.u
events:
  - clk -> [hold, dly]
solver: {final_time: 1}
record:
  on: RECORDER
  signals: {samphold: hold.y, dollar: dly.y}
"""


def test_samphold_unitdelay_order_same_clock():
    ref = csv("samphold_unitdelay_order")
    r = run(ORDER.replace("RECORDER", "clk"))
    assert np.array_equal(r.t, ref[:, 0])
    # the reader on the same clock sees the new sample of the hold ...
    assert np.abs(r["samphold"] - ref[:, 1]).max() <= EXACT
    assert np.abs(r["samphold"] - np.sin(2 * np.pi * r.t + 0.5)).max() <= 1e-15
    # ... and the previous sample of the unit delay (its initial 0 at t = 0)
    assert np.abs(r["dollar"] - ref[:, 2]).max() <= EXACT
    assert r["dollar"][0] == 0.0
    assert np.array_equal(r["dollar"][1:], r["samphold"][:-1])


def test_samphold_unitdelay_order_independent_clock():
    ref = csv("samphold_unitdelay_order")
    r = run(ORDER.replace("RECORDER", "other"))
    # A reader on an independent clock with the same ticks: blocksim merges ticks within the
    # time tolerance into one event (engine/simulate.py docstring), so it sees what the
    # same-clock reader sees; that is Xcos's "Q" (clock placed after the main clock).
    assert np.abs(r["samphold"] - ref[:, 5]).max() <= EXACT
    assert np.abs(r["dollar"] - ref[:, 6]).max() <= EXACT
    # On purpose: blocksim does not reproduce Xcos's FIFO order among simultaneous clocks
    # (Xcos's "P", placed before the main clock, sees everything one tick late).
    assert np.abs(r["samphold"][1:] - ref[1:, 3]).min() > 0.05
    assert np.array_equal(ref[1:, 3], ref[:-1, 1])     # (what the P column is)


# ---- d. integrator_of_held -------------------------------------------------------------
HELD = """
blocksim: 1
blocks:
  tm:   {type: time}
  clk:  {type: clock, period: 0.1}
  rd:   {type: clock, period: 0.05}
  hold: {type: samphold}
  int:  {type: integrator, initial: 0}
links:
  - tm.y -> hold.u
  - hold.y -> int.u
events:
  - clk -> hold
solver: {final_time: 1, max_step: 1e-2}
record:
  on: rd
  signals: {held: hold.y, integral: int.y}
"""


def test_integrator_of_held():
    ref = csv("integrator_of_held")
    r = run(HELD)
    assert np.array_equal(r.t, ref[:, 0])
    # the 0.05 reader sees the new held value at the common ticks
    assert np.abs(r["held"] - ref[:, 1]).max() <= EXACT
    # the integral of a piecewise-constant input is exact (up to rounding) for any solver
    assert np.abs(r["integral"] - ref[:, 2]).max() <= EXACT
    k = np.floor(r.t / 0.1 + 1e-9)
    exact = 0.005 * k * (k - 1) + 0.1 * k * (r.t - 0.1 * k)
    assert np.abs(r["integral"] - exact).max() <= EXACT


# ---- e. delay_of_step ------------------------------------------------------------------
DELAY = """
blocksim: 1
blocks:
  st:   {type: step, time: 0.3, before: 0, after: 1}
  d1:   {type: time_delay, delay: 0.2, initial: 0}
  tm:   {type: time}
  clk:  {type: clock, period: 0.1}
  hold: {type: samphold}
  d2:   {type: time_delay, delay: 0.2, initial: 0}
  rd:   {type: clock, period: READ_PERIOD, offset: READ_OFFSET}
links:
  - st.y -> d1.u
  - tm.y -> hold.u
  - hold.y -> d2.u
events:
  - clk -> hold
solver: {final_time: 1}
record:
  on: rd
  signals: {step: st.y, delay_step: d1.y, held: hold.y, delay_held: d2.y}
"""

# Xcos's reader tick 30*0.01 = 0.3 comes before the hold's tick 3*0.1 = 0.30000000000000004
# and is executed first (FIFO within the time tolerance); blocksim merges the two into one
# event whose readers see the new sample. Same at 0.6. The held value itself is the same
# (both take TIME = 0.3, the current event time).
FIFO_ROWS = (0.3, 0.6)


def test_delay_of_step_on_grid():
    ref = csv("delay_of_step")
    ref = ref[ref[:, 0] == 0][:, 1:]
    r = run(DELAY.replace("READ_PERIOD", "0.01").replace("READ_OFFSET", "0"))
    assert np.array_equal(r.t, ref[:, 0])
    assert np.array_equal(r["step"], ref[:, 1])
    # the delayed step: 0 before 0.5, the post-jump value 1 at exactly t = 0.5
    assert np.array_equal(r["delay_step"], ref[:, 2])
    assert r["delay_step"][r.t == 0.5][0] == 1.0
    fifo = np.isin(np.round(r.t, 12), FIFO_ROWS)
    assert fifo.sum() == 2
    assert np.abs(r["held"][~fifo] - ref[~fifo, 3]).max() <= EXACT
    # the difference on purpose (see FIFO_ROWS): blocksim's reader sees the new sample
    assert np.allclose(r["held"][fifo], [0.3, 0.6], rtol=0, atol=EXACT)
    assert np.allclose(ref[fifo, 3], [0.2, 0.5], rtol=0, atol=EXACT)
    # the delayed held signal: Xcos's rounding of t - T shows as 3e-15 differences
    assert np.abs(r["delay_held"] - ref[:, 4]).max() <= EXACT
    assert np.all(r["delay_held"][r.t < 0.2 - 1e-12] == 0.0)


def test_delay_of_held_between_buffer_samples():
    """docs/xcos-reference.md finding 8: Xcos interpolates linearly across a jump between
    the buffer entries before it (0.25 at t = 0.495 for the held path); blocksim's
    piecewise-constant history is exact: the held signal at 0.295 is still 0.2."""
    ref = csv("delay_of_step")
    ref = ref[ref[:, 0] == 1][:, 1:]
    r = run(DELAY.replace("READ_PERIOD", "1").replace("READ_OFFSET", "0.495"))
    assert r.t.tolist() == [0.495] == ref[:, 0].tolist()
    assert r["step"][0] == ref[0, 1] == 1.0
    assert r["held"][0] == pytest.approx(ref[0, 3], abs=EXACT)
    assert r["delay_held"][0] == pytest.approx(0.2, abs=EXACT)      # blocksim: exact
    assert ref[0, 4] == pytest.approx(0.25, abs=EXACT)              # Xcos: the ramp
    assert r["delay_step"][0] == 0.0                                 # (same for the step)
    assert ref[0, 2] == pytest.approx(0.5, abs=EXACT)


@pytest.mark.parametrize("engine", ["compiled", "interpreted"])
@pytest.mark.slow
def test_delay_of_step_under_xcos_semantics(engine):
    """semantics: xcos: a piecewise-constant history is read as Xcos's TIME_DELAY reads its
    buffer, linearly from the run's last point before a jump (here the 0.01 reader's tick at
    0.29) to the jump, and coinciding ticks run in Xcos's event queue order (FIFO_ROWS): the
    Xcos run's two readers in one diagram give Xcos's numbers, the delayed step and the held
    signal exactly (0.5 at 0.495; the old sample at 0.3 and 0.6) and the delayed held signal
    to 1.1e-15 (Xcos's rounding of t - T at 0.9)."""
    text = (DELAY.replace("READ_PERIOD", "1").replace("READ_OFFSET", "0.495")
            .replace("  rd:", "  ry:   {type: clock, period: 0.01}\n  rd:")
            .replace("on: rd", "on: [ry, rd]")
            .replace("solver: {final_time: 1}", "solver: {final_time: 1, semantics: xcos}"))
    r = run(text, engine=engine)
    ref = csv("delay_of_step")[:, 1:]
    ref = ref[np.argsort(ref[:, 0], kind="stable")]
    assert np.array_equal(r.t, ref[:, 0])
    assert np.array_equal(r["step"], ref[:, 1])
    assert np.array_equal(r["delay_step"], ref[:, 2])
    assert r["delay_step"][r.t == 0.495][0] == 0.5
    assert np.abs(r["delay_held"] - ref[:, 4]).max() <= 2e-15
    assert r["delay_held"][r.t == 0.495][0] == pytest.approx(0.25, abs=1e-15)
    assert np.array_equal(r["held"], ref[:, 3])
    # the same diagram under the default (exact) semantics: the jump stays a jump
    r = run(text.replace("semantics: xcos", "semantics: exact"), engine=engine)
    assert r["delay_step"][r.t == 0.495][0] == 0.0
    assert r["delay_held"][r.t == 0.495][0] == pytest.approx(0.2, abs=EXACT)


def test_an_unknown_semantics_is_a_clear_error():
    with pytest.raises(blocksim.DiagramError, match="unknown semantics 'xocs'.*exact, xcos"):
        blocksim.compile(blocksim.loads(CLOCK.format(offset=0, tf=1).replace(
            "solver: {final_time: 1}", "solver: {final_time: 1, semantics: xocs}"), path="c.yaml"))


def test_delay_of_step_is_exact():
    """The step holds its output between its events (``holds_output``), so its history is
    piecewise constant: blocksim delays it exactly, where Xcos ramps across the jump
    (finding 8: 0.5 at t = 0.495)."""
    r = run(DELAY.replace("READ_PERIOD", "1").replace("READ_OFFSET", "0.495"))
    assert r["delay_step"][0] == 0.0               # step(0.295) = 0 exactly
    xc = csv("delay_of_step")
    assert xc[xc[:, 0] == 1][0, 3] == pytest.approx(0.5, abs=EXACT)     # Xcos: the ramp
    ref = csv("delay_of_step")
    ref = ref[ref[:, 0] == 0][:, 1:]
    r = run(DELAY.replace("READ_PERIOD", "0.01").replace("READ_OFFSET", "0"))
    assert np.array_equal(r["delay_step"][r.t < 0.5], ref[r.t < 0.5, 2])   # all 0


# ---- f. saturation_zc ------------------------------------------------------------------
def _saturation_zc_param():
    reg = default_registry()
    if "saturation" not in reg:
        pytest.skip("the saturation block is not in the registry yet")
    cls = reg.get("saturation")
    names = {q.name: q for q in cls.parameters}
    zc = [n for n, q in names.items() if q.kind == "bool"]
    if not {"upper", "lower"} <= set(names) or len(zc) != 1:
        pytest.skip(f"saturation parameters not as expected: {sorted(names)}")
    return zc[0]


SAT = """
blocksim: 1
blocks:
  src: {{type: sine, amplitude: 2, frequency: 2*pi}}
  sat: {{type: saturation, upper: 1, lower: -1, {zc}: {on}}}
  int: {{type: integrator}}
  rd:  {{type: clock, period: 0.01}}
links:
  - src.y -> sat.u
  - sat.y -> int.u
solver: {{final_time: 2, rtol: {tol}, atol: {tol}, max_step: 1e-2}}
record:
  on: rd
  signals: {{sat: sat.y, int: int.y}}
"""


def _sat_exact(t):
    """I(t) = integral of sat(2 sin(2 pi s)) from 0 (the closed form of the .sce script)."""
    from scipy.integrate import quad
    f = lambda s: np.clip(2 * np.sin(2 * np.pi * s), -1, 1)  # noqa: E731
    brk = [k / 12 for k in range(1, 24 * 2 + 1)]
    out = []
    for ti in t:
        pts = [b for b in brk if b < ti]
        out.append(quad(f, 0, ti, points=pts or None, limit=200, epsabs=1e-14)[0])
    return np.array(out)


@pytest.mark.parametrize("on, tol, col, xcos_bound, bound", [
    (True, 1e-6, 2, 1e-4, 1e-5), (False, 1e-6, 4, 1e-4, 2e-5),
    (True, 1e-10, 5, 1e-8, 5e-9), (False, 1e-10, 6, 1e-8, 5e-9)])
def test_saturation_zc(on, tol, col, xcos_bound, bound):
    # measured: Xcos 5.5e-5 / 4.2e-9 (LSodar's error, zc on), 5.7e-5 / 3.5e-9 (off); blocksim
    # (auto) 1.3e-11 / 1.3e-11 (zc on), 1.1e-5 / 4.2e-9 (off: the kinks stepped over)
    zc = _saturation_zc_param()
    ref = csv("saturation_zc")
    r = run(SAT.format(zc=zc, on=str(on).lower(), tol=tol))
    assert np.array_equal(r.t, ref[:, 0])
    assert np.abs(r["sat"] - ref[:, 1]).max() <= EXACT       # exact at the ticks
    exact = _sat_exact(r.t)
    assert np.abs(ref[:, col] - exact).max() < xcos_bound
    assert np.abs(r["int"] - exact).max() < bound
    assert np.abs(r["int"] - ref[:, col]).max() < xcos_bound + bound
    # with zero crossing: the 4 kinks per period located (2 periods); without: none
    assert r.stats.zero_crossings == (8 if on else 0)


# ---- g. integral_limits ----------------------------------------------------------------
LIMITS = """
blocksim: 1
blocks:
  one:  {type: constant, value: 1}
  q:    {type: constant, value: 0.25}
  m2:   {type: constant, value: -2}
  st:   {type: step, time: 0.7, before: 1, after: -1}
  i1:   {type: integrator, limits: true, upper: 0.5, lower: -1}
  s2:   {type: sum, signs: "+-"}
  i3:   {type: integrator}
  i4:   {type: integrator, limits: true, upper: 0.5, lower: -1}
  i5:   {type: integrator, limits: true, upper: 0.5, lower: -1}
  rd:   {type: clock, period: 0.05}
links:
  - one.y -> i1.u
  - i1.y -> s2.u1
  - q.y -> s2.u2
  - s2.y -> i3.u
  - st.y -> i4.u
  - m2.y -> i5.u
solver: {final_time: 1, rtol: RTOL, atol: RTOL, max_step: 1e-2}
record:
  on: rd
  signals: {y1: i1.y, y2: s2.y, y3: i3.y, y4: i4.y, y5: i5.y}
"""


def test_integral_limits():
    ref = csv("integral_limits")
    r = run(LIMITS.replace("RTOL", "1e-6"))
    # t = 0.7: the reader tick 14*0.05 = 0.7000000000000001 merges with the step at 0.7 (Xcos
    # executes it at the current time too, and logs t = 0.7)
    assert np.array_equal(r.t, ref[:, 0])
    t = r.t
    # the limits are hit exactly (located zero crossings), no wind-up
    for name, col in (("y1", 1), ("y2", 2), ("y4", 4), ("y5", 5)):
        assert np.abs(r[name] - ref[:, col]).max() <= EXACT, name
    # held exactly once the limits are reached (the crossing is located 5.8e-13 s after the
    # tick at 0.5 by auto: the value there is an ulp inside, within EXACT of Xcos's, above)
    assert np.all(r["y1"][t > 0.5] == 0.5)
    assert np.all(r["y5"][t > 0.5] == -1.0)
    assert np.abs(r["y4"] - np.where(t <= 0.7, np.minimum(t, 0.5), 0.5 - (t - 0.7))).max() \
        <= EXACT
    y3 = np.where(t <= 0.5, t ** 2 / 2 - t / 4, (t - 0.5) / 4)
    # y3 integrates a kinked signal: solver-limited (Xcos: 7.9e-7 at rtol 1e-6)
    assert np.abs(ref[:, 3] - y3).max() < 1e-6
    assert np.abs(r["y3"] - y3).max() < 1e-5
    assert np.abs(r["y3"] - ref[:, 3]).max() < 1e-5
    # tighter tolerance, tighter result (the kink is a located crossing in blocksim)
    r2 = run(LIMITS.replace("RTOL", "1e-10"))
    assert np.abs(r2["y3"] - y3).max() < 1e-9


# ---- h. integral_reinit ----------------------------------------------------------------
REINIT = """
blocksim: 1
blocks:
  one:  {type: constant, value: 1}
  m2:   {type: constant, value: -2}
  int:  {type: integrator, reset: true}
  rst:  {type: clock, period: 1, offset: 0.5}
  rd:   {type: clock, period: 0.05}
links:
  - one.y -> int.u
  - m2.y -> int.x0
events:
  - rst -> int.reset
solver: {final_time: 1}
record:
  on: RECORDER
  signals: {x: int.y}
"""


def test_integral_reinit_reader_on_reset_event():
    ref = csv("integral_reinit")
    ref = ref[ref[:, 0] == 2][:, 1:]
    r = run(REINIT.replace("RECORDER", "rst"))
    # a reader on the reset event itself sees the pre-reset state
    assert r.t.tolist() == ref[:, 0].tolist() == [0.5]
    assert abs(r["x"][0] - ref[0, 1]) <= EXACT
    assert abs(r["x"][0] - 0.5) <= EXACT


def test_integral_reinit_reader_on_other_clock():
    ref = csv("integral_reinit")
    r = run(REINIT.replace("RECORDER", "rd"))
    for reader in (0, 1):
        rr = ref[ref[:, 0] == reader][:, 1:]
        assert np.array_equal(r.t, rr[:, 0])
        at_reset = r.t == 0.5
        assert np.abs(r["x"][~at_reset] - rr[~at_reset, 1]).max() <= 1e-12
        # On purpose (engine/simulate.py: ticks within the time tolerance are one event,
        # readers see the values before the event's state updates): at t = 0.5 the 0.05
        # reader and the reset are one event, so blocksim's reader sees the pre-reset 0.5;
        # Xcos ran the reset event first (FIFO) and its readers see -2.
        assert rr[at_reset, 1].tolist() == [-2.0]
        assert r["x"][at_reset].tolist() == [pytest.approx(0.5, abs=1e-12)]
    t = r.t
    exact = np.where(t <= 0.5, t, -2 + (t - 0.5))
    assert np.abs(r["x"] - exact).max() <= 1e-12


def test_integral_reinit_grid_recording_sees_post_event_value():
    """``record: every`` samples a grid point that is an event time after the event, which is
    what Xcos's readers on another clock saw (x(0.5) = -2)."""
    ref = csv("integral_reinit")
    rr = ref[ref[:, 0] == 0][:, 1:]
    text = REINIT.replace("on: RECORDER", "every: 0.05")
    r = run(text)
    keep = r.t < 1 - 1e-12
    assert np.allclose(r.t[keep], rr[:, 0], rtol=0, atol=1e-15)
    assert np.abs(r["x"][keep] - rr[:, 1]).max() <= 1e-12

"""Recording on several clocks in one run (each Xcos TOWS_c keeps its own clock):
``record: on: [a, b]`` samples at the ticks of either; a signal ``{from: x.y, on: a}`` keeps
clock a's ticks and is NaN at the other clocks' ticks."""
from __future__ import annotations

import numpy as np
import pytest

import blocksim
from blocksim.engine.errors import DiagramError

BOTH = pytest.mark.parametrize("engine", ["interpreted", "compiled"])

TWO = """
blocksim: 1
blocks:
  r: {type: ramp, slope: 1, start: 0}
  a: {type: clock, period: 0.3}
  b: {type: clock, period: 0.2, offset: 0.1}
  ha: {type: samphold}
  hb: {type: samphold}
links: [r.y -> ha.u, r.y -> hb.u]
events: [a -> ha, b -> hb]
solver: {final_time: 1.25}
record:
  RECORD
"""


@BOTH
def test_each_signal_keeps_the_ticks_of_its_own_clock(engine):
    d = blocksim.loads(TWO.replace("RECORD", """signals:
    A: {from: ha.y, on: a}
    B: {from: hb.y, on: b}
    r: r.y"""))
    r = blocksim.run(d, engine=engine)
    ta = np.arange(5) * 0.3                       # 0 .. 1.2
    tb = 0.1 + np.arange(6) * 0.2                 # 0.1 .. 1.1
    # the ticks of both, those at 0.3 and 0.9 shared (one event: their times differ by an ulp)
    assert r.t.size == 9
    assert np.allclose(r.t, [0, 0.1, 0.3, 0.5, 0.6, 0.7, 0.9, 1.1, 1.2], rtol=0, atol=1e-15)
    A, B = np.asarray(r["A"]), np.asarray(r["B"])
    assert np.allclose(r.t[~np.isnan(A)], ta, rtol=0, atol=1e-15)
    assert np.allclose(r.t[~np.isnan(B)], tb, rtol=0, atol=1e-15)
    assert np.array_equal(A[~np.isnan(A)], r.t[~np.isnan(A)])     # the ramp at the tick
    assert np.array_equal(B[~np.isnan(B)], r.t[~np.isnan(B)])
    assert np.array_equal(np.asarray(r["r"]), r.t)     # no clock of its own: every tick


@BOTH
def test_on_a_list_of_clocks_samples_every_signal_at_each_tick(engine):
    d = blocksim.loads(TWO.replace("RECORD", """on: [a, b]
  signals: {A: ha.y, B: hb.y}"""))
    r = blocksim.run(d, engine=engine)
    assert r.t.size == 9 and not np.isnan(np.asarray(r["A"])).any()
    # between its own ticks a sample-hold holds: A at 0.5 is the value taken at 0.3
    assert np.asarray(r["A"])[np.isclose(r.t, 0.5)][0] == pytest.approx(0.3, abs=1e-15)


def test_one_clock_records_as_before():
    d = blocksim.loads(TWO.replace("RECORD", """signals: {A: {from: ha.y, on: a}}"""))
    r = blocksim.run(d)
    assert np.array_equal(r.t, np.arange(5) * 0.3) and not np.isnan(np.asarray(r["A"])).any()


@pytest.mark.parametrize("rec, msg", [
    ("signals: {A: {from: ha.y, on: nope}}", "must name a clock"),
    ("signals: {A: {from: ha.y, at: a}}", "give {from: block.port"),
    ("signals: {A: {on: a}}", "give {from: block.port"),
    ("signals: {A: {from: ha.y, on: [a]}}", "'on' must name a clock"),
])
def test_a_bad_signal_clock_is_one_clear_error(rec, msg):
    with pytest.raises(DiagramError, match=msg.replace("{", r"\{").replace("[", r"\[")):
        blocksim.compile(blocksim.loads(TWO.replace("RECORD", rec)))

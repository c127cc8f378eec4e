"""The events palette (blocks/events.py) and the engine's events fired by blocks
(docs/semantics.md, "Events that blocks fire"): each block's functions as Python and compiled,
then diagrams against hand-computed event times, on both engines where it is cheap."""
import math

import numpy as np
import pytest

import blocksim
from blocksim.blocks.events import (EdgeTrigger, EventCycle, EventDelay, EventSelect,
                                    FreqDiv, IfThenElse, VariableEventDelay, ZeroCrossEvent)
from blocksim.engine.diagram.reader import loads
from blocksim.engine.errors import DiagramError
from blocksim.engine.testing import call_outputs, call_select_modes, call_update, instantiate

BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


@BOTH
def test_if_then_else_and_select_choose_their_branch(compiled):
    blk, p = instantiate(IfThenElse)
    assert [blk.event_output_kind(k).value for k in range(2)] == [1.0, 2.0]
    for u, want in ((0.3, 1.0), (0.0, 2.0), (-2.0, 2.0), (1e-300, 1.0)):
        assert call_outputs(blk, p, np.array([u]), compiled=compiled)[0][0] == want
    blk, p = instantiate(EventSelect, n=3)
    for u, want in ((-4.0, 1.0), (0.9, 1.0), (1.99, 1.0), (2.0, 2.0), (2.7, 2.0), (3.5, 3.0),
                    (1e9, 3.0)):
        assert call_outputs(blk, p, np.array([u]), compiled=compiled)[0][0] == want, u


@BOTH
def test_freq_div_counts_modulo_its_ratio_from_its_phase(compiled):
    blk, p = instantiate(FreqDiv, ratio=3, phase=1)
    z = blk.initial_discrete_state(p).copy()
    seen = []
    for _ in range(7):
        seen.append(call_outputs(blk, p, z=z, compiled=compiled)[0][0])
        _, z = call_update(blk, p, np.zeros(0), z, fired=(True,), compiled=compiled)
    assert seen == [1, 2, 0, 1, 2, 0, 1]
    with pytest.raises(Exception, match="at most ratio - 1"):
        instantiate(FreqDiv, ratio=3, phase=3)


@BOTH
def test_event_delays_program_their_next_time(compiled):
    blk, p = instantiate(EventDelay, delay=0.1, initial=-1)
    z = blk.initial_discrete_state(p).copy()
    assert z[0] == math.inf
    _, z = call_update(blk, p, np.zeros(0), z, t=0.25, fired=(True,), compiled=compiled)
    assert z[0] == 0.25 + 0.1
    blk, p = instantiate(EventDelay, delay=0.1, initial=0.05, counted=True)
    z = blk.initial_discrete_state(p).copy()
    assert z[0] == 0.05
    for k in range(1, 4):          # whenever it is activated: initial + k delay
        _, z = call_update(blk, p, np.zeros(0), z, t=0.5 * k, fired=(True,),
                           compiled=compiled)
        assert abs(z[0] - (0.05 + 0.1 * k)) < 1e-15
    blk, p = instantiate(VariableEventDelay)
    z = blk.initial_discrete_state(p).copy()
    _, z = call_update(blk, p, np.zeros(0), z, np.array([-1.0]), t=1.0, fired=(True,),
                       compiled=compiled)
    assert z[0] == math.inf
    _, z = call_update(blk, p, np.zeros(0), z, np.array([0.5]), t=1.0, fired=(True,),
                       compiled=compiled)
    assert z[0] == 1.5


@BOTH
def test_event_cycle_sends_every_nth_event_to_out2(compiled):
    blk, p = instantiate(EventCycle, delay=0.1, n=3)
    z = blk.initial_discrete_state(p).copy()
    out = []
    for k in range(6):
        before = z[:2].copy()
        _, z = call_update(blk, p, np.zeros(0), z, t=float(k), fired=(True,),
                           compiled=compiled)
        out.append(1 if z[0] != before[0] else 2)
    assert out == [1, 1, 2, 1, 1, 2]


@BOTH
def test_edge_trigger_follows_edgetrigger_tests(compiled):
    for edge, seq, want in (("rising", [0, 1, 1, -1, 0, 2], [1, 0, 0, 1, 1]),
                            ("falling", [0, 1, 1, -1, 0, 2], [0, 0, 1, 0, 0]),
                            ("both", [0, 1, 1, -1, 0, 2], [1, 0, 1, 1, 1])):
        blk, p = instantiate(EdgeTrigger, edge=edge)
        z = blk.initial_discrete_state(p).copy()
        got = []
        for v in seq[1:]:
            if not got:
                z[0] = seq[0]
            got.append(call_outputs(blk, p, np.array([float(v)]), z=z, compiled=compiled)[0][0])
            _, z = call_update(blk, p, np.zeros(0), z, np.array([float(v)]),
                               compiled=compiled)
        assert got == want, edge


@BOTH
def test_zero_cross_event_programs_the_crossing_in_its_direction(compiled):
    for direction, fires in (("rising", (1,)), ("falling", (-1,)), ("both", (1, -1))):
        blk, p = instantiate(ZeroCrossEvent, {"u": 2}, direction=direction)
        assert blk.n_zero_crossings == 2
        for c in (1, -1):
            z = blk.initial_discrete_state(p).copy()
            z = call_select_modes(blk, p, np.zeros(0), z, np.zeros(2), t=0.7,
                                  crossed=np.array([0, c]), compiled=compiled)
            assert z[0] == (0.7 if c in fires else math.inf), (direction, c)
            z = blk.initial_discrete_state(p).copy()      # a fresh choice programs nothing
            z = call_select_modes(blk, p, np.zeros(0), z, np.zeros(2), t=0.7, crossed=None,
                                  compiled=compiled)
            assert z[0] == math.inf


BRANCH = """
blocksim: 1
blocks:
  clk: {type: clock, period: 0.1}
  t: {type: time}
  s: {type: sine, frequency: 3.0, phase: 0.5}
  ite: {type: if_then_else}
  fd: {type: freq_div, ratio: 3, phase: 1}
  ite2: {type: if_then_else, inherit: true}
  g: {type: expression, inputs: 1, expr: "u1 - 1.5"}
  h1: {type: samphold}
  h2: {type: samphold}
  h3: {type: samphold}
  h4: {type: samphold}
  u: {type: event_union, n: 3}
  h5: {type: samphold}
links:
  - s.y -> ite.u
  - ite.branch -> g.u1
  - g.y -> ite2.u
  - t.y -> h1.u, h2.u, h3.u, h4.u, h5.u
events:
  - clk.out -> ite.in, fd.in
  - ite.then -> h1.in
  - ite.else -> h2.in
  - fd.out -> h3.in, u.in1
  - ite2.then -> h4.in, u.in2
  - u.out -> h5.in
solver: {final_time: 2, method: RK4, step: 0.05}
record:
  on: clk
  signals: {then: h1.y, else: h2.y, div: h3.y, inh: h4.y, union: h5.y}
"""


def _last_tick(times, mask):
    """Each row's latest tick time at or before it among the ticks where ``mask`` holds."""
    out, last = [], 0.0
    for t, m in zip(times, mask):
        if m:
            last = t
        out.append(last)
    return np.array(out)


def test_events_fired_at_an_activation_are_part_of_that_event():
    """A reader on the clock sees, at each tick, the sample taken at that very tick by the
    branch the if-then-else chose (Xcos's synchro IFTHEL_f), the frequency divider's (phase 1:
    ticks 2, 5, 8, ...), an inherited if-then-else's and an event union's."""
    r = blocksim.run(loads(BRANCH, "branch.yaml"), engine="interpreted")
    t = r.t
    assert np.array_equal(t, np.arange(20) * 0.1)
    pos = np.sin(3 * t + 0.5) > 0
    assert np.array_equal(r["then"], _last_tick(t, pos))
    assert np.array_equal(r["else"], _last_tick(t, ~pos))
    k = np.arange(20)
    div = (k + 1) % 3 == 0
    assert np.array_equal(r["div"], _last_tick(t, div))
    assert np.array_equal(r["inh"], _last_tick(t, ~pos))   # branch - 1.5 > 0: the else
    assert np.array_equal(r["union"], _last_tick(t, div | ~pos))


PROGRAMMED = """
blocksim: 1
blocks:
  ck: {type: event_delay, delay: 0.1, initial: 0, repeat: true}
  t: {type: time}
  cs: {type: sine, frequency: 3.0, phase: 1.5707963267948966}
  x: {type: integrator}
  zc: {type: zero_cross_event, direction: rising}
  zf: {type: zero_cross_event, direction: falling}
  h1: {type: samphold}
  h2: {type: samphold}
  d: {type: event_delay, delay: 0.05}
  h3: {type: samphold}
  c: {type: constant, value: 0.25}
  vd: {type: event_variable_delay}
  h4: {type: samphold}
  e: {type: end, time: 2.5}
links:
  - cs.y -> x.u
  - x.y -> zc.u, zf.u
  - t.y -> h1.u, h2.u, h3.u, h4.u
  - c.y -> vd.u
events:
  - zc.out -> h1.in, d.in
  - zf.out -> h2.in, vd.in
  - d.out -> h3.in
  - vd.out -> h4.in
solver: {final_time: 4, method: RK45, rtol: 1.0e-10, atol: 1.0e-12}
record:
  on: ck
  signals: {up: h1.y, down: h2.y, delayed: h3.y, var: h4.y}
"""


def _check_programmed(r):
    # the repeating delay adds its ticks up (Xcos's CLOCK_f): 10 ticks of 0.1 make
    # 0.9999999999999999; the end block stops the run at 2.5
    expect = [0.0]
    while expect[-1] + 0.1 < 2.5:
        expect.append(expect[-1] + 0.1)
    assert r.t.tolist() == expect and r.t[10] == 0.9999999999999999
    t = r.t
    up, down = 2 * math.pi / 3, math.pi / 3      # x = sin(3t) / 3 crosses zero there
    assert np.allclose(r["up"], np.where(t >= up, up, 0.0), atol=1e-9, rtol=0)
    assert np.allclose(r["down"], np.where(t >= down, down, 0.0), atol=1e-9, rtol=0)
    assert np.allclose(r["delayed"], np.where(t >= up + 0.05, up + 0.05, 0.0), atol=1e-9,
                       rtol=0)
    assert np.allclose(r["var"], np.where(t >= down + 0.25, down + 0.25, 0.0), atol=1e-9,
                       rtol=0)
    assert r.status == "ok" and r.solver["final_time"] == 2.5


def test_events_at_a_state_s_time_delays_crossings_and_the_end():
    _check_programmed(blocksim.run(loads(PROGRAMMED, "prog.yaml"), engine="interpreted"))


@pytest.mark.slow
def test_events_fired_by_blocks_are_the_same_compiled():
    """Both kinds of fired events and the end, compiled (a new structure: ~15 s)."""
    d = loads(PROGRAMMED, "prog.yaml")
    a = blocksim.run(d, engine="interpreted")
    b = blocksim.run(d, engine="compiled")
    _check_programmed(b)
    assert np.array_equal(a.t, b.t)
    d = loads(BRANCH, "branch.yaml")
    a = blocksim.run(d, engine="interpreted")
    b = blocksim.run(d, engine="compiled")
    for k in ("then", "else", "div", "inh", "union"):
        assert np.array_equal(a[k], b[k]), k


def test_a_recorder_on_an_event_fired_at_activation_samples_only_then():
    text = BRANCH.replace("on: clk", "on: ite.then")
    r = blocksim.run(loads(text, "branch.yaml"), engine="interpreted")
    t = np.arange(20) * 0.1
    assert np.array_equal(r.t, t[np.sin(3 * t + 0.5) > 0])
    assert np.array_equal(r["then"], r.t)


def test_a_continuous_block_cannot_fire_events_at_its_activations():
    text = BRANCH.replace("  - s.y -> ite.u", "  - s.y -> ite.u, ite3.u").replace(
        "  h1: {type: samphold}", "  h1: {type: samphold}\n  ite3: {type: if_then_else, "
        "inherit: true}\n  h6: {type: samphold}").replace(
        "  - ite.then -> h1.in", "  - ite.then -> h1.in\n  - ite3.then -> h6.in").replace(
        "- t.y -> h1.u,", "- t.y -> h6.u, h1.u,")
    with pytest.raises(DiagramError, match="ite3.*continuous"):
        blocksim.run(loads(text, "branch.yaml"), engine="interpreted")

"""time_delay, variable_delay: unit against hand-made histories (engine.run.history.History, in
the Python run; the same histories in the compiled engine's arrays for the compiled run), and
end to end."""
import numpy as np
import pytest

import blocksim
from blocksim.blocks.delay import TimeDelay, VariableDelay
from blocksim.engine.errors import DiagramError
from blocksim.engine.run.history import History
from blocksim.engine.testing import call_outputs, instantiate, history_arrays

make = instantiate   # a block from parameter values, port sizes set (engine.testing)
RUNS = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def y(blk, t, *u, hists, line=0, compiled=False):
    """The block's output at ``t`` reading history ``line`` of ``hists``."""
    H = history_arrays(hists) if compiled else tuple(hists)
    return call_outputs(blk, None, *u, t=t, H=H, lines=(line,), compiled=compiled)[0]


def add_segment(h, f, a, b):
    h.append_segment(a, b, *(np.atleast_1d(f(a + s * (b - a))) for s in (0, 1 / 3, 2 / 3, 1)))


def f_sig(t):
    return np.array([np.sin(3 * t) + 2.0, t * t - 1.0, np.cos(t) * 4.0])


def ramp_history(t_start, t_end):
    """A recorded past u(s) = (10 s, -10 s) on [t_start, t_end] (one continuous segment: its
    cubic reproduces the ramp)."""
    h = History(2, False, None)
    add_segment(h, lambda s: np.array([10.0 * s, -10.0 * s]), t_start, t_end)
    return h


# ---- time_delay ------------------------------------------------------------------------------
def test_time_delay_declarations():
    blk, p = make(TimeDelay, delay=0.25)
    assert [i.name for i in blk.inputs] == ["u"]
    assert blk.outputs_[0].depends_on == ()            # not direct feedthrough
    assert blk.history_inputs == ["u"] and blk.time_dependent
    assert blk.max_history == blk.min_history == 0.25


@RUNS
@pytest.mark.parametrize("initial", [[-1.0, -2.0, -3.0], -3.0])
def test_time_delay_of_a_piecewise_constant_history(initial, compiled):
    blk, p = make(TimeDelay, {"u": 3, "y": 3}, delay=0.15, initial=initial)
    h = History(3, True, None)
    for t, v in ((0.0, [1, 2, 3]), (0.3, [4, 5, 6]), (1.0, [7, 8, 9])):
        h.append_value(t, np.array(v, float))
    u = [1e3, 2e3, 3e3]                                 # the current input is never read
    want_initial = np.broadcast_to(initial, (3,)).tolist()
    for t, want in ((0.0, want_initial), (0.1499, want_initial), (0.15, [1, 2, 3]),
                    (0.4, [1, 2, 3]), (0.45, [4, 5, 6]), (0.45 - 1e-11, [4, 5, 6]),
                    (0.45 - 1e-9, [1, 2, 3]), (1.15, [7, 8, 9]), (50.0, [7, 8, 9])):
        assert y(blk, t, u, hists=[h], compiled=compiled).tolist() == want, t


@RUNS
def test_time_delay_of_a_continuous_history(compiled):
    blk, p = make(TimeDelay, {"u": 3, "y": 3}, delay=0.15, initial=[7.0, 8.0, 9.0])
    h = History(3, False, None, capacity=4)
    edges = [0.0, 0.05, 0.2, 0.2, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7]   # one zero-length segment
    for a, b in zip(edges[:-1], edges[1:]):
        add_segment(h, f_sig, a, b)
    u = np.zeros(3)
    assert y(blk, 0.1, u, hists=[h], compiled=compiled).tolist() == [7.0, 8.0, 9.0]
    for tq in np.linspace(0.0, 0.7, 57):
        got = y(blk, tq + 0.15, u, hists=[h], compiled=compiled)
        # the cubic through four nodes of each step (at most 0.25 long)
        assert np.allclose(got, f_sig(tq), rtol=0, atol=3e-4), tq
        if not compiled:
            continue
        np.testing.assert_allclose(got, y(blk, tq + 0.15, u, hists=[h]), rtol=1e-13,
                                   atol=1e-14)


@RUNS
def test_time_delay_reads_a_pruned_history(compiled):
    """Entries dropped from the front (start > 0, the arrays compacted): reads still find the
    kept ones."""
    blk, p = make(TimeDelay, {"u": 3, "y": 3}, delay=0.15)
    h = History(3, False, 0.3, capacity=4)
    for k in range(40):
        add_segment(h, f_sig, 0.05 * k, 0.05 * (k + 1))
        h.prune(0.05 * (k + 1))
    assert h.start > 0 and h.dropped > 0 and h.t_start > 1.6
    for tq in np.linspace(h.t_start, 2.0, 15):
        got = y(blk, tq + 0.15, np.zeros(3), hists=[h], compiled=compiled)
        assert np.allclose(got, f_sig(tq), rtol=0, atol=1e-6), tq


@RUNS
def test_time_delay_reads_its_own_line(compiled):
    blk, p = make(TimeDelay, {"u": 1, "y": 1}, delay=1.0)
    hs = [History(1, True, None) for _ in range(3)]
    for k, h in enumerate(hs):
        h.append_value(0.0, np.array([10.0 * k]))
    for k in range(3):
        assert y(blk, 2.0, [0.0], hists=hs, line=k, compiled=compiled).tolist() == [10.0 * k]


# ---- variable_delay --------------------------------------------------------------------------
def test_variable_delay_declarations():
    blk, p = make(VariableDelay, max_delay=2.0)
    assert [i.name for i in blk.inputs] == ["u", "delay"]
    assert blk.inputs[1].size == 1
    assert blk.outputs_[0].depends_on is None          # direct feedthrough (both inputs)
    assert blk.history_inputs == ["u"] and blk.max_history == 2.0
    assert blk.min_history is None and blk.time_dependent


@RUNS
def test_variable_delay_reads_the_past_at_t_minus_clamped_delay(compiled):
    blk, p = make(VariableDelay, {"u": 2, "delay": 1, "y": 2}, max_delay=2.0, initial=[7, 8])
    h = [ramp_history(0.0, 3.0)]
    assert y(blk, 3.0, [0, 0], 0.5, hists=h, compiled=compiled) == pytest.approx(
        [25.0, -25.0], rel=1e-14)
    assert y(blk, 3.0, [0, 0], 5.0, hists=h, compiled=compiled) == pytest.approx(
        [10.0, -10.0], rel=1e-14)                                      # clamped to 2
    # negative delay: clamped to 0, t - 0 >= t_end: the current input
    assert y(blk, 3.0, [4, 5], -1.0, hists=h, compiled=compiled).tolist() == [4.0, 5.0]
    # t - d inside the step being taken (after the recorded end): the current input
    assert y(blk, 3.5, [4, 5], 0.25, hists=h, compiled=compiled).tolist() == [4.0, 5.0]
    assert y(blk, 3.5, [4, 5], 0.5, hists=h, compiled=compiled).tolist() == [4.0, 5.0]
    # ... and just before the end, the recorded past
    assert y(blk, 3.5, [4, 5], 0.51, hists=h, compiled=compiled) == pytest.approx(
        [29.9, -29.9], rel=1e-13)
    # before the history starts: initial
    h = [ramp_history(1.5, 3.0)]
    assert y(blk, 3.0, [4, 5], 2.0, hists=h, compiled=compiled).tolist() == [7.0, 8.0]


@RUNS
def test_variable_delay_before_anything_is_recorded(compiled):
    blk, p = make(VariableDelay, {"u": 1, "delay": 1, "y": 1}, max_delay=1.0, initial=-3)
    h = [History(1, True, 1.0)]
    assert y(blk, 0.0, [4], 0.5, hists=h, compiled=compiled).tolist() == [-3.0]
    assert y(blk, 0.0, [4], 0.0, hists=h, compiled=compiled).tolist() == [4.0]
    assert y(blk, 0.0, [4], -2.0, hists=h, compiled=compiled).tolist() == [4.0]


@RUNS
def test_variable_delay_of_a_piecewise_constant_history(compiled):
    blk, p = make(VariableDelay, {"u": 3, "delay": 1, "y": 3}, max_delay=0.6, initial=-1.0)
    h = History(3, True, None)
    v = [f_sig(0.3 * k) for k in range(6)]              # entries at 0, 0.3, ..., 1.5
    for k in range(6):
        h.append_value(0.3 * k, v[k])
    u = np.array([100.0, 200.0, 300.0])
    for t, d, want in ((0.2, 0.3, [-1.0] * 3), (1.0, 0.1, v[3]), (1.0, 0.2, v[2]),
                       (1.0, 3.0, v[1]), (1.5, 0.0, u), (1.6, 0.05, u), (1.6, 0.2, v[4])):
        assert y(blk, t, u, d, hists=[h], compiled=compiled).tolist() == list(want), (t, d)


def test_variable_delay_needs_a_positive_max_delay():
    d = blocksim.loads("""
blocksim: 1
blocks:
  t: {type: time}
  vd: {type: variable_delay, max_delay: 0}
links: [t.y -> vd.u, t.y -> vd.delay]
""")
    with pytest.raises(DiagramError, match="parameter 'max_delay' must be > 0"):
        blocksim.run(d)


def run_delay(u_block, d_block, max_delay, initial=-1.0, final=3.0, max_step=0.02):
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  u: {u_block}
  d: {d_block}
  vd: {{type: variable_delay, max_delay: {max_delay}, initial: {initial}}}
  x: {{type: integrator}}
links: [u.y -> vd.u, d.y -> vd.delay, vd.y -> x.u]
solver: {{rtol: 1e-10, atol: 1e-12, max_step: {max_step}, final_time: {final}}}
record: {{every: 0.05, signals: {{y: vd.y, x: x.y}}}}
""")
    return blocksim.run(d)


def test_variable_delay_of_a_ramp_is_the_shifted_ramp():
    r = run_delay("{type: time}", "{type: constant, value: 0.3}", 1.0)
    t = r.t
    exact = np.where(t < 0.3, -1.0, t - 0.3)
    # the jump at 0.3 itself is only defined to the time tolerance (1e-10): leave it out
    ok = np.abs(t - 0.3) > 1e-9
    assert ok.sum() == t.size - 1
    assert np.abs(r["y"][ok] - exact[ok]).max() < 1e-9
    # and its integral: -t before 0.3, then -0.3 + (t - 0.3)^2 / 2
    ix = np.where(t < 0.3, -t, -0.3 + (t - 0.3) ** 2 / 2)
    assert np.abs(r["x"] - ix).max() < 1e-8


def test_variable_delay_clamps_to_max_delay():
    r = run_delay("{type: time}", "{type: constant, value: 5}", 0.5, initial=0)
    exact = np.where(r.t < 0.5, 0.0, r.t - 0.5)
    ok = np.abs(r.t - 0.5) > 1e-9
    assert np.abs(r["y"][ok] - exact[ok]).max() < 1e-9
    assert r["y"][r.t > 0.6].min() > 0.1


def test_variable_delay_of_a_sine_with_a_varying_delay():
    r = run_delay("{type: sine, frequency: 2}", "{type: sine, amplitude: 0.25, bias: 0.5}", 1.0,
                  initial=0.0, final=6.0)
    t = r.t
    tq = t - (0.5 + 0.25 * np.sin(t))
    exact = np.where(tq < 0, 0.0, np.sin(2 * tq))
    ok = np.abs(tq) > 1e-9
    assert np.abs(r["y"][ok] - exact[ok]).max() < 1e-6

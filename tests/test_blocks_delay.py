"""variable_delay (unit against a fake history, and end to end)."""
import numpy as np
import pytest

import blocksim
from blocksim.blocks.delay import VariableDelay
from blocksim.engine.testing import instantiate
from blocksim.engine.errors import DiagramError

Z0 = np.zeros(0)


make = instantiate   # a block from parameter values, port sizes set (engine.testing)


class FakeHistory:
    """A recorded past u(s) = 10 s on [t_start, t_end]; remembers the queries."""

    def __init__(self, t_start, t_end):
        self.t_start_, self.t_end_ = t_start, t_end
        self.queries = []

    @property
    def t_end(self):
        return self.t_end_

    def at(self, tq):
        self.queries.append(tq)
        if self.t_start_ is None or tq < self.t_start_:
            return None
        return np.array([10.0 * tq, -10.0 * tq])


def y(blk, p, t, u, d, h):
    return blk.outputs(t, Z0, Z0, (np.asarray(u, float), np.array([float(d)])), p, (h,))[0]


def test_variable_delay_declarations():
    blk, p = make(VariableDelay, max_delay=2.0)
    assert [i.name for i in blk.inputs] == ["u", "delay"]
    assert blk.inputs[1].size == 1
    assert blk.outputs_[0].depends_on is None          # direct feedthrough (both inputs)
    assert blk.history_inputs == ["u"] and blk.max_history == 2.0
    assert blk.min_history is None and blk.time_dependent


def test_variable_delay_reads_the_past_at_t_minus_clamped_delay():
    blk, p = make(VariableDelay, {"u": 2, "delay": 1, "y": 2}, max_delay=2.0, initial=[7, 8])
    h = FakeHistory(0.0, 3.0)
    assert y(blk, p, 3.0, [0, 0], 0.5, h).tolist() == [25.0, -25.0]
    assert y(blk, p, 3.0, [0, 0], 5.0, h).tolist() == [10.0, -10.0]     # clamped to 2
    assert h.queries == [2.5, 1.0]
    # negative delay: clamped to 0, t - 0 >= t_end: the current input
    assert y(blk, p, 3.0, [4, 5], -1.0, h).tolist() == [4.0, 5.0]
    # t - d inside the step being taken (after the recorded end): the current input
    assert y(blk, p, 3.5, [4, 5], 0.25, h).tolist() == [4.0, 5.0]
    # before the history starts: initial
    h = FakeHistory(1.5, 3.0)
    assert y(blk, p, 3.0, [4, 5], 2.0, h).tolist() == [7.0, 8.0]


def test_variable_delay_before_anything_is_recorded():
    blk, p = make(VariableDelay, {"u": 1, "delay": 1, "y": 1}, max_delay=1.0, initial=-3)
    h = FakeHistory(None, None)
    assert y(blk, p, 0.0, [4], 0.5, h).tolist() == [-3.0]
    assert y(blk, p, 0.0, [4], 0.0, h).tolist() == [4.0]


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

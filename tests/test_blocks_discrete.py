"""Discrete blocks (clock, sample-and-hold, unit delay) and the scope, unit tests: each
block's one compute function run as Python and compiled by numba (``engine.testing``)."""

import numpy as np
import pytest

import blocksim

from blocksim.blocks.discrete import Clock, SampleHold, UnitDelay
from blocksim.blocks.sinks import Scope
from blocksim.engine.block.api import FUNCTION_NAMES
from blocksim.engine.testing import call_outputs, call_update, instantiate

BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def test_clock_and_scope_compute_nothing():
    for blk, _ in (instantiate(Clock, period=0.1), instantiate(Clock, period=2, offset=1),
                   instantiate(Scope, {"u": 3}), instantiate(Scope, {"u": 1}, name="s")):
        fns = blk.functions()
        assert all(getattr(fns, f) is None for f in FUNCTION_NAMES), blk.type_name
        assert not fns.source and not blk.has_update


def test_clock_schedule():
    blk, p = instantiate(Clock, period=0.25)
    assert blk.event_outputs == ["out"] and blk.schedule(p) == [(0, 0.25, 0.0)]
    blk, p = instantiate(Clock, period=2, offset=1)
    assert blk.schedule(p) == [(0, 2.0, 1.0)]
    with pytest.raises(ValueError, match="period"):
        instantiate(Clock, period=0)


def test_scope_records_under_its_name():
    blk, _ = instantiate(Scope, {"u": 2})
    assert blk.records_as == "b" and [i.name for i in blk.inputs] == ["u"]
    assert blk.outputs_ == []
    blk, _ = instantiate(Scope, {"u": 2}, name="speed")
    assert blk.records_as == "speed"


@BOTH
@pytest.mark.parametrize("n, initial", [(1, 0.0), (3, [1.0, 2.0, 3.0]), (4, 2.5)])
def test_samphold_outputs_its_input(n, initial, compiled):
    blk, p = instantiate(SampleHold, {"u": n, "y": n}, initial=initial)
    assert blk.event_inputs == ["in"] and not blk.has_update
    (y0,) = blk.initial_outputs(p)
    assert y0.tolist() == np.broadcast_to(initial, (n,)).tolist()
    r = np.random.default_rng(n)
    for _ in range(4):
        u = r.standard_normal(n)
        (y,) = call_outputs(blk, p, u, compiled=compiled)
        assert y.tolist() == u.tolist()


@BOTH
@pytest.mark.parametrize("n, initial", [(1, 0.0), (3, [1.0, 2.0, 3.0]), (4, 2.5)])
def test_unit_delay_outputs_its_state_then_stores_its_input(n, initial, compiled):
    blk, p = instantiate(UnitDelay, {"u": n, "y": n}, initial=initial)
    assert blk.outputs_[0].depends_on == () and blk.has_update
    z0 = blk.initial_discrete_state(p)
    assert z0.tolist() == np.broadcast_to(initial, (n,)).tolist()
    assert blk.initial_outputs(p)[0].tolist() == z0.tolist()
    r = np.random.default_rng(10 + n)
    z = z0
    for k in range(4):
        u = r.standard_normal(n)
        (y,) = call_outputs(blk, p, u, z=z, compiled=compiled)
        assert y.tolist() == z.tolist()          # y_k = the value stored at k-1
        for fired in ((True,), ()):
            x2, z2 = call_update(blk, p, None, z, u, fired=fired, compiled=compiled)
            assert x2.size == 0 and z2.tolist() == u.tolist()
        z = z2


def test_event_fires_once_at_its_time():
    from blocksim.blocks.discrete import Event
    blk, p = instantiate(Event, time=0.3)
    assert blk.event_outputs == ["out"] and blk.schedule(p) == [(0, np.inf, 0.3)]


@pytest.mark.parametrize("when, held", [(0.3, 0.6), (0.0, 0.0), (-0.5, None), (1.0, None)])
def test_an_event_samples_a_ramp_once(when, held):
    """A sample-hold of y = 2 t triggered by the one-shot event: 2·time from the event on
    (exactly: the ramp is evaluated at the event's own time), 0 before; an event before the
    start or at the final time never fires."""
    import blocksim
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  r: {{type: ramp, slope: 2, start: 0}}
  ev: {{type: event, time: {when}}}
  h: {{type: samphold}}
  clk: {{type: clock, period: 0.1}}
links: [r.y -> h.u]
events: [ev -> h]
solver: {{final_time: 1}}
record: {{on: clk, signals: {{y: h.y}}}}
""")
    r = blocksim.run(d)
    y = np.asarray(r["y"])
    if held is None:
        assert np.all(y == 0.0)
    else:
        assert np.all(y[r.t >= when] == held) and np.all(y[r.t < when] == 0.0)


@BOTH
def test_discrete_state_space_outputs_then_updates(compiled):
    """y_k = C x_k + D u_k, then x_(k+1) = A x_k + B u_k, against the recursion by hand."""
    from blocksim.blocks.discrete import DiscreteStateSpace
    A = [[0.5, 0.1], [0.0, 0.8]]
    blk, p = instantiate(DiscreteStateSpace, {"u": 1, "y": 1}, A=A, B=[[1.0], [0.5]],
                         C=[[1.0, 2.0]], D=0.2, x0=[0.3, 1.0])
    assert blk.event_inputs == ["in"] and blk.has_update
    z = blk.initial_discrete_state(p)
    assert blk.initial_outputs(p)[0].tolist() == [0.3 + 2.0]          # C x0
    xs = np.array([0.3, 1.0])
    for k, uk in enumerate([1.0, -2.0, 0.5, 4.0]):
        (y,) = call_outputs(blk, p, np.array([uk]), z=z, compiled=compiled)
        assert y[0] == pytest.approx(xs[0] + 2 * xs[1] + 0.2 * uk, abs=1e-15)
        _, z = call_update(blk, p, None, z, np.array([uk]), fired=(True,), compiled=compiled)
        xs = np.array(A) @ xs + np.array([1.0, 0.5]) * uk
        assert np.allclose(z, xs, rtol=0, atol=1e-15)


def test_discrete_state_space_without_feedthrough_breaks_a_loop():
    from blocksim.blocks.discrete import DiscreteStateSpace
    blk, _ = instantiate(DiscreteStateSpace, {"u": 1, "y": 1}, A=[[0.5]], B=[[1.0]],
                         C=[[1.0]])
    assert blk.outputs_[0].depends_on == ()


@pytest.mark.parametrize("engine", ["compiled", "interpreted"])
def test_square_wave_flips_at_each_activation(engine):
    """y = A before the second tick, -A up to the third, ... (output, then update; Xcos's
    GENSQR_f: tests/test_xcos_generated.py)."""
    d = blocksim.loads("""
blocksim: 1
blocks:
  clk: {type: clock, period: 0.1, offset: 0.05}
  sq:  {type: square_wave, amplitude: [2.5, -1]}
events: [clk -> sq]
solver: {final_time: 1}
record: {every: 0.01, signals: {y: sq.y}}
""", path="sq.yaml")
    r = blocksim.run(d, engine=engine)
    k = np.floor((r.t - 0.05) / 0.1 + 1e-9)          # ticks so far (-1 before the first)
    sign = np.where(k < 1, 1.0, np.where(k % 2 == 1, -1.0, 1.0))
    np.testing.assert_array_equal(r["y"], sign[:, None] * np.array([2.5, -1.0]))

"""Routing, sequences, discontinuities and the linear blocks Xcos's palette adds
(blocks/routing.py, sequences.py, discontinuities.py, linear.py): each block's functions
against hand-computed values, as Python and compiled by numba (the compiled runs of
diagrams are tests/test_xcos_palette.py's)."""
import math

import numpy as np
import pytest

import blocksim
from blocksim.blocks.discontinuities import Hysteresis, Quantizer
from blocksim.blocks.linear import DummyState, StateSpaceJump
from blocksim.blocks.routing import MultiportSwitch, Relay, SelectByEvent
from blocksim.blocks.sequences import (Counter, DiscreteDelay, ModuloCounter, Sawtooth,
                                       ShiftRegister)
from blocksim.engine.diagram.reader import loads
from blocksim.engine.testing import (call_derivatives, call_outputs, call_select_modes,
                                     call_update, instantiate)

BOTH = pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=pytest.mark.slow)],
                               ids=["python", "compiled"])
_Z = np.zeros(0)


@BOTH
def test_select_by_event_takes_the_highest_fired_input(compiled):
    blk, p = instantiate(SelectByEvent, {"u1": 2, "u2": 2, "u3": 2, "y": 2}, n=3)
    u = (np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.array([5.0, 6.0]))
    for fired, want in (((True, False, False), [1, 2]), ((True, True, False), [3, 4]),
                        ((False, False, True), [5, 6])):
        assert call_outputs(blk, p, *u, fired=fired, compiled=compiled)[0].tolist() == want
    assert blk.initial_outputs(p)[0].tolist() == [0, 0]


@BOTH
def test_relay_follows_the_last_fired_input(compiled):
    blk, p = instantiate(Relay, {"u1": 1, "u2": 1, "y": 1}, n=2, initial=2)
    z = blk.initial_discrete_state(p)
    u = (np.array([7.0]), np.array([9.0]))
    assert call_outputs(blk, p, *u, z=z, compiled=compiled)[0][0] == 9.0   # initial: u2
    assert call_outputs(blk, p, *u, z=z, fired=(True, False), compiled=compiled)[0][0] == 7.0
    _, z = call_update(blk, p, _Z, z, *u, fired=(True, False), compiled=compiled)
    assert z[0] == 0 and call_outputs(blk, p, *u, z=z, compiled=compiled)[0][0] == 7.0


@BOTH
def test_multiport_switch_rounds_as_mswitch(compiled):
    u = [np.array([10.0]), np.array([20.0]), np.array([30.0])]
    cases = {("round", 1): [(0.4, 10), (1.5, 20), (2.49, 20), (-3, 10), (9, 30)],
             ("int", 0): [(0.9, 10), (1.9, 20), (-0.9, 10)],
             ("ceil", 1): [(1.01, 20), (1.0, 10)], ("floor", 0): [(1.99, 20), (-0.5, 10)]}
    for (rule, base), pairs in cases.items():
        blk, p = instantiate(MultiportSwitch, {"c": 1, "u1": 1, "u2": 1, "u3": 1, "y": 1},
                             n=3, base=base, rule=rule)
        for c, want in pairs:
            y = call_outputs(blk, p, np.array([float(c)]), *u, compiled=compiled)[0][0]
            assert y == want, (rule, base, c)


def _run_counter(blk, p, n, compiled, u=()):
    z = blk.initial_discrete_state(p)
    out = []
    for _ in range(n):
        out.append(float(call_outputs(blk, p, *u, z=z, compiled=compiled)[0][0]))
        _, z = call_update(blk, p, _Z, z, *u, fired=(True,), compiled=compiled)
    return out


@BOTH
def test_counters_count_as_xcos_does(compiled):
    blk, p = instantiate(Counter, minimum=2, maximum=4)
    assert _run_counter(blk, p, 7, compiled) == [2, 3, 4, 2, 3, 4, 2]
    blk, p = instantiate(Counter, minimum=2, maximum=4, direction="decrement")
    assert _run_counter(blk, p, 4, compiled) == [4, 3, 2, 4]
    blk, p = instantiate(ModuloCounter, initial=1, base=3)
    assert _run_counter(blk, p, 5, compiled) == [1, 2, 0, 1, 2]
    blk, p = instantiate(ShiftRegister, initial=[1, 2, 3])
    assert _run_counter(blk, p, 6, compiled, (np.array([9.0]),)) == [1, 2, 3, 9, 9, 9]


@BOTH
def test_sawtooth_is_zero_at_its_event_and_the_time_since_it_after(compiled):
    blk, p = instantiate(Sawtooth)
    z = blk.initial_discrete_state(p)
    assert call_outputs(blk, p, t=0.7, z=z, compiled=compiled)[0][0] == 0.7
    assert call_outputs(blk, p, t=1.0, z=z, fired=(True,), compiled=compiled)[0][0] == 0.0
    _, z = call_update(blk, p, _Z, z, t=1.0, fired=(True,), compiled=compiled)
    assert call_outputs(blk, p, t=1.25, z=z, compiled=compiled)[0][0] == 0.25


@BOTH
def test_quantizer_methods(compiled):
    u = np.array([0.3, -0.3, 0.125, -0.125, 0.49])
    want = {"round": [0.25, -0.25, 0.25, -0.25, 0.5], "trunc": [0.25, -0.25, 0, 0, 0.25],
            "floor": [0.25, -0.5, 0, -0.25, 0.25], "ceil": [0.5, -0.25, 0.25, 0, 0.5]}
    for method, w in want.items():
        blk, p = instantiate(Quantizer, {"u": 5, "y": 5}, step=0.25, method=method)
        assert call_outputs(blk, p, u, compiled=compiled)[0].tolist() == w, method


@BOTH
def test_hysteresis_keeps_its_mode_between_the_thresholds(compiled):
    blk, p = instantiate(Hysteresis, on=0.5, off=-0.5, on_value=1, off_value=-1)
    z = blk.initial_discrete_state(p)
    for u, want in ((0.0, -1), (0.6, 1), (0.0, 1), (-0.5, -1), (0.2, -1)):
        z = call_select_modes(blk, p, _Z, z, np.array([u]), crossed=np.array([1, 0]),
                              compiled=compiled)
        assert call_outputs(blk, p, np.array([u]), z=z, compiled=compiled)[0][0] == want, u


@BOTH
def test_dummy_state_and_the_state_space_jump(compiled):
    blk, p = instantiate(DummyState)
    assert call_derivatives(blk, p, np.zeros(1), t=0.3, compiled=compiled)[0] == math.sin(0.3)
    blk, p = instantiate(StateSpaceJump, A=[[-1]], B=[[1]], C=[[2]], x0=0.5)
    assert [i.name for i in blk.inputs] == ["u", "x_new"] and blk.event_inputs == ["jump"]
    x, _ = call_update(blk, p, np.array([0.5]), _Z, np.array([1.0]), np.array([0.25]),
                       fired=(True,), compiled=compiled)
    assert x.tolist() == [0.25]


DELAY = """
blocksim: 1
blocks:
  t: {type: time}
  d: {type: discrete_delay, period: 0.1, initial: [5, 6]}
  c: {type: clock, period: 0.05, offset: 0.025}
links:
  - t.y -> d.u
solver: {final_time: 1, method: RK4, step: 0.05}
record: {on: c, signals: {y: d.y}}
"""


def test_discrete_delay_outputs_its_input_two_ticks_before():
    r = blocksim.run(loads(DELAY, "delay.yaml"), engine="interpreted")
    tick = np.floor(r.t / 0.1 + 1e-9)       # the last tick: (tick) * 0.1, its k
    want = np.where(tick == 0, 5.0, np.where(tick == 1, 6.0, (tick - 2) * 0.1))
    assert np.allclose(r["y"], want, atol=1e-12, rtol=0)
    with pytest.raises(Exception, match="at least minimum"):
        instantiate(Counter, minimum=3, maximum=2)
    blk, p = instantiate(DiscreteDelay, period=0.2, initial=[1, 2, 3], first=-1)
    assert blk.initial_discrete_state(p).tolist() == [math.inf, 1, 2, 3]


def test_urand_is_scilabs_generator():
    """Scilab's rand() after rand("seed", 0) starts 0.2113249, 0.7560439, 0.0002211 (its
    documented sequence); the normal law's draws have mean 0 and variance 1."""
    from blocksim.blocks.random import draw, urand
    iy, got = 0, []
    for _ in range(3):
        v, iy = urand(iy)
        got.append(round(v, 7))
    assert got == [0.2113249, 0.7560439, 0.0002211]
    z = np.zeros(20001)
    draw(z, True)
    w = z[1:]
    assert abs(w.mean()) < 4 / np.sqrt(w.size) and abs(w.var() - 1) < 4 * np.sqrt(2 / w.size)


@BOTH
def test_random_outputs_a_plus_b_times_the_draw_of_the_activation_before(compiled):
    from blocksim.blocks.random import Random
    blk, p = instantiate(Random, A=[1, 2], B=[10, 0], seed=0)
    z = blk.initial_discrete_state(p)
    assert z[1] == 0.2113248654641211 and blk.initial_outputs(p)[0][0] == 1 + 10 * z[1]
    y = call_outputs(blk, p, z=z, compiled=compiled)[0]
    assert y.tolist() == [1 + 10 * z[1], 2.0]
    _, z2 = call_update(blk, p, _Z, z, fired=(True,), compiled=compiled)
    assert z2[0] != z[0] and 0 <= z2[1] < 1 and z2[1] != z[1]


@BOTH
def test_tables_interpolate_as_xcos(compiled):
    from blocksim.blocks.tables import Curve, Lookup, TimeTable
    blk, p = instantiate(TimeTable, x=[0, 1, 1, 3], y=[1, 3, 5, 9])
    for t, want in ((-1, 1), (0.5, 2), (1, 5), (2, 7), (4, 9)):
        assert call_outputs(blk, p, t=t, compiled=compiled)[0][0] == want, t
    blk, p = instantiate(Lookup, x=[0, 1, 3], y=[0, 2, 1])
    for u, want in ((-1, -2), (0.5, 1), (2, 1.5), (5, 0)):
        assert call_outputs(blk, p, np.array([float(u)]), compiled=compiled)[0][0] == want, u
    blk, p = instantiate(Curve, x=[0, 1, 3], y=[4, 2, 1], order=1, periodic=True)
    z = blk.initial_discrete_state(p)
    assert z.tolist() == [0, 0, 0]
    for t in (0.0, 1.0, 3.0):                 # the points' events: the next one programmed
        _, z = call_update(blk, p, _Z, z, t=t, fired=(), compiled=compiled)
    assert z.tolist() == [4.0, 1, 2]           # the period restarts at 3: next point 3 + 1
    assert call_outputs(blk, p, t=3.5, z=z, compiled=compiled)[0][0] == 3.0
    blk, p = instantiate(Curve, x=[0.5, 1], y=[4, 2], order=0)
    assert call_outputs(blk, p, t=0.2, z=blk.initial_discrete_state(p),
                        compiled=compiled)[0][0] == 0.0


FREE = """
blocksim: 1
blocks:
  s: {type: state_space_free, A: [[0, -1], [1, 0]], C: [[1, 0], [0, 2]], x0: [1, 0]}
solver: {final_time: 2, method: RK45, rtol: 1.0e-10, atol: 1.0e-12}
record: {every: 0.5, signals: {y: s.y}}
"""


def test_a_state_space_without_input_rotates_its_state():
    r = blocksim.run(loads(FREE, "free.yaml"), engine="interpreted")
    y = np.asarray(r["y"])
    assert np.allclose(y[:, 0], np.cos(r.t), atol=1e-8, rtol=0)
    assert np.allclose(y[:, 1], 2 * np.sin(r.t), atol=1e-8, rtol=0)


def test_clss_d_written_as_a_flat_list_is_shaped_rows_of_c_by_columns_of_b():
    from blocksim.engine.xcos.mapping_palette import _d_shaped
    p = _d_shaped({"A": [[0, 1], [0, 0]], "B": [0, 1], "C": [[1, 0], [0, 1]], "D": [0, 0]})
    assert p["D"] == [[0.0], [0.0]]
    p = _d_shaped({"A": [[-1]], "B": [[1, 2]], "C": [[1], [3]], "D": [1, 2, 3, 4]})
    assert p["D"] == [[1.0, 3.0], [2.0, 4.0]]          # column by column, as Scilab's

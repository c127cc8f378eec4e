"""Continuous blocks: integrator (modes, surfaces, reset), transfer_function, state_space
(unit, in the Python and the compiled run, and end to end against scipy)."""
import numpy as np
import pytest
from scipy import signal
from scipy.linalg import expm

import blocksim
from blocksim.blocks.continuous import FREE, HIGH, LOW, Integrator, StateSpace, TransferFunction
from blocksim.engine.testing import (call_derivatives, call_outputs, call_select_modes,
                                     call_update, call_zero_crossings, instantiate)
from blocksim.engine.errors import DiagramError, ParameterError

make = instantiate   # a block from parameter values, port sizes set (engine.testing)
RUNS = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])


def realisation(blk, p, n, m=1, compiled=False):
    """(A, B, C, D) read back from the block's derivatives and outputs (linear probing)."""
    def f(x, u):
        return call_derivatives(blk, p, x, u, compiled=compiled)

    def g(x, u):
        return call_outputs(blk, p, u, x=x, compiled=compiled)[0]
    I, J = np.eye(n), np.eye(m)
    A = np.column_stack([f(I[k], np.zeros(m)) for k in range(n)]) if n else np.zeros((0, 0))
    B = np.column_stack([f(np.zeros(n), J[k]) for k in range(m)])
    C = np.column_stack([g(I[k], np.zeros(m)) for k in range(n)]) if n else None
    D = np.column_stack([g(np.zeros(n), J[k]) for k in range(m)])
    return A, B, C, D


def step_yaml(block, t_step=0.0, final=5.0, solver="rtol: 1e-10, atol: 1e-12", every=0.1,
              extra_blocks="", links="u.y -> sys.u"):
    return blocksim.loads(f"""
blocksim: 1
blocks:
  u: {{type: step, time: {t_step}, before: 0, after: 1}}
  sys: {block}
{extra_blocks}
links: [{links}]
solver: {{{solver}, final_time: {final}}}
record: {{every: {every}, signals: {{y: sys.y}}}}
""")


# ---- integrator ----------------------------------------------------------------------------
def test_integrator_declarations():
    blk, p = make(Integrator, {"u": 3, "y": 3}, initial=[0.1, -0.2, 0.3])
    assert [i.name for i in blk.inputs] == ["u"] and blk.event_inputs == []
    assert blk.outputs_[0].depends_on == ()               # not direct feedthrough
    assert blk.initial_continuous_state(p).tolist() == [0.1, -0.2, 0.3]
    assert blk.initial_discrete_state(p).size == 0 and blk.n_zero_crossings == 0
    f = blk.functions()
    assert f.update is None and f.zero_crossings is None and f.select_modes is None
    assert not blk.has_update
    blk, p = make(Integrator, {"u": 2, "x0": 2, "y": 2}, limits=True, upper=1.0, reset=True)
    assert [i.name for i in blk.inputs] == ["u", "x0"] and blk.event_inputs == ["reset"]
    assert blk.initial_discrete_state(p).tolist() == [FREE, FREE]
    assert blk.n_zero_crossings == 4
    f = blk.functions()
    assert None not in (f.update, f.zero_crossings, f.select_modes) and blk.has_update
    # scalar limits fitted to the state
    blk, p = make(Integrator, {"u": 3, "y": 3}, limits=True, upper=2.0, lower=[-1, -2, -3])
    d = blk.derived(p)
    assert d["upper"].tolist() == [2.0] * 3 and d["lower"].tolist() == [-1.0, -2.0, -3.0]


def test_integrator_limit_errors():
    with pytest.raises(ParameterError) as e:
        make(Integrator, limits=True, upper=1.0, lower=1.0)
    assert e.value.param == "lower"
    with pytest.raises(ParameterError) as e:
        make(Integrator, limits=True, upper=1.0, lower=0.0, initial=2.0)
    assert e.value.param == "initial"


@RUNS
def test_integrator_without_limits(compiled):
    blk, p = make(Integrator, {"u": 3, "y": 3}, initial=[0.1, -0.2, 0.3])
    x = np.array([0.5, -1.5, 2.5])
    (y,) = call_outputs(blk, p, [9.0, 9.0, 9.0], x=x, compiled=compiled)
    assert y.tolist() == x.tolist()
    dx = call_derivatives(blk, p, x, [1.0, -2.0, 3.0], compiled=compiled)
    assert dx.tolist() == [1.0, -2.0, 3.0]
    # a size-1 input drives every element
    assert call_derivatives(blk, p, x, [-0.5], compiled=compiled).tolist() == [-0.5] * 3


@RUNS
def test_integrator_limits_outputs_derivatives_and_surfaces(compiled):
    blk, p = make(Integrator, {"u": 3, "y": 3}, initial=[0.1, 0.2, 0.3], limits=True,
                  upper=[1.0, 2.0, 0.5], lower=[-1.0, 0.0, -3.0])
    x = np.array([0.3, 0.4, 0.2])
    z = np.array([HIGH, LOW, FREE])
    u = np.array([2.0, -3.0, 4.0])
    # held at a limit: the output is the limit (not x) and the state does not move
    (y,) = call_outputs(blk, p, u, x=x, z=z, compiled=compiled)
    assert y.tolist() == [1.0, 0.0, 0.2]
    assert call_derivatives(blk, p, x, u, z=z, compiled=compiled).tolist() == [0.0, 0.0, 4.0]
    # free: x - upper, x - lower; held high: (u, +1 below); held low: (-1 above, u)
    g = call_zero_crossings(blk, p, x, z, u, compiled=compiled)
    assert g == pytest.approx([2.0, -1.0, 0.2 - 0.5, 1.0, -3.0, 0.2 + 3.0], rel=0, abs=1e-15)
    g = call_zero_crossings(blk, p, x, z, [-0.7], compiled=compiled)       # size-1 input
    assert g == pytest.approx([-0.7, -1.0, -0.3, 1.0, -0.7, 3.2], rel=0, abs=1e-15)
    # a mode other than the three: neither surface is active
    g = call_zero_crossings(blk, p, x, [0.5, 0.5, 0.5], u, compiled=compiled)
    assert g.tolist() == [-1.0] * 3 + [1.0] * 3
    # infinite limits: the free surfaces stay infinite (never cross)
    blk, p = make(Integrator, {"u": 1, "y": 1}, limits=True, lower=-2.0)
    g = call_zero_crossings(blk, p, [5.0], [FREE], [1.0], compiled=compiled)
    assert g.tolist() == [-np.inf, 7.0]


@RUNS
def test_integrator_select_modes_fresh(compiled):
    blk, p = make(Integrator, {"u": 6, "y": 6}, limits=True, upper=1.0, lower=-1.0)
    x = np.array([1.0, 1.5, -1.0, -1.0, 1.0, 0.0])
    du = np.array([1.0, 0.5, -2.0, 1.0, -1.0, 1.0])
    z0 = np.array([LOW, FREE, HIGH, LOW, HIGH, HIGH])       # ignored when fresh
    z = call_select_modes(blk, p, x, z0, du, compiled=compiled)
    # at (or beyond) a limit and pushed outward: held; otherwise free
    assert z.tolist() == [HIGH, HIGH, LOW, FREE, FREE, FREE]
    z = call_select_modes(blk, p, x, z0, [0.0], compiled=compiled)    # u = 0 pushes nowhere
    assert z.tolist() == [FREE] * 6


@RUNS
def test_integrator_select_modes_every_transition(compiled):
    n = 2
    blk, p = make(Integrator, {"u": n, "y": n}, limits=True, upper=1.0, lower=-1.0)
    x = np.zeros(n)
    du = np.array([1.0, -1.0])

    def expected(z0, chi, clo, d):
        if z0 == FREE:
            if chi > 0:
                return HIGH if d > 0 else FREE
            if clo < 0:
                return LOW if d < 0 else FREE
            return FREE
        if z0 == HIGH:
            return FREE if chi < 0 else HIGH
        return FREE if clo > 0 else LOW

    for z0 in (LOW, FREE, HIGH):
        for chi in (-1, 0, 1):
            for clo in (-1, 0, 1):
                crossed = [chi] * n + [clo] * n
                z = call_select_modes(blk, p, x, [z0] * n, du, crossed=crossed,
                                      compiled=compiled)
                assert z.tolist() == [expected(z0, chi, clo, d) for d in du], (z0, chi, clo)


@RUNS
def test_integrator_reset(compiled):
    blk, p = make(Integrator, {"u": 3, "x0": 3, "y": 3}, reset=True)
    x, z = np.array([1.0, 2.0, 3.0]), np.zeros(0)
    nx, nz = call_update(blk, p, x, z, [0.0] * 3, [7.0, -8.0, 9.0], fired=(True,),
                         compiled=compiled)
    assert nx.tolist() == [7.0, -8.0, 9.0] and nz.size == 0
    nx, _ = call_update(blk, p, x, z, [0.0] * 3, [7.0, -8.0, 9.0], fired=(False,),
                        compiled=compiled)
    assert nx.tolist() == [1.0, 2.0, 3.0]
    nx, _ = call_update(blk, p, x, z, [0.0] * 3, [4.0], fired=(True,), compiled=compiled)
    assert nx.tolist() == [4.0] * 3                       # a size-1 x0 resets every element
    # with limits the new state is clipped to them (NaN stays NaN, as np.clip); modes kept
    blk, p = make(Integrator, {"u": 4, "x0": 4, "y": 4}, limits=True, upper=[1.0, 2.0, 0.5, 1.0],
                  lower=-0.5, reset=True)
    z = np.array([HIGH, FREE, LOW, FREE])
    nx, nz = call_update(blk, p, np.zeros(4), z, [0.0] * 4, [5.0, 1.5, -9.0, np.nan],
                         fired=(True,), compiled=compiled)
    assert nx[:3].tolist() == [1.0, 1.5, -0.5] and np.isnan(nx[3])
    assert nz.tolist() == z.tolist()


# ---- transfer_function ---------------------------------------------------------------------
@pytest.mark.parametrize("num, den", [
    ([1], [1, 1]),
    ([2, 3], [1, 2, 5]),
    ([1, 0, 4], [2, 3, 1, 7]),          # den not monic
    ([3, 1, 2], [1, 4, 5]),             # biproper: feedthrough
    ([0, 0, 1], [1, 1]),                # leading zeros in num are ignored
])
@RUNS
def test_transfer_function_realises_num_over_den(num, den, compiled):
    blk, p = make(TransferFunction, {"u": 1, "y": 1}, num=num, den=den)
    n = len(den) - 1
    assert blk.initial_continuous_state(p).tolist() == [0.0] * n
    A, B, C, D = realisation(blk, p, n, compiled=compiled)
    got_num, got_den = signal.ss2tf(A, B, C, D)
    want_num, want_den = signal.normalize(np.trim_zeros(np.asarray(num, float), "f"), den)
    want_num = np.concatenate([np.zeros(n + 1 - np.size(want_num)), np.ravel(want_num)])
    assert np.allclose(got_den, want_den, rtol=0, atol=1e-12)
    assert np.allclose(np.ravel(got_num), want_num, rtol=0, atol=1e-12)
    strictly_proper = np.trim_zeros(np.asarray(num, float), "f").size < len(den)
    assert blk.outputs_[0].depends_on == (() if strictly_proper else None)


@RUNS
def test_transfer_function_coefficients_by_hand(compiled):
    # (2 s + 3) / (2 s^2 + 4 s + 10) = (s + 1.5) / (s^2 + 2 s + 5): a = (2, 5), c = (1, 1.5)
    blk, p = make(TransferFunction, num=[2, 3], den=[2, 4, 10])
    x = np.array([0.5, -2.0])
    (y,) = call_outputs(blk, p, [np.nan], x=x, compiled=compiled)   # u is not read
    assert y.tolist() == [0.5 * 1.0 - 2.0 * 1.5]
    dx = call_derivatives(blk, p, x, [3.0], compiled=compiled)
    assert dx.tolist() == [3.0 - (2.0 * 0.5 + 5.0 * -2.0), 0.5]
    # biproper: (3 s + 1) / (s + 2) = 3 + (1 - 6) / (s + 2): c = -5, d = 3
    blk, p = make(TransferFunction, num=[3, 1], den=[1, 2])
    (y,) = call_outputs(blk, p, [2.0], x=[0.25], compiled=compiled)
    assert y.tolist() == [-5.0 * 0.25 + 3.0 * 2.0]


@RUNS
def test_transfer_function_static_gain(compiled):
    blk, p = make(TransferFunction, {"u": 1, "y": 1}, num=[3], den=[2])
    assert blk.initial_continuous_state(p).size == 0
    assert blk.functions().derivatives is None
    assert call_outputs(blk, p, 4.0, compiled=compiled)[0].tolist() == [6.0]
    assert blk.outputs_[0].depends_on is None


def test_transfer_function_improper_or_zero_den_is_an_error():
    with pytest.raises(ParameterError) as e:
        make(TransferFunction, num=[1, 0, 0], den=[1, 1])
    assert e.value.param == "num" and "improper" in str(e.value)
    with pytest.raises(ParameterError) as e:
        make(TransferFunction, num=[1], den=[0, 0])
    assert e.value.param == "den"
    d = step_yaml("{type: transfer_function, num: [1, 2, 3], den: [1, 1]}")
    with pytest.raises(DiagramError, match="parameter 'num'.*improper"):
        blocksim.run(d)


def test_transfer_function_first_order_step_response():
    r = blocksim.run(step_yaml("{type: transfer_function, num: [1], den: [1, 1]}",
                               solver="rtol: 1e-8, atol: 1e-10"))
    assert np.abs(r["y"] - (1 - np.exp(-r.t))).max() < 1e-6
    # the step at 0.5 (an event): the response starts exactly there
    r = blocksim.run(step_yaml("{type: transfer_function, num: [1], den: [1, 1]}", t_step=0.5))
    exact = np.where(r.t >= 0.5, 1 - np.exp(-(r.t - 0.5)), 0.0)
    assert np.abs(r["y"] - exact).max() < 1e-8


@pytest.mark.parametrize("num, den", [([2, 3], [1, 2, 5]), ([3, 1, 2], [1, 4, 5]),
                                      ([1, 0, 4], [2, 3, 1, 7.5])])
def test_transfer_function_step_response_matches_scipy(num, den):
    r = blocksim.run(step_yaml(f"{{type: transfer_function, num: {num}, den: {den}}}",
                               final=8.0))
    _, y_ref = signal.step(signal.TransferFunction(num, den), T=r.t)
    # scipy's step evaluates the exact matrix exponential: compare at a tight tolerance
    assert np.abs(r["y"] - y_ref).max() < 1e-8


def test_transfer_function_in_a_feedback_loop():
    # strictly proper: no algebraic loop; 1/(s+1) with unit negative feedback is 1/(s+2)
    d = blocksim.loads("""
blocksim: 1
blocks:
  u: {type: step, time: 0}
  e: {type: sum, signs: "+-"}
  g: {type: transfer_function, num: [1], den: [1, 1]}
links: [u.y -> e.u1, e.y -> g.u, g.y -> e.u2]
solver: {rtol: 1e-10, atol: 1e-12, final_time: 3}
record: {every: 0.1, signals: {y: g.y}}
""")
    r = blocksim.run(d)
    assert np.abs(r["y"] - 0.5 * (1 - np.exp(-2 * r.t))).max() < 1e-8
    # biproper: direct feedthrough closes an algebraic loop
    d2 = blocksim.loads("""
blocksim: 1
blocks:
  u: {type: step, time: 0}
  e: {type: sum, signs: "+-"}
  g: {type: transfer_function, num: [1, 0], den: [1, 1]}
links: [u.y -> e.u1, e.y -> g.u, g.y -> e.u2]
""")
    with pytest.raises(DiagramError, match="algebraic loop"):
        blocksim.run(d2)


# ---- state_space ---------------------------------------------------------------------------
A2 = [[0.0, 1.0], [-4.0, -0.4]]
B2 = [[0.0, 1.0], [1.0, 0.0]]
C2 = [[1.0, 0.0], [0.5, 2.0], [0.0, 1.0]]
D2 = [[0.0, 0.0], [0.0, 3.0], [0.0, 0.0]]


@RUNS
def test_state_space_matrices_and_feedthrough(compiled):
    blk, p = make(StateSpace, {"u": 2, "y": 3}, A=A2, B=B2, C=C2, D=D2, x0=[1, -1])
    assert [i.size for i in blk.inputs] == [2] and blk.outputs_[0].size == 3
    assert blk.outputs_[0].depends_on is None
    assert blk.initial_continuous_state(p).tolist() == [1.0, -1.0]
    A, B, C, D = realisation(blk, p, 2, 2, compiled=compiled)
    assert np.array_equal(A, A2) and np.array_equal(B, B2)
    assert np.array_equal(C, C2) and np.array_equal(D, D2)
    blk, p = make(StateSpace, {"u": 2, "y": 3}, A=A2, B=B2, C=C2)   # D = 0
    assert blk.outputs_[0].depends_on == ()
    assert blk.initial_continuous_state(p).tolist() == [0.0, 0.0]
    assert realisation(blk, p, 2, 2, compiled=compiled)[3].tolist() == [[0, 0]] * 3
    # without feedthrough the input is not read at all
    (y,) = call_outputs(blk, p, [np.nan, np.inf], x=[1.0, 2.0], compiled=compiled)
    assert y.tolist() == [1.0, 4.5, 2.0]
    # one input: B may be written as a row
    blk, p = make(StateSpace, {"u": 1, "y": 1}, A=A2, B=[0, 1], C=[1, 0])
    assert realisation(blk, p, 2, 1, compiled=compiled)[1].tolist() == [[0.0], [1.0]]


@RUNS
def test_state_space_by_hand(compiled):
    A = [[-1, 2, 0], [0.5, -3, 1], [1, 1, -2]]
    B = [[1, 0], [0, 2], [1, -1]]
    C = [[1, 0, 1], [0, 1, 0]]
    D = [[0, 1], [1, 0]]
    blk, p = make(StateSpace, A=A, B=B, C=C, D=D, x0=0.5)
    assert blk.initial_continuous_state(p).tolist() == [0.5] * 3
    x, u = np.array([1.0, -2.0, 3.0]), np.array([4.0, -5.0])
    dx = call_derivatives(blk, p, x, u, compiled=compiled)
    assert dx.tolist() == [-1 - 4 + 0 + 4, 0.5 + 6 + 3 - 10, 1 - 2 - 6 + 4 + 5]
    (y,) = call_outputs(blk, p, u, x=x, compiled=compiled)
    assert y.tolist() == [1 + 3 - 5, -2 + 4]


@pytest.mark.parametrize("bad, param", [
    (dict(A=[[1, 2, 3], [4, 5, 6]]), "A"),
    (dict(B=[[1], [2], [3]]), "B"),
    (dict(C=[[1, 2, 3]]), "C"),
    (dict(D=[[1, 2]]), "D"),
    (dict(x0=[1, 2, 3]), "x0"),
])
def test_state_space_shape_errors(bad, param):
    vals = dict(A=A2, B=[[0], [1]], C=[[1, 0]], D=0, x0=0)
    vals.update(bad)
    with pytest.raises(ParameterError) as e:
        make(StateSpace, **vals)
    assert e.value.param == param


def test_state_space_shape_error_in_a_diagram():
    d = step_yaml("{type: state_space, A: [[0, 1], [-1, 0]], B: [[1], [2], [3]], C: [[1, 0]]}")
    with pytest.raises(DiagramError, match="parameter 'B': B must have 2 rows"):
        blocksim.run(d)


def test_state_space_step_response_matches_matrix_exponential():
    A = np.array(A2)
    B = np.array([[0.0], [2.0]])
    C = np.array([[1.0, 0.5]])
    D = np.array([[0.25]])
    x0 = np.array([1.0, -0.5])
    r = blocksim.run(step_yaml(f"{{type: state_space, A: {A2}, B: {B.tolist()}, "
                               f"C: {C.tolist()}, D: 0.25, x0: {x0.tolist()}}}", final=6.0))
    Ainv = np.linalg.inv(A)
    exact = np.array([(C @ (expm(A * t) @ x0 + Ainv @ (expm(A * t) - np.eye(2)) @ B[:, 0])
                       + D[:, 0])[0] for t in r.t])
    assert np.abs(r["y"] - exact).max() < 1e-8


def test_state_space_matches_lsim_with_a_sine_input():
    A = [[-1.0, 2.0], [-3.0, -0.5]]
    d = blocksim.loads(f"""
blocksim: 1
blocks:
  u: {{type: sine, frequency: 3}}
  sys: {{type: state_space, A: {A}, B: [[1], [0]], C: [[0, 1]]}}
links: [u.y -> sys.u]
solver: {{rtol: 1e-10, atol: 1e-12, final_time: 5}}
record: {{every: 0.001, signals: {{y: sys.y}}}}
""")
    r = blocksim.run(d)
    _, y_ref, _ = signal.lsim((np.array(A), [[1], [0]], [[0, 1]], [[0]]), np.sin(3 * r.t), r.t)
    # lsim holds the input linear between samples (1e-3 apart): its own error is ~1e-7
    assert np.abs(r["y"] - y_ref).max() < 1e-6

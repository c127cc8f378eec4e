"""Continuous blocks: transfer_function, state_space (unit and end to end against scipy)."""
import numpy as np
import pytest
from scipy import signal
from scipy.linalg import expm

import blocksim
from blocksim.blocks.continuous import StateSpace, TransferFunction
from blocksim.engine.testing import instantiate
from blocksim.engine.errors import DiagramError, ParameterError

Z0 = np.zeros(0)


make = instantiate   # a block from parameter values, port sizes set (engine.testing)


def realisation(blk, p, n, m=1):
    """(A, B, C, D) read back from the block's derivatives and outputs (linear probing)."""
    def f(x, u):
        return np.asarray(blk.derivatives(0.0, x, Z0, (u,), p), float)

    def g(x, u):
        return np.asarray(blk.outputs(0.0, x, Z0, (u,), p)[0], float)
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


# ---- transfer_function ---------------------------------------------------------------------
@pytest.mark.parametrize("num, den", [
    ([1], [1, 1]),
    ([2, 3], [1, 2, 5]),
    ([1, 0, 4], [2, 3, 1, 7]),          # den not monic
    ([3, 1, 2], [1, 4, 5]),             # biproper: feedthrough
    ([0, 0, 1], [1, 1]),                # leading zeros in num are ignored
])
def test_transfer_function_realises_num_over_den(num, den):
    blk, p = make(TransferFunction, {"u": 1, "y": 1}, num=num, den=den)
    n = len(den) - 1
    assert blk.initial_continuous_state(p).tolist() == [0.0] * n
    A, B, C, D = realisation(blk, p, n)
    got_num, got_den = signal.ss2tf(A, B, C, D)
    want_num, want_den = signal.normalize(np.trim_zeros(np.asarray(num, float), "f"), den)
    want_num = np.concatenate([np.zeros(n + 1 - np.size(want_num)), np.ravel(want_num)])
    assert np.allclose(got_den, want_den, rtol=0, atol=1e-12)
    assert np.allclose(np.ravel(got_num), want_num, rtol=0, atol=1e-12)
    strictly_proper = np.trim_zeros(np.asarray(num, float), "f").size < len(den)
    assert blk.outputs_[0].depends_on == (() if strictly_proper else None)


def test_transfer_function_static_gain():
    blk, p = make(TransferFunction, {"u": 1, "y": 1}, num=[3], den=[2])
    assert blk.initial_continuous_state(p).size == 0
    assert blk.outputs(0.0, Z0, Z0, (np.array([4.0]),), p)[0].tolist() == [6.0]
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


def test_state_space_matrices_and_feedthrough():
    blk, p = make(StateSpace, {"u": 2, "y": 3}, A=A2, B=B2, C=C2, D=D2, x0=[1, -1])
    assert [i.size for i in blk.inputs] == [2] and blk.outputs_[0].size == 3
    assert blk.outputs_[0].depends_on is None
    assert blk.initial_continuous_state(p).tolist() == [1.0, -1.0]
    A, B, C, D = realisation(blk, p, 2, 2)
    assert np.array_equal(A, A2) and np.array_equal(B, B2)
    assert np.array_equal(C, C2) and np.array_equal(D, D2)
    blk, p = make(StateSpace, {"u": 2, "y": 3}, A=A2, B=B2, C=C2)   # D = 0
    assert blk.outputs_[0].depends_on == ()
    assert blk.initial_continuous_state(p).tolist() == [0.0, 0.0]
    assert realisation(blk, p, 2, 2)[3].tolist() == [[0, 0]] * 3
    # one input: B may be written as a row
    blk, p = make(StateSpace, {"u": 1, "y": 1}, A=A2, B=[0, 1], C=[1, 0])
    assert realisation(blk, p, 2, 1)[1].tolist() == [[0.0], [1.0]]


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

"""The paper's domain blocks, each against its equation and an independent computation."""
import numpy as np
import pytest
from scipy.linalg import expm

import blocksim
from blocksim.blocks.control import DCMotorInverse, PDTracking, PIDTracking
from blocksim.blocks.friction import LinearDrag, TissueFriction
from blocksim.blocks.motor import DCMotor, Inertia
from blocksim.blocks.rfpt import RFPTDeformer
from blocksim.engine.testing import call_derivatives, call_outputs, call_state_outputs, instantiate

PAPER = dict(R=1.0, L=0.5, Theta=0.01, b=0.1, K=0.01, m=0.01, g=9.81, S=0.05, nu=0.1)


# ---- DC motor (eq. 3) ----------------------------------------------------------------------
@pytest.mark.parametrize("compiled", [False, True])
def test_dc_motor_equations_against_hand_computation(compiled):
    blk, p = instantiate(DCMotor, {"U": 1, "Q_ext": 1, "q": 1, "qd": 1, "qdd": 1, "Qe": 1})
    x = np.array([2.0, -3.0, 0.05])
    U, Qext = 4.0, -0.02
    q, qd, qdd, qe = call_outputs(blk, p, U, Qext, x=x, compiled=compiled)
    qdd_hand = (0.05 + Qext - 0.1 * -3.0 - 0.01 * 9.81 * 0.05 * np.sin(0.1 * 2.0)) / 0.01
    assert (q[0], qd[0], qe[0]) == (2.0, -3.0, 0.05)
    assert qdd[0] == pytest.approx(qdd_hand, rel=1e-14)
    dx = call_derivatives(blk, p, x, U, Qext, compiled=compiled)
    assert dx[0] == -3.0
    assert dx[1] == pytest.approx(qdd_hand, rel=1e-14)
    assert dx[2] == pytest.approx((-1.0 * 0.05 - 0.01 ** 2 * -3.0 + 0.01 * U) / 0.5, rel=1e-14)
    # the state outputs alone (the first call in a loop): q, qd, Qe, and qdd left unwritten
    q, qd, qdd, qe = call_state_outputs(blk, p, x=x, compiled=compiled)
    assert (q[0], qd[0], qe[0]) == (2.0, -3.0, 0.05) and np.isnan(qdd[0])


def test_dc_motor_feedthrough_declaration():
    blk, _ = instantiate(DCMotor)
    deps = {o.name: o.depends_on for o in blk.outputs_}
    assert deps == {"q": (), "qd": (), "qdd": ("Q_ext",), "Qe": ()}


def test_dc_motor_without_gravity_matches_matrix_exponential():
    """With m = 0 the motor is linear: x' = A x + B U, solved exactly by expm."""
    d = blocksim.loads("""
blocksim: 1
blocks:
  u: {type: constant, value: 2.0}
  z: {type: constant, value: 0.0}
  motor: {type: dc_motor, m: 0}
links: [u.y -> motor.U, z.y -> motor.Q_ext]
solver: {final_time: 3, rtol: 1e-10, atol: 1e-12}
record: {every: 0.5, signals: {q: motor.q, qd: motor.qd, Qe: motor.Qe}}
""")
    r = blocksim.run(d)
    R, L, Th, b, K = 1.0, 0.5, 0.01, 0.1, 0.01
    A = np.array([[0, 1, 0], [0, -b / Th, 1 / Th], [0, -K * K / L, -R / L]])
    B = np.array([0, 0, K / L]) * 2.0
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A, B
    for k, t in enumerate(r.t):
        x = expm(M * t)[:3, 3]
        assert np.allclose([r["q"][k], r["qd"][k], r["Qe"][k]], x, rtol=1e-7, atol=1e-10)


def test_inertia_constant_torque_parabola():
    d = blocksim.loads("""
blocksim: 1
blocks:
  T: {type: constant, value: 3.0}
  arm: {type: inertia, I: 2.0, q0: 1.0, qd0: -0.5}
links: [T.y -> arm.T]
solver: {final_time: 2, rtol: 1e-10, atol: 1e-12}
record: {every: 0.25, signals: {q: arm.q, qdd: arm.qdd}}
""")
    r = blocksim.run(d)
    assert np.allclose(r["q"], 1.0 - 0.5 * r.t + 0.75 * r.t ** 2, rtol=0, atol=1e-9)
    assert np.all(r["qdd"] == 1.5)


@pytest.mark.parametrize("compiled", [False, True])
def test_inertia_equations_against_hand_computation(compiled):
    blk, p = instantiate(Inertia, I=2.0)
    q, qd, qdd = call_outputs(blk, p, 3.0, x=[1.0, -0.5], compiled=compiled)
    assert (q[0], qd[0], qdd[0]) == (1.0, -0.5, 1.5)
    assert list(call_derivatives(blk, p, [1.0, -0.5], 3.0, compiled=compiled)) == [-0.5, 1.5]
    q, qd, qdd = call_state_outputs(blk, p, x=[1.0, -0.5], compiled=compiled)
    assert (q[0], qd[0]) == (1.0, -0.5) and np.isnan(qdd[0])


# ---- friction (eqs. 2 and 4) ---------------------------------------------------------------
def _tissue_hand(qd, Aw=30.0, Bw=0.2, Cw=30.0, Dw=0.2, nu=0.1):
    w = nu * qd
    return -(Cw * (w / Dw) / (1 + abs(w / Dw)) - Aw * (w / Dw) ** 3 / (1 + (w / Bw) ** 4))


@pytest.mark.parametrize("compiled", [False, True])
def test_tissue_friction_equation_and_slipping(compiled):
    blk, p = instantiate(TissueFriction, {"qd": 1, "Q": 1, "F": 1})
    qd = 1.7
    F_hand = _tissue_hand(qd)
    Q, F = call_outputs(blk, p, qd, compiled=compiled)
    assert F[0] == pytest.approx(F_hand, rel=1e-14)
    assert Q[0] == pytest.approx(0.1 * 0.05 * F_hand, rel=1e-14)
    # odd in the velocity
    Qm, Fm = call_outputs(blk, p, -qd, compiled=compiled)
    assert Fm[0] == pytest.approx(-F[0], rel=1e-14)
    # slipping: |F| rises, then falls over a range of speeds (the reference drag never falls);
    # one call on a vector input of 2001 speeds, element by element
    v = np.linspace(0.0, 10.0, 2001)
    n = {"qd": v.size, "Q": v.size, "F": v.size}
    blk, p = instantiate(TissueFriction, n)
    _, F = call_outputs(blk, p, v, compiled=compiled)
    np.testing.assert_allclose(F, [_tissue_hand(vi) for vi in v], rtol=1e-13, atol=1e-12)
    f = np.abs(F)
    df = np.diff(f)
    assert df[:50].min() > 0                       # rising at low speed
    assert (df < 0).sum() > 100                    # a falling range
    lin, pl = instantiate(LinearDrag, n)
    g = np.abs(call_outputs(lin, pl, v, compiled=compiled)[1])
    assert np.all(np.diff(g) > 0)


@pytest.mark.parametrize("compiled", [False, True])
def test_tissue_friction_other_parameters(compiled):
    vals = dict(Aw=10.0, Bw=1.5, Cw=5.0, Dw=0.7, nu=0.5, S=0.2)
    blk, p = instantiate(TissueFriction, {"qd": 4, "Q": 4, "F": 4}, **vals)
    qd = np.array([-40.0, -0.3, 0.0, 2.5])
    Q, F = call_outputs(blk, p, qd, compiled=compiled)
    hand = [_tissue_hand(q, 10.0, 1.5, 5.0, 0.7, 0.5) for q in qd]
    np.testing.assert_allclose(F, hand, rtol=1e-14)
    np.testing.assert_allclose(Q, 0.5 * 0.2 * np.array(hand), rtol=1e-14)


@pytest.mark.parametrize("compiled", [False, True])
def test_linear_drag_equation(compiled):
    blk, p = instantiate(LinearDrag, {"qd": 2, "Q": 2, "F": 2}, C=1.2e4)
    Q, F = call_outputs(blk, p, [1.0, -2.0], compiled=compiled)
    assert np.allclose(F, [-1.2e4 * 0.005, 1.2e4 * 0.01], rtol=1e-14)
    assert np.allclose(Q, -1.2e4 * 0.1 ** 2 * 0.05 ** 2 * np.array([1.0, -2.0]), rtol=1e-14)
    blk, p = instantiate(LinearDrag, {"qd": 1, "Q": 1, "F": 1}, C=3.0, nu=2.0, S=0.5)
    Q, F = call_outputs(blk, p, [-1.5], compiled=compiled)
    assert (F[0], Q[0]) == (4.5, 4.5)              # v = ν S q̇ = -1.5, F = -C v, Q = ν S F


# ---- RFPT deformer (eqs. 7-8) --------------------------------------------------------------
RFPT_SIGMAS = (("sat", lambda x: np.clip(x, -1, 1)), ("sigma2", lambda x: x / (1 + abs(x))),
               ("tanh", np.tanh))


@pytest.mark.parametrize("compiled", [False, True])
def test_rfpt_deformer_equation_and_sigmas(compiled):
    sizes = {"desired": 2, "response": 2, "previous": 2, "y": 2}
    des, resp, prev = np.array([1.0, 5e8]), np.array([3.0, -2e9]), np.array([0.5, 7.0])
    for name, sig in RFPT_SIGMAS:
        blk, p = instantiate(RFPTDeformer, sizes, sigma=name)
        (y,) = call_outputs(blk, p, des, resp, prev, compiled=compiled)
        hand = (prev + 1e8) * (1 + -1.0 * sig(1e-9 * (resp - des))) - 1e8
        assert np.allclose(y, hand, rtol=1e-15, atol=1e-7), name
    # the second element saturates: A_c (resp - des) = -2.5 -> sigma = -1 -> y = 2 prev + K_c
    blk, p = instantiate(RFPTDeformer, sizes)
    (y,) = call_outputs(blk, p, des, resp, prev, compiled=compiled)
    assert y[1] == pytest.approx(2 * (7.0 + 1e8) - 1e8, rel=1e-15)


@pytest.mark.parametrize("compiled", [False, True])
def test_rfpt_deformer_small_gains_and_broadcasting(compiled):
    """K_c = 3, A_c = 0.2 (σ's argument of order 1, so the three σ differ), B_c = ±1, and
    size-1 inputs broadcast against size-4 ones."""
    r = np.random.default_rng(4)
    for ones in ((), ("desired",), ("response", "previous")):
        sizes = {nm: (1 if nm in ones else 4) for nm in ("desired", "response", "previous")}
        u = {nm: r.standard_normal(sizes[nm]) * 5 for nm in sizes}
        sizes["y"] = 4
        d, s_, q = (np.broadcast_to(u[nm], (4,)) for nm in ("desired", "response", "previous"))
        for Bc in (-1.0, 1.0):
            for name, sig in RFPT_SIGMAS:
                blk, p = instantiate(RFPTDeformer, sizes, Kc=3.0, Bc=Bc, Ac=0.2, sigma=name)
                (y,) = call_outputs(blk, p, u["desired"], u["response"], u["previous"],
                                    compiled=compiled)
                hand = (q + 3.0) * (1 + Bc * sig(0.2 * (s_ - d))) - 3.0
                np.testing.assert_allclose(y, hand, rtol=1e-14, atol=1e-14)
            blk, p = instantiate(RFPTDeformer, sizes, Kc=3.0, Bc=Bc, Ac=0.2, enabled=0)
            (y,) = call_outputs(blk, p, u["desired"], u["response"], u["previous"],
                                compiled=compiled)
            np.testing.assert_array_equal(y, d)


@pytest.mark.parametrize("compiled", [False, True])
def test_rfpt_fixed_point_and_switch(compiled):
    blk, p = instantiate(RFPTDeformer, {"desired": 1, "response": 1, "previous": 1, "y": 1})
    (y,) = call_outputs(blk, p, 2.5, 2.5, -4.0, compiled=compiled)  # response == desired
    assert y[0] == pytest.approx(-4.0, abs=1e-7)
    blk, p = instantiate(RFPTDeformer, {"desired": 1, "response": 1, "previous": 1, "y": 1},
                         enabled=0)
    (y,) = call_outputs(blk, p, 2.5, 100.0, -4.0, compiled=compiled)
    assert y[0] == 2.5


def test_rfpt_iteration_converges_for_an_unknown_linear_response():
    """Iterate y <- G(y) against f(y) = a y + c: the fixed point solves f(y*) = desired."""
    blk, p = instantiate(RFPTDeformer, {"desired": 1, "response": 1, "previous": 1, "y": 1})
    a, c, des = 0.6, -3.0, 10.0                       # the 'model' is wrong by 40 % and 3
    y = des
    for _ in range(400):
        (y,) = call_outputs(blk, p, des, a * y + c, y)
        y = y[0]
    # the contraction factor is 1 - K_c A_c a = 0.94. In floating point the iteration stops
    # moving once 1 + A_c (f - des) rounds to 1, i.e. |f - des| < eps / A_c = 2.2e-7: that is
    # eq. (7)'s precision floor with A_c = 1e-9
    assert a * y + c == pytest.approx(des, abs=3e-7)
    assert abs(a * des + c - des) > 1.0           # the undeformed input would be far off


# ---- tracking policies (eqs. 1 and 5) and the inverse model (eq. 6) -------------------------
@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_pd_and_pid_tracking_equations(compiled):
    pd, pp = instantiate(PDTracking, {n: 1 for n in ("q_ref", "qd_ref", "qdd_ref", "q", "qd",
                                                     "qdd_des")}, Lambda=2.0)
    (y,) = call_outputs(pd, pp, 1.0, 2.0, 3.0, 0.5, -1.0, compiled=compiled)
    assert y[0] == pytest.approx(3.0 + 4.0 * 3.0 + 4.0 * 0.5, rel=1e-15)
    pid, pq = instantiate(PIDTracking, {n: 1 for n in ("q_ref", "qd_ref", "qdd_ref", "q", "qd",
                                                       "e_int", "qdd_des")}, Lambda=1.5)
    (y,) = call_outputs(pid, pq, 1.0, 2.0, 3.0, 0.5, -1.0, 0.2, compiled=compiled)
    assert y[0] == pytest.approx(3.0 + 1.5 ** 3 * 0.2 + 3 * 1.5 ** 2 * 0.5 + 3 * 1.5 * 3.0,
                                 rel=1e-15)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_tracking_policies_on_vectors_broadcast_size_one_inputs(compiled):
    names = ("q_ref", "qd_ref", "qdd_ref", "q", "qd", "e_int")
    vals = dict(q_ref=[1.0, -2.0, 0.5], qd_ref=[0.25], qdd_ref=[3.0, 0.0, -1.0], q=[0.5],
                qd=[-1.0, 2.0, 4.0], e_int=[0.2, -0.4, 0.0])
    sizes = {n: len(v) for n, v in vals.items()} | {"qdd_des": 3}
    v = {n: np.broadcast_to(np.array(vals[n]), (3,)) for n in names}
    L = 0.7
    pd, pp = instantiate(PDTracking, sizes, Lambda=L)
    (y,) = call_outputs(pd, pp, *(vals[n] for n in names[:5]), compiled=compiled)
    hand = v["qdd_ref"] + 2 * L * (v["qd_ref"] - v["qd"]) + L * L * (v["q_ref"] - v["q"])
    assert y.shape == (3,) and np.allclose(y, hand, rtol=1e-15, atol=0)
    pid, pq = instantiate(PIDTracking, sizes, Lambda=L)
    (y,) = call_outputs(pid, pq, *(vals[n] for n in names), compiled=compiled)
    hand = (v["qdd_ref"] + L ** 3 * v["e_int"] + 3 * L * L * (v["q_ref"] - v["q"])
            + 3 * L * (v["qd_ref"] - v["qd"]))
    assert y.shape == (3,) and np.allclose(y, hand, rtol=1e-15, atol=0)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_inverse_model_against_hand_computation(compiled):
    vals = dict(R=2.0, K=0.05, Theta=0.02, b=0.3, m=1.0, g=9.0, S=0.5, nu=2.0, C=40.0)
    inv, pi = instantiate(DCMotorInverse, **vals)
    qdd, q, qd = -4.0, 0.7, 1.3
    U, qe = call_outputs(inv, pi, qdd, q, qd, compiled=compiled)
    # Q_e = Θ q̈ + b q̇ + m g S sin(ν q) + C ν² S² q̇ ; U = (R / K) Q_e + K q̇
    qe_hand = 0.02 * qdd + 0.3 * qd + 1.0 * 9.0 * 0.5 * np.sin(2.0 * q) + 40.0 * 4.0 * 0.25 * qd
    assert qe[0] == pytest.approx(qe_hand, rel=1e-14)
    assert U[0] == pytest.approx(2.0 / 0.05 * qe_hand + 0.05 * qd, rel=1e-14)


def test_pd_tracking_closed_loop_error_is_critically_damped():
    """A double integrator driven by eq. (1) has e(t) = (e0 + (e0' + L e0) t) exp(-L t)."""
    d = blocksim.loads("""
blocksim: 1
blocks:
  qr:  {type: signal, expr: "sin(t)"}
  qdr: {type: signal, expr: "cos(t)"}
  qddr: {type: signal, expr: "-sin(t)"}
  pd:  {type: pd_tracking, Lambda: 2}
  arm: {type: inertia, I: 1, q0: 0.5, qd0: 0}
links:
  - qr.y -> pd.q_ref
  - qdr.y -> pd.qd_ref
  - qddr.y -> pd.qdd_ref
  - arm.q -> pd.q
  - arm.qd -> pd.qd
  - pd.qdd_des -> arm.T
solver: {final_time: 5, rtol: 1e-10, atol: 1e-12}
record: {every: 0.1, signals: {q: arm.q}}
""")
    r = blocksim.run(d)
    e0, ed0, L = -0.5, 1.0, 2.0
    e = (e0 + (ed0 + L * e0) * r.t) * np.exp(-L * r.t)
    assert np.abs((np.sin(r.t) - r["q"]) - e).max() < 1e-8


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_inverse_model_inverts_the_motor_when_the_model_is_exact(compiled):
    """With the motor's true parameters, a motor without external torque and Q_e at its
    steady value, U from eq. (6) makes dQ_e/dt = 0 and q̈ = q̈_req."""
    inv, pi = instantiate(DCMotorInverse, {"qdd_req": 1, "q": 1, "qd": 1, "U": 1, "Qe_des": 1},
                          C=0.0)
    motor, pm = instantiate(DCMotor, {"U": 1, "Q_ext": 1, "q": 1, "qd": 1, "qdd": 1, "Qe": 1})
    q, qd, qdd_req = 0.7, 1.3, -4.0
    U, qe_des = call_outputs(inv, pi, qdd_req, q, qd, compiled=compiled)
    x = np.array([q, qd, qe_des[0]])
    dx = call_derivatives(motor, pm, x, U[0], 0.0, compiled=compiled)
    assert dx[1] == pytest.approx(qdd_req, rel=1e-12)
    assert dx[2] == pytest.approx(0.0, abs=1e-12)
    # and with the reference drag as the modelled external torque
    inv2, pi2 = instantiate(DCMotorInverse, {"qdd_req": 1, "q": 1, "qd": 1, "U": 1,
                                             "Qe_des": 1})
    U2, qe2 = call_outputs(inv2, pi2, qdd_req, q, qd, compiled=compiled)
    assert qe2[0] - qe_des[0] == pytest.approx(1.2e4 * 0.01 * 0.0025 * qd, rel=1e-12)

"""The example diagrams of diagrams/examples/ against independent references (issue 12).

Each reference is computed here without blocksim: scipy's Radau at a tolerance 10^4 tighter
than the diagram's (Robertson, Van der Pol), the exact zero-order-hold discretisation of a
linear plant (the DC motor), or the stick-slip motion solved phase by phase with the stick
written out by hand (the belt). The diagrams run compiled with their own solver settings and
with every implicit method; the tolerances are what the diagram's rtol allows, measured
(the comment at each says the figure).
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import blocksim
from blocksim.engine.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "diagrams" / "examples"


def run(name, method=None, **solver):
    d = blocksim.load(EXAMPLES / name)
    if method is not None:
        solver["method"] = method
    notes = []
    r = simulate(blocksim.compile(d.with_overrides(None, solver or None)), engine="compiled",
                 notice=notes.append)
    assert r.ok, r.error
    assert r.solver["engine"] == "compiled" and notes == []    # no fallback, no notice
    return r


# ---- Robertson ---------------------------------------------------------------------------
def _robertson(t, y):
    return [-0.04 * y[0] + 1e4 * y[1] * y[2],
            0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2, 3e7 * y[1] ** 2]


@pytest.fixture(scope="module")
def robertson_ref():
    return solve_ivp(_robertson, (0, 1e5), [1, 0, 0], method="Radau", rtol=1e-11,
                     atol=1e-16, dense_output=True).sol


@pytest.mark.parametrize("method", [None, "BDF", "Radau"])
@pytest.mark.slow
def test_robertson(robertson_ref, method):
    r = run("robertson.yaml", method)          # None: the diagram's default, auto
    Y = robertson_ref(r.t)
    # measured: 1.2e-6 (BDF), 1.3e-8 (Radau) in y1 and y3; y2 (at most 3.6e-5): 4e-10
    assert np.abs(r["y1"] - Y[0]).max() < 1e-5
    assert np.abs(r["y3"] - Y[2]).max() < 1e-5
    assert np.abs(r["y2"] - Y[1]).max() < 5e-9
    # a linear invariant: every method here keeps it to rounding (measured 1e-15)
    assert np.abs(r["y1"] + r["y2"] + r["y3"] - 1).max() < 1e-12
    assert r.t[-1] == 1e5 and r.stats.jacobians > 0
    if method is None:
        assert r.stats.method_switches >= 1     # started explicit, found it stiff
        assert r.stats.steps < 1000             # (an explicit method: millions)


# ---- Van der Pol, mu = 1000 ------------------------------------------------------------------
def _vdp(t, y, mu=1000.0):
    return [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]]


def _vdp_jac(t, y, mu=1000.0):
    return [[0, 1], [-2 * mu * y[0] * y[1] - 1, mu * (1 - y[0] ** 2)]]


def _zeros(t, x):
    i = np.where(np.sign(x[:-1]) != np.sign(x[1:]))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


@pytest.fixture(scope="module")
def vdp_ref():
    return solve_ivp(_vdp, (0, 3000), [2, 0], method="Radau", jac=_vdp_jac, rtol=1e-10,
                     atol=1e-10, dense_output=True).sol


@pytest.mark.parametrize("method, dt_jump, end", [(None, 0.01, 1e-5), ("Radau", 0.01, 1e-5),
                                                  ("BDF", 0.3, 1e-3)])
@pytest.mark.slow
def test_vanderpol_stiff(vdp_ref, method, dt_jump, end):
    r = run("vanderpol_stiff.yaml", method)
    tt = np.linspace(0, 3000, 300001)
    ref_jumps = _zeros(tt, vdp_ref(tt)[0])
    jumps = _zeros(r.t, r["x1"])
    assert ref_jumps.size == jumps.size == 3
    # the relaxation jumps (period ~807 s) at the right times: measured 3.4e-3 s (auto,
    # Radau), 0.15 s (BDF, as scipy's own BDF at this tolerance)
    assert np.abs(jumps - ref_jumps).max() < dt_jump
    # measured: 3.8e-7 (auto), 7.3e-7 (Radau), 2.2e-4 (BDF)
    assert abs(r["x1"][-1] - vdp_ref(3000.0)[0]) < end
    if method is None:
        assert r.stats.method_switches >= 2     # stiff on the slow branches, not at the jumps


# ---- DC motor with a fast electrical pole, digital PD --------------------------------------
def _motor_ref():
    """The exact zero-order-hold discretisation of the (linear, m = 0) motor: x[k+1] =
    Phi x[k] + Gamma U[k], U[k] from the state at the tick."""
    L, R, dt, q_ref, Kp, Kd, tf = 1e-6, 1.0, 1e-4, 1.0, 2000.0, 200.0, 2.0
    Theta, b, K = 0.01, 0.1, 0.01
    A = np.array([[0, 1, 0], [0, -b / Theta, 1 / Theta], [0, -K * K / L, -R / L]])
    M = np.zeros((4, 4))
    M[:3, :3] = A
    M[2, 3] = K / L
    E = expm(M * dt)
    Phi, Gam = E[:3, :3], E[:3, 3]
    n = int(round(tf / dt))
    X = np.zeros((n + 1, 3))
    x = np.zeros(3)
    for k in range(n):
        X[k] = x
        x = Phi @ x + Gam * (Kp * (q_ref - x[0]) - Kd * x[1])
    X[n] = x
    return X, dt


@pytest.mark.parametrize("method, tol", [(None, (1e-10, 1e-9, 1e-8)),
                                         ("Radau", (1e-10, 1e-9, 1e-8)),
                                         ("BDF", (5e-5, 5e-4, 1e-7))])
@pytest.mark.slow
def test_dc_motor_fast_pole(method, tol):
    X, dt = _motor_ref()
    r = run("dc_motor_fast_pole.yaml", method)
    ref = X[np.rint(r.t / dt).astype(int)]
    # measured (auto, Radau): q 1.7e-14 rad, qd 2.8e-13 rad/s, Qe 1.4e-10 N m; BDF, restarted
    # at order 1 at each of the 20,000 ticks: 4.1e-6, 4.1e-5, 9.7e-9
    for name, col, t in zip(("q", "qd", "Qe"), range(3), tol):
        assert np.abs(r[name] - ref[:, col]).max() < t, name
    assert r.stats.restarts >= 19_999
    if method is None:
        # stiff from the first ticks on: it switches once and stays (no thrashing)
        assert 1 <= r.stats.method_switches <= 3


# ---- a mass on a belt: Coulomb stick-slip ----------------------------------------------------
BELT = dict(m=1.0, k=1.0, c=0.05, Fc=1.0, Fs=1.5, vb=0.5, tf=30.0)


def _belt_ref():
    """Stick-slip solved phase by phase: slipping, the ODE with the friction's sign fixed, up
    to v = v_belt; stuck (when the spring and damper need less than Fs), x = x_s + v_belt t up
    to k x + c v_belt = Fs, written out."""
    m, k, c, Fc, Fs, vb, tf = (BELT[n] for n in ("m", "k", "c", "Fc", "Fs", "vb", "tf"))
    t, x, v, sgn = 0.0, 0.0, 0.0, 1.0
    pieces = []
    while t < tf:
        def ev(tt, y):
            return y[1] - vb
        ev.terminal, ev.direction = True, sgn
        s = solve_ivp(lambda tt, y, sg=sgn: [y[1], (-k * y[0] - c * y[1] + Fc * sg) / m],
                      (t, tf), [x, v], rtol=1e-12, atol=1e-14, events=ev, dense_output=True)
        pieces.append((t, s.t[-1], s.sol))
        if s.status == 0:
            break
        t, x, v = s.t[-1], s.y[0, -1], vb
        assert abs(k * x + c * vb) < Fs            # (these parameters always stick)
        t_end = min(tf, t + ((Fs - c * vb) / k - x) / vb)
        pieces.append((t, t_end, lambda tt, x0=x, t0=t: np.array([x0 + vb * (tt - t0),
                                                                  vb + 0 * tt])))
        t, x, sgn = t_end, x + vb * (t_end - t), 1.0
    return pieces


def _at(pieces, tt):
    out = np.full((2, tt.size), np.nan)
    for a, b, sol in pieces:
        msk = (tt >= a) & (tt <= b)
        if msk.any():
            out[:, msk] = sol(tt[msk])
    return out


@pytest.mark.parametrize("method", [None, "auto", "Radau", "DOP853"])
@pytest.mark.slow
def test_belt_stick_slip(method):
    pieces = _belt_ref()
    assert len(pieces) >= 9                      # 5 stick phases in 30 s
    r = run("belt_stick_slip.yaml", method)
    R = _at(pieces, r.t)
    # measured (RK45, rtol 1e-9): 1.6e-6 m, 2.2e-6 m/s, from the band dv = 1e-10 and the
    # located crossings
    assert np.abs(r["x"] - R[0]).max() < 2e-5
    assert np.abs(r["v"] - R[1]).max() < 2e-5
    stuck = np.zeros(r.t.size, bool)
    for a, b, sol in pieces[1::2]:
        stuck |= (r.t > a + 1e-3) & (r.t < b - 1e-3)
    assert np.abs(r["v"][stuck] - BELT["vb"]).max() < 1e-9      # held to the belt


BELT_SIGN = """
blocksim: 1
context: {m: 1, k: 1, c: 0.05, Fc: 1, vb: 0.5}
blocks:
  x: {type: integrator}
  v: {type: integrator}
  coulomb: {type: expression, inputs: 1, expr: "Fc*sign(vb - u1)", zero_crossing: true}
  acc: {type: expression, inputs: 3, expr: "(-k*u1 - c*u2 + u3)/m"}
links:
  - v.y -> x.u
  - x.y -> acc.u1
  - v.y -> acc.u2
  - v.y -> coulomb.u1
  - coulomb.y -> acc.u3
  - acc.y -> v.u
solver: {method: METHOD, final_time: 30}
record: {signals: {x: x.y, v: v.y}}
"""


@pytest.mark.parametrize("method, engine", [
    *((m, e) for m in ("auto", "RK45", "DOP853", "Radau", "BDF", "RK4")
      for e in ("compiled", "interpreted")), ("LSODA", "interpreted")])
@pytest.mark.slow
def test_a_true_sign_chatters_and_the_run_stops_naming_the_block(method, engine):
    """A Coulomb sign(v) at rest switches back and forth at ever later instants; the run
    stops at the first stick (t = 0.5313..., the exact slip phase's end), names the block and
    the remedy, and keeps what it computed."""
    m = blocksim.compile(blocksim.loads(BELT_SIGN.replace("METHOD", method), path="belt.yaml"))
    r = simulate(m, engine=engine)
    assert r.status == "failed"
    msg = str(r.error)
    assert "block 'coulomb'" in msg and "chatter" in msg and "karnopp_friction" in msg
    t_stick = _belt_ref()[0][1]
    assert abs(r.t_end - t_stick) < 1e-5
    assert r.stats.zero_crossings <= 110         # stopped at once, not creeping on
    assert r.t.size > 10 and r.t[-1] <= r.t_end   # what it computed is kept


@pytest.mark.slow
def test_chatter_settings_are_the_users(tmp_path):
    text = BELT_SIGN.replace("METHOD", "RK45").replace(
        "final_time: 30}", "final_time: 30, chatter_count: 20}")
    r = simulate(blocksim.compile(blocksim.loads(text, path="belt.yaml")), engine="compiled")
    assert r.status == "failed" and "20 in a row" in str(r.error)
    assert r.stats.zero_crossings <= 25
    with pytest.raises(blocksim.DiagramError, match="chatter_count"):
        blocksim.compile(blocksim.loads(text.replace("chatter_count: 20", "chatter_count: 2.5"),
                                        path="belt.yaml"))


# ---- DC motor speed loop, discrete PI with clamping ----------------------------------------
def motor_speed_loop_reference(n, Ts=1e-3, w_ref=300.0, Kp=0.05, Ti=0.02, V_max=12.0,
                               T_load=0.02, t_load=0.5, R=1.0, L=0.5e-3, K=0.02, J=2e-5,
                               b=1e-5):
    """The loop of diagrams/examples/dc_motor_speed_pi.yaml written out by hand: the motor
    discretised exactly (zero-order hold: the voltage and the load torque are constant between
    ticks), the PI controller's sum and clamping in plain Python. Returns w and V at the ticks."""
    A = np.array([[0, 1, 0], [0, -b / J, K / J], [0, -K / L, -R / L]])
    B = np.array([[0, 0], [0, -1 / J], [1 / L, 0]])
    M = expm(np.block([[A, B], [np.zeros((2, 5))]]) * Ts)
    Ad, Bd = M[:3, :3], M[:3, 3:]
    x, integ = np.zeros(3), 0.0
    w, V = [], []
    for k in range(n):
        e = w_ref - x[1]
        v = Kp * e + integ
        u = min(max(v, -V_max), V_max)
        push = Kp / Ti * e
        if not ((v > V_max and push > 0) or (v < -V_max and push < 0)):
            integ += Ts * push
        w.append(x[1])
        V.append(u)
        x = Ad @ x + Bd @ [u, T_load if k * Ts >= t_load - 1e-12 else 0.0]
    return np.array(w), np.array(V)


@pytest.mark.slow
def test_dc_motor_speed_loop_equals_its_zero_order_hold_discretisation():
    d = blocksim.load(EXAMPLES / "dc_motor_speed_pi.yaml")
    r = simulate(blocksim.compile(d.with_overrides({"final_time": 0.6}, None)),
                 engine="interpreted")
    assert r.ok, r.error
    w, V = motor_speed_loop_reference(600)
    assert np.array_equal(r.t, np.arange(600) * 1e-3)
    # measured: 9.8e-7 rad/s (of 300) and 6e-8 V (rtol 1e-8); a 1 % change of R, K, J, Kp
    # or Ti moves w by 1-4.8 rad/s, of L by 0.055, of b by 0.012
    assert np.abs(r["w"] - w).max() < 1e-5
    assert np.abs(r["V"] - V).max() < 1e-6
    assert (V[:6] == 12.0).all() and V[6] < 12 and 6 < V[400] < 6.3   # at +12 V, then 6.15 V
    assert abs(r["w"][499] - 300) < 0.01 and r["w"][520] < 295   # the load step's dip
    assert 321 < r["w"].max() < 322                                  # a 7 % overshoot


def test_the_motor_kp_study_file_names_the_examples_context_and_recorded_signals():
    from blocksim.engine.study.runner import prepare
    from blocksim.engine.study.studyfile import load_study
    study = load_study(EXAMPLES.parent / "studies" / "motor_speed_kp.yaml")
    assert [a.name for a in study.grid] == ["Kp"] and len(study.grid[0].values) == 5
    prepare(study)            # the names, the metrics on dummy samples: raises if wrong
    assert {m for m, _ in study.metrics} == {"overshoot", "rise_time", "settling_time", "ess",
                                             "load_dip"}

"""blocksim linearize and trim (engine/analysis): closed forms, the engine's own evaluation of
the whole diagram, and Xcos's lincos and steadycos (tests/xcos/linearize.json, made by
tests/xcos/linearize.sce)."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

import blocksim
from blocksim.engine.analysis.evaluate import Evaluator, initial_point, point_at
from blocksim.engine.analysis.linearize import linear_model
from blocksim.engine.analysis.numdiff import jacobian
from blocksim.engine.analysis.trim import trim
from blocksim.engine.errors import DiagramError

ROOT = Path(__file__).resolve().parents[1]
XCOS = json.loads((ROOT / "tests" / "xcos" / "linearize.json").read_text())
PAPER = ROOT / "diagrams" / "mrac_master_slave.yaml"

MOTOR = """
blocksim: 1
context: {U0: 0.2, R: 2.0, L: 0.1, Theta: 0.02, b: 0.05, K: 0.3, m: 0.2, g: 9.81, S: 0.4,
          nu: 0.5}
blocks:
  U:     {type: constant, value: U0}
  Qext:  {type: constant, value: 0}
  motor: {type: dc_motor, R: R, L: L, Theta: Theta, b: b, K: K, m: m, g: g, S: S, nu: nu}
links:
  - U.y -> motor.U
  - Qext.y -> motor.Q_ext
solver: {method: RK45, rtol: 1e-9, atol: 1e-9, final_time: 1}
record: {signals: {q: motor.q}}
"""

SLAVE = """
blocksim: 1
context: {U0: 0.3}
blocks:
  U:      {type: constant, value: U0}
  motor:  {type: dc_motor}
  tissue: {type: tissue_friction}
links:
  - U.y -> motor.U
  - motor.qd -> tissue.qd
  - tissue.Q -> motor.Q_ext
solver: {method: RK45, final_time: 1}
record: {signals: {q: motor.q}}
"""

SAT_LOOP = """
blocksim: 1
context: {r0: 0.5, zc: 1}
blocks:
  r:    {type: constant, value: r0}
  e:    {type: sum, signs: "+-"}
  sat:  {type: saturation, upper: 1, lower: -1, zero_crossing: zc}
  x:    {type: integrator}
links:
  - r.y -> e.u1
  - e.y -> sat.u
  - sat.y -> x.u
  - x.y -> e.u2
solver: {method: RK45, final_time: 1}
record: {signals: {x: x.y}}
"""

LOOP = """
blocksim: 1
context: {k: 3.0}
blocks:
  r:  {type: constant, value: 1}
  e:  {type: sum, signs: "+-"}
  x:  {type: integrator}
  kf: {type: gain, gain: k}
links:
  - r.y -> e.u1
  - e.y -> x.u
  - x.y -> kf.u
  - kf.y -> e.u2
solver: {method: RK45, final_time: 1}
record: {signals: {x: x.y}}
"""


def _model(text, **sets):
    d = blocksim.loads(text)
    return blocksim.compile(d, set=sets or None)


def _tf(A, B, C, D):
    num, den = signal.ss2tf(A, B, C, D)
    return num, den


def test_the_dc_motor_block_has_its_analytic_transfer_functions_to_1e_8():
    # around the state at t = 0.4 (q != 0: gravity's stiffness m g S nu cos(nu q) counts)
    m = _model(MOTOR)
    lm = linear_model(m, inputs=["motor.U", "motor.Q_ext"], outputs=["motor.qd", "motor.q"],
                      at=0.4, engine="interpreted")
    c = dict(m.context)
    q0 = lm.x0[0]
    assert abs(q0) > 0.01
    kg = c["m"] * c["g"] * c["S"] * c["nu"] * math.cos(c["nu"] * q0)
    # (L s + R)(Theta s^2 + b s + kg) + K^2 s: q/U = K / den, q/Q_ext = (L s + R) / den
    den = np.polymul([c["L"], c["R"]], [c["Theta"], c["b"], kg]) + np.array(
        [0, 0, c["K"] ** 2, 0])
    analytic = {(1, 0): [c["K"]], (0, 0): [c["K"], 0], (1, 1): [c["L"], c["R"]],
                (0, 1): [c["L"], c["R"], 0]}
    for (i, j), num in analytic.items():
        bnum, bden = _tf(lm.A, lm.B[:, [j]], lm.C[[i]], lm.D[[i]][:, [j]])
        got_num, got_den = np.trim_zeros(bnum[0] / bden[0], "f"), bden / bden[0]
        want_den = den / den[0]
        want_num = np.array(num, float) / den[0]
        assert np.allclose(got_den, want_den, rtol=1e-8, atol=0), (i, j)
        assert np.allclose(got_num[-len(want_num):], want_num, rtol=1e-8,
                           atol=1e-12 * np.max(np.abs(want_num))), (i, j)
        # and the frequency responses, the same to 1e-8
        w = np.logspace(-2, 3, 25)
        _, h = signal.freqs(want_num, want_den, w)
        s = 1j * w
        hb = np.array([(lm.C[[i]] @ np.linalg.solve(sk * np.eye(3) - lm.A, lm.B[:, [j]]))[0, 0]
                       + lm.D[i, j] for sk in s])
        assert np.max(np.abs(hb - h) / np.abs(h)) < 1e-8, (i, j)
    assert lm.jacobians["motor"] == "declared" and lm.error["A"] == 0.0


def test_without_its_declaration_the_motor_is_differentiated_to_its_error_estimate(
        monkeypatch):
    import dataclasses
    from blocksim.engine.analysis import evaluate
    m = _model(MOTOR)
    ins, outs = ["motor.U", "motor.Q_ext"], ["motor.qd", "motor.q", "motor.qdd"]
    exact = linear_model(m, inputs=ins, outputs=outs, x=[0.7, -1.3, 0.2])
    real = evaluate.functions_of
    monkeypatch.setattr(evaluate, "functions_of",
                        lambda blk: dataclasses.replace(real(blk), jacobians=None))
    num = linear_model(m, inputs=ins, outputs=outs, x=[0.7, -1.3, 0.2])
    assert num.jacobians == {"motor": "numerical"} and exact.jacobians == {"motor": "declared"}
    for k in "ABCD":
        diff = np.max(np.abs(getattr(num, k) - getattr(exact, k)))
        assert diff <= max(num.error[k], 1e-300) * 4 and diff < 1e-12, k   # (A: 1.4e-14)
    assert 0 < num.error["A"] < 1e-12


def test_a_second_order_transfer_function_linearizes_to_its_coefficients():
    num, den = [0.5, 3.0, 5.0], [2.0, 0.8, 8.0]
    text = f"""
blocksim: 1
blocks:
  u:  {{type: constant, value: 0}}
  tf: {{type: transfer_function, num: {num}, den: {den}}}
links: [u.y -> tf.u]
solver: {{final_time: 1}}
record: {{signals: {{y: tf.y}}}}
"""
    lm = linear_model(_model(text), inputs=["tf.u"], outputs=["tf.y"])
    bnum, bden = _tf(lm.A, lm.B, lm.C, lm.D)
    assert np.allclose(bden, np.array(den) / den[0], rtol=1e-14, atol=1e-15)
    assert np.allclose(bnum[0], np.array(num) / den[0], rtol=1e-14, atol=1e-15)
    # the block's own realisation, exactly (controllable canonical form)
    assert np.array_equal(lm.A, [[-0.4, -4.0], [1.0, 0.0]])
    assert np.array_equal(lm.B, [[1.0], [0.0]]) and np.array_equal(lm.D, [[0.25]])
    # Xcos's CLR realises it otherwise; the transfer function is the same
    x = XCOS["tf2"]
    xnum, xden = _tf(*(np.array(x[k], float) for k in "ABCD"))
    assert np.allclose(xden, bden, rtol=1e-12) and np.allclose(xnum, bnum, rtol=1e-12)


@pytest.mark.parametrize("zc", [1, 0])
def test_a_saturation_in_a_loop_inside_and_on_and_beyond_its_limit(zc):
    # x' = sat(r - x): inside the range A = -1, B = 1; on the limit (r - x = 1 exactly) and
    # beyond it the saturated piece, A = B = 0
    for r0, want in ((0.5, (-1.0, 1.0)), (1.0, (0.0, 0.0)), (1.5, (0.0, 0.0)),
                     (-1.0, (0.0, 0.0))):
        lm = linear_model(_model(SAT_LOOP, zc=zc), inputs=["e.u1"], outputs=["x.y"])
        assert lm.u0[0] == r0 or r0 != 0.5
        lm = linear_model(_model(SAT_LOOP, zc=zc, r0=r0), inputs=["e.u1"], outputs=["x.y"])
        assert (lm.A[0, 0], lm.B[0, 0]) == want, (zc, r0)
        assert lm.jacobians["sat"] == "declared"


def test_the_saturation_loop_agrees_with_xcos_lincos_inside_and_beyond_the_limit():
    for case, r0 in (("sat_in", 0.5), ("sat_out", 1.5)):
        lm = linear_model(_model(SAT_LOOP, r0=r0), inputs=["e.u1"], outputs=["x.y"])
        x = XCOS[case]
        for k in "ABCD":      # Xcos's forward difference: 3.3e-11 off on a gain of 1
            assert np.allclose(getattr(lm, k), x[k], rtol=0, atol=1e-9), (case, k)
    # on the limit Xcos's forward differences step into the saturated piece along r
    # (B = 0) and into the linear piece along x (A = -1); blocksim takes the saturated
    # piece for both (docs/linearize.md)
    x = XCOS["sat_limit"]
    assert abs(x["A"][0][0] + 1) < 1e-9 and x["B"][0][0] == 0
    lm = linear_model(_model(SAT_LOOP, r0=1.0), inputs=["e.u1"], outputs=["x.y"])
    assert lm.A[0, 0] == 0 and lm.B[0, 0] == 0


def test_a_signal_input_keeps_the_loop_closed_and_an_input_port_cuts_it():
    m = _model(LOOP)
    closed = linear_model(m, inputs=["r.y"], outputs=["x.y"])
    assert closed.A.tolist() == [[-3.0]] and closed.B.tolist() == [[1.0]]
    # cut at the feedback port: the open loop, and the loop's return there (k x)
    cut = linear_model(m, inputs=["e.u2"], outputs=["e.u2", "x.y"])
    assert cut.A.tolist() == [[0.0]] and cut.B.tolist() == [[-1.0]]
    assert cut.C.tolist() == [[3.0], [1.0]] and cut.D.tolist() == [[0.0], [0.0]]
    # a perturbation added to the feedback signal: the closed loop again
    add = linear_model(m, inputs=["kf.y"], outputs=["x.y"])
    assert add.A.tolist() == [[-3.0]] and add.B.tolist() == [[-1.0]]


def _block_numeric(cls, sizes, x, u, z=None, **params):
    """A block's (A, B, C, D) by Ridders' method on its own functions (engine.testing)."""
    from blocksim.engine import testing
    blk, p = testing.instantiate(cls, sizes, **params)
    n = len(x)
    m = [blk.sizes[i.name] for i in blk.inputs]

    def F(v):
        us = np.split(v[n:], np.cumsum(m)[:-1]) if m else []
        y = testing.call_outputs(blk, p, *us, x=v[:n], z=z)
        dx = testing.call_derivatives(blk, p, v[:n], *us, z=z) if n else np.zeros(0)
        return np.concatenate([dx] + [np.asarray(a) for a in y])

    J, _ = jacobian(F, np.concatenate([np.asarray(x, float), np.asarray(u, float)]))
    q = J.shape[0] - n
    fn = testing.function(blk, "jacobians")
    got = [np.zeros((n, n)), np.zeros((n, sum(m))), np.zeros((q, n)), np.zeros((q, sum(m)))]
    us = np.split(np.asarray(u, float), np.cumsum(m)[:-1]) if m else []
    fn(0.0, np.asarray(x, float), testing._state(z), testing.inputs(blk, *us),
       testing.numbers(blk), *got)
    return got, (J[:n, :n], J[:n, n:], J[n:, :n], J[n:, n:])


def test_declared_jacobians_equal_the_blocks_numerical_ones():
    from blocksim.blocks.continuous import Integrator, StateSpace, TransferFunction
    from blocksim.blocks.math_ops import Gain, Sum
    from blocksim.blocks.motor import DCMotor
    from blocksim.blocks.nonlinear import Saturation
    cases = [
        (Gain, {"u": 1, "y": 1}, [], [0.7], None, {"gain": 2.5}),
        (Gain, {"u": 3, "y": 3}, [], [0.7, -1, 2], None, {"gain": [[1.0, -2.0, 3.0]]}),
        (Gain, {"u": 2, "y": 3}, [], [0.7, -1], None, {"gain": [[1, 2], [3, 4], [5, 6]]}),
        (Sum, {"u1": 2, "u2": 1, "y": 2}, [], [1, 2, 3], None, {"signs": "+-"}),
        (Integrator, {"u": 2, "y": 2}, [0.1, 0.2], [1, 2], None, {"initial": [0, 0]}),
        (Integrator, {"u": 1, "y": 1}, [1.0], [2.0], [1.0],
         {"limits": True, "upper": 1.0, "lower": -1.0}),
        (TransferFunction, {"u": 1, "y": 1}, [0.3, -0.2], [0.5], None,
         {"num": [0.5, 3, 5], "den": [2, 0.8, 8]}),
        (TransferFunction, {"u": 1, "y": 1}, [0.3, -0.2], [0.5], None,
         {"num": [3, 5], "den": [2, 0.8, 8]}),
        (StateSpace, {"u": 2, "y": 1}, [0.3, -0.2], [0.5, 1], None,
         {"A": [[0, 1], [-2, -3]], "B": [[0, 1], [1, 0]], "C": [[1, 2]], "D": [[0, 4]]}),
        (DCMotor, {}, [1.3, -2.0, 0.4], [3.0, -0.02], None, {}),
        (Saturation, {"u": 2, "y": 2}, [], [0.3, 1.7], [0.0, 1.0], {}),
    ]
    for cls, sizes, x, u, z, params in cases:
        got, num = _block_numeric(cls, sizes, x, u, z, **params)
        for name, a, b in zip("ABCD", got, num):
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9), (cls.__name__, params, name, a, b)


def _lincos_like(ev, x, w):
    """Xcos's lincos on blocksim's evaluation of the diagram: forward differences of the
    whole diagram with lincos's step 1e-6 (1 + 1e-4 |(x, u)|)."""
    z0 = np.concatenate([x, w])
    step = 1e-6 * (1 + 1e-4 * np.abs(z0))

    def f(z):
        return np.concatenate([ev.evaluate(z[:x.size], z[x.size:]), ev.output_values()])
    f0 = f(z0)
    F = np.zeros((f0.size, z0.size))
    for i in range(z0.size):
        z = z0.copy()
        z[i] += step[i]
        F[:, i] = (f(z) - f0) / step[i]
    return F


def test_the_slave_plant_agrees_with_xcos_lincos_at_the_papers_state_at_10_s():
    xc = XCOS["slave"]
    perm = [1, 0, 2]                  # Xcos numbers the states qd, q, Qe; blocksim q, qd, Qe
    x = np.zeros(3)
    x[perm] = xc["x0"]
    w = np.array(xc["u0"])
    m = _model(SLAVE)
    lm = linear_model(m, inputs=["motor.U"], outputs=["motor.qd", "motor.q"], x=x, u=w)
    assert lm.jacobians == {"motor": "declared", "tissue": "numerical"}
    assert lm.error["A"] == 0 and lm.error["C"] == 0 and lm.error["D"] < 1e-13
    J = np.block([[lm.A, lm.B], [lm.C, lm.D]])
    rows, cols = [1, 0, 2, 3, 4], [1, 0, 2, 3]
    J = J[np.ix_(rows, cols)]
    JX = np.block([[np.array(xc[k], float) for k in "AB"], [np.array(xc[k], float)
                                                          for k in "CD"]])
    # the same function: lincos's forward differences of blocksim's evaluation give Xcos's
    # matrix (to the rounding of one evaluation over lincos's step: eps |f| / 1e-6)
    ev = Evaluator(m, ["motor.U"], ["motor.qd", "motor.q"])
    ev.set_point(initial_point(m))
    FD = _lincos_like(ev, x, w)[np.ix_(rows, cols)]
    assert np.max(np.abs(FD - JX)) < 1e-9
    # so blocksim's matrix lies within Xcos's own error (its forward difference's, 6.3e-7 on
    # the tissue's damping, 8e-11 on the unit entries) of Xcos's, and not closer
    err = np.abs(FD - J)
    assert np.all(np.abs(J - JX) <= err + 1e-9)
    assert 1e-7 < np.max(np.abs(J - JX)) < 1e-6


@pytest.mark.slow
def test_the_papers_slave_at_10_s_block_by_block_equals_the_whole_diagram_evaluated():
    m = blocksim.compile(PAPER, set={"final_time": 10})
    pt = point_at(m, 10.0)
    ev = Evaluator(m, ["motor.U"], ["motor.qd", "motor.q"])
    ev.set_point(pt)
    w, x = ev.input_values(pt), pt.x.copy()
    A, B, C, D = ev.linearize(x, w)

    def F(v):
        dx = ev.evaluate(v[:m.n_x], v[m.n_x:])
        return np.concatenate([dx, ev.output_values()])
    J, E = jacobian(F, np.concatenate([x, w]))
    n = m.n_x
    assert np.allclose(A, J[:n, :n], rtol=1e-10, atol=1e-12)
    assert np.allclose(B, J[:n, n:], rtol=1e-10, atol=1e-14)
    assert np.array_equal(C, J[n:, :n]) and np.array_equal(D, J[n:, n:])
    # the same as the slave plant alone at that state (the held voltage as U)
    mx = m.blocks[m.by_name["motor"]].x
    alone = linear_model(_model(SLAVE), inputs=["motor.U"], outputs=["motor.qd", "motor.q"],
                         x=x[mx], u=w)
    assert np.array_equal(A[mx, mx], alone.A) and np.array_equal(B[mx], alone.B)
    # and Xcos's point is this run's
    assert np.allclose(x[mx], np.array(XCOS["slave"]["x0"])[[1, 0, 2]], rtol=1e-6)


def test_a_sampled_block_on_the_path_is_refused_by_name():
    m = blocksim.compile(PAPER)
    with pytest.raises(DiagramError, match=r"block 'h_q\w+'.*sampled \(clock clk\)"):
        linear_model(m, inputs=["inverse.U"], outputs=["motor.q"])
    with pytest.raises(DiagramError, match="no port 'X'.*its inputs: U, Q_ext"):
        linear_model(m, inputs=["motor.X"], outputs=["motor.q"])
    with pytest.raises(DiagramError, match="no block 'motr'.*did you mean 'motor'"):
        linear_model(m, inputs=["motr.U"], outputs=["motor.q"])
    with pytest.raises(DiagramError, match="motor.U is given twice"):
        linear_model(m, inputs=["motor.U", "motor.U"], outputs=["motor.q"])
    with pytest.raises(DiagramError, match="--input pid.q_ref"):      # a port to cut at
        linear_model(m, inputs=["inverse.U"], outputs=["motor.q"])


def test_a_time_delay_on_the_path_is_refused_by_name():
    text = """
blocksim: 1
blocks:
  u: {type: constant, value: 0}
  e: {type: sum, signs: "+-"}
  x: {type: integrator}
  d: {type: time_delay, delay: 0.1, initial: 0}
links: [u.y -> e.u1, e.y -> x.u, x.y -> d.u, d.y -> e.u2]
solver: {final_time: 1}
record: {signals: {x: x.y}}
"""
    with pytest.raises(DiagramError, match="block 'd'.*Pade"):
        linear_model(_model(text), inputs=["e.u1"], outputs=["x.y"])


def test_trim_finds_the_motor_at_rest_against_gravity_as_the_closed_form_and_xcos():
    m = _model(SLAVE)
    tr = trim(m, inputs=["motor.U"], u={"motor.U": 0.3}, outputs=["motor.qd", "motor.q"])
    qe = 0.01 * 0.3 / 1.0                                  # K U / R
    q = math.asin(qe / (0.01 * 9.81 * 0.05)) / 0.1         # m g S sin(nu q) = Q_e
    assert tr.success and tr.residual < 1e-12
    assert np.allclose(tr.x, [q, 0.0, qe], rtol=1e-12, atol=1e-14)
    x = XCOS["rest"]                                        # Xcos's order: qd, q, Qe
    assert np.allclose(tr.x, np.array(x["X"])[[1, 0, 2]], rtol=1e-9, atol=1e-12)
    # U free, q fixed at 1: U = R m g S sin(nu) / K
    tr = trim(m, inputs=["motor.U"], free_inputs=["motor.U"], outputs=["motor.qd", "motor.q"],
              y={"motor.q": 1.0})
    want = 1.0 * 0.01 * 9.81 * 0.05 * math.sin(0.1) / 0.01
    assert tr.success and abs(tr.w[0] - want) < 1e-12 * want
    x = XCOS["target"]
    assert abs(x["U"][0] - want) < 1e-9 * want and abs(x["X"][1] - 1) < 1e-12


def test_trim_with_a_free_angle_finds_the_constant_speed():
    # no gravity: with a free angle's derivative the motor turns at q' = K U / (R b + K^2)
    m = _model(MOTOR, m=0.0, U0=2.0)
    tr = trim(m, inputs=["motor.U"], free_derivatives=["motor.0"], fixed_states=["motor.0"])
    c = dict(m.context)
    speed = c["K"] * 2.0 / (c["R"] * c["b"] + c["K"] ** 2)
    assert tr.success
    assert abs(tr.x[1] - speed) < 1e-12 * speed and abs(tr.x[2] - c["b"] * speed) < 1e-12
    assert abs(tr.dx[0] - speed) < 1e-12 * speed and tr.x[0] == 0.0


def test_the_steady_option_linearizes_at_the_trimmed_state():
    m = _model(SLAVE)
    lm = linear_model(m, inputs=["motor.U"], outputs=["motor.q"], steady=True,
                      u={"motor.U": 0.3})
    qe = 0.003
    q = math.asin(qe / 0.004905) / 0.1
    assert np.allclose(lm.x0, [q, 0, qe], rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(lm.dx0)) < 1e-13
    # gravity's stiffness m g S nu cos(nu q) / Theta in the linear model
    assert abs(lm.A[1, 0] + 0.004905 * 0.1 * math.cos(0.1 * q) / 0.01) < 1e-12


def test_the_command_line_prints_and_writes_the_model_and_the_equilibrium(tmp_path, capsys):
    from blocksim import cli
    f = tmp_path / "motor.yaml"
    f.write_text(MOTOR)
    out = tmp_path / "out"
    code = cli.main(["linearize", str(f), "--input", "motor.U", "--output", "motor.q",
                     "--at", "0.2", "--out", str(out)])
    assert code == 0
    info = json.loads((out / "linearization.json").read_text())
    assert info["states"] == ["motor.0", "motor.1", "motor.2"] and info["t"] == 0.2
    assert info["jacobians"] == {"motor": "declared"}
    assert "motor.2 " in capsys.readouterr().out
    code = cli.main(["trim", str(f), "--input", "motor.U=0.3", "--output", "motor.q",
                     "--out", str(out)])
    assert code == 0
    assert json.loads((out / "trim.json").read_text())["success"] is True
    # no equilibrium: the angle's target is out of gravity's reach with U fixed
    code = cli.main(["trim", str(f), "--input", "motor.U=0.3", "--output", "motor.q=1",
                     "--fix-state", "motor.0=0.5", "--out", str(out)])
    assert code == 1 and "no equilibrium" in capsys.readouterr().out
    assert cli.main(["linearize", str(f), "--input", "motor.V", "--output", "motor.q",
                     "--out", str(out)]) == 2
    assert "no port 'V'" in capsys.readouterr().err


@pytest.mark.slow
def test_the_command_line_writes_bode_and_pole_zero_plots(tmp_path):
    pytest.importorskip("control")          # (its import: 1.5 s on an idle machine)
    from blocksim import cli
    f = tmp_path / "motor.yaml"
    f.write_text(MOTOR)
    out = tmp_path / "out"
    code = cli.main(["linearize", str(f), "--input", "motor.U", "--output", "motor.q",
                     "--plot", "bode,pz", "--out", str(out)])
    assert code == 0
    assert (out / "bode.png").stat().st_size > 10_000 and (out / "pz.png").exists()
    assert not (out / "step.png").exists()
    assert cli.main(["linearize", str(f), "--input", "motor.U", "--output", "motor.q",
                     "--plot", "nyquist", "--out", str(out)]) == 2


@pytest.mark.slow
def test_the_python_api_returns_a_control_state_space_with_the_names():
    control = pytest.importorskip("control")
    sys = blocksim.linearize(_model(MOTOR), inputs=["motor.U"], outputs=["motor.q"])
    assert isinstance(sys, control.StateSpace)
    assert sys.state_labels == ["motor/0", "motor/1", "motor/2"]
    assert sys.input_labels == ["motor/U"] and sys.output_labels == ["motor/q"]


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("scilab-cli") is None, reason="Scilab is not installed")
def test_xcos_lincos_and_steadycos_give_the_committed_numbers_again(tmp_path):
    src = ROOT / "tests" / "xcos"
    for name in ("linearize.sce", "xcos_helpers.sci"):
        shutil.copy(src / name, tmp_path / name)
    subprocess.run(["scilab-cli", "-nb", "-f", str(tmp_path / "linearize.sce"), "-quit"],
                   check=True, capture_output=True, timeout=600, stdin=subprocess.DEVNULL)
    fresh = json.loads((tmp_path / "linearize.json").read_text())
    assert fresh == XCOS

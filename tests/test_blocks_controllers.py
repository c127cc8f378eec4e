"""The discrete controllers (blocks/controllers.py) and the plain DC motor (blocks/motor.py)
against closed forms and transfer functions computed here with scipy, block by block
(``engine.testing``: the block's functions as Python and compiled by numba) and in diagrams."""
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import lfilter

import blocksim
from blocksim.blocks.controllers import (DiscreteIntegrator, DiscretePID,
                                         DiscreteTransferFunction, companion)
from blocksim.blocks.motor import PlainDCMotor
from blocksim.engine.testing import call_derivatives, call_outputs, call_update, instantiate

BOTH = pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
METHODS = ("forward_euler", "backward_euler", "trapezoidal")


def ticks(blk, p, inputs, fired=None, compiled=False):
    """Outputs and states of ``blk`` over the samples ``inputs`` (one tuple of input values
    per activation; ``fired`` per activation, default the sampling clock alone)."""
    z = blk.initial_discrete_state(p)
    ys, zs = [], []
    for k, u in enumerate(inputs):
        u = u if isinstance(u, tuple) else (u,)
        (y, *_) = call_outputs(blk, p, *u, z=z, compiled=compiled)
        ys.append(y.copy())
        f = (True,) * len(blk.event_inputs) if fired is None else fired[k]
        _, z = call_update(blk, p, None, z, *u, fired=f, compiled=compiled)
        zs.append(z.copy())
    return np.array(ys), np.array(zs)


# ---- the PID -------------------------------------------------------------------------------
def pid_tf(Kp, Ki, Kd, N, Ts, im, fm):
    """(num, den) in z of Kp + Ki I(z) + Kd N / (1 + N I(z)), I the integrator of each method
    (Simulink's Discrete PID Controller, written out by hand)."""
    integ = {"forward_euler": ([Ts], [1, -1]), "backward_euler": ([Ts, 0], [1, -1]),
             "trapezoidal": ([Ts / 2, Ts / 2], [1, -1])}
    ni, di = (np.array(c, float) for c in integ[im])
    nf, df = (np.array(c, float) for c in integ[fm])
    # D = Kd N df / (df + N nf)  (nf padded to the degree of df)
    nf = np.concatenate([np.zeros(df.size - nf.size), nf])
    dd = df + N * nf
    nd = Kd * N * df
    # u/e = Kp + Ki ni/di + nd/dd over the common denominator di dd
    num = np.polyadd(np.polyadd(Kp * np.polymul(di, dd), Ki * np.polymul(ni, dd)),
                     np.polymul(di, nd))
    return num, np.polymul(di, dd)


@pytest.mark.parametrize("fm", METHODS)
@pytest.mark.parametrize("im", METHODS)
def test_the_pid_is_simulinks_transfer_function_for_every_pair_of_methods(im, fm):
    Kp, Ki, Kd, N, Ts = 0.7, 3.0, 0.05, 40.0, 0.01
    blk, p = instantiate(DiscretePID, Kp=Kp, Ki=Ki, Kd=Kd, N=N, Ts=Ts, integrator_method=im,
                         filter_method=fm)
    e = np.random.default_rng(3).standard_normal(60)
    y, _ = ticks(blk, p, e)
    num, den = pid_tf(Kp, Ki, Kd, N, Ts, im, fm)
    assert np.abs(y[:, 0] - lfilter(num, den, e)).max() < 1e-12


@BOTH
def test_a_step_gives_the_closed_forms_of_each_term(compiled):
    Ts, Ki, Kd, N = 0.01, 2.0, 0.3, 50.0
    k = np.arange(8)
    for im, integral in (("forward_euler", Ki * Ts * k), ("backward_euler", Ki * Ts * (k + 1)),
                         ("trapezoidal", Ki * Ts * (k + 0.5))):
        blk, p = instantiate(DiscretePID, Kp=0.0, Ki=Ki, Kd=0.0, Ts=Ts, integrator_method=im)
        y, _ = ticks(blk, p, [1.0] * 8, compiled=compiled)
        assert np.abs(y[:, 0] - integral).max() < 1e-14, im
    for fm, d in (("forward_euler", N * Kd * (1 - N * Ts) ** k),
                  ("backward_euler", N * Kd / (1 + N * Ts) ** (k + 1)),
                  ("trapezoidal", N * Kd / (1 + N * Ts / 2) *
                   ((1 - N * Ts / 2) / (1 + N * Ts / 2)) ** k)):
        blk, p = instantiate(DiscretePID, Kp=0.0, Ki=0.0, Kd=Kd, N=N, Ts=Ts, filter_method=fm)
        y, _ = ticks(blk, p, [1.0] * 8, compiled=compiled)
        assert np.abs(y[:, 0] - d).max() < 1e-13, fm
    # N = inf: no filter, the backward difference Kd (e_k - e_(k-1)) / Ts
    blk, p = instantiate(DiscretePID, Kp=2.0, Ki=0.0, Kd=Kd, N=math.inf, Ts=Ts)
    e = np.array([1.0, 3.0, 2.0, 2.0])
    y, _ = ticks(blk, p, e, compiled=compiled)
    assert np.abs(y[:, 0] - (2 * e + Kd * np.diff(e, prepend=0.0) / Ts)).max() < 1e-12


def test_the_ideal_form_is_the_parallel_form_with_the_gains_multiplied():
    e = np.random.default_rng(4).standard_normal(30)
    common = dict(N=20.0, Ts=0.02, integrator_method="trapezoidal", I0=0.1, D0=0.02)
    ideal = ticks(*instantiate(DiscretePID, Kp=2.0, Ki=1.5, Kd=0.1, form="ideal", **common),
                  e)[0]
    par = ticks(*instantiate(DiscretePID, Kp=2.0, Ki=3.0, Kd=0.2, **common), e)[0]
    assert np.abs(ideal - par).max() < 1e-13


def test_output_limits_clamp_and_clamping_stops_the_integration_outward():
    # Kp = 1, Ki = 10, Ts = 0.1, u <= 1: e = 2 saturates (v = 2 + I > 1): I stays 0 with
    # clamping; without anti-windup it winds up by Ki Ts e = 2 a tick
    e = [2.0, 2.0, 2.0, -0.5, -0.5]
    kw = dict(Kp=1.0, Ki=10.0, Ts=0.1, N=math.inf, upper=1.0, lower=-5.0)
    y, z = ticks(*instantiate(DiscretePID, anti_windup="clamping", **kw), e)
    assert y[:, 0].tolist() == [1.0, 1.0, 1.0, -0.5, -1.0]
    assert z[:, 0].tolist() == [0.0, 0.0, 0.0, -0.5, -1.0]
    y, z = ticks(*instantiate(DiscretePID, **kw), e)
    assert y[:, 0].tolist() == [1.0, 1.0, 1.0, 1.0, 1.0]     # wound up: I = 6 at k = 3
    assert z[:, 0].tolist() == [2.0, 4.0, 6.0, 5.5, 5.0]
    # with a backward Euler integrator the clamped sample integrates nothing either
    y, z = ticks(*instantiate(DiscretePID, anti_windup="clamping",
                              integrator_method="backward_euler", **kw), e)
    assert y[:, 0].tolist() == [1.0, 1.0, 1.0, -1.0, -1.5]
    assert z[:, 0].tolist() == [0.0, 0.0, 0.0, -0.5, -1.0]


@BOTH
def test_back_calculation_relaxes_the_integrator_to_its_fixed_point(compiled):
    # saturated at upper with e constant: I_(k+1) = I_k + Ts (Ki e + Kb (upper - Kp e - I_k)),
    # so I_k - I* = (1 - Ts Kb)^k (I_0 - I*), I* = upper - Kp e + Ki e / Kb
    Kp, Ki, Kb, Ts, e, up = 0.5, 4.0, 20.0, 0.01, 3.0, 1.0
    blk, p = instantiate(DiscretePID, Kp=Kp, Ki=Ki, Ts=Ts, upper=up, anti_windup=
                         "back_calculation", Kb=Kb)
    y, z = ticks(blk, p, [e] * 30, compiled=compiled)
    star = up - Kp * e + Ki * e / Kb
    k = np.arange(1, 31)
    assert np.abs(z[:, 0] - star * (1 - (1 - Ts * Kb) ** k)).max() < 1e-13
    assert (y[:, 0] == up).all()


@pytest.mark.parametrize("im", ["backward_euler", "trapezoidal"])
def test_back_calculation_with_an_implicit_integrator_solves_its_sample_exactly(im):
    Kp, Ki, Kb, Ts, up = 0.5, 4.0, 20.0, 0.01, 1.0
    c = 1.0 if im == "backward_euler" else 0.5
    blk, p = instantiate(DiscretePID, Kp=Kp, Ki=Ki, Ts=Ts, upper=up, lower=-up, Kb=Kb,
                         anti_windup="back_calculation", integrator_method=im)
    e = [3.0, 3.0, -4.0, 0.1, 2.0]
    z = blk.initial_discrete_state(p)
    for ek in e:
        (y,) = call_outputs(blk, p, ek, z=z)
        _, z2 = call_update(blk, p, None, z, ek, fired=(True,))
        w = (z2[0] - z[0]) / Ts                          # what it integrated
        v = Kp * ek + z[0] + Ts * c * w                  # the unlimited output
        assert y[0] == pytest.approx(min(max(v, -up), up), abs=1e-15)
        if abs(v) > up:                                  # w = Ki e + Kb (u - v), with this v
            assert w == pytest.approx(Ki * ek + Kb * (y[0] - v), abs=1e-12)
        else:
            assert w == pytest.approx(Ki * ek, abs=1e-15)
        z = z2


def test_reset_to_the_initial_states_and_bumpless_reset():
    kw = dict(Kp=2.0, Ki=5.0, Kd=0.1, N=10.0, Ts=0.1, I0=0.3, D0=0.0)
    blk, p = instantiate(DiscretePID, reset="initial", **kw)
    assert blk.event_inputs == ["in", "reset"] and [i.name for i in blk.inputs] == ["e"]
    fired = [(True, False)] * 3 + [(True, True), (True, False)]
    y, z = ticks(blk, p, [1.0] * 5, fired=fired)
    assert z[3].tolist() == [0.3, 0.0]                    # back to I0, D0
    assert y[4, 0] == y[0, 0]                             # starts over
    blk, p = instantiate(DiscretePID, reset="bumpless", **kw)
    assert [i.name for i in blk.inputs] == ["e", "track"]
    assert blk.outputs_[0].depends_on == ("e",)
    fired = [(True, False), (True, False), (False, True), (True, False)]
    y, z = ticks(blk, p, [(1.0, 7.0)] * 4, fired=fired)
    # at the reset (no sample) the integrator takes track - Kp e - D, the filter stays; at the
    # next sample, the same e, the output is track again: no bump
    d = 10 * (0.1 * 1.0 - z[1, 1])
    assert z[2, 1] == z[1, 1] and z[2, 0] == pytest.approx(7.0 - 2.0 - d, abs=1e-14)
    assert y[3, 0] == pytest.approx(7.0, abs=1e-13)


def test_pid_parameters_are_checked():
    with pytest.raises(Exception, match="N Ts must be below 2"):
        instantiate(DiscretePID, Ts=0.1, N=100.0)
    instantiate(DiscretePID, Ts=0.1, N=100.0, filter_method="backward_euler")
    with pytest.raises(Exception, match="lower must be below upper"):
        instantiate(DiscretePID, Ts=0.1, lower=1.0, upper=1.0)
    with pytest.raises(ValueError, match="Ts"):
        instantiate(DiscretePID, Ts=0.0)


# ---- the integrator ------------------------------------------------------------------------
@BOTH
def test_the_discrete_integrator_methods_and_their_feedthrough(compiled):
    K, Ts = 2.0, 0.1
    u = np.array([1.0, -2.0, 0.5, 3.0, 0.0])
    for m, c in (("forward_euler", 0), ("backward_euler", 1), ("trapezoidal", 0.5)):
        blk, p = instantiate(DiscreteIntegrator, {"u": 1, "y": 1}, K=K, Ts=Ts, method=m,
                             initial=0.5)
        assert blk.outputs_[0].depends_on == (() if m == "forward_euler" else ("u",))
        y, _ = ticks(blk, p, u, compiled=compiled)
        # y_k = x0 + K Ts (sum_{j<k} u_j + c u_k), the sums of the three rules
        ref = 0.5 + K * Ts * (np.cumsum(u) - u + c * u) if m != "trapezoidal" else \
            0.5 + K * Ts * (np.cumsum(u) - u / 2)
        assert np.abs(y[:, 0] - ref).max() < 1e-14, m
        # the transfer functions K Ts/(z-1), K Ts z/(z-1), K Ts/2 (z+1)/(z-1) (x0 = 0)
        blk, p = instantiate(DiscreteIntegrator, {"u": 1, "y": 1}, K=K, Ts=Ts, method=m)
        num = {"forward_euler": [0, K * Ts], "backward_euler": [K * Ts, 0],
               "trapezoidal": [K * Ts / 2, K * Ts / 2]}[m]
        assert np.abs(ticks(blk, p, u, compiled=compiled)[0][:, 0] -
                      lfilter(num, [1, -1], u)).max() < 1e-14


@BOTH
def test_the_discrete_integrator_limits_as_simulinks(compiled):
    kw = dict(K=1.0, Ts=1.0, lower=-1.0, upper=2.0)
    u = [1.5, 1.5, -1.0, -3.0, 0.5]
    y, z = ticks(*instantiate(DiscreteIntegrator, {"u": 1, "y": 1}, method="forward_euler",
                              **kw), u, compiled=compiled)
    assert y[:, 0].tolist() == [0.0, 1.5, 2.0, 1.0, -1.0]
    assert z[:, 0].tolist() == [1.5, 2.0, 1.0, -1.0, -0.5]
    y, z = ticks(*instantiate(DiscreteIntegrator, {"u": 1, "y": 1}, method="backward_euler",
                              **kw), u, compiled=compiled)
    assert y[:, 0].tolist() == [1.5, 2.0, 1.0, -1.0, -0.5]
    y, z = ticks(*instantiate(DiscreteIntegrator, {"u": 1, "y": 1}, method="trapezoidal",
                              **kw), u, compiled=compiled)
    # y = sat(x + u/2), x <- y + u/2
    assert y[:, 0].tolist() == [0.75, 2.0, 2.0, 0.0, -1.0]
    assert z[:, 0].tolist() == [1.5, 2.75, 1.5, -1.5, -0.75]


@BOTH
def test_the_discrete_integrator_resets_to_its_x0_input_and_is_vector(compiled):
    blk, p = instantiate(DiscreteIntegrator, {"u": 2, "y": 2, "x0": 2}, Ts=0.5,
                         initial=[0.0, 1.0], reset=True, upper=10.0)
    assert blk.event_inputs == ["in", "reset"]
    fired = [(True, False), (True, False), (False, True), (True, False)]
    y, z = ticks(blk, p, [([1.0, 2.0], [4.0, 20.0])] * 4, fired=fired, compiled=compiled)
    assert z[1].tolist() == [1.0, 3.0] and z[2].tolist() == [4.0, 10.0]
    assert y[3].tolist() == [4.0, 10.0] and z[3].tolist() == [4.5, 10.0]


# ---- the transfer function in z ------------------------------------------------------------
@BOTH
@pytest.mark.parametrize("num, den", [([0.5, 1.0], [1.0, -0.3, 0.1]),        # DLR's test case
                                      ([2.0, -1.0, 0.25], [4.0, 0.0, -1.0]),  # D != 0, a0 != 1
                                      ([0.0, 0.0, 3.0], [1.0, -0.5]),         # leading zeros
                                      ([3.0], [2.0])])                        # a gain
def test_the_discrete_transfer_function_is_the_difference_equation(num, den, compiled):
    blk, p = instantiate(DiscreteTransferFunction, num=num, den=den)
    u = np.random.default_rng(5).standard_normal(40)
    y, _ = ticks(blk, p, u, compiled=compiled)
    # lfilter's coefficients are of z^-1: the numerator aligned on the denominator's degree
    n_, d_ = np.trim_zeros(np.asarray(num, float), "f"), np.trim_zeros(np.asarray(den, float), "f")
    assert np.abs(y[:, 0] - lfilter(np.pad(n_, (d_.size - n_.size, 0)), d_, u)).max() < 1e-13
    assert (blk.outputs_[0].depends_on is None) == (n_.size == d_.size)


def test_the_companion_form_is_scilabs_cont_frm():
    # Xcos's DLR of (0.5 + z) / (z^2 - 0.3 z + 0.1): A = [0 1; -0.1 0.3], B = [0; 1], C = [0.5 1]
    A, B, C, D = companion([1.0, 0.5], [1.0, -0.3, 0.1])
    assert A.tolist() == [[0, 1], [-0.1, 0.3]] and B.tolist() == [[0], [1]]
    assert C.tolist() == [[0.5, 1.0]] and D.tolist() == [[0.0]]
    with pytest.raises(Exception, match="improper"):
        instantiate(DiscreteTransferFunction, num=[1, 0, 0], den=[1, 0])


def test_the_xcos_import_gives_dlr_as_the_discrete_transfer_function(tmp_path):
    from pathlib import Path
    from blocksim.engine.xcos import load_xcos
    d = load_xcos(Path(__file__).parent / "xcos_files" / "discrete_lti.zcos")
    (b,) = [b for b in d.blocks if b.name == "dlr1"]
    assert b.type == "discrete_transfer_function"
    assert [float(v) for v in b.params["num"]] == [1.0, 0.5]
    assert [float(v) for v in b.params["den"]] == [1.0, -0.3, 0.1]


# ---- feedthrough declared per configuration, in the listings -------------------------------
def test_listings_state_the_feedthrough_rule_of_blocks_whose_feedthrough_varies():
    from blocksim.engine.block.palette_doc import block_ports
    from blocksim.engine.compile.palette import default_registry
    reg = default_registry()
    for name, words in (("discrete_state_space", "only if D has a nonzero entry"),
                        ("state_space", "only if D has a nonzero entry"),
                        ("transfer_function", "only if deg num = deg den"),
                        ("discrete_transfer_function", "only if deg num = deg den"),
                        ("discrete_integrator", "backward_euler and trapezoidal")):
        ports, _ = block_ports(reg.get(name))
        assert words in ports["outputs"][0][1], name
    # and the blocks do what the rules say
    from blocksim.blocks.discrete import DiscreteStateSpace
    one = dict(A=[[0.5]], B=[[1.0]], C=[[1.0]])
    assert instantiate(DiscreteStateSpace, **one)[0].outputs_[0].depends_on == ()
    assert instantiate(DiscreteStateSpace, D=0.2, **one)[0].outputs_[0].depends_on is None


def _configurations(cls):
    """Parameter sets of ``cls``: the defaults (with its listing's example), then each bool
    flipped and each choice's every value, one at a time."""
    from blocksim.engine.block.palette_doc import _example_value
    base = {q.name: _example_value(q) for q in cls.parameters if q.required}
    base.update(getattr(cls, "doc_example", {}) or {})
    yield base
    for q in cls.parameters:
        if q.kind == "bool":
            yield {**base, q.name: not bool(q.default)}
        elif q.kind == "choice":
            for c in q.choices:
                yield {**base, q.name: c}


def test_no_block_changes_its_feedthrough_with_a_structural_parameter_without_saying_so():
    from blocksim.engine.block.api import convert_param, make_params
    from blocksim.engine.compile.palette import default_registry
    reg = default_registry()
    for name in reg.names():
        cls = reg.get(name)
        seen: dict[str, set] = {}
        for conf in _configurations(cls):
            try:
                vals = {q.name: convert_param(q, conf.get(q.name, q.default))
                        for q in cls.parameters}
                blk = cls("b", make_params(cls, vals), {})
            except Exception:
                continue                      # (a configuration that needs more parameters)
            for o in blk.outputs_:
                seen.setdefault(o.name, set()).add(o.depends_on)
        rules = getattr(cls, "feedthrough_rules", {})
        for port, deps in seen.items():
            assert len(deps) == 1 or port in rules, (name, port, deps)


# ---- the plain motor -----------------------------------------------------------------------
def motor_matrices(R=1.0, L=0.5e-3, K=0.02, J=2e-5, b=1e-5):
    A = np.array([[0, 1, 0], [0, -b / J, K / J], [0, -K / L, -R / L]])
    B = np.array([[0, 0], [0, -1 / J], [1 / L, 0]])          # inputs V, T_load
    return A, B


def test_the_plain_motor_derivatives_and_defaults():
    blk, p = instantiate(PlainDCMotor)
    assert [i.name for i in blk.inputs] == ["V"]
    assert all(o.depends_on == () for o in blk.outputs_)
    x = np.array([0.3, 100.0, 2.0])
    A, B = motor_matrices()
    assert np.abs(call_derivatives(blk, p, x, 12.0) - (A @ x + B @ [12.0, 0.0])).max() < 1e-9
    blk, p = instantiate(PlainDCMotor, load=True)
    assert [i.name for i in blk.inputs] == ["V", "T_load"]
    assert np.abs(call_derivatives(blk, p, x, 12.0, 0.05) - (A @ x + B @ [12.0, 0.05])
                  ).max() < 1e-9
    assert [v[0] for v in call_outputs(blk, p, 12.0, 0.05, x=x)] == [0.3, 100.0, 2.0, 0.04]
    # a plausible small motor: 48.8 rad/s per volt at no load, L/R = 0.5 ms
    assert 0.02 / (0.02 ** 2 + 1e-5 * 1.0) == pytest.approx(48.78, abs=0.01)


def test_the_plain_motor_step_response_is_the_exact_linear_solution():
    d = blocksim.loads("""
        blocksim: 1
        blocks:
          v: {type: step, time: 0, after: 12}
          m: {type: dc_motor_plain}
        links: [v.y -> m.V]
        solver: {final_time: 0.1, rtol: 1e-10, atol: 1e-12}
        record: {every: 0.01, signals: {w: m.w, theta: m.theta, i: m.i}}
        """)
    r = blocksim.run(d, engine="interpreted")
    A, B = motor_matrices()
    M = expm(np.block([[A, B[:, :1]], [np.zeros((1, 4))]]) * 0.01)
    x, ref = np.zeros(4), []
    x[3] = 12.0
    for _ in r.t:
        ref.append(x[:3].copy())
        x = M @ x
    ref = np.array(ref)
    assert np.abs(r["w"] - ref[:, 1]).max() < 1e-5 * 585        # rtol 1e-10: measured 2e-7
    assert np.abs(r["theta"] - ref[:, 0]).max() < 1e-6
    assert np.abs(r["i"] - ref[:, 2]).max() < 1e-5


def test_a_sample_time_unlike_the_clocks_period_is_a_warning_before_the_run():
    text = """
        blocksim: 1
        context: {Ts: 0.01}
        blocks:
          e:   {type: constant, value: 1}
          clk: {type: clock, period: CLOCK}
          pi:  {type: discrete_pid, Ts: Ts}
          i:   {type: discrete_integrator, Ts: 0.01}
        links: [e.y -> pi.e, e.y -> i.u]
        events: [clk -> pi, clk -> i]
        """
    m = blocksim.compile(blocksim.loads(text.replace("CLOCK", "Ts")))
    assert m.warnings == []
    m = blocksim.compile(blocksim.loads(text.replace("CLOCK", "0.001")))
    assert len(m.warnings) == 2
    assert "block 'pi': Ts = 0.01 s, but 'clk' activates it every 0.001 s" in m.warnings[0]

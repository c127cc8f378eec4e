"""The friction library: every law has the friction interface, the same law written three ways
(one expression, a YAML subsystem, a user's Python class) gives the same trajectory, and the
dynamic laws agree with independent computations (LuGre's steady state is its Stribeck curve;
Dahl's force at constant velocity has a closed form)."""
from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.blocks.friction import (DahlFriction, FrictionExpr, KarnoppFriction, LuGreFriction,
                                     stribeck_curve)
from blocksim.engine.errors import ParameterError
from blocksim.engine.testing import (call_derivatives, call_outputs, call_select_modes,
                                     call_zero_crossings, instantiate)

ROOT = Path(__file__).resolve().parents[1]
MRAC = ROOT / "diagrams" / "mrac_master_slave.yaml"
PLUGIN = ROOT / "examples" / "plugins" / "my_friction.py"
TISSUE_LINE = ("  tissue:   {type: tissue_friction, Aw: Aw, Bw: Bw, Cw: Cw, Dw: Dw, nu: nu, "
               "S: S}")

FRICTION_TYPES = ["tissue_friction", "linear_drag", "friction_expr", "coulomb_viscous",
                  "stribeck", "dahl_friction", "lugre_friction", "karnopp_friction"]


def run_text(tmp_path, text, name="d.yaml", **kw):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).lstrip())
    return blocksim.run(str(p), **kw)


# ---- the interface ---------------------------------------------------------------------------
@pytest.mark.parametrize("law", FRICTION_TYPES)
def test_every_law_has_the_friction_interface(tmp_path, law):
    extra = ', F: "-3*v"' if law == "friction_expr" else ""
    m = blocksim.compile(_write(tmp_path, f"""
        blocksim: 1
        context: {{nu: 0.2, S: 0.1}}
        blocks:
          w: {{type: constant, value: 0.5}}
          f: {{type: {law}, nu: nu, S: S{extra}}}
        links: [w.y -> f.qd]
        record: {{signals: {{Q: f.Q, F: f.F}}}}
        """))
    assert {r.name for r in m.record} == {"Q", "F"}
    r = blocksim.run(m, final_time=0.01)
    # Q = ν S F, and the force opposes the motion (qd > 0 -> F <= 0)
    np.testing.assert_allclose(r["Q"], 0.2 * 0.1 * r["F"], rtol=1e-12, atol=1e-15)
    assert np.all(r["F"][1:] <= 0)


def _write(tmp_path, text, name="d.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).lstrip())
    return str(p)


# ---- expression: a static law in one line -----------------------------------------------------
def test_expression_block_writes_coulomb_viscous_in_one_line(tmp_path):
    """The core `expression` block, with context parameters and a zero crossing at v = 0."""
    r = run_text(tmp_path, """
        blocksim: 1
        context: {Fc: 2, Fv: 5}
        blocks:
          v:   {type: sine, amplitude: 1, frequency: 3}
          law: {type: expression, expr: "-(Fc*sign(u1) + Fv*u1)", zero_crossing: true}
          i:   integrator
        links: [v.y -> law.u1, law.y -> i.u]
        solver: {rtol: 1e-11, atol: 1e-12, final_time: 2}
        record: {signals: {F: law.y, I: i.y}}
        """)
    assert r.stats.zero_crossings == 1          # sin(3t) changes sign once, at t = pi/3
    # closed form of the integral: -Fc|...| piecewise, plus -Fv (1 - cos 3t)/3
    t = r.t
    tc = math.pi / 3
    exact = -2 * np.where(t < tc, t, 2 * tc - t) - 5 * (1 - np.cos(3 * t)) / 3
    np.testing.assert_allclose(r["I"], exact, atol=1e-9)


# ---- the same law three ways: small diagram ---------------------------------------------------
BENCH = """
    blocksim: 1
    context: {{Fc: 0.4, Fv: 30, nu: 0.5, S: 0.2}}
    {plugins}
    blocks:
      push:  {{type: sine, amplitude: 1.5, frequency: 2}}      # torque [N m]
      T:     {{type: sum, signs: "++"}}
      body:  {{type: inertia, I: 0.05, qd0: 1}}
      fr:    {law}
    links:
      - push.y -> T.u1
      - fr.Q -> T.u2
      - T.y -> body.T
      - body.qd -> fr.qd
    solver: {{rtol: 1e-10, atol: 1e-12, final_time: 6}}
    record: {{every: 0.01, signals: {{q: body.q, qd: body.qd, F: fr.F}}}}
    """

THREE_WAYS = {
    "expression": ("", '{type: friction_expr, F: "-(Fc*sign(v) + Fv*v)", zero_crossing: true, '
                       'nu: nu, S: S}'),
    "subsystem": ("", "{type: coulomb_viscous, Fc: Fc, Fv: Fv, nu: nu, S: S}"),
    "python": (f"plugins: [{PLUGIN}]", "{type: my_coulomb_viscous, Fc: Fc, Fv: Fv, nu: nu, "
                                       "S: S}"),
}


@pytest.mark.parametrize("compiled", [False, True])
def test_the_users_plugin_on_its_own(compiled):
    """examples/plugins/my_friction.py, as its author would test it: by hand, both runs."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("my_friction_test", PLUGIN)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    blk, p = instantiate(mod.CoulombViscous, Fc=2.0, Fv=30.0, nu=0.5, S=0.2)
    kw = dict(compiled=compiled)
    for qd, zf in ((3.0, 1.0), (-3.0, -1.0), (0.0, 1.0)):
        v = 0.1 * qd
        assert list(call_zero_crossings(blk, p, [], [1.0], [qd], **kw)) == [v]
        assert list(call_select_modes(blk, p, [], [-zf], [qd], **kw)) == [zf]
        Q, F = call_outputs(blk, p, [qd], z=[zf], **kw)
        assert F[0] == pytest.approx(-(2.0 * zf + 30.0 * v), rel=1e-15)
        assert Q[0] == pytest.approx(0.1 * F[0], rel=1e-15)
    assert list(call_select_modes(blk, p, [], [1.0], [3.0], crossed=[-1], **kw)) == [-1.0]
    assert list(call_select_modes(blk, p, [], [-1.0], [3.0], crossed=[0], **kw)) == [-1.0]


def test_same_law_three_ways_same_trajectory(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")   # (the plugin is outside the diagram folder)
    res = {}
    for way, (plugins, law) in THREE_WAYS.items():
        res[way] = run_text(tmp_path, BENCH.format(plugins=plugins, law=law), f"{way}.yaml")
    ref = res["expression"]
    assert ref.stats.zero_crossings >= 3          # the velocity reverses several times
    for way in ("subsystem", "python"):
        r = res[way]
        assert r.stats.zero_crossings == ref.stats.zero_crossings
        for k in ("q", "qd", "F"):
            assert np.max(np.abs(r[k] - ref[k])) <= 1e-9, (way, k)
    # and the flattened subsystem is three leaf blocks, no trace of the subsystem at run time
    m = blocksim.compile(str(tmp_path / "subsystem.yaml"))
    assert [cb.name for cb in m.blocks if cb.name.startswith("fr")] == \
        ["fr.speed", "fr.law", "fr.torque"]
    assert {cb.block.type_name for cb in m.blocks} == {"sine", "sum", "inertia", "gain",
                                                        "expression"}


# ---- the same law three ways: in the paper's diagram ------------------------------------------
SOFT_SUB = """
    blocksim: 1
    subsystem:
      parameters: {Fc: 10, vc: 0.005, Fv: 200, nu: 0.1, S: 0.05}
      inputs: {qd: speed.u}
      outputs: {Q: torque.y, F: law.y}
    context: {nuS: nu*S}
    blocks:
      speed:  {type: gain, gain: nuS}
      law:    {type: expression, expr: "-(Fc*tanh(u1/vc) + Fv*u1)"}
      torque: {type: gain, gain: nuS}
    links: [speed.y -> law.u1, law.y -> torque.u]
    """

SOFT_PY = """
    import math

    from blocksim.engine.block import Block, Param

    class SoftCoulomb(Block):
        type_name = "soft_coulomb_test"
        parameters = (Param("Fc", "float", 10.0), Param("vc", "float", 0.005),
                      Param("Fv", "float", 200.0), Param("nu", "float", 0.1),
                      Param("S", "float", 0.05))

        def setup(self, p):
            self.add_input("qd")
            self.add_output("Q", size="qd")
            self.add_output("F", size="qd")

        @staticmethod
        def outputs(t, x, z, u, p, y):
            for i in range(y.F.size):
                v = p.nu * p.S * u.qd[i]
                f = -(p.Fc * math.tanh(v / p.vc) + p.Fv * v)
                y.Q[i] = p.nu * p.S * f
                y.F[i] = f
    """


def mrac_with(tmp_path, tissue_line, name):
    text = MRAC.read_text()
    assert text.count(TISSUE_LINE) == 1
    p = tmp_path / name
    p.write_text(text.replace(TISSUE_LINE, tissue_line))
    return p


def test_same_law_three_ways_in_the_mrac_diagram(tmp_path):
    (tmp_path / "soft.yaml").write_text(textwrap.dedent(SOFT_SUB).lstrip())
    (tmp_path / "soft.py").write_text(textwrap.dedent(SOFT_PY).lstrip())
    lines = {
        "expression": '  tissue: {type: friction_expr, F: "-(10*tanh(v/0.005) + 200*v)", '
                      'nu: nu, S: S}',
        "subsystem": "  tissue: {type: soft.yaml, nu: nu, S: S}",
        "python": "  tissue: {type: soft.py:SoftCoulomb, nu: nu, S: S}",
    }
    res = {}
    for way, line in lines.items():
        p = mrac_with(tmp_path, line, f"mrac_{way}.yaml")
        res[way] = blocksim.run(str(p), set={"dt": 1e-3, "final_time": 0.6})
    ref = res["expression"]
    assert len(ref.t) > 50
    for way in ("subsystem", "python"):
        for k in ("qS", "qdS", "U", "Q_ext"):
            diff = np.max(np.abs(res[way][k] - ref[k]))
            assert diff <= 1e-9, (way, k, diff)
    # the law does act: the tissue torque differs from the paper's tissue model
    paper = blocksim.run(str(MRAC), set={"dt": 1e-3, "final_time": 0.6})
    assert np.max(np.abs(paper["Q_ext"] - ref["Q_ext"])) > 1e-3


# ---- LuGre ---------------------------------------------------------------------------------
LUGRE_VS_STRIBECK = """
    blocksim: 1
    context: {{w: {w}, Fc: 1, Fs: 1.5, vs: 1e-3, s2: 0.4}}
    blocks:
      qd: {{type: constant, value: w}}
      lg: {{type: lugre_friction, Fc: Fc, Fs: Fs, vs: vs, sigma2: s2}}
      st: {{type: stribeck, Fc: Fc, Fs: Fs, vs: vs, Fv: s2}}
    links: [qd.y -> lg.qd, qd.y -> st.qd]
    solver: {{method: Radau, rtol: 1e-10, atol: 1e-14, final_time: {T}}}
    record: {{signals: {{lugre: lg.F, stribeck: st.F, z: lg.z_}}}}
    """


@pytest.mark.parametrize("w", [-0.4, 0.002, 0.01, 0.04, 0.2, 2.0])   # v = w/200 m/s
def test_lugre_steady_state_is_its_stribeck_curve(tmp_path, w):
    v = 0.1 * 0.05 * w
    # the bristles settle with the time constant g(v)/(sigma0 |v|); wait 40 of them
    T = 40 * 1.5 / (1e5 * abs(v))
    text = LUGRE_VS_STRIBECK.format(w=w, T=T).replace(", z: lg.z_", "")
    r = run_text(tmp_path, text)
    expected = -stribeck_curve(v, 1.0, 1.5, 1e-3, 0.4)
    assert r["stribeck"][-1] == pytest.approx(expected, rel=1e-12)
    assert r["lugre"][-1] == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize("compiled", [False, True])
def test_lugre_block_on_its_own(compiled):
    """Against a hand-made state (no simulator): z at its steady value gives dz/dt = 0."""
    blk, p = instantiate(LuGreFriction, {"qd": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0)
    v = 0.002
    g = 1 + 0.5 * math.exp(-(v / 1e-3) ** 2)
    zss = g / 1e5
    (dz,) = call_derivatives(blk, p, [zss], [v], compiled=compiled)
    assert abs(dz) < 1e-15
    Q, F = call_outputs(blk, p, [v], x=[zss], compiled=compiled)
    assert F[0] == pytest.approx(-(g + 0.4 * v), rel=1e-12)
    assert Q[0] == F[0]


@pytest.mark.parametrize("compiled", [False, True])
def test_lugre_away_from_steady_state_by_hand(compiled):
    """Off its steady state, with ν S ≠ 1 and both signs of v: dz/dt and F = −(σ₀ z + σ₁ ż +
    σ₂ v) computed by hand."""
    s0, s1, s2, Fc, Fs, vs, nu, S = 1e3, 5.0, 0.3, 0.5, 2.0, 0.1, 0.5, 0.4
    blk, p = instantiate(LuGreFriction, sigma0=s0, sigma1=s1, sigma2=s2, Fc=Fc, Fs=Fs, vs=vs,
                         nu=nu, S=S)
    for qd, z in ((0.3, 1e-4), (-2.0, 3e-4), (0.0, -2e-4), (1.7, -5e-4)):
        v = nu * S * qd
        g = Fc + (Fs - Fc) * math.exp(-(v / vs) ** 2)
        dz = v - s0 * abs(v) * z / g
        assert call_derivatives(blk, p, [z], [qd], compiled=compiled)[0] == \
            pytest.approx(dz, rel=1e-13, abs=1e-18)
        Q, F = call_outputs(blk, p, [qd], x=[z], compiled=compiled)
        f = -(s0 * z + s1 * dz + s2 * v)
        assert F[0] == pytest.approx(f, rel=1e-13)
        assert Q[0] == pytest.approx(nu * S * f, rel=1e-13)


# ---- Dahl ----------------------------------------------------------------------------------
def test_dahl_against_its_closed_form(tmp_path):
    w, sigma0, Fc = 20.0, 2e3, 3.0
    v = 0.1 * 0.05 * w                                     # 0.1 m/s
    r = run_text(tmp_path, f"""
        blocksim: 1
        blocks:
          qd: {{type: constant, value: {w}}}
          d:  {{type: dahl_friction, sigma0: {sigma0}, Fc: {Fc}}}
        links: [qd.y -> d.qd]
        solver: {{rtol: 1e-11, atol: 1e-13, final_time: 0.2}}
        record: {{every: 1e-3, signals: {{F: d.F}}}}
        """)
    exact = -Fc * (1 - np.exp(-sigma0 * v * r.t / Fc))
    err = np.max(np.abs(r["F"] - exact))
    assert err < 1e-8, err
    assert r["F"][-1] == pytest.approx(-Fc, rel=1e-4)      # saturates at the Coulomb level


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("alpha", [1.0, 0.5, 2.5])
def test_dahl_block_on_its_own(compiled, alpha):
    """dφ/dt = σ₀ v |r|^α sgn r with r = 1 − (φ/Fc) sgn v, and F = −φ, by hand (ν S ≠ 1,
    both signs of v and of r, v = 0)."""
    s0, Fc, nu, S = 1e3, 2.0, 0.5, 0.4
    blk, p = instantiate(DahlFriction, sigma0=s0, Fc=Fc, alpha=alpha, nu=nu, S=S)
    for qd in (-3.0, -0.01, 0.0, 0.02, 5.0):
        v = nu * S * qd
        sv = math.copysign(1.0, v) if v else 0.0
        for phi in (-3.0, -2.0, -0.5, 0.0, 1.0, 2.0, 4.0):
            r = 1.0 - phi / Fc * sv
            sr = math.copysign(1.0, r) if r else 0.0
            (dphi,) = call_derivatives(blk, p, [phi], [qd], compiled=compiled)
            assert dphi == pytest.approx(s0 * v * abs(r) ** alpha * sr, rel=1e-14, abs=0)
            Q, F = call_outputs(blk, p, [qd], x=[phi], compiled=compiled)
            assert F[0] == -phi and Q[0] == pytest.approx(-nu * S * phi, rel=1e-15)


# ---- Karnopp --------------------------------------------------------------------------------
@pytest.mark.parametrize("compiled", [False, True])
def test_karnopp_zones_on_a_hand_made_state(compiled):
    blk, p = instantiate(KarnoppFriction, {"qd": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0, Fc=1.0,
                         Fs=2.0, Fv=0.5, dv=0.01)
    kw = dict(compiled=compiled)
    z = call_select_modes(blk, p, [], np.ones(2), [0.005], **kw)
    assert list(z) == [-1.0, 1.0]                          # inside the band: sticking
    _, F = call_outputs(blk, p, [0.005], z=z, **kw)
    assert F[0] == pytest.approx(-2.0 * 0.005 / 0.01, rel=1e-14)
    z = call_select_modes(blk, p, [], z, [0.3], **kw)
    assert list(z) == [1.0, 1.0]
    _, F = call_outputs(blk, p, [0.3], z=z, **kw)
    assert F[0] == pytest.approx(-(1.0 + 0.5 * 0.3), rel=1e-14)
    z = call_select_modes(blk, p, [], z, [-0.3], **kw)
    assert list(z) == [-1.0, -1.0]
    _, F = call_outputs(blk, p, [-0.3], z=z, **kw)
    assert F[0] == pytest.approx(1.0 + 0.5 * 0.3, rel=1e-14)
    blk, p = instantiate(KarnoppFriction, {"qd": 1, "Fa": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0,
                         Fs=2.0, dv=0.01, applied_force=True)
    # with the applied force, the modes of Fa - Fs and Fa + Fs say whether it is held
    for fa, zfa, f in ((1.2, [-1.0, 1.0], -1.2),          # balances the applied force
                       (5.0, [1.0, 1.0], -2.0),           # up to the stiction force
                       (-5.0, [-1.0, -1.0], 2.0)):
        z = call_select_modes(blk, p, [], np.ones(4), [0.0], [fa], **kw)
        assert list(z) == [-1.0, 1.0] + zfa
        _, F = call_outputs(blk, p, [0.0], [fa], z=z, **kw)
        assert F[0] == f
    _, F = call_outputs(blk, p, [0.5], [-5.0], z=[1.0, 1.0, -1.0, -1.0], **kw)
    assert F[0] == -1.0                                     # sliding: Fa plays no part


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("applied", [False, True])
def test_karnopp_surfaces_and_modes_by_hand(compiled, applied):
    """ν S ≠ 1: the surfaces are v ∓ Δv with v = ν S q̇; the modes follow the surfaces' signs
    when fresh, the crossings otherwise; the force is read from the modes alone (a frozen
    mode, even one the velocity contradicts, is what the solver step integrates)."""
    nu, S, Fc, Fs, Fv, dv = 0.5, 0.4, 1.0, 1.5, 0.3, 1e-2
    blk, p = instantiate(KarnoppFriction, Fc=Fc, Fs=Fs, Fv=Fv, dv=dv, nu=nu, S=S,
                         applied_force=applied)
    kw = dict(compiled=compiled)
    # (with the applied force Fa = 0.7, two more surfaces: Fa - Fs and Fa + Fs, whose modes
    # are -1 and +1 here: within the stiction force)
    extra = (-1.0, 1.0) if applied else ()
    ng = 4 if applied else 2
    for qd in (-1.0, -0.05, -0.04, 0.0, 0.01, 0.05, 2.0):
        v = nu * S * qd
        u = [[qd], [0.7]] if applied else [[qd]]
        g = call_zero_crossings(blk, p, [], np.ones(ng), *u, **kw)
        np.testing.assert_allclose(g, [v - dv, v + dv] + ([0.7 - Fs, 0.7 + Fs] if applied
                                                          else []), rtol=1e-15, atol=0)
        zf = call_select_modes(blk, p, [], [1.0, -1.0] + [1.0] * (ng - 2), *u, **kw)
        assert list(zf) == [-1.0 if v - dv < 0 else 1.0,
                            -1.0 if v + dv < 0 else 1.0] + list(extra)
        for crossed in ((1, 0), (-1, 1), (0, -1), (0, 0)):
            crossed = crossed + (0,) * (ng - 2)
            z0 = (-1.0, 1.0) + extra
            z = call_select_modes(blk, p, [], list(z0), *u, crossed=crossed, **kw)
            assert list(z) == [float(c) if c else m for c, m in zip(crossed, z0)]
        for z, f in (((1.0, 1.0), -(Fc + Fv * v)), ((1.0, -1.0), -(Fc + Fv * v)),
                     ((-1.0, -1.0), -(-Fc + Fv * v)),
                     ((-1.0, 1.0), -0.7 if applied else -Fs * v / dv)):
            Q, F = call_outputs(blk, p, *u, z=z + extra, **kw)
            assert F[0] == pytest.approx(f, rel=1e-14, abs=1e-300), (qd, z)
            assert Q[0] == pytest.approx(nu * S * f, rel=1e-14, abs=1e-300)


KARNOPP_PUSH = """
    blocksim: 1
    blocks:
      push: {{type: constant, value: {push}}}
      T:    {{type: sum, signs: "++"}}
      body: {{type: inertia, I: 0.01}}
      fr:   {{type: karnopp_friction, Fc: 1, Fs: 2, Fv: 0.5, dv: 1e-3, nu: 1, S: 1}}
    links: [push.y -> T.u1, fr.Q -> T.u2, T.y -> body.T, body.qd -> fr.qd]
    solver: {{rtol: 1e-9, atol: 1e-12, final_time: 1}}
    record: {{signals: {{qd: body.qd, F: fr.F}}}}
    """


def test_karnopp_sticks_below_the_stiction_force_and_slips_above(tmp_path):
    r = run_text(tmp_path, KARNOPP_PUSH.format(push=1.5), "stick.yaml")
    assert np.all(np.abs(r["qd"]) < 1e-3)                  # held inside the band
    assert r["F"][-1] == pytest.approx(-1.5, rel=1e-6)      # the band balances the push
    r = run_text(tmp_path, KARNOPP_PUSH.format(push=2.5), "slip.yaml")
    assert r.stats.zero_crossings == 1                      # leaves the band once
    # then slides: I dv/dt = 2.5 - 1 - 0.5 v
    assert r["qd"][-1] > 1.0
    assert r["F"][-1] == pytest.approx(-(1 + 0.5 * r["qd"][-1]), rel=1e-9)


FR_CTX = {"Fc": 1.5, "Fv": 0.25, "k": 3.0, "w": [2.0, -1.0]}
NU, S_ARM = 0.3, 0.07


@pytest.mark.parametrize("compiled", [False, True])
def test_friction_expr_on_its_own(compiled):
    """The generated functions, by hand: context values (a number, a list), v = ν S q̇ and
    qd, a vector input; with zero crossings the surfaces and the branches from the modes."""
    kw = dict(compiled=compiled)
    blk, p = instantiate(FrictionExpr, {"qd": 2, "Q": 2, "F": 2}, context=FR_CTX,
                         F="-(Fc*v + Fv*v*abs(v)) + w*qd", nu=NU, S=S_ARM)
    assert blk.n_zero_crossings == 0
    qd = np.array([4.0, -10.0])
    v = NU * S_ARM * qd
    Q, F = call_outputs(blk, p, qd, **kw)
    f = -(1.5 * v + 0.25 * v * np.abs(v)) + np.array([2.0, -1.0]) * qd
    np.testing.assert_allclose(F, f, rtol=1e-15)
    np.testing.assert_allclose(Q, NU * S_ARM * f, rtol=1e-15)
    # zero crossings: surfaces v (abs), |v| - 1 (<), v (abs); branches from the modes
    blk, p = instantiate(FrictionExpr, {"qd": 1, "Q": 1, "F": 1}, context=FR_CTX,
                         F="-(Fc*v + Fv*v) if abs(v) < 1 else -Fc*v*abs(v)",
                         zero_crossing=True, nu=NU, S=S_ARM)
    n = blk.n_zero_crossings
    assert n == 3 and list(blk.initial_discrete_state(p)) == [1.0] * 3
    for qd in (20.0, -60.0):                               # v = 0.42, then -1.26
        v = NU * S_ARM * qd
        zf = call_select_modes(blk, p, [], np.ones(n), [qd], **kw)
        assert list(zf) == [np.sign(v), np.sign(abs(v) - 1), np.sign(v)]
        g = call_zero_crossings(blk, p, [], zf, [qd], **kw)
        np.testing.assert_allclose(g, [v, abs(v) - 1, v], rtol=1e-15)
        _, F = call_outputs(blk, p, [qd], z=zf, **kw)
        f = -(1.5 * v + 0.25 * v) if abs(v) < 1 else -1.5 * v * abs(v)
        assert F[0] == pytest.approx(f, rel=1e-15)
    # frozen modes win over the signals: |v| < 1 read as false, abs(v) as -v
    _, F = call_outputs(blk, p, [20.0], z=[1.0, 1.0, -1.0], **kw)
    assert F[0] == pytest.approx(-1.5 * 0.42 * -0.42, rel=1e-14)
    z = call_select_modes(blk, p, [], [1.0, -1.0, 1.0], [20.0], crossed=[0, 1, -1], **kw)
    assert list(z) == [1.0, 1.0, -1.0]


@pytest.mark.parametrize("compiled", [False, True])
def test_friction_expr_with_helper_functions(compiled):
    """sign, sat and a division by a context name go through the translator's helpers."""
    kw = dict(compiled=compiled)
    blk, p = instantiate(FrictionExpr, {"qd": 3, "Q": 3, "F": 3}, context=FR_CTX,
                         F="-k*v*abs(qd)/Fc if v > 0 else -sat(qd*100)", nu=NU, S=S_ARM)
    Q, F = call_outputs(blk, p, [2.0, -0.004, -1.0], **kw)
    np.testing.assert_allclose(F, [-3.0 * NU * S_ARM * 2.0 * 2.0 / 1.5, 0.4, 1.0], rtol=1e-15)
    np.testing.assert_allclose(Q, NU * S_ARM * F, rtol=1e-15)
    blk, p = instantiate(FrictionExpr, {"qd": 1, "Q": 1, "F": 1}, context=FR_CTX,
                         F="-(Fc*sign(v) + Fv*v)", zero_crossing=True, nu=NU, S=S_ARM)
    zf = call_select_modes(blk, p, [], [1.0], [-3.0], **kw)
    assert list(zf) == [-1.0]
    _, F = call_outputs(blk, p, [-3.0], z=zf, **kw)
    assert F[0] == pytest.approx(1.5 - 0.25 * NU * S_ARM * -3.0, rel=1e-15)
    _, F = call_outputs(blk, p, [-3.0], z=[1.0], **kw)    # the frozen mode: sign = +1
    assert F[0] == pytest.approx(-1.5 - 0.25 * NU * S_ARM * -3.0, rel=1e-15)


def test_friction_expr_that_cannot_be_computed_is_reported():
    """A value of the wrong size is refused when the sizes are known (check_sizes)."""
    blk, p = instantiate(FrictionExpr, {"qd": 2, "Q": 2, "F": 2}, context={"w": [1.0, 2.0, 3.0]},
                         F="-w*v")
    assert "cannot be computed for qd of size 2" in blk.check_sizes()
    with pytest.raises(ParameterError):
        blk.functions()
    blk, p = instantiate(FrictionExpr, {"qd": 3, "Q": 3, "F": 3}, context={"w": [1.0, 2.0, 3.0]},
                         F="-w*v")
    assert blk.check_sizes() is None


def test_friction_expr_reports_a_bad_expression(tmp_path):
    with pytest.raises(blocksim.DiagramError) as exc:
        blocksim.compile(_write(tmp_path, """
            blocksim: 1
            blocks:
              w: {type: constant, value: 1}
              f: {type: friction_expr, F: "-(Fk*sign(v))"}
            links: [w.y -> f.qd]
            """))
    (p,) = exc.value.problems
    assert p.where.line == 4 and p.where.block == "f"
    assert "unknown name 'Fk'" in p.message

"""The friction library: every law has the friction interface, the same law written three ways
(one expression, a YAML subsystem, a user's Python class) gives the same trajectory, and the
dynamic laws agree with independent computations (LuGre's steady state is its Stribeck curve;
Dahl's force at constant velocity has a closed form)."""
from __future__ import annotations

import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.blocks.friction import KarnoppFriction, LuGreFriction, stribeck_curve
from blocksim.engine.testing import call_derivatives, call_outputs, instantiate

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


def test_same_law_three_ways_same_trajectory(tmp_path):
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
    import numpy as np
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

        def outputs(self, t, x, z, u, p):
            v = p.nu * p.S * u[0]
            f = -(p.Fc * np.tanh(v / p.vc) + p.Fv * v)
            return (p.nu * p.S * f, f)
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


def test_lugre_block_on_its_own():
    """Against a hand-made state (no simulator): z at its steady value gives dz/dt = 0."""
    blk, p = instantiate(LuGreFriction, {"qd": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0)
    v = 0.002
    g = 1 + 0.5 * math.exp(-(v / 1e-3) ** 2)
    zss = g / 1e5
    (dz,) = call_derivatives(blk, p, [zss], [v])
    assert abs(dz) < 1e-15
    Q, F = call_outputs(blk, p, [v], x=[zss])
    assert F[0] == pytest.approx(-(g + 0.4 * v), rel=1e-12)
    assert Q[0] == F[0]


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


# ---- Karnopp --------------------------------------------------------------------------------
def test_karnopp_zones_on_a_hand_made_state():
    blk, p = instantiate(KarnoppFriction, {"qd": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0, Fc=1.0,
                         Fs=2.0, Fv=0.5, dv=0.01)
    z = blk.select_modes(0, [], np.ones(2), (np.array([0.005]),), p, None)
    assert list(z) == [-1.0, 1.0]                          # inside the band: sticking
    _, F = call_outputs(blk, p, [0.005], z=z)
    assert F[0] == pytest.approx(-2.0 * 0.005 / 0.01)
    z = blk.select_modes(0, [], z, (np.array([0.3]),), p, None)
    _, F = call_outputs(blk, p, [0.3], z=z)
    assert F[0] == pytest.approx(-(1.0 + 0.5 * 0.3))
    z = blk.select_modes(0, [], z, (np.array([-0.3]),), p, None)
    _, F = call_outputs(blk, p, [-0.3], z=z)
    assert F[0] == pytest.approx(1.0 + 0.5 * 0.3)
    blk, p = instantiate(KarnoppFriction, {"qd": 1, "Fa": 1, "Q": 1, "F": 1}, nu=1.0, S=1.0,
                         Fs=2.0, dv=0.01, applied_force=True)
    _, F = call_outputs(blk, p, [0.0], [1.2], z=[-1.0, 1.0])
    assert F[0] == -1.2                                     # balances the applied force
    _, F = call_outputs(blk, p, [0.0], [5.0], z=[-1.0, 1.0])
    assert F[0] == -2.0                                     # up to the stiction force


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

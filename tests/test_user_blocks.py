"""A user's block, written as docs/compose-a-block.md says, with the mistakes a newcomer makes:
each one is an error naming the block (and its file and line), on both engines, before the run
when it can be found there, during it otherwise; numba's refusals name the block under
``--engine compiled`` (exit 2) and ``auto`` says it runs interpreted; a plain module-level
helper runs compiled as it runs in Python."""
from __future__ import annotations

import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.errors import DiagramError

#: an elasto-plastic bristle (engine/block/api.py's contract), its mistakes chosen at run
#: time by the float parameter ``mistake`` (data of the run: one compiled structure for all),
#: each made once the run is past ``after`` (at the start the compile step would find it)
BRISTLE = '''
import math

import numpy as np

from blocksim.engine.block import Block, Param


def sat(v, lim):
    """A plain module-level helper that both compute functions call."""
    return max(-lim, min(lim, v))


class Bristle(Block):
    type_name = "bristle_test"
    parameters = (Param("k", "float", 100.0), Param("Fc", "float", 1.0),
                  Param("mistake", "float", 0.0), Param("after", "float", 0.05))

    def setup(self, p):
        self.add_input("v", size=1)
        self.add_output("F", size=1)

    def initial_continuous_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.F[0] = -sat(p.k * x[0], p.Fc)
        if t > p.after:
            if p.mistake == 1.0:
                y.F[1] = 1.0                          # MISTAKE 1: past the port
            elif p.mistake == 2.0:
                y.F[:] = np.zeros(2)                  # MISTAKE 2: a wrong shape
            elif p.mistake == 3.0:
                raise ValueError("the bristle broke")  # MISTAKE 3: an exception

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = u.v[0] * (1.0 - sat(p.k * x[0], p.Fc) / p.Fc * math.copysign(1.0, u.v[0]))
        if t > p.after and p.mistake == 4.0:
            dx[1] = 0.0                               # MISTAKE 4: past the state
'''

DIAGRAM = '''
blocksim: 1
plugins: [bristle.py]
blocks:
  v: {type: sine, amplitude: 0.05, frequency: 6.0}
  fr: {type: bristle_test, k: 1000, mistake: MISTAKE}
  i: {type: integrator}
links: [v.y -> fr.v, fr.F -> i.u]
solver: {method: RK4, step: 1e-3, final_time: FINAL}
record: {signals: {F: fr.F, I: i.y}}
'''


def _diagram(tmp_path: Path, mistake=0, plugin=BRISTLE, final=0.2) -> str:
    if not (tmp_path / "bristle.py").exists() or \
            (tmp_path / "bristle.py").read_text() != plugin:
        (tmp_path / "bristle.py").write_text(plugin)
    d = tmp_path / f"d{mistake}_{final}.yaml"
    d.write_text(DIAGRAM.replace("MISTAKE", str(mistake)).replace("FINAL", str(final)))
    return str(d)


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """One folder for the runs of one plugin file: one structure, compiled once (its
    mistakes are data of the run)."""
    return tmp_path_factory.mktemp("bristle")


def _line(plugin: str, marker: str) -> int:
    return next(i for i, ln in enumerate(plugin.splitlines(), 1) if marker in ln)


def _run(path, engine, **kw):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = blocksim.run(path, engine=engine, check=False, **kw)
    return r, [str(x.message) for x in w]


@pytest.mark.slow
@pytest.mark.parametrize("mistake, what", [(1, "IndexError"), (2, "ValueError"),
                                           (3, "ValueError: the bristle broke"),
                                           (4, "IndexError")])
@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
def test_a_mistake_during_the_run_stops_it_naming_the_block_file_and_line(shared, engine,
                                                                          mistake, what):
    r, notes = _run(_diagram(shared, mistake), engine)
    assert r.status == "failed" and r.error.block == "fr", r.error
    msg = str(r.error)
    assert what in msg and f"bristle.py:{_line(BRISTLE, f'MISTAKE {mistake}')}" in msg, msg
    assert 0.05 < r.error.time <= 0.052
    assert r.t.size >= 50 and r.t[-1] <= 0.052          # (what it computed is kept)
    if engine == "compiled":      # (the compiled run stopped, and the Python run named it)
        assert r.solver["engine"] == "interpreted"
        assert len(notes) == 1 and "the compiled run stopped" in notes[0], notes


@pytest.mark.slow
def test_a_module_level_helper_runs_compiled_as_it_runs_in_python(shared):
    path = _diagram(shared, final=1.0)
    rc, notes = _run(path, "compiled")
    ri, _ = _run(path, "interpreted")
    assert rc.solver["engine"] == "compiled" and not notes, notes
    assert rc.ok and ri.ok
    assert np.max(np.abs(rc["F"])) == pytest.approx(1.0)    # (the helper saturates it)
    np.testing.assert_allclose(rc["F"], ri["F"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rc["I"], ri["I"], rtol=0, atol=1e-12)


def _fix(old: str, new: str) -> str:
    assert old in BRISTLE
    return BRISTLE.replace(old, new)


#: two surfaces, the first only written: what a block with zero crossings declares
_SURFACES = """    @property
    def n_zero_crossings(self):
        return 2

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = u.v[0]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        pass

    def setup(self, p):"""


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
@pytest.mark.parametrize("plugin, marker, words", [
    (_fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n",
          "        return -sat(p.k * x[0], p.Fc)  # RETURNS\n"),
     "RETURNS", ("outputs() returns a value", "write into the output ports")),
    (_fix("        return np.zeros(1)\n", "        return np.zeros(2)\n"),
     "dx[0] = u.v[0]", ("derivatives()", "leaves dx[1] unwritten",
                        "initial_continuous_state declares 2")),
    (_fix("        return np.zeros(1)\n", "        return np.zeros(0)\n"),
     "y.F[0] = -sat", ("outputs() reads or writes past", "x: 0 (initial_continuous_state)")),
    (_fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n", "        y.F[0] = -sat(p.K * x[0], p.Fc)\n"),
     "y.F[0] = -sat", ("AttributeError", "p k, Fc, mistake, after")),
    (_fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n",
          "        y.F = -sat(p.k * x[0], p.Fc)  # ASSIGNS\n"),
     "ASSIGNS", ("outputs() assigns a port", "y.<port>[i] = ...")),
    (_fix("        dx[0] = u.v[0] * (1.0", "        dx[0] = u.v * (1.0"),
     "dx[0] = u.v * (", ("derivatives() uses an array as a number", "u.<port>[0]")),
    (_fix("    def setup(self, p):", _SURFACES.replace("    @property\n", "")),
     "n_zero_crossings", ("n_zero_crossings is a method: make it a @property",)),
    (_fix("    def setup(self, p):", _SURFACES.replace("return 2", "return 0")),
     "n_zero_crossings", ("declares no surface: n_zero_crossings is 0",)),
], ids=["returns-a-value", "state-too-large", "state-undeclared", "no-such-parameter",
        "assigns-a-port", "array-as-a-number", "surfaces-a-method", "surfaces-undeclared"])
def test_a_mistake_in_what_a_block_declares_is_refused_before_the_run(tmp_path, engine, plugin,
                                                                      marker, words):
    path = _diagram(tmp_path, plugin=plugin)
    with pytest.raises(DiagramError) as exc:
        blocksim.run(path, engine=engine)
    (p,) = exc.value.problems
    assert p.where.block == "fr" and p.where.line == _line(DIAGRAM, "  fr:"), p
    for w in words:
        assert w in p.message, p.message
    if marker in ("ASSIGNS", "dx[0] = u.v * (", "RETURNS", "y.F[0] = -sat"):
        assert f"bristle.py:{_line(plugin, marker)}" in p.message, p.message


def test_surfaces_declared_and_written_must_agree(tmp_path):
    plugin = _fix("    def setup(self, p):", _SURFACES)
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(_diagram(tmp_path, plugin=plugin))
    msg = str(exc.value)
    assert "block 'fr'" in msg and "zero_crossings()" in msg and "leaves g[1] unwritten" in msg
    assert "n_zero_crossings declares 2" in msg


#: code numba's nopython mode does not take (a % format): the interpreted engine runs it
UNCOMPILABLE = _fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n",
                    "        y.F[0] = -sat(p.k * x[0], p.Fc) + 0.0 * len('%.3f' % t)  # FMT\n")
#: an f-string with a format spec: refused by numba's bytecode analysis, before typing (its
#: error is not one of numba's NumbaErrors)
FSTRING = _fix("        dx[0] = u.v[0] * (1.0",
               "        if t > 1e9:\n            print(f'{t:.3f}')  # FMT\n"
               "        dx[0] = u.v[0] * (1.0")


@pytest.mark.parametrize("plugin, what, reason, code", [
    (UNCOMPILABLE, "outputs()", "mod(", "'%.3f' % t"),
    pytest.param(FSTRING, "derivatives()", "format spec in f-strings not supported yet",
                 "print(f'{t:.3f}')", marks=pytest.mark.slow),   # (its glue compiled first)
], ids=["percent-format", "f-string-format-spec"])
def test_code_numba_refuses_stops_a_compiled_run_naming_the_block(tmp_path, capsys, plugin,
                                                                  what, reason, code):
    path = _diagram(tmp_path, plugin=plugin)
    with pytest.raises(DiagramError) as exc:
        blocksim.run(path, engine="compiled")
    (p,) = exc.value.problems
    assert p.where.block == "fr" and p.where.line == _line(DIAGRAM, "  fr:")
    line = _line(plugin, "# FMT")
    assert f"numba cannot compile {what}" in p.message and f"bristle.py:{line}" in p.message
    assert reason in p.message and code in p.message    # (numba's reason, the code)
    assert "Raised from" not in p.message
    assert "--engine interpreted" in p.message
    code = cli.main(["run", path, "--engine", "compiled", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(f"error: {path}:{_line(DIAGRAM, '  fr:')}: block 'fr': "
                                         "numba cannot compile")
    assert err.count("\n") == 1 and "Traceback" not in err


def test_code_numba_refuses_runs_interpreted_on_auto_saying_so(tmp_path, monkeypatch, capsys):
    from blocksim.engine import simulate
    monkeypatch.setattr(simulate, "auto_watch", lambda *a, **k: None)  # (auto: compiled)
    path = _diagram(tmp_path, plugin=UNCOMPILABLE)
    code = cli.main(["run", path, "--out", str(tmp_path / "o")])
    out, err = capsys.readouterr()
    assert code == 0 and "(interpreted)" in out
    assert err.startswith("notice: ") and "block 'fr': numba cannot compile outputs()" in err
    assert "running interpreted" in err and err.count("\n") == 1


# ---- the worked examples of docs/compose-a-block.md --------------------------------------
EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "plugins"


def _example_diagram(tmp_path, plugin: str, block: str, qd: str, final: float,
                     record: str, step: float = 1e-4) -> str:
    import shutil
    shutil.copy(EXAMPLES / plugin, tmp_path / plugin)
    d = tmp_path / "ex.yaml"
    d.write_text(textwrap.dedent(f"""
        blocksim: 1
        blocks:
          qd: {qd}
          fr: {block}
        links: [qd.y -> fr.qd]
        solver: {{method: RK4, step: {step}, final_time: {final}}}
        record: {{every: {step}, signals: {record}}}
        """))
    return str(d)


def _bristle_closed_form(t, v, p):
    """The elasto-plastic bristle's deflection z(t) and rate dz/dt from z(0) = 0 at a
    constant speed v > 0 (docs/compose-a-block.md, section 5): z = v t while elastic (up to
    z_ba); then dz/dt = v (1 - (z - z_ba) z / ((z_max - z_ba) z_max)) = -(v/D)(z - r1)(z - r2)
    with r1 = z_max, r2 = z_ba - z_max, D = (z_max - z_ba) z_max: (z - r1)/(z - r2) =
    K exp(-lambda (t - t1)), K = (z_ba - r1)/(z_ba - r2), lambda = v (r1 - r2) / D."""
    fss = p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-(v / p["vs"]) ** 2)
    zmax, zba = fss / p["sigma0"], p["z_ba"]
    t1 = zba / v
    r1, r2, D = zmax, zba - zmax, (zmax - zba) * zmax
    K = (zba - r1) / (zba - r2)
    e = np.exp(-v * (r1 - r2) / D * np.maximum(t - t1, 0.0))
    z = np.where(t <= t1, v * t, (r1 - r2 * K * e) / (1 - K * e))
    rate = np.where(t <= t1, v, -(v / D) * (z - r1) * (z - r2))
    return z, rate


BRISTLE_P = dict(sigma0=1e5, sigma1=300.0, sigma2=50.0, Fc=10.0, Fs=15.0, vs=0.01, z_ba=5e-5)


def test_the_elasto_plastic_bristle_follows_its_closed_form(tmp_path):
    """At a constant speed its deflection rises at the speed's rate while elastic, then
    tends to the steady deflection z_max = f_ss(v) / sigma0 along the closed form, and its
    force is -(sigma0 z + sigma1 dz/dt + sigma2 v)."""
    v = 0.002
    params = ", ".join(f"{k}: {val!r}" for k, val in BRISTLE_P.items())
    d = _example_diagram(tmp_path, "bristle_friction.py",
                         f"{{type: bristle_friction.py:ElastoPlastic, {params}, nu: 1, S: 1}}",
                         f"{{type: constant, value: {v}}}", 0.3, "{z: fr.z, F: fr.F}")
    r = blocksim.run(d, engine="interpreted")
    z, rate = _bristle_closed_form(r.t, v, BRISTLE_P)
    zmax = (10.0 + 5.0 * np.exp(-0.2 ** 2)) / 1e5            # (f_ss(0.002) / sigma0)
    assert r["z"][-1] == pytest.approx(zmax, rel=2e-4)        # (9 time constants on)
    assert r.t[np.argmax(r["z"] > BRISTLE_P["z_ba"])] == pytest.approx(0.025, abs=2e-4)
    np.testing.assert_allclose(r["z"], z, rtol=0, atol=1e-9 * zmax)
    F = -(BRISTLE_P["sigma0"] * z + BRISTLE_P["sigma1"] * rate + BRISTLE_P["sigma2"] * v)
    np.testing.assert_allclose(r["F"], F, rtol=0, atol=1e-9 * abs(F[-1]))


def test_the_elasto_plastic_bristle_unloads_elastically(tmp_path):
    """After the speed reverses, alpha is 0 (z and v of opposite signs): z falls at the
    speed's rate, through 0 and on to -z_ba, with no sliding (no drift)."""
    v, t_rev = 0.002, 0.3
    params = ", ".join(f"{k}: {val!r}" for k, val in BRISTLE_P.items())
    d = _example_diagram(tmp_path, "bristle_friction.py",
                         f"{{type: bristle_friction.py:ElastoPlastic, {params}, nu: 1, S: 1}}",
                         f"{{type: step, time: {t_rev}, before: {v}, after: {-v}}}", 0.45,
                         "{z: fr.z}")
    r = blocksim.run(d, engine="interpreted")
    z_rev = _bristle_closed_form(np.array([t_rev]), v, BRISTLE_P)[0][0]
    later = r.t > t_rev + 1e-9
    expect = z_rev - v * (r.t[later] - t_rev)             # (elastic down to -z_ba)
    elastic = expect >= -BRISTLE_P["z_ba"]
    np.testing.assert_allclose(r["z"][later][elastic], expect[elastic], rtol=0,
                               atol=1e-9 * z_rev)
    assert r["z"][-1] < -BRISTLE_P["z_ba"]                 # (then it slides the other way)


def test_the_tissue_cutting_law_latches_its_mode_at_the_crossing(tmp_path):
    """At a constant speed the tissue deflects as v t until k d = F_cut, at t_cut = F_cut /
    (k v), located by the engine; then the cut mode stays set, after the speed reverses too,
    and the force is the cutting force."""
    v, k, F_cut, c, c_cut, v_cut = 0.004, 2e4, 20.0, 50.0, 200.0, 1e-3
    t_cut = F_cut / (k * v)                                 # 0.25 s
    d = _example_diagram(tmp_path, "tissue_cutting.py",
                         f"{{type: tissue_cutting.py:TissueCutting, k: {k}, F_cut: {F_cut}, "
                         f"c: {c}, c_cut: {c_cut}, v_cut: {v_cut}, nu: 1, S: 1}}",
                         f"{{type: step, time: 0.4, before: {v}, after: {-v}}}", 0.6,
                         "{F: fr.F, cut: fr.cut}", step=1e-3)
    r = blocksim.run(d, engine="interpreted")
    assert r.stats.zero_crossings == 1
    before, after = r.t < t_cut - 1e-9, r.t > t_cut + 1e-9
    np.testing.assert_array_equal(r["cut"][before], 0.0)
    np.testing.assert_array_equal(r["cut"][after], 1.0)      # (also past the reversal)
    np.testing.assert_allclose(r["F"][before], -(k * v * r.t[before] + c * v), rtol=1e-12,
                               atol=1e-9)
    vv = np.where(r.t[after] < 0.4, v, -v)
    np.testing.assert_allclose(r["F"][after], -(F_cut * np.tanh(vv / v_cut) + c_cut * vv),
                               rtol=1e-12, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("plugin, block, engines", [
    ("bristle_friction.py", "{type: bristle_friction.py:ElastoPlastic, nu: nu, S: S}",
     ("interpreted",)),      # (compiled: the tutorial's check, on a smaller structure)
    ("tissue_cutting.py", "{type: tissue_cutting.py:TissueCutting, nu: nu, S: S}",
     ("compiled", "interpreted"))])
def test_each_worked_example_swaps_into_the_papers_diagram(tmp_path, plugin, block, engines):
    """The tutorial's last step: the example as the paper's tissue runs, compiled and as
    Python the same run."""
    import shutil
    shutil.copy(EXAMPLES / plugin, tmp_path / plugin)
    paper = (Path(__file__).resolve().parents[1] / "diagrams" / "mrac_master_slave.yaml")
    text = paper.read_text().replace(
        "  tissue:   {type: tissue_friction, Aw: Aw, Bw: Bw, Cw: Cw, Dw: Dw, nu: nu, S: S}",
        f"  tissue:   {block}")
    assert block in text
    d = tmp_path / "mrac.yaml"
    d.write_text(text)
    kw = dict(set={"dt": 1e-3, "final_time": 1.0})
    runs = {e: _run(str(d), e, **kw) for e in engines}
    for e, (r, notes) in runs.items():
        assert r.ok and r.solver["engine"] == e, notes
        assert np.max(np.abs(r["Q_ext"])) > 1e-3            # (the tissue pushed back)
    if len(runs) == 2:
        rc, ri = runs["compiled"][0], runs["interpreted"][0]
        for k in ri.signals:
            np.testing.assert_allclose(rc[k], ri[k], rtol=1e-9, atol=1e-9, err_msg=k)


@pytest.mark.slow
def test_engine_testing_calls_a_block_with_helpers_compiled_as_in_a_diagram():
    """engine.testing's compiled=True compiles a plugin's plain helpers as the engine does:
    the worked example's outputs and derivatives, both ways, at a point past z_ba."""
    import importlib.util
    from blocksim.engine.testing import call_derivatives, call_outputs, instantiate
    spec = importlib.util.spec_from_file_location("bristle_example",
                                                  EXAMPLES / "bristle_friction.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    b, p = instantiate(mod.ElastoPlastic, {"qd": 1}, nu=1.0, S=1.0, **BRISTLE_P)
    x, v = [1e-4], 0.002
    zmax = (10.0 + 5.0 * np.exp(-0.2 ** 2)) / 1e5
    rate = v * (1 - (1e-4 - 5e-5) / (zmax - 5e-5) * 1e-4 / zmax)   # (alpha linear)
    for compiled in (False, True):
        Q, F, z = call_outputs(b, p, [v], x=x, compiled=compiled)
        assert z[0] == 1e-4
        assert F[0] == pytest.approx(-(1e5 * 1e-4 + 300.0 * rate + 50.0 * v), rel=1e-12)
        dx = call_derivatives(b, p, x, [v], compiled=compiled)
        assert dx[0] == pytest.approx(rate, rel=1e-12)


@pytest.mark.slow
def test_without_bounds_checks_a_write_past_a_port_goes_unnoticed(shared, monkeypatch):
    """What the checks catch (BLOCKSIM_BOUNDSCHECK=0 turns them off, to measure what they
    cost: benchmarks/startup.py): the same mistake then runs to its end compiled, on the
    full glue and on the table glue, writing into the signal beside the port; the checked
    machine code, compiled first, is not what it loads (numba's disk cache does not tell the
    two apart: engine/native/jit.py caches a function in its own mode only)."""
    from blocksim.engine.native import aot
    from blocksim.engine.simulate import simulate_compiled
    checked, _ = _run(_diagram(shared, 1), "compiled")
    assert checked.status == "failed"
    monkeypatch.setenv("BLOCKSIM_BOUNDSCHECK", "0")
    model = blocksim.compile(_diagram(shared, 1))
    full = simulate_compiled(model)
    assert full.ok and full.solver["engine"] == "compiled" and "tier" not in full.solver
    from blocksim.engine import simulate as simulate_mod
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    monkeypatch.setattr(aot, "load", lambda *a, **k: None)    # (no library: the table glue,
    monkeypatch.setattr(simulate_mod, "is_cached", lambda plan: False)   # a first run)
    table = simulate_compiled(model, first_tier=True)
    assert table.ok and table.solver["tier"] == "first (a table of calls)"

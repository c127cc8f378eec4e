"""The first tier (engine/simulate.py, ``simulate_compiled(first_tier=True)``, which
``blocksim run`` asks for): a structure whose glue is not compiled yet, and whose library can
be built in the background, runs on the table glue (engine/native/table.py: the loop's
functions compiled once, reading the calls to make from a table, each call an adapter
compiled once per kind of call); the full glue's text is left for the background build.
Through the table or inlined, the glue makes the same calls in the same order on the same
values, so the runs are compared exactly."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import textwrap

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.native import aot, codegen, table
from blocksim.engine.native.codegen import Unsupported
from blocksim.engine import simulate as simulation
from blocksim.engine.simulate import simulate, simulate_compiled

PAPER = str(Path(__file__).resolve().parents[1] / "diagrams" / "mrac_master_slave.yaml")

pytestmark = pytest.mark.slow   # (new structures compiled)


def _adapters(cache: Path) -> Path:
    """``cache`` (a new blocksim cache) holding the adapters that `blocksim cache --warm`
    compiled into this installation's cache, when it has: each test then compiles only the
    kinds of call the shipped diagrams do not make (a numba cache copied with its file
    stamps is the same cache)."""
    own = codegen.cache_dir() / "kernels"
    (cache / "kernels" / "__pycache__").mkdir(parents=True, exist_ok=True)
    for p in [*own.glob("bska_*.py"), *(own / "__pycache__").glob("bska_*")]:
        shutil.copy2(p, cache / p.relative_to(own.parent))
    return cache


def _edited(tmp_path: Path, n: int) -> str:
    """The paper's diagram with ``n`` more gains on q^S, recorded as ``extra<k>``: a
    structure no other test compiles (the process keeps what it compiled: a structure
    compiled before would be "cached" here)."""
    text = Path(PAPER).read_text()
    blocks = "".join(f"  extra{k}: {{type: gain, gain: {k + 3}}}\n" for k in range(n))
    links = "".join(f"  - motor.q -> extra{k}.u\n" for k in range(n))
    rec = "".join(f"    extra{k}: extra{k}.y\n" for k in range(n))
    text = text.replace("\nblocks:\n", "\nblocks:\n" + blocks, 1)
    text = text.replace("\nlinks:\n", "\nlinks:\n" + links, 1)
    text = text.replace("    qS: motor.q\n", "    qS: motor.q\n" + rec, 1)
    path = tmp_path / f"edited{n}.yaml"
    path.write_text(text)
    return str(path)


def test_a_new_structure_runs_first_on_the_table_glue(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(_adapters(tmp_path)))
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    m = blocksim.compile(_edited(tmp_path, 2), set={"final_time": "0.3", "dt": "1e-3"})
    full = codegen.generate(m)
    assert not codegen.is_cached(full)
    first = simulate_compiled(m, first_tier=True)
    assert first.status == "ok" and first.solver["machine_code"] == "numba"
    assert first.solver["tier"] == "first (a table of calls)"
    assert first.solver["structure"] == full.key       # (what the background build builds)
    assert first.solver["tier_structure"] != full.key
    kernels = tmp_path / "kernels"
    assert (kernels / f"bsk_{full.key}.py").read_text() == full.source
    assert not (kernels / f"bsk_{first.solver['tier_structure']}.py").exists()  # no text glue
    kinds = table.generate(m).kinds
    assert len(kinds) > 10 and all((kernels / f"bska_{k}.py").exists()
                                   or (kernels / f"bska_{k}r.py").exists() for k in kinds)
    # the full glue (compiled now): the same run to the bit
    again = simulate_compiled(m)
    assert "tier" not in again.solver and again.solver["structure"] == full.key
    assert first.stats.rhs_evaluations == again.stats.rhs_evaluations
    np.testing.assert_array_equal(first.t, again.t)
    for k in first.signals:
        np.testing.assert_array_equal(first[k], again[k], err_msg=k)
    # once the full glue is compiled, the first tier is not used again
    assert "tier" not in simulate_compiled(m, first_tier=True).solver


def test_no_first_tier_when_no_library_can_follow(tmp_path, monkeypatch):
    """Without a background build (no C compiler, no loop object, or turned off) the run
    compiles the full glue at once: a first-tier glue would stay its code for good."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(aot, "background_builds", lambda: False)
    m = blocksim.compile(_edited(tmp_path, 4), set={"final_time": "0.1", "dt": "1e-3"})
    assert not codegen.is_cached(codegen.generate(m))
    r = simulate_compiled(m, first_tier=True)
    assert "tier" not in r.solver and r.solver["structure"] == codegen.generate(m).key


def test_blocksim_run_takes_the_first_tier_and_builds_the_full_library(tmp_path, monkeypatch,
                                                                        capsys):
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    started = []
    monkeypatch.setattr(aot, "build_in_background",
                        lambda key, spec=None: started.append((key, spec)) or True)
    out = tmp_path / "out"
    diagram = _edited(tmp_path, 1)
    sets = {"final_time": "0.2"}
    m = blocksim.compile(diagram, set=sets)
    assert not codegen.is_cached(codegen.generate(m))
    code = cli.main(["run", diagram, "--engine", "compiled", "--out", str(out)]
                    + [a for k, v in sets.items() for a in ("--set", f"{k}={v}")])
    assert code == 0, capsys.readouterr().err
    info = json.loads((out / "run.json").read_text())
    solver = info["solver"]
    assert solver["tier"].startswith("first") and solver["machine_code"] == "numba"
    plan = codegen.generate(m)
    assert started == [(solver["structure"], solver["loop_specialisation"])] == \
        [(plan.key, aot.specialisation(plan.C[0]))]
    got = np.load(out / "signals.npz")
    np.testing.assert_array_equal(got["extra0"], 3 * got["qS"])


DISCRETE = """
blocksim: 1
blocks:
  clk:   {type: clock, period: 0.05}
  clk2:  {type: clock, period: 0.13, offset: 0.01}
  src:   {type: sine, amplitude: 1, frequency: 2}
  ud:    {type: unit_delay, initial: 0.5}
  sq:    {type: square_wave, amplitude: 2}
  dss:   {type: discrete_state_space, A: [[0.9, 0.1], [0, 0.8]], B: [[1], [0.5]],
          C: [[1, 0]], D: [[0.25]], x0: [0.1, 0]}
  integ: {type: integrator, reset: true, limits: true, upper: 0.4, lower: -0.3}
  sum:   {type: sum, signs: "+-"}
  hold:  {type: samphold}
  dl:    {type: time_delay, delay: 0.07}
links:
  - src.y -> ud.u
  - ud.y -> dss.u
  - dss.y -> sum.u1
  - sq.y -> sum.u2
  - sum.y -> integ.u
  - sq.y -> integ.x0
  - integ.y -> hold.u
  - hold.y -> dl.u
events:
  - clk -> [ud, dss, hold]
  - clk2 -> [sq, integ.reset]
solver: {method: RK4, step: 1e-3, final_time: 2}
record: {signals: {x: integ.y, d: dl.y, s: sum.y, u: ud.y}}
"""


def _diagram(tmp_path, monkeypatch, name):
    """A diagram of each kind of call the table takes: clocks' masks and updates (one that
    allocates), matrix parameters, a reset, limits (zero crossings and modes), a delay line
    (histories), the samples' own calls; an expression block's generated code; a plugin's
    bounds-checked code."""
    if name == "discrete":
        return blocksim.compile(blocksim.loads(DISCRETE))
    if name == "text":          # (another structure: one block more)
        return blocksim.compile(blocksim.loads(DISCRETE.replace(
            "  - hold.y -> dl.u\n", "  - hold.y -> dl.u\n  - dl.y -> k.u\n").replace(
            "blocks:\n", "blocks:\n  k:     {type: gain, gain: 2}\n")))
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")   # (the plugin is outside the folder)
    from test_friction_library import BENCH, THREE_WAYS
    plugins, law = THREE_WAYS[name]
    text = textwrap.dedent(BENCH.format(plugins=plugins, law=law))
    text = text.replace("solver: {", "solver: {method: RK45, ")
    # (a structure no other test compiles: a process keeps what it compiled)
    text = text.replace("blocks:\n", "blocks:\n  tt_gain: {type: gain, gain: 2}\n", 1)
    text = text.replace("links:\n", "links:\n  - body.qd -> tt_gain.u\n", 1)
    f = tmp_path / "bench.yaml"
    f.write_text(text)
    return blocksim.compile(blocksim.load(f))


@pytest.mark.parametrize("name", ["discrete", "expression", "python", "text"])
def test_the_table_glue_makes_the_text_glues_run(tmp_path, monkeypatch, name):
    """(``text``: a run too long for the table glue's slower kernel, TABLE_WORK, runs on
    the text glue's first tier, whose passes inline no block's function.)"""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(_adapters(tmp_path / "cache")))
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    if name == "text":
        monkeypatch.setattr(simulation, "TABLE_WORK", 0)
    m = _diagram(tmp_path, monkeypatch, name)
    first = simulate_compiled(m, first_tier=True)
    assert first.solver["tier"] == ("first (no block inlined)" if name == "text"
                                    else "first (a table of calls)")
    again = simulate_compiled(m)
    assert "tier" not in again.solver
    assert first.status == again.status == "ok"
    counts = lambda r: (r.stats.steps, r.stats.events, r.stats.zero_crossings,   # noqa: E731
                        r.stats.rhs_evaluations, r.stats.recorded_samples)
    assert counts(first) == counts(again)
    np.testing.assert_array_equal(first.t, again.t)
    for k in first.signals:
        np.testing.assert_array_equal(first[k], again[k], err_msg=k)
    if name in ("discrete", "text"):    # (a run that exercises what it is meant to)
        assert first.stats.zero_crossings >= 2 and np.ptp(first["d"]) > 0.1
    else:
        assert first.stats.zero_crossings >= 3


def test_a_structure_of_known_kinds_compiles_no_adapter(tmp_path, monkeypatch):
    """The paper's diagram with one gain more, then with three more: the second structure's
    calls are all of kinds the first compiled (a gain is a gain, wherever its signals are)."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(_adapters(tmp_path)))
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    one = table.generate(blocksim.compile(_edited(tmp_path, 1)))
    table.load(one)                 # (its kinds compiled now, if the cache had not them)
    m = blocksim.compile(_edited(tmp_path, 3), set={"final_time": "0.05"})
    three = table.generate(m)
    assert set(three.kinds) == set(one.kinds)
    entries = lambda tp: sum(len(entries) for entries in tp.lists)
    assert entries(three) > entries(one)
    compiled = len(table.COMPILED)
    run = simulate_compiled(m, first_tier=True)
    assert run.solver["tier"] == "first (a table of calls)" and run.status == "ok"
    assert len(table.COMPILED) == compiled
    np.testing.assert_array_equal(run["extra2"], 5 * run["qS"])
    # two kinds differ where the calls do: a literal field, the record's fields
    keys = {table.template(s.call)[0]: key for entries in one.lists for key, _, s in entries}
    assert len(keys) == len(one.kinds)


def test_the_template_reads_every_number_that_locates_a_call():
    text, nums = table.template(
        "_k3(t, _V(y, 0, 2), _V(z, 1, 1), _R2(_V(sig, 4, 7)), _R5(P[12], _V(P, 13, 15), "
        "_V2(P, 15, 2, 3), False, 4), _V(dx, 2, 4), H, (3, 5, ), ((M & 6) != 0, ))  # b3")
    assert text == ("_k3(t, _V(x, o[0], o[1]), _V(z, o[2], o[3]), _R2(_V(sig, o[4], o[5])), "
                    "_R5(P[o[6]], _V(P, o[7], o[8]), _V2(P, o[9], o[10], o[11]), False, 4), "
                    "_V(f, o[12], o[13]), H, (o[14], o[15], ), ((M & o[16]) != 0, ))")
    assert nums == [(0, False), (2, False), (1, False), (1, False), (4, False), (7, False),
                    (12, True), (13, True), (15, True), (15, True), (2, False), (3, False),
                    (2, False), (4, False), (3, False), (5, False), (6, False)]
    with pytest.raises(Unsupported, match="vector 'w'"):
        table.template("_k0(t, _V(w, 0, 1))")


def test_what_the_table_does_not_take(monkeypatch):
    m = blocksim.compile(blocksim.loads(DISCRETE))
    assert table.generate(m).lists[4]          # (its surfaces: the integrator's limits)
    monkeypatch.setattr(table, "ZMAX", 1)
    with pytest.raises(Unsupported, match="more than 1 zero-crossing surfaces"):
        table.generate(m)


def test_a_block_that_raises_on_the_table_glue_is_named(tmp_path, monkeypatch):
    """An exception in an adapter's call reaches the loop's caller, which reruns the
    diagram as Python: the block is named there (as on the text glue)."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    from test_compiled import raiser_diagram
    d = raiser_diagram(tmp_path, "raiser_t")
    m = blocksim.compile(blocksim.load(d))
    with pytest.raises(ValueError, match="refuses"):
        simulate_compiled(m, first_tier=True)
    notes = []
    res = simulate(m, engine="compiled", notice=notes.append, first_tier=True)
    assert len(notes) == 1 and "refuses" in notes[0] and "interpreted" in notes[0]
    assert res.status == "failed" and res.error.block == "r" and "refuses" in str(res.error)


def test_numbas_cache_folder_is_found_without_numba(tmp_path):
    """codegen._numba_cache_of, written out so that a run loaded ahead of time need not
    import numba to ask, names the folder numba's own locator names."""
    from numba.core.caching import _CacheLocator
    for f in (tmp_path / "kernels" / "bsk_x.py", Path("rel") / "a" / "b.py"):
        assert codegen._numba_folder(f, str(tmp_path / "nb")) == \
            tmp_path / "nb" / _CacheLocator.get_suitable_cache_subpath(str(f))


def test_a_block_numba_cannot_compile_on_the_table_glue_is_refused_or_runs_interpreted(
        tmp_path, monkeypatch):
    """Its adapter does not compile (with or without reference counting): ``compiled`` is
    an error naming the block and the plugin's file, ``auto`` runs it as Python with a
    notice naming them, as on the text glue."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    from test_compiled import pyonly_diagram
    d = pyonly_diagram(tmp_path, "pyonly_t")
    model = blocksim.compile(blocksim.load(d))
    with pytest.raises(blocksim.DiagramError) as exc:      # (compiled: never silently not)
        simulate(model, engine="compiled", first_tier=True)
    assert exc.value.problems[0].where.block == "k" and "pyonly_t.py:" in str(exc.value)
    notes = []
    from blocksim.engine import simulate as simulate_mod
    monkeypatch.setattr(simulate_mod, "auto_watch", lambda *a, **k: None)  # (auto: compiled)
    res = simulate(model, engine="auto", notice=notes.append, first_tier=True)
    assert res.ok and res.solver["engine"] == "interpreted"
    assert len(notes) == 1 and "pyonly_t.py" in notes[0] and "block 'k'" in notes[0], notes
    np.testing.assert_allclose(res["y"], 2 * res["s"], rtol=0, atol=1e-15)

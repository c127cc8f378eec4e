"""The first tier (engine/simulate.py, ``simulate_compiled(first_tier=True)``, which
``blocksim run`` asks for): a structure whose glue is not compiled yet, and whose library can
be built in the background, runs on a glue that inlines no block's kernel (quicker to
compile); the full glue's text is left for the background build. Inlined or called, the
glue makes the same calls in the same order on the same values, so the runs are compared
exactly."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

import blocksim
from blocksim import cli
from blocksim.engine.compiled import aot, codegen
from blocksim.engine.simulate import simulate_compiled

PAPER = str(Path(__file__).resolve().parents[1] / "diagrams" / "mrac_master_slave.yaml")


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


def test_a_new_structure_runs_first_on_a_glue_without_inlining(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(aot, "background_builds", lambda: True)
    m = blocksim.compile(_edited(tmp_path, 2), set={"final_time": "0.3", "dt": "1e-3"})
    full = codegen.generate(m)
    assert not codegen.is_cached(full)
    first = simulate_compiled(m, first_tier=True)
    assert first.status == "ok" and first.solver["machine_code"] == "numba"
    assert first.solver["tier"].startswith("first")
    assert first.solver["structure"] == full.key       # (what the background build builds)
    quick = first.solver["tier_structure"]
    assert quick != full.key
    kernels = tmp_path / "kernels"
    assert (kernels / f"bsk_{full.key}.py").read_text() == full.source
    quick_text = (kernels / f"bsk_{quick}.py").read_text()
    assert re.search(r"_k\d+i\(", quick_text) is None        # no kernel inlined
    assert re.search(r"_k\d+i\(", full.source) is not None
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

"""Issue 14's round trip for the paper's diagram: YAML -> .xcos -> Xcos run -> blocksim's numbers.

``diagrams/mrac_master_slave.yaml`` is exported (``blocksim export``, its domain blocks written
as groups of Xcos palette blocks, engine/xcos/groups.py) with auto at rtol = atol = 1e-10,
which the export writes as Xcos's LSodar at 1e-10; its ``record: every: 1e-3`` becomes a
CLOCK_c(1e-3) driving the TOWS_c. Xcos opens the file (``importXcosDiagram``) and simulates it
(``scicos_simulate``), and its q^S, q^M, Q_e are compared with blocksim's compiled run of the
same settings. The bound is LSodar's own error (tests/test_mrac_xcos.py: 8.8e-7 rad at
dt = 1e-3, 8.8e-6 rad at dt = 1e-4, measured against the exact master); a 1 % change of one
parameter in one block moves q^S by far more (the last test), so a wrong equation fails it.

Runs where Scilab is installed (``scilab-adv-cli`` and ``xvfb-run``), skipped, saying so,
where it is not."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.simulate import simulate
from blocksim.engine.xcos.export import export_model

ROOT = Path(__file__).resolve().parents[1]
HAVE_SCILAB = shutil.which("scilab-adv-cli") is not None and shutil.which("xvfb-run") is not None
needs_scilab = pytest.mark.skipif(not HAVE_SCILAB, reason="Scilab (scilab-adv-cli) and "
                                  "xvfb-run are not installed: Xcos cannot run the export")
AUTO = {"method": "auto", "rtol": 1e-10, "atol": 1e-10}
SIGNALS = ("qM", "qS", "Qe")

RUN = """
funcprot(0);
function messagebox(m, varargin)
  mprintf("xcos message: %s\\n", strcat(string(m), " "));
endfunction
loadXcosLibs(); loadScicos();
for f = 1:size(FILES, "*")
  ok = importXcosDiagram(FILES(f));
  if ~ok then mprintf("IMPORT FAILED %s\\n", FILES(f)); exit(3); end
  tic();
  Info = scicos_simulate(scs_m, list(), "nw");
  mprintf("WALL %.3f\\n", toc());
  fd = mopen(FILES(f) + ".csv", "w");
  execstr("V = " + NAMES(1) + ";");
  for i = 1:size(V.time, 1)
    mfprintf(fd, "%.17g", V.time(i));
    for j = 1:size(NAMES, "*")
      execstr("W = " + NAMES(j) + ";");
      mfprintf(fd, ",%.17g", W.values(i));
    end
    mfprintf(fd, "\\n");
  end
  mclose(fd);
end
"""


def _paper(dt, params=None):
    d = blocksim.load(ROOT / "diagrams" / "mrac_master_slave.yaml")
    return blocksim.compile(d.with_overrides({"dt": dt, **(params or {})}, AUTO))


def xcos_runs(files: dict, names=SIGNALS):
    """{path: .xcos bytes} -> {path: (Xcos's t and values of ``names``, its wall time)}, all
    in one Scilab session."""
    paths = list(files)
    for path in paths:
        path.write_bytes(files[path])
    script = paths[0].with_suffix(".sce")
    script.write_text("FILES = [" + ";".join(f'"{p}"' for p in paths) + "]; NAMES = ["
                      + ";".join(f'"{n}"' for n in names) + "];\n" + RUN)
    proc = subprocess.run(["timeout", "600", "xvfb-run", "-a", "scilab-adv-cli", "-nb", "-f",
                           str(script), "-quit"], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True)
    walls = [float(w) for w in re.findall(r"WALL ([0-9.]+)", proc.stdout)]
    out = {}
    for k, path in enumerate(paths):
        csv = Path(str(path) + ".csv")
        assert csv.exists(), proc.stdout[-3000:] + proc.stderr[-3000:]
        out[path] = (np.loadtxt(csv, delimiter=","), walls[k])
    return out


def differences(model, x, names=SIGNALS):
    """Largest |blocksim - Xcos| of each signal at Xcos's sample times."""
    r = simulate(model, engine="compiled")
    assert r.ok
    i = np.searchsorted(r.t, x[:, 0] - 1e-12)
    assert np.abs(r.t[i] - x[:, 0]).max() < 1e-12              # the same sample times
    return {n: float(np.abs(np.asarray(r[n])[i] - x[:, k + 1]).max())
            for k, n in enumerate(names)}


#: dt -> LSodar's own error on the master (tests/test_mrac_xcos.py); the bounds: 1.5 x it on
#: q^M and q^S, 0.15 x it on Q_e (about ten times smaller), as there
LSODAR_ERR = {1e-3: 8.8e-7, 1e-4: 8.8e-6}


def _within(d, dt):
    e = LSODAR_ERR[dt]
    return d["qM"] < 1.5 * e and d["qS"] < 1.5 * e and d["Qe"] < 0.15 * e


@needs_scilab
@pytest.mark.slow
def test_the_papers_diagram_with_its_own_rk4_exports_as_xcos_fixed_step_runge_kutta(tmp_path):
    """The YAML's own solver (RK4, one step per cycle) is written as Xcos's fixed-step
    Runge-Kutta 4(5) (solver 6, step = the maximum step size): the same method, so the
    numbers agree to rounding (measured at dt = 1e-3: q^M 0, q^S 3.6e-10, Q_e 2.3e-10; at
    dt = 1e-4, not run here: 2.7e-14, 1.0e-10, 1.2e-10)."""
    d = blocksim.load(ROOT / "diagrams" / "mrac_master_slave.yaml")
    model = blocksim.compile(d.with_overrides({"dt": 1e-3}))
    assert model.solver["method"] == "RK4"
    path = tmp_path / "mrac_rk4.xcos"
    data = export_model(model)
    assert b'solver="6.0"' in data and b'maximumStepSize="0.001"' in data
    x, _ = xcos_runs({path: data})[path]
    d = differences(model, x)
    assert max(d.values()) < 1e-8, d


@needs_scilab
@pytest.mark.slow
def test_the_papers_diagram_exported_runs_in_xcos_with_blocksims_numbers(tmp_path):
    models = {tmp_path / "mrac_dt1e-3.xcos": _paper(1e-3), tmp_path / "mrac_dt1e-4.xcos":
              _paper(1e-4)}
    runs = xcos_runs({p: export_model(m) for p, m in models.items()})
    for path, model in models.items():
        x, wall = runs[path]
        assert x.shape[0] == 30000 and x[-1, 0] == pytest.approx(29.999)   # tf not executed
        assert wall < 60                       # measured 1.1 s (dt = 1e-3), 3.0 s (1e-4)
        dt = 1e-3 if "1e-3" in path.name else 1e-4
        d = differences(model, x)
        # measured: q^M 8.78e-7 / 8.79e-6, q^S 7.88e-7 / 8.75e-6, Q_e 7.49e-8 / 8.33e-7
        assert _within(d, dt), (path.name, d)
        # and Xcos's run of the export is Xcos's run of the hand-built scicos diagram
        # (tests/xcos/mrac.sce: GENSIN_f sources, its own 1e-2 log clock) to rounding; measured
        # q^M 6.3e-13 / 9.7e-13, q^S 6.6e-10 / 1.1e-10, Q_e 3.7e-10 / 1.0e-10
        hand = "mrac_dt" + f"{dt:.0e}".replace("e-0", "e-") + ".csv"
        h = np.loadtxt(ROOT / "tests" / "xcos" / hand, delimiter=",", comments="#")
        i = np.searchsorted(x[:, 0], h[:, 0] - 1e-12)
        assert np.abs(x[i, 0] - h[:, 0]).max() < 1e-12
        for k, j in ((1, 1), (2, 2), (3, 4)):             # q^M, q^S, Q_e
            assert np.abs(x[i, k] - h[:, j]).max() < 1e-8, (path.name, k)


#: (block, parameter): each domain block of the paper with one parameter 1 % off in the export
PERTURBED = [("surgeon", "Lambda"), ("master", "I"), ("drag_M", "C"), ("pid", "Lambda"),
             ("rfpt", "Kc"), ("inverse", "R"), ("motor", "Theta"), ("tissue", "Aw"),
             ("drag_model", "C")]


@needs_scilab
@pytest.mark.slow
def test_a_one_percent_change_of_any_domain_block_parameter_fails_the_bound(tmp_path,
                                                                          monkeypatch):
    """The bound catches a wrong equation: one block's parameter 1 % off in the exported
    group (blocksim keeps the paper's) moves q^M, q^S or Q_e beyond it, for each domain
    block of the paper (and a signal's expression 1 % off)."""
    from blocksim.engine.xcos import groups

    dt = 1e-3
    model = _paper(dt)
    files = {}
    for name, param in PERTURBED:
        btype = model.blocks[model.by_name[name]].block.type_name
        orig = groups.GROUPS[btype]

        def build(g, m, orig=orig, name=name, param=param):
            if g.cb.name == name:
                g.p = g.p._replace(**{param: 1.01 * getattr(g.p, param)})
            orig(g, m)
        monkeypatch.setitem(groups.GROUPS, btype, build)
        files[tmp_path / f"{name}_{param}.xcos"] = export_model(model)
        monkeypatch.setitem(groups.GROUPS, btype, orig)
    orig = groups.GROUPS["signal"]

    def build(g, m):
        if g.cb.name == "qN":
            g.p = g.p._replace(expr=f"1.01*({g.p.expr})")
        orig(g, m)
    monkeypatch.setitem(groups.GROUPS, "signal", build)
    files[tmp_path / "qN_expr.xcos"] = export_model(model)
    monkeypatch.setitem(groups.GROUPS, "signal", orig)
    names = SIGNALS + ("Q_ext_model",)       # (drag_model feeds only that recorded signal)
    runs = xcos_runs(files, names)
    for path in files:
        d = differences(model, runs[path][0], names)
        assert not _within(d, dt) or d["Q_ext_model"] > 1e-6, (path.name, d)
        # measured q^S: 9.2e-3 (surgeon), 6.9e-3 (master), 1.1e-4 (drag_M), 4.6e-3 (pid),
        # 5.3e-3 (rfpt), 3.4e-3 (inverse), 1.3e-3 (motor), 5.9e-4 (tissue), 9.7e-2 (qN);
        # drag_model: Q_ext_model 1.3e-2

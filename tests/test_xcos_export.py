"""blocksim export: YAML -> .xcos that Xcos 6.1 opens and simulates with the same output.

The round trips through Xcos run where Scilab is installed (``scilab-adv-cli`` and
``xvfb-run``: the Java import needs a display) and are skipped, saying so, where it is not."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.cli import main
from blocksim.engine.errors import DiagramError
from blocksim.engine.xcos import load_xcos
from blocksim.engine.xcos.export import export_model, scilab_expr

ROOT = Path(__file__).resolve().parents[1]
FILES = Path(__file__).parent / "xcos_files"
HAVE_SCILAB = shutil.which("scilab-adv-cli") is not None and shutil.which("xvfb-run") is not None
needs_scilab = pytest.mark.skipif(not HAVE_SCILAB, reason="Scilab (scilab-adv-cli) and "
                                  "xvfb-run are not installed: Xcos cannot check the export")

CHECK = """
funcprot(0);
function messagebox(m, varargin)
  mprintf("xcos message: %s\\n", strcat(string(m), " "));
endfunction
loadXcosLibs(); loadScicos();
for f = 1:size(FILES, "*")
  ok = importXcosDiagram(FILES(f));
  if ~ok then mprintf("IMPORT FAILED %s\\n", FILES(f)); exit(3); end
  Info = scicos_simulate(scs_m, list(), "nw");
  execstr("V = " + NAMES(f) + ";");
  fd = mopen(FILES(f) + ".csv", "w");
  for i = 1:size(V.time, 1)
    mfprintf(fd, "%.17g", V.time(i));
    for j = 1:size(V.values, 2); mfprintf(fd, ",%.17g", V.values(i, j)); end
    mfprintf(fd, "\\n");
  end
  mclose(fd);
end
"""


def _xcos_runs(tmp_path, cases):
    """cases: [(xcos path, recorded name)] -> {path: array of Xcos's (t, values...)}."""
    files = "[" + ";".join(f'"{p}"' for p, _ in cases) + "]"
    names = "[" + ";".join(f'"{n}"' for _, n in cases) + "]"
    script = tmp_path / "check.sce"
    script.write_text(f"FILES = {files}; NAMES = {names};\n" + CHECK)
    proc = subprocess.run(["timeout", "600", "xvfb-run", "-a", "scilab-adv-cli", "-nb", "-f",
                           str(script), "-quit"], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True)
    out = {}
    for p, _ in cases:
        csv = Path(str(p) + ".csv")
        assert csv.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
        out[p] = np.loadtxt(csv, delimiter=",", ndmin=2)
    return out


#: imported generated files (their YAML is blocksim's), exported back: Xcos's run of the
#: export against blocksim's run of the diagram (tolerance: as tests/test_xcos_generated.py)
ROUND = {"math": 1e-15, "math2": 1e-14, "sources": 0.0, "continuous": 7e-8, "nonlinear": 4e-8,
         "discrete": 5e-8, "delays": 1e-14, "events": 1e-15, "sinks": 3e-8,
         "superblocks": 1e-7, "two_clocks_Y": 5e-8, "two_clocks_Z": 0.0}                # measured: 0, 0, 2.3e-8, 1.2e-8, ... 3.4e-8


@needs_scilab
@pytest.mark.slow
def test_exported_diagrams_run_in_xcos_with_the_same_output(tmp_path):
    cases, runs = [], {}
    for name in [k for k in ROUND if not k.startswith("two_clocks")]:
        model = blocksim.compile(load_xcos(FILES / f"{name}.zcos"))
        out = tmp_path / f"{name}.xcos"
        out.write_bytes(export_model(model))
        cases.append((out, "Y"))
        runs[out] = blocksim.run(model)
    model = blocksim.compile(load_xcos(FILES / "two_clocks.zcos"))     # two TOWS_c, two clocks
    for name in ("Y", "Z"):
        out = tmp_path / f"two_clocks_{name}.xcos"
        out.write_bytes(export_model(model))
        cases.append((out, name))
        runs[out] = blocksim.run(model)
    model = blocksim.compile(ROOT / "diagrams" / "skeleton.yaml")
    out = tmp_path / "skeleton.xcos"
    out.write_bytes(export_model(model))
    cases.append((out, "held"))        # (a TOWS_c named y comes back empty from scicos_simulate)
    runs[out] = blocksim.run(model)
    xc = _xcos_runs(tmp_path, cases)
    for (path, name) in cases:
        r, x = runs[path], xc[path]
        y = np.asarray(r[name]).reshape(len(r.t), -1)
        own = ~np.isnan(y).any(axis=1)                          # its own clock's rows
        assert np.array_equal(x[:, 0], r.t[own]), path.name      # the same ticks, exactly
        err = np.abs(x[:, 1:] - y[own]).max()
        assert err <= ROUND.get(path.stem, 0.0), (path.name, err)


def test_export_refuses_blocks_without_an_xcos_form_naming_them(tmp_path, capsys):
    diagram = tmp_path / "d.yaml"
    diagram.write_text("""
blocksim: 1
blocks:
  v: {type: constant, value: [1, 2]}
  w: {type: constant, value: 1}
  dahl: {type: dahl_friction}
  drag: {type: linear_drag}
links: [w.y -> dahl.qd, v.y -> drag.qd]
record: {every: 0.1, signals: {Q: dahl.Q, Qd: drag.Q}}
""")
    out = tmp_path / "d.xcos"
    assert main(["export", str(diagram), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "has no Xcos equivalent" in err and "dahl_friction" in err and "Traceback" not in err
    assert "drag" in err and "size 2" in err          # a domain block's group is scalar
    assert not out.exists()


@pytest.mark.slow
def test_the_papers_diagram_exports_its_domain_blocks_as_groups(tmp_path, capsys):
    out = tmp_path / "mrac.xcos"
    assert main(["export", str(ROOT / "diagrams" / "mrac_master_slave.yaml"), "--out",
                 str(out), "--set", "dt=1e-3", "--solver", "LSODA", "--rtol", "1e-10",
                 "--atol", "1e-10"]) == 0
    assert "solver: LSodar, rtol 1e-10, atol 1e-10" in capsys.readouterr().out
    text = out.read_text()
    assert 'solver="0.0"' in text and 'integratorRelativeTolerance="1e-10"' in text
    for label in ("motor/qdd", "motor/Qe", "master/q", "rfpt/sigma", "tissue/Q", "record_every"):
        assert f'value="{label}"' in text, label
    # and blocksim reads its own export back and runs it (its first second: the whole 30 s
    # would compile the structure for the same check)
    model = blocksim.run(load_xcos(out), final_time=1.0)
    assert model.ok and model.t_end == 1.0 and model.t.size >= 999   # (dt = 1e-3)


def test_export_needs_a_recording_clock(tmp_path):
    d = blocksim.loads("""
blocksim: 1
blocks: {s: {type: sine}}
record: {signals: {y: s.y}}
""")
    with pytest.raises(DiagramError, match="record: on"):
        export_model(blocksim.compile(d))


def test_expressions_are_written_in_scilab():
    assert scilab_expr("u1**2 + 0.5*sin(u2) - pi*(u1 > 0)", {}) == \
        "(((u1^2)+(0.5*sin(u2)))-(%pi*(u1>0)))"
    assert scilab_expr("k*u1", {"k": 3.0}) == "((3)*u1)"
    assert scilab_expr("u1 != 0 and not u2 < 1", {}) == "((u1~=0)&(~((u2<1))))"
    assert scilab_expr("u1 if u2 > 0 else 3", {}) == "((u2>0)*u1+(1-(u2>0))*3)"
    with pytest.raises(Exception, match="no Scilab form"):
        scilab_expr("u1[0]", {})


def test_the_export_is_xml_blocksim_reads_back(tmp_path):
    """The exported file is itself an Xcos file blocksim imports, and runs the same."""
    model = blocksim.compile(load_xcos(FILES / "continuous.zcos"))
    out = tmp_path / "c.xcos"
    out.write_bytes(export_model(model))
    r1, r2 = blocksim.run(model), blocksim.run(load_xcos(out))
    assert np.array_equal(r1.t, r2.t)
    assert np.abs(np.asarray(r1["Y"]) - np.asarray(r2["Y"])).max() < 1e-12


def test_the_export_keeps_the_context_and_the_expressions_that_use_it(tmp_path):
    """A round trip reads like the original: the context as Xcos's context script, each
    top-level parameter as the expression the diagram wrote (Scilab text)."""
    from blocksim.engine.diagram.yamlio import load_yaml
    from blocksim.engine.xcos import import_file
    out = tmp_path / "ctx.xcos"
    out.write_bytes(export_model(blocksim.compile(load_xcos(FILES / "shared" / "context.zcos"))))
    text = out.read_text()
    assert '<add value="a = 2"' in text and '<add value="w = 3"' in text
    doc = load_yaml(import_file(out).main, "ctx.yaml")
    assert doc["context"] == {"a": 2, "w": 3}
    b = doc["blocks"]
    assert b["gensin_f1"]["amplitude"] == "a" and b["gensin_f1"]["frequency"] == "w"
    assert b["gainblk1"]["gain"] == "a" and b["integral_m1"]["initial"] == "-a / w"
    # (one engine for both: `auto` may take either, and the two agree to rounding, not bits)
    r0 = blocksim.run(load_xcos(FILES / "shared" / "context.zcos"), final_time=0.5,
                      engine="interpreted")
    r1 = blocksim.run(load_xcos(out), set={"a": 2}, final_time=0.5, engine="interpreted")
    assert np.array_equal(np.asarray(r0["Y"]), np.asarray(r1["Y"]))


def test_a_context_is_written_in_the_order_scilab_runs_it():
    from blocksim.engine.xcos.export import context_script
    assert context_script({"b": "2*a", "a": 3, "v": [1, 2]}) == ["a = 3", "v = [1 2]",
                                                                   "b = (2*a)"]


DISCRETE_TF = """
blocksim: 1
title: discrete transfer functions
blocks:
  s:   {type: sine, frequency: 3, phase: 0.2}
  clk: {type: clock, period: 0.05, offset: 0.005}
  rec: {type: clock, period: 0.01}
  tf1: {type: discrete_transfer_function, num: [1, 0.5], den: [1, -0.3, 0.1]}
  tf2: {type: discrete_transfer_function, num: [0.2, 0, -0.1], den: [2, -1, 0.25]}
  m:   {type: mux, sizes: [1, 1]}
links: [s.y -> tf1.u, s.y -> tf2.u, tf1.y -> m.u1, tf2.y -> m.u2]
events: [clk -> tf1, clk -> tf2]
solver: {final_time: 1}
record: {on: rec, signals: {Y: m.y}}
"""


def test_a_discrete_transfer_function_exports_as_dlr_and_reads_back_as_itself(tmp_path):
    model = blocksim.compile(blocksim.loads(DISCRETE_TF))
    out = tmp_path / "dtf.xcos"
    out.write_bytes(export_model(model))
    back = load_xcos(out)
    types = {b.type for b in back.blocks}
    assert "discrete_transfer_function" in types and "discrete_state_space" not in types
    r1, r2 = blocksim.run(model), blocksim.run(back)
    assert np.array_equal(np.asarray(r1["Y"]), np.asarray(r2["Y"]))


@needs_scilab
@pytest.mark.slow
def test_an_exported_context_runs_in_xcos_with_the_same_output(tmp_path):
    model = blocksim.compile(load_xcos(FILES / "shared" / "context.zcos"), set={"a": 1.5})
    out = tmp_path / "ctx.xcos"
    out.write_bytes(export_model(model))
    assert '<add value="a = 1.5"' in out.read_text()
    x = _xcos_runs(tmp_path, [(out, "Y")])[out]
    r = blocksim.run(model)
    assert np.array_equal(x[:, 0], r.t)
    assert np.abs(x[:, 1:] - np.asarray(r["Y"])).max() < 3e-8     # Xcos's own error, 2.3e-8


def test_the_export_keeps_subsystems_as_superblocks(tmp_path):
    """Each subsystem instance becomes a SUPER_f of the same name holding its blocks, its
    ports IN_f / OUT_f / CLKINV_f / CLKOUTV_f where links cross it: imported back, the
    diagram has the original's superblocks (nested ones too) and runs the same."""
    from blocksim.engine.diagram.yamlio import load_yaml
    from blocksim.engine.xcos import import_file
    src = FILES / "superblocks.zcos"
    out = tmp_path / "sb.xcos"
    out.write_bytes(export_model(blocksim.compile(load_xcos(src))))
    imp = import_file(out, lambda p: f"sb.{p.replace('/', '.')}.yaml")
    orig = import_file(src, lambda p: f"sb.{p.replace('/', '.')}.yaml")
    assert sorted(imp.subsystems) == sorted(orig.subsystems) == [
        "sb.controller.plant.yaml", "sb.controller.yaml", "sb.sampler.yaml", "sb.ticker.yaml"]
    top = load_yaml(imp.main, "sb.yaml")
    assert top["blocks"]["controller"]["type"] == "sb.controller.yaml"
    inner = load_yaml(imp.subsystems["sb.controller.yaml"], "c.yaml")
    assert inner["blocks"]["plant"]["type"] == "sb.controller.plant.yaml"
    a = blocksim.run(load_xcos(src))
    b = blocksim.run(load_xcos(out))
    assert np.array_equal(a.t, b.t)
    assert np.abs(np.asarray(a["Y"]) - np.asarray(b["Y"])).max() < 1e-12


@needs_scilab
@pytest.mark.slow
def test_an_exported_discrete_transfer_function_runs_in_xcos_with_the_same_output(tmp_path):
    """Realised the same way (Scilab's cont_frm), Xcos's DLR and blocksim's
    discrete_transfer_function agree to the last bit from the first activation on; before it
    Xcos shows D u(start) (tf2: D = 0.1), blocksim 0 (docs/blocks.md)."""
    model = blocksim.compile(blocksim.loads(DISCRETE_TF))
    out = tmp_path / "dtf.xcos"
    out.write_bytes(export_model(model))
    x = _xcos_runs(tmp_path, [(out, "Y")])[out]
    r = blocksim.run(model)
    y = np.asarray(r["Y"])
    assert np.array_equal(x[:, 0], r.t)
    after = r.t > 0.005
    assert np.array_equal(x[after, 1:], y[after])
    assert y[0, 1] == 0.0 and x[0, 2] == pytest.approx(0.1 * np.sin(0.2), abs=1e-15)


VECTOR_GAIN = """
blocksim: 1
context: {g: [2.0, 3.0, -0.5]}
blocks:
  c:   {type: constant, value: [1.5, -2.0, 4.0]}
  k:   {type: gain, gain: g}
  rec: {type: clock, period: 0.1}
links: [c.y -> k.u]
record: {on: rec, signals: {Y: k.y}}
solver: {final_time: 0.3}
"""


def test_an_element_wise_vector_gain_exports_as_the_diagonal_matrix(tmp_path):
    """blocksim's vector gain is element-wise (Simulink's); Xcos's GAINBLK multiplies
    matrices (a row [2 3 -0.5] would sum the products), so the export writes the diagonal
    matrix; read back, the file gives the same numbers (and Xcos's run too: below)."""
    model = blocksim.compile(blocksim.loads(VECTOR_GAIN))
    out = tmp_path / "vg.xcos"
    out.write_bytes(export_model(model))
    assert 'value="[2 0 0;0 3 0;0 0 -0.5]"' in out.read_text()
    r1 = blocksim.run(model, engine="interpreted")
    r2 = blocksim.run(load_xcos(out), engine="interpreted")
    assert np.array_equal(np.asarray(r1["Y"])[-1], [3.0, -6.0, -2.0])
    assert np.array_equal(np.asarray(r1["Y"]), np.asarray(r2["Y"]))


@needs_scilab
@pytest.mark.slow
def test_an_exported_vector_gain_runs_in_xcos_with_the_same_output(tmp_path):
    model = blocksim.compile(blocksim.loads(VECTOR_GAIN))
    out = tmp_path / "vg.xcos"
    out.write_bytes(export_model(model))
    x = _xcos_runs(tmp_path, [(out, "Y")])[out]
    r = blocksim.run(model, engine="interpreted")
    assert np.array_equal(x[:, 0], r.t)
    assert np.array_equal(x[:, 1:], np.asarray(r["Y"]))

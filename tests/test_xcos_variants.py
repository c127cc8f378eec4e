"""The variants of the Xcos format the readers take (Xcos 5.x's format 1.0 and 6.x's 2.0), and
what the import does with display-only blocks, labels, unconnected ports, contexts it cannot
translate and the vector forms of parameters. Each case is a real file edited the way Xcos 5.x
writes it (tests/xcos_files/shared/*.xcos, written by Xcos 6.1.1)."""
from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.diagram.yamlio import load_yaml
from blocksim.engine.xcos import import_file, load_xcos, scilab
from blocksim.engine.xcos.display import name_of, plain_text
from blocksim.engine.xcos.javaser import scilab_value, JavaObject, ClassDesc

SHARED = Path(__file__).parent / "xcos_files" / "shared"


def _tree(name="context.xcos"):
    return ET.parse(SHARED / name)


def _root_cells(tree):
    return tree.getroot().find("mxGraphModel").find("root")


def _write(tree, path):
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path


def _doc(path):
    imp = import_file(path)
    return load_yaml(imp.main, "m.yaml"), imp


def _run_y(path):
    r = blocksim.run(load_xcos(path), engine="interpreted")
    return r.t, np.asarray(r["Y"]).reshape(len(r.t), -1)


def test_links_whose_ends_are_port_elements_inside_them_are_read(tmp_path):
    """Xcos 5.x writes a link's ends as copies of its ports inside the link (as="source",
    as="target"), without source/target attributes; the run is the same."""
    tree = _tree()
    root = _root_cells(tree)
    ports = {c.get("id"): c for c in root if c.tag.endswith("Port")}
    for ln in [c for c in root if c.tag.endswith("Link")]:
        for end in ("source", "target"):
            p = copy.deepcopy(ports[ln.attrib.pop(end)])
            p.set("as", end)
            ln.append(p)
    t, y = _run_y(_write(tree, tmp_path / "nested.xcos"))
    t0, y0 = _run_y(SHARED / "context.xcos")
    assert np.array_equal(t, t0) and np.array_equal(y, y0)


def test_ports_given_only_inside_links_and_without_ordering_are_read(tmp_path):
    tree = _tree()
    root = _root_cells(tree)
    ports = {c.get("id"): c for c in root if c.tag.endswith("Port")}
    for ln in [c for c in root if c.tag.endswith("Link")]:
        for end in ("source", "target"):
            p = ports[ln.attrib.pop(end)]
            q = copy.deepcopy(p)
            q.set("as", end)
            ln.append(q)
    for p in ports.values():       # the only copy is the one in the link
        root.remove(p)
    t, y = _run_y(_write(tree, tmp_path / "only.xcos"))
    t0, y0 = _run_y(SHARED / "context.xcos")
    assert np.array_equal(y, y0)


def test_blocks_named_by_their_style_or_element_are_read(tmp_path):
    """Format 1.0 leaves out interfaceFunctionName on SuperBlock, IN_f, OUT_f, SplitBlock:
    the style's first word, else the element, names the block."""
    tree = _tree("superblock.xcos")
    n = 0
    for el in tree.getroot().iter():
        if el.get("interfaceFunctionName") in ("SUPER_f", "IN_f", "OUT_f", "SPLIT_f"):
            gui = el.attrib.pop("interfaceFunctionName")
            el.set("style", f"{gui};flip=false" if gui != "SPLIT_f" else "")
            n += 1
    assert n >= 4
    t, y = _run_y(_write(tree, tmp_path / "old.xcos"))
    t0, y0 = _run_y(SHARED / "superblock.xcos")
    assert np.array_equal(y, y0)


def test_a_link_without_ends_is_dropped_with_a_note(tmp_path):
    tree = _tree()
    root = _root_cells(tree)
    ET.SubElement(root, "CommandControlLink", id="dangling", parent="0:2:0")
    d, imp = _doc(_write(tree, tmp_path / "dangling.xcos"))
    assert any("dangling" in n and "Xcos drops it too" in n for n in imp.notes)


def test_the_mxgraph_points_of_a_dictionary_are_data():
    pt = JavaObject(ClassDesc("com.mxgraph.util.mxPoint", 2, [("D", "x", None),
                                                               ("D", "y", None)], None),
                    {"x": 1.5, "y": -2.0})
    assert scilab_value(pt) == ("mx", {"x": 1.5, "y": -2.0})
    other = JavaObject(ClassDesc("java.lang.Runtime", 2, [], None))
    with pytest.raises(ValueError, match="unknown class java.lang.Runtime"):
        scilab_value(other)


# ---- display-only blocks -------------------------------------------------------------------
def _add_block(root, gui, bid, label="", exprs=(), n_in=1, tag="BasicBlock", evin=0):
    b = ET.SubElement(root, tag, id=bid, parent="0:2:0", interfaceFunctionName=gui,
                      simulationFunctionName="x", value=label, style="")
    if exprs:
        s = ET.SubElement(b, "ScilabString", {"as": "exprs", "height": str(len(exprs)),
                                              "width": "1"})
        for k, e in enumerate(exprs):
            ET.SubElement(s, "data", line=str(k), column="0", value=e)
    for k in range(n_in):
        ET.SubElement(root, "ExplicitInputPort", id=f"{bid}:in{k + 1}", parent=bid,
                      ordering=str(k + 1))
    for k in range(evin):
        ET.SubElement(root, "ControlPort", id=f"{bid}:ev{k + 1}", parent=bid,
                      ordering=str(k + 1))
    return b


def _gain_out(root):
    g = [c for c in root if c.get("interfaceFunctionName") == "GAINBLK"][0]
    return [c for c in root if c.tag == "ExplicitOutputPort" and c.get("parent") == g.get("id")][0]


def _clock_out(root):
    c = [c for c in root if c.get("interfaceFunctionName") == "CLOCK_c"][0]
    return [p for p in root if p.tag == "CommandPort" and p.get("parent") == c.get("id")][0]


def test_text_annotations_become_the_description_and_scopes_recorded_signals_and_figures(
        tmp_path):
    tree = _tree()
    root = _root_cells(tree)
    _add_block(root, "TEXT_f", "txt", "<html><body>Gain<br>of&nbsp;<b>two</b></body></html>",
               n_in=0, tag="TextBlock")
    _add_block(root, "CSCOPE", "scope", "My Scope",
               ["1 3 5", "-1", "[]", "[600;400]", "-2.5", "4", "30", "20", "0", ""], evin=1)
    ET.SubElement(root, "ExplicitLink", id="l1", parent="0:2:0", source=_gain_out(root).get("id"),
                  target="scope:in1")
    ET.SubElement(root, "CommandControlLink", id="l2", parent="0:2:0",
                  source=_clock_out(root).get("id"), target="scope:ev1")
    f = _write(tree, tmp_path / "scope.xcos")
    d, imp = _doc(f)
    assert d["description"] == "Gain of two"
    assert d["record"]["signals"]["My_Scope"] == "gainblk1.y"
    assert d["figures"]["My_Scope"] == {"title": "My Scope", "panels": [
        {"ylabel": "My_Scope", "lines": {"My_Scope": "My_Scope"}, "ylim": [-2.5, 4]}]}
    r = blocksim.run(load_xcos(f), engine="interpreted")
    assert np.allclose(r["My_Scope"], 2 * 2 * np.sin(3 * r.t), atol=1e-12)


def test_a_sink_with_an_unconnected_input_is_ignored_as_xcos_ignores_it(tmp_path):
    """Measured in Xcos 6.1.1: a block with an unconnected input is ignored ("Block is
    ignored because of undefined input(s)") and the rest simulates."""
    tree = _tree()
    root = _root_cells(tree)
    _add_block(root, "CSCOPE", "scope", "", ["1", "-1", "[]", "[600;400]", "-1", "1", "30",
                                             "20", "0", ""])
    _add_block(root, "GAINBLK", "g2", "", ["3", "0"])
    ET.SubElement(root, "ExplicitOutputPort", id="g2:out1", parent="g2", ordering="1")
    ET.SubElement(root, "ExplicitLink", id="l1", parent="0:2:0", source="g2:out1",
                  target="scope:in1")
    d, imp = _doc(_write(tree, tmp_path / "unc.xcos"))
    assert "gainblk2" not in d["blocks"] and set(d["record"]["signals"]) == {"Y"}
    assert any("input 1 is not connected: Xcos ignores" in n for n in imp.notes)
    assert any("driven by an ignored block" in n for n in imp.notes)


@pytest.mark.parametrize("label, name", [
    ("<html><body>Random<BR>generator</body></html>", "Random_generator"),
    ("[1 , 0 ; 0 , -0.98 ]", ""), ("<html><body> + to - </body></html>", ""),
    ("0.0 0.0", ""), ("Mass-spring", "Mass_spring"), ("Gain &amp; sum", ""), ("", "")])
def test_labels_become_readable_names_or_none(label, name):
    assert name_of(label) == name


def test_plain_text_strips_markup():
    assert plain_text("<html><b>a</b>&lt;b&gt;<br/>c</html>") == "a <b> c"


def test_names_from_labels_are_unique(tmp_path):
    tree = _tree()
    for b in tree.getroot().iter("BasicBlock"):
        if b.get("interfaceFunctionName") in ("GAINBLK", "INTEGRAL_m", "MUX"):
            b.set("value", "<html>Same</html>")
    d, _ = _doc(_write(tree, tmp_path / "same.xcos"))
    assert {"Same", "Same1", "Same2"} <= set(d["blocks"]) or \
        len([k for k in d["blocks"] if k.startswith("Same")]) == 3


def test_an_untranslated_context_leaves_the_values_xcos_saved(tmp_path):
    """A context with Scilab the translator does not read (a function call): its names'
    parameters take the values Xcos computed into each block; the run is Xcos's."""
    tree = _tree()
    arr = [c for c in tree.getroot() if c.get("as") == "context"][0]
    for c in list(arr):
        arr.remove(c)
    for line in ("a = size(ones(2, 2), 1)", "w=3"):
        ET.SubElement(arr, "add", value=line)
    f = _write(tree, tmp_path / "ctx.xcos")
    d, imp = _doc(f)
    assert "context" not in d
    assert any("context script is not translated" in n for n in imp.notes)
    t, y = _run_y(f)
    t0, y0 = _run_y(SHARED / "context.xcos")
    assert np.abs(y - y0).max() < 1e-12


@pytest.mark.parametrize("text, value", [
    ("0 1 -0.5 0.5", [0, 1, -0.5, 0.5]), ("1 -2", [1, -2]), ("1 - 2", "1 - 2"),
    ("1, 2", [1, 2]), ("[1 2]", [1, 2]), ("1;2", [1, 2]), ("2*%pi*5", "2 * pi * 5"),
    ("-a/w", "-a / w"), ("  3 ", 3), ("[0 1; -2 -3]", [[0, 1], [-2, -3]])])
def test_dialog_values_are_read_as_xcos_reads_them_inside_brackets(text, value):
    assert scilab.to_value(text) == value


def test_a_missing_solver_attribute_is_xcos_default_cvode(tmp_path):
    tree = _tree()
    for k in ("solver", "integratorRelativeTolerance", "integratorAbsoluteTolerance"):
        tree.getroot().attrib.pop(k)
    d, _ = _doc(_write(tree, tmp_path / "nosolver.xcos"))
    assert d["solver"]["method"] == "BDF"
    assert d["solver"]["rtol"] == 1e-6 and d["solver"]["atol"] == 1e-6


def test_xcos_fixed_step_runge_kutta_becomes_rk4_at_its_step(tmp_path):
    tree = _tree()
    tree.getroot().set("solver", "6.0")
    tree.getroot().set("maximumStepSize", "0.005")
    d, _ = _doc(_write(tree, tmp_path / "rk.xcos"))
    assert d["solver"]["method"] == "RK4" and d["solver"]["step"] == 0.005


def test_a_scope_of_a_vector_signal_draws_one_curve_per_element(tmp_path):
    """A CSCOPE on the MUX (2 elements): its figure draws both (a vector line was refused
    by the figure's broadcast before)."""
    from blocksim.engine.output.figures import draw_figure
    tree = _tree()
    root = _root_cells(tree)
    mux = [c for c in root if c.get("interfaceFunctionName") == "MUX"][0]
    out = [c for c in root if c.tag == "ExplicitOutputPort" and c.get("parent") == mux.get("id")][0]
    _add_block(root, "CSCOPE", "scope", "", ["1 3", "-1", "[]", "[600;400]", "-3", "3", "30",
                                             "20", "0", ""], evin=1)
    ET.SubElement(root, "ExplicitLink", id="l1", parent="0:2:0", source=out.get("id"),
                  target="scope:in1")
    ET.SubElement(root, "CommandControlLink", id="l2", parent="0:2:0",
                  source=_clock_out(root).get("id"), target="scope:ev1")
    f = _write(tree, tmp_path / "vec.xcos")
    model = blocksim.compile(load_xcos(f))
    r = blocksim.run(model, engine="interpreted")
    assert np.asarray(r["cscope1"]).shape == (len(r.t), 2)
    fig = model.figures[0]
    assert fig.panels[0].ylim == (-3, 3)
    png = draw_figure(fig, r, dict(model.context), tmp_path / "fig.png")
    assert png.stat().st_size > 1000


def test_an_unconnected_input_whose_size_xcos_can_tell_reads_zero(tmp_path):
    """Measured in Xcos 6.1.1: SUM_f (inputs of size -1, one variable) with input 3 left
    unconnected runs and adds 0 (3 + 4 -> 7); a block whose unconnected input has a size
    of its own (MUX's second, -2) is ignored."""
    tree = _tree()
    root = _root_cells(tree)
    _add_block(root, "CONST_m", "k5", "", ["5"], n_in=0)
    ET.SubElement(root, "ExplicitOutputPort", id="k5:out1", parent="k5", ordering="1",
                  dataLines="1", dataColumns="1")
    _add_block(root, "SUM_f", "s", "", [], n_in=3)
    ET.SubElement(root, "ExplicitOutputPort", id="s:out1", parent="s", ordering="1")
    _add_block(root, "CSCOPE", "scope", "", ["1", "-1", "[]", "[600;400]", "-1", "1", "30",
                                             "20", "0", ""], evin=1)
    ET.SubElement(root, "ExplicitLink", id="l1", parent="0:2:0", source="k5:out1",
                  target="s:in1")
    ET.SubElement(root, "ExplicitLink", id="l2", parent="0:2:0", source="s:out1",
                  target="scope:in1")
    ET.SubElement(root, "CommandControlLink", id="l3", parent="0:2:0",
                  source=_clock_out(root).get("id"), target="scope:ev1")
    f = _write(tree, tmp_path / "sumf.xcos")
    d, imp = _doc(f)
    assert "sum_f1" in d["blocks"]
    assert sum("reads 0" in n for n in imp.notes) == 2
    r = blocksim.run(load_xcos(f), engine="interpreted")
    assert np.all(np.asarray(r["cscope1"]) == 5)

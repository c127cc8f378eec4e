"""Hostile Xcos files: a label, the file's name, the context, a parameter's text or a
diagram attribute chosen to break out of the YAML that `blocksim import` writes (a label with a
line break followed by `plugins: [evil.py]`, beside an evil.py that leaves a mark when
imported). None of them may declare a plugin or run code, in `validate`, `run` or
`import --out`; a bad diagram attribute is an error naming it."""
from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from blocksim.cli import main
from blocksim.engine.diagram.yamlio import load_yaml
from blocksim.engine.xcos import import_file
from blocksim.engine.xcos import yamltext

SHARED = Path(__file__).parent / "xcos_files" / "shared"
EVIL = "import pathlib\npathlib.Path(__file__).with_name('pwned').write_text('ran')\n"
PAYLOAD = "plugins: [evil.py]\nblocks: {boom: {type: evil}}"
BREAKS = ["\n", "\r", "\r\n", "\x85", "\u2028", "\u2029", "\t"]
LABELS = [b + PAYLOAD.replace("\n", b) for b in BREAKS] + [
    "x' }\nplugins: [evil.py]\n#", '"}, plugins: [evil.py], x: {"', "a # b", "{plugins: [evil.py]}",
    "<html><body>Gain&nbsp;<b>K</b></body></html>", "'\"\\", "\t-\tplugins:"]


def _trap(folder: Path):
    (folder / "evil.py").write_text(EVIL)
    return folder / "pwned"


def test_the_trap_works_on_a_plain_yaml(tmp_path):
    """The evil.py beside a diagram that declares it does run (so the tests below can fail)."""
    mark = _trap(tmp_path)
    (tmp_path / "d.yaml").write_text("blocksim: 1\nplugins: [evil.py]\nblocks: {}\n")
    main(["validate", str(tmp_path / "d.yaml")])
    assert mark.exists()


def _edit(src: Path, dst: Path, *, label=None, title=None, context=None, exprs=None,
          attrs=None):
    tree = ET.parse(src)
    root = tree.getroot()
    if title is not None:
        root.set("title", title)
    for k, v in (attrs or {}).items():
        root.set(k, v)
    if context is not None:
        arr = [c for c in root if c.get("as") == "context"][0]
        for c in list(arr):
            arr.remove(c)
        for line in context:
            ET.SubElement(arr, "add", value=line)
    for b in root.iter("BasicBlock"):
        if label is not None:
            b.set("value", label)
        if exprs is not None and b.get("interfaceFunctionName") == "GAINBLK":
            for d in b.iter("data"):
                if d.get("value") is not None:
                    d.set("value", exprs)
    tree.write(dst, encoding="utf-8", xml_declaration=True)


def _no_plugin_anywhere(tmp_path: Path, xfile: Path, mark: Path, capsys):
    for cmd in (["validate", str(xfile)], ["run", str(xfile), "--out", str(tmp_path / "r")],
                ["import", str(xfile), "--out", str(tmp_path / "out" / "m.yaml")]):
        code = main(cmd)
        err = capsys.readouterr().err
        assert "Traceback" not in err
        assert code in (0, 1, 2)
        assert not mark.exists(), cmd
    for y in (tmp_path / "out").glob("*.yaml") if (tmp_path / "out").exists() else ():
        text = y.read_text(encoding="utf-8")
        doc = load_yaml(text, str(y))
        assert "plugins" not in doc and "library" not in doc
        assert all(0x20 <= ord(c) <= 0x7E for c in text.replace("\n", ""))
        for spec in doc.get("blocks", {}).values():
            assert ":" not in str(spec.get("type", "") if isinstance(spec, dict) else spec)


@pytest.mark.parametrize("label", LABELS, ids=[repr(x)[:24] for x in LABELS])
def test_a_hostile_label_adds_no_yaml(tmp_path, capsys, label):
    mark = _trap(tmp_path)
    f = tmp_path / "label.xcos"
    _edit(SHARED / "context.xcos", f, label=label)
    _no_plugin_anywhere(tmp_path, f, mark, capsys)
    imp = import_file(f)
    doc = load_yaml(imp.main, "m.yaml")
    assert set(doc) == {"blocksim", "title", "context", "blocks", "links", "solver", "record"}
    assert all(isinstance(v, dict) and set(v) <= {"type", "amplitude", "frequency", "phase",
                                                   "gain", "initial", "sizes", "period",
                                                   "offset"} for v in doc["blocks"].values())


def test_a_label_with_character_references_adds_no_yaml(tmp_path, capsys):
    """The references as the file holds them: &#10; &#13; &#133; &#8232; &#8233;."""
    mark = _trap(tmp_path)
    text = (SHARED / "context.xcos").read_text()
    refs = "".join(f"&#{n};plugins: [evil.py]" for n in (10, 13, 133, 8232, 8233))
    text = text.replace('interfaceFunctionName="GAINBLK"',
                        f'interfaceFunctionName="GAINBLK" value="k{refs}"', 1)
    text = text.replace('title="context"', f'title="t{refs}"')
    f = tmp_path / "refs.xcos"
    f.write_text(text)
    _no_plugin_anywhere(tmp_path, f, mark, capsys)
    assert main(["import", str(f), "--out", str(tmp_path / "o.yaml")]) == 0
    doc = load_yaml((tmp_path / "o.yaml").read_text(), "o.yaml")
    assert doc["title"].startswith("t\nplugins: [evil.py]\rplugins")      # kept, as data


@pytest.mark.parametrize("name", ["a\nplugins: [evil.py]\n.xcos", "a\x85plugins: [evil.py].xcos",
                                  "a\u2028plugins: [evil.py].zcos", "evil.py:Boom.zcos",
                                  "x # y: {z.zcos"])
def test_a_hostile_file_name_adds_no_yaml(tmp_path, capsys, name):
    mark = _trap(tmp_path)
    ext = name.rsplit(".", 1)[1]
    f = tmp_path / name
    shutil.copy(SHARED / f"superblock.{ext}", f)         # a superblock: a subsystem file
    _no_plugin_anywhere(tmp_path, f, mark, capsys)
    out = tmp_path / "out"
    assert sorted(p.name for p in out.glob("*.yaml")) == ["m.super_f1.yaml", "m.yaml"]


def test_a_subsystem_named_after_the_file_cannot_name_a_python_class(tmp_path, capsys):
    """`blocksim run evil.py:Boom.zcos` names its superblock's in-memory file without the
    ':' that would make `type:` a class in evil.py."""
    mark = _trap(tmp_path)
    f = tmp_path / "evil.py:Boom.zcos"
    shutil.copy(SHARED / "superblock.zcos", f)
    assert main(["run", str(f), "--out", str(tmp_path / "r")]) == 0
    assert not mark.exists()


@pytest.mark.parametrize("context", [
    ["a=2 // \nplugins: [evil.py]", "w=3"], ["a=2\x85plugins: [evil.py]", "w=3"],
    ["a=2; w=3 // \u2028plugins: [evil.py]"], ["a=2", "w=3", "plugins=1"],
    ["a=2", "w=3\rplugins: [evil.py]"]])
def test_hostile_context_text_adds_no_yaml(tmp_path, capsys, context):
    mark = _trap(tmp_path)
    f = tmp_path / "ctx.xcos"
    _edit(SHARED / "context.xcos", f, context=context)
    _no_plugin_anywhere(tmp_path, f, mark, capsys)


@pytest.mark.parametrize("exprs", ["2\nplugins: [evil.py]", "a\u2028plugins: [evil.py]",
                                   "[1 2]\x85plugins:", "'\nplugins: [evil.py]'", "a // \n b"])
def test_a_hostile_parameter_string_adds_no_yaml(tmp_path, capsys, exprs):
    mark = _trap(tmp_path)
    f = tmp_path / "par.xcos"
    _edit(SHARED / "context.xcos", f, exprs=exprs)
    _no_plugin_anywhere(tmp_path, f, mark, capsys)


@pytest.mark.parametrize("attr", ["finalIntegrationTime", "integratorRelativeTolerance",
                                  "integratorAbsoluteTolerance", "toleranceOnTime",
                                  "maximumStepSize", "maxIntegrationTimeInterval",
                                  "realTimeScaling", "solver"])
@pytest.mark.parametrize("value", ["abc", "1e", "", "1.0.0", "0x10"])
def test_an_unreadable_diagram_attribute_is_an_error_naming_it(tmp_path, capsys, attr, value):
    f = tmp_path / "attr.xcos"
    _edit(SHARED / "context.xcos", f, attrs={attr: value})
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert attr in err and "attr.xcos" in err and "Traceback" not in err


@pytest.mark.parametrize("attr, value", [("finalIntegrationTime", "-1"),
                                         ("finalIntegrationTime", "0"),
                                         ("finalIntegrationTime", "NaN"),
                                         ("integratorRelativeTolerance", "-1e-6"),
                                         ("maximumStepSize", "Infinity")])
def test_an_impossible_diagram_attribute_is_an_error_naming_it(tmp_path, capsys, attr, value):
    f = tmp_path / "attr.xcos"
    _edit(SHARED / "context.xcos", f, attrs={attr: value})
    assert main(["validate", str(f)]) == 2
    assert attr in capsys.readouterr().err


def test_java_number_forms_of_the_attributes_are_read(tmp_path):
    f = tmp_path / "attr.xcos"
    _edit(SHARED / "context.xcos", f, attrs={"finalIntegrationTime": "2.0E0",
                                             "integratorRelativeTolerance": "1.0E-8"})
    doc = load_yaml(import_file(f).main, "m")
    assert doc["solver"]["final_time"] == 2 and doc["solver"]["rtol"] == 1e-8


# ---- the emitter itself --------------------------------------------------------------------
@pytest.mark.parametrize("text", ["a\nb", "\x85", "\u2028\u2029", "\r", "x: y", "- a", "#",
                                  "'", '"', "\\", "on", "true", "null", "1e-4", "é", "😀",
                                  "a -> b", "{a}", "&x", "*y", "!t", "%p", "@", "`"])
def test_every_string_reads_back_as_itself(text):
    doc = {"title": text, "blocks": {"b": yamltext.Commented(yamltext.Flow(type=text),
                                                            above=text, after=text)},
           "links": yamltext.Block([text])}
    out = yamltext.dump(doc, [text])
    assert all(0x20 <= ord(c) <= 0x7E for c in out.replace("\n", ""))
    back = load_yaml(out, "x")
    assert back == {"title": text, "blocks": {"b": {"type": text}}, "links": [text]}


def test_a_text_that_would_not_read_back_is_refused(monkeypatch):
    """The read-back check catches an emitter that writes a string raw."""
    monkeypatch.setattr(yamltext, "_quoted", lambda s: s)
    for bad in ("'q'", "1e-4", "[1]", "a: b"):
        with pytest.raises(yamltext.EmitError):
            yamltext.dump({"title": bad})

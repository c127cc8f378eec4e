"""Xcos files (written by Scilab 6.1.1's own Xcos code) imported and run: the shared files of
tests/xcos_files/shared (copied from ../shared/xcos-files, README there) and the reading's
safety limits."""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.cli import main
from blocksim.engine.errors import DiagramError
from blocksim.engine.xcos import import_file, load_xcos
from blocksim.engine.xcos import scilab
from blocksim.engine.xcos.javaser import JavaStreamError, read_stream

SHARED = Path(__file__).parent / "xcos_files" / "shared"


def _run(path):
    r = blocksim.run(load_xcos(path))
    exp = np.loadtxt(str(path).rsplit(".", 1)[0] + ".expected.csv", delimiter=",", skiprows=1)
    y = np.asarray(r["Y"]).reshape(len(r.t), -1)
    return r.t, y, exp


@pytest.mark.parametrize("ext", ["xcos", "zcos"])
def test_the_skeleton_reproduces_xcos(ext):
    t, y, exp = _run(SHARED / f"skeleton.{ext}")
    assert np.array_equal(t, exp[:, 0])                    # event times: exact
    assert np.abs(y[:, 0] - exp[:, 1]).max() < 1e-13        # measured 3.4e-15
    T = 0.01
    assert np.all(y[t < T - 1e-12, 0] == 0.0)


@pytest.mark.parametrize("ext", ["xcos", "zcos"])
def test_the_superblock_reproduces_xcos_and_the_closed_form(ext):
    t, y, exp = _run(SHARED / f"superblock.{ext}")
    assert np.array_equal(t, exp[:, 0])
    assert np.abs(y[:, 0] - exp[:, 1]).max() < 1e-8         # Xcos is 6.6e-9 from 1 - exp(-2t)
    assert np.abs(y[:, 0] - (1 - np.exp(-2 * t))).max() < 1e-9


@pytest.mark.parametrize("ext", ["xcos", "zcos"])
def test_the_context_file_reproduces_xcos_and_the_closed_form(ext):
    t, y, exp = _run(SHARED / f"context.{ext}")
    assert np.array_equal(t, exp[:, 0])
    assert np.array_equal(y[:, 0], exp[:, 1]) or np.abs(y[:, 0] - exp[:, 1]).max() < 1e-14
    assert np.abs(y[:, 1] - exp[:, 2]).max() < 3e-8          # Xcos is 2.3e-8 from the exact
    assert np.abs(y[:, 1] + 2 / 3 * np.cos(3 * t)).max() < 3e-9     # measured 1.05e-9


def test_the_context_stays_a_context_and_can_be_set():
    d = load_xcos(SHARED / "context.zcos")
    assert dict(d.context) == {"a": 2, "w": 3}
    r = blocksim.run(d, set={"a": 1})
    assert np.abs(np.asarray(r["Y"])[:, 0] - np.sin(3 * r.t)).max() < 1e-12


def test_import_writes_yaml_that_runs_the_same(tmp_path, capsys):
    out = tmp_path / "sb.yaml"
    assert main(["import", str(SHARED / "superblock.zcos"), "--out", str(out)]) == 0
    text = out.read_text()
    assert "# Xcos SUMMATION" in text and "type: sb.super_f1.yaml" in text
    assert (tmp_path / "sb.super_f1.yaml").exists()
    r = blocksim.run(str(out))
    t, y, exp = _run(SHARED / "superblock.zcos")
    assert np.array_equal(np.asarray(r["Y"]), y[:, 0])
    assert "semantics: xcos" in capsys.readouterr().out
    assert "semantics: xcos" in text and blocksim.load(str(out)).solver["semantics"] == "xcos"


def test_import_without_out_prints_the_diagram(capsys):
    assert main(["import", str(SHARED / "context.xcos")]) == 0
    text = capsys.readouterr().out
    assert "context:" in text and "a: 2" in text and 'initial: "-a / w"' in text
    assert main(["import", str(SHARED / "superblock.xcos")]) == 2     # needs --out
    assert "--out" in capsys.readouterr().err


def test_run_and_validate_accept_xcos_files(tmp_path, capsys):
    assert main(["validate", str(SHARED / "skeleton.zcos")]) == 0
    assert main(["run", str(SHARED / "context.zcos"), "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "signals.csv").exists()


# ---- bad input: one line naming the file and the block ------------------------------------
def _rezip(src: Path, dst: Path, edit):
    with zipfile.ZipFile(src) as z:
        members = {n: z.read(n) for n in z.namelist()}
    members["content.xml"] = edit(members["content.xml"].decode()).encode()
    with zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as z:
        for n, b in members.items():
            z.writestr(n, b)


def test_an_unmapped_block_is_listed_with_its_path_and_nothing_is_imported(tmp_path, capsys):
    bad = tmp_path / "bad.zcos"
    _rezip(SHARED / "superblock.zcos", bad,
           lambda s: s.replace('interfaceFunctionName="GAINBLK"', 'interfaceFunctionName="PDE"')
           .replace('interfaceFunctionName="CONST_m"', 'interfaceFunctionName="TBX_FOO"'))
    with pytest.raises(DiagramError) as exc:
        import_file(bad)
    msgs = [str(p) for p in exc.value.problems]
    # an Xcos block without a mapping yet; a block that is not Xcos's (a toolbox's)
    assert any("super_f1/" in m and "(PDE)" in m and "no blocksim mapping" in m for m in msgs)
    assert any("(TBX_FOO)" in m and "a toolbox's block" in m for m in msgs)
    assert exc.value.xcos_refusals == {"code"} and exc.value.xcos_unmapped == ["PDE"]
    assert main(["run", str(bad), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "bad.zcos" in err
    assert not (tmp_path / "r").exists()


def test_a_document_type_declaration_is_refused(tmp_path):
    bad = tmp_path / "lol.xcos"
    bad.write_text('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><XcosDiagram/>')
    with pytest.raises(DiagramError, match="entit"):
        import_file(bad)


def test_a_zip_bomb_stops_at_the_cap(tmp_path):
    bomb = tmp_path / "bomb.zcos"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("content.xml", b"<" + b" " * (50 * 1024 * 1024))
    with pytest.raises(DiagramError, match="zip bomb"):
        import_file(bomb)


def test_not_a_zip_and_not_xml_are_one_clear_error(tmp_path, capsys):
    (tmp_path / "x.zcos").write_bytes(b"hello")
    (tmp_path / "y.xcos").write_bytes(b"<XcosDiagram><unclosed></XcosDiagram>")
    for f in ("x.zcos", "y.xcos"):
        assert main(["validate", str(tmp_path / f)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f in err, err


def test_a_truncated_dictionary_is_an_error_not_a_crash():
    with zipfile.ZipFile(SHARED / "context.zcos") as z:
        ser = z.read("dictionary/dictionary.ser")
    for n in (3, 10, len(ser) // 2, len(ser) - 1):
        with pytest.raises(JavaStreamError):
            from blocksim.engine.xcos.javaser import scilab_value
            scilab_value(read_stream(ser[:n]))


# ---- the Scilab translation -----------------------------------------------------------------
@pytest.mark.parametrize("text, value", [
    ("2*%pi*5", "2 * pi * 5"), ("[1;-1]", [1, -1]), ("[0 1; -2 -3]", [[0, 1], [-2, -3]]),
    ("[-1 -2]", [-1, -2]), ("[1 -2+3]", [1, "-2 + 3"]), ("-a/w", "-a / w"), ("1e-3", 0.001),
    ("u1^2+0.5*u2", "u1 ** 2 + 0.5 * u2"), ("(u1>0)&(u2~=1)", "u1 > 0 and u2 != 1"),
    ("2^-1", "2 ** (-1)"), ("a.*b./c", "a * b / c"), ("%e", "e"), ("1.5d2", 150),
])
def test_scilab_text_is_translated(text, value):
    assert scilab.to_value(text) == value


def test_the_translation_means_what_scilab_means():
    from blocksim.engine.diagram.expr import evaluate
    # Scilab: -2^2 = -4, 2^3^2 = 64 (left associative), 1-2-3 = -4
    for text, want in (("-2^2", -4), ("2^3^2", 64), ("1-2-3", -4), ("2*3/4*5", 7.5),
                       ("~(1>2)", 1)):
        assert float(evaluate(scilab.to_text(scilab.parse(text)))) == want, text


@pytest.mark.parametrize("text", ["disp(1)", "a'", "1:3", "'str'", "x(1)=2", "[1 2; 3]",
                                  "(" * 200 + "1" + ")" * 200])
def test_what_is_not_translated_is_an_error(text):
    with pytest.raises(scilab.ScilabSyntaxError):
        scilab.to_value(text)


def test_a_context_script_becomes_entries():
    assert scilab.context_entries(["a=2; w=3 // rad/s", "", "v = [1, 2]", "k=2*%pi"]) == \
        [("a", 2), ("w", 3), ("v", [1, 2]), ("k", "2 * pi")]
    with pytest.raises(scilab.ScilabSyntaxError):
        scilab.context_entries(["if a then b=1; end"])


def test_draw_and_sweep_accept_xcos_files(tmp_path, capsys):
    assert main(["draw", str(SHARED / "superblock.zcos"), "--out", str(tmp_path / "d.png")]) == 0
    assert (tmp_path / "d.png").stat().st_size > 0
    assert main(["sweep", str(SHARED / "context.zcos"), "--grid", "a=1,2", "--workers", "1",
                 "--out", str(tmp_path / "sw")]) == 0
    assert "2/2 runs done (2 ok, 0 failed)" in capsys.readouterr().out


def test_run_semantics_option_overrides_the_imports_xcos(tmp_path, capsys):
    """`blocksim run FILE.zcos` runs under semantics: xcos and says so; --semantics exact runs
    blocksim's: the variable delay's output at the ticks differs by the delay step, 0.01."""
    import csv as _csv
    f = Path(__file__).parent / "xcos_files" / "vardelay_events.zcos"
    cols = {}
    for sem in ("xcos", "exact"):
        out = tmp_path / sem
        assert main(["run", str(f), "--semantics", sem, "--out", str(out)]) == 0
        with open(out / "signals.csv") as fh:
            rows = list(_csv.reader(fh))
        cols[sem] = np.array([float(r[1]) for r in rows[2:]])
    assert "semantics: xcos" in capsys.readouterr().err
    assert np.allclose(cols["xcos"] - cols["exact"], 0.01, atol=1e-12)

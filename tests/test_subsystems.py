"""Subsystems (masked superblocks in YAML): interface, parameter binding, scoped names,
nesting, the library search path, flattening, and problems that name both files."""
from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.errors import DiagramError
from blocksim.engine.compile.subsystems import builtin_library

ROOT = Path(__file__).resolve().parents[1]


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(textwrap.dedent(text).lstrip())
    return p


def problems_of(path, **kw):
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(str(path), **kw)
    return exc.value.problems


SCALE = """
    blocksim: 1
    title: y = k u, and its double
    subsystem:
      doc: a gain with a parameter
      parameters:
        k: {default: 2, doc: the gain}
        twice: 2*k             # a default may use the other parameters
      inputs: {u: {to: [g.u, g2.u], doc: input}}
      outputs: {y: g.y, y2: {from: g2.y, doc: twice the gain}}
    context: {kk: twice}       # the subsystem's own context sees its parameters
    blocks:
      g:  {type: gain, gain: k}
      g2: {type: gain, gain: kk}
    record: {signals: {own: g.y}}
    """


def test_subsystem_ports_parameters_and_scoped_records(tmp_path):
    write(tmp_path, "scale.yaml", SCALE)
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        context: {a: 3}
        blocks:
          src: {type: constant, value: 1.5}
          s:   {type: scale.yaml, k: a + 1}
          d:   {type: scale.yaml}
        links:
          - src.y -> s.u, d.u
        record:
          signals: {y: s.y, y2: s.y2, inner: s.g2.y, dy: d}
        """)
    with pytest.raises(DiagramError) as exc:     # d has two outputs: 'd' alone is ambiguous
        blocksim.compile(str(top))
    (p,) = exc.value.problems
    assert p.where.line == 10 and "several output ports (y, y2): write d.<port>" in p.message
    top.write_text(top.read_text().replace("dy: d}", "dy: d.y}"))
    m = blocksim.compile(str(top))
    # only leaf blocks, named with their path
    assert [cb.name for cb in m.blocks] == ["src", "s.g", "s.g2", "d.g", "d.g2"]
    r = blocksim.run(m, final_time=1)
    assert r["y"][-1] == 1.5 * 4
    assert r["y2"][-1] == 1.5 * 8 and r["inner"][-1] == 1.5 * 8
    assert r["dy"][-1] == 1.5 * 2                  # defaults
    # the subsystem's own recorded signals, under scoped names
    assert r["s.own"][-1] == 1.5 * 4 and r["d.own"][-1] == 1.5 * 2
    assert {s.name: s.ref for s in m.record}["inner"] == "s.g2.y"


def test_three_levels_deep(tmp_path):
    write(tmp_path, "lib/c.yaml", """
        blocksim: 1
        subsystem:
          parameters: {k: 1}
          inputs: {u: g.u}
          outputs: {y: g.y}
        blocks:
          g: {type: gain, gain: k}
        record: {signals: {F: g.y}}
        """)
    write(tmp_path, "lib/b.yaml", """
        blocksim: 1
        subsystem:
          parameters: {k: 1}
          inputs: {u: inner.u}
          outputs: {y: inner.y}
        blocks:
          inner: {type: c, k: 2*k}        # by name, from the search path
        """)
    write(tmp_path, "a.yaml", """
        blocksim: 1
        library: [lib]
        subsystem:
          parameters: {k: 1}
          inputs: {u: mid.u}
          outputs: {y: mid.y}
        blocks:
          mid: {type: b, k: k + 1}
        """)
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        blocks:
          src:  {type: constant, value: 1}
          tissue: {type: a.yaml, k: 3}
        links: [src.y -> tissue.u]
        record: {signals: {y: tissue.y, deep: tissue.mid.inner.g.y}}
        """)
    m = blocksim.compile(str(top))
    assert [cb.name for cb in m.blocks] == ["src", "tissue.mid.inner.g"]
    r = blocksim.run(m, final_time=1)
    assert r["y"][-1] == 2 * (3 + 1)
    assert r["deep"][-1] == 8
    assert r["tissue.mid.inner.F"][-1] == 8       # the innermost file's record, scoped


def test_errors_inside_a_subsystem_name_both_files(tmp_path):
    write(tmp_path, "inner.yaml", """
        blocksim: 1
        subsystem:
          parameters: {k: 2}
          inputs: {u: g.u}
          outputs: {y: g.y}
        blocks:
          g: {type: gain, gain: k*kk}
        """)
    write(tmp_path, "mid.yaml", """
        blocksim: 1
        subsystem:
          inputs: {u: law.u}
          outputs: {y: law.y}
        blocks:
          law: {type: inner.yaml}
        """)
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        blocks:
          s: sine
          t: {type: mid.yaml}
        links: [s.y -> t.u]
        """)
    (p,) = problems_of(top)
    inner, mid = str(tmp_path / "inner.yaml"), str(tmp_path / "mid.yaml")
    assert p.where.file.endswith("inner.yaml") and p.where.line == 7
    assert p.where.block == "t.law.g"
    assert "unknown name 'kk'" in p.message
    assert p.message.endswith(
        f"(in subsystem 't.law' ({_shown(inner)}:7) used at {_shown(mid)}:6, "
        f"in subsystem 't' ({_shown(mid)}:6) used at {top}:4)")


def _shown(path):
    import os
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def test_problems_at_the_use(tmp_path):
    write(tmp_path, "sub.yaml", SCALE)
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        blocks:
          src: {type: constant, value: 1}
          a: {type: sub.yaml, kay: 3}
          b: {type: sub.yaml}
          c: {type: nowhere.yaml}
          d: {type: no_such_law}
        links:
          - src.y -> a.u, b.w
          - b.yy -> c.u
        """)
    msgs = {(p.where.line, p.message.split(";")[0]) for p in problems_of(top)}
    assert (4, "unknown parameter 'kay' for subsystem 'sub.yaml' (did you mean 'k'?)") in msgs
    assert any("cannot read the file" in m and f"used at {top}:6)" in m for _, m in msgs)
    assert (7, "unknown block type 'no_such_law'") in msgs
    assert any(line == 9 and m.startswith("no input port 'w' on subsystem 'b'")
               for line, m in msgs)
    assert any(line == 10 and m.startswith("no output port 'yy' on subsystem 'b'")
               for line, m in msgs)
    # b.u is not driven (the link named b.w): one message at the use, naming the port
    assert (5, "input 'u' of subsystem 'b' is not connected (add a link '... -> b.u')") in msgs


def test_missing_required_parameter_and_circular_files(tmp_path):
    write(tmp_path, "req.yaml", """
        blocksim: 1
        subsystem:
          parameters: {k: {doc: the gain}}
          inputs: {u: g.u}
          outputs: {y: g.y}
        blocks: {g: {type: gain, gain: k}}
        """)
    write(tmp_path, "loop.yaml", """
        blocksim: 1
        subsystem: {inputs: {u: me.u}, outputs: {y: me.y}}
        blocks: {me: {type: loop.yaml}}
        """)
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        blocks:
          src: {type: constant, value: 1}
          r: {type: req.yaml}
          l: {type: loop.yaml}
        links: [src.y -> r.u, src.y -> l.u]
        """)
    msgs = [str(p) for p in problems_of(top)]
    assert any("top.yaml:4: block 'r': missing parameter 'k' of subsystem 'req.yaml' "
               "(the gain)" in m for m in msgs)
    assert any("subsystem files use each other in a circle: " in m and "loop.yaml -> " in m
               for m in msgs)


def test_a_diagram_without_subsystem_section_is_not_a_block(tmp_path):
    top = write(tmp_path, "top.yaml", f"""
        blocksim: 1
        blocks:
          x: {{type: {ROOT / 'diagrams' / 'skeleton.yaml'}}}
        """)
    (p,) = problems_of(top)
    assert "is a diagram, not a subsystem: add a 'subsystem:' section" in p.message


def test_builtin_library_loads_by_name(tmp_path):
    assert (Path(builtin_library()) / "stribeck.yaml").is_file()
    top = write(tmp_path, "top.yaml", """
        blocksim: 1
        blocks:
          w: {type: constant, value: 100}
          cv: {type: coulomb_viscous, Fc: 3, Fv: 10, nu: 0.1, S: 0.05}
          st: {type: stribeck}
        links: [w.y -> cv.qd, w.y -> st.qd]
        record: {signals: {F: cv.F, Fst: st.F, Q: cv.Q}}
        """)
    r = blocksim.run(str(top), final_time=0.1)
    v = 0.1 * 0.05 * 100
    assert r["F"][-1] == pytest.approx(-(3 + 10 * v), rel=1e-14)
    assert r["Q"][-1] == pytest.approx(-(3 + 10 * v) * 0.005, rel=1e-14)
    assert r["Fst"][-1] == pytest.approx(-(1 + 0.5 * np.exp(-(v / 1e-3) ** 2) + 0.4 * v))


def test_library_search_path_and_environment(tmp_path, monkeypatch):
    write(tmp_path, "mylib/friction/twice.yaml", """
        blocksim: 1
        subsystem: {inputs: {u: g.u}, outputs: {y: g.y}}
        blocks: {g: {type: gain, gain: 2}}
        """)
    text = """
        blocksim: 1
        {lib}
        blocks:
          c: {{type: constant, value: 1}}
          t: {{type: friction/twice}}
        links: [c.y -> t.u]
        record: {{signals: {{y: t.y}}}}
        """
    top = write(tmp_path / "d", "top.yaml", text.format(lib="library: [../mylib]"))
    assert blocksim.run(str(top), final_time=1)["y"][-1] == 2
    top2 = write(tmp_path / "d", "top2.yaml", text.format(lib=""))
    (p,) = problems_of(top2)
    assert "unknown block type 'friction/twice'" in p.message
    monkeypatch.setenv("BLOCKSIM_PATH", str(tmp_path / "mylib"))
    assert blocksim.run(str(top2), final_time=1)["y"][-1] == 2


def test_flattened_equals_hand_written(tmp_path):
    """No run-time cost: a subsystem gives exactly what the same blocks written inline give."""
    write(tmp_path, "sub.yaml", """
        blocksim: 1
        subsystem:
          parameters: {a: 1}
          inputs: {u: s.u2}
          outputs: {x: i.y}
        blocks:
          g: {type: gain, gain: -a}
          s: {type: sum, signs: "++"}
          i: integrator
        links: [i.y -> g.u, g.y -> s.u1, s.y -> i.u]
        """)
    tail = """
        solver: {rtol: 1e-9, atol: 1e-12, final_time: 2}
        record: {every: 0.1, signals: {x: %s}}
        """
    sub = write(tmp_path, "sub_top.yaml", """
        blocksim: 1
        blocks:
          w: {type: sine, frequency: 3}
          f: {type: sub.yaml, a: 2}
        links: [w.y -> f.u]
        """ + tail % "f.x")
    inline = write(tmp_path, "inline.yaml", """
        blocksim: 1
        blocks:
          w: {type: sine, frequency: 3}
          g: {type: gain, gain: -2}
          s: {type: sum, signs: "++"}
          i: integrator
        links: [w.y -> s.u2, i.y -> g.u, g.y -> s.u1, s.y -> i.u]
        """ + tail % "i.y")
    a, b = blocksim.run(str(sub)), blocksim.run(str(inline))
    assert np.array_equal(a["x"], b["x"])
    assert a.stats.rhs_evaluations == b.stats.rhs_evaluations


def test_subsystem_on_its_own_and_immutable(tmp_path, capsys):
    p = ROOT / "blocks" / "library" / "stribeck.yaml"
    code = cli.main(["validate", str(p)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out.startswith("ok:")
    d = blocksim.load(str(p))
    assert [q.name for q in d.subsystem.parameters] == ["Fc", "Fs", "vs", "Fv", "nu", "S"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.subsystem.doc = "x"            # type: ignore[misc]
    # its parameters can be set like context entries when it runs alone
    r = blocksim.run(str(p), set={"Fc": 2}, final_time=0.1)
    assert r is not None


def test_blocks_lists_library_subsystems(capsys):
    assert cli.main(["blocks", "coulomb_viscous"]) == 0
    out, _ = capsys.readouterr()
    assert "Coulomb + viscous friction" in out and "Fc" in out and "qd" in out


def test_bad_subsystem_section(tmp_path):
    top = write(tmp_path, "bad.yaml", """
        blocksim: 1
        subsystem:
          paramters: {k: 1}
          inputs: {u: 3}
          outputs: {y: [a.y, b.y]}
        blocks: {}
        """)
    msgs = [p.message for p in problems_of(top)]
    assert any(m.startswith("unknown subsystem setting 'paramters' (did you mean "
                            "'parameters'?)") for m in msgs)
    assert any("port 'u': 3 is not an inner port" in m for m in msgs)
    assert any("output port 'y' must name exactly one inner output" in m for m in msgs)

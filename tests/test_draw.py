"""``blocksim draw`` (engine/output/draw.py): links routed by Graphviz's dot around the boxes,
parameters and signs on the blocks, unused ports quiet, broken diagrams drawn with their
problems marked; without dot, the built-in layout and one line saying so."""
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.cli import main as cli_main
from blocksim.engine.output import draw

ROOT = Path(__file__).resolve().parents[1]
MOTOR = ROOT / "diagrams" / "examples" / "dc_motor_speed_pi.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
needs_dot = pytest.mark.skipif(draw.dot_program() is None,
                               reason="Graphviz's dot is not installed (apt-get install graphviz)")

LOOP = """
blocksim: 1
blocks:
  ref:  {type: step, time: 0, after: 1}
  err:  {type: sum, signs: "+-"}
  clk:  {type: clock, period: 0.01}
  pi:   {type: discrete_state_space, A: [[1]], B: [[0.01]], C: [[1]], D: 2}
  sat:  {type: saturation, upper: 12, lower: -12}
  plant: {type: transfer_function, num: [1], den: [0.1, 1]}
links:
  - ref.y -> err.u1
  - err.y -> pi.u
  - pi.y -> sat.u
  - sat.y -> err.u2, plant.u
events:
  - clk -> pi
"""


def _bezier_points(pts, n=24):
    pts = np.asarray(pts, float)
    s = np.linspace(0, 1, n)[:, None]
    out = []
    for k in range(0, len(pts) - 3, 3):
        p0, p1, p2, p3 = pts[k:k + 4]
        out.append((1 - s) ** 3 * p0 + 3 * (1 - s) ** 2 * s * p1 + 3 * (1 - s) * s ** 2 * p2
                   + s ** 3 * p3)
    return np.concatenate(out) if out else np.zeros((0, 2))


def _boxes(geo, sk):
    out = {}
    for name, rects in geo.fields.items():
        if name in sk.boxes and rects:
            r = np.array(rects)
            out[name] = (r[:, 0].min(), r[:, 1].min(), r[:, 2].max(), r[:, 3].max())
    return out


@needs_dot
@pytest.mark.parametrize("text", [MOTOR.read_text(), LOOP], ids=["motor", "loop"])
def test_every_link_is_routed_around_the_boxes_it_does_not_connect(text):
    sk = draw.sketch(blocksim.loads(text))
    geo = draw.dot_layout(sk, draw.dot_program())
    boxes = _boxes(geo, sk)
    assert set(boxes) == set(sk.boxes)
    for e, (pts, tip) in zip(sk.edges, geo.splines):
        assert len(pts) >= 4 and tip is not None
        curve = _bezier_points(pts)
        for name, (x0, y0, x1, y1) in boxes.items():
            if name in (e.src, e.dst):
                continue
            inside = ((curve[:, 0] > x0 + 1) & (curve[:, 0] < x1 - 1) &
                      (curve[:, 1] > y0 + 1) & (curve[:, 1] < y1 - 1))
            assert not inside.any(), (e.src, e.dst, "through", name)


def test_parameters_limits_periods_and_sum_signs_are_on_the_blocks():
    sk = draw.sketch(blocksim.load(MOTOR))
    b = sk.boxes
    assert b["pi"].params[:3] == ["±12", "Kp = 0.05", "Ki = 2.5 1/s"]
    assert "Ts = 0.001 s" in b["pi"].params and "anti_windup = clamping" in b["pi"].params
    assert b["clk"].params == ["period = 0.001 s"] and b["clk"].clock
    assert b["err"].port_text == {"u1": "+", "u2": "\u2212"}
    assert b["ref"].params == ["time = 0", "after = 300"]
    labels = {(e.src, e.dst): e.label for e in sk.edges}
    assert labels[("motor", "err")] == "w" and labels[("pi", "motor")] == "V"
    src = draw.dot_source(sk)
    assert "<i_0> +|<i_1> −" in src


def test_unused_event_ports_are_left_out_and_unused_data_ports_kept():
    sk = draw.sketch(blocksim.loads("""
        blocksim: 1
        blocks:
          p: {type: pulse, period: 1}
          g: {type: gain, gain: 2}
        links: [p.y -> g.u]
        """))
    used = draw._used_ports(sk)
    assert sk.boxes["p"].event_outputs == ["rise", "fall"]
    assert [k for k, _, _ in draw._fields(sk.boxes["p"], used)] == ["body", "o"]
    assert ("g", "o", "y") not in used                     # drawn, in grey
    sk = draw.sketch(blocksim.loads("""
        blocksim: 1
        blocks: {s: {type: sine}}
        record: {signals: {Y: s.y}}
        """))
    assert sk.boxes["s"].recorded == {"y": ["Y"]}
    assert draw._fields(sk.boxes["s"], set())[-1] == ("o", "y", "y \u2192 Y")
    assert "eo_" not in draw.dot_source(sk)


def test_an_algebraic_loop_is_found_from_the_declared_feedthrough_and_drawn_in_red():
    from blocksim.engine.errors import DiagramError
    d = blocksim.loads(LOOP)
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(d)
    sk = draw.sketch(d, exc.value.problems)
    assert sk.loop == {"err", "pi", "sat"}
    red = {(e.src, e.dst) for e in sk.edges if e.bad}
    assert red == {("err", "pi"), ("pi", "sat"), ("sat", "err")}
    assert any("algebraic loop" in p for p in sk.problems)
    # with D = 0 the state space is not direct feedthrough: no loop
    ok = draw.sketch(blocksim.loads(LOOP.replace("D: 2", "D: 0")))
    assert ok.loop == set() and not any(e.bad for e in ok.edges)


def test_a_broken_diagram_is_drawn_with_its_problems_and_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("""
blocksim: 1
blocks:
  src: {type: sine, frequency: 1}
  g:   {type: gain, gain: 2}
  int: {type: integrator}
  what: {type: no_such_block}
links:
  - src.y -> g.in
  - g.y -> int.u
  - int.y -> what.u
""")
    out = tmp_path / "bad.png"
    assert cli_main(["draw", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr()
    assert "no input port 'in' on gain block" in err.err and "marked in red" in err.out
    assert out.read_bytes()[:8] == PNG_MAGIC
    sk = draw.sketch(blocksim.load(bad))
    assert sk.boxes["g"].bad_ports == {"in"} and "in" in sk.boxes["g"].inputs
    assert [e.bad for e in sk.edges if e.dst == "g"] == [True]
    assert not sk.boxes["what"].built and sk.boxes["what"].inputs == ["u"]


def test_without_dot_the_builtin_layout_draws_and_says_so_in_one_line(tmp_path, capsys,
                                                                     monkeypatch):
    monkeypatch.setenv("BLOCKSIM_DOT", "")
    out = tmp_path / "m.png"
    assert cli_main(["draw", str(MOTOR), "--out", str(out)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "dot is not installed" in err[0]
    assert out.read_bytes()[:8] == PNG_MAGIC and out.stat().st_size > 10_000


@needs_dot
def test_the_papers_diagram_draws_with_dot(tmp_path, capsys):
    out = tmp_path / "mrac.png"
    assert cli_main(["draw", str(ROOT / "diagrams" / "mrac_master_slave.yaml"), "--out",
                     str(out)]) == 0
    assert capsys.readouterr().err == ""
    assert out.read_bytes()[:8] == PNG_MAGIC and out.stat().st_size > 100_000

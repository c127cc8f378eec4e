"""Bad inputs found by a QA pass: each is a clear error before anything runs (exit code 2)."""
import pytest

import blocksim
from blocksim.cli import main as cli_main
from blocksim.engine.errors import DiagramError


def compile_text(text):
    return blocksim.compile(blocksim.loads(text, path="d.yaml"))


def test_a_file_that_is_not_utf8_is_a_clear_error(tmp_path, capsys):
    p = tmp_path / "latin1.yaml"
    p.write_bytes(b"blocksim: 1\ntitle: caf\xe9\n")
    assert cli_main(["validate", str(p)]) == 2
    err = capsys.readouterr().err
    assert "not UTF-8 text (byte 0xe9" in err and "Traceback" not in err


CLOCK = """
blocksim: 1
blocks:
  c: {type: clock, period: PERIOD}
  s: {type: sine}
  h: samphold
links: [s.y -> h.u]
events: [c -> h]
solver: {final_time: FINAL}
"""


def test_a_clock_period_below_the_time_tolerance_is_refused():
    with pytest.raises(DiagramError) as exc:
        compile_text(CLOCK.replace("PERIOD", "1e-300").replace("FINAL", "1"))
    p = exc.value.problems[0]
    assert (p.where.line, p.where.block, p.where.port) == (4, "c", "out")
    assert "time tolerance" in p.message


def test_a_run_of_1e16_ticks_is_announced(capsys, tmp_path):
    m = compile_text(CLOCK.replace("PERIOD", "1e-4").replace("FINAL", "1e12"))
    assert len(m.warnings) == 1 and "1e+16 ticks" in m.warnings[0]


@pytest.mark.parametrize("value", ["1e400", ".nan", ".inf", "[1, .nan]"])
def test_non_finite_parameter_values_are_refused(value):
    with pytest.raises(DiagramError) as exc:
        compile_text(f"""
blocksim: 1
blocks:
  c: {{type: constant, value: {value}}}
  g: gain
links: [c.y -> g.u]
""")
    p = exc.value.problems[0]
    assert p.where.block == "c" and "parameter 'value'" in p.message


def test_infinite_limits_stay_allowed_where_they_mean_no_limit():
    compile_text("""
blocksim: 1
blocks:
  c: {type: constant, value: 1}
  i: {type: integrator, limits: true, upper: .inf, lower: 0}
links: [c.y -> i.u]
""")


def test_an_absurd_port_size_is_refused():
    with pytest.raises(DiagramError) as exc:
        compile_text("""
blocksim: 1
blocks:
  s: {type: signal, expr: t, size: 1e9}
  g: gain
links: [s.y -> g.u]
""")
    assert "size 1000000000" in str(exc.value)


def test_draw_to_an_unknown_picture_format(tmp_path, capsys):
    from pathlib import Path
    sk = Path(__file__).resolve().parents[1] / "diagrams" / "skeleton.yaml"
    assert cli_main(["draw", str(sk), "--out", str(tmp_path / "d.xyz")]) == 2
    err = capsys.readouterr().err
    assert "unknown picture format '.xyz'" in err and "Traceback" not in err

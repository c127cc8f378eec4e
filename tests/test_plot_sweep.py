"""``blocksim plot-sweep`` (engine/study/plot.py): the diagram's title, the metric's
expression on its axis, ``--log`` axes."""
import textwrap

import pytest

from blocksim.cli import main as cli_main
from blocksim.engine.study.design import StudyError
from blocksim.engine.study.plot import parse_log, sweep_figure

GROWTH = """
blocksim: 1
title: exponential growth
context: {a: 0.1, x0: 1.0}
blocks:
  int: {type: integrator, initial: x0}
  k:   {type: gain, gain: a}
links: [int.y -> k.u, k.y -> int.u]
solver: {method: RK4, step: 0.1, final_time: 1}
record: {signals: {x: int.y}}
"""


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("plot")
    (d / "growth.yaml").write_text(textwrap.dedent(GROWTH))
    out = d / "runs"
    code = cli_main(["sweep", str(d / "growth.yaml"), "--grid", "a=0.01:1:3:log", "--grid",
                     "x0=1,2", "--metric", "x_end=final(x)", "--metric", "x_max=max(x) / x0",
                     "--workers", "1", "--engine", "interpreted", "--out", str(out)])
    assert code == 0
    return out


def test_the_title_is_the_diagrams_and_the_axis_names_the_metrics_expression(swept):
    fig, metric = sweep_figure(swept, metric="x_max", x="a")
    assert metric == "x_max"
    assert fig._suptitle.get_text().startswith("exponential growth")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "x_max = max(x) / x0" and ax.get_xlabel() == "a"
    # a spans two decades: a log x axis by default, linear with --log none
    assert ax.get_xscale() == "log"
    assert sweep_figure(swept, metric="x_max", x="a", log="none")[0].axes[0].get_xscale() \
        == "linear"
    ax = sweep_figure(swept, metric="x_end", x="a", log="x,metric")[0].axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    heat = sweep_figure(swept, metric="x_end")[0]
    assert "exponential growth: x_end" in heat._suptitle.get_text()
    assert any(a.get_ylabel() == "x_end = final(x)" for a in heat.axes)   # the colour bar


def test_log_option_is_checked(swept, capsys, tmp_path):
    assert parse_log(None) is None and parse_log("none") == set()
    assert parse_log("x,metric") == {"x", "metric"}
    for bad in ("y", "x,none", ""):
        with pytest.raises(StudyError, match="--log"):
            parse_log(bad)
    assert cli_main(["plot-sweep", str(swept), "--log", "y"]) == 2
    assert "--log y" in capsys.readouterr().err
    assert cli_main(["plot-sweep", str(swept), "--metric", "x_end", "--x", "a", "--log",
                     "x,metric", "--out", str(tmp_path / "p.png")]) == 0
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"

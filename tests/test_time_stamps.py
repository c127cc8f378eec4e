"""Pure functions of time (``Block.pure_time``): a pass that asks again at the time a block's
outputs were last computed at reuses them (engine/compile/model.py, ``time_stamps``;
engine/native/codegen.py writes the test), and the run is the same, bit for bit, as one
that computes them every time: the same operations on the same values, so the comparisons
are exact."""
from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

import blocksim
from blocksim.engine.block.api import Block
from blocksim.engine.compile import rebind
from blocksim.engine.compile.model import STAMP_NONE, compile_diagram, time_stamps
from blocksim.engine.compile.palette import default_registry
from blocksim.engine.native import codegen
from blocksim.engine.simulate import run_interpreted, simulate_compiled

CALLS = {"pure": 0, "plain": 0}


class CountedSine(Block):
    """y = sin(t), declared a pure function of time; counts its Python calls."""

    type_name = "test_counted_sine"

    def setup(self, p):
        self.add_output("y", size=1)
        self.time_dependent = True
        self.pure_time = True

    @staticmethod
    def outputs(t, x, z, u, p, y):
        CALLS["pure"] += 1
        y.y[0] = math.sin(t)


class PlainSine(CountedSine):
    """The same, not declared pure: computed at every call of a pass."""

    type_name = "test_plain_sine"

    def setup(self, p):
        super().setup(p)
        self.pure_time = False

    @staticmethod
    def outputs(t, x, z, u, p, y):
        CALLS["plain"] += 1
        y.y[0] = math.sin(t)


class PureWithInput(Block):
    """Declares pure_time but has an input: not stamped (its outputs depend on u)."""

    type_name = "test_pure_with_input"

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("y", size=1)
        self.time_dependent = True
        self.pure_time = True

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = u.u[0] + t


def _registry():
    reg = default_registry().copy()
    for cls in (CountedSine, PlainSine, PureWithInput):
        reg.add(cls)
    return reg


def _model(kind: str, n_steps: int = 10, h: float = 0.1):
    text = textwrap.dedent(f"""
        blocksim: 1
        blocks:
          src: {{type: {kind}}}
          i:   {{type: integrator}}
        links:
          - src.y -> i.u
        solver: {{method: RK4, step: {h}, final_time: {n_steps * h}}}
        record: {{signals: {{y: src.y, x: i.y}}}}
    """).lstrip("\n")
    return compile_diagram(blocksim.loads(text, path="d.yaml"), _registry())


def test_a_pure_function_of_time_is_computed_once_per_time():
    """RK4 asks at t (stage 1: the time of the step before's stage 4), t + h/2 twice and
    t + h: a pure source is computed twice a step (and once at the start), the same source
    not declared pure at every call: 4 a step and the passes at the recorded samples."""
    n = 10
    models = _model("test_counted_sine", n), _model("test_plain_sine", n)
    CALLS.update(pure=0, plain=0)       # (the compile step called them once: checks.py)
    pure = run_interpreted(models[0])
    plain = run_interpreted(models[1])
    assert pure.status == plain.status == "ok"
    assert CALLS["pure"] == 1 + 2 * n
    assert CALLS["plain"] >= 4 * n + n
    np.testing.assert_array_equal(pure.t, plain.t)
    for k in ("y", "x"):
        np.testing.assert_array_equal(pure[k], plain[k])
    # the integral of sin: RK4's error at h = 0.1 over 1 s is ~1e-7
    assert abs(pure["x"][-1] - (1 - math.cos(1.0))) < 1e-6


def test_which_blocks_are_stamped():
    m = _model("test_counted_sine")
    assert time_stamps(m) == {m.by_name["src"]: m.n_sig}
    sig = rebind.initial_signals(m)
    assert sig.size == m.n_sig + 1 and sig[m.n_sig] == STAMP_NONE
    assert time_stamps(_model("test_plain_sine")) == {}
    text = textwrap.dedent("""
        blocksim: 1
        blocks:
          c: {type: constant, value: 1}
          p: {type: test_pure_with_input}
        links:
          - c.y -> p.u
        solver: {method: RK4, step: 0.1, final_time: 1}
    """).lstrip("\n")
    assert time_stamps(compile_diagram(blocksim.loads(text, path="d.yaml"), _registry())) == {}
    # the paper's diagram: the nominal trajectory's three signal blocks
    paper = blocksim.compile("diagrams/mrac_master_slave.yaml")
    names = {paper.blocks[b].name for b in time_stamps(paper)}
    assert names == {"qN", "qdN", "qddN"}
    src = codegen.generate(paper).source
    for b, s in time_stamps(paper).items():
        assert f"    if sig[{s}] != t:" in src and f"sig[{s}] = t" in src


@pytest.mark.parametrize("method", ["RK4", "auto"])
@pytest.mark.slow
def test_the_papers_run_is_the_same_without_stamps(method, monkeypatch):
    """Compiled, with the stamps and with every block computed at every call (a structure
    of its own: its glue is compiled once and cached)."""
    kw = dict(set={"final_time": "0.5", "dt": "1e-3"},
              solver={"method": method, "rtol": 1e-8, "atol": 1e-8})
    with_stamps = simulate_compiled(blocksim.compile("diagrams/mrac_master_slave.yaml", **kw))
    monkeypatch.setattr(codegen, "time_stamps", lambda m: {})
    monkeypatch.setattr(rebind, "time_stamps", lambda m: {})
    m = blocksim.compile("diagrams/mrac_master_slave.yaml", **kw)
    assert "!= t:" not in codegen.generate(m).source
    without = simulate_compiled(m)
    assert with_stamps.status == without.status == "ok"
    assert with_stamps.stats.rhs_evaluations == without.stats.rhs_evaluations
    np.testing.assert_array_equal(with_stamps.t, without.t)
    for k in with_stamps.signals:
        np.testing.assert_array_equal(with_stamps[k], without[k], err_msg=k)

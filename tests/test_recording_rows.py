"""The recording's layout (engine/run/abi.py, ``Recording``): one row per recorded entry, so
that a run's signals are handed out as views of the buffer the loop wrote, without a copy
(engine/simulate.py, ``recorded``); and a built block's layout and functions computed once
(engine/block/records.py, ``freeze``)."""
from __future__ import annotations

import textwrap

import numpy as np
import pytest

import blocksim
from blocksim.engine.block.api import Block
from blocksim.engine.block.records import functions_of, layout
from blocksim.engine.compile.model import compile_diagram
from blocksim.engine.compile.palette import default_registry
from blocksim.engine.native import codegen
from blocksim.engine.simulate import run_interpreted, simulate_compiled


def test_the_papers_signals_are_rows_of_one_buffer_in_their_places():
    """Each signal of size 1 is a contiguous view of the one recording buffer, and the right
    one: the nominal trajectory against its formula at the recorded times (numpy's sin and
    cos against libm's: within a few ulps of |q| <= 10), the master's q^M against q^S's
    neighbour rows (they differ), every row against the interpreted run of the same loop
    (numba's code contracts some products into FMAs: rounding apart, 1e-10 of each signal's
    scale, where a row in another's place is off by its whole size)."""
    m = blocksim.compile("diagrams/mrac_master_slave.yaml",
                         set={"dt": "1e-3", "final_time": "0.5"})
    res = simulate_compiled(m)
    assert res.status == "ok"
    n = res.t.size
    assert n == 501
    c = m.context
    owner = res["qS"].base
    assert owner is not None
    for name in ("qN", "qM", "qS", "qdM", "qdS", "qddM", "qdd_des", "qdd_req", "qddS", "Qe",
                 "U", "Q_ext", "Q_ext_model"):
        v = res[name]
        assert v.shape == (n,) and v.flags.c_contiguous
        assert v.base is owner                      # (a view: nothing copied)
    A, w = float(c["qN_amp"]), float(c["qN_omega"])
    np.testing.assert_allclose(res["qN"], A * np.sin(w * res.t), rtol=0, atol=1e-13)
    assert np.abs(res["qM"] - res["qS"]).max() > 1e-6
    ref = run_interpreted(m)
    for name in res.signals:
        scale = max(1.0, float(np.abs(ref[name]).max()))
        np.testing.assert_allclose(res[name], ref[name], rtol=0, atol=1e-10 * scale)


@pytest.mark.slow
def test_a_vector_signal_is_samples_by_entries_and_its_entries_are_the_scalars():
    text = textwrap.dedent("""
        blocksim: 1
        blocks:
          a:   {type: sine, amplitude: 2.0, frequency: 0.5}
          b:   {type: ramp, slope: 3.0}
          m:   {type: mux, sizes: [1, 1]}
          i:   {type: integrator, initial: [0.0, 1.0]}
        links:
          - a.y -> m.u1
          - b.y -> m.u2
          - m.y -> i.u
        solver: {method: RK4, step: 0.01, final_time: 1.0}
        record: {signals: {a: a.y, v: i.y, b: b.y, w: m.y}}
    """).lstrip("\n")
    m = blocksim.compile(blocksim.loads(text, path="v.yaml"))
    res = simulate_compiled(m)
    assert res.status == "ok"
    n = res.t.size
    assert res["v"].shape == (n, 2) and res["v"].flags.c_contiguous
    np.testing.assert_array_equal(res["w"][:, 0], res["a"])
    np.testing.assert_array_equal(res["w"][:, 1], res["b"])
    # the integrals: 4 (1 - cos(t / 2)) and 1 + 3 t^2 / 2 (RK4 at h = 0.01: ~1e-12)
    t = res.t
    np.testing.assert_allclose(res["v"][:, 0], 4 * (1 - np.cos(0.5 * t)), atol=1e-9)
    np.testing.assert_allclose(res["v"][:, 1], 1 + 1.5 * t * t, atol=1e-9)
    res["a"][:] = 0.0                                 # rows do not overlap
    assert np.abs(res["b"][1:]).min() > 0


class CountedDerived(Block):
    """y = k; counts its ``derived()`` and ``functions()`` calls."""

    type_name = "test_counted_derived"
    CALLS = {"derived": 0, "functions": 0}

    def setup(self, p):
        self.add_output("y", size=1)

    def derived(self, p):
        CountedDerived.CALLS["derived"] += 1
        return {"k": 4.0}

    def functions(self):
        CountedDerived.CALLS["functions"] += 1
        return super().functions()

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = p.k


def test_a_built_blocks_layout_and_functions_are_computed_once():
    reg = default_registry().copy()
    reg.add(CountedDerived)
    text = textwrap.dedent("""
        blocksim: 1
        blocks:
          c: {type: test_counted_derived}
          i: {type: integrator}
        links:
          - c.y -> i.u
        solver: {method: RK4, step: 0.1, final_time: 1.0}
        record: {signals: {x: i.y}}
    """).lstrip("\n")
    CountedDerived.CALLS.update(derived=0, functions=0)
    m = compile_diagram(blocksim.loads(text, path="c.yaml"), reg)
    blk = m.blocks[0].block
    assert CountedDerived.CALLS == {"derived": 1, "functions": 1}
    codegen.generate(m)
    res = run_interpreted(m)
    assert CountedDerived.CALLS == {"derived": 1, "functions": 1}
    assert layout(blk) is layout(blk) and functions_of(blk) is functions_of(blk)
    fields, P = layout(blk)
    assert [f.name for f in fields] == ["k"] and not P.flags.writeable
    np.testing.assert_allclose(res["x"][-1], 4.0, rtol=1e-14)

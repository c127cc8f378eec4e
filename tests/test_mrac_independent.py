"""The paper's diagram against an independent implementation of MODEL.md's equations.

``benchmarks/mrac.py`` holds a hand-written loop of the same equations (numba), written
without any of blocksim's blocks or scheduler: the controller at each tick (eqs. 5-8 with the
previous tick's deformed value and the response sampled at the tick), the plant and master
integrated with RK4 at h = dt. The diagram run with the same solver must give the same
trajectory: this checks the diagram's wiring, the blocks' equations and the engine's event
semantics at once.
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_mrac", ROOT / "benchmarks" / "mrac.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_diagram_equals_a_hand_written_loop_of_the_same_equations():
    bench = _bench()
    dt, tf = 1e-3, 3.0
    model = blocksim.compile(ROOT / "diagrams" / "mrac_master_slave.yaml",
                             set={"dt": repr(dt), "final_time": repr(tf)},
                             solver={"method": "RK4", "step": dt})
    c = model.context
    P = tuple(float(c[k]) for k in ("qN_amp", "qN_omega", "Lambda_M", "I_M", "C_id", "nu",
                                    "S", "R", "L", "Theta", "b", "K", "m", "g", "Aw", "Bw",
                                    "Cw", "Dw"))
    C = tuple(float(c[k]) for k in ("Lambda_S", "Kc", "Bc", "Ac", "adaptive"))
    ht, hq, hu = bench.hand_loop(int(round(tf / dt)), dt, P, C, 1)
    r = simulate(model, engine="interpreted")
    assert r.ok
    n = ht.size
    assert np.allclose(r.t[:n], ht, rtol=0, atol=1e-12)
    # q^S reaches 4.6 rad and U 138 V; the deformer's (y + 1e8)(...) - 1e8 rounds at 1.5e-8,
    # which is what remains between two correct implementations
    assert np.abs(r["qS"][:n] - hq).max() < 1e-8
    assert np.abs(r["U"][:n] - hu).max() < 1e-5
    # the comparison is sensitive: the same loop with A_c 10 % off is far from the diagram
    C_off = C[:3] + (1.1 * C[3],) + C[4:]
    _, hq_off, _ = bench.hand_loop(int(round(tf / dt)), dt, P, C_off, 1)
    assert np.abs(r["qS"][:n] - hq_off).max() > 1e-4


@pytest.mark.slow
def test_the_tight_baseline_computes_the_same_run():
    """benchmarks/mrac.py's allocation-free loop (issue 15's baseline) is the same
    computation as its first hand-written loop, not a cheaper one."""
    bench = _bench()
    dt, tf = 1e-3, 3.0
    model = blocksim.compile(ROOT / "diagrams" / "mrac_master_slave.yaml",
                             set={"dt": repr(dt), "final_time": repr(tf)})
    c = model.context
    P = tuple(float(c[k]) for k in ("qN_amp", "qN_omega", "Lambda_M", "I_M", "C_id", "nu",
                                    "S", "R", "L", "Theta", "b", "K", "m", "g", "Aw", "Bw",
                                    "Cw", "Dw"))
    C = tuple(float(c[k]) for k in ("Lambda_S", "Kc", "Bc", "Ac", "adaptive"))
    n = int(round(tf / dt))
    ht, hq, hu = bench.hand_loop(n, dt, P, C, 1)
    tt, tq, tu = np.zeros(n), np.zeros(n), np.zeros(n)
    assert bench.tight_loop(n, dt, np.array(P), np.array(C), 1, tt, tq, tu) == n
    assert np.array_equal(tt, ht)
    # the same arithmetic up to the order of a few operations (r**3 written as r*r*r)
    assert np.abs(tq - hq).max() < 1e-9 and np.abs(tu - hu).max() < 1e-6

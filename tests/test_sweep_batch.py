"""Studies run as rows (engine/study/batched.py, engine/run/batch.py): a parameter set rebound
on a compiled structure (engine/compile/rebind.py) gives the same numbers as compiling it,
so the same run, bit for bit, as each run compiled and run alone."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from blocksim.engine.compile.model import compile_diagram
from blocksim.engine.compile.rebind import Rebinder, initial_signals
from blocksim.engine.native.codegen import generate, load_module
from blocksim.engine.simulate import prepare_run
from blocksim.engine.study import SerialBackend, Study, parse_dist, parse_values, run_study
from blocksim.engine.study import worker
from blocksim.engine.study.batched import Group, _same_run
from blocksim.engine.study.runner import prepare

ROOT = Path(__file__).resolve().parents[1]
PAPER = str(ROOT / "diagrams" / "mrac_master_slave.yaml")
METRICS = (("e", "max(abs(qM - qS))"), ("e_late", "max(after(0.2, abs(qM - qS)))"),
           ("q_end", "final(qS)"))


def _study(**kw):
    sets = kw.pop("sets", (("dt", 1e-3), ("final_time", 0.3)))
    return Study(PAPER, sets=sets, metrics=kw.pop("metrics", METRICS), **kw)


@pytest.fixture
def per_run_calls(monkeypatch):
    """How many runs went the per-run way (compiled and run alone) in this process."""
    calls = []
    inner = worker.run_task

    def counted(task, payload=None):
        calls.append(task[0])
        return inner(task, payload)
    monkeypatch.setattr(worker, "run_task", counted)
    return calls


def _both(study, tmp_path, per_run_calls):
    """The study batched and each run alone (serially: the spy sees every call)."""
    a = run_study(study, tmp_path / "rows", SerialBackend(), progress=lambda *_: None,
                  engine="compiled")
    batched_alone = list(per_run_calls)
    b = run_study(study, tmp_path / "alone", SerialBackend(), progress=lambda *_: None,
                  engine="compiled", batch=False)
    return (a.table.sort_values("run").reset_index(drop=True),
            b.table.sort_values("run").reset_index(drop=True), batched_alone)


def _assert_same_metrics(a, b):
    assert list(a["run"]) == list(b["run"])
    assert list(a["status"]) == list(b["status"])
    for name, _ in METRICS:
        assert np.array_equal(a[name].to_numpy(), b[name].to_numpy(), equal_nan=True), name


@pytest.mark.slow
def test_a_grid_batched_gives_each_runs_own_metrics_to_the_bit(tmp_path, per_run_calls):
    s = _study(grid=(parse_values("Aw", "20:40:3"), parse_values("Cw", "20, 40")))
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert alone == []                        # every run went through the rows
    assert (a["status"] == "ok").all()
    _assert_same_metrics(a, b)
    assert a["e"].nunique() == len(a)         # (the parameters did change the runs)


def test_a_random_design_batched_keeps_the_same_signals_to_the_bit(tmp_path, per_run_calls):
    s = _study(dists=(parse_dist("R", "normal(1, 0.05)"), parse_dist("Cw", "uniform(25, 35)")),
               samples=5, seed=3, keep_signals=True, every=0.01)
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert alone == []
    _assert_same_metrics(a, b)
    for run in range(5):
        with np.load(tmp_path / "rows" / "signals" / f"run_{run:06d}.npz") as fa, \
                np.load(tmp_path / "alone" / "signals" / f"run_{run:06d}.npz") as fb:
            assert sorted(fa.files) == sorted(fb.files) and len(fa.files) > 3
            for k in fa.files:
                assert np.array_equal(fa[k], fb[k]), k


def test_rows_recompute_the_pure_functions_of_time(tmp_path, per_run_calls):
    """The nominal trajectory's signal blocks reuse their outputs at a repeated time (their
    stamps, tests/test_time_stamps.py): each row starts from fresh stamps, so a row with
    another amplitude has its own qN, not the row before's."""
    s = _study(grid=(parse_values("qN_amp", "10, 5, 7.5"),), keep_signals=True, every=0.01)
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert alone == []
    _assert_same_metrics(a, b)
    q = []
    for run in range(3):
        with np.load(tmp_path / "rows" / "signals" / f"run_{run:06d}.npz") as fa, \
                np.load(tmp_path / "alone" / "signals" / f"run_{run:06d}.npz") as fb:
            for k in fa.files:
                assert np.array_equal(fa[k], fb[k]), k
            q.append(fa["qN"])
    # qN = A sin(wt), the same sine in each row: 5 s against (10 s) / 2 is exact (a power of
    # two), 7.5 s against 0.75 (10 s) within two roundings (< 4.5e-16 relative) on any
    # IEEE machine; a row with the first row's stale qN would be off by 50 % and 25 %
    np.testing.assert_allclose(q[1], q[0] * 0.5, rtol=1e-15, atol=0)
    np.testing.assert_allclose(q[2], q[0] * 0.75, rtol=1e-15, atol=0)


@pytest.mark.parametrize("params", [{"Aw": 21.5, "Cw": 37.25},
                                    {"nu": 0.12, "R": 1.3, "Aw": 30.0},
                                    {"qN_amp": 7.0, "Theta": 0.02, "L": 0.45}])
@pytest.mark.slow
def test_rebound_numbers_are_the_compile_steps(params):
    """P, the states, the initial signals and every other array of the run equal those the
    compile step and the code generator give (nu and R reach several blocks; qN_amp the
    expression blocks' context values)."""
    _, payload = prepare(_study(grid=tuple(parse_values(k, str(v)) for k, v in
                                           params.items())), "compiled")
    base = compile_diagram(payload.diagram)
    rb = Rebinder(payload.diagram, base, tuple(params))
    bound = rb.bind(params)
    assert bound is not None and bound.key == rb.base_key
    plan0 = generate(base)
    g = Group(base, plan0, load_module(plan0))
    P, x0, z0, sig = g.numbers(bound)
    m = compile_diagram(payload.diagram.with_overrides(params))
    plan = generate(m)
    assert plan.key == plan0.key
    assert np.array_equal(P, plan.P) and not np.array_equal(P, plan0.P)
    assert np.array_equal(x0, m.x0) and np.array_equal(z0, m.z0)
    assert np.array_equal(sig, initial_signals(m))
    row = g.setup
    row.arrays.P[:], row.arrays.x[:], row.arrays.z[:], row.arrays.sig[:] = P, x0, z0, sig
    assert _same_run(prepare_run(m, plan), row) is None
    assert dict(bound.model.context) == dict(m.context)


def test_another_dt_is_another_structure_with_its_own_rows(tmp_path, per_run_calls):
    s = _study(sets=(("final_time", 0.3),),
               grid=(parse_values("dt", "1e-3, 2e-3"), parse_values("Aw", "25, 35")))
    _, payload = prepare(s, "compiled")
    rb = Rebinder(payload.diagram, compile_diagram(payload.diagram), ("dt", "Aw"))
    k1, k2 = (rb.bind({"dt": dt, "Aw": 25.0}).key for dt in (1e-3, 2e-3))
    assert len({rb.base_key, k1, k2}) == 3        # (the file's dt is 1e-4)
    assert rb.bind({"dt": 1e-3, "Aw": 35.0}).key == k1
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert alone == []
    _assert_same_metrics(a, b)


def test_failing_runs_in_a_chunk_are_recorded_and_the_others_go_on(tmp_path, per_run_calls):
    # R = -1: the compile step rejects it; L = 1e-6: the run's state becomes non-finite
    s = _study(grid=(parse_values("R", "-1, 1, 1.5"), parse_values("L", "1e-6, 0.5")))
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert list(a["status"]) == list(b["status"])
    assert list(a["error"].fillna("")) == list(b["error"].fillna(""))
    assert sorted(alone) == [0, 1, 2, 4]     # the failed ones, for their messages
    assert (a["status"] == "ok").sum() == 2
    assert "non-finite" in a["error"][2] and "'R'" in a["error"][0]
    _assert_same_metrics(a, b)


def test_rows_whose_buffers_grow_run_again_and_give_the_same_metrics(tmp_path, per_run_calls,
                                                                    monkeypatch):
    from blocksim.engine.native import codegen
    monkeypatch.setattr(codegen, "HIST_CAP", 16)    # the delay line's history grows
    s = _study(grid=(parse_values("Aw", "20, 30, 40"),))
    a, b, alone = _both(s, tmp_path, per_run_calls)
    assert alone == []
    _assert_same_metrics(a, b)


def test_a_study_records_only_what_its_metrics_read():
    _, payload = prepare(_study(grid=(parse_values("Aw", "20, 30"),)))
    assert [name for name, _ in payload.diagram.record] == ["qM", "qS"]
    assert not payload.diagram.figures
    _, kept = prepare(_study(grid=(parse_values("Aw", "20, 30"),), keep_signals=True))
    assert len(kept.diagram.record) == 13

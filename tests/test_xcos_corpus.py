"""A fixed sample of the Xcos files Scilab 6.1.1 ships, imported and run by blocksim and
compared with Xcos's own run of them, committed as CSVs in tests/xcos_corpus/ (written by
``python benchmarks/xcos_corpus.py --save-sample tests/xcos_corpus``: Xcos ran each file with
its sinks replaced by TOWS_c recorders, at rtol = atol = 1e-10). The files are read from the
Scilab installation (skipped, saying so, where it is not installed); Scilab itself is not
run here."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.xcos import load_xcos

HERE = Path(__file__).parent / "xcos_corpus"
SAMPLE = json.loads((HERE / "sample.json").read_text())
SCI = Path(os.environ.get("SCI", "/usr/share/scilab"))
#: a file's largest difference from Xcos, relative to each signal's scale, at most this
MATCH = 1e-6


def _shipped(rel: str) -> Path:
    for base in (SCI / "modules" / "xcos", SCI):
        if (base / rel).exists():
            return base / rel
    pytest.skip(f"Scilab's {rel} is not installed (SCI={SCI})")


def _compare(rel: str):
    ref_file = HERE / (rel.replace("/", "__").rsplit(".", 1)[0] + ".csv")
    head = ref_file.read_text().splitlines()[0].split(",")
    ref = np.loadtxt(ref_file, delimiter=",", skiprows=1, ndmin=2)
    d = load_xcos(_shipped(rel))
    tf = SAMPLE[rel]["tf"]
    r = blocksim.run(d, engine="interpreted",
                     solver={"rtol": 1e-10, "atol": 1e-10, "final_time": tf})
    cols = []
    for name in dict.fromkeys(h.split("[")[0] for h in head[1:]):
        v = np.asarray(r[name], dtype=float).reshape(len(r.t), -1)
        cols.append(v)
    got = np.hstack(cols)
    idx = np.searchsorted(r.t, ref[:, 0] - 1e-12)
    assert np.abs(r.t[idx] - ref[:, 0]).max() <= 1e-12 * max(1.0, tf), rel    # same ticks
    got = got[idx]
    scale = np.abs(ref[:, 1:]).max(axis=0)
    scale[scale == 0] = 1.0
    return np.abs(got - ref[:, 1:]) / scale, ref, got


MATCHED = [k for k in SAMPLE if "VARIABLE_DELAY" not in k]


@pytest.mark.parametrize("rel", MATCHED)
def test_a_shipped_file_runs_as_in_xcos(rel):
    err, ref, got = _compare(rel)
    assert err.max() <= MATCH, (rel, float(err.max()))


def test_the_variable_delay_example_is_one_clock_period_late_in_xcos():
    """Xcos evaluates this file's VARIABLE_DELAY before the sine that feeds it, so it stores
    the sine of the previous event (docs/semantics.md): its output is sin(1.256 (t - 2.1))
    where blocksim's is sin(1.256 (t - 2)). The MUX's first element, the sine, is the same."""
    rel = "examples/continuous_pal/en_US/VARIABLE_DELAY_en_US.zcos"
    err, ref, got = _compare(rel)
    t = ref[:, 0]
    late = t > 2.15
    assert err[:, 0].max() < 1e-12
    assert np.abs(ref[late, 2] - np.sin(1.256 * (t[late] - 2.1))).max() < 1e-9
    assert np.abs(got[late, 1] - np.sin(1.256 * (t[late] - 2.0))).max() < 1e-9


def test_a_pid_is_its_inner_diagram_and_its_derivative_is_refused_with_the_reason():
    """PID has no mapping of its own: its inner diagram (whose gains hold its dialog) is the
    subsystem, and the import names the one block in it that has none, DERIV, and why."""
    from blocksim.engine.errors import DiagramError
    from blocksim.engine.xcos import import_file
    with pytest.raises(DiagramError) as exc:
        import_file(_shipped("examples/continuous_pal/PID_1_Example.zcos"))
    msgs = [str(p) for p in exc.value.problems]
    assert len(msgs) == 1 and "'pid1/s (DERIV)'" in msgs[0], msgs
    assert "solver's previous call" in msgs[0]
    assert exc.value.xcos_unmapped == ["DERIV"]


def test_end_c_stops_the_run_at_its_time():
    """END_c_Example: END_c, activated by a clock whose first tick is at 15 s, ends the run
    there (the file's final time is 1e5 s): the last recorded tick is 14.9 s, as in Xcos."""
    rel = "examples/sinks_pal/END_c_Example.zcos"
    r = blocksim.run(load_xcos(_shipped(rel)), engine="interpreted")
    ref = np.loadtxt(HERE / "examples__sinks_pal__END_c_Example.csv", delimiter=",",
                     skiprows=1, ndmin=2)
    assert r.t[-1] == pytest.approx(14.9, abs=1e-9) and r.t[-1] < 15.0
    assert r.t[-1] == pytest.approx(ref[-1, 0], abs=1e-9)

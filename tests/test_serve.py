"""blocksim serve without a browser: the scene the page draws, the runs it is sent (rebound,
equal to a compile of the same values), the errors, a study folder, the token
(tests/test_serve_browser.py drives the page itself)."""
from __future__ import annotations

import asyncio
import json
import shutil
import struct
import textwrap
from pathlib import Path

import numpy as np
import pytest

from blocksim.engine.compile.model import compile_diagram
from blocksim.engine.diagram.reader import load
from blocksim.engine.serve.live import Live, frame
from blocksim.engine.simulate import simulate

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "diagrams" / "mrac_master_slave.yaml"
SKELETON = ROOT / "diagrams" / "skeleton.yaml"


def unframe(data: bytes):
    """The header and arrays of a frame (as the page's decode reads them)."""
    n = struct.unpack("<I", data[:4])[0]
    header = json.loads(data[4:4 + n])
    off = 4 + n + (-(4 + n)) % 8
    arrays = []
    for size in header["arrays"]:
        arrays.append(np.frombuffer(data, dtype="<f8", count=size, offset=off))
        off += 8 * size
    return header, arrays


def test_a_frame_holds_the_header_and_the_arrays_bit_for_bit():
    a = np.array([0.1, 1 / 3, np.pi, -0.0, 5e-324])
    h, (b, c) = unframe(frame({"type": "x", "k": [1, 2]}, [a, a[:2] * 3]))
    assert h["type"] == "x" and h["arrays"] == [5, 2]
    assert b.tobytes() == a.tobytes() and c.tobytes() == (a[:2] * 3).tobytes()


def test_m4_keeps_each_pixel_columns_first_last_smallest_and_largest_sample():
    from blocksim.engine.serve.live import m4
    rng = np.random.default_rng(3)
    t = np.arange(20_001) * 1e-3
    cols = [rng.normal(size=t.size), np.where(t > 7, np.nan, np.sin(t))]
    idx = m4(t, cols, None, 400)
    assert idx[0] == 0 and idx[-1] == t.size - 1 and np.all(np.diff(idx) > 0)
    assert idx.size <= 400 * (2 + 2 * len(cols))
    b = np.minimum((t * (400 / t[-1])).astype(int), 399)
    for c in cols:
        for k in (0, 17, 399):          # every pixel column's extremes are kept
            inside = np.flatnonzero(b == k)
            kept = np.intersect1d(inside, idx)
            assert inside[0] in kept and inside[-1] in kept
            if not np.all(np.isnan(c[inside])):
                assert np.nanmax(c[kept]) == np.nanmax(c[inside])
                assert np.nanmin(c[kept]) == np.nanmin(c[inside])
    # a window of fewer samples than 4 per pixel column: all of them, one beyond each end
    w = m4(t, cols, (5.0, 5.5), 400)
    assert np.array_equal(w, np.arange(4999, 5502))


def test_the_papers_scene_draws_every_block_and_link_once():
    live = Live(str(PAPER))
    msg = live.load()
    assert msg["type"] == "scene"
    d = load(PAPER)
    top = msg["scene"]["levels"][""]
    assert sorted(n["id"] for n in top["nodes"]) == sorted(b.name for b in d.blocks)
    n_links = sum(len(lk.dsts) for lk in d.links)
    n_events = sum(len(lk.dsts) for lk in d.events)
    assert sum(not lk["event"] for lk in top["links"]) == n_links
    assert sum(lk["event"] for lk in top["links"]) == n_events == 8
    motor = msg["scene"]["blocks"]["motor"]
    r = next(p for p in motor["params"] if p["name"] == "R")
    assert (r["text"], r["value"], r["unit"], r["line"]) == ("R", 1, "Ω", 81)
    assert motor["line"] == 81 and "coil resistance" in r["doc"]
    assert "DC-motor-driven arm" in msg["scene"]["docs"]["dc_motor"]
    clk = next(n for n in top["nodes"] if n["id"] == "clk")
    assert clk["clock"] and clk["event_outputs"] and not clk["inputs"]


def test_a_context_entry_takes_its_range_and_unit_from_the_parameters_it_sets():
    live = Live(str(PAPER))
    fields = {f["name"]: f for f in live.load()["fields"]}
    r = fields["R"]       # motor.R and inverse.R: > 0, in Ω, no upper limit: [0, 2 R]
    assert (r["unit"], r["min"], r["max"], r["strict_min"]) == ("Ω", 0, 2.0, True)
    assert r["uses"] == ["inverse.R", "motor.R"] and r["numeric"]
    assert fields["Bc"]["min"] == -2.0 and fields["Bc"]["max"] == 0.0     # no limits, < 0
    assert fields["C_id"]["text"] == "1.2e4"


def _subsystem_diagram(folder: Path) -> Path:
    path = folder / "top.yaml"
    path.write_text(textwrap.dedent("""\
        blocksim: 1
        context: {Fc: 5}
        blocks:
          src: {type: sine, amplitude: 1, frequency: 1}
          fr: {type: coulomb_viscous, Fc: Fc}
          out: {type: gain, gain: 2}
        links:
          - src.y -> fr.qd
          - fr.Q -> out.u
        solver: {method: RK4, step: 0.01, final_time: 0.5}
        record: {every: 0.01, signals: {y: out.y}}
        """))
    return path


def test_a_subsystem_is_a_box_with_its_declared_ports_that_opens_on_its_blocks(tmp_path):
    live = Live(str(_subsystem_diagram(tmp_path)), engine="interpreted")
    sc = live.load()["scene"]
    top = {n["id"]: n for n in sc["levels"][""]["nodes"]}
    assert top["fr"]["kind"] == "subsystem" and top["fr"]["type"] == "coulomb_viscous"
    assert top["fr"]["inputs"] == ["qd"] and top["fr"]["outputs"] == ["Q", "F"]
    links = {(lk["src"], lk["sport"], lk["dst"], lk["dport"]) for lk in sc["levels"][""]["links"]}
    assert links == {("src", "y", "fr", "qd"), ("fr", "Q", "out", "u")}
    inner = sc["levels"]["fr"]
    assert {n["id"] for n in inner["nodes"]} == {"fr.speed", "fr.law", "fr.torque",
                                                 "fr.in:qd", "fr.out:Q"}
    assert {(lk["src"], lk["dst"]) for lk in inner["links"]} == {
        ("fr.in:qd", "fr.speed"), ("fr.speed", "fr.law"), ("fr.law", "fr.torque"),
        ("fr.torque", "fr.out:Q")}
    assert sc["blocks"]["fr.law"]["file"].endswith("coulomb_viscous.yaml")
    assert any(f.endswith("coulomb_viscous.yaml") for f in live.files())


def test_an_xcos_file_with_superblocks_is_drawn_level_by_level():
    live = Live(str(ROOT / "tests" / "xcos_files" / "superblocks.zcos"), engine="interpreted")
    sc = live.load()["scene"]
    assert {"", "controller", "controller.plant", "sampler", "ticker"} <= set(sc["levels"])
    top = {n["id"]: n for n in sc["levels"][""]["nodes"]}
    assert top["controller"]["kind"] == "subsystem"
    assert top["controller"]["inputs"] == ["in1", "in2"]
    assert any(lk["event"] for lk in sc["levels"]["sampler"]["links"])


def test_a_changed_number_is_rebound_and_runs_as_a_compile_of_that_value():
    short = {"final_time": 0.1}
    live = Live(str(SKELETON), engine="interpreted", solver=short)
    live.load()
    live.set_values({"f": "7"})
    header, frames = live.run()
    assert header["how"] == "rebound" and header["status"] == "ok"
    h, arrays = unframe(frames.frame())
    ref = simulate(compile_diagram(load(SKELETON).with_overrides({"f": 7}, short)),
                   engine="interpreted")
    assert np.array_equal(arrays[0], ref.t)
    for name, col in zip(h["columns"], arrays[1:]):
        assert np.array_equal(col, ref.signals[name]), name
    base = simulate(compile_diagram(load(SKELETON).with_overrides({}, short)), engine="interpreted")
    assert not np.array_equal(arrays[1], base.signals["y"])
    assert header["context"]["f"] == 7 and header["values"] == {"f": "7"}
    # a clock's period is structure: compiled, the same numbers as a compile
    live.set_values({"f": None, "dt": "2e-3"})
    header, frames = live.run()
    ref = simulate(compile_diagram(load(SKELETON).with_overrides({"dt": 2e-3}, short)),
                   engine="interpreted")
    assert header["how"] == "compiled (the structure changed)"
    h, arrays = unframe(frames.frame(["held", "y"]))
    assert h["columns"] == ["held", "y"] and h["all_columns"] == ["y", "held"]
    assert np.array_equal(arrays[2], ref.signals["y"])
    assert header["samples"] == ref.t.size < base.t.size


def test_a_refused_value_names_the_file_line_and_block_and_the_last_run_stays():
    live = Live(str(SKELETON), engine="interpreted", solver={"final_time": 0.1})
    live.load()
    live.run()
    live.set_values({"T": "-1"})
    header, data = live.run()
    assert data is None and header["type"] == "error" and header["during"] == "values"
    p = header["problems"][0]
    assert (Path(p["file"]).name, p["block"]) == ("skeleton.yaml", "delay")
    # (the value has no line of its own: the message names it and the line that uses it)
    assert "--set T=-1" in p["message"] and "line 14" in p["message"]
    assert live.last is not None


def test_a_broken_file_keeps_the_last_good_diagram_until_it_is_fixed(tmp_path):
    path = tmp_path / "skeleton.yaml"
    shutil.copy(SKELETON, path)
    live = Live(str(path), engine="interpreted", solver={"final_time": 0.1})
    assert live.load()["type"] == "scene"
    good = path.read_text()
    path.write_text(good.replace("type: samphold", "type: samphld"))
    msg = live.load()
    assert msg["type"] == "error" and msg["during"] == "load"
    p = msg["problems"][0]
    assert (p["line"], p["block"]) == (13, "hold") and "samphold" in p["message"]
    assert live.loaded is not None and live.run()[0]["type"] == "run"
    path.write_text(good.replace("f: 5", "f: 6"))
    assert live.load()["type"] == "scene"
    assert live.run()[0]["context"]["f"] == 6


def test_a_save_drops_the_pages_value_of_the_entries_it_changed_only(tmp_path):
    path = tmp_path / "skeleton.yaml"
    shutil.copy(SKELETON, path)
    live = Live(str(path), engine="interpreted")
    live.load()
    live.set_values({"f": "8", "T": "0.02"})
    path.write_text(path.read_text().replace("f: 5", "f: 6"))
    live.load()
    assert live.texts == {"T": "0.02"}


def test_a_study_folder_is_its_parameters_metrics_and_runs(tmp_path):
    from blocksim.engine.serve.study import StudyView
    folder = make_study(tmp_path / "study")
    msg = StudyView(str(folder)).load()
    assert msg["type"] == "study" and msg["parameters"] == ["f", "T"]
    assert msg["metrics"] == ["peak"] and msg["finished"] == 12
    t = msg["table"]
    for f, T, peak in zip(t["f"], t["T"], t["peak"]):
        assert peak == study_metric(f, T)


def study_metric(f, T):
    return round(f * 10 + T * 1000, 6)


def make_study(folder: Path) -> Path:
    """A study folder written by the study's own Store (its journal): 4 x 3 runs of the
    skeleton with a metric that is a known function of the parameters (nothing is
    simulated)."""
    from blocksim.engine.study import Study, parse_values
    from blocksim.engine.study.store import Store
    study = Study(str(SKELETON), grid=(parse_values("f", "1:4:4"), parse_values("T", "0.01:0.03:3")),
                  metrics=(("peak", "max(abs(y))"),))
    store = Store(folder, study)
    store.open()
    k = 0
    for f in (1.0, 2.0, 3.0, 4.0):
        for T in (0.01, 0.02, 0.03):
            store.add({"run": k, "params": {"f": f, "T": T},
                       "metrics": {"peak": study_metric(f, T)}, "status": "ok",
                       "error": None, "wall_time": 0.01, "compile_time": 0.0, "t_end": 1.0})
            k += 1
    store.close()
    return folder


def test_without_the_token_a_request_is_refused():
    pytest.importorskip("starlette", reason="the serve extra is not installed "
                        "(pip install -e '.[serve]')")
    from blocksim.engine.serve.app import Hub, make_app
    app = make_app(Hub(str(SKELETON)), "secret-token")

    def call(path, query=b"", kind="http"):
        sent = []

        async def receive():
            return {"type": "http.request", "body": b"", "more_body": False}

        async def send(msg):
            sent.append(msg)
        scope = {"type": kind, "path": path, "query_string": query, "headers": [],
                 "server": ("127.0.0.1", 8600), "method": "GET", "scheme": "http",
                 "root_path": "", "http_version": "1.1"}
        asyncio.run(app(scope, receive, send))
        return sent

    for path, query in (("/", b""), ("/", b"token=wrong"), ("/static/serve.js", b"")):
        assert call(path, query)[0]["status"] == 403
    assert call("/ws", b"", "websocket") == [{"type": "websocket.close", "code": 1008}]


def test_serve_refuses_a_missing_file_and_a_folder_that_is_not_a_study(tmp_path, capsys):
    from blocksim.cli import main
    assert main(["serve", str(tmp_path / "nothing.yaml")]) == 2
    assert main(["serve", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "nothing.yaml: no such file or folder" in err and "without study.json" in err


def test_a_failed_run_names_the_block_its_file_and_line_and_keeps_what_it_computed(tmp_path):
    path = tmp_path / "overflow.yaml"
    path.write_text(textwrap.dedent("""\
        blocksim: 1
        context: {k: 1e300}
        blocks:
          src: {type: constant, value: 1e10}
          g: {type: gain, gain: k}
          int: {type: integrator}
        links:
          - src.y -> g.u
          - g.y -> int.u
        solver: {method: RK4, step: 0.01, final_time: 0.1}
        record: {every: 0.01, signals: {x: int.y}}
        """))
    live = Live(str(path), engine="interpreted")
    live.load()
    header, frames = live.run()
    err = header["error"]
    assert header["status"] == "failed" and frames is not None
    assert (Path(err["file"]).name, err["line"], err["block"], err["port"], err["time"]) == (
        "overflow.yaml", 5, "g", "y", 0.0)
    assert err["text"].startswith(f"{err['file']}:5: t = 0: block 'g', port 'y': ")
    live.set_values({"k": "1"})
    header, _ = live.run()
    assert header["status"] == "ok" and header["error"] is None and header["how"] == "rebound"

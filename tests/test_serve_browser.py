"""blocksim serve driven in a real browser: Playwright with the system's Chromium
(/usr/bin/chromium, Debian's package; ``BLOCKSIM_CHROMIUM`` names another), one browser and
one server of the paper's diagram shared by the tests of this file, which run in order (the
file is edited by some). They read what the page holds (its DOM and ``window.bsk``: the
arrays the plots draw), not pixels. Screenshots go to a temporary folder, or to
``BLOCKSIM_SERVE_SCREENSHOTS`` (docs/serve.md's pictures: ``BLOCKSIM_SERVE_SCREENSHOTS=docs/figures``).
"""
from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "diagrams" / "mrac_master_slave.yaml"
CHROMIUM = os.environ.get("BLOCKSIM_CHROMIUM", "/usr/bin/chromium")
#: the flags Chromium needs here as root with no network (docs/serve.md)
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def _why_not() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install -e '.[serve,browser]')"
    if not os.path.exists(CHROMIUM):
        return f"no Chromium at {CHROMIUM} (apt-get install chromium)"
    from blocksim.engine.serve.app import missing
    if missing():
        return f"the serve extra is not installed ({', '.join(missing())})"
    return None


pytestmark = [pytest.mark.slow, pytest.mark.skipif(_why_not() is not None,
                                                   reason=str(_why_not()))]
TIMEOUT = 60_000          # ms: a first run may load machine code on a loaded machine


def start_server(target, *args, cwd=None):
    """``blocksim serve TARGET --port 0 ...`` in a subprocess; its URL and the process."""
    proc = subprocess.Popen([sys.executable, "-m", "blocksim.cli", "serve", str(target),
                             "--port", "0", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=cwd)
    line = proc.stdout.readline()
    m = re.search(r"(http://\S+)", line)
    if not m:
        proc.kill()
        raise AssertionError(f"no URL from blocksim serve: {line!r} {proc.stderr.read()}")
    return m.group(1), proc


def stop(proc):
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    d = os.environ.get("BLOCKSIM_SERVE_SCREENSHOTS")
    path = Path(d) if d else tmp_path_factory.mktemp("shots")
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """The paper at dt = 1e-3 served from a copy of its file (the tests edit it)."""
    folder = tmp_path_factory.mktemp("paper")
    path = folder / PAPER.name
    shutil.copy(PAPER, path)
    url, proc = start_server(path.name, "--set", "dt=1e-3", cwd=folder)
    yield {"url": url, "path": path, "folder": folder, "text": path.read_text()}
    stop(proc)


@pytest.fixture(scope="module")
def page(browser, served):
    pg = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(served["url"])
    pg.wait_for_function("window.bsk && bsk.runs > 0 && bsk.drawnSeq > 0", timeout=TIMEOUT)
    pg.errors = errors
    yield pg
    pg.close()
    assert not errors, errors


def column(page, name, expr=None) -> np.ndarray:
    """A plotted array of the page, exactly (its bytes, base64)."""
    js = expr or f"bsk.run.cols[{name!r}]"
    b64 = page.evaluate(f"""() => {{ const a = {js};
        const u = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
        let s = ""; for (let i = 0; i < u.length; i += 8192)
          s += String.fromCharCode.apply(null, u.subarray(i, i + 8192));
        return btoa(s); }}""")
    return np.frombuffer(base64.b64decode(b64), dtype="<f8")


def wait_run(page, after: int):
    page.wait_for_function(f"bsk.runs > {after} && bsk.drawnSeq === bsk.run.header.seq",
                           timeout=TIMEOUT)


def test_without_the_token_there_is_no_page(browser, served):
    base = served["url"].split("?")[0]
    for url in (base, base + "?token=not-the-token", base + "static/serve.js"):
        with pytest.raises(urllib.error.HTTPError) as exc:
            urllib.request.urlopen(url, timeout=10)
        assert exc.value.code == 403
    pg = browser.new_page()
    resp = pg.goto(base)
    assert resp.status == 403 and pg.evaluate("typeof window.bsk") == "undefined"
    pg.close()
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect
    with pytest.raises(InvalidStatus):
        connect(base.replace("http", "ws") + "ws", open_timeout=10)


def test_every_block_and_link_of_the_paper_is_drawn(page, served, shots):
    from blocksim.engine.diagram.reader import load
    d = load(served["path"])
    drawn = page.eval_on_selector_all("#diagram g.node[data-name]",
                                      "gs => gs.map(g => g.dataset.name)")
    assert sorted(drawn) == sorted(b.name for b in d.blocks)
    types = dict(page.eval_on_selector_all(
        "#diagram g.node", "gs => gs.map(g => [g.dataset.id, g.dataset.type])"))
    assert all(types[b.name] == b.type for b in d.blocks)
    n_data = page.eval_on_selector_all("#diagram path.link:not(.event)", "ps => ps.length")
    n_event = page.eval_on_selector_all("#diagram path.link.event", "ps => ps.length")
    assert n_data == sum(len(lk.dsts) for lk in d.links)
    assert n_event == sum(len(lk.dsts) for lk in d.events) == 8
    assert page.evaluate("bsk.run.header.status") == "ok"
    page.screenshot(path=str(shots / "serve-page.png"), full_page=True)


def test_clicking_the_motor_shows_R_with_its_unit(page, shots):
    page.click('#diagram g.node[data-name="motor"]')
    row = page.locator('#block-panel tr[data-param="R"]')
    assert row.locator(".pname").inner_text() == "R"
    assert row.locator(".value").inner_text() == "1"
    assert row.locator(".unit").inner_text() == "Ω"
    assert "coil resistance" in page.inner_text("#block-panel")
    assert "mrac_master_slave.yaml:81" in page.inner_text("#block-panel")
    page.locator("#block-panel").screenshot(path=str(shots / "serve-block.png"))


def cli_run(served, tmp, *sets) -> dict:
    """``blocksim run`` of the served file with the same --set values: its signals.npz."""
    out = tmp / "run"
    args = [a for s in ("dt=1e-3",) + sets for a in ("--set", s)]
    subprocess.run([sys.executable, "-m", "blocksim.cli", "run", served["path"].name, *args,
                    "--out", str(out)], cwd=served["folder"], check=True,
                   capture_output=True)
    with np.load(out / "signals.npz") as z:
        return {k: z[k] for k in z.files}


def test_a_changed_gain_reruns_and_the_plots_hold_what_blocksim_run_gives(page, served,
                                                                          tmp_path):
    before = column(page, "qS")
    runs = page.evaluate("bsk.runs")
    box = page.locator('.field[data-name="Lambda_S"] input[type=text]')
    box.fill("2.5")
    box.press("Enter")
    wait_run(page, runs)
    h = page.evaluate("bsk.run.header")
    assert h["how"] == "rebound" and h["values"] == {"Lambda_S": "2.5"}
    assert h["context"]["Lambda_S"] == 2.5 and h["status"] == "ok"
    assert "Lambda_S" in page.inner_text("#params-panel")
    ref = cli_run(served, tmp_path, "Lambda_S=2.5")
    # what the panes plot (uPlot's own data arrays: time, then the pane's signals) are
    # blocksim run's samples, the extremes included (the samples that draw the whole run)
    panes = page.evaluate("bsk.panes.map(p => p.signals)")
    assert panes and all(panes)
    for k, signals in enumerate(panes):
        t = column(page, "", f"bsk.panes[{k}].plot.data[0]")
        idx = np.searchsorted(ref["t"], t)
        assert np.array_equal(ref["t"][idx], t) and t.size < ref["t"].size
        for j, name in enumerate(signals):
            y = column(page, name, f"bsk.panes[{k}].plot.data[{j + 1}]")
            assert np.array_equal(y, ref[name][idx]), name
            assert (y.min(), y.max()) == (ref[name].min(), ref[name].max()), name
    assert not np.array_equal(before, ref["qS"][:before.size])   # (the value changed the run)
    # zoomed in, the panes hold every sample of the window
    page.evaluate("bsk.panes[0].plot.setScale('x', {min: 10, max: 10.5})")
    page.wait_for_function("bsk.run.header.view.window !== null && "
                           "bsk.run.header.view.window[0] === 10", timeout=TIMEOUT)
    i0 = np.searchsorted(ref["t"], 10, "left") - 1
    i1 = np.searchsorted(ref["t"], 10.5, "right") + 1
    assert np.array_equal(column(page, "", "bsk.panes[1].plot.data[0]"), ref["t"][i0:i1])
    assert np.array_equal(column(page, "", "bsk.panes[1].plot.data[1]"), ref["qdM"][i0:i1])
    page.evaluate("unzoom()")
    page.wait_for_function("bsk.run.header.view.window === null", timeout=TIMEOUT)
    # a signal put in a pane comes with the run again, and is blocksim run's too
    assert "U" not in page.evaluate("Object.keys(bsk.run.cols)")
    page.select_option('#picker select[data-signal="U"]', "3")
    page.wait_for_function("bsk.panes.length === 3 && bsk.panes[2].signals[0] === 'U'",
                           timeout=TIMEOUT)
    t = column(page, "", "bsk.panes[2].plot.data[0]")
    idx = np.searchsorted(ref["t"], t)
    assert np.array_equal(column(page, "U", "bsk.panes[2].plot.data[1]"), ref["U"][idx])
    page.select_option('#picker select[data-signal="U"]', "0")
    page.wait_for_function("bsk.panes.length === 2", timeout=TIMEOUT)
    assert re.search(r"run \d+: [\d.]+ ms \(rebound", page.inner_text("#runinfo"))


def test_two_pages_at_once_see_each_others_runs(browser, page, served, shots):
    other = browser.new_page(viewport={"width": 1400, "height": 1000})
    other.goto(served["url"])
    other.wait_for_function("window.bsk && bsk.runs > 0", timeout=TIMEOUT)
    assert other.evaluate("bsk.run.header.seq") == page.evaluate("bsk.run.header.seq")
    runs = (page.evaluate("bsk.runs"), other.evaluate("bsk.runs"))
    other.fill('.field[data-name="Kc"] input[type=text]', "5e7")
    other.press('.field[data-name="Kc"] input[type=text]', "Enter")
    wait_run(other, runs[1])
    wait_run(page, runs[0])
    page.wait_for_function("bsk.run.header.values.Kc === '5e7'", timeout=TIMEOUT)
    assert page.evaluate("bsk.run.header.seq") == other.evaluate("bsk.run.header.seq")
    assert page.input_value('.field[data-name="Kc"] input[type=text]') == "5e7"
    assert np.array_equal(column(page, "qS"), column(other, "qS"))
    other.close()
    page.click("#reset")
    page.wait_for_function("Object.keys(bsk.run.header.values).length === 0",
                           timeout=TIMEOUT)


def test_saving_the_edited_file_reruns(page, served):
    runs, reloads = page.evaluate("bsk.runs"), page.evaluate("bsk.reloads")
    served["path"].write_text(served["text"].replace("Lambda_M: 2 ", "Lambda_M: 3 "))
    page.wait_for_function(f"bsk.reloads > {reloads} && bsk.runs > {runs} && "
                           "bsk.run.header.context.Lambda_M === 3", timeout=TIMEOUT)
    assert page.input_value('.field[data-name="Lambda_M"] input[type=text]') == "3"


def test_a_broken_file_shows_the_error_and_the_page_recovers(page, served, shots):
    good = served["text"]
    served["path"].write_text(good.replace("{type: dc_motor,", "{type: dc_mootor,"))
    page.wait_for_selector("#errors:not([hidden])", timeout=TIMEOUT)
    text = page.inner_text("#errors")
    assert "mrac_master_slave.yaml:81" in text and "block 'motor'" in text
    assert "dc_motor" in text                              # (the suggestion)
    from blocksim.engine.diagram.reader import load
    n_blocks = len(load(PAPER).blocks)
    assert page.eval_on_selector_all("#diagram g.node[data-name]", "g => g.length") == n_blocks
    assert page.evaluate("document.querySelector('g.node.blamed').dataset.id") == "motor"
    page.screenshot(path=str(shots / "serve-error.png"))
    runs = page.evaluate("bsk.runs")
    served["path"].write_text(good)
    page.wait_for_function(f"bsk.runs > {runs} && !bsk.errors", timeout=TIMEOUT)
    assert page.is_hidden("#errors")
    assert page.evaluate("bsk.run.header.status") == "ok"
    # a value the compile step refuses: the same, and the last run stays on the page
    box = page.locator('.field[data-name="R"] input[type=text]')
    box.fill("-1")
    box.press("Enter")
    page.wait_for_selector("#errors:not([hidden])", timeout=TIMEOUT)
    text = page.inner_text("#errors")
    assert "mrac_master_slave.yaml: block 'motor'" in text and "line 81" in text
    assert "must be > 0" in text
    assert page.evaluate("bsk.run !== null")
    runs = page.evaluate("bsk.runs")
    page.click('.field[data-name="R"] button')
    page.wait_for_function(f"bsk.runs > {runs} && !bsk.errors", timeout=TIMEOUT)


def test_a_declared_figure_is_drawn_from_the_run(page, shots):
    page.click('.tab[data-tab="figures"]')
    page.select_option("#figure-select", "fig11")
    page.wait_for_function("bsk.figure && bsk.figure.header.name === 'fig11'",
                           timeout=TIMEOUT)
    h = page.evaluate("bsk.figure.header")
    line = h["panels"][0]["lines"][0]
    assert h["matches"] and line["x"]["text"] == "qM" and line["y"]["text"] == "qdM"
    x = column(page, "", f"bsk.figure.arrays[{line['x']['array']}]")
    t = column(page, "", "bsk.figure.arrays[0]")          # (a figure has every sample)
    shown = np.searchsorted(t, column(page, "", "bsk.run.t"))
    assert x.size == t.size == page.evaluate("bsk.run.header.samples")
    assert np.array_equal(x[shown], column(page, "qM"))
    assert page.locator("#figure canvas").count() == 1
    page.locator("#plots-pane").screenshot(path=str(shots / "serve-figure.png"))
    page.click('.tab[data-tab="signals"]')


def test_a_study_folder_opens_as_a_heat_map(browser, tmp_path, shots):
    from test_serve import make_study, study_metric
    folder = make_study(tmp_path / "study")
    url, proc = start_server(folder)
    try:
        pg = browser.new_page(viewport={"width": 1400, "height": 800})
        pg.goto(url)
        pg.wait_for_function("window.bsk && bsk.study && bsk.studyView.cells", timeout=TIMEOUT)
        cells = pg.evaluate("bsk.studyView.cells")
        assert len(cells) == 12
        for c in cells:
            assert c["mean"] == study_metric(c["x"], c["y"]) and c["n"] == 1
        assert pg.locator("#study-plot rect.cell").count() == 12
        pg.locator("#study-plot rect.cell").first.click()
        assert pg.locator("#study-runs tr").count() == 2
        pg.screenshot(path=str(shots / "serve-study.png"))
        pg.select_option('select[data-control="y"]', "")
        lines = pg.evaluate("bsk.studyView.cells.length")
        assert lines == 4           # f alone: the mean over T of each f
        pg.close()
    finally:
        stop(proc)


def test_a_subsystem_opens_on_its_blocks_and_ports(browser, tmp_path):
    from test_serve import _subsystem_diagram
    url, proc = start_server(_subsystem_diagram(tmp_path), "--engine", "interpreted")
    try:
        pg = browser.new_page(viewport={"width": 1200, "height": 800})
        pg.goto(url)
        pg.wait_for_function("window.bsk && bsk.runs > 0", timeout=TIMEOUT)
        box = pg.locator('#diagram g.node.subsystem[data-id="fr"]')
        assert box.get_attribute("data-type") == "coulomb_viscous"
        box.dblclick()
        pg.wait_for_function("bsk.level === 'fr'", timeout=TIMEOUT)
        ids = pg.eval_on_selector_all("#diagram g.node", "gs => gs.map(g => g.dataset.id)")
        assert sorted(ids) == ["fr.in:qd", "fr.law", "fr.out:Q", "fr.speed", "fr.torque"]
        pg.click('#diagram g.node[data-name="fr.law"]')
        assert "coulomb_viscous.yaml" in pg.inner_text("#block-panel")
        pg.click("#crumbs a >> nth=0")
        pg.wait_for_function("bsk.level === ''", timeout=TIMEOUT)
        pg.close()
    finally:
        stop(proc)

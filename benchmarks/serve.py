"""From a parameter change in the browser to updated plots, for the paper at dt = 1e-3.

``blocksim serve diagrams/mrac_master_slave.yaml --set dt=1e-3`` in a subprocess, the page in
Debian's Chromium driven by Playwright. Each of 20 changes puts a new value of Lambda_S
into its field and fires the field's change event (what Enter does); the page stamps the
change (``performance.now()`` when its handler sends it) and the next animation frame after
every pane has been given the run's arrays (uPlot's ``setData``). The median of those 20 is printed beside the bare run: in
this process, the same 20 values rebound on the compiled model and run (``Rebinder.bind`` +
``simulate``, what the server does), median of 20. Also printed: the server's own time per
run (as its message reports it), and the machine's load.

    python benchmarks/serve.py            (needs the serve and browser extras and Chromium)
"""
from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "diagrams" / "mrac_master_slave.yaml"
CHROMIUM = os.environ.get("BLOCKSIM_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
N = 20
#: in the page: the field's text set and its change event sent (what Enter does), then the
#: timing the page records once the run it asked for is drawn (Playwright does nothing
#: meanwhile, so its own input emulation and polling are not counted)
CHANGE = """(v) => new Promise((done) => {
  const n = bsk.timing.length;
  const box = document.querySelector('.field[data-name="Lambda_S"] input[type=text]');
  box.value = v;
  box.dispatchEvent(new Event("change"));
  const poll = () => bsk.timing.length > n ? done(bsk.timing[n]) : setTimeout(poll, 2);
  poll();
})"""
VALUES = [1.0 + 0.05 * (k + 1) for k in range(N)]


def bare() -> list[float]:
    """The bare run of each value: rebound and run in this process (warm: a run first)."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.compile.rebind import Rebinder
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.simulate import simulate
    d = load(PAPER).with_overrides({"dt": 1e-3})
    m = compile_diagram(d)
    simulate(m, engine="auto", first_tier=True)
    rb = Rebinder(d, m, ["Lambda_S"])
    out = []
    for v in VALUES:
        t0 = time.perf_counter()
        r = simulate(rb.bind({"Lambda_S": v}).model, engine="auto", first_tier=True)
        out.append(time.perf_counter() - t0)
        assert r.status == "ok"
    return out


def cpu_seconds(root: int, skip=("node",)) -> dict[str, float]:
    """CPU seconds (user + system) so far of ``root`` and its descendants, by program
    (Linux's /proc; empty elsewhere): the load-independent cost of the changes."""
    if not os.path.isdir("/proc"):
        return {}
    children: dict[int, list[tuple[int, str, list[str]]]] = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as fh:
                st = fh.read()
        except OSError:
            continue
        name, rest = st[st.index("(") + 1:st.rindex(")")], st[st.rindex(")") + 2:].split()
        children.setdefault(int(rest[1]), []).append((int(d), name, rest))
    tick = os.sysconf("SC_CLK_TCK")
    out: dict[str, float] = {}
    stack = [root]
    while stack:
        for pid, name, rest in children.get(stack.pop(), []):
            stack.append(pid)
            if not name.startswith(skip):      # (Playwright's driver: not the page's)
                out[name] = out.get(name, 0.0) + (int(rest[11]) + int(rest[12])) / tick
    return out


def browser() -> tuple[list[dict], str, dict]:
    from playwright.sync_api import sync_playwright
    proc = subprocess.Popen([sys.executable, "-m", "blocksim.cli", "serve", str(PAPER),
                             "--set", "dt=1e-3", "--port", "0"], stdout=subprocess.PIPE,
                            text=True)
    try:
        url = re.search(r"(http://\S+)", proc.stdout.readline()).group(1)
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = b.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(url)
            page.wait_for_function("window.bsk && bsk.drawnSeq > 0", timeout=120_000)
            timing, idle = [], 0.0
            cpu0 = cpu_seconds(os.getpid())
            for v in VALUES:
                time.sleep(0.2)               # (the page idle before each change)
                idle += 0.2
                timing.append(page.evaluate(CHANGE, repr(v)))
            cpu1 = cpu_seconds(os.getpid())
            time.sleep(idle)                  # (as long idle, no change: what idling costs)
            cpu2 = cpu_seconds(os.getpid())
            cpu = {k: (cpu1[k] - cpu0.get(k, 0.0)) - (cpu2[k] - cpu1[k])
                   for k in cpu1 if k in cpu2}
            how = page.evaluate("bsk.run.header.how")
            b.close()
    finally:
        proc.terminate()
        proc.wait(10)
    return timing, how, cpu


def main() -> None:
    load0 = os.getloadavg()[0]
    runs = bare()
    timing, how, cpu = browser()
    load1 = os.getloadavg()[0]
    page = [t["drawn"] - t["sent"] for t in timing]         # ms
    arrive = [t["received"] - t["sent"] for t in timing]
    server = [1000 * t["wall"] for t in timing]
    med = statistics.median
    print(f"the paper at dt = 1e-3 (30 s, 30,001 samples of 13 signals), {N} changes of "
          f"Lambda_S; load average {load0:.1f} -> {load1:.1f} on {os.cpu_count()} cores")
    print(f"  bare run (rebind + run, this process):   median {1000 * med(runs):7.1f} ms "
          f"(min {1000 * min(runs):.1f})")
    print(f"  the server's run (its message):          median {med(server):7.1f} ms")
    print(f"  change -> run's message in the page:      median {med(arrive):7.1f} ms")
    print(f"  change -> plots updated (next frame):     median {med(page):7.1f} ms "
          f"(min {min(page):.1f}, max {max(page):.1f}); the runs were {how}")
    print(f"  ratio to the bare run: {med(page) / (1000 * med(runs)):.2f}")
    if cpu:
        server = cpu.pop("python", 0.0) + cpu.pop("python3", 0.0) + cpu.pop("blocksim", 0.0)
        print(f"  CPU time per change (less the same time idle): server "
              f"{1000 * server / N:.1f} ms, browser {1000 * sum(cpu.values()) / N:.1f} ms "
              f"({', '.join(f'{k} {1000 * v / N:.1f}' for k, v in sorted(cpu.items()))})")
    print(f"RESULT serve_change_to_plots_ms={med(page):.1f} bare_run_ms={1000 * med(runs):.1f} "
          f"target_ms=150 {'met' if med(page) < 150 else 'missed'}")


if __name__ == "__main__":
    main()

"""How the compiled engine's cost grows: with the number of blocks, and with the number of cycles.

The diagram is a chain of first-order lags driven by a sampled sine: a clock (1e-3 s) and a
sample-and-hold feed stage 1; each stage is three blocks (sum: previous - own state, gain 50,
integrator), so N blocks is about N/3 stages and N/3 continuous states; RK4 with h = 1e-3 (one
step per cycle). The last stage is recorded on the clock, decimated.

Each configuration runs in its own process (a warm-up run compiles or loads the code, then a
timed run), so its peak memory (``ru_maxrss``) is its own. Printed: per configuration the
compile-or-load time, the warm wall time, the cost per cycle and per block-cycle, and the peak
memory; then the ratios the claims rest on:

- ``block_slope``: cost per cycle at the largest N / at the next largest, divided by the ratio
  of the N's (1.0 = linear in the number of blocks; a fixed cost per cycle, the loop's own,
  makes small diagrams cost more per block, so the two largest are compared);
- ``cycle_slope``: the same against the number of cycles at fixed N, the two longest runs
  (1.0 = linear);
- ``mem_growth``: peak memory of the longest run / the shortest, with decimated recording
  (bounded: about 1.0, whatever the number of cycles).

    python benchmarks/scaling.py                 # N = 10 ... 1000, cycles 1e4 ... 1e6
    python benchmarks/scaling.py --quick         # N = 10 ... 300, cycles 1e4 ... 1e5
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def diagram(n_blocks: int, final_time: float, decimate: int) -> str:
    stages = max(1, (n_blocks - 3) // 3)
    lines = ["blocksim: 1", "blocks:",
             "  src: {type: sine, amplitude: 1, frequency: 2}",
             "  clk: {type: clock, period: 1e-3}",
             "  hold: {type: samphold}"]
    links = ["  - src.y -> hold.u"]
    prev = "hold.y"
    for i in range(stages):
        lines += [f"  s{i}: {{type: sum, signs: '+-'}}", f"  g{i}: {{type: gain, gain: 50}}",
                  f"  x{i}: {{type: integrator}}"]
        links += [f"  - {prev} -> s{i}.u1", f"  - x{i}.y -> s{i}.u2", f"  - s{i}.y -> g{i}.u",
                  f"  - g{i}.y -> x{i}.u"]
        prev = f"x{i}.y"
    return "\n".join(lines + ["links:"] + links + [
        "events:", "  - clk -> hold",
        f"solver: {{method: RK4, step: 1e-3, final_time: {final_time!r}}}",
        "record:", "  on: clk", f"  decimate: {decimate}", f"  signals: {{y: {prev}}}", ""])


_CHILD = """
import json, resource, sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, {root!r})
import blocksim
from blocksim.engine.simulate import simulate_compiled
m = blocksim.compile(blocksim.loads({text!r}))
t0 = time.perf_counter()
r = simulate_compiled(m)
t_first = time.perf_counter() - t0
t0 = time.perf_counter()
r = simulate_compiled(m)
t_warm = time.perf_counter() - t0
assert r.ok, r.error
print("JSON" + json.dumps({{"first_s": t_first, "warm_s": t_warm, "events": r.stats.events,
      "samples": int(r.t.size), "blocks": len(m.blocks), "states": int(m.n_x),
      "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
      "y_end": float(r["y"][-1])}}))
"""


def measure(n_blocks: int, cycles: int, decimate: int) -> dict:
    text = diagram(n_blocks, cycles * 1e-3, decimate)
    # an empty kernel cache of its own: the first run compiles the structure (compile_s), so
    # what an earlier run or benchmark left in ~/.cache/blocksim does not hide that time
    with tempfile.TemporaryDirectory() as cache:
        out = subprocess.run([sys.executable, "-c", _CHILD.format(root=str(ROOT), text=text)],
                             capture_output=True, text=True,
                             env=dict(os.environ, BLOCKSIM_CACHE_DIR=cache))
    if out.returncode:
        raise SystemExit(out.stderr[-2000:])
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("JSON")][-1]
    d = json.loads(line[4:])
    d["cycles"] = cycles
    d["ns_per_cycle"] = d["warm_s"] / cycles * 1e9
    d["ns_per_block_cycle"] = d["ns_per_cycle"] / d["blocks"]
    return d


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    sizes = (10, 30, 100, 300) if args.quick else (10, 30, 100, 300, 1000)
    cycle_counts = (10_000, 100_000) if args.quick else (10_000, 100_000, 1_000_000)

    print("cost against the number of blocks (10,000 cycles, recording decimated by 10):")
    print(f"  {'blocks':>6} {'states':>6} {'compile/load s':>14} {'warm s':>8} "
          f"{'ns/cycle':>10} {'ns/block-cycle':>14} {'peak MB':>8}")
    by_n = []
    for n in sizes:
        d = measure(n, 10_000, 10)
        by_n.append(d)
        print(f"  {d['blocks']:6d} {d['states']:6d} {d['first_s']:14.2f} {d['warm_s']:8.4f} "
              f"{d['ns_per_cycle']:10.0f} {d['ns_per_block_cycle']:14.1f} "
              f"{d['maxrss_mb']:8.0f}")
    print("cost against the number of cycles (100 blocks, recording decimated by 100):")
    print(f"  {'cycles':>9} {'warm s':>8} {'ns/cycle':>10} {'samples':>8} {'peak MB':>8}")
    by_c = []
    for c in cycle_counts:
        d = measure(100, c, 100)
        by_c.append(d)
        print(f"  {c:9d} {d['warm_s']:8.4f} {d['ns_per_cycle']:10.0f} {d['samples']:8d} "
              f"{d['maxrss_mb']:8.0f}")
    a, b = by_n[-2], by_n[-1]
    block_slope = (b["ns_per_cycle"] / a["ns_per_cycle"]) / (b["blocks"] / a["blocks"])
    compile_slope = (b["first_s"] / a["first_s"]) / (b["blocks"] / a["blocks"])
    a, b = by_c[-2], by_c[-1]
    cycle_slope = (b["warm_s"] / a["warm_s"]) / (b["cycles"] / a["cycles"])
    mem_growth = by_c[-1]["maxrss_mb"] / by_c[0]["maxrss_mb"]
    print(f"block_slope = {block_slope:.2f} (1.0: cost linear in blocks), cycle_slope = "
          f"{cycle_slope:.2f} (1.0: linear in cycles), mem_growth = {mem_growth:.2f} "
          f"(1.0: bounded), compile_slope = {compile_slope:.2f} (1.0: compile time linear)")
    print(f"RESULT block_slope={block_slope:.3g} cycle_slope={cycle_slope:.3g} "
          f"compile_slope={compile_slope:.3g} "
          f"mem_growth={mem_growth:.3g} "
          + " ".join(f"ns_per_block_cycle_{d['blocks']}={d['ns_per_block_cycle']:.3g}"
                     for d in by_n)
          + " " + " ".join(f"compile_s_{d['blocks']}={d['first_s']:.3g}" for d in by_n))


if __name__ == "__main__":
    main()

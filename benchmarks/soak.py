"""Soak: a run of 1e8 clock ticks recorded at every tick, its recording streamed to disk, with
its memory measured, against the same run recorded in memory (issue 31).

    python benchmarks/soak.py                    # 1e8 ticks (a few minutes on 2 cores)
    python benchmarks/soak.py --ticks 1e7        # quicker

Each figure is a ``blocksim run --engine compiled`` in a new process (the command as a
user starts it), timed from the parent, after a first run has compiled the structure's code;
the child reports its own peak resident memory (``VmHWM`` of /proc/self/status, read as it
ends). Three runs of the same diagram (a sine sampled and held on a clock of period 1e-6 s,
recorded on the clock: t and one value, 16 bytes a tick):

- ``base``: 1,000 ticks, the process's own size (interpreter, numpy, the engine, the
  compiled code loaded);
- ``streamed``: the long run with ``BLOCKSIM_MEMORY`` set to a quarter of its recording, so
  that the recording does not fit and is streamed (engine/simulate.py's ``_Recording``): its
  ``recording/`` folder and ``signals.csv``;
- ``memory``: the same run recorded in memory (``signals.npz`` and ``signals.csv``), when
  this machine has the memory for it (``--no-memory`` skips it).

It checks that the streamed results are whole (every tick in ``recording/t.npy`` and
``recording/y.npy``, equal to the in-memory run's, and as many CSV rows), prints the peaks,
the kernel's throughput (ticks per second of the run itself, run.json's ``wall_time`` of
the statistics) and the end-to-end time of each, and ends with a RESULT line. The bound it
holds the streamed run to: ``base`` + 64 MiB (the stream's buffers, 16 MiB, and the CSV's
blocks, 16 MiB of values and their text), whatever the run's length.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

DIAGRAM = """\
blocksim: 1
title: soak - a sine sampled on a 1 us clock, recorded at every tick
context: {dt: 1e-6, ticks: 1e8}
blocks:
  clk:  {type: clock, period: dt}
  src:  {type: sine, frequency: 2*pi*50}
  hold: {type: samphold}
links: [src.y -> hold.u]
events: [clk -> hold]
solver: {final_time: ticks*dt}
record: {on: clk, signals: {y: hold.y}}
"""

CHILD = """\
import sys
from blocksim import cli
code = cli.main(sys.argv[1:])
with open("/proc/self/status") as fh:
    hwm = [l.split()[1] for l in fh if l.startswith("VmHWM:")][0]
print(f"VMHWM_KB {hwm}", file=sys.stderr)
sys.exit(code)
"""


def run(diagram: Path, out: Path, ticks: float, env: dict) -> dict:
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", CHILD, "run", str(diagram), "--out", str(out),
                        "--set", f"ticks={ticks:g}", "--engine", "compiled"],
                       capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"blocksim run failed ({p.returncode}):\n{p.stderr}")
    hwm = int([x for x in p.stderr.split() if x.isdigit()][-1]) * 1024
    info = json.loads((out / "run.json").read_text())
    return {"wall": wall, "peak": hwm, "kernel": info["statistics"]["wall_time"],
            "samples": info["statistics"]["recorded_samples"], "info": info,
            "stdout": p.stdout.strip()}


def csv_rows(path: Path) -> int:
    n = 0
    with open(path, "rb") as fh:
        while True:
            block = fh.read(1 << 24)
            if not block:
                return n - 1                       # (the header)
            n += block.count(b"\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=float, default=1e8)
    ap.add_argument("--no-memory", action="store_true",
                    help="skip the in-memory run (it needs 16 bytes a tick, twice over)")
    ap.add_argument("--keep", metavar="DIR", help="work in DIR and keep the results")
    args = ap.parse_args(argv)
    ticks = args.ticks
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="blocksim-soak-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        diagram = work / "soak.yaml"
        diagram.write_text(DIAGRAM)
        env = dict(os.environ)
        env["PYTHONPATH"] = str(ROOT.parent) + os.pathsep + env.get("PYTHONPATH", "")
        env.pop("BLOCKSIM_MEMORY", None)
        env["BLOCKSIM_AOT_BACKGROUND"] = "0"     # (no library build beside the figures)
        run(diagram, work / "warm", 1000, env)   # (the structure's code compiled, cached)
        base = run(diagram, work / "base", 1000, env)
        need = 16 * ticks
        streamed = run(diagram, work / "streamed", ticks,
                       {**env, "BLOCKSIM_MEMORY": str(int(need // 4))})
        s_info = streamed["info"]
        if not s_info.get("recording", {}).get("streamed"):
            raise SystemExit("the long run was not streamed")
        t = np.load(work / "streamed" / "recording" / "t.npy", mmap_mode="r")
        y = np.load(work / "streamed" / "recording" / "y.npy", mmap_mode="r")
        rows = csv_rows(work / "streamed" / "signals.csv")
        whole = t.shape[0] == y.shape[0] == rows == streamed["samples"] >= int(ticks)
        memory = None
        same = None
        if not args.no_memory:
            memory = run(diagram, work / "memory", ticks, env)
            with np.load(work / "memory" / "signals.npz") as z:
                same = bool(np.array_equal(z["t"], t) and np.array_equal(z["y"], y))
            (work / "memory" / "signals.csv").unlink()        # (3 GB less on the disk)
        bound = base["peak"] + 64 * 2**20
        mib = 2**20
        print(f"soak: {int(ticks):,} ticks recorded at every tick ({need / 2**30:.3g} GiB of "
              f"recording), on {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
        print(f"  base (1,000 ticks)   : peak {base['peak'] / mib:7.1f} MiB")
        print(f"  streamed             : peak {streamed['peak'] / mib:7.1f} MiB (bound "
              f"{bound / mib:.1f}: {'held' if streamed['peak'] <= bound else 'EXCEEDED'}), "
              f"kernel {ticks / streamed['kernel'] / 1e6:6.2f} Mticks/s, end to end "
              f"{streamed['wall']:.1f} s; whole on disk: {whole} ({t.shape[0]:,} samples, "
              f"{rows:,} CSV rows)")
        if memory is not None:
            print(f"  in memory            : peak {memory['peak'] / mib:7.1f} MiB, kernel "
                  f"{ticks / memory['kernel'] / 1e6:6.2f} Mticks/s, end to end "
                  f"{memory['wall']:.1f} s; streamed / in memory: kernel "
                  f"{streamed['kernel'] / memory['kernel']:.3f}, end to end "
                  f"{streamed['wall'] / memory['wall']:.3f}; the same samples: {same}")
        res = {"ticks": int(ticks), "base_peak_mib": base["peak"] / mib,
               "streamed_peak_mib": streamed["peak"] / mib, "bound_mib": bound / mib,
               "held": int(streamed["peak"] <= bound), "whole": int(whole),
               "streamed_kernel_s": streamed["kernel"], "streamed_wall_s": streamed["wall"]}
        if memory is not None:
            res.update(memory_peak_mib=memory["peak"] / mib, memory_kernel_s=memory["kernel"],
                       memory_wall_s=memory["wall"],
                       kernel_ratio=streamed["kernel"] / memory["kernel"],
                       wall_ratio=streamed["wall"] / memory["wall"], same=int(bool(same)))
        print("RESULT " + " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                   for k, v in res.items()))
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()

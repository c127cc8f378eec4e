"""The paper's diagram as an Xcos file against its YAML: warm runs, same process.

    python benchmarks/xcos_mrac.py [--engine auto|compiled|interpreted] [--repeat 3]

``tests/xcos_files/mrac_master_slave.zcos`` is ``diagrams/mrac_master_slave.yaml`` exported
(``blocksim export``), opened by Xcos 6.1.1 and saved by it as a .zcos
(``importXcosDiagram``, ``xcosDiagramToScilab``): the file a user moving the model from Xcos
brings. Each is loaded and run ``--repeat`` times after a first (warm-up) run; the best
time of each, the file read included (import and compile), and their ratio are printed, with
the engine the run took.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import blocksim
from blocksim.engine.xcos import load_any

ROOT = Path(__file__).resolve().parents[1]
YAML = ROOT / "diagrams" / "mrac_master_slave.yaml"
ZCOS = ROOT / "tests" / "xcos_files" / "mrac_master_slave.zcos"


def one(path, engine):
    t0 = time.perf_counter()
    r = blocksim.run(load_any(str(path)), engine=engine)
    return time.perf_counter() - t0, r


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--engine", default="auto")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    best = {}
    res = {}
    for p in (YAML, ZCOS):
        one(p, a.engine)                                  # warm-up (compiles when needed)
        ts = []
        for _ in range(a.repeat):
            dt, r = one(p, a.engine)
            ts.append(dt)
        best[p], res[p] = min(ts), r
    ry, rz = res[YAML], res[ZCOS]
    print(f"load: {os.getloadavg()[0]:.2f}; engine asked: {a.engine}")
    print(f"YAML  {YAML.name}: {best[YAML]:.3f} s  ({len(ry.t)} rows)")
    print(f"Xcos  {ZCOS.name}: {best[ZCOS]:.3f} s  ({len(rz.t)} rows)")
    print(f"ratio zcos / yaml: {best[ZCOS] / best[YAML]:.2f}")
    n = min(len(ry.t), len(rz.t))
    same_t = np.abs(ry.t[:n] - rz.t[:n]).max()
    print(f"signals: YAML {len(ry.signals)}, Xcos file {len(rz.signals)}; the first {n} rows' "
          f"times differ by {same_t:.3g}")
    for k in sorted(set(ry.signals) & set(rz.signals)):
        a, b = np.asarray(ry[k])[:n], np.asarray(rz[k])[:n]
        scale = max(float(np.nanmax(np.abs(a))), 1e-300)
        print(f"  {k}: largest difference {np.nanmax(np.abs(a - b)):.3g} "
              f"({np.nanmax(np.abs(a - b)) / scale:.2g} of its scale)")


if __name__ == "__main__":
    main()

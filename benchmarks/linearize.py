"""What linearizing the paper's slave costs, against the run that gives its operating point.

    python benchmarks/linearize.py [--repeat 5]

Prints, best of ``--repeat`` in one process: the run of diagrams/mrac_master_slave.yaml to
t = 10 s (the baseline: what ``--at 10`` needs anyway), the linearization at its end (block
by block, docs/linearize.md), and the whole diagram differentiated by the same Ridders
method through the same evaluation (the check of tests/test_linearize.py), each with its
ratio to the run; and how far the two linearizations are apart.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import blocksim
from blocksim.engine.analysis.evaluate import Evaluator, point_at
from blocksim.engine.analysis.numdiff import jacobian

PAPER = Path(__file__).resolve().parents[1] / "diagrams" / "mrac_master_slave.yaml"


def best(fn, repeat):
    out, times = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    m = blocksim.compile(PAPER, set={"final_time": 10})
    point_at(m, 10.0)                               # (compiled code loaded once)
    t_run, pt = best(lambda: point_at(m, 10.0), args.repeat)
    ev = Evaluator(m, ["motor.U"], ["motor.qd", "motor.q"])
    ev.set_point(pt)
    w, x = ev.input_values(pt), pt.x.copy()
    t_lin, (A, B, C, D) = best(lambda: ev.linearize(x, w), args.repeat)

    def whole():
        def F(v):
            dx = ev.evaluate(v[:m.n_x], v[m.n_x:])
            return np.concatenate([dx, ev.output_values()])
        return jacobian(F, np.concatenate([x, w]))[0]
    t_whole, J = best(whole, args.repeat)
    n = m.n_x
    gap = max(np.max(np.abs(A - J[:n, :n])), np.max(np.abs(B - J[:n, n:])))
    print(f"load {os.getloadavg()[0]:.2f}; best of {args.repeat}")
    print(f"run to t = 10 s (baseline)          {t_run * 1e3:9.2f} ms   1")
    print(f"linearization, block by block       {t_lin * 1e3:9.2f} ms   {t_lin / t_run:.4f}")
    print(f"whole diagram by Ridders (check)    {t_whole * 1e3:9.2f} ms   {t_whole / t_run:.4f}")
    print(f"largest difference of A, B between the two: {gap:.2g}")


if __name__ == "__main__":
    main()

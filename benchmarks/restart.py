"""Per-tick cost of restarting the solver: re-initialising it (what blocksim does) against
building a new scipy solver at every tick (the naive way).

A mass-spring-damper driven by a held input that changes at every tick of a 1e-4 s clock,
for 1 s (10,000 ticks), integrated tick by tick. Both ways must give the same answer; the
script prints the time per tick of each and their ratio, and ends with a RESULT line.

    python benchmarks/restart.py
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import LSODA, RK45

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from blocksim.engine.run.solvers import Integrator  # noqa: E402

DT, N = 1e-4, 10_000


def make_rhs():
    u = [0.0]

    def f(t, y):
        return np.array([y[1], -4.0 * y[0] - 0.4 * y[1] + u[0]])
    return f, u


def run_reinit(method):
    f, u = make_rhs()
    integ = Integrator(method, f, 2, 1e-6, 1e-6, max_step=1e-2)
    y = np.zeros(2)
    t = 0.0
    for k in range(N):
        u[0] = np.sin(10 * t)
        t_next = (k + 1) * DT
        integ.restart(t, y, t_next)
        while integ.t < t_next:
            integ.step()
        y, t = integ.y.copy(), t_next
    return y


def run_new(method):
    f, u = make_rhs()
    cls = {"LSODA": LSODA, "scipy.RK45": RK45}[method]
    y = np.zeros(2)
    t = 0.0
    for k in range(N):
        u[0] = np.sin(10 * t)
        t_next = (k + 1) * DT
        s = cls(f, t, y, t_next, rtol=1e-6, atol=1e-6, max_step=1e-2)
        while s.status == "running":
            s.step()
        y, t = s.y.copy(), t_next
    return y


def timed(fn, *a):
    best = None
    for _ in range(3):
        t0 = time.perf_counter()
        out = fn(*a)
        dt = time.perf_counter() - t0
        best = dt if best is None or dt < best else best
    return best, out


def main():
    figures = {}
    for method in ("LSODA", "scipy.RK45"):
        t_re, y_re = timed(run_reinit, method)
        t_new, y_new = timed(run_new, method)
        diff = float(np.abs(y_re - y_new).max())
        ratio = t_new / t_re
        key = method.lower().removeprefix("scipy.")
        print(f"{method:10s} re-initialised: {t_re / N * 1e6:7.1f} us/tick   new solver each "
              f"tick: {t_new / N * 1e6:7.1f} us/tick   new/reinit = {ratio:5.2f}   "
              f"|difference| = {diff:.2e}")
        figures[f"{key}_ratio"] = round(ratio, 2)
        figures[f"{key}_reinit_us"] = round(t_re / N * 1e6, 1)
        figures[f"{key}_diff"] = f"{diff:.1e}"
    print("RESULT " + " ".join(f"{k}={v}" for k, v in figures.items()))


if __name__ == "__main__":
    main()

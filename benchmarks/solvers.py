"""Every solver method of blocksim's own on both engines, against scipy's solver of the same
algorithm on the interpreted engine, on the example diagrams (diagrams/examples/), and the
paper's run with the automatic method.

For each example and method: wall time of the warm compiled run (the structure's code loaded,
best of 3), of the interpreted run of the same method (the loop's own, as Python: the same
steps as compiled) and of the interpreted run of scipy's counterpart (``scipy.<method>``, and
ODEPACK's ``LSODA`` for ``auto``, behind the loop's external-solver seam), one run each; the
ratios interpreted / compiled and interpreted own / scipy's; steps of each; and each one's
error against the example's independent reference (tests/test_examples.py: scipy's Radau 10^4
tighter, the exact zero-order-hold discretisation, the stick-slip solved phase by phase).
Explicit methods are not run on Robertson and Van der Pol (stiff: millions of steps), and the
DC motor is cut to its first 0.2 s (2,000 ticks; the compiled run is timed on the same span).

Then the paper's diagram (diagrams/mrac_master_slave.yaml) at dt = 1e-4 and 1e-3 with
``--solver auto --rtol 1e-10 --atol 1e-10``: the compiled kernel against the compiled RK4
run (the diagram's own solver) and ``blocksim run`` end to end; and, where ``scilab-cli`` is
installed and tests/xcos/mrac.sce exists, Xcos 6.1 (LSodar, the same tolerances) end to end,
side by side.

Then the restart cost: the DC motor's 20,000 restarts with Radau, as blocksim restarts (the
step size and the Jacobian kept, the LU kept when h is unchanged) against a cold restart (a
new Jacobian, LU and initial step at every tick), both in the compiled kernels.

    python benchmarks/solvers.py [--quick]

Ends with one line ``RESULT key=value ...``.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import blocksim
from blocksim.engine.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]

EX = ROOT / "diagrams" / "examples"


def _tests():
    spec = importlib.util.spec_from_file_location("ex_tests", ROOT / "tests" / "test_examples.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _model(name, method, **solver):
    d = blocksim.load(EX / name)
    solver["method"] = method
    return blocksim.compile(d.with_overrides(None, solver))


def _best(fn, n=3):
    best, out = None, None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        w = time.perf_counter() - t0
        best = w if best is None or w < best else best
    return best, out


def examples(T, quick, figures):
    rob = T.solve_ivp(T._robertson, (0, 1e5), [1, 0, 0], method="Radau", rtol=1e-11,
                      atol=1e-16, dense_output=True).sol
    vdp = T.solve_ivp(T._vdp, (0, 3000), [2, 0], method="Radau", jac=T._vdp_jac, rtol=1e-10,
                      atol=1e-10, dense_output=True).sol
    X, dt = T._motor_ref()
    belt = T._belt_ref()

    def err_rob(r):
        Y = rob(r.t)
        return max(np.abs(r["y1"] - Y[0]).max(), np.abs(r["y3"] - Y[2]).max())

    def err_vdp(r):
        return abs(r["x1"][-1] - vdp(r.t[-1])[0])

    def err_motor(r):
        ref = X[np.rint(r.t / dt).astype(int)]
        return np.abs(r["q"] - ref[:, 0]).max()

    def err_belt(r):
        return np.abs(r["x"] - T._at(belt, r.t)[0]).max()

    cases = [("robertson.yaml", err_rob, ("auto", "BDF", "Radau"), {}),
             ("vanderpol_stiff.yaml", err_vdp, ("auto", "BDF", "Radau"), {}),
             ("dc_motor_fast_pole.yaml", err_motor, ("auto", "RK45", "DOP853", "BDF", "Radau"),
              {"final_time": 0.2}),
             ("belt_stick_slip.yaml", err_belt, ("auto", "RK45", "DOP853", "BDF", "Radau"), {})]
    print(f"{'example':20s} {'method':6s} {'compiled':>9s} {'interp.':>8s} {'scipy':>8s} "
          f"{'i/c':>6s} {'i/scipy':>7s} {'steps c=i/scipy':>17s} {'error c':>8s} "
          f"{'scipy':>8s}  (scipy's: the interpreted engine's scipy.<method>; LSODA for auto)")
    for name, err, methods, cut in cases:
        for method in methods:
            ref = "LSODA" if method == "auto" else f"scipy.{method}"
            m, ms = _model(name, method, **cut), _model(name, ref, **cut)
            simulate(m, engine="compiled")                    # (load / compile the structure)
            wc, rc = _best(lambda: simulate(m, engine="compiled"), 1 if quick else 3)
            t0 = time.perf_counter()
            ri = simulate(m, engine="interpreted")
            wi = time.perf_counter() - t0
            t0 = time.perf_counter()
            rs = simulate(ms, engine="interpreted")
            ws = time.perf_counter() - t0
            assert rc.ok and ri.ok and rs.ok, (name, method, rc.error, ri.error, rs.error)
            # (one algorithm on both engines: the same steps, the same values to rounding)
            assert ri.stats.steps == rc.stats.steps, (name, method)
            ec, es = err(rc), err(rs)
            key = f"{name.split('.')[0].split('_')[0]}_{method.lower()}"
            figures[f"{key}_interpreted_over_compiled"] = round(wi / wc)
            figures[f"{key}_interpreted_over_scipy"] = round(wi / ws, 2)
            figures[f"{key}_err"] = f"{ec:.1e}"
            print(f"{name.split('.')[0]:20s} {method:6s} {wc * 1e3:7.1f}ms {wi:7.2f}s "
                  f"{ws:7.2f}s {wi / wc:6.0f} {wi / ws:7.2f} "
                  f"{rc.stats.steps:8d}/{rs.stats.steps:<8d} {ec:8.1e} {es:8.1e}")


def _wait_for_background_builds(limit_s: float = 600.0) -> None:
    """Until no ahead-of-time library is being built (engine/native/aot.py's locks)."""
    from blocksim.engine.native import aot
    t0 = time.perf_counter()
    while list(aot.directory().glob("*.lock")) and time.perf_counter() - t0 < limit_s:
        time.sleep(0.5)


def paper(quick, figures):
    yaml = ROOT / "diagrams" / "mrac_master_slave.yaml"
    d = blocksim.load(yaml)
    dts = (1e-3,) if quick else (1e-4, 1e-3)
    for dt in dts:
        tight = d.with_overrides({"dt": dt}, {"method": "auto", "rtol": 1e-10, "atol": 1e-10})
        rk4 = d.with_overrides({"dt": dt}, None)
        ml, mr = blocksim.compile(tight), blocksim.compile(rk4)
        simulate(ml, engine="compiled")
        simulate(mr, engine="compiled")
        wl, rl = _best(lambda: simulate(ml, engine="compiled"))
        wr, rr = _best(lambda: simulate(mr, engine="compiled"))
        diff = np.abs(rl["qS"] - rr["qS"]).max()
        tag = f"dt{dt:.0e}".replace("-0", "-")
        print(f"paper dt={dt:g}: auto 1e-10 compiled {wl:.3f} s ({rl.stats.steps} steps, "
              f"{rl.stats.restarts} restarts, {rl.stats.method_switches} switches), RK4 compiled "
              f"{wr:.3f} s; auto/RK4 = {wl / wr:.2f}; max |q^S diff| = {diff:.1e} rad")
        figures[f"paper_{tag}_auto_s"] = round(wl, 3)
        figures[f"paper_{tag}_auto_over_rk4"] = round(wl / wr, 2)
        # end to end, as a user runs it
        cmd = [sys.executable, "-m", "blocksim.cli", "run", str(yaml), "--set", f"dt={dt}",
               "--solver", "auto", "--rtol", "1e-10", "--atol", "1e-10", "--out",
               f"/tmp/blocksim_bench_solvers_{os.getpid()}"]
        # (warm the caches as the README's install line does: the structure's library too)
        subprocess.run([sys.executable, "-m", "blocksim.cli", "cache", "--warm", str(yaml)],
                       capture_output=True)
        subprocess.run(cmd, capture_output=True)
        _wait_for_background_builds()      # (a structure --set made: its library, built now)
        sce = ROOT / "tests" / "xcos" / "mrac.sce"
        scilab = shutil.which("scilab-cli")
        xcos = scilab and sce.exists()
        env = dict(os.environ, MRAC_DT=f"{dt:.0e}".replace("e-0", "e-"), MRAC_LOG="1e-3")
        runs, xruns = [], []
        for _ in range(1 if quick else 3):      # (alternately, best of each: side by side)
            t0 = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True)
            runs.append(time.perf_counter() - t0)
            assert p.returncode == 0, p.stderr
            if xcos:
                t0 = time.perf_counter()
                q = subprocess.run([scilab, "-nb", "-f", str(sce), "-quit"], capture_output=True,
                                   text=True, env=env, stdin=subprocess.DEVNULL, cwd=sce.parent)
                xruns.append(time.perf_counter() - t0)
        e2e = min(runs)
        loaded = json.loads((Path(cmd[-1]) / "run.json").read_text())["solver"].get(
            "machine_code", "numba")
        figures[f"paper_{tag}_e2e_s"] = round(e2e, 2)
        print(f"  blocksim run end to end: {e2e:.2f} s (runs: "
              f"{', '.join(f'{v:.2f}' for v in runs)}; machine code: {loaded})")
        if xcos:
            xw = min(xruns)
            print(f"  Xcos 6.1 (LSodar) end to end: {xw:.2f} s (runs: "
                  f"{', '.join(f'{v:.2f}' for v in xruns)}; exit {q.returncode}); "
                  f"blocksim / Xcos = {e2e / xw:.2f}")
            figures[f"paper_{tag}_xcos_s"] = round(xw, 2)
            figures[f"paper_{tag}_over_xcos"] = round(e2e / xw, 2)
        else:
            print("  Xcos: not measured (" + ("no scilab-cli" if not scilab else
                                              "no tests/xcos/mrac.sce") + ")")


def restarts(figures):
    """Radau on the DC motor, tick by tick, in the compiled kernels: keep (blocksim) or cold."""
    import numba
    from blocksim.engine.run import implicit
    from blocksim.engine.run.loop import SIG_RHS

    L, R, Theta, b, K, dt, n_ticks = 1e-6, 1.0, 0.01, 0.1, 0.01, 1e-4, 20_000

    @numba.njit(SIG_RHS)
    def rhs(t, y, z, sig, P, H, out):
        out[0] = y[1]
        out[1] = (y[2] - b * y[1]) / Theta
        out[2] = (-R * y[2] - K * K * y[1] + K * P[0]) / L

    @numba.njit
    def run(cold, y, f, z, sig, P, H, W, S, ynew):
        h = 1e-5
        t = 0.0
        for k in range(n_ticks):
            P[0] = 2000.0 * (1.0 - y[0]) - 200.0 * y[1]
            implicit.call_f(rhs, t, y, z, sig, P, H, f)
            if cold:
                S[0]["have_jac"] = 0                 # a new Jacobian and LU, a new first step
                S[0]["lu_kind"] = 0
                h = implicit.initial_step(rhs, t, y, f, t + dt, np.inf, 1e-8, 1e-10, 3,
                                          z, sig, P, H, W, S)
            implicit.radau_start(rhs, t, y, f, h, z, sig, P, H, W, S)
            t_end = (k + 1) * dt
            while t < t_end:
                t = implicit.radau_step(rhs, t, y, t_end, np.inf, 1e-8, 1e-10, z, sig, P, H,
                                        W, S, ynew)
                for i in range(3):
                    y[i] = ynew[i]
            h = S[0]["h_abs"]
        return t

    _restart_pair("DC motor (n = 3), Radau", run, 3, n_ticks, "restart", figures)

    # a stiff chain (the method of lines for heat conduction, n = 60): a Jacobian costs 61
    # evaluations of f and its LU 60^3/3 operations, as in a plant with many states
    N = 60

    @numba.njit(SIG_RHS)
    def chain(t, y, z, sig, P, H, out):
        k = 1e4                                  # (eigenvalues down to about -4e4)
        out[0] = k * (P[0] - 2.0 * y[0] + y[1])
        for i in range(1, N - 1):
            out[i] = k * (y[i - 1] - 2.0 * y[i] + y[i + 1])
        out[N - 1] = k * (y[N - 2] - 2.0 * y[N - 1])

    @numba.njit
    def run_chain(cold, y, f, z, sig, P, H, W, S, ynew):
        h = 1e-5
        t = 0.0
        for k in range(n_ticks):
            P[0] = math.cos(100.0 * t)           # a held input, new at every tick
            implicit.call_f(chain, t, y, z, sig, P, H, f)
            if cold:
                S[0]["have_jac"] = 0
                S[0]["lu_kind"] = 0
                h = implicit.initial_step(chain, t, y, f, t + dt, np.inf, 1e-8, 1e-10, 3,
                                          z, sig, P, H, W, S)
            implicit.radau_start(chain, t, y, f, h, z, sig, P, H, W, S)
            t_end = (k + 1) * dt
            while t < t_end:
                t = implicit.radau_step(chain, t, y, t_end, np.inf, 1e-8, 1e-10, z, sig, P, H,
                                        W, S, ynew)
                for i in range(N):
                    y[i] = ynew[i]
            h = S[0]["h_abs"]
        return t

    _restart_pair(f"heat chain (n = {N}), Radau", run_chain, N, n_ticks, "restart_chain",
                  figures)


def _restart_pair(label, run, n, n_ticks, key, figures):
    from blocksim.engine.run import implicit
    out = {}
    for cold in (False, True):
        def once():
            y, f, ynew = np.zeros(n), np.zeros(n), np.zeros(n)
            z, sig, P = np.zeros(1), np.zeros(1), np.zeros(1)
            H = (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1, 1)),
                 np.zeros((1, 1), np.int64), np.zeros((1, 1)))
            W, S = implicit.make_work(n), np.zeros(1, implicit.STATE_DTYPE)
            run(cold, y, f, z, sig, P, H, W, S, ynew)
            return y.copy(), S[0].copy()
        once()
        w, (y, s) = _best(once)
        out[cold] = (w, y, s)
        print(f"restarts, {label}, {n_ticks:,} ticks: {'cold' if cold else 'kept':4s} "
              f"{w * 1e3:7.1f} ms ({w / n_ticks * 1e6:6.2f} us/tick), steps {s['n_steps']}, "
              f"f evals {s['nfev']}, Jacobians {s['njev']}, LU {s['nlu']}")
    gain = out[True][0] / out[False][0]
    diff = np.abs(out[True][1] - out[False][1]).max()
    print(f"  cold / kept = {gain:.2f}; end states differ by {diff:.1e}")
    figures[f"{key}_cold_over_kept"] = round(gain, 2)
    figures[f"{key}_kept_us_per_tick"] = round(out[False][0] / n_ticks * 1e6, 2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, dt = 1e-3 only")
    ap.add_argument("--only", choices=("examples", "paper", "restarts"),
                    help="one part of the benchmark")
    args = ap.parse_args(argv)
    figures = {}
    if args.only in (None, "examples"):
        examples(_tests(), args.quick, figures)
    if args.only in (None, "paper"):
        paper(args.quick, figures)
    if args.only in (None, "restarts"):
        restarts(figures)
    print("RESULT " + " ".join(f"{k}={v}" for k, v in figures.items()))


if __name__ == "__main__":
    main()

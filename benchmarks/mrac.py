"""The paper's diagram against a hand-written numba loop of the same equations.

The loop below is an independent implementation of ../shared/MODEL.md, written here and
nowhere else: the master (eqs. 1-2), the slave's digital controller at every tick (eqs. 5-8,
the past deformed value of the previous tick, the response sampled at the tick), the DC motor
with the tissue (eqs. 3-4), and the same solver as the diagram run: fixed-step RK4, one step of
h = dt per controller cycle. Both runs must give the same trajectory (they are compared at every
recorded sample); the script prints both wall times, their ratio, and ends with a RESULT line.

    python benchmarks/mrac.py                       # dt = 1e-4, 30 s (the interpreted run: ~2 min)
    python benchmarks/mrac.py --interpreted-time 3  # interpreted over 3 s, scaled to 30 s
    python benchmarks/mrac.py --final-time 3        # quicker

Figures, each against the hand-written loop (the physical limit):

- compiled, warm: the diagram on ``--engine compiled`` with its code loaded (second run in
  this process);
- compiled, cold: a new process with an empty kernel cache (``BLOCKSIM_CACHE_DIR``), so the
  diagram's generated module and its kernels are compiled, timed from the start of
  ``blocksim.run`` to its return (the engine's own loop, engine/cloop.py, is compiled once per
  installation and cached by numba next to it: ``first_install_s`` also empties numba's cache,
  ``NUMBA_CACHE_DIR``, and times that);
- end to end: ``blocksim run diagrams/mrac_master_slave.yaml`` in a new process with a warm
  cache, writing its results (what Xcos does in 3.3 s);
- interpreted: the reference engine.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


@njit(cache=False)
def _derivs(t, x, U, qdd_des_unused, P):
    (A, w, LM, I, Cid, nu, S, R, L, Th, b, K, m, g, Aw, Bw, Cw, Dw) = P
    qM, qdM, qS, qdS, Qe = x[0], x[1], x[2], x[3], x[4]     # (x[5]: e_I, integrated only)
    qN = A * math.sin(w * t)
    qdN = A * w * math.cos(w * t)
    qddN = -A * w * w * math.sin(w * t)
    qdd_des_M = qddN + 2.0 * LM * (qdN - qdM) + LM * LM * (qN - qM)          # eq. (1)
    T_drag = -Cid * nu * nu * S * S * qdM                                      # eq. (2)
    qddM = (I * qdd_des_M + T_drag) / I
    wv = nu * qdS                                                              # eq. (4)
    r = wv / Dw
    Fw = -(Cw * r / (1.0 + abs(r)) - Aw * r ** 3 / (1.0 + (wv / Bw) ** 4))
    Qext = nu * S * Fw
    qddS = (Qe + Qext - b * qdS - m * g * S * math.sin(nu * qS)) / Th         # eq. (3)
    dQe = (-R * Qe - K * K * qdS + K * U) / L
    out = np.empty(6)
    out[0] = qdM
    out[1] = qddM
    out[2] = qdS
    out[3] = qddS
    out[4] = dQe
    out[5] = qM - qS
    return out, qddM, qddS


@njit(cache=False)
def hand_loop(n_ticks, dt, P, C, record_every):
    """The whole run: returns the recorded (t, qS, U) every ``record_every`` ticks."""
    (LS, Kc, Bc, Ac, adaptive) = C
    (A, w, LM, I, Cid, nu, S, R, L, Th, b, K, m, g, Aw, Bw, Cw, Dw) = P
    x = np.zeros(6)
    prev_req = 0.0                      # the delay's initial output: q''Req before the first tick
    n_rec = (n_ticks + record_every - 1) // record_every
    rec_t = np.empty(n_rec)
    rec_qS = np.empty(n_rec)
    rec_U = np.empty(n_rec)
    j = 0
    for k in range(n_ticks):
        t = k * dt
        # ---- at the tick: samples of the continuous signals at t_k ----------------------
        d0, qddM, qddS = _derivs(t, x, 0.0, 0.0, P)   # (U does not reach q'' or q''M)
        qM, qdM, qS, qdS, eI = x[0], x[1], x[2], x[3], x[5]
        qdd_des = qddM + LS ** 3 * eI + 3 * LS * LS * (qM - qS) + 3 * LS * (qdM - qdS)  # (5)
        if adaptive != 0.0:                                                   # eqs. (7)-(8)
            s = Ac * (qddS - qdd_des)
            s = -1.0 if s < -1.0 else (1.0 if s > 1.0 else s)
            qdd_req = (prev_req + Kc) * (1.0 + Bc * s) - Kc
        else:
            qdd_req = qdd_des
        qe_des = Th * qdd_req + b * qdS + m * g * S * math.sin(nu * qS) \
            + Cid * nu * nu * S * S * qdS                                      # eq. (6)
        U = (R / K) * qe_des + K * qdS
        if k % record_every == 0:
            rec_t[j] = t
            rec_qS[j] = qS
            rec_U[j] = U
            j += 1
        prev_req = qdd_req
        # ---- one RK4 step over the cycle with U held ------------------------------------
        h = dt
        k1, _, _ = _derivs(t, x, U, 0.0, P)
        k2, _, _ = _derivs(t + 0.5 * h, x + 0.5 * h * k1, U, 0.0, P)
        k3, _, _ = _derivs(t + 0.5 * h, x + 0.5 * h * k2, U, 0.0, P)
        k4, _, _ = _derivs((k + 1) * dt, x + h * k3, U, 0.0, P)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return rec_t, rec_qS, rec_U


@njit(cache=False, inline="always")
def _f(t, qM, qdM, qS, qdS, Qe, U, P):
    """The derivatives as scalars (no array): q'M, q''M, q'S, q''S, Q'e, e'I."""
    A, w, LM, I, Cid, nu, S = P[0], P[1], P[2], P[3], P[4], P[5], P[6]
    R, L, Th, b, K, m, g = P[7], P[8], P[9], P[10], P[11], P[12], P[13]
    Aw, Bw, Cw, Dw = P[14], P[15], P[16], P[17]
    swt = math.sin(w * t)
    qN = A * swt
    qdN = A * w * math.cos(w * t)
    qddN = -A * w * w * swt
    qddM = (I * (qddN + 2.0 * LM * (qdN - qdM) + LM * LM * (qN - qM))
            - Cid * nu * nu * S * S * qdM) / I
    wv = nu * qdS
    r = wv / Dw
    r2 = wv / Bw
    r2 *= r2
    Fw = -(Cw * r / (1.0 + abs(r)) - Aw * r * r * r / (1.0 + r2 * r2))
    qddS = (Qe + nu * S * Fw - b * qdS - m * g * S * math.sin(nu * qS)) / Th
    dQe = (-R * Qe - K * K * qdS + K * U) / L
    return qdM, qddM, qdS, qddS, dQe, qM - qS


@njit(cache=False)
def tight_loop(n_ticks, dt, P, C, record_every, rec_t, rec_qS, rec_U):
    """The same run as :func:`hand_loop`, the tightest we can write by hand (issue 15): the
    state in scalar locals (registers), the derivatives inlined and returning scalars,
    parameters at run time (the arrays P and C, not constants), nothing allocated (the
    recording goes into the caller's arrays), the same RK4 at h = dt. Returns the samples
    written."""
    LS, Kc, Bc, Ac, adaptive = C[0], C[1], C[2], C[3], C[4]
    Cid, nu, S, R, Th, b, K, m, g = P[4], P[5], P[6], P[7], P[9], P[10], P[11], P[12], P[13]
    qM = qdM = qS = qdS = Qe = eI = 0.0
    prev_req = 0.0
    j = 0
    h = dt
    for k in range(n_ticks):
        t = k * dt
        _, qddM, _, qddS, _, _ = _f(t, qM, qdM, qS, qdS, Qe, 0.0, P)
        qdd_des = qddM + LS ** 3 * eI + 3 * LS * LS * (qM - qS) + 3 * LS * (qdM - qdS)
        if adaptive != 0.0:
            s = Ac * (qddS - qdd_des)
            s = -1.0 if s < -1.0 else (1.0 if s > 1.0 else s)
            qdd_req = (prev_req + Kc) * (1.0 + Bc * s) - Kc
        else:
            qdd_req = qdd_des
        U = (R / K) * (Th * qdd_req + b * qdS + m * g * S * math.sin(nu * qS)
                       + Cid * nu * nu * S * S * qdS) + K * qdS
        if k % record_every == 0:
            rec_t[j] = t
            rec_qS[j] = qS
            rec_U[j] = U
            j += 1
        prev_req = qdd_req
        a1, a2, a3, a4, a5, a6 = _f(t, qM, qdM, qS, qdS, Qe, U, P)
        hh = 0.5 * h
        b1, b2, b3, b4, b5, b6 = _f(t + hh, qM + hh * a1, qdM + hh * a2, qS + hh * a3,
                                    qdS + hh * a4, Qe + hh * a5, U, P)
        c1, c2, c3, c4, c5, c6 = _f(t + hh, qM + hh * b1, qdM + hh * b2, qS + hh * b3,
                                    qdS + hh * b4, Qe + hh * b5, U, P)
        d1, d2, d3, d4, d5, d6 = _f((k + 1) * dt, qM + h * c1, qdM + h * c2, qS + h * c3,
                                    qdS + h * c4, Qe + h * c5, U, P)
        h6 = h / 6.0
        qM += h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        qdM += h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        qS += h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        qdS += h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
        Qe += h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
        eI += h6 * (a6 + 2.0 * b6 + 2.0 * c6 + d6)
    return j


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--final-time", type=float, default=30.0)
    ap.add_argument("--interpreted-time", type=float, default=None,
                    help="run the interpreted engine over this span only and scale its time "
                         "linearly to the final time (it costs ~4.5 ms per simulated ms)")
    ap.add_argument("--repeat", type=int, default=7,
                    help="timed runs of the hand-written loop and of the warm compiled run, "
                         "alternately; the best of each is reported")
    ap.add_argument("--no-first-install", action="store_true",
                    help="skip the run with an empty numba cache (about a minute)")
    args = ap.parse_args(argv)

    import blocksim
    from blocksim.engine.simulate import simulate

    dt, tf = args.dt, args.final_time
    model = blocksim.compile(ROOT / "diagrams" / "mrac_master_slave.yaml",
                             set={"dt": repr(dt), "final_time": repr(tf)},
                             solver={"method": "RK4", "step": dt})
    c = model.context
    P = (c["qN_amp"], c["qN_omega"], c["Lambda_M"], c["I_M"], c["C_id"], c["nu"], c["S"],
         c["R"], c["L"], c["Theta"], c["b"], c["K"], c["m"], c["g"], c["Aw"], c["Bw"], c["Cw"],
         c["Dw"])
    P = tuple(float(v) for v in P)
    C = tuple(float(v) for v in (c["Lambda_S"], c["Kc"], c["Bc"], c["Ac"], c["adaptive"]))
    n_ticks = int(round(tf / dt))
    every = max(1, int(round(1e-3 / dt)))           # the diagram records every 1e-3 s

    t0 = time.perf_counter()
    hand_loop(10, dt, P, C, every)                   # compile (numba) first
    t_compile = time.perf_counter() - t0
    Pa, Ca = np.array(P), np.array(C)
    n_rec = (n_ticks + every - 1) // every
    tt, tq, tu = np.empty(n_rec), np.empty(n_rec), np.empty(n_rec)
    tight_loop(10, dt, Pa, Ca, every, tt, tq, tu)
    from blocksim.engine.simulate import simulate_compiled
    # compiled, warm (this process: compile or load once, then time the later runs); the two
    # are timed alternately, best of --repeat each, so that the machine's drift (timings move
    # by up to 50 % over a day on a shared VM) affects both alike
    res = simulate_compiled(model)
    best = warm = tight = math.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        ht, hq, hu = hand_loop(n_ticks, dt, P, C, every)
        best = min(best, time.perf_counter() - t0)
        t0 = time.perf_counter()
        tight_loop(n_ticks, dt, Pa, Ca, every, tt, tq, tu)
        tight = min(tight, time.perf_counter() - t0)
        t0 = time.perf_counter()
        res = simulate_compiled(model)
        warm = min(warm, time.perf_counter() - t0)
    bt, bq, bu = res.t[:-1], res["qS"][:-1], res["U"][:-1]   # (blocksim also records tf)
    n = min(bt.size, ht.size)
    assert np.allclose(bt[:n], ht[:n], rtol=0, atol=1e-9), "time bases differ"
    dq = float(np.abs(bq[:n] - hq[:n]).max())
    dq_tight = float(np.abs(tq[:n] - hq[:n]).max())
    du = float(np.abs(bu[:n] - hu[:n]).max())

    cold = _cold_run(dt, tf, numba_cache=False)
    first = math.nan if args.no_first_install else _cold_run(dt, tf, numba_cache=True)
    cli = _cli_run()

    ti_span = args.interpreted_time or tf
    m_i = blocksim.compile(ROOT / "diagrams" / "mrac_master_slave.yaml",
                           set={"dt": repr(dt), "final_time": repr(ti_span)},
                           solver={"method": "RK4", "step": dt})
    t0 = time.perf_counter()
    res_i = simulate(m_i, engine="interpreted")
    t_interp = (time.perf_counter() - t0) * tf / ti_span
    k = min(res_i.t.size, res.t.size)
    d_ci = float(np.abs(res_i["qS"][:k] - res["qS"][:k]).max())

    print(f"MRAC diagram, dt = {dt:g} s, {tf:g} s: {n_ticks} controller ticks, RK4 with h = dt")
    print(f"  hand-written numba loop : {best:8.3f} s  ({best / n_ticks * 1e9:7.1f} ns/tick; "
          f"numba compile {t_compile:.2f} s)")
    print(f"  tight hand-written loop : {tight:8.3f} s  ({tight / n_ticks * 1e9:7.1f} ns/tick; "
          f"no allocation, scalars; its |qS - hand-written| = {dq_tight:.1e} rad)")
    print(f"  blocksim compiled, warm : {warm:8.3f} s  ({warm / n_ticks * 1e9:7.1f} ns/tick)   "
          f"warm / hand-written = {warm / best:.2f}, warm / tight = {warm / tight:.2f}")
    print(f"  compiled, cold          : {cold:8.3f} s  (new diagram structure: its module and "
          f"kernels compiled)")
    print(f"  first run after install : {first:8.3f} s  (numba's cache empty too)")
    print(f"  blocksim run (CLI, warm): {cli:8.3f} s  end to end, results written "
          f"(Xcos: 3.3 s)")
    scaled = f" (timed over {ti_span:g} s, scaled)" if ti_span != tf else ""
    print(f"  blocksim, interpreted   : {t_interp:8.3f} s  ({t_interp / n_ticks * 1e6:7.1f} "
          f"us/tick){scaled}   interpreted / hand-written = {t_interp / best:,.0f}")
    print(f"  same trajectory: compiled vs hand-written max |qS difference| = {dq:.2e} rad, "
          f"max |U difference| = {du:.2e} V over {n} samples; compiled vs interpreted "
          f"{d_ci:.2e} rad")
    print(f"RESULT hand_s={best:.4g} tight_s={tight:.4g} warm_s={warm:.4g} "
          f"warm_ratio={warm / best:.4g} warm_tight_ratio={warm / tight:.4g} "
          f"cold_s={cold:.4g} first_install_s={first:.4g} cli_s={cli:.4g} "
          f"interpreted_s={t_interp:.4g} interpreted_ratio={t_interp / best:.4g} "
          f"max_dq={dq:.3g} max_dU={du:.3g} ticks={n_ticks}")


_COLD = """
import sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, {root!r})
import blocksim
m = blocksim.compile({diagram!r}, set={{"dt": {dt!r}, "final_time": {tf!r}}},
                     solver={{"method": "RK4", "step": {dt}}})
t0 = time.perf_counter()
r = blocksim.run(m, engine="compiled")
print("COLD", time.perf_counter() - t0, r.solver["engine"])
"""


def _cold_run(dt, tf, numba_cache: bool) -> float:
    import os
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, BLOCKSIM_CACHE_DIR=d)
        if numba_cache:
            env["NUMBA_CACHE_DIR"] = d
        code = _COLD.format(root=str(ROOT), diagram=str(ROOT / "diagrams" /
                                                        "mrac_master_slave.yaml"),
                            dt=repr(dt), tf=repr(tf))
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True).stdout
    line = [ln for ln in out.splitlines() if ln.startswith("COLD")][-1].split()
    assert line[2] == "compiled", line
    return float(line[1])


def _cli_run() -> float:
    import shutil
    import subprocess
    import tempfile
    exe = shutil.which("blocksim") or str(Path(sys.executable).with_name("blocksim"))
    with tempfile.TemporaryDirectory() as d:
        cmd = [exe, "run", str(ROOT / "diagrams" / "mrac_master_slave.yaml"), "--out", d]
        subprocess.run(cmd, capture_output=True, check=True)     # warms the cache
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        return time.perf_counter() - t0


if __name__ == "__main__":
    main()

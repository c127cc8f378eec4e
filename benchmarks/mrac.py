"""The paper's diagram against a hand-written numba loop of the same equations.

The loop below is an independent implementation of ../shared/MODEL.md, written here and
nowhere else: the master (eqs. 1-2), the slave's digital controller at every tick (eqs. 5-8,
the past deformed value of the previous tick, the response sampled at the tick), the DC motor
with the tissue (eqs. 3-4), and the same solver as the diagram run: fixed-step RK4, one step of
h = dt per controller cycle. Both runs must give the same trajectory (they are compared at every
recorded sample); the script prints both wall times, their ratio, and ends with a RESULT line.

    python benchmarks/mrac.py                       # dt = 1e-4, 30 s (the interpreted run: ~2 min)
    python benchmarks/mrac.py --final-time 3        # quicker

The compiled execution path (issue 5) will add its warm and cold figures to this script; the
hand-written loop is the physical limit it is measured against.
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
    qM, qdM, qS, qdS, Qe, eI = x[0], x[1], x[2], x[3], x[4], x[5]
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--final-time", type=float, default=30.0)
    args = ap.parse_args(argv)

    import blocksim
    from engine.simulate import simulate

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
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        ht, hq, hu = hand_loop(n_ticks, dt, P, C, every)
        best = min(best, time.perf_counter() - t0)

    t0 = time.perf_counter()
    res = simulate(model)
    t_interp = time.perf_counter() - t0
    bt, bq, bu = res.t[:-1], res["qS"][:-1], res["U"][:-1]   # (blocksim also records tf)
    n = min(bt.size, ht.size)
    assert np.allclose(bt[:n], ht[:n], rtol=0, atol=1e-9), "time bases differ"
    dq = float(np.abs(bq[:n] - hq[:n]).max())
    du = float(np.abs(bu[:n] - hu[:n]).max())

    print(f"MRAC diagram, dt = {dt:g} s, {tf:g} s: {n_ticks} controller ticks, RK4 with h = dt")
    print(f"  hand-written numba loop : {best:8.3f} s  ({best / n_ticks * 1e9:7.1f} ns/tick; "
          f"numba compile {t_compile:.2f} s)")
    print(f"  blocksim, interpreted   : {t_interp:8.3f} s  ({t_interp / n_ticks * 1e6:7.1f} "
          f"us/tick)   interpreted / hand-written = {t_interp / best:,.0f}")
    print(f"  same trajectory: max |qS difference| = {dq:.2e} rad, max |U difference| = "
          f"{du:.2e} V over {n} samples")
    print(f"RESULT hand_s={best:.4g} interpreted_s={t_interp:.4g} "
          f"interpreted_ratio={t_interp / best:.4g} max_dq={dq:.3g} max_dU={du:.3g} "
          f"ticks={n_ticks}")


if __name__ == "__main__":
    main()

"""blocksim against bdsim and PathSim on two diagrams: wall times and trajectories.

``--model paper`` is the paper's MRAC master-slave diagram (diagrams/mrac_master_slave.yaml)
at dt = 1e-3 over 30 s, built from each peer's blocks in benchmarks/peers_paper.py (whose
docstring says which blocks, which custom ones, and how each peer's holds and delay are
timed); ``--model msd`` is the mass-spring-damper described here; ``--model all`` (default)
runs both, msd first (about 4 minutes in all, most of it the peers). The RESULT line carries
the msd keys below and the paper's ``paper_*`` ones.

The msd diagram (benchmarks/peers_diagram.yaml, 15 blocks) is built block for block in each
simulator: a mass-spring-damper m x'' = u - c x' - k x (two integrators, three gains, a sum)
under a discrete PD law. The error e = r - x, r = sin(2 pi f t), is sampled every T = 1e-4 s,
a unit delay keeps the previous sample, and u_k = Kp e_k + Kd (e_k - e_{k-1}) / T is held
(zero-order hold) until the next tick. 10 s = 100,000 controller ticks. The parameters are
read from the YAML file and handed to the peers, so the three diagrams cannot drift apart.

What each simulator uses (one RK4 step of h = T per controller period in all three):

- blocksim: ``solver: {method: RK4, step: T}``; ``clock`` -> ``samphold`` -> ``unit_delay``;
  gains and sums. Run in this process with ``blocksim.run(d, engine=...)`` (the compiled
  engine: one warm-up run, then a timed run; the cold time is the first run's). Recorded
  every 0.01 s (``record: {every: 0.01}``).
- bdsim: its integration backend is always ``scipy.integrate.solve_ivp``, between clock
  ticks. solve_ivp accepts an ``OdeSolver`` subclass as ``method``, so the driver passes a
  fixed-step classical RK4 one (written in the driver, about 30 lines, one step per tick
  interval) through ``run(solver_args={"method": RK4, "max_step": T})``; ``--bdsim-method
  RK45`` (or any solve_ivp name) uses scipy's own method instead, with rtol 1e-10,
  atol 1e-12. ``CLOCK`` -> ``ZOH`` (the sample) -> ``ZOH`` (the previous sample: at a tick
  bdsim computes every clocked block's next state from the values *before* the tick, so
  the second ZOH takes e_{k-1}, as a unit delay); ``WAVEFORM(sine)``, ``GAIN``, ``SUM``,
  ``INTEGRATOR``. Recorded at every step (= tick).
- PathSim: ``Simulation(dt=T, Solver=pathsim.solvers.RK4)``, ``run(adaptive=False)``.
  PathSim has no separate clock block: discrete blocks carry their own schedule. The
  sample-and-hold with the previous sample is ``TappedDelay(N=2, T)`` on e (outputs e_k,
  e_{k-1}); two chained ``SampleHold`` blocks would depend on the order in which PathSim
  resolves two events at the same instant. ``SinusoidalSource``, ``Amplifier``, ``Adder``,
  ``Integrator``, ``Scope`` (every step).

Conventions checked to agree: the held value between t_k and t_{k+1} is u(t_k) in all three,
computed from the plant's state at t_k. bdsim's clock fires first at t = T, not at t = 0
(blocksim and PathSim sample at t = 0 too); with r(0) = x(0) = 0 the sample at 0 is 0, the
hold's initial value, so the trajectories are the same. The peers' trajectories (every step)
are interpolated linearly onto blocksim's 0.01 s grid; the grid falls on step points, so the
interpolation adds only rounding. Measured: bdsim within 1e-13 of blocksim over 10 s; PathSim
within 1e-12 over 1 s and 5e-11 over 10 s, because PathSim accumulates its clock (t += dt,
~1e-12 s of drift after 100,000 steps) and reads the sine at those times: rounding, not
semantics (its ticks themselves land on the exact schedule).

    python benchmarks/peers.py                                 # both models (~4 minutes)
    python benchmarks/peers.py --model paper                   # the paper's model, 30 s
    python benchmarks/peers.py --model msd --final-time 1      # quick: 10,000 ticks
    python benchmarks/peers.py --engine interpreted --venv /tmp/peers-venv

The peers are installed from PyPI (``pip install bdsim pathsim``) into a venv of their own
(``--venv``, default benchmarks/.peers-venv, which ignores itself for git), only if they do
not import there yet, and each runs in a subprocess with that venv's python: a driver written
to a temporary file prints nothing we parse but writes a JSON file (wall time of the run
proper, without imports and diagram building; steps; the trajectory on the grid). No peer
code is copied here. A peer that fails to install or run is reported and skipped (``nan``).
Ends with ``RESULT bdsim_ratio=... pathsim_ratio=... bdsim_maxdiff=... pathsim_maxdiff=...
blocksim_s=... bdsim_s=... pathsim_s=...`` (ratio = peer time / blocksim time; maxdiff = the
largest |difference| of x and x' from blocksim's over the grid), then, for the paper's
model, ``paper_blocksim_s paper_{bdsim,pathsim}_{ratio,s,maxdiff,maxdiff_U}`` (maxdiff: of
q^M and q^S [rad]; maxdiff_U: of the held voltage [V]).
"""
from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
DIAGRAM = Path(__file__).resolve().parent / "peers_diagram.yaml"
FULL_TIME = 10.0
GRID_DT = 0.01
PARAMS = ("T", "m", "c", "k", "Kp", "Kd", "f")

# --------------------------------------------------------------------------------------
# Driver scripts, run with the peers' venv python: argv = params.json out.json
# --------------------------------------------------------------------------------------

_COMMON = r'''
import json, sys, time
import numpy as np
params_path, out_path = sys.argv[1], sys.argv[2]
sys.argv = sys.argv[:1]          # bdsim reads options from sys.argv
P = json.load(open(params_path))
T, m, c, k, Kp, Kd, f = (P[n] for n in ("T", "m", "c", "k", "Kp", "Kd", "f"))
tf, grid = P["final_time"], np.asarray(P["grid"])

def finish(name, version, solver, build_s, wall_s, t, x, v, steps, rhs=None):
    t = np.asarray(t, float)
    out = {"name": name, "version": version, "solver": solver, "build_s": build_s,
           "wall_s": wall_s, "steps": int(steps), "rhs_evaluations": rhs,
           "t_end": float(t[-1]),
           "x": np.interp(grid, t, np.asarray(x, float)).tolist(),
           "v": np.interp(grid, t, np.asarray(v, float)).tolist()}
    json.dump(out, open(out_path, "w"))
'''

#: a fixed-step RK4 for bdsim, in scipy's OdeSolver form (bdsim integrates with solve_ivp);
#: the paper's driver (peers_paper.py) uses it too
BDSIM_RK4 = r'''
class RK4(OdeSolver):
    """Classical RK4 with a fixed step max_step; the last step of an interval lands on
    t_bound exactly (bdsim integrates from tick to tick, so one step per tick)."""
    nfev_total = 0

    def __init__(self, fun, t0, y0, t_bound, vectorized=False, max_step=np.inf, **extra):
        super().__init__(fun, t0, y0, t_bound, vectorized)
        self.hmax = float(max_step)
        self.t_old = self.y_old = None

    def _step_impl(self):
        t, y = self.t, self.y
        rem = self.t_bound - t
        if rem <= self.hmax * (1 + 1e-9):
            h, tn = rem, self.t_bound
        else:
            h, tn = self.hmax, t + self.hmax
        k1 = self.fun(t, y)
        k2 = self.fun(t + 0.5 * h, y + 0.5 * h * k1)
        k3 = self.fun(t + 0.5 * h, y + 0.5 * h * k2)
        k4 = self.fun(tn, y + h * k3)
        RK4.nfev_total += 4
        self.t_old, self.y_old = t, y
        self.t, self.y = tn, y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return True, None

    def _dense_output_impl(self):
        return _Linear(self.t_old, self.t, self.y_old, self.y)

class _Linear(DenseOutput):
    def __init__(self, t0, t1, y0, y1):
        super().__init__(t0, t1)
        self.y0, self.y1 = y0, y1

    def _call_impl(self, t):
        s = (np.asarray(t) - self.t_old) / (self.t - self.t_old)
        if np.ndim(s):
            return self.y0[:, None] * (1 - s) + self.y1[:, None] * s
        return self.y0 * (1 - s) + self.y1 * s
'''

BDSIM_DRIVER = _COMMON + r'''
from importlib.metadata import version
import bdsim
from scipy.integrate import OdeSolver, DenseOutput

''' + BDSIM_RK4 + r'''
method = P["bdsim_method"]
t0 = time.perf_counter()
sim = bdsim.BDSim(banner=False, graphics=False, animation=False, progress=False, quiet=True)
bd = sim.blockdiagram()
clock = bd.clock(T, unit="s")
ref = bd.WAVEFORM(wave="sine", freq=f, amplitude=1.0, name="ref")
err = bd.SUM("+-", name="err")
hold = bd.ZOH(clock, x0=0.0, name="hold")
prev = bd.ZOH(clock, x0=0.0, name="prev")
diff = bd.SUM("+-", name="diff")
kp = bd.GAIN(Kp, name="kp")
kd = bd.GAIN(Kd / T, name="kd")
ctrl = bd.SUM("++", name="ctrl")
force = bd.SUM("+--", name="force")
invm = bd.GAIN(1.0 / m, name="invm")
vel = bd.INTEGRATOR(x0=0.0, name="vel")
pos = bd.INTEGRATOR(x0=0.0, name="pos")
damp = bd.GAIN(c, name="damp")
spring = bd.GAIN(k, name="spring")
bd.connect(ref, err[0]); bd.connect(pos, err[1])
bd.connect(err, hold); bd.connect(hold, prev)
bd.connect(hold, diff[0]); bd.connect(prev, diff[1])
bd.connect(hold, kp); bd.connect(diff, kd)
bd.connect(kp, ctrl[0]); bd.connect(kd, ctrl[1])
bd.connect(ctrl, force[0]); bd.connect(damp, force[1]); bd.connect(spring, force[2])
bd.connect(force, invm); bd.connect(invm, vel); bd.connect(vel, pos)
bd.connect(vel, damp); bd.connect(pos, spring)
bd.compile(verbose=False)
build_s = time.perf_counter() - t0
if method == "RK4":
    args = {"method": RK4, "max_step": T}
    solver = "fixed-step RK4 (an OdeSolver class given to solve_ivp), h = %g" % T
else:
    args = {"method": method, "max_step": T, "rtol": 1e-10, "atol": 1e-12}
    solver = "solve_ivp %s, rtol 1e-10, atol 1e-12, max_step %g" % (method, T)
t0 = time.perf_counter()
out = sim.run(bd, T=tf, solver_args=args)
wall_s = time.perf_counter() - t0
names = [str(n) for n in out.xnames]
ix = next(i for i, n in enumerate(names) if "pos" in n)
iv = next(i for i, n in enumerate(names) if "vel" in n)
finish("bdsim", version("bdsim"), solver, build_s, wall_s, out.t, out.x[:, ix],
       out.x[:, iv], len(out.t) - 1, RK4.nfev_total if method == "RK4" else None)
'''

PATHSIM_DRIVER = _COMMON + r'''
from importlib.metadata import version
from pathsim import Simulation, Connection
from pathsim.blocks import (SinusoidalSource, Adder, TappedDelay, Amplifier, Integrator,
                            Scope)
from pathsim.solvers import RK4

t0 = time.perf_counter()
ref = SinusoidalSource(frequency=f, amplitude=1.0, phase=0.0)
err = Adder("+-")
taps = TappedDelay(N=2, T=T, tau=0.0)         # sample-and-hold: e_k (out 0), e_{k-1} (out 1)
diff = Adder("+-")
kp = Amplifier(Kp)
kd = Amplifier(Kd / T)
ctrl = Adder("++")
force = Adder("+--")
invm = Amplifier(1.0 / m)
vel = Integrator(0.0)
pos = Integrator(0.0)
damp = Amplifier(c)
spring = Amplifier(k)
scope = Scope()
blocks = [ref, err, taps, diff, kp, kd, ctrl, force, invm, vel, pos, damp, spring, scope]
connections = [
    Connection(ref[0], err[0]),
    Connection(pos[0], err[1], spring[0], scope[0]),
    Connection(err[0], taps[0]),
    Connection(taps[0], diff[0], kp[0]),
    Connection(taps[1], diff[1]),
    Connection(diff[0], kd[0]),
    Connection(kp[0], ctrl[0]),
    Connection(kd[0], ctrl[1]),
    Connection(ctrl[0], force[0]),
    Connection(damp[0], force[1]),
    Connection(spring[0], force[2]),
    Connection(force[0], invm[0]),
    Connection(invm[0], vel[0]),
    Connection(vel[0], pos[0], damp[0], scope[1]),
]
sim = Simulation(blocks, connections, dt=T, Solver=RK4, log=False)
build_s = time.perf_counter() - t0
t0 = time.perf_counter()
sim.run(duration=tf, adaptive=False)
wall_s = time.perf_counter() - t0
t, data = scope.read()
data = np.asarray(data)
finish("pathsim", version("pathsim"), "pathsim.solvers.RK4, fixed dt = %g" % T, build_s,
       wall_s, t, data[0], data[1], len(t) - 1)
'''

DRIVERS = {"bdsim": BDSIM_DRIVER, "pathsim": PATHSIM_DRIVER}


# --------------------------------------------------------------------------------------
# The peers' venv
# --------------------------------------------------------------------------------------

def venv_python(venv: Path) -> Path:
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def _imports(py: Path, module: str) -> bool:
    try:
        r = subprocess.run([str(py), "-c", f"import {module}"], capture_output=True,
                           timeout=300, env=_clean_env())
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


def _clean_env() -> dict:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    env.pop("VIRTUAL_ENV", None)
    env["MPLBACKEND"] = "Agg"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def ensure_peers(venv: Path, peers: list[str], install: bool) -> tuple[Path | None, dict]:
    """Create the venv and pip-install the peers missing from it. Returns the venv's python
    and {peer: reason} for the peers that cannot be used."""
    failed: dict[str, str] = {}
    py = venv_python(venv)
    if not py.exists():
        if not install:
            return None, {p: f"no venv at {venv} (and --no-install)" for p in peers}
        print(f"creating the peers' venv {venv}")
        r = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True,
                           text=True)
        if r.returncode != 0 or not py.exists():
            why = f"python -m venv {venv} failed: {(r.stderr or r.stdout).strip()[-500:]}"
            return None, {p: why for p in peers}
    try:                                   # a venv inside the repo must not be committed
        (venv / ".gitignore").write_text("*\n")
    except OSError:
        pass
    for peer in peers:
        if _imports(py, peer):
            continue
        if not install:
            failed[peer] = f"{peer} does not import in {venv} (and --no-install)"
            continue
        print(f"installing {peer} into {venv} (pip install {peer}) ...", flush=True)
        r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                            peer], capture_output=True, text=True, env=_clean_env())
        if r.returncode != 0 or not _imports(py, peer):
            lines = [ln for ln in (r.stderr + r.stdout).splitlines()
                     if ln.strip() and "is ignored: it is neither" not in ln]
            failed[peer] = f"pip install {peer} failed: " + " | ".join(lines[-5:])
    return py, failed


def run_peer(py: Path, peer: str, params: dict, timeout: float, drivers: dict | None = None) -> dict:
    """Run a driver (of ``drivers``, default this module's) in a subprocess; returns its JSON,
    or {"error": why}."""
    with tempfile.TemporaryDirectory(prefix=f"peers-{peer}-") as tmp:
        tmp = Path(tmp)
        (tmp / "driver.py").write_text((drivers or DRIVERS)[peer])
        (tmp / "params.json").write_text(json.dumps(params))
        out = tmp / "out.json"
        t0 = time.perf_counter()
        try:
            r = subprocess.run([str(py), str(tmp / "driver.py"), str(tmp / "params.json"),
                                str(out)], capture_output=True, text=True, cwd=tmp,
                               timeout=timeout, env=_clean_env())
        except subprocess.TimeoutExpired:
            return {"error": f"timed out after {timeout:g} s"}
        total = time.perf_counter() - t0
        if r.returncode != 0 or not out.exists():
            tail = "\n".join((r.stderr or r.stdout).strip().splitlines()[-8:])
            return {"error": f"driver exited {r.returncode}:\n{textwrap.indent(tail, '    ')}"}
        res = json.loads(out.read_text())
        res["process_s"] = total
        return res


# --------------------------------------------------------------------------------------
# blocksim
# --------------------------------------------------------------------------------------

def run_blocksim(engine: str, tf: float) -> dict:
    import blocksim

    d = blocksim.load(str(DIAGRAM))
    ctx = blocksim.compile(d).context
    params = {n: float(ctx[n]) for n in PARAMS}
    takes_engine = "engine" in inspect.signature(blocksim.run).parameters
    if takes_engine:
        kw, used = {"engine": engine}, engine
    else:
        kw, used = {}, "interpreted (the default)"
        print(f"note: blocksim.run() takes no engine= yet; running without it "
              f"(--engine {engine} ignored)")
    runs = 2 if (takes_engine and engine == "compiled") else 1
    times, res = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        res = blocksim.run(d, final_time=tf, **kw)
        times.append(time.perf_counter() - t0)
    return {"params": params, "engine": used, "runs": runs, "cold_s": times[0],
            "wall_s": times[-1],
            "t": np.asarray(res.t, float), "x": np.asarray(res["x"], float),
            "v": np.asarray(res["v"], float), "steps": res.stats.steps,
            "rhs_evaluations": res.stats.rhs_evaluations, "sim_s": res.stats.wall_time}


# --------------------------------------------------------------------------------------

def _fmt(v: float, spec: str = ".4g") -> str:
    return "nan" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=("paper", "msd", "all"), default="all",
                    help="paper: the MRAC master-slave diagram (benchmarks/peers_paper.py); "
                         "msd: the mass-spring-damper; all (default): both, msd first")
    ap.add_argument("--final-time", type=float, default=None,
                    help="simulated time for everyone [s] (default 10 for msd, 30 for paper)")
    ap.add_argument("--engine", choices=("compiled", "interpreted"), default="compiled",
                    help="blocksim's engine for msd (the paper's model: compiled)")
    ap.add_argument("--venv", type=Path, default=Path(__file__).resolve().parent / ".peers-venv",
                    help="the peers' venv (created and filled if needed)")
    ap.add_argument("--no-install", action="store_true", help="never create or pip-install")
    ap.add_argument("--peers", default="bdsim,pathsim", help="comma-separated subset")
    ap.add_argument("--bdsim-method", default="RK4",
                    help="msd: RK4 (fixed step, default) or a solve_ivp method name, e.g. RK45")
    ap.add_argument("--repeats", type=int, default=5,
                    help="paper: blocksim's warm runs, the best is the reference (default 5)")
    ap.add_argument("--pathsim-delay", choices=("tau", "early"), default="tau",
                    help="paper: PathSim's Delay(tau = dt) as the diagram says (default), or "
                         "the 'early' diagnostic (tau = dt (1 - 1e-9); peers_paper.py)")
    ap.add_argument("--timeout", type=float, default=None,
                    help="per peer [s] (default 600 + 120 per simulated second)")
    args = ap.parse_args(argv)
    peers = [p.strip() for p in args.peers.split(",") if p.strip()]
    for p in peers:
        if p not in DRIVERS:
            ap.error(f"unknown peer {p!r} (bdsim, pathsim)")
    fields: dict = {}
    if args.model in ("msd", "all"):
        fields.update(main_msd(args, peers, args.final_time or FULL_TIME))
    if args.model in ("paper", "all"):
        import peers_paper

        tf = args.final_time or peers_paper.FULL_TIME
        py, failed = ensure_peers(args.venv, peers, not args.no_install)
        fields.update(peers_paper.main_paper(
            py, failed, peers, tf, run_peer, args.timeout or 600 + 120 * tf, args.repeats,
            args.pathsim_delay))
    print("RESULT " + " ".join(f"{k}={_fmt(v, '.3g' if 'maxdiff' in k else '.4g')}"
                               for k, v in fields.items()))


def main_msd(args, peers: list[str], tf: float) -> dict:
    """The mass-spring-damper comparison; prints its table, returns its RESULT fields."""
    timeout = args.timeout or 600 + 120 * tf
    scale = FULL_TIME / tf

    # blocksim first: its grid and parameters are the reference
    try:
        bs = run_blocksim(args.engine, tf)
        bs_error = None
    except Exception as exc:                                   # noqa: BLE001
        bs, bs_error = None, f"{type(exc).__name__}: {exc}"
        print(f"blocksim failed: {bs_error}")
    if bs is not None:
        params, grid = bs["params"], bs["t"]
    else:
        import blocksim
        ctx = blocksim.compile(blocksim.load(str(DIAGRAM))).context
        params = {n: float(ctx[n]) for n in PARAMS}
        grid = np.arange(int(round(tf / GRID_DT)) + 1) * GRID_DT
    n_ticks = int(round(tf / params["T"]))
    print(f"=== the mass-spring-damper, diagram {DIAGRAM.name}: {tf:g} s, {n_ticks:,} ticks of T = {params['T']:g} s, "
          f"{grid.size} compared samples (every {GRID_DT:g} s)")

    py, failed = ensure_peers(args.venv, peers, not args.no_install)
    results: dict[str, dict] = {}
    for peer in peers:
        if peer in failed:
            results[peer] = {"error": failed[peer]}
        else:
            print(f"running {peer} ...", flush=True)
            results[peer] = run_peer(py, peer, dict(params, final_time=tf, grid=grid.tolist(),
                                                   bdsim_method=args.bdsim_method), timeout)
        if "error" in results[peer]:
            print(f"{peer}: {results[peer]['error']}")

    # ---- the table ---------------------------------------------------------------------
    print()
    if bs is not None:
        print(f"blocksim  engine {bs['engine']}: RK4 h = {params['T']:g}, {bs['steps']:,} steps, "
              f"{bs['rhs_evaluations']:,} rhs evaluations; cold {bs['cold_s']:.3f} s"
              + (f", warm {bs['wall_s']:.3f} s" if bs["runs"] > 1 else "")
              + f" (simulate alone {bs['sim_s']:.3f} s)")
    for peer in peers:
        r = results[peer]
        if "error" not in r:
            print(f"{peer:<9} {r['version']}: {r['solver']}; {r['steps']:,} steps"
                  + (f", {r['rhs_evaluations']:,} rhs evaluations" if r.get("rhs_evaluations")
                     else "") + f"; diagram built in {r['build_s']:.3f} s")
    print()
    hdr = (f"{'simulator':<10}{'time [s]':>10}{'/ blocksim':>12}{'max|dx|':>11}{'max|dv|':>11}"
           f"{'ticks/s':>11}{'10 s run [s]':>14}")
    print(hdr)
    print("-" * len(hdr))
    bs_s = bs["wall_s"] if bs is not None else float("nan")
    if bs is not None:
        print(f"{'blocksim':<10}{bs_s:>10.3f}{1.0:>12.2f}{0.0:>11.1e}{0.0:>11.1e}"
              f"{n_ticks / bs_s:>11,.0f}{bs_s * scale:>14.1f}")
    summary = {}
    for peer in peers:
        r = results[peer]
        if "error" in r:
            summary[peer] = (float("nan"), float("nan"), float("nan"))
            print(f"{peer:<10}{'failed':>10}")
            continue
        s = r["wall_s"]
        if bs is not None:
            dx = float(np.max(np.abs(np.asarray(r["x"]) - bs["x"])))
            dv = float(np.max(np.abs(np.asarray(r["v"]) - bs["v"])))
        else:
            dx = dv = float("nan")
        summary[peer] = (s / bs_s, max(dx, dv), s)
        print(f"{peer:<10}{s:>10.3f}{s / bs_s:>12.2f}{dx:>11.1e}{dv:>11.1e}"
              f"{n_ticks / s:>11,.0f}{s * scale:>14.1f}")
        if max(dx, dv) > 1e-6:
            print(f"  note: {peer} differs from blocksim by more than 1e-6: the diagrams do "
                  f"not compute the same thing (hold convention, solver?)")
    if tf != FULL_TIME:
        print(f"(last column: projected for the full {FULL_TIME:g} s, linear in the ticks)")
    if bs is not None:
        print(f"blocksim x({grid[-1]:g}) = {bs['x'][-1]:.12g}, x'({grid[-1]:g}) = "
              f"{bs['v'][-1]:.12g}")

    b, p = summary.get("bdsim", (float("nan"),) * 3), summary.get("pathsim", (float("nan"),) * 3)
    return {"bdsim_ratio": b[0], "pathsim_ratio": p[0], "bdsim_maxdiff": b[1],
            "pathsim_maxdiff": p[1], "blocksim_s": bs_s, "bdsim_s": b[2], "pathsim_s": p[2]}


if __name__ == "__main__":
    main()

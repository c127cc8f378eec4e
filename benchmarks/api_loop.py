"""The compile-once, change-the-gain loop from Python, and what the default engine (``auto``)
makes of it (issue 33; the rule is engine/simulate.py's ``auto_watch``, docs/solvers.md,
"Engines").

    python benchmarks/api_loop.py            # about a minute on 2 cores (one new compile)
    python benchmarks/api_loop.py --quick    # without the new structure and the Xcos file

The diagram is benchmarks/api_loop.yaml (a DC motor's speed under a 1 ms discrete PI, 2 s);
every loop is 20 runs with another Kp each. Each figure is measured in a new process, as a
script or a notebook starts:

- ``warm``: the structure's machine code is on disk (a first child compiled it, and the
  ahead-of-time library blocksim.run then builds in the background is waited for):
  ``default_first_s``, the loop ``blocksim.run(d, set={"Kp": kp})`` on the default engine in
  a fresh process (it loads the machine code);
  ``compiled_s``, the same loop with ``engine="compiled"`` after a warm-up run in that process
  (the baseline, what the issue measured); ``compiled_fresh_s``, that loop and its warm-up
  in a fresh process (what a script on ``engine="compiled"`` takes from the same start);
  ``default_rest_over_compiled``, the default loop's runs after its first (which pays the
  process's imports and loads the code) against the baseline's; ``default_s``, the default loop again in that
  process; ``model_run_s``, ``m = blocksim.compile(d)`` once and ``m.run(set={"Kp": kp})``
  (rebound, not compiled again); ``interpreted_run_s``, one interpreted run (three, best);
  and their ratios: ``default_first_over_compiled_fresh`` (from the same start) and
  ``default_rest_over_compiled`` (the runs after the first) are the target, 2 or less;
  ``default_first_over_compiled`` also counts the fresh process's imports; ``numba_*``,
  the same with ``BLOCKSIM_AOT=0`` (numba loads the machine code: its import, once per
  process, is most of the first run);
- ``new`` (not with ``--quick``): the same default loop on a structure compiled nowhere yet
  (a fresh ``BLOCKSIM_CACHE_DIR``): the engine of each run, the loop's seconds, and the best
  of the two plans in hindsight, all interpreted or compiled from the first run
  (``new_over_best``: the rule keeps it within 2);
- ``xcos`` (not with ``--quick``): the paper's diagram exported to Xcos (``blocksim export``,
  LSodar) and run through ``blocksim.run`` on the default engine, warm, against its YAML
  diagram with the same solver (``xcos_over_yaml``: the reading of the file included, and
  without it).

``cost_*``: the auto engine's one-time costs (engine/simulate.py's constants), each measured
in a fresh process: numba's import, its registries and the compiled loop loaded from its
cache, the structure's code from numba's cache and from its ahead-of-time library, the
interpreted loop made from its text.

Ends with ``RESULT key=value ...``; absolute times depend on the machine's load (printed).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "benchmarks" / "api_loop.yaml"
MRAC = ROOT / "diagrams" / "mrac_master_slave.yaml"
GAINS = [0.1 + 0.02 * k for k in range(20)]


def child(phase: str, env=None) -> dict:
    p = subprocess.run([sys.executable, __file__, "--child", phase], capture_output=True,
                       text=True, env=env, stdin=subprocess.DEVNULL)
    if p.returncode != 0:
        raise SystemExit(f"child {phase} failed:\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def loop(run, engine=None, first=None):
    """20 runs with another Kp each: their seconds and engines (``first``: a dict that
    receives the first run's seconds)."""
    t0 = time.perf_counter()
    engines = []
    for kp in GAINS:
        kw = {} if engine is None else {"engine": engine}
        r = run(set={"Kp": kp}, **kw)
        assert r.context["Kp"] == kp
        engines.append(r.solver["engine"][0])
        if first is not None and len(engines) == 1:
            first["s"] = time.perf_counter() - t0
    return time.perf_counter() - t0, "".join(engines)


def phase_prepare() -> dict:
    import blocksim
    from blocksim.engine.native import aot
    r = blocksim.run(DIAGRAM, engine="compiled", final_time=0.01)
    return {"aot_dir": str(aot.directory()), "structure": r.solver["structure"]}


def wait_for_builds(d: Path, limit_s: float = 600.0) -> None:
    """Until no ahead-of-time library is being built in ``d`` (the one blocksim.run starts
    after a run numba loaded): its build would take the other core from the figures."""
    t0 = time.perf_counter()
    while list(d.glob("*.lock")) and time.perf_counter() - t0 < limit_s:
        time.sleep(0.5)


def phase_warm() -> dict:
    import blocksim
    d = blocksim.load(DIAGRAM)
    out, first = {}, {}
    out["default_first_s"], out["default_first_engines"] = loop(
        lambda **kw: blocksim.run(d, **kw), first=first)
    out["default_first_run_s"] = first["s"]
    blocksim.run(d, engine="compiled")                      # (the baseline's warm-up)
    out["compiled_s"], _ = loop(lambda **kw: blocksim.run(d, **kw), engine="compiled")
    out["default_s"], out["default_engines"] = loop(lambda **kw: blocksim.run(d, **kw))
    m = blocksim.compile(d)
    m.run(set={"Kp": 0.3})
    out["model_run_s"], out["model_run_engines"] = loop(m.run)
    best = float("inf")
    for _ in range(3):
        best = min(best, blocksim.run(d, engine="interpreted").stats.wall_time)
    out["interpreted_run_s"] = best
    return out


def phase_costs() -> dict:
    """The auto engine's one-time costs (engine/simulate.py's constants), in a fresh process:
    numba's import, its registries and the compiled loop from its cache, a structure's code
    from numba's cache and from its ahead-of-time library (in another fresh process, below),
    the interpreted loop made from its text."""
    import blocksim
    from blocksim.engine.native import codegen
    m = blocksim.compile(DIAGRAM)
    plan = codegen.generate(m)
    out = {}

    def timed(name, fn):
        t = time.perf_counter()
        fn()
        out[name] = time.perf_counter() - t
    timed("cost_numba_import_s", lambda: __import__("numba"))
    timed("cost_numba_load_s", lambda: __import__("blocksim.engine.run.loop"))
    timed("cost_load_s", lambda: codegen.load_module(plan))
    from blocksim.engine.run import pymode
    timed("cost_py_loop_s", pymode.loop)
    return out


def phase_aot_cost() -> dict:
    import blocksim
    from blocksim.engine.native import aot, codegen
    plan = codegen.generate(blocksim.compile(DIAGRAM))
    t = time.perf_counter()
    lib = aot.load(plan.key, aot.specialisation(plan.C[0]))
    return {"cost_aot_load_s": time.perf_counter() - t if lib is not None else float("nan")}


def phase_compiled_fresh() -> dict:
    """The loop on ``engine="compiled"`` in a fresh process, its warm-up run included."""
    import blocksim
    d = blocksim.load(DIAGRAM)
    t0 = time.perf_counter()
    blocksim.run(d, engine="compiled")
    loop(lambda **kw: blocksim.run(d, **kw), engine="compiled")
    return {"compiled_fresh_s": time.perf_counter() - t0}


def phase_new() -> dict:
    import blocksim
    d = blocksim.load(DIAGRAM)
    out = {}
    walls = []
    t0 = time.perf_counter()
    engines = []
    for kp in GAINS:
        t = time.perf_counter()
        r = blocksim.run(d, set={"Kp": kp})
        walls.append(time.perf_counter() - t)
        engines.append(r.solver["engine"][0])
    out["new_s"] = time.perf_counter() - t0
    out["new_engines"] = "".join(engines)
    first_c = engines.index("c") if "c" in engines else None
    interp = [w for w, e in zip(walls, engines) if e == "i"]
    out["new_interpreted_run_s"] = min(interp) if interp else float("nan")
    out["new_compiling_run_s"] = walls[first_c] if first_c is not None else float("nan")
    later = walls[first_c + 1:] if first_c is not None else []
    out["new_compiled_run_s"] = min(later) if later else float("nan")
    return out


def phase_xcos() -> dict:
    import blocksim
    xcos = os.environ["API_LOOP_XCOS"]
    yaml_kw = {"solver": {"method": "auto"}}      # (the import's method for LSodar)
    blocksim.run(xcos)
    blocksim.run(MRAC, **yaml_kw)
    out = {"xcos_s": float("inf"), "yaml_s": float("inf"), "xcos_run_s": float("inf"),
           "yaml_run_s": float("inf")}
    for _ in range(3):
        for name, run in (("xcos", lambda: blocksim.run(xcos)),
                          ("yaml", lambda: blocksim.run(MRAC, **yaml_kw))):
            t = time.perf_counter()
            r = run()
            out[f"{name}_s"] = min(out[f"{name}_s"], time.perf_counter() - t)
            out[f"{name}_run_s"] = min(out[f"{name}_run_s"], r.stats.wall_time)
            out[f"{name}_engine"] = r.solver["engine"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--child")
    args = ap.parse_args()
    if args.child:
        print(json.dumps(globals()[f"phase_{args.child}"]()))
        return
    print(f"load average before: {os.getloadavg()}", flush=True)
    res = {}
    prep = child("prepare")
    wait_for_builds(Path(prep["aot_dir"]))
    no_aot = dict(os.environ, BLOCKSIM_AOT="0")
    numba = child("warm", no_aot)
    res["numba_default_first_s"] = numba["default_first_s"]
    res["numba_compiled_s"] = numba["compiled_s"]
    res["numba_compiled_fresh_s"] = child("compiled_fresh", no_aot)["compiled_fresh_s"]
    res["numba_default_first_over_compiled_fresh"] = (numba["default_first_s"]
                                                      / res["numba_compiled_fresh_s"])
    res.update(child("costs", no_aot))
    res.update(child("aot_cost"))
    print("one-time costs: " + ", ".join(f"{k[5:-2].replace('_', ' ')} {v:.3f} s"
                                         for k, v in res.items() if k.startswith("cost_")),
          flush=True)
    res.update(child("warm"))
    res.update(child("compiled_fresh"))
    res["default_first_over_compiled"] = res["default_first_s"] / res["compiled_s"]
    res["default_first_over_compiled_fresh"] = res["default_first_s"] / res["compiled_fresh_s"]
    res["default_rest_over_compiled"] = ((res["default_first_s"] - res["default_first_run_s"])
                                         / (0.95 * res["compiled_s"]))
    res["default_over_compiled"] = res["default_s"] / res["compiled_s"]
    res["model_run_over_compiled"] = res["model_run_s"] / res["compiled_s"]
    res["interpreted_loop_over_compiled"] = 20 * res["interpreted_run_s"] / res["compiled_s"]
    print(f"warm structure, 20 runs: default {res['default_first_s']:.3f} s in a fresh process "
          f"({res['default_first_engines']}; its first run {res['default_first_run_s']:.3f} s"
          f", imports and loading included; the same loop on engine='compiled' in a fresh "
          f"process, its warm-up included: {res['compiled_fresh_s']:.3f} s), "
          f"{res['default_s']:.3f} s after it "
          f"({res['default_engines']}); compiled after a warm-up {res['compiled_s']:.3f} s; "
          f"model.run {res['model_run_s']:.3f} s ({res['model_run_engines']}); one "
          f"interpreted run {res['interpreted_run_s']:.3f} s; machine code loaded by numba "
          f"instead of the library: default {res['numba_default_first_s']:.3f} s in a fresh "
          f"process, compiled {res['numba_compiled_fresh_s']:.3f} s with its warm-up, "
          f"{res['numba_compiled_s']:.3f} s after it", flush=True)
    if not args.quick:
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, BLOCKSIM_CACHE_DIR=tmp)
            res.update(child("new", env))
        best = min(20 * res["new_interpreted_run_s"],
                   res["new_compiling_run_s"] + 19 * res["new_compiled_run_s"])
        res["new_best_s"] = best
        res["new_over_best"] = res["new_s"] / best
        print(f"new structure, 20 runs: {res['new_s']:.2f} s ({res['new_engines']}): "
              f"interpreted runs {res['new_interpreted_run_s']:.3f} s, the compiling one "
              f"{res['new_compiling_run_s']:.2f} s, compiled {res['new_compiled_run_s']:.4f} s;"
              f" best in hindsight {best:.2f} s", flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            xcos = Path(tmp) / "mrac.xcos"
            subprocess.run([sys.executable, "-m", "blocksim.cli", "export", str(MRAC),
                            "--solver", "auto", "--out", str(xcos)], check=True,
                           capture_output=True)
            res.update(child("xcos", dict(os.environ, API_LOOP_XCOS=str(xcos))))
        res["xcos_over_yaml"] = res["xcos_s"] / res["yaml_s"]
        res["xcos_run_over_yaml_run"] = res["xcos_run_s"] / res["yaml_run_s"]
        print(f"the paper's diagram, warm: imported Xcos file {res['xcos_s']:.3f} s "
              f"({res['xcos_engine']}; run {res['xcos_run_s']:.3f} s), its YAML "
              f"{res['yaml_s']:.3f} s ({res['yaml_engine']}; run {res['yaml_run_s']:.3f} s)",
              flush=True)
    print(f"load average after: {os.getloadavg()}")
    print("RESULT " + " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                               for k, v in res.items()))


if __name__ == "__main__":
    main()

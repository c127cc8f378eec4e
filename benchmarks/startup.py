"""Start-up: how long the README's command waits, from a fresh installation to a warm cache,
and Xcos end to end on the same diagram, side by side (issue 15, "instant start").

    python benchmarks/startup.py                 # everything (about 3 minutes on 2 cores)
    python benchmarks/startup.py --no-first-install --no-xcos     # the warm figures only

Every figure is the wall time of a new process, as a user starts it (``blocksim`` on the
command line), measured here from the parent:

- ``warm_cmd_s``: ``blocksim cache --warm`` with numba's and blocksim's caches empty (fresh
  ``NUMBA_CACHE_DIR`` and ``BLOCKSIM_CACHE_DIR``): the engine's loop compiled, and the shipped
  diagrams' structures; the README's install line runs it once;
- ``first_run_s``: the first ``blocksim run diagrams/mrac_master_slave.yaml`` after it (the
  README's first run after installing);
- ``cold_first_run_s`` (with ``--cold-first-run``): the same run with both caches empty and
  no warm-up, what the first run cost before ``cache --warm``;
- ``new_structure_s``: what a user's edited diagram costs: the run of a structure not
  compiled yet (the paper's diagram with more blocks) in the cache ``cache --warm`` filled,
  so its first run is on the table glue (engine/native/table.py: nothing compiled when
  its calls are of kinds the paper's are) and its library is built in the background
  afterwards (waited for before the next figure);
- ``new_structure_text_s``: the same on the text glue's first tier
  (``BLOCKSIM_TABLE_TIER=0``: that glue compiled, no block's function inlined), on other
  structures (4 to 6 more blocks), and ``new_structure_text_over_table``, their ratio;
- ``new_structure_full_s``: the same run where no library can follow (a fresh
  ``BLOCKSIM_CACHE_DIR``, without the loop's object): the full glue compiled at once;
- ``readme_s``: ``warm_cmd_s`` plus ``first_run_s`` (now with ``--plot``, as the README's
  first command runs it): that command but its ``pip install``; ``warm_rest_s``: the
  warm-up's background stage after that (``blocksim cache --warm --wait``), and the
  warm-up's items, when each started and how long it took (its status file);
- ``warm_s``: the run with everything cached, best of ``--repeat`` (the spread is printed);
- ``plugin_first_s``, ``plugin_second_s``, ``plugin_edit_s``: the paper's diagram with its
  tissue law a user's plugin file (the same law): its first run, its second (best of
  ``--repeat``, alternated with the paper's warm run: ``plugin_second_over_paper``), a run
  after editing the plugin; ``boundscheck_cost``: the plugin structure's kernel with its
  bounds checks over without them (``BLOCKSIM_BOUNDSCHECK=0``), in one process, alternated;
- ``xcos_s``: ``scilab-cli -nb -f tests/xcos/mrac.sce`` (the paper's diagram in scicos, LSodar,
  dt = 1e-4, logged every 1e-3 s as the YAML diagram records), best of ``--repeat``, when
  ``scilab-cli`` is installed;
- ``warm_numba_s``: the same with ``BLOCKSIM_AOT=0``: the machine code loaded by numba from
  its cache instead of the ahead-of-time library (engine/native/aot.py);
- the breakdown of one warm run in one process: interpreter and imports, reading and
  compiling the diagram, loading the machine code (the library, or numba's cache), the kernel,
  writing the results, and the interpreter's exit (``blocksim`` skips its teardown,
  ``cli.entry``);
- ``csv_ryu_s``, ``csv_repr_s``, ``csv_repr_one_s``: the paper's ``signals.csv`` written by
  the formatter's library (engine/output/shortest.py), by ``repr`` in two processes (a run
  without the library), by ``repr`` in one, best of 5 each in one process, their ratios, and
  ``csv_same`` (1: the library's file is ``repr``'s, byte for byte).

Ends with ``RESULT key=value ...``. Absolute times depend on the machine's load: the script
prints the load average before and after.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DIAGRAM = ROOT / "diagrams" / "mrac_master_slave.yaml"
XCOS = ROOT / "tests" / "xcos" / "mrac.sce"


def blocksim_exe() -> list[str]:
    exe = shutil.which("blocksim") or str(Path(sys.executable).with_name("blocksim"))
    return [exe] if Path(exe).exists() else [sys.executable, "-m", "blocksim.cli"]


def timed(cmd, env=None, cwd=None) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stderr}")
    return dt


def edited_diagram(n: int) -> str:
    """The paper's diagram with ``n`` more gain blocks on q^S, recorded: a structure of its
    own for each ``n``, as a user's edit makes one."""
    text = DIAGRAM.read_text()
    blocks = "".join(f"  extra{k}: {{type: gain, gain: {k + 2}}}\n" for k in range(n))
    links = "".join(f"  - motor.q -> extra{k}.u\n" for k in range(n))
    rec = "".join(f"    extra{k}: extra{k}.y\n" for k in range(n))
    text = text.replace("\nblocks:\n", "\nblocks:\n" + blocks, 1)
    text = text.replace("\nlinks:\n", "\nlinks:\n" + links, 1)
    return text.replace("    qS: motor.q\n", "    qS: motor.q\n" + rec, 1)


def wait_for_builds(d: Path, limit_s: float = 300.0) -> None:
    """Until no ahead-of-time library is being built in ``d`` (engine/native/aot.py's
    locks): a background build would take the other core from the next figure."""
    t0 = time.perf_counter()
    while list(d.glob("*.lock")) and time.perf_counter() - t0 < limit_s:
        time.sleep(0.2)


def env_with(**kw) -> dict:
    env = dict(os.environ)
    env.update({k: str(v) for k, v in kw.items()})
    return env


_PHASES = r"""
import time
T = [time.perf_counter()]
import sys
sys.argv = ["blocksim"]
import numpy
T.append(time.perf_counter())
import blocksim.cli, blocksim.engine.simulate, blocksim.engine.output.results
T.append(time.perf_counter())
from blocksim.engine.compile.model import compile_diagram
from blocksim.engine.diagram.reader import load
from blocksim.engine.native import aot, codegen
m = compile_diagram(load(DIAGRAM))
plan = codegen.generate(m)
T.append(time.perf_counter())
lib = aot.load(plan.key)
if lib is None:                  # (no ahead-of-time library: numba loads its cache)
    from blocksim.engine.run import loop
    codegen.load_module(plan)
T.append(time.perf_counter())
from blocksim.engine.simulate import simulate_compiled
r = simulate_compiled(m, plan=plan)
T.append(time.perf_counter())
from blocksim.engine.output.results import write_results
write_results(OUT, r, m)
T.append(time.perf_counter())
import os
print("PHASES", *[b - a for a, b in zip(T, T[1:])], time.time(), flush=True)
print("LOADER", "aot" if lib is not None else "numba", "numba" in sys.modules, flush=True)
if EXIT_FAST:
    os._exit(0)
"""
PHASE_NAMES = ("numpy import", "blocksim imports", "diagram read + compiled",
               "machine code loaded", "kernel (the run)", "results written")


def phases(env, out: str, fast: bool) -> list[float]:
    code = (f"DIAGRAM = {str(DIAGRAM)!r}\nOUT = {out!r}\nEXIT_FAST = {fast}\n" + _PHASES)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=True)
    wall = time.perf_counter() - t0
    end = time.time()
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("PHASES")][-1].split()[1:]
    phases.loader = [ln for ln in r.stdout.splitlines() if ln.startswith("LOADER")][-1]
    vals = [float(v) for v in line[:-1]]
    t_done = float(line[-1])
    startup = wall - sum(vals) - (end - t_done)
    return [startup] + vals + [end - t_done, wall]


_WRITER = """
import time
import blocksim
from blocksim.engine.output import results, shortest
r = blocksim.run(DIAGRAM, engine="compiled")
fast = shortest.library()
assert fast is not None, "no CSV writer library (blocksim cache --warm)"
def best(write, n=5):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        write()
        out.append(time.perf_counter() - t0)
    return min(out)
ryu = best(lambda: results.write_csv(OUT + ".ryu.csv", r.t, r.signals))
shortest.library = lambda: None
two = best(lambda: results.write_csv(OUT + ".repr.csv", r.t, r.signals))
results.CSV_SPLIT_VALUES = 10 ** 12
one = best(lambda: results.write_csv(OUT + ".repr1.csv", r.t, r.signals))
same = open(OUT + ".ryu.csv", "rb").read() == open(OUT + ".repr.csv", "rb").read()
n = results.signal_matrix(r.t, r.signals).size
print("WRITER", ryu, two, one, int(same), n)
"""


def writer(env, out: str) -> list[float]:
    """signals.csv of the paper's run written three ways in one process, best of 5 each:
    the formatter's library (engine/output/shortest.py), ``repr`` in two processes (what a
    run without the library does), ``repr`` in one; and whether the files are the same."""
    code = f"DIAGRAM = {str(DIAGRAM)!r}\nOUT = {out!r}\n" + _WRITER
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=True)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("WRITER")][-1].split()[1:]
    return [float(v) for v in line]


def load_text() -> str:
    try:
        return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "load average unknown"


def warm_split(cache: Path) -> None:
    """Where `blocksim cache --warm`'s time went: each item of its status file (engine/
    native/warmup.py), when it started and how long it took, by process."""
    import json
    events = []
    for line in (cache / "warm.status").read_text().splitlines():
        try:
            events.append(json.loads(line))
        except ValueError:
            continue
    if not events:
        return
    t0 = min(e["t"] for e in events)
    started = {}
    rows = []
    for e in events:
        if e["event"] == "start":
            started[e["what"]] = e
        elif e["event"] == "done" and e["what"] in started:
            b = started.pop(e["what"])
            rows.append((b["t"] - t0, e["t"] - b["t"], e["what"], e["pid"]))
    print("  the warm-up's items (start, seconds, item, process):")
    for start, dur, what, pid in sorted(rows):
        print(f"    {start:6.1f} {dur:6.1f}  {what[:40]:40s} {pid}")


#: a user's plugin for the figures below: the paper's tissue law (blocks/friction.py's
#: TissueFriction) in a file of its own, so that its runs compute what the paper's do
USER_TISSUE = '''
from blocksim.engine.block import Block, Param


class UserTissue(Block):
    """The paper's tissue drag (eq. 4), as a user writes it in a file of their own."""

    type_name = "user_tissue"
    parameters = (Param("Aw", "float", 30.0), Param("Bw", "float", 0.2),
                  Param("Cw", "float", 30.0), Param("Dw", "float", 0.2),
                  Param("nu", "float", 0.1), Param("S", "float", 0.05))

    def setup(self, p):
        self.add_input("qd")
        self.add_output("Q", size="qd")
        self.add_output("F", size="qd")

    @staticmethod
    def outputs(t, x, z, u, p, y):
        k = p.nu * p.S
        for i in range(y.F.size):
            w = p.nu * u.qd[i]
            r = w / p.Dw
            f = -(p.Cw * (r / (1.0 + abs(r))) - p.Aw * r ** 3 / (1.0 + (w / p.Bw) ** 4))
            y.F[i] = f
            y.Q[i] = k * f
'''

_KERNEL = r"""
import os, time, blocksim
from blocksim.engine.compile.model import compile_diagram
m = compile_diagram(blocksim.load(PATH))
best = {}
for _ in range(REPEAT):
    for check in ("", "0"):
        os.environ["BLOCKSIM_BOUNDSCHECK"] = check
        r = blocksim.run(m, engine="compiled")
        assert r.solver["machine_code"] == "ahead-of-time", r.solver
        best[check] = min(best.get(check, 1e9), r.stats.wall_time)
print("KERNEL", best[""], best["0"])
"""


def plugin_figures(bs, work: Path, env: dict, res: dict, paper_run, repeat: int) -> None:
    """The paper's diagram with its tissue block a user's plugin (:data:`USER_TISSUE`): its
    first run, its second (the library the first one's background build made), a run after
    editing the plugin's code, each end to end beside the paper's warm run; and what the
    plugin's bounds checks cost in the kernel (its library with and without them, in one
    process, alternated)."""
    folder = work / "plugin"
    folder.mkdir()
    (folder / "user_tissue.py").write_text(USER_TISSUE)
    text = DIAGRAM.read_text().replace(
        "  tissue:   {type: tissue_friction,", "  tissue:   {type: user_tissue.py:UserTissue,")
    path = folder / "mrac_user.yaml"
    path.write_text(text)
    benv = dict(env, BLOCKSIM_AOT_BACKGROUND="1")
    run = bs + ["run", str(path), "--out", str(work / "out_plugin")]
    res["plugin_first_s"] = timed(run, benv, cwd=ROOT)
    wait_for_builds(work / "blocksim" / "aot")
    seconds, papers = [], []
    for _ in range(repeat):       # (alternated with the paper's warm run)
        seconds.append(timed(run, benv, cwd=ROOT))
        papers.append(timed(paper_run, env, cwd=ROOT))
    res["plugin_second_s"] = min(seconds)
    res["plugin_paper_warm_s"] = min(papers)
    res["plugin_second_over_paper"] = min(seconds) / min(papers)
    (folder / "user_tissue.py").write_text(USER_TISSUE.replace("1.0 + abs(r)",
                                                               "1.0 + 1.0 * abs(r)"))
    res["plugin_edit_s"] = timed(run, benv, cwd=ROOT)
    wait_for_builds(work / "blocksim" / "aot")
    print(f"a user's plugin block (the paper's tissue law in a file of the user's): first run "
          f"{res['plugin_first_s']:.2f} s, second run {min(seconds):.2f} s (runs: "
          f"{', '.join(f'{v:.2f}' for v in seconds)}) against the paper's warm "
          f"{min(papers):.2f} s ({res['plugin_second_over_paper']:.2f}x, target 1.5x); after "
          f"editing the plugin {res['plugin_edit_s']:.2f} s (target < 3 s)")
    # the bounds checks' cost: the plugin's structure checked (as it runs) and unchecked
    # (BLOCKSIM_BOUNDSCHECK=0: another structure, its library built here first)
    timed(run, dict(benv, BLOCKSIM_BOUNDSCHECK="0"), cwd=ROOT)
    wait_for_builds(work / "blocksim" / "aot")
    timed(run, dict(benv, BLOCKSIM_BOUNDSCHECK="0"), cwd=ROOT)   # (it loads the library)
    code = f"PATH = {str(path)!r}\nREPEAT = {max(repeat, 10)}\n" + _KERNEL
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"the bounds checks' runs failed:\n{r.stderr}")
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("KERNEL")][-1].split()
    checked, unchecked = float(line[1]), float(line[2])
    res["boundscheck_kernel_s"], res["no_boundscheck_kernel_s"] = checked, unchecked
    res["boundscheck_cost"] = checked / unchecked
    print(f"  its bounds checks: the run's kernel {checked:.4f} s checked against "
          f"{unchecked:.4f} s unchecked (best of {max(repeat, 10)}, alternated): "
          f"{checked / unchecked:.3f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs of each warm figure (best)")
    ap.add_argument("--no-first-install", action="store_true",
                    help="skip the figures with numba's cache empty (about a minute each)")
    ap.add_argument("--cold-first-run", action="store_true",
                    help="also time the first run with both caches empty and no warm-up")
    ap.add_argument("--no-xcos", action="store_true", help="skip Xcos even if installed")
    ap.add_argument("--no-plugin", action="store_true",
                    help="skip the diagram with a user's plugin block")
    args = ap.parse_args()
    bs = blocksim_exe()
    print(f"{load_text()} (before); {os.cpu_count()} cores; python {sys.version.split()[0]}")
    work = Path(tempfile.mkdtemp(prefix="blocksim-startup-"))
    res: dict[str, float] = {}
    try:
        out = str(work / "out")
        run = bs + ["run", str(DIAGRAM), "--out", out]
        # -- a fresh installation: both caches empty (with --no-first-install: numba's cache
        # of this installation, warm, and a new blocksim cache)
        nbd = {} if args.no_first_install else {"NUMBA_CACHE_DIR": work / "numba"}
        fresh = env_with(BLOCKSIM_CACHE_DIR=work / "blocksim", **nbd)
        if not args.no_first_install:
            if args.cold_first_run:
                cold = env_with(NUMBA_CACHE_DIR=work / "numba0", BLOCKSIM_CACHE_DIR=work / "bs0")
                res["cold_first_run_s"] = timed(run, cold, cwd=ROOT)
                print(f"first run, no warm-up (both caches empty): "
                      f"{res['cold_first_run_s']:7.2f} s")
            helptext = subprocess.run(bs + ["cache", "--help"], capture_output=True,
                                      text=True).stdout
            if "--warm" in helptext:
                res["warm_cmd_s"] = timed(bs + ["cache", "--warm"], fresh, cwd=ROOT)
                print(f"blocksim cache --warm (both caches empty) : {res['warm_cmd_s']:7.2f} s")
                res["first_run_s"] = timed(run + ["--plot"], fresh, cwd=ROOT)
                print(f"first run after it (README's, --plot)     : "
                      f"{res['first_run_s']:7.2f} s   target < 15 s")
                res["readme_s"] = res["warm_cmd_s"] + res["first_run_s"]
                print(f"  the README's first command but pip       : {res['readme_s']:7.2f} s"
                      "   target < 90 s with pip")
                if "--wait" in helptext:   # (the background stage, to its end)
                    res["warm_rest_s"] = timed(bs + ["cache", "--warm", "--wait"], fresh,
                                               cwd=ROOT)
                    print(f"  its background stage, after that         : "
                          f"{res['warm_rest_s']:7.2f} s more")
                    warm_split(work / "blocksim")
            else:        # (a blocksim before `cache --warm`: its first run is the cold one)
                res["first_run_s"] = timed(run, fresh, cwd=ROOT)
                print(f"first run (both caches empty, no --warm)  : "
                      f"{res['first_run_s']:7.2f} s   target < 15 s")
        else:                     # (the caches filled as the README's install line does)
            timed(bs + ["cache", "--warm", str(DIAGRAM), "--wait"], fresh, cwd=ROOT)
        # -- a new structure: the user's cache (the loop's object built by cache --warm),
        # a diagram edited into a structure it has not compiled (the paper with i + 1 more
        # blocks): its first run compiles the first tier, and starts its library's build in
        # the background, waited for before the next figure
        news = []
        for i in range(max(1, min(args.repeat, 3))):
            edited = work / f"edited{i}.yaml"
            edited.write_text(edited_diagram(i + 1))
            news.append(timed(bs + ["run", str(edited), "--out", out],
                              dict(fresh, BLOCKSIM_AOT_BACKGROUND="1"), cwd=ROOT))
            wait_for_builds(work / "blocksim" / "aot")
        res["new_structure_s"] = min(news)
        print(f"new structure (first tier: the table)     : {min(news):7.2f} s   "
              f"(runs: {', '.join(f'{v:.2f}' for v in news)})   target < 3 s")
        # -- the same on the text glue's first tier (BLOCKSIM_TABLE_TIER=0: its glue
        # compiled, no block inlined), other structures (4 to 6 more blocks)
        texts = []
        for i in range(max(1, min(args.repeat, 3))):
            edited = work / f"edited_text{i}.yaml"
            edited.write_text(edited_diagram(i + 4))
            texts.append(timed(bs + ["run", str(edited), "--out", out],
                               dict(fresh, BLOCKSIM_AOT_BACKGROUND="1",
                                    BLOCKSIM_TABLE_TIER="0"), cwd=ROOT))
            wait_for_builds(work / "blocksim" / "aot")
        res["new_structure_text_s"] = min(texts)
        print(f"new structure (first tier: the text glue) : {min(texts):7.2f} s   "
              f"(runs: {', '.join(f'{v:.2f}' for v in texts)})")
        # -- the same without a library to follow (no loop object: a fresh blocksim cache):
        # the full glue compiled at once
        fulls = []
        for i in range(max(1, min(args.repeat, 3))):
            env = env_with(BLOCKSIM_CACHE_DIR=work / f"new{i}", **nbd)
            fulls.append(timed(run, env, cwd=ROOT))
        res["new_structure_full_s"] = min(fulls)
        print(f"new structure, no library to follow       : {min(fulls):7.2f} s   "
              f"(runs: {', '.join(f'{v:.2f}' for v in fulls)})")
        # -- warm: everything cached
        warm = [timed(run, fresh, cwd=ROOT) for _ in range(args.repeat)]
        res["warm_s"] = min(warm)
        print(f"warm, end to end                          : {min(warm):7.2f} s   "
              f"(runs: {', '.join(f'{v:.2f}' for v in warm)})   target < 1 s")
        # -- a diagram with a user's plugin block, beside the paper's warm run
        if not args.no_plugin:
            plugin_figures(bs, work, fresh, res, run, args.repeat)
        # the same, the machine code loaded by numba (no ahead-of-time library)
        jit = [timed(run, {**fresh, "BLOCKSIM_AOT": "0"}, cwd=ROOT)
               for _ in range(max(1, min(args.repeat, 3)))]
        res["warm_numba_s"] = min(jit)
        print(f"warm, loaded by numba (BLOCKSIM_AOT=0)    : {min(jit):7.2f} s   "
              f"(runs: {', '.join(f'{v:.2f}' for v in jit)})")
        # -- Xcos
        scilab = None if args.no_xcos else shutil.which("scilab-cli")
        if scilab:
            xenv = env_with(MRAC_DT="1e-4", MRAC_LOG="1e-3", TMPDIR=work)
            xs = [timed([scilab, "-nb", "-f", str(XCOS), "-quit"], xenv, cwd=ROOT)
                  for _ in range(max(1, min(args.repeat, 3)))]
            res["xcos_s"] = min(xs)
            print(f"Xcos (scilab-cli, LSodar, dt 1e-4)       : {min(xs):7.2f} s   "
                  f"(runs: {', '.join(f'{v:.2f}' for v in xs)})")
            print(f"  Xcos / blocksim warm = {res['xcos_s'] / res['warm_s']:.1f}; "
                  f"Xcos / blocksim new structure = {res['xcos_s'] / res['new_structure_s']:.1f}")
            if "first_run_s" in res:
                what = "first run after warm-up" if "warm_cmd_s" in res else "first run"
                print(f"  Xcos / blocksim {what} = {res['xcos_s'] / res['first_run_s']:.2f}")
        else:
            print("Xcos: skipped" + ("" if args.no_xcos else " (scilab-cli not installed)"))
        # -- one warm run, phase by phase (best of the repeats, phase by phase)
        rows = [phases(fresh, out, fast=True) for _ in range(args.repeat)]
        slow = [phases(fresh, out, fast=False) for _ in range(max(1, min(args.repeat, 3)))]
        best = [min(r[i] for r in rows) for i in range(len(rows[0]))]
        names = ("interpreter start",) + PHASE_NAMES + ("exit (os._exit)", "total")
        print(f"one warm run, phase by phase (best of each; {phases.loader}):")
        for n, v in zip(names, best):
            print(f"  {n:28s} {v:6.3f} s")
        teardown = min(r[-2] for r in slow)
        print(f"  {'exit with the teardown':28s} {teardown:6.3f} s   (a plain sys.exit)")
        keys = ("start_s", "imports_s", "blocksim_imports_s", "diagram_s", "code_load_s",
                "kernel_s", "write_s", "exit_s", "phases_total_s")
        res.update(dict(zip(keys, best)))
        res["teardown_s"] = teardown
        # -- the results' CSV: the formatter's library against repr
        ryu, two, one, same, n = writer(fresh, out)
        print(f"signals.csv ({int(n):,} values), best of 5 in one process: the formatter "
              f"{ryu:.4f} s, repr in two processes {two:.4f} s ({two / ryu:.1f}x), repr in "
              f"one {one:.4f} s ({one / ryu:.1f}x); the same bytes: {bool(same)}")
        res.update(csv_ryu_s=ryu, csv_repr_s=two, csv_repr_one_s=one,
                   csv_repr_over_ryu=two / ryu, csv_repr_one_over_ryu=one / ryu,
                   csv_same=same)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{load_text()} (after)")
    order = ("first_run_s", "warm_cmd_s", "readme_s", "warm_rest_s", "cold_first_run_s",
             "new_structure_s", "new_structure_text_s", "new_structure_full_s", "warm_s",
             "plugin_first_s", "plugin_second_s", "plugin_edit_s", "xcos_s")
    head = [f"{k}={res[k]:.3g}" for k in order if k in res]
    if "xcos_s" in res:
        head.append(f"xcos_over_warm={res['xcos_s'] / res['warm_s']:.3g}")
    if "new_structure_text_s" in res:   # (the text glue's first tier against the table's)
        head.append("new_structure_text_over_table="
                    f"{res['new_structure_text_s'] / res['new_structure_s']:.3g}")
    rest = [f"{k}={v:.3g}" for k, v in res.items() if k not in order]
    print("RESULT " + " ".join(head + rest))


if __name__ == "__main__":
    main()

"""``blocksim sweep`` and ``blocksim plot-sweep``: argument parsing for :mod:`engine.study`.

    blocksim sweep DIAGRAM|STUDY.yaml [--grid NAME=V1,V2,..|NAME=START:STOP:N[:log] ...]
                   [--samples N --dist NAME=normal(mu,sigma)|uniform(a,b) ... --seed S]
                   [--metric NAME=EXPR ...] [--keep-signals [--every H]] [--out DIR]
                   [--workers N | --scheduler tcp://HOST:PORT | --dask-local N]
                   [--set NAME=EXPR ...] [--final-time T] [--overwrite] [--retry-failed]
                   [--no-batch]
    blocksim plot-sweep DIR [--metric M] [--x NAME] [--y NAME] [--by NAME] [--out PNG]
                        [--log x|metric|x,metric|none]

Given a study file, the options add to it (a ``--grid``/``--dist``/``--metric`` of a name the
file has replaces the file's; ``--set`` adds to its ``set:``). Exit codes as ``blocksim run``:
0 every run ok, 1 some run failed (the table is still written), 2 bad input, 130 interrupted
(143 / 129 after SIGTERM / SIGHUP)
(the table holds the finished runs; the same command resumes).
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from blocksim.engine.diagram.yamlio import value_of_text
from blocksim.engine.errors import interrupted_exit_code


def _pair(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"'{text}' must read NAME=VALUE")
    return name, value


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return v


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return v


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text}") from None


def register(sub, add_set) -> None:
    """Add the study subcommands to the ``blocksim`` parser."""
    s = sub.add_parser(
        "sweep", help="run a parameter study (grid and/or Monte Carlo) of a diagram",
        description="Run a diagram once per parameter set of a grid and/or random design, on "
                    "all local cores (default) or a Dask cluster; write DIR/runs.parquet and "
                    "DIR/runs.csv (one row per run). Re-running the same command resumes.",
        epilog="metrics: expressions over the recorded signals and t, with max, min, mean, "
               "rms, std, integral, final, initial, at(T,x), argmax, argmin, norm and the "
               "windows after(T,x), before(T,x), between(a,b,x); e.g. "
               "--metric 'e=max(after(5, abs(qM - qS)))'. See docs/sweeps.md.")
    s.add_argument("file", help="a diagram (YAML) or a study file (YAML with 'study: 1')")
    s.add_argument("--grid", action="append", type=_pair, default=[], metavar="NAME=VALUES",
                   help="a grid axis: V1,V2,... or START:STOP:N (or START:STOP:N:log); "
                        "repeatable, the axes combine")
    s.add_argument("--samples", type=_positive_int, metavar="N",
                   help="random samples per grid point (with --dist)")
    s.add_argument("--dist", action="append", type=_pair, default=[], metavar="NAME=DIST",
                   help="a random parameter: normal(mu,sigma), uniform(a,b) or "
                        "loguniform(a,b); repeatable")
    s.add_argument("--seed", type=_seed, metavar="S", help="seed of the random design "
                                                         "(default 0)")
    s.add_argument("--metric", action="append", type=_pair, default=[], metavar="NAME=EXPR",
                   help="a number per run, from the recorded signals; repeatable")
    s.add_argument("--keep-signals", action="store_true",
                   help="also keep each run's signals (DIR/signals/run_NNNNNN.npz)")
    s.add_argument("--every", type=_float, metavar="H",
                   help="with --keep-signals: keep one sample per H seconds")
    add_set(s)
    s.add_argument("--final-time", type=_float, metavar="T",
                   help="simulate until T (overrides solver.final_time)")
    s.add_argument("--out", metavar="DIR",
                   help="output directory (default: the study file's out:, or "
                        "runs/<file stem>-sweep)")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive_int, metavar="N",
                       help="local worker processes (default: one per core; 1: run in this "
                            "process)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="send the runs to this Dask scheduler")
    where.add_argument("--dask-local", type=_positive_int, metavar="N",
                       help="start a Dask LocalCluster of N workers on this machine")
    s.add_argument("--engine", choices=("auto", "compiled", "interpreted"), default="auto",
                   help="as blocksim run --engine (default auto); not part of the study: "
                        "a study resumed on the other engine keeps its finished runs")
    s.add_argument("--overwrite", action="store_true",
                   help="discard the results of a different study in DIR")
    s.add_argument("--no-batch", action="store_true",
                   help="compile and run each run alone (default: runs of one structure are "
                        "rebound and run as rows in one compiled call; the same numbers)")
    s.add_argument("--retry-failed", action="store_true",
                   help="when resuming, run the failed runs again too")
    s.set_defaults(func=cmd_sweep)

    p = sub.add_parser(
        "plot-sweep", help="plot a study's metric against its parameters",
        description="Draw a metric of a finished (or partial) study against one parameter "
                    "(lines per value of --by) or as a heat map against two (--x, --y).")
    p.add_argument("dir", help="the study's output directory (holding runs.parquet)")
    p.add_argument("--metric", metavar="M", help="the metric (default: the first)")
    p.add_argument("--x", metavar="NAME", help="parameter on the x axis")
    p.add_argument("--y", metavar="NAME", help="parameter on the y axis (a heat map)")
    p.add_argument("--by", metavar="NAME",
                   help="one line (or heat-map panel) per value of this parameter")
    p.add_argument("--out", metavar="PNG", help="image file (default: DIR/sweep_<M>.png)")
    p.add_argument("--log", metavar="AXES",
                   help="logarithmic axes: x, metric, or x,metric; none for linear ones "
                        "(default: x when a positive parameter spans 50x or more)")
    p.set_defaults(func=cmd_plot_sweep)


def build_study(args):
    """The :class:`Study` the command line describes (a study file plus the options)."""
    from blocksim.engine.study.design import Study, StudyError, parse_dist, parse_values
    from blocksim.engine.study.studyfile import is_study_file, load_study

    path = args.file
    if not Path(path).exists():
        raise StudyError(f"{path}: no such file")
    from blocksim.engine.xcos import is_xcos
    if not is_xcos(path) and is_study_file(path):
        study = load_study(path)
    else:
        study = Study(diagram=path, name=Path(path).stem + "-sweep")

    def merge(old, new, key):
        """``old`` with the items of ``new`` replacing those of the same name, in place;
        the other items of ``new`` appended."""
        repl = {key(n): n for n in new}
        kept = tuple(repl.pop(key(o), o) for o in old)
        return kept + tuple(n for n in new if key(n) in repl)

    grid = tuple(parse_values(n, v) for n, v in args.grid)
    dists = tuple(parse_dist(n, v) for n, v in args.dist)
    for opt, pairs in (("--grid", args.grid), ("--dist", args.dist), ("--metric", args.metric)):
        names = [n for n, _ in pairs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise StudyError(f"{opt} {', '.join(dup)} given twice")
    solver = dict(study.solver)
    if args.final_time is not None:
        solver["final_time"] = args.final_time
    kw = dict(
        grid=merge(study.grid, grid, lambda a: a.name),
        dists=merge(study.dists, dists, lambda d: d.name),
        metrics=merge(study.metrics, tuple(args.metric), lambda m: m[0]),
        sets=merge(study.sets, tuple((k, value_of_text(v)) for k, v in args.sets),
                   lambda s: s[0]),
        solver=tuple(solver.items()),
    )
    if args.seed is not None:
        kw["seed"] = args.seed
    if args.samples is not None:
        kw["samples"] = args.samples
    elif kw["dists"] and (not study.dists or study.samples < 1):
        raise StudyError("random parameters (--dist) need --samples N")
    if args.keep_signals or args.every is not None:
        kw["keep_signals"] = True
    if args.every is not None:
        kw["every"] = args.every
    study = replace(study, **kw)
    return study


def _needs(modules: tuple[str, ...], extra: str, what: str) -> None:
    """An optional dependency missing is one line saying which extra brings it."""
    import importlib.util

    from blocksim.engine.study.design import StudyError
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise StudyError(f"{what} needs {', '.join(missing)}, which this installation lacks: "
                         f"pip install 'blocksim[{extra}]'")


def cmd_sweep(args) -> int:
    from blocksim.engine.study.backends import make_backend
    from blocksim.engine.study.runner import run_study

    _needs(("pandas", "pyarrow"), "study", "a study (its runs.parquet table)")
    if args.scheduler or args.dask_local:
        _needs(("distributed",), "cluster", "a Dask backend")
    study = build_study(args)
    out = Path(args.out or study.out or Path("runs") / study.name)
    backend = make_backend(args.workers, args.scheduler, args.dask_local)
    rep = run_study(study, out, backend, overwrite=args.overwrite,
                    retry_failed=args.retry_failed, engine=args.engine,
                    batch=not args.no_batch)
    df = rep.table
    n_ok = int((df["status"] == "ok").sum())
    n_failed = int((df["status"] == "failed").sum())
    parts = [f"{len(df)}/{study.n_runs} runs done ({n_ok} ok, {n_failed} failed)",
             f"{rep.executed} run{'s' if rep.executed > 1 else ''} now in {rep.wall_time:.3g} s "
             f"({rep.backend})"
             if rep.executed else "nothing to run"]
    if rep.skipped:
        parts.append(f"{rep.skipped} done before")
    print(f"{'; '.join(parts)} -> {out}/ (runs.parquet, runs.csv)")
    for _, r in df[df["status"] == "failed"].head(5).iterrows():
        print(f"  run {r['run']} failed: {r['error']}", file=sys.stderr)
    if n_failed > 5:
        print(f"  ... and {n_failed - 5} more failed runs (see runs.csv)", file=sys.stderr)
    if rep.interrupted:
        print(f"error: interrupted; {rep.missing} runs left: run the same command to resume",
              file=sys.stderr)
        return interrupted_exit_code()   # 130, or 143/129 (SIGTERM/SIGHUP)
    return 1 if n_failed else 0


def cmd_plot_sweep(args) -> int:
    import json

    from blocksim.engine.study.plot import plot_sweep

    _needs(("pandas", "pyarrow"), "study", "plot-sweep (reading runs.parquet)")

    try:
        path = plot_sweep(args.dir, metric=args.metric, x=args.x, y=args.y, by=args.by,
                          out=args.out, log=args.log)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        print(f"error: {args.dir}: the study's files are damaged: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:   # pyarrow's errors for a damaged runs.parquet
        if type(exc).__module__.startswith("pyarrow"):
            print(f"error: {args.dir}/runs.parquet is damaged: {exc}", file=sys.stderr)
            return 2
        raise
    print(f"wrote {path}")
    return 0

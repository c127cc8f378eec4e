"""The ``blocksim`` command line: :func:`build_parser` (one subparser per command; ``blocksim
--help`` and ``blocksim COMMAND --help`` list them and their options) and one ``cmd_*``
function per command, which calls the engine's modules: run, validate, blocks, solvers,
draw, import, export, cache, sweep, plot-sweep, serve, linearize, trim.

Exit codes: 0 success; 1 the run failed (the result files are still written, with what was
recorded), or its results could not be written; 2 a problem with the input (diagram, file,
option, an --out that cannot be used); 130 interrupted (Ctrl-C), 143 / 129 stopped by SIGTERM /
SIGHUP (the same partial results).
User errors are printed as ``error: file:line: block 'b', port 'p': message``, one per line,
never as a traceback.
"""
from __future__ import annotations

import os
import signal
import sys

#: the signals that stop a command (exit 128 + the number; 130 for Ctrl-C)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: the signals that arrived before the command's own handling was in place (:func:`entry`)
_EARLY: list[int] = []


def _note_early(signum, frame) -> None:
    _EARLY.append(signum)


def _test_signal(where: str) -> None:
    """A test hook: with ``BLOCKSIM_TEST_SIGNAL=<where>:<SIGNAME>`` the process signals
    itself at that point (``early``: here, the first thing the command does; ``after-run``:
    the moment the run returns; engine/native/interrupts.py has the engine's points)."""
    spec = os.environ.get("BLOCKSIM_TEST_SIGNAL", "")
    if spec and spec.partition(":")[0] == where:
        os.kill(os.getpid(), getattr(signal, spec.partition(":")[2] or "SIGTERM"))


# the first thing the command does, before its imports: a signal from here on is noted, and
# entry() reports it (exit 130/143/129, one line); a signal the process inherited as ignored
# (nohup, a background shell's SIGINT) stays ignored. Imported as a library, nothing changes.
if __name__ == "__main__" or os.path.basename(sys.argv[0] if sys.argv else "") == "blocksim":
    for _sig in STOP_SIGNALS:
        if signal.getsignal(_sig) in (signal.SIG_DFL, signal.default_int_handler):
            signal.signal(_sig, _note_early)
    _test_signal("early")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

# -- argument parsing -----------------------------------------------------------------------
def _assignment(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"'{text}' must read name=value (e.g. --set T=0.02)")
    return name, value


def set_value(text: str):
    """A ``--set`` value (engine.diagram.yamlio.value_of_text: as the file would read it)."""
    from blocksim.engine.diagram.yamlio import value_of_text
    return value_of_text(text)


def _number_or_expr(text: str):
    """A solver setting: a number, or an expression of the context (evaluated by compile)."""
    try:
        return float(text)
    except ValueError:
        return text


def _positive(text: str):
    v = _number_or_expr(text)
    if isinstance(v, float) and not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="blocksim", description="Simulate block diagrams (Xcos semantics) from YAML files.",
        epilog="exit codes: 0 ok, 1 run failed (results still written), 2 bad input, "
               "130 interrupted")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add_trust(sp):
        sp.add_argument("--trust-code", action="store_true",
                        help="let the diagram run Python code from anywhere (plugin files "
                             "outside its folder, any installed module as type: module:Class);"
                             " by default only its own folder, the library folders and "
                             "installed blocksim plugins")

    def add_set(sp):
        sp.add_argument("--set", dest="sets", action="append", type=_assignment, default=[],
                        metavar="NAME=EXPR",
                        help="replace a context entry (a number or an expression of other "
                             "entries); repeatable")

    r = sub.add_parser("run", help="run a diagram and write its results",
                       description="Run a diagram; write signals.csv, signals.npz and run.json "
                                   "(and with --plot, PNG plots) into the output directory.")
    r.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos)")
    add_set(r)
    add_trust(r)
    r.add_argument("--final-time", type=_number_or_expr, metavar="T",
                   help="simulate until T (overrides solver.final_time)")
    r.add_argument("--solver", metavar="NAME",
                   help="solver method (`blocksim solvers` lists them): auto (the default, "
                        "automatic), RK45, DOP853, Radau, BDF, RK4, RK8 (blocksim's, on both "
                        "engines); LSODA (ODEPACK's), scipy.RK45, scipy.DOP853, scipy.Radau, "
                        "scipy.BDF (scipy's, interpreted only)")
    r.add_argument("--engine", choices=("auto", "compiled", "interpreted"), default="auto",
                   help="compiled: fuse the diagram into one numba kernel (cached on disk); "
                        "interpreted: the same loop and block code as plain Python (the run "
                        "to debug in); auto (default): compiled when the run is long enough "
                        "to pay for compiling, or already cached (the solver method is the "
                        "same either way; scipy's methods run interpreted)")
    r.add_argument("--traceback", action="store_true",
                   help="when a block's own code raised, also print the Python traceback "
                        "into it (with --engine interpreted; pdb's breakpoint() works there)")
    r.add_argument("--semantics", choices=("exact", "xcos"),
                   help="exact (the default for YAML diagrams): blocksim's; xcos (the default "
                        "for Xcos files): reproduce Xcos's numbers where they differ "
                        "(docs/semantics.md, \"Differences from Xcos\")")
    r.add_argument("--rtol", type=_positive, metavar="X", help="relative tolerance")
    r.add_argument("--atol", type=_positive, metavar="X", help="absolute tolerance")
    r.add_argument("--max-step", type=_positive, metavar="X", help="largest solver step")
    r.add_argument("--out", metavar="DIR",
                   help="output directory (default: runs/<diagram file stem>, relative to "
                        "the current directory)")
    r.add_argument("--plot", action="store_true",
                   help="also plot the recorded signals (signals.png, signals-2.png, ...) and "
                        "the diagram's figures that this run provides (its figures: section)")
    r.add_argument("--figures", action="store_true",
                   help="make every figure of the diagram's figures: section: this run, plus "
                        "one run per other context a figure asks for (implies --plot)")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a diagram without running it",
                       description="Load and compile a diagram; print a summary or every "
                                   "problem found.")
    v.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos)")
    add_set(v)
    add_trust(v)
    v.set_defaults(func=cmd_validate)

    b = sub.add_parser("blocks", help="list the block palette",
                       description="List the palette grouped by section, or show one block "
                                   "type with its full documentation.")
    b.add_argument("type", nargs="?", help="a block type (e.g. gain)")
    b.add_argument("--markdown", action="store_true",
                   help="emit the reference page as Markdown (docs/blocks.md)")
    add_trust(b)
    b.add_argument("--diagram", metavar="FILE",
                   help="also list the block types this diagram adds (its plugins: and "
                        "library: folders)")
    b.set_defaults(func=cmd_blocks)

    sv = sub.add_parser("solvers", help="list the solver methods",
                        description="The solver methods: each name one algorithm, and the "
                                    "engines that run it (docs/solvers.md).")
    sv.set_defaults(func=cmd_solvers)

    d = sub.add_parser("draw", help="draw a picture of a diagram",
                       description="Draw the diagram: blocks as boxes, data links as solid "
                                   "arrows, activation links dashed red.")
    d.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos)")
    add_set(d)
    add_trust(d)
    d.add_argument("--out", metavar="PNG",
                   help="image file (default: runs/<diagram file stem>/diagram.png)")
    d.set_defaults(func=cmd_draw)
    im = sub.add_parser("import", help="translate an Xcos diagram (.xcos/.zcos) to YAML",
                        description="Read an Xcos 6.1 file and write the equivalent blocksim "
                                    "diagram: one YAML file, plus one subsystem file per "
                                    "superblock beside it (docs/xcos.md). Nothing the file "
                                    "names is run; a block without a mapping is listed with "
                                    "its path, and nothing is written.")
    im.add_argument("file", help="Xcos file (.xcos or .zcos)")
    im.add_argument("--out", metavar="YAML",
                    help="the diagram file to write (default: print the diagram; subsystem "
                         "files, if any, need --out)")
    im.set_defaults(func=cmd_import)

    ex = sub.add_parser("export", help="write a diagram as an Xcos 6.1 file (.xcos)",
                        description="Compile a diagram and write it as an Xcos file that "
                                    "Xcos 6.1 opens and simulates: each block as the Xcos "
                                    "block it mirrors, subsystems flattened, each recorded "
                                    "signal a TOWS_c on the recording clock (docs/xcos.md).")
    ex.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos)")
    ex.add_argument("--out", metavar="XCOS", required=True, help="the .xcos file to write")
    add_set(ex)
    add_trust(ex)
    ex.add_argument("--final-time", type=_number_or_expr, metavar="T",
                    help="the final time to write (overrides solver.final_time)")
    ex.add_argument("--solver", metavar="NAME",
                    help="solver method to write: auto or LSODA (Xcos's LSodar), BDF (CVODE "
                         "BDF), RK4 "
                         "(Xcos's fixed-step Runge-Kutta); the others become LSodar")
    ex.add_argument("--rtol", type=_positive, metavar="X", help="relative tolerance")
    ex.add_argument("--atol", type=_positive, metavar="X", help="absolute tolerance")
    ex.add_argument("--max-step", type=_positive, metavar="X", help="largest solver step")
    ex.set_defaults(func=cmd_export)

    c = sub.add_parser("cache", help="where the compiled engine keeps its code; --clear",
                       description="The compiled engine caches each diagram structure's "
                                   "generated module and numba's machine code here "
                                   "($BLOCKSIM_CACHE_DIR, default ~/.cache/blocksim).")
    c.add_argument("--clear", action="store_true", help="delete the cached code")
    c.add_argument("--warm", nargs="*", metavar="FILE",
                   help="compile now what the first run of these diagrams loads (default: "
                        "the paper's, diagrams/mrac_master_slave.yaml), then the rest in the "
                        "background (the engine's loop for new structures, sweeps, the "
                        "shipped diagrams; once per installation)")
    c.add_argument("--wait", action="store_true",
                   help="with --warm: wait for the background part too")
    c.add_argument("--progress", action="store_true",
                   help="with --warm: draw the progress bar on stderr even when it is not "
                        "a terminal")
    add_trust(c)
    c.set_defaults(func=cmd_cache)

    from blocksim.engine.study import cli as sweep_cli      # blocksim sweep / plot-sweep (studies)
    sweep_cli.register(sub, add_set)
    _add_serve(sub, add_set, add_trust)
    _add_analysis_parsers(sub, add_set, add_trust)         # blocksim linearize / trim
    return p


def _add_serve(sub, add_set, add_trust) -> None:
    sv = sub.add_parser("serve", help="open a diagram (or a study's folder) in the browser",
                        description="Serve a page that draws the diagram, shows each block's "
                                    "parameters, plots the recorded signals and reruns the "
                                    "diagram when a context value changes or a file is saved "
                                    "(docs/serve.md). The URL printed carries this start's "
                                    "token. Needs the serve extra: pip install "
                                    "'blocksim[serve]'.")
    sv.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos), or a study's "
                                 "output folder (blocksim sweep --out)")
    add_set(sv)
    add_trust(sv)
    sv.add_argument("--port", type=int, default=8600,
                    help="port (default 8600, else the next free one; 0: any free port)")
    sv.add_argument("--host", default="127.0.0.1",
                    help="address to listen on (default 127.0.0.1: this machine only)")
    sv.add_argument("--engine", choices=("auto", "compiled", "interpreted"), default="auto",
                    help="as for blocksim run")
    sv.add_argument("--open", action="store_true", help="open the page in a browser")
    sv.set_defaults(func=cmd_serve)


# -- linearize and trim (engine/analysis, docs/linearize.md) -------------------------------------
def _port_value(text: str) -> tuple[str, str | None]:
    name, sep, value = text.partition("=")
    if not name.strip() or (sep and not value.strip()):
        raise argparse.ArgumentTypeError(f"'{text}' must read BLOCK.PORT or BLOCK.PORT=VALUE")
    return name.strip(), (value.strip() if sep else None)


def _add_analysis_parsers(sub, add_set, add_trust) -> None:
    def common(sp):
        sp.add_argument("file", help="diagram file (YAML, or Xcos .xcos/.zcos)")
        add_set(sp)
        add_trust(sp)
        sp.add_argument("--input", dest="inputs", action="append", type=_port_value,
                        default=[], metavar="BLOCK.PORT[=VALUE]",
                        help="where a perturbation enters: an output port (added to its "
                             "signal, loops stay closed) or an input port (cut open: it reads "
                             "the input instead of its driver); VALUE: the input's value "
                             "(default: what the operating point gives it); repeatable")
        sp.add_argument("--at", type=float, metavar="T",
                        help="the operating point (trim: its start guess): the state at "
                             "time T of a run (default: the initial state)")
        sp.add_argument("--engine", choices=("auto", "compiled", "interpreted"),
                        default="auto", help="the engine of the run to --at T")
        sp.add_argument("--out", metavar="DIR",
                        help="output directory (default: runs/<diagram file stem>)")

    lin = sub.add_parser(
        "linearize", help="the linear model (A, B, C, D) around an operating point",
        description="Linearize the diagram's continuous part from --input to --output around "
                    "the state at --at T of a run, or a trimmed steady state (--steady); "
                    "print the matrices, write linearization.json (and with --plot, Bode, "
                    "step and pole-zero plots). docs/linearize.md.")
    common(lin)
    lin.add_argument("--output", dest="outputs", action="append", default=[], required=True,
                     metavar="BLOCK.PORT", help="a signal (output port) or the signal an "
                                                "input port reads; repeatable")
    lin.add_argument("--steady", action="store_true",
                     help="around the equilibrium found from the operating point with the "
                          "inputs fixed (what blocksim trim finds with its defaults)")
    lin.add_argument("--plot", nargs="?", const="bode,step,pz", metavar="KINDS",
                     help="write bode.png, step.png, pz.png (default all; or a list such as "
                          "bode,pz)")
    lin.set_defaults(func=cmd_linearize)

    tr = sub.add_parser(
        "trim", help="an equilibrium (steady state) for given inputs, as Xcos's steadycos",
        description="Find states (and free inputs) where the derivatives vanish and the "
                    "outputs meet their targets: states free unless --fix-state, inputs "
                    "fixed unless --free-input, outputs free unless given =VALUE, every "
                    "derivative zero unless --free-derivative. Writes trim.json. "
                    "docs/linearize.md.")
    common(tr)
    tr.add_argument("--output", dest="outputs", action="append", type=_port_value,
                    default=[], metavar="BLOCK.PORT[=TARGET]",
                    help="an output to report, fixed at TARGET if given; repeatable")
    tr.add_argument("--free-input", dest="free_inputs", action="append", default=[],
                    metavar="BLOCK.PORT", help="an --input the solution may change")
    tr.add_argument("--fix-state", dest="fixed", action="append", type=_port_value,
                    default=[], metavar="STATE[=VALUE]",
                    help="a state (block.i, or block for all its states) held at VALUE (or "
                         "its starting value)")
    tr.add_argument("--free-derivative", dest="free_derivatives", action="append",
                    default=[], metavar="STATE", help="a state whose derivative need not "
                                                      "vanish (an angle turning at a constant "
                                                      "speed)")
    tr.add_argument("--x0", dest="x0", action="append", type=_port_value, default=[],
                    metavar="STATE=VALUE", help="the start guess of a state")
    tr.set_defaults(func=cmd_trim)


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise _InputError(f"{what}: '{text}' is not a number") from None


def _analysis_inputs(args):
    names = [n for n, _ in args.inputs]
    u = {n: _number(v, f"--input {n}") for n, v in args.inputs if v is not None}
    return names, u


def _matrix_text(name, M, rows, cols) -> str:
    if M.size == 0:
        return f"{name}: (empty)"
    w = max([len(c) for c in cols] + [12])
    rw = max(len(r) for r in rows)
    lines = [f"{name}:", " " * (rw + 2) + "".join(f"{c:>{w + 1}}" for c in cols)]
    for r, row in zip(rows, M):
        lines.append(f"  {r:<{rw}}" + "".join(f" {v:>{w}.6g}" for v in row))
    return "\n".join(lines)


def cmd_linearize(args) -> int:
    import json
    from blocksim.engine.analysis.linearize import linear_model
    if not args.inputs:
        raise _InputError("linearize: give at least one --input BLOCK.PORT")
    kinds = []
    if args.plot:
        from blocksim.engine.analysis.plots import KINDS
        kinds = [k.strip() for k in args.plot.split(",") if k.strip()]
        bad = [k for k in kinds if k not in KINDS]
        if bad:
            raise _InputError(f"--plot {args.plot}: unknown plot '{bad[0]}' (one of "
                              f"{', '.join(KINDS)})")
    model, _ = _load_model(args)
    names, u = _analysis_inputs(args)
    out_dir = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    lock = _claim_output(out_dir)
    try:
        lm = linear_model(model, inputs=names, outputs=args.outputs, at=args.at, u=u or None,
                          steady=args.steady, engine=args.engine)
        print(f"linear model at t = {lm.point.t:.9g}"
              f"{' (steady state)' if args.steady else ''}: {len(lm.states)} states, "
              f"{len(lm.inputs)} inputs, {len(lm.outputs)} outputs")
        print(_matrix_text("A", lm.A, lm.states, lm.states))
        print(_matrix_text("B", lm.B, lm.states, lm.inputs))
        print(_matrix_text("C", lm.C, lm.outputs, lm.states))
        print(_matrix_text("D", lm.D, lm.outputs, lm.inputs))
        moving = float(max(abs(lm.dx0))) if lm.dx0.size else 0.0
        if moving > 1e-9:
            print(f"note: not an equilibrium (|dx/dt| up to {moving:.3g}): the model is of the "
                  "deviations around this point of the trajectory")
        num = sorted(b for b, k in lm.jacobians.items() if k == "numerical")
        print(f"Jacobians: declared by {len(lm.jacobians) - len(num)} of the "
              f"{len(lm.jacobians)} blocks linearized"
              + (f"; numerical for {', '.join(num)} (largest estimated error "
                 f"{max(lm.error.values()):.2g})" if num else ""))
        info = lm.as_dict()
        info["command"] = ["blocksim"] + list(args.argv)
        written = [out_dir / "linearization.json"]
        written[0].write_text(json.dumps(info, indent=1) + "\n")
        if kinds:
            from blocksim.engine.analysis.plots import plot
            try:
                sys_ = lm.state_space()
            except ImportError as exc:
                raise _InputError(str(exc)) from None
            written += plot(sys_, kinds, out_dir, title=f"{Path(args.file).name} at t = "
                                                         f"{lm.point.t:g}")
        print(f"-> {out_dir}/ ({', '.join(p.name for p in written)})")
    finally:
        lock.close()
    return EXIT_OK


def cmd_trim(args) -> int:
    import json
    from blocksim.engine.analysis.trim import trim
    model, _ = _load_model(args)
    names, u = _analysis_inputs(args)
    outs = [n for n, _ in args.outputs]
    y = {n: _number(v, f"--output {n}") for n, v in args.outputs if v is not None}
    fixed = {n: (None if v is None else _number(v, f"--fix-state {n}"))
             for n, v in args.fixed}
    x0 = {}
    for n, v in args.x0:
        if v is None:
            raise _InputError(f"--x0 {n}: give STATE=VALUE")
        x0[n] = _number(v, f"--x0 {n}")
    out_dir = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    lock = _claim_output(out_dir)
    try:
        tr = trim(model, inputs=names, outputs=outs, u=u or None, y=y or None,
                  x0=x0 or None, fixed_states=fixed or None, free_inputs=args.free_inputs,
                  free_derivatives=args.free_derivatives, at=args.at, engine=args.engine)
        print(f"{'equilibrium' if tr.success else 'no equilibrium'}: largest residual "
              f"{tr.residual:.3g} ({tr.nfev} evaluations; {tr.message})")
        w = max([len(n) for n in tr.states + tr.inputs + tr.outputs] + [5])
        for n, v, d in zip(tr.states, tr.x, tr.dx):
            print(f"  x {n:<{w}} {v:>16.10g}   dx/dt {d:.3g}")
        for n, v in zip(tr.inputs, tr.w):
            print(f"  u {n:<{w}} {v:>16.10g}")
        for n, v in zip(tr.outputs, tr.y):
            print(f"  y {n:<{w}} {v:>16.10g}")
        info = tr.as_dict()
        info["command"] = ["blocksim"] + list(args.argv)
        (out_dir / "trim.json").write_text(json.dumps(info, indent=1) + "\n")
        print(f"-> {out_dir}/ (trim.json)")
    finally:
        lock.close()
    return EXIT_OK if tr.success else EXIT_FAILED


# -- helpers ---------------------------------------------------------------------------------
def _err(msg: str) -> None:
    for line in str(msg).splitlines() or [""]:
        print(f"error: {line}", file=sys.stderr)


def _load_model(args):
    from blocksim.engine.compile.model import compile_diagram

    diagram, overrides = _load_diagram(args)
    model = compile_diagram(diagram)
    for w in model.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return model, overrides


def _load_diagram(args):
    """The diagram file with the command's --set and solver options applied (not compiled)."""
    from blocksim.engine.xcos import is_xcos, load_any

    if not Path(args.file).exists():
        raise _InputError(f"{args.file}: no such file")
    diagram = load_any(args.file)
    if is_xcos(args.file):
        print(f"note: {args.file}: an Xcos file, imported on the fly (`blocksim import` shows "
              "the YAML); semantics: xcos (Xcos's numbers where blocksim's exact semantics "
              "differ, docs/semantics.md; --semantics exact for blocksim's)", file=sys.stderr)
    solver = {}
    for opt, key in (("solver", "method"), ("semantics", "semantics"), ("rtol", "rtol"),
                     ("atol", "atol"),
                     ("max_step", "max_step"), ("final_time", "final_time")):
        val = getattr(args, opt, None)
        if val is not None:
            solver[key] = val
    overrides = {k: set_value(v) for k, v in args.sets}
    if overrides or solver:
        diagram = diagram.with_overrides(overrides, solver)
    return diagram, overrides


class _InputError(Exception):
    pass


class Progress:
    """A progress bar on stderr, drawn only on a terminal and only once a run takes > 1 s."""

    def __init__(self, stream=None, delay: float = 1.0, width: int = 30):
        self.stream = stream or sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.monotonic()
        self.delay = delay
        self.width = width
        self.shown = False

    def __call__(self, t: float, t_final: float) -> None:
        if not self.enabled or time.monotonic() - self.start < self.delay:
            return
        frac = min(max(t / t_final if t_final else 1.0, 0.0), 1.0)
        n = int(round(frac * self.width))
        self.stream.write(f"\r[{'#' * n}{'.' * (self.width - n)}] {100 * frac:3.0f}%  "
                          f"t = {t:.6g} / {t_final:.6g}")
        self.stream.flush()
        self.shown = True

    def clear(self) -> None:
        if self.shown:
            self.stream.write("\r" + " " * (self.width + 40) + "\r")
            self.stream.flush()
            self.shown = False


# -- commands --------------------------------------------------------------------------------
def cmd_run(args) -> int:
    """``blocksim run``. From the moment its output folder is claimed, the folder's
    ``run.json`` is this run's, whatever signal comes when: ``running`` (claimed), then
    ``writing`` (the results being written), then the run's status; a signal before the
    results are written writes them with the status ``interrupted`` (what the run had
    computed: all of it, for a signal just after its end), one while they are written leaves
    ``writing`` (docs/reliability.md)."""
    from blocksim.engine.output.results import mark_running
    from blocksim.engine.simulate import check_engine

    wall0 = time.perf_counter()
    model, overrides = _load_model(args)  # (a signal before the folder is claimed: main's
    out_dir = Path(args.out) if args.out else Path("runs") / Path(args.file).stem  # line)
    check_engine(model, args.engine)      # (a method the engine lacks: before anything)
    command = ["blocksim"] + list(args.argv)
    with _Deferred() as held:  # (claimed and marked as this run's together; a signal
        lock = _claim_output(out_dir)   # meanwhile stops the run at its start, below)
        try:
            mark_running(out_dir, model, overrides=overrides, command=command)
        except OSError as exc:
            lock.close()
            raise _InputError(f"--out {out_dir}: cannot write there: "
                              f"{exc.strerror or exc}") from None
    try:
        return _run_into(args, model, overrides, out_dir, command, wall0, held)
    finally:
        lock.close()


def _notice(msg) -> None:
    kind = "warning" if isinstance(msg, Warning) else "notice"
    print(f"{kind}: {msg}", file=sys.stderr)


def _run_into(args, model, overrides, out_dir: Path, command, wall0, held) -> int:
    from blocksim.engine.output.results import update_run_info, write_results
    from blocksim.engine.simulate import simulate

    bar = Progress()
    result = None
    stage = "run"                  # run -> write -> written
    record_dir = out_dir / f".recording.tmp{os.getpid()}"
    try:
        try:
            held.deliver()         # (a signal while the folder was claimed)
            try:
                result = simulate(model, progress=bar, engine=args.engine, notice=_notice,
                                  first_tier=True, record_dir=record_dir)
            finally:
                bar.clear()
            _test_signal("after-run")
            stage = "write"
            paths = write_results(out_dir, result, model, overrides=overrides,
                                  command=command, wall_time=time.perf_counter() - wall0)
            stage = "written"
            written = [p.name for p in paths.values()]
            if args.plot or args.figures:
                from blocksim.engine.output.figures import draw_figures
                from blocksim.engine.output.plotting import plot_signals
                pngs = plot_signals(result, out_dir, model)
                pngs += draw_figures(model.figures, result, model.context, out_dir)
                written += [p.name for p in pngs]
                update_run_info(paths["json"], plots=[p.name for p in pngs],
                                wall_time=time.perf_counter() - wall0)
        except KeyboardInterrupt:
            print(file=sys.stderr)
            if stage == "write":
                _err(f"interrupted while writing the results: {out_dir / 'run.json'} says "
                     "'writing'")
                return _interrupted_code()
            if stage == "written":
                _err(f"interrupted; the run's results were written -> {out_dir}/")
                return _interrupted_code()
            # the loop had ended (or the run had not started): what it computed, as an
            # interrupted run's (a second signal now leaves 'running' or 'writing')
            result = _interrupted(result, model)
            write_results(out_dir, result, model, overrides=overrides, command=command,
                          wall_time=time.perf_counter() - wall0)
            _err(_stopped(result, out_dir))
            return _interrupted_code()
    except OSError as exc:        # the run is done; its results could not all be written
        where = exc.filename or out_dir
        state = ("succeeded" if result.ok else result.status) if result is not None \
            else "stopped"
        _err(f"cannot write the results: {where}: {exc.strerror or exc} (the run itself "
             f"{state})")
        if result is not None and result.error is not None and not result.ok:
            _err(result.error)
        return EXIT_FAILED
    finally:
        if record_dir.exists():            # (a recording not placed: not left behind)
            import shutil
            shutil.rmtree(record_dir, ignore_errors=True)
    if args.figures:
        failed = _figure_runs(args, model, overrides, out_dir, written)
        if failed and result.error is None:
            return EXIT_FAILED
    st = result.stats
    status = result.status if result.ok else f"{result.status} at t = {result.t_end:.9g}"
    print(f"{status}: {st.recorded_samples} samples, {st.steps} steps, {st.events} events, "
          f"{st.wall_time:.3g} s ({result.solver.get('engine', 'interpreted')}) -> {out_dir}/ ({', '.join(written)})")
    spec = result.solver.get("loop_specialisation")
    if result.solver.get("machine_code") == "numba" or result.solver.get("tier") or (
            spec and result.solver.get("loop") == "general"):
        # this structure's library, for its next run, with its loop specialised when it can
        # be (engine/native/aot.py; detached)
        from blocksim.engine.native import aot
        aot.build_in_background(result.solver["structure"], spec)
    if result.status == "interrupted":
        _err(_stopped(result, out_dir))
        return _interrupted_code()
    if result.error is not None:
        _err(result.error)
        cause = getattr(result.error, "__cause__", None)
        if args.traceback and cause is not None:
            import traceback
            traceback.print_exception(cause, file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _stopped(result, out_dir) -> str:
    """The line of an interrupted run whose results were written."""
    if result.t_end >= float(result.solver.get("final_time", float("inf"))):
        return f"interrupted as the run ended (t = {result.t_end:.9g}); its results written"
    if not result.stats.recorded_samples:
        return (f"interrupted at t = {result.t_end:.9g}, before the run recorded anything; "
                f"{out_dir / 'run.json'} says 'interrupted'")
    return f"interrupted at t = {result.t_end:.9g}; partial results written"


def _interrupted(result, model):
    """``result`` as an interrupted run's (all it computed), or, without one (a signal
    before the run's loop, or as its results were made), an interrupted run that recorded
    nothing."""
    import dataclasses

    import numpy as np

    from blocksim.engine.errors import SimulationError
    from blocksim.engine.run.result import Result, Stats
    if result is not None:
        if result.status == "interrupted":
            return result
        return dataclasses.replace(result, status="interrupted",
                                   error=SimulationError("interrupted", result.t_end))
    t0 = float(model.solver["start_time"])
    return Result(t=np.zeros(0),
                  signals={r.name: np.zeros(0) if r.size == 1 else np.zeros((0, r.size))
                           for r in model.record},
                  stats=Stats(), status="interrupted",
                  error=SimulationError("interrupted", t0), t_end=t0,
                  solver=dict(model.solver), context=dict(model.context))


def _claim_output(out_dir: Path):
    """Check, before the run, that the results can go to ``out_dir`` (a folder, created,
    writable) and that no other blocksim run is writing there (a lock held until the end).
    Returns the lock (close it to release)."""
    import fcntl
    if out_dir.exists() and not out_dir.is_dir():
        raise _InputError(f"--out {out_dir}: is a file, not a folder")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        lock = open(out_dir / ".blocksim.lock", "w")
    except OSError as exc:
        raise _InputError(f"--out {out_dir}: cannot write there: {exc.strerror or exc}")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        raise _InputError(f"--out {out_dir}: another blocksim run is writing its results "
                          "there; wait for it or choose another --out")
    import shutil
    for old in out_dir.glob(".recording.tmp*"):   # (a killed run's stream: no run owns it
        shutil.rmtree(old, ignore_errors=True)    # now, the lock is ours)
    return lock


def _on_signal(signum, frame):
    """SIGTERM and SIGHUP stop a run the way Ctrl-C does: partial results written."""
    from blocksim.engine.errors import STOP_SIGNAL
    STOP_SIGNAL[0] = signum
    raise KeyboardInterrupt


def _install_handlers() -> None:
    """The command's handlers (in the main thread): SIGTERM and SIGHUP raise
    KeyboardInterrupt as Ctrl-C does (:func:`_on_signal`), Ctrl-C is Python's own (which
    engine/native/interrupts.py's guard counts); a signal ignored when the process started
    (nohup, a background shell) stays ignored."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) in (signal.SIG_DFL, _note_early, _on_signal):
            signal.signal(sig, _on_signal)
    if signal.getsignal(signal.SIGINT) is _note_early:
        signal.signal(signal.SIGINT, signal.default_int_handler)


class _Deferred:
    """A few statements that must happen together (the output folder claimed and marked
    as this run's): a signal meanwhile is noted, and :meth:`deliver` runs the handler it
    would have met, where the caller handles what it raises."""

    def __enter__(self):
        import threading
        self.noted = []
        self.old = {}
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                h = signal.getsignal(sig)
                if callable(h):
                    self.old[sig] = h
                    signal.signal(sig, lambda signum, frame: self.noted.append(signum))
        return self

    def __exit__(self, *exc):
        for sig, h in self.old.items():
            signal.signal(sig, h)
        return False

    def deliver(self) -> None:
        """The handler of the first signal noted runs now (raising KeyboardInterrupt)."""
        if self.noted:
            sig = self.noted.pop(0)
            self.old.get(sig, signal.default_int_handler)(sig, None)


def _interrupted_code() -> int:
    from blocksim.engine.errors import interrupted_exit_code
    return interrupted_exit_code()


def _figure_runs(args, model, overrides, out_dir, written) -> bool:
    """The other runs the diagram's figures need: one per distinct figure context that this
    run does not provide, written to ``out_dir/<name=value,...>/``; their figures go into
    ``out_dir`` with the others. Returns whether one of them failed."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.output.figures import draw_figures
    from blocksim.engine.diagram.figures import matches
    from blocksim.engine.output.results import write_results
    from blocksim.engine.simulate import simulate

    todo = []
    for fig in model.figures:
        if not matches(fig, model.context) and fig.context not in todo:
            todo.append(fig.context)
    failed = False
    for ctx in todo:
        name = ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                        for k, v in ctx.items())
        d = model.diagram.with_overrides({**overrides, **{k: v for k, v in ctx.items()}})
        m = compile_diagram(d)
        print(f"figure run {name} ...", flush=True)
        bar = Progress()
        try:
            res = simulate(m, progress=bar, engine=args.engine,
                           notice=_notice, first_tier=True)
        finally:
            bar.clear()
        write_results(out_dir / name, res, m, overrides={**overrides, **ctx},
                      command=["blocksim"] + list(args.argv) + [f"(figure run {name})"],
                      wall_time=res.stats.wall_time)
        pngs = draw_figures([f for f in m.figures if f.context == ctx], res, m.context,
                            out_dir)
        written += [p.name for p in pngs]
        print(f"  {res.status}: {res.stats.recorded_samples} samples, {res.stats.wall_time:.3g}"
              f" s -> {out_dir / name}/; figures {', '.join(p.name for p in pngs)}")
        if res.error is not None:
            _err(res.error)
            failed = True
    return failed


def cmd_cache(args) -> int:
    import shutil

    from blocksim.engine.native.codegen import cache_dir
    if args.warm is not None:
        from blocksim.engine.native.interrupts import guard
        with guard():           # (a Ctrl-C in numba's callbacks is not lost)
            return _warm(args.warm, args.wait, args.progress)
    d = cache_dir()
    files = [p for p in d.rglob("*") if p.is_file()] if d.exists() else []
    size = sum(p.stat().st_size for p in files)
    if args.clear:
        if d.exists():
            shutil.rmtree(d / "kernels", ignore_errors=True)
            shutil.rmtree(d / "aot", ignore_errors=True)
        print(f"cleared {d} ({len(files)} files, {size / 1e6:.1f} MB)")
    else:
        n = len([p for p in files if p.suffix == ".py"])
        n_aot = len([p for p in files if p.suffix == ".so" and p.parent.name == "aot"])
        print(f"{d}: {n} compiled diagram structures ({n_aot} with ahead-of-time machine code), "
              f"{len(files)} files, {size / 1e6:.1f} MB")
    return EXIT_OK


def shipped_diagrams() -> list[Path]:
    """The diagrams that come with blocksim (``diagrams/*.yaml`` next to the package: the
    paper's and the skeleton case), if this installation has them."""
    d = Path(__file__).resolve().parent / "diagrams"
    return sorted(d.glob("*.yaml")) if d.is_dir() else []


def _warm(files, wait: bool = False, progress: bool = False) -> int:
    """``blocksim cache --warm [FILE ...] [--wait] [--progress]``: engine/native/warmup.py
    (with ahead-of-time libraries: the first runs' libraries now, the rest in the
    background; without: numba's compiles, here)."""
    from blocksim.engine.native import aot, warmup
    if aot.enabled() and aot.compiler() is not None:
        return warmup.warm(files, wait_all=wait, show=True if progress else None,
                           report=_err)
    if aot.enabled():
        print("ahead-of-time libraries: not built (no C compiler: runs load through numba)")
    return warmup.numba_only(files)


def cmd_validate(args) -> int:
    model, _ = _load_model(args)
    n_links = sum(len(link.dsts) for link in model.links)
    n_events = sum(len(link.dsts) for link in model.events)
    clocks = []
    for cb in model.blocks:
        if cb.block.event_outputs:
            for eo, period, offset in cb.block.schedule(cb.params):
                port = cb.block.event_outputs[eo]
                name = cb.name if len(cb.block.event_outputs) == 1 else f"{cb.name}.{port}"
                if period == float("inf"):
                    clocks.append(f"{name} (once at {offset:g} s)")
                else:
                    clocks.append(f"{name} (every {period:g} s from {offset:g} s)")
    print(f"ok: {len(model.blocks)} blocks, {n_links} links, {n_events} activation links, "
          f"{model.n_x} continuous states, {model.z0.size} discrete states, "
          f"{len(model.record)} recorded signals, clocks: {', '.join(clocks) or 'none'}")
    return EXIT_OK


def cmd_import(args) -> int:
    from blocksim.engine.diagram.reader import load
    from blocksim.engine.xcos import import_file, is_xcos

    src = Path(args.file)
    if not src.exists():
        raise _InputError(f"{args.file}: no such file")
    if not is_xcos(src):
        raise _InputError(f"{args.file}: not an Xcos file (.xcos or .zcos)")
    out = Path(args.out) if args.out else None
    stem = out.stem if out else src.stem
    imp = import_file(src, lambda p: f"{stem}.{p.replace('/', '.')}.yaml")
    if out is None and imp.subsystems:
        raise _InputError(f"{args.file}: has superblocks, which become subsystem files: "
                          "give --out FILE.yaml")
    for n in imp.notes:
        print(f"note: {n}", file=sys.stderr)
    if out is None:
        print(imp.main, end="")
        return EXIT_OK
    files = {out: imp.main}        # (each text written by engine/xcos/yamltext.py, checked)
    files.update({out.parent / f: t for f, t in imp.subsystems.items()})
    out.parent.mkdir(parents=True, exist_ok=True)
    for path, text in files.items():
        path.write_text(text, encoding="utf-8")
    load(out)            # what was written reads back (a bug here is ours, not the file's)
    print(f"wrote {', '.join(str(p) for p in files)}; semantics: xcos (solver.semantics; "
          "exact for blocksim's own, docs/semantics.md)")
    return EXIT_OK


def cmd_export(args) -> int:
    from blocksim.engine.xcos.export import export_model, xcos_solver

    out = Path(args.out)
    if out.suffix.lower() != ".xcos":
        raise _InputError(f"--out {out}: blocksim writes Xcos files as .xcos (XML)")
    model, _ = _load_model(args)
    data = export_model(model)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(out)
    solver = xcos_solver(model.solver)[2]
    print(f"wrote {out} ({len(model.blocks)} blocks, {len(model.record)} TOWS_c; solver: "
          f"{solver}, rtol {model.solver['rtol']:g}, atol {model.solver['atol']:g})")
    return EXIT_OK


def cmd_draw(args) -> int:
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.errors import DiagramError
    from blocksim.engine.output.draw import draw_diagram

    # a diagram that does not compile is drawn as far as it can be built, its problems marked
    diagram, _ = _load_diagram(args)
    problems = ()
    try:
        target = compile_diagram(diagram)
    except DiagramError as exc:
        target, problems = diagram, exc.problems
    out = Path(args.out) if args.out else Path("runs") / Path(args.file).stem / "diagram.png"
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    kinds = FigureCanvasAgg(Figure()).get_supported_filetypes()
    if out.suffix.lstrip(".").lower() not in kinds:
        raise _InputError(f"--out {out}: unknown picture format '{out.suffix}'; use one of "
                          f"{', '.join('.' + k for k in sorted(kinds))}")
    path = draw_diagram(target, out, problems=problems,
                        notice=lambda m: print(f"note: {m}", file=sys.stderr))
    if problems:
        for p in problems:
            _err(p)
        print(f"wrote {path} (the problems above marked in red)")
        return EXIT_INPUT
    print(f"wrote {path}")
    return EXIT_OK


def cmd_serve(args) -> int:
    if not Path(args.file).exists():
        raise _InputError(f"{args.file}: no such file or folder")
    if Path(args.file).is_dir() and not (Path(args.file) / "study.json").is_file():
        raise _InputError(f"{args.file}: a folder without study.json (not a study's output "
                          "folder)")
    from blocksim.engine.serve.app import missing, serve
    if missing():
        raise _InputError(f"blocksim serve needs {', '.join(missing())}: pip install "
                          "'blocksim[serve]'")
    return serve(args.file, host=args.host, port=args.port, engine=args.engine,
                 sets={k: set_value(v) for k, v in args.sets}, open_browser=args.open)


def cmd_blocks(args) -> int:
    from blocksim.engine.block.palette_doc import palette_markdown, palette_text
    from blocksim.engine.compile.palette import palette_registry

    reg = palette_registry(getattr(args, "diagram", None))
    if args.type:
        cls = reg.get(args.type)
        if cls is None:
            close = reg.suggest(args.type)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise _InputError(f"unknown block type '{args.type}'{hint} "
                              "(`blocksim blocks` lists the palette)")
        print(palette_text(reg, cls), end="")
        return EXIT_OK
    print(palette_markdown(reg) if args.markdown else palette_text(reg), end="")
    return EXIT_OK


def cmd_solvers(args) -> int:
    from blocksim.engine.compile.model import (SCIPY_METHODS, SOLVER_ALGORITHMS, SOLVER_ALIASES,
                                               SOLVER_DEFAULTS)

    rows = [(name, "interpreted" if name in SCIPY_METHODS else "compiled, interpreted",
             algo + (" (the default)" if name == SOLVER_DEFAULTS["method"] else ""))
            for name, algo in SOLVER_ALGORITHMS.items()]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    for name, engines, algo in [("method", "engines", "algorithm")] + rows:
        print(f"{name:<{w0}}  {engines:<{w1}}  {algo}")
    for alias, name in SOLVER_ALIASES.items():
        print(f"({alias} is {name})")
    return EXIT_OK


# -- entry point -----------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    from blocksim.engine.errors import BlocksimError, DiagramError, SimulationError

    argv = list(sys.argv[1:] if argv is None else argv)
    _install_handlers()
    from blocksim.engine.errors import STOP_SIGNAL
    STOP_SIGNAL[0] = None
    if _EARLY:                 # (a signal before the handlers: the command stops here)
        STOP_SIGNAL[0] = _EARLY[0] if _EARLY[0] != signal.SIGINT else None
        _EARLY.clear()
        raise KeyboardInterrupt
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:          # argparse: usage errors exit 2, --help exits 0
        return int(exc.code or 0)
    args.argv = argv
    import os
    trust_before = os.environ.get("BLOCKSIM_TRUST_CODE")
    if getattr(args, "trust_code", False):
        os.environ["BLOCKSIM_TRUST_CODE"] = "1"     # (for this command; workers inherit it)
    try:
        return args.func(args)
    except DiagramError as exc:
        for p in exc.problems:
            _err(p)
        return EXIT_INPUT
    except SimulationError as exc:     # a run that could not start
        _err(exc)
        return EXIT_FAILED
    except (BlocksimError, _InputError) as exc:
        _err(exc)
        return EXIT_INPUT
    except OSError as exc:             # cannot write the output directory, ...
        _err(f"{exc.filename}: {exc.strerror or exc}" if exc.filename else exc)
        return EXIT_INPUT
    except KeyboardInterrupt:          # outside a run (cmd_run reports its own)
        print(file=sys.stderr)
        _err("interrupted")
        return _interrupted_code()
    finally:
        if trust_before is None:
            os.environ.pop("BLOCKSIM_TRUST_CODE", None)
        else:
            os.environ["BLOCKSIM_TRUST_CODE"] = trust_before


#: the commands whose process may end at once when they return (no pools, no threads):
#: the interpreter's own teardown after a compiled run (freeing numba's and LLVM's objects)
#: is time the user waits for nothing (benchmarks/startup.py; docs/performance.md, "Start-up")
FAST_EXIT = ("run", "validate", "blocks", "solvers", "draw", "cache", "linearize", "trim")


def entry() -> None:
    """The ``blocksim`` console command: :func:`main`, then the process ends. After one of
    :data:`FAST_EXIT` (and with no other thread left) it ends without the interpreter's
    teardown: the exit handlers run, the streams are flushed, then ``os._exit`` with the
    command's code (every file the command wrote is closed by then)."""
    import threading
    argv = sys.argv[1:]
    try:
        _install_handlers()
        code = main(argv)
    except KeyboardInterrupt:   # (before main's own handling: its imports, the parser)
        print(file=sys.stderr)
        _err("interrupted (before the command began: nothing written)")
        sys.exit(_interrupted_code())
    if argv and argv[0] in FAST_EXIT and threading.active_count() == 1:
        import atexit
        atexit._run_exitfuncs()
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    entry()

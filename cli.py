"""The ``blocksim`` command line: argument parsing and dispatch to the engine modules.

    blocksim run FILE [--set k=v ...] [--final-time T] [--solver NAME] [--rtol X] [--atol X]
                      [--max-step X] [--out DIR] [--plot]
    blocksim validate FILE [--set k=v ...]
    blocksim blocks [TYPE] [--markdown]
    blocksim draw FILE [--set k=v ...] [--out PNG]

Exit codes: 0 success; 1 the run failed (the result files are still written, with what was
recorded); 2 a problem with the input (diagram, file, option); 130 interrupted (Ctrl-C).
User errors are printed as ``error: file:line: block 'b', port 'p': message``, one per line,
never as a traceback.
"""
from __future__ import annotations

import argparse
import dataclasses
import inspect
import sys
import time
from pathlib import Path
from types import MappingProxyType

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

PALETTE_ORDER = ("sources", "math", "nonlinear", "continuous", "discrete", "delay", "sinks")


# -- argument parsing -----------------------------------------------------------------------
def _assignment(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"'{text}' must read name=value (e.g. --set T=0.02)")
    return name, value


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

    def add_set(sp):
        sp.add_argument("--set", dest="sets", action="append", type=_assignment, default=[],
                        metavar="NAME=EXPR",
                        help="replace a context entry (a number or an expression of other "
                             "entries); repeatable")

    r = sub.add_parser("run", help="run a diagram and write its results",
                       description="Run a diagram; write signals.csv, signals.npz and run.json "
                                   "(and with --plot, PNG plots) into the output directory.")
    r.add_argument("file", help="diagram file (YAML)")
    add_set(r)
    r.add_argument("--final-time", type=_number_or_expr, metavar="T",
                   help="simulate until T (overrides solver.final_time)")
    r.add_argument("--solver", metavar="NAME",
                   help="solver method: LSODA, RK45, DOP853, Radau, BDF or RK4")
    r.add_argument("--rtol", type=_positive, metavar="X", help="relative tolerance")
    r.add_argument("--atol", type=_positive, metavar="X", help="absolute tolerance")
    r.add_argument("--max-step", type=_positive, metavar="X", help="largest solver step")
    r.add_argument("--out", metavar="DIR",
                   help="output directory (default: runs/<diagram file stem>, relative to "
                        "the current directory)")
    r.add_argument("--plot", action="store_true",
                   help="also plot the recorded signals (signals.png, signals-2.png, ...)")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a diagram without running it",
                       description="Load and compile a diagram; print a summary or every "
                                   "problem found.")
    v.add_argument("file", help="diagram file (YAML)")
    add_set(v)
    v.set_defaults(func=cmd_validate)

    b = sub.add_parser("blocks", help="list the block palette",
                       description="List the palette grouped by section, or show one block "
                                   "type with its full documentation.")
    b.add_argument("type", nargs="?", help="a block type (e.g. gain)")
    b.add_argument("--markdown", action="store_true",
                   help="emit the reference page as Markdown (docs/blocks.md)")
    b.set_defaults(func=cmd_blocks)

    d = sub.add_parser("draw", help="draw a picture of a diagram",
                       description="Draw the diagram: blocks as boxes, data links as solid "
                                   "arrows, activation links dashed red.")
    d.add_argument("file", help="diagram file (YAML)")
    add_set(d)
    d.add_argument("--out", metavar="PNG",
                   help="image file (default: runs/<diagram file stem>/diagram.png)")
    d.set_defaults(func=cmd_draw)
    return p


# -- helpers ---------------------------------------------------------------------------------
def _err(msg: str) -> None:
    for line in str(msg).splitlines() or [""]:
        print(f"error: {line}", file=sys.stderr)


def _load_model(args):
    from engine.compile import compile_diagram
    from engine.diagram import load

    if not Path(args.file).exists():
        raise _InputError(f"{args.file}: no such file")
    diagram = load(args.file)
    solver = {}
    for opt, key in (("solver", "method"), ("rtol", "rtol"), ("atol", "atol"),
                     ("max_step", "max_step"), ("final_time", "final_time")):
        val = getattr(args, opt, None)
        if val is not None:
            solver[key] = val
    overrides = dict(args.sets)
    if overrides or solver:
        diagram = diagram.with_overrides(overrides, solver)
        # settings from the command line have no line in the file
        lines = {k: v for k, v in diagram.solver_lines.items() if k not in solver}
        diagram = dataclasses.replace(diagram, solver_lines=MappingProxyType(lines))
    return compile_diagram(diagram), overrides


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
    from engine.results import update_run_info, write_results
    from engine.simulate import simulate

    wall0 = time.perf_counter()
    model, overrides = _load_model(args)
    out_dir = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    bar = Progress()
    try:
        result = simulate(model, progress=bar)
    finally:
        bar.clear()
    paths = write_results(out_dir, result, model, overrides=overrides,
                          command=["blocksim"] + list(args.argv),
                          wall_time=time.perf_counter() - wall0)
    written = [p.name for p in paths.values()]
    if args.plot:
        from engine.plotting import plot_signals
        pngs = plot_signals(result, out_dir, model)
        written += [p.name for p in pngs]
        update_run_info(paths["json"], plots=[p.name for p in pngs],
                        wall_time=time.perf_counter() - wall0)
    st = result.stats
    status = result.status if result.ok else f"{result.status} at t = {result.t_end:.9g}"
    print(f"{status}: {st.recorded_samples} samples, {st.steps} steps, {st.events} events, "
          f"{st.wall_time:.3g} s -> {out_dir}/ ({', '.join(written)})")
    if result.status == "interrupted":
        _err(f"interrupted at t = {result.t_end:.9g}; partial results written")
        return EXIT_INTERRUPTED
    if result.error is not None:
        _err(result.error)
        return EXIT_FAILED
    return EXIT_OK


def cmd_validate(args) -> int:
    model, _ = _load_model(args)
    d = model.diagram
    n_links = sum(len(link.dsts) for link in d.links)
    n_events = sum(len(link.dsts) for link in d.events)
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


def cmd_draw(args) -> int:
    from engine.draw import draw_diagram

    model, _ = _load_model(args)
    out = Path(args.out) if args.out else Path("runs") / Path(args.file).stem / "diagram.png"
    path = draw_diagram(model, out)
    print(f"wrote {path}")
    return EXIT_OK


# -- the palette -----------------------------------------------------------------------------
def _size_text(size) -> str:
    if isinstance(size, int):
        return str(size)
    if size is None:
        return "inherited"
    if isinstance(size, str):
        return f"size of {size}"
    return "computed"


def _example_value(q):
    """A value inside ``q``'s bounds, to instantiate a block whose parameter is required."""
    if q.kind in ("float", "vector", "matrix", "int"):
        v = (q.min + 1) if q.min is not None else (min(q.max, 1) if q.max is not None else 1)
        return int(v) if q.kind == "int" else float(v)
    if q.kind == "expr":
        return "0"
    if q.kind == "choice":
        return q.choices[0] if q.choices else None
    if q.kind == "bool":
        return False
    return "x"


def block_ports(cls):
    """``(ports, exact)``: the ports of ``cls`` built with default parameters (``exact``), or
    with example values for required ones (not exact), or ``None`` when that fails."""
    from engine.block import convert_param, make_params

    exact = all(not q.required for q in cls.parameters)
    try:
        values = {}
        for q in cls.parameters:
            raw = _example_value(q) if q.required else q.default
            values[q.name] = convert_param(q, tuple(raw) if isinstance(raw, list) else raw)
        blk = cls("example", make_params(cls, values), {})
    except Exception:
        return None, exact
    ports = {
        "inputs": [(i.name, _size_text(i.size)) for i in blk.inputs],
        "outputs": [(o.name, _size_text(o.size) +
                     ("" if o.depends_on is None else
                      (", not direct feedthrough" if not o.depends_on else
                       f", depends directly on {', '.join(o.depends_on)}")))
                    for o in blk.outputs_],
        "event inputs": list(blk.event_inputs),
        "event outputs": list(blk.event_outputs),
    }
    return ports, exact


def _default_text(q) -> str:
    if q.required:
        return "required"
    d = q.default
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, float):
        return f"{d:g}"
    if isinstance(d, (list, tuple)):
        return "[" + ", ".join(str(x) for x in d) + "]"
    return str(d)


def _grouped(reg):
    groups: dict[str, list] = {}
    for name in reg.names():
        cls = reg.get(name)
        groups.setdefault(cls.category, []).append(cls)
    order = [c for c in PALETTE_ORDER if c in groups] + sorted(set(groups) - set(PALETTE_ORDER))
    return [(c, groups[c]) for c in order]


def _port_lines(cls) -> list[str]:
    ports, exact = block_ports(cls)
    if ports is None:
        return ["ports depend on parameters"]
    lines = []
    for kind in ("inputs", "outputs"):
        items = ports[kind]
        txt = ", ".join(f"{n} ({s})" for n, s in items) if items else "none"
        lines.append(f"{kind}: {txt}")
    for kind in ("event inputs", "event outputs"):
        if ports[kind]:
            lines.append(f"{kind}: {', '.join(ports[kind])}")
    if not exact:
        lines.append("(ports shown for example values of the required parameters; they may "
                     "depend on the parameters)")
    return lines


def _param_line(q) -> str:
    bits = [q.kind, f"default {_default_text(q)}" if not q.required else "required"]
    if q.bounds_text():
        bits.append(q.bounds_text())
    if q.kind == "choice" and q.choices:
        bits.append("one of " + ", ".join(map(str, q.choices)))
    if q.unit:
        bits.append(f"[{q.unit}]")
    return f"{q.name} ({'; '.join(bits)})" + (f": {q.doc}" if q.doc else "")


def _doc_body(cls) -> str:
    doc = inspect.cleandoc(cls.__doc__ or "")
    return doc.split("\n", 1)[1].strip() if "\n" in doc else ""


def palette_text(reg, one=None) -> str:
    out = []
    groups = [(one.category, [one])] if one is not None else _grouped(reg)
    for cat, classes in groups:
        if one is None:
            out.append(f"{cat}:")
        for cls in classes:
            xcos = f"  [Xcos: {cls.xcos}]" if cls.xcos else ""
            out.append(f"  {cls.type_name} - {cls.summary()}{xcos}")
            if one is not None and _doc_body(cls):
                out.append("")
                out.extend("    " + ln if ln else "" for ln in _doc_body(cls).splitlines())
                out.append("")
            out.extend(f"    {ln}" for ln in _port_lines(cls))
            if cls.parameters:
                out.append("    parameters:")
                out.extend(f"      {_param_line(q)}" for q in cls.parameters)
            else:
                out.append("    parameters: none")
        if one is None:
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def _md(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def palette_markdown(reg) -> str:
    out = ["# Block reference", "",
           "Generated by `blocksim blocks --markdown`; do not edit by hand.", ""]
    groups = _grouped(reg)
    for cat, classes in groups:
        out.append(f"- **{cat}**: " + ", ".join(f"[`{c.type_name}`](#{c.type_name})"
                                                for c in classes))
    out.append("")
    for cat, classes in groups:
        out += [f"## {cat.capitalize()}", ""]
        for cls in classes:
            out += [f'<a id="{cls.type_name}"></a>', "", f"### `{cls.type_name}`: "
                    f"{cls.summary()}", ""]
            if cls.xcos:
                out += [f"Mirrors Xcos `{cls.xcos}`.", ""]
            body = _doc_body(cls)
            if body:
                out += ["```text", body, "```", ""]
            ports, exact = block_ports(cls)
            if ports is None:
                out += ["Ports depend on the parameters.", ""]
            else:
                rows = [("input", n, s) for n, s in ports["inputs"]] + \
                       [("output", n, s) for n, s in ports["outputs"]] + \
                       [("event input", n, "") for n in ports["event inputs"]] + \
                       [("event output", n, "") for n in ports["event outputs"]]
                if rows:
                    out += ["| port | name | size |", "|---|---|---|"]
                    out += [f"| {k} | `{n}` | {_md(s)} |" for k, n, s in rows]
                else:
                    out.append("No ports.")
                if not exact:
                    out += ["", "*Ports shown for example values of the required "
                                "parameters.*"]
                out.append("")
            if cls.parameters:
                out += ["| parameter | kind | default | bounds | unit | description |",
                        "|---|---|---|---|---|---|"]
                for q in cls.parameters:
                    bounds = q.bounds_text() or (
                        "one of " + ", ".join(map(str, q.choices)) if q.choices else "")
                    out.append(f"| `{q.name}` | {q.kind} | {_md(_default_text(q))} | "
                               f"{_md(bounds)} | {_md(q.unit)} | {_md(q.doc)} |")
            else:
                out.append("No parameters.")
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def cmd_blocks(args) -> int:
    from engine.registry import default_registry

    reg = default_registry()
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


# -- entry point -----------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    from engine.errors import BlocksimError, DiagramError, SimulationError

    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:          # argparse: usage errors exit 2, --help exits 0
        return int(exc.code or 0)
    args.argv = argv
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
    except KeyboardInterrupt:          # outside the run (the run itself reports it)
        print(file=sys.stderr)
        _err("interrupted")
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())

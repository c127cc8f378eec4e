"""The compile step: from a :class:`~engine.diagram.Diagram` to a runnable :class:`Model`.

In order, collecting every problem before raising:

1. evaluate the context (after ``--set`` overrides) in dependency order;
2. look up each block type, check and evaluate its parameters, build the block instance;
3. resolve links (ports by name; an input driven twice or left open is an error) and
   activation links;
4. resolve port sizes by propagation (inherited sizes flow along links; what stays unknown in a
   loop defaults to 1) and check them;
5. build the port graph with networkx (links, and inside a block an edge from each input to each
   output that depends on it directly), report every algebraic loop with its cycle, and sort it:
   output ports are grouped by topological generation into *calls* of ``Block.outputs``
   (networkx's generations, remembered per graph by engine/compile/order.py, so that a
   structure sorted once is not sorted again and a warm run does not import networkx);
6. give each block its rate: ``CONST`` (computed once), ``DISC`` (computed at the activations
   of a set of event sources, held in between: explicit event inputs, or inherited from the
   blocks driving it, as in Xcos) or ``CONT`` (computed whenever the solver needs it);
7. lay out the flat signal vector and the continuous and discrete state vectors.

The :class:`Model` is immutable: a run keeps its own state (:mod:`engine.simulate`).
"""
from __future__ import annotations

import collections
import functools
import math
from dataclasses import dataclass, field, replace
from blocksim.engine.frozen import FrozenDict as MappingProxyType
from typing import Any, Mapping

import numpy as np

from blocksim.engine.block.api import Block, convert_param, make_params
from blocksim.engine.diagram.reader import Diagram, LinkSpec, PortRef
from blocksim.engine.errors import DiagramError, ExpressionError, ParameterError, ProblemList, Where
from blocksim.engine.block.registry import Registry, is_user_code
from blocksim.engine.compile.checks import probe_problem, return_problem
from blocksim.engine.compile.palette import default_registry
from blocksim.engine.compile.subsystems import FRef, Origin
from blocksim.engine.compile import order
from blocksim.engine.compile.values import _compile_value, _names_used, evaluate_entries

CONST, DISC, CONT = 0, 1, 2
RATE_NAMES = {CONST: "constant", DISC: "discrete", CONT: "continuous"}

MAX_PORT_SIZE = 10_000_000
#: a step or a step bound that would take more steps than this over the run is refused (a
#: typo such as max_step: 5e-324 would otherwise hang; docs/diagram-format.md)
MAX_STEPS = 1e10
#: the solver methods and the algorithm each names (docs/solvers.md, "Names"; run.json's
#: ``solver.algorithm``): one algorithm per name, the same on every engine that has it. The
#: loop's own (engine/run/loop.py, implicit.py) run on both engines; scipy's (SCIPY_METHODS:
#: ODEPACK's LSODA, and scipy's classes as references) on the interpreted engine only
SOLVER_ALGORITHMS = {
    "auto": "Dormand-Prince 5(4) <-> Radau IIA (5), automatic",
    "RK45": "Dormand-Prince 5(4)",
    "DOP853": "Dormand-Prince 8(5,3)",
    "Radau": "Radau IIA (5)",
    "BDF": "NDF/BDF, variable order 1-5",
    "RK4": "Runge-Kutta 4, fixed step",
    "RK8": "Runge-Kutta 8 (DOP853's 8th-order formula), fixed step",
    "LSODA": "ODEPACK's LSODA (Adams <-> BDF, automatic), through scipy",
    "scipy.RK45": "scipy's RK45 (Dormand-Prince 5(4))",
    "scipy.DOP853": "scipy's DOP853 (Dormand-Prince 8(5,3))",
    "scipy.Radau": "scipy's Radau (Radau IIA (5))",
    "scipy.BDF": "scipy's BDF (NDF/BDF, variable order 1-5)",
}
SOLVER_METHODS = tuple(SOLVER_ALGORITHMS)
#: the methods only the interpreted engine runs (scipy's, behind the loop's external-solver
#: seam, engine/run/solvers.py)
SCIPY_METHODS = ("LSODA", "scipy.RK45", "scipy.DOP853", "scipy.Radau", "scipy.BDF")
#: other spellings of a method (scipy's LSODA is ODEPACK's: one algorithm, two names)
SOLVER_ALIASES = {"scipy.LSODA": "LSODA"}
SOLVER_DEFAULTS = {"method": "auto", "rtol": 1e-6, "atol": 1e-6, "max_step": math.inf,
                   "first_step": None, "step": None, "final_time": 10.0, "start_time": 0.0,
                   "time_tolerance": 1e-10, "chatter_window": None, "chatter_count": 100,
                   "semantics": "exact", "max_steps": None, "max_wall_time": None}
#: the values of solver.semantics (docs/semantics.md, "Differences from Xcos"): exact, or
#: Xcos's numbers where blocksim's exact semantics deliberately differ
SEMANTICS = ("exact", "xcos")
#: the chattering window when none is set: zero crossings each closer than this to the one
#: before, ``chatter_count`` times in a row, stop the run (docs/semantics.md, "Chattering")
CHATTER_WINDOW = 1e-9


def interpreted_only(method: str) -> str | None:
    """Why the compiled engine does not run ``method`` (one of SCIPY_METHODS), pointing to
    the compiled method nearest to it; None for the loop's own methods."""
    if method not in SCIPY_METHODS:
        return None
    if method == "LSODA":
        return ("solver method LSODA is ODEPACK's (through scipy), which only the interpreted "
                "engine runs; the compiled automatic method is 'auto' (Dormand-Prince 5(4) "
                "<-> Radau IIA (5))")
    own = method.partition(".")[2]
    return (f"solver method {method} is scipy's class, a reference only the interpreted "
            f"engine runs; the loop's own {own} is '{own}' (both engines)")


@dataclass(frozen=True)
class Call:
    """One call of ``blocks[block].outputs`` that writes the output ports ``ports``."""

    block: int
    ports: tuple[int, ...]


@dataclass
class CBlock:
    """A block inside a model: the instance and where its data lives."""

    index: int
    name: str
    block: Block
    params: Any
    line: int | None
    in_src: list[slice]            # per input: the slice of the signal vector feeding it
    in_src_block: list[int]        # per input: the block driving it
    out: list[slice]               # per output: its slice of the signal vector
    x: slice
    z: slice
    rate: int = CONT
    activators: frozenset = frozenset()   # event sources (block, event output) activating it
    event_in: list[list[tuple[int, int]]] = field(default_factory=list)


@dataclass(frozen=True)
class RecordSpec:
    name: str
    ref: str
    block: int
    port: int
    sl: slice
    size: int
    #: the clock (block, event output) it is sampled on, when the record has several clocks
    #: and this signal names one; None: every recording tick
    on: tuple | None = None


@dataclass(frozen=True)
class DelayLine:
    """A history kept by the engine for a block input read in the past."""

    block: int
    input: int
    src: slice
    size: int
    piecewise_constant: bool        # the source is CONST/DISC: jumps only at events
    max_delay: float | None


@dataclass
class Model:
    """A compiled diagram (:func:`compile_diagram`, ``blocksim.compile``): its block instances,
    the flat layout of signals and states, the order of the calls, the rates, the solver
    settings and what is recorded. It does not change: a run keeps its own state, so one
    model runs many times (:meth:`run`, ``set=`` for other context values), in parallel too.
    ``context`` holds the evaluated context, ``block(name)`` a block by name."""

    diagram: Diagram
    context: Mapping[str, Any]
    blocks: list[CBlock]
    n_sig: int
    x0: np.ndarray
    z0: np.ndarray
    calls: list[Call]
    solver: Mapping[str, Any]
    record: list[RecordSpec]
    record_mode: Mapping[str, Any]
    delay_lines: list[DelayLine]
    event_targets: Mapping[tuple[int, int], tuple[tuple[int, int], ...]]
    #: the port graph as (nodes, edges): ("o", block, output) and ("i", block, input) nodes,
    #: links and feedthrough as edges (:attr:`graph` builds it as a networkx graph)
    port_graph: tuple
    rhs_blocks: frozenset            # CONT blocks needed to evaluate derivatives
    by_name: Mapping[str, int]
    figures: list = field(default_factory=list)   # engine.figures.FigureSpec
    warnings: list = field(default_factory=list)  # things worth saying before a run
    #: the links and activation links between leaf blocks, after flattening subsystems
    #: (block names scoped: ``tissue.law``); ``diagram.links`` are the top file's, as written
    links: tuple = ()
    events: tuple = ()

    @property
    def graph(self):
        """The port graph as a ``networkx.DiGraph`` (built when asked: a run needs only its
        order, which engine/compile/order.py remembers)."""
        import networkx as nx
        g = nx.DiGraph()
        g.add_nodes_from(self.port_graph[0])
        g.add_edges_from(self.port_graph[1])
        return g

    @property
    def n_x(self) -> int:
        return self.x0.size

    def block(self, name: str) -> CBlock:
        return self.blocks[self.by_name[name]]

    def run(self, *, set: Mapping[str, Any] | None = None,  # noqa: A002
            final_time: float | None = None, solver: Mapping[str, Any] | None = None,
            engine: str = "auto", check: bool = True, progress=None):
        """Run this model once; the model does not change, so run it again for the next
        run (``blocksim.run(model, ...)``, the package's API, which this calls).

        ``set``: other values of context entries for this run, applied without compiling
        again when only numbers change (Simulink's tunable parameters): the compile-once,
        change-the-gain loop is ``for kp in gains: model.run(set={"Kp": kp})``.
        ``final_time``, ``solver`` (solver settings), ``engine`` (``auto``, ``compiled``,
        ``interpreted``), ``check`` (raise :class:`SimulationError` if the run fails) and
        ``progress`` (called with ``(t, final_time)``) are :func:`blocksim.run`'s."""
        import blocksim
        return blocksim.run(self, set=set, final_time=final_time, solver=solver,
                            engine=engine, check=check, progress=progress)


# -------------------------------------------------------------------------------------------
def evaluate_context(diagram: Diagram, probs: ProblemList,
                     failed: set[str] | None = None) -> dict[str, Any]:
    """Evaluate the context entries in dependency order (overrides replace entries).

    ``failed`` (if given) receives the names that could not be evaluated, their own problem
    already reported, and those depending on them (not reported again), so that the compile
    step does not also call them "unknown names" where they are used. A subsystem file
    compiled on its own has its parameters, at their defaults, as context entries too.
    """
    failed = set() if failed is None else failed
    raw: dict[str, Any] = {}
    lines: dict[str, int | None] = {}
    params: set[str] = set()
    if diagram.subsystem is not None:
        for q in diagram.subsystem.parameters:
            params.add(q.name)
            lines[q.name] = q.line
            if q.required and q.name not in diagram.overrides:
                probs.add(Where(diagram.path, q.line),
                          f"parameter '{q.name}' has no default: give one (or --set "
                          f"{q.name}=...) to use this subsystem on its own")
                failed.add(q.name)
                continue
            raw[q.name] = q.default
    for k, v in diagram.context.items():
        if k in params:
            probs.add(Where(diagram.path, diagram.context_lines.get(k)),
                      f"context '{k}' has the name of a parameter of the subsystem")
            continue
        raw[k] = v
        lines[k] = diagram.context_lines.get(k)
    for k, v in diagram.overrides.items():
        if k not in raw and k not in failed:
            from difflib import get_close_matches
            close = get_close_matches(k, list(raw), n=3, cutoff=0.5)
            hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
            known = f"; the context has: {', '.join(raw)}" if raw else \
                "; the diagram has no context"
            probs.add(Where(diagram.path), f"{override_text(diagram, k)}: no context entry "
                                           f"'{k}'{hint}{known}")
            continue
        failed.discard(k)
        raw[k] = v
        lines[k] = None

    def add(k, msg):
        probs.add(Where(diagram.path, lines.get(k)), msg)

    def label(k, stage):
        kind = "parameter" if k in params else "context"
        if stage == "parse" and lines.get(k) is None and k in diagram.overrides:
            return f"{diagram.overrides_from} {kind}"
        return kind

    return evaluate_entries(raw, add, failed, label)


def override_text(diagram: Diagram, name: str) -> str:
    """How a message names the override of ``name``: ``--set R=-2``, or ``set={'R': -2}``
    from the Python API."""
    v = diagram.overrides.get(name)
    if diagram.overrides_from == "set=":
        return f"set={{{name!r}: {v!r}}}"
    return f"--set {name}={v}" if name in diagram.overrides else f"--set {name}"


def value_source(diagram: Diagram):
    """For :func:`build_block`: where a context name's value came from, as ``(line, text)``
    (the context's line, or the override and no line), or None."""
    def source(name):
        if name in diagram.overrides:
            return None, override_text(diagram, name)
        if name in diagram.context_lines:
            return diagram.context_lines[name], f"context '{name}' at line " \
                                                f"{diagram.context_lines[name]}"
        return None
    return source


def _eval_param(q, raw, context):
    """Evaluate a raw parameter value against the context, by the parameter's kind."""
    if q.kind in ("str", "expr", "list"):
        return raw
    if q.kind == "choice":
        if isinstance(raw, str) and raw in q.choices:
            return raw
        if isinstance(raw, str) and raw in context:
            return context[raw]
        return raw
    if q.kind == "bool" and isinstance(raw, str) and raw.lower() in (
            "on", "off", "yes", "no", "true", "false"):
        return raw
    fn, _ = _compile_value(raw, set(context))
    return fn(context)


def build_block(fb, semantics: str, report, source=None) -> tuple[Block, Any] | None:
    """One leaf block of a flattened diagram: its parameters evaluated in its scope, converted
    and range-checked, the instance built (``setup``). ``report(line, message)`` receives
    each problem; None when there was one. The compile step calls it for every block, a
    study's rebinding (engine/compile/rebind.py) for the blocks a parameter set changes.
    ``source(name)`` (:func:`value_source`) says where a context name's value came from: a
    value refused that a parameter read from the context is reported there (the context's
    line, or the ``--set``), naming the block's line."""
    spec, cls, scope = fb.spec, fb.cls, fb.scope
    P = report

    def bad_value(qname, line, msg):
        raw = spec.params.get(qname)
        if source is not None and isinstance(raw, str):
            for name in sorted((n for n in _names_used(raw) if n in scope), key=raw.find):
                where = source(name)
                if where is not None:
                    P(where[0], f"{msg} (the value of {where[1]}; line {line} reads "
                                f"{qname}: {raw})")
                    return
        P(line, msg)
    values, ok = {}, True
    declared = {q.name for q in cls.parameters}
    for k in spec.params:
        if k not in declared:
            from difflib import get_close_matches
            close = get_close_matches(k, list(declared), n=2, cutoff=0.5)
            hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close \
                else ""
            plist = ", ".join(q.name for q in cls.parameters) or "none"
            P(spec.param_lines.get(k, spec.line),
              f"unknown parameter '{k}' for type '{spec.type}'{hint}; its "
              f"parameters are: {plist}")
            ok = False
    for q in cls.parameters:
        line = spec.param_lines.get(q.name, spec.line)
        if q.name not in spec.params:
            if q.required:
                P(spec.line, f"missing parameter '{q.name}' ({q.doc or q.kind})")
                ok = False
                continue
            raw = q.default
            if isinstance(raw, (list, tuple)):
                raw = tuple(raw)
        else:
            raw = spec.params[q.name]
        try:
            v = _eval_param(q, raw, scope)
            v = convert_param(q, v)
        except (ExpressionError, ValueError, TypeError, ArithmeticError) as exc:
            if isinstance(exc, ExpressionError) and isinstance(raw, str) and \
                    q.kind in ("float", "vector", "matrix", "int"):
                P(line, f"parameter '{q.name}' must be a number (or an expression of "
                        f"context names), got the text '{raw}': {exc}")
            elif isinstance(exc, ExpressionError):
                P(line, f"parameter '{q.name}': {exc}")
            else:
                bad_value(q.name, line, f"parameter '{q.name}': {exc}")
            ok = False
            continue
        err = q.check_value(v)
        if err:
            bad_value(q.name, line, f"parameter '{q.name}' {err}")
            ok = False
            continue
        values[q.name] = v
    if not ok:
        return None
    params = make_params(cls, values)
    try:
        blk = cls(fb.name, params, scope)
    except ParameterError as exc:
        bad_value(exc.param, spec.param_lines.get(exc.param, spec.line),
                  (f"parameter '{exc.param}': " if exc.param else "") + str(exc))
        return None
    except (ExpressionError, ValueError) as exc:
        P(spec.line, str(exc))
        return None
    except Exception as exc:  # a user block's bug: a clear message, not a traceback
        where = f" (class {cls.__name__} from {fb.plugin or cls.__module__})"
        P(spec.line, f"{cls.type_name}: setup() raised {type(exc).__name__}: {exc}{where}")
        return None
    msg = _api_problem(blk, cls)
    if msg:
        P(spec.line, f"{msg} (class {cls.__name__} from {fb.plugin or cls.__module__})")
        return None
    # solver.semantics: a block whose Xcos counterpart reads an input as it was before
    # the event (the variable delay's delay input) keeps that input's history too
    blk.semantics = semantics
    for name in (getattr(blk, "xcos_history_inputs", ()) if blk.semantics == "xcos"
                 else ()):
        if name not in blk.history_inputs:
            blk.history_inputs = list(blk.history_inputs) + [name]
    return blk, params


# -------------------------------------------------------------------------------------------
#: blocks of the palette whose output does not follow their input at the same instant (the
#: algebraic-loop message names those the registry has), with what each gives
LOOP_BREAKERS = (("unit_delay", "the input one clock tick later"),
                 ("time_delay", "the input a fixed time later"),
                 ("integrator", "the input's integral"),
                 ("transfer_function", "strictly proper: deg num < deg den"))


def _report_loops(nodes, edges, instances, probs, registry=None) -> None:
    """Every algebraic loop of the port graph, as a problem naming its cycle of ports. The
    same text whatever the hash seed: each loop's cycle is the shortest one through an output
    of the block that closes it (the first, in the file's order, of the loop's blocks that
    have a state and still pass their input through at the same instant, the surprise in a
    loop; else the loop's first block), found breadth first in the file's order."""
    import networkx as nx
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)

    def key(node):
        kind, i, j = node
        return (i, kind != "o", j)

    def pname(node):
        kind, i, j = node
        blk = instances[i][1]
        return f"{blk.name}.{(blk.outputs_ if kind == 'o' else blk.inputs)[j].name}"

    def has_state(i):
        _, blk, params = instances[i]
        try:
            return bool(np.size(blk.initial_continuous_state(params))
                        + np.size(blk.initial_discrete_state(params)))
        except Exception:       # (a block's own error: reported by the compile step later)
            return False

    breakers = [f"{name} ({what})" for name, what in LOOP_BREAKERS
                if registry is None or name in registry]
    loops = sorted((c for c in nx.strongly_connected_components(g) if len(c) > 1),
                   key=lambda c: min(map(key, c)))
    for comp in loops:
        blocks = sorted({n[1] for n in comp})
        stateful = [i for i in blocks if has_state(i)]
        closer = (stateful or blocks)[0]
        start = min((n for n in comp if n[0] == "o" and n[1] == closer), key=key)
        # the shortest cycle through start, breadth first, successors in the file's order
        back = {start: None}
        queue = collections.deque([start])
        end = None
        while queue and end is None:
            n = queue.popleft()
            for m in sorted((m for m in g.successors(n) if m in comp), key=key):
                if m == start:
                    end = n
                    break
                if m not in back:
                    back[m] = n
                    queue.append(m)
        cycle = []
        while end is not None:
            cycle.append(end)
            end = back[end]
        cycle.reverse()
        text = " -> ".join(pname(n) for n in cycle + [start])
        fb, blk, _ = instances[closer]
        out = blk.outputs_[start[2]].name
        ins = [blk.inputs[n[2]].name for n in cycle if n[0] == "i" and n[1] == closer]
        if stateful:
            why = (f"Block '{fb.name}' ({blk.type_name}) closes it: it has a state, yet its output "
                   f"{out} follows its input {', '.join(ins) or '?'} at the same instant "
                   "(direct feedthrough, as it declares for these parameters)")
        else:
            why = "Every block on it passes its input to its output at the same instant"
        fb.origin.add(probs, fb.spec.line,
                      f"algebraic loop (outputs that depend on themselves at the same "
                      f"instant): {text}. {why}. Break it with a block whose output does not "
                      f"follow its input at the same instant: {', '.join(breakers)}",
                      fb.name)


def compile_diagram(diagram: Diagram, registry: Registry | None = None) -> Model:
    """Check and compile a diagram. Raises :class:`DiagramError` with every problem found.

    Python code the diagram names (plugin files, ``module:Class``) is taken only from its own
    folder, the library folders and installed plugins (engine/block/registry.py)."""
    from blocksim.engine.block.registry import trusted_roots
    from blocksim.engine.compile.subsystems import default_search_path
    with trusted_roots((diagram.folder,) + default_search_path()):
        return _compile_diagram(diagram, registry)


def _compile_diagram(diagram: Diagram, registry: Registry | None = None) -> Model:
    """The compile step in its stages, each a function below: the blocks built, the links
    resolved, the sizes propagated, the calls ordered, the signals and states laid out, the
    delay lines and the recording. A stage reports every problem it finds to ``probs`` and
    the next runs only when there are none (``raise_if_any``)."""
    b = _build_blocks(diagram, registry or default_registry())
    w = _wire(b)
    b.probs.raise_if_any()
    sizes = _SizePropagation(b, w).run()
    b.probs.raise_if_any()
    nodes, edges, calls = _order(b, w)
    lay = _layout(b, w, sizes)
    need = continuous_upstream(lay.cblocks,
                               [cb.index for cb in lay.cblocks if cb.x.stop > cb.x.start])
    record, rmode = _recording(b, w, lay)
    warnings = _clock_checks(b, lay.cblocks) + _sample_time_warnings(lay.cblocks, diagram.path)
    from blocksim.engine.diagram.figures import parse_figures
    figures, fprobs = parse_figures(diagram.figures, diagram.figure_lines, diagram.path,
                                    {r.name for r in record} | set(b.context))
    b.probs.problems.extend(fprobs)
    b.probs.raise_if_any()
    return Model(
        figures=figures, warnings=warnings, diagram=diagram,
        context=MappingProxyType(b.context), blocks=lay.cblocks, n_sig=lay.n_sig,
        x0=np.concatenate(lay.x_parts) if lay.x_parts else np.zeros(0),
        z0=np.concatenate(lay.z_parts) if lay.z_parts else np.zeros(0),
        calls=calls, solver=MappingProxyType(b.solver), record=record,
        record_mode=MappingProxyType(rmode), delay_lines=_delay_lines(lay.cblocks),
        event_targets=MappingProxyType({k: tuple(v) for k, v in w.event_targets.items()}),
        port_graph=(tuple(nodes), tuple(edges)), rhs_blocks=frozenset(need),
        by_name=MappingProxyType(b.index),
        links=tuple(_plain_links(b.flat.links)), events=tuple(_plain_links(b.flat.events)))


@dataclass
class _Blocks:
    """The compile step's first stage: the context evaluated, the solver settings read, the
    subsystems flattened and the blocks built (``instances``: flat block, block, params)."""
    diagram: Diagram
    registry: Registry
    probs: ProblemList
    context: dict
    solver: dict
    flat: Any
    instances: list
    index: dict          # block name -> its place in instances

    def where(self, line=None, block=None, port=None) -> Where:
        return Where(self.diagram.path, line, block, port)

    def port_of(self, ref, names: list[str], kind: str, link=None) -> int | None:
        """The index of the port ``ref`` names among ``names`` (a block's ports of one
        ``kind``), or None with the problem reported: no such port (the near names, a link
        written reversed), or a port left out where the block has several."""
        blk = self.instances[self.index[ref.block]][1]
        add = ref.origin.add
        probs = self.probs
        if ref.port is None:
            if len(names) == 1:
                return 0
            if not names:
                add(probs, ref.line, f"has no {kind} port", ref.block)
            else:
                add(probs, ref.line, f"has several {kind} ports ({', '.join(names)}): write "
                                     f"{ref.block.rpartition('.')[2]}.<port>", ref.block)
            return None
        if ref.port in names:
            return names.index(ref.port)
        from difflib import get_close_matches
        close = get_close_matches(ref.port, names, n=2, cutoff=0.5)
        hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
        other = [p.name for p in blk.inputs] if kind == "output" else \
            [o.name for o in blk.outputs_] if kind == "input" else []
        if link is not None and ref.port in other:     # (an input where an output goes)
            flip = f": write '{link.dsts[0]} -> {link.src}'" if len(link.dsts) == 1 else ""
            hint = (f"'{ref.port}' is an {'input' if kind == 'output' else 'output'} of it: "
                    f"a link written reversed? A link goes from an output to inputs{flip}; ")
        have = ", ".join(names) if names else "none"
        add(probs, ref.line, f"no {kind} port '{ref.port}' on {blk.type_name} block; {hint}"
                             f"its {kind} ports are: {have}", ref.block, ref.port)
        return None

    def leaf(self, ref) -> int | None:
        return None if ref is None else self.index.get(ref.block)


def _build_blocks(diagram: Diagram, reg: Registry) -> _Blocks:
    probs = ProblemList()
    failed_ctx: set[str] = set()
    context = evaluate_context(diagram, probs, failed_ctx)
    solver = _solver_settings(diagram, context, probs)
    from blocksim.engine.compile.subsystems import flatten
    flat = flatten(diagram, context, failed_ctx, reg, probs)
    instances: list[tuple[Any, Block, Any]] = []
    source = value_source(diagram)                 # (a bad value: where it came from)
    for fb in flat.blocks:
        if fb.failed and any(_names_used(v) & fb.failed for v in fb.spec.params.values()):
            # uses a context entry whose problem is reported: nothing more to say here
            # (and no "unknown name" for a name the context does have)
            continue
        built = build_block(fb, solver["semantics"],
                            lambda line, msg, fb=fb: fb.origin.add(probs, line, msg, fb.name),
                            None if fb.origin.chain else source)
        if built is not None:
            instances.append((fb, *built))
    index = {fb.name: i for i, (fb, _, _) in enumerate(instances)}
    return _Blocks(diagram, reg, probs, context, solver, flat, instances, index)


@dataclass
class _Wiring:
    """The links resolved to ports: ``driver[(block, input)] = (block, output, line)`` and
    the link written for it; the event links both ways; the recorded ports."""
    driver: dict
    link_of: dict
    ev_drivers: dict        # (block, event input) -> [(block, event output)]
    event_targets: dict     # (block, event output) -> [(block, event input)]
    rec_ports: list         # (name, ref, block, output)


def _wire(b: _Blocks) -> _Wiring:
    """Every link, event link and recorded signal resolved to ports, each problem reported
    once: an unknown port, an input driven twice, an input not connected, an event input not
    activated (not for an input whose link has a problem of its own)."""
    instances, probs, flat = b.instances, b.probs, b.flat
    driver: dict[tuple[int, int], tuple[int, int, int | None]] = {}
    # inputs a link was written for whose source has a problem of its own (reported): they are
    # not also "not connected"
    attempted: set[tuple[int, int]] = set()
    link_of: dict[tuple[int, int], Any] = {}
    for link in flat.links:
        si = b.leaf(link.src)
        so = None
        if si is not None:
            so = b.port_of(link.src, [o.name for o in instances[si][1].outputs_], "output",
                           link)
            ins = [p.name for p in instances[si][1].inputs]
            if so is None and link.src.port in ins:    # (reversed: said once, above)
                attempted.add((si, ins.index(link.src.port)))
        for d in link.dsts:
            di = b.leaf(d)
            if di is None:
                continue
            dp = b.port_of(d, [p.name for p in instances[di][1].inputs], "input", link)
            if dp is not None and (so is None or si is None):
                attempted.add((di, dp))
            if dp is None or so is None or si is None:
                continue
            key = (di, dp)
            if key in driver:
                prev = driver[key]
                pname = f"{instances[prev[0]][0].name}." \
                        f"{instances[prev[0]][1].outputs_[prev[1]].name}"
                pl = link_of[key]
                at = f"line {prev[2]}" if pl.origin.file == link.origin.file else \
                    f"{pl.origin.file}:{prev[2]}"
                link.origin.add(probs, link.line, f"input driven twice: by {link.src} here and "
                                f"by {pname} ({at})", d.block, instances[di][1].inputs[dp].name)
                continue
            driver[key] = (si, so, link.line)
            link_of[key] = link

    for i, (fb, blk, _) in enumerate(instances):
        for j, ip in enumerate(blk.inputs):
            if (i, j) not in driver and (i, j) not in attempted and \
                    (fb.name, ip.name) not in flat.attempted and \
                    (fb.name, None) not in flat.attempted:
                fb.origin.add(probs, fb.spec.line, "input is not connected (add a link "
                              f"'... -> {fb.spec.name}.{ip.name}')", fb.name, ip.name)

    ev_drivers: dict[tuple[int, int], list[tuple[int, int]]] = {}
    event_targets: dict[tuple[int, int], list[tuple[int, int]]] = {}
    attempted_ev: set[tuple[int, int]] = set()
    for link in flat.events:
        si = b.leaf(link.src)
        so = None
        if si is not None:
            so = b.port_of(link.src, instances[si][1].event_outputs, "event output")
        for d in link.dsts:
            di = b.leaf(d)
            if di is None:
                continue
            dp = b.port_of(d, instances[di][1].event_inputs, "event input")
            if dp is not None and (so is None or si is None):
                attempted_ev.add((di, dp))
            if dp is None or so is None or si is None:
                continue
            ev_drivers.setdefault((di, dp), []).append((si, so))
            event_targets.setdefault((si, so), []).append((di, dp))
    for i, (fb, blk, _) in enumerate(instances):
        for j, name in enumerate(blk.event_inputs):
            if blk.event_inputs_optional:
                break
            if (i, j) not in ev_drivers and (i, j) not in attempted_ev and \
                    (fb.name, name) not in flat.attempted_ev and \
                    (fb.name, None) not in flat.attempted_ev:
                fb.origin.add(probs, fb.spec.line, f"event input '{name}' is not activated (add "
                              f"an event link 'clock -> {fb.spec.name}' under 'events:')",
                              fb.name, name)

    rec_ports = []        # recorded signals: checked now, with the other reference problems
    for rname, ref in flat.record:
        bi = b.index.get(ref.block)
        if bi is None:
            continue
        j = b.port_of(ref, [o.name for o in instances[bi][1].outputs_], "output")
        if j is not None:
            rec_ports.append((rname, ref, bi, j))
    return _Wiring(driver, link_of, ev_drivers, event_targets, rec_ports)


class _SizePropagation:
    """Every port's size (and a matrix port's (rows, cols) shape) from the blocks'
    declarations along the links, to a fixed point; then the sizes checked (a link's two
    ends, the largest port, each block's ``check_sizes``) and given to the blocks
    (``blk.sizes``, ``blk.shapes``). :meth:`run` returns ``out_size``."""

    def __init__(self, b: _Blocks, w: _Wiring):
        self.b, self.w = b, w
        self.in_size: dict[tuple[int, int], int | None] = {}
        self.out_size: dict[tuple[int, int], int | None] = {}
        # matrix shapes (rows, cols) where a block declares them; a port without one is a
        # column
        self.in_shape: dict[tuple[int, int], tuple[int, int]] = {}
        self.out_shape: dict[tuple[int, int], tuple[int, int]] = {}
        for i, (_, blk, _) in enumerate(b.instances):
            for j, ip in enumerate(blk.inputs):
                self.in_size[(i, j)] = ip.size if isinstance(ip.size, int) else None
            for j, op in enumerate(blk.outputs_):
                self.out_size[(i, j)] = op.size if isinstance(op.size, int) else None
                if isinstance(op.shape, tuple):
                    shp = self.out_shape[(i, j)] = (int(op.shape[0]), int(op.shape[1]))
                    self.out_size[(i, j)] = shp[0] * shp[1]
        self.readers: dict[tuple[int, int], list[tuple[int, int]]] = {}
        for (di, dp), (si, so, _) in w.driver.items():
            self.readers.setdefault((si, so), []).append((di, dp))

    def known_sizes(self, i) -> dict[str, int | None]:
        blk = self.b.instances[i][1]
        s = {ip.name: self.in_size[(i, j)] for j, ip in enumerate(blk.inputs)}
        s.update({op.name: self.out_size[(i, j)] for j, op in enumerate(blk.outputs_)})
        return s

    def shapes_of(self, i) -> dict[str, tuple[int, int]]:
        blk = self.b.instances[i][1]
        return {ip.name: self.in_shape.get((i, j), (self.in_size[(i, j)], 1))
                for j, ip in enumerate(blk.inputs) if self.in_size[(i, j)] is not None}

    def output_size(self, i, blk, op) -> int | None:
        """The size of output ``op`` of block ``i`` from what is known, or None (and its
        shape into out_shape, for a matrix output)."""
        in_size, in_shape, out_shape = self.in_size, self.in_shape, self.out_shape
        j = blk.outputs_.index(op)
        if callable(op.shape):
            shp = op.shape(self.shapes_of(i))
            if shp is None:
                return None
            out_shape[(i, j)] = (int(shp[0]), int(shp[1]))
            return out_shape[(i, j)][0] * out_shape[(i, j)][1]
        follow = [k for k, ip in enumerate(blk.inputs)
                  if (op.size is None and ip.size is None) or
                  (isinstance(op.size, str) and ip.name == op.size)]
        for k in follow:                  # an inherited size keeps its input's shape
            if (i, k) in in_shape:
                out_shape[(i, j)] = in_shape[(i, k)]
                break
        if op.size is None:
            inh = [in_size[(i, k)] for k, ip in enumerate(blk.inputs) if ip.size is None]
            return max(inh) if inh and all(v is not None for v in inh) else None
        if isinstance(op.size, str):
            try:
                return in_size[(i, blk.in_index(op.size))]
            except KeyError:
                return self.known_sizes(i).get(op.size)
        if callable(op.size):
            return op.size(self.known_sizes(i))
        return None

    def propagate(self) -> None:
        """Sizes along the links to a fixed point, with a work list: a block is looked at
        again only when one of its inputs got a size (linear in the diagram, where sweeping
        every link and block until nothing changes takes a sweep per block of a chain;
        benchmarks/validate_scaling.py)."""
        in_size, out_size = self.in_size, self.out_size
        in_shape, out_shape = self.in_shape, self.out_shape
        for (di, dp), (si, so, _) in self.w.driver.items():
            if in_size[(di, dp)] is None and out_size[(si, so)] is not None:
                in_size[(di, dp)] = out_size[(si, so)]
            if (si, so) in out_shape:
                in_shape[(di, dp)] = out_shape[(si, so)]
        work = collections.deque(range(len(self.b.instances)))
        queued = set(work)
        while work:
            i = work.popleft()
            queued.discard(i)
            blk = self.b.instances[i][1]
            got = False
            for j, op in enumerate(blk.outputs_):
                if out_size[(i, j)] is not None:
                    continue
                sz = self.output_size(i, blk, op)
                if sz is None:
                    continue
                out_size[(i, j)] = int(sz)
                got = True
                for (di, dp) in self.readers.get((i, j), ()):
                    if (i, j) in out_shape:
                        in_shape[(di, dp)] = out_shape[(i, j)]
                    if in_size[(di, dp)] is None:
                        in_size[(di, dp)] = int(sz)
                        if di not in queued:
                            work.append(di)
                            queued.add(di)
            if got and i not in queued and any(
                    out_size[(i, j)] is None for j in range(len(blk.outputs_))):
                work.append(i)          # (an output's size may follow from another's)
                queued.add(i)

    def run(self) -> dict[tuple[int, int], int]:
        in_size, out_size = self.in_size, self.out_size
        instances, probs = self.b.instances, self.b.probs
        self.propagate()
        while any(v is None for v in out_size.values()) or \
                any(v is None for v in in_size.values()):
            # a loop of inherited sizes: default the first open output (or input) to 1
            k = next((k for k, v in out_size.items() if v is None), None)
            if k is not None:
                out_size[k] = 1
            else:
                k = next(k for k, v in in_size.items() if v is None)
                in_size[k] = 1
            self.propagate()

        for (di, dp), (si, so, line) in self.w.driver.items():
            dspec = instances[di][1].inputs[dp]
            if in_size[(di, dp)] != out_size[(si, so)]:
                sname = f"{instances[si][0].name}.{instances[si][1].outputs_[so].name}"
                self.w.link_of[(di, dp)].origin.add(
                    probs, line, f"size mismatch: {sname} has size {out_size[(si, so)]}, the "
                    f"input expects {in_size[(di, dp)]}", instances[di][0].name, dspec.name)
        for i, (fb, blk, params) in enumerate(instances):
            blk.sizes = self.known_sizes(i)
            blk.shapes = {ip.name: self.in_shape.get((i, j), (in_size[(i, j)], 1))
                          for j, ip in enumerate(blk.inputs)}
            blk.shapes.update({op.name: self.out_shape.get((i, j), (out_size[(i, j)], 1))
                               for j, op in enumerate(blk.outputs_)})
            big = {n: s for n, s in blk.sizes.items() if s is not None and s > MAX_PORT_SIZE}
            if big:
                n, s = next(iter(big.items()))
                fb.origin.add(probs, fb.spec.line, f"port '{n}' would have size {s}; more than "
                              f"{MAX_PORT_SIZE} elements is surely a mistake", fb.name, n)
                continue
            if probs:
                continue
            try:
                msg = blk.check_sizes()
            except Exception as exc:  # a user block's bug: still a clear message
                msg = f"check_sizes() raised {type(exc).__name__}: {exc}"
            if msg:
                fb.origin.add(probs, fb.spec.line, msg, fb.name)
        return out_size


def _order(b: _Blocks, w: _Wiring) -> tuple[list, list, list[Call]]:
    """The port graph (an output depends on its block's inputs as declared, an input on the
    output that drives it; activation edges), its algebraic loops refused with the cycle
    named, and the calls in topological generations: per generation, each block's outputs
    of it in one call."""
    instances, probs = b.instances, b.probs
    nodes: list = []
    edges: list = []
    for i, (spec, blk, _) in enumerate(instances):
        for j, op in enumerate(blk.outputs_):
            nodes.append(("o", i, j))
            deps = range(len(blk.inputs)) if op.depends_on is None else \
                [blk.in_index(n) for n in op.depends_on]
            for k in deps:
                edges.append((("i", i, k), ("o", i, j)))
        for k, _ in enumerate(blk.inputs):
            nodes.append(("i", i, k))
    for (di, dp), (si, so, _) in w.driver.items():
        edges.append((("o", si, so), ("i", di, dp)))
    edges += _activation_edges(instances, w.event_targets, fb_of=lambda i: instances[i][0],
                               probs=probs)
    probs.raise_if_any()
    gens = order.generations(nodes, edges)     # (networkx's, remembered per graph)
    if gens is None:
        _report_loops(nodes, edges, instances, probs, b.registry)
    probs.raise_if_any()

    calls: list[Call] = []
    for gen in gens:
        per_block: dict[int, list[int]] = {}
        for node in gen:
            if node[0] == "o":
                per_block.setdefault(node[1], []).append(node[2])
        for bi in sorted(per_block):
            calls.append(Call(bi, tuple(sorted(per_block[bi]))))
    return nodes, edges, calls


@dataclass
class _Layout:
    """Where each output's values live in the signal vector, the blocks as compiled (their
    slices of the signals and states, the rates), the initial states in parts."""
    n_sig: int
    out_slices: dict
    cblocks: list
    x_parts: list
    z_parts: list


def _layout(b: _Blocks, w: _Wiring, out_size) -> _Layout:
    instances, probs, driver = b.instances, b.probs, w.driver
    n_sig = 0
    out_slices: dict[tuple[int, int], slice] = {}
    for i, (_, blk, _) in enumerate(instances):
        for j in range(len(blk.outputs_)):
            n = out_size[(i, j)]
            out_slices[(i, j)] = slice(n_sig, n_sig + n)
            n_sig += n
    x_parts, z_parts = [], []
    nx_, nz_ = 0, 0
    cblocks: list[CBlock] = []
    for i, (fb, blk, params) in enumerate(instances):
        try:
            x0 = np.asarray(blk.initial_continuous_state(params), dtype=float).reshape(-1)
            z0 = np.asarray(blk.initial_discrete_state(params), dtype=float).reshape(-1)
        except Exception as exc:
            fb.origin.add(probs, fb.spec.line, f"cannot build the initial state: {exc}", fb.name)
            continue
        msg = _state_problem(blk, x0, z0, float(b.solver["start_time"]))
        if msg:
            fb.origin.add(probs, fb.spec.line, msg + f" (class {type(blk).__name__} from "
                          f"{fb.plugin or type(blk).__module__})", fb.name)
            continue
        x_parts.append(x0)
        z_parts.append(z0)
        cb = CBlock(
            index=i, name=fb.name, block=blk, params=params, line=fb.spec.line,
            in_src=[out_slices[driver[(i, k)][:2]] for k in range(len(blk.inputs))],
            in_src_block=[driver[(i, k)][0] for k in range(len(blk.inputs))],
            out=[out_slices[(i, j)] for j in range(len(blk.outputs_))],
            x=slice(nx_, nx_ + x0.size), z=slice(nz_, nz_ + z0.size),
            event_in=[w.ev_drivers.get((i, k), []) for k in range(len(blk.event_inputs))])
        nx_ += x0.size
        nz_ += z0.size
        cblocks.append(cb)
    probs.raise_if_any()

    _assign_rates(cblocks)
    for cb in cblocks:
        msg = _fired_outputs_problem(cb)
        if msg:
            instances[cb.index][0].origin.add(probs, cb.line, msg, cb.name)
    probs.raise_if_any()
    return _Layout(n_sig, out_slices, cblocks, x_parts, z_parts)


def _delay_lines(cblocks: list[CBlock]) -> list[DelayLine]:
    """A history line for each input a block reads in the past (``history_inputs``)."""
    lines = []
    for cb in cblocks:
        for name in cb.block.history_inputs:
            k = cb.block.in_index(name)
            src = cb.in_src_block[k]
            lines.append(DelayLine(cb.index, k, cb.in_src[k], cb.in_src[k].stop -
                                   cb.in_src[k].start,
                                   cblocks[src].rate != CONT, cb.block.max_history))
    return lines


def _recording(b: _Blocks, w: _Wiring, lay: _Layout) -> tuple[list[RecordSpec], dict]:
    """The recorded signals (the record section's, then each scope's input under its name)
    and the recording's mode: the clocks it samples on, ``every``, ``decimate``."""
    instances, probs, diagram = b.instances, b.probs, b.diagram
    record = []
    for rname, ref, bi, j in w.rec_ports:
        sl = lay.out_slices[(bi, j)]
        record.append(RecordSpec(rname, str(ref), bi, j, sl, sl.stop - sl.start))
    for cb in lay.cblocks:   # scopes: their input, under their name
        rname = getattr(cb.block, "records_as", None)
        if rname is None:
            continue
        prefix = b.flat.prefix.get(cb.name, "")
        if prefix and not rname.startswith(prefix):   # a scope inside a subsystem
            rname = prefix + rname
        if any(r.name == rname for r in record):
            fb = instances[cb.index][0]
            fb.origin.add(probs, cb.line, f"recorded name '{rname}' is used twice", cb.name)
            continue
        src, so = w.driver[(cb.index, 0)][:2]
        sl = lay.out_slices[(src, so)]
        ref = f"{instances[src][0].name}.{instances[src][1].outputs_[so].name}"
        record.append(RecordSpec(rname, ref, src, so, sl, sl.stop - sl.start))
    rmode = dict(diagram.record_mode)
    clocks = dict(diagram.record_clocks)
    at = b.where(diagram.record_line)
    if "on" in rmode or clocks:
        def clock_of(on):
            ref = None
            if isinstance(on, str) and on in b.index:
                ref = FRef(on, None, diagram.record_line, Origin(diagram.path))
            elif isinstance(on, str) and on.rpartition(".")[0] in b.index:
                ref = FRef(on.rpartition(".")[0], on.rpartition(".")[2], diagram.record_line,
                           Origin(diagram.path))
            if ref is None:
                probs.add(at, f"record: 'on: {on}' must name a clock block")
                return None
            eo = b.port_of(ref, instances[b.index[ref.block]][1].event_outputs, "event output")
            return None if eo is None else (b.index[ref.block], eo)
        on = rmode.get("on", ())
        ons = list(on) if isinstance(on, (list, tuple)) else [on]
        if not ons and not clocks:
            probs.add(at, "record: 'on' needs at least one clock")
        pairs = [clock_of(o) for o in ons]
        by_name = {n: clock_of(c) for n, c in clocks.items()}
        allp = [p_ for p_ in pairs + list(by_name.values()) if p_ is not None]
        if allp:
            rmode["on"] = allp[0]
            rmode["on_all"] = tuple(dict.fromkeys(allp))
        record = [replace(r, on=by_name.get(r.name)) if len(rmode.get("on_all", ())) > 1
                  else r for r in record]
    if "every" in rmode:
        try:
            fn, _ = _compile_value(rmode["every"], set(b.context))
            ev = float(fn(b.context))
            if not ev > 0:
                raise ValueError(f"must be > 0, got {ev:g}")
            rmode["every"] = ev
        except (ExpressionError, ValueError, TypeError) as exc:
            probs.add(at, f"record: 'every' {exc}")
    if "decimate" in rmode:
        d = rmode["decimate"]
        if isinstance(d, bool) or not isinstance(d, int) or d < 1:
            probs.add(at, f"record: 'decimate' must be an integer >= 1, got {d!r}")
    return record, rmode


def _clock_checks(b: _Blocks, cblocks: list[CBlock]) -> list[str]:
    """Clocks: a period below 10 x the time tolerance (its ticks would merge) is a problem;
    a run of more than 1e9 ticks is legal but worth a warning before it starts."""
    warnings = []
    solver, path = b.solver, b.diagram.path
    ttol = float(solver["time_tolerance"])
    span = float(solver["final_time"]) - float(solver["start_time"])
    for cb in cblocks:
        if not cb.block.event_outputs:
            continue
        try:
            sched = cb.block.schedule(cb.params)
        except Exception as exc:
            b.probs.add(b.where(cb.line, cb.name),
                        f"schedule() raised {type(exc).__name__}: {exc}")
            continue
        for eo, period, offset in sched:
            if math.isinf(period):
                continue
            if not period > 10 * ttol:
                b.probs.add(b.where(cb.line, cb.name, cb.block.event_outputs[eo]),
                            f"period {period:g} s is not above 10 x the time tolerance "
                            f"({ttol:g} s): ticks that close are one event")
            elif span / period > 1e9:
                warnings.append(f"{path}: block '{cb.name}': {span / period:.3g} ticks until "
                                f"final_time {solver['final_time']:g}; this run will take very "
                                "long (about 0.4 ms per tick interpreted)")
    return warnings


def _plain_links(links):
    """Flattened links as LinkSpecs between leaf blocks (what engine.draw shows)."""
    for link in links:
        if link.src is None:
            continue
        yield LinkSpec(PortRef(link.src.block, link.src.port, link.line),
                       tuple(PortRef(d.block, d.port, d.line) for d in link.dsts), link.line)


#: the compute functions' arguments (engine/block/api.py)
_SIGNATURES = {"outputs": "t, x, z, u, p, y", "state_outputs": "t, x, z, p, y",
               "derivatives": "t, x, z, u, p, dx", "update": "t, x, z, u, p, fired",
               "zero_crossings": "t, x, z, u, p, g",
               "select_modes": "t, x, z, u, p, crossed, fresh",
               "jacobians": "t, x, z, u, p, A, B, C, D"}


@functools.lru_cache(maxsize=4096)
def _n_parameters(fn) -> int | None:
    """How many parameters ``fn`` takes (``inspect.signature`` costs 0.2 ms, and a sweep
    compiles the same diagram's blocks once per run: 6 ms a run on the paper's)."""
    import inspect
    try:
        return len(inspect.signature(fn).parameters)
    except (TypeError, ValueError):
        return None


def _signature_problem(blk: Block, fns) -> str | None:
    """A compute function that is not a static method, or takes other arguments than the
    API's (a block written for the API before blocksim 0.2 returned arrays)."""
    import inspect
    cls = type(blk)
    for name, args in _SIGNATURES.items():
        fn = getattr(fns, name)
        if fn is None or isinstance(fn, str):
            continue
        if name in cls.__dict__ or any(name in c.__dict__ for c in cls.__mro__[1:-1]
                                       if c is not Block):
            raw = inspect.getattr_static(cls, name)
            if not isinstance(raw, staticmethod):
                return (f"{name}() must be a @staticmethod {name}({args}) computing into its "
                        "last argument (engine/block/api.py; docs/compose-a-block.md)")
        want = args
        if name == "outputs" and blk.history_inputs:
            want += ", H, lines"
        if name == "outputs" and blk.outputs_take_fired:
            want += ", fired"
        if name == "derivatives" and fns.derivatives_use_outputs:
            want = "t, x, z, u, p, y, dx"
        n = _n_parameters(fn)
        if n is not None and n != len(want.split(", ")):
            return (f"{name}() takes {n} argument(s); the API's is {name}({want}), computing "
                    "into its last argument (engine/block/api.py)")
        msg = return_problem(name, fn)
        if msg:
            return msg
    return None


def _api_problem(blk: Block, cls) -> str | None:
    """Cheap checks of a block class against the API, before anything runs."""
    from blocksim.engine.block.records import field_problem
    for kind, ports in (("input", blk.inputs), ("output", blk.outputs_)):
        for port in ports:
            bad = field_problem(port.name)
            if bad:
                return f"{kind} port {bad}: port names are the fields of u and y"
    if type(blk).functions is not Block.functions:
        return None      # generated functions (they depend on the sizes): checked later
    fns = blk.functions()
    if blk.outputs_ and fns.outputs is None:
        return (f"declares output ports ({', '.join(o.name for o in blk.outputs_)}) but does "
                "not define outputs(t, x, z, u, p, y)")
    for o in blk.outputs_:
        if o.depends_on:
            bad = [n for n in o.depends_on if n not in {i.name for i in blk.inputs}]
            if bad:
                return (f"output '{o.name}' depends_on names no input port: "
                        f"{', '.join(bad)}")
    return _signature_problem(blk, fns)


def _state_problem(blk: Block, x0, z0, t0: float = 0.0) -> str | None:
    """After sizes are known: the declared states and surfaces have their functions, and a
    plugin's functions index what it declares (engine/compile/checks.py)."""
    from blocksim.engine.block.records import freeze, functions_of
    try:
        freeze(blk)             # derived() and the numbers' kinds, functions(): kept
        fns = functions_of(blk)
    except Exception as exc:  # noqa: BLE001 - a plugin's bug
        return f"cannot build its compute functions: {type(exc).__name__}: {exc}"
    if type(blk).functions is not Block.functions:
        msg = _signature_problem(blk, fns)
        if msg:
            return msg
    if x0.size and fns.derivatives is None:
        return (f"has a continuous state of size {x0.size} but does not define "
                "derivatives(t, x, z, u, p, dx)")
    if callable(blk.n_zero_crossings):
        return ("n_zero_crossings is a method: make it a @property (or a class attribute, "
                "n_zero_crossings = 1)")
    try:
        nzc = int(blk.n_zero_crossings)
    except Exception as exc:  # noqa: BLE001
        return f"n_zero_crossings raised {type(exc).__name__}: {exc}"
    if nzc and (fns.zero_crossings is None or fns.select_modes is None):
        return (f"declares {nzc} zero-crossing surface(s) but does not define "
                "zero_crossings(t, x, z, u, p, g) and select_modes(t, x, z, u, p, crossed, "
                "fresh)")
    if not nzc and (fns.zero_crossings is not None or fns.select_modes is not None) \
            and not fns.source and is_user_code(fns.zero_crossings or fns.select_modes):
        return ("defines zero_crossings() / select_modes() but declares no surface: "
                "n_zero_crossings is 0, so the engine never calls them (give the block the "
                "property n_zero_crossings, returning how many surfaces zero_crossings "
                "writes)")
    if not fns.source and any(is_user_code(getattr(fns, f)) for f in _SIGNATURES
                              if getattr(fns, f) is not None):
        return probe_problem(blk, fns, x0, z0, t0)
    return None


#: a time stamp's first value (:func:`time_stamps`): no pass is ever asked for this time
STAMP_NONE = -1.7976931348623157e308


def time_stamps(model: "Model") -> dict[int, int]:
    """The blocks whose outputs a pass computes only when ``t`` differs from the time they
    were last computed at (their stamp), with the stamp's index in the signal vector: after
    the ``n_sig`` signals, one per block, in block order (engine/native/codegen.py writes
    the test; engine/compile/rebind.py's ``initial_signals`` starts them at
    :data:`STAMP_NONE`). A block qualifies if it declares ``pure_time`` and has no input,
    no continuous or discrete state, no zero crossing, no event input, no update and no
    held output: its outputs are then a function of ``t`` and of parameters that stay fixed
    during a run, so the outputs held in the signal vector are those of the stamp's time."""
    out = {}
    for cb in model.blocks:
        blk = cb.block
        if (getattr(blk, "pure_time", False) and not blk.inputs and cb.x.stop == cb.x.start
                and cb.z.stop == cb.z.start and not blk.n_zero_crossings
                and not blk.event_inputs and not blk.history_inputs and not blk.holds_output
                and not blk.has_update and cb.rate == CONT):
            out[cb.index] = model.n_sig + len(out)
    return out


def continuous_upstream(cblocks, seeds) -> set[int]:
    """``seeds`` and every continuous block whose outputs reach one of them through
    continuous blocks (held outputs of discrete blocks stop the walk)."""
    out = set(seeds)
    stack = list(seeds)
    while stack:
        bi = stack.pop()
        for src in cblocks[bi].in_src_block:
            if cblocks[src].rate == CONT and src not in out:
                out.add(src)
                stack.append(src)
    return out


def _activation_edges(instances, event_targets, fb_of, probs) -> list:
    """Edges that order a block activated through an event output fired at an activation
    (``fires="activation"``) after what decides it: the output named by ``when``, through
    chains of such outputs (docs/semantics.md, "Events that blocks fire")."""
    def conds(si, so, seen=()):
        blk = instances[si][1]
        kind = blk.event_output_kind(so)
        if kind.fires != "activation" or (si, so) in seen:
            return []
        if kind.when is not None:
            names = [o.name for o in blk.outputs_]
            return [("o", si, names.index(kind.when))] if kind.when in names else []
        out = []            # always: what decides the events that activate it
        for (src, eo), targets in event_targets.items():
            if any(d == si for d, _ in targets):
                out += conds(src, eo, seen + ((si, so),))
        return out
    edges = []
    for (si, so), targets in event_targets.items():
        blk = instances[si][1]
        kind = blk.event_output_kind(so)
        if kind.fires != "activation":
            continue
        if kind.when is not None and kind.when not in [o.name for o in blk.outputs_]:
            fb = fb_of(si)
            fb.origin.add(probs, fb.spec.line, f"event output '{blk.event_outputs[so]}' fires "
                          f"when output '{kind.when}' has a value, but the block has no such "
                          "output", fb.name)
            continue
        for c in conds(si, so):
            for di, _ in targets:
                for j in range(len(instances[di][1].outputs_)):
                    edges.append((c, ("o", di, j)))
    return edges


def _fired_outputs_problem(cb: CBlock) -> str | None:
    """An event output fired at activations needs a block that is activated by events (not
    a continuous one), and one fired at a state's time a state of that index."""
    blk = cb.block
    for k, name in enumerate(blk.event_outputs):
        kind = blk.event_output_kind(k)
        if kind.fires == "activation" and cb.rate == CONT:
            return (f"event output '{name}' fires at the block's activations, but the block is "
                    "continuous (always active): activate it by events (an event input, or a "
                    "discrete block driving it)")
        if kind.fires == "state" and not 0 <= kind.state < cb.z.stop - cb.z.start:
            return (f"event output '{name}' fires at the time in discrete state "
                    f"{kind.state}, but the block has {cb.z.stop - cb.z.start} discrete "
                    "state(s)")
    return None


def _sample_time_warnings(cblocks: list[CBlock], path) -> list[str]:
    """A block that declares its sample time (``Block.sample_time_param``: a discrete PID's
    ``Ts``) whose sampling event input is driven by a clock of another period: its integral
    and derivative are scaled for a period it does not run at."""
    out = []
    for cb in cblocks:
        name = getattr(cb.block, "sample_time_param", "")
        if not name or not cb.event_in:
            continue
        ts = float(getattr(cb.params, name))
        for bi, eo in cb.event_in[0]:
            src = cblocks[bi]
            try:
                sched = src.block.schedule(src.params)
            except Exception:          # (reported with the clocks)
                continue
            for k, period, _ in sched:
                if k == eo and math.isfinite(period) and \
                        abs(period - ts) > 1e-9 * max(period, ts):
                    out.append(f"{path}: block '{cb.name}': {name} = {ts:g} s, but "
                               f"'{src.name}' activates it every {period:g} s: its "
                               f"integral and derivative are computed for {name}; make "
                               f"them equal (one context entry for both)")
    return out


def _assign_rates(cblocks: list[CBlock]) -> None:
    """CONT if the block has continuous state, zero crossings or depends on time; DISC with
    its event sources if it has event inputs; otherwise inherited from its drivers (Xcos)."""
    inherit = []
    for cb in cblocks:
        blk = cb.block
        explicit = frozenset(src for srcs in cb.event_in for src in srcs)
        own = frozenset((cb.index, k) for k in range(len(blk.event_outputs)))
        if blk.activates_itself:          # (its own events activate it, whatever its rate)
            explicit |= own
        if blk.holds_output and not (cb.x.stop > cb.x.start or blk.n_zero_crossings):
            cb.rate, cb.activators = DISC, explicit | own
        elif cb.x.stop > cb.x.start or blk.time_dependent or blk.n_zero_crossings:
            cb.rate, cb.activators = CONT, explicit
        elif blk.event_inputs or blk.activates_itself:
            cb.rate, cb.activators = DISC, explicit
        else:
            cb.rate, cb.activators = CONST, frozenset()
            inherit.append(cb)
    changed = True
    while changed:
        changed = False
        for cb in inherit:
            rate, acts = CONST, set()
            for src in cb.in_src_block:
                s = cblocks[src]
                rate = max(rate, s.rate)
                if s.rate == DISC:
                    acts |= s.activators
            if rate == CONT:
                acts = set()
            if rate != cb.rate or frozenset(acts) != cb.activators:
                cb.rate, cb.activators = rate, frozenset(acts)
                changed = True


def _solver_settings(diagram: Diagram, context, probs: ProblemList) -> dict[str, Any]:
    s = dict(SOLVER_DEFAULTS)
    lines = diagram.solver_lines
    for k, v in diagram.solver.items():
        line = lines.get(k)
        if k == "method":
            if not isinstance(v, str):
                probs.add(Where(diagram.path, line), f"solver method must be text, got {v!r}")
                continue
            names = {m.lower(): m for m in SOLVER_METHODS}
            names.update({a.lower(): m for a, m in SOLVER_ALIASES.items()})
            match = names.get(v.lower())
            if match is None:
                probs.add(Where(diagram.path, line), f"unknown solver method '{v}'; choose "
                                                     f"one of {', '.join(SOLVER_METHODS)}")
                continue
            s[k] = match
            continue
        if k == "semantics":
            if not isinstance(v, str) or v.lower() not in SEMANTICS:
                probs.add(Where(diagram.path, line), f"unknown semantics {v!r}; choose one of "
                                                     f"{', '.join(SEMANTICS)} (docs/semantics.md)")
                continue
            s[k] = v.lower()
            continue
        where = "" if line else " (given on the command line)"
        if v is None:
            if k in SOLVER_DEFAULTS and SOLVER_DEFAULTS[k] is not None:
                probs.add(Where(diagram.path, line), f"solver setting '{k}'{where} must be a "
                                                     "number, got nothing (null)")
                continue
            s[k] = None
            continue
        if isinstance(v, bool):
            probs.add(Where(diagram.path, line), f"solver setting '{k}'{where} must be a "
                                                 f"number, got {v!r}")
            continue
        try:
            fn, _ = _compile_value(v, set(context))
            val = float(fn(context))
        except (ExpressionError, ValueError, TypeError, ArithmeticError) as exc:
            probs.add(Where(diagram.path, line), f"solver setting '{k}'{where}: cannot "
                                                 f"evaluate: {type(exc).__name__}: {exc}"
                      if isinstance(exc, ArithmeticError) else
                      f"solver setting '{k}'{where}: {exc}")
            continue
        if k in ("rtol", "atol", "max_step", "first_step", "step", "time_tolerance",
                 "chatter_window", "chatter_count", "max_steps", "max_wall_time") \
                and not val > 0:
            probs.add(Where(diagram.path, line), f"solver setting '{k}'{where} must be > 0, "
                                                 f"got {val:g}")
            continue
        if k in ("rtol", "atol", "time_tolerance", "first_step", "chatter_window",
                 "chatter_count", "max_steps", "max_wall_time") and not math.isfinite(val):
            probs.add(Where(diagram.path, line), f"solver setting '{k}'{where} must be finite, "
                                                 f"got {val:g}")
            continue
        if k in ("final_time", "start_time") and not math.isfinite(val):
            probs.add(Where(diagram.path, line), f"solver setting '{k}' must be finite")
            continue
        if k == "max_steps":
            if val != int(val):
                probs.add(Where(diagram.path, line), f"solver setting 'max_steps'{where} "
                                                     f"must be a whole number, got {val:g}")
                continue
            val = int(val)
        if k == "chatter_count":
            if val != int(val) or val < 2:
                probs.add(Where(diagram.path, line), f"solver setting 'chatter_count'{where} "
                                                     f"must be a whole number >= 2, got {val:g}")
                continue
            val = int(val)
        s[k] = val
    if s["final_time"] <= s["start_time"]:
        probs.add(Where(diagram.path, lines.get("final_time")),
                  f"final_time ({s['final_time']:g}) must be after start_time "
                  f"({s['start_time']:g})")
    else:
        span = s["final_time"] - s["start_time"]
        for k in ("max_step", "step"):
            h = s.get(k)
            if h is not None and span / h > MAX_STEPS:
                probs.add(Where(diagram.path, lines.get(k)), (
                    f"solver setting '{k}' = {h:g} would take more than {MAX_STEPS:.0e} steps "
                    f"over the run ({span:g} s); blocksim takes at most that many"))
    return s


def load_and_compile(path, overrides: Mapping[str, Any] | None = None,
                     solver: Mapping[str, Any] | None = None,
                     registry: Registry | None = None) -> Model:
    """Convenience: read a file, apply overrides, compile."""
    from blocksim.engine.diagram.reader import load
    d = load(path)
    if overrides or solver:
        d = d.with_overrides(overrides, solver)
    return compile_diagram(d, registry)


__all__ = ["compile_diagram", "load_and_compile", "Model", "CBlock", "Call", "CONST", "DISC",
           "CONT", "DiagramError"]

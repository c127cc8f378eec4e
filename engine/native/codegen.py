"""A diagram's glue: the functions the event loop (engine/run/loop.py) calls, as source.

What is generated. From a compiled :class:`~engine.compile.model.Model` and its
:class:`~engine.run.schedule.Schedule` (which holds every structural decision: call lists,
the continuous cone of the derivatives, which clocks are critical, delay lines,
breakpoints), this module writes the source of a Python module:

- imports of the blocks' compute functions (the static methods of their classes; generated
  source for expression blocks), each compiled by :func:`engine.native.jit.jitted`;
- one function per call list: ``_pass_init`` (the start), ``_pass_cont`` (every continuous
  output), ``_pass_cont_fresh`` (the same, choosing modes afresh), ``_rhs`` (the derivatives'
  cone, then the derivatives), ``_surf`` and ``_select_crossed`` (zero crossings),
  ``_event_calls`` and ``_event_updates`` (what an event computes, for any set of simultaneous
  clocks given as a bit mask: each call is guarded by the mask of the clocks that need it,
  which is exactly the schedule's per-event plan, since a plan is a union over the clocks
  that fire);
- the structural constants (sizes, method, recording mode, masks).

The same body is written twice with two headers: compiled (numba, the views of
engine/native/views.py) and plain Python (engine/run/pymode.py), so both runs execute the
same calls in the same order. Each call line ends with ``# b<index>``: the block it calls,
for the Python run's error messages.

Every call passes views of three flat arrays (signals, states, parameters); slice bounds are
literals, so the generated text is the diagram's structure and nothing else. Parameter values,
initial states, clock periods, delays, tolerances and the final time are runtime arrays: a
sweep or ``--set`` reuses the compiled code.

The cache. The module is written to ``$BLOCKSIM_CACHE_DIR`` (default
``$XDG_CACHE_HOME/blocksim``, i.e. ``~/.cache/blocksim``) under ``kernels/`` as
``bsk_<hash>.py``, named by the SHA-256 of its text, of the kernel modules it imports and of
the numba, numpy and Python versions; numba caches the machine code next to it
(``__pycache__``). A second run of the same structure, in any process, loads it instead of
compiling. ``blocksim cache`` shows the location and size; ``blocksim cache --clear`` (or
deleting the directory) empties it.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from blocksim.engine.compile.model import (CONT, Model, continuous_upstream, interpreted_only,
                                          time_stamps)
from blocksim.engine.block.records import _encode, functions_of, glue_record, layout
from blocksim.engine.run.schedule import Schedule
from blocksim.engine.native import usercode

#: the methods the loop has itself, and their codes (engine/run/abi.py): its RK4, RK8, RK45
#: and DOP853, the implicit kernels of engine/run/implicit.py for BDF and Radau, and its
#: automatic method ``auto``; both engines run them (the interpreted engine as Python). The
#: scipy methods (compile.model.SCIPY_METHODS) are the interpreted engine's alone, through the
#: loop's external-solver seam (code 3)
METHODS = {"RK4": 0, "RK8": 1, "RK45": 2, "DOP853": 4, "BDF": 5, "Radau": 6, "auto": 7}
#: the derivatives' pass inlines its kernels up to this many calls (the paper's diagram: 17)
INLINE_MAX_CALLS = 100_000
#: the event's pass inlines its kernels too: more compile, a faster run (docs/performance.md,
#: "Tried and not kept")
INLINE_EVENTS = True
#: glue functions longer than this many statements are split into helpers; the first tier's
#: (no kernel inlined: each statement a call, quick to compile) only past FIRST_TIER_CHUNK:
#: the paper's event pass (25 statements) is then one function, not two parts and the
#: function that calls them, whose first run is slower (docs/performance.md, "Tried and
#: not kept")
CHUNK = 24
FIRST_TIER_CHUNK = 64
MAX_SOURCES = 62
#: first capacity of each history line (entries) and of the recording when the number of
#: samples is not known beforehand; both double when full (_grow)
HIST_CAP = 256
REC_CAP = 4096
#: the loop returns to Python after this many events (progress bar, Ctrl-C), or earlier after
#: its work budget (engine/simulate.py: adapted so that a call lasts 20-100 ms); each call
#: costs ~0.4 ms of numba finding the glue's nine functions' addresses, so not too often:
#: 100,000 events of the paper's diagram take ~30 ms (at 20,000 its 15 calls cost 20 ns a tick)
CHUNK_EVENTS = 100_000
_FIELDS = ("outputs", "derivatives", "update", "zero_crossings", "select_modes",
           "state_outputs")


class Unsupported(Exception):
    """The diagram cannot run compiled (the message says why, in one line)."""


from blocksim.engine.native.paths import cache_dir  # noqa: E402,F401  (where, for all)


# ---------------------------------------------------------------------------------------
@dataclass
class Plan:
    """Everything a compiled run needs besides the module: built per run (cheap)."""

    run: Schedule                  # the structural decisions, and blame after a failure
    source: str
    key: str
    P: np.ndarray
    method: str
    C: tuple = ()                  # the structural numbers of engine.run.loop (runtime arrays)
    python_text: Any = ""          # the same functions for the plain-Python run (or a
                                   # function that writes them: only a Python run needs them)

    @property
    def python_source(self) -> str:
        if callable(self.python_text):
            self.python_text = self.python_text()
        return self.python_text
    modules: tuple = ()            # the modules of the blocks' functions it imports


#: scipy's RK45 tableau (scipy/integrate/_ivp/rk.py, class RK45: Dormand-Prince 5(4) and its
#: quartic dense output), written out with the same fractions so that the values are the same
#: doubles (tests/test_compiled.py checks them against scipy's): importing scipy.integrate
#: takes 0.3-0.8 s, more than the paper's whole compiled run, and a compiled run needs nothing
#: else from it
RK45_C = np.array([0, 1/5, 3/10, 4/5, 8/9, 1])
RK45_A = np.array([
    [0, 0, 0, 0, 0],
    [1/5, 0, 0, 0, 0],
    [3/40, 9/40, 0, 0, 0],
    [44/45, -56/15, 32/9, 0, 0],
    [19372/6561, -25360/2187, 64448/6561, -212/729, 0],
    [9017/3168, -355/33, 46732/5247, 49/176, -5103/18656]])
RK45_B = np.array([35/384, 0, 500/1113, 125/192, -2187/6784, 11/84])
RK45_E = np.array([-71/57600, 0, 71/16695, -71/1920, 17253/339200, -22/525, 1/40])
RK45_P = np.array([
    [1, -8048581381/2820520608, 8663915743/2820520608, -12715105075/11282082432],
    [0, 0, 0, 0],
    [0, 131558114200/32700410799, -68118460800/10900136933, 87487479700/32700410799],
    [0, -1754552775/470086768, 14199869525/1410260304, -10690763975/1880347072],
    [0, 127303824393/49829197408, -318862633887/49829197408, 701980252875 / 199316789632],
    [0, -282668133/205662961, 2019193451/616988883, -1453857185/822651844],
    [0, 40617522/29380423, -110615467/29380423, 69997945/29380423]])


def _dop853_coefficients():
    """scipy's DOP853 coefficients (scipy/integrate/_ivp/dop853_coefficients.py, which imports
    only numpy), read from scipy's own file without importing the scipy.integrate package
    (0.3-0.8 s of imports a compiled run does not need)."""
    mod = sys.modules.get("scipy.integrate._ivp.dop853_coefficients")
    if mod is not None:
        return mod
    mod = _DOP853.get("mod")
    if mod is None:
        spec = importlib.util.find_spec("scipy")       # (finds the package, imports nothing)
        path = (Path(spec.submodule_search_locations[0]) / "integrate" / "_ivp"
                / "dop853_coefficients.py") if spec is not None else None
        if path is None or not path.is_file():
            from scipy.integrate._ivp import dop853_coefficients as mod
        else:
            s = importlib.util.spec_from_file_location("_blocksim_dop853_coefficients", path)
            mod = importlib.util.module_from_spec(s)
            s.loader.exec_module(mod)
        _DOP853["mod"] = mod
    return mod


_DOP853: dict = {}


def _tableau(method: str):
    """The Runge-Kutta arrays the loop reads (A, B, C, E, P, stages). DOP853: its full 16-stage
    A and C (the last three stages are the dense output's), E = E5 then E3, P = D."""
    if method == "DOP853":
        dc = _dop853_coefficients()
        ns = dc.N_STAGES
        return (dc.A, dc.B, dc.C, np.concatenate([dc.E5, dc.E3]), dc.D, ns)
    if method not in ("RK4", "RK8"):
        # (auto: its non-stiff phase; BDF, Radau and scipy's methods: shapes only)
        return RK45_A, RK45_B, RK45_C, RK45_E, RK45_P, 6
    if method == "RK8":
        dc = _dop853_coefficients()
        ns = dc.N_STAGES
        return dc.A[:ns, :ns], dc.B, dc.C[:ns], np.zeros(ns + 1), np.zeros((ns + 1, 4)), ns
    # RK4 is written out in the loop's _step; the arrays only give the shapes
    return np.zeros((4, 4)), np.zeros(4), np.zeros(4), np.zeros(5), np.zeros((5, 4)), 4


def _arr(a) -> str:
    a = np.asarray(a)
    if a.dtype.kind in "iub":
        return f"np.array({a.astype(np.int64).tolist()!r}, dtype=np.int64)"
    return f"np.array({np.asarray(a, float).tolist()!r}, dtype=np.float64)"


#: the empty generated functions, compiled once in engine.run.loop
_NONE = {"SIG_SURF": "none_surf", "SIG_SELECT": "none_select",
         "SIG_EVENT_UPDATES": "none_updates"}


def _histories(lines: list[str]) -> list[str]:
    """The first line of a glue function whose calls read histories (``, H, (``: a block
    with history inputs): the histories' arrays made from the descriptor the loop passes
    (engine.native.views.hist; the arrays themselves in the plain-Python run)."""
    return ["    H = _H(Hd)"] if any(", H, (" in ln for ln in lines) else []


def _sl(name: str, s: slice) -> str:
    """A view of a float64 array: engine.native.views.view, without reference counting."""
    return f"_V({name}, {s.start}, {s.stop})"


@dataclass(frozen=True)
class Stmt:
    """One call of a glue function and when it runs: the text glue writes it as lines
    (:meth:`lines`), the table glue (engine/native/table.py) as an entry of its call table.

    ``stamp``: a pure function of time, called only when ``sig[stamp]`` is not ``t`` (then
    set to it); ``mask`` / ``rec``: an event's call, when a clock of the mask fires or a
    sample is due; ``dirs``: a mode choice, when a surface of ``dirs[lo:hi]`` crossed;
    ``has``: an update (the function returns whether one ran)."""

    call: str
    stamp: int | None = None
    event: bool = False
    mask: int = 0
    rec: bool = False
    dirs: tuple[int, int] | None = None
    has: bool = False
    #: an event's forwarded source (docs/semantics.md, "Events that blocks fire"): its bit
    #: joins ``M`` when the block of ``call``'s mask is activated and, with ``when``, the
    #: signal ``sig[when[0]]`` equals ``when[1]``
    forward: int = 0
    when: tuple[int, float] | None = None

    def lines(self) -> list[str]:
        if self.forward:
            cond = f"(M & {self.mask}) != 0" + (
                f" and sig[{self.when[0]}] == {self.when[1]!r}" if self.when else "")
            return [f"if {cond}:", f"    M |= {self.forward}"]
        inner = [self.call] if self.stamp is None else [
            f"if sig[{self.stamp}] != t:", f"    {self.call}", f"    sig[{self.stamp}] = t"]
        if self.dirs is not None:
            return [f"if np.any(dirs[{self.dirs[0]}:{self.dirs[1]}] != 0):",
                    *("    " + ln for ln in inner)]
        if self.event:
            cond = " or ".join(([f"(M & {self.mask}) != 0"] if self.mask else [])
                               + (["rec"] if self.rec else []))
            return [f"if {cond}:", *("    " + ln for ln in inner),
                    *(["    has = True"] if self.has else [])]
        return inner


def _fired_text(cb, bit) -> str:
    """The flags of ``cb``'s event inputs in an event of the sources ``M`` (a tuple's text)."""
    flags = []
    for ev in cb.event_in:
        em = 0
        for s in ev:
            em |= bit.get(s, 0)
        flags.append(f"(M & {em}) != 0, ")
    return "(" + "".join(flags) + ")"


def _place_always(body: list, always: list, m, srcs) -> list:
    """The sources forwarded at every activation (``fires="activation"`` without ``when``)
    placed in the event's calls: after every statement that sets one of the bits activating
    their block (at the start when none does)."""
    left = list(always)
    while left:
        for item in left:
            b, act = item
            setters = [i for i, st in enumerate(body) if st.forward and st.forward & act]
            pending = any(b2 & act for b2, _ in left if b2 != b)
            if pending:
                continue
            body.insert(max(setters) + 1 if setters else 0,
                        Stmt("", event=True, mask=act, forward=b))
            left.remove(item)
            break
        else:
            names = [f"{m.blocks[k[0]].name}.{m.blocks[k[0]].block.event_outputs[k[1]]}"
                     for k in srcs if any(1 << srcs.index(k) == b for b, _ in left)]
            raise Unsupported("event outputs fired at activation form a cycle: "
                              + ", ".join(names))
    return body


class _Gen:
    def __init__(self, model: Model, run: Schedule, inline: bool = True):
        self.m = model
        self.run = run
        self.inline_ok = inline         # (False: the first tier, engine/simulate.py)
        self.chunk = CHUNK if inline else FIRST_TIER_CHUNK
        self.lines: list[str] = []
        self.imports: dict[tuple[str, str], str] = {}   # (module, name) -> local name
        self.sources: list[str] = []
        self.kernels: list[dict[str, str | None]] = []  # per block: field -> local name
        self.use_y: list[bool] = []                     # per block: derivatives take y
        self.modules: set[str] = set()
        self.functions: dict[str, Any] = {}             # local name -> block function
        self.inlined: set[str] = set()
        P_parts, self.poff = [], []
        self.rec_p: list[str] = []      # per block: the source building its p
        self.rec_u: list[str] = []      # per block: the name of its u / y record class
        self.rec_y: list[str] = []
        self.records: dict[str, str] = {}   # record class name -> local alias
        self.checked: set[str] = set()      # locals compiled with bounds checking
        self.has_updates = True             # (set by _events: whether a block updates)
        off = 0
        for cb in model.blocks:
            blk = cb.block
            k = functions_of(blk)
            fields, p = layout(blk)
            P_parts.append(p)
            self.poff.append((off, off + p.size))
            self.rec_p.append(glue_record(fields, off, self.record([f.name for f in fields])))
            self.rec_u.append(self.record([i.name for i in blk.inputs]))
            self.rec_y.append(self.record([o.name for o in blk.outputs_]))
            off += p.size
            names = {}
            src_names = {}
            if k.source:
                self.sources.append(k.source)
            for f in _FIELDS:
                fn = getattr(k, f)
                if fn is None:
                    names[f] = None
                elif isinstance(fn, str):
                    if not k.source:
                        raise Unsupported(f"block '{cb.name}': function {f} names {fn!r} but "
                                          "gives no source")
                    key = ("<src>", fn)
                    if key not in self.imports:
                        self.imports[key] = f"_k{len(self.imports)}"
                        src_names[key] = fn
                    names[f] = self.imports[key]
                else:
                    fn = getattr(fn, "py_func", fn)
                    mod = getattr(fn, "__module__", None)
                    qn = getattr(fn, "__qualname__", "")
                    if not mod or "<" in qn or qn.count(".") > 1:
                        raise Unsupported(f"block '{cb.name}': {f} must be a static method of "
                                          f"a module-level class or a module-level function "
                                          f"(got {qn or fn!r})")
                    key = (mod, qn)
                    if key not in self.imports:
                        self.imports[key] = f"_k{len(self.imports)}"
                        self.functions[self.imports[key]] = fn
                        if usercode.is_user(fn) and not _check_none():  # a plugin: checked
                            self.checked.add(self.imports[key])
                    names[f] = self.imports[key]
                    self.modules.update(usercode.modules_of(fn) if usercode.is_user(fn)
                                        else (mod,))
            self.kernels.append(names)
            self.use_y.append(bool(k.derivatives_use_outputs))
        self.P = np.concatenate(P_parts) if P_parts else np.zeros(0)
        self.hist_lines: dict[int, list[int]] = {}
        for li, (dl, _) in enumerate(run.lines):
            self.hist_lines.setdefault(dl.block, []).append(li)
        # zero-crossing offsets per block
        self.zc = {bi: gs for bi, _, _, _, _, _, gs, _ in run.zc_blocks}
        # the pure functions of time: computed only when t is not their stamp's
        self.stamps = time_stamps(model)

    def record(self, fields) -> str:
        """The local alias of the record class with these fields (engine.block.records)."""
        name = _encode(tuple(fields))
        if name not in self.records:
            self.records[name] = f"_R{len(self.records)}"
        return self.records[name]

    # -- call text ---------------------------------------------------------------------------
    def args(self, bi: int, xname="x") -> str:
        cb = self.m.blocks[bi]
        u = ", ".join(_sl("sig", s) for s in cb.in_src)
        return (f"t, {_sl(xname, cb.x)}, {_sl('z', cb.z)}, {self.rec_u[bi]}({u}), "
                f"{self.rec_p[bi]}")

    def y(self, bi: int) -> str:
        cb = self.m.blocks[bi]
        return f"{self.rec_y[bi]}({', '.join(_sl('sig', s) for s in cb.out)})"

    def state_only(self, bi: int, call) -> bool:
        """Whether ``call`` writes only outputs declared with depends_on=() and the block
        has a ``state_outputs`` kernel for them."""
        if call is None or self.kernels[bi]["state_outputs"] is None:
            return False
        outs = self.m.blocks[bi].block.outputs_
        return all(outs[j].depends_on == () for j, _ in call[4])

    def out_call(self, bi: int, xname="x", inline=False, call=None, fired=None) -> str:
        """The call computing ``call``'s outputs of block ``bi``; ``fired``: the text of
        the event inputs' flags, for a block whose outputs take them (none fired
        outside its events)."""
        cb = self.m.blocks[bi]
        if self.state_only(bi, call):
            fn = self.kernels[bi]["state_outputs"]
            fn = self.inline(fn) if inline else fn
            return (f"{fn}(t, {_sl(xname, cb.x)}, {_sl('z', cb.z)}, {self.rec_p[bi]}, "
                    f"{self.y(bi)})  # b{bi}")
        fn = self.kernels[bi]["outputs"]
        if fn is None:
            return ""
        if inline:
            fn = self.inline(fn)
        y = self.y(bi)
        extra = ""
        if cb.block.history_inputs:
            lines = self.hist_lines.get(bi, [])
            extra = ", H, (" + "".join(f"{li}, " for li in lines) + ")"
        if cb.block.outputs_take_fired:
            extra += ", " + (fired or "(" + "False, " * len(cb.block.event_inputs) + ")")
        return f"{fn}({self.args(bi, xname)}, {y}{extra})  # b{bi}"

    def stamped(self, bi: int, call: str, **when) -> list[Stmt]:
        """``call`` as a statement (none if it is empty): for a pure function of time
        (engine/compile/model.py, ``time_stamps``), only when ``t`` is not the time its
        outputs were computed at."""
        return [Stmt(call, self.stamps.get(bi), **when)] if call else []

    def select_fresh(self, bi: int) -> str:
        fn = self.kernels[bi]["select_modes"]
        if fn is None:
            return ""
        gs = self.zc[bi]
        return f"{fn}({self.args(bi)}, _ZI[{gs.start}:{gs.stop}], True)  # b{bi}"

    # -- functions ---------------------------------------------------------------------------
    def fn(self, header: str, stmts: list[Stmt], ret: str | None = None, sig="SIG_PASS"):
        """Write one glue function. A long body is split into helpers of at most
        :data:`CHUNK` statements, called in order: numba's compile time grows faster than
        linearly with a function's size (benchmarks/scaling.py), so bounded pieces keep a
        large diagram's compile time proportional to its size."""
        mask_ret = sig == "SIG_EVENT_CALLS"    # (returns M, with the sources forwarded)
        body = ([f"{ret} = False"] if ret else []) + [ln for st in stmts for ln in st.lines()]
        name, params = header.split("(", 1)
        none = _NONE.get(sig)
        empty = len(body) <= (1 if ret else 0)
        if sig == "SIG_EVENT_UPDATES":
            self.has_updates = not empty
        if none is not None and empty:
            self.lines += [f"{name} = {none}", "", ""]  # compiled once, in engine.run.loop
            return
        flag = ret is not None
        if flag:
            assert body and body[0] == f"{ret} = False"
            body = body[1:]
        stmts: list[list[str]] = []
        for b in body:
            if b.startswith("    ") and stmts:
                stmts[-1].append(b)
            else:
                stmts.append([b])
        params = params.rstrip(")")
        # a user's function inlined here is checked where it is compiled: in this function
        # (numba applies a function's bounds checks to the code inlined into it)
        check = any(f"{local}i(" in ln for local in self.checked_locals()
                    for st in stmts for ln in st)
        if len(stmts) > self.chunk:
            calls = []
            for i in range(0, len(stmts), self.chunk):
                part = f"{name}__{i // self.chunk}"
                lines = [ln for st in stmts[i:i + self.chunk] for ln in st]
                self.lines.append("@njit(cache=True, boundscheck=True)" if any(
                    f"{local}i(" in ln for local in self.checked_locals() for ln in lines)
                    else "@njit(cache=True)")
                self.lines.append(f"def {part}({params}):")
                self.lines += _histories(lines)
                if flag:
                    self.lines.append(f"    {ret} = False")
                self.lines += ["    " + ln for ln in lines]
                if flag:
                    self.lines.append(f"    return {ret}")
                if mask_ret:
                    self.lines.append("    return M")
                self.lines += ["", ""]
                calls.append(f"{part}({params})")
            stmts = [[f"{ret} = {c} or {ret}" if flag else
                      (f"M = {c}" if mask_ret else c)] for c in calls]
            # (a function that only calls its parts allocates nothing: without reference
            # counting, which would incref and decref each array of H around each call)
            self.lines.append(f"@_glue({sig}, nrt=False)")
        else:
            self.lines.append(f"@_glue({sig}, boundscheck=True)" if check
                              else f"@_glue({sig})")
        self.lines.append(f"def {header}:")
        self.lines += _histories([ln for st in stmts for ln in st])
        if flag:
            self.lines.append(f"    {ret} = False")
        for st in stmts:
            self.lines += ["    " + ln for ln in st]
        if flag:
            self.lines.append(f"    return {ret}")
        elif mask_ret:
            self.lines.append("    return M")
        elif not stmts:
            self.lines.append("    pass")
        self.lines.append("")
        self.lines.append("")

    def checked_locals(self):
        """The locals of the block functions compiled with bounds checks."""
        return [loc for loc in self.imports.values()
                if loc in self.checked or _check_all()]

    def inline(self, local: str) -> str:
        """The kernel's dispatcher inlined at numba's IR level (for the derivatives' pass,
        run four times a step: 2x faster, measured, at the cost of compiling it there)."""
        self.inlined.add(local)
        return local + "i"

    def calls_body(self, calls, fresh=False, xname="x", inline=False) -> list[Stmt]:
        body = []
        for c in calls:
            bi = c[0]
            if fresh and bi in self.zc and self.select_fresh(bi):
                body.append(Stmt(self.select_fresh(bi)))
            body += self.stamped(bi, self.out_call(bi, xname, inline, c))
        return body

    def generate(self) -> str:
        run, m = self.run, self.m
        sig = "(t, x, z, sig, P, Hd)"
        init, cont = self.calls_body(run.init_calls, fresh=True), self.calls_body(run.cont_calls)
        self.fn(f"_pass_cont{sig}", cont)
        if init == cont:    # (no modes to choose, no held outputs): one function less
            self.lines += ["_pass_init = _pass_cont", "", ""]
        else:
            self.fn(f"_pass_init{sig}", init)
        if run.zc_blocks:
            self.fn(f"_pass_cont_fresh{sig}", self.calls_body(run.cont_calls, fresh=True))
        else:       # no modes to choose: the same pass (one function less to compile)
            self.lines += ["_pass_cont_fresh = _pass_cont", "", ""]
        # inlining is worth its compile time only for a small cone: numba's IR inlining grows
        # faster than linearly with the cone (benchmarks/scaling.py measures it)
        inline = self.inline_ok and len(run.rhs_calls) + len(run.deriv) <= INLINE_MAX_CALLS
        body = self.calls_body(run.rhs_calls, xname="y", inline=inline)
        full = {c[0] for c in run.rhs_calls if not self.state_only(c[0], c)}
        for bi, _, _, _, xs, *_ in run.deriv:
            fn = self.kernels[bi]["derivatives"]
            if fn is None:
                raise Unsupported(f"block '{m.blocks[bi].name}' has continuous state but no "
                                  "derivatives kernel")
            fn = self.inline(fn) if inline else fn
            if self.use_y[bi]:
                if bi not in full and self.out_call(bi, "y", inline):
                    # (its outputs are not in the pass: computed here)
                    body.append(Stmt(self.out_call(bi, "y", inline)))
                body.append(Stmt(f"{fn}({self.args(bi, 'y')}, {self.y(bi)}, "
                                 f"{_sl('dx', xs)})  # b{bi}"))
            else:
                body.append(Stmt(f"{fn}({self.args(bi, 'y')}, {_sl('dx', xs)})  # b{bi}"))
        self.fn("_rhs(t, y, z, sig, P, Hd, dx)", body, sig="SIG_RHS")
        body, body2 = [], []
        for bi, _, _, _, _, _, gs, _ in run.zc_blocks:
            fz = self.kernels[bi]["zero_crossings"]
            fs = self.kernels[bi]["select_modes"]
            if fz is None or fs is None:
                raise Unsupported(f"block '{m.blocks[bi].name}' has zero crossings but no "
                                  "zero_crossings/select_modes kernel")
            body.append(Stmt(f"{fz}({self.args(bi)}, {_sl('g', gs)})  # b{bi}"))
            body2.append(Stmt(f"{fs}({self.args(bi)}, dirs[{gs.start}:{gs.stop}], False)"
                              f"  # b{bi}", dirs=(gs.start, gs.stop)))
        self.fn("_surf(t, x, z, sig, P, Hd, g)", body, sig="SIG_SURF")
        self.fn("_select_crossed(t, x, z, sig, P, Hd, dirs)", body2, sig="SIG_SELECT")
        self._events()
        return "\n".join(self.lines)

    def _events(self):
        run, m = self.run, self.m
        blocks = m.blocks
        srcs = [key for key, _, _ in run.sources]
        bit = {key: 1 << i for i, key in enumerate(srcs)}
        act_mask = [0] * len(blocks)        # sources activating each block
        need_mask = [0] * len(blocks)       # sources whose events evaluate each block
        crit = 0
        for key in srcs:
            fired = frozenset([key])
            plan = run._plan(fired, False)
            for c in plan.calls:
                need_mask[c[0]] |= bit[key]
            for cb in blocks:
                if key in cb.activators:
                    act_mask[cb.index] |= bit[key]
            if plan.critical:
                crit |= bit[key]
        rec_need = set()
        if m.record:
            targets = {r.block for r in m.record}
            rec_need = {b for b in continuous_upstream(blocks, targets)
                        if blocks[b].rate == CONT}
        body = []
        fwd = run.forwarded
        # a continuous block an event needs is evaluated before the bits its blocks forward
        # are set (nothing orders it after them): it runs on their origins' bits too
        anc = {}
        for key in fwd:
            seen, todo = 0, [key]
            while todo:
                a = act_mask[todo.pop()[0]]
                new = a & ~seen
                seen |= a
                todo += [s for s in fwd if bit[s] & new]
            anc[bit[key]] = seen
        for bi in range(len(blocks)):
            extra = need_mask[bi] & ~act_mask[bi]
            for b, a in anc.items():
                if extra & b:
                    need_mask[bi] |= a
        when_port = {}          # (block, output) -> the conditional forwarded sources it decides
        for key, kind in fwd.items():
            if kind.when is not None:
                j = [o.name for o in blocks[key[0]].block.outputs_].index(kind.when)
                when_port.setdefault((key[0], j), []).append(key)
        for c in run.all_calls:
            bi = c[0]
            cm = need_mask[bi]
            rn = bi in rec_need
            call = self.out_call(bi, inline=INLINE_EVENTS and self.inline_ok, call=c,
                                 fired=_fired_text(blocks[bi], bit))
            if not call or (not cm and not rn):
                continue
            body += self.stamped(bi, call, event=True, mask=cm, rec=rn)
            for j, _ in c[4]:
                for key in when_port.get((bi, j), ()):
                    kind = fwd[key]
                    body.append(Stmt("", event=True, mask=act_mask[bi], forward=bit[key],
                                     when=(blocks[bi].out[j].start, float(kind.value))))
        body = _place_always(body, [(bit[k], act_mask[k[0]]) for k, kind in fwd.items()
                                    if kind.when is None], m, srcs)
        self.fn("_event_calls(M, rec, t, x, z, sig, P, Hd)", body, sig="SIG_EVENT_CALLS")
        order = {}
        for i, c in enumerate(m.calls):
            order.setdefault(c.block, i)
        body = []
        for cb in sorted((b for b in blocks if act_mask[b.index]),
                         key=lambda b: order.get(b.index, 1 << 30)):
            if not cb.block.has_update:
                continue
            fn = self.kernels[cb.index]["update"]
            if fn is None:      # (a block without update: nothing to compute)
                continue
            flags = []
            for ev in cb.event_in:
                em = 0
                for s in ev:
                    em |= bit.get(s, 0)
                flags.append(f"(M & {em}) != 0, ")
            fl = "(" + "".join(flags) + ")" if flags else "()"
            body.append(Stmt(f"{fn}({self.args(cb.index)}, {fl})  # b{cb.index}", event=True,
                             mask=act_mask[cb.index], has=True))
        self.fn("_event_updates(M, t, x, z, sig, P, Hd)", body, ret="has",
                sig="SIG_EVENT_UPDATES")
        self.crit = crit
        self.act_mask = act_mask
        self.line_act = []
        for dl, _ in run.lines:
            srcb = blocks[dl.block].in_src_block[dl.input]
            self.line_act.append(act_mask[srcb])

    def constants(self, method: str, python: bool = False):
        """The structural numbers the loop reads (engine/cloop.py's ``C``)."""
        run = self.run
        A, B, Cc, E, Pm, ns = _tableau(method)
        rec = run.rec
        mode = {"steps": 0, "every": 1, "on": 2}[rec.mode]
        on_src = 0            # the recording clocks, as a mask of the sources (bit i: source i)
        if rec.mode == "on":
            keys = [key for key, _, _ in run.sources]
            on_src = sum(1 << keys.index(tuple(o)) for o in rec.on_all if tuple(o) in keys)
        # the sources whose event may fire a recording source forwarded at activations
        # (its block's activators, and theirs): the event must compute what is recorded
        on_maybe = on_src
        grow = True
        while grow:
            grow = False
            for i, (key, _, _) in enumerate(run.sources):
                if on_maybe & (1 << i) and key in run.forwarded:
                    more = self.act_mask[key[0]] & ~on_maybe
                    if more:
                        on_maybe |= more
                        grow = True
        code = METHODS.get(method, 3)     # (3: scipy's, the interpreted engine's alone)
        cfg = np.array([run.n_zc, code, ns, len(run.sources), len(run.lines),
                        len(run.cont_lines), int(bool(run.need_step_pass)),
                        int(bool(run.grid_only)), mode, on_src, self.crit,
                        int(self.m.solver.get("semantics") == "xcos"),
                        int(self.has_updates), len(run.programmed), on_maybe],
                       dtype=np.int64)
        lines = np.zeros((max(len(run.lines), 1), 4), dtype=np.int64)
        for li, (dl, _) in enumerate(run.lines):
            lines[li] = (int(dl.piecewise_constant), dl.src.start, dl.size, self.line_act[li])
        f = lambda a, nd: np.ascontiguousarray(np.asarray(a, dtype=float).reshape(
            a.shape if nd == a.ndim else (1, -1)))
        return (cfg, lines, f(A, 2), f(B, 1), f(Cc, 1), f(E, 1), f(Pm, 2))


@functools.lru_cache(maxsize=None)
def _numba_version() -> str:
    """numba's version, read from its installation's metadata (importing numba costs 0.2 s,
    which a run loaded from ahead-of-time code does not pay)."""
    from importlib.metadata import version
    return version("numba")


def _module_file(mod: str) -> str:
    """A module's file, found without importing it (engine/run/loop.py compiles when
    imported)."""
    f = _MODULE_FILES.get(mod)
    if f is None:
        m = sys.modules.get(mod)
        f = getattr(m, "__file__", None)
        if not f:
            spec = importlib.util.find_spec(mod)
            f = spec.origin if spec is not None else None
        if f:       # (a module's file does not move within a process: found once)
            _MODULE_FILES[mod] = f = os.path.abspath(f)
    if not f:
        raise Unsupported(f"kernel module {mod!r} has no file")
    return f


def _module_hash(mod: str) -> str:
    """Hash of a module's file, found without importing it: the key must not depend on what
    this process has imported so far."""
    from blocksim.engine.block.registry import file_digest
    f = _module_file(mod)
    st = os.stat(f)
    key = (f, st.st_mtime_ns, st.st_size)
    h = _FILE_HASHES.get(key)
    if h is None:       # (read once per file version: generate() runs for every run)
        h = _FILE_HASHES[key] = file_digest(f)
    return h


_FILE_HASHES: dict[tuple, str] = {}
_MODULE_FILES: dict[str, str] = {}


def _check_all() -> bool:
    """``BLOCKSIM_BOUNDSCHECK=1``: the built-in blocks' functions bounds-checked too (it is in
    the generated text, so in the cache key)."""
    return os.environ.get("BLOCKSIM_BOUNDSCHECK") == "1"


def _check_none() -> bool:
    """``BLOCKSIM_BOUNDSCHECK=0``: not even a plugin's functions bounds-checked (what the
    checks cost is measured so: benchmarks/startup.py)."""
    return os.environ.get("BLOCKSIM_BOUNDSCHECK") == "0"


_HEAD_COMPILED = [
    "import math", "import numpy as np", "from numba import njit",
    "from blocksim.engine.block.helpers import bc, history_at, history_span",
    "from blocksim.engine.native.jit import glue as _glue, jitted",
    "from blocksim.engine.native.views import hist as _H, view as _V, view2 as _V2",
    "from blocksim.engine.run.loop import (SIG_PASS, SIG_RHS, SIG_SURF, SIG_SELECT,",
    "                                      SIG_EVENT_CALLS, SIG_EVENT_UPDATES, none_surf,",
    "                                      none_select, none_updates)", ""]
#: the same text as plain Python (engine/run/pymode.py): the generated expression code's
#: ``math`` has numpy's semantics there, as numba's has compiled
_HEAD_PYTHON = [
    "import numpy as np",
    "from blocksim.engine.block.helpers import _NUMPY_MATH as math",
    "from blocksim.engine.block.helpers import bc, history_at, history_span",
    "from blocksim.engine.run.pymode import jitted, njit, njit as _glue, view as _V, view2 as _V2",
    "from blocksim.engine.run.pymode import hist as _H",
    "from blocksim.engine.run.pymode import (SIG_PASS, SIG_RHS, SIG_SURF, SIG_SELECT,",
    "                                        SIG_EVENT_CALLS, SIG_EVENT_UPDATES, loop as _loop)",
    "none_surf, none_select, none_updates = (_loop().none_surf, _loop().none_select,",
    "                                        _loop().none_updates)", ""]


#: the plans of this process, by model (a Model does not change): generating one takes ~2 ms,
#: 7 ns a tick of the paper's run, which a run of a model again (a benchmark, a rerun) skips
_PLANS: dict[tuple, tuple] = {}


def generate(model: Model, final_time: float | None = None, python: bool = False,
             inline: bool = True) -> Plan:
    """Generate the module text for ``model``; raise :class:`Unsupported` if it cannot be
    (``python``: for the plain-Python run, which takes every solver method; ``inline=False``:
    the first tier, no block's kernel inlined, engine/simulate.py). The same arguments give
    the same plan (kept while the model lives)."""
    import weakref
    key = (id(model), final_time, python, os.environ.get("BLOCKSIM_BOUNDSCHECK"), inline)
    hit = _PLANS.get(key)
    if hit is not None and hit[0]() is model:
        return hit[1]
    plan = _generate(model, final_time, python, inline)
    if len(_PLANS) > 64:
        for k in [k for k, (ref, _) in _PLANS.items() if ref() is None]:
            del _PLANS[k]
    _PLANS[key] = (weakref.ref(model), plan)
    return plan


def _generate(model: Model, final_time: float | None, python: bool,
              inline: bool = True) -> Plan:
    s = model.solver
    run = Schedule(model, final_time)
    method = s["method"]
    if method not in METHODS and not python:
        raise Unsupported(interpreted_only(method) or f"unknown solver method {method!r}")
    if len(run.sources) > MAX_SOURCES:
        raise Unsupported(f"more than {MAX_SOURCES} event sources")
    if not python:
        for cb in model.blocks:
            if cb.block.interpreted_only:
                raise Unsupported(f"block '{cb.name}' ({cb.block.type_name}) runs "
                                  f"interpreted only: it {cb.block.interpreted_only}")
    g = _Gen(model, run, inline)
    body = g.generate()
    head = ["# generated by blocksim (engine/native/codegen.py) for one diagram structure;",
            "# the loop that calls these functions is engine/run/loop.py"]
    if any(usercode.is_user_module(mod) for mod, _ in g.imports):
        head.append("from blocksim.engine.block.registry import plugin_module as _plugin")
    for (mod, name), local in g.imports.items():
        if mod == "<src>":
            continue
        head += import_lines(mod, name, f"_raw{local}")
        check = ", boundscheck=True" if local in g.checked or _check_all() else ""
        head.append(f"{local} = jitted(_raw{local}{check})")
    head.append("")
    for src in dict.fromkeys(g.sources):
        head.append(src)
        head.append("")
    for (mod, name), local in g.imports.items():
        if mod == "<src>":
            head.append(f"{local} = njit(cache=True)({name})")
    for (mod, name), local in g.imports.items():
        if local in g.inlined:
            raw = name if mod == "<src>" else f"_raw{local}"
            if mod != "<src>" and usercode.is_user_module(mod):  # (its helpers: jit.py)
                check = ", boundscheck=True" if local in g.checked else ""
                head.append(f"{local}i = jitted({raw}{check}, inline=True)")
                continue
            check = ", boundscheck=True" if _check_all() else ""
            head.append(f"{local}i = njit(inline='always'{check})({raw})")
    for rname, alias in g.records.items():
        head.append(f"from blocksim.engine.block.records import {rname} as {alias}")
    head.append(f"_ZI = np.zeros({max(run.n_zc, 1)}, dtype=np.int64)")
    head.append("")
    text = "\n".join(head[:2] + _HEAD_COMPILED + head[2:]) + "\n\n" + body
    def python_text():
        return "\n".join(head[:2] + _HEAD_PYTHON + head[2:]) + "\n\n" + _bound(body)
    h = hashlib.sha256()
    h.update(text.encode())
    for mod in sorted(g.modules | {"blocksim.engine.block.helpers", "blocksim.engine.native.views",
                                     "blocksim.engine.block.records",
                                     "blocksim.engine.native.jit",
                                     "blocksim.engine.run.loop"}):
        h.update(_module_hash(mod).encode())
    h.update(f"{_numba_version()} {np.__version__} {sys.version}".encode())
    return Plan(run=run, source=text, key=h.hexdigest()[:24], P=g.P, method=method,
                C=g.constants(method, python),
                python_text=python_text() if python else python_text,
                modules=tuple(sorted(g.modules)))


def import_lines(mod: str, name: str, alias: str) -> list[str]:
    """The lines of generated code that bind ``alias`` to ``mod``'s ``name`` (a class, or
    ``Class.function``). A user's module is found by its file (``_plugin``,
    engine/block/registry.py: a plugin file is a module only in the process that read the
    diagram), with the hash of the file this code was generated from: a background build
    of the structure's library (engine/native/aot.py) loads it there, and refuses a file
    edited since."""
    top, _, attr = name.partition(".")
    if usercode.is_user_module(mod):
        path = _module_file(mod)
        lines = [f"{alias} = _plugin({mod!r}, {path!r}, {_module_hash(mod)!r}).{top}"]
    else:
        lines = [f"from {mod} import {top} as {alias}"]
    if attr:
        lines.append(f"{alias} = {alias}.{attr}")
    return lines


_LOADED: dict[str, Any] = {}



def write_source(plan: Plan) -> Path:
    """The module's text in the cache (``kernels/bsk_<key>.py``), not compiled: what a
    background build compiles (engine/native/aot.py, ``build_in_background``)."""
    return write_text(cache_dir() / "kernels" / f"bsk_{plan.key}.py", plan.source)


def write_text(path: Path, text: str) -> Path:
    """``text`` in ``path`` unless it is there already (written whole, then renamed: a
    reader in another process never sees a part of it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


def load_module(plan: Plan):
    """The compiled module for ``plan``: from this process's memo, or the disk cache (numba
    loads the machine code), or written and compiled now."""
    mod = _LOADED.get(plan.key)
    if mod is not None:
        return mod
    path = write_source(plan)
    d, name = path.parent, path.stem
    from blocksim.engine.native.interrupts import guard
    with guard(), compiling(path):  # (a Ctrl-C in numba's callbacks is not lost; the lock
        mod = _load_or_compile(plan, d, name, path)   # also to load: a compile elsewhere
    # may be half cached)
    _LOADED[plan.key] = mod
    return mod


#: how long a process waits for another that compiles the same structure before it
#: compiles the structure itself (a compile takes 1-40 s; this is for one that hangs)
COMPILE_WAIT = 900.0


@contextlib.contextmanager
def compiling(path: Path):
    """Held while this process loads or compiles the module ``path`` (an exclusive
    ``flock`` on ``path`` + ``.lock``, 0.1 ms when free): another process that meets the
    same new structure at the same time (a study's workers, two test workers, two
    terminals) waits for this compile and then loads its machine code from numba's cache
    instead of compiling it too, or the half of it not cached yet. The lock goes with the
    process that holds it, however it ends; after :data:`COMPILE_WAIT` the waiting process
    goes on anyway. No lock where ``fcntl`` is missing (Windows)."""
    try:
        import fcntl
        fh = open(path.with_suffix(".lock"), "a")
    except (ImportError, OSError):
        yield
        return
    try:
        import errno
        import time
        deadline = time.monotonic() + COMPILE_WAIT
        while True:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except OSError as exc:      # (held elsewhere: wait; no locks here: go on)
                if exc.errno not in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EACCES) or \
                        time.monotonic() > deadline:
                    break
                time.sleep(0.05)
        yield
    finally:
        fh.close()              # (the lock with it)


def _load_or_compile(plan: Plan, d: Path, name: str, path: Path):
    """The module from numba's cache, or compiled now (split with a forked copy when the
    structure is new); an unreadable cache is emptied and compiled again."""
    try:
        return _exec_split(name, path, plan) if _split_ok(plan) else _exec(name, path)
    except Exception as first:     # an unreadable cache (a crash while it was written, a
        # disk error): numba's files of this module and its blocks go, and it compiles anew
        if isinstance(first, usercode.compile_errors()):
            raise                  # (code numba cannot compile: compiling again changes nothing)
        sys.modules.pop(name, None)
        _forget(d, name, plan.modules)
        try:
            return _exec(name, path)
        except Exception as exc:
            raise RuntimeError(f"the compiled code of this diagram cannot be built "
                               f"({type(exc).__name__}: {exc}; first {type(first).__name__}); "
                               "`blocksim cache --clear` empties the cache") from exc


#: a new structure's glue is compiled by two processes (this one and a forked copy) when
#: the machine has two cores or more: the forked one compiles these functions (the event's
#: calls are the largest: 2.9 of the paper's 5.3 s), this one the passes and the derivatives,
#: then loads the other's from numba's cache (the same file, the same machine code)
SPLIT_CHILD = ("_event_calls", "_event_updates", "_surf", "_select_crossed")
SPLIT = True


def can_fork() -> bool:
    """Whether a compile may be shared with a forked copy of this process (two cores or
    more, no other thread, not turned off by ``BLOCKSIM_SPLIT_COMPILE=0``)."""
    import threading
    return (SPLIT and hasattr(os, "fork") and (os.cpu_count() or 1) > 1
            and threading.active_count() == 1
            and os.environ.get("BLOCKSIM_SPLIT_COMPILE", "1") != "0")


def _split_ok(plan: Plan) -> bool:
    return can_fork() and not is_cached(plan)


@contextlib.contextmanager
def beside(work):
    """``work()`` in a forked copy of this process (its output discarded, out at once when
    done) while the body runs here; the copy is waited for at the end of the body, and
    killed if the body fails. Yields whether the copy started (it does not on a failed
    fork): its errors are this process's to find, by doing the work again."""
    try:
        pid = os.fork()
    except OSError:
        yield False
        return
    if pid == 0:                           # the copy: its work, then out at once
        code = 1
        try:
            import signal
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            work()
            code = 0
        finally:
            os._exit(code)
    try:
        yield True
        os.waitpid(pid, 0)
        pid = 0
    finally:
        if pid:                                # (an error or Ctrl-C here: no copy left)
            try:
                os.kill(pid, 9)
                os.waitpid(pid, 0)
            except OSError:
                pass


def _exec_split(name: str, path: Path, plan: Plan):
    """Execute the glue module with its compile shared by a forked child (:data:`SPLIT_CHILD`
    there, the rest here); the child's functions are then compiled here from numba's cache, or
    compiled here anyway if the child failed (its errors are this process's to report)."""
    from blocksim.engine.native import jit
    child = set(SPLIT_CHILD)

    def work():
        jit.SPLIT = jit.Split(compile_only=child)
        _exec(name, path)
    with beside(work) as forked:
        if not forked:
            return _exec(name, path)
        jit.SPLIT = jit.Split(skip=child)
        try:
            mod = _exec(name, path)
        finally:
            deferred, jit.SPLIT = jit.SPLIT.deferred, None
    for dispatcher, sig in deferred:       # (from the cache the child wrote)
        dispatcher.compile(sig)
    return mod


def _exec(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _forget(d: Path, name: str, modules) -> None:
    """Delete numba's cached machine code of the module ``name`` (in ``d``) and of the block
    modules it imports, so that the next load compiles them again: where numba keeps it,
    beside each file or under ``NUMBA_CACHE_DIR`` (:func:`_numba_cache_of`)."""
    folders = [(_numba_cache_of(d / f"{name}.py"), name)]
    for m in modules:
        origin = getattr(importlib.util.find_spec(m), "origin", None) if m else None
        if origin:
            folders.append((_numba_cache_of(Path(origin)), Path(origin).stem))
    for folder, stem in folders:
        for f in folder.glob(f"{stem}.*.nb[ic]") if folder.is_dir() else ():
            try:
                f.unlink()
            except OSError:
                pass


def _scan(text: str, i: int) -> int:
    """The index just past the parenthesis that closes the one opened at ``text[i]``."""
    depth = 0
    for k in range(i, len(text)):
        if text[k] == "(":
            depth += 1
        elif text[k] == ")":
            depth -= 1
            if depth == 0:
                return k + 1
    raise ValueError("unbalanced glue text")


def _bound(body: str) -> str:
    """The glue's body for the plain-Python run, with every argument that depends only on the
    run's lasting arrays (the signal vector, the parameters, the discrete states: a block's
    ``u``, ``y`` and ``p`` records and its ``z`` view) made once per run instead of at every
    call: numba needs them built in the call (they cost nothing compiled), Python pays for
    each (the paper's diagram: 1.08 million views in 2,000 ticks). The same calls, in the
    same order, on the same values; ``_bind`` makes the table for a run's arrays, each
    function looks it up by the identity of its signal vector (so runs in threads do not
    share one)."""
    import re
    lasting = re.compile(r"^(?:_R\d+\((?:(?:_V\((?:sig|P|z), \d+, \d+\)|P\[\d+\]|_V2\(P, \d+, \d+, "
                         r"\d+\)|True|False|-?\d+)(?:, )?)*\)|_V\(z, \d+, \d+\))$")
    table: dict[str, int] = {}
    out, i = [], 0
    start = re.compile(r"_R\d+\(|_V\(z, ")
    while True:
        m = start.search(body, i)
        if m is None:
            out.append(body[i:])
            break
        end = _scan(body, m.end() - 1) if body[m.end() - 1] == "(" else _scan(body, m.start() + 2)
        expr = body[m.start():end]
        if lasting.match(expr):
            k = table.setdefault(expr, len(table))
            out.append(body[i:m.start()] + f"_b[{k}]")
        else:
            out.append(body[i:end])
        i = end
    text = "".join(out)
    text = re.sub(r"_V\((\w+), (\d+), \2\)", "_E", text)     # an empty state: one array
    lines = []
    for line in text.split("\n"):
        lines.append(line)
        if line.startswith("def ") and "sig" in line:
            lines.append("    _b = _TABLES[id(sig)]")
    items = "".join(f"        {e},\n" for e in table)
    return ("_E = np.zeros(0)\n_TABLES = {}\n\n\ndef _bind(z, sig, P):\n"
            "    \"\"\"The arguments that depend only on this run's lasting arrays.\"\"\"\n"
            f"    _TABLES[id(sig)] = [\n{items}    ]\n\n\n"
            "def _unbind(sig):\n    _TABLES.pop(id(sig), None)\n\n\n" + "\n".join(lines))


def python_path(plan: Plan) -> str:
    """Where the plain-Python text of ``plan``'s glue is written (tracebacks show its lines)."""
    return str(cache_dir() / "kernels" / f"bsk_{plan.key}_py.py")


def load_python(plan: Plan):
    """The glue of ``plan`` as a plain-Python module (engine/run/pymode.py)."""
    from blocksim.engine.run.pymode import python_module
    path = write_text(Path(python_path(plan)), plan.python_source)
    return python_module(str(path), f"bsk_{plan.key}_py", plan.python_source)


def _numba_cache_of(py_file: Path) -> Path:
    """Where numba keeps the machine code of the functions in ``py_file``: its folder's
    ``__pycache__``, or under ``$NUMBA_CACHE_DIR`` when that is set (numba's own naming:
    numba/core/caching.py, ``_CacheLocator.get_suitable_cache_subpath``, written out here so
    that a run loaded ahead of time need not import numba to ask; tests/test_first_tier.py
    compares the two)."""
    if "numba" in sys.modules:
        try:
            from numba.core import config
            from numba.core.caching import _CacheLocator
            if config.CACHE_DIR:
                return (Path(os.path.abspath(config.CACHE_DIR))
                        / _CacheLocator.get_suitable_cache_subpath(str(py_file)))
            return py_file.parent / "__pycache__"
        except (ImportError, AttributeError):
            pass
    root = os.environ.get("NUMBA_CACHE_DIR", "")
    return _numba_folder(py_file, root) if root else py_file.parent / "__pycache__"


def _numba_folder(py_file: Path, root: str) -> Path:
    """numba's folder for ``py_file``'s functions under the cache root ``root``."""
    folder = os.path.dirname(os.path.abspath(py_file))
    return (Path(os.path.abspath(root))
            / "_".join([os.path.split(folder)[-1], hashlib.sha1(folder.encode()).hexdigest()]))


def is_cached(plan: Plan) -> bool:
    """Whether the module's machine code is on disk already (a warm start)."""
    if plan.key in _LOADED:
        return True
    from blocksim.engine.native import aot
    if aot.enabled() and aot.library_path(plan.key).exists():
        return True
    d = _numba_cache_of(cache_dir() / "kernels" / f"bsk_{plan.key}.py")
    return d.is_dir() and any(p.name.startswith(f"bsk_{plan.key}") and p.suffix == ".nbi"
                              for p in d.iterdir())

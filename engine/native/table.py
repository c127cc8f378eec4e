"""The table tier: a new structure's first run with no numba compile of its own glue
(docs/architecture.md, "The table glue"; the functions the loop calls are
engine/native/table_glue.py's, compiled once per installation, and linked with the loop
into an ahead-of-time library by `blocksim cache --warm`, engine/native/aot_build.py).

:func:`generate` writes the text glue's statements (codegen.Stmt, the same list the text
glue is written from) as entries of a call table. Each entry calls an *adapter*: the call's
text with every number that locates it (the bounds of its views of the state, signal and
parameter vectors, a parameter's index, its history lines, its clocks' masks) read from the
table instead. An adapter is compiled once per *kind* (its text: the block's function, its
records, its literal fields) into ``kernels/bska_<kind>.py`` in the cache, and a structure
made of kinds compiled before compiles nothing; the shipped diagrams' kinds are also in an
ahead-of-time adapter library (:func:`aot_addresses`), and a structure made of those loads
no numba at all.
"""
from __future__ import annotations

import hashlib
import re
import sys
from dataclasses import dataclass, field

import numpy as np

from blocksim.engine.native import codegen, usercode
from blocksim.engine.native.codegen import Plan, Stmt, Unsupported, _Gen

#: a mode choice's zeros (the text glue's ``_ZI``) in an adapter: structures with more
#: surfaces run on the text glue's first tier
ZMAX = 256
#: the table's lists (engine/native/table_glue.py's functions, in this order), the words
#: of an entry, and the words in front of the entries (table_glue's docstring)
LISTS = ("init", "cont", "cont_fresh", "rhs", "surf", "select", "event_calls",
         "event_updates")
WORDS = 8
HEAD = 1 + 2 * len(LISTS)

#: the numbers of a call's text that locate it, and how an adapter reads them instead:
#: a view (``_V(name, lo, hi)``, ``_V2(P, lo, rows, cols)``), a parameter (``P[i]``), a
#: slice of the zeros or of the crossings (``_ZI[lo:hi]``, ``dirs[lo:hi]``), a clock mask
#: (``(M & m)``), the history lines (``H, (l0, l1, )``)
_LOCATED = re.compile(r"_V(2?)\((\w+)((?:, -?\d+)+)\)|\bP\[(\d+)\]|\b(_ZI|dirs)\[(\d+):(\d+)\]"
                      r"|\(M & (\d+)\)|\bH, \(((?:\d+, )*)\)")
#: the text glue's names of the vectors, as an adapter's parameters
_ARG = {"x": "x", "y": "x", "z": "z", "sig": "sig", "P": "P", "dx": "f", "g": "f"}


def template(call: str) -> tuple[str, list[tuple[int, bool]]]:
    """``call`` (a line of the text glue, without its ``# b<i>``) with its numbers read from
    ``o``, and those numbers, each with whether it is an offset in ``P`` (moved by the
    table in front of the parameters)."""
    nums: list[tuple[int, bool]] = []

    def take(v: str, in_p: bool = False) -> str:
        nums.append((int(v), in_p))
        return f"o[{len(nums) - 1}]"

    def sub(m: re.Match) -> str:
        if m.group(2) is not None:
            name = _ARG.get(m.group(2))
            if name is None:
                raise Unsupported(f"the table tier does not know the vector {m.group(2)!r}")
            vs = [v.strip() for v in m.group(3).split(",")[1:]]
            in_p = m.group(2) == "P"
            if m.group(1):      # _V2(P, lo, rows, cols): only lo is an offset
                args = [take(vs[0], in_p)] + [take(v) for v in vs[1:]]
            else:
                args = [take(v, in_p) for v in vs]
            return f"_V{m.group(1)}({name}, {', '.join(args)})"
        if m.group(4) is not None:
            return f"P[{take(m.group(4), True)}]"
        if m.group(5) is not None:
            return f"{m.group(5)}[{take(m.group(6))}:{take(m.group(7))}]"
        if m.group(8) is not None:
            return f"(M & {take(m.group(8))})"
        lines = [v for v in m.group(9).split(", ") if v]
        return "H, (" + "".join(f"{take(v)}, " for v in lines) + ")"

    text = _LOCATED.sub(sub, call.split("  # b")[0])
    return text, nums


@dataclass
class Kind:
    """An adapter: its key and its module's text. The adapter is compiled without numba's
    reference counting (for a call that is not inlined, numba's increments and decrements
    of every array passed; the block's function is inlined into it); when the block's
    function allocates, which that refuses, with it (the module ``bska_<key>r``)."""

    key: str
    source: str

    def variant(self, counted: bool) -> tuple[str, str]:
        """The name and text of its module, with or without reference counting."""
        if not counted:
            return f"bska_{self.key}", self.source
        return f"bska_{self.key}r", self.source.replace(", _nrt=False", "", 1)


@dataclass
class TablePlan:
    """What :func:`load` needs to make a structure's call table: the text glue's plan for
    everything else (schedule, constants, key), the entries and the adapters' kinds."""

    plan: Plan
    lists: list[list[tuple[str, list[tuple[int, bool]], Stmt]]]
    kinds: dict[str, Kind] = field(default_factory=dict)


class _TableGen(_Gen):
    """The text glue's generator, keeping each function's statements (the text it writes
    is not used)."""

    def __init__(self, model, run):
        super().__init__(model, run, inline=False)
        self.stmts: dict[str, list[Stmt]] = {}

    def fn(self, header, stmts, ret=None, sig="SIG_PASS"):
        self.stmts[header.split("(", 1)[0]] = list(stmts)
        super().fn(header, stmts, ret, sig)


_NO_RC = "@njit(ADAPT, cache=True, _nrt=False)"
_HEAD = ["import math", "import numpy as np", "from numba import njit",
         "from blocksim.engine.block.helpers import bc, history_at, history_span",
         "from blocksim.engine.native.views import hist as _H, view as _V, view2 as _V2",
         "from blocksim.engine.native.jit import jitted  # noqa: F401  (the helpers' overloads)",
         "from blocksim.engine.native.table_abi import ADAPT", ""]


def _kind(g: _TableGen, text: str, versions: str) -> Kind:
    """The adapter module of one call's template: the block functions and records it
    names, renamed in order of appearance (so that the same call of another structure is
    the same text)."""
    names: dict[str, str] = {}

    def rename(m: re.Match) -> str:
        local = m.group(0)
        if local not in names:
            names[local] = f"_a{len(names)}" if local.startswith("_k") else f"_r{len(names)}"
        return names[local]
    body = re.sub(r"\b_[kR]\d+\b", rename, text)
    by_local = {local: key for key, local in g.imports.items()}
    by_alias = {alias: rname for rname, alias in g.records.items()}
    head = list(_HEAD)
    modules = set()
    checked = False
    for local, new in names.items():
        if local.startswith("_R"):
            head.append(f"from blocksim.engine.block.records import {by_alias[local]} as {new}")
            continue
        mod, name = by_local[local]
        check = ", boundscheck=True" if local in g.checked or codegen._check_all() else ""
        checked = checked or bool(check)
        if mod == "<src>":
            head += [src for src in dict.fromkeys(g.sources)
                     if re.search(rf"^def {re.escape(name)}\(", src, re.M)]
            head.append(f"{new} = njit(inline='always'{check})({name})")
        else:
            user = usercode.is_user_module(mod)
            modules.update(usercode.modules_of(g.functions[local]) if user else (mod,))
            plugin = "from blocksim.engine.block.registry import plugin_module as _plugin"
            if user and plugin not in head:
                head.append(plugin)
            head += codegen.import_lines(mod, name, f"_raw{new}")
            head.append(f"{new} = jitted(_raw{new}{check}, inline=True)" if user
                        else f"{new} = njit(inline='always'{check})(_raw{new})")
    head.append(f"_ZI = np.zeros({ZMAX}, dtype=np.int64)")
    # (numba applies the bounds checks of the function a call is inlined into)
    lines = [_NO_RC.replace(")", ", boundscheck=True)") if checked else _NO_RC,
             "def adapter(t, x, z, sig, P, Hd, o, M, f, dirs):",
             *codegen._histories([body]), f"    {body}"]
    source = ("# generated by blocksim (engine/native/table.py): one call kind of the "
              "table glue\n" + "\n".join(head) + "\n\n\n" + "\n".join(lines) + "\n")
    h = hashlib.sha256(source.encode())
    for mod in sorted(modules | {"blocksim.engine.block.helpers",
                                 "blocksim.engine.native.views",
                                 "blocksim.engine.block.records",
                                 "blocksim.engine.native.table_abi"}):
        h.update(codegen._module_hash(mod).encode())
    h.update(versions.encode())
    return Kind(key=h.hexdigest()[:24], source=source)


def generate(model, final_time: float | None = None) -> TablePlan:
    """The call table of ``model``'s structure (raises :class:`Unsupported` for what the
    table tier does not take: then the text glue's first tier runs)."""
    plan = codegen.generate(model, final_time, inline=False)
    run = plan.run
    if run.n_zc > ZMAX:
        raise Unsupported(f"more than {ZMAX} zero-crossing surfaces")
    if run.forwarded:
        raise Unsupported("event outputs fired at activations (the text glue sets their bits)")
    if any(cb.block.outputs_take_fired for cb in model.blocks):
        raise Unsupported("outputs that take the fired event inputs")
    g = _TableGen(model, run)
    g.generate()
    st = g.stmts
    cont = st["_pass_cont"]
    order = [st.get("_pass_init", cont), cont, st.get("_pass_cont_fresh", cont), st["_rhs"],
             st["_surf"], st["_select_crossed"], st["_event_calls"], st["_event_updates"]]
    versions = f"{codegen._numba_version()} {np.__version__} {sys.version}"
    kinds: dict[str, Kind] = {}
    by_text: dict[str, str] = {}
    lists = []
    for stmts in order:
        entries = []
        for s in stmts:
            text, nums = template(s.call)
            key = by_text.get(text)
            if key is None:
                k = _kind(g, text, versions)
                key = by_text[text] = k.key
                kinds.setdefault(key, k)
            entries.append((key, nums, s))
        lists.append(entries)
    return TablePlan(plan=plan, lists=lists, kinds=kinds)


_ADAPTERS: dict[str, int] = {}     # kind -> the address of its adapter (this process)
#: the kinds this process compiled (not found in numba's cache), in order
COMPILED: list[str] = []


def _adapter_address(kind: Kind) -> int:
    addr = _ADAPTERS.get(kind.key)
    if addr is not None:
        return addr
    from blocksim.engine.native.views import jit_address
    if not _compiled(kind) and not _compiled(kind, True):
        COMPILED.append(kind.key)
    mod = module_of(kind)
    addr = _ADAPTERS[kind.key] = jit_address(mod.adapter)
    _MODULES.append(mod)        # (kept: the address is its machine code's)
    return addr


def module_of(kind: Kind):
    """The adapter's module, executed (so compiled, or loaded from numba's cache): without
    reference counting, or with it when the block's function allocates."""
    from numba.core.errors import NumbaError
    counted = _compiled(kind, True)     # (known to need reference counting)
    try:
        return _exec(kind, counted)
    except NumbaError:
        if counted:
            raise
        return _exec(kind, True)


def _exec(kind: Kind, counted: bool):
    name, text = kind.variant(counted)
    path = codegen.write_text(codegen.cache_dir() / "kernels" / f"{name}.py", text)
    try:
        return codegen._exec(name, path)
    except Exception:
        sys.modules.pop(name, None)
        raise


_MODULES: list = []


def load(tp: TablePlan, addrs: dict[str, int] | None = None) -> Plan:
    """The plan of a run on the table glue: the text glue's plan with its parameters behind
    the call table, whose adapters are at ``addrs`` (found in the ahead-of-time libraries:
    :func:`aot_addresses`), or compiled now or loaded from numba's cache."""
    T = table_of(tp, _jit_addresses(tp) if addrs is None else addrs)
    P = np.concatenate([T.view(np.float64), tp.plan.P])
    return Plan(run=tp.plan.run, source=tp.plan.source, key=tp.plan.key, P=P,
                method=tp.plan.method, C=tp.plan.C, python_text=tp.plan.python_text,
                modules=tp.plan.modules)


def _jit_addresses(tp: TablePlan) -> dict[str, int]:
    return _addresses_of(list(tp.kinds.values()))


def _addresses_of(kinds: list[Kind]) -> dict[str, int]:
    """The adapters of ``kinds`` through numba: compiled (half of the new ones by a forked
    copy of this process) or loaded from its cache."""
    missing = [k for k in kinds if k.key not in _ADAPTERS and not _compiled(k)
               and not _compiled(k, True)]
    if len(missing) > 1 and codegen.can_fork():     # (half of them compiled by a copy)
        with codegen.beside(lambda: [_adapter_address(k) for k in missing[1::2]]) as forked:
            for k in missing[0::2] if forked else missing:
                _adapter_address(k)
    return {k.key: _adapter_address(k) for k in kinds}


def table_of(tp: TablePlan, addrs: dict[str, int]) -> np.ndarray:
    """The call table (int64 words), its adapters at ``addrs``."""
    n_off = sum(len(nums) for entries in tp.lists for _, nums, _ in entries)
    n_ent = sum(len(entries) for entries in tp.lists)
    shift = HEAD + WORDS * n_ent + n_off
    T = np.zeros(shift, dtype=np.int64)
    T[0] = shift
    e, o = HEAD, HEAD + WORDS * n_ent
    for k, entries in enumerate(tp.lists):
        T[1 + k] = e
        for key, nums, s in entries:
            T[e:e + WORDS] = (addrs[key], o, 2 if s.dirs is not None else int(s.event),
                              s.mask, int(s.rec), -1 if s.stamp is None else s.stamp,
                              *(s.dirs or (0, 0)))
            for v, in_p in nums:
                T[o] = v + shift if in_p else v
                o += 1
            e += WORDS
        T[1 + len(tp.lists) + k] = e
    return T


def aot_addresses(tp: TablePlan) -> dict[str, int] | None:
    """The adapters of ``tp``'s kinds in the ahead-of-time adapter libraries
    (engine/native/aot.py, ``adapter_libraries``: `blocksim cache --warm` builds the
    shipped diagrams' kinds); a kind none of them holds (a user's block, a new kind of call)
    compiled through numba (or loaded from its cache), when the table glue's library is
    there to call it: the loop and every other call still run ahead of time, and the run
    costs the compile of that block's calls only. None without adapter libraries or the
    table glue's library (the run then loads the table glue and every adapter through
    numba)."""
    from blocksim.engine.native import aot
    libs = aot.adapter_libraries()
    if not libs:
        return None
    out, missing = {}, []
    for key, kind in tp.kinds.items():
        for lib in libs:
            addr = lib.get(key)
            if addr is not None:
                out[key] = addr
                break
        else:
            missing.append(kind)
    if missing:
        if aot.load(aot.TABLE) is None:
            return None
        out.update(_addresses_of(missing))
    return out


def _compiled(kind: Kind, counted: bool = False) -> bool:
    """Whether numba's cache holds the adapter's machine code."""
    name = kind.variant(counted)[0]
    d = codegen._numba_cache_of(codegen.cache_dir() / "kernels" / f"{name}.py")
    return d.is_dir() and any(d.glob(f"{name}.*.nbi"))

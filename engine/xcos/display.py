"""Xcos's display-only blocks in an import: scopes and displays become recorded signals and a
declared figure with the scope's axes; text annotations become the diagram's description.

None of them computes anything the diagram uses, so none stops an import. Each sink's inputs
are recorded (named after the block: one input ``scope``, several ``scope_1``, ``scope_2``;
the XY scopes ``scope_x``, ``scope_y``); each scope that draws curves gets a figure under
its name in ``figures:`` (docs/diagram-format.md), with the axis limits of its dialog where
they are numbers.
"""
from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

import blocksim.engine.xcos.scilab as scilab
from blocksim.engine.xcos.xcosfile import XBlock


@dataclass(frozen=True)
class Sink:
    inputs: str            # "each" (one signal per input), "xy", "xyz", "none"
    figure: str            # "time" (y against t), "xy", "" (no figure)
    limits: tuple = ()     # dialog indices: (ymin, ymax) for "time"; (xmin, xmax, ymin, ymax)
    note: str = ""         # said in the import's notes


#: every Xcos sink, display and annotation the import keeps without a blocksim block
SINKS: dict[str, Sink] = {
    "TOWS_c": Sink("each", ""),
    "CSCOPE": Sink("each", "time", (4, 5)),
    "SCALE_CSCOPE": Sink("each", "time", (4, 5)),
    "CMSCOPE": Sink("each", "time", (5, 6)),
    "SCALE_CMSCOPE": Sink("each", "time", (5, 6)),
    "CSCOPXY": Sink("xy", "xy", (6, 7, 8, 9)),
    "CANIMXY": Sink("xy", "xy", (6, 7, 8, 9)),
    "CSCOPXY3D": Sink("xyz", "xy", (), "drawn as its x-y projection"),
    "CANIMXY3D": Sink("xyz", "xy", (), "drawn as its x-y projection"),
    "BARXY": Sink("xy", "xy"),
    "AFFICH_m": Sink("each", ""),
    "AFFICH_f": Sink("each", ""),
    "CMATVIEW": Sink("each", "", (), "a matrix view: the matrix is recorded, not drawn"),
    "CMAT3D": Sink("each", "", (), "a 3-D matrix view: the matrix is recorded, not drawn"),
    "WRITEC_f": Sink("each", "", (), "written to blocksim's results, not to its file"),
    "WRITEAU_f": Sink("each", "", (), "written to blocksim's results, not to the sound card"),
    "WFILE_f": Sink("each", "", (), "written to blocksim's results, not to its file"),
    "CEVENTSCOPE": Sink("none", "", (), "an event scope: its clock's ticks are the results' "
                                        "times where it records, nothing else is kept"),
    "CFSCOPE": Sink("none", "", (), "a floating scope (it reads links by number): not kept"),
    "TRASH_f": Sink("none", "", (), "a trash block: its input is not kept"),
}
ANNOTATIONS = ("TEXT_f",)

_TAG = re.compile(r"<[^>]*>")
_SPACE = re.compile(r"\s+")
_WORDY = re.compile(r"[A-Za-z][A-Za-z0-9 _\-]*")
_BAD = re.compile(r"[^A-Za-z0-9_]")


def plain_text(label: str) -> str:
    """A label without its HTML: tags dropped (``<br>`` as a space), entities decoded,
    white space collapsed."""
    t = _TAG.sub(" ", label or "")
    t = html.unescape(t)
    return _SPACE.sub(" ", t).strip()


def name_of(label: str, block: XBlock | None = None) -> str:
    """A readable blocksim name from an Xcos label, or "" when the label is no name: Xcos 5.x
    files keep a block's displayed text there (a gain's ``[1 , 0 ; 0 , -0.98 ]``, a display's
    value, `` + to - ``), so only a label made of words is taken."""
    t = plain_text(label)
    if block is not None and block.exprs and t in [e.strip() for e in block.exprs]:
        return ""
    if not _WORDY.fullmatch(t):
        return ""
    n = _BAD.sub("_", t.replace("-", "_").replace(" ", "_"))
    n = re.sub("_+", "_", n)[:40].strip("_")
    return n


def signal_names(base: str, sink: Sink, n_in: int) -> list[str]:
    if sink.inputs == "none" or n_in == 0:
        return []
    if sink.inputs in ("xy", "xyz"):
        return [f"{base}_{'xyz'[k]}" if k < 3 else f"{base}_{k + 1}" for k in range(n_in)]
    return [base] if n_in == 1 else [f"{base}_{k + 1}" for k in range(n_in)]


def _number(b: XBlock, i: int):
    ex = b.exprs or []
    if i >= len(ex):
        return None
    try:
        v = scilab.to_value(ex[i])
    except scilab.ScilabSyntaxError:
        return None
    if isinstance(v, list):
        return [x for x in v if isinstance(x, (int, float))] or None
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _lim(lo, hi):
    if isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and lo < hi:
        return [lo, hi]
    return None


@dataclass
class Display:
    """What the import keeps of a diagram's display blocks."""
    figures: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def figure_of(b: XBlock, sink: Sink, names: list[str], title: str) -> dict | None:
    """The declared figure of a scope (a mapping for ``figures:``), or None."""
    if not names or not sink.figure:
        return None
    if sink.figure == "time":
        lo, hi = (_number(b, sink.limits[0]), _number(b, sink.limits[1])) if sink.limits \
            else (None, None)
        panels = []
        for k, n in enumerate(names):
            p = {"ylabel": n, "lines": {n: n}}
            a = lo[k] if isinstance(lo, list) and k < len(lo) else lo
            z = hi[k] if isinstance(hi, list) and k < len(hi) else hi
            lim = _lim(a, z)
            if lim:
                p["ylim"] = lim
            panels.append(p)
        return {"title": title, "panels": panels}
    if len(names) < 2:
        return None
    p = {"xlabel": names[0], "ylabel": names[1], "lines": {title: {"x": names[0],
                                                                    "y": names[1]}}}
    if len(sink.limits) == 4:
        xl = _lim(_number(b, sink.limits[0]), _number(b, sink.limits[1]))
        yl = _lim(_number(b, sink.limits[2]), _number(b, sink.limits[3]))
        if xl:
            p["xlim"] = xl
        if yl:
            p["ylim"] = yl
    return {"title": title, "panels": [p]}


def annotation_text(b: XBlock) -> str:
    """The text of a TEXT_f annotation (its label, or its first dialog value)."""
    t = plain_text(b.label)
    if not t and b.exprs:
        t = plain_text(b.exprs[0])
    return t

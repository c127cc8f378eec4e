"""One diagram kept open: loaded, compiled once, re-run with the page's values by rebinding.

:class:`Live` holds what the page shows of a diagram file and does the work the page asks
for, with no server in it (engine/serve/app.py calls it from one worker thread, so that two
runs never overlap):

- :meth:`Live.load` reads the file (YAML, or Xcos imported on the fly), applies the command
  line's ``--set`` values, compiles it, and builds the scene (engine/serve/scene.py) and the
  context's fields; a file that does not load or compile gives its problems (file, line,
  block, port) and the last good diagram stays in place until the file is fixed.
- :meth:`Live.run` runs the compiled model with the page's values: numbers on a diagram
  :class:`~engine.compile.rebind.Rebinder` takes are *rebound* (the context entries they
  reach and the blocks whose parameters name them are rebuilt, nothing is compiled); a value
  that changes the structure (a clock's period, a bool, the final time, an expression) is
  compiled by the compile step, whose machine code is cached like any run's. Both give the
  numbers ``blocksim run --set`` gives (the same model, engine and first-tier choice).
- :meth:`Live.figure` evaluates a declared figure's lines on the last run.

Messages are dicts (JSON) and binary frames made by :func:`frame`: a JSON header and the
arrays as little-endian float64, exactly the run's values.
"""
from __future__ import annotations

import json
import math
import os
import struct
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from blocksim.engine.serve.scene import block_values, build_scene, jsonable

#: samples per line of a declared figure sent to the page (a figure is sent whole, x-y
#: lines included); a longer recording is sent every k-th sample (the header's ``stride``)
MAX_SAMPLES = 250_000


def frame(header: dict, arrays: list[np.ndarray]) -> bytes:
    """A binary message: 4 bytes of header length, the header (JSON, UTF-8), padding to 8
    bytes, then each array as float64 (the header's ``arrays`` says their lengths)."""
    header = dict(header, arrays=[int(a.size) for a in arrays])
    text = json.dumps(header, allow_nan=False).encode()
    pad = (-(4 + len(text))) % 8
    start = 4 + len(text) + pad
    buf = bytearray(start + 8 * sum(int(a.size) for a in arrays))
    buf[:start] = struct.pack("<I", len(text)) + text + b" " * pad
    at = start
    for a in arrays:          # (written once into the message: no intermediate copies)
        np.frombuffer(buf, dtype="<f8", count=a.size, offset=at)[:] = a
        at += 8 * a.size
    return bytes(buf)


def problem_dict(p) -> dict:
    """An engine Problem as the page lists it (its file as the command line shows files:
    relative to the current folder when below it)."""
    import dataclasses

    from blocksim.engine.compile.subsystems import show_path
    w = p.where
    if w.file:
        w = dataclasses.replace(w, file=show_path(w.file))
    return {"file": w.file, "line": w.line, "block": w.block, "port": w.port,
            "message": p.message, "text": w.prefix() + p.message}


@dataclass
class Loaded:
    """A diagram that loaded and compiled: what runs and what the page draws."""

    diagram: Any                 # with the command line's --set values
    model: Any                   # compiled from it
    scene: dict
    fields: list
    files: set
    raw: dict                    # context entry -> text as written (to see what a save changed)
    rebinders: dict = field(default_factory=dict)
    unbindable: str | None = None


class Live:
    """A diagram file open in the page (see the module)."""

    def __init__(self, path: str, sets: dict | None = None, engine: str = "auto",
                 solver: dict | None = None):
        self.path = os.path.abspath(path)
        self.shown = path
        self.sets = dict(sets or {})
        self.solver = dict(solver or {})        # solver settings given (--final-time, ...)
        self.engine = engine
        self.loaded: Loaded | None = None
        self.problems: list[dict] | None = None      # the file's, while it does not load
        self.values: dict[str, Any] = {}              # the page's values (parsed)
        self.texts: dict[str, str] = {}               # and as typed
        self.last = None                               # (result, model) of the last run
        self.seq = 0
        self._figures: dict = {}
        self._files = {self.path}

    # -- loading ------------------------------------------------------------------------
    def files(self) -> set[str]:
        """The files whose change reloads the diagram: the file itself, its subsystem files
        and its plugin files (those of the last load that got that far)."""
        return set(self._files)

    def load(self) -> dict:
        """Read and compile the file; the ``scene`` message, or an ``error`` one (the last
        good diagram is kept)."""
        from blocksim.engine.compile.model import compile_diagram
        from blocksim.engine.errors import BlocksimError, DiagramError, Problem, Where
        from blocksim.engine.xcos import load_any
        try:
            diagram = load_any(self.path)
            if self.sets or self.solver:
                diagram = diagram.with_overrides(self.sets, self.solver)
            self._files |= self._dependencies(diagram, None)
            model = compile_diagram(diagram)
            flat = self._flat(diagram, model)
            self._files = {self.path} | self._dependencies(diagram, flat)
        except DiagramError as exc:
            return self._failed([problem_dict(p) for p in exc.problems], "load")
        except (BlocksimError, OSError) as exc:
            return self._failed([problem_dict(Problem(Where(self.shown), str(exc)))], "load")
        from blocksim.engine.compile.palette import palette_registry
        try:
            reg = palette_registry(self.path)
        except Exception:          # (the palette text is documentation: never a failure)
            reg = None
        old = self.loaded
        raw = {k: _raw_text(v) for k, v in diagram.context.items()}
        if old is not None:        # a value the save changed: the file's new value wins
            for k in list(self.values):
                if k not in raw or raw[k] != old.raw.get(k):
                    self.values.pop(k, None)
                    self.texts.pop(k, None)
        scene = build_scene(model, flat, reg)
        fields = context_fields(diagram, model, flat)
        self.loaded = Loaded(diagram, model, scene, fields, set(self._files), raw)
        self.problems = None
        self._figures = {f.name: f for f in model.figures}
        return self.scene_message()

    def scene_message(self) -> dict:
        L = self.loaded
        from blocksim.engine.output.figures import _title
        figs = [{"name": f.name, "title": _title(f, {**L.model.context, **f.context}),
                 "context": jsonable(dict(f.context)), "panels": len(f.panels)}
                for f in L.model.figures]
        return {"type": "scene", "kind": "diagram", "file": self.shown, "scene": L.scene,
                "fields": L.fields, "figures": figs, "values": dict(self.texts),
                "signals": [r.name for r in L.model.record],
                "sets": {k: _raw_text(v) for k, v in self.sets.items()},
                "watched": sorted(_shown(f) for f in self._files)}

    def _failed(self, problems, during) -> dict:
        self.problems = problems
        return {"type": "error", "during": during, "problems": problems,
                "watched": sorted(_shown(f) for f in self._files)}

    @staticmethod
    def _flat(diagram, model):
        """The flattened blocks (where each comes from: file, line, plugin)."""
        from blocksim.engine.compile.palette import default_registry
        from blocksim.engine.compile.subsystems import flatten
        from blocksim.engine.errors import ProblemList
        probs = ProblemList()
        return flatten(diagram, dict(model.context), set(), default_registry(), probs).blocks

    def _dependencies(self, diagram, flat) -> set[str]:
        out = set()
        folder = diagram.folder
        for p, _ in diagram.plugins:
            out.add(os.path.abspath(os.path.join(folder, p)))
        for fb in flat or ():
            if fb.origin.file and not fb.origin.file.startswith("<") and \
                    "#" not in os.path.basename(fb.origin.file):
                out.add(os.path.abspath(fb.origin.file))
            if fb.plugin and os.path.exists(fb.plugin):
                out.add(os.path.abspath(fb.plugin))
        return out

    # -- the page's values ----------------------------------------------------------------
    def set_values(self, texts: dict[str, str | None]) -> None:
        """Set (or, with None or an empty text, drop) the page's value of context entries,
        given as ``--set`` takes them (a number, a list, or an expression)."""
        from blocksim.engine.diagram.yamlio import value_of_text
        for k, text in texts.items():
            if text is None or str(text).strip() == "":
                self.values.pop(k, None)
                self.texts.pop(k, None)
            else:
                self.values[k] = value_of_text(str(text).strip())
                self.texts[k] = str(text).strip()

    # -- running ---------------------------------------------------------------------------
    def _model_for(self, values: dict):
        """The model of a run with ``values``: rebound when the numbers allow it. Returns
        ``(model, how)``; raises the compile step's DiagramError for a bad value."""
        from blocksim.engine.compile.model import compile_diagram
        from blocksim.engine.compile.rebind import Rebinder, Unbindable
        L = self.loaded
        if not values:
            return L.model, "as compiled"
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool)
                      for v in values.values())
        why = L.unbindable
        if numbers and why is None:
            names = tuple(sorted(values))
            rb = L.rebinders.get(names)
            if rb is None:
                try:
                    rb = L.rebinders[names] = Rebinder(L.diagram, L.model, names)
                except Unbindable as exc:
                    rb, why = None, str(exc)
                    if "subsystem" in why:
                        L.unbindable = why
            if rb is not None:
                try:
                    bound = rb.bind(values)
                except Exception:       # the compile step names what is wrong
                    bound = None
                if bound is not None and bound.key == rb.base_key:
                    return bound.model, "rebound"
                why = "the structure changed" if bound is not None else None
        elif not numbers:
            why = "an expression or a non-number"
        model = compile_diagram(L.diagram.with_overrides(values))
        return model, "compiled" + (f" ({why})" if why else "")

    def run(self, values: dict | None = None, req: dict | None = None):
        """Run with the page's values (or ``values``): the ``run`` message's header and the
        :class:`RunFrames` that make its frames, or an ``error`` message (the values'
        problems) and None."""
        from blocksim.engine.errors import DiagramError
        from blocksim.engine.simulate import simulate
        if self.loaded is None:
            return self._failed(self.problems or [], "load"), None
        values = dict(self.values if values is None else values)
        t0 = time.perf_counter()
        try:
            model, how = self._model_for(values)
        except DiagramError as exc:
            return {"type": "error", "during": "values",
                    "problems": [problem_dict(p) for p in exc.problems]}, None
        prep = time.perf_counter() - t0
        notes: list[str] = []
        result = simulate(model, engine=self.engine, notice=notes.append, first_tier=True)
        self.seq += 1
        self.last = (result, model, self.seq)
        frames = self._run_frames(result, model, how, prep, notes, req or {})
        return frames.header, frames

    def _run_frames(self, result, model, how, prep, notes, req) -> "RunFrames":
        from dataclasses import asdict
        t = np.asarray(result.t, dtype=float)
        n = int(t.size)
        cols: dict[str, np.ndarray] = {}
        for name, v in result.signals.items():
            v = np.asarray(v, dtype=float)
            if v.ndim == 1:
                cols[name] = v
            else:
                for j in range(v.shape[1]):
                    cols[f"{name}[{j}]"] = np.ascontiguousarray(v[:, j])
        st = asdict(result.stats)
        err = None
        if result.error is not None:
            err = self._run_error(result.error)
        L = self.loaded
        header = {"type": "run", "seq": self.seq, "status": result.status, "error": err,
                  "t_end": jsonable(float(result.t_end)), "how": how,
                  "prepare_time": prep, "wall_time": st.pop("wall_time"), "stats": st,
                  "solver": {k: jsonable(v) for k, v in result.solver.items()},
                  "notes": notes, "samples": n,
                  "t_range": [float(t[0]), float(t[-1])] if n else [0.0, 0.0],
                  "all_columns": list(cols),
                  "context": {k: jsonable(model.context.get(k)) for k in L.diagram.context},
                  "values": dict(self.texts), "blocks": block_values(model), "req": req}
        return RunFrames(header, t, cols)

    def _run_error(self, exc) -> dict:
        """A failed run's error with the block's file and line."""
        block = getattr(exc, "block", None)
        info = self.loaded.scene["blocks"].get(block) if block else None
        return {"file": info["file"] if info else self.shown,
                "line": info["line"] if info else None, "block": block,
                "port": getattr(exc, "port", None), "time": jsonable(getattr(exc, "time", None)),
                "message": str(exc), "text": (f"{info['file']}:{info['line']}: " if info and
                                              info["line"] else "") + str(exc)}

    # -- figures ---------------------------------------------------------------------------
    def figure(self, name: str) -> tuple[dict, bytes] | None:
        """The declared figure ``name`` drawn from the last run: its panels, each line a
        recorded signal (by name) or an array evaluated from its expression."""
        from blocksim.engine.diagram.figures import matches
        from blocksim.engine.output.figures import _title
        fig = self._figures.get(name)
        if fig is None or self.last is None:
            return None
        result, model, seq = self.last
        env = dict(model.context)
        env.update({k: np.asarray(v, dtype=float) for k, v in result.signals.items()})
        env["t"] = np.asarray(result.t, dtype=float)
        n = env["t"].size
        stride = max(1, math.ceil(n / MAX_SAMPLES))
        arrays, panels, index = [env["t"][::stride]], [], {"t": 0}

        def ref(expr):
            """The line's array in the frame (each expression's once; time is the first)."""
            text = "t" if expr is None else expr.text.strip()
            if text not in index:
                try:
                    v = np.broadcast_to(np.asarray(expr.evaluate(env), dtype=float), (n,))
                except Exception as exc:    # (a figure's expression that fails: said so)
                    return {"error": f"{type(exc).__name__}: {exc}", "text": text}
                arrays.append(v[::stride])
                index[text] = len(arrays) - 1
            return {"array": index[text], "text": text}

        for p in fig.panels:
            panels.append({"xlabel": p.xlabel, "ylabel": p.ylabel, "title": p.title,
                           "xlim": p.xlim, "ylim": p.ylim, "logy": p.logy,
                           "lines": [{"label": ln.label, "x": ref(ln.x), "y": ref(ln.y)}
                                     for ln in p.lines]})
        header = {"type": "figure", "name": name, "seq": seq,
                  "title": _title(fig, model.context), "panels": panels,
                  "matches": matches(fig, model.context),
                  "context": jsonable(dict(fig.context)), "stride": stride}
        return header, frame(header, arrays)


#: pixel columns a page's frame is reduced to when it does not say (its panes' width)
WIDTH = 1200


def m4(t: np.ndarray, cols: list[np.ndarray], window=None, width: int = WIDTH) -> np.ndarray:
    """The samples that draw ``cols`` against ``t`` over ``window`` on ``width`` pixel
    columns exactly as all of them would (M4: Jugel et al., "M4: a visualization-oriented
    time series data aggregation", VLDB 2014): in each pixel column, the first and last
    sample and each column's smallest and largest (NaN left out), plus one sample beyond
    each end of the window. A window holding at most 4 x ``width`` samples keeps all of
    them. Returns sorted indices into ``t``."""
    n = t.size
    i0, i1 = 0, n
    if window is not None:
        i0 = max(int(np.searchsorted(t, window[0], "left")) - 1, 0)
        i1 = min(int(np.searchsorted(t, window[1], "right")) + 1, n)
    m = i1 - i0
    if m <= 4 * width or not t[i1 - 1] > t[i0]:
        return np.arange(i0, i1)
    tt = t[i0:i1]
    b = np.minimum(((tt - tt[0]) * (width / (tt[-1] - tt[0]))).astype(np.int64), width - 1)
    starts = np.flatnonzero(np.r_[True, b[1:] != b[:-1]])
    lengths = np.diff(np.r_[starts, m])
    keep = np.zeros(m, dtype=bool)
    keep[starts] = keep[starts + lengths - 1] = True
    with np.errstate(invalid="ignore"):
        for c in cols:
            v = c[i0:i1]
            for reduce in (np.fmin, np.fmax):
                hit = np.flatnonzero(v == np.repeat(reduce.reduceat(v, starts), lengths))
                if hit.size:        # (the first sample of each pixel column at its extreme)
                    bh = b[hit]
                    keep[hit[np.r_[True, bh[1:] != bh[:-1]]]] = True
    return i0 + np.flatnonzero(keep)


class RunFrames:
    """A run's frames for the pages: the header, and the time and columns a page plots, over
    the window it shows, reduced to the samples that draw it (:func:`m4`). Every value sent
    is one of the run's own samples; a zoomed window is sent again from the full run, so
    that zooming in ends on every sample. (The paper's 13 signals at dt = 1e-3 are 3.4 MB;
    the browser took longer to receive that than the run took.)"""

    def __init__(self, header: dict, t: np.ndarray, cols: dict[str, np.ndarray]):
        self.header, self.t, self.cols = header, t, cols
        self._made: dict = {}

    def frame(self, names=None, window=None, width=None) -> bytes:
        """The frame with the columns ``names`` (None: every column) over ``window``
        (``(t0, t1)``, None: the whole run) on ``width`` pixel columns (None: every
        sample)."""
        names = tuple(self.cols) if names is None else tuple(n for n in names
                                                               if n in self.cols)
        window = None if window is None else (float(window[0]), float(window[1]))
        key = (names, window, width)
        if key not in self._made:
            if width is None:
                idx = slice(None) if window is None else m4(self.t, [], window, 1 << 62)
            else:
                idx = m4(self.t, [self.cols[n] for n in names], window, int(width))
            t = self.t[idx]
            view = {"window": window, "width": width, "points": int(t.size),
                    "of": int(self.t.size)}
            self._made[key] = frame(dict(self.header, columns=list(names), view=view),
                                    [t] + [self.cols[n][idx] for n in names])
        return self._made[key]


def _raw_text(v) -> str:
    """A value of the file as text a field shows (a float as its shortest exact text,
    ``1.2e4`` rather than ``12000.0``)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_raw_text(x) for x in v) + "]"
    if isinstance(v, float):
        text = repr(v)
        if math.isfinite(v) and v != 0 and "e" not in text and abs(v) >= 1e4:
            mant, exp = f"{v:e}".split("e")
            short = f"{mant.rstrip('0').rstrip('.')}e{int(exp)}"
            if float(short) == v:
                return short
        return text
    return str(v)


def _shown(path: str) -> str:
    from blocksim.engine.compile.subsystems import show_path
    return show_path(path) or path


def context_fields(diagram, model, flat) -> list[dict]:
    """The context's entries as the page's fields: the text as written, the value, the unit
    and range of the top-level block parameters whose text is the entry's name (the
    tightest ``min``/``max`` of their ``Param``; a missing end from the value: [0, 2 v] for
    v > 0, [2 v, 0] for v < 0, [-1, 1] for 0), and where it is used."""
    from blocksim.engine.compile.values import _names_used
    uses: dict[str, list] = {k: [] for k in diagram.context}
    for fb in flat:
        if fb.origin.chain:                 # (a subsystem's blocks see its own scope)
            continue
        for q in fb.cls.parameters:
            raw = fb.spec.params.get(q.name)
            if raw is None:
                continue
            names = _names_used(raw) if isinstance(raw, str) else set()
            for k in names & set(uses):
                uses[k].append({"block": fb.name, "param": q.name, "unit": q.unit,
                                "min": q.min, "max": q.max, "strict": q.strict,
                                "kind": q.kind, "direct": str(raw).strip() == k})
    out = []
    for k, raw in diagram.context.items():
        v = model.context.get(k)
        direct = [u for u in uses[k] if u["direct"]]
        units = sorted({u["unit"] for u in direct if u["unit"]})
        numeric = isinstance(v, (int, float)) and not isinstance(v, bool) and \
            math.isfinite(float(v))
        entry = {"name": k, "text": _raw_text(diagram.overrides.get(k, raw)),
                 "file_text": _raw_text(raw), "line": diagram.context_lines.get(k),
                 "value": jsonable(v), "unit": units[0] if len(units) == 1 else "",
                 "uses": [f"{u['block']}.{u['param']}" for u in uses[k]],
                 "numeric": numeric, "expression": isinstance(raw, str)}
        if numeric:
            v = float(v)
            los = [u["min"] for u in direct if u["min"] is not None]
            his = [u["max"] for u in direct if u["max"] is not None]
            lo = max(los) if los else (0.0 if v >= 0 else 2 * v) if v != 0 else -1.0
            hi = min(his) if his else (2 * v if v > 0 else 0.0) if v != 0 else 1.0
            if los and not his and v <= lo:
                hi = lo + 1.0
            if his and not los and v >= hi:
                lo = hi - 1.0
            if hi <= lo:
                lo, hi = v - 1.0, v + 1.0
            entry.update(min=lo, max=hi, strict_min=any(u["strict"] for u in direct
                                                          if u["min"] == lo),
                         integer=all(u["kind"] == "int" for u in direct) and bool(direct))
        out.append(entry)
    return out


__all__ = ["Live", "RunFrames", "frame", "context_fields", "MAX_SAMPLES"]

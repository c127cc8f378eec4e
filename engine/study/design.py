"""What a study is: the base diagram, the grid, the random parameters, the metrics.

A :class:`Study` is an immutable description (like a :class:`~engine.diagram.Diagram`); its
runs are enumerated by :meth:`Study.runs`, each a run index and the values of the varied
parameters. The enumeration is a pure function of the study, so a study reproduces exactly and
an interrupted one can be resumed by run index.

Run order. The grid is the Cartesian product of its axes in the order given (the first axis
varies slowest). With ``samples = S`` random samples, grid point ``g`` and sample ``k`` make run
``g * S + k``. Sample ``k`` draws each random parameter ``p`` from its own generator,
``SeedSequence(seed, spawn_key=(k, crc32(p)))``: the same ``k`` gives the same draws at every
grid point (common random numbers: differences between grid points are not sampling noise), and
adding or removing a distribution leaves the draws of the others unchanged.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import zlib
from dataclasses import dataclass, field
from typing import Any, Iterator

import numpy as np

from blocksim.engine.errors import BlocksimError

#: the most values one grid axis may have, and the most runs a study may have: checked
#: before anything is allocated (an axis is held as its values, in the study's definition
#: and study.json; a finished run is a row of the table in memory, ~1 kB)
MAX_AXIS_VALUES = 100_000
MAX_RUNS = 10_000_000
#: the memory a finished run's row takes in the runner (its dict, the table's row; measured
#: with tracemalloc on a study of 8 parameters and metrics: 0.9 kB)
ROW_BYTES = 1024

#: columns of the runs table that a parameter or metric may not be named
RESERVED = ("run", "sample", "status", "error", "wall_time", "compile_time", "t_end")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class StudyError(BlocksimError):
    """A problem with a study's definition (reported before anything runs)."""


# -- grid axes -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Axis:
    """One grid parameter and its values."""

    name: str
    values: tuple[float, ...]


def _number(text: str, what: str) -> float:
    from blocksim.engine.diagram.expr import evaluate
    try:
        v = evaluate(str(text).strip(), {})
        return float(v)
    except (BlocksimError, TypeError, ValueError) as exc:
        raise StudyError(f"{what}: '{text}' is not a number ({exc})") from None


def parse_values(name: str, spec: Any) -> Axis:
    """``V1,V2,...``, ``START:STOP:N`` (N evenly spaced values, both ends included),
    ``START:STOP:N:log`` (geometrically spaced), or a list of numbers."""
    what = f"grid '{name}'"
    if isinstance(spec, (list, tuple)):
        vals = [_number(v, what) for v in spec]
    elif isinstance(spec, (int, float)) and not isinstance(spec, bool):
        vals = [float(spec)]
    elif isinstance(spec, str) and ":" in spec:
        parts = [p.strip() for p in spec.split(":")]
        log = len(parts) == 4 and parts[3] == "log"
        if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
            raise StudyError(f"{what}: '{spec}' must read START:STOP:N or START:STOP:N:log")
        a, b = _number(parts[0], what), _number(parts[1], what)
        try:
            n = int(parts[2])
        except ValueError:
            raise StudyError(f"{what}: N in '{spec}' must be a whole number") from None
        if n < 1:
            raise StudyError(f"{what}: N in '{spec}' must be at least 1")
        if n > MAX_AXIS_VALUES:
            raise StudyError(f"{what}: '{spec}' asks for {n:,} values; an axis has at most "
                             f"{MAX_AXIS_VALUES:,} (a study at most {MAX_RUNS:,} runs)")
        if log:
            if a <= 0 or b <= 0:
                raise StudyError(f"{what}: a log range needs START, STOP > 0")
            vals = list(np.geomspace(a, b, n)) if n > 1 else [a]
        else:
            vals = list(np.linspace(a, b, n)) if n > 1 else [a]
    elif isinstance(spec, str):
        items = spec.split(",")
        for i, v in enumerate(items):
            if not v.strip():
                raise StudyError(f"{what}: value {i + 1} of '{spec}' is empty (a comma too "
                                 "many?)")
        vals = [_number(v, what) for v in items]
    else:
        raise StudyError(f"{what}: give a list of values, V1,V2,... or START:STOP:N")
    if not vals:
        raise StudyError(f"{what}: no values")
    if len(vals) > MAX_AXIS_VALUES:
        raise StudyError(f"{what}: {len(vals):,} values; an axis has at most "
                         f"{MAX_AXIS_VALUES:,}")
    if len(set(vals)) != len(vals):
        raise StudyError(f"{what}: a value is given twice")
    return Axis(name, tuple(float(v) for v in vals))


# -- distributions -------------------------------------------------------------------------
_DISTS = {"normal": ("mu", "sigma"), "uniform": ("low", "high"),
          "loguniform": ("low", "high")}
_DIST_RE = re.compile(r"^\s*([A-Za-z_]+)\s*\((.*)\)\s*$")


@dataclass(frozen=True)
class Dist:
    """A random parameter: ``normal(mu, sigma)``, ``uniform(a, b)``, ``loguniform(a, b)``."""

    name: str
    kind: str
    args: tuple[float, ...]

    @property
    def text(self) -> str:
        return f"{self.kind}({', '.join(repr(a) for a in self.args)})"

    def draw(self, seed: int, k: int) -> float:
        ss = np.random.SeedSequence(seed, spawn_key=(k, zlib.crc32(self.name.encode())))
        rng = np.random.default_rng(ss)
        if self.kind == "normal":
            return float(rng.normal(self.args[0], self.args[1]))
        if self.kind == "uniform":
            return float(rng.uniform(self.args[0], self.args[1]))
        lo, hi = math.log(self.args[0]), math.log(self.args[1])
        return float(math.exp(rng.uniform(lo, hi)))


def parse_dist(name: str, spec: Any) -> Dist:
    what = f"distribution of '{name}'"
    m = _DIST_RE.match(str(spec))
    if not m:
        raise StudyError(f"{what}: '{spec}' must read normal(mu, sigma), uniform(a, b) or "
                         "loguniform(a, b)")
    kind = m.group(1)
    if kind not in _DISTS:
        raise StudyError(f"{what}: unknown distribution '{kind}' (known: "
                         f"{', '.join(_DISTS)})")
    args = [_number(a, what) for a in m.group(2).split(",") if a.strip()]
    if len(args) != 2:
        raise StudyError(f"{what}: {kind}() takes 2 arguments ({', '.join(_DISTS[kind])}), "
                         f"got {len(args)}")
    if kind == "normal" and not args[1] >= 0:
        raise StudyError(f"{what}: sigma must be >= 0")
    if kind != "normal" and not args[0] < args[1]:
        raise StudyError(f"{what}: {kind}(a, b) needs a < b")
    if kind == "loguniform" and args[0] <= 0:
        raise StudyError(f"{what}: loguniform(a, b) needs a > 0")
    return Dist(name, kind, tuple(args))


# -- the study -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Study:
    """A parameter study of one diagram.

    ``sets``: base context overrides (``--set``; values as given, numbers or expressions);
    ``solver``: solver settings (``final_time``, ...); ``grid``: axes; ``dists`` with
    ``samples`` random samples per grid point (``samples`` is 1 without distributions);
    ``metrics``: name -> expression over the recorded signals (``engine.study.metrics``);
    ``keep_signals``/``every``: keep each run's signals (decimated to one sample per ``every``
    seconds when given).
    """

    diagram: str
    sets: tuple[tuple[str, Any], ...] = ()
    solver: tuple[tuple[str, Any], ...] = ()
    grid: tuple[Axis, ...] = ()
    dists: tuple[Dist, ...] = ()
    samples: int = 1
    seed: int = 0
    metrics: tuple[tuple[str, str], ...] = ()
    keep_signals: bool = False
    every: float | None = None
    out: str | None = None
    name: str = "sweep"
    title: str = ""
    _diagram_obj: Any = field(default=None, compare=False, repr=False)

    # -- derived ---------------------------------------------------------------------------
    @property
    def params(self) -> tuple[str, ...]:
        """The varied parameters, in column order: grid axes, then random parameters."""
        return tuple(a.name for a in self.grid) + tuple(d.name for d in self.dists)

    @property
    def n_points(self) -> int:
        return math.prod(len(a.values) for a in self.grid)

    @property
    def n_runs(self) -> int:
        return self.n_points * self.samples

    def load_diagram(self):
        """The base diagram with ``sets`` and ``solver`` applied (read once, then kept)."""
        if self._diagram_obj is None:
            from blocksim.engine.xcos import load_any
            d = load_any(self.diagram)
            if self.sets or self.solver:
                d = d.with_overrides(dict(self.sets), dict(self.solver))
            object.__setattr__(self, "_diagram_obj", d)
        return self._diagram_obj

    def run_params(self, index: int) -> dict[str, float]:
        """The varied parameters of run ``index``."""
        if not 0 <= index < self.n_runs:
            raise IndexError(index)
        g, k = divmod(index, self.samples)
        out: dict[str, float] = {}
        shape = [len(a.values) for a in self.grid]
        if shape:
            for a, i in zip(self.grid, np.unravel_index(g, shape)):
                out[a.name] = a.values[int(i)]
        for d in self.dists:
            out[d.name] = d.draw(self.seed, k)
        return out

    def runs(self) -> Iterator[tuple[int, dict[str, float]]]:
        for i in range(self.n_runs):
            yield i, self.run_params(i)

    def definition(self) -> dict[str, Any]:
        """Everything that decides the runs' results, as plain JSON (hashed for resuming).
        Not included: where the results go, and how they are computed (backend, workers)."""
        d = self.load_diagram()
        return {
            "diagram_sha256": d.source_hash,
            "set": {k: _plain(v) for k, v in self.sets},
            "solver": {k: _plain(v) for k, v in self.solver},
            "grid": {a.name: list(a.values) for a in self.grid},
            "dists": {x.name: x.text for x in self.dists},
            "samples": self.samples,
            "seed": self.seed,
            "metrics": dict(self.metrics),
            "keep_signals": self.keep_signals,
            "every": self.every,
        }

    def hash(self) -> str:
        text = json.dumps(self.definition(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def check(self) -> None:
        """Names, collisions and sizes (before anything runs; metrics: ``metrics.check``)."""
        d = self.load_diagram()
        known = set(d.context)
        if d.subsystem is not None:
            known |= {q.name for q in d.subsystem.parameters}
        seen: dict[str, str] = {}
        for kind, names in (("grid", [a.name for a in self.grid]),
                            ("distribution", [x.name for x in self.dists]),
                            ("metric", [m for m, _ in self.metrics])):
            for n in names:
                if not _NAME.match(n):
                    raise StudyError(f"{kind} name '{n}' is not a valid name")
                if n in RESERVED:
                    raise StudyError(f"{kind} name '{n}' is reserved for a column of the "
                                     f"runs table ({', '.join(RESERVED)})")
                if n in seen:
                    raise StudyError(f"'{n}' is both a {seen[n]} and a {kind}"
                                     if seen[n] != kind else f"{kind} '{n}' is given twice")
                seen[n] = kind
        for n in [a.name for a in self.grid] + [x.name for x in self.dists]:
            if n not in known:
                from blocksim.engine.diagram.expr import _suggest
                raise StudyError(f"'{n}' is not a context entry of {self.diagram}"
                                 f"{_suggest(n, known)}; the context has: "
                                 f"{', '.join(sorted(known)) or 'nothing'}")
            if n in dict(self.sets):
                raise StudyError(f"'{n}' is both set (--set) and varied; drop one")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) \
                or self.seed < 0:
            raise StudyError(f"the seed must be a whole number >= 0, got {self.seed!r}")
        if isinstance(self.samples, bool) or not isinstance(self.samples, (int, np.integer)):
            raise StudyError(f"--samples must be a whole number, got {self.samples!r}")
        if self.dists and self.samples < 1:
            raise StudyError("random parameters need --samples N (N >= 1)")
        if self.samples > 1 and not self.dists:
            raise StudyError("--samples without a random parameter (--dist NAME=...) would "
                             "repeat identical runs")
        if self.every is not None and not self.every > 0:
            raise StudyError(f"--every must be > 0, got {self.every}")
        self.check_size()

    def check_size(self) -> None:
        """The number of runs against :data:`MAX_RUNS` and the table's memory (a row per
        finished run, :data:`ROW_BYTES`) against what this process can get, before anything
        is allocated: an error with the figures."""
        shape = " x ".join(f"{len(a.values):,}" for a in self.grid) or "1"
        if self.dists:
            shape += f" grid point(s) x {self.samples:,} samples"
        n = self.n_runs
        if n > MAX_RUNS:
            raise StudyError(f"the study has {n:,} runs ({shape}); blocksim runs at most "
                             f"{MAX_RUNS:,} in one study: split it into several studies "
                             "(--out), or use fewer values")
        from blocksim.engine.run import memory
        need = n * ROW_BYTES
        avail = memory.available()
        if need > avail.bytes // 2:
            raise StudyError(f"the study has {n:,} runs ({shape}): its table would take about "
                             f"{memory.size(need)} of memory, more than half of what this "
                             f"process can get ({avail.describe()}); split it into several "
                             "studies (--out)")


def _plain(v):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return float(v)
    return str(v)


__all__ = ["Study", "Axis", "Dist", "StudyError", "parse_values", "parse_dist", "RESERVED"]

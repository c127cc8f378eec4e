"""The study file: a small YAML file for studies worth keeping (``blocksim sweep STUDY.yaml``).

::

    study: 1                              # format version (required: tells it from a diagram)
    title: Tracking error against the tissue's friction and the cycle time
    diagram: ../mrac_master_slave.yaml    # relative to this file
    set: {final_time: 30}                 # base context overrides (like --set)
    solver: {rtol: 1e-6}                  # solver settings (like run's --rtol, ...)
    grid:                                 # the grid: a list, "V1,V2,..", "START:STOP:N[:log]"
      dt: [1e-4, 1e-3]
      Aw: 20:40:3
    random:                               # optional Monte Carlo design, per grid point
      samples: 50
      seed: 1
      dist: {R: normal(1, 0.1), L: uniform(0.4, 0.6)}
    metrics:
      e_after_5: max(after(5, abs(qM - qS)))
    keep_signals: false                   # or true, or {every: 0.01} (decimated)
    out: runs/friction_dt                 # relative to the current directory (like --out)
"""
from __future__ import annotations

import os
from typing import Any

from blocksim.engine.errors import DiagramError
from blocksim.engine.diagram.yamlio import LMap, load_yaml     # YAML 1.2 integers: `Aw: 20:40:3` stays text

from blocksim.engine.study.design import Study, StudyError, parse_dist, parse_values

KEYS = ("study", "title", "description", "diagram", "set", "solver", "grid", "random",
        "metrics", "keep_signals", "out")
RANDOM_KEYS = ("samples", "seed", "dist")


def is_study_file(path: str) -> bool:
    """Does this YAML file hold a study (``study:`` at the top) rather than a diagram?"""
    try:
        with open(path, encoding="utf-8") as fh:
            data = load_yaml(fh.read(), path)
    except (OSError, UnicodeDecodeError, DiagramError):
        return False
    return isinstance(data, dict) and "study" in data


def load_study(path: str) -> Study:
    """Read a study file. Raises :class:`StudyError` naming the file and line."""
    try:
        with open(path, encoding="utf-8") as fh:
            data = load_yaml(fh.read(), path)
    except OSError as exc:
        raise StudyError(f"{path}: cannot read the file: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise StudyError(f"{path}: cannot read the file: not UTF-8 text (byte "
                         f"0x{exc.object[exc.start]:02x} at position {exc.start})") from None
    except DiagramError as exc:
        raise StudyError(str(exc)) from None

    def fail(key, msg, m=None):
        m = data if m is None else m
        line = m.line_of(key) if isinstance(m, LMap) else None
        raise StudyError(f"{path}{f':{line}' if line else ''}: {msg}")

    if not isinstance(data, LMap):
        raise StudyError(f"{path}: a study file must be a YAML mapping (study: 1, diagram: ..)")
    for k in data:
        if k not in KEYS:
            from blocksim.engine.diagram.expr import _suggest
            fail(k, f"unknown study setting '{k}'{_suggest(str(k), KEYS)}; settings are: "
                    f"{', '.join(KEYS)}")
    if data.get("study") != 1:
        fail("study", "a study file starts with 'study: 1' (the format version)")
    if not isinstance(data.get("diagram"), str):
        fail("diagram", "'diagram' must name the diagram file (relative to this file)")
    diagram = os.path.join(os.path.dirname(os.path.abspath(path)), data["diagram"])

    def mapping(key) -> LMap:
        v = data.get(key) or LMap()
        if not isinstance(v, dict):
            fail(key, f"'{key}' must be a mapping name: value")
        return v

    def wrap(key, m, fn):
        try:
            return fn()
        except StudyError as exc:
            fail(key, str(exc), m)

    sets = tuple((str(k), v) for k, v in mapping("set").items())
    solver = tuple((str(k), v) for k, v in mapping("solver").items())
    g = mapping("grid")
    grid = tuple(wrap(k, g, lambda k=k, v=v: parse_values(str(k), v)) for k, v in g.items())
    rnd = mapping("random")
    for k in rnd:
        if k not in RANDOM_KEYS:
            fail(k, f"unknown random setting '{k}'; settings are: {', '.join(RANDOM_KEYS)}",
                 rnd)
    dm = rnd.get("dist") or LMap()
    if not isinstance(dm, dict):
        fail("dist", "'dist' must be a mapping name: normal(mu, sigma) | uniform(a, b)", rnd)
    dists = tuple(wrap(k, dm, lambda k=k, v=v: parse_dist(str(k), v)) for k, v in dm.items())
    samples = _int(rnd.get("samples", 1 if not dists else 0), "samples", fail, rnd)
    seed = _int(rnd.get("seed", 0), "seed", fail, rnd)
    metrics = tuple((str(k), str(v)) for k, v in mapping("metrics").items())
    keep = data.get("keep_signals", False)
    every = None
    if isinstance(keep, dict):
        for k in keep:
            if k != "every":
                fail(k, "keep_signals takes only 'every' (seconds between kept samples)", keep)
        every = keep.get("every")
        try:
            every = None if every is None else float(every)
        except (TypeError, ValueError):
            fail("every", f"'every' must be a number of seconds, got {every!r}", keep)
        keep = True
    elif not isinstance(keep, bool):
        fail("keep_signals", "keep_signals is true, false or {every: SECONDS}")
    out = data.get("out")
    return Study(diagram=diagram, sets=sets, solver=solver, grid=grid, dists=dists,
                 samples=samples, seed=seed, metrics=metrics, keep_signals=bool(keep),
                 every=every, out=str(out) if out is not None else None,
                 name=os.path.splitext(os.path.basename(path))[0],
                 title=str(data.get("title") or ""))


def _int(v: Any, key: str, fail, m) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or int(v) != v:
        fail(key, f"'{key}' must be a whole number, got {v!r}", m)
    return int(v)


__all__ = ["load_study", "is_study_file"]

"""Result files of a run: an observer of the :class:`~engine.simulate.Result`, outside the engine.

A run directory holds:

``signals.csv``
    A header ``t,<name>,...`` then one row per recorded sample. A vector signal ``v`` of size
    ``n`` takes the columns ``v[0] .. v[n-1]``. Values are written as Python's ``repr`` writes
    them (the shortest text that reads back to the same double), so nothing is lost: by
    engine/output/shortest.py's compiled writer when its library is built, else by ``repr``.
``signals.npz``
    ``t`` and every recorded signal under its recorded name (a vector signal as a 2-D array,
    one row per sample), for ``numpy.load``.
``run.json``
    What ran and how: the diagram's path and source hash, its title, the context after
    overrides, the overrides, the solver settings, statistics, status (``ok``, ``failed`` or
    ``interrupted``), the error message, the end time, package versions, wall time, command
    line and date.

A failed or interrupted run still gets all three files, with what was recorded until it
stopped.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import sys
import zipfile
from importlib import metadata
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from blocksim.engine.output import shortest

#: distribution names of the packages whose versions go into ``run.json``
PACKAGES = {"blocksim": "blocksim", "numpy": "numpy", "scipy": "scipy",
            "networkx": "networkx", "yaml": "PyYAML", "matplotlib": "matplotlib"}


def column_names(signals: Mapping[str, np.ndarray]) -> list[str]:
    """The CSV columns after ``t``: a name per scalar signal, ``name[i]`` per vector element."""
    cols = []
    for name, arr in signals.items():
        a = np.asarray(arr)
        if a.ndim <= 1:
            cols.append(name)
        else:
            cols.extend(f"{name}[{i}]" for i in range(a.shape[1]))
    return cols


def signal_matrix(t: np.ndarray, signals: Mapping[str, np.ndarray]) -> np.ndarray:
    """``t`` and every signal side by side: one row per sample."""
    parts = [np.asarray(t, dtype=float).reshape(-1, 1)]
    for arr in signals.values():
        a = np.asarray(arr, dtype=float)
        parts.append(a.reshape(-1, 1) if a.ndim <= 1 else a.reshape(a.shape[0], -1))
    return np.hstack(parts) if parts else np.zeros((0, 1))


#: from this many values on, the CSV's text is made by two processes, half the rows each
#: (the shortest text of a double is the whole cost; benchmarks/startup.py times both ways)
CSV_SPLIT_VALUES = 100_000


def _rows_text(data: np.ndarray) -> str:
    return "".join([",".join(map(repr, row)) + "\n" for row in data.tolist()])


def write_csv(path: str | os.PathLike, t: np.ndarray,
              signals: Mapping[str, np.ndarray]) -> None:
    data = signal_matrix(t, signals)
    header = ",".join(_csv_field(c) for c in ["t"] + column_names(signals))
    fn = shortest.library() if data.size else None
    if fn is not None:             # (repr's bytes, by Ryū: shortest.py)
        with open(path, "wb") as fh:
            fh.write(header.encode("utf-8") + b"\n")
            shortest.write_rows(fh, data, fn)
        return
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(header + "\n")
        if data.size >= CSV_SPLIT_VALUES and _can_fork():
            _write_rows_split(fh, data, Path(f"{os.fspath(path)}.part"))
        else:
            fh.write(_rows_text(data))


def _can_fork() -> bool:
    import threading
    return hasattr(os, "fork") and threading.active_count() == 1 and (os.cpu_count() or 1) > 1


def _write_rows_split(fh, data: np.ndarray, part: Path) -> None:
    """The rows' text, the second half made by a forked copy of this process into ``part``
    while this one makes the first half: the same text as :func:`_rows_text` (if the child
    fails, this process makes its half too)."""
    half = data.shape[0] // 2
    try:
        pid = os.fork()
    except OSError:
        fh.write(_rows_text(data))
        return
    if pid == 0:                         # the child: its half, then out without cleanup
        ok = False
        try:
            import signal
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            with open(part, "w", encoding="utf-8", newline="") as out:
                out.write(_rows_text(data[half:]))
            ok = True
        finally:
            os._exit(0 if ok else 1)
    try:
        fh.write(_rows_text(data[:half]))
        _, status = os.waitpid(pid, 0)
        pid = 0
        if status == 0:
            with open(part, encoding="utf-8", newline="") as src:
                fh.write(src.read())
        else:
            fh.write(_rows_text(data[half:]))
    finally:
        if pid:                           # (interrupted: the child is not left behind)
            try:
                os.kill(pid, 9)
                os.waitpid(pid, 0)
            except OSError:
                pass
        try:
            part.unlink()
        except OSError:
            pass


def _csv_field(name: str) -> str:
    if any(c in name for c in ',"\n\r'):
        return '"' + name.replace('"', '""') + '"'
    return name


def write_npz(path: str | os.PathLike, t: np.ndarray,
              signals: Mapping[str, np.ndarray]) -> None:
    """Like ``numpy.savez`` but any recorded name is a valid key (``savez`` reserves some)."""
    arrays = {"t": np.asarray(t, dtype=float)}
    arrays.update({k: np.asarray(v) for k, v in signals.items()})
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, arr in arrays.items():
            with zf.open(name + ".npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.ascontiguousarray(arr), allow_pickle=False)


def package_versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for key, dist in PACKAGES.items():
        try:
            out[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            mod = sys.modules.get(key)
            out[key] = getattr(mod, "__version__", None)
    return out


def jsonable(v: Any) -> Any:
    """Plain JSON values: arrays to lists, non-finite floats to the strings 'inf', 'nan'."""
    if isinstance(v, Mapping):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return f if math.isfinite(f) else repr(f)
    if v is None or isinstance(v, str):
        return v
    return str(v)


def run_info(result, model, *, overrides: Mapping[str, Any] | None = None,
             command: Sequence[str] | None = None, wall_time: float | None = None,
             files: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The content of ``run.json`` for one run of ``model``."""
    d = model.diagram
    err = result.error
    return jsonable({
        "diagram": os.path.abspath(d.path) if d.path and d.path != "<string>" else d.path,
        "source_sha256": d.source_hash,
        "title": d.title,
        "status": result.status,
        "error": None if err is None else str(err),
        "error_time": getattr(err, "time", None),
        "error_block": getattr(err, "block", None),
        "error_port": getattr(err, "port", None),
        "t_end": float(result.t_end),
        "overrides": dict(overrides if overrides is not None else d.overrides),
        "context": dict(model.context),
        "solver": dict(result.solver),
        "statistics": result.stats.as_dict(),
        "signals": {r.name: {"ref": r.ref, "size": r.size} for r in model.record},
        "files": dict(files or {}),
        "versions": package_versions(),
        "wall_time": wall_time,
        "command": list(command) if command is not None else list(sys.argv),
        "cwd": os.getcwd(),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    })


def _replace(path: Path, write) -> None:
    """Write a file through a temporary one in the same folder, renamed over it at the end:
    a reader sees the old file or the whole new one, never a truncated one."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _write_json(path: Path, info) -> None:
    def w(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(info, fh, indent=2)
            fh.write("\n")
    _replace(path, w)


def write_results(out_dir: str | os.PathLike, result, model, *,
                  overrides: Mapping[str, Any] | None = None,
                  command: Sequence[str] | None = None,
                  wall_time: float | None = None,
                  extra_files: Mapping[str, str] | None = None) -> dict[str, Path]:
    """Write ``signals.csv``, ``signals.npz`` and ``run.json`` into ``out_dir`` (created).

    The files are never a mix of two runs: ``run.json`` is written first with the status
    ``writing`` (so a run stopped while writing leaves that, never an earlier run's ``ok``), each
    signal file through a temporary file renamed over the old one, and ``run.json`` last with
    the run's status. Returns the paths written, by kind (``csv``, ``npz``, ``json``).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"csv": out / "signals.csv", "npz": out / "signals.npz", "json": out / "run.json"}
    files = {k: p.name for k, p in paths.items()}
    files.update(extra_files or {})
    info = run_info(result, model, overrides=overrides, command=command, wall_time=wall_time,
                    files=files)
    _write_json(paths["json"], {**info, "status": "writing", "run_status": info.get("status")})
    _replace(paths["csv"], lambda tmp: write_csv(tmp, result.t, result.signals))
    _replace(paths["npz"], lambda tmp: write_npz(tmp, result.t, result.signals))
    _write_json(paths["json"], info)
    return paths


def update_run_info(path: str | os.PathLike, **fields: Any) -> None:
    """Add or replace top-level fields of an existing ``run.json`` (e.g. plot files)."""
    with open(path, encoding="utf-8") as fh:
        info = json.load(fh)
    info.update(jsonable(fields))
    _write_json(Path(path), info)


__all__ = ["write_results", "write_csv", "write_npz", "run_info", "column_names",
           "package_versions", "update_run_info"]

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
``recording/`` (in place of ``signals.npz`` when the recording did not fit in memory and
    was streamed to disk during the run)
    ``t.npy`` and one ``.npy`` per signal (``index.json`` maps names to files), each read
    lazily with ``numpy.load(path, mmap_mode="r")`` or
    :func:`engine.run.recording.load`.
``run.json``
    What ran and how: the diagram's path and source hash, its title, the context after
    overrides, the overrides, the solver settings, statistics, status (``ok``, ``failed`` or
    ``interrupted``), the error message, the end time, package versions, wall time, command
    line and date.

A failed or interrupted run still gets all three files, with what was recorded until it
stopped.
"""
from __future__ import annotations

import contextlib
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


#: the CSV is made a block of rows at a time, of about this many bytes of values: the
#: memory it takes is bounded whatever the recording's length (a recording streamed to
#: disk is read a block at a time)
CSV_BLOCK_BYTES = 16 * 2**20


def _row_blocks(t, signals, rows: int):
    for a in range(0, len(t), rows):
        yield t[a:a + rows], {k: v[a:a + rows] for k, v in signals.items()}


def write_csv(path: str | os.PathLike, t: np.ndarray,
              signals: Mapping[str, np.ndarray], blocks=None) -> None:
    """``signals.csv``: the header, then the rows made a block at a time (``blocks(rows)``
    gives ``(t, signals)`` blocks, a streamed recording's reads; by default slices of the
    arrays)."""
    header = ",".join(_csv_field(c) for c in ["t"] + column_names(signals))
    width = 1 + len(column_names(signals))
    fn = shortest.library() if len(t) else None
    # (without the formatter's library, a block's rows become Python floats and strings,
    # ~10 times their bytes: smaller blocks)
    rows = max(4096, CSV_BLOCK_BYTES // (8 * width * (1 if fn is not None else 8)))
    parts = blocks(rows) if blocks is not None else _row_blocks(t, signals, rows)
    if fn is not None:             # (repr's bytes, by Ryū: shortest.py)
        with open(path, "wb") as fh:
            fh.write(header.encode("utf-8") + b"\n")
            for bt, bs in parts:
                shortest.write_rows(fh, signal_matrix(bt, bs), fn)
        return
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(header + "\n")
        for bt, bs in parts:
            data = signal_matrix(bt, bs)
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
    stream = getattr(result, "stream", None)
    paths = {"csv": out / "signals.csv",
             **({"recording": out / RECORDING} if stream is not None
                else {"npz": out / "signals.npz"}),
             "json": out / "run.json"}
    files = {k: p.name + ("/" if k == "recording" else "") for k, p in paths.items()}
    files.update(extra_files or {})
    info = run_info(result, model, overrides=overrides, command=command, wall_time=wall_time,
                    files=files)
    if stream is not None:
        info["recording"] = {"streamed": True, "folder": f"{RECORDING}/",
                             "files": dict(stream.files)}
    with _naming(paths["json"]):
        _write_json(paths["json"], {**info, "status": "writing",
                                    "run_status": info.get("status")})
    with _naming(paths["csv"]):
        _replace(paths["csv"], lambda tmp: write_csv(
            tmp, result.t, result.signals, blocks=stream.blocks if stream is not None
            else None))
    if stream is not None:
        with _naming(paths["recording"]):
            _place_recording(stream, result, paths["recording"])
        _remove(out / "signals.npz")             # (an earlier run's: never a mix)
    else:
        with _naming(paths["npz"]):
            _replace(paths["npz"], lambda tmp: write_npz(tmp, result.t, result.signals))
        if (out / RECORDING / "index.json").exists():
            with _naming(out / RECORDING):
                _remove_tree(out / RECORDING)    # (an earlier streamed run's)
    with _naming(paths["json"]):
        _write_json(paths["json"], info)
    return paths


#: the folder of a recording streamed to disk (engine/run/recording.py's Stream), in place
#: of signals.npz: ``recording/t.npy`` and a ``.npy`` per signal, read lazily
RECORDING = "recording"


@contextlib.contextmanager
def _naming(path: Path):
    """An OSError while writing ``path`` names it (a write on a full disk names no file;
    one of the temporary file names the temporary file)."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None or os.path.basename(str(exc.filename)).startswith("."):
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
        raise


def _remove(path: Path) -> None:
    try:
        path.unlink()
    except FileNotFoundError:
        pass


def _remove_tree(path: Path) -> None:
    import shutil
    if path.exists():
        trash = path.with_name(f".{path.name}.old{os.getpid()}")
        os.replace(path, trash)
        shutil.rmtree(trash, ignore_errors=True)


def _place_recording(stream, result, target: Path) -> None:
    """The streamed recording's folder becomes ``target`` (renamed, the same file system;
    an earlier one replaced), or, when its files are gone (a temporary recording) or
    elsewhere, is written there again from the result's arrays, a block at a time."""
    from blocksim.engine.run.recording import Stream
    src = Path(stream.folder)
    if src.exists() and target.exists() and src.resolve() == target.resolve():
        return
    if src.exists():
        try:
            tmp = target.with_name(f".{target.name}.new{os.getpid()}")
            os.replace(src, tmp)
            stream.folder = tmp
        except OSError:          # (another file system: written again below)
            tmp = None
        if tmp is not None:
            _remove_tree(target)
            os.replace(tmp, target)
            stream.folder = target
            return
    tmp = target.with_name(f".{target.name}.new{os.getpid()}")
    copy = Stream(tmp, stream.sizes)
    rows = 1 << 16
    for a in range(0, len(result.t), rows):
        copy.append(np.asarray(result.t[a:a + rows]),
                    {k: np.asarray(v[a:a + rows]) for k, v in result.signals.items()})
    copy.close()
    _remove_tree(target)
    os.replace(tmp, target)


def mark_running(out_dir: str | os.PathLike, model, *,
                 overrides: Mapping[str, Any] | None = None,
                 command: Sequence[str] | None = None) -> Path:
    """``run.json`` says that this run has the folder (status ``running``, its diagram,
    context, command, process and date) before it starts: from then on the folder's
    run.json is never an earlier run's (``write_results`` replaces it)."""
    d = model.diagram
    path = Path(out_dir) / "run.json"
    _write_json(path, jsonable({
        "diagram": os.path.abspath(d.path) if d.path and d.path != "<string>" else d.path,
        "source_sha256": d.source_hash, "title": d.title, "status": "running",
        "overrides": dict(overrides if overrides is not None else d.overrides),
        "context": dict(model.context), "files": {}, "pid": os.getpid(),
        "command": list(command) if command is not None else list(sys.argv),
        "cwd": os.getcwd(),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}))
    return path


def update_run_info(path: str | os.PathLike, **fields: Any) -> None:
    """Add or replace top-level fields of an existing ``run.json`` (e.g. plot files)."""
    with open(path, encoding="utf-8") as fh:
        info = json.load(fh)
    info.update(jsonable(fields))
    _write_json(Path(path), info)


__all__ = ["write_results", "write_csv", "write_npz", "run_info", "column_names",
           "package_versions", "update_run_info", "mark_running", "RECORDING"]

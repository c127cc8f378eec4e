"""Recording: an observer of a run, outside the engine's logic.

Modes (the diagram's ``record:`` section):

- default: a sample after every accepted solver step and after every event (post-event
  values), plus the start and the final time;
- ``every: h``: samples on the grid ``start + k*h`` (integer ``k``), read from the solver's
  dense output, so recording does not change the steps the solver takes; a grid point that is
  also an event time gets the post-event value;
- ``on: clock``: a sample at each tick of that clock, taken after the event's outputs are
  computed and before the state updates (what Xcos's TOWS_c on that clock sees);
  ``on: [clk1, clk2]`` or signals of their own clock (``{from: a.y, on: clk2}``): a sample at
  each tick of any of them; a signal with its own clock is NaN at the others' ticks
  (:meth:`Recorder.by_clock`), as each Xcos TOWS_c keeps its own clock's samples.

``decimate: N`` keeps one sample in N (of whichever mode).

A recording too large for memory is written to disk as the run makes it
(:class:`Stream`: ``t.npy`` and one ``.npy`` per signal, whole after every chunk) and read
back lazily (:func:`load`: memory maps); engine/simulate.py's ``_Recording`` decides which.
"""
from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import numpy as np


class Recorder:
    def __init__(self, model, start_time: float):
        self.specs = model.record
        rm = model.record_mode
        self.every = rm.get("every")
        self.on = rm.get("on")
        self.mode = "on" if self.on is not None else ("every" if self.every else "steps")
        self.on_all = tuple(rm.get("on_all") or ((tuple(self.on),) if self.on is not None
                                                  else ()))
        self._model = model
        self.decimate = int(rm.get("decimate", 1))
        self.t0 = start_time
        idx = []
        for s in self.specs:
            idx.extend(range(s.sl.start, s.sl.stop))
        self.index = np.array(idx, dtype=np.intp)

    @property
    def active(self) -> bool:
        return bool(self.specs)

    def clock_capacity(self, t0: float, tf: float) -> int:
        """How many ticks the recording clocks have over [t0, tf] (an upper bound)."""
        n = 0
        for b, eo in self.on_all:
            cb = self._model.blocks[b]
            for k, period, offset in cb.block.schedule(cb.params):
                if k == eo:
                    n += int((tf - t0) / period) + 4 if np.isfinite(period) and period > 0 \
                        else 4
        return max(n, 16)

    def by_clock(self, t: np.ndarray, out: dict) -> dict:
        """Each signal with a clock of its own keeps the rows of that clock's ticks; NaN at
        the ticks of the other recording clocks."""
        specs = [s for s in self.specs if getattr(s, "on", None) is not None]
        if not specs or len(self.on_all) < 2:
            return out
        ttol = float(self._model.solver.get("time_tolerance") or 1e-10)
        fired = {}
        for b, eo in {s.on for s in specs}:
            cb = self._model.blocks[b]
            mask = np.zeros(t.size, dtype=bool)
            for k, period, offset in cb.block.schedule(cb.params):
                if k != eo:
                    continue
                if np.isfinite(period):
                    n = np.round((t - offset) / period)
                    mask |= (n >= 0) & (np.abs(offset + n * period - t) <= ttol)
                else:
                    mask |= np.abs(t - offset) <= ttol
            fired[(b, eo)] = mask
        out = dict(out)
        for s in specs:
            a = np.array(out[s.name], dtype=float)
            a[~fired[s.on]] = np.nan
            out[s.name] = a
        return out

    # -- results --------------------------------------------------------------------------
    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        t = np.array(self.times, dtype=float)
        data = np.array(self.rows, dtype=float).reshape(len(self.times), len(self.index))
        out = {}
        col = 0
        for s in self.specs:
            block = data[:, col:col + s.size]
            out[s.name] = block[:, 0].copy() if s.size == 1 else block.copy()
            col += s.size
        return t, out



# -- a recording streamed to disk ------------------------------------------------------------
#: bytes of each streamed file's header: numpy's format 1.0 (``.npy``), its text padded so
#: that the header can be written again, with the count so far, after every chunk
NPY_HEADER = 128


def _npy_header(shape: tuple) -> bytes:
    text = repr({"descr": "<f8", "fortran_order": False, "shape": tuple(shape)})
    text = text.ljust(NPY_HEADER - 10 - 1) + "\n"
    if len(text) != NPY_HEADER - 10:
        raise ValueError("internal: a .npy header longer than its room")
    return b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text.encode("latin1")


def file_name(name: str) -> str:
    """The file a recorded signal streams into: its name where that is a plain file name,
    else percent-encoded (a recorded name is any text: ``a/b``, ``x y``)."""
    from urllib.parse import quote
    base = quote(name, safe="-_.[]()")
    if base in ("", ".", "..", "t", "index") or base.startswith(".") or len(base) > 200:
        import hashlib
        base = f"s_{hashlib.sha1(name.encode()).hexdigest()[:16]}"
    return base + ".npy"


class Stream:
    """A recording written to disk while the run makes it, in ``folder``: ``t.npy`` and one
    ``.npy`` per recorded signal (``index.json`` maps the names to the files), each a plain
    numpy array file (a vector signal ``(samples, size)``, as ``signals.npz`` holds it), its
    header rewritten with the count after every chunk, so that the files are whole however
    the process ends. :func:`load` reads them lazily (memory maps)."""

    def __init__(self, folder, sizes: dict[str, int]):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.sizes = dict(sizes)
        self.files = {"t": "t.npy", **{n: file_name(n) for n in self.sizes}}
        if len(set(self.files.values())) != len(self.files):      # (two names, one file)
            self.files = {"t": "t.npy", **{n: f"s{i:04d}.npy"
                                           for i, n in enumerate(self.sizes)}}
        self.count = 0
        self.chunks = 0               # (appends: the chunks written)
        self._fh = {}
        self._path = {}
        with self._named(self.folder / "index.json"):
            (self.folder / "index.json").write_text(json.dumps(
                {"t": "t.npy", "signals": {n: self.files[n] for n in self.sizes},
                 "sizes": self.sizes}, indent=1) + "\n", encoding="utf-8")
        for name, f in self.files.items():
            path = self.folder / f
            self._path[name] = path
            with self._named(path):
                fh = open(path, "w+b")
                self._fh[name] = fh
                fh.write(_npy_header(self._shape(name, 0)))
                fh.flush()

    def _shape(self, name: str, n: int) -> tuple:
        size = self.sizes.get(name, 1)
        return (n,) if name == "t" or size == 1 else (n, size)

    @staticmethod
    @contextlib.contextmanager
    def _named(path):
        """An OSError of a write (no space left: it names no file) names ``path``."""
        try:
            yield
        except OSError as exc:
            if exc.filename is None:
                raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
            raise

    def append(self, t: np.ndarray, signals: dict) -> None:
        """The next samples: their times and each signal's values (a vector signal as
        ``(samples, size)``)."""
        m = len(t)
        if not m:
            return
        for name, fh in self._fh.items():
            a = t if name == "t" else signals[name]
            with self._named(self._path[name]):
                # (at the offset of the count: the same chunk again writes the same bytes)
                fh.seek(NPY_HEADER + 8 * self.count * self.sizes.get(name, 1))
                fh.write(memoryview(np.ascontiguousarray(a, dtype=np.float64)).cast("B"))
        for name, fh in self._fh.items():    # (all on disk before any header counts them)
            with self._named(self._path[name]):
                fh.flush()
        self.count += m
        self.chunks += 1
        for name, fh in self._fh.items():
            with self._named(self._path[name]):
                fh.seek(0)
                fh.write(_npy_header(self._shape(name, self.count)))
                fh.seek(0, 2)
                fh.flush()            # (a reader, or a run killed now, finds whole files)

    @property
    def closed(self) -> bool:
        return not self._fh

    def close(self) -> None:
        for name, fh in list(self._fh.items()):
            with self._named(self._path[name]):
                fh.close()
        self._fh = {}

    def arrays(self) -> tuple[np.ndarray, dict]:
        """The recording as read-only memory maps (loaded page by page as they are read)."""
        return load(self.folder)

    def blocks(self, rows: int):
        """``(t, signals)`` blocks of at most ``rows`` samples, read from the files (plain
        reads, so that memory stays bounded however long the recording)."""
        handles = {name: open(self.folder / f, "rb") for name, f in self.files.items()}
        try:
            for a in range(0, self.count, rows):
                m = min(rows, self.count - a)
                out = {}
                for name, fh in handles.items():
                    size = 1 if name == "t" else self.sizes[name]
                    fh.seek(NPY_HEADER + 8 * a * size)
                    v = np.fromfile(fh, dtype="<f8", count=m * size)
                    out[name] = v if name == "t" or size == 1 else v.reshape(m, size)
                t = out.pop("t")
                yield t, out
        finally:
            for fh in handles.values():
                fh.close()

    def move(self, folder) -> None:
        """Rename the folder (the same file system); the open maps keep reading."""
        folder = Path(folder)
        os.replace(self.folder, folder)
        self.folder = folder


def load(folder) -> tuple[np.ndarray, dict]:
    """A streamed recording's ``(t, {name: values})`` from its folder (``index.json``), as
    read-only memory maps: nothing is read until it is used, so a recording larger than
    memory can be sliced (``v[::1000]``, ``v[a:b]``)."""
    folder = Path(folder)
    index = json.loads((folder / "index.json").read_text(encoding="utf-8"))

    def one(f):
        try:
            return np.load(folder / f, mmap_mode="r", allow_pickle=False)
        except ValueError:       # (no samples: nothing to map)
            return np.load(folder / f, allow_pickle=False)
    t = one(index["t"])
    return t, {name: one(f) for name, f in index["signals"].items()}


def memory_backed(folder) -> bool:
    """Whether ``folder`` lies on a file system held in memory (tmpfs, ramfs): streaming a
    recording there saves no memory."""
    try:
        with open("/proc/mounts", encoding="utf-8") as fh:
            mounts = [line.split() for line in fh]
    except OSError:
        return False
    path = os.path.realpath(folder)
    best, kind = "", ""
    for m in mounts:
        if len(m) >= 3:
            point = m[1].replace("\\040", " ")
            if (path == point or path.startswith(point.rstrip("/") + "/")) and \
                    len(point) >= len(best):
                best, kind = point, m[2]
    return kind in ("tmpfs", "ramfs")

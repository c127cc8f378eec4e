"""The CSV's rows as machine code, or None: the numba-free side of engine/output/ryu.py.

``signals.csv`` holds every value as Python's ``repr`` writes it (the shortest decimal text
that reads back to the same double, so nothing is lost). ``repr``, one Python call a value,
costs more than the paper's whole kernel, so engine/output/ryu.py writes the same bytes with
Ryū, compiled ahead of time into ``bskfmt_<key>.so`` beside the engine's libraries
(``blocksim cache --warm`` builds it; engine/native/aot_build.py), loaded with ctypes without
importing numba (:func:`library`, :func:`write_rows`); without it (no C compiler, or not
built yet) engine/output/results.py writes the rows with ``repr``, the same bytes.

Kept over ``pyarrow.csv.write_csv``, measured by ``python benchmarks/csv_writer.py``
(docs/performance.md, "The CSV writer"): pyarrow is slower, writes another text than
``repr``'s, and is an optional extra, so this writer would be needed without it anyway.
"""
from __future__ import annotations

import ctypes
import hashlib
from pathlib import Path

import numpy as np


def row_bytes(ncols: int) -> int:
    """The most bytes a row of ``ncols`` values takes: at most 24 a value
    (``-2.2250738585072014e-308``), and a separator or the newline each."""
    return 25 * ncols


_ROOT = Path(__file__).resolve().parents[2]


def library_path() -> Path:
    """``bskfmt_<ryu.py's hash>_<the loop's key>.so`` in the engine's library folder (the
    loop's key holds numba's version, this Python, this CPU and aot_kernel.py: a library of
    another loop's version is removed with the loop's, aot_build._prune)."""
    from blocksim.engine.native.aot import directory, kernel_key
    h = hashlib.sha256((_ROOT / "engine/output/ryu.py").read_bytes()).hexdigest()[:12]
    return directory() / f"bskfmt_{h}_{kernel_key()}.so"


_LIB: list = []


def library():
    """The compiled ``format_rows`` as a function ``(data, out) -> bytes written``, or None
    when its library is not built or ``BLOCKSIM_AOT=0`` (then the CSV is written with
    ``repr``)."""
    if _LIB:
        return _LIB[0]
    fn = None
    try:
        from blocksim.engine.native import aot
        path = library_path()
        if aot.enabled() and path.exists():
            fn = load(path)
    except (OSError, AttributeError, ImportError):
        fn = None
    _LIB.append(fn)
    return fn


def load(path: Path) -> "_Caller":
    """The formatter in the library at ``path``."""
    entry = ctypes.CDLL(str(path)).bskfmt_rows
    entry.restype = ctypes.c_int32
    entry.argtypes = [ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_void_p),
                      ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.c_int64,
                      ctypes.c_int64]
    return _Caller(entry)


class _Caller:
    def __init__(self, entry):
        self.entry = entry

    def __call__(self, data: np.ndarray, out: np.ndarray) -> int:
        if (data.dtype != np.float64 or data.ndim != 2 or not data.flags.c_contiguous
                or out.dtype != np.uint8 or out.ndim != 1
                or out.size < data.shape[0] * row_bytes(data.shape[1]) + 1):
            raise ValueError("format_rows: a C-ordered 2-D float64 array and a big enough "
                             "uint8 buffer")
        ret = ctypes.c_int64(0)
        exc = ctypes.c_void_p(None)
        status = self.entry(ctypes.byref(ret), ctypes.byref(exc), data.ctypes.data,
                            data.shape[0], data.shape[1], out.ctypes.data, out.size)
        if status != 0:
            raise RuntimeError("format_rows failed in its library")
        return int(ret.value)


#: rows formatted at a time (a buffer of at most CHUNK_ROWS * 25 bytes per column)
CHUNK_ROWS = 1 << 15


def write_rows(fh, data: np.ndarray, fn) -> None:
    """The CSV rows of ``data`` (2-D, at least one column) written to the binary file ``fh``
    by the formatter ``fn`` (:func:`library`), a chunk of rows at a time."""
    data = np.ascontiguousarray(data, dtype=np.float64)
    rows = min(data.shape[0], CHUNK_ROWS)
    out = np.empty(rows * row_bytes(data.shape[1]) + 1, np.uint8)
    for r in range(0, data.shape[0], CHUNK_ROWS):
        n = fn(data[r:r + CHUNK_ROWS], out)
        fh.write(memoryview(out)[:n])

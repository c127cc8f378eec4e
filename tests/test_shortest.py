"""The CSV writer's machine code (engine/output/ryu.py, loaded by engine/output/shortest.py)
writes every double exactly as ``repr`` does: compared byte for byte here, on doubles of every
exponent and on the cases where the shortest text is hard to find (ties, powers of two and
ten, the limits of the fixed notation, subnormals)."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from blocksim.engine.native import aot
from blocksim.engine.output import results, shortest


@pytest.fixture(scope="module")
def formatter(tmp_path_factory):
    """The formatter from this installation's library (`blocksim cache --warm` built it),
    else from one built here; with no C compiler, ryu.format_rows compiled by numba."""
    fn = shortest.library()
    if fn is not None:
        return fn
    if aot.compiler() is not None:
        d = tmp_path_factory.mktemp("fmtcache")
        env = dict(os.environ, BLOCKSIM_CACHE_DIR=str(d), NUMBA_CACHE_DIR=str(d / "numba"),
                   BLOCKSIM_AOT="1")
        subprocess.run([sys.executable, "-m", "blocksim.engine.native.aot_build", "--loops"],
                       env=env, check=True, timeout=600)
        lib = list((d / "aot").glob("bskfmt_*.so"))
        assert len(lib) == 1, lib
        return shortest.load(lib[0])
    from blocksim.engine.output import ryu
    return ryu.format_rows


def _hard_cases() -> np.ndarray:
    tiny = np.nextafter(0.0, 1.0)
    vals = [0.0, -0.0, np.inf, -np.inf, np.nan, -np.nan, 1.0, -1.0, 0.1, 0.2, 0.3, 1 / 3,
            2 / 3, 0.5, 1.5, 2.5, 4.35, 2.675, 1e-4, 9.999999999999999e-05, 1e-5, 1.2345e-4,
            1e15, 1e16, 1e17, 9999999999999998.0, 1234567890123456.0, 12345678901234567.0,
            2.0 ** 53, 2.0 ** 53 + 2, 2.0 ** 63, 2.0 ** 64, 1e22, 1e23, 5e-324, tiny * 3,
            2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
            4.9406564584124654e-324, 123.456, 100.0, 1e100, 1e-100, 1.5e-300, 299792458.0,
            6.02214076e23, 1.602176634e-19]
    vals += list(10.0 ** np.arange(-323, 309)) + list(2.0 ** np.arange(-1074, 1024))
    for e in range(-20, 25):           # the neighbours of powers of ten: the bounds' edges
        x = 10.0 ** e
        vals += [np.nextafter(x, 0.0), np.nextafter(x, np.inf)]
    return np.array(vals, dtype=np.float64)


def _doubles(n: int) -> np.ndarray:
    rng = np.random.default_rng(20261223)
    bits = rng.integers(0, 2 ** 63, n, dtype=np.uint64)          # every exponent, both signs
    bits |= rng.integers(0, 2, n, dtype=np.uint64) << np.uint64(63)
    wild = bits.view(np.float64)
    scale = 10.0 ** rng.integers(-30, 30, n)
    decimal = np.round(rng.standard_normal(n) * 1e4, 3) * scale  # short decimals, scaled
    signal = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)   # what runs record
    ints = rng.integers(-2 ** 53, 2 ** 53, n).astype(np.float64)
    return np.concatenate([_hard_cases(), wild, decimal, signal, ints])


def _repr_rows(data: np.ndarray) -> bytes:
    return "".join([",".join(map(repr, row)) + "\n" for row in data.tolist()]).encode()


@pytest.mark.slow
def test_every_double_is_written_as_repr_writes_it(formatter):
    x = _doubles(250_000)                                         # 1,000,000 values and more
    cols = 8
    x = np.concatenate([x, np.zeros((-x.size) % cols)]).reshape(-1, cols)
    out = np.empty(x.shape[0] * shortest.row_bytes(cols) + 1, np.uint8)
    n = formatter(x, out)
    got = out[:n].tobytes()
    want = _repr_rows(x)
    if got != want:                          # (name the first values that differ)
        bad = [(w, g) for gl, wl in zip(got.split(b"\n"), want.split(b"\n"))
               for g, w in zip(gl.split(b","), wl.split(b",")) if g != w][:5]
        pytest.fail(f"repr -> ours: {bad}")
    assert x.size > 1_000_000


def test_the_longest_texts_fit_the_buffer(formatter):
    worst = np.full((3, 4), -2.2250738585072014e-308)     # 24 characters each
    worst[1] = -1.2345678901234567e-100
    worst[2] = -0.00012345678901234567
    out = np.empty(3 * shortest.row_bytes(4) + 1, np.uint8)
    n = formatter(worst, out)
    assert out[:n].tobytes() == _repr_rows(worst)
    assert max(len(repr(v)) for v in worst.ravel().tolist()) == 24


def test_the_library_refuses_a_buffer_too_small():
    fn = shortest.library()
    if fn is None:
        pytest.skip("no CSV writer library in this installation (`blocksim cache --warm`)")
    with pytest.raises(ValueError):
        fn(np.zeros((10, 2)), np.empty(10, np.uint8))
    with pytest.raises(ValueError):
        fn(np.zeros((10, 2))[:, :1], np.empty(1000, np.uint8))      # (not C-ordered)


def test_the_csv_written_through_the_library_is_repr_s(tmp_path, monkeypatch, formatter):
    """signals.csv: the library's file is the one written with repr, in chunks of rows."""
    rng = np.random.default_rng(5)
    t = np.arange(2500) * 1e-3
    sig = {"a": rng.standard_normal(2500) * 1e3, "v": rng.standard_normal((2500, 3)),
           "odd, name": np.full(2500, np.nan)}
    monkeypatch.setattr(shortest, "library", lambda: None)
    results.write_csv(tmp_path / "repr.csv", t, sig)
    monkeypatch.setattr(shortest, "library", lambda: formatter)
    monkeypatch.setattr(shortest, "CHUNK_ROWS", 1000)            # (three chunks, one short)
    results.write_csv(tmp_path / "fast.csv", t, sig)
    assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "repr.csv").read_bytes()
    assert (tmp_path / "fast.csv").read_text().startswith('t,a,v[0],v[1],v[2],"odd, name"\n')

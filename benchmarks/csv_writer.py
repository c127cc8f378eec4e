"""signals.csv's writer (Ryū, engine/output/ryu.py) against the libraries that could write it.

    python benchmarks/csv_writer.py [--rows 300000] [--repeat 5]

Each writer turns the same C-ordered float64 array into CSV rows in a file under a temporary
folder, best of ``--repeat`` in this process:

- ``ryu``: blocksim's writer (engine/output/shortest.py's library, built by ``blocksim cache
  --warm``), the baseline;
- ``arrow``: ``pyarrow.csv.write_csv`` of a table of the columns (building the table
  included), no header;
- ``repr``: the rows joined from Python's ``repr`` in one process (results.py's fallback,
  which splits it over two processes from 100,000 values on);
- ``savetxt_g17``: ``numpy.savetxt(fmt="%.17g")``, which reads back but is not the shortest
  text; ``savetxt_s``: ``numpy.savetxt(fmt="%s")``, numpy's own shortest (Dragon4) per value.

Three arrays: ``run``, 300,000 x 2 of a run's kind (a time grid and a damped sine);
``bits``, 300,000 x 2 doubles of every exponent (random 64-bit patterns, the non-finite
ones replaced); ``paper``, the paper's ``signals.csv`` (diagrams/mrac_master_slave.yaml at
its own dt = 1e-4, 30,001 x 14), run on the compiled engine. For each writer: its time, its
ratio to Ryū's, whether every value reads back to its double (``roundtrip``), whether its
digits are the shortest ones (``digits``: the same significand digits as ``repr``), and
whether its bytes are ``repr``'s, the file's documented format (``bytes``).

Then the fixed cost a command pays once: in a fresh process that has imported numpy and
blocksim's output module (a run has), ``import pyarrow.csv`` against loading Ryū's library
(``shortest.library()``),
best of ``--repeat`` fresh processes each; and what each writer costs a ``blocksim run``
of the paper in all (its write plus its fixed cost).

Ends with ``RESULT key=value ...``.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def best(fn, repeat):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def arrays(rows: int) -> dict[str, np.ndarray]:
    t = np.arange(rows) * 1e-4
    run = np.column_stack([t, np.exp(-0.3 * t) * np.sin(7.0 * t)])
    rng = np.random.default_rng(1)
    bits = rng.integers(0, 2 ** 63, size=(rows, 2), dtype=np.int64)
    bits ^= rng.integers(0, 2, size=(rows, 2), dtype=np.int64) << 63      # both signs
    b = bits.view(np.float64).copy()
    bad = ~np.isfinite(b)
    b[bad] = rng.standard_normal(int(bad.sum()))
    return {"run": np.ascontiguousarray(run), "bits": np.ascontiguousarray(b)}


def paper_array() -> np.ndarray:
    import blocksim
    from blocksim.engine.output import results
    r = blocksim.run(blocksim.load(str(ROOT / "diagrams/mrac_master_slave.yaml")),
                     engine="compiled")
    return np.ascontiguousarray(results.signal_matrix(r.t, r.signals), dtype=np.float64)


def writers(fn_ryu):
    from blocksim.engine.output import results, shortest

    def ryu(data, path):
        with open(path, "wb") as fh:
            shortest.write_rows(fh, data, fn_ryu)

    def arrow(data, path):
        import pyarrow as pa
        import pyarrow.csv as pcsv
        table = pa.table({f"c{i}": data[:, i] for i in range(data.shape[1])})
        pcsv.write_csv(table, path, write_options=pcsv.WriteOptions(include_header=False))

    def repr_join(data, path):
        with open(path, "w", newline="") as fh:
            fh.write(results._rows_text(data))

    def savetxt_g17(data, path):
        np.savetxt(path, data, fmt="%.17g", delimiter=",")

    def savetxt_s(data, path):
        np.savetxt(path, data, fmt="%s", delimiter=",")

    return {"ryu": ryu, "arrow": arrow, "repr": repr_join, "savetxt_g17": savetxt_g17,
            "savetxt_s": savetxt_s}


_NUM = re.compile(r"^(-?)(\d+)(?:\.(\d*))?(?:e([+-]?\d+))?$")


def digits(text: str) -> tuple[str, int] | str:
    """The significand's digits (no leading or trailing zeros) and the decimal exponent of
    the first: ``0.00125`` and ``1.25e-03`` both give ("125", -3)."""
    m = _NUM.match(text.strip())
    if not m:
        return text.strip()                      # inf, nan, -inf
    sign, ip, fp, ex = m.groups()
    fp = fp or ""
    ds = (ip + fp).lstrip("0")
    lead = len(ip + fp) - len((ip + fp).lstrip("0"))
    e = int(ex or 0) + len(ip) - 1 - lead
    ds = ds.rstrip("0") or "0"
    return (sign + ds, e if ds != "0" else 0)


def check(data: np.ndarray, path: str, reference: bytes) -> dict[str, int]:
    raw = open(path, "rb").read()
    cells = [c for line in raw.decode().splitlines() for c in line.split(",")]
    ref = [c for line in reference.decode().splitlines() for c in line.split(",")]
    flat = data.ravel()
    back = np.array([float(c) for c in cells])
    same_values = back.shape == flat.shape and bool(
        np.all((back == flat) | (np.isnan(back) & np.isnan(flat)))
        and np.array_equal(np.signbit(back), np.signbit(flat)))
    same_digits = len(cells) == len(ref) and all(digits(a) == digits(b)
                                                 for a, b in zip(cells, ref))
    return {"roundtrip": int(same_values), "digits": int(same_digits),
            "bytes": int(raw == reference)}


def fresh_import(stmt: str, repeat: int) -> float:
    code = ("import time, numpy, blocksim.engine.output.results\n"
            "t0 = time.perf_counter()\n"
            f"{stmt}\n"
            "print(time.perf_counter() - t0)\n")
    ts = []
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        ts.append(float(out.stdout.strip().splitlines()[-1]))
    return min(ts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=300_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-paper", action="store_true", help="skip the paper's signals.csv")
    args = ap.parse_args()

    from blocksim.engine.output import results, shortest
    fn = shortest.library()
    if fn is None:
        sys.exit("Ryū's library is not built: run `blocksim cache --warm` first")
    try:
        import pyarrow  # noqa: F401
        have_arrow = True
    except ImportError:
        have_arrow = False
        print("pyarrow is not installed (pip install 'blocksim[study]'): its rows are nan")

    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    data = arrays(args.rows)
    if not args.no_paper:
        data["paper"] = paper_array()
    ws = writers(fn)
    res: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, arr in data.items():
            reference = results._rows_text(arr).encode()
            n = arr.size
            print(f"\n{name}: {arr.shape[0]:,} x {arr.shape[1]} doubles ({n:,} values)")
            base = None
            for wname, w in ws.items():
                if wname == "arrow" and not have_arrow:
                    res[f"{name}_{wname}_s"] = float("nan")
                    continue
                path = os.path.join(tmp, f"{name}.{wname}.csv")
                s = best(lambda: w(arr, path), args.repeat if wname in ("ryu", "arrow") else
                         max(1, args.repeat // 2))
                ok = check(arr, path, reference)
                base = s if wname == "ryu" else base
                res[f"{name}_{wname}_s"] = s
                res[f"{name}_{wname}_over_ryu"] = s / base
                for k, v in ok.items():
                    res[f"{name}_{wname}_{k}"] = v
                print(f"  {wname:12s} {s * 1e3:9.1f} ms  {s / base:6.2f}x Ryū   "
                      f"{s / n * 1e9:7.1f} ns a value   read back {'yes' if ok['roundtrip'] else 'NO'}"
                      f", shortest digits {'yes' if ok['digits'] else 'no'}"
                      f", repr's bytes {'yes' if ok['bytes'] else 'no'}")
    print("\nfixed cost in a fresh process that has imported numpy and blocksim's output, best of "
          f"{args.repeat} processes:")
    ryu_load = fresh_import("from blocksim.engine.output import shortest\n"
                            "assert shortest.library() is not None", args.repeat)
    res["ryu_load_s"] = ryu_load
    print(f"  Ryū's library loaded  {ryu_load * 1e3:7.1f} ms")
    if have_arrow:
        arrow_import = fresh_import("import pyarrow, pyarrow.csv", args.repeat)
        res["arrow_import_s"] = arrow_import
        res["arrow_import_over_ryu_load"] = arrow_import / ryu_load
        print(f"  import pyarrow.csv    {arrow_import * 1e3:7.1f} ms")
        if "paper" in data:
            total_ryu = ryu_load + res["paper_ryu_s"]
            total_arrow = arrow_import + res["paper_arrow_s"]
            res["paper_total_ryu_s"] = total_ryu
            res["paper_total_arrow_s"] = total_arrow
            res["paper_total_arrow_over_ryu"] = total_arrow / total_ryu
            print(f"\nthe paper's signals.csv in a fresh `blocksim run`: Ryū {total_ryu * 1e3:.1f} ms"
                  f" (load + write), pyarrow {total_arrow * 1e3:.1f} ms (import + write): "
                  f"{total_arrow / total_ryu:.2f}x")
    res["load"] = os.getloadavg()[0]
    print("\nRESULT " + " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                 for k, v in res.items()))


if __name__ == "__main__":
    main()

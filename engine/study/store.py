"""A study's output directory: what was asked, what has finished, and the table of runs.

::

    DIR/study.json       the definition (and its hash), the diagram, the run count
    DIR/runs.jsonl       the journal: one line per finished run, appended and flushed as each
                         run ends (the record resuming trusts; a torn last line is ignored)
    DIR/runs.parquet     the table, one row per finished run (rewritten atomically: a
    DIR/runs.csv         temporary file renamed over the old one), and its CSV copy
    DIR/signals/run_000042.npz   each run's (decimated) signals, with --keep-signals

A run is *finished* when it has a row with status ``ok`` or ``failed``: a failure of the
diagram is a result, and is not retried unless asked (``--retry-failed``).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from blocksim.engine.study.design import Study, StudyError

FINISHED = ("ok", "failed")


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else repr(v)
    return v


class Store:
    def __init__(self, out_dir: str | os.PathLike, study: Study):
        self.dir = Path(out_dir)
        self.study = study
        self.params = list(study.params)
        self.metrics = [m for m, _ in study.metrics]
        self.rows: dict[int, dict[str, Any]] = {}
        self._journal = None
        self._lock = None

    # -- opening ---------------------------------------------------------------------------
    def open(self, overwrite: bool = False, retry_failed: bool = False) -> None:
        """Create the directory, or take up the finished runs of the same study in it. The
        directory is locked until :meth:`close` (``.blocksim.lock``, an ``flock``, as a
        ``blocksim run``'s ``--out``): a second study or run into it stops at once."""
        if self.dir.exists() and not self.dir.is_dir():
            raise StudyError(f"--out {self.dir}: is a file, not a folder")
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StudyError(f"--out {self.dir}: cannot write there: "
                             f"{exc.strerror or exc}") from None
        self._lock = _lock(self.dir)
        try:
            self._open(overwrite, retry_failed)
        except BaseException:
            self.close()
            raise

    def _open(self, overwrite: bool, retry_failed: bool) -> None:
        info_path = self.dir / "study.json"
        definition = self.study.definition()
        key = self.study.hash()
        if info_path.exists() and not overwrite:
            try:
                old = json.loads(info_path.read_text())
            except (OSError, ValueError):
                old = {}
            if old.get("hash") != key:
                diff = sorted(k for k in set(definition) | set(old.get("definition", {}))
                              if definition.get(k) != old.get("definition", {}).get(k))
                raise StudyError(
                    f"{self.dir} holds the results of another study (different "
                    f"{', '.join(diff) or 'definition'}); choose another --out, or pass "
                    "--overwrite to discard them")
            self._load_journal(retry_failed)
        else:
            for name in ("runs.jsonl", "runs.parquet", "runs.csv"):
                (self.dir / name).unlink(missing_ok=True)
            sig = self.dir / "signals"
            if sig.is_dir():
                for f in sig.glob("run_*.npz"):
                    f.unlink()
        info = {"hash": key, "definition": definition,
                "diagram": os.path.abspath(self.study.diagram), "n_runs": self.study.n_runs,
                "parameters": self.params, "metrics": self.metrics,
                "title": self.study.title or self._diagram_title() or self.study.name}
        tmp = info_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(info, indent=2) + "\n")
        os.replace(tmp, info_path)
        self._journal = open(self.dir / "runs.jsonl", "a", encoding="utf-8")

    def _diagram_title(self) -> str:
        """The diagram's own title (a study without one is titled as its diagram is)."""
        try:
            return str(self.study.load_diagram().title or "")
        except Exception:          # (the study was checked before; a title is not worth failing)
            return ""

    def _load_journal(self, retry_failed: bool) -> None:
        path = self.dir / "runs.jsonl"
        if not path.exists():
            return
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
        good = []
        for line in lines:
            try:
                row = json.loads(line)
                int(row["run"])
            except (ValueError, KeyError, TypeError):
                continue                       # a line torn by a kill: that run reruns
            if row.get("status") not in FINISHED:
                continue
            if retry_failed and row["status"] == "failed":
                continue
            self.rows[int(row["run"])] = row
            good.append(line)
        # rewrite the journal without torn or dropped lines (atomically)
        tmp = path.with_suffix(".jsonl.tmp")
        tmp.write_text("".join(g + "\n" for g in good))
        os.replace(tmp, path)

    # -- recording -------------------------------------------------------------------------
    def finished(self) -> set[int]:
        return set(self.rows)

    def add(self, result: dict[str, Any]) -> dict[str, Any]:
        """Record a finished run (journal first, flushed), return its table row."""
        row: dict[str, Any] = {"run": int(result["run"])}
        if self.study.dists:
            row["sample"] = int(result["run"]) % self.study.samples
        row.update({p: float(result["params"][p]) for p in self.params})
        row.update({m: _clean(float(result["metrics"][m])) for m in self.metrics})
        row.update(status=result["status"], error=result["error"],
                   wall_time=float(result["wall_time"]),
                   compile_time=float(result["compile_time"]), t_end=_clean(result["t_end"]),
                   engine=str(result.get("engine", "")))
        if "signals" in result:
            from blocksim.engine.output.results import write_npz
            sig_dir = self.dir / "signals"
            sig_dir.mkdir(exist_ok=True)
            width = max(6, len(str(self.study.n_runs - 1)))
            path = sig_dir / f"run_{row['run']:0{width}d}.npz"
            tmp = path.with_name(path.stem + ".tmp.npz")
            write_npz(tmp, *result["signals"])
            os.replace(tmp, path)
        self._journal.write(json.dumps(row) + "\n")
        self._journal.flush()
        self.rows[row["run"]] = row
        return row

    # -- the table -------------------------------------------------------------------------
    def frame(self):
        import pandas as pd
        cols = ["run"] + (["sample"] if self.study.dists else []) + self.params + \
            self.metrics + ["status", "error", "wall_time", "compile_time", "t_end", "engine"]
        rows = [self.rows[k] for k in sorted(self.rows)]
        df = pd.DataFrame(rows, columns=cols)
        for c in self.metrics + ["t_end"]:
            df[c] = pd.to_numeric(df[c].replace({"inf": math.inf, "-inf": -math.inf}),
                                  errors="coerce").astype(float)
        for c in self.params + ["wall_time", "compile_time"]:
            df[c] = df[c].astype(float)
        df["run"] = df["run"].astype("int64")
        if "sample" in df:
            df["sample"] = df["sample"].astype("int64")
        df["status"] = df["status"].astype(str)
        df["error"] = df["error"].astype("string")
        return df

    def write_table(self) -> None:
        """runs.parquet and runs.csv, each written to a temporary file and renamed."""
        df = self.frame()
        pq, csv = self.dir / "runs.parquet", self.dir / "runs.csv"
        tmp = pq.with_suffix(".parquet.tmp")
        df.to_parquet(tmp, index=False)
        os.replace(tmp, pq)
        tmp = csv.with_suffix(".csv.tmp")
        df.to_csv(tmp, index=False, float_format="%.17g")
        os.replace(tmp, csv)

    def verify(self) -> None:
        """That the directory still holds this study and the table all its finished runs
        (what the summary line then reports), else :class:`StudyError`."""
        try:
            info = json.loads((self.dir / "study.json").read_text())
        except (OSError, ValueError):
            info = {}
        if info.get("hash") != self.study.hash():
            raise StudyError(f"{self.dir}: study.json no longer holds this study (another "
                             "one wrote there meanwhile); run it again into its own --out")

    def close(self) -> None:
        if self._journal is not None:
            self._journal.close()
            self._journal = None
        if self._lock is not None:
            self._lock.close()             # (the lock with it)
            self._lock = None


def _lock(d: Path):
    """The exclusive lock of an output directory (``.blocksim.lock``), held by the returned
    file; StudyError when another blocksim study or run holds it."""
    try:
        import fcntl
    except ImportError:              # (no flock: no lock, as for a run)
        return None
    try:
        fh = open(d / ".blocksim.lock", "w")
    except OSError as exc:
        raise StudyError(f"--out {d}: cannot write there: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise StudyError(f"--out {d}: another blocksim study or run is writing there; wait "
                         "for it (the same command then resumes what it finished) or choose "
                         "another --out") from None
    return fh


def read_runs(out_dir: str | os.PathLike):
    """The runs table of a study directory, and its ``study.json``."""
    import pandas as pd
    d = Path(out_dir)
    pq = d / "runs.parquet"
    if not pq.exists():
        raise StudyError(f"{d}: no runs.parquet (not a study directory, or no run finished)")
    info = {}
    if (d / "study.json").exists():
        info = json.loads((d / "study.json").read_text())
    return pd.read_parquet(pq), info


__all__ = ["Store", "read_runs", "FINISHED"]

"""A study's output folder (engine/study/store.py) as the page shows it: its parameters,
metrics and runs, read again whenever the study writes (a sweep that is still running
appends a journal line per finished run, which the page shows as it comes).

The rows come from ``runs.jsonl`` (the journal: every finished run, the last line of a run
standing), else from ``runs.parquet``; the page groups, averages and plots them (a metric
against one parameter, or a heat map over two).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

from blocksim.engine.study.design import StudyError


def is_study(path) -> bool:
    return Path(path).is_dir() and (Path(path) / "study.json").is_file()


def _num(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else repr(v)
    return v


class StudyView:
    """A study folder open in the page."""

    def __init__(self, folder: str):
        self.dir = Path(folder).resolve()
        self.shown = folder

    def files(self) -> set[str]:
        return {str(self.dir / n) for n in ("study.json", "runs.jsonl", "runs.parquet")}

    def rows(self) -> list[dict]:
        journal = self.dir / "runs.jsonl"
        rows: dict[int, dict] = {}
        if journal.exists():
            for line in journal.read_text(encoding="utf-8").splitlines():
                try:
                    row = json.loads(line)
                    rows[int(row["run"])] = row
                except (ValueError, KeyError, TypeError):
                    continue            # (a line being written, or torn by a kill)
        elif (self.dir / "runs.parquet").exists():
            from blocksim.engine.study.store import read_runs
            df, _ = read_runs(self.dir)
            for row in df.to_dict("records"):
                rows[int(row["run"])] = row
        return [rows[k] for k in sorted(rows)]

    def load(self) -> dict:
        """The ``study`` message (or an ``error`` one naming the folder)."""
        try:
            info = json.loads((self.dir / "study.json").read_text(encoding="utf-8"))
            rows = self.rows()
        except (OSError, ValueError, StudyError) as exc:
            return {"type": "error", "during": "load",
                    "problems": [{"file": self.shown, "line": None, "block": None,
                                  "port": None, "message": str(exc),
                                  "text": f"{self.shown}: {exc}"}]}
        params = list(info.get("parameters") or [])
        metrics = list(info.get("metrics") or [])
        definition = info.get("definition") or {}
        cols = ["run"] + params + metrics + ["status", "error", "wall_time"]
        table = {c: [_num(r.get(c)) for r in rows] for c in cols}
        for c in params + metrics + ["wall_time"]:     # numbers (the journal keeps inf as text)
            table[c] = [float(v) if isinstance(v, str) and v in ("inf", "-inf") else v
                        for v in table[c]]
            table[c] = [_num(v) for v in table[c]]
        return {"type": "study", "kind": "study", "file": self.shown,
                "title": info.get("title") or self.dir.name,
                "diagram": os.path.relpath(info["diagram"]) if info.get("diagram") else None,
                "n_runs": info.get("n_runs"), "parameters": params, "metrics": metrics,
                "grid": list((definition.get("grid") or {}).keys()),
                "random": list((definition.get("dists") or {}).keys()),
                "metric_texts": dict(definition.get("metrics") or {}),
                "table": table, "finished": len(rows)}


__all__ = ["StudyView", "is_study"]

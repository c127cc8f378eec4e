"""Running a study: check it, ship it, execute the missing runs, keep the table current.

``run_study`` is the whole of ``blocksim sweep`` without the argument parsing:

1. check the study (names, metrics) by compiling the base diagram once in this process:
   every definition problem is reported before a worker starts;
2. open the output directory: a directory holding the same study (same hash) is resumed,
   its finished runs skipped;
3. ship the study to the backend once and keep ``backend.slots`` chunks of runs in flight
   (:func:`chunk_size`: about half a second of work each, one run each until a run's time
   is known); each finished run is appended to the journal at once, the table rewritten
   at most every ``table_every`` seconds (less often when rewriting it would take more
   than ~5 % of the time) and at the end;
4. on Ctrl-C (``KeyboardInterrupt``), stop the workers, write the table of the finished runs
   and return with ``interrupted`` set: the directory is consistent and the same command
   resumes it.
"""
from __future__ import annotations

import itertools
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

from blocksim.engine.study.design import Study
from blocksim.engine.study.store import Store
from blocksim.engine.study.worker import Payload, pack


@dataclass
class Report:
    """What one ``run_study`` call did."""

    out_dir: str
    n_runs: int                  # in the study
    skipped: int = 0             # finished before (resumed)
    executed: int = 0            # finished by this call
    failed: int = 0              # of those executed
    interrupted: bool = False
    startup_time: float = 0.0    # starting the backend and shipping the study
    loop_time: float = 0.0       # from the first submission to the last result
    wall_time: float = 0.0
    backend: str = ""
    table: object = None         # the runs table (pandas DataFrame)
    executed_runs: list = field(default_factory=list)

    @property
    def missing(self) -> int:
        return self.n_runs - self.skipped - self.executed


class ProgressBar:
    """``[#####.....] 12/60 runs, 1 failed, 0:42 elapsed, ~1:10 left`` on stderr, on a TTY."""

    def __init__(self, total: int, done: int, stream=None, width: int = 28):
        self.stream = stream or sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total, self.done0, self.width = total, done, width
        self.t0 = time.monotonic()
        self.last = 0.0
        self.shown = False

    def __call__(self, done: int, failed: int, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        el = now - self.t0
        new = done - self.done0
        left = (self.total - done) * el / new if new else None
        frac = done / self.total if self.total else 1.0
        n = int(round(frac * self.width))
        msg = (f"\r[{'#' * n}{'.' * (self.width - n)}] {done}/{self.total} runs, {failed} "
               f"failed, {_hms(el)} elapsed" + (f", ~{_hms(left)} left" if left is not None
                                                 else ""))
        self.stream.write(msg.ljust(getattr(self, "_len", 0)))
        self._len = len(msg)
        self.stream.flush()
        self.shown = True

    def clear(self) -> None:
        if self.shown:
            self.stream.write("\r" + " " * getattr(self, "_len", 80) + "\r")
            self.stream.flush()
            self.shown = False


def _hms(s: float) -> str:
    s = int(round(s))
    h, r = divmod(s, 3600)
    m, s = divmod(r, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def prepare(study: Study, engine: str = "auto", batch: bool = True):
    """Check the study and compile its base diagram once; returns (model, payload). The
    payload's diagram records only the signals the metrics read (all of them with kept
    signals), and has no figures: a run records nothing it does not use."""
    from blocksim.engine.compile.model import compile_diagram
    from blocksim.engine.study.metrics import check_metrics, for_metrics
    from blocksim.engine.simulate import check_engine
    study.check()
    model = compile_diagram(study.load_diagram())
    check_metrics(study.metrics, model)
    check_engine(model, engine)         # (a scipy method on the compiled engine: refused)
    diagram = study.load_diagram()
    if not study.keep_signals:
        diagram = for_metrics(diagram, study.metrics)
    payload = Payload(study.hash(), diagram, tuple(study.metrics), study.keep_signals,
                      study.every, engine, tuple(study.params), batch)
    return model, payload


#: a chunk of runs (one task) aims at this much work on its worker, and holds at most
#: CHUNK_MAX runs; the first chunks hold one run each, until a run's time is known
CHUNK_SECONDS = 0.5
CHUNK_MAX = 256


def chunk_size(mean_run: float | None, left: int, workers: int) -> int:
    """Runs per task: about CHUNK_SECONDS of work, and never so many that the last chunks
    leave workers idle (at most a quarter of each worker's share of what is left)."""
    if not mean_run or mean_run <= 0:
        return 1
    n = int(CHUNK_SECONDS / mean_run)
    return max(1, min(CHUNK_MAX, n, left // (4 * max(1, workers))))


def run_study(study: Study, out_dir, backend=None, *, overwrite: bool = False,
              retry_failed: bool = False, progress: Callable[[int, int], None] | None = None,
              only=None, table_every: float = 2.0, engine: str = "auto",
              batch: bool = True) -> Report:
    """Run the study's missing runs into ``out_dir`` (see the module docstring).

    ``backend``: from :mod:`engine.study.backends` (default: a process per local core);
    ``progress(done, failed)`` is called after each finished run (default: the TTY bar);
    ``only``: run indices to consider (the others are left for later);
    ``engine``: as ``blocksim run --engine`` (``auto``: compiled when the runs are long
    enough, one compiled module shared by every run);
    ``batch``: runs of one structure rebound and run as rows in one compiled call
    (engine/study/batched.py; off: each run compiled and run alone, as before).
    """
    from blocksim.engine.study.backends import make_backend

    wall0 = time.perf_counter()
    _, payload = prepare(study, engine, batch)
    backend = backend if backend is not None else make_backend()
    store = Store(out_dir, study)
    store.open(overwrite=overwrite, retry_failed=retry_failed)
    done = store.finished()
    rep = Report(str(out_dir), study.n_runs, skipped=len(done), backend=backend.describe())
    wanted = range(study.n_runs) if only is None else sorted(set(only))
    # (the runs left, made as they are submitted: a study of millions of runs holds no
    # list of them)
    n_todo = len(wanted) - sum(1 for i in done if i in wanted) if only is None else \
        sum(1 for i in wanted if i not in done)
    todo = (i for i in wanted if i not in done)
    bar = None
    if progress is None:
        bar = ProgressBar(study.n_runs, len(done))
        progress = bar
    n_failed = sum(1 for r in store.rows.values() if r["status"] == "failed")
    started = False
    aborted = True
    last_table = time.monotonic()
    try:
        if n_todo:
            t0 = time.perf_counter()
            backend.start(pack(payload))
            started = True
            rep.startup_time = time.perf_counter() - t0
            rep.backend = backend.describe()
            t1 = time.perf_counter()
            left = [n_todo]                     # runs not submitted yet
            in_flight = 0
            timed = [0.0, 0]                    # the finished runs' wall time, and count

            def submit_next() -> bool:
                if not left[0]:
                    return False
                mean = timed[0] / timed[1] if timed[1] else None
                n = chunk_size(mean, left[0], backend.workers)
                chunk = list(itertools.islice(todo, n))
                left[0] -= len(chunk)
                backend.submit([(i, study.run_params(i)) for i in chunk])
                return True

            while in_flight < backend.slots and submit_next():
                in_flight += 1
            while in_flight:
                for res in backend.wait():
                    in_flight -= 1
                    for row in res:
                        if row["status"] == "interrupted":   # Ctrl-C reached the run itself
                            raise KeyboardInterrupt
                        store.add(row)
                        rep.executed += 1
                        rep.executed_runs.append(row["run"])
                        timed[0] += float(row.get("wall_time") or 0.0)
                        timed[1] += 1
                        if row["status"] == "failed":
                            rep.failed += 1
                            n_failed += 1
                        progress(len(store.rows), n_failed)
                    if submit_next():
                        in_flight += 1
                if time.monotonic() - last_table > table_every:
                    t_tab = time.monotonic()
                    store.write_table()
                    last_table = time.monotonic()
                    # (the table grows with the runs: rewriting it takes at most ~5 % of
                    # the sweep's time, whatever the interval asked)
                    table_every = max(table_every, 20 * (last_table - t_tab))
            rep.loop_time = time.perf_counter() - t1
        aborted = False
    except KeyboardInterrupt:
        rep.interrupted = True
    finally:
        if bar is not None:
            bar.clear()
        try:
            if started:
                backend.close(abort=aborted)
        finally:
            try:
                store.write_table()
                if not aborted or rep.interrupted:
                    store.verify()      # (the summary line reports a table of this study)
            finally:
                store.close()
    rep.table = store.frame()
    rep.wall_time = time.perf_counter() - wall0
    return rep


__all__ = ["run_study", "prepare", "chunk_size", "Report", "ProgressBar"]

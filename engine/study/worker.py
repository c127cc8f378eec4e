"""One run of a study, as executed on a worker (a pool process, a Dask worker, or in-process).

The study is shipped to each worker once, as a :class:`Payload` (the base :class:`Diagram`
with its ``--set`` overrides applied, the metric texts and what to keep), pickled to bytes;
a task is a chunk of ``(run index, varied parameters)``. The worker keeps the unpickled
payload, keyed by the study's hash, and never re-reads the YAML file. Runs of a structure
it has compiled are rebound and run as rows (engine/study/batched.py); any other run is
compiled from the diagram (the last few compiled models are cached) and run alone.
"""
from __future__ import annotations

import os
import pickle
import signal
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

#: compiled models kept per worker (a sweep rarely repeats a parameter set; retries do)
CACHE_SIZE = 4


@dataclass(frozen=True)
class Payload:
    key: str                                   # the study's hash
    diagram: Any                               # engine.diagram.Diagram (base overrides applied)
    metrics: tuple[tuple[str, str], ...]
    keep_signals: bool
    every: float | None
    #: the engine of every run (``blocksim run --engine``); not part of the study's hash:
    #: both engines give the same results to their stated tolerance
    engine: str = "auto"
    #: the varied context names (a run's parameters); with ``batch``, runs of one structure
    #: are rebound and run as rows (engine/study/batched.py), else each is compiled and run
    varied: tuple[str, ...] = ()
    batch: bool = True


class _WorkerState:
    def __init__(self, payload: Payload):
        self.p = payload
        self.models: OrderedDict = OrderedDict()
        self._batcher = None              # engine.study.batched.Batcher, made on first use
        self._no_batcher = not (payload.batch and payload.varied and
                                payload.engine != "interpreted")

    def batcher(self):
        """The worker's rebinding and groups, or None (a diagram that is not rebound: every
        run is compiled)."""
        if self._batcher is None and not self._no_batcher:
            from blocksim.engine.compile.rebind import Unbindable
            from blocksim.engine.study.batched import Batcher
            try:
                base, _ = self.model({})
                self._batcher = Batcher(self.p, base, self.p.varied)
            except (Unbindable, Exception):   # (the base diagram alone fails: runs say why)
                self._no_batcher = True
        return self._batcher

    def model(self, params: dict[str, float]):
        from blocksim.engine.compile.model import compile_diagram
        key = tuple(sorted(params.items()))
        m = self.models.get(key)
        if m is not None:
            self.models.move_to_end(key)
            return m, 0.0
        t0 = time.perf_counter()
        m = compile_diagram(self.p.diagram.with_overrides(params) if params else self.p.diagram)
        dt = time.perf_counter() - t0
        self.models[key] = m
        while len(self.models) > CACHE_SIZE:
            self.models.popitem(last=False)
        return m, dt


@dataclass(frozen=True)
class Packed:
    """A payload as shipped: the study's hash and the pickled :class:`Payload`."""

    key: str
    blob: bytes


_STATES: dict[str, _WorkerState] = {}


def _state(payload: Packed | None) -> _WorkerState:
    if payload is None:
        if len(_STATES) != 1:
            raise RuntimeError("no study installed on this worker")
        return next(iter(_STATES.values()))
    st = _STATES.get(payload.key)
    if st is None:
        _STATES.clear()                            # one study at a time per worker
        st = _STATES[payload.key] = _WorkerState(pickle.loads(payload.blob))
    return st


def init_pool(payload: Packed, sweep_pid: int | None = None) -> None:
    """Process-pool initializer: install the study; leave Ctrl-C to the parent process, and
    end this worker when the sweep's process is gone (a sweep killed with SIGKILL leaves no
    worker computing: the pool's forkserver, the workers' parent, outlives it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sweep_pid is not None:
        threading.Thread(target=_end_with, args=(sweep_pid,), daemon=True,
                         name="blocksim-sweep-watch").start()
    warm_up(payload)


def _end_with(pid: int, every: float = 0.5) -> None:
    while True:
        time.sleep(every)
        try:
            os.kill(pid, 0)           # (signal 0: is it there?)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:       # (a pid taken by another user's process: gone too)
            os._exit(1)
        try:
            with open(f"/proc/{pid}/stat") as fh:
                if fh.read().rsplit(")", 1)[-1].split()[0] == "Z":
                    os._exit(1)       # (a zombie: ended, not yet reaped)
        except OSError:
            pass


def warm_up(payload: Packed) -> float:
    """Install the study and compile its base diagram once: the imports and first-use costs
    of a fresh worker (~0.5 s) are paid at start-up, not by its first run. Returns the pid."""
    from blocksim.engine.simulate import simulate
    st = _state(payload)
    try:
        m, _ = st.model({})
        # a run of one step's length loads the structure's compiled code (~0.5 s a process)
        # now, at start-up, rather than in the worker's first run
        s = m.solver
        simulate(m, final_time=float(s["start_time"]) + 1e-9 * max(
            1.0, float(s["final_time"]) - float(s["start_time"])),
            engine="compiled" if st.p.engine == "auto" else st.p.engine)
        b = st.batcher()
        if b is not None:           # the base structure's group: its module and run arrays
            b.warm_up()
    except Exception:       # a base diagram that does not compile alone: runs will say why
        pass
    return os.getpid()


def pack(payload: Payload) -> Packed:
    # (a worker keeps one state per key: the same study on the other engine is another one)
    return Packed(f"{payload.key}:{payload.engine}",
                  pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))


def run_tasks(tasks: list[tuple[int, dict[str, float]]], payload=None) -> list[dict[str, Any]]:
    """A chunk of runs: rebound and run as rows of their structures where the rebinding
    takes them (engine/study/batched.py), each compiled and run by :func:`run_task`
    otherwise. One row per run."""
    st = _state(payload)
    b = st.batcher()
    if b is None:
        return [run_task(t, payload) for t in tasks]
    return b.run(list(tasks), run_task)


def run_task(task: tuple[int, dict[str, float]], payload=None) -> dict[str, Any]:
    """Compile (or reuse), simulate, evaluate the metrics. Never raises for a bad run: the
    row says ``status: failed`` and ``error``; ``interrupted`` when Ctrl-C stopped it."""
    from blocksim.engine.errors import BlocksimError, DiagramError
    from blocksim.engine.simulate import simulate
    from blocksim.engine.study.metrics import MetricError, decimate, evaluate_metric

    index, params = task
    st = _state(payload)
    p = st.p
    wall0 = time.perf_counter()
    row: dict[str, Any] = {"run": index, "status": "ok", "error": None, "compile_time": 0.0,
                           "t_end": float("nan"), "engine": ""}
    metrics = {name: float("nan") for name, _ in p.metrics}
    signals = None
    try:
        model, row["compile_time"] = st.model(params)
        # auto: long runs on the compiled engine; parameters are data, so every run of the
        # study reuses one compiled module (from the disk cache in each worker process)
        res = simulate(model, engine=p.engine)
        row["t_end"] = float(res.t_end)
        row["engine"] = str(res.solver.get("engine", ""))
        if res.status == "interrupted":
            row["status"] = "interrupted"
        elif res.error is not None:
            row["status"], row["error"] = "failed", str(res.error)
        else:
            for name, text in p.metrics:
                metrics[name] = evaluate_metric(name, text, res.t, res.signals, model.context)
        if p.keep_signals and row["status"] != "interrupted":
            signals = decimate(res.t, res.signals, p.every)
    except DiagramError as exc:                   # a parameter value the diagram rejects
        row["status"], row["error"] = "failed", "; ".join(str(q) for q in exc.problems)
    except (MetricError, BlocksimError) as exc:
        row["status"], row["error"] = "failed", str(exc)
    except KeyboardInterrupt:
        row["status"] = "interrupted"
    except Exception as exc:                      # a bug in a block: still only this run
        row["status"], row["error"] = "failed", f"{type(exc).__name__}: {exc}"
    row["wall_time"] = time.perf_counter() - wall0
    row["metrics"] = metrics
    row["params"] = params
    if signals is not None:
        row["signals"] = (np.asarray(signals[0]), {k: np.asarray(v)
                                                   for k, v in signals[1].items()})
    return row


__all__ = ["Payload", "Packed", "run_task", "run_tasks", "init_pool", "pack"]

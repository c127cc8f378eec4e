"""Where the runs execute: in this process, a local process pool, or a Dask cluster.

Every backend has the same small protocol, driven by :func:`engine.study.runner.run_study`:
``start(payload)`` ships the study to the workers once; ``submit(task)`` queues a chunk of
runs (a list of ``(index, parameters)``); ``wait()`` blocks until at least one chunk has
finished and returns the finished chunks (each the list of its runs' rows);
``close(abort)`` releases the workers (with ``abort``, at once: running tasks are killed).
The runner keeps only ``slots`` chunks in flight, so Ctrl-C loses at most those, and a study
of 100,000 runs never holds 100,000 futures.
"""
from __future__ import annotations

import os
from collections import deque


def local_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SerialBackend:
    """Run by run in this process (``--workers 1``): no start-up cost, nothing shipped."""

    name = "serial"

    def __init__(self):
        self.workers = 1
        self.slots = 1
        self._q: deque = deque()
        self._payload = None

    def describe(self) -> str:
        return "in this process"

    def start(self, payload) -> None:
        self._payload = payload

    def submit(self, task) -> None:
        self._q.append(task)

    def wait(self) -> list[list[dict]]:
        from blocksim.engine.study.worker import run_tasks
        return [run_tasks(self._q.popleft(), self._payload)]

    def close(self, abort: bool = False) -> None:
        self._q.clear()


class ProcessBackend:
    """A pool of local processes (the default: one per core). The study is shipped once per
    process through the pool's initializer; a task carries only its index and parameters.
    Processes are started by ``forkserver`` (``spawn`` where that is missing), never ``fork``,
    so threads of the parent (a Dask client, a GUI) cannot deadlock them."""

    name = "processes"

    def __init__(self, workers: int | None = None):
        self.workers = max(1, int(workers or local_cores()))
        self.slots = 2 * self.workers
        self._ex = None
        self._futs: set = set()

    def describe(self) -> str:
        return f"{self.workers} local process{'es' if self.workers > 1 else ''}"

    def start(self, payload) -> None:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        from blocksim.engine.study.worker import init_pool
        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        self._ex = ProcessPoolExecutor(self.workers, mp_context=mp.get_context(method),
                                       initializer=init_pool, initargs=(payload, os.getpid()))
        # start every process now (the pool would start them on demand), so that start-up
        # is paid, and measured, here
        for f in [self._ex.submit(os.getpid) for _ in range(self.workers)]:
            f.result()

    def submit(self, task) -> None:
        from blocksim.engine.study.worker import run_tasks
        self._futs.add(self._ex.submit(run_tasks, task))

    def wait(self) -> list[list[dict]]:
        from concurrent.futures import FIRST_COMPLETED, wait
        done, self._futs = wait(self._futs, return_when=FIRST_COMPLETED)
        return [f.result() for f in done]   # a dead worker raises BrokenProcessPool here

    def close(self, abort: bool = False) -> None:
        if self._ex is None:
            return
        if abort:
            for f in self._futs:
                f.cancel()
            # running tasks do not stop on cancel(): end the pool's processes (ours, by pid)
            for proc in list(getattr(self._ex, "_processes", {}).values()):
                try:
                    proc.terminate()
                except Exception:  # pragma: no cover - already gone
                    pass
        self._ex.shutdown(wait=True, cancel_futures=True)
        self._ex = None
        self._futs = set()


class DaskBackend:
    """A Dask cluster: an existing one (``address``, ``tcp://HOST:PORT``) or a LocalCluster
    of ``local_workers`` single-threaded worker processes on the loopback interface.
    The study is scattered to every worker once (``broadcast=True``); tasks refer to it.
    Remote workers need blocksim installed, and the diagram's plugin files at the same path."""

    name = "dask"

    def __init__(self, address: str | None = None, local_workers: int | None = None,
                 processes: bool = True):
        if (address is None) == (local_workers is None):
            raise ValueError("give either a scheduler address or a number of local workers")
        self.address = address
        self.local_workers = local_workers
        self.processes = processes
        self.workers = local_workers or 0
        self.slots = 2 * max(1, self.workers)
        self._cluster = self._client = self._ac = self._payload = None

    def describe(self) -> str:
        if self.address:
            return f"Dask cluster {self.address} ({self.workers} worker threads)"
        return f"Dask LocalCluster of {self.workers} worker" \
               f"{'s' if self.workers > 1 else ''}"

    def start(self, payload) -> None:
        import logging

        from distributed import Client, LocalCluster, as_completed

        from blocksim.engine.study.worker import warm_up
        logging.getLogger("distributed").setLevel(logging.ERROR)
        if self.address:
            self._client = Client(self.address, timeout="20s")
        else:
            self._cluster = LocalCluster(
                n_workers=self.local_workers, threads_per_worker=1,
                processes=self.processes, host="127.0.0.1", dashboard_address=None,
                silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        self.workers = max(1, sum(self._client.nthreads().values()))
        self.slots = 2 * self.workers
        self._payload = self._client.scatter(payload, broadcast=True, hash=False)
        # install the study and warm every worker up now (as the process pool does)
        workers = list(self._client.scheduler_info()["workers"])
        self._client.gather([self._client.submit(warm_up, self._payload, workers=[w],
                                                 pure=False, allow_other_workers=False)
                             for w in workers])
        self._ac = as_completed()

    def submit(self, task) -> None:
        from blocksim.engine.study.worker import run_tasks
        self._ac.add(self._client.submit(run_tasks, task, self._payload, pure=False))

    def wait(self) -> list[list[dict]]:
        first = next(self._ac)
        batch = [first] + list(self._ac.next_batch(block=False))
        return [f.result() for f in batch]

    def close(self, abort: bool = False) -> None:
        try:
            if self._ac is not None and abort:
                for f in list(self._ac.futures):
                    f.cancel()
            if self._client is not None:
                self._client.close()
        finally:
            if self._cluster is not None:
                self._cluster.close()
            self._client = self._cluster = self._ac = None


def make_backend(workers: int | None = None, scheduler: str | None = None,
                 dask_local: int | None = None):
    """The backend the command-line options ask for (default: a process per local core)."""
    if scheduler:
        return DaskBackend(address=scheduler)
    if dask_local:
        return DaskBackend(local_workers=dask_local)
    n = workers or local_cores()
    return SerialBackend() if n == 1 else ProcessBackend(n)


__all__ = ["SerialBackend", "ProcessBackend", "DaskBackend", "make_backend", "local_cores"]

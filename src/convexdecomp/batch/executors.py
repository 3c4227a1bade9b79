"""Where jobs run: a local process pool (default) or a Dask distributed cluster.

Both offer the same three calls, so the batch loop is written once: ``submit`` a function
with its arguments, ``wait_any`` for some of the pending futures, ``outcome`` of one.
A worker that dies (out of memory, killed) surfaces as :class:`WorkerLost` from
``outcome``; the loop then retries that job once.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import os

from ..errors import ParameterError

__all__ = ["WorkerLost", "ProcessPool", "DaskCluster", "open_executor"]


class WorkerLost(RuntimeError):
    """The process running a job went away before returning its result."""


class ProcessPool:
    """A local pool of `workers` processes (concurrent.futures).

    A broken pool is caught as ``cf.BrokenExecutor``, the base of ``BrokenProcessPool``:
    so concurrent.futures.process (and multiprocessing) is loaded when a pool starts, not
    by every command that imports the batch package (start-up budget).
    """

    def __init__(self, workers: int):
        self.workers = workers
        self._pool: cf.ProcessPoolExecutor | None = None

    @property
    def slots(self) -> int:
        return self.workers

    def submit(self, fn, *args):
        if self._pool is not None:
            try:
                future = self._pool.submit(fn, *args)
            except cf.BrokenExecutor:
                # A worker died and no outcome() has collected its lost jobs yet: they
                # come back through outcome() as WorkerLost; new work goes to a new pool.
                self._pool.shutdown(wait=False)
                self._pool = None
        if self._pool is None:
            from ..threads import share_cores

            # Each worker runs the 3D engine on its share of the cores, not all of them.
            self._pool = cf.ProcessPoolExecutor(max_workers=self.workers,
                                                initializer=share_cores,
                                                initargs=(self.workers,))
            future = self._pool.submit(fn, *args)
        future.pool = self._pool  # so that only the pool that broke is replaced
        return future

    def wait_any(self, pending):
        return cf.wait(pending, return_when=cf.FIRST_COMPLETED).done

    def outcome(self, future):
        try:
            return future.result()
        except cf.BrokenExecutor as exc:
            # Every job of a broken pool fails; a fresh pool runs the retries.
            if self._pool is not None and getattr(future, "pool", None) is self._pool:
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = None
            raise WorkerLost("a worker process died (killed, or out of memory)") from exc

    def close(self, cancel: bool = False) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=not cancel, cancel_futures=cancel)
            self._pool = None


class DaskCluster:
    """Jobs on Dask distributed: a scheduler address, or ``"local"`` for a LocalCluster.

    Dask reschedules the tasks of a worker that dies; a task that keeps killing workers
    comes back as ``KilledWorker``, reported here as :class:`WorkerLost`.
    """

    def __init__(self, address: str, workers: int):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ParameterError(
                "--scheduler needs Dask distributed: pip install 'convexdecomp[dask]'"
            ) from None
        self._cluster = None
        if address == "local":
            self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(address, timeout="20s")
            except OSError as exc:
                raise ParameterError(f"--scheduler {address}: cannot reach a Dask scheduler "
                                     f"there ({exc}); check the address and that it runs"
                                     ) from None

    @property
    def slots(self) -> int:
        threads = sum(self._client.nthreads().values())
        return max(threads, 1)

    def submit(self, fn, *args):
        return self._client.submit(fn, *args, pure=False)

    def wait_any(self, pending):
        from distributed import wait

        return wait(list(pending), return_when="FIRST_COMPLETED").done

    def outcome(self, future):
        from distributed import KilledWorker

        try:
            return future.result()
        except KilledWorker as exc:
            raise WorkerLost(f"Dask workers died running it ({exc})") from exc

    def close(self, cancel: bool = False) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def open_executor(workers: int | None, scheduler: str | None):
    """The process pool, or Dask when `scheduler` is given."""
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1:
        raise ParameterError(f"--workers must be at least 1, got {workers}")
    if scheduler:
        return DaskCluster(scheduler, workers)
    return ProcessPool(workers)

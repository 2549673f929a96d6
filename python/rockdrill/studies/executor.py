"""One executor abstraction for sweeps, optimisation and sensitivity: serial, a local process
pool (the default; all cores) or a Dask `distributed` cluster. Each maps a picklable function
over items, yielding results as they finish, or in order (`map`, the form scipy's
differential_evolution takes as `workers`)."""

from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Iterable, Iterator

from ..errors import ParameterError


class SerialExecutor:
    """In this process, one item after another."""

    name = "serial"
    workers = 1

    def as_completed(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, Any]]:
        for i, item in enumerate(items):
            yield i, fn(item)

    def map(self, fn: Callable, items: Iterable) -> list:
        return [fn(x) for x in items]

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class PoolExecutor(SerialExecutor):
    """A local process pool. Workers are forked, so they start with rockdrill imported (the
    Rust core keeps no global state to inherit), unless this process runs other threads (a
    Dask client, say): forking those is unsafe, so the workers then come from a fork server,
    or are spawned where there is none."""

    name = "pool"

    def __init__(self, workers: int | None = None):
        import multiprocessing as mp
        import threading

        self.workers = workers or os.cpu_count() or 1
        methods = mp.get_all_start_methods()
        if "fork" in methods and threading.active_count() == 1:
            ctx = mp.get_context("fork")
        elif "forkserver" in methods:
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(["rockdrill.studies.sweep"])
        else:
            ctx = mp.get_context("spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)

    def as_completed(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, Any]]:
        # keep a bounded number of tasks in flight so that huge studies do not queue everything
        pending: dict = {}
        it = enumerate(items)
        limit = 4 * self.workers
        while True:
            while len(pending) < limit:
                try:
                    i, item = next(it)
                except StopIteration:
                    break
                pending[self._pool.submit(fn, item)] = i
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                yield pending.pop(f), f.result()

    def map(self, fn: Callable, items: Iterable) -> list:
        return list(self._pool.map(fn, list(items)))

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor(SerialExecutor):
    """A Dask `distributed` cluster: an address (tcp://host:port) or an existing Client."""

    name = "dask"

    def __init__(self, scheduler: Any):
        from distributed import Client

        if isinstance(scheduler, str):
            try:
                self._client = Client(scheduler, timeout="10s")
            except OSError as e:
                raise ParameterError("--scheduler", scheduler, f"no Dask scheduler answers there ({e})") from None
            self._own = True
        else:
            self._client, self._own = scheduler, False
        self.workers = max(1, sum(self._client.nthreads().values()))

    def as_completed(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, Any]]:
        from distributed import as_completed

        futures = {}
        for i, item in enumerate(items):
            futures[self._client.submit(fn, item, pure=False)] = i
        for f in as_completed(futures):
            yield futures[f], f.result()

    def map(self, fn: Callable, items: Iterable) -> list:
        futures = self._client.map(fn, list(items), pure=False)
        return self._client.gather(futures)

    def close(self) -> None:
        if self._own:
            self._client.close()


def make_executor(kind: str = "pool", workers: int | None = None, scheduler: str | None = None):
    """`serial`, `pool` (default) or, with a scheduler address, `dask`."""
    if scheduler:
        return DaskExecutor(scheduler)
    if kind == "serial" or workers == 1:
        return SerialExecutor()
    if kind == "pool":
        if workers is not None and workers < 1:
            raise ParameterError("--workers", workers, "must be at least 1")
        return PoolExecutor(workers)
    raise ParameterError("--executor", kind, "must be serial or pool (or give --scheduler for Dask)")

"""One executor abstraction for sweeps, optimisation and sensitivity: serial, a local process
pool (the default; all cores) or a Dask `distributed` cluster. Each maps a picklable function
over items, yielding results as they finish (`as_completed`), or in order (`map`, the form
scipy's differential_evolution takes as `workers`).

Faults lose nothing and hang nothing: an item whose worker process dies (killed, out of memory,
crashed) is handed to `lost(item, reason)`, which gives its result (a study records the design
as failed), and the other items go on; pool workers die with the process that started them; a
Dask cluster without workers for `no_worker_timeout` seconds, or a lost scheduler, ends the study
with a StudyError (the caller keeps what finished)."""

from __future__ import annotations

import itertools
import os
import sys
import time
from collections import deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterable, Iterator

from ..errors import ParameterError, StudyError

Lost = Callable[[Any, str], Any]


def _raise_lost(item: Any, reason: str) -> Any:
    raise StudyError(f"a task was lost: {reason}")


class SerialExecutor:
    """In this process, one item after another."""

    name = "serial"
    workers = 1

    def as_completed(self, fn: Callable, items: Iterable, lost: Lost | None = None) -> Iterator[tuple[int, Any]]:
        for i, item in enumerate(items):
            yield i, fn(item)

    def map(self, fn: Callable, items: Iterable, lost: Lost | None = None) -> list:
        items = list(items)
        out: list = [None] * len(items)
        for i, r in self.as_completed(fn, items, lost):
            out[i] = r
        return out

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# Pool workers end when the process that started them dies (a killed study leaves no worker
# running on, holding the terminal's output open). On Linux the kernel kills them at once
# (PR_SET_PDEATHSIG), even inside a long simulation; elsewhere, and as a second guard, a watchdog
# thread in each worker ends it once its parent has changed (the orphan is re-parented), within
# WATCHDOG_INTERVAL_S. The watchdog needs the interpreter: the core releases it while it
# integrates, so it acts during a run too.
PARENT_DEATH_SIGNAL = True  # tests turn it off to see the watchdog work alone
WATCHDOG_INTERVAL_S = 0.5

MAX_BATCH = 16  # designs per pool task at most: progress and checkpoints stay frequent


def batch_sizes(count: int | None, workers: int) -> Iterator[int]:
    """Items per pool task, task after task (guided self-scheduling): each takes 1/(2 workers) of
    the items not yet handed out, at most MAX_BATCH and at least one. The first tasks share a
    short design's hand-over to a worker and back (pickling its task and row, waking the worker)
    among several designs; the last ones, single designs, let the workers finish within about a
    design of each other, where fixed batches leave one worker idle for up to a batch at the end
    (fixed batches of 4 over 32 designs of measured times: 96 % of the ideal load balance, these
    99.9 %). One by one for an iterator of unknown length."""
    if count is None:
        while True:
            yield 1
    left = count
    while left > 0:
        size = max(1, min(MAX_BATCH, -(-left // (2 * workers))))
        yield size
        left -= size


def _batched(pairs: Iterator, sizes: Iterator[int]) -> Iterator[list]:
    from itertools import islice

    for size in sizes:
        batch = list(islice(pairs, size))
        if not batch:
            return
        yield batch


def _run_batch(fn: Callable, items: list) -> list:
    """A pool task: several items, one after another, in one worker."""
    return [fn(item) for item in items]


def _die_with_parent() -> None:
    """Pool worker initializer: the two guards above."""
    import signal
    import threading

    parent = os.getppid()
    if PARENT_DEATH_SIGNAL and sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the guards were set
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_INTERVAL_S)
        os._exit(1)

    threading.Thread(target=watch, name="rockdrill-parent-watchdog", daemon=True).start()


class PoolExecutor(SerialExecutor):
    """A local process pool. Workers are forked, so they start with rockdrill imported (the
    Rust core keeps no global state to inherit), unless this process runs other threads (a
    Dask client, say): forking those is unsafe, so the workers then come from a fork server,
    or are spawned where there is none.

    Items go to the workers in batches of decreasing size (`batch_sizes`; `batch`: a fixed
    size), so that a pool of short designs is not slower than running them in this process and
    the workers end together.

    A worker that dies breaks a process pool for every task in it; the pool is then restarted
    and the items of the batches that were running are run again one at a time, so that the one
    that kills its worker alone is found and given to `lost`, and the others finish."""

    name = "pool"

    def __init__(self, workers: int | None = None, batch: int | None = None):
        from ..limits import available_cores, check_workers

        self.workers = available_cores() if workers is None else check_workers("--workers", workers)
        self.batch = batch  # items per task; None: `batch_sizes`
        self._pool: ProcessPoolExecutor | None = None  # started for the first items, no larger than they need
        self._size = 0

    def _ensure(self, count: int | None) -> None:
        """A pool of as many workers as the items need, up to `workers` (64 for 2 designs forked
        64 processes): started for the first items, grown for more."""
        size = min(self.workers, count) if count else self.workers
        if self._pool is None or size > self._size:
            if self._pool is not None:
                self._stop()
            self._size = max(size, 1, self._size)
            self._pool = self._start()

    def _start(self) -> ProcessPoolExecutor:
        import multiprocessing as mp
        import threading

        methods = mp.get_all_start_methods()
        if "fork" in methods and threading.active_count() == 1:
            ctx = mp.get_context("fork")
        elif "forkserver" in methods:
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(["rockdrill.studies.sweep"])
        else:
            ctx = mp.get_context("spawn")
        return ProcessPoolExecutor(max_workers=self._size, mp_context=ctx, initializer=_die_with_parent)

    def _restart(self) -> None:
        self._stop()
        self._pool = self._start()

    def as_completed(self, fn: Callable, items: Iterable, lost: Lost | None = None) -> Iterator[tuple[int, Any]]:
        lost = lost or _raise_lost
        try:
            count = len(items)  # type: ignore[arg-type]
        except TypeError:
            count = None
        if count == 0:
            return
        self._ensure(count)
        sizes = itertools.repeat(self.batch) if self.batch else batch_sizes(count, self._size)
        batches = _batched(enumerate(items), sizes)
        suspects: deque = deque()  # items of the batches that were running when a worker died
        pending: dict = {}  # future -> ([(index, item), ...], alone)
        limit = 4 * self._size  # a bounded number in flight: huge studies do not queue everything
        exhausted = False
        while True:
            if suspects:
                if not pending:
                    i, item = suspects.popleft()
                    pending[self._pool.submit(_run_batch, fn, [item])] = ([(i, item)], True)
            else:
                while not exhausted and len(pending) < limit:
                    batch = next(batches, None)
                    if batch is None:
                        exhausted = True
                        break
                    try:
                        pending[self._pool.submit(_run_batch, fn, [item for _, item in batch])] = (batch, False)
                    except BrokenProcessPool:
                        suspects.extend(batch)
                        break
            if not pending and not suspects:
                return
            if not pending:
                self._restart()
                continue
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                batch, alone = pending.pop(f)
                error = f.exception()
                if isinstance(error, BrokenProcessPool):
                    broken = True
                    if alone:
                        i, item = batch[0]
                        yield i, lost(item, "its worker process died running it (killed, out of memory or crashed)")
                    else:
                        suspects.extend(batch)
                elif error is not None:
                    raise error
                else:
                    yield from zip((i for i, _ in batch), f.result())
            if broken:
                rest = list(pending.items())
                pending.clear()
                wait([f for f, _ in rest])
                for f, (batch, _) in rest:
                    if f.exception() is None:
                        yield from zip((i for i, _ in batch), f.result())
                    else:
                        suspects.extend(batch)
                self._restart()

    def _stop(self) -> None:
        """Ends the workers now: a finished study has nothing running, an interrupted one keeps
        what finished, and waiting for long runs to end would make Ctrl-C slow."""
        if self._pool is None:
            return
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        manager = getattr(self._pool, "_executor_manager_thread", None)
        self._pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            if p.is_alive():
                p.terminate()
        for p in processes:
            p.join(5)
        # the pool's manager thread ends once its workers have: left running, it raced the
        # interpreter's exit hook for its wake-up pipe ("Exception ignored ... Bad file descriptor")
        if manager is not None:
            manager.join(5)
        self._pool = None

    def close(self) -> None:
        self._stop()


# Every exchange with a Dask scheduler has a time limit: the first contact (distributed waits for
# a handshake without one, so a listener that never answers hung a study), each question asked
# during the study, and each result fetched.
CONNECT_TIMEOUT_S = 10.0
RESULT_TIMEOUT_S = 120.0


def _worker_count(client) -> int:
    return sum(client.nthreads(callback_timeout=CONNECT_TIMEOUT_S).values())


def _probe(address: str, timeout: float | None = None) -> None:
    """Raises unless a Dask scheduler answers at `address` within `timeout` s (default
    CONNECT_TIMEOUT_S): the connection, the handshake and its identity, together bounded."""
    import asyncio

    from distributed.comm import connect

    timeout = CONNECT_TIMEOUT_S if timeout is None else timeout

    async def ask() -> None:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            reply = await comm.read()
        finally:
            comm.abort()
        kind = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
        if kind != "Scheduler":
            raise ValueError(f"it answers as {kind!r}, not as a Dask scheduler")

    try:
        asyncio.run(asyncio.wait_for(ask(), timeout))
    except asyncio.TimeoutError:
        raise TimeoutError(f"it gave no Dask handshake within {timeout:g} s") from None


class DaskExecutor(SerialExecutor):
    """A Dask `distributed` cluster: an address (tcp://host:port) or an existing Client.

    `no_worker_timeout` (s): a study stops (StudyError) once the cluster has had no worker that
    long; a lost scheduler stops it too. A task whose worker dies more than `allowed-failures`
    times (Dask's KilledWorker) is run once more, since it may only have shared a worker with the
    task that killed it, and given to `lost` if it is killed again."""

    name = "dask"

    def __init__(self, scheduler: Any, no_worker_timeout: float = 60.0):
        import math

        from distributed import Client

        if isinstance(no_worker_timeout, bool) or not isinstance(no_worker_timeout, (int, float)) \
                or not math.isfinite(no_worker_timeout) or no_worker_timeout <= 0:
            raise ParameterError("--no-worker-timeout", no_worker_timeout, "must be a positive number of seconds")
        self.no_worker_timeout = float(no_worker_timeout)
        self.address = scheduler if isinstance(scheduler, str) else getattr(scheduler, "scheduler", None) and scheduler.scheduler.address
        if isinstance(scheduler, str):
            if "://" not in scheduler:
                raise ParameterError("--scheduler", scheduler, "must be a Dask scheduler address, e.g. tcp://127.0.0.1:8786")
            import dask

            try:
                _probe(scheduler)
                with dask.config.set({"distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT_S}s",
                                      "distributed.comm.timeouts.tcp": f"{3 * CONNECT_TIMEOUT_S}s"}):
                    self._client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
            except Exception as e:  # noqa: BLE001 - OSError, TimeoutError, ValueError from the address parser ...
                raise ParameterError("--scheduler", scheduler, f"no Dask scheduler answers there ({type(e).__name__}: "
                                     f"{' '.join(str(e).split())[:120]})") from None
            self._own = True
        else:
            self._client, self._own = scheduler, False
        self.workers = max(1, _worker_count(self._client))

    def _lost_scheduler(self, e: BaseException) -> StudyError:
        return StudyError(f"lost the Dask scheduler at {self.address} ({type(e).__name__}: {' '.join(str(e).split())[:120]})")

    def as_completed(self, fn: Callable, items: Iterable, lost: Lost | None = None) -> Iterator[tuple[int, Any]]:
        from distributed import KilledWorker
        from distributed import wait as dask_wait

        lost = lost or _raise_lost
        try:
            futures = {self._client.submit(fn, item, pure=False): (i, item) for i, item in enumerate(items)}
        except Exception as e:  # noqa: BLE001 - the comm layer raises several kinds
            raise self._lost_scheduler(e) from None
        remaining = set(futures)
        retried: set[int] = set()
        idle_since: float | None = None
        try:
            while remaining:
                try:
                    done = dask_wait(list(remaining), timeout=1.0, return_when="FIRST_COMPLETED").done
                except TimeoutError:
                    done = set()
                for f in done:
                    remaining.discard(f)
                    i, item = futures[f]
                    if f.status == "finished":
                        yield i, f.result(timeout=RESULT_TIMEOUT_S)
                    elif f.status == "error":
                        error = f.exception()
                        if not isinstance(error, KilledWorker):
                            raise error
                        if i in retried:
                            yield i, lost(item, "its Dask worker died each time it ran it (KilledWorker)")
                        else:  # it may only have been on the worker that another task killed: once more
                            retried.add(i)
                            again = self._client.submit(fn, item, pure=False)
                            futures[again] = (i, item)
                            remaining.add(again)
                    else:  # cancelled: the scheduler forgot it, i.e. the connection was lost
                        raise StudyError(f"the Dask scheduler at {self.address} dropped the study's tasks (status {f.status})")
                if not done:
                    if _worker_count(self._client) == 0:
                        idle_since = idle_since if idle_since is not None else time.monotonic()
                        if time.monotonic() - idle_since >= self.no_worker_timeout:
                            raise StudyError(f"the Dask cluster at {self.address} has had no worker for "
                                             f"{self.no_worker_timeout:g} s (--no-worker-timeout)")
                    else:
                        idle_since = None
        except (StudyError, GeneratorExit):
            raise
        except (OSError, TimeoutError) as e:
            raise self._lost_scheduler(e) from None
        except Exception as e:  # noqa: BLE001 - a lost connection shows as CommClosedError, CancelledError ...
            if self._client.status in ("running",) and not _comm_error(e):
                raise
            raise self._lost_scheduler(e) from None
        finally:
            if remaining:
                try:  # (Client.cancel, with the time limit its public form does not take)
                    self._client.sync(self._client._cancel, list(remaining), callback_timeout=CONNECT_TIMEOUT_S)
                except Exception:  # noqa: BLE001 - nothing to cancel on a lost scheduler
                    pass

    def close(self) -> None:
        if self._own:
            try:
                self._client.close(timeout=5)
            except Exception:  # noqa: BLE001 - closing a client of a lost scheduler
                pass


def _comm_error(e: BaseException) -> bool:
    from concurrent.futures import CancelledError

    return isinstance(e, (CancelledError, OSError, TimeoutError)) or type(e).__name__ in ("CommClosedError", "FutureCancelledError")


def make_executor(kind: str = "pool", workers: int | None = None, scheduler: str | None = None,
                  no_worker_timeout: float = 60.0):
    """`serial`, `pool` (default) or, with a scheduler address, `dask`."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError("--workers", workers, "must be a whole number, at least 1")
    if workers is not None and not scheduler:
        from ..limits import check_workers

        check_workers("--workers", workers)
    if scheduler:
        return DaskExecutor(scheduler, no_worker_timeout)
    if kind == "serial" or workers == 1:
        return SerialExecutor()
    if kind == "pool":
        return PoolExecutor(workers)
    raise ParameterError("--executor", kind, "must be serial or pool (or give --scheduler for Dask)")


def given_executor(executor) -> tuple[Any, bool]:
    """(executor, own) for a study function's `executor` argument: None or an executor as given,
    or one made from a name as `--executor` takes it (serial, pool), which the caller then owns
    and closes."""
    if isinstance(executor, str):
        return make_executor(executor), True
    # an executor, or anything with one of its two ways to run work (the calibration's global
    # start hands the optimiser a `map` of its own)
    if executor is not None and not (hasattr(executor, "as_completed") or hasattr(executor, "map")):
        raise ParameterError("executor", executor,
                             "must be an executor (SerialExecutor, PoolExecutor, DaskExecutor) or its name: serial or pool")
    return executor, False

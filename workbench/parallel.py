"""Independent runs (pressures of a sweep, loads, coupon virtual tests, samples of a study) on
one API: serially, on local processes, or on a Dask cluster.

    from workbench.parallel import executor

    with executor("dask", workers=2, threads_per_worker=1) as ex:      # a LocalCluster
        cases = ex.map(deflect_case, pressures, repeat(max_load))        # results in input order

    with executor("dask", scheduler="tcp://10.0.0.5:8786") as ex:       # an existing cluster
        ...
    with executor("serial") as ex:                                       # --serial
        ...

``threads_per_worker`` is the thread budget of the numerical libraries in each worker (numba's
kernel pool, pardiso/MKL, OpenBLAS, OpenMP): a worker runs one case at a time, so with two
workers on two cores each gets one thread. The serial executor runs its cases under the same
budget in this process (restored afterwards), so its numbers are those of the workers: the
kernel's parallel assembly sums per thread. They are equal to round-off, and bitwise when this
process and the workers load the same threading runtimes: measured on a coarse TC0D coupon,
1.0e-12 N of 20.94 N apart when numba's OpenMP layer had loaded GNU OpenMP before MKL here (MKL
then threads pardiso on GNU OpenMP, the workers on Intel's), bitwise equal otherwise.
Functions and arguments travel by pickle: they must be module-level (workers of an existing
cluster import them, so ``workbench`` must be installed there). Dask is imported only by the
Dask executor. Exceptions raised in a case are re-raised here with their own type (an
InputError stays one line).
"""

from __future__ import annotations

import abc
import contextlib
import dataclasses
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Callable, Iterable

from threadpoolctl import threadpool_info, threadpool_limits
from tqdm import tqdm

from .errors import InputError

#: environment variables that size the thread pools of the numerical libraries at their import
_THREAD_VARS = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS")
KINDS = ("serial", "local", "dask")
#: how long to wait for an existing Dask scheduler to answer
SCHEDULER_TIMEOUT_S = 10.0


def thread_budget(threads: int = 1) -> None:
    """Limit this process's numerical libraries to ``threads`` threads: the environment for
    libraries not yet imported, numba's pool and threadpoolctl's limits for those already loaded."""
    for var in _THREAD_VARS:
        if var != "NUMBA_NUM_THREADS" or "numba" not in sys.modules:   # numba's pool is sized once
            os.environ[var] = str(threads)
    if "numba" in sys.modules:
        numba = sys.modules["numba"]
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    threadpool_limits(limits=threads)


@contextlib.contextmanager
def _budget_here(threads: int):
    """:func:`thread_budget` in this process for the duration of a block, then restored.

    Libraries first loaded inside the block (MKL with pardiso, OpenMP) start from the budget's
    environment and are set back with the others at the end; numba is imported first, because its
    pool is sized once, at import."""
    import numba  # heavy (about 1 s): only in a worker setting its thread budget

    env = {v: os.environ.get(v) for v in _THREAD_VARS}
    apis = {i["user_api"]: i["num_threads"] for i in threadpool_info()}
    numba_threads = numba.get_num_threads()
    thread_budget(threads)
    try:
        yield
    finally:
        for var, old in env.items():
            if old is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = old
        cores = os.cpu_count() or 1
        threadpool_limits(limits={api: apis.get(api, cores) for api in ("blas", "openmp")})
        numba.set_num_threads(numba_threads)


class Executor(abc.ABC):
    """``map(fn, *iterables) -> list`` of ``fn(*args)`` in input order; a context manager that
    releases its workers on exit."""

    kind = ""

    def __init__(self, workers: int, threads_per_worker: int):
        self.workers = workers
        self.threads_per_worker = threads_per_worker

    @abc.abstractmethod
    def map(self, fn: Callable, *iterables: Iterable, progress: str | None = None) -> list:
        """``[fn(*args) for args in zip(*iterables)]``, run where this executor runs cases;
        with ``progress`` a bar of that name on stderr counts the finished cases."""

    def close(self) -> None:
        pass

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def describe(self) -> dict[str, Any]:
        """Plain facts for a result's provenance (kind, workers, threads per worker)."""
        return {"executor": self.kind, "workers": self.workers, "threads_per_worker": self.threads_per_worker}


def _bar(desc: str | None, total: int):
    """A tqdm bar on stderr named ``desc`` (disabled without one)."""
    return tqdm(total=total, desc=desc, unit=" run", disable=not desc, file=sys.stderr)


class SerialExecutor(Executor):
    """Every case in this process, one after the other, under the workers' thread budget."""

    kind = "serial"

    def map(self, fn, *iterables, progress=None):
        cases = list(zip(*iterables))
        with _budget_here(self.threads_per_worker), _bar(progress, len(cases)) as bar:
            out = []
            for args in cases:
                out.append(fn(*args))
                bar.update()
            return out


class ProcessExecutor(Executor):
    """A pool of spawned local worker processes (concurrent.futures), each under the thread
    budget."""

    kind = "local"

    def __init__(self, workers: int, threads_per_worker: int):
        super().__init__(workers, threads_per_worker)
        # spawned, not forked: a fork of a process that has run GNU OpenMP (numba, MKL) aborts
        self._pool = ProcessPoolExecutor(max_workers=workers, initializer=thread_budget,
                                         initargs=(threads_per_worker,),
                                         mp_context=multiprocessing.get_context("spawn"))

    def map(self, fn, *iterables, progress=None):
        futures = [self._pool.submit(fn, *args) for args in zip(*iterables)]
        with _bar(progress, len(futures)) as bar:
            for _ in as_completed(futures):
                bar.update()
        return [f.result() for f in futures]

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """Cases as tasks of a dask.distributed cluster: a LocalCluster of ``workers`` processes
    (one task thread each) made here and closed on exit, or the cluster at ``scheduler``
    (``tcp://HOST:PORT``), left running. Every worker, present or joining later, gets the
    thread budget through a worker plugin."""

    kind = "dask"

    def __init__(self, workers: int, threads_per_worker: int, scheduler: str | None = None,
                 processes: bool = True):
        from distributed import Client, LocalCluster  # heavy (Dask, about 1.5 s): only when a cluster is used

        super().__init__(workers, threads_per_worker)
        self.scheduler = scheduler
        self._cluster = None
        if scheduler is None:
            self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                                         dashboard_address=None, silence_logs=40)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"--scheduler {scheduler}: no Dask scheduler answers ({exc})") from None
            self.workers = len(self._client.scheduler_info()["workers"])
        if processes or scheduler is not None:       # threads of this process keep its own budget
            self._client.register_plugin(_thread_budget_plugin(threads_per_worker),
                                         name="workbench-thread-budget")

    def map(self, fn, *iterables, progress=None):
        from distributed import as_completed  # heavy (Dask, about 1.5 s): only when a cluster is used

        futures = self._client.map(fn, *[list(it) for it in iterables], pure=False)
        if progress:
            with _bar(progress, len(futures)) as bar:
                for _ in as_completed(futures):
                    bar.update()
        return self._client.gather(futures)

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def describe(self):
        return {**super().describe(), "scheduler": self.scheduler or "LocalCluster"}


def _thread_budget_plugin(threads: int):
    """A Dask worker plugin running :func:`thread_budget` as each worker starts; made here so
    that importing this module does not import Dask (it travels to the workers by value)."""
    # heavy (Dask, about 1.5 s): only when a cluster is used
    from distributed.diagnostics.plugin import WorkerPlugin

    class ThreadBudget(WorkerPlugin):
        idempotent = True

        def __init__(self, threads: int):
            self.threads = threads

        def setup(self, worker) -> None:
            thread_budget(self.threads)

    return ThreadBudget(threads)


def executor(kind: str = "local", workers: int | None = None, threads_per_worker: int = 1,
             scheduler: str | None = None, processes: bool = True) -> Executor:
    """An executor of ``kind`` "serial", "local" (processes, the default) or "dask"; a
    ``scheduler`` address implies "dask". ``workers`` defaults to the number of cores;
    ``processes=False`` runs a LocalCluster's workers as threads of this process (tests; only
    for functions that release no numba parallel region concurrently)."""
    if scheduler is not None:
        kind = "dask"
    if kind not in KINDS:
        raise InputError(f"executor '{kind}': expected one of {', '.join(KINDS)}")
    n = int(workers or os.cpu_count() or 1)
    if n < 1 or threads_per_worker < 1:
        raise InputError(f"workers ({n}) and threads per worker ({threads_per_worker}) must be >= 1")
    if kind == "serial":
        return SerialExecutor(1, threads_per_worker)
    if kind == "local":
        return ProcessExecutor(n, threads_per_worker)
    return DaskExecutor(n, threads_per_worker, scheduler=scheduler, processes=processes)


@dataclasses.dataclass(frozen=True)
class SweepOptions:
    """How the independent cases of a sweep run (the CLI's ``--serial``, ``--scheduler``,
    ``--workers``): on a Dask LocalCluster of ``workers`` processes by default, on the cluster at
    ``scheduler`` when given, in this process with ``serial`` (or for a single case). Never part
    of a result's identity or cache key: the results are equal to round-off."""

    workers: int = 2
    scheduler: str | None = None
    serial: bool = False

    def executor(self, n_cases: int, threads_per_worker: int = 1) -> Executor:
        if not self.serial and self.scheduler is not None:
            return executor("dask", workers=self.workers, threads_per_worker=threads_per_worker,
                            scheduler=self.scheduler)
        if self.serial or n_cases <= 1 or self.workers <= 1:
            return executor("serial", threads_per_worker=threads_per_worker)
        return executor("dask", workers=min(self.workers, n_cases),
                        threads_per_worker=threads_per_worker)

"""Running many independent cases: in this process, on local worker processes, or on a Dask cluster.

A sweep (speeds, parameters, track realizations) is a list of cases, each a plain picklable dict; a *task* is a
module-level function of one case that loads what it needs by name (the generated model by its folder) and returns
picklable numbers.  :func:`run_cases` runs the tasks and returns their results in the order of the cases, whatever
the path, so the local-process path and the Dask path give identical results (each case is computed from its own
inputs alone, with its own seed).

* ``workers=1``: in this process, one case after another;
* ``workers=N`` or ``None`` (as many as the machine has cores, the default of the studies): a pool of local
  processes, started once and reused by later sweeps of the same session.  The workers end with their parent: a
  sweep stopped by an exception, SIGINT or SIGTERM (the console script turns SIGTERM into an exit) terminates them,
  and on Linux each worker also asks the kernel to end it when its parent dies (``PR_SET_PDEATHSIG``), so that not
  even a killed parent leaves them behind;
* ``scheduler="tcp://host:port"`` (or a ``distributed.Client`` / ``LocalCluster``): a Dask distributed cluster.

Progress is shown with tqdm on a terminal (stderr) and stays quiet otherwise or when ``progress=False``.
"""
from __future__ import annotations

import atexit
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from functools import lru_cache

__all__ = ["run_cases", "cached_model", "SchedulerError"]


class SchedulerError(RuntimeError):
    """The Dask scheduler cannot be reached (or dask is not installed)."""


_POOL: dict = {}


@lru_cache(maxsize=16)
def cached_model(folder: str):
    """The generated model in ``folder``, loaded once per process (workers keep it between cases)."""
    from railgen.models import load_model
    return load_model(folder)


def _end_with_parent(parent: int) -> None:
    """Worker initializer: on Linux, have the kernel send SIGTERM to this worker when its parent ends (and end now
    if the parent is already gone); elsewhere the parent's own shutdown is the only guard.  Each worker's BLAS runs
    one thread (as joblib's workers do): the workers already fill the cores, and BLAS threads that wait for work on
    the small matrices of a case take cycles from the other workers."""
    from threadpoolctl import threadpool_limits
    threadpool_limits(1)
    if sys.platform.startswith("linux"):
        import ctypes
        import signal
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)     # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:
        os._exit(0)


def _local_pool(workers: int) -> ProcessPoolExecutor:
    pool = _POOL.get(workers)
    if pool is None:
        import multiprocessing as mp
        # fork where there is one (no re-import of the caller's script, so scripts need no __main__ guard); the
        # workers only read what they inherit and load their models themselves
        method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context(method),
                                   initializer=_end_with_parent, initargs=(os.getpid(),))
        _POOL[workers] = pool
    return pool


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: pending cases cancelled, running workers terminated (not left to finish their case)."""
    workers = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in workers:
        if proc.is_alive():
            proc.terminate()
    for proc in workers:
        proc.join(timeout=5)
        if proc.is_alive():
            proc.kill()


@atexit.register
def _shutdown_pools():
    for pool in _POOL.values():
        _terminate(pool)
    _POOL.clear()


def _drop_pool(pool: ProcessPoolExecutor) -> None:
    for key, value in list(_POOL.items()):
        if value is pool:
            del _POOL[key]
    _terminate(pool)


def _progress(total: int, progress, desc: str):
    from tqdm import tqdm
    show = sys.stderr.isatty() if progress is None else bool(progress)
    return tqdm(total=total, desc=desc, disable=not show, file=sys.stderr, leave=False)


def _client(scheduler, timeout: float):
    try:
        from distributed import Client
    except ImportError:
        raise SchedulerError("--scheduler needs dask distributed: pip install 'railgen[dask]'") from None
    if hasattr(scheduler, "submit"):                       # already a Client
        return scheduler, False
    if hasattr(scheduler, "scheduler_address"):            # a LocalCluster or similar
        return Client(scheduler, set_as_default=False), True
    try:
        return Client(str(scheduler), timeout=f"{timeout}s", set_as_default=False), True
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(f"the Dask scheduler {scheduler!r} cannot be reached within {timeout:g} s ({exc}); "
                             "start one (dask scheduler) or leave out --scheduler to use local processes") from None


def run_cases(task, cases, *, workers: int | None = 1, scheduler=None, progress=None, desc: str = "cases",
              timeout: float = 10.0) -> list:
    """Results of ``task(case)`` for every case, in the order of ``cases``.

    Parameters
    ----------
    task : callable
        A module-level (picklable) function of one case.
    cases : sequence
        Picklable case descriptions.
    workers : int or None
        1: in this process; N: a pool of N local processes; None: one process per core (at most one per case).
    scheduler : str, distributed.Client or cluster, optional
        A Dask distributed scheduler address (``tcp://host:8786``) or object; overrides ``workers``.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    timeout : float
        Seconds to wait for the scheduler before :class:`SchedulerError`.

    Returns
    -------
    list
    """
    cases = list(cases)
    if not cases:
        return []
    bar = _progress(len(cases), progress, desc)
    try:
        if scheduler is not None:
            client, own = _client(scheduler, timeout)
            try:
                futures = client.map(task, cases, pure=False)
                out = []
                for fut in futures:                        # in order; the cluster works on all of them meanwhile
                    out.append(fut.result())
                    bar.update()
                return out
            finally:
                if own:
                    client.close()
        n = (os.cpu_count() or 1) if workers is None else int(workers)
        if n < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        n = min(n, len(cases))
        if n == 1:
            out = []
            for c in cases:
                out.append(task(c))
                bar.update()
            return out
        pool = _local_pool(n)
        try:
            futures = {pool.submit(task, c): k for k, c in enumerate(cases)}
            out = [None] * len(cases)
            for fut in as_completed(futures):
                out[futures[fut]] = fut.result()
                bar.update()
        except BaseException:
            _drop_pool(pool)                   # a stopped or failed sweep ends its workers, not only its cases
            raise
        return out
    finally:
        bar.close()

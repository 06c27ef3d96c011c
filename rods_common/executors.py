"""Where independent jobs run: local processes or a dask.distributed cluster."""
from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
from concurrent.futures import Executor, ProcessPoolExecutor


#: The modules of the jobs, imported once by the fork server that starts the workers (a worker
#: forked from it starts in milliseconds instead of the second of importing them again).
PRELOAD = ["bouncing3d.sweep", "reduced2d.sweep", "reproduction.pipeline"]


def worker_context():
    """The start method of the workers: on Linux forked from a fork server (a fresh
    single-threaded process with :data:`PRELOAD` imported, so no engine state or thread is
    inherited); elsewhere spawned (macOS's system libraries may start threads in any
    process, which a fork does not survive)."""
    if not sys.platform.startswith("linux"):
        return mp.get_context("spawn")
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(PRELOAD)
    return ctx


def local_processes(workers: int | None = None, fresh: bool = False) -> Executor:
    """Local processes (:func:`worker_context`), ``workers`` of them (default: every core);
    with ``fresh`` a new process for every job (for process-wide library state such as
    pybullet's)."""
    kw = {"max_tasks_per_child": 1} if fresh else {}
    return ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                               mp_context=worker_context(), **kw)


@contextlib.contextmanager
def executor(workers: int | None = None, scheduler: str | None = None, own_default: bool = True,
             fresh: bool = False):
    """The executor of a command: a dask.distributed client's for ``scheduler`` (the client
    closed on exit), else local processes (:func:`local_processes`, shut down on exit) when
    ``workers`` is given or ``own_default``, else None (the caller makes its own)."""
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1 (got {workers})")
    if scheduler:
        from dask.distributed import Client
        with Client(scheduler) as client:
            yield client.get_executor()
    elif workers or own_default:
        ex = local_processes(workers, fresh)
        try:
            yield ex
        finally:
            ex.shutdown(cancel_futures=True)
    else:
        yield None

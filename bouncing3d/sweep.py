"""Gamma x seed sweeps on any concurrent.futures.Executor.

Work is split into worlds: one Gamma, up to ``rods_per_world`` seeds (rods
in one world never touch each other, so this only saves time).  The default
executor is a local process pool that starts a fresh process for every world,
because some pybullet settings are process-wide.  Results are written to the
HDF5 file as each world finishes, so an interrupted sweep keeps them.
"""
from __future__ import annotations

import os
import sys
from concurrent.futures import Executor, as_completed
from dataclasses import replace

from tqdm import tqdm

from rods_common.executors import executor as common_executor, local_processes
from rods_common.ranges import parse_values

from . import io
from .run import RunConfig, simulate


def parse_gammas(text: str, name: str = "gammas", lo: float = 0.0, hi: float = 10.0) -> list[float]:
    """'1.5:5:0.25' (start:stop:step, stop included) or '1,2,3' -> list of values in
    [lo, hi] (Gamma by default; errors name ``name``)."""
    return parse_values(text, name, lo, hi)


def plan(base: RunConfig, gammas, seeds, rods_per_world: int) -> list[RunConfig]:
    """One RunConfig per world."""
    if rods_per_world < 1:
        raise ValueError(f"rods_per_world must be >= 1, got {rods_per_world}")
    seeds = list(seeds)
    return [replace(base, gamma=float(g), seeds=tuple(seeds[i:i + rods_per_world]))
            for g in gammas for i in range(0, len(seeds), rods_per_world)]


def _work(config: RunConfig):
    return config.gamma, simulate(config)


def default_executor(workers: int | None = None) -> Executor:
    """Local processes, a fresh one for every world (pybullet's settings are process-wide)."""
    return local_processes(workers, fresh=True)


def executor(workers: int | None = None, scheduler: str | None = None, own_default: bool = False):
    """:func:`rods_common.executors.executor` with a fresh process for every world."""
    return common_executor(workers, scheduler, own_default, fresh=True)


def run_worlds(executor: Executor, work, jobs, write, progress: bool | None = None,
               unit: str = "world") -> None:
    """Submit ``work(job)`` for every job and hand each result to ``write`` as it finishes
    (the caller writes it to its file), with a progress bar (default: when stderr is a
    terminal)."""
    disable = (not sys.stderr.isatty()) if progress is None else (not progress)
    futures = [executor.submit(work, job) for job in jobs]
    with tqdm(total=len(futures), desc=unit + "s", unit=unit, disable=disable) as bar:
        for fut in as_completed(futures):
            write(fut.result())
            bar.update(1)


def run_experiment(path: str, kind: str, config: dict, jobs, names, work, write, executor: Executor,
                   overwrite: bool = False, resume: bool = False, progress: bool | None = None,
                   unit: str = "world", free=("seeds",)) -> int:
    """The one harness of the 3D experiments (sweep, wall, collisions): create the file of
    ``kind`` with ``config`` (refused if it exists, unless ``overwrite``), or with ``resume``
    check that an existing one holds runs of this configuration (``io.check_resume``, the base
    keys ``free`` may differ) and drop the jobs whose runs (``names(job)``, their group names)
    are all complete; then :func:`run_worlds`.  Returns the number of jobs run."""
    if resume and os.path.exists(path):
        io.check_resume(path, config, free=free)
        done = io.completed(path)
        jobs = [j for j in jobs if not all(n in done for n in names(j))]
    else:
        io.create(path, kind, config, overwrite=overwrite)
    run_worlds(executor, work, jobs, write, progress, unit=unit)
    return len(jobs)


def run_sweep(path: str, base: RunConfig, gammas, seeds, rods_per_world: int = 8,
              executor: Executor | None = None, overwrite: bool = False,
              resume: bool = False, progress: bool | None = None) -> int:
    """Run every (Gamma, seed) and write them into ``path``.  Returns the number
    of worlds run.  ``resume`` skips runs already complete in an existing file."""
    config = {"kind": "sweep", "base": base.to_dict(), "gammas": list(map(float, gammas)),
              "seeds": list(map(int, seeds)), "rods_per_world": rods_per_world}

    def write(done):
        gamma, results = done
        for r in results:
            io.append_run(path, gamma, r)

    own = executor is None
    ex = default_executor() if own else executor
    try:
        return run_experiment(path, "sweep", config, plan(base, gammas, seeds, rods_per_world),
                              lambda w: [io.run_name(w.gamma, s) for s in w.seeds], _work, write, ex,
                              overwrite, resume, progress, free=("gamma", "seeds"))
    finally:
        if own:
            ex.shutdown(cancel_futures=True)

"""Speed of the 3D model: simulated rod-seconds per wall-clock second.

Prints one JSON object.  Each figure is the median of ``--repeats`` (>= 3)
runs of worlds of ``--rods`` rods at Gamma = ``--gamma`` for ``--duration``
simulated seconds.  Rods in one world never interact (tested bit for bit in
tests/test_bouncing3d_engine.py), so several rods per world only amortise
the per-step Python overhead.  all_cores runs one world per core in separate
processes at the same time.  With ``--crowd N`` (N > 0) it also times a crowd of N colliding
rods at Gamma = ``--gamma`` in a container at the area fraction of the paper's N = 500 in R_S
(``rods-bounce collective``; R = 34.2 d sqrt(N / 500)), on one core and one crowd per core.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
import multiprocessing as mp

from bouncing3d.bullet import EngineSettings
from bouncing3d.run import RunConfig, simulate


def one_world(args) -> float:
    gamma, duration, rods, first_seed, engine = args
    t0 = time.perf_counter()
    simulate(RunConfig(gamma=gamma, duration_s=duration, settings=EngineSettings(engine=engine),
                       seeds=tuple(range(first_seed, first_seed + rods))))
    return time.perf_counter() - t0


def one_crowd(args) -> float:
    import math
    import tempfile
    from bouncing3d.experiments.crowd import CrowdConfig, run_crowd
    gamma, duration, n, seed = args
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_crowd(os.path.join(tmp, "crowd.h5"), CrowdConfig(gamma=gamma, n_rods=n, duration_s=duration, seed=seed,
                                                            radius_d=34.2 * math.sqrt(n / 500.0), segment_s=duration),
                  progress=lambda s: None)
        return time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gamma", type=float, default=3.0)
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--rods", type=int, default=8)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--crowd", type=int, default=100, help="rods of the crowd world (0: none)")
    p.add_argument("--crowd-duration", type=float, default=1.0, help="simulated seconds of each crowd run")
    p.add_argument("--engine", default="bullet", choices=("bullet", "mujoco"),
                   help="3D engine of the single-rod worlds (the crowd is Bullet's)")
    a = p.parse_args(argv)
    if a.repeats < 3:
        p.error("--repeats must be >= 3")
    cores = os.cpu_count() or 1
    rod_s = a.rods * a.duration
    single = [rod_s / one_world((a.gamma, a.duration, a.rods, 0, a.engine)) for _ in range(a.repeats)]
    single_rod = [a.duration / one_world((a.gamma, a.duration, 1, 0, a.engine)) for _ in range(a.repeats)]
    multi = []
    with ProcessPoolExecutor(cores, mp_context=mp.get_context("spawn")) as ex:
        list(ex.map(one_world, [(a.gamma, 0.05, 1, 0, a.engine)] * cores))      # warm up the workers
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            list(ex.map(one_world, [(a.gamma, a.duration, a.rods, k * a.rods, a.engine) for k in range(cores)]))
            multi.append(cores * rod_s / (time.perf_counter() - t0))
    crowd = {}
    if a.crowd > 0:
        rod_s = a.crowd * a.crowd_duration
        one = [rod_s / one_crowd((a.gamma, a.crowd_duration, a.crowd, k)) for k in range(a.repeats)]
        every = []
        with ProcessPoolExecutor(cores, mp_context=mp.get_context("spawn")) as ex:
            for k in range(a.repeats):
                t0 = time.perf_counter()
                list(ex.map(one_crowd, [(a.gamma, a.crowd_duration, a.crowd, 100 * k + c) for c in range(cores)]))
                every.append(cores * rod_s / (time.perf_counter() - t0))
        crowd = {"crowd_rods": a.crowd, "crowd_rod_seconds_per_wall_second_1core": statistics.median(one),
                 "crowd_rod_seconds_per_wall_second_all_cores": statistics.median(every)}
    print(json.dumps({**crowd,
        "rod_seconds_per_wall_second_1core": statistics.median(single),
        "rod_seconds_per_wall_second_all_cores": statistics.median(multi),
        "rod_seconds_per_wall_second_1core_one_rod_per_world": statistics.median(single_rod),
        "engine": a.engine, "cores": cores, "rods_per_world": a.rods, "gamma": a.gamma,
        "duration_s": a.duration, "repeats": a.repeats,
        "time_step_s": EngineSettings(engine=a.engine).time_step_s}))


if __name__ == "__main__":
    main()

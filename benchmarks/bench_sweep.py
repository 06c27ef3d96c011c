"""Wall time of a 16-point collective sweep on one and on two local worker processes.

    python benchmarks/bench_sweep.py     # prints one JSON object
"""
import json
import os
import statistics
import tempfile
import time

from reduced2d.sweep import run_sweep
from rods_common.executors import local_processes

SWEEP = {"model": {"n_rods": 200, "radius": 16.0}, "run": {"t_end": 40.0, "output_interval": 1.0},
         "sweep": {"drive_mean": [0.25, 0.5, 0.75, 1.0], "seed": [1, 2, 3, 4]}}


def wall_time(workers):
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        run_sweep(SWEEP, out, local_processes(workers), progress=False)
        return time.perf_counter() - t


def main(repeats=3):
    cores = os.cpu_count() or 1
    one = statistics.median(wall_time(1) for _ in range(repeats))
    many = statistics.median(wall_time(cores) for _ in range(repeats))
    print(json.dumps({"points": 16, "seconds_1_worker": one, f"seconds_{cores}_workers": many,
                      "ratio": many / one, "repeats": repeats}, indent=2))


if __name__ == "__main__":
    main()

"""Cost of writing a trajectory frame (rods_common.h5md): milliseconds per frame appended to a
fresh file, median of repeats. Prints one JSON object.

    python benchmarks/bench_trajectory.py [--rods 100] [--frames 1000] [--repeats 5]

Each frame is the four elements of a 2D run (position, velocity, angle, angular velocity), with
the two flushes that make it readable after a kill; the file is on the temporary folder's disk.
"""
import argparse
import json
import os
import statistics
import tempfile
import time

import numpy as np

from rods_common.h5md import Trajectory


def time_frames(n_rods: int, n_frames: int) -> float:
    """Milliseconds per frame for ``n_frames`` frames of ``n_rods`` rods written to a new file."""
    rng = np.random.default_rng(0)
    frame = {"position": rng.random((n_rods, 2)), "velocity": rng.random((n_rods, 2)),
             "angle": rng.random(n_rods), "angular_velocity": rng.random(n_rods)}
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "bench.h5")
        with Trajectory.create(path, n_rods, {"model": {}, "run": {"seed": 0}}, 0.002) as traj:
            start = time.perf_counter()
            for k in range(n_frames):
                traj.append(k, 0.01 * k, frame)
            return (time.perf_counter() - start) / n_frames * 1e3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rods", type=int, default=100)
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    runs = [time_frames(a.rods, a.frames) for _ in range(a.repeats)]
    print(json.dumps({"rods": a.rods, "frames": a.frames, "ms_per_frame": runs,
                      "median_ms_per_frame": statistics.median(runs)}))


if __name__ == "__main__":
    main()

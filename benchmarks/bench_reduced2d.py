"""Speed of the 2D engine: rod-steps per second (median of repeats) over sizes, densities and
thread counts, beside pymunk on the same dense system. Prints one JSON object.

    python benchmarks/bench_reduced2d.py [--quick]
"""
import argparse
import json
import math
import os
import platform
import statistics
import time

import numba
import numpy as np

from reduced2d.params import ModelParams, RunParams, rod_area
from reduced2d.simulation import SERIAL_BELOW, Simulation
from reduced2d.state import initial_state

PAPER_DENSITY = 900 * rod_area(2.0) / (math.pi * 34.2 ** 2)   # 0.437


def radius_for(n, area_fraction):
    return math.sqrt(n * rod_area(2.0) / (math.pi * area_fraction))


def time_engine(n, radius, threads, repeats, target_seconds=1.5):
    model = ModelParams(n_rods=n, radius=radius)
    sim = Simulation(model, RunParams(), initial_state(model, seed=0))
    numba.set_num_threads(threads)
    sim.run_to(200)                       # warm up: compile, settle the initial overlaps
    t = time.perf_counter()
    sim.run_to(sim.state.step + 100)
    per_step = (time.perf_counter() - t) / 100
    steps = max(50, int(target_seconds / per_step))
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        sim.advance(steps)
        rates.append(n * steps / (time.perf_counter() - t))
    rate = statistics.median(rates)
    return {"n": n, "radius": round(radius, 3), "area_fraction": round(model.area_fraction, 4),
            "threads": threads, "threads_used": 1 if n < SERIAL_BELOW else threads,
            "rod_steps_per_s": rate, "ns_per_rod_step": 1e9 / rate,
            "repeats": repeats, "steps_per_repeat": steps}


def time_pymunk(n, radius, repeats, steps=100):
    """The same system in pymunk: capsules (segments of radius d/2), a ring of static
    segments as the wall, an axial force on every rod every step, linear damping."""
    import pymunk
    model = ModelParams(n_rods=n, radius=radius)
    state = initial_state(model, seed=0)
    space = pymunk.Space()
    space.damping = math.exp(-model.friction * 2e-3 / 1.0)  # velocity kept per unit time 1
    h = model.half_core
    bodies = []
    for (x, y), th in zip(state.pos, state.theta):
        body = pymunk.Body(1.0, model.inertia)
        body.position = (x, y)
        body.angle = th
        shape = pymunk.Segment(body, (-h, 0), (h, 0), 0.5)
        shape.friction = model.friction_coefficient
        shape.elasticity = model.restitution
        space.add(body, shape)
        bodies.append(body)
    ring = 400
    for k in range(ring):
        a, b = 2 * math.pi * k / ring, 2 * math.pi * (k + 1) / ring
        r = radius + 0.01
        seg = pymunk.Segment(space.static_body, (r * math.cos(a), r * math.sin(a)),
                             (r * math.cos(b), r * math.sin(b)), 0.01)
        seg.elasticity = 1.0
        space.add(seg)
    drive = (model.drive_mean, 0.0)

    def step():
        for body in bodies:
            body.apply_force_at_local_point(drive, (0.0, 0.0))
        space.step(2e-3)

    for _ in range(20):
        step()
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(steps):
            step()
        rates.append(n * steps / (time.perf_counter() - t))
    return statistics.median(rates)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller scaling series, fewer repeats")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    cores = numba.config.NUMBA_NUM_THREADS
    thread_counts = sorted({1, cores})
    systems = [(900, 34.2), (5500, 85.5), (5500, radius_for(5500, 0.68))]
    scaling = [1000, 10000] if args.quick else [1000, 10000, 100000]
    systems += [(n, radius_for(n, PAPER_DENSITY)) for n in scaling]
    cases = [time_engine(n, r, th, args.repeats) for n, r in systems for th in thread_counts]
    dense = radius_for(5500, 0.68)
    pymunk_rate = time_pymunk(5500, dense, args.repeats)
    ours = {c["threads"]: c["rod_steps_per_s"] for c in cases if c["n"] == 5500 and c["radius"] == round(dense, 3)}
    by_n = {(c["n"], c["threads"]): c["ns_per_rod_step"] for c in cases if c["n"] in scaling}
    out = {
        "cases": cases,
        "pymunk_rod_steps_per_s": pymunk_rate,
        "ratio_to_pymunk_1_thread": ours[1] / pymunk_rate,
        "ratio_to_pymunk_all_threads": ours[cores] / pymunk_rate,
        "speedup_all_threads_dense": ours[cores] / ours[1],
        "ns_ratio_largest_to_1e4": {th: by_n[(scaling[-1], th)] / by_n[(10000, th)] for th in thread_counts},
        "machine": {"cores": os.cpu_count(), "numba_threads": cores, "python": platform.python_version(),
                    "numba": numba.__version__, "processor": platform.processor()},
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

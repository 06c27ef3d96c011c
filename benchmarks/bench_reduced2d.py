"""Speed of the 2D engine: rod-steps per second (median of repeats) over sizes, densities and
thread counts, beside pymunk on the same dense system. Prints one JSON object.

    python benchmarks/bench_reduced2d.py [--quick] [--big] [--dense-only] [--repeats 5] [--no-pymunk]
    python benchmarks/bench_reduced2d.py --profile [--big]

Each system is placed and warmed up once; then every repeat times one thread and all
threads in turn on the same run, so the speed-up is a ratio measured under the same load
(the median over repeats of the per-repeat ratio). ``--big`` adds N = 1e6 at area fraction
0.5 (about 3 minutes of placement, then 20 warm-up steps and at least 50 steps per repeat).
The load average before and after is part of the output: compare figures taken at low load.
One-thread cases also give rod-steps per second of CPU time of the computing thread, which
other processes taking turns on the core barely change.
"""
import argparse
import json
import math
import os
import platform
import statistics
import sys
import time

import numba

from reduced2d.params import ModelParams, RunParams, rod_area
from reduced2d.simulation import SERIAL_BELOW, Simulation
from reduced2d.state import initial_state

PAPER_DENSITY = 900 * rod_area(2.0) / (math.pi * 34.2 ** 2)   # 0.437
#: Area fraction of the scaling series (that of the million-rod run).
SCALING_DENSITY = 0.5

#: The issue's targets.
TARGET_DENSE_1_THREAD = 6e6          # rod-steps/s, N = 5500 at area fraction 0.68
TARGET_SPEEDUP = 1.7                 # both cores over one, same system
TARGET_NS_RATIO = 1.5                # ns per rod-step at N = 1e6 over N = 1e4


def radius_for(n, area_fraction):
    return math.sqrt(n * rod_area(2.0) / (math.pi * area_fraction))


def _log(*args):
    print(*args, file=sys.stderr, flush=True)


def time_system(n, radius, thread_counts, repeats, target_seconds=1.5):
    """Median rod-steps per second of one system for each thread count, interleaved."""
    model = ModelParams(n_rods=n, radius=radius)
    t = time.perf_counter()
    sim = Simulation(model, RunParams(), initial_state(model, seed=0))
    placement_s = time.perf_counter() - t
    warmup = 200 if n < 1_000_000 else 20
    numba.set_num_threads(max(thread_counts))
    sim.run_to(warmup)                    # compile, settle the initial overlaps
    probe = 100 if n < 100_000 else 10
    t = time.perf_counter()
    sim.advance(probe)
    per_step = (time.perf_counter() - t) / probe
    # at least 50 steps per repeat for N = 1e6, so that a list build (about 4 rod-steps' worth
    # of work per rod) or the copy into sorted slots at each call weighs as little as in a run
    steps = max(50 if n >= 1_000_000 else 10, int(target_seconds / per_step))
    rates = {th: [] for th in thread_counts}
    cpu_rates = []
    for _ in range(repeats):
        for th in thread_counts:
            numba.set_num_threads(th)
            t, c = time.perf_counter(), time.thread_time()
            sim.advance(steps)
            rates[th].append(n * steps / (time.perf_counter() - t))
            if th == 1 or n < SERIAL_BELOW:
                cpu_rates.append(n * steps / (time.thread_time() - c))
    numba.set_num_threads(max(thread_counts))
    cases = []
    for th in thread_counts:
        rate = statistics.median(rates[th])
        cases.append({"n": n, "radius": round(radius, 3), "area_fraction": round(model.area_fraction, 4),
                      "threads": th, "threads_used": 1 if n < SERIAL_BELOW else th,
                      "rod_steps_per_s": rate, "ns_per_rod_step": 1e9 / rate,
                      "all_rates": [round(r) for r in rates[th]],
                      "repeats": repeats, "steps_per_repeat": steps, "warmup_steps": warmup,
                      "placement_s": round(placement_s, 2)})
        if th == 1:
            # CPU time of the one computing thread: barely affected by other processes
            # taking turns on the core (their cache pollution remains)
            cases[-1]["rod_steps_per_thread_cpu_s"] = statistics.median(cpu_rates)
    if len(thread_counts) > 1:
        lo, hi = min(thread_counts), max(thread_counts)
        ratio = statistics.median(b / a for a, b in zip(rates[lo], rates[hi]))
        for c in cases:
            c["speedup_same_repeats"] = ratio
    _log(f"N={n} R={radius:.1f}: " + ", ".join(f"{c['threads']} thr {c['rod_steps_per_s']:.3g}" for c in cases))
    return cases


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


def profile_system(n, area_fraction, steps, repeats=5):
    """CPU time (ns per rod and step, one thread, median of repeats) of each pass of the engine
    and of the reference kernels, on the state after 200 steps; pairs per rod; build time."""
    import numpy as np
    from reduced2d.kernels import engine
    from reduced2d.kernels import integrate as ref
    from reduced2d.kernels.neighbours import neighbour_list
    from reduced2d.simulation import coefficients
    model = ModelParams(n_rods=n, radius=radius_for(n, area_fraction))
    run = RunParams()
    sim = Simulation(model, run, initial_state(model, seed=0))
    sim.run_to(200)
    s = sim.state
    coef = coefficients(model, run)
    numba.set_num_threads(1)
    h = coef[ref.C_HALF_CORE]
    cutoff = 2 * h + 1 + coef[ref.C_SKIN]

    def cpu(fn, reps=repeats, k=steps):
        fn()
        times = []
        for _ in range(reps):
            t = time.thread_time()
            for _ in range(k):
                fn()
            times.append(time.thread_time() - t)
        return 1e9 * statistics.median(times) / k / n

    body, noise = np.empty((n, engine.BODY_WIDTH)), np.empty((n, 3))
    engine._load(s.pos, s.vel, s.theta, s.omega, s.noise, np.arange(n), body, noise)
    slot_of = np.arange(n)
    perm, src, inc_start, first, second, to_a, to_b = engine._rebuild(body, slot_of, cutoff)
    noise = noise[src].copy()
    refs = np.empty((n, 3))
    engine._reference(body, refs)
    pair_b, rod_b = engine.work_split(inc_start, 1)
    inc, moved = np.empty((inc_start[-1], 3)), np.zeros(1)
    out = {"n": n, "area_fraction": area_fraction, "pairs_per_rod": first.shape[0] / n,
           "engine_pair_pass_ns": cpu(lambda: engine.pair_forces(body, first, second, to_a, to_b,
                                                                 pair_b, coef, inc)),
           "engine_rod_pass_ns": cpu(lambda: engine.rod_pass(body, noise, refs, coef, inc_start,
                                                             inc, True, rod_b, moved)),
           "engine_build_ns_per_rod": cpu(lambda: engine._rebuild(body.copy(), slot_of.copy(),
                                                                  cutoff), k=1)}
    pos, vel, theta, omega = s.pos.copy(), s.vel.copy(), s.theta.copy(), s.omega.copy()
    nlist = neighbour_list(pos, cutoff)
    ux, uy = np.empty(n), np.empty(n)
    pair = np.empty((nlist[1].shape[0], 4))
    acc, alpha = np.empty((n, 2)), np.empty(n)
    out["reference_axes_ns"] = cpu(lambda: ref._axes(theta, ux, uy))
    out["reference_pair_forces_ns"] = cpu(lambda: ref._pair_forces(pos, vel, omega, ux, uy, coef,
                                                                   nlist[0], nlist[1], pair))
    out["reference_gather_ns"] = cpu(lambda: ref._gather(pos, vel, omega, s.noise, ux, uy, coef,
                                                         nlist[0], nlist[2], nlist[3], pair, True,
                                                         acc, alpha))
    ref_pos, ref_theta, moved_all = pos.copy(), theta.copy(), np.zeros(n)
    out["reference_kick_drift_ns"] = cpu(lambda: ref._kick_drift(pos, vel, theta, omega, acc, alpha,
                                                                 coef[ref.C_DT], ref_pos, ref_theta,
                                                                 h, moved_all))
    out["reference_build_ns_per_rod"] = cpu(lambda: neighbour_list(pos, cutoff), k=1)
    _log(f"profile N={n}: " + ", ".join(f"{k} {v:.3g}" for k, v in out.items() if k != "n"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="scaling series up to N = 1e4 only")
    ap.add_argument("--big", action="store_true", help="add N = 1e6 at area fraction 0.5 (minutes)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-pymunk", action="store_true")
    ap.add_argument("--dense-only", action="store_true",
                    help="only N = 5500 at area fraction 0.68 (and N = 1e4 for the scaling ratio)")
    ap.add_argument("--profile", action="store_true",
                    help="only the per-pass CPU time of the engine and the reference kernels "
                         "(N = 5500 at 0.68, 1e4 and 1e5 at 0.5, and 1e6 with --big)")
    args = ap.parse_args()
    load_before = os.getloadavg()
    if args.profile:
        sizes = [(5500, 0.68, 300), (10000, 0.5, 200), (100000, 0.5, 20)]
        if args.big:
            sizes.append((1_000_000, 0.5, 3))
        rows = [profile_system(n, phi, k) for n, phi, k in sizes]
        print(json.dumps({"profile": rows, "load_average_before": load_before,
                          "load_average_after": os.getloadavg()}, indent=2))
        return
    cores = numba.config.NUMBA_NUM_THREADS
    thread_counts = sorted({1, cores})
    dense = radius_for(5500, 0.68)
    systems = [(5500, dense)] if args.dense_only else [(900, 34.2), (5500, 85.5), (5500, dense)]
    scaling = [1000, 10000] if args.quick else [1000, 10000, 100000]
    if args.dense_only:
        scaling = [10000]
    if args.big:
        scaling.append(1_000_000)
    systems += [(n, radius_for(n, SCALING_DENSITY)) for n in scaling]
    cases = [c for n, r in systems for c in time_system(n, r, thread_counts, args.repeats)]
    ours = {c["threads"]: c for c in cases if c["n"] == 5500 and c["radius"] == round(dense, 3)}
    by_n = {(c["n"], c["threads"]): c for c in cases if c["n"] in scaling and c["radius"] != round(dense, 3)}
    table = [{"n": c["n"], "area_fraction": c["area_fraction"], "threads": c["threads"],
              "threads_used": c["threads_used"], "rod_steps_per_s": float(f"{c['rod_steps_per_s']:.3g}"),
              "ns_per_rod_step": round(c["ns_per_rod_step"], 1),
              **({"rod_steps_per_thread_cpu_s": float(f"{c['rod_steps_per_thread_cpu_s']:.3g}")}
                 if "rod_steps_per_thread_cpu_s" in c else {})}
             for c in cases if (c["n"], c["threads"]) in by_n]
    largest = scaling[-1]
    out = {
        "cases": cases,
        "scaling_table": table,
        "dense_5500_0.68": {
            "rod_steps_per_s": {th: c["rod_steps_per_s"] for th, c in ours.items()},
            "ratio_to_target_1_thread": ours[1]["rod_steps_per_s"] / TARGET_DENSE_1_THREAD,
            "1_thread_cpu_time_rate": ours[1]["rod_steps_per_thread_cpu_s"],
            "speedup_all_threads": ours[cores].get("speedup_same_repeats", 1.0),
            "speedup_ratio_to_target": ours[cores].get("speedup_same_repeats", 1.0) / TARGET_SPEEDUP,
        },
        "ns_ratio_largest_to_1e4": {
            "largest_n": largest,
            **{str(th): by_n[(largest, th)]["ns_per_rod_step"] / by_n[(10000, th)]["ns_per_rod_step"]
               for th in thread_counts},
            "1_thread_cpu_time": (by_n[(10000, 1)]["rod_steps_per_thread_cpu_s"]
                                  / by_n[(largest, 1)]["rod_steps_per_thread_cpu_s"]),
            "target": TARGET_NS_RATIO,
        },
        "machine": {"cores": os.cpu_count(), "numba_threads": cores, "python": platform.python_version(),
                    "numba": numba.__version__, "processor": platform.processor(),
                    "threading_layer": numba.threading_layer(),
                    "GOMP_SPINCOUNT": os.environ.get("GOMP_SPINCOUNT"),
                    "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY"),
                    "load_average_before": load_before, "load_average_after": os.getloadavg()},
    }
    if not args.no_pymunk:
        pymunk_rate = time_pymunk(5500, dense, args.repeats)
        out["pymunk_rod_steps_per_s"] = pymunk_rate
        out["ratio_to_pymunk_1_thread"] = ours[1]["rod_steps_per_s"] / pymunk_rate
        out["ratio_to_pymunk_all_threads"] = ours[cores]["rod_steps_per_s"] / pymunk_rate
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

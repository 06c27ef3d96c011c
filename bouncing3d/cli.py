"""Command line: ``rods-bounce`` (also ``python -m bouncing3d``).

Subcommands: run, sweep, scan, summary, compare-engines, plot, wall, wall-summary, collide, collide-summary,
collective, collective-summary, convergence, drop.  Numbers go to
stdout as JSON with --json; errors exit with status 2 and one line on stderr.
Options may also come from a TOML file (--config) with tables [rod], [engine]
and [run]; command-line options override it.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import fields

from rods_common import collision as meet, wall as stay
from rods_common.cli import flags, guarded, json_text, strict, twin_options
from rods_common.files import atomic_path, check_output, refuse_existing
from rods_common.toml import load_tables

from .bullet import EngineSettings
from .rod import Rod
from .run import RunConfig, RunError, drop_test, simulate

ROD_FLAGS = {"shape": str, "lateral_friction": float, "restitution": float,
             "restitution_law": str, "restitution_ref_speed_m_s": float,
             "rolling_friction_m": float, "spinning_friction_m": float,
             "com_offset_fraction": float, "roughness_slope_rad": float}
ENGINE_FLAGS = {"time_step_s": float, "length_scale": float, "solver_iterations": int,
                "restitution_velocity_threshold_m_s": float, "collision_margin_m": float,
                "rod_segments": int, "plate_shape": str, "engine": str, "contact_time_s": float}


FLAG_HELP = {
    "shape": "collision shape: cylinder (flat ends, the real rod; default) or capsule (rounded ends)",
    "lateral_friction": "Coulomb coefficient of rod on plate (default 0.3)",
    "restitution": "normal restitution of the rod-plate contact at the reference speed (default 0.8)",
    "restitution_law": "viscoelastic (default: rising toward 1 at slow impacts) or constant",
    "restitution_ref_speed_m_s": "approach speed [m/s] at which the restitution has its value (default 0.1)",
    "rolling_friction_m": "rolling-resistance length [m] (default 1e-5)",
    "spinning_friction_m": "spinning-friction length [m] (default 0)",
    "com_offset_fraction": "centre-of-mass offset toward the insert, in rod lengths (default 0.1)",
    "roughness_slope_rad": "rms slope [rad] of the contact surfaces (default 0.01; 0: ideal flat)",
    "time_step_s": "integration step [s] (default 5e-5 with bullet, 2e-5 with mujoco)",
    "length_scale": "Bullet's internal length unit is 1 / this m (default 100)",
    "solver_iterations": "constraint-solver iterations per step (default 50)",
    "restitution_velocity_threshold_m_s": "Bullet restitutes no approach slower than this [m/s] (default 1e-3)",
    "collision_margin_m": "Bullet's convex collision margin of the rod [m] (default 1e-5)",
    "rod_segments": "Bullet: the cylinder as this many coaxial slices (default 1)",
    "plate_shape": "Bullet's plate: box (default) or plane",
    "engine": "3D engine: bullet (default) or mujoco (the mujoco extra; lone rods only)",
    "contact_time_s": "MuJoCo: undamped half period of its soft contact [s] (default 2e-4)",
}


def _add_model_options(p):
    p.add_argument("--config", help="TOML file with [rod], [engine], [run] tables")
    for name, typ in {**ROD_FLAGS, **ENGINE_FLAGS}.items():
        p.add_argument("--" + name.replace("_", "-"), dest=name, type=typ, default=None, help=FLAG_HELP[name])
    p.add_argument("--frame-rate-hz", dest="frame_rate_hz", type=float, default=None,
                   help="frames per second of the recorded tracks (default 200; divides 1 / time step)")
    p.add_argument("--frequency-hz", dest="frequency_hz", type=float, default=None,
                   help="plate frequency [Hz] (default 75)")
    p.add_argument("--tilt-rad", dest="tilt_rad", type=float, default=None,
                   help="largest initial tilt of a rod's axis [rad] (default 0: released lying)")
    p.add_argument("--aspect-ratio", "--aspect", dest="aspect_ratio", type=float, default=None,
                   help="aspect ratio l / d: the paper's rod stretched along its axis to l = A d "
                        "(Rod.with_aspect_ratio; default its 2.0)")
    p.add_argument("--json", action="store_true", help="print results as JSON on stdout")


MIN_DURATION_S = 0.1     # the shortest run whose statistics can be computed (20 frames)
MAX_SEEDS = 10000


def _check_counts(a) -> None:
    """Errors naming the flag for run lengths and seed counts the statistics cannot use."""
    duration = getattr(a, "duration", None)
    if duration is not None and not (isinstance(duration, float) and math.isfinite(duration)
                                     and MIN_DURATION_S <= duration <= 1e5):
        raise ValueError(f"--duration must be in [{MIN_DURATION_S:g}, 1e5] s (got {duration})")
    seeds = getattr(a, "seeds", None)
    if seeds is not None and not 1 <= seeds <= MAX_SEEDS:
        raise ValueError(f"--seeds must be in [1, {MAX_SEEDS}] (got {seeds})")
    for flag in ("out", "outdir"):
        path = getattr(a, flag, None)
        if path is not None and a.cmd in ("run", "sweep", "wall", "collide", "scan", "plot", "collective"):
            check_output(path, f"--{flag}", folder=(flag == "outdir"))


def _summary_command(sub, name: str, text: str, func) -> None:
    """A subcommand that reads one file and prints its statistics (as JSON with --json)."""
    p = sub.add_parser(name, help=text)
    p.add_argument("file", help="the file to summarise")
    p.add_argument("--json", action="store_true", help="print results as JSON on stdout")
    p.set_defaults(func=func)


def _add_batch_options(p):
    """The output and executor options of the commands that run many worlds."""
    p.add_argument("--out", required=True, help="the HDF5 file to write")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    p.add_argument("--resume", action="store_true", help="skip runs already in --out")


def _base_config(a, gamma: float, duration_s: float, seeds) -> RunConfig:
    known = {"rod": {f.name for f in fields(Rod)}, "engine": {f.name for f in fields(EngineSettings)},
             "run": {"frame_rate_hz", "frequency_hz", "tilt_rad", "spacing_m"}}
    toml = {}
    if getattr(a, "config", None):
        try:
            toml = load_tables(a.config, tuple(known))
        except ValueError as err:
            raise ValueError(f"--config: {err}") from None
    for table, keys in toml.items():
        bad = set(keys) - known[table]
        if bad:
            raise ValueError(f"config: unknown key(s) {sorted(bad)} in [{table}]")
    rod_kw = dict(toml.get("rod", {}))
    eng_kw = dict(toml.get("engine", {}))
    run_kw = dict(toml.get("run", {}))
    for k in ROD_FLAGS:
        if getattr(a, k, None) is not None:
            rod_kw[k] = getattr(a, k)
    for k in ENGINE_FLAGS:
        if getattr(a, k, None) is not None:
            eng_kw[k] = getattr(a, k)
    for k in ("frame_rate_hz", "frequency_hz", "tilt_rad"):
        if getattr(a, k, None) is not None:
            run_kw[k] = getattr(a, k)
    rod = Rod(**rod_kw)
    if getattr(a, "aspect_ratio", None) is not None and not math.isfinite(a.aspect_ratio):
        raise ValueError(f"--aspect must be a finite number (got {a.aspect_ratio})")
    if getattr(a, "aspect_ratio", None) is not None and abs(a.aspect_ratio - rod.aspect_ratio) >= 0.01:
        rod = rod.with_aspect_ratio(a.aspect_ratio)      # within 0.01: the rod as it is
    return RunConfig(gamma=gamma, duration_s=duration_s, seeds=tuple(seeds), rod=rod,
                     settings=EngineSettings(**eng_kw), **run_kw)


def _print(obj, as_json: bool):
    if as_json:
        print(json_text(obj))
    else:
        rows = obj if isinstance(obj, list) else [obj]
        for r in rows:
            print("  ".join(f"{k}={_fmt(v)}" for k, v in r.items()))


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def cmd_run(a):
    from . import io
    from .stats import summarize
    cfg = _base_config(a, a.gamma, a.duration, [a.seed])
    refuse_existing(a.out, a.overwrite)
    with atomic_path(a.out) as tmp:
        io.create(tmp, "run", {"kind": "run", "base": cfg.to_dict()}, overwrite=True)
        for r in simulate(cfg, progress=_bar(cfg.duration_s, a)):
            io.append_run(tmp, cfg.gamma, r)
    _, runs = io.read(a.out)
    _print(summarize(runs, cfg.frequency_hz), a.json)


def _bar(total_s, a):
    from tqdm import tqdm
    bar = tqdm(total=total_s, unit="sim s", disable=not sys.stderr.isatty())
    return lambda ds: bar.update(ds)


def cmd_sweep(a):
    from .sweep import parse_gammas, run_sweep, executor as sweep_executor
    from . import io
    from .stats import summarize
    gammas = parse_gammas(a.gammas)
    if a.seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {a.seeds}")
    base = _base_config(a, gammas[0], a.duration, [0])
    with sweep_executor(a.workers, a.scheduler) as executor:
        run_sweep(a.out, base, gammas, range(a.first_seed, a.first_seed + a.seeds),
                  rods_per_world=a.rods_per_world, executor=executor,
                  overwrite=a.overwrite, resume=a.resume)
    _, runs = io.read(a.out)
    _print(summarize(runs, base.frequency_hz), a.json)


def cmd_scan(a):
    from .experiments.scan import run_scan
    from .sweep import parse_gammas, executor as sweep_executor
    gammas = parse_gammas(a.gammas)
    if a.seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {a.seeds}")
    values = {}
    for name, text in (("restitutions", a.restitutions), ("roughnesses", a.roughnesses)):
        try:
            values[name] = [float(x) for x in text.split(",") if x.strip()]
        except ValueError:
            raise ValueError(f"--{name} must be a comma list of numbers, got {text!r}") from None
    base = _base_config(a, gammas[0], a.duration, [0])
    for e in values["restitutions"]:
        base.rod.replace(restitution=e)            # range checks
    for r in values["roughnesses"]:
        base.rod.replace(roughness_slope_rad=r)
    with sweep_executor(a.workers, a.scheduler) as executor:
        rows = run_scan(a.outdir, base, values["restitutions"], values["roughnesses"], gammas,
                        range(a.first_seed, a.first_seed + a.seeds), executor=executor)
    _print(rows, a.json)


def cmd_summary(a):
    from . import io
    from .stats import summarize
    if not (math.isfinite(a.min_flight_s) and 0.0 <= a.min_flight_s <= 1.0):
        raise ValueError(f"--min-flight-s must be in [0, 1] s (got {a.min_flight_s})")
    config, runs = io.read(a.file)
    f = config["base"]["frequency_hz"]
    _print(summarize(runs, f, a.min_flight_s), a.json)


def cmd_compare_engines(a):
    from .compare import compare_sweeps, markdown_table
    result = compare_sweeps(a.file_a, a.file_b, a.gamma_min, a.gamma_max)
    if a.markdown:
        print(markdown_table(result))
    elif a.json:
        print(json_text(result))
    else:
        _print(result["rows"], False)


def cmd_plot(a):
    from . import io
    from .plots import make_all, nearest_gamma
    from .run import side_view_track
    config, runs = io.read(a.file)
    if not any(abs(g - a.gamma) < 1e-9 for g in runs):
        raise ValueError(f"--gamma {a.gamma:g} is not in {a.file} (it has "
                         f"{', '.join(f'{g:g}' for g in sorted(runs))})")
    outdir = a.outdir or os.path.splitext(a.file)[0] + "_figures"
    track = side_view_track(config["base"], nearest_gamma(runs, a.gamma))
    paths = make_all(config, runs, outdir, track, gamma=a.gamma, overwrite=a.overwrite)
    _print({"figures": paths}, a.json) if a.json else print("\n".join(paths))


def cmd_wall(a):
    from .sweep import parse_gammas, executor as sweep_executor
    from .experiments.wall import run_wall, summarize_wall
    angles = parse_gammas(a.angles, "angles", *stay.ANGLE_RANGE_DEG)     # refined by the release check
    base = _base_config(a, a.gamma, a.duration, [0])
    from dataclasses import replace
    base = replace(base, wall_distance_m=a.distance_l * base.rod.length_m)
    with sweep_executor(a.workers, a.scheduler, own_default=True) as executor:
        run_wall(a.out, base, angles, range(a.first_seed, a.first_seed + a.seeds), executor,
                 overwrite=a.overwrite, resume=a.resume)
    _print(summarize_wall(a.out), a.json)


def cmd_wall_summary(a):
    from .experiments.wall import summarize_wall
    if not os.path.exists(a.file):
        raise FileNotFoundError(f"no such file: {a.file}")
    _print(summarize_wall(a.file), a.json)


def cmd_collide(a):
    from dataclasses import replace
    from .experiments.collision import RELEASE_TILT_RAD, run_collisions, summarize_collisions
    from .sweep import parse_gammas, executor as sweep_executor
    angles = parse_gammas(a.angles, "angles", 0.0, meet.MAX_ANGLE_DEG)
    base = _base_config(a, a.gamma, a.duration, [0, 1])
    if a.tilt_rad is None and base.tilt_rad == 0.0:
        base = replace(base, tilt_rad=RELEASE_TILT_RAD)
    if a.rod_rod_friction is not None:
        if not (math.isfinite(a.rod_rod_friction) and 0.0 < a.rod_rod_friction <= 2.0):
            raise ValueError(f"--rod-rod-friction must be in (0, 2] (got {a.rod_rod_friction})")
        base = replace(base, rod_rod_friction=a.rod_rod_friction)
    with sweep_executor(a.workers, a.scheduler, own_default=True) as executor:
        run_collisions(a.out, base, angles, range(a.first_pair, a.first_pair + a.pairs), executor,
                       separation_l=a.separation_l, overwrite=a.overwrite, resume=a.resume)
    _print_collisions(summarize_collisions(a.out), a.json)


def _print_collisions(result: dict, as_json: bool) -> None:
    if as_json:
        print(json_text({"cases": result["cases"], "by_approach": result["by_approach"]}))
        return
    _print(result["cases"], False)
    for block in result["by_approach"]:
        _print([{"gamma": block["gamma"], **row} for row in block["bins"]], False)


def cmd_collide_summary(a):
    from .experiments.collision import summarize_collisions
    if not os.path.exists(a.file):
        raise FileNotFoundError(f"no such file: {a.file}")
    _print_collisions(summarize_collisions(a.file), a.json)


def _crowd_work(job):
    """One seed of a crowd (a worker's job): (path, config, resume, overwrite) -> its result."""
    from .experiments.crowd import run_crowd
    path, config, resume, overwrite = job
    return run_crowd(path, config, resume=resume and os.path.exists(path), overwrite=overwrite)


def cmd_collective(a):
    from .experiments.crowd import CrowdConfig, seed_path, summary
    from .sweep import executor as sweep_executor, run_worlds
    if not 1 <= a.seeds <= MAX_SEEDS:
        raise ValueError(f"--seeds must be in [1, {MAX_SEEDS}] (got {a.seeds})")
    base = _base_config(a, a.gamma, a.duration, [0])
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    jobs = []
    for seed in seeds:
        config = CrowdConfig(gamma=a.gamma, n_rods=a.n, radius_d=a.radius_d, duration_s=a.duration, seed=seed,
                             rod=base.rod, settings=base.settings, frequency_hz=base.frequency_hz,
                             segment_s=a.segment_s, turn_rate_hz=a.turn_rate_hz,
                             **({"frame_rate_hz": a.frame_rate_hz} if a.frame_rate_hz else {}))
        path = seed_path(a.out, seed, seeds)
        if not a.resume:
            refuse_existing(path, a.overwrite)
        jobs.append((path, config, a.resume, a.overwrite))
    done = []
    with sweep_executor(a.workers, a.scheduler, own_default=True) as executor:
        run_worlds(executor, _crowd_work, jobs, done.append, None, unit="crowd")
    _print([{**summary(r["path"]), "path": r["path"], "elapsed_s": r["elapsed_s"],
             "rod_seconds_per_second": r["rod_seconds_per_second"]} for r in done], a.json)


def cmd_collective_summary(a):
    from .experiments.crowd import summary
    if not os.path.exists(a.file):
        raise FileNotFoundError(f"no such file: {a.file}")
    _print(summary(a.file), a.json)


def cmd_convergence(a):
    from .experiments.convergence import convergence
    base = _base_config(a, a.gamma, a.duration, range(a.seeds))
    res = convergence(base)
    _print(res, a.json)


def cmd_drop(a):
    if not (math.isfinite(a.height_m) and 1e-5 <= a.height_m <= 0.1):
        raise ValueError(f"--height-m must be in [1e-05, 0.1] m (got {a.height_m})")
    cfg = _base_config(a, 0.0, 1.0, [0])
    out = drop_test(cfg.rod, cfg.settings, height_m=a.height_m)
    _print(out, a.json)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rods-bounce", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)

    r = sub.add_parser("run", help="one rod at one Gamma -> HDF5")
    r.add_argument("--gamma", type=float, required=True, help="Gamma = A w^2 / g, 0 to 10")
    r.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    r.add_argument("--seed", type=int, default=0, help="the rod's seed: its initial heading (default %(default)s)")
    r.add_argument("--out", required=True, help="the HDF5 file to write")
    r.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    _add_model_options(r)
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("sweep", help="every (Gamma, seed) in parallel -> one HDF5 file")
    s.add_argument("--gammas", default="1.5:5:0.25", help="start:stop:step or a,b,c")
    s.add_argument("--seeds", type=int, default=8, help="number of seeds")
    s.add_argument("--first-seed", type=int, default=0, help="seed of the first rod (default %(default)s)")
    s.add_argument("--duration", type=float, default=60.0, help="simulated seconds per run")
    s.add_argument("--rods-per-world", type=int, default=8,
                   help="rods simulated side by side in one world, never touching (default %(default)s)")
    _add_batch_options(s)
    _add_model_options(s)
    s.set_defaults(func=cmd_sweep)

    sc = sub.add_parser("scan", help="a Gamma sweep for every (restitution, roughness) pair")
    sc.add_argument("--restitutions", default="0.7,0.8,0.9",
                    help="comma list of contact restitutions (at the reference speed)")
    sc.add_argument("--roughnesses", default="0.01", help="comma list of roughness slopes [rad]")
    sc.add_argument("--gammas", default="1.5:5:0.5", help="start:stop:step or a,b,c")
    sc.add_argument("--seeds", type=int, default=4, help="rods per Gamma and variant (default %(default)s)")
    sc.add_argument("--first-seed", type=int, default=0, help="seed of the first rod (default %(default)s)")
    sc.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    sc.add_argument("--outdir", required=True, help="folder of the sweep files and scan.json")
    sc.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    sc.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    _add_model_options(sc)
    sc.set_defaults(func=cmd_scan)

    m = sub.add_parser("summary", help="statistics per Gamma of a run or sweep file")
    m.add_argument("file", help="a run or sweep file")
    m.add_argument("--min-flight-s", type=float, default=1e-3,
                   help="free flight before a contact for it to count as an impact")
    m.add_argument("--json", action="store_true", help="print results as JSON on stdout")
    m.set_defaults(func=cmd_summary)

    pl = sub.add_parser("plot", help="PNG figures of a sweep file")
    pl.add_argument("file", help="a sweep file")
    pl.add_argument("--gamma", type=float, default=2.0, help="Gamma of the PDF and side-view figures")
    pl.add_argument("--outdir", default=None, help="folder of the figures (default: beside the file)")
    pl.add_argument("--overwrite", action="store_true", help="replace existing figures")
    pl.add_argument("--json", action="store_true", help="print the figures' paths as JSON on stdout")
    pl.set_defaults(func=cmd_plot)

    w = sub.add_parser("wall", help="rods drifting into a wall at given angles -> HDF5 + stay statistics")
    w.add_argument("--gamma", type=float, required=True, help="Gamma = A w^2 / g, 0 to 10")
    twin_options(w, "wall")
    w.add_argument("--first-seed", type=int, default=0, help="seed of the first rod of each angle (default %(default)s)")
    _add_batch_options(w)
    _add_model_options(w)
    w.set_defaults(func=cmd_wall)

    _summary_command(sub, "wall-summary", "stay statistics per (Gamma, aspect ratio, angle) of a wall file",
                     cmd_wall_summary)

    co = sub.add_parser("collide", help="pairs of rods drifting into each other at given approach "
                                        "angles -> HDF5 + collision statistics")
    co.add_argument("--gamma", type=float, required=True, help="Gamma = A w^2 / g, 0 to 10")
    twin_options(co, "collide")
    co.add_argument("--first-pair", type=int, default=0, help="index of the first pair of each angle (default %(default)s)")
    co.add_argument("--rod-rod-friction", type=float, default=None,
                    help="Coulomb coefficient of rod on rod (default 0.3, nylon on nylon)")
    _add_batch_options(co)
    _add_model_options(co)
    co.set_defaults(func=cmd_collide)

    _summary_command(sub, "collide-summary", "collision statistics per (Gamma, approach angle) of a collision "
                                             "file, and against the measured approach angle", cmd_collide_summary)

    cr = sub.add_parser("collective", help="N colliding rods in a circular container at one Gamma -> an H5MD "
                                           "file of the projected motion with the 3D tracks beside it, per seed")
    cr.add_argument("--gamma", type=float, required=True, help="dimensionless plate acceleration")
    cr.add_argument("--n", type=int, required=True, help="number of rods")
    cr.add_argument("--radius-d", dest="radius_d", type=float, required=True,
                    help="container radius in rod diameters")
    cr.add_argument("--duration", type=float, default=60.0, help="simulated time [s] (default %(default)s)")
    cr.add_argument("--seeds", type=int, default=1, help="independent crowds (default %(default)s)")
    cr.add_argument("--first-seed", dest="first_seed", type=int, default=0, help="seed of the first crowd")
    cr.add_argument("--segment-s", dest="segment_s", type=float, default=1.0,
                    help="the world is rebuilt from its exact state and checkpointed every this many "
                         "seconds (default %(default)s)")
    cr.add_argument("--turn-rate-hz", dest="turn_rate_hz", type=float, default=2500.0,
                    help="mean rate of the random turns of the whole world (default %(default)s)")
    _add_batch_options(cr)
    _add_model_options(cr)
    cr.set_defaults(func=cmd_collective)

    _summary_command(sub, "collective-summary", "standing and climbing rods of a 3D crowd file",
                     cmd_collective_summary)

    ce = sub.add_parser("compare-engines", help="two sweeps of the rod (two engines, or two settings) side by "
                                                "side per Gamma, with errors over seeds and z-scores")
    ce.add_argument("file_a", help="the first sweep file (z-scores are b - a)")
    ce.add_argument("file_b", help="the second sweep file")
    ce.add_argument("--gamma-min", type=float, default=1.5, help="smallest Gamma compared (default %(default)s)")
    ce.add_argument("--gamma-max", type=float, default=5.0, help="largest Gamma compared (default %(default)s)")
    ce.add_argument("--markdown", action="store_true", help="print a Markdown table instead of rows")
    ce.add_argument("--json", action="store_true", help="print results as JSON on stdout")
    ce.set_defaults(func=cmd_compare_engines)

    c = sub.add_parser("convergence", help="rerun with half the time step and tighter settings")
    c.add_argument("--gamma", type=float, required=True, help="Gamma = A w^2 / g, 0 to 10")
    c.add_argument("--duration", type=float, default=30.0, help="simulated seconds per rod (default %(default)s)")
    c.add_argument("--seeds", type=int, default=4, help="rods (default %(default)s)")
    _add_model_options(c)
    c.set_defaults(func=cmd_convergence)

    d = sub.add_parser("drop", help="drop test: effective restitution at the chosen step")
    d.add_argument("--height-m", type=float, default=2e-3,
                   help="gap under the flat rod at its release [m] (default %(default)s)")
    _add_model_options(d)
    d.set_defaults(func=cmd_drop)
    return strict(p)


def main(argv=None) -> int:
    parser = build_parser()
    a = parser.parse_args(argv)

    def body():
        _check_counts(a)
        a.func(a)
    return guarded(f"rods-bounce {a.cmd}", body, (ValueError, OSError, RunError), flags(parser))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

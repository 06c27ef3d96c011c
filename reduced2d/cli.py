"""``rods-collective``: 2D collective runs (run, resume, info, analyze, plot, movie, wall, export)."""
from __future__ import annotations

import argparse
import sys


from rods_common import collision as meet, wall as stay
from rods_common.cli import error_line, flags, json_text, strict, twin_options
from rods_common.files import check_output

from . import config as cfg
from . import drive_table, runner, trajectory
from .params import ModelParams, ParameterError, RunParams, declared
from .simulation import SimulationError
from .window import PAPER_TAU_T0

PROG = "rods-collective"

def overrides(model_class=ModelParams, run_class=RunParams) -> dict:
    """{flags: (table, key, type, help)} of ``run``: the declared parameters' options
    (reduced2d.params.parameter; a flag and its aliases) and the area fraction, which the
    configuration turns into N."""
    out = {}
    for cls, f in declared(model_class, run_class):
        flag = f.metadata["flag"]
        if flag:
            out[(flag,) if isinstance(flag, str) else tuple(flag)] = (
                "model" if cls is model_class else "run", f.name, int if f.metadata["integer"] else float,
                f.metadata["help"])
    out[("--area-fraction",)] = ("model", "area_fraction", float, "projected area fraction (instead of --n)")
    return out


OVERRIDES = overrides()


def _parser():
    p = argparse.ArgumentParser(prog=PROG, description="2D self-propelled polar rods in a circular container "
                                "(units: d, m, t0 = sqrt(d/g)).")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="a new run from random initial positions")
    run.add_argument("--config", help="TOML file with [model] and [run] tables")
    for names, (_, key, typ, help_) in OVERRIDES.items():
        run.add_argument(*names, dest=key, type=typ, default=None, help=help_)
    run.add_argument("--gamma", type=float, default=None,
                     help="take the drive at this Gamma (and the run's aspect ratio) from a "
                          "calibration (interpolated; explicit flags still win)")
    run.add_argument("--calibration", default=None,
                     help="calibration file for --gamma (default: the shipped one)")
    run.add_argument("--extrapolate", action="store_true",
                     help="allow --gamma outside the calibrated range")
    run.add_argument("--noise", choices=drive_table.NOISE_CHOICES, default=None,
                     help="with --gamma: 'all' (default) every calibrated channel (axial, "
                          "perpendicular and heading noise, rotational friction); 'axial' the "
                          "paper's model (F, V, friction only)")
    run.add_argument("--out", default="collective.h5", help="trajectory file (H5MD); default %(default)s")
    run.add_argument("--no-figures", action="store_true",
                     help="skip the snapshot and rho(r/R) figures written beside the trajectory")
    run.add_argument("--overwrite", action="store_true", help="replace an existing output")
    resume = sub.add_parser("resume", help="continue a stopped run from its last checkpoint")
    resume.add_argument("file", help="the trajectory file of the stopped run")
    resume.add_argument("--t-end", type=float, default=None, help="run on to this time (t0)")
    for sp in (run, resume):
        sp.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
        sp.add_argument("--json", action="store_true", help="print the summary as JSON")
        sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep = sub.add_parser("sweep", help="a grid of runs with their analyses (resumable)")
    sweep.add_argument("config", help="TOML file with [model], [run] and a [sweep] table of lists")
    sweep.add_argument("--out", required=True, help="folder for the points and index.h5")
    sweep.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    sweep.add_argument("--scheduler", default=None, help="address of a dask.distributed scheduler")
    sweep.add_argument("--json", action="store_true", help="print the index rows as JSON")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    info = sub.add_parser("info", help="what a trajectory file holds")
    info.add_argument("file", help="a trajectory file (H5MD)")
    info.add_argument("--json", action="store_true", help="print as JSON")
    ana = sub.add_parser("analyze", help="the paper's collective measures of a trajectory")
    ana.add_argument("file", help="a trajectory file (H5MD)")
    ana.add_argument("--json", action="store_true", help="print as JSON")
    plot = sub.add_parser("plot", help="figures like the paper's Figs. 2-4 (PNG)")
    plot.add_argument("file", help="a trajectory file (H5MD)")
    plot.add_argument("--outdir", default=".", help="folder for the PNG files (default: here)")
    movie = sub.add_parser("movie", help="a GIF or MP4 of the run, heavy ends dark")
    movie.add_argument("file", help="a trajectory file (H5MD)")
    movie.add_argument("out", help="output .gif or .mp4")
    movie.add_argument("--every", type=int, default=1, help="use every n-th frame")
    movie.add_argument("--fps", type=float, default=20.0, help="frames per second")
    movie.add_argument("--dpi", type=float, default=100.0, help="resolution")
    movie.add_argument("--no-progress", action="store_true", help="no progress bar")
    wall = sub.add_parser("wall", help="single calibrated rods drifting into a flat wall: their stays "
                                       "(the 2D side of rods-bounce wall)")
    coll = sub.add_parser("collide", help="pairs of calibrated rods drifting into each other: their "
                                          "collisions (the 2D side of rods-bounce collide)")
    for sp, experiment in ((wall, "wall"), (coll, "collide")):
        twin_options(sp, experiment)
        sp.add_argument("--gamma", type=float, required=True, help="calibrated Gamma of the drive")
        sp.add_argument("--aspect-ratio", "--aspect", dest="aspect", type=float, default=2.0,
                        help="aspect ratio A_r (default %(default)s)")
        sp.add_argument("--seed", type=int, default=0, help="random seed")
        sp.add_argument("--calibration", default=None, help="calibration file (default: the shipped one)")
        sp.add_argument("--noise", choices=drive_table.NOISE_CHOICES, default="all",
                        help="every calibrated noise channel (default) or the axial drive only")
        sp.add_argument("--extrapolate", action="store_true", help="allow Gamma or A_r outside the calibration")
        sp.add_argument("--json", action="store_true", help="print the results as JSON")
    wall.add_argument("--wall-friction", type=float, default=None,
                      help="Coulomb coefficient of the wall (default: the model's)")
    coll.add_argument("--sample-interval", type=float, default=0.25,
                      help="time between the samples the collisions are measured on (t0; default 0.25)")
    export = sub.add_parser("export", help="the trajectory as GSD, for OVITO, freud and HOOMD's tools")
    export.add_argument("file", help="a trajectory file (H5MD)")
    export.add_argument("out", help="output .gsd file")
    export.add_argument("--every", type=int, default=1, help="use every n-th frame")
    for sp in (plot, movie, export):
        sp.add_argument("--json", action="store_true", help="print what was written as JSON")
    for sp in (ana, plot):
        sp.add_argument("--from-time", type=float, default=None,
                        help="skip frames before this time (t0); default: where the fraction of rods "
                             "at the wall stops changing")
        sp.add_argument("--tau", type=float, default=None,
                        help=f"displacement time for velocities (t0); default the paper's 5 s = "
                             f"{PAPER_TAU_T0:.0f} t0, or half the analysed span if shorter")
    for sp in (plot, movie, export):
        sp.add_argument("--overwrite", action="store_true", help="replace existing outputs")
    return strict(p)


def _analyze(path, from_time, tau):
    from .analysis import measure_file
    result = measure_file(path, from_time, tau)
    result["input"] = {"file": str(path)}
    return result


def _sweep(args):
    from rods_common.executors import executor
    from .sweep import run_sweep
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be >= 1 (got {args.workers})")
    data = cfg.load_toml(args.config, extra_tables=("sweep", "calibration"))
    with executor(args.workers, args.scheduler) as ex:
        rows = run_sweep(data, args.out, ex, progress=not args.no_progress)
    return {"points": rows}


def _calibrated_rods(args, max_angle: float, wall_friction=None):
    """(angles, model, t0 in s) of the single-rod experiments: ``--angles`` in [0, max_angle],
    the calibrated drive at ``--gamma`` and ``--aspect``."""
    from rods_common.ranges import parse_values
    try:
        angles = parse_values(args.angles, "--angles", 0.0, max_angle)
    except ValueError as err:
        raise ParameterError(str(err)) from None
    table = drive_table.load(args.calibration)
    drive = table.at(args.gamma, args.aspect, extrapolate=args.extrapolate, noise=args.noise)
    if wall_friction is not None:
        drive["wall_friction_coefficient"] = wall_friction
    return angles, ModelParams(aspect_ratio=args.aspect, **drive), table.time_unit_s()


def _t0_units(duration_s: float, t0_s: float) -> float:
    """``--duration`` [s] in t0; ParameterError naming the flag outside [0.1, 1e5] s."""
    import math
    if not (math.isfinite(duration_s) and 0.1 <= duration_s <= 1e5):
        raise ParameterError(f"--duration must be in [0.1, 1e5] s (got {duration_s})")
    return duration_s / t0_s


def _wall(args):
    from .experiments.wall import wall_summary
    angles, model, t0_s = _calibrated_rods(args, stay.ANGLE_RANGE_DEG[1], args.wall_friction)   # 90 refused by the release check
    return wall_summary(model, args.gamma, angles, args.seeds, _t0_units(args.duration, t0_s), t0_s,
                        distance_l=args.distance_l, seed=args.seed)


def _collide(args):
    from .experiments.collision import collide_summary
    angles, model, t0_s = _calibrated_rods(args, meet.MAX_ANGLE_DEG)
    return collide_summary(model, args.gamma, angles, args.pairs, _t0_units(args.duration, t0_s), t0_s,
                           separation_l=args.separation_l, seed=args.seed,
                           sample_interval=args.sample_interval)


def _info(path):
    with trajectory.Trajectory(path) as t:
        conf, times = t.config, t.times
        return {"file": path, "n_rods": conf["model"]["n_rods"], "frames": t.frames,
                "first_time": float(times[0]) if times.size else None,
                "last_time": float(times[-1]) if times.size else None,
                "seed": t.seed, "versions": t.versions, "parameters": conf}


def _print(result, as_json):
    if as_json:
        print(json_text(result, indent=2))
    elif isinstance(result, list):                  # rows: one line each
        for row in result:
            print("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                            for k, v in row.items() if not isinstance(v, list)))
    else:
        for key, value in result.items():
            if isinstance(value, dict):
                scalars = {k: v for k, v in value.items() if not isinstance(v, (list, dict))}
                if scalars:
                    print(f"{key:>26}: " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                                    for k, v in scalars.items()))
            else:
                print(f"{key:>26}: {value}")


def _calibration(args):
    """The [calibration] table of --gamma, --calibration, --noise, --extrapolate (None
    without --gamma)."""
    if args.gamma is None:
        if args.calibration or args.extrapolate or args.noise:
            raise ParameterError("--calibration, --extrapolate and --noise need --gamma")
        return None
    return {"gamma": args.gamma, "file": args.calibration, "noise": args.noise or "all",
            "extrapolate": args.extrapolate}


def _check_folder(path, flag, folder=False):
    """ParameterError naming ``flag`` unless ``path`` can be written (its folder exists and is
    writable; ``path`` is not a folder, or with ``folder`` not a file)."""
    try:
        check_output(path, flag, folder)
    except ValueError as err:
        raise ParameterError(str(err)) from None


def _set_threads(n):
    if n is not None:
        from .simulation import use_threads
        use_threads(n)


def main(argv=None):
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "run":
            _set_threads(args.threads)
            if args.n_rods is not None and args.area_fraction is not None:
                raise ParameterError("--n and --area-fraction exclude each other")
            data = dict(cfg.load_toml(args.config, extra_tables=("calibration",)) if args.config else {})
            if _calibration(args):
                data["calibration"] = _calibration(args)
            overrides = {f"{t}__{k}": getattr(args, k) for t, k, _, _ in OVERRIDES.values()}
            model, run, conf = cfg.build(data, **overrides)
            _check_folder(args.out, "--out")
            if not args.no_figures:
                from .figures import overview_paths
                overview_paths(args.out, args.overwrite)      # refuse before running
            result = runner.start(model, run, conf, args.out, args.overwrite, not args.no_progress)
            if not args.no_figures:
                from .figures import write_overview
                result["figures"] = ", ".join(write_overview(args.out, args.overwrite))
        elif args.command == "resume":
            _set_threads(args.threads)
            result = runner.resume(args.file, args.t_end, not args.no_progress)
        elif args.command == "sweep":
            _check_folder(args.out, "--out", folder=True)
            result = _sweep(args)
        elif args.command == "analyze":
            result = _analyze(args.file, args.from_time, args.tau)
        elif args.command == "plot":
            from .figures import write_figures
            _check_folder(args.outdir, "--outdir", folder=True)   # made if its parent exists
            result = {"figures": write_figures(args.file, args.outdir, args.from_time, args.tau,
                                               args.overwrite)}
        elif args.command == "movie":
            from .movie import write_movie
            _check_folder(args.out, "out")
            frames = write_movie(args.file, args.out, args.every, args.fps, args.dpi,
                                 not args.no_progress, args.overwrite)
            result = {"movie": args.out, "frames": frames}
        elif args.command == "wall":
            result = _wall(args)
        elif args.command == "collide":
            result = _collide(args)
            if not args.json:                       # the cases, then the bins, one line each
                result = result["cases"] + [{"gamma": b["gamma"], **row} for b in result["by_approach"]
                                            for row in b["bins"]]
        elif args.command == "export":
            from .export import write_gsd
            _check_folder(args.out, "out")
            if not args.out.endswith(".gsd"):
                raise ParameterError(f"out must end in .gsd (got {args.out!r})")
            result = {"gsd": args.out, "frames": write_gsd(args.file, args.out, args.every,
                                                            args.overwrite)}
        else:
            result = _info(args.file)
    except runner.Interrupted as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"{PROG} {args.command}: interrupted; the files written so far are kept", file=sys.stderr)
        return 130
    except (ParameterError, FileExistsError, trajectory.NotOurFileError, SimulationError,
            drive_table.CalibrationError) as err:
        print(f"{PROG} {args.command}: error: {error_line(err, flags(parser))}", file=sys.stderr)
        return 2
    except OSError as err:                  # the file system refused: name the path
        print(f"{PROG} {args.command}: error: {error_line(err, flags(parser))}", file=sys.stderr)
        return 2
    _print(result, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())

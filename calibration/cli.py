"""Command line: ``rods-calibrate`` (also ``python -m calibration``).

  rods-calibrate run [--gammas 1.5:5:0.25] [--seeds 8] [--duration 60] --out FILE
  rods-calibrate run --from-sweep SWEEP.h5 --out FILE
  rods-calibrate show [FILE] [--gamma G] [--json]      (no FILE: the shipped default)
  rods-calibrate plot [FILE] [--outdir DIR]

Errors exit with status 2 and one line on stderr; outputs are never replaced without
--overwrite.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import sys

from rods_common.cli import error_line, flags, json_text, strict
from rods_common.files import check_output, refuse_existing

FIT_FREE = ("drive_mean", "drive_variance", "friction", "noise_time")


def _floats(text, name):
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name} must be a comma list of numbers (got {text!r})") from None
    if not vals:
        raise ValueError(f"{name} must hold at least one number (got {text!r})")
    return vals


def _parser():
    p = argparse.ArgumentParser(prog="rods-calibrate",
                                description="Fit the 2D drive (F, V, ...) at each Gamma to the 3D "
                                            "bouncing rod; show and plot calibration files.")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="3D sweep (or an existing one) -> calibration file")
    run.add_argument("--out", required=True, help="calibration file to write (JSON)")
    run.add_argument("--from-sweep", nargs="+", default=None, metavar="SWEEP",
                     help="reuse these bouncing3d sweep files (one per aspect ratio) instead of "
                          "running sweeps")
    run.add_argument("--aspect-ratios", default="1.1,1.5,2,3,4",
                     help="aspect ratios of the 3D rods to sweep and calibrate (comma list; "
                          "2 is the paper's rod, the others it stretched along its axis)")
    run.add_argument("--sweep-dir", help="folder of the 3D sweeps, one per aspect ratio, resumed "
                                         "if present (default: OUT.sweeps)")
    run.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    run.add_argument("--gammas", default=None,
                     help="'start:stop:step' or a comma list (default 1.5:5:0.25; with "
                          "--from-sweep: every Gamma of the sweep)")
    run.add_argument("--seeds", type=int, default=8, help="3D seeds per Gamma (default 8)")
    run.add_argument("--duration", type=float, default=60.0, help="3D run length [s] (default 60)")
    run.add_argument("--workers", type=int, default=None, help="processes for the 3D sweep")
    run.add_argument("--taus", default=",".join(map(str, (0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5))),
                     help="intervals tau [s] of the fit (comma list)")
    run.add_argument("--free", default="drive_mean,drive_variance,friction",
                     help=f"fitted parameters, drive_mean and drive_variance always (from "
                          f"{','.join(FIT_FREE)}; default %(default)s)")
    run.add_argument("--friction", "--gamma-friction", type=float, default=5.0,
                     help="friction gamma (m/t0) when it is not fitted (default %(default)s)")
    run.add_argument("--noise-time", "--tau-noise", type=float, default=0.6,
                     help="noise time tau_xi (t0) when it is not fitted (default %(default)s, ~one plate period)")
    run.add_argument("--bootstrap", type=int, default=100, help="bootstrap resamples of the seeds")
    run.add_argument("--seed", type=int, default=0, help="seed of the bootstrap")
    run.add_argument("--overwrite", action="store_true", help="replace existing outputs")
    run.add_argument("--json", action="store_true", help="print the table as JSON on stdout")
    show = sub.add_parser("show", help="print a calibration (default: the shipped one)")
    show.add_argument("file", nargs="?", default=None, help="a calibration file (default: the shipped one)")
    show.add_argument("--gamma", type=float, default=None, help="only this calibrated Gamma")
    show.add_argument("--json", action="store_true", help="print as JSON on stdout")
    clo = sub.add_parser("closure", help="free 2D rods with each row's parameters against the 3D "
                                         "rod: W1 / spread per channel and tau")
    clo.add_argument("file", nargs="?", default=None, help="a calibration file (default: the shipped one)")
    clo.add_argument("--aspect-ratio", type=float, default=None, help="only this aspect ratio")
    clo.add_argument("--gamma", type=float, default=None, help="only this Gamma")
    clo.add_argument("--rods", type=int, default=200, help="free 2D rods per row (default 200)")
    clo.add_argument("--duration", type=float, default=22.0,
                     help="2D time per rod [s], converted with the calibration's t0 (default %(default)s, "
                          "1000 t0 of the paper's rod)")
    clo.add_argument("--json", action="store_true", help="print as JSON on stdout")
    wc = sub.add_parser("wall-compare", help="a rods-bounce wall file against the calibrated 2D rods "
                                             "at the same wall (docs/contacts.md)")
    cc = sub.add_parser("collide-compare", help="a rods-bounce collide file against pairs of calibrated "
                                                "2D rods (docs/contacts.md)")
    cv = sub.add_parser("collective-compare", help="rods-bounce collective files (one per seed) against the "
                                                   "calibrated 2D model from the same start (docs/collective3d.md)")
    cv.add_argument("files", nargs="+", help="rods-bounce collective files, one per seed")
    cv.add_argument("--calibration", default=None, help="calibration file (default: the shipped one)")
    cv.add_argument("--noise", choices=("all", "axial"), default="all", help="2D noise channels")
    cv.add_argument("--from-fraction", type=float, default=0.5,
                    help="the compared window starts at this fraction of the run (default %(default)s)")
    cv.add_argument("--keep", default=None, help="folder to keep the 2D twins in (default: none kept)")
    cv.add_argument("--json", action="store_true", help="print as JSON on stdout")
    cv.add_argument("--wall-friction", type=float, default=None,
                    help="Coulomb coefficient of the 2D wall (default: the 2D model's)")
    cv.add_argument("--restitution", type=float, default=None,
                    help="rod-rod restitution of the 2D rods (default: the 2D model's)")
    for sp, kind in ((wc, "wall"), (cc, "collide")):
        sp.add_argument("file", help=f"a rods-bounce {kind} file")
        sp.add_argument("--calibration", default=None, help="calibration file (default: the shipped one)")
        sp.add_argument("--noise", choices=("all", "axial"), default="all", help="2D noise channels")
        sp.add_argument("--seed", type=int, default=0, help="seed of the 2D runs")
        sp.add_argument("--json", action="store_true", help="print as JSON on stdout")
    wc.add_argument("--wall-friction", type=float, default=None,
                    help="Coulomb coefficient of the 2D wall (default: the 2D model's)")
    cc.add_argument("--restitution", type=float, default=None,
                    help="rod-rod restitution of the 2D rods (default: the 2D model's)")
    cc.add_argument("--friction-coefficient", type=float, default=None,
                    help="rod-rod Coulomb coefficient of the 2D rods (default: the 2D model's)")
    plot = sub.add_parser("plot", help="figures of a calibration (default: the shipped one)")
    plot.add_argument("file", nargs="?", default=None, help="a calibration file (default: the shipped one)")
    plot.add_argument("--outdir", default=".", help="directory of the PNG files (default .)")
    plot.add_argument("--overwrite", action="store_true", help="replace existing figures")
    plot.add_argument("--json", action="store_true", help="print the figure paths as JSON")
    return strict(p)


def _summary(data, gamma=None, source="the calibration"):
    """The JSON of ``show``: one entry per calibrated Gamma, units and provenance."""
    from reduced2d import drive_table
    rows = data["gammas"]
    if gamma is not None:
        rows = [drive_table.DriveTable(data, source).row(gamma)]
    from .table import SI_NAMES
    keep = ("aspect_ratio", "gamma", *(k + e for k in SI_NAMES for e in ("", "_err")),
            "perpendicular_chi2", "chi2", "dof", "heading_chi2", "n_seeds", "locked_seeds", "misfit", "si")
    from .fit import at_bound
    out_rows = []
    for r in rows:
        e = {k: r.get(k) for k in keep}
        e["at_bound"] = r["at_bound"] if "at_bound" in r else at_bound(r)   # tables made before the flag
        for name in e["at_bound"]:
            e[name + "_err"] = None
        si = r.get("si") or {}
        e["rotational_diffusion_rad2_s"] = si.get("rotational_diffusion_rad2_s")
        e["rotational_diffusion_err_rad2_s"] = si.get("rotational_diffusion_rad2_s_err")
        out_rows.append(e)
    return {"aspect_ratios": data.get("aspect_ratios"), "gammas": out_rows,
            "units": data["units"], "fitted": data.get("fitted"), "fixed": data.get("fixed"),
            "distance": data.get("distance"),
            "excluded": [{"aspect_ratio": r.get("aspect_ratio"), "gamma": r["gamma"],
                          "reason": r.get("excluded")} for r in data.get("excluded", [])],
            "provenance": data.get("provenance")}


def _text(summary):
    lines = [f"{'A_r':>4} {'Gamma':>6} {'F':>9} {'+-':>8} {'V':>10} {'+-':>9} {'gamma':>7} {'+-':>6} "
             f"{'g_perp':>7} {'tau_xi':>6} {'chi2/dof':>8} {'KS max':>6}  {'F [N]':>9} {'V [N^2]':>9} "
             f"{'D_r [rad^2/s]':>13}  at bound"]
    for r in summary["gammas"]:
        ks = max(m["ks"] for m in r["misfit"]) if r.get("misfit") else float("nan")
        dr = r.get("rotational_diffusion_rad2_s")
        lines.append(f"{r['aspect_ratio']:4.3g} {r['gamma']:6.3g} {r['drive_mean']:9.4g} {r['drive_mean_err'] or 0:8.2g} {r['drive_variance']:10.4g} "
                     f"{r['drive_variance_err'] or 0:9.2g} {r['friction']:7.4g} {r['friction_err'] or 0:6.2g} "
                     f"{r.get('friction_perpendicular') or r['friction']:7.4g} {r['noise_time']:6.3g} {r['chi2'] / max(r['dof'], 1):8.3g} {ks:6.3f}  "
                     f"{r['si']['drive_mean_N']:9.3e} {r['si']['drive_variance_N2']:9.3e} "
                     f"{dr if dr is not None else float('nan'):13.3g}  {', '.join(r['at_bound']) or '-'}")
    for e in summary["excluded"]:
        lines.append(f"{e['aspect_ratio'] or float('nan'):4.3g} {e['gamma']:6.3g} excluded: {e['reason']}")
    lines.append("units: " + ", ".join(f"{k}={v}" for k, v in summary["units"].items()))
    return "\n".join(lines)


def _sweep_provenance(path):
    """Name, checksum, creation time and versions of the sweep file."""
    import hashlib
    import h5py
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    with h5py.File(path, "r") as f:
        attrs = {k: f.attrs[k] for k in ("created", "versions") if k in f.attrs}
    out = {"sweep_file": os.path.basename(path), "sweep_sha256": h.hexdigest(),
           "sweep_created": str(attrs.get("created", ""))}
    if "versions" in attrs:
        out["sweep_versions"] = json.loads(attrs["versions"])
    return out


def cmd_run(a):
    from reduced2d import drive_table
    from . import table
    if not 1 <= a.seeds <= 10000:
        raise ValueError(f"--seeds must be in [1, 10000] (got {a.seeds})")
    if not (0.1 <= a.duration <= 1e5):
        raise ValueError(f"--duration must be in [0.1, 1e5] s (got {a.duration})")
    if not 2 <= a.bootstrap <= 100000:
        raise ValueError(f"--bootstrap must be in [2, 100000] (got {a.bootstrap})")
    if a.seed < 0:
        raise ValueError(f"--seed must be >= 0 (got {a.seed})")
    if a.gammas is not None and not a.gammas.strip():
        raise ValueError("--gammas must not be empty (leave it out for every Gamma)")
    from rods_common.files import check_output
    check_output(a.out, "--out")
    from reduced2d.drive_table import V2_NAMES
    free = tuple(V2_NAMES.get(x.strip(), x.strip()) for x in a.free.split(",") if x.strip())
    taus_s = tuple(_floats(a.taus, "taus"))
    refuse_existing(a.out, a.overwrite)
    settings = {"taus_s": taus_s, "free": free, "friction": a.friction,
                "noise_time": a.noise_time, "n_boot": a.bootstrap, "seed": a.seed}
    from . import fit
    fit.FitSettings(taus=taus_s, free=free, friction=a.friction,
                    noise_time=a.noise_time, n_boot=a.bootstrap)      # check before a long sweep
    from bouncing3d.sweep import parse_gammas
    gammas = parse_gammas(a.gammas) if a.gammas else None
    sweeps = a.from_sweep or _run_sweeps(a, gammas or parse_gammas("1.5:5:0.25"))
    command = "rods-calibrate " + " ".join(shlex.quote(x) for x in a.argv)
    jobs = [(sweep, settings, gammas, command) for sweep in sweeps]
    if len(jobs) == 1:
        tables = [_fit_one(*jobs[0])]
    else:                          # one process per sweep (aspect ratio), as many as cores
        from bouncing3d.sweep import executor
        with executor(a.workers, own_default=True) as ex:
            tables = list(ex.map(_fit_one, *zip(*jobs)))
    data = table.merge(tables)
    drive_table.write(a.out, data, overwrite=a.overwrite)
    summary = _summary(data)
    print(json_text(summary) if a.json else _text(summary))


def _fit_one(sweep, settings, gammas, command) -> dict:
    """The calibration table of one sweep file (one aspect ratio)."""
    from bouncing3d import io
    from . import table
    config, runs = io.read(sweep)
    if not runs:
        raise ValueError(f"sweep {sweep} holds no complete run")
    prov = {"command": command, **_sweep_provenance(sweep)}
    return table.fit_sweep(config, runs, settings, gammas, provenance=prov)


def _run_sweeps(a, gammas) -> list:
    """Run (or resume) the 3D sweep of every --aspect-ratios rod on one executor (local
    processes, or the dask cluster of --scheduler); returns their paths."""
    from bouncing3d.rod import Rod
    from bouncing3d.run import RunConfig
    from bouncing3d.sweep import run_sweep, executor
    aspects = _floats(a.aspect_ratios, "aspect-ratios")
    rods = {x: Rod() if abs(x - Rod().aspect_ratio) < 0.01 else Rod().with_aspect_ratio(x)
            for x in aspects}                                      # range checks first
    folder = a.sweep_dir or a.out + ".sweeps"
    os.makedirs(folder, exist_ok=True)
    paths = []
    with executor(a.workers, a.scheduler, own_default=True) as ex:
        for x, rod in rods.items():
            path = os.path.join(folder, f"aspect_{x:g}.h5")
            run_sweep(path, RunConfig(gamma=gammas[0], duration_s=a.duration, rod=rod), gammas,
                      range(a.seeds), executor=ex, resume=True)
            paths.append(path)
    return paths


def cmd_show(a):
    from reduced2d import drive_table
    data = drive_table.read(a.file)
    summary = _summary(data, a.gamma, a.file or str(drive_table.DEFAULT_PATH))
    print(json_text(summary) if a.json else _text(summary))


def cmd_closure(a):
    from reduced2d import drive_table
    from .closure import closure, MAX_RELATIVE_W1
    if not 1 <= a.rods <= 100000:
        raise ValueError(f"--rods must be in [1, 100000] (got {a.rods})")
    if not (math.isfinite(a.duration) and 0.1 <= a.duration <= 1e5):
        raise ValueError(f"--duration must be in [0.1, 1e5] s (got {a.duration})")
    table = drive_table.load(a.file)
    data, duration_t0 = table.data, a.duration / table.time_unit_s()
    rows = [r for r in data["gammas"]
            if (a.aspect_ratio is None or abs(r["aspect_ratio"] - a.aspect_ratio) < 1e-9)
            and (a.gamma is None or abs(r["gamma"] - a.gamma) < 1e-9)]
    if not rows:
        raise ValueError("no calibrated row matches --aspect-ratio / --gamma")
    if any("quantiles_3d" not in r for r in rows):
        raise ValueError("this calibration stores no 3D quantiles (made before the closure "
                         "existed): refit it with rods-calibrate run")
    out = []
    for r in rows:
        try:
            channels = closure(r, n_rods=a.rods, duration=duration_t0)
        except ValueError as err:
            raise ValueError(f"--duration {a.duration:g} s = {duration_t0:.4g} t0: {err}") from None
        for c in channels:
            out.append({"aspect_ratio": r["aspect_ratio"], "gamma": r["gamma"], **c,
                        "holds": bool(c["relative"] <= MAX_RELATIVE_W1)})
    if a.json:
        print(json_text(out))
    else:
        print(f"{'A_r':>4} {'Gamma':>6} {'tau [t0]':>9} {'channel':>14} {'W1/spread':>9}")
        for c in out:
            print(f"{c['aspect_ratio']:4.3g} {c['gamma']:6.3g} {c['tau']:9.4g} {c['channel']:>14} "
                  f"{c['relative']:9.3f}{'' if c['holds'] else '  > ' + str(MAX_RELATIVE_W1)}")


def _check_inputs(paths, seed=None) -> None:
    """The 3D files a comparison reads exist, and its 2D seed is >= 0."""
    for path in paths:
        if not os.path.exists(path):
            raise FileNotFoundError(f"no such file: {path}")
    if seed is not None and seed < 0:
        raise ValueError(f"--seed must be >= 0 (got {seed})")


def cmd_wall_compare(a):
    from .contacts import compare
    _check_inputs([a.file], a.seed)
    rows = compare(a.file, a.calibration, a.noise, a.seed, a.wall_friction)
    if a.json:
        print(json_text(rows))
        return
    for r in rows:
        res = r["residence_time_s"]
        esc = r["escape_fraction"]
        print(f"Gamma={r['gamma']:g} A_r={r['aspect_ratio']:g} angle={r['angle_deg']:g}: residence "
              f"3D {_pm(res['3d'], res['3d_err'])} s, 2D {_pm(res['2d'], res['2d_err'])} s; escaped "
              f"3D {_pm(esc['3d'], esc['3d_err'])}, 2D {_pm(esc['2d'], esc['2d_err'])}")


def cmd_collide_compare(a):
    from .contacts import compare_collisions
    _check_inputs([a.file], a.seed)
    contact = {k: getattr(a, k) for k in ("restitution", "friction_coefficient") if getattr(a, k) is not None}
    out = compare_collisions(a.file, a.calibration, a.noise, a.seed, contact)
    if a.json:
        print(json_text(out))
        return
    for r in out["cases"]:
        turn, contact = r["heading_change_abs_deg"], r["contact_time_s"]
        print(f"Gamma={r['gamma']:g} A_r={r['aspect_ratio']:g} angle={r['angle_deg']:g}: |turn| "
              f"3D {_pm(turn['3d'], turn['3d_err'])} deg, 2D {_pm(turn['2d'], turn['2d_err'])} deg; "
              f"in contact 3D {_pm(contact['3d'], contact['3d_err'])} s, 2D {_pm(contact['2d'], contact['2d_err'])} s")


def cmd_collective_compare(a):
    from .crowd import COMPARED, compare
    _check_inputs(a.files)
    overrides = {k: v for k, v in (("wall_friction_coefficient", a.wall_friction),
                                   ("restitution", a.restitution)) if v is not None}
    if a.keep is not None:
        check_output(a.keep, "--keep", folder=True)
        os.makedirs(a.keep, exist_ok=True)       # before the twins run, not after
    out = compare(a.files, a.calibration, a.noise, overrides, a.from_fraction, a.keep)
    if a.json:
        print(json_text(out))
        return
    print(f"N={out['n_rods']:g} R={out['radius_d']:g} d A_r={out['aspect_ratio']:.3g}, {out['seeds']:g} seed(s), "
          f"units d and t0 = {out['t0_s'] * 1e3:.1f} ms")
    for key in COMPARED:
        r = out[key]
        z = "n/a" if r["z"] is None else f"{r['z']:+.1f}"
        print(f"{key:>18}: 3D {_pm(r['3d'], r['3d_err'])}   2D {_pm(r['2d'], r['2d_err'])}   z {z}")


def _pm(value, err):
    if value is None:
        return "n/a"
    return f"{value:.3g}" + (f" +- {err:.2g}" if err is not None else "")


def cmd_plot(a):
    from reduced2d import drive_table
    from . import plots
    paths = plots.all_figures(drive_table.read(a.file), a.outdir, a.overwrite)
    print(json_text({"figures": paths}) if a.json else "\n".join(paths))


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    a = parser.parse_args(argv)
    a.argv = argv
    try:
        {"run": cmd_run, "show": cmd_show, "plot": cmd_plot, "closure": cmd_closure,
         "wall-compare": cmd_wall_compare, "collide-compare": cmd_collide_compare,
         "collective-compare": cmd_collective_compare}[a.command](a)
    except (ValueError, FileExistsError, FileNotFoundError, OSError) as e:
        print(f"rods-calibrate {a.command}: error: {error_line(e, flags(parser))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rods-calibrate {a.command}: interrupted; the files written so far are kept", file=sys.stderr)
        return 130
    except (KeyError, TypeError, AttributeError) as e:
        if a.command == "run":
            raise
        source = getattr(a, "calibration", None) or getattr(a, "file", None) or "the shipped calibration"
        print(f"rods-calibrate {a.command}: error: {source}: a row lacks or garbles a field ({e})",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

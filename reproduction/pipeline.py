"""The steps of the reproduction, each resumable: what a step already wrote is kept and reused.

Layout of the output folder::

    plan.json                       the plan (a rerun must be the same plan)
    single_rod/sweep.h5             bouncing3d sweep (Fig. 1 statistics)
    calibration.json                the drive used by the collective runs
    calibration_fixed_friction.json F and V fitted with the friction held fixed (the paper's way)
    nulls.json                      the uniform references of the claims (reproduction.nulls)
    collective/<run>_seed<k>.h5, .json   trajectories of each seed and their measures
    collective/<run>.json           the measures combined over the seeds
    figures/*.png, report.md, claims.json
"""
from __future__ import annotations

import json
import math
import os
import time
from concurrent.futures import Executor, as_completed

from tqdm import tqdm

from rods_common import files
from reduced2d import config as run_config
from reduced2d import drive_table, runner
from reduced2d.analysis.measure import SCHEMA
from reduced2d.params import ParameterError

from . import plan as plans


def write_json(path, data):
    """Write ``data`` as JSON atomically (temporary file, then rename)."""
    files.write_json(path, data, indent=1, allow_nan=False)


def read_json(path):
    with open(path) as fh:
        return json.load(fh)


def prepare(outdir, plan: dict, overwrite=False):
    """Create ``outdir`` for ``plan``; refuses a folder that holds another plan unless
    ``overwrite`` (which then removes the old plan's outputs)."""
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, "plan.json")
    if os.path.exists(path):
        if read_json(path) == plan:
            return
        if not overwrite:
            raise ParameterError(f"{outdir} holds the results of another plan; choose another --out "
                                 f"or pass --overwrite to replace them")
        remove_outputs(outdir)
    write_json(path, plan)


def remove_outputs(outdir):
    """Delete the files a reproduction writes in ``outdir`` (and nothing else)."""
    for sub, ends in (("single_rod", (".h5",)), ("collective", (".h5", ".checkpoint", ".json", ".tmp")),
                      ("figures", (".png",))):
        folder = os.path.join(outdir, sub)
        if os.path.isdir(folder):
            for name in os.listdir(folder):
                if name.endswith(ends):
                    os.remove(os.path.join(folder, name))
    for name in ("plan.json", "calibration.json", "calibration_fixed_friction.json", "report.md",
                 "claims.json", "nulls.json"):
        if os.path.exists(os.path.join(outdir, name)):
            os.remove(os.path.join(outdir, name))


def single_rod(outdir, plan: dict, executor: Executor | None = None, progress=True):
    """Run (or finish) the 3D sweep of the plan; returns (sweep path, summary rows per Gamma)."""
    from bouncing3d import io
    from bouncing3d.run import RunConfig
    from bouncing3d.stats import summarize
    from bouncing3d.sweep import run_sweep
    spec = plan["single_rod"]
    folder = os.path.join(outdir, "single_rod")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "sweep.h5")
    run_sweep(path, RunConfig(gamma=spec["gammas"][0], duration_s=spec["duration_s"]), spec["gammas"],
              range(spec["seeds"]), executor=executor, resume=os.path.exists(path), progress=progress)
    config, runs = io.read(path)
    return path, summarize(runs, config["base"]["frequency_hz"])


def single_rod_halves(sweep_path) -> list:
    """The single-rod summary rows of the first and of the second half of every 3D run's
    duration (the halves on which the single-rod claims are checked)."""
    from bouncing3d import io
    from bouncing3d.stats import split_run, summarize
    config, runs = io.read(sweep_path)
    parts = {g: [split_run(r) for r in rs] for g, rs in runs.items()}
    return [summarize({g: [p[h] for p in ps] for g, ps in parts.items()}, config["base"]["frequency_hz"])
            for h in (0, 1)]


def null_references(outdir, results: dict) -> dict:
    """The uniform references of the claims (:mod:`.nulls`), kept in ``nulls.json`` and made
    again only for a run whose model or placements changed."""
    from . import nulls
    path = os.path.join(outdir, "nulls.json")
    stored = read_json(path) if os.path.exists(path) else {}
    found = nulls.references(results, stored)
    if found != stored:
        write_json(path, found)
    return found


#: The calibration files of a reproduction folder, by name.
CALIBRATION_FILES = {"main": "calibration.json", "fixed_friction": "calibration_fixed_friction.json"}


def calibrate(outdir, plan: dict, sweep_path) -> dict:
    """Write (once) the main calibration and the fixed-friction one; returns {name: contents}."""
    from bouncing3d import io
    from calibration.table import fit_sweep
    spec = plan["calibration"]
    out = {}
    config = runs = None
    protocol_gammas = sorted({r["gamma"] for r in plan["collective"]["runs"] if r["calibration"] == "fixed_friction"})
    for name, source, protocol, gammas in (("main", spec["source"], spec["protocol"], spec["gammas"]),
                                           ("fixed_friction", "fit", "fixed_friction", protocol_gammas)):
        path = os.path.join(outdir, CALIBRATION_FILES[name])
        if not os.path.exists(path):
            if source == "shipped":
                data = drive_table.read()
            else:
                if config is None:
                    config, runs = io.read(sweep_path)
                settings = {"taus_s": tuple(spec["taus_s"]), "n_boot": spec["bootstrap"], "seed": 0,
                            **plans.PROTOCOLS[protocol]}
                settings["free"] = tuple(settings["free"])
                data = fit_sweep(config, runs, settings, gammas,
                                 provenance={"command": f"rods-reproduce ({plan['name']} plan, {protocol})"})
            drive_table.write(path, data)
        out[name] = drive_table.read(path)
    return out


def run_configuration(outdir, plan: dict, run: dict, seed: int) -> dict:
    """The reduced2d configuration {"model", "run"[, "calibration"]} of one seed of a
    collective run: a run that names no drive takes it from its calibration file in
    ``outdir`` at its Gamma (see :func:`reduced2d.config.build`)."""
    configuration = {"model": dict(run["model"]), "run": plans.run_table(plan, run, seed)}
    if "drive_mean" not in run["model"]:
        source = run["calibration"]
        path = os.path.join(outdir, CALIBRATION_FILES[source])
        aspect = float(run["model"].get("aspect_ratio", 2.0))
        fitted = drive_table.load(path).aspect_ratios
        if not fitted[0] - 1e-9 <= aspect <= fitted[-1] + 1e-9:
            # a table fitted here holds the paper's rod only: the other aspect ratios take
            # the shipped calibration of their own rods (recorded as such)
            source, path = "shipped", None
        configuration["calibration"] = {"gamma": run["gamma"], "file": path, "label": source, "noise": "all"}
    return configuration


def _collective_point(configuration: dict, traj: str, result_path: str, earliest: float, blocks: int):
    """Run (or resume) one seed of one collective run, measure it and save the measures (with
    its last frame, for the snapshots); returns (wall seconds, the measures)."""
    import numpy as np
    from reduced2d import trajectory
    from reduced2d.analysis import measure_file
    from reduced2d.simulation import use_threads
    start = time.perf_counter()
    use_threads(1)
    model, run, conf = run_config.build(configuration)
    runner.start_or_resume(model, run, conf, traj)
    result = {"configuration": conf, **measure_file(traj, earliest=earliest, blocks=blocks)}
    with trajectory.Trajectory(traj) as t:
        last = t.frames - 1
        result["last_positions"] = np.asarray(t.values("position")[last]).tolist()
        result["last_angles"] = np.asarray(t.values("angle")[last]).tolist()
    write_json(result_path, result)
    return time.perf_counter() - start, result


def _log(progress, text):
    """One line per finished step when the output is not a terminal (a log being tailed)."""
    import sys
    if not (progress and sys.stderr.isatty()):
        print(text, file=sys.stderr, flush=True)


def collective(outdir, plan: dict, executor: Executor, progress=True) -> dict:
    """Run every seed of every collective run of the plan not yet measured (or measured by an
    older schema of the measure: the trajectory is then measured again), and combine the seeds
    of each run (``collective/<run>.json``); returns {name: combined measures}."""
    from .seeds import combine
    folder = os.path.join(outdir, "collective")
    os.makedirs(folder, exist_ok=True)
    done, futures = {}, {}
    order = sorted(plan["collective"]["runs"], key=lambda r: -cost(plan, r))   # longest first
    for run in order:
        for seed in plans.run_seeds(plan, run):
            stem = os.path.join(folder, f"{run['name']}_seed{seed}")
            if os.path.exists(stem + ".json"):
                stored = read_json(stem + ".json")
                if stored.get("schema") == SCHEMA:
                    done[(run["name"], seed)] = stored
                    continue
            configuration = run_configuration(os.path.abspath(outdir), plan, run, seed)
            futures[executor.submit(_collective_point, configuration, os.path.abspath(stem + ".h5"),
                                    os.path.abspath(stem + ".json"), plan["collective"]["min_from_time"],
                                    plan["blocks"])] = (run["name"], seed)
    for fut in tqdm(as_completed(futures), total=len(futures), desc="collective runs",
                    disable=None if progress else True):
        seconds, result = fut.result()
        done[futures[fut]] = result
        name, seed = futures[fut]
        _log(progress, f"collective {name} seed {seed}: {seconds / 60:.1f} min, N = {result['model']['n_rods']}, "
                       f"wall fraction {result['wall_fraction']['value']:.3g}, Q {result['Q']['value']:.3g}")
    results, fresh = {}, {name for name, _ in futures.values()}
    for run in plan["collective"]["runs"]:
        path = os.path.join(folder, run["name"] + ".json")
        if run["name"] in fresh or not os.path.exists(path):
            write_json(path, combine([done[(run["name"], s)] for s in plans.run_seeds(plan, run)]))
        results[run["name"]] = read_json(path)
    return results


def cost(plan: dict, run: dict) -> float:
    """Rough cost of one seed of a run (rod-t0, denser runs weighted up), to start the longest first."""
    model = run["model"]
    n = model.get("n_rods") or model["area_fraction"] * math.pi * model["radius"] ** 2
    return n * plans.run_table(plan, run, 0)["t_end"] * (1.0 + model.get("area_fraction", 0.0))


def reproduce(outdir, plan: dict, executor_3d: Executor, executor_2d: Executor, progress=True) -> list:
    """Every step of ``plan`` into the prepared folder ``outdir`` (see :func:`prepare`), then the
    claims, the figures and the report; returns the claims."""
    from bouncing3d import io
    from bouncing3d.plots import make_all, nearest_gamma
    from bouncing3d.run import side_view_track
    from . import claims, report
    start = time.perf_counter()
    sweep, rows = single_rod(outdir, plan, executor_3d, progress)
    by_gamma = {r["gamma"]: r for r in rows}
    drift = ", ".join(f"{g:g}: {by_gamma[g]['v_parallel_mm_s']:.1f}" for g in sorted(by_gamma))
    _log(progress, f"single rod: {(time.perf_counter() - start) / 60:.1f} min, drift (mm/s) at Gamma {drift}")
    config, runs = io.read(sweep)
    pdf_gamma = plan["single_rod"]["pdf_gamma"]
    rod_figures = make_all(config, runs, os.path.join(outdir, "figures"),
                           side_view_track(config["base"], nearest_gamma(runs, pdf_gamma)), gamma=pdf_gamma,
                           overwrite=True)
    step = time.perf_counter()
    calibrations = calibrate(outdir, plan, sweep)
    _log(progress, f"calibration: {(time.perf_counter() - step) / 60:.1f} min, "
                   f"{len(calibrations['main']['gammas'])} rows ({plan['calibration']['source']})")
    results = collective(outdir, plan, executor_2d, progress)
    found = claims.evaluate(results, rows, single_rod_halves(sweep), plan, null_references(outdir, results))
    report.write(outdir, plan, rows, rod_figures, calibrations, results, found, time.perf_counter() - start)
    count = claims.verdict(found)
    _log(progress, f"claims: {count['holds']} hold, {count['fails']} fail, {count['undecided']} undecided of "
                   f"{count['counted']}, {(time.perf_counter() - start) / 60:.1f} min in all")
    return found

"""The 3D rod against a flat wall fixed to the plate: release rods that drift into it at given
angles of incidence, and measure how long they stay (``rods-bounce wall``, ``wall-summary``).

Each (angle, seed) is one world (worlds of several rods, 1 m apart along the wall, without
frame turns) of a rod released lying at rest, heading pi/2 - angle, their centres ``distance`` from the wall
face y = distance. The file is a bouncing3d file of kind "wall" (see :mod:`bouncing3d.io`); the
measure of a stay is :mod:`rods_common.wall`, the same as the 2D model's.
"""
from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import replace

import numpy as np

from rods_common import wall as stay

from .. import io
from ..run import RunConfig, simulate
from ..geometry import end_heights, rod_axis
from ..sweep import run_experiment

def run_name(angle_deg: float, seed: int) -> str:
    return f"angle_{angle_deg:.2f}_seed_{seed}"


def worlds(base: RunConfig, angles_deg, seeds, rods_per_world: int = 8) -> list[RunConfig]:
    """One RunConfig per (angle, group of seeds); ``base`` carries Gamma, duration, rod and
    wall_distance_m (default rods_common.wall.START_DISTANCE_L rod lengths; the release limits
    of both twins, rods_common.wall.check_release).  With frame turns a world holds
    one rod (the wall turns with it)."""
    if base.frame_turns:
        rods_per_world = 1
    if base.wall_distance_m is None:
        base = replace(base, wall_distance_m=stay.START_DISTANCE_L * base.rod.length_m)
    seeds = list(seeds)
    stay.check_release(angles_deg, len(seeds), base.wall_distance_m / base.rod.length_m)
    return [replace(base, heading_rad=math.pi / 2 - math.radians(a), seeds=tuple(seeds[i:i + rods_per_world]))
            for a in angles_deg for i in range(0, len(seeds), rods_per_world)]


def angle_of(config: RunConfig) -> float:
    """Angle of incidence [deg] of a world made by :func:`worlds`."""
    return round(math.degrees(math.pi / 2 - config.heading_rad), 6)


def _work(config: RunConfig):
    return config, simulate(config)


def run_wall(path: str, base: RunConfig, angles_deg, seeds, executor: Executor, rods_per_world: int = 8,
             overwrite: bool = False, resume: bool = False, progress: bool | None = None) -> int:
    """Run every (angle, seed) into ``path``; ``resume`` skips runs already complete. Returns
    the number of worlds run."""
    todo = worlds(base, angles_deg, seeds, rods_per_world)
    config = {"kind": "wall", "base": replace(todo[0], heading_rad=None, seeds=(0,)).to_dict(),
              "angles_deg": [float(a) for a in angles_deg], "seeds": [int(s) for s in seeds]}

    def write(done):
        w, results = done
        for r in results:
            io.append_run(path, w.gamma, r, name=run_name(angle_of(w), r.seed),
                          attrs={"angle_deg": angle_of(w), "wall_distance_m": w.wall_distance_m})

    return run_experiment(path, "wall", config, todo, lambda w: [run_name(angle_of(w), s) for s in w.seeds],
                          _work, write, executor, overwrite, resume, progress)


def track_geometry(rod, run: dict) -> dict:
    """Per frame of one stored run: gap and centre distance to the wall [d], heading angle to
    the wall normal [deg], axis elevation [rad] and the wall-side end's height [d]."""
    d, wall_y = rod.diameter_m, float(run["wall_distance_m"])
    u = rod_axis(run["quat"])
    centre = run["com_m"] - u * rod.com_body_m()[2]
    across = np.sqrt(np.clip(1.0 - u[:, 1] ** 2, 0.0, 1.0))
    if rod.shape == "cylinder":
        reach = 0.5 * rod.length_m * np.abs(u[:, 1]) + rod.radius_m * across
    else:
        reach = (0.5 * rod.length_m - rod.radius_m) * np.abs(u[:, 1]) + rod.radius_m
    horizontal = np.hypot(u[:, 0], u[:, 1])
    heading = np.degrees(np.arccos(np.clip(u[:, 1] / np.maximum(horizontal, 1e-12), -1.0, 1.0)))
    light, heavy = end_heights(rod, run["com_m"], run["quat"])
    return {"t_s": run["t_s"], "gap_d": (wall_y - centre[:, 1] - reach) / d,
            "centre_distance_d": (wall_y - centre[:, 1]) / d, "heading_deg": heading,
            "tilt_rad": np.arcsin(np.clip(u[:, 2], -1.0, 1.0)),
            "climb_d": np.where(u[:, 1] > 0, light, heavy) / d}


def summarize_wall(path: str) -> list[dict]:
    """One row per (Gamma, aspect ratio, angle) of a wall file: :func:`rods_common.wall.summary`
    with gamma, aspect_ratio, angle_deg, duration_s."""
    from ..rod import Rod
    config, runs = io.read(path)
    if config.get("kind") != "wall":
        raise ValueError(f"{path} is not a wall file (kind {config.get('kind')!r}); "
                         f"write one with rods-bounce wall")
    rod = Rod(**config["base"]["rod"])
    by_angle: dict = {}
    for gamma, rs in runs.items():
        for r in rs:
            by_angle.setdefault((gamma, float(r["angle_deg"])), []).append(r)
    rows = []
    for (gamma, angle), rs in sorted(by_angle.items()):
        encounters = []
        for r in rs:
            g = track_geometry(rod, r)
            encounters.append(stay.encounter(g["t_s"], g["gap_d"], g["centre_distance_d"],
                                             g["heading_deg"], rod.aspect_ratio, g["tilt_rad"],
                                             g["climb_d"]))
        rows.append({"gamma": gamma, "aspect_ratio": round(rod.aspect_ratio, 4), "angle_deg": angle,
                     "duration_s": float(config["base"]["duration_s"]), **stay.summary(encounters)})
    return rows

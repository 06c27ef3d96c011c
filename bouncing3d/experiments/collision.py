"""Two 3D rods drifting into each other: release pairs that meet at given approach angles and
measure how each collision turns them and how long they stay together (``rods-bounce
collide``, ``collide-summary``).

Each (angle a, pair k) is one world of two rods that collide with each other (nylon on nylon,
``ROD_ROD_FRICTION``), seeds 2k and 2k + 1: rod a released at (-D, 0) heading 0, rod b at
D (cos a, sin a) heading pi + a, so both aim at the origin and meet at the approach angle a
(0 head on); D = S / (2 cos(a/2)) puts their centres S = ``separation_l`` rod lengths apart
at every angle (they close in at 2 v cos(a/2), so they meet after D / v whatever a).  They are released lying, each end raised by a
random tilt of up to ``RELEASE_TILT_RAD`` (so that they do not bounce in step), and the world
is turned as a whole in the frame turns.  The file is a bouncing3d file of kind "collision"
(see :mod:`bouncing3d.io`); the measure of a collision is :mod:`rods_common.collision`, the
same as the 2D model's.
"""
from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import replace

import numpy as np

from rods_common import collision as meet

from .. import io
from ..geometry import rod_axis
from ..run import RunConfig, simulate
from ..sweep import run_experiment

#: Coulomb coefficient of rod on rod: cast nylon 6 against itself, 0.32 dynamic (Shackelford,
#: Materials Science and Engineering Handbook, CRC 2001, Table 399)
ROD_ROD_FRICTION = 0.3
#: default largest release tilt [rad]
RELEASE_TILT_RAD = 0.2


def run_name(angle_deg: float, pair: int, rod: int) -> str:
    return f"angle_{angle_deg:.2f}_pair_{pair}_rod_{rod}"


def starts(angle_deg: float, separation_m: float) -> tuple:
    """The release (x [m], y [m], heading [rad]) of rods a and b of a pair meeting at
    ``angle_deg`` at the origin, their centres ``separation_m`` apart."""
    a = math.radians(angle_deg)
    d = 0.5 * separation_m / math.cos(0.5 * a)
    return ((-d, 0.0, 0.0), (d * math.cos(a), d * math.sin(a), math.pi + a))


def worlds(base: RunConfig, angles_deg, pairs, separation_l: float = meet.SEPARATION_L) -> list[tuple]:
    """(angle, pair, RunConfig) of every world; ``base`` carries Gamma, duration, rod, tilt and
    rod_rod_friction (default ROD_ROD_FRICTION); the release limits of both twins
    (rods_common.collision.check_release)."""
    pairs = list(pairs)
    meet.check_release(angles_deg, len(pairs), separation_l)
    if base.rod_rod_friction is None:
        base = replace(base, rod_rod_friction=ROD_ROD_FRICTION)
    separation_m = separation_l * base.rod.length_m
    return [(float(a), int(k), replace(base, seeds=(2 * int(k), 2 * int(k) + 1), heading_rad=None,
                                       starts=starts(a, separation_m)))
            for a in angles_deg for k in pairs]


def _work(job):
    angle, pair, config = job
    return angle, pair, config, simulate(config)


def run_collisions(path: str, base: RunConfig, angles_deg, pairs, executor: Executor,
                   separation_l: float = meet.SEPARATION_L, overwrite: bool = False, resume: bool = False,
                   progress: bool | None = None) -> int:
    """Run every (angle, pair) into ``path``; ``resume`` skips pairs already complete.
    Returns the number of worlds run."""
    todo = worlds(base, angles_deg, pairs, separation_l)
    config = {"kind": "collision", "base": replace(todo[0][2], seeds=(0, 1), starts=None).to_dict(),
              "angles_deg": [float(a) for a in angles_deg], "pairs": [int(k) for k in pairs],
              "separation_l": float(separation_l)}

    def write(done):
        angle, pair, w, results = done
        for rod, r in enumerate(results):
            io.append_run(path, w.gamma, r, name=run_name(angle, pair, rod),
                          attrs={"angle_deg": angle, "pair": pair, "rod": rod})

    return run_experiment(path, "collision", config, todo, lambda w: [run_name(w[0], w[1], r) for r in (0, 1)],
                          _work, write, executor, overwrite, resume, progress, unit="pair")


def _heading_and_tilt(quat):
    """Heading in the plane [deg] (unwrapped) and elevation [rad] of the axis, per frame."""
    u = rod_axis(quat)
    return np.degrees(np.unwrap(np.arctan2(u[:, 1], u[:, 0]))), np.arcsin(np.clip(u[:, 2], -1.0, 1.0))


def encounters(path: str) -> tuple[dict, dict]:
    """(config, {(gamma, angle): [encounter of each pair]}) of a collision file
    (:func:`rods_common.collision.encounter`)."""
    from ..rod import Rod
    config, runs = io.read(path)
    if config.get("kind") != "collision":
        raise ValueError(f"{path} is not a collision file (kind {config.get('kind')!r}); "
                         f"write one with rods-bounce collide")
    d = Rod(**config["base"]["rod"]).diameter_m
    pairs: dict = {}
    for gamma, rs in runs.items():
        for r in rs:
            pairs.setdefault((gamma, float(r["angle_deg"]), int(r["pair"])), {})[int(r["rod"])] = r
    out: dict = {}
    for (gamma, angle, _), both in sorted(pairs.items()):
        if set(both) != {0, 1}:
            continue                    # a pair cut short between its two rods' groups
        (ha, ta), (hb, tb) = _heading_and_tilt(both[0]["quat"]), _heading_and_tilt(both[1]["quat"])
        out.setdefault((gamma, angle), []).append(
            meet.encounter(both[0]["t_s"], both[0]["pair_gap_m"] / d, ha, hb, ta, tb))
    return config, out


def summarize_collisions(path: str) -> dict:
    """``cases``: one row per (Gamma, angle) of a collision file
    (:func:`rods_common.collision.summary` with gamma, aspect_ratio, angle_deg, duration_s);
    ``by_approach``: per Gamma, :func:`rods_common.collision.by_approach` over all its pairs."""
    from ..rod import Rod
    config, found = encounters(path)
    aspect = round(Rod(**config["base"]["rod"]).aspect_ratio, 4)
    duration = float(config["base"]["duration_s"])
    cases = [{"gamma": g, "aspect_ratio": aspect, "angle_deg": a, "duration_s": duration, **meet.summary(e)}
             for (g, a), e in sorted(found.items())]
    by_approach = []
    for g in sorted({g for g, _ in found}):
        every = [e for (gg, _), es in found.items() if gg == g for e in es]
        by_approach.append({"gamma": g, "aspect_ratio": aspect, "bins": meet.by_approach(every)})
    return {"cases": cases, "by_approach": by_approach}

"""Single 2D rods against the wall (``rods-collective wall``): the 2D side of the wall
experiment of ``rods-bounce wall``, measured by the same :mod:`rods_common.wall`.

The wall is the model's straight wall (``boundary`` LINE: the line x = WALL_X, outward normal
+x), flat as the 3D wall is; the rods of one angle are spread along it so far apart that
they never meet. Each starts at rest with its centre ``distance_l`` rod lengths from the
wall, heading at the angle of incidence to the wall's normal.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from rods_common import wall as stay

from ..kernels.forces import LINE
from ..params import ModelParams, ParameterError, RunParams
from ..simulation import PoseRecorder, Simulation
from ..state import State

#: the wall of the wall runs: the line x = WALL_X (d)
WALL_X = 100.0
#: the most rods one run of an angle holds, spread along the wall ROD_SPACING_D apart, so far
#: that they never meet; more rods per angle run in further runs of this many
RODS_PER_WALL = 31
ROD_SPACING_D = 200.0


def start_state(n: int, wall_x: float, aspect_ratio: float, angle_deg: float, distance_l: float,
                seed: int) -> State:
    """Rods at rest, centres at ``distance_l`` rod lengths from the wall x = ``wall_x``,
    ROD_SPACING_D apart along it, each heading ``angle_deg`` off the outward normal +x
    (alternately to either side)."""
    side = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    y = ROD_SPACING_D * (np.arange(n) - 0.5 * (n - 1))
    x = np.full(n, wall_x - distance_l * aspect_ratio)
    return State(step=0, pos=np.column_stack([x, y]), vel=np.zeros((n, 2)),
                 theta=side * math.radians(angle_deg), omega=np.zeros(n), noise=np.zeros((n, 3)),
                 noise_step=-1, rng=np.random.default_rng(seed))


def geometry(pos, theta, wall_x, aspect_ratio) -> dict:
    """Per sample (S, n) of tracks pos (S, n, 2), theta (S, n): the gap of the rod's nearest
    point and the distance of its centre to the wall x = ``wall_x`` (d) and its heading to the
    wall's outward normal +x (deg)."""
    half = 0.5 * (aspect_ratio - 1.0)
    ends = pos[..., 0] + half * np.abs(np.cos(theta))
    return {"gap_d": wall_x - ends - 0.5, "centre_distance_d": wall_x - pos[..., 0],
            "heading_deg": np.degrees(np.arccos(np.cos(theta)))}


def wall_run(model: ModelParams, angle_deg: float, n_rods: int, t_end: float, t0_s: float,
             sample_interval: float = 0.3, distance_l: float = stay.START_DISTANCE_L, seed: int = 0,
             dt: float | None = None) -> list[dict]:
    """:func:`rods_common.wall.encounter` of each of ``n_rods`` rods with the wall at one angle
    of incidence (the release limits of both twins, :func:`rods_common.wall.check_release`);
    ``model`` gives the drive and the aspect ratio (its n_rods, radius and boundary are replaced), times
    in t0 (``t0_s`` seconds each).  The rods run RODS_PER_WALL to a run; run k > 0 of an angle
    is seeded ``seed + k 2^32``."""
    stay.check_release([angle_deg], n_rods, distance_l, ParameterError)
    if not (math.isfinite(t_end) and 1.0 <= t_end <= 1e7):
        raise ParameterError(f"t_end must be in [1, 1e7] t0 (got {t_end:g})")
    step = RunParams().dt if dt is None else dt
    t_end = max(1, round(t_end / step)) * step              # a whole number of steps
    out = []
    for k, first in enumerate(range(0, int(n_rods), RODS_PER_WALL)):
        n = min(RODS_PER_WALL, int(n_rods) - first)
        out += _one_wall(dataclasses.replace(model, n_rods=n, radius=WALL_X, boundary=LINE), angle_deg, t_end, t0_s,
                         sample_interval, distance_l, seed + k * 2 ** 32, step)
    return out


def _one_wall(model, angle_deg, t_end, t0_s, sample_interval, distance_l, seed, step) -> list[dict]:
    """The encounters of one run of ``model.n_rods`` rods along the wall x = WALL_X."""
    run = RunParams(t_end=t_end, seed=seed, dt=step)
    state = start_state(model.n_rods, WALL_X, model.aspect_ratio, angle_deg, distance_l, seed)
    sim = Simulation(model, run, state)
    every = run.steps("sample_interval", sample_interval)
    record = sim.attach(every, PoseRecorder())
    pos, theta = record.positions, record.angles
    sim.run_to(run.steps("t_end", t_end))
    g = geometry(np.array(pos), np.array(theta), WALL_X, model.aspect_ratio)
    t_s = np.arange(len(pos)) * every * run.dt * t0_s
    return [stay.encounter(t_s, g["gap_d"][:, i], g["centre_distance_d"][:, i], g["heading_deg"][:, i],
                           model.aspect_ratio) for i in range(model.n_rods)]


def wall_summary(model: ModelParams, gamma, angles_deg, n_rods: int, t_end: float, t0_s: float,
                 **kw) -> list[dict]:
    """One row per angle, with the keys of ``rods-bounce wall-summary``."""
    rows = []
    for a in angles_deg:
        encounters = wall_run(model, a, n_rods, t_end, t0_s, **kw)
        rows.append({"gamma": gamma, "aspect_ratio": model.aspect_ratio, "angle_deg": float(a),
                     "duration_s": t_end * t0_s, **stay.summary(encounters)})
    return rows

"""Pairs of 2D rods drifting into each other (``rods-collective collide``): the 2D side of the
collision experiment of ``rods-bounce collide``, measured by the same
:mod:`rods_common.collision`.

The pairs of one approach angle share a container so large (PAIR_SPACING d between pairs, on
a square grid about its centre) that a pair never meets another pair or the wall within a run
of the lengths used. Pair k's rod a starts at c_k + (-D, 0) heading 0, rod b at
c_k + D (cos a, sin a) heading pi + a, D = S / (2 cos(a/2)) with S = ``separation_l`` rod
lengths between their centres, both at rest, as in 3D.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from rods_common import collision as meet

from ..kernels.geometry import closest_points
from ..params import ModelParams, ParameterError, RunParams
from ..simulation import PoseRecorder, Simulation
from ..state import State

#: distance between the meeting points of neighbouring pairs (d)
PAIR_SPACING = 200.0
#: the most pairs one run of an angle holds; more pairs per angle run in further runs
PAIRS_PER_CONTAINER = 400


def meeting_points(n_pairs: int) -> np.ndarray:
    """(n_pairs, 2) meeting points on a square grid PAIR_SPACING apart, centred on 0 (d)."""
    side = math.ceil(math.sqrt(n_pairs))
    k = np.arange(n_pairs)
    return PAIR_SPACING * (np.column_stack([k % side, k // side]) - 0.5 * (side - 1))


def container_radius(n_pairs: int) -> float:
    """Radius (d) leaving PAIR_SPACING between the outermost meeting points and the wall (a
    pair starts at most 0.5 S / cos(75 deg) < 40 d from its meeting point for S <= 4 l, l <= 5 d)."""
    return float(np.linalg.norm(meeting_points(n_pairs), axis=1).max() + PAIR_SPACING)


def start_state(n_pairs: int, aspect_ratio: float, angle_deg: float, separation_l: float,
                seed: int) -> State:
    """Rods at rest: rods 2k and 2k + 1 are rods a and b of pair k (module text)."""
    a = math.radians(angle_deg)
    dist = 0.5 * separation_l * aspect_ratio / math.cos(0.5 * a)
    centres = meeting_points(n_pairs)
    pos = np.empty((2 * n_pairs, 2))
    pos[0::2] = centres + [-dist, 0.0]
    pos[1::2] = centres + [dist * math.cos(a), dist * math.sin(a)]
    theta = np.tile([0.0, math.pi + a], n_pairs)
    return State(step=0, pos=pos, vel=np.zeros_like(pos), theta=theta, omega=np.zeros(2 * n_pairs),
                 noise=np.zeros((2 * n_pairs, 3)), noise_step=-1, rng=np.random.default_rng(seed))


def pair_gap(pos_a, theta_a, pos_b, theta_b, aspect_ratio) -> np.ndarray:
    """Gap (d) between two spherocylinders per sample: distance of their axes' closest points
    less one diameter; pos (S, 2), theta (S,)."""
    h = 0.5 * (aspect_ratio - 1.0)
    out = np.empty(len(theta_a))
    for k in range(len(theta_a)):
        (ax, ay), (bx, by) = pos_a[k], pos_b[k]
        ux, uy, vx, vy = math.cos(theta_a[k]), math.sin(theta_a[k]), math.cos(theta_b[k]), math.sin(theta_b[k])
        s, t = closest_points(ax, ay, ux, uy, h, bx, by, vx, vy, h)
        out[k] = math.hypot(ax + s * ux - bx - t * vx, ay + s * uy - by - t * vy) - 1.0
    return out


def pair_run(model: ModelParams, angle_deg: float, n_pairs: int, t_end: float, t0_s: float,
             sample_interval: float = 0.25, separation_l: float = meet.SEPARATION_L, seed: int = 0,
             dt: float | None = None) -> list[dict]:
    """:func:`rods_common.collision.encounter` of each of ``n_pairs`` pairs at one approach
    angle (the release limits of both twins, :func:`rods_common.collision.check_release`);
    ``model`` gives the drive and the aspect ratio (its n_rods and radius are replaced), times
    in t0 (``t0_s`` seconds each; ``t_end`` and ``sample_interval`` are rounded to whole
    steps).  The pairs run PAIRS_PER_CONTAINER to a run; run k > 0 of an angle is seeded
    ``seed + k 2^32``."""
    meet.check_release([angle_deg], n_pairs, separation_l, ParameterError)
    if not (math.isfinite(t_end) and 1.0 <= t_end <= 1e5):
        raise ParameterError(f"t_end must be in [1, 1e5] t0 (got {t_end:g})")
    step = RunParams().dt if dt is None else dt
    t_end = max(1, round(t_end / step)) * step              # whole numbers of steps
    sample_interval = max(1, round(sample_interval / step)) * step
    out = []
    for k, first in enumerate(range(0, int(n_pairs), PAIRS_PER_CONTAINER)):
        n = min(PAIRS_PER_CONTAINER, int(n_pairs) - first)
        out += _one_container(dataclasses.replace(model, n_rods=2 * n, radius=container_radius(n)), angle_deg,
                              n, t_end, t0_s, sample_interval, separation_l, seed + k * 2 ** 32, step)
    return out


def _one_container(model, angle_deg, n_pairs, t_end, t0_s, sample_interval, separation_l, seed, step):
    """The encounters of one run of ``n_pairs`` pairs in one container."""
    run = RunParams(t_end=t_end, seed=seed, dt=step)
    sim = Simulation(model, run, start_state(n_pairs, model.aspect_ratio, angle_deg, separation_l, seed))
    every = run.steps("sample_interval", sample_interval)
    record = sim.attach(every, PoseRecorder())
    sim.run_to(run.steps("t_end", t_end))
    pos, theta = np.array(record.positions), np.array(record.angles)
    t_s = np.arange(len(pos)) * every * run.dt * t0_s
    out = []
    for k in range(n_pairs):
        a, b = 2 * k, 2 * k + 1
        gap = pair_gap(pos[:, a], theta[:, a], pos[:, b], theta[:, b], model.aspect_ratio)
        out.append(meet.encounter(t_s, gap, np.degrees(theta[:, a]), np.degrees(theta[:, b])))
    return out


def collide_summary(model: ModelParams, gamma, angles_deg, n_pairs: int, t_end: float, t0_s: float,
                    **kw) -> dict:
    """``cases`` (one row per angle) and ``by_approach`` (over all pairs), with the keys of
    ``rods-bounce collide-summary``."""
    cases, every = [], []
    for a in angles_deg:
        found = pair_run(model, a, n_pairs, t_end, t0_s, **kw)
        every += found
        cases.append({"gamma": gamma, "aspect_ratio": model.aspect_ratio, "angle_deg": float(a),
                      "duration_s": t_end * t0_s, **meet.summary(found)})
    return {"cases": cases,
            "by_approach": [{"gamma": gamma, "aspect_ratio": model.aspect_ratio, "bins": meet.by_approach(every)}]}

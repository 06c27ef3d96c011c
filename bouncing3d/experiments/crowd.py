"""The crowd in 3D: N rods on the shaken plate inside a circular wall (``rods-bounce collective``).

The rods are the rod of the sweeps; they collide with each other (nylon on nylon,
:data:`bouncing3d.experiments.collision.ROD_ROD_FRICTION`) and with the wall (its material is the flat
wall's, docs/contacts.md), and are released lying at random non-overlapping positions and
headings (:func:`rods_common.placement.random_rods`, the footprints of the cylinders, in rod
diameters d).

Isotropic friction: Bullet's friction basis is fixed in the lab frame.  The plate is flat, the
wall a circle about the origin and gravity vertical, so turning the whole world (every rod with
its velocities, the plate and the wall) about the container's axis is an exact symmetry
(:meth:`PlateWorld.turn_world`); the world is turned by a uniform random angle at random times
(TURN_RATE_HZ: at every TURN_CHECK_STEPS steps) and every recorded pose is turned back.

Segments: the run is cut into segments of ``segment_s``; at the start of each the world is
built anew from the rods' exact lab-frame state (poses, velocities, the restitution each rod
carries, the random streams and the roughness patches under its ends).  An uninterrupted run
does the same, so a run resumed from the checkpoint written after any segment is bit for bit
the run that was not interrupted.

The file is an H5MD trajectory (:mod:`rods_common.h5md`) of the projected motion in units of d
and t0 = sqrt(d/g), which every 2D analysis, figure, movie and export reads, with the 3D
tracks beside it in the group ``crowd3d``: ``t_s``, ``plate_phase_rad``, ``com_m`` (F, N, 3)
(plate frame), ``quat`` (F, N, 4), ``tilt_rad`` (F, N) (elevation of the axis) and
``lift_m`` (F, N) (height of the centre of mass above that of the rod lying flat).
"""
from __future__ import annotations

import math
import os
import pickle
import time
from dataclasses import asdict, dataclass, field

import h5py
import numpy as np

from rods_common import files, h5md
from rods_common.placement import random_rods

from ..bullet import EngineSettings, G_M_S2, PlateWorld
from .collision import ROD_ROD_FRICTION
from ..geometry import quat_mul, rod_axis
from ..actuators import PlateRoughness, SpeedDependentRestitution
from ..observers import PlateContacts
from ..rod import Rod
from ..run import FREQUENCY_HZ, initial_pose

#: Mean rate of the world turns [1/s]: a turn at every draw (TURN_CHECK_STEPS steps, 0.4 ms).
#: A lone rod is turned 50-80 times a second, once in each flight; a world turn is common to
#: every rod, so between two turns Bullet's friction pulls all headings toward the same axes:
#: at 60 turns a second the headings of 40 rods align with each other (|<exp 4 i theta>| from
#: 0.3 to 0.6-0.8 within 0.6 s at Gamma = 3), at 600 they stay at 0.2-0.3, at 2500 at 0.11-0.14,
#: the value of independent headings (docs/collective3d.md).
TURN_RATE_HZ = 2500.0
#: Steps between the draws of the world turns.
TURN_CHECK_STEPS = 8
#: A rod counts as standing above this elevation of its axis [rad].
STANDING_RAD = math.pi / 4
#: A rod counts as resting on others when its centre of mass is this much (in d) above lying.
CLIMBED_D = 0.5
#: Least gap between the released rods [d].
START_CLEARANCE_D = 0.02
#: Frames of the camera [1/s].
FRAME_RATE_HZ = 50.0


@dataclass(frozen=True)
class CrowdConfig:
    """One crowd: ``n_rods`` rods of the sweeps' rod (stretched to ``aspect_ratio`` if given) at
    Gamma ``gamma`` in a container of radius ``radius_d`` rod diameters, for ``duration_s``;
    ``seed`` fixes the placement and every random stream; frames at ``frame_rate_hz``; the world
    rebuilt every ``segment_s`` (a checkpoint each time); turns at ``turn_rate_hz``."""

    gamma: float
    n_rods: int
    radius_d: float
    duration_s: float
    seed: int = 0
    aspect_ratio: float | None = None
    frame_rate_hz: float = FRAME_RATE_HZ
    segment_s: float = 1.0
    turn_rate_hz: float = TURN_RATE_HZ
    frequency_hz: float = FREQUENCY_HZ
    rod: Rod = field(default_factory=Rod)
    settings: EngineSettings = field(default_factory=EngineSettings)

    def __post_init__(self):
        def check(name, lo, hi, integer=False):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not (
                    math.isfinite(v) and lo <= v <= hi) or (integer and v != int(v)):
                raise ValueError(f"{name} must be {'a whole number ' if integer else ''}in [{lo:g}, {hi:g}], "
                                 f"got {v!r}")
        if self.settings.engine != "bullet":
            raise ValueError(f"engine must be 'bullet' for a crowd (rods touching each other and the wall), "
                             f"got {self.settings.engine!r}")
        check("gamma", 0.0, 10.0)
        check("n_rods", 1, 100000, integer=True)
        check("radius_d", 1.0, 1000.0)
        check("duration_s", 1e-3, 1e5)
        check("seed", 0, 2 ** 31 - 1, integer=True)
        check("segment_s", 1e-3, 1e4)
        check("turn_rate_hz", 0.0, 1e4)
        check("frame_rate_hz", 1.0, 1.0 / self.settings.time_step_s)
        if self.aspect_ratio is not None:
            check("aspect_ratio", 1.05, 20.0)
            if abs(self.aspect_ratio - self.rod.aspect_ratio) >= 0.01:
                object.__setattr__(self, "rod", self.rod.with_aspect_ratio(self.aspect_ratio))
        dt = self.settings.time_step_s
        for name, rate in (("frame_rate_hz", self.frame_rate_hz),):
            if abs(1.0 / (rate * dt) - round(1.0 / (rate * dt))) > 1e-6:
                raise ValueError(f"{name} must divide 1/time_step_s ({1 / dt:g} Hz), got {rate:g}")
        every = self.every
        if abs(self.segment_s / (every * dt) - round(self.segment_s / (every * dt))) > 1e-6:
            raise ValueError(f"segment_s must be a whole number of frames ({every * dt:g} s), got {self.segment_s:g}")
        if self.radius_d - 0.5 - 0.5 * (self.rod.aspect_ratio - 1.0) <= 0:
            raise ValueError(f"radius_d must exceed half a rod length, got {self.radius_d:g}")

    @property
    def every(self) -> int:
        """Steps between frames."""
        return int(round(1.0 / (self.frame_rate_hz * self.settings.time_step_s)))

    @property
    def t0_s(self) -> float:
        """sqrt(d / g) of this rod [s]: the time unit of the projected tracks."""
        return math.sqrt(self.rod.diameter_m / G_M_S2)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["settings"] = self.settings.to_dict()
        return d


class WorldTurns:
    """Turns the whole world by a uniform random angle at random times (a Poisson stream of
    ``rate_hz``, drawn every TURN_CHECK_STEPS steps); ``psi`` is the sum of the turns, so the
    lab frame of the recorded tracks is the world's turned back by psi."""

    def __init__(self, world: PlateWorld, rng: np.random.Generator, rate_hz: float):
        self.world, self.rng, self.psi = world, rng, 0.0
        self.chance = rate_hz * TURN_CHECK_STEPS * world.settings.time_step_s

    def after_step(self, step, t, contacts) -> None:
        if step % TURN_CHECK_STEPS or self.chance <= 0.0:
            return
        if self.rng.random() < self.chance:
            angle = float(self.rng.uniform(0.0, 2 * math.pi))
            self.world.turn_world(angle)
            self.psi += angle

    def to_lab(self, vectors):
        """(..., 3) world vectors turned back into the lab frame."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        v = np.asarray(vectors, float)
        return np.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1], v[..., 2]], axis=-1)

    def quat_to_lab(self, quat):
        """(..., 4) world quaternions turned back into the lab frame, with w >= 0."""
        back = np.array([0.0, 0.0, -math.sin(0.5 * self.psi), math.cos(0.5 * self.psi)])
        q = quat_mul(back, quat)
        return q * np.where(q[..., 3:] < 0.0, -1.0, 1.0)     # q and -q are one rotation: w >= 0


def crowd_rng(seed: int, stream: int) -> np.random.Generator:
    """The crowd's random streams: 0 the placement, 1 the world turns."""
    return np.random.default_rng([int(seed), 0x63726F77, stream])


def initial_state(config: CrowdConfig) -> dict:
    """The rods lying at rest at their random places (lab frame, plate frame heights)."""
    rod = config.rod
    pos_d, heading = random_rods(config.n_rods, config.radius_d, rod.aspect_ratio, crowd_rng(config.seed, 0),
                                 shape="cylinder", clearance=START_CLEARANCE_D)
    com, quat = [], []
    for (x, y), h in zip(pos_d * rod.diameter_m, heading):
        centre, q = initial_pose(rod, float(h), 0.0, float(x), float(y))
        com.append(centre - rod.com_offset_m * rod_axis(q))
        quat.append(q)
    n = config.n_rods
    return {"step": 0, "com": np.array(com), "quat": np.array(quat), "v": np.zeros((n, 3)), "w": np.zeros((n, 3)),
            "restitution": [rod.restitution] * n, "roughness": None, "turns": crowd_rng(config.seed, 1).bit_generator.state}


def _frame(world, turns, n):
    """Lab-frame (com (N, 3), quat (N, 4), v (N, 3), w (N, 3)) of the world now."""
    poses = [world.com_pose_tuple(i) for i in range(n)]
    speeds = [world.velocity_tuple(i) for i in range(n)]
    return (turns.to_lab([p for p, _ in poses]), turns.quat_to_lab(np.array([q for _, q in poses])),
            turns.to_lab([v for v, _ in speeds]), turns.to_lab([w for _, w in speeds]))


def run_segment(config: CrowdConfig, state: dict, steps: int):
    """Build the world from ``state``, run ``steps`` steps; returns (the state after them, the
    frames recorded at every ``config.every`` steps: {"step", "com", "quat", "v", "w"})."""
    rod, st, n = config.rod, config.settings, config.n_rods
    geo = state["com"] + rod.com_offset_m * rod_axis(state["quat"])
    flips = [i % 2 == 1 for i in range(n)]
    frames = {k: [] for k in ("step", "com", "quat", "v", "w")}
    with PlateWorld(rod, list(zip(geo, state["quat"])), config.gamma, config.frequency_hz, st, flips,
                    rod_rod_friction=ROD_ROD_FRICTION,
                    container_radius_m=config.radius_d * rod.diameter_m) as world:
        world.n_steps = state["step"]
        world.t_s = world.n_steps * st.time_step_s
        for i in range(n):
            world.set_velocity(i, state["v"][i], state["w"][i])
        restitution = SpeedDependentRestitution(world, rod)
        for i, e in enumerate(state["restitution"]):
            if e != rod.restitution:
                world.set_restitution(i, e)
        restitution.last = list(state["restitution"])
        actors = []
        rough = None
        if rod.roughness_slope_rad > 0:
            rough = PlateRoughness(world, rod, range(n))
            if state["roughness"] is not None:
                for rng, saved in zip(rough.rngs, state["roughness"]["rngs"]):
                    rng.bit_generator.state = saved
                rough.slopes = [dict(s) for s in state["roughness"]["slopes"]]
            actors.append(rough)
        rng = np.random.default_rng()
        rng.bit_generator.state = state["turns"]
        turns = WorldTurns(world, rng, config.turn_rate_hz)
        actors.append(turns)
        for k in range(1, steps + 1):
            restitution.before_step()
            world.step()
            contacts = PlateContacts(world)
            for actor in actors:
                actor.after_step(world.n_steps, world.t_s, contacts)
            if k % config.every == 0:
                com, quat, v, w = _frame(world, turns, n)
                for key, value in (("step", world.n_steps), ("com", com), ("quat", quat), ("v", v), ("w", w)):
                    frames[key].append(value)
        com, quat, v, w = _frame(world, turns, n)
        after = {"step": world.n_steps, "com": com, "quat": quat, "v": v, "w": w,
                 "restitution": list(restitution.last),
                 "roughness": None if rough is None else {"rngs": [r.bit_generator.state for r in rough.rngs],
                                                          "slopes": [dict(s) for s in rough.slopes]},
                 "turns": rng.bit_generator.state}
    return after, {k: np.array(v) for k, v in frames.items()}


# ------------------------------------------------------------------ the file


def _h5md_config(config: CrowdConfig) -> dict:
    """The H5MD parameters: the 2D layout's model and run tables (d, t0) and the 3D crowd's own."""
    rod, t0 = config.rod, config.t0_s
    return {"model": {"n_rods": config.n_rods, "radius": config.radius_d, "aspect_ratio": rod.aspect_ratio,
                      "drive_mean": float("nan"), "drive_variance": float("nan")},
            "run": {"seed": config.seed, "dt": config.settings.time_step_s / t0,
                    "output_interval": config.every * config.settings.time_step_s / t0,
                    "t_end": config.duration_s / t0},
            "source": "bouncing3d collective", "crowd3d": config.to_dict()}


def projected(config: CrowdConfig, frames: dict) -> dict:
    """The 2D layout's elements of recorded frames: position (F, N, 2) [d], velocity [d/t0],
    angle (F, N) of the axis' horizontal projection toward the light end [rad], angular velocity
    about the vertical [1/t0]."""
    d, t0 = config.rod.diameter_m, config.t0_s
    u = rod_axis(frames["quat"])
    return {"position": frames["com"][..., :2] / d, "velocity": frames["v"][..., :2] * t0 / d,
            "angle": np.arctan2(u[..., 1], u[..., 0]), "angular_velocity": frames["w"][..., 2] * t0}


def _elevations(config: CrowdConfig, frames: dict):
    """(tilt [rad] (F, N), lift of the centre of mass above lying [m] (F, N))."""
    u = rod_axis(frames["quat"])
    tilt = np.arcsin(np.clip(np.abs(u[..., 2]), 0.0, 1.0))
    return tilt, frames["com"][..., 2] - config.rod.radius_m


def _append(path: str, config: CrowdConfig, frames: dict) -> None:
    dt, t0 = config.settings.time_step_s, config.t0_s
    tilt, lift = _elevations(config, frames)
    arrays = projected(config, frames)
    with h5md.Trajectory(path, "r+") as traj:
        for k, step in enumerate(frames["step"]):
            traj.append(int(step), step * dt / t0, {name: a[k] for name, a in arrays.items()})
    with h5py.File(path, "r+") as f:
        g = f["crowd3d"]
        t = frames["step"] * dt
        for name, value in (("t_s", t), ("plate_phase_rad", (2 * math.pi * config.frequency_hz * t) % (2 * math.pi)),
                            ("com_m", frames["com"]), ("quat", frames["quat"]), ("tilt_rad", tilt), ("lift_m", lift)):
            ds = g[name]
            ds.resize(ds.shape[0] + len(value), axis=0)
            ds[-len(value):] = value
        f.flush()


def _create(path: str, config: CrowdConfig, first: dict) -> None:
    n = config.n_rods
    with h5md.Trajectory.create(path, n, _h5md_config(config), config.settings.time_step_s / config.t0_s):
        pass
    with h5py.File(path, "r+") as f:
        g = f.create_group("crowd3d")
        for name, shape in (("t_s", ()), ("plate_phase_rad", ()), ("com_m", (n, 3)), ("quat", (n, 4)),
                            ("tilt_rad", (n,)), ("lift_m", (n,))):
            g.create_dataset(name, (0,) + shape, maxshape=(None,) + shape, dtype=np.float64,
                             chunks=(1,) + shape if shape else (1024,))
    _append(path, config, first)


def _truncate(path: str, frames: int) -> None:
    with h5md.Trajectory(path, "r+") as traj:
        traj.truncate(frames)
    with h5py.File(path, "r+") as f:
        for ds in f["crowd3d"].values():
            ds.resize(frames, axis=0)


def checkpoint_path(path: str) -> str:
    return path + ".checkpoint"


def _save(path: str, config: CrowdConfig, state: dict, frames: int) -> None:
    with files.atomic_path(checkpoint_path(path), fsync=True) as tmp:
        with open(tmp, "wb") as fh:
            pickle.dump({"config": config.to_dict(), "state": state, "frames": frames}, fh)


def read_config(path: str) -> dict:
    """The crowd configuration stored in a crowd file (a ValueError if it is none)."""
    with h5md.Trajectory(path) as traj:
        config = traj.config
    if config.get("source") != "bouncing3d collective":
        raise ValueError(f"{path} is not a 3D crowd file (write one with rods-bounce collective)")
    return config["crowd3d"]


def run_crowd(path: str, config: CrowdConfig, resume: bool = False, overwrite: bool = False,
              progress=None) -> dict:
    """Run (or, with ``resume``, continue from its checkpoint) one crowd into ``path``;
    ``progress(seconds)`` is called after every segment (None: a progress bar on a terminal).  Returns {"path", "frames",
    "elapsed_s", "rod_seconds_per_second"}."""
    ckpt = checkpoint_path(path)
    dt = config.settings.time_step_s
    if resume and os.path.exists(ckpt):
        with open(ckpt, "rb") as fh:
            saved = pickle.load(fh)
        if saved["config"] != config.to_dict():
            raise ValueError(f"{ckpt} belongs to another crowd run than the one asked for")
        state, frames = saved["state"], saved["frames"]
        _truncate(path, frames)
    else:
        if not resume:
            for p in (path, ckpt):
                files.refuse_existing(p, overwrite)
        state = initial_state(config)
        first = {"step": np.array([0]), "com": state["com"][None], "quat": state["quat"][None],
                 "v": state["v"][None], "w": state["w"][None]}
        _create(path, config, first)
        frames = 1
        _save(path, config, state, frames)
    end = int(round(config.duration_s / dt))
    seg = int(round(config.segment_s / dt))
    start, t_start = state["step"], time.perf_counter()
    bar = None
    if progress is None:
        import sys
        from tqdm import tqdm
        bar = tqdm(total=round(config.duration_s, 6), initial=round(start * dt, 6), unit="s", desc=os.path.basename(path),
                   disable=not sys.stderr.isatty())
        progress = bar.update
    while state["step"] < end:
        steps = min(seg, end - state["step"])
        steps -= steps % config.every
        if steps <= 0:
            break
        state, new = run_segment(config, state, steps)
        _append(path, config, new)
        frames += len(new["step"])
        _save(path, config, state, frames)
        if progress is not None:
            progress(steps * dt)
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - t_start
    simulated = (state["step"] - start) * dt
    return {"path": path, "frames": frames, "elapsed_s": wall,
            "rod_seconds_per_second": config.n_rods * simulated / wall if wall > 0 and simulated > 0 else None}


def seed_path(path: str, seed: int, seeds) -> str:
    """The file of one seed: ``path`` itself for a single seed, else ``stem_seed{k}.h5``."""
    if len(seeds) == 1:
        return path
    stem, ext = os.path.splitext(path)
    return f"{stem}_seed{seed}{ext or '.h5'}"


def summary(path: str) -> dict:
    """The fractions of rods standing (axis above STANDING_RAD) and resting on others (centre
    above lying by CLIMBED_D d) over the whole run, overall and in the wall band (outline
    within 1 d of the wall), with the crowd's configuration."""
    from rods_common.h5md import Trajectory
    config = read_config(path)
    with Trajectory(path) as traj:
        pos, angle = traj.values("position")[:], traj.values("angle")[:]
        model = traj.model
    with h5py.File(path, "r") as f:
        tilt, lift = f["crowd3d/tilt_rad"][:], f["crowd3d/lift_m"][:]
    rod = Rod(**config["rod"])
    h = 0.5 * (model["aspect_ratio"] - 1.0)
    u = np.stack([np.cos(angle), np.sin(angle)], -1) * h
    reach = np.maximum(np.linalg.norm(pos + u, axis=-1), np.linalg.norm(pos - u, axis=-1)) + 0.5
    band = reach >= model["radius"] - 1.0
    standing, climbed = tilt > STANDING_RAD, lift > CLIMBED_D * rod.diameter_m
    out = {"frames": int(pos.shape[0]), "n_rods": int(pos.shape[1]), "gamma": config["gamma"],
           "radius_d": config["radius_d"], "aspect_ratio": model["aspect_ratio"],
           "duration_s": float(pos.shape[0] - 1) / config["frame_rate_hz"]}
    for name, mask in (("standing", standing), ("climbed", climbed)):
        out[f"{name}_fraction"] = float(mask.mean())
        out[f"{name}_fraction_wall_band"] = float(mask[band].mean()) if band.any() else None
    return out

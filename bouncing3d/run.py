"""One simulation (one Gamma, one or several seeds) and the drop test.

Each seed is one rod.  Several rods can share a world: they collide only with
the plate, never with each other, so each rod's motion is that of a lone rod
(tested in tests/test_bouncing3d_engine.py), unless ``rod_rod_friction`` makes
them collide (the two-rod collisions of :mod:`bouncing3d.experiments.collision`).  Everything here is SI and in the
plate frame (the plate's top face is z = 0); lab heights are z + A sin(w t).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, asdict

import numpy as np

from .bullet import EngineSettings, PlateWorld, G_M_S2
from .rod import Rod
from .geometry import end_heights, heading_quaternion, quat_mul
from .actuators import FrameTurns, PlateRoughness, SpeedDependentRestitution
from .observers import Impacts, Penetration, PlateContacts, RodPairGap, TrackRecorder, WallContacts

FREQUENCY_HZ = 75.0
PAIR_GAP_CAP_L = 3.0      # the gap of two colliding rods is recorded up to this many rod lengths


class RunError(RuntimeError):
    """A run that cannot go on with the chosen parameters (the message says which)."""


@dataclass(frozen=True)
class RunConfig:
    """One world: rods with the given seeds on a plate shaken at ``gamma``.

    gamma : Gamma = A w^2 / g, in [0, 10].
    duration_s : simulated time [s].
    seeds : one rod per seed; the seed fixes the rod's initial heading.
    frequency_hz : plate frequency [Hz].
    frame_rate_hz : track sampling rate [frames/s] (a divisor of 1/time_step).
    heading_rad : if given, the initial heading of every rod (overrides seeds).
    tilt_rad : largest initial tilt of the axis [rad]; each seed draws a tilt
        uniform in [-tilt_rad, tilt_rad] (positive: light end up), the rod
        resting on the rim of its lower end.
    tie_break : which way each rod's collision cylinder is built: "alternate"
        (turned for odd seeds), "plus" or "minus".  Bullet's cylinder support function
        picks the +z end when the axis is exactly horizontal, which alone gives
        a symmetric rod a drift of ~0.4 mm/s toward body +z at Gamma = 3; with
        "alternate" that bias averages out over seeds (docs/bouncing3d.md).
    spacing_m : distance between rods' starting points [m].
    frame_turns : (default: True with Bullet, False with MuJoCo, whose friction cone is
        isotropic) turn each rod, with its velocities, by a random angle about the
        vertical through its centre of mass once in every flight (no point of it in a
        contact manifold with the plate) and record its track turned back.  Bullet's
        friction is anisotropic in the lab frame (its pyramid, or cone, approximation
        has lab-fixed directions): without this a bouncing rod's heading locks onto
        the lab axes (onto the diagonals with cone friction) within half a second at
        Gamma = 2 to 4 (docs/bouncing3d.md).  The plate is flat and infinite and
        gravity vertical, so the turn changes nothing else.  A world with a wall
        holds one rod, and the wall turns with it.
    wall_distance_m : if given, a wall fixed to the plate at this distance [m] from
        every rod's starting centre, on the +y side (a rod heading pi/2 - a meets it
        at the angle of incidence a); at least half a rod length plus its radius.
    starts : if given, each rod's release (x [m], y [m], heading [rad]), one per seed
        (overriding spacing_m and heading_rad).
    rod_rod_friction : if given, the rods collide with each other with this Coulomb
        coefficient (nylon on nylon; see :class:`bouncing3d.bullet.PlateWorld`); a world of
        colliding rods is turned as a whole (FrameTurns ``together``), and a world of two
        records their gap in every frame.
    """

    gamma: float
    duration_s: float
    seeds: tuple = (0,)
    frequency_hz: float = FREQUENCY_HZ
    frame_rate_hz: float = 200.0
    heading_rad: float | None = None
    tilt_rad: float = 0.0
    tie_break: str = "alternate"
    spacing_m: float = 1.0
    wall_distance_m: float | None = None
    frame_turns: bool | None = None
    rod: Rod = field(default_factory=Rod)
    settings: EngineSettings = field(default_factory=EngineSettings)
    starts: tuple | None = None
    rod_rod_friction: float | None = None

    def __post_init__(self):
        if self.frame_turns is None:
            object.__setattr__(self, "frame_turns", self.settings.engine == "bullet")
        _check("gamma", self.gamma, 0.0, 10.0)
        _check("duration_s", self.duration_s, 1e-3, 1e5)
        _check("frequency_hz", self.frequency_hz, 1.0, 1e4)
        _check("frame_rate_hz", self.frame_rate_hz, 1.0, 1.0 / self.settings.time_step_s)
        _check("spacing_m", self.spacing_m, 0.0, 10.0)
        _check("tilt_rad", self.tilt_rad, 0.0, 0.5)
        if self.wall_distance_m is not None:
            _check("wall_distance_m", self.wall_distance_m,
                   0.5 * self.rod.length_m + self.rod.radius_m, 1.0)
            if self.frame_turns and len(self.seeds) > 1:
                raise ValueError("a world with a wall and frame_turns holds one rod (seeds "
                                 f"{list(self.seeds)}): the wall turns with its rod")
        if self.starts is not None:
            if len(self.starts) != len(self.seeds) or not all(
                    len(p) == 3 and all(isinstance(x, (int, float)) and np.isfinite(x) for x in p)
                    for p in self.starts):
                raise ValueError(f"starts must give (x_m, y_m, heading_rad) for each of the "
                                 f"{len(self.seeds)} seeds, got {self.starts!r}")
        if self.rod_rod_friction is not None:
            _check("rod_rod_friction", self.rod_rod_friction, 1e-6, 2.0)
            if self.wall_distance_m is not None:
                raise ValueError("a world of colliding rods has no wall (wall_distance_m must be None)")
        if self.tie_break not in ("alternate", "plus", "minus"):
            raise ValueError(f"tie_break must be 'alternate', 'plus' or 'minus', got {self.tie_break!r}")
        if len(self.seeds) < 1:
            raise ValueError("seeds must hold at least one seed")
        for s in self.seeds:
            if not (isinstance(s, (int, np.integer)) and 0 <= s < 2**63):
                raise ValueError(f"seeds must be integers in [0, 2^63), got {s!r}")
        ratio = 1.0 / (self.frame_rate_hz * self.settings.time_step_s)
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError("frame_rate_hz must divide 1/time_step_s exactly, got "
                             f"{self.frame_rate_hz} Hz with time step {self.settings.time_step_s} s")

    @property
    def amplitude_m(self) -> float:
        """Plate amplitude A = Gamma g / w^2 [m]."""
        return self.gamma * G_M_S2 / (2 * np.pi * self.frequency_hz) ** 2

    def to_dict(self) -> dict:
        """The configuration as JSON-ready data; ``starts`` and ``rod_rod_friction`` only
        where given (files of lone rods keep their older form)."""
        d = asdict(self)
        d["settings"] = self.settings.to_dict()
        d["seeds"] = list(self.seeds)
        for key in ("starts", "rod_rod_friction"):
            if d[key] is None:
                del d[key]
            elif key == "starts":
                d[key] = [list(p) for p in d[key]]
        return d


@dataclass
class RunResult:
    """Output for one rod (seed).

    t_s (F,), com_m (F, 3) centre of mass in the plate frame, quat (F, 4)
    body orientation (x, y, z, w; body z axis points to the light end);
    impact_t_s, impact_phase_rad, impact_end (+1 light, -1 heavy, 0 both),
    impact_flight_s (free flight before the impact) all (I,); liftoff_t_s (L,);
    max_penetration_m the deepest contact seen; elapsed_s the world's wall-clock time [s];
    with a wall, wall_contact_t_s (W,) the times a contact with it began and
    wall_release_t_s the times one ended (else None); in a world of two colliding rods,
    pair_gap_m (F,) the distance between their shapes at each frame [m] (capped at
    PAIR_GAP_CAP_L rod lengths; else None).
    """

    seed: int
    heading0_rad: float
    t_s: np.ndarray
    com_m: np.ndarray
    quat: np.ndarray
    impact_t_s: np.ndarray
    impact_phase_rad: np.ndarray
    impact_end: np.ndarray
    impact_flight_s: np.ndarray
    liftoff_t_s: np.ndarray
    max_penetration_m: float
    elapsed_s: float
    wall_contact_t_s: np.ndarray | None = None
    wall_release_t_s: np.ndarray | None = None
    pair_gap_m: np.ndarray | None = None


def _check(name, v, lo, hi):
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}], got {v!r}")


def open_world(rod: Rod, poses, gamma: float, frequency_hz: float, settings: EngineSettings, *args, **kw):
    """The plate world of ``settings.engine`` (arguments as :class:`bouncing3d.bullet.PlateWorld`)."""
    if settings.engine == "bullet":
        return PlateWorld(rod, poses, gamma, frequency_hz, settings, *args, **kw)
    try:
        from .mujoco_world import MujocoPlateWorld
    except ImportError:
        raise RunError(MUJOCO_MISSING) from None
    return MujocoPlateWorld(rod, poses, gamma, frequency_hz, settings, *args, **kw)


MUJOCO_MISSING = "engine 'mujoco' needs the mujoco package: pip install 'polarrods[mujoco]'"


def initial_heading(seed: int) -> float:
    """Initial heading [rad] of the rod with this seed, uniform in [0, 2 pi)."""
    return float(np.random.default_rng(seed).uniform(0.0, 2 * np.pi))


def shape_flipped(seed: int, tie_break: str) -> bool:
    """Whether the rod with this seed gets its collision shape turned end for end."""
    if tie_break == "alternate":
        return seed % 2 == 1
    return tie_break == "minus"


def initial_tilt(seed: int, tilt_rad: float) -> float:
    """Initial tilt [rad] of the rod with this seed, uniform in [-tilt_rad, tilt_rad]."""
    rng = np.random.default_rng(seed)
    rng.uniform()
    return float(rng.uniform(-tilt_rad, tilt_rad))


def initial_pose(rod: Rod, heading_rad: float, tilt_rad: float, x_m: float = 0.0, y_m: float = 0.0):
    """(geometric centre [m] (3,), quaternion (4,)) of a rod at rest on z = 0 with
    this heading and tilt (light end raised by tilt_rad, lower rim on the plate)."""
    qt = np.array([0.0, np.sin(-tilt_rad / 2), 0.0, np.cos(tilt_rad / 2)])  # about -y: +x up
    q0 = quat_mul(qt, np.array([0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]))
    qz = np.array([0.0, 0.0, np.sin(heading_rad / 2), np.cos(heading_rad / 2)])
    q = quat_mul(qz, q0)
    a = abs(tilt_rad)
    z = 0.5 * rod.length_m * np.sin(a) + rod.radius_m * np.cos(a)
    if rod.shape == "capsule":
        z = (0.5 * rod.length_m - rod.radius_m) * np.sin(a) + rod.radius_m
    return np.array([x_m, y_m, z]), q


def simulate(config: RunConfig, progress=None) -> list[RunResult]:
    """Run one world; returns one :class:`RunResult` per seed.

    Each rod starts at rest lying on the plate (lowest line on z = 0).
    A rod touches the plate in a step when a contact point carried a normal
    force; impacts are the onsets of touching (after at least one step
    without), timed at the end of the step, with the free flight before them;
    lift-offs are the reverse.  Which end touched: the contact points' axial
    coordinates from the geometric centre are all > 0 (light), all < 0
    (heavy) or mixed (both).  ``progress`` is called with
    the simulated seconds done since the last call.
    """
    rod, st = config.rod, config.settings
    n = len(config.seeds)
    if config.starts is not None:
        places = [(x, y) for x, y, _ in config.starts]
        headings = [h for _, _, h in config.starts]
    else:
        places = [(k * config.spacing_m, 0.0) for k in range(n)]
        headings = [config.heading_rad if config.heading_rad is not None else initial_heading(s)
                    for s in config.seeds]
    poses = [initial_pose(rod, h, initial_tilt(s, config.tilt_rad), x, y)
             for (x, y), h, s in zip(places, headings, config.seeds)]
    dt = st.time_step_s
    n_steps = int(round(config.duration_s / dt))
    every = int(round(1.0 / (config.frame_rate_hz * dt)))
    n_frames = n_steps // every + 1
    flips = [shape_flipped(s, config.tie_break) for s in config.seeds]
    t0 = time.perf_counter()
    colliding = config.rod_rod_friction is not None
    with open_world(rod, poses, config.gamma, config.frequency_hz, st, flips,
                    config.wall_distance_m, config.rod_rod_friction) as world:
        restitution = SpeedDependentRestitution(world, rod)
        turns = FrameTurns(world, config.seeds, together=colliding) if config.frame_turns else None
        track = TrackRecorder(world, every, n_frames, turns)
        depth, impacts = Penetration(n), Impacts(world, rod, config.frequency_hz)
        walls = WallContacts(world) if world.wall is not None else None
        pair = RodPairGap(world, every, n_frames, PAIR_GAP_CAP_L * rod.length_m) \
            if colliding and n == 2 else None
        roughness = PlateRoughness(world, rod, config.seeds) if rod.roughness_slope_rad > 0 else None
        # after each step, in this order: the records of the step, the actuators (which change
        # the world), the records of the state they leave
        after_step = [o.after_step for o in (depth, impacts, roughness, turns, walls, pair, track)
                      if o is not None]
        before_step, world_step = restitution.before_step, world.step
        chunk = max(1, n_steps // 200) if progress is not None else n_steps + 1
        for step in range(1, n_steps + 1):
            before_step()
            world_step()
            contacts, t = PlateContacts(world), world.t_s
            for record in after_step:
                record(step, t, contacts)
            if step % chunk == 0:
                progress(chunk * dt)
    wall = time.perf_counter() - t0
    com, quat = track.com, track.quat
    if not np.all(np.isfinite(com)):
        raise FloatingPointError("non-finite rod position in the simulation")
    if np.abs(com[:, :, :2]).max() > st.plate_half_width_m - rod.length_m:
        raise RunError("a rod reached the edge of the plate: raise "
                       f"plate_half_width_m (now {st.plate_half_width_m:g} m) or shorten the run")
    t_frames = np.arange(n_frames) * every * dt
    out = []
    for i, s in enumerate(config.seeds):
        a = np.array(impacts.impacts[i], float).reshape(-1, 4)
        out.append(RunResult(seed=int(s), heading0_rad=headings[i], t_s=t_frames,
                             com_m=com[i], quat=quat[i], impact_t_s=a[:, 0],
                             impact_phase_rad=a[:, 1], impact_end=a[:, 2].astype(np.int8),
                             impact_flight_s=a[:, 3], liftoff_t_s=np.array(impacts.liftoffs[i], float),
                             max_penetration_m=float(depth.deepest[i]), elapsed_s=wall))
        if walls is not None:
            out[-1].wall_contact_t_s = np.array(walls.onsets[i], float)
            out[-1].wall_release_t_s = np.array(walls.releases[i], float)
        if pair is not None:
            out[-1].pair_gap_m = pair.gap_m
    return out


def drop_test(rod: Rod = Rod(), settings: EngineSettings = EngineSettings(),
              height_m: float = 2e-3, duration_s: float = 0.05) -> dict:
    """Drop the rod flat (axis horizontal, no spin) on a still plate from ``height_m``
    (gap under its lowest line [m]) and measure the effective restitution
    e = -v_after / v_before of the centre of mass at the first impact.

    Returns dict with e_eff, v_before_m_s, v_after_m_s, max_penetration_m.
    """
    pose = ([0.0, 0.0, rod.radius_m + height_m], heading_quaternion(0.0))
    pen, vz, touched = 0.0, [], []
    with open_world(rod, [pose], 0.0, FREQUENCY_HZ, settings) as world:
        restitution = SpeedDependentRestitution(world, rod)
        for _ in range(int(round(duration_s / settings.time_step_s))):
            restitution.before_step()
            world.step()
            pts = world.contacts()
            for _, _, dist, _ in pts:
                pen = max(pen, -dist)
            vz.append(world.velocity(0)[0][2])
            touched.append(bool(pts))
    vz, touched = np.array(vz), np.array(touched)
    k = int(np.argmax(touched))            # first touching step
    if not touched.any():
        raise RunError("the rod never reached the plate in the drop test")
    v_before = vz[k - 1]
    j = k + int(np.argmax(~touched[k:]))   # first free step after the impact
    v_after = vz[j]
    return {"e_eff": float(-v_after / v_before), "v_before_m_s": float(v_before),
            "v_after_m_s": float(v_after), "max_penetration_m": float(pen)}


def side_view_track(base_config: dict, gamma: float, cycles: int = 6, settle_s: float = 1.0):
    """Run the first rod of a sweep's ``base_config`` briefly at 1/dt frames per second (a side
    camera's view); returns t_s, plate z, lowest points of the light and heavy ends (lab frame) [m]."""
    rod = Rod(**base_config["rod"])
    st = EngineSettings(**base_config["settings"])
    f = base_config["frequency_hz"]
    cfg = RunConfig(gamma=gamma, duration_s=settle_s + cycles / f, seeds=(base_config["seeds"][0],),
                    frequency_hz=f, frame_rate_hz=min(1.0 / st.time_step_s, 10000.0),
                    rod=rod, settings=st)
    r = simulate(cfg)[0]
    keep = r.t_s >= settle_s
    t, com, q = r.t_s[keep], r.com_m[keep], r.quat[keep]
    zp = cfg.amplitude_m * np.sin(2 * np.pi * f * t)
    light, heavy = end_heights(rod, com, q)
    return t, zp, light + zp, heavy + zp

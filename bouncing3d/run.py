"""One simulation (one Gamma, one or several seeds) and the drop test.

Each seed is one rod.  Several rods can share a world: they collide only with
the plate, never with each other, so each rod's motion is that of a lone rod
(tested in tests/test_bouncing3d_engine.py).  Everything here is SI and in the
plate frame (the plate's top face is z = 0); lab heights are z + A sin(w t).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, asdict

import numpy as np

from .bullet import EngineSettings, PlateWorld, G_M_S2
from .rod import Rod
from .geometry import end_heights, heading_quaternion, quat_mul, rod_axis

FREQUENCY_HZ = 75.0
END_LIGHT, END_HEAVY, END_BOTH = 1, -1, 0
REACH_M = 1e-6     # the restitution is kept up to date while the rod's lowest point is
                   # within the collision margin plus this of the plate [m]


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
    frame_turns : turn each rod, with its velocities, by a random angle about the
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
    frame_turns: bool = True
    rod: Rod = field(default_factory=Rod)
    settings: EngineSettings = field(default_factory=EngineSettings)

    def __post_init__(self):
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
        d = asdict(self)
        d["seeds"] = list(self.seeds)
        return d


@dataclass
class RunResult:
    """Output for one rod (seed).

    t_s (F,), com_m (F, 3) centre of mass in the plate frame, quat (F, 4)
    body orientation (x, y, z, w; body z axis points to the light end);
    impact_t_s, impact_phase_rad, impact_end (+1 light, -1 heavy, 0 both),
    impact_flight_s (free flight before the impact) all (I,); liftoff_t_s (L,);
    max_penetration_m the deepest contact seen; wall_s the world's wall time;
    with a wall, wall_contact_t_s (W,) the times a contact with it began and
    wall_release_t_s the times one ended (else None).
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
    wall_s: float
    wall_contact_t_s: np.ndarray | None = None
    wall_release_t_s: np.ndarray | None = None


def _check(name, v, lo, hi):
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}], got {v!r}")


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


def initial_pose(rod: Rod, heading_rad: float, tilt_rad: float, x_m: float = 0.0):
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
    return np.array([x_m, 0.0, z]), q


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
    headings = [config.heading_rad if config.heading_rad is not None else initial_heading(s)
                for s in config.seeds]
    poses = [initial_pose(rod, h, initial_tilt(s, config.tilt_rad), k * config.spacing_m)
             for k, (h, s) in enumerate(zip(headings, config.seeds))]
    dt = st.time_step_s
    n_steps = int(round(config.duration_s / dt))
    every = int(round(1.0 / (config.frame_rate_hz * dt)))
    n_frames = n_steps // every + 1
    w = 2 * np.pi * config.frequency_hz
    t_frames = np.arange(n_frames) * every * dt
    com = np.empty((n, n_frames, 3))
    quat = np.empty((n, n_frames, 4))
    flips = [shape_flipped(s, config.tie_break) for s in config.seeds]
    imp = [[] for _ in range(n)]
    lift = [[] for _ in range(n)]
    pen = [0.0] * n
    touching = set()                  # released just touching; the first contact
    settled = set()                   # is the release, not an impact
    last_contact_t = [0.0] * n
    two_pi = 2 * np.pi
    zc = rod.com_body_m()[2]
    rough = rod.roughness_slope_rad
    rngs = [roughness_rng(s) for s in config.seeds]
    slopes = [{END_LIGHT: None, END_HEAVY: None} for _ in range(n)]   # released lying: no landing
    at_wall, wall_on, wall_off = set(), [[] for _ in range(n)], [[] for _ in range(n)]
    t0 = time.perf_counter()
    with PlateWorld(rod, poses, config.gamma, config.frequency_hz, st, flips,
                    config.wall_distance_m) as world:
        for i in range(n):
            com[i, 0], quat[i, 0] = world.com_pose(i)
        f = 1
        chunk = max(1, n_steps // 200)
        restitution = SpeedDependentRestitution(world, rod)
        turns = FrameTurns(world, config.seeds) if config.frame_turns else None
        for step in range(1, n_steps + 1):
            restitution.before_step()
            world.step()
            t = world.t_s
            by_rod = {}
            force = {}
            for i, pos, dist, fn in world.contacts():
                by_rod.setdefault(i, []).append(pos)
                force.setdefault(i, []).append(fn)
                if -dist > pen[i]:
                    pen[i] = -dist
            if rough > 0.0:
                for i in range(n):
                    if i in by_rod:
                        _rough_contact(world, i, by_rod[i], force[i], zc, dt, slopes[i], rngs[i], rough)
                    else:
                        slopes[i] = {}
            if by_rod.keys() != touching:
                now = set(by_rod)
                for i in now - touching:
                    if i not in settled:
                        settled.add(i)
                        continue
                    c, q = world.com_pose(i)
                    u = rod_axis(q)
                    s = (np.asarray(by_rod[i]) - (c - u * zc)) @ u
                    end = END_LIGHT if np.all(s > 0) else END_HEAVY if np.all(s < 0) else END_BOTH
                    imp[i].append((t, (w * t) % two_pi, end, t - last_contact_t[i]))
                for i in touching - now:
                    lift[i].append(t)
                    last_contact_t[i] = t - dt
                touching = now
            if turns is not None:
                turns.after_step(by_rod, step)
            if world.wall is not None:
                now = {c[0] for c in world.wall_contacts()}
                for i in now - at_wall:
                    wall_on[i].append(t)
                for i in at_wall - now:
                    wall_off[i].append(t)
                at_wall = now
            if step % every == 0:
                for i in range(n):
                    com[i, f], quat[i, f] = world.com_pose(i) if turns is None else turns.pose(i)
                f += 1
            if progress is not None and step % chunk == 0:
                progress(chunk * dt)
    wall = time.perf_counter() - t0
    if not np.all(np.isfinite(com)):
        raise FloatingPointError("non-finite rod position in the simulation")
    if np.abs(com[:, :, :2]).max() > st.plate_half_width_m - rod.length_m:
        raise RunError("a rod reached the edge of the plate: raise "
                           f"plate_half_width_m (now {st.plate_half_width_m:g} m) or shorten the run")
    out = []
    for i, s in enumerate(config.seeds):
        a = np.array(imp[i], float).reshape(-1, 4)
        out.append(RunResult(seed=int(s), heading0_rad=headings[i], t_s=t_frames,
                             com_m=com[i], quat=quat[i], impact_t_s=a[:, 0],
                             impact_phase_rad=a[:, 1], impact_end=a[:, 2].astype(np.int8),
                             impact_flight_s=a[:, 3], liftoff_t_s=np.array(lift[i], float),
                             max_penetration_m=float(pen[i]), wall_s=wall))
        if config.wall_distance_m is not None:
            out[-1].wall_contact_t_s = np.array(wall_on[i], float)
            out[-1].wall_release_t_s = np.array(wall_off[i], float)
    return out


def turn_seed(seed: int) -> np.random.SeedSequence:
    """Seed of the random frame turns of the rod with this seed (its own stream)."""
    return np.random.SeedSequence([int(seed), 0x7475726E])


class FrameTurns:
    """The random turns of :attr:`RunConfig.frame_turns`.  A rod is armed while it
    touches the plate and turned by an angle uniform in [0, 2 pi) at the first
    checked step after that with no manifold point on the plate.  Its recorded pose is the world
    pose turned back: com = a + R(-psi) (x - b), quat = q_z(-psi) q, with psi the sum
    of its turns and a, b its recorded and world positions at the last turn."""

    CHECK_EVERY = 8

    def __init__(self, world: PlateWorld, seeds):
        self.world = world
        self.rngs = [np.random.default_rng(turn_seed(s)) for s in seeds]
        self.psi = [0.0] * len(seeds)
        self.armed = [False] * len(seeds)
        self.recorded_at = [world.com_pose(i)[0] for i in range(len(seeds))]
        self.world_at = [p.copy() for p in self.recorded_at]

    def after_step(self, touching, step: int) -> None:
        """``touching``: the rods that carried a plate contact force in this step; the
        manifold is looked at every CHECK_EVERY steps only (a flight lasts longer)."""
        check = step % self.CHECK_EVERY == 0
        for i, armed in enumerate(self.armed):
            if i in touching:
                self.armed[i] = True
            elif armed and check and not self.world.near_plate(i):
                recorded, _ = self.pose(i)
                angle = float(self.rngs[i].uniform(0.0, 2 * math.pi))
                self.world_at[i] = self.world.com_pose(i)[0]
                self.recorded_at[i] = recorded
                self.world.turn_about_vertical(i, angle)
                self.psi[i] += angle
                self.armed[i] = False

    def pose(self, i: int):
        """(recorded centre of mass [m] (3,), recorded quaternion (x, y, z, w)) of rod i."""
        p, q = self.world.com_pose(i)
        c, s = math.cos(self.psi[i]), math.sin(self.psi[i])
        d = p - self.world_at[i]
        com = self.recorded_at[i] + np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
        back = np.array([0.0, 0.0, -math.sin(0.5 * self.psi[i]), math.cos(0.5 * self.psi[i])])
        return com, quat_mul(back, q)


class SpeedDependentRestitution:
    """Gives each rod about to land the restitution of its contact law at the
    approach speed of the point that lands.

    Before every step, for each rod: the lowest point p of its collision shape
    (the lowest rim point of the lower end face of a cylinder, the bottom of the
    lower cap of a capsule) and, if p is within the collision margin of the
    plate (see :meth:`before_step`), the vertical velocity of that material point, v_z + (omega x (p - com))_z.  If
    it approaches faster than the engine's restitution threshold (Bullet
    restitutes nothing slower), the rod's restitution is set to e(-v_z) (to
    within 1e-3).  Bullet copies the body's restitution into every contact
    point it creates or updates in a step, so a landing takes the value of its
    own approach speed.  (Bullet's manifold holds no point before the contact,
    so the approach is found from the geometry.)  A constant law is set once,
    at construction.
    """

    def __init__(self, world: PlateWorld, rod: Rod):
        self.world, self.rod = world, rod
        self.active = rod.restitution_law != "constant"
        self.last = [rod.restitution] * len(world.rods)
        self.threshold = world.settings.restitution_velocity_threshold_m_s
        zc = rod.com_body_m()[2]
        half = 0.5 * rod.length_m - (rod.radius_m if rod.shape == "capsule" else 0.0)
        self.ends = (half - zc, -half - zc)      # axial positions of the end centres from the com
        self.radius = rod.radius_m
        self.capsule = rod.shape == "capsule"
        self.arm = math.hypot(0.5 * rod.length_m + abs(zc), rod.radius_m)  # farthest point from the com
        self.g_max = G_M_S2 * (1.0 + world.gamma)      # largest |plate-frame gravity|
        self.wait = [0] * len(world.rods)
        self.reach = world.settings.collision_margin_m + REACH_M

    def lowest_point(self, i: int):
        """(lowest point of rod i [m] (3-tuple), vertical velocity of that material
        point [m/s], a bound on the downward speed any point of the rod can reach
        in free flight before gravity adds to it [m/s])."""
        (cx, cy, cz), (x, y, z, w) = self.world.com_pose_tuple(i)
        (vx, vy, vz), (ox, oy, oz) = self.world.velocity_tuple(i)
        ux, uy, uz = 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)
        s = self.ends[1] if uz > 0.0 else self.ends[0]          # the lower end
        px, py, pz = cx + ux * s, cy + uy * s, cz + uz * s
        if self.capsule:
            pz -= self.radius
        else:
            # rim point: radius along (-e_z + u_z u) / sin(tilt), the most downward
            # direction across the axis
            sin = math.sqrt(max(0.0, 1.0 - uz * uz))
            if sin > 1e-9:
                k = self.radius / sin
                px += k * uz * ux
                py += k * uz * uy
                pz += k * (uz * uz - 1.0)
        bound = abs(vz) + math.sqrt(ox * ox + oy * oy + oz * oz) * self.arm
        return (px, py, pz), vz + ox * (py - cy) - oy * (px - cx), bound

    def before_step(self) -> None:
        """Update the rods that can land in this step.  A rod whose lowest point
        is farther from the plate than the collision margin (+ REACH_M) is not
        looked at again for one step less than it needs at least to fall that
        far (a bound from its speed, spin and the largest plate-frame gravity)."""
        if not self.active:
            return
        dt = self.world.settings.time_step_s
        for i in range(len(self.last)):
            if self.wait[i] > 0:
                self.wait[i] -= 1
                continue
            (_, _, pz), vz, bound = self.lowest_point(i)
            gap = pz - self.reach
            if gap > 0.0:
                a = self.g_max
                self.wait[i] = int((math.sqrt(bound * bound + 2.0 * a * gap) - bound) / a / dt) - 1
                if self.wait[i] > 0:
                    continue
            if -vz < self.threshold:
                continue
            e = self.rod.restitution_at(-vz)
            if abs(e - self.last[i]) > 1e-3:
                self.world.set_restitution(i, e)
                self.last[i] = e


def roughness_rng(seed: int) -> np.random.Generator:
    """The random stream of the surface tilts of the rod with this seed (its own,
    so a rod's motion does not depend on the other rods in its world)."""
    return np.random.default_rng([int(seed), 0x5107E])


def _rough_contact(world, i, points, forces, zc, dt, slopes, rng, slope_rad):
    """Tilt the plate normal under each end of rod i that touches it.

    points, forces : the rod's touching contact points [m] and normal forces [N]
    in the last step.  An end (light or heavy: the sign of the point's axial
    coordinate) *lands* when it carries force now and did not in the step
    before; it then draws the slopes (a_x, a_y) ~ N(0, slope_rad^2) of the
    surface patch it landed on and keeps them while it stays in contact.  The
    force along the tilted normal (a_x, a_y, 1) has the horizontal part
    (a_x, a_y) F_n (first order in a), applied at the mean contact point of the
    end: for the landing step, as an impulse F_n dt at once (Bullet resolves a
    collision, restitution included, in the step the contact appears); for
    the following steps of a sustained contact, as a force during the next
    step, so that friction balances it in the same solve (a rod resting on a
    tilted patch stays put).  ``slopes`` (end -> slopes; None for the contact
    the rod was released in) is updated in place.
    """
    (cx, cy, cz), (x, y, z, w) = world.com_pose_tuple(i)
    # body z axis (toward the light end) and the geometric centre
    ux, uy, uz = 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)
    gx, gy, gz = cx - ux * zc, cy - uy * zc, cz - uz * zc
    acc = {}                                   # end -> [sum F, sum x, sum y, sum z, n]
    for (px, py, pz), f in zip(points, forces):
        e = END_LIGHT if (px - gx) * ux + (py - gy) * uy + (pz - gz) * uz > 0.0 else END_HEAVY
        a = acc.get(e)
        if a is None:
            acc[e] = [f, px, py, pz, 1]
        else:
            a[0] += f; a[1] += px; a[2] += py; a[3] += pz; a[4] += 1
    for e in (END_LIGHT, END_HEAVY):
        if e not in acc:
            slopes.pop(e, None)
            continue
        f, sx, sy, sz, k = acc[e]
        point = (sx / k, sy / k, sz / k)
        if e not in slopes:
            a = slopes[e] = rng.normal(0.0, slope_rad, 2)
            world.apply_impulse(i, point, (a[0] * f * dt, a[1] * f * dt, 0.0))
        elif slopes[e] is not None:
            a = slopes[e]
            world.apply_force(i, point, (a[0] * f, a[1] * f, 0.0))


def drop_test(rod: Rod = Rod(), settings: EngineSettings = EngineSettings(),
              height_m: float = 2e-3, duration_s: float = 0.05) -> dict:
    """Drop the rod flat (axis horizontal, no spin) on a still plate from ``height_m``
    (gap under its lowest line [m]) and measure the effective restitution
    e = -v_after / v_before of the centre of mass at the first impact.

    Returns dict with e_eff, v_before_m_s, v_after_m_s, max_penetration_m.
    """
    pose = ([0.0, 0.0, rod.radius_m + height_m], heading_quaternion(0.0))
    pen, vz, touched = 0.0, [], []
    with PlateWorld(rod, [pose], 0.0, FREQUENCY_HZ, settings) as world:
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

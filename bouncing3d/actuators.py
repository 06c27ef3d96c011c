"""What changes the world of :func:`bouncing3d.run.simulate` besides the engine's own step:
:class:`SpeedDependentRestitution` (before each step, the restitution of the rods about to
land), :class:`PlateRoughness` (after each step, the tilted patches under the ends that
touch) and :class:`FrameTurns` (after each step, the random turns that hide Bullet's
lab-frame friction axes).  They act in the order of the engine calls, between the records of
the step and those of the state (:mod:`bouncing3d.observers`).
"""
from __future__ import annotations

import math

import numpy as np

from .bullet import G_M_S2, PlateWorld
from .geometry import quat_mul
from .observers import END_HEAVY, END_LIGHT, PlateContacts, axis_and_centre
from .rod import Rod

REACH_M = 1e-6     # the restitution is kept up to date while the rod's lowest point is
                   # within the collision margin plus this of the plate [m]


class PlateRoughness:
    """The plate's roughness (:attr:`Rod.roughness_slope_rad`): each end that touches gets the
    tilted normal of the patch it landed on (:func:`rough_contact`); each rod its own stream
    (:func:`roughness_rng`). Released lying, a rod's first contact is no landing."""

    def __init__(self, world: PlateWorld, rod: Rod, seeds):
        self.world, self.slope = world, rod.roughness_slope_rad
        self.zc, self.dt = rod.com_body_m()[2], world.settings.time_step_s
        self.rngs = [roughness_rng(s) for s in seeds]
        self.slopes = [{END_LIGHT: None, END_HEAVY: None} for _ in seeds]
        self.holding = set(range(len(seeds)))      # the rods whose slopes are not empty

    def after_step(self, step, t, contacts: PlateContacts):
        touching, holding = contacts.points, self.holding
        if touching:
            forces, slopes, rngs = contacts.forces, self.slopes, self.rngs
            for i in (sorted(touching) if len(touching) > 1 else touching):
                rough_contact(self.world, i, touching[i], forces[i], self.zc, self.dt,
                              slopes[i], rngs[i], self.slope)
                holding.add(i)
        if len(holding) > len(touching):
            for i in [i for i in holding if i not in touching]:
                self.slopes[i] = {}
                holding.discard(i)


def turn_seed(seed: int) -> np.random.SeedSequence:
    """Seed of the random frame turns of the rod with this seed (its own stream)."""
    return np.random.SeedSequence([int(seed), 0x7475726E])


class FrameTurns:
    """The random turns of :attr:`RunConfig.frame_turns`.  A rod is armed while it
    touches the plate and turned by an angle uniform in [0, 2 pi) at the first
    checked step after that with no manifold point on the plate.  Its recorded pose is the world
    pose turned back: com = a + R(-psi) (x - b), quat = q_z(-psi) q, with psi the sum
    of its turns and a, b its recorded and world positions just after the last turn.

    ``together``: the rods collide with each other, so all of them are turned at once, rigidly
    about their mean centre of mass (their contacts kept), with the first rod's stream, at the first
    checked step at which every rod is armed and none has a manifold point on the plate."""

    CHECK_EVERY = 8

    def __init__(self, world: PlateWorld, seeds, together: bool = False):
        self.world, self.together = world, together
        self.rngs = [np.random.default_rng(turn_seed(s)) for s in seeds]
        self.psi = [0.0] * len(seeds)
        self.armed = [False] * len(seeds)
        # positions [m] as 3-tuples of floats (the per-frame pose works on plain floats)
        self.recorded_at = [world.com_pose_tuple(i)[0] for i in range(len(seeds))]
        self.world_at = list(self.recorded_at)

    def after_step(self, step, t, contacts: PlateContacts) -> None:
        """The rods touching are those that carried a plate contact force in this step; the
        manifold is looked at every CHECK_EVERY steps only (a flight lasts longer)."""
        touching = contacts.points
        check = step % self.CHECK_EVERY == 0
        for i in touching:
            self.armed[i] = True
        if not check:
            return
        if self.together:
            group = range(len(self.armed))
            if all(self.armed) and not contacts.near:
                self._turn(list(group), self.rngs[0])
            return
        for i, armed in enumerate(self.armed):
            if armed and i not in contacts.near:
                self._turn([i], self.rngs[i])

    def _turn(self, group, rng) -> None:
        angle = float(rng.uniform(0.0, 2 * math.pi))
        recorded = [tuple(self.pose(i)[0].tolist()) for i in group]
        self.world.turn_rods_about_vertical(group, angle)
        for i, r in zip(group, recorded):
            self.recorded_at[i] = r
            self.world_at[i] = self.world.com_pose_tuple(i)[0]
            self.psi[i] += angle
            self.armed[i] = False

    def pose(self, i: int):
        """(recorded centre of mass [m] (3,), recorded quaternion (x, y, z, w)) of rod i."""
        (px, py, pz), q = self.world.com_pose_tuple(i)
        psi = self.psi[i]
        c, s = math.cos(psi), math.sin(psi)
        (ax, ay, az), (bx, by, bz) = self.recorded_at[i], self.world_at[i]
        dx, dy, dz = px - bx, py - by, pz - bz
        com = np.array([ax + (c * dx + s * dy), ay + (-s * dx + c * dy), az + dz])
        return com, quat_mul((0.0, 0.0, -math.sin(0.5 * psi), math.cos(0.5 * psi)), q)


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
        self.step = 0
        self.due = {1: list(range(len(world.rods)))}     # step -> the rods looked at in it
        self.reach = world.settings.collision_margin_m + REACH_M
        self.dt = world.settings.time_step_s

    def lowest_point(self, i: int):
        """(lowest point of rod i [m] (3-tuple), vertical velocity of that material
        point [m/s], a bound on the downward speed any point of the rod can reach
        in free flight before gravity adds to it [m/s])."""
        return self._lowest(*self.world.state_tuple(i))

    def _lowest(self, c, q, v, o):
        """:meth:`lowest_point` of the state (com [m], quaternion (x, y, z, w), velocity
        [m/s], angular velocity [rad/s]), each a tuple."""
        cx, cy, cz = c
        x, y, z, w = q
        ox, oy, oz = o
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
        vz = v[2]
        bound = abs(vz) + math.sqrt(ox * ox + oy * oy + oz * oz) * self.arm
        return (px, py, pz), vz + ox * (py - cy) - oy * (px - cx), bound

    def before_step(self) -> None:
        """Update the rods that can land in this step.  A rod whose lowest point
        is farther from the plate than the collision margin (+ REACH_M) is not
        looked at again for one step less than it needs at least to fall that
        far (a bound from its speed, spin and the largest plate-frame gravity)."""
        if not self.active:
            return
        self.step += 1
        due = self.due.pop(self.step, None)
        if due is None:
            return
        state, lowest, calendar = self.world.state_tuple, self._lowest, self.due
        reach, a, dt, now, threshold = self.reach, self.g_max, self.dt, self.step, self.threshold
        last = self.last
        for i in (sorted(due) if len(due) > 1 else due):
            (_, _, pz), vz, bound = lowest(*state(i))
            gap = pz - reach
            if gap > 0.0:
                wait = int((math.sqrt(bound * bound + 2.0 * a * gap) - bound) / a / dt) - 1
                if wait > 0:
                    calendar.setdefault(now + wait + 1, []).append(i)
                    continue
            calendar.setdefault(now + 1, []).append(i)
            if -vz < threshold:
                continue
            e = self.rod.restitution_at(-vz)
            if abs(e - last[i]) > 1e-3:
                self.world.set_restitution(i, e)
                last[i] = e


def roughness_rng(seed: int) -> np.random.Generator:
    """The random stream of the surface tilts of the rod with this seed (its own,
    so a rod's motion does not depend on the other rods in its world)."""
    return np.random.default_rng([int(seed), 0x5107E])


def rough_contact(world, i, points, forces, zc, dt, slopes, rng, slope_rad):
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
    (ux, uy, uz), (gx, gy, gz) = axis_and_centre(world, i, zc)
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

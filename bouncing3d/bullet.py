"""The only module that talks to pybullet.

SI units at the interface.  Inside, lengths are multiplied by
``EngineSettings.length_scale`` (masses and times are unchanged), so
accelerations, velocities and forces carry one factor of the scale and
moments of inertia two.  The plate is driven in its own frame: the plate is a
static box whose top face is z = 0 and the rods feel the effective gravity
g_eff(t) = -g (1 - Gamma sin(w t)), which is exact for a rigid plate moving as
z_p = A sin(w t) with Gamma = A w^2 / g.  Lab heights are plate-frame heights
plus z_p(t).

pybullet keeps some settings (the contact breaking threshold) in process-wide
globals, so every global setting is applied on every :class:`PlateWorld`
construction, and a process should hold one world at a time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np

from ._quiet import quiet_import

pb = quiet_import("pybullet")      # its C library prints a build-time banner on import

from .rod import Rod

from rods_common.constants import G_M_S2


WALL_HEIGHT_M = 0.02        # the wall of PlateWorld: 4 rod diameters tall,
WALL_THICKNESS_M = 0.01     # and 1 cm thick [m]
CONTAINER_SEGMENTS = 96     # boxes of the circular wall
COMPOUND_LIMIT = 16         # pybullet builds at most this many shapes into one compound
ENGINES = ("bullet", "mujoco")
TIME_STEP_S = {"bullet": 5e-5, "mujoco": 2e-5}    # the default time step of each engine [s]
MUJOCO_ONLY = ("engine", "contact_time_s")


@dataclass(frozen=True)
class EngineSettings:
    """Numerical settings (SI).

    time_step_s : integration step [s] (default: TIME_STEP_S of the engine).
    length_scale : internal length unit is 1/length_scale m.
    solver_iterations : sequential-impulse iterations per step.
    collision_margin_m : convex collision margin of the rod shape [m].
    contact_breaking_threshold_m : distance at which cached contact points
        are dropped [m] (process-wide in Bullet).
    restitution_velocity_threshold_m_s : restitution is zeroed below this
        normal approach speed [m/s].
    split_impulse : use split impulse (position correction without adding
        momentum).
    split_impulse_penetration_threshold_m : penetration above which split
        impulse is used [m].
    erp : error reduction for contacts (position correction per step).
    maximal_coordinates : build the rod as a btRigidBody instead of a
        btMultiBody (same results in the drop test; off by default).
    plate_half_width_m, plate_thickness_m : the box plate [m].
    plate_shape : "box" (default) or "plane" (GEOM_PLANE).
    cone_friction : Bullet's cone approximation of Coulomb friction instead of its
        pyramid.  Both are anisotropic in the lab frame: a rod sliding on the plate
        at 15-30 degrees from a lab axis feels a friction force up to 14 degrees
        (pyramid) or 6 degrees (cone) off the slip direction, and a spin
        (docs/bouncing3d.md; ``RunConfig.frame_turns`` randomises the lab axes).
    engine : "bullet" (pybullet, the default) or "mujoco" (:mod:`bouncing3d.mujoco_world`,
        the ``mujoco`` extra: lone rods only, isotropic friction, no frame turns needed).
    contact_time_s : MuJoCo only: the undamped half period of its soft contact [s], which
        sets the contact's stiffness (at least two time steps).
    rod_segments : 1 = one convex cylinder (Bullet adds one contact point per
        step, so a flat landing is taken one end first); n > 1 = the same
        cylinder as n coaxial slices (a flat landing touches along the whole
        line at once; see docs/bouncing3d.md for why this is not the default).
    """

    time_step_s: float | None = None
    length_scale: float = 100.0
    solver_iterations: int = 50
    collision_margin_m: float = 1e-5
    contact_breaking_threshold_m: float = 2e-4
    restitution_velocity_threshold_m_s: float = 1e-3
    split_impulse: bool = True
    split_impulse_penetration_threshold_m: float = 1e-3
    erp: float = 0.0
    maximal_coordinates: bool = False
    plate_half_width_m: float = 20.0
    plate_thickness_m: float = 0.02
    plate_shape: str = "box"
    rod_segments: int = 1
    cone_friction: bool = True
    engine: str = "bullet"
    contact_time_s: float = 2e-4

    def __post_init__(self):
        if self.time_step_s is None:
            object.__setattr__(self, "time_step_s", TIME_STEP_S.get(self.engine, TIME_STEP_S["bullet"]))
        for name, lo, hi in (("time_step_s", 1e-6, 1e-2), ("length_scale", 1.0, 1e4),
                             ("solver_iterations", 1, 10000),
                             ("collision_margin_m", 0.0, 1e-3),
                             ("contact_breaking_threshold_m", 1e-7, 1e-2),
                             ("restitution_velocity_threshold_m_s", 0.0, 1.0),
                             ("erp", 0.0, 1.0), ("split_impulse_penetration_threshold_m", -1e-2, 1e-2), ("plate_half_width_m", 0.1, 1e3),
                             ("plate_thickness_m", 1e-3, 1.0), ("rod_segments", 1, 16)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (np.isfinite(v) and lo <= v <= hi) \
                    or (name in ("solver_iterations", "rod_segments") and v != int(v)):
                whole = "a whole number " if name in ("solver_iterations", "rod_segments") else ""
                raise ValueError(f"{name} must be {whole}in [{lo:g}, {hi:g}], got {v!r}")

        if self.engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, got {self.engine!r}")
        if not (isinstance(self.contact_time_s, (int, float)) and not isinstance(self.contact_time_s, bool)
                and 2 * self.time_step_s <= self.contact_time_s <= 0.01):
            raise ValueError(f"contact_time_s must be in [2 time_step_s, 0.01] = [{2 * self.time_step_s:g}, 0.01] s, "
                             f"got {self.contact_time_s!r}")
        if self.plate_shape not in ("box", "plane"):
            raise ValueError(f"plate_shape must be 'box' or 'plane', got {self.plate_shape!r}")

    def to_dict(self) -> dict:
        """The settings as JSON-ready data; a Bullet world's leaves out the MuJoCo-only fields
        (so its files keep their form)."""
        d = asdict(self)
        if self.engine == "bullet":
            for key in MUJOCO_ONLY:
                del d[key]
        return d


def plate_gravity_m_s2(t_s, gamma: float, frequency_hz: float):
    """Effective vertical gravity in the plate frame [m/s^2]: -g (1 - Gamma sin wt)."""
    return -G_M_S2 * (1.0 - gamma * np.sin(2 * np.pi * frequency_hz * np.asarray(t_s)))


class PlateWorld:
    """Rods on a shaken plate; rods never collide with each other.

    Parameters
    ----------
    rod : the rod (all rods in a world are identical).
    poses : list of (geometric-centre position [m] shape (3,), quaternion
        (x, y, z, w) shape (4,)) in the plate frame, one per rod.
    gamma, frequency_hz : plate drive.
    settings : numerical settings.
    flips : per rod, whether its collision shape is built turned end for end
        (the same geometry; it only changes which end Bullet's cylinder support
        function picks when the axis is exactly horizontal).  Default: none.
    wall_y_m : if given, a vertical wall fixed to the plate whose face is the plane
        y = wall_y_m (rods on the side y < wall_y_m), WALL_HEIGHT_M tall, spanning the
        plate; its contact with a rod has the rod's friction and restitution (the
        container is aluminium like the plate).  Its contacts are in :meth:`wall_contacts`.
    rod_rod_friction : if given, the rods collide with each other, with this Coulomb
        coefficient; else they pass through each other (each rod is a lone rod).  Bullet
        multiplies the two bodies' coefficients, so the rods get sqrt(mu_rr) and the plate
        and wall lateral_friction / sqrt(mu_rr), which keeps every rod-plate and rod-wall
        pair at the rod's lateral_friction (its rolling and spinning lengths are divided
        by the plate's coefficient for the same reason).  The restitution of a rod-rod
        contact is the product of the two rods' current values (:meth:`set_restitution`).
    container_radius_m : if given (and no ``wall_y_m``), a circular wall about the origin
        whose inner face is at this radius: CONTAINER_SEGMENTS boxes, WALL_HEIGHT_M tall and
        WALL_THICKNESS_M thick, each touching the circle at its middle (the polygon strays at
        most R (1 - cos(pi / n)) from it, 0.05 % of R), of the flat wall's material.
    """

    def __init__(self, rod: Rod, poses, gamma: float, frequency_hz: float,
                 settings: EngineSettings = EngineSettings(), flips=None,
                 wall_y_m: float | None = None, rod_rod_friction: float | None = None,
                 container_radius_m: float | None = None):
        self.rod, self.gamma, self.frequency_hz, self.settings = rod, gamma, frequency_hz, settings
        self.collide = rod_rod_friction is not None
        if self.collide and not (math.isfinite(rod_rod_friction) and 0.0 < rod_rod_friction <= 2.0):
            raise ValueError(f"rod_rod_friction must be in (0, 2], got {rod_rod_friction!r}")
        # each body's coefficient, such that the pairs' products are the wanted values
        self._rod_mu = math.sqrt(rod_rod_friction) if self.collide else rod.lateral_friction
        self._surface_mu = rod.lateral_friction / self._rod_mu if self.collide else 1.0
        self.s = float(settings.length_scale)
        self._inertia = rod.inertia_kg_m2()
        self._w = 2 * math.pi * frequency_hz
        self._g_scaled = -G_M_S2 * self.s                 # [internal length / s^2]
        self._dt = settings.time_step_s
        self._half_dt = 0.5 * settings.time_step_s
        self.t_s = 0.0
        self.n_steps = 0
        self.cid = pb.connect(pb.DIRECT)
        c = self.cid
        s = self.s
        pb.resetSimulation(physicsClientId=c)
        pb.setTimeStep(settings.time_step_s, physicsClientId=c)
        # Every global setting, every time (some are process-wide in Bullet).
        pb.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step_s, numSubSteps=0,
            numSolverIterations=int(settings.solver_iterations),
            useSplitImpulse=int(settings.split_impulse),
            splitImpulsePenetrationThreshold=settings.split_impulse_penetration_threshold_m * s,
            contactBreakingThreshold=settings.contact_breaking_threshold_m * s,
            restitutionVelocityThreshold=settings.restitution_velocity_threshold_m_s * s,
            contactSlop=0.0, warmStartingFactor=0.0,
            erp=settings.erp, contactERP=settings.erp, frictionERP=settings.erp,
            globalCFM=0.0, solverResidualThreshold=0.0, enableConeFriction=int(settings.cone_friction),
            deterministicOverlappingPairs=1, allowedCcdPenetration=0.0,
            enableSAT=0, minimumSolverIslandSize=1, maxNumCmdPer1ms=0,
            constraintSolverType=pb.CONSTRAINT_SOLVER_LCP_SI,
            physicsClientId=c)
        self._set_gravity(0.0)

        hw, th = settings.plate_half_width_m * s, settings.plate_thickness_m * s
        if settings.plate_shape == "box":
            plate_shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[hw, hw, th / 2],
                                                  physicsClientId=c)
            zp = -th / 2
        else:
            plate_shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
            zp = 0.0
        self.plate = pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=plate_shape,
                                        basePosition=[0, 0, zp], physicsClientId=c)
        pb.changeDynamics(self.plate, -1, lateralFriction=self._surface_mu, restitution=1.0,
                          rollingFriction=0.0, spinningFriction=0.0,
                          contactProcessingThreshold=0.0, physicsClientId=c)

        self.wall = None
        if wall_y_m is not None:
            wall_shape = pb.createCollisionShape(
                pb.GEOM_BOX, halfExtents=[hw, WALL_THICKNESS_M * s / 2, WALL_HEIGHT_M * s / 2],
                physicsClientId=c)
            self.wall = pb.createMultiBody(
                baseMass=0.0, baseCollisionShapeIndex=wall_shape,
                basePosition=[0, (wall_y_m + WALL_THICKNESS_M / 2) * s, WALL_HEIGHT_M * s / 2],
                physicsClientId=c)
            pb.changeDynamics(self.wall, -1, lateralFriction=self._surface_mu, restitution=1.0,
                              rollingFriction=0.0, spinningFriction=0.0,
                              contactProcessingThreshold=0.0, physicsClientId=c)
            pb.setCollisionFilterGroupMask(self.wall, -1, 1, 2, physicsClientId=c)
        self.container = [] if wall_y_m is not None or container_radius_m is None else \
            self._container(container_radius_m)

        flips = [False] * len(poses) if flips is None else list(flips)
        if len(flips) != len(poses):
            raise ValueError(f"flips must have one entry per rod ({len(poses)}), got {len(flips)}")
        shapes = {f: self._rod_shape(rod, settings, f) for f in set(flips)}
        com = rod.com_body_m() * s
        self.rods = []
        for (pos_m, quat), f in zip(poses, flips):
            shape = shapes[f]
            b = pb.createMultiBody(baseMass=rod.mass_kg, baseCollisionShapeIndex=shape,
                                   basePosition=list(np.asarray(pos_m, float) * s),
                                   baseOrientation=list(quat),
                                   baseInertialFramePosition=list(com),
                                   baseInertialFrameOrientation=[0, 0, 0, 1],
                                   useMaximalCoordinates=bool(settings.maximal_coordinates),
                                   physicsClientId=c)
            self._setup_rod(b)
        pb.setCollisionFilterGroupMask(self.plate, -1, 1, 2, physicsClientId=c)
        self._index = {b: i for i, b in enumerate(self.rods)}

    def _container(self, radius_m: float) -> list:
        """The circular wall (see the class docstring): static bodies of up to
        COMPOUND_LIMIT boxes each (pybullet's most per compound shape)."""
        c, s, n = self.cid, self.s, CONTAINER_SEGMENTS
        half = [(radius_m + WALL_THICKNESS_M) * math.tan(math.pi / n) * s, WALL_THICKNESS_M * s / 2,
                WALL_HEIGHT_M * s / 2]
        centre = (radius_m + WALL_THICKNESS_M / 2) * s
        angles = [2 * math.pi * k / n for k in range(n)]
        bodies = []
        for first in range(0, n, COMPOUND_LIMIT):
            part = angles[first:first + COMPOUND_LIMIT]
            shape = pb.createCollisionShapeArray(
                [pb.GEOM_BOX] * len(part), halfExtents=[half] * len(part),
                collisionFramePositions=[[centre * math.cos(a), centre * math.sin(a), WALL_HEIGHT_M * s / 2]
                                         for a in part],
                collisionFrameOrientations=[[0.0, 0.0, math.sin(0.5 * a + math.pi / 4), math.cos(0.5 * a + math.pi / 4)]
                                            for a in part], physicsClientId=c)
            body = pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape, basePosition=[0, 0, 0],
                                      physicsClientId=c)
            pb.changeDynamics(body, -1, lateralFriction=self._surface_mu, restitution=1.0, rollingFriction=0.0,
                              spinningFriction=0.0, contactProcessingThreshold=0.0, physicsClientId=c)
            pb.setCollisionFilterGroupMask(body, -1, 1, 2, physicsClientId=c)
            bodies.append(body)
        return bodies

    def _rod_shape(self, rod, settings, flipped: bool) -> int:
        c, s = self.cid, self.s
        R, L = rod.radius_m * s, rod.length_m * s
        nseg = int(settings.rod_segments)
        flip = [1.0, 0.0, 0.0, 0.0] if flipped else [0.0, 0.0, 0.0, 1.0]
        if rod.shape == "cylinder" and nseg == 1:
            shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=R, height=L,
                                            collisionFrameOrientation=flip,
                                            physicsClientId=c)
        elif rod.shape == "cylinder":
            # the same cylinder as nseg coaxial slices: each slice makes its own
            # contact point, so a line contact is resolved in one step
            hseg = L / nseg
            zs = [(-L / 2 + (k + 0.5) * hseg) for k in range(nseg)]
            shape = pb.createCollisionShapeArray(
                [pb.GEOM_CYLINDER] * nseg, radii=[R] * nseg, lengths=[hseg] * nseg,
                collisionFramePositions=[[0, 0, z] for z in zs], physicsClientId=c)
        else:  # capsule of overall length l: straight part l - d
            shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=R, height=L - 2 * R,
                                            collisionFrameOrientation=flip,
                                            physicsClientId=c)
        return shape

    def _setup_rod(self, b: int) -> None:
        """Mass, inertia, materials and settings of one rod, all set explicitly."""
        c, s, rod, settings = self.cid, self.s, self.rod, self.settings
        inertia = rod.inertia_kg_m2() * s * s
        pb.changeDynamics(b, -1, mass=rod.mass_kg, localInertiaDiagonal=list(inertia),
                          lateralFriction=self._rod_mu,
                          restitution=rod.restitution,
                          rollingFriction=rod.rolling_friction_m * s / self._surface_mu,
                          spinningFriction=rod.spinning_friction_m * s / self._surface_mu,
                          linearDamping=0.0, angularDamping=0.0,
                          contactProcessingThreshold=0.0,
                          collisionMargin=settings.collision_margin_m * s,
                          ccdSweptSphereRadius=0.0,
                          activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
                          # btMultiBody clamps every coordinate velocity (the
                          # base's linear velocity in internal units and its
                          # angular velocity) to 100 by default
                          maxJointVelocity=1e9,
                          physicsClientId=c)
        # Rods collide with the plate (group 1) only, or also with each other (group 2).
        pb.setCollisionFilterGroupMask(b, -1, 2, 3 if self.collide else 1, physicsClientId=c)
        self.rods.append(b)

    # ------------------------------------------------------------------ drive
    def _set_gravity(self, t_s: float) -> None:
        # same as plate_gravity_m_s2, with math.sin: this runs every step
        gz = self._g_scaled * (1.0 - self.gamma * math.sin(self._w * t_s))
        pb.setGravity(0.0, 0.0, gz, physicsClientId=self.cid)

    def step(self) -> None:
        """Advance one time step; gravity is evaluated at the middle of the step."""
        self._set_gravity(self.t_s + self._half_dt)
        pb.stepSimulation(physicsClientId=self.cid)
        self.n_steps += 1
        self.t_s = self.n_steps * self._dt

    # ------------------------------------------------------------------ state
    def com_pose(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(centre of mass [m] shape (3,), quaternion (x,y,z,w)) of rod i, plate frame."""
        p, q = pb.getBasePositionAndOrientation(self.rods[i], physicsClientId=self.cid)
        return np.asarray(p) / self.s, np.asarray(q)

    def com_pose_tuple(self, i: int):
        """As :meth:`com_pose`, as plain tuples (cheaper in per-step code)."""
        p, q = pb.getBasePositionAndOrientation(self.rods[i], physicsClientId=self.cid)
        s = self.s
        return (p[0] / s, p[1] / s, p[2] / s), q

    def velocity(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(com velocity [m/s], angular velocity [rad/s]) of rod i."""
        v, w = pb.getBaseVelocity(self.rods[i], physicsClientId=self.cid)
        return np.asarray(v) / self.s, np.asarray(w)

    def velocity_tuple(self, i: int):
        """As :meth:`velocity`, as plain tuples (cheaper in per-step code)."""
        v, w = pb.getBaseVelocity(self.rods[i], physicsClientId=self.cid)
        s = self.s
        return (v[0] / s, v[1] / s, v[2] / s), w

    def state_tuple(self, i: int):
        """(centre of mass [m], quaternion (x, y, z, w), com velocity [m/s], angular velocity
        [rad/s]) of rod i, each a plain tuple (one call for per-step code)."""
        b, c, s = self.rods[i], self.cid, self.s
        p, q = pb.getBasePositionAndOrientation(b, physicsClientId=c)
        v, w = pb.getBaseVelocity(b, physicsClientId=c)
        return (p[0] / s, p[1] / s, p[2] / s), q, (v[0] / s, v[1] / s, v[2] / s), w

    def set_restitution(self, i: int, restitution: float) -> None:
        """Set rod i's restitution (the pair value: the plate's is 1).  Bullet reads
        it into every contact point it updates in the next step."""
        pb.changeDynamics(self.rods[i], -1, restitution=float(restitution),
                          physicsClientId=self.cid)

    def turn_about_vertical(self, i: int, angle_rad: float) -> None:
        """Turn rod i, its velocities and the wall (if any) by ``angle_rad`` about the
        vertical through the rod's centre of mass.  The plate is flat and infinite and
        gravity vertical, so a free rod's motion is the same up to this rotation; only
        the engine's own lab-fixed directions (its friction basis) are turned with it.
        The wall turns rigidly with the rod, so a contact with it is kept as it is."""
        self.turn_rods_about_vertical([i], angle_rad)

    def turn_rods_about_vertical(self, indices, angle_rad: float) -> None:
        """Turn the rods ``indices``, their velocities and the wall (if any) rigidly by
        ``angle_rad`` about the vertical through the rods' mean centre of mass: their
        relative poses, and so their contacts with each other and with the wall, are kept."""
        c = self.cid
        ca, sa = math.cos(angle_rad), math.sin(angle_rad)
        qz = (0.0, 0.0, math.sin(0.5 * angle_rad), math.cos(0.5 * angle_rad))
        centres = [pb.getBasePositionAndOrientation(self.rods[i], physicsClientId=c)[0] for i in indices]
        px = sum(p[0] for p in centres) / len(centres)
        py = sum(p[1] for p in centres) / len(centres)

        def turn(body):
            p, q = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            dx, dy = p[0] - px, p[1] - py
            pb.resetBasePositionAndOrientation(
                body, [px + ca * dx - sa * dy, py + sa * dx + ca * dy, p[2]],
                pb.multiplyTransforms((0, 0, 0), qz, (0, 0, 0), q)[1], physicsClientId=c)

        for i in indices:
            b = self.rods[i]
            v, w = pb.getBaseVelocity(b, physicsClientId=c)
            turn(b)
            pb.resetBaseVelocity(b, [ca * v[0] - sa * v[1], sa * v[0] + ca * v[1], v[2]],
                                 [ca * w[0] - sa * w[1], sa * w[0] + ca * w[1], w[2]], physicsClientId=c)
        if self.wall is not None:
            turn(self.wall)

    def turn_world(self, angle_rad: float) -> None:
        """Turn every body (each rod with its velocities, the plate and the wall) rigidly by
        ``angle_rad`` about the vertical through the origin.  With a flat plate, a circular
        wall about the origin and vertical gravity this is a symmetry of the whole world:
        every relative pose, and so every contact, is kept; only the engine's own
        lab-fixed directions (its friction basis) turn with respect to the bodies."""
        c = self.cid
        ca, sa = math.cos(angle_rad), math.sin(angle_rad)
        hz, hw = math.sin(0.5 * angle_rad), math.cos(0.5 * angle_rad)
        for body in [*self.rods, self.plate, *self.container] + ([self.wall] if self.wall is not None else []):
            p, (x, y, z, w4) = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            v, w = pb.getBaseVelocity(body, physicsClientId=c)
            # q_z(angle) q in double precision
            q = [hw * x - hz * y, hw * y + hz * x, hw * z + hz * w4, hw * w4 - hz * z]
            pb.resetBasePositionAndOrientation(body, [ca * p[0] - sa * p[1], sa * p[0] + ca * p[1], p[2]], q,
                                               physicsClientId=c)
            if body in self._index:
                pb.resetBaseVelocity(body, [ca * v[0] - sa * v[1], sa * v[0] + ca * v[1], v[2]],
                                     [ca * w[0] - sa * w[1], sa * w[0] + ca * w[1], w[2]], physicsClientId=c)

    def set_velocity(self, i: int, v_m_s, w_rad_s) -> None:
        pb.resetBaseVelocity(self.rods[i], list(np.asarray(v_m_s, float) * self.s),
                             list(w_rad_s), physicsClientId=self.cid)

    def apply_force(self, i: int, point_m, force_n) -> None:
        """Apply a force [N] (3,) at ``point_m`` [m] (3,, plate frame) to rod i
        during the next step only (Bullet clears external forces after a step);
        the constraint solver, friction included, sees it in that step."""
        s = self.s
        pb.applyExternalForce(self.rods[i], -1, [float(f) * s for f in force_n],
                              [float(p) * s for p in point_m], pb.WORLD_FRAME,
                              physicsClientId=self.cid)

    def apply_impulse(self, i: int, point_m, impulse_n_s) -> None:
        """Add an impulse [N s] (3,) acting at ``point_m`` [m] (3,, plate frame)
        to rod i at once: the centre-of-mass velocity changes by impulse / m and
        the angular velocity by I_world^-1 ((point - com) x impulse), I_world the
        inertia tensor turned to the world frame."""
        c, s = self.cid, self.s
        p, q = pb.getBasePositionAndOrientation(self.rods[i], physicsClientId=c)
        v, w = pb.getBaseVelocity(self.rods[i], physicsClientId=c)
        J = np.asarray(impulse_n_s, float)
        r = np.asarray(point_m, float) - np.asarray(p) / s
        R = np.asarray(pb.getMatrixFromQuaternion(q)).reshape(3, 3)
        torque = np.array([r[1] * J[2] - r[2] * J[1], r[2] * J[0] - r[0] * J[2], r[0] * J[1] - r[1] * J[0]])
        dw = R @ ((R.T @ torque) / self._inertia)
        dv = J / self.rod.mass_kg * s
        pb.resetBaseVelocity(self.rods[i], list(np.asarray(v) + dv), list(np.asarray(w) + dw),
                             physicsClientId=c)

    def contacts(self):
        """Touching rod-plate contacts after the last step.

        Returns a list of (rod index, point on rod [m] (3-tuple), signed distance
        [m], normal force [N]) for the points that carried a normal force in the
        last step.  (A point's distance is no test of touching: without
        position correction a resting rod keeps the few-micrometre overlap of
        its landing until it lifts off.)
        """
        return self._contacts_with(self.plate)

    def plate_manifold(self):
        """Every point of the rods' contact manifolds with the plate after the last step
        (touching or within the contact breaking threshold), as :meth:`contacts` gives the
        touching ones: (rod index, point [m], signed distance [m], normal force [N] >= 0)."""
        return self._contacts_with(self.plate, touching=False)

    def wall_contacts(self):
        """As :meth:`contacts`, for the rods' contacts with the wall (none without one)."""
        return [] if self.wall is None else self._contacts_with(self.wall, only=True)

    def rod_gap_m(self, i: int, j: int, up_to_m: float) -> float:
        """Distance [m] between the shapes of rods i and j (negative: overlap), or ``up_to_m``
        if they are farther apart than that."""
        points = pb.getClosestPoints(self.rods[i], self.rods[j], up_to_m * self.s,
                                     physicsClientId=self.cid)
        return min([cp[8] / self.s for cp in points], default=up_to_m)

    def _contacts_with(self, body: int, only: bool = False, touching: bool = True):
        """Touching contacts (``touching``; else every manifold point) between ``body`` and the
        rods; ``only``: ask Bullet for that body's points alone (the plate's are nearly all of
        them, so it takes the list)."""
        out = []
        s, index = self.s, self._index
        points = pb.getContactPoints(bodyA=body, physicsClientId=self.cid) if only \
            else pb.getContactPoints(physicsClientId=self.cid)
        for cp in points:
            force = cp[9]
            if touching and force <= 0.0:
                continue
            if cp[1] == body:
                i, p = index.get(cp[2]), cp[6]
            elif cp[2] == body:
                i, p = index.get(cp[1]), cp[5]
            else:
                continue
            if i is not None:
                out.append((i, (p[0] / s, p[1] / s, p[2] / s), cp[8] / s, force / s))
        return out

    def dynamics_info(self, i: int) -> dict:
        """Mass [kg], inertia diagonal [kg m^2], inertial frame position [m], friction,
        restitution of rod i as pybullet holds them (combined with the plate's 1)."""
        d = pb.getDynamicsInfo(self.rods[i], -1, physicsClientId=self.cid)
        return {"mass_kg": d[0], "lateral_friction": d[1],
                "inertia_kg_m2": np.asarray(d[2]) / self.s**2,
                "inertial_position_m": np.asarray(d[3]) / self.s,
                "inertial_orientation": np.asarray(d[4]), "restitution": d[5],
                "rolling_friction_m": d[6] / self.s, "spinning_friction_m": d[7] / self.s}

    def close(self) -> None:
        if self.cid is not None and pb.isConnected(self.cid):
            pb.disconnect(self.cid)
        self.cid = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def pybullet_version() -> str:
    try:
        from importlib.metadata import version
        return version("pybullet")
    except Exception:  # pragma: no cover
        return "unknown"

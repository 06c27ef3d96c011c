"""What happens to the rods of a plate world in each step, recorded by the stepping loop of
:func:`bouncing3d.run.simulate`.

After every step the loop takes the step's plate contacts (:class:`PlateContacts`) and hands
them to the records of the step (:class:`Penetration`, :class:`Impacts` (impacts and
lift-offs), :class:`WallContacts`), then to the actuators of :mod:`bouncing3d.actuators`,
which change the world (the plate's roughness, the frame turns; the restitution acts before
each step), then to the records of the state they leave (:class:`RodPairGap` and
:class:`TrackRecorder`, the recorded poses).  Records only read the world, so a run is the
same whatever records it.
"""
from __future__ import annotations

import numpy as np

from .bullet import PlateWorld
from .rod import Rod

END_LIGHT, END_HEAVY, END_BOTH = 1, -1, 0


def axis_and_centre(world: PlateWorld, i: int, zc: float):
    """(body z axis (toward the light end), geometric centre [m]) of rod i, each a 3-tuple;
    ``zc`` the axial coordinate of the centre of mass from the centre [m]."""
    (cx, cy, cz), (x, y, z, w) = world.com_pose_tuple(i)
    ux, uy, uz = 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)
    return (ux, uy, uz), (cx - ux * zc, cy - uy * zc, cz - uz * zc)


class PlateContacts:
    """The plate contacts of one step: ``points[i]`` and ``forces[i]``, the touching contact
    points [m] and normal forces [N] of rod i (only rods that touch are keys),
    ``penetration[i]``, its deepest penetration [m] in the step (a key if it has contacts and
    overlaps), and ``near``, the rods with any manifold point on the plate (touching or within
    the contact breaking threshold)."""

    def __init__(self, world: PlateWorld):
        points, forces, penetration, near = {}, {}, {}, set()
        for i, point, dist, force in world.plate_manifold():
            near.add(i)
            if force <= 0.0:
                continue
            touching = points.get(i)
            if touching is None:
                points[i], forces[i] = [point], [force]
            else:
                touching.append(point)
                forces[i].append(force)
            if -dist > penetration.get(i, 0.0):
                penetration[i] = -dist
        self.points, self.forces, self.penetration, self.near = points, forces, penetration, near


class Penetration:
    """The deepest penetration of each rod into the plate over the run [m]."""

    def __init__(self, n: int):
        self.deepest = [0.0] * n

    def after_step(self, step, t, contacts: PlateContacts):
        for i, depth in contacts.penetration.items():
            if depth > self.deepest[i]:
                self.deepest[i] = depth


class Impacts:
    """Impacts (onsets of touching after at least one step without, timed at the end of the
    step, with the free flight before them and which end touched) and lift-offs of each rod.
    The first contact of a rod released touching is its release, not an impact. Which end:
    the contact points' axial coordinates from the geometric centre are all > 0 (light), all
    < 0 (heavy) or mixed (both)."""

    def __init__(self, world: PlateWorld, rod: Rod, frequency_hz: float):
        n = len(world.rods)
        self.world, self.zc, self.omega = world, rod.com_body_m()[2], 2 * np.pi * frequency_hz
        self.impacts = [[] for _ in range(n)]       # (t, phase, end, flight) per impact
        self.liftoffs = [[] for _ in range(n)]
        self.touching, self.settled = set(), set()
        self.last_contact_t = [0.0] * n
        self.dt = world.settings.time_step_s

    def after_step(self, step, t, contacts: PlateContacts):
        points = contacts.points
        if points.keys() == self.touching:
            return
        now = set(points)
        for i in now - self.touching:
            if i not in self.settled:
                self.settled.add(i)
                continue
            self.impacts[i].append((t, (self.omega * t) % (2 * np.pi), self._end(i, points[i]),
                                    t - self.last_contact_t[i]))
        for i in self.touching - now:
            self.liftoffs[i].append(t)
            self.last_contact_t[i] = t - self.dt
        self.touching = now

    def _end(self, i, points):
        """Which end of rod i the contact ``points`` [m] are on: the signs of their axial
        coordinates from the geometric centre."""
        (ux, uy, uz), (gx, gy, gz) = axis_and_centre(self.world, i, self.zc)
        s = [(px - gx) * ux + (py - gy) * uy + (pz - gz) * uz for px, py, pz in points]
        return END_LIGHT if min(s) > 0 else END_HEAVY if max(s) < 0 else END_BOTH


class WallContacts:
    """Times at which each rod starts and stops touching the wall [s]."""

    def __init__(self, world: PlateWorld):
        n = len(world.rods)
        self.world, self.at_wall = world, set()
        self.onsets, self.releases = [[] for _ in range(n)], [[] for _ in range(n)]

    def after_step(self, step, t, contacts):
        now = {c[0] for c in self.world.wall_contacts()}
        for i in now - self.at_wall:
            self.onsets[i].append(t)
        for i in self.at_wall - now:
            self.releases[i].append(t)
        self.at_wall = now


class RodPairGap:
    """The gap between the shapes of rods 0 and 1 [m] (capped at ``cap_m``) at the release and
    every ``every`` steps (the track's frames)."""

    def __init__(self, world: PlateWorld, every: int, n_frames: int, cap_m: float):
        self.world, self.every, self.cap = world, every, cap_m
        self.gap_m = np.empty(n_frames)
        self.gap_m[0] = world.rod_gap_m(0, 1, cap_m)
        self.frame = 1

    def after_step(self, step, t, contacts):
        if step % self.every:
            return
        self.gap_m[self.frame] = self.world.rod_gap_m(0, 1, self.cap)
        self.frame += 1


class TrackRecorder:
    """The recorded pose (centre of mass [m], quaternion) of every rod, at the release and
    every ``every`` steps: as the world has it, or turned back by ``turns``."""

    def __init__(self, world: PlateWorld, every: int, n_frames: int, turns=None):
        n = len(world.rods)
        self.world, self.every, self.turns = world, every, turns
        self.com, self.quat = np.empty((n, n_frames, 3)), np.empty((n, n_frames, 4))
        for i in range(n):
            self.com[i, 0], self.quat[i, 0] = world.com_pose(i)
        self.frame = 1

    def after_step(self, step, t, contacts):
        if step % self.every:
            return
        for i in range(self.com.shape[0]):
            self.com[i, self.frame], self.quat[i, self.frame] = (
                self.world.com_pose(i) if self.turns is None else self.turns.pose(i))
        self.frame += 1

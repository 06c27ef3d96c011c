"""The records of a plate world's steps (bouncing3d.observers) on a scripted world whose
contacts, poses and gaps are set by hand, step by step: each record against the events it
was given."""
from types import SimpleNamespace

import numpy as np
import pytest

from bouncing3d import observers as obs

DT = 1e-4
ZC = 0.002                      # centre of mass this far along +u from the geometric centre [m]
UP = np.array([0.0, 0.0, 0.0, 1.0])                                      # body z = world z
FLAT = np.array([0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)])        # body z = world x


class ScriptedWorld:
    """A world of ``n`` rods whose manifold, wall contacts, poses and gaps are set per step."""

    def __init__(self, n):
        self.rods = list(range(n))
        self.settings = SimpleNamespace(time_step_s=DT)
        self.manifold, self.walls, self.gap = [], [], 1.0
        self.poses = {i: (np.array([0.01 * i, 0.0, 0.001]), FLAT) for i in range(n)}

    def plate_manifold(self):
        return list(self.manifold)

    def wall_contacts(self):
        return list(self.walls)

    def com_pose(self, i):
        return self.poses[i]

    def com_pose_tuple(self, i):
        c, q = self.poses[i]
        return tuple(c), tuple(q)

    def rod_gap_m(self, i, j, cap):
        assert (i, j) == (0, 1), "the pair gap is that of rods 0 and 1"
        return min(self.gap, cap)


ROD = SimpleNamespace(com_body_m=lambda: np.array([0.0, 0.0, ZC]))


def touching(i, *axial_m, force=1.0, dist=-1e-6, world=None):
    """Manifold entries of rod i touching at these axial coordinates from its geometric centre."""
    c, _ = world.poses[i]
    centre = c - np.array([ZC, 0.0, 0.0])
    return [(i, centre + [s, 0.0, 0.0], dist, force) for s in axial_m]


def test_plate_contacts_keep_the_touching_points_their_forces_and_the_deepest_overlap():
    world = ScriptedWorld(3)
    world.manifold = [(0, np.zeros(3), -2e-6, 0.5), (0, np.ones(3), -5e-6, 0.25),
                      (1, np.zeros(3), 3e-6, 0.0),          # near, not touching
                      (2, np.zeros(3), 1e-7, 0.1)]          # touching without overlap
    c = obs.PlateContacts(world)
    assert c.near == {0, 1, 2}
    assert sorted(c.points) == [0, 2] and c.forces[0] == [0.5, 0.25] and c.forces[2] == [0.1]
    np.testing.assert_array_equal(c.points[0][1], np.ones(3))
    assert c.penetration == {0: 5e-6}
    depth = obs.Penetration(3)
    depth.after_step(1, DT, c)
    world.manifold = [(0, np.zeros(3), -1e-6, 0.5), (2, np.zeros(3), -4e-6, 0.5)]
    depth.after_step(2, 2 * DT, obs.PlateContacts(world))
    assert depth.deepest == [5e-6, 0.0, 4e-6]


def test_impacts_skip_the_release_time_the_flight_and_name_the_end_that_lands():
    world = ScriptedWorld(1)
    impacts = obs.Impacts(world, ROD, 75.0)
    script = [("light",), (), (), ("light",), ("light",), (), ("heavy",), (), ("both",)]
    ends = {"light": (0.003, 0.004), "heavy": (-0.004,), "both": (-0.004, 0.004)}
    for step, what in enumerate(script, start=1):
        world.manifold = touching(0, *ends[what[0]], world=world) if what else []
        impacts.after_step(step, step * DT, obs.PlateContacts(world))
    t = DT * np.array([4, 7, 9])
    got = np.array(impacts.impacts[0])
    np.testing.assert_allclose(got[:, 0], t)                            # step 1 is the release
    np.testing.assert_allclose(got[:, 1], (2 * np.pi * 75.0 * t) % (2 * np.pi))
    assert got[:, 2].tolist() == [obs.END_LIGHT, obs.END_HEAVY, obs.END_BOTH]
    # flights from the last touching step: steps 1, 5 and 7 touched last
    np.testing.assert_allclose(got[:, 3], DT * np.array([3, 2, 2]))
    np.testing.assert_allclose(impacts.liftoffs[0], DT * np.array([2, 6, 8]))


def test_the_end_is_read_along_the_rod_from_its_geometric_centre():
    world = ScriptedWorld(1)
    world.poses[0] = (np.array([0.0, 0.0, 0.003]), UP)          # standing: axis along z
    impacts = obs.Impacts(world, ROD, 75.0)
    centre = np.array([0.0, 0.0, 0.003 - ZC])
    for step, z in enumerate([0.0, None, -0.001, None, 0.001], start=1):  # release, below, above
        world.manifold = [] if z is None else [(0, centre + [0.0, 0.0, z], -1e-6, 1.0)]
        impacts.after_step(step, step * DT, obs.PlateContacts(world))
    assert [e for _, _, e, _ in impacts.impacts[0]] == [obs.END_HEAVY, obs.END_LIGHT]
    # a point 1 mm to the side, level with the centre of mass, is on the light side of the centre
    world2 = ScriptedWorld(1)
    world2.poses[0] = (np.array([0.0, 0.0, 0.003]), UP)
    side = obs.Impacts(world2, ROD, 75.0)
    for step, point in enumerate([centre, None, np.array([0.001, 0.0, 0.003])], start=1):
        world2.manifold = [] if point is None else [(0, point, -1e-6, 1.0)]
        side.after_step(step, step * DT, obs.PlateContacts(world2))
    assert side.impacts[0][0][2] == obs.END_LIGHT
    # a point exactly at the geometric centre is on neither side: with a light one it is both
    world3 = ScriptedWorld(1)
    world3.poses[0] = (np.array([0.0, 0.0, 0.003]), UP)
    both = obs.Impacts(world3, ROD, 75.0)
    for step, points in enumerate([[centre], [], [centre, centre + [0, 0, 1e-3]], [],
                                   [centre, centre - [0, 0, 1e-3]]], start=1):
        world3.manifold = [(0, q, -1e-6, 1.0) for q in points]
        both.after_step(step, step * DT, obs.PlateContacts(world3))
    assert [e for _, _, e, _ in both.impacts[0]] == [obs.END_BOTH, obs.END_BOTH]


def test_the_impact_phase_is_the_plate_s_phase_modulo_one_period():
    world = ScriptedWorld(1)
    impacts = obs.Impacts(world, ROD, 75.0)
    times = [0.0, 0.001, 0.0371, 0.05, 0.0853]
    for step, t in enumerate(times):
        world.manifold = touching(0, 0.004, world=world) if step % 2 == 0 else []
        impacts.after_step(step + 1, t, obs.PlateContacts(world))
    phases = [ph for _, ph, _, _ in impacts.impacts[0]]
    np.testing.assert_allclose(phases, np.mod(2 * np.pi * 75.0 * np.array([0.0371, 0.0853]), 2 * np.pi))
    assert max(phases) > np.pi


def test_rods_are_followed_apart_and_a_rod_released_in_the_air_lands_without_an_impact():
    world = ScriptedWorld(2)
    impacts = obs.Impacts(world, ROD, 75.0)
    for step, who in enumerate([{0}, {0, 1}, {0}, set(), {0, 1}], start=1):
        world.manifold = [e for i in sorted(who) for e in touching(i, 0.004, world=world)]
        impacts.after_step(step, step * DT, obs.PlateContacts(world))
    assert [round(t / DT) for t, *_ in impacts.impacts[0]] == [5]
    assert [round(t / DT) for t, *_ in impacts.impacts[1]] == [5]    # its first landing settled it
    assert [round(t / DT) for t in impacts.liftoffs[0]] == [4]
    assert [round(t / DT) for t in impacts.liftoffs[1]] == [3]
    assert impacts.impacts[0][0][3] == pytest.approx(2 * DT)
    assert impacts.impacts[1][0][3] == pytest.approx(3 * DT)


def test_wall_contacts_record_each_onset_and_release():
    world = ScriptedWorld(2)
    walls = obs.WallContacts(world)
    for step, who in enumerate([set(), {1}, {0, 1}, {0}, set(), {1}], start=1):
        world.walls = [(i, np.zeros(3), -1e-7, 1.0) for i in sorted(who)]
        walls.after_step(step, step * DT, None)
    assert [round(t / DT) for t in walls.onsets[0]] == [3]
    assert [round(t / DT) for t in walls.releases[0]] == [5]
    assert [round(t / DT) for t in walls.onsets[1]] == [2, 6]
    assert [round(t / DT) for t in walls.releases[1]] == [4]


def test_the_pair_gap_and_the_track_are_taken_at_the_release_and_every_few_steps():
    world = ScriptedWorld(2)
    world.gap = 0.5
    gap = obs.RodPairGap(world, every=3, n_frames=4, cap_m=0.2)
    track = obs.TrackRecorder(world, every=3, n_frames=4)
    turned = SimpleNamespace(pose=lambda i: (np.full(3, -1.0 - i), UP))
    turned_track = obs.TrackRecorder(world, every=3, n_frames=4, turns=turned)
    for step in range(1, 10):
        world.gap = 0.01 * step
        world.poses[1] = (np.array([step, 0.0, 0.0]), FLAT)
        for o in (gap, track, turned_track):
            o.after_step(step, step * DT, None)
    np.testing.assert_allclose(gap.gap_m, [0.2, 0.03, 0.06, 0.09])     # capped at the release
    np.testing.assert_array_equal(track.com[1, :, 0], [0.01, 3, 6, 9])
    np.testing.assert_array_equal(track.quat[1], np.tile(FLAT, (4, 1)))
    np.testing.assert_array_equal(track.com[0, :, 0], 0.0)
    assert turned_track.com[1, 0, 0] == 0.01                            # the release as the world has it
    np.testing.assert_array_equal(turned_track.com[1, 1:], np.full((3, 3), -2.0))
    np.testing.assert_array_equal(turned_track.quat[0, 1:], np.tile(UP, (3, 1)))

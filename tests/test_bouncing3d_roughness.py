"""Surface roughness: each landing of a rod end sees a randomly tilted plate normal.

The ideal model (roughness_slope_rad = 0) has an invariant flat bounce that a
real rod does not; the tilted landings are what make it unstable.
"""
import numpy as np
import pytest

from bouncing3d import actuators, run
from bouncing3d.bullet import EngineSettings, PlateWorld, G_M_S2
from bouncing3d.geometry import rod_axis
from bouncing3d.rod import Rod
from bouncing3d.run import RunConfig, simulate, heading_quaternion
from bouncing3d.stats import drift_velocity


def test_a_force_at_a_point_changes_velocity_and_spin_as_rigid_body_mechanics_says():
    rod, st = Rod(), EngineSettings()
    dt = st.time_step_s
    with PlateWorld(rod, [([0.0, 0.0, 1.0], heading_quaternion(0.7))], 0.0, 75.0, st) as w:
        c, q = w.com_pose(0)
        point, F = c + np.array([3e-3, 1e-3, -2e-3]), np.array([0.02, -0.04, 0.01])
        w.apply_force(0, point, F)
        w.step()
        v, om = w.velocity(0)
        w.step()                       # the force acts in one step only
        v2 = w.velocity(0)[0]
        u = rod_axis(q)
        # angular momentum about the com: I_perp w + (I_axis - I_perp)(w.u) u
        ixx, _, izz = rod.inertia_kg_m2()
        L = ixx * om + (izz - ixx) * (om @ u) * u
    g = np.array([0.0, 0.0, -G_M_S2])
    np.testing.assert_allclose(rod.mass_kg * (v - g * dt), F * dt, rtol=1e-6)
    np.testing.assert_allclose(L, np.cross(point - c, F) * dt, rtol=1e-3)
    np.testing.assert_allclose(v2 - v, g * dt, atol=1e-12)


class FixedSlope:
    """Stands in for the random stream: every landing sees the same slopes."""

    def __init__(self, a):
        self.a = np.asarray(a, float)

    def normal(self, loc, scale, size):
        return self.a.copy()


@pytest.mark.parametrize("heading", [0.0, 1.1])
def test_without_friction_a_landing_pushes_along_the_tilted_normal(heading):
    """Frictionless flat drop on a patch of slopes a: the momentum the plate gives
    is parallel to (a_x, a_y, 1)."""
    a = (0.04, -0.025)
    rod, st = Rod(lateral_friction=0.0, roughness_slope_rad=0.05), EngineSettings()
    dt, zc = st.time_step_s, rod.com_body_m()[2]
    pose = ([0.0, 0.0, rod.radius_m + 2e-3], heading_quaternion(heading))
    with PlateWorld(rod, [pose], 0.0, 75.0, st) as w:
        slopes, n_steps, v0 = {}, 0, None
        for _ in range(4000):
            v_prev = w.velocity(0)[0]
            w.step()
            pts = w.contacts()
            if v0 is None and pts:
                v0 = v_prev
            n_steps += v0 is not None
            if pts:
                actuators.rough_contact(w, 0, [p for _, p, _, _ in pts], [f for _, _, _, f in pts],
                                   zc, dt, slopes, FixedSlope(a), rod.roughness_slope_rad)
            elif v0 is not None:
                break
        w.step()                                        # the last contact step's push
        n_steps += 1
        v1 = w.velocity(0)[0]
    dp = rod.mass_kg * (v1 - v0)
    dp[2] += rod.mass_kg * G_M_S2 * n_steps * dt        # gravity over those steps
    assert dp[2] > 0
    np.testing.assert_allclose(dp[:2] / dp[2], a, rtol=0.01)


def test_zero_roughness_is_the_ideal_model():
    ideal = simulate(RunConfig(gamma=3.0, duration_s=1.0, seeds=(2,),
                               rod=Rod(roughness_slope_rad=0.0)))[0]
    rough = simulate(RunConfig(gamma=3.0, duration_s=1.0, seeds=(2,)))[0]
    # frictionless (no sliding nor rolling friction: Bullet's rolling-friction
    # constraint alone lets the rod creep by ~5 um/s) and ideal: no horizontal
    # force at all; rough: the tilted normals push
    free = simulate(RunConfig(gamma=3.0, duration_s=1.0, seeds=(2,),
                              rod=Rod(lateral_friction=0.0, rolling_friction_m=0.0,
                                      roughness_slope_rad=0.0)))[0]
    free_rough = simulate(RunConfig(gamma=3.0, duration_s=1.0, seeds=(2,),
                                    rod=Rod(lateral_friction=0.0, rolling_friction_m=0.0)))[0]
    assert np.abs(free.com_m[:, :2] - free.com_m[0, :2]).max() < 1e-9
    assert np.abs(free_rough.com_m[:, :2] - free_rough.com_m[0, :2]).max() > 1e-6
    assert not np.array_equal(ideal.com_m, rough.com_m)


def test_roughness_unlocks_the_flat_bounce_of_an_exact_line_contact():
    """With the line contact resolved exactly (4 slices) the ideal rod released
    flat never leaves the flat, non-drifting bounce; with the default roughness
    every rod does."""
    st = EngineSettings(rod_segments=4)
    seeds = tuple(range(8))
    def par(rod):
        return np.array([drift_velocity(r.t_s, r.com_m, r.quat)[0]
                         for r in simulate(RunConfig(gamma=3.0, duration_s=3.0, seeds=seeds,
                                                     rod=rod, settings=st))]) * 1e3
    ideal, rough = par(Rod(roughness_slope_rad=0.0)), par(Rod())
    assert np.all(np.abs(ideal) < 1.0), ideal
    assert np.all(rough > 10.0), rough


def test_bad_roughness_is_refused_by_name():
    with pytest.raises(ValueError, match="roughness_slope_rad"):
        Rod(roughness_slope_rad=-0.01)
    with pytest.raises(ValueError, match="roughness_slope_rad"):
        Rod(roughness_slope_rad=0.5)


def test_a_rod_resting_on_a_tilted_patch_does_not_creep():
    """Friction holds a rod on a patch of slope 0.05 (below the friction
    coefficient): the sustained tilted force is balanced in the same solve."""
    rod, st = Rod(roughness_slope_rad=0.05), EngineSettings()
    dt, zc = st.time_step_s, rod.com_body_m()[2]
    pose = run.initial_pose(rod, 0.4, 0.0)
    with PlateWorld(rod, [pose], 0.0, 75.0, st) as w:
        c0 = w.com_pose(0)[0]
        slopes, n_touch = {}, 0                  # treated as landed: the patches are tilted
        for _ in range(10000):                   # 0.5 s
            w.step()
            pts = w.contacts()
            n_touch += bool(pts)
            actuators.rough_contact(w, 0, [p for _, p, _, _ in pts], [f for _, _, _, f in pts],
                               zc, dt, slopes, FixedSlope((0.05, -0.03)), rod.roughness_slope_rad)
        c1 = w.com_pose(0)[0]
    assert n_touch == 10000 and slopes
    assert np.abs(c1[:2] - c0[:2]).max() < 1e-7

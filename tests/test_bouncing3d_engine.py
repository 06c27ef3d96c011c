"""The pybullet engine: what is set is what pybullet holds, the plate drive,
contacts and restitution, and independence of the internal length scale."""
import numpy as np
import pytest

from bouncing3d.bullet import EngineSettings, PlateWorld, plate_gravity_m_s2, G_M_S2
from bouncing3d.rod import Rod
from bouncing3d.geometry import end_heights
from bouncing3d.run import RunConfig, simulate, drop_test, initial_pose


@pytest.mark.parametrize("scale", [1.0, 100.0])
@pytest.mark.parametrize("rod", [Rod(), Rod(com_offset_fraction=0.0), Rod(shape="capsule")])
def test_mass_inertia_and_materials_read_back(rod, scale):
    st = EngineSettings(length_scale=scale)
    with PlateWorld(rod, [initial_pose(rod, 0.4, 0.0)], 1.0, 75.0, st) as w:
        info = w.dynamics_info(0)
        assert info["mass_kg"] == pytest.approx(rod.mass_kg, rel=1e-12)
        np.testing.assert_allclose(info["inertia_kg_m2"], rod.inertia_kg_m2(), rtol=1e-9)
        np.testing.assert_allclose(info["inertial_position_m"], rod.com_body_m(), atol=1e-12)
        np.testing.assert_allclose(info["inertial_orientation"], [0, 0, 0, 1], atol=1e-12)
        assert info["lateral_friction"] == pytest.approx(rod.lateral_friction)
        assert info["restitution"] == pytest.approx(rod.restitution)
        assert info["rolling_friction_m"] == pytest.approx(rod.rolling_friction_m)
        # the pose pybullet reports is the centre of mass
        c, q = w.com_pose(0)
        centre, _ = initial_pose(rod, 0.4, 0.0)
        u = np.array([np.cos(0.4), np.sin(0.4), 0.0])
        np.testing.assert_allclose(c, centre - rod.com_offset_m * u, atol=1e-12)


def test_plate_frame_gravity_is_minus_g_minus_plate_acceleration():
    gamma, f = 2.7, 75.0
    w = 2 * np.pi * f
    A = gamma * G_M_S2 / w**2
    t = np.linspace(0, 0.05, 501)
    h = 1e-6
    zp = lambda x: A * np.sin(w * x)
    acc = (zp(t + h) - 2 * zp(t) + zp(t - h)) / h**2        # finite difference
    np.testing.assert_allclose(plate_gravity_m_s2(t, gamma, f), -G_M_S2 - acc, atol=1e-3)


def test_flat_drop_restitution_of_a_line_contact():
    """A flat rod whose contact is taken along its whole line at once keeps the
    pair restitution 0.5 (without position correction adding velocity)."""
    st = EngineSettings(rod_segments=4)
    for e in (0.5, 0.8):
        out = drop_test(Rod(restitution=e, restitution_law="constant"), st, height_m=2e-3)
        # gravity acts during the ~3 contact steps: allow g*4*dt on 0.2 m/s
        tol = 4 * G_M_S2 * st.time_step_s / abs(out["v_before_m_s"])
        assert out["e_eff"] == pytest.approx(e, abs=tol)


@pytest.mark.parametrize("height_m", [2e-4, 2e-3, 2e-2])
def test_flat_drop_rebounds_with_the_restitution_of_the_contact_law_at_its_speed(height_m):
    """Viscoelastic law e(v) = 1 - (1 - e_ref)(v/v_ref)^(1/5): a rod dropped flat on
    its line contact (no friction, no rolling resistance, ideal surfaces) leaves
    with the centre-of-mass restitution e(v_impact) - 0.818, 0.776, 0.717 at
    0.063, 0.20, 0.63 m/s for e_ref = 0.8 at 0.1 m/s - not the reference value."""
    rod = Rod(restitution=0.8, restitution_ref_speed_m_s=0.1, lateral_friction=0.0,
              rolling_friction_m=0.0, roughness_slope_rad=0.0)
    st = EngineSettings(rod_segments=4)
    out = drop_test(rod, st, height_m=height_m, duration_s=0.1)
    v = abs(out["v_before_m_s"])
    expected = rod.restitution_at(v)
    tol = 2 * G_M_S2 * st.time_step_s / v          # gravity over the contact step and the next
    assert out["e_eff"] == pytest.approx(expected, abs=tol)
    assert abs(expected - 0.8) > tol                 # so the law is seen, not e_ref


def test_drop_test_does_not_depend_on_the_internal_length_scale():
    """Deterministic and well conditioned (line contact): equal to 1e-6.  (A flat
    landing of the one-shape cylinder is ill conditioned: which end Bullet
    touches first depends on rounding; its scale test is statistical, in
    test_bouncing3d_physics.py.)"""
    ref = drop_test(Rod(), EngineSettings(length_scale=100.0, rod_segments=4), height_m=2e-2,
                    duration_s=0.1)
    assert ref["v_before_m_s"] < -0.6          # fast enough to have hit the old velocity clamp
    for scale in (30.0, 300.0, 1000.0):
        out = drop_test(Rod(), EngineSettings(length_scale=scale, rod_segments=4), height_m=2e-2,
                        duration_s=0.1)
        assert out["e_eff"] == pytest.approx(ref["e_eff"], rel=1e-6)
        assert out["max_penetration_m"] == pytest.approx(ref["max_penetration_m"], rel=1e-4)


def test_maximal_coordinates_give_the_same_drop():
    a = drop_test(Rod(), EngineSettings(rod_segments=4))
    b = drop_test(Rod(), EngineSettings(rod_segments=4, maximal_coordinates=True))
    assert np.isfinite(b["e_eff"])
    assert b["e_eff"] == pytest.approx(a["e_eff"], rel=1e-6)


def test_rods_in_one_world_do_not_affect_each_other():
    base = dict(gamma=3.0, duration_s=1.0, spacing_m=0.0)
    alone = simulate(RunConfig(seeds=(5,), **base))[0]
    together = simulate(RunConfig(seeds=(3, 5, 8), **base))[1]
    assert together.seed == 5
    assert len(alone.impact_t_s) > 20
    np.testing.assert_allclose(together.com_m, alone.com_m, atol=1e-12)
    np.testing.assert_array_equal(together.impact_t_s, alone.impact_t_s)


@pytest.mark.heavy
def test_penetration_stays_below_two_percent_of_the_diameter():
    rod = Rod()
    for gamma in (0.8, 5.0):
        for r in simulate(RunConfig(gamma=gamma, duration_s=2.0, seeds=(0, 1))):
            assert r.max_penetration_m < 0.02 * rod.diameter_m
            # the lowest point of the rod, from its track, never sinks that far into the plate
            lowest = np.minimum(*end_heights(rod, r.com_m, r.quat))
            assert lowest.min() > -0.02 * rod.diameter_m
            if gamma < 1:       # resting on the plate: the lowest point touches it
                assert np.abs(lowest[len(lowest) // 2:]).max() < 0.02 * rod.diameter_m


def test_bad_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="time_step_s"):
        EngineSettings(time_step_s=0.0)
    with pytest.raises(ValueError, match="plate_shape"):
        EngineSettings(plate_shape="sphere")
    with pytest.raises(ValueError, match="gamma"):
        RunConfig(gamma=-1.0, duration_s=1.0)
    with pytest.raises(ValueError, match="frame_rate_hz"):
        RunConfig(gamma=1.0, duration_s=1.0, frame_rate_hz=3000.0)


def test_a_rod_at_the_edge_of_the_plate_is_an_error():
    cfg = RunConfig(gamma=0.5, duration_s=0.01, seeds=(0, 1), spacing_m=1.0,
                    settings=EngineSettings(plate_half_width_m=0.5))
    with pytest.raises(RuntimeError, match="plate_half_width_m"):
        simulate(cfg)


def test_a_tilted_spinning_landing_takes_the_restitution_of_its_rim_speed():
    """The production rod (one convex cylinder) dropped tilted and spinning: at the step it
    first touches, the rod carries e(v) of the contact law at the approach speed of its lowest
    rim point in the step before (v_z + (omega x (p - com))_z), not that of its centre of mass."""
    from bouncing3d.bullet import EngineSettings, PlateWorld
    from bouncing3d.actuators import SpeedDependentRestitution
    from bouncing3d.rod import Rod
    from bouncing3d.run import initial_pose
    rod = Rod()
    centre, quat = initial_pose(rod, 0.3, 0.15, 0.0, 0.0)
    centre = centre + np.array([0.0, 0.0, 1.5e-3])
    with PlateWorld(rod, [(centre, quat)], 0.0, 75.0, EngineSettings()) as world:
        world.set_velocity(0, [0.0, 0.0, -0.05], [0.0, 40.0, 5.0])     # spinning about a horizontal axis
        law = SpeedDependentRestitution(world, rod)
        rim_speed = com_speed = None
        for _ in range(4000):
            (_, _, _), vz_rim, _ = law.lowest_point(0)
            com_vz = world.velocity(0)[0][2]
            law.before_step()
            world.step()
            if world.contacts():
                rim_speed, com_speed = -vz_rim, -com_vz
                break
        carried = world.dynamics_info(0)["restitution"]
    assert rim_speed is not None, "the rod never landed"
    assert abs(rim_speed - com_speed) > 0.02            # the spin makes the rim land faster or slower
    assert carried == pytest.approx(rod.restitution_at(rim_speed), abs=1e-3)
    assert abs(carried - rod.restitution_at(com_speed)) > 2e-3

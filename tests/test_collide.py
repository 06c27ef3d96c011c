"""The two-rod collision experiment: the collision measure on known tracks, the 2D pair geometry
and collisions, the 3D world of colliding rods (their materials, their contact, the joint frame
turns) and the three commands."""
import json
import math

import numpy as np
import pytest

from helpers import command
from rods_common import collision as meet
from reduced2d.experiments import collision as coll2d
from reduced2d.params import ModelParams


def test_wrap_deg():
    assert np.allclose(meet.wrap_deg([0.0, 190.0, -190.0, 180.0, -180.0, 540.0]),
                       [0.0, -170.0, 170.0, 180.0, 180.0, 180.0])


def test_encounter_of_known_tracks():
    """Head on (a heading 0, b 180: approach 0): the gap reaches TOUCH_GAP_D at 0.975 s, stays
    0 to 1.5 s, passes 0.05 d at 1.525 s and 1 d at 2 s; a turns by +30 deg, b by -40 deg
    across the +-180 cut."""
    t = np.arange(0.0, 4.0, 0.01)
    gap = np.where(t < 1.0, 2.0 - 2.0 * t, np.where(t < 1.5, 0.0, 2.0 * (t - 1.5)))
    ha = np.where(t < 1.2, 0.0, 30.0)
    hb = np.where(t < 1.2, -180.0, 140.0)
    e = meet.encounter(t, gap, ha, hb, tilt_a_rad=np.where(t < 1.25, 0.0, 0.3), tilt_b_rad=np.zeros_like(t))
    assert e["touched"] and e["separated"]
    assert e["first_contact_s"] == pytest.approx(0.98)
    assert e["encounter_time_s"] == pytest.approx(2.01 - 0.98)
    assert e["approach_angle_deg"] == pytest.approx(0.0)
    assert e["heading_changes_deg"] == pytest.approx([30.0, -40.0])
    assert e["contact_time_s"] == pytest.approx(0.55, abs=0.011)
    assert e["touching_fraction"] == pytest.approx(55 / 104, abs=0.011)
    assert e["tilt_fraction"] == pytest.approx(77 / 104, abs=0.011)


def test_approach_angle_of_crossing_and_parallel_rods():
    t = np.arange(0.0, 1.0, 0.1)
    zero = np.zeros_like(t)
    assert meet.encounter(t, zero, zero, zero + 270.0)["approach_angle_deg"] == pytest.approx(90.0)
    assert meet.encounter(t, zero, zero + 10.0, zero + 10.0)["approach_angle_deg"] == pytest.approx(180.0)
    assert meet.encounter(t, zero, zero + 350.0, zero + 200.0)["approach_angle_deg"] == pytest.approx(30.0)


def test_a_pair_that_stays_is_censored_and_one_that_never_meets_did_not_touch():
    t = np.arange(0.0, 2.0, 0.01)
    zero = np.zeros_like(t)
    e = meet.encounter(t, zero, zero, zero + 180.0)
    assert e["touched"] and not e["separated"] and e["encounter_time_s"] == pytest.approx(t[-1])
    assert e["heading_changes_deg"] is None
    assert meet.encounter(t, zero + 2.0, zero, zero) == {"touched": False}


def test_summary_and_bins():
    t = np.arange(0.0, 3.0, 0.01)
    gap = np.where((t > 1.0) & (t < 1.5), 0.0, 3.0)
    head_on = meet.encounter(t, gap, np.where(t < 1.2, 0.0, 20.0), np.full_like(t, 180.0))
    crossing = meet.encounter(t, gap, np.zeros_like(t), np.where(t < 1.2, 270.0, 330.0))
    s = meet.summary([head_on, crossing, {"touched": False}])
    assert s["n_pairs"] == 3 and s["n_touched"] == 2 and s["separated_fraction"] == 1.0
    # |changes| 20, 0, 0, 60
    assert s["heading_change_abs_deg"] == pytest.approx(20.0)
    assert s["heading_change_counts"][:4] == [2, 1, 0, 1]
    assert s["approach_angle_deg"] == pytest.approx(45.0)
    rows = meet.by_approach([head_on, crossing])
    assert [r["n_touched"] for r in rows] == [1, 0, 0, 1, 0, 0]
    assert rows[0]["heading_change_abs_deg"] == pytest.approx(10.0)
    assert rows[3]["heading_change_abs_deg"] == pytest.approx(30.0)


def test_pair_gap_against_sampled_spherocylinders():
    """The gap of two spherocylinders (A_r = 2.5) against the distance between points sampled
    densely on their axes, less one diameter."""
    rng = np.random.default_rng(3)
    pos_a, pos_b = rng.uniform(-2, 2, (50, 2)), rng.uniform(-2, 2, (50, 2))
    ta, tb = rng.uniform(0, 2 * np.pi, 50), rng.uniform(0, 2 * np.pi, 50)
    gap = coll2d.pair_gap(pos_a, ta, pos_b, tb, 2.5)
    s = np.linspace(-0.75, 0.75, 1501)
    for k in range(50):
        a = pos_a[k] + s[:, None] * [math.cos(ta[k]), math.sin(ta[k])]
        b = pos_b[k] + s[:, None] * [math.cos(tb[k]), math.sin(tb[k])]
        brute = np.min(np.linalg.norm(a[:, None] - b[None], axis=-1)) - 1.0
        assert gap[k] == pytest.approx(brute, abs=2e-3)


def test_start_state_aims_both_rods_at_their_meeting_point():
    s = coll2d.start_state(5, 2.0, 60.0, 2.0, seed=0)
    centres = coll2d.meeting_points(5)
    u = np.column_stack([np.cos(s.theta), np.sin(s.theta)])
    reach = 2.0 / math.cos(math.radians(30.0))          # S / (2 cos(a/2)), S = 2 l = 4 d
    assert np.allclose(s.pos + reach * u, np.repeat(centres, 2, axis=0))
    assert np.allclose(np.linalg.norm(s.pos[0::2] - s.pos[1::2], axis=1), 4.0)
    assert np.allclose(s.theta[1::2] - s.theta[0::2], math.pi + math.radians(60.0))
    assert np.linalg.norm(centres, axis=1).max() + 3 * 2.0 < coll2d.container_radius(5) - 100.0


def _noiseless(aspect=2.0, **kw):
    return ModelParams(aspect_ratio=aspect, drive_mean=0.1, drive_variance=0.0, friction=0.65,
                       perpendicular_variance=0.0, **kw)


def test_noiseless_rods_meeting_head_on_push_against_each_other():
    """Without noise two rods meeting head on push against each other for good: censored,
    approach 0, in contact nearly throughout."""
    head_on = coll2d.pair_run(_noiseless(), 0.0, 1, 200.0, 0.022)[0]
    assert head_on["touched"] and not head_on["separated"]
    assert head_on["approach_angle_deg"] == pytest.approx(0.0, abs=1e-6)
    assert head_on["touching_fraction"] > 0.9


def _crossing(contacts: bool):
    """Two noiseless rods crossing at 90 deg, b's path 0.6 d ahead of a's meeting point, run
    for 300 t0: (encounter, final headings (2,) deg)."""
    from reduced2d.params import RunParams
    from reduced2d.simulation import PoseRecorder, Simulation
    state = coll2d.start_state(1, 2.0, 90.0, 2.0 * math.cos(math.radians(45.0)), seed=0)
    state.pos[1, 0] += 0.6
    run = RunParams(t_end=300.0)
    sim = Simulation(_noiseless(n_rods=2, radius=coll2d.container_radius(1)), run, state, contacts=contacts)
    record = sim.attach(run.steps("sample_interval", 0.25), PoseRecorder())
    sim.run_to(run.steps("t_end", 300.0))
    pos, theta = np.array(record.positions), np.array(record.angles)
    gap = coll2d.pair_gap(pos[:, 0], theta[:, 0], pos[:, 1], theta[:, 1], 2.0)
    t = 0.25 * np.arange(len(gap))
    return meet.encounter(t, gap, np.degrees(theta[:, 0]), np.degrees(theta[:, 1])), np.degrees(theta[-1])


def test_noiseless_crossing_rods_turn_into_one_travelling_pair():
    """Rods crossing at 90 deg without noise are turned by their contact onto one heading and
    travel on together (polar rods align); without rod-rod forces they pass through unturned."""
    met, final = _crossing(True)
    assert met["touched"] and not met["separated"] and met["approach_angle_deg"] == pytest.approx(90.0)
    assert abs(meet.wrap_deg(final[0] - final[1])) < 1.0
    assert abs(meet.wrap_deg(final[0])) > 20.0
    passed, final = _crossing(False)
    assert passed["separated"] and passed["heading_changes_deg"] == [0.0, 0.0]
    assert final == pytest.approx([0.0, 270.0])


def test_rods_collective_collide_refuses_bad_input():
    for args, flag in ((["--angles", "0,170"], "angles"), (["--pairs", "0"], "pairs"),
                       (["--duration", "0"], "--duration")):
        done = command("reduced2d", "collide", "--gamma", "2", *args)
        assert done.returncode == 2 and flag in done.stderr and len(done.stderr.strip().splitlines()) == 1


# ---------------------------------------------------------------- 3D


def test_colliding_rods_get_the_materials_asked():
    """Bullet multiplies the two bodies' friction coefficients: rod x plate must stay the
    rod's lateral_friction, rod x rod be the rod-rod coefficient; lone rods keep the plate's 1."""
    import pybullet as pb
    from bouncing3d.bullet import PlateWorld
    from bouncing3d.rod import Rod
    from bouncing3d.run import initial_pose
    rod = Rod()
    poses = [initial_pose(rod, 0.0, 0.0, 0.0), initial_pose(rod, 0.0, 0.0, 0.0, 0.02)]
    with PlateWorld(rod, poses, 2.0, 75.0, rod_rod_friction=0.25) as w:
        mu_rod = w.dynamics_info(0)["lateral_friction"]
        mu_plate = pb.getDynamicsInfo(w.plate, -1, physicsClientId=w.cid)[1]
        rolling = w.dynamics_info(0)["rolling_friction_m"]
        assert mu_rod * mu_plate == pytest.approx(rod.lateral_friction, rel=1e-12)
        assert mu_rod * mu_rod == pytest.approx(0.25, rel=1e-12)
        assert rolling * mu_plate == pytest.approx(rod.rolling_friction_m, rel=1e-12)
    with PlateWorld(rod, poses, 2.0, 75.0) as w:
        assert w.dynamics_info(0)["lateral_friction"] == pytest.approx(rod.lateral_friction)
        assert pb.getDynamicsInfo(w.plate, -1, physicsClientId=w.cid)[1] == 1.0
    with pytest.raises(ValueError, match="rod_rod_friction"):
        PlateWorld(rod, poses, 2.0, 75.0, rod_rod_friction=-1.0)


def _head_on(rod_rod_friction):
    from bouncing3d.experiments.collision import starts
    from bouncing3d.rod import Rod
    from bouncing3d.run import RunConfig, simulate
    rod = Rod()
    cfg = RunConfig(gamma=2.5, duration_s=1.5, seeds=(0, 1), starts=starts(0.0, 1.6 * rod.length_m),
                    rod_rod_friction=rod_rod_friction, tilt_rad=0.1)
    return rod, simulate(cfg)


def test_3d_rods_meeting_head_on_collide_and_lone_rods_pass_through():
    """Two rods aimed at each other: with rod-rod contacts their shapes never overlap by more
    than a few micrometres, and the recorded tracks (turned back from the joint frame turns)
    keep the engine's distance; as lone rods they pass through each other."""
    from bouncing3d.geometry import rod_axis
    rod, (a, b) = _head_on(0.3)
    gap = a.pair_gap_m
    assert gap.min() > -2e-5 and (gap < 0.05 * rod.diameter_m).any()
    # the recorded tracks (turned back) keep the rods' distance: each cylinder holds the ball
    # of radius d/2 about its centre and lies in the ball of radius sqrt(l^2/4 + d^2/4)
    centre = lambda r: r.com_m - rod_axis(r.quat) * rod.com_body_m()[2]
    distance = np.linalg.norm(centre(a) - centre(b), axis=1)
    near = gap < 2.5 * rod.length_m
    outer = math.hypot(rod.length_m, rod.diameter_m)
    assert near.sum() > 100
    assert np.all(gap[near] <= distance[near] - rod.diameter_m + 1e-7)
    assert np.all(gap[near] >= distance[near] - outer - 1e-7)
    _, (a, _) = _head_on(None)
    assert a.pair_gap_m is None


def test_joint_frame_turns_keep_every_recorded_pose_and_the_rods_relative_pose():
    """A joint turn (two colliding rods in flight) changes no recorded pose and turns the
    world's rods rigidly about their mean centre of mass."""
    from bouncing3d.bullet import PlateWorld
    from bouncing3d.actuators import FrameTurns
    from bouncing3d.rod import Rod
    from bouncing3d.run import initial_pose
    rod = Rod()
    poses = [initial_pose(rod, 0.3, 0.0, 0.0), initial_pose(rod, 2.0, 0.0, 0.012, 0.004)]
    with PlateWorld(rod, poses, 2.0, 75.0, rod_rod_friction=0.3) as w:
        turns = FrameTurns(w, [0, 1], together=True)
        for _ in range(50):
            w.step()
        before = [turns.pose(i) for i in (0, 1)]
        world_before = [w.com_pose(i)[0] for i in (0, 1)]
        turns._turn([0, 1], np.random.default_rng(1))
        after = [turns.pose(i) for i in (0, 1)]
        world_after = [w.com_pose(i)[0] for i in (0, 1)]
    for (c0, q0), (c1, q1) in zip(before, after):
        assert np.allclose(c0, c1, atol=1e-12)
        assert np.allclose(q0, q1, atol=1e-12) or np.allclose(q0, -q1, atol=1e-12)
    assert np.linalg.norm(world_after[0] - world_after[1]) == pytest.approx(
        np.linalg.norm(world_before[0] - world_before[1]), rel=1e-12)
    assert np.allclose(world_after[0] + world_after[1], world_before[0] + world_before[1], atol=1e-12)
    assert turns.psi[0] == turns.psi[1] != 0.0


def test_the_three_collision_commands_share_their_keys(tmp_path):
    out = tmp_path / "c.h5"
    done = command("bouncing3d", "collide", "--gamma", "2", "--angles", "0",
                   "--pairs", "1", "--duration", "2", "--workers", "1", "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    case = found["cases"][0]
    assert case["n_pairs"] == 1 and case["n_touched"] == 1 and case["tilt_fraction"] is not None
    two_d = command("reduced2d", "collide", "--gamma", "2", "--angles", "0",
                    "--pairs", "2", "--duration", "1.32", "--json")
    assert two_d.returncode == 0, two_d.stderr
    other = json.loads(two_d.stdout)
    assert set(other["cases"][0]) == set(case)
    assert set(other["by_approach"][0]["bins"][0]) == set(found["by_approach"][0]["bins"][0])
    again = command("bouncing3d", "collide-summary", str(out), "--json")
    assert json.loads(again.stdout) == found
    compared = command("calibration", "collide-compare", str(out), "--json")
    assert compared.returncode == 0, compared.stderr
    row = json.loads(compared.stdout)["cases"][0]
    assert row["heading_change_abs_deg"]["3d"] == pytest.approx(case["heading_change_abs_deg"])
    assert row["heading_change_abs_deg"]["2d"] is not None
    bad = command("bouncing3d", "collide", "--gamma", "2", "--angles", "0,170",
                  "--out", str(tmp_path / "x.h5"))
    assert bad.returncode == 2 and "angles" in bad.stderr


# ---------------------------------------------------------------- 2D against 3D

CHI2_6DOF_P001 = 22.46     # chi^2 quantile of 6 degrees of freedom at p = 0.001


def _turn_chi2(rows_3d, gamma=2.0, aspect_ratio=2.0, **contact):
    """Sum over the cases of z^2 of the mean heading change, 2D pairs (the shipped
    calibration at ``gamma`` and ``aspect_ratio``, ``contact`` replacing its values) against
    the stored 3D collisions."""
    from reduced2d import drive_table
    table = drive_table.load()
    t0_s = table.time_unit_s()
    model = ModelParams(aspect_ratio=aspect_ratio, **{**table.at(gamma, aspect_ratio, noise="all"), **contact})
    two_d = coll2d.collide_summary(model, gamma, [r["angle_deg"] for r in rows_3d], rows_3d[0]["n_pairs"],
                                   rows_3d[0]["duration_s"] / t0_s, t0_s, sample_interval=0.005 / t0_s)
    chi2 = 0.0
    for a, b in zip(rows_3d, two_d["cases"]):
        error = math.hypot(a["heading_change_abs_sem_deg"], b["heading_change_abs_sem_deg"])
        chi2 += ((b["heading_change_abs_deg"] - a["heading_change_abs_deg"]) / error) ** 2
    return chi2, model


def _stored_collisions(key):
    import pathlib
    stored = json.loads((pathlib.Path(__file__).parent / "data" / "collisions_3d.json").read_text())
    return stored["files"][key]["cases"]


CHI2_3DOF_P001 = 16.27     # chi^2 quantile of 3 degrees of freedom at p = 0.001


def test_2d_pairs_turn_as_the_3d_rods_do_in_a_held_out_case():
    """A case no contact parameter was chosen on (A_r = 1.1, Gamma = 4; three of its six
    approach angles, 0, 60 and 120 degrees): the shipped 2D contact and calibration turn the
    rods in a collision as much as the 3D rods turned (chi^2 below its p = 0.001 quantile)."""
    rows = _stored_collisions("g4_a1.1")[::2]
    chi2, _ = _turn_chi2(rows, gamma=4.0, aspect_ratio=1.1)
    assert chi2 < CHI2_3DOF_P001, chi2


@pytest.mark.slow
@pytest.mark.parametrize("key, gamma, aspect_ratio", [("g4_a2", 4.0, 2.0), ("g2_a1.1", 2.0, 1.1)])
def test_2d_pairs_turn_more_than_the_3d_rods_in_the_other_held_out_cases(key, gamma, aspect_ratio):
    """The known misses of the held-out cases (docs/contacts.md, "Held-out cases"): at A_r = 2,
    Gamma = 4 and at A_r = 1.1, Gamma = 2 the 2D rods turn more in a collision than the 3D rods
    (1.6 and 2 times), chi^2 of the six means above its p = 0.001 quantile."""
    rows = _stored_collisions(key)
    chi2, _ = _turn_chi2(rows, gamma=gamma, aspect_ratio=aspect_ratio)
    assert chi2 > CHI2_6DOF_P001, chi2


@pytest.mark.heavy
def test_2d_pairs_turn_in_collisions_as_the_3d_rods_do():
    """The heading change per collision of rolling rods (A_r = 2, Gamma = 2, six approach
    angles, 24 pairs each; the 3D side stored from rods-bounce collide): the shipped 2D
    contact and calibration agree with it (chi^2 of the six means below its p = 0.001
    quantile), and the first rule, the rotational friction at the heading fit's old bound
    (10 I / t0, the torque noise scaled to keep D_r), fails: the 2D rods turned half as much."""
    rows_3d = _stored_collisions("g2_a2")
    chi2, model = _turn_chi2(rows_3d)
    assert chi2 < CHI2_6DOF_P001
    old = 10.0 * model.inertia
    chi2_old, _ = _turn_chi2(rows_3d, friction_rotational=old,
                             torque_variance=model.torque_variance * (old / model.friction_rotational) ** 2)
    assert chi2_old > CHI2_6DOF_P001


def test_the_collision_twins_refuse_the_same_releases_in_one_check():
    """The release limits of the collision experiment are defined once (rods_common.collision)
    and both twins refuse outside them with the parameter's name."""
    from rods_common import collision as meet
    from bouncing3d.experiments.collision import worlds
    from bouncing3d.run import RunConfig
    base = RunConfig(gamma=2.0, duration_s=1.0, seeds=(0, 1))
    for angles, n, separation_l, name in (([151.0], 1, 2.0, "angles"), ([0.0], 0, 2.0, "pairs"),
                                          ([0.0], meet.MAX_PAIRS + 1, 2.0, "pairs"), ([0.0], 1, 4.5, "separation_l")):
        with pytest.raises(ValueError, match=name):
            coll2d.pair_run(ModelParams(), angles[0], n, 10.0, 0.022, separation_l=separation_l)
        with pytest.raises(ValueError, match=name):
            worlds(base, angles, range(n), separation_l)

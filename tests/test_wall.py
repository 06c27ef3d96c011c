"""The wall experiment: the stay measure on known tracks, the 2D geometry, the 2D wall rules
(the frictionless one: a rod sliding along it keeps its speed; the default, frictional one:
it does not), and both commands."""
import json

import numpy as np
import pytest

from helpers import command
from rods_common import wall as stay
from reduced2d.experiments import wall as wall2d
from reduced2d.params import ModelParams


def test_encounter_of_a_known_track():
    """Approach from 3 d, touch at t = 1 s, stay, leave past 2 d at t = 3 s heading 150 deg."""
    t = np.arange(0.0, 5.0, 0.01)
    centre = np.where(t < 1.0, 3.0 - 2.0 * t, np.where(t < 2.5, 1.0, 1.0 + 2.0 * (t - 2.5)))
    gap = centre - 1.0
    heading = np.where(t < 2.5, 10.0, 150.0)
    e = stay.encounter(t, gap, centre, heading, 2.0, tilt_rad=np.where(t < 2.0, 0.0, 0.3))
    assert e["touched"] and e["escaped"]
    assert e["first_contact_s"] == pytest.approx(1.0, abs=0.03)     # within TOUCH_GAP_D
    assert e["residence_s"] == pytest.approx(2.0, abs=0.04)       # leaves 2 d at t = 3 s
    assert e["leaving_heading_deg"] == 150.0 and e["incidence_deg"] == 10.0
    assert e["tilt_fraction"] == pytest.approx(1.0 / 2.0, abs=0.02)
    assert e["climb_fraction"] is None
    assert e["touching_fraction"] == pytest.approx(1.5 / 2.0, abs=0.02)


def test_a_rod_that_stays_is_censored_and_one_that_never_comes_did_not_touch():
    t = np.arange(0.0, 2.0, 0.01)
    e = stay.encounter(t, np.zeros_like(t), np.ones_like(t), np.zeros_like(t), 2.0)
    assert e["touched"] and not e["escaped"] and e["residence_s"] == pytest.approx(t[-1])
    assert e["leaving_heading_deg"] is None
    assert stay.encounter(t, np.ones_like(t), 3 * np.ones_like(t), np.zeros_like(t), 2.0) == {"touched": False}


def test_summary_counts_and_errors():
    es = [{"touched": True, "escaped": True, "residence_s": r, "leaving_heading_deg": h,
           "incidence_deg": 0.0, "touching_fraction": 0.5, "tilt_fraction": None, "climb_fraction": None}
          for r, h in ((1.0, 100.0), (3.0, 130.0))] + [{"touched": False}]
    s = stay.summary(es)
    assert s["n_rods"] == 3 and s["n_touched"] == 2 and s["escape_fraction"] == 1.0
    assert s["residence_time_s"] == 2.0 and s["residence_time_sem_s"] == pytest.approx(1.0)
    assert s["leaving_heading_counts"][5] == 1 and s["leaving_heading_counts"][6] == 1
    assert s["tilt_fraction"] is None


def test_2d_geometry_of_a_rod_at_the_wall():
    """A rod of A_r = 2 lying radially with its end touching the wall of R = 100."""
    pos = np.array([[[100.0 - 0.5 - 0.5, 0.0]]])        # half the core, then the cap
    g = wall2d.geometry(pos, np.array([[0.0]]), 100.0, 2.0)
    assert g["gap_d"][0, 0] == pytest.approx(0.0, abs=1e-12)
    assert g["centre_distance_d"][0, 0] == pytest.approx(1.0)
    assert g["heading_deg"][0, 0] == pytest.approx(0.0)
    g = wall2d.geometry(pos, np.array([[np.pi / 2]]), 100.0, 2.0)
    assert g["heading_deg"][0, 0] == pytest.approx(90.0)


def test_start_state_is_at_the_distance_and_angle_asked():
    s = wall2d.start_state(4, 1000.0, 2.0, 30.0, 1.5, seed=0)
    g = wall2d.geometry(s.pos[None], s.theta[None], 1000.0, 2.0)
    assert np.allclose(g["centre_distance_d"], 3.0)
    assert np.allclose(g["heading_deg"], 30.0)


def _slide_into_wall(boundary=1, **wall):
    """A free rod (no drive, no substrate friction) sent at 60 degrees into the wall (the
    straight wall x = 1000 of the wall runs, or the circle of R = 1000 about the origin) with
    velocity 0.1 toward it and 0.2 along it, run for 20 t0: (model, velocity (2,), spin,
    wall normal (2,), direction along the wall (2,))."""
    from reduced2d.params import RunParams
    from reduced2d.simulation import Simulation
    model = ModelParams(n_rods=1, radius=1000.0, aspect_ratio=2.0, drive_mean=0.0, boundary=boundary,
                        drive_variance=0.0, friction=0.0, perpendicular_variance=0.0, **wall)
    s = wall2d.start_state(1, 1000.0, 2.0, 60.0, 0.76, seed=0)
    s.pos[0, 1] += 100.0 * boundary          # off the axis: the circle's normal is not +x there
    normal = np.array([1.0, 0.0]) if boundary == 1 else s.pos[0] / np.linalg.norm(s.pos[0])
    if boundary == 0:                        # the start turned with the circle's normal
        s.theta[0] = np.arctan2(normal[1], normal[0]) + np.radians(60.0)
    along = np.array([-normal[1], normal[0]])
    s.vel[0] = 0.1 * normal + 0.2 * along
    sim = Simulation(model, RunParams(t_end=20.0), s)
    sim.run_to(RunParams(t_end=20.0).steps("t_end", 20.0))
    return model, sim.state.vel[0], sim.state.omega[0], normal, along


@pytest.mark.parametrize("boundary", [0, 1])
def test_the_frictionless_2d_wall_is_elastic(boundary):
    """A rod pushed against the frictionless wall (wall_friction_coefficient 0, the first
    rule), straight or circular, keeps its speed along the wall and its kinetic energy
    (translation and rotation) through the contact. A frictional or inelastic wall would fail it."""
    model, v, omega, normal, along = _slide_into_wall(boundary, wall_friction_coefficient=0.0)
    assert v @ normal < -0.01, "it bounced off the wall"
    assert v @ along == pytest.approx(0.2, rel=2e-3)
    energy = v @ v + model.inertia * omega ** 2
    assert energy == pytest.approx(0.1 ** 2 + 0.2 ** 2, rel=2e-3)


def test_the_default_wall_takes_the_speed_along_it():
    """The same rod against the default wall, frictional as the 3D comparison says it must
    be (docs/contacts.md; a run of the engine): it leaves the contact slower along the wall,
    by at most mu = 0.3 times the normal impulse 2 x 0.1 (the rod also spins up).  Made
    frictionless again, the default fails this."""
    _, v, _, normal, along = _slide_into_wall()
    assert v @ normal < -0.01
    assert 0.2 - 0.3 * 2 * 0.1 - 1e-3 < v @ along < 0.2 - 0.01


def test_rods_collective_wall_json_has_the_keys_of_rods_bounce_wall_summary():
    done = command("reduced2d", "wall", "--gamma", "2", "--angles", "0",
                   "--seeds", "2", "--duration", "1.32", "--json")
    assert done.returncode == 0, done.stderr
    row = json.loads(done.stdout)[0]
    keys = {"gamma", "aspect_ratio", "angle_deg", "duration_s", "residence_time_s",
            "residence_time_sem_s", "escape_fraction", "leaving_heading_mean_deg",
            "leaving_heading_counts", "tilt_fraction", "climb_fraction", "n_touched"}
    assert keys <= set(row)
    assert row["n_touched"] == 2 and row["tilt_fraction"] is None


def test_rods_bounce_wall_writes_stays_with_the_same_keys(tmp_path):
    out = tmp_path / "w.h5"
    done = command("bouncing3d", "wall", "--gamma", "2", "--angles", "0",
                   "--seeds", "1", "--duration", "2", "--workers", "1", "--out", str(out),
                   "--json")
    assert done.returncode == 0, done.stderr
    row = json.loads(done.stdout)[0]
    two_d = command("reduced2d", "wall", "--gamma", "2", "--angles", "0",
                    "--seeds", "1", "--duration", "0.66", "--json")
    assert set(row) == set(json.loads(two_d.stdout)[0])
    assert row["n_touched"] == 1 and row["tilt_fraction"] is not None
    from bouncing3d import io
    _, runs = io.read(str(out))
    run = runs[2.0][0]
    assert len(run["wall_contact_t_s"]) >= 1 and run["angle_deg"] == 0.0
    again = command("bouncing3d", "wall-summary", str(out), "--json")
    assert json.loads(again.stdout) == [row]
    bad = command("bouncing3d", "wall", "--gamma", "2", "--angles", "0,95",
                  "--out", str(tmp_path / "x.h5"))
    assert bad.returncode == 2 and "angles" in bad.stderr
    # the same file against the calibrated 2D rods: both sides of every compared quantity
    compared = command("calibration", "wall-compare", str(out), "--json")
    assert compared.returncode == 0, compared.stderr
    rows = json.loads(compared.stdout)
    assert len(rows) == 1 and rows[0]["angle_deg"] == 0.0 and rows[0]["n_touched"] == 1
    for key in ("residence_time_s", "escape_fraction", "touching_fraction"):
        assert rows[0][key]["3d"] == row[key] and rows[0][key]["2d"] is not None
    assert rows[0]["residence_survival"]["3d"]["n"] == 1
    assert command("calibration", "wall-compare", str(tmp_path / "none.h5")).returncode == 2


def test_survival_is_the_kaplan_meier_estimate_of_censored_stays():
    from rods_common.wall import survival
    # stays 1, 2, 3(cut), 4, 5(cut), 6: at 1 S = 5/6; at 2 S = 4/6; 3 leaves the risk set; at 4
    # S = 4/6 * 2/3 = 4/9 (the median: first S <= 1/2); at 6 S = 4/9 * 0 = 0
    out = survival([1, 2, 3, 4, 5, 6], [True, True, False, True, False, True])
    assert out["median_s"] == 4.0 and out["censored"] == 2 and out["n"] == 6
    # area under S: 1 * 1 + 1 * 5/6 + 2 * 4/6 + 2 * 4/9
    assert out["restricted_mean_s"] == pytest.approx(1 + 5 / 6 + 8 / 6 + 8 / 9)
    lo, hi = out["median_ci_s"]
    assert lo is not None and lo <= 4.0 and (hi is None or hi >= 4.0)
    # without censoring the restricted mean is the plain mean; all censored: no median
    assert survival([1, 2, 3], [True] * 3)["restricted_mean_s"] == pytest.approx(2.0)
    every = survival([1, 2, 3], [False] * 3)
    assert every["median_s"] is None and every["restricted_mean_s"] == 3.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_recorded_wall_gap_is_zero_while_the_world_reports_a_wall_contact(seed):
    """The wall experiment's geometry: the wall turns with its rod in the world, and the
    recorded track is turned back, so in the recorded frame the wall stays at y =
    wall_distance.  Recorded at every step (Gamma = 2, 1 s), the gap of bouncing3d.experiments.wall's
    track geometry is within 1e-3 d of 0 at every step at which the world reported a wall
    contact, and never below -1e-3 d (no overlap deeper; the converse does not hold: a rod
    approaching at about 1e-4 d a step is within 1e-3 d for some 10 steps before its contact,
    and Bullet keeps zero-force points of sub-micrometre overlap)."""
    from bouncing3d.rod import Rod
    from bouncing3d.run import RunConfig, simulate
    from bouncing3d.experiments.wall import track_geometry
    wall = 0.008
    x = simulate(RunConfig(gamma=2.0, duration_s=1.0, seeds=(seed,), wall_distance_m=wall, heading_rad=1.2,
                           frame_rate_hz=20000))[0]
    gap = track_geometry(Rod(), {"t_s": x.t_s, "com_m": x.com_m, "quat": x.quat, "wall_distance_m": wall})["gap_d"]
    touching = np.zeros(x.t_s.size, bool)
    releases = list(x.wall_release_t_s) + [np.inf] * (len(x.wall_contact_t_s) - len(x.wall_release_t_s))
    for on, off in zip(x.wall_contact_t_s, releases):
        touching |= (x.t_s >= on - 1e-9) & (x.t_s < off - 1e-9)
    assert touching.sum() >= 5 and len(x.wall_contact_t_s) >= 5
    assert np.abs(gap[touching]).max() < 1e-3
    assert gap.min() > -1e-3


def test_the_twins_refuse_the_same_releases_in_one_check():
    """The release limits of the wall experiment are defined once (rods_common.wall) and both
    twins refuse outside them with the parameter's name."""
    from dataclasses import replace
    from bouncing3d.run import RunConfig
    from bouncing3d.experiments.wall import worlds
    base = RunConfig(gamma=2.0, duration_s=1.0)
    for angles, n, distance_l, name in (([90.0], 1, 1.5, "angles"), ([0.0], 0, 1.5, "seeds"),
                                        ([0.0], stay.MAX_RODS + 1, 1.5, "seeds"), ([0.0], 1, 1.0, "distance_l")):
        with pytest.raises(ValueError, match=name):
            wall2d.wall_run(ModelParams(), angles[0], n, 10.0, 0.022, distance_l=distance_l)
        with pytest.raises(ValueError, match=name):
            worlds(replace(base, wall_distance_m=distance_l * base.rod.length_m), angles, range(n))


def test_more_rods_per_angle_than_one_wall_holds_run_in_further_walls():
    """40 rods per angle (a 3D wall file may hold them) run as 31 + 9, the first 31 as a run
    of 31 alone, the next ones seeded apart."""
    model = ModelParams(drive_mean=0.05, drive_variance=0.01, friction=1.0)
    forty = wall2d.wall_run(model, 20.0, 40, 150.0, 0.022, seed=3)
    first = wall2d.wall_run(model, 20.0, wall2d.RODS_PER_WALL, 150.0, 0.022, seed=3)
    assert len(forty) == 40 and forty[:31] == first
    assert all(e["touched"] for e in forty)
    assert forty[31:] != first[:9]

"""The measures shared by the 3D and 2D twins (rods_common.wall, rods_common.collision) on
series written by hand: which frames a stay or a collision holds, what is read at its ends,
the release limits of both twins, and the summaries over rods."""
import math

import numpy as np
import pytest

from rods_common import collision as meet
from rods_common import wall as stay

T = 0.1 * np.arange(10)


class Refused(ValueError):
    """The error a caller hands in: the checks raise it, not their own."""


RELEASES = {
    "wall": (stay, [([0.0, 89.9], 1, 1.0 + 1e-9), ([], stay.MAX_RODS, 10.0)],
             [({"angles_deg": [90.0]}, r"^angles must lie in \[0, 90\) degrees \(got 90\)$"),
              ({"angles_deg": [-1.0]}, r"^angles must lie in \[0, 90\) degrees \(got -1\)$"),
              ({"n_rods": 0}, r"^the rods per angle \(seeds\) must be in \[1, 10000\] \(got 0\)$"),
              ({"n_rods": stay.MAX_RODS + 1}, r"\(got 10001\)$"),
              ({"distance_l": 1.0}, r"^distance_l must be in \(1, 10\] rod lengths \(got 1\)$"),
              ({"distance_l": 10.5}, r"\(got 10.5\)$"),
              ({"distance_l": float("nan")}, r"^distance_l")]),
    "collision": (meet, [([0.0, 150.0], 1, 1.2 + 1e-9), ([], meet.MAX_PAIRS, 4.0)],
                  [({"angles_deg": [150.5]}, r"^angles must lie in \[0, 150\] degrees \(got 150.5\)$"),
                   ({"angles_deg": [-0.5]}, r"\(got -0.5\)$"),
                   ({"n_pairs": 0}, r"^pairs must be in \[1, 10000\] \(got 0\)$"),
                   ({"n_pairs": meet.MAX_PAIRS + 1}, r"\(got 10001\)$"),
                   ({"separation_l": 1.2}, r"^separation_l must be in \(1.2, 4\] rod lengths \(got 1.2\)$"),
                   ({"separation_l": 4.5}, r"\(got 4.5\)$"),
                   ({"separation_l": float("inf")}, r"^separation_l")]),
}


@pytest.mark.parametrize("twin", sorted(RELEASES))
def test_the_release_limits_are_the_twins_shared_ones(twin):
    module, allowed, refused = RELEASES[twin]
    for args in allowed:
        module.check_release(*args)
    for kwargs, words in refused:
        with pytest.raises(Refused, match=words):
            module.check_release(**kwargs, error=Refused)


def test_the_first_stay_runs_from_the_first_touch_to_the_first_later_leaving():
    touching = np.array([0, 0, 1, 1, 0, 1, 0, 0], bool)
    left = np.array([1, 0, 0, 0, 0, 0, 1, 1], bool)          # left before the touch does not count
    assert stay.first_stay(touching, left) == (2, 6, True)
    assert stay.first_stay(touching, np.zeros(8, bool)) == (2, 7, False)
    assert stay.first_stay(touching, np.array([0, 0, 1, 0, 0, 0, 0, 0], bool)) == (2, 2, True)
    assert stay.first_stay(np.zeros(8, bool), left) is None


def test_a_wall_encounter_reads_its_stay_at_the_frames_where_it_begins_and_ends():
    gap = np.array([0.5, 0.2, 0.05, -0.1, 0.3, 0.0, 0.4, 0.6, 0.7, 0.8])   # touching at 0.05 exactly
    centre = np.array([2.0, 1.8, 1.6, 1.5, 1.7, 1.6, 1.9, 2.1, 2.5, 3.0])
    heading = 10.0 * np.arange(10)
    tilt = np.array([0, 0, 0.1, -0.3, 0.25, 0.2, 0, 0, 0, 0])
    climb = np.array([0, 0, 0.6, 0.0, -0.7, 0.5, 0.51, 0, 0, 0])
    e = stay.encounter(T, gap, centre, heading, 2.0, tilt, climb)          # leaves at frame 7 (2.1 > 2)
    assert e["touched"] and e["escaped"] and e["first_contact_s"] == pytest.approx(0.2)
    assert e["residence_s"] == pytest.approx(0.5)
    assert e["incidence_deg"] == 20.0 and e["leaving_heading_deg"] == 70.0
    assert e["touching_fraction"] == pytest.approx(3 / 6)               # frames 2..7: 2, 3, 5
    assert e["tilt_fraction"] == pytest.approx(2 / 6)                   # |tilt| > 0.2: frames 3, 4
    assert e["climb_fraction"] == pytest.approx(3 / 6)                  # |climb| > 0.5: frames 2, 4, 6
    held = stay.encounter(T, gap, np.minimum(centre, 2.0), heading, 2.0)   # never farther than 2: censored
    assert not held["escaped"] and held["residence_s"] == pytest.approx(0.7)
    assert held["leaving_heading_deg"] is None and held["tilt_fraction"] is None and held["climb_fraction"] is None
    assert stay.encounter(T, gap + 0.151, centre, heading, 2.0) == {"touched": False}


def test_mean_and_error_skip_the_missing_values():
    assert stay.mean_sem([None, None]) == (None, None)
    assert stay.mean_sem([2.0, None]) == (2.0, None)
    m, s = stay.mean_sem([1.0, None, 2.0, 6.0])
    assert m == pytest.approx(3.0) and s == pytest.approx(np.std([1, 2, 6], ddof=1) / math.sqrt(3))


def _wall(residence, escaped, leaving=None, tilt=None, touching=0.5, incidence=10.0):
    return {"touched": True, "residence_s": residence, "escaped": escaped, "leaving_heading_deg": leaving,
            "incidence_deg": incidence, "touching_fraction": touching, "tilt_fraction": tilt,
            "climb_fraction": None}


def test_the_wall_summary_over_rods():
    rods = [_wall(1.0, True, 30.0, 0.1, 0.4, 0.0), _wall(3.0, False, None, 0.3, 0.6, 20.0),
            _wall(2.0, True, 50.0, None, 0.8, 40.0), {"touched": False}]
    s = stay.summary(rods)
    assert s["n_rods"] == 4 and s["n_touched"] == 3
    assert s["residence_time_s"] == pytest.approx(2.0) and s["residence_time_sem_s"] == pytest.approx(1 / math.sqrt(3))
    assert s["escape_fraction"] == pytest.approx(2 / 3)
    assert s["leaving_heading_mean_deg"] == pytest.approx(40.0)
    assert s["leaving_heading_sd_deg"] == pytest.approx(np.std([30, 50], ddof=1))
    assert s["leaving_heading_counts"] == [0, 1, 1, 0, 0, 0, 0, 0, 0]
    assert s["leaving_heading_edges_deg"] == list(range(0, 181, 20))
    assert s["incidence_deg"] == pytest.approx(20.0) and s["touching_fraction"] == pytest.approx(0.6)
    assert s["tilt_fraction"] == pytest.approx(0.2) and s["tilt_fraction_sem"] == pytest.approx(0.1)
    assert s["climb_fraction"] is None and s["climb_fraction_sem"] is None
    assert s["residence_survival"]["n"] == 3 and s["residence_survival"]["censored"] == 1
    one = stay.summary([_wall(1.0, True, 30.0)])
    assert one["leaving_heading_sd_deg"] is None and one["residence_time_sem_s"] is None
    none = stay.summary([{"touched": False}])
    assert none["escape_fraction"] is None and none["leaving_heading_mean_deg"] is None
    assert none["leaving_heading_counts"] == [0] * 9


def test_the_survival_of_stays_ended_and_cut_short():
    assert stay.survival([], []) == {"n": 0, "censored": 0, "median_s": None, "median_ci_s": [None, None],
                                     "restricted_mean_s": None}
    out = stay.survival([1.0, 2.0, 3.0, 4.0], [True, True, True, True])
    assert out["median_s"] == 2.0 and out["restricted_mean_s"] == pytest.approx(2.5)
    # more than half still there: no median, and the mean is cut at the longest stay
    cut = stay.survival([1.0, 5.0, 5.0, 5.0], [True, False, False, False])
    assert cut["median_s"] is None and cut["restricted_mean_s"] == pytest.approx(1 * 1 + 4 * 0.75)


def test_wrap_keeps_angles_in_the_half_open_turn():
    np.testing.assert_allclose(meet.wrap_deg([180.0, -180.0, 190.0, -190.0, 540.0, 0.0, 359.0]),
                               [180.0, 180.0, -170.0, 170.0, 180.0, 0.0, -1.0])


def test_a_collision_reads_its_approach_contact_and_turns():
    gap = np.array([2.0, 1.0, 0.05, -0.05, 0.5, 0.03, 0.9, 1.01, 1.5, 2.0])   # separated at frame 7
    ha = np.array([0, 0, 10, 20, 30, 40, 50, 60, 70, 80], float)
    hb = np.array([170, 170, 200, 190, 180, 170, 160, 150, 140, 130], float)
    ta = np.array([0, 0, 0.1, 0.3, 0, 0, 0, 0, 0, 0])
    tb = np.array([0, 0, 0, 0, -0.25, 0, 0, 0.5, 0, 0])
    e = meet.encounter(T, gap, ha, hb, ta, tb)
    assert e["touched"] and e["separated"] and e["first_contact_s"] == pytest.approx(0.2)
    assert e["approach_angle_deg"] == pytest.approx(10.0)          # |10 - 200 - 180| wrapped: 10
    assert e["encounter_time_s"] == pytest.approx(0.5)
    assert e["touching_fraction"] == pytest.approx(3 / 6)          # frames 2, 3, 5 of 2..7
    assert e["contact_time_s"] == pytest.approx(3 * 0.1)           # the last frame not counted
    assert e["heading_changes_deg"] == pytest.approx([50.0, -50.0])
    assert e["tilt_fraction"] == pytest.approx(3 / 6)              # frames 3, 4, 7
    together = meet.encounter(T, np.minimum(gap, 1.0), ha, hb)
    assert not together["separated"] and together["heading_changes_deg"] is None
    assert together["encounter_time_s"] == pytest.approx(0.7) and together["tilt_fraction"] is None
    assert meet.encounter(T, gap + 0.101, ha, hb) == {"touched": False}
    assert meet.encounter(T[:1], np.zeros(1), ha[:1], hb[:1])["contact_time_s"] == 0.0


def _pair(time, separated, approach, changes=None, contact=0.1, tilt=None):
    return {"touched": True, "encounter_time_s": time, "separated": separated, "approach_angle_deg": approach,
            "heading_changes_deg": changes, "contact_time_s": contact, "touching_fraction": 0.5,
            "tilt_fraction": tilt}


def test_the_collision_summary_and_its_rows_by_approach():
    pairs = [_pair(1.0, True, 10.0, [30.0, -50.0], 0.1), _pair(2.0, False, 45.0, None, 0.3),
             _pair(1.5, True, 180.0, [-10.0, 170.0], 0.2), {"touched": False}]
    s = meet.summary(pairs)
    assert s["n_pairs"] == 4 and s["n_touched"] == 3 and s["separated_fraction"] == pytest.approx(2 / 3)
    assert s["encounter_time_s"] == pytest.approx(1.5) and s["encounter_time_sem_s"] == pytest.approx(0.5 / math.sqrt(3))
    assert s["contact_time_sem_s"] is not None and s["touching_fraction_sem"] == 0.0
    assert s["approach_angle_deg"] == pytest.approx(235 / 3) and "approach_angle_sem_deg" in s
    assert s["tilt_fraction"] is None
    assert s["heading_change_abs_deg"] == pytest.approx(65.0)
    assert s["heading_change_sd_deg"] == pytest.approx(np.std([30, -50, -10, 170], ddof=1))
    assert s["heading_change_counts"] == [1, 1, 1, 0, 0, 0, 0, 0, 1]
    assert s["encounter_survival"]["censored"] == 1
    rows = meet.by_approach(pairs)
    assert [r["n_touched"] for r in rows] == [1, 1, 0, 0, 0, 1]        # 180 falls in the last bin
    assert rows[0]["heading_change_abs_deg"] == pytest.approx(40.0)
    assert rows[0]["heading_change_sd_deg"] == pytest.approx(np.std([30, -50], ddof=1))
    assert rows[1]["heading_change_abs_deg"] is None and rows[1]["contact_time_s"] == pytest.approx(0.3)
    assert rows[5]["contact_time_s"] == pytest.approx(0.2) and rows[5]["approach_from_deg"] == 150
    assert rows[2]["contact_time_s"] is None
    assert [r["approach_to_deg"] for r in meet.by_approach(pairs, edges=(0, 90, 180))] == [90, 180]
    assert [r["n_touched"] for r in meet.by_approach(pairs, edges=(0, 45, 90))] == [1, 1]
    nobody = meet.summary([{"touched": False}])
    assert nobody["separated_fraction"] is None and nobody["heading_change_sd_deg"] is None
    assert nobody["heading_change_counts"] == [0] * 9

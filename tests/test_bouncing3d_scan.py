"""The contact-model scan's criteria and choice rule on hand-made rows."""
import pytest

from bouncing3d.experiments.scan import criteria, choose


def rows(e, a, drift=(10, 20, 30, 40), up=0.0, cam=0.8, spread=0.7, perp=0.2):
    out = []
    for g, v in zip((2.0, 3.0, 4.0, 5.0), drift):
        out.append({"restitution": e, "roughness_slope_rad": a, "gamma": g,
                    "v_parallel_mm_s": v, "v_parallel_sem_mm_s": 0.5,
                    "v_rms_mm_s": 1.1 * v, "v_rms_sem_mm_s": 0.5,
                    "v_perpendicular_mm_s": 0.0, "v_perpendicular_sem_mm_s": 0.1,
                    "impacts_per_cycle_camera": cam, "impact_phase_spread": spread,
                    "perpendicular_spread": perp, "upright_fraction": up})
    return out


def test_each_criterion_fails_where_its_quantity_is_out_of_bounds():
    good = criteria(rows(0.8, 0.01), 0.8)
    assert all(good[k] for k in ("M", "P1", "P2", "P3", "P4", "P5"))
    assert not criteria(rows(0.7, 0.01), 0.7)["M"]
    c = criteria(rows(0.8, 0.01, drift=(10, 30, 20, 40)), 0.8)       # falls at Gamma 4
    assert not c["P2"] and c["P2_fails"] == [4.0]
    assert criteria(rows(0.8, 0.01, cam=1.3), 0.8)["P3_fails"] == [3.0, 4.0, 5.0]
    assert criteria(rows(0.8, 0.01, perp=0.01), 0.8)["P4_fails"] == [2.0]
    assert criteria(rows(0.8, 0.01, up=0.2), 0.8)["P5_fails"] == [2.0, 3.0, 4.0, 5.0]


def test_choice_takes_the_fewest_failing_points_among_material_values():
    scan = (rows(0.7, 0.01) + rows(0.8, 0.01, up=0.2) + rows(0.9, 0.01, drift=(10, 30, 20, 40))
            + rows(0.9, 0.03, drift=(10, 30, 20, 40)))
    best, table = choose(scan)
    assert (best["restitution"], best["roughness_slope_rad"]) == (0.9, 0.01)   # 1 point, not 4
    assert len(table) == 4
    with pytest.raises(ValueError, match="material"):
        choose(rows(0.6, 0.01))

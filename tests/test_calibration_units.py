"""SI <-> reduced units: the one conversion of the project."""
import math

import numpy as np
import pytest

from calibration.units import DIMENSIONS, ReducedUnits, UnitsError


def test_paper_rod_t0_and_speed_unit():
    u = ReducedUnits()
    assert u.time_s == pytest.approx(22.0e-3, abs=0.05e-3)
    assert u.scale("velocity") == pytest.approx(0.216, abs=5e-4)      # docs/reduced2d.md
    assert u.scale("force") == pytest.approx(2.2e-4 * 9.81)


@pytest.mark.parametrize("dim", sorted(DIMENSIONS))
def test_round_trip_every_dimension(dim):
    u = ReducedUnits(length_m=3.1e-3, mass_kg=1.7e-4, g_m_s2=9.79)
    x = np.array([1e-6, 0.37, 12.5])
    np.testing.assert_allclose(u.to_reduced(u.to_si(x, dim), dim), x, rtol=1e-14)
    np.testing.assert_allclose(u.to_si(u.to_reduced(x, dim), dim), x, rtol=1e-14)


def test_scales_follow_their_dimensions():
    u = ReducedUnits(length_m=2.0, mass_kg=3.0, g_m_s2=8.0)      # t0 = 0.5 s
    assert u.time_s == 0.5
    assert u.scale("velocity") == 4.0                            # 2 m / 0.5 s
    assert u.scale("force") == pytest.approx(3.0 * 8.0)          # m g
    assert u.scale("force_variance") == pytest.approx((3.0 * 8.0) ** 2)
    assert u.scale("friction") == 6.0                            # kg / s
    assert u.scale("torque_variance") == pytest.approx((3.0 * 8.0 * 2.0) ** 2)
    assert u.scale("diffusion") == 8.0


def test_a_drift_in_mm_per_s_to_reduced_and_back():
    u = ReducedUnits()
    v = u.to_reduced(13.5e-3, "velocity")
    assert v == pytest.approx(13.5e-3 / math.sqrt(4.76e-3 * 9.81))
    assert u.to_si(v, "velocity") == pytest.approx(13.5e-3, rel=1e-15)


def test_dict_round_trip_and_inconsistent_units():
    u = ReducedUnits()
    assert ReducedUnits.from_dict(u.to_dict()) == u
    bad = dict(u.to_dict(), time_s=0.03)
    with pytest.raises(UnitsError, match="time_s=0.03 is inconsistent"):
        ReducedUnits.from_dict(bad)
    with pytest.raises(UnitsError, match="force_N"):
        ReducedUnits.from_dict(dict(u.to_dict(), force_N=1.0))
    with pytest.raises(UnitsError, match="missing mass_kg"):
        ReducedUnits.from_dict({"length_m": 1.0, "g_m_s2": 9.81})


@pytest.mark.parametrize("kw", [{"length_m": 0.0}, {"mass_kg": -1.0}, {"g_m_s2": float("nan")},
                                {"length_m": "5"}])
def test_bad_units_name_the_parameter(kw):
    name = next(iter(kw))
    with pytest.raises(UnitsError, match=name):
        ReducedUnits(**kw)


def test_unknown_dimension():
    with pytest.raises(UnitsError, match="dimension must be one of"):
        ReducedUnits().scale("speed")

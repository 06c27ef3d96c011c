"""Angle between box velocity and box mean (polar) orientation (paper Fig. 4e)."""
import math

import numpy as np
import pytest

from reduced2d.analysis import VelocityOrientationAngle
from reduced2d.analysis.alignment import signed_angle
from reduced2d.analysis.velocity import BoxVelocityField

RADIUS = 20.0


def rods(rng, frames=4, n=1500, spread=0.6):
    """Rods in the container whose headings vary smoothly in space plus noise of width ``spread``."""
    pos = rng.uniform(-RADIUS, RADIUS, (frames, n, 2))
    theta = 0.2 * pos[..., 0] + rng.normal(0.0, spread, (frames, n))
    return pos, theta


def test_signed_angle_matches_atan2_loop_and_is_in_half_open_interval():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(200, 2)), rng.normal(size=(200, 2))
    naive = [math.remainder(math.atan2(q[1], q[0]) - math.atan2(p[1], p[0]), 2 * math.pi) for p, q in zip(a, b)]
    np.testing.assert_allclose(signed_angle(a, b), naive, atol=1e-12)
    assert signed_angle(np.array([1.0, 0.0]), np.array([-1.0, -0.0])) == pytest.approx(np.pi)
    assert signed_angle(np.array([1.0, -0.0]), np.array([-1.0, -0.0])) == np.pi   # atan2 gives -pi here


def test_velocities_along_the_rods_peak_at_zero():
    rng = np.random.default_rng(1)
    pos, theta = rods(rng)
    u = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    vel = rng.uniform(0.2, 1.0, theta.shape + (1,)) * u
    dist = VelocityOrientationAngle().compute(pos, vel, theta, RADIUS)
    assert dist.peak == pytest.approx(0.0, abs=1e-12)
    assert dist.mean_cos > 0.8
    assert np.all((dist.angles > -np.pi) & (dist.angles <= np.pi))
    assert np.sum(dist.pdf * np.diff(dist.edges)) == pytest.approx(1.0)
    assert len(dist.pdf) == 35
    # toward the heavy end: peak at +-pi
    back = VelocityOrientationAngle().compute(pos, -vel, theta, RADIUS)
    assert abs(back.peak) == pytest.approx(np.pi - np.pi / 35) and back.mean_cos < -0.8


def test_velocities_turned_counterclockwise_peak_at_plus_half_pi():
    rng = np.random.default_rng(2)
    pos, theta = rods(rng)
    vel = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    dist = VelocityOrientationAngle(bins=36).compute(pos, vel, theta, RADIUS)
    assert abs(dist.peak - np.pi / 2) <= np.pi / 36
    assert np.mean(np.sin(dist.angles)) > 0.8


def test_independent_velocities_give_a_flat_distribution():
    rng = np.random.default_rng(3)
    pos, theta = rods(rng)
    vel = rng.normal(size=pos.shape)
    dist = VelocityOrientationAngle(bins=8).compute(pos, vel, theta, RADIUS)
    assert abs(dist.mean_cos) < 5 / np.sqrt(2 * dist.angles.size)
    np.testing.assert_allclose(dist.pdf, 1 / (2 * np.pi), rtol=0.15)


def test_inputs_are_checked():
    pos = np.zeros((2, 3, 2))
    with pytest.raises(ValueError, match="theta is required"):
        VelocityOrientationAngle().compute(pos, pos, None, RADIUS)
    with pytest.raises(ValueError, match="bins"):
        VelocityOrientationAngle(bins=1)
    with pytest.raises(ValueError, match="theta"):
        VelocityOrientationAngle().compute(pos, pos, np.zeros((2, 2)), RADIUS)


def test_the_angles_are_those_of_the_box_field_with_its_box_count_and_centre():
    rng = np.random.default_rng(5)
    pos, theta = rods(rng, frames=3, n=600)
    pos += [4.0, -3.0]
    vel = rng.normal(size=pos.shape)
    dist = VelocityOrientationAngle(box=3.0, min_count=2, bins=9).compute(pos, vel, theta, RADIUS,
                                                                       center=(4.0, -3.0))
    field = BoxVelocityField(3.0, 2).compute(pos, vel, RADIUS, theta, (4.0, -3.0))
    v, m = field.velocity.reshape(-1, 2), field.orientation.reshape(-1, 2)
    use = np.isfinite(v).all(axis=1) & (np.abs(v).sum(axis=1) > 0) & (np.abs(m).sum(axis=1) > 0)
    np.testing.assert_array_equal(dist.angles, signed_angle(m[use], v[use]))
    np.testing.assert_allclose(dist.centres, -np.pi + (np.arange(9) + 0.5) * 2 * np.pi / 9)
    assert 100 < dist.angles.size < use.size        # boxes with fewer than 2 rods left out


def test_without_a_moving_box_the_distribution_is_nan():
    pos = np.random.default_rng(6).uniform(-5, 5, (2, 50, 2))
    dist = VelocityOrientationAngle(bins=5).compute(pos, np.zeros_like(pos), np.zeros((2, 50)), RADIUS)
    assert dist.angles.size == 0 and dist.pdf.shape == (5,) and np.isnan(dist.pdf).all()
    assert np.isnan(dist.mean_cos) and np.isnan(dist.peak)


def test_two_bins_are_allowed_and_a_refusal_names_bins():
    assert VelocityOrientationAngle(bins=2).bins == 2
    with pytest.raises(ValueError, match=r"^bins must be an integer >= 2"):
        VelocityOrientationAngle(bins=1)

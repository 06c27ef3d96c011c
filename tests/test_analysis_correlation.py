"""Velocity correlation C(r) = <v1 . v2> / <|v1||v2|> and its decay length (paper Fig. 4d)."""
import numpy as np
import pytest

from reduced2d.analysis import VelocityCorrelation
from reduced2d.analysis.correlation import contact_decay_length, decay_length


def naive_correlation(positions, velocities, edges):
    dot, mag, count = np.zeros(len(edges) - 1), np.zeros(len(edges) - 1), np.zeros(len(edges) - 1, int)
    for pos, vel in zip(positions, velocities):
        for i in range(len(pos)):
            for j in range(i + 1, len(pos)):
                r = np.hypot(*(pos[i] - pos[j]))
                k = np.searchsorted(edges, r, side="right") - 1
                if 0 <= k < len(edges) - 1:
                    dot[k] += vel[i] @ vel[j]
                    mag[k] += np.hypot(*vel[i]) * np.hypot(*vel[j])
                    count[k] += 1
    return dot / mag, count


@pytest.mark.parametrize("edges", [[0.5, 1.0, 2.0, 4.0, 7.0], np.arange(0.0, 9.0)])   # any bins; bins of 1 d from 0
def test_matches_a_brute_force_double_loop(edges):
    rng = np.random.default_rng(0)
    pos, vel = rng.uniform(-8, 8, (3, 70, 2)), rng.normal(size=(3, 70, 2)) + [0.5, 0.0]
    edges = np.asarray(edges)
    corr = VelocityCorrelation(edges).compute(pos, vel)
    c, count = naive_correlation(pos, vel, edges)
    np.testing.assert_array_equal(corr.pairs, count)
    np.testing.assert_allclose(corr.C, c, rtol=1e-10)


def test_uniform_flow_gives_one_at_all_separations():
    rng = np.random.default_rng(1)
    pos = rng.uniform(-20, 20, (4, 400, 2))
    speeds = rng.uniform(0.5, 2.0, (4, 400, 1))
    corr = VelocityCorrelation().compute(pos, speeds * [np.cos(1.0), np.sin(1.0)])
    np.testing.assert_allclose(corr.C, 1.0)
    assert np.all(corr.pairs > 0)
    assert np.isnan(corr.decay_length)


def test_independent_velocities_give_zero_within_statistical_error():
    rng = np.random.default_rng(2)
    pos, vel = rng.uniform(-20, 20, (10, 400, 2)), rng.normal(size=(10, 400, 2))
    corr = VelocityCorrelation().compute(pos, vel)
    # per pair v1.v2 / <|v1||v2|> has std ~ 1/sqrt(2) * 4/pi; pairs share rods, so allow 5 sigma
    assert np.all(np.abs(corr.C) < 5 * np.sqrt(0.8 / corr.pairs) + 0.02)
    assert corr.decay_length < corr.centres[0]


def test_decay_length_of_an_exponential():
    r = np.arange(0.5, 30.0, 0.5)
    assert decay_length(r, np.exp(-r / 4.0)) == pytest.approx(4.0, rel=0.01)
    assert decay_length(r, np.where(r < 6, np.nan, 0.1)) == pytest.approx(6.0 * (1 - np.exp(-1)) / 0.9)
    assert np.isnan(decay_length(r, np.ones_like(r)))


def test_contact_decay_length_ignores_overlapping_separations():
    """C = 0.6 exp(-(r - 1.5)/3) beyond contact, junk below 1 d: falls to 1/e of C(1.5) at 4.5."""
    r = np.arange(0.5, 30.0, 0.25)
    c = np.where(r < 1.0, 0.05, 0.6 * np.exp(-(r - 1.5) / 3.0))
    assert decay_length(r, c) < 1.0
    assert contact_decay_length(r, c, contact=1.5) == pytest.approx(4.5, rel=0.01)
    assert contact_decay_length(r, c) == pytest.approx(4.5 - 0.5, rel=0.01)   # starts at r = 1.0
    assert np.isnan(contact_decay_length(r, np.where(r < 1.0, 0.5, -0.1)))
    assert np.isnan(contact_decay_length(r, c, contact=40.0))


def test_correlated_field_has_decay_length_of_its_wavelength():
    """Unit velocities turning along x, v = (cos k x, sin k x), at uniform positions:
    v1 . v2 = cos(k dx), so C(r) = J0(k r), first below 1/e at k r = 1.66."""
    from scipy.optimize import brentq
    from scipy.special import j0
    rng = np.random.default_rng(3)
    k = 0.4
    pos = rng.uniform(-25, 25, (6, 1500, 2))
    vel = np.stack([np.cos(k * pos[..., 0]), np.sin(k * pos[..., 0])], axis=-1)
    corr = VelocityCorrelation(np.arange(0, 12.5, 0.5)).compute(pos, vel)
    # bins of width 0.5 average J0 over r^1 weights; compare at the centres
    np.testing.assert_allclose(corr.C, j0(k * corr.centres), atol=0.02)
    r_star = brentq(lambda r: j0(k * r) - np.exp(-1), 1.0, 6.0)
    assert corr.decay_length == pytest.approx(r_star, rel=0.05)


def test_inputs_are_checked():
    with pytest.raises(ValueError, match="edges"):
        VelocityCorrelation(edges=[1.0])
    with pytest.raises(ValueError, match="velocities"):
        VelocityCorrelation().compute(np.zeros((2, 5, 2)), np.zeros((2, 5)))
    with pytest.raises(RuntimeError, match="compute"):
        VelocityCorrelation().C


def test_a_pair_on_an_edge_falls_in_the_bin_above_and_the_last_edge_is_outside():
    edges = np.array([0.0, 1.0, 2.0, 3.0])
    pos = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 3.0], [10.0, 0.0]]])   # separations 2, 3, sqrt(13), ...
    vel = np.array([[[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]])
    corr = VelocityCorrelation(edges=edges).compute(pos, vel)
    assert corr.pairs.tolist() == [0, 0, 1]
    assert np.isnan(corr.C[:2]).all() and corr.C[2] == pytest.approx(1.0)
    assert corr.pairs.dtype.kind == "i"


def test_the_contact_decay_length_starts_at_the_contact_it_is_given():
    rng = np.random.default_rng(4)
    pos = rng.uniform(0, 30, (3, 600, 2))
    wave = np.stack([np.cos(pos[..., 0] / 3.0), np.sin(pos[..., 0] / 3.0)], -1)
    corr = VelocityCorrelation(edges=np.arange(0.0, 15.0, 0.5), contact=3.0).compute(pos, wave)
    assert corr.contact_decay_length == pytest.approx(contact_decay_length(corr.centres, corr.C, 3.0))
    assert corr.contact_decay_length != pytest.approx(contact_decay_length(corr.centres, corr.C, 1.0))
    assert np.isnan(contact_decay_length(np.array([1.0, 2.0]), np.array([0.0, -0.5])))   # C(r_c) = 0
    VelocityCorrelation(contact=0.0)
    for bad in (-0.1, float("inf"), float("nan")):
        with pytest.raises(ValueError, match=r"^contact must be a finite separation >= 0"):
            VelocityCorrelation(contact=bad)


def test_zero_speeds_leave_a_bin_undefined_and_the_default_bins_are_one_d_to_twenty():
    pos = np.array([[[0.0, 0.0], [0.5, 0.0], [5.2, 0.0]]])
    vel = np.array([[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]])
    corr = VelocityCorrelation().compute(pos, vel)
    np.testing.assert_array_equal(corr.edges, np.arange(21.0))
    assert corr.pairs[0] == 1 and np.isnan(corr.C[0]) and corr.pairs[4] == 1 and corr.pairs[5] == 1

"""Number fluctuations Delta n(n) and their log-log slope (paper Fig. 3a) on point processes with known slope."""
import numpy as np
import pytest

from reduced2d.analysis import REFERENCE_SLOPES, NumberFluctuations
from reduced2d.analysis.fluctuations import circle_counts

RADIUS, HALF_SIDE, DENSITY = 30.0, 30.0, 0.3
FAR = 1.0e6  # where padding points go: outside every circle


def padded(frames_of_points):
    """Stack point sets of different sizes into (frames, N_max, 2), padding with far-away points."""
    n = max(len(p) for p in frames_of_points)
    out = np.full((len(frames_of_points), n, 2), FAR)
    for f, p in enumerate(frames_of_points):
        out[f, :len(p)] = p
    return out


def poisson_frames(rng, frames):
    """Independent frames of a Poisson process of intensity DENSITY on a square covering the circles."""
    counts = rng.poisson(DENSITY * (2 * HALF_SIDE) ** 2, frames)
    return padded([rng.uniform(-HALF_SIDE, HALF_SIDE, (k, 2)) for k in counts])


def thomas_frames(rng, frames, children=10, sigma=4.0):
    """Independent frames of a Thomas cluster process (Poisson parents, Gaussian clusters) of intensity DENSITY."""
    reach = HALF_SIDE + 3 * sigma
    out = []
    for _ in range(frames):
        parents = rng.uniform(-reach, reach, (rng.poisson(DENSITY / children * (2 * reach) ** 2), 2))
        k = rng.poisson(children, len(parents))
        out.append(np.repeat(parents, k, axis=0) + rng.normal(0.0, sigma, (k.sum(), 2)))
    return padded(out)


def test_circle_counts_match_a_double_loop():
    rng = np.random.default_rng(0)
    pos = rng.uniform(-10, 10, (4, 50, 2))
    radii = np.array([1.0, 2.5, 5.0, 9.0])
    naive = np.array([[sum(np.hypot(*(p - [1.0, -0.5])) < r for p in frame) for r in radii] for frame in pos])
    np.testing.assert_array_equal(circle_counts(pos, radii, np.array([1.0, -0.5])), naive)


def test_poisson_points_give_slope_one_half_within_error():
    nf = NumberFluctuations().compute(poisson_frames(np.random.default_rng(1), 600), RADIUS)
    assert 0 < nf.slope_error < 0.03
    assert abs(nf.slope - REFERENCE_SLOPES["sqrt_n"]) < 3 * nf.slope_error
    # Poisson: mean = density * area, variance = mean
    area = np.pi * (nf.radii * RADIUS) ** 2
    np.testing.assert_allclose(nf.mean, DENSITY * area, rtol=0.05)
    np.testing.assert_allclose(nf.std[nf.fitted] ** 2, nf.mean[nf.fitted], rtol=0.25)
    assert nf.fitted.all()
    assert np.exp(nf.intercept) == pytest.approx(1.0, rel=0.15)


def test_block_jackknife_error_matches_the_spread_over_realisations():
    rng = np.random.default_rng(2)
    fits = np.array([(f.slope, f.slope_error) for f in
                     (NumberFluctuations().compute(poisson_frames(rng, 300), RADIUS) for _ in range(16))])
    spread, typical_error = fits[:, 0].std(ddof=1), fits[:, 1].mean()
    assert 0.5 * spread < typical_error < 2.0 * spread


def test_clustered_process_gives_a_larger_slope():
    nf = NumberFluctuations().compute(thomas_frames(np.random.default_rng(3), 400), RADIUS)
    assert nf.slope - REFERENCE_SLOPES["sqrt_n"] > 5 * nf.slope_error
    assert nf.slope > REFERENCE_SLOPES["toner_tu"]


def test_too_few_usable_circles_gives_nan_and_inputs_are_checked():
    rng = np.random.default_rng(4)
    sparse = rng.uniform(-30, 30, (40, 3, 2))
    nf = NumberFluctuations(radii=[0.05, 0.1], min_mean=5.0).compute(sparse, RADIUS)
    assert not nf.fitted.any() and np.isnan(nf.slope) and np.isnan(nf.slope_error)
    with pytest.raises(ValueError, match="frames"):
        NumberFluctuations(n_blocks=10).compute(sparse[:10], RADIUS)
    with pytest.raises(ValueError, match="radii"):
        NumberFluctuations(radii=[0.5, 1.5])
    with pytest.raises(ValueError, match="radii"):
        NumberFluctuations(radii=[0.0, 0.5])
    with pytest.raises(ValueError, match="n_blocks"):
        NumberFluctuations(n_blocks=1)
    with pytest.raises(ValueError, match="radius"):
        NumberFluctuations().compute(sparse, 0.0)
    with pytest.raises(ValueError, match="positions"):
        NumberFluctuations().compute(np.full((40, 3, 2), np.nan), RADIUS)


def test_circle_with_spread_in_one_block_only_is_left_out_without_warnings():
    """A small circle whose count changes in a single block has Delta n = 0 once that block is
    left out; it must not enter the fit (log 0), and the fit must raise no warning."""
    import warnings
    frames = poisson_frames(np.random.default_rng(5), 100)
    frames[:, :, :] = np.where(np.hypot(frames[..., :1], frames[..., 1:]) < 2.0, 3.0 * RADIUS, frames)
    frames[3, 0] = [0.1, 0.0]          # one rod at the centre in one frame only
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        nf = NumberFluctuations(min_mean=0.001).compute(frames, RADIUS)
    assert not nf.fitted[0] and nf.std[0] > 0
    assert np.isfinite(nf.slope) and np.isfinite(nf.slope_error)


def test_an_off_centre_container_gives_the_brute_force_counts_spread_and_jackknife():
    rng = np.random.default_rng(8)
    center, radius, blocks = np.array([5.0, -2.0]), 20.0, 4
    pos = center + rng.uniform(-20, 20, (12, 300, 2))
    pos[:, 0] = center + [0.0, 0.3 * radius]      # exactly on the circle of radius 0.3 R: outside
    radii = np.array([0.1, 0.2, 0.3, 0.5])
    fluct = NumberFluctuations(radii=radii, n_blocks=blocks).compute(pos, radius, center)
    counts = np.array([[np.sum(np.hypot(*(f - center).T) < r * radius) for r in radii] for f in pos])
    np.testing.assert_array_equal(fluct.mean, counts.mean(axis=0))
    np.testing.assert_allclose(fluct.std, counts.std(axis=0, ddof=1), rtol=1e-12)

    def slope(c):
        return np.polyfit(np.log(c.mean(axis=0)), np.log(c.std(axis=0, ddof=1)), 1)[0]
    parts = [slope(np.delete(counts, b, axis=0)) for b in np.array_split(np.arange(12), blocks)]
    jackknife = np.sqrt((blocks - 1) / blocks * np.sum((np.array(parts) - np.mean(parts)) ** 2))
    assert fluct.fitted.all()
    assert fluct.slope == pytest.approx(slope(counts), rel=1e-12)
    assert fluct.slope_error == pytest.approx(jackknife, rel=1e-12)


def test_the_smallest_allowed_blocks_and_frames_and_refusals_naming_their_parameter():
    pos = np.random.default_rng(9).uniform(-20, 20, (4, 400, 2))
    assert np.isfinite(NumberFluctuations(n_blocks=2).compute(pos, 20.0).slope)
    for kwargs, name in (({"n_blocks": 1}, "n_blocks"), ({"min_mean": 0.0}, "min_mean"),
                         ({"radii": [0.5, 1.5]}, "radii")):
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            NumberFluctuations(**kwargs)
    with pytest.raises(ValueError, match=r"at least 2 \* n_blocks = 6 frames, got 4$"):
        NumberFluctuations(n_blocks=3).compute(pos, 20.0)
    for args, name in (((pos, 0.0), "radius"), ((pos, 20.0, (0.0,)), "center"),
                       ((pos[..., 0], 20.0), "positions")):
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            NumberFluctuations(n_blocks=2).compute(*args)

"""Local nematic order Q = <cos 2 Theta> with the nearest neighbour (paper Fig. 3b,c)."""
import numpy as np
import pytest

from reduced2d.analysis import NearestNeighbourOrder
from reduced2d.analysis.order import nearest_neighbours


def random_positions(rng, frames, n, half_side=20.0):
    return rng.uniform(-half_side, half_side, (frames, n, 2))


def naive_q(positions, theta):
    total, count = 0.0, 0
    for pos, th in zip(positions, theta):
        for i in range(len(pos)):
            dist = [np.inf if j == i else np.hypot(*(pos[i] - pos[j])) for j in range(len(pos))]
            total += np.cos(2 * (th[i] - th[int(np.argmin(dist))]))
            count += 1
    return total / count


def test_matches_a_brute_force_double_loop():
    rng = np.random.default_rng(0)
    pos, theta = random_positions(rng, 3, 60), rng.uniform(-np.pi, np.pi, (3, 60))
    assert NearestNeighbourOrder().compute(pos, theta).Q == pytest.approx(naive_q(pos, theta), abs=1e-12)


def test_aligned_and_antiparallel_rods_give_one():
    rng = np.random.default_rng(1)
    pos = random_positions(rng, 5, 200)
    assert NearestNeighbourOrder().compute(pos, np.full((5, 200), 0.3)).Q == pytest.approx(1.0)
    polar_flips = 0.3 + np.pi * rng.integers(0, 2, (5, 200))
    order = NearestNeighbourOrder().compute(pos, polar_flips)
    assert order.Q == pytest.approx(1.0)
    np.testing.assert_allclose(order.per_frame, 1.0)


def test_independent_headings_give_zero_within_statistical_error():
    rng = np.random.default_rng(2)
    frames, n = 20, 500
    q = NearestNeighbourOrder().compute(random_positions(rng, frames, n),
                                        rng.uniform(-np.pi, np.pi, (frames, n))).Q
    # var cos 2 Theta = 1/2 per rod; mutual nearest pairs count twice, so allow a factor 2 in variance
    assert abs(q) < 4 * np.sqrt(1.0 / (frames * n))


def test_perpendicular_neighbours_on_a_checkerboard_give_minus_one():
    i, j = np.meshgrid(np.arange(12), np.arange(12), indexing="ij")
    pos = 1.5 * np.column_stack([i.ravel(), j.ravel()]).astype(float)
    theta = np.where((i + j).ravel() % 2 == 0, 0.0, np.pi / 2)
    assert NearestNeighbourOrder().compute(pos, theta).Q == pytest.approx(-1.0)


def test_coincident_rods_are_each_others_neighbour():
    pos = np.array([[0.0, 0.0], [0.0, 0.0], [5.0, 0.0], [5.0, 0.0]])
    np.testing.assert_array_equal(nearest_neighbours(pos), [1, 0, 3, 2])


def test_inputs_are_checked():
    with pytest.raises(ValueError, match="at least 2 rods"):
        NearestNeighbourOrder().compute(np.zeros((3, 1, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match="theta"):
        NearestNeighbourOrder().compute(np.zeros((3, 4, 2)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="positions"):
        NearestNeighbourOrder().compute(np.zeros((3, 4)), np.zeros((3, 4)))
    with pytest.raises(RuntimeError, match="compute"):
        NearestNeighbourOrder().Q


def test_inside_averages_only_the_rods_within_the_distance_but_pairs_them_with_any_rod():
    rng = np.random.default_rng(4)
    pos, theta = random_positions(rng, 4, 80, half_side=10.0), rng.uniform(-np.pi, np.pi, (4, 80))
    pos[:, 0] = [3.0, 4.0]                       # exactly at |r| = 5: not inside (strict)
    order = NearestNeighbourOrder().compute(pos, theta, inside=5.0)
    for p, t, q in zip(pos, theta, order.per_frame):
        nn = nearest_neighbours(p)
        keep = np.hypot(p[:, 0], p[:, 1]) < 5.0
        assert not keep[0]
        assert q == pytest.approx(np.cos(2 * (t - t[nn]))[keep].mean(), abs=1e-12)
    assert order.Q == pytest.approx(order.per_frame.mean(), abs=1e-12)
    assert order.Q != pytest.approx(NearestNeighbourOrder().compute(pos, theta).Q, abs=1e-3)


def test_a_frame_without_rods_inside_is_nan_and_left_out_of_q():
    pos = np.array([[[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]],      # two rods inside 2 d
                    [[8.0, 0.0], [9.0, 0.0], [0.0, 9.0]]])     # none inside
    theta = np.array([[0.0, 0.0, 1.0], [0.0, 0.5, 1.0]])
    order = NearestNeighbourOrder().compute(pos, theta, inside=2.0)
    assert order.per_frame[0] == pytest.approx(1.0) and np.isnan(order.per_frame[1])
    assert order.Q == pytest.approx(1.0)
    none_inside = NearestNeighbourOrder().compute(pos[1:], theta[1:], inside=2.0)
    assert np.isnan(none_inside.Q) and np.isnan(none_inside.per_frame).all()


def test_two_rods_are_enough_and_the_refusals_name_their_parameter():
    q = NearestNeighbourOrder().compute(np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([0.0, np.pi / 2])).Q
    assert q == pytest.approx(-1.0)
    with pytest.raises(ValueError, match="got 1$"):
        NearestNeighbourOrder().compute(np.zeros((3, 1, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r"\bpositions\b"):
        NearestNeighbourOrder().compute(np.zeros((3, 4)), np.zeros((3, 4)))
    for bad in (0.0, -1.0):
        with pytest.raises(ValueError, match=r"^inside\b"):
            NearestNeighbourOrder().compute(np.zeros((4, 2)), np.zeros(4), inside=bad)

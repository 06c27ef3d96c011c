"""rods_common.placement: the exact segment distance and rectangle overlap against brute force,
and the random placements it makes (inside the wall, apart, seeded)."""
import numpy as np
import pytest

from rods_common.placement import random_rods, rectangles_overlap, segment_distances


def _rng():
    return np.random.default_rng(11)


def test_segment_distances_against_sampled_points():
    """Against the least distance from 801 points along each segment to the other one (the
    distance of a point to a segment: its projection clamped to the segment)."""
    rng = _rng()
    s = np.linspace(-1, 1, 801)

    def from_points(points, c, v, half):
        t = np.clip((points - c) @ v, -half, half)
        return np.min(np.linalg.norm(points - (c + t[:, None] * v), axis=1))
    for _ in range(200):
        p, q = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, (1, 2))
        a, b = rng.uniform(0, 2 * np.pi, 2)
        u, w = np.array([np.cos(a), np.sin(a)]), np.array([[np.cos(b), np.sin(b)]])
        h, k = rng.uniform(0.1, 1.5), rng.uniform(0.1, 1.5)
        brute = min(from_points(p + (h * s)[:, None] * u, q[0], w[0], k),
                    from_points(q[0] + (k * s)[:, None] * w[0], p, u, h))
        got = segment_distances(p, u, h, q, w, k)[0]
        assert got <= brute + 1e-12 and brute - got < 3e-3 * (h + k)


def test_rectangle_overlap_against_sampled_points():
    rng = _rng()
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, 41), np.linspace(-1, 1, 41)), -1).reshape(-1, 2)
    agree = 0
    for _ in range(300):
        p, q = rng.uniform(-1.5, 1.5, 2), rng.uniform(-1.5, 1.5, (1, 2))
        a, b = rng.uniform(0, 2 * np.pi, 2)
        u, w = np.array([np.cos(a), np.sin(a)]), np.array([[np.cos(b), np.sin(b)]])
        half_a, half_b = 1.0, 0.5
        n = np.array([-u[1], u[0]])
        points = p + grid[:, :1] * half_a * u + grid[:, 1:] * half_b * n      # points of rectangle 1
        d = points - q[0]
        wn = np.array([-w[0, 1], w[0, 0]])
        inside = (np.abs(d @ w[0]) <= half_a) & (np.abs(d @ wn) <= half_b)
        got = bool(rectangles_overlap(p, u, half_a, half_b, q, w)[0])
        if inside.any():
            assert got
        agree += got == inside.any()
    assert agree >= 290          # the sampled points miss only slivers


@pytest.mark.heavy
def test_random_rods_are_inside_apart_and_seeded():
    for shape in ("capsule", "cylinder"):
        pos, theta = random_rods(150, 15.0, 2.0, np.random.default_rng(3), shape=shape, clearance=0.02)
        again = random_rods(150, 15.0, 2.0, np.random.default_rng(3), shape=shape, clearance=0.02)
        assert np.array_equal(pos, again[0]) and np.array_equal(theta, again[1])
        u = np.stack([np.cos(theta), np.sin(theta)], -1)
        if shape == "capsule":
            reach = np.maximum(np.linalg.norm(pos + 0.5 * u, axis=1), np.linalg.norm(pos - 0.5 * u, axis=1)) + 0.5
            for i in range(150):
                others = np.delete(np.arange(150), i)
                assert segment_distances(pos[i], u[i], 0.5, pos[others], u[others], 0.5).min() >= 1.02 - 1e-9
        else:
            n = np.stack([-u[:, 1], u[:, 0]], -1)
            corners = [pos + sa * 1.0 * u + sb * 0.5 * n for sa in (-1, 1) for sb in (-1, 1)]
            reach = np.max([np.linalg.norm(c, axis=1) for c in corners], axis=0)
            for i in range(150):
                others = np.delete(np.arange(150), i)
                assert not rectangles_overlap(pos[i], u[i], 1.0, 0.5, pos[others], u[others], 0.02).any()
        assert reach.max() <= 15.0 + 1e-9
    with pytest.raises(ValueError, match="fit"):
        random_rods(2000, 10.0, 2.0, np.random.default_rng(0), max_tries=2000)

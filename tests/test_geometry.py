"""Closest points of two segments against brute-force sampling."""
import numpy as np
import pytest

from reduced2d.kernels.geometry import closest_points


def _segment(c, angle, h, s):
    u = np.array([np.cos(angle), np.sin(angle)])
    return c + np.multiply.outer(s, u)


def _brute_distance(a, ua, h1, b, ub, h2, samples=2001):
    s = np.linspace(-h1, h1, samples)
    t = np.linspace(-h2, h2, samples)
    pa = _segment(a, ua, h1, s)
    pb = _segment(b, ub, h2, t)
    # exact distance from each sampled point of one segment to the other segment, both ways
    def point_to_segment(p, c, ang, h):
        u = np.array([np.cos(ang), np.sin(ang)])
        proj = np.clip((p - c) @ u, -h, h)
        return np.linalg.norm(p - (c + np.multiply.outer(proj, u)), axis=1)
    return min(point_to_segment(pa, b, ub, h2).min(), point_to_segment(pb, a, ua, h1).min())


def _kernel_distance(a, ua, h1, b, ub, h2):
    s, t = closest_points(a[0], a[1], np.cos(ua), np.sin(ua), h1, b[0], b[1], np.cos(ub), np.sin(ub), h2)
    assert -h1 - 1e-12 <= s <= h1 + 1e-12 and -h2 - 1e-12 <= t <= h2 + 1e-12
    pa = _segment(a, ua, h1, s)
    pb = _segment(b, ub, h2, t)
    return np.linalg.norm(pa - pb), s, t


def _cases():
    rng = np.random.default_rng(7)
    cases = []
    for _ in range(300):  # random
        cases.append((rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0, 1.5),
                      rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0, 1.5)))
    for k in range(60):  # parallel and antiparallel, side by side and staggered
        ang = rng.uniform(-np.pi, np.pi)
        off = rng.uniform(-3, 3) * np.array([np.cos(ang), np.sin(ang)]) + rng.uniform(-1, 1) * np.array([-np.sin(ang), np.cos(ang)])
        cases.append((np.zeros(2), ang, 0.5, off, ang + (np.pi if k % 2 else 0.0), rng.uniform(0.1, 1.0)))
    for _ in range(30):  # collinear, overlapping or apart
        ang = rng.uniform(-np.pi, np.pi)
        off = rng.uniform(-3, 3) * np.array([np.cos(ang), np.sin(ang)])
        cases.append((np.zeros(2), ang, 0.5, off, ang, 0.5))
    for _ in range(30):  # crossing: centres close, axes at an angle
        cases.append((np.zeros(2), 0.0, 0.5, rng.uniform(-0.2, 0.2, 2), rng.uniform(0.3, 2.8), 0.5))
    # touching end to end and end to side; zero-length cores (discs)
    cases.append((np.zeros(2), 0.0, 0.5, np.array([1.0, 0.0]), 0.0, 0.5))
    cases.append((np.zeros(2), 0.0, 0.5, np.array([0.5, 0.5]), np.pi / 2, 0.0))
    cases.append((np.zeros(2), 0.0, 0.0, np.array([0.3, 0.4]), 1.0, 0.0))
    return cases


@pytest.mark.parametrize("case", _cases())
def test_distance_matches_brute_force(case):
    a, ua, h1, b, ub, h2 = case
    dist, _, _ = _kernel_distance(a, ua, h1, b, ub, h2)
    brute = _brute_distance(a, ua, h1, b, ub, h2)
    # the kernel's points are exact; sampling overestimates the minimum by at most one
    # sampling step (the distance to the other segment is 1-Lipschitz along a segment)
    step = 2 * max(h1, h2) / 2000
    assert dist <= brute + 1e-12
    assert brute - dist <= step + 1e-12


def test_parallel_side_by_side_contact_is_mid_overlap():
    # two parallel rods shifted along their axis: the contact sits mid-overlap
    s, t = closest_points(0.0, 0.0, 1.0, 0.0, 0.5, 0.4, 0.9, 1.0, 0.0, 0.5)
    assert s == pytest.approx(0.2) and t == pytest.approx(-0.2)

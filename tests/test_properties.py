"""Property-based tests (hypothesis) where the input space is large: segment geometry against
brute force and its symmetries, the command-line parsers and the trajectory round trip."""
import math
import string

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings, strategies as st

from reduced2d.kernels.geometry import PARALLEL_SIN2, closest_points
from rods_common.h5md import Trajectory
from rods_common.placement import segment_distances
from rods_common.ranges import parse_values
from rods_common.toml import load_tables

coord = st.floats(-5.0, 5.0, allow_nan=False)
angle = st.floats(0.0, 2 * math.pi, allow_nan=False)
half = st.floats(0.0, 3.0, allow_nan=False)
segment = st.tuples(coord, coord, angle, half)


def _points(seg, s):
    x, y, a, _ = seg
    return np.array([x, y]) + np.asarray(s)[..., None] * np.array([math.cos(a), math.sin(a)])


def _closest(a, b):
    """Distance between the closest points that closest_points gives for segments a and b."""
    s, t = closest_points(a[0], a[1], math.cos(a[2]), math.sin(a[2]), a[3],
                          b[0], b[1], math.cos(b[2]), math.sin(b[2]), b[3])
    assert -a[3] - 1e-12 <= s <= a[3] + 1e-12 and -b[3] - 1e-12 <= t <= b[3] + 1e-12
    return float(np.linalg.norm(_points(a, s) - _points(b, t)))


def _tolerance(a, b):
    """How far the kernel's distance may lie from the exact one: 1e-9, and for axes closer to
    parallel than PARALLEL_SIN2 (sin^2 of their angle), which the kernel takes as parallel (the
    middle of the overlap, no spurious torque), the overlap's length times that sine."""
    c = math.cos(a[2]) * math.cos(b[2]) + math.sin(a[2]) * math.sin(b[2])
    if 1.0 - c * c > PARALLEL_SIN2:              # as the kernel decides it
        return 1e-9
    return 1e-9 + 2 * min(a[3], b[3]) * math.sqrt(PARALLEL_SIN2)


def _to_segment(x, seg):
    """Exact distances of points x (M, 2) to the segment seg."""
    p0, p1 = _points(seg, -seg[3]), _points(seg, seg[3])
    d = p1 - p0
    t = np.clip((x - p0) @ d / max(d @ d, 1e-300), 0.0, 1.0)
    return np.linalg.norm(x - (p0 + t[:, None] * d), axis=1)


def _brute(a, b, n=401, rounds=6):
    """Least distance of the points of a to the segment b: the distance is convex along a, so
    a grid of n points refined ``rounds`` times about its best point closes in on it."""
    lo, hi = -a[3], a[3]
    best = np.inf
    for _ in range(rounds):
        s = np.linspace(lo, hi, n)
        d = _to_segment(_points(a, s), b)
        i = int(np.argmin(d))
        best = min(best, float(d[i]))
        step = (hi - lo) / (n - 1)
        lo, hi = max(-a[3], s[i] - step), min(a[3], s[i] + step)
    return best


@settings(max_examples=150, deadline=None)
@given(segment, segment)
@example((0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 1.192092896e-07, 1.0))   # taken as parallel by the kernel
def test_closest_points_are_the_closest_by_brute_force(a, b):
    """The brute force lies at or above the true least distance (within the kernel's tolerance
    for nearly parallel axes) and within 1e-9 of it."""
    exact = _closest(a, b)
    brute = _brute(a, b)
    assert exact <= brute + _tolerance(a, b)
    assert brute - exact < 1e-9


@settings(max_examples=150, deadline=None)
@given(segment, segment)
def test_closest_distance_does_not_depend_on_the_order_of_the_rods(a, b):
    assert _closest(a, b) == pytest.approx(_closest(b, a), abs=_tolerance(a, b))


@settings(max_examples=150, deadline=None)
@given(segment, segment, angle, coord, coord)
def test_closest_distance_is_unchanged_by_a_rigid_motion(a, b, phi, dx, dy):
    c, s = math.cos(phi), math.sin(phi)

    def moved(seg):
        x, y, ang, h = seg
        return (c * x - s * y + dx, s * x + c * y + dy, ang + phi, h)
    assert _closest(moved(a), moved(b)) == pytest.approx(_closest(a, b), abs=1e-8 + _tolerance(a, b))


@settings(max_examples=100, deadline=None)
@given(segment, half, st.lists(st.tuples(coord, coord, angle), min_size=1, max_size=5))
@example((0.0, 1.0, 0.0, 1.0), 1.0, [(0.0, 0.0, 1.192092896e-07)])   # nearly parallel: 1 - 1.2e-7 apart
def test_the_placement_distances_agree_with_the_kernel(a, k, others):
    """rods_common.placement (numpy, for placing rods) and the kernel's closest points (numba,
    for forces) are two codes of one distance."""
    p, u = np.array(a[:2]), np.array([math.cos(a[2]), math.sin(a[2])])
    q = np.array([o[:2] for o in others])
    w = np.array([[math.cos(o[2]), math.sin(o[2])] for o in others])
    got = segment_distances(p, u, a[3], q, w, k)
    for d, o in zip(got, others):
        assert abs(d - _closest(a, (*o, k))) <= _tolerance(a, (*o, k))


@given(st.text(alphabet=string.digits + ":,.-+eE infa", max_size=30))
def test_a_value_list_parses_or_fails_in_one_line(text):
    try:
        values = parse_values(text, "gammas", 0.0, 10.0)
    except ValueError as err:
        assert "gammas" in str(err) and "\n" not in str(err)
    else:
        assert 1 <= len(values) and all(0.0 <= v <= 10.0 for v in values)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200) | st.text(max_size=200).map(str.encode))
def test_a_config_file_loads_or_fails_in_one_line(tmp_path, data):
    path = tmp_path / "c.toml"
    path.write_bytes(data)
    try:
        tables = load_tables(path, ("rod", "engine", "run"))
    except ValueError as err:
        assert str(path) in str(err)
    else:
        assert set(tables) <= {"rod", "engine", "run"} and all(isinstance(v, dict) for v in tables.values())


frames = st.integers(1, 4).flatmap(lambda n: st.lists(
    st.tuples(st.integers(0, 10 ** 6), st.floats(0, 1e6, allow_nan=False),
              st.lists(st.floats(-1e3, 1e3, allow_nan=False, width=64), min_size=6 * n, max_size=6 * n)),
    min_size=1, max_size=4).map(lambda fs: (n, fs)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(frames)
def test_a_trajectory_reads_back_what_was_written(tmp_path, case):
    n, fs = case
    path = tmp_path / "t.h5"
    if path.exists():
        path.unlink()
    config = {"model": {"n_rods": n}, "run": {"seed": 7}}
    with Trajectory.create(path, n, config, 0.01) as t:
        for step, time, v in fs:
            v = np.asarray(v).reshape(n, 6)
            t.append(step, time, {"position": v[:, :2], "velocity": v[:, 2:4], "angle": v[:, 4],
                                  "angular_velocity": v[:, 5]})
    with Trajectory(path) as t:
        out = t.read()
    assert out["config"] == config
    np.testing.assert_array_equal(out["step"], [f[0] for f in fs])
    np.testing.assert_array_equal(out["time"], [f[1] for f in fs])
    v = np.asarray([f[2] for f in fs]).reshape(len(fs), n, 6)
    np.testing.assert_array_equal(out["position"], v[:, :, :2])
    np.testing.assert_array_equal(out["angular_velocity"], v[:, :, 5])


def test_a_frame_of_the_wrong_shape_is_refused_and_does_not_count(tmp_path):
    """A frame whose values do not fit the file's rods is refused naming the element, and the
    frames already written stay as they were."""
    n = 3
    frame = {"position": np.ones((n, 2)), "velocity": np.ones((n, 2)), "angle": np.ones(n),
             "angular_velocity": np.ones(n)}
    with Trajectory.create(tmp_path / "t.h5", n, {"model": {"n_rods": n}, "run": {"seed": 7}}, 0.01) as t:
        t.append(0, 0.0, frame)
        with pytest.raises(ValueError, match="velocity"):
            t.append(1, 0.01, {**frame, "velocity": np.ones((n + 1, 2))})
        assert t.frames == 1
        t.append(1, 0.01, {**frame, "angle": np.full(n, 2.0)})
        out = t.read()
    np.testing.assert_array_equal(out["step"], [0, 1])
    np.testing.assert_array_equal(out["angle"], [np.ones(n), np.full(n, 2.0)])

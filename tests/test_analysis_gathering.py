"""Gathering at the wall and leaving it (reduced2d.analysis.gathering), the bulk Q, the null
references (reproduction.nulls) and the shuffled null of the swirl measure, against known
values."""
import math

import numpy as np
import pytest

from reduced2d.analysis import NearestNeighbourOrder
from reduced2d.analysis import gathering
from reduced2d.analysis.measure import measure


def test_escapes_count_a_rod_once_per_visit_to_the_wall():
    #         frame: 0  1  2  3  4  5  6  7
    at_wall = np.array([[1, 0, 0, 0, 1, 0, 0, 0],      # escapes at 2, again at 6 after a new visit
                        [0, 0, 0, 0, 0, 0, 0, 0],      # never at the wall: in the centre, no escape
                        [1, 1, 0, 0, 0, 0, 0, 0]], bool).T
    centre = np.array([[0, 0, 1, 1, 0, 0, 1, 1],
                       [1, 1, 1, 1, 1, 1, 1, 1],
                       [0, 0, 0, 0, 0, 0, 0, 0]], bool).T
    assert gathering.escape_frames(at_wall, centre).tolist() == [2, 6]
    rate, blocks = gathering.escape_rate(at_wall, centre, 0.5, [np.arange(4), np.arange(4, 8)])
    assert rate == pytest.approx(2 / (3 * 3.5))
    assert blocks == pytest.approx([1 / (3 * 1.5), 1 / (3 * 1.5)])
    with pytest.raises(ValueError, match="frames, N"):
        gathering.escape_frames(at_wall[:, :2], centre)


def test_gather_time_of_an_exponential_rise_is_its_time_constant():
    t = np.arange(0.0, 2000.0, 2.0)
    tau = 300.0
    f = 0.4 - 0.34 * np.exp(-t / tau)
    assert gathering.gather_time(t, f, 0.4) == pytest.approx(tau, abs=12.0)   # smoothing: 10 frames
    assert gathering.gather_time(t, f, 0.4, smoothing=1) == pytest.approx(tau, abs=2.0)
    assert math.isnan(gathering.gather_time(t, f[::-1], 0.06))                # no rise
    err = gathering.gather_time_and_error(t, f, 0.4, 0.01)
    assert err["error"] > 0 and err["value"] == pytest.approx(tau, abs=12.0)


def test_flatness_is_zero_for_an_even_profile_and_reads_a_ring():
    assert gathering.flatness_of([2.0, 2.0, 2.0]) == 0.0
    assert gathering.flatness_of([1.0, 1.0, 4.0]) == pytest.approx(1.0)
    edges = gathering.flatness_edges(30.0, 2.0)
    assert np.diff(edges ** 2) == pytest.approx(np.full(6, (28 / 30) ** 2 / 6))
    rng = np.random.default_rng(1)
    r = 29.5 * np.sqrt(rng.random((20, 4000)))           # centres uniform to R - 1/2
    phi = rng.uniform(0, 2 * np.pi, r.shape)
    pos = np.stack([r * np.cos(phi), r * np.sin(phi)], -1)
    assert gathering.flatness(pos, rng.uniform(-np.pi, np.pi, r.shape), 30.0, 2.0) < 0.05
    ring = pos * (26.0 / np.maximum(r, 1e-9))[..., None]
    assert gathering.flatness(ring, np.zeros(r.shape), 30.0, 2.0) > 1.0


def test_bulk_order_counts_only_the_rods_inside():
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [20.0, 0.0], [21.0, 0.0]])
    theta = np.array([0.0, 0.0, 0.0, np.pi / 2])
    assert NearestNeighbourOrder().compute(pos, theta).Q == pytest.approx(0.0)
    assert NearestNeighbourOrder().compute(pos, theta, inside=5.0).Q == pytest.approx(1.0)
    assert math.isnan(NearestNeighbourOrder().compute(pos + 100.0, theta, inside=5.0).Q)


def test_the_wall_reference_of_uniform_disks_is_the_geometric_fraction():
    from reproduction.nulls import uniform_reference
    model = {"n_rods": 50, "radius": 30.0, "aspect_ratio": 1.0 + 1e-6}   # the model needs A_r > 1: the disk limit
    ref = uniform_reference(model, placements=64)["wall_fraction"]
    # centres uniform in r < R - 1/2; a disk is at the wall when its centre is at r >= R - 3/2
    geometric = 1.0 - ((30.0 - 1.5) / (30.0 - 0.5)) ** 2
    assert ref["error"] == pytest.approx(math.sqrt(geometric * (1 - geometric) / 50 / 64), rel=0.3)
    assert abs(ref["value"] - geometric) < 3 * ref["error"]


def test_the_fluctuation_slope_of_independent_points_is_one_half():
    from reproduction.nulls import uniform_reference
    # sparse rods: hard cores hardly matter; the slope is that of Poisson numbers
    ref = uniform_reference({"n_rods": 300, "radius": 60.0, "aspect_ratio": 2.0}, placements=64,
                            fluctuations=True)["fluctuation_slope"]
    assert abs(ref["value"] - 0.5) < max(3 * ref["error"], 0.05)


def _walkers(n=400, frames=200, radius=20.0, seed=0, drift=None):
    rng = np.random.default_rng(seed)
    r = (radius - 2.0) * np.sqrt(rng.random(n))
    phi = rng.uniform(0, 2 * np.pi, n)
    start = np.stack([r * np.cos(phi), r * np.sin(phi)], -1)
    steps = rng.normal(0, 0.05, (frames, n, 2))
    if drift is not None:
        steps = steps + drift(start)[None] * 0.05
    pos = start[None] + np.cumsum(steps, axis=0)
    out = np.hypot(pos[..., 0], pos[..., 1]) > radius - 1.5
    pos[out] *= ((radius - 1.5) / np.hypot(pos[out][:, 0], pos[out][:, 1]))[:, None]
    return pos, rng.uniform(-np.pi, np.pi, (frames, n)), np.arange(frames) * 1.0


def test_the_swirl_excess_over_its_shuffled_null_is_zero_for_random_velocities():
    pos, theta, t = _walkers()
    m = measure(pos, theta, t, 20.0, 2.0, from_time=0.0, tau=20.0, halves=False)
    assert m["swirl_coherence"]["value"] > 0.5                        # occupancy alone reads high
    assert abs(m["swirl_excess"]["value"]) < max(3 * m["swirl_excess"]["error"], 0.01)
    assert m["swirl_null"]["value"] == pytest.approx(m["swirl_coherence"]["value"], abs=0.02)
    # a rigid rotation: every box moves together, far above its null
    pos, theta, t = _walkers(drift=lambda p: np.stack([-p[:, 1], p[:, 0]], -1) / 5.0)
    m = measure(pos, theta, t, 20.0, 2.0, from_time=0.0, tau=20.0, halves=False)
    assert m["swirl_excess"]["value"] > 0.1 and m["swirl_excess"]["value"] > 5 * m["swirl_excess"]["error"]


def test_every_scalar_is_measured_on_both_halves_of_the_window():
    pos, theta, t = _walkers(frames=240)
    m = measure(pos, theta, t, 20.0, 2.0, from_time=40.0)
    scalars = [k for k, v in m.items() if isinstance(v, dict) and set(v) == {"value", "error"}]
    assert set(m["halves"]) >= set(scalars) - {"wall_aggregation", "rho_wall", "rho_centre"}
    first = measure(pos[40:140], theta[40:140], t[40:140], 20.0, 2.0, from_time=40.0, tau=m["window"]["tau"],
                    halves=False)
    assert m["halves"]["wall_fraction"][0]["value"] == pytest.approx(first["wall_fraction"]["value"])
    assert m["halves"]["Q"][0]["value"] == pytest.approx(first["Q"]["value"])


def test_a_3d_run_split_in_halves_keeps_its_frames_and_impacts():
    from bouncing3d.stats import split_run
    t = np.linspace(0.0, 10.0, 1001)
    run = {"t_s": t, "com_m": np.zeros((1001, 3)), "quat": np.tile([0, 0, 0, 1.0], (1001, 1)),
           "impact_t_s": np.array([1.0, 4.9, 5.1, 9.0]), "impact_phase_rad": np.arange(4.0),
           "impact_end": np.zeros(4), "impact_flight_s": np.ones(4), "liftoff_t_s": np.array([0.5, 6.0]),
           "gamma": 2.0}
    a, b = split_run(run)
    assert a["t_s"].size + b["t_s"].size == 1001 and a["t_s"][-1] < b["t_s"][0]
    assert a["impact_t_s"].tolist() == [1.0, 4.9] and b["impact_phase_rad"].tolist() == [2.0, 3.0]
    assert a["liftoff_t_s"].tolist() == [0.5] and b["gamma"] == 2.0


def test_the_gather_time_error_is_half_the_spread_of_the_times_at_the_plateau_moved_by_one_error():
    t = np.arange(0.0, 2000.0, 2.0)
    f = 0.4 - 0.34 * np.exp(-t / 300.0)
    low, high = (gathering.gather_time(t + 7.0, f, p) for p in (0.38, 0.42))
    result = gathering.gather_time_and_error(t + 7.0, f, 0.40, 0.02)   # times from the first frame
    assert result["value"] == gathering.gather_time(t, f, 0.40)
    assert result["error"] == pytest.approx(0.5 * (high - low)) and high - low > 20.0
    for missing in (None, float("nan")):
        alone = gathering.gather_time_and_error(t, f, 0.4, missing)
        assert math.isnan(alone["error"]) and alone["value"] == gathering.gather_time(t, f, 0.4)
    assert math.isnan(gathering.gather_time(t, f, float("nan")))
    assert math.isnan(gathering.gather_time(t, f, f[0]))                     # no rise to a plateau
    assert math.isnan(gathering.gather_time(t, np.minimum(f, 0.2), 0.4))     # the level never reached


def test_the_gather_level_is_one_minus_one_over_e_of_the_rise_from_the_first_frame():
    t = np.arange(10.0)
    step = np.where(t >= 4, 1.0, 0.0) * (1 - np.exp(-1.0)) + 0.1   # reaches the level at frame 4
    assert gathering.gather_time(t, step, 1.1, smoothing=1) == 4.0
    assert math.isnan(gathering.gather_time(t, step - 1e-9, 1.1, smoothing=1))
    # the rise is counted from the first frame, not the second
    rise = np.array([0.0, 0.5, 0.5, 0.7, 0.7, 1.0, 1.0, 1.0, 1.0, 1.0])      # 0.632 first at frame 3
    assert gathering.gather_time(t, rise, 1.0, smoothing=1) == 3.0
    # a running mean of 3 frames: the level is reached one frame later
    assert gathering.gather_time(t, step, 1.1, smoothing=3) == 5.0


def test_the_centre_is_strictly_inside_and_a_single_frame_has_no_rate():
    pos = np.array([[[0.0, 14.999], [15.0, 0.0], [9.0, 12.0]]])
    assert gathering.in_centre(pos, 30.0).tolist() == [[True, False, False]]
    assert gathering.in_centre(pos, 30.0, inner=0.51).tolist() == [[True, True, True]]
    rate, blocks = gathering.escape_rate(np.ones((1, 3), bool), np.ones((1, 3), bool), 1.0, [np.arange(1)])
    assert math.isnan(rate) and math.isnan(blocks[0])


def test_the_bulk_needs_a_radius_longer_than_a_rod_and_an_empty_bulk_has_no_flatness():
    with pytest.raises(ValueError, match="radius 2.0 d leaves no bulk for rods of length 2.0 d"):
        gathering.flatness_edges(2.0, 2.0)
    assert gathering.flatness_edges(3.0, 2.0)[-1] == pytest.approx(1 / 3)
    assert math.isnan(gathering.flatness_of([0.0, 0.0, 0.0]))


def test_masks_given_as_integers_count_as_booleans_and_no_frames_give_no_escapes():
    rng = np.random.default_rng(11)
    at_wall, centre = rng.random((40, 6)) < 0.3, rng.random((40, 6)) < 0.3
    expected = gathering.escape_frames(at_wall, centre)
    assert expected.size > 3
    np.testing.assert_array_equal(gathering.escape_frames(at_wall.astype(int), centre.astype(int)), expected)
    rate = gathering.escape_rate(at_wall.astype(int), centre.astype(int), 2.0)[0]
    assert rate == pytest.approx(expected.size / (6 * 39 * 2.0))
    none = gathering.escape_frames(np.zeros((0, 3), bool), np.zeros((0, 3), bool))
    assert none.size == 0 and none.dtype.kind == "i"


def test_flatness_of_small_areas_and_of_one_frame_as_of_a_stack_of_one():
    assert gathering.flatness_of([0.5, 0.5, 1.0]) == pytest.approx(0.5)
    rng = np.random.default_rng(12)
    pos, theta = rng.uniform(-12, 12, (300, 2)), rng.uniform(-np.pi, np.pi, 300)
    one = gathering.bulk_areas(pos, theta, 15.0, 3.0, annuli=4)
    np.testing.assert_array_equal(one, gathering.bulk_areas(pos[None], theta[None], 15.0, 3.0, annuli=4))
    assert one.shape == (4,)
    assert gathering.flatness(pos, theta, 15.0, 3.0, annuli=4) == gathering.flatness_of(one)
    from reduced2d.analysis.density import annulus_areas
    edges = gathering.flatness_edges(15.0, 3.0, 4) * 15.0
    np.testing.assert_array_equal(one, annulus_areas(pos[None], theta[None], edges, 3.0,
                                                     resolution=gathering.BULK_RESOLUTION))
    assert not np.allclose(one, annulus_areas(pos[None], theta[None], edges, 3.0))   # the finer grid

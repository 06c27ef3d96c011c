"""The one measurement of a trajectory, and the pieces it adds: the plateau start, the bounded
wall fraction, the box coherence, the window halves; and the combination over seeds."""
import json
import math

import numpy as np
import pytest

from reduced2d.analysis import (NearestNeighbourOrder, VelocityCorrelation, WallAggregation, WallFraction,
                                box_coherence, measure)
from reduced2d.analysis.measure import halves_differ, jsonable, velocity_blocks
from reduced2d.window import plateau_start
from reproduction.seeds import combine, combine_scalar


def swimmers(frames, rng, n=300, radius=20.0):
    """Rods moving along their axes (toward the light end) with slowly diffusing headings."""
    r, phi = (radius - 2) * np.sqrt(rng.random(n)), rng.uniform(0, 2 * np.pi, n)
    theta = rng.uniform(-np.pi, np.pi, n) + np.cumsum(rng.normal(0, 0.05, (frames, n)), axis=0)
    step = 0.05 * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi)]) + np.cumsum(step, axis=0), theta


def test_measure_is_strict_json_and_agrees_with_the_single_analyses():
    pos, theta = swimmers(60, np.random.default_rng(0))
    times = 0.1 * np.arange(60)
    out = measure(pos, theta, times, 20.0, 2.0, from_time=0.0, tau=0.5, short_tau=0.2)
    json.dumps(out, allow_nan=False)
    assert out["window"] == {"from_time": 0.0, "to_time": pytest.approx(5.9), "start": "given", "frames": 60,
                             "tau": pytest.approx(0.5), "short_tau": pytest.approx(0.2), "blocks": 5,
                             "velocity_blocks": 5}
    assert out["Q"]["value"] == pytest.approx(NearestNeighbourOrder().compute(pos, theta).Q)
    assert out["wall_aggregation"]["value"] == pytest.approx(WallAggregation().compute(pos, theta, 20.0, 2.0).ratio)
    blocks = np.array_split(np.arange(60), 5)
    ratios = [WallAggregation().compute(pos[b], theta[b], 20.0, 2.0).ratio for b in blocks]
    assert out["wall_aggregation"]["error"] == pytest.approx(np.std(ratios, ddof=1) / np.sqrt(5))
    assert out["wall_fraction"]["value"] == pytest.approx(WallFraction().compute(pos, theta, 20.0, 2.0).fraction)
    starts = np.arange(0, 55, 1)
    v = (pos[starts + 5] - pos[starts]) / 0.5
    c = VelocityCorrelation(np.arange(0.0, 31.0)).compute(0.5 * (pos[starts + 5] + pos[starts]), v)
    np.testing.assert_allclose(np.array(out["curves"]["C"]["C"], dtype=float), c.C)
    assert out["decay_length"]["value"] == pytest.approx(c.decay_length)
    assert out["velocity_orientation_peak"]["value"] == pytest.approx(0.0, abs=1e-12)
    assert out["velocity_orientation_mean_cos"]["value"] > 0.9
    assert out["curves"]["number_fluctuations"]["reference_slopes"] == {"sqrt_n": 0.5, "toner_tu": 7 / 12}
    assert len(out["curves"]["wall_fraction"]["time"]) == 60
    for q in ("wall_fraction", "Q"):
        assert len(out["halves"][q]) == 2 and all(h["error"] is not None for h in out["halves"][q])


def test_a_short_trajectory_has_no_fluctuation_slope_and_no_errors():
    pos, theta = swimmers(8, np.random.default_rng(1))
    out = measure(pos, theta, np.arange(8.0), 20.0, 2.0, from_time=0.0, tau=2.0)
    assert out["curves"]["number_fluctuations"] is None and out["fluctuation_slope"]["value"] is None
    assert out["Q"]["error"] is None and out["Q"]["value"] is not None


def test_the_default_window_starts_after_the_wall_population_converges():
    rng = np.random.default_rng(2)
    frames, n, radius = 400, 200, 15.0
    times = np.arange(frames, dtype=float)
    # rods move out to the wall over the first 100 t0 and stay
    r0 = 10.0 * np.sqrt(rng.random(n))
    r = r0[None] + (radius - 1.0 - r0[None]) * np.clip(times[:, None] / 100.0, 0, 1)
    phi = rng.uniform(0, 2 * np.pi, n)
    pos = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1) + rng.normal(0, 0.05, (frames, n, 2))
    theta = np.broadcast_to(phi, (frames, n)) + np.pi / 2          # tangential, touching the wall
    out = measure(pos, theta, times, radius, 2.0, tau=20.0)
    assert out["window"]["start"] == "plateau" and 90.0 <= out["window"]["from_time"] <= 140.0
    later = measure(pos, theta, times, radius, 2.0, tau=20.0, earliest=150.0)
    assert later["window"]["start"] == "earliest" and later["window"]["from_time"] == 150.0


def test_plateau_start_finds_the_end_of_a_relaxation_and_never_passes_the_middle():
    rng = np.random.default_rng(3)
    t = np.arange(2000.0)
    noise = np.convolve(rng.normal(0, 0.02, 2100), np.ones(50) / 50, mode="valid")[:2000]   # correlated
    start = plateau_start(t, 0.4 * (1 - np.exp(-t / 100.0)) + noise)
    assert 250.0 <= start <= 700.0
    assert plateau_start(t, rng.normal(0, 1, 2000)) <= 200.0
    # a steady climb has no plateau: the start is never past the middle, and it is the window
    # halves (test_halves_differ...) that then mark the run as not stationary
    assert 500.0 <= plateau_start(t, t) <= 1000.0
    assert plateau_start(t[:30], t[:30]) == 0.0   # too short to cut into blocks
    with pytest.raises(ValueError, match="times and series"):
        plateau_start(t, t[:-1])


def test_wall_fraction_counts_rods_whose_outline_comes_within_the_band():
    # R = 10: a radial rod with its tip at 9.5 + 0.5 = 10 touches; one at the centre does not; a
    # tangential rod at r = 8.4 reaches sqrt(8.4^2 + 0.5^2) + 0.5 = 8.91 < 9, outside the band
    pos = np.array([[[9.0, 0.0], [0.0, 0.0], [0.0, 8.4]]])
    theta = np.array([[0.0, 0.0, 0.0]])
    wf = WallFraction().compute(pos, theta, 10.0, 2.0)
    np.testing.assert_allclose(wf.per_frame, [1 / 3])
    assert WallFraction(band=1.2).compute(pos, theta, 10.0, 2.0).fraction == pytest.approx(2 / 3)
    with pytest.raises(ValueError, match="band"):
        WallFraction(band=0.0)


def test_box_coherence_is_one_for_a_common_flow_and_one_over_sqrt_n_for_independent_rods():
    rng = np.random.default_rng(4)
    n_per_box = 64
    centres = np.array([(x, y) for x in np.arange(-5.0, 5.0, 2.0) for y in np.arange(-5.0, 5.0, 2.0)])  # box centres
    pos = (centres[:, None, :] + rng.uniform(-0.99, 0.99, (len(centres), n_per_box, 2))).reshape(1, -1, 2)
    pos = np.repeat(pos, 40, axis=0)
    assert box_coherence(pos, np.ones_like(pos), 10.0, within=1.0) == pytest.approx(1.0)
    v = rng.normal(0, 1, pos.shape)
    # |sum of n 2D normals| is Rayleigh of scale sqrt(n): mean sqrt(n pi / 2), against n sqrt(pi / 2)
    assert box_coherence(pos, v, 10.0, within=1.0) == pytest.approx(1 / math.sqrt(n_per_box), rel=0.05)
    opposite = np.where(np.arange(pos.shape[1])[None, :, None] % 2 == 0, 1.0, -1.0) * np.ones_like(pos)
    assert box_coherence(pos, opposite, 10.0, within=1.0) == pytest.approx(0.0, abs=1e-12)
    assert math.isnan(box_coherence(pos, v, 10.0, within=0.01))      # no box centre that close
    # only the boxes centred within 0.2 R = 2 d count: the four at (+-1, +-1) d move together
    near = np.all(np.abs(pos) < 2.0, axis=-1)[..., None]
    assert box_coherence(pos, np.where(near, 1.0, v), 10.0, within=0.2) == pytest.approx(1.0)


def test_velocity_blocks_hold_whole_displacements_in_disjoint_frames():
    frames, lag, stride = 1601, 45, 4
    starts = np.arange(0, frames - lag, stride)
    blocks = velocity_blocks(frames, lag, starts, 5)
    assert len(blocks) == 5
    spans = [(starts[b].min(), starts[b].max() + lag) for b in blocks]
    assert all(hi < lo for (_, hi), (lo, _) in zip(spans[:-1], spans[1:]))
    assert spans[-1][1] < frames and all(len(b) > 0 for b in blocks)
    assert len(velocity_blocks(501, 113, np.arange(0, 388, 11), 5)) == 2
    assert velocity_blocks(300, 113, np.arange(0, 187, 11), 5) == []


def test_halves_differ_beyond_twice_their_combined_error():
    assert halves_differ([{"value": 1.0, "error": 0.1}, {"value": 1.5, "error": 0.1}])
    assert not halves_differ([{"value": 1.0, "error": 0.1}, {"value": 1.2, "error": 0.1}])
    assert halves_differ([{"value": 1.0, "error": None}, {"value": 1.2, "error": 0.1}]) is None


def test_seeds_combine_to_the_mean_with_the_larger_of_block_and_seed_errors():
    out = combine_scalar([{"value": 1.0, "error": 0.1}, {"value": 1.2, "error": 0.1}, {"value": 1.4, "error": 0.1}])
    assert out["value"] == pytest.approx(1.2)
    assert out["error"] == pytest.approx(max(math.sqrt(3) * 0.1 / 3, 0.2 / math.sqrt(3)))
    tight = combine_scalar([{"value": 1.0, "error": 0.5}, {"value": 1.01, "error": 0.5}])
    assert tight["error"] == pytest.approx(math.sqrt(0.5) / 2)
    assert combine_scalar([{"value": 1.0, "error": None}, {"value": 1.2, "error": 0.1}])["error"] == \
        pytest.approx(np.std([1.0, 1.2], ddof=1) / math.sqrt(2))   # the seeds alone
    assert combine_scalar([{"value": 1.0, "error": None}])["error"] is None
    assert combine_scalar([{"value": None, "error": None}, {"value": 1.2, "error": 0.1}])["value"] is None


def test_combined_measures_keep_the_schema_and_decide_stationarity():
    rng = np.random.default_rng(5)
    seeds = []
    for k in range(2):
        pos, theta = swimmers(60, rng)
        seeds.append({**measure(pos, theta, 0.1 * np.arange(60), 20.0, 2.0, from_time=0.0, tau=0.5),
                      "model": {"n_rods": 300}})
    out = combine(seeds)
    assert out["seeds"] == 2 and len(out["windows"]) == 2 and out["window"]["frames"] == 120
    assert out["Q"]["value"] == pytest.approx(np.mean([s["Q"]["value"] for s in seeds]))
    assert set(out["stationary"]) == {"wall_fraction", "Q"}
    rho = np.mean([np.array(s["curves"]["rho"]["rho"], float) for s in seeds], axis=0)
    np.testing.assert_allclose(np.array(out["curves"]["rho"]["rho"], float), rho)
    json.dumps(out, allow_nan=False)


def test_jsonable_turns_non_finite_numbers_into_none():
    assert jsonable({"a": np.array([1.0, np.nan]), "b": np.inf, "c": np.int64(3), "d": None, "e": "x"}) == \
        {"a": [1.0, None], "b": None, "c": 3.0, "d": None, "e": "x"}


def test_integrated_time_and_the_error_of_a_correlated_mean_match_an_ar1_process():
    from reduced2d.analysis.measure import integrated_time, series_mean_and_error
    from scipy.signal import lfilter
    rng = np.random.default_rng(6)
    phi, n = 0.9, 20000
    taus, errors, means = [], [], []
    for _ in range(200):
        x = lfilter([1.0], [1.0, -phi], rng.normal(size=n + 1000))[1000:]     # AR(1), started stationary
        taus.append(integrated_time(x))
        out = series_mean_and_error(x, [])
        errors.append(out["error"])
        means.append(out["value"])
    assert np.mean(taus) == pytest.approx((1 + phi) / (1 - phi), rel=0.1)       # 19 frames
    assert np.mean(errors) == pytest.approx(np.std(means, ddof=1), rel=0.15)   # the error is the scatter
    assert math.isnan(integrated_time(np.ones(50)))


def test_the_combined_angle_peak_is_the_peak_of_the_averaged_pdf():
    phi = [-0.5, 0.0, 0.5]
    seeds = [{"velocity_orientation_peak": {"value": p, "error": 0.25}, "halves": {q: [{"value": 1.0, "error": 0.1}] * 2
              for q in ("wall_fraction", "Q")}, "window": {"from_time": 0.0, "to_time": 1.0, "frames": 10},
              "curves": {"angle": {"phi": phi, "pdf": pdf}}}
             for p, pdf in ((-0.5, [0.5, 0.45, 0.05]), (-0.5, [0.5, 0.45, 0.05]), (0.0, [0.0, 0.6, 0.4]))]
    out = combine(seeds)
    assert out["velocity_orientation_peak"] == {"value": 0.0, "error": 0.25}   # not the mean peak, -1/6
    assert out["curves"]["angle"]["pdf"] == pytest.approx([1.0 / 3, 1.5 / 3, 0.5 / 3])


def _swirling(frames, rng, n=150, radius=12.0, interval=0.1):
    """Rods on circles about the centre (one swirl, a tenth of the rods against it) with noisy
    headings and a jitter of their centres."""
    r = (radius - 1.5) * np.sqrt(rng.uniform(0.02, 1.0, n))
    turn = np.where(rng.random(n) < 0.1, -1.0, 1.0)
    phi = rng.uniform(0, 2 * np.pi, n)[None] + 0.3 * interval * np.arange(frames)[:, None] * turn
    pos = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1) + rng.normal(0, 0.05, (frames, n, 2))
    theta = phi + np.pi / 2 + rng.normal(0, 0.3, (frames, n))
    return pos, theta


def _velocity_scalars_by_hand(pos, theta, radius, lag, interval, short_lag, box=2.0, blocks=5):
    """measure()'s velocity scalars written out from the single analyses: displacements over
    ``lag`` frames from every max(1, lag // 10)-th frame, block errors over the velocity blocks,
    the shuffled nulls from SHUFFLES permutations of a seed-0 stream."""
    from reduced2d.analysis import VelocityOrientationAngle
    from reduced2d.analysis.correlation import contact_decay_length, decay_length, pair_sums
    from reduced2d.analysis.measure import MAX_SHORT_STARTS, SHORT_CORRELATION_RANGE, SHUFFLES, block_error
    from reduced2d.analysis.velocity import BoxVelocityField, displacement_velocities
    frames = len(pos)
    starts = np.arange(0, frames - lag, max(1, lag // 10))
    d = displacement_velocities(pos, lag, interval, theta)
    p, v, t = d.positions[starts], d.velocities[starts], d.theta[starts]
    short_starts = np.unique(np.linspace(0, frames - short_lag - 1, MAX_SHORT_STARTS).astype(int))
    s = displacement_velocities(pos, short_lag, interval, theta)
    sp, sv = s.positions[short_starts], s.velocities[short_starts]
    edges = np.arange(0.0, 31.0)
    centres = edges[:-1] + 0.5

    def coherence(i, vel=None):
        return box_coherence(p[i], v[i] if vel is None else vel, radius, box)

    def mean_cos(i, vel=None):
        return VelocityOrientationAngle(box).compute(p[i], v[i] if vel is None else vel, t[i], radius).mean_cos

    def null(stat, i):
        rng = np.random.default_rng(0)
        return np.mean([stat(i, np.take_along_axis(v[i], np.argsort(rng.random(v[i].shape[:2]), axis=1)[..., None],
                                                   axis=1)) for _ in range(SHUFFLES)])

    def c_of(pp, vv, e):
        dot, mag, _ = pair_sums(pp, vv, e)
        return dot / mag

    def enstrophy(i):
        field = BoxVelocityField(box).compute(p[i], v[i], radius)
        return field.enstrophy * box ** 2 / np.nanmean(np.sum(field.velocity ** 2, axis=-1))

    short_edges = edges[edges <= SHORT_CORRELATION_RANGE]
    stats = {
        "swirl_coherence": coherence,
        "swirl_null": lambda i: null(coherence, i),
        "swirl_excess": lambda i: coherence(i) - null(coherence, i),
        "velocity_orientation_mean_cos": mean_cos,
        "velocity_orientation_null": lambda i: null(mean_cos, i),
        "velocity_orientation_excess": lambda i: mean_cos(i) - null(mean_cos, i),
        "swirl_enstrophy": enstrophy,
        "contact_decay_length": lambda i: contact_decay_length(centres, c_of(p[i], v[i], edges)),
    }
    every = np.arange(len(starts))
    vblocks = velocity_blocks(frames, lag, starts, blocks)
    out = {k: (f(every), block_error([f(b) for b in vblocks])) for k, f in stats.items()}
    sblocks = velocity_blocks(frames, short_lag, short_starts, blocks)
    short = lambda i: contact_decay_length(centres[:short_edges.size - 1], c_of(sp[i], sv[i], short_edges))
    out["contact_decay_length_short"] = (short(np.arange(len(short_starts))), block_error([short(b) for b in sblocks]))
    out["decay_length"] = (decay_length(centres, c_of(p, v, edges)), None)
    out["mean_speed"] = (np.hypot(v[..., 0], v[..., 1]).mean(), None)
    field = BoxVelocityField(box).compute(p[-1:], v[-1:], radius)
    curves = {"C": c_of(p, v, edges), "C_short": c_of(sp, sv, short_edges),
              "field": (field.velocity[0], field.vorticity[0])}
    return out, curves


@pytest.mark.parametrize("lag, short_tau, box", [(5, 0.2, 2.0), (24, 0.32, 3.0)])
def test_every_velocity_scalar_of_the_measure_is_that_of_the_single_analyses(lag, short_tau, box):
    """The swirl, alignment, null and correlation scalars with their block errors, C(r) at both
    lags and the box field, against the analyses called one by one (lag 24: every second start;
    boxes of 2 and 3 d)."""
    pos, theta = _swirling(130, np.random.default_rng(11))
    times = 0.1 * np.arange(130)
    out = measure(pos, theta, times, 12.0, 2.0, from_time=0.0, tau=0.1 * lag, short_tau=short_tau, box=box)
    short_lag = int(round(short_tau / 0.1))
    assert out["window"]["tau"] == pytest.approx(0.1 * lag) and out["window"]["short_tau"] == pytest.approx(0.1 * short_lag)
    want, curves = _velocity_scalars_by_hand(pos, theta, 12.0, lag, 0.1, short_lag, box=box)
    for name, (value, error) in want.items():
        assert np.isfinite(value), name
        assert out[name]["value"] == pytest.approx(value, rel=1e-9, abs=1e-12), name
        if error is not None:
            assert np.isfinite(error) and out[name]["error"] == pytest.approx(error, rel=1e-9, abs=1e-12), name
    assert out["swirl_null"]["error"] > 0          # each block has its own null
    np.testing.assert_allclose(np.array(out["curves"]["C"]["C"], float), curves["C"], rtol=1e-12)
    assert len(out["curves"]["C_short"]["C"]) == len(curves["C_short"]) == 15
    np.testing.assert_allclose(np.array(out["curves"]["C_short"]["C"], float), curves["C_short"], rtol=1e-12)
    for got, want_field in zip((out["curves"]["field"]["velocity"], out["curves"]["field"]["vorticity"]),
                               curves["field"]):
        np.testing.assert_allclose(np.array(got, float), want_field, rtol=1e-12)     # None (no box) as nan


def test_the_default_lag_is_a_quarter_of_the_window_or_the_paper_s_5_s():
    from reduced2d.window import PAPER_TAU_T0, analysis_window
    pos, theta = _swirling(80, np.random.default_rng(12), n=40)
    times = 0.1 * np.arange(80)
    for start in (0.0, 2.0):                       # a quarter of 7.9 and of 5.9 t0 (the window from 2.0 on)
        out = measure(pos, theta, times, 12.0, 2.0, from_time=start, halves=False)
        _, lag, interval = analysis_window(times, start, 0.25 * (times[-1] - times[times >= start - 1e-9][0]))
        assert out["window"]["tau"] == pytest.approx(lag * interval) and out["window"]["from_time"] == pytest.approx(start)
    assert measure(pos, theta, times, 12.0, 2.0, from_time=2.0, halves=False)["window"]["tau"] == pytest.approx(1.5)
    slow = 20.0 * np.arange(80)                     # a quarter of 1580 t0 is beyond the paper's 5 s
    out = measure(pos, theta, slow, 12.0, 2.0, from_time=0.0, halves=False)
    _, lag, interval = analysis_window(slow, 0.0, PAPER_TAU_T0)
    assert out["window"]["tau"] == pytest.approx(lag * interval) and lag * interval < 0.25 * 1580


def test_errors_need_two_frames_per_block_and_the_short_lag_stays_inside_the_window():
    from reduced2d.analysis.gathering import bulk_areas, flatness_of
    pos, theta = _swirling(10, np.random.default_rng(13), n=40)
    ten = measure(pos, theta, np.arange(10.0), 12.0, 2.0, from_time=0.0, tau=2.0, short_tau=100.0, halves=False)
    assert ten["Q"]["error"] is not None and ten["centre_population"]["error"] is not None   # 10 frames, 5 blocks
    assert ten["window"]["short_tau"] == pytest.approx(9.0)                                # the last frame
    nine = measure(pos[:9], theta[:9], np.arange(9.0), 12.0, 2.0, from_time=0.0, tau=2.0, halves=False)
    assert nine["Q"]["error"] is None and nine["flatness"]["error"] is None
    assert nine["flatness"]["value"] == pytest.approx(flatness_of(bulk_areas(pos[:9], theta[:9], 12.0, 2.0)))
    r = np.hypot(pos[..., 0], pos[..., 1])
    assert ten["centre_population"]["value"] == pytest.approx(np.mean(np.sum(r < 6.0, axis=1)))


def test_a_slow_pair_far_apart_has_its_correlation():
    """Two rods 29 d apart drifting side by side at 0.01 d/t0: C = 1 in their bin, however small
    the product of their speeds (only bins without pairs are nan)."""
    frames = 12
    pos = np.zeros((frames, 2, 2))
    pos[:, 0, 0], pos[:, 1, 0] = -14.6, 14.6
    pos[:, :, 1] = 0.01 * np.arange(frames)[:, None]
    out = measure(pos, np.zeros((frames, 2)), np.arange(float(frames)), 16.0, 2.0, from_time=0.0, tau=2.0)
    c = np.array(out["curves"]["C"]["C"], float)
    assert c[29] == pytest.approx(1.0) and np.isnan(np.delete(c, 29)).all()


def test_block_error_value_and_error_and_halves_at_their_edges():
    from reduced2d.analysis.measure import block_error, value_and_error
    assert block_error([1, 2, 3]) == pytest.approx(1 / math.sqrt(3))
    assert block_error([1.0, 2.0]) == pytest.approx(0.5)                      # two blocks are enough
    for few in ([], [1.0], None, [1.0, None], [1.0, np.nan, 2.0], [1.0, np.inf]):
        assert math.isnan(block_error(few)), few
    out = value_and_error(lambda i: float(np.sum(i)), np.arange(4), [np.arange(2), np.arange(2, 4)])
    assert out == {"value": 6.0, "error": pytest.approx(np.std([1.0, 5.0], ddof=1) / math.sqrt(2))}
    # |difference| exactly twice the combined error (0.3, 0.4: 0.5) does not differ; 2.4 of it does
    assert not halves_differ([{"value": 0.0, "error": 0.3}, {"value": 1.0, "error": 0.4}])
    assert halves_differ([{"value": 0.0, "error": 0.3}, {"value": 1.2, "error": 0.4}])


def test_every_frame_scalar_of_the_measure_is_that_of_the_single_analyses():
    """Q, Q of the bulk, the wall fraction, the centre population (with the larger of block and
    autocorrelation errors), rho at wall and centre, the escape rate and gather time, the
    flatness per block and the fluctuation slope, against the analyses called one by one."""
    from reduced2d.analysis import NumberFluctuations
    from reduced2d.analysis.gathering import (bulk_areas, escape_rate, flatness_of, gather_time_and_error,
                                              in_centre)
    from reduced2d.analysis.measure import block_error, series_mean_and_error
    pos, theta = _swirling(130, np.random.default_rng(14))
    pos[:, :40] *= np.minimum(np.linspace(0.3, 3.0, 130), 1.15)[:, None, None]   # 40 rods go to the wall
    radius, aspect, times = 12.0, 2.0, 0.1 * np.arange(130)
    out = measure(pos, theta, times, radius, aspect, from_time=0.0, tau=0.5, halves=False)
    blocks = np.array_split(np.arange(130), 5)
    wall = WallFraction().compute(pos, theta, radius, aspect)
    centre = in_centre(pos, radius)
    series = {"Q": NearestNeighbourOrder().compute(pos, theta).per_frame,
              "Q_bulk": NearestNeighbourOrder().compute(pos, theta, inside=radius - 2 * aspect).per_frame,
              "wall_fraction": wall.per_frame, "centre_population": centre.sum(axis=1).astype(float)}
    for name, x in series.items():
        want = series_mean_and_error(x, blocks)
        assert out[name] == {"value": pytest.approx(want["value"]), "error": pytest.approx(want["error"])}, name
    box = WallAggregation().compute(pos, theta, radius, aspect, blocks=blocks)
    assert (out["rho_wall"]["value"], out["rho_centre"]["value"]) == pytest.approx((box.rho_wall, box.rho_centre))
    rate, rates = escape_rate(wall.at_wall, centre, 0.1, blocks)
    assert out["escape_rate"] == {"value": pytest.approx(rate), "error": pytest.approx(block_error(rates))}
    wf = series_mean_and_error(wall.per_frame, blocks)
    gather = gather_time_and_error(times, wall.per_frame, wf["value"], wf["error"])
    assert out["gather_time"] == {"value": pytest.approx(gather["value"]), "error": pytest.approx(gather["error"])}
    areas = [bulk_areas(pos[b], theta[b], radius, aspect) for b in blocks]
    assert out["flatness"] == {"value": pytest.approx(flatness_of(np.sum(areas, axis=0))),
                               "error": pytest.approx(block_error([flatness_of(a) for a in areas]))}
    fluct = NumberFluctuations()
    fluct.compute(pos, radius)
    assert out["fluctuation_slope"] == {"value": pytest.approx(fluct.slope), "error": pytest.approx(fluct.slope_error)}
    assert all(np.isfinite(out[k]["error"]) for k in ("escape_rate", "gather_time", "flatness", "fluctuation_slope"))
    from reduced2d.analysis import VelocityOrientationAngle
    from reduced2d.analysis.velocity import displacement_velocities
    d = displacement_velocities(pos, 5, 0.1, theta)
    edges = VelocityOrientationAngle(2.0).compute(d.positions[:125], d.velocities[:125], d.theta[:125], radius).edges
    assert out["velocity_orientation_peak"]["error"] == pytest.approx(0.5 * (edges[1] - edges[0]))
    assert out["schema"] == 3


@pytest.mark.parametrize("tau, short_tau", [(1.0, 0.3), (8.0, 5.0)])
def test_the_halves_are_the_measure_of_each_half_of_the_window(tau, short_tau):
    """Each half of the window measured on its own (from its first frame; the window's lag
    where the half holds it, else half the half's span; short lag at most that), with the
    run's blocks and boxes; its time to gather read on the whole run against the half's own
    plateau and error."""
    from reduced2d.analysis.gathering import gather_time_and_error
    from reduced2d.analysis.measure import jsonable
    pos, theta = _swirling(150, np.random.default_rng(15), n=80)
    pos[:, :30] *= np.minimum(np.linspace(0.3, 3.0, 150), 1.15)[:, None, None]
    times = 0.1 * np.arange(150)
    out = measure(pos, theta, times, 12.0, 2.0, from_time=2.0, tau=tau, short_tau=short_tau, blocks=4, box=3.0)
    keep = np.flatnonzero(times >= 2.0 - 1e-9)
    wall = WallFraction().compute(pos, theta, 12.0, 2.0).per_frame
    names = set()
    for k, half in enumerate(np.array_split(keep, 2)):
        t = times[half]
        span = t[-1] - t[0]
        part = measure(pos[half], theta[half], t, 12.0, 2.0, from_time=t[0], tau=tau if tau < span else 0.5 * span,
                       short_tau=min(short_tau, 0.5 * span), blocks=4, box=3.0, halves=False)
        part["gather_time"] = jsonable(gather_time_and_error(times, wall, part["wall_fraction"]["value"],
                                                             part["wall_fraction"]["error"]))
        names = {n for n, v in part.items() if isinstance(v, dict) and set(v) == {"value", "error"}}
        for name in names:
            assert out["halves"][name][k] == part[name], (name, k)
    assert set(out["halves"]) == names and out["halves"]["gather_time"][1]["value"] is not None


def test_small_containers_have_a_bulk_only_where_there_is_one():
    """R - 2 A_r <= 0: no bulk order; at R - 2 A_r = 0.5 the rods inside r < 0.5 have it; a
    short lag of one frame is kept."""
    rng = np.random.default_rng(16)
    pos = np.repeat(rng.uniform(-0.3, 0.3, (1, 6, 2)), 12, axis=0) + rng.normal(0, 0.01, (12, 6, 2))
    theta = np.repeat(rng.uniform(-0.3, 0.3, (1, 6)), 12, axis=0)
    times = 0.1 * np.arange(12)
    assert measure(pos, theta, times, 4.0, 2.0, from_time=0.0, tau=0.3, halves=False)["Q_bulk"]["value"] is None
    inside = measure(pos, theta, times, 4.5, 2.0, from_time=0.0, tau=0.3, short_tau=0.1, halves=False)
    assert inside["Q_bulk"]["value"] == pytest.approx(
        NearestNeighbourOrder().compute(pos, theta, inside=0.5).per_frame.mean())
    assert inside["window"]["short_tau"] == pytest.approx(0.1)

"""The single-rod statistics of calibration.targets against loops written out by hand on
small random tracks: displacements resolved on the axis at each interval's start, the
sideways path, the per-seed moments and their pooled statistics, resamples and their errors."""
import numpy as np
import pytest

from bouncing3d.geometry import heading_quaternion
from bouncing3d.stats import jump_mask
from calibration import targets
from calibration.units import ReducedUnits


def random_tracks(seed=0, n=3, lengths=(60, 75, 90), dt=0.5):
    rng = np.random.default_rng(seed)
    pos = [np.cumsum(rng.normal(0.1, 1.0, (k, 2)), axis=0) for k in lengths[:n]]
    head = [np.cumsum(rng.normal(0.0, 0.3, k)) for k in lengths[:n]]
    return targets.Tracks(dt, pos, head, [10 + i for i in range(n)])


def by_hand(p, h, lag):
    par, perp, turn = [], [], []
    for s in range(len(p) - lag):
        dx, dy = p[s + lag] - p[s]
        par.append(dx * np.cos(h[s]) + dy * np.sin(h[s]))
        perp.append(-dx * np.sin(h[s]) + dy * np.cos(h[s]))
        turn.append(h[s + lag] - h[s])
    return np.array(par), np.array(perp), np.array(turn)


def test_displacements_are_resolved_on_the_axis_at_each_interval_s_start():
    tr = random_tracks()
    for lag in (1, 4):
        for got, want in zip(targets.displacements(tr.positions[1], tr.headings[1], lag),
                             by_hand(tr.positions[1], tr.headings[1], lag)):
            np.testing.assert_allclose(got, want, atol=1e-12)


def test_the_sideways_path_sums_each_frame_s_step_across_its_own_axis():
    tr = random_tracks()
    p, h = tr.positions[0], tr.headings[0]
    steps = [-(p[k + 1, 0] - p[k, 0]) * np.sin(h[k]) + (p[k + 1, 1] - p[k, 1]) * np.cos(h[k])
             for k in range(len(p) - 1)]
    np.testing.assert_allclose(targets.sideways_path(p, h), np.concatenate([[0.0], np.cumsum(steps)]),
                               atol=1e-12)
    # along a fixed axis the path is the perpendicular coordinate itself
    fixed = np.full(len(p), 0.7)
    np.testing.assert_allclose(targets.sideways_path(p, fixed)[-1], by_hand(p, fixed, len(p) - 1)[1][0],
                               atol=1e-12)


def test_seed_moments_and_their_pooled_statistics_match_sums_by_hand():
    tr = random_tracks()
    mom = targets.seed_moments(tr, [0.5, 2.0, 5.0])
    np.testing.assert_allclose(mom.taus, [0.5, 2.0, 5.0])
    assert mom.n_seeds == 3 and mom.jumps is None
    for i in range(3):
        p, h = tr.positions[i], tr.headings[i]
        path = targets.sideways_path(p, h)
        for j, lag in enumerate([1, 4, 10]):
            a, b, t = by_hand(p, h, lag)
            side = path[lag:] - path[:-lag]
            want = {"count": a.size, "par1": a.sum(), "par2": (a * a).sum(), "perp1": b.sum(),
                    "perp2": (b * b).sum(), "turn2": (t * t).sum(), "side1": side.sum(),
                    "side2": (side * side).sum()}
            for k, v in want.items():
                assert getattr(mom, k)[i, j] == pytest.approx(v, rel=1e-10, abs=1e-10), (k, i, lag)
    idx = [2, 0, 2]                                       # a resample, repeats allowed
    out = mom.pooled(idx)
    for j, lag in enumerate([1, 4, 10]):
        parts = [by_hand(tr.positions[i], tr.headings[i], lag) for i in idx]
        a, b, t = (np.concatenate([x[k] for x in parts]) for k in range(3))
        side = np.concatenate([(lambda q: q[lag:] - q[:-lag])(targets.sideways_path(tr.positions[i],
                                                                                     tr.headings[i]))
                               for i in idx])
        assert out["mean_par"][j] == pytest.approx(a.mean(), rel=1e-10)
        assert out["sd_par"][j] == pytest.approx(a.std(), rel=1e-10)
        assert out["var_perp"][j] == pytest.approx(b.var(), rel=1e-10)
        assert out["msd_turn"][j] == pytest.approx(np.mean(t * t), rel=1e-10)
        assert out["var_side"][j] == pytest.approx(side.var(), rel=1e-10)
    assert set(out) == {"mean_par", "sd_par", "var_perp", "msd_turn", "var_side"}
    np.testing.assert_allclose(mom.pooled()["mean_par"], mom.pooled([0, 1, 2])["mean_par"])


def test_drift_and_rms_speed_of_each_seed_at_the_shortest_lag():
    tr = random_tracks(dt=0.25)
    mom = targets.seed_moments(tr, [0.5, 1.0])
    for i in range(3):
        a = by_hand(tr.positions[i], tr.headings[i], 2)[0]
        assert mom.drifts()[i] == pytest.approx(a.mean() / 0.5, rel=1e-10)
        assert mom.rms_speeds()[i] == pytest.approx(np.sqrt(np.mean(a * a)) / 0.5, rel=1e-10)


def test_jumps_are_counted_on_non_overlapping_intervals_of_the_jump_time():
    tr = random_tracks(lengths=(61, 81, 91))
    tr.headings[1][40:] += 6.0                                # one kick
    mom = targets.seed_moments(tr, [0.5], jump_tau=1.5)      # 3 frames
    for i, h in enumerate(tr.headings):
        d = np.diff(h[::3])
        assert mom.jumps[i] == jump_mask(d).sum()
        assert mom.jump_time[i] == pytest.approx(d.size * 1.5)
    assert mom.jumps[1] >= 1
    assert mom.pooled()["jump_rate"] == pytest.approx([mom.jumps.sum() / mom.jump_time.sum()])
    assert mom.pooled([1, 1])["jump_rate"] == pytest.approx([mom.jumps[1] / mom.jump_time[1]])
    sub = mom.subset([2, 0])
    np.testing.assert_array_equal(sub.jumps, mom.jumps[[2, 0]])
    np.testing.assert_array_equal(sub.par2, mom.par2[[2, 0]])
    np.testing.assert_array_equal(sub.taus, mom.taus)
    every_frame = targets.seed_moments(tr, [0.5], jump_tau=0.1)        # at least one frame
    np.testing.assert_array_equal(every_frame.jump_time, [60 * 0.5, 80 * 0.5, 90 * 0.5])
    np.testing.assert_array_equal(every_frame.jumps, [jump_mask(np.diff(h)).sum() for h in tr.headings])
    even = targets.Tracks(0.5, [np.zeros((60, 2))], [np.zeros(60)], [0])
    assert targets.seed_moments(even, [0.5], jump_tau=0.1).jump_time.tolist() == [59 * 0.5]
    short = targets.Tracks(0.5, [np.zeros((10, 2))], [np.zeros(10)], [0])
    assert targets.seed_moments(short, [0.5], jump_tau=3.0).jumps.tolist() == [0.0]


def test_a_subset_of_tracks_keeps_its_rods_labels_and_interval():
    tr = random_tracks()
    sub = tr.subset([2, 0])
    assert sub.n == 2 and sub.seeds == [12, 10] and sub.dt == tr.dt
    assert sub.positions[0] is tr.positions[2] and sub.headings[1] is tr.headings[0]


def test_lags_are_the_nearest_frames_from_one_to_a_fifth_of_the_shortest_track():
    tr = random_tracks()                                      # shortest 60 frames: up to 12 frames
    np.testing.assert_array_equal(tr.lags([0.5, 0.7, 0.8, 6.0]), [1, 1, 2, 12])
    for bad in ([0.2], [6.5]):
        with pytest.raises(ValueError, match=r"^taus must lie in \[0\.5, 6\] t0"):
            tr.lags(bad)
    odd = targets.Tracks(0.5, [np.zeros((62, 2))], [np.zeros(62)], [0])   # a fifth of 62 frames: 12
    with pytest.raises(ValueError, match=r"^taus must lie in \[0\.5, 6\] t0"):
        odd.lags([6.5])
    with pytest.raises(ValueError, match="no rods"):
        targets.Tracks(0.5, [], [], [])
    for dt in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="dt must be > 0"):
            targets.Tracks(dt, [np.zeros((5, 2))], [np.zeros(5)], [0])


def test_pooled_channels_concatenate_every_seed_s_changes():
    tr = random_tracks()
    for k, channel in enumerate(targets.CHANNELS):
        want = np.concatenate([by_hand(p, h, 3)[k] for p, h in zip(tr.positions, tr.headings)])
        np.testing.assert_allclose(targets.pooled(tr, 3, channel), want, atol=1e-12)
    np.testing.assert_array_equal(targets.pooled_parallel(tr, 3), targets.pooled(tr, 3))
    side = np.concatenate([(lambda q: q[3:] - q[:-3])(targets.sideways_path(p, h))
                           for p, h in zip(tr.positions, tr.headings)])
    np.testing.assert_allclose(targets.pooled_sideways(tr, 3), side)


def test_bootstrap_resamples_seeds_and_the_errors_are_the_spread_of_the_pooled_statistics():
    mom = targets.seed_moments(random_tracks(), [0.5, 2.0], jump_tau=1.0)
    rng = np.random.default_rng(5)
    resamples = targets.bootstrap(mom, 40, rng)
    assert len(resamples) == 40 and all(r.shape == (3,) and 0 <= r.min() and r.max() <= 2 for r in resamples)
    assert len({tuple(r) for r in resamples}) > 5
    assert any(0 in r for r in resamples) and any(2 in r for r in resamples)
    err = targets.statistic_errors(mom, resamples)
    for key in ("mean_par", "sd_par", "var_perp", "msd_turn", "var_side", "jump_rate"):
        want = np.std([mom.pooled(r)[key] for r in resamples], axis=0, ddof=1)
        np.testing.assert_allclose(err[key], want, rtol=1e-12)
    assert set(err) == {"mean_par", "sd_par", "var_perp", "msd_turn", "var_side", "jump_rate"}


def test_tracks_from_3d_runs_and_from_free_2d_rods():
    units = ReducedUnits()
    t = np.arange(50) * 2e-3
    runs = []
    for seed in (4, 7):
        xy = np.cumsum(np.full((50, 2), 1e-5 * seed), axis=0)
        head = 0.01 * np.arange(50) * seed
        runs.append({"t_s": t, "com_m": np.column_stack([xy, np.full(50, 1e-3)]),
                     "quat": np.array([heading_quaternion(a) for a in head]), "seed": seed})
    tr = targets.from_bouncing3d(runs, units)
    assert tr.seeds == [4, 7] and tr.dt == pytest.approx(2e-3 / units.time_s)
    np.testing.assert_allclose(tr.positions[1], runs[1]["com_m"][:, :2] / units.length_m)
    np.testing.assert_allclose(tr.headings[1], 0.07 * np.arange(50), atol=1e-9)
    runs[1]["t_s"] = t * 2
    with pytest.raises(ValueError, match="one frame interval"):
        targets.from_bouncing3d(runs, units)
    times, rng = np.arange(30) * 0.2, np.random.default_rng(1)
    positions, angles = rng.normal(size=(30, 2, 2)), np.angle(np.exp(1j * np.linspace(0, 9, 60))).reshape(30, 2)
    free = targets.from_free_rods(times, positions, angles)
    assert free.dt == pytest.approx(0.2) and free.seeds == [0, 1]
    np.testing.assert_array_equal(free.positions[1], positions[:, 1])
    np.testing.assert_allclose(free.headings[0], np.unwrap(angles[:, 0]))
    assert np.ptp(free.headings[0]) > 2 * np.pi                # unwrapped, not folded

"""Statistics from synthetic tracks with known answers."""
import numpy as np
import pytest

from bouncing3d import stats
from bouncing3d.run import heading_quaternion, initial_pose
from bouncing3d.rod import Rod


def track(n=4001, dt=0.005, v_par=0.01, v_perp=0.002, heading=None, seed=0):
    t = np.arange(n) * dt
    h = np.full(n, 0.7) if heading is None else heading
    u = np.stack([np.cos(h), np.sin(h)], 1)
    nperp = np.stack([-np.sin(h), np.cos(h)], 1)
    step = (v_par * u + v_perp * nperp) * dt
    com = np.zeros((n, 3))
    com[1:, :2] = np.cumsum(step[:-1], 0)
    quat = heading_quaternion(h)
    return t, com, quat


def test_axis_and_heading_of_quaternions():
    for h in (0.0, 1.0, -2.5):
        u = stats.rod_axis(heading_quaternion(h))
        np.testing.assert_allclose(u, [np.cos(h), np.sin(h), 0.0], atol=1e-12)
    many = np.random.default_rng(1).uniform(-20.0, 20.0, 1000)       # an array: each one's bits
    assert np.array_equal(heading_quaternion(many), np.array([heading_quaternion(float(h)) for h in many]))
    _, q = initial_pose(Rod(), 0.3, 0.2)
    u = stats.rod_axis(q)
    assert np.degrees(np.arcsin(u[2])) == pytest.approx(np.degrees(0.2))   # light end up


def test_drift_velocity_recovers_parallel_and_perpendicular_parts():
    rng = np.random.default_rng(1)
    h = np.cumsum(rng.normal(0, 0.01, 4001))
    t, com, q = track(heading=h)
    vpar, vperp = stats.drift_velocity(t, com, q)
    assert vpar == pytest.approx(0.01, rel=1e-9)
    assert vperp == pytest.approx(0.002, rel=1e-9)


def test_rotational_diffusion_of_a_random_walk():
    rng = np.random.default_rng(2)
    dt, D = 0.005, 0.3
    h = np.cumsum(rng.normal(0, np.sqrt(2 * D * dt), 200001))
    t, com, q = track(n=len(h), dt=dt, heading=h)
    assert stats.rotational_diffusion(t, q) == pytest.approx(D, rel=0.05)


def test_phase_spread_limits():
    assert stats.phase_spread(np.full(10, 1.2)) == pytest.approx(0.0, abs=1e-12)
    assert stats.phase_spread(np.linspace(0, 2 * np.pi, 1000, endpoint=False)) == pytest.approx(1.0)


def test_summary_mean_and_sem_over_seeds():
    runs = []
    for k, v in enumerate([0.010, 0.012, 0.014]):
        t, com, q = track(v_par=v, v_perp=0.0)
        runs.append({"t_s": t, "com_m": com, "quat": q, "impact_t_s": np.array([0.1, 0.2]),
                     "impact_phase_rad": np.array([0.0, np.pi]),
                     "impact_flight_s": np.array([0.01, 0.0001])})
    row = stats.summarize({2.0: runs}, 75.0)[0]
    assert row["v_parallel_mm_s"] == pytest.approx(12.0)
    assert row["v_parallel_sem_mm_s"] == pytest.approx(np.std([10, 12, 14], ddof=1) / np.sqrt(3))
    cycles = 20.0 * 75
    assert row["impacts_per_cycle"] == pytest.approx(1 / cycles)          # one long-flight impact
    assert row["impacts_per_cycle_all"] == pytest.approx(2 / cycles)
    assert row["n_seeds"] == 3


def test_displacement_pdf_is_normalised_and_centred():
    t, com, q = track(v_par=0.01, v_perp=0.0)
    bins = np.linspace(-0.02, 0.02, 81)
    pdfs = stats.displacement_pdfs([{"t_s": t, "com_m": com, "quat": q}], [0.5], bins)
    par, perp = pdfs[0.5]
    assert np.sum(par * np.diff(bins)) == pytest.approx(1.0)
    centres = 0.5 * (bins[1:] + bins[:-1])
    assert np.sum(centres * par * np.diff(bins)) == pytest.approx(0.005, abs=2.5e-4)


def test_heading_change_statistics_separate_gaussian_part_and_jumps():
    """A heading that diffuses with D (Gaussian steps) plus jumps of pi at a known rate:
    sigma over tau is sqrt(2 D tau), the jump rate is recovered."""
    rng = np.random.default_rng(3)
    dt, n, D, rate = 0.005, 200_001, 0.02, 0.5
    steps = rng.normal(0.0, np.sqrt(2 * D * dt), n - 1)
    jumps = rng.random(n - 1) < rate * dt
    steps[jumps] += np.pi * rng.choice([-1.0, 1.0], jumps.sum())
    h = np.concatenate([[0.0], np.cumsum(steps)])
    t = np.arange(n) * dt
    quat = heading_quaternion(h)
    out = stats.heading_change_stats(t, quat, 0.1)
    assert out["sigma_rad"] == pytest.approx(np.sqrt(2 * D * 0.1), rel=0.05)
    # an interval of 0.1 s holds a jump with probability 1 - exp(-0.05): rate ~ 0.49/s
    assert out["jump_rate_hz"] == pytest.approx((1 - np.exp(-rate * 0.1)) / 0.1, rel=0.1)
    assert out["std_rad"] > 3 * out["sigma_rad"]
    smooth = stats.heading_change_stats(t, heading_quaternion(np.cumsum(np.where(jumps, 0.0, steps))), 0.1)
    assert smooth["jump_rate_hz"] == 0.0


def test_perpendicular_spread_and_upright_fraction_of_known_tracks():
    rng = np.random.default_rng(1)
    n, dt = 20001, 0.005
    t = np.arange(n) * dt
    com = np.zeros((n, 3))
    com[:, 0] = np.cumsum(rng.normal(0, 2e-4, n))       # heading 0: x is parallel
    com[:, 1] = np.cumsum(rng.normal(0, 5e-5, n))
    quat = np.array([heading_quaternion(0.0)] * n)
    assert stats.perpendicular_spread(t, com, quat, 0.1) == pytest.approx(0.25, rel=0.05)
    assert stats.upright_fraction(quat) == 0.0
    tilted = np.array([initial_pose(Rod(), 0.0, 0.6)[1]] * 3 + [initial_pose(Rod(), 0.0, 0.4)[1]])
    assert stats.upright_fraction(tilted) == 0.75     # 0.6 rad > 30 degrees > 0.4 rad


def test_axis_velocity_autocorrelation_of_known_tracks():
    """A rod at heading 0.7 rad whose velocity along its axis relaxes in 0.05 s and across
    it in 1 s (two AR(1) processes, 1000 s at 200 frames/s): the autocorrelations are
    exp(-lag / T) of each, not mixed by the projection (statistical error ~0.05 at 1 s)."""
    rng = np.random.default_rng(2)
    n, dt = 200001, 0.005
    t = np.arange(n) * dt

    def ar1(time_s):
        a = np.exp(-dt / time_s)
        x = np.zeros(n)
        kicks = rng.normal(0.0, np.sqrt(1 - a * a), n)
        for k in range(1, n):
            x[k] = a * x[k - 1] + kicks[k]
        return x

    along, across = 0.02 + 0.01 * ar1(0.05), 0.005 * ar1(1.0)
    c, s = np.cos(0.7), np.sin(0.7)
    com = np.zeros((n, 3))
    com[:, 0] = np.cumsum((along * c - across * s) * dt)
    com[:, 1] = np.cumsum((along * s + across * c) * dt)
    quat = np.array([heading_quaternion(0.7)] * n)
    lags = np.array([0.25, 0.5, 1.0])
    acf = stats.axis_velocity_autocorrelation(t, com, quat, lags)
    np.testing.assert_allclose(acf["lag_s"], lags)
    np.testing.assert_allclose(acf["across"], np.exp(-lags), atol=0.1)
    assert np.all(np.abs(acf["along"]) < 0.05)
    with pytest.raises(ValueError, match="lags_s"):
        stats.axis_velocity_autocorrelation(t, com, quat, [2000.0])


def test_random_phase_spread_has_its_two_analytic_limits():
    """Impacts at random moments arrive at phase phi at the rate u + A w cos(phi) (where
    positive): for u >> A w the spread is 1 - A w / (2 u); for u << A w only the half cycle of
    the approaching plate counts, rate ~ cos(phi), spread 1 - pi/4."""
    from bouncing3d.stats import random_phase_spread
    from rods_common.constants import G_M_S2
    f, gamma = 75.0, 3.0
    a_w = gamma * G_M_S2 / (2 * np.pi * f)
    fast = 2 * 5.0 * a_w / G_M_S2                     # flights whose fall speed is 5 A w
    assert random_phase_spread([fast] * 10, gamma, f) == pytest.approx(1 - 1 / (2 * 5.0), abs=1e-6)
    assert random_phase_spread([1e-6] * 10, gamma, f) == pytest.approx(1 - np.pi / 4, abs=1e-3)
    # between the limits it lies between them, and more flights of either kind move it their way
    mixed = random_phase_spread([fast, 1e-6], gamma, f)
    assert 1 - np.pi / 4 < mixed < 1 - 1 / 10
    assert np.isnan(random_phase_spread([], gamma, f))


# ---------------------------------------------------------------- exact values of small tracks

def _quats(h):
    return heading_quaternion(h)


def test_displacements_take_every_lag_from_one_to_the_last_frame_and_refuse_others():
    t, com, q = track(n=11)
    for lag in (1, 10):
        par, perp = stats.displacements(com, q, lag)
        assert par.shape == (11 - lag,)
        assert par[0] == pytest.approx(0.01 * 0.005 * lag) and perp[0] == pytest.approx(0.002 * 0.005 * lag)
    for lag in (0, 11):
        with pytest.raises(ValueError, match=r"lag must be in \[1, 10\] frames, got " + str(lag)):
            stats.displacements(com, q, lag)


def test_rms_speed_of_a_zigzag_counts_the_lag_in_whole_frames():
    """x = +-a alternately every frame: over an odd lag the displacement is 2a, over an even
    one 0; tau is rounded to whole frames."""
    n, dt, a = 101, 0.01, 0.003
    t = 7.0 + np.arange(n) * dt                           # a track need not start at 0
    com = np.zeros((n, 3))
    com[:, 0] = a * (-1.0) ** np.arange(n)
    com[:, 2] = np.arange(n) * 1.0                      # height never counts
    assert stats.rms_velocity(t, com, 0.03) == pytest.approx(2 * a / 0.03)
    assert stats.rms_velocity(t, com, 0.021) == pytest.approx(0.0)        # 2 frames
    assert stats.rms_velocity(t, com, 0.001) == pytest.approx(2 * a / dt)  # at least one frame


def test_rotational_diffusion_of_a_steady_turn_is_the_fit_through_the_origin_of_its_lags():
    """phi = w t: <dphi^2> = w^2 tau^2 at every lag; with tau from 0.1 to 0.2 s in frames of
    0.1 s the lags are 1 and 2 frames, and the fit through the origin of 2 D tau gives
    D = w^2 (0.1^3 + 0.2^3) / (2 (0.1^2 + 0.2^2)) = 0.09 w^2.  A track of 0.5 s in frames of
    0.01 s caps the longest tau at T/5 = 0.1 s (one lag: D = w^2 0.1 / 2)."""
    w, dt = 0.8, 0.1
    t = 3.0 + np.arange(200) * dt
    assert stats.rotational_diffusion(t, _quats(w * t), 0.1, 0.2) == pytest.approx(0.09 * w * w)
    short = 3.0 + np.arange(51) * 0.01
    assert stats.rotational_diffusion(short, _quats(w * short), 0.1, 2.0) == pytest.approx(0.05 * w * w)


def test_heading_changes_are_over_non_overlapping_intervals():
    dt = 0.01
    t = np.arange(31) * dt
    h = 0.02 * np.arange(31)
    d = stats.heading_changes(t, _quats(h), 0.1)
    assert d.shape == (3,) and np.allclose(d, 0.2)


def test_jumps_are_the_changes_beyond_four_robust_sigmas_or_half_a_radian():
    changes = np.array([0.0, 0.1, -0.1, 0.2, -0.2, 0.1, 3.0, -0.45, 0.52, 0.8])
    # median 0.1, |d - median|: 0.1, 0, 0.2, 0.1, 0.3, 0, 2.9, 0.55, 0.42, 0.7 -> MAD 0.25,
    # 4 x 1.4826 x 0.25 = 1.48: only 3.0; shifted by 1 rad, the same jump
    assert stats.jump_mask(changes).tolist() == [False] * 6 + [True, False, False, False]
    assert stats.jump_mask(changes + 1.0).tolist() == stats.jump_mask(changes).tolist()
    tight = np.array([0.0, 0.1, -0.1, 0.1, -0.1, 0.0, 0.65, 2.0])
    # median 0.05, MAD 0.1: 0.593 -> 0.65 and 2.0 are jumps (a factor of 2.48 would spare 0.65)
    assert stats.jump_mask(tight).tolist() == [False] * 6 + [True, True]
    narrow = np.array([0.0, 0.01, -0.01, 0.01, 0.6, -0.45])
    # MAD 0.01: the floor of 0.5 rad decides (0.6 - 0.005 > 0.5, 0.455 < 0.5)
    assert stats.jump_mask(narrow).tolist() == [False, False, False, False, True, False]


def test_heading_change_statistics_of_a_known_heading():
    """Steps of +0.1 rad every 0.1 s with one jump of +2 rad: sigma 0 (the non-jumps alike),
    std of all the changes, one jump in 20 intervals of 0.1 s: 0.5 / s."""
    dt = 0.05
    steps = np.full(40, 0.05)
    steps[11] += 2.0
    h = np.concatenate([[0.0], np.cumsum(steps)])
    t = np.arange(41) * dt
    out = stats.heading_change_stats(t, _quats(h), 0.1)
    changes = np.full(20, 0.1)
    changes[5] += 2.0
    assert out["sigma_rad"] == pytest.approx(0.0, abs=1e-9)
    assert out["std_rad"] == pytest.approx(np.std(changes))
    assert out["jump_rate_hz"] == pytest.approx(1 / (20 * 0.1))
    too_short = stats.heading_change_stats(t[:3], _quats(h[:3]), 0.1)
    assert set(too_short) == {"sigma_rad", "std_rad", "jump_rate_hz"}
    assert all(np.isnan(v) for v in too_short.values())
    two = stats.heading_change_stats(t[:5], _quats(h[:5]), 0.1)          # two changes: enough
    assert two["std_rad"] == pytest.approx(0.0, abs=1e-9) and two["jump_rate_hz"] == 0.0


def test_mean_and_sem_of_small_samples():
    m, s = stats.mean_sem([1.0, 2.0, 3.0, 4.0])
    assert m == 2.5 and s == pytest.approx(np.sqrt(5 / 3) / 2)
    assert stats.mean_sem([1.0, np.nan, 3.0, np.inf]) == (2.0, pytest.approx(1.0))
    one = stats.mean_sem([5.0])
    assert one[0] == 5.0 and np.isnan(one[1])
    assert all(np.isnan(x) for x in stats.mean_sem([np.nan]))


def test_run_statistics_count_impacts_flights_and_phases_as_stated():
    """One rod of 2 s at 75 Hz (150 cycles): impacts after flights of 0.5, 2, 4 and 6 ms; the
    first is chatter (< 1 ms), the camera sees the last two (>= 3 ms)."""
    t, com, q = track(n=401, dt=0.005)
    run = {"t_s": t + 10.0, "com_m": com, "quat": q, "impact_t_s": np.array([0.1, 0.5, 1.0, 1.5]),
           "impact_phase_rad": np.array([3.0, 0.0, np.pi / 2, np.pi]),
           "impact_flight_s": np.array([0.5e-3, 2e-3, 4e-3, 6e-3])}
    out = stats.run_statistics(run, 75.0)
    assert out["duration_s"] == pytest.approx(2.0)
    assert out["impacts_per_cycle"] == pytest.approx(3 / 150)
    assert out["impacts_per_cycle_all"] == pytest.approx(4 / 150)
    assert out["impacts_per_cycle_camera"] == pytest.approx(2 / 150)
    assert out["mean_flight_cycles"] == pytest.approx(4e-3 * 75)
    assert out["impact_phase_spread"] == pytest.approx(1 - abs(np.exp(0j) + np.exp(0.5j * np.pi) - 1) / 3)
    assert out["v_parallel_m_s"] == pytest.approx(0.01) and out["v_perpendicular_m_s"] == pytest.approx(0.002)
    assert out["v_rms_m_s"] == pytest.approx(np.hypot(0.01, 0.002))
    assert out["upright_fraction"] == 0.0
    assert {f"heading_sigma_rad_{x}s" for x in ("0.1", "1", "5")} <= set(out)
    none = stats.run_statistics({**run, "impact_flight_s": np.zeros(4)}, 75.0)
    assert none["impacts_per_cycle"] == 0.0 and np.isnan(none["mean_flight_cycles"])


def test_random_phase_spread_does_not_depend_on_how_many_flights_share_a_value():
    one = stats.random_phase_spread([0.01], 3.0, 75.0)
    assert stats.random_phase_spread(np.full(9000, 0.01), 3.0, 75.0) == pytest.approx(one, rel=1e-12)
    assert np.isnan(stats.random_phase_spread([], 3.0, 75.0))
    assert stats.phase_spread([0.0, np.pi]) == pytest.approx(1.0) and np.isnan(stats.phase_spread([]))


def test_axis_velocity_autocorrelation_refuses_lags_outside_the_track():
    t, com, q = track(n=101, dt=0.01)
    for lags in ([0.0], [0.99]):
        with pytest.raises(ValueError, match="lags_s must lie in"):
            stats.axis_velocity_autocorrelation(t, com, q, lags, window_s=0.02)


def test_axis_velocity_autocorrelation_follows_the_axis_as_it_turns():
    """Along the axis the velocity oscillates with a period of 0.5 s, across it with 2 s, while
    the axis turns at 0.3 rad/s: at a lag of 0.25 s the along correlation is cos(pi) = -1 and
    the across one cos(pi / 4) (a track that starts at t = 4 s)."""
    dt, n = 0.001, 20001
    t = 4.0 + np.arange(n) * dt
    h = 0.3 * t
    along, across = np.cos(2 * np.pi * t / 0.5), np.cos(2 * np.pi * t / 2.0)
    v = along[:, None] * np.stack([np.cos(h), np.sin(h)], 1) + across[:, None] * np.stack([-np.sin(h), np.cos(h)], 1)
    com = np.zeros((n, 3))
    com[1:, :2] = np.cumsum(0.5 * (v[1:] + v[:-1]) * dt, 0)
    out = stats.axis_velocity_autocorrelation(t, com, _quats(h), [0.25], window_s=0.004)
    assert out["lag_s"][0] == pytest.approx(0.25)
    assert out["along"][0] == pytest.approx(-1.0, abs=0.02)
    assert out["across"][0] == pytest.approx(np.cos(np.pi / 4), abs=0.02)


def test_summary_of_a_gamma_composes_the_runs_statistics_as_documented():
    """Two runs at Gamma = 2 with known tracks and impacts: every entry of the row against the
    runs' own statistics (mean and sem over seeds, in mm/s where velocities; impacts pooled)."""
    runs = []
    for k, (vp, flights, phases) in enumerate(((0.01, [2e-3, 4e-3, 0.5e-3], [0.0, 1.0, 2.0]),
                                                (0.02, [5e-3, 6e-3], [np.pi / 2, np.pi]))):
        t, com, q = track(n=401, dt=0.005, v_par=vp, v_perp=0.001 * (k + 1))
        runs.append({"t_s": t + 1.0, "com_m": com, "quat": q, "impact_t_s": np.arange(len(flights)) * 0.3,
                     "impact_phase_rad": np.array(phases), "impact_flight_s": np.array(flights)})
    row = stats.summarize({2.0: runs}, 75.0)[0]
    st = [stats.run_statistics(r, 75.0) for r in runs]
    assert row["gamma"] == 2.0 and row["n_seeds"] == 2 and row["duration_s"] == pytest.approx(2.0)
    for key, name in (("v_parallel_m_s", "v_parallel"), ("v_perpendicular_m_s", "v_perpendicular"),
                      ("v_rms_m_s", "v_rms")):
        m, s = stats.mean_sem([x[key] for x in st])
        assert row[f"{name}_mm_s"] == pytest.approx(1e3 * m) and row[f"{name}_sem_mm_s"] == pytest.approx(1e3 * s)
    assert row["v_parallel_mm_s"] == pytest.approx(15.0)
    for key, sem in (("rotational_diffusion_rad2_s", "rotational_diffusion_sem_rad2_s"),
                     ("perpendicular_spread", "perpendicular_spread_sem"), ("upright_fraction", "upright_fraction_sem"),
                     ("heading_std_rad_1s", "heading_std_rad_1s_sem")):
        m, s = stats.mean_sem([x[key] for x in st])
        assert row[key] == pytest.approx(m, nan_ok=True) and row[sem] == pytest.approx(s, nan_ok=True)
    ipc = (2 / 150 + 2 / 150) / 2
    assert row["impacts_per_cycle"] == pytest.approx(ipc) and row["cycles_between_impacts"] == pytest.approx(1 / ipc)
    assert row["impacts_per_cycle_all"] == pytest.approx((3 / 150 + 2 / 150) / 2)
    assert row["impacts_per_cycle_camera"] == pytest.approx((1 / 150 + 2 / 150) / 2)
    a_w = 2.0 * 9.81 / (2 * np.pi * 75.0)
    assert row["v_parallel_over_a_omega"] == pytest.approx(15e-3 / a_w)
    assert row["impact_phase_spread"] == pytest.approx(stats.phase_spread([0.0, 1.0, np.pi / 2, np.pi]))
    assert row["impact_phase_spread_camera"] == pytest.approx(stats.phase_spread([1.0, np.pi / 2, np.pi]))
    assert row["random_phase_spread_camera"] == pytest.approx(stats.random_phase_spread([4e-3, 5e-3, 6e-3], 2.0, 75.0))
    strict = stats.summarize({2.0: runs}, 75.0, min_flight_s=4.5e-3)[0]     # the chatter bound is passed on
    assert strict["impacts_per_cycle"] == pytest.approx((0 / 150 + 2 / 150) / 2)
    assert strict["impact_phase_spread"] == pytest.approx(stats.phase_spread([np.pi / 2, np.pi]))
    still = stats.summarize({0.0: [{**runs[0], "impact_flight_s": np.zeros(3)}]}, 75.0)[0]
    assert still["cycles_between_impacts"] == float("inf") and np.isnan(still["v_parallel_over_a_omega"])

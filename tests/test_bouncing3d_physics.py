"""Validation of the bouncing rod against theory and the paper (Fig. 1 text).

Quick tests use a few seeds and seconds; the slow ones (--runslow) repeat the
convergence and scale checks with more statistics.
"""

from functools import lru_cache

import numpy as np
import pytest

from bouncing3d.experiments.convergence import convergence
from bouncing3d.bullet import EngineSettings
from bouncing3d.rod import Rod
from bouncing3d.run import RunConfig, simulate
from bouncing3d.stats import drift_velocity, mean_sem
from helpers import bouncing_ball_flights


@lru_cache(maxsize=16)      # every world of this file: none simulated twice, in any order
def drifts(config):
    """Per-seed (parallel, perpendicular) drift [m/s], arrays of shape (n_seeds,); a world
    simulated once per process (the Gamma = 2 and 4 runs serve two tests, the polar rod's at
    Gamma = 3 two more, each pair in one xdist group)."""
    v = np.array([drift_velocity(r.t_s, r.com_m, r.quat) for r in simulate(config)])
    v.flags.writeable = False
    return v[:, 0], v[:, 1]


def agree(a, b, n_sigma=3.0):
    """Two samples of per-seed values agree within n_sigma combined standard errors."""
    (ma, sa), (mb, sb) = mean_sem(a), mean_sem(b)
    return abs(ma - mb) <= n_sigma * np.hypot(sa, sb), (ma, sa, mb, sb)


@pytest.mark.heavy
@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.95])
def test_below_gamma_one_the_rod_never_leaves_the_plate_nor_moves(gamma):
    rod = Rod()
    for r in simulate(RunConfig(gamma=gamma, duration_s=2.0, seeds=(0, 1))):     # both tie-breaks
        assert len(r.liftoff_t_s) == 0 and len(r.impact_t_s) == 0
        assert np.abs(r.com_m[:, 2] - rod.radius_m).max() < 1e-6       # < 0.02 % of d
        assert np.abs(r.com_m[:, :2] - r.com_m[0, :2]).max() < 1e-6    # 1 um in 2 s


@pytest.mark.parametrize("gamma", [2.0, 3.0])
def test_inelastic_rod_takes_off_when_the_plate_acceleration_is_minus_g(gamma):
    """e = 0: the rod sticks on landing and leaves when g_eff changes sign, at
    the phase asin(1/Gamma).  Detection is at the end of a step (1.35 degrees at
    75 Hz and 5e-5 s), hence a one-sided window of 4 degrees.  The theory is
    for a flat plate, hence no roughness (a tilted landing can rock the rod
    off one end at another phase)."""
    r = simulate(RunConfig(gamma=gamma, duration_s=0.5, seeds=(1,),
                           rod=Rod(restitution=0.0, restitution_law="constant",
                                   roughness_slope_rad=0.0)))[0]
    phase_deg = np.degrees((2 * np.pi * 75.0 * r.liftoff_t_s) % (2 * np.pi))
    expected = np.degrees(np.arcsin(1 / gamma))
    assert len(phase_deg) >= 30
    assert np.all(phase_deg - expected >= 0.0)
    assert np.all(phase_deg - expected < 4.0)


def test_without_friction_there_is_no_horizontal_motion():
    """On an ideal flat plate (no roughness) nothing is horizontal but friction."""
    for r in simulate(RunConfig(gamma=4.0, duration_s=3.0, seeds=(0, 1),
                                rod=Rod(lateral_friction=0.0, roughness_slope_rad=0.0))):
        assert len(r.impact_t_s) > 100
        assert np.abs(r.com_m[:, :2] - r.com_m[0, :2]).max() < 1e-6


SEEDS = tuple(range(8))


@pytest.mark.heavy
@pytest.mark.xdist_group("drift_gamma_3")
@pytest.mark.parametrize("tie_break", ["alternate", "plus"])
def test_symmetric_rod_has_no_drift_and_polar_rod_drifts_to_its_light_end(tie_break):
    """Over the seeds and seed by seed; "plus" builds every rod the same way, so a bias of
    the collision shape toward one end cannot cancel between seeds, and the per-seed bound
    (four seed-to-seed deviations of the polar rod: the noise of an 8 s mean) catches a bias
    that alternates with the seeds."""
    sym, _ = drifts(RunConfig(gamma=3.0, duration_s=8.0, seeds=SEEDS, tie_break=tie_break,
                              rod=Rod(com_offset_fraction=0.0)))
    pol, _ = drifts(RunConfig(gamma=3.0, duration_s=8.0, seeds=SEEDS, tie_break=tie_break))
    ms, ss = mean_sem(sym)
    mp, sp = mean_sem(pol)
    assert abs(ms) < 3 * ss
    assert np.abs(sym).max() < 4 * np.std(pol, ddof=1), "every symmetric seed within its noise of 0"
    assert mp > 10 * sp and mp > 20 * abs(ms)


@pytest.mark.heavy
@pytest.mark.xdist_group("drift_gamma_2_4")
@pytest.mark.parametrize("gamma", [2.0, 4.0])
def test_polar_rod_drifts_toward_light_end_with_zero_mean_sideways(gamma):
    par, perp = drifts(RunConfig(gamma=gamma, duration_s=6.0, seeds=SEEDS))
    assert np.all(par > 0)
    m, s = mean_sem(par)
    assert m > 10 * s
    mq, sq = mean_sem(perp)
    assert abs(mq) < max(3 * sq, 0.05 * m)


@pytest.mark.heavy
@pytest.mark.xdist_group("drift_gamma_2_4")
def test_drift_grows_with_gamma():
    lo, _ = drifts(RunConfig(gamma=2.0, duration_s=6.0, seeds=SEEDS))
    hi, _ = drifts(RunConfig(gamma=4.0, duration_s=6.0, seeds=SEEDS))
    (ml, sl), (mh, sh) = mean_sem(lo), mean_sem(hi)
    assert mh - ml > 3 * np.hypot(sl, sh)


@pytest.mark.heavy
def test_initial_heading_does_not_matter():
    kw = dict(gamma=3.0, duration_s=6.0, seeds=SEEDS, tilt_rad=0.02)
    a, _ = drifts(RunConfig(heading_rad=0.0, **kw))
    b, _ = drifts(RunConfig(heading_rad=2.2, **kw))
    ok, vals = agree(a, b)
    assert ok, vals


@pytest.mark.heavy
@pytest.mark.xdist_group("drift_gamma_3")
def test_internal_length_scale_does_not_matter():
    a, _ = drifts(RunConfig(gamma=3.0, duration_s=8.0, seeds=SEEDS))      # the polar rod above
    b, _ = drifts(RunConfig(gamma=3.0, duration_s=8.0, seeds=SEEDS,
                            settings=EngineSettings(length_scale=1000.0)))
    ok, vals = agree(a, b)
    assert ok, vals


@pytest.mark.slow
@pytest.mark.parametrize("scale", [300.0, 1000.0])
@pytest.mark.parametrize("gamma", [3.0, 5.0])
def test_internal_length_scale_does_not_matter_long(gamma, scale):
    seeds = tuple(range(16))
    a, _ = drifts(RunConfig(gamma=gamma, duration_s=20.0, seeds=seeds))
    b, _ = drifts(RunConfig(gamma=gamma, duration_s=20.0, seeds=seeds,
                            settings=EngineSettings(length_scale=scale)))
    ok, vals = agree(a, b)
    assert ok, vals


@pytest.mark.heavy
def test_halving_the_time_step_at_gamma_3_changes_the_drift_by_less_than_its_error_or_ten_percent():
    """The quick version of the slow test below: one Gamma, 4 seeds x 10 s."""
    res = convergence(RunConfig(gamma=3.0, duration_s=10.0, seeds=tuple(range(4))))
    v = res["v_parallel_mm_s"]
    assert abs(v["coarse"]) > 10.0, v
    assert abs(v["change"]) < max(v["change_sem"], 0.1 * abs(v["coarse"])), v


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [2.0, 3.0, 5.0])
def test_halving_the_time_step_changes_the_drift_by_less_than_its_error_or_ten_percent(gamma):
    res = convergence(RunConfig(gamma=gamma, duration_s=30.0, seeds=tuple(range(8))))
    v = res["v_parallel_mm_s"]
    assert abs(v["change"]) < max(v["change_sem"], 0.1 * abs(v["coarse"])), v


@pytest.mark.parametrize("gamma", [2.0, 3.0, 4.0])
def test_a_completely_inelastic_flat_rod_flies_as_the_inelastic_ball(gamma):
    """e = 0, no roughness: the lying rod rides the plate, leaves when its deceleration reaches
    g and lands flat, like the completely inelastic ball (at Gamma = 4 its flights alternate
    between two lengths, the ball's period doubling, and a hard landing may leave a rebound of
    a step or two, below the statistics' 1 ms); mean flight within two time steps, each flight
    within six of one of the ball's."""
    rod = Rod(restitution=0.0, restitution_law="constant", roughness_slope_rad=0.0)
    cfg = RunConfig(gamma=gamma, duration_s=1.0, seeds=(0,), rod=rod)
    from bouncing3d.stats import impact_mask
    flights = np.asarray(simulate(cfg)[0].impact_flight_s)[2:]
    flights = flights[impact_mask(flights)]      # the impacts of the statistics: flights of 1 ms or more
    ball = bouncing_ball_flights(gamma, 0.0)[4:]
    dt = cfg.settings.time_step_s
    assert flights.size > 50
    assert abs(flights.mean() - ball.mean()) < 2 * dt, (flights.mean(), ball.mean())
    nearest = np.min(np.abs(flights[:, None] - np.unique(np.round(ball, 7))[None]), axis=1)
    assert np.max(nearest) < 6 * dt, np.max(nearest)

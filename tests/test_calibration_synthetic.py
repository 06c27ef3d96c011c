"""The 2D free rod's exact statistics against its own simulation, and the synthetic round
trip: tracks made by reduced2d's kernel with known F, V, gamma are fitted back."""
import functools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from calibration import fit, model, targets
from reduced2d.params import RunParams
from reduced2d.experiments.single import (free_rod_tracks, stationary_axial_moments,
                              stationary_heading_variance, stationary_perpendicular_variance)

SAMPLE = 0.23          # t0; 23 steps of 0.01, incommensurate with tau_xi = 0.6 (all phases)
TRUE = {"drive_mean": 0.06, "drive_variance": 0.02, "friction": 1.0}
TAUS = (0.23, 0.69, 1.38, 2.76, 6.9, 13.8, 27.6)   # t0


@functools.lru_cache(maxsize=None)
def free_tracks(F, V, gamma, tau_noise, n_rods=256, n_samples=800, dt=0.01, seed=1,
                discard=10.0, perpendicular_variance=0.0, torque_variance=0.0):
    """targets.Tracks of free 2D rods from reduced2d.experiments.single.free_rod_tracks, the first
    ``discard`` t0 (the transient from rest) dropped."""
    p = model.model_params(F, V, gamma, tau_noise, perpendicular_variance=perpendicular_variance,
                           torque_variance=torque_variance)
    t, pos, ang = free_rod_tracks(p, RunParams(dt=dt), n_rods, SAMPLE, n_samples, seed=seed)
    k = int(np.ceil(discard / SAMPLE))
    return targets.from_free_rods(t[k:] - t[k], pos[k:], ang[k:])


def spectral_variance(V, gamma, tau_xi, tau):
    """int S_f |H|^2 (2 - 2 cos w tau) / w^2 dw / 2 pi, S_f = V tau_xi sinc^2(w tau_xi / 2)."""
    f = lambda w: (V * tau_xi * np.sinc(w * tau_xi / 2 / np.pi) ** 2 / (gamma ** 2 + w ** 2)
                   * (2 - 2 * np.cos(w * tau)) / w ** 2 / np.pi)
    return quad(f, 0, np.inf, limit=4000, epsabs=0, epsrel=1e-10)[0]


@pytest.mark.parametrize("V,gamma,tau_xi", [(0.16, 2.0, 0.6), (0.01, 0.3, 1.5), (1.0, 20.0, 0.05)])
def test_stationary_variance_equals_the_spectral_integral(V, gamma, tau_xi):
    taus = np.array([0.05, 0.6, 1.0, 7.3, 40.0])
    _, var = stationary_axial_moments(model.model_params(0.1, V, gamma, tau_xi), taus)
    ref = [spectral_variance(V, gamma, tau_xi, t) for t in taus]
    np.testing.assert_allclose(var, ref, rtol=2e-6)


def test_long_tau_limit_is_diffusive_with_V_tau_xi_over_gamma_squared():
    p = model.model_params(0.1, 0.05, 1.5, 0.6)
    taus = np.array([2000.0, 4000.0])
    _, var = stationary_axial_moments(p, taus)
    slope = (var[1] - var[0]) / (taus[1] - taus[0])
    assert slope == pytest.approx(0.05 * 0.6 / 1.5 ** 2, rel=1e-9)


def _per_rod(tracks, lag, which):
    """Per-rod statistic; variances about the mean over all rods (a rod's own mean over a
    short track would bias them low at long lags)."""
    d = [targets.displacements(p, h, lag) for p, h in zip(tracks.positions, tracks.headings)]
    pooled = np.mean([a.mean() for a, _, _ in d])
    return np.array([{"mean": a.mean(), "var_par": ((a - pooled) ** 2).mean(),
                      "var_perp": (b * b).mean(), "turn": (t * t).mean()}[which] for a, b, t in d])


@pytest.mark.parametrize("lag", [1, 5, 20, 100])
def test_axial_moments_match_free_rod_simulation(lag):
    F, V, g, tx = TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6
    tr = free_tracks(F, V, g, tx)
    tau = lag * tr.dt
    mean, var = stationary_axial_moments(model.model_params(F, V, g, tx), [tau])
    for which, theory in (("mean", mean[0]), ("var_par", var[0])):
        x = _per_rod(tr, lag, which)
        sem = x.std(ddof=1) / np.sqrt(x.size)
        assert sem < 0.05 * theory                 # the comparison is sharp enough to fail
        assert abs(x.mean() - theory) < 4 * sem, (which, x.mean(), theory, sem)


@pytest.mark.parametrize("lag", [2, 20, 80])
def test_optional_noise_terms_match_free_rod_simulation(lag):
    """Each term alone (with both on, the turning axis mixes the axial noise into the
    perpendicular displacement, which the fixed-axis formula leaves out on purpose)."""
    g, tx = 1.0, 0.6
    perp = free_tracks(0.0, 0.0, g, tx, n_samples=450, perpendicular_variance=0.01, seed=3)
    turn = free_tracks(0.0, 0.0, g, tx, n_samples=450, torque_variance=0.003, seed=4)
    tau = lag * perp.dt
    for tr, which, theory in (
            (perp, "var_perp", stationary_perpendicular_variance(
                model.model_params(0, 0, g, tx, perpendicular_variance=0.01), [tau])[0]),
            (turn, "turn", stationary_heading_variance(
                model.model_params(0, 0, g, tx, torque_variance=0.003), [tau])[0])):
        x = _per_rod(tr, lag, which)
        sem = x.std(ddof=1) / np.sqrt(x.size)
        assert sem < 0.06 * theory
        assert abs(x.mean() - theory) < 4 * sem, (which, x.mean(), theory, sem)


def test_mixture_cdf_is_a_distribution_with_the_model_moments():
    p = model.model_params(0.1, 0.05, 1.0, 0.6)
    tau = 0.9
    mean, sd = model.axial_mean_sd(p, [tau])
    x = np.linspace(mean[0] - 12 * sd[0], mean[0] + 12 * sd[0], 20001)
    pdf = model.axial_pdf(p, tau, x)
    assert np.trapezoid(pdf, x) == pytest.approx(1, abs=1e-8)
    assert np.trapezoid(pdf * x, x) == pytest.approx(mean[0], rel=1e-8)
    assert np.sqrt(np.trapezoid(pdf * (x - mean[0]) ** 2, x)) == pytest.approx(sd[0], rel=1e-7)
    np.testing.assert_allclose(np.gradient(model.axial_cdf(p, tau, x), x), pdf, atol=1e-3 * pdf.max())


@functools.lru_cache(maxsize=None)
def _round_trip():
    tr = free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6)
    return fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, noise_time=0.6, n_boot=30))


def test_synthetic_round_trip_recovers_F_V_gamma_within_errors():
    row = _round_trip()
    for k, true in TRUE.items():
        err = row[k + "_err"]
        assert 0 < err < 0.25 * true, (k, err)          # errors small enough to mean something
        assert abs(row[k] - true) < 3 * err, (k, row[k], true, err)
    assert row["noise_time"] == 0.6 and row["noise_time_err"] is None
    assert row["chi2"] < 3 * row["dof"]
    assert max(m["ks"] for m in row["misfit"]) < 0.02


ROW_ENTRIES = {"n_seeds", "locked_seeds", "dropped_seeds", "seed_drifts", "drift", "drift_err", "diffusivity",
               "diffusivity_err", "rotational_diffusion", "rotational_diffusion_err", "chi2", "dof", "axial_taus",
               "heading_chi2", "perpendicular_chi2", "sideways_rule", "aspect_ratio", "at_bound", "misfit",
               "statistics"}
CHANNELS = ("drive_mean", "drive_variance", "friction", "noise_time", "perpendicular_variance",
            "friction_perpendicular", "torque_variance", "friction_rotational", "heading_jump_rate")


def test_a_row_holds_its_entries_and_the_drift_and_diffusivity_of_its_channels():
    """Every entry of a calibration row, the long-time drift F / gamma and diffusivity
    V tau_xi / (2 gamma^2) of its channels, the statistics at the row's taus, no error at a bound
    (a fit of its own, not the cached round trip, so that the row is made under this test)."""
    row = fit.fit_gamma(free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6),
                        fit.FitSettings(taus=TAUS, noise_time=0.6, n_boot=8))
    assert set(row) == ROW_ENTRIES | set(CHANNELS) | {c + "_err" for c in CHANNELS}
    F, V, g, tx = (row[k] for k in CHANNELS[:4])
    assert row["drift"] == pytest.approx(F / g, rel=1e-12)
    assert row["diffusivity"] == pytest.approx(V * tx / (2 * g ** 2), rel=1e-12)
    assert row["aspect_ratio"] == 2.0 and row["dropped_seeds"] == [] and row["locked_seeds"] == 0
    assert row["statistics"]["tau"] == pytest.approx(list(TAUS), rel=1e-9)
    assert set(row["statistics"]) == {"tau"} | {k + e for k in ("mean_par", "sd_par", "msd_turn", "var_perp",
                                                                 "var_side") for e in ("", "_se")}
    assert row["at_bound"] and all(row[name + "_err"] is None for name in row["at_bound"])
    assert all(row[c + "_err"] > 0 for c in ("drive_mean", "drive_variance", "friction"))
    assert 0 < row["drift_err"] < row["drift"] and 0 < row["diffusivity_err"] < row["diffusivity"]


def test_a_slow_diffusing_rod_is_not_phase_locked():
    """Locked means no drift AND no motion: slow rods (drifts below 0.043 d/t0) whose rms speed
    (above 0.096) is above the threshold (0.05 A w = 0.07 here) stay in the fit."""
    tr = free_tracks(0.02, 0.05, TRUE["friction"], 0.6, n_rods=16, n_samples=400, seed=5)
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS[:4], n_boot=5), plate_speed=1.4)
    assert row["locked_seeds"] == 0 and "excluded" not in row


def test_a_wrong_fixed_friction_is_seen_in_chi2():
    tr = free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6)
    right = _round_trip()
    wrong = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, free=("drive_mean", "drive_variance"), friction=8.0,
                                              noise_time=0.6, n_boot=5))
    assert wrong["chi2"] > 10 * right["chi2"]


def test_phase_locked_seeds_exclude_the_gamma():
    tr = free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6, n_rods=16, n_samples=400, seed=5)
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS[:4], n_boot=5), plate_speed=10.0)
    assert row["locked_seeds"] == 16 and "phase-locked" in row["excluded"] and "drive_mean" not in row
    kept = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS[:4], n_boot=5), plate_speed=0.1)
    assert kept["locked_seeds"] == 0 and "excluded" not in kept


def test_a_minority_of_locked_seeds_is_left_out_of_the_fit():
    tr = free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6, n_rods=16, n_samples=400, seed=5)
    still = np.zeros_like(tr.positions[0])
    mixed = targets.Tracks(tr.dt, tr.positions + [still, still], tr.headings + [tr.headings[0]] * 2,
                           list(range(18)))
    s = fit.FitSettings(taus=TAUS[:4], n_boot=5)
    clean = fit.fit_gamma(tr, s, plate_speed=0.2)
    row = fit.fit_gamma(mixed, s, plate_speed=0.2)
    assert row["locked_seeds"] == 2 and row["dropped_seeds"] == [16, 17]
    assert row["drive_mean"] == clean["drive_mean"] and row["drive_variance"] == clean["drive_variance"]
    kept = fit.fit_gamma(mixed, s)             # no plate speed: nothing is called locked
    assert kept["drift"] < 0.95 * clean["drift"]


@pytest.mark.heavy
def test_bootstrap_errors_equal_the_spread_of_fits_over_independent_data():
    """Ten independent data sets of 24 rods: the spread of the fitted values over them
    equals the bootstrap error of one fit (measured 0.95-1.05); errors inflated or hidden
    twofold fall outside (0.6, 1.6)."""
    fits = [fit.fit_gamma(free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6,
                                      n_rods=24, seed=200 + k),
                          fit.FitSettings(taus=TAUS, noise_time=0.6, n_boot=30)) for k in range(10)]
    for key in TRUE:
        spread = np.std([r[key] for r in fits], ddof=1)
        error = np.median([r[key + "_err"] for r in fits])
        assert 0.6 < spread / error < 1.6, (key, spread, error)


@pytest.mark.slow
def test_bootstrap_errors_cover_the_truth_with_eight_long_seeds():
    """The regime of the shipped default: 8 seeds x 60 s (2700 t0) at the Gamma = 2 values.
    Over 8 independent data sets the rms of (fit - true) / err must be near 1 (measured
    0.79-0.83): errors neither hidden nor inflated."""
    true = {"drive_mean": 0.057, "drive_variance": 0.0063, "friction": 0.97}
    taus = tuple(np.array([0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5]) / 0.0220277)
    z = []
    for seed in range(8):
        tr = free_tracks(true["drive_mean"], true["drive_variance"], true["friction"], 0.6, n_rods=8,
                         n_samples=11800, seed=100 + seed, discard=11.5)
        r = fit.fit_gamma(tr, fit.FitSettings(taus=taus, n_boot=100))
        z.append([(r[k] - t) / r[k + "_err"] for k, t in true.items()])
    rms = np.sqrt(np.mean(np.square(z), axis=0))
    assert np.all((rms > 0.5) & (rms < 1.6)), rms


@pytest.mark.parametrize("lag", [5, 40])
def test_heading_jumps_match_their_variance(lag):
    """Jumps alone (rate lambda, kick gamma_r/I x u, u uniform in (-pi, pi)): the heading
    variance is lambda pi^2/3 (tau - (1 - exp(-k tau)) / k), k = gamma_r / I."""
    rate, k = 0.05, 0.5
    p = model.model_params(0.0, 0.0, 1.0, 0.6, friction_rotational=k * model.model_params(
        0, 0, 1, 0.6).inertia, heading_jump_rate=rate)
    t, pos, ang = free_rod_tracks(p, RunParams(dt=0.01), 256, SAMPLE, 1200, seed=6)
    k0 = int(np.ceil(20.0 / SAMPLE))
    tr = targets.from_free_rods(t[k0:] - t[k0], pos[k0:], ang[k0:])
    x = _per_rod(tr, lag, "turn")
    theory = model.jump_heading_variance(rate, k, [lag * tr.dt])[0]
    sem = x.std(ddof=1) / np.sqrt(x.size)
    assert sem < 0.1 * theory
    assert abs(x.mean() - theory) < 4 * sem, (x.mean(), theory, sem)


def test_no_jump_rate_draws_nothing_more():
    """heading_jump_rate = 0 leaves runs exactly as before jumps existed."""
    p0 = model.model_params(0.06, 0.02, 1.0, 0.6, torque_variance=0.003)
    p1 = model.model_params(0.06, 0.02, 1.0, 0.6, torque_variance=0.003, heading_jump_rate=0.0)
    a = free_rod_tracks(p0, RunParams(dt=0.01), 8, SAMPLE, 50, seed=2)
    b = free_rod_tracks(p1, RunParams(dt=0.01), 8, SAMPLE, 50, seed=2)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    c = free_rod_tracks(model.model_params(0.06, 0.02, 1.0, 0.6, torque_variance=0.003,
                                           heading_jump_rate=0.5), RunParams(dt=0.01), 8, SAMPLE, 50, seed=2)
    assert not np.array_equal(a[2], c[2])


def test_sideways_path_is_the_displacement_across_a_fixed_axis_and_zero_along_a_turning_one():
    """Axis held fixed at 0.3 rad: the sideways path is the perpendicular displacement.  A
    rod moving along its own turning axis (a circle of radius 5) travels nothing sideways,
    though its displacement across the initial axis reaches the diameter (a chord resolved
    on the axis at its start leaves R dphi^2 / 2 per step: R pi dphi / 2 in all)."""
    rng = np.random.default_rng(0)
    pos = np.cumsum(rng.normal(size=(200, 2)), axis=0)
    head = np.full(200, 0.3)
    _, perp, _ = targets.displacements(pos, head, 7)
    side = targets.sideways_path(pos, head)
    np.testing.assert_allclose(side[7:] - side[:-7], perp, atol=1e-12)
    phi = np.linspace(0, np.pi, 20001)
    circle = 5 * np.stack([np.sin(phi), 1 - np.cos(phi)], axis=1)
    path = targets.sideways_path(circle, phi)
    assert path[-1] == pytest.approx(5 * np.pi * (phi[1] - phi[0]) / 2, rel=1e-3)
    assert targets.displacements(circle, phi, phi.size - 1)[1][0] == pytest.approx(10.0)


SIDE = {"perpendicular_variance": 2e-4, "friction_perpendicular": 0.05}


@functools.lru_cache(maxsize=None)
def _sideways_tracks(torque_variance=0.0, perpendicular_variance=SIDE["perpendicular_variance"],
                     seed=7):
    p = model.model_params(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6,
                           perpendicular_variance=perpendicular_variance, torque_variance=torque_variance,
                           friction_perpendicular=SIDE["friction_perpendicular"])
    t, pos, ang = free_rod_tracks(p, RunParams(dt=0.01), 128, SAMPLE, 2400, seed=seed)
    k = int(np.ceil(100.0 / SAMPLE))          # a few sideways relaxation times
    return targets.from_free_rods(t[k:] - t[k], pos[k:], ang[k:])


def test_sideways_fit_recovers_the_friction_across_the_axis():
    """Free rods whose sideways velocity relaxes 20 times slower than the axial one (a rod
    that rolls): the fit gets perpendicular_friction and perpendicular_variance back
    within errors, and an isotropic rod (friction across = along) is told apart."""
    taus = TAUS + (69.0,)
    row = fit.fit_gamma(_sideways_tracks(), fit.FitSettings(taus=taus, n_boot=30,
                                                            perp_tau_max=taus[-1]))
    for k, true in SIDE.items():
        err = row[k + "_err"]
        assert 0 < err < 0.3 * true, (k, err)
        assert abs(row[k] - true) < 3 * err, (k, row[k], true, err)
    assert row["friction_perpendicular"] < 0.1 * row["friction"]
    assert row["sideways_rule"] == "rolling"


def test_a_rod_that_turns_within_its_sideways_relaxation_keeps_the_isotropic_rule():
    """Torque noise that turns the axis by ~1 rad^2 per 1/gamma_perp: the small-turn
    sideways fit does not apply; the friction across is gamma, as for the tumblers."""
    tr = _sideways_tracks(torque_variance=0.05)
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, n_boot=5, perp_tau_max=TAUS[-1]))
    assert 2 * row["rotational_diffusion"] / SIDE["friction_perpendicular"] > fit.SMALL_TURN_RAD2
    assert row["sideways_rule"] == "isotropic"
    assert row["friction_perpendicular"] == row["friction"]


@pytest.mark.parametrize("lag", [20, 150])
def test_turning_axis_feeds_the_sideways_path_as_turning_variance_says(lag):
    """Torque noise and no sideways noise: the sideways path of a rod moving along its
    turning axis has the fixed-axis variance with the force variance of
    fit.turning_variance (small turns)."""
    vt = 2e-3
    tr = _sideways_tracks(torque_variance=vt, perpendicular_variance=0.0)
    params = {"drive_mean": TRUE["drive_mean"], "drive_variance": TRUE["drive_variance"], "friction": TRUE["friction"],
              "noise_time": 0.6, "torque_variance": vt}
    params["friction_rotational"] = model.model_params(0, 0, TRUE["friction"], 0.6).friction_rotational
    # small turns within the sideways relaxation time
    assert 2 * fit.rotational_diffusion(params) / SIDE["friction_perpendicular"] < 0.3
    theory = fit.turning_variance(params, 2.0) * model.unit_perpendicular_variance(
        SIDE["friction_perpendicular"], 0.6, [lag * tr.dt])[0]
    x = np.array([np.mean((s[lag:] - s[:-lag]) ** 2) for s in
                  (targets.sideways_path(p, h) for p, h in zip(tr.positions, tr.headings))])
    sem = x.std(ddof=1) / np.sqrt(x.size)
    assert sem < 0.1 * theory
    assert abs(x.mean() - theory) < 4 * sem, (x.mean(), theory, sem)


@functools.lru_cache(maxsize=None)
def _heading_row(rate):
    """The fit of free rods with torque noise whose rotational friction relaxes at ``rate`` / t0."""
    inertia = model.model_params(0, 0, 1, 0.6).inertia
    p = model.model_params(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6, torque_variance=2e-3,
                           friction_rotational=rate * inertia)
    t, pos, ang = free_rod_tracks(p, RunParams(dt=0.01), 128, SAMPLE, 800, seed=11)
    k = int(np.ceil(10.0 / SAMPLE))
    tr = targets.from_free_rods(t[k:] - t[k], pos[k:], ang[k:])
    return fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, n_boot=30)), inertia


def test_a_rotational_friction_inside_its_bounds_is_recovered_with_an_honest_error():
    row, inertia = _heading_row(0.3)
    assert row["at_bound"] == []
    err = row["friction_rotational_err"]
    assert 0 < err < 0.5 * row["friction_rotational"]
    assert abs(row["friction_rotational"] - 0.3 * inertia) < 3 * err
    assert abs(row["torque_variance"] - 2e-3) < 3 * row["torque_variance_err"]


def test_a_rotational_friction_beyond_its_bound_is_flagged_without_an_error():
    row, inertia = _heading_row(6.0)
    assert row["at_bound"] == ["friction_rotational"]
    assert row["friction_rotational"] == pytest.approx(fit.HEADING_RATE_BOUNDS[1] * inertia, rel=1e-3)
    assert row["friction_rotational_err"] is None


def test_a_free_noise_time_is_recovered_within_errors():
    """tau_noise fitted (started at 1 t0) from rods whose noise is redrawn every 2 t0."""
    tr = free_tracks(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 2.0)
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, n_boot=30, noise_time=1.0,
                                            free=("drive_mean", "drive_variance", "friction", "noise_time")))
    err = row["noise_time_err"]
    assert 0 < err < 0.2 * 2.0
    assert abs(row["noise_time"] - 2.0) < 3 * err, (row["noise_time"], err)
    for k, true in TRUE.items():
        assert abs(row[k] - true) < 3 * row[k + "_err"], (k, row[k], true)


JUMPING = {"torque_variance": 2e-3, "relaxation": 0.5, "heading_jump_rate": 0.05}


@functools.lru_cache(maxsize=None)
def _jumping_row():
    """The fit (jumps counted over 4.5 t0, as the shipped calibration's 0.1 s) of free rods
    with torque noise and heading jumps (JUMPING), and their true D_r [rad^2/t0]."""
    inertia = model.model_params(0, 0, 1, 0.6).inertia
    true = {"torque_variance": JUMPING["torque_variance"], "noise_time": 0.6,
            "friction_rotational": JUMPING["relaxation"] * inertia,
            "heading_jump_rate": JUMPING["heading_jump_rate"]}
    p = model.model_params(TRUE["drive_mean"], TRUE["drive_variance"], TRUE["friction"], 0.6,
                           torque_variance=true["torque_variance"],
                           friction_rotational=true["friction_rotational"],
                           heading_jump_rate=true["heading_jump_rate"])
    t, pos, ang = free_rod_tracks(p, RunParams(dt=0.01), 128, SAMPLE, 800, seed=11)
    k = int(np.ceil(10.0 / SAMPLE))
    tr = targets.from_free_rods(t[k:] - t[k], pos[k:], ang[k:])
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS, n_boot=30, jump_tau=4.5))
    # D_r = V_t tau_xi / (2 gamma_r^2) + rate <u^2> / 2, <u^2> = pi^2 / 3 (u uniform in (-pi, pi))
    d_r = (true["torque_variance"] * 0.6 / (2 * true["friction_rotational"] ** 2)
           + true["heading_jump_rate"] * np.pi ** 2 / 6)
    return row, d_r, true


def test_a_jumping_rod_s_rotational_diffusion_is_recovered_within_errors():
    row, d_r, _ = _jumping_row()
    err = row["rotational_diffusion_err"]
    assert 0 < err < 0.2 * d_r
    assert abs(row["rotational_diffusion"] - d_r) < 3 * err, (row["rotational_diffusion"], d_r, err)
    assert row["friction_rotational"] > 0 and row["heading_jump_rate"] > 0


def test_a_jumping_rod_s_rotational_friction_is_recovered_within_errors():
    row, _, true = _jumping_row()
    err = row["friction_rotational_err"]
    assert abs(row["friction_rotational"] - true["friction_rotational"]) < 3 * err


@pytest.mark.xfail(strict=True, reason="known bias (docs/calibration.md, 'Heading jumps'): the "
                   "count misses the kicks smaller than max(4 sigma, 0.5 rad) of the heading "
                   "change over jump_tau, and the torque variance takes up their share")
def test_a_jumping_rod_s_jump_rate_and_torque_variance_are_recovered_within_errors():
    row, _, true = _jumping_row()
    for k in ("heading_jump_rate", "torque_variance"):
        assert abs(row[k] - true[k]) < 3 * row[k + "_err"], (k, row[k], true[k], row[k + "_err"])


def test_the_misfit_rows_hold_both_models_sds_and_distances_channel_by_channel():
    """misfit() at each tau against the pieces written out: the pooled displacements of the
    tracks (the sideways path across the axis, the heading change) and the model's sd and CDF
    of each channel; a channel that does not move has its sd and nan distances."""
    from reduced2d.experiments import single
    tr = free_tracks(0.06, 0.02, 1.0, 0.6, n_rods=32, n_samples=200, perpendicular_variance=0.004,
                     torque_variance=2e-4)
    params = {"drive_mean": 0.06, "drive_variance": 0.02, "friction": 1.0, "noise_time": 0.6,
              "perpendicular_variance": 0.004, "torque_variance": 2e-4}
    taus = np.array(TAUS[:3])
    lags = tr.lags(taus)
    rows = fit.misfit(tr, lags, taus, params, aspect_ratio=3.0)
    p = fit.row_params(params, 3.0)
    mean2, sd2 = model.axial_mean_sd(p, taus)
    assert len(rows) == 3
    for row, lag, tau, m2, s2 in zip(rows, lags, taus, mean2, sd2):
        assert set(row) == {"tau", "mean_3d", "mean_2d", "sd_3d", "sd_2d", "ks", "wasserstein", "wasserstein_rel",
                            "perpendicular", "heading"}
        x = np.sort(targets.pooled(tr, lag, "parallel"))
        assert (row["tau"], row["mean_3d"], row["sd_3d"]) == pytest.approx((tau, x.mean(), x.std()), rel=1e-12)
        assert (row["mean_2d"], row["sd_2d"]) == pytest.approx((m2, s2), rel=1e-12)
        assert row["wasserstein_rel"] == pytest.approx(row["wasserstein"] / x.std(), rel=1e-12)
        cdf, n = model.axial_cdf(p, tau, x), x.size          # Kolmogorov-Smirnov, both sides of each step
        assert row["ks"] == pytest.approx(max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n)))
        for ch, y, var in (("perpendicular", targets.pooled_sideways(tr, lag), single.stationary_perpendicular_variance),
                           ("heading", targets.pooled(tr, lag, "heading"), single.stationary_heading_variance)):
            y = np.sort(y)
            sd3 = y.std()
            w = fit._wasserstein(y, lambda g, ch=ch: model.channel_cdf(p, ch, tau, g), min(y[0], -8 * sd3),
                                 max(y[-1], 8 * sd3))
            assert row[ch] == {"sd_3d": pytest.approx(sd3, rel=1e-12),
                               "sd_2d": pytest.approx(np.sqrt(var(p, [tau])[0]), rel=1e-12),
                               "wasserstein": pytest.approx(w, rel=1e-9), "wasserstein_rel": pytest.approx(w / sd3, rel=1e-9)}, ch
    still = free_tracks(0.06, 0.02, 1.0, 0.6, n_rods=32, n_samples=200)     # no torque: the heading never turns
    heading = fit.misfit(still, still.lags(taus[:1]), taus[:1], params, aspect_ratio=3.0)[0]["heading"]
    assert heading["sd_3d"] == 0.0 and all(math.isnan(heading[k]) for k in ("sd_2d", "wasserstein", "wasserstein_rel"))


def test_the_drift_error_is_the_seed_spread_and_two_resamples_give_finite_errors():
    """The bootstrap resamples seeds, so the error of the drift F / gamma is close to the spread
    of the seeds' drifts over sqrt(seeds) (at gamma = 2.5, where F / gamma and F gamma differ);
    the errors are sample standard deviations, finite from two resamples on."""
    tr = free_tracks(0.1, 0.05, 2.5, 0.6, n_rods=48, n_samples=400, seed=3)
    row = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS[:5], n_boot=40))
    spread = np.std(row["seed_drifts"], ddof=1) / math.sqrt(row["n_seeds"])
    assert 0.6 * spread < row["drift_err"] < 1.6 * spread
    two = fit.fit_gamma(tr, fit.FitSettings(taus=TAUS[:5], n_boot=2))
    errors = [two[k + "_err"] for k in ("drive_mean", "drive_variance", "friction", "drift", "diffusivity",
                                        "perpendicular_variance")]
    assert all(np.isfinite(e) and e > 0 for e in errors), errors

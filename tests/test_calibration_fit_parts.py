"""The parts of calibration.fit on exact inputs: the settings' checks, the fit's
parametrisation, the error floor, the search bounds, the linear-given-rate fit, the
long-tau rotational diffusion, the distance to a CDF and the phase-locking rule."""
import math

import numpy as np
import pytest

from calibration import fit, model, targets


def settings(**kw):
    return fit.FitSettings(taus=(0.5, 1.0, 2.0), **kw)


def test_settings_refuse_each_bad_value_by_name_and_accept_their_limits():
    for kw, name in (({"free": ("drive_mean",)}, "free"), ({"free": ("drive_mean", "drive_variance", "F")}, "free"),
                     ({"friction": 9e-4}, "friction"), ({"friction": 1.1e3}, "friction"), ({"friction": 1000.5}, "friction"),
                     ({"noise_time": 0.049}, "noise_time"), ({"noise_time": 20.5}, "noise_time"),
                     ({"n_boot": 1}, "n_boot"), ({"locked_speed": 1.0}, "locked_speed"),
                     ({"locked_speed": -0.1}, "locked_speed")):
        with pytest.raises(ValueError, match=rf"^{name} must"):
            settings(**kw)
    for taus in ((0.5, 1.0), (0.5, 1.0, 0.0)):
        with pytest.raises(ValueError, match=r"^taus must be at least 3 values > 0"):
            fit.FitSettings(taus=taus)
    for kw in ({"friction": 1e-3}, {"friction": 1e3}, {"noise_time": 0.05}, {"noise_time": 20.0},
               {"n_boot": 2}, {"locked_speed": 0.0}):
        settings(**kw)
    d = settings(free=("drive_mean", "drive_variance", "noise_time"), jump_tau=2.0).to_dict()
    assert d["taus"] == [0.5, 1.0, 2.0] and d["free"] == ["drive_mean", "drive_variance", "noise_time"]
    assert d["jump_tau"] == 2.0 and d["friction"] == 5.0 and d["noise_time"] == 0.6 and d["n_boot"] == 100


def test_the_fit_s_parameters_are_the_drift_and_logs_of_the_free_ones():
    both = settings(free=("drive_mean", "drive_variance", "friction", "noise_time"))
    assert fit._unpack(np.array([0.3, np.log(2.0), np.log(4.0), np.log(1.5)]), both) == pytest.approx((1.2, 2.0, 4.0, 1.5))
    only_noise = settings(free=("drive_mean", "drive_variance", "noise_time"), friction=7.0)
    assert fit._unpack(np.array([0.5, 0.0, np.log(3.0)]), only_noise) == pytest.approx((3.5, 1.0, 7.0, 3.0))
    fixed = settings(free=("drive_mean", "drive_variance"), friction=2.0, noise_time=0.9)
    assert fit._unpack(np.array([0.25, np.log(5.0)]), fixed) == pytest.approx((0.5, 5.0, 2.0, 0.9))


def test_errors_keep_a_relative_floor_and_a_missing_error_takes_it():
    se = fit._floor(np.array([0.5, np.nan, 0.0, 1e-9]), np.array([1.0, 2.0, -3.0, 0.0]))
    np.testing.assert_allclose(se, [0.5, 2e-3, 3e-3, 1e-9])
    assert fit._floor(np.array([0.0]), np.array([0.0]))[0] == pytest.approx(1e-12)


def test_a_rate_at_its_search_bound_is_named_and_one_inside_is_not():
    inertia = model.model_params(0, 0, 1, 1, aspect_ratio=3.0).inertia
    lo, hi = fit.HEADING_RATE_BOUNDS
    assert fit.at_bound({"aspect_ratio": 3.0, "friction_rotational": hi * inertia}) == ["friction_rotational"]
    assert fit.at_bound({"aspect_ratio": 3.0, "friction_rotational": lo * inertia * (1 + 5e-4)}) == ["friction_rotational"]
    assert fit.at_bound({"aspect_ratio": 3.0, "friction_rotational": lo * inertia * (1 + 2e-3)}) == []
    assert fit.at_bound({"aspect_ratio": 2.0, "friction_rotational": hi * inertia}) == []     # another inertia
    slo, shi = fit.SIDEWAYS_RATE_BOUNDS
    row = {"friction_rotational": 0.3, "friction_perpendicular": shi, "sideways_rule": "rolling"}
    assert fit.at_bound(row) == ["friction_perpendicular"]
    assert fit.at_bound({**row, "friction_perpendicular": slo}) == ["friction_perpendicular"]
    assert fit.at_bound({**row, "sideways_rule": "isotropic"}) == []
    assert fit.at_bound({"friction_rotational": None}) == []


def test_masking_keeps_the_per_tau_statistics_at_the_mask_and_the_others_whole():
    stat = {"mean_par": np.arange(4.0), "sd_par": np.arange(4.0) + 10, "jump_rate": np.array([0.2])}
    out = fit._masked(stat, np.array([True, False, True, False]))
    assert out["mean_par"].tolist() == [0.0, 2.0] and out["sd_par"].tolist() == [10.0, 12.0]
    assert out["jump_rate"].tolist() == [0.2]


def test_the_variance_is_linear_given_the_rate_and_the_rate_is_found_inside_its_bounds():
    taus = np.geomspace(0.1, 50, 12)

    def unit(k):
        return 2 * (taus - (1 - np.exp(-k * taus)) / k), 0.1 * taus

    v, rate, chi2 = fit.fit_rate_and_variance(3.0 * unit(0.7)[0] + 0.1 * taus, np.full(12, 0.01), unit, (1e-2, 10.0))
    assert v == pytest.approx(3.0, rel=1e-4) and rate == pytest.approx(0.7, rel=1e-3) and chi2 < 1e-4
    # data below the offset: the variance stays >= 0
    v0, _, _ = fit.fit_rate_and_variance(0.05 * taus, np.full(12, 0.01), unit, (1e-2, 10.0))
    assert v0 == 0.0
    # a rate beyond the bounds ends at the bound
    _, edge, _ = fit.fit_rate_and_variance(3.0 * unit(50.0)[0] + 0.1 * taus, np.full(12, 0.01), unit, (1e-2, 10.0))
    assert edge == pytest.approx(10.0, rel=1e-3)


def test_the_rotational_diffusion_sums_the_torque_noise_and_the_jumps():
    p = {"torque_variance": 0.8, "noise_time": 0.5, "friction_rotational": 2.0}
    assert fit.rotational_diffusion(p) == pytest.approx(0.8 * 0.5 / (2 * 4.0))
    assert fit.rotational_diffusion({**p, "heading_jump_rate": 0.1}) == pytest.approx(
        0.05 + 0.1 * np.pi ** 2 / 3 / 2)


def test_row_params_carry_the_row_s_channels_and_default_the_others():
    p = fit.row_params({"drive_mean": 0.4, "drive_variance": 2.0, "friction": 5.0, "noise_time": 0.6,
                        "torque_variance": 0.3, "friction_rotational": None}, aspect_ratio=3.0)
    assert (p.drive_mean, p.drive_variance, p.friction, p.noise_time, p.torque_variance) == (0.4, 2.0, 5.0, 0.6, 0.3)
    assert p.aspect_ratio == 3.0
    assert p.friction_rotational == pytest.approx(5.0 * p.inertia)          # the default
    assert p.friction_perpendicular == 5.0


def test_the_distance_to_a_cdf_is_the_area_between_the_two():
    uniform = lambda g: np.clip(g, 0.0, 1.0)
    grid = 1.0 / 4000                                    # the integration grid's spacing
    assert fit._wasserstein(np.array([0.5]), uniform, 0.0, 1.0) == pytest.approx(0.25, abs=grid)
    assert fit._wasserstein(np.array([0.0, 1.0]), uniform, 0.0, 1.0) == pytest.approx(0.25, abs=grid)
    step = lambda g: (g >= 0.3).astype(float)
    assert fit._wasserstein(np.array([0.7]), step, 0.0, 1.0) == pytest.approx(0.4, abs=grid)


def _tracks(speeds, n=400, dt=0.5):
    """Rods moving along a fixed axis at these speeds (d/t0) with a small jitter."""
    rng = np.random.default_rng(3)
    pos = [np.column_stack([v * dt * np.arange(n) + rng.normal(0, 0.01, n), np.zeros(n)]) for v in speeds]
    return targets.Tracks(dt, pos, [np.zeros(n) for _ in speeds], list(range(len(speeds))))


def test_a_gamma_whose_seeds_are_mostly_locked_is_excluded_and_a_minority_is_dropped():
    s = fit.FitSettings(taus=(0.5, 1.0, 2.0, 5.0), n_boot=4, locked_speed=0.05)
    most = fit.fit_gamma(_tracks([0.01, 0.02, 1.0]), s, plate_speed=1.0)
    assert most["locked_seeds"] == 2 and "2 of 3 seeds phase-locked" in most["excluded"]
    assert "drive_mean" not in most
    half = fit.fit_gamma(_tracks([0.01, 1.0]), s, plate_speed=1.0)        # one of two: not most
    assert "excluded" not in half and half["dropped_seeds"] == [0] and half["n_seeds"] == 2
    assert fit.fit_gamma(_tracks([0.01, 1.0]), s, plate_speed=None)["locked_seeds"] == 0
    assert fit.fit_gamma(_tracks([0.01, 1.0]), s, plate_speed=0.1)["locked_seeds"] == 0  # 0.01 >= 0.005


NOISE_TAUS = np.array([0.2, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
DRIVE = {"drive_mean": 0.06, "drive_variance": 0.02, "friction": 1.0, "noise_time": 0.6}


def _heading_curves(vt, gr, aspect):
    """msd_turn (T,) of torque variance vt and rotational friction gr at NOISE_TAUS."""
    return vt * model.unit_heading_variance(gr, 0.6, NOISE_TAUS, aspect)


@pytest.mark.parametrize("aspect, vp", [(2.0, 0.004), (4.0, 0.004), (4.0, 2e-5)])
def test_the_noise_terms_of_exact_model_curves_are_recovered(aspect, vp):
    """Heading and sideways curves made by the model (a rod that turns slowly: the sideways-path
    rule) give back their torque variance, rotational friction, perpendicular variance and
    friction with chi2 ~ 0; the taus below turn_tau_min are left out of the heading fit.  With
    the smaller vp the turning variance is as large as vp: the rod's own moment of inertia in
    it matters (that of A_r = 2 for the A_r = 4 rod would be 15 % off)."""
    vt, gr, gp = 2e-5, 0.05 * model.model_params(0, 0, 1, 0.6, aspect_ratio=aspect).inertia, 0.3
    heading = {"torque_variance": vt, "friction_rotational": gr, "heading_jump_rate": 0.0}
    msd = _heading_curves(vt, gr, aspect)
    msd[0] *= 5.0                                    # below turn_tau_min: must not count
    side = (vp + fit.turning_variance({**DRIVE, **heading}, aspect)) * model.unit_perpendicular_variance(gp, 0.6, NOISE_TAUS)
    stat = {"msd_turn": msd, "var_side": side, "var_perp": np.full(NOISE_TAUS.size, np.nan)}
    se = {k: 0.01 * np.abs(v) for k, v in stat.items()}
    settings = fit.FitSettings(taus=tuple(NOISE_TAUS), turn_tau_min=0.5, perp_tau_max=NOISE_TAUS[-1],
                               aspect_ratio=aspect)
    out = fit.fit_noise_terms(NOISE_TAUS, stat, se, DRIVE, settings)
    assert out["rolling"] is True
    assert out["torque_variance"] == pytest.approx(vt, rel=1e-3) and out["friction_rotational"] == pytest.approx(gr, rel=1e-3)
    assert out["perpendicular_variance"] == pytest.approx(vp, rel=1e-3) and out["friction_perpendicular"] == pytest.approx(gp, rel=1e-3)
    assert out["heading_chi2"] < 1e-3 and out["perpendicular_chi2"] < 1e-3 and out["heading_jump_rate"] == 0.0


def test_the_heading_fit_falls_back_on_the_two_longest_taus_and_keeps_the_jump_rate():
    gr = 0.05 * model.model_params(0, 0, 1, 0.6).inertia
    msd = _heading_curves(2e-4, gr, 2.0)
    msd[:-2] *= 3.0                                  # all below turn_tau_min but the last two
    stat = {"msd_turn": msd, "var_side": msd, "var_perp": np.full(NOISE_TAUS.size, np.nan),
            "jump_rate": np.array([0.0])}
    se = {k: 0.01 * np.abs(v) for k, v in stat.items()}
    settings = fit.FitSettings(taus=tuple(NOISE_TAUS), turn_tau_min=100.0)
    out = fit.fit_noise_terms(NOISE_TAUS, stat, se, DRIVE, settings)
    direct = fit.fit_heading(NOISE_TAUS[-2:], msd[-2:], se["msd_turn"][-2:], 0.6, 2.0)
    assert (out["torque_variance"], out["friction_rotational"]) == pytest.approx(direct[:2], rel=1e-9)
    stat["jump_rate"] = np.array([0.02])
    assert fit.fit_noise_terms(NOISE_TAUS, stat, se, DRIVE, settings)["heading_jump_rate"] == 0.02


def test_a_tumbler_s_perpendicular_variance_is_the_weighted_linear_fit_at_gamma():
    """rolling=False: the friction across the axis is gamma and the perpendicular variance the
    least-squares slope over the short taus where the axis has hardly turned (the first always),
    weights 1 / floored se^2."""
    stat = {"msd_turn": np.array([0.01, 0.05, 0.08, 0.2, 0.5, 1.0, 2.0]),
            "var_side": np.ones(7), "var_perp": np.array([0.001, 0.004, 0.006, 0.02, 0.05, 0.1, 0.3])}
    se = {"msd_turn": 0.1 * stat["msd_turn"], "var_side": np.ones(7),
          "var_perp": np.array([1e-4, 8e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3])}
    settings = fit.FitSettings(taus=tuple(NOISE_TAUS), perp_tau_max=1.0)
    drive = {**DRIVE, "friction": 1.5, "noise_time": 0.8}
    out = fit.fit_noise_terms(NOISE_TAUS, stat, se, drive, settings, rolling=False)
    used = np.array([True, True, True, False, False, False, False])     # tau <= 1, <dphi^2> <= 0.1
    u = model.unit_perpendicular_variance(1.5, 0.8, NOISE_TAUS[used])
    y, w = stat["var_perp"][used], 1 / se["var_perp"][used] ** 2
    vp = np.sum(w * u * y) / np.sum(w * u * u)
    assert out["rolling"] is False and out["friction_perpendicular"] == 1.5
    assert out["perpendicular_variance"] == pytest.approx(vp, rel=1e-12)
    assert out["perpendicular_chi2"] == pytest.approx(np.sum(w * (vp * u - y) ** 2), rel=1e-12)


def _axial_stat(F, V, g, tx, taus, wobble=0.0):
    mean, sd = model.axial_mean_sd(model.model_params(F, V, g, tx), taus)
    bump = 1 + wobble * np.cos(np.arange(taus.size))
    stat = {"mean_par": mean * bump, "sd_par": sd / bump}
    return stat, {k: 0.02 * v for k, v in stat.items()}


def test_the_axial_chi2_is_the_sum_of_squared_residuals_at_the_optimum():
    taus = NOISE_TAUS[:5]
    stat, se = _axial_stat(0.06, 0.02, 1.0, 0.6, taus, wobble=0.05)
    s = fit.FitSettings(taus=tuple(taus))
    params, chi2, theta = fit.fit_axial(taus, stat, se, s)
    assert chi2 == pytest.approx(np.sum(fit._residuals(theta, taus, stat, se, s) ** 2), rel=1e-12)
    assert chi2 > 1.0                               # the wobble is seen


def test_a_free_noise_time_at_a_fixed_friction_is_searched_in_its_own_bounds():
    """free = (F, V, noise_time): the third parameter is the noise time, bounded to [0.05, 20] t0."""
    taus = NOISE_TAUS[:5]
    stat, se = _axial_stat(0.06, 0.02, 2.0, 1.5, taus)
    s = fit.FitSettings(taus=tuple(taus), free=("drive_mean", "drive_variance", "noise_time"), friction=2.0)
    params, chi2, _ = fit.fit_axial(taus, stat, se, s)
    assert params["friction"] == 2.0 and params["noise_time"] == pytest.approx(1.5, rel=1e-4) and chi2 < 1e-6


def _stationary_velocity_variance(V, g, tx):
    """Variance of v at a random time, dv/dt = f - g v, f ~ N(0, V) held for tx: at the block
    edges Var(v_n) = V a^2 / (1 - e^2) (a = (1 - e) / g, e = exp(-g tx)), and s into a block
    exp(-2 g s) Var(v_n) + V ((1 - exp(-g s)) / g)^2, averaged over s in [0, tx]."""
    from scipy.integrate import quad
    e = math.exp(-g * tx)
    edge = V * ((1 - e) / g) ** 2 / (1 - e * e)
    return quad(lambda s: math.exp(-2 * g * s) * edge + V * ((1 - math.exp(-g * s)) / g) ** 2, 0, tx)[0] / tx


def test_the_turning_variance_in_its_limits():
    """Without axial noise: u^2 V_t / gamma_r^2 (the drift u = F / gamma turned by the torque
    noise, white on its scale); without torque noise: the jumps' rate <v_par^2> / 2 / tau_xi,
    <v_par^2> = u^2 + the stationary variance of the axial velocity."""
    inertia = model.model_params(0, 0, 1, 0.8).inertia
    base = {"drive_mean": 0.09, "friction": 1.5, "noise_time": 0.8, "friction_rotational": 0.3 * inertia}
    u = 0.09 / 1.5
    quiet = fit.turning_variance({**base, "drive_variance": 0.0, "torque_variance": 2e-4}, 2.0)
    assert quiet == pytest.approx(u ** 2 * 2e-4 / (0.3 * inertia) ** 2, rel=1e-9)
    jumps = fit.turning_variance({**base, "drive_variance": 0.03, "torque_variance": 0.0, "heading_jump_rate": 0.2}, 2.0)
    assert jumps == pytest.approx(0.2 * (u ** 2 + _stationary_velocity_variance(0.03, 1.5, 0.8)) / 2 / 0.8, rel=1e-6)


def test_the_turning_variance_is_set_by_the_heading_rates_whatever_rod_gives_them():
    """Rods of other aspect ratios (other moments of inertia I) with the same relaxation rate
    gamma_r / I and angular noise V_t / I^2 of the heading give the same turning variance,
    its small-turn cross term included (axial noise on)."""
    values = []
    for aspect in (1.5, 2.0, 4.0):
        inertia = model.model_params(0, 0, 1, 0.8, aspect_ratio=aspect).inertia
        row = {"drive_mean": 0.09, "drive_variance": 0.03, "friction": 1.5, "noise_time": 0.8,
               "friction_rotational": 0.3 * inertia, "torque_variance": 2e-4 * inertia ** 2}
        values.append(fit.turning_variance(row, aspect))
    assert values == pytest.approx([values[1]] * 3, rel=1e-9)

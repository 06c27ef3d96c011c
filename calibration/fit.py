"""Fit the 2D free rod's drive to single-rod statistics, one Gamma at a time.

Distance minimised (reduced units): chi2 = sum over tau of
  ((mean_2D - mean_3D) / se_mean)^2 + ((sd_2D - sd_3D) / se_sd)^2
of the axial displacement, se the bootstrap standard errors over seeds. Free parameters by
default F, V and gamma_friction; tau_noise is held fixed (F and gamma enter the mean only as
F / gamma; the ballistic-to-diffusive crossover of sd(tau) fixes gamma once tau_noise is
given, while gamma and tau_noise together are nearly degenerate). Then, with gamma and
tau_noise fixed at the fit, the optional noise terms are linear least squares:
perpendicular_variance from the perpendicular variance at short tau (where the turning of
the axis does not yet matter), torque_variance from the heading's variance.
Uncertainties: standard deviation of the refits over bootstrap resamples of the seeds.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict

import numpy as np
from scipy.optimize import least_squares

from . import model, targets

PARAMETERS = ("F", "V", "gamma_friction", "tau_noise")


@dataclass(frozen=True)
class FitSettings:
    """taus (t0) of the fit; ``free`` the fitted parameters (F and V always); fixed values
    of the others: ``gamma_friction`` (m/t0), ``tau_noise`` (t0); ``n_boot`` bootstrap
    resamples; ``perp_tau_max`` / ``turn_tau_min`` (t0) the tau windows of the optional
    perpendicular / torque fits; ``locked_speed`` (fraction of the plate's peak speed A w):
    a seed drifting slower is phase-locked; a Gamma with most seeds locked is not fitted."""

    taus: tuple
    free: tuple = ("F", "V", "gamma_friction")
    gamma_friction: float = 5.0
    tau_noise: float = 0.6
    n_boot: int = 100
    seed: int = 0
    perp_tau_max: float = 4.6
    turn_tau_min: float = 4.5
    locked_speed: float = 0.05

    def __post_init__(self):
        bad = set(self.free) - set(PARAMETERS)
        if bad or not {"F", "V"} <= set(self.free):
            raise ValueError(f"free must contain F and V and only names from {list(PARAMETERS)} "
                             f"(got {list(self.free)})")
        if len(self.taus) < 3 or any(not (t > 0) for t in self.taus):
            raise ValueError(f"taus must be at least 3 values > 0 (got {list(self.taus)})")
        for name, lo, hi in (("gamma_friction", 1e-3, 1e3), ("tau_noise", 0.05, 20.0)):
            v = getattr(self, name)
            if not (lo <= v <= hi):
                raise ValueError(f"{name} must be in [{lo}, {hi}] (got {v})")
        if int(self.n_boot) < 2:
            raise ValueError(f"n_boot must be >= 2 (got {self.n_boot})")
        if not (0 <= self.locked_speed < 1):
            raise ValueError(f"locked_speed must be in [0, 1) (got {self.locked_speed})")

    def to_dict(self):
        d = asdict(self)
        d["taus"], d["free"] = list(self.taus), list(self.free)
        return d


def _unpack(theta, settings):
    """theta = (drift F/gamma, log V, [log gamma], [log tau_noise]) -> (F, V, gamma, tau)."""
    free = settings.free
    k = 2
    g = settings.gamma_friction
    if "gamma_friction" in free:
        g, k = float(np.exp(theta[k])), k + 1
    tx = settings.tau_noise
    if "tau_noise" in free:
        tx = float(np.exp(theta[k]))
    return theta[0] * g, float(np.exp(theta[1])), g, tx


def _floor(se, value):
    """Standard errors kept above a relative floor (one seed, or a deterministic statistic)."""
    return np.maximum(np.nan_to_num(se, nan=0.0), 1e-3 * np.abs(value) + 1e-12)


def _residuals(theta, taus, stat, se, settings):
    F, V, g, tx = _unpack(theta, settings)
    mean, sd = model.axial_mean_sd(model.model_params(F, V, g, tx), taus)
    return np.concatenate([(mean - stat["mean_par"]) / se["mean_par"],
                           (sd - stat["sd_par"]) / se["sd_par"]])


def _start(taus, stat, se, settings):
    """Starting point: drift from the means, V from the largest-tau variance, best gamma of a
    coarse grid (and of a tau_noise grid if it is free)."""
    w = 1 / se["mean_par"] ** 2
    drift = float(np.sum(w * taus * stat["mean_par"]) / np.sum(w * taus * taus))
    gammas = np.geomspace(0.03, 30, 13) if "gamma_friction" in settings.free else [settings.gamma_friction]
    tnoise = np.geomspace(0.1, 5, 5) if "tau_noise" in settings.free else [settings.tau_noise]
    best = None
    for g in gammas:
        for tx in tnoise:
            V = max(stat["sd_par"][-1] ** 2 / taus[-1] * g * g / tx, 1e-12)
            theta = [drift, np.log(V)]
            if "gamma_friction" in settings.free:
                theta.append(np.log(g))
            if "tau_noise" in settings.free:
                theta.append(np.log(tx))
            cost = np.sum(_residuals(np.array(theta), taus, stat, se, settings) ** 2)
            if best is None or cost < best[0]:
                best = (cost, np.array(theta))
    return best[1]


def fit_axial(taus, stat, se, settings, start=None):
    """Least-squares fit of (F, V, gamma, tau_noise) to pooled statistics (dict of (T,)
    arrays mean_par, sd_par [d]) with standard errors ``se``. Returns (params dict, chi2,
    theta)."""
    se = {k: _floor(se[k], stat[k]) for k in ("mean_par", "sd_par")}
    theta0 = _start(taus, stat, se, settings) if start is None else np.asarray(start, float)
    # log gamma in [1e-3, 1e3] m/t0; log tau_noise in [0.05, 20] t0 (at 0.05 t0 the
    # variance already sums ~5000 noise blocks per 5 s interval)
    lo = [-np.inf, -40.0] + [np.log(1e-3), np.log(0.05)][:len(theta0) - 2]
    hi = [np.inf, 10.0] + [np.log(1e3), np.log(20.0)][:len(theta0) - 2]
    if "gamma_friction" not in settings.free and "tau_noise" in settings.free:
        lo[2], hi[2] = np.log(0.05), np.log(20.0)
    res = least_squares(_residuals, np.clip(theta0, lo, hi), args=(taus, stat, se, settings),
                        bounds=(lo, hi), x_scale="jac", xtol=1e-10, ftol=1e-10)
    F, V, g, tx = _unpack(res.x, settings)
    return {"F": F, "V": V, "gamma_friction": g, "tau_noise": tx}, float(2 * res.cost), res.x


def _linear_fit(y, se, unit):
    """Weighted least squares of y = c * unit through the origin, c >= 0."""
    w = 1 / _floor(se, y) ** 2
    return max(float(np.sum(w * unit * y) / np.sum(w * unit * unit)), 0.0)


def fit_noise_terms(taus, stat, se, params, settings):
    """(perpendicular_variance, torque_variance) for gamma and tau_noise of ``params``."""
    g, tx = params["gamma_friction"], params["tau_noise"]
    short = taus <= settings.perp_tau_max * (1 + 1e-9)
    long_ = taus >= settings.turn_tau_min * (1 - 1e-9)
    vp = _linear_fit(stat["var_perp"][short], se["var_perp"][short],
                     model.unit_perpendicular_variance(g, tx, taus[short])) if short.any() else float("nan")
    vt = _linear_fit(stat["msd_turn"][long_], se["msd_turn"][long_],
                     model.unit_heading_variance(g, tx, taus[long_])) if long_.any() else float("nan")
    return vp, vt


def misfit(tracks, lags, taus, params) -> list:
    """Remaining misfit at each tau: means and sds of both, Kolmogorov-Smirnov distance and
    Wasserstein-1 distance [d] between the pooled axial displacements and the 2D model."""
    p = model.model_params(params["F"], params["V"], params["gamma_friction"], params["tau_noise"])
    mean2, sd2 = model.axial_mean_sd(p, taus)
    out = []
    for j, (lag, tau) in enumerate(zip(lags, taus)):
        x = np.sort(targets.pooled_parallel(tracks, lag))
        n = x.size
        cdf = model.axial_cdf(p, tau, x)
        ks = float(max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n)))
        lo, hi = min(x[0], mean2[j] - 6 * sd2[j]), max(x[-1], mean2[j] + 6 * sd2[j])
        grid = np.linspace(lo, hi, 4001)
        ecdf = np.searchsorted(x, grid, side="right") / n
        w1 = float(np.trapezoid(np.abs(ecdf - model.axial_cdf(p, tau, grid)), grid))
        out.append({"tau": float(tau), "mean_3d": float(x.mean()), "mean_2d": float(mean2[j]),
                    "sd_3d": float(x.std()), "sd_2d": float(sd2[j]), "ks": ks, "wasserstein": w1})
    return out


def fit_gamma(tracks: targets.Tracks, settings: FitSettings, plate_speed: float | None = None) -> dict:
    """Fit one Gamma. ``plate_speed`` A w [d/t0] for the phase-locking check (None: none).
    Returns a row of the calibration table (reduced units), with 'excluded' set to a reason
    instead of the fit when most seeds are phase-locked."""
    mom = targets.seed_moments(tracks, settings.taus)
    taus = mom.taus
    drifts = mom.drifts()
    is_locked = drifts < settings.locked_speed * plate_speed if plate_speed else np.zeros(drifts.size, bool)
    locked = int(np.sum(is_locked))
    row = {"n_seeds": mom.n_seeds, "locked_seeds": locked, "dropped_seeds": [],
           "seed_drifts": [float(v) for v in drifts]}
    if locked > mom.n_seeds / 2:
        row["excluded"] = (f"{locked} of {mom.n_seeds} seeds phase-locked (drift below "
                           f"{settings.locked_speed} A w): no drive to calibrate")
        return row
    if locked:      # a rod locked in a flat periodic bounce is not the drifting rod of the 2D model
        row["dropped_seeds"] = [int(sd) for sd, lk in zip(tracks.seeds, is_locked) if lk]
        keep = np.flatnonzero(~is_locked)
        mom, tracks = mom.subset(keep), tracks.subset(keep)
    rng = np.random.default_rng(settings.seed)
    resamples = targets.bootstrap(mom, settings.n_boot, rng)
    stat = mom.pooled()
    se = targets.statistic_errors(mom, resamples)
    params, chi2, theta = fit_axial(taus, stat, se, settings)
    vp, vt = fit_noise_terms(taus, stat, se, params, settings)
    boots = []
    for idx in resamples:
        s = mom.pooled(idx)
        b, _, _ = fit_axial(taus, s, se, settings, start=theta)
        b["perpendicular_variance"], b["torque_variance"] = fit_noise_terms(taus, s, se, b, settings)
        boots.append(b)
    params.update(perpendicular_variance=vp, torque_variance=vt)
    for k in list(params):
        vals = np.array([b[k] for b in boots])
        fixed = k in ("gamma_friction", "tau_noise") and k not in settings.free
        row[k] = float(params[k])
        row[k + "_err"] = None if fixed else float(np.std(vals, ddof=1))
    drift = np.array([b["F"] / b["gamma_friction"] for b in boots])
    row["drift"], row["drift_err"] = params["F"] / params["gamma_friction"], float(np.std(drift, ddof=1))
    diff = np.array([b["V"] * b["tau_noise"] / (2 * b["gamma_friction"] ** 2) for b in boots])
    row["diffusivity"] = params["V"] * params["tau_noise"] / (2 * params["gamma_friction"] ** 2)
    row["diffusivity_err"] = float(np.std(diff, ddof=1))
    inertia = model.model_params(1, 0, 1, 1).inertia
    row["rotational_diffusion"] = vt * params["tau_noise"] / (2 * (params["gamma_friction"] * inertia) ** 2)
    row["chi2"], row["dof"] = chi2, int(2 * len(taus) - len(settings.free))
    row["misfit"] = misfit(tracks, tracks.lags(settings.taus), taus, params)
    row["statistics"] = {"tau": taus.tolist(), **{k: v.tolist() for k, v in stat.items()},
                         **{k + "_se": v.tolist() for k, v in se.items()}}
    return row

"""Fit the 2D free rod's drive to single-rod statistics, one Gamma at a time.

Distance minimised (reduced units): chi2 = sum over tau of
  ((mean_2D - mean_3D) / se_mean)^2 + ((sd_2D - sd_3D) / se_sd)^2
of the axial displacement, se the bootstrap standard errors over seeds, over the taus at
which the axis has hardly turned (<dphi^2> <= AXIAL_TURN_MAX_RAD2, the two shortest always:
the fixed-axis formula of the 2D rod holds there; for a rod that does not tumble that is
every tau). Free parameters by
default F, V and friction; noise_time is held fixed (F and gamma enter the mean only as
F / gamma; the ballistic-to-diffusive crossover of sd(tau) fixes gamma once noise_time is
given, while gamma and noise_time together are nearly degenerate). Then, with gamma and
noise_time fixed at the fit, the other channels: perpendicular_variance and
friction_perpendicular on the variance of the sideways path (targets.sideways_path: the
displacement across the moving axis, which the fixed-axis formula describes at every tau)
at the taus <= perp_tau_max (the crossover from ballistic to diffusive gives the
relaxation rate of the sideways velocity, friction_perpendicular for the rod of mass 1,
the variance is linear given it: a lying rod rolls sideways, so this rate is far below
friction; a rod that turns too fast for that fit, a tumbler, keeps the friction
gamma across, fit_noise_terms); the heading's torque_variance and friction_rotational on the
heading's mean square change at the taus >= turn_tau_min (the crossover of the heading from
ballistic to diffusive gives the relaxation rate friction_rotational / I of the turning
rate, torque_variance is linear given it; shorter taus hold the bounded rocking of the
heading between impacts, which is not the turning that the 2D model carries).
Uncertainties: standard deviation of the refits over bootstrap resamples of the seeds.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict

import numpy as np
from scipy.integrate import quad
from scipy.optimize import least_squares, minimize_scalar

from reduced2d import drive_table
from reduced2d.experiments import single

from . import model, targets

PARAMETERS = ("drive_mean", "drive_variance", "friction", "noise_time")


@dataclass(frozen=True)
class FitSettings:
    """taus (t0) of the fit; ``free`` the fitted parameters (drive_mean and drive_variance always); fixed values
    of the others: ``friction`` (m/t0), ``noise_time`` (t0); ``n_boot`` bootstrap
    resamples; ``perp_tau_max`` / ``turn_tau_min`` (t0) the tau windows of the optional
    perpendicular / torque fits; ``locked_speed`` (fraction of the plate's peak speed A w):
    a seed whose drift and rms speed are both slower is phase-locked (a tumbling rod that
    drifts little but moves is not); a Gamma with most seeds locked is not fitted;
    ``aspect_ratio`` of the 2D rod (its moment of inertia); ``jump_tau`` (t0) the interval
    over which heading jumps are counted (None: no jump process is fitted)."""

    taus: tuple
    free: tuple = ("drive_mean", "drive_variance", "friction")
    friction: float = 5.0
    noise_time: float = 0.6
    n_boot: int = 100
    seed: int = 0
    perp_tau_max: float = 4.6
    turn_tau_min: float = 0.0
    locked_speed: float = 0.05
    aspect_ratio: float = 2.0
    jump_tau: float | None = None

    def __post_init__(self):
        bad = set(self.free) - set(PARAMETERS)
        if bad or not {"drive_mean", "drive_variance"} <= set(self.free):
            raise ValueError(f"free must contain drive_mean and drive_variance and only names from {list(PARAMETERS)} "
                             f"(got {list(self.free)})")
        if len(self.taus) < 3 or any(not (t > 0) for t in self.taus):
            raise ValueError(f"taus must be at least 3 values > 0 (got {list(self.taus)})")
        for name, lo, hi in (("friction", 1e-3, 1e3), ("noise_time", 0.05, 20.0)):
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
    """theta = (drift F/gamma, log V, [log gamma], [log noise_time]) -> (F, V, gamma, tau)."""
    free = settings.free
    k = 2
    g = settings.friction
    if "friction" in free:
        g, k = float(np.exp(theta[k])), k + 1
    tx = settings.noise_time
    if "noise_time" in free:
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
    coarse grid (and of a noise_time grid if it is free)."""
    w = 1 / se["mean_par"] ** 2
    drift = float(np.sum(w * taus * stat["mean_par"]) / np.sum(w * taus * taus))
    gammas = np.geomspace(0.03, 30, 13) if "friction" in settings.free else [settings.friction]
    tnoise = np.geomspace(0.1, 5, 5) if "noise_time" in settings.free else [settings.noise_time]
    best = None
    for g in gammas:
        for tx in tnoise:
            V = max(stat["sd_par"][-1] ** 2 / taus[-1] * g * g / tx, 1e-12)
            theta = [drift, np.log(V)]
            if "friction" in settings.free:
                theta.append(np.log(g))
            if "noise_time" in settings.free:
                theta.append(np.log(tx))
            cost = np.sum(_residuals(np.array(theta), taus, stat, se, settings) ** 2)
            if best is None or cost < best[0]:
                best = (cost, np.array(theta))
    return best[1]


def fit_axial(taus, stat, se, settings, start=None):
    """Least-squares fit of (F, V, gamma, noise_time) to pooled statistics (dict of (T,)
    arrays mean_par, sd_par [d]) with standard errors ``se``. Returns (params dict, chi2,
    theta)."""
    se = {k: _floor(se[k], stat[k]) for k in ("mean_par", "sd_par")}
    theta0 = _start(taus, stat, se, settings) if start is None else np.asarray(start, float)
    # log gamma in [1e-3, 1e3] m/t0; log noise_time in [0.05, 20] t0 (at 0.05 t0 the
    # variance already sums ~5000 noise blocks per 5 s interval)
    lo = [-np.inf, -40.0] + [np.log(1e-3), np.log(0.05)][:len(theta0) - 2]
    hi = [np.inf, 10.0] + [np.log(1e3), np.log(20.0)][:len(theta0) - 2]
    if "friction" not in settings.free and "noise_time" in settings.free:
        lo[2], hi[2] = np.log(0.05), np.log(20.0)
    res = least_squares(_residuals, np.clip(theta0, lo, hi), args=(taus, stat, se, settings),
                        bounds=(lo, hi), x_scale="jac", xtol=1e-10, ftol=1e-10)
    F, V, g, tx = _unpack(res.x, settings)
    return {"drive_mean": F, "drive_variance": V, "friction": g, "noise_time": tx}, float(2 * res.cost), res.x


# 1/t0: friction_rotational / I of the heading fit.  A rate far above 1 / (shortest fitted
# tau, 0.5 s = 23 t0) leaves the free heading diffusive at every tau, so the heading
# statistics measure only D_r there (the first fits sat at their bound, 10).  The turning of
# two colliding rods does measure it: at A_r = 2, Gamma = 2 the 3D collisions' heading
# changes are matched for rates of 1-2 / t0, missed at 10 (the 2D rod barely turns) and at
# 0.65 (docs/contacts.md, "Two rods").  The upper bound is that rate
HEADING_RATE_BOUNDS = (1e-2, 1.4)
# 1/t0: relaxation rate of the sideways velocity; the lower bound (1000 t0 = 22 s) is
# longer than any fitted tau, the upper one a relaxation in 0.1 t0 (2 ms)
SIDEWAYS_RATE_BOUNDS = (1e-3, 10.0)
# rad^2: the sideways-path fit's turning feed is a small-angle expansion (sin dphi ~ dphi);
# at a turn variance of 0.5 rad^2 within one sideways relaxation time <sin^2> is already
# 0.63 of <dphi^2>.  Rods that turn more use the isotropic rule (fit_noise_terms)
SMALL_TURN_RAD2 = 0.5
PERP_TURN_MAX_RAD2 = 0.1              # that rule uses the taus where <dphi^2> is below this
AXIAL_TURN_MAX_RAD2 = 0.1             # and so does the axial fit (with the two shortest always)


#: A fitted rate within this relative distance of its search bound sits at the bound.
AT_BOUND_RTOL = 1e-3


def at_bound(row: dict) -> list:
    """Names of a row's fitted parameters that ended at a search bound (the rotational
    friction's rate gamma_r / I in HEADING_RATE_BOUNDS; the friction across the axis, when
    the sideways-path rule fitted it, in SIDEWAYS_RATE_BOUNDS): their value is the bound, and
    the spread of their bootstrap fits is not an error of a measurement."""
    inertia = model.model_params(0, 0, 1, 1, aspect_ratio=row.get("aspect_ratio", 2.0)).inertia
    checks = [("friction_rotational", row.get("friction_rotational"), inertia, HEADING_RATE_BOUNDS)]
    if row.get("sideways_rule") == "rolling":
        checks.append(("friction_perpendicular", row.get("friction_perpendicular"), 1.0, SIDEWAYS_RATE_BOUNDS))
    out = []
    for name, value, scale, bounds in checks:
        if value is not None and any(abs(value / scale - b) <= AT_BOUND_RTOL * b for b in bounds):
            out.append(name)
    return out


def _masked(stat: dict, mask) -> dict:
    """The per-tau statistics at the taus of ``mask`` (others, like the jump rate, as they are)."""
    return {k: v[mask] if np.shape(v) == np.shape(mask) else v for k, v in stat.items()}


def fit_rate_and_variance(y, se, unit, bounds):
    """(variance, rate, chi2): ``y`` (T,) with errors ``se`` fitted by variance x u(rate) +
    offset(rate), ``unit(rate) -> (u, offset)`` (T,) arrays; the variance (>= 0) is linear
    given the rate, the rate (1/t0) searched in ``bounds`` on a log scale."""
    w = 1 / _floor(se, y) ** 2

    def solve(log_rate):
        u, offset = unit(np.exp(log_rate))
        r = y - offset
        v = max(float(np.sum(w * u * r) / np.sum(w * u * u)), 0.0)
        return v, float(np.sum(w * (v * u - r) ** 2))

    lo, hi = np.log(bounds)
    best = minimize_scalar(lambda x: solve(x)[1], bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-4})
    v, chi2 = solve(best.x)
    return v, float(np.exp(best.x)), chi2


def fit_heading(taus, msd, se, noise_time, aspect_ratio, jump_rate=0.0):
    """(torque_variance, friction_rotational, chi2) of the heading channel: the 2D
    heading-change variance V_t u(tau; gamma_r) + the jumps' (at ``jump_rate``, 1/t0,
    model.jump_heading_variance) fitted to ``msd`` (T,) [rad^2] with errors ``se``;
    V_t linear given gamma_r (>= 0), gamma_r / I searched in
    HEADING_RATE_BOUNDS (log scale)."""
    inertia = model.model_params(0, 0, 1, noise_time, aspect_ratio=aspect_ratio).inertia
    vt, rate, chi2 = fit_rate_and_variance(
        msd, se, lambda k: (model.unit_heading_variance(k * inertia, noise_time, taus, aspect_ratio),
                            model.jump_heading_variance(jump_rate, k, taus)),
        HEADING_RATE_BOUNDS)
    return vt, rate * inertia, chi2


def fit_sideways(taus, var_side, se, noise_time, turning_variance=0.0):
    """(perpendicular_variance, friction_perpendicular, chi2): the fixed-axis perpendicular
    variance (Vp + turning_variance) u(tau; gamma_perp) fitted to the sideways-path
    variance ``var_side`` (T,) [d^2] with errors ``se``, gamma_perp (m/t0, the rod's mass 1)
    in SIDEWAYS_RATE_BOUNDS.  ``turning_variance`` ((m g)^2, from the function of that name)
    is the sideways force that the turning of a moving axis makes, there whatever Vp is."""
    return fit_rate_and_variance(
        var_side, se, lambda g: (u := model.unit_perpendicular_variance(g, noise_time, taus),
                                 turning_variance * u),
        SIDEWAYS_RATE_BOUNDS)


def _sinc(x: float):
    """np.sinc of a number by the same operations (sin(pi x) / (pi x), x = 0 taken as 1e-20)
    without its array handling, which the integrals below call tens of thousands of times."""
    y = np.pi * (x if x != 0 else 1.0e-20)
    return np.sin(y) / y


def turning_variance(params: dict, aspect_ratio: float) -> float:
    """Sideways force variance ((m g)^2, for noise drawn every noise_time) that the turning
    of the axis makes on a rod of ``aspect_ratio`` moving along it (its moment of inertia I
    turns friction_rotational and torque_variance into the heading's relaxation rate
    gamma_r / I and angular noise V_t / I^2, which alone set it).  In the frame of the axis
    the sideways velocity gets -omega v_par, white on the scale of the sideways relaxation:
    its spectral density at 0 is (F / gamma)^2 S_omega(0) + int S_v S_omega dw / 2 pi (small
    turns of the torque noise; S_v, S_omega the spectra of the axial velocity fluctuation and
    of the turning rate), plus rate <v_par^2> / 2 from the jumps (a turn by u kicks the
    sideways velocity by v_par sin u, <sin^2 u> = 1/2)."""
    p = row_params(params, aspect_ratio)
    tx = p.noise_time
    block = lambda w: tx * _sinc(w * tx / (2 * np.pi)) ** 2         # piecewise-constant noise
    s_v = lambda w: p.drive_variance * block(w) / (p.friction ** 2 + w ** 2)
    k = p.friction_rotational / p.inertia
    s_w = lambda w: p.torque_variance / p.inertia ** 2 * block(w) / (k ** 2 + w ** 2)
    u = p.drive_mean / p.friction
    cross = quad(lambda w: s_v(w) * s_w(w), 0, np.inf, limit=400)[0] / np.pi
    v2 = u ** 2 + quad(s_v, 0, np.inf, limit=400)[0] / np.pi
    return (u ** 2 * s_w(0.0) + cross + p.heading_jump_rate * v2 / 2) / tx


def fit_noise_terms(taus, stat, se, params, settings, rolling=None):
    """{perpendicular_variance, friction_perpendicular, torque_variance,
    friction_rotational, heading_jump_rate, perpendicular_chi2, heading_chi2, rolling} for
    the gamma and noise_time of ``params``.  ``rolling`` which sideways rule (None: decide):
    True the sideways-path fit (fit_sideways), valid while the axis turns by little within
    one sideways relaxation time, 2 D_r / gamma_perp <= SMALL_TURN_RAD2; False (a rod that
    turns faster, the tumblers) the friction across the axis equal to gamma and
    perpendicular_variance fitted to the perpendicular displacement where the axis has
    hardly turned (<dphi^2> <= PERP_TURN_MAX_RAD2, the shortest tau always)."""
    g, tx = params["friction"], params["noise_time"]
    turn = taus >= settings.turn_tau_min * (1 - 1e-9)
    if turn.sum() < 2:                   # tracks too short for the window: the two longest taus
        turn = np.arange(taus.size) >= taus.size - 2
    jr = float(stat["jump_rate"][0]) if "jump_rate" in stat else 0.0
    vt, gr, chi2 = fit_heading(taus[turn], stat["msd_turn"][turn], se["msd_turn"][turn], tx,
                               settings.aspect_ratio, jr)
    heading = {"torque_variance": vt, "friction_rotational": gr, "heading_jump_rate": jr}
    short = taus <= settings.perp_tau_max * (1 + 1e-9)
    if rolling is not False:
        side = short.copy()
        side[:2] = True
        vp, gp, side_chi2 = fit_sideways(taus[side], stat["var_side"][side], se["var_side"][side],
                                         tx, turning_variance({**params, **heading}, settings.aspect_ratio))
        if rolling is None:
            rolling = 2 * rotational_diffusion({**params, **heading}) / gp <= SMALL_TURN_RAD2
    if not rolling:
        fixed = short & (stat["msd_turn"] <= PERP_TURN_MAX_RAD2)
        fixed[0] = True
        y, w = stat["var_perp"][fixed], 1 / _floor(se["var_perp"][fixed], stat["var_perp"][fixed]) ** 2
        u = model.unit_perpendicular_variance(g, tx, taus[fixed])
        vp, gp = max(float(np.sum(w * u * y) / np.sum(w * u * u)), 0.0), g
        side_chi2 = float(np.sum(w * (vp * u - y) ** 2))
    return {"perpendicular_variance": vp, "friction_perpendicular": gp, **heading,
            "perpendicular_chi2": side_chi2, "heading_chi2": chi2, "rolling": bool(rolling)}


def rotational_diffusion(p: dict) -> float:
    """Long-tau D_r (rad^2/t0) of the 2D rod: the torque noise's V_t tau_xi / (2 gamma_r^2)
    plus the jumps' rate <u^2> / 2."""
    return (p["torque_variance"] * p["noise_time"] / (2 * p["friction_rotational"] ** 2)
            + p.get("heading_jump_rate", 0.0) * model.JUMP_MEAN_SQUARE / 2)


def row_params(row: dict, aspect_ratio: float = 2.0):
    """ModelParams of a calibration row (every channel it has; a channel it lacks or holds as
    None takes the model's default)."""
    return model.model_params(aspect_ratio=aspect_ratio,
                              **{k: row.get(k) for k in (*drive_table.REQUIRED, *drive_table.OPTIONAL)})


def _wasserstein(x_sorted, cdf, lo, hi):
    """W1 distance between the empirical distribution of ``x_sorted`` and a CDF."""
    grid = np.linspace(lo, hi, 4001)
    ecdf = np.searchsorted(x_sorted, grid, side="right") / x_sorted.size
    return float(np.trapezoid(np.abs(ecdf - cdf(grid)), grid))


def misfit(tracks, lags, taus, params, aspect_ratio: float = 2.0) -> list:
    """Remaining misfit at each tau.  Axial: means and sds of both, Kolmogorov-Smirnov
    distance and Wasserstein-1 distance [d] between the pooled 3D displacements and the 2D
    model; ``wasserstein_rel`` = W1 / sd_3D.  Perpendicular [d] and heading [rad]
    (``perpendicular``, ``heading`` dicts): sd of both, W1 and W1 / sd_3D (the sideways
    path against the fixed-axis formula, and the torque noise alone for the heading:
    the jumps and the coupling of the channels are in the closure, calibration.closure)."""
    p = row_params(params, aspect_ratio)
    mean2, sd2 = model.axial_mean_sd(p, taus)
    out = []
    for j, (lag, tau) in enumerate(zip(lags, taus)):
        x = np.sort(targets.pooled(tracks, lag, "parallel"))
        n = x.size
        cdf = model.axial_cdf(p, tau, x)
        ks = float(max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n)))
        lo, hi = min(x[0], mean2[j] - 6 * sd2[j]), max(x[-1], mean2[j] + 6 * sd2[j])
        w1 = _wasserstein(x, lambda g: model.axial_cdf(p, tau, g), lo, hi)
        row = {"tau": float(tau), "mean_3d": float(x.mean()), "mean_2d": float(mean2[j]),
               "sd_3d": float(x.std()), "sd_2d": float(sd2[j]), "ks": ks, "wasserstein": w1,
               "wasserstein_rel": w1 / max(float(x.std()), 1e-300)}
        for ch in ("perpendicular", "heading"):
            y = np.sort(targets.pooled_sideways(tracks, lag) if ch == "perpendicular"
                        else targets.pooled(tracks, lag, ch))
            sd3 = float(y.std())
            if not sd3 > 0:
                row[ch] = {"sd_3d": sd3, "sd_2d": float("nan"), "wasserstein": float("nan"),
                           "wasserstein_rel": float("nan")}
                continue
            f = (lambda g, ch=ch: model.channel_cdf(p, ch, tau, g))
            var = (single.stationary_perpendicular_variance if ch == "perpendicular"
                   else single.stationary_heading_variance)(p, [tau])[0]
            sd_2d = float(np.sqrt(var))
            w = _wasserstein(y, f, min(y[0], -8 * sd3), max(y[-1], 8 * sd3))
            row[ch] = {"sd_3d": sd3, "sd_2d": sd_2d, "wasserstein": w, "wasserstein_rel": w / sd3}
        out.append(row)
    return out


def fit_gamma(tracks: targets.Tracks, settings: FitSettings, plate_speed: float | None = None) -> dict:
    """Fit one Gamma. ``plate_speed`` A w [d/t0] for the phase-locking check (None: none).
    Returns a row of the calibration table (reduced units), with 'excluded' set to a reason
    instead of the fit when most seeds are phase-locked."""
    mom = targets.seed_moments(tracks, settings.taus, settings.jump_tau)
    taus = mom.taus
    drifts = mom.drifts()
    is_locked = ((drifts < settings.locked_speed * plate_speed)
                 & (mom.rms_speeds() < settings.locked_speed * plate_speed)
                 if plate_speed else np.zeros(drifts.size, bool))
    locked = int(np.sum(is_locked))
    row = {"n_seeds": mom.n_seeds, "locked_seeds": locked, "dropped_seeds": [],
           "seed_drifts": [float(v) for v in drifts]}
    if locked > mom.n_seeds / 2:
        row["excluded"] = (f"{locked} of {mom.n_seeds} seeds phase-locked (drift and rms speed "
                           f"below {settings.locked_speed} A w): no drive to calibrate")
        return row
    if locked:      # a rod locked in a flat periodic bounce is not the drifting rod of the 2D model
        row["dropped_seeds"] = [int(sd) for sd, lk in zip(tracks.seeds, is_locked) if lk]
        keep = np.flatnonzero(~is_locked)
        mom, tracks = mom.subset(keep), tracks.subset(keep)
    rng = np.random.default_rng(settings.seed)
    resamples = targets.bootstrap(mom, settings.n_boot, rng)
    stat = mom.pooled()
    se = targets.statistic_errors(mom, resamples)
    # the fixed-axis axial model holds while the axis has hardly turned (the two shortest
    # taus always): a tumbling rod's displacement along its initial axis over longer tau
    # measures its turning, which the heading channel carries
    axial = stat["msd_turn"] <= AXIAL_TURN_MAX_RAD2
    axial[:2] = True
    ta, sa, ea = taus[axial], _masked(stat, axial), _masked(se, axial)
    params, chi2, theta = fit_axial(ta, sa, ea, settings)
    noise = fit_noise_terms(taus, stat, se, params, settings)
    heading_chi2, side_chi2 = noise.pop("heading_chi2"), noise.pop("perpendicular_chi2")
    rolling = noise.pop("rolling")
    boots = []
    for idx in resamples:
        s = mom.pooled(idx)
        b, _, _ = fit_axial(ta, _masked(s, axial), ea, settings, start=theta)
        b.update(fit_noise_terms(taus, s, se, b, settings, rolling))
        b.pop("heading_chi2"), b.pop("perpendicular_chi2"), b.pop("rolling")
        boots.append(b)
    params.update(noise)
    for k in list(params):
        vals = np.array([b[k] for b in boots])
        fixed = k in ("friction", "noise_time") and k not in settings.free
        row[k] = float(params[k])
        row[k + "_err"] = None if fixed else float(np.std(vals, ddof=1))
    drift = np.array([b["drive_mean"] / b["friction"] for b in boots])
    row["drift"], row["drift_err"] = params["drive_mean"] / params["friction"], float(np.std(drift, ddof=1))
    diff = np.array([b["drive_variance"] * b["noise_time"] / (2 * b["friction"] ** 2) for b in boots])
    row["diffusivity"] = params["drive_variance"] * params["noise_time"] / (2 * params["friction"] ** 2)
    row["diffusivity_err"] = float(np.std(diff, ddof=1))
    rot = np.array([rotational_diffusion(b) for b in boots])
    row["rotational_diffusion"] = rotational_diffusion(params)
    row["rotational_diffusion_err"] = float(np.std(rot, ddof=1))
    row["chi2"], row["dof"] = chi2, int(2 * len(ta) - len(settings.free))
    row["axial_taus"] = ta.tolist()
    row["heading_chi2"] = heading_chi2
    row["perpendicular_chi2"] = side_chi2
    row["sideways_rule"] = "rolling" if rolling else "isotropic"
    row["aspect_ratio"] = float(settings.aspect_ratio)
    row["at_bound"] = at_bound(row)
    for name in row["at_bound"]:
        row[name + "_err"] = None               # the bound, not a measurement
    row["misfit"] = misfit(tracks, tracks.lags(settings.taus), taus, params, settings.aspect_ratio)
    row["statistics"] = {"tau": taus.tolist(), **{k: v.tolist() for k, v in stat.items()},
                         **{k + "_se": v.tolist() for k, v in se.items()}}
    return row

"""The paper's claims as tests on measured numbers, each with the paper's words and a criterion.

Each claim function takes the measures ({run name: combined measure dict, see
:mod:`.seeds`}) or the single-rod summary rows, and returns one entry of ``claims.json``:

``claim``        the claim in short;
``quote``        the sentence(s) of the paper it tests, verbatim from the reference's LaTeX;
``criterion``    what "holds" means here (following the quote and no more);
``measured``, ``uncertainty`` (one standard error), ``holds`` (bool, or None when a measure or
                 the error its criterion needs is missing, or a run is not stationary);
``runs``         what it was measured on;
``extra``        True for a check the paper does not make (not counted in the verdict);
``stationary``   False if a run's window halves differ beyond error in a quantity the claim
                 rests on (the claim is then undecided), None if that could not be decided;
``criterion_v1``, ``holds_v1``, ``measured_v1``, ``change``
                 for a criterion changed on reading the paper: the earlier criterion, its
                 verdict and measured value on the same runs, and the reason for the change.

"Beyond error" means by more than two standard errors.
"""
from __future__ import annotations

import math

import numpy as np

#: Aggregated: the area fraction in the outer band (one rod length) is at least this many
#: times that of the centre (r < R/2).
AGGREGATED = 2.0
#: "Much less" of the first criterion: the aggregation number falls at least by this factor.
MUCH_LESS = 0.5
#: Giant fluctuations have slope 1; "far from giant" of the first criterion was below this.
FAR_FROM_GIANT_V1 = 0.9
#: "A few rod lengths".
FEW_ROD_LENGTHS = 4.0
#: Impact phases count as random when their spread is at least this fraction of the spread of
#: random-phase impacts (and, in the first criterion, of a uniform distribution).
RANDOM_PHASE_FRACTION = 0.8


def _scalar(results, run, key):
    entry = results[run][key]
    value, error = entry["value"], entry["error"]
    return (np.nan if value is None else value), (np.nan if error is None else error)


def _finite(x):
    return x is not None and not isinstance(x, bool) and math.isfinite(x)


def _claim(claim, quote, criterion, measured, uncertainty, holds, runs, needs_error=True, **extra):
    """One claims.json entry; ``holds`` is None when the measure, or the error its criterion
    needs, is missing or not finite."""
    known = _finite(measured) and (_finite(uncertainty) or not needs_error)
    entry = {"claim": claim, "quote": quote, "criterion": criterion,
             "measured": measured if _finite(measured) else None,
             "uncertainty": uncertainty if _finite(uncertainty) else None,
             "holds": bool(holds) if known else None, "runs": runs, "extra": False, "stationary": None}
    entry.update(extra)
    return entry


def _changed(entry, criterion_v1, measured_v1, holds_v1, change):
    """``entry`` with the earlier criterion, its measured value and verdict, and the reason."""
    entry.update(criterion_v1=criterion_v1, measured_v1=measured_v1 if _finite(measured_v1) else None,
                 holds_v1=bool(holds_v1) if _finite(measured_v1) else None, change=change)
    return entry


def _ratio(a, sa, b, sb):
    """a / b and its standard error (independent errors)."""
    if b == 0:
        return float("nan"), float("nan")
    return a / b, math.hypot(sa / b, a * sb / b ** 2)


def trend(x, y, sy):
    """Weighted least-squares slope of y against x and its standard error (errors sy, floored at
    1e-12; scaled up by sqrt(chi2/dof) when the points scatter more than their errors)."""
    x, y, w = np.asarray(x, float), np.asarray(y, float), 1.0 / np.maximum(np.asarray(sy, float), 1e-12) ** 2
    xm, ym = np.sum(w * x) / w.sum(), np.sum(w * y) / w.sum()
    sxx = np.sum(w * (x - xm) ** 2)
    slope = np.sum(w * (x - xm) * (y - ym)) / sxx
    chi2 = np.sum(w * (y - ym - slope * (x - xm)) ** 2)
    scale = max(1.0, chi2 / (len(x) - 2)) if len(x) > 2 else 1.0
    return float(slope), float(math.sqrt(scale / sxx))


def wall_aggregation_at_gamma2(results):
    a, sa = _scalar(results, "gamma2_n500", "wall_aggregation")
    return _claim("Rods aggregate at the wall at Gamma = 2 (N = 500, R_S)",
                  "For $F =0.25, V=0.16$ which correspond to $\\Gamma=2$, we find that rods tend to aggregate "
                  "at the boundary in agreement with experiment.",
                  f"wall/centre area-fraction ratio above {AGGREGATED:g} beyond error",
                  a, sa, a - 2 * sa > AGGREGATED, ["gamma2_n500"])


def less_aggregation_at_gamma4(results):
    a, sa = _scalar(results, "gamma4_n500", "wall_aggregation")
    b, sb = _scalar(results, "gamma2_n500", "wall_aggregation")
    r, sr = _ratio(a, sa, b, sb)
    entry = _claim("Aggregation at the wall is less pronounced at Gamma = 4 than at Gamma = 2, the density "
                   "about uniform",
                   "As $\\Gamma$ is increased, so do fluctuations, and the aggregation at the boundaries becomes "
                   "less and less pronounced. [...] the time-averaged number density of the polar rods appear "
                   "more or less uniform across the cavity for $\\Gamma > 3$",
                   f"wall/centre ratio at Gamma = 4 below that at Gamma = 2 and below {AGGREGATED:g} (not "
                   "aggregated), both beyond error (measured: the ratio at Gamma = 4)",
                   a, sa, (a + 2 * sa < AGGREGATED) and (a - b + 2 * math.hypot(sa, sb) < 0),
                   ["gamma4_n500", "gamma2_n500"])
    return _changed(entry, f"ratio of the aggregation numbers (Gamma 4 over Gamma 2) below {MUCH_LESS:g} beyond "
                           "error", r, r + 2 * sr < MUCH_LESS,
                    "the paper says 'less and less pronounced' and 'more or less uniform for Gamma > 3', not "
                    "'less by a factor of two'")


def no_aggregation_of_short_rods(results):
    a, sa = _scalar(results, "gamma2_n500_aspect1.1", "wall_aggregation")
    return _claim("Rods of aspect ratio 1.1 do not aggregate at the wall (Gamma = 2, N = 500)",
                  "Indeed, aggregation doesn't occur at the boundary for small $A_r=1.1$",
                  f"wall/centre area-fraction ratio below {AGGREGATED:g} beyond error",
                  a, sa, a + 2 * sa < AGGREGATED, ["gamma2_n500_aspect1.1"])


def shorter_rods_cluster_less(results, plan_runs):
    """At equal area fraction, fewer rods of A_r = 1.1 than of A_r = 2 reach the wall."""
    short = next(r["name"] for r in plan_runs if "equal_area" in r["roles"])
    a, sa = _scalar(results, short, "wall_fraction")
    b, sb = _scalar(results, "gamma2_n500", "wall_fraction")
    return _claim("Clustering at the wall decreases as A_r is reduced, at equal area fraction (Gamma = 2)",
                  "Simulations show decrease of clustering as $A_r$ is reduced ($\\Gamma=2$).",
                  "fraction of rods within 1 d of the wall smaller for A_r = 1.1 than for A_r = 2 at the same "
                  "area fraction, beyond error (measured: the difference, A_r 1.1 minus A_r 2)",
                  a - b, math.hypot(sa, sb), a - b + 2 * math.hypot(sa, sb) < 0, [short, "gamma2_n500"])


def fluctuations_above_sqrt_n(results, run, label, extra=False):
    s, ss = _scalar(results, run, "fluctuation_slope")
    quote = ("We consistently observe that $\\Delta n$ grows {\\em faster} than $\\sqrt{n}$, which is a signature "
             "of a clustering regime." if extra else
             "The deviations from $\\sqrt{n}$ are also clearly present in this larger system. [...] This polarity "
             "appears to destroy the emergence of giant density fluctuations")
    entry = _claim(f"Delta n grows faster than sqrt(n), far from giant ({label})" +
                   (" [extra: the paper's R_S points are experimental]" if extra else ""), quote,
                   "log-log slope above 1/2 and below 1 (giant fluctuations), both beyond error",
                   s, ss, (s - 2 * ss > 0.5) and (s + 2 * ss < 1.0), [run], extra=extra)
    return _changed(entry, f"log-log slope above 1/2 and below {FAR_FROM_GIANT_V1:g}, both beyond error", s,
                    (s - 2 * ss > 0.5) and (s + 2 * ss < FAR_FROM_GIANT_V1),
                    "giant fluctuations have slope 1; 'far from giant' is a slope below 1, not below 0.9" +
                    ("; the paper's R_S points are experimental, so this simulation slope is an extra"
                     if extra else ""))


def area_fraction(model):
    """Projected area fraction N a(A_r) / (pi R^2) of a stored model configuration."""
    from reduced2d.shape import rod_area
    return model["n_rods"] * rod_area(model["aspect_ratio"]) / (math.pi * model["radius"] ** 2)


SERIES = {"area_fraction": area_fraction, "aspect_ratio": lambda model: model["aspect_ratio"]}


def order_grows_with(results, names, variable, label):
    """Q against ``variable`` ("area_fraction" or "aspect_ratio") over the runs ``names``."""
    known = [n for n in names if _finite(results[n]["Q"]["value"]) and _finite(results[n]["Q"]["error"])]
    x = [SERIES[variable](results[n]["model"]) for n in known]
    y = [results[n]["Q"]["value"] for n in known]
    sy = [results[n]["Q"]["error"] for n in known]
    slope, se = trend(x, y, sy) if len(known) >= 3 and len(known) == len(names) else (float("nan"), None)
    return _claim(f"Local orientational order Q grows with {label}",
                  "shows significant local orientational order present in our system at high enough $\\rho$ "
                  "and $A_r$",
                  f"weighted slope dQ/d({variable}) positive beyond error (every point with its error)",
                  slope, se, se is not None and slope - 2 * se > 0, list(names))


def correlation_decays_within_few_lengths(results, runs, label):
    """The short-lag C(r) of every run in ``runs`` decays within a few rod lengths."""
    lengths = [_scalar(results, run, "contact_decay_length_short") for run in runs]
    rod = results[runs[0]]["model"]["aspect_ratio"]
    worst, se = max(lengths, key=lambda x: x[0] + 2 * x[1])
    entry = _claim(f"C(r) decays within a few rod lengths ({label})",
                   "The correlations decay over a distance of a few rod lengths which confirms the lack of the "
                   "long-range order in the system.",
                   f"1/e decay length beyond contact of C(r) from rod velocities over 0.25 s below "
                   f"{FEW_ROD_LENGTHS:g} rod lengths beyond error in every run (measured: the largest, in rod "
                   f"lengths; over 5 s: see the runs)", worst / rod, se / rod,
                   all(a + 2 * b < FEW_ROD_LENGTHS * rod for a, b in lengths), list(runs))
    v1 = [_scalar(results, run, "contact_decay_length") for run in runs]
    worst1, se1 = max(v1, key=lambda x: x[0] + 2 * x[1])
    return _changed(entry, "the same on velocities over 5 s (the box-field average of Fig. 4a-c)", worst1 / rod,
                    all(a + 2 * b < FEW_ROD_LENGTHS * rod for a, b in v1),
                    "the paper states tau = 5 s for the box velocity fields of Fig. 4a-c, not for C(r), which "
                    "it defines on the velocities of single rods: the criterion uses rod velocities over a "
                    "short lag (0.25 s); the 5 s one is kept beside it")


def angle_peaks_at_zero(results):
    run = "gamma3_n900"
    peak, half_bin = _scalar(results, run, "velocity_orientation_peak")
    return _claim("The distribution of the angle between box velocity and box orientation peaks at 0",
                  "there is a significant maximum of this distribution at angle 0",
                  "the most populated angle bin is the one centred on 0 (uncertainty: half a bin)", peak, half_bin,
                  abs(peak) <= half_bin, [run])


def swirls_larger_in_larger_system(results, small, large, label):
    a, sa = _scalar(results, large, "swirl_coherence")
    b, sb = _scalar(results, small, "swirl_coherence")
    entry = _claim(f"Swirls are more pronounced in the larger system ({label})",
                   "The coherent structures become more pronounced when the system size is increased",
                   "box coherence |<v>_box| / <|v|>_box of the 5 s velocity field in 2d boxes within r < 0.7 R "
                   "larger in R_L than in R_S beyond error (measured: R_L minus R_S)",
                   a - b, math.hypot(sa, sb), a - b - 2 * math.hypot(sa, sb) > 0, [large, small])
    c, sc = _scalar(results, large, "contact_decay_length")
    d, sd = _scalar(results, small, "contact_decay_length")
    return _changed(entry, "velocity correlation length (1/e beyond contact) in R_L exceeds that in R_S beyond error",
                    c - d, c - d - 2 * math.hypot(sc, sd) > 0,
                    "the sentence is about the coherent structures of the box-averaged velocity field (Fig. "
                    "4b,c), not a correlation length, which the paper says decays within a few rod lengths")


def single_rod_drift(rows):
    sel = [r for r in rows if r["gamma"] > 1.5 + 1e-9]
    gammas = [r["gamma"] for r in sel]
    v = np.array([r["v_parallel_mm_s"] for r in sel])
    s = np.array([r["v_parallel_sem_mm_s"] for r in sel])
    rms = np.array([r["v_rms_mm_s"] for r in sel])
    srms = np.array([r["v_rms_sem_mm_s"] for r in sel])
    slope, se = trend(gammas, v, s) if len(sel) > 1 else (float("nan"), float("nan"))
    slope_rms, se_rms = trend(gammas, rms, srms) if len(sel) > 1 else (float("nan"), float("nan"))
    holds = bool(np.all(v - 2 * s > 0) and slope - 2 * se > 0 and slope_rms - 2 * se_rms > 0)
    entry = _claim("A single rod drifts toward its light end for Gamma > 1.5; its mean and rms speed grow with Gamma",
                   "For $\\Gamma > 1.5$, the rod shows a robust net motion in the direction of the lighter end of "
                   "the rod [...] The mean and the rms velocity increase with $\\Gamma$ in our system",
                   "drift positive beyond error at every Gamma > 1.5 of the sweep, and the weighted slopes of the "
                   "drift and of the rms speed against Gamma over those Gammas positive beyond error (measured: "
                   "the drift's slope in mm/s per unit Gamma)", slope, se, holds, ["single_rod/sweep.h5"],
                   rms_slope=slope_rms, rms_slope_error=se_rms)
    three = [r for r in rows if any(abs(r["gamma"] - g) < 1e-9 for g in (2.0, 3.0, 4.0))]
    v3 = np.array([r["v_parallel_mm_s"] for r in three])
    s3 = np.array([r["v_parallel_sem_mm_s"] for r in three])
    slope3, se3 = trend([r["gamma"] for r in three], v3, s3) if len(three) > 1 else (float("nan"), float("nan"))
    return _changed(entry, "drift positive beyond error at Gamma = 2, 3, 4 and its slope against Gamma over "
                           "those three positive beyond error", slope3,
                    bool(np.all(v3 - 2 * s3 > 0) and slope3 - 2 * se3 > 0),
                    "the paper's drift holds for every Gamma > 1.5 it measured, and it says the rms velocity "
                    "grows as well; the first criterion looked at Gamma = 2, 3, 4 and the mean only")


def single_rod_sideways(rows):
    pulls = [abs(r["v_perpendicular_mm_s"]) / max(r["v_perpendicular_sem_mm_s"], 1e-12) for r in rows
             if r["gamma"] >= 2.0 - 1e-9]
    worst = float(max(pulls))
    return _claim("Displacements perpendicular to the rod axis are centred on zero",
                  "While the PDF in the perpendicular direction are centered at zero",
                  "mean sideways velocity within 3 standard errors of 0 at every Gamma >= 2 "
                  "(measured: the largest abs(v_perp) / sem)", worst, None, worst < 3.0, ["single_rod/sweep.h5"],
                  needs_error=False)


def single_rod_impacts(rows):
    sel = [r for r in rows if r["gamma"] >= 2.0 - 1e-9]
    cycles = float(np.median([1.0 / r["impacts_per_cycle_camera"] if r["impacts_per_cycle_camera"] > 0
                              else float("inf") for r in sel]))
    spread = float(np.median([r["impact_phase_spread_camera"] for r in sel]))
    reference = float(np.median([r["random_phase_spread_camera"] for r in sel]))
    entry = _claim("The rod hits the plate once every few cycles, at random phases",
                   "By imaging from the side, we find that rods undergo short collisions with the bottom of the "
                   "container once every few cycles at random phases of the cycle",
                   f"impacts seen by a side camera (after flights of at least 3 ms): median over Gamma >= 2 of "
                   f"the plate cycles between them >= 2, and of their phase spread at least "
                   f"{RANDOM_PHASE_FRACTION:g} of the spread of random-phase impacts (measured: cycles between "
                   f"impacts; phase spread {spread:.2f}, random-phase spread {reference:.2f})",
                   cycles, None, cycles >= 2.0 and spread >= RANDOM_PHASE_FRACTION * reference,
                   ["single_rod/sweep.h5"], needs_error=False, phase_spread=spread,
                   random_phase_spread=reference)
    cycles1 = float(np.median([r["cycles_between_impacts"] for r in sel]))
    spread1 = float(np.median([r["impact_phase_spread"] for r in sel]))
    return _changed(entry, "median over Gamma >= 2 of the plate cycles between impacts (after flights of 1 ms) "
                           ">= 2 and of the impact phase spread >= 0.8 (1 = uniform)", cycles1,
                    cycles1 >= 2.0 and spread1 >= RANDOM_PHASE_FRACTION,
                    "the paper counts collisions 'by imaging from the side', so flights a camera resolves; and "
                    "impacts at random moments are not uniform in phase: their rate follows the speed at which "
                    "plate and rod approach, so the reference is random-phase impacts, not a uniform phase")


#: The quantities whose window halves decide stationarity for each kind of claim.
STATIONARY_ON = {"wall": ("wall_fraction",), "order": ("Q",), "fluctuations": ("wall_fraction",),
                 "velocity": ("wall_fraction", "Q")}


def _stationarity(entry, results, quantities):
    """Mark ``entry`` undecided when one of its runs is not stationary in ``quantities``."""
    verdicts = [results[run].get("stationary", {}).get(q) for run in entry["runs"] for q in quantities]
    if any(v is False for v in verdicts):
        entry["stationary"] = False
        entry["holds"] = None
    elif verdicts and all(v is True for v in verdicts):
        entry["stationary"] = True
    entry["stationary_on"] = list(quantities)
    return entry


def evaluate(results: dict, rows: list, plan: dict) -> list:
    """Every claim in the order of the paper; ``plan`` names the runs of each series."""
    runs = plan["collective"]["runs"]

    def series(role):
        return [r["name"] for r in runs if role in r["roles"]]
    fig4 = series("fig4")
    fig4_small = next(n for n in fig4 if n not in series("large"))
    fig4_large = next(n for n in fig4 if n in series("large"))
    collective = [
        (wall_aggregation_at_gamma2(results), "wall"),
        (less_aggregation_at_gamma4(results), "wall"),
        (no_aggregation_of_short_rods(results), "wall"),
        (shorter_rods_cluster_less(results, runs), "wall"),
        (fluctuations_above_sqrt_n(results, "gamma3_n5500_large", "Gamma = 3, N = 5500, R_L"), "fluctuations"),
        (fluctuations_above_sqrt_n(results, "gamma3_n900", "Gamma = 3, N = 900, R_S", extra=True), "fluctuations"),
        (order_grows_with(results, series("density"), "area_fraction", "density"), "order"),
        (order_grows_with(results, series("aspect"), "aspect_ratio", "aspect ratio"), "order"),
        (correlation_decays_within_few_lengths(results, ["gamma3_n900"], "Gamma = 3, N = 900, R_S"), "velocity"),
        (correlation_decays_within_few_lengths(results, [fig4_small, fig4_large],
                                               "paper's drive F0 = 1, area fraction 0.68, R_S and R_L"), "velocity"),
        (angle_peaks_at_zero(results), "velocity"),
        (swirls_larger_in_larger_system(results, fig4_small, fig4_large,
                                        "paper's drive F0 = 1, area fraction 0.68"), "velocity"),
        (swirls_larger_in_larger_system(results, "gamma3_n900", "gamma3_n5500_large",
                                        "Gamma = 3, N = 900 and 5500"), "velocity"),
    ]
    return [single_rod_drift(rows), single_rod_sideways(rows), single_rod_impacts(rows)] + \
        [_stationarity(entry, results, STATIONARY_ON[kind]) for entry, kind in collective]


def verdict(claims: list) -> tuple[int, int]:
    """(claims that hold, claims counted): the extras are not counted."""
    counted = [c for c in claims if not c.get("extra")]
    return sum(1 for c in counted if c["holds"]), len(counted)

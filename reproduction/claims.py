"""The paper's claims decided by the criteria of ``criteria.toml`` (read that file first).

Each claim of the criteria file names conditions on statistics; this module computes each
statistic on the whole window and on its two halves, with errors, and decides the claim by the
file's rules (:func:`decide`). One entry of ``claims.json`` per claim:

``id``, ``claim``, ``quote``, ``criterion``, ``source`` (experiment, simulation, or chain: the
                 calibrated chain beside a claim the paper makes at its own drive)
``conditions``   each condition: ``statistic``, ``sense``, ``threshold``, ``value``, ``error``,
                 ``halves`` ([{"value", "error"}] x 2), ``verdict`` (pass, fail, within_error,
                 missing) and ``stability`` (stable, drift, cross, missing)
``measured``, ``uncertainty``, ``statistic_halves``
                 the deciding condition's statistic (the closest to its threshold in units of its
                 error among the decisive ones)
``holds``        True, False, or None (undecided, ``undecided`` says why: within_error, drift,
                 cross, missing) and ``drift`` (the change between the halves of the deciding
                 statistic and its share of the distance to the threshold)
``reference``, ``reference_error``  the null of the comparison, where there is one
``runs``, ``stationary`` ({run: {wall_fraction, Q}} halves agreeing, a diagnostic)
``criterion_v1``, ``measured_v1``, ``holds_v1``, ``change``
                 where the claim was decided by another criterion before: that criterion, its
                 value and verdict on the same runs, and why it changed.
"""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass

import numpy as np

from reduced2d.shape import PAPER_T0_S

CRITERIA_PATH = os.path.join(os.path.dirname(__file__), "criteria.toml")


def load_criteria(path=CRITERIA_PATH) -> dict:
    """The criteria file: {"rules": {...}, "claim": [...]}."""
    with open(path, "rb") as fh:
        return tomllib.load(fh)


CRITERIA = load_criteria()
RULES = CRITERIA["rules"]
SPECS = {spec["id"]: spec for spec in CRITERIA["claim"]}


def criteria_provenance(path=CRITERIA_PATH) -> dict:
    """{"sha256": of the criteria file, "commit": the last commit that changed it (None outside a
    git work tree)}."""
    import hashlib
    import subprocess
    with open(path, "rb") as fh:
        digest = hashlib.sha256(fh.read()).hexdigest()
    try:
        commit = subprocess.run(["git", "log", "-1", "--format=%h", "--", os.path.basename(path)],
                                cwd=os.path.dirname(path), capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return {"sha256": digest, "commit": commit or None}


def _finite(x):
    return x is not None and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class Stat:
    """A statistic on the whole window (``value`` +- ``error``) and on its two halves
    (``halves``: ((value, error), (value, error)) or None); None for what is missing."""

    value: float | None
    error: float | None = None
    halves: tuple | None = None

    @staticmethod
    def of(entry, halves=None):
        """From a {"value", "error"} entry and a list of two such entries."""
        def pair(e):
            return (e["value"] if _finite(e["value"]) else None, e["error"] if _finite(e["error"]) else None)
        value, error = pair(entry)
        return Stat(value, error, tuple(pair(h) for h in halves) if halves else None)

    def _map(self, other, f, ferr):
        def one(a, sa, b, sb):
            if a is None or b is None:
                return None, None
            v = f(a, b)
            err = ferr(a, sa, b, sb) if sa is not None and sb is not None else None
            return (v if math.isfinite(v) else None), (err if err is not None and math.isfinite(err) else None)
        v, e = one(self.value, self.error, other.value, other.error)
        halves = (tuple(one(*h, *o) for h, o in zip(self.halves, other.halves))
                  if self.halves and other.halves else None)
        return Stat(v, e, halves)

    def __sub__(self, other):
        return self._map(other, lambda a, b: a - b, lambda a, sa, b, sb: math.hypot(sa, sb))

    def ratio(self, reference):
        """self / reference (a Stat without halves: the reference is the same for both)."""
        ref = Stat(reference.value, reference.error, ((reference.value, reference.error),) * 2)
        return self._map(ref, lambda a, b: a / b if b else float("nan"),
                         lambda a, sa, b, sb: math.hypot(sa / b, a * sb / b ** 2) if b else float("nan"))

    def scale(self, factor):
        def one(v, e):
            return (None if v is None else v * factor), (None if e is None else e * abs(factor))
        return Stat(*one(self.value, self.error), tuple(one(*h) for h in self.halves) if self.halves else None)


def stat(results, run, key):
    """The statistic ``key`` of a combined run measure, with its halves."""
    m = results[run]
    return Stat.of(m[key], m.get("halves", {}).get(key))


# ---------------------------------------------------------------- the rules


def judge(value, error, sense, threshold, k=None):
    """pass, fail, within_error or missing for one statistic (error None or 0: on its value)."""
    k = RULES["beyond_error"] if k is None else k
    if value is None:
        return "missing"
    margin = value - threshold if sense == "above" else threshold - value
    if not error:                        # no error (or an exact count): decided on the value
        return "pass" if margin > 0 else "fail"
    if margin > k * error:
        return "pass"
    return "fail" if margin < -k * error else "within_error"


def stability(s: Stat, threshold):
    """stable, cross (a half on the other side of the threshold from the whole window), drift
    (the halves differ by at least drift_fraction of the whole's distance to the threshold), or
    missing (no halves)."""
    if s.value is None or not s.halves or any(h[0] is None for h in s.halves):
        return "missing"
    side = np.sign(s.value - threshold)
    if any(np.sign(h[0] - threshold) != side for h in s.halves):
        return "cross"
    change = abs(s.halves[1][0] - s.halves[0][0])
    return "stable" if change < RULES["drift_fraction"] * abs(s.value - threshold) else "drift"


def _pull(c):
    """Distance of a condition's statistic to its threshold in units of its error."""
    if c["value"] is None:
        return math.inf
    return abs(c["value"] - c["threshold"]) / (c["error"] if c["error"] else 1.0)


def decide(conditions):
    """(holds, undecided reason or None, the deciding condition) from evaluated conditions
    (each with ``verdict`` and ``stability``), by the rules of the criteria file."""
    failing = [c for c in conditions if c["verdict"] == "fail"]
    if failing:
        steady = [c for c in failing if c["stability"] == "stable"]
        if steady:
            return False, None, max(steady, key=_pull)
        worst = max(failing, key=_pull)
        return None, worst["stability"], worst
    if any(c["verdict"] == "missing" for c in conditions):
        return None, "missing", next(c for c in conditions if c["verdict"] == "missing")
    if any(c["verdict"] == "within_error" for c in conditions):
        return None, "within_error", min((c for c in conditions if c["verdict"] == "within_error"), key=_pull)
    unstable = [c for c in conditions if c["stability"] != "stable"]
    if unstable:
        return None, unstable[0]["stability"], unstable[0]
    return True, None, min(conditions, key=_pull)


def condition(label, s: Stat, sense, threshold):
    """One evaluated condition of a claim."""
    return {"statistic": label, "sense": sense, "threshold": threshold, "value": s.value, "error": s.error,
            "halves": [{"value": v, "error": e} for v, e in s.halves] if s.halves else None,
            "verdict": judge(s.value, s.error, sense, threshold), "stability": stability(s, threshold)}


def entry(claim_id, stats, runs, reference=None, **extra):
    """The claims.json entry of ``claim_id``: ``stats`` holds, for each condition of the
    criteria file in order, one Stat or a list of (label suffix, Stat) (one condition applied to
    several statistics, e.g. at every Gamma)."""
    spec = SPECS[claim_id]
    conditions = []
    for cond, s in zip(spec["conditions"], stats):
        for suffix, one in (s if isinstance(s, list) else [("", s)]):
            label = cond["statistic"] + (f" [{suffix}]" if suffix else "")
            conditions.append(condition(label, one, cond["sense"], cond["threshold"]))
    holds, why, deciding = decide(conditions)
    drift = None
    if deciding["halves"] and all(h["value"] is not None for h in deciding["halves"]):
        change = deciding["halves"][1]["value"] - deciding["halves"][0]["value"]
        distance = abs(deciding["value"] - deciding["threshold"]) if deciding["value"] is not None else None
        drift = {"change": change, "share_of_distance": change / distance if distance else None}
    out = {"id": claim_id, "claim": spec["claim"], "quote": spec["quote"], "criterion": spec["criterion"],
           "source": spec["source"], "conditions": conditions, "measured": deciding["value"],
           "uncertainty": deciding["error"], "statistic": deciding["statistic"],
           "statistic_halves": deciding["halves"], "holds": holds, "undecided": why, "drift": drift,
           "runs": list(runs)}
    if reference is not None:
        out["reference"], out["reference_error"] = reference
    out.update(extra)
    return out


def changed(out, criterion_v1, measured_v1, holds_v1, change):
    """``out`` with the earlier criterion, its value and verdict on the same runs, and why."""
    out.update(criterion_v1=criterion_v1, measured_v1=measured_v1 if _finite(measured_v1) else None,
               holds_v1=holds_v1 if _finite(measured_v1) else None, change=change)
    return out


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


def trend_stat(x, stats):
    """The weighted slope of Stats against x, on the whole window and on each half."""
    def slope(points):
        if len(points) < 3 or any(v is None or e is None for v, e in points):
            return None, None
        return trend(x, [v for v, _ in points], [e for _, e in points])
    whole = slope([(s.value, s.error) for s in stats])
    halves = (tuple(slope([s.halves[h] for s in stats]) for h in (0, 1))
              if all(s.halves for s in stats) else None)
    return Stat(*whole, halves)


# ---------------------------------------------------------------- single rod


def _rod_stat(rows, half_rows, gamma, key, sem_key=None):
    def one(rs):
        r = next(r for r in rs if abs(r["gamma"] - gamma) < 1e-9)
        v = r[key]
        e = r[sem_key] if sem_key else None
        return (v if _finite(v) else None), (e if _finite(e) else None)
    return Stat(*one(rows), tuple(one(h) for h in half_rows) if half_rows else None)


def _steps(rows, half_rows, key, sem_key, gammas):
    out = []
    for a, b in zip(gammas[:-1], gammas[1:]):
        out.append((f"Gamma {a:g} to {b:g}",
                    _rod_stat(rows, half_rows, b, key, sem_key) - _rod_stat(rows, half_rows, a, key, sem_key)))
    return out


def single_rod_claims(rows, half_rows):
    """The four single-rod claims from the sweep's summary rows and those of each half of
    every 3D run's duration."""
    above = sorted(r["gamma"] for r in rows if r["gamma"] > 1.5 + 1e-9)
    from_15 = sorted(r["gamma"] for r in rows if r["gamma"] >= 1.5 - 1e-9)
    drift = entry("drift_light_end", [[(f"Gamma {g:g}", _rod_stat(rows, half_rows, g, "v_parallel_mm_s",
                                                                   "v_parallel_sem_mm_s")) for g in above]],
                  ["single_rod/sweep.h5"])
    by_gamma = [{"gamma": r["gamma"], "drift_mm_s": r["v_parallel_mm_s"],
                 "v_over_a_omega": r.get("v_parallel_over_a_omega"),
                 "standing_or_tumbling": r.get("upright_fraction")} for r in rows]
    speed = entry("speed_grows_with_gamma",
                  [_steps(rows, half_rows, "v_parallel_mm_s", "v_parallel_sem_mm_s", from_15),
                   _steps(rows, half_rows, "v_rms_mm_s", "v_rms_sem_mm_s", from_15)],
                  ["single_rod/sweep.h5"], by_gamma=by_gamma)
    sel = [r for r in rows if r["gamma"] > 1.5 + 1e-9]          # the earlier criterion's Gammas
    slope, se = trend([r["gamma"] for r in sel], [r["v_parallel_mm_s"] for r in sel],
                      [r["v_parallel_sem_mm_s"] for r in sel]) if len(sel) > 1 else (float("nan"), float("nan"))
    srms, serms = trend([r["gamma"] for r in sel], [r["v_rms_mm_s"] for r in sel],
                        [r["v_rms_sem_mm_s"] for r in sel]) if len(sel) > 1 else (float("nan"), float("nan"))
    positive = all(r["v_parallel_mm_s"] - 2 * r["v_parallel_sem_mm_s"] > 0 for r in sel)
    changed(speed, "drift positive beyond error at every Gamma > 1.5, and the weighted slopes of the drift and of "
                   "the rms speed against Gamma over those Gammas positive beyond error (measured: the drift's "
                   "slope)", slope, bool(positive and slope - 2 * se > 0 and srms - 2 * serms > 0),
            "a fitted slope over all Gammas passes a drift that rises to Gamma = 3.25 and then falls; the "
            "paper's 'increase with Gamma' is checked at every step of the sweep")

    def pulls(rs):
        values = [abs(r["v_perpendicular_mm_s"]) / max(r["v_perpendicular_sem_mm_s"], 1e-12) for r in rs
                  if r["gamma"] >= 2.0 - 1e-9]
        return (float(max(values)), None) if values else (None, None)
    sideways = entry("sideways_centred", [Stat(*pulls(rows), tuple(pulls(h) for h in half_rows))],
                     ["single_rod/sweep.h5"])

    def impacts(rs):
        s = [r for r in rs if r["gamma"] >= 2.0 - 1e-9]
        if not s:
            return (None, None), (None, None)
        cycles = float(np.median([1.0 / r["impacts_per_cycle_camera"] if r["impacts_per_cycle_camera"] > 0
                                  else float("inf") for r in s]))
        ratio = float(np.median([r["impact_phase_spread_camera"] / r["random_phase_spread_camera"] for r in s]))
        return (cycles if math.isfinite(cycles) else None, None), (ratio, None)
    whole, parts = impacts(rows), [impacts(h) for h in half_rows]
    sel = [r for r in rows if r["gamma"] >= 2.0 - 1e-9]
    reference = [r["random_phase_spread_camera"] for r in sel]
    hits = entry("impacts_few_cycles_random_phase",
                 [Stat(*whole[0], tuple(p[0] for p in parts)), Stat(*whole[1], tuple(p[1] for p in parts))],
                 ["single_rod/sweep.h5"],
                 reference=(float(np.median(reference)),
                            float(np.std(reference, ddof=1) / math.sqrt(len(reference))) if len(reference) > 1
                            else None),
                 phase_spread=float(np.median([r["impact_phase_spread_camera"] for r in sel])))
    return [drift, speed, sideways, hits]


# ---------------------------------------------------------------- collective


def stationarity(results, runs):
    """{run: {"wall_fraction", "Q"}: whether the window's halves agree} (a diagnostic)."""
    return {run: results[run].get("stationary", {}) for run in runs if run in results}


def _collective(claim_id, results, stats, runs, reference=None, **extra):
    return entry(claim_id, stats, runs, reference, stationary=stationarity(results, runs), **extra)


def enrichment(results, references, run):
    """Wall fraction of ``run`` over its uniform reference."""
    ref = references[run]["wall_fraction"]
    return stat(results, run, "wall_fraction").ratio(Stat(ref["value"], ref["error"])), (ref["value"], ref["error"])


def wall_claims(results, references):
    out = []
    for claim_id, run in (("aggregate_gamma2", "gamma2_n500"), ("aggregate_paper_drive", "paper_drive_V0.16_n500")):
        e, ref = enrichment(results, references, run)
        c = _collective(claim_id, results, [e], [run], ref)
        if claim_id == "aggregate_gamma2":
            ratio = stat(results, run, "wall_aggregation")
            changed(c, "wall/centre area-fraction ratio above 2 beyond error", ratio.value,
                    judge(ratio.value, ratio.error, "above", 2.0) == "pass",
                    "the ratio diverges as the centre empties (its Poisson error grew faster than its value); "
                    "the bounded wall fraction against its uniform reference decides")
        out.append(c)
    gather = stat(results, "gamma2_n500", "gather_time").scale(PAPER_T0_S)
    out.append(_collective("gather_time", results, [gather, gather], ["gamma2_n500"]))
    rate = stat(results, "gamma2_n500", "escape_rate").scale(1.0 / PAPER_T0_S)
    out.append(_collective("escape_from_wall", results, [rate, stat(results, "gamma2_n500", "centre_population")],
                           ["gamma2_n500"]))
    f2, f3, f4 = (stat(results, f"gamma{g}_n500", "wall_fraction") for g in (2, 3, 4))
    less = _collective("less_aggregation_with_gamma", results, [f2 - f3, f3 - f4],
                       ["gamma2_n500", "gamma3_n500", "gamma4_n500"],
                       wall_centre_ratio={f"gamma{g}": results[f"gamma{g}_n500"]["wall_aggregation"] for g in (2, 3, 4)})
    a, b = stat(results, "gamma4_n500", "wall_aggregation"), stat(results, "gamma2_n500", "wall_aggregation")
    old = (a.value is not None and b.value is not None and a.error is not None and b.error is not None
           and a.value + 2 * a.error < 2.0 and a.value - b.value + 2 * math.hypot(a.error, b.error) < 0)
    changed(less, "wall/centre ratio at Gamma = 4 below that at Gamma = 2 and below 2, both beyond error", a.value,
            bool(old), "the ratio diverges at Gamma = 2 as the centre empties; the paper's 'less and less' "
                       "is read on the bounded wall fraction at Gamma = 2, 3, 4")
    out.append(less)
    e4, ref4 = enrichment(results, references, "gamma4_n500")
    out.append(_collective("uniform_above_gamma3", results, [e4, stat(results, "gamma4_n500", "flatness")],
                           ["gamma4_n500"], ref4))
    e900, ref900 = enrichment(results, references, "gamma2_n900")
    out.append(_collective("fig2c_n900", results,
                           [e900, stat(results, "gamma2_n900", "wall_fraction") -
                            stat(results, "gamma4_n900", "wall_fraction")], ["gamma2_n900", "gamma4_n900"], ref900,
                           rho={run: results[run]["curves"]["rho"] for run in ("gamma2_n900", "gamma4_n900")
                                if "curves" in results[run]}))
    return out


def shape_claims(results, references, runs_by_role):
    """Fig. 2d at the paper's drive (elastic wall) and in the calibrated chain."""
    paper_short = next(n for n in runs_by_role["noise"] if n in runs_by_role["equal_area"])
    chain_short = next(n for n in runs_by_role["wall"] if n in runs_by_role["equal_area"])
    out = []
    for claim_id, run in (("short_rods_no_aggregation_paper_drive", paper_short),
                          ("short_rods_no_aggregation_calibrated", chain_short)):
        e, ref = enrichment(results, references, run)
        c = _collective(claim_id, results, [e], [run], ref)
        if claim_id.endswith("calibrated"):
            ratio = stat(results, run, "wall_aggregation")
            changed(c, "wall/centre area-fraction ratio below 2 beyond error (then on N = 500 rods of A_r = 1.1)",
                    ratio.value, judge(ratio.value, ratio.error, "below", 2.0) == "pass",
                    "the sentence is about the paper's simulations at its own drive and elastic wall (decided "
                    "in the row at the paper's drive); the calibrated A_r = 1.1 rod tumbles, and the wall/centre "
                    "ratio is replaced by the wall fraction against its uniform reference")
        out.append(c)
    for claim_id, long_run, short in (("clustering_falls_with_aspect_paper_drive", "paper_drive_V0.16_n500",
                                       paper_short),
                                      ("clustering_falls_with_aspect_calibrated", "gamma2_n500", chain_short)):
        out.append(_collective(claim_id, results, [stat(results, long_run, "wall_fraction") -
                                                   stat(results, short, "wall_fraction")], [long_run, short]))
    return out


def fluctuation_claims(results, references):
    out = []
    for claim_id in ("fluctuations_small", "fluctuations_large"):
        spec = SPECS[claim_id]
        run, check = spec["runs"][0], spec["check_runs"][0]
        slope = stat(results, run, "fluctuation_slope")
        ref = references[run]["fluctuation_slope"]
        independent = results.get(check, {}).get("fluctuation_slope")
        out.append(_collective(claim_id, results, [slope, slope], [run], (ref["value"], ref["error"]),
                               independent_rods=independent))
    return out


def area_fraction(model):
    """Projected area fraction N a(A_r) / (pi R^2) of a stored model configuration."""
    from reduced2d.shape import rod_area
    return model["n_rods"] * rod_area(model["aspect_ratio"]) / (math.pi * model["radius"] ** 2)


SERIES = {"area_fraction": area_fraction, "aspect_ratio": lambda model: model["aspect_ratio"]}


def order_claims(results, runs_by_role):
    out = []
    for claim_id, variable in (("order_grows_with_density", "area_fraction"),
                               ("order_grows_with_aspect", "aspect_ratio")):
        names = runs_by_role[SPECS[claim_id]["series"]]
        x = [SERIES[variable](results[n]["model"]) for n in names]
        q = trend_stat(x, [stat(results, n, "Q") for n in names])
        bulk = trend_stat(x, [stat(results, n, "Q_bulk") for n in names])
        out.append(_collective(claim_id, results, [q], names,
                               bulk_slope={"value": bulk.value, "error": bulk.error},
                               series=[{"run": n, "x": xi, "Q": results[n]["Q"], "Q_bulk": results[n]["Q_bulk"]}
                                       for n, xi in zip(names, x)]))
    return out


def velocity_claims(results):
    out = []
    small, large = "gamma3_n900", "gamma3_n5500_large"
    fig4_small, fig4_large = SPECS["correlation_short_paper_drive"]["runs"]
    null = stat(results, small, "swirl_null")
    out.append(_collective("swirls_exist", results, [stat(results, small, "swirl_excess")], [small],
                           (null.value, null.error)))

    def length(run):
        return stat(results, run, "contact_decay_length_short").scale(1.0 / results[run]["model"]["aspect_ratio"])
    out.append(_collective("correlation_short_small", results, [length(small)], [small]))
    out.append(_collective("correlation_short_paper_drive", results, [length(fig4_small), length(fig4_large)],
                           [fig4_small, fig4_large]))
    peak = stat(results, small, "velocity_orientation_peak")
    half_bin = results[small]["velocity_orientation_peak"]["error"]

    def off_peak(s):
        def one(v, _):
            return (None if v is None or half_bin is None else abs(v) - half_bin), None
        return Stat(*one(s.value, s.error), tuple(one(*h) for h in s.halves) if s.halves else None)
    cos_null = stat(results, small, "velocity_orientation_null")
    out.append(_collective("velocity_along_axis", results,
                           [off_peak(peak), stat(results, small, "velocity_orientation_excess")], [small],
                           (cos_null.value, cos_null.error), peak_rad=peak.value))
    for claim_id, a, b in (("swirls_larger_paper_drive", fig4_small, fig4_large),
                           ("swirls_larger_gamma3", small, large)):
        excess = stat(results, b, "swirl_excess") - stat(results, a, "swirl_excess")
        nulls = stat(results, b, "swirl_null") - stat(results, a, "swirl_null")
        c = _collective(claim_id, results, [excess], [b, a], (nulls.value, nulls.error),
                        correlation_length_5s={run: results[run]["contact_decay_length"] for run in (a, b)})
        raw = stat(results, b, "swirl_coherence") - stat(results, a, "swirl_coherence")
        changed(c, "box coherence in R_L minus that in R_S above 0 beyond error", raw.value,
                judge(raw.value, raw.error, "above", 0.0) == "pass",
                "box coherence over boxes of two or three independent rods is already 0.65-0.8; the excess "
                "over the shuffled null of the same boxes measures the coherence of the motion")
        out.append(c)
    return out


def evaluate(results: dict, rows: list, half_rows: list, plan: dict, references: dict) -> list:
    """Every claim of the criteria file, in its order: ``results`` {run: combined measures},
    ``rows`` the single-rod summary and ``half_rows`` that of each half of the 3D runs,
    ``references`` {run: {"wall_fraction", "fluctuation_slope"}} of uniformly placed rods."""
    runs = plan["collective"]["runs"]
    by_role = {}
    for r in runs:
        for role in r["roles"]:
            by_role.setdefault(role, []).append(r["name"])
    found = {c["id"]: c for c in single_rod_claims(rows, half_rows) + wall_claims(results, references) +
             shape_claims(results, references, by_role) + fluctuation_claims(results, references) +
             order_claims(results, by_role) + velocity_claims(results)}
    return [found[spec["id"]] for spec in CRITERIA["claim"]]


def verdict(claims: list) -> dict:
    """How many claims hold, fail and are undecided (every claim counts)."""
    return {"holds": sum(1 for c in claims if c["holds"] is True),
            "fails": sum(1 for c in claims if c["holds"] is False),
            "undecided": sum(1 for c in claims if c["holds"] is None), "counted": len(claims)}

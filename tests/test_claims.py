"""The claims' rules (reproduction/criteria.toml) on synthetic statistics, and every claim on
made-up measures: agree, drift and cross on synthetic halves, null references, the single rod
checked at every Gamma step."""
import math

import numpy as np
import pytest

from reproduction import claims, plan as plans
from reproduction.claims import Stat


def test_the_criteria_file_names_every_claim_once_with_its_conditions():
    ids = [c["id"] for c in claims.CRITERIA["claim"]]
    assert len(ids) == len(set(ids)) == 25
    for spec in claims.CRITERIA["claim"]:
        assert spec["source"] in ("experiment", "simulation", "chain")
        assert spec["conditions"] and all(c["sense"] in ("above", "below") for c in spec["conditions"])
        assert spec["quote"] and spec["criterion"]


def test_the_rules_of_the_file_are_the_constants_of_the_measure():
    from reduced2d.analysis import gathering
    from reduced2d.analysis.measure import SHUFFLES
    rules = claims.RULES
    assert rules["beyond_error"] == 2.0 and rules["drift_fraction"] == pytest.approx(1 / 3)
    assert rules["shuffles"] == SHUFFLES
    assert rules["escape_inner"] == gathering.ESCAPE_INNER
    assert rules["flatness_annuli"] == gathering.FLATNESS_ANNULI
    assert rules["gather_smoothing_frames"] == gathering.GATHER_SMOOTHING_FRAMES


@pytest.mark.parametrize("value, error, sense, verdict", [
    (3.0, 0.4, "above", "pass"), (3.0, 0.6, "above", "within_error"), (1.0, 0.4, "above", "fail"),
    (1.0, 0.4, "below", "pass"), (2.7, 0.3, "below", "fail"), (2.5, 0.3, "below", "within_error"), (2.1, None, "above", "pass"),
    (1.9, None, "above", "fail"), (None, 0.1, "above", "missing"), (2.0, 0.0, "above", "fail"),
    (2.5, 0.0, "above", "pass")])
def test_judge_is_two_errors_either_side_of_the_threshold(value, error, sense, verdict):
    assert claims.judge(value, error, sense, 2.0) == verdict


def _claim(whole, halves, sense="above", threshold=0.0):
    c = claims.condition("s", Stat(whole[0], whole[1], tuple(halves)), sense, threshold)
    return c, claims.decide([c])


def test_a_claim_decided_on_halves_that_agree_drift_and_cross():
    c, (holds, why, _) = _claim((1.0, 0.1), [(0.95, 0.14), (1.05, 0.14)])      # agree
    assert (c["stability"], holds, why) == ("stable", True, None)
    c, (holds, why, _) = _claim((1.0, 0.1), [(0.7, 0.14), (1.3, 0.14)])        # drift: 0.6 >= 1/3
    assert (c["stability"], holds, why) == ("drift", None, "drift")
    c, (holds, why, _) = _claim((0.5, 0.1), [(-0.2, 0.14), (1.2, 0.14)])       # cross: a half below 0
    assert (c["stability"], holds, why) == ("cross", None, "cross")
    c, (holds, why, _) = _claim((-1.0, 0.1), [(-0.95, 0.14), (-1.05, 0.14)])   # a steady failure
    assert (c["verdict"], holds, why) == ("fail", False, None)
    _, (holds, why, _) = _claim((0.1, 0.1), [(0.1, 0.14), (0.1, 0.14)])       # within error
    assert (holds, why) == (None, "within_error")
    _, (holds, why, _) = _claim((1.0, 0.1), [(None, None), (1.0, 0.1)])
    assert (holds, why) == (None, "missing")


def test_one_steady_failing_condition_fails_a_claim_whatever_the_others():
    bad = claims.condition("a", Stat(-1.0, 0.1, ((-1.0, 0.1), (-1.0, 0.1))), "above", 0.0)
    good = claims.condition("b", Stat(1.0, 0.1, ((1.0, 0.1), (1.0, 0.1))), "above", 0.0)
    drifting_bad = claims.condition("c", Stat(-1.0, 0.1, ((-0.2, 0.1), (-1.8, 0.1))), "above", 0.0)
    assert claims.decide([good, bad])[0] is False
    assert claims.decide([good, drifting_bad])[:2] == (None, "drift")
    assert claims.decide([good, good])[0] is True


def test_stat_arithmetic_carries_errors_and_halves():
    a = Stat(3.0, 0.3, ((2.0, 0.4), (4.0, 0.4)))
    b = Stat(1.0, 0.4, ((1.0, 0.5), (1.0, 0.5)))
    d = a - b
    assert d.value == 2.0 and d.error == pytest.approx(0.5) and d.halves[1] == (3.0, pytest.approx(math.hypot(.4, .5)))
    r = a.ratio(Stat(0.5, 0.01))
    assert r.value == pytest.approx(6.0) and r.error == pytest.approx(math.hypot(0.6, 6 * 0.02))
    assert r.halves[0][0] == pytest.approx(4.0)
    assert (a - Stat(None)).value is None and a.scale(2.0).halves[1] == (8.0, 0.8)


def _rod_rows(drift=lambda g: 10.0 * g, rms=lambda g: 20.0 * g, gammas=(1.5, 2.0, 2.5, 3.0, 3.5, 4.0)):
    return [{"gamma": g, "v_parallel_mm_s": drift(g), "v_parallel_sem_mm_s": 0.5, "v_perpendicular_mm_s": 0.1,
             "v_perpendicular_sem_mm_s": 0.2, "v_rms_mm_s": rms(g), "v_rms_sem_mm_s": 1.0,
             "cycles_between_impacts": 3.0, "impact_phase_spread": 0.5, "impacts_per_cycle_camera": 0.4,
             "impact_phase_spread_camera": 0.5, "random_phase_spread_camera": 0.55, "upright_fraction": 0.0,
             "v_parallel_over_a_omega": 1.0} for g in gammas]


def test_single_rod_speed_is_checked_at_every_step_and_a_falling_drift_fails():
    rows = _rod_rows()
    found = {c["id"]: c for c in claims.single_rod_claims(rows, [rows, rows])}
    assert all(c["holds"] for c in found.values()), {k: c["undecided"] for k, c in found.items()}
    assert found["impacts_few_cycles_random_phase"]["reference"] == pytest.approx(0.55)
    # the drift rises to Gamma = 3 and falls after: a slope over all Gammas still rises
    falling = _rod_rows(drift=lambda g: 10.0 * g if g <= 4.0 else 40.0 - 6.0 * (g - 4.0),
                        gammas=tuple(1.5 + 0.25 * k for k in range(15)))
    speed = claims.single_rod_claims(falling, [falling, falling])[1]
    assert speed["holds"] is False and speed["holds_v1"] is True
    assert "Gamma 4" in speed["statistic"] or "Gamma 5" in speed["statistic"]
    assert speed["by_gamma"][0]["v_over_a_omega"] == 1.0


def test_single_rod_halves_of_the_runs_can_leave_a_claim_undecided():
    rows = _rod_rows()
    early = _rod_rows(drift=lambda g: 10.0 * g - 4.0)          # the first halves drift slower
    late = _rod_rows(drift=lambda g: 10.0 * g + 4.0)
    drift = claims.single_rod_claims(rows, [early, late])[0]
    assert drift["holds"] is None and drift["undecided"] == "drift"
    sideways = _rod_rows()
    sideways[2]["v_perpendicular_mm_s"] = 1.0                  # 5 sem off zero at Gamma = 2.5
    assert claims.single_rod_claims(sideways, [sideways, sideways])[2]["holds"] is False
    locked = _rod_rows()
    for r in locked:
        r["impact_phase_spread_camera"] = 0.3                  # phase locked against random phases (0.55)
    assert claims.single_rod_claims(locked, [locked, locked])[3]["holds"] is False


def _measure(value, error=None, halves=None):
    error = 0.1 * abs(value) + 1e-3 if error is None else error
    return {"value": value, "error": error}, halves or [{"value": value, "error": error * 1.4}] * 2


def _results(overrides=None):
    """Made-up combined measures of every run of the full plan (every statistic 1 +- 0.1 unless
    overridden, the halves equal to the whole)."""
    overrides = overrides or {}
    keys = ("wall_aggregation", "wall_fraction", "Q", "Q_bulk", "fluctuation_slope", "contact_decay_length",
            "contact_decay_length_short", "velocity_orientation_peak", "swirl_coherence", "swirl_excess",
            "swirl_null", "velocity_orientation_excess", "velocity_orientation_null", "gather_time",
            "escape_rate", "centre_population", "flatness")
    results = {}
    for k, run in enumerate(plans.full()["collective"]["runs"]):
        m = {"model": {"n_rods": 100 + k, "aspect_ratio": run["model"]["aspect_ratio"],
                       "radius": run["model"]["radius"]}, "halves": {}, "stationary": {}}
        for key in keys:
            value = overrides.get((run["name"], key), 1.0)
            m[key], m["halves"][key] = _measure(*value) if isinstance(value, tuple) else _measure(value)
        results[run["name"]] = m
    references = {run: {"wall_fraction": {"value": 0.06, "error": 0.001},
                        "fluctuation_slope": {"value": 0.5, "error": 0.01}} for run in results}
    return results, references


def _evaluate(overrides=None):
    results, references = _results(overrides)
    rows = _rod_rows()
    return {c["id"]: c for c in claims.evaluate(results, rows, [rows, rows], plans.full(), references)}


def test_every_claim_has_its_statistic_halves_and_its_null_where_it_compares_with_one():
    found = _evaluate()
    assert list(found) == [c["id"] for c in claims.CRITERIA["claim"]]
    for c in found.values():
        assert set(c) >= {"quote", "criterion", "statistic_halves", "holds", "measured", "uncertainty", "runs"}
        if claims.SPECS[c["id"]].get("reference"):
            assert "reference" in c and "reference_error" in c, c["id"]
    assert found["aggregate_gamma2"]["measured"] == pytest.approx(1.0 / 0.06)
    assert found["aggregate_gamma2"]["reference"] == 0.06
    assert claims.verdict(list(found.values()))["counted"] == 25
    import json
    assert json.loads(json.dumps(list(found.values()))) == list(found.values())     # claims.json keeps them as they are


def test_wall_claims_read_the_fraction_against_its_uniform_reference():
    # Gamma = 2: 40 % at the wall (about 7 times uniform); the centre nearly empty so the ratio
    # carries its Poisson error: the old criterion failed, the fraction holds
    found = _evaluate({("gamma2_n500", "wall_fraction"): (0.40, 0.003),
                       ("gamma2_n500", "wall_aggregation"): (194.0, 116.0),
                       ("gamma3_n500", "wall_fraction"): (0.2, 0.003),
                       ("gamma4_n500", "wall_fraction"): (0.08, 0.002),
                       ("gamma4_n500", "flatness"): (0.1, 0.02),
                       ("paper_drive_V0.16_rho0.243_aspect1.1", "wall_fraction"): (0.30, 0.004),
                       ("paper_drive_V0.16_n500", "wall_fraction"): (0.35, 0.004)})
    agg = found["aggregate_gamma2"]
    assert agg["holds"] is True and agg["holds_v1"] is False
    assert found["less_aggregation_with_gamma"]["holds"] is True
    assert found["uniform_above_gamma3"]["holds"] is True          # 0.08 / 0.06 = 1.33 < 1.5 (error 0.04)
    # short rods at the paper's drive gather five times uniform: "doesn't aggregate" fails
    assert found["short_rods_no_aggregation_paper_drive"]["holds"] is False
    assert found["clustering_falls_with_aspect_paper_drive"]["holds"] is True
    found = _evaluate({("gamma3_n500", "wall_fraction"): (0.5, 0.003), ("gamma2_n500", "wall_fraction"): (0.4, 0.003)})
    assert found["less_aggregation_with_gamma"]["holds"] is False


def test_swirl_claims_compare_the_excess_over_the_shuffled_null():
    found = _evaluate({("paper_fig4_rho0.68_large", "swirl_excess"): (0.10, 0.01),
                       ("paper_fig4_rho0.68", "swirl_excess"): (0.05, 0.01),
                       ("paper_fig4_rho0.68_large", "swirl_coherence"): (0.70, 0.01),
                       ("paper_fig4_rho0.68", "swirl_coherence"): (0.75, 0.01)})
    c = found["swirls_larger_paper_drive"]
    assert c["holds"] is True and c["measured"] == pytest.approx(0.05) and c["holds_v1"] is False
    found = _evaluate({("gamma3_n900", "swirl_excess"): (0.001, 0.002)})
    assert found["swirls_exist"]["holds"] is None and found["swirls_exist"]["undecided"] == "within_error"


def test_fluctuation_claims_count_both_systems_and_carry_the_independent_rods():
    found = _evaluate({("gamma3_n900", "fluctuation_slope"): (0.40, 0.03),
                       ("gamma3_n5500_large", "fluctuation_slope"): (0.82, 0.03),
                       ("independent_gamma3_n900", "fluctuation_slope"): (0.5, 0.02)})
    assert found["fluctuations_small"]["holds"] is False and found["fluctuations_large"]["holds"] is True
    assert found["fluctuations_small"]["independent_rods"]["value"] == 0.5


def test_order_claims_fit_the_series_on_each_half():
    runs = [r["name"] for r in plans.full()["collective"]["runs"] if "density" in r["roles"]]
    rising = {(n, "Q"): (0.1 + 0.1 * k, 0.01) for k, n in enumerate(runs)}
    assert _evaluate(rising)["order_grows_with_density"]["holds"] is True
    u_shape = {(n, "Q"): (0.745 - 0.3 * k + 0.06 * k * k, 0.01) for k, n in enumerate(runs)}
    c = _evaluate(u_shape)["order_grows_with_density"]
    assert c["holds"] is not True and "bulk_slope" in c


def test_the_angle_claim_needs_its_peak_at_zero_and_the_cosine_above_its_null():
    found = _evaluate({("gamma3_n900", "velocity_orientation_peak"): (0.0, 0.09),
                       ("gamma3_n900", "velocity_orientation_excess"): (0.3, 0.02)})
    assert found["velocity_along_axis"]["holds"] is True
    found = _evaluate({("gamma3_n900", "velocity_orientation_peak"): (0.18, 0.09)})
    assert found["velocity_along_axis"]["holds"] is False


def test_the_criteria_provenance_names_the_file_and_its_commit():
    prov = claims.criteria_provenance()
    assert len(prov["sha256"]) == 64
    assert prov["commit"] is None or len(prov["commit"]) >= 7


def test_trend_recovers_a_known_slope_and_its_error():
    rng = np.random.default_rng(0)
    x = np.linspace(0.1, 0.6, 6)
    fits = np.array([claims.trend(x, 0.2 + 0.5 * x + rng.normal(0, 0.01, x.size), np.full(x.size, 0.01))
                     for _ in range(400)])
    assert abs(fits[:, 0].mean() - 0.5) < 3 * fits[:, 0].std() / 20
    assert fits[:, 1].mean() == pytest.approx(fits[:, 0].std(), rel=0.15)


def test_stationarity_is_flagged_from_synthetic_halves_that_agree_drift_and_cross():
    from reproduction.seeds import combine

    def seed(first, second):
        halves = {q: [{"value": first, "error": 0.01}, {"value": second, "error": 0.01}] for q in ("wall_fraction", "Q")}
        scalar = {"value": 0.5 * (first + second), "error": 0.01}
        return {"wall_fraction": scalar, "Q": scalar, "halves": halves, "curves": {"angle": {"phi": [0.0], "pdf": [1.0]}},
                "velocity_orientation_peak": {"value": 0.0, "error": 0.1}, "window": {"from_time": 0.0, "to_time": 1.0,
                                                                                     "frames": 10}}
    assert combine([seed(0.40, 0.401)])["stationary"] == {"wall_fraction": True, "Q": True}      # agree
    assert combine([seed(0.40, 0.45)])["stationary"] == {"wall_fraction": False, "Q": False}     # drift
    assert combine([seed(-0.02, 0.03)])["stationary"]["Q"] is False                              # cross


def _cond(value, error, halves=None, sense="above", threshold=0.0, label="x"):
    return claims.condition(label, Stat(value, error, halves), sense, threshold)


def test_the_deciding_condition_is_the_one_the_rules_name():
    """Of several failing conditions the steadiest farthest one fails the claim; of several
    unsteady failing ones the farthest (in errors) names why it is undecided; a missing one
    leaves it undecided before any within-error one; a holding claim is decided by its nearest
    condition."""
    steady_near = _cond(-0.3, 0.1, ((-0.3, 0.1), (-0.3, 0.1)), label="near")
    steady_far = _cond(-2.0, 0.1, ((-2.0, 0.1), (-2.0, 0.1)), label="far")
    assert claims.decide([steady_near, steady_far])[2]["statistic"] == "far"
    drift_near = _cond(-0.5, 0.1, ((-0.2, 0.1), (-0.8, 0.1)), label="drift near")
    cross_far = _cond(-3.0, 0.1, ((0.5, 0.1), (-6.5, 0.1)), label="cross far")
    holds, why, c = claims.decide([drift_near, cross_far])
    assert (holds, why, c["statistic"]) == (None, "cross", "cross far")
    missing = _cond(None, None, label="gone")
    within = _cond(0.1, 0.1, ((0.1, 0.1), (0.1, 0.1)), label="within")
    assert claims.decide([within, missing])[:2] == (None, "missing")
    assert claims.decide([within, missing])[2]["statistic"] == "gone"
    near_pass = _cond(0.5, 0.1, ((0.5, 0.1), (0.5, 0.1)), label="near pass")
    far_pass = _cond(5.0, 0.1, ((5.0, 0.1), (5.0, 0.1)), label="far pass")
    assert claims.decide([far_pass, near_pass]) == (True, None, near_pass)
    no_halves = _cond(1.0, 0.1, None, label="one window")
    assert no_halves["stability"] == "missing" and no_halves["halves"] is None
    assert claims.decide([far_pass, no_halves])[:2] == (None, "missing")


def test_a_condition_records_its_statistic_its_rule_and_its_halves():
    c = _cond(1.5, 0.2, ((1.4, 0.3), (1.6, 0.3)), sense="below", threshold=3.0, label="speed")
    assert c == {"statistic": "speed", "sense": "below", "threshold": 3.0, "value": 1.5, "error": 0.2,
                 "halves": [{"value": 1.4, "error": 0.3}, {"value": 1.6, "error": 0.3}],
                 "verdict": "pass", "stability": "stable"}
    # halves 1.0 apart, a third of the distance 1.5 to the threshold being 0.5: a drift
    assert _cond(1.5, 0.2, ((1.0, 0.3), (2.0, 0.3)), sense="below", threshold=3.0)["stability"] == "drift"
    assert claims.stability(Stat(5.0, 0.1, ((4.6, 0.1), (5.4, 0.1))), 3.0) == "drift"     # 0.8 >= 2/3
    assert claims.stability(Stat(5.0, 0.1, ((4.7, 0.1), (5.3, 0.1))), 3.0) == "stable"    # 0.6 < 2/3
    assert claims.judge(2.3, 0.1, "above", 2.0, k=4.0) == "within_error"
    assert claims.judge(2.3, 0.1, "above", 2.0) == "pass"


def test_an_entry_reports_the_deciding_statistic_its_halves_and_its_drift():
    """The claims.json entry: labels of conditions applied at several points, the deciding
    condition's value, error and halves, and its drift (the second half less the first, and
    that change over the whole window's distance to the threshold)."""
    spec = claims.SPECS["drift_light_end"]
    at = [("Gamma = 2", Stat(10.0, 1.0, ((9.0, 1.2), (11.0, 1.2)))),
          ("Gamma = 3", Stat(4.0, 1.0, ((3.5, 1.2), (4.5, 1.2))))]
    out = claims.entry("drift_light_end", [at], ["sweep"], reference=(0.0, 0.1), note="x")
    label = spec["conditions"][0]["statistic"]
    assert [c["statistic"] for c in out["conditions"]] == [f"{label} [Gamma = 2]", f"{label} [Gamma = 3]"]
    assert (out["holds"], out["undecided"], out["measured"], out["uncertainty"]) == (True, None, 4.0, 1.0)
    assert out["statistic"] == f"{label} [Gamma = 3]"
    assert out["statistic_halves"] == [{"value": 3.5, "error": 1.2}, {"value": 4.5, "error": 1.2}]
    assert out["drift"] == {"change": pytest.approx(1.0), "share_of_distance": pytest.approx(0.25)}
    assert (out["id"], out["claim"], out["quote"], out["criterion"], out["source"]) == (
        "drift_light_end", spec["claim"], spec["quote"], spec["criterion"], spec["source"])
    assert out["runs"] == ["sweep"] and out["reference"] == 0.0 and out["reference_error"] == 0.1
    assert out["note"] == "x"
    single = claims.entry("drift_light_end", [Stat(2.0, 0.5)], ["sweep"])
    assert single["conditions"][0]["statistic"] == label and single["drift"] is None
    assert "reference" not in single


def test_a_ratio_to_a_reference_divides_values_and_carries_both_errors():
    r = Stat(3.0, 0.3, ((2.0, 0.2), (4.0, 0.4))).ratio(Stat(2.0, 0.1))
    assert r.value == pytest.approx(1.5) and r.error == pytest.approx(math.hypot(0.15, 3.0 * 0.1 / 4.0))
    assert r.halves == ((pytest.approx(1.0), pytest.approx(math.hypot(0.1, 0.05))),
                        (pytest.approx(2.0), pytest.approx(math.hypot(0.2, 0.1))))
    zero = Stat(3.0, 0.3).ratio(Stat(0.0, 0.1))
    assert zero.value is None and zero.error is None


def test_the_criteria_provenance_is_the_file_s_hash_and_the_last_commit_that_changed_it(tmp_path):
    """In a git work tree of its own (made here), the commit is the one that last changed the
    file, not a later one; outside any work tree it is None."""
    import hashlib
    import shutil
    import subprocess
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    repo = tmp_path / "repo"
    repo.mkdir()
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t", "PATH": __import__("os").environ["PATH"], "HOME": str(tmp_path)}

    def git(*args):
        return subprocess.run(["git", *args], cwd=repo, env=env, capture_output=True, text=True, check=True).stdout.strip()
    git("init", "-q")
    criteria = repo / "criteria.toml"
    criteria.write_text("[rules]\n")
    git("add", "criteria.toml")
    git("commit", "-q", "-m", "criteria")
    first = git("log", "-1", "--format=%h")
    (repo / "other.txt").write_text("later\n")
    git("add", "other.txt")
    git("commit", "-q", "-m", "later")
    prov = claims.criteria_provenance(str(criteria))
    assert prov == {"sha256": hashlib.sha256(b"[rules]\n").hexdigest(), "commit": first}
    alone = tmp_path / "alone.toml"
    alone.write_text("x")
    assert claims.criteria_provenance(str(alone)) == {"sha256": hashlib.sha256(b"x").hexdigest(), "commit": None}

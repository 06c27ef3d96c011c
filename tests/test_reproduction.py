"""The one-command reproduction: its claim criteria on known numbers, and the whole pipeline on
a tiny plan (every step, the report, claims.json, resuming, refusing another plan's folder)."""
import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from reduced2d.params import ParameterError
from reproduction import claims, pipeline, plan as plans
from reproduction.cli import main

from helpers import tiny_plan


def test_trend_recovers_a_known_slope_and_its_error():
    rng = np.random.default_rng(0)
    x = np.linspace(0.1, 0.6, 6)
    fits = np.array([claims.trend(x, 0.2 + 0.5 * x + rng.normal(0, 0.01, x.size), np.full(x.size, 0.01))
                     for _ in range(400)])
    assert abs(fits[:, 0].mean() - 0.5) < 3 * fits[:, 0].std() / 20
    assert fits[:, 1].mean() == pytest.approx(fits[:, 0].std(), rel=0.15)


def _measures(**values):
    """A results dict of named runs with scalar measures {"value", "error"}."""
    return {name: {key: {"value": v, "error": e} for key, (v, e) in entries.items()} | {"model": {"aspect_ratio": 2.0}}
            for name, entries in values.items()}


def test_wall_claims_follow_their_stated_criteria():
    r = _measures(gamma2_n500={"wall_aggregation": (10.0, 1.0)}, gamma4_n500={"wall_aggregation": (1.0, 0.2)},
                  **{"gamma2_n500_aspect1.1": {"wall_aggregation": (1.2, 0.1)}})
    assert claims.wall_aggregation_at_gamma2(r)["holds"]
    less = claims.less_aggregation_at_gamma4(r)
    assert less["measured"] == pytest.approx(1.0) and less["uncertainty"] == pytest.approx(0.2)
    assert less["holds"] and less["holds_v1"]
    assert less["measured_v1"] == pytest.approx(0.1)
    assert claims.no_aggregation_of_short_rods(r)["holds"]
    # a third of the aggregation at Gamma = 2 but still aggregated: the first criterion ("much
    # less") held, the paper's "more or less uniform" does not
    r["gamma4_n500"]["wall_aggregation"] = {"value": 3.0, "error": 0.5}
    less = claims.less_aggregation_at_gamma4(r)
    assert less["holds_v1"] and not less["holds"]
    r["gamma4_n500"]["wall_aggregation"] = {"value": 12.0, "error": 1.0}
    r["gamma2_n500_aspect1.1"]["wall_aggregation"] = {"value": 1.9, "error": 0.1}
    assert not claims.less_aggregation_at_gamma4(r)["holds"]
    assert not claims.no_aggregation_of_short_rods(r)["holds"]
    r["gamma2_n500"]["wall_aggregation"] = {"value": None, "error": None}
    assert claims.wall_aggregation_at_gamma2(r)["holds"] is None


def test_a_missing_error_leaves_a_claim_undecided_and_a_zero_denominator_is_no_crash():
    r = _measures(gamma2_n500={"wall_aggregation": (50.0, None)}, gamma4_n500={"wall_aggregation": (0.0, 0.0)})
    assert claims.wall_aggregation_at_gamma2(r)["holds"] is None
    r["gamma2_n500"]["wall_aggregation"] = {"value": 0.0, "error": 0.0}
    less = claims.less_aggregation_at_gamma4(r)
    assert less["holds_v1"] is None and less["holds"] is False
    r["gamma4_n500"]["wall_aggregation"] = {"value": 1.0, "error": None}
    assert claims.less_aggregation_at_gamma4(r)["holds"] is None


def test_equal_area_claim_compares_the_bounded_wall_fraction():
    runs = [{"name": "short", "roles": ["wall", "equal_area"]}]
    r = _measures(short={"wall_fraction": (0.05, 0.01)}, gamma2_n500={"wall_fraction": (0.35, 0.02)})
    c = claims.shorter_rods_cluster_less(r, runs)
    assert c["holds"] and c["measured"] == pytest.approx(-0.30)
    r["short"]["wall_fraction"] = {"value": 0.32, "error": 0.02}
    assert not claims.shorter_rods_cluster_less(r, runs)["holds"]


def test_fluctuation_claim_needs_the_slope_between_one_half_and_giant_beyond_error():
    for slope, error, holds, holds_v1 in ((0.58, 0.02, True, True), (0.55, 0.04, False, False),
                                          (0.88, 0.01, True, False), (0.97, 0.02, False, False),
                                          (0.7, 0.05, True, True)):
        r = _measures(run={"fluctuation_slope": (slope, error)})
        c = claims.fluctuations_above_sqrt_n(r, "run", "test")
        assert (c["holds"], c["holds_v1"]) == (holds, holds_v1) and not c["extra"]
    assert claims.fluctuations_above_sqrt_n(r, "run", "test", extra=True)["extra"]


def test_order_claim_uses_the_series_and_its_errors():
    rising = {f"d{k}": {"Q": {"value": 0.1 + 0.3 * k, "error": 0.02},
                        "model": {"n_rods": 100 * (k + 1), "aspect_ratio": 2.0, "radius": 30.0}} for k in range(4)}
    c = claims.order_grows_with(rising, sorted(rising), "area_fraction", "density")
    step = 100 * 1.785398 / (math.pi * 900)
    assert c["holds"] and c["measured"] == pytest.approx(0.3 / step, rel=1e-4)
    flat = {k: {**v, "Q": {"value": 0.4 + 0.01 * (-1) ** i, "error": 0.02}} for i, (k, v) in enumerate(rising.items())}
    assert not claims.order_grows_with(flat, sorted(flat), "area_fraction", "density")["holds"]
    rising["d1"]["Q"]["error"] = None          # a point without its error decides nothing
    assert claims.order_grows_with(rising, sorted(rising), "area_fraction", "density")["holds"] is None


def test_swirl_angle_and_correlation_claims():
    r = _measures(small={"contact_decay_length": (6.0, 0.5), "contact_decay_length_short": (5.0, 0.5),
                         "velocity_orientation_peak": (0.0, 0.09), "swirl_coherence": (0.5, 0.01)},
                  large={"contact_decay_length": (9.0, 0.5), "contact_decay_length_short": (6.0, 0.4),
                         "swirl_coherence": (0.6, 0.02)})
    r["gamma3_n900"] = r["small"]
    swirl = claims.swirls_larger_in_larger_system(r, "small", "large", "test")
    assert swirl["holds"] and swirl["holds_v1"] and swirl["measured"] == pytest.approx(0.1)
    assert claims.angle_peaks_at_zero(r)["holds"]
    corr = claims.correlation_decays_within_few_lengths(r, ["small"], "test")
    assert corr["measured"] == pytest.approx(2.5) and corr["holds"] and corr["measured_v1"] == pytest.approx(3.0)
    both = claims.correlation_decays_within_few_lengths(r, ["small", "large"], "test")
    assert both["measured"] == pytest.approx(3.0) and both["holds"] and not both["holds_v1"]
    r["large"]["swirl_coherence"] = {"value": 0.51, "error": 0.02}
    r["small"]["contact_decay_length_short"] = {"value": 8.0, "error": 0.3}
    r["small"]["velocity_orientation_peak"] = {"value": 0.18, "error": 0.09}
    swirl = claims.swirls_larger_in_larger_system(r, "small", "large", "test")
    assert not swirl["holds"] and swirl["holds_v1"]
    assert not claims.angle_peaks_at_zero(r)["holds"]
    assert not claims.correlation_decays_within_few_lengths(r, ["small"], "test")["holds"]


def test_a_claim_on_a_run_that_is_not_stationary_is_undecided():
    r = _measures(gamma2_n500={"wall_aggregation": (10.0, 1.0)})
    entry = claims._stationarity(claims.wall_aggregation_at_gamma2(r), r, ("wall_fraction",))
    assert entry["holds"] and entry["stationary"] is None
    r["gamma2_n500"]["stationary"] = {"wall_fraction": True, "Q": False}
    entry = claims._stationarity(claims.wall_aggregation_at_gamma2(r), r, ("wall_fraction",))
    assert entry["holds"] and entry["stationary"] is True
    entry = claims._stationarity(claims.wall_aggregation_at_gamma2(r), r, ("wall_fraction", "Q"))
    assert entry["holds"] is None and entry["stationary"] is False


def _rod_rows():
    return [{"gamma": g, "v_parallel_mm_s": 10.0 * g, "v_parallel_sem_mm_s": 0.5, "v_perpendicular_mm_s": 0.1,
             "v_perpendicular_sem_mm_s": 0.2, "v_rms_mm_s": 20.0 * g, "v_rms_sem_mm_s": 1.0,
             "cycles_between_impacts": 3.0, "impact_phase_spread": 0.5, "impacts_per_cycle_camera": 0.4,
             "impact_phase_spread_camera": 0.5, "random_phase_spread_camera": 0.55}
            for g in (1.5, 2.0, 3.0, 4.0)]


def test_single_rod_claims():
    rows = _rod_rows()
    drift = claims.single_rod_drift(rows)
    assert drift["holds"] and drift["measured"] == pytest.approx(10.0) and drift["holds_v1"]
    assert drift["rms_slope"] == pytest.approx(20.0)
    impacts = claims.single_rod_impacts(rows)
    assert claims.single_rod_sideways(rows)["holds"] and impacts["holds"]
    assert impacts["measured"] == pytest.approx(2.5) and not impacts["holds_v1"]   # uniform spread 0.5 < 0.8
    rows[2]["v_rms_mm_s"] = 1.0            # rms speed no longer grows: the paper's second half fails
    rows[3]["v_rms_mm_s"] = 0.5
    drift = claims.single_rod_drift(rows)
    assert not drift["holds"] and drift["holds_v1"]
    rows[1]["v_perpendicular_mm_s"] = 1.0
    for r in rows:
        r["impacts_per_cycle_camera"] = 1.5
    assert not claims.single_rod_sideways(rows)["holds"] and not claims.single_rod_impacts(rows)["holds"]
    rows = _rod_rows()
    for r in rows:
        r["impact_phase_spread_camera"] = 0.3      # phase locked against random-phase impacts (0.55)
    assert not claims.single_rod_impacts(rows)["holds"]


def test_every_quote_is_the_paper_s_own_words():
    text = " ".join(_reference_text().split())
    for entry in _all_claims():
        for part in entry["quote"].split(" [...] "):
            assert " ".join(part.split()) in text, part


def _reference_text():
    """The reference paper's LaTeX (beside the project, or REFERENCE_TEX); skips if absent."""
    import os
    from pathlib import Path
    candidates = [os.environ.get("REFERENCE_TEX"),
                  Path(__file__).resolve().parents[2] / "shared" / "reference" / "swarming-and-swirling-polar-rods.tex"]
    for path in candidates:
        if path and Path(path).is_file():
            return Path(path).read_text()
    pytest.skip("the reference paper is not beside the project (set REFERENCE_TEX)")


def _all_claims():
    """Every claim once, from made-up measures of every run of the quick plan."""
    plan = plans.quick()
    keys = ("wall_aggregation", "wall_fraction", "Q", "fluctuation_slope", "contact_decay_length",
            "contact_decay_length_short", "velocity_orientation_peak", "swirl_coherence")
    results = {run["name"]: {**{k: {"value": 1.0, "error": 0.1} for k in keys},
                             "model": {"n_rods": 100 + k, "aspect_ratio": run["model"]["aspect_ratio"],
                                       "radius": run["model"]["radius"]}}
               for k, run in enumerate(plan["collective"]["runs"])}
    return claims.evaluate(results, _rod_rows(), plan)


def test_claims_have_the_current_schema_and_the_verdict_skips_extras():
    found = _all_claims()
    assert len(found) == 16
    for c in found:
        assert set(c) >= {"claim", "quote", "criterion", "measured", "uncertainty", "holds", "runs", "extra",
                          "stationary"}
        if "criterion_v1" in c:
            assert set(c) >= {"holds_v1", "measured_v1", "change"}
    extras = [c for c in found if c["extra"]]
    assert len(extras) == 1 and "R_S" in extras[0]["claim"]
    holds, counted = claims.verdict(found)
    assert counted == 15 and holds == sum(1 for c in found if c["holds"] and not c["extra"])


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    plan = tiny_plan()
    pipeline.prepare(out, plan)
    with ThreadPoolExecutor(1) as ex:      # one at a time: pybullet and numba in one process
        found = pipeline.reproduce(out, plan, ex, ex, progress=False)
    return out, plan, found


def test_tiny_plan_runs_every_step_and_writes_report_and_claims(tiny):
    out, plan, found = tiny
    stored = json.loads((out / "claims.json").read_text())
    assert stored == found and len(found) == 16
    for c in found:
        assert set(c) >= {"claim", "measured", "uncertainty", "holds"}
        assert c["holds"] in (True, False, None)
    report = (out / "report.md").read_text()
    for c in found:
        assert c["claim"] in report
    images = [line.split("](")[1].rstrip(")") for line in report.replace(" ![", "\n![").splitlines()
              if line.startswith("![")]
    assert len(images) >= 12 and all((out / p).stat().st_size > 1000 for p in images)
    for run in plan["collective"]["runs"]:
        m = json.loads((out / "collective" / f"{run['name']}.json").read_text())
        assert m["model"]["n_rods"] >= 1 and m["window"]["from_time"] >= 10.0 and m["seeds"] == 2
        assert [w["from_time"] >= 10.0 for w in m["windows"]] == [True, True]
        seeds = [json.loads((out / "collective" / f"{run['name']}_seed{k}.json").read_text()) for k in (1, 2)]
        assert m["Q"]["value"] == pytest.approx(np.mean([x["Q"]["value"] for x in seeds]))
        assert seeds[0]["configuration"]["run"]["seed"] == 1 and seeds[1]["configuration"]["run"]["seed"] == 2
    main_cal = json.loads((out / "calibration.json").read_text())
    fixed = json.loads((out / "calibration_fixed_friction.json").read_text())
    assert fixed["fitted"] == ["F", "V"] and fixed["fixed"]["gamma_friction"] == 5.0
    assert main_cal["fitted"] == ["F", "V", "gamma_friction"]
    assert [r["gamma"] for r in main_cal["gammas"]] == [2.0, 4.0]
    assert "rods-reproduce" in main_cal["provenance"]["command"]


def test_shipped_calibration_is_taken_as_it_is(tiny, tmp_path):
    from reduced2d import drive_table
    out, plan, _ = tiny
    plan = {**plan, "calibration": {**plan["calibration"], "source": "shipped"}}
    cals = pipeline.calibrate(tmp_path, plan, out / "single_rod" / "sweep.h5")
    assert cals["main"] == drive_table.read()
    assert json.loads((tmp_path / "calibration.json").read_text()) == drive_table.read()


def test_collective_runs_take_the_drive_of_their_calibration(tiny):
    out, plan, _ = tiny
    cals = {"main": json.loads((out / "calibration.json").read_text()),
            "fixed_friction": json.loads((out / "calibration_fixed_friction.json").read_text())}
    from reduced2d.drive_table import DriveTable
    from reduced2d import drive_table
    cals["shipped"] = drive_table.read()
    for run in plan["collective"]["runs"]:
        result = json.loads((out / "collective" / f"{run['name']}.json").read_text())
        model = result["model"]
        if "drive_mean" in run["model"]:
            assert (model["drive_mean"], model["friction"]) == (run["model"]["drive_mean"], 5.0)
        else:
            calib = result["configuration"]["calibration"]
            aspect = run["model"].get("aspect_ratio", 2.0)
            assert calib["aspect_ratio"] == aspect
            # a table without this rod's aspect ratio hands over to the shipped one
            assert calib["file"] == run["calibration"] or (calib["file"] == "shipped" and aspect != 2.0)
            expected = DriveTable(cals[calib["file"]]).at(run["gamma"], aspect)
            assert model["drive_mean"] == pytest.approx(expected["drive_mean"])
            assert model["friction"] == pytest.approx(expected["friction"])


def test_a_rerun_reuses_everything_and_another_plan_is_refused(tiny):
    out, plan, found = tiny
    stamps = {p: p.stat().st_mtime_ns for p in (out / "collective").iterdir()}
    with ThreadPoolExecutor(1) as ex:
        again = pipeline.reproduce(out, plan, ex, ex, progress=False)
    assert again == found
    assert {p: p.stat().st_mtime_ns for p in (out / "collective").iterdir()} == stamps
    other = dict(plan, blocks=4)
    with pytest.raises(ParameterError, match="another plan"):
        pipeline.prepare(out, other)


def test_cli_refuses_bad_workers(tmp_path, capsys):
    assert main(["--out", str(tmp_path / "x"), "--quick", "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err


def test_cli_refuses_an_out_that_is_a_file_or_in_a_missing_folder(tmp_path, capsys):
    f = tmp_path / "f.h5"
    f.write_bytes(b"x")
    assert main(["--out", str(f), "--quick"]) == 2
    err = capsys.readouterr().err
    assert f"--out must be a folder; {f} is a file" in err and len(err.strip().splitlines()) == 1
    assert main(["--out", str(tmp_path / "no" / "x"), "--quick"]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("content, word", [(None, "cannot read"), ("{", "is not JSON"),
                                            ('{"name": "x"}', "missing blocks, calibration")])
def test_cli_refuses_a_plan_it_cannot_use(tmp_path, capsys, content, word):
    path = tmp_path / "p.json"
    if content is not None:
        path.write_text(content)
    assert main(["--out", str(tmp_path / "x"), "--plan", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plan" in err[0] and word in err[0]
    assert not (tmp_path / "x").exists()


def test_cli_plan_and_quick_exclude_each_other(tmp_path, capsys):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(plans.quick()))
    assert main(["--out", str(tmp_path / "x"), "--plan", str(path), "--quick"]) == 2
    assert "exclude" in capsys.readouterr().err


def test_block_error_is_the_spread_of_block_values_and_none_with_a_gap():
    from reduced2d.analysis.measure import value_and_error
    blocks = np.array_split(np.arange(10), 5)
    values = np.arange(10.0)
    out = value_and_error(lambda i: values[i].mean(), np.arange(10), blocks)
    means = [values[b].mean() for b in blocks]
    assert out["value"] == 4.5 and out["error"] == pytest.approx(np.std(means, ddof=1) / np.sqrt(5))
    values[3] = np.inf
    assert np.isnan(value_and_error(lambda i: values[i].mean(), np.arange(10), blocks)["error"])
    assert np.isnan(value_and_error(lambda i: 1.0, np.arange(10), blocks[:1])["error"])


def test_the_committed_full_results_have_the_current_schema():
    """docs/results/full/claims.json: the claims the code makes now, with every key."""
    from pathlib import Path
    stored = json.loads((Path(__file__).resolve().parents[1] / "docs" / "results" / "full" / "claims.json").read_text())
    now = _all_claims()
    assert [c["claim"] for c in stored] == [c["claim"] for c in now]
    for old, new in zip(stored, now):
        assert set(old) == set(new)
        assert old["quote"] == new["quote"] and old["criterion"].split(" (measured")[0] == \
            new["criterion"].split(" (measured")[0]
        assert old["holds"] in (True, False, None)


def test_the_committed_full_results_quote_the_paper():
    text = " ".join(_reference_text().split())
    from pathlib import Path
    stored = json.loads((Path(__file__).resolve().parents[1] / "docs" / "results" / "full" / "claims.json").read_text())
    for entry in stored:
        for part in entry["quote"].split(" [...] "):
            assert " ".join(part.split()) in text, part

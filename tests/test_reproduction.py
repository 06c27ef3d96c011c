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
    r = _measures(gamma2_n500={"wall_aggregation": (10.0, 1.0)}, gamma4_n500={"wall_aggregation": (3.0, 0.5)},
                  **{"gamma2_n500_aspect1.1": {"wall_aggregation": (1.2, 0.1)}})
    assert claims.wall_aggregation_at_gamma2(r)["holds"]
    less = claims.less_aggregation_at_gamma4(r)
    assert less["measured"] == pytest.approx(0.3)
    assert less["uncertainty"] == pytest.approx(0.3 * math.hypot(0.1, 0.5 / 3.0))
    assert less["holds"]
    assert claims.no_aggregation_of_short_rods(r)["holds"]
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
    assert claims.less_aggregation_at_gamma4(r)["holds"] is None
    r["gamma2_n500"]["wall_aggregation"] = {"value": 4.0, "error": 0.5}
    less = claims.less_aggregation_at_gamma4(r)
    assert less["measured"] == 0.0 and less["uncertainty"] == 0.0 and less["holds"]


def test_velocity_blocks_hold_whole_displacements_in_disjoint_frames():
    from reproduction.measure import velocity_blocks
    frames, lag, stride = 1601, 45, 4
    blocks = velocity_blocks(frames, lag, stride, 5)
    assert len(blocks) == 5
    starts = np.arange(0, frames - lag, stride)
    spans = [(starts[b].min(), starts[b].max() + lag) for b in blocks]
    assert all(hi < lo for (_, hi), (lo, _) in zip(spans[:-1], spans[1:]))
    assert spans[-1][1] < frames and all(len(b) > 0 for b in blocks)
    assert len(velocity_blocks(501, 113, 11, 5)) == 2
    assert velocity_blocks(300, 113, 11, 5) == []


def test_fluctuation_claim_needs_the_slope_between_one_half_and_giant_beyond_error():
    for slope, error, holds in ((0.58, 0.02, True), (0.55, 0.04, False), (0.88, 0.01, False), (0.7, 0.05, True)):
        r = _measures(run={"fluctuation_slope": (slope, error)})
        assert claims.fluctuations_above_sqrt_n(r, "run", "test")["holds"] is holds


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
    r = _measures(gamma3_n900={"contact_decay_length": (6.0, 0.5), "velocity_orientation_peak": (0.0, 0.09)},
                  gamma3_n5500_large={"contact_decay_length": (9.0, 0.5)})
    assert claims.swirls_larger_in_larger_system(r)["holds"]
    assert claims.angle_peaks_at_zero(r)["holds"]
    corr = claims.correlation_decays_within_few_lengths(r)
    assert corr["measured"] == pytest.approx(3.0) and corr["holds"]
    r["gamma3_n900"]["contact_decay_length"] = {"value": 8.0, "error": 0.3}
    r["gamma3_n900"]["velocity_orientation_peak"] = {"value": 0.18, "error": 0.09}
    assert not claims.swirls_larger_in_larger_system(r)["holds"]
    assert not claims.angle_peaks_at_zero(r)["holds"]
    assert not claims.correlation_decays_within_few_lengths(r)["holds"]


def test_single_rod_claims():
    rows = [{"gamma": g, "v_parallel_mm_s": 10.0 * g, "v_parallel_sem_mm_s": 0.5, "v_perpendicular_mm_s": 0.1,
             "v_perpendicular_sem_mm_s": 0.2, "cycles_between_impacts": 3.0, "impact_phase_spread": 0.9}
            for g in (2.0, 3.0, 4.0)]
    drift = claims.single_rod_drift(rows)
    assert drift["holds"] and drift["measured"] == pytest.approx(10.0)
    assert claims.single_rod_sideways(rows)["holds"] and claims.single_rod_impacts(rows)["holds"]
    rows[1]["v_perpendicular_mm_s"] = 1.0
    rows[2]["cycles_between_impacts"] = rows[1]["cycles_between_impacts"] = 0.6
    assert not claims.single_rod_sideways(rows)["holds"] and not claims.single_rod_impacts(rows)["holds"]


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
    assert stored == found and len(found) == 13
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
        assert m["model"]["n_rods"] >= 1 and m["window"]["from_time"] >= 10.0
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
        if "noise" in run["roles"]:
            assert (model["drive_mean"], model["friction"]) == (0.25, 5.0)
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
    from reproduction.measure import _value_and_error
    blocks = np.array_split(np.arange(10), 5)
    values = np.arange(10.0)
    out = _value_and_error(lambda i: values[i].mean(), np.arange(10), blocks)
    means = [values[b].mean() for b in blocks]
    assert out["value"] == 4.5 and out["error"] == pytest.approx(np.std(means, ddof=1) / np.sqrt(5))
    values[3] = np.inf
    assert np.isnan(_value_and_error(lambda i: values[i].mean(), np.arange(10), blocks)["error"])
    assert np.isnan(_value_and_error(lambda i: 1.0, np.arange(10), blocks[:1])["error"])

"""The one-command reproduction: its claim criteria on known numbers, and the whole pipeline on
a tiny plan (every step, the report, claims.json, resuming, refusing another plan's folder)."""
import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from reduced2d.params import ParameterError
from reproduction import claims, pipeline, plan as plans
from reproduction.cli import main

# the tests of this file and the kill test of the plan share one run of the tiny plan: under
# pytest-xdist (--dist loadgroup) one worker takes them all
pytestmark = pytest.mark.xdist_group("tiny_plan")



def test_every_quote_is_the_paper_s_own_words():
    text = " ".join(_reference_text().split())
    for spec in claims.CRITERIA["claim"]:
        for part in spec["quote"].split(" [...] "):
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


@pytest.fixture(scope="module")
def tiny(tiny_reproduction):
    return tiny_reproduction


def test_tiny_plan_runs_every_step_and_writes_report_and_claims(tiny):
    out, plan, found = tiny
    stored = json.loads((out / "claims.json").read_text())
    assert stored == found and [c["id"] for c in found] == [c["id"] for c in claims.CRITERIA["claim"]]
    for c in found:
        assert set(c) >= {"claim", "quote", "criterion", "statistic_halves", "measured", "uncertainty", "holds"}
        assert (c["holds"] is None) == (c["undecided"] is not None)
    nulls = json.loads((out / "nulls.json").read_text())
    assert set(nulls) == set(__import__("reproduction.nulls").nulls.needed())
    report = (out / "report.md").read_text()
    for c in found:
        assert c["claim"] in report
    images = [line.split("](")[1].rstrip(")") for line in report.replace(" ![", "\n![").splitlines()
              if line.startswith("![")]
    assert len(images) >= 12 and all((out / p).stat().st_size > 1000 for p in images)
    for run in plan["collective"]["runs"]:
        m = json.loads((out / "collective" / f"{run['name']}.json").read_text())
        own = plans.run_seeds(plan, run)            # the plan's two, or a run's own (the independent rods: one)
        assert own == ([1] if "independent" in run["roles"] else [1, 2])
        assert m["model"]["n_rods"] >= 1 and m["window"]["from_time"] >= 10.0 and m["seeds"] == len(own)
        assert [w["from_time"] >= 10.0 for w in m["windows"]] == [True] * len(own)
        seeds = [json.loads((out / "collective" / f"{run['name']}_seed{k}.json").read_text()) for k in own]
        assert m["Q"]["value"] == pytest.approx(np.mean([x["Q"]["value"] for x in seeds]))
        assert [x["configuration"]["run"]["seed"] for x in seeds] == own
    main_cal = json.loads((out / "calibration.json").read_text())
    fixed = json.loads((out / "calibration_fixed_friction.json").read_text())
    assert fixed["fitted"] == ["drive_mean", "drive_variance"] and fixed["fixed"]["friction"] == 5.0
    assert main_cal["fitted"] == ["drive_mean", "drive_variance", "friction"]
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


@pytest.mark.parametrize("content, word", [(None, "cannot be read"), ("{", "is not JSON"),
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
    """docs/results/full/claims.json: every claim of the criteria file, in its order, with the
    criteria file's words and the keys the code writes."""
    from pathlib import Path
    stored = json.loads((Path(__file__).resolve().parents[1] / "docs" / "results" / "full" / "claims.json").read_text())
    assert [c["id"] for c in stored] == [spec["id"] for spec in claims.CRITERIA["claim"]]
    for c in stored:
        spec = claims.SPECS[c["id"]]
        assert (c["quote"], c["criterion"], c["claim"]) == (spec["quote"], spec["criterion"], spec["claim"])
        assert set(c) >= {"conditions", "measured", "uncertainty", "statistic_halves", "holds", "undecided", "runs"}
        assert (c["holds"] is None) == (c["undecided"] is not None)
        if spec.get("reference"):
            assert "reference" in c and "reference_error" in c


def test_the_committed_full_results_quote_the_paper():
    text = " ".join(_reference_text().split())
    from pathlib import Path
    stored = json.loads((Path(__file__).resolve().parents[1] / "docs" / "results" / "full" / "claims.json").read_text())
    for entry in stored:
        for part in entry["quote"].split(" [...] "):
            assert " ".join(part.split()) in text, part

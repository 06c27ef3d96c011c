"""rods-collective run --gamma G [--calibration FILE] [--extrapolate]: the drive from a
calibration file (reduced2d.drive_table), refused outside the calibrated range."""
import json

import h5py
import pytest

from reduced2d import drive_table
from reduced2d.cli import main

TINY = ["--n", "4", "--radius", "6", "--t-end", "0.2", "--output-interval", "0.1",
        "--checkpoint-interval", "0.2", "--no-progress", "--threads", "1"]


def _model(path):
    with h5py.File(path, "r") as f:
        return json.loads(f["parameters"].attrs["config"])


def _table(tmp_path):
    data = drive_table.read()
    rows = [dict(r, drive_mean=0.1 * (i + 1))
            for i, r in enumerate([r for r in data["gammas"] if r["aspect_ratio"] == 2.0][:2])]
    p = tmp_path / "other.json"
    drive_table.write(p, dict(data, gammas=rows))
    return p, rows


def test_gamma_takes_every_calibrated_channel_from_the_shipped_default(tmp_path):
    out = tmp_path / "run.h5"
    assert main(["run", "--gamma", "2.1", "--out", str(out)] + TINY) == 0
    conf = _model(out)
    want = drive_table.load().at(2.1)
    assert {"perpendicular_variance", "friction_perpendicular", "torque_variance",
            "friction_rotational"} <= set(want)
    for key, value in want.items():
        assert conf["model"][key] == pytest.approx(value, rel=1e-12)
    assert conf["model"]["torque_variance"] > 0
    assert conf["model"]["friction_perpendicular"] < conf["model"]["friction"]   # the rod rolls
    assert conf["calibration"]["gamma"] == 2.1 and conf["calibration"]["noise"] == "all"
    assert conf["calibration"]["aspect_ratio"] == 2.0


def test_noise_axial_is_the_papers_model(tmp_path):
    out = tmp_path / "run.h5"
    assert main(["run", "--gamma", "2.1", "--noise", "axial", "--out", str(out)] + TINY) == 0
    conf = _model(out)
    for key, value in drive_table.load().at(2.1, noise="axial").items():
        assert conf["model"][key] == pytest.approx(value, rel=1e-12)
    assert conf["model"]["perpendicular_variance"] == 0 and conf["model"]["torque_variance"] == 0
    assert conf["model"]["friction_perpendicular"] == conf["model"]["friction"]
    assert conf["calibration"]["noise"] == "axial"


def test_the_aspect_ratio_picks_its_own_calibrated_rod(tmp_path, capsys):
    t = drive_table.load()
    out = tmp_path / "run.h5"
    assert main(["run", "--gamma", "3", "--aspect", "4", "--out", str(out)] + TINY) == 0
    assert _model(out)["model"]["drive_mean"] == pytest.approx(t.row(3.0, 4.0)["drive_mean"], rel=1e-12)
    hi = t.aspect_ratios[-1]
    assert main(["run", "--gamma", "3", "--aspect", str(hi + 1), "--out", str(tmp_path / "x.h5")] + TINY) == 2
    err = capsys.readouterr().err.strip()
    assert "outside the calibrated aspect ratios" in err and "--extrapolate" in err and "\n" not in err


def test_explicit_flags_win_over_the_calibration(tmp_path):
    out = tmp_path / "run.h5"
    assert main(["run", "--gamma", "3", "--F", "0.3", "--out", str(out)] + TINY) == 0
    conf = _model(out)["model"]
    assert conf["drive_mean"] == 0.3
    assert conf["drive_variance"] == pytest.approx(drive_table.load().row(3.0)["drive_variance"])


def test_outside_the_range_is_refused_unless_extrapolate(tmp_path, capsys):
    out = tmp_path / "run.h5"
    lo, hi = drive_table.load().range
    assert main(["run", "--gamma", str(hi + 1), "--out", str(out)] + TINY) == 2
    err = capsys.readouterr().err.strip()
    assert "outside the calibrated range" in err and "--extrapolate" in err and "\n" not in err
    assert not out.exists()
    assert main(["run", "--gamma", str(hi + 1), "--extrapolate", "--out", str(out)] + TINY) == 0


def test_another_calibration_file_and_a_bad_one(tmp_path, capsys):
    path, rows = _table(tmp_path)
    out = tmp_path / "run.h5"
    assert main(["run", "--gamma", str(rows[1]["gamma"]), "--calibration", str(path),
                 "--out", str(out)] + TINY) == 0
    assert _model(out)["model"]["drive_mean"] == pytest.approx(0.2)
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert main(["run", "--gamma", "2", "--calibration", str(bad), "--out", str(tmp_path / "b.h5")] + TINY) == 2
    assert "is not a calibration file" in capsys.readouterr().err
    assert main(["run", "--calibration", str(path), "--out", str(tmp_path / "c.h5")] + TINY) == 2
    assert "--gamma" in capsys.readouterr().err

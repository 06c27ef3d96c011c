"""Bad input gets one line naming the parameter (exit status 2), for every command: the
cases found by trying each option with missing folders, files of the wrong kind, non-finite
and absurd numbers."""
import json

import h5py
import numpy as np
import pytest

from bouncing3d.cli import main as bounce
from calibration.cli import main as calibrate
from reduced2d.cli import main as collective
from reproduction import plan as plans
from reproduction.cli import main as reproduce

from helpers import names, tiny_plan

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("refusals")


def _refused(capsys, main, argv, word):
    assert main(argv) == 2, argv
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names(word, err[0]), err
    return err[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A short trajectory, a text file, a folder and a 3D run file."""
    d = tmp_path_factory.mktemp("bad")
    run = d / "run.h5"
    assert collective(["run", "--n", "20", "--radius", "8", "--t-end", "6", "--output-interval", "0.5",
                       "--no-progress", "--no-figures", "--out", str(run)]) == 0
    (d / "text.txt").write_text("not a file of ours")
    (d / "folder").mkdir()
    rod = d / "rod.h5"
    assert bounce(["run", "--gamma", "2", "--duration", "0.3", "--out", str(rod)]) == 0
    return d


COLLECTIVE = [
    (["run", "--n", "20", "--radius", "8", "--out", "{d}/text.txt/x.h5"], "is a file, not a folder"),
    (["run", "--n", "20", "--radius", "8", "--out", "{d}/folder", "--overwrite"], "is a folder"),
    (["run", "--n", "20", "--area-fraction", "0.1", "--out", "{d}/x.h5"], "exclude each other"),
    (["run", "--n", "20", "--radius", "8", "--seed", "99999999999999999999", "--out", "{d}/x.h5"], "seed"),
    (["run", "--n", "20", "--radius", "1e308", "--out", "{d}/x.h5"], "radius"),
    (["run", "--n", "20", "--radius", "8", "--noise-time", "1e308", "--out", "{d}/x.h5"], "noise_time"),
    (["run", "--n", "20", "--config", "{d}/folder", "--out", "{d}/x.h5"], "is a folder"),
    (["run", "--n", "20", "--config", "{d}/run.h5", "--out", "{d}/x.h5"], "not valid TOML"),
    (["run", "--n", "20", "--gamma", "-5", "--extrapolate", "--out", "{d}/x.h5"], "--gamma"),
    (["analyze", "{d}/run.h5", "--tau", "nan"], "--tau"),
    (["analyze", "{d}/run.h5", "--from-time", "-1"], "--from-time"),
    (["export", "{d}/run.h5", "{d}/x.txt"], ".gsd"),
    (["movie", "{d}/run.h5", "{d}/m.gif", "--dpi", "1", "--no-progress"], "--dpi"),
    (["movie", "{d}/run.h5", "{d}/m.gif", "--fps", "1e-9", "--no-progress"], "--fps"),
    (["wall", "--gamma", "2", "--angles", "0", "--seeds", "1", "--duration", "nan"], "--duration"),
    (["wall", "--gamma", "2", "--angles", "0:inf:10", "--seeds", "1"], "--angles"),
    (["info", "{d}/text.txt"], "not an HDF5 file"),
    (["plot", "{d}/run.h5", "--outdir", "{d}/text.txt"], "is a file"),
]


@pytest.mark.parametrize("argv, word", COLLECTIVE)
def test_rods_collective_refuses(files, capsys, argv, word):
    _refused(capsys, collective, [a.format(d=files) for a in argv], word)


def test_rods_collective_refuses_a_damaged_checkpoint_and_config(files, tmp_path, capsys):
    run = tmp_path / "r.h5"
    assert collective(["run", "--n", "20", "--radius", "8", "--t-end", "2", "--no-progress",
                       "--no-figures", "--out", str(run)]) == 0
    (tmp_path / "r.h5.checkpoint").write_bytes(b"garbage")
    _refused(capsys, collective, ["resume", str(run), "--t-end", "3", "--no-progress"], "not readable")
    with h5py.File(run, "a") as f:
        f["parameters"].attrs["config"] = "not json"
    _refused(capsys, collective, ["info", str(run)], "not a polarrods H5MD trajectory")


BOUNCE = [
    (["sweep", "--gammas", "0:inf:1", "--seeds", "1", "--duration", "0.3", "--out", "{d}/s.h5"], "gammas"),
    (["sweep", "--gammas", "0:10:1e-9", "--seeds", "1", "--duration", "0.3", "--out", "{d}/s.h5"], "gammas"),
    (["sweep", "--gammas", "3", "--seeds", "1000000000", "--out", "{d}/s.h5"], "--seeds"),
    (["run", "--gamma", "3", "--duration", "0.05", "--out", "{d}/o.h5"], "--duration"),
    (["run", "--gamma", "3", "--duration", "0.3", "--out", "{d}/no/o.h5"], "does not exist"),
    (["drop", "--height-m", "inf"], "--height-m"),
    (["drop", "--height-m", "0"], "--height-m"),
    (["summary", "{d}/rod.h5", "--min-flight-s", "nan"], "--min-flight-s"),
    (["summary", "{d}/text.txt"], "not an HDF5 file"),
    (["plot", "{d}/rod.h5", "--gamma", "7", "--outdir", "{d}/p"], "--gamma 7"),
    (["sweep", "--gammas", "3", "--seeds", "1", "--duration", "0.3", "--out", "{d}/rod.h5", "--resume"], "'run' file"),
    (["wall", "--gamma", "2", "--angles", "0:inf:10", "--out", "{d}/w.h5"], "angles"),
    (["wall", "--gamma", "2", "--angles", "0", "--aspect", "nan", "--out", "{d}/w.h5"], "--aspect"),
]


@pytest.mark.parametrize("argv, word", BOUNCE)
def test_rods_bounce_refuses(files, capsys, argv, word):
    _refused(capsys, bounce, [a.format(d=files) for a in argv], word)


@pytest.mark.parametrize("toml, word", [('[rod]\nrestitution = "high"\n', "restitution"),
                                        ("[engine]\nsolver_iterations = 2.5\n", "whole number"),
                                        ("[rod\n", "not valid TOML")])
def test_rods_bounce_refuses_bad_config_values(tmp_path, capsys, toml, word):
    cfg = tmp_path / "c.toml"
    cfg.write_text(toml)
    _refused(capsys, bounce, ["run", "--gamma", "2", "--duration", "0.3", "--config", str(cfg),
                              "--out", str(tmp_path / "o.h5")], word)


def test_a_wall_resume_of_other_settings_is_refused(tmp_path, capsys):
    out = str(tmp_path / "w.h5")
    assert bounce(["wall", "--gamma", "3", "--angles", "0", "--seeds", "1", "--duration", "0.3",
                   "--workers", "1", "--out", out]) == 0
    capsys.readouterr()
    _refused(capsys, bounce, ["wall", "--gamma", "4", "--angles", "0", "--seeds", "1", "--duration",
                              "0.3", "--workers", "1", "--out", out, "--resume"], "other settings")


def test_rods_calibrate_refuses(files, tmp_path, capsys):
    shipped = tmp_path / "cal.json"
    from reduced2d import drive_table
    data = drive_table.read()
    _refused(capsys, calibrate, ["closure", "--duration", "inf", "--rods", "2"], "--duration")
    _refused(capsys, calibrate, ["closure", "--rods", "100000000"], "--rods")
    _refused(capsys, calibrate, ["run", "--from-sweep", str(files / "rod.h5"), "--out", str(tmp_path / "c.json"),
                                 "--bootstrap", "1000000000"], "--bootstrap")
    _refused(capsys, calibrate, ["run", "--from-sweep", str(files / "rod.h5"), "--out",
                                 str(tmp_path / "no" / "c.json")], "does not exist")
    row = dict(data["gammas"][0])
    row["si"] = None
    shipped.write_text(json.dumps({**data, "gammas": [row]}))
    line = _refused(capsys, calibrate, ["show", str(shipped)], "error:")
    assert "cal.json" in line


@pytest.mark.parametrize("change, word", [({"blocks": 0}, "blocks"), ({"surplus": 1}, "unknown key"),
                                          ({"collective": "x"}, "collective")])
def test_rods_reproduce_refuses_a_plan_it_cannot_run(tmp_path, capsys, change, word):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({**tiny_plan(), **change}))
    _refused(capsys, reproduce, ["--out", str(tmp_path / "out"), "--plan", str(path)], word)
    assert not (tmp_path / "out").exists()


def test_rods_reproduce_refuses_an_empty_out(capsys):
    _refused(capsys, reproduce, ["--out", "", "--quick"], "--out")


def test_the_shipped_plans_pass_their_own_check():
    assert plans.check(plans.quick()) is None and plans.check(plans.full()) is None
    assert plans.check(tiny_plan()) is None
    assert np.isfinite(plans.full()["collective"]["t_end"])


def test_one_toml_reader_names_the_file_and_the_allowed_tables(tmp_path):
    from rods_common.toml import load_tables
    path = tmp_path / "c.toml"
    path.write_text("[rod]\nx = 1\n[paint]\ncolour = 2\n")
    with pytest.raises(ValueError, match=r"unknown table \[paint\] in .*c.toml \(allowed: \[rod\], \[run\]\)"):
        load_tables(path, ("rod", "run"))
    path.write_text("x = 1\n")
    with pytest.raises(ValueError, match="x in .* must be a table"):
        load_tables(path, ("x",))
    with pytest.raises(ValueError, match="does not exist"):
        load_tables(tmp_path / "none.toml", ("rod",))
    path.write_text("[rod]\nx = 1\n")
    assert load_tables(path, ("rod",)) == {"rod": {"x": 1}}

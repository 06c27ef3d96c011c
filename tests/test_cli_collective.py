"""rods-collective: H5MD output, info, clear one-line errors, no silent overwrite."""
import json

import h5py
import numpy as np
import pytest

from reduced2d import cli, trajectory
from helpers import names

SMALL = ["--n", "40", "--radius", "8", "--t-end", "2", "--output-interval", "0.5",
         "--checkpoint-interval", "1", "--no-progress"]


def _run(capsys, *args):
    code = cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_run_writes_h5md_and_info_reads_it(tmp_path, capsys):
    out = tmp_path / "t.h5"
    code, stdout, _ = _run(capsys, "run", *SMALL, "--seed", "3", "--out", str(out), "--json")
    assert code == 0
    summary = json.loads(stdout)
    assert summary["frames"] == 5 and summary["n_rods"] == 40
    with h5py.File(out, "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["h5md/creator"].attrs["name"] == "polarrods"
        assert "name" in f["h5md/author"].attrs
        rods = f["particles/rods"]
        for name, shape in (("position", (5, 40, 2)), ("velocity", (5, 40, 2)), ("angle", (5, 40))):
            assert rods[name]["value"].shape == shape
            assert list(rods[name]["step"][()]) == [0, 250, 500, 750, 1000]
            assert np.allclose(rods[name]["time"][()], [0, 0.5, 1.0, 1.5, 2.0])
            assert rods[name]["value"].chunks[0] == 1
        assert rods["box"].attrs["dimension"] == 2
        conf = json.loads(f["parameters"].attrs["config"])
        assert conf["model"]["n_rods"] == 40 and conf["run"]["seed"] == 3
        assert "numba" in json.loads(f["parameters"].attrs["versions"])
    code, stdout, _ = _run(capsys, "info", str(out), "--json")
    info = json.loads(stdout)
    assert code == 0 and info["frames"] == 5 and info["n_rods"] == 40 and info["last_time"] == 2.0
    assert info["parameters"]["model"]["radius"] == 8.0


def test_existing_output_needs_overwrite(tmp_path, capsys):
    out = tmp_path / "t.h5"
    assert _run(capsys, "run", *SMALL, "--out", str(out))[0] == 0
    before = trajectory.read(out)["position"]
    code, _, err = _run(capsys, "run", *SMALL, "--seed", "1", "--out", str(out))
    assert code == 2 and "--overwrite" in err and len(err.strip().splitlines()) == 1
    assert np.array_equal(trajectory.read(out)["position"], before)
    assert _run(capsys, "run", *SMALL, "--seed", "1", "--out", str(out), "--overwrite")[0] == 0
    assert not np.array_equal(trajectory.read(out)["position"], before)


@pytest.mark.parametrize("args, word", [
    (["--n", "0"], "n_rods"), (["--radius", "-4"], "radius"), (["--aspect", "0.5"], "aspect_ratio"),
    (["--t-end", "0"], "t_end"), (["--dt", "0.05"], "dt"), (["--area-fraction", "0.95"], "area"),
    (["--F", "-1"], "drive_mean"), (["--V", "-1"], "drive_variance"), (["--threads", "99"], "threads"),
    (["--F", "1e308"], "lower F, V or dt"), (["--V", "1e300"], "lower F, V or dt"),
])
def test_bad_input_is_one_clear_line(tmp_path, capsys, args, word):
    code, _, err = _run(capsys, "run", *SMALL, *args, "--out", str(tmp_path / "x.h5"))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and names(word, err)
    assert not (tmp_path / "x.h5").exists()


def test_unknown_config_key(tmp_path, capsys):
    conf = tmp_path / "c.toml"
    conf.write_text("[model]\nn_rod = 10\n")
    code, _, err = _run(capsys, "run", "--config", str(conf), "--out", str(tmp_path / "x.h5"))
    assert code == 2 and "n_rod" in err


def test_config_file_with_overrides(tmp_path, capsys):
    conf = tmp_path / "c.toml"
    conf.write_text("[model]\nn_rods = 30\nradius = 8.0\n[run]\nt_end = 1.0\noutput_interval = 0.5\n")
    code, stdout, _ = _run(capsys, "run", "--config", str(conf), "--n", "20", "--no-progress",
                           "--out", str(tmp_path / "x.h5"), "--json")
    assert code == 0 and json.loads(stdout)["n_rods"] == 20 and json.loads(stdout)["frames"] == 3


def test_foreign_files_are_refused(tmp_path, capsys):
    text = tmp_path / "notes.h5"
    text.write_text("hello")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = [1, 2, 3]
    for path in (text, other, tmp_path / "missing.h5"):
        code, _, err = _run(capsys, "info", str(path))
        assert code == 2 and len(err.strip().splitlines()) == 1
        code, _, err = _run(capsys, "resume", str(path))
        assert code == 2 and len(err.strip().splitlines()) == 1


def test_resume_extends_a_finished_run(tmp_path, capsys):
    out = tmp_path / "t.h5"
    assert _run(capsys, "run", *SMALL, "--out", str(out))[0] == 0
    code, stdout, _ = _run(capsys, "resume", str(out), "--t-end", "3", "--no-progress", "--json")
    assert code == 0 and json.loads(stdout)["frames"] == 7
    code, stdout, _ = _run(capsys, "info", str(out), "--json")
    assert json.loads(stdout)["parameters"]["run"]["t_end"] == 3.0


def test_analyze_prints_every_measure(tmp_path, capsys):
    out = tmp_path / "a.h5"
    args = ["--n", "60", "--radius", "10", "--t-end", "30", "--output-interval", "0.5", "--no-progress"]
    assert _run(capsys, "run", *args, "--out", str(out))[0] == 0
    code, stdout, _ = _run(capsys, "analyze", str(out), "--json", "--tau", "5")
    assert code == 0
    res = json.loads(stdout)
    for key in ("wall_aggregation", "wall_fraction", "Q", "fluctuation_slope", "contact_decay_length",
                "contact_decay_length_short", "velocity_orientation_mean_cos", "swirl_coherence", "halves"):
        assert key in res
    for curve in ("rho", "number_fluctuations", "C", "C_short", "angle", "field", "wall_fraction"):
        assert curve in res["curves"]
    window = res["window"]
    assert window["tau"] == 5.0 and window["start"] == "plateau"
    assert window["frames"] == round((30.0 - window["from_time"]) / 0.5) + 1 and window["from_time"] <= 15.0
    code, _, err = _run(capsys, "analyze", str(out), "--tau", "1000")
    assert code == 2 and "tau=1000" in err


def test_analyze_gives_the_known_measures_of_a_known_configuration(tmp_path, capsys):
    """A lattice of rods, each perpendicular to its nearest neighbour (2 d away along x; the
    next row is 5 d away), translated rigidly at 0.01 d/t0: Q = -1 and C(r) = 1 at every
    distance."""
    from types import SimpleNamespace
    x, y = np.meshgrid(np.arange(-6.0, 6.1, 2.0), np.arange(-5.0, 5.1, 5.0))
    pos0 = np.column_stack([x.ravel(), y.ravel()])
    theta = np.where(np.rint(pos0[:, 0] / 2).astype(int) % 2 == 0, 0.0, np.pi / 2)
    n, velocity = len(pos0), np.array([0.01, 0.0])
    config = {"model": {"n_rods": n, "radius": 10.0, "aspect_ratio": 1.5}, "run": {"seed": 0}}
    path = tmp_path / "lattice.h5"
    with trajectory.Trajectory.create(path, n, config, 1.0) as traj:
        write = trajectory.TrajectoryWriter(traj)
        for step in range(31):
            state = SimpleNamespace(step=step, pos=pos0 + velocity * step, theta=theta,
                                    vel=np.tile(velocity, (n, 1)), omega=np.zeros(n))
            write(SimpleNamespace(state=state, run=SimpleNamespace(dt=1.0)))
    code, stdout, _ = _run(capsys, "analyze", str(path), "--json", "--tau", "5", "--from-time", "0")
    assert code == 0
    res = json.loads(stdout)
    assert res["Q"]["value"] == pytest.approx(-1.0, abs=1e-12)
    c = [v for v in res["curves"]["C"]["C"] if v is not None]
    assert len(c) >= 3 and np.allclose(c, 1.0)


def test_plot_and_movie_commands(tmp_path, capsys):
    out = tmp_path / "m.h5"
    args = ["--n", "30", "--radius", "8", "--t-end", "12", "--output-interval", "0.5", "--no-progress"]
    assert _run(capsys, "run", *args, "--out", str(out))[0] == 0
    code, stdout, _ = _run(capsys, "plot", str(out), "--outdir", str(tmp_path / "fig"), "--tau", "2", "--json")
    assert code == 0
    pngs = json.loads(stdout)["figures"]
    assert len(pngs) == 6 and all((tmp_path / "fig" / p.split("/")[-1]).stat().st_size > 0 for p in pngs)
    gif = tmp_path / "m.gif"
    code, stdout, _ = _run(capsys, "movie", str(out), str(gif), "--every", "5", "--no-progress", "--json")
    assert code == 0 and json.loads(stdout)["frames"] == 5 and gif.stat().st_size > 0
    code, _, err = _run(capsys, "movie", str(out), str(gif))
    assert code == 2 and "exists" in err


def test_outputs_in_a_missing_folder_are_refused_in_one_line(tmp_path, capsys):
    missing = tmp_path / "no" / "such"
    code, _, err = _run(capsys, "run", *SMALL, "--out", str(missing / "x.h5"))
    assert code == 2 and f"--out: folder {missing} does not exist" in err
    assert len(err.strip().splitlines()) == 1
    run = tmp_path / "t.h5"
    assert _run(capsys, "run", *SMALL, "--out", str(run))[0] == 0
    code, _, err = _run(capsys, "plot", str(run), "--outdir", str(missing))
    assert code == 2 and "--outdir: folder" in err and len(err.strip().splitlines()) == 1
    code, _, err = _run(capsys, "movie", str(run), str(missing / "m.gif"))
    assert code == 2 and "does not exist" in err and len(err.strip().splitlines()) == 1


def test_run_writes_a_snapshot_and_the_radial_density_beside_the_trajectory(tmp_path, capsys):
    out = tmp_path / "c.h5"
    code, stdout, _ = _run(capsys, "run", *SMALL, "--out", str(out))
    assert code == 0
    for name in ("c_snapshot.png", "c_radial_density.png"):
        assert (tmp_path / name).stat().st_size > 10_000 and name in stdout
    (tmp_path / "d_snapshot.png").write_bytes(b"x")       # a figure in the way: refused first
    code, _, err = _run(capsys, "run", *SMALL, "--out", str(tmp_path / "d.h5"))
    assert code == 2 and "d_snapshot.png exists; pass --overwrite" in err
    assert not (tmp_path / "d.h5").exists()
    assert _run(capsys, "run", *SMALL, "--no-figures", "--out", str(tmp_path / "e.h5"))[0] == 0
    assert not (tmp_path / "e_snapshot.png").exists()

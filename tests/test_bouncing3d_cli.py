"""The rods-bounce command line and the HDF5 files."""
import json
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from bouncing3d import io
from bouncing3d.cli import main
from bouncing3d.sweep import parse_gammas, run_sweep
from bouncing3d.run import RunConfig
from concurrent.futures import ThreadPoolExecutor
from helpers import names


def test_run_writes_track_impacts_config_and_versions(tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert main(["run", "--gamma", "3", "--duration", "1", "--seed", "4", "--out", str(out),
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["gamma"] == 3.0 and rows[0]["n_seeds"] == 1
    with h5py.File(out) as f:
        assert f.attrs["schema"] == "polarrods.bouncing3d"
        assert "pybullet" in json.loads(f.attrs["versions"])
        assert json.loads(f["config"].attrs["config"])["base"]["gamma"] == 3.0
        g = f["runs"][io.run_name(3.0, 4)]
        t = g["t_s"][()]
        assert 1 / (t[1] - t[0]) >= 100.0 and g["com_m"].shape == (len(t), 3)
        assert g["quat"].shape == (len(t), 4)
        assert len(g["impact_t_s"]) == len(g["impact_phase_rad"]) == len(g["impact_end"]) > 10
        assert set(np.unique(g["impact_end"][()])) <= {-1, 0, 1}
        assert np.all((g["impact_phase_rad"][()] >= 0) & (g["impact_phase_rad"][()] < 2 * np.pi))


def test_existing_output_is_not_overwritten(tmp_path, capsys):
    out = tmp_path / "r.h5"
    out.write_bytes(b"keep")
    assert main(["run", "--gamma", "2", "--duration", "0.1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--overwrite" in err[0]
    assert out.read_bytes() == b"keep"


@pytest.mark.parametrize("args, word", [
    (["run", "--gamma", "11", "--duration", "1", "--out", "x.h5"], "gamma"),
    (["run", "--gamma", "2", "--duration", "-1", "--out", "x.h5"], "--duration"),
    (["run", "--gamma", "2", "--out", "x.h5", "--time-step-s", "0.5"], "time_step_s"),
    (["run", "--gamma", "2", "--out", "x.h5", "--roughness-slope-rad", "0.3"], "roughness_slope_rad"),
    (["sweep", "--gammas", "5:1:0.5", "--out", "x.h5"], "gammas"),
    (["summary", "does_not_exist.h5"], "no such file")])
def test_bad_input_exits_non_zero_with_one_line(args, word, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names(word, err[0])
    assert not (tmp_path / "x.h5").exists()


def test_gamma_lists():
    assert parse_gammas("1.5:5:0.25") == pytest.approx(list(np.arange(1.5, 5.0001, 0.25)))
    assert parse_gammas("1,2,3") == [1.0, 2.0, 3.0]


def test_sweep_summary_and_interrupted_sweep_keeps_finished_runs(tmp_path, capsys):
    out = tmp_path / "s.h5"
    base = RunConfig(gamma=2.0, duration_s=0.5)
    with ThreadPoolExecutor(2) as ex:
        run_sweep(str(out), base, [2.0, 3.0], range(3), rods_per_world=2, executor=ex,
                  progress=False)
    assert main(["summary", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["gamma"] for r in rows] == [2.0, 3.0]
    assert all(r["n_seeds"] == 3 for r in rows)
    keys = {"v_parallel_mm_s", "v_parallel_sem_mm_s", "v_perpendicular_mm_s",
            "v_perpendicular_sem_mm_s", "v_rms_mm_s", "rotational_diffusion_rad2_s",
            "cycles_between_impacts", "impact_phase_spread", "n_seeds", "duration_s"}
    assert keys <= set(rows[0])
    # a file written before the elapsed time was named elapsed_s reads the same
    with h5py.File(out, "a") as f:
        g = f["runs"][io.run_name(2.0, 0)]
        g.attrs["wall_s"] = g.attrs["elapsed_s"]
        del g.attrs["elapsed_s"]
    assert all("elapsed_s" in r and "wall_s" not in r for r in io.read(str(out))[1][2.0])
    # an interruption while a run is being written leaves an incomplete group
    with h5py.File(out, "a") as f:
        f["runs"][io.run_name(3.0, 2)].attrs["complete"] = False
    _, runs = io.read(str(out))
    assert len(runs[3.0]) == 2 and len(runs[2.0]) == 3
    # resume runs only what is missing
    with ThreadPoolExecutor(1) as ex:
        n = run_sweep(str(out), base, [2.0, 3.0], range(3), rods_per_world=2, executor=ex,
                      resume=True, progress=False)
    assert n == 1
    assert len(io.read(str(out))[1][3.0]) == 3


def test_python_m_bouncing3d_help():
    r = subprocess.run([sys.executable, "-m", "bouncing3d", "--help"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and "sweep" in r.stdout


@pytest.mark.heavy
def test_plot_writes_three_pngs(tmp_path):
    out = tmp_path / "s.h5"
    with ThreadPoolExecutor(1) as ex:
        run_sweep(str(out), RunConfig(gamma=2.0, duration_s=2.5), [2.0, 3.0], range(2),
                  executor=ex, progress=False)
    assert main(["plot", str(out), "--gamma", "2", "--outdir", str(tmp_path / "fig")]) == 0
    pngs = sorted(os.listdir(tmp_path / "fig"))
    assert len(pngs) == 3
    for p in pngs:
        assert (tmp_path / "fig" / p).read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(out), "--outdir", str(tmp_path / "fig")]) == 2


def test_layering_pybullet_only_in_bullet_and_no_upper_imports():
    import pathlib
    import bouncing3d
    root = pathlib.Path(bouncing3d.__file__).parent
    for path in root.glob("*.py"):
        text = path.read_text()
        assert "import reduced2d" not in text and "from reduced2d" not in text, path
        assert "import calibration" not in text and "from calibration" not in text, path
        if path.name != "bullet.py":
            assert "import pybullet" not in text, path


def test_toml_config_with_command_line_override(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[rod]\nrestitution = 0.6\nlateral_friction = 0.2\n"
                   "[engine]\ntime_step_s = 1e-4\n[run]\nframe_rate_hz = 100\n")
    out = tmp_path / "r.h5"
    assert main(["run", "--gamma", "2", "--duration", "0.2", "--out", str(out),
                 "--config", str(cfg), "--lateral-friction", "0.4"]) == 0
    with h5py.File(out) as f:
        c = json.loads(f["config"].attrs["config"])["base"]
    assert c["rod"]["restitution"] == 0.6 and c["rod"]["lateral_friction"] == 0.4
    assert c["settings"]["time_step_s"] == 1e-4 and c["frame_rate_hz"] == 100
    bad = tmp_path / "bad.toml"
    bad.write_text("[rod]\nmass = 1\n")
    assert main(["run", "--gamma", "2", "--duration", "0.2", "--out", str(tmp_path / "y.h5"),
                 "--config", str(bad)]) == 2


def test_no_pybullet_banner_on_stdout_or_stderr():
    """pybullet's C library prints 'pybullet build time: ...' on import; the engine
    silences it (run in a fresh process, where pybullet is imported for the first time)."""
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "bouncing3d", "drop", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "pybullet build time" not in out.stdout + out.stderr
    assert '"e_eff"' in out.stdout


def test_scan_writes_one_sweep_per_variant_and_the_table(tmp_path, capsys):
    out = tmp_path / "scan"
    assert main(["scan", "--restitutions", "0.7,0.8", "--roughnesses", "0.01", "--gammas", "2",
                 "--seeds", "1", "--duration", "2", "--outdir", str(out), "--workers", "1",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["restitution"], r["gamma"]) for r in rows] == [(0.7, 2.0), (0.8, 2.0)]
    assert {"upright_fraction", "impacts_per_cycle_camera", "heading_jump_rate_hz_0.1s"} <= set(rows[0])
    assert sorted(p.name for p in out.iterdir()) == ["e0.7_s0.01.h5", "e0.8_s0.01.h5", "scan.json"]
    assert main(["scan", "--restitutions", "1.5", "--outdir", str(out)]) == 2
    assert "restitution must be in [0, 1]" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["wall", "collision"])
def test_the_wall_and_collision_experiments_resume_what_is_missing_and_refuse_other_settings(tmp_path, kind):
    """The one harness of the 3D experiments (sweep.run_experiment): a run group left
    incomplete is run again on --resume, and only it; a resume with other settings is refused."""
    from dataclasses import replace
    from bouncing3d.experiments import collision, wall
    base = RunConfig(gamma=2.0, duration_s=0.1)
    out = str(tmp_path / f"{kind}.h5")

    def run(resume, b=base):
        with ThreadPoolExecutor(1) as ex:
            if kind == "wall":
                return wall.run_wall(out, b, [0.0, 40.0], range(2), ex, resume=resume, progress=False)
            return collision.run_collisions(out, replace(b, seeds=(0, 1)), [0.0, 90.0], range(2), ex,
                                            resume=resume, progress=False)
    assert run(False) == 4
    name = wall.run_name(40.0, 1) if kind == "wall" else collision.run_name(90.0, 1, 0)
    with h5py.File(out, "a") as f:
        f["runs"][name].attrs["complete"] = False
    assert run(True) == 1
    assert name in io.completed(out) and len(io.completed(out)) == (4 if kind == "wall" else 8)
    with pytest.raises(ValueError, match="other settings"):
        run(True, replace(base, duration_s=0.2))

"""rods-calibrate: run (on a synthetic sweep file and on a tiny real 3D sweep), show, plot,
and the one-line refusals with exit status 2."""
import functools
import json
import os

import numpy as np
import pytest

from bouncing3d import io
from bouncing3d.run import RunConfig, RunResult, heading_quaternion
from calibration.cli import main
from calibration.units import ReducedUnits
from reduced2d.params import RunParams
from reduced2d.experiments.single import free_rod_tracks
from calibration import model
from helpers import names

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("calibration_cli")

TRUE = {2.0: {"drive_mean": 0.06, "drive_variance": 0.02, "friction": 1.0},
        3.0: {"drive_mean": 0.09, "drive_variance": 0.05, "friction": 0.8}}
TAUS = "0.005,0.015,0.03,0.06,0.15,0.3,0.6"      # s


def _quats(h):
    return heading_quaternion(h)


@functools.lru_cache(maxsize=None)
def _synthetic_sweep(tmpdir):
    """A bouncing3d sweep file whose tracks are 2D free rods with the TRUE drives, in SI."""
    path = os.path.join(tmpdir, "synthetic_sweep.h5")
    n_rods, units = 32, ReducedUnits()
    base = RunConfig(gamma=2.0, duration_s=4.0)
    io.create(path, "sweep", {"kind": "sweep", "base": base.to_dict(), "gammas": list(TRUE),
                              "seeds": list(range(n_rods)), "rods_per_world": n_rods})
    for k, (g, p) in enumerate(TRUE.items()):
        mp = model.model_params(p["drive_mean"], p["drive_variance"], p["friction"], 0.6)
        t, pos, ang = free_rod_tracks(mp, RunParams(dt=0.01), n_rods, 0.23, 760, seed=7 + k)
        t, pos, ang = t[44:] - t[44], pos[44:], ang[44:]            # drop ~10 t0 of transient
        for i in range(n_rods):
            com = np.zeros((len(t), 3))
            com[:, :2] = units.to_si(pos[:, i], "length")
            io.append_run(path, g, RunResult(
                seed=i, heading0_rad=float(ang[0, i]), t_s=units.to_si(t, "time"), com_m=com,
                quat=_quats(ang[:, i]), impact_t_s=np.zeros(0), impact_phase_rad=np.zeros(0),
                impact_end=np.zeros(0, int), impact_flight_s=np.zeros(0), liftoff_t_s=np.zeros(0),
                max_penetration_m=0.0, elapsed_s=0.0))
    return path


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return _synthetic_sweep(str(tmp_path_factory.mktemp("sweep")))


@pytest.fixture(scope="module")
def calibrated(sweep, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("cal") / "cal.json")
    assert main(["run", "--from-sweep", sweep, "--out", out, "--taus", TAUS,
                 "--bootstrap", "20", "--json"]) == 0
    return out


def test_heading_quaternion_gives_the_heading_back():
    from bouncing3d.stats import heading
    h = np.array([0.1, 0.5, 2.0, 3.0, -2.5])
    np.testing.assert_allclose(np.angle(np.exp(1j * heading(_quats(h)))), h, atol=1e-12)


def test_run_from_sweep_recovers_the_drive_in_reduced_and_si(calibrated, capsys):
    assert main(["show", calibrated, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["gamma"] for r in out["gammas"]] == [2.0, 3.0]
    mg = 2.2e-4 * 9.81
    for r in out["gammas"]:
        for k, true in TRUE[r["gamma"]].items():
            assert abs(r[k] - true) < 4 * r[k + "_err"], (r["gamma"], k, r[k], r[k + "_err"])
            assert r[k + "_err"] < 0.3 * true
        assert r["si"]["drive_mean_N"] == pytest.approx(r["drive_mean"] * mg, rel=1e-5)
        assert r["si"]["drive_variance_N2"] == pytest.approx(r["drive_variance"] * mg ** 2, rel=1e-5)
        assert r["noise_time"] == 0.6 and r["si"]["noise_time_s"] == pytest.approx(0.6 * 0.0220277, rel=1e-5)
        assert {"tau", "mean_3d", "mean_2d", "sd_3d", "sd_2d", "ks", "wasserstein"} <= set(r["misfit"][0])
    assert out["units"]["time_s"] == pytest.approx(0.0220277, rel=1e-5)
    assert out["aspect_ratios"] == [2.0] and {r["aspect_ratio"] for r in out["gammas"]} == {2.0}
    for r in out["gammas"]:      # no torque noise in the synthetic tracks: no heading diffusion
        assert r["rotational_diffusion_rad2_s"] == pytest.approx(0.0, abs=1e-12)
        assert "rotational_diffusion_err_rad2_s" in r
    prov = out["provenance"]["by_aspect_ratio"]["2"]
    assert prov["command"].startswith("rods-calibrate run --from-sweep")
    assert len(prov["sweep_sha256"]) == 64
    assert out["fixed"] == {"noise_time": 0.6}


def test_existing_output_is_kept_without_overwrite(calibrated, sweep, capsys):
    before = open(calibrated).read()
    assert main(["run", "--from-sweep", sweep, "--out", calibrated, "--taus", TAUS]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("exists; pass --overwrite to replace it") and "\n" not in err
    assert open(calibrated).read() == before


@pytest.mark.parametrize("args,match", [
    (["--free", "F,X"], "free must contain drive_mean and drive_variance"),
    (["--taus", "0,1"], "taus must"),
    (["--taus", "a,b"], "taus must be a comma list"),
    (["--gammas", "2.5"], "gamma=2.5 is not in the sweep"),
    (["--bootstrap", "1"], "--bootstrap must be in [2, 100000]"),
    (["--tau-noise", "0.01"], "noise_time must be in [0.05, 20.0]"),
])
def test_bad_run_options_exit_2_with_one_line(sweep, tmp_path, capsys, args, match):
    out = str(tmp_path / "c.json")
    assert main(["run", "--from-sweep", sweep, "--out", out] + args) == 2
    err = capsys.readouterr().err.strip()
    assert names(match, err) and "\n" not in err
    assert not os.path.exists(out)


def test_a_foreign_sweep_file_is_refused(tmp_path, capsys):
    bad = tmp_path / "x.h5"
    import h5py
    with h5py.File(bad, "w") as f:
        f.attrs["schema"] = "something.else"
    assert main(["run", "--from-sweep", str(bad), "--out", str(tmp_path / "c.json")]) == 2
    assert "not a bouncing3d file" in capsys.readouterr().err


def test_show_a_gamma_not_in_the_file_and_a_foreign_file(calibrated, sweep, capsys):
    assert main(["show", calibrated, "--gamma", "2.5"]) == 2
    assert "gamma=2.5 is not in" in capsys.readouterr().err
    assert main(["show", sweep]) == 2
    assert "is not a calibration file" in capsys.readouterr().err
    assert main(["show", calibrated, "--gamma", "3"]) == 0
    assert "0.6" in capsys.readouterr().out


def test_show_default_json(capsys):
    assert main(["show", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("gamma", "drive_mean", "drive_mean_err", "drive_variance", "drive_variance_err", "friction", "noise_time", "misfit",
                "friction_perpendicular", "friction_perpendicular_err", "perpendicular_chi2"):
        assert key in out["gammas"][0]
    assert out["units"]["system"] == "reduced"
    assert all(p["sweep"]["seeds"] for p in out["provenance"]["by_aspect_ratio"].values())


def test_plot_writes_both_figures_once(calibrated, tmp_path, capsys):
    assert main(["plot", calibrated, "--outdir", str(tmp_path), "--json"]) == 0
    paths = json.loads(capsys.readouterr().out)["figures"]
    assert all(os.path.getsize(p) > 10_000 for p in paths)
    assert main(["plot", calibrated, "--outdir", str(tmp_path)]) == 2
    assert "--overwrite" in capsys.readouterr().err


def test_run_makes_and_fits_a_small_3d_sweep(tmp_path, capsys):
    out = str(tmp_path / "c.json")
    code = main(["run", "--gammas", "3", "--seeds", "2", "--duration", "2.5", "--workers", "1",
                 "--aspect-ratios", "2", "--taus", "0.01,0.02,0.05,0.1,0.2,0.5", "--bootstrap", "4",
                 "--out", out, "--json"])
    assert code == 0
    r = json.loads(capsys.readouterr().out)["gammas"][0]
    assert os.path.exists(os.path.join(out + ".sweeps", "aspect_2.h5"))
    # the 3D rod drifts toward its light end at about 51 mm/s at Gamma = 3 (docs/bouncing3d.md)
    assert 20e-3 < r["si"]["drift_m_s"] < 80e-3


def test_displacements_are_bouncing3ds_in_reduced_units(sweep):
    from bouncing3d.stats import displacements
    from calibration import targets
    _, runs = io.read(sweep)
    u = ReducedUnits()
    tr = targets.from_bouncing3d(runs[2.0][:3], u)
    for r, p, h in zip(runs[2.0][:3], tr.positions, tr.headings):
        for lag in (1, 7, 60):
            par, perp, _ = targets.displacements(p, h, lag)
            ref_par, ref_perp = displacements(r["com_m"], r["quat"], lag)
            np.testing.assert_allclose(u.to_si(par, "length"), ref_par, rtol=1e-9, atol=1e-15)
            np.testing.assert_allclose(u.to_si(perp, "length"), ref_perp, rtol=1e-9, atol=1e-15)
    assert tr.dt == pytest.approx(0.23, rel=1e-9)


def test_closure_command_reports_every_channel_and_refuses_bad_input(capsys):
    assert main(["closure", "--aspect-ratio", "4", "--gamma", "2", "--rods", "20",
                 "--duration", "11", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 9 and {r["channel"] for r in rows} == {"parallel", "perpendicular", "heading"}
    assert all(r["aspect_ratio"] == 4.0 and r["gamma"] == 2.0 and r["relative"] >= 0 for r in rows)
    assert main(["closure", "--rods", "0"]) == 2
    assert "--rods must be in [1, 100000]" in capsys.readouterr().err
    assert main(["closure", "--gamma", "9"]) == 2
    assert "no calibrated row matches" in capsys.readouterr().err
    assert main(["closure", "--aspect-ratio", "4", "--gamma", "2", "--duration", "2.2"]) == 2
    assert "duration must be at least twice the longest tau" in capsys.readouterr().err


@pytest.mark.parametrize("args,match", [
    (["wall-compare", "missing.h5"], "no such file: missing.h5"),
    (["collide-compare", "missing.h5"], "no such file: missing.h5"),
    (["collective-compare", "a.h5", "missing.h5"], "no such file: missing.h5"),
    (["wall-compare", "a.h5", "--seed", "-1"], "--seed must be >= 0 (got -1)"),
    (["collide-compare", "a.h5", "--seed", "-1"], "--seed must be >= 0 (got -1)"),
])
def test_the_comparisons_check_their_inputs_in_one_line(tmp_path, monkeypatch, capsys, args, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.h5").write_bytes(b"")
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and "\n" not in err

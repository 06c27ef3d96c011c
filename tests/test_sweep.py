"""Sweeps: grids, local against dask.distributed, kill and resume."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from reduced2d.params import ParameterError
from reduced2d import config
from reduced2d.sweep import load_index, points, run_sweep

from helpers import command

SWEEP = {"model": {"n_rods": 30, "radius": 8.0}, "run": {"t_end": 6.0, "output_interval": 0.25},
         "sweep": {"drive_mean": [0.25, 0.5], "seed": [1, 2]}}


def test_grid_is_the_cartesian_product():
    _, grid = points(SWEEP)
    assert grid == [{"model__drive_mean": f, "run__seed": s} for f in (0.25, 0.5) for s in (1, 2)]
    with pytest.raises(ParameterError, match="bogus"):
        points({**SWEEP, "sweep": {"bogus": [1]}})
    with pytest.raises(ParameterError, match="drive_mean"):
        points({**SWEEP, "sweep": {"drive_mean": [-1.0]}})


def _same_index(a, b):
    assert list(a) == list(b)
    for col in a:
        if a[col].dtype.kind in "fc":
            assert np.array_equal(a[col], b[col], equal_nan=True), col
        else:
            assert list(a[col]) == list(b[col]), col


@pytest.mark.heavy
def test_dask_cluster_gives_the_local_index(tmp_path):
    distributed = pytest.importorskip("distributed")
    local = run_sweep(SWEEP, tmp_path / "local", progress=False)
    assert len(local) == 4
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        run_sweep(SWEEP, tmp_path / "dask", executor=client.get_executor(), progress=False)
    a, b = load_index(tmp_path / "local"), load_index(tmp_path / "dask")
    _same_index(a, b)
    assert list(a["point"]) == [0, 1, 2, 3] and np.all(np.isfinite(a["Q"]))


def test_finished_points_are_not_recomputed(tmp_path):
    run_sweep(SWEEP, tmp_path, progress=False)
    stamp = os.path.getmtime(tmp_path / "point_0002.h5")
    os.remove(tmp_path / "point_0003.json")
    rows = run_sweep(SWEEP, tmp_path, progress=False)
    assert len(rows) == 4
    assert os.path.getmtime(tmp_path / "point_0002.h5") == stamp
    with pytest.raises(ParameterError, match="another sweep"):
        run_sweep({**SWEEP, "sweep": {"seed": [5]}}, tmp_path, progress=False)


@pytest.mark.heavy
def test_killed_sweep_resumes_to_the_same_index(tmp_path):
    ref = tmp_path / "ref"
    run_sweep(SWEEP, ref, progress=False)
    conf = tmp_path / "s.toml"
    conf.write_text("[model]\nn_rods = 30\nradius = 8.0\n[run]\nt_end = 6.0\noutput_interval = 0.25\n"
                    "[sweep]\ndrive_mean = [0.25, 0.5]\nseed = [1, 2]\n")
    out = tmp_path / "cut"
    args = ["sweep", str(conf), "--out", str(out), "--workers", "1", "--no-progress"]
    cmd = [sys.executable, "-m", "reduced2d", *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not (out / "point_0000.json").exists():
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = sorted(p.name for p in out.glob("point_*.json"))
    assert 1 <= len(done_before) < 4, "killed midway"
    res = command("reduced2d", *args, "--json")      # the rerun, in this process
    assert res.returncode == 0, res.stderr
    assert len(json.loads(res.stdout)["points"]) == 4
    _same_index(load_index(ref), load_index(out))


def test_a_sweep_with_a_calibration_table_takes_the_calibrated_drive_of_each_point():
    from reduced2d import drive_table
    data = {"model": {"radius": 8.0, "n_rods": 10, "drive_mean": 9.0}, "run": {"t_end": 1.0},
            "calibration": {"gamma": 3.0}, "sweep": {"aspect_ratio": [1.5, 4.0]}}
    base, grid = points(data)
    for overrides in grid:
        model, _, conf = config.build(base, **overrides)
        expected = drive_table.load().at(3.0, overrides["model__aspect_ratio"])
        assert model.drive_mean == pytest.approx(expected["drive_mean"])      # the file's 9.0 replaced
        assert model.friction == pytest.approx(expected["friction"])
        assert conf["calibration"]["aspect_ratio"] == overrides["model__aspect_ratio"]
        assert conf["calibration"]["file"] == "default" and conf["calibration"]["noise"] == "all"
    flagged = config.build(base, model__drive_mean=0.5, **grid[0])[0]
    assert flagged.drive_mean == 0.5                                          # an explicit value wins
    with pytest.raises(ParameterError, match="calibration"):
        config.build({**base, "calibration": {"gamma": 3.0, "colour": "red"}})


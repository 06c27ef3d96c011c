"""A full disk, for real (a small tmpfs; CI runs as root): one line, no crash, and the run
resumes once there is room to the file of a run that never stopped."""
import os
import subprocess
import sys

import numpy as np
import pytest

from rods_common.h5md import read

RUN = ["--n", "200", "--radius", "20", "--t-end", "150", "--no-progress", "--no-figures"]   # 151 frames: 1.4 MB


def _mount(folder, size):
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                          capture_output=True).returncode == 0


@pytest.fixture()
def small_disk(tmp_path):
    folder = tmp_path / "disk"
    folder.mkdir()
    if os.geteuid() != 0 or not _mount(folder, "600k"):
        pytest.skip("mounting a small tmpfs needs root")
    yield folder
    subprocess.run(["umount", str(folder)], capture_output=True)


def _collective(*args):
    return subprocess.run([sys.executable, "-m", "reduced2d", *args], capture_output=True, text=True)


@pytest.mark.heavy
def test_a_full_disk_stops_the_run_in_one_line_and_it_resumes_bit_identical(small_disk, tmp_path):
    out = small_disk / "run.h5"
    stopped = _collective("run", *RUN, "--out", str(out))
    assert stopped.returncode == 2, stopped.stderr
    assert stopped.stderr.count("\n") == 1 and "no space left" in stopped.stderr and str(out) in stopped.stderr
    subprocess.run(["mount", "-o", "remount,size=50m", str(small_disk)], check=True)
    resumed = _collective("resume", str(out), "--no-progress")
    assert resumed.returncode == 0, resumed.stderr
    whole = _collective("run", *RUN, "--out", str(tmp_path / "whole.h5"))
    assert whole.returncode == 0, whole.stderr
    a, b = read(out), read(tmp_path / "whole.h5")
    assert a["time"].size == b["time"].size == 151
    for key in ("step", "time", "position", "velocity", "angle", "angular_velocity"):
        np.testing.assert_array_equal(a[key], b[key])

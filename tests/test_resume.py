"""A run killed with SIGKILL and resumed ends bit for bit like the same run left alone."""
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from reduced2d import trajectory

ARGS = ["--n", "300", "--radius", "20", "--F", "0.5", "--V", "0.3", "--t-end", "120", "--threads", "1",
        "--output-interval", "1", "--checkpoint-interval", "5", "--seed", "11", "--no-progress"]


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "reduced2d", *args], capture_output=True, text=True, **kw)


def _frames(path):
    """Frames in a file; -1 while a live file is caught mid-write (reads of a file being
    written are not guaranteed consistent and are retried)."""
    try:
        with trajectory.Trajectory(path) as traj:
            return traj.frames
    except trajectory.NotOurFileError:
        return -1


def _arrays(path):
    data = trajectory.read(path)
    return {k: v for k, v in data.items() if k != "config"}


@pytest.mark.heavy
def test_sigkill_then_resume_is_bit_identical(tmp_path):
    ref = tmp_path / "ref.h5"
    cut = tmp_path / "cut.h5"
    done = _cli("run", *ARGS, "--out", str(ref))
    assert done.returncode == 0, done.stderr
    proc = subprocess.Popen([sys.executable, "-m", "reduced2d", "run", *ARGS, "--out", str(cut)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = str(cut) + ".checkpoint"
    deadline = time.time() + 300
    while time.time() < deadline:
        if os.path.exists(ckpt) and os.path.exists(cut) and _frames(cut) >= 20:
            break
        if proc.poll() is not None:
            pytest.fail("the run ended before it could be killed")
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = _frames(cut)
    assert 20 <= killed_at < 100, "killed midway"
    # what was written before the kill still reads
    partial = _arrays(cut)
    whole = _arrays(ref)
    assert np.array_equal(partial["position"], whole["position"][:killed_at])
    res = _cli("resume", str(cut), "--no-progress", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["frames"] == 121
    resumed = _arrays(cut)
    for key in whole:
        assert np.array_equal(resumed[key], whole[key]), key
    with h5py.File(ckpt, "r") as a, h5py.File(str(ref) + ".checkpoint", "r") as b:
        for name in ("pos", "vel", "theta", "omega", "noise"):
            assert np.array_equal(a[name][()], b[name][()])
        assert a.attrs["rng"] == b.attrs["rng"]


@pytest.mark.heavy
def test_sigint_saves_a_checkpoint_and_resume_finishes(tmp_path):
    out = tmp_path / "int.h5"
    proc = subprocess.Popen([sys.executable, "-m", "reduced2d", "run", *ARGS, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and not (os.path.exists(out) and _frames(out) >= 5):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert "resume" in err
    res = _cli("resume", str(out), "--no-progress", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["frames"] == 121


KILL_ARGS = ["--n", "100", "--radius", "12", "--F", "0.5", "--V", "0.3", "--t-end", "15",
             "--threads", "1", "--output-interval", "0.01", "--checkpoint-interval", "0.5",
             "--seed", "5", "--no-progress", "--no-figures"]


@pytest.mark.heavy
def test_many_sigkills_at_random_moments_leave_a_readable_file_and_resume_bit_identical(tmp_path):
    """Frames every 5 steps, a checkpoint every 50 frames; ten SIGKILLs at random moments
    (inside frame writes, checkpoint saves, start-up: between a quarter and the whole of the
    uninterrupted run's wall time, so that a loaded machine still kills it mid-run), and more
    while fewer than five have landed after a frame (a machine busier than when the
    uninterrupted run was timed starts the runs later), at most forty; after each the file
    reads as a prefix of the uninterrupted run, and the resumed run ends identical to it."""
    ref, cut = tmp_path / "ref.h5", tmp_path / "cut.h5"
    started = time.perf_counter()
    done = _cli("run", *KILL_ARGS, "--out", str(ref))
    assert done.returncode == 0, done.stderr
    wall_s = time.perf_counter() - started
    whole = _arrays(ref)
    rng = np.random.default_rng(2026)
    ckpt = str(cut) + ".checkpoint"
    attempts = kills_after_a_frame = 0
    while attempts < 10 or (kills_after_a_frame < 5 and attempts < 40):
        attempts += 1
        if os.path.exists(ckpt):
            cmd = ["resume", str(cut), "--no-progress"]
        else:
            cmd = ["run", *KILL_ARGS, "--out", str(cut), "--overwrite"]
        proc = subprocess.Popen([sys.executable, "-m", "reduced2d", *cmd],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:                                        # killed then, unless it has ended
            proc.wait(timeout=rng.uniform(0.25, 1.0) * wall_s)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
        if not os.path.exists(cut):
            continue
        partial = _arrays(cut)                      # must read, whatever the moment
        k = len(partial["step"])
        kills_after_a_frame += k > 0
        for key in whole:
            assert np.array_equal(partial[key], whole[key][:k]), key
    assert kills_after_a_frame >= 5, "the kills landed before any frame: test not exercised"
    if os.path.exists(ckpt):
        res = _cli("resume", str(cut), "--no-progress")
    else:
        res = _cli("run", *KILL_ARGS, "--out", str(cut), "--overwrite")
    assert res.returncode == 0, res.stderr
    resumed = _arrays(cut)
    for key in whole:
        assert np.array_equal(resumed[key], whole[key]), key


def test_a_file_written_before_the_wall_friction_resumes_with_the_frictionless_wall():
    """A stored model without wall_friction_coefficient ran with the frictionless wall, so it
    is read back with 0 (not the present default); a stored value is kept."""
    from dataclasses import asdict
    from reduced2d.config import from_config
    from reduced2d.params import ModelParams, RunParams
    model = asdict(ModelParams())
    assert model["wall_friction_coefficient"] > 0
    kept = from_config({"model": model, "run": asdict(RunParams())})[0]
    assert kept.wall_friction_coefficient == model["wall_friction_coefficient"]
    del model["wall_friction_coefficient"]
    assert from_config({"model": model, "run": asdict(RunParams())})[0].wall_friction_coefficient == 0.0

"""Real SIGKILLs (of the whole process group, workers included) at random moments of
rods-bounce sweep, rods-calibrate run and rods-reproduce: what was written still reads, and the
rerun ends with the results of a run left alone."""
import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from bouncing3d import io

from helpers import command, tiny_plan


def _start(args, cwd):
    return subprocess.Popen([sys.executable, "-m", *args], cwd=cwd, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _kill(proc, after_s=0.0):
    """SIGKILL the process group of ``proc`` ``after_s`` seconds from now, or not at all if it
    has ended by then."""
    try:
        proc.wait(timeout=after_s)
        return
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def _finish(args, cwd):
    """Run the command ``args`` to its end in ``cwd``, in this process (the runs that are
    killed are processes of their own; the run to the end is about what is on disk)."""
    with contextlib.chdir(cwd):
        done = command(*args)
    assert done.returncode == 0, done.stderr
    return done


SWEEP = ["bouncing3d", "sweep", "--gammas", "2,3", "--seeds", "4", "--duration", "2",
         "--rods-per-world", "1", "--workers", "2"]


@pytest.mark.heavy
def test_killed_3d_sweep_keeps_its_runs_and_resumes_to_the_same_runs(tmp_path):
    _finish([*SWEEP, "--out", "ref.h5"], tmp_path)
    _, ref = io.read(str(tmp_path / "ref.h5"))
    cut = tmp_path / "cut.h5"
    rng = np.random.default_rng(7)
    kept = []
    for attempt in range(3):
        args = [*SWEEP, "--out", "cut.h5"] + (["--resume"] if cut.exists() else [])
        proc = _start(args, tmp_path)
        if attempt == 0:                           # the first kill falls inside the work, however
            deadline = time.time() + 300           # slow the machine is at starting up
            while time.time() < deadline and _completed(cut) == 0 and proc.poll() is None:
                time.sleep(0.05)
            _kill(proc, rng.uniform(0.0, 0.5))
        else:
            _kill(proc, rng.uniform(2.5, 5.0))
        kept.append(len(io.completed(str(cut))))
        _, runs = io.read(str(cut))               # reads, whatever the moment
        for gamma, rs in runs.items():
            for r in rs:
                same = next(x for x in ref[gamma] if x["seed"] == r["seed"])
                assert np.array_equal(r["com_m"], same["com_m"])
    assert 0 < kept[0] < sum(map(len, ref.values())), f"killed before or after the work ({kept})"
    _finish([*SWEEP, "--out", "cut.h5", "--resume"], tmp_path)
    _, runs = io.read(str(cut))
    assert sorted(runs) == sorted(ref)
    for gamma in ref:
        assert [r["seed"] for r in runs[gamma]] == [r["seed"] for r in ref[gamma]]
        for a, b in zip(runs[gamma], ref[gamma]):
            for key in ("com_m", "quat", "impact_t_s"):
                assert np.array_equal(a[key], b[key]), key


CALIBRATE = ["calibration", "run", "--out", "cal.json", "--aspect-ratios", "2,3", "--gammas", "2,3",
             "--seeds", "3", "--duration", "3", "--taus", "0.05,0.1,0.2,0.5", "--bootstrap", "50",
             "--workers", "2"]


def _rows(path):
    with open(path) as f:
        return json.load(f)["gammas"]


@pytest.mark.heavy
def test_calibration_killed_mid_bootstrap_leaves_no_file_and_reruns_to_the_same_table(tmp_path):
    """Killed 1 s into its fits, the calibration leaves no table, and its rerun gives the
    table that a run left alone makes of the same sweeps (a copy of them: the kills and
    resumes of the sweeps themselves are the 3D sweep's test above)."""
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    cut.mkdir()
    proc = _start(CALIBRATE, cut)
    sweeps = [cut / "cal.json.sweeps" / f"aspect_{a}.h5" for a in (2, 3)]
    deadline = time.time() + 300
    while time.time() < deadline and not all(_completed(p) == 6 for p in sweeps):
        assert proc.poll() is None, "the calibration ended before its sweeps were seen complete"
        time.sleep(0.1)
    time.sleep(1.0)                                # into the fits (bootstraps of 50: about 5 s)
    assert proc.poll() is None, "the fits ended before the kill: test not exercised"
    _kill(proc)
    assert not (cut / "cal.json").exists()
    ref.mkdir()
    shutil.copytree(cut / "cal.json.sweeps", ref / "cal.json.sweeps")
    _finish(CALIBRATE, ref)
    _finish(CALIBRATE, cut)
    assert _rows(cut / "cal.json") == _rows(ref / "cal.json")


@pytest.fixture()
def plan_file(tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(tiny_plan()))
    return path


def _claims(folder):
    with open(folder / "claims.json") as f:
        return [{k: c[k] for k in ("claim", "measured", "uncertainty", "holds")}
                for c in json.load(f)]


def _half_done(done, cut):
    """A copy of the finished tiny plan folder ``done`` without every second one of its small
    collective runs (their seeds' trajectories and measures), the claims, nulls and report:
    a plan part way through its collective runs."""
    shutil.copytree(done, cut)
    small = [r["name"] for r in tiny_plan()["collective"]["runs"] if "large" not in r["roles"]]
    for name in small[::2]:
        for path in [cut / "collective" / f"{name}.json", *(cut / "collective").glob(f"{name}_seed*")]:
            path.unlink()
    for name in ("claims.json", "nulls.json", "report.md"):
        (cut / name).unlink()
    return len(small[::2])


@pytest.mark.heavy
@pytest.mark.xdist_group("tiny_plan")
def test_reproduction_killed_mid_plan_reruns_to_the_same_claims(tmp_path, plan_file, tiny_reproduction):
    """Killed twice at random moments among its collective runs (within half a second after a
    seed's measure) and run again, the tiny plan ends with the claims of the run that was never
    interrupted (the session's, made in one process).  It starts half done (from that run's
    folder; the 3D sweep and the calibration, and their kills, are tested on their own above),
    so that the kills fall among the runs that remain."""
    assert _half_done(tiny_reproduction[0], tmp_path / "cut") >= 10
    args = ["reproduction", "--plan", str(plan_file), "--workers", "2", "--no-progress", "--out"]
    rng = np.random.default_rng(3)
    kills = 0
    for _ in range(2):
        before = _measured(tmp_path / "cut")
        proc = _start([*args, "cut"], tmp_path)
        deadline = time.time() + 300               # each kill falls among the runs, however
        while time.time() < deadline and _measured(tmp_path / "cut") == before and proc.poll() is None:
            time.sleep(0.02)                       # slow the machine is at starting up
        time.sleep(rng.uniform(0.0, 0.5))
        if proc.poll() is not None:
            break
        _kill(proc)
        kills += 1
    assert kills == 2, "the plan ended before two kills: test not exercised"
    _finish([*args, "cut"], tmp_path)
    assert _claims(tmp_path / "cut") == _claims(tiny_reproduction[0])


def _measured(folder):
    """Collective seeds measured so far in a plan's folder."""
    return len(list((folder / "collective").glob("*_seed*.json")))


def _completed(path):
    """Runs completed in a sweep file being written by another process; 0 while the file is
    missing or caught mid-write (a read of a live file is retried, not trusted)."""
    try:
        return len(io.completed(str(path)))
    except (OSError, KeyError, RuntimeError):      # HDF5's link iteration of a half-written group
        return 0


def test_a_file_whose_header_fails_is_not_left_behind(tmp_path, monkeypatch):
    """The header is written beside the file and renamed onto it: a run killed while writing it
    leaves no half-made file for the rerun to trip over."""
    from bouncing3d import io as bio

    def broken(_):
        raise RuntimeError("killed")
    monkeypatch.setattr(bio, "versions", lambda: broken(None))
    path = tmp_path / "s.h5"
    with pytest.raises(RuntimeError):
        bio.create(str(path), "sweep", {"kind": "sweep"})
    assert list(tmp_path.iterdir()) == []

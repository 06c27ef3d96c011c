"""The crowd in 3D (bouncing3d.experiments.crowd, rods-bounce collective): the world turn is a symmetry, the
headings do not lock onto the lab axes, rods never overlap or leave the container, a run killed
with SIGKILL resumes bit for bit, a lone rod drifts as in the sweeps, and the 2D analyses read
the file."""
import json
import math
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from bouncing3d.bullet import PlateWorld
from bouncing3d.experiments.collision import ROD_ROD_FRICTION
from bouncing3d.experiments.crowd import CrowdConfig, WorldTurns, initial_state, run_crowd, summary
from bouncing3d.geometry import rod_axis


def test_a_world_turn_changes_no_recorded_pose():
    config = CrowdConfig(gamma=3.0, n_rods=6, radius_d=5.0, duration_s=0.1, seed=3)
    state = initial_state(config)
    rod = config.rod
    geo = state["com"] + rod.com_offset_m * rod_axis(state["quat"])
    with PlateWorld(rod, list(zip(geo, state["quat"])), 3.0, 75.0, config.settings,
                    rod_rod_friction=ROD_ROD_FRICTION, container_radius_m=5.0 * rod.diameter_m) as world:
        turns = WorldTurns(world, np.random.default_rng(0), 0.0)
        for _ in range(400):
            world.step()
        def lab():
            poses = [world.com_pose(i) for i in range(6)]
            speeds = [world.velocity(i) for i in range(6)]
            return (turns.to_lab([p for p, _ in poses]), turns.quat_to_lab(np.array([q for _, q in poses])),
                    turns.to_lab([v for v, _ in speeds]))
        before = lab()
        for angle in (0.7, 2.9):
            world.turn_world(angle)
            turns.psi += angle
            for a, b in zip(before, lab()):
                np.testing.assert_allclose(b, a, atol=1e-12)
        # the turn moved the bodies in the engine's frame (else this test sees nothing)
        assert np.abs(world.com_pose(0)[0] - before[0][0]).max() > 1e-3


def test_a_crowd_stays_inside_without_overlaps_and_reads_as_a_2d_run(tmp_path):
    path = str(tmp_path / "crowd.h5")
    config = CrowdConfig(gamma=3.0, n_rods=12, radius_d=5.0, duration_s=0.4, seed=2, segment_s=0.2)
    run_crowd(path, config)
    with h5py.File(path) as f:
        com, quat = f["crowd3d/com_m"][:], f["crowd3d/quat"][:]
        pos = f["particles/rods/position/value"][:]
    rod = config.rod
    assert com.shape == (21, 12, 3)
    # every frame: the shapes (rebuilt at the recorded poses) overlap by less than 2 % of d
    for k in range(0, com.shape[0], 5):
        geo = com[k] + rod.com_offset_m * rod_axis(quat[k])
        with PlateWorld(rod, list(zip(geo, quat[k])), 0.0, 75.0, config.settings, rod_rod_friction=ROD_ROD_FRICTION,
                        container_radius_m=config.radius_d * rod.diameter_m) as world:
            gaps = [world.rod_gap_m(i, j, rod.length_m) for i in range(12) for j in range(i)]
        assert min(gaps) > -0.02 * rod.diameter_m
    h = 0.5 * (rod.aspect_ratio - 1.0)
    u = rod_axis(quat)[..., :2]
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    reach = np.maximum(np.linalg.norm(pos + h * u, axis=-1), np.linalg.norm(pos - h * u, axis=-1)) + 0.5
    assert reach.max() < config.radius_d + 0.05
    from reduced2d.cli import main
    assert main(["analyze", path, "--json", "--from-time", "2"]) == 0
    s = summary(path)
    assert s["frames"] == 21 and 0.0 <= s["standing_fraction"] <= 1.0


_KILLED = """
import sys
from bouncing3d.experiments.crowd import CrowdConfig, run_crowd
c = CrowdConfig(gamma=3.0, n_rods=6, radius_d=5.0, duration_s=0.3, seed=5, segment_s=0.02)
run_crowd(sys.argv[1], c, resume=len(sys.argv) > 2)
"""


def test_a_crowd_killed_and_resumed_is_bit_identical_to_one_not_interrupted(tmp_path):
    whole, cut = str(tmp_path / "whole.h5"), str(tmp_path / "cut.h5")
    subprocess.run([sys.executable, "-c", _KILLED, whole], check=True)
    proc = subprocess.Popen([sys.executable, "-c", _KILLED, cut])
    import pickle
    deadline, frames = time.time() + 120, 0
    while time.time() < deadline and proc.poll() is None and frames < 4:
        try:
            with open(cut + ".checkpoint", "rb") as fh:
                frames = pickle.load(fh)["frames"]
        except (OSError, EOFError, pickle.UnpicklingError):
            pass
        time.sleep(0.01)
    killed = proc.poll() is None
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    subprocess.run([sys.executable, "-c", _KILLED, cut, "resume"], check=True)
    with h5py.File(whole) as a, h5py.File(cut) as b:
        for name in ("crowd3d/com_m", "crowd3d/quat", "particles/rods/position/value", "particles/rods/angle/value"):
            assert np.array_equal(a[name][:], b[name][:]), name
    assert killed and 4 <= frames < 16, ("the run was not killed midway: the test proved nothing", frames)


def _heading_order(path):
    """|<exp(4 i theta)>| over the rods of a frame, averaged over the last third of the frames."""
    with h5py.File(path) as f:
        angle = f["particles/rods/angle/value"][:]
    m = np.abs(np.mean(np.exp(4j * angle), axis=1))
    return m[2 * len(m) // 3:].mean()


@pytest.mark.heavy
def test_headings_do_not_lock_onto_the_lab_axes(tmp_path):
    """|<exp(4 i theta)>| over 40 rods: about sqrt(pi / 4 N) = 0.14 for independent headings,
    near 1 for headings locked onto the lab axes or their diagonals, which Bullet's friction
    does without the world turns, and still does, all rods together, with turns 60 times a
    second."""
    base = dict(gamma=3.0, n_rods=40, radius_d=30.0, duration_s=1.0, seed=4)
    order = {}
    for rate in (2500.0, 60.0, 0.0):
        path = str(tmp_path / f"turns{rate:g}.h5")
        run_crowd(path, CrowdConfig(**base, turn_rate_hz=rate))
        order[rate] = _heading_order(path)
    assert order[2500.0] < 0.25, order
    assert order[0.0] > 0.6 and order[60.0] > 0.45, order


@pytest.mark.heavy
def test_a_lone_rod_in_the_crowd_world_drifts_and_turns_as_in_the_sweeps():
    from bouncing3d.run import RunConfig, simulate
    from bouncing3d.stats import drift_velocity, mean_sem, rotational_diffusion
    # eight seeds of 3 s: a seed spread with 7 degrees of freedom, not 3 (four seeds of 6 s put
    # the drifts 2.5 errors apart; sixteen of 6 s agree, z = 0.2 for the drift, -1.2 for D_r)
    seeds, duration = range(8), 3.0
    crowd = []
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        for s in seeds:
            path = os.path.join(tmp, f"lone{s}.h5")
            run_crowd(path, CrowdConfig(gamma=3.0, n_rods=1, radius_d=150.0, duration_s=duration, seed=s))
            with h5py.File(path) as f:
                t, com, q = f["crowd3d/t_s"][:], f["crowd3d/com_m"][:, 0], f["crowd3d/quat"][:, 0]
            crowd.append((drift_velocity(t, com, q)[0], rotational_diffusion(t, q)))
    sweep = [(drift_velocity(r.t_s, r.com_m, r.quat)[0], rotational_diffusion(r.t_s, r.quat))
             for r in simulate(RunConfig(gamma=3.0, duration_s=duration, seeds=tuple(seeds), frame_rate_hz=50.0))]
    for k, name in enumerate(("drift", "D_r")):
        (a, sa), (b, sb) = mean_sem([c[k] for c in crowd]), mean_sem([c[k] for c in sweep])
        assert abs(a - b) < 3 * math.hypot(sa, sb), (name, a, sa, b, sb)
    assert mean_sem([c[0] for c in crowd])[0] > 0.03          # it does drift (m/s)


@pytest.mark.heavy
def test_collective_compare_runs_the_2d_twin_from_the_same_start(tmp_path, capsys):
    from calibration.cli import main
    from rods_common.h5md import Trajectory
    path = str(tmp_path / "crowd.h5")
    run_crowd(path, CrowdConfig(gamma=2.0, n_rods=20, radius_d=8.0, duration_s=1.0, seed=1))
    keep = tmp_path / "twins"                    # made by the command
    assert main(["collective-compare", path, "--json", "--keep", str(keep)]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("wall_fraction", "Q", "centre_population", "mean_speed", "gather_time", "fluctuation_slope"):
        assert set(out[key]) == {"3d", "3d_err", "2d", "2d_err", "z"}
    assert out["wall_fraction"]["3d"] is not None and out["wall_fraction"]["2d"] is not None
    assert len(out["wall_fraction_against_time"]["3d"]) == 12
    with Trajectory(path) as a, Trajectory(str(keep / "twin_0.h5")) as b:
        np.testing.assert_allclose(b.values("position")[0], a.values("position")[0])
        np.testing.assert_allclose(b.values("angle")[0], a.values("angle")[0])
        assert b.config["calibration"]["gamma"] == 2.0 and b.frames == a.frames
    assert main(["collective-compare", str(tmp_path / "none.h5")]) == 2
    assert main(["collective-compare", path, "--keep", str(tmp_path / "no" / "twins")]) == 2

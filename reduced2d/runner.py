"""Start, resume and summarise runs written to disk (trajectory + exact checkpoint)."""
from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
from tqdm import tqdm
from rods_common.files import refuse_existing

from . import checkpoint, trajectory
from .params import ModelParams, ParameterError, RunParams
from .simulation import Simulation
from .state import initial_state


class Interrupted(RuntimeError):
    """The run stopped on SIGINT/SIGTERM after saving a checkpoint."""


class _StopFlag:
    """Turns SIGINT and SIGTERM into a flag checked between chunks of steps (in the main
    thread only: elsewhere, e.g. in a dask worker, signals stay with their owner)."""

    def __init__(self):
        self.signal = None
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._set) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def _set(self, signum, _frame):
        self.signal = signum

    def __exit__(self, *exc):
        for s, handler in self._old.items():
            signal.signal(s, handler)


def _execute(sim: Simulation, traj: trajectory.Trajectory, config, end_step, progress):
    """Run ``sim`` to ``end_step`` writing ``traj`` and its checkpoint; a signal saves the
    checkpoint and raises Interrupted."""
    run, path = sim.run, traj.path
    sim.attach(run.steps("output_interval", run.output_interval), trajectory.TrajectoryWriter(traj))
    ckpt = sim.attach(run.steps("checkpoint_interval", run.checkpoint_interval),
                      checkpoint.Checkpointer(checkpoint.path_for(path), config))
    start_step, t0 = sim.state.step, time.perf_counter()
    bar = tqdm(total=end_step - start_step, unit="step", disable=None if progress else True,
               desc=f"t_end={end_step * run.dt:g} t0")
    with _StopFlag() as stop:
        def on_chunk(n):
            bar.update(n)
            if stop.signal is not None:
                raise Interrupted(f"stopped by signal {stop.signal}")
        try:
            sim.run_to(end_step, on_chunk)
        except Interrupted:
            ckpt(sim)
            raise Interrupted(f"interrupted at t = {sim.time:g} t0 (step {sim.state.step}); "
                              f"continue with: rods-collective resume {path}") from None
        finally:
            bar.close()
    ckpt(sim)
    wall = time.perf_counter() - t0
    return summary(sim, traj, wall, sim.state.step - start_step)


def summary(sim, traj, elapsed_s, steps_done):
    """A short JSON-able account of a run."""
    s, model = sim.state, sim.model
    r = np.hypot(s.pos[:, 0], s.pos[:, 1])
    u = np.column_stack([np.cos(s.theta), np.sin(s.theta)])
    return {
        "file": traj.path, "n_rods": model.n_rods, "radius": model.radius,
        "aspect_ratio": model.aspect_ratio, "area_fraction": model.area_fraction,
        "time": sim.time, "step": s.step, "frames": traj.frames,
        "elapsed_s": elapsed_s,
        "rod_steps_per_s": model.n_rods * steps_done / elapsed_s if elapsed_s > 0 else None,
        "mean_speed": float(np.hypot(s.vel[:, 0], s.vel[:, 1]).mean()),
        "mean_axial_velocity": float(np.einsum("ij,ij->i", s.vel, u).mean()),
        "fraction_near_wall": float(np.mean(r > model.radius - model.aspect_ratio)),
    }


def start(model: ModelParams, run: RunParams, config: dict, path, overwrite=False, progress=True,
          placement=None):
    """A new run from a random initial state (or from ``placement``, see
    :func:`reduced2d.state.initial_state`), written to ``path`` (H5MD) and its checkpoint."""
    ckpt_path = checkpoint.path_for(path)
    if not overwrite:
        for p in (path, ckpt_path):
            refuse_existing(p)
    sim = Simulation(model, run, initial_state(model, run.seed, placement))
    end_step = run.steps("t_end", run.t_end)
    with trajectory.Trajectory.create(path, model.n_rods, config, run.dt) as traj:
        return _execute(sim, traj, config, end_step, progress)


def start_or_resume(model: ModelParams, run: RunParams, config: dict, path, progress=False):
    """Bring ``path`` to its t_end: resume it if it has a checkpoint, else start it afresh
    (replacing a partial file that never reached its first checkpoint)."""
    if os.path.exists(checkpoint.path_for(path)):
        return resume(path, progress=progress)
    return start(model, run, config, path, overwrite=True, progress=progress)


def resume(path, t_end=None, progress=True):
    """Continue the run of ``path`` from its last checkpoint up to its t_end (or ``t_end``).

    Frames written after the checkpoint are dropped and recomputed, so the finished file is
    identical to that of an uninterrupted run.
    """
    with trajectory.Trajectory(path) as traj:
        stored = traj.config
    ckpt_path = checkpoint.path_for(path)
    if not os.path.exists(ckpt_path):
        raise ParameterError(f"{path} has no checkpoint ({ckpt_path}); it cannot be resumed")
    sim = Simulation.from_checkpoint(ckpt_path)
    if sim.checkpoint_config != stored:
        raise ParameterError(f"checkpoint {ckpt_path} belongs to another run than {path}")
    if t_end is not None:
        sim = Simulation.from_checkpoint(ckpt_path, t_end)
        stored = sim.checkpoint_config
    with trajectory.Trajectory(path, "r+") as traj:
        traj.truncate(sim.checkpoint_frames)
        traj.config = stored
        return _execute(sim, traj, stored, sim.run.steps("t_end", sim.run.t_end), progress)

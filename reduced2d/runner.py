"""Start, resume and summarise runs written to disk (trajectory + exact checkpoint)."""
from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
from tqdm import tqdm

from . import checkpoint, trajectory
from .config import from_config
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


def _execute(sim: Simulation, f, config, path, end_step, progress):
    writer = trajectory.TrajectoryWriter(f)
    ckpt = checkpoint.Checkpointer(checkpoint.path_for(path), writer, config)
    run = sim.run
    reporters = [(run.steps("output_interval", run.output_interval), writer),
                 (run.steps("checkpoint_interval", run.checkpoint_interval), ckpt)]
    start_step, t0 = sim.state.step, time.perf_counter()
    bar = tqdm(total=end_step - start_step, unit="step", disable=None if progress else True,
               desc=f"t_end={end_step * run.dt:g} t0")
    with _StopFlag() as stop:
        def on_chunk(n):
            bar.update(n)
            if stop.signal is not None:
                raise Interrupted(f"stopped by signal {stop.signal}")
        try:
            sim.run_to(end_step, reporters, on_chunk)
        except Interrupted:
            ckpt(sim)
            raise Interrupted(f"interrupted at t = {sim.time:g} t0 (step {sim.state.step}); "
                              f"continue with: rods-collective resume {path}") from None
        finally:
            bar.close()
    ckpt(sim)
    wall = time.perf_counter() - t0
    return summary(sim, f, path, wall, sim.state.step - start_step)


def summary(sim, f, path, wall_seconds, steps_done):
    """A short JSON-able account of a run."""
    s, model = sim.state, sim.model
    r = np.hypot(s.pos[:, 0], s.pos[:, 1])
    u = np.column_stack([np.cos(s.theta), np.sin(s.theta)])
    return {
        "file": str(path), "n_rods": model.n_rods, "radius": model.radius,
        "aspect_ratio": model.aspect_ratio, "area_fraction": model.area_fraction,
        "time": sim.time, "step": s.step, "frames": trajectory.n_frames(f),
        "wall_seconds": wall_seconds,
        "rod_steps_per_s": model.n_rods * steps_done / wall_seconds if wall_seconds > 0 else None,
        "mean_speed": float(np.hypot(s.vel[:, 0], s.vel[:, 1]).mean()),
        "mean_axial_velocity": float(np.einsum("ij,ij->i", s.vel, u).mean()),
        "fraction_near_wall": float(np.mean(r > model.radius - model.aspect_ratio)),
    }


def start(model: ModelParams, run: RunParams, config: dict, path, overwrite=False, progress=True):
    """A new run from a random initial state, written to ``path`` (H5MD) and its checkpoint."""
    ckpt_path = checkpoint.path_for(path)
    if not overwrite:
        for p in (path, ckpt_path):
            if os.path.exists(p):
                raise FileExistsError(f"{p} exists; pass --overwrite to replace it")
    sim = Simulation(model, run, initial_state(model, run.seed))
    end_step = run.steps("t_end", run.t_end)
    with trajectory.create(path, model.n_rods, config, run.dt) as f:
        return _execute(sim, f, config, path, end_step, progress)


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
    with trajectory.open_ours(path, "r") as f:
        stored = json.loads(f["parameters"].attrs["config"])
    ckpt_path = checkpoint.path_for(path)
    if not os.path.exists(ckpt_path):
        raise ParameterError(f"{path} has no checkpoint ({ckpt_path}); it cannot be resumed")
    state, frames, ckpt_config = checkpoint.load(ckpt_path)
    if ckpt_config != stored:
        raise ParameterError(f"checkpoint {ckpt_path} belongs to another run than {path}")
    model, run = from_config(stored)
    if t_end is not None:
        run = RunParams(**{**stored["run"], "t_end": t_end})
        stored = {**stored, "run": run.to_dict()}
    end_step = run.steps("t_end", run.t_end)
    if end_step < state.step:
        raise ParameterError(f"t_end={run.t_end} is before the checkpoint at t = {state.step * run.dt:g}")
    sim = Simulation(model, run, state)
    with trajectory.open_ours(path, "r+") as f:
        trajectory.truncate(f, frames)
        f["parameters"].attrs["config"] = json.dumps(stored, sort_keys=True)
        return _execute(sim, f, stored, path, end_step, progress)

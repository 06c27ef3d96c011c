"""Exact checkpoints: the whole :class:`~reduced2d.state.State`, saved atomically.

Written to ``<path>.tmp``, flushed to disk and renamed into place, so a crash leaves either
the previous checkpoint or the new one, never a torn file.
"""
from __future__ import annotations

import json

import h5py
import numpy as np

from rods_common.files import atomic_path

from .params import ParameterError
from .state import State

ARRAYS = ("pos", "vel", "theta", "omega", "noise")


def path_for(trajectory_path):
    """Where the checkpoint of a trajectory lives."""
    return str(trajectory_path) + ".checkpoint"


def save(path, state: State, frames: int, config: dict):
    """The checkpoint file: the state's arrays, step, noise step and random generator, the
    number of trajectory frames that go with it and the run's configuration."""
    with atomic_path(path, ".tmp", fsync=True) as tmp, h5py.File(tmp, "w") as f:
        for name in ARRAYS:
            f.create_dataset(name, data=getattr(state, name))
        f.attrs["step"] = state.step
        f.attrs["noise_step"] = state.noise_step
        f.attrs["rng"] = state.rng_state_json()
        f.attrs["frames"] = frames
        f.attrs["config"] = json.dumps(config, sort_keys=True)


def load(path):
    """Returns ``(state, frames, config)`` from a checkpoint file (ParameterError if it is
    not one)."""
    try:
        return _load(path)
    except (OSError, KeyError, ValueError) as err:
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ParameterError(f"checkpoint {path} is not readable ({first}); "
                             f"start the run again with --overwrite") from None


def _load(path):
    with h5py.File(path, "r") as f:
        arrays = {name: np.array(f[name]) for name in ARRAYS}
        state = State(step=int(f.attrs["step"]), noise_step=int(f.attrs["noise_step"]),
                      rng=State.rng_from_json(f.attrs["rng"]), **arrays)
        return state, int(f.attrs["frames"]), json.loads(f.attrs["config"])


class Checkpointer:
    """Operation of a :class:`~reduced2d.simulation.Simulation` saving its exact checkpoint
    with ``config``; attached after the trajectory writer, so that the frame of the same step
    is on disk before the checkpoint that counts it."""

    def __init__(self, path, config):
        self.path, self.config = path, config
        self.last_step = -1

    def __call__(self, sim):
        if sim.state.step == self.last_step:
            return
        sim.save_checkpoint(self.path, self.config)
        self.last_step = sim.state.step

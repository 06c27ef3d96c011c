"""H5MD 1.1 trajectories of 2D runs: written frame by frame, readable after a crash.

Layout: ``h5md`` (version, creator, author), ``particles/rods/{position, velocity, angle,
angular_velocity}`` as time-dependent elements (``step``, ``time``, ``value``; the ``step`` and
``time`` datasets are shared by hard links), ``particles/rods/box`` (2D, no periodicity; the
container is the circle in ``parameters``), and ``parameters`` with the full configuration
(JSON), seed and versions. Datasets are chunked per frame. A frame's values are written and
flushed before its time and step, so a file killed mid-frame reads as the frames before it.
"""
from __future__ import annotations

import json
import os

import h5py
import numpy as np

from rods_common.versions import versions as common_versions

CREATOR = "polarrods"
SCHEMA_VERSION = 1
ELEMENTS = {"position": (2,), "velocity": (2,), "angle": (), "angular_velocity": ()}


class NotOurFileError(ValueError):
    """The file is not a trajectory written by this package."""


def versions():
    """Versions of the package and of the libraries that shape its numbers."""
    return common_versions("numpy", "numba", "h5py", python=True)


def create(path, n_rods, config: dict, dt: float):
    """Create a new trajectory file for ``n_rods`` rods; returns the open h5py.File."""
    f = h5py.File(path, "w")
    h5md = f.create_group("h5md")
    h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
    creator = h5md.create_group("creator")
    creator.attrs["name"] = CREATOR
    creator.attrs["version"] = versions()["polarrods"]
    author = h5md.create_group("author")
    author.attrs["name"] = config.get("author", "polarrods user")
    rods = f.create_group("particles/rods")
    box = rods.create_group("box")
    box.attrs["dimension"] = np.int32(2)
    box.attrs["boundary"] = np.array([b"none", b"none"])
    first = None
    for name, shape in ELEMENTS.items():
        g = rods.create_group(name)
        if first is None:
            g.create_dataset("step", (0,), maxshape=(None,), dtype=np.int64, chunks=(1024,))
            g.create_dataset("time", (0,), maxshape=(None,), dtype=np.float64, chunks=(1024,))
            first = g
        else:
            g["step"] = first["step"]
            g["time"] = first["time"]
        g.create_dataset("value", (0, n_rods) + shape, maxshape=(None, n_rods) + shape,
                         dtype=np.float64, chunks=(1, n_rods) + shape)
    params = f.create_group("parameters")
    params.attrs["config"] = json.dumps(config, sort_keys=True)
    params.attrs["seed"] = int(config["run"]["seed"])
    params.attrs["versions"] = json.dumps(versions(), sort_keys=True)
    params.attrs["schema_version"] = SCHEMA_VERSION
    params.attrs["dt"] = dt
    f.flush()
    return f


def open_ours(path, mode="r"):
    """Open a trajectory written by this package, or raise NotOurFileError.

    Read-only opens take no file lock, so a run's file can be read while it is written
    (each frame is flushed whole before the next is started); such a read can still catch
    the file mid-write and fail, and is then to be retried.
    """
    if not os.path.exists(path):
        raise NotOurFileError(f"{path} does not exist")
    try:
        f = h5py.File(path, mode, locking=False) if mode == "r" else h5py.File(path, mode)
    except OSError as err:
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise NotOurFileError(f"{path}: not an HDF5 file ({first})") from None
    try:
        name = f["h5md/creator"].attrs["name"]
        config = json.loads(f["parameters"].attrs["config"])
        _ = config["model"], f["particles/rods/position/step"]
        for element in ELEMENTS:
            _ = f[f"particles/rods/{element}/value"]
    except (KeyError, ValueError, TypeError):
        f.close()
        raise NotOurFileError(f"{path}: not a polarrods H5MD trajectory (or a damaged one)") from None
    if name != CREATOR:
        f.close()
        raise NotOurFileError(f"{path}: written by {name!r}, not by {CREATOR}")
    return f


def n_frames(f):
    """Frames written whole: a frame counts once its step is stored, which is written last,
    so a frame cut short by a kill is ignored here and overwritten on resume."""
    return f["particles/rods/position/step"].shape[0]


def truncate(f, frames):
    """Keep the first ``frames`` frames (used when a run resumes from a checkpoint)."""
    rods = f["particles/rods"]
    rods["position/step"].resize((frames,))
    rods["position/time"].resize((frames,))
    for name in ELEMENTS:
        rods[name]["value"].resize(frames, axis=0)
    f.flush()


class TrajectoryWriter:
    """Reporter appending a frame of the state; it skips steps already in the file."""

    def __init__(self, f):
        self.f = f
        steps = f["particles/rods/position/step"]
        self.last_step = int(steps[-1]) if steps.shape[0] else -1

    def __call__(self, sim):
        s = sim.state
        if s.step <= self.last_step:
            return
        rods = self.f["particles/rods"]
        k = n_frames(self.f)
        for name, data in (("position", s.pos), ("velocity", s.vel), ("angle", s.theta),
                           ("angular_velocity", s.omega)):
            ds = rods[name]["value"]
            ds.resize(k + 1, axis=0)
            ds[k] = data
        self.f.flush()                       # the values are on disk before the step names them
        rods["position/time"].resize((k + 1,))
        rods["position/time"][k] = s.step * sim.run.dt
        rods["position/step"].resize((k + 1,))
        rods["position/step"][k] = s.step
        self.f.flush()
        self.last_step = s.step


def read(path):
    """The whole trajectory as a dict of arrays: step, time (F,), position (F, N, 2),
    velocity (F, N, 2), angle (F, N), angular_velocity (F, N), and config (dict)."""
    with open_ours(path) as f:
        rods = f["particles/rods"]
        frames = n_frames(f)
        out = {"step": rods["position/step"][()], "time": rods["position/time"][:frames]}
        for name in ELEMENTS:
            out[name] = rods[name]["value"][:frames]
        out["config"] = json.loads(f["parameters"].attrs["config"])
    return out

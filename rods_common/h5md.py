"""H5MD 1.1 trajectories of rods in the plane: written frame by frame, readable after a crash.

The one layout of the 2D runs (reduced2d) and of the projected motion of the 3D crowd
(bouncing3d), so every analysis, figure, movie and export reads both.

Layout: ``h5md`` (version, creator, author), ``particles/rods/{position, velocity, angle,
angular_velocity}`` as time-dependent elements (``step``, ``time``, ``value``; the ``step`` and
``time`` datasets are shared by hard links), ``particles/rods/box`` (2D, no periodicity; the
container is the circle in ``parameters``), and ``parameters`` with the full configuration
(JSON), seed and versions. Datasets are chunked per frame. A frame's values are written and
flushed before its time and step, so a file killed mid-frame reads as the frames before it.
"""
from __future__ import annotations

import errno
import json
import os
import shutil

import h5py
import numpy as np

from rods_common.versions import versions as common_versions

CREATOR = "polarrods"
SCHEMA_VERSION = 1
ELEMENTS = {"position": (2,), "velocity": (2,), "angle": (), "angular_velocity": ()}
FREE_MARGIN = 4     # frames of room a frame is written with


class NotOurFileError(ValueError):
    """The file is not a trajectory written by this package."""


def versions():
    """Versions of the package and of the libraries that shape its numbers."""
    return common_versions("numpy", "numba", "h5py", python=True)


def _create_file(path, n_rods, config: dict, dt: float):
    """A new trajectory file for ``n_rods`` rods, open (h5py.File)."""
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


def _open_file(path, mode="r"):
    """Open a trajectory written by this package (h5py.File), or raise NotOurFileError.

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


class Trajectory:
    """A trajectory file of this package; the only code that knows its HDF5 layout.

    ``Trajectory(path)`` opens one to read (``mode="r+"`` to truncate or append),
    :meth:`create` makes a new one; either is a context manager that closes the file.
    Frames count once their step is stored, which is written last, so a frame cut short by a
    kill is ignored (and overwritten on resume).
    """

    def __init__(self, path, mode="r", _file=None):
        self.path = str(path)
        self.f = _file if _file is not None else _open_file(path, mode)
        self._datasets, self._rows = {}, {}

    def _dataset(self, name):
        """The h5py dataset ``particles/rods/<name>``, looked up once (a frame's write touches
        six of them)."""
        ds = self._datasets.get(name)
        if ds is None:
            ds = self._datasets[name] = self.f["particles/rods/" + name]
        return ds

    @classmethod
    def create(cls, path, n_rods, config: dict, dt: float) -> "Trajectory":
        """A new, empty trajectory for ``n_rods`` rods with this configuration and time step."""
        return cls(path, _file=_create_file(path, n_rods, config, dt))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.f.close()

    @property
    def config(self) -> dict:
        """The run's configuration ({"model", "run", ...})."""
        return json.loads(self.f["parameters"].attrs["config"])

    @config.setter
    def config(self, config: dict):
        self.f["parameters"].attrs["config"] = json.dumps(config, sort_keys=True)

    @property
    def model(self) -> dict:
        return self.config["model"]

    @property
    def seed(self) -> int:
        return int(self.f["parameters"].attrs["seed"])

    @property
    def versions(self) -> dict:
        return json.loads(self.f["parameters"].attrs["versions"])

    @property
    def frames(self) -> int:
        """Frames written whole."""
        return self._dataset("position/step").shape[0]

    @property
    def steps(self) -> np.ndarray:
        """Step of every frame (F,)."""
        return self.f["particles/rods/position/step"][:self.frames]

    @property
    def times(self) -> np.ndarray:
        """Time of every frame (F,), t0."""
        return self.f["particles/rods/position/time"][:self.frames]

    def values(self, element: str):
        """The h5py dataset of an element (one of ELEMENTS): frames along the first axis, read
        lazily by index (only its first :attr:`frames` rows are whole)."""
        return self.f[f"particles/rods/{element}/value"]

    def read(self) -> dict:
        """Every frame: step, time (F,), position (F, N, 2), velocity (F, N, 2), angle (F, N),
        angular_velocity (F, N), and config (dict)."""
        frames = self.frames
        out = {"step": self.steps, "time": self.times}
        for name in ELEMENTS:
            out[name] = self.values(name)[:frames]
        out["config"] = self.config
        return out

    def truncate(self, frames):
        """Keep the first ``frames`` frames (when a run resumes from a checkpoint)."""
        rods = self.f["particles/rods"]
        rods["position/step"].resize((frames,))
        rods["position/time"].resize((frames,))
        for name in ELEMENTS:
            rods[name]["value"].resize(frames, axis=0)
        self.f.flush()

    def append(self, step, time, arrays: dict):
        """Append one frame: ``arrays`` {element: values (N, ...)}; the values are flushed
        before the step and time that make the frame count.  OSError (ENOSPC) before anything
        is written when the disk has less room than FREE_MARGIN frames and 64 kB (HDF5 left to
        fail mid-write leaves the library unable even to close the file)."""
        rows = []
        for name, data in arrays.items():
            row = self._row(name + "/value")
            rows.append((row, np.array(data, dtype=row.dtype, order="C")))
        need = FREE_MARGIN * sum(data.nbytes for _, data in rows) + 65536
        if shutil.disk_usage(os.path.dirname(os.path.abspath(self.path))).free < need:
            raise OSError(errno.ENOSPC, f"no space left on the device for the next frame ({need} bytes); "
                                        "free some and resume", self.path)
        for row, data in rows:
            if data.shape != row.shape:
                raise ValueError(f"a row of {row.name} has shape {row.shape} (got {data.shape})")
        k = self.frames
        for row, data in rows:
            row.write(k, data)
        self.f.flush()                       # the values are on disk before the step names them
        for name, value in (("position/time", time), ("position/step", step)):
            row = self._row(name)
            row.write(k, np.array(value, dtype=row.dtype))
        self.f.flush()

    def _row(self, name):
        """The :class:`_Rows` writer of dataset ``particles/rods/<name>``, made once."""
        row = self._rows.get(name)
        if row is None:
            row = self._rows[name] = _Rows(self._dataset(name))
        return row


class _Rows:
    """Writes row k of a dataset that grows along its first axis, through HDF5's own calls
    (h5py's resize and indexing cost about five times as much; a frame writes six rows)."""

    def __init__(self, ds):
        self.id, self.name, self.shape, self.dtype = ds.id, ds.name, ds.shape[1:], ds.dtype
        self.memory = h5py.h5s.create_simple((1,) + self.shape)

    def write(self, k, data):
        """Grow the dataset to k + 1 rows and write ``data`` (C-ordered, of its dtype and
        row shape) as row k."""
        self.id.set_extent((k + 1,) + self.shape)
        space = self.id.get_space()
        space.select_hyperslab((k,) + (0,) * len(self.shape), (1,) + self.shape)
        self.id.write(self.memory, space, data)


def read(path):
    """The whole trajectory at ``path`` as :meth:`Trajectory.read` gives it."""
    with Trajectory(path) as t:
        return t.read()

"""HDF5 files of bouncing3d runs (one run or a whole sweep, same layout).

Layout (schema ``polarrods.bouncing3d`` version 1)::

    /                 attrs: schema, schema_version, kind, versions (JSON), created
    /config           attrs: config (JSON of the sweep or run configuration)
    /runs/<name>      one group per (gamma, seed); attrs gamma, seed,
                      heading0_rad, max_penetration_m, elapsed_s (the run's wall-clock
                      time; wall_s in files written before), complete
        t_s (F,)  com_m (F, 3)  quat (F, 4)            track, plate frame, SI
        impact_t_s, impact_phase_rad, impact_end, impact_flight_s (I,)
        liftoff_t_s (L,)
        wall_contact_t_s, wall_release_t_s (W,)       runs with a wall only
        pair_gap_m (F,)                                two colliding rods only
    /runs/<name> of a wall experiment (kind "wall") are named by angle and seed
                      and carry the attrs angle_deg, wall_distance_m as well; of a
                      collision experiment (kind "collision"), by angle, pair and
                      rod, with the attrs angle_deg, pair, rod

A group is marked complete only after all its datasets are written, and the
file is flushed after each group, so an interrupted sweep keeps every run
finished before the interruption; readers skip incomplete groups.
"""
from __future__ import annotations

import json
import os
import time

import h5py
import numpy as np

from rods_common.files import atomic_path, refuse_existing
from rods_common.versions import versions as common_versions

SCHEMA, SCHEMA_VERSION = "polarrods.bouncing3d", 1
DATASETS = ("t_s", "com_m", "quat", "impact_t_s", "impact_phase_rad", "impact_end",
            "impact_flight_s", "liftoff_t_s")
WALL_DATASETS = ("wall_contact_t_s", "wall_release_t_s")      # written when present
PAIR_DATASETS = ("pair_gap_m",)                # written when present


def versions() -> dict:
    """Versions of the package and the libraries behind a file's numbers."""
    return common_versions("pybullet", "mujoco", "numpy", "scipy", "h5py")


def run_name(gamma: float, seed: int) -> str:
    return f"gamma_{gamma:.4f}_seed_{seed}"


def create(path: str, kind: str, config: dict, overwrite: bool = False) -> None:
    """Create an empty file with the header; refuses to replace an existing
    file unless ``overwrite``."""
    refuse_existing(path, overwrite)
    with atomic_path(path) as tmp:          # a kill while the header is written leaves no file
        with h5py.File(tmp, "w") as f:
            f.attrs["schema"] = SCHEMA
            f.attrs["schema_version"] = SCHEMA_VERSION
            f.attrs["kind"] = kind
            f.attrs["versions"] = json.dumps(versions())
            f.attrs["created"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
            f.create_group("config").attrs["config"] = json.dumps(config)
            f.create_group("runs")


def _open_for_append(path: str, tries: int = 120, wait_s: float = 0.5):
    """Open for appending; retries while another process holds the HDF5 lock
    (someone reading the file while the sweep writes it)."""
    for k in range(tries):
        try:
            return h5py.File(path, "a")
        except (BlockingIOError, OSError) as e:
            if "lock" not in str(e).lower() or k == tries - 1:
                raise
            time.sleep(wait_s)


def append_run(path: str, gamma: float, result, name: str | None = None,
               attrs: dict | None = None) -> None:
    """Write one :class:`bouncing3d.run.RunResult` into the file and flush; ``name``
    (default :func:`run_name`) and extra ``attrs`` for runs keyed by more than Gamma."""
    with _open_for_append(path) as f:
        name = name or run_name(gamma, result.seed)
        if name in f["runs"]:
            del f["runs"][name]
        g = f["runs"].create_group(name)
        g.attrs.update(gamma=float(gamma), seed=int(result.seed),
                       heading0_rad=float(result.heading0_rad),
                       max_penetration_m=float(result.max_penetration_m),
                       elapsed_s=float(result.elapsed_s), complete=False, **(attrs or {}))
        present = [k for k in WALL_DATASETS + PAIR_DATASETS if getattr(result, k, None) is not None]
        for k in DATASETS + tuple(present):
            g.create_dataset(k, data=np.asarray(getattr(result, k)), compression="gzip"
                             if np.asarray(getattr(result, k)).size > 1000 else None)
        g.attrs["complete"] = True
        f.flush()


def _open_read(path: str):
    """The file open for reading; FileNotFoundError or ValueError naming it otherwise."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such file: {path}")
    if os.path.isdir(path):
        raise ValueError(f"{path} is a folder, not a bouncing3d file")
    try:
        return h5py.File(path, "r", locking=False)
    except OSError:
        raise ValueError(f"{path} is not an HDF5 file") from None


def check_resume(path: str, config: dict, free=("seeds",)) -> None:
    """ValueError unless the file at ``path`` holds runs of this configuration (same kind
    and base settings but for the keys ``free`` of the base), so a resume never mixes runs
    of different settings."""
    with _open_read(path) as f:
        if f.attrs.get("schema") != SCHEMA:
            raise ValueError(f"{path} is not a bouncing3d file; it cannot be resumed")
        stored = json.loads(f["config"].attrs["config"])
    if stored.get("kind") != config.get("kind"):
        raise ValueError(f"{path} is a {stored.get('kind')!r} file, not a {config.get('kind')!r} "
                         f"one; choose another --out")
    def base(c):
        return {k: v for k, v in json.loads(json.dumps(c.get("base") or {})).items() if k not in free}
    if base(stored) != base(config):
        raise ValueError(f"{path} holds runs of other settings (rod, engine, Gamma or duration); "
                         f"choose another --out, or --overwrite")


def completed(path: str) -> set:
    """Names of the complete run groups in a file (empty set if no file)."""
    if not os.path.exists(path):
        return set()
    with h5py.File(path, "r", locking=False) as f:
        # a group cut short by a kill may not even open: it is not complete
        return {n for n, g in f["runs"].items() if isinstance(g, h5py.Group) and g.attrs.get("complete", False)}


def read(path: str) -> tuple[dict, dict]:
    """(config dict, {gamma: [run dict, ...]}) of the complete runs in a file,
    seeds in increasing order."""
    with _open_read(path) as f:
        if f.attrs.get("schema") != SCHEMA:
            raise ValueError(f"{path} is not a bouncing3d file (schema {f.attrs.get('schema')!r})")
        config = json.loads(f["config"].attrs["config"])
        runs: dict = {}
        for name, g in f["runs"].items():
            if not (isinstance(g, h5py.Group) and g.attrs.get("complete", False)):
                continue
            r = {k: g[k][()] for k in DATASETS + WALL_DATASETS + PAIR_DATASETS if k in g}
            r.update({k: v for k, v in g.attrs.items() if k != "complete"})
            if "wall_s" in r:                        # files written before the name was changed
                r["elapsed_s"] = r.pop("wall_s")
            runs.setdefault(float(r["gamma"]), []).append(r)
    for v in runs.values():
        v.sort(key=lambda r: r["seed"])
    return config, runs

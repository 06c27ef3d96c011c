"""Export a trajectory to GSD (HOOMD's format), which OVITO, freud, AMEP and HOOMD read.

Each written frame is a 2D configuration (``configuration.dimensions = 2``) in a square box
(Lz = 0) of side 2 (2 R + l): tools that take the box as periodic never find an image
nearer than a rod of the container; lengths in rod diameters d, times in t0. Particles carry
``position`` (N, 3) with z = 0, ``orientation`` (N, 4) as the quaternion of a rotation by the
heading about z, ``velocity`` (N, 3), one type ``rod`` whose shape is a spherocylinder (a
thin rectangle of half-length (l - d)/2 rounded by d/2: OVITO rejects polygons of fewer than
3 vertices), and the angular velocity (rad/t0) as the logged quantity
``particles/angular_velocity``.
"""
from __future__ import annotations


import numpy as np

from rods_common.files import atomic_path, refuse_existing

from . import trajectory
from .params import ParameterError

#: half-width (d) of the rectangle that the rounding turns into a spherocylinder
THIN = 1e-3


def rod_shape(aspect_ratio: float) -> dict:
    """GSD ``type_shapes`` entry of a spherocylinder of diameter 1 and length ``aspect_ratio``."""
    half = max((aspect_ratio - 1.0) / 2.0, THIN)
    return {"type": "Polygon", "rounding_radius": 0.5,
            "vertices": [[-half, -THIN], [half, -THIN], [half, THIN], [-half, THIN]]}


def orientation_quaternions(theta):
    """Unit quaternions (N, 4) (w, x, y, z) of rotations by ``theta`` (N,) rad about z."""
    q = np.zeros((len(theta), 4))
    q[:, 0] = np.cos(0.5 * theta)
    q[:, 3] = np.sin(0.5 * theta)
    return q


def heading_from_quaternions(q):
    """Inverse of :func:`orientation_quaternions`: the heading (N,) in (-pi, pi]."""
    return 2.0 * np.arctan2(q[:, 3], q[:, 0])


def write_gsd(path, out, every: int = 1, overwrite: bool = False) -> int:
    """Write every ``every``-th frame of trajectory ``path`` to ``out`` (GSD); returns the
    number of frames written. The file appears only when complete."""
    import gsd.hoomd
    if every < 1:
        raise ParameterError(f"every must be >= 1 (got {every})")
    refuse_existing(out, overwrite)
    with trajectory.Trajectory(path) as traj, atomic_path(out) as tmp:
        model, steps = traj.model, traj.steps
        frames = range(0, traj.frames, every)
        if not frames:
            raise ParameterError(f"{path} has no frames")
        n, aspect = int(model["n_rods"]), float(model["aspect_ratio"])
        side = 2.0 * (2.0 * float(model["radius"]) + aspect)
        with gsd.hoomd.open(tmp, "w") as g:
            for k in frames:
                frame = gsd.hoomd.Frame()
                frame.configuration.step = int(steps[k])
                frame.configuration.dimensions = 2
                frame.configuration.box = [side, side, 0.0, 0.0, 0.0, 0.0]
                frame.particles.N = n
                frame.particles.types = ["rod"]
                frame.particles.typeid = np.zeros(n, dtype=np.uint32)
                frame.particles.type_shapes = [rod_shape(aspect)]
                frame.particles.diameter = np.ones(n, dtype=np.float32)
                frame.particles.position = np.zeros((n, 3), dtype=np.float32)
                frame.particles.position[:, :2] = traj.values("position")[k]
                frame.particles.velocity = np.zeros((n, 3), dtype=np.float32)
                frame.particles.velocity[:, :2] = traj.values("velocity")[k]
                frame.particles.orientation = orientation_quaternions(
                    traj.values("angle")[k]).astype(np.float32)
                frame.log["particles/angular_velocity"] = np.asarray(
                    traj.values("angular_velocity")[k], dtype=np.float32)
                g.append(frame)
    return len(frames)

"""Orientation of the 3D rod: quaternions (x, y, z, w) with the body z axis along the rod, its
axis in the world frame, its heading in the horizontal plane and the heights of its ends."""
from __future__ import annotations

import numpy as np


def quat_mul(a, b):
    """Hamilton product of (x,y,z,w) quaternions, shapes (..., 4)."""
    if len(a) == 4 and len(b) == 4 and np.ndim(a) == 1 and np.ndim(b) == 1:
        # one pair (the per-step code): the same products and sums, in plain floats
        ax, ay, az, aw = (float(v) for v in a)
        bx, by, bz, bw = (float(v) for v in b)
        return np.array([aw * bx + ax * bw + ay * bz - az * by,
                         aw * by - ax * bz + ay * bw + az * bx,
                         aw * bz + ax * by - ay * bx + az * bw,
                         aw * bw - ax * bx - ay * by - az * bz])
    ax, ay, az, aw = np.moveaxis(np.asarray(a, float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def heading_quaternion(heading_rad) -> np.ndarray:
    """Quaternion (x,y,z,w) turning the body z axis to the horizontal direction
    (cos h, sin h, 0): a quarter turn about y, then h about z.  ``heading_rad`` a number,
    or an array (...,) giving (..., 4)."""
    qy = np.array([0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)])
    half = np.asarray(heading_rad, float) / 2
    zero = np.zeros_like(half)
    return quat_mul(np.stack([zero, zero, np.sin(half), np.cos(half)], axis=-1), qy)


def rod_axis(quat) -> np.ndarray:
    """Body z axis in the world, shape (..., 3), from quaternions (..., 4)."""
    x, y, z, w = np.moveaxis(np.asarray(quat, float), -1, 0)
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1)


def horizontal_axis(quat) -> np.ndarray:
    """Unit horizontal projection of the rod axis, shape (F, 2)."""
    u = rod_axis(quat)[..., :2]
    return u / np.maximum(np.linalg.norm(u, axis=-1, keepdims=True), 1e-12)


def heading(quat) -> np.ndarray:
    """Unwrapped heading angle of the horizontal axis [rad], shape (F,)."""
    u = horizontal_axis(quat)
    return np.unwrap(np.arctan2(u[:, 1], u[:, 0]))


def end_heights(rod, com_m, quat):
    """Heights [m] above the plate of the lowest points of the light and of the heavy end,
    each (T,), from a plate-frame track com_m (T, 3) and quat (T, 4) of ``rod``."""
    u = rod_axis(quat)
    centre = com_m - u * rod.com_body_m()[2]
    sin_tilt = np.sqrt(np.clip(1 - u[:, 2] ** 2, 0, 1))
    ends = []
    for sign in (+1, -1):
        if rod.shape == "cylinder":
            zc = centre[:, 2] + sign * 0.5 * rod.length_m * u[:, 2]
            ends.append(zc - rod.radius_m * sin_tilt)
        else:
            zc = centre[:, 2] + sign * (0.5 * rod.length_m - rod.radius_m) * u[:, 2]
            ends.append(zc - rod.radius_m)
    return ends[0], ends[1]

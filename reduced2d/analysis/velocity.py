"""Coarse-grained velocity field (Fig. 4a-c): displacements over a lag tau averaged in square boxes.

The paper uses tau = 5 s and 2d x 2d boxes. Here tau is ``lag`` frames of ``frame_interval``
each, so velocities are in d per unit of ``frame_interval``. Boxes tile the square
[-n b/2, n b/2]^2 around the container centre (n = ceil(2R/b), b the box side), so the
centre is a box corner for even n. Fields are indexed [frame, i, j] at
(x_i, y_j) = center + (centres[i], centres[j]) ("ij" indexing); empty boxes are NaN.
"""
from dataclasses import dataclass

import numpy as np

from ._validation import (Computable, frames_of_points, matching_angles, matching_vectors, point,
                          positive, positive_int)


@dataclass(frozen=True)
class Displacements:
    """Velocities from displacements over ``lag`` frames, one row per start frame t.

    positions: (frames - lag, N, 2) midpoints (r(t) + r(t + lag)) / 2 in d; velocities:
    (frames - lag, N, 2) (r(t + lag) - r(t)) / (lag frame_interval); theta: (frames - lag, N)
    direction of u(t) + u(t + lag) in rad, or None if no angles were given.
    """

    positions: np.ndarray
    velocities: np.ndarray
    theta: np.ndarray | None


def displacement_velocities(positions, lag, frame_interval=1.0, theta=None):
    """Velocities over ``lag`` frames (integer >= 1, < frames) from positions (frames, N, 2) in d;
    ``frame_interval`` is the time between frames; theta (frames, N) rad is optional."""
    pos = frames_of_points(positions, "positions")
    lag = positive_int(lag, "lag")
    if lag >= len(pos):
        raise ValueError(f"lag must be smaller than the number of frames ({len(pos)}), got {lag}")
    dt = positive(frame_interval, "frame_interval")
    mid_theta = None
    if theta is not None:
        th = matching_angles(theta, pos.shape[:2])
        mid_theta = np.arctan2(np.sin(th[:-lag]) + np.sin(th[lag:]), np.cos(th[:-lag]) + np.cos(th[lag:]))
    return Displacements(0.5 * (pos[:-lag] + pos[lag:]), (pos[lag:] - pos[:-lag]) / (lag * dt), mid_theta)


def box_index(positions, box, n_boxes):
    """Where the rods at ``positions`` (frames, N, 2), relative to the grid's centre, fall in
    boxes of side ``box`` tiling [-n box/2, n box/2]^2: (mask (frames, N) of the rods inside,
    their flat box indices (frame, i, j) in row-major order, frames, n)."""
    frames = len(positions)
    cell = np.floor(positions / box + n_boxes / 2.0).astype(np.int64)
    inside = np.all((cell >= 0) & (cell < n_boxes), axis=2)
    f = np.broadcast_to(np.arange(frames)[:, None], inside.shape)[inside]
    cell = cell[inside]
    return inside, (f * n_boxes + cell[:, 0]) * n_boxes + cell[:, 1], frames, n_boxes


def box_means(positions, values, box, n_boxes, center, index=None):
    """Per-frame mean of ``values`` (frames, N, k) over rods in each box -> (mean (frames, n, n, k),
    counts (frames, n, n)); boxes of side ``box`` tile [-n box/2, n box/2]^2 around ``center``.
    ``index``: the :func:`box_index` of these positions and boxes, if already found."""
    inside, flat, frames, _ = box_index(positions - center, box, n_boxes) if index is None else index
    values = values[inside]
    size = frames * n_boxes * n_boxes
    counts = np.bincount(flat, minlength=size)
    sums = [np.bincount(flat, weights=values[:, k], minlength=size) for k in range(values.shape[-1])]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.stack(sums, axis=-1) / counts[:, None]
    shape = (frames, n_boxes, n_boxes)
    return mean.reshape(shape + (values.shape[-1],)), counts.reshape(shape)


def vorticity(field, box):
    """omega = dv_y/dx - dv_x/dy of ``field`` (frames, n, n, 2) on a grid of spacing ``box``, by
    central differences; NaN on the grid border and next to empty boxes. Shape (frames, n, n)."""
    omega = np.full(field.shape[:3], np.nan)
    omega[:, 1:-1, 1:-1] = ((field[:, 2:, 1:-1, 1] - field[:, :-2, 1:-1, 1])
                            - (field[:, 1:-1, 2:, 0] - field[:, 1:-1, :-2, 0])) / (2.0 * box)
    return omega


@dataclass(frozen=True)
class BoxVelocityFieldResult:
    """See :class:`BoxVelocityField` for the meaning and shapes of the fields."""

    centres: np.ndarray
    velocity: np.ndarray
    counts: np.ndarray
    orientation: np.ndarray | None
    vorticity: np.ndarray
    enstrophy: float


class BoxVelocityField(Computable):
    """Velocity field averaged in square boxes of side ``box`` (d; 2 in the paper), its vorticity
    and enstrophy; boxes with fewer than ``min_count`` rods are NaN."""

    def __init__(self, box=2.0, min_count=1):
        self.box = positive(box, "box")
        self.min_count = positive_int(min_count, "min_count")

    def compute(self, positions, velocities, radius, theta=None, center=(0.0, 0.0)):
        """positions (frames, N, 2) in d (e.g. :func:`displacement_velocities` midpoints);
        velocities of the same shape; radius R in d; theta (frames, N) rad, optional, gives the
        box mean orientation; center of the container in d."""
        pos = frames_of_points(positions, "positions")
        vel = matching_vectors(velocities, pos.shape, "velocities")
        n_boxes = int(np.ceil(2.0 * positive(radius, "radius") / self.box))
        center = point(center, "center")
        index = box_index(pos - center, self.box, n_boxes)
        field, counts = box_means(pos, vel, self.box, n_boxes, center, index)
        sparse = counts < self.min_count
        field[sparse] = np.nan
        orientation = None
        if theta is not None:
            th = matching_angles(theta, pos.shape[:2])
            orientation = box_means(pos, np.stack([np.cos(th), np.sin(th)], axis=-1), self.box, n_boxes,
                                    center, index)[0]
            orientation[sparse] = np.nan
        omega = vorticity(field, self.box)
        valid = np.isfinite(omega)
        enstrophy = float(0.5 * np.mean(omega[valid] ** 2)) if valid.any() else np.nan
        centres = (np.arange(n_boxes) + 0.5 - n_boxes / 2.0) * self.box
        self._result = BoxVelocityFieldResult(centres, field, counts, orientation, omega, enstrophy)
        return self

    centres = property(lambda self: self._get("centres"),
                       doc="Box-centre coordinates (n,) in d, relative to the container centre.")
    velocity = property(lambda self: self._get("velocity"),
                        doc="Box mean velocity (frames, n, n, 2); NaN in sparse boxes.")
    counts = property(lambda self: self._get("counts"), doc="Rods per box (frames, n, n).")
    orientation = property(lambda self: self._get("orientation"),
                           doc="Box vector mean of u = (cos theta, sin theta) (frames, n, n, 2), or None.")
    vorticity = property(lambda self: self._get("vorticity"),
                         doc="Vorticity (frames, n, n) per unit of frame_interval; NaN where undefined.")
    enstrophy = property(lambda self: self._get("enstrophy"),
                         doc="<omega^2>/2 over boxes with defined vorticity and frames (nan if none).")


#: Inner disk (in R) in which the box coherence is measured, as the paper's number counts.
COHERENCE_WITHIN = 0.7


def box_coherence(positions, velocities, radius, box=2.0, within=COHERENCE_WITHIN, min_count=2,
                  center=(0.0, 0.0)):
    """Mean over boxes of side ``box`` (d) centred within ``within`` R of the centre, holding at
    least ``min_count`` rods, and over frames, of |sum of v| / sum of |v| (dimensionless, 0 to
    1: 1 when the rods of a box move together, about 1/sqrt(n) for n independent ones).
    positions, velocities (frames, N, 2) as for :class:`BoxVelocityField`; nan if no box counts."""
    pos = frames_of_points(positions, "positions")
    vel = matching_vectors(velocities, pos.shape, "velocities")
    radius, box = positive(radius, "radius"), positive(box, "box")
    min_count = positive_int(min_count, "min_count")
    center = point(center, "center")
    n_boxes = int(np.ceil(2.0 * radius / box))
    index = box_index(pos - center, box, n_boxes)
    mean_v, counts = box_means(pos, vel, box, n_boxes, center, index)
    mean_speed = box_means(pos, np.linalg.norm(vel, axis=-1, keepdims=True), box, n_boxes, center, index)[0][..., 0]
    centres = (np.arange(n_boxes) + 0.5 - n_boxes / 2.0) * box
    inside = np.hypot(*np.meshgrid(centres, centres, indexing="ij")) < within * radius
    use = (counts >= min_count) & inside[None] & (mean_speed > 0)
    if not use.any():
        return float("nan")
    return float(np.mean(np.linalg.norm(mean_v[use], axis=-1) / mean_speed[use]))

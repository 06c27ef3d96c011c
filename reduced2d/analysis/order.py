"""Local orientational order Q = <cos 2 Theta> with the nearest neighbour (Fig. 3b,c).

Theta is the angle between the directors of a rod and of its nearest neighbour (nearest by
centre distance, no periodic images); the average runs over all rods and frames. Q = 1 for
parallel or antiparallel neighbours, 0 for independent headings, -1 for perpendicular ones.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ._validation import Computable, frames_of_points, matching_angles, positive


def nearest_neighbours(points):
    """Index (N,) of each point's nearest other point (by distance) in ``points`` (N, 2), N >= 2."""
    idx = cKDTree(points).query(points, k=2)[1]
    own = np.arange(len(points))
    return np.where(idx[:, 0] == own, idx[:, 1], idx[:, 0])


@dataclass(frozen=True)
class NearestNeighbourOrderResult:
    """``Q`` averaged over rods and frames and ``per_frame`` (frames,) averages over rods."""

    Q: float
    per_frame: np.ndarray


class NearestNeighbourOrder(Computable):
    """Q = <cos 2 (theta_i - theta_nn(i))> over rods i and frames."""

    def compute(self, positions, theta, inside=None):
        """positions (frames, N, 2) or (N, 2) in d with N >= 2; theta (frames, N) or (N,) in rad;
        ``inside`` (d, None: every rod): only rods whose centre is within this distance of the
        origin are averaged (their neighbours may be any rod); a frame without such a rod is nan."""
        pos = frames_of_points(positions, "positions")
        if pos.shape[1] < 2:
            raise ValueError(f"positions must hold at least 2 rods per frame, got {pos.shape[1]}")
        th = matching_angles(theta, pos.shape[:2])
        if inside is not None:
            inside = positive(inside, "inside")

        def frame_mean(p, t):
            values = np.cos(2.0 * (t - t[nearest_neighbours(p)]))
            if inside is not None:
                values = values[np.hypot(p[:, 0], p[:, 1]) < inside]
            return values.mean() if values.size else np.nan
        per_frame = np.array([frame_mean(p, t) for p, t in zip(pos, th)])
        self._result = NearestNeighbourOrderResult(float(np.nanmean(per_frame)) if np.isfinite(per_frame).any()
                                                   else float("nan"), per_frame)
        return self

    Q = property(lambda self: self._get("Q"), doc="<cos 2 Theta> over rods and frames.")
    per_frame = property(lambda self: self._get("per_frame"), doc="Q of each frame, shape (frames,).")

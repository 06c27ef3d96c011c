"""Random non-overlapping rods in a circular container, in plain numpy: the start of the 3D
crowd (bouncing3d) and, taken from its file, of the 2D runs compared with it.

Lengths in rod diameters d.  ``shape`` "capsule": a spherocylinder of diameter 1 about a core
segment of length A_r - 1 (the 2D model's rod); "cylinder": the footprint of a lying cylinder of
length A_r and diameter 1, an A_r x 1 rectangle (the 3D rod; it holds the capsule, so a start
of cylinders is a start of capsules too).  No part of a rod is outside the wall.
"""
from __future__ import annotations

import math

import numpy as np


def segment_distances(p, u, h, q, w, k):
    """Closest distances (M,) between the 2D segment p +- h u (one, p (2,), u (2,) unit) and the
    segments q +- k w (q, w (M, 2), half lengths h, k); exact: 0 where they cross, else the least
    of the four end-to-segment distances."""
    a0, a1 = p - h * u, p + h * u
    b0, b1 = q - k * w, q + k * w

    def point_to_segment(x, s0, s1):
        d = s1 - s0
        length2 = np.einsum("...i,...i", d, d)
        t = np.clip(np.einsum("...i,...i", x - s0, d) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
        return np.linalg.norm(x - (s0 + t[..., None] * d), axis=-1)

    def cross(a, b):
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    d1, d2 = cross(b1 - b0, a0 - b0), cross(b1 - b0, a1 - b0)
    d3, d4 = cross(a1 - a0, b0 - a0), cross(a1 - a0, b1 - a0)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    ends = np.minimum.reduce([point_to_segment(a0, b0, b1), point_to_segment(a1, b0, b1),
                              point_to_segment(b0, a0[None], a1[None]), point_to_segment(b1, a0[None], a1[None])])
    return np.where(crossing, 0.0, ends)


def rectangles_overlap(p, u, a, b, q, w, clearance=0.0):
    """Whether the rectangle of centre p (2,), long axis u (2,) unit, half sides a (along) and b
    (across) overlaps each of the same-sized rectangles q, w (M, 2), closer than ``clearance``
    (separating axes: two convex shapes are apart when their projections on one of the four
    side normals are)."""
    ux, uy = u[0], u[1]
    wx, wy, dx, dy = w[:, 0], w[:, 1], q[:, 0] - p[0], q[:, 1] - p[1]
    # the four axes: u, its normal n = (-uy, ux), w, its normal (-wy, wx)
    uw, nw = wx * ux + wy * uy, wx * -uy + wy * ux          # w . u, w . n
    along_d, across_d = dx * ux + dy * uy, dx * -uy + dy * ux
    apart = np.abs(along_d) >= a + (a * np.abs(uw) + b * np.abs(nw)) + clearance
    apart |= np.abs(across_d) >= b + (a * np.abs(nw) + b * np.abs(uw)) + clearance
    apart |= np.abs(wx * dx + wy * dy) >= (a * np.abs(uw) + b * np.abs(nw)) + a + clearance
    apart |= np.abs(-wy * dx + wx * dy) >= (a * np.abs(nw) + b * np.abs(uw)) + b + clearance
    return ~apart


def random_rods(n_rods: int, radius: float, aspect_ratio: float, rng: np.random.Generator,
                shape: str = "capsule", clearance: float = 0.0, max_tries: int = 200000):
    """Centres (N, 2) [d] and headings (N,) [rad] of ``n_rods`` rods of aspect ratio A_r and
    ``shape`` placed one by one at uniform random positions and headings inside the circle of
    ``radius`` [d], each kept only if it is at least ``clearance`` [d] from every rod placed
    before (random sequential addition). Raises ValueError when ``max_tries`` draws do not
    place them all."""
    if shape not in ("capsule", "cylinder"):
        raise ValueError(f"shape must be 'capsule' or 'cylinder', got {shape!r}")
    h = 0.5 * (aspect_ratio - 1.0)
    reach = radius - (0.5 + h if shape == "capsule" else math.hypot(0.5 * aspect_ratio, 0.5)) - clearance
    if reach <= 0:
        raise ValueError(f"radius {radius:g} d holds no rod of aspect ratio {aspect_ratio:g}")
    pos, theta = np.empty((n_rods, 2)), np.empty(n_rods)
    placed = 0
    for _ in range(max_tries):
        if placed == n_rods:
            break
        r, phi, th = reach * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi), rng.uniform(-np.pi, np.pi)
        p = np.array([r * np.cos(phi), r * np.sin(phi)])
        u = np.array([np.cos(th), np.sin(th)])
        if placed:
            near = np.flatnonzero(np.sum((pos[:placed] - p) ** 2, axis=1) < (aspect_ratio + 1.0 + clearance) ** 2)
            if near.size:
                w = np.stack([np.cos(theta[near]), np.sin(theta[near])], axis=1)
                if shape == "capsule":
                    if np.any(segment_distances(p, u, h, pos[near], w, h) < 1.0 + clearance):
                        continue
                elif np.any(rectangles_overlap(p, u, 0.5 * aspect_ratio, 0.5, pos[near], w, clearance)):
                    continue
        pos[placed], theta[placed] = p, th
        placed += 1
    if placed < n_rods:
        raise ValueError(f"only {placed} of {n_rods} rods of aspect ratio {aspect_ratio:g} fit in radius "
                         f"{radius:g} d after {max_tries} draws: lower the number of rods")
    return pos, theta

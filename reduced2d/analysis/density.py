"""Radial profile of the projected rod area fraction rho(r/R) and a wall-aggregation number (Fig. 2c,d).

Each rod is a 2D spherocylinder of diameter 1 and total length A_r (lengths in units of d), with
area (A_r - 1) + pi/4. Two projections are offered:

``method="exact"`` (default)
    the area of each rod inside each annulus, from a fixed set of equal-area sample points
    covering the rod (the cell centres of a square grid of spacing ``resolution`` that fall
    inside the spherocylinder, weighted so they sum to the exact rod area). Correct near the
    wall and at annulus edges up to the grid spacing.
``method="centre"``
    the rod's whole area assigned at its centre (cheaper, biased within ~A_r/2 of the wall).

Area that falls outside the outermost edge (e.g. a cap beyond the wall) is not counted.
"""
from dataclasses import dataclass

import numpy as np

from ..shape import rod_area  # noqa: F401  (re-exported)
from ._validation import (Computable, frames_of_points, increasing_edges, matching_angles,
                          point, positive)

METHODS = ("exact", "centre")
_POINTS_PER_CHUNK = 2_000_000


def rod_sample_points(aspect_ratio, resolution):
    """Body-frame sample points (M, 2) covering the rod (axis along x, units d) and the area
    each stands for (d^2; M times it is ``rod_area(aspect_ratio)``); ``resolution`` is the grid
    spacing in d."""
    half_core = (aspect_ratio - 1.0) / 2.0
    nx = int(np.ceil(aspect_ratio / resolution))
    ny = int(np.ceil(1.0 / resolution))
    x = (np.arange(nx) + 0.5) * (aspect_ratio / nx) - aspect_ratio / 2.0
    y = (np.arange(ny) + 0.5) / ny - 0.5
    gx, gy = np.meshgrid(x, y, indexing="ij")
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    along = np.clip(pts[:, 0], -half_core, half_core)
    inside = (pts[:, 0] - along) ** 2 + pts[:, 1] ** 2 <= 0.25
    pts = pts[inside]
    return pts, rod_area(aspect_ratio) / len(pts)


def _check_method(method):
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    return method


def _check_rods(positions, theta, radius, aspect_ratio, method, center):
    pos = frames_of_points(positions, "positions")
    if theta is not None:
        theta = matching_angles(theta, pos.shape[:2])
    elif method == "exact":
        raise ValueError("theta is required for method='exact' (shape (frames, N) or (N,))")
    return (pos, theta, positive(radius, "radius"), positive(aspect_ratio, "aspect_ratio", minimum=1.0),
            point(center, "center"))


def _annulus_counts(r2, edges2):
    """Number of squared radii ``r2`` in each half-open annulus [edges2[k], edges2[k + 1])."""
    k = np.searchsorted(edges2, r2.ravel(), side="right") - 1
    return np.bincount(k[(k >= 0) & (k < len(edges2) - 1)], minlength=len(edges2) - 1)


def annulus_areas(positions, theta, edges, aspect_ratio, method="exact", resolution=0.1,
                  center=(0.0, 0.0)):
    """Rod area (units d^2) in each annulus edges[k] <= r < edges[k + 1] (radii in d), summed over frames.

    positions: (frames, N, 2) checked float array; theta: (frames, N) or None for ``"centre"``.
    Returns an array of shape (len(edges) - 1,).
    """
    edges2 = np.asarray(edges, dtype=float) ** 2
    rods = positions.reshape(-1, 2) - center
    if method == "centre":
        return _annulus_counts(np.sum(rods ** 2, axis=1), edges2) * rod_area(aspect_ratio)
    body, weight = rod_sample_points(aspect_ratio, resolution)
    body2 = np.sum(body ** 2, axis=1)
    angles = theta.reshape(-1)
    total = np.zeros(len(edges2) - 1)
    chunk = max(1, _POINTS_PER_CHUNK // len(body))
    for start in range(0, len(rods), chunk):
        x, y = rods[start:start + chunk].T
        c, s = np.cos(angles[start:start + chunk]), np.sin(angles[start:start + chunk])
        # with u = (c, s), n = (-s, c): |r + b_x u + b_y n|^2 = |r|^2 + |b|^2 + 2 (b_x r.u + b_y r.n)
        along, across = x * c + y * s, y * c - x * s
        r2 = (x * x + y * y)[:, None] + body2 + 2.0 * (along[:, None] * body[:, 0] + across[:, None] * body[:, 1])
        total += _annulus_counts(r2, edges2) * weight
    return total


@dataclass(frozen=True)
class RadialDensityResult:
    """rho(r/R): ``edges`` and ``centres`` in units of R, ``rho`` the area fraction per annulus."""

    edges: np.ndarray
    centres: np.ndarray
    rho: np.ndarray


class RadialDensity(Computable):
    """Time-averaged projected rod area fraction in annuli of the container.

    edges: annulus edges in units of R (strictly increasing, >= 0), default 20 equal annuli on
    [0, 1]; method: ``"exact"`` or ``"centre"`` (module docstring); resolution: sample-grid
    spacing in d for ``"exact"``.
    """

    def __init__(self, edges=None, method="exact", resolution=0.1):
        self._edges = increasing_edges(np.linspace(0.0, 1.0, 21) if edges is None else edges,
                                      "edges", 0.0, np.inf)
        self.method = _check_method(method)
        self.resolution = positive(resolution, "resolution")

    def compute(self, positions, theta, radius, aspect_ratio, center=(0.0, 0.0)):
        """positions (frames, N, 2) or (N, 2) in d; theta (frames, N) rad (None allowed for
        ``"centre"``); radius R of the container in d; aspect_ratio A_r = l/d >= 1; center in d."""
        pos, theta, radius, aspect_ratio, center = _check_rods(positions, theta, radius,
                                                               aspect_ratio, self.method, center)
        r_edges = self._edges * radius
        areas = annulus_areas(pos, theta, r_edges, aspect_ratio, self.method, self.resolution, center)
        rho = areas / (len(pos) * np.pi * np.diff(r_edges ** 2))
        self._result = RadialDensityResult(self._edges, 0.5 * (self._edges[1:] + self._edges[:-1]),
                                           rho)
        return self

    edges = property(lambda self: self._get("edges"), doc="Annulus edges in units of R.")
    centres = property(lambda self: self._get("centres"), doc="Annulus mid-radii in units of R.")
    rho = property(lambda self: self._get("rho"), doc="Area fraction in each annulus (dimensionless).")


@dataclass(frozen=True)
class WallAggregationResult:
    """``ratio`` = ``rho_wall`` / ``rho_centre`` (inf if the centre region is empty);
    ``block_ratios`` the ratio per block of frames (None unless blocks were given)."""

    rho_wall: float
    rho_centre: float
    ratio: float
    block_ratios: np.ndarray | None


class WallAggregation(Computable):
    """Area fraction in the outer annulus [R - wall_width, R] over that in the disk r < inner * R.

    wall_width in d (default: one rod length A_r); inner in units of R; ratio ~1 for a uniform
    distribution, >> 1 when rods aggregate at the wall.
    """

    def __init__(self, wall_width=None, inner=0.5, method="exact", resolution=0.1):
        self.wall_width = None if wall_width is None else positive(wall_width, "wall_width")
        self.inner = positive(inner, "inner")
        self.method = _check_method(method)
        self.resolution = positive(resolution, "resolution")

    def compute(self, positions, theta, radius, aspect_ratio, center=(0.0, 0.0), blocks=None):
        """Arguments as for :meth:`RadialDensity.compute`. With ``blocks`` (a list of frame index
        arrays) the ratio of each block is kept as :attr:`block_ratios` (each frame's areas are
        computed once; the blocks should cover the frames)."""
        pos, theta, radius, aspect_ratio, center = _check_rods(positions, theta, radius,
                                                               aspect_ratio, self.method, center)
        width = aspect_ratio if self.wall_width is None else self.wall_width
        r_in, r_wall = self.inner * radius, radius - width
        if not r_in <= r_wall:
            raise ValueError(f"inner * radius ({r_in}) must not exceed radius - wall_width ({r_wall})")
        edges = np.array([0.0, r_in, r_wall, radius]) if r_in < r_wall else np.array([0.0, r_in, radius])
        parts = [np.arange(len(pos))] if blocks is None else list(blocks)
        areas = [annulus_areas(pos[b], theta[b], edges, aspect_ratio, self.method, self.resolution, center)
                 for b in parts]

        def densities(area, frames):
            rho_centre = area[0] / (frames * np.pi * r_in ** 2)
            rho_wall = area[-1] / (frames * np.pi * (radius ** 2 - r_wall ** 2))
            with np.errstate(divide="ignore", invalid="ignore"):
                return float(rho_wall), float(rho_centre), float(np.divide(rho_wall, rho_centre))
        whole = densities(np.sum(areas, axis=0), sum(len(b) for b in parts))
        ratios = None if blocks is None else np.array([densities(a, len(b))[2] for a, b in zip(areas, parts)])
        self._result = WallAggregationResult(*whole, ratios)
        return self

    rho_wall = property(lambda self: self._get("rho_wall"), doc="Area fraction in the wall annulus.")
    rho_centre = property(lambda self: self._get("rho_centre"), doc="Area fraction for r < inner R.")
    ratio = property(lambda self: self._get("ratio"), doc="rho_wall / rho_centre (dimensionless).")
    block_ratios = property(lambda self: self._get("block_ratios"),
                            doc="rho_wall / rho_centre per block of frames, or None.")


@dataclass(frozen=True)
class WallFractionResult:
    """``per_frame`` (frames,) fraction of rods at the wall, its mean ``fraction`` and
    ``at_wall`` (frames, N) which rods are."""

    per_frame: np.ndarray
    fraction: float
    at_wall: np.ndarray


class WallFraction(Computable):
    """Fraction of the rods that reach within ``band`` (d, default 1) of the wall: a rod counts
    when the farthest point of its outline (an axis end plus d/2) is at r >= R - band.

    Bounded (0 to 1) where the wall/centre ratio diverges as the centre empties, and the same
    band for every aspect ratio, so rods of different lengths compare at equal area fraction.
    """

    def __init__(self, band=1.0):
        self.band = positive(band, "band")

    def compute(self, positions, theta, radius, aspect_ratio, center=(0.0, 0.0)):
        """Arguments as for :meth:`RadialDensity.compute` (theta required)."""
        pos, theta, radius, aspect_ratio, center = _check_rods(positions, theta, radius, aspect_ratio,
                                                               "exact", center)
        half = 0.5 * (aspect_ratio - 1.0) * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        rel = pos - center
        reach = np.maximum(np.linalg.norm(rel + half, axis=-1), np.linalg.norm(rel - half, axis=-1)) + 0.5
        at_wall = reach >= radius - self.band
        per_frame = np.mean(at_wall, axis=1)
        self._result = WallFractionResult(per_frame, float(per_frame.mean()), at_wall)
        return self

    per_frame = property(lambda self: self._get("per_frame"), doc="Fraction at the wall per frame (frames,).")
    fraction = property(lambda self: self._get("fraction"), doc="Mean fraction at the wall (0 to 1).")
    at_wall = property(lambda self: self._get("at_wall"), doc="Whether each rod is at the wall (frames, N).")

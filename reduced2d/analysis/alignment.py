"""Distribution of the angle between box velocity and box mean orientation (Fig. 4e).

The box mean orientation is polar: the vector mean of the rods' u = (cos theta, sin theta),
which point to the light end. The signed angle phi from that mean to the box velocity lies in
(-pi, pi]; a peak at 0 means rods move along their axes toward the light end, a peak at +-pi
toward the heavy end. Boxes whose velocity or mean orientation vanishes are left out.
"""
from dataclasses import dataclass

import numpy as np

from ._validation import Computable, positive_int
from .velocity import BoxVelocityField


def signed_angle(a, b):
    """Angle (rad, in (-pi, pi]) from vectors a (..., 2) to vectors b (..., 2)."""
    phi = np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], np.einsum("...i,...i", a, b))
    return np.where(phi <= -np.pi, phi + 2.0 * np.pi, phi)


@dataclass(frozen=True)
class VelocityOrientationAngleResult:
    """``angles`` of all used boxes and frames (rad), histogram ``edges`` and ``centres`` on
    [-pi, pi], ``pdf`` (per rad, integrates to 1), ``mean_cos`` = <cos phi>, ``peak`` (the
    centre of the most populated bin, rad)."""

    angles: np.ndarray
    edges: np.ndarray
    centres: np.ndarray
    pdf: np.ndarray
    mean_cos: float
    peak: float


class VelocityOrientationAngle(Computable):
    """PDF of phi in ``bins`` equal bins on (-pi, pi] (odd by default, so one bin is centred on
    0), from boxes of side ``box`` (d) holding at least ``min_count`` rods."""

    def __init__(self, box=2.0, min_count=1, bins=35):
        self._field = BoxVelocityField(box, min_count)
        self.bins = positive_int(bins, "bins", minimum=2)

    def compute(self, positions, velocities, theta, radius, center=(0.0, 0.0)):
        """positions (frames, N, 2) in d, velocities of the same shape, theta (frames, N) rad,
        radius R in d; as :meth:`BoxVelocityField.compute` (see :func:`displacement_velocities`)."""
        if theta is None:
            raise ValueError("theta is required (shape (frames, N) or (N,), radians)")
        field = self._field.compute(positions, velocities, radius, theta, center)
        v, m = field.velocity.reshape(-1, 2), field.orientation.reshape(-1, 2)
        use = np.all(np.isfinite(v), axis=1) & np.any(v != 0, axis=1) & np.any(m != 0, axis=1)
        phi = signed_angle(m[use], v[use])
        edges = np.linspace(-np.pi, np.pi, self.bins + 1)
        pdf = np.histogram(phi, bins=edges, density=True)[0] if phi.size else np.full(self.bins, np.nan)
        centres = 0.5 * (edges[1:] + edges[:-1])
        mean_cos = float(np.mean(np.cos(phi))) if phi.size else np.nan
        peak = float(centres[np.argmax(pdf)]) if phi.size else np.nan
        self._result = VelocityOrientationAngleResult(phi, edges, centres, pdf, mean_cos, peak)
        return self

    angles = property(lambda self: self._get("angles"), doc="phi of every used box and frame (rad).")
    edges = property(lambda self: self._get("edges"), doc="Histogram bin edges (rad).")
    centres = property(lambda self: self._get("centres"), doc="Histogram bin centres (rad).")
    pdf = property(lambda self: self._get("pdf"), doc="Probability density of phi (1/rad).")
    mean_cos = property(lambda self: self._get("mean_cos"), doc="<cos phi>: 1 along u, -1 against.")
    peak = property(lambda self: self._get("peak"), doc="Bin centre (rad) of the maximum of the pdf.")

"""Spatial velocity correlation C(r) = <v1 . v2> / <|v1| |v2|> over rod pairs at separation r (Fig. 4d).

Sums run over all pairs i < j of the same frame whose centre separation falls in a bin, and over
frames; C = 1 for a uniform flow and ~0 for independent velocities. The decay length is the
first separation at which C falls below 1/e, linearly interpolated between bin centres and
starting from C(0) = 1 (a rod's velocity with itself); nan if C never falls below 1/e.

Rods closer than one diameter overlap, so in a packing of rods the bins below r = d hold
only the few pairs caught in a hard collision, and C there says little about the flow. The
contact decay length therefore starts from the first bin centred at or beyond a contact
separation (default 1 d) and is the first separation at which C falls below 1/e of its
value there.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ._validation import Computable, frames_of_points, increasing_edges, matching_vectors


def pair_sums(positions, velocities, edges):
    """Per-bin sums over pairs i < j within a frame: (sum v_i . v_j, sum |v_i| |v_j|, pair count),
    each of shape (len(edges) - 1,); positions, velocities (frames, N, 2), edges (d)."""
    n_bins = len(edges) - 1
    unit = np.array_equal(edges, np.arange(n_bins + 1))     # bins [k, k + 1): the bin is floor(r)
    dot, mag, count = np.zeros(n_bins), np.zeros(n_bins), np.zeros(n_bins, dtype=np.int64)
    for p, v in zip(positions, velocities):
        pairs = cKDTree(p).query_pairs(edges[-1], output_type="ndarray")
        i, j = pairs[:, 0], pairs[:, 1]
        x, y = p[:, 0], p[:, 1]
        r = np.hypot(x[i] - x[j], y[i] - y[j])
        k = np.floor(r) if unit else np.searchsorted(edges, r, side="right") - 1
        ok = (k >= 0) & (k < n_bins)
        i, j, k = i[ok], j[ok], k[ok].astype(np.int64)
        speed = np.hypot(v[:, 0], v[:, 1])
        dot += np.bincount(k, weights=np.einsum("ij,ij->i", v[i], v[j]), minlength=n_bins)
        mag += np.bincount(k, weights=speed[i] * speed[j], minlength=n_bins)
        count += np.bincount(k, minlength=n_bins)
    return dot, mag, count


def decay_length(r, c, level=np.exp(-1.0)):
    """First r at which c(r) falls below ``level``, interpolated from (0, 1) through the finite
    points (r, c); nan if it never does."""
    ok = np.isfinite(c)
    return _first_crossing(np.concatenate([[0.0], r[ok]]), np.concatenate([[1.0], c[ok]]), level)


def contact_decay_length(r, c, contact=1.0):
    """First r at which c(r) falls below c(r_c)/e, r_c the first finite point with r >= ``contact``,
    interpolated linearly from r_c on; nan if it never does or c(r_c) <= 0."""
    ok = np.isfinite(c) & (r >= contact)
    r, c = r[ok], c[ok]
    if r.size == 0 or c[0] <= 0:
        return np.nan
    return _first_crossing(r, c, c[0] * np.exp(-1.0))


def _first_crossing(r, c, level):
    """Linear interpolation of the first r with c < level (c[0] >= level); nan if none."""
    below = np.nonzero(c < level)[0]
    if below.size == 0:
        return np.nan
    k = below[0]
    return float(r[k - 1] + (level - c[k - 1]) * (r[k] - r[k - 1]) / (c[k] - c[k - 1]))


@dataclass(frozen=True)
class VelocityCorrelationResult:
    """Bin ``edges`` and ``centres`` (d), ``C`` per bin (nan if no pair or zero speeds), ``pairs``
    per bin, the 1/e ``decay_length`` (d) and the ``contact_decay_length`` (d)."""

    edges: np.ndarray
    centres: np.ndarray
    C: np.ndarray
    pairs: np.ndarray
    decay_length: float
    contact_decay_length: float


class VelocityCorrelation(Computable):
    """C(r) in separation bins ``edges`` (d, strictly increasing, >= 0; default 1 d bins to 20 d);
    ``contact`` (d, >= 0) is where the contact decay length starts (default the rod diameter)."""

    def __init__(self, edges=None, contact=1.0):
        self._edges = increasing_edges(np.arange(0.0, 21.0) if edges is None else edges, "edges",
                                       0.0, np.inf)
        if not np.isfinite(contact) or contact < 0:
            raise ValueError(f"contact must be a finite separation >= 0 (got {contact})")
        self._contact = float(contact)

    def compute(self, positions, velocities):
        """positions (frames, N, 2) or (N, 2) in d; velocities of the same shape (any unit)."""
        pos = frames_of_points(positions, "positions")
        vel = matching_vectors(velocities, pos.shape, "velocities")
        dot, mag, count = pair_sums(pos, vel, self._edges)
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.where(mag > 0, dot / mag, np.nan)
        centres = 0.5 * (self._edges[1:] + self._edges[:-1])
        self._result = VelocityCorrelationResult(self._edges, centres, c, count, decay_length(centres, c),
                                                 contact_decay_length(centres, c, self._contact))
        return self

    edges = property(lambda self: self._get("edges"), doc="Separation bin edges in d.")
    centres = property(lambda self: self._get("centres"), doc="Separation bin centres in d.")
    C = property(lambda self: self._get("C"), doc="C(r) per bin (dimensionless, nan if undefined).")
    pairs = property(lambda self: self._get("pairs"), doc="Number of rod pairs per bin.")
    decay_length = property(lambda self: self._get("decay_length"),
                            doc="First r (d) with C(r) < 1/e, nan if none.")
    contact_decay_length = property(lambda self: self._get("contact_decay_length"),
                                    doc="First r (d) with C(r) < C(r_c)/e beyond contact, nan if none.")

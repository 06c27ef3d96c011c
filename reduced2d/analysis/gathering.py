"""How rods gather at the wall and leave it: the time to gather, escapes back to the middle,
and the flatness of rho(r/R).

Arrays as elsewhere in :mod:`reduced2d.analysis` (positions (F, N, 2) in d, theta (F, N) rad,
times (F,) in t0, the container's radius R in d).
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d


#: "back into the middle of the container": a rod's centre inside this fraction of R.
ESCAPE_INNER = 0.5
#: Equal-area annuli of r < R - l over which rho(r/R) is called flat.
FLATNESS_ANNULI = 6
#: Sample-grid spacing (d) of the rod outlines whose area the bulk annuli count (they are
#: several d wide).
BULK_RESOLUTION = 0.25
#: Frames of the running mean of the wall fraction whose rise the time to gather reads.
GATHER_SMOOTHING_FRAMES = 10


def in_centre(positions, radius, inner=ESCAPE_INNER):
    """(F, N) bool: the rod's centre is inside ``inner`` R of the container's centre."""
    pos = np.asarray(positions, float)
    return np.hypot(pos[..., 0], pos[..., 1]) < inner * radius


def escape_frames(at_wall, centre):
    """Frame index of each escape: a rod that was at the wall (``at_wall`` (F, N) bool) has its
    centre in the middle (``centre`` (F, N) bool) at that frame; it must reach the wall again
    before its next escape counts. Returns (E,) int, sorted."""
    at_wall, centre = np.asarray(at_wall, bool), np.asarray(centre, bool)
    if at_wall.shape != centre.shape or at_wall.ndim != 2:
        raise ValueError(f"at_wall and centre must be (frames, N) of one shape (got {at_wall.shape}, "
                         f"{centre.shape})")
    armed = np.zeros(at_wall.shape[1], bool)
    events = []
    for k in range(at_wall.shape[0]):
        escaped = armed & centre[k]
        events.append(np.full(int(escaped.sum()), k))
        armed = (armed & ~escaped) | at_wall[k]
    return np.concatenate(events) if events else np.zeros(0, int)


def escape_rate(at_wall, centre, interval, blocks=None):
    """(rate, block rates): escapes per rod per t0 over the frames of (F, N) masks taken every
    ``interval`` t0; with ``blocks`` (index arrays of frames) the rate of each block, its
    escapes counted from its own first frame on."""
    at_wall, centre = np.asarray(at_wall, bool), np.asarray(centre, bool)
    n_rods = at_wall.shape[1]

    def rate(frames):
        span = (len(frames) - 1) * interval
        return escape_frames(at_wall[frames], centre[frames]).size / (n_rods * span) if span > 0 else np.nan
    return rate(np.arange(at_wall.shape[0])), [rate(b) for b in (blocks or [])]


def gather_time(times, series, plateau, smoothing=GATHER_SMOOTHING_FRAMES):
    """Time (t0, from the first frame) at which the running mean over ``smoothing`` frames of
    ``series`` (F,) (the wall fraction per frame at ``times`` (F,)) first reaches
    f(0) + (1 - 1/e) (plateau - f(0)), f(0) = series[0]; nan if the series does not rise to the
    plateau or never reaches that level."""
    times, series = np.asarray(times, float), np.asarray(series, float)
    start = series[0]
    if not np.isfinite(plateau) or plateau <= start:
        return float("nan")
    level = start + (1.0 - np.exp(-1.0)) * (plateau - start)
    smooth = uniform_filter1d(series, size=min(smoothing, series.size), mode="nearest")
    reached = np.flatnonzero(smooth >= level)
    return float(times[reached[0]] - times[0]) if reached.size else float("nan")


def gather_time_and_error(times, series, plateau, plateau_error):
    """{"value", "error"} of :func:`gather_time`, the error half the spread of the times read
    with the plateau moved by one error either way (nan where either is missing)."""
    value = gather_time(times, series, plateau)
    if plateau_error is None or not np.isfinite(plateau_error):
        return {"value": value, "error": float("nan")}
    low, high = (gather_time(times, series, plateau + s * plateau_error) for s in (-1.0, 1.0))
    return {"value": value, "error": 0.5 * abs(high - low)}


def flatness_edges(radius, aspect_ratio, annuli=FLATNESS_ANNULI):
    """Edges (annuli + 1,) in units of R of equal-area annuli covering r < R - l, l = A_r d."""
    outer = (radius - aspect_ratio) / radius
    if outer <= 0:
        raise ValueError(f"radius {radius} d leaves no bulk for rods of length {aspect_ratio} d")
    return outer * np.sqrt(np.arange(annuli + 1) / annuli)


def flatness_of(areas):
    """Largest |a_k / mean(a) - 1| of rod areas (annuli,) in equal-area annuli (dimensionless; 0
    for a flat profile); nan if the annuli hold no rod."""
    areas = np.asarray(areas, float)
    mean = areas.mean()
    return float(np.max(np.abs(areas / mean - 1.0))) if mean > 0 else float("nan")


def flatness(positions, theta, radius, aspect_ratio, annuli=FLATNESS_ANNULI):
    """:func:`flatness_of` rho(r/R) over the equal-area annuli of r < R - l (positions (F, N, 2)
    or (N, 2) in d, theta (F, N) or (N,) rad)."""
    return flatness_of(bulk_areas(positions, theta, radius, aspect_ratio, annuli))


def bulk_areas(positions, theta, radius, aspect_ratio, annuli=FLATNESS_ANNULI):
    """Rod area (d^2, summed over frames) in each equal-area annulus of r < R - l."""
    from .density import annulus_areas
    pos = np.asarray(positions, float)
    pos, th = (pos, np.asarray(theta, float)) if pos.ndim == 3 else (pos[None], np.asarray(theta, float)[None])
    return annulus_areas(pos, th, flatness_edges(radius, aspect_ratio, annuli) * radius, aspect_ratio,
                         resolution=BULK_RESOLUTION)

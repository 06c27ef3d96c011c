"""Single-rod statistics of tracks (the 3D rod, or 2D free rods), in reduced units.

A track is positions (S, 2) [d] and an unwrapped heading (S,) [rad] of the horizontal axis
(toward the light end), sampled every ``dt`` [t0]. Displacements over a lag are resolved
along / across the axis at the START of each interval (bouncing3d.stats.displacements);
every start frame is used (overlapping intervals). Statistics are kept per seed as first
and second moments so that pooled statistics of any resample of seeds are cheap.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .units import ReducedUnits


@dataclass
class Tracks:
    """Independent rods at one Gamma: ``positions`` list of (S_i, 2) [d], ``headings`` list of
    (S_i,) [rad], common sample interval ``dt`` [t0], ``seeds`` one label per rod."""

    dt: float
    positions: list
    headings: list
    seeds: list

    def __post_init__(self):
        if not self.positions:
            raise ValueError("tracks: no rods")
        if not (self.dt > 0):
            raise ValueError(f"tracks: dt must be > 0 t0 (got {self.dt})")

    @property
    def n(self) -> int:
        return len(self.positions)

    @cached_property
    def axes(self) -> list:
        """:func:`axes` of every rod's headings, made once for all lags."""
        return [axes(h) for h in self.headings]

    def subset(self, idx) -> "Tracks":
        """The rods ``idx`` only."""
        return Tracks(self.dt, [self.positions[i] for i in idx], [self.headings[i] for i in idx],
                      [self.seeds[i] for i in idx])

    def lags(self, taus) -> np.ndarray:
        """Whole numbers of frames nearest to ``taus`` [t0]; ValueError if one is < 1 frame or
        longer than a fifth of the shortest track."""
        lags = np.rint(np.asarray(taus, float) / self.dt).astype(int)
        longest = min(len(p) for p in self.positions) // 5
        if np.any(lags < 1) or np.any(lags > longest):
            raise ValueError(f"taus must lie in [{self.dt:.3g}, {longest * self.dt:.4g}] t0 for "
                             f"these tracks (got {np.round(np.asarray(taus, float), 4).tolist()})")
        return lags


def from_bouncing3d(runs, units: ReducedUnits) -> Tracks:
    """Tracks from bouncing3d run dicts (t_s, com_m, quat; SI) of one Gamma."""
    from bouncing3d.stats import heading
    pos, head, seeds = [], [], []
    dts = {round(float(r["t_s"][1] - r["t_s"][0]), 12) for r in runs}
    if len(dts) != 1:
        raise ValueError(f"runs must share one frame interval (got {sorted(dts)} s)")
    for r in runs:
        pos.append(units.to_reduced(np.asarray(r["com_m"])[:, :2], "length"))
        head.append(heading(r["quat"]))
        seeds.append(int(r["seed"]))
    return Tracks(units.to_reduced(dts.pop(), "time"), pos, head, seeds)


def from_free_rods(times, positions, angles) -> Tracks:
    """Tracks from reduced2d.experiments.single.free_rod_tracks output (S,), (S, N, 2), (S, N)."""
    dt = float(times[1] - times[0])
    return Tracks(dt, [np.ascontiguousarray(positions[:, i]) for i in range(positions.shape[1])],
                  [np.unwrap(angles[:, i]) for i in range(angles.shape[1])],
                  list(range(positions.shape[1])))


def axes(head):
    """(cos, sin) of the headings ``head`` (S,): the axis of every frame, (S,) each, made once
    for all the lags of a track."""
    return np.cos(head), np.sin(head)


def displacements(pos, head, lag: int, axis=None):
    """(parallel (S-lag,), perpendicular (S-lag,), heading change (S-lag,)) over ``lag`` frames;
    ``axis`` the track's :func:`axes` if already made."""
    d = pos[lag:] - pos[:-lag]
    c, s = axes(head) if axis is None else axis
    c, s = c[:-lag], s[:-lag]
    return d[:, 0] * c + d[:, 1] * s, d[:, 1] * c - d[:, 0] * s, head[lag:] - head[:-lag]


def sideways_path(pos, head, axis=None) -> np.ndarray:
    """Distance travelled across the moving axis [d], (S,) from 0: the sum of each frame's
    displacement resolved across the axis at that frame's start.  Its change over a lag
    is the perpendicular displacement of a rod whose axis is held fixed, the quantity the
    fixed-axis formula with the friction across the axis describes at every lag.  ``axis``
    the track's :func:`axes` if already made."""
    d = np.diff(pos, axis=0)
    c, s = axes(head) if axis is None else axis
    step = d[:, 1] * c[:-1] - d[:, 0] * s[:-1]
    return np.concatenate([[0.0], np.cumsum(step)])


@dataclass
class SeedMoments:
    """Per-seed sums at each lag, arrays (n_seeds, T): count, par1, par2, perp1, perp2,
    turn2, side1, side2 (sums of x, x^2 of the parallel and perpendicular displacement, of
    the squared heading change, and of x, x^2 of the sideways path, ``sideways_path``);
    ``taus`` (T,) [t0] the lags actually used (whole frames); ``jumps``
    (n_seeds,) the heading jumps counted over ``jump_time`` (n_seeds,) [t0] of each track
    (bouncing3d.stats.jump_mask on non-overlapping intervals)."""

    taus: np.ndarray
    count: np.ndarray
    par1: np.ndarray
    par2: np.ndarray
    perp1: np.ndarray
    perp2: np.ndarray
    turn2: np.ndarray
    side1: np.ndarray
    side2: np.ndarray
    jumps: np.ndarray = None
    jump_time: np.ndarray = None

    @property
    def n_seeds(self) -> int:
        return self.count.shape[0]

    def pooled(self, idx=None) -> dict:
        """Pooled statistics of the seeds ``idx`` (default all; repeats allowed): mean_par,
        sd_par [d], var_perp, var_side [d^2], msd_turn [rad^2], each (T,)."""
        idx = np.arange(self.n_seeds) if idx is None else np.asarray(idx)
        n = self.count[idx].sum(0)
        m1 = self.par1[idx].sum(0) / n
        var = np.maximum(self.par2[idx].sum(0) / n - m1 ** 2, 0.0)
        q1 = self.perp1[idx].sum(0) / n
        out = {"mean_par": m1, "sd_par": np.sqrt(var),
               "var_perp": np.maximum(self.perp2[idx].sum(0) / n - q1 ** 2, 0.0),
               "msd_turn": self.turn2[idx].sum(0) / n,
               "var_side": np.maximum(self.side2[idx].sum(0) / n
                                      - (self.side1[idx].sum(0) / n) ** 2, 0.0)}
        if self.jumps is not None:
            out["jump_rate"] = np.array([self.jumps[idx].sum() / self.jump_time[idx].sum()])
        return out

    def subset(self, idx) -> "SeedMoments":
        """The moments of the seeds ``idx`` only."""
        idx = np.asarray(idx)
        return SeedMoments(self.taus, **{k: getattr(self, k)[idx] for k in SUMS},
                           **{k: None if getattr(self, k) is None else getattr(self, k)[idx]
                              for k in ("jumps", "jump_time")})

    def drifts(self) -> np.ndarray:
        """Mean parallel velocity of each seed [d/t0] at the shortest lag, (n_seeds,)."""
        return self.par1[:, 0] / self.count[:, 0] / self.taus[0]

    def rms_speeds(self) -> np.ndarray:
        """rms parallel speed of each seed [d/t0] at the shortest lag, (n_seeds,)."""
        return np.sqrt(self.par2[:, 0] / self.count[:, 0]) / self.taus[0]


SUMS = ("count", "par1", "par2", "perp1", "perp2", "turn2", "side1", "side2")


def seed_moments(tracks: Tracks, taus, jump_tau: float | None = None) -> SeedMoments:
    """Moments of every seed at the lags nearest to ``taus`` [t0]; with ``jump_tau`` [t0]
    also the heading jumps over non-overlapping intervals of that length."""
    from bouncing3d.stats import jump_mask
    lags = tracks.lags(taus)
    shape = (tracks.n, len(lags))
    out = {k: np.zeros(shape) for k in SUMS}
    for i, (p, h, axis) in enumerate(zip(tracks.positions, tracks.headings, tracks.axes)):
        path = sideways_path(p, h, axis)
        for j, lag in enumerate(lags):
            a, b, t = displacements(p, h, int(lag), axis)
            out["count"][i, j] = a.size
            out["par1"][i, j], out["par2"][i, j] = a.sum(), (a * a).sum()
            out["perp1"][i, j], out["perp2"][i, j] = b.sum(), (b * b).sum()
            out["turn2"][i, j] = (t * t).sum()
            side = path[lag:] - path[:-lag]
            out["side1"][i, j], out["side2"][i, j] = side.sum(), (side * side).sum()
    if jump_tau is not None:
        lag = max(1, int(round(jump_tau / tracks.dt)))
        changes = [np.diff(h[::lag]) for h in tracks.headings]
        out["jumps"] = np.array([float(jump_mask(d).sum()) if d.size > 1 else 0.0 for d in changes])
        out["jump_time"] = np.array([d.size * lag * tracks.dt for d in changes])
    return SeedMoments(taus=lags * tracks.dt, **out)


CHANNELS = ("parallel", "perpendicular", "heading")


def pooled(tracks: Tracks, lag: int, channel: str = "parallel") -> np.ndarray:
    """All changes of one channel (parallel, perpendicular [d] or heading [rad]) over
    ``lag`` frames, every seed pooled (n,)."""
    return pooled_channels(tracks, lag)[channel]


def pooled_channels(tracks: Tracks, lag: int) -> dict:
    """:func:`pooled` of every channel at once, {channel: (n,)} (one pass over the tracks)."""
    parts = [displacements(p, h, int(lag), axis)
             for p, h, axis in zip(tracks.positions, tracks.headings, tracks.axes)]
    return {ch: np.concatenate([d[k] for d in parts]) for k, ch in enumerate(CHANNELS)}


def pooled_sideways(tracks: Tracks, lag: int) -> np.ndarray:
    """All changes of the sideways path (``sideways_path``) over ``lag`` frames, every seed
    pooled (n,) [d]."""
    out = []
    for p, h, axis in zip(tracks.positions, tracks.headings, tracks.axes):
        path = sideways_path(p, h, axis)
        out.append(path[int(lag):] - path[:-int(lag)])
    return np.concatenate(out)


def pooled_parallel(tracks: Tracks, lag: int) -> np.ndarray:
    """All parallel displacements over ``lag`` frames, every seed pooled (n,) [d]."""
    return pooled(tracks, lag, "parallel")


def bootstrap(moments: SeedMoments, n_boot: int, rng) -> list:
    """``n_boot`` resamples of the seeds (with replacement): a list of index arrays."""
    n = moments.n_seeds
    return [rng.integers(0, n, n) for _ in range(int(n_boot))]


def statistic_errors(moments: SeedMoments, resamples) -> dict:
    """Bootstrap standard errors (T,) of each pooled statistic over the seed resamples."""
    stats = [moments.pooled(idx) for idx in resamples]
    return {k: np.std([s[k] for s in stats], axis=0, ddof=1) for k in stats[0]}

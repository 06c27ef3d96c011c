"""Which frames of a trajectory an analysis uses, and over which time velocities are taken."""
import numpy as np

from .params import ParameterError
from .shape import PAPER_T0_S

#: The paper's averaging time for velocity fields, 5 s, in t0 of the paper's rod.
PAPER_TAU_T0 = 5.0 / PAPER_T0_S


def analysis_window(times, from_time=None, tau=None):
    """Frames and velocity lag for an analysis: returns (keep mask (F,), lag in frames, frame
    interval in t0). Defaults: from the first frame; tau the paper's 5 s in t0, or half
    the analysed span if shorter. Raises ParameterError if fewer than 3 frames remain or tau
    is not between one frame interval and the span."""
    times = np.asarray(times, float)
    for name, value in (("from_time", from_time), ("tau", tau)):
        if value is not None and not np.isfinite(value):
            raise ParameterError(f"{name} must be a finite number of t0 (got {value})")
    if from_time is not None and from_time < times[0] - 1e-9 and times.size:
        raise ParameterError(f"from_time must be within the run, {times[0]:g} to {times[-1]:g} t0 "
                             f"(got {from_time:g})")
    if times.size < 3:
        raise ParameterError(f"the trajectory has {times.size} frames; analyses need at least 3")
    if from_time is None:
        from_time = times[0]
    keep = times >= from_time - 1e-9
    if keep.sum() < 3:
        raise ParameterError(f"from_time={from_time:g} t0 leaves "
                             f"{keep.sum()} frames (need >= 3; frames span {times[0]:g} to "
                             f"{times[-1]:g} t0)")
    interval = float(np.median(np.diff(times)))
    span = times[keep][-1] - times[keep][0]
    tau = min(PAPER_TAU_T0, 0.5 * span) if tau is None else tau
    lag = int(round(tau / interval))
    if not 1 <= lag < keep.sum():
        raise ParameterError(f"tau={tau:g} must be between one frame interval ({interval:g} t0) "
                             f"and the analysed span ({span:g} t0)")
    return keep, lag, interval


#: Blocks of frames in which :func:`plateau_start` compares a series with its late level.
PLATEAU_BLOCKS = 20


def plateau_start(times, series, blocks=PLATEAU_BLOCKS):
    """Time (t0) from which ``series`` (F,), e.g. the fraction of rods at the wall per frame at
    ``times`` (F,), has reached its late-time level. The frames are cut into ``blocks`` equal
    blocks; the level and spread are the mean and standard deviation of the block means of the
    last half; the start is that of the first block after which every block mean lies within
    three spreads of the level. Never later than the middle of the run (ten numbers never
    stray more than 2.85 standard deviations from their mean)."""
    times, series = np.asarray(times, float), np.asarray(series, float)
    if times.shape != series.shape or times.ndim != 1:
        raise ValueError(f"times and series must be 1-D of one length (got {times.shape}, {series.shape})")
    if times.size < 2 * blocks:
        return float(times[0])
    parts = np.array_split(np.arange(times.size), blocks)
    means = np.array([series[p].mean() for p in parts])
    late = means[blocks // 2:]
    level, spread = late.mean(), late.std(ddof=1)
    near = np.abs(means - level) <= 3.0 * spread + 1e-12 * max(1.0, abs(level))
    first = blocks - int(np.argmin(near[::-1])) if not near.all() else 0
    return float(times[parts[first][0]])

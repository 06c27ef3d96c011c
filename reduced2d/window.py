"""Which frames of a trajectory an analysis uses, and over which time velocities are taken."""
import numpy as np

from .params import ParameterError

#: The paper's averaging time for velocity fields, 5 s, in t0 of the paper's rod (22.0 ms).
PAPER_TAU_T0 = 5.0 / 0.0220


def analysis_window(times, from_time=None, tau=None):
    """Frames and velocity lag for an analysis: returns (keep mask (F,), lag in frames, frame
    interval in t0). Defaults: skip the first fifth of the run; tau the paper's 5 s in t0, or half
    the analysed span if shorter. Raises ParameterError if fewer than 3 frames remain or tau
    is not between one frame interval and the span."""
    times = np.asarray(times, float)
    for name, value in (("--from-time", from_time), ("--tau", tau)):
        if value is not None and not np.isfinite(value):
            raise ParameterError(f"{name} must be a finite number of t0 (got {value})")
    if from_time is not None and from_time < times[0] - 1e-9 and times.size:
        raise ParameterError(f"--from-time must be within the run, {times[0]:g} to {times[-1]:g} t0 "
                             f"(got {from_time:g})")
    if times.size < 3:
        raise ParameterError(f"the trajectory has {times.size} frames; analyses need at least 3")
    if from_time is None:
        from_time = times[0] + 0.2 * (times[-1] - times[0])
    keep = times >= from_time - 1e-9
    if keep.sum() < 3:
        raise ParameterError(f"--from-time={from_time:g} t0 (default: a fifth of the run) leaves "
                             f"{keep.sum()} frames (need >= 3; frames span {times[0]:g} to "
                             f"{times[-1]:g} t0)")
    interval = float(np.median(np.diff(times)))
    span = times[keep][-1] - times[keep][0]
    tau = min(PAPER_TAU_T0, 0.5 * span) if tau is None else tau
    lag = int(round(tau / interval))
    if not 1 <= lag < keep.sum():
        raise ParameterError(f"--tau={tau:g} must be between one frame interval ({interval:g} t0) "
                             f"and the analysed span ({span:g} t0)")
    return keep, lag, interval

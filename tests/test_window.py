"""The analysis window and the plateau of a series, on exact small inputs."""
import numpy as np
import pytest

from reduced2d.params import ParameterError
from reduced2d.window import PAPER_TAU_T0, analysis_window, plateau_start


def test_the_window_keeps_the_frames_from_its_start_and_takes_tau_in_whole_frames():
    t = np.arange(11.0)
    keep, lag, interval = analysis_window(t)
    assert keep.all() and lag == 5 and interval == 1.0              # tau = half the span of 10
    keep, lag, _ = analysis_window(t, from_time=4.0)
    assert keep.tolist() == [False] * 4 + [True] * 7 and lag == 3    # span 6, tau 3
    assert analysis_window(t, from_time=4.0 + 1e-10)[0][4]            # within 1e-9 of a frame
    assert analysis_window(t, tau=9.6)[1] == 10 and analysis_window(t, tau=2.4)[1] == 2
    assert analysis_window(t, from_time=-1e-10)[0].all()
    long = np.arange(0.0, 1001.0)
    assert analysis_window(long)[1] == round(PAPER_TAU_T0)             # the paper's 5 s
    uneven = np.array([0.0, 1.0, 2.0, 4.0, 5.0, 6.0, 7.0])
    assert analysis_window(uneven, tau=2.0)[1:] == (2, 1.0)           # the median interval


@pytest.mark.parametrize("times, kw, message", [
    (np.arange(11.0), {"from_time": -1.0}, r"^from_time must be within the run, 0 to 10 t0 \(got -1\)$"),
    (np.arange(11.0), {"from_time": 8.5}, r"^from_time=8.5 t0 leaves 2 frames \(need >= 3; frames span 0 to 10 t0\)$"),
    (np.arange(2.0), {}, r"^the trajectory has 2 frames; analyses need at least 3$"),
    (np.arange(11.0), {"tau": float("nan")}, r"^tau must be a finite number of t0 \(got nan\)$"),
    (np.arange(11.0), {"from_time": float("inf")}, r"^from_time must be a finite number of t0 \(got inf\)$"),
    (np.arange(11.0), {"tau": 0.4}, r"^tau=0.4 must be between one frame interval \(1 t0\) and the analysed span \(10 t0\)$"),
    (np.arange(11.0), {"tau": 10.6}, r"^tau=10.6 must be between"),
])
def test_the_window_refuses_what_leaves_no_analysis_naming_the_parameter(times, kw, message):
    with pytest.raises(ParameterError, match=message):
        analysis_window(times, **kw)


def test_the_plateau_starts_at_the_first_block_after_which_every_block_is_at_the_late_level():
    t = np.arange(200.0)
    step = np.where(t < 60, 0.0, 1.0)
    assert plateau_start(t, step) == 60.0                          # blocks of 10 frames: the seventh
    assert plateau_start(t, np.ones(200)) == 0.0
    assert plateau_start(t[:39], np.ones(39)) == 0.0                # fewer than two frames a block
    rise = np.where(t < 60, 0.0, 1.0) + 0.01 * (-1.0) ** (t // 10)   # a late level with a spread
    assert plateau_start(t, rise) == 60.0
    assert plateau_start(t, step, blocks=10) == 60.0
    late_dip = step.copy()
    late_dip[120:130] = 0.0        # one late block off: its spread (0.32) takes every block in
    assert plateau_start(t, late_dip) == 0.0
    with pytest.raises(ValueError, match="times and series must be 1-D of one length"):
        plateau_start(t, np.ones(199))

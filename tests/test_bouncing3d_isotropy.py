"""The engine's lab-frame friction anisotropy, measured, and the frame turns that keep it
from steering the rod's heading."""
import math

import numpy as np
import pytest

from bouncing3d.bullet import EngineSettings
from bouncing3d.run import RunConfig, simulate
from bouncing3d.stats import rod_axis
from helpers import slide


def _slide(heading_deg, cone):
    """Friction direction off the slip [deg] and spin [rad/s] of a rod slid along its axis at
    5 cm/s for 5 ms (tests/helpers.slide)."""
    return slide(EngineSettings(cone_friction=cone), heading_deg, 200, 100)[:2]


def test_the_engines_friction_is_off_the_slip_between_its_axes_less_so_with_the_cone():
    """What the frame turns are for, not the engine's numbers (docs/bouncing3d.md gives them
    for its pybullet version: about 14 degrees with the pyramid, 6 with the cone at 30 degrees):
    along a lab axis and a diagonal the friction opposes the slip; between them it is off the
    slip and spins the rod, by less with the cone than with the pyramid."""
    offs = {}
    for cone in (False, True):
        for aligned in (0.0, 45.0):
            off, spin = _slide(aligned, cone)
            assert abs(off) < 0.5 and abs(spin) < 0.01
        off, spin = _slide(30.0, cone)
        assert abs(off) > 2.0 and abs(spin) > 0.1
        offs[cone] = abs(off)
    assert offs[True] < offs[False]


def _final_headings(turns, cone=True, gamma=2.0):
    res = simulate(RunConfig(gamma=gamma, duration_s=3.0, seeds=tuple(range(8)),
                             heading_rad=math.radians(22.5), frame_turns=turns,
                             settings=EngineSettings(cone_friction=cone)))
    u = np.array([rod_axis(r.quat[-1]) for r in res])
    return np.degrees(np.arctan2(u[:, 1], u[:, 0]))


def _near_eighth_turns(headings_deg, within=5.0):
    """Fraction of headings within ``within`` degrees of a multiple of 45 degrees."""
    off = np.abs((np.asarray(headings_deg) + 22.5) % 45.0 - 22.5)
    return float(np.mean(off < within))


@pytest.mark.heavy
def test_without_turns_the_heading_locks_onto_the_engines_axes():
    assert _near_eighth_turns(_final_headings(turns=False, cone=False)) >= 0.75
    assert _near_eighth_turns(_final_headings(turns=False, cone=True)) >= 0.75


@pytest.mark.heavy
def test_with_turns_the_heading_does_not_lock():
    """Uniform headings put 22 % within 5 degrees of a multiple of 45 degrees."""
    assert _near_eighth_turns(_final_headings(turns=True)) <= 0.5


def test_turned_tracks_are_continuous_and_a_resting_rod_is_never_turned():
    """A rod is turned in every flight (about 75 times a second); its recorded track,
    turned back, neither jumps in position nor in heading."""
    res = simulate(RunConfig(gamma=2.0, duration_s=2.0, seeds=(0, 1)))
    for r in res:
        step = np.linalg.norm(np.diff(r.com_m[:, :2], axis=0), axis=1)
        assert step.max() < 0.2 * 0.005                         # < 0.2 m/s over a 5 ms frame
        u = rod_axis(r.quat)
        turn = np.abs(np.angle(np.exp(1j * np.diff(np.arctan2(u[:, 1], u[:, 0])))))
        assert turn.max() < 0.1
        assert np.allclose(np.linalg.norm(r.quat, axis=1), 1.0)
    rest = simulate(RunConfig(gamma=0.5, duration_s=0.5, seeds=(0,), heading_rad=0.3))[0]
    u = rod_axis(rest.quat)
    assert np.allclose(np.degrees(np.arctan2(u[:, 1], u[:, 0])), math.degrees(0.3), atol=1e-3)


def test_a_wall_world_with_turns_holds_one_rod():
    with pytest.raises(ValueError, match="holds one rod"):
        RunConfig(gamma=2.0, duration_s=1.0, seeds=(0, 1), wall_distance_m=0.02)

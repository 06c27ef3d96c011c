"""A long, dense, strongly driven run keeps every rod and stays finite."""
import numpy as np
import pytest

from reduced2d.kernels.neighbours import neighbour_list
from reduced2d.kernels.overlap import max_overlap
from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import Simulation
from reduced2d.state import initial_state


def _run(n, radius, t_end):
    model = ModelParams(n_rods=n, radius=radius, drive_mean=2.0, drive_variance=4.0)
    run = RunParams(dt=2e-3)
    state = initial_state(model, seed=5)
    sim = Simulation(model, run, state)
    worst = 0.0
    h = model.half_core

    def watch(s):
        nonlocal worst
        rs, nb, _, _ = neighbour_list(s.state.pos, 2 * h + 1)
        worst = max(worst, max_overlap(s.state.pos, s.state.theta, h, radius, rs, nb))

    sim.attach(250, watch)
    sim.run_to(run.steps("t_end", t_end))
    return model, sim.state, worst


@pytest.mark.parametrize("n, radius, t_end", [(500, 19.0, 40.0)])
def test_dense_driven_run_is_sound(n, radius, t_end):
    model, state, worst = _run(n, radius, t_end)
    assert model.area_fraction > 0.7
    assert state.n == n
    for a in (state.pos, state.vel, state.theta, state.omega):
        assert np.isfinite(a).all()
    ends = state.pos[:, None, :] + np.multiply.outer([-1, 1], np.column_stack(
        [np.cos(state.theta), np.sin(state.theta)]) * model.half_core).transpose(1, 0, 2)
    assert np.hypot(ends[..., 0], ends[..., 1]).max() < model.radius
    # F = 2 m g pressing rods together: overlaps stay a small fraction of d
    assert worst < 0.05


@pytest.mark.slow
def test_long_dense_driven_run_is_sound():
    model, state, worst = _run(2000, 37.0, 400.0)
    assert np.isfinite(state.pos).all() and worst < 0.05

"""Small builders shared by the reduced2d tests."""
import numpy as np

from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import Simulation
from reduced2d.state import State


def make_state(pos, theta, vel=None, omega=None, seed=0):
    pos = np.array(pos, dtype=float)
    n = pos.shape[0]
    state = State(step=0, pos=pos, vel=np.zeros((n, 2)) if vel is None else np.array(vel, float),
                  theta=np.array(theta, float), omega=np.zeros(n) if omega is None else np.array(omega, float),
                  noise=np.zeros((n, 3)), noise_step=-1, rng=np.random.default_rng(seed))
    state.draw_noise()
    return state


def undriven(**kw):
    """A model with no drive and no substrate friction: only contacts act."""
    base = dict(drive_mean=0.0, drive_variance=0.0, friction=0.0, friction_rotational=0.0, radius=50.0)
    base.update(kw)
    return ModelParams(n_rods=2, **base)


def momenta(state, inertia):
    p = state.vel.sum(axis=0)
    ang = np.sum(state.pos[:, 0] * state.vel[:, 1] - state.pos[:, 1] * state.vel[:, 0]) + inertia * state.omega.sum()
    return p, ang


def simulate(model, state, dt, steps):
    sim = Simulation(model, RunParams(dt=dt, t_end=dt * steps), state)
    sim.run_to(steps)
    return sim

"""Small builders shared by the tests."""
import math

import numpy as np

from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import Simulation
from reduced2d.state import State
from reproduction.plan import quick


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


def tiny_plan():
    """The quick plan's runs, 8 times fewer rods in containers of the same density, for 60 t0,
    two seeds each."""
    plan = quick()
    plan["name"] = "tiny"
    plan["single_rod"] = {"gammas": [2.0, 4.0], "seeds": 2, "duration_s": 6.0, "pdf_gamma": 2.0}
    plan["calibration"].update(source="fit", bootstrap=8, taus_s=[0.02, 0.05, 0.1, 0.2, 0.5, 1.0], gammas=[2.0, 4.0])
    plan["collective"].update(t_end=60.0, min_from_time=10.0, output_interval=1.0, large_t_end=60.0,
                              checkpoint_interval=20.0, seeds=[1, 2])
    for run in plan["collective"]["runs"]:
        run.pop("t_end", None)
        model = run["model"]
        model["radius"] /= math.sqrt(8.0)
        if "n_rods" in model:
            model["n_rods"] //= 8
    return plan

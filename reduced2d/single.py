"""Independent free rods of the 2D model: the single-rod statistics that calibration fits.

The rods feel only the drive and the substrate friction, integrated by the same kernel as
the collective runs (contacts off), so their statistics are those of one rod in the model.
"""
from __future__ import annotations

import numpy as np

from .params import ModelParams, RunParams
from .simulation import Simulation
from .state import State


def free_rod_tracks(model: ModelParams, run: RunParams, n_rods: int, sample_interval: float,
                    n_samples: int, seed: int = 0):
    """Tracks of ``n_rods`` independent rods released at rest at the origin.

    Returns ``(times, positions, angles)``: times (S,) in t0, positions (S, n_rods, 2) in d,
    angles (S, n_rods) in rad, with S = n_samples + 1 samples every ``sample_interval`` (t0)
    starting at t = 0. Initial headings are uniform at random.
    """
    if int(n_rods) < 1 or int(n_samples) < 1:
        raise ValueError(f"n_rods and n_samples must be >= 1 (got {n_rods}, {n_samples})")
    rng = np.random.default_rng(seed)
    n = int(n_rods)
    state = State(step=0, pos=np.zeros((n, 2)), vel=np.zeros((n, 2)),
                  theta=rng.uniform(-np.pi, np.pi, n), omega=np.zeros(n),
                  noise=np.zeros((n, 3)), noise_step=-1, rng=rng)
    sim = Simulation(model, run, state, contacts=False)
    every = run.steps("sample_interval", sample_interval)
    positions, angles = [], []

    def record(s):
        positions.append(s.state.pos.copy())
        angles.append(s.state.theta.copy())

    sim.run_to(every * int(n_samples), [(every, record)])
    times = np.arange(int(n_samples) + 1) * every * run.dt
    return times, np.array(positions), np.array(angles)


def axial_displacement_moments(model: ModelParams, times):
    """Exact mean and variance (d, d^2) of a free rod's displacement along its axis.

    For a rod released at rest at t = 0 with the noise drawn afresh at t = k tau_xi:
    x(T) = int_0^T G(T - s) f(s) ds with G(u) = (1 - exp(-gamma u)) / gamma, so
    mean = F H(T) and var = V sum_k [H(T - k tau) - H(T - min((k+1) tau, T))]^2 with
    H(u) = u / gamma - (1 - exp(-gamma u)) / gamma^2. ``times`` (S,) in t0.
    """
    g, tau = model.friction, model.noise_time
    times = np.asarray(times, dtype=float)

    def h(u):
        return u / g - (-np.expm1(-g * u)) / g ** 2

    mean = model.drive_mean * h(times)
    var = np.empty_like(times)
    for k, t in enumerate(times.flat):
        starts = np.arange(0.0, t, tau)
        ends = np.minimum(starts + tau, t)
        var.flat[k] = model.drive_variance * np.sum((h(t - starts) - h(t - ends)) ** 2)
    return mean, var

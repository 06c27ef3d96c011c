"""Independent free rods of the 2D model: the single-rod statistics that calibration fits.

The rods feel only the drive and the substrate friction, integrated by the same kernel as
the collective runs (contacts off), so their statistics are those of one rod in the model.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..params import ModelParams, RunParams
from ..simulation import Simulation
from ..state import State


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
    positions, angles = sim.record_poses(every * int(n_samples), every)
    times = np.arange(int(n_samples) + 1) * every * run.dt
    return times, positions, angles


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


@lru_cache(maxsize=8)
def _gauss_legendre(n_nodes):
    """Gauss-Legendre nodes and weights (n,) on [-1, 1], computed once per n (read-only)."""
    x, w = np.polynomial.legendre.leggauss(n_nodes)
    x.flags.writeable = w.flags.writeable = False
    return x, w


@lru_cache(maxsize=64)
def _phase_nodes(taus, noise_time, n_nodes):
    """Gauss-Legendre nodes c (n_t, 2 n) and weights (n_t, 2 n) summing to 1 for the noise
    phase c uniform in [0, tau_xi), split where a block edge crosses the interval's end;
    ``taus`` a tuple. Computed once per arguments (read-only): a fit asks for the same ones
    thousands of times."""
    x, w = _gauss_legendre(int(n_nodes))
    split = np.mod(-np.array(taus), noise_time)[:, None]
    lo = [np.zeros_like(split), split]
    hi = [split, np.full_like(split, noise_time)]
    nodes = np.concatenate([a + (b - a) * (x + 1) / 2 for a, b in zip(lo, hi)], axis=1)
    weights = np.concatenate([(b - a) * w / 2 for a, b in zip(lo, hi)], axis=1) / noise_time
    nodes.flags.writeable = weights.flags.writeable = False
    return nodes, weights


def stationary_phase_variances(variance, rate, noise_time, taus, n_nodes=16):
    """Variance of the stationary displacement over ``taus``, resolved by the noise phase.

    The equation is dv/dt = sqrt(variance) xi(t) - rate v (unit mass), xi a unit Gaussian
    drawn afresh every ``noise_time`` and held in between; X(tau) = int_0^tau v dt in the
    stationary state. With the draws at s = -c + k tau_xi (c the phase, uniform in
    [0, tau_xi)) X is Gaussian given c, with variance variance * sum_k (P(e_k+1) - P(e_k))^2,
    P the antiderivative of the response K(s) = int_max(0,s)^tau exp(-rate (t - s)) dt;
    the blocks before s = 0 are summed as a geometric series. The distribution of X over
    random start times is therefore the mixture sum_p w_p N(mean, var_p).

    variance: (force/mass)^2, rate: 1/time, noise_time: time, taus (T,) time (any one unit
    of time). Returns ``(weights (T, P), variances (T, P))`` with P = 2 n_nodes.
    """
    a, tx = float(rate), float(noise_time)
    if not (a > 0 and tx > 0 and variance >= 0):
        raise ValueError(f"rate and noise_time must be > 0 and variance >= 0 "
                         f"(got {rate}, {noise_time}, {variance})")
    taus = np.atleast_1d(np.asarray(taus, dtype=float))
    if np.any(taus <= 0):
        raise ValueError("taus must all be > 0")
    key = tuple(taus.tolist())
    return _phase_nodes(key, tx, n_nodes)[1].copy(), variance * _unit_phase_variances(a, tx, key, n_nodes)


@lru_cache(maxsize=4096)
def _unit_phase_variances(a, tx, taus, n_nodes):
    """The variances (T, P) of :func:`stationary_phase_variances` per unit variance, for the rate
    ``a``, noise time ``tx`` and ``taus`` (a tuple), read-only: computed once per arguments (a
    fit and its bootstrap ask for about five times fewer than they call for)."""
    c, _ = _phase_nodes(taus, tx, n_nodes)
    taus = np.array(taus)
    tau = taus[:, None, None]
    em = -np.expm1(-a * tau)                          # 1 - exp(-a tau)
    a2 = a ** 2
    em_a2, e_tau = em / a2, np.exp(-a * tau)

    def prim_pos(s):                                  # P(s) for s >= 0
        s = np.minimum(s, tau)
        return em_a2 + s / a - (np.exp(-a * (tau - s)) - e_tau) / a2

    n_blocks = int(np.ceil((taus.max() + tx) / tx)) + 1
    k = np.arange(n_blocks)[None, None, :]
    e0 = -c[:, :, None]
    # block k is [e0 + k tx, e0 + (k + 1) tx]; the first one straddles s = 0
    starts = e0 + k * tx
    ends = starts + tx
    p_start = np.where(starts <= 0, np.exp(a * np.minimum(starts, 0)) * em / a2,
                       prim_pos(np.maximum(starts, 0)))
    p_end = prim_pos(np.maximum(ends, 0))
    inside = np.sum((p_end - p_start) ** 2, axis=2)
    # blocks ending at e0 - j tx (j >= 0), entirely before 0: geometric series
    before = (em[:, :, 0] / a2) ** 2 * (-np.expm1(-a * tx)) ** 2 * np.exp(-2 * a * c) \
        / (-np.expm1(-2 * a * tx))
    unit = inside + before
    unit.flags.writeable = False
    return unit


def stationary_axial_moments(model: ModelParams, taus, n_nodes=16):
    """Exact stationary mean (F / gamma) tau (d) and variance (d^2) of a free rod's
    displacement along its (fixed) axis over ``taus`` (T,) in t0, averaged over the noise
    phase (random start times). Also the large-tau limit var ~ V tau_xi tau / gamma^2."""
    taus = np.atleast_1d(np.asarray(taus, dtype=float))
    w, v = stationary_phase_variances(model.drive_variance, model.friction, model.noise_time,
                                      taus, n_nodes)
    return model.drive_mean / model.friction * taus, np.sum(w * v, axis=1)


def stationary_perpendicular_variance(model: ModelParams, taus, n_nodes=16):
    """Stationary variance (d^2) of the displacement across the (fixed) axis over ``taus`` (t0)
    from the optional perpendicular drive alone (mean zero)."""
    w, v = stationary_phase_variances(model.perpendicular_variance, model.friction_perpendicular,
                                      model.noise_time, taus, n_nodes)
    return np.sum(w * v, axis=1)


def stationary_heading_variance(model: ModelParams, taus, n_nodes=16):
    """Stationary variance (rad^2) of the heading change over ``taus`` (t0) from the optional
    random torque: I domega/dt = sqrt(torque_variance) xi - gamma_r omega; at large tau it is
    2 D_r tau with D_r = torque_variance tau_xi / (2 gamma_r^2)."""
    inertia = model.inertia
    w, v = stationary_phase_variances(model.torque_variance / inertia ** 2,
                                      model.friction_rotational / inertia,
                                      model.noise_time, taus, n_nodes)
    return np.sum(w * v, axis=1)

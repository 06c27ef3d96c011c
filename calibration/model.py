"""Statistics of one free 2D rod of reduced2d (exact, from reduced2d.experiments.single), reduced units.

Parameters are named as in the model and the calibration file: drive_mean F (m g),
drive_variance V ((m g)^2), friction gamma (m/t0), noise_time tau_xi (t0),
perpendicular_variance ((m g)^2), torque_variance ((m g d)^2), friction_rotational
(m d^2/t0), friction_perpendicular (m/t0); aspect_ratio sets the moment of inertia.
The displacement along the axis over tau is, over random start times, a mixture of
Gaussians of mean (F / gamma) tau and the phase-resolved variances of
reduced2d.experiments.single.stationary_phase_variances; the heading is fixed unless torque noise is on.
"""
from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from reduced2d.drive_table import OPTIONAL
from reduced2d.params import ModelParams
from reduced2d.experiments import single


def model_params(drive_mean, drive_variance, friction, noise_time, aspect_ratio=2.0,
                 **optional) -> ModelParams:
    """A one-rod ModelParams with this drive: the required channels of a calibration row and,
    by name, any of its optional ones (``drive_table.OPTIONAL``); a channel not given or None
    takes the model's default (the friction across the axis equal to gamma; the rotational
    friction gamma times the moment of inertia; no perpendicular or torque noise, no jumps)."""
    row = {"drive_mean": drive_mean, "drive_variance": drive_variance, "friction": friction,
           "noise_time": noise_time}
    unknown = set(optional) - set(OPTIONAL)
    if unknown:
        raise TypeError(f"model_params got an unknown channel {sorted(unknown)[0]!r}")
    row.update(optional)
    return ModelParams(n_rods=1, aspect_ratio=float(aspect_ratio),
                       **{k: float(v) for k, v in row.items() if v is not None})


def axial_mean_sd(p: ModelParams, taus):
    """(mean (T,) [d], standard deviation (T,) [d]) of the axial displacement over taus [t0]."""
    mean, var = single.stationary_axial_moments(p, taus)
    return mean, np.sqrt(var)


def axial_cdf(p: ModelParams, tau: float, x) -> np.ndarray:
    """CDF of the axial displacement over ``tau`` [t0] at ``x`` [d] (the phase mixture)."""
    return mixture_cdf(p.drive_variance, p.friction, p.noise_time, tau,
                       p.drive_mean / p.friction * tau, x)


def channel_cdf(p: ModelParams, channel: str, tau: float, x) -> np.ndarray:
    """CDF at ``x`` of one channel's change over ``tau`` [t0] for a free rod whose axis is
    held fixed (for the perpendicular displacement) - ``channel`` "parallel" [d],
    "perpendicular" [d] or "heading" [rad]."""
    if channel == "parallel":
        return axial_cdf(p, tau, x)
    if channel == "perpendicular":
        return mixture_cdf(p.perpendicular_variance, p.friction_perpendicular, p.noise_time,
                           tau, 0.0, x)
    if channel == "heading":
        return mixture_cdf(p.torque_variance / p.inertia ** 2, p.friction_rotational / p.inertia,
                           p.noise_time, tau, 0.0, x)
    raise ValueError(f"channel must be parallel, perpendicular or heading (got {channel!r})")


def axial_pdf(p: ModelParams, tau: float, x) -> np.ndarray:
    """PDF [1/d] of the axial displacement over ``tau`` [t0] at ``x`` [d]."""
    w, v = single.stationary_phase_variances(p.drive_variance, p.friction, p.noise_time, [tau])
    mean = p.drive_mean / p.friction * tau
    x = np.asarray(x, float)[..., None]
    var = np.maximum(v[0], 1e-300)
    return np.sum(w[0] * np.exp(-(x - mean) ** 2 / (2 * var)) / np.sqrt(2 * np.pi * var), axis=-1)


def unit_perpendicular_variance(friction_perpendicular, noise_time, taus) -> np.ndarray:
    """Perpendicular displacement variance [d^2] of a rod whose axis is held fixed, per unit
    perpendicular_variance, (T,)."""
    return single.stationary_perpendicular_variance(
        model_params(0.0, 0.0, 1.0, noise_time, perpendicular_variance=1.0,
                     friction_perpendicular=friction_perpendicular), taus)


def unit_heading_variance(friction_rotational, noise_time, taus, aspect_ratio=2.0) -> np.ndarray:
    """Heading-change variance [rad^2] per unit torque_variance, (T,)."""
    return single.stationary_heading_variance(
        model_params(0.0, 0.0, 1.0, noise_time, torque_variance=1.0,
                     friction_rotational=friction_rotational, aspect_ratio=aspect_ratio), taus)


JUMP_MEAN_SQUARE = np.pi ** 2 / 3     # <u^2> of a jump's turn u, uniform in (-pi, pi)


def jump_heading_variance(rate, relaxation, taus) -> np.ndarray:
    """Heading-change variance [rad^2] over ``taus`` (T,) [t0] from heading jumps at ``rate``
    (1/t0), each a kick of the turning rate by relaxation x u that relaxes at ``relaxation``
    (1/t0), so turns the rod by u: rate <u^2> (tau - (1 - exp(-relaxation tau)) / relaxation)."""
    taus = np.asarray(taus, float)
    return rate * JUMP_MEAN_SQUARE * (taus + np.expm1(-relaxation * taus) / relaxation)


def mixture_cdf(variance, rate, tau_noise, tau, mean, x) -> np.ndarray:
    """CDF at ``x`` of a displacement over ``tau`` driven by piecewise-constant noise of
    ``variance`` relaxed at ``rate`` (the phase mixture of Gaussians of
    reduced2d.experiments.single.stationary_phase_variances), centred on ``mean``."""
    w, v = single.stationary_phase_variances(variance, rate, tau_noise, [tau])
    x = np.asarray(x, float)[..., None]
    return np.sum(w[0] * ndtr((x - mean) / np.sqrt(np.maximum(v[0], 1e-300))), axis=-1)

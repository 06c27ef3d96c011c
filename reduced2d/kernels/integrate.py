"""Forces on every rod and the time step of the 2D model: the reference kernels.

Rods stay in the caller's order here. Runs use :mod:`.engine`, which gives the same results
bit for bit with the rods in spatially sorted slots; these kernels are its reference and
serve the placement (:func:`accelerations` over any pair list).

State arrays (dimensionless): ``pos`` (N, 2) centres in d, ``vel`` (N, 2) in d/t0, ``theta``
(N,) axis angles in rad (the axis u = (cos, sin) points to the light end), ``omega`` (N,) in
1/t0, ``noise`` (N, 3) unit Gaussian numbers held constant over the noise correlation time
(axial drive, perpendicular drive, torque). Scalars come packed in ``coef`` (see the ``C_*``
indices of :mod:`.layout`). Mass 1, moment of inertia ``coef[C_INERTIA]``.

Loop order of one step (kick-drift, i.e. semi-implicit Euler): forces from the state at
step k, velocities updated with them, positions with the new velocities.
"""
import math

import numpy as np
from numba import prange

from ._jit import jit_parallel, jit_serial
from .forces import add_drive_and_substrate, add_wall, kick_drift, pair_entry
from .layout import (C_BOUNDARY, C_DAMPING, C_DRIVE, C_DRIVE_STD, C_DT, C_FRICTION_PAR, C_FRICTION_PERP,
                     C_FRICTION_ROT, C_HALF_CORE, C_INERTIA, C_MU, C_PERP_STD, C_RADIUS, C_SKIN,
                     C_STIFFNESS, C_TANGENTIAL, C_TORQUE_STD, C_WALL_MU, C_WALL_STIFFNESS)
from .neighbours import neighbour_list


@jit_parallel
def _axes(theta, ux, uy):
    for i in prange(theta.shape[0]):
        ux[i] = math.cos(theta[i])
        uy[i] = math.sin(theta[i])


@jit_parallel
def _pair_forces(pos, vel, omega, ux, uy, coef, row_start, neighbours, pair):
    """Contact of every listed pair (i, j), i < j, evaluated once: ``pair[m]`` holds the force
    on i (fx, fy), the torque on i and the torque on j; zeros without contact."""
    h = coef[C_HALF_CORE]
    reach2 = (2.0 * h + 1.0) ** 2
    for k in prange(pos.shape[0]):
        i = np.int64(k)
        xi = pos[i, 0]
        yi = pos[i, 1]
        for m in range(row_start[i], row_start[i + 1]):
            j = neighbours[m]
            xj = pos[j, 0]
            yj = pos[j, 1]
            pair[m, 0], pair[m, 1], pair[m, 2], pair[m, 3] = pair_entry(
                xi, yi, ux[i], uy[i], vel[i, 0], vel[i, 1], omega[i],
                xj, yj, ux[j], uy[j], vel[j, 0], vel[j, 1], omega[j],
                h, reach2, coef[C_STIFFNESS], coef[C_DAMPING], coef[C_MU], coef[C_TANGENTIAL])


@jit_parallel
def _gather(pos, vel, omega, noise, ux, uy, coef, row_start, rev_start, rev, pair, contacts,
            acc, alpha):
    h = coef[C_HALF_CORE]
    inertia = coef[C_INERTIA]
    for k in prange(pos.shape[0]):
        i = np.int64(k)
        fx = 0.0
        fy = 0.0
        tq = 0.0
        if contacts:
            # pairs (j, i) with j < i, then (i, j) with j > i: always in increasing j
            for q in range(rev_start[i], rev_start[i + 1]):
                m = rev[q]
                fx -= pair[m, 0]
                fy -= pair[m, 1]
                tq += pair[m, 3]
            for m in range(row_start[i], row_start[i + 1]):
                fx += pair[m, 0]
                fy += pair[m, 1]
                tq += pair[m, 2]
            fx, fy, tq = add_wall(fx, fy, tq, pos[i, 0], pos[i, 1], ux[i], uy[i], vel[i, 0], vel[i, 1],
                                  omega[i], h, coef[C_RADIUS], coef[C_WALL_STIFFNESS], coef[C_WALL_MU],
                                  coef[C_TANGENTIAL], coef[C_BOUNDARY])
        fx, fy, tq = add_drive_and_substrate(
            fx, fy, tq, ux[i], uy[i], vel[i, 0], vel[i, 1], omega[i], noise[i, 0], noise[i, 1], noise[i, 2],
            coef[C_DRIVE], coef[C_DRIVE_STD], coef[C_PERP_STD], coef[C_TORQUE_STD], coef[C_FRICTION_PAR],
            coef[C_FRICTION_PERP], coef[C_FRICTION_ROT])
        acc[i, 0] = fx
        acc[i, 1] = fy
        alpha[i] = tq / inertia


@jit_serial
def accelerations(pos, vel, theta, omega, noise, coef, nlist, contacts, acc, alpha):
    """Write the linear (N, 2) and angular (N,) accelerations of every rod into acc and alpha.

    ``nlist`` is the tuple returned by :func:`.neighbours.neighbour_list`. With ``contacts``
    False only the drive and the substrate friction act (free rods). Each pair is evaluated
    once; each rod then sums its pairs in increasing partner index, so the result does not
    depend on the number of threads nor on when the list was built (pairs out of reach
    contribute exact zeros), and the forces on the two rods of a pair are exact opposites.
    """
    n = pos.shape[0]
    row_start, neighbours, rev_start, rev = nlist
    ux = np.empty(n)
    uy = np.empty(n)
    _axes(theta, ux, uy)
    pair = np.empty((neighbours.shape[0], 4))
    if contacts:
        _pair_forces(pos, vel, omega, ux, uy, coef, row_start, neighbours, pair)
    _gather(pos, vel, omega, noise, ux, uy, coef, row_start, rev_start, rev, pair, contacts, acc, alpha)


@jit_parallel
def _kick_drift(pos, vel, theta, omega, acc, alpha, dt, ref_pos, ref_theta, half_core, moved):
    for i in prange(pos.shape[0]):
        pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], omega[i], theta[i] = kick_drift(
            pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], omega[i], theta[i], acc[i, 0], acc[i, 1], alpha[i], dt)
        dx = pos[i, 0] - ref_pos[i, 0]
        dy = pos[i, 1] - ref_pos[i, 1]
        moved[i] = math.sqrt(dx * dx + dy * dy) + half_core * abs(theta[i] - ref_theta[i])


@jit_serial
def advance(pos, vel, theta, omega, noise, coef, n_steps, contacts, nlist, ref_pos, ref_theta):
    """Advance the state in place by ``n_steps`` steps with the noise held fixed (reference of
    :func:`.engine.advance`, which runs use).

    The Verlet list ``nlist`` (built at ``ref_pos``, ``ref_theta``) is rebuilt whenever a
    point of some rod may have moved by half the skin since it was built. Pass a list whose
    ``row_start`` is empty to force a build. Returns the list and its reference state.
    """
    n = pos.shape[0]
    h = coef[C_HALF_CORE]
    skin = coef[C_SKIN]
    cutoff = 2.0 * h + 1.0 + skin
    acc = np.empty((n, 2))
    alpha = np.empty(n)
    moved = np.zeros(n)
    if contacts and nlist[0].shape[0] != n + 1:
        nlist = neighbour_list(pos, cutoff)
        ref_pos = pos.copy()
        ref_theta = theta.copy()
    for _ in range(n_steps):
        accelerations(pos, vel, theta, omega, noise, coef, nlist, contacts, acc, alpha)
        _kick_drift(pos, vel, theta, omega, acc, alpha, coef[C_DT], ref_pos, ref_theta, h, moved)
        if contacts and moved.max() > 0.5 * skin:
            nlist = neighbour_list(pos, cutoff)
            ref_pos = pos.copy()
            ref_theta = theta.copy()
    return nlist, ref_pos, ref_theta

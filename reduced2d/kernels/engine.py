"""The production time step of the 2D model: rods held in spatially sorted slots.

At every Verlet-list build the rods are put in the order of the cells of a grid over their
bounding box
(row-major, the rods of one cell by increasing index) and every per-rod array is copied into
that order, so the partners of a rod sit close to it in memory. Callers never see the order:
:func:`advance` reads the state from, and writes it back to, arrays in the caller's order.

The arithmetic is exactly that of the reference :func:`.integrate.advance`: each listed pair
(i, j) is evaluated once with i the smaller *original* index, and each rod sums its pairs in
increasing original partner index. Results are therefore bit-identical to the reference,
whatever the sort, the number of threads, or the steps at which the list is rebuilt.

Per-slot layout, one 64-byte line per rod: ``body[s] = (x, y, ux, uy, vx, vy, omega, theta)``.

One step is two parallel passes: (1) the contact of every listed pair, in a flat loop over
blocks of pairs written without branches (the compiler uses SIMD; IEEE operations give the
same result in every lane, and no fused multiply-add is allowed), each result stored in the
incident slots of both rods; (2) for every rod, one contiguous sum of its incident slots
(partners by increasing original index), the wall, drive and substrate forces, the
kick-drift update and the new axis. Both passes are split into one contiguous chunk per
thread, of equal numbers of pairs (1) and of equal estimated work (2).
"""
import math
from typing import NamedTuple

import numpy as np
from numba import prange

from ._jit import jit_parallel, jit_serial
from .forces import add_drive_and_substrate, add_wall, kick_drift, pair_entry
from .neighbours import grid, scan_cells, spatial_order
from .layout import (C_BOUNDARY, C_DAMPING, C_DRIVE, C_DRIVE_STD, C_DT, C_FRICTION_PAR, C_FRICTION_PERP,
                     C_FRICTION_ROT, C_HALF_CORE, C_INERTIA, C_MU, C_PERP_STD, C_RADIUS, C_SKIN,
                     C_STIFFNESS, C_TANGENTIAL, C_TORQUE_STD, C_WALL_MU, C_WALL_STIFFNESS)

B_X, B_Y, B_UX, B_UY, B_VX, B_VY, B_W, B_TH = 0, 1, 2, 3, 4, 5, 6, 7
BODY_WIDTH = 8

#: Work of one rod in pass (2), in units of the work of summing one pair entry.
ROD_WEIGHT = 12


#: Pairs per block of the pair pass: gathered into contiguous arrays, then computed in one
#: loop without branches (which the compiler turns into SIMD code).
BLOCK = 128


@jit_serial
def _pair_chunk(body, first, second, to_a, to_b, lo, hi, h, reach2, stiffness, damping, mu,
                tangential, inc):
    g = np.empty((14, BLOCK))
    out = np.empty((4, BLOCK))
    for m0 in range(lo, hi, BLOCK):
        nb = min(BLOCK, hi - m0)
        for k in range(nb):
            a = first[m0 + k]
            b = second[m0 + k]
            for q in range(7):
                g[q, k] = body[a, q]
                g[7 + q, k] = body[b, q]
        _block(g, out, nb, h, reach2, stiffness, damping, mu, tangential)
        for k in range(nb):
            p = to_a[m0 + k]
            inc[p, 0] = out[0, k]
            inc[p, 1] = out[1, k]
            inc[p, 2] = out[2, k]
            p = to_b[m0 + k]
            inc[p, 0] = -out[0, k]     # x - y is x + (-y) in IEEE arithmetic, bit for bit
            inc[p, 1] = -out[1, k]
            inc[p, 2] = out[3, k]


@jit_serial
def _block(g, out, nb, h, reach2, stiffness, damping, mu, tangential):
    """Contacts of the ``nb`` gathered pairs of a block: ``g`` rows 0-6 rod a, 7-13 rod b
    (x, y, ux, uy, vx, vy, omega); ``out`` rows fx, fy, torque on a, torque on b."""
    for k in range(nb):
        f0, f1, f2, f3 = pair_entry(g[0, k], g[1, k], g[2, k], g[3, k], g[4, k], g[5, k],
                                    g[6, k], g[7, k], g[8, k], g[9, k], g[10, k], g[11, k],
                                    g[12, k], g[13, k], h, reach2, stiffness, damping, mu,
                                    tangential)
        out[0, k] = f0
        out[1, k] = f1
        out[2, k] = f2
        out[3, k] = f3


@jit_serial
def _pair_pass_chunk(body, first, second, to_a, to_b, lo, hi, coef, inc):
    """Pass (1) for the pairs ``lo:hi``: for pair m of slots a = ``first[m]`` (smaller
    original index) and b = ``second[m]``, the force on a and the torque on a go to
    ``inc[to_a[m]]``, the force on b (its negative) and the torque on b to ``inc[to_b[m]]``."""
    h = coef[C_HALF_CORE]
    _pair_chunk(body, first, second, to_a, to_b, lo, hi, h, (2.0 * h + 1.0) ** 2,
                coef[C_STIFFNESS], coef[C_DAMPING], coef[C_MU], coef[C_TANGENTIAL], inc)


@jit_parallel
def pair_forces(body, first, second, to_a, to_b, bounds, coef, inc):
    """Pass (1) over every chunk ``bounds[c]:bounds[c+1]`` (:func:`_pair_pass_chunk`), in
    parallel."""
    for c in prange(bounds.shape[0] - 1):
        _pair_pass_chunk(body, first, second, to_a, to_b, bounds[c], bounds[c + 1], coef, inc)


@jit_serial
def _rod_chunk(body, noise, ref, coef, inc_start, inc, contacts, lo, hi):
    """Pass (2) for slots ``lo:hi``: the same operations, in the same order, as the reference
    ``_gather`` and ``_kick_drift``. Returns the largest distance a point of one of these rods
    may have moved since the build. (One loop body, no helper taking arrays: a helper inlined
    per rod would count references to its arrays on every call.)"""
    h = coef[C_HALF_CORE]
    radius = coef[C_RADIUS]
    wall_k = coef[C_WALL_STIFFNESS]
    wall_mu = coef[C_WALL_MU]
    boundary = coef[C_BOUNDARY]
    g_t = coef[C_TANGENTIAL]
    drive = coef[C_DRIVE]
    drive_std = coef[C_DRIVE_STD]
    perp_std = coef[C_PERP_STD]
    torque_std = coef[C_TORQUE_STD]
    g_par_c = coef[C_FRICTION_PAR]
    g_perp_c = coef[C_FRICTION_PERP]
    g_rot = coef[C_FRICTION_ROT]
    inertia = coef[C_INERTIA]
    dt = coef[C_DT]
    moved = 0.0
    for a in range(lo, hi):
        x = body[a, B_X]
        y = body[a, B_Y]
        ux = body[a, B_UX]
        uy = body[a, B_UY]
        vx = body[a, B_VX]
        vy = body[a, B_VY]
        w = body[a, B_W]
        fx = 0.0
        fy = 0.0
        tq = 0.0
        if contacts:
            # partners by increasing original index (see incident_slots)
            for p in range(inc_start[a], inc_start[a + 1]):
                fx += inc[p, 0]
                fy += inc[p, 1]
                tq += inc[p, 2]
            fx, fy, tq = add_wall(fx, fy, tq, x, y, ux, uy, vx, vy, w, h, radius, wall_k, wall_mu,
                                  g_t, boundary)
        fx, fy, tq = add_drive_and_substrate(fx, fy, tq, ux, uy, vx, vy, w, noise[a, 0], noise[a, 1],
                                             noise[a, 2], drive, drive_std, perp_std, torque_std,
                                             g_par_c, g_perp_c, g_rot)
        x, y, vx, vy, w, th = kick_drift(x, y, vx, vy, w, body[a, B_TH], fx, fy, tq / inertia, dt)
        body[a, B_X] = x
        body[a, B_Y] = y
        body[a, B_VX] = vx
        body[a, B_VY] = vy
        body[a, B_W] = w
        body[a, B_TH] = th
        dx = x - ref[a, 0]
        dy = y - ref[a, 1]
        moved = max(moved, math.sqrt(dx * dx + dy * dy) + h * abs(th - ref[a, 2]))
    # the new axes in a loop of their own: a libm call inside the loop above would make the
    # compiler save and restore its many live values around every call
    for a in range(lo, hi):
        th = body[a, B_TH]
        body[a, B_UX] = math.cos(th)
        body[a, B_UY] = math.sin(th)
    return moved


@jit_parallel
def rod_pass(body, noise, ref, coef, inc_start, inc, contacts, bounds, moved):
    """Pass (2) over slot chunks ``bounds[c]:bounds[c+1]``, in parallel; ``moved[c]`` gets the
    chunk's largest displacement since the build (see :func:`.integrate.advance`)."""
    for c in prange(bounds.shape[0] - 1):
        moved[c] = _rod_chunk(body, noise, ref, coef, inc_start, inc, contacts, bounds[c],
                              bounds[c + 1])


@jit_serial
def _chunks(weights_start, n_chunks):
    """Bounds of ``n_chunks`` contiguous ranges of items of about equal total weight, given the
    cumulative weights ``weights_start`` (length items + 1, starting at 0)."""
    n = weights_start.shape[0] - 1
    bounds = np.empty(n_chunks + 1, np.int64)
    bounds[0] = 0
    total = weights_start[n]
    for c in range(1, n_chunks):
        bounds[c] = np.searchsorted(weights_start, total * c / n_chunks)
    bounds[n_chunks] = n
    for c in range(1, n_chunks + 1):
        bounds[c] = min(max(bounds[c], bounds[c - 1]), n)
    return bounds


@jit_serial
def work_split(inc_start, n_chunks):
    """Chunk bounds of the pair pass (equal numbers of pairs) and of the rod pass (equal
    ``ROD_WEIGHT`` per rod plus one per incident entry)."""
    n = inc_start.shape[0] - 1
    m = inc_start[n] // 2
    pair_bounds = np.empty(n_chunks + 1, np.int64)
    for c in range(n_chunks + 1):
        pair_bounds[c] = (m * c) // n_chunks
    weights = np.empty(n + 1, np.int64)
    for a in range(n + 1):
        weights[a] = ROD_WEIGHT * a + inc_start[a]
    return pair_bounds, _chunks(weights, n_chunks)


@jit_serial
def incident_slots(row_start, first, rev_start, rev):
    """Where the pass (1) results go: rod a's entries are ``inc_start[a]:inc_start[a+1]``,
    first its pairs with rods of smaller original index (from ``rev``), then those with rods of
    larger index (its row), so one contiguous sum runs by increasing original partner index,
    as in the reference. Returns ``(inc_start, to_a, to_b)``."""
    n = row_start.shape[0] - 1
    m_total = first.shape[0]
    inc_start = row_start + rev_start
    to_a = np.empty(m_total, np.int32)
    to_b = np.empty(m_total, np.int32)
    for a in range(n):
        n_in = rev_start[a + 1] - rev_start[a]
        for m in range(row_start[a], row_start[a + 1]):
            to_a[m] = inc_start[a] + n_in + (m - row_start[a])
        for q in range(rev_start[a], rev_start[a + 1]):
            to_b[rev[q]] = inc_start[a] + (q - rev_start[a])
    return inc_start, to_a, to_b


@jit_serial
def build_list(body, slot_of, cutoff):
    """Re-sort the slots (``body`` and ``slot_of`` are permuted in place) and build the half
    Verlet list in the new slots. Returns ``(perm, src, row_start, first, second, rev_start,
    rev)``: the pairs of slot a with rods of larger original index are entries
    ``row_start[a]:row_start[a+1]`` (``first[m] == a``, partner ``second[m]``, by increasing
    original index); the entries m whose partner is a are ``rev[rev_start[a]:rev_start[a+1]]``
    by increasing original index of ``first[m]``."""
    n = body.shape[0]
    g = grid(body, cutoff)
    perm, src, cell_start, cell = spatial_order(body, slot_of, g)
    old = body.copy()
    for s in range(n):
        for q in range(BODY_WIDTH):
            body[s, q] = old[src[s], q]
        slot_of[perm[s]] = s
    row_start = np.zeros(n + 1, np.int64)
    second = np.empty(0, np.int32)
    cut2 = cutoff * cutoff
    scan_cells(body, perm, cell, cell_start, g[4], g[5], cut2, False, row_start, second)
    row_start = np.cumsum(row_start)
    m_total = row_start[n]
    second = np.empty(m_total, np.int32)
    scan_cells(body, perm, cell, cell_start, g[4], g[5], cut2, True, row_start, second)
    first = np.empty(m_total, np.int32)
    counts = np.zeros(n + 1, np.int64)
    for a in range(n):
        for m in range(row_start[a], row_start[a + 1]):
            first[m] = a
            counts[second[m] + 1] += 1
    rev_start = np.cumsum(counts)
    fill = rev_start[:-1].copy()
    rev = np.empty(m_total, np.int32)
    for i in range(n):
        a = slot_of[i]
        for m in range(row_start[a], row_start[a + 1]):
            b = second[m]
            rev[fill[b]] = m
            fill[b] += 1
    return perm, src, row_start, first, second, rev_start, rev


class SlotList(NamedTuple):
    """The Verlet list in sorted slots that :func:`advance` keeps between calls: slot s holds
    rod ``perm[s]``, rod i sits in slot ``slot_of[i]``; ``inc_start``, ``first``, ``second``,
    ``to_a``, ``to_b`` the pairs and incident slots of :func:`build_list` and
    :func:`incident_slots`; ``ref`` (N, 3) the slot positions and angles at the build."""

    perm: np.ndarray
    slot_of: np.ndarray
    inc_start: np.ndarray
    first: np.ndarray
    second: np.ndarray
    to_a: np.ndarray
    to_b: np.ndarray
    ref: np.ndarray


def empty_list():
    """A list that makes the next :func:`advance` build one."""
    i64 = np.zeros(0, np.int64)
    i32 = np.zeros(0, np.int32)
    return SlotList(i64, i64, i64, i32, i32, i32, i32, np.zeros((0, 3)))


@jit_serial
def _load(pos, vel, theta, omega, noise, perm, body, noise_s):
    for s in range(perm.shape[0]):
        i = perm[s]
        body[s, B_X] = pos[i, 0]
        body[s, B_Y] = pos[i, 1]
        body[s, B_UX] = math.cos(theta[i])
        body[s, B_UY] = math.sin(theta[i])
        body[s, B_VX] = vel[i, 0]
        body[s, B_VY] = vel[i, 1]
        body[s, B_W] = omega[i]
        body[s, B_TH] = theta[i]
        noise_s[s, 0] = noise[i, 0]
        noise_s[s, 1] = noise[i, 1]
        noise_s[s, 2] = noise[i, 2]


@jit_serial
def _store(body, perm, pos, vel, theta, omega):
    for s in range(perm.shape[0]):
        i = perm[s]
        pos[i, 0] = body[s, B_X]
        pos[i, 1] = body[s, B_Y]
        vel[i, 0] = body[s, B_VX]
        vel[i, 1] = body[s, B_VY]
        omega[i] = body[s, B_W]
        theta[i] = body[s, B_TH]


@jit_serial
def _reference(body, ref):
    for s in range(body.shape[0]):
        ref[s, 0] = body[s, B_X]
        ref[s, 1] = body[s, B_Y]
        ref[s, 2] = body[s, B_TH]


@jit_serial
def _rebuild(body, slot_of, cutoff):
    perm, src, row_start, first, second, rev_start, rev = build_list(body, slot_of, cutoff)
    inc_start, to_a, to_b = incident_slots(row_start, first, rev_start, rev)
    return perm, src, inc_start, first, second, to_a, to_b


def advance(pos, vel, theta, omega, noise, coef, n_steps, contacts, nlist, n_chunks):
    """Advance the state in place by ``n_steps`` steps with the noise held fixed; the same
    results, bit for bit, as :func:`.integrate.advance`.

    ``nlist`` is the :class:`SlotList` returned by the previous call (or :func:`empty_list`,
    or a list for another number of rods, to force a build). The list is rebuilt, and the slots re-sorted,
    whenever a point of some rod may have moved by half the skin since the build. Each pass is
    split into ``n_chunks`` pieces (pass the number of threads); the results do not depend on
    it. Returns the list.
    """
    return advance_recording(pos, vel, theta, omega, noise, coef, np.array([n_steps], np.int64), _NO_RECORD,
                             contacts, nlist, n_chunks, _NO_POSITIONS, _NO_ANGLES, 0)


#: The arguments of :func:`advance_recording` that record nothing (never written).
_NO_RECORD = np.zeros(1, np.bool_)
_NO_POSITIONS, _NO_ANGLES = np.empty((0, 0, 2)), np.empty((0, 0))


@jit_serial
def advance_recording(pos, vel, theta, omega, noise, coef, lengths, record, contacts, nlist, n_chunks,
                      out_pos, out_theta, first):
    """:func:`advance` by each of ``lengths`` (K,) steps in turn, the noise held, copying the
    positions and angles after every segment k with ``record[k]`` into ``out_pos[f]`` and
    ``out_theta[f]`` (f = ``first``, ``first + 1``, ...): the results of one :func:`advance`
    call per segment, bit for bit, without the cost of a call each. Returns the list."""
    n = pos.shape[0]
    h = coef[C_HALF_CORE]
    skin = coef[C_SKIN]
    cutoff = 2.0 * h + 1.0 + skin
    perm, slot_of, inc_start, first_slot, second, to_a, to_b, ref = nlist
    body = np.empty((n, BODY_WIDTH))
    noise_s = np.empty((n, 3))
    fresh = perm.shape[0] != n or not contacts
    if fresh:
        perm = np.arange(n)
        slot_of = np.arange(n)
    _load(pos, vel, theta, omega, noise, perm, body, noise_s)
    if contacts and fresh:
        perm, src, inc_start, first_slot, second, to_a, to_b = _rebuild(body, slot_of, cutoff)
        noise_s = noise_s[src].copy()
        ref = np.empty((n, 3))
        _reference(body, ref)
    elif not contacts:
        inc_start = np.zeros(n + 1, np.int64)
        ref = np.empty((n, 3))
        _reference(body, ref)
    n_chunks = max(1, min(n_chunks, n))
    pair_bounds, rod_bounds = work_split(inc_start, n_chunks)
    inc = np.empty((inc_start[n], 3))
    moved = np.zeros(n_chunks)
    f = first
    for segment in range(lengths.shape[0]):
        for _ in range(lengths[segment]):
            # one chunk: its passes called directly, not through a parallel region (whose entry
            # costs about 2 us a step, as much as the step of 200 free rods); with the bounds the
            # parallel passes give them (not constants), so that each chunk function is compiled once
            if contacts and n_chunks == 1:
                _pair_pass_chunk(body, first_slot, second, to_a, to_b, pair_bounds[0], pair_bounds[1], coef, inc)
            elif contacts:
                pair_forces(body, first_slot, second, to_a, to_b, pair_bounds, coef, inc)
            if n_chunks == 1:
                moved[0] = _rod_chunk(body, noise_s, ref, coef, inc_start, inc, contacts, rod_bounds[0],
                                      rod_bounds[1])
            else:
                rod_pass(body, noise_s, ref, coef, inc_start, inc, contacts, rod_bounds, moved)
            if contacts and moved.max() > 0.5 * skin:
                perm, src, inc_start, first_slot, second, to_a, to_b = _rebuild(body, slot_of, cutoff)
                noise_s = noise_s[src].copy()
                _reference(body, ref)
                pair_bounds, rod_bounds = work_split(inc_start, n_chunks)
                if inc.shape[0] < inc_start[n]:
                    inc = np.empty((inc_start[n] + inc_start[n] // 8, 3))
        if record[segment]:
            _store(body, perm, pos, vel, theta, omega)
            for i in range(n):
                out_pos[f, i, 0] = pos[i, 0]
                out_pos[f, i, 1] = pos[i, 1]
                out_theta[f, i] = theta[i]
            f += 1
    _store(body, perm, pos, vel, theta, omega)
    return SlotList(perm, slot_of, inc_start, first_slot, second, to_a, to_b, ref)

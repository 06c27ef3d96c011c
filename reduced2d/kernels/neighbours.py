"""Cell lists and Verlet neighbour lists of rod centres (cost linear in N)."""
import math

import numpy as np

from ._jit import jit_parallel, jit_serial
from numba import prange


@jit_serial
def cell_list(pos, origin, cell_size, n_cells):
    """Counting sort of rods into an ``n_cells x n_cells`` square grid.

    ``pos``: (N, 2) centres (d). Returns ``cell_of`` (N,), ``start`` (n_cells^2 + 1,) and
    ``order`` (N,): the rods of cell k are ``order[start[k]:start[k+1]]``, in index order.
    Rods outside the grid are put in its border cells.
    """
    n = pos.shape[0]
    cell_of = np.empty(n, np.int64)
    counts = np.zeros(n_cells * n_cells + 1, np.int64)
    for i in range(n):
        cx = int(math.floor((pos[i, 0] - origin) / cell_size))
        cy = int(math.floor((pos[i, 1] - origin) / cell_size))
        cx = min(max(cx, 0), n_cells - 1)
        cy = min(max(cy, 0), n_cells - 1)
        k = cy * n_cells + cx
        cell_of[i] = k
        counts[k + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        k = cell_of[i]
        order[fill[k]] = i
        fill[k] += 1
    return cell_of, start, order


@jit_parallel
def _scan_neighbours(pos, cutoff, cell_of, start, order, n_cells, fill, row_start, neighbours):
    """One pass over the partners j > i of every rod i within ``cutoff``: without ``fill``,
    write their number into ``row_start[i + 1]``; with ``fill``, write them, sorted, into
    ``neighbours`` from ``row_start[i]`` on."""
    n = pos.shape[0]
    cut2 = cutoff * cutoff
    for i in prange(n):
        k = cell_of[i]
        kx = k % n_cells
        ky = k // n_cells
        c = row_start[i] if fill else 0
        for qy in range(max(ky - 1, 0), min(ky + 2, n_cells)):
            for qx in range(max(kx - 1, 0), min(kx + 2, n_cells)):
                q = qy * n_cells + qx
                for m in range(start[q], start[q + 1]):
                    j = order[m]
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    if j > i and dx * dx + dy * dy < cut2:
                        if fill:
                            neighbours[c] = j
                        c += 1
        if not fill:
            row_start[i + 1] = c
            continue
        # insertion sort of the row: the force sum then runs in index order, whenever the
        # list was built, which keeps runs bit-for-bit reproducible
        lo = row_start[i]
        for a in range(lo + 1, c):
            v = neighbours[a]
            b = a - 1
            while b >= lo and neighbours[b] > v:
                neighbours[b + 1] = neighbours[b]
                b -= 1
            neighbours[b + 1] = v


@jit_serial
def _reverse(n, row_start, neighbours):
    """For each rod j, the list entries m with ``neighbours[m] == j``, by increasing first rod."""
    counts = np.zeros(n + 1, np.int64)
    for m in range(neighbours.shape[0]):
        counts[neighbours[m] + 1] += 1
    rev_start = np.cumsum(counts)
    fill = rev_start[:-1].copy()
    rev = np.empty(neighbours.shape[0], np.int64)
    for i in range(n):
        for m in range(row_start[i], row_start[i + 1]):
            j = neighbours[m]
            rev[fill[j]] = m
            fill[j] += 1
    return rev_start, rev


@jit_serial
def neighbour_list(pos, cutoff, half_width):
    """Half Verlet list: every pair i < j with ``|r_j - r_i| < cutoff``, rows sorted by j.

    ``pos``: (N, 2) centres (d) inside the square ``[-half_width, half_width]^2``.
    Returns ``(row_start, neighbours, rev_start, rev)``: the partners j > i of rod i are
    ``neighbours[row_start[i]:row_start[i+1]]``; the entries m of the pairs (k, i) with
    k < i are ``rev[rev_start[i]:rev_start[i+1]]``, by increasing k.
    """
    n_cells = max(int(math.floor(2.0 * half_width / cutoff)), 1)
    cell_size = 2.0 * half_width / n_cells
    cell_of, start, order = cell_list(pos, -half_width, cell_size, n_cells)
    n = pos.shape[0]
    row_start = np.zeros(n + 1, np.int64)
    neighbours = np.empty(0, np.int64)
    _scan_neighbours(pos, cutoff, cell_of, start, order, n_cells, False, row_start, neighbours)
    row_start = np.cumsum(row_start)
    neighbours = np.empty(row_start[-1], np.int64)
    _scan_neighbours(pos, cutoff, cell_of, start, order, n_cells, True, row_start, neighbours)
    rev_start, rev = _reverse(n, row_start, neighbours)
    return row_start, neighbours, rev_start, rev

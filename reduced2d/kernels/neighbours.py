"""The cell grid over the rods' bounding box, the spatial order of rods by cell and the cell scan for neighbours (cost
linear in N): the production engine's sorted-slot list and the reference kernels' Verlet
list are both built with them."""
import math

import numpy as np

from numba import prange

from ._jit import jit_inline, jit_parallel, jit_serial


#: the most cells per rod: sparse rods get wider cells (31 rods around a wall 1000 d away
#: would otherwise be scanned over a million cells of the cutoff's width)
MAX_CELLS_PER_ROD = 4


@jit_serial
def grid(xy, cutoff):
    """``(x0, y0, cell_x, cell_y, nx, ny)``: the grid of nx x ny cells over the bounding box of
    the rods' centres (``xy`` (N, >= 2), x and y in the first two columns; lower corner
    (x0, y0), d), every cell at least ``cutoff`` wide in both directions and at most
    MAX_CELLS_PER_ROD * N cells (the cells widen for sparse rods)."""
    n = xy.shape[0]
    x0, x1, y0, y1 = xy[0, 0], xy[0, 0], xy[0, 1], xy[0, 1]
    for s in range(1, n):
        x0, x1 = min(x0, xy[s, 0]), max(x1, xy[s, 0])
        y0, y1 = min(y0, xy[s, 1]), max(y1, xy[s, 1])
    wx = max(x1 - x0, cutoff)
    wy = max(y1 - y0, cutoff)
    side = max(cutoff, math.sqrt(wx * wy / (MAX_CELLS_PER_ROD * n)))
    nx = max(int(math.floor(wx / side)), 1)
    ny = max(int(math.floor(wy / side)), 1)
    return x0, y0, wx / nx, wy / ny, nx, ny


@jit_inline
def _cell(x, y, g):
    """Row-major index of the cell of grid ``g`` (:func:`grid`) holding (x, y); points outside
    go to the border cells."""
    x0, y0, cell_x, cell_y, nx, ny = g
    cx = min(max(int(math.floor((x - x0) / cell_x)), 0), nx - 1)
    cy = min(max(int(math.floor((y - y0) / cell_y)), 0), ny - 1)
    return cy * nx + cx


@jit_serial
def spatial_order(xy, slot_of, g):
    """The new slot order of the rods: by cell of grid ``g`` (:func:`grid`; row-major), the
    rods of a cell by increasing original index. ``xy`` (N, >= 2): x, y of the rods in their
    current slots in the first two columns; ``slot_of[i]`` is the current slot of rod i.
    Returns ``(perm, src, cell_start, cell)``: new slot s holds rod ``perm[s]``, now at slot
    ``src[s]``; the rods of cell k fill the new slots ``cell_start[k]:cell_start[k+1]``;
    ``cell[s]`` is the cell of new slot s."""
    n = xy.shape[0]
    n_total = g[4] * g[5]
    cell = np.empty(n, np.int64)
    counts = np.zeros(n_total + 1, np.int64)
    for s in range(n):
        k = _cell(xy[s, 0], xy[s, 1], g)
        cell[s] = k
        counts[k + 1] += 1
    cell_start = np.cumsum(counts)
    fill = cell_start[:-1].copy()
    perm = np.empty(n, np.int64)
    src = np.empty(n, np.int64)
    for i in range(n):
        s = slot_of[i]
        k = cell[s]
        perm[fill[k]] = i
        src[fill[k]] = s
        fill[k] += 1
    return perm, src, cell_start, cell[src]


@jit_parallel
def scan_cells(xy, perm, cell, cell_start, nx, ny, cut2, fill, row_start, second):
    """For rods in the slots of :func:`spatial_order` (``xy`` their x, y in the first two
    columns, ``cell`` their cells of a grid of nx x ny cells): partners b of every slot a with ``perm[b] > perm[a]``
    within the cutoff (squared: ``cut2``): counted into
    ``row_start[a + 1]`` (``fill`` False) or written into ``second`` from ``row_start[a]``,
    sorted by original index (``fill`` True)."""
    n = xy.shape[0]
    for a in prange(n):
        xa = xy[a, 0]
        ya = xy[a, 1]
        ia = perm[a]
        k = cell[a]
        kx = k % nx
        ky = k // nx
        c = row_start[a] if fill else 0
        for qy in range(max(ky - 1, 0), min(ky + 2, ny)):
            q0 = qy * nx + max(kx - 1, 0)
            q1 = qy * nx + min(kx + 2, nx)
            for b in range(cell_start[q0], cell_start[q1]):
                dx = xy[b, 0] - xa
                dy = xy[b, 1] - ya
                if perm[b] > ia and dx * dx + dy * dy < cut2:
                    if fill:
                        second[c] = b
                    c += 1
        if not fill:
            row_start[a + 1] = c
            continue
        lo = row_start[a]
        for p in range(lo + 1, c):
            v = second[p]
            key = perm[v]
            r = p - 1
            while r >= lo and perm[second[r]] > key:
                second[r + 1] = second[r]
                r -= 1
            second[r + 1] = v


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
def neighbour_list(pos, cutoff):
    """Half Verlet list: every pair i < j with ``|r_j - r_i| < cutoff``, rows sorted by j.

    ``pos``: (N, 2) centres (d), anywhere (the grid covers their bounding box).
    Returns ``(row_start, neighbours, rev_start, rev)``: the partners j > i of rod i are
    ``neighbours[row_start[i]:row_start[i+1]]``; the entries m of the pairs (k, i) with
    k < i are ``rev[rev_start[i]:rev_start[i+1]]``, by increasing k. The same cell scan as
    the production engine's (:func:`scan_cells`), in the rods' own order.
    """
    n = pos.shape[0]
    g = grid(pos, cutoff)
    perm, src, cell_start, cell = spatial_order(pos, np.arange(n), g)
    xy = np.empty((n, 2))
    for s in range(n):
        xy[s, 0] = pos[src[s], 0]
        xy[s, 1] = pos[src[s], 1]
    slot_start = np.zeros(n + 1, np.int64)
    found = np.empty(0, np.int32)            # slots, as the engine's list holds them: one scan compiled
    scan_cells(xy, perm, cell, cell_start, g[4], g[5], cutoff * cutoff, False, slot_start, found)
    slot_start = np.cumsum(slot_start)
    found = np.empty(slot_start[n], np.int32)
    scan_cells(xy, perm, cell, cell_start, g[4], g[5], cutoff * cutoff, True, slot_start, found)
    row_start = np.zeros(n + 1, np.int64)
    for s in range(n):
        row_start[perm[s] + 1] = slot_start[s + 1] - slot_start[s]
    row_start = np.cumsum(row_start)
    neighbours = np.empty(row_start[n], np.int64)
    for s in range(n):
        i = perm[s]
        for q in range(slot_start[s + 1] - slot_start[s]):
            neighbours[row_start[i] + q] = perm[found[slot_start[s] + q]]
    rev_start, rev = _reverse(n, row_start, neighbours)
    return row_start, neighbours, rev_start, rev

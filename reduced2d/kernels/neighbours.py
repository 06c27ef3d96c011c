"""The cell grid, the spatial order of rods by cell and the cell scan for neighbours (cost
linear in N): the production engine's sorted-slot list and the reference kernels' Verlet
list are both built with them."""
import math

import numpy as np

from numba import prange

from ._jit import jit_inline, jit_parallel, jit_serial


@jit_serial
def grid(half_width, cutoff):
    """(cells per side, cell side) of the square grid over ``[-half_width, half_width]^2``
    whose cells are at least ``cutoff`` wide."""
    n_cells = max(int(math.floor(2.0 * half_width / cutoff)), 1)
    return n_cells, 2.0 * half_width / n_cells


@jit_inline
def _cell(x, y, origin, cell_size, n_cells):
    """Row-major index of the cell holding (x, y); points outside go to the border cells."""
    cx = int(math.floor((x - origin) / cell_size))
    cy = int(math.floor((y - origin) / cell_size))
    cx = min(max(cx, 0), n_cells - 1)
    cy = min(max(cy, 0), n_cells - 1)
    return cy * n_cells + cx


@jit_serial
def spatial_order(xy, slot_of, half_width, cutoff):
    """The new slot order of the rods: by grid cell (row-major; cells of side at least
    ``cutoff`` over ``[-half_width, half_width]^2``), the rods of a cell by increasing original
    index. ``xy`` (N, >= 2): x, y of the rods in their current slots in the first two columns;
    ``slot_of[i]`` is the current slot of rod i. Returns ``(perm, src, cell_start, cell)``:
    new slot s holds rod ``perm[s]``, now at slot ``src[s]``; the rods of cell k fill the new
    slots ``cell_start[k]:cell_start[k+1]``; ``cell[s]`` is the cell of new slot s."""
    n = xy.shape[0]
    n_cells, cell_size = grid(half_width, cutoff)
    cell = np.empty(n, np.int64)
    counts = np.zeros(n_cells * n_cells + 1, np.int64)
    for s in range(n):
        k = _cell(xy[s, 0], xy[s, 1], -half_width, cell_size, n_cells)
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
def scan_cells(xy, perm, cell, cell_start, n_cells, cut2, fill, row_start, second):
    """For rods in the slots of :func:`spatial_order` (``xy`` their x, y in the first two
    columns, ``cell`` their cells): partners b of every slot a with ``perm[b] > perm[a]``
    within the cutoff (squared: ``cut2``): counted into
    ``row_start[a + 1]`` (``fill`` False) or written into ``second`` from ``row_start[a]``,
    sorted by original index (``fill`` True)."""
    n = xy.shape[0]
    for a in prange(n):
        xa = xy[a, 0]
        ya = xy[a, 1]
        ia = perm[a]
        k = cell[a]
        kx = k % n_cells
        ky = k // n_cells
        c = row_start[a] if fill else 0
        for qy in range(max(ky - 1, 0), min(ky + 2, n_cells)):
            q0 = qy * n_cells + max(kx - 1, 0)
            q1 = qy * n_cells + min(kx + 2, n_cells)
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
def neighbour_list(pos, cutoff, half_width):
    """Half Verlet list: every pair i < j with ``|r_j - r_i| < cutoff``, rows sorted by j.

    ``pos``: (N, 2) centres (d) inside the square ``[-half_width, half_width]^2``.
    Returns ``(row_start, neighbours, rev_start, rev)``: the partners j > i of rod i are
    ``neighbours[row_start[i]:row_start[i+1]]``; the entries m of the pairs (k, i) with
    k < i are ``rev[rev_start[i]:rev_start[i+1]]``, by increasing k. The same cell scan as
    the production engine's (:func:`scan_cells`), in the rods' own order.
    """
    n = pos.shape[0]
    n_cells, _ = grid(half_width, cutoff)
    perm, src, cell_start, cell = spatial_order(pos, np.arange(n), half_width, cutoff)
    xy = np.empty((n, 2))
    for s in range(n):
        xy[s, 0] = pos[src[s], 0]
        xy[s, 1] = pos[src[s], 1]
    slot_start = np.zeros(n + 1, np.int64)
    found = np.empty(0, np.int64)
    scan_cells(xy, perm, cell, cell_start, n_cells, cutoff * cutoff, False, slot_start, found)
    slot_start = np.cumsum(slot_start)
    found = np.empty(slot_start[n], np.int64)
    scan_cells(xy, perm, cell, cell_start, n_cells, cutoff * cutoff, True, slot_start, found)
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

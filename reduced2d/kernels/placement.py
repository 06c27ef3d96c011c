"""Random sequential addition of rods inside a circular wall (exactly overlap-free)."""
import math

import numpy as np

from ._jit import jit_serial
from .geometry import closest_points

#: Most rods one grid cell (side A_r d) may hold: the projected area bounds it well below this.
CELL_CAPACITY = 32


@jit_serial
def sequential_addition(n, half_core, radius, trial_r, trial_phi, trial_theta, pos, theta, placed,
                        cells, counts, n_cells):
    """Try to add rods at the trial positions (polar ``trial_r``, ``trial_phi``, heading
    ``trial_theta``) until ``n`` are placed; a trial is kept when its axis is at least 1 d from
    every placed rod's axis. Fills ``pos`` (n, 2) and ``theta`` (n,) from index ``placed``;
    ``cells`` (n_cells^2, CELL_CAPACITY) and ``counts`` hold the grid. Returns the new count."""
    size = 2.0 * radius / n_cells
    for k in range(trial_r.shape[0]):
        if placed == n:
            break
        x = trial_r[k] * math.cos(trial_phi[k])
        y = trial_r[k] * math.sin(trial_phi[k])
        ux = math.cos(trial_theta[k])
        uy = math.sin(trial_theta[k])
        cx = min(max(int((x + radius) / size), 0), n_cells - 1)
        cy = min(max(int((y + radius) / size), 0), n_cells - 1)
        free = True
        for qy in range(max(cy - 1, 0), min(cy + 2, n_cells)):
            for qx in range(max(cx - 1, 0), min(cx + 2, n_cells)):
                q = qy * n_cells + qx
                for m in range(counts[q]):
                    j = cells[q, m]
                    vx = math.cos(theta[j])
                    vy = math.sin(theta[j])
                    s, t = closest_points(x, y, ux, uy, half_core, pos[j, 0], pos[j, 1], vx, vy, half_core)
                    dx = x + s * ux - pos[j, 0] - t * vx
                    dy = y + s * uy - pos[j, 1] - t * vy
                    if dx * dx + dy * dy < 1.0:
                        free = False
                        break
                if not free:
                    break
            if not free:
                break
        q = cy * n_cells + cx
        if free and counts[q] < cells.shape[1]:
            pos[placed, 0] = x
            pos[placed, 1] = y
            theta[placed] = trial_theta[k]
            cells[q, counts[q]] = placed
            counts[q] += 1
            placed += 1
    return placed


def grid_for(radius, half_core):
    """Cells per side of the grid used by :func:`sequential_addition` and its empty arrays."""
    n_cells = max(1, int(2.0 * radius / (2.0 * half_core + 1.0)))
    return n_cells, np.zeros((n_cells * n_cells, CELL_CAPACITY), np.int64), np.zeros(n_cells * n_cells, np.int64)

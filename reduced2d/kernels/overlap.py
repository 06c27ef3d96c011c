"""Largest overlap between rods, and of rods with the wall (for placement and checks)."""
import math

from ._jit import jit_serial
from .geometry import closest_points


@jit_serial
def max_overlap(pos, theta, half_core, radius, row_start, neighbours):
    """Largest overlap (d) of any rod pair in the half Verlet list (``row_start``,
    ``neighbours`` of :func:`.neighbours.neighbour_list`), or of a rod end with the wall.

    ``pos`` (N, 2) and ``theta`` (N,) as in :mod:`.integrate`; 0 when nothing overlaps.
    """
    worst = 0.0
    for i in range(pos.shape[0]):
        ux = math.cos(theta[i])
        uy = math.sin(theta[i])
        for end in (-1.0, 1.0):
            px = pos[i, 0] + end * half_core * ux
            py = pos[i, 1] + end * half_core * uy
            worst = max(worst, math.sqrt(px * px + py * py) + 0.5 - radius)
        for m in range(row_start[i], row_start[i + 1]):
            j = neighbours[m]
            vx = math.cos(theta[j])
            vy = math.sin(theta[j])
            s, t = closest_points(pos[i, 0], pos[i, 1], ux, uy, half_core,
                                  pos[j, 0], pos[j, 1], vx, vy, half_core)
            dx = pos[i, 0] + s * ux - pos[j, 0] - t * vx
            dy = pos[i, 1] + s * uy - pos[j, 1] - t * vy
            worst = max(worst, 1.0 - math.sqrt(dx * dx + dy * dy))
    return worst

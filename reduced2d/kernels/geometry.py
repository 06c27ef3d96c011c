"""Closest points between the axes of two spherocylinders (2D segments).

A rod's axis is the segment ``c + s u``, ``s`` in ``[-h, h]``, with ``c`` its centre, ``u`` its
unit axis and ``h`` half the core length (``(A_r - 1) d / 2``). Lengths in units of d.
"""
from ._jit import jit_inline

#: sin^2 of the angle below which two axes are treated as parallel.
PARALLEL_SIN2 = 1e-10


@jit_inline
def _clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@jit_inline
def closest_points(ax, ay, ux, uy, h1, bx, by, vx, vy, h2):
    """Parameters ``(s, t)`` of the closest points ``a + s u`` and ``b + t v`` of two segments.

    ``u`` and ``v`` are unit vectors; ``s`` lies in ``[-h1, h1]`` and ``t`` in ``[-h2, h2]``.
    For parallel axes whose projections overlap, the points are taken at the middle of the
    overlap, so that a side-by-side contact exerts no spurious torque.

    Written without branches: every case is computed and the answer selected (selects only,
    no jumps), so that a loop over pairs vectorises; the unselected cases may be inf or nan.
    """
    wx = ax - bx
    wy = ay - by
    c = ux * vx + uy * vy
    e = ux * wx + uy * wy
    f = vx * wx + vy * wy
    denom = 1.0 - c * c
    s_gen = _clamp((c * f - e) / denom, -h1, h1)   # inf or nan when parallel: not selected
    # parallel: b projects to -e on axis 1; segment 2 covers [-e - h2, -e + h2] there
    lo = max(-h1, -e - h2)
    hi = min(h1, -e + h2)
    s_far = h1 if -e - h2 > h1 else -h1
    s_par = 0.5 * (lo + hi) if lo <= hi else s_far
    s = s_gen if denom > PARALLEL_SIN2 else s_par
    t = f + s * c
    below = t < -h2
    above = t > h2
    t_end = -h2 if below else h2
    s_end = _clamp(t_end * c - e, -h1, h1)
    clamped = below | above
    return (s_end if clamped else s), (t_end if clamped else t)

"""Force laws of the 2D model and its kick-drift update, as small scalar functions apart from
the loops that use them: the reference kernels and the production engine call the same ones,
in the same order, so they give the same bits.

Dimensionless units: length d, mass m, time t0 = sqrt(d/g), force m g.
"""
import math

from ._jit import jit_inline
from .geometry import closest_points


@jit_inline
def hertz_normal_force(overlap, overlap_rate, stiffness, damping):
    """Hertzian spring-dashpot normal force ``k d^(3/2) + g_n d^(1/2) d'``, never attractive.

    ``overlap`` d (> 0) and ``overlap_rate`` d' (positive while approaching) in d and d/t0;
    ``stiffness`` k_n in m g d^(-3/2); ``damping`` g_n in m g t0 d^(-3/2). Returns m g.
    """
    root = math.sqrt(overlap)
    force = root * (stiffness * overlap + damping * overlap_rate)
    return force if force > 0.0 else 0.0


@jit_inline
def hertz_energy(overlap, stiffness):
    """Elastic energy ``2/5 k_n d^(5/2)`` of the Hertz spring (m g d); its derivative is the force."""
    return 0.4 * stiffness * overlap * overlap * math.sqrt(overlap)


@jit_inline
def coulomb_friction_magnitude(slip_speed, normal_force, mu, tangential_damping):
    """Dynamic Coulomb friction ``min(mu F_n, g_t |v_t|)`` (m g), regularised at small slip.

    Below the slip speed ``mu F_n / g_t`` the force is viscous, which removes the
    discontinuity of the Coulomb law at zero slip.
    """
    viscous = tangential_damping * slip_speed
    cap = mu * normal_force
    return viscous if viscous < cap else cap


@jit_inline
def rod_contact(xa, ya, ua_x, ua_y, vxa, vya, wa, xb, yb, ub_x, ub_y, vxb, vyb, wb,
                half_core, stiffness, damping, mu, tangential_damping):
    """Contact force on rod a from rod b, and the point where it acts.

    Rods: centres (x, y), unit axes u, velocities v (d/t0), angular velocities w (1/t0);
    both of core half-length ``half_core`` and diameter 1. Virtual spheres of diameter 1 sit
    at the closest points of the two axes: a Hertz spring-dashpot along their line of
    centres and dynamic Coulomb friction across it. Returns ``(fx, fy, cx, cy)``: the force
    on a (m g) and the contact point, midway between the two closest points; all four zero
    without contact. The force on b is exactly ``(-fx, -fy)`` at the same point.

    Written without branches (every case computed, the answer selected) so that the
    production engine's loop over pairs vectorises; the same function serves the reference
    kernels, the production engine and the tests.
    """
    s, t = closest_points(xa, ya, ua_x, ua_y, half_core, xb, yb, ub_x, ub_y, half_core)
    pax = xa + s * ua_x
    pay = ya + s * ua_y
    pbx = xb + t * ub_x
    pby = yb + t * ub_y
    dx = pax - pbx
    dy = pay - pby
    dist2 = dx * dx + dy * dy
    touch = not (dist2 >= 1.0)
    dist = math.sqrt(dist2)
    apart = dist > 1e-12
    nx = dx / dist if apart else -ua_y             # axes cross: push a along its own normal
    ny = dy / dist if apart else ua_x
    cx = 0.5 * (pax + pbx)
    cy = 0.5 * (pay + pby)
    # velocities of the material points of a and b at the contact point
    rvx = (vxa - wa * (cy - ya)) - (vxb - wb * (cy - yb))
    rvy = (vya + wa * (cx - xa)) - (vyb + wb * (cx - xb))
    vn = rvx * nx + rvy * ny
    fn = hertz_normal_force(1.0 - dist, -vn, stiffness, damping)   # nan without contact: not selected
    fx = fn * nx
    fy = fn * ny
    tvx = rvx - vn * nx
    tvy = rvy - vn * ny
    slip = math.sqrt(tvx * tvx + tvy * tvy)
    ft = coulomb_friction_magnitude(slip, fn, mu, tangential_damping) / slip
    rubs = (slip > 0.0) & (fn > 0.0)
    fx_r = fx - ft * tvx
    fy_r = fy - ft * tvy
    fx = fx_r if rubs else fx
    fy = fy_r if rubs else fy
    return ((fx if touch else 0.0), (fy if touch else 0.0), (cx if touch else 0.0),
            (cy if touch else 0.0))


@jit_inline
def pair_entry(xa, ya, ua_x, ua_y, vxa, vya, wa, xb, yb, ub_x, ub_y, vxb, vyb, wb,
               half_core, reach2, stiffness, damping, mu, tangential_damping):
    """What a listed pair (a, b) contributes, rod a the one of smaller original index: the
    force on a (fx, fy), the torque on a and the torque on b (about their centres); zeros
    when the centres are at least sqrt(reach2) apart or the rods do not touch."""
    ddx = xb - xa
    ddy = yb - ya
    near = ddx * ddx + ddy * ddy < reach2
    fx, fy, cx, cy = rod_contact(xa, ya, ua_x, ua_y, vxa, vya, wa, xb, yb, ub_x, ub_y, vxb, vyb, wb,
                                 half_core, stiffness, damping, mu, tangential_damping)
    tq_a = (cx - xa) * fy - (cy - ya) * fx
    tq_b = (cy - yb) * fx - (cx - xb) * fy
    return ((fx if near else 0.0), (fy if near else 0.0),
            (tq_a if near else 0.0), (tq_b if near else 0.0))


#: boundary codes of the kernels (coefficient BOUNDARY): the circle of radius R about the
#: origin (the container), the straight wall x = R (outward normal +x), no wall
CIRCLE, LINE, NO_WALL = 0.0, 1.0, 2.0


@jit_inline
def wall_contact(px, py, radius, stiffness, boundary=CIRCLE):
    """Elastic Hertz force (m g) on a rod end at (px, py) from the wall: with ``boundary``
    CIRCLE the circular wall of radius R (overlap ``|p| + 1/2 - R``, the force radial, so no
    torque about the container's centre), with LINE the straight wall x = R (overlap
    ``px + 1/2 - R``, the force along -x), with NO_WALL none. The end is a half-sphere of
    diameter 1.
    """
    if boundary == NO_WALL:
        return 0.0, 0.0
    if boundary == LINE:
        overlap = px + 0.5 - radius
        if overlap <= 0.0:
            return 0.0, 0.0
        return -stiffness * overlap * math.sqrt(overlap), 0.0
    rho = math.sqrt(px * px + py * py)
    overlap = rho + 0.5 - radius
    if overlap <= 0.0:
        return 0.0, 0.0
    f = stiffness * overlap * math.sqrt(overlap) / rho
    return -f * px, -f * py


@jit_inline
def add_wall(fx, fy, tq, x, y, ux, uy, vx, vy, w, half_core, radius, stiffness, mu, tangential_damping,
             boundary=CIRCLE):
    """``(fx, fy, tq)`` plus the wall's force on both end caps of the rod at (x, y) with axis
    (ux, uy), velocity (vx, vy) and spin w, and its torque about the rod's centre (each end
    added in turn): the elastic normal force of ``wall_contact`` (the wall ``boundary``) and, with ``mu`` > 0,
    dynamic Coulomb friction against the slip of the end along the wall,
    ``coulomb_friction_magnitude`` with ``tangential_damping`` (nothing is computed at mu = 0,
    the frictionless wall)."""
    for end in (-1.0, 1.0):
        px = x + end * half_core * ux
        py = y + end * half_core * uy
        wfx, wfy = wall_contact(px, py, radius, stiffness, boundary)
        if mu > 0.0 and (wfx != 0.0 or wfy != 0.0):
            fn = math.sqrt(wfx * wfx + wfy * wfy)
            nx = wfx / fn
            ny = wfy / fn
            evx = vx - w * (py - y)                 # velocity of the end's material point
            evy = vy + w * (px - x)
            vn = evx * nx + evy * ny
            tvx = evx - vn * nx
            tvy = evy - vn * ny
            slip = math.sqrt(tvx * tvx + tvy * tvy)
            if slip > 0.0:
                ft = coulomb_friction_magnitude(slip, fn, mu, tangential_damping) / slip
                wfx -= ft * tvx
                wfy -= ft * tvy
        fx += wfx
        fy += wfy
        tq += (px - x) * wfy - (py - y) * wfx
    return fx, fy, tq


@jit_inline
def add_drive_and_substrate(fx, fy, tq, ux, uy, vx, vy, w, n_axial, n_perp, n_torque, drive, drive_std,
                            perp_std, torque_std, friction_par, friction_perp, friction_rot):
    """``(fx, fy, tq)`` plus the random drive (mean ``drive`` + ``drive_std`` n_axial along the
    axis toward the light end, ``perp_std`` n_perp across it, torque ``torque_std`` n_torque)
    and the substrate friction (anisotropic: ``friction_par`` along the axis, ``friction_perp``
    across it, ``friction_rot`` on the spin w); n_* are the held unit Gaussian numbers."""
    f_par = drive + drive_std * n_axial
    f_perp = perp_std * n_perp
    fx += f_par * ux - f_perp * uy
    fy += f_par * uy + f_perp * ux
    v_par = vx * ux + vy * uy
    v_perp = -vx * uy + vy * ux
    g_par = friction_par * v_par
    g_perp = friction_perp * v_perp
    fx -= g_par * ux - g_perp * uy
    fy -= g_par * uy + g_perp * ux
    tq += torque_std * n_torque - friction_rot * w
    return fx, fy, tq


@jit_inline
def kick_drift(x, y, vx, vy, w, theta, fx, fy, alpha, dt):
    """One semi-implicit Euler step of unit mass: velocities from the forces, then positions
    from the new velocities. Returns (x, y, vx, vy, w, theta)."""
    vx += dt * fx
    vy += dt * fy
    w += dt * alpha
    x += dt * vx
    y += dt * vy
    theta += dt * w
    return x, y, vx, vy, w, theta

"""Force laws: Hertz spring against its energy, the pair force and torque against finite
differences of the pair energy, Coulomb cap, wall."""
import math

import numpy as np
import pytest

from reduced2d.kernels.forces import (add_wall, coulomb_friction_magnitude, hertz_energy,
                                      hertz_normal_force, rod_contact, wall_contact)
from reduced2d.kernels.geometry import closest_points

K = 1.0e4
H = 0.5


@pytest.mark.parametrize("overlap", [1e-4, 3e-3, 0.02, 0.1])
def test_hertz_force_is_minus_energy_derivative(overlap):
    eps = 1e-7 * overlap
    numeric = (hertz_energy(overlap + eps, K) - hertz_energy(overlap - eps, K)) / (2 * eps)
    assert hertz_normal_force(overlap, 0.0, K, 0.0) == pytest.approx(numeric, rel=1e-7)


def test_dashpot_never_attracts():
    assert hertz_normal_force(1e-3, -10.0, K, 200.0) == 0.0
    assert hertz_normal_force(1e-3, 0.1, K, 200.0) > hertz_normal_force(1e-3, 0.0, K, 200.0)


def test_coulomb_cap():
    assert coulomb_friction_magnitude(1e-4, 1.0, 0.3, 20.0) == pytest.approx(2e-3)
    assert coulomb_friction_magnitude(1.0, 1.0, 0.3, 20.0) == pytest.approx(0.3)


def _pair_energy(xa, ya, ta, xb, yb, tb):
    s, t = closest_points(xa, ya, math.cos(ta), math.sin(ta), H, xb, yb, math.cos(tb), math.sin(tb), H)
    dx = xa + s * math.cos(ta) - xb - t * math.cos(tb)
    dy = ya + s * math.sin(ta) - yb - t * math.sin(tb)
    overlap = 1.0 - math.hypot(dx, dy)
    return hertz_energy(overlap, K) if overlap > 0 else 0.0


def _static_contact(xa, ya, ta, xb, yb, tb):
    return rod_contact(xa, ya, math.cos(ta), math.sin(ta), 0.0, 0.0, 0.0,
                       xb, yb, math.cos(tb), math.sin(tb), 0.0, 0.0, 0.0, H, K, 0.0, 0.3, 20.0)


def _configs():
    rng = np.random.default_rng(3)
    out = []
    while len(out) < 40:
        cfg = (0.0, 0.0, rng.uniform(-np.pi, np.pi), *rng.uniform(-1.6, 1.6, 2), rng.uniform(-np.pi, np.pi))
        e = _pair_energy(*cfg)
        c = math.cos(cfg[2] - cfg[5])
        # touching but axes apart (overlap < 0.3 d), not near-parallel
        if hertz_energy(1e-4, K) < e < hertz_energy(0.3, K) and 1 - c * c > 1e-2:
            out.append(cfg)
    return out


@pytest.mark.parametrize("cfg", _configs())
def test_pair_force_and_torque_are_energy_gradients(cfg):
    fx, fy, cx, cy = _static_contact(*cfg)
    eps = 1e-7
    grads = []
    for k in (0, 1, 2):
        hi = list(cfg); lo = list(cfg)
        hi[k] += eps; lo[k] -= eps
        grads.append((_pair_energy(*hi) - _pair_energy(*lo)) / (2 * eps))
    torque = (cx - cfg[0]) * fy - (cy - cfg[1]) * fx
    scale = math.hypot(fx, fy)
    assert fx == pytest.approx(-grads[0], abs=1e-5 * scale)
    assert fy == pytest.approx(-grads[1], abs=1e-5 * scale)
    assert torque == pytest.approx(-grads[2], abs=1e-5 * scale)


def test_pair_force_is_antisymmetric():
    cfg = (0.1, -0.2, 0.4, 0.9, 0.3, 2.0)
    fa = _static_contact(*cfg)
    fb = _static_contact(*cfg[3:], *cfg[:3])
    assert fa[0] == pytest.approx(-fb[0], rel=1e-12) and fa[1] == pytest.approx(-fb[1], rel=1e-12)


def test_friction_opposes_slip():
    # b slides past a along x; friction on a points along b's motion
    fx, fy, _, _ = rod_contact(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.95, 1.0, 0.0, 10.0, 0.0, 0.0, H, K, 0.0, 0.3, 20.0)
    fn = hertz_normal_force(0.05, 0.0, K, 0.0)
    assert fy == pytest.approx(-fn)
    assert fx == pytest.approx(0.3 * fn)


def test_wall_force_is_radial_hertz():
    fx, fy = wall_contact(3.0, 4.0, 5.3, K)   # |p| = 5, overlap 0.2
    assert math.hypot(fx, fy) == pytest.approx(K * 0.2 ** 1.5)
    assert fx * 4.0 - fy * 3.0 == pytest.approx(0.0, abs=1e-9)
    assert fx < 0 and fy < 0
    assert wall_contact(3.0, 4.0, 5.6, K) == (0.0, 0.0)


def test_the_straight_wall_pushes_along_minus_x_and_no_wall_never_pushes():
    """The line x = R (boundary LINE): overlap x + 1/2 - R whatever y is, the force along -x;
    NO_WALL: nothing, even far outside; CIRCLE stays the default."""
    from reduced2d.kernels.forces import CIRCLE, LINE, NO_WALL
    for y in (0.0, 40.0, -300.0):
        fx, fy = wall_contact(4.8, y, 5.1, K, LINE)            # overlap 0.2
        assert fx == pytest.approx(-K * 0.2 ** 1.5) and fy == 0.0
        assert wall_contact(4.5, y, 5.1, K, LINE) == (0.0, 0.0)
        assert wall_contact(400.0, y, 5.1, K, NO_WALL) == (0.0, 0.0)
    assert wall_contact(3.0, 4.0, 5.3, K, CIRCLE) == wall_contact(3.0, 4.0, 5.3, K)
    # at y = 40 the circle of R = 5.1 would push hard toward the centre; the line does not
    assert wall_contact(4.8, 40.0, 5.1, K, CIRCLE)[1] < 0


def _end_at_wall(spin=0.0, vx=0.0, vy=0.0, mu=0.3):
    """A rod of A_r = 2 lying along x with its +x end 0.01 d into the wall of R = 50 at
    (50, 0); returns add_wall's (fx, fy, tq) and the end's normal force."""
    half, radius = 0.5, 50.0
    x = radius - 0.5 + 0.01 - half
    fn = -wall_contact(x + half, 0.0, radius, K)[0]
    return add_wall(0.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, vx, vy, spin, half, radius, K, mu, 20.0), fn


@pytest.mark.parametrize("vy, coulomb", [(0.5, True), (1e-4, False)])
def test_wall_friction_opposes_the_slip_of_the_end(vy, coulomb):
    """The end slides along the wall (y) at vy: friction -mu F_n (fast) or -g_t vy (slow,
    the regularisation), along y, with the torque (p - c) x F of a force at the end."""
    (fx, fy, tq), fn = _end_at_wall(vy=vy)
    assert fx == pytest.approx(-fn, rel=1e-12)
    expect = 0.3 * fn if coulomb else 20.0 * vy
    assert fy == pytest.approx(-expect, rel=1e-12)
    assert tq == pytest.approx(0.5 * fy, rel=1e-12)


def test_wall_friction_sees_the_spin_and_not_the_normal_speed():
    """A spin w moves the end at 0.5 w along the wall: the same friction as that slide; a
    speed into the wall is no slip; at mu = 0 the wall is frictionless, exactly."""
    assert _end_at_wall(spin=2e-4)[0] == pytest.approx(_end_at_wall(vy=1e-4)[0], rel=1e-9)
    (fx, fy, tq), fn = _end_at_wall(vx=0.3)
    assert fy == 0.0 and tq == 0.0
    (fx, fy, tq), fn = _end_at_wall(vy=0.5, mu=0.0)
    assert (fx, fy, tq) == (-fn, 0.0, 0.0)

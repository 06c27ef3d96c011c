"""Properties of one Hertzian spring-dashpot contact, from its equation of motion.

A head-on contact of effective mass ``m`` obeys ``m x'' = -max(0, k x^(3/2) + g x^(1/2) x')``
(x the overlap, in d). Scaling x by ``(m v^2 / k)^(2/5)`` leaves one number,
``b = g m^(-2/5) k^(-3/5) v^(1/5)``: restitution and duration depend on the impact speed v
only through it (so the restitution falls slowly with speed, as for viscoelastic spheres).
"""
import functools
import math

#: The undamped (b = 0) collision's scaled duration, 2 x_m sqrt(pi) Gamma(7/5) / Gamma(9/10)
#: with x_m = (5/4)^(2/5) the deepest overlap (the time integral of x'' = -x^(3/2) from x = 0
#: at unit speed to the rebound).
HERTZ_SCALED_DURATION = 2 * 1.25 ** 0.4 * math.sqrt(math.pi) * math.gamma(1.4) / math.gamma(0.9)

#: b of :func:`damping_for_restitution` for the default restitution (0.8), as its root finder
#: gives it (tests/test_collisions.py checks it is): the root finder costs about half a second,
#: in every process that builds a run.
_ROOTS = {0.8: 0.20113665974413986}


@functools.lru_cache(maxsize=256)
def _scaled_collision(b):
    """(restitution, scaled duration) of the dimensionless collision x'' = -max(0, x^1.5 + b x^0.5 x')."""
    from scipy.integrate import solve_ivp      # here: an import of scipy.integrate costs half a second

    def rhs(_, y):
        x, xd = y
        xp = max(x, 0.0)
        force = math.sqrt(xp) * (xp + b * xd)
        return [xd, -max(force, 0.0)]

    def separated(_, y):
        return y[0]

    separated.terminal = True
    separated.direction = -1
    sol = solve_ivp(rhs, (0.0, 50.0), [1e-12, 1.0], events=separated, rtol=1e-10, atol=1e-13,
                    max_step=0.01)
    if not sol.t_events[0].size:
        return 0.0, math.inf
    return -sol.y_events[0][0][1], sol.t_events[0][0]


def _scale(speed, stiffness, mass):
    return (mass * speed * speed / stiffness) ** 0.4


def restitution(damping, stiffness, mass, speed):
    """Normal restitution of a head-on contact at impact speed ``speed`` (d/t0).

    ``damping`` g_n (m g t0 d^-3/2), ``stiffness`` k_n (m g d^-3/2), ``mass`` the effective
    mass (m; 1/2 for two rods meeting head-on).
    """
    b = damping * mass ** -0.4 * stiffness ** -0.6 * speed ** 0.2
    return _scaled_collision(round(b, 12))[0]


def contact_duration(damping, stiffness, mass, speed):
    """Duration (t0) of a head-on contact at impact speed ``speed`` (d/t0)."""
    b = damping * mass ** -0.4 * stiffness ** -0.6 * speed ** 0.2
    scaled = HERTZ_SCALED_DURATION if b == 0.0 else _scaled_collision(round(b, 12))[1]
    return scaled * _scale(speed, stiffness, mass) / speed


def damping_for_restitution(target, stiffness, mass, speed):
    """Damping g_n (m g t0 d^-3/2) giving restitution ``target`` in (0, 1] at ``speed`` (d/t0)."""
    if target >= 1.0:
        return 0.0
    b = _ROOTS[target] if target in _ROOTS else _root(target)
    return b * mass ** 0.4 * stiffness ** 0.6 * speed ** -0.2


def _root(target):
    """The b at which the scaled collision's restitution is ``target``."""
    from scipy.optimize import brentq
    return brentq(lambda bb: _scaled_collision(bb)[0] - target, 0.0, 20.0, xtol=1e-12)

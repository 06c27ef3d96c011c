"""Two rods colliding without drive or substrate friction: conservation laws and the
restitution that the Hertz dashpot predicts."""
import numpy as np
import pytest

from reduced2d import contact
from reduced2d.params import RunParams
from helpers import make_state, momenta, simulate, undriven


@pytest.mark.parametrize("mu", [0.0, 0.3, 1.0])
def test_oblique_collision_conserves_momenta(mu):
    model = undriven(friction_coefficient=mu)
    # off-centre, oblique impact with spin: normal and tangential forces, torques
    state = make_state(pos=[[-1.2, 0.3], [1.1, -0.2]], theta=[0.3, 2.0],
                       vel=[[0.8, -0.05], [-0.6, 0.1]], omega=[0.5, -1.0])
    p0, l0 = momenta(state, model.inertia)
    sim = simulate(model, state, 1e-3, 4000)
    p1, l1 = momenta(sim.state, model.inertia)
    moved = np.abs(sim.state.vel - np.array([[0.8, -0.05], [-0.6, 0.1]])).max()
    assert moved > 0.1, "the rods must actually collide"
    assert np.abs(p1 - p0).max() < 1e-13
    assert abs(l1 - l0) < 1e-12


@pytest.mark.parametrize("speed", [0.05, 0.5])
def test_head_on_restitution_matches_dashpot(speed):
    model = undriven(restitution=0.5, restitution_speed=0.1, friction_coefficient=0.0)
    # two collinear rods end to end, 0.01 d apart, approaching at relative speed 2 * speed
    state = make_state(pos=[[-1.005, 0.0], [1.005, 0.0]], theta=[0.0, np.pi],
                       vel=[[speed, 0.0], [-speed, 0.0]])
    dt = 2e-5
    t_contact = contact.contact_duration(model.damping, model.stiffness, 0.5, 2 * speed)
    steps = int((0.01 / (2 * speed) + 2 * t_contact) / dt)
    sim = simulate(model, state, dt, steps)
    e = -(sim.state.vel[0, 0] - sim.state.vel[1, 0]) / (2 * speed)
    predicted = contact.restitution(model.damping, model.stiffness, 0.5, 2 * speed)
    assert e == pytest.approx(predicted, rel=2e-3)
    assert np.abs(sim.state.vel[:, 1]).max() < 1e-12 and np.abs(sim.state.omega).max() < 1e-12


@pytest.mark.parametrize("e, speed", [(0.7, 0.2), (0.5, 0.1), (0.9, 1.0)])
def test_restitution_parameter_holds_at_its_speed(e, speed):
    """A head-on collision at the restitution speed, integrated by the production engine at
    the production time step, rebounds with the restitution asked for."""
    model = undriven(restitution=e, restitution_speed=speed, friction_coefficient=0.0)
    dt = RunParams().dt
    state = make_state(pos=[[-1.005, 0.0], [1.005, 0.0]], theta=[0.0, np.pi],
                       vel=[[speed / 2, 0.0], [-speed / 2, 0.0]])
    t_contact = contact.contact_duration(model.damping, model.stiffness, 0.5, speed)
    assert t_contact > 20 * dt, "the contact is resolved in time"
    sim = simulate(model, state, dt, int((0.01 / speed + 3 * t_contact) / dt))
    assert -(sim.state.vel[0, 0] - sim.state.vel[1, 0]) / speed == pytest.approx(e, abs=2e-3)


def test_elastic_wall_reflects_rod():
    model = undriven(radius=5.0)
    # the rod's end is 0.03 d from the wall, moving at 0.3 d/t0 toward it
    state = make_state(pos=[[3.97, 0.0], [-3.0, 0.0]], theta=[0.0, 0.0], vel=[[0.3, 0.0], [0.0, 0.0]])
    sim = simulate(model, state, 1e-4, int(0.6 / 1e-4))
    assert sim.state.vel[0, 0] == pytest.approx(-0.3, rel=1e-3)


def test_the_stored_roots_are_those_of_the_root_finder():
    """The damping of the default restitution is looked up, not solved for: the stored value
    must be the root finder's, bit for bit (a run's trajectory depends on every bit of it)."""
    for target, b in contact._ROOTS.items():
        assert contact._root(target) == b
        assert contact._scaled_collision(b)[0] == pytest.approx(target, abs=1e-10)


def test_the_undamped_duration_is_the_integrated_one():
    """The closed form of the undamped Hertz contact against its equation integrated, at two
    speeds, stiffnesses and masses (the duration scales as (m^2 / (k^2 v))^(1/5))."""
    assert contact.HERTZ_SCALED_DURATION == pytest.approx(contact._scaled_collision(0.0)[1], rel=1e-9)
    for k, m, v in [(1e4, 0.5, 0.1), (3e5, 1.0, 2.0)]:
        t = contact.contact_duration(0.0, k, m, v)
        assert t == pytest.approx(contact.HERTZ_SCALED_DURATION * (m * m / (k * k * v)) ** 0.2, rel=1e-12)
        assert t == pytest.approx(contact._scaled_collision(0.0)[1] * (m * v * v / k) ** 0.4 / v, rel=1e-9)

"""A single free rod: drift F/gamma and the displacement variance of the noise model."""
import numpy as np
import pytest

from reduced2d.params import ModelParams, RunParams
from reduced2d.experiments.single import axial_displacement_moments, free_rod_tracks

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("free_rod")

MODEL = ModelParams(drive_mean=0.25, drive_variance=0.16, noise_time=0.6, friction=5.0)
N_RODS = 4000


def _axial(dt, seed):
    times, pos, ang = free_rod_tracks(MODEL, RunParams(dt=dt), N_RODS, 1.2, 10, seed=seed)
    u = np.stack([np.cos(ang[0]), np.sin(ang[0])], axis=-1)
    assert np.array_equal(ang[-1], ang[0]), "free rods must not turn"
    return times, np.einsum("snk,nk->sn", pos, u), np.einsum("snk,nk->sn", pos, u[:, ::-1] * [-1, 1])


@pytest.fixture(scope="module")
def runs():
    return {dt: _axial(dt, seed) for dt, seed in ((2e-3, 1), (1e-3, 2))}


@pytest.mark.parametrize("dt", [2e-3, 1e-3])
def test_mean_and_variance_match_theory(runs, dt):
    times, x, y = runs[dt]
    mean, var = axial_displacement_moments(MODEL, times)
    k = slice(1, None)
    sem_mean = np.sqrt(var[k] / N_RODS)
    sem_var = var[k] * np.sqrt(2.0 / (N_RODS - 1))
    assert np.all(np.abs(x.mean(axis=1)[k] - mean[k]) < 4 * sem_mean)
    assert np.all(np.abs(x.var(axis=1, ddof=1)[k] - var[k]) < 4 * sem_var)
    assert np.abs(y).max() < 1e-12 * np.abs(x).max()   # no perpendicular drive in the paper model


def test_mean_velocity_tends_to_drive_over_friction(runs):
    times, x, _ = runs[2e-3]
    late = (x[-1] - x[-4]).mean() / (times[-1] - times[-4])
    assert late == pytest.approx(MODEL.drive_mean / MODEL.friction, rel=0.05)


def test_halving_dt_changes_nothing_beyond_noise(runs):
    t, x2, _ = runs[2e-3]
    _, x1, _ = runs[1e-3]
    _, var = axial_displacement_moments(MODEL, t)
    diff = np.abs(x2.mean(axis=1) - x1.mean(axis=1))[1:]
    assert np.all(diff < 4 * np.sqrt(2 * var[1:] / N_RODS))
    vdiff = np.abs(x2.var(axis=1) - x1.var(axis=1))[1:]
    assert np.all(vdiff < 4 * var[1:] * np.sqrt(4.0 / N_RODS))


def test_theory_limits():
    # short times: ballistic mean F t^2 / 2; long times: drift F t / gamma
    mean, _ = axial_displacement_moments(MODEL, np.array([1e-3, 200.0]))
    assert mean[0] == pytest.approx(0.25 * (1e-6 / 2 - 5.0 * 1e-9 / 6), rel=1e-6)
    assert mean[1] == pytest.approx(0.05 * 200.0 - 0.25 / 25.0, rel=1e-9)


@pytest.mark.parametrize("noise_time, every, end", [(0.07, 13, 2003), (0.004, 10, 500), (0.05, 4, 999)])
def test_record_poses_is_a_pose_recorder_run_bit_for_bit(noise_time, every, end):
    """Simulation.record_poses (one kernel call per noise draw) gives the poses, the state and
    the random stream of a PoseRecorder attached at ``every`` and run_to, whether the noise is
    drawn within, between or at the records, with heading jumps."""
    from reduced2d.simulation import PoseRecorder, Simulation
    from reduced2d.state import State

    def sim():
        rng = np.random.default_rng(5)
        n = 6
        state = State(step=3 * every, pos=rng.normal(size=(n, 2)), vel=np.zeros((n, 2)),
                      theta=rng.uniform(-np.pi, np.pi, n), omega=np.zeros(n), noise=np.zeros((n, 3)),
                      noise_step=-1, rng=rng)
        return Simulation(ModelParams(n_rods=n, noise_time=noise_time, heading_jump_rate=2.0),
                          RunParams(dt=1e-3), state, contacts=False)

    a, b = sim(), sim()
    rec = a.attach(every, PoseRecorder())
    a.run_to(end)
    pos, theta = b.record_poses(end, every)
    assert np.array_equal(pos, np.array(rec.positions)) and np.array_equal(theta, np.array(rec.angles))
    for x, y in ((a.state.pos, b.state.pos), (a.state.vel, b.state.vel), (a.state.omega, b.state.omega),
                 (a.state.noise, b.state.noise)):
        assert np.array_equal(x, y)
    assert a.state.step == b.state.step == end and a.state.rng.random() == b.state.rng.random()
    with pytest.raises(ValueError, match="free rods"):
        Simulation(ModelParams(n_rods=2), RunParams(), a.state).record_poses(end + every, every)

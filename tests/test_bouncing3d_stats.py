"""Statistics from synthetic tracks with known answers."""
import numpy as np
import pytest

from bouncing3d import stats
from bouncing3d.run import heading_quaternion, initial_pose
from bouncing3d.rod import Rod


def track(n=4001, dt=0.005, v_par=0.01, v_perp=0.002, heading=None, seed=0):
    t = np.arange(n) * dt
    h = np.full(n, 0.7) if heading is None else heading
    u = np.stack([np.cos(h), np.sin(h)], 1)
    nperp = np.stack([-np.sin(h), np.cos(h)], 1)
    step = (v_par * u + v_perp * nperp) * dt
    com = np.zeros((n, 3))
    com[1:, :2] = np.cumsum(step[:-1], 0)
    quat = np.array([heading_quaternion(x) for x in h])
    return t, com, quat


def test_axis_and_heading_of_quaternions():
    for h in (0.0, 1.0, -2.5):
        u = stats.rod_axis(heading_quaternion(h))
        np.testing.assert_allclose(u, [np.cos(h), np.sin(h), 0.0], atol=1e-12)
    _, q = initial_pose(Rod(), 0.3, 0.2)
    u = stats.rod_axis(q)
    assert np.degrees(np.arcsin(u[2])) == pytest.approx(np.degrees(0.2))   # light end up


def test_drift_velocity_recovers_parallel_and_perpendicular_parts():
    rng = np.random.default_rng(1)
    h = np.cumsum(rng.normal(0, 0.01, 4001))
    t, com, q = track(heading=h)
    vpar, vperp = stats.drift_velocity(t, com, q)
    assert vpar == pytest.approx(0.01, rel=1e-9)
    assert vperp == pytest.approx(0.002, rel=1e-9)


def test_rotational_diffusion_of_a_random_walk():
    rng = np.random.default_rng(2)
    dt, D = 0.005, 0.3
    h = np.cumsum(rng.normal(0, np.sqrt(2 * D * dt), 200001))
    t, com, q = track(n=len(h), dt=dt, heading=h)
    assert stats.rotational_diffusion(t, q) == pytest.approx(D, rel=0.05)


def test_phase_spread_limits():
    assert stats.phase_spread(np.full(10, 1.2)) == pytest.approx(0.0, abs=1e-12)
    assert stats.phase_spread(np.linspace(0, 2 * np.pi, 1000, endpoint=False)) == pytest.approx(1.0)


def test_summary_mean_and_sem_over_seeds():
    runs = []
    for k, v in enumerate([0.010, 0.012, 0.014]):
        t, com, q = track(v_par=v, v_perp=0.0)
        runs.append({"t_s": t, "com_m": com, "quat": q, "impact_t_s": np.array([0.1, 0.2]),
                     "impact_phase_rad": np.array([0.0, np.pi]),
                     "impact_flight_s": np.array([0.01, 0.0001])})
    row = stats.summarize({2.0: runs}, 75.0)[0]
    assert row["v_parallel_mm_s"] == pytest.approx(12.0)
    assert row["v_parallel_sem_mm_s"] == pytest.approx(np.std([10, 12, 14], ddof=1) / np.sqrt(3))
    cycles = 20.0 * 75
    assert row["impacts_per_cycle"] == pytest.approx(1 / cycles)          # one long-flight impact
    assert row["impacts_per_cycle_all"] == pytest.approx(2 / cycles)
    assert row["n_seeds"] == 3


def test_displacement_pdf_is_normalised_and_centred():
    t, com, q = track(v_par=0.01, v_perp=0.0)
    bins = np.linspace(-0.02, 0.02, 81)
    pdfs = stats.displacement_pdfs([{"t_s": t, "com_m": com, "quat": q}], [0.5], bins)
    par, perp = pdfs[0.5]
    assert np.sum(par * np.diff(bins)) == pytest.approx(1.0)
    centres = 0.5 * (bins[1:] + bins[:-1])
    assert np.sum(centres * par * np.diff(bins)) == pytest.approx(0.005, abs=2.5e-4)

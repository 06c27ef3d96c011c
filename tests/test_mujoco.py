"""The second 3D engine (MuJoCo): its contact law against its solution, drops against the
restitution law, its isotropic friction, the bouncing-ball limits, and the sweep file."""
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bouncing3d.bullet import EngineSettings
from bouncing3d.rod import Rod
from bouncing3d.run import MUJOCO_MISSING, RunConfig, RunError, drop_test, initial_pose, open_world, simulate
from bouncing3d.stats import rod_axis
from helpers import bouncing_ball_flights, slide

mujoco_world = pytest.importorskip("bouncing3d.mujoco_world",
                                   reason="engine 'mujoco' needs the mujoco extra: pip install '.[mujoco]'")
MUJOCO = EngineSettings(engine="mujoco")


@pytest.mark.parametrize("zeta", [0.02, 0.2, 0.6, 0.95, 1.0, 1.5, 4.0])
def test_the_contact_restitution_is_that_of_the_spring_dashpot_released_at_zero_force(zeta):
    """x'' = -x - 2 zeta x' from x = 0, x' = 1, until x + 2 zeta x' = 0, integrated."""
    def force(t, y):
        return y[0] + 2 * zeta * y[1]
    force.terminal, force.direction = True, -1
    sol = solve_ivp(lambda t, y: [y[1], -y[0] - 2 * zeta * y[1]], [0, 100], [0.0, 1.0],
                    events=force, rtol=1e-11, atol=1e-13, max_step=0.01)
    assert mujoco_world.restitution_of_damping(zeta) == pytest.approx(-sol.y_events[0][0][1], rel=1e-7)


@pytest.mark.parametrize("e", [0.99, 0.8, 0.5, 0.2, 0.05])
def test_the_damping_ratio_gives_back_its_restitution(e):
    assert mujoco_world.restitution_of_damping(mujoco_world.damping_ratio_for(e)) == pytest.approx(e, abs=1e-9)


def test_the_damping_ratio_is_bounded_by_the_time_step():
    """B dt <= 1 keeps the explicit damping stable: the most damped contact of the default
    numerics has zeta = 1 / (2 sqrt(K) dt), and e = 0 gets it."""
    k = mujoco_world.contact_stiffness_s2(MUJOCO.contact_time_s)
    zmax = mujoco_world.max_damping_ratio(MUJOCO.contact_time_s, MUJOCO.time_step_s)
    assert zmax == pytest.approx(1.0 / (2.0 * math.sqrt(k) * MUJOCO.time_step_s))
    ref = mujoco_world.contact_reference(0.0, MUJOCO.contact_time_s, MUJOCO.time_step_s)
    assert -ref[1] * MUJOCO.time_step_s == pytest.approx(1.0)


def test_mass_and_inertia_are_the_rods():
    rod = Rod()
    with open_world(rod, [initial_pose(rod, 0.3, 0.0)], 0.0, 75.0, MUJOCO) as w:
        info = w.dynamics_info(0)
    assert info["mass_kg"] == pytest.approx(rod.mass_kg, rel=1e-12)
    np.testing.assert_allclose(info["inertia_kg_m2"], rod.inertia_kg_m2(), rtol=1e-12)


@pytest.mark.parametrize("law", ["viscoelastic", "constant"])
@pytest.mark.parametrize("height_m", [1.3e-4, 5e-4, 2e-3])
def test_a_flat_drop_rebounds_with_the_restitution_law(law, height_m):
    """Approach speeds v = 0.05-0.2 m/s: the rebound of the centre of mass within 0.01 of e(v)
    plus the share of the speed that gravity takes over the contact, g T_c / v (4 % at 0.05 m/s)."""
    rod = Rod(restitution_law=law, roughness_slope_rad=0.0)
    d = drop_test(rod, MUJOCO, height_m=height_m)
    v = -d["v_before_m_s"]
    assert abs(d["e_eff"] - rod.restitution_at(v)) < 0.01 + 9.81 * MUJOCO.contact_time_s / v


def test_the_friction_opposes_the_slip_at_every_heading():
    """Bullet's cone is off by 6 degrees at 30 (tests/test_bouncing3d_isotropy.py); MuJoCo's
    elliptic cone is isotropic: the same deceleration, along the slip, no spin."""
    out = [slide(MUJOCO, h, 500, 250) for h in (0.0, 17.0, 30.0, 45.0, 71.0)]
    for off, spin, dv in out:
        assert abs(off) < 0.2 and abs(spin) < 1e-3
        assert dv == pytest.approx(out[0][2], rel=1e-3)


@pytest.mark.heavy
def test_without_turns_the_heading_does_not_lock():
    """Uniform headings put 22 % within 5 degrees of a multiple of 45 degrees; Bullet's rods
    without turns put 75 % or more there (tests/test_bouncing3d_isotropy.py)."""
    cfg = RunConfig(gamma=2.0, duration_s=3.0, seeds=tuple(range(8)), heading_rad=math.radians(22.5),
                    settings=MUJOCO)
    assert cfg.frame_turns is False
    u = np.array([rod_axis(r.quat[-1]) for r in simulate(cfg)])
    h = np.degrees(np.arctan2(u[:, 1], u[:, 0]))
    near = np.abs((h + 22.5) % 45.0 - 22.5) < 5.0
    assert np.mean(near) <= 0.5


@pytest.mark.parametrize("engine", ["bullet", "mujoco"])
@pytest.mark.parametrize("gamma, e", [(2.0, 0.5), (3.0, 0.9), (4.0, 0.5), (4.0, 0.9)])
def test_a_flat_rods_first_flights_are_the_bouncing_balls(engine, gamma, e):
    """A symmetric rod released lying, constant e, no roughness: it leaves when the plate
    decelerates at g, lands flat and rebounds as the event-driven ball of the same e.  The
    first flight within 0.2 ms, the second within 8 % (a contact lasting 0.2 ms in a plate-
    frame gravity of up to (1 + Gamma) g shifts the rebound by a few per cent); later flights
    part, as a nearly flat bar's rebound does (landing one end first, it rocks; Stoianovici &
    Hurmuzlu, J. Appl. Mech. 63, 307 (1996))."""
    rod = Rod(restitution=e, restitution_law="constant", roughness_slope_rad=0.0, com_offset_fraction=0.0)
    r = simulate(RunConfig(gamma=gamma, duration_s=0.1, seeds=(0,), rod=rod,
                           settings=EngineSettings(engine=engine)))[0]
    flights = np.asarray(r.impact_flight_s)
    flights = flights[flights > 1e-3]
    ball = bouncing_ball_flights(gamma, e, flights=3)
    assert abs(flights[0] - ball[0]) < 2e-4, (flights[:2], ball[:2])
    assert flights[1] == pytest.approx(ball[1], rel=0.08), (flights[:2], ball[:2])


def test_the_ball_of_e_0_is_the_inelastic_ball():
    """e = 0: flights of asin(1/Gamma) take-off to landing, equal every cycle at Gamma = 2."""
    f = bouncing_ball_flights(2.0, 0.0, flights=5)
    np.testing.assert_allclose(f, f[0], rtol=1e-9)
    assert 0.7 < f[0] * 75.0 < 0.8


def test_a_mujoco_world_refuses_a_wall_and_colliding_rods():
    rod = Rod()
    with pytest.raises(ValueError, match="engine 'bullet'"):
        open_world(rod, [initial_pose(rod, 0.0, 0.0)], 2.0, 75.0, MUJOCO, None, 0.01)
    with pytest.raises(ValueError, match="engine 'bullet'"):
        open_world(rod, [initial_pose(rod, 0.0, 0.0)], 2.0, 75.0, MUJOCO, None, None, 0.3)


def test_the_sweep_file_of_mujoco_reads_as_bullets(tmp_path):
    from bouncing3d import io
    from bouncing3d.cli import main
    out = tmp_path / "mj.h5"
    assert main(["sweep", "--engine", "mujoco", "--gammas", "3", "--seeds", "2", "--duration", "0.5",
                 "--out", str(out), "--workers", "1"]) == 0
    config, runs = io.read(str(out))
    assert config["base"]["settings"]["engine"] == "mujoco"
    assert config["base"]["frame_turns"] is False
    assert len(runs[3.0]) == 2 and runs[3.0][0]["com_m"].shape[1] == 3
    assert main(["summary", str(out), "--json"]) == 0


def test_without_the_extra_the_engine_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    monkeypatch.delitem(sys.modules, "bouncing3d.mujoco_world")
    rod = Rod()
    with pytest.raises(RunError, match=r"pip install 'polarrods\[mujoco\]'"):
        open_world(rod, [initial_pose(rod, 0.0, 0.0)], 2.0, 75.0, MUJOCO)
    assert "polarrods[mujoco]" in MUJOCO_MISSING


def test_without_the_extra_the_command_prints_one_line():
    code = ("import sys; sys.modules['mujoco'] = None; from bouncing3d.cli import main; "
            "sys.exit(main(['drop', '--engine', 'mujoco']))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0 and "polarrods[mujoco]" in p.stderr


def test_a_crowd_needs_bullet():
    from bouncing3d.experiments.crowd import CrowdConfig
    with pytest.raises(ValueError, match="engine must be 'bullet' for a crowd"):
        CrowdConfig(gamma=2.0, n_rods=10, radius_d=10.0, duration_s=1.0, seed=0, settings=MUJOCO)

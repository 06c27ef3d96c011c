"""Small builders shared by the tests."""
import contextlib
import importlib
import io
import math
from types import SimpleNamespace

import numpy as np

from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import Simulation
from reduced2d.state import State
from reproduction.plan import quick


def make_state(pos, theta, vel=None, omega=None, seed=0):
    pos = np.array(pos, dtype=float)
    n = pos.shape[0]
    state = State(step=0, pos=pos, vel=np.zeros((n, 2)) if vel is None else np.array(vel, float),
                  theta=np.array(theta, float), omega=np.zeros(n) if omega is None else np.array(omega, float),
                  noise=np.zeros((n, 3)), noise_step=-1, rng=np.random.default_rng(seed))
    state.draw_noise()
    return state


def undriven(**kw):
    """A model with no drive and no substrate friction: only contacts act."""
    base = dict(drive_mean=0.0, drive_variance=0.0, friction=0.0, friction_rotational=0.0, radius=50.0)
    base.update(kw)
    return ModelParams(n_rods=2, **base)


def momenta(state, inertia):
    p = state.vel.sum(axis=0)
    ang = np.sum(state.pos[:, 0] * state.vel[:, 1] - state.pos[:, 1] * state.vel[:, 0]) + inertia * state.omega.sum()
    return p, ang


def simulate(model, state, dt, steps):
    sim = Simulation(model, RunParams(dt=dt, t_end=dt * steps), state)
    sim.run_to(steps)
    return sim


def tiny_plan():
    """The quick plan's runs, 8 times fewer rods (32 in the large container) at the same density,
    for 30 t0, two seeds each."""
    plan = quick()
    plan["name"] = "tiny"
    plan["single_rod"] = {"gammas": [2.0, 4.0], "seeds": 2, "duration_s": 6.0, "pdf_gamma": 2.0}
    plan["calibration"].update(source="fit", bootstrap=8, taus_s=[0.02, 0.05, 0.1, 0.2, 0.5, 1.0], gammas=[2.0, 4.0])
    plan["collective"].update(t_end=30.0, min_from_time=10.0, output_interval=1.0, large_t_end=30.0,
                              checkpoint_interval=10.0, seeds=[1, 2])
    for run in plan["collective"]["runs"]:
        run.pop("t_end", None)
        model = run["model"]
        fewer = 32 if "large" in run["roles"] else 8
        model["radius"] /= math.sqrt(fewer)
        if "n_rods" in model:
            model["n_rods"] //= fewer
    return plan


def bouncing_ball_flights(gamma, restitution, frequency_hz=75.0, flights=20, g=9.81, stick_m_s=1e-4):
    """Flight times [s] of an event-driven ball on a plate z = A sin(w t), Gamma = A w^2 / g.

    It starts at rest on the plate and leaves when the plate decelerates at g (sin(w t) =
    1/Gamma); each landing sets the speed relative to the plate to -restitution times the
    approach; a rebound slower than ``stick_m_s`` sticks it until the next such phase."""
    from scipy.optimize import brentq
    w = 2 * math.pi * frequency_hz
    amplitude = gamma * g / w ** 2
    phase = math.asin(1.0 / gamma)

    def zp(t):
        return amplitude * math.sin(w * t)

    def vp(t):
        return amplitude * w * math.cos(w * t)

    t = phase / w
    v = vp(t)
    out = []
    while len(out) < flights:
        t0, z0, v0 = t, zp(t), v

        def gap(s):
            return z0 + v0 * (s - t0) - 0.5 * g * (s - t0) ** 2 - zp(s)

        a = b = t0 + 1e-6
        while gap(b) > 0:
            a, b = b, b + 1e-5
        land = brentq(gap, a, b, xtol=1e-14)
        out.append(land - t0)
        approach = v0 - g * (land - t0) - vp(land)
        t, v = land, vp(land) - restitution * approach
        if -restitution * approach < stick_m_s and math.sin(w * land) < 1.0 / gamma:
            t = (phase + 2 * math.pi * (math.floor((w * land - phase) / (2 * math.pi)) + 1)) / w
            v = vp(t)
    return np.array(out)


def slide(settings, heading_deg, settle_steps, slide_steps):
    """A rod lying at rest on a still plate (no roughness), then slid along its axis at 5 cm/s:
    (friction direction off the slip [deg], spin [rad/s], |velocity lost| [m/s]) after
    ``slide_steps`` steps."""
    from bouncing3d.rod import Rod
    from bouncing3d.run import initial_pose, open_world
    rod = Rod(roughness_slope_rad=0.0)
    h = math.radians(heading_deg)
    with open_world(rod, [initial_pose(rod, h, 0.0)], 0.0, 75.0, settings) as w:
        for _ in range(settle_steps):
            w.step()
        v0 = 0.05 * np.array([math.cos(h), math.sin(h), 0.0])
        w.set_velocity(0, v0, [0.0, 0.0, 0.0])
        for _ in range(slide_steps):
            w.step()
        v, omega = w.velocity(0)
    dv = v0 - v
    return math.degrees(math.atan2(dv[1], dv[0])) - heading_deg, omega[2], float(np.linalg.norm(dv))


def names(word: str, line: str) -> bool:
    """Whether an error ``line`` names ``word`` (a parameter, or a message that starts with
    one), as a library says it or as a command prints it (its flag: ``--`` and dashes)."""
    head, _, rest = word.partition(" ")
    flag = "--" + head.replace("_", "-") + (" " + rest if rest else "")
    return word in line or flag in line


def command(package: str, *args) -> SimpleNamespace:
    """``python -m package args`` run in this process (the test is about what the command
    does, not about its process): returncode, stdout and stderr as text."""
    main = importlib.import_module(f"{package}.cli").main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as stop:                   # argparse's refusals
            code = stop.code
    return SimpleNamespace(returncode=0 if code is None else int(code), stdout=out.getvalue(),
                           stderr=err.getvalue())

"""What the reproduction runs: the 3D single-rod sweep, the calibration and the collective runs.

A plan is plain data (JSON-able), so the output folder records exactly what it holds and a
rerun can check that it continues the same plan. Two plans ship: ``full`` (the paper's sizes
and durations) and ``quick`` (smaller and shorter, within 15 minutes on two cores).
Collective runs are in the reduced units of reduced2d (length d, time t0 = 22.0 ms for the
paper's rod); each takes its drive (F, V, friction, noise time) from the calibration at its
Gamma unless it names F and V itself.
"""
from __future__ import annotations

R_SMALL = 34.2            # d, the paper's R_S
R_LARGE = 2.5 * R_SMALL   # d, the paper's R_L

#: Calibration protocols: which of F, V, gamma_friction, tau_noise are fitted, the rest fixed.
PROTOCOLS = {
    "free_friction": {"free": ["F", "V", "gamma_friction"], "tau_noise": 0.6},
    "fixed_friction": {"free": ["F", "V"], "gamma_friction": 5.0, "tau_noise": 0.6},
}


def _run(name, roles, gamma=3.0, n_rods=None, area_fraction=None, radius=R_SMALL, aspect_ratio=2.0,
         drive=None, calibration="main"):
    model = {"radius": radius, "aspect_ratio": aspect_ratio}
    model.update({"n_rods": n_rods} if n_rods is not None else {"area_fraction": area_fraction})
    if drive is not None:
        model.update(drive_mean=drive[0], drive_variance=drive[1])
    return {"name": name, "roles": roles.split(), "gamma": gamma, "calibration": calibration, "model": model}


def _collective_runs(densities, aspects, noise_variances):
    runs = [
        _run("gamma2_n500", "wall", gamma=2.0, n_rods=500),
        _run("gamma4_n500", "wall", gamma=4.0, n_rods=500),
        _run("gamma2_n500_aspect1.1", "wall", gamma=2.0, n_rods=500, aspect_ratio=1.1),
        _run("gamma3_n900", "small", gamma=3.0, n_rods=900),
        _run("gamma3_n5500_large", "large", gamma=3.0, n_rods=5500, radius=R_LARGE),
    ]
    runs += [_run(f"density_{phi:g}", "density aspect" if phi == 0.3 else "density", area_fraction=phi)
             for phi in densities]
    runs += [_run(f"aspect_{a:g}", "aspect", area_fraction=0.3, aspect_ratio=a) for a in aspects if a != 2.0]
    runs += [_run(f"fixed_friction_gamma{g:g}_n500", "protocol", gamma=g, n_rods=500,
                  calibration="fixed_friction") for g in (2.0, 4.0)]
    runs += [_run(f"paper_drive_V{v:g}_n500", "noise", gamma=2.0, n_rods=500, drive=(0.25, v))
             for v in noise_variances]
    runs.append(_run("paper_drive_V0.16_n500_aspect1.1", "noise", gamma=2.0, n_rods=500, aspect_ratio=1.1,
                     drive=(0.25, 0.16)))
    return runs


def full() -> dict:
    """The paper's sizes and durations (about two hours on two cores)."""
    return {
        "name": "full",
        "single_rod": {"gammas": [1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.25,
                                  4.5, 4.75, 5.0],
                       "seeds": 8, "duration_s": 60.0, "pdf_gamma": 2.0},
        "calibration": {"source": "fit", "protocol": "free_friction", "bootstrap": 200,
                        "taus_s": [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0],
                        "gammas": [2.0 + 0.25 * k for k in range(13)]},
        "collective": {"t_end": 10000.0, "from_time": 2000.0, "output_interval": 5.0,
                       "large_t_end": 6000.0, "large_from_time": 2000.0, "seed": 1,
                       "checkpoint_interval": 100.0,
                       "runs": _collective_runs([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [1.1, 1.5, 2.0, 3.0, 4.0],
                                                [0.0625, 0.16, 0.625])},
        "blocks": 5,
    }


def quick() -> dict:
    """Smaller and shorter: 3D at three Gammas for 30 s, the shipped calibration, collective
    runs to 1500 t0 analysed from 500 t0, density series up to area fraction 0.5."""
    plan = full()
    plan.update(name="quick", blocks=5)
    plan["single_rod"] = {"gammas": [2.0, 3.0, 4.0], "seeds": 4, "duration_s": 30.0, "pdf_gamma": 2.0}
    plan["calibration"].update(source="shipped", bootstrap=50)
    plan["collective"] = {"t_end": 1500.0, "from_time": 500.0, "output_interval": 2.0,
                          "large_t_end": 1500.0, "large_from_time": 500.0, "seed": 1,
                          "checkpoint_interval": 100.0,
                          "runs": _collective_runs([0.1, 0.2, 0.3, 0.4, 0.5], [1.1, 1.5, 2.0, 3.0, 4.0],
                                                   [0.0625, 0.16, 0.625])}
    return plan


PLANS = {"full": full, "quick": quick}


def load(path) -> dict:
    """A plan from a JSON file (for example a ``plan.json`` written by an earlier run, edited);
    ParameterError naming --plan unless it is an object with the tables of the shipped plans."""
    import json
    from reduced2d.params import ParameterError
    try:
        with open(path) as f:
            plan = json.load(f)
    except OSError as err:
        raise ParameterError(f"--plan: cannot read {path} ({err.strerror})") from None
    except ValueError:
        raise ParameterError(f"--plan: {path} is not JSON") from None
    need = set(full())
    if not isinstance(plan, dict) or not need <= set(plan):
        missing = sorted(need - set(plan)) if isinstance(plan, dict) else sorted(need)
        raise ParameterError(f"--plan: {path} is not a plan (missing {', '.join(missing)})")
    return plan


def run_table(plan: dict, run: dict) -> dict:
    """The [run] table of one collective run: times from the plan (the large system has its own)."""
    c = plan["collective"]
    large = "large" in run["roles"]
    return {"t_end": c["large_t_end"] if large else c["t_end"], "output_interval": c["output_interval"],
            "checkpoint_interval": c["checkpoint_interval"], "seed": c["seed"]}


def from_time(plan: dict, run: dict) -> float:
    """Start (t0) of the analysed frames of one collective run."""
    c = plan["collective"]
    return c["large_from_time"] if "large" in run["roles"] else c["from_time"]

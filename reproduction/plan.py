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

#: Calibration protocols: which of drive_mean, drive_variance, friction, noise_time are fitted, the rest fixed.
PROTOCOLS = {
    "free_friction": {"free": ["drive_mean", "drive_variance", "friction"], "noise_time": 0.6},
    "fixed_friction": {"free": ["drive_mean", "drive_variance"], "friction": 5.0, "noise_time": 0.6},
}


#: The paper's Fig. 4b-d numerics: F0 = 1.0 at area fraction 0.68 in R_S and R_L. The paper gives
#: no V for them; held here at its Gamma = 2 ratio V / F^2 = 0.16 / 0.25^2 (V = 2.56).
PAPER_FIG4_DRIVE = (1.0, 0.16 / 0.25 ** 2)
PAPER_FIG4_AREA_FRACTION = 0.68


#: The paper's "elastic boundary conditions": a wall without friction.
ELASTIC_WALL = {"wall_friction_coefficient": 0.0}
#: Rods that pass through each other (a contact force below 1e-12 m g) at an elastic wall of
#: the usual stiffness: the independent rods whose Delta n grows as sqrt(n).
NO_CONTACTS = {"stiffness": 1e-12, "wall_stiffness": 1.0e4, "friction_coefficient": 0.0}


def _run(name, roles, gamma=3.0, n_rods=None, area_fraction=None, radius=R_SMALL, aspect_ratio=2.0,
         drive=None, calibration="main", t_end=None, seeds=None, **model_extra):
    """One collective run; ``model_extra`` are further [model] values (the wall, the contacts),
    ``seeds`` (None: the plan's) its own seeds."""
    model = {"radius": radius, "aspect_ratio": aspect_ratio}
    model.update({"n_rods": n_rods} if n_rods is not None else {"area_fraction": area_fraction})
    if drive is not None:
        model.update(drive_mean=drive[0], drive_variance=drive[1])
    model.update(model_extra)
    run = {"name": name, "roles": roles.split(), "gamma": gamma, "calibration": calibration, "model": model}
    if t_end is not None:
        run["t_end"] = t_end
    if seeds is not None:
        run["seeds"] = list(seeds)
    return run


def run_seeds(plan: dict, run: dict) -> list:
    """The seeds of one collective run: its own, or the plan's."""
    return run.get("seeds", plan["collective"]["seeds"])


def _collective_runs(densities, aspects, noise_variances, fig4_t_end, settle_t_end=None):
    """The runs of a plan; ``fig4_t_end`` = (R_S, R_L) durations (t0) of the paper's Fig. 4 runs;
    ``settle_t_end`` (t0; None: the plan's) that of the runs slow to become stationary, the
    Gamma = 2 wall run in R_S and the runs at area fraction 0.3 and below."""
    from reduced2d.shape import rod_area
    import math
    wall_area_fraction = 500 * rod_area(2.0) / (math.pi * R_SMALL ** 2)
    equal_area = round(wall_area_fraction, 4)
    runs = [
        _run("gamma2_n500", "wall", gamma=2.0, n_rods=500, t_end=settle_t_end),
        _run("gamma3_n500", "wall", gamma=3.0, n_rods=500),
        _run("gamma4_n500", "wall", gamma=4.0, n_rods=500),
        _run(f"gamma2_rho{wall_area_fraction:.3f}_aspect1.1", "wall equal_area", gamma=2.0,
             area_fraction=equal_area, aspect_ratio=1.1),
        _run("gamma2_n900", "fig2c", gamma=2.0, n_rods=900),
        _run("gamma4_n900", "fig2c", gamma=4.0, n_rods=900),
        _run("gamma3_n900", "small", gamma=3.0, n_rods=900),
        _run("gamma3_n5500_large", "large", gamma=3.0, n_rods=5500, radius=R_LARGE),
        _run("independent_gamma3_n900", "independent", gamma=3.0, n_rods=900, seeds=[1], **NO_CONTACTS),
        _run("independent_gamma3_n5500_large", "independent large", gamma=3.0, n_rods=5500, radius=R_LARGE,
             seeds=[1], **NO_CONTACTS),
        _run("paper_fig4_rho0.68", "fig4", area_fraction=PAPER_FIG4_AREA_FRACTION, drive=PAPER_FIG4_DRIVE,
             t_end=fig4_t_end[0]),
        _run("paper_fig4_rho0.68_large", "fig4 large", area_fraction=PAPER_FIG4_AREA_FRACTION, radius=R_LARGE,
             drive=PAPER_FIG4_DRIVE, t_end=fig4_t_end[1]),
    ]
    runs += [_run(f"density_{phi:g}", "density aspect" if phi == 0.3 else "density", area_fraction=phi,
                  t_end=settle_t_end if phi <= 0.3 else None) for phi in densities]
    runs += [_run(f"aspect_{a:g}", "aspect", area_fraction=0.3, aspect_ratio=a, t_end=settle_t_end)
             for a in aspects if a != 2.0]
    runs += [_run(f"fixed_friction_gamma{g:g}_n500", "protocol", gamma=g, n_rods=500,
                  calibration="fixed_friction") for g in (2.0, 4.0)]
    runs += [_run(f"paper_drive_V{v:g}_n500", "noise", gamma=2.0, n_rods=500, drive=(0.25, v), **ELASTIC_WALL)
             for v in noise_variances]
    runs.append(_run(f"paper_drive_V0.16_rho{wall_area_fraction:.3f}_aspect1.1", "noise equal_area", gamma=2.0,
                     area_fraction=equal_area, aspect_ratio=1.1, drive=(0.25, 0.16), **ELASTIC_WALL))
    return runs


def full() -> dict:
    """The paper's 3D sweep and fitted calibration; every collective run with three seeds, each
    to 1800 t0 (40 s; R_L to 1200 t0, the Fig. 4 runs at the paper's drive to 1500 and 600 t0;
    the Gamma = 2 wall run in R_S and the runs at area fraction 0.3 and below, which order
    slowly, to 4000 t0), analysed from where the wall population and the local order have
    converged (at least 200 t0); of the paper-drive runs at Gamma = 2 only V = 0.16. About
    an hour on two cores (66 min measured, the cores shared for 13 of them)."""
    return {
        "name": "full",
        "single_rod": {"gammas": [1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.25,
                                  4.5, 4.75, 5.0],
                       "seeds": 8, "duration_s": 60.0, "pdf_gamma": 2.0},
        "calibration": {"source": "fit", "protocol": "free_friction", "bootstrap": 200,
                        "taus_s": [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0],
                        "gammas": [2.0 + 0.25 * k for k in range(13)]},
        "collective": {"t_end": 1800.0, "large_t_end": 1200.0, "min_from_time": 200.0, "output_interval": 2.0,
                       "seeds": [1, 2, 3], "checkpoint_interval": 100.0,
                       "runs": _collective_runs([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [1.1, 1.5, 2.0, 3.0, 4.0],
                                                [0.16], (1500.0, 600.0), settle_t_end=4000.0)},
        "blocks": 5,
    }


def quick() -> dict:
    """Smaller and shorter: 3D at three Gammas for 30 s, the shipped calibration, one seed per
    collective run to 1000 t0 (R_L to 800 t0; the Fig. 4 runs to 800 and 400 t0), density
    series up to area fraction 0.5. Within 15 minutes on two cores."""
    plan = full()
    plan.update(name="quick", blocks=5)
    plan["single_rod"] = {"gammas": [2.0, 3.0, 4.0], "seeds": 4, "duration_s": 30.0, "pdf_gamma": 2.0}
    plan["calibration"].update(source="shipped", bootstrap=50)
    plan["collective"] = {"t_end": 1000.0, "large_t_end": 800.0, "min_from_time": 200.0, "output_interval": 2.0,
                          "seeds": [1], "checkpoint_interval": 100.0,
                          "runs": _collective_runs([0.1, 0.2, 0.3, 0.4, 0.5], [1.1, 1.5, 2.0, 3.0, 4.0],
                                                   [0.0625, 0.16, 0.625], (800.0, 400.0))}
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
        raise ParameterError(f"plan {path} cannot be read ({err.strerror})") from None
    except ValueError:
        raise ParameterError(f"plan {path} is not JSON") from None
    need = set(full())
    if not isinstance(plan, dict) or not need <= set(plan):
        missing = sorted(need - set(plan)) if isinstance(plan, dict) else sorted(need)
        raise ParameterError(f"plan {path} is not a plan (missing {', '.join(missing)})")
    problem = check(plan)
    if problem:
        raise ParameterError(f"plan {path}: {problem}")
    return plan


def check(plan: dict) -> str | None:
    """What is wrong with a plan's tables (None if nothing), before anything runs."""
    import math
    extra = sorted(set(plan) - set(full()))
    if extra:
        return f"unknown key(s) {', '.join(extra)}"
    tables = {"single_rod": ("gammas", "seeds", "duration_s", "pdf_gamma"),
              "calibration": ("source", "protocol", "bootstrap", "taus_s", "gammas"),
              "collective": ("t_end", "large_t_end", "min_from_time", "output_interval", "seeds",
                             "checkpoint_interval", "runs")}
    for name, keys in tables.items():
        table = plan[name]
        if not isinstance(table, dict) or not set(keys) <= set(table):
            return f"{name} must be a table with {', '.join(keys)}"

    def number(v, lo, hi):
        return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi
    s, c, k = plan["single_rod"], plan["calibration"], plan["collective"]
    if not (isinstance(s["gammas"], list) and s["gammas"] and all(number(g, 0, 10) for g in s["gammas"])):
        return "single_rod.gammas must be a list of Gamma in [0, 10]"
    if not (isinstance(s["seeds"], int) and 1 <= s["seeds"] <= 10000 and number(s["duration_s"], 0.2, 1e5)):
        return "single_rod.seeds must be in [1, 10000] and duration_s in [0.2, 1e5] s"
    if c["source"] not in ("fit", "shipped") or c["protocol"] not in PROTOCOLS:
        return f"calibration.source must be fit or shipped and protocol one of {', '.join(PROTOCOLS)}"
    if c["source"] == "fit" and not all(any(abs(g - h) < 1e-9 for h in s["gammas"]) for g in c["gammas"]):
        return "calibration.gammas must be among single_rod.gammas when the source is fit"
    if not (isinstance(plan["blocks"], int) and 2 <= plan["blocks"] <= 100):
        return "blocks must be a whole number in [2, 100]"
    if not (isinstance(k["seeds"], list) and k["seeds"] and len(set(k["seeds"])) == len(k["seeds"])
            and all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x < 2 ** 31 for x in k["seeds"])):
        return "collective.seeds must be a list of distinct whole numbers in [0, 2^31)"
    for key in ("t_end", "large_t_end", "min_from_time", "output_interval", "checkpoint_interval"):
        if not number(k[key], 0 if "from" in key else 1e-6, 1e9):
            return f"collective.{key} must be a number of t0 in (0, 1e9]"
    if not (isinstance(k["runs"], list) and k["runs"] and all(isinstance(r, dict) and {"name", "roles", "gamma", "model"} <= set(r) for r in k["runs"])):
        return "collective.runs must be a list of runs (name, roles, gamma, model)"
    return None


def run_table(plan: dict, run: dict, seed: int) -> dict:
    """The [run] table of one collective run and seed: its own t_end if it names one, else the
    plan's (the large system has its own)."""
    c = plan["collective"]
    t_end = run.get("t_end", c["large_t_end"] if "large" in run["roles"] else c["t_end"])
    return {"t_end": t_end, "output_interval": c["output_interval"],
            "checkpoint_interval": c["checkpoint_interval"], "seed": seed}

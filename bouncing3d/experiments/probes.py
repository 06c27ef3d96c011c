"""The measurements behind docs/bouncing3d.md (artefacts and model choices).

``python -m bouncing3d.experiments.probes [--duration S] [--seeds N]`` prints JSON: for
each variant of the default model, the drift along / across the axis at
Gamma = 3 (and Gamma = 0.8 for the creep), impacts per cycle and the number of
seeds locked in a flat, non-drifting bounce, plus drop-test restitutions.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..bullet import EngineSettings
from ..rod import Rod
from ..run import RunConfig, simulate, drop_test
from ..stats import drift_velocity, mean_sem, impact_mask

VARIANTS = {
    "default": ({}, {}, {}),
    "probe_settings_no_rolling_friction_low_threshold": (
        {"rolling_friction_m": 0.0}, {"restitution_velocity_threshold_m_s": 1e-4}, {}),
    "no_rolling_friction": ({"rolling_friction_m": 0.0}, {}, {}),
    "roughness_0": ({"roughness_slope_rad": 0.0}, {}, {}),
    "roughness_0.03": ({"roughness_slope_rad": 0.03}, {}, {}),
    "line_contact_4_segments": ({}, {"rod_segments": 4}, {}),
    "line_contact_4_segments_roughness_0": ({"roughness_slope_rad": 0.0}, {"rod_segments": 4}, {}),
    "line_contact_4_segments_tilt_0.02": ({}, {"rod_segments": 4}, {"tilt_rad": 0.02}),
    "capsule": ({"shape": "capsule"}, {}, {}),
    "plane_plate": ({}, {"plate_shape": "plane"}, {}),
    "maximal_coordinates": ({}, {"maximal_coordinates": True}, {}),
    "scale_1000": ({}, {"length_scale": 1000.0}, {}),
    "erp_0.2": ({}, {"erp": 0.2}, {}),
    "friction_0.5": ({"lateral_friction": 0.5}, {}, {}),
    "restitution_0.6": ({"restitution": 0.6}, {}, {}),
    "restitution_0.7": ({"restitution": 0.7}, {}, {}),
    "tie_break_plus_symmetric": ({"com_offset_fraction": 0.0}, {}, {"tie_break": "plus"}),
    "tie_break_alternate_symmetric": ({"com_offset_fraction": 0.0}, {}, {}),
}


def measure(args):
    name, gamma, duration, seeds = args
    rod_kw, eng_kw, run_kw = VARIANTS[name]
    cfg = RunConfig(gamma=gamma, duration_s=duration, seeds=tuple(range(seeds)),
                    rod=Rod(**rod_kw), settings=EngineSettings(**eng_kw), **run_kw)
    res = simulate(cfg)
    v = np.array([drift_velocity(r.t_s, r.com_m, r.quat) for r in res]) * 1e3
    finite = bool(np.all(np.isfinite(v)))
    (mp_, sp), (mq, sq) = mean_sem(v[:, 0]), mean_sem(v[:, 1])
    ipc = np.mean([np.sum(impact_mask(r.impact_flight_s)) for r in res]) / (duration * cfg.frequency_hz)
    flat = int(sum(1 for r in res if len(r.impact_end) and np.mean(r.impact_end[-50:] == 0) == 1.0))
    return {"variant": name, "gamma": gamma, "v_parallel_mm_s": mp_, "v_parallel_sem_mm_s": sp,
            "v_perpendicular_mm_s": mq, "v_perpendicular_sem_mm_s": sq,
            "v_perpendicular_abs_max_mm_s": float(np.abs(v[:, 1]).max()),
            "impacts_per_cycle": float(ipc), "seeds_locked_flat": flat, "n_seeds": seeds,
            "finite": finite, "max_penetration_m": float(max(r.max_penetration_m for r in res))}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--seeds", type=int, default=8)
    p.add_argument("--workers", type=int, default=None)
    a = p.parse_args(argv)
    jobs = [(n, 3.0, a.duration, a.seeds) for n in VARIANTS]
    jobs += [(n, 0.8, a.duration / 2, a.seeds) for n in
             ("default", "probe_settings_no_rolling_friction_low_threshold", "no_rolling_friction")]
    with ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn")) as ex:
        rows = list(ex.map(measure, jobs))
    drops = {}
    for label, rod, st in (("default", Rod(), EngineSettings()),
                           ("line_contact_4_segments", Rod(), EngineSettings(rod_segments=4)),
                           ("default_erp_0.2", Rod(), EngineSettings(erp=0.2)),
                           ("line_contact_erp_0.2", Rod(), EngineSettings(rod_segments=4, erp=0.2))):
        drops[label] = {f"{h * 1e3:g}_mm": drop_test(rod, st, height_m=h, duration_s=0.1)["e_eff"]
                        for h in (1e-4, 2e-3, 2e-2)}
    print(json.dumps({"variants": rows, "drop_test_e_eff": drops}, indent=1))


if __name__ == "__main__":
    main()

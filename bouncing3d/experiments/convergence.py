"""Numerical convergence: rerun with half the time step and tighter settings.

The refined run halves the time step, the restitution velocity threshold is
kept (it is a physical model parameter, in m/s), the solver iterations are
doubled and the collision margin and contact breaking threshold halved.  Both
runs use the same seeds and run in separate processes.
"""
from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import replace

import numpy as np

from ..run import RunConfig
from ..stats import run_statistics, mean_sem


def refined(config: RunConfig) -> RunConfig:
    """The same run with half the time step and tighter numerical settings."""
    st = config.settings
    return replace(config, settings=replace(
        st, time_step_s=st.time_step_s / 2, solver_iterations=2 * st.solver_iterations,
        collision_margin_m=st.collision_margin_m / 2,
        contact_breaking_threshold_m=st.contact_breaking_threshold_m / 2))


def _stats(config: RunConfig):
    from ..run import simulate
    out = []
    for r in simulate(config):
        out.append(run_statistics({"t_s": r.t_s, "com_m": r.com_m, "quat": r.quat,
                                   "impact_t_s": r.impact_t_s,
                                   "impact_phase_rad": r.impact_phase_rad,
                                   "impact_flight_s": r.impact_flight_s}, config.frequency_hz))
    return out


def convergence(config: RunConfig, executor: Executor | None = None) -> dict:
    """Drift and noise at the given and the refined settings, and their changes.

    Returns gamma, time steps, and for v_parallel_mm_s, v_rms_mm_s,
    rotational_diffusion_rad2_s: values (coarse, fine), sems, the change
    fine - coarse with its combined sem, and the relative change.
    """
    from ..sweep import default_executor
    own = executor is None
    ex = default_executor(2) if own else executor
    try:
        fa, fb = ex.submit(_stats, config), ex.submit(_stats, refined(config))
        a, b = fa.result(), fb.result()
    finally:
        if own:
            ex.shutdown()
    out = {"gamma": config.gamma, "time_step_s": [config.settings.time_step_s,
                                                  config.settings.time_step_s / 2],
           "n_seeds": len(config.seeds), "duration_s": config.duration_s}
    for key, name, k in (("v_parallel_m_s", "v_parallel_mm_s", 1e3),
                         ("v_rms_m_s", "v_rms_mm_s", 1e3),
                         ("rotational_diffusion_rad2_s", "rotational_diffusion_rad2_s", 1.0),
                         ("impacts_per_cycle", "impacts_per_cycle", 1.0)):
        ma, sa = mean_sem([x[key] * k for x in a])
        mb, sb = mean_sem([x[key] * k for x in b])
        out[name] = {"coarse": ma, "fine": mb, "coarse_sem": sa, "fine_sem": sb,
                     "change": mb - ma, "change_sem": float(np.hypot(sa, sb)),
                     "relative_change": (mb - ma) / ma if ma else float("nan")}
    return out

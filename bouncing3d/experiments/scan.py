"""Scans of the contact model: one Gamma sweep per (restitution, roughness) pair.

Each variant is a full sweep file ``<outdir>/e<e>_s<slope>.h5`` (resumable, as
:func:`bouncing3d.sweep.run_sweep`); the per-Gamma statistics of every variant
(:func:`bouncing3d.stats.summarize`) are collected in ``<outdir>/scan.json``.
"""
from __future__ import annotations

import math
import os
from dataclasses import replace

from rods_common.files import write_json

from .. import io
from ..run import RunConfig
from ..stats import summarize
from ..sweep import run_sweep


def variant_name(restitution: float, roughness_slope_rad: float) -> str:
    return f"e{restitution:g}_s{roughness_slope_rad:g}"


def run_scan(outdir: str, base: RunConfig, restitutions, roughnesses, gammas, seeds,
             executor=None, rods_per_world: int = 8) -> list[dict]:
    """Sweep every (restitution, roughness) pair; returns one row per (variant,
    Gamma) with the variant's ``restitution`` and ``roughness_slope_rad`` beside
    the statistics of :func:`summarize`, and writes them to ``outdir/scan.json``.
    Variants already complete in ``outdir`` are not rerun."""
    os.makedirs(outdir, exist_ok=True)
    rows = []
    for e in restitutions:
        for a in roughnesses:
            cfg = replace(base, rod=base.rod.replace(restitution=float(e),
                                                     roughness_slope_rad=float(a)))
            path = os.path.join(outdir, variant_name(e, a) + ".h5")
            run_sweep(path, cfg, gammas, seeds, rods_per_world=rods_per_world,
                      executor=executor, resume=True)
            _, runs = io.read(path)
            for row in summarize(runs, base.frequency_hz):
                rows.append({"restitution": float(e), "roughness_slope_rad": float(a),
                             "restitution_law": base.rod.restitution_law, **row})
    write_json(os.path.join(outdir, "scan.json"), rows, indent=1, default=float)
    return rows


# ---------------------------------------------------------------- the criteria
# Fixed before the scan (docs/bouncing3d.md, "Choosing the contact model"); each ties
# the model to a material measurement (M) or to the paper's single-rod section (P1-P5).
MATERIAL_RESTITUTION = (0.8, 0.9)      # e of polymer on hard plates at ~0.1 m/s
CAMERA_CYCLES_MIN = 1.0                # cycles between camera impacts at Gamma >= 3
PHASE_SPREAD_MIN = 0.6                 # impact phase spread at Gamma >= 2
PERP_SPREAD = (0.1, 1.0)               # sd_perp / sd_par at 0.1 s, Gamma = 2
UPRIGHT_MAX = 0.05                     # fraction of time tilted above 30 degrees


def criteria(rows: list[dict], restitution: float) -> dict:
    """Pass/fail of each criterion for one variant.

    rows : the per-Gamma rows of :func:`summarize` for this variant; restitution : its
    e at the reference speed.  Returns {name: bool} for M, P1..P5 and, per criterion,
    the Gamma values where it fails (``<name>_fails``).
    """
    by_g = {round(r["gamma"], 6): r for r in rows}
    out = {}

    def record(name, fails):
        out[name] = not fails
        out[name + "_fails"] = sorted(fails)

    out["M"] = MATERIAL_RESTITUTION[0] <= restitution <= MATERIAL_RESTITUTION[1]
    record("P1", [g for g, r in by_g.items() if g >= 2.0
                  and not r["v_parallel_mm_s"] > 3 * _nan0(r["v_parallel_sem_mm_s"])])
    fails = []
    ladder = [by_g[g] for g in (2.0, 3.0, 4.0, 5.0) if g in by_g]
    for a, b in zip(ladder, ladder[1:]):
        for key in ("v_parallel", "v_rms"):
            drop = a[f"{key}_mm_s"] - b[f"{key}_mm_s"]
            if drop > 2 * math.hypot(_nan0(a[f"{key}_sem_mm_s"]), _nan0(b[f"{key}_sem_mm_s"])):
                fails.append(b["gamma"])
    record("P2", set(fails))
    record("P3", [g for g, r in by_g.items()
                  if (g >= 3.0 and r["impacts_per_cycle_camera"] * CAMERA_CYCLES_MIN > 1.0)
                  or (g >= 2.0 and not r["impact_phase_spread"] >= PHASE_SPREAD_MIN)])
    fails = [g for g, r in by_g.items() if g >= 2.0
             and abs(r["v_perpendicular_mm_s"]) > 3 * _nan0(r["v_perpendicular_sem_mm_s"])]
    if 2.0 in by_g and not PERP_SPREAD[0] <= by_g[2.0]["perpendicular_spread"] < PERP_SPREAD[1]:
        fails.append(2.0)
    record("P4", set(fails))
    record("P5", [g for g, r in by_g.items() if not r["upright_fraction"] < UPRIGHT_MAX])
    return out


def _nan0(x) -> float:
    return 0.0 if x is None or not math.isfinite(x) else float(x)


def choose(rows: list[dict]) -> tuple[dict, list[dict]]:
    """Apply the rule: among the variants meeting M, the one meeting P1-P5 at the most
    (criterion, Gamma) points, i.e. with the fewest failing points; then the most
    criteria met everywhere; a tie goes to the smaller roughness.  rows : the output
    of :func:`run_scan`.  Returns (the chosen variant's verdicts, every variant's)."""
    variants = {}
    for r in rows:
        variants.setdefault((r["restitution"], r["roughness_slope_rad"]), []).append(r)
    table = []
    for (e, a), rs in sorted(variants.items()):
        c = criteria(rs, e)
        n_pass = sum(c[k] for k in ("P1", "P2", "P3", "P4", "P5"))
        n_fail_points = sum(len(c[k + "_fails"]) for k in ("P1", "P2", "P3", "P4", "P5"))
        table.append({"restitution": e, "roughness_slope_rad": a, "passes": n_pass,
                      "failing_points": n_fail_points, **c})
    eligible = [t for t in table if t["M"]]
    if not eligible:
        raise ValueError("no variant of the scan meets the material criterion M "
                         f"(restitution in {list(MATERIAL_RESTITUTION)})")
    best = min(eligible, key=lambda t: (t["failing_points"], -t["passes"], t["roughness_slope_rad"]))
    return best, table

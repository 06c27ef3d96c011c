"""The report (Markdown with the figures inline) and ``claims.json`` of a reproduction."""
from __future__ import annotations

import os

from rods_common.files import write_text

from . import figures
from .claims import SERIES, area_fraction
from .claims import criteria_provenance
from .claims import verdict as claims_verdict
from .pipeline import write_json


def _fmt(x, digits=3):
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{digits}g}"


def _pm(entry, digits=3):
    return f"{_fmt(entry['value'], digits)} ± {_fmt(entry['error'], 2)}"


def _q_series(results, names, variable, label):
    """(label, x, Q, error) of the runs ``names``, in increasing x = variable(model)."""
    rows = sorted((variable(results[n]["model"]), results[n]["Q"]["value"], results[n]["Q"]["error"])
                  for n in names)
    return (label, *map(list, zip(*rows)))


def make_figures(outdir, results, plan):
    """Write the comparison figures; returns {name: path relative to outdir}."""
    folder = os.path.join(outdir, "figures")
    os.makedirs(folder, exist_ok=True)

    def path(name):
        return os.path.join(folder, name + ".png")

    r = results
    series = {role: [x["name"] for x in plan["collective"]["runs"] if role in x["roles"]]
              for role in ("density", "aspect", "noise", "protocol", "fig4")}
    fig4 = sorted(series["fig4"], key=lambda n: r[n]["model"]["radius"])
    made = {
        "snapshots": figures.snapshots(path("fig2ab_snapshots"), [r["gamma2_n500"], r["gamma4_n500"]],
                                       [r"$\Gamma = 2$", r"$\Gamma = 4$"]),
        "rho_gamma": figures.radial_profiles(path("fig2c_density_gamma"), [r["gamma2_n500"], r["gamma4_n500"]],
                                             [r"$\Gamma = 2$", r"$\Gamma = 4$"], "N = 500, $R_S$"),
        "rho_aspect": figures.radial_profiles(path("fig2d_density_aspect"),
                                              [r["gamma2_n500"], r[next(n for n in r if n.startswith("gamma2_rho") and n.endswith("aspect1.1"))]],
                                              [r"$A_r = 2$", r"$A_r = 1.1$"], r"$\Gamma = 2$"),
        "fluctuations": figures.number_fluctuations(path("fig3a_number_fluctuations"),
                                                    [r["gamma3_n900"], r["gamma3_n5500_large"]],
                                                    [r"$R_S$", r"$R_L$"]),
        "order": figures.order_series(path("fig3bc_order"), [
            _q_series(r, series["density"], SERIES["area_fraction"], r"area fraction $\rho$"),
            _q_series(r, series["aspect"], SERIES["aspect_ratio"], r"aspect ratio $A_r$")]),
        "field_small": figures.velocity_field(path("fig4b_velocity_field_small"), r["gamma3_n900"],
                                              r"$\Gamma = 3$, $N = 900$, $R_S$"),
        "field_large": figures.velocity_field(path("fig4c_velocity_field_large"), r["gamma3_n5500_large"],
                                              r"$\Gamma = 3$, $N = 5500$, $R_L$"),
        "field_paper_small": figures.velocity_field(path("fig4b_velocity_field_paper_drive"), r[fig4[0]],
                                                    r"$F_0 = 1$, $\rho = 0.68$, $R_S$"),
        "field_paper_large": figures.velocity_field(path("fig4c_velocity_field_paper_drive_large"), r[fig4[1]],
                                                    r"$F_0 = 1$, $\rho = 0.68$, $R_L$"),
        "correlation": figures.correlations(path("fig4d_velocity_correlation"),
                                            [r["gamma3_n900"], r["gamma3_n5500_large"], r[fig4[0]], r[fig4[1]]],
                                            [r"$\Gamma = 3$, $R_S$", r"$\Gamma = 3$, $R_L$",
                                             r"$F_0 = 1$, $\rho = 0.68$, $R_S$", r"$F_0 = 1$, $\rho = 0.68$, $R_L$"]),
        "angle": figures.angle_distributions(path("fig4e_velocity_orientation"),
                                             [r["gamma3_n900"], r["gamma3_n5500_large"]], [r"$R_S$", r"$R_L$"]),
    }
    points = []
    for n in ["gamma2_n500", "gamma4_n500"] + series["protocol"] + series["noise"]:
        model = r[n]["model"]
        points.append((n, model["drive_variance"] / model["drive_mean"] ** 2,
                       r[n]["wall_fraction"]["value"], r[n]["wall_fraction"]["error"]))
    made["noise"] = figures.aggregation_against_noise(path("aggregation_against_noise"), points)
    return {k: os.path.relpath(v, outdir) for k, v in made.items()}


def _verdict(c):
    if c["holds"] is None:
        return f"undecided ({c['undecided'].replace('_', ' ')})"
    return "holds" if c["holds"] else "fails"


def _halves(c):
    h = c.get("statistic_halves")
    return "n/a" if not h else " / ".join(_fmt(x["value"]) for x in h)


def _cell(text):
    """Text for a Markdown table cell (a | would end the cell)."""
    return str(text).replace("|", "&#124;")


def _claims_table(claims):
    lines = ["| claim | source | criterion | deciding statistic | measured | ± | halves | reference | verdict "
             "| previous criterion: measured, holds |", "|---|---|---|---|---|---|---|---|---|---|"]
    for c in claims:
        first = (f"{_fmt(c['measured_v1'])}, {_fmt(c['holds_v1'])}" if "criterion_v1" in c else "unchanged")
        ref = (f"{_fmt(c['reference'])} ± {_fmt(c.get('reference_error'), 2)}" if "reference" in c else "")
        lines.append(f"| {_cell(c['claim'])} | {c['source']} | {_cell(c['criterion'])} | {_cell(c['statistic'])} "
                     f"| {_fmt(c['measured'])} "
                     f"| {_fmt(c['uncertainty'], 2)} | {_halves(c)} | {ref} | {_verdict(c)} | {first} |")
    return lines


def _quotes(claims):
    lines = []
    for c in claims:
        lines.append(f"* **{c['claim']}.** Paper: \"{c['quote']}\"")
        if c.get("drift") and c["holds"] is None:
            lines.append(f"  Between the halves the deciding statistic moves by {_fmt(c['drift']['change'])} "
                         f"({_fmt(c['drift']['share_of_distance'])} of its distance to the threshold).")
        if "criterion_v1" in c:
            lines.append(f"  Previous criterion: {c['criterion_v1']}. Changed because {c['change']}.")
    return lines


def _runs_table(results, plan):
    lines = ["| run | N | R (d) | A_r | area fraction | F | V | friction | seeds | windows (t0) | stationary "
             "(wall, Q) | wall aggregation | wall fraction | Q | slope of Delta n | C(r) length, 0.25 s (d) "
             "| C(r) length, 5 s (d) | swirl coherence | mean cos |",
             "|" + "---|" * 19]
    for run in plan["collective"]["runs"]:
        m = results[run["name"]]
        model = m["model"]
        windows = ", ".join(f"{w['from_time']:g}-{w['to_time']:g}" for w in m["windows"])
        still = ", ".join(_fmt(m["stationary"][q]) for q in ("wall_fraction", "Q"))
        lines.append(
            f"| {run['name']} | {model['n_rods']} | {model['radius']:g} | {model['aspect_ratio']:g} "
            f"| {area_fraction(model):.3f} | {model['drive_mean']:.3g} | {model['drive_variance']:.3g} "
            f"| {model['friction']:.3g} | {m['seeds']} | {windows} | {still} | {_pm(m['wall_aggregation'])} "
            f"| {_pm(m['wall_fraction'])} | {_pm(m['Q'])} | {_pm(m['fluctuation_slope'])} "
            f"| {_pm(m['contact_decay_length_short'])} | {_pm(m['contact_decay_length'])} "
            f"| {_pm(m['swirl_coherence'])} | {_pm(m['velocity_orientation_mean_cos'])} |")
    return lines


def _single_rod_table(rows):
    lines = ["| Gamma | drift (mm/s) | sideways (mm/s) | rms speed (mm/s) | cycles between impacts "
             "| impact phase spread | seeds x s |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['gamma']:g} | {r['v_parallel_mm_s']:.2f} ± {r['v_parallel_sem_mm_s']:.2f} "
                     f"| {r['v_perpendicular_mm_s']:.2f} ± {r['v_perpendicular_sem_mm_s']:.2f} "
                     f"| {r['v_rms_mm_s']:.1f} | {r['cycles_between_impacts']:.2f} | {r['impact_phase_spread']:.2f} "
                     f"| {r['n_seeds']} x {r['duration_s']:g} |")
    return lines


def _calibration_table(data):
    lines = ["| A_r | Gamma | F (m g) | V ((m g)^2) | friction (m/t0) | noise time (t0) | V/F^2 "
             "| D_r (rad^2/s) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(data["gammas"], key=lambda r: (r.get("aspect_ratio", 2.0), r["gamma"])):
        dr = (r.get("si") or {}).get("rotational_diffusion_rad2_s")
        lines.append(f"| {r.get('aspect_ratio', 2.0):g} | {r['gamma']:g} | {r['drive_mean']:.3g} ± "
                     f"{r.get('drive_mean_err') or 0:.2g} | {r['drive_variance']:.3g} ± {r.get('drive_variance_err') or 0:.2g} | "
                     f"{r['friction']:.3g} | {r['noise_time']:.3g} | {r['drive_variance'] / r['drive_mean'] ** 2:.3g} "
                     f"| {'n/a' if dr is None else f'{dr:.2g}'} |")
    return lines


def write(outdir, plan, rows, single_rod_figures, calibrations, results, claims, elapsed_s):
    """Write report.md and claims.json into ``outdir``; returns the report's path."""
    write_json(os.path.join(outdir, "claims.json"), claims)
    figs = make_figures(outdir, results, plan)
    c = plan["collective"]
    count = claims_verdict(claims)
    criteria = criteria_provenance()
    img = lambda key, alt: f"![{alt}]({figs[key]})"   # noqa: E731
    text = [
        f"# Swarming and swirling of polar rods: reproduction ({plan['name']} plan)", "",
        f"**{count['holds']} of {count['counted']} claims hold, {count['fails']} fail, {count['undecided']} are "
        f"undecided** (every claim counts). Criteria: `reproduction/criteria.toml` (sha256 "
        f"{criteria['sha256'][:12]}, last committed in {criteria['commit'] or 'n/a'}). Wall time "
        f"{elapsed_s / 60:.1f} min (this invocation; a rerun reuses what an earlier one wrote). "
        f"Collective runs: seeds {', '.join(map(str, c['seeds']))}, each to "
        f"t = {c['t_end']:g} t0 (the large system to {c['large_t_end']:g} t0, runs that name their own end to "
        f"it), frames every {c['output_interval']:g} t0, analysed from where the fraction of rods at the wall "
        f"stops changing (at least {c['min_from_time']:g} t0). Errors: per seed, standard errors over "
        f"{plan['blocks']} disjoint blocks of time (velocity measures: over the blocks that hold whole "
        "displacements, none if fewer than two; the Delta n slope: its own 10-block jackknife); over seeds, "
        "the larger of the propagated block errors and the seeds' scatter. 'Beyond error' = by more than two. "
        "A claim is decided on its own statistic, on the whole window and on each half (criteria.toml); the "
        "stationarity of the wall fraction and Q is a diagnostic. "
        "Units: d = 4.76 mm, t0 = 22.0 ms, force m g. Every number below is in `claims.json` and in "
        "`collective/<run>.json`.", "",
        "## Claims", "", *_claims_table(claims), "", "### What the paper says", "", *_quotes(claims), "",
        "## Single rod (Fig. 1)", "",
        f"3D sweep: Gamma {', '.join(f'{g:g}' for g in plan['single_rod']['gammas'])}, "
        f"{plan['single_rod']['seeds']} seeds x {plan['single_rod']['duration_s']:g} s.", "",
        *_single_rod_table(rows), "",
        *[f"![single rod]({os.path.relpath(p, outdir)})" for p in single_rod_figures], "",
        "## Calibration", "",
        f"Main drive (`calibration.json`, {plan['calibration']['source']}; fitted: "
        f"{', '.join(calibrations['main']['fitted'])}):", "", *_calibration_table(calibrations["main"]), "",
        "Friction held at 5 m/t0, only F and V fitted, as the paper did (`calibration_fixed_friction.json`):", "",
        *_calibration_table(calibrations["fixed_friction"]), "",
        "## Wall aggregation (Fig. 2)", "",
        img("snapshots", "snapshots"), img("rho_gamma", "rho(r/R) against Gamma"),
        img("rho_aspect", "rho(r/R) against aspect ratio"), "",
        "## Number fluctuations and local order (Fig. 3)", "",
        img("fluctuations", "number fluctuations"), img("order", "Q against density and aspect ratio"), "",
        "## Velocity field, correlations and alignment (Fig. 4)", "",
        img("field_small", "velocity field R_S"), img("field_large", "velocity field R_L"), "",
        img("field_paper_small", "velocity field, paper's drive, R_S"),
        img("field_paper_large", "velocity field, paper's drive, R_L"), "",
        img("correlation", "C(r)"), img("angle", "angle distribution"), "",
        "## How aggregation depends on the drive", "",
        "Runs `fixed_friction_*` take the fixed-friction calibration; runs `paper_drive_*` hold the paper's "
        "F = 0.25 (its Gamma = 2) and vary V, with the model's default friction 5 m/t0 and noise time 0.6 t0, at "
        "the paper's elastic (frictionless) wall.", "",
        img("noise", "wall fraction against V/F^2"), "",
        "## Every run", "", *_runs_table(results, plan), "",
    ]
    path = os.path.join(outdir, "report.md")
    write_text(path, "\n".join(text))
    return path

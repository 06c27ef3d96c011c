"""PNG figures: the paper's Fig. 1 (displacement PDFs), drift against Gamma,
and a side view of the rod's two ends above the moving plate."""
from __future__ import annotations

import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from rods_common.files import refuse_existing  # noqa: E402

from .bullet import G_M_S2  # noqa: E402
from .stats import displacement_pdfs, summarize  # noqa: E402

TAUS_S = (0.1, 0.2, 0.5, 1.0)


def _save(fig, path, overwrite):
    refuse_existing(path, overwrite)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def nearest_gamma(runs, gamma):
    return min(runs, key=lambda g: abs(g - gamma))


def fig_displacement_pdfs(runs_at_gamma, gamma, path, taus_s=TAUS_S, overwrite=False):
    """Fig. 1(a,b): PDFs of displacement parallel / perpendicular to the axis [mm]."""
    t = runs_at_gamma[0]["t_s"]
    taus = [x for x in taus_s if x < 0.5 * (t[-1] - t[0])]
    from .stats import displacements
    lag = int(round(max(taus) / (t[1] - t[0])))
    dmax = 1e-4 + 1.1 * max(np.abs(np.concatenate(displacements(r["com_m"], r["quat"], lag))).max()
                            for r in runs_at_gamma)
    bins = np.linspace(-dmax, dmax, 121)
    pdfs = displacement_pdfs(runs_at_gamma, taus, bins)
    c = 0.5 * (bins[1:] + bins[:-1]) * 1e3
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for tau in taus:
        par, perp = pdfs[tau]
        ax[0].semilogy(c, par / 1e3, label=f"tau = {tau:g} s")
        ax[1].semilogy(c, perp / 1e3, label=f"tau = {tau:g} s")
    ax[0].set_xlabel("displacement parallel to axis [mm] (+ = light end)")
    ax[1].set_xlabel("displacement perpendicular to axis [mm]")
    ax[0].set_ylabel("PDF [1/mm]")
    ax[0].legend(fontsize=8)
    fig.suptitle(f"Single polar rod, Gamma = {gamma:g}, {len(runs_at_gamma)} seeds")
    fig.tight_layout()
    return _save(fig, path, overwrite)


def fig_drift(rows, frequency_hz, path, overwrite=False):
    """Mean drift along the axis against Gamma, with A w = Gamma g / w on a second axis."""
    g = np.array([r["gamma"] for r in rows])
    v = np.array([r["v_parallel_mm_s"] for r in rows])
    e = np.array([r["v_parallel_sem_mm_s"] or 0.0 for r in rows], float)
    vp = np.array([r["v_perpendicular_mm_s"] for r in rows])
    ep = np.array([r["v_perpendicular_sem_mm_s"] or 0.0 for r in rows], float)
    w = 2 * np.pi * frequency_hz
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.errorbar(g, v, yerr=np.nan_to_num(e), fmt="o-", label="parallel (to light end)")
    ax.errorbar(g, vp, yerr=np.nan_to_num(ep), fmt="s--", label="perpendicular")
    ax.set_xlabel("Gamma")
    ax.set_ylabel("mean velocity [mm/s]")
    sec = ax.secondary_xaxis("top", functions=(lambda x: x * G_M_S2 / w * 1e3,
                                               lambda y: y * w / G_M_S2 / 1e3))
    sec.set_xlabel("plate velocity amplitude A w [mm/s]")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path, overwrite)


def fig_side_view(track, gamma, path, overwrite=False):
    """Plate and the lowest points of both ends against time; ``track`` = (t_s, plate z, light,
    heavy) [s, m] as :func:`bouncing3d.run.side_view_track` gives it."""
    t, zp, light, heavy = track
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t * 1e3, zp * 1e3, "k-", lw=1.5, label="plate")
    ax.plot(t * 1e3, light * 1e3, label="light end (lowest point)")
    ax.plot(t * 1e3, heavy * 1e3, label="heavy end (lowest point)")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("height [mm]")
    ax.set_title(f"Side view, Gamma = {gamma:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path, overwrite)


def make_all(config: dict, runs: dict, outdir: str, side_view, gamma: float = 2.0, overwrite=False) -> list:
    """Write the three figures into ``outdir`` (the Gamma of the runs nearest ``gamma``; the
    side view from ``side_view``, a track of :func:`bouncing3d.run.side_view_track` at it);
    returns their paths."""
    os.makedirs(outdir, exist_ok=True)
    base = config["base"]
    g = nearest_gamma(runs, gamma)
    rows = summarize(runs, base["frequency_hz"])
    paths = [fig_displacement_pdfs(runs[g], g, os.path.join(outdir, f"fig1_pdfs_gamma_{g:g}.png"),
                                   overwrite=overwrite),
             fig_drift(rows, base["frequency_hz"], os.path.join(outdir, "drift_vs_gamma.png"),
                       overwrite=overwrite),
             fig_side_view(side_view, g, os.path.join(outdir, f"side_view_gamma_{g:g}.png"),
                           overwrite=overwrite)]
    return paths

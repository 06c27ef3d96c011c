"""Figures of a calibration file: F and V against Gamma, and 3D against fitted-2D PDFs."""
from __future__ import annotations

import os

import numpy as np
from rods_common.files import refuse_existing

from . import model


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def drive_vs_gamma(data: dict, path: str) -> str:
    """F and V (reduced units) with their bootstrap errors against Gamma; the paper's
    F = 0.25, V = 0.16 at Gamma = 2 for comparison."""
    plt = _plt()
    rows = data["gammas"]
    g = np.array([r["gamma"] for r in rows])
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.4))
    for a, key, label in ((ax[0], "drive_mean", "F (m g)"), (ax[1], "drive_variance", "V ((m g)$^2$)"),
                          (ax[2], "friction", r"$\gamma$ (m / t$_0$)")):
        err = [r.get(key + "_err") or 0.0 for r in rows]
        a.errorbar(g, [r[key] for r in rows], yerr=err, fmt="o-", ms=4, capsize=2, label="fit to 3D")
        a.set_xlabel(r"$\Gamma$")
        a.set_ylabel(label)
    ax[0].plot([2], [0.25], "s", color="C3", label="paper")
    ax[1].plot([2], [0.16], "s", color="C3", label="paper")
    ax[1].set_yscale("log")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def pdfs(data: dict, path: str) -> str:
    """One panel per Gamma: the 3D axial displacement histograms stored in the file (steps)
    and the fitted 2D model's PDFs (dashed) at the same tau, both against the displacement
    standardised by the 3D mean and sd at that tau (so a too narrow or too wide model shows)."""
    plt = _plt()
    rows = data["gammas"]
    n = len(rows)
    cols = min(4, n)
    nr = int(np.ceil(n / cols))
    fig, axes = plt.subplots(nr, cols, figsize=(3.2 * cols, 2.6 * nr), squeeze=False)
    for a, r in zip(axes.flat, rows):
        p = model.model_params(r["drive_mean"], r["drive_variance"], r["friction"], r["noise_time"])
        top = 0.0
        for k, h in enumerate(r.get("pdf_3d", [])):
            m = min(r["misfit"], key=lambda e: abs(e["tau"] - h["tau"]))
            mu, sd = m["mean_3d"], m["sd_3d"]
            edges = (np.linspace(h["lo"], h["hi"], len(h["density"]) + 1) - mu) / sd
            dens = np.asarray(h["density"]) * sd
            a.stairs(dens, edges, color=f"C{k}", label=f"3D, {h['tau']:.3g} t0")
            z = np.linspace(edges[0], edges[-1], 300)
            a.plot(z, model.axial_pdf(p, h["tau"], mu + sd * z) * sd, color=f"C{k}", lw=1, ls="--")
            top = max(top, dens.max())
        a.set_yscale("log")
        a.set_ylim(1e-4 * top, 3 * top)
        a.set_title(rf"$\Gamma$ = {r['gamma']:g} (dashed: fitted 2D)", fontsize=8)
        a.set_xlabel(r"$(\Delta x_\parallel - \langle\Delta x_\parallel\rangle_{3D}) / \sigma_{3D}$", fontsize=8)
    for a in list(axes.flat)[n:]:
        a.axis("off")
    axes.flat[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def all_figures(data: dict, outdir: str, overwrite: bool = False) -> list:
    """Write calibration_drive.png and calibration_pdfs.png into ``outdir``."""
    os.makedirs(outdir, exist_ok=True)
    paths = [os.path.join(outdir, n) for n in ("calibration_drive.png", "calibration_pdfs.png")]
    for p in paths:
        refuse_existing(p, overwrite)
    return [drive_vs_gamma(data, paths[0]), pdfs(data, paths[1])]

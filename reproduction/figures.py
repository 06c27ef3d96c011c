"""The report's figures, comparing runs as the paper's panels do (Figs. 2-4), from the measures.

Each function takes measure dicts (see :mod:`reduced2d.analysis.measure`; lengths in d) and writes one PNG, and
returns its path. Rods are drawn with the heavy half dark, as in reduced2d's figures.
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from reduced2d.analysis import REFERENCE_SLOPES
from reduced2d.analysis.velocity import vorticity
from reduced2d.figures import LINE_SIZE, draw_rods, plain_log_labels, styled, velocity_field_figure


def _nan(values):
    """Numbers with None (a missing measure) as nan, as an array."""
    return np.array([np.nan if v is None else v for v in np.atleast_1d(values)], float)


def _save(fig, path, dpi=150):
    fig.savefig(path, dpi=dpi)
    return str(path)


@styled
def snapshots(path, measures, titles):
    """Last frames of several runs side by side (Fig. 2a,b)."""
    fig = Figure(figsize=(3.3 * len(measures), 3.4), layout="constrained")
    for k, (m, title) in enumerate(zip(measures, titles)):
        ax = fig.add_subplot(1, len(measures), k + 1)
        draw_rods(ax, np.asarray(m["last_positions"]), np.asarray(m["last_angles"]), m["model"]["radius"],
                  m["model"]["aspect_ratio"])
        ax.set_title(title, loc="left")
    return _save(fig, path)


@styled
def radial_profiles(path, measures, labels, title=""):
    """rho(r/R) of several runs (Fig. 2c,d)."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    for m, label in zip(measures, labels):
        c = m["curves"]["rho"]
        ax.plot(c["r_over_R"], c["rho"], "o-", label=label)
    ax.set_xlabel(r"$r/R$")
    ax.set_ylabel(r"area fraction $\rho$")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.legend()
    ax.set_title(title, loc="left")
    return _save(fig, path)


@styled
def number_fluctuations(path, measures, labels):
    """Delta n against n on log axes with the slopes 1/2 and 7/12 (Fig. 3a)."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    lo, hi = np.inf, 0.0
    for m, label, marker in zip(measures, labels, "os^"):
        c = m["curves"]["number_fluctuations"]
        n, dn = np.asarray(c["n"], float), np.asarray(c["delta_n"], float)
        ok = np.isfinite(n) & np.isfinite(dn) & (n > 0) & (dn > 0)
        slope, error = _nan([m["fluctuation_slope"]["value"], m["fluctuation_slope"]["error"]])
        ax.loglog(n[ok], dn[ok], marker, mfc="none", label=f"{label}: {slope:.2f} $\\pm$ {error:.2f}")
        lo, hi = min(lo, n[ok].min(initial=np.inf)), max(hi, n[ok].max(initial=0.0))
    if np.isfinite(lo) and hi > lo:
        x = np.geomspace(lo, hi, 20)
        for name, style in (("sqrt_n", "k--"), ("toner_tu", "k:")):
            s = REFERENCE_SLOPES[name]
            ax.loglog(x, x ** s, style, lw=0.8, label=f"slope {s:.3g}")
    ax.set_xlabel(r"$n$")
    ax.set_ylabel(r"$\Delta n$")
    plain_log_labels(ax)
    ax.legend(fontsize=7)
    return _save(fig, path)


@styled
def order_series(path, series):
    """Q against density and against aspect ratio (Fig. 3b,c): series = [(x label, x, Q, error)]."""
    fig = Figure(figsize=(LINE_SIZE[0] * len(series), LINE_SIZE[1]), layout="constrained")
    for k, (xlabel, x, q, err) in enumerate(series):
        ax = fig.add_subplot(1, len(series), k + 1)
        ax.errorbar(x, _nan(q), yerr=_nan(err), fmt="o-", capsize=2)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(r"$Q = \langle \cos 2\Theta \rangle$")
    return _save(fig, path)


def velocity_field(path, m, title=""):
    """The box velocity field of the last analysed displacement of one run (Fig. 4a-c)."""
    f = m["curves"]["field"]
    centres = np.asarray(f["centres"], float)
    velocity = np.asarray([[[np.nan if v is None else v for v in cell] for cell in row] for row in f["velocity"]])
    box = float(centres[1] - centres[0])
    omega = vorticity(velocity[None], box)[0]
    fig = velocity_field_figure(centres, velocity, omega, m["model"]["radius"], box, title, size=4.5)
    return _save(fig, path)


@styled
def _curves(path, curves, xlabel, ylabel, style="o-", xlim=None, zero_line=False):
    """Several (x, y, label) curves on one line plot."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    for x, y, label in curves:
        ax.plot(np.asarray(x, float), np.asarray(y, float), style, label=label)
    if zero_line:
        ax.axhline(0, color="k", lw=0.6)
    if xlim is not None:
        ax.set_xlim(*xlim)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    return _save(fig, path)


def correlations(path, measures, labels):
    """C(r) of rod velocities over the short lag, of several runs, against r/l (Fig. 4d)."""
    curves = [(np.asarray(m["curves"]["C_short"]["r"], float) / m["model"]["aspect_ratio"],
               _nan(m["curves"]["C_short"]["C"]), label) for m, label in zip(measures, labels)]
    return _curves(path, curves, r"$r/l$", r"$C(r)$, rod velocities over 0.25 s", zero_line=True)


def angle_distributions(path, measures, labels):
    """PDF of the angle between box velocity and box orientation (Fig. 4e)."""
    curves = [(m["curves"]["angle"]["phi"], m["curves"]["angle"]["pdf"], label) for m, label in zip(measures, labels)]
    return _curves(path, curves, r"angle $\phi$ (rad)", "PDF", style="-", xlim=(-np.pi, np.pi))


@styled
def aggregation_against_noise(path, points):
    """Fraction of rods at the wall against the relative drive noise V/F^2: points = [(label, V/F^2,
    fraction, error)]."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    for label, x, y, err in points:
        ax.errorbar([x], _nan(y), yerr=_nan(err), fmt="o", capsize=2, label=label)
    ax.set_xscale("log")
    plain_log_labels(ax)
    ax.set_xlabel(r"relative drive noise $V/F^2$")
    ax.set_ylabel("fraction of rods within 1 d of the wall")
    ax.legend(fontsize=6)
    return _save(fig, path)

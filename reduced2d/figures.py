"""Publication figures of 2D collective runs (the paper's Figs. 2-4) as matplotlib Figures.

The drawing functions take plain arrays or analysis results (lengths in d, times in t0,
angles in rad, u = (cos theta, sin theta) toward the light end) and return a
:class:`matplotlib.figure.Figure` drawn off screen. :func:`write_figures` reads a trajectory,
measures it with :func:`reduced2d.analysis.measure` and writes the six figures as
PNG files. Rods are drawn as capsules (width 1 d, length A_r d) with the heavy half dark.
"""
from __future__ import annotations

import functools
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from matplotlib.ticker import FuncFormatter

from . import trajectory
from .analysis import REFERENCE_SLOPES, RadialDensity, rod_area

#: Points on each semicircular end cap of a drawn capsule (odd, so the tip is one of them).
CAP_POINTS = 13
BODY_COLOUR = "#efe6cf"
HEAVY_COLOUR = "#262626"
EDGE_COLOUR = "#4d4d4d"
STYLE = {
    "font.size": 9, "axes.labelsize": 9, "axes.titlesize": 9, "legend.fontsize": 8,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "xtick.direction": "in", "ytick.direction": "in",
    "xtick.top": True, "ytick.right": True, "axes.linewidth": 0.8, "lines.linewidth": 1.2,
    "lines.markersize": 4, "legend.frameon": False, "mathtext.fontset": "dejavuserif",
    "font.family": "serif", "font.serif": ["DejaVu Serif"],
}
#: File name (after the trajectory's stem and "_") of each figure written by write_figures.
FIGURE_NAMES = ("snapshot", "radial_density", "number_fluctuations", "velocity_field",
                "velocity_correlation", "velocity_orientation")
LINE_SIZE = (3.6, 2.8)
#: Half-width of a container plot in units of R.
MARGIN = 1.03


def styled(draw):
    """Run a figure-drawing function under the package's plotting style."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)
    return wrapper


# ---------------------------------------------------------------- rods as capsules

def capsule_outline(aspect_ratio, cap_points=CAP_POINTS):
    """Counter-clockwise outline (2 cap_points, 2) of a capsule of width 1 and length
    ``aspect_ratio`` (d) with its axis on +x, centred at the origin; the light cap (+x) first."""
    half_core = (aspect_ratio - 1.0) / 2.0
    a = np.linspace(-np.pi / 2, np.pi / 2, cap_points)
    light = np.column_stack([half_core + 0.5 * np.cos(a), 0.5 * np.sin(a)])
    return np.vstack([light, -light])


def heavy_half_outline(aspect_ratio, cap_points=CAP_POINTS):
    """Counter-clockwise outline (cap_points + 2, 2) of the heavy half (x <= 0) of the capsule of
    :func:`capsule_outline`: the -x cap and the core back to the rod's centre line x = 0."""
    heavy_cap = capsule_outline(aspect_ratio, cap_points)[cap_points:]
    return np.vstack([heavy_cap, [[0.0, -0.5], [0.0, 0.5]]])


def place(outline, positions, theta):
    """Body-frame ``outline`` (M, 2) turned by theta (N,) rad and moved to positions (N, 2) -> (N, M, 2)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    x, y = outline[:, 0], outline[:, 1]
    return np.stack([positions[:, :1] + c * x - s * y, positions[:, 1:] + s * x + c * y], axis=-1)


def rod_polygons(positions, theta, aspect_ratio, cap_points=CAP_POINTS):
    """Polygons of whole rods (N, 2 cap_points, 2) and of their heavy halves (N, cap_points + 2, 2)
    for centres positions (N, 2) in d and angles theta (N,) in rad (u toward the light end)."""
    positions, theta = np.asarray(positions, float), np.asarray(theta, float)
    return (place(capsule_outline(aspect_ratio, cap_points), positions, theta),
            place(heavy_half_outline(aspect_ratio, cap_points), positions, theta))


class RodsArtist:
    """Two PolyCollections on ``ax``: light rod bodies and their dark heavy halves."""

    def __init__(self, ax, aspect_ratio, edge_width=0.3):
        self.aspect_ratio = aspect_ratio
        self.bodies = ax.add_collection(PolyCollection([], facecolors=BODY_COLOUR, edgecolors=EDGE_COLOUR,
                                                       linewidths=edge_width, zorder=2))
        self.heavy = ax.add_collection(PolyCollection([], facecolors=HEAVY_COLOUR, edgecolors="none",
                                                      zorder=3))

    def update(self, positions, theta):
        """Draw rods at positions (N, 2) in d with angles theta (N,) in rad."""
        bodies, heavy = rod_polygons(positions, theta, self.aspect_ratio)
        self.bodies.set_verts(bodies)
        self.heavy.set_verts(heavy)


def draw_container(ax, radius):
    """The wall circle of radius R (d) centred at the origin, square limits and axis labels."""
    ax.add_patch(Circle((0.0, 0.0), radius, fill=False, edgecolor="black", linewidth=1.0, zorder=4))
    ax.set_xlim(-MARGIN * radius, MARGIN * radius)
    ax.set_ylim(-MARGIN * radius, MARGIN * radius)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/d$")
    ax.set_ylabel(r"$y/d$")


def draw_rods(ax, positions, theta, radius, aspect_ratio):
    """Container and rods (positions (N, 2) in d, theta (N,) rad) on ``ax``; returns the RodsArtist."""
    draw_container(ax, radius)
    points_per_d = 72.0 * ax.figure.get_figwidth() / (2.0 * MARGIN * radius)
    edge = min(0.4, points_per_d / 15.0)  # outlines at most 1/15 of a rod diameter wide
    rods = RodsArtist(ax, aspect_ratio, edge_width=edge)
    rods.update(positions, theta)
    return rods


# ---------------------------------------------------------------- titles

def run_title(model, time_range=None):
    """Title naming N, R, A_r, F and V of ``model`` (a config's "model" dict) and the time
    window ``time_range`` = (t_from, t_to) in t0 (a single time if both are equal)."""
    title = (f"$N = {model['n_rods']}$, $R = {model['radius']:g}\\,d$, $A_r = {model['aspect_ratio']:g}$, "
             f"$F = {model['drive_mean']:.3g}$, $V = {model['drive_variance']:.3g}$")
    if time_range is not None:
        t0, t1 = time_range
        window = f"{t0:.4g}" if t0 == t1 else f"{t0:.4g}\u2013{t1:.4g}"
        title += f"\n$t$ = {window} $t_0$"
    return title


# ---------------------------------------------------------------- figures

def snapshot_size(radius):
    """Side (inches) of a snapshot: 5, or R/10 for large containers (about 10 pixels per d at 200 dpi)."""
    return max(5.0, radius / 10.0)


@styled
def rods_figure(positions, theta, radius, aspect_ratio, title="", size=None):
    """Rods (positions (N, 2) in d, theta (N,) rad) in the container of radius R (d), heavy ends
    dark, on a square figure of ``size`` inches (default :func:`snapshot_size`); returns
    (Figure, RodsArtist)."""
    size = snapshot_size(radius) if size is None else size
    fig = Figure(figsize=(size, size), layout="constrained")
    ax = fig.add_subplot()
    rods = draw_rods(ax, positions, theta, radius, aspect_ratio)
    ax.set_title(title)
    return fig, rods


def snapshot_figure(positions, theta, radius, aspect_ratio, title="", size=None):
    """Snapshot of the rods as in Fig. 2a,b; arguments as :func:`rods_figure`."""
    return rods_figure(positions, theta, radius, aspect_ratio, title, size)[0]


@styled
def radial_density_figure(r_over_R, rho, mean_rho=None, title=""):
    """Area fraction rho against r/R (Fig. 2c,d); ``mean_rho``, if given, is drawn as the level
    of a uniform distribution (N rod area / pi R^2)."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.plot(r_over_R, rho, "o-", color="black", markerfacecolor="white", label="simulation")
    if mean_rho is not None:
        ax.axhline(mean_rho, color="0.5", linestyle="--", linewidth=0.8,
                   label=rf"uniform, $\bar\rho = {mean_rho:.3g}$")
        ax.legend(loc="upper left")
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.15 * np.nanmax(np.append(rho, mean_rho or 0.0)))
    ax.set_xlabel(r"$r/R$")
    ax.set_ylabel(r"area fraction $\rho$")
    ax.set_title(title)
    return fig


def plain_log_labels(ax):
    """Tick labels of log axes as plain numbers (0.5, 10), with minor labels at 2 and 5 times a
    power of ten on axes spanning less than two decades."""
    for axis, (low, high) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        few = np.log10(high / low) < 2.0
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(FuncFormatter(
            lambda v, _, few=few: f"{v:g}" if few and round(v / 10 ** np.floor(np.log10(v))) in (2, 5) else ""))


@styled
def number_fluctuations_figure(n, delta_n, slope, intercept, slope_error, fitted=None, title=""):
    """Delta n against n on log-log axes (Fig. 3a): data (points left out of the fit open), the fit
    Delta n = exp(intercept) n^slope and guide lines n^(1/2) and n^(7/12) through the first fitted point."""
    n, delta_n = np.asarray(n, float), np.asarray(delta_n, float)
    fitted = (n > 0) & (delta_n > 0) if fitted is None else np.asarray(fitted, bool)
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.loglog(n[fitted], delta_n[fitted], "o", color="black", label="simulation")
    rest = ~fitted & (n > 0) & (delta_n > 0)
    if rest.any():
        ax.loglog(n[rest], delta_n[rest], "o", color="black", markerfacecolor="white", label="not fitted")
    if fitted.any():
        line = np.geomspace(n[fitted].min(), n[fitted].max(), 50)
        if np.isfinite(slope):
            ax.loglog(line, np.exp(intercept) * line ** slope, "-", color="tab:red",
                      label=rf"fit: slope ${slope:.3f} \pm {slope_error:.3f}$")
        n0, d0 = n[fitted][0], delta_n[fitted][0]
        for (value, text, style) in ((REFERENCE_SLOPES["sqrt_n"], r"$n^{1/2}$", "--"),
                                     (REFERENCE_SLOPES["toner_tu"], r"$n^{7/12}$", ":")):
            ax.loglog(line, d0 * (line / n0) ** value, style, color="0.35", linewidth=1.0, label=text)
    ax.legend(loc="upper left")
    plain_log_labels(ax)
    ax.set_xlabel(r"mean number of rods $n$")
    ax.set_ylabel(r"$\Delta n$")
    ax.set_title(title)
    return fig


def arrow_scale(speed):
    """Reference speed for the arrows: the 95th percentile of the finite, non-zero ``speed``."""
    finite = speed[np.isfinite(speed) & (speed > 0)]
    return float(np.percentile(finite, 95)) if finite.size else 1.0


@styled
def velocity_field_figure(centres, velocity, vorticity, radius, box, title="", size=5.0):
    """Box-averaged velocity field (Fig. 4a-c) as arrows over its vorticity.

    centres (n,) box-centre coordinates in d; velocity (n, n, 2) in d/t0 and vorticity (n, n) in
    1/t0, indexed [i, j] at (centres[i], centres[j]), NaN where undefined; radius R and box side in d.
    """
    fig = Figure(figsize=(size + 0.9, size), layout="constrained")
    ax = fig.add_subplot()
    draw_container(ax, radius)
    edges = np.append(centres - box / 2.0, centres[-1] + box / 2.0)
    omega = np.ma.masked_invalid(vorticity.T)
    limit = np.nanpercentile(np.abs(vorticity), 98) if np.isfinite(vorticity).any() else 1.0
    mesh = ax.pcolormesh(edges, edges, omega, cmap="RdBu_r", vmin=-limit, vmax=limit, zorder=1)
    fig.colorbar(mesh, ax=ax, shrink=0.8, label=r"vorticity $\omega$ ($t_0^{-1}$)")
    x, y = np.meshgrid(centres, centres, indexing="ij")
    vx, vy = velocity[..., 0], velocity[..., 1]
    speed_ref = arrow_scale(np.hypot(vx, vy))
    # the reference speed spans 0.9 box; shafts thin out on fine grids
    quiver = ax.quiver(x, y, vx, vy, angles="xy", scale_units="xy", pivot="middle",
                       scale=speed_ref / (0.9 * box), width=0.0025 * min(1.0, 30.0 / len(centres)) ** 0.5,
                       headwidth=3.5, color="black", zorder=3)
    ax.quiverkey(quiver, 0.80, 1.015, speed_ref, f"{speed_ref:.2g} $d/t_0$", labelpos="E",
                 coordinates="axes")
    ax.set_title(title, loc="left")
    return fig


@styled
def velocity_correlation_figure(r, C, decay_length=None, title=""):
    """C(r) against the separation r/d (Fig. 4d), with the 1/e level and its decay length."""
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.plot(r, C, "o-", color="black", markerfacecolor="white")
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.axhline(np.exp(-1.0), color="0.5", linestyle="--", linewidth=0.8, label=r"$1/e$")
    if decay_length is not None and np.isfinite(decay_length):
        ax.axvline(decay_length, color="tab:red", linestyle=":", linewidth=1.0,
                   label=rf"$\ell = {decay_length:.2g}\,d$")
    ax.legend(loc="upper right")
    ax.set_xlim(0.0, None)
    ax.set_ylim(min(-0.1, np.nanmin(np.append(C, 0.0)) - 0.05), 1.05)
    ax.set_xlabel(r"separation $r/d$")
    ax.set_ylabel(r"$C(r)$")
    ax.set_title(title)
    return fig


@styled
def orientation_angle_figure(phi, pdf, mean_cos=None, title=""):
    """PDF (1/rad) of the angle phi (rad, bin centres in (-pi, pi]) from the box mean
    orientation to the box velocity (Fig. 4e), with the uniform level 1/(2 pi)."""
    phi, pdf = np.asarray(phi, float), np.asarray(pdf, float)
    width = phi[1] - phi[0] if phi.size > 1 else 2 * np.pi
    fig = Figure(figsize=LINE_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.bar(phi, pdf, width=width, color="0.75", edgecolor="black", linewidth=0.5)
    ax.axhline(1.0 / (2.0 * np.pi), color="tab:red", linestyle="--", linewidth=0.8, label="uniform")
    if mean_cos is not None and np.isfinite(mean_cos):
        ax.plot([], [], " ", label=rf"$\langle\cos\varphi\rangle = {mean_cos:.2f}$")
    ax.legend(loc="upper right")
    ax.set_xlim(-np.pi, np.pi)
    ax.set_xticks(np.linspace(-np.pi, np.pi, 5), [r"$-\pi$", r"$-\pi/2$", "0", r"$\pi/2$", r"$\pi$"])
    ax.set_xlabel(r"angle $\varphi$ (rad)")
    ax.set_ylabel(r"$P(\varphi)$ (rad$^{-1}$)")
    ax.set_title(title)
    return fig


# ---------------------------------------------------------------- from a trajectory

def output_paths(trajectory_path, outdir, overwrite=False):
    """Paths ``outdir/<stem>_<name>.png`` for each of FIGURE_NAMES; FileExistsError if one exists
    and not ``overwrite``."""
    stem = Path(trajectory_path).stem
    paths = {name: Path(outdir) / f"{stem}_{name}.png" for name in FIGURE_NAMES}
    existing = [str(p) for p in paths.values() if p.exists()]
    if existing and not overwrite:
        raise FileExistsError(f"{existing[0]} exists (use overwrite to replace it)")
    return paths


def collective_figures(measured, last_positions, last_theta):
    """The six figures {name: Figure} of one :func:`reduced2d.analysis.measure` result (with its
    "model"), the snapshot from the last frame positions (N, 2) in d and angles (N,) rad. The
    number-fluctuation figure is left out when the window had too few frames for it."""
    model, win, curves = measured["model"], measured["window"], measured["curves"]
    radius, aspect = model["radius"], model["aspect_ratio"]
    window = run_title(model, (win["from_time"], win["to_time"]))
    tau_text = f", $\\tau = {win['tau']:.3g}\\,t_0$"
    field = curves["field"]
    nan = lambda values: np.array([np.nan if v is None else v for v in np.ravel(values)], float)  # noqa: E731
    velocity = np.array([[[np.nan if x is None else x for x in v] for v in row] for row in field["velocity"]], float)
    vorticity = nan(field["vorticity"]).reshape(velocity.shape[:2])
    figures = {
        "snapshot": snapshot_figure(last_positions, last_theta, radius, aspect,
                                    run_title(model, (win["to_time"], win["to_time"]))),
        "radial_density": radial_density_figure(np.array(curves["rho"]["r_over_R"]), nan(curves["rho"]["rho"]),
                                                model["n_rods"] * rod_area(aspect) / (np.pi * radius ** 2),
                                                window),
        "velocity_field": velocity_field_figure(
            np.array(field["centres"]), velocity, vorticity, radius, 2.0,
            run_title(model, (win["to_time"] - win["tau"], win["to_time"])) + tau_text + ", $2d$ boxes"),
        "velocity_correlation": velocity_correlation_figure(
            np.array(curves["C"]["r"]), nan(curves["C"]["C"]), measured["decay_length"]["value"],
            window + tau_text),
        "velocity_orientation": orientation_angle_figure(
            np.array(curves["angle"]["phi"]), nan(curves["angle"]["pdf"]),
            measured["velocity_orientation_mean_cos"]["value"], window + tau_text),
    }
    fluct = curves["number_fluctuations"]
    if fluct:
        slope = measured["fluctuation_slope"]
        figures["number_fluctuations"] = number_fluctuations_figure(
            nan(fluct["n"]), nan(fluct["delta_n"]), slope["value"], fluct["intercept"], slope["error"],
            nan(fluct["fitted"]) > 0.5, window)
    return {name: figures[name] for name in FIGURE_NAMES if name in figures}


def write_figures(trajectory_path, outdir, from_time=None, tau=None, overwrite=False, dpi=200):
    """Read a trajectory, measure it (:func:`reduced2d.analysis.measure_file`: frames from
    ``from_time`` (t0), by default where the wall population stops changing, velocities over
    ``tau`` (t0)) and write the figures as PNG files in ``outdir`` (created if needed) as
    ``<stem>_<name>.png``. Returns the list of written paths; the number-fluctuation figure is
    left out with fewer than 20 analysed frames. Refuses to overwrite existing files unless
    ``overwrite``."""
    from .analysis import measure
    paths = output_paths(trajectory_path, outdir, overwrite)
    data = trajectory.read(trajectory_path)
    model = data["config"]["model"]
    measured = {**measure(data["position"], data["angle"], data["time"], model["radius"], model["aspect_ratio"],
                          from_time, tau), "model": model}
    figures = collective_figures(measured, data["position"][-1], data["angle"][-1])
    Path(outdir).mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in figures.items():
        fig.savefig(paths[name], dpi=dpi)
        written.append(str(paths[name]))
    return written


def overview_paths(trajectory_path, overwrite=False) -> dict:
    """{"snapshot", "radial_density"}: the overview figures' paths beside the trajectory;
    FileExistsError if one exists and not ``overwrite``."""
    folder, stem = Path(trajectory_path).parent, Path(trajectory_path).stem
    paths = {name: folder / f"{stem}_{name}.png" for name in ("snapshot", "radial_density")}
    existing = [str(p) for p in paths.values() if p.exists()]
    if existing and not overwrite:
        raise FileExistsError(f"{existing[0]} exists; pass --overwrite to replace it")
    return paths


def write_overview(trajectory_path, overwrite=False, dpi=150):
    """The first look at a run, beside its trajectory: ``<stem>_snapshot.png`` (the last
    frame) and ``<stem>_radial_density.png`` (rho(r/R) over the second half of the run).
    Returns the two paths; FileExistsError if one exists and not ``overwrite``."""
    paths = overview_paths(trajectory_path, overwrite)
    data = trajectory.read(trajectory_path)
    model, times = data["config"]["model"], data["time"]
    radius, aspect = model["radius"], model["aspect_ratio"]
    half = times >= 0.5 * times[-1]
    density = RadialDensity().compute(data["position"][half], data["angle"][half], radius, aspect)
    figures = {
        "snapshot": snapshot_figure(data["position"][-1], data["angle"][-1], radius, aspect,
                                    run_title(model, (times[-1], times[-1]))),
        "radial_density": radial_density_figure(
            density.centres, density.rho,
            model["n_rods"] * rod_area(aspect) / (np.pi * radius ** 2),
            run_title(model, (times[half][0], times[-1]))),
    }
    for name, fig in figures.items():
        fig.savefig(paths[name], dpi=dpi)
    return [str(p) for p in paths.values()]

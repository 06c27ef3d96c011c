"""One measurement of a collective trajectory: every measure of the paper, with its error.

:func:`measure` is the one routine behind ``rods-collective analyze``, sweeps, the figures
and ``rods-reproduce``. It returns a JSON-able dict (schema :data:`SCHEMA`):

``window``
    ``from_time``, ``to_time`` (t0), ``start`` ("given"; "plateau": where both the fraction of
    rods at the wall and Q stop changing, see :func:`reduced2d.window.plateau_start`; "earliest":
    the earliest start allowed, later than the plateau), ``frames``,
    ``tau`` and ``short_tau`` (t0, the two velocity lags), ``blocks``, ``velocity_blocks``.
scalars, each ``{"value", "error"}``
    ``wall_aggregation`` (area fraction in the outer band one rod length wide over that inside
    R/2), ``rho_wall``, ``rho_centre``, ``wall_fraction`` (fraction of rods within 1 d of the
    wall, bounded), ``Q``, ``fluctuation_slope`` (Delta n against n in r < 0.7 R),
    ``contact_decay_length`` and ``decay_length`` of C(r) from velocities over ``tau`` (d),
    ``contact_decay_length_short`` from velocities over ``short_tau``,
    ``velocity_orientation_mean_cos``, ``velocity_orientation_peak`` (rad; error half a bin),
    ``swirl_coherence`` (:func:`box_coherence` of the ``tau`` field in r < 0.7 R),
    ``swirl_excess`` (that coherence minus its shuffled null: the same with the velocities
    permuted among the rods of each frame, SHUFFLES times; the null itself ``swirl_null``),
    ``velocity_orientation_excess`` (the mean cosine minus its shuffled null,
    ``velocity_orientation_null``), ``Q_bulk`` (Q of the rods with r < R - 2 l),
    ``centre_population`` (rods with r < R/2), ``escape_rate`` (per rod per t0, from the wall
    band to r < R/2, :mod:`.gathering`), ``gather_time`` (t0 from the first frame of the run
    to 1 - 1/e of the rise of the wall fraction to the window's level), ``flatness`` (of
    rho(r/R) over equal-area annuli of r < R - l),
    ``swirl_enstrophy`` (enstrophy of the box field over <|v_box|^2> / box^2), ``mean_speed``
    (d / t0 over ``tau``).
``halves``
    every scalar on the first and the second half of the window, each ``{"value", "error"}``
    (:func:`_halves`): the claims of the paper are decided on both; a run whose wall fraction
    or Q differs between its halves beyond error is reported as not stationary.
``curves``
    ``rho`` (r/R, rho), ``number_fluctuations`` (n, Delta n, fitted mask, intercept), ``C`` and
    ``C_short`` (r, C), ``angle`` (phi, pdf), ``field`` (box centres, the last ``tau`` field
    and its vorticity), ``wall_fraction`` and ``Q_series`` (time, value per frame over the
    whole run).

Errors: each scalar is computed on the whole window (the value) and on ``blocks`` disjoint
contiguous blocks of its frames; the error is the standard deviation of the block values over
sqrt(blocks). For the per-frame means (``wall_fraction``, ``Q`` and their halves) it is the
larger of that and std sqrt(tau / frames), tau the series' integrated autocorrelation time
(:func:`integrated_time`), since blocks shorter than the slowest relaxation underestimate it. A velocity measure of a block uses only the displacements that start and end
inside it, so it has at most frames // (2 lag) blocks. An error is None with fewer than two
blocks or when a block value is not finite (an empty centre), so that nothing passes "beyond
error" on a partial estimate. The number-fluctuation slope has its own block jackknife.
"""
from __future__ import annotations

import math

import numpy as np

from ..shape import PAPER_T0_S
from ..window import PAPER_TAU_T0, analysis_window, plateau_start
from .alignment import VelocityOrientationAngle
from .correlation import contact_decay_length, decay_length, pair_sums
from .density import RadialDensity, WallAggregation, WallFraction
from .gathering import bulk_areas, escape_rate, flatness_of, gather_time_and_error, in_centre
from .fluctuations import REFERENCE_SLOPES, NumberFluctuations
from .order import NearestNeighbourOrder
from .velocity import BoxVelocityField, box_coherence, displacement_velocities

SCHEMA = 3
#: Permutations of the velocities among the rods of a frame that make the shuffled null of the
#: swirl and alignment measures.
SHUFFLES = 8
#: Lag of the short-time velocities of C(r): a rod's own velocity, 0.25 s of the paper's rod.
SHORT_TAU_T0 = 0.25 / PAPER_T0_S
#: Start frames of the velocity analyses are taken this many per lag (displacements over one
#: lag overlap strongly, so more add little but cost time).
STARTS_PER_LAG = 10
#: At most this many start frames for the short-lag velocities (evenly spread over the window).
MAX_SHORT_STARTS = 40
#: C(r) is binned to this separation (d); beyond it the correlation length reads as missing.
CORRELATION_RANGE = 30.0
#: The same for the short-lag C(r), which decays within a few rod lengths.
SHORT_CORRELATION_RANGE = 15.0
#: Quantities whose two halves are reported as the run's stationarity (a diagnostic).
HALVES = ("wall_fraction", "Q")


def jsonable(value):
    """Numbers and arrays as plain floats and (nested) lists, with None for nan, inf and None."""
    if value is None:
        return None
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) or np.ndim(value) > 0:
        return [jsonable(v) for v in (value if isinstance(value, (list, tuple)) else np.asarray(value).tolist())]
    value = float(value)
    return value if math.isfinite(value) else None


#: Sokal's window: the autocorrelation is summed up to the first lag M >= this many times the
#: integrated time found up to M.
SOKAL_WINDOW = 5.0


def integrated_time(series) -> float:
    """Integrated autocorrelation time (in frames) of a series (F,): 1 + 2 sum of its
    normalised autocorrelation up to Sokal's window; nan if the series is constant or too short
    for the window to close (F < SOKAL_WINDOW times the time)."""
    x = np.asarray(series, float) - np.mean(series)
    n = x.size
    if n < 2 or not np.any(x):
        return float("nan")
    spectrum = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    taus = 2.0 * np.cumsum(acf / acf[0]) - 1.0
    closed = np.flatnonzero(np.arange(n) >= SOKAL_WINDOW * taus)
    return float(taus[closed[0]]) if closed.size else float("nan")


#: Fewest frames from which an autocorrelation time is taken.
MIN_SERIES = 20


def series_mean_and_error(series, blocks) -> dict:
    """{"value", "error"} of the mean of a per-frame series (F,): the error the larger of the
    block error over ``blocks`` (index arrays) and std sqrt(tau / F) with tau its integrated
    autocorrelation time (when that can be measured, from MIN_SERIES frames); nan with neither."""
    x = np.asarray(series, float)
    candidates = [block_error([x[b].mean() for b in blocks])] if blocks else []
    tau = integrated_time(x) if x.size >= MIN_SERIES else float("nan")
    if np.isfinite(tau):
        candidates.append(float(x.std(ddof=1) * np.sqrt(max(tau, 1.0) / x.size)))
    finite = [c for c in candidates if np.isfinite(c)]
    return {"value": float(x.mean()), "error": max(finite) if finite else float("nan")}


def value_and_error(compute, everything, blocks):
    """compute(index array) -> float on ``everything`` and on each index array of ``blocks``:
    {"value", "error"}, the error nan with fewer than two blocks or a non-finite block value."""
    return {"value": compute(everything), "error": block_error([compute(b) for b in blocks])}


def block_error(values) -> float:
    """Standard error of a mean from per-block values: their standard deviation over
    sqrt(blocks); nan with fewer than two blocks or a non-finite value."""
    parts = np.array([] if values is None else values, float)
    return (float(parts.std(ddof=1) / np.sqrt(parts.size))
            if parts.size > 1 and np.all(np.isfinite(parts)) else np.nan)


def velocity_blocks(frames, lag, starts, blocks):
    """Indices into ``starts`` (start frames of displacements over ``lag`` frames), one array per
    disjoint block of frames holding the displacements that start and end inside it;
    min(blocks, frames // (2 lag)) blocks (none if below two)."""
    n = min(blocks, frames // (2 * lag))
    if n < 2:
        return []
    edges = np.linspace(0, frames, n + 1).astype(int)
    return [np.flatnonzero((starts >= a) & (starts + lag < b)) for a, b in zip(edges[:-1], edges[1:])]


def _velocities(pos, th, lag, interval, starts):
    """Displacement velocities over ``lag`` frames from the given start frames."""
    disp = displacement_velocities(pos, lag, interval, th)
    return disp.positions[starts], disp.velocities[starts], disp.theta[starts]


def measure(positions, theta, times, radius, aspect_ratio, from_time=None, tau=None, blocks=5, box=2.0,
            short_tau=SHORT_TAU_T0, earliest=None, halves=True):
    """All measures (see the module docstring) of frames positions (F, N, 2) in d, theta (F, N)
    rad at ``times`` (F,) in t0, in a container of radius R (d) of rods of aspect ratio A_r.
    The window starts at ``from_time`` (t0), or if None where the wall population and the
    local order stop changing but not before ``earliest`` (t0); velocities over ``tau`` (t0;
    None: the paper's 5 s or a quarter of the window, so that each half holds whole
    displacements of the same lag) and ``short_tau``; boxes of side ``box`` (d). With
    ``halves`` (the default) every scalar is also measured on each half of the window (same
    lags) and the curves are returned; without, the scalars and the window alone."""
    times = np.asarray(times, float)
    wall_series = WallFraction().compute(positions, theta, radius, aspect_ratio).per_frame
    order_series = NearestNeighbourOrder().compute(positions, theta).per_frame
    start = "given"
    if from_time is None:
        from_time = max(plateau_start(times, wall_series), plateau_start(times, order_series))
        start = "plateau"
        if earliest is not None and earliest > from_time:
            from_time, start = float(earliest), "earliest"
    if tau is None:
        later = times[times >= from_time - 1e-9]
        tau = min(PAPER_TAU_T0, 0.25 * (later[-1] - later[0])) if later.size > 1 else None
    keep, lag, interval = analysis_window(times, from_time, tau)
    pos, th = np.asarray(positions, float)[keep], np.asarray(theta, float)[keep]
    frames = len(pos)
    short_lag = min(max(1, int(round(short_tau / interval))), frames - 1)
    frame_blocks = np.array_split(np.arange(frames), blocks) if frames >= 2 * blocks else []
    everything = np.arange(frames)

    starts = np.arange(0, frames - lag, max(1, lag // STARTS_PER_LAG))
    dpos, dvel, dth = _velocities(pos, th, lag, interval, starts)
    vblocks = velocity_blocks(frames, lag, starts, blocks)
    every_start = np.arange(len(starts))
    short_starts = np.unique(np.linspace(0, frames - short_lag - 1, MAX_SHORT_STARTS).astype(int))
    spos, svel, _ = _velocities(pos, th, short_lag, interval, short_starts)
    sblocks = velocity_blocks(frames, short_lag, short_starts, blocks)

    q_series, fraction_series = order_series[keep], wall_series[keep]

    edges = np.arange(0.0, CORRELATION_RANGE + 1.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    sums = np.array([pair_sums(p[None], v[None], edges) for p, v in zip(dpos, dvel)])
    short_sums = np.array([pair_sums(p[None], v[None], edges[edges <= SHORT_CORRELATION_RANGE])
                           for p, v in zip(spos, svel)])

    def correlation(per_start, idx):
        """C(r) per bin over the start frames ``idx`` from the per-start pair sums."""
        dot, mag = per_start[idx, 0].sum(axis=0), per_start[idx, 1].sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(mag > 0, dot / mag, np.nan)

    def contact_length(per_start, idx):
        c = correlation(per_start, idx)
        return contact_decay_length(centres[:c.size], c)

    done = {}

    def once(name, compute, idx):
        """compute(idx), computed once per name and set of starts (a scalar and its excess
        over the null ask for the same ones)."""
        key = (name, np.asarray(idx).tobytes())
        if key not in done:
            done[key] = compute(idx)
        return done[key]

    def alignment(idx):
        return once("alignment", lambda i: VelocityOrientationAngle(box).compute(dpos[i], dvel[i], dth[i], radius),
                    idx)

    def coherent(idx):
        return once("coherence", lambda i: box_coherence(dpos[i], dvel[i], radius, box), idx)

    def swirl(idx):
        field = BoxVelocityField(box).compute(dpos[idx], dvel[idx], radius)
        speed2 = np.nanmean(np.sum(field.velocity ** 2, axis=-1))
        return field.enstrophy * box ** 2 / speed2

    def shuffled_mean(statistic, idx):
        """Mean of statistic(positions, velocities, angles) over SHUFFLES permutations of the
        velocities among the rods of each start frame in ``idx`` (a fixed stream: the same null
        on every call, so it is computed once per statistic and set of starts)."""
        return once("null of " + statistic.__name__, lambda i: _shuffled(statistic, i), idx)

    def _shuffled(statistic, idx):
        rng = np.random.default_rng(0)
        p, v, t = dpos[idx], dvel[idx], dth[idx]
        values = []
        for _ in range(SHUFFLES):
            order = np.argsort(rng.random(v.shape[:2]), axis=1)
            values.append(statistic(p, np.take_along_axis(v, order[..., None], axis=1), t))
        return float(np.mean(values))

    def coherence(p, v, _):
        return box_coherence(p, v, radius, box)

    def mean_cos(p, v, t):
        return VelocityOrientationAngle(box).compute(p, v, t, radius).mean_cos

    bulk = radius - 2.0 * aspect_ratio
    bulk_q = (NearestNeighbourOrder().compute(pos, th, inside=bulk).per_frame if bulk > 0
              else np.full(frames, np.nan))
    centre = in_centre(pos, radius)
    at_wall = WallFraction().compute(pos, th, radius, aspect_ratio).at_wall
    escapes, escape_blocks = escape_rate(at_wall, centre, interval, frame_blocks)
    wall_fraction = series_mean_and_error(fraction_series, frame_blocks)

    if radius > aspect_ratio:       # rho(r/R) in the bulk, per block (a whole window is their sum)
        block_areas = [bulk_areas(pos[b], th[b], radius, aspect_ratio) for b in (frame_blocks or [everything])]
        flat = {"value": flatness_of(np.sum(block_areas, axis=0)),
                "error": block_error([flatness_of(a) for a in block_areas]) if frame_blocks else np.nan}
    else:
        flat = {"value": np.nan, "error": np.nan}

    wall_box = WallAggregation().compute(pos, th, radius, aspect_ratio, blocks=frame_blocks or None)
    corr, corr_short = correlation(sums, every_start), correlation(short_sums, np.arange(len(short_starts)))
    angle = alignment(every_start)
    field = BoxVelocityField(box).compute(dpos[-1:], dvel[-1:], radius)
    fluct = NumberFluctuations()
    fluctuations = fluct.compute(pos, radius) if frames >= 2 * fluct.n_blocks else None
    speed = np.hypot(dvel[..., 0], dvel[..., 1])
    result = {
        "schema": SCHEMA,
        "window": {"from_time": float(times[keep][0]), "to_time": float(times[keep][-1]), "start": start,
                   "frames": frames, "tau": lag * interval, "short_tau": short_lag * interval,
                   "blocks": blocks, "velocity_blocks": len(vblocks)},
        "wall_aggregation": {"value": wall_box.ratio, "error": block_error(wall_box.block_ratios)},
        "rho_wall": {"value": wall_box.rho_wall, "error": np.nan},
        "rho_centre": {"value": wall_box.rho_centre, "error": np.nan},
        "wall_fraction": wall_fraction,
        "Q": series_mean_and_error(q_series, frame_blocks),
        "Q_bulk": series_mean_and_error(bulk_q, frame_blocks),
        "centre_population": series_mean_and_error(centre.sum(axis=1).astype(float), frame_blocks),
        "escape_rate": {"value": escapes, "error": block_error(escape_blocks)},
        "gather_time": gather_time_and_error(times, wall_series, wall_fraction["value"], wall_fraction["error"]),
        "flatness": flat,
        "fluctuation_slope": {"value": fluct.slope if fluctuations else np.nan,
                              "error": fluct.slope_error if fluctuations else np.nan},
        "contact_decay_length": value_and_error(lambda i: contact_length(sums, i), every_start, vblocks),
        "decay_length": {"value": decay_length(centres, corr), "error": np.nan},
        "contact_decay_length_short": value_and_error(lambda i: contact_length(short_sums, i),
                                                      np.arange(len(short_starts)), sblocks),
        "velocity_orientation_mean_cos": value_and_error(lambda i: alignment(i).mean_cos, every_start, vblocks),
        "velocity_orientation_peak": {"value": angle.peak, "error": 0.5 * (angle.edges[1] - angle.edges[0])},
        "swirl_coherence": value_and_error(coherent, every_start, vblocks),
        "swirl_null": value_and_error(lambda i: shuffled_mean(coherence, i), every_start, vblocks),
        "swirl_excess": value_and_error(lambda i: coherent(i) - shuffled_mean(coherence, i), every_start, vblocks),
        "velocity_orientation_null": value_and_error(lambda i: shuffled_mean(mean_cos, i), every_start, vblocks),
        "velocity_orientation_excess": value_and_error(
            lambda i: alignment(i).mean_cos - shuffled_mean(mean_cos, i), every_start, vblocks),
        "swirl_enstrophy": value_and_error(swirl, every_start, vblocks),
        "mean_speed": {"value": float(speed.mean()), "error": np.nan},
    }
    if halves:
        density = RadialDensity().compute(pos, th, radius, aspect_ratio)
        result["curves"] = {
            "rho": {"r_over_R": density.centres, "rho": density.rho},
            "number_fluctuations": None if not fluctuations else {
                "r_over_R": fluct.radii, "n": fluct.mean, "delta_n": fluct.std,
                "fitted": fluct.fitted.astype(float), "intercept": fluct.intercept,
                "reference_slopes": REFERENCE_SLOPES},
            "C": {"r": centres, "C": corr},
            "C_short": {"r": centres[:corr_short.size], "C": corr_short},
            "angle": {"phi": angle.centres, "pdf": angle.pdf},
            "field": {"centres": field.centres, "velocity": field.velocity[0], "vorticity": field.vorticity[0]},
            "wall_fraction": {"time": times, "fraction": wall_series},
            "Q_series": {"time": times, "Q": order_series},
        }
        result["halves"] = _halves(positions, theta, times, keep, lag * interval, wall_series, radius, aspect_ratio,
                                   blocks, box, short_tau)
    return jsonable(result)


def scalar_names(result) -> list:
    """The names of the {"value", "error"} entries of a measure dict."""
    return [k for k, v in result.items() if isinstance(v, dict) and set(v) == {"value", "error"}]


def _halves(positions, theta, times, keep, tau, wall_series, radius, aspect_ratio, blocks, box, short_tau):
    """{scalar: [first half, second half]}: every scalar of :func:`measure` on each half of the
    window ``keep`` (velocities over the whole window's ``tau`` where a half holds such
    displacements, else half its span); the time to gather reads the whole run against each
    half's plateau."""
    frames = np.flatnonzero(keep)
    parts = []
    for half in np.array_split(frames, 2):
        t = times[half]
        span = t[-1] - t[0]
        part = measure(np.asarray(positions)[half], np.asarray(theta)[half], t, radius, aspect_ratio,
                       from_time=t[0], tau=tau if tau < span else 0.5 * span, blocks=blocks, box=box,
                       short_tau=min(short_tau, 0.5 * span), halves=False)
        part["gather_time"] = gather_time_and_error(times, wall_series, part["wall_fraction"]["value"],
                                                    part["wall_fraction"]["error"])
        parts.append(part)
    return {name: [jsonable(p[name]) for p in parts] for name in scalar_names(parts[0])}


def halves_differ(halves) -> bool | None:
    """Whether two halves ({"value", "error"} each) differ by more than twice their combined
    error; None if a value or an error is missing."""
    (a, b) = halves
    if any(x is None for x in (a["value"], a["error"], b["value"], b["error"])):
        return None
    return bool(abs(a["value"] - b["value"]) > 2.0 * np.hypot(a["error"], b["error"]))


def measure_file(path, from_time=None, tau=None, blocks=5, earliest=None):
    """:func:`measure` of a reduced2d trajectory file, with its model parameters under "model"."""
    from ..trajectory import read
    data = read(path)
    model = data["config"]["model"]
    out = measure(data["position"], data["angle"], data["time"], model["radius"], model["aspect_ratio"],
                  from_time, tau, blocks, earliest=earliest)
    out["model"] = model
    return out

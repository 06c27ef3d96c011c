"""Parameters of the 2D model and of a run, as frozen, validated dataclasses.

Dimensionless units: length d (rod diameter), mass m (rod mass), time t0 = sqrt(d/g); force
in m g. For the paper's rods d = 4.76 mm and t0 = 22.0 ms, so a speed of 1 d/t0 is 216 mm/s.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

from . import contact
from .shape import rod_area  # noqa: F401  (re-exported: projected rod area, d^2)


MIN_DT = 1e-6        # t0: the shortest time step a run accepts
MAX_STEPS = 1e11     # the most time steps a run accepts


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names it and the range."""


def _check(name, value, *, lo=None, hi=None, lo_open=True, hi_open=False, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} must be a number (got {value!r})")
    if integer and (not float(value).is_integer()):
        raise ParameterError(f"{name} must be a whole number (got {value!r})")
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite (got {value!r})")
    below = lo is not None and (value <= lo if lo_open else value < lo)
    above = hi is not None and (value >= hi if hi_open else value > hi)
    if below or above:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        rng = f"{left}{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}{right}"
        raise ParameterError(f"{name} must be in {rng} (got {value!r})")


def spherocylinder_inertia(aspect_ratio):
    """Moment of inertia (m d^2) of a uniform solid spherocylinder of diameter 1 and length A_r,
    about a transverse axis through its centre (cylinder of length A_r - 1 plus two half-balls)."""
    core = aspect_ratio - 1.0
    a = 0.5
    v_cyl = math.pi * a * a * core
    v_ball = 4.0 / 3.0 * math.pi * a ** 3
    m_cyl = v_cyl / (v_cyl + v_ball)
    m_ball = 1.0 - m_cyl
    return (m_cyl * (core * core / 12.0 + a * a / 4.0)
            + m_ball * (2.0 * a * a / 5.0 + core * core / 4.0 + 3.0 * a * core / 8.0))


def parameter(default, unit: str, *, lo=None, hi=None, lo_open=True, hi_open=False,
              integer=False, default_from=None, flag=None, help=None, kernel=None,
              calibrated=False, required=False, positive=False, si=None,
              stored_before=dataclasses.MISSING):
    """A parameter's one declaration, as a dataclass field with its metadata.

    unit: its unit (text); lo, hi, lo_open, hi_open, integer: its allowed range (``lo`` may be
    a function of the parameters, checked after the fixed bounds); default_from: a function
    of the parameters giving the value when None is passed; flag, help: its option of
    ``rods-collective run`` (None: no option); kernel: the coefficient of
    :mod:`.kernels.layout` it fills (a name, or (name, function of the value)); calibrated:
    a calibration row (:mod:`.drive_table`) gives it, under its own name, ``required`` there or optional, and
    ``positive`` if a calibration must keep it above 0 (a friction, the noise time); si:
    (SI name, dimension of calibration.units) of the calibrated value; stored_before: the
    value runs had before the parameter existed (their stored configuration lacks it)."""
    meta = {"unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open,
            "integer": integer, "default_from": default_from, "flag": flag, "help": help,
            "kernel": kernel, "calibrated": calibrated, "required": required, "positive": positive,
            "si": si}
    if stored_before is not dataclasses.MISSING:
        meta["stored_before"] = stored_before
    return dataclasses.field(default=default, metadata=meta)


@functools.cache
def _checks(cls):
    """(fixed, later): the (name, metadata) of the parameters of ``cls`` checked against fixed
    bounds, and of those with a None default (``default_from``) or a bound that depends on
    other parameters, in the order declared (found once per class: a fit builds thousands)."""
    fixed, later = [], []
    for f in dataclasses.fields(cls):
        m = f.metadata
        (later if m.get("default_from") is not None or callable(m.get("lo")) else fixed).append((f.name, m))
    return fixed, later


def _validate(params) -> None:
    """Check every declared parameter of ``params`` (a frozen dataclass) against its range:
    the fixed bounds first, then the None defaults filled in (``default_from``) and the
    bounds that depend on other parameters; whole numbers are stored as int."""
    fixed, later = _checks(type(params))
    for name, m in fixed:
        value = getattr(params, name)
        _check(name, value, lo=m["lo"], hi=m["hi"], lo_open=m["lo_open"], hi_open=m["hi_open"],
               integer=m["integer"])
        if m["integer"]:
            object.__setattr__(params, name, int(value))
    for name, m in later:
        if getattr(params, name) is None and m["default_from"] is not None:
            object.__setattr__(params, name, float(m["default_from"](params)))
        lo = m["lo"](params) if callable(m["lo"]) else m["lo"]
        _check(name, getattr(params, name), lo=lo, hi=m["hi"], lo_open=m["lo_open"],
               hi_open=m["hi_open"], integer=m["integer"])


def _sqrt(v):
    return math.sqrt(v)


@dataclass(frozen=True)
class ModelParams:
    """The physics of the 2D model (all dimensionless: lengths in d, times in t0, forces in m g).
    Each field is declared once (:func:`parameter`): its range, option, kernel coefficient,
    calibration name and SI name are read from there."""

    n_rods: int = parameter(900, "rods", lo=1, lo_open=False, integer=True, flag="--n",
                            help="number of rods N")
    """Number of rods N."""
    radius: float = parameter(34.2, "d", lo=lambda p: 0.5 * p.aspect_ratio, hi=1e6, flag="--radius",
                              help="container radius R (d)", kernel="RADIUS")
    """Radius R of the circular container (d); the paper's R_S = 34.2."""
    aspect_ratio: float = parameter(2.0, "1", lo=1.0, hi=1000.0, flag=("--aspect-ratio", "--aspect"),
                                    help="aspect ratio A_r = l/d")
    """A_r = l / d, total rod length over diameter; core segment length A_r - 1 (d). > 1."""
    drive_mean: float = parameter(0.25, "m g", lo=0.0, lo_open=False, flag="--F",
                                  help="mean axial drive F (m g)", kernel="DRIVE",
                                  calibrated=True, required=True, si=("drive_mean_N", "force"))
    """Mean F of the axial drive toward the light end (m g); paper, Gamma = 2: 0.25."""
    drive_variance: float = parameter(0.16, "(m g)^2", lo=0.0, lo_open=False, flag="--V",
                                      help="variance V of the drive ((m g)^2)",
                                      kernel=("DRIVE_STD", _sqrt), calibrated=True, required=True,
                                      si=("drive_variance_N2", "force_variance"))
    """Variance V of the axial drive ((m g)^2); paper, Gamma = 2: 0.16."""
    noise_time: float = parameter(0.6, "t0", lo=0.0, flag="--noise-time",
                                  help="noise correlation time (t0)", calibrated=True,
                                  required=True, positive=True, si=("noise_time_s", "time"))
    """Correlation time tau_xi (t0) of the drive noise: the noise is a fresh unit Gaussian
    every tau_xi, held constant in between, so it does not depend on the time step.
    Default about one plate cycle at 75 Hz (13.3 ms = 0.606 t0)."""
    friction: float = parameter(5.0, "m / t0", lo=0.0, lo_open=False, flag="--friction",
                                help="substrate friction gamma (m/t0)", kernel="FRICTION_PAR",
                                calibrated=True, required=True, positive=True,
                                si=("friction_kg_s", "friction"))
    """Substrate friction gamma along the axis (m / t0): force -gamma v. The default makes
    the free drift F / gamma = 0.05 d/t0 (11 mm/s for the paper's rod)."""
    friction_perpendicular: float | None = parameter(
        None, "m / t0", lo=0.0, lo_open=False, default_from=lambda p: p.friction,
        kernel="FRICTION_PERP", calibrated=True, positive=True,
        si=("friction_perpendicular_kg_s", "friction"))
    """Substrate friction across the axis (m / t0); None: equal to ``friction``."""
    friction_rotational: float | None = parameter(
        None, "m d^2 / t0", lo=0.0, lo_open=False, default_from=lambda p: p.friction * p.inertia,
        kernel="FRICTION_ROT", calibrated=True, positive=True,
        si=("friction_rotational_kg_m2_s", "rotational_friction"))
    """Rotational substrate friction gamma_r (m d^2 / t0): torque -gamma_r omega; None:
    ``friction`` times the moment of inertia (uniform friction along the rod)."""
    perpendicular_variance: float = parameter(
        0.0, "(m g)^2", lo=0.0, lo_open=False, kernel=("PERP_STD", _sqrt),
        calibrated=True, si=("perpendicular_variance_N2", "force_variance"))
    """Variance of an optional drive across the axis ((m g)^2); 0 in the paper's model."""
    torque_variance: float = parameter(
        0.0, "(m g d)^2", lo=0.0, lo_open=False, kernel=("TORQUE_STD", _sqrt),
        calibrated=True, si=("torque_variance_N2m2", "torque_variance"))
    """Variance of an optional random torque ((m g d)^2); 0 in the paper's model."""
    heading_jump_rate: float = parameter(0.0, "1 / t0", lo=0.0, lo_open=False,
                                         calibrated=True,
                                         si=("heading_jump_rate_hz", "rate"))
    """Rate (1/t0) of heading jumps, the tumbles of a bouncing rod; 0 in the paper's model.
    At each noise draw a rod jumps with probability 1 - exp(-rate tau_xi): its angular
    velocity gets the kick (friction_rotational / I) x u, u uniform in (-pi, pi), which a
    free rod turns through in about I / friction_rotational (contacts resist it as they
    resist any turning)."""
    stiffness: float = parameter(1.0e4, "m g d^-3/2", lo=0.0, kernel="STIFFNESS")
    """Hertz stiffness k_n (m g d^-3/2) of rod-rod contacts: force k_n delta^(3/2)."""
    restitution: float = parameter(0.8, "1", lo=0.0, hi=1.0)
    """Normal restitution of a head-on rod-rod collision at ``restitution_speed``; it sets
    the dashpot g_n delta^(1/2) (this restitution falls slowly with impact speed).  0.8:
    with it the 2D pairs stay in contact as long as the 3D rods' collisions do (with the
    first value, 0.5, 40-60 % longer; docs/contacts.md, "Two rods"); the 3D pair's own
    restitution is the product of the rods' e(v), 0.65-0.8."""
    restitution_speed: float = parameter(0.1, "d / t0", lo=0.0)
    """Impact speed (d/t0) at which ``restitution`` holds."""
    friction_coefficient: float = parameter(0.3, "1", lo=0.0, lo_open=False, kernel="MU")
    """Rod-rod dynamic Coulomb coefficient mu: |F_t| <= mu |F_n|.  Nylon on nylon: cast nylon
    6 against itself 0.32 dynamic (Shackelford, Materials Science and Engineering Handbook,
    CRC 2001, Table 399), the 3D rods' value too (bouncing3d.experiments.collision)."""
    tangential_damping: float = parameter(20.0, "m / t0", lo=0.0, lo_open=False, kernel="TANGENTIAL")
    """Regularisation g_t (m / t0) of the Coulomb law: |F_t| = min(mu F_n, g_t |v_t|)."""
    wall_stiffness: float | None = parameter(None, "m g d^-3/2", lo=0.0,
                                             default_from=lambda p: p.stiffness,
                                             kernel="WALL_STIFFNESS")
    """Hertz stiffness of the elastic wall (m g d^-3/2); None: equal to ``stiffness``."""
    wall_friction_coefficient: float = parameter(0.3, "1", lo=0.0, lo_open=False, kernel="WALL_MU",
                                                 stored_before=0.0)
    """Coulomb coefficient of the wall against the slip of a rod end along it (regularised
    by ``tangential_damping`` like the rod-rod law): nylon on the container's anodized
    aluminium, the 3D model's value (docs/bouncing3d.md, "Materials"); 0: the frictionless
    wall of the first model (docs/contacts.md); runs stored before it existed had 0."""
    boundary: int = parameter(0, "1", lo=0, hi=2, lo_open=False, integer=True, kernel="BOUNDARY",
                              stored_before=0)
    """The wall (:mod:`.kernels.forces`: CIRCLE, LINE, NO_WALL): 0 the circle of radius R about
    the origin (the container of every collective run), 1 the straight wall x = R (outward
    normal +x: the flat wall of the wall experiment), 2 none."""

    def __post_init__(self):
        _validate(self)

    @property
    def half_core(self):
        """Half the core segment length, (A_r - 1) / 2 (d)."""
        return 0.5 * (self.aspect_ratio - 1.0)

    @property
    def inertia(self):
        """Moment of inertia of a uniform spherocylinder (m d^2)."""
        return spherocylinder_inertia(self.aspect_ratio)

    @property
    def area_fraction(self):
        """Projected rod area over the container's area."""
        return self.n_rods * rod_area(self.aspect_ratio) / (math.pi * self.radius ** 2)

    @property
    def damping(self):
        """Dashpot coefficient g_n (m g t0 d^-3/2) of rod-rod contacts."""
        return contact.damping_for_restitution(self.restitution, self.stiffness, 0.5,
                                               self.restitution_speed)

    @property
    def min_contact_mass(self):
        """Smallest effective mass (m) of a rod-rod contact: two rods touching end to end
        across their axes, each free to turn: 1/m = 2 (1 + h^2 / I)."""
        return 1.0 / (2.0 * (1.0 + self.half_core ** 2 / self.inertia))

    def to_dict(self):
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class RunParams:
    """Numerical settings of one run (declared as :class:`ModelParams`' fields are)."""

    dt: float = parameter(2.0e-3, "t0", lo=MIN_DT, lo_open=False, hi=0.1, flag="--dt",
                          help="time step (t0)", kernel="DT")
    """Time step (t0)."""
    t_end: float = parameter(600.0, "t0", lo=0.0, flag="--t-end", help="simulated time at the end (t0)")
    """Simulated time at the end of the run (t0); the default, 13 s of the paper's
    experiment, is long enough for the rods of Gamma = 2 to reach the wall and stay."""
    output_interval: float = parameter(1.0, "t0", lo=0.0, flag="--output-interval",
                                       help="time between frames (t0)")
    """Simulated time between trajectory frames (t0); a multiple of dt."""
    checkpoint_interval: float = parameter(50.0, "t0", lo=0.0, flag="--checkpoint-interval",
                                           help="time between checkpoints (t0)")
    """Simulated time between exact checkpoints (t0); a multiple of dt."""
    seed: int = parameter(0, "1", lo=0, lo_open=False, hi=2 ** 63 - 1, integer=True, flag="--seed",
                          help="random seed")
    """Seed of the random number generator (initial state and noise)."""
    skin: float = parameter(0.3, "d", lo=0.0, kernel="SKIN")
    """Verlet-list skin (d): the list is rebuilt once a rod may have moved by skin / 2."""
    impact_speed: float = parameter(1.0, "d / t0", lo=0.0)
    """Fastest relative speed (d/t0) the time step must resolve contacts at."""
    steps_per_contact: int = parameter(20, "steps", lo=1, lo_open=False, integer=True)
    """Fewest time steps per Hertz contact at ``impact_speed`` that a run accepts."""

    def __post_init__(self):
        _validate(self)
        if self.t_end / self.dt > MAX_STEPS:
            raise ParameterError(f"t_end / dt must be at most {MAX_STEPS:.0e} steps "
                                 f"(got {self.t_end:g} / {self.dt:g} = {self.t_end / self.dt:.3g})")

    def steps(self, name, interval):
        """Whole number of time steps in ``interval`` (t0), or ParameterError naming ``name``."""
        n = interval / self.dt
        if not math.isfinite(n) or n > MAX_STEPS:
            raise ParameterError(f"{name} must be at most {MAX_STEPS:.0e} time steps (got {interval})")
        if abs(n - round(n)) > 1e-6 * max(1.0, n) or round(n) < 1:
            raise ParameterError(f"{name} must be a positive multiple of dt={self.dt} (got {interval})")
        return int(round(n))

    def to_dict(self):
        return dataclasses.asdict(self)


def declared(*classes):
    """The declared parameters of the classes (default: the model's and the run's), as
    (class, field) in declaration order."""
    return [(c, f) for c in (classes or (ModelParams, RunParams)) for f in dataclasses.fields(c)]


def calibrated(model_class=None) -> dict:
    """{name: field} of the calibrated parameters of ``model_class`` (default ModelParams),
    the required ones first (declaration order); a calibration row names them as the model does."""
    fields = [f for _, f in declared(model_class or ModelParams) if f.metadata["calibrated"]]
    fields.sort(key=lambda f: not f.metadata["required"])
    return {f.name: f for f in fields}


def kernel_sources(model_class=None, run_class=None) -> dict:
    """{kernel coefficient name (:mod:`.kernels.layout`): (source, attribute, function or
    None)} of every coefficient the parameters fill: a declared field's ``kernel``, and the
    derived ones (properties of the model); source is "model" or "run"."""
    model_class, run_class = model_class or ModelParams, run_class or RunParams
    out = {"HALF_CORE": ("model", "half_core", None), "DAMPING": ("model", "damping", None),
           "INERTIA": ("model", "inertia", None)}
    for cls, f in declared(model_class, run_class):
        k = f.metadata["kernel"]
        if k is not None:
            name, fn = (k, None) if isinstance(k, str) else k
            out[name] = ("model" if cls is model_class else "run", f.name, fn)
    return out


MAX_STEP_DISPLACEMENT = 0.1      # d: the farthest a driven rod may move in one time step


def check_time_step(model: ModelParams, run: RunParams):
    """Refuse a time step too large to resolve the model's contacts; say by how much."""
    m = model.min_contact_mass
    stiff = max(model.stiffness, model.wall_stiffness)
    t_contact = contact.contact_duration(0.0, stiff, m, run.impact_speed)
    limit = t_contact / run.steps_per_contact
    if run.dt > limit:
        raise ParameterError(
            f"dt={run.dt} is too large: a Hertz contact (k_n={stiff:g}, effective mass {m:.3f}) "
            f"at impact speed {run.impact_speed} lasts {t_contact:.4g} t0; "
            f"need dt <= {limit:.3g} ({run.steps_per_contact} steps per contact)")
    viscous = max(model.tangential_damping / m, model.friction, model.friction_perpendicular,
                  model.friction_rotational / model.inertia)
    if run.dt * viscous > 0.5:
        raise ParameterError(
            f"dt={run.dt} is too large for the viscous rates (fastest {viscous:.4g} / t0); "
            f"need dt <= {0.5 / viscous:.3g}")
    # terminal speed of a rod under its largest likely drive (mean + 5 sd); a rod must not move
    # through a contact in one step
    speed = (model.drive_mean + 5 * math.sqrt(model.drive_variance)) / max(model.friction, 1e-300)
    if not math.isfinite(speed) or speed * run.dt > MAX_STEP_DISPLACEMENT:
        raise ParameterError(
            f"the drive (F={model.drive_mean:g}, V={model.drive_variance:g}, friction="
            f"{model.friction:g}) moves a rod up to {speed * run.dt:.3g} d per step of dt={run.dt} "
            f"(speed (F + 5 sqrt(V)) / friction = {speed:.3g} d/t0); contacts need less than "
            f"{MAX_STEP_DISPLACEMENT} d per step: lower F, V or dt")
    run.steps("noise_time", model.noise_time)

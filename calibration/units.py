"""Conversion between SI and the reduced units of reduced2d (the only place that does it).

Reduced units: length d (rod diameter), mass m (rod mass), time t0 = sqrt(d / g), so force is
in m g. For the paper's rod d = 4.76 mm, m = 2.20e-4 kg, t0 = 22.0 ms, 1 d/t0 = 216 mm/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from rods_common.constants import G_M_S2

# exponents of (length, mass, time) of every quantity the calibration converts
DIMENSIONS = {
    "length": (1, 0, 0),             # d <-> m
    "area": (2, 0, 0),               # d^2 <-> m^2 (variance of a displacement)
    "mass": (0, 1, 0),
    "time": (0, 0, 1),               # t0 <-> s
    "rate": (0, 0, -1),              # 1/t0 <-> 1/s (also a rotational diffusion, rad^2/s)
    "velocity": (1, 0, -1),          # d/t0 <-> m/s
    "diffusion": (2, 0, -1),         # d^2/t0 <-> m^2/s
    "force": (1, 1, -2),             # m g <-> N (drive mean F)
    "force_variance": (2, 2, -4),    # (m g)^2 <-> N^2 (drive variance V)
    "friction": (0, 1, -1),          # m/t0 <-> kg/s (gamma: force -gamma v)
    "torque_variance": (4, 2, -4),   # (m g d)^2 <-> (N m)^2
    "rotational_friction": (2, 1, -1),  # m d^2/t0 <-> kg m^2/s
}


class UnitsError(ValueError):
    """Units that are unknown or do not agree with each other."""


@dataclass(frozen=True)
class ReducedUnits:
    """d = ``length_m`` [m], m = ``mass_kg`` [kg], g = ``g_m_s2`` [m/s^2]; t0 = sqrt(d / g)."""

    length_m: float = 4.76e-3
    mass_kg: float = 2.20e-4
    g_m_s2: float = G_M_S2

    def __post_init__(self):
        for name in ("length_m", "mass_kg", "g_m_s2"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise UnitsError(f"units: {name} must be a positive number (got {v!r})")

    @property
    def time_s(self) -> float:
        """t0 = sqrt(d / g) [s]."""
        return math.sqrt(self.length_m / self.g_m_s2)

    def scale(self, dimension: str) -> float:
        """SI value of one reduced unit of ``dimension`` (a key of DIMENSIONS)."""
        try:
            el, em, et = DIMENSIONS[dimension]
        except KeyError:
            raise UnitsError(f"dimension must be one of {sorted(DIMENSIONS)} (got {dimension!r})") from None
        return self.length_m ** el * self.mass_kg ** em * self.time_s ** et

    def to_si(self, value, dimension: str):
        """Reduced -> SI (scalar or array)."""
        return value * self.scale(dimension)

    def to_reduced(self, value, dimension: str):
        """SI -> reduced (scalar or array)."""
        return value / self.scale(dimension)

    def to_dict(self) -> dict:
        return {"length_m": self.length_m, "mass_kg": self.mass_kg, "g_m_s2": self.g_m_s2,
                "time_s": self.time_s, "force_N": self.scale("force"),
                "velocity_m_s": self.scale("velocity")}

    @classmethod
    def from_dict(cls, d: dict, rtol: float = 1e-6) -> "ReducedUnits":
        """Inverse of to_dict; refuses derived values (time_s, force_N, velocity_m_s) that do
        not follow from length_m, mass_kg and g_m_s2."""
        if not isinstance(d, dict):
            raise UnitsError(f"units must be a mapping (got {type(d).__name__})")
        missing = [k for k in ("length_m", "mass_kg", "g_m_s2") if k not in d]
        if missing:
            raise UnitsError(f"units: missing {', '.join(missing)}")
        u = cls(d["length_m"], d["mass_kg"], d["g_m_s2"])
        for key, dim in (("time_s", "time"), ("force_N", "force"), ("velocity_m_s", "velocity")):
            if key in d and not math.isclose(float(d[key]), u.scale(dim), rel_tol=rtol):
                raise UnitsError(f"units: {key}={d[key]} is inconsistent with length_m, mass_kg "
                                 f"and g_m_s2 (they give {u.scale(dim):.6g})")
        return u

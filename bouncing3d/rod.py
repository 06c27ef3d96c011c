"""Geometry, mass and inertia of the paper's polar rod (SI units throughout).

The rod is a hollow nylon cylinder (length ``length_m``, outer diameter
``diameter_m``) whose bore has the diameter of the steel insert; the insert (a
solid cylinder ``insert_length_m`` x ``insert_diameter_m``) fills the bore at
one end (the *heavy* end).  The body frame has its origin at the geometric
centre and its z axis along the rod, pointing toward the *light* end, so the
insert sits at negative z and the centre of mass at ``z = -com_offset_m``.

The paper's numbers do not agree with each other: with handbook densities
(nylon 1150 kg/m^3, steel 7850 kg/m^3) the insert alone would weigh
1.8e-4 kg, the assembly 3.2e-4 kg, and the centre of mass would sit 0.14 l from
the centre, whereas the paper gives 2.20e-4 kg and 0.1 l.  We keep the two
numbers that matter for the dynamics, the total mass and the 0.1 l offset,
exactly, keep the geometry, and derive the two masses from them (see
:meth:`Rod.masses_kg`): each part is taken as a uniform body of its own shape,
with whatever effective density that implies.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict, replace

import numpy as np

SHAPES = ("cylinder", "capsule")
RESTITUTION_LAWS = ("viscoelastic", "constant")


@dataclass(frozen=True)
class Rod:
    """The polar rod, SI units.

    Attributes
    ----------
    length_m, diameter_m : shell length l and outer diameter d [m].
    insert_length_m, insert_diameter_m : steel insert at the heavy end [m];
        the bore of the shell has the insert's diameter.
    mass_kg : total mass [kg].
    com_offset_fraction : centre-of-mass offset from the geometric centre
        toward the insert, as a fraction of l (0 gives a symmetric rod with
        the same mass, spread as a uniform solid cylinder).
    shape : collision shape, "cylinder" (flat ends, the real rods) or
        "capsule" (hemispherical caps, same overall length l).
    lateral_friction : Coulomb coefficient of the rod-plate pair (nylon on
        anodised aluminium).
    restitution : normal coefficient of restitution of the rod-plate contact
        at the approach speed ``restitution_ref_speed_m_s`` (pybullet multiplies
        the two bodies' values; the engine gives the plate 1 and the rod the
        value of the law at each landing).
    restitution_law : "viscoelastic" (default): e(v) = 1 - (1 - e_ref)
        (v / v_ref)^(1/5), the leading order of the restitution of viscoelastic
        bodies (Kuwabara & Kono 1987; Brilliantov et al. 1996), rising toward 1
        as the approach speed v falls; or "constant": e = ``restitution`` at every
        speed.  See :meth:`restitution_at`.
    restitution_ref_speed_m_s : v_ref [m/s], the approach speed at which e
        equals ``restitution``.
    rolling_friction_m : rolling-resistance length [m] (torque = this x normal
        force), zero for an ideal rigid cylinder.
    spinning_friction_m : spinning (torsional) friction length [m].
    roughness_slope_rad : rms slope [rad] of the contact surfaces (plate and
        rod end together) at the scale of one contact.  Each time an end of the
        rod lands on the plate, the local plate normal under it is drawn tilted
        by slopes (a_x, a_y), each Gaussian with this standard deviation, kept
        while that end stays in contact; its normal impulses and forces get the
        horizontal part a * F_n the tilted normal implies (first order in a;
        see bouncing3d.actuators.rough_contact).  0 = ideal flat surfaces.
    """

    length_m: float = 9.5e-3
    diameter_m: float = 4.76e-3
    insert_length_m: float = 4.75e-3
    insert_diameter_m: float = 2.5e-3
    mass_kg: float = 2.20e-4
    com_offset_fraction: float = 0.1
    shape: str = "cylinder"
    lateral_friction: float = 0.3
    restitution: float = 0.8
    restitution_law: str = "viscoelastic"
    restitution_ref_speed_m_s: float = 0.1
    rolling_friction_m: float = 1e-5
    spinning_friction_m: float = 0.0
    roughness_slope_rad: float = 0.01

    def __post_init__(self):
        _check_range("length_m", self.length_m, 1e-4, 1.0)
        _check_range("diameter_m", self.diameter_m, 1e-4, self.length_m)
        _check_range("insert_diameter_m", self.insert_diameter_m, 1e-5,
                     self.diameter_m * (1 - 1e-9))
        _check_range("insert_length_m", self.insert_length_m, 1e-5, self.length_m)
        _check_range("mass_kg", self.mass_kg, 1e-9, 10.0)
        _check_range("lateral_friction", self.lateral_friction, 0.0, 10.0)
        _check_range("restitution", self.restitution, 0.0, 1.0)
        _check_range("rolling_friction_m", self.rolling_friction_m, 0.0, self.diameter_m)
        _check_range("spinning_friction_m", self.spinning_friction_m, 0.0, self.diameter_m)
        _check_range("roughness_slope_rad", self.roughness_slope_rad, 0.0, 0.2)
        _check_range("restitution_ref_speed_m_s", self.restitution_ref_speed_m_s, 1e-4, 10.0)
        if self.restitution_law not in RESTITUTION_LAWS:
            raise ValueError(f"restitution_law must be one of {RESTITUTION_LAWS}, "
                             f"got {self.restitution_law!r}")
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, got {self.shape!r}")
        _check_range("com_offset_fraction", self.com_offset_fraction, 0.0,
                     self.max_offset_fraction)

    def restitution_at(self, speed_m_s: float) -> float:
        """Normal restitution of the rod-plate contact at this approach speed [m/s].

        viscoelastic: 1 - (1 - e_ref) (v / v_ref)^(1/5), clipped to [0, 1]; constant:
        e_ref.  (Viscoelastic spheres: 1 - e = C v^(1/5) + O(v^(2/5)); the
        leading term is kept, C fixed by e_ref at v_ref.)
        """
        if self.restitution_law == "constant" or speed_m_s <= 0.0:
            return self.restitution if self.restitution_law == "constant" else 1.0
        x = (speed_m_s / self.restitution_ref_speed_m_s) ** 0.2
        return min(1.0, max(0.0, 1.0 - (1.0 - self.restitution) * x))

    # ------------------------------------------------------------------ geometry
    @property
    def radius_m(self) -> float:
        return 0.5 * self.diameter_m

    @property
    def insert_centre_m(self) -> float:
        """Distance of the insert's centre from the geometric centre [m]."""
        return 0.5 * (self.length_m - self.insert_length_m)

    @property
    def max_offset_fraction(self) -> float:
        """Largest offset reachable with a massless shell (all mass in the insert)."""
        return self.insert_centre_m / self.length_m

    @property
    def com_offset_m(self) -> float:
        return self.com_offset_fraction * self.length_m

    def masses_kg(self) -> tuple[float, float]:
        """(shell, insert) masses [kg] that give ``mass_kg`` and the offset exactly.

        Moments about the geometric centre: m_insert * insert_centre = M * offset.
        """
        m_ins = self.mass_kg * self.com_offset_m / self.insert_centre_m
        return self.mass_kg - m_ins, m_ins

    def inertia_kg_m2(self) -> np.ndarray:
        """Principal moments (Ixx, Iyy, Izz) about the centre of mass [kg m^2], shape (3,).

        z is the rod axis.  Shell: uniform tube (outer radius d/2, inner radius
        insert_diameter/2, length l) centred at 0; insert: uniform solid
        cylinder centred at -insert_centre.  With zero offset the mass is a
        uniform solid cylinder of the full size.  Parallel-axis theorem to the
        centre of mass; the tensor is diagonal in the body frame by symmetry.
        """
        M, l, R = self.mass_kg, self.length_m, self.radius_m
        if self.com_offset_fraction == 0.0:
            izz = 0.5 * M * R**2
            ixx = M * (3 * R**2 + l**2) / 12.0
            return np.array([ixx, ixx, izz])
        m_s, m_i = self.masses_kg()
        r, li = 0.5 * self.insert_diameter_m, self.insert_length_m
        zc = self.com_offset_m                     # |z| of the centre of mass
        zi = self.insert_centre_m - zc             # insert centre from the com
        izz = 0.5 * m_s * (R**2 + r**2) + 0.5 * m_i * r**2
        ixx = (m_s * (3 * (R**2 + r**2) + l**2) / 12.0 + m_s * zc**2
               + m_i * (3 * r**2 + li**2) / 12.0 + m_i * zi**2)
        return np.array([ixx, ixx, izz])

    def com_body_m(self) -> np.ndarray:
        """Centre of mass in the body frame [m], shape (3,): (0, 0, -offset)."""
        return np.array([0.0, 0.0, -self.com_offset_m])

    def end_points_body_m(self) -> np.ndarray:
        """Centres of the (light, heavy) end faces in the body frame [m], shape (2, 3)."""
        h = 0.5 * self.length_m
        return np.array([[0.0, 0.0, h], [0.0, 0.0, -h]])

    def with_aspect_ratio(self, aspect_ratio: float) -> "Rod":
        """This rod stretched or shrunk along its axis to l = aspect_ratio x d: the
        diameter, the insert's diameter, the materials, the linear density
        (mass proportional to l), the insert's share of the length (insert_length / l)
        and the centre-of-mass offset as a fraction of l are held fixed."""
        _check_range("aspect_ratio", aspect_ratio, 1.05, 20.0)
        k = aspect_ratio * self.diameter_m / self.length_m
        return replace(self, length_m=self.length_m * k, insert_length_m=self.insert_length_m * k,
                       mass_kg=self.mass_kg * k)

    @property
    def aspect_ratio(self) -> float:
        """l / d."""
        return self.length_m / self.diameter_m

    def replace(self, **kw) -> "Rod":
        return replace(self, **kw)

    def to_dict(self) -> dict:
        return asdict(self)


def _check_range(name: str, value: float, lo: float, hi: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not (np.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}], got {value!r}")

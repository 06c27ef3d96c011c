"""The only module that talks to MuJoCo, the second 3D engine (the ``mujoco`` extra).

The same world as :class:`bouncing3d.bullet.PlateWorld` (SI units, the plate frame, the
plate's top face z = 0, the effective gravity -g (1 - Gamma sin(w t)) evaluated at the middle
of each step), behind the same methods, with other contact numerics:

- The plate is a plane; each rod is a free body whose frame sits at its centre of mass, with
  the rod's mass and principal inertia set explicitly, and one explicit contact pair with the
  plate.  Rods never touch each other (a world of lone rods); walls and colliding rods are
  Bullet's alone.
- Friction: MuJoCo's elliptic cone, isotropic about the normal, so the rod needs no frame
  turns.  With rolling or spinning friction the pair has condim 6 and one cone over sliding,
  spinning and rolling (MuJoCo raises a coefficient below 1e-5 to 1e-5: the spinning length of
  the default rod is 1e-5 m, 0.4 % of its radius).
- Restitution: MuJoCo's contact is a soft constraint.  With the impedance held at
  CONTACT_IMPEDANCE and the reference given as (-stiffness, -damping), the contact's normal
  motion is a linear spring-dashpot in the contact's own coordinate, x'' = -K x - B x', for
  any rod orientation and contact point (the constraint's inverse inertia cancels), released
  when its force K x + B x' falls to zero.  K = (pi / contact_time_s)^2 and B = 2 zeta sqrt(K)
  with the damping ratio zeta that gives the restitution wanted (:func:`damping_ratio_for`,
  from the solution of that equation).  A rod's restitution is fixed at the onset of each
  contact and kept while the contact lasts (:meth:`MujocoPlateWorld.set_restitution`).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

import mujoco

from rods_common.constants import G_M_S2

CONTACT_IMPEDANCE = 0.99      # MuJoCo's d: the constraint holds 99 % of the reference response
MAX_DAMPING_RATIO = 50.0      # the most damped contact of :func:`damping_ratio_for` (restitution 0.0024)


def restitution_of_damping(zeta: float) -> float:
    """Restitution of the linear spring-dashpot contact x'' = -w0^2 x - 2 zeta w0 x' entered
    at speed v0 and released when its force w0^2 x + 2 zeta w0 x' falls to zero: the exit
    speed over v0 (independent of w0 and v0).  zeta = 0 gives 1; zeta = 1 gives e^-2."""
    if not (math.isfinite(zeta) and zeta >= 0.0):
        raise ValueError(f"zeta must be a finite number >= 0, got {zeta!r}")
    if zeta == 0.0:
        return 1.0
    if abs(zeta - 1.0) < 1e-9:          # critical: x = v0 t e^-t, released at t = 2 (w0 = 1)
        return math.exp(-2.0)
    root = complex(zeta * zeta - 1.0) ** 0.5
    l1, l2 = -zeta + root, -zeta - root  # the two rates, in units of w0
    # force ~ -l1^2 e^(l1 t) + l2^2 e^(l2 t) (from l^2 + 2 zeta l + 1 = 0): zero first at t*
    if zeta < 1.0:
        wd = root.imag
        alpha = math.atan2(2.0 * zeta * wd, 1.0 - 2.0 * zeta * zeta)
        t = (math.pi - alpha) / wd
    else:
        t = (math.log((l2 * l2 / (l1 * l1)).real) / (l1 - l2)).real
    speed = (l1 * np.exp(l1 * t) - l2 * np.exp(l2 * t)) / (l1 - l2)
    return float(-speed.real)


@lru_cache(maxsize=4096)
def damping_ratio_for(restitution: float) -> float:
    """The damping ratio zeta whose contact (:func:`restitution_of_damping`) has this
    restitution, in [restitution_of_damping(MAX_DAMPING_RATIO), 1]; below that, the largest."""
    if not (math.isfinite(restitution) and 0.0 <= restitution <= 1.0):
        raise ValueError(f"restitution must be in [0, 1], got {restitution!r}")
    if restitution >= 1.0:
        return 0.0
    if restitution <= restitution_of_damping(MAX_DAMPING_RATIO):
        return MAX_DAMPING_RATIO
    return brentq(lambda z: restitution_of_damping(z) - restitution, 0.0, MAX_DAMPING_RATIO,
                  xtol=1e-12)


def contact_stiffness_s2(contact_time_s: float) -> float:
    """K [1/s^2] of the contact whose undamped half period is ``contact_time_s``."""
    return (math.pi / contact_time_s) ** 2


def max_damping_ratio(contact_time_s: float, time_step_s: float) -> float:
    """The largest damping ratio the explicit step takes stably: B dt = 1, zeta = 1 / (2 sqrt(K) dt)."""
    return 1.0 / (2.0 * math.sqrt(contact_stiffness_s2(contact_time_s)) * time_step_s)


def contact_reference(restitution: float, contact_time_s: float, time_step_s: float) -> list[float]:
    """MuJoCo's solref (-K, -B) of a contact with this restitution: K from the contact time,
    B = 2 zeta sqrt(K) with zeta = :func:`damping_ratio_for`, at most :func:`max_damping_ratio`
    (the restitution of that bound is the least this contact gives)."""
    k = contact_stiffness_s2(contact_time_s)
    zeta = min(damping_ratio_for(round(float(restitution), 6)), max_damping_ratio(contact_time_s, time_step_s))
    return [-k, -2.0 * zeta * math.sqrt(k)]


def _world_xml(rod, poses, settings) -> str:
    """The MJCF model: a plane and one free rod per pose, each paired with the plane."""
    com = rod.com_body_m()
    inertia = rod.inertia_kg_m2()
    if rod.shape == "cylinder":
        geom = f'type="cylinder" size="{_f(rod.radius_m)} {_f(0.5 * rod.length_m)}"'
    else:
        geom = f'type="capsule" size="{_f(rod.radius_m)} {_f(0.5 * rod.length_m - rod.radius_m)}"'
    rolling = rod.rolling_friction_m > 0.0 or rod.spinning_friction_m > 0.0
    condim = 6 if rolling else 3
    mu = rod.lateral_friction
    friction = f"{_f(mu)} {_f(mu)} {_f(rod.spinning_friction_m)} {_f(rod.rolling_friction_m)} {_f(rod.rolling_friction_m)}"
    d = CONTACT_IMPEDANCE
    solref = contact_reference(rod.restitution_at(rod.restitution_ref_speed_m_s), settings.contact_time_s,
                               settings.time_step_s)
    bodies, pairs = [], []
    for k, (pos, q) in enumerate(poses):
        x, y, z, w = (float(v) for v in q)
        centre = np.asarray(pos, float) + _rotate((x, y, z, w), com)
        bodies.append(
            f'<body name="rod{k}" pos="{_f(centre[0])} {_f(centre[1])} {_f(centre[2])}" quat="{_f(w)} {_f(x)} {_f(y)} {_f(z)}">'
            f'<freejoint/><inertial pos="0 0 0" mass="{_f(rod.mass_kg)}" '
            f'diaginertia="{_f(inertia[0])} {_f(inertia[1])} {_f(inertia[2])}"/>'
            f'<geom name="rod{k}" {geom} pos="0 0 {_f(-com[2])}" contype="0" conaffinity="0"/></body>')
        pairs.append(f'<pair geom1="rod{k}" geom2="plate" condim="{condim}" friction="{friction}" '
                     f'solref="{_f(solref[0])} {_f(solref[1])}" solimp="{_f(d)} {_f(d)} 0.001 0.5 2" margin="0" gap="0"/>')
    return (f'<mujoco><option timestep="{_f(settings.time_step_s)}" cone="elliptic" integrator="Euler" '
            f'iterations="{int(settings.solver_iterations)}" gravity="0 0 {_f(-G_M_S2)}"/>'
            '<worldbody><geom name="plate" type="plane" size="0 0 1" contype="0" conaffinity="0"/>'
            + "".join(bodies) + "</worldbody><contact>" + "".join(pairs) + "</contact></mujoco>")


def _f(x) -> str:
    """A number as MJCF text, exactly."""
    return format(float(x), ".17g")


def _rotate(q, v):
    """v (3,) turned by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    u = np.array([x, y, z])
    v = np.asarray(v, float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class MujocoPlateWorld:
    """Rods on a shaken plate in MuJoCo; the rods never collide with each other.

    Parameters as :class:`bouncing3d.bullet.PlateWorld` (``flips`` has no meaning here: the
    cylinder's two ends are alike to MuJoCo's collider); ``settings.contact_time_s`` sets the
    contact's stiffness and ``settings.time_step_s``, ``settings.solver_iterations`` the
    numerics.  ``wall_y_m``, ``rod_rod_friction`` and ``container_radius_m`` must be None.
    """

    def __init__(self, rod, poses, gamma: float, frequency_hz: float, settings, flips=None,
                 wall_y_m=None, rod_rod_friction=None, container_radius_m=None):
        if wall_y_m is not None or rod_rod_friction is not None or container_radius_m is not None:
            raise ValueError("engine 'mujoco' holds lone rods on the plate: a wall, a container "
                             "or colliding rods need engine 'bullet'")
        self.rod, self.gamma, self.frequency_hz, self.settings = rod, gamma, frequency_hz, settings
        self.model = mujoco.MjModel.from_xml_string(_world_xml(rod, poses, settings))
        self.data = mujoco.MjData(self.model)
        self.rods = list(range(len(poses)))
        self.wall, self.container = None, []
        self._w = 2 * math.pi * frequency_hz
        self.t_s, self.n_steps = 0.0, 0
        self._plate = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "plate")
        self._geom_rod = {mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"rod{k}"): k
                          for k in self.rods}
        self._body = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, f"rod{k}") for k in self.rods]
        self._restitution = [rod.restitution_at(rod.restitution_ref_speed_m_s)] * len(poses)
        self._wanted = list(self._restitution)
        self._pending = set()              # the rods whose wanted restitution is not yet set
        self._in_contact: set = set()
        self._pushed = False
        self._inertia = rod.inertia_kg_m2()
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ drive
    def step(self) -> None:
        """Advance one time step; gravity is evaluated at the middle of the step.  Pending
        restitutions of rods out of contact are set first; forces of :meth:`apply_force` act
        in this step only."""
        for i in [i for i in self._pending if i not in self._in_contact]:
            self.model.pair_solref[i] = contact_reference(self._wanted[i], self.settings.contact_time_s,
                                                           self.settings.time_step_s)
            self._restitution[i] = self._wanted[i]
            self._pending.discard(i)
        dt = self.settings.time_step_s
        self.model.opt.gravity[2] = -G_M_S2 * (1.0 - self.gamma * math.sin(self._w * (self.t_s + 0.5 * dt)))
        mujoco.mj_step(self.model, self.data)
        if self._pushed:
            self.data.xfrc_applied[:] = 0.0
            self._pushed = False
        self.n_steps += 1
        self.t_s = self.n_steps * dt
        n = self.data.ncon
        self._in_contact = {self._geom_rod[g] for g in self._rod_geoms(self.data.contact.geom[:n])} if n else set()

    # ------------------------------------------------------------------ state
    def com_pose(self, i: int):
        """(centre of mass [m] (3,), quaternion (x, y, z, w)) of rod i, plate frame."""
        q = self.data.qpos[7 * i: 7 * i + 7]
        return q[:3].copy(), np.array([q[4], q[5], q[6], q[3]])

    def com_pose_tuple(self, i: int):
        q = self.data.qpos[7 * i: 7 * i + 7]
        return (float(q[0]), float(q[1]), float(q[2])), (float(q[4]), float(q[5]), float(q[6]), float(q[3]))

    def velocity(self, i: int):
        """(com velocity [m/s] (3,), angular velocity [rad/s] (3,), both in the plate frame)."""
        v = self.data.qvel[6 * i: 6 * i + 6]
        return v[:3].copy(), _matrix(self.com_pose_tuple(i)[1]) @ v[3:]

    def velocity_tuple(self, i: int):
        (vx, vy, vz), (wx, wy, wz) = self.velocity(i)
        return (float(vx), float(vy), float(vz)), (float(wx), float(wy), float(wz))

    def state_tuple(self, i: int):
        """(centre of mass [m], quaternion (x, y, z, w), velocity [m/s], angular velocity
        [rad/s]) of rod i, each a plain tuple."""
        return (*self.com_pose_tuple(i), *self.velocity_tuple(i))

    def set_velocity(self, i: int, v_m_s, w_rad_s) -> None:
        R = _matrix(self.com_pose_tuple(i)[1])
        self.data.qvel[6 * i: 6 * i + 3] = np.asarray(v_m_s, float)
        self.data.qvel[6 * i + 3: 6 * i + 6] = R.T @ np.asarray(w_rad_s, float)

    def set_restitution(self, i: int, restitution: float) -> None:
        """Rod i's restitution from its next contact on: set before the next step if the rod
        is out of contact, else when its contact has ended (a contact keeps its damping)."""
        self._wanted[i] = float(restitution)
        if self._wanted[i] != self._restitution[i]:
            self._pending.add(i)
        else:
            self._pending.discard(i)

    def apply_force(self, i: int, point_m, force_n) -> None:
        """Apply a force [N] (3,) at ``point_m`` [m] (3,) to rod i during the next step only."""
        f = np.asarray(force_n, float)
        arm = np.asarray(point_m, float) - self.com_pose(i)[0]
        self.data.xfrc_applied[self._body[i], :3] += f
        self.data.xfrc_applied[self._body[i], 3:] += np.cross(arm, f)
        self._pushed = True

    def apply_impulse(self, i: int, point_m, impulse_n_s) -> None:
        """Add an impulse [N s] (3,) acting at ``point_m`` [m] to rod i at once (as
        :meth:`bouncing3d.bullet.PlateWorld.apply_impulse`)."""
        p, q = self.com_pose(i)
        J = np.asarray(impulse_n_s, float)
        R = _matrix(q)
        self.data.qvel[6 * i: 6 * i + 3] += J / self.rod.mass_kg
        self.data.qvel[6 * i + 3: 6 * i + 6] += (R.T @ np.cross(np.asarray(point_m, float) - p, J)) / self._inertia

    def contacts(self):
        """Touching rod-plate contacts of the last step: (rod index, contact point [m]
        (3-tuple, midway between the surfaces), signed distance [m], normal force [N]) for
        the points that carried a normal force."""
        return [c for c in self.plate_manifold() if c[3] > 0.0]

    def plate_manifold(self):
        """Every rod-plate contact of the last step, as :meth:`contacts` (normal force >= 0)."""
        d = self.data
        n = d.ncon
        if n == 0:
            return []
        c = d.contact
        forces = d.efc_force[c.efc_address[:n]]
        rods = self._rod_geoms(c.geom[:n])
        out = []
        for k in range(n):
            p = c.pos[k]
            out.append((self._geom_rod[int(rods[k])], (float(p[0]), float(p[1]), float(p[2])),
                        float(c.dist[k]), max(float(forces[k]), 0.0)))
        return out

    def _rod_geoms(self, pairs) -> np.ndarray:
        """The rod's geom of each contact (n, 2) -> (n,): MuJoCo orders a pair's geoms its own way."""
        return np.where(pairs[:, 0] == self._plate, pairs[:, 1], pairs[:, 0])

    def wall_contacts(self):
        return []

    def dynamics_info(self, i: int) -> dict:
        """Mass [kg], inertia diagonal [kg m^2] and friction of rod i as MuJoCo holds them."""
        m, b = self.model, self._body[i]
        return {"mass_kg": float(m.body_mass[b]), "inertia_kg_m2": m.body_inertia[b].copy(),
                "inertial_position_m": m.body_ipos[b].copy(),
                "lateral_friction": float(m.pair_friction[i, 0]),
                "restitution": self._restitution[i],
                "rolling_friction_m": float(m.pair_friction[i, 3]),
                "spinning_friction_m": float(m.pair_friction[i, 2])}

    def close(self) -> None:
        self.model = self.data = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def mujoco_version() -> str:
    return mujoco.__version__

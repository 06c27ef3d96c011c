"""The exact state of a 2D run, and how a fresh one is made."""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .kernels import integrate as kern
from .kernels import layout
from .kernels.forces import CIRCLE
from .kernels import placement
from .kernels.neighbours import neighbour_list
from .kernels.overlap import max_overlap
from .params import ModelParams, ParameterError


@dataclass
class State:
    """Everything a run needs to continue bit for bit.

    ``pos`` (N, 2) centres (d), ``vel`` (N, 2) (d/t0), ``theta`` (N,) axis angles (rad, the
    axis points to the light end), ``omega`` (N,) (1/t0), ``noise`` (N, 3) the unit Gaussians
    in force (axial, perpendicular, torque), drawn at step ``noise_step``; ``rng`` the
    generator that draws them. Contacts carry no history, so nothing else is needed.
    """

    step: int
    pos: np.ndarray
    vel: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    noise: np.ndarray
    noise_step: int
    rng: np.random.Generator

    @property
    def n(self):
        return self.pos.shape[0]

    def draw_noise(self, jump_probability: float = 0.0, jump_kick: float = 0.0):
        """Fresh unit Gaussians for every rod, held until the next draw; then, if
        ``jump_probability`` > 0, each rod jumps with that probability: ``omega`` gets
        ``jump_kick`` x u, u uniform in (-pi, pi) (1/t0).  Nothing more is drawn without
        jumps, so such runs are the same as before jumps existed."""
        self.noise = self.rng.standard_normal((self.n, 3))
        self.noise_step = self.step
        if jump_probability > 0.0:
            jump = self.rng.random(self.n) < jump_probability
            self.omega[jump] += jump_kick * self.rng.uniform(-np.pi, np.pi, int(jump.sum()))

    def rng_state_json(self):
        return json.dumps(self.rng.bit_generator.state)

    @staticmethod
    def rng_from_json(text):
        state = json.loads(text)
        bitgen = getattr(np.random, state["bit_generator"])()
        bitgen.state = state
        return np.random.Generator(bitgen)


#: Overlap (d) below which a placement counts as overlap-free.
PLACEMENT_TOLERANCE = 1e-3


#: Area fraction above which no random placement is attempted (aligned stadiums tile at most
#: about 0.9 of the plane).
MAX_AREA_FRACTION = 0.9


#: Area fraction up to which random sequential addition is tried first (for A_r = 2 it
#: saturates just above 0.5; a saturated attempt gives up quickly).
SEQUENTIAL_AREA_FRACTION = 0.52


def _sequential(n, h, radius, reach, rng, trials_per_rod=200):
    """Random sequential addition of n rods (uniform centres within ``reach`` of the centre,
    uniform headings), in batches of trials; None if ``trials_per_rod * n`` trials do not
    place them all."""
    pos, theta = np.empty((n, 2)), np.empty(n)
    n_cells, cells, counts = placement.grid_for(radius, h)
    placed, tried, batch = 0, 0, 4 * n + 1000
    while placed < n and tried < trials_per_rod * n:
        placed = placement.sequential_addition(
            n, h, radius, reach * np.sqrt(rng.uniform(0.0, 1.0, batch)),
            rng.uniform(0.0, 2.0 * np.pi, batch), rng.uniform(-np.pi, np.pi, batch),
            pos, theta, placed, cells, counts, n_cells)
        tried += batch
    return (pos, theta) if placed == n else None


def random_placement(model: ModelParams, rng: np.random.Generator, max_iterations=20000):
    """Centres (N, 2) and angles (N,) of N rods inside the wall, none overlapping.

    Up to SEQUENTIAL_AREA_FRACTION, rods are first added one by one at random positions and
    headings, each kept only if it overlaps no rod placed before (random sequential
    addition). Otherwise, or if that saturates, rods are dropped uniformly at random (headings
    uniform) and their overlaps removed by steepest descent of the Hertz overlap energy, so any
    area fraction below jamming can be reached (the descent needs more steps the more rods:
    2000 rods at area fraction 0.83 need more than 5,000 and fewer than 20,000, hence
    ``max_iterations``; a placement reached in fewer steps is the same whatever the cap).
    Raises ParameterError when the packing cannot be reached.
    """
    n, h, radius = model.n_rods, model.half_core, model.radius
    if model.area_fraction > MAX_AREA_FRACTION:
        raise ParameterError(f"n_rods={n} gives area fraction {model.area_fraction:.3f} in radius "
                             f"{radius}; at most {MAX_AREA_FRACTION} can be packed")
    reach = radius - 0.5 - h
    if model.area_fraction <= SEQUENTIAL_AREA_FRACTION:
        placed = _sequential(n, h, radius, reach, rng)
        if placed is not None:
            return placed
    r = reach * np.sqrt(rng.uniform(0.0, 1.0, n))
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    pos = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    theta = rng.uniform(-np.pi, np.pi, n)
    coef = np.zeros(layout.N_COEF)
    coef[layout.C_HALF_CORE] = h
    coef[layout.C_RADIUS] = radius
    coef[layout.C_STIFFNESS] = 1.0
    coef[layout.C_WALL_STIFFNESS] = 1.0
    coef[layout.C_INERTIA] = 1.0
    zeros2, zeros1, noise = np.zeros((n, 2)), np.zeros(n), np.zeros((n, 3))
    acc, alpha = np.empty((n, 2)), np.empty(n)
    cutoff = 2.0 * h + 1.0
    step_cap = 0.05
    worst = np.inf
    for it in range(max_iterations):
        nlist = neighbour_list(pos, cutoff)
        if it % 10 == 0:
            worst = max_overlap(pos, theta, h, radius, nlist[0], nlist[1])
            if worst < PLACEMENT_TOLERANCE:
                return pos, theta
        kern.accelerations(pos, zeros2, theta, zeros1, noise, coef, nlist, True, acc, alpha)
        shift = np.linalg.norm(acc, axis=1) + h * np.abs(alpha)
        scale = np.minimum(1.0, step_cap / np.maximum(shift, 1e-300))
        pos += acc * scale[:, None]
        theta += alpha * scale
    raise ParameterError(
        f"n_rods={n} (area fraction {model.area_fraction:.3f}) could not be placed without "
        f"overlap in radius {radius} (largest overlap {worst:.3g} d after {max_iterations} "
        f"iterations); lower n_rods or the area fraction")


def initial_state(model: ModelParams, seed: int, placement=None) -> State:
    """Rods at rest, placed at random without overlap (or at ``placement``: centres (N, 2) in d
    and angles (N,), e.g. the start of a 3D crowd); noise drawn for step 0."""
    rng = np.random.default_rng(seed)
    if placement is None:
        if model.boundary != CIRCLE:
            raise ParameterError(f"boundary must be 0 (the circular container) for a random placement, "
                                 f"got {model.boundary}: pass a placement")
        pos, theta = random_placement(model, rng)
    else:
        pos, theta = (np.array(a, float) for a in placement)
        if pos.shape != (model.n_rods, 2) or theta.shape != (model.n_rods,) or not (
                np.all(np.isfinite(pos)) and np.all(np.isfinite(theta))):
            raise ParameterError(f"placement must hold finite centres ({model.n_rods}, 2) and angles "
                                 f"({model.n_rods},), got {pos.shape} and {theta.shape}")
    n = model.n_rods
    state = State(step=0, pos=pos, vel=np.zeros((n, 2)), theta=theta, omega=np.zeros(n),
                  noise=np.zeros((n, 3)), noise_step=-1, rng=rng)
    state.draw_noise()
    return state

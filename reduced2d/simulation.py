"""Advance a 2D run: one documented loop order, with writers called on their steps.

Loop order at step k: (1) draw fresh noise if k is a multiple of the noise steps, (2) call
every reporter whose interval divides k (in the order given), (3) stop at the last step or
advance to the next step where something is due. Reporters read the state, never change it.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from . import checkpoint
from .config import from_config
from .kernels import engine
from .kernels.forces import CIRCLE, NO_WALL
from .kernels import layout
from .params import ModelParams, ParameterError, RunParams, check_time_step, kernel_sources
from .state import State


#: Rod count below which a run uses one thread.
SERIAL_BELOW = 1000


def use_threads(n: int, clamp: bool = False):
    """Run the kernels on ``n`` threads from now on in this process (results do not depend on
    it): n in [1, cores], a ParameterError naming --threads otherwise, or with ``clamp`` cut to
    the cores. Systems of fewer than SERIAL_BELOW rods use one thread whatever is set."""
    cores = numba.config.NUMBA_NUM_THREADS
    if clamp:
        n = max(1, min(int(n), cores))
    if not 1 <= n <= cores:
        raise ParameterError(f"threads must be in [1, {cores}] (got {n})")
    numba.set_num_threads(n)
MAX_CHUNK = 20000          # steps between two calls of run_to's progress (and interrupt checks)


class SimulationError(RuntimeError):
    """The state became invalid (NaN, or a rod escaped the container)."""


def coefficients(model: ModelParams, run: RunParams, names=layout.COEFFICIENTS) -> np.ndarray:
    """The scalar coefficients of the kernels, packed in the order of ``names`` (the kernels'
    :data:`.kernels.layout.COEFFICIENTS`), each from the parameter declared to fill it
    (:func:`reduced2d.params.kernel_sources` of the parameters' classes)."""
    sources = kernel_sources(type(model), type(run))
    if set(sources) != set(names):
        raise ValueError(f"the kernel coefficients {sorted(set(names) ^ set(sources))} are "
                         "not both declared and in the layout")
    owners = {"model": model, "run": run}
    coef = np.zeros(len(names))
    for index, name in enumerate(names):
        owner, attribute, fn = sources[name]
        value = getattr(owners[owner], attribute)
        coef[index] = value if fn is None else fn(value)
    return coef


class Simulation:
    """Steps a :class:`State` of ``model`` with the numerics of ``run``.

    ``contacts=False`` drops rod-rod and wall forces: independent free rods (used for
    single-rod statistics). Operations (a trajectory writer, a checkpointer, a probe) are
    attached with their trigger (:meth:`attach`) and called by :meth:`run_to` at their steps,
    in the order attached; :meth:`save_checkpoint` and :meth:`from_checkpoint` save and
    restore it exactly.
    """

    def __init__(self, model: ModelParams, run: RunParams, state: State, contacts=True):
        if contacts:
            check_time_step(model, run)
        else:
            run.steps("noise_time", model.noise_time)
        self.model, self.run, self.state, self.contacts = model, run, state, contacts
        self.noise_steps = run.steps("noise_time", model.noise_time)
        self.jump_probability = -math.expm1(-model.heading_jump_rate * model.noise_time)
        self.jump_kick = model.friction_rotational / model.inertia
        self.coef = coefficients(model, run)
        self._list = engine.empty_list()
        self.operations = []
        self._operated_at = -1            # the last step at which the operations ran
        #: Trajectory frames that go with the state :meth:`from_checkpoint` restored (or None).
        self.checkpoint_frames = None
        #: The configuration saved with that checkpoint (or None).
        self.checkpoint_config = None

    def attach(self, every_steps: int, operation):
        """Call ``operation(sim)`` on every step that is a multiple of ``every_steps``."""
        self.operations.append((int(every_steps), operation))
        return operation

    def frames_written(self) -> int:
        """Trajectory frames the output schedule (one at step 0, then one every
        ``run.output_interval``) has written by now: the frame of the current step counts
        only once the operations have run at it (an interrupt between two calls of
        :meth:`run_to`'s loop stops before them)."""
        every = self.run.steps("output_interval", self.run.output_interval)
        step = self.state.step
        return (step if self._operated_at == step else step - 1) // every + 1

    def save_checkpoint(self, path, config: dict):
        """Save the exact state (atomically) with :meth:`frames_written` and ``config``."""
        checkpoint.save(path, self.state, self.frames_written(), config)

    @classmethod
    def from_checkpoint(cls, path, t_end=None) -> "Simulation":
        """The Simulation saved at ``path``: its state, model and run (``t_end`` replaced if
        given), with :attr:`checkpoint_frames` and :attr:`checkpoint_config` set (the config
        with the new t_end). ParameterError if the file is not a checkpoint or ``t_end`` is
        before it."""
        state, frames, config = checkpoint.load(path)
        if t_end is not None:
            config = {**config, "run": RunParams(**{**config["run"], "t_end": t_end}).to_dict()}
        model, run = from_config(config)
        if run.steps("t_end", run.t_end) < state.step:
            raise ParameterError(f"t_end={run.t_end} is before the checkpoint at t = {state.step * run.dt:g}")
        sim = cls(model, run, state)
        sim.checkpoint_frames, sim.checkpoint_config = frames, config
        return sim

    @property
    def time(self):
        """Simulated time (t0) of the current state."""
        return self.state.step * self.run.dt

    def _check(self):
        s = self.state
        if not (np.isfinite(s.pos).all() and np.isfinite(s.vel).all()
                and np.isfinite(s.theta).all() and np.isfinite(s.omega).all()):
            raise SimulationError(f"non-finite state at step {s.step}: lower dt or stiffness")
        if self.contacts and self.model.boundary != NO_WALL:
            r = np.hypot(s.pos[:, 0], s.pos[:, 1]) if self.model.boundary == CIRCLE else s.pos[:, 0]
            if r.max() > self.model.radius:
                i = int(r.argmax())
                raise SimulationError(
                    f"rod {i} left the container at step {s.step} (r = {r[i]:.3f} > R = "
                    f"{self.model.radius}): lower dt or raise wall_stiffness")

    def advance(self, n_steps):
        """Advance by ``n_steps`` with the noise currently held (no events in between).

        Systems of fewer than SERIAL_BELOW rods run on one thread, where synchronising
        threads would cost more than it saves; the results do not depend on it.
        """
        s = self.state
        threads = numba.get_num_threads()
        used = 1 if s.n < SERIAL_BELOW else threads
        # free rods on one thread enter no parallel loop: no thread count to set
        switch = used != threads and self.contacts
        if switch:
            numba.set_num_threads(used)
        try:
            self._list = engine.advance(s.pos, s.vel, s.theta, s.omega, s.noise, self.coef, n_steps,
                                        self.contacts, self._list, used)
        finally:
            if switch:
                numba.set_num_threads(threads)
        s.step += n_steps
        self._check()

    def run_to(self, end_step, progress=None):
        """Run until ``state.step == end_step``, calling the attached operations on their
        steps; ``progress(steps_done)`` is called after each chunk of at most MAX_CHUNK steps
        (so an interrupt is seen within a chunk's time whatever the intervals)."""
        s = self.state
        reporters = self.operations
        while True:
            if s.step % self.noise_steps == 0 and s.noise_step != s.step:
                s.draw_noise(self.jump_probability, self.jump_kick)
            for every, report in reporters:
                if s.step % every == 0:
                    report(self)
            self._operated_at = s.step
            if s.step >= end_step:
                return
            events = [self.noise_steps] + [every for every, _ in reporters]
            nxt = min(end_step, min((s.step // e + 1) * e for e in events), s.step + MAX_CHUNK)
            start = s.step
            self.advance(nxt - start)
            if progress is not None:
                progress(nxt - start)

    def record_poses(self, end_step: int, every: int):
        """Positions (F, N, 2) [d] and angles (F, N) [rad] at every multiple of ``every`` steps
        from now to ``end_step``: what a :class:`PoseRecorder` attached at ``every`` records in
        ``run_to(end_step)``, bit for bit, the steps split at the same events, with one kernel
        call per noise draw instead of one per record. Free rods with no operations only (their
        records are many and their steps cheap)."""
        if self.contacts or self.operations:
            raise ValueError("record_poses is for free rods (contacts=False) with no operation attached")
        s, noise_steps = self.state, self.noise_steps
        first = -(-s.step // every) * every
        frames = max(0, (end_step - first) // every + 1)
        positions, angles = np.empty((frames, s.n, 2)), np.empty((frames, s.n))
        done = 0
        if frames and s.step == first:
            positions[0], angles[0] = s.pos, s.theta
            done = 1
        chunks = 1 if s.n < SERIAL_BELOW else numba.get_num_threads()
        while True:
            if s.step % noise_steps == 0 and s.noise_step != s.step:
                s.draw_noise(self.jump_probability, self.jump_kick)
            self._operated_at = s.step
            if s.step >= end_step:
                return positions, angles
            stop = min(end_step, (s.step // noise_steps + 1) * noise_steps)
            lengths, record, step = [], [], s.step
            while step < stop:
                nxt = min(stop, (step // every + 1) * every, step + MAX_CHUNK)
                lengths.append(nxt - step)
                record.append(nxt % every == 0)
                step = nxt
            self._list = engine.advance_recording(s.pos, s.vel, s.theta, s.omega, s.noise, self.coef,
                                                  np.array(lengths, np.int64), np.array(record), False,
                                                  self._list, chunks, positions, angles, done)
            done += sum(record)
            s.step = step
            self._check()


class PoseRecorder:
    """Operation keeping a copy of the positions (N, 2) and angles (N,) at each of its steps,
    in ``positions`` and ``angles`` (lists)."""

    def __init__(self):
        self.positions, self.angles = [], []

    def __call__(self, sim):
        self.positions.append(sim.state.pos.copy())
        self.angles.append(sim.state.theta.copy())

"""The 2D runs' trajectory files: the H5MD layout of :mod:`rods_common.h5md`, and the
operation that appends a simulation's frames to one."""
from __future__ import annotations

from rods_common.h5md import (CREATOR, ELEMENTS, SCHEMA_VERSION, NotOurFileError, Trajectory,  # noqa: F401
                              read, versions)


class TrajectoryWriter:
    """Operation of a :class:`~reduced2d.simulation.Simulation` appending a frame of its state
    to a :class:`Trajectory`; it skips steps already in the file."""

    def __init__(self, trajectory: Trajectory):
        self.trajectory = trajectory
        steps = trajectory.steps
        self.last_step = int(steps[-1]) if steps.shape[0] else -1

    def __call__(self, sim):
        s = sim.state
        if s.step <= self.last_step:
            return
        self.trajectory.append(s.step, s.step * sim.run.dt,
                               {"position": s.pos, "velocity": s.vel, "angle": s.theta,
                                "angular_velocity": s.omega})
        self.last_step = s.step

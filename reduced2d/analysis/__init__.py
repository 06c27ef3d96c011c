"""Collective analyses of the paper (Figs. 2c-d, 3, 4) on plain arrays.

Inputs are numpy arrays in units of the rod diameter d: positions (frames, N, 2) or (N, 2),
angles theta (frames, N) in radians with u = (cos theta, sin theta) toward the light end,
velocities like positions, the container radius R and the aspect ratio A_r = l/d. Nothing here
imports the simulation engine, so the same code runs on tracked experimental data. Each
analysis is an object whose ``compute(...)`` checks its inputs and returns ``self``; results
are read-only properties. :func:`measure` runs them all on one trajectory, with errors, and
returns strict-JSON-able numbers (the one measurement every command uses).
"""
from .alignment import VelocityOrientationAngle
from .correlation import VelocityCorrelation
from .density import RadialDensity, WallAggregation, WallFraction, rod_area
from .fluctuations import REFERENCE_SLOPES, NumberFluctuations
from .order import NearestNeighbourOrder
from .measure import measure, measure_file
from .velocity import BoxVelocityField, Displacements, box_coherence, displacement_velocities

__all__ = [
    "BoxVelocityField", "Displacements", "NearestNeighbourOrder", "NumberFluctuations",
    "REFERENCE_SLOPES", "RadialDensity", "VelocityCorrelation", "VelocityOrientationAngle",
    "WallAggregation", "WallFraction", "box_coherence", "displacement_velocities", "measure", "measure_file",
    "rod_area",
]

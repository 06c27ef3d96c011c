"""Calibration of the 2D drive (F, V, ...) against the 3D bouncing rod, one Gamma at a time.

Modules: ``units`` (SI <-> reduced), ``targets`` (3D single-rod statistics), ``model`` (the 2D
free rod's exact statistics), ``fit`` (fit, bootstrap over seeds, misfit), ``plots``, ``cli``.
The calibration file format is read and written by :mod:`reduced2d.drive_table`.
"""
from .units import ReducedUnits, UnitsError

__all__ = ["ReducedUnits", "UnitsError"]

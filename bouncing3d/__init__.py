"""bouncing3d: one mass-asymmetric rod bouncing on a plate shaken at 75 Hz (pybullet).

SI units at the interface.  Modules: rod (geometry, mass, inertia), engine
(all pybullet calls), run (one world, drop test), sweep (Gamma x seed on an
Executor), stats (statistics from tracks), io (HDF5), plots, convergence, cli.
"""
from .rod import Rod
from .engine import EngineSettings
from .run import RunConfig, simulate, drop_test

__all__ = ["Rod", "EngineSettings", "RunConfig", "simulate", "drop_test"]

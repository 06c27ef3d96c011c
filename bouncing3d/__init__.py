"""bouncing3d: one mass-asymmetric rod bouncing on a plate shaken at 75 Hz (pybullet).

SI units at the interface.  Modules: rod (geometry, mass, inertia), bullet
(all pybullet calls), geometry (quaternions, axis, heading, end heights), run
(one world, drop test, side view), sweep (Gamma x seed on an Executor), stats
(statistics from tracks), io (HDF5), plots, wall, collision, crowd (N colliding rods in a
circular container), scan, convergence, cli.
"""
from .rod import Rod
from .bullet import EngineSettings
from .run import RunConfig, simulate, drop_test
from .experiments.crowd import CrowdConfig, run_crowd

__all__ = ["Rod", "EngineSettings", "RunConfig", "simulate", "drop_test", "CrowdConfig", "run_crowd"]

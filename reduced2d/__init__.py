"""reduced2d: the dimensionless 2D model of vibrated polar rods (spherocylinders) and its analyses.

Units: length d (rod diameter), mass m (rod mass), time t0 = sqrt(d/g); force in m*g.

The names a script needs: ``build`` (a validated configuration from tables, with a calibrated
drive at a Gamma), ``start`` and ``resume`` (a run into an H5MD file, resumable), ``read`` (a
trajectory file), ``measure`` and ``measure_file`` (every measure of the paper, with errors),
``snapshot_figure`` and ``radial_density_figure`` (Fig. 2a-d), ``write_gsd`` (for OVITO, freud,
HOOMD).
"""
import importlib

#: the public names and their modules, imported on first use (the analyses alone need no engine)
_PUBLIC = {"ModelParams": ".params", "ParameterError": ".params", "RunParams": ".params", "build": ".config",
           "measure": ".analysis", "measure_file": ".analysis", "read": ".trajectory", "resume": ".runner",
           "start": ".runner", "write_gsd": ".export", "snapshot_figure": ".figures",
           "radial_density_figure": ".figures"}
__all__ = sorted(_PUBLIC)


def __getattr__(name):
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

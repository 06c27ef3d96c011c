"""Versions of the package and of the libraries that shape a result's numbers."""
from __future__ import annotations

import platform
from importlib.metadata import PackageNotFoundError, version


def versions(*packages: str, python: bool = False) -> dict:
    """{"polarrods": ..., package: ...} ("unknown" where not installed), and the Python
    version if ``python``."""
    out = {}
    for pkg in ("polarrods",) + packages:
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "unknown"
    if python:
        out["python"] = platform.python_version()
    return out

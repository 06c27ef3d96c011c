"""Up-front input checks shared by the analyses (one-line ValueErrors naming the parameter)."""
import numpy as np


def _float_array(array, name):
    try:
        return np.asarray(array, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array, got {type(array).__name__}") from None


def frames_of_points(array, name):
    """Return ``array`` as a finite float array of shape (frames, N, 2); (N, 2) gains a frame axis."""
    a = _float_array(array, name)
    if a.ndim == 2:
        a = a[np.newaxis]
    if a.ndim != 3 or a.shape[2] != 2 or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"{name} must have shape (frames, N, 2) or (N, 2) with N >= 1, got {np.shape(array)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return a


def _matching(array, shape, name, single_ndim, what):
    a = _float_array(array, name)
    if a.ndim == single_ndim:
        a = a[np.newaxis]
    if a.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)} ({what}), got {np.shape(array)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return a


def matching_vectors(array, shape, name):
    """Return ``array`` as a finite float array of ``shape`` (frames, N, 2); (N, 2) gains a frame axis."""
    return _matching(array, shape, name, 2, "as the positions")


def matching_angles(theta, shape, name="theta"):
    """Return ``theta`` as a finite float array of ``shape`` (frames, N); (N,) gains a frame axis."""
    return _matching(theta, shape, name, 1, "frames, N as the positions")


def positive(value, name, minimum=0.0):
    """Return ``value`` as a float, requiring a finite number > 0, or >= ``minimum`` if that is > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = np.nan
    ok = np.isfinite(v) and (v >= minimum if minimum > 0 else v > 0)
    if not ok:
        bound = f">= {minimum}" if minimum > 0 else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {value!r}")
    return v


def positive_int(value, name, minimum=1):
    """Return ``value`` as an int, requiring an integer >= ``minimum``."""
    try:
        ok = not isinstance(value, bool) and int(value) == value and value >= minimum
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def point(value, name):
    """Return ``value`` as a finite float array of shape (2,)."""
    a = _float_array(value, name)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite (x, y) pair, got {value!r}")
    return a


def increasing_edges(edges, name, low, high):
    """Return ``edges`` as a strictly increasing float array of >= 2 values in [low, high]."""
    e = _float_array(edges, name)
    if e.ndim != 1 or e.size < 2 or not np.all(np.diff(e) > 0) or e[0] < low or e[-1] > high:
        raise ValueError(f"{name} must be >= 2 strictly increasing values in [{low}, {high}], got {edges!r}")
    return e


class Computable:
    """Base of the analysis objects: results are available after ``compute()``."""

    _result = None

    def _get(self, field):
        if self._result is None:
            raise RuntimeError(f"{type(self).__name__}.compute() has not been called")
        return getattr(self._result, field)

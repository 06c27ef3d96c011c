"""Random initial placements: no overlap, inside the wall, every density path."""
import math

import numpy as np
import pytest

from reduced2d.kernels.neighbours import neighbour_list
from reduced2d.kernels.overlap import max_overlap
from reduced2d.params import ModelParams, ParameterError, rod_area
from reduced2d.state import SEQUENTIAL_AREA_FRACTION, _sequential, random_placement


def _model(n, phi, aspect=2.0):
    return ModelParams(n_rods=n, aspect_ratio=aspect, radius=math.sqrt(n * rod_area(aspect) / (math.pi * phi)))


def _worst(model, pos, theta):
    h = model.half_core
    rs, nb, _, _ = neighbour_list(pos, 2 * h + 1)
    return max_overlap(pos, theta, h, model.radius, rs, nb)


@pytest.mark.parametrize("n, phi, aspect", [(900, 0.437, 2.0), (2000, 0.5, 2.0), (800, 0.3, 1.1), (300, 0.4, 4.0)])
def test_sequential_addition_is_exactly_overlap_free(n, phi, aspect):
    model = _model(n, phi, aspect)
    pos, theta = _sequential(n, model.half_core, model.radius, model.radius - 0.5 - model.half_core,
                             np.random.default_rng(1))
    assert pos.shape == (n, 2) and np.isfinite(pos).all()
    assert _worst(model, pos, theta) <= 0.0
    # brute force over all pairs for the smaller systems
    if n <= 900:
        from reduced2d.kernels.geometry import closest_points
        for i in range(0, n, 7):
            for j in range(n):
                if j != i:
                    s, t = closest_points(*pos[i], math.cos(theta[i]), math.sin(theta[i]), model.half_core,
                                          *pos[j], math.cos(theta[j]), math.sin(theta[j]), model.half_core)
                    d = (pos[i] + s * np.array([math.cos(theta[i]), math.sin(theta[i])])
                         - pos[j] - t * np.array([math.cos(theta[j]), math.sin(theta[j])]))
                    assert np.hypot(*d) >= 1.0


def test_sequential_addition_gives_up_when_saturated():
    model = _model(2000, 0.75)
    assert _sequential(2000, model.half_core, model.radius, model.radius - 1.0,
                       np.random.default_rng(0), trials_per_rod=20) is None


def test_dense_placement_falls_back_to_overlap_descent():
    model = _model(600, 0.65)
    assert model.area_fraction > SEQUENTIAL_AREA_FRACTION
    pos, theta = random_placement(model, np.random.default_rng(2))
    assert _worst(model, pos, theta) < 1e-3


def test_headings_are_uniform():
    model = _model(5000, 0.4)
    _, theta = random_placement(model, np.random.default_rng(3))
    u = np.exp(1j * np.asarray(theta))
    assert abs(u.mean()) < 4 / math.sqrt(5000) and abs((u ** 2).mean()) < 4 / math.sqrt(5000)


def test_unreachable_packing_is_refused():
    with pytest.raises(ParameterError, match="area fraction"):
        random_placement(_model(500, 0.95), np.random.default_rng(0))

"""The paper's collective results in small systems at the shipped calibration: rods gather at
the wall at Gamma = 2 and spread at Gamma = 4 (Fig. 2a, b), and short rods gather less than
long ones (Fig. 2d)."""
import math

import pytest

import reduced2d


def wall_fraction(tmp_path, gamma, aspect, seeds=(1, 2), n_rods=60, radius=12.0, t_end=400.0):
    """(mean over seeds, its error) of the fraction of rods within 1 d of the wall, each seed's
    error from the measure (blocks over the window's second half)."""
    values, errors = [], []
    for seed in seeds:
        model, run, config = reduced2d.build({
            "model": {"n_rods": n_rods, "radius": radius, "aspect_ratio": aspect},
            "run": {"t_end": t_end, "output_interval": 2.0, "seed": seed}, "calibration": {"gamma": gamma}})
        path = tmp_path / f"gamma{gamma}_aspect{aspect}_seed{seed}.h5"
        reduced2d.start(model, run, config, str(path), overwrite=True, progress=False)
        w = reduced2d.measure_file(str(path))["wall_fraction"]
        values.append(w["value"])
        errors.append(w["error"])
    return sum(values) / len(values), math.sqrt(sum(e * e for e in errors)) / len(errors)


# the two tests share the runs of one module fixture: one worker takes both
pytestmark = [pytest.mark.xdist_group("physics_results"), pytest.mark.heavy]


@pytest.fixture(scope="module")
def fractions(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("physics")
    return {key: wall_fraction(tmp, *key) for key in [(2.0, 2.0), (4.0, 2.0), (2.0, 1.1)]}


def test_rods_gather_at_the_wall_at_gamma_2_and_spread_at_gamma_4(fractions):
    (w2, e2), (w4, e4) = fractions[(2.0, 2.0)], fractions[(4.0, 2.0)]
    assert w2 - w4 > 2 * math.hypot(e2, e4), fractions


def test_short_rods_gather_less_than_long_ones(fractions):
    (w2, e2), (w11, e11) = fractions[(2.0, 2.0)], fractions[(2.0, 1.1)]
    assert w2 - w11 > 2 * math.hypot(e2, e11), fractions

"""Every parameter is validated with a message naming it."""
import math

import numpy as np

import pytest

from reduced2d import config
from reduced2d.params import ModelParams, ParameterError, RunParams, check_time_step, spherocylinder_inertia

BAD_MODEL = [
    ("n_rods", 0), ("n_rods", -3), ("n_rods", 2.5), ("n_rods", "many"),
    ("radius", 0.0), ("radius", -1.0), ("radius", 0.9),
    ("aspect_ratio", 1.0), ("aspect_ratio", 0.5), ("aspect_ratio", math.nan),
    ("drive_mean", -0.1), ("drive_variance", -1.0), ("perpendicular_variance", -1.0),
    ("torque_variance", -1.0), ("noise_time", 0.0), ("friction", -1.0),
    ("friction_perpendicular", -1.0), ("friction_rotational", -0.5),
    ("stiffness", 0.0), ("restitution", 0.0), ("restitution", 1.5), ("restitution_speed", 0.0),
    ("friction_coefficient", -0.1), ("tangential_damping", -1.0), ("wall_stiffness", 0.0),
    ("drive_mean", math.inf), ("drive_mean", True),
]


@pytest.mark.parametrize("name, value", BAD_MODEL)
def test_bad_model_parameter_is_named(name, value):
    with pytest.raises(ParameterError, match=name):
        ModelParams(**{name: value})


BAD_RUN = [("dt", 0.0), ("dt", -1e-3), ("t_end", 0.0), ("output_interval", -1.0),
           ("checkpoint_interval", 0.0), ("seed", -1), ("seed", 1.5), ("skin", 0.0),
           ("impact_speed", 0.0), ("steps_per_contact", 0)]


@pytest.mark.parametrize("name, value", BAD_RUN)
def test_bad_run_parameter_is_named(name, value):
    with pytest.raises(ParameterError, match=name):
        RunParams(**{name: value})


def test_time_step_too_large_for_contact_is_refused_with_numbers():
    with pytest.raises(ParameterError, match=r"dt=0.01 is too large.*need dt <= 0.00"):
        check_time_step(ModelParams(), RunParams(dt=0.01))
    check_time_step(ModelParams(), RunParams(dt=2e-3))
    # a stiffer contact needs a smaller step
    with pytest.raises(ParameterError, match="dt="):
        check_time_step(ModelParams(stiffness=1e6), RunParams(dt=2e-3))


def test_noise_time_must_be_a_multiple_of_dt():
    with pytest.raises(ParameterError, match="noise_time"):
        check_time_step(ModelParams(noise_time=0.6001), RunParams(dt=2e-3))


def test_interval_must_be_a_multiple_of_dt():
    with pytest.raises(ParameterError, match="output_interval"):
        RunParams(dt=2e-3).steps("output_interval", 0.0031)


def test_defaults_resolve_from_other_fields():
    m = ModelParams(friction=3.0, stiffness=2e4)
    assert m.friction_perpendicular == 3.0
    assert m.wall_stiffness == 2e4
    assert m.friction_rotational == pytest.approx(3.0 * m.inertia)


def test_spherocylinder_inertia_limits():
    # A_r = 1 is a ball of diameter 1: I = m d^2 / 10
    assert spherocylinder_inertia(1.0) == pytest.approx(0.1)
    # a long rod tends to a thin rod, m l^2 / 12
    assert spherocylinder_inertia(200.0) / (200.0 ** 2 / 12) == pytest.approx(1.0, rel=0.02)


def test_config_unknown_keys_and_tables(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[model]\nn_rods = 10\nbogus = 1\n")
    with pytest.raises(ParameterError, match="bogus"):
        config.build(config.load_toml(p))
    p.write_text("[modle]\nn_rods = 10\n")
    with pytest.raises(ParameterError, match="modle"):
        config.load_toml(p)
    p.write_text("[model\n")
    with pytest.raises(ParameterError, match="TOML"):
        config.load_toml(p)


def test_area_fraction_sets_n_and_overrides_apply(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[model]\nradius = 20.0\narea_fraction = 0.5\n[run]\nt_end = 3.0\n")
    model, run, conf = config.build(config.load_toml(p), run__t_end=5.0)
    assert model.area_fraction == pytest.approx(0.5, abs=1e-3)
    assert run.t_end == 5.0
    assert conf["model"]["n_rods"] == model.n_rods
    model, _, _ = config.build(config.load_toml(p), model__n_rods=12)
    assert model.n_rods == 12
    with pytest.raises(ParameterError, match="area_fraction"):
        config.build(None, model__area_fraction=1.2)


def test_a_parameter_declared_once_is_checked_packed_offered_and_calibrated():
    """One declaration of a new parameter (here in a subclass, as a user would add one) puts it
    in the validation, the kernels' coefficients, the run's options, the calibration's
    vocabulary and its SI names; nothing else is written for it."""
    import dataclasses

    from reduced2d import cli, drive_table
    from reduced2d.kernels import layout
    from reduced2d.params import calibrated, parameter
    from reduced2d.simulation import coefficients

    @dataclasses.dataclass(frozen=True)
    class WithDrag(ModelParams):
        air_drag: float = parameter(0.25, "m / t0", lo=0.0, lo_open=False, flag="--air-drag",
                                    help="air drag (m/t0)", kernel="AIR_DRAG", calibrated=True,
                                    positive=True, si=("air_drag_kg_s", "friction"))

    with pytest.raises(ParameterError, match=r"air_drag must be in \[0.0, inf\] \(got -1"):
        WithDrag(air_drag=-1.0)
    p = WithDrag(air_drag=0.75)
    coef = coefficients(p, RunParams(), names=layout.COEFFICIENTS + ("AIR_DRAG",))
    assert coef[-1] == 0.75
    assert np.array_equal(coef[:-1], coefficients(ModelParams(), RunParams()))
    with pytest.raises(ValueError, match="AIR_DRAG"):          # declared for the kernel, not in its layout
        coefficients(p, RunParams())
    assert cli.overrides(WithDrag)[("--air-drag",)] == ("model", "air_drag", float, "air drag (m/t0)")
    required, optional, frictions = drive_table.vocabulary(WithDrag)
    assert "air_drag" in optional and "air_drag" in frictions and "air_drag" not in required
    assert calibrated(WithDrag)["air_drag"].metadata["si"] == ("air_drag_kg_s", "friction")
    assert "air_drag" not in drive_table.OPTIONAL           # the shipped vocabulary is the model's


def test_the_declarations_fill_the_kernel_layout_and_the_calibration_vocabulary_exactly():
    """Every coefficient of the kernels' layout is filled by one declaration, and the
    calibration vocabulary made from the declarations is the one calibration files use."""
    import dataclasses

    from reduced2d import drive_table
    from reduced2d.kernels import layout
    from reduced2d.params import kernel_sources
    assert set(kernel_sources()) == set(layout.COEFFICIENTS)
    assert len(layout.COEFFICIENTS) == layout.N_COEF == len(set(layout.COEFFICIENTS))
    assert drive_table.REQUIRED == {"drive_mean": 0.0, "drive_variance": 0.0, "friction": None, "noise_time": None}
    assert set(drive_table.OPTIONAL) == {"perpendicular_variance", "friction_perpendicular",
                                         "torque_variance", "friction_rotational", "heading_jump_rate"}
    assert set(drive_table.FRICTIONS) == {"friction_perpendicular", "friction_rotational"}
    fields = {f.name for f in dataclasses.fields(ModelParams)}
    assert set(drive_table.REQUIRED) | set(drive_table.OPTIONAL) <= fields   # one vocabulary
    assert set(drive_table.V2_NAMES.values()) <= fields

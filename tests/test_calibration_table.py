"""Calibration files (reduced2d.drive_table): validation, interpolation, refusals, the default."""
import json

import pytest

from calibration.units import ReducedUnits
from reduced2d import drive_table
from reduced2d.drive_table import CalibrationError, DriveTable
from reduced2d.params import ModelParams


def table(rows=None, **top):
    rows = rows if rows is not None else [
        {"aspect_ratio": 2.0, "gamma": 2.0, "drive_mean": 0.06, "drive_variance": 0.007, "friction": 1.0,
         "noise_time": 0.6, "perpendicular_variance": 1e-6, "torque_variance": 1e-7},
        {"aspect_ratio": 2.0, "gamma": 4.0, "drive_mean": 0.10, "drive_variance": 0.020, "friction": 0.5,
         "noise_time": 0.6, "perpendicular_variance": 3e-6, "torque_variance": 3e-7},
        {"aspect_ratio": 2.0, "gamma": 3.0, "drive_mean": 0.08, "drive_variance": 0.012, "friction": 0.7,
         "noise_time": 0.6, "perpendicular_variance": 2e-6, "torque_variance": 2e-7}]
    data = {"schema": drive_table.SCHEMA, "schema_version": drive_table.SCHEMA_VERSION,
            "units": {"system": "reduced", **ReducedUnits().to_dict()}, "gammas": rows}
    data.update(top)
    return data


def two_aspects():
    """The table above at aspect ratio 2 and a copy at 4 with every value doubled and a
    rotational friction."""
    rows = table()["gammas"]
    more = [{**r, "aspect_ratio": 4.0, **{k: 2 * r[k] for k in ("drive_mean", "drive_variance", "friction",
                                                                 "perpendicular_variance",
                                                                 "torque_variance")},
             "friction_rotational": 0.4} for r in rows]
    for r in rows:
        r["friction_rotational"] = 0.2
    return table(rows=rows + more)


def test_calibrated_gammas_are_returned_exactly():
    t = DriveTable(table())
    assert t.range == (2.0, 4.0)
    assert t.at(3.0, noise="axial") == {"drive_mean": 0.08, "drive_variance": 0.012,
                                        "friction": 0.7, "noise_time": 0.6}
    assert t.at(3.0) == {"drive_mean": 0.08, "drive_variance": 0.012, "friction": 0.7,
                         "noise_time": 0.6, "perpendicular_variance": 2e-6, "torque_variance": 2e-7}


def test_aspect_ratio_interpolation_and_refusal_outside_the_calibrated_ones():
    t = DriveTable(two_aspects(), "cal.json")
    p = t.at(3.0, 3.0)                       # halfway between aspect ratios 2 and 4
    assert p["drive_mean"] == pytest.approx(1.5 * 0.08)
    assert p["friction"] == pytest.approx(1.5 * 0.7)
    assert p["friction_rotational"] == pytest.approx(0.3)
    assert t.at(2.5, 4.0)["drive_variance"] == pytest.approx(2 * (0.007 + 0.5 * 0.005))
    for a in (1.1, 4.5):
        with pytest.raises(CalibrationError, match=rf"aspect ratio {a:g} is outside the calibrated "
                                                   r"aspect ratios \[2, 4\] of cal.json; pass --extrapolate"):
            t.at(3.0, a)
    assert t.at(3.0, 4.5, extrapolate=True)["drive_mean"] == pytest.approx(2.25 * 0.08)
    assert t.row(3.0, 4.0)["drive_mean"] == pytest.approx(0.16)
    with pytest.raises(CalibrationError, match="aspect ratio 3 is not calibrated"):
        t.row(3.0, 3.0)
    with pytest.raises(CalibrationError, match="noise must be one of all, axial"):
        t.at(3.0, noise="torque")


def version_2(data: dict) -> dict:
    """``data`` as version 2 wrote it: the calibrated parameters under their version-2 names."""
    old = {v: k for k, v in drive_table.V2_NAMES.items()}
    rows = [{(old[k[:-4]] + "_err" if k.endswith("_err") and k[:-4] in old else old.get(k, k)): v
             for k, v in r.items()} for r in data["gammas"]]
    return dict(data, schema_version=2, gammas=rows)


def test_a_version_2_file_is_read_under_the_model_names():
    """Version 2 named the drive F, V, gamma_friction, tau_noise, perpendicular_friction and
    rotational_friction; read, it is the table of version 3, row for row, with its errors and
    SI values, its fitted and fixed parameters and its fit settings renamed."""
    v3 = two_aspects()
    v3["gammas"][0].update(drive_mean_err=0.01, friction_err=0.1, at_bound=["friction_rotational"],
                           si={"drive_mean_N": 1e-4, "drive_mean_N_err": 1e-5, "noise_time_s": 0.013})
    v3.update(fitted=["drive_mean", "drive_variance", "friction"], fixed={"noise_time": 0.6},
              settings={"free": ["drive_mean", "drive_variance", "friction"], "friction": 5.0, "noise_time": 0.6})
    v2 = version_2(v3)
    v2["gammas"][0].update(at_bound=["rotational_friction"],
                           si={"F_N": 1e-4, "F_N_err": 1e-5, "tau_noise_s": 0.013})
    v2.update(fitted=["F", "V", "gamma_friction"], fixed={"tau_noise": 0.6},
              settings={"free": ["F", "V", "gamma_friction"], "gamma_friction": 5.0, "tau_noise": 0.6})
    assert "F" in v2["gammas"][0] and "friction_rotational" not in v2["gammas"][0]
    assert drive_table.migrate(v2) == v3
    old, new = DriveTable(v2), DriveTable(v3)
    for a in (2.0, 3.0, 4.0):
        assert old.at(3.0, a) == new.at(3.0, a)
    with pytest.raises(CalibrationError, match="drive_mean at Gamma=2.0"):
        DriveTable(dict(v2, gammas=[{k: v for k, v in v2["gammas"][0].items() if k != "F"}]))


def test_a_version_1_file_is_read_as_the_table_of_its_rod():
    v1 = version_2(table())
    v1["schema_version"] = 1
    for r in v1["gammas"]:
        r.pop("aspect_ratio")
    v1["provenance"] = {"sweep": {"rod": {"length_m": 0.0143, "diameter_m": 0.00476}}}
    t = DriveTable(v1)
    assert list(t.aspect_ratios) == [3.0]
    assert t.at(3.0, 3.0)["drive_mean"] == 0.08
    with pytest.raises(CalibrationError, match="outside the calibrated aspect ratios"):
        t.at(3.0, 2.0)


def test_linear_interpolation_between_rows_and_optional_terms():
    t = DriveTable(table())
    p = t.at(2.25)
    assert p["drive_mean"] == pytest.approx(0.065)
    assert p["drive_variance"] == pytest.approx(0.007 + 0.25 * 0.005)
    assert p["friction"] == pytest.approx(0.925)
    assert p["perpendicular_variance"] == pytest.approx(1.25e-6)
    assert p["torque_variance"] == pytest.approx(1.25e-7)
    ModelParams(**p)                     # usable as they are


@pytest.mark.parametrize("g", [1.5, 4.01, 6.0])
def test_outside_the_range_is_refused_unless_extrapolate(g):
    t = DriveTable(table(), "cal.json")
    with pytest.raises(CalibrationError, match=r"outside the calibrated range \[2, 4\] of cal.json "
                                               r"at aspect ratio 2; pass --extrapolate"):
        t.at(g)
    p = t.at(g, extrapolate=True)
    if g == 6.0:
        assert p["drive_mean"] == pytest.approx(0.14)       # the line through Gamma = 3 and 4
        assert p["friction"] == pytest.approx(0.1)
    assert p["drive_mean"] >= 0 and p["drive_variance"] >= 0 and p["friction"] > 0


def test_extrapolation_never_gives_a_negative_or_zero_friction():
    p = DriveTable(table()).at(9.0, extrapolate=True)
    assert p["friction"] > 0 and p["drive_mean"] >= 0


def test_a_gamma_not_in_the_file():
    with pytest.raises(CalibrationError, match=r"gamma=2.5 is not in cal.json at aspect ratio 2 "
                                               r"\(calibrated: 2, 3, 4\)"):
        DriveTable(table(), "cal.json").row(2.5)


@pytest.mark.parametrize("mutate,match", [
    (lambda d: d.update(gammas=[]), "the table is empty"),
    (lambda d: d.update(schema="polarrods.bouncing3d"), "is not a calibration file"),
    (lambda d: d.update(schema_version=4), "schema_version must be 3"),
    (lambda d: d["gammas"][0].pop("aspect_ratio"), "needs a numeric 'aspect_ratio'"),
    (lambda d: d["units"].update(time_s=0.03), "time_s=0.03 is inconsistent"),
    (lambda d: d["units"].update(system="SI"), "system 'reduced'"),
    (lambda d: d["gammas"][0].update(drive_variance=-1.0), "drive_variance at Gamma=2.0 must be a number >= 0"),
    (lambda d: d["gammas"][0].update(friction=0.0), "friction at Gamma=2.0 must be a number > 0"),
    (lambda d: d["gammas"][0].pop("drive_mean"), "drive_mean at Gamma=2.0"),
    (lambda d: d["gammas"][1].update(gamma=2.0), r"an \(aspect ratio, Gamma\) appears twice"),
])
def test_bad_files_are_refused_with_one_line(mutate, match):
    d = table()
    mutate(d)
    with pytest.raises(CalibrationError, match=match) as e:
        drive_table.validate(d, "x.json")
    assert "\n" not in str(e.value)


def test_read_refuses_empty_foreign_and_missing_files(tmp_path):
    empty = tmp_path / "empty.json"
    empty.write_text("")
    with pytest.raises(CalibrationError, match="not JSON"):
        drive_table.read(empty)
    foreign = tmp_path / "sweep.h5"
    foreign.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(range(256)))
    with pytest.raises(CalibrationError, match="is not a calibration file"):
        drive_table.read(foreign)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"h5md": {}}))
    with pytest.raises(CalibrationError, match="is not a calibration file"):
        drive_table.read(other)
    with pytest.raises(CalibrationError, match="does not exist"):
        drive_table.read(tmp_path / "nope.json")


def test_write_round_trip_and_no_overwrite(tmp_path):
    p = tmp_path / "c.json"
    drive_table.write(p, table())
    assert drive_table.read(p) == table()
    with pytest.raises(FileExistsError, match="--overwrite"):
        drive_table.write(p, table())
    drive_table.write(p, table(rows=table()["gammas"][:1]), overwrite=True)
    assert len(drive_table.read(p)["gammas"]) == 1
    with pytest.raises(CalibrationError):
        drive_table.write(tmp_path / "bad.json", table(rows=[]))
    assert not (tmp_path / "bad.json").exists()


def test_the_shipped_default_covers_five_aspect_ratios_and_gamma_2_to_4_with_its_provenance():
    data = drive_table.read()
    t = DriveTable(data)
    assert list(t.aspect_ratios) == [1.1, 1.5, 2.0, 3.0, 4.0]
    assert t.range[0] <= 2.0 and t.range[1] >= 4.0
    for a in t.aspect_ratios:
        for g in (2.0, 3.0, 4.0):
            r = t.row(g, a)
            for k in ("drive_mean", "drive_variance", "friction", "rotational_diffusion"):
                assert r[k + "_err"] is not None and 0 < r[k + "_err"] < r[k], (a, g, k)
            for k in ("friction_perpendicular", "torque_variance", "friction_rotational"):
                assert r[k] > 0, (a, g, k)
            assert r["perpendicular_variance"] >= 0 and r["friction_perpendicular_err"] is not None
            assert len(r["misfit"]) == len(data["taus_s"])
            # linear density fixed; the paper's rod (A_r = 2 nominal) is l/d = 1.996
            assert r["units"]["mass_kg"] == pytest.approx(2.2e-4 * a * 4.76 / 9.5, rel=3e-3)
    prov = data["provenance"]["by_aspect_ratio"]
    assert set(prov) == {"1.1", "1.5", "2", "3", "4"}
    for p in prov.values():
        assert p["command"].startswith("rods-calibrate run")
        assert p["sweep"]["seeds"] and p["sweep"]["duration_s"] > 0 and p["versions"]["polarrods"]
    assert set(data["fitted"]) >= {"drive_mean", "drive_variance"} and "noise_time" in data["fixed"]
    # 75 rows, each with the 3D quantiles of three channels at three tau for the closure
    assert drive_table.DEFAULT_PATH.stat().st_size < 1_000_000
    ModelParams(**t.at(2.0))


def test_every_shipped_point_runs_at_the_default_time_step():
    """Each calibrated (aspect ratio, Gamma), every channel, passes the 2D model's checks
    (a rotational friction at its bound once failed the viscous-rate limit of dt = 2e-3)."""
    from reduced2d.params import RunParams, check_time_step
    t = DriveTable(drive_table.read())
    for r in t.rows:
        model = ModelParams(aspect_ratio=r["aspect_ratio"], **t.at(r["gamma"], r["aspect_ratio"]))
        check_time_step(model, RunParams())

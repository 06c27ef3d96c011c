"""GSD export: frames read back equal the H5MD frames; freud and OVITO read them."""

import numpy as np
import pytest

from helpers import command
from reduced2d import trajectory
from reduced2d.analysis import NearestNeighbourOrder
from reduced2d.export import heading_from_quaternions, orientation_quaternions, rod_shape

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("export")

gsd_hoomd = pytest.importorskip("gsd.hoomd")


def _cli(*args):
    return command("reduced2d", *args)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A dense run (area fraction 0.5) of 200 rods, 9 frames."""
    path = tmp_path_factory.mktemp("export") / "run.h5"
    done = _cli("run", "--area-fraction", "0.5", "--radius", "14", "--aspect", "3", "--F", "0.5",
                "--V", "0.3", "--t-end", "8", "--output-interval", "1", "--seed", "3",
                "--threads", "1", "--no-progress", "--no-figures", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_quaternions_invert():
    theta = np.linspace(-np.pi + 1e-9, np.pi, 13)
    q = orientation_quaternions(theta)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(heading_from_quaternions(q), theta)
    # the quaternion turns the x axis onto (cos theta, sin theta)
    w, z = q[:, 0], q[:, 3]
    assert np.allclose(np.column_stack([w * w - z * z, 2 * w * z]),
                       np.column_stack([np.cos(theta), np.sin(theta)]))


def test_shape_is_a_spherocylinder_of_the_rod():
    shape = rod_shape(3.0)
    xs = [v[0] for v in shape["vertices"]]
    assert max(xs) - min(xs) + 2 * shape["rounding_radius"] == pytest.approx(3.0)
    assert len(shape["vertices"]) >= 3              # OVITO refuses fewer


def test_gsd_frames_equal_the_h5md_frames(run, tmp_path):
    out = tmp_path / "run.gsd"
    done = _cli("export", str(run), str(out), "--every", "2", "--json")
    assert done.returncode == 0, done.stderr
    data = trajectory.read(run)
    keep = np.arange(0, len(data["step"]), 2)
    with gsd_hoomd.open(str(out), "r") as g:
        assert len(g) == len(keep)
        for frame, k in zip(g, keep):
            assert frame.configuration.dimensions == 2
            assert frame.configuration.step == data["step"][k]
            assert frame.particles.N == data["position"].shape[1]
            f32 = np.float32
            assert np.array_equal(frame.particles.position[:, :2], data["position"][k].astype(f32))
            assert np.all(frame.particles.position[:, 2] == 0)
            assert np.array_equal(frame.particles.velocity[:, :2], data["velocity"][k].astype(f32))
            heading = heading_from_quaternions(frame.particles.orientation.astype(float))
            assert np.allclose(np.angle(np.exp(1j * (heading - data["angle"][k]))), 0, atol=1e-6)
            assert np.array_equal(frame.log["particles/angular_velocity"],
                                  data["angular_velocity"][k].astype(f32))
            box = frame.configuration.box
            assert np.all(np.abs(frame.particles.position[:, :2]) < box[0] / 2)


def test_export_refuses_to_overwrite_and_bad_every(run, tmp_path):
    out = tmp_path / "x.gsd"
    out.write_text("keep")
    done = _cli("export", str(run), str(out))
    assert done.returncode == 2 and "exists" in done.stderr and out.read_text() == "keep"
    bad = _cli("export", str(run), str(tmp_path / "y.gsd"), "--every", "0")
    assert bad.returncode == 2 and "--every" in bad.stderr
    assert not (tmp_path / "y.gsd").exists()
    missing = _cli("export", str(run), str(tmp_path / "no" / "y.gsd"))
    assert missing.returncode == 2 and "does not exist" in missing.stderr


def test_freud_nearest_neighbour_order_agrees_with_ours(run, tmp_path):
    freud = pytest.importorskip("freud")
    out = tmp_path / "run.gsd"
    assert _cli("export", str(run), str(out)).returncode == 0
    data = trajectory.read(run)
    with gsd_hoomd.open(str(out), "r") as g:
        for k in (0, len(g) - 1):
            frame = g[k]
            box = freud.box.Box.from_box(frame.configuration.box, dimensions=2)
            points = frame.particles.position
            nlist = freud.locality.AABBQuery(box, points).query(
                points, {"num_neighbors": 1, "exclude_ii": True}).toNeighborList()
            heading = heading_from_quaternions(frame.particles.orientation.astype(float))
            q_freud = np.mean(np.cos(2 * (heading[nlist.query_point_indices]
                                          - heading[nlist.point_indices])))
            ours = NearestNeighbourOrder().compute(data["position"][k], data["angle"][k]).Q
            assert len(nlist) == frame.particles.N
            assert q_freud == pytest.approx(ours, abs=1e-5)


def test_ovito_reads_the_gsd(run, tmp_path):
    ovito_io = pytest.importorskip("ovito.io")
    out = tmp_path / "run.gsd"
    assert _cli("export", str(run), str(out)).returncode == 0
    data = trajectory.read(run)
    pipeline = ovito_io.import_file(str(out))
    assert pipeline.source.num_frames == len(data["step"])
    last = pipeline.compute(len(data["step"]) - 1)
    assert last.particles.count == data["position"].shape[1]
    assert last.cell.is2D
    assert np.allclose(np.asarray(last.particles.positions)[:, :2], data["position"][-1], atol=1e-5)


def test_h5md_file_opens_in_pyh5md(run):
    pyh5md = pytest.importorskip("pyh5md")
    data = trajectory.read(run)
    with pyh5md.File(str(run), "r") as f:
        rods = f.particles_group("rods")
        position = pyh5md.element(rods, "position")
        assert np.array_equal(position.value[()], data["position"])
        assert np.array_equal(position.time[()], data["time"])
        angle = pyh5md.element(rods, "angle")
        assert np.array_equal(angle.value[()], data["angle"])
        assert f["h5md"].attrs["version"].tolist() == [1, 1]

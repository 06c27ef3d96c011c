"""reduced2d.figures: capsule geometry, the paper's figures, and write_figures on a real run."""

import numpy as np
import pytest
from PIL import Image

from helpers import command
from reduced2d import figures
from reduced2d.analysis import rod_area
from reduced2d.params import ParameterError

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("figures")

MODEL = {"n_rods": 3, "radius": 10.0, "aspect_ratio": 2.0, "drive_mean": 0.25, "drive_variance": 0.16}


def shoelace(polygons):
    """Signed areas (N,) of polygons (N, M, 2); positive when counter-clockwise."""
    x, y = polygons[..., 0], polygons[..., 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)


def inscribed_area(aspect_ratio, cap_points):
    """Area of the capsule polygon: the core plus two half-polygons inscribed in the caps."""
    return (aspect_ratio - 1.0) + (cap_points - 1) * 0.25 * np.sin(np.pi / (cap_points - 1))


@pytest.fixture
def random_rods():
    rng = np.random.default_rng(1)
    return rng.uniform(-20, 20, (50, 2)), rng.uniform(-np.pi, np.pi, 50)


@pytest.mark.parametrize("aspect", [1.1, 2.0, 4.5])
def test_capsule_area_and_extent(random_rods, aspect):
    pos, theta = random_rods
    bodies, heavy = figures.rod_polygons(pos, theta, aspect)
    area = shoelace(bodies)
    assert np.allclose(area, inscribed_area(aspect, figures.CAP_POINTS), rtol=1e-12)
    assert np.all((area < rod_area(aspect)) & (area > 0.988 * rod_area(aspect)))
    u = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    n = np.stack([-u[:, 1], u[:, 0]], axis=1)
    rel = bodies - pos[:, None, :]
    along, across = np.einsum("nmk,nk->nm", rel, u), np.einsum("nmk,nk->nm", rel, n)
    assert np.allclose(along.max(axis=1), aspect / 2)
    assert np.allclose(along.min(axis=1), -aspect / 2)
    assert np.allclose(np.abs(across).max(axis=1), 0.5)


@pytest.mark.parametrize("aspect", [1.1, 2.0, 4.5])
def test_dark_half_is_the_heavy_end(random_rods, aspect):
    pos, theta = random_rods
    bodies, heavy = figures.rod_polygons(pos, theta, aspect)
    assert np.allclose(shoelace(heavy), 0.5 * shoelace(bodies))
    u = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    along = np.einsum("nmk,nk->nm", heavy - pos[:, None, :], u)
    assert np.all(along <= 1e-12)
    assert np.allclose(along.min(axis=1), -aspect / 2)


def test_snapshot_draws_one_collection_per_colour():
    pos = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]])
    theta = np.array([0.0, np.pi / 2, np.pi])
    fig = figures.snapshot_figure(pos, theta, 10.0, 2.0, figures.run_title(MODEL, (5.0, 5.0)))
    ax = fig.axes[0]
    bodies, heavy = ax.collections
    assert len(bodies.get_paths()) == len(heavy.get_paths()) == 3
    # the rod at the origin points along +x, so its dark half lies at x <= 0
    assert heavy.get_paths()[0].vertices[:, 0].max() <= 1e-12
    assert "N = 3" in ax.get_title().replace("$", "") and "t_0" in ax.get_title()


def test_number_fluctuation_guides_have_the_reference_slopes():
    n = np.geomspace(1, 100, 8)
    fig = figures.number_fluctuations_figure(n, 0.8 * n ** 0.6, 0.6, np.log(0.8), 0.01)
    ax = fig.axes[0]
    assert ax.get_xscale() == ax.get_yscale() == "log"
    slopes = {}
    for line in ax.get_lines():
        x, y = line.get_data()
        if len(x) > 10:
            slopes[line.get_label()] = np.polyfit(np.log(x), np.log(y), 1)[0]
    assert slopes.pop(r"$n^{1/2}$") == pytest.approx(0.5)
    assert slopes.pop(r"$n^{7/12}$") == pytest.approx(7 / 12)
    assert list(slopes.values()) == [pytest.approx(0.6)]


def test_velocity_field_figure_shows_a_vortex():
    centres = np.arange(-4.5, 5.0, 1.0)
    x, y = np.meshgrid(centres, centres, indexing="ij")
    velocity = np.stack([-y, x], axis=-1)
    vorticity = np.full(x.shape, 2.0)
    fig = figures.velocity_field_figure(centres, velocity, vorticity, 5.0, 1.0)
    ax = fig.axes[0]
    quiver = next(c for c in ax.collections if hasattr(c, "U"))
    assert np.allclose(quiver.U.reshape(x.shape), -y) and np.allclose(quiver.V.reshape(x.shape), x)
    assert any("vorticity" in a.get_ylabel() for a in fig.axes[1:])


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "small.h5"
    done = command("reduced2d", "run", "--n", "60", "--radius", "8", "--t-end", "12", "--output-interval",
                   "0.5", "--seed", "2", "--threads", "1", "--out", str(path), "--no-progress")
    assert done.returncode == 0, done.stderr
    return path


def test_write_figures_writes_every_png(small_run, tmp_path):
    out = tmp_path / "figs"
    written = figures.write_figures(small_run, out, tau=2.0, dpi=60)
    assert written == [str(out / f"small_{name}.png") for name in figures.FIGURE_NAMES]
    for path in written:
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size[0] > 150 and im.size[1] > 150
            assert len(np.unique(np.asarray(im.convert("L")))) > 5   # not blank
    with pytest.raises(FileExistsError, match="exists"):
        figures.write_figures(small_run, out)
    assert len(figures.write_figures(small_run, out, from_time=9.0, overwrite=True, dpi=40)) == 5


def test_write_figures_rejects_a_bad_window(small_run, tmp_path):
    with pytest.raises(ParameterError, match="tau"):
        figures.write_figures(small_run, tmp_path, tau=100.0)
    with pytest.raises(ParameterError, match="from_time"):
        figures.write_figures(small_run, tmp_path, from_time=50.0)
    assert not list(tmp_path.iterdir())

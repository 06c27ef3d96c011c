"""rho(r/R) and the wall-aggregation number (paper Fig. 2c,d) on configurations with known answers."""
import numpy as np
import pytest

from reduced2d.analysis import RadialDensity, WallAggregation, rod_area
from reduced2d.analysis.density import annulus_areas, rod_sample_points


def uniform_rods(rng, n, frames, disk_radius):
    r = disk_radius * np.sqrt(rng.random((frames, n)))
    phi = rng.uniform(0, 2 * np.pi, (frames, n))
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1), rng.uniform(-np.pi, np.pi, (frames, n))


def point_segment_distance(points, a, b):
    ab = b - a
    t = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0) if ab @ ab > 0 else np.zeros(len(points))
    return np.hypot(*(points - a - t[:, None] * ab).T)


@pytest.mark.parametrize("aspect_ratio", [1.0, 1.1, 2.0, 5.0])
def test_sample_points_cover_the_exact_rod_area(aspect_ratio):
    pts, weight = rod_sample_points(aspect_ratio, 0.05)
    assert weight * len(pts) == pytest.approx(rod_area(aspect_ratio))
    assert rod_area(aspect_ratio) == pytest.approx(aspect_ratio - 1 + np.pi / 4)
    # the sampled shape's second moment along the axis matches the spherocylinder's:
    # rectangle 2h x 1 plus two half-disks of radius 1/2 centred at +-h
    h = (aspect_ratio - 1) / 2
    exact = 2 * h ** 3 / 3 + np.pi * h ** 2 / 4 + h / 3 + np.pi / 64
    assert np.sum(pts[:, 0] ** 2) * weight == pytest.approx(exact, rel=0.01)


def test_rod_at_centre_fills_the_inner_disk():
    """A rod centred on the origin contains the disk r < 1/2: area fraction exactly 1 there."""
    pos, theta = np.zeros((1, 1, 2)), np.array([[0.7]])
    radius = 10.0
    prof = RadialDensity(edges=[0.0, 0.05, 1.0], resolution=0.02).compute(pos, theta, radius, 3.0)
    assert prof.rho[0] == pytest.approx(1.0, rel=0.02)
    outer_area = np.pi * (radius ** 2 - 0.5 ** 2)
    assert prof.rho[1] == pytest.approx((rod_area(3.0) - np.pi / 4) / outer_area, rel=0.02)
    # the centre projection puts the whole rod in the first annulus instead
    centre = RadialDensity(edges=[0.0, 0.05, 1.0], method="centre").compute(pos, None, radius, 3.0)
    assert centre.rho[0] == pytest.approx(rod_area(3.0) / (np.pi * 0.25))
    assert centre.rho[1] == 0.0


def test_exact_area_matches_brute_force_grid_over_the_plane():
    """Fast per-rod sampling against a fine grid over the whole plane testing each point against each rod."""
    rng = np.random.default_rng(1)
    aspect_ratio, radius = 2.5, 6.0
    h = (aspect_ratio - 1) / 2
    # non-overlapping rods: one per well-separated site
    sites = np.array([[x, y] for x in (-3.5, 0.0, 3.5) for y in (-3.5, 0.0, 3.5)])
    pos = sites + rng.uniform(-0.2, 0.2, sites.shape)
    theta = rng.uniform(-np.pi, np.pi, len(pos))
    edges = np.array([0.0, 1.3, 2.9, 4.1, 5.2, 6.0])
    fast = annulus_areas(pos[None], theta[None], edges, aspect_ratio, resolution=0.05)
    step = 0.02
    g = np.arange(-radius - 1, radius + 1, step) + step / 2
    gx, gy = np.meshgrid(g, g)
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    covered = np.zeros(len(grid), dtype=bool)
    for c, t in zip(pos, theta):
        u = np.array([np.cos(t), np.sin(t)])
        covered |= point_segment_distance(grid, c - h * u, c + h * u) <= 0.5
    naive = np.histogram(np.hypot(*grid[covered].T), bins=edges)[0] * step ** 2
    np.testing.assert_allclose(fast, naive, rtol=0.02, atol=0.02)


@pytest.mark.parametrize("method", ["exact", "centre"])
def test_uniform_random_rods_give_flat_profile_at_the_mean_area_fraction(method):
    rng = np.random.default_rng(2)
    radius, aspect_ratio, n, frames = 20.0, 2.0, 2000, 10
    # exact: centres spread beyond R so that every point r < R is covered like the bulk
    disk = radius + aspect_ratio if method == "exact" else radius
    pos, theta = uniform_rods(rng, n, frames, disk)
    expected = n * rod_area(aspect_ratio) / (np.pi * disk ** 2)
    prof = RadialDensity(edges=np.linspace(0, 1, 11), method=method).compute(pos, theta, radius, aspect_ratio)
    rods_per_annulus = n * frames * np.diff(prof.edges ** 2) * radius ** 2 / disk ** 2
    np.testing.assert_array_less(np.abs(prof.rho - expected), 5 * expected / np.sqrt(rods_per_annulus))
    assert np.mean(prof.rho) == pytest.approx(expected, rel=0.03)
    np.testing.assert_allclose(prof.centres, np.linspace(0.05, 0.95, 10))


def test_square_lattice_gives_flat_profile():
    """Aligned rods on a square lattice, randomly shifted from frame to frame."""
    rng = np.random.default_rng(4)
    spacing, aspect_ratio, radius = 2.0, 1.5, 15.0
    g = np.arange(-radius - 4, radius + 4, spacing)
    gx, gy = np.meshgrid(g, g)
    lattice = np.column_stack([gx.ravel(), gy.ravel()])
    pos = lattice + rng.uniform(0, spacing, (20, 1, 2))
    theta = np.zeros(pos.shape[:2])
    prof = RadialDensity(edges=np.linspace(0.0, 1.0, 6)).compute(pos, theta, radius, aspect_ratio)
    np.testing.assert_allclose(prof.rho, rod_area(aspect_ratio) / spacing ** 2, rtol=0.03)


def test_uniform_rods_give_aggregation_near_one_and_wall_rods_a_large_one():
    rng = np.random.default_rng(3)
    radius, aspect_ratio = 20.0, 2.0
    pos, theta = uniform_rods(rng, 2000, 10, radius + aspect_ratio)
    uniform = WallAggregation().compute(pos, theta, radius, aspect_ratio)
    assert uniform.ratio == pytest.approx(1.0, abs=0.1)
    assert uniform.rho_wall == pytest.approx(uniform.rho_centre, rel=0.1)
    # 100 rods tangent to the wall, 5 in the centre region
    phi = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    wall = (radius - 0.6) * np.column_stack([np.cos(phi), np.sin(phi)])
    inner = rng.uniform(-5, 5, (5, 2))
    pos = np.concatenate([wall, inner])
    theta = np.concatenate([phi + np.pi / 2, rng.uniform(-np.pi, np.pi, 5)])
    agg = WallAggregation().compute(pos, theta, radius, aspect_ratio)
    expected_wall = 100 * rod_area(aspect_ratio) / (np.pi * (radius ** 2 - (radius - aspect_ratio) ** 2))
    assert agg.rho_wall == pytest.approx(expected_wall, rel=0.02)
    assert agg.rho_centre == pytest.approx(5 * rod_area(aspect_ratio) / (np.pi * (radius / 2) ** 2), rel=0.02)
    assert agg.ratio > 20
    empty_centre = WallAggregation().compute(wall, phi + np.pi / 2, radius, aspect_ratio)
    assert empty_centre.ratio == np.inf


def test_inputs_are_checked():
    pos, theta = np.zeros((3, 4, 2)), np.zeros((3, 4))
    with pytest.raises(ValueError, match="positions"):
        RadialDensity().compute(np.zeros((3, 4, 3)), theta, 10.0, 2.0)
    with pytest.raises(ValueError, match="theta"):
        RadialDensity().compute(pos, np.zeros((3, 5)), 10.0, 2.0)
    with pytest.raises(ValueError, match="theta is required"):
        RadialDensity().compute(pos, None, 10.0, 2.0)
    with pytest.raises(ValueError, match="radius"):
        RadialDensity().compute(pos, theta, -1.0, 2.0)
    with pytest.raises(ValueError, match="aspect_ratio"):
        RadialDensity().compute(pos, theta, 10.0, 0.5)
    with pytest.raises(ValueError, match="method"):
        RadialDensity(method="middle")
    with pytest.raises(ValueError, match="edges"):
        RadialDensity(edges=[0.5, 0.2])
    with pytest.raises(ValueError, match="wall_width"):
        WallAggregation(wall_width=8.0).compute(pos, theta, 10.0, 2.0)
    with pytest.raises(RuntimeError, match="compute"):
        RadialDensity().rho


def test_an_off_centre_container_reads_as_the_same_rods_about_the_origin():
    from reduced2d.analysis import WallFraction
    rng = np.random.default_rng(21)
    radius, aspect_ratio, shift = 15.0, 3.0, np.array([40.0, -7.0])
    pos, theta = uniform_rods(rng, 300, 4, radius + aspect_ratio)
    for make in (lambda: RadialDensity(), lambda: RadialDensity(method="centre")):
        np.testing.assert_allclose(make().compute(pos + shift, theta, radius, aspect_ratio, center=shift).rho,
                                   make().compute(pos, theta, radius, aspect_ratio).rho, atol=1e-12)
    agg = WallAggregation(wall_width=2.0, inner=0.4).compute(pos + shift, theta, radius, aspect_ratio,
                                                             center=shift)
    ref = WallAggregation(wall_width=2.0, inner=0.4).compute(pos, theta, radius, aspect_ratio)
    assert (agg.rho_wall, agg.rho_centre) == pytest.approx((ref.rho_wall, ref.rho_centre), abs=1e-12)
    wf = WallFraction(band=1.5).compute(pos + shift, theta, radius, aspect_ratio, center=shift)
    np.testing.assert_array_equal(wf.at_wall, WallFraction(band=1.5).compute(pos, theta, radius, aspect_ratio).at_wall)
    assert 0.05 < wf.fraction < 0.95


def test_block_ratios_are_the_ratios_of_each_block_alone():
    rng = np.random.default_rng(22)
    pos, theta = uniform_rods(rng, 400, 6, 22.0)
    pos[:3] *= 0.7                                           # the first block gathers in the middle
    blocks = [np.arange(0, 3), np.arange(3, 6)]
    agg = WallAggregation(wall_width=3.0).compute(pos, theta, 20.0, 2.0, blocks=blocks)
    alone = [WallAggregation(wall_width=3.0).compute(pos[b], theta[b], 20.0, 2.0).ratio for b in blocks]
    np.testing.assert_allclose(agg.block_ratios, alone, rtol=1e-12)
    assert alone[0] < 0.8 * alone[1]
    assert agg.ratio == pytest.approx(WallAggregation(wall_width=3.0).compute(pos, theta, 20.0, 2.0).ratio)
    assert WallAggregation().compute(pos, theta, 20.0, 2.0).block_ratios is None


def test_a_wall_band_meeting_the_inner_disk_leaves_no_middle_annulus():
    rng = np.random.default_rng(23)
    pos, theta = uniform_rods(rng, 200, 2, 12.0)
    agg = WallAggregation(wall_width=5.0, inner=0.5).compute(pos, theta, 10.0, 2.0)   # r_in = r_wall = 5
    disk = annulus_areas(pos, theta, np.array([0.0, 5.0, 10.0]), 2.0)
    assert agg.rho_centre == pytest.approx(disk[0] / (2 * np.pi * 25.0))
    assert agg.rho_wall == pytest.approx(disk[1] / (2 * np.pi * 75.0))
    for name, kwargs in (("inner", {"inner": 0.0}), ("resolution", {"resolution": -1.0}),
                         ("wall_width", {"wall_width": 0.0}), ("method", {"method": "middle"})):
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            WallAggregation(**kwargs)

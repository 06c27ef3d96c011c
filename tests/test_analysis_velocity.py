"""Box-averaged velocity field, vorticity and enstrophy (paper Fig. 4a-c)."""
import numpy as np
import pytest

from reduced2d.analysis import BoxVelocityField, displacement_velocities
from reduced2d.analysis.velocity import box_index, box_means


def box_lattice(half_side=10.0, spacing=0.5):
    """Square lattice symmetric inside every 2 x 2 box of the grid around the origin."""
    g = np.arange(-half_side, half_side, spacing) + spacing / 2
    gx, gy = np.meshgrid(g, g, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel()])[None]


def test_displacement_velocities_of_uniform_motion():
    rng = np.random.default_rng(0)
    r0, v = rng.uniform(-5, 5, (7, 2)), rng.normal(size=(7, 2))
    t = 0.1 * np.arange(12)
    pos = r0 + t[:, None, None] * v
    theta = np.linspace(0, 1, 12)[:, None] + np.zeros(7)
    disp = displacement_velocities(pos, lag=4, frame_interval=0.1, theta=theta)
    assert disp.velocities.shape == (8, 7, 2)
    np.testing.assert_allclose(disp.velocities, np.broadcast_to(v, (8, 7, 2)), atol=1e-12)
    np.testing.assert_allclose(disp.positions, 0.5 * (pos[:-4] + pos[4:]))
    np.testing.assert_allclose(disp.theta, 0.5 * (theta[:-4] + theta[4:]), atol=1e-12)
    assert displacement_velocities(pos, lag=1).theta is None
    with pytest.raises(ValueError, match="lag"):
        displacement_velocities(pos, lag=12)
    with pytest.raises(ValueError, match="frame_interval"):
        displacement_velocities(pos, lag=1, frame_interval=0.0)


def test_midpoint_angle_wraps_through_pi():
    pos = np.zeros((2, 1, 2))
    disp = displacement_velocities(pos, 1, theta=np.array([[np.pi - 0.1], [-np.pi + 0.1]]))
    assert abs(abs(disp.theta[0, 0]) - np.pi) < 1e-12


def test_box_means_match_a_loop_over_boxes():
    rng = np.random.default_rng(1)
    box, n_boxes, center = 2.0, 6, np.array([0.5, -0.3])
    pos = rng.uniform(-7, 7, (3, 80, 2))
    vel = rng.normal(size=(3, 80, 2))
    mean, counts = box_means(pos, vel, box, n_boxes, center)
    lo = center - n_boxes * box / 2
    for f in range(3):
        for i in range(n_boxes):
            for j in range(n_boxes):
                inside = ((pos[f, :, 0] >= lo[0] + i * box) & (pos[f, :, 0] < lo[0] + (i + 1) * box)
                          & (pos[f, :, 1] >= lo[1] + j * box) & (pos[f, :, 1] < lo[1] + (j + 1) * box))
                assert counts[f, i, j] == inside.sum()
                if inside.any():
                    np.testing.assert_allclose(mean[f, i, j], vel[f, inside].mean(axis=0))
                else:
                    assert np.all(np.isnan(mean[f, i, j]))
    # the boxes found once serve other values (any number of columns) with the same bits
    index = box_index(pos - center, box, n_boxes)
    again, counts_again = box_means(pos, vel, box, n_boxes, center, index)
    speed = box_means(pos, np.linalg.norm(vel, axis=-1, keepdims=True), box, n_boxes, center, index)[0]
    assert np.array_equal(again, mean, equal_nan=True) and np.array_equal(counts_again, counts)
    assert speed.shape == (3, n_boxes, n_boxes, 1)
    assert np.array_equal(speed[..., 0], box_means(pos, np.linalg.norm(vel, axis=-1, keepdims=True).repeat(2, axis=-1),
                                                   box, n_boxes, center)[0][..., 1], equal_nan=True)


def test_solid_body_rotation_has_vorticity_two_omega():
    omega = 0.37
    pos = box_lattice()
    vel = omega * np.stack([-pos[..., 1], pos[..., 0]], axis=-1)
    field = BoxVelocityField(box=2.0).compute(pos, vel, radius=10.0)
    assert field.velocity.shape == (1, 10, 10, 2)
    np.testing.assert_allclose(field.centres, np.arange(-9.0, 10.0, 2.0))
    interior = field.vorticity[:, 1:-1, 1:-1]
    np.testing.assert_allclose(interior, 2 * omega, rtol=1e-12)
    assert np.all(np.isnan(field.vorticity[:, 0])) and np.all(np.isnan(field.vorticity[:, :, -1]))
    assert field.enstrophy == pytest.approx(2 * omega ** 2)
    # box velocity is the flow at the box centre
    x, y = np.meshgrid(field.centres, field.centres, indexing="ij")
    np.testing.assert_allclose(field.velocity[0, ..., 0], -omega * y, atol=1e-12)
    np.testing.assert_allclose(field.velocity[0, ..., 1], omega * x, atol=1e-12)


def test_solid_body_rotation_of_random_rods_in_a_disk():
    rng = np.random.default_rng(2)
    omega, radius = -0.2, 15.0
    r, phi = radius * np.sqrt(rng.random((4, 6000))), rng.uniform(0, 2 * np.pi, (4, 6000))
    pos = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1) + [3.0, 1.0]
    vel = omega * np.stack([-(pos[..., 1] - 1.0), pos[..., 0] - 3.0], axis=-1)
    field = BoxVelocityField().compute(pos, vel, radius, center=(3.0, 1.0))
    assert np.nanmean(field.vorticity) == pytest.approx(2 * omega, rel=0.02)


def test_shear_flow_sign_and_uniform_flow_without_vorticity():
    pos = box_lattice()
    shear = np.stack([0.5 * pos[..., 1], np.zeros_like(pos[..., 0])], axis=-1)
    np.testing.assert_allclose(BoxVelocityField().compute(pos, shear, 10.0).vorticity[:, 1:-1, 1:-1], -0.5)
    uniform = np.broadcast_to([1.0, -2.0], pos.shape)
    field = BoxVelocityField().compute(pos, uniform, 10.0)
    assert field.enstrophy == pytest.approx(0.0, abs=1e-20)


def test_sparse_boxes_are_nan_and_orientation_is_the_vector_mean():
    pos = np.array([[[0.5, 0.5], [0.7, 0.2], [-0.5, 0.5]]])
    vel = np.array([[[1.0, 0.0], [0.0, 1.0], [3.0, 0.0]]])
    theta = np.array([[0.0, np.pi / 2, np.pi]])
    field = BoxVelocityField(box=1.0, min_count=2).compute(pos, vel, 2.0, theta)
    np.testing.assert_allclose(field.velocity[0, 2, 2], [0.5, 0.5])
    np.testing.assert_allclose(field.orientation[0, 2, 2], [0.5, 0.5], atol=1e-12)
    assert field.counts[0, 1, 2] == 1 and np.all(np.isnan(field.velocity[0, 1, 2]))
    assert np.all(np.isnan(field.orientation[0, 1, 2]))
    assert np.isnan(field.enstrophy)
    assert BoxVelocityField().compute(pos, vel, 2.0).orientation is None


def test_inputs_are_checked():
    pos = np.zeros((2, 3, 2))
    with pytest.raises(ValueError, match="velocities"):
        BoxVelocityField().compute(pos, np.zeros((2, 4, 2)), 10.0)
    with pytest.raises(ValueError, match="box"):
        BoxVelocityField(box=0)
    with pytest.raises(ValueError, match="min_count"):
        BoxVelocityField(min_count=0)
    with pytest.raises(ValueError, match="center"):
        BoxVelocityField().compute(pos, pos, 10.0, center=(0.0, 0.0, 0.0))

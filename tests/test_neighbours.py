"""Cell/Verlet lists against all pairs, thread independence, reproducibility."""
import numba
import numpy as np
import pytest

from reduced2d.kernels import integrate as kern
from reduced2d.kernels.neighbours import MAX_CELLS_PER_ROD, grid, neighbour_list, spatial_order
from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import SERIAL_BELOW, Simulation, coefficients
from reduced2d.state import initial_state

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("neighbours")


def test_neighbour_list_equals_brute_force():
    rng = np.random.default_rng(0)
    pos = rng.uniform(-20, 20, (700, 2))
    row_start, nbrs, rev_start, rev = neighbour_list(pos, 2.6)
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    first = np.repeat(np.arange(len(pos)), np.diff(row_start))
    for i in range(len(pos)):
        assert list(nbrs[row_start[i]:row_start[i + 1]]) == [j for j in range(i + 1, len(pos)) if d[i, j] < 2.6]
        incoming = rev[rev_start[i]:rev_start[i + 1]]
        assert np.all(nbrs[incoming] == i)
        assert list(first[incoming]) == [k for k in range(i) if d[i, k] < 2.6]


def test_spatial_order_is_a_partition_by_cell_in_index_order():
    rng = np.random.default_rng(1)
    pos = rng.uniform(-5, 5, (300, 2))
    pos[:2] = [[-5.0, -5.0], [5.0, 5.0]]                 # the bounding box is [-5, 5]^2
    g = grid(pos, 1.0)
    assert g == (-5.0, -5.0, 1.0, 1.0, 10, 10)
    perm, src, start, cell = spatial_order(pos, np.arange(300), g)
    assert sorted(perm) == list(range(300)) and np.array_equal(perm, src)
    ix = np.clip(np.floor(pos[:, 0] + 5.0), 0, 9).astype(int)
    iy = np.clip(np.floor(pos[:, 1] + 5.0), 0, 9).astype(int)
    for k in range(100):
        rods = perm[start[k]:start[k + 1]]
        assert np.all(iy[rods] * 10 + ix[rods] == k) and np.all(cell[start[k]:start[k + 1]] == k)
        assert list(rods) == sorted(rods)


@pytest.mark.parametrize("spread", [1.0, 40.0, 1000.0])
def test_the_grid_covers_the_rods_bounding_box_with_cells_wider_than_the_cutoff(spread):
    """Wherever the rods are (here 31 rods in a thin ring of radius ``spread``, off the
    origin, as the wall runs place them), the grid starts at their lower corner, its cells
    are at least the cutoff wide, there are at most MAX_CELLS_PER_ROD per rod, and the list is
    every pair within the cutoff."""
    rng = np.random.default_rng(2)
    phi = 2 * np.pi * np.arange(31) / 31
    pos = np.column_stack([spread * np.cos(phi), spread * np.sin(phi)]) + [500.0, -300.0]
    pos[1::2] = pos[::2][:15] + rng.uniform(-1.5, 1.5, (15, 2))     # near pairs
    x0, y0, cx, cy, nx, ny = grid(pos, 2.6)
    assert (x0, y0) == (pos[:, 0].min(), pos[:, 1].min())
    assert min(cx, cy) >= 2.6 and nx * ny <= MAX_CELLS_PER_ROD * 31
    assert x0 + nx * cx == pytest.approx(max(pos[:, 0].max(), x0 + 2.6))
    row_start, nbrs, _, _ = neighbour_list(pos, 2.6)
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    pairs = {(i, int(j)) for i in range(31) for j in nbrs[row_start[i]:row_start[i + 1]]}
    assert pairs == {(i, j) for i in range(31) for j in range(i + 1, 31) if d[i, j] < 2.6}
    assert len(pairs) > 0


@pytest.fixture(scope="module")
def dense():
    """A driven, dense state (area fraction 0.6) with velocities and spins."""
    model = ModelParams(n_rods=600, radius=24.0, drive_mean=1.0, drive_variance=1.0)
    run = RunParams(dt=2e-3)
    state = initial_state(model, seed=4)
    sim = Simulation(model, run, state)
    sim.run_to(1000)
    return model, run, state


def _accelerations(model, run, state, nlist):
    n = state.n
    acc, alpha = np.empty((n, 2)), np.empty(n)
    kern.accelerations(state.pos, state.vel, state.theta, state.omega, state.noise,
                       coefficients(model, run), nlist, True, acc, alpha)
    return acc, alpha


def test_verlet_forces_equal_all_pairs(dense):
    model, run, state = dense
    n = state.n
    h = model.half_core
    verlet = neighbour_list(state.pos, 2 * h + 1 + run.skin)
    # every pair i < j, listed without any cell or distance test
    counts = np.arange(n - 1, -1, -1)
    all_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    all_nbrs = np.array([j for i in range(n) for j in range(i + 1, n)], dtype=np.int64)
    first = np.repeat(np.arange(n), counts)
    order = np.lexsort((first, all_nbrs))
    rev_start = np.concatenate([[0], np.cumsum(np.bincount(all_nbrs, minlength=n))]).astype(np.int64)
    everything = (all_start, all_nbrs, rev_start, order.astype(np.int64))
    acc_list, alpha_list = _accelerations(model, run, state, verlet)
    acc_all, alpha_all = _accelerations(model, run, state, everything)
    assert np.abs(acc_list).max() > 1.0, "the state must have contacts"
    assert np.abs(acc_list - acc_all).max() <= 1e-12
    assert np.abs(alpha_list - alpha_all).max() <= 1e-12


def _run(threads, steps=300):
    # above SERIAL_BELOW rods, so that two threads are really used
    model = ModelParams(n_rods=SERIAL_BELOW + 200, radius=37.0, drive_mean=1.0, drive_variance=1.0)
    old = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        sim = Simulation(model, RunParams(dt=2e-3), initial_state(model, seed=9))
        sim.run_to(steps)
    finally:
        numba.set_num_threads(old)
    return sim.state


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two cores")
def test_parallel_equals_serial_bit_for_bit():
    one, two = _run(1), _run(2)
    assert np.array_equal(one.pos, two.pos) and np.array_equal(one.theta, two.theta)
    assert np.array_equal(one.vel, two.vel) and np.array_equal(one.omega, two.omega)


def test_same_seed_same_run_other_seed_other_run():
    a, b = _run(numba.get_num_threads()), _run(numba.get_num_threads())
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)
    model = ModelParams(n_rods=400, radius=20.5)
    assert not np.array_equal(initial_state(model, 9).pos, initial_state(model, 10).pos)


def test_chunking_does_not_change_the_run():
    """Advancing in one go or in uneven chunks (Verlet rebuilds at other steps) is identical."""
    model = ModelParams(n_rods=300, radius=17.5, drive_mean=1.0, drive_variance=1.0)
    run = RunParams(dt=2e-3)
    a = Simulation(model, run, initial_state(model, seed=2))
    a.run_to(900)
    b = Simulation(model, run, initial_state(model, seed=2))
    for end in (7, 300, 301, 555, 900):
        b.run_to(end)
    assert np.array_equal(a.state.pos, b.state.pos) and np.array_equal(a.state.omega, b.state.omega)

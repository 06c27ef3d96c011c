"""The production step (spatially sorted slots, flat pair pass, fused rod pass) against the
reference kernels: the same bits, whatever the sort, the chunking or the rebuild steps."""
import math

import numba
import numpy as np
import pytest

from reduced2d.kernels import engine, layout, neighbours
from reduced2d.kernels import integrate as kern
from reduced2d.kernels.forces import pair_entry
from reduced2d.kernels.geometry import PARALLEL_SIN2, closest_points
from reduced2d.params import ModelParams, RunParams
from reduced2d.simulation import Simulation, coefficients
from reduced2d.state import initial_state

# one worker runs the module, so its module fixture is made (and its kernels compiled) once
pytestmark = pytest.mark.xdist_group("kernel_engine")


@pytest.fixture(scope="module")
def dense():
    """A driven state (area fraction 0.49, placed quickly by sequential addition) with
    contacts, velocities and spins."""
    model = ModelParams(n_rods=500, radius=24.0, drive_mean=1.0, drive_variance=1.0)
    run = RunParams(dt=2e-3)
    state = initial_state(model, seed=4)
    Simulation(model, run, state).run_to(600)
    return model, run, state


def _copy(state):
    return [a.copy() for a in (state.pos, state.vel, state.theta, state.omega, state.noise)]


def _reference(arrays, coef, steps, contacts=True):
    empty = np.zeros(0, np.int64)
    kern.advance(*arrays, coef, steps, contacts, (empty,) * 4, arrays[0].copy(), arrays[2].copy())


@pytest.mark.parametrize("chunks, wall_mu", [(1, 0.0), (3, 0.0), (3, 0.3)])
def test_engine_equals_reference_bit_for_bit(dense, chunks, wall_mu):
    model, run, state = dense
    coef = coefficients(model, run)
    coef[layout.C_WALL_MU] = wall_mu
    ref, new = _copy(state), _copy(state)
    _reference(ref, coef, 400)
    nlist = engine.advance(*new, coef, 150, True, engine.empty_list(), chunks)
    nlist = engine.advance(*new, coef, 250, True, nlist, chunks)   # continue the list
    for a, b in zip(ref, new):
        assert np.array_equal(a, b)
    assert not np.array_equal(nlist[0], np.arange(state.n)), "the slots must have been sorted"


@pytest.mark.parametrize("chunks", [1, 3])
def test_segments_of_one_call_equal_one_call_each_and_record_their_ends(dense, chunks):
    """advance_recording over segments of 7, 0, 40 and 153 steps (recording after the 1st, 3rd
    and 4th) ends in the state and list of four advance calls, and records the poses between."""
    model, run, state = dense
    coef = coefficients(model, run)
    lengths, record = np.array([7, 0, 40, 153]), np.array([True, False, True, True])
    calls, one = _copy(state), _copy(state)
    nlist, want = engine.empty_list(), []
    for steps, keep in zip(lengths, record):
        nlist = engine.advance(*calls, coef, int(steps), True, nlist, chunks)
        if keep:
            want.append((calls[0].copy(), calls[2].copy()))
    out_pos, out_theta = np.full((4, state.n, 2), np.nan), np.full((4, state.n), np.nan)
    got = engine.advance_recording(*one, coef, lengths, record, True, engine.empty_list(), chunks,
                                   out_pos, out_theta, 1)
    for a, b in zip(calls, one):
        assert np.array_equal(a, b)
    for a, b in zip(nlist, got):
        assert np.array_equal(a, b)
    assert np.isnan(out_pos[0]).all() and np.isnan(out_theta[0]).all()      # from ``first`` on
    for k, (p, t) in enumerate(want):
        assert np.array_equal(out_pos[k + 1], p) and np.array_equal(out_theta[k + 1], t)


def test_free_rods_equal_reference(dense):
    model, run, state = dense
    coef = coefficients(model, run)
    ref, new = _copy(state), _copy(state)
    _reference(ref, coef, 50, contacts=False)
    engine.advance(*new, coef, 50, False, engine.empty_list(), 2)
    for a, b in zip(ref, new):
        assert np.array_equal(a, b)


def test_one_step_forces_in_caller_order_equal_all_pairs(dense):
    """Accelerations recovered from one sorted step equal those of every pair i < j."""
    model, run, state = dense
    n = state.n
    coef = coefficients(model, run)
    counts = np.arange(n - 1, -1, -1)
    all_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    all_nbrs = np.array([j for i in range(n) for j in range(i + 1, n)], dtype=np.int64)
    first = np.repeat(np.arange(n), counts)
    order = np.lexsort((first, all_nbrs)).astype(np.int64)
    rev_start = np.concatenate([[0], np.cumsum(np.bincount(all_nbrs, minlength=n))]).astype(np.int64)
    acc, alpha = np.empty((n, 2)), np.empty(n)
    kern.accelerations(state.pos, state.vel, state.theta, state.omega, state.noise, coef,
                       (all_start, all_nbrs, rev_start, order), True, acc, alpha)
    new = _copy(state)
    engine.advance(*new, coef, 1, True, engine.empty_list(), 2)
    dt = coef[kern.C_DT]
    assert np.abs(acc).max() > 1.0, "the state must have contacts"
    assert np.abs((new[1] - state.vel) / dt - acc).max() <= 1e-12 * max(1.0, np.abs(acc).max()) / dt
    assert np.abs((new[3] - state.omega) / dt - alpha).max() <= 1e-12 * max(1.0, np.abs(alpha).max()) / dt


def test_sorted_list_equals_brute_force():
    rng = np.random.default_rng(3)
    n, half, cutoff = 500, 15.0, 2.3
    pos = rng.uniform(-half + 1, half - 1, (n, 2))
    body = np.zeros((n, engine.BODY_WIDTH))
    body[:, engine.B_X], body[:, engine.B_Y] = pos[:, 0], pos[:, 1]
    # start from a scrambled slot order, as after an earlier build
    slot_perm = rng.permutation(n)
    body = body[np.argsort(slot_perm)].copy()      # rod i sits at slot slot_perm[i]
    slot_of = slot_perm.astype(np.int64).copy()
    perm, src, row_start, first, second, rev_start, rev = engine.build_list(body, slot_of, cutoff)
    assert sorted(perm) == list(range(n))
    assert np.array_equal(slot_of[perm], np.arange(n))
    assert np.array_equal(body[:, :2], pos[perm])
    # slots in cell order, rods of one cell by index
    x0, y0, cx, cy, nx, ny = neighbours.grid(pos, cutoff)
    cell = (np.minimum(np.floor((pos[perm, 1] - y0) / cy), ny - 1) * nx
            + np.minimum(np.floor((pos[perm, 0] - x0) / cx), nx - 1))
    assert np.all(np.diff(cell) >= 0)
    same = np.diff(cell) == 0
    assert np.all(np.diff(perm)[same] > 0)
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    for s in range(n):
        i = perm[s]
        row = second[row_start[s]:row_start[s + 1]]
        assert np.all(first[row_start[s]:row_start[s + 1]] == s)
        assert list(perm[row]) == [j for j in range(i + 1, n) if d[i, j] < cutoff]
        incoming = rev[rev_start[s]:rev_start[s + 1]]
        assert np.all(second[incoming] == s)
        assert list(perm[first[incoming]]) == [k for k in range(i) if d[i, k] < cutoff]


@numba.njit(error_model="numpy", cache=True)
def _clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@numba.njit(error_model="numpy", cache=True)
def _closest_points_with_branches(ax, ay, ux, uy, h1, bx, by, vx, vy, h2):
    """The closest-point algorithm written case by case (the oracle of the branch-free one)."""
    wx = ax - bx
    wy = ay - by
    c = ux * vx + uy * vy
    e = ux * wx + uy * wy
    f = vx * wx + vy * wy
    denom = 1.0 - c * c
    if denom > PARALLEL_SIN2:
        s = _clamp((c * f - e) / denom, -h1, h1)
    else:
        lo = max(-h1, -e - h2)
        hi = min(h1, -e + h2)
        if lo <= hi:
            s = 0.5 * (lo + hi)
        elif -e - h2 > h1:
            s = h1
        else:
            s = -h1
    t = f + s * c
    if t < -h2:
        t = -h2
        s = _clamp(t * c - e, -h1, h1)
    elif t > h2:
        t = h2
        s = _clamp(t * c - e, -h1, h1)
    return s, t


@numba.njit(error_model="numpy", cache=True)
def _rod_contact_with_branches(xa, ya, ua_x, ua_y, vxa, vya, wa, xb, yb, ub_x, ub_y, vxb, vyb, wb,
                               h, stiffness, damping, mu, tangential_damping):
    """The contact law written case by case, as the reference kernels first had it."""
    s, t = _closest_points_with_branches(xa, ya, ua_x, ua_y, h, xb, yb, ub_x, ub_y, h)
    pax = xa + s * ua_x
    pay = ya + s * ua_y
    pbx = xb + t * ub_x
    pby = yb + t * ub_y
    dx = pax - pbx
    dy = pay - pby
    dist2 = dx * dx + dy * dy
    if dist2 >= 1.0:
        return 0.0, 0.0, 0.0, 0.0
    dist = math.sqrt(dist2)
    if dist > 1e-12:
        nx = dx / dist
        ny = dy / dist
    else:
        nx = -ua_y
        ny = ua_x
    cx = 0.5 * (pax + pbx)
    cy = 0.5 * (pay + pby)
    rvx = (vxa - wa * (cy - ya)) - (vxb - wb * (cy - yb))
    rvy = (vya + wa * (cx - xa)) - (vyb + wb * (cx - xb))
    vn = rvx * nx + rvy * ny
    overlap = 1.0 - dist
    force = math.sqrt(overlap) * (stiffness * overlap + damping * -vn)
    fn = force if force > 0.0 else 0.0
    fx = fn * nx
    fy = fn * ny
    tvx = rvx - vn * nx
    tvy = rvy - vn * ny
    slip = math.sqrt(tvx * tvx + tvy * tvy)
    if slip > 0.0 and fn > 0.0:
        viscous = tangential_damping * slip
        cap = mu * fn
        ft = (viscous if viscous < cap else cap) / slip
        fx -= ft * tvx
        fy -= ft * tvy
    return fx, fy, cx, cy


@numba.njit(error_model="numpy", cache=True)
def _both_closest(pts, h):
    out = np.empty((pts.shape[0], 4))
    for k in range(pts.shape[0]):
        p = pts[k]
        s, t = _closest_points_with_branches(p[0], p[1], p[2], p[3], h, p[4], p[5], p[6], p[7], h)
        s2, t2 = closest_points(p[0], p[1], p[2], p[3], h, p[4], p[5], p[6], p[7], h)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = s, t, s2, t2
    return out


@numba.njit(error_model="numpy", cache=True)
def _both_contacts(pts, h, k_n, g_n, mu, g_t):
    """The pair entry written case by case (as the reference kernels first had it) and the
    branch-free one that every kernel now uses."""
    reach2 = (2.0 * h + 1.0) ** 2
    out = np.empty((pts.shape[0], 8))
    for k in range(pts.shape[0]):
        p = pts[k]
        dx = p[7] - p[0]
        dy = p[8] - p[1]
        if dx * dx + dy * dy >= reach2:
            out[k, 0:4] = 0.0
        else:
            fx, fy, cx, cy = _rod_contact_with_branches(p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                                        p[7], p[8], p[9], p[10], p[11], p[12], p[13],
                                                        h, k_n, g_n, mu, g_t)
            out[k, 0] = fx
            out[k, 1] = fy
            out[k, 2] = (cx - p[0]) * fy - (cy - p[1]) * fx
            out[k, 3] = (cy - p[8]) * fx - (cx - p[7]) * fy
        r = pair_entry(p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                       p[7], p[8], p[9], p[10], p[11], p[12], p[13],
                       h, reach2, k_n, g_n, mu, g_t)
        out[k, 4], out[k, 5], out[k, 6], out[k, 7] = r
    return out


def _random_pairs(rng, n, spread):
    a_th = rng.uniform(-np.pi, np.pi, n)
    b_th = a_th + np.where(rng.random(n) < 0.3, rng.choice([0.0, np.pi, 1e-7], n), rng.uniform(-np.pi, np.pi, n))
    pts = np.empty((n, 14))
    pts[:, 0:2] = rng.uniform(-1, 1, (n, 2))
    pts[:, 2], pts[:, 3] = np.cos(a_th), np.sin(a_th)
    pts[:, 4:7] = rng.normal(0, 1, (n, 3))
    pts[:, 7:9] = pts[:, 0:2] + rng.uniform(-spread, spread, (n, 2))
    pts[:, 9], pts[:, 10] = np.cos(b_th), np.sin(b_th)
    pts[:, 11:14] = rng.normal(0, 1, (n, 3))
    crossing = rng.random(n) < 0.02
    pts[crossing, 7:9] = pts[crossing, 0:2]                    # coincident centres
    still = rng.random(n) < 0.05
    pts[still, 4:7] = pts[still, 11:14] = 0.0                  # no slip
    return pts


def test_branch_free_closest_points_are_the_reference_bits():
    pts = _random_pairs(np.random.default_rng(5), 20000, 2.0)
    pts = pts[:, [0, 1, 2, 3, 7, 8, 9, 10]].copy()
    out = _both_closest(pts, 0.5)
    assert np.array_equal(out[:, :2], out[:, 2:])


@pytest.mark.parametrize("spread", [1.2, 2.3])
def test_branch_free_contact_is_the_reference_bits(spread):
    pts = _random_pairs(np.random.default_rng(6), 20000, spread)
    out = _both_contacts(pts, 0.5, 1e4, 30.0, 0.3, 20.0)
    assert np.count_nonzero(out[:, 0]) > 1000
    assert np.array_equal(out[:, :4].view(np.int64), out[:, 4:].view(np.int64))   # signs of zeros too


def _sorted_list(model, run, state):
    coef = coefficients(model, run)
    h = coef[kern.C_HALF_CORE]
    n = state.n
    body = np.empty((n, engine.BODY_WIDTH))
    noise = np.empty((n, 3))
    engine._load(state.pos, state.vel, state.theta, state.omega, state.noise, np.arange(n), body, noise)
    built = engine._rebuild(body, np.arange(n), 2 * h + 1 + coef[kern.C_SKIN])
    return coef, body, built


def test_vectorised_pair_pass_equals_scalar_evaluation(dense):
    """Pairs computed in blocks (SIMD lanes and scalar remainders) equal one-by-one values,
    whatever the chunk boundaries, and land in the incident slots of both rods."""
    model, run, state = dense
    coef, body, (perm, _, inc_start, first, second, to_a, to_b) = _sorted_list(model, run, state)
    h = coef[kern.C_HALF_CORE]
    m = first.shape[0]
    pts = np.concatenate([body[first, :7], body[second, :7]], axis=1)
    expected = _both_contacts(pts, h, coef[kern.C_STIFFNESS], coef[kern.C_DAMPING],
                              coef[kern.C_MU], coef[kern.C_TANGENTIAL])[:, :4]
    for bounds in ([0, m], [0, 1, 7, m - 3, m], [0, m // 3, m // 3 + 129, m]):
        inc = np.full((inc_start[-1], 3), np.nan)
        engine.pair_forces(body, first, second, to_a, to_b, np.array(bounds, np.int64), coef, inc)
        assert np.array_equal(inc[to_a].view(np.int64), expected[:, [0, 1, 2]].view(np.int64))
        on_b = np.column_stack([-expected[:, 0], -expected[:, 1], expected[:, 3]])
        assert np.array_equal(inc[to_b].view(np.int64), on_b.view(np.int64))


def test_incident_slots_run_by_increasing_original_partner(dense):
    model, run, state = dense
    _, _, (perm, _, inc_start, first, second, to_a, to_b) = _sorted_list(model, run, state)
    n = state.n
    assert sorted(np.concatenate([to_a, to_b])) == list(range(inc_start[-1]))
    partner = np.empty(inc_start[-1], np.int64)
    partner[to_a] = perm[second]
    partner[to_b] = perm[first]
    for s in range(n):
        mine = partner[inc_start[s]:inc_start[s + 1]]
        assert np.all(np.diff(mine) > 0) and perm[s] not in mine


def test_work_split_covers_and_balances():
    rng = np.random.default_rng(7)
    counts = rng.integers(0, 8, 1001)
    counts[:300] = 0                                # an empty region, as near a dilute edge
    inc_start = np.concatenate([[0], np.cumsum(2 * counts)]).astype(np.int64)
    for chunks in (1, 2, 3, 7):
        pair_b, rod_b = engine.work_split(inc_start, chunks)
        for b, total in ((pair_b, inc_start[-1] // 2), (rod_b, 1001)):
            assert b[0] == 0 and b[-1] == total and np.all(np.diff(b) >= 0) and len(b) == chunks + 1
        assert np.diff(pair_b).max() - np.diff(pair_b).min() <= 1
        work = engine.ROD_WEIGHT * np.arange(1002) + inc_start
        per_chunk = np.diff(work[rod_b])
        assert per_chunk.max() <= work[-1] / chunks + engine.ROD_WEIGHT + 16


def test_caller_order_never_changes(dense):
    model, run, state = dense
    sim = Simulation(model, run, initial_state(model, seed=5))
    before = sim.state.pos.copy()
    sim.run_to(5)
    # rods move by a tiny amount in five steps: each stays where it was, in the same row
    assert np.abs(sim.state.pos - before).max() < 0.05
    assert not np.array_equal(sim._list[0], np.arange(state.n))

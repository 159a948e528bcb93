"""Particles from shapes, and the neighbour grid against brute force."""
import numpy as np
import pytest
import taichi as ti

from tsph.case.sections import case_from_dict
from tsph.layout.geometry import build_particles
from tsph.sph.particles import EXCLUDED, FLUID, WALL
from tsph.layout.walls import polyline_distance, wall_particles
from tsph.sph.grid import NeighbourGrid

from conftest import tank_case


def test_tank_particles_fill_the_lattice_without_overlap():
    dp = 0.01
    p = build_particles(case_from_dict(tank_case(width=0.4, depth=0.2, dp=dp, water_width=0.1)))
    fluid, wall = p.pos[p.kind == FLUID], p.pos[p.kind == WALL]
    assert len(fluid) == 10 * 20
    assert fluid[:, 0].min() == pytest.approx(dp / 2) and fluid[:, 1].min() == pytest.approx(dp / 2)
    # no two particles closer than dp (the lattice), none of the walls' inside the water
    all_pos = p.pos
    d = np.linalg.norm(all_pos[:, None] - all_pos[None], axis=-1) + np.eye(len(all_pos)) * 1e9
    assert d.min() == pytest.approx(dp, rel=1e-9)
    # three layers under the bed, closed corners: the corner block (-3dp..0)^2 is full but its
    # outermost node (rounded corner), checked as 8 of 9 nodes
    corner = wall[(wall[:, 0] < 0) & (wall[:, 1] < 0)]
    assert len(corner) == 8
    assert np.all(wall[:, 1] < 0.5 + 3 * dp)  # walls end at the open ends' square caps


def test_hydrostatic_initial_density():
    raw = tank_case(depth=0.2, dp=0.01)
    case = case_from_dict(raw)
    p = build_particles(case)
    b = case.c0**2 * case.physics.rho0 / case.physics.gamma
    fluid = p.kind == FLUID
    rho = case.physics.rho0 + p.drho[fluid]
    pressure = b * ((rho / case.physics.rho0) ** 7 - 1)
    expected = case.physics.rho0 * 9.81 * (0.2 - p.pos[fluid, 1])
    np.testing.assert_allclose(pressure, expected, rtol=1e-9, atol=1e-6)
    # boundary particles under the water carry the pressure of the water above them
    bed = (p.kind == WALL) & (np.abs(p.pos[:, 1] + 0.005) < 1e-9) & (p.pos[:, 0] > 0) & (p.pos[:, 0] < 0.4)
    assert np.all(p.drho[bed] > p.drho[fluid].max())


def test_sloped_wall_side_and_distance():
    slope = [[0.0, 0.0], [1.0, 0.5]]  # rising to the right: fluid above (left of travel)
    xy = np.array([[0.5, 0.5], [0.5, 0.0], [2.0, 2.0]])
    dist, side, beyond = polyline_distance(slope, xy)
    assert side[0] < 0 and side[1] > 0
    assert dist[0] == pytest.approx(0.25 / np.sqrt(1.25), rel=1e-9)  # |0.5 x - y| / sqrt(1.25)
    assert beyond[2]
    parts = wall_particles(slope, 3, 0.02)
    d, s, past_end = polyline_distance(slope, parts)
    assert np.all(s[~past_end] > 0) and np.all(d[~past_end] < 0.06)
    assert 9 <= past_end.sum() <= 27  # the two square end caps (~3 x 3 nodes each, rotated)


def test_separate_polylines_close_their_corner_like_one():
    dp = 0.01
    one = wall_particles([[0, 0.3], [0, 0], [0.4, 0], [0.4, 0.3]], 3, dp)
    parts = [wall_particles(p, 3, dp) for p in ([[0, 0.3], [0, 0]], [[0, 0], [0.4, 0]], [[0.4, 0], [0.4, 0.3]])]
    key = lambda xy: set(map(tuple, np.round(xy / dp * 2).astype(int)))  # noqa: E731
    joined = set().union(*map(key, parts))
    assert key(one) <= joined  # every node of the single polyline, corners included
    # the only extras: the two outermost corner nodes the single polyline rounds off
    assert joined - key(one) == {(-5, -5), (85, -5)}


@pytest.mark.parametrize("reach", [1, 2])
def test_grid_finds_every_neighbour_and_orders_cells_by_id(reach):
    ti.init(arch=ti.cpu, log_level=ti.WARN)
    rng = np.random.default_rng(1)
    n, h = 600, 0.03
    xy = rng.uniform([0.0, 0.0], [1.0, 0.6], size=(n, 2)).astype(np.float32)
    pos, pid = ti.Vector.field(2, ti.f32, n), ti.field(ti.i32, n)
    pos.from_numpy(xy)
    ids = rng.permutation(n).astype(np.int32)
    pid.from_numpy(ids)
    kind = ti.field(ti.i32, n)
    kind.from_numpy((np.arange(n) % 3 == 0).astype(np.int32))  # every third a wall particle
    grid = NeighbourGrid(n, (-0.01, -0.01), (1.01, 0.61), 2 * h, reach, pos, pid, kind)
    grid.build()
    order, start = grid.order.to_numpy(), grid.cell_start.to_numpy()
    assert sorted(order) == list(range(n))
    cells = np.floor((xy - np.array([-0.01, -0.01])) / (2 * h / reach)).astype(int)
    cid = cells[:, 1] * grid.ncx + cells[:, 0]
    assert np.all(np.diff(cid[order]) >= 0)  # reordered by cell
    has_fluid = grid.has_fluid.to_numpy()
    for c in range(grid.ncells):  # within a cell, by persistent id; fluid flag
        assert np.all(np.diff(ids[order[start[c]:start[c + 1]]]) > 0)
        assert has_fluid[c] == int(np.any(np.arange(n)[order[start[c]:start[c + 1]]] % 3 != 0))
    inv = np.empty(n, int)
    inv[order] = np.arange(n)
    for i in range(n):
        cx, cy = cells[i]
        found = set()
        for row in range(max(cy - reach, 0), min(cy + reach + 1, grid.ncy)):
            lo = start[row * grid.ncx + max(cx - reach, 0)]
            hi = start[row * grid.ncx + min(cx + reach, grid.ncx - 1) + 1]
            found.update(order[lo:hi])
        true = set(np.nonzero(np.linalg.norm(xy - xy[i], axis=1) < 2 * h)[0])
        assert true <= found


def test_mdbc_ghost_nodes_mirror_the_boundary_particles_across_the_wall():
    dp = 0.01
    case = case_from_dict(tank_case(width=0.4, depth=0.2, dp=dp, physics={"boundary": "mdbc"}))
    p = build_particles(case)
    wall = p.kind == WALL
    ghost = p.pos + p.ghost
    assert np.all(p.ghost[~wall] == 0.0)
    # under the bed, away from the corners: straight up, as far above the bed as below it
    bed = wall & (p.pos[:, 1] < 0) & (p.pos[:, 0] > 0.05) & (p.pos[:, 0] < 0.35)
    assert bed.sum() == 3 * 30
    assert np.allclose(ghost[bed, 0], p.pos[bed, 0]) and np.allclose(ghost[bed, 1], -p.pos[bed, 1])
    # behind the left wall: mirrored in x
    left = wall & (p.pos[:, 0] < 0) & (p.pos[:, 1] > 0.05) & (p.pos[:, 1] < 0.45)  # not the top cap
    assert np.allclose(ghost[left, 0], -p.pos[left, 0]) and np.allclose(ghost[left, 1], p.pos[left, 1])
    # in the corner square (its far node lies beyond 3 dp of the vertex): through the vertex
    corner = wall & (p.pos[:, 0] < 0) & (p.pos[:, 1] < 0)
    assert corner.sum() == 8 and np.allclose(ghost[corner], -p.pos[corner])
    assert build_particles(case_from_dict(tank_case(width=0.4, depth=0.2, dp=dp))).ghost is None


@pytest.mark.slow
def test_neighbour_list_holds_every_pair_within_2h_while_the_grid_serves():
    """Dam break, mDBC walls (whose walls list nothing), steps 300-420 across several grid
    rebuilds: at every step each fluid particle's list holds every particle within 2h of it (a
    brute-force search over all pairs), and a DBC wall's list every fluid particle within 2h."""
    from tsph.case.sections import load_case
    from tsph.simulation import Simulation

    for boundary in ("mdbc", "dbc"):
        sim = Simulation(load_case("dambreak", ["numerics.dp=0.0146", f"physics.boundary={boundary}"]),
                         threads=2, out_dir=False)
        s = sim.solver
        for _ in range(300):
            s.step()
        rebuilds = s.neighbours.rebuilds
        for _ in range(120):
            s.step()
            pos, kind = s.fields.pos.to_numpy().astype(float), s.fields.kind.to_numpy()
            count, index = s.neighbours.neighbour_list.count.to_numpy(), s.neighbours.neighbour_list.index.to_numpy()
            d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(axis=2)
            near = d2 < (2.0 * s.h) ** 2
            for i in range(s.n):
                listed = set(index[i, :count[i]].tolist())
                if kind[i] == FLUID:
                    assert set(np.nonzero(near[i])[0].tolist()) <= listed, i
                elif boundary == "dbc" and kind[i] == WALL:
                    assert set(np.nonzero(near[i] & (kind == FLUID))[0].tolist()) <= listed, i
                else:
                    assert not listed
        assert s.neighbours.rebuilds > rebuilds
        if boundary == "mdbc":  # the ghosts' list: a row per wall particle, each ghost's fluid within 2h
            gl = s.neighbours.ghost_list
            assert gl.index.shape[0] == s.n - s.n_fluid
            walls = np.nonzero((kind != FLUID) & (kind != EXCLUDED))[0]
            rows, gcount, gindex = gl.row_of.to_numpy(), gl.count.to_numpy(), gl.index.to_numpy()
            assert sorted(rows[walls].tolist()) == list(range(len(walls)))  # each wall its own row
            ghost = pos[walls] + s.boundary.ghost.to_numpy()[walls].astype(float)
            gd2 = ((ghost[:, None, :] - pos[None, :, :]) ** 2).sum(axis=2)
            for w, i in enumerate(walls):
                listed = set(gindex[rows[i], :gcount[i]].tolist())
                assert set(np.nonzero((gd2[w] < (2.0 * s.h) ** 2) & (kind == FLUID))[0].tolist()) <= listed, i


def test_neighbour_list_and_row_ranges_give_the_same_flow_and_an_overfull_list_stops_the_run():
    """The force pass over the list and over every padded row candidate sums the same terms in
    another order: the same dam break to f32 rounding after 400 steps.  A list too small for the
    particles around one (here: capacity 8 of the lattice's ~30) stops the run with the reason."""
    from tsph.case.sections import load_case
    from tsph.simulation import Simulation

    snaps = []
    for listed in ("true", "false"):
        sim = Simulation(load_case("dambreak", ["numerics.dp=0.0073", f"numerics.neighbour_list={listed}"]),
                         threads=2, out_dir=False)
        for _ in range(400):
            sim.solver.step()
        snaps.append(sim.solver.snapshot())
    assert np.abs(snaps[0]["pos"] - snaps[1]["pos"]).max() < 1e-5  # dp = 7.3e-3
    assert np.abs(snaps[0]["drho"] - snaps[1]["drho"]).max() < 0.05  # kg/m^3, of rho0 = 1000
    sim = Simulation(load_case("dambreak", ["numerics.dp=0.0146", "end_time=0.01"]), threads=2, out_dir=False)
    sim.solver.neighbours.neighbour_list.capacity = 8  # read when the list's kernel compiles, at the first step
    result = sim.run()
    assert result.status == "failed" and "others within 2h + skin, more than the neighbour list's 8" in result.error

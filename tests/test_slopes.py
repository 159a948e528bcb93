"""Sloped walls: the conformal wall layout, water at rest over a slope, a layer sliding down an
incline (no hidden drag; the quadratic friction law's terminal speed)."""
import math

import numpy as np
import pytest

from tsph.arch import init_taichi
from tsph.case.sections import case_from_dict
from tsph.layout.geometry import build_particles
from tsph.sph.particles import FLUID, WALL, Particles
from tsph.layout.walls import ghost_offsets, polyline_distance, wall_layout
from tsph.layout.packing import pairs_within
from tsph.sph.kernel import dwdr_numpy, w_numpy
from tsph.simulation import Simulation
from tsph.sph.solver import Solver

DP = 0.01


def _beach(slope, toe=0.3, top=0.3):
    return [[toe, 0.0], [toe + top / slope, top]]


LAYOUTS = {
    "1:3 one polyline": [([[0, 0.3], [0, 0], *_beach(1 / 3)], 3)],
    "1:10 bed and beach": [([[0, 0.3], [0, 0], [0.3, 0]], 3), (_beach(1 / 10), 3)],
    "1:20 bed and beach": [([[0, 0.3], [0, 0], [0.3, 0]], 3), (_beach(1 / 20), 3)],
    "1:3 beach to a crest": [([[0, 0], [0.6, 0.2], [1.0, 0.2]], 3)],
    "tank corners": [([[0, 0.3], [0, 0], [0.4, 0], [0.4, 0.3]], 3)],
}


@pytest.mark.parametrize("name", LAYOUTS)
def test_wall_rows_follow_each_segment_with_closed_joins(name):
    """Rows along every segment at a spacing within [0.9, 1.1] dp; no two wall particles closer
    than 0.5 dp; no hole in the solid: every point of the band the rows fill (within
    (layers - 1/2) dp of the line) has a wall particle within 0.75 dp (a gap of at most 1.5 dp;
    the lattice's own is 1.41 dp)."""
    polylines = LAYOUTS[name]
    xy = wall_layout(polylines, DP)
    d = np.linalg.norm(xy[:, None] - xy[None], axis=-1) + np.eye(len(xy))
    assert d.min() >= 0.5 * DP
    for points, layers in polylines:
        pts = np.asarray(points, float)
        for a, b in zip(pts[:-1], pts[1:]):
            t = (b - a) / np.linalg.norm(b - a)
            u, v = (xy - a) @ t, (xy - a) @ np.array([t[1], -t[0]])
            first = np.sort(u[(np.abs(v - 0.5 * DP) < 0.01 * DP) & (u > 0) & (u < np.linalg.norm(b - a))])
            assert len(first) > 5
            assert 0.9 * DP <= np.diff(first).min() and np.diff(first).max() <= 1.1 * DP
        lo, hi = pts.min(axis=0) - layers * DP, pts.max(axis=0) + layers * DP
        gx, gy = np.meshgrid(np.arange(lo[0], hi[0], 0.2 * DP), np.arange(lo[1], hi[1], 0.2 * DP))
        probe = np.stack([gx.ravel(), gy.ravel()], axis=1)
        dist, side, beyond = polyline_distance(pts, probe)
        band = probe[(side > 0) & ~beyond & (dist <= (layers - 0.5) * DP)]
        nearest = np.array([np.min(np.linalg.norm(xy - p, axis=1)) for p in band])
        assert nearest.max() <= 0.75 * DP, band[np.argmax(nearest)]


def test_a_slope_is_as_smooth_as_a_flat_bed():
    """The first wall row of a 1:10 beach lies 1/2 dp under its line everywhere (the lattice
    layout put it anywhere in (0, 1] dp: steps one dp high every 10 dp), and the water next to
    it stands about 1/2 dp above the line, 1 dp from the wall, as over a flat bed (packing moves
    it by up to a tenth of dp: 0.39-0.49 dp)."""
    case = case_from_dict({"name": "beach", "end_time": 1.0, "numerics": {"dp": DP},
                           "geometry": {"walls": [{"name": "bed", "points": [[0, 0.3], [0, 0], [0.3, 0]]},
                                                  {"name": "beach", "points": _beach(1 / 10)}],
                                        "water": [{"box": [0, 0, 3.3, 0.15], "clip": True}]}})
    p = build_particles(case)
    beach = np.asarray(_beach(1 / 10))
    wall, fluid = p.pos[p.kind == WALL], p.pos[p.kind == FLUID]
    mid = lambda xy: xy[(xy[:, 0] > 0.6) & (xy[:, 0] < 1.5)]  # noqa: E731  over the slope, below the water
    dist_w, side_w, _ = polyline_distance(beach, mid(wall))
    first_row = dist_w[side_w > 0] < DP
    np.testing.assert_allclose(dist_w[side_w > 0][first_row], 0.5 * DP, rtol=1e-9)
    dist_f, side_f, _ = polyline_distance(beach, mid(fluid))
    assert np.all(side_f < 0)
    first = np.sort(dist_f)[:40]
    assert np.all((first > 0.35 * DP) & (first < 0.6 * DP)) and abs(first.mean() - 0.5 * DP) < 0.1 * DP
    gap = np.min(np.linalg.norm(fluid[:, None] - wall[None], axis=-1), axis=1)
    assert gap.min() >= 0.8 * DP


def test_pairs_within_finds_every_close_pair():
    rng = np.random.default_rng(3)
    a, b = rng.uniform(0, 1, (300, 2)), rng.uniform(-0.2, 1.2, (500, 2))
    i, j = pairs_within(a, b, 0.07)
    brute = np.argwhere(np.linalg.norm(a[:, None] - b[None], axis=-1) < 0.07)
    assert sorted(zip(i.tolist(), j.tolist())) == sorted(map(tuple, brute.tolist()))


def _sums(case, pos, kind):
    """Per water particle: the kernel sum sum_b dp^2 W_ab and |sum_b dp^2 grad W_ab| h over all
    particles and the mirror image of the water across its still-water level (brute force)."""
    water = pos[kind == FLUID]
    top = case.geometry.water[0].box[3]
    image = water[top - water[:, 1] < 3 * case.h] * [1, -1] + [0, 2 * top]
    others = np.concatenate([pos, image])
    r = water[:, None] - others[None]
    dist = np.linalg.norm(r, axis=-1)
    f = np.where(dist > 0, dwdr_numpy(dist, case.h) / np.maximum(dist, 1e-30), 0.0)
    grad = np.einsum("ab,abk->ak", f, r) * DP * DP
    return (w_numpy(dist, case.h).sum(axis=1) * DP * DP, np.linalg.norm(grad, axis=1) * case.h)


def test_packing_evens_out_the_water_next_to_a_slope():
    """Where the lattice meets the row along a 1:10 beach, the SPH sums are those of a lattice
    after packing: |sum V grad W| h from 0.15-0.3 to < 0.02, the kernel sum as in the open water
    within 1 %; the same particles, none closer than 0.8 dp to another or higher than the top row
    (unless it started higher), none
    moved further than 1 dp."""
    # at h/dp = sqrt 2: the 0.1 m of water holds open water 3h from both the bed and the surface
    # (at the default 1.7 none; there packing moves a few particles up to 2.3 dp, 99 % < 0.45 dp)
    raw = {"name": "beach", "end_time": 1.0, "numerics": {"dp": DP, "h_over_dp": 1.4142},
           "geometry": {"walls": [{"name": "bed", "points": [[0, 0.3], [0, 0], [0.3, 0]]},
                                  {"name": "beach", "points": _beach(1 / 10)}],
                        "water": [{"box": [0, 0, 1.8, 0.1], "clip": True}]}}
    before = build_particles(case_from_dict(raw, ["numerics.packing=false"]))
    case = case_from_dict(raw)
    after = build_particles(case)
    np.testing.assert_array_equal(before.kind, after.kind)
    fluid = after.kind == FLUID
    moved = np.linalg.norm(after.pos[fluid] - before.pos[fluid], axis=1)
    assert moved.max() < DP and moved.max() > 0.1 * DP
    beach = np.asarray(_beach(1 / 10))
    dist, side, _ = polyline_distance(beach, before.pos[fluid])
    x, y = before.pos[fluid].T
    band = (side < 0) & (dist < 3 * DP) & (x > 0.5) & (x < 1.5) & (y < 0.1 - 3 * case.h)
    open_water = (x < 0.25) & (y > 3 * case.h) & (y < 0.1 - 3 * case.h)
    shepard0, grad0 = _sums(case, before.pos, before.kind)
    shepard, grad = _sums(case, after.pos, after.kind)
    assert grad0[band].mean() > 0.1 and grad[band].max() < 0.02
    assert np.abs(shepard[band] / shepard[open_water].mean() - 1).max() < 0.01
    water = after.pos[fluid]
    gaps = np.linalg.norm(water[:, None] - after.pos[None], axis=-1)
    gaps[np.arange(len(water)), np.flatnonzero(fluid)] = np.inf
    assert gaps.min() > 0.8 * DP and np.all(water[:, 1] <= np.maximum(y, 0.1 - 0.5 * DP) + 1e-12)


def _wall_force(snap, sim) -> np.ndarray:
    """The force of the walls on the water (the momentum equation's pressure pairs), summed."""
    s, h, m = sim.solver, sim.case.h, sim.solver.mass
    pos, kind = snap["pos"].astype(np.float64), snap["kind"]
    pr = s.pressure(snap["drho"]) / (s.rho0 + snap["drho"]) ** 2
    fluid, wall = np.nonzero(kind == FLUID)[0], np.nonzero(kind != FLUID)[0]
    total = np.zeros(2)
    for chunk in np.array_split(fluid, max(1, len(fluid) // 200)):
        r = pos[chunk][:, None, :] - pos[wall][None, :, :]
        dist = np.linalg.norm(r, axis=2)
        f = dwdr_numpy(dist, h) / np.maximum(dist, 1e-30)
        total += np.einsum("ab,abk->k", -(m * m) * (pr[chunk][:, None] + pr[wall][None, :]) * f, r)
    return total


@pytest.mark.slow
@pytest.mark.parametrize("slope", [1 / 3, 1 / 10], ids=["1:3", "1:10"])
def test_water_at_rest_over_a_slope(slope):
    """A tank whose right side is a beach (mDBC, as the run-up cases), H = 10 dp, packed start
    (tsph.layout.packing): no particle inside a wall; the walls carry the water's weight (within 2 %,
    averaged over the residual acoustic oscillation); the motion left from the start decays.
    Measured (docs/smooth-walls.md), in % of sqrt(g H) over t = 2-3 s: 99th-percentile speed
    0.6-0.9 on 1:10, 1.0-1.6 on 1:3 (a slosh of the short tank, largest over its flat part; 0.6
    at t = 4 s), the fastest particle 0.7-1.1 and 1.0-2.5; without packing 5-8 (p99), a
    circulation up the slope along the bed that decays over tens of seconds."""
    H, toe = 0.1, 0.2
    top = 1.6 * H
    x_end = toe + top / slope
    raw = {"name": "slope_tank", "end_time": 3.0, "numerics": {"dp": DP}, "physics": {"boundary": "mdbc"},
           "geometry": {"walls": [{"name": "bed", "points": [[0, top], [0, 0], [toe, 0]]},
                                  {"name": "beach", "points": [[toe, 0], [x_end, top]]}],
                        "water": [{"box": [0, 0, x_end, H], "clip": True}]},
           "output": {"interval": 0.1}, "render": {"enabled": False}}
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    vmax, p99, force = [], [], []
    for k in range(30):
        assert sim.run(end_time=0.1 * (k + 1)).status == "ok"
        snap = sim.solver.snapshot()
        fluid = snap["kind"] == FLUID
        speed = np.linalg.norm(snap["vel"][fluid], axis=1)
        vmax.append(speed.max())
        p99.append(np.percentile(speed, 99))
        if k >= 19:
            force.append(_wall_force(snap, sim))
    weight = sim.solver.mass * sim.solver.n_fluid * 9.81
    fx, fy = np.mean(force, axis=0)
    assert fy == pytest.approx(weight, rel=0.02) and abs(fx) < 0.02 * weight
    pos = snap["pos"][fluid]
    beach = np.array([[toe, 0.0], [x_end, top]])
    dist, side, beyond = polyline_distance(beach, pos)
    assert np.all((side < 0) | beyond | (dist < 0.25 * DP)) and pos[:, 1].min() > 0.25 * DP
    scale = math.sqrt(9.81 * H)
    assert max(p99[20:]) < 0.025 * scale and max(vmax[20:]) < 0.04 * scale
    assert max(p99[20:]) < max(p99[:10])  # it does not grow


def _incline(rows=4, length=2.0, run_length=6.0, slope=0.1, friction=None, wall_viscosity=False, alpha=0.01):
    """A layer `rows` particles thick and `length` long on a straight incline (mDBC), at rest,
    hydrostatic normal to the slope, its far end `run_length` up the slope from the origin."""
    beta = math.atan(slope)
    t, n = np.array([math.cos(beta), math.sin(beta)]), np.array([-math.sin(beta), math.cos(beta)])
    pts = [[0.0, 0.0], list(run_length * t)]
    depth = rows * DP
    raw = {"name": "incline", "end_time": 1.0, "numerics": {"dp": DP},
           "physics": {"boundary": "mdbc", "wall_viscosity": wall_viscosity, "coefsound": 20.0, "alpha": alpha},
           "geometry": {"walls": [{"name": "incline", "points": pts}], "water": [{"box": [0, 0, 1, depth]}]},
           "friction": {"method": friction[0], "f": friction[1]} if friction else {}}
    case = case_from_dict(raw)
    init_taichi("cpu", 2, "f32")
    wall = wall_layout([(pts, 3)], DP)
    u = (run_length - length - 0.2) + (np.arange(round(length / DP)) + 0.5) * DP
    v = (np.arange(rows) + 0.5) * DP
    uu, vv = np.meshgrid(u, v, indexing="ij")
    fluid = uu.reshape(-1, 1) * t + vv.reshape(-1, 1) * n
    b = case.c0**2 * 1000.0 / 7.0
    p = 1000.0 * 9.81 * math.cos(beta) * (depth - vv.ravel())
    pos = np.concatenate([fluid, wall])
    kind = np.concatenate([np.full(len(fluid), FLUID), np.full(len(wall), WALL)]).astype(np.int32)
    drho = np.concatenate([1000.0 * ((1 + p / b) ** (1 / 7) - 1), np.zeros(len(wall))])
    parts = Particles(pos, kind, drho, 1000.0 * DP * DP, tuple(pos.min(axis=0) - 0.2), tuple(pos.max(axis=0) + 0.2),
                      ghost_offsets(case, pos, kind))
    return Solver(case, parts), t, beta


def _downhill(s, t, half=0.25):
    """Mean downhill speed and depth of the middle of the layer (within `half` of its median)."""
    snap = s.snapshot()
    fluid = snap["kind"] == FLUID
    along = snap["pos"][fluid] @ t
    mid = np.abs(along - np.median(along)) < half
    return -float(np.mean(snap["vel"][fluid][mid] @ t)), mid.sum() * DP * DP / (2 * half)


def test_a_layer_slides_down_a_frictionless_incline_at_g_sin_beta():
    """Without friction and without the wall's artificial viscosity, nothing brakes the layer:
    it accelerates at g sin(beta) (within 2 %).  The wall's artificial viscosity is a drag of
    its own (measured: 0.95 g sin(beta) for this 4-particle layer at c0 = 20 sqrt(g D), 0.91 at
    40 sqrt(g D): nu = alpha h c0 / 8), which also scales with dp."""
    rates = {}
    for wall_viscosity in (False, True):
        s, t, beta = _incline(length=0.6, run_length=4.0, wall_viscosity=wall_viscosity)
        times, speeds = [], []
        while s.time < 0.4:
            s.step()
            if s.steps % 50 == 0:
                times.append(s.time)
                speeds.append(_downhill(s, t, half=0.15)[0])
        rates[wall_viscosity] = np.polyfit(times, speeds, 1)[0] / (9.81 * math.sin(beta))
    assert rates[False] == pytest.approx(1.0, abs=0.02)
    assert rates[True] < 0.97


@pytest.mark.slow
@pytest.mark.parametrize("method", ["stepped", "smoothed"])
def test_friction_brings_a_sliding_layer_to_the_quadratic_laws_terminal_speed(method):
    """A layer of depth D on a 1:10 incline with bed friction f tends to the speed at which the
    bed stress balances the weight along the slope, 1/2 rho f U^2 = rho g D sin(beta)
    (U = 0.88 m/s here), as U tanh(t / tau), tau = U / (g sin beta) = 0.9 s.  A high internal
    viscosity (alpha = 0.5) makes the layer slide as one, so U is its speed; with alpha = 0.01
    the friction brakes the bottom rows and the upper ones slide over them (measured at 2.3 s:
    bottom row 0.93 U, top row 1.7 U)."""
    f = 0.1
    s, t, beta = _incline(friction=(method, f), alpha=0.5)
    while s.time < 2.0:
        s.step()
    speed, depth = _downhill(s, t)
    terminal = math.sqrt(2 * 9.81 * depth * math.sin(beta) / f)
    assert speed == pytest.approx(terminal, rel=0.04)
    assert depth > 3.0 * DP  # the middle of the layer is still a layer (it spreads: 4 dp at the start)


@pytest.mark.slow
def test_column_friction_brings_a_layer_to_the_terminal_speed_without_shearing_it():
    """Column friction at the wave runs' alpha = 0.01: the layer reaches the quadratic law's
    terminal speed sqrt(2 g D sin(beta) / f) as a whole; the near-bed variants shear it instead
    (bottom row 0.93 U, top row 1.7 U at 2.3 s), because they slow only the rows they reach."""
    f = 0.1
    s, t, beta = _incline(friction=("column", f), alpha=0.01)
    while s.time < 2.0:
        s.step()
    speed, depth = _downhill(s, t)
    terminal = math.sqrt(2 * 9.81 * depth * math.sin(beta) / f)
    assert speed == pytest.approx(terminal, rel=0.05)
    assert depth > 3.0 * DP

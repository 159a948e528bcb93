"""Particles from shapes: a validated `Case` -> the initial particle set (NumPy, host side).

* Water blocks are filled on the lattice (`tsph.sph.particles.lattice`) and start hydrostatic:
  P = rho0 g (y_surface - y), rho = rho0 (1 + P/B)^(1/gamma) (Tait inverted), so there is no
  settling transient.  Next to a slope one row is laid along it and the water near it is packed
  (`tsph.layout.packing`).
* The walls' particles and the mDBC ghost nodes come from `tsph.layout.walls`; the paddle's from
  `piston_particles`.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..case.sections import Case
from ..errors import CaseError
from ..sph.eos import density_deviation, tait_b
from .initial_wave import initial_wave, raised_nodes, wave_pressure, wave_velocity
from .packing import BAND, pack
from ..sph.particles import BYTES_PER_PARTICLE, FLUID, PISTON, WALL, Particles, lattice, list_capacity
from .walls import (Segment, behind_walls, case_chains, ghost_offsets, near_any, polyline_distance, segment_spacing,
                    wall_layout)

# ----------------------------------------------------------------------------- the particle set
def estimate_particles(case: Case) -> int:
    return sum(_estimate_kinds(case))


ESTIMATE_SAMPLES = 40_000  # lattice nodes per water block at most that the fluid count is estimated on


def _estimate_kinds(case: Case) -> tuple[int, int]:
    """About how many fluid and wall particles the case lays: each water block's area times the
    part of it in the water (what a clipped block keeps above a beach, measured on a lattice of at
    most ESTIMATE_SAMPLES nodes), over dp^2."""
    dp, chains = case.numerics.dp, case_chains(case)
    fluid = 0.0
    for w in case.geometry.water:
        area = (w.box[2] - w.box[0]) * (w.box[3] - w.box[1])
        step = max(dp, math.sqrt(area / ESTIMATE_SAMPLES))
        sample = lattice(*w.box, step)
        if len(sample):
            inside = ~behind_walls(chains, sample, clearance=0.5 * dp)
            if case.wavemaker.kind != "none":
                inside &= sample[:, 0] > case.paddle_face + 0.5 * dp
            fluid += area * np.count_nonzero(inside) / len(sample) / dp**2
    wave = initial_wave(case)
    fluid += wave.volume / dp**2 if wave else 0.0
    walls = 0.0
    for wall in case.geometry.walls:
        pts = np.asarray(wall.points, dtype=float)
        walls += np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)) / dp * wall.layers + 4 * wall.layers**2
    return int(fluid), int(walls)


def memory_bytes(case: Case) -> int:
    """About the memory a run of the case takes: the particle state (`BYTES_PER_PARTICLE`) and,
    with numerics.neighbour_list, a list row per particle and, on mDBC walls, one per wall
    particle for the ghost nodes (`tsph.sph.grid.NeighbourList`)."""
    fluid, walls = _estimate_kinds(case)
    numerics = case.numerics
    total = (fluid + walls) * BYTES_PER_PARTICLE * (2 if numerics.precision == "f64" else 1)
    if numerics.neighbour_list:
        row = 4 * list_capacity(numerics.h_over_dp * (2.0 + numerics.neighbour_skin), 1.0)  # i32 indices
        total += (fluid + walls) * row + (walls * row if case.physics.boundary == "mdbc" else 0)
    return int(total)


def memory_limit_bytes() -> int:
    """Half the memory available now (Linux /proc/meminfo), else half the physical memory."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024 // 2
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2
    except (ValueError, OSError):
        return 8 << 30


def check_capacity(case: Case, limit_bytes: int | None = None) -> int:
    """Refuse, before allocating anything, a particle count this machine cannot hold."""
    n = estimate_particles(case)
    limit = memory_limit_bytes() if limit_bytes is None else limit_bytes
    need = memory_bytes(case)
    if need > limit:
        raise CaseError(
            f"numerics.dp = {case.numerics.dp:g}: the case needs about {n:,} particles "
            f"(~{need / 2**20:,.0f} MiB), more than this machine can hold "
            f"(at most ~{int(n * limit / need):,} particles); raise numerics.dp")
    return n


def piston_particles(case: Case) -> np.ndarray:
    """The paddle: `layers` lattice columns behind its face (`Case.paddle_face`), from the bed up `height`."""
    wm = case.wavemaker
    if wm.kind == "none":
        return np.zeros((0, 2))
    dp, face = case.numerics.dp, case.paddle_face
    xy = lattice(face - wm.layers * dp, wm.bed_y, face, wm.bed_y + wm.height, dp)
    inside = (xy[:, 0] < face) & (xy[:, 0] > face - wm.layers * dp) & (xy[:, 1] > wm.bed_y)
    return xy[inside]


def _in_the_water(case: Case, xy: np.ndarray, block: int) -> np.ndarray:
    """Which points of water block `block` lie in the water: not behind a wall nor within
    dp/2 of its line (the walls taken as chains: under a beach's toe is behind it), not behind the
    paddle.  Water deep behind a wall (beyond its rows) or behind the paddle is an error unless the
    block is clipped; a block whose bottom lies below all the water it holds (a box reaching under
    the bed) is an error always: its height is the still depth the speed of sound is set from."""
    w, dp = case.geometry.water[block], case.numerics.dp
    for wall in case.geometry.walls:
        dist, side, beyond = polyline_distance(wall.points, xy)
        deep = (side > 0) & ~beyond & (dist >= wall.layers * dp)
        if np.any(deep) and not w.clip:
            x, y = xy[np.argmax(deep)]
            raise CaseError(
                f"geometry.water[{block}].box = {list(w.box)}: water lies outside the tank "
                f"(point ({x:.4g}, {y:.4g}) is behind wall {wall.name!r})")
    keep = ~behind_walls(case_chains(case), xy, clearance=0.5 * dp * (1 - 1e-6))
    if case.wavemaker.kind != "none":  # no water behind or inside the paddle
        behind = xy[:, 0] < case.paddle_face - 0.5 * dp
        if np.any(behind) and not w.clip:
            raise CaseError(f"geometry.water[{block}].box = {list(w.box)}: water lies behind the paddle "
                            f"(its face stands at x = {case.paddle_face:.4g} m); start the box at x >= {case.paddle_face:.4g}")
        keep &= xy[:, 0] > case.paddle_face + 0.5 * dp * (1 - 1e-6)
    if np.any(keep) and xy[keep, 1].min() > w.box[1] + 1.5 * dp:
        raise CaseError(f"geometry.water[{block}].box = {list(w.box)}: its bottom y = {w.box[1]:g} m lies "
                        f"{xy[keep, 1].min() - 0.5 * dp - w.box[1]:.4g} m below the water it holds (behind the walls "
                        f"from y = {xy[keep, 1].min() - 0.5 * dp:.4g} m); start the box on the bed: the still depth "
                        "(and the speed of sound from it) is the box's height")
    return keep


SLOPE_CLEARANCE = 1.0  # [dp] lattice water this close to a slope gives way to the row along it
ROW_CLEARANCE = 0.5  # [dp] ... and this close to a particle of that row
PACK_CLEARANCE = 0.25  # [dp] packing moves no water nearer a wall's line than this (the row along a
                       # slope, laid 1/2 dp off it, settles 0.39-0.49 dp off)


def _slope_rows(slopes: list[Segment], box, dp: float) -> np.ndarray:
    """Water particles in one row along each sloped segment, 1/2 dp off its line on the fluid
    side and at the wall rows' spacing (`_strip`), inside the water box: so the water next to a
    slope stands 1 dp from the first wall row, as on a flat bed, and not on a staircase of
    lattice nodes 1/2-3/2 dp off the line."""
    x0, y0, x1, y1 = box
    rows = []
    for seg in slopes:
        xy = seg.a + segment_spacing(seg, dp)[:, None] * seg.t - 0.5 * dp * seg.n
        rows.append(xy[(xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1 - 0.25 * dp)])
    return np.concatenate(rows)


def _clear_of(xy: np.ndarray, slopes: list[Segment], row: np.ndarray, dp: float) -> np.ndarray:
    """Lattice nodes further than SLOPE_CLEARANCE dp from every sloped segment and ROW_CLEARANCE dp
    from every particle of the rows along them."""
    return ~_near_slopes(xy, slopes, SLOPE_CLEARANCE * dp) & ~near_any(xy, row, ROW_CLEARANCE * dp)


def _near_slopes(xy: np.ndarray, slopes: list[Segment], reach: float, past_ends: float = 0.0) -> np.ndarray:
    """Which points lie closer than `reach` to the line of a sloped segment, between its ends
    (or up to `past_ends` beyond them)."""
    near = np.zeros(len(xy), dtype=bool)
    for seg in slopes:
        u, v = seg.local(xy, seg.a)
        near |= (u >= -past_ends) & (u <= seg.length + past_ends) & (np.abs(v) < reach)
    return near


def _check_stroke(case: Case, stroke: tuple[float, float], wall_xy: np.ndarray, fluid_xy: np.ndarray) -> None:
    """The paddle's stroke must fit the flume: its back stroke stays over the bed, its forward
    stroke inside the water."""
    wm, dp = case.wavemaker, case.numerics.dp
    back, front = case.paddle_face - stroke[0], case.paddle_face + stroke[1]
    bed_end = float(wall_xy[:, 0].min()) if len(wall_xy) else case.paddle_face
    if back < bed_end + wm.layers * dp:
        raise CaseError(f"wavemaker: the paddle's back stroke reaches x = {back:.4g} m, so the bed must reach "
                        f"x <= {back - wm.layers * dp:.4g} m behind it (it ends at x = {bed_end:.4g} m); extend the bed "
                        "or lower the wave height")
    water_end = float(fluid_xy[:, 0].max())
    if front > water_end - dp:
        raise CaseError(f"wavemaker: the paddle's forward stroke reaches x = {front:.4g} m, beyond the water "
                        f"(which ends at x = {water_end:.4g} m); the stroke is larger than the flume")


def build_particles(case: Case, stroke: tuple[float, float] = (0.0, 0.0)) -> Particles:
    """The initial particles; `stroke` (how far the paddle goes behind and ahead of its rest
    position, `PistonMotion.stroke_range`) widens the domain."""
    check_capacity(case)
    dp, physics = case.numerics.dp, case.physics
    b_coef = tait_b(case.c0, physics.rho0, physics.gamma)

    walls = [(w.points, w.layers) for w in case.geometry.walls]
    wall_xy = wall_layout(walls, dp) if walls else np.zeros((0, 2))
    piston_xy = piston_particles(case)
    if len(piston_xy) and len(wall_xy):  # the paddle replaces wall particles it covers
        wall_xy = wall_xy[~near_any(wall_xy, piston_xy, 0.5 * dp)]

    wave, chains = initial_wave(case), case_chains(case)
    fluid_blocks, surfaces, raised = [], [], []
    slopes = [Segment(np.asarray(a, float), np.asarray(b, float)) for wall in case.geometry.walls
              for a, b in zip(wall.points[:-1], wall.points[1:])]
    slopes = [s for s in slopes if not s.on_lattice(dp)]  # the segments whose rows are their own
    for i, w in enumerate(case.geometry.water):
        xy = lattice(*w.box, dp)
        xy = xy[_in_the_water(case, xy, i)]
        if slopes:  # next to a slope: one row along it, 1/2 dp off the line, replaces the lattice
            row = _slope_rows(slopes, w.box, dp)
            row = row[_in_the_water(case, row, i)]
            xy = np.concatenate([row, xy[_clear_of(xy, slopes, row, dp)]])
        up = np.zeros((0, 2))
        if wave is not None and w.box[3] == case.still_level:  # the wave's water over the still level
            up = raised_nodes(wave, w.box, dp)
            up = up[~behind_walls(chains, up, clearance=0.5 * dp * (1 - 1e-6))]
        fluid_blocks.append(np.concatenate([xy, up]))
        surfaces.append(np.full(len(xy) + len(up), w.box[3]))
        raised.append(np.arange(len(xy) + len(up)) >= len(xy))
    fluid_xy = np.concatenate(fluid_blocks)
    if len(fluid_xy) == 0:
        raise CaseError("geometry.water: the water blocks hold no particle at this dp")
    surface = np.concatenate(surfaces)
    if len(piston_xy) and max(stroke) > 0.0:
        _check_stroke(case, stroke, wall_xy, fluid_xy)

    def hydrostatic_drho(depth):
        p = physics.rho0 * physics.gravity * np.clip(depth, 0.0, None)
        return density_deviation(p, physics.rho0, b_coef, physics.gamma)

    # boundary particles under water start at the pressure of the water above them
    solid_xy = np.concatenate([wall_xy, piston_xy])
    solid_kind = np.concatenate([np.full(len(wall_xy), WALL), np.full(len(piston_xy), PISTON)])
    solid_surface = np.full(len(solid_xy), -np.inf)
    for w in case.geometry.water:
        under = (solid_xy[:, 0] >= w.box[0] - 0.5 * dp) & (solid_xy[:, 0] <= w.box[2] + 0.5 * dp)
        solid_surface[under] = np.maximum(solid_surface[under], w.box[3])
    wet = np.isfinite(solid_surface)
    solid_drho = np.where(wet, hydrostatic_drho(np.where(wet, solid_surface, 0.0) - solid_xy[:, 1]), 0.0)
    if slopes and case.numerics.packing:  # the seam between lattice and slope rows, evened out
        fluid_xy = pack(fluid_xy, surface, solid_xy, solid_surface, _near_slopes(fluid_xy, slopes, BAND * dp, BAND * dp),
                        case.h, dp, blocked=lambda xy: behind_walls(chains, xy, clearance=PACK_CLEARANCE * dp))

    fluid_drho = hydrostatic_drho(surface - fluid_xy[:, 1])
    vel = np.zeros((len(fluid_xy) + len(solid_xy), 2))
    if wave is not None:  # its pressure and velocities in the blocks it stands on
        on = surface == case.still_level
        fluid_drho[on] = density_deviation(wave_pressure(case, wave, fluid_xy[on]), physics.rho0, b_coef, physics.gamma)
        vel[:len(fluid_xy)][on] = wave_velocity(case, wave, fluid_xy[on])
    pos = np.concatenate([fluid_xy, solid_xy])
    kind = np.concatenate([np.full(len(fluid_xy), FLUID), solid_kind]).astype(np.int32)
    drho = np.concatenate([fluid_drho, solid_drho])
    wave_mask = np.concatenate([*raised, np.zeros(len(solid_xy), bool)]) if wave is not None else None
    lo, hi = _domain(case, pos, stroke)
    outside = np.any((pos < lo) | (pos > hi), axis=1)
    if np.any(outside[kind == FLUID]):
        x, y = pos[np.argmax(outside & (kind == FLUID))]
        raise CaseError(f"geometry.water: water at ({x:.4g}, {y:.4g}) lies outside domain "
                        f"[{lo[0]:.4g}, {hi[0]:.4g}] x [{lo[1]:.4g}, {hi[1]:.4g}]")
    keep = ~outside  # boundary particles outside an explicit domain are simply not needed
    pos, kind = pos[keep], kind[keep]
    ghost = ghost_offsets(case, pos, kind) if physics.boundary == "mdbc" else None
    return Particles(pos, kind, drho[keep], physics.rho0 * dp * dp, lo, hi, ghost, vel=vel[keep],
                     wave=None if wave_mask is None else wave_mask[keep])


def _domain(case: Case, pos: np.ndarray, stroke: tuple[float, float] = (0.0, 0.0)) -> tuple[tuple[float, float], tuple[float, float]]:
    d = case.domain
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    lo[0] -= stroke[0]  # the paddle moves back and forth
    hi[0] += stroke[1]
    size = hi - lo
    pad = np.maximum(d.margin * size, 4.0 * case.h)
    auto_lo = lo - pad
    auto_hi = hi + pad + np.array([0.0, d.headroom * size[1]])
    lo = np.array(d.min, dtype=float) if d.min is not None else auto_lo
    hi = np.array(d.max, dtype=float) if d.max is not None else auto_hi
    if np.any(hi <= lo):
        raise CaseError(f"domain: max {hi.tolist()} must exceed min {lo.tolist()} in x and y")
    return (float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))

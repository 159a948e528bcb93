"""Particles from shapes: a validated `Case` -> the initial particle set (NumPy, host side).

Every particle sits on one lattice of spacing dp with nodes at ((i + 1/2) dp, (j + 1/2) dp), so
water blocks and walls whose lines lie on multiples of dp fit together without gaps.

* Water blocks are filled on the lattice and start hydrostatic: P = rho0 g (y_surface - y),
  rho = rho0 (1 + P/B)^(1/gamma) (Tait inverted), so there is no settling transient.
* A wall is a polyline with the fluid on its LEFT.  Its boundary particles lie in `layers`
  rows on the solid (right) side of each segment (`wall_layout`): on horizontal and vertical
  segments the lattice nodes of that band; on any other slope rows along the segment itself,
  (k + 1/2) dp from the line at a spacing as close to dp as its length allows, so a beach is
  as smooth as a flat bed instead of a staircase of dp-high steps (which the 1-3 particle
  thick swash had to climb).  Joins and open ends are closed by caps.
* For the mDBC boundary (`physics.boundary = "mdbc"`) each boundary particle has a ghost
  node: its mirror image across the nearest wall line (across the vertex at a corner, across
  the face for the paddle), stored as the offset ghost - position.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .case import Case, CaseError
from .packing import BAND, pack
from .eos import density_deviation, tait_b

FLUID, WALL, PISTON = 0, 1, 2
EXCLUDED = 3  # a fluid particle that left the domain or the density band: out of the physics, counted
BYTES_PER_PARTICLE = 400  # device fields (~200 B at f32, twice at f64) + host copies; generous


@dataclass
class Particles:
    pos: np.ndarray  # (n, 2) float64
    kind: np.ndarray  # (n,) int32: FLUID, WALL or PISTON
    drho: np.ndarray  # (n,) float64: rho - rho0
    mass: float
    domain_lo: tuple[float, float]
    domain_hi: tuple[float, float]
    ghost: np.ndarray | None = None  # (n, 2) mDBC ghost node - position (zero for fluid); None without mDBC

    @property
    def n(self) -> int:
        return len(self.kind)

    @property
    def n_fluid(self) -> int:
        return int(np.count_nonzero(self.kind == FLUID))

    @property
    def n_boundary(self) -> int:
        return self.n - self.n_fluid


# ----------------------------------------------------------------------------- polylines
def _segments(points) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, dtype=float)
    return pts[:-1], pts[1:]


def polyline_distance(points, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distance of each point in xy (N, 2) to the polyline, the signed side (+1 solid = right of
    travel, -1 fluid = left) and whether the nearest point lies beyond an open end."""
    dist, side, beyond, _ = polyline_projection(points, xy)
    return dist, side, beyond


def _segment_projection(points, xy: np.ndarray):
    """Each point of xy (N, 2) against each segment of the polyline: the segment vectors d (S, 2)
    and their squared lengths (S,), the unclipped segment parameter t (N, S), the nearest point
    on the segment (N, S, 2), its squared distance (N, S) and the index k of the nearest segment (N,)."""
    a, b = _segments(points)
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    if np.any(length2 == 0.0):
        raise CaseError("polyline has two equal consecutive points")
    rel = xy[:, None, :] - a[None, :, :]  # (N, S, 2)
    t = np.einsum("nsk,sk->ns", rel, d) / length2
    near = a[None] + np.clip(t, 0.0, 1.0)[..., None] * d[None]
    dist2 = np.sum((xy[:, None, :] - near) ** 2, axis=-1)
    return d, length2, t, near, dist2, np.argmin(dist2, axis=1)


def polyline_projection(points, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """`polyline_distance`, and the arc length along the polyline of each point's nearest point."""
    d, length2, t, near, dist2, k = _segment_projection(points, xy)
    rows = np.arange(len(xy))
    tk = t[rows, k]
    normal = np.stack([d[:, 1], -d[:, 0]], axis=1) / np.sqrt(length2)[:, None]  # solid side
    s = len(d)
    at_start, at_end = tk <= 0.0, tk >= 1.0
    # pseudo-normal at interior vertices: the sum of the two adjacent segment normals
    pn = normal[k].copy()
    inner_start = at_start & (k > 0)
    inner_end = at_end & (k < s - 1)
    pn[inner_start] += normal[k[inner_start] - 1]
    pn[inner_end] += normal[k[inner_end] + 1]
    side = np.sign(np.einsum("nk,nk->n", xy - near[rows, k], pn))
    beyond = (at_start & (k == 0)) | (at_end & (k == s - 1))
    seg_length = np.sqrt(length2)
    arc = np.concatenate([[0.0], np.cumsum(seg_length)])[k] + np.clip(tk, 0.0, 1.0) * seg_length[k]
    return np.sqrt(dist2[rows, k]), side, beyond, arc


def polyline_point(points, arc: float) -> np.ndarray:
    """The point at arc length `arc` along the polyline (clamped to its ends)."""
    pts = np.asarray(points, dtype=float)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return np.array([np.interp(arc, cum, pts[:, 0]), np.interp(arc, cum, pts[:, 1])])


def _lattice(x0: float, y0: float, x1: float, y1: float, dp: float) -> np.ndarray:
    """Lattice nodes ((i+1/2)dp, (j+1/2)dp) inside [x0, x1] x [y0, y1]."""
    eps = 1e-9 * dp
    i = np.arange(math.ceil((x0 - eps) / dp - 0.5), math.floor((x1 + eps) / dp - 0.5) + 1)
    j = np.arange(math.ceil((y0 - eps) / dp - 0.5), math.floor((y1 + eps) / dp - 0.5) + 1)
    gx, gy = np.meshgrid((i + 0.5) * dp, (j + 0.5) * dp, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


MIN_GAP = 0.5  # [dp] near a join, a wall particle closer than this to one of another row is left out


@dataclass(frozen=True)
class _Segment:
    """One straight piece of a wall polyline, in its own frame: tangent t along the travel,
    normal n into the solid (right of travel)."""
    a: np.ndarray
    b: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.b - self.a))

    @property
    def t(self) -> np.ndarray:
        return (self.b - self.a) / self.length

    @property
    def n(self) -> np.ndarray:
        t = self.t
        return np.array([t[1], -t[0]])

    @property
    def axis_aligned(self) -> bool:
        return bool(min(abs(self.t[0]), abs(self.t[1])) < 1e-12)

    def local(self, xy: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(along t, along n) of points xy relative to `origin`."""
        rel = xy - origin
        return rel @ self.t, rel @ self.n

    def in_strip(self, xy: np.ndarray, reach: float, eps: float) -> np.ndarray:
        """Points inside the band this segment's own rows fill: along it, 0 < depth < reach."""
        u, v = self.local(xy, self.a)
        return (u >= -eps) & (u <= self.length + eps) & (v > eps) & (v < reach - eps)


def _along(seg: _Segment, dp: float) -> np.ndarray:
    """Positions (i + 1/2) L/m along the segment, m = round(L/dp): the spacing closest to dp
    that its length L allows (wall rows and the water row beside a slope share it)."""
    m = max(1, round(seg.length / dp))
    return (np.arange(m) + 0.5) * (seg.length / m)


def _within(xy: np.ndarray, others: np.ndarray, radius: float) -> np.ndarray:
    """Which points of xy lie closer than `radius` to any point of `others` (in chunks, so the
    distance matrix stays small)."""
    near = np.zeros(len(xy), dtype=bool)
    for chunk in np.array_split(others, max(1, len(others) // 256)):
        if len(chunk):
            near |= np.min(np.linalg.norm(xy[:, None] - chunk[None], axis=-1), axis=1) < radius
    return near


def _lattice_near(seg: _Segment, corner: np.ndarray, across: np.ndarray, reach: float, dp: float) -> np.ndarray:
    """Lattice nodes of the bounding box of the parallelogram corner + [0, 1] across + [0, reach] n."""
    box = np.array([corner, corner + across, corner + reach * seg.n, corner + across + reach * seg.n])
    lo, hi = box.min(axis=0) - dp, box.max(axis=0) + dp
    return _lattice(lo[0], lo[1], hi[0], hi[1], dp)


def _strip(seg: _Segment, layers: int, dp: float) -> np.ndarray:
    """The segment's own rows.  Horizontal and vertical segments: the lattice nodes of the band
    (they fit the water's lattice, as a flat bed and a tank always did); any other slope: rows
    along the segment itself, at spacing L/m as close to dp as the length allows, row k at
    (k + 1/2) dp from the line, so a slope is as smooth as a flat bed."""
    reach, eps = layers * dp, 1e-9 * dp
    if seg.axis_aligned:
        cand = _lattice_near(seg, seg.a, seg.b - seg.a, reach, dp)
        return cand[seg.in_strip(cand, reach, eps)]
    v = (np.arange(layers) + 0.5) * dp
    uu, vv = np.meshgrid(_along(seg, dp), v, indexing="ij")
    return seg.a + uu.reshape(-1, 1) * seg.t + vv.reshape(-1, 1) * seg.n


def _cap(seg: _Segment, end: np.ndarray, out: np.ndarray, layers: int, dp: float) -> np.ndarray:
    """A square `layers * dp` past the segment's end `end` (outward direction `out`), on its solid
    side: lattice nodes for a horizontal or vertical segment, rows in its frame otherwise."""
    reach, eps = layers * dp, 1e-9 * dp
    if seg.axis_aligned:
        cand = _lattice_near(seg, end, reach * out, reach, dp)
        along, perp = (cand - end) @ out, (cand - end) @ seg.n
        return cand[(along > 0) & (along < reach - eps) & (perp > 0) & (perp < reach - eps)]
    k = (np.arange(layers) + 0.5) * dp
    kk, ll = np.meshgrid(k, k, indexing="ij")
    return end + kk.reshape(-1, 1) * out + ll.reshape(-1, 1) * seg.n


def _arc_fill(s1: _Segment, s2: _Segment, layers: int, dp: float) -> np.ndarray:
    """The wedge between the rows of s1 (ending at the vertex) and s2 (starting there) where the
    wall turns toward the fluid: on each row's radius (k + 1/2) dp around the vertex, particles
    spaced ~dp along the arc from s1's normal to s2's (none where the arc is under 0.3 dp: the
    rows on either side are then at most 1.3 dp apart)."""
    theta = math.atan2(s1.n[0] * s2.n[1] - s1.n[1] * s2.n[0], s1.n @ s2.n)
    out = []
    for k in range(layers):
        r = (k + 0.5) * dp
        m = round(abs(theta) * r / dp + 0.2)
        for phi in (np.arange(m) + 0.5) * (theta / m) if m else ():
            c, s = math.cos(phi), math.sin(phi)
            out.append(s1.b + r * np.array([c * s1.n[0] - s * s1.n[1], s * s1.n[0] + c * s1.n[1]]))
    return np.array(out).reshape(-1, 2)


def wall_layout(polylines, dp: float) -> np.ndarray:
    """Boundary particles of all walls together, `polylines` a list of (points, layers): each
    segment's rows (`_strip`), the joins closed, sorted by (x, y).

    * A join is an interior vertex, or the end of one polyline where the next starts (a bed and
      a beach with different friction).  Where the wall turns toward the fluid there (the solid
      side is reflex: a tank's corner seen from inside, the toe of a beach), the two segments'
      rows leave a wedge between them: on horizontal and vertical walls it is filled with the
      lattice nodes of both segments' square caps (`layers * dp` past the vertex; clipped to
      `layers * dp` of an interior vertex, a rounded corner, as the lattice layout always
      did), on slopes with rows along arcs around the vertex (`_arc_fill`).  Where the wall
      turns away (a crest), the rows overlap instead.
    * An open end gets a square cap `layers * dp` long.
    * Cap particles inside another segment's rows are left out; near any vertex, a particle
      closer than MIN_GAP dp to an accepted one of another row or cap is left out (so at
      joins no pair is closer than that, and each left-out particle has a neighbour within
      it: no hole); exact duplicates (lattice nodes shared by two walls) are one particle.
    On horizontal and vertical walls this gives exactly the lattice nodes of the layout before
    conformal walls existed (same positions, same order)."""
    eps = 1e-9 * dp
    chains = []
    for points, layers in polylines:
        pts = np.asarray(points, dtype=float)
        chains.append(([_Segment(pts[k], pts[k + 1]) for k in range(len(pts) - 1)], layers, pts))
    segments, rows, groups, fills, caps = [], [], [], [], []
    joins = []  # (incoming segment, outgoing segment, layers, interior)
    for segs, layers, pts in chains:
        first = len(segments)
        for seg in segs:
            rows.append(_strip(seg, layers, dp))
            groups.append(len(segments))
            segments.append((seg, layers * dp))
        joins += [(segs[k], segs[k + 1], layers, True) for k in range(len(segs) - 1)]
        # a thin wall: rows of one segment that reach past the polyline's other face
        for r in range(first, len(segments)):
            dist, side, beyond = polyline_distance(pts, rows[r])
            rows[r] = rows[r][~((side < 0) & ~beyond)]
    ends_joined, starts_joined = set(), set()
    for a, (segs_a, layers_a, _) in enumerate(chains):
        for b, (segs_b, layers_b, _) in enumerate(chains):
            if a != b and b not in starts_joined and np.allclose(segs_a[-1].b, segs_b[0].a, rtol=0, atol=eps):
                joins.append((segs_a[-1], segs_b[0], max(layers_a, layers_b), False))
                ends_joined.add(a)
                starts_joined.add(b)
                break
    for s1, s2, layers, interior in joins:
        reach, v = layers * dp, s1.b
        if s1.t[0] * s2.t[1] - s1.t[1] * s2.t[0] <= 1e-12:
            continue  # straight on, or turning away from the fluid: the rows overlap
        if s1.axis_aligned and s2.axis_aligned:
            for seg, out in ((s1, s1.t), (s2, -s2.t)):
                c = _cap(seg, v, out, layers, dp)
                caps.append(c[np.linalg.norm(c - v, axis=1) < reach - eps] if interior else c)
        else:
            fills.append(_arc_fill(s1, s2, layers, dp))
    for k, (segs, layers, _) in enumerate(chains):  # open ends
        if k not in starts_joined:
            caps.append(_cap(segs[0], segs[0].a, -segs[0].t, layers, dp))
        if k not in ends_joined:
            caps.append(_cap(segs[-1], segs[-1].b, segs[-1].t, layers, dp))
    for c in caps:  # a cap inside another segment's rows is covered by them
        inside = np.zeros(len(c), dtype=bool)
        for seg, reach in segments:
            inside |= seg.in_strip(c, reach, eps)
        rows.append(c[~inside])
        groups.append(len(groups))
    for c in fills:
        rows.append(c)
        groups.append(len(groups))
    xy = np.concatenate(rows) if rows else np.zeros((0, 2))
    group = np.concatenate([np.full(len(r), g) for r, g in zip(rows, groups)]) if rows else np.zeros(0, int)
    xy, group = _prune_joins(xy, group, [s for s, _ in segments], max(r for _, r in segments) + 2 * dp, MIN_GAP * dp)
    return np.unique(xy, axis=0)  # exact duplicates once; sorted by x, then y


def _prune_joins(xy, group, segments, radius: float, gap: float):
    """Near the segments' ends (within `radius`), drop each particle, in order, that lies within
    `gap` of an already kept particle of another group (or exactly on any kept one)."""
    to_end = np.full(len(xy), np.inf)
    for s in segments:
        to_end = np.minimum(to_end, np.minimum(np.linalg.norm(xy - s.a, axis=1), np.linalg.norm(xy - s.b, axis=1)))
    near = np.nonzero(to_end < radius)[0]
    keep = np.ones(len(xy), dtype=bool)
    cells: dict[tuple[int, int], list[int]] = {}  # kept particles by cell of size `gap`
    for i in near:
        cx, cy = (int(c) for c in np.floor(xy[i] / gap))
        close = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for j in cells.get((cx + dx, cy + dy), ())]
        if close:
            d = np.linalg.norm(xy[close] - xy[i], axis=1)
            if np.any((d < gap) & (group[close] != group[i])) or np.any(d == 0.0):
                keep[i] = False
                continue
        cells.setdefault((cx, cy), []).append(i)
    return xy[keep], group[keep]


def wall_particles(points, layers: int, dp: float) -> np.ndarray:
    """The boundary particles of one wall polyline alone (`wall_layout`)."""
    return wall_layout([(points, layers)], dp)


def ghost_offsets(case: Case, pos: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """mDBC ghost nodes (English et al. 2022) as offsets from each boundary particle: the mirror
    image 2q - p of p across its nearest point q on any wall line (a vertex at a corner, so the
    ghost lies in the fluid along the corner's bisector), or across the paddle face x0."""
    off = np.zeros_like(pos)
    wall = np.where(kind == WALL)[0]
    if len(wall) and case.geometry.walls:
        xy, rows = pos[wall], np.arange(len(wall))
        best = np.full(len(wall), np.inf)
        for w in case.geometry.walls:
            *_, near, dist2, k = _segment_projection(w.points, xy)
            closer = dist2[rows, k] < best
            best[closer] = dist2[rows, k][closer]
            off[wall[closer]] = 2.0 * (near[rows, k][closer] - xy[closer])
    piston = kind == PISTON
    off[piston, 0] = 2.0 * (case.wavemaker.x0 - pos[piston, 0])
    return off


# ----------------------------------------------------------------------------- the particle set
def estimate_particles(case: Case) -> int:
    dp = case.numerics.dp
    n = sum((w.box[2] - w.box[0]) * (w.box[3] - w.box[1]) for w in case.geometry.water) / dp**2
    for wall in case.geometry.walls:
        pts = np.asarray(wall.points, dtype=float)
        n += np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)) / dp * wall.layers + 4 * wall.layers**2
    return int(n)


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
    per = BYTES_PER_PARTICLE * (2 if case.numerics.precision == "f64" else 1)
    if n * per > limit:
        raise CaseError(
            f"numerics.dp = {case.numerics.dp:g}: the case needs about {n:,} particles "
            f"(~{n * per / 2**20:,.0f} MiB), more than this machine can hold "
            f"(at most ~{limit // per:,} particles); raise numerics.dp")
    return n


def piston_particles(case: Case) -> np.ndarray:
    """The paddle: `layers` lattice columns behind its face x0, from the bed up `height`."""
    wm = case.wavemaker
    if wm.kind == "none":
        return np.zeros((0, 2))
    dp = case.numerics.dp
    xy = _lattice(wm.x0 - wm.layers * dp, wm.bed_y, wm.x0, wm.bed_y + wm.height, dp)
    inside = (xy[:, 0] < wm.x0) & (xy[:, 0] > wm.x0 - wm.layers * dp) & (xy[:, 1] > wm.bed_y)
    return xy[inside]


def _in_the_water(case: Case, xy: np.ndarray, block: int) -> np.ndarray:
    """Which points of water block `block` lie in the water: not behind a wall nor within
    dp/2 of its line, not behind the paddle.  Water deep behind a wall (beyond its rows) is an
    error unless the block is clipped."""
    w, dp = case.geometry.water[block], case.numerics.dp
    keep = np.ones(len(xy), dtype=bool)
    for wall in case.geometry.walls:
        dist, side, beyond = polyline_distance(wall.points, xy)
        behind = (side > 0) & ~beyond
        deep = behind & (dist >= wall.layers * dp)
        if np.any(deep) and not w.clip:
            x, y = xy[np.argmax(deep)]
            raise CaseError(
                f"geometry.water[{block}].box = {list(w.box)}: water lies outside the tank "
                f"(point ({x:.4g}, {y:.4g}) is behind wall {wall.name!r})")
        keep &= ~behind & ~(dist < 0.5 * dp * (1 - 1e-6))
    if case.wavemaker.kind != "none":  # no water behind or inside the paddle
        keep &= xy[:, 0] > case.wavemaker.x0 + 0.5 * dp * (1 - 1e-6)
    return keep


SLOPE_CLEARANCE = 1.0  # [dp] lattice water this close to a slope gives way to the row along it
ROW_CLEARANCE = 0.5  # [dp] ... and this close to a particle of that row


def _slope_rows(slopes: list[_Segment], box, dp: float) -> np.ndarray:
    """Water particles in one row along each sloped segment, 1/2 dp off its line on the fluid
    side and at the wall rows' spacing (`_strip`), inside the water box: so the water next to a
    slope stands 1 dp from the first wall row, as on a flat bed, and not on a staircase of
    lattice nodes 1/2-3/2 dp off the line."""
    x0, y0, x1, y1 = box
    rows = []
    for seg in slopes:
        xy = seg.a + _along(seg, dp)[:, None] * seg.t - 0.5 * dp * seg.n
        rows.append(xy[(xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1 - 0.25 * dp)])
    return np.concatenate(rows)


def _clear_of(xy: np.ndarray, slopes: list[_Segment], row: np.ndarray, dp: float) -> np.ndarray:
    """Lattice nodes further than SLOPE_CLEARANCE dp from every sloped segment and ROW_CLEARANCE dp
    from every particle of the rows along them."""
    return ~_near_slopes(xy, slopes, SLOPE_CLEARANCE * dp) & ~_within(xy, row, ROW_CLEARANCE * dp)


def _near_slopes(xy: np.ndarray, slopes: list[_Segment], reach: float, past_ends: float = 0.0) -> np.ndarray:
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
    back, front = wm.x0 - stroke[0], wm.x0 + stroke[1]
    bed_end = float(wall_xy[:, 0].min()) if len(wall_xy) else wm.x0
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
    dp, ph = case.numerics.dp, case.physics
    b_coef = tait_b(case.c0, ph.rho0, ph.gamma)

    walls = [(w.points, w.layers) for w in case.geometry.walls]
    wall_xy = wall_layout(walls, dp) if walls else np.zeros((0, 2))
    piston_xy = piston_particles(case)
    if len(piston_xy) and len(wall_xy):  # the paddle replaces wall particles it covers
        wall_xy = wall_xy[~_within(wall_xy, piston_xy, 0.5 * dp)]

    fluid_blocks, surfaces = [], []
    slopes = [_Segment(np.asarray(a, float), np.asarray(b, float)) for wall in case.geometry.walls
              for a, b in zip(wall.points[:-1], wall.points[1:])]
    slopes = [s for s in slopes if not s.axis_aligned]
    for i, w in enumerate(case.geometry.water):
        xy = _lattice(*w.box, dp)
        xy = xy[_in_the_water(case, xy, i)]
        if slopes:  # next to a slope: one row along it, 1/2 dp off the line, replaces the lattice
            row = _slope_rows(slopes, w.box, dp)
            row = row[_in_the_water(case, row, i)]
            xy = np.concatenate([row, xy[_clear_of(xy, slopes, row, dp)]])
        fluid_blocks.append(xy)
        surfaces.append(np.full(len(xy), w.box[3]))
    fluid_xy = np.concatenate(fluid_blocks)
    if len(fluid_xy) == 0:
        raise CaseError("geometry.water: the water blocks hold no particle at this dp")
    surface = np.concatenate(surfaces)
    if len(piston_xy) and max(stroke) > 0.0:
        _check_stroke(case, stroke, wall_xy, fluid_xy)

    def hydrostatic_drho(depth):
        p = ph.rho0 * ph.gravity * np.clip(depth, 0.0, None)
        return density_deviation(p, ph.rho0, b_coef, ph.gamma)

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
                        case.h, dp)

    pos = np.concatenate([fluid_xy, solid_xy])
    kind = np.concatenate([np.full(len(fluid_xy), FLUID), solid_kind]).astype(np.int32)
    drho = np.concatenate([hydrostatic_drho(surface - fluid_xy[:, 1]), solid_drho])
    lo, hi = _domain(case, pos, stroke)
    outside = np.any((pos < lo) | (pos > hi), axis=1)
    if np.any(outside[kind == FLUID]):
        x, y = pos[np.argmax(outside & (kind == FLUID))]
        raise CaseError(f"geometry.water: water at ({x:.4g}, {y:.4g}) lies outside domain "
                        f"[{lo[0]:.4g}, {hi[0]:.4g}] x [{lo[1]:.4g}, {hi[1]:.4g}]")
    keep = ~outside  # boundary particles outside an explicit domain are simply not needed
    pos, kind = pos[keep], kind[keep]
    ghost = ghost_offsets(case, pos, kind) if ph.boundary == "mdbc" else None
    return Particles(pos, kind, drho[keep], ph.rho0 * dp * dp, lo, hi, ghost)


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

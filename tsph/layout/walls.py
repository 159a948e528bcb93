"""Walls from polylines (host side, NumPy): the boundary particles of every wall and the mDBC
ghost nodes.

A wall is a polyline with the fluid on its LEFT.  Its boundary particles lie in `layers` rows on
the solid (right) side of each segment (`wall_layout`): on horizontal and vertical segments that
lie on the water's lattice (a whole number of dp from the origin) the lattice nodes of that band;
on any other segment rows along the segment itself, (k + 1/2) dp from the line at a spacing as
close to dp as its length allows, so a beach is as smooth as a flat bed instead of a staircase of
dp-high steps (which the 1-3 particle thick swash had to climb), and a wall off the lattice
stands where its line is, not up to 1/2 dp behind it.  Joins and open ends are closed by caps,
and what holes the rows leave at a corner are filled (`_fill_holes`).  For the mDBC boundary (`physics.boundary = "mdbc"`)
each boundary particle has a ghost node: its mirror image across the nearest wall line (across
the vertex at a corner, across the face for the paddle), stored as the offset ghost - position.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case.sections import Case
from ..errors import CaseError
from ..sph.particles import PISTON, WALL, lattice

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


def wall_chains(polylines) -> list[np.ndarray]:
    """The walls' lines as chains: polylines joined where one ends at another's start (a bed and
    the beach it meets), each chain's points once.  Which side of the walls a point lies on is a
    question for the chains: a point under the toe of a beach lies beyond the bed's end and before
    the beach's start, on neither's solid side, but behind the chain's vertex there."""
    chains = [np.asarray(points, dtype=float) for points in polylines]
    joined = True
    while joined:
        joined = False
        for a in range(len(chains)):
            for b in range(len(chains)):
                if a != b and np.allclose(chains[a][-1], chains[b][0], rtol=0.0, atol=1e-12):
                    chains[a] = np.concatenate([chains[a], chains[b][1:]])
                    del chains[b]
                    joined = True
                    break
            if joined:
                break
    return chains


def case_chains(case: Case) -> list[np.ndarray]:
    """The case's walls as chains (`wall_chains`)."""
    return wall_chains([wall.points for wall in case.geometry.walls])


def behind_walls(chains, xy: np.ndarray, clearance: float = 0.0, depth: float = 0.0) -> np.ndarray:
    """Which points of xy (N, 2) lie on the solid side of a wall chain (`wall_chains`) between its
    ends, further than `depth` from its line, or closer than `clearance` to its line anywhere."""
    behind = np.zeros(len(xy), dtype=bool)
    for points in chains:
        if len(points) > 1 and len(xy):
            dist, side, beyond = polyline_distance(points, xy)
            behind |= ((side > 0) & ~beyond & (dist > depth)) | (dist < clearance)
    return behind


def nearest_vertex(chains, xy: np.ndarray) -> np.ndarray:
    """The wall vertex (a chain's corner or end) nearest each point of xy (N, 2)."""
    vertices = np.concatenate(chains)
    return vertices[np.argmin(np.linalg.norm(xy[:, None] - vertices[None], axis=-1), axis=1)]


MIN_GAP = 0.5  # [dp] near a join, a wall particle closer than this to one of another row is left out


@dataclass(frozen=True)
class Segment:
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

    def on_lattice(self, dp: float) -> bool:
        """Horizontal or vertical on a line between two of the water lattice's rows or columns
        (a whole number of dp from the origin), so the lattice's nodes lie (k + 1/2) dp off it."""
        if not self.axis_aligned:
            return False
        c = self.a[1] if abs(self.t[0]) > 0.5 else self.a[0]
        return abs(c / dp - round(c / dp)) < 1e-6

    def local(self, xy: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(along t, along n) of points xy relative to `origin`."""
        rel = xy - origin
        return rel @ self.t, rel @ self.n

    def in_strip(self, xy: np.ndarray, reach: float, eps: float) -> np.ndarray:
        """Points inside the band this segment's own rows fill: along it, 0 < depth < reach."""
        u, v = self.local(xy, self.a)
        return (u >= -eps) & (u <= self.length + eps) & (v > eps) & (v < reach - eps)


def segment_spacing(seg: Segment, dp: float) -> np.ndarray:
    """Positions (i + 1/2) L/m along the segment, m = round(L/dp): the spacing closest to dp
    that its length L allows (wall rows and the water row beside a slope share it)."""
    m = max(1, round(seg.length / dp))
    return (np.arange(m) + 0.5) * (seg.length / m)


def near_any(xy: np.ndarray, others: np.ndarray, radius: float) -> np.ndarray:
    """Which points of xy lie closer than `radius` to any point of `others` (in chunks, so the
    distance matrix stays small)."""
    near = np.zeros(len(xy), dtype=bool)
    for chunk in np.array_split(others, max(1, len(others) // 256)):
        if len(chunk):
            near |= np.min(np.linalg.norm(xy[:, None] - chunk[None], axis=-1), axis=1) < radius
    return near


def _lattice_near(seg: Segment, corner: np.ndarray, across: np.ndarray, reach: float, dp: float) -> np.ndarray:
    """Lattice nodes of the bounding box of the parallelogram corner + [0, 1] across + [0, reach] n."""
    box = np.array([corner, corner + across, corner + reach * seg.n, corner + across + reach * seg.n])
    lo, hi = box.min(axis=0) - dp, box.max(axis=0) + dp
    return lattice(lo[0], lo[1], hi[0], hi[1], dp)


def _strip(seg: Segment, layers: int, dp: float) -> np.ndarray:
    """The segment's own rows.  Horizontal and vertical segments: the lattice nodes of the band
    (they fit the water's lattice); any other slope: rows
    along the segment itself, at spacing L/m as close to dp as the length allows, row k at
    (k + 1/2) dp from the line, so a slope is as smooth as a flat bed."""
    reach, eps = layers * dp, 1e-9 * dp
    if seg.on_lattice(dp):
        cand = _lattice_near(seg, seg.a, seg.b - seg.a, reach, dp)
        return cand[seg.in_strip(cand, reach, eps)]
    v = (np.arange(layers) + 0.5) * dp
    uu, vv = np.meshgrid(segment_spacing(seg, dp), v, indexing="ij")
    return seg.a + uu.reshape(-1, 1) * seg.t + vv.reshape(-1, 1) * seg.n


def _cap(seg: Segment, end: np.ndarray, out: np.ndarray, layers: int, dp: float) -> np.ndarray:
    """A square `layers * dp` past the segment's end `end` (outward direction `out`), on its solid
    side: lattice nodes for a horizontal or vertical segment, rows in its frame otherwise."""
    reach, eps = layers * dp, 1e-9 * dp
    if seg.on_lattice(dp):
        cand = _lattice_near(seg, end, reach * out, reach, dp)
        along, perp = (cand - end) @ out, (cand - end) @ seg.n
        return cand[(along > 0) & (along < reach - eps) & (perp > 0) & (perp < reach - eps)]
    k = (np.arange(layers) + 0.5) * dp
    kk, ll = np.meshgrid(k, k, indexing="ij")
    return end + kk.reshape(-1, 1) * out + ll.reshape(-1, 1) * seg.n


def _arc_fill(s1: Segment, s2: Segment, layers: int, dp: float) -> np.ndarray:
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
        chains.append(([Segment(pts[k], pts[k + 1]) for k in range(len(pts) - 1)], layers, pts))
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
        if s1.on_lattice(dp) and s2.on_lattice(dp):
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
    corners = [(s1.b, layers) for s1, _, layers, _ in joins]
    xy = _fill_holes(xy, wall_chains([pts for _, _, pts in chains]), corners, dp)
    return np.unique(xy, axis=0)  # exact duplicates once; sorted by x, then y


HOLE = 0.72  # [dp] near a corner, a point of the wall's band this far from every wall particle is a hole
             # (a square lattice's own farthest point, a cell's centre, is 0.707 dp from its nodes)
HOLE_PROBE = 0.04  # [dp] the spacing of the points looked at: a point between them is at most 0.03 dp further
HOLE_GAP = 0.6  # [dp] a particle that fills a hole stands at least this far from every other


def _fill_holes(xy: np.ndarray, chains, corners, dp: float) -> np.ndarray:
    """The wall particles with the holes near each corner filled.  At a corner the rows of the two
    segments end where the lattice or the segment's spacing happens to: a horizontal bed's last
    column may stop up to a dp short of the toe of a beach, so the rows there are 1.3-1.6 dp apart
    (runup_case2 at d/10), a gap water squeezes into.  Around each corner, the band of the wall
    (the solid side, from the line to its last row's (layers - 1/2) dp) is looked at point by
    point; while one lies further than HOLE dp from every particle, the one nearest the line first
    (the row the water touches), a particle is added at the place nearest it among the row
    centres' band (1/2 dp to (layers - 1/2) dp off the line) that stands HOLE_GAP dp clear of the
    others."""
    added = []
    eps = 1e-6 * dp
    for corner, layers in corners:
        reach = (layers + 0.5) * dp
        g = np.arange(-reach, reach + 1e-12, HOLE_PROBE * dp)
        gx, gy = np.meshgrid(g, g)
        probe = corner + np.stack([gx.ravel(), gy.ravel()], axis=1)
        probe = probe[np.linalg.norm(probe - corner, axis=1) <= reach]
        dist = np.full(len(probe), np.inf)
        inside = np.zeros(len(probe), dtype=bool)
        for points in chains:  # the band of the nearest chain
            d, side, beyond = polyline_distance(points, probe)
            nearer = d < dist
            dist[nearer], inside[nearer] = d[nearer], ((side > 0) & ~beyond)[nearer]
        band = inside & (dist <= (layers - 0.5) * dp + eps)
        probe, depth = probe[band], dist[band]
        place = depth >= 0.5 * dp - eps
        around = np.concatenate([xy, *added]) if added else xy
        around = around[np.linalg.norm(around - corner, axis=1) < reach + 2 * dp]
        nearest = np.full(len(probe), np.inf)
        if len(around):
            nearest = np.min(np.linalg.norm(probe[:, None] - around[None], axis=-1), axis=1)
        open_ = nearest > HOLE * dp
        while np.any(open_):
            hole = probe[np.argmin(np.where(open_, depth, np.inf))]  # the row nearest the water first
            free = place & (nearest >= HOLE_GAP * dp)
            if not np.any(free):
                break
            to_hole = np.where(free, np.linalg.norm(probe - hole, axis=1), np.inf)
            new = probe[np.argmin(to_hole)]
            if to_hole.min() > HOLE * dp:
                break  # no place near enough to mend it
            added.append(new[None])
            nearest = np.minimum(nearest, np.linalg.norm(probe - new, axis=1))
            open_ = nearest > HOLE * dp
    return np.concatenate([xy, *added]) if added else xy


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
    off[piston, 0] = 2.0 * (case.paddle_face - pos[piston, 0])
    return off

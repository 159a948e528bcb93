"""Walls that hold the water: an observer that finds fluid particles behind a wall.

The guard (tsph.observe.guard) takes out a particle once it has left the domain or the density
band; a particle that slipped through a wall's rows and stays inside the domain, under a bed or
behind a beach, it cannot see.  `Containment` looks at each output for fluid particles past the
first row of a wall (further than PAST dp behind its line, on the solid side of a wall chain:
`tsph.layout.walls.behind_walls`, where a bed and the beach it meets are one line, so the water
under a toe is behind it) or taken out, and keeps the first of them with the wall vertex nearest
the place, the corner it most likely passed.  Between the line and the first row (pressed onto a
wall by a swash one particle thick) a particle is still held by it.  A particle found behind a
wall or taken out after it was seen past an open end of a chain above the still water (beyond
the end along its end segment: a swash that ran over the top of a beach, then fell behind it or
out of the domain) went over the wall, not through it: it is told apart as such.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..layout.walls import behind_walls, case_chains, nearest_vertex, polyline_distance
from ..sph.particles import EXCLUDED, FLUID

PAST = 0.5  # [dp] behind a wall's line: past its first row's centres
THROUGH = 1.0  # [dp] behind a wall's line: through its first row (a swash pressed in past PAST and
               # pushed back out is an escape, but not through the wall)
OVER_END = "over a wall's open end"


def past_open_ends(chains, xy: np.ndarray, above: float) -> np.ndarray:
    """Which points of xy (N, 2) lie past an open end of a chain that stands above the level
    `above` (the still water: an end only a run-up reaches): beyond the end point along its end
    segment.  A closed chain (first point = last) has none."""
    past = np.zeros(len(xy), dtype=bool)
    for points in chains:
        if len(points) < 2 or np.allclose(points[0], points[-1]):
            continue
        for end, inner in ((points[-1], points[-2]), (points[0], points[1])):
            if end[1] > above:
                past |= (xy - end) @ ((end - inner) / np.linalg.norm(end - inner)) > 0.0
    return past


@dataclass(frozen=True)
class Escape:
    particle: int
    t: float
    x: float
    y: float
    vertex: tuple[float, float]
    how: str  # "behind a wall" (past its first row), "over a wall's open end" (then behind it or taken out), "taken out"
    past: float = float("nan")  # [dp] how far behind the nearest wall line

    def line(self) -> str:
        depth = f", {self.past:.2f} dp behind the wall's line" if self.past == self.past else ""
        return (f"fluid particle {self.particle} {self.how} at t = {self.t:.4g} s, ({self.x:.4g}, {self.y:.4g}){depth}, "
                f"nearest wall vertex ({self.vertex[0]:.4g}, {self.vertex[1]:.4g})")


class Containment:
    """A watcher (`Simulation.watchers`): `escapes` lists, per particle, the first output at which it
    was found behind a wall or taken out."""

    def __init__(self, case):
        self.dp = case.numerics.dp
        self.depth = PAST * self.dp
        self.chains = case_chains(case)
        self.still_level = case.still_level
        self.escapes: list[Escape] = []
        self._seen: set[int] = set()
        self._past_end: set[int] = set()  # fluid seen past an open end of a chain
        self.deepest: dict[int, float] = {}  # [dp] how far behind a wall's line each escape got, at the outputs

    def through(self, beyond: float = PAST) -> list[Escape]:
        """The escapes through a wall: taken out without passing an open end first, or found more
        than `beyond` dp behind a wall's line (by default past its first row's centres; a swash
        pressed into the wall between its first two rows that the wall pushes back out is not
        through it at `beyond` = THROUGH)."""
        return [e for e in self.escapes if e.how == "taken out"
                or (e.how == "behind a wall" and self.deepest[e.particle] > beyond)]

    def __call__(self, t: float, snap: dict) -> None:
        if not self.chains:
            return
        pos, kind = snap["pos"], snap["kind"]
        fluid = np.flatnonzero(kind == FLUID)
        behind = fluid[behind_walls(self.chains, pos[fluid], depth=self.depth)]
        self._past_end.update(int(i) for i in fluid[past_open_ends(self.chains, pos[fluid], self.still_level)])
        excluded = np.flatnonzero(kind == EXCLUDED)
        over = np.array([i for i in np.concatenate([behind, excluded]) if int(i) in self._past_end], dtype=int)
        behind = np.array([i for i in behind if int(i) not in self._past_end], dtype=int)
        out = np.array([i for i in excluded if int(i) not in self._past_end], dtype=int)
        for i, d in zip(behind, self._past(pos[behind])):  # how deep each one behind a wall gets
            self.deepest[int(i)] = max(self.deepest.get(int(i), 0.0), float(d))
        for ids, how in ((behind, "behind a wall"), (over, OVER_END), (out, "taken out")):
            new = [int(i) for i in ids if int(i) not in self._seen]
            if not new:
                continue
            vertices = nearest_vertex(self.chains, pos[new])
            for i, v, d in zip(new, vertices, self._past(pos[new])):
                self._seen.add(i)
                self.escapes.append(Escape(i, t, float(pos[i, 0]), float(pos[i, 1]), (float(v[0]), float(v[1])), how,
                                           float(d)))

    def _past(self, xy: np.ndarray) -> np.ndarray:
        """[dp] each point's distance to the nearest wall line."""
        if not len(xy):
            return np.zeros(0)
        return np.min([polyline_distance(c, xy)[0] for c in self.chains], axis=0) / self.dp

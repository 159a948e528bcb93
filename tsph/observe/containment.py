"""Walls that hold the water: an observer that finds fluid particles behind a wall.

The guard (tsph.observe.guard) takes out a particle once it has left the domain or the density
band; a particle that slipped through a wall's rows and stays inside the domain, under a bed or
behind a beach, it cannot see.  `Containment` looks at each output for fluid particles past the
first row of a wall (further than PAST dp behind its line, on the solid side of a wall chain:
`tsph.layout.walls.behind_walls`, where a bed and the beach it meets are one line, so the water
under a toe is behind it) or taken out, and keeps the first of them with the wall vertex nearest
the place, the corner it most likely passed.  Between the line and the first row (pressed onto a
wall by a swash one particle thick) a particle is still held by it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..layout.walls import behind_walls, case_chains, nearest_vertex, polyline_distance
from ..sph.particles import EXCLUDED, FLUID

PAST = 0.5  # [dp] behind a wall's line: past its first row's centres


@dataclass(frozen=True)
class Escape:
    particle: int
    t: float
    x: float
    y: float
    vertex: tuple[float, float]
    how: str  # "behind a wall" (past its first row) or "taken out" (left the domain or the density band)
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
        self.escapes: list[Escape] = []
        self._seen: set[int] = set()

    def __call__(self, t: float, snap: dict) -> None:
        if not self.chains:
            return
        pos, kind = snap["pos"], snap["kind"]
        fluid = np.flatnonzero(kind == FLUID)
        behind = fluid[behind_walls(self.chains, pos[fluid], depth=self.depth)]
        for ids, how in ((behind, "behind a wall"), (np.flatnonzero(kind == EXCLUDED), "taken out")):
            new = [int(i) for i in ids if int(i) not in self._seen]
            if not new:
                continue
            vertices = nearest_vertex(self.chains, pos[new])
            past = np.min([polyline_distance(c, pos[new])[0] for c in self.chains], axis=0) / self.dp
            for i, v, d in zip(new, vertices, past):
                self._seen.add(i)
                self.escapes.append(Escape(i, t, float(pos[i, 0]), float(pos[i, 1]), (float(v[0]), float(v[1])), how,
                                           float(d)))

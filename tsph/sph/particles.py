"""The particle set on the host: the kinds, the `Particles` arrays the solver is built from, and
the lattice every particle starts on, with nodes at ((i + 1/2) dp, (j + 1/2) dp), so water blocks
and walls whose lines lie on multiples of dp fit together without gaps."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FLUID, WALL, PISTON = 0, 1, 2
EXCLUDED = 3  # a fluid particle that left the domain or the density band: out of the physics, counted
BYTES_PER_PARTICLE = 400  # device fields (~200 B at f32, twice at f64) + host copies; generous


def list_capacity(radius: float, dp: float) -> int:
    """Entries of one neighbour list (`tsph.sph.grid.NeighbourList`): twice the lattice's count
    in the disc of radius R, to a multiple of 16 (96 at h/dp = 1.7 with the 0.2 h skin, where
    the lattice has about 45)."""
    return 16 * math.ceil(2.0 * math.pi * (radius / dp) ** 2 / 16)


@dataclass
class Particles:
    pos: np.ndarray  # (n, 2) float64
    kind: np.ndarray  # (n,) int32: FLUID, WALL or PISTON
    drho: np.ndarray  # (n,) float64: rho - rho0
    mass: float
    domain_lo: tuple[float, float]
    domain_hi: tuple[float, float]
    ghost: np.ndarray | None = None  # (n, 2) mDBC ghost node - position (zero for fluid); None without mDBC
    vel: np.ndarray | None = None  # (n, 2) velocity at t = 0 (an initial wave's); None: at rest
    wave: np.ndarray | None = None  # (n,) bool: laid above the still level by an initial wave; None: none

    def at_rest(self) -> dict:
        """The still water's layout the gauges are zeroed on: the particles less an initial wave's
        water above the still level (`tsph.layout.initial_wave`)."""
        still = slice(None) if self.wave is None else ~self.wave
        return {"pos": self.pos[still], "kind": self.kind[still]}

    @property
    def n(self) -> int:
        return len(self.kind)

    @property
    def n_fluid(self) -> int:
        return int(np.count_nonzero(self.kind == FLUID))

    @property
    def n_boundary(self) -> int:
        return self.n - self.n_fluid


def lattice(x0: float, y0: float, x1: float, y1: float, dp: float) -> np.ndarray:
    """Lattice nodes ((i+1/2)dp, (j+1/2)dp) inside [x0, x1] x [y0, y1]."""
    eps = 1e-9 * dp
    i = np.arange(math.ceil((x0 - eps) / dp - 0.5), math.floor((x1 + eps) / dp - 0.5) + 1)
    j = np.arange(math.ceil((y0 - eps) / dp - 0.5), math.floor((y1 + eps) / dp - 0.5) + 1)
    gx, gy = np.meshgrid((i + 0.5) * dp, (j + 0.5) * dp, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)

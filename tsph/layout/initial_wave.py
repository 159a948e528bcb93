"""A case's [initial_wave] on the particles: the wave's water above the still level laid on the
same lattice as the still water, and every fluid particle given the wave's velocity and pressure
(tsph.solitary), so the wave starts travelling at t = 0 without a paddle.

The lattice nodes between the still level and the wave's surface are added where their centre
lies below the surface (each node stands for its dp x dp cell: the water above the still level
is the wave's volume to within a node per column).  The still water's own nodes are not moved,
so the gauges are zeroed on the layout without the added nodes (`Particles.at_rest`).
"""
from __future__ import annotations

import numpy as np

from ..case.sections import Case
from ..solitary import SolitaryWave
from ..sph.particles import lattice


def initial_wave(case: Case) -> SolitaryWave | None:
    """The wave a case lays at t = 0, None for still water."""
    iw = case.initial_wave
    if iw.kind == "none":
        return None
    return SolitaryWave(iw.height, case.initial_wave_depth, iw.crest, 1 if iw.travels == "+x" else -1,
                        case.physics.gravity)


def raised_nodes(wave: SolitaryWave, box, dp: float) -> np.ndarray:
    """The lattice nodes over water block `box` between its top and the wave's surface."""
    x0, _, x1, top = box
    xy = lattice(x0, top, x1, top + wave.height + dp, dp)
    return xy[(xy[:, 1] > top + 1e-9 * dp) & (xy[:, 1] < top + wave.eta(xy[:, 0]))]


def bed_level(case: Case, wave: SolitaryWave) -> float:
    """The elevation of the flat bed under the wave: the still level less its depth."""
    return case.still_level - wave.depth


def wave_pressure(case: Case, wave: SolitaryWave, xy: np.ndarray) -> np.ndarray:
    """The wave's pressure at points `xy` [Pa] (hydrostatic from the still level far from it)."""
    return wave.pressure(xy[:, 0], xy[:, 1] - bed_level(case, wave), case.physics.rho0)


def wave_velocity(case: Case, wave: SolitaryWave, xy: np.ndarray) -> np.ndarray:
    """The wave's (u, w) at points `xy` [m/s]."""
    return wave.velocity(xy[:, 0], np.clip(xy[:, 1] - bed_level(case, wave), 0.0, None))

"""The water on a slope as a run-up wire reads it: its depth along the slope, the water's edge at
a stated depth, and the thin sheet that runs on beyond that edge.

A laboratory reads run-up as the highest point up a slope where the water stands at least a
stated depth above the bed: a run-up wire that far above the bed, or the visual shoreline
(Synolakis 1987, J. Fluid Mech. 185; the composite beach's wall gauge, NTHMP benchmark 5).  Here
the fluid whose nearest wall point lies on the slope is binned along it in bins of 2 dp; a bin's
depth normal to the slope is its water's area (n dp^2) per bin length, the depth a wire or a
capacitance gauge averages.  It counts the water, not where the wall model holds the first
particle row (mDBC and DBC keep fluid 1-2 dp off the wall, more as h grows), so it is the same
physical depth at every dp and h/dp; what it cannot tell is a depth below dp (one particle row
reads dp deep).

Beyond the edge the swash tongue often runs on as a sheet too thin for the wire.  `Swash` reports
it beside the edge: its length along the slope, its water (area, so mass = rho0 x area per metre
of flume width) and its mean thickness, so a reader sees when the run-up is a sheet one particle
thick, and how far the highest particle (the `top_particle` gauge) stands above the edge because
of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..layout.walls import polyline_projection

TOUCH = 2.5  # [dp] water touches the slope within this (DBC keeps fluid ~1-2 dp off the surface)
BIN = 2.0  # [dp] bin length along the slope


@dataclass(frozen=True)
class SlopeWater:
    """The fluid over a slope, binned along it from the slope's first point (bins of `width`)."""
    dp: float
    width: float
    depth: np.ndarray  # [m] per bin: water area per bin length, normal to the slope
    touching: np.ndarray  # per bin: a particle within TOUCH dp of the slope
    reach: np.ndarray  # [m] per bin: the largest arc of its particles + dp/2 (NaN: empty)
    touch_arcs: np.ndarray  # [m] the arcs of the particles touching the slope, sorted


def slope_water(points, pos: np.ndarray, dp: float) -> SlopeWater | None:
    """The fluid particles at `pos` (N, 2) over the slope `points` (a wall polyline, fluid on its
    left) binned along it; None when no particle lies over it."""
    dist, side, beyond, arc = polyline_projection(points, pos)
    on = (side < 0) & ~beyond
    if not np.any(on):
        return None
    arc, dist = arc[on], dist[on]
    width = BIN * dp
    bins = np.floor(arc / width).astype(int)
    n = int(bins.max()) + 1
    touch = dist < TOUCH * dp
    reach = np.full(n, -np.inf)
    np.maximum.at(reach, bins, arc)
    return SlopeWater(dp=dp, width=width, depth=np.bincount(bins, minlength=n) * dp**2 / width,
                      touching=np.bincount(bins[touch], minlength=n) > 0,
                      reach=np.where(np.isfinite(reach), reach + 0.5 * dp, np.nan),
                      touch_arcs=np.sort(arc[touch]))


@dataclass(frozen=True)
class Swash:
    """The water's edge at a depth, and the sheet beyond it (arc lengths along the slope)."""
    edge: float  # [m] the edge: the up-slope end of the water at least the depth deep
    tip: float  # [m] the sheet's end: the last water touching the slope within a gap of the rest
    area: float  # [m^2] the sheet's water (per metre of flume width)

    @property
    def length(self) -> float:
        """[m] along the slope from the edge to the sheet's tip (0: no sheet)."""
        return self.tip - self.edge

    @property
    def thickness(self) -> float:
        """[m] the sheet's mean depth normal to the slope (NaN: no sheet)."""
        return self.area / self.length if self.length > 0 else math.nan


def read_swash(water: SlopeWater | None, depth: float, gap: float) -> Swash | None:
    """Where water `depth` deep ends on the slope (None: nowhere), and the sheet beyond.  From the
    first wet bin at the slope's foot (at least `depth` deep, touching the slope) the walk goes up
    while bins hold that depth: wet, or over a void on the slope (a cavity a breaker traps; one
    shallower bin is bridged) to the edge, the last wet bin's reach: a jet in flight over the
    slope is passed but is not the edge.  The sheet runs on from there through the particles
    touching the slope, each within `gap` of the one before (the kernel's support 2h: further
    apart, two particles do not interact), to its tip (the last one + dp/2); its water is theirs.
    A jet in flight over the sheet is no part of it."""
    if water is None:
        return None
    deep = water.depth >= depth
    wet = deep & water.touching
    if not np.any(wet):
        return None
    k = last = int(np.argmax(wet))  # the foot of the wet slope
    n = len(wet)
    while k + 1 < n and (deep[k + 1] or (k + 2 < n and deep[k + 2])):
        k += 1
        last = k if wet[k] else last
    edge = float(water.reach[last])
    on = water.touch_arcs[water.touch_arcs > edge - 0.5 * water.dp]
    breaks = np.flatnonzero(np.diff(np.concatenate([[edge - 0.5 * water.dp], on])) > gap)
    ahead = on[: breaks[0]] if len(breaks) else on
    if not len(ahead):
        return Swash(edge=edge, tip=edge, area=0.0)
    return Swash(edge=edge, tip=max(float(ahead[-1]) + 0.5 * water.dp, edge), area=len(ahead) * water.dp**2)

"""A second opinion on run-up from another model: the nonlinear shallow-water equations (NSWE)
on a plane slope, forced by the incident wave at the slope's toe.

Why: the SPH developed waves on the 1:10 and 1:5 beaches run up 13-23 % below Hunt's formula
under every numerical setting tried (docs/limitations.md).  The NSWE with the quadratic bed
stress tau = 1/2 rho f |u| u is the depth-averaged model whose friction `column` friction
applies (Kobayashi & Wurjanto 1992), and the model long used for regular-wave run-up and swash
on plane slopes (Hibberd & Peregrine 1979; Kobayashi, Otta & Roy 1987).  It has no vertical
structure, no dispersion and breaks as a bore, so it is a reference of its own kind, not a
laboratory: it says whether a wave train of the flumes' height and period runs up less on a
wet, draining beach than Hunt's formula, with the same analysis as the SPH runs
(`tsph.analysis.runup.wave_maxima`).

Numerics: finite volumes, first order, HLL fluxes (Harten, Lax & van Leer 1983) on the
hydrostatic reconstruction of Audusse et al. (2004), which keeps still water still and depths
non-negative at a moving shoreline; friction point-implicit.  The offshore end takes the
incident wave through the incoming Riemann invariant u + 2 sqrt(g h) = 2 c0 (1 + eta_I / d)
and lets the reflected wave out (Kobayashi et al. 1987); the top of the slope is a wall above
any run-up.  `tests/test_shallow_water.py` checks it against Thacker's (1981) exact planar
oscillation in a parabolic basin, with its moving shoreline.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81
DRY = 1e-6  # [m] below this depth a cell holds no momentum


def hll_flux(hl, ul, hr, ur, g=G):
    """HLL flux of (h, hu) between left and right states (Einfeldt's wave speeds)."""
    cl, cr = np.sqrt(g * hl), np.sqrt(g * hr)
    sl = np.minimum(ul - cl, ur - cr)
    sr = np.maximum(ul + cl, ur + cr)
    fl = np.stack([hl * ul, hl * ul * ul + 0.5 * g * hl * hl])
    fr = np.stack([hr * ur, hr * ur * ur + 0.5 * g * hr * hr])
    ql, qr = np.stack([hl, hl * ul]), np.stack([hr, hr * ur])
    width = np.where(sr - sl > 0, sr - sl, 1.0)
    mid = (sr * fl - sl * fr + sl * sr * (qr - ql)) / width
    flux = np.where(sl >= 0, fl, np.where(sr <= 0, fr, mid))
    return np.where((hl <= DRY) & (hr <= DRY), 0.0, flux)


@dataclass
class ShallowWater:
    """1-D NSWE on cells of width dx with bed levels z (relative to the still water level)."""
    z: np.ndarray  # bed level at the cell centres [m]
    dx: float
    friction_f: float = 0.0  # tau = 1/2 rho f |u| u
    cfl: float = 0.5
    g: float = G

    def __post_init__(self):
        self.h = np.maximum(-self.z, 0.0)  # still water at level 0
        self.q = np.zeros_like(self.h)
        self.t = 0.0

    def velocity(self):
        return np.where(self.h > DRY, self.q / np.maximum(self.h, DRY), 0.0)

    def step(self, left_state=None, dt_max: float = math.inf) -> float:
        """One step; `left_state(h0, u0)` gives the ghost cell's (h, u) left of cell 0 (None: a wall)."""
        g, z = self.g, self.z
        h, u = self.h, self.velocity()
        hg_l, ug_l = (h[0], -u[0]) if left_state is None else left_state(h[0], u[0])
        hh = np.concatenate([[hg_l], h, [h[-1]]])  # ghost cells: the offshore state, a wall at the top
        uu = np.concatenate([[ug_l], u, [-u[-1]]])
        zz = np.concatenate([[z[0]], z, [z[-1]]])
        speed = np.max(np.abs(uu) + np.sqrt(g * hh))
        dt = min(self.cfl * self.dx / max(speed, 1e-9), dt_max)
        # hydrostatic reconstruction at each interface (Audusse et al. 2004)
        zs = np.maximum(zz[:-1], zz[1:])
        hl = np.maximum(hh[:-1] + zz[:-1] - zs, 0.0)
        hr = np.maximum(hh[1:] + zz[1:] - zs, 0.0)
        flux = hll_flux(hl, uu[:-1], hr, uu[1:], g)
        # cell i: its right interface i + 1 (left state hl) and left interface i (right state hr)
        right = flux[:, 1:].copy()
        right[1] += 0.5 * g * (hh[1:-1] ** 2 - hl[1:] ** 2)
        left = flux[:, :-1].copy()
        left[1] += 0.5 * g * (hh[1:-1] ** 2 - hr[:-1] ** 2)
        self.h = np.maximum(h - dt / self.dx * (right[0] - left[0]), 0.0)
        self.q = np.where(self.h > DRY, self.q - dt / self.dx * (right[1] - left[1]), 0.0)
        if self.friction_f > 0:  # du/dt = -(f / 2) |u| u / h, point-implicit
            self.q = self.q / (1.0 + dt * 0.5 * self.friction_f * np.abs(self.velocity()) / np.maximum(self.h, DRY))
        self.t += dt
        return dt

    def shoreline(self, wet_depth: float) -> float:
        """The run-up gauge as the SPH `edge` gauge reads it: the bed's elevation at the highest
        cell deeper than `wet_depth`, plus `wet_depth` (where still water that deep would stand),
        so still water reads the still level."""
        wet = np.nonzero(self.h > wet_depth)[0]
        return float(self.z[wet[-1]]) + wet_depth if len(wet) else math.nan


def incident_left(depth: float, eta, g: float = G):
    """The offshore boundary's ghost state: incoming invariant from the incident wave eta_I(t),
    outgoing one from the first cell (linear long-wave invariants, Kobayashi et al. 1987)."""
    c0 = math.sqrt(g * depth)

    def state(t):
        r_in = 2.0 * c0 * (1.0 + eta(t) / depth)

        def ghost(h0, u0):
            r_out = u0 - 2.0 * math.sqrt(g * h0)
            c = max(0.25 * (r_in - r_out), 0.0)
            return c * c / g, 0.5 * (r_in + r_out)
        return ghost
    return state


def plane_beach(depth: float, slope: float, top: float, toe_distance: float, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres and bed levels: `toe_distance` of flat bed at -depth, then the slope up to `top`."""
    length = toe_distance + (depth + top) / slope
    x = (np.arange(int(math.ceil(length / dx))) + 0.5) * dx
    return x, np.minimum(-depth + slope * np.maximum(x - toe_distance, 0.0), top)


def regular_waves(height: float, period: float, ramp_periods: float = 1.0):
    """eta_I(t) = H/2 sin(omega t), its amplitude ramped in linearly over `ramp_periods`."""
    w = 2.0 * math.pi / period
    return lambda t: 0.5 * height * min(t / (ramp_periods * period), 1.0) * math.sin(w * t)


def runup_record(height: float, period: float, depth: float, slope: float, end_time: float, f: float = 0.0,
                 dx: float = 0.02, wet_depth: float | None = None, toe_distance: float | None = None,
                 sample: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """(t, R(t)) of a regular wave train of height H and period T (its incident wave given at
    the toe, `toe_distance` offshore of the slope: 2 depths unless given) on a plane slope
    tan beta = `slope`; R from the highest cell deeper than `wet_depth` (5 % of H unless given)."""
    wet_depth = 0.05 * height if wet_depth is None else wet_depth
    top = 4.0 * height + 1.0  # above any run-up here
    x, z = plane_beach(depth, slope, top, 2.0 * depth if toe_distance is None else toe_distance, dx)
    model = ShallowWater(z, dx, friction_f=f)
    boundary = incident_left(depth, regular_waves(height, period))
    times, levels, next_sample = [], [], 0.0
    while model.t < end_time:
        model.step(boundary(model.t), dt_max=next_sample - model.t if next_sample > model.t else math.inf)
        if model.t >= next_sample - 1e-9:
            times.append(model.t)
            levels.append(model.shoreline(wet_depth))
            next_sample += sample
    return np.array(times), np.array(levels)

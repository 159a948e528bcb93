"""Blow-up guard: checks a host snapshot for the ways a WCSPH run goes wrong.

Fluid particles that left the domain or the density band were already taken out by the solver
(kind EXCLUDED, as DualSPHysics excludes them); they are counted, and only too many of them
stop the run (more than `max_excluded` of the fluid, as DualSPHysics' PartsOutMax).  A
boundary particle outside the density band stops the run at once."""
from __future__ import annotations

import numpy as np

from ..errors import BlowUp
from ..sph.particles import EXCLUDED, FLUID


def check_state(snap: dict, rho0: float, band: float, lo, hi, max_excluded: float = 1.0) -> int:
    """Raise BlowUp on NaN/inf, |rho/rho0 - 1| > band, a particle outside [lo, hi] that was not
    excluded, or more excluded particles than `max_excluded` of the fluid; returns how many
    particles are excluded."""
    pos, vel, drho, kind = snap["pos"], snap["vel"], snap["drho"], snap["kind"]

    def where(i: int) -> str:
        label = {FLUID: "fluid", EXCLUDED: "excluded fluid"}.get(int(kind[i]), "boundary")
        return f"{label} particle {i} at ({pos[i, 0]:.4g}, {pos[i, 1]:.4g})"

    bad = ~(np.isfinite(pos).all(axis=1) & np.isfinite(vel).all(axis=1) & np.isfinite(drho))
    if bad.any():
        raise BlowUp(f"non-finite state in {int(bad.sum())} particles, first: {where(int(np.argmax(bad)))}")
    excluded = kind == EXCLUDED
    dev = np.where(excluded, 0.0, np.abs(drho) / rho0)
    if dev.max() > band:
        i = int(np.argmax(dev))
        raise BlowUp(f"density rho/rho0 = {1 + drho[i] / rho0:.4f} outside 1 +/- {band:g} "
                     f"for {where(i)}")
    out = np.any((pos < np.asarray(lo)) | (pos > np.asarray(hi)), axis=1) & ~excluded
    if out.any():
        raise BlowUp(f"{int(out.sum())} particles outside the domain, first: {where(int(np.argmax(out)))}")
    n_out, n_fluid = int(excluded.sum()), int(np.count_nonzero(excluded | (kind == FLUID)))
    if n_out > max_excluded * n_fluid:
        raise BlowUp(f"{n_out} fluid particles ({100 * n_out / max(n_fluid, 1):.2g} %) left the domain or the "
                     f"density band, more than "
                     f"numerics.max_excluded = {max_excluded:g} allows; first: {where(int(np.argmax(excluded)))}")
    return n_out

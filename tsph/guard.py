"""Blow-up guard: checks a host snapshot for the ways a WCSPH run goes wrong."""
from __future__ import annotations

import numpy as np

from .geometry import FLUID


class BlowUp(RuntimeError):
    """The simulation state is no longer physical; `str()` says what and where."""


def check_state(snap: dict, rho0: float, band: float, lo, hi) -> None:
    """Raise BlowUp on NaN/inf, |rho/rho0 - 1| > band, or a particle outside [lo, hi]."""
    pos, vel, drho = snap["pos"], snap["vel"], snap["drho"]

    def where(i: int) -> str:
        kind = "fluid" if snap["kind"][i] == FLUID else "boundary"
        return f"{kind} particle {i} at ({pos[i, 0]:.4g}, {pos[i, 1]:.4g})"

    bad = ~(np.isfinite(pos).all(axis=1) & np.isfinite(vel).all(axis=1) & np.isfinite(drho))
    if bad.any():
        raise BlowUp(f"non-finite state in {int(bad.sum())} particles, first: {where(int(np.argmax(bad)))}")
    dev = np.abs(drho) / rho0
    if dev.max() > band:
        i = int(np.argmax(dev))
        raise BlowUp(f"density rho/rho0 = {1 + drho[i] / rho0:.4f} outside 1 +/- {band:g} "
                     f"for {where(i)}")
    out = np.any((pos < np.asarray(lo)) | (pos > np.asarray(hi)), axis=1)
    if out.any():
        raise BlowUp(f"{int(out.sum())} particles left the domain, first: {where(int(np.argmax(out)))}")

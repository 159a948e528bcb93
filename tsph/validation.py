"""Validation against published data shipped in tsph/data (citations in the CSV headers)."""
from __future__ import annotations

import math
from importlib import resources

import numpy as np


def load_reference(name: str) -> np.ndarray:
    """A reference table from tsph/data/<name>.csv ('#' lines are its citation)."""
    text = resources.files("tsph").joinpath("data", f"{name}.csv").read_text()
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return np.array([[float(v) for v in ln.split(",")] for ln in rows[1:]])


def martin_moyce_front_error(t: np.ndarray, x_front: np.ndarray, a: float, g: float,
                             x_max: float, gate_shift: float) -> dict:
    """RMS error of the surge front against Martin & Moyce (1952), in column widths a.

    Dimensionless time T = t sqrt(2g/a) and front Z = x/a.  The data's T is compared without a
    shift and with the customary gate shift (the experiment's gate is lifted, so its front lags:
    the data point at T is compared with the simulation at T - shift).  Points beyond the far
    wall (Z a >= x_max) or outside the simulated time are left out."""
    ref = load_reference("martin_moyce_1952_front")
    T_sim, Z_sim = t * math.sqrt(2.0 * g / a), x_front / a
    out = {"reference": "Martin & Moyce (1952), Table 2", "unit": "column widths a", "column_width_m": a}
    for label, shift in (("no_shift", 0.0), ("gate_shift", gate_shift)):
        T_ref, Z_ref = ref[:, 0] - shift, ref[:, 1]
        use = (Z_ref * a < x_max) & (T_ref >= T_sim[0]) & (T_ref <= T_sim[-1])
        if not np.any(use):
            out[label] = {"rms_Z": None, "points": 0, "shift_T": shift}
            continue
        dz = np.interp(T_ref[use], T_sim, Z_sim) - Z_ref[use]
        out[label] = {"rms_Z": float(np.sqrt(np.mean(dz**2))), "max_abs_Z": float(np.max(np.abs(dz))),
                      "points": int(use.sum()), "shift_T": shift}
    return out

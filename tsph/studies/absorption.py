"""The absorbing paddle's check flume: a regular wave train against a vertical wall.

d = 0.3 m, T = 2.5 s (kd = 0.45, L = 4.1 m), H = 0.06 m, dp = d/15, the wall 4 m from the
paddle, three wave gauges 1.2-2.2 m from it (Mansard & Funke's spacing: L/10 and L/4 apart).
The wall reflects nearly all of the wave, so whatever the paddle does not absorb comes back into
the incident wave. The test of the absorber (tests/test_wavemaker.py) and the log of its drift
(docs/results/absorption/drift.py) run this one flume.
"""
from __future__ import annotations

import numpy as np

from ..analysis.reflection import separate

DEPTH, PERIOD, GAUGES_X = 0.3, 2.5, (1.2, 1.6, 2.2)


def wall_flume_dict(end_time: float = 14.0, absorption: bool = True, dp: float = DEPTH / 15) -> dict:
    """The flume as a raw case (tsph.case.case_from_dict takes it)."""
    return {"name": "wall_flume", "end_time": end_time, "numerics": {"dp": dp},
            "wavemaker": {"kind": "regular", "height": 2 * DEPTH, "wave_height": 0.06, "period": PERIOD,
                          "ramp_periods": 1.0, "absorption": absorption},
            "geometry": {"walls": [{"name": "tank", "points": [[-0.5, 0.0], [4.0, 0.0], [4.0, 3 * DEPTH]]}],
                         "water": [{"box": [0.0, 0.0, 4.0, DEPTH]}]},
            "output": {"interval": 0.02, "probes": [{"kind": "wave_gauge", "name": f"g{i}", "x": x}
                                                    for i, x in enumerate(GAUGES_X)]}}


def incident_and_reflected(sim, t_from: float, periods: int = 2) -> dict:
    """Mansard & Funke's separation (tsph.analysis.reflection.separate) at the flume's gauges over
    `periods` periods from t_from, on a simulation of the flume that has run past them."""
    t = sim.probes[0].table()[:, 0]
    eta = np.array([p.table()[:, 1] for p in sim.probes])
    return separate(t, eta, np.array(GAUGES_X), PERIOD, DEPTH, t_from, t_from + periods * PERIOD)

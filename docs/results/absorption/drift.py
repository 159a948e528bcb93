"""How the absorbing paddle's correction drifts: the wall flume of
tests/test_wavemaker.py::test_absorption_lets_the_wave_reflected_by_a_wall_leave_at_the_paddle
(d = 0.3 m, T = 2.5 s, H = 0.06 m, dp = d/15, a vertical wall 4 m from the paddle), run for 25 s
with the correction logged at every step; per period its mean, least and largest value against
the limit, and per two periods the incident height and K_r at the gauges.

    DRIFT=4 python docs/results/absorption/drift.py > drift_4.csv

`DRIFT=<periods>` sets tsph.wavemaker.DRIFT_PERIODS for the run."""
import os

import numpy as np

import tsph.wavemaker as wavemaker

wavemaker.DRIFT_PERIODS = float(os.environ.get("DRIFT", wavemaker.DRIFT_PERIODS))
from tsph.case import case_from_dict  # noqa: E402
from tsph.reflection import separate  # noqa: E402
from tsph.simulation import Simulation  # noqa: E402

d, period, xs, end = 0.3, 2.5, [1.2, 1.6, 2.2], 25.0
raw = {"name": "wall_flume", "end_time": end, "numerics": {"dp": 0.02},
       "wavemaker": {"kind": "regular", "height": 2 * d, "wave_height": 0.06, "period": period, "ramp_periods": 1.0},
       "geometry": {"walls": [{"name": "tank", "points": [[-0.5, 0.0], [4.0, 0.0], [4.0, 3 * d]]}],
                    "water": [{"box": [0.0, 0.0, 4.0, d]}]},
       "output": {"interval": 0.02, "probes": [{"kind": "wave_gauge", "name": f"g{i}", "x": x} for i, x in enumerate(xs)]}}
sim = Simulation(case_from_dict(raw), arch="cpu", threads=1, out_dir=False, render=False)
paddle, rows = sim.motion, []
absorb = paddle.absorb


def logged(t, eta):
    absorb(t, eta)
    rows.append((t, paddle.state[1]))


paddle.absorb = logged
sim.advance(end)
t, x_c = np.array(rows).T
tg = sim.probes[0].table()[:, 0]
eta = np.array([p.table()[:, 1] for p in sim.probes])
print("drift_periods,period,x_c_mean_m,x_c_least_m,x_c_largest_m,limit_m,H_incident_m,K_r")
for k in range(int(end // period)):
    m = (t >= k * period) & (t < (k + 1) * period)
    waves = separate(tg, eta, np.array(xs), period, d, k * period, (k + 2) * period) if k >= 1 else {}
    print(f"{wavemaker.DRIFT_PERIODS:g},{k},{x_c[m].mean():.4f},{x_c[m].min():.4f},{x_c[m].max():.4f},{paddle.limit:.4f},"
          f"{waves.get('H_incident', float('nan')):.4f},{waves.get('K_r', float('nan')):.3f}")

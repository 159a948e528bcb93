"""How the absorbing paddle's correction drifts: the wall flume of tsph.studies.absorption (the
one tests/test_wavemaker.py::test_absorption_lets_the_wave_reflected_by_a_wall_leave_at_the_paddle
runs: d = 0.3 m, T = 2.5 s, H = 0.06 m, dp = d/15, a vertical wall 4 m from the paddle), run for
25 s with the correction logged at every step; per period its mean, least and largest value
against the limit, and per two periods the incident height and K_r at the gauges.

    DRIFT=4 python docs/results/absorption/drift.py > drift_4.csv

`DRIFT=<periods>` sets tsph.wavemaker.DRIFT_PERIODS for the run."""
import os

import numpy as np

import tsph.wavemaker as wavemaker

wavemaker.DRIFT_PERIODS = float(os.environ.get("DRIFT", wavemaker.DRIFT_PERIODS))
from tsph.case.sections import case_from_dict  # noqa: E402
from tsph.simulation import Simulation  # noqa: E402
from tsph.studies.absorption import PERIOD as period, incident_and_reflected, wall_flume_dict  # noqa: E402

end = 25.0
sim = Simulation(case_from_dict(wall_flume_dict(end)), arch="cpu", threads=1, out_dir=False, render=False)
paddle, rows = sim.motion, []
absorb = paddle.absorb


def logged(t, eta):
    absorb(t, eta)
    rows.append((t, paddle.state[1]))


paddle.absorb = logged
sim.advance(end)
t, x_c = np.array(rows).T
print("drift_periods,period,x_c_mean_m,x_c_least_m,x_c_largest_m,limit_m,H_incident_m,K_r")
for k in range(int(end // period)):
    m = (t >= k * period) & (t < (k + 1) * period)
    waves = incident_and_reflected(sim, k * period) if k >= 1 else {}
    print(f"{wavemaker.DRIFT_PERIODS:g},{k},{x_c[m].mean():.4f},{x_c[m].min():.4f},{x_c[m].max():.4f},{paddle.limit:.4f},"
          f"{waves.get('H_incident', float('nan')):.4f},{waves.get('K_r', float('nan')):.3f}")

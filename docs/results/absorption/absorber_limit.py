"""How far the absorbing paddle's correction reaches on a strongly reflecting beach: run a case
with the correction logged at every step, then its span per wave period.

    python docs/results/absorption/absorber_limit.py runup_case4 numerics.dp=0.1 > limit.csv

`LIMIT=<fraction>` in the environment sets tsph.wavemaker.CORRECTION_LIMIT for the run (the
case's bed must reach behind the larger back stroke that allows)."""
import os
import sys

import numpy as np

import tsph.wavemaker as wavemaker

wavemaker.CORRECTION_LIMIT = float(os.environ.get("LIMIT", wavemaker.CORRECTION_LIMIT))
from tsph.case.sections import load_case  # noqa: E402
from tsph.simulation import Simulation  # noqa: E402

case = load_case(sys.argv[1], sys.argv[2:])
sim = Simulation(case, arch="cpu", threads=1, out_dir=False, render=False)
paddle, rows = sim.motion, []
absorb = paddle.absorb


def logged(t, eta):
    absorb(t, eta)
    rows.append((t, eta, paddle.eta_target(t), paddle.state[1]))


paddle.absorb = logged
sim.advance(case.end_time)
t, eta, target, x_c = np.array(rows).T
period, half = case.wavemaker.period, 0.5 * paddle.base.stroke
print("limit,period,eta_range_m,error_amplitude_m,x_c_min_over_half_stroke,x_c_max_over_half_stroke,fraction_at_limit")
for k in range(int(t.max() // period)):
    m = (t >= k * period) & (t < (k + 1) * period) & np.isfinite(eta)
    err = eta[m] - target[m]
    print(f"{wavemaker.CORRECTION_LIMIT:g},{k},{np.ptp(eta[m]):.3f},{0.5 * np.ptp(err):.3f},{x_c[m].min() / half:.3f},"
          f"{x_c[m].max() / half:.3f},{np.mean(np.abs(x_c[m]) >= paddle.limit * (1 - 1e-6)):.3f}")

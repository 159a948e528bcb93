"""The swash's near-bed speed against its column's mean speed, case 2's uprush, from snapshots.

    python docs/results/runup_convergence/shear.py renders/i17p/c2_d{40,60,80,100}_f01 \\
        renders/i17p/c2_d{40,60}_f0 renders/i17c/c2_d{40,60,80}_col01 > docs/results/runup_convergence/shear.csv

Between t = 13 and 17 s (the ramp wave's uprush), above the still shoreline of the 1:10 beach:
- the fluid is cut into 0.2 m wide columns along the slope;
- a column counts if it holds water at least 0.1 m deep, measured normal to the bed from its
  lowest to its highest particle plus dp, and its mean speed along the slope is at least 0.5 m/s;
- u_bed is the mean speed along the slope of the particles within 0.6 dp of the column's lowest one;
- u_mean is the mean over the whole column.

The table gives the median of u_bed / u_mean and of u_mean, by depth class. The friction law
tau = 1/2 rho f |u| u is evaluated on the near-bed particles' own velocity, so if the ratio falls
with dp, the friction the column feels falls with it, as (u_bed / u_mean)^2.
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

from tsph.observe.snapshots import load_snapshot, snapshot_files

TOE, SLOPE, SHORE_S = np.array([6.0, 0.0]), 0.1, 20.1  # case 2: the beach from (6, 0); still shoreline 20.1 m along it
CLASSES = ((0.1, 0.2), (0.2, 0.4), (0.4, 1.0))


def ratios(run: Path):
    case = json.loads((run / "case.json").read_text())
    dp = case["numerics"]["dp"]
    beta = np.arctan(SLOPE)
    along, normal = np.array([np.cos(beta), np.sin(beta)]), np.array([-np.sin(beta), np.cos(beta)])
    out = []
    for path in snapshot_files(run):
        t, snap = load_snapshot(path)
        if not 13.0 <= t <= 17.0:
            continue
        fluid = snap["kind"] == 0
        p, v = snap["pos"][fluid].astype(float) - TOE, snap["vel"][fluid].astype(float)
        s, height, u = p @ along, p @ normal, v @ along
        up = (s > SHORE_S) & (s < SHORE_S + 10.0)
        column = np.floor(s / 0.2)
        for c in np.unique(column[up]):
            m = up & (column == c)
            if m.sum() < 3:
                continue
            depth = height[m].max() - height[m].min() + dp
            if depth < 0.1 or u[m].mean() < 0.5:
                continue
            bed = m & (height < height[m].min() + 0.6 * dp)
            out.append((depth, u[bed].mean(), u[m].mean()))
    return case, np.array(out)


def main(runs: list[str]) -> None:
    writer = csv.writer(sys.stdout)
    writer.writerow(["run", "dp", "friction", "depth_from_m", "depth_to_m", "columns", "u_bed_over_u_mean", "u_mean_m_s"])
    for run in map(Path, runs):
        case, rows = ratios(run)
        fr = case["friction"]
        for lo, hi in CLASSES:
            k = (rows[:, 0] >= lo) & (rows[:, 0] < hi)
            writer.writerow([run.name, case["numerics"]["dp"], f"{fr['method']} {fr['f']:g}", lo, hi, int(k.sum()),
                             round(float(np.median(rows[k, 1] / rows[k, 2])), 3), round(float(np.median(rows[k, 2])), 3)])


if __name__ == "__main__":
    main(sys.argv[1:])

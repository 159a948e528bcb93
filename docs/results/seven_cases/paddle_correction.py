"""The absorbing paddle's correction over a run, from its snapshots: the paddle particles' mean
displacement minus the target motion (Biesel, with its ramp), per window of 4 s: its mean,
least and largest value, against the absorber's limit.

    python docs/results/seven_cases/paddle_correction.py renders/i18L/c4_none renders/i18L/c1_none \
        > docs/results/seven_cases/paddle_correction.csv
"""
import csv
import glob
import json
import sys

import numpy as np

from tsph.case.sections import case_from_dict
from tsph.sph.particles import PISTON
from tsph.wavemaker import make_motion

WINDOW = 4.0


def windows(run: str, writer) -> None:
    case = case_from_dict(json.load(open(f"{run}/case.json")))
    motion = make_motion(case.wavemaker, case.depth, case.physics.gravity, case.end_time)
    files = sorted(glob.glob(f"{run}/snapshots/*.npz"))
    first = np.load(files[0])
    rest = first["pos"][first["kind"] == PISTON, 0].mean()
    t, c = [], []
    for f in files:
        s = np.load(f)
        t.append(float(s["t"]))
        c.append(s["pos"][s["kind"] == PISTON, 0].mean() - rest - motion.base.position(float(s["t"])))
    t, c = np.array(t), np.array(c)
    for t0 in np.arange(0.0, case.end_time, WINDOW):
        sel = (t >= t0) & (t < t0 + WINDOW)
        if sel.any():
            writer.writerow([run.rstrip("/").split("/")[-1], t0, round(float(c[sel].mean()), 3),
                             round(float(c[sel].min()), 3), round(float(c[sel].max()), 3), round(motion.limit, 3)])


if __name__ == "__main__":
    w = csv.writer(sys.stdout)
    w.writerow(["run", "from_t_s", "mean_correction_m", "least_m", "largest_m", "limit_m"])
    for folder in sys.argv[1:]:
        windows(folder, w)

"""Run-down before each wave: the lowest elevation of the water's edge (the `edge` run-up gauge,
runup.csv) between a wave's peak and the one before it, the first wave's measured from the start
of the run; the peaks are the summary's (tsph.analysis.runup.wave_maxima: the first wave, then the
developed waves).  NaN (no edge on the slope) counts as lowest.

    python docs/results/seven_cases/rundown.py renders/i18L/c[125]_* > docs/results/seven_cases/rundown.csv
"""
import json
import sys
from pathlib import Path

import numpy as np


def rows(run: Path):
    summary = json.loads((run / "summary.json").read_text())
    edge = summary["validation"]["runup"]["runup"]
    t, z = np.loadtxt(run / "runup.csv", delimiter=",", skiprows=2, unpack=True)
    z = np.where(np.isnan(z), -np.inf, z)
    times = list(edge.get("ramp_wave_times") or []) + list(edge.get("wave_times") or [])
    peaks = list(edge.get("ramp_waves") or []) + list(edge.get("per_wave") or [])
    before = 0.0
    for k, (tp, rp) in enumerate(zip(times, peaks)):
        window = (t > before) & (t < tp)
        low = int(np.argmin(np.where(window, z, np.inf)))
        yield run.name, k, round(tp, 2), round(rp, 4), round(float(t[low]), 2), round(float(z[low]), 4)
        before = tp


if __name__ == "__main__":
    print("run,wave,t_peak_s,R_m,t_rundown_s,rundown_m")
    for arg in sys.argv[1:]:
        if (Path(arg) / "summary.json").exists():
            for r in rows(Path(arg)):
                print(",".join(str(v) for v in r))

"""The seven run-up cases in the nonlinear shallow-water model (tsph.models.shallow_water), beside
the SPH runs at column friction f = 0.05: is the developed waves' deficit on the mild slopes in
the waves or in the SPH swash?

    python docs/results/shallow_water/runup.py > docs/results/shallow_water/runup.csv

Each case: its target height H and period T, given at the toe (two depths of flat bed before
the slope) as a sinusoid ramped in over one period, 12 periods, dx = 0.02 m, f = 0 and 0.05, the
run-up gauge at 5 % H (the SPH cases' `edge` gauge).  Per run: the largest run-up of the first
three waves (the first wave on the dry beach), the four waves after it (the waves the SPH table
averages), the settled waves (every maximum from 6 T on), and the reference of the SPH table on
the target height (Hunt on H0, or the non-breaking limit where xi0 > 2.3) with each one's error.
The SPH columns are the f = 0.05 runs of docs/results/seven_cases/table_long.csv (reference on
the measured H_I for the developed waves, on the target for the first wave).
"""
import csv
import sys
from pathlib import Path

import numpy as np

from tsph.case.sections import load_case
from tsph.analysis.runup import references, wave_maxima
from tsph.models.shallow_water import runup_record
from tsph.analysis.validation import wall_slope

HERE = Path(__file__).parent
SPH = HERE.parent / "seven_cases" / "table_long.csv"
PERIODS, SETTLED_FROM, DX = 12, 6, 0.02


def case_wave(c: int):
    case = load_case(f"runup_case{c}")
    beach = next(w for w in case.geometry.walls if w.name == "beach")
    wm = case.wavemaker
    return wm.wave_height, wm.period, case.paddle_depth, wall_slope(beach.points)


def sph_rows() -> dict:
    rows = {}
    for r in csv.DictReader(SPH.open()):
        if r["friction"] == "column" and float(r["f"]) == 0.05 and r["R"] and float(r["dp"]) in (0.05, 0.1):
            rows[int(r["case"])] = r
    return rows


def main() -> None:
    sph = sph_rows()
    out = csv.writer(sys.stdout)
    out.writerow(["case", "slope", "H", "T", "d", "f", "reference", "R_reference", "first_R", "first_error",
                  "R_per_wave", "R", "error", "settled_R", "settled_error", "sph_first_error", "sph_R",
                  "sph_error"])
    for c in range(1, 8):
        height, period, depth, slope = case_wave(c)
        ref = references(height, period, depth, slope)
        for f in (0.0, 0.05):
            t, r = runup_record(height, period, depth, slope, PERIODS * period, f=f, dx=DX)
            peaks = wave_maxima(t, r, period)
            first = int(np.argmax([p for _, p in peaks[:3]]))
            after = [p for _, p in peaks[first + 1:first + 5]]
            settled = [p for tp, p in peaks if tp >= SETTLED_FROM * period]
            rr = ref["R_reference"]
            s = sph.get(c) if f == 0.05 else None
            out.writerow([c, f"1:{round(1 / slope):d}", height, period, depth, f, ref["reference"], round(rr, 4),
                          round(peaks[first][1], 4), round(peaks[first][1] / rr - 1, 4),
                          " ".join(f"{p:.3f}" for p in after), round(np.mean(after), 4),
                          round(np.mean(after) / rr - 1, 4), round(np.mean(settled), 4),
                          round(np.mean(settled) / rr - 1, 4),
                          s["ramp_error_on_target"] if s else "", s["R"] if s else "",
                          s["error_reference"] if s else ""])
            sys.stdout.flush()


if __name__ == "__main__":
    main()

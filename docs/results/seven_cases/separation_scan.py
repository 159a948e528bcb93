"""How well a run's three flat-bed gauges separate incident and reflected waves: Mansard & Funke's
least squares at the fundamental with the wavenumber scaled from linear theory's k by 0.6-1.4.
The residual says which k the records prefer; the spread of H_I over the scan is what the array
cannot tell apart.

    python docs/results/seven_cases/separation_scan.py renders/i18h/c4_none > docs/results/seven_cases/separation_scan.csv
"""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from tsph.analysis.reflection import SAMPLES_PER_PERIOD, conditioning
from tsph.wavemaker import wavenumber


def scan(run: Path, writer) -> None:
    case = json.loads((run / "case.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    wm, g = case["wavemaker"], case["physics"]["gravity"]
    depth = case["geometry"]["water"][0]["box"][3]
    gauges = [p for p in case["output"]["probes"] if p["kind"] == "wave_gauge"]
    recs = [np.loadtxt(run / f"{p['name']}.csv", delimiter=",", skiprows=2) for p in gauges]
    n = min(len(r) for r in recs)
    t, eta, x = recs[0][:n, 0], np.array([r[:n, 1] for r in recs]), np.array([p["x"] for p in gauges], float)
    t_from, period = summary["validation"]["reflection"]["from_t"], wm["period"]
    periods = int((t[-1] - t_from) // period)
    grid = t_from + np.arange(periods * SAMPLES_PER_PERIOD) * (period / SAMPLES_PER_PERIOD)
    b = np.fft.rfft(np.array([np.interp(grid, t, e) for e in eta]), axis=1)[:, periods] * (2.0 / len(grid))
    k0 = wavenumber(2.0 * math.pi / period, depth, g)
    for scale in np.round(np.arange(0.6, 1.401, 0.1), 2):
        a = np.column_stack([np.exp(-1j * k0 * scale * x), np.exp(1j * k0 * scale * x)])
        z, *_ = np.linalg.lstsq(a, b, rcond=None)
        writer.writerow([run.name, f"{x.max() - x.min():g}", round(2 * math.pi / k0, 2),
                         round(conditioning(x, period, depth, g), 3), scale, round(2 * abs(z[0]), 3),
                         round(2 * abs(z[1]), 3), round(abs(z[1]) / abs(z[0]), 3),
                         round(float(np.linalg.norm(a @ z - b)), 4)])


if __name__ == "__main__":
    w = csv.writer(sys.stdout)
    w.writerow(["run", "array span [m]", "L linear [m]", "conditioning D (best 4.5)", "k / k_linear",
                "H_I fundamental [m]", "H_R fundamental [m]", "K_r", "residual [m]"])
    for folder in sys.argv[1:]:
        scan(Path(folder), w)

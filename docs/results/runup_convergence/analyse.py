"""Per-wave run-up of the runs in a folder, from their snapshots, with three gauges.

    python docs/results/runup_convergence/analyse.py renders/i17 > docs/results/runup_convergence/runup.csv

Each run folder (written by `tsph run ... --set output.snapshot_interval=0.1`) is measured again
on its snapshots (tsph.snapshots) by: the `edge` gauge at wet_depth = 0.05 m and 0.10 m (5 and
10 % of H), and `top_particle`.  Wave k's maximum is taken over [t0 + (k - 1) T, t0 + k T), t0
the case's analysis start (tsph.validation: the first developed wave reaches the shoreline), so
wave 0 is the ramp wave.  References: SPM (ACES) on the target height H, and Hunt's formula in its
deep-water form, on H0 = H / Ks (linear shoaling, Ks = sqrt(c_g0 / c_g(d))), the form the Coastal
Engineering Manual gives; Hunt on H itself (R_hunt) reads 7-10 % high in these flumes.
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

from tsph.case import case_from_dict
from tsph.probes import make_probes
from tsph.snapshots import load_snapshot, snapshot_files
from tsph.runup import group_velocity, hunt
from tsph.validation import validate

GAUGES = {"edge_0.05": {"method": "edge", "wet_depth": 0.05}, "edge_0.10": {"method": "edge", "wet_depth": 0.10},
          "top": {"method": "top_particle"}}


def measure(run: Path) -> list[dict]:
    raw = json.loads((run / "case.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    probes = [p for p in raw["output"]["probes"] if p["kind"] != "runup"]
    wall = next(p["wall"] for p in raw["output"]["probes"] if p["kind"] == "runup")
    raw["output"]["probes"] = probes + [{"kind": "runup", "name": name, "wall": wall, "layer": 2.0, **g}
                                        for name, g in GAUGES.items()]
    case = case_from_dict(raw)
    gauges = [p for p in make_probes(case, None) if p.spec.kind == "runup"]
    for path in snapshot_files(run):
        t, snap = load_snapshot(path)
        for g in gauges:
            g.record(t, snap)
    val = validate(case, gauges)["runup"]
    period, height = case.wavemaker.period, case.wavemaker.wave_height
    h0 = height / np.sqrt(9.81 * period / (4 * np.pi) / group_velocity(period, case.paddle_depth))
    slope = val[gauges[0].name]["slope"]
    rows = []
    for g in gauges:
        tab = g.table()
        t0 = val[g.name]["from_t"]
        for k in range(0, 3):
            sel = (tab[:, 0] >= t0 + (k - 1) * period) & (tab[:, 0] < t0 + k * period) & np.isfinite(tab[:, 1])
            if not np.any(sel) or tab[sel, 0].max() < t0 + k * period - 0.5:  # a window the run did not finish
                continue
            rows.append({"run": run.name, "case": case.name, "dp": case.numerics.dp,
                         "d_over_dp": round(case.depth / case.numerics.dp), "friction": f"{case.friction.method} {case.friction.f:g}",
                         "wall_viscosity": case.physics.wall_viscosity, "particles": summary.get("particles", {}).get("total", ""),
                         "wall_s": round(summary.get("wall_time_s", float("nan"))), "gauge": g.name, "wave": k,
                         "window": f"{t0 + (k - 1) * period:.1f}-{t0 + k * period:.1f}",
                         "R": round(float(tab[sel, 1].max()), 4),
                         "R_hunt_H0": round(hunt(h0, period, slope), 4),
                         "R_hunt": round(val[g.name]["R_hunt"], 4), "R_spm": round(val[g.name]["R_spm"], 4)})
    return rows


def main(folder: str) -> None:
    runs = sorted(p.parent for p in Path(folder).glob("*/summary.json"))
    writer = None
    for run in runs:
        for row in measure(run):
            if writer is None:
                writer = csv.DictWriter(sys.stdout, fieldnames=list(row))
                writer.writeheader()
            writer.writerow(row)
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1])

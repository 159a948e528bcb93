"""Per-wave run-up of the runs in a folder, from their snapshots, with three gauges.

    python docs/results/runup_convergence/analyse.py renders/i17 renders/i17_prelim > docs/results/runup_convergence/runup.csv

Each run folder (written by `tsph run ... --set output.snapshot_interval=0.1`) is measured again
on its snapshots (tsph.observe.snapshots) by: the `edge` gauge at wet_depth = 0.025, 0.05 and 0.10 m
(2.5, 5 and 10 % of H in cases 2 and 4), and `top_particle`.  Each wave's run-up is a maximum of
the record (`tsph.analysis.runup.wave_maxima`); wave 0 is the paddle's ramp wave, wave 1 the first developed one.
(Fixed windows from linear celerity, t0 + k T, missed them: case 2's wave-1 window 18.5-26.5 s
opens on the ramp wave's backwash and closes before the developed wave's peak, at 26-28 s.)
A run continued by a warm restart (RUN_DIR.cont, as case 2's were) is read on after its own snapshots.  References: SPM (ACES) on the target height H, and Hunt's formula in its
deep-water form, on H0 = H / Ks (linear shoaling, Ks = sqrt(c_g0 / c_g(d))), the form the Coastal
Engineering Manual gives; Hunt on H itself (R_hunt) reads 7-10 % high in these flumes.
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

from tsph.case.sections import case_from_dict
from tsph.observe.probes import make_probes
from tsph.analysis.runup import wave_maxima
from tsph.observe.snapshots import load_snapshot, snapshot_files
from tsph.analysis.validation import validate

GAUGES = {"edge_0.025": {"method": "edge", "wet_depth": 0.025}, "edge_0.05": {"method": "edge", "wet_depth": 0.05},
          "edge_0.10": {"method": "edge", "wet_depth": 0.10}, "top": {"method": "top_particle"}}


def measure(run: Path) -> list[dict]:
    raw = json.loads((run / "case.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    cont = run.with_name(run.name + ".cont")
    wall_s = summary.get("wall_time_s", float("nan"))
    files = snapshot_files(run)
    if (cont / "summary.json").exists():  # continued to a later end (a warm restart)
        wall_s += json.loads((cont / "summary.json").read_text()).get("wall_time_s", float("nan"))
        files += snapshot_files(cont)
    probes = [p for p in raw["output"]["probes"] if p["kind"] != "runup"]
    wall = next(p["wall"] for p in raw["output"]["probes"] if p["kind"] == "runup")
    raw["output"]["probes"] = probes + [{"kind": "runup", "name": name, "wall": wall, "layer": 2.0, **g}
                                        for name, g in GAUGES.items()]
    case = case_from_dict(raw)
    gauges = [p for p in make_probes(case, None) if p.spec.kind == "runup"]
    last = -np.inf
    for path in files:
        t, snap = load_snapshot(path)
        if t <= last + 1e-9:
            continue
        last = t
        for g in gauges:
            g.record(t, snap)
    val = validate(case, gauges)["runup"]
    period = case.wavemaker.period
    rows = []
    for g in gauges:
        tab = g.table()
        for k, (t_peak, r) in enumerate(wave_maxima(tab[:, 0], tab[:, 1], period)):
            rows.append({"set": run.parent.name, "run": run.name, "case": case.name, "dp": case.numerics.dp,
                         "d_over_dp": round(case.depth / case.numerics.dp),
                         "friction": f"{case.friction.method} {case.friction.f:g}",
                         "wall_viscosity": case.physics.wall_viscosity,
                         "particles": summary.get("particles", {}).get("total", ""),
                         "wall_s": round(wall_s), "end_s": round(float(tab[-1, 0]), 2), "gauge": g.name, "wave": k,
                         "t_peak": round(t_peak, 2), "R": round(r, 4), "R_hunt_H0": round(val[g.name]["R_hunt"], 4),
                         "R_hunt": round(val[g.name]["R_hunt_on_H"], 4), "R_spm": round(val[g.name]["R_spm"], 4)})
    return rows


def main(folders: list[str]) -> None:
    runs = sorted(p.parent for f in folders for p in Path(f).glob("*/summary.json") if not p.parent.name.endswith(".cont"))
    writer = None
    for run in runs:
        for row in measure(run):
            if writer is None:
                writer = csv.DictWriter(sys.stdout, fieldnames=list(row))
                writer.writeheader()
            writer.writerow(row)
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])

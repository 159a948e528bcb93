"""Each wave's run-up read by run-up wires at several depths and by the top particle, with the
swash sheet beyond the edge, from the runs' snapshots.

    python docs/results/swash/analyse.py RUN_DIR... > docs/results/swash/swash.csv

Each run folder (written by `tsph run ... --set output.snapshot_interval=S`) is measured again on
its snapshots (tsph.observe.snapshots): the `edge` gauge (tsph.observe.swash) at the wire depths
DEPTHS (fractions of the wave height H), and `top_particle`.  A wave's run-up is a maximum of the
record: `tsph.analysis.runup.wave_maxima` for regular waves (wave 0 the paddle's ramp wave), the
record's largest value for a solitary wave.  At each maximum of a wire the row gives the sheet
beyond its edge (length along the slope, mean thickness, mass per metre of flume width) and the
tip's elevation (the bed's elevation at the sheet's end on the gauge's datum: a wire at depth 0);
the "tip" rows are the maxima of the 0.05 H wire's tip record.
"""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from tsph.analysis.reanalysis import at_rest
from tsph.analysis.runup import wave_maxima
from tsph.case.sections import case_from_dict
from tsph.observe.probes import make_probes
from tsph.observe.snapshots import load_snapshot, snapshot_files

DEPTHS = (0.025, 0.05, 0.10, 0.15)  # wire depths [H]
TIP_OF = 0.05  # the tip's own record ("tip" rows) from this wire's sheet


def gauges_of(raw: dict) -> tuple[dict, str]:
    """The run's case with its run-up gauges replaced by the study's."""
    wall = next(p["wall"] for p in raw["output"]["probes"] if p["kind"] == "runup")
    height = raw["wavemaker"]["wave_height"] if raw["wavemaker"]["kind"] != "none" else raw["initial_wave"]["height"]
    probes = [p for p in raw["output"]["probes"] if p["kind"] != "runup"]
    probes += [{"kind": "runup", "name": f"wire_{f:g}H", "wall": wall, "method": "edge", "wet_depth": f * height}
               for f in DEPTHS]
    probes += [{"kind": "runup", "name": "top", "wall": wall, "method": "top_particle", "layer": 2.0}]
    raw["output"]["probes"] = probes
    return raw, height


def measure(run: Path) -> list[dict]:
    raw, height = gauges_of(json.loads((run / "case.json").read_text()))
    summary = json.loads((run / "summary.json").read_text())
    case = case_from_dict(raw)
    gauges = [p for p in make_probes(case, None, rest=at_rest(case)) if p.spec.kind == "runup"]
    for path in snapshot_files(run):
        t, snap = load_snapshot(path)
        for g in gauges:
            g.record(t, snap)
    regular = case.wavemaker.kind == "regular"
    excluded = summary.get("excluded", {})
    base = {"run": run.name, "case": case.name, "dp": case.numerics.dp, "h_over_dp": round(case.numerics.h_over_dp, 3),
            "d_over_dp": round(case.depth / case.numerics.dp, 1), "H": height,
            "particles": summary["particles"]["total"], "wall_s": round(summary["wall_time_s"]),
            "lost": excluded.get("count", 0)}
    rows = []
    records = [(g, g.table()) for g in gauges]
    wire = next(g for g in gauges if g.name == f"wire_{TIP_OF:g}H")
    records.append((None, wire.table()[:, [0, 2]]))  # its tip's record: a wire at depth 0
    for g, tab in records:
        if regular:
            peaks = wave_maxima(tab[:, 0], tab[:, 1], case.wavemaker.period)
        else:
            i = int(np.nanargmax(tab[:, 1]))
            peaks = [(float(tab[i, 0]), float(tab[i, 1]))]
        for k, (t_peak, r) in enumerate(peaks):
            row = {**base, "gauge": g.name if g else "tip", "wire_depth": g.wet_depth if g and g.spec.method == "edge" else "",
                   "wave": k, "t_peak": round(t_peak, 3), "R": round(r, 5)}
            if g and g.spec.method == "edge":
                at = tab[int(np.argmin(np.abs(tab[:, 0] - t_peak)))]
                tip, length, thickness, mass = at[2:6]
                row.update(sheet_length=round(length, 4),
                           sheet_thickness=round(thickness, 5) if math.isfinite(thickness) else "",
                           sheet_thickness_dp=round(thickness / case.numerics.dp, 2) if math.isfinite(thickness) else "",
                           sheet_mass=round(mass, 2), tip=round(tip, 5))
            rows.append(row)
    return rows


def main(folders: list[str]) -> None:
    writer = None
    fields = None
    for run in sorted(Path(f) for f in folders):
        for row in measure(run):
            if writer is None:
                fields = list(row) + [k for k in ("sheet_length", "sheet_thickness", "sheet_thickness_dp",
                                                  "sheet_mass", "tip") if k not in row]
                writer = csv.DictWriter(sys.stdout, fieldnames=fields)
                writer.writeheader()
            writer.writerow(row)
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])

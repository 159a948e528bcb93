"""The swash tongue at its highest: the water's depth normal to the slope against the bed's
elevation above the still level, one line per run, at the maximum of each wave's run-up read by
the 0.05 H wire (swash.csv, analyse.py).

    python docs/results/swash/profiles.py swash.csv WAVE OUT.png RUN_DIR...

Each run's snapshot nearest its own peak time of wave WAVE is binned along the slope
(tsph.observe.swash.slope_water, bins of 2 dp), from a quarter of the depth below the still water
up; the dotted line is the wire's depth.
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tsph.case.sections import case_from_dict  # noqa: E402
from tsph.layout.walls import polyline_point  # noqa: E402
from tsph.observe.snapshots import load_snapshot, snapshot_files  # noqa: E402
from tsph.observe.swash import slope_water  # noqa: E402
from tsph.sph.particles import FLUID  # noqa: E402

WIRE = "wire_0.05H"


def main(table: str, wave: int, out: str, runs: list[str]) -> None:
    rows = list(csv.DictReader(open(table)))
    fig, ax = plt.subplots(figsize=(9, 4.2))
    depth = None
    for run in map(Path, runs):
        peak = next((r for r in rows if r["run"] == run.name and r["gauge"] == WIRE and int(r["wave"]) == wave), None)
        if peak is None:
            continue
        case = case_from_dict(json.loads((run / "case.json").read_text()))
        gauge = next(p for p in case.output.probes if p.kind == "runup")
        points = next(w.points for w in case.geometry.walls if w.name == gauge.wall)
        files = snapshot_files(run)
        times = np.array([float(np.load(f)["t"]) for f in files])  # reads the time alone
        t, snap = load_snapshot(files[int(np.argmin(np.abs(times - float(peak["t_peak"]))))])
        water = slope_water(points, snap["pos"][snap["kind"] == FLUID], case.numerics.dp)
        arcs = (np.arange(len(water.depth)) + 0.5) * water.width
        bed = np.array([polyline_point(points, a)[1] for a in arcs]) - case.still_level
        keep = bed > -0.25 * case.depth  # the upper swash
        label = f"dp {case.numerics.dp:g} m (d/{case.depth / case.numerics.dp:.0f}), h/dp {case.numerics.h_over_dp:.3g}, t {t:.2f} s"
        ax.step(bed[keep], water.depth[keep], where="mid", lw=1.0, label=label)
        depth = float(peak["wire_depth"])
    if depth is not None:
        ax.axhline(depth, color="k", ls=":", lw=0.8, label=f"the wire's depth, {depth:g} m")
        ax.set_ylim(0.0, 8 * depth)
    ax.set_xlabel("bed elevation above the still water [m]")
    ax.set_ylabel("water depth normal to the slope [m]")
    ax.set_title(f"The swash tongue at the run-up maximum of wave {wave} ({WIRE})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:])

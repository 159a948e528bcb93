"""Where the water of a run-up flume is on average, over the developed waves: the mean level at
the wave gauges, the mean paddle position, and the mean volume of water landward of the still
shoreline (the swash lens, which held no water at rest).  In a closed flume that lens is taken
from the water seaward of it, so the mean level there drops; a laboratory flume many wavelengths
long loses a negligible depth to the same lens.

    python docs/results/seven_cases/mean_level.py --profile docs/results/seven_cases/mean_depth_profile.csv \
        renders/i18h/c4_none [more run folders] > docs/results/seven_cases/mean_level.csv

Reads the run's case.json, summary.json (the analysis window starts where its run-up gauge's does),
the gauge CSVs and snapshots/ (output.snapshot_interval > 0).  Per run: the window, the mean eta
at each gauge [m], the mean paddle displacement [m], the mean water area landward of the
shoreline [m^2], and that area spread over the flume's seaward length [m] (the level drop it
would cause if it came evenly from there).
"""
import csv
import glob
import json
import sys
from pathlib import Path

import numpy as np


def shoreline_x(case: dict) -> float:
    """Where the still water line meets the beach (the first wall segment rising through d)."""
    d = case["geometry"]["water"][0]["box"][3]
    for wall in case["geometry"]["walls"]:
        (x0, y0), (x1, y1) = wall["points"][0], wall["points"][-1]
        if y0 <= d < y1:
            return x0 + (d - y0) * (x1 - x0) / (y1 - y0)
    raise ValueError("no wall rises through the still water level")


def measure(run: Path) -> dict:
    case = json.loads((run / "case.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    gauge = summary["validation"]["runup"]["runup"]
    times = gauge.get("wave_times") or []
    start = gauge["from_t"] if gauge.get("from_t") is not None else 0.5 * case["end_time"]
    if len(times) > 1:  # from the first developed wave's peak less half a period: the developed waves only
        start = max(start, times[0] - 0.5 * (times[1] - times[0]))
    x_shore = shoreline_x(case)
    dp = case["numerics"]["dp"]
    row = {"run": run.name, "window_start_s": round(start, 2), "end_s": case["end_time"],
           "x_shoreline_m": round(x_shore, 3)}
    for probe in case["output"]["probes"]:
        if probe["kind"] == "wave_gauge":
            t, eta = np.loadtxt(run / f"{probe['name']}.csv", delimiter=",", skiprows=2, unpack=True)
            row[f"mean_eta_{probe['name']}_m"] = round(float(eta[t >= start].mean()), 4)
    lens, paddle = [], []
    x_rest = None
    edges = np.arange(-2.0, x_shore + 8.0 + 1e-9, BIN)
    area, at_rest = np.zeros(len(edges) - 1), None
    for path in sorted(glob.glob(str(run / "snapshots" / "snap_*.npz"))):
        with np.load(path) as snap:
            pos, kind = snap["pos"], snap["kind"]
            if x_rest is None:
                x_rest = pos[kind == 2, 0].mean()
                at_rest = np.histogram(pos[kind == 0, 0], edges)[0] * dp * dp
            if float(snap["t"]) < start:
                continue
            lens.append(np.count_nonzero((kind == 0) & (pos[:, 0] > x_shore)) * dp * dp)
            paddle.append(pos[kind == 2, 0].mean() - x_rest)
            area += np.histogram(pos[kind == 0, 0], edges)[0] * dp * dp
    PROFILES[run.name] = (edges, (area / max(len(lens), 1) - at_rest) / BIN)
    row["snapshots"] = len(lens)
    row["mean_paddle_dx_m"] = round(float(np.mean(paddle)), 4)
    row["mean_lens_area_m2"] = round(float(np.mean(lens)), 4)
    row["lens_over_seaward_length_m"] = round(float(np.mean(lens)) / x_shore, 4)
    return row


BIN = 0.5  # [m] the profile's bins along the flume
PROFILES = {}  # run -> (bin edges, mean change of the water's depth over the window [m])


def write_profiles(path: str) -> None:
    """The mean depth change per bin (water area per metre, time mean minus at rest): where the
    water went.  Near the paddle a bin is partly the paddle's at times, so it reads low there."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run", "x_from [m]", "x_to [m]", "mean depth change [m]"])
        for run, (edges, change) in PROFILES.items():
            w.writerows([run, round(a, 2), round(b, 2), round(float(c), 4)] for a, b, c in zip(edges[:-1], edges[1:], change))


if __name__ == "__main__":
    args = sys.argv[1:]
    profile = None
    if args[:1] == ["--profile"]:
        profile, args = args[1], args[2:]
    rows = [measure(Path(p)) for p in args]
    if profile:
        write_profiles(profile)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    w = csv.DictWriter(sys.stdout, fieldnames=keys)
    w.writeheader()
    w.writerows(rows)

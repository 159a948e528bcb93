"""The markdown tables of README.md in this folder, from runup.csv (analyse.py).

    python docs/results/runup_convergence/table.py docs/results/runup_convergence/runup.csv
"""
import csv
import sys
from collections import defaultdict

GAUGES = ("edge_0.05", "edge_0.10", "edge_0.025", "top")


def main(path: str) -> None:
    # the runs with the artificial viscosity's nu held at d/40's (run names ending _nu40) are not of the series
    rows = [r for r in csv.DictReader(open(path)) if r["wall_viscosity"] == "False" and "_nu" not in r["run"]]
    final = {r["run"] for r in rows if r["set"] == "i17"}
    rows = [r for r in rows if r["set"] == "i17" or r["run"] not in final]  # a rerun on the final layout wins
    res = sorted({int(r["d_over_dp"]) for r in rows})
    by = defaultdict(dict)
    walls = defaultdict(dict)
    for r in rows:
        by[(r["case"], r["friction"], r["wave"], r["gauge"])][int(r["d_over_dp"])] = float(r["R"])
        walls[(r["case"], r["friction"])][int(r["d_over_dp"])] = (r["particles"], r["wall_s"])
    refs = {r["case"]: (float(r["R_hunt_H0"]), float(r["R_spm"])) for r in rows}
    peaks = defaultdict(list)
    for r in rows:
        peaks[(r["case"], r["friction"], r["wave"])].append(float(r["t_peak"]))
    print("| case, friction, wave (peak times) | gauge | " + " | ".join(f"d/{d}" for d in res) + " | last step |")
    print("|---|---|" + "---|" * len(res) + "---|")
    for (case, fr, wave, gauge) in sorted(by, key=lambda k: (k[0], k[1], k[2], GAUGES.index(k[3]))):
        v = by[(case, fr, wave, gauge)]
        cells = [f"{v[d]:.3f}" if d in v else "" for d in res]
        have = [d for d in res if d in v]
        step = f"{100 * (v[have[-1]] / v[have[-2]] - 1):+.1f} %" if len(have) > 1 else ""
        times = peaks[(case, fr, wave)]
        print(f"| {case[-5:]}, {fr}, {wave} ({min(times):.1f}-{max(times):.1f} s) | {gauge} | " + " | ".join(cells)
              + f" | {step} |")
    print()
    print("| case | Hunt on H0 / SPM (m) | friction | " + " | ".join(f"d/{d} particles, wall s" for d in res) + " |")
    print("|---|---|---|" + "---|" * len(res))
    for (case, fr), v in sorted(walls.items()):
        cells = [f"{v[d][0]}, {v[d][1]}" if d in v else "" for d in res]
        print(f"| {case[-5:]} | {refs[case][0]:.3f} / {refs[case][1]:.3f} | {fr} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1])

"""R against resolution from runup.csv (analyse.py): one panel per case and wave, the three
gauges, with and without friction; Hunt (on H0) and SPM as lines.

    python docs/results/runup_convergence/plot.py docs/results/runup_convergence/runup.csv
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"edge_0.025": "v-.", "edge_0.05": "o-", "edge_0.10": "s--", "top": "^:"}
COLOUR = {"none 0": "tab:blue", "smoothed 0.1": "tab:red"}


def main(path: str) -> None:
    # the runs with the artificial viscosity's nu held at d/40's (run names ending _nu40) are not of the series
    rows = [r for r in csv.DictReader(open(path)) if r["wall_viscosity"] == "False" and "_nu" not in r["run"]]
    final = {r["run"] for r in rows if r["set"] == "i17"}
    rows = [r for r in rows if r["set"] == "i17" or r["run"] not in final]  # a rerun on the final layout wins
    panels = sorted({(r["case"], int(r["wave"])) for r in rows})
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4), squeeze=False)
    for ax, (case, wave) in zip(axes[0], panels):
        sel = [r for r in rows if r["case"] == case and int(r["wave"]) == wave]
        for (gauge, fr) in sorted({(r["gauge"], r["friction"]) for r in sel}):
            pts = sorted((int(r["d_over_dp"]), float(r["R"])) for r in sel if r["gauge"] == gauge and r["friction"] == fr)
            ax.plot(*zip(*pts), STYLE[gauge], color=COLOUR.get(fr, "k"), label=f"{gauge}, {fr}")
        ref = sel[0]
        for key, name in (("R_spm", "SPM"), ("R_hunt_H0", "Hunt (H0)")):
            ax.axhline(float(ref[key]), color="grey", lw=1)
            ax.text(ax.get_xlim()[0], float(ref[key]), f" {name}", va="bottom", color="grey", fontsize=8)
        ax.set_title(f"{case}, wave {wave}")
        ax.set_xlabel("d / dp")
        ax.set_ylabel("R [m]")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    out = Path(path).with_suffix(".png")
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main(sys.argv[1])

"""The swash study's tables from swash.csv (analyse.py): each gauge's run-up per run, the
developed waves' mean and how many (regular waves: waves 1 and on, as the run's validation counts
them) and the paddle's ramp wave (wave 0); a solitary wave: its one maximum; the sheet beyond
the 0.05 H wire at its maxima and the film under the top particle at its maxima, each as length
[m], mean thickness [particle rows], mass [kg per metre of flume].

    python docs/results/swash/table.py docs/results/swash/swash.csv > docs/results/swash/table.md
"""
import csv
import sys
from collections import defaultdict

import numpy as np


def main(path: str) -> None:
    rows = list(csv.DictReader(open(path)))
    runs = sorted({(r["case"], float(r["h_over_dp"]), -float(r["dp"]), r["run"]) for r in rows})
    by = defaultdict(list)
    for r in rows:
        by[(r["run"], r["gauge"])].append(r)
    gauges = list(dict.fromkeys(r["gauge"] for r in rows))
    for case in dict.fromkeys(c for c, *_ in runs):
        mine = [x for x in runs if x[0] == case]
        regular = any(int(r["wave"]) > 0 for r in rows if r["case"] == case)
        print(f"\n### {case}: {'the developed waves mean (how many); the ramp wave' if regular else 'the maximum'} [m]\n")
        print("| run | d/dp | h/dp | particles | wall [s] | lost (over the top) | into a wall (deepest [dp]) | "
              "through | " + " | ".join(gauges) + " | sheet beyond the 0.05 H wire | film under the top particle |")
        print("|---" * (10 + len(gauges)) + "|")
        for _, h, _, run in mine:
            cells, first = [], None
            for g in gauges:
                waves = [r for r in by[(run, g)] if (int(r["wave"]) >= 1) == regular]
                first_wave = [r for r in by[(run, g)] if int(r["wave"]) == 0]
                cells.append((f"{np.mean([float(r['R']) for r in waves]):.3f}" + (f" ({len(waves)})" if regular else "")
                              if waves else "") + (f"; {float(first_wave[0]['R']):.3f}" if regular and first_wave else ""))
                first = first or (by[(run, g)][0] if by[(run, g)] else None)
            sheets = [_sheet([r for r in by[(run, g)] if (int(r["wave"]) >= 1) == regular]) for g in ("wire_0.05H", "top")]
            print(f"| {run} | {float(first['d_over_dp']):g} | {h:g} | {first['particles']} | {first['wall_s']} | "
                  f"{first['lost']} ({first['over_the_top']}) | {first['into_a_wall']} ({first['deepest_dp']}) | "
                  f"{first['through_a_wall']} | " + " | ".join(cells) + f" | {sheets[0]} | {sheets[1]} |")


def _sheet(rows: list[dict]) -> str:
    """The waves' mean sheet: length [m], thickness [particle rows], mass [kg/m]."""
    if not rows:
        return ""
    thick = [float(r["sheet_thickness_dp"]) for r in rows if r["sheet_thickness_dp"]]
    return (f"{np.mean([float(r['sheet_length']) for r in rows]):.2f}, " + (f"{np.mean(thick):.2f}" if thick else "-")
            + f", {np.mean([float(r['sheet_mass']) for r in rows]):.0f}")


if __name__ == "__main__":
    main(sys.argv[1])

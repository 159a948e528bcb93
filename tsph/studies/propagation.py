"""The propagation benchmark's candidates side by side: finished runs of solitary_flat_bed (and
regular_flat_bed) measured again (tsph.analysis.propagation) into one table and the Pareto
plot of run time against crest error, one point per candidate and resolution.

    python -m tsph.studies.propagation RUN_DIR ... --out docs/results/propagation

A run's candidate is read from its case (h/dp, precision, shifting, and any other numerics or
physics field it sets away from the solitary case's own), so the table says what each run was.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

from ..analysis.propagation import CANDIDATE_FIELDS, TARGETS, off_defaults, propagation, regular_propagation
from ..errors import CaseError
from .plots import pareto_front

def candidate(case: dict) -> str:
    """What a run's numerics were, in a few words: its h/dp and whatever else it set away from
    the schema's defaults (`off_defaults`)."""
    words = [f"h/dp {case['numerics']['h_over_dp']:g}"]  # case.json holds every field
    words += [f"{key} {value}" for key, value in off_defaults(case, CANDIDATE_FIELDS[1:]).items()]
    return ", ".join(words)


def measure(run_dir: Path) -> dict:
    """One finished run: its candidate, resolution, cost and error."""
    run_dir = Path(run_dir)
    try:
        case = json.loads((run_dir / "case.json").read_text())
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError) as err:
        raise CaseError(f"{run_dir}: not a finished run (needs case.json and summary.json): {err}") from None
    row = {"run": run_dir.name, "case": case["name"], "candidate": candidate(case), "dp_m": case["numerics"]["dp"],
           "particles": summary["particles"]["total"], "steps": summary["steps"], "wall_time_s": summary["wall_time_s"],
           "wall_s_per_simulated_s": summary["wall_time_s"] / case["end_time"],
           "threads": summary.get("cpu_threads")}
    if case.get("initial_wave", {}).get("kind", "none") != "none":
        r = propagation(run_dir)
        by = {g["name"]: g for g in r["gauges"]}
        row.update({"H_over_d": r["H_over_d"], "H_over_dp": r["H_over_dp"], "d_over_dp": r["d_over_dp"],
                    "distance_d": r["target_distance_d"], "crest_error": r["crest_error"],
                    "keulegan_error": r["keulegan_error"], "celerity_error": r["celerity_error"],
                    "energy_change": r.get("energy_change", math.nan),
                    **{f"crest_{n}": g["crest_over_H"] for n, g in by.items()}})
    else:
        r = regular_propagation(run_dir)
        row.update({"H_over_dp": r["H_over_dp"], "d_over_dp": r["d_over_dp"], "height_error": r["height_error"],
                    "decay": r["decay"], **{f"H_{g['name']}": g["height_m"] for g in r["gauges"]}})
    return row


def write(rows: list[dict], out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / "candidates.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    return [out / "candidates.csv", *plot(rows, out)]


def plot(rows: list[dict], out: Path) -> list[Path]:
    from ..output.plots import pyplot

    plt = pyplot()
    written = []
    for h_over_d in sorted({r["H_over_d"] for r in rows if "crest_error" in r}):
        sel = [r for r in rows if r.get("H_over_d") == h_over_d and math.isfinite(r["crest_error"])]
        fig, ax = plt.subplots(figsize=(10, 6))
        for r in sel:
            ax.scatter(r["wall_s_per_simulated_s"], 100 * abs(r["crest_error"]), color="C0")
            ax.annotate(f"{r['candidate']}, d/{r['d_over_dp']:.0f}", (r["wall_s_per_simulated_s"], 100 * abs(r["crest_error"])),
                        fontsize=6, xytext=(4, -3 + 6 * (sel.index(r) % 3 - 1)), textcoords="offset points")
        front = pareto_front([(r["wall_s_per_simulated_s"], 100 * abs(r["crest_error"])) for r in sel])
        ax.plot(*zip(*front), "C1--", lw=1, label="Pareto front")
        ax.axhline(100 * TARGETS["crest"], color="k", ls=":", lw=1, label="target: 5 % after 40 d")
        keulegan = next((r["keulegan_error"] for r in sel), math.nan)
        ax.axhline(100 * abs(keulegan), color="0.5", ls="--", lw=1, label="Keulegan's laminar damping (laboratory)")
        ax.set_xscale("log")
        ax.set_xlabel("wall time per simulated second [s] (one thread)")
        ax.set_ylabel("|crest change| after 40 d [%]")
        ax.set_title(f"Solitary wave H/d = {h_over_d:g} on a flat bed: each candidate and resolution", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        path = out / f"pareto_H{h_over_d:g}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tsph.studies.propagation", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="finished run folders of solitary_flat_bed / regular_flat_bed")
    ap.add_argument("--out", type=Path, required=True, help="folder for candidates.csv and the Pareto plots")
    args = ap.parse_args(argv)
    try:
        rows = [measure(r) for r in args.runs]
    except CaseError as err:
        print(f"tsph: error: {err}")
        return 2
    for path in write(rows, args.out):
        print(f"tsph: wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

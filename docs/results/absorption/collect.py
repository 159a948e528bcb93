"""Per-wave run-up and the incident/reflected waves of runs with and without the absorbing paddle.

    tsph run runup_case4 --set output.snapshot_interval=0.1 --set friction.method=smoothed \\
        --set friction.f=0.1 --set wavemaker.absorption=<true|false> --no-render --threads 1 \\
        --out renders/i18/c4_d40_f01_abs<true|false>          # and the same for runup_case2
    tsph reanalyse renders/i18/<run>                             # the summary on the current analysis
    python docs/results/absorption/collect.py renders/i18/*/reanalysis > docs/results/absorption/waves.csv
"""
import csv
import json
import sys
from pathlib import Path


def main(folders: list[str]) -> None:
    writer = None
    for folder in folders:
        folder = Path(folder)
        summary = json.loads((folder / "summary.json").read_text())
        run = folder.parent if folder.name == "reanalysis" else folder
        case = json.loads((run / "case.json").read_text())
        val = summary["validation"]
        ref = val.get("reflection", {})
        original = json.loads((run / "summary.json").read_text())  # the run's own: particles, wall time
        wall = original.get("wall_time_s", "")
        for gauge, r in val.get("runup", {}).items():
            waves = [("ramp", t, v) for t, v in zip(r.get("ramp_wave_times") or [], r.get("ramp_waves") or [])]
            waves += [(str(k + 1), t, v) for k, (t, v) in enumerate(zip(r.get("wave_times") or [], r.get("per_wave") or []))]
            for wave, t, value in waves:
                row = {"run": run.name, "case": case["name"], "absorption": case["wavemaker"].get("absorption", True),
                       "dp": case["numerics"]["dp"], "friction": f"{case['friction']['method']} {case['friction']['f']:g}",
                       "particles": original["particles"]["total"], "wall_s": round(wall) if wall != "" else "",
                       "H_incident": round(ref.get("H_incident", float("nan")), 4),
                       "H_reflected": round(ref.get("H_reflected", float("nan")), 4),
                       "K_r": round(ref.get("K_r", float("nan")), 3), "separation_periods": ref.get("periods", 0),
                       "gauge": gauge, "wave": wave, "t_peak": round(t, 2), "R": round(value, 4),
                       "reference": r.get("reference"), "R_reference": round(r.get("R_reference", float("nan")), 4),
                       "R_hunt_H0": round(r.get("R_hunt", float("nan")), 4), "R_spm": round(r.get("R_spm", float("nan")), 4)}
                if writer is None:
                    writer = csv.DictWriter(sys.stdout, fieldnames=list(row))
                    writer.writeheader()
                writer.writerow(row)


if __name__ == "__main__":
    main(sys.argv[1:])

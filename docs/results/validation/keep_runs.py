"""Copy finished runs into the repository as a report's evidence: each run's case.json,
summary.json and probe CSVs (no snapshots, no frames), with the machine's paths made relative
to the repository (the case's csv record, the run's own folder), so `tsph validate --reuse`
re-makes the report from the copies on any clone.

    python docs/results/validation/keep_runs.py RUN_DIR ... --to docs/results/validation/runs
"""
import argparse
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def relative(path: str) -> str:
    """A path inside this repository, relative to its root (left alone if elsewhere)."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return path


def keep(run: Path, dest: Path) -> None:
    dest.mkdir(parents=True, exist_ok=False)  # never over a kept run
    for f in sorted(run.glob("*.csv")):
        shutil.copy2(f, dest / f.name)
    case = json.loads((run / "case.json").read_text())
    if case.get("wavemaker", {}).get("csv"):
        case["wavemaker"]["csv"] = relative(case["wavemaker"]["csv"])
    (dest / "case.json").write_text(json.dumps(case, indent=2) + "\n")
    summary = json.loads((run / "summary.json").read_text())
    summary["out_dir"] = relative(str(dest))
    (dest / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--to", type=Path, required=True)
    args = ap.parse_args()
    for run in args.runs:
        keep(run, args.to / run.name)
        print(f"kept {run} -> {args.to / run.name}")


if __name__ == "__main__":
    main()

"""Re-measuring a finished run: its probes (changed by overrides if asked) run again over the
particle snapshots it saved (`tsph.observe.snapshots`), and the validation on what they read;
a new folder beside the run holds the records (none is overwritten)."""
from __future__ import annotations

import json
from pathlib import Path

from ..case.sections import case_from_dict, case_to_dict
from ..errors import CaseError
from ..folders import free_folder
from ..layout.geometry import build_particles
from ..observe.probes import make_probes
from ..observe.snapshots import load_snapshot, snapshot_files
from ..result import Reanalysis
from ..wavemaker import motion_for
from .validation import validate


def at_rest(case) -> dict:
    """The case's still water as its run laid it (`pos`, `kind`; an initial wave's water over the
    still level left out, `Particles.at_rest`): what its gauges take their zero on, as the run's did."""
    motion = motion_for(case)
    return build_particles(case, motion.stroke_range if motion else (0.0, 0.0)).at_rest()


def reanalyse(folder: Path, overrides: list[str] = (), out_dir: Path | None = None, draw=None) -> Reanalysis:
    """Run the probes of the run in `folder` (its case.json, with `overrides` applied) over its
    snapshots; returns the summary written to `out_dir` (default folder/reanalysis/, or
    reanalysis-2/, ... when an earlier reanalysis is there: none is overwritten).  `draw(case,
    probes, summary, out_dir) -> (files, errors)` draws the plots (`tsph.output.plots.plot_run`,
    which the command passes), listed with the outputs."""
    folder = Path(folder)
    try:
        raw = json.loads((folder / "case.json").read_text())
    except (OSError, ValueError) as err:
        raise CaseError(f"reanalyse {folder}: not a run folder (no readable case.json: {err})") from None
    case = case_from_dict(raw, overrides)
    files = snapshot_files(folder)
    if not files:
        raise CaseError(f"reanalyse {folder}: no snapshots (run with output.snapshot_interval > 0)")
    out_dir = free_folder(Path(out_dir), given=True) if out_dir else free_folder(folder / "reanalysis")
    (out_dir / "case.json").write_text(json.dumps(case_to_dict(case), indent=2) + "\n")  # as measured, overrides in
    probes = make_probes(case, out_dir, rest=at_rest(case))
    for path in files:
        t, snap = load_snapshot(path)
        for probe in probes:
            probe.record(t, snap)
    for probe in probes:
        probe.close()
    summary = Reanalysis(case=case.name, run=str(folder), out_dir=str(out_dir), snapshots=len(files),
                         overrides=list(overrides),
                         validation=validate(case, probes), outputs=[p.path.name for p in probes if p.path])
    if draw is not None:
        files, errors = draw(case, probes, summary, out_dir)
        summary.outputs += files
        summary.plot_errors = errors
    (out_dir / "summary.json").write_text(json.dumps(summary.to_dict(), indent=2) + "\n")
    return summary

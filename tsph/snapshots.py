"""Particle snapshots of a run, and re-running its probes on them afterwards.

With `output.snapshot_interval = S` a run saves the particle state every S simulated seconds
as `snapshots/snap_<step>.npz` (NumPy, compressed; one row per particle, in persistent-id order):

    t [s], step               the time and step
    pos [m] (n, 2) f32        x, y
    vel [m/s] (n, 2) f32      u, v
    drho [kg/m^3] (n,) f32    density deviation rho - rho0
    p [Pa] (n,) f32           pressure, Tait: B [(1 + drho / rho0)^gamma - 1], B = c0^2 rho0 / gamma
    kind (n,) i8              0 fluid, 1 wall, 2 paddle, 3 fluid taken out (tsph.guard)

`np.load(path)` reads one; `tsph export DIR --format vtu` turns them into a ParaView series.  `tsph reanalyse DIR` then measures the case's probes again on those files,
as they are now defined (a new gauge, other probe settings with `--set`), without recomputing
the run: `DIR/reanalysis/` gets the probe CSVs and a summary.json with the validation.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .case import case_from_dict, case_to_dict
from .errors import CaseError
from .eos import pressure
from .folders import free_folder
from .result import Reanalysis

FOLDER = "snapshots"


class SnapshotWriter:
    """An observer f(t, snapshot) that saves every `interval` simulated seconds."""

    def __init__(self, out_dir: Path, interval: float, t_start: float = 0.0, eos: tuple | None = None):
        """`eos`: (rho0, B, gamma) of the Tait equation, for the pressure column (None: left out)."""
        self.eos = eos
        self.folder = Path(out_dir) / FOLDER
        self.folder.mkdir(exist_ok=True)
        self.interval = interval
        # on the fixed schedule 0, S, 2S, ... (a resumed run continues it)
        self.next_time = math.ceil(t_start / interval - 1e-9) * interval

    def __call__(self, t: float, snap: dict, step: int = 0) -> None:
        if t < self.next_time - 1e-12:
            return
        extra = {"p": pressure(snap["drho"].astype(np.float64), *self.eos).astype(np.float32)} if self.eos else {}
        np.savez_compressed(self.folder / f"snap_{step:09d}.npz", t=np.float64(t), step=np.int64(step),
                            pos=snap["pos"].astype(np.float32), vel=snap["vel"].astype(np.float32),
                            drho=snap["drho"].astype(np.float32), kind=snap["kind"].astype(np.int8), **extra)
        while self.next_time <= t + 1e-12:
            self.next_time += self.interval


def snapshot_files(folder: Path) -> list[Path]:
    return sorted((Path(folder) / FOLDER).glob("snap_*.npz"))


def load_snapshot(path: Path) -> tuple[float, dict]:
    with np.load(path) as data:
        snap = {k: data[k] for k in ("pos", "vel", "drho", "kind")}
        snap["pos"], snap["vel"] = snap["pos"].astype(np.float64), snap["vel"].astype(np.float64)
        return float(data["t"]), snap


def reanalyse(folder: Path, overrides: list[str] = (), out_dir: Path | None = None) -> Reanalysis:
    """Run the probes of the run in `folder` (its case.json, with `overrides` applied) over its
    snapshots; returns the summary written to `out_dir` (default folder/reanalysis/, or
    reanalysis-2/, ... when an earlier reanalysis is there: none is overwritten)."""
    from .geometry import build_particles
    from .probes import make_probes
    from .validation import validate
    from .wavemaker import motion_for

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
    motion = motion_for(case)
    laid = build_particles(case, motion.stroke_range if motion else (0.0, 0.0))  # the water at rest, as the run laid it
    probes = make_probes(case, out_dir, rest={"pos": laid.pos, "kind": laid.kind})
    for path in files:
        t, snap = load_snapshot(path)
        for probe in probes:
            probe.record(t, snap)
    for probe in probes:
        probe.close()
    summary = Reanalysis(case=case.name, run=str(folder), out_dir=str(out_dir), snapshots=len(files),
                         overrides=list(overrides),
                         validation=validate(case, probes), outputs=[p.path.name for p in probes if p.path])
    (out_dir / "summary.json").write_text(json.dumps(summary.to_dict(), indent=2) + "\n")
    return summary

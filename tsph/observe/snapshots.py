"""Particle snapshots of a run: written while it goes, listed and read afterwards.

With `output.snapshot_interval = S` a run saves the particle state every S simulated seconds
as `snapshots/snap_<step>.npz` (NumPy, compressed; one row per particle, in persistent-id order):

    t [s], step               the time and step
    pos [m] (n, 2) f32        x, y
    vel [m/s] (n, 2) f32      u, v
    drho [kg/m^3] (n,) f32    density deviation rho - rho0
    p [Pa] (n,) f32           pressure, Tait: B [(1 + drho / rho0)^gamma - 1], B = c0^2 rho0 / gamma
    kind (n,) i8              0 fluid, 1 wall, 2 paddle, 3 fluid taken out (tsph.observe.guard)

`np.load(path)` reads one; `tsph export DIR --format vtu` turns them into a ParaView series.  `tsph reanalyse DIR`
(`tsph.analysis.reanalysis`) then measures the case's probes again on those files,
as they are now defined (a new gauge, other probe settings with `--set`), without recomputing
the run: `DIR/reanalysis/` gets the probe CSVs and a summary.json with the validation.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..sph.eos import pressure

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


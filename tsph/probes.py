"""Observers: what a run measures from the particle state at each output interval.

A probe reads a host snapshot (NumPy arrays in particle-id order), appends one row, and writes
its CSV as it goes (flushed each row), so a run that stops early keeps everything measured.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .case import CaseError
from .geometry import FLUID, polyline_distance


def coherent_max(values: np.ndarray, gap: float) -> float:
    """Largest value still attached to the bulk: scanning from the top, skip values separated
    from the next lower one by more than `gap` (detached splash particles).  NaN when empty."""
    if len(values) == 0:
        return float("nan")
    v = np.sort(values)[::-1]
    gaps = v[:-1] - v[1:]
    attached = np.nonzero(gaps <= gap)[0]
    return float(v[attached[0]]) if len(attached) else float(v[0])


class Probe:
    columns: tuple[str, ...] = ()

    def __init__(self, spec, case, out_dir: Path | None):
        self.spec, self.case, self.dp = spec, case, case.numerics.dp
        self.still_level = spec.still_level if spec.still_level is not None else case.still_level
        self.name = spec.name or spec.kind
        self.rows: list[tuple[float, ...]] = []
        self.path = out_dir / f"{self.name}.csv" if out_dir else None
        self._fh = None
        if self.path:
            with open(self.path, "w", newline="") as fh:
                csv.writer(fh).writerow(self.columns)

    def _write(self, rows) -> None:
        """Append rows to the CSV (reopened after `close`, so a run can be continued)."""
        if not self.path:
            return
        if self._fh is None:
            self._fh = open(self.path, "a", newline="")
        writer = csv.writer(self._fh)
        for row in rows:
            writer.writerow([f"{x:.7g}" for x in row])
        self._fh.flush()

    def record(self, t: float, snap: dict) -> None:
        row = (t, *self.measure(snap))
        self.rows.append(row)
        self._write([row])

    def measure(self, snap: dict) -> tuple[float, ...]:
        raise NotImplementedError

    def restore(self, table: np.ndarray) -> None:
        """Continue from a checkpoint: these rows, and the CSV rewritten to hold exactly them
        (rows measured after the checkpoint by a run that was then killed are dropped)."""
        self.close()
        self.rows = [tuple(float(x) for x in row) for row in table.reshape(-1, len(self.columns))]
        if self.path:
            with open(self.path, "w", newline="") as fh:
                csv.writer(fh).writerow(self.columns)
            self._write(self.rows)

    def close(self) -> None:
        if self._fh:
            self._fh.close()
            self._fh = None

    def table(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(self.columns))


class SurgeFront(Probe):
    """Leading edge of the fluid on the bed: the largest x (+ dp/2, the particle's half width) of
    fluid particles within `layer` dp above `bed_y`, ignoring particles detached from the
    surge by more than 2 dp."""
    columns = ("t", "x_front")

    def measure(self, snap):
        pos = snap["pos"][snap["kind"] == FLUID]
        near = pos[pos[:, 1] - self.spec.bed_y < self.spec.layer * self.dp, 0]
        return (coherent_max(near, 2.0 * self.dp) + 0.5 * self.dp,)


class WaterHeight(Probe):
    """Water height at station x: the highest fluid particle (+ dp/2) within a column
    `layer` dp wide centred on x, ignoring particles detached by more than 2 dp."""
    columns = ("t", "height")

    def measure(self, snap):
        pos = snap["pos"][snap["kind"] == FLUID]
        col = pos[np.abs(pos[:, 0] - self.spec.x) <= 0.5 * self.spec.layer * self.dp, 1]
        return (coherent_max(col, 2.0 * self.dp) + 0.5 * self.dp,)


class VelocityProfile(Probe):
    """Horizontal velocity over height at station x (PAPER.md Fig. 4), sampled once, at the
    first output at or after `time`: fluid particles within a column `layer` dp wide, binned
    by height above `bed_y` in bins of dp; one row per non-empty bin (mean u, particle count)."""
    columns = ("t", "height", "u", "n")

    def record(self, t: float, snap: dict) -> None:
        if t < self.spec.time - 1e-12 or self.rows:
            return
        pos, vel = snap["pos"][snap["kind"] == FLUID], snap["vel"][snap["kind"] == FLUID]
        col = np.abs(pos[:, 0] - self.spec.x) <= 0.5 * self.spec.layer * self.dp
        z = pos[col, 1] - self.spec.bed_y
        if not len(z):
            return
        bins = np.floor(z / self.dp).astype(int)
        u = vel[col, 0]
        rows = [(t, (b + 0.5) * self.dp, float(u[bins == b].mean()), float(np.sum(bins == b))) for b in np.unique(bins)]
        self.rows.extend(rows)
        self._write(rows)


class WaveGauge(WaterHeight):
    """Free-surface elevation above the still level at station x: the water height measured
    like `water_height`, minus the still water level."""
    columns = ("t", "eta")

    def measure(self, snap):
        return (super().measure(snap)[0] - self.still_level,)


class RunupGauge(Probe):
    """Run-up on a slope: the highest elevation above the still level reached by the water's
    edge.  Counted are fluid particles within `layer` dp of the named wall's surface (on the
    fluid side) that have at least `min_neighbours` fluid particles within 2h, so a single
    splashed particle or a detached drop does not count.  R is the particle's y + dp/2 minus
    the still level; NaN while no particle qualifies."""
    columns = ("t", "runup")

    def __init__(self, spec, case, out_dir):
        super().__init__(spec, case, out_dir)
        walls = {w.name: w for w in case.geometry.walls}
        if spec.wall not in walls:
            raise CaseError(f"output.probes: runup probe {self.name!r}: wall = {spec.wall!r} is not a wall "
                            f"(walls: {', '.join(walls)})")
        self.points = walls[spec.wall].points
        self.radius = 2.0 * case.h

    def measure(self, snap):
        pos = snap["pos"][snap["kind"] == FLUID]
        dist, side, beyond = polyline_distance(self.points, pos)
        near = np.nonzero((dist < self.spec.layer * self.dp) & ~beyond)[0]
        for i in near[np.argsort(-pos[near, 1])]:  # from the top down: the first attached one
            close = np.sum(np.sum((pos - pos[i]) ** 2, axis=1) < self.radius**2) - 1
            if close >= self.spec.min_neighbours:
                return (float(pos[i, 1]) + 0.5 * self.dp - self.still_level,)
        return (float("nan"),)


PROBES = {"surge_front": SurgeFront, "water_height": WaterHeight, "velocity_profile": VelocityProfile,
          "wave_gauge": WaveGauge, "runup": RunupGauge}


def make_probes(case, out_dir: Path | None) -> list[Probe]:
    return [PROBES[spec.kind](spec, case, out_dir) for spec in case.output.probes]


def wave_height(t: np.ndarray, eta: np.ndarray, t_from: float = 0.0) -> float:
    """Mean zero-up-crossing wave height of the record after t_from (NaN without a full wave)."""
    eta = eta[(t >= t_from) & np.isfinite(eta)]
    if len(eta) < 3:
        return float("nan")
    eta = eta - eta.mean()
    up = np.nonzero((eta[:-1] < 0) & (eta[1:] >= 0))[0]
    heights = [eta[a:b + 1].max() - eta[a:b + 1].min() for a, b in zip(up[:-1], up[1:])]
    return float(np.mean(heights)) if heights else float("nan")

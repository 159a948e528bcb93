"""Observers: what a run measures from the particle state at each output interval.

A probe reads a host snapshot (NumPy arrays in particle-id order), appends one row, and writes
its CSV as it goes (flushed each row), so a run that stops early keeps everything measured.
Each CSV says what it holds: a first line `# <kind> '<name>' <where>: <what>`, then the header
with units (`t [s],eta [m]`).  Read one with `numpy.loadtxt(path, delimiter=",", skiprows=2)` or
`pandas.read_csv(path, comment="#")`.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import CaseError
from ..sph.particles import FLUID
from ..layout.walls import polyline_distance, polyline_point
from .swash import read_swash, slope_water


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
    units: tuple[str, ...] = ()  # one per column
    diagnostics: tuple[str, ...] = ()  # the columns that qualify the reading (a run-up gauge's sheet)
    what = ""  # what the record is, for the CSV's first line

    def __init__(self, spec, case, out_dir: Path | None):
        self.spec, self.case, self.dp = spec, case, case.numerics.dp
        self.still_level = spec.still_level if spec.still_level is not None else case.still_level
        self.name = spec.name or spec.kind
        self.rows: list[tuple[float, ...]] = []
        self.path = None
        self._fh = None
        if out_dir:
            self.open(out_dir)

    def where(self) -> str:
        """Where the probe stands, for the CSV's first line."""
        return f"at x = {self.spec.x:g} m"

    def header(self) -> list[str]:
        return [f"{c} [{u}]" if u else c for c, u in zip(self.columns, self.units)]

    def _start_file(self) -> None:
        with open(self.path, "w", newline="") as fh:
            fh.write(f"# {self.spec.kind} {self.name!r} {self.where()}: {self.what}\n")
            csv.writer(fh).writerow(self.header())

    def open(self, out_dir: Path) -> None:
        """Write the records to out_dir/<name>.csv from now on (its header now)."""
        self.path = Path(out_dir) / f"{self.name}.csv"
        self._start_file()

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

    def calibrate(self, rest: dict) -> None:
        """Take the zero from the water at rest (the particles at t = 0, `pos` and `kind`): a
        gauge that reads a level; the others have none."""

    def zero_reading(self) -> float:
        """What `calibrate` took as zero (NaN for a probe that reads no level): a checkpoint keeps it."""
        return math.nan

    def set_zero_reading(self, value: float) -> None:
        pass

    def restore(self, table: np.ndarray) -> None:
        """Continue from a checkpoint: these rows, and the CSV rewritten to hold exactly them
        (rows measured after the checkpoint by a run that was then killed are dropped)."""
        self.close()
        self.rows = [tuple(float(x) for x in row) for row in table.reshape(-1, len(self.columns))]
        if self.path:
            self._start_file()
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
    units = ("s", "m")
    what = "x of the foremost fluid on the bed (+ dp/2)"

    def where(self):
        return f"on the bed y = {self.spec.bed_y:g} m (within {self.spec.layer:g} dp above it)"

    def measure(self, snap):
        pos = snap["pos"][snap["kind"] == FLUID]
        near = pos[pos[:, 1] - self.spec.bed_y < self.spec.layer * self.dp, 0]
        return (coherent_max(near, 2.0 * self.dp) + 0.5 * self.dp,)


class WaterHeight(Probe):
    """Water height at station x: the highest fluid particle (+ dp/2) within a column
    `layer` dp wide centred on x, ignoring particles detached by more than 2 dp."""
    columns = ("t", "height")
    units = ("s", "m")
    what = "elevation y of the water's top (+ dp/2)"

    def measure(self, snap):
        pos = snap["pos"][snap["kind"] == FLUID]
        col = pos[np.abs(pos[:, 0] - self.spec.x) <= 0.5 * self.spec.layer * self.dp, 1]
        return (coherent_max(col, 2.0 * self.dp) + 0.5 * self.dp,)


class VelocityProfile(Probe):
    """Horizontal velocity over height at station x (the paper's Fig. 4, docs/method.md), sampled once, at the
    first output at or after `time`: fluid particles within a column `layer` dp wide, binned
    by height above `bed_y` in bins of dp; one row per non-empty bin (mean u, particle count)."""
    columns = ("t", "height", "u", "n")
    units = ("s", "m", "m/s", "")
    what = "mean horizontal velocity u of the fluid per dp-high bin, height above the bed, n particles"

    def where(self):
        return f"at x = {self.spec.x:g} m, once, at the first output at or after t = {self.spec.time:g} s"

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
    like `water_height`, minus the still level.  The still level is what this gauge reads in
    the water at rest (`calibrate`: the top particle row + dp/2, which stands off the water
    block's top by up to dp/2 where the depth is no whole number of rows), unless the probe
    sets `still_level`: so still water reads 0 whatever depth and dp."""
    columns = ("t", "eta")
    units = ("s", "m")
    what = "water surface above the still level"

    def where(self):
        return f"at x = {self.spec.x:g} m, still level y = {self.still_level:.6g} m"

    def calibrate(self, rest: dict) -> None:
        if self.spec.still_level is None:
            level = WaterHeight.measure(self, rest)[0]
            if math.isfinite(level):
                self.still_level = level

    def zero_reading(self) -> float:
        return self.still_level

    def set_zero_reading(self, value: float) -> None:
        self.still_level = value

    def measure(self, snap):
        return (super().measure(snap)[0] - self.still_level,)


class RunupGauge(Probe):
    """Run-up on a slope: the elevation above the still level of the water's edge on the named
    wall (NaN while there is none).  Two definitions (`method`):

    * `edge`: the laboratory's run-up, a run-up wire `wet_depth` metres above the bed: the
      up-slope end of the water at least that deep normal to the slope (`tsph.observe.swash`,
      the same physical depth at every dp and h/dp).  R is the bed's elevation there +
      wet_depth / cos(beta), minus the still level: where still water of depth wet_depth would
      stand, so still water reads 0 whatever wet_depth (a tongue that thins along the slope ends
      higher: R errs low by up to wet_depth).  Splashed drops, a jet in flight and the sheet that
      backwash leaves do not count, so the record falls in the rundown and each wave's maximum
      is its own; nor does the part of a swash tongue thinner than wet_depth, which the record's
      diagnostic columns measure: the sheet beyond the edge, the elevation of its tip (the bed
      where it ends, on the run-up's datum: a wire at depth 0), its length along the slope, its
      mean thickness and its mass (rho0 x its area, per metre of flume width; 0 and NaN without
      a sheet).  A depth below dp cannot be told from one particle row: choose wet_depth of at
      least the coarsest dp compared.
    * `top_particle` (default): the highest fluid particle within `layer` dp of the slope with at
      least `min_neighbours` fluid particles within 2h (y + dp/2 minus the still level): as far
      as the paper says, the definition it read.  It ignores drops but follows the thinnest
      sheet and reads the backwash sheet: its record cannot fall below the sheet's top."""
    what = "run-up: the water's edge on the slope, elevation above the still level (NaN: none)"

    def where(self):
        depth = f", wet_depth = {self.wet_depth:g} m" if self.spec.method == "edge" else ""
        return f"on wall {self.spec.wall!r} ({self.spec.method}{depth}; zero: {self.zero:+.4g} m read at rest)"

    def __init__(self, spec, case, out_dir):
        super().__init__(spec, case, None)  # the file opens once the gauge is set up (its first line names it)
        walls = {w.name: w for w in case.geometry.walls}
        if spec.wall not in walls:
            raise CaseError(f"output.probes: runup probe {self.name!r}: wall = {spec.wall!r} is not a wall "
                            f"(walls: {', '.join(walls)})")
        self.points = walls[spec.wall].points
        self.radius = 2.0 * case.h
        self.rho0 = case.physics.rho0
        self.wet_depth = spec.wet_depth
        self.zero = 0.0  # the reading at rest (`calibrate`)
        if self.wet_depth is None and spec.method == "edge":
            if case.wavemaker.kind in ("regular", "solitary"):
                self.wet_depth = 0.05 * case.wavemaker.wave_height
            elif case.initial_wave.kind == "solitary":
                self.wet_depth = 0.05 * case.initial_wave.height
            else:
                raise CaseError(f"output.probes: runup probe {self.name!r}: method = 'edge' needs wet_depth [m] "
                                "(its default, 5 % of the wave height, needs a regular or solitary wave maker "
                                "or a solitary [initial_wave])")
        if spec.method == "edge":
            self.diagnostics = ("tip", "sheet_length", "sheet_thickness", "sheet_mass")
            self.columns, self.units = ("t", "runup", *self.diagnostics), ("s", "m", "m", "m", "m", "kg/m")
        else:
            self.columns, self.units = ("t", "runup"), ("s", "m")
        if out_dir:
            self.open(out_dir)

    def calibrate(self, rest: dict) -> None:
        """The zero: what the gauge reads on the water at rest (by construction near the still
        level; off it by the lattice's and the bins' discretisation, up to a few dp along a gentle
        slope), unless the probe sets `still_level`."""
        if self.spec.still_level is None:
            zero = self._read(rest["pos"][rest["kind"] == FLUID])[0]
            self.zero = zero if math.isfinite(zero) else 0.0

    def zero_reading(self) -> float:
        return self.zero

    def set_zero_reading(self, value: float) -> None:
        self.zero = value

    def elevation(self, reading: float) -> float:
        """Where a reading stands [m]: its zero is the still level plus what the gauge read at rest."""
        return self.still_level + self.zero + reading

    def highest(self) -> float:
        """The largest run-up read so far (NaN before any reading with water on the slope)."""
        values = [row[1] for row in self.rows if math.isfinite(row[1])]
        return max(values) if values else float("nan")

    def _read(self, pos: np.ndarray) -> tuple[float, ...]:
        """The run-up before its zero is taken off, and the diagnostic columns."""
        return self._edge(pos) if self.spec.method == "edge" else (self._top_particle(pos),)

    def measure(self, snap):
        runup, *diagnostics = self._read(snap["pos"][snap["kind"] == FLUID])
        if diagnostics:  # the tip on the run-up's datum
            diagnostics[0] -= self.zero
        return (runup - self.zero, *diagnostics)

    def _edge(self, pos: np.ndarray) -> tuple[float, float, float, float, float]:
        swash = read_swash(slope_water(self.points, pos, self.dp), self.wet_depth, self.radius)
        if swash is None:
            return (math.nan, math.nan, 0.0, math.nan, 0.0)
        (x0, y0), (x1, y1) = (polyline_point(self.points, swash.edge - self.dp),
                              polyline_point(self.points, swash.edge + self.dp))
        cos_beta = abs(x1 - x0) / max(math.hypot(x1 - x0, y1 - y0), 1e-30)
        # still water of depth D normal to the slope stands D / cos(beta) above the bed
        surface = float(polyline_point(self.points, swash.edge)[1]) + self.wet_depth / max(cos_beta, 1e-6)
        tip = float(polyline_point(self.points, swash.tip)[1])  # a wire at depth 0: the bed where the sheet ends
        return (surface - self.still_level, tip - self.still_level, swash.length, swash.thickness,
                self.rho0 * swash.area)

    def top_particle_index(self, pos: np.ndarray) -> int | None:
        """Which of the fluid particles at `pos` the `top_particle` definition reads (None: none)."""
        dist, side, beyond = polyline_distance(self.points, pos)
        near = np.nonzero((dist < self.spec.layer * self.dp) & ~beyond)[0]
        for i in near[np.argsort(-pos[near, 1])]:  # from the top down: the first attached one
            close = np.sum(np.sum((pos - pos[i]) ** 2, axis=1) < self.radius**2) - 1
            if close >= self.spec.min_neighbours:
                return int(i)
        return None

    def _top_particle(self, pos: np.ndarray) -> float:
        i = self.top_particle_index(pos)
        return float("nan") if i is None else float(pos[i, 1]) + 0.5 * self.dp - self.still_level


PROBES = {"surge_front": SurgeFront, "water_height": WaterHeight, "velocity_profile": VelocityProfile,
          "wave_gauge": WaveGauge, "runup": RunupGauge}


def primary_runup(probes: list[Probe]) -> RunupGauge | None:
    """The run-up gauge whose reading is the run's answer: the case's first."""
    return next((p for p in probes if isinstance(p, RunupGauge)), None)


def make_probes(case, out_dir: Path | None = None, rest: dict | None = None) -> list[Probe]:
    """The case's probes, checked against it (a wall name, a method's settings), zeroed on the
    water at `rest` (the initial particles' `pos` and `kind`, `Probe.calibrate`): without
    `out_dir` nothing is written, so a run builds them before its folder and Taichi exist."""
    probes = [PROBES[spec.kind](spec, case, None) for spec in case.output.probes]
    for probe in probes:
        if rest is not None:
            probe.calibrate(rest)
        if out_dir:
            probe.open(out_dir)
    return probes


def zero_upcrossing_waves(eta: np.ndarray) -> list[tuple[int, int]]:
    """The record's zero-up-crossing waves as index pairs (a, b), a and b the last samples below
    zero before two successive up-crossings: the wave is eta[a:b + 1]."""
    up = np.nonzero((eta[:-1] < 0) & (eta[1:] >= 0))[0]
    return [(int(a), int(b)) for a, b in zip(up[:-1], up[1:])]


def wave_height(t: np.ndarray, eta: np.ndarray, t_from: float = 0.0) -> float:
    """Mean zero-up-crossing wave height of the record after t_from (NaN without a full wave)."""
    eta = eta[(t >= t_from) & np.isfinite(eta)]
    if len(eta) < 3:
        return float("nan")
    eta = eta - eta.mean()
    heights = [eta[a:b + 1].max() - eta[a:b + 1].min() for a, b in zero_upcrossing_waves(eta)]
    return float(np.mean(heights)) if heights else float("nan")

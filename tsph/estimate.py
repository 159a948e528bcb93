"""Before a run: how big and how long.  Particles and memory from the case (tsph.layout.geometry), steps
from the time step at rest, wall time from the particle-steps/s this machine measured on its
last runs (kept per arch and thread count in ~/.cache/tsph/rates.json; `TSPH_CACHE` moves it),
else a default (which `tsph run` replaces by the run's own first steps, `Simulation.measure_rate`,
and `tsph cases` says it is).  The progress lines refine the ETA once the run goes.  A preview's
coarsening (`preview`) is a rule on the case alone, the same on every machine.

Steps: the CFL step of a flow at speed U is cfl h / (c0 + U) (tsph.sph.solver's viscous
criterion, which governs these runs); U is taken as FLOW_SPEED c0 (sqrt(g d) at coefsound 10).
"""
from __future__ import annotations

import json
import math
import os
import platform
from dataclasses import dataclass
from pathlib import Path

from .layout.geometry import estimate_particles, memory_bytes

FLOW_SPEED = 0.1  # U / c0 of the steps' estimate: sqrt(g d) / c0 at the default coefsound 10
DEFAULT_RATE = 1.0e6  # particle-steps/s per CPU thread when this machine has measured none (2-vCPU VMs: 0.8-4)
RATES_FILE = "rates.json"


@dataclass(frozen=True)
class Estimate:
    particles: int
    memory_bytes: int
    steps: int
    rate: float  # particle-steps/s
    measured: bool  # the rate is this machine's, measured on an earlier run
    source: str = ""  # where the rate comes from, when not from earlier runs or the default

    @property
    def wall_s(self) -> float:
        return self.steps * self.particles / self.rate

    def line(self) -> str:
        source = self.source or ("measured here on earlier runs" if self.measured else "a default: no run measured here yet")
        return (f"estimate: {self.particles:,} particles (~{self.memory_bytes / 2**20:,.0f} MiB), ~{self.steps:,} steps, "
                f"~{duration(self.wall_s)} at {self.rate / 1e6:.2f} M particle-steps/s ({source})")


def duration(seconds: float) -> str:
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


def estimate_steps(case) -> int:
    dt = case.numerics.cfl * case.h / (case.c0 * (1.0 + FLOW_SPEED))
    return int((case.numerics.settle + case.end_time) / dt) + 1  # settling steps alike


def _key(arch: str, threads: int | None) -> str:
    return f"{platform.node()}|{arch}|{threads or os.cpu_count() or 1}"


def _rates_path() -> Path:
    return Path(os.environ.get("TSPH_CACHE") or Path.home() / ".cache" / "tsph") / RATES_FILE


KEPT_RATES = 12  # the last runs' rates kept per arch and thread count


def measured_rate(arch: str, threads: int | None, particles: int) -> float | None:
    """The rate of the earlier run here nearest in size (a small run pays more per particle for
    its kernel launches), None when none was measured."""
    try:
        runs = json.loads(_rates_path().read_text())[_key(arch, threads)]
        return float(min(runs, key=lambda run: abs(math.log(run[0] / max(particles, 1))))[1])
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        return None


def record_rate(arch: str, threads: int | None, particles: int, rate: float) -> None:
    """Keep a finished run's particle-steps/s for the next estimates (quietly nothing where the
    cache cannot be written)."""
    if not rate or rate <= 0:
        return
    path = _rates_path()
    try:
        rates = json.loads(path.read_text()) if path.is_file() else {}
        rates = rates if isinstance(rates, dict) else {}  # a cache of another format starts again
        runs = rates.get(_key(arch, threads))
        runs = [r for r in runs if isinstance(r, list)] if isinstance(runs, list) else []
        rates[_key(arch, threads)] = (runs + [[int(particles), float(rate)]])[-KEPT_RATES:]
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(rates, indent=1))
        os.replace(tmp, path)
    except (OSError, ValueError):
        pass


def estimate_run(case, arch: str = "cpu", threads: int | None = None, particles: int | None = None) -> Estimate:
    """`particles`: the count laid, where the particles exist already (else the water blocks'
    estimate, which counts the part under a beach too)."""
    particles = estimate_particles(case) if particles is None else particles
    rate = measured_rate(arch, threads, particles)
    measured = rate is not None
    if rate is None:
        rate = DEFAULT_RATE * (threads or os.cpu_count() or 1) if arch == "cpu" else 10 * DEFAULT_RATE
    return Estimate(particles, memory_bytes(case), estimate_steps(case), rate, measured)


PREVIEW_WORK = 150e6  # particle-steps a preview does at most: 75 s at 2 M/s (2 threads; 2-vCPU VMs: 1-3 M/s)
PREVIEW_ROWS = 10  # particle rows over the deepest water a preview keeps at least (the walls hold the water
                   # from 6 rows on: docs/results/walls_hold) ...
PREVIEW_PER_HEIGHT = 5  # ... and over the target wave's height: a wave fewer particles high is not a wave


@dataclass(frozen=True)
class Preview:
    """A first look: the case coarsened by a rule on the case alone, the same on every machine.
    `sets`: the `--set` overrides; `reason`: why that dp (and end) were chosen, for the console."""
    sets: list[str]
    reason: str


def work(case) -> float:
    """Particle-steps the case takes: the particles it lays times its steps (as estimated)."""
    return estimate_particles(case) * estimate_steps(case)


def preview_floor(case) -> tuple[float, str]:
    """The coarsest dp a first look trusts, and why: PREVIEW_ROWS rows over the depth and
    PREVIEW_PER_HEIGHT particles over the target wave's height, whichever is finer."""
    floor, why = case.depth / PREVIEW_ROWS, f"{PREVIEW_ROWS} rows over the {case.depth:g} m depth"
    height = case.wavemaker.wave_height if case.wavemaker.kind in ("regular", "solitary") else None
    if height and height / PREVIEW_PER_HEIGHT < floor:
        floor, why = height / PREVIEW_PER_HEIGHT, f"{PREVIEW_PER_HEIGHT} particles over the {height:g} m wave height"
    return floor, why


def preview(case) -> Preview:
    """The overrides of a first look, from the case alone: dp coarsened to the finest whole number
    of rows over the depth whose run takes at most PREVIEW_WORK particle-steps, but never
    coarser than `preview_floor`; where even the floor takes more, end_time shortened to fit.
    An `edge` run-up gauge's wet_depth is raised to the coarse dp (a thinner depth is one particle
    row it cannot tell).  No sets when the case is that quick already."""
    from .case.sections import case_from_dict, case_to_dict

    own = work(case)
    if own <= PREVIEW_WORK:
        return Preview([], f"the case takes {own / 1e6:.0f} M particle-steps, within a preview's "
                           f"{PREVIEW_WORK / 1e6:.0f} M: nothing changed")
    base = case_to_dict(case)
    floor, why = preview_floor(case)
    dp, rows = case.numerics.dp, case.depth / case.numerics.dp
    if floor <= dp:
        sets, reason = [], f"dp {dp:g} is already the coarsest a preview trusts ({why})"
    else:
        n = int(math.floor(rows))
        while n > 1 and case.depth / (n - 1) <= floor * (1 + 1e-9) and \
                work(case_from_dict(base, [f"numerics.dp={case.depth / n:.8g}"])) > PREVIEW_WORK:
            n -= 1
        dp = max(case.depth / n, dp)
        if dp > floor * (1 + 1e-9):
            dp = floor
        sets = [f"numerics.dp={dp:.8g}"]
        at_floor = dp >= floor * (1 - 1e-9)
        reason = (f"d/{case.depth / dp:.3g}: " + (f"the coarsest a preview trusts ({why})" if at_floor else
                  f"the finest whole number of rows within {PREVIEW_WORK / 1e6:.0f} M particle-steps"))
    quick = work(case_from_dict(base, sets))
    if quick > 1.05 * PREVIEW_WORK:
        end = case.end_time * PREVIEW_WORK / quick
        sets.append(f"end_time={end:.4g}")
        if case.output.interval > end:
            sets.append(f"output.interval={end / 10:.4g}")
        reason += f"; end_time shortened to fit {PREVIEW_WORK / 1e6:.0f} M particle-steps, never coarser than that"
    for k, probe in enumerate(case.output.probes):  # an edge gauge must tell its depth at the coarse dp
        if probe.kind == "runup" and probe.method == "edge" and probe.wet_depth is not None and probe.wet_depth < dp:
            sets.append(f"output.probes.{k}.wet_depth={dp:.8g}")
    return Preview(sets, reason)

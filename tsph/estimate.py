"""Before a run: how big and how long.  Particles and memory from the case (tsph.layout.geometry), steps
from the time step at rest, wall time from the particle-steps/s this machine measured on its
last runs (kept per arch and thread count in ~/.cache/tsph/rates.json; `TSPH_CACHE` moves it),
else a cautious default.  The progress lines refine the ETA once the run goes.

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

    @property
    def wall_s(self) -> float:
        return self.steps * self.particles / self.rate

    def line(self) -> str:
        source = "measured here on earlier runs" if self.measured else "a default: no run measured here yet"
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


PREVIEW_S = 70.0  # a preview's estimated wall time at most: a first look in under two minutes with start-up and plots
PREVIEW_ROWS = 6  # ... coarsened no further than this many particle rows over the deepest water


def preview_overrides(case, arch: str = "cpu", threads: int | None = None) -> list[str]:
    """The `--set` overrides of a first look: dp coarsened (to no fewer than PREVIEW_ROWS rows
    over the depth) until the run's estimate is PREVIEW_S, then, if it must, end_time shortened,
    and an `edge` run-up gauge's wet_depth raised to the coarse dp (a thinner depth is one
    particle row it cannot tell).  Empty when the case is that quick already."""
    from .case.sections import case_from_dict, case_to_dict

    est = estimate_run(case, arch, threads)
    if est.wall_s <= PREVIEW_S:
        return []
    coarsest = max(case.numerics.dp, case.depth / PREVIEW_ROWS)
    dp, wall, sets = case.numerics.dp, est.wall_s, []
    for _ in range(8):  # particles ~ dp^-2 (the walls' ~ dp^-1), steps ~ dp^-1
        if wall <= PREVIEW_S or dp >= coarsest:
            break
        dp = min(dp * (wall / PREVIEW_S) ** (1.0 / 3.0), coarsest)
        sets = [f"numerics.dp={dp:.6g}"]
        wall = estimate_run(case_from_dict(case_to_dict(case), sets), arch, threads).wall_s
    if wall > 1.05 * PREVIEW_S:
        end = case.end_time * PREVIEW_S / wall
        sets.append(f"end_time={end:.4g}")
        if case.output.interval > end:
            sets.append(f"output.interval={end / 10:.4g}")
    for k, probe in enumerate(case.output.probes):  # an edge gauge must tell its depth at the coarse dp
        if probe.kind == "runup" and probe.method == "edge" and probe.wet_depth is not None and probe.wet_depth < dp:
            sets.append(f"output.probes.{k}.wet_depth={dp:.6g}")
    return sets

"""Do the walls hold the water?  Each bundled case at a few resolutions (rows of particles over
its depth) and kernel supports, run at rest and under its first wave, watched by
`tsph.observe.containment.Containment`: every fluid particle found behind a wall or taken out is
an escape, reported with its position and the wall vertex nearest it; those more than THROUGH dp
(tsph.observe.containment) behind a wall's line, or taken out without running over a beach's top end, went through it.

    python -m tsph.studies.walls_hold [--rows 6,8,10,14] [--h-over-dp 1.7,2.0] [--csv FILE]
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import dataclass

from ..case.sections import bundled_cases, load_case
from ..estimate import estimate_run
from ..observe.containment import THROUGH, Containment, Escape
from ..simulation import Simulation

ROWS = (6, 8, 10, 14)  # particles over the depth: the preview's floor up to a coarse run
H_OVER_DP = (1.7, 2.0)  # the default kernel support and the largest one recommended for waves


def first_wave_end(case) -> float:
    """Simulated time to the first wave's run-up: a regular wave's ramp and one more period, plus
    a long wave's travel over the water's length, sqrt(g d); the other cases hold one wave (a
    solitary wave, a laboratory's paddle record, a dam break) and run their whole record."""
    wm = case.wavemaker
    if wm.kind != "regular":
        return case.end_time
    length = max(w.box[2] for w in case.geometry.water) - case.paddle_face
    travel = length / math.sqrt(case.physics.gravity * case.depth)
    return min(case.end_time, (wm.ramp_periods + 1.0) * wm.period + travel)


def overrides(case_name: str, rows: int, h_over_dp: float) -> list[str]:
    depth = load_case(case_name).depth
    return [f"numerics.dp={depth / rows:.8g}", f"numerics.h_over_dp={h_over_dp:g}"]


@dataclass(frozen=True)
class Held:
    case: str
    rows: int
    h_over_dp: float
    end: float
    particles: int
    wall_s: float
    status: str
    escapes: tuple[Escape, ...]
    through: tuple[Escape, ...] = ()  # those more than THROUGH dp behind a wall's line, or taken out elsewhere


def hold(case_name: str, rows: int, h_over_dp: float, end: float | None = None, arch: str | None = "cpu",
         threads: int | None = None) -> Held:
    case = load_case(case_name, overrides(case_name, rows, h_over_dp))
    end = first_wave_end(case) if end is None else end
    sim = Simulation(case, arch=arch, threads=threads, out_dir=False, render=False)
    watch = Containment(case)
    sim.watchers.append(watch)
    start = time.perf_counter()
    result = sim.run(end_time=end)
    return Held(case_name, rows, h_over_dp, end, sim.particles.n, time.perf_counter() - start, result.status,
                tuple(watch.escapes), tuple(watch.through(THROUGH)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tsph.studies.walls_hold", description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default=",".join(bundled_cases()))
    ap.add_argument("--rows", default=",".join(map(str, ROWS)))
    ap.add_argument("--h-over-dp", default=",".join(f"{h:g}" for h in H_OVER_DP))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--estimate", action="store_true", help="print each run's size and estimate, run nothing")
    ap.add_argument("--csv", help="write one line per run here")
    args = ap.parse_args(argv)
    runs = [(c, int(r), float(h)) for c in args.cases.split(",") for r in args.rows.split(",")
            for h in args.h_over_dp.split(",")]
    writer = None
    if args.csv:
        fh = open(args.csv, "w", newline="")
        writer = csv.writer(fh)
        writer.writerow(["case", "rows", "h_over_dp", "end_s", "particles", "wall_s", "status", "escapes", "first_escape"])
    failed = 0
    for name, rows, h in runs:
        if args.estimate:
            case = load_case(name, overrides(name, rows, h))
            case = load_case(name, [*overrides(name, rows, h), f"end_time={first_wave_end(case):g}"])
            est = estimate_run(case, "cpu", args.threads)
            print(f"{name:20s} rows {rows:2d} h/dp {h:<6g} to {case.end_time:6.4g} s: {est.particles:>7,} particles, "
                  f"{est.steps:>8,} steps, {est.particles * est.steps / 1e6:8.0f} M particle-steps")
            continue
        held = hold(name, rows, h, threads=args.threads)
        first = held.escapes[0].line() if held.escapes else ""
        failed += bool(held.escapes) or held.status != "ok"
        print(f"{name:20s} rows {rows:2d} h/dp {h:<6g} to {held.end:6.4g} s, {held.particles:,} particles, "
              f"{held.wall_s:.0f} s: {held.status}, {len(held.escapes)} escapes {first}", flush=True)
        if writer:
            writer.writerow([name, rows, h, f"{held.end:g}", held.particles, f"{held.wall_s:.1f}", held.status,
                             len(held.escapes), first])
            fh.flush()
        if held.status == "interrupted":  # Ctrl-C / SIGTERM stop the study, not just its run
            return 130
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

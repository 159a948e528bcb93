"""`tsph bench`: solver speed on two fixed scenes, each at the median of several repeats.

* The dam break: DualSPHysics 5.4's 2D dam-break example (a 1 m x 2 m column in a 4 m tank) at
  a chosen particle count, the geometry the peer was timed on side by side
  (docs/performance.md).
* The run-up flume: the README's main job, `runup_case2` as bundled (its paddle, absorber, mDBC
  walls and swash), timed from `spinup` simulated seconds into the run.

Each reports particle-steps/s, the stage split, the neighbour rebuilds per step and the CPU use
of the timed steps; a rate is the machine's at that hour, so compare only runs side by side.
"""
from __future__ import annotations

import math
import os
import statistics
import time
from typing import NamedTuple

from ..case import load_case
from ..case.sections import case_from_dict
from ..sph.solver import STAGES

DAMBREAK_PARTICLES = 21000  # the dam break's default size: DualSPHysics' example at dp = 0.01 m
FLUME_CASE = "runup_case2"  # the README's main job
FLUME_SPINUP = 1.0  # [s] the paddle under way; the developed swash comes from t ~ 12 s (--flume-spinup 14)


def bench_case_dict(particles: int, h_over_dp: float) -> dict:
    """Dam break of a 1 x 2 m column in a 4 x 2.5 m tank, dp chosen so the total (fluid and
    3 boundary layers) is about `particles`: N dp^2 - 27 dp - 2 = 0."""
    dp = (27.0 + math.sqrt(27.0**2 + 8.0 * particles)) / (2.0 * particles)
    return {
        "name": "bench_dambreak",
        "end_time": 10.0,
        "numerics": {"dp": dp, "h_over_dp": h_over_dp},
        "physics": {"coefsound": 20.0},
        "geometry": {"walls": [{"name": "tank", "points": [[0.0, 2.5], [0.0, 0.0], [4.0, 0.0], [4.0, 2.5]]}],
                     "water": [{"box": [0.0, 0.0, 1.0, 2.0]}]},
        "output": {"interval": 10.0},
    }


def run_bench(particles: int = DAMBREAK_PARTICLES, steps: int = 300, repeats: int = 5, warmup: int = 30,
              arch: str = "cpu", threads: int | None = None, allow_fallback: bool = False,
              h_over_dp: float = math.sqrt(2.0), overrides: tuple[str, ...] = (), case=None,
              spinup: float = 0.0) -> dict:
    """Median speed over `repeats` x `steps` steps after `warmup`; `case` (a Case) replaces the
    bench dam break.  `spinup` [simulated s]: run the flow that long first, so the timing is of
    a developed, disordered state rather than the starting lattice (whose regular row lengths
    ran the force pass 1.7x faster on run-up case 1 before the padded row ranges)."""
    if case is None:
        case = case_from_dict(bench_case_dict(particles, h_over_dp), overrides)
    sim, t_start = warmed_up(case, arch, threads, allow_fallback, warmup, spinup)
    return bench_result(sim, case, [time_steps(sim.solver, steps) for _ in range(repeats)], steps, t_start)


def run_flume_bench(steps: int = 300, repeats: int = 5, warmup: int = 30, arch: str = "cpu",
                    threads: int | None = None, allow_fallback: bool = False, overrides: tuple[str, ...] = (),
                    spinup: float = FLUME_SPINUP) -> dict:
    """`run_bench` of the run-up flume (FLUME_CASE), from `spinup` simulated seconds on."""
    return run_bench(steps=steps, repeats=repeats, warmup=warmup, arch=arch, threads=threads,
                     allow_fallback=allow_fallback, case=load_case(FLUME_CASE, overrides), spinup=spinup)


def warmed_up(case, arch: str | None = "cpu", threads: int | None = None, allow_fallback: bool = False,
              warmup: int = 30, spinup: float = 0.0):
    """A simulation of `case` ready to be timed: run for `spinup` simulated seconds, then
    `warmup` steps (JIT compilation and the first steps); returns it and its time then.
    `arch=None` keeps the Taichi runtime already initialised (several variants side by side)."""
    from ..simulation import Simulation

    sim = Simulation(case, arch=arch, threads=threads, allow_fallback=allow_fallback, out_dir=False)
    while sim.solver.time < spinup:
        sim.solver.step()
    for _ in range(warmup):
        sim.solver.step()
    return sim, sim.solver.time


class Timed(NamedTuple):
    """One repeat of `time_steps`."""
    rate: float  # particle-steps/s
    split: dict  # seconds a step in each stage, and "other"
    rebuilds: float  # neighbour rebuilds a step
    cpu: float  # process CPU time over wall time (2.0: two cores busy throughout)


def time_steps(solver, steps: int) -> Timed:
    """Time `steps` steps: particle-steps/s, the time per step of each stage [s], rebuilds per
    step and CPU use."""
    before, rebuilds = dict(solver.stage_time), solver.neighbours.rebuilds
    c0, t0 = os.times(), time.perf_counter()
    for _ in range(steps):
        solver.step()
    wall, c1 = time.perf_counter() - t0, os.times()
    split = {k: (solver.stage_time[k] - before[k]) / steps for k in STAGES}
    split["other"] = max(wall / steps - sum(split.values()), 0.0)  # launches, dt read-back
    cpu = (c1.user - c0.user + c1.system - c0.system) / wall
    return Timed(solver.n * steps / wall, split, (solver.neighbours.rebuilds - rebuilds) / steps, cpu)


def bench_result(sim, case, timed: list[Timed], steps: int, t_start: float) -> dict:
    """The medians of repeated `time_steps` of one simulation, as `tsph bench` reports them."""
    solver, repeats = sim.solver, len(timed)
    rates = [t.rate for t in timed]
    mean_dt = (solver.time - t_start) / (steps * repeats)
    median = statistics.median(rates)
    middle = timed[rates.index(sorted(rates)[len(rates) // 2])]
    return {
        "case": case.name, "arch": sim.arch, "cpu_threads": sim.threads, "particles": solver.n,
        "fluid": solver.n_fluid, "dp": case.numerics.dp, "h_over_dp": case.numerics.h_over_dp,
        "steps_per_repeat": steps, "repeats": repeats, "from_time_s": t_start,
        "particle_steps_per_s": {"median": median, "min": min(rates), "max": max(rates), "all": rates},
        "ms_per_step_median": solver.n / median * 1e3,
        "mean_dt_s": mean_dt,
        "wall_s_per_simulated_s": solver.n / median / mean_dt,
        "stage_ms_per_step": {k: v * 1e3 for k, v in middle.split.items()},
        "rebuilds_per_step": statistics.mean(t.rebuilds for t in timed),
        "cpu_use_median": statistics.median(t.cpu for t in timed),
        "pairs_per_fluid_particle": solver.pair_counts(),
        "neighbour_list": case.numerics.neighbour_list,
    }


def format_bench(r: dict) -> str:
    ps = r["particle_steps_per_s"]
    stages = r["stage_ms_per_step"]
    total = sum(stages.values())
    lines = [
        f"tsph bench: {r['case']}, {r['particles']:,} particles ({r['fluid']:,} fluid), dp = {r['dp']:.5g} m, "
        f"h/dp = {r['h_over_dp']:.4g}, arch = {r['arch']}" + (f", {r['cpu_threads']} threads" if r["cpu_threads"] else ""),
        f"  particle-steps/s: median {ps['median'] / 1e6:.2f} M (min {ps['min'] / 1e6:.2f} M, max {ps['max'] / 1e6:.2f} M) "
        f"over {r['repeats']} x {r['steps_per_repeat']} steps from t = {r['from_time_s']:.3g} s; "
        f"{r['ms_per_step_median']:.3f} ms/step",
        "  stage split (median repeat): " + ", ".join(
            f"{k} {v:.3f} ms ({100 * v / total:.0f} %)" for k, v in stages.items()),
        f"  pairs per fluid particle: {r['pairs_per_fluid_particle']['candidates']:.1f} candidates evaluated "
        f"({'neighbour list' if r['neighbour_list'] else 'padded row ranges'}), "
        f"{r['pairs_per_fluid_particle']['neighbours']:.1f} within 2h",
        f"  neighbour rebuilds: one every {1 / r['rebuilds_per_step']:.1f} steps" if r["rebuilds_per_step"] > 0
        else "  neighbour rebuilds: none in the timed steps",
        f"  CPU use: {100 * r['cpu_use_median']:.0f} % (median repeat; 100 % a core)",
    ]
    return "\n".join(lines)

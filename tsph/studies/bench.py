"""`tsph bench`: solver speed on a fixed dam-break geometry at a chosen particle count.

The geometry is DualSPHysics 5.4's 2D dam-break example (a 1 m x 2 m column in a 4 m tank),
the reference peer measured on this machine type: ~2.1 M particle-steps/s on 2 threads at
dp = 0.01 m (21 k particles) with h = sqrt(2) dp.  Prints the median of several repeats.
"""
from __future__ import annotations

import math
import statistics
import time

from ..case.sections import case_from_dict
from ..sph.solver import STAGES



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


def run_bench(particles: int = 21000, steps: int = 300, repeats: int = 5, warmup: int = 30,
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
    rates, splits = zip(*(time_steps(sim.solver, steps) for _ in range(repeats)))
    return bench_result(sim, case, list(rates), list(splits), steps, t_start)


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


def time_steps(solver, steps: int) -> tuple[float, dict]:
    """Particle-steps/s over `steps` steps, and the time per step of each stage [s]."""
    before = dict(solver.stage_time)
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.step()
    wall = time.perf_counter() - t0
    split = {k: (solver.stage_time[k] - before[k]) / steps for k in STAGES}
    split["other"] = max(wall / steps - sum(split.values()), 0.0)  # launches, dt read-back
    return solver.n * steps / wall, split


def bench_result(sim, case, rates: list[float], splits: list[dict], steps: int, t_start: float) -> dict:
    """The medians of repeated `time_steps` of one simulation, as `tsph bench` reports them."""
    solver, repeats = sim.solver, len(rates)
    mean_dt = (solver.time - t_start) / (steps * repeats)
    median = statistics.median(rates)
    median_split = splits[rates.index(sorted(rates)[len(rates) // 2])]
    return {
        "case": case.name, "arch": sim.arch, "cpu_threads": sim.threads, "particles": solver.n,
        "fluid": solver.n_fluid, "dp": case.numerics.dp, "h_over_dp": case.numerics.h_over_dp,
        "steps_per_repeat": steps, "repeats": repeats, "from_time_s": t_start,
        "particle_steps_per_s": {"median": median, "min": min(rates), "max": max(rates), "all": rates},
        "ms_per_step_median": solver.n / median * 1e3,
        "mean_dt_s": mean_dt,
        "wall_s_per_simulated_s": solver.n / median / mean_dt,
        "stage_ms_per_step": {k: v * 1e3 for k, v in median_split.items()},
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
        "  (a rate is this machine's at this hour: compare only with runs side by side; DualSPHysics "
        "against tsph: docs/performance.md)",
    ]
    return "\n".join(lines)

"""`tsph bench --report`: the performance report under renders/bench/<time>/.

* arch comparison on one case and particle count: CPU 1 thread, CPU all threads, CUDA where
  there is a GPU - particle-steps/s, wall seconds per simulated second, speed-ups (the paper's Fig. 9, docs/method.md);
* the stage split of each (neighbours, forces, update, other) (Figs. 10-11);
* scaling: cost per particle-step from ~10 k particles up;
* features: what density diffusion, viscosity, friction and the wave maker cost when a scene
  uses them, and that a scene without them pays nothing (compile-time switches);
* the animation's overhead on a real run;
* with `accuracy`: wall time against error for the dam break (front vs Martin & Moyce) and
  run-up case 1 (vs Hunt) over resolution and the cost knobs - a Pareto plot.

Each section is a CSV; everything is also in report.json; plots are PNGs beside them.
"""
from __future__ import annotations

import csv
import json
import os
import socket
import statistics
from contextlib import closing, nullcontext
from pathlib import Path

from .bench import bench_case_dict, run_bench
from ..case.sections import case_from_dict, load_case
from ..folders import free_folder, new_folder
from ..result import FrontError
from .dispatch import ChildDied, run_jobs, scheduler_client

SCALING = (10_000, 20_000, 40_000, 80_000, 160_000, 320_000, 640_000, 1_000_000)
GPU_SCALING = SCALING + (2_000_000, 4_000_000)


def gpu_present() -> bool:
    from ..arch import missing_driver
    import taichi as ti

    return missing_driver(ti.cuda) is None


def _row(label: str, r: dict, **extra) -> dict:
    st = r["stage_ms_per_step"]
    total = sum(st.values()) or 1.0
    return {"label": label, "arch": r["arch"], "threads": r["cpu_threads"] or "", "particles": r["particles"],
            "msteps_per_s": r["particle_steps_per_s"]["median"] / 1e6,
            "msteps_min": r["particle_steps_per_s"]["min"] / 1e6, "msteps_max": r["particle_steps_per_s"]["max"] / 1e6,
            "ms_per_step": r["ms_per_step_median"], "ns_per_particle_step": 1e9 / r["particle_steps_per_s"]["median"],
            "wall_s_per_sim_s": r["wall_s_per_simulated_s"],
            **{f"{k}_ms": v for k, v in st.items()}, **{f"{k}_pct": 100 * v / total for k, v in st.items()}, **extra}


def arch_comparison(particles: int, steps: int, repeats: int, gpu: bool, spinup: float = 0.0) -> list[dict]:
    cores = os.cpu_count() or 1
    modes = [("cpu, 1 thread", "cpu", 1)] + ([(f"cpu, {cores} threads", "cpu", cores)] if cores > 1 else [])
    if gpu:
        modes.append(("cuda", "cuda", None))
    rows = []
    for label, arch, threads in modes:
        r = run_bench(particles, steps, repeats, arch=arch, threads=threads, spinup=spinup)
        rows.append(_row(label, r, from_time_s=r["from_time_s"]))
    base = rows[0]["msteps_per_s"]
    for r in rows:
        r["speedup_vs_1_thread"] = r["msteps_per_s"] / base
    return rows


def scaling(counts, steps: int, repeats: int, arch: str, threads: int | None) -> list[dict]:
    """Same per-particle work at every size: fewer steps for larger counts (at least 10)."""
    rows = []
    for n in counts:
        k = max(10, int(steps * 20_000 / n))
        rows.append(_row(f"{arch} {n}", run_bench(n, k, repeats, warmup=5, arch=arch, threads=threads)))
    return rows


FEATURES = (  # (label, case, overrides): the bench dam break, then run-up case 1 for the paddle
    ("dam break: diffusion + viscosity (default)", "bench", ()),
    ("  no density diffusion", "bench", ("physics.density_diffusion=false",)),
    ("  no artificial viscosity", "bench", ("physics.alpha=0",)),
    ("  friction method = none, f = 0.1", "bench", ("friction.method=none", "friction.f=0.1")),
    ("  friction smoothed, f = 0 (compiled out)", "bench", ("friction.method=smoothed", "friction.f=0")),
    ("  friction smoothed, f = 0.1", "bench", ("friction.method=smoothed", "friction.f=0.1")),
    ("  friction stepped, f = 0.1", "bench", ("friction.method=stepped", "friction.f=0.1")),
    ("  grid rebuilt every step (neighbour_skin = 0)", "bench", ("numerics.neighbour_skin=0",)),
    ("  cells of 2h + skin, 3 x 3 scanned (cells_per_support = 1)", "bench", ("numerics.cells_per_support=1",)),
    ("  no neighbour list: every padded row candidate (neighbour_list = false)", "bench",
     ("numerics.neighbour_list=false",)),
    ("flume (case 1): mDBC walls, piston wave maker", "runup_case1", ()),
    ("  DBC walls (no ghost-node walk)", "runup_case1", ("physics.boundary=dbc",)),
    ("  no wave maker (paddle code compiled out)", "runup_case1", ("wavemaker.kind=none",)),
)


def feature_costs(particles: int, steps: int, repeats: int, threads: int | None) -> list[dict]:
    """Every FEATURES variant built in one Taichi runtime, then timed in turn, repeat by repeat
    (A B C ... A B C ...), so the machine's noise falls on all of them alike; each row also
    gives its speed relative to the first variant of its group (the default scene)."""
    from ..arch import init_taichi
    from .bench import bench_result, time_steps, warmed_up

    init_taichi("cpu", threads)
    sims = []
    for label, name, overrides in FEATURES:
        if name == "bench":
            case = case_from_dict(bench_case_dict(particles, 2**0.5), overrides)
        else:
            case = load_case(name, [*overrides, "render.enabled=false"])
        sims.append((label, case, *warmed_up(case, arch=None)))
    timed = {label: [] for label, *_ in sims}
    for _ in range(repeats):
        for label, case, sim, _t in sims:
            timed[label].append(time_steps(sim.solver, steps))
    rows, base = [], None
    for label, case, sim, t_start in sims:
        row = _row(label, bench_result(sim, case, timed[label], steps, t_start))
        base = row if not label.startswith(" ") else base
        row["vs_default"] = row["msteps_per_s"] / base["msteps_per_s"]
        rows.append(row)
    return rows


def render_overhead(repeats: int, end_time: float, threads: int | None, overrides: tuple[str, ...] = ()) -> dict:
    """The dam break (default resolution and frame interval) with and without its animation,
    alternated `repeats` times; the medians' ratio is the overhead."""
    import tempfile

    from ..simulation import Simulation

    walls = {"render": [], "none": []}
    frames = 0
    for _ in range(repeats):
        for mode in ("render", "none"):
            case = load_case("dambreak", [f"end_time={end_time}", *overrides])
            with tempfile.TemporaryDirectory() as tmp:
                sim = Simulation(case, threads=threads, out_dir=Path(tmp), render=mode == "render")
                s = sim.run()
            walls[mode].append(s.wall_time_s)
            frames = (s.render or {}).get("frames", frames)
    with_r, without = statistics.median(walls["render"]), statistics.median(walls["none"])
    return {"case": "dambreak", "end_time_s": end_time, "frames": frames, "repeats": repeats,
            "wall_with_render_s": walls["render"], "wall_without_s": walls["none"],
            "median_with_s": with_r, "median_without_s": without, "overhead_pct": 100 * (with_r / without - 1)}


def _accuracy_runs(quick: bool) -> list[tuple[str, str, tuple[str, ...], bool]]:
    """(label, case, overrides, is_default) - the dam break over resolution and cost knobs,
    run-up case 1 over resolution.  `quick`: tiny versions (tests)."""
    if quick:
        short = ("end_time=0.08", "output.interval=0.01")  # T up to 0.93: two data points
        return [("dam break a/20", "dambreak", ("numerics.dp=0.0073", *short), False),
                ("dam break a/20, f64", "dambreak", ("numerics.dp=0.0073", "numerics.precision=f64", *short), False)]
    a = 0.146
    runs = [(f"dam break a/{k}", "dambreak", (f"numerics.dp={a / k:.10g}",), k == 60) for k in (30, 40, 60)]
    at40 = f"numerics.dp={a / 40:.10g}"
    runs += [("dam break a/40, h/dp 1.2", "dambreak", (at40, "numerics.h_over_dp=1.2"), False),
             ("dam break a/40, h/dp 1.7", "dambreak", (at40, "numerics.h_over_dp=1.7"), False),
             ("dam break a/40, f64", "dambreak", (at40, "numerics.precision=f64"), False),
             ("dam break a/40, symplectic", "dambreak", (at40, "numerics.integrator=symplectic"), False),
             ("dam break a/40, no diffusion", "dambreak", (at40, "physics.density_diffusion=false"), False),
             ("dam break a/40, cfl 0.3", "dambreak", (at40, "numerics.cfl=0.3"), False),
             ("dam break a/40, cfl 0.4", "dambreak", (at40, "numerics.cfl=0.4"), False)]
    runs += [(f"run-up case 1, dp d/{k}", "runup_case1", (f"numerics.dp={2.0 / k:.10g}",), k == 40)
             for k in (20, 30, 40, 60)]  # d/60: the convergence check of the default d/40
    runs += [("run-up case 1, dp d/40, cfl 0.4", "runup_case1", ("numerics.dp=0.05", "numerics.cfl=0.4"), False)]
    return runs


def accuracy(threads: int | None, quick: bool = False, client=None) -> list[dict]:
    """Each run's wall time and error, in this process one after another, or each a task on a
    Dask `client` (the rows then say on which host each ran)."""
    jobs = [(*run, threads) for run in _accuracy_runs(quick)]
    if client is None:
        return [accuracy_row(job) for job in jobs]
    rows = [None] * len(jobs)
    with closing(run_jobs(f"{__name__}:accuracy_row", jobs, client=client)) as results:
        for i, row in results:
            rows[i] = (row if not isinstance(row, ChildDied) else
                       {"label": jobs[i][0], "case": jobs[i][1], "default": jobs[i][3], "status": "error",
                        "error_text": str(row)})
    return rows


def accuracy_row(job: tuple) -> dict:
    """One run of the accuracy study: (label, case, overrides, is_default, threads) -> its row."""
    from ..simulation import Simulation

    label, name, overrides, default, threads = job
    case = load_case(name, [*overrides, "render.enabled=false"])
    s = Simulation(case, threads=threads, out_dir=False).run()
    v = s.validation
    row = {"label": label, "case": name, "default": default, "status": s.status, "dp": case.numerics.dp,
           "particles": s.particles.total, "steps": s.steps, "wall_time_s": s.wall_time_s,
           "threads": s.cpu_threads, "host": socket.gethostname()}
    front = v.front_error
    if isinstance(front, FrontError):
        row.update(error=front.no_shift.rms_Z, error_shifted=front.gate_shift.rms_Z,
                   error_unit="front RMS Z (column widths), no shift")
    runup = v.first_runup
    if runup and runup.R is not None:
        row.update(error=abs(runup.error_hunt), R=runup.R, error_unit="|R / R_Hunt - 1|")
    return row


def _write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def run_report(out_root: Path = Path("renders") / "bench", particles: int = 21000, steps: int = 200,
               repeats: int = 5, counts=SCALING, accuracy_study: bool = False, quick: bool = False,
               log=print, spinup: float = 0.0, out: Path | None = None, scheduler: str | None = None,
               threads: int | None = None) -> Path:
    """Every section in turn (each prints as it finishes); returns the report folder.  With a
    Dask `scheduler` (default $TSPH_SCHEDULER) the accuracy study's runs are its tasks, at
    `threads` each (default 1); the benchmarks always run here."""
    # an unreachable scheduler is refused before the folder exists
    with scheduler_client(scheduler) if accuracy_study else nullcontext() as client:
        return _report(out_root, particles, steps, repeats, counts, accuracy_study, quick, log, spinup, out,
                       client, threads)


def _report(out_root, particles, steps, repeats, counts, accuracy_study, quick, log, spinup, out, client,
            threads) -> Path:
    from . import plots

    folder = free_folder(out, given=True) if out else new_folder(out_root)
    gpu = gpu_present()
    cores = os.cpu_count() or 1
    report = {"machine": {"cpu_cores": cores, "gpu": "cuda" if gpu else "none (no CUDA driver here)"}}

    report["arch"] = arch_comparison(particles, steps, repeats, gpu, spinup)
    _write_csv(folder / "arch.csv", report["arch"])
    log(_table("arch comparison", report["arch"], ("msteps_per_s", "speedup_vs_1_thread", "wall_s_per_sim_s",
                                                   "neighbours_pct", "forces_pct", "update_pct")))
    report["scaling"] = scaling(counts, steps, max(1, repeats // 2), "cpu", cores)
    if gpu:
        report["scaling"] += scaling(GPU_SCALING if not quick else counts, steps, max(1, repeats // 2), "cuda", None)
    _write_csv(folder / "scaling.csv", report["scaling"])
    log(_table("scaling", report["scaling"], ("particles", "msteps_per_s", "ns_per_particle_step")))
    report["features"] = feature_costs(particles, steps, repeats, cores)
    _write_csv(folder / "features.csv", report["features"])
    log(_table("features (compile-time switches, interleaved repeats)", report["features"],
               ("particles", "msteps_per_s", "vs_default", "forces_ms")))
    report["render"] = render_overhead(3 if not quick else 1, 0.5 if not quick else 0.02, cores,
                                       () if not quick else ("numerics.dp=0.0073",))
    log(f"render overhead: {report['render']['overhead_pct']:+.1f} % ({report['render']['frames']} frames; "
        f"median {report['render']['median_with_s']:.2f} s with, {report['render']['median_without_s']:.2f} s without)")
    if accuracy_study:
        report["accuracy"] = accuracy(threads or (1 if client else cores), quick, client)
        _write_csv(folder / "accuracy.csv", report["accuracy"])
        log(_table("run time against error", report["accuracy"], ("particles", "wall_time_s", "error")))
    (folder / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    report["plots"] = plots.plot_bench(report, folder)
    log(f"tsph bench: report in {folder}/: " + ", ".join(sorted(p.name for p in folder.iterdir())))
    return folder


def _table(title: str, rows: list[dict], cols: tuple[str, ...]) -> str:
    def fmt(v):
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    width = max(len(r["label"]) for r in rows) + 2
    lines = [f"{title}:", " " * width + "  ".join(f"{c:>14s}" for c in cols)]
    lines += [f"{r['label']:<{width}s}" + "  ".join(f"{fmt(r.get(c, '')):>14s}" for c in cols) for r in rows]
    return "\n".join(lines)

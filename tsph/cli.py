"""The `tsph` command: run a case, list the bundled cases, sweep a parameter, benchmark the solver.

Exit codes: 0 done, 1 the simulation blew up (outputs and the last good state are kept),
2 bad input (one line naming the field), 130 interrupted (outputs kept).
"""
from __future__ import annotations

import argparse
from dataclasses import replace
import json
import os
import sys
from pathlib import Path

from .arch import ARCHES
from .case.sections import Render, bundled_cases, ignored_fields, load_case
from .errors import CaseError, TsphError
from .output.console import print_summary, print_validation
from .version import __version__
from .case.schema import check_option

DEFAULT_CASE = "dambreak"


def _add_arch_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--arch", default="cpu", choices=ARCHES,
                   help="cpu (threads), cuda (gpu is an alias), vulkan; default cpu")
    p.add_argument("--threads", type=int, default=None, help="CPU threads (default: all cores)")
    p.add_argument("--allow-fallback", action="store_true",
                   help="run on the CPU when the requested GPU is absent instead of failing")


def _add_scheduler_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run each run as a task of a Dask distributed scheduler, e.g. tcp://head:8786, at "
                        '--threads each (default 1 there); default $TSPH_SCHEDULER, none: this machine; '
                        'needs pip install "tsph[cluster]"')


def _add_render_options(p: argparse.ArgumentParser, window: bool = True) -> None:
    p.add_argument("--no-render", action="store_true", help="no animation (probes, summary and plots only)")
    p.add_argument("--width", type=int, default=None, help="largest frame width in pixels (default: the case's, 1920)")
    p.add_argument("--height", type=int, default=None, help="largest frame height in pixels (default: the case's, 1080)")
    p.add_argument("--frame-interval", type=float, default=None, metavar="S",
                   help="simulated seconds between frames (default: the case's, else end_time / 150)")
    p.add_argument("--png-frames", action="store_true", help="also write every frame as PNG")
    if window:
        p.add_argument("--window", action="store_true", help="also show the frames live (needs Vulkan and a display)")


def _render_options(args) -> dict | bool:
    if args.no_render:
        return False
    for flag, name in (("--width", "width"), ("--height", "height")):
        if getattr(args, name) is not None:
            check_option(flag, getattr(args, name), Render, name)  # the ranges [render] declares
    if args.frame_interval is not None and not args.frame_interval > 0:
        raise CaseError(f"--frame-interval {args.frame_interval:g}: must be > 0")
    options = {"width": args.width, "height": args.height, "interval": args.frame_interval, "png_frames": args.png_frames or None}
    if getattr(args, "window", False):
        options["window"] = True
    return options


def _run_command(sub) -> None:
    run = sub.add_parser("run", help="run a case (default: the bundled dam break)")
    run.add_argument("case", nargs="?", default=DEFAULT_CASE, help="bundled case name or path to a .toml file")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a case field, e.g. --set numerics.dp=0.005 (repeatable)")
    run.add_argument("--out", type=Path, default=None, help="output folder (default renders/<case>/<time>/); "
                     "refused if it holds files")
    run.add_argument("--overwrite", action="store_true", help="with --out: replace the run already in that folder")
    run.add_argument("--preview", action="store_true",
                     help="a first look in under two minutes: dp coarsened (and the run shortened if it must), "
                          "each change printed; not a result to quote")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--progress-every", type=float, default=None, metavar="S",
                     help="when the output is not a terminal: a progress line on stderr at least every S wall "
                          "seconds (default 30) and every 5 %% of the run")
    run.add_argument("--checkpoint-every", type=float, default=None, metavar="S",
                     help="write checkpoint.npz every S simulated seconds (Ctrl-C / SIGTERM always write one)")
    run.add_argument("--resume", type=Path, default=None, metavar="DIR",
                     help="continue the run in DIR from its checkpoint (bitwise as if never stopped)")
    _add_arch_options(run)
    _add_render_options(run)

def _compare_command(sub) -> None:
    compare = sub.add_parser("compare", help="variants of a case side by side in one animation")
    compare.add_argument("case", help="bundled case name or .toml path")
    compare.add_argument("--param", default="friction.method", help="the field that differs (default friction.method)")
    compare.add_argument("--values", "--variants", dest="values", default="none,smoothed",
                         help="comma-separated values, one panel each (default none,smoothed)")
    compare.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                         help="fixed overrides for every variant (repeatable)")
    compare.add_argument("--zoom", default=None, metavar="X0,Y0,X1,Y1", help="also show this window of each variant")
    compare.add_argument("--quiet", action="store_true", help="no progress line")
    compare.add_argument("--out", type=Path, default=None, metavar="DIR", help="the folder to write into, new or empty (default: a stamped one under renders/)")
    _add_arch_options(compare)
    _add_render_options(compare, window=False)

def _reanalyse_command(sub) -> None:
    re = sub.add_parser("reanalyse", help="measure a finished run's probes again on its saved snapshots")
    re.add_argument("run_dir", type=Path, help="a run folder with snapshots/ (output.snapshot_interval > 0), "
                                               "or a sweep folder (all its runs, and its tables)")
    re.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="change a probe setting first, e.g. --set output.probes.2.layer=1.5 (repeatable)")
    re.add_argument("--out", type=Path, default=None,
                    help="output folder, empty or new (default RUN_DIR/reanalysis/, then reanalysis-2/, ...)")

def _export_command(sub) -> None:
    ex = sub.add_parser("export", help="a finished run's snapshots as files other tools open (ParaView)")
    ex.add_argument("run_dir", type=Path, help="a run folder with snapshots/ (output.snapshot_interval > 0)")
    ex.add_argument("--format", choices=("vtu",), default="vtu",
                    help="vtu: one VTK XML file per snapshot and a run.pvd time series (File > Open in ParaView)")
    ex.add_argument("--out", type=Path, default=None, help="output folder (default RUN_DIR: vtu/ and run.pvd)")

def _stress_command(sub) -> None:
    stress = sub.add_parser("stress", help="the stability matrix: hard runs judged PASS/FAIL -> renders/stress/")
    stress.add_argument("--quick", action="store_true", help="a short subset (seconds, as the test suite runs)")
    stress.add_argument("--only", default=None, metavar="TEXT", help="only the runs whose name contains TEXT")
    stress.add_argument("--threads", type=int, default=None, help="CPU threads (default: all cores)")
    stress.add_argument("--out", type=Path, default=None, metavar="DIR", help="the folder to write into, new or empty (default: a stamped one under renders/)")
    _add_scheduler_option(stress)

def _sweep_command(sub) -> None:
    sweep = sub.add_parser("sweep", help="one case field over several values, runs in parallel processes")
    sweep.add_argument("cases", nargs="+", help="bundled case names or .toml paths")
    sweep.add_argument("--param", required=True, help="the field to vary, e.g. friction.f")
    sweep.add_argument("--values", required=True, help="comma-separated values, e.g. 0,0.05,0.1,0.2")
    sweep.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="fixed overrides for every run (repeatable)")
    sweep.add_argument("--workers", type=int, default=None, help="parallel runs on this machine (default: one per core; a scheduler has its own workers)")
    sweep.add_argument("--threads", type=int, default=None, help="CPU threads per run (default: the cores shared out)")
    sweep.add_argument("--out", type=Path, default=None, metavar="DIR", help="the folder to write into, new or empty (default: a stamped one under renders/)")
    sweep.add_argument("--arch", default="cpu", choices=ARCHES, help="cpu (threads) or cuda for every run; default cpu")
    sweep.add_argument("--render", action="store_true", help="also write each run's animation (off by default)")
    _add_scheduler_option(sweep)
    sweep.add_argument("--checkpoint-every", type=float, default=None, metavar="S",
                       help="each run checkpoints every S simulated seconds, so a run whose worker is lost "
                            "continues from there")
    sweep.add_argument("--reuse", type=Path, action="append", default=[], metavar="DIR",
                       help="take runs an earlier sweep folder already made identically instead of rerunning them")

def _study_command(sub) -> None:
    study = sub.add_parser("study", help="a study plan file (runs x overrides x cases) run as sweeps, one folder")
    study.add_argument("plan", type=Path, help="the plan, a TOML file of [[sweep]] blocks (tsph.studies.plan)")
    study.add_argument("--only", action="append", default=[], metavar="NAME", help="run only this block (repeatable)")
    study.add_argument("--reuse", type=Path, action="append", default=[], metavar="DIR",
                       help="an earlier folder of this study: the runs it made identically are taken, not run again")
    study.add_argument("--workers", type=int, default=None, help="parallel runs on this machine (default: one per core)")
    study.add_argument("--threads", type=int, default=None, help="CPU threads per run (default: the cores shared out)")
    study.add_argument("--arch", default="cpu", choices=ARCHES, help="cpu (threads) or cuda for every run; default cpu")
    study.add_argument("--out", type=Path, default=None, metavar="DIR",
                       help="the folder to write into, new or empty (default: a stamped one under renders/study/)")
    _add_scheduler_option(study)


def _validate_command(sub) -> None:
    val = sub.add_parser("validate", help="the laboratory benchmarks against their measurements: one report")
    val.add_argument("names", nargs="*", metavar="NAME",
                     help="benchmarks (default: dambreak composite_beach_B composite_beach_C, forced at gauge 4 as "
                          "NTHMP benchmark 5 prescribes; also composite_beach_A, the whole flumes from the paddle "
                          "composite_beach_A_flume ... _C_flume, synolakis_solitary (from its initial wave), and "
                          "propagation: a solitary wave along a flat bed at H/d = 0.1, 0.3 and 0.6, "
                          "propagation_H0.3 alone)")
    val.add_argument("--quick", action="store_true", help="the coarse resolution of each (what the test suite runs)")
    val.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a field of every benchmark's case (repeatable)")
    val.add_argument("--reuse", type=Path, action="append", default=[], metavar="RUN_DIR",
                     help="a finished run of a benchmark (tsph run composite_beach_B ...): compared, not run again")
    val.add_argument("--paper-table", type=Path, default=None, metavar="CSV",
                     help="also judge the seven paper cases' runs in this table against their reference bands "
                          "(docs/results/seven_cases/table_long.csv)")
    val.add_argument("--workers", type=int, default=None, help="parallel runs on this machine (default: one per core)")
    val.add_argument("--threads", type=int, default=None, help="CPU threads per run (default: the cores shared out)")
    val.add_argument("--arch", default="cpu", choices=ARCHES, help="cpu (threads) or cuda for every run; default cpu")
    val.add_argument("--out", type=Path, default=None, metavar="DIR",
                     help="the folder to write into, new or empty (default: a stamped one under renders/validate/)")
    _add_scheduler_option(val)

def _bench_command(sub) -> None:
    bench = sub.add_parser("bench", help="solver speed: particle-steps/s and stage split")
    bench.add_argument("--particles", type=int, default=None,
                       help="the dam break's approximate particle count (default 21000)")
    bench.add_argument("--steps", type=int, default=300, help="steps per repeat (default 300)")
    bench.add_argument("--repeats", type=int, default=5, help="repeats; the median is reported (default 5)")
    bench.add_argument("--h-over-dp", type=float, default=1.7, help="h/dp (default 1.7, the cases' default)")
    bench.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a field of both benchmark cases, the tank's and the flume's (repeatable)")
    bench.add_argument("--only", choices=("dambreak", "flume"), default=None,
                       help="time one scene: the dam break or the run-up flume (default both)")
    bench.add_argument("--flume-spinup", type=float, default=None, metavar="S",
                       help="simulated seconds of the run-up flume before timing (default 1: the paddle under "
                            "way; 14: the developed swash, ~4 min more here)")
    bench.add_argument("--spinup", type=float, default=0.0, metavar="S",
                       help="simulated seconds to run before timing, so the state is a developed flow "
                            "(with --report: the arch comparison's); default 0, the starting lattice")
    bench.add_argument("--json", type=Path, default=None, help="also write the result as JSON")
    bench.add_argument("--against", default=None, metavar="REV",
                       help="time this checkout and git revision REV in turn, --repeats rounds of one repeat "
                            "each in fresh processes, and print the speed ratio round by round and its median "
                            "(tsph.studies.bench_against)")
    bench.add_argument("--out", type=Path, default=None, metavar="DIR",
                       help="--report: the folder to write into, new or empty (default renders/bench/<time>/)")
    bench.add_argument("--report", action="store_true",
                       help="the performance report: arch comparison, stage split, scaling, feature costs, "
                            "render overhead -> renders/bench/<time>/")
    bench.add_argument("--accuracy", action="store_true",
                       help="with --report: also run time against error (dam break, run-up case 1) and the Pareto plot")
    _add_scheduler_option(bench)
    bench.add_argument("--max-particles", type=int, default=1_000_000, help="--report: largest CPU scaling size")
    _add_arch_options(bench)

def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="tsph", description="WCSPH for coastal wave run-up with bed friction")
    ap.add_argument("--version", action="version", version=f"tsph {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)

    _run_command(sub)
    _compare_command(sub)
    sub.add_parser("cases", help="list the bundled cases")
    _reanalyse_command(sub)
    _export_command(sub)
    _stress_command(sub)
    _sweep_command(sub)
    _study_command(sub)
    _validate_command(sub)
    _bench_command(sub)
    return ap


def _field(case, dotted: str):
    value = case
    for part in dotted.split("."):
        value = value[int(part)] if part.isdigit() else getattr(value, part)
    return value


def _cmd_cases() -> int:
    from .estimate import duration, estimate_run

    print(f"{'case':20s} {'particles':>9s} {'simulated':>9s} {'wall time here':>15s}  what")
    rated = None
    for name, path in bundled_cases().items():
        try:
            case = load_case(path)
            est = estimate_run(case)
            rated = est.measured if rated is None else rated
            print(f"{name:20s} {est.particles:>9,} {case.end_time:>8g}s {'~' + duration(est.wall_s):>15s}  {case.description}")
        except CaseError as err:
            print(f"{name:20s} (invalid: {err})")
    print("wall time: tsph.estimate at all cores, " + ("the rate measured by this machine's last run" if rated else
          "a default rate until a run here has measured one"))
    return 0


def _cmd_run(args) -> int:
    from .output.plots import plot_run
    from .estimate import estimate_run, record_rate
    from .output.progress import PROGRESS_EVERY_S
    from .simulation import Simulation

    if args.progress_every is not None and not args.progress_every > 0:
        raise CaseError(f"--progress-every {args.progress_every:g}: must be > 0 (seconds)")

    render = _render_options(args)
    if args.resume is not None:
        if render and not any(v for v in render.values()):
            render = None  # no render option given: as the run was started
        if args.out or args.overwrite or args.preview or args.case != DEFAULT_CASE:
            raise CaseError("--resume: continues the run in its own folder; give no case or --out with it "
                            "(--set only to extend it: end_time, output.snapshot_interval, output.vtu_interval)")
        sim = Simulation.resume(args.resume, arch=args.arch, threads=args.threads, allow_fallback=args.allow_fallback,
                                render=render, checkpoint_every=args.checkpoint_every, overrides=args.overrides)
        case = sim.case
        print(f"tsph: resuming {args.resume} at step {sim.solver.steps:,}, t = {sim.t:.6g} s")
    else:
        case = load_case(args.case, args.overrides)
        if args.preview:
            from .estimate import preview

            first_look = preview(case)
            sets = first_look.sets
            before = {s.split("=")[0]: _field(case, s.split("=")[0]) for s in sets}
            case = load_case(args.case, [*args.overrides, *sets])
            print("tsph: preview: " + ("; ".join(f"{k} {before[k]:g} -> {_field(case, k):g}" for k in before) + ": "
                                       if sets else "") + first_look.reason + " (a first look, not a result)")
        for line in ignored_fields(case):
            print(f"tsph: warning: {line}", file=sys.stderr)
        if args.overwrite and args.out is None:
            raise CaseError("--overwrite: replaces the run in the --out folder; give --out with it")
        sim = Simulation(case, arch=args.arch, threads=args.threads, allow_fallback=args.allow_fallback,
                         out_dir=args.out, render=render, checkpoint_every=args.checkpoint_every,
                         overwrite=args.overwrite)
    p = sim.particles
    print(f"tsph: case {case.name!r}: {p.n:,} particles ({p.n_fluid:,} fluid, {p.n_boundary:,} boundary), "
          f"dp = {case.numerics.dp:g} m, h = {case.h:.4g} m, c0 = {case.c0:.3g} m/s, end {case.end_time:g} s")
    if args.resume is None:
        est = estimate_run(case, args.arch, args.threads, particles=p.n)
        if not est.measured:  # no earlier run here: a few hundred steps of this one, taken and undone
            est = replace(est, rate=sim.measure_rate(), measured=True,
                          source="measured on the first steps of this run")
        print(f"tsph: {est.line()}")
        if case.numerics.settle > 0:
            print(f"tsph: the water settles {case.numerics.settle:g} s before t = 0 (paddle held, velocities damped); "
                  "the gauges are zeroed on the settled water")
    fell_back = args.arch != "cpu" and sim.threads is not None
    print(f"tsph: arch {sim.arch}" + (f", {sim.threads} CPU threads" if sim.threads else "")
          + f", {case.numerics.precision}, {case.numerics.integrator}"
          + (f" (fallback: --arch {args.arch} is not available here)" if fell_back else ""))
    summary = sim.run(progress=not args.quiet, progress_every=args.progress_every or PROGRESS_EVERY_S)
    if summary.status == "ok" and summary.steps >= 100:
        record_rate(args.arch, args.threads, summary.particles.total, summary.particle_steps_per_s)  # the next estimate's rate
    plots, plot_errors = plot_run(sim.case, sim.probes, summary, sim.out_dir) if sim.out_dir else ([], [])
    print_summary(summary, sim.out_dir, plots)
    for probe in sim.probes:
        if probe.spec.kind == "velocity_profile" and not probe.rows:
            print(f"tsph: warning: velocity_profile {probe.name!r} sampled nothing: the run ended at t = {sim.t:.4g} s, "
                  f"before its time {probe.spec.time:g} s (or no water stood at x = {probe.spec.x:g} m)", file=sys.stderr)
    for line in plot_errors:
        print(f"tsph: warning: {line} (the run's records are complete)", file=sys.stderr)
    if summary.status == "ok":
        return 0
    print(f"tsph: error: {summary.error}", file=sys.stderr)
    return 130 if summary.status == "interrupted" else 1


def _cmd_bench(args) -> int:
    from .studies.bench import DAMBREAK_PARTICLES, FLUME_SPINUP, format_bench, run_bench, run_flume_bench

    particles = DAMBREAK_PARTICLES if args.particles is None else args.particles
    flume_spinup = FLUME_SPINUP if args.flume_spinup is None else args.flume_spinup
    for name, value, lo in (("--particles", particles, 100), ("--steps", args.steps, 1), ("--repeats", args.repeats, 1),
                            ("--spinup", args.spinup, 0.0), ("--flume-spinup", flume_spinup, 0.0)):
        if not value >= lo:
            raise CaseError(f"{name} {value:g}: must be >= {lo:g}")
    if args.report:
        from .studies.report import SCALING, run_report

        if args.against:
            raise CaseError("--against: compares the plain bench's rates, not --report's")

        counts = [n for n in SCALING if n <= args.max_particles] or [args.max_particles]
        if args.scheduler and not args.accuracy:
            raise CaseError("--scheduler: goes with --report --accuracy (the benchmarks themselves run here)")
        run_report(particles=particles, steps=args.steps, repeats=args.repeats, counts=counts,
                   accuracy_study=args.accuracy, spinup=args.spinup, out=args.out, scheduler=args.scheduler,
                   threads=args.threads)
        return 0
    for flag, given in (("--accuracy", args.accuracy), ("--out", args.out), ("--scheduler", args.scheduler)):
        if given:
            raise CaseError(f"{flag}: goes with --report")
    for flag, given, scene in (("--spinup", args.spinup > 0, "dambreak"), ("--particles", args.particles is not None, "dambreak"),
                               ("--flume-spinup", args.flume_spinup is not None, "flume")):
        if given and args.only not in (None, scene):
            raise CaseError(f"{flag}: times the {scene} scene, which --only {args.only} leaves out")
    if args.json and args.json.exists():  # checked before the benchmark runs: no result is written over
        raise CaseError(f"--json {args.json}: exists already; choose another file")
    if args.against:
        return _bench_against(args, particles, flume_spinup)
    common = dict(arch=args.arch, threads=args.threads, allow_fallback=args.allow_fallback, overrides=tuple(args.overrides))
    results = {}
    if args.only in (None, "dambreak"):
        results["dambreak"] = run_bench(particles, args.steps, args.repeats, h_over_dp=args.h_over_dp,
                                        spinup=args.spinup, **common)
        print(format_bench(results["dambreak"]), flush=True)
    if args.only in (None, "flume"):
        results["flume"] = run_flume_bench(args.steps, args.repeats, spinup=flume_spinup, **common)
        print(format_bench(results["flume"]))
    print("(a rate is this machine's at this hour: compare only runs side by side; DualSPHysics against "
          "tsph and each change's ratio: docs/performance.md)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


def _bench_against(args, particles: int, flume_spinup: float) -> int:
    """`tsph bench --against REV`: the same bench flags for this checkout and for REV, in turn."""
    from .studies.bench_against import format_against, run_against

    flags = ["--steps", str(args.steps), "--h-over-dp", repr(args.h_over_dp), "--arch", args.arch]
    flags += [f"--set={o}" for o in args.overrides]
    flags += ["--only", args.only] if args.only else []
    flags += ["--particles", str(particles)] if args.particles is not None else []
    flags += ["--spinup", repr(args.spinup)] if args.spinup > 0 else []
    flags += ["--flume-spinup", repr(flume_spinup)] if args.flume_spinup is not None else []
    flags += ["--threads", str(args.threads)] if args.threads is not None else []
    flags += ["--allow-fallback"] if args.allow_fallback else []
    result = run_against(args.against, flags, args.repeats)
    print(format_against(result))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


def _cmd_sweep(args) -> int:
    from .studies.sweep import run_sweep

    values = [v.strip() for v in args.values.split(",") if v.strip()]
    if not values:
        raise CaseError(f"--values {args.values!r}: give at least one value")
    for what, given in (("--values", values), ("cases", args.cases)):
        twice = next((v for i, v in enumerate(given) if v in given[:i]), None)
        if twice is not None:
            raise CaseError(f"{what}: {twice!r} is given twice")
    for flag, given in (("--workers", args.workers), ("--threads", args.threads)):
        if given is not None and given < 1:
            raise CaseError(f"{flag} {given}: must be >= 1")
    folder = run_sweep(args.cases, args.param, values, tuple(args.overrides), args.workers, args.arch,
                       render=args.render, reuse=args.reuse, out=args.out, threads=args.threads,
                       scheduler=args.scheduler, checkpoint_every=args.checkpoint_every)
    print((folder / "sweep.csv").read_text(), end="")
    print(f"tsph: sweep table in {folder}/sweep.csv (each run's outputs beside it)")
    return 0


def _cmd_study(args) -> int:
    from .studies.plan import run_plan

    for flag, given in (("--workers", args.workers), ("--threads", args.threads)):
        if given is not None and given < 1:
            raise CaseError(f"{flag} {given}: must be >= 1")
    folder = run_plan(args.plan, args.out, args.reuse, args.only, args.workers, args.threads, args.arch, args.scheduler)
    print(f"tsph: study in {folder}/ (a sweep folder per block, each with its sweep.csv)")
    return 0


def _cmd_validate(args) -> int:
    from .studies.validate import DEFAULT, run_validation

    for flag, given in (("--workers", args.workers), ("--threads", args.threads)):
        if given is not None and given < 1:
            raise CaseError(f"{flag} {given}: must be >= 1")
    names = args.names or ([] if args.reuse or args.paper_table else list(DEFAULT))
    folder = run_validation(names, quick=args.quick, overrides=tuple(args.overrides), workers=args.workers,
                            threads=args.threads, arch=args.arch, out=args.out, reuse=args.reuse,
                            scheduler=args.scheduler, paper_table=args.paper_table)
    print((folder / "report.csv").read_text(), end="")
    print(f"tsph: validation report in {folder}/report.md (and report.json, report.csv)")
    return 0


def _cmd_reanalyse(args) -> int:
    from .analysis.reanalysis import reanalyse

    if (args.run_dir / "sweep.json").is_file():  # a sweep: every run, then the tables again
        from .studies.sweep import reanalyse_sweep

        out = reanalyse_sweep(args.run_dir, tuple(args.overrides), args.out)
        print((out / "sweep.csv").read_text(), end="")
        print(f"tsph: sweep measured again: {out}/sweep.csv, runup_table.csv and the plots")
        return 0
    from .output.plots import plot_run

    summary = reanalyse(args.run_dir, tuple(args.overrides), args.out, draw=plot_run)
    print(f"tsph: {summary.snapshots} snapshots of {args.run_dir} measured again")
    print_validation(summary.validation)
    print(f"tsph: outputs in {summary.out_dir}/: case.json, summary.json, " + ", ".join(summary.outputs))
    for line in summary.plot_errors:
        print(f"tsph: warning: {line} (the records are complete)", file=sys.stderr)
    return 0


def _cmd_compare(args) -> int:
    from .studies.compare import run_compare

    values = [v.strip() for v in args.values.split(",") if v.strip()]
    zoom = None
    if args.zoom is not None:
        try:
            zoom = [float(v) for v in args.zoom.split(",")]
        except ValueError:
            zoom = []
        if len(zoom) != 4:
            raise CaseError(f"--zoom {args.zoom!r}: must be four numbers X0,Y0,X1,Y1")
    render = _render_options(args)
    if render is False:
        raise CaseError("--no-render: tsph compare exists to render; use tsph sweep for numbers only")
    folder, summaries = run_compare(args.case, args.param, values, tuple(args.overrides), args.arch, args.threads,
                                    args.allow_fallback, zoom, render, progress=not args.quiet, out=args.out)
    for value, s in zip(values, summaries):
        print(f"tsph: {args.param} = {value}: {s.status}, {s.steps:,} steps, {s.wall_time_s:.1f} s"
              + (f" ({s.error})" if s.error else ""))
    print(f"tsph: comparison in {folder}/: comparison.mp4, poster.png, compare.json, one folder per variant")
    return 0 if all(s.status == "ok" for s in summaries) else 1


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "cases":
            return _cmd_cases()
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "sweep":
            return _cmd_sweep(args)
        if args.command == "study":
            return _cmd_study(args)
        if args.command == "compare":
            return _cmd_compare(args)
        if args.command == "validate":
            return _cmd_validate(args)
        if args.command == "reanalyse":
            return _cmd_reanalyse(args)
        if args.command == "export":
            from .output.paraview import export_snapshots

            pvd, count = export_snapshots(args.run_dir, args.out)
            print(f"tsph: {count} snapshots of {args.run_dir} written as VTU; open {pvd} in ParaView (a time series)")
            return 0
        if args.command == "stress":
            from .studies.stress import run_stress

            _, rows = run_stress(quick=args.quick, threads=args.threads, only=args.only, out=args.out,
                                 scheduler=args.scheduler)
            return 0 if rows and all(r["result"] == "PASS" for r in rows) else 1
        return _cmd_bench(args)
    except TsphError as err:
        print(f"tsph: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("tsph: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`tsph cases | head -1`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # and let the exit flush go nowhere
        return 0


if __name__ == "__main__":
    sys.exit(main())

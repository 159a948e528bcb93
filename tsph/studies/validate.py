"""`tsph validate [NAME ...]`: run the laboratory benchmarks, compare each with its measurements
(tsph.analysis.benchmarks) and write one report: report.md (tables and plots), report.json and
report.csv (the same numbers), beside the runs' own folders.

    tsph validate                          # the dam break and composite beach B and C (forced at G4)
    tsph validate composite_beach_C --quick
    tsph validate --reuse renders/composite_beach_B/20261221-190000   # compare a finished run again

Each benchmark is a bundled case run at its defaults (`--quick`: the coarse resolution below);
the runs go through `tsph.studies.dispatch` as a sweep's do (`--scheduler` for Dask).
"""
from __future__ import annotations

import csv
import json
import math
import sys
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis import benchmarks as bm
from ..analysis.propagation import (CANDIDATE_FIELDS, TARGETS as PROPAGATION_TARGETS, off_defaults, propagation,
                                    regular_propagation)
from ..case.sections import load_case
from ..errors import CaseError
from ..estimate import estimate_run
from ..folders import free_folder, new_folder
from ..result import RunResult
from .dispatch import ChildDied, run_jobs, scheduler_client
from .sweep import PARTIAL


PROPAGATION = {"propagation_H0.1": 0.1, "propagation_H0.3": 0.3, "propagation_H0.6": 0.6}  # benchmark -> H/d
GROUPS = {"propagation": (*PROPAGATION, "propagation_regular")}  # a name that stands for several benchmarks
PROPAGATES = frozenset(GROUPS["propagation"])  # the propagation benchmarks, solitary and regular


@dataclass(frozen=True)
class Benchmark:
    name: str
    case: str  # the bundled case
    what: str
    quick: tuple[str, ...]  # --quick overrides: a coarse resolution, in seconds to minutes
    overrides: tuple[str, ...] = ()  # what makes this benchmark of its case (the propagation's wave height)


BENCHMARKS = {b.name: b for b in (
    Benchmark("dambreak", "dambreak", "Dam break (Koshizuka & Oka 1996) against Martin & Moyce's (1952) front",
              ("numerics.dp=0.0073", "end_time=0.4")),  # a/20
    *(Benchmark(f"composite_beach_{c}{flume}", f"composite_beach_{c}{flume}",
                f"Composite beach {c}, H/d = {bm.COMPOSITE_MEASURED_H_OVER_D[c]} (Briggs et al. 1996), "
                + ("the whole flume from the paddle" if flume else "forced at G4 as the benchmark prescribes"),
                ("numerics.dp=0.0198182",))  # d/11
      for c in "ABC" for flume in ("", "_flume")),
    Benchmark("synolakis_solitary", "synolakis_solitary", "Synolakis (1987), H/d = 0.0185 on 1:19.85",
              ("numerics.dp=0.015",)),  # d/20
    *(Benchmark(name, "solitary_flat_bed", f"Propagation: a solitary wave H/d = {hd:g} from theory along 40 d of flat bed",
                ("numerics.dp=0.02",), (f"initial_wave.height={0.2 * hd:g}",))  # d/10; the case's d = 0.2 m
      for name, hd in PROPAGATION.items()),
    Benchmark("propagation_regular", "regular_flat_bed",
              "Propagation: the paper's case-2 wave (T = 8 s, H = 1 m, d = 2 m) from the paddle along 7.4 wavelengths of flat bed",
              ("numerics.dp=0.4",)),  # d/5
)}
DEFAULT = ("dambreak", "composite_beach_B", "composite_beach_C")  # A and Synolakis need a GPU's resolution


def benchmark_of(run_dir: Path) -> str | None:
    """The benchmark a finished run folder belongs to (its case's name), None if none."""
    try:
        case = json.loads((Path(run_dir) / "case.json").read_text())
        name = case["name"]
        if name == "solitary_flat_bed":  # which wave height: the propagation benchmark's nearest
            h_over_d = case["initial_wave"]["height"] / (case["geometry"]["water"][0]["box"][3]
                                                         - case["geometry"]["water"][0]["box"][1])
            name = min(PROPAGATION, key=lambda n: abs(PROPAGATION[n] - h_over_d))
        elif name == "regular_flat_bed":
            name = "propagation_regular"
        elif name.startswith("composite_beach_") and case["wavemaker"]["kind"] == "csv" and not name.endswith("_flume"):
            name += "_flume"  # a run from the paddle made before the prescribed (gauge-forced) case took the name
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        return None
    return name if name in BENCHMARKS else None


def compare(name: str, run_dir: Path) -> dict:
    """One finished run of benchmark `name` against its measurements."""
    summary = RunResult.from_dict(json.loads((Path(run_dir) / "summary.json").read_text()))
    case = json.loads((Path(run_dir) / "case.json").read_text())
    run = {"run_dir": str(run_dir), "dp": case["numerics"]["dp"], "particles": summary.particles.total,
           "steps": summary.steps, "wall_time_s": summary.wall_time_s, "status": summary.status,
           "end_time_s": case["end_time"]}
    if name == "dambreak":
        front = summary.validation.front_error if summary.validation else None
        shifted = getattr(front, "gate_shift", None)
        return {"benchmark": name, **run, "front_rms_a": getattr(shifted, "rms_Z", math.nan),
                "front_points": getattr(shifted, "points", 0),
                "front_rms_no_shift_a": getattr(getattr(front, "no_shift", None), "rms_Z", math.nan)}
    if name.startswith("composite_beach_"):
        return {**bm.composite_beach(run_dir), **run}
    if name in PROPAGATES:
        measured = propagation(run_dir) if name in PROPAGATION else regular_propagation(run_dir)
        at_defaults = not off_defaults(case, [f for f in CANDIDATE_FIELDS if f[0] == "numerics"])
        return {**measured, **run, "benchmark": name, "defaults": at_defaults}
    return {**bm.synolakis(run_dir), **run}


def run_validation(names: list[str], quick: bool = False, overrides: tuple[str, ...] = (), workers: int | None = None,
                   threads: int | None = None, arch: str = "cpu", out: Path | None = None, reuse: list[Path] = (),
                   scheduler: str | None = None, paper_table: Path | None = None) -> Path:
    """Run the benchmarks `names` (those that `reuse` holds no run of), compare, write the report
    (with the seven paper cases from `paper_table`, see `paper_cases`); returns its folder."""
    given = list(names)
    names = [m for n in names for m in GROUPS.get(n, (n,))]
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        raise CaseError(f"benchmark {unknown[0]!r}: no such benchmark (benchmarks: {', '.join([*BENCHMARKS, *GROUPS])})")
    done: dict[str, list[Path]] = {}  # a benchmark's runs, at one or more resolutions
    for folder in reuse:
        if not (Path(folder) / "summary.json").is_file() or benchmark_of(folder) is None:
            raise CaseError(f"--reuse {folder}: not a finished run of a benchmark (needs summary.json and case.json "
                            f"of one of: {', '.join(BENCHMARKS)})")
        done.setdefault(benchmark_of(folder), []).append(Path(folder))
    names = list(dict.fromkeys(list(names) + [n for n in done if n not in names]))
    todo = [n for n in names if n not in done]
    if paper_table is not None and not Path(paper_table).is_file():
        raise CaseError(f"--paper-table {paper_table}: no such file")
    for n in todo:  # every case and override checked before anything is written
        load_case(BENCHMARKS[n].case, _overrides(n, quick, overrides))
    with scheduler_client(scheduler) as client:
        folder = free_folder(out, given=True) if out else new_folder(Path("renders") / "validate")
        cores = _cores()
        workers = workers or max(1, min(len(todo), cores))
        threads = threads or max(1, cores // workers)
        jobs = [{"case": BENCHMARKS[n].case, "param": "benchmark", "value": n,
                 "overrides": _overrides(n, quick, overrides), "out_dir": str(folder / n),
                 "run_dir": str(folder / n), "arch": arch, "threads": threads, "render": False} for n in todo]
        if jobs:
            print(f"tsph: validate: {len(jobs)} run(s) ({', '.join(todo)}){' at --quick' if quick else ''}, "
                  f"{workers} at a time, {threads} thread(s) each -> {folder}", file=sys.stderr)
            for n, job in zip(todo, jobs):
                est = estimate_run(load_case(job["case"], job["overrides"]), arch, threads)
                print(f"tsph: validate: {n}: {est.line()}", file=sys.stderr)
        failed = {}
        # each run by the sweep's worker (tsph.studies.sweep._run_one: staged, moved when it has ended)
        with closing(run_jobs("tsph.studies.sweep:_run_one", jobs, workers, names=todo, client=client)) as results:
            for i, row in results:
                n = todo[i]
                if isinstance(row, ChildDied) or row.get("status") != "ok":
                    failed[n] = str(row) if isinstance(row, ChildDied) else row.get("error") or row.get("status")
                    print(f"tsph: validate: {n} failed: {failed[n]}", file=sys.stderr)
                else:
                    done[n] = [folder / n]
                    print(f"tsph: validate: {n} done ({row['wall_time_s']:.0f} s)", file=sys.stderr)
        try:
            (folder / PARTIAL).rmdir()  # the staging folder, once every run has moved out of it
        except OSError:
            pass
    # each benchmark's runs from coarsest to finest, at one dp those at the default numerics last:
    # the report's headline is the finest run at the defaults
    runs = {n: sorted((compare(n, d) for d in done[n]), key=lambda r: (-r["dp"], r.get("defaults", True)))
            for n in names if n in done}
    command = " ".join(["tsph validate", *given, *(["--quick"] if quick else []), *(f"--set {o}" for o in overrides),
                        *(f"--reuse {d}" for d in reuse), *([f"--paper-table {paper_table}"] if paper_table else [])])
    write_report(folder, [r[-1] for r in runs.values()], failed, quick, paper_table,
                 resolutions={n: r for n, r in runs.items() if len(r) > 1}, command=command)
    return folder


def _overrides(name: str, quick: bool, given: tuple[str, ...]) -> list[str]:
    """A benchmark's overrides: its own, --quick's, then the command's."""
    b = BENCHMARKS[name]
    return [*b.overrides, *(b.quick if quick else ()), *given]


def _cores() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


# ----------------------------------------------------------------------------- the seven paper cases
PAPER_SETTINGS = (("column", 0.05), ("none", 0.0))  # the settings every case has developed waves at


def paper_cases(table: Path, friction: str, f: float) -> list[dict]:
    """The seven paper cases at one friction setting from a table of their runs (the columns of
    docs/results/seven_cases/table_long.csv: case, friction, f, dp, waves, R the developed waves'
    mean, ramp_R the first wave's): each run-up against its `reference_band` on the target height.
    The run at the case file's own dp is taken, the table's last where it holds several."""
    from ..analysis.runup import band_error, reference_band
    from ..analysis.validation import wall_slope

    try:
        rows = list(csv.DictReader(open(table)))
    except OSError as err:
        raise CaseError(f"--paper-table {table}: cannot be read ({err.strerror or err})") from None
    out = []
    for k in range(1, 8):
        case = load_case(f"runup_case{k}")
        wm = case.wavemaker
        gauge = next(p for p in case.output.probes if p.kind == "runup")
        slope = wall_slope(next(w.points for w in case.geometry.walls if w.name == gauge.wall))
        mine = [r for r in rows if r.get("case") == str(k) and r.get("friction") == friction
                and math.isclose(float(r.get("f") or 0), f) and math.isclose(float(r["dp"]), case.numerics.dp)
                and int(r.get("waves") or 0) > 0]
        if not mine:
            continue
        row = mine[-1]
        band = reference_band(wm.wave_height, wm.period, case.depth, slope, case.physics.gravity)
        developed, first = float(row["R"]), float(row["ramp_R"])
        out.append({"case": k, "slope": slope, "H": wm.wave_height, "T": wm.period, "d": case.depth, **band,
                    "developed_m": developed, "first_m": first, "waves": int(row["waves"]),
                    "developed_vs_band": band_error(developed, band), "first_vs_band": band_error(first, band),
                    "run": row.get("run", "")})
    return out


def _paper_section(cases: list[dict], friction: str, f: float, table: Path) -> list[str]:
    setting = "no bed friction" if friction == "none" else f"{friction} friction f = {f:g}"
    inside = sum(1 for c in cases if c["developed_vs_band"] == 0.0)
    out = [f"## The seven paper cases: {setting}", "",
           f"From {table} (the runs at each case file's dp). Each run-up is judged against the band of every "
           "defensible reference on the target height (Hunt on H0 and on H where xi0 < 2.3, Miche's non-breaking "
           "limit on H and H0 where it is not, both within 10 % of the switch, ACES always); the developed waves "
           "are what the formulas describe, the first wave (a dry beach) is beside them. "
           f"Developed waves inside the band: {inside} of {len(cases)}.", "",
           "| case | slope | xi0 | reference band [m] | developed waves [m] | outside the band by | first wave [m] | "
           "outside by |", "|---|---|---|---|---|---|---|---|"]
    for c in cases:
        out.append(f"| {c['case']} | 1:{1 / c['slope']:.0f} | {c['xi0']:.2f} | {c['lo']:.3f}-{c['hi']:.3f} | "
                   f"{c['developed_m']:.3f} | {_pct(c['developed_vs_band']) if c['developed_vs_band'] else 'inside'} | "
                   f"{c['first_m']:.3f} | {_pct(c['first_vs_band']) if c['first_vs_band'] else 'inside'} |")
    return out + [""]


# ----------------------------------------------------------------------------- the report
def _pct(x: float) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:+.1f} %"


def _num(x: float, fmt: str = ".4f") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def report_rows(results: list[dict]) -> list[dict]:
    """Every metric of every benchmark as one flat row (report.csv)."""
    rows = []
    for r in results:
        base = {"benchmark": r["benchmark"], "dp_m": r["dp"], "particles": r["particles"], "wall_time_s": round(r["wall_time_s"], 1)}
        if r["benchmark"] == "dambreak":
            rows.append({**base, "metric": "surge front RMS against Martin & Moyce, gate shift [a]", "where": "front",
                         "measured": "", "simulated": "", "error": r["front_rms_a"], "target": ""})  # a distance, no value
        elif r["benchmark"].startswith("composite_beach_"):
            rows.append({**base, "metric": "maximum run-up [m]", "where": "wall", "measured": r["measured_runup_m"],
                         "simulated": r["runup_m"], "error": r["runup_error"], "target": bm.TARGETS["runup"]})
            for g, m in r["gauges"].items():
                target_h = bm.TARGETS["peak_height"] if m["height_judged"] else ""
                target_t = bm.TARGETS["arrival_s"] if m["judged"] else ""
                rows.append({**base, "metric": "first-peak height [m]", "where": g, "measured": m["measured_peak_m"],
                             "simulated": m["peak_m"], "error": m["peak_error"], "target": target_h})
                rows.append({**base, "metric": "first-peak arrival [s]", "where": g, "measured": m["measured_arrival_s"],
                             "simulated": m["arrival_s"], "error": m["arrival_error_s"], "target": target_t})
                rows.append({**base, "metric": "NRMSE over the record", "where": g, "measured": "", "simulated": "",
                             "error": m["nrmse"], "target": ""})
        elif r["benchmark"] in PROPAGATION:
            at = f"{r['target_distance_d']:g} d"
            rows.append({**base, "metric": "crest height / initial [-]", "where": at, "measured": 1.0,
                         "simulated": 1.0 + r["crest_error"], "error": r["crest_error"], "target": PROPAGATION_TARGETS["crest"]})
            rows.append({**base, "metric": "crest height / initial, Keulegan's laminar damping [-]", "where": at,
                         "measured": 1.0 + r["keulegan_error"], "simulated": 1.0 + r["crest_error"],
                         "error": r["crest_error"] - r["keulegan_error"], "target": ""})
            rows.append({**base, "metric": "celerity [m/s]", "where": "gauges 5-40 d", "measured": r["celerity_theory_m_s"],
                         "simulated": r["celerity_m_s"], "error": r["celerity_error"], "target": PROPAGATION_TARGETS["celerity"]})
            if r.get("snapshots"):
                rows.append({**base, "metric": "energy change over the run [-]", "where": "tank", "measured": 0.0,
                             "simulated": r["energy_change"], "error": r["energy_change"], "target": ""})
        elif r["benchmark"] == "propagation_regular":
            for g in r["gauges"]:
                rows.append({**base, "metric": "developed wave height [m]", "where": g["name"], "measured": r["H_m"],
                             "simulated": g["height_m"], "error": g["height_error"], "target": ""})
        else:
            rows.append({**base, "metric": "maximum run-up R/d (measured)", "where": "beach",
                         "measured": r["measured_runup_over_d"], "simulated": r["runup_over_d"],
                         "error": r["runup_error"], "target": 0.05})
            rows.append({**base, "metric": "maximum run-up R/d (Synolakis' law)", "where": "beach",
                         "measured": r["law_runup_over_d"], "simulated": r["runup_over_d"],
                         "error": r["law_error"], "target": 0.05})
    return rows


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items() if not isinstance(v, np.ndarray)}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return _jsonable(obj.item())
    return obj


def write_report(folder: Path, results: list[dict], failed: dict | None = None, quick: bool = False,
                 paper_table: Path | None = None, resolutions: dict | None = None, command: str = "") -> Path:
    """report.md, report.json and report.csv in `folder`, with a plot per benchmark (`results`:
    each benchmark's finest run), the benchmarks run at several dp (`resolutions`: name -> runs,
    coarsest first) and with a `paper_table` the seven paper cases against their reference bands."""
    resolutions = resolutions or {}
    folder = Path(folder)
    paper = {f"{m}_{f:g}": paper_cases(paper_table, m, f) for m, f in PAPER_SETTINGS} if paper_table else {}
    rows = report_rows(results)
    with open(folder / "report.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["benchmark", "metric", "where", "measured", "simulated", "error", "target",
                                           "dp_m", "particles", "wall_time_s"])
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in row.items()})
    (folder / "report.json").write_text(json.dumps(_jsonable({"command": command, "quick": quick, "results": results,
                                                              "resolutions": resolutions, "paper_cases": paper,
                                                              "failed": failed or {}}), indent=2) + "\n")
    md = ["# tsph validate: laboratory benchmarks", "", f"Made by `{command}`." if command else "", "",
          f"Resolution: {'--quick (coarse)' if quick else 'the bundled cases’ defaults, unless a run says otherwise'}. "
          f"Bed friction: the composite beach and Synolakis run on column friction f = {bm.SMOOTH_BED_F:g}, the "
          "smooth bed's (tsph.analysis.benchmarks.SMOOTH_BED_F: Manning's n of glass and coated steel at the flumes' "
          "depth). "
          "Errors are simulated against measured; no measured record is shifted or scaled (tsph.analysis.benchmarks; the "
          "dam break's customary gate shift is given beside its unshifted error).", ""]
    for r in results:
        plot = plot_benchmark(folder, r)
        md += _section(r, plot)
        if r["benchmark"] in resolutions:
            md += _resolution_section(resolutions[r["benchmark"]])
    for n, why in (failed or {}).items():
        md += [f"## {n}: failed", "", why, ""]
    for m, f in PAPER_SETTINGS if paper_table else ():
        if paper[f"{m}_{f:g}"]:  # a setting the table holds runs of
            md += _paper_section(paper[f"{m}_{f:g}"], m, f, paper_table)
    (folder / "report.md").write_text("\n".join(md) + "\n")
    return folder / "report.md"


RESOLUTION_TARGET = 0.05  # the two finest of three resolutions agree on the wall run-up within this


def _resolution_section(runs: list[dict]) -> list[str]:
    """The benchmark's runs from coarsest to finest: the run-up and first peaks at each dp, and
    whether the two finest agree within RESOLUTION_TARGET."""
    if runs[0]["benchmark"] in PROPAGATES:
        return _propagation_runs(runs)
    key = "runup_m" if "runup_m" in runs[0] else None
    out = ["### The same benchmark at each resolution", "",
           "| dp [m] | particles | wall time [s] | maximum run-up [m] | error | mean absolute first-peak error G5-G10 (unclipped) |",
           "|---|---|---|---|---|---|"]
    for r in runs:
        peaks = [abs(g["peak_error"]) for g in r.get("gauges", {}).values() if g["height_judged"]]
        peak = f"{100 * float(np.mean(peaks)):.1f} %" if peaks else "n/a"
        out.append(f"| {r['dp']:.5g} | {r['particles']:,} | {r['wall_time_s']:.0f} | {_num(r.get(key), '.4f')} | "
                   f"{_pct(r.get('runup_error'))} | {peak} |")
    if key and len(runs) >= 2:
        a, b = runs[-2][key], runs[-1][key]
        change = b / a - 1.0
        out += ["", f"The two finest differ by {_pct(change)} on the wall run-up "
                f"(target within ±{100 * RESOLUTION_TARGET:.0f} %: {'met' if abs(change) <= RESOLUTION_TARGET else 'missed'})."]
    return out + [""]


def _propagation_runs(runs: list[dict]) -> list[str]:
    """The propagation benchmark's runs side by side: the solitary wave's crest after 40 d and
    celerity, or the regular wave's height at the last gauge and its change from the first."""
    solitary = runs[0]["benchmark"] in PROPAGATION
    out = ["### The same wave at each resolution and numerics", "",
           "| d/dp | H/dp | h/dp | precision | shifting | particles | wall time [s] | " +
           ("crest after 40 d | celerity |" if solitary else "height at the last gauge, against H | first to last gauge |"),
           "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        errors = (r["crest_error"], r["celerity_error"]) if solitary else (r["height_error"], r["decay"])
        out.append(f"| {r['d_over_dp']:.3g} | {r['H_over_dp']:.3g} | {r['h_over_dp']:g} | {r['precision']} | "
                   f"{r['shifting']} | {r['particles']:,} | {r['wall_time_s']:.0f} | {_pct(errors[0])} | {_pct(errors[1])} |")
    return out + [""]


def _run_line(r: dict) -> str:
    return (f"dp = {r['dp']:.5g} m, {r['particles']:,} particles, {r['steps']:,} steps to t = {r['end_time_s']:g} s, "
            f"{r['wall_time_s']:.0f} s wall ({r['run_dir']})")


def _section(r: dict, plot: str | None) -> list[str]:
    name = r["benchmark"]
    out = [f"## {BENCHMARKS[name].what}", "", _run_line(r), ""]
    if name == "dambreak":
        out += ["| metric | value |", "|---|---|",
                f"| surge front RMS, with the gate shift [column widths a] | {_num(r['front_rms_a'], '.3f')} "
                f"({r['front_points']} data points) |",
                f"| surge front RMS, no shift [a] | {_num(r['front_rms_no_shift_a'], '.3f')} |", ""]
    elif name.startswith("composite_beach_"):
        t = r["targets"]
        out += [f"Maximum run-up on the wall: **{_num(100 * r['runup_m'], '.2f')} cm** against "
                f"{100 * r['measured_runup_m']:.2f} cm measured: **{_pct(r['runup_error'])}** "
                f"(target ±{100 * bm.TARGETS['runup']:.0f} %: {'met' if t['runup'] else 'missed'}), "
                f"at {r['runup_time_s']:.2f} s.", "",
                ("Forced at gauge 4 by its measured record, u = η √(g / (d + η)) read where the paddle's face has "
                 "moved to (NTHMP benchmark 5's prescription; tsph.wavemaker.gauge_motion), absorbing after the pulse; "
                 "G4 is the forcing, not a comparison. " if r.get("forcing") == "gauge" else
                 "The whole flume from the paddle, which follows its measured trajectory. ") +
                f"Gauges on the laboratory clock (run t = 0 at {r['clock_start_s']:g} s); first peak within "
                f"±{100 * bm.TARGETS['peak_height']:.0f} % in height at {t['peak_heights']} and within "
                f"±{bm.TARGETS['arrival_s']:g} s in arrival at {t['arrivals']} of G5-G10.", "",
                "| gauge | measured peak [cm] | simulated [cm] | height error | measured arrival [s] | "
                "arrival error [s] | NRMSE |", "|---|---|---|---|---|---|---|"]
        for g, m in r["gauges"].items():
            note = "" if m["judged"] else " (incident)"
            note += f" (clipped at {100 * m['clipped_m']:.2f} cm: a lower bound, no height judged)" if m["clipped_m"] else ""
            out.append(f"| {g}{note} | {_num(100 * m['measured_peak_m'], '.2f')} | "
                       f"{_num(100 * m['peak_m'], '.2f')} | {_pct(m['peak_error'])} | {_num(m['measured_arrival_s'], '.2f')} | "
                       f"{_num(m['arrival_error_s'], '+.2f')} | {_num(m['nrmse'], '.3f')} |")
        g4 = r["gauges"].get("G4")
        if not t["all"] and g4 and math.isfinite(g4["peak_error"]) and abs(g4["peak_error"]) > bm.TARGETS["peak_height"]:
            out += ["", f"Targets missed. The incident gauge G4, before the beach, already reads the first peak "
                    f"{_pct(g4['peak_error'])} from the measured ({100 * g4['peak_m']:.2f} against "
                    f"{100 * g4['measured_peak_m']:.2f} cm): the wave has lost that much over the flat bed, which "
                    "is the resolution's (docs/validation.md, laboratory benchmarks), and breaking and run-up follow "
                    "the smaller wave."]
        window = next((m["window_s"] for m in r["gauges"].values() if m["window_s"]), None)
        if window:
            out += ["", f"NRMSE: RMS of simulated minus measured over {window[0]:.2f}-{window[1]:.2f} s, over the "
                    "measured record's range."]
        out.append("")
    elif name in PROPAGATION:
        out += _propagation_section(r)
    elif name == "propagation_regular":
        out += [f"H/dp = {r['H_over_dp']:.3g}, d/dp = {r['d_over_dp']:.3g}, h/dp = {r['h_over_dp']:g}, {r['precision']}. "
                f"The developed waves' mean height at each gauge (each whole period's highest minus lowest reading, between the developed wave's "
                f"arrival and the beach's reflection), against the {r['H_m']:g} m the paddle is driven for; from the "
                f"first gauge to the last it changes {_pct(r['decay'])}.", "",
                "| gauge | wavelengths out | window [s] | height [m] | error |", "|---|---|---|---|---|",
                *(f"| {g['name']} | {g['wavelengths']:.2f} | {g['window_s'][0]:.0f}-{g['window_s'][1]:.0f} | "
                  f"{_num(g['height_m'], '.3f')} | {_pct(g['height_error'])} |" for g in r["gauges"]), ""]
    else:
        out += ["| | R/d | error |", "|---|---|---|",
                f"| simulated | {_num(r['runup_over_d'], '.4f')} | |",
                f"| measured (Synolakis 1987) | {_num(r['measured_runup_over_d'], '.4f')} | {_pct(r['runup_error'])} |",
                f"| analytical law | {_num(r['law_runup_over_d'], '.4f')} | {_pct(r['law_error'])} |", "",
                f"The wave: {r.get('wave_from', 'initial wave')}, the profiles' t = 0 at the run's "
                f"{r.get('profiles_t0_s', 0.0):.3g} s. H/dp = {r['H_over_dp']:.2f}: the benchmark's 5 % needs H/dp of "
                "several (d/dp 150-270).", ""]
        if r["profiles"]:
            out += ["| t/T | surface RMS error over x/d = 0-20 [H] |", "|---|---|",
                    *(f"| {p['t_over_T']:g} | {p['rms_over_H']:.3f} |" for p in r["profiles"]), ""]
    if plot:
        out += [f"![{name}]({plot})", ""]
    return out


def _propagation_section(r: dict) -> list[str]:
    ok = abs(r["crest_error"]) <= PROPAGATION_TARGETS["crest"]
    out = [f"H/d = {r['H_over_d']:g}, H/dp = {r['H_over_dp']:.3g}, d/dp = {r['d_over_dp']:.3g}, h/dp = {r['h_over_dp']:g}, "
           f"{r['precision']}. After {r['target_distance_d']:g} d the crest is **{_pct(r['crest_error'])}** from its initial "
           f"height (target ±{100 * PROPAGATION_TARGETS['crest']:.0f} %: {'met' if ok else 'missed'}; a laboratory's wave "
           f"loses {_pct(r['keulegan_error'])} by Keulegan's laminar damping at this depth). Celerity "
           f"{_num(r['celerity_m_s'], '.4f')} m/s against {r['celerity_theory_m_s']:.4f} m/s: {_pct(r['celerity_error'])} "
           f"(target ±{100 * PROPAGATION_TARGETS['celerity']:.0f} %).", "",
           "| gauge | distance [d] | crest / H | Keulegan | half-height duration [s] |", "|---|---|---|---|---|"]
    for g in r["gauges"]:
        out.append(f"| {g['name']} | {g['distance_d']:g} | {g['crest_over_H']:.3f} | {g['keulegan_over_H']:.3f} | "
                   f"{_num(g['half_height_s'], '.3f')} |")
    out += ["", f"The steady wave's half-height duration: {r['half_height_theory_s']:.3f} s."]
    if r.get("snapshots"):
        out += ["", f"Laid at t = 0: volume {_pct(r['volume_laid_vs_theory'])} and energy {_pct(r['energy_laid_vs_theory'])} "
                f"from the theory's (the lattice rounds the surface to whole nodes); over the run the volume read from "
                f"the surface changes {_pct(r['volume_change'])} (each column's top particle, read to a fraction of dp "
                f"in water the wave has stirred: a volume uncertain by about 10 %) and the energy "
                f"{_pct(r['energy_change'])}."]
    return out + [""]


def plot_benchmark(folder: Path, r: dict) -> str | None:
    """The benchmark's picture in `folder`: simulated against measured records."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    name = r["benchmark"]
    if name == "dambreak":
        src = Path(r["run_dir"]) / "front.png"
        if not src.is_file():
            return None
        (folder / "dambreak_front.png").write_bytes(src.read_bytes())  # the report's folder holds its pictures
        return "dambreak_front.png"
    if name == "propagation_regular":
        fig, axes = plt.subplots(len(r["gauges"]), 1, figsize=(9, 1.6 * len(r["gauges"])), sharex=True, squeeze=False)
        for ax, g in zip(axes[:, 0], r["gauges"]):
            ax.plot(g["t"], g["eta"], color="tab:red", lw=1.0)
            ax.axvspan(*g["window_s"], color="0.9")
            ax.axhline(r["H_m"] / 2, color="k", ls=":", lw=0.8)
            ax.axhline(-r["H_m"] / 2, color="k", ls=":", lw=0.8)
            ax.set_ylabel(f"{g['name']}\nη [m]")
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("t [s] (grey: the waves measured; dotted: ±H/2 of the target)")
        fig.suptitle(f"{BENCHMARKS[name].what}: d/dp = {r['d_over_dp']:.3g}, h/dp = {r['h_over_dp']:g}", fontsize=9)
    elif name in PROPAGATION:
        fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 6))
        dist = [g["distance_d"] for g in r["gauges"]]
        ax.plot(dist, [g["crest_over_H"] for g in r["gauges"]], "o-", color="tab:red", label="tsph")
        ax.plot(dist, [g["keulegan_over_H"] for g in r["gauges"]], "k--", label="Keulegan (1948), laminar bed")
        ax.axhspan(1 - PROPAGATION_TARGETS["crest"], 1 + PROPAGATION_TARGETS["crest"], color="0.9", label="target ±5 %")
        ax.set_xlabel("distance travelled [d]")
        ax.set_ylabel("crest / initial height")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        for g in r["gauges"]:
            bx.plot(g["t"], g["eta"] / r["H_m"], lw=1.0)
        bx.set_xlabel("t [s]")
        bx.set_ylabel("η / H at the gauges")
        bx.grid(alpha=0.3)
        fig.suptitle(f"{BENCHMARKS[name].what}: d/dp = {r['d_over_dp']:.3g}, h/dp = {r['h_over_dp']:g}", fontsize=10)
    elif name.startswith("composite_beach_"):
        measured = bm.composite_gauges(r["which"])
        gauges = list(r["gauges"].items())
        fig, axes = plt.subplots(len(gauges) + 1, 1, figsize=(9, 1.6 * (len(gauges) + 1)), sharex=True)
        for ax, (g, m) in zip(axes, gauges):
            t_lab, eta_lab = measured[g]
            ax.plot(t_lab, 100 * eta_lab, color="k", lw=1.0, label="measured")
            ax.plot(m["t"], 100 * m["eta"], color="tab:red", lw=1.0, label="tsph")
            ax.set_ylabel(f"{g}\nη [cm]")
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper left", fontsize=8)
        ax = axes[-1]
        ax.plot(r["runup_t"], 100 * r["runup"], color="tab:red", lw=1.0, label="tsph: run-up on the wall")
        ax.axhline(100 * r["measured_runup_m"], color="k", ls="--", lw=1.0, label="measured maximum")
        ax.set_ylabel("run-up\n[cm]")
        ax.set_xlabel("t on the laboratory clock [s]")
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
        ax.set_xlim(265, max(r["runup_t"][-1], 266))
        fig.suptitle(f"{BENCHMARKS[name].what}: dp = {r['dp']:.4g} m", fontsize=10)
    else:
        depth = r["runup_over_d"] and r["runup_m"] / r["runup_over_d"]
        profiles = r["profiles"]
        fig, axes = plt.subplots(len(profiles) + 1, 1, figsize=(8, 2.0 * (len(profiles) + 1)))
        for pax, p in zip(axes[:-1], profiles):
            pax.plot(p["measured_x_over_d"], p["measured_eta_over_d"], "k.", ms=3, label="measured")
            pax.plot(p["x_over_d"], p["eta_over_d"], color="tab:red", lw=1.0, label="tsph")
            pax.set_ylabel(f"t/T = {p['t_over_T']:g}\nη/d")
            pax.set_xlim(-2, 20)
            pax.grid(alpha=0.3)
        if profiles:
            axes[0].legend(fontsize=8)
            axes[-2].set_xlabel("x/d from the still shoreline (offshore positive)")
        ax = axes[-1]
        ax.plot(r["runup_t"], r["runup"] / depth, color="tab:red", lw=1.0, label="tsph: run-up")
        ax.axhline(r["measured_runup_over_d"], color="k", ls="--", lw=1.0, label="measured maximum")
        ax.axhline(r["law_runup_over_d"], color="k", ls=":", lw=1.0, label="Synolakis' law")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("R / d")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = folder / f"{name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name

"""`tsph sweep`: one case field over several values, for one or more cases, in parallel worker
processes (each initialises its own Taichi runtime), collected into one CSV table.

    tsph sweep runup_case1 runup_case2 --param friction.f --values 0,0.05,0.1,0.2 \
        --set friction.method=smoothed
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import socket
from contextlib import closing, contextmanager
from datetime import datetime
from pathlib import Path

from ..case.sections import case_from_dict, case_to_dict, load_case
from ..errors import CaseError
from ..folders import free_folder, new_folder
from ..result import FrontError, RunResult, Validation
from .dispatch import ChildDied, run_jobs, scheduler_client

RESULT_COLUMNS = ("R", "R_over_H", "H0", "xi0", "R_hunt", "R_nonbreaking", "R_spm", "error_hunt", "error_spm",
                  "reference", "error_reference", "mean_level_toe", "R_above_mean_level",
                  "error_reference_above_mean_level")
COLUMNS = ("case", "param", "value", "reused", "status", "particles", "steps", "wall_time_s", "particle_steps_per_s",
           *RESULT_COLUMNS, "front_rms_no_shift", "front_rms_gate_shift", "run_dir", "error", "plot_errors", "attempts")


def _run_one(job: dict) -> dict:
    """Worker: one simulation; returns its table row (never raises).  The run writes into
    <sweep>/.partial/<name>/ and its folder moves to <sweep>/<name>/ when it has ended (finished
    or failed), so a sweep folder holds whole runs only.  A retry (its worker was lost) resumes
    from the staged checkpoint where one exists, and takes the run as done when an earlier try
    had already moved it."""
    from ..output.plots import plot_run
    from ..simulation import Simulation

    row = {"case": job["case"], "param": job["param"], "value": job["value"]}
    final = Path(job["out_dir"])
    stage = final.parent / PARTIAL / final.name
    if (final / "summary.json").is_file():
        return {**row, **summary_row(RunResult.from_dict(json.loads((final / "summary.json").read_text())),
                                     Path(job["run_dir"])), "attempts": _attempts(stage)}
    stage.parent.mkdir(exist_ok=True)
    with _held(stage.with_name(stage.name + ".lock")):  # a lost worker's child may still be stopping
        attempts = _attempts(stage, start=True)
        try:
            sim = None
            if (stage / Simulation.CHECKPOINT).is_file():
                try:
                    sim = Simulation.resume(stage, arch=job["arch"], threads=job["threads"], render=job["render"])
                except CaseError:  # a checkpoint this run cannot continue from: start again
                    sim = None
            if sim is None:
                shutil.rmtree(stage, ignore_errors=True)
                sim = Simulation(load_case(job["case"], job["overrides"]), arch=job["arch"], threads=job["threads"],
                                 out_dir=stage, render=job["render"], checkpoint_every=job.get("checkpoint_every"))
            s = sim.run(progress=True)  # lines on stderr: the sweep prints them as they come
            _, plot_errors = plot_run(sim.case, sim.probes, s, sim.out_dir)  # a failing plot costs the row nothing
        except Exception as err:  # a bad value must not take the other runs down
            lines = [ln for ln in str(err).splitlines() if ln.strip()]
            if not stage.exists():  # nothing staged: nothing to continue
                _unmark(stage)
            return {**row, "status": "error", "error": f"{type(err).__name__}: {lines[-1] if lines else ''}",
                    "attempts": attempts}
        if s.status != "interrupted":  # stopped runs stay staged, to be continued
            s.out_dir = str(final)
            (stage / "summary.json").write_text(json.dumps(s.to_dict(), indent=2) + "\n")
            os.replace(stage, final)
            _unmark(stage)
    return {**row, **summary_row(s, Path(job["run_dir"])), "plot_errors": "; ".join(plot_errors),
            "attempts": attempts}


PARTIAL = ".partial"  # a sweep's runs in progress (see _run_one)


def _attempts(stage: Path, start: bool = False) -> int:
    """How many times the run staged at `stage` was started (with `start`: once more, now)."""
    log = stage.with_name(stage.name + ".starts")
    if start:
        with open(log, "a") as fh:
            fh.write(f"{datetime.now().isoformat(timespec='seconds')} {socket.gethostname()} pid {os.getpid()}\n")
    try:
        return max(1, len(log.read_text().splitlines()))
    except OSError:
        return 1


def _unmark(stage: Path) -> None:
    """The staged run's lock and start log go (it has moved, or nothing was staged)."""
    for extra in (".lock", ".starts"):
        stage.with_name(stage.name + extra).unlink(missing_ok=True)


@contextmanager
def _held(lock: Path):
    """An exclusive lock on the file `lock` for as long as this process holds it (released when
    the process dies); a no-op where fcntl does not exist."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        yield


def run_name(case: str, param: str, value: str) -> str:
    """The folder name of a sweep's run of `case` with `param` = `value`."""
    return f"{Path(case).stem}_{param}={value}"


def summary_row(s: RunResult, run_dir: Path) -> dict:
    """A finished run's table columns from its result (summary.json)."""
    return {"status": s.status, "particles": s.particles.total, "steps": s.steps,
            "wall_time_s": round(s.wall_time_s, 2), "particle_steps_per_s": s.particle_steps_per_s,
            "run_dir": str(run_dir), "error": s.error or "", **validation_columns(s.validation)}


def validation_columns(validation: Validation) -> dict:
    """A run's table columns from its validation (tsph.analysis.validation.validate)."""
    out = {}
    runup = validation.first_runup
    if runup and runup.R is not None:
        out.update({k: getattr(runup, k) for k in RESULT_COLUMNS})  # a solitary wave has no references
    front = validation.front_error
    if isinstance(front, FrontError):
        out.update(front_rms_no_shift=front.no_shift.rms_Z, front_rms_gate_shift=front.gate_shift.rms_Z)
    return out


def fingerprint(case) -> str:
    """What a case computes, as text: its fields without the names, the animation settings,
    and with each wall's friction written as what it does (a method with f = 0, or f with
    method none, is no friction).  Equal fingerprints give identical runs."""
    d = case_to_dict(case)
    for key in ("name", "description", "render"):
        d.pop(key, None)
    d.pop("friction", None)
    for wall, raw in zip(case.geometry.walls, d["geometry"]["walls"]):
        method, f = case.wall_friction(wall)
        raw["friction"] = ["none", 0.0] if method == "none" or f == 0 else [method, f]
    return json.dumps(d, sort_keys=True)


def finished_runs(folders: list[Path]) -> dict[str, dict]:
    """Fingerprint -> table row of every successful run in earlier sweep folders, read from each
    run folder's case.json and summary.json (so the finished runs of an interrupted sweep, which
    never wrote its sweep.json, count too; a moved or renamed folder is found where it is now)."""
    found = {}
    for folder in folders:
        runs = sorted(p.parent for p in Path(folder).glob("*/summary.json"))
        if not runs:
            raise CaseError(f"--reuse {folder}: no finished runs in it (no <run>/summary.json)")
        for run in runs:
            try:
                summary = RunResult.from_dict(json.loads((run / "summary.json").read_text()))
                case = case_from_dict(json.loads((run / "case.json").read_text()))
            except (OSError, ValueError, TypeError):  # unreadable, or a case this version no longer accepts
                continue
            if summary.status == "ok":
                found[fingerprint(case)] = summary_row(summary, run)
    return found


def run_sweep(cases: list[str], param: str, values: list[str], overrides: tuple[str, ...] = (),
              workers: int | None = None, arch: str = "cpu", out_root: Path = Path("renders") / "sweep",
              render: bool = False, reuse: list[Path] = (),
              report=lambda line: print(line, flush=True), out: Path | None = None,
              threads: int | None = None, scheduler: str | None = None,
              checkpoint_every: float | None = None) -> Path:
    """Run every (case, value); returns the folder holding sweep.csv and each run's outputs.
    A (case, value) that an earlier sweep in `reuse` already ran identically is taken from it.
    `report` gets a line at the start and one as each run finishes.  `out`: the sweep's folder
    (new or empty; default a stamped one under out_root); `threads`: CPU threads per run
    (default the cores shared out among the workers; 1 on a scheduler).  `scheduler`: a Dask
    address (default $TSPH_SCHEDULER; none: `workers` local processes); the folder must then be
    one the workers can write (a shared file system).  `checkpoint_every` [simulated s]: each run
    checkpoints that often, so that a run whose worker is lost continues where it was.
    Ctrl-C (or any exception) stops the runs in flight, writes the tables of what finished and
    raises again."""
    prints = {}
    for name in cases:  # validate every combination before starting anything
        for value in values:
            prints[(name, value)] = fingerprint(load_case(name, [*overrides, f"{param}={value}"]))
    if checkpoint_every is not None and not checkpoint_every > 0:
        raise CaseError(f"--checkpoint-every {checkpoint_every:g}: must be > 0 (simulated seconds)")
    done = finished_runs(list(reuse))
    with scheduler_client(scheduler) as client:
        cores = os.cpu_count() or 1
        workers = max(1, min(workers or cores, len(cases) * len(values)))
        if arch == "cpu":
            threads = threads or (1 if client else max(1, cores // workers))
        else:
            threads = None
        folder = free_folder(out, given=True) if out else new_folder(out_root)
        names = {(c, v): run_name(c, param, v) for c in cases for v in values}
        jobs = [{"case": c, "param": param, "value": v, "overrides": [*overrides, f"{param}={v}"], "arch": arch,
                 "threads": threads, "render": render, "run_dir": str(folder / names[(c, v)]),
                 "out_dir": str((folder / names[(c, v)]).resolve()), "checkpoint_every": checkpoint_every}
                for c in cases for v in values if prints[(c, v)] not in done]
        total = len(cases) * len(values)
        address = client.scheduler.address if client else ""
        where = f"the Dask scheduler {address}" if client else f"{workers} worker(s)"
        report(f"tsph: sweep {folder}: {len(jobs)} of {total} runs to make on {where}"
               + (f", {total - len(jobs)} reused" if len(jobs) < total else ""))
        fresh = {}
        try:
            with closing(run_jobs(f"{__name__}:_run_one", jobs, workers=workers, client=client,
                                  names=[names[(j["case"], j["value"])] for j in jobs])) as runs:
                for i, row in runs:  # (leaving the block early stops the runs in flight)
                    if isinstance(row, ChildDied):  # its process was killed or crashed: that run's error row
                        row = {k: jobs[i][k] for k in ("case", "param", "value")} | {"status": "error", "error": str(row)}
                    fresh[(row["case"], row["value"])] = row
                    got = f", R = {row['R']:.3f} m" if isinstance(row.get("R"), float) else ""
                    took = f", {row['wall_time_s']:.0f} s" if "wall_time_s" in row else ""
                    again = f", try {row['attempts']}" if row.get("attempts", 1) > 1 else ""
                    report(f"tsph: sweep {len(fresh)}/{len(jobs)} done: {Path(row['case']).stem} {param}={row['value']}: "
                           f"{row['status']}{got}{took}{again}{' (' + row['error'] + ')' if row.get('error') else ''}")
        finally:  # also on Ctrl-C: the table of what finished (a --reuse of this folder takes those)
            rows = []
            for c in cases:
                for v in values:
                    old = done.get(prints[(c, v)])
                    new = fresh.get((c, v)) or {"case": c, "param": param, "value": v, "status": "stopped"}
                    rows.append({**old, "case": c, "param": param, "value": v, "reused": "yes"} if old else
                                {**new, "reused": ""})
            write_tables(folder, rows, {"param": param, "values": values, "overrides": list(overrides),
                                        "workers": workers, "threads_per_worker": threads, "scheduler": address})
            try:
                (folder / PARTIAL).rmdir()  # nothing staged is left
            except OSError:
                pass
    return folder


def write_tables(folder: Path, rows: list[dict], info: dict) -> None:
    """sweep.csv, runup_table.csv (when run-up was measured), the plots and sweep.json."""
    with open(folder / "sweep.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k, "")) for k in COLUMNS})
    table = runup_table(rows)
    if table:
        with open(folder / "runup_table.csv", "w", newline="") as fh:
            csv.writer(fh).writerows(table)
    from .plots import plot_runup_table, plot_sweep

    measured = finished_runup(rows)
    plots = [p for p in (plot_sweep(measured, info["param"], folder / "sweep.png"),
                         plot_runup_table(measured, folder / "runup_table.png")) if p]
    (folder / "sweep.json").write_text(json.dumps({**info, "plots": plots, "runs": rows}, indent=2) + "\n")


def reanalyse_sweep(folder: Path, overrides: tuple[str, ...] = (), out: Path | None = None) -> Path:
    """Every run of a sweep measured again on its snapshots (tsph.observe.snapshots.reanalyse), and the
    sweep's tables and plots rebuilt from them, into `out` (default folder/reanalysis/, or
    reanalysis-2/, ... after an earlier one)."""
    from ..analysis.reanalysis import reanalyse
    from ..observe.snapshots import snapshot_files

    folder = Path(folder)
    try:
        info = json.loads((folder / "sweep.json").read_text())
    except (OSError, ValueError) as err:
        raise CaseError(f"reanalyse {folder}: not a sweep folder ({err})") from None
    out = free_folder(Path(out), given=True) if out else free_folder(folder / "reanalysis")  # never over an earlier one
    rows = []
    for row in info["runs"]:
        # where the run is: as recorded (a run reused from another sweep lives there), else in
        # this folder under its recorded name (the sweep folder was moved or renamed)
        recorded = Path(row.get("run_dir") or "-")
        run_dir = recorded if recorded.is_dir() else folder / recorded.name
        row = {k: v for k, v in row.items() if k not in RESULT_COLUMNS}
        if row.get("status") == "ok" and snapshot_files(run_dir):
            again = out / run_name(row["case"], row["param"], row["value"])
            s = reanalyse(run_dir, overrides, again)
            row.update(validation_columns(s.validation), run_dir=str(again))
        else:
            row["error"] = row.get("error") or "no snapshots to measure again"
        rows.append(row)
    write_tables(out, rows, {**{k: v for k, v in info.items() if k not in ("plots", "runs")},
                             "reanalysed_from": str(folder), "reanalysis_overrides": list(overrides)})
    return out


def _fmt(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return value


def fit_stats(computed, reference) -> dict:
    """R^2 (squared Pearson correlation of computed vs reference, as in the paper's scatter
    plots) and RMSE of computed - reference."""
    import numpy as np

    c, r = np.asarray(computed, float), np.asarray(reference, float)
    ok = np.isfinite(c) & np.isfinite(r)
    if ok.sum() < 2:
        return {"r2": float("nan"), "rmse": float("nan"), "n": int(ok.sum())}
    corr = np.corrcoef(c[ok], r[ok])[0, 1]
    return {"r2": float(corr**2), "rmse": float(np.sqrt(np.mean((c[ok] - r[ok]) ** 2))), "n": int(ok.sum())}


def finished_runup(rows: list[dict]) -> list[dict]:
    """The sweep rows that measured a run-up and finished (a stopped run's R is partial)."""
    return [r for r in rows if r.get("R") not in (None, "") and r.get("status", "ok") == "ok"]


def runup_table(rows: list[dict]) -> list[list]:
    """Cases down, swept values across: R and its errors vs Hunt and SPM, then R^2 and RMSE
    per value against each reference.  Only runs that finished count (a stopped run's R comes
    from the waves before it stopped).  Empty when no run measured a run-up."""
    measured = [r for r in rows if r.get("R") not in (None, "")]
    rows = finished_runup(measured)
    if not rows:
        return []
    values = list(dict.fromkeys(r["value"] for r in measured))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    by = {(r["case"], r["value"]): r for r in rows}
    param = rows[0]["param"]
    head = ["case", "R_hunt", "R_spm"] + [f"{col} ({param}={v})" for v in values for col in ("R", "err_hunt", "err_spm")]
    table = [head]
    for c in cases:
        ref = next(by[(c, v)] for v in values if (c, v) in by)
        line = [c, _fmt(ref["R_hunt"]), _fmt(ref["R_spm"])]
        for v in values:
            r = by.get((c, v), {})
            line += [_fmt(r.get("R", "")), _fmt(r.get("error_hunt", "")), _fmt(r.get("error_spm", ""))]
        table.append(line)
    for ref_name in ("R_hunt", "R_spm"):
        for stat in ("r2", "rmse"):
            line = [f"{stat} vs {ref_name[2:]}", "", ""]
            for v in values:
                got = [(by[(c, v)]["R"], by[(c, v)][ref_name]) for c in cases if (c, v) in by]
                s = fit_stats([g[0] for g in got], [g[1] for g in got])
                line += [_fmt(s[stat]), "", ""]
            table.append(line)
    return table

"""`tsph study PLAN.toml`: a study as a file - which runs, of which cases, with which overrides -
instead of a job-queue script.  Each `[[sweep]]` block is one `tsph sweep` (tsph.studies.sweep):
its cases, one field over its values, the block's fixed overrides and, per case, overrides of its
own (a first wave's end time, say).  The runs go into OUT/<block>/ (per case OUT/<block>/<case>/
where a case has its own overrides), each with its sweep.csv; `--reuse` an earlier study folder
and the runs it already made identically are taken from it, so a study stopped or extended is
re-made by running its plan again.

    description = "the paper's stepped friction on each case's first wave"

    [[sweep]]
    name = "first_wave_stepped"
    cases = ["runup_case1", "runup_case2"]
    param = "friction.f"
    values = [0.075, 0.1]
    set = ["friction.method=stepped"]
    [sweep.per_case]
    runup_case1 = ["end_time=16.5"]
    runup_case2 = ["end_time=20.5"]
"""
from __future__ import annotations

import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from ..case.sections import load_case
from ..errors import CaseError
from ..folders import free_folder, new_folder
from ..case.schema import tomllib

BLOCK_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")  # a folder name on every file system
BLOCK_KEYS = {"name", "cases", "param", "values", "set", "per_case"}


@dataclass(frozen=True)
class SweepBlock:
    name: str
    cases: tuple[str, ...]
    param: str
    values: tuple[str, ...]
    overrides: tuple[str, ...] = ()
    per_case: dict = field(default_factory=dict)  # case -> its own overrides


@dataclass(frozen=True)
class Plan:
    description: str
    sweeps: tuple[SweepBlock, ...]


def _strings(where: str, value, allow_empty: bool = True) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, (str, int, float)) and not isinstance(v, bool) for v in value):
        raise CaseError(f"{where}: must be a list of strings or numbers")
    if not value and not allow_empty:
        raise CaseError(f"{where}: give at least one")
    return tuple(str(v) for v in value)


def read_plan(path: Path) -> Plan:
    """The plan in `path`, every block and case checked (one line naming the field) before
    anything runs."""
    try:
        raw = tomllib.loads(Path(path).read_text())
    except OSError as err:
        raise CaseError(f"{path}: cannot be read ({err.strerror or err})") from None
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path}: not valid TOML ({err})") from None
    unknown = set(raw) - {"description", "sweep"}
    if unknown:
        raise CaseError(f"{path}: unknown key {sorted(unknown)[0]!r} (a plan has description and [[sweep]] blocks)")
    blocks = raw.get("sweep")
    if not isinstance(blocks, list) or not blocks:
        raise CaseError(f"{path}: sweep: give at least one [[sweep]] block")
    sweeps, names = [], set()
    for k, block in enumerate(blocks):
        where = f"{path}: sweep[{k}]"
        unknown = set(block) - BLOCK_KEYS
        if unknown:
            raise CaseError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(sorted(BLOCK_KEYS))})")
        for key in ("name", "cases", "param", "values"):
            if key not in block:
                raise CaseError(f"{where}: {key} is missing")
        name = block["name"]
        if not isinstance(name, str) or not BLOCK_NAME.match(name) or name in names:
            raise CaseError(f"{where}.name = {name!r}: must be a new name of letters, digits, '_', '-' or '.'")
        names.add(name)
        if not isinstance(block["param"], str):
            raise CaseError(f"{where}.param: must be a case field's dotted name, e.g. friction.f")
        cases = _strings(f"{where}.cases", block["cases"], allow_empty=False)
        per_case = block.get("per_case", {})
        if not isinstance(per_case, dict) or set(per_case) - set(cases):
            raise CaseError(f"{where}.per_case: must name cases of the block's cases ({', '.join(cases)})")
        sweep = SweepBlock(name, cases, block["param"], _strings(f"{where}.values", block["values"], allow_empty=False),
                           _strings(f"{where}.set", block.get("set", [])),
                           {c: _strings(f"{where}.per_case.{c}", v) for c, v in per_case.items()})
        for case in sweep.cases:  # every run of the block loads
            for value in sweep.values:
                try:
                    load_case(case, [*sweep.overrides, *sweep.per_case.get(case, ()), f"{sweep.param}={value}"])
                except CaseError as err:
                    raise CaseError(f"{where}: {case} with {sweep.param}={value}: {err}") from None
        sweeps.append(sweep)
    description = raw.get("description", "")
    return Plan(description if isinstance(description, str) else str(description), tuple(sweeps))


def run_plan(path: Path, out: Path | None = None, reuse: list[Path] = (), only: list[str] = (),
             workers: int | None = None, threads: int | None = None, arch: str = "cpu",
             scheduler: str | None = None, report=lambda line: print(line, flush=True)) -> Path:
    """Run the plan's sweeps (those named in `only`, else all) into `out` (new or empty; default
    renders/study/<plan name>-<stamp>/); returns the folder, which holds a copy of the plan."""
    from .sweep import run_sweep

    plan = read_plan(path)
    unknown = [n for n in only if n not in {s.name for s in plan.sweeps}]
    if unknown:
        raise CaseError(f"--only {unknown[0]}: no such sweep in {path} ({', '.join(s.name for s in plan.sweeps)})")
    folder = free_folder(out, given=True) if out else new_folder(Path("renders") / "study", Path(path).stem + "-")
    shutil.copyfile(path, folder / "plan.toml")
    report(f"tsph: study {path}: {plan.description}".rstrip(": "))
    for sweep in plan.sweeps:
        if only and sweep.name not in only:
            continue
        groups = [(case,) for case in sweep.cases] if sweep.per_case else [sweep.cases]
        for cases in groups:
            own = sweep.per_case.get(cases[0], ()) if sweep.per_case else ()
            sub = Path(sweep.name) / (Path(cases[0]).stem if sweep.per_case else "")
            run_sweep(list(cases), sweep.param, list(sweep.values), (*sweep.overrides, *own), workers, arch,
                      reuse=[r / sub for r in reuse if (r / sub).is_dir()], out=folder / sub, threads=threads,
                      scheduler=scheduler, report=report)
    return folder

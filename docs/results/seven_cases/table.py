"""The seven run-up cases with no friction, stepped, smoothed and column friction: one row per run.

    tsph study docs/results/seven_cases/short_beds.toml --workers 2 --threads 1 --out renders/i18t
    tsph study docs/results/seven_cases/column.toml --workers 2 --threads 1 --out renders/i18c
    python docs/results/seven_cases/table.py renders/i18t/*/* renders/i18c/*/* > docs/results/seven_cases/table.csv
    python docs/results/seven_cases/table.py --plot docs/results/seven_cases/table.png renders/i18c/*/*
    python docs/results/seven_cases/table.py --sweep docs/results/seven_cases/sweep.png renders/i18c/*/runup_case[12]_*
    python docs/results/absorption/collect.py renders/i18t/*/* > docs/results/seven_cases/waves.csv

Columns: the incident and reflected heights and K_r of the gauge array (Mansard & Funke), the
run-up R of the `edge` gauge (5 % H) per developed wave and their mean, the `top_particle`
gauge's mean beside it, the valid reference on the measured incident height, the error against
it, particles and wall time; then the flat bed's length (the beach toe's x), the array's
conditioning D (Mansard & Funke: 4.5 at best), the mean level at the array's gauge nearest the
beach over the developed waves, R measured from it and its error against the same reference,
the valid reference on the target height with R's error against it, and the ramp wave's error
against that same reference (the first wave, on a dry beach and free of reflections, whose
height at the gauges is the target's), and that first full wave's height at the gauge two depths
from the paddle (H_first_2d).  A run still going
(no summary.json) is left out.  The long-bed runs (the study plan long_beds.toml):
    python docs/results/seven_cases/table.py renders/i18L/*/*/* > docs/results/seven_cases/table_long.csv
`--markdown` prints the runs as the docs' table, `--errors` the per-case summary of both readings
(the README's and validation.md's table), `--paper` the first wave with the paper's stepped and
smoothed variants beside column friction (Figs 7-8), `--paper-plot PNG` those with the sweep,
`--markdown-first` the runs that hold the first wave alone, as a table.  An argument ending .csv
stands for the rows of a CSV this script wrote (the run folders of the earlier sessions are gone:
table_long.csv stands in for them).
"""
import csv
import json
import math
import sys
from functools import partial
from pathlib import Path

import numpy as np

from tsph.case import case_from_dict
from tsph.observe.probes import zero_upcrossing_waves
from tsph.result import Reflection, RunResult, Runup

VARIANTS = ("none", "stepped", "smoothed", "column")
BEST_F = 0.05  # the table's one f for column friction: of 0.04, 0.05 and 0.06, the smallest worst error
PAPER_F = 0.1  # the paper's f for its stepped and smoothed variants
SWEEP_F = 0.075  # the stepped sweep's best of its f (0.05-0.2): the smallest worst error of cases 1 and 2
_FIRST, _DEVELOPED = "ramp_error_on_target", "error_reference"
SUMMARIES = {  # the per-case tables, their columns (reading, friction, f): --errors, and --paper (Figs 7-8)
    "--errors": [(_FIRST, "none", 0.0)] + [(_FIRST, "column", f) for f in (0.04, 0.05, 0.06)]
    + [(_DEVELOPED, "none", 0.0)] + [(_DEVELOPED, "column", f) for f in (0.04, 0.05)],
    "--paper": [(_FIRST, "none", 0.0), (_FIRST, "stepped", SWEEP_F), (_FIRST, "stepped", PAPER_F),
                (_FIRST, "smoothed", PAPER_F), (_FIRST, "column", BEST_F)]}
READINGS = [("ramp_R", "R_reference_on_target", "First wave, on a dry beach (reference on the target H)"),
            ("R", "R_reference", "Developed waves (reference on the measured H_I)")]


def first_wave_height(run: Path, period: float, gauge: str = "gauge_2d") -> float | None:
    """Crest-to-trough height of the first full wave at `gauge` after the paddle's ramp: the
    first zero-up-crossing wave longer than half a period that starts after 0.75 of one (the
    ramp lasts one period at the paddle)."""
    path = run / f"{gauge}.csv"
    if not path.exists():
        return None
    t, eta = np.loadtxt(path, delimiter=",", skiprows=2, unpack=True)
    for a, b in zero_upcrossing_waves(eta):
        if t[a] >= 0.75 * period and t[b] - t[a] > 0.5 * period:
            return float(eta[a:b + 1].max() - eta[a:b + 1].min())
    return None


def swash_ratio(runup: float, slope: float, period: float, g: float = 9.81) -> float:
    """The swash's ballistic duration over the wave period: a shoreline launched up the slope at
    sqrt(2 g R), slowed by gravity alone (Shen & Meyer 1963), is back after 2 sqrt(2 g R) / (g sin b).
    Above 1 the next wave arrives while the last one's backwash is still on the slope (the swash
    interaction of Baldock & Holmes 1999)."""
    return 2.0 * math.sqrt(2.0 * g * runup) / (g * math.sin(math.atan(slope))) / period


def row(run: Path) -> dict | None:
    """A finished run's row, from its typed result (tsph.result.RunResult) and case."""
    try:
        summary = RunResult.from_dict(json.loads((run / "summary.json").read_text()))
        case = case_from_dict(json.loads((run / "case.json").read_text()))
    except OSError:
        return None
    val = summary.validation
    ref = val.reflection or Reflection()
    edge = val.runup.get("runup") or Runup()
    top = val.runup.get("runup_top") or Runup()
    method = case.friction.method if case.friction.f > 0 else "none"
    fmt = lambda v, n=4: "" if v is None else round(float(v), n)
    return {"case": int(case.name[-1]), "friction": method, "f": case.friction.f, "dp": case.numerics.dp,
            "status": summary.status, "H_I": fmt(ref.H_incident), "H_R": fmt(ref.H_reflected),
            "K_r": fmt(ref.K_r, 3), "height_from": edge.height_from or "", "ramp_R": fmt(edge.R_first),
            "waves": edge.waves, "R_per_wave": " ".join(f"{r:.3f}" for r in edge.per_wave or []),
            "R": fmt(edge.R), "spread": fmt(edge.spread, 3), "R_top": fmt(top.R),
            "reference": edge.reference or "", "R_reference": fmt(edge.R_reference),
            "error_reference": fmt(edge.error_reference, 4), "R_spm": fmt(edge.R_spm),
            "error_spm": fmt(edge.error_spm, 4),
            "particles": summary.particles.total, "wall_s": round(summary.wall_time_s),
            "flat_bed": next(w.points[0][0] for w in case.geometry.walls if w.name == "beach"),
            "conditioning": fmt(ref.conditioning, 2), "mean_level_toe": fmt(edge.mean_level_toe),
            "R_above_mean_level": fmt(edge.R_above_mean_level),
            "error_above_mean_level": fmt(edge.error_reference_above_mean_level, 4),
            "R_reference_on_target": fmt(edge.on_target.R_reference if edge.on_target else None),
            "error_on_target": fmt(edge.error_on_target, 4),
            "H_first_2d": fmt(first_wave_height(run, case.wavemaker.period)),
            "ramp_error_on_target": fmt(edge.error_first_on_target, 4),
            "swash_ratio": fmt(swash_ratio(edge.R_reference, edge.slope, edge.T), 2) if edge.R_reference else "",
            "run": run.name}


def _value(text: str):
    """A CSV cell back as row() wrote it: an int, a float, or the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def rows_of(arg: str) -> list[dict]:
    """The rows of a run folder, or of a CSV this script wrote (the committed table_long.csv:
    runs whose folders are gone are tabulated from it)."""
    if arg.endswith(".csv"):
        with open(arg, newline="") as f:
            return [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(f)]
    r = row(Path(arg))
    return [r] if r else []


# The long-bed runs made on the absorber before its drift control was mended (2026-12-17); the
# runs after it carry `_drift1` in their names, or (from 2026-12-20) no suffix.
EARLIER_ABSORBER = {"c1_none", "c1_col002", "c1_col004", "c1_col008", "c2_none", "c2_col004", "c3_col004",
                    "c4_none", "c4_col004"}


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot(rows: list[dict], path: str) -> None:
    """R / R_reference per case, no friction and column friction at BEST_F, in two readings: the
    first wave on a dry beach (reference on the target height) and the developed waves (on H_I)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    cases = sorted({r["case"] for r in rows})
    shown = [("none", 0.0, "no friction"), ("column", BEST_F, f"column f = {BEST_F:g}")]
    for ax, (value, reference, title) in zip(axes, READINGS):
        for k, (variant, f, label) in enumerate(shown):
            got = [r for r in rows if r["friction"] == variant and r["f"] == f and r[value] != ""]
            ax.bar([r["case"] + (k - 0.5) * 0.4 for r in got], [r[value] / r[reference] for r in got], 0.38,
                   label=label)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.85", zorder=0, label="reference ± 10 %")
        ax.set_xticks(cases)
        ax.set_xlabel("case")
        ax.set_title(title, fontsize=9)
    axes[0].set_ylabel("R / R_reference (the valid reference)")
    axes[0].set_ylim(0.0, 2.3)
    axes[0].legend(fontsize=8, ncol=3, loc="upper center")
    fig.suptitle("Run-up of the seven cases, d/40, absorbing paddle", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_sweep(rows: list[dict], path: str) -> None:
    """The friction sweep (the paper's Fig. 6): R / R_reference against column f, in the two
    readings of `plot`."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (value, reference, title) in zip(axes, READINGS):
        for case in sorted({r["case"] for r in rows}):
            got = sorted((r["f"], r[value] / r[reference]) for r in rows
                         if r["case"] == case and r["friction"] in ("none", "column") and r[value] != "")
            ax.plot([f for f, _ in got], [v for _, v in got], "o-", label=f"case {case}")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.85", zorder=0, label="reference ± 10 %")
        ax.set_xlabel("column friction f")
        ax.set_title(title, fontsize=9)
    axes[0].set_ylabel("R / R_reference (the valid reference)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Friction sweep, d/40", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_paper(rows: list[dict], path: str) -> None:
    """The paper's Figs 6-8 on the first wave (reference on the target height): left, R / R_reference
    against f for each friction variant (solid stepped, dashed smoothed, dotted column; the paper's
    sweep is of cases 1 and 2); right, the seven cases without friction, stepped at the sweep's
    SWEEP_F, stepped and smoothed at the paper's PAPER_F and column at BEST_F."""
    plt = pyplot()
    fig, (sweep, bars) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    value, reference, _ = READINGS[0]
    styles = {"stepped": "o-", "smoothed": "s--", "column": "^:"}
    dp = {case: default_dp(rows, case) for case in {r["case"] for r in rows}}
    first = [r for r in rows if r[value] != "" and r["dp"] == dp[r["case"]]]
    for case in (1, 2):
        none = [(0.0, r[value] / r[reference]) for r in first if r["case"] == case and r["friction"] == "none"][-1:]
        for variant, style in styles.items():
            got = sorted({r["f"]: r[value] / r[reference] for r in first
                          if r["case"] == case and r["friction"] == variant}.items())
            if got:
                sweep.plot(*zip(*(none + got)), style, color=f"C{case - 1}",
                           label=f"case {case} {variant}")
    sweep.set_xlabel("friction coefficient f")
    sweep.set_title("Friction sweep (the paper's Fig. 6), first wave", fontsize=9)
    sweep.legend(fontsize=7, ncol=2)
    shown = [("none", 0.0, "no friction", "0.6"), ("stepped", SWEEP_F, f"stepped f = {SWEEP_F:g}", "C2"),
             ("stepped", PAPER_F, f"stepped f = {PAPER_F:g}", "C0"),
             ("smoothed", PAPER_F, f"smoothed f = {PAPER_F:g}", "C1"),
             ("column", BEST_F, f"column f = {BEST_F:g}", "C3")]
    for k, (variant, f, label, colour) in enumerate(shown):
        got = {r["case"]: r[value] / r[reference] for r in first if r["friction"] == variant and r["f"] == f}
        bars.bar([c + (k - 2) * 0.17 for c in got], list(got.values()), 0.16, label=label, color=colour)
    bars.set_xticks(sorted({r["case"] for r in first}))
    bars.set_xlabel("case")
    bars.set_title("The seven cases (the paper's Figs 7-8), first wave", fontsize=9)
    bars.legend(fontsize=7, ncol=3, loc="upper center")
    for ax in (sweep, bars):
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.85", zorder=0)
    sweep.set_ylabel("R / R_reference (valid reference, on the target H)")
    sweep.set_ylim(0.0, 2.6)
    fig.suptitle("Run-up, d/40, absorbing paddle: the paper's stepped and smoothed friction beside column friction",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


SLOPES = {1: "1:10", 2: "1:10", 3: "1:5", 4: "1:3", 5: "1:10", 6: "1:5", 7: "1:3"}
REFERENCE_NAMES = {"hunt": "Hunt (H0)", "nonbreaking": "non-breaking", "spm": "SPM"}


def _metres(v) -> str:
    return "" if v == "" else f"{v:.3f}"


def _friction(r: dict) -> str:
    return "none" if r["friction"] == "none" else f"{r['friction']} {r['f']:g}"


def _count(n: int) -> str:
    return f"{n:,}".replace(",", " ")


def _percent(v) -> str:
    """A CSV fraction as the docs write it ("+9.4 %", "−20.5 %"); empty stays empty."""
    return "" if v == "" else f"{100 * v:+.1f} %".replace("-", "−")


def markdown(rows: list[dict]) -> str:
    """The runs as the docs' table: both readings, one row per run."""
    m = _metres
    out = ["| case | friction | first wave: H at 2d / R [m] | its error (reference on the target H) "
           "| H_I [m] / K_r | developed waves: R per wave [m] | R [m] | reference on H_I [m] | error "
           "| particles | wall [s] |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reference = f"{REFERENCE_NAMES.get(r['reference'], r['reference'])} {m(r['R_reference'])}"
        out.append(" | ".join([
            f"| {r['case']} ({SLOPES[r['case']]})", _friction(r), f"{m(r['H_first_2d'])} / {m(r['ramp_R'])}",
            _percent(r["ramp_error_on_target"]), f"{m(r['H_I'])} / {r['K_r']}", r["R_per_wave"].replace(" ", ", "),
            m(r["R"]), reference, _percent(r["error_reference"]), _count(r["particles"]), f"{r['wall_s']} |"]))
    return "\n".join(out)


def markdown_first(rows: list[dict]) -> str:
    """The first waves alone as the docs' table (runs that hold only the first wave)."""
    m = _metres
    out = ["| case | friction | H at 2d [m] | R [m] | reference on the target H [m] | error | particles | wall [s] |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reference = f"{REFERENCE_NAMES.get(r['reference'], r['reference'])} {m(r['R_reference_on_target'])}"
        out.append(" | ".join([f"| {r['case']} ({SLOPES[r['case']]})", _friction(r), m(r["H_first_2d"]),
                               m(r["ramp_R"]), reference, _percent(r["ramp_error_on_target"]),
                               _count(r["particles"]), f"{r['wall_s']} |"]))
    return "\n".join(out)


def default_dp(rows: list[dict], case: int) -> float:
    """The dp most of a case's runs have (the case file's d/40; the d/30 and d/60 runs are the
    convergence check, not the table)."""
    dps = [r["dp"] for r in rows if r["case"] == case]
    return max(set(dps), key=dps.count)


def error_summary(rows: list[dict], columns: list[tuple]) -> str:
    """Per case, one cell per column (reading, friction, f): the error of the last run given at
    the case's default dp that has the reading (a first wave's run alone has no developed waves);
    ¹ marks a run on the absorber before its drift control was mended (EARLIER_ABSORBER)."""
    out = []
    for case in sorted({r["case"] for r in rows}):
        dp = default_dp(rows, case)
        cells = []
        for value, friction, f in columns:
            got = [r for r in rows if r["case"] == case and r["dp"] == dp and r[value] != ""
                   and r["friction"] == friction and r["f"] == f]
            mark = "¹" if got and got[-1]["run"] in EARLIER_ABSORBER else ""
            cells.append(_percent(got[-1][value]) + mark if got else "not run")
        out.append(f"| {case} ({SLOPES[case]}) | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(args: list[str]) -> None:
    drawer = None
    drawers = {"--plot": plot, "--sweep": plot_sweep, "--paper-plot": plot_paper}
    if args and args[0] in drawers:
        drawer, out_png, args = drawers[args[0]], args[1], args[2:]
    texts = {"--markdown": markdown, "--markdown-first": markdown_first,
             **{flag: partial(error_summary, columns=columns) for flag, columns in SUMMARIES.items()}}
    text = texts.get(args[0]) if args else None
    args = args[1:] if text else args
    rows = list({r["run"]: r for a in args for r in rows_of(a)}.values())  # a run given twice: its last row
    rows.sort(key=lambda r: (r["case"], VARIANTS.index(r["friction"]), r["f"], r["dp"], r["run"]))
    if drawer:
        drawer(rows, out_png)
        return
    if text:
        print(text(rows))
        return
    writer = csv.DictWriter(sys.stdout, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)


if __name__ == "__main__":
    main(sys.argv[1:])

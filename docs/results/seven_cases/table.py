"""The seven run-up cases with no friction, stepped, smoothed and column friction: one row per run.

    bash docs/results/seven_cases/queue.sh            # the runs (d/40, the case files' defaults)
    bash docs/results/seven_cases/queue_column.sh     # column friction and the sweep of cases 1, 2
    python docs/results/seven_cases/table.py renders/i18t/c*_* renders/i18c/c*_* > docs/results/seven_cases/table.csv
    python docs/results/seven_cases/table.py --plot docs/results/seven_cases/table.png renders/i18c/c*_*
    python docs/results/seven_cases/table.py --sweep docs/results/seven_cases/sweep.png renders/i18c/c[12]_*
    python docs/results/absorption/collect.py renders/i18t/c*_* > docs/results/seven_cases/waves.csv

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
(no summary.json) is left out.  The long-bed runs (queue_long.sh):
    python docs/results/seven_cases/table.py renders/i18L/c*_* > docs/results/seven_cases/table_long.csv
`--markdown` prints the runs as the docs' table, `--errors` the per-case summary of both readings
(the README's and validation.md's table).
"""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from tsph.probes import zero_upcrossing_waves

VARIANTS = ("none", "stepped", "smoothed", "column")
BEST_F = 0.05  # the table's one f for column friction: of 0.04, 0.05 and 0.06, the smallest worst error
SUMMARY_F = {"ramp_error_on_target": (0.0, 0.04, 0.05, 0.06), "error_reference": (0.0, 0.04, 0.05)}  # --errors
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
    try:
        summary = json.loads((run / "summary.json").read_text())
        case = json.loads((run / "case.json").read_text())
    except OSError:
        return None
    val = summary["validation"]
    ref = val.get("reflection", {})
    edge = val.get("runup", {}).get("runup", {})
    top = val.get("runup", {}).get("runup_top", {})
    fr = case["friction"]
    method = fr["method"] if fr["f"] > 0 else "none"
    fmt = lambda v, n=4: "" if v is None else round(float(v), n)
    return {"case": int(case["name"][-1]), "friction": method, "f": fr["f"], "dp": case["numerics"]["dp"],
            "status": summary["status"], "H_I": fmt(ref.get("H_incident")), "H_R": fmt(ref.get("H_reflected")),
            "K_r": fmt(ref.get("K_r"), 3), "height_from": edge.get("height_from", ""),
            "ramp_R": fmt((edge.get("ramp_waves") or [None])[0]),
            "waves": edge.get("waves", 0), "R_per_wave": " ".join(f"{r:.3f}" for r in edge.get("per_wave") or []),
            "R": fmt(edge.get("R")), "spread": fmt(edge.get("spread"), 3), "R_top": fmt(top.get("R")),
            "reference": edge.get("reference", ""), "R_reference": fmt(edge.get("R_reference")),
            "error_reference": fmt(edge.get("error_reference"), 4), "R_spm": fmt(edge.get("R_spm")),
            "error_spm": fmt(edge.get("error_spm"), 4),
            "particles": summary["particles"]["total"], "wall_s": round(summary["wall_time_s"]),
            "flat_bed": next(w["points"][0][0] for w in case["geometry"]["walls"] if w["name"] == "beach"),
            "conditioning": fmt(ref.get("conditioning"), 2), "mean_level_toe": fmt(edge.get("mean_level_toe")),
            "R_above_mean_level": fmt(edge.get("R_above_mean_level")),
            "error_above_mean_level": fmt(edge.get("error_reference_above_mean_level"), 4),
            "R_reference_on_target": fmt((edge.get("on_target") or {}).get("R_reference")),
            "error_on_target": fmt(edge["R"] / edge["on_target"]["R_reference"] - 1.0, 4)
            if edge.get("R") is not None and edge.get("on_target") else "",
            "H_first_2d": fmt(first_wave_height(run, case["wavemaker"]["period"])),
            "ramp_error_on_target": fmt(edge["ramp_waves"][0] / edge["on_target"]["R_reference"] - 1.0, 4)
            if edge.get("ramp_waves") and edge.get("on_target") else "",
            "swash_ratio": fmt(swash_ratio(edge["R_reference"], edge["slope"], edge["T"]), 2)
            if edge.get("R_reference") else "",
            "run": run.name}  # a name ending _drift1: the absorber's drift control over one period


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot(rows: list[dict], path: str) -> None:
    """R / R_reference per case, no friction and column friction at BEST_F, in two readings: the
    first wave on a dry beach (reference on the target height) and the developed waves (on H_I)."""
    plt = _pyplot()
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
    plt = _pyplot()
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


SLOPES = {1: "1:10", 2: "1:10", 3: "1:5", 4: "1:3", 5: "1:10", 6: "1:5", 7: "1:3"}
REFERENCE_NAMES = {"hunt": "Hunt (H0)", "nonbreaking": "non-breaking", "spm": "SPM"}


def _percent(v) -> str:
    """A CSV fraction as the docs write it ("+9.4 %", "−20.5 %"); empty stays empty."""
    return "" if v == "" else f"{100 * v:+.1f} %".replace("-", "−")


def markdown(rows: list[dict]) -> str:
    """The runs as the docs' table: both readings, one row per run."""
    m = lambda v: "" if v == "" else f"{v:.3f}"
    out = ["| case | friction | first wave: H at 2d / R [m] | its error (reference on the target H) "
           "| H_I [m] / K_r | developed waves: R per wave [m] | R [m] | reference on H_I [m] | error "
           "| particles | wall [s] |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        friction = "none" if r["friction"] == "none" else f"{r['friction']} {r['f']:g}"
        reference = f"{REFERENCE_NAMES.get(r['reference'], r['reference'])} {m(r['R_reference'])}"
        out.append(" | ".join([
            f"| {r['case']} ({SLOPES[r['case']]})", friction, f"{m(r['H_first_2d'])} / {m(r['ramp_R'])}",
            _percent(r["ramp_error_on_target"]), f"{m(r['H_I'])} / {r['K_r']}", r["R_per_wave"].replace(" ", ", "),
            m(r["R"]), reference, _percent(r["error_reference"]), f"{r['particles']:,}".replace(",", " "),
            f"{r['wall_s']} |"]))
    return "\n".join(out)


def error_summary(rows: list[dict]) -> str:
    """Per case, the error of the first wave and of the developed waves without friction and with
    column friction at each f of SUMMARY_F (the last run given that has the reading); ¹ marks a
    run on the absorber before its drift control was mended (a run name without `_drift1`)."""
    out = []
    for case in sorted({r["case"] for r in rows}):
        cells = []
        for value, fs in SUMMARY_F.items():
            for f in fs:  # (a first wave's run alone has no developed waves)
                got = [r for r in rows if r["case"] == case and r["f"] == f and r[value] != ""
                       and r["friction"] == ("none" if f == 0 else "column")]
                mark = "" if not got or got[-1]["run"].endswith("_drift1") else "¹"
                cells.append(_percent(got[-1][value]) + mark if got else "not run")
        out.append(f"| {case} ({SLOPES[case]}) | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(args: list[str]) -> None:
    drawer = None
    if args[:1] in (["--plot"], ["--sweep"]):
        drawer, out_png, args = {"--plot": plot, "--sweep": plot_sweep}[args[0]], args[1], args[2:]
    text = {"--markdown": markdown, "--errors": error_summary}.get(args[0]) if args else None
    args = args[1:] if text else args
    rows = [r for r in (row(Path(a)) for a in args) if r]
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

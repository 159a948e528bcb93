"""The studies' figures: the sweep's error against the swept value (the paper's Fig. 6), its
run-up table against the references (Figs. 7-8), and the performance report's figures."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..output.plots import label_axes, pyplot, save_figure


def plot_sweep(rows: list[dict], param: str, path: Path) -> str | None:
    """Run-up error against the swept value, one line per case (the paper's Fig. 6), from the
    rows of finished runs that measured a run-up; None when the values are not numbers."""
    try:
        values = sorted({float(r["value"]) for r in rows})
    except ValueError:
        return None
    if len(values) < 2:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for case in dict.fromkeys(r["case"] for r in rows):
        pts = sorted((float(r["value"]), 100 * r["error_spm"], 100 * r["error_hunt"]) for r in rows if r["case"] == case)
        x = [p[0] for p in pts]
        ax.plot(x, [p[1] for p in pts], "o-", label=f"{case} vs SPM")
        ax.plot(x, [p[2] for p in pts], "s--", ms=3, lw=1, label=f"{case} vs Hunt")
    ax.axhline(0.0, color="k", lw=0.8)
    label_axes(ax, param, "run-up error [%]")
    return save_figure(fig, path)


def plot_runup_table(rows: list[dict], path: Path) -> str | None:
    """Computed run-up against SPM and Hunt, one marker per swept value (the paper's Figs. 7-8),
    from the rows of finished runs that measured a run-up."""
    if not rows:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    top = max(max(r["R"], r["R_spm"], r["R_hunt"]) for r in rows) * 1.1
    for ax, ref, name in ((axes[0], "R_spm", "SPM (ACES)"), (axes[1], "R_hunt", "Hunt (1959)")):
        for k, value in enumerate(dict.fromkeys(r["value"] for r in rows)):
            sel = [r for r in rows if r["value"] == value]
            ax.plot([r[ref] for r in sel], [r["R"] for r in sel], "osd^v<>"[k % 7], label=f"{sel[0]['param']} = {value}")
        ax.plot([0, top], [0, top], "k-", lw=0.8)
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_aspect("equal")
        label_axes(ax, f"R, {name} [m]", "R, tsph [m]")
    return save_figure(fig, path)


# ----------------------------------------------------------------------------- performance report
def plot_bench(report: dict, folder: Path) -> list[str]:
    """The report's figures: arch comparison with stage split, scaling, and (when measured)
    error against wall time with the Pareto front."""
    plt = pyplot()
    written = []
    arch = report.get("arch") or []
    if arch:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
        labels = [r["label"] for r in arch]
        ax1.bar(labels, [r["msteps_per_s"] for r in arch], color="C0")
        ax1.set_ylabel("M particle-steps / s (median)")
        ax1.set_title(f"{arch[0]['particles']:,} particles", fontsize=9)
        bottom = np.zeros(len(arch))
        for k, stage in enumerate(("neighbours", "forces", "update", "other")):
            vals = np.array([r.get(f"{stage}_ms", 0.0) for r in arch])
            ax2.bar(labels, vals, bottom=bottom, label=stage, color=f"C{k}")
            bottom += vals
        ax2.set_ylabel("ms per step")
        ax2.legend(fontsize=8)
        for ax in (ax1, ax2):
            ax.tick_params(axis="x", labelsize=8)
            ax.grid(alpha=0.3, axis="y")
        written.append(save_figure(fig, folder / "arch.png"))
    rows = report.get("scaling") or []
    if rows:
        fig, ax = plt.subplots(figsize=(6, 4))
        for arch_name in dict.fromkeys(r["arch"] for r in rows):
            sel = [r for r in rows if r["arch"] == arch_name]
            ax.plot([r["particles"] for r in sel], [r["ns_per_particle_step"] for r in sel], "o-", label=arch_name)
        ax.set_xscale("log")
        ax.set_xlabel("particles")
        ax.set_ylabel("ns per particle-step (median)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        written.append(save_figure(fig, folder / "scaling.png"))
    acc = [r for r in report.get("accuracy") or [] if r.get("error") is not None]
    if acc:
        groups = list(dict.fromkeys(r["case"] for r in acc))
        fig, axes = plt.subplots(1, len(groups), figsize=(6 * len(groups), 4.5), squeeze=False)
        for ax, name in zip(axes[0], groups):
            sel = [r for r in acc if r["case"] == name]
            ax.scatter([r["wall_time_s"] for r in sel], [r["error"] for r in sel], color="C0")
            for r in sel:
                ax.annotate(r["label"].split(", ", 1)[-1] if ", " in r["label"] else r["label"],
                            (r["wall_time_s"], r["error"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
                if r["default"]:
                    ax.scatter([r["wall_time_s"]], [r["error"]], marker="*", s=200, color="C3", label="default", zorder=3)
            front = pareto_front([(r["wall_time_s"], r["error"]) for r in sel])
            ax.plot(*zip(*front), "C1--", lw=1, label="Pareto front")
            ax.set_xscale("log")
            ax.set_xlabel("wall time [s]")
            ax.set_ylabel(sel[0].get("error_unit", "error"))
            ax.set_title(name, fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        written.append(save_figure(fig, folder / "pareto.png"))
    return written


def pareto_front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats in both cost and error, by increasing cost."""
    front, best = [], float("inf")
    for cost, err in sorted(points):
        if err < best:
            front.append((cost, err))
            best = err
    return front

"""Plots of what runs measured (matplotlib, off-screen Agg backend): one PNG per probe of a run,
and the study plots of `tsph sweep` / `tsph compare` (the paper's Figs. 4, 6, 7-8, docs/method.md).

Every function takes tables already in memory and returns the file names it wrote; a plot
that fails is reported, never allowed to lose the run's other outputs.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .sweep import finished_runup


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _label(ax, xlabel: str, ylabel: str, legend: bool = True) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    _pyplot().close(fig)
    return path.name


# ----------------------------------------------------------------------------- one run
def plot_run(sim, summary: dict) -> list[str]:
    """The plots a run's probes support, into its output folder."""
    written, errors = [], []
    by_kind: dict[str, list] = {}
    for probe in sim.probes:
        if len(probe.rows):
            by_kind.setdefault(probe.spec.kind, []).append(probe)
    makers = {"surge_front": _front, "water_height": _heights, "wave_gauge": _gauges,
              "runup": _runup, "velocity_profile": _profiles}
    for kind, probes in by_kind.items():
        try:
            written.append(makers[kind](sim, summary, probes))
        except Exception as err:  # a plot must never cost the run its results
            errors.append(f"{kind} plot: {err}")
    if errors:
        summary["plot_errors"] = errors
    return written


def _front(sim, summary, probes) -> str:
    plt = _pyplot()
    case, fig = sim.case, None
    fig, ax = plt.subplots(figsize=(6, 4))
    v = case.validation
    for probe in probes:
        tab = probe.table()
        if v.reference == "martin_moyce_1952":
            a, g = v.column_width, case.physics.gravity
            T = tab[:, 0] * math.sqrt(2.0 * g / a)
            ax.plot(T, tab[:, 1] / a, label=f"tsph ({probe.name})")
            ax.plot(T + v.gate_shift, tab[:, 1] / a, "--", lw=1, label=f"tsph, shifted by T = {v.gate_shift:g}")
        else:
            ax.plot(tab[:, 0], tab[:, 1], label=probe.name)
    if v.reference == "martin_moyce_1952":
        from .validation import load_reference

        ref = load_reference("martin_moyce_1952_front")
        ax.plot(ref[:, 0], ref[:, 1], "ko", ms=4, label="Martin & Moyce (1952)")
        err = summary.get("validation", {}).get("front_error", {})
        if isinstance(err, dict) and err.get("no_shift", {}).get("rms_Z") is not None:
            ax.set_title(f"surge front: RMS {err['no_shift']['rms_Z']:.3f} a (no shift), "
                         f"{err['gate_shift']['rms_Z']:.3f} a (shifted)", fontsize=9)
        _label(ax, "T = t sqrt(2g/a)", "Z = x_front / a")
    else:
        _label(ax, "t [s]", "x_front [m]")
    return _save(fig, sim.out_dir / "front.png")


def _heights(sim, summary, probes) -> str:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for probe in probes:
        tab = probe.table()
        ax.plot(tab[:, 0], tab[:, 1], label=f"{probe.name} (x = {probe.spec.x:g} m)")
    _label(ax, "t [s]", "water height [m]")
    return _save(fig, sim.out_dir / "water_height.png")


def _gauges(sim, summary, probes) -> str:
    plt = _pyplot()
    fig, axes = plt.subplots(len(probes), 1, figsize=(8, 2.2 * len(probes) + 0.6), sharex=True, squeeze=False)
    heights = summary.get("validation", {}).get("wave_height", {})
    for ax, probe in zip(axes[:, 0], probes):
        tab = probe.table()
        ax.plot(tab[:, 0], tab[:, 1], lw=1)
        info = heights.get(probe.name)
        title = f"{probe.name}, x = {probe.spec.x:g} m"
        if info:
            ax.axvline(info["from_t"], color="0.5", ls=":", lw=1)
            ax.axhline(0.5 * info["H_target"], color="r", ls="--", lw=0.8)
            ax.axhline(-0.5 * info["H_target"], color="r", ls="--", lw=0.8)
            title += f": H = {info['H_measured']:.3g} m (target {info['H_target']:g} m, from t = {info['from_t']:.1f} s)"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("eta [m]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    return _save(fig, sim.out_dir / "wave_gauges.png")


def _runup(sim, summary, probes) -> str:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.5))
    info_all = summary.get("validation", {}).get("runup", {})
    for probe in probes:
        tab = probe.table()
        ax.plot(tab[:, 0], tab[:, 1], lw=1, label=probe.name)
        info = info_all.get(probe.name)
        if info and info.get("reference"):
            ax.axhline(info["R_hunt"], color="k", ls="--", lw=1, label=f"Hunt on H0 {info['R_hunt']:.3f} m")
            ax.axhline(info["R_spm"], color="k", ls=":", lw=1, label=f"SPM {info['R_spm']:.3f} m")
        if info and info.get("reference") and info.get("R") is not None:
            ax.plot(info["wave_times"], info["per_wave"], "o", ms=4, color="C1")  # the waves' maxima
            ax.axhline(info["R"], color="C1", lw=1, label=f"R = {info['R']:.3f} m (mean of {info['waves']} waves)")
        elif info and info.get("R") is not None:  # one wave
            ax.plot([info["t_max"]], [info["R"]], "o", ms=4, color="C1", label=f"R = {info['R']:.3f} m")
    _label(ax, "t [s]", "run-up above still water [m]")
    return _save(fig, sim.out_dir / "runup.png")


def _profiles(sim, summary, probes) -> str:
    tables = {p.name: p.table() for p in probes}
    return plot_velocity_profiles(tables, sim.out_dir / "velocity_profile.png",
                                  f"{sim.case.name}: u over height at x = {probes[0].spec.x:g} m")


def plot_velocity_profiles(tables: dict[str, np.ndarray], path: Path, title: str = "") -> str:
    """Horizontal velocity over height, one line per table (t, height, u, n) - the paper's Fig. 4."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(4.5, 5))
    for name, tab in tables.items():
        if len(tab):
            ax.plot(tab[:, 2], tab[:, 1], "o-", ms=3, label=f"{name} (t = {tab[0, 0]:.3g} s)")
    ax.set_xlabel("u [m/s]")
    ax.set_ylabel("height above the bed [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


# ----------------------------------------------------------------------------- studies
def plot_sweep(rows: list[dict], param: str, path: Path) -> str | None:
    """Run-up error against the swept value, one line per case (the paper's Fig. 6); None when
    the values are not numbers or no run measured a run-up."""
    rows = finished_runup(rows)
    try:
        values = sorted({float(r["value"]) for r in rows})
    except ValueError:
        return None
    if len(values) < 2:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for case in dict.fromkeys(r["case"] for r in rows):
        pts = sorted((float(r["value"]), 100 * r["error_spm"], 100 * r["error_hunt"]) for r in rows if r["case"] == case)
        x = [p[0] for p in pts]
        ax.plot(x, [p[1] for p in pts], "o-", label=f"{case} vs SPM")
        ax.plot(x, [p[2] for p in pts], "s--", ms=3, lw=1, label=f"{case} vs Hunt")
    ax.axhline(0.0, color="k", lw=0.8)
    _label(ax, param, "run-up error [%]")
    return _save(fig, path)


def plot_runup_table(rows: list[dict], path: Path) -> str | None:
    """Computed run-up against SPM and Hunt, one marker per swept value (the paper's Figs. 7-8)."""
    rows = finished_runup(rows)
    if not rows:
        return None
    plt = _pyplot()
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
        _label(ax, f"R, {name} [m]", "R, tsph [m]")
    return _save(fig, path)


# ----------------------------------------------------------------------------- performance report
def plot_bench(report: dict, folder: Path) -> list[str]:
    """The report's figures: arch comparison with stage split, scaling, and (when measured)
    error against wall time with the Pareto front."""
    plt = _pyplot()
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
        written.append(_save(fig, folder / "arch.png"))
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
        written.append(_save(fig, folder / "scaling.png"))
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
        written.append(_save(fig, folder / "pareto.png"))
    return written


def pareto_front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats in both cost and error, by increasing cost."""
    front, best = [], float("inf")
    for cost, err in sorted(points):
        if err < best:
            front.append((cost, err))
            best = err
    return front

"""Plots of what a run measured (matplotlib, off-screen Agg backend): one PNG per probe kind,
drawn after the run by its caller (the CLI, a study), never by the run itself; the velocity
profile is the paper's Fig. 4 (docs/method.md).  The studies' figures are `tsph.studies.plots`.

Every function takes tables already in memory and returns the file names it wrote; a plot
that fails is reported, never allowed to lose the run's other outputs.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..result import FrontError, RunResult


def pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def label_axes(ax, xlabel: str, ylabel: str, legend: bool = True) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)


def save_figure(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return path.name


# ----------------------------------------------------------------------------- one run
def plot_run(case, probes, summary: RunResult, folder: Path) -> tuple[list[str], list[str]]:
    """The plots a finished run's probes support, into `folder`: (files written, one line per
    plot that failed)."""
    written, errors = [], []
    by_kind: dict[str, list] = {}
    for probe in probes:
        if len(probe.rows):
            by_kind.setdefault(probe.spec.kind, []).append(probe)
    makers = {"surge_front": _front, "water_height": _heights, "wave_gauge": _gauges,
              "runup": _runup, "velocity_profile": _profiles}
    for kind, group in by_kind.items():
        try:
            written.append(makers[kind](case, summary, group, Path(folder)))
        except Exception as err:  # a plot must never cost the run its results
            errors.append(f"{kind} plot: {err}")
    return written, errors


def _front(case, summary, probes, folder) -> str:
    plt = pyplot()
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
        from ..analysis.validation import load_reference

        ref = load_reference("martin_moyce_1952_front")
        t_end = max((float(p.table()[-1, 0]) for p in probes if len(p.table())), default=0.0)
        T_end = t_end * math.sqrt(2.0 * case.physics.gravity / v.column_width) + v.gate_shift
        ref = ref[ref[:, 0] <= T_end] if T_end > 0 else ref  # the data only as far as the run went
        ax.plot(ref[:, 0], ref[:, 1], "ko", ms=4, label="Martin & Moyce (1952)")
        err = summary.validation.front_error
        if isinstance(err, FrontError) and err.no_shift.rms_Z is not None:
            ax.set_title(f"surge front: RMS {err.no_shift.rms_Z:.3f} a (no shift), "
                         f"{err.gate_shift.rms_Z:.3f} a (shifted)", fontsize=9)
        label_axes(ax, "T = t sqrt(2g/a)", "Z = x_front / a")
    else:
        label_axes(ax, "t [s]", "x_front [m]")
    return save_figure(fig, folder / "front.png")


def _heights(case, summary, probes, folder) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for probe in probes:
        tab = probe.table()
        ax.plot(tab[:, 0], tab[:, 1], label=f"{probe.name} (x = {probe.spec.x:g} m)")
    label_axes(ax, "t [s]", "water height [m]")
    return save_figure(fig, folder / "water_height.png")


def _gauges(case, summary, probes, folder) -> str:
    plt = pyplot()
    fig, axes = plt.subplots(len(probes), 1, figsize=(8, 2.2 * len(probes) + 0.6), sharex=True, squeeze=False)
    heights = summary.validation.wave_height
    for ax, probe in zip(axes[:, 0], probes):
        tab = probe.table()
        ax.plot(tab[:, 0], tab[:, 1], lw=1)
        info = heights.get(probe.name)
        title = f"{probe.name}, x = {probe.spec.x:g} m"
        if info:
            ax.axvline(info.from_t, color="0.5", ls=":", lw=1, label="analysis from here")
            if info.H_target is not None and case.wavemaker.kind == "solitary":  # a crest alone, H above the level
                ax.axhline(info.H_target, color="r", ls="--", lw=0.8, label="target crest, +H")
            elif info.H_target is not None:
                ax.axhline(0.5 * info.H_target, color="r", ls="--", lw=0.8, label="target crest and trough, ±H/2")
                ax.axhline(-0.5 * info.H_target, color="r", ls="--", lw=0.8)
            ax.legend(fontsize=7, loc="upper left")
            measured = f"{info.H_measured:.3g} m" if math.isfinite(info.H_measured) else "n/a (no whole wave yet)"
            target = f"target {info.H_target:g} m, " if info.H_target is not None else ""
            title += f": H = {measured} ({target}from t = {info.from_t:.1f} s)"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("eta [m]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    return save_figure(fig, folder / "wave_gauges.png")


def _runup(case, summary, probes, folder) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.5))
    from ..analysis.runup import reference_band

    info_all = summary.validation.runup
    band_drawn = False
    for k, probe in enumerate(probes):  # the first run-up gauge is the run's answer, the others diagnostics
        tab, colour = probe.table(), f"C{k}"
        role = "" if k == 0 else " (diagnostic)"
        ax.plot(tab[:, 0], tab[:, 1], lw=1, color=colour, label=probe.name + role, alpha=1.0 if k == 0 else 0.6)
        info = info_all.get(probe.name)
        if info and info.reference == "synolakis" and not band_drawn:  # a solitary wave's law
            ax.axhline(info.R_reference, color="0.4", lw=1, ls=":",
                       label=f"Synolakis (1987), non-breaking: {info.R_reference:.4g} m")
            band_drawn = True
        elif info and info.reference and not band_drawn:  # the references once, as the band they span
            band = reference_band(info.H, info.T, info.d, info.slope)
            ax.axhspan(band["lo"], band["hi"], color="0.5", alpha=0.25, lw=0,
                       label=f"references {band['lo']:.3f}-{band['hi']:.3f} m ({', '.join(band['candidates'])})")
            band_drawn = True
        if info and info.reference and info.reference != "synolakis" and info.R is not None:
            ax.plot(info.wave_times, info.per_wave, "o", ms=4, color=colour)  # the waves' maxima
            ax.axhline(info.R, color=colour, lw=1, ls="--",
                       label=f"{probe.name}: R = {info.R:.3f} m (mean of {info.waves} waves)")
        elif info and info.R is not None:  # one wave
            ax.plot([info.t_max], [info.R], "o", ms=4, color=colour, label=f"{probe.name}: R = {info.R:.3f} m")
    label_axes(ax, "t [s]", "run-up above still water [m]")
    return save_figure(fig, folder / "runup.png")


def _profiles(case, summary, probes, folder) -> str:
    tables = {p.name: p.table() for p in probes}
    return plot_velocity_profiles(tables, folder / "velocity_profile.png",
                                  f"{case.name}: u over height at x = {probes[0].spec.x:g} m")


def plot_velocity_profiles(tables: dict[str, np.ndarray], path: Path, title: str = "") -> str:
    """Horizontal velocity over height, one line per table (t, height, u, n) - the paper's Fig. 4."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(4.5, 5))
    for name, tab in tables.items():
        if len(tab):
            ax.plot(tab[:, 2], tab[:, 1], "o-", ms=3, label=f"{name} (t = {tab[0, 0]:.3g} s)")
    ax.set_xlabel("u [m/s]")
    ax.set_ylabel("height above the bed [m]")
    ax.set_ylim(bottom=0.0)  # from the bed
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)

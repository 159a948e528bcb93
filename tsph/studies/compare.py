"""`tsph compare`: variants of one case (e.g. without and with bed friction) run side by side in
one process and rendered stacked in one animation, at the same simulated times and on the
same colour scale (the paper's Figs. 2 and 5, docs/method.md), optionally with a zoomed window of each.

    tsph compare runup_case2 --param friction.method --values none,smoothed --set friction.f=0.1
"""
from __future__ import annotations

import json
from pathlib import Path

from ..arch import init_taichi
from ..case.sections import load_case
from ..errors import CaseError
from ..errors import BlowUp
from ..observe.probes import primary_runup
from ..folders import free_folder, new_folder


def run_compare(case_name: str, param: str, values: list[str], overrides: tuple[str, ...] = (),
                arch: str = "cpu", threads: int | None = None, allow_fallback: bool = False,
                zoom=None, render: dict | None = None, out_root: Path = Path("renders"),
                progress: bool = True, out: Path | None = None) -> tuple[Path, list[dict]]:
    """Run every variant to the end; returns the folder (comparison.mp4, poster.png, one
    sub-folder per variant with its own probes and summary) and the variants' summaries."""
    from ..output.render import FrameRenderer, check_view, scene_view, swash_view
    from ..simulation import Simulation

    if len(values) < 2:
        raise CaseError(f"--values {','.join(values)!r}: give at least two variants to compare")
    cases = [load_case(case_name, [*overrides, f"{param}={v}"]) for v in values]
    if len({c.numerics.precision for c in cases}) > 1:
        raise CaseError(f"--param {param}: variants must share numerics.precision (one Taichi runtime runs them all)")
    zooms = [check_view("--zoom", zoom)] if zoom is not None else list(filter(None, [swash_view(cases[0])]))
    init_taichi(arch, threads, cases[0].numerics.precision, allow_fallback)
    folder = free_folder(out, given=True) if out else new_folder(out_root / cases[0].name, "compare-")
    sims = [Simulation(c, arch=None, out_dir=folder / f"{param}={v}", render=False) for c, v in zip(cases, values)]
    views = [scene_view(cases[0], sims[0].particles), *zooms]
    frames = FrameRenderer(cases[0], [(s.solver, f"{param} = {v}", primary_runup(s.probes)) for s, v in zip(sims, values)], folder, views,
                           title=f"{cases[0].name}: {param}", video="comparison.mp4", **(render or {}))
    end = max(c.end_time for c in cases)
    running = list(sims)
    t = 0.0
    try:
        while True:
            for sim in list(running):
                try:
                    sim.advance(min(t, sim.case.end_time))
                except BlowUp as err:  # the others go on; its panel keeps its last state
                    sim.fail(err)
                    running.remove(sim)
            frames.capture(t)
            if progress:
                print(f"\rtsph compare: t = {t:.3f} / {end:g} s", end="", flush=True)
            if t >= end - 1e-12 or not running:
                break
            t = min(frames.next_time, end)
        for sim in running:
            sim.status = "ok"
    except KeyboardInterrupt:
        for sim in running:
            sim.status, sim.error = "interrupted", f"interrupted at t = {sim.t:.6g} s"
    finally:
        if progress:
            print()
        render_info = frames.close()
    summaries = [sim.finish() for sim in sims]
    outputs = [*render_info["files"]]
    profiles = {f"{param} = {v}": p.table() for sim, v in zip(sims, values)
                for p in sim.probes if p.spec.kind == "velocity_profile" and len(p.rows)}
    if profiles:
        from ..output.plots import plot_velocity_profiles

        outputs.append(plot_velocity_profiles(profiles, folder / "velocity_profiles.png",
                                              f"{cases[0].name}: u over height, {param}"))
    (folder / "compare.json").write_text(json.dumps({
        "case": cases[0].name, "param": param, "values": values, "overrides": list(overrides),
        "views": views, "render": render_info, "outputs": outputs,
        "variants": [{"value": v, "status": s.status, "error": s.error, "wall_time_s": s.wall_time_s,
                      "validation": s.validation.to_dict(), "folder": sim.out_dir.name}
                     for sim, v, s in zip(sims, values, summaries)]}, indent=2) + "\n")
    return folder, summaries


"""What a finished run tells the console: its summary (particles, steps, stages, absorber,
animation, outputs) and its validation (front error, wave heights, reflection, run-up)."""
from __future__ import annotations

import math
import sys
from pathlib import Path

from ..result import FrontError, RunResult, Validation


def print_summary(s: RunResult, out_dir: Path | None, plots: list[str] = ()) -> None:
    st = s.time_per_stage_s
    total = sum(st.values()) or 1.0
    rate = s.particle_steps_per_s or 0.0
    print(f"tsph: {s.status}: {s.steps:,} steps to t = {s.simulated_time_s:.4g} s in {s.wall_time_s:.1f} s "
          f"({rate / 1e6:.2f} M particle-steps/s)" + (f"; settled {s.settled['time_s']:g} s before t = 0 first: "
          f"{s.settled['steps']:,} steps in {s.settled['wall_time_s']:.1f} s" if s.settled else ""))
    print("tsph: stages: " + ", ".join(f"{k} {v:.2f} s ({100 * v / total:.0f} %)" for k, v in st.items()))
    if s.excluded.count:
        first = s.excluded.first[0]
        print(f"tsph: warning: {s.excluded.count} fluid particles left the domain or the density band and were taken out "
              f"(first: particle {first['particle']} at t = {first['t']:.4g} s, ({first['x']:.4g}, {first['y']:.4g}))",
              file=sys.stderr)
    if s.absorber and s.absorber.time_at_limit_s > 0:
        print(f"tsph: warning: the absorbing paddle's correction was held at its limit "
              f"({s.absorber.correction_limit_m:.3g} m) for {s.absorber.time_at_limit_s:.3g} s: the waves reflected "
              "back to it were not all absorbed, so later waves may be higher than the target", file=sys.stderr)
    print_validation(s.validation)
    render = s.render
    if render:
        print(f"tsph: animation: {render['frames']} frames {render['size'][0]}x{render['size'][1]} at {render['fps']} fps, "
              f"one per {render['interval_s']:.4g} s, colour scale 0-{render['speed_max_m_s']:.3g} m/s; "
              f"drawing {render['capture_s']:.1f} s on the run's thread, encoding {render['encode_s']:.1f} s beside it"
              if render["size"] else "tsph: animation: no frame drawn")
        if render["error"]:
            print(f"tsph: warning: {render['error']}", file=sys.stderr)
    if out_dir:
        files = list(s.outputs) + list(plots)
        print(f"tsph: outputs in {out_dir}/: summary.json, " + ", ".join(files))
        shown = [name for name in files if name.endswith((".mp4", ".png"))]
        if shown:
            print("tsph: look at: " + "  ".join(str(out_dir / name) for name in shown[:4]))


def print_validation(v: Validation) -> None:
    fe = v.front_error
    if isinstance(fe, FrontError):
        parts = [f"{label.replace('_', ' ')} {fit.rms_Z:.3f}" for label, fit in
                 (("no_shift", fe.no_shift), ("gate_shift", fe.gate_shift)) if fit.rms_Z is not None]
        points = fe.gate_shift.points or 0
        print(f"tsph: surge front vs {fe.reference}: RMS error in Z (column widths): " + ", ".join(parts)
              + f" (gate shift = {fe.gate_shift.shift_T:g} in T; {points} of the data's points in the run)")
        if points < 5:
            print(f"tsph: warning: the front error rests on {points} data point(s): the run is too short to compare "
                  "with more of Martin & Moyce's front", file=sys.stderr)
    for name, g in v.wave_height.items():
        measured = (f"{g.H_measured:.3f} m" if math.isfinite(g.H_measured)
                    else "n/a (no complete wave after the ramp-in)")
        target = f"target {g.H_target:g} m" if g.H_target is not None else "no target"
        print(f"tsph: wave gauge {name}: H = {measured} ({target})")
    sep = v.reflection
    if sep:
        where = ", ".join(f"{x:g}" for x in sep.gauges_x)
        if sep.periods > 0:
            print(f"tsph: incident / reflected waves at x = {where} m: H_I = {sep.H_incident:.3f} m "
                  f"(target {sep.H_target:g} m), H_R = {sep.H_reflected:.3f} m, K_r = {sep.K_r:.2f} "
                  f"({sep.periods} periods; Mansard & Funke)")
        else:
            print(f"tsph: incident / reflected waves at x = {where} m: n/a (no whole period after the ramp-in)")
    for k, (name, r) in enumerate(v.runup.items()):
        name = name if k == 0 else f"{name} (a diagnostic beside the first gauge's answer)"
        if k == 0 and r.R_first is not None and r.on_target is not None:
            print(f"tsph: run-up {name}, first wave (on the dry beach, before any reflection): R = {r.R_first:.3f} m, "
                  f"{100 * r.error_first_on_target:+.1f} % against the reference on the target height "
                  f"({r.on_target.R_reference:.3f} m)")
        if r.R is None:
            print(f"tsph: run-up {name}: no wave reached the gauge after the ramp-in")
            continue
        if r.reference in (None, "synolakis"):  # one wave: solitary or a time series
            ratio = f", R/H = {r.R_over_H:.2f}" if r.R_over_H is not None else ""
            law = ""
            if r.R_synolakis is not None:
                law = (f"; Synolakis (1987) {r.R_synolakis:.4g} m ({100 * r.error_reference:+.1f} %)" if r.reference else
                       f"; Synolakis (1987) {r.R_synolakis:.4g} m, not valid here (the wave breaks on this beach)")
            end = (" -- the maximum at the end of the record: the run-up may still be rising; run longer"
                   if r.max_at_end else "")
            print(f"tsph: run-up {name}: R = {r.R:.3f} m at t = {r.t_max:.2f} s{ratio}{law}{end}")
            if k == 0:
                _sheet_line(name, r)
            continue
        valid = {"hunt": "Hunt on H0", "nonbreaking": "the non-breaking limit"}[r.reference]
        print(f"tsph: run-up {name}: R = {r.R:.3f} m (R/H = {r.R_over_H:.2f}, {r.waves} wave{'s' if r.waves != 1 else ''}, "
              f"xi0 = {r.xi0:.2f}); Hunt on H0 = {r.H0:.3f} m: {r.R_hunt:.3f} m ({100 * r.error_hunt:+.1f} %), "
              f"non-breaking limit {r.R_nonbreaking:.3f} m, SPM {r.R_spm:.3f} m ({100 * r.error_spm:+.1f} %); "
              f"valid here: {valid} ({100 * r.error_reference:+.1f} %)")
        if k == 0:
            _sheet_line(name, r)
        if r.R_above_mean_level is not None:
            print(f"tsph: run-up {name} above the mean level at the toe gauge ({r.mean_level_toe:+.3f} m): "
                  f"R = {r.R_above_mean_level:.3f} m ({100 * r.error_reference_above_mean_level:+.1f} % against {valid})")


def _sheet_line(name: str, r) -> None:
    """An `edge` gauge's sheet beyond its wire at the waves' maxima (tsph.observe.swash): how much
    of the swash tongue its R leaves out, and how many particle rows thick that is."""
    if r.sheet_length is None:
        return
    span = lambda values, f: (f(min(values)) if min(values) == max(values)  # noqa: E731
                              else f"{f(min(values))}-{f(max(values))}")
    at = "the maximum" if len(r.sheet_length) == 1 else f"the {len(r.sheet_length)} waves' maxima"
    thick = [t for t in r.sheet_thickness if t is not None]
    if not thick:
        print(f"tsph: run-up {name}: at {at} no sheet ran on beyond the {r.wire_depth:g} m wire")
        return
    rows = f" ({span([t / r.dp for t in thick], lambda x: f'{x:.2g}')} particle rows)" if r.dp else ""
    print(f"tsph: run-up {name}: beyond the {r.wire_depth:g} m wire at {at} the swash ran on as a sheet "
          f"{span(r.sheet_length, lambda x: f'{x:.2f}')} m long, {span(thick, lambda x: f'{x:.3f}')} m thick{rows}, "
          f"{span(r.sheet_mass, lambda x: f'{x:.0f}')} kg per metre of flume; its tip up to "
          f"{max(r.sheet_tip):.3f} m above the still water (the diagnostic gauges read that sheet)")

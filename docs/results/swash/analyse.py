"""Each wave's run-up read by run-up wires at several depths and by the top particle, with the
swash sheet beyond the edge, from the runs' snapshots.

    python docs/results/swash/analyse.py RUN_DIR... > docs/results/swash/swash.csv

Each run folder (written by `tsph run ... --set output.snapshot_interval=S`) is measured again on
its snapshots (tsph.observe.snapshots): the `edge` gauge (tsph.observe.swash) at the wire depths
DEPTHS (fractions of the wave height H), and `top_particle`, and the 0.05 H wire's tip record (the
bed's elevation where the water touching the slope ends, on the gauge's datum: a wire at depth
0; the "tip" rows).  Each record's waves are its own maxima, as a run's validation finds them
(`tsph.analysis.runup.wave_maxima`; wave 0 the paddle's ramp wave): a wave that meets a larger
one's backwash may be counted in one run and not in another.  A solitary wave's: its largest
value.  At a wire's maximum the row gives the sheet beyond its edge: length along the slope, mean thickness, mass per metre of flume width, the tip; at the top
particle's, the same of the film it stands on: every particle touching the slope between the
0.05 H wire's edge and the bed under the top particle.  The walls
are watched on the same snapshots (tsph.observe.containment): fluid particles lost, those that ran
over the beach's top end, those found past a wall's first row (`into_a_wall`, and how deep the
deepest got) and those more than THROUGH dp behind a wall's line or taken out elsewhere.
"""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from tsph.analysis.reanalysis import at_rest
from tsph.analysis.runup import wave_maxima
from tsph.case.sections import case_from_dict
from tsph.observe.containment import OVER_END, THROUGH, Containment
from tsph.observe.probes import make_probes
from tsph.observe.snapshots import load_snapshot, snapshot_files
from tsph.layout.walls import polyline_projection
from tsph.observe.swash import read_swash, slope_water
from tsph.sph.particles import FLUID

DEPTHS = (0.025, 0.05, 0.10, 0.15)  # wire depths [H]
TIP_OF = 0.05  # the waves are found on this wire's tip record


def gauges_of(raw: dict) -> tuple[dict, str]:
    """The run's case with its run-up gauges replaced by the study's."""
    wall = next(p["wall"] for p in raw["output"]["probes"] if p["kind"] == "runup")
    height = raw["wavemaker"]["wave_height"] if raw["wavemaker"]["kind"] != "none" else raw["initial_wave"]["height"]
    probes = [p for p in raw["output"]["probes"] if p["kind"] != "runup"]
    probes += [{"kind": "runup", "name": f"wire_{f:g}H", "wall": wall, "method": "edge", "wet_depth": f * height}
               for f in DEPTHS]
    probes += [{"kind": "runup", "name": "top", "wall": wall, "method": "top_particle", "layer": 2.0}]
    raw["output"]["probes"] = probes
    return raw, height


def measure(run: Path) -> list[dict]:
    raw, height = gauges_of(json.loads((run / "case.json").read_text()))
    done = run / "summary.json"  # a run still going has none yet: its snapshots so far
    summary = json.loads(done.read_text()) if done.exists() else {}
    case = case_from_dict(raw)
    gauges = [p for p in make_probes(case, None, rest=at_rest(case)) if p.spec.kind == "runup"]
    walls = Containment(case)
    wire = next(g for g in gauges if g.name == f"wire_{TIP_OF:g}H")
    top = next(g for g in gauges if g.name == "top")
    film = {}  # t -> (particles, length [m]) touching the slope between the wire's edge and the top particle
    for path in snapshot_files(run):
        t, snap = load_snapshot(path)
        for g in gauges:
            g.record(t, snap)
        walls(t, snap)
        film[t] = _film(wire, top, snap)
    regular = case.wavemaker.kind == "regular"
    excluded = summary.get("excluded", {})
    base = {"run": run.name, "case": case.name, "dp": case.numerics.dp, "h_over_dp": round(case.numerics.h_over_dp, 3),
            "d_over_dp": round(case.depth / case.numerics.dp, 1), "H": height,
            "particles": summary.get("particles", {}).get("total", ""), "wall_s": round(summary.get("wall_time_s", 0)),
            "lost": excluded.get("count", 0), "over_the_top": sum(e.how == OVER_END for e in walls.escapes),
            "into_a_wall": sum(e.how == "behind a wall" for e in walls.escapes), "deepest_dp": round(max(walls.deepest.values(), default=0.0), 2),
            "through_a_wall": len(walls.through(THROUGH))}
    rows = []
    tip = wire.table()[:, [0, 2]]  # its tip's record: a wire at depth 0
    for g, tab in [(g, g.table()) for g in gauges] + [(None, tip)]:
        if regular:  # each record's own maxima, as the run's validation finds them (wave 0: the ramp wave)
            peaks = [t for t, _ in wave_maxima(tab[:, 0], tab[:, 1], case.wavemaker.period)]
        else:
            peaks = [float(tab[int(np.nanargmax(tab[:, 1])), 0])]
        rows += [_row(base, case, g, top, film, tab, k, t_peak) for k, t_peak in enumerate(peaks)]
    return rows


def _row(base: dict, case, gauge, top, film: dict, tab: np.ndarray, k: int, t_peak: float) -> dict:
    """One wave's run-up read by one gauge (None: the tip record), with the sheet beyond a wire's
    edge or the film under the top particle at that moment."""
    at = tab[int(np.argmin(np.abs(tab[:, 0] - t_peak)))]
    edge = gauge is not None and gauge.spec.method == "edge"
    row = {**base, "gauge": gauge.name if gauge else "tip", "wire_depth": gauge.wet_depth if edge else "",
           "wave": k, "t_peak": round(at[0], 3), "R": round(at[1], 5)}
    dp = case.numerics.dp
    if edge:
        tip_z, length, thickness, mass = at[2:6]
        row.update(sheet_length=round(length, 4), sheet_thickness=round(thickness, 5) if math.isfinite(thickness) else "",
                   sheet_thickness_dp=round(thickness / dp, 2) if math.isfinite(thickness) else "",
                   sheet_mass=round(mass, 2), tip=round(tip_z, 5))
    if gauge is top:
        n, length = film[at[0]]
        row.update(sheet_length=round(length, 4), sheet_mass=round(case.physics.rho0 * n * dp**2, 2),
                   sheet_thickness=round(n * dp**2 / length, 5) if length > 0 else "",
                   sheet_thickness_dp=round(n * dp / length, 2) if length > 0 else "")
    return row


def _film(wire, top, snap) -> tuple[int, float]:
    """The water touching the slope between the wire's edge and the top particle the gauge read:
    how many particles, over how long a stretch (0, 0 where the top is not above
    the edge)."""
    pos = snap["pos"][snap["kind"] == FLUID]
    water = slope_water(wire.points, pos, wire.dp)
    swash = read_swash(water, wire.wet_depth, wire.radius)
    if swash is None or not math.isfinite(top.rows[-1][1]):
        return 0, 0.0
    i = top.top_particle_index(pos)
    arc_top = float(polyline_projection(top.points, pos[i:i + 1])[3][0]) + 0.5 * top.dp
    on = water.touch_arcs[(water.touch_arcs > swash.edge - 0.5 * wire.dp) & (water.touch_arcs < arc_top)]
    return len(on), max(arc_top - swash.edge, 0.0)


def main(folders: list[str]) -> None:
    writer = None
    fields = None
    for run in sorted(Path(f) for f in folders):
        for row in measure(run):
            if writer is None:
                fields = list(row) + [k for k in ("sheet_length", "sheet_thickness", "sheet_thickness_dp",
                                                  "sheet_mass", "tip") if k not in row]
                writer = csv.DictWriter(sys.stdout, fieldnames=fields)
                writer.writeheader()
            writer.writerow(row)
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])

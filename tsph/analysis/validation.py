"""Validation against published data shipped in tsph/data (citations in the CSV headers)."""
from __future__ import annotations

import math
from importlib import resources

import numpy as np

from ..observe.probes import wave_height
from .reflection import SAMPLES_PER_PERIOD, separate
from ..result import Validation
from .runup import references, runup_summary, solitary_runup, travel_time


def data_text(*parts: str) -> str:
    """A file shipped in tsph/data (`parts`: its path below it)."""
    return resources.files("tsph").joinpath("data", *parts).read_text()


def read_table(text: str) -> tuple[list[str], np.ndarray]:
    """(column names without units, values) of a CSV with '#' comment lines (its citation) and one
    header line."""
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    names = [c.split("[")[0].strip() for c in rows[0].split(",")]
    return names, np.array([[float(v) for v in ln.split(",")] for ln in rows[1:]], dtype=float)


def load_reference(name: str) -> np.ndarray:
    """The values of the reference table tsph/data/<name>.csv."""
    return read_table(data_text(f"{name}.csv"))[1]


def wall_slope(points) -> float:
    """tan(beta) of the wall a run-up gauge reads: its rise over its run between its ends."""
    (x0, y0), (x1, y1) = points[0], points[-1]
    return (y1 - y0) / (x1 - x0)


def martin_moyce_front_error(t: np.ndarray, x_front: np.ndarray, a: float, g: float,
                             x_max: float, gate_shift: float) -> dict:
    """RMS error of the surge front against Martin & Moyce (1952), in column widths a.

    Dimensionless time T = t sqrt(2g/a) and front Z = x/a.  The data's T is compared without a
    shift and with the customary gate shift (the experiment's gate is lifted, so its front lags:
    the data point at T is compared with the simulation at T - shift).  Points beyond the far
    wall (Z a >= x_max) or outside the simulated time are left out."""
    ref = load_reference("martin_moyce_1952_front")
    T_sim, Z_sim = t * math.sqrt(2.0 * g / a), x_front / a
    out = {"reference": "Martin & Moyce (1952), Table 2", "unit": "column widths a", "column_width_m": a}
    for label, shift in (("no_shift", 0.0), ("gate_shift", gate_shift)):
        T_ref, Z_ref = ref[:, 0] - shift, ref[:, 1]
        use = (Z_ref * a < x_max) & (T_ref >= T_sim[0]) & (T_ref <= T_sim[-1])
        if not np.any(use):
            out[label] = {"rms_Z": None, "points": 0, "shift_T": shift}
            continue
        dz = np.interp(T_ref[use], T_sim, Z_sim) - Z_ref[use]
        out[label] = {"rms_Z": float(np.sqrt(np.mean(dz**2))), "max_abs_Z": float(np.max(np.abs(dz))),
                      "points": int(use.sum()), "shift_T": shift}
    return out


def validate(case, probes) -> Validation:
    """What a run's probe records say against the references its case names: the surge front
    against Martin & Moyce, run-up against Hunt and SPM, the gauges' wave heights."""
    out = _runup_validation(case, probes)
    v = case.validation
    if v.reference == "martin_moyce_1952":
        front = next((p for p in probes if p.spec.kind == "surge_front"), None)
        if front is None or len(front.rows) < 2:
            out = {"front_error": "no surge_front probe data"}
        else:
            tab = front.table()
            x_max = max(pt[0] for w in case.geometry.walls for pt in w.points)
            out["front_error"] = martin_moyce_front_error(
                tab[:, 0], tab[:, 1], v.column_width, case.physics.gravity, x_max, v.gate_shift)
    return Validation.from_dict(out, strict=True)  # every key measured is declared in tsph.result


def _runup_validation(case, probes) -> dict:
    """Run-up against its references for regular waves, the gauges' measured wave heights and,
    from three or more gauges over the paddle's flat bed, the incident and reflected waves
    (tsph.analysis.reflection); the references then take the measured incident height (the target's
    stay beside them, `on_target`).  Run-up is read per wave, from the record's own maxima,
    the ramp waves left out (tsph.analysis.runup.runup_summary).  A gauge's record is analysed from when
    fully developed waves can be there: the ramp-in and the travel from the paddle at the group
    velocity, and one more period, for the first full wave to pass it whole."""
    wm, out = case.wavemaker, {}
    if wm.kind in ("solitary", "csv") or case.initial_wave.kind == "solitary":
        return _single_wave_validation(case, probes)
    if wm.kind != "regular":
        return out
    g, depth = case.physics.gravity, case.paddle_depth
    t_ramp = wm.ramp_periods * wm.period
    height = wm.wave_height

    def developed_from(x: float) -> float:
        """When fully developed waves can be at station x: the ramp-in, the travel from the
        paddle at the group velocity, and one more period."""
        return t_ramp + travel_time(wm.x0, x, wm.period, depth, g) + wm.period

    array = _gauge_array(case, probes)
    if array is not None:
        t, eta, x = array
        sep = separate(t, eta, x, wm.period, depth, developed_from(float(x.max())), g=g)
        out["reflection"] = {**sep, "gauges_x": x.tolist(), "H_target": wm.wave_height}
        if sep["periods"] > 0 and math.isfinite(sep["H_incident"]):
            height = sep["H_incident"]
    toe_level = None  # the mean level at the array's gauge nearest the beach
    if array is not None:
        toe = int(np.argmax(array[2]))
        toe_level = _mean_level(array[0], array[1][toe], developed_from(float(array[2][toe])), wm.period)
    for probe in probes:
        tab = probe.table()
        if probe.spec.kind == "wave_gauge" and len(tab):
            t_from = developed_from(probe.spec.x)
            out.setdefault("wave_height", {})[probe.name] = {
                "H_measured": wave_height(tab[:, 0], tab[:, 1], t_from), "H_target": wm.wave_height,
                "from_t": t_from, "mean_level": _mean_level(tab[:, 0], tab[:, 1], t_from, wm.period)}
        if probe.spec.kind == "runup" and len(tab):
            slope = wall_slope(probe.points)
            run = runup_summary(tab[:, 0], tab[:, 1], height, wm.period, depth, slope, math.ceil(wm.ramp_periods), g)
            if toe_level is not None and run["R"] is not None:
                above = run["R"] - toe_level
                run.update(mean_level_toe=toe_level, R_above_mean_level=above,
                           error_reference_above_mean_level=above / run["R_reference"] - 1.0)
            on_target = references(wm.wave_height, wm.period, depth, slope, g)
            first = run["ramp_waves"][0] if run["ramp_waves"] else None
            out.setdefault("runup", {})[probe.name] = {
                **run, **_sheet_at(probe, tab, run.get("wave_times") or []),
                "height_from": "incident (measured)" if height != wm.wave_height else "target",
                "on_target": on_target,
                "error_on_target": run["R"] / on_target["R_reference"] - 1.0 if run["R"] is not None else None,
                "R_first": first,  # the first wave: on a dry beach, free of reflections
                "error_first_on_target": first / on_target["R_reference"] - 1.0 if first is not None else None}
    return out


def _mean_level(t: np.ndarray, eta: np.ndarray, t_from: float, period: float) -> float | None:
    """The mean of a gauge's surface elevation over the whole periods from t_from (None: not
    one).  A closed flume's beach holds water above the still level in its swash and wave
    set-up; the water comes from the flat bed, whose mean level drops by as much over a
    short flume, so run-up from the still level reads low by it (docs/results/seven_cases)."""
    good = np.isfinite(eta)
    t, eta = t[good], eta[good]
    periods = math.floor((t[-1] - t_from) / period + 1e-9) if len(t) else 0
    if periods < 1 or t_from < t[0]:
        return None
    grid = t_from + np.arange(periods * SAMPLES_PER_PERIOD) * (period / SAMPLES_PER_PERIOD)
    return float(np.mean(np.interp(grid, t, eta)))


def _single_wave_validation(case, probes) -> dict:
    """A solitary wave (a paddle's or laid at t = 0) or any motion from a time series: each gauge's
    measured height (a solitary wave's is its crest above the still level; a series' its largest
    crest to its deepest trough) and the largest run-up, R/H on the solitary wave's target height."""
    wm, iw, out = case.wavemaker, case.initial_wave, {}
    target = wm.wave_height if wm.kind == "solitary" else iw.height if iw.kind == "solitary" else None
    depth = case.initial_wave_depth if iw.kind == "solitary" else case.depth
    for probe in probes:
        tab = probe.table()
        if not len(tab):
            continue
        t, v = tab[:, 0], tab[:, 1]
        good = np.isfinite(v)
        if probe.spec.kind == "wave_gauge" and np.any(good):
            crest = int(np.argmax(np.where(good, v, -np.inf)))
            height = float(v[crest]) if target is not None else float(np.nanmax(v) - np.nanmin(v))
            out.setdefault("wave_height", {})[probe.name] = {
                "H_measured": height, "H_target": target, "t_crest": float(t[crest]), "from_t": float(t[0])}
        if probe.spec.kind == "runup":
            r_max = float(np.nanmax(v)) if np.any(good) else None
            run = {"R": r_max, "R_max": r_max, "waves": 1 if r_max is not None else 0, "reference": None,
                   "t_max": float(t[int(np.nanargmax(v))]) if r_max is not None else None,
                   "R_over_H": r_max / target if (r_max is not None and target) else None, "H": target,
                   "max_at_end": bool(r_max is not None and int(np.nanargmax(v)) >= np.flatnonzero(good)[-1])}
            slope = wall_slope(probe.points)
            if target and slope > 0:  # a solitary wave on a plane beach: Synolakis' law where it holds
                law, holds = solitary_runup(target, depth, slope)
                run.update(d=depth, slope=slope, R_synolakis=law)
                if holds:
                    run.update(reference="synolakis", R_reference=law,
                               error_reference=r_max / law - 1.0 if r_max is not None else None)
            out.setdefault("runup", {})[probe.name] = {**run, **_sheet_at(probe, tab, [run["t_max"]] if r_max is not None else [])}
    return out


def _sheet_at(probe, tab: np.ndarray, times: list[float]) -> dict:
    """An `edge` gauge's wire depth and its diagnostic columns (the sheet beyond the wire) at the
    samples of `times` (its waves' maxima); nothing for a gauge without them."""
    if not probe.diagnostics:
        return {}
    rows = [tab[int(np.argmin(np.abs(tab[:, 0] - t)))] for t in times]
    column = {name: k for k, name in enumerate(probe.columns)}
    pick = lambda name: [float(v) if math.isfinite(v := row[column[name]]) else None for row in rows]  # noqa: E731
    return {"wire_depth": probe.wet_depth, "dp": probe.dp, "sheet_tip": pick("tip"), "sheet_length": pick("sheet_length"),
            "sheet_thickness": pick("sheet_thickness"), "sheet_mass": pick("sheet_mass")}


def _bed_under(case, x: float) -> float:
    """Elevation of the highest wall under the still water at station x (-inf: none)."""
    bed = -math.inf
    for wall in case.geometry.walls:
        for (x0, y0), (x1, y1) in zip(wall.points[:-1], wall.points[1:]):
            if min(x0, x1) <= x <= max(x0, x1) and x0 != x1:
                y = y0 + (y1 - y0) * (x - x0) / (x1 - x0)
                if y <= case.still_level:
                    bed = max(bed, y)
    return bed


def _gauge_array(case, probes):
    """(t, eta[p], x) of the wave gauges standing over the flat bed at the paddle's depth, if
    three or more do (on their common times), else None."""
    depth, tables, x = case.paddle_depth, [], []
    for probe in probes:
        if probe.spec.kind == "wave_gauge" and abs(case.still_level - _bed_under(case, probe.spec.x) - depth) \
                < 1e-6 * max(depth, 1.0):
            tab = probe.table()
            if len(tab) > 1:
                tables.append(tab)
                x.append(probe.spec.x)
    if len(tables) < 3:
        return None
    n = min(len(tab) for tab in tables)
    return tables[0][:n, 0], np.array([tab[:n, 1] for tab in tables]), np.array(x, float)

"""Laboratory benchmarks: the measured records shipped in tsph/data, and the metrics that compare
a finished run with them, named as the benchmark literature names them (Synolakis et al. 2007,
NOAA Tech. Memo. OAR PMEL-135: the maximum run-up error, each gauge's first-peak height and
arrival time, the normalised RMS over the record).

* Composite beach A, B, C (Briggs, Synolakis, Kanoglu & Green 1996, in *Long-Wave Runup Models*,
  Yeh, Liu & Synolakis eds., Benchmark Problem 3; NTHMP problem 5): as the benchmark prescribes,
  forced at gauge 4 by its measured record (`composite_beach_C`), or the whole flume from the
  paddle following its measured trajectory (`composite_beach_C_flume`); both on the laboratory
  clock (`[wavemaker] start` is that clock at t = 0), so the gauges compare on the same clock,
  with no shift and no scale.  A simulated gauge is zeroed on its own reading while the forcing
  is still at rest (as a laboratory zeroes its gauges in still water); nothing else is done to it.
* Synolakis (1987), non-breaking solitary wave on 1:19.85: the run-up against the measured R/d
  and the analytical law R/d = 2.831 sqrt(cot beta) (H/d)^(5/4); the profiles' t = 0 is when the
  crest stands L before the toe, where the benchmark lays it (the initial wave's crest there, or
  Goring's paddle's wave arrived there: `solitary_clock`).
* The dam break against Martin & Moyce (1952): `tsph.analysis.validation.martin_moyce_front_error`.

The module reads run folders (their CSVs and summary.json) and never runs anything itself: the
runs are `tsph.studies.validate`'s.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..wavemaker import REST_FRACTION
from .runup import solitary_runup
from .validation import data_text, read_table

SMOOTH_BED_F = 0.005  # f of the laboratory flumes' smooth beds (glass, painted steel), docs/validation.md:
                      # tau = 1/2 rho f U^2 with f = 2 g n^2 / D^(1/3), Manning's n = 0.010 of glass and
                      # 0.012 of coated steel (Chow 1959, Table 5-6), at the flumes' depth D ~ 0.1 m:
                      # f = 0.0042-0.0061 (0.0072-0.010 in a 2 cm swash)
FIRST_PEAK_FRACTION = 0.5  # a record's first peak: the top of its first excursion above this share of its maximum

# Composite beach: the measured maximum run-up on the wall (Briggs et al. 1996, Table 1) [m]
COMPOSITE_RUNUP = {"A": 0.0274, "B": 0.4572, "C": 0.2743}
COMPOSITE_MEASURED_H_OVER_D = {"A": 0.039, "B": 0.264, "C": 0.696}
COMPOSITE_GAUGES = ("G4", "G5", "G6", "G7", "G8", "G9", "G10")
COMPOSITE_JUDGED = ("G5", "G6", "G7", "G8", "G9", "G10")  # the gauges the targets name (G4 is the incident one)
COMPOSITE_CLIPPED = {("B", "G10"): 0.05334}  # [m] a record flat at its maximum over both crests (275.75-275.90 s,
                                             # 276.50-276.80 s, 11 samples) while G9 reads 8.1 cm: the gauge's
                                             # range, so its first peak is a lower bound and judges no height
PADDLE_AT_REST = 0.001  # [m] the paddle has left rest once its record moved this far (it steps by 0.3 mm at rest)
TARGETS = {"runup": 0.10, "peak_height": 0.10, "arrival_s": 0.1}


def composite_gauges(case: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Gauge name -> (t on the laboratory clock [s], eta [m]) measured in case A, B or C."""
    names, data = read_table(data_text("composite_beach_bp5", f"gauges_{case}.csv"))
    return {name: (data[:, 0], data[:, j]) for j, name in enumerate(names) if j > 0}


# ----------------------------------------------------------------------------- metrics
def first_peak(t: np.ndarray, eta: np.ndarray, fraction: float = FIRST_PEAK_FRACTION) -> tuple[float, float]:
    """(time, height) of a record's first peak: the highest sample of its first excursion above
    `fraction` of the record's maximum (so a later, higher reflection is not the first wave's,
    nor a ripple before it).  NaNs are skipped; (nan, nan) for a record without a positive value."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    ok = np.isfinite(eta)
    t, eta = t[ok], eta[ok]
    if len(eta) == 0 or np.max(eta) <= 0:
        return math.nan, math.nan
    above = eta >= fraction * np.max(eta)
    start = int(np.argmax(above))
    stop = start + (int(np.argmin(above[start:])) if not above[start:].all() else len(eta) - start)
    k = start + int(np.argmax(eta[start:stop]))
    if 0 < k < len(eta) - 1:  # the parabola through the three samples around the top
        a, b, c = eta[k - 1], eta[k], eta[k + 1]
        den = a - 2 * b + c
        if den < 0:
            s = 0.5 * (a - c) / den
            return float(t[k] + s * (t[k + 1] - t[k - 1]) / 2), float(b - 0.25 * (a - c) * s)
    return float(t[k]), float(eta[k])


def normalised_rms(t_sim: np.ndarray, eta_sim: np.ndarray, t_ref: np.ndarray, eta_ref: np.ndarray) -> float:
    """RMS of simulated minus measured over the measured samples the simulation covers, divided by
    the measured record's range (max - min): the NRMSE of the benchmark literature.  NaN when they
    share no time."""
    ok = np.isfinite(eta_sim)
    t_sim, eta_sim = np.asarray(t_sim, float)[ok], np.asarray(eta_sim, float)[ok]
    if len(t_sim) < 2:
        return math.nan
    use = (t_ref >= t_sim[0]) & (t_ref <= t_sim[-1])
    if use.sum() < 2:
        return math.nan
    ref = eta_ref[use]
    diff = np.interp(t_ref[use], t_sim, eta_sim) - ref
    span = float(ref.max() - ref.min())
    return float(np.sqrt(np.mean(diff**2)) / span) if span > 0 else math.nan


def compare_record(t_sim, eta_sim, t_ref, eta_ref) -> dict:
    """One gauge: measured and simulated first peaks, the height error (relative), the arrival
    error (simulated minus measured) and the NRMSE over the shared window."""
    t_ref, eta_ref = np.asarray(t_ref, float), np.asarray(eta_ref, float)
    t_sim, eta_sim = np.asarray(t_sim, float), np.asarray(eta_sim, float)
    window = (t_ref >= t_sim[0]) & (t_ref <= t_sim[-1]) if len(t_sim) else np.zeros(len(t_ref), bool)
    tm, hm = first_peak(t_ref[window], eta_ref[window])
    if not window.any() or np.max(eta_ref[window]) < FIRST_PEAK_FRACTION * np.max(eta_ref):
        tm, hm = math.nan, math.nan  # the run ends before the measured wave has come
    ts, hs = first_peak(t_sim, eta_sim)
    return {"measured_peak_m": hm, "measured_arrival_s": tm, "peak_m": hs, "arrival_s": ts,
            "peak_error": hs / hm - 1.0 if hm and math.isfinite(hm) else math.nan,
            "arrival_error_s": ts - tm, "nrmse": normalised_rms(t_sim, eta_sim, t_ref, eta_ref),
            "window_s": [float(t_ref[window][0]), float(t_ref[window][-1])] if window.any() else None}


# ----------------------------------------------------------------------------- run folders
def read_probe(run_dir: Path, name: str) -> np.ndarray:
    """A probe's CSV of a run folder (two header lines: its description and the column names)."""
    path = Path(run_dir) / f"{name}.csv"
    return np.loadtxt(path, delimiter=",", skiprows=2, ndmin=2)


def _case_json(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / "case.json").read_text())


def composite_beach(run_dir: Path) -> dict:
    """A composite-beach run (forced at G4 or from the paddle) against the measurements of its
    case (A, B or C): the wall run-up, and the gauges on the laboratory clock (the run's t +
    wavemaker.start)."""
    case = _case_json(run_dir)
    which = case["validation"]["reference"].rsplit("_", 1)[-1]  # composite_beach_bp5_C -> C
    wm = case["wavemaker"]
    start = 0.0 if wm.get("start") is None else float(wm["start"])
    measured = composite_gauges(which)
    if wm["kind"] == "gauge":  # the forcing leaves rest where the absorber reads its still level
        t4, eta4 = measured["G4"][0], np.abs(measured["G4"][1] - wm.get("offset", 0.0))
        moves = t4[np.nonzero((eta4 > REST_FRACTION * eta4.max()) & (t4 >= start))[0][0]]
    else:
        paddle_t, paddle_x = _paddle_record(which)
        moves = paddle_t[np.nonzero(np.abs(paddle_x - paddle_x[0]) > PADDLE_AT_REST)[0][0]]
    gauges = {}
    for name in COMPOSITE_GAUGES:
        try:
            rec = read_probe(run_dir, name)
        except OSError:
            continue
        t = rec[:, 0] + start
        rest = t < moves
        zero = float(np.nanmean(rec[rest, 1])) if rest.any() else 0.0
        eta = rec[:, 1] - zero
        clipped = COMPOSITE_CLIPPED.get((which, name))
        gauges[name] = {**compare_record(t, eta, *measured[name]), "zero_m": zero,
                        "judged": name in COMPOSITE_JUDGED, "clipped_m": clipped,
                        "height_judged": name in COMPOSITE_JUDGED and clipped is None, "t": t, "eta": eta}
    runup = read_probe(run_dir, "runup")
    r = zeroed_runup(runup[:, 1])
    k = int(np.nanargmax(r)) if np.any(np.isfinite(r)) else None
    r_max = float(r[k]) if k is not None else math.nan
    measured_r = COMPOSITE_RUNUP[which]
    out = {"benchmark": case["name"], "which": which, "forcing": wm["kind"], "measured_runup_m": measured_r,
           "runup_m": r_max,
           "runup_time_s": float(runup[k, 0] + start) if k is not None else math.nan,
           "runup_error": r_max / measured_r - 1.0, "gauges": gauges, "clock_start_s": start,
           "paddle_moves_s": float(moves), "runup_t": runup[:, 0] + start, "runup": r}
    out["targets"] = composite_targets(out)
    return out


def zeroed_runup(r: np.ndarray) -> np.ndarray:
    """A run-up record less its first sample, the water at rest (tsph.observe.probes zeroes a run-up
    gauge so; a run recorded before that reads its offset at rest in the first sample)."""
    r = np.asarray(r, float)
    return r - r[0] if len(r) and math.isfinite(r[0]) else r


def composite_targets(result: dict) -> dict:
    """Which of the TARGETS a composite-beach result meets: wall run-up within 10 %, the
    first peak at G5-G10 within 10 % in height (where the measured record is not clipped) and
    0.1 s in arrival."""
    judged = [g for name, g in result["gauges"].items() if g["judged"]]
    heights = [abs(g["peak_error"]) <= TARGETS["peak_height"] for g in judged if g["height_judged"]]
    arrivals = [abs(g["arrival_error_s"]) <= TARGETS["arrival_s"] for g in judged]
    return {"runup": abs(result["runup_error"]) <= TARGETS["runup"],
            "peak_heights": f"{sum(heights)}/{len(heights)}", "arrivals": f"{sum(arrivals)}/{len(arrivals)}",
            "all": bool(abs(result["runup_error"]) <= TARGETS["runup"] and all(heights) and all(arrivals))}


def _paddle_record(which: str) -> tuple[np.ndarray, np.ndarray]:
    names, data = read_table(data_text("composite_beach_bp5", "paddle_abc.csv"))
    return data[:, 0], data[:, names.index(f"case_{which}")]


# ----------------------------------------------------------------------------- Synolakis (1987)
SYNOLAKIS_COT_BETA = 19.85


def synolakis_law(h_over_d: float, cot_beta: float = SYNOLAKIS_COT_BETA) -> float:
    """Synolakis' (1987) run-up law of non-breaking solitary waves, R/d (`tsph.analysis.runup.solitary_runup`)."""
    return solitary_runup(h_over_d, 1.0, 1.0 / cot_beta)[0]


def synolakis_measured(h_over_d: float) -> float:
    """The measured R/d nearest H/d among Synolakis' non-breaking runs (mean of those at that H/d)."""
    _, data = read_table(data_text("synolakis_1987", "runup_nonbreaking.csv"))
    near = np.abs(data[:, 0] - h_over_d) <= 0.0015
    return float(np.mean(data[near, 1])) if near.any() else math.nan


def solitary_clock(height: float, depth: float, crest_x: float, paddle_x: float, g: float = 9.81) -> float:
    """Simulation time at which the crest of Goring's solitary wave (tsph.wavemaker.solitary_motion,
    whose crest passes the paddle's mid-stroke at t = (S/2 + 3.8/K) / c) stands at `crest_x`,
    travelling at c = sqrt(g (d + H)) over the flat bed: the profiles' t = 0."""
    k = math.sqrt(3.0 * height / (4.0 * depth**3))
    c = math.sqrt(g * (depth + height))
    stroke = 2.0 * height / (k * depth)
    return (0.5 * stroke + 3.8 / k + (crest_x - paddle_x - 0.5 * stroke)) / c


SYNOLAKIS_CREST = 0.6  # [m] where the crest stands at the profiles' t = 0: L = d arccosh(sqrt 20) / gamma before
                       # the toe (x = 6.148 m), NTHMP benchmark 4's X1 (2 d from a Goring paddle at x = 0)


def synolakis_profiles(run_dir: Path, depth: float, height: float, t0: float, g: float = 9.81) -> list[dict]:
    """The run's surface at the measured profiles' times (t/T = 30 ... 70, T = sqrt(d/g), t = 0 at
    the run's `t0`), read from its gauges p00-p20 at x/d = 0 ... 20, against the measured profile
    there: the RMS of the difference in units of H."""
    names, data = read_table(data_text("synolakis_1987", "profiles_Hd0.0185.csv"))
    period = math.sqrt(depth / g)
    gauges = []
    for k in range(21):
        try:
            gauges.append((k, read_probe(run_dir, f"p{k:02d}")))
        except OSError:
            continue
    out = []
    for tt in np.unique(data[:, 0]):
        at = t0 + tt * period
        if not gauges or at > gauges[0][1][-1, 0]:
            continue
        x_d = np.array([k for k, _ in gauges], float)
        sim = np.array([np.interp(at, rec[:, 0], np.nan_to_num(rec[:, 1], nan=0.0)) for _, rec in gauges]) / depth
        meas = data[data[:, 0] == tt]
        order = np.argsort(meas[:, 1])
        ref = np.interp(x_d, meas[order, 1], meas[order, 2])
        out.append({"t_over_T": float(tt), "t_s": at, "x_over_d": x_d.tolist(), "eta_over_d": sim.tolist(),
                    "measured_x_over_d": meas[order, 1].tolist(), "measured_eta_over_d": meas[order, 2].tolist(),
                    "rms_over_H": float(np.sqrt(np.mean((sim - ref) ** 2)) / (height / depth))})
    return out


def synolakis_wave(case: dict, g: float = 9.81) -> tuple[float, float, float, str]:
    """(H, d, the profiles' t = 0 on the run's clock, the wave's source) of a Synolakis run: its
    initial wave (t = 0 when its crest stands where the benchmark lays it, SYNOLAKIS_CREST) or
    Goring's paddle (`solitary_clock`)."""
    iw = case.get("initial_wave") or {}
    if iw.get("kind") == "solitary":
        depth = iw.get("depth")
        if depth is None:
            water = case["geometry"]["water"][0]["box"]
            depth = water[3] - water[1]
        celerity = math.sqrt(g * (depth + iw["height"]))
        return iw["height"], depth, (SYNOLAKIS_CREST - iw["crest"]) / celerity, "initial wave"
    wm = case["wavemaker"]
    return (wm["wave_height"], wm["depth"], solitary_clock(wm["wave_height"], wm["depth"], SYNOLAKIS_CREST, wm["x0"], g),
            "Goring's paddle")


def synolakis(run_dir: Path) -> dict:
    """A Synolakis run: its maximum run-up against the measured R/d and the analytical law, and
    its surface profiles against the measured ones (`synolakis_profiles`)."""
    case = _case_json(run_dir)
    g = case["physics"]["gravity"]
    height, depth, t0, source = synolakis_wave(case, g)
    h_over_d = height / depth
    runup = read_probe(run_dir, "runup")
    r = zeroed_runup(runup[:, 1])
    r_max = float(np.nanmax(r)) if np.any(np.isfinite(r)) else math.nan
    law, lab = synolakis_law(h_over_d), synolakis_measured(h_over_d)
    return {"benchmark": "synolakis_solitary", "H_over_d": h_over_d, "runup_m": r_max, "runup_over_d": r_max / depth,
            "measured_runup_over_d": lab, "law_runup_over_d": law, "runup_error": r_max / depth / lab - 1.0,
            "law_error": r_max / depth / law - 1.0, "dp": case["numerics"]["dp"], "wave_from": source,
            "H_over_dp": height / case["numerics"]["dp"], "profiles_t0_s": t0,
            "runup_t": runup[:, 0], "runup": r,
            "profiles": synolakis_profiles(run_dir, depth, height, t0, g)}

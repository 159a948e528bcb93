"""The propagation benchmark's measure (`tsph validate propagation`): a run of a case whose
[initial_wave] is a solitary wave on a flat bed, against the steady wave it was laid from
(tsph.solitary) and the loss a laboratory's wave has (Keulegan 1948, bed only, water's
viscosity).

From the run folder: each wave gauge's record gives the crest (its highest sample), when it
passed (the parabola through the three samples around it) and how long the gauge read at least
half the crest; the celerity is the slope of the gauges' positions against those times.  The
snapshots give the surface eta(x) (each dp-wide column's top particle over the still lattice's,
less its median over the tank, so a surface that settles by a fraction of dp everywhere does not
count as the wave), and from it the volume int eta dx and the potential energy rho g/2 int eta^2
dx; the kinetic energy is the particles' (the water is at rest away from the wave).  The
particles' own potential energy is not used: a column settling by dp/50 changes it as much as
the whole wave has.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..case.sections import Numerics, Physics, case_from_dict
from ..layout.initial_wave import initial_wave
from ..layout.geometry import build_particles
from ..observe.snapshots import load_snapshot, snapshot_files
from ..solitary import keulegan_height
from ..sph.particles import FLUID
from .benchmarks import read_probe

WATER_NU = 1.0e-6  # [m^2/s] the laboratory's water, for Keulegan's damping
TARGETS = {"crest": 0.05, "celerity": 0.01, "precision": 0.02}  # issue 44's: after 40 d, at H/dp >= 6
TARGET_DISTANCE = 40.0  # [d] the distance the crest target is read at
PASSED = 0.25  # a gauge whose highest reading is below this fraction of H has not seen the crest


CANDIDATE_FIELDS = (("numerics", "h_over_dp"), ("numerics", "precision"), ("numerics", "shifting"),
                    ("numerics", "integrator"), ("physics", "delta"), ("physics", "density_diffusion"),
                    ("physics", "alpha"))  # what a propagation candidate may set


def off_defaults(case: dict, fields=CANDIDATE_FIELDS) -> dict:
    """Of `fields`, those a run's case tables (its case.json) set away from the schema's
    defaults: name -> value."""
    defaults = {"numerics": Numerics(dp=1.0), "physics": Physics()}
    out = {}
    for section, key in fields:
        default = getattr(defaults[section], key)
        value = case.get(section, {}).get(key, default)
        if value != default:
            out[key] = value
    return out


def run_case(run_dir: Path):
    """The validated case a run folder's case.json holds."""
    return case_from_dict(json.loads((Path(run_dir) / "case.json").read_text()))


def gauge_reading(t: np.ndarray, eta: np.ndarray) -> dict:
    """A passing crest at one gauge: its height (the vertex of the parabola through the highest
    sample and its neighbours), its time (the centroid of the reading's excess over half the crest:
    a symmetric wave's crest time, read from every sample of the passage, not from the one a
    surface a particle row thick quantises) and how long the gauge reads >= half of it."""
    i = int(np.argmax(eta))
    crest, when = float(eta[i]), float(t[i])
    if 0 < i < len(eta) - 1:
        a, b, c = eta[i - 1], eta[i], eta[i + 1]
        bend = a - 2.0 * b + c
        if bend < 0.0:
            shift = 0.5 * (a - c) / bend
            when += shift * float(t[i + 1] - t[i - 1]) / 2.0
            crest = float(b - 0.25 * (a - c) * shift)
    above = eta >= 0.5 * crest
    duration = math.nan
    lo, hi = i, i
    while lo > 0 and above[lo - 1]:
        lo -= 1
    while hi < len(eta) - 1 and above[hi + 1]:
        hi += 1
    if 0 < lo and hi < len(eta) - 1:  # both crossings inside the record, interpolated
        half = 0.5 * crest
        t_up = np.interp(half, [eta[lo - 1], eta[lo]], [t[lo - 1], t[lo]])
        t_down = np.interp(half, [eta[hi + 1], eta[hi]], [t[hi + 1], t[hi]])
        duration = float(t_down - t_up)
        excess = eta[lo:hi + 1] - half
        when = float(np.sum(t[lo:hi + 1] * excess) / np.sum(excess))
    return {"crest_m": crest, "time_s": when, "half_height_s": duration}


def _column_tops(pos: np.ndarray, x0: float, dp: float, ncol: int) -> np.ndarray:
    col = np.floor((pos[:, 0] - x0) / dp).astype(int)
    ok = (col >= 0) & (col < ncol)
    top = np.full(ncol, np.nan)
    np.fmax.at(top, col[ok], pos[ok, 1])
    return top


def propagation(run_dir: Path) -> dict:
    """A finished run of a propagation case against its wave's theory."""
    run_dir = Path(run_dir)
    case = run_case(run_dir)
    wave = initial_wave(case)
    if wave is None:
        raise ValueError(f"{run_dir}: its case has no [initial_wave]")
    d, a0, dp = wave.depth, wave.height, case.numerics.dp
    gauges = []
    for probe in case.output.probes:
        if probe.kind != "wave_gauge" or not (run_dir / f"{probe.name or probe.kind}.csv").is_file():
            continue
        table = read_probe(run_dir, probe.name or probe.kind)
        distance = wave.direction * (probe.x - wave.crest)
        reading = gauge_reading(table[:, 0], table[:, 1])
        gauges.append({"name": probe.name, "x_m": probe.x, "distance_d": distance / d, **reading,
                       "crest_over_H": reading["crest_m"] / a0,
                       "keulegan_over_H": keulegan_height(a0, d, max(distance, 0.0), WATER_NU, g=wave.g) / a0,
                       "t": table[:, 0], "eta": table[:, 1]})
    gauges.sort(key=lambda g: g["distance_d"])
    # the gauges the crest has passed (its highest reading a quarter of the theory's half-height duration
    # before the record's end), away from where it starts
    moving = [g for g in gauges if g["distance_d"] >= 4.9 and g["crest_m"] > PASSED * a0
              and g["time_s"] < g["t"][-1] - 0.25 * wave.half_height_duration]
    celerity = math.nan
    if len(moving) >= 2:
        celerity = wave.direction * float(np.polyfit([g["time_s"] for g in moving], [g["x_m"] for g in moving], 1)[0])
    at = min(moving, key=lambda g: abs(g["distance_d"] - TARGET_DISTANCE)) if moving else None
    return {"benchmark": "propagation", "H_m": a0, "depth_m": d, "H_over_d": a0 / d, "H_over_dp": a0 / dp,
            "d_over_dp": d / dp, "h_over_dp": case.numerics.h_over_dp, "precision": case.numerics.precision,
            "shifting": case.numerics.shifting,
            "celerity_m_s": celerity, "celerity_theory_m_s": wave.celerity,
            "celerity_error": celerity / wave.celerity - 1.0,
            "half_height_theory_s": wave.half_height_duration,
            "gauges": gauges, "target_distance_d": at["distance_d"] if at else math.nan,
            "crest_error": at["crest_over_H"] - 1.0 if at else math.nan,
            "keulegan_error": at["keulegan_over_H"] - 1.0 if at else math.nan,
            **_budget(run_dir, case, wave)}


def _budget(run_dir: Path, case, wave) -> dict:
    """Volume above the still level and energy at each snapshot, against the theory's."""
    files = snapshot_files(run_dir)
    if not files:
        return {"snapshots": []}
    dp, rho, g = case.numerics.dp, case.physics.rho0, case.physics.gravity
    rest = build_particles(case).at_rest()
    still = rest["pos"][rest["kind"] == FLUID]
    x0, ncol = float(still[:, 0].min()) - 0.5 * dp, int(round((still[:, 0].max() - still[:, 0].min()) / dp)) + 1
    still_top = _column_tops(still, x0, dp, ncol)
    mass = rho * dp * dp  # per unit width
    pe_theory, ke_theory = wave.energy(rho)
    rows = []
    for path in files:
        t, snap = load_snapshot(path)
        fluid = snap["kind"] == FLUID
        pos, vel = snap["pos"][fluid], snap["vel"][fluid]
        eta = _column_tops(pos, x0, dp, ncol) - still_top
        eta = np.nan_to_num(eta - np.nanmedian(eta))
        kinetic = 0.5 * mass * float(np.sum(vel * vel))
        potential = 0.5 * rho * g * float(np.sum(eta * eta)) * dp
        rows.append({"t_s": t, "volume_m2": float(np.sum(eta)) * dp, "kinetic_J_m": kinetic,
                     "potential_J_m": potential, "energy_J_m": kinetic + potential})
    e_theory = pe_theory + ke_theory
    return {"snapshots": rows, "volume_theory_m2": wave.volume, "energy_theory_J_m": e_theory,
            "volume_laid_vs_theory": rows[0]["volume_m2"] / wave.volume - 1.0,
            "volume_change": rows[-1]["volume_m2"] / rows[0]["volume_m2"] - 1.0,
            "energy_change": rows[-1]["energy_J_m"] / rows[0]["energy_J_m"] - 1.0,
            "energy_laid_vs_theory": rows[0]["energy_J_m"] / e_theory - 1.0}


# ----------------------------------------------------------------------------- the regular wave
DEVELOPED_AFTER = 1.0  # [T] after the front (at the group velocity) and the ramp the waves at a gauge are developed
def regular_propagation(run_dir: Path) -> dict:
    """A run of a regular wave from the paddle along a flat bed: at each wave gauge the mean
    height of the waves (`period_height`) between the developed wave's arrival (the front at the
    group velocity, + the ramp and DEVELOPED_AFTER periods) and the return of what the far
    end's toe reflects, against the height the paddle is driven for."""
    from ..analysis.runup import group_velocity

    run_dir = Path(run_dir)
    case = run_case(run_dir)
    wm, d, g = case.wavemaker, case.depth, case.physics.gravity
    c_g = group_velocity(wm.period, d, g)
    far = min(w.points[0][0] for w in case.geometry.walls if w.name != "bed") if len(case.geometry.walls) > 1 else math.inf
    gauges = []
    for probe in case.output.probes:
        if probe.kind != "wave_gauge":
            continue
        table = read_probe(run_dir, probe.name)
        t, eta = table[:, 0], table[:, 1]
        start = (probe.x - case.paddle_face) / c_g + (wm.ramp_periods + DEVELOPED_AFTER) * wm.period
        back = (2.0 * far - probe.x - case.paddle_face) / c_g  # the reflection of the front, back here
        height = period_height(t, eta, start, min(back, t[-1]), wm.period)
        gauges.append({"name": probe.name, "x_m": probe.x, "wavelengths": probe.x / _wavelength(wm.period, d, g),
                       "window_s": [float(start), float(min(back, t[-1]))], "height_m": height,
                       "height_error": height / wm.wave_height - 1.0, "t": t, "eta": eta})
    last = gauges[-1] if gauges else None
    first = gauges[0] if gauges else None
    return {"benchmark": "propagation_regular", "H_m": wm.wave_height, "T_s": wm.period, "depth_m": d,
            "H_over_dp": wm.wave_height / case.numerics.dp, "d_over_dp": d / case.numerics.dp,
            "h_over_dp": case.numerics.h_over_dp, "precision": case.numerics.precision,
            "shifting": case.numerics.shifting, "gauges": gauges,
            "height_error": last["height_error"] if last else math.nan,
            "decay": last["height_m"] / first["height_m"] - 1.0 if last and first else math.nan}


def period_height(t: np.ndarray, eta: np.ndarray, start: float, end: float, period: float) -> float:
    """The mean over whole periods from `start` to `end` of each period's highest minus lowest
    reading (NaN without a whole period): the height of a wave whose secondary crests cross the
    mean level, which zero up-crossings would count as waves of their own."""
    heights = []
    k = 0
    while start + (k + 1) * period <= end + 1e-9:
        sel = (t >= start + k * period) & (t < start + (k + 1) * period)
        heights.append(float(eta[sel].max() - eta[sel].min()))
        k += 1
    return float(np.mean(heights)) if heights else math.nan


def _wavelength(period: float, depth: float, g: float) -> float:
    from ..wavemaker import wavenumber

    return 2.0 * math.pi / wavenumber(2.0 * math.pi / period, depth, g)

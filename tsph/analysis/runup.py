"""Reference run-up of regular waves on smooth plane slopes.

* Hunt (1959), in the deep-water form the Coastal Engineering Manual gives (after Battjes
  1974): R/H0 = xi0,  xi0 = tan(beta) / sqrt(H0/L0),  L0 = g T^2 / (2 pi).  H0 is the
  deep-water height: the height H at depth d de-shoaled by linear theory, H0 = H / Ks,
  Ks = sqrt(c_g0 / c_g(d)), c_g0 = g T / (4 pi).  It holds for breaking waves, xi0 below about
  2.3 (HUNT_XI0_MAX); in these flumes (kd = 0.36-0.77) H = 1.16-1.23 H0 and Hunt on H itself
  reads 7-10 % high.
* Non-breaking waves (xi0 beyond Hunt's range): run-up saturates at the standing-wave limit of
  Miche (1951), R/H = sqrt(pi / (2 beta)), beta the slope angle [rad], H the incident height.
* SPM (1984) as automated in the USACE ACES program for smooth slopes (Leenknecht et al. 1992):
  R = C H with plunging C_p = 1.002 xi (xi <= 2), non-breaking
  C_nb = 1.087 sqrt(pi / (2 theta)) + 0.775 Pi, Pi = (H/L) / tanh^3(2 pi d / L) (xi >= 3.5), a
  linear blend for 2 < xi < 3.5; xi on the local height H, L the local wavelength at depth d.
"""
from __future__ import annotations

import math

import numpy as np

from ..wavemaker import wavenumber


def iribarren(height: float, period: float, slope: float, g: float = 9.81) -> float:
    """xi = tan(beta) / sqrt(H / L0); `slope` is tan(beta) (1:10 -> 0.1)."""
    l0 = g * period**2 / (2.0 * math.pi)
    return slope / math.sqrt(height / l0)


def hunt(height: float, period: float, slope: float, g: float = 9.81) -> float:
    """R = xi H for the height given; Hunt's formula proper takes the deep-water H0."""
    return iribarren(height, period, slope, g) * height


HUNT_XI0_MAX = 2.3  # Hunt's formula holds for breaking waves, xi0 below about this


def shoaling_coefficient(period: float, depth: float, g: float = 9.81) -> float:
    """Ks = H / H0 = sqrt(c_g0 / c_g(d)) of linear waves, c_g0 = g T / (4 pi)."""
    return math.sqrt(g * period / (4.0 * math.pi) / group_velocity(period, depth, g))


def nonbreaking_limit(height: float, slope: float) -> float:
    """Miche's (1951) standing-wave run-up R = sqrt(pi / (2 beta)) H of a non-breaking wave."""
    return math.sqrt(math.pi / (2.0 * math.atan(slope))) * height


def solitary_runup(height: float, depth: float, slope: float) -> tuple[float, bool]:
    """Synolakis' (1987, J. Fluid Mech. 185) run-up of a solitary wave on a plane beach,
    R/d = 2.831 sqrt(cot beta) (H/d)^(5/4), and whether it holds: the wave does not break on the
    beach while H/d < 0.818 (cot beta)^(-10/9) (his breaking criterion)."""
    cot = 1.0 / slope
    h = height / depth
    return 2.831 * math.sqrt(cot) * h**1.25 * depth, h < 0.818 * cot ** (-10.0 / 9.0)


def references(height: float, period: float, depth: float, slope: float, g: float = 9.81) -> dict:
    """The reference run-ups of a wave of height H at depth d (the incident height where it
    was measured, else the wave maker's target) and which one is valid: Hunt on H0 where
    xi0 < HUNT_XI0_MAX, else the non-breaking limit; SPM beside them, and Hunt on H itself
    (the form that reads high) for comparison."""
    ks = shoaling_coefficient(period, depth, g)
    h0 = height / ks
    xi0 = iribarren(h0, period, slope, g)
    out = {"H": height, "T": period, "d": depth, "slope": slope, "Ks": ks, "H0": h0, "xi0": xi0,
           "xi": iribarren(height, period, slope, g), "R_hunt": hunt(h0, period, slope, g),
           "R_hunt_on_H": hunt(height, period, slope, g), "R_spm": spm(height, period, depth, slope, g),
           "R_nonbreaking": nonbreaking_limit(height, slope)}
    valid = "hunt" if xi0 < HUNT_XI0_MAX else "nonbreaking"
    return {**out, "reference": valid, "R_reference": out["R_hunt" if valid == "hunt" else "R_nonbreaking"]}


XI0_MARGIN = 0.1  # Hunt's limit is "about" 2.3: a wave within this fraction of it takes both branches' references


def reference_band(height: float, period: float, depth: float, slope: float, g: float = 9.81) -> dict:
    """Every defensible reference run-up of a wave of height H at depth d, and their range: Hunt
    (1959) on H0 and on H where the wave breaks (xi0 below HUNT_XI0_MAX), Miche's non-breaking
    limit on H and on H0 where it does not, both near the switch (within XI0_MARGIN of it), and
    the SPM's (ACES) always.  The references disagree by as much as a +-10 % band, so a run-up is
    judged against the band, not one of them."""
    ref = references(height, period, depth, slope, g)
    xi0, h0 = ref["xi0"], ref["H0"]
    found = {"ACES (SPM 1984)": ref["R_spm"]}
    if xi0 < HUNT_XI0_MAX * (1.0 + XI0_MARGIN):
        found.update({"Hunt on H0": ref["R_hunt"], "Hunt on H": ref["R_hunt_on_H"]})
    if xi0 > HUNT_XI0_MAX * (1.0 - XI0_MARGIN):
        found.update({"Miche on H": nonbreaking_limit(height, slope), "Miche on H0": nonbreaking_limit(h0, slope)})
    return {"xi0": xi0, "H0": h0, "candidates": found, "lo": min(found.values()), "hi": max(found.values())}


def band_error(r: float, band: dict) -> float:
    """How far run-up r lies outside a `reference_band`, relative to the edge it passed (0 inside)."""
    if r < band["lo"]:
        return r / band["lo"] - 1.0
    if r > band["hi"]:
        return r / band["hi"] - 1.0
    return 0.0


def spm(height: float, period: float, depth: float, slope: float, g: float = 9.81) -> float:
    xi = iribarren(height, period, slope, g)
    theta = math.atan(slope)
    length = 2.0 * math.pi / wavenumber(2.0 * math.pi / period, depth, g)
    c_plunging = 1.002 * xi
    pi_term = (height / length) / math.tanh(2.0 * math.pi * depth / length) ** 3
    c_nonbreaking = 1.087 * math.sqrt(math.pi / (2.0 * theta)) + 0.775 * pi_term
    if xi <= 2.0:
        c = c_plunging
    elif xi >= 3.5:
        c = c_nonbreaking
    else:  # linear blend between the two at xi = 2 and xi = 3.5
        w = (xi - 2.0) / 1.5
        c = (1.0 - w) * 1.002 * 2.0 + w * (1.087 * math.sqrt(math.pi / (2.0 * theta)) + 0.775 * pi_term)
    return c * height


def group_velocity(period: float, depth: float, g: float = 9.81) -> float:
    """c_g = (c/2) (1 + 2kd / sinh 2kd) of linear waves."""
    omega = 2.0 * math.pi / period
    k = wavenumber(omega, depth, g)
    return 0.5 * (omega / k) * (1.0 + 2.0 * k * depth / math.sinh(2.0 * k * depth))


def travel_time(x_from: float, x_to: float, period: float, depth: float, g: float = 9.81) -> float:
    """Time for a wave from x_from to x_to over a flat bed of depth d (group velocity)."""
    return max(x_to - x_from, 0.0) / group_velocity(period, depth, g)


def slope_travel_time(x_toe: float, x_shore: float, depth: float, g: float = 9.81) -> float:
    """Up a plane slope from its toe (depth d) to the shoreline: integral dx / sqrt(g h(x))
    = 2 L / sqrt(g d), L the horizontal distance."""
    return 2.0 * max(x_shore - x_toe, 0.0) / math.sqrt(g * depth)


WAVE_WINDOW = 0.4      # [T] a wave's maximum is the record's largest within +- this of it ...
WAVE_SEPARATION = 0.6  # [T] ... and no higher one is this close: a second surge of one wave is no wave's
PROMINENCE = 0.1       # ... and it rises this fraction of its height above the record's floor out of
                       # the dips on both sides: a bump on the sheet a backwash leaves is no wave's


def wave_maxima(t: np.ndarray, r: np.ndarray, period: float) -> list[tuple[float, float]]:
    """(time, R) of each wave's run-up maximum, in time order: from the highest down, a sample
    that is the record's largest within +-WAVE_WINDOW T and above a quarter of its largest value,
    no closer than WAVE_SEPARATION T to a maximum taken before it, and prominent: the lowest point
    between it and the nearest higher sample (within one period) on each side lies at least
    PROMINENCE of its height above the record's floor below it.  A maximum within 0.5 s of the
    record's end, perhaps still rising, is no wave's.  (A wave that meets the backwash of a
    higher one before it runs up less, not never: its maximum counts.)"""
    t, r = np.asarray(t, float), np.asarray(r, float)
    ok = np.isfinite(r)
    if len(t) == 0 or not np.any(ok):
        return []
    t, r = t[ok], r[ok]  # a gap in the record is no dip
    window, apart = WAVE_WINDOW * period, WAVE_SEPARATION * period
    level, floor = 0.25 * np.max(r), float(np.min(r))
    peaks: list[tuple[float, float]] = []
    for i in np.argsort(-r, kind="stable"):  # highest first: a wave's maximum before its shoulders
        if r[i] < level or t[i] >= t[-1] - 0.5:
            continue
        if any(abs(t[i] - p) < apart for p, _ in peaks) or r[i] < np.max(r[np.abs(t - t[i]) <= window]):
            continue
        if _rise(t, r, i, period) >= PROMINENCE * (r[i] - floor):
            peaks.append((float(t[i]), float(r[i])))
    return sorted(peaks)


def _rise(t: np.ndarray, r: np.ndarray, i: int, period: float) -> float:
    """How far sample i stands above the higher of the two dips that part it from the nearest
    higher sample (or one period away) on either side: its topographic prominence."""
    dips = []
    for side in (slice(None, i), slice(i + 1, None)):
        near = np.nonzero(np.abs(t[side] - t[i]) <= period)[0]
        values = r[side][near]
        if side.start is None:
            values = values[::-1]  # walk away from i
        higher = np.nonzero(values > r[i])[0]
        values = values[: higher[0]] if len(higher) else values
        dips.append(float(np.min(values)) if len(values) else r[i])
    return r[i] - max(dips)


def runup_summary(t: np.ndarray, runup: np.ndarray, height: float, period: float, depth: float,
                  slope: float, ramp_waves: int, g: float = 9.81) -> dict:
    """Measured run-up against the `references` for a wave of height H at depth d: each wave's
    maximum (`wave_maxima`), the first `ramp_waves` (made while the paddle's stroke ramps in)
    left out, R the mean of the rest, and their spread (max - min) / R."""
    out = references(height, period, depth, slope, g)
    peaks = wave_maxima(t, runup, period)
    ramp, developed = peaks[:ramp_waves], peaks[ramp_waves:]
    out.update(ramp_waves=[r for _, r in ramp], ramp_wave_times=[tp for tp, _ in ramp])
    if not developed:
        return {**out, "R": None, "waves": 0}
    per_wave = [r for _, r in developed]
    r = float(np.mean(per_wave))
    return {**out, "R": r, "R_max": float(max(per_wave)), "R_over_H": r / height, "waves": len(per_wave),
            "per_wave": per_wave, "wave_times": [tp for tp, _ in developed], "from_t": developed[0][0],
            "spread": (max(per_wave) - min(per_wave)) / r, "error_hunt": r / out["R_hunt"] - 1.0,
            "error_spm": r / out["R_spm"] - 1.0, "error_reference": r / out["R_reference"] - 1.0}

"""Incident and reflected waves from an array of wave gauges (Mansard & Funke 1980).

Over a flat bed of depth d, the surface elevation at gauge p (position x_p) is, at each frequency
f_j = j / T of a regular wave train, the sum of an incident wave travelling +x and a reflected
one travelling -x with the free-wave number k_j of linear theory (omega_j^2 = g k_j tanh k_j d):

    B_p,j = Z_I,j exp(-i k_j x_p) + Z_R,j exp(+i k_j x_p)

(B_p,j the gauge's complex Fourier amplitude over a whole number of periods).  Three or more
gauges give the least-squares (Z_I, Z_R) of Mansard & Funke (1980, "The measurement of
incident and reflected spectra using a least squares method", Proc. 17th ICCE); two gauges
would be Goda & Suzuki's (1976) exact solution, singular where k dx is a multiple of pi.  Mansard
& Funke advise x_12 ~ L/10 and L/6 < x_13 < L/3 (x_13 not L/5 or 3L/10); closer gauges amplify
noise by 1/sqrt(D), D = 2 [sin^2 b + sin^2 g + sin^2 (g - b)] (b = k x_12, g = k x_13; `conditioning`).

The heights are the energy-equivalent heights of the harmonics taken together, H = 2 sqrt(sum_j
|a_j|^2) (a sinusoid's crest-to-trough height), so bound harmonics count as the method counts
them, as free waves; the reflection coefficient is K_r = H_R / H_I.
"""
from __future__ import annotations

import math

import numpy as np

from ..wavemaker import wavenumber

SAMPLES_PER_PERIOD = 64
HARMONICS = 3


def conditioning(x: np.ndarray, period: float, depth: float, g: float = 9.81) -> float:
    """Mansard & Funke's D for the first three gauges (4.5 at best, 0 when singular)."""
    k = wavenumber(2.0 * math.pi / period, depth, g)
    b, c = k * (x[1] - x[0]), k * (x[2] - x[0])
    return 2.0 * (math.sin(b) ** 2 + math.sin(c) ** 2 + math.sin(c - b) ** 2)


def separate(t: np.ndarray, eta: np.ndarray, x: np.ndarray, period: float, depth: float, t_from: float,
             t_to: float | None = None, g: float = 9.81) -> dict:
    """Incident and reflected heights of a regular wave of period T at gauges x (>= 3) from the
    records eta[p] sampled at times t, over the whole periods between t_from and t_to (default
    the record's end).  Phases of the fundamentals, cos(omega t -+ k x + phase), at x = 0 and
    t = 0 [rad]; 'periods' is the number of periods used."""
    eta, x = np.atleast_2d(np.asarray(eta, float)), np.asarray(x, float)
    if len(x) < 3 or eta.shape != (len(x), len(t)):
        raise ValueError("separate: needs 3 or more gauges, one record each on the common times t")
    t_to = t[-1] if t_to is None else min(t_to, t[-1])
    periods = int(math.floor((t_to - t_from) / period + 1e-9))
    if periods < 1 or t_from < t[0]:
        return {"periods": 0, "H_incident": math.nan, "H_reflected": math.nan, "K_r": math.nan}
    n = periods * SAMPLES_PER_PERIOD
    grid = t_from + np.arange(n) * (period / SAMPLES_PER_PERIOD)
    spectra = np.fft.rfft(np.array([np.interp(grid, t, e) for e in eta]), axis=1) * (2.0 / n)
    incident, reflected = [], []
    for j in range(1, HARMONICS + 1):
        k = wavenumber(2.0 * math.pi * j / period, depth, g)
        a = np.column_stack([np.exp(-1j * k * x), np.exp(1j * k * x)])
        (z_i, z_r), *_ = np.linalg.lstsq(a, spectra[:, j * periods], rcond=None)
        to_zero = np.exp(-2j * math.pi * j * t_from / period)  # phases of cos(omega t + phase) at t = 0
        incident.append(z_i * to_zero)
        reflected.append(z_r * to_zero)
    incident, reflected = np.array(incident), np.array(reflected)
    h_i = 2.0 * math.sqrt(float(np.sum(np.abs(incident) ** 2)))
    h_r = 2.0 * math.sqrt(float(np.sum(np.abs(reflected) ** 2)))
    return {"periods": periods, "from_t": t_from, "H_incident": h_i, "H_reflected": h_r,
            "K_r": h_r / h_i if h_i > 0 else math.nan,
            "phase_incident": float(np.angle(incident[0])), "phase_reflected": float(np.angle(reflected[0])),
            "H_incident_harmonics": [2.0 * float(abs(z)) for z in incident],
            "conditioning": conditioning(x, period, depth, g)}

"""Incident/reflected separation (Mansard & Funke 1980) on synthetic records."""
import math

import numpy as np
import pytest

from tsph.analysis.reflection import separate
from tsph.wavemaker import wavenumber


def _records(x, t, period, depth, h_i, h_r, phase_r, noise=0.0, second=0.0):
    k = wavenumber(2 * math.pi / period, depth)
    w = 2 * math.pi / period
    k2 = wavenumber(2 * w, depth)
    rng = np.random.default_rng(7)
    eta = [0.5 * h_i * np.cos(w * t - k * xp + 0.3) + 0.5 * h_r * np.cos(w * t + k * xp + phase_r)
           + second * np.cos(2 * (w * t) - k2 * xp) + noise * rng.standard_normal(len(t)) for xp in x]
    return np.array(eta)


@pytest.mark.parametrize("h_r, phase_r", [(0.0, 0.0), (0.3, 1.1), (0.65, -2.0)])
def test_separation_recovers_incident_and_reflected_waves(h_r, phase_r):
    """T = 8 s, d = 2 m (L = 34.7 m), gauges at the spacing Mansard & Funke advise, 1 m incident,
    sampled at 20 Hz with 1 % noise, an offset start: both heights within 2 % (of the incident
    height for the reflected one) and the reflected wave's phase within 0.02 rad."""
    period, depth = 8.0, 2.0
    x = np.array([10.0, 13.5, 19.0])
    t = np.arange(3.3, 60.0, 0.05)
    eta = _records(x, t, period, depth, 1.0, h_r, phase_r, noise=0.01)
    out = separate(t, eta, x, period, depth, t_from=5.0)
    assert out["periods"] == 6
    assert out["H_incident"] == pytest.approx(1.0, rel=0.02)
    assert out["H_reflected"] == pytest.approx(h_r, abs=0.02)
    assert out["phase_incident"] == pytest.approx(0.3, abs=0.02)
    if h_r > 0:
        assert math.remainder(out["phase_reflected"] - phase_r, 2 * math.pi) == pytest.approx(0.0, abs=0.02)


def test_the_case_gauges_separate_a_partly_standing_wave():
    """The run-up cases' arrays are closer than Mansard & Funke advise (their flat beds are 0.17 L
    long): noise-free, a 60 % reflection with a second harmonic is still recovered within 2 %;
    the conditioning D says how much noise is amplified."""
    period, depth = 8.0, 2.0
    x = np.array([2.5, 4.0, 5.5])
    t = np.arange(0.0, 48.0, 0.05)
    eta = _records(x, t, period, depth, 1.0, 0.6, 0.4, second=0.08)
    out = separate(t, eta, x, period, depth, t_from=8.0)
    assert out["H_incident"] == pytest.approx(math.sqrt(1.0 + 4 * 0.08**2), rel=0.02)
    assert out["H_incident_harmonics"][0] == pytest.approx(1.0, rel=0.02)
    assert out["H_reflected"] == pytest.approx(0.6, rel=0.02)
    assert 0.5 < out["conditioning"] < 1.0  # 4.1 at the advised spacing of the test above, 4.5 at best


def test_separation_needs_three_gauges_and_one_period():
    t = np.arange(0.0, 10.0, 0.1)
    with pytest.raises(ValueError):
        separate(t, np.zeros((2, len(t))), np.array([0.0, 1.0]), 8.0, 2.0, 0.0)
    assert separate(t, np.zeros((3, len(t))), np.array([0.0, 1.0, 2.0]), 8.0, 2.0, t_from=5.0)["periods"] == 0

"""Wendland C2 kernel: normalisation, gradient, compact support, and the Taichi twin."""
import math

import numpy as np
import pytest
import taichi as ti

from tsph.sph.kernel import alpha_d, dwdr_numpy, w_numpy, wendland_f, wendland_w


@pytest.mark.parametrize("h", [0.01, 0.7, 3.0])
def test_normalised_in_2d(h):
    r = np.linspace(0.0, 2.0 * h, 20001)
    integral = np.trapezoid(w_numpy(r, h) * 2.0 * math.pi * r, r)
    assert integral == pytest.approx(1.0, abs=1e-6)


def test_gradient_matches_finite_difference():
    h = 0.05
    r = np.linspace(0.001, 2.0 * h - 0.001, 200)
    eps = 1e-7
    fd = (w_numpy(r + eps, h) - w_numpy(r - eps, h)) / (2 * eps)
    np.testing.assert_allclose(dwdr_numpy(r, h), fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


def test_gradient_times_r_integrates_to_minus_dimension():
    """int grad W . r dA = -2 in 2D (divergence theorem on W r): checks the gradient's scale."""
    h = 0.3
    r = np.linspace(0.0, 2.0 * h, 20001)
    integral = np.trapezoid(dwdr_numpy(r, h) * r * 2.0 * math.pi * r, r)
    assert integral == pytest.approx(-2.0, abs=1e-5)


def test_compact_support_and_monotone():
    h = 1.0
    assert w_numpy(np.array([2.0, 2.5, 10.0]), h) == pytest.approx([0.0, 0.0, 0.0])
    w = w_numpy(np.linspace(0, 2, 100), h)
    assert np.all(np.diff(w) <= 0)


def test_taichi_functions_match_numpy():
    ti.init(arch=ti.cpu, default_fp=ti.f64, log_level=ti.WARN)
    h = 0.02
    q = np.linspace(0.0, 2.5, 101)
    n = len(q)
    out_w, out_f = ti.field(ti.f64, len(q)), ti.field(ti.f64, len(q))
    qf = ti.field(ti.f64, len(q))
    qf.from_numpy(q)
    ad, fac = alpha_d(h), -5.0 * alpha_d(h) / h**2

    @ti.kernel
    def fill():
        for i in range(n):
            out_w[i] = wendland_w(qf[i], ad)
            out_f[i] = wendland_f(qf[i], fac)

    fill()
    r = q * h
    np.testing.assert_allclose(out_w.to_numpy(), w_numpy(r, h), rtol=1e-12, atol=1e-9)
    with np.errstate(invalid="ignore", divide="ignore"):
        expected_f = np.where(r > 0, dwdr_numpy(r, h) / np.where(r > 0, r, 1.0), fac)
    np.testing.assert_allclose(out_f.to_numpy(), expected_f, rtol=1e-10, atol=1e-6)

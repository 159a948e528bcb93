"""The Wendland C2 smoothing kernel in 2D (Wendland 1995; Dehnen & Aly 2012), support 2h.

    W(r, h) = aD (1 - q/2)^4 (2q + 1),   q = r/h in [0, 2],   aD = 7 / (4 pi h^2)
    grad_a W_ab = r_ab * F(r),          F(r) = -5 aD / h^2 (1 - q/2)^3

F is the gradient divided by the separation vector r_ab = r_a - r_b, so the force pass needs no
division by r.  The NumPy twins below are used by the tests and by the friction weights.
"""
import math

import numpy as np
import taichi as ti


def alpha_d(h: float) -> float:
    return 7.0 / (4.0 * math.pi * h * h)


@ti.func
def wendland_w(q, ad):
    """W for q = r/h (zero beyond q = 2)."""
    t = ti.max(1.0 - 0.5 * q, 0.0)
    return ad * t * t * t * t * (2.0 * q + 1.0)


@ti.func
def wendland_f(q, fac):
    """F = grad W / r_ab for q = r/h; fac = -5 aD / h^2."""
    t = ti.max(1.0 - 0.5 * q, 0.0)
    return fac * t * t * t


def w_numpy(r: np.ndarray, h: float) -> np.ndarray:
    q = np.asarray(r, dtype=float) / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    return alpha_d(h) * t**4 * (2.0 * q + 1.0)


def dwdr_numpy(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr = r * F(r)."""
    q = np.asarray(r, dtype=float) / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    return -5.0 * alpha_d(h) / (h * h) * t**3 * np.asarray(r, dtype=float)

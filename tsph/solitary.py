"""The steady solitary wave of the Serre-Green-Naghdi equations (Serre 1953; Green & Naghdi 1976),
whose surface is Rayleigh's (1876):

    eta = A sech^2(kappa (x - x_c - s c t)),   kappa = sqrt(3 A / (4 d^2 (d + A))),   c = sqrt(g (d + A))

(s = +1 travelling toward +x, -1 toward -x).  Mass conservation of a steady wave gives the
depth-uniform horizontal velocity u = s c eta / (d + eta); continuity the vertical one,
w = -z du/dx (z above the bed), and the vertical momentum balance of that flow the pressure

    p = rho g (D - z) - rho G (D^2 - z^2) / 2,   D = d + eta,   G = u_xt + u u_xx - u_x^2,

(u_xt = -s c u_xx in a steady wave), below hydrostatic under the crest.  This is what a case's
[initial_wave] lays on the particles at t = 0 (tsph.layout.initial_wave) and what the
propagation benchmark (tsph.analysis.propagation) measures a travelling wave against: its
crest, celerity, width, volume and energy.  Keulegan's (1948) laminar damping is the physical
loss a laboratory's wave has beside it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BREAKING = 0.78  # H/d above which no solitary wave exists (McCowan 1894): the range tsph accepts
DIFF_STEP = 1e-4  # [1/kappa] step of the central differences of u along x


@dataclass(frozen=True)
class SolitaryWave:
    height: float  # A [m], crest above the still level
    depth: float  # d [m], still depth
    crest: float = 0.0  # x_c [m], the crest at t = 0
    direction: int = 1  # +1: travels toward +x; -1: toward -x
    g: float = 9.81

    @property
    def kappa(self) -> float:
        return math.sqrt(3.0 * self.height / (4.0 * self.depth**2 * (self.depth + self.height)))

    @property
    def celerity(self) -> float:
        return math.sqrt(self.g * (self.depth + self.height))

    @property
    def volume(self) -> float:
        """Water above the still level per unit width [m^2]: the integral of eta, 2 A / kappa."""
        return 2.0 * self.height / self.kappa

    @property
    def half_height_width(self) -> float:
        """Width of the surface where eta >= A/2 [m]: 2 arccosh(sqrt 2) / kappa."""
        return 2.0 * math.acosh(math.sqrt(2.0)) / self.kappa

    @property
    def half_height_duration(self) -> float:
        """How long a gauge reads eta >= A/2 as the wave passes [s]."""
        return self.half_height_width / self.celerity

    def eta(self, x, t: float = 0.0):
        xi = self.kappa * (np.asarray(x, float) - self.crest - self.direction * self.celerity * t)
        return self.height / np.cosh(np.clip(xi, -300.0, 300.0)) ** 2

    def u(self, x, t: float = 0.0):
        """Depth-averaged (and depth-uniform) horizontal velocity [m/s]."""
        eta = self.eta(x, t)
        return self.direction * self.celerity * eta / (self.depth + eta)

    def _u_x(self, x, t: float = 0.0):
        step = DIFF_STEP / self.kappa
        x = np.asarray(x, float)
        u_minus, u0, u_plus = self.u(x - step, t), self.u(x, t), self.u(x + step, t)
        return (u_plus - u_minus) / (2.0 * step), (u_plus - 2.0 * u0 + u_minus) / step**2

    def velocity(self, x, z, t: float = 0.0) -> np.ndarray:
        """(u, w) at x, height z above the bed: (n, 2)."""
        u_x, _ = self._u_x(x, t)
        return np.stack([self.u(x, t), -np.asarray(z, float) * u_x], axis=-1)

    def pressure(self, x, z, rho: float, t: float = 0.0):
        """SGN pressure at x, height z above the bed [Pa] (zero at the surface, not below zero)."""
        x, z = np.asarray(x, float), np.asarray(z, float)
        total = self.depth + self.eta(x, t)
        u, (u_x, u_xx) = self.u(x, t), self._u_x(x, t)
        gamma = (u - self.direction * self.celerity) * u_xx - u_x**2
        return np.maximum(rho * self.g * (total - z) - 0.5 * rho * gamma * (total**2 - z**2), 0.0)

    def energy(self, rho: float, samples: int = 4001) -> tuple[float, float]:
        """(potential, kinetic) energy per unit width [J/m]: rho g/2 int eta^2 dx and
        rho/2 int (D u^2 + D^3 u_x^2 / 3) dx, over +-12 / kappa around the crest."""
        x = self.crest + np.linspace(-12.0, 12.0, samples) / self.kappa
        eta, u = self.eta(x), self.u(x)
        u_x, _ = self._u_x(x)
        total = self.depth + eta
        dx = x[1] - x[0]
        return (0.5 * rho * self.g * float(np.sum(eta**2)) * dx,
                0.5 * rho * float(np.sum(total * u**2 + total**3 * u_x**2 / 3.0)) * dx)


def keulegan_height(a0: float, depth: float, distance: float, nu: float = 1.0e-6, width: float = math.inf,
                    g: float = 9.81) -> float:
    """The height of a solitary wave of height a0 after `distance` along a smooth channel of
    `depth` and `width` (infinite: the bed only), damped by its laminar boundary layers:
    (a/d)^(-1/4) - (a0/d)^(-1/4) = (1 + 2 d / b) / 12 sqrt(nu / (g^1/2 d^3/2)) x / d
    (Keulegan 1948, J. Res. Natl. Bur. Stand. 40, eq. 30)."""
    k = (1.0 + 2.0 * depth / width) / 12.0 * math.sqrt(nu / (math.sqrt(g) * depth**1.5))
    return depth * ((a0 / depth) ** -0.25 + k * distance / depth) ** -4.0

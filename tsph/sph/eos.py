"""The Tait equation of state (Batchelor 1967; Monaghan 1994), written once for numpy and Taichi
(tsph.sph.equations wraps these as Taichi functions; `**` is pow in both):

    P = B [(rho / rho0)^gamma - 1],   B = c0^2 rho0 / gamma,   rho = rho0 + drho.
"""


def tait_b(c0: float, rho0: float, gamma: float) -> float:
    """B = c0^2 rho0 / gamma: the sound speed at rho0 is c0."""
    return c0**2 * rho0 / gamma


def pressure(drho, rho0, b, gamma):
    """P of the density deviation drho = rho - rho0."""
    return b * ((1.0 + drho / rho0) ** gamma - 1.0)


def density_deviation(p, rho0, b, gamma):
    """drho = rho - rho0 for pressure p (the EOS inverted)."""
    return rho0 * ((1.0 + p / b) ** (1.0 / gamma) - 1.0)

"""The WCSPH equations (docs/method.md), as small Taichi functions the force pass composes.

Notation: a is the particle being updated, b a neighbour, r_ab = r_a - r_b, v_ab = v_a - v_b,
F_ab = grad_a W_ab / r_ab (kernel.wendland_f), m the particle mass, rho = rho0 + drho.
"""
import taichi as ti

from . import eos


# The Tait equation of state and its inverse (tsph.sph.eos, the one place they are written)
tait_pressure = ti.func(eos.pressure)
tait_density_deviation = ti.func(eos.density_deviation)


@ti.func
def continuity(m, f_ab, v_ab, r_ab):
    """Continuity equation term: d rho_a/dt += m_b v_ab . grad_a W_ab."""
    return m * f_ab * v_ab.dot(r_ab)


@ti.func
def monaghan_mu(h, vr, r2, eta2):
    """mu_ab = h v_ab.r_ab / (r^2 + eta^2), the approach rate used by artificial viscosity and
    by the viscous time-step criterion; zero for receding pairs (v_ab . r_ab >= 0)."""
    return ti.min(h * vr / (r2 + eta2), 0.0)


@ti.func
def artificial_viscosity(alpha, c0, mu, inv_rho_mean):
    """Monaghan (1992) artificial viscosity: Pi_ab = -alpha c0 mu_ab / rho_mean_ab.
    1/rho_mean_ab is passed as the mean of 1/rho_a and 1/rho_b (precomputed per particle),
    which equals 2/(rho_a + rho_b) to O((drho/rho)^2) ~ 1e-4 and saves a division per pair."""
    return -alpha * c0 * mu * inv_rho_mean


@ti.func
def density_diffusion(coef, drho_a, drho_b, hydro_ab, f_ab, volume_b):
    """delta-SPH (Molteni & Colagrossi 2009) with the hydrostatic correction of Fourtakas et al.
    (2019), linearised: D_a += delta h c0 * 2 sum_b [(rho_a - rho_b) - (rho_a - rho_b)^H] F_ab V_b,
    (rho_a - rho_b)^H = rho0 g.r_ab / c0^2 (hydro_ab).  coef = 2 delta h c0.  A discrete
    Laplacian of the dynamic density: it diffuses density noise but not the hydrostatic column."""
    return coef * ((drho_a - drho_b) - hydro_ab) * f_ab * volume_b


@ti.func
def wall_pressure_term(p_b, rho_b, g, r_ab, w_ab):
    """Adami et al. (2012), eq. 27 with a wall at rest: a wall particle a takes the pressure of
    its fluid neighbours b, hydrostatically extrapolated, P_a = sum_b (P_b + rho_b g.r_ab) W_ab
    / sum_b W_ab; this is one term of the numerator (g the gravity vector)."""
    return (p_b + rho_b * g.dot(r_ab)) * w_ab


@ti.func
def momentum(m, pr_a, pr_b, visc, f_ab, r_ab):
    """Momentum equation term: dv_a/dt += -m_b (P_a/rho_a^2 + P_b/rho_b^2 + Pi_ab) grad_a W_ab."""
    return -m * (pr_a + pr_b + visc) * f_ab * r_ab


@ti.func
def concentration_gradient(volume_b, f_ab, r_ab):
    """Particle shifting's concentration gradient term: grad C_a += V_b grad_a W_ab."""
    return volume_b * f_ab * r_ab


@ti.func
def position_divergence(volume_b, f_ab, r2):
    """Divergence of position term (Lind et al. 2012): div r_a += -V_b r_ab . grad_a W_ab, about
    2 inside the water in 2-D, lower where the kernel is cut by the free surface."""
    return -volume_b * f_ab * r2

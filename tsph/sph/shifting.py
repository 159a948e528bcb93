"""Particle shifting: each step, a fluid particle is moved a little down its concentration
gradient, off the streamlines that cluster particles and open voids, so the particles stay
evenly spread and their disorder does not turn the flow's energy into noise that the artificial
viscosity then dissipates (Lind et al. 2012, J. Comput. Phys. 231; in the form of Skillen et
al. 2013, CMAME 265, as DualSPHysics applies it):

    delta r_a = -A h |u_a| dt grad C_a,   grad C_a = sum_b V_b grad_a W_ab   (A = SHIFT_COEF)

At the free surface the kernel is cut and grad C points into the water: shifting would push the
particles below the surface up into it.  There the divergence of position, div r_a = -sum_b V_b
r_ab . grad_a W_ab (2 in the bulk in 2-D), falls, and the two treatments (`numerics.shifting`):

* 'fickian': below FREE_SURFACE_DIV no shift, above it the shift faded in linearly up to the
  bulk's value (Lind's surface criterion as DualSPHysics' ShiftTFS applies it);
* 'fickian_surface': below FREE_SURFACE_DIV no shift, up to SURFACE_BAND_DIV only the shift's
  component along the surface (its normal the direction of grad C), the full shift in the bulk
  (Lind et al. 2012, section 3.2; the near-surface band of Sun et al. 2017's delta+-SPH).

The sums come from the force pass (`tsph.sph.terms.ShiftingSums`, walls included); the
integrator adds the displacement to the position update of the step (`displacement`)."""
import taichi as ti

from .state import REAL, VEC, PerParticle, allocate

SHIFT_COEF = 2.0  # A (Skillen et al. 2013; DualSPHysics' ShiftCoef = -2)
FREE_SURFACE_DIV = 1.5  # div r below which a particle is at the free surface in 2-D (DualSPHysics' ShiftTFS)
BULK_DIV = 2.0  # div r of a full kernel support in 2-D
SURFACE_BAND_DIV = 1.9  # 'fickian_surface': div r below which a particle is near the free surface (the
                        # second and third rows under it, 1.6-1.85 on the lattice at h/dp 1.7; the bulk's
                        # noise stays above)
MAX_SHIFT = 0.1  # [dp] the largest displacement in one step (a particle squeezed against a wall)


@ti.data_oriented
class Shifting:
    def __init__(self, n: int, h: float, dp: float, tangential: bool):
        self.coef, self.max_shift, self.tangential = SHIFT_COEF * h, MAX_SHIFT * dp, tangential
        self._slots = allocate(self, n, [
            PerParticle("shift_grad", VEC, "shifting: grad C of the force pass", moved=False, saved=False),
            PerParticle("shift_div", REAL, "shifting: div r of the force pass", moved=False, saved=False)])

    def slots(self) -> list:
        return self._slots

    @ti.func
    def store(self, i, fluid, grad_c, div_r):
        """The force pass's sums of particle i (zero for a wall: it is not shifted)."""
        self.shift_grad[i] = grad_c if fluid else ti.Vector([0.0, 0.0])
        self.shift_div[i] = div_r if fluid else 0.0

    @ti.func
    def displacement(self, i, v, dt):
        """delta r of fluid particle i moving at v over the step dt."""
        div, grad = self.shift_div[i], self.shift_grad[i]
        dr = -self.coef * v.norm() * dt * grad
        if ti.static(self.tangential):
            if div < FREE_SURFACE_DIV:
                dr = ti.Vector([0.0, 0.0])
            elif div < SURFACE_BAND_DIV:
                n = grad / ti.max(grad.norm(), 1e-30)
                dr -= dr.dot(n) * n
        else:
            dr *= ti.min(ti.max((div - FREE_SURFACE_DIV) / (BULK_DIV - FREE_SURFACE_DIV), 0.0), 1.0)
        size = dr.norm()
        return dr * ti.min(1.0, self.max_shift / ti.max(size, 1e-30))

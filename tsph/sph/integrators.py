"""Time integration, stage III of a step: one object per `numerics.integrator`, owning the
fields it carries between steps.  The solver's step loop calls `advance(dt, since)` after the
force pass; the update of each particle composes the solver's public parts: the acceleration
with bed friction (`Solver.acceleration`), the boundary model's density (`tsph.sph.boundary`),
the paddle's prescribed motion (`paddle`, `move_solid`), the exclusion of particles that left
(`exclude_if_out`), the grid-reuse tracking (`neighbours.reset_track`, `track`, and the
`stale` verdict its update kernel returns to `neighbours.tracked`); the symplectic scheme calls
its `compute_forces` callback at the half step.
"""
import taichi as ti

from .particles import FLUID
from .state import REAL, VEC, PerParticle, allocate


@ti.data_oriented
class Verlet:
    """Verlet (Verlet 1967; as DualSPHysics, Crespo et al. 2015): v+ = v- + 2dt a,
    r+ = r + dt v + dt^2/2 a, rho+ = rho- + 2dt D; every `euler_every` steps an Euler step
    (v+ = v + dt a) decouples the two chains."""

    def __init__(self, solver, euler_every: int):
        self.s, self.euler_every = solver, euler_every
        self._slots = allocate(self, solver.n, [
            PerParticle("vel_prev", VEC, "Verlet: the velocity one step back"),
            PerParticle("drho_prev", REAL, "Verlet: the density deviation one step back")])
        # The density the diffusion term acts on.  Verlet's leapfrog (rho+ = rho- + 2dt D) is
        # unconditionally unstable for a diffusion term (Richardson's scheme): the odd/even
        # density chains of a thin wall jet grew until the run blew up (dam break at a/80,
        # t = 0.36 s).  Evaluating the diffusion at rho- makes it a forward-Euler step of 2dt,
        # stable for 2dt * lambda < 2 (here lambda dt ~ 0.3).
        self.diffused = self.drho_prev

    def start(self) -> None:
        """The initial state: rho- = rho, v- = v (the first step is an Euler step)."""
        self.drho_prev.copy_from(self.s.fields.drho)
        self.vel_prev.copy_from(self.s.fields.vel)

    def slots(self) -> list:
        return self._slots

    @ti.func
    def stop(self, i):
        """An excluded particle comes to rest in both chains."""
        self.vel_prev[i] = ti.Vector([0.0, 0.0])

    @ti.func
    def damp(self, i, factor):
        """Settling (`Solver.settle`) damps both velocity chains alike."""
        self.vel_prev[i] *= factor

    def advance(self, dt: float, since: float) -> None:
        s = self.s
        s.neighbours.tracked(self._update(dt, int(s.steps % self.euler_every == 0), *s.paddle(s.time + dt)))
        s.lap("update", since)

    @ti.kernel
    def _update(self, dt: float, euler: ti.i32, xp: float, up: float) -> ti.i32:
        s = self.s
        pf = self.s.fields
        s.neighbours.reset_track()
        for i in range(s.n):
            d = pf.drho[i]
            base = d if euler else self.drho_prev[i]
            new_d = base + (1.0 if euler else 2.0) * dt * pf.drho_dt[i]
            self.drho_prev[i] = d
            if pf.kind[i] == FLUID:
                v, a = pf.vel[i], s.acceleration(i, (1.0 if euler else 2.0) * dt)
                pf.pos[i] += dt * v + 0.5 * dt * dt * a
                if ti.static(s.use_shifting):
                    pf.pos[i] += s.shifting.displacement(i, v, dt)
                pf.vel[i] = (v if euler else self.vel_prev[i]) + (1.0 if euler else 2.0) * dt * a
                self.vel_prev[i] = v
                pf.drho[i] = new_d
                s.exclude_if_out(i)
            else:
                pf.drho[i] = s.boundary.density(i, new_d, (1.0 if euler else 2.0) * dt)  # DBC: never below rho0
                s.move_solid(i, xp, up)
            s.neighbours.track(i)
        return s.neighbours.stale()


@ti.data_oriented
class Symplectic:
    """Symplectic position Verlet (Leimkuhler et al. 1996; as DualSPHysics): a half-step
    predictor from the forces at t_n, the forces again at t_n+1/2, then the corrector."""

    def __init__(self, solver, compute_forces):
        self.s, self.compute_forces = solver, compute_forces  # stage II again, at the half step
        self._slots = allocate(self, solver.n, [  # the start of the step, within one step only
            PerParticle(name, kind, "symplectic: the start of the step", moved=False, saved=False)
            for name, kind in (("pos0", VEC), ("vel0", VEC), ("drho0", REAL))])
        self.diffused = solver.fields.drho  # the current density

    def start(self) -> None:
        pass

    def slots(self) -> list:
        return self._slots

    @ti.func
    def stop(self, i):
        pass

    @ti.func
    def damp(self, i, factor):
        pass

    def advance(self, dt: float, since: float) -> None:
        s = self.s
        self._predict(dt, *s.paddle(s.time + 0.5 * dt))
        t = s.lap("update", since)
        self.compute_forces()
        t = s.lap("forces", t)
        s.neighbours.tracked(self._correct(dt, *s.paddle(s.time + dt)))
        s.lap("update", t)

    @ti.kernel
    def _predict(self, dt: float, xp: float, up: float):
        """The predictor (half step) from the forces at t_n; re-derives P/rho^2."""
        s = self.s
        pf = self.s.fields
        for i in range(s.n):
            self.pos0[i], self.vel0[i], self.drho0[i] = pf.pos[i], pf.vel[i], pf.drho[i]
            d = pf.drho[i] + 0.5 * dt * pf.drho_dt[i]
            if pf.kind[i] == FLUID:
                pf.pos[i] += 0.5 * dt * pf.vel[i]
                pf.vel[i] += 0.5 * dt * s.acceleration(i, 0.5 * dt)
                pf.drho[i] = d
            else:
                pf.drho[i] = s.boundary.density(i, d, 0.5 * dt)
                s.move_solid(i, xp, up)
            s.derive(i)

    @ti.kernel
    def _correct(self, dt: float, xp: float, up: float) -> ti.i32:
        """The corrector: v+ = v + dt a(t_n+1/2), r+ = r + dt (v + v+)/2, rho+ = rho + dt D."""
        s = self.s
        pf = self.s.fields
        s.neighbours.reset_track()
        for i in range(s.n):
            d = self.drho0[i] + dt * pf.drho_dt[i]
            if pf.kind[i] == FLUID:
                v_new = self.vel0[i] + dt * s.acceleration(i, dt)
                pf.pos[i] = self.pos0[i] + 0.5 * dt * (self.vel0[i] + v_new)
                if ti.static(s.use_shifting):
                    pf.pos[i] += s.shifting.displacement(i, v_new, dt)
                pf.vel[i] = v_new
                pf.drho[i] = d
                s.exclude_if_out(i)
            else:
                pf.drho[i] = s.boundary.density(i, d, dt)
                s.move_solid(i, xp, up)
            s.neighbours.track(i)
        return s.neighbours.stale()


def integrator_for(case, solver):
    numerics = case.numerics
    return Verlet(solver, numerics.verlet_euler_every) if numerics.integrator == "verlet" else Symplectic(solver, solver.compute_forces)

"""The WCSPH solver: the Taichi fields of all particles and the step loop.

One step (docs/method.md: the three stages the paper times):
  I.   neighbours: bin particles into cells and reorder all particle data by cell, or, while
       no particle has moved a fraction of the skin since, keep the grid (grid reuse;
       `tsph.sph.neighbours`);
  II.  forces: one fused neighbour walk computing d rho/dt and dv/dt together (`tsph.sph.forces`);
  III. update: the CFL time step and the integrator (`tsph.sph.integrators`).
Fluid and boundary particles share the arrays; a wall particle's pressure is the boundary
model's (`tsph.sph.boundary`), the per-particle state is declared in `tsph.sph.state`.
Density is stored as drho = rho - rho0 so f32 keeps its increments (rho's f32 ULP is 6e-5).
A fluid particle that leaves the domain or the density band (|rho/rho0 - 1| > density_band,
as DualSPHysics' RhopOut) is excluded (kind EXCLUDED): at rest, out of the neighbour grid and
the physics from then on; the run counts them (tsph.observe.guard).
"""

import math
import time

import numpy as np
import taichi as ti

from ..arch import CPU_ARCHS, cpu_threads, current_arch, host_real
from .eos import pressure as tait_pressure, tait_b
from .particles import EXCLUDED, FLUID, PISTON, Particles
from . import equations as eq
from .boundary import boundary_for
from .forces import ForcePass
from .friction import FrictionBeds, FrictionField, no_friction
from .integrators import integrator_for
from .shifting import Shifting
from .neighbours import Neighbours
from .work import WorkQueue
from .kernel import alpha_d
from .state import ParticleFields, ParticleState
from .limits import NO_WATER, TIME_EPS, TINY_ACCELERATION

STAGES = ("neighbours", "forces", "update")
SETTLE_DAMPING = 0.25  # settling (`Solver.settle`) damps the fluid's velocities over this fraction of it


@ti.data_oriented
class Solver:
    """The particle fields, the step loop and the parts it composes: the neighbour grid and
    lists (`tsph.sph.grid`), the boundary model (`tsph.sph.boundary`), bed friction
    (`tsph.sph.friction`), particle shifting (`tsph.sph.shifting`, where the case asks), the force
    pass (`tsph.sph.forces.ForcePass`) and the integrator (`tsph.sph.integrators`).  The particles' fields are one object, `fields`
    (`tsph.sph.state.ParticleFields`), which every part reads and writes; the parts read the
    solver's constants and call its public functions - `derive`, `acceleration`, `time_step`,
    `move_solid`, `exclude_if_out`, `paddle`, `lap`, `compute_forces` - never its private ones.
    The neighbours are one object too (`neighbours`, a `tsph.sph.neighbours.Neighbours`: the
    grid, its named lists and the reuse tracking the integrators call, `neighbours.track`)."""

    def __init__(self, case, particles: Particles, motion=None):
        """`motion`: the wave maker's PistonMotion (tsph.wavemaker), None without a paddle."""
        physics, numerics = case.physics, case.numerics
        self.n = n = particles.n
        self.n_fluid = particles.n_fluid
        self.dp, self.h = numerics.dp, case.h
        self.rho0, self.c0, self.gamma = physics.rho0, case.c0, physics.gamma
        self.b_coef = tait_b(self.c0, self.rho0, self.gamma)
        self.mass = particles.mass
        self.alpha = physics.alpha
        self.use_viscosity = physics.alpha > 0.0
        self.wall_viscosity = physics.wall_viscosity
        self.use_diffusion = physics.density_diffusion and physics.delta > 0.0
        self.diffusion_coef = 2.0 * physics.delta * self.h * self.c0
        self.gravity = ti.Vector([0.0, -physics.gravity])
        self.hydro_coef = self.rho0 / self.c0**2  # (rho_a - rho_b)^H = rho0 g.r_ab / c0^2
        self.cfl = numerics.cfl
        self.support2 = (2.0 * self.h) ** 2
        self.inv_h = 1.0 / self.h
        self.kernel_fac = -5.0 * alpha_d(self.h) / (self.h * self.h)
        self.kernel_ad = alpha_d(self.h)

        self.skin = numerics.neighbour_skin * self.h  # grid reuse (tsph.sph.neighbours)
        # piston wave maker: its particles sit at their rest position + (x_p(t), 0), exactly
        self.motion = motion
        self.use_piston = motion is not None and bool(np.any(particles.kind == PISTON))
        self.fields = ParticleFields(n, self.use_piston, self.skin > 0)
        self.boundary = boundary_for(case, self, particles)
        # active absorption: the surface at the paddle's face, read after every step
        self.absorbing = self.use_piston and hasattr(motion, "absorb")
        if self.absorbing:
            self.paddle_x0, self.still_level = case.paddle_face, case.still_level
            self.face_top = ti.field(float, ())
        self.use_shifting = numerics.shifting != "none"
        self.shifting = Shifting(n, self.h, self.dp, numerics.shifting == "fickian_surface") if self.use_shifting else None
        self.integrator = integrator_for(case, self)
        # maxima for the time step: |a|^2 over fluid, |mu_ab| over pairs
        self.max_acc2, self.max_mu = ti.field(float, ()), ti.field(float, ())
        self.real_bits = ti.i64 if host_real() == np.float64 else ti.i32  # the float's bits, for bit_cast
        # the CPU's uneven loops take their work from a queue (tsph.sph.work); a GPU schedules its own
        self.queue = WorkQueue(cpu_threads()) if current_arch() in CPU_ARCHS else None
        self.use_queue = self.queue is not None  # for ti.static (Taichi's scope has no `is`)

        # bed friction (compiled in only when some wall has a friction method)
        beds = FrictionBeds.from_case(case)
        self.use_friction = beds.n > 0
        self.friction = FrictionField(beds, n, self.h, self.dp, self.rho0) if self.use_friction else None
        self.friction_nowhere = self.friction.nowhere if self.use_friction else no_friction
        # stepped and smoothed share a column's stress by weights summed over i's neighbours in
        # the force pass; column friction takes its sums from the bins (compiled out of the pairs)
        self.pair_friction = self.use_friction and self.friction.pair_terms
        self.state_decl = ParticleState(self.fields.slots + self.integrator.slots() + self.boundary.slots()
                                        + (self.friction.slots() if self.use_friction else [])
                                        + (self.shifting.slots() if self.use_shifting else []))

        self.drho_band = numerics.density_band * self.rho0
        self.domain_lo = ti.Vector([float(v) for v in particles.domain_lo])
        self.domain_hi = ti.Vector([float(v) for v in particles.domain_hi])
        self.neighbours = Neighbours(self.fields, particles, 2.0 * self.h + self.skin, self.skin, self.dp,
                                     numerics.cells_per_support, numerics.neighbour_list, self.boundary,
                                     self.state_decl.moved, self.derive, self.queue)  # stage I

        self.fields.pos.from_numpy(particles.pos.astype(host_real()))
        self.fields.drho.from_numpy(particles.drho.astype(host_real()))
        self.fields.kind.from_numpy(particles.kind.astype(np.int32))
        if particles.vel is not None:
            self.fields.vel.from_numpy(particles.vel.astype(host_real()))
        self.fields.pid.from_numpy(np.arange(n, dtype=np.int32))
        self.integrator.start()
        if self.use_piston:
            self.fields.pos_rest.copy_from(self.fields.pos)
        if self.skin > 0:
            self.fields.pos_built.copy_from(self.fields.pos)
        self.force_pass = ForcePass(self)  # stage II (tsph.sph.forces)
        self.steps = 0
        self.time = 0.0  # simulated time [s], accumulated in double precision on the host
        self.stage_time = dict.fromkeys(STAGES, 0.0)

    # ------------------------------------------------------------------ the equation of state
    @ti.func
    def derive(self, i):
        """Per-particle P/rho^2 (EOS) and 1/rho, so the pair loop evaluates no pow() and no division."""
        rho = self.rho0 + self.fields.drho[i]
        self.fields.pr[i] = eq.tait_pressure(self.fields.drho[i], self.rho0, self.b_coef, self.gamma) / (rho * rho)
        self.fields.inv_rho[i] = 1.0 / rho

    # ------------------------------------------------------------------ stage III: update
    @ti.func
    def acceleration(self, i, step):
        """dv/dt of particle i for a velocity update over `step`: the force-pass acceleration plus
        bed friction in its exact-decay form (it never reverses the tangential flow)."""
        a = self.fields.acc[i]
        if ti.static(self.use_friction):
            a += self.friction.applied(i, step)
        return a

    @ti.func
    def time_step(self):
        """Variable time step (Monaghan & Kos 1999, as in DualSPHysics):
        dt = CFL min( min_a sqrt(h/|f_a|), h / (c0 + max_ab |mu_ab|) ) from the maxima the force
        pass took; resets them (the force kernel's tail, `ForcePass.forces`)."""
        a_max = ti.sqrt(self.max_acc2[None])
        dt_force = ti.sqrt(self.h / ti.max(a_max, TINY_ACCELERATION))
        dt_cv = self.h / (self.c0 + self.max_mu[None])
        self.max_acc2[None] = 0.0
        self.max_mu[None] = 0.0
        return self.cfl * ti.min(dt_force, dt_cv)

    @ti.func
    def move_solid(self, i, xp, up):
        """Prescribed motion of boundary particle i: the paddle at x_p, u_p; walls stay."""
        if ti.static(self.use_piston):
            if self.fields.kind[i] == PISTON:
                self.fields.pos[i] = self.fields.pos_rest[i] + ti.Vector([xp, 0.0])
                self.fields.vel[i] = ti.Vector([up, 0.0])

    @ti.func
    def exclude_if_out(self, i):
        """A fluid particle outside the domain or the density band leaves the simulation: kind
        EXCLUDED, at rest."""
        p = self.fields.pos[i]
        lo, hi = self.domain_lo, self.domain_hi
        if p[0] < lo[0] or p[1] < lo[1] or p[0] > hi[0] or p[1] > hi[1] or ti.abs(self.fields.drho[i]) > self.drho_band:
            self.fields.kind[i] = EXCLUDED
            self.fields.vel[i] = ti.Vector([0.0, 0.0])
            self.integrator.stop(i)

    # ------------------------------------------------------------------ the step
    def lap(self, stage: str, since: float) -> float:
        ti.sync()  # so GPU stage times are real; free on the CPU, where launches are synchronous
        now = time.perf_counter()
        self.stage_time[stage] += now - since
        return now

    def step(self) -> float:
        """Advance one time step; returns dt.  Stage times accumulate in `stage_time`."""
        t = time.perf_counter()
        self.neighbours.update()
        t = self.lap("neighbours", t)
        dt = self.compute_forces(take_time_step=True)
        t = self.lap("forces", t)
        self.integrator.advance(dt, t)  # stage III (symplectic: with a second force pass)
        self.steps += 1
        self.time += dt
        if self.absorbing:
            self.motion.absorb(self.time, self.paddle_eta())
        return dt

    def settle(self, duration: float) -> int:
        """Let the water laid at rest settle for `duration` simulated seconds before t = 0: the
        paddle held where it was laid, no absorption, and every fluid velocity damped by
        exp(-dt / tau) each step, tau = SETTLE_DAMPING duration, so what the lattice's imbalance
        sets moving (a creep up a slope, a seiche) dies out instead of starting the run.  The
        clock starts again from zero, and the step and rebuild counts and the stage times from
        where they were (settling is reported apart); returns the steps taken."""
        motion, absorbing = self.motion, self.absorbing
        self.motion, self.absorbing = None, False  # `paddle`: the face at its rest position
        tau, steps, rebuilds, stages = SETTLE_DAMPING * duration, self.steps, self.neighbours.rebuilds, dict(self.stage_time)
        try:
            while self.time < duration - TIME_EPS:
                dt = self.step()
                self._damp(math.exp(-dt / tau))
        finally:
            self.motion, self.absorbing = motion, absorbing
        taken, self.steps, self.time = self.steps - steps, steps, 0.0
        self.neighbours.rebuilds, self.stage_time = rebuilds, stages
        return taken

    @ti.kernel
    def _damp(self, factor: float):
        for i in range(self.n):
            if self.fields.kind[i] == FLUID:
                self.fields.vel[i] *= factor
                self.integrator.damp(i, factor)

    def paddle_eta(self) -> float:
        """Surface elevation above the still level in front of the paddle (tsph.wavemaker's
        AbsorbingMotion): the highest water particle within dp of its gauge, + dp/2; NaN if none."""
        at = self.paddle_x0 + self.motion.position(self.time) + self.motion.gauge_distance
        top = self.highest_water(at - self.dp, at + self.dp)
        return top + 0.5 * self.dp - self.still_level if top > 0.5 * NO_WATER else math.nan

    @ti.kernel
    def highest_water(self, x_lo: float, x_hi: float) -> float:
        """The highest fluid particle with x_lo <= x < x_hi (a maximum: the same whatever the
        order).  With grid reuse only the grid's cells that can hold one are read: those within
        the largest drift since the build (`Neighbours.drift`) of the window, in every grid row;
        without, every particle."""
        self.face_top[None] = NO_WATER
        if ti.static(self.skin > 0):
            grid = self.neighbours.grid
            ti.loop_config(serialize=True)  # a few cells a row: less than waking the threads costs
            for row in range(grid.ncy):
                drift = self.neighbours.drift()
                begin, end = grid.columns_range(row, x_lo - drift, x_hi + drift)
                for i in range(begin, end):
                    self._raise_top(i, x_lo, x_hi)
        else:
            for i in range(self.n):
                self._raise_top(i, x_lo, x_hi)
        return self.face_top[None]

    @ti.func
    def _raise_top(self, i, x_lo, x_hi):
        if self.fields.kind[i] == FLUID and x_lo <= self.fields.pos[i][0] < x_hi:
            ti.atomic_max(self.face_top[None], self.fields.pos[i][1])

    def compute_forces(self, take_time_step: bool = False) -> float:
        """Stage II: the boundary model's work before the force pass (mDBC: the ghost nodes'
        densities), then the force pass; with `take_time_step`, the step's dt from it (and the
        maxima reset), else 0 (the symplectic half step's pass: its maxima count towards the next
        step's dt)."""
        moving_ghosts = self.use_piston and self.motion is not None and self.boundary.ghost_nodes  # mDBC's paddle
        self.boundary.before_forces(self.motion.acceleration(self.time) if moving_ghosts else 0.0)
        if self.use_friction and self.friction.use_column:
            self.friction.clear_bins()
            self.friction.bin_columns(self.fields.pos, self.fields.vel, self.fields.kind)
        return self.force_pass.forces(int(take_time_step))

    def pair_counts(self) -> dict:
        """Candidates and true neighbours per fluid particle of the force pass (`ForcePass.pair_counts`)."""
        return self.force_pass.pair_counts()

    def paddle(self, t: float) -> tuple[float, float]:
        """(x_p, u_p) of the wave maker at time t; (0, 0) without one."""
        if self.motion is None:
            return 0.0, 0.0
        return self.motion.position(t), self.motion.velocity(t)

    # ------------------------------------------------------------------ checkpoints
    def state_fields(self) -> dict:
        """Name -> field of everything a particle carries from step to step (tsph.sph.state),
        in the order the fields hold it now."""
        return self.state_decl.saved

    def state(self) -> dict[str, np.ndarray]:
        """The full state between two steps, exactly (restoring it continues bit for bit)."""
        return {**{k: f.to_numpy() for k, f in self.state_fields().items()},
                "time": np.float64(self.time), "steps": np.int64(self.steps),
                **({"absorber": self.motion.state.copy()} if self.absorbing else {})}

    def load_state(self, state: dict) -> None:
        for k, f in self.state_fields().items():  # a KeyError names a field the state lacks
            f.from_numpy(state["pos"] if k == "pos_built" and k not in state else state[k])  # the grid is rebuilt
        self.time, self.steps = float(state["time"]), int(state["steps"])
        if self.absorbing:
            self.motion.state = np.array(state["absorber"], dtype=float)
        self.neighbours.built = False

    # ------------------------------------------------------------------ host views
    def snapshot(self) -> dict[str, np.ndarray]:
        """Particle state on the host, in persistent-id order (the order of `Particles`)."""
        inv = np.argsort(self.fields.pid.to_numpy())  # pid is a permutation: this is its inverse
        return {name: f.to_numpy()[inv] for name, f in self.state_decl.snapshot.items()}

    def pressure(self, drho: np.ndarray) -> np.ndarray:
        return tait_pressure(drho, self.rho0, self.b_coef, self.gamma)

    @property
    def particle_steps(self) -> int:
        return self.n * self.steps

    def __repr__(self):
        return f"Solver(n={self.n}, fluid={self.n_fluid}, h={self.h:g}, c0={self.c0:.3g}, grid={self.grid.ncx}x{self.grid.ncy})"


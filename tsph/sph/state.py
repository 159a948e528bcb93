"""The per-particle state, declared once.

Each field a particle carries is a `Slot`: its name (the key in `Solver.state()`, checkpoints and
snapshots), the Taichi field, and what it takes part in:

* `moved`: the neighbour grid's reorder gathers it into cell order (it belongs to the particle,
  not to the slot in the arrays); fields recomputed every step from the moved ones are not;
* `saved`: `Solver.state()` holds it and `load_state` restores it, so a restored run continues
  bit for bit;
* `snapshot`: the snapshots (`Solver.snapshot`, in persistent-id order) hold it.

Every per-particle field is declared once with `PerParticle` (its kind, and whether it is
moved, saved, in snapshots) and allocated from that declaration by `allocate`, by its owner: the
solver, the integrator, the boundary model, the friction.  Each owner's `slots()` returns what it
allocated; the reorder, the checkpoints, the snapshots and the resume read the one list of them
(`ParticleState`).  Fields recomputed every step (accelerations, P/rho^2, ...) are declared too,
neither moved nor saved.
"""
from __future__ import annotations

from dataclasses import dataclass

import taichi as ti


@dataclass(frozen=True)
class Slot:
    name: str
    field: object
    moved: bool = True
    saved: bool = True
    snapshot: bool = False
    doc: str = ""


VEC, REAL, INT = "vec", "real", "int"  # a 2-vector, a float (f32 or f64 as Taichi runs), an i32


@dataclass(frozen=True)
class PerParticle:
    """The declaration of one per-particle field: `attr` on its owner, `name` in the state
    (default: attr)."""
    attr: str
    kind: str
    doc: str
    moved: bool = True
    saved: bool = True
    snapshot: bool = False
    name: str | None = None


def allocate(owner, n: int, declared: list[PerParticle]) -> list[Slot]:
    """Allocate each declared field of n particles as owner.<attr>; returns their slots."""
    slots = []
    for d in declared:
        field = ti.Vector.field(2, float, n) if d.kind == VEC else ti.field(float if d.kind == REAL else ti.i32, n)
        setattr(owner, d.attr, field)
        slots.append(Slot(d.name or d.attr, field, d.moved, d.saved, d.snapshot, d.doc))
    return slots


def like(field, n: int):
    """A new field of the same element type as `field` (the reorder's buffer)."""
    if isinstance(field, ti.MatrixField):
        return ti.Vector.field(field.n, field.dtype, n)
    return ti.field(field.dtype, n)


@ti.data_oriented
class ParticleFields:
    """The fields every particle carries, one object handed to each part of the solver: position,
    velocity, density deviation, kind and persistent id, the paddle's rest positions and the
    positions at the grid's last build (where a scene has them), and the force pass's outputs
    (dv/dt, d rho/dt, P / rho^2 and 1 / rho, recomputed every step)."""

    def __init__(self, n: int, piston: bool, skin: bool):
        self.n = n
        recomputed = {"moved": False, "saved": False}
        self.slots = allocate(self, n, [
            PerParticle("pos", VEC, "position [m]", snapshot=True),
            PerParticle("vel", VEC, "velocity [m/s]", snapshot=True),
            PerParticle("drho", REAL, "rho - rho0 [kg/m^3]", snapshot=True),
            PerParticle("kind", INT, "FLUID, WALL, PISTON or EXCLUDED (tsph.sph.particles)", snapshot=True),
            PerParticle("pid", INT, "persistent particle id (the index in Particles)"),
            *([PerParticle("pos_rest", VEC, "the paddle's particles at rest")] if piston else []),
            # the grid is rebuilt from it on restoring, as it was at its last build
            *([PerParticle("pos_built", VEC, "positions at the grid's last build")] if skin else []),
            PerParticle("acc", VEC, "dv/dt of the force pass", **recomputed),
            PerParticle("drho_dt", REAL, "d rho/dt of the force pass (Adami: the wall's new density)", **recomputed),
            PerParticle("pr", REAL, "P / rho^2, from drho", **recomputed),
            PerParticle("inv_rho", REAL, "1 / rho, from drho", **recomputed)])
        if not skin:
            self.pos_built = self.pos  # the grid bins the current positions


class ParticleState:
    """The slots of one run, in declaration order."""

    def __init__(self, slots: list[Slot]):
        names = [s.name for s in slots]
        if len(set(names)) != len(names):
            raise ValueError(f"particle state: a name is declared twice in {names}")
        self.slots = slots

    @property
    def moved(self) -> list:
        return [s.field for s in self.slots if s.moved]

    @property
    def saved(self) -> dict:
        return {s.name: s.field for s in self.slots if s.saved}

    @property
    def snapshot(self) -> dict:
        return {s.name: s.field for s in self.slots if s.snapshot}

"""The per-particle state, declared once.

Each field a particle carries is a `Slot`: its name (the key in `Solver.state()`, checkpoints and
snapshots), the Taichi field, and what it takes part in:

* `moved`: the neighbour grid's reorder gathers it into cell order (it belongs to the particle,
  not to the slot in the arrays); fields recomputed every step from the moved ones are not;
* `saved`: `Solver.state()` holds it and `load_state` restores it, so a restored run continues
  bit for bit;
* `snapshot`: the snapshots (`Solver.snapshot`, in persistent-id order) hold it.

The solver, the boundary model and the friction declare their slots (`slots()`); allocation
happens where the field is declared, and the reorder, the checkpoints, the snapshots and the
resume read this one list.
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


def like(field, n: int):
    """A new field of the same element type as `field` (the reorder's buffer)."""
    if isinstance(field, ti.MatrixField):
        return ti.Vector.field(field.n, field.dtype, n)
    return ti.field(field.dtype, n)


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

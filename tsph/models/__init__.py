"""Models beside the SPH solver, for a second opinion on what it computes (tsph.models.shallow_water:
the 1-D nonlinear shallow-water equations on a plane slope)."""

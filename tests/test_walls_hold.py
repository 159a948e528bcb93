"""Walls that hold the water at every resolution a case accepts: every bundled case at 6 to 14
particle rows over its depth and kernel supports h/dp 1.7 (the default) and 2.0 lays no water behind a wall
and no hole in a wall's rows at any corner (concave, convex, a beach's toe, the paddle's foot, the
composite beach's three slope changes and its wall corner), a few of them, run at rest and
under their first wave, keep every fluid particle inside, and the swash of case 2 at 20 rows goes
through no slope.  A particle found behind a wall fails
with its position and the wall vertex nearest it.  The whole matrix run in time:
docs/results/walls_hold (python -m tsph.studies.walls_hold)."""
import numpy as np
import pytest

from tsph.case.sections import bundled_cases, load_case
from tsph.layout.geometry import build_particles
from tsph.layout.walls import behind_walls, case_chains, nearest_vertex, polyline_distance
from tsph.sph.particles import FLUID
from tsph.studies.walls_hold import hold, overrides

LAYOUTS = [(name, rows, 1.7) for name in bundled_cases() for rows in (6, 8, 10, 14)] + \
          [(name, rows, 2.0) for name in bundled_cases() for rows in (6, 14)]


def _holes(chains, pos: np.ndarray, dp: float, layers: int = 3):
    """Around each corner of each chain, the point of its wall band (the solid side, from the line
    to (layers - 1/2) dp off it) farthest from every wall particle: (distance / dp, point, corner)."""
    worst = (0.0, None, None)
    for chain in chains:
        for corner in chain[1:-1]:
            g = np.arange(-layers * dp, layers * dp, 0.1 * dp)
            gx, gy = np.meshgrid(g, g)
            probe = corner + np.stack([gx.ravel(), gy.ravel()], axis=1)
            dist, side, beyond = polyline_distance(chain, probe)
            band = probe[(side > 0) & ~beyond & (dist <= (layers - 0.5) * dp)]
            near = pos[np.linalg.norm(pos - corner, axis=1) < (layers + 2) * dp]
            gap = np.min(np.linalg.norm(band[:, None] - near[None], axis=-1), axis=1) / dp
            if gap.max() > worst[0]:
                worst = (float(gap.max()), band[np.argmax(gap)], corner)
    return worst


@pytest.mark.slow
@pytest.mark.parametrize("name,rows,h_over_dp", LAYOUTS)
def test_no_water_is_laid_behind_a_wall_and_no_corner_has_a_hole(name, rows, h_over_dp):
    """No fluid particle on the solid side of a wall's line (a bed and the beach it meets taken
    as one line, so the water under a toe counts), and every point of the wall's band near a
    corner has a wall particle within 0.75 dp (a square lattice's own: 0.707 dp)."""
    case = load_case(name, overrides(name, rows, h_over_dp))
    p = build_particles(case)
    chains = case_chains(case)
    water = p.pos[p.kind == FLUID]
    behind = behind_walls(chains, water)
    if behind.any():
        xy = water[behind][0]
        v = nearest_vertex(chains, xy[None])[0]
        pytest.fail(f"{int(behind.sum())} fluid particles laid behind a wall, first at ({xy[0]:.4g}, {xy[1]:.4g}), "
                    f"nearest vertex ({v[0]:.4g}, {v[1]:.4g})")
    gap, point, corner = _holes(chains, p.pos[p.kind != FLUID], case.numerics.dp,
                                min(w.layers for w in case.geometry.walls))
    assert gap <= 0.75, f"a hole {gap:.2f} dp wide at {point} in the rows at the corner {corner}"


HELD = [("runup_case2", 10, 1.7),  # the README's first look before the walls were mended: lost water at 0.5 s
        ("runup_case4", 6, 1.7),  # a 1:3 beach at the coarsest
        ("dambreak", 6, 1.7), ("dambreak", 14, 2.0)]


@pytest.mark.slow
@pytest.mark.parametrize("name,rows,h_over_dp", HELD)
def test_the_walls_hold_the_water_at_rest_and_under_the_first_wave(name, rows, h_over_dp):
    held = hold(name, rows, h_over_dp, threads=1)
    assert held.status == "ok"
    assert not held.escapes, "; ".join(e.line() for e in held.escapes[:3])


SWASH = [("runup_case2", 20, 1.7, 32.0)]  # the ramp wave's swash, its backwash and the first developed wave's


@pytest.mark.slow
@pytest.mark.parametrize("name,rows,h_over_dp,end", SWASH)
def test_no_water_passes_through_the_slope_under_the_swash(name, rows, h_over_dp, end):
    """Under a swash one particle thick and its backwash nothing goes through the beach: no fluid
    particle more than 1 dp behind a wall's line (a swash pressed in past the first row's centres
    and pushed back out is allowed) and none taken out but over the beach's top end."""
    held = hold(name, rows, h_over_dp, end=end, threads=1)
    assert held.status == "ok"
    assert not held.through, "; ".join(e.line() for e in held.through[:3])


@pytest.mark.parametrize("sets,says", [
    (["geometry.water.0.box=[0,-1,20,0.5]"], "lies 1 m below the water it holds"),
    (["geometry.water.0.box=[-3,0,4,0.5]", "geometry.water.0.clip=false", "wavemaker.wave_height=0.2"],
     "water lies behind the paddle"),
])
def test_a_water_box_the_flume_cannot_hold_is_refused_naming_it(sets, says):
    from tsph.errors import CaseError

    with pytest.raises(CaseError, match=says) as err:
        build_particles(load_case("runup_case2", ["numerics.dp=0.25", *sets]))
    assert "geometry.water[0].box" in str(err.value)

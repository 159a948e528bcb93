"""The shallow-water second opinion (tsph.models.shallow_water) against exact solutions: Thacker's
planar oscillation in a parabolic basin (a moving shoreline on both sides), still water on a
slope, and the offshore boundary generating a wave of the height asked and letting a reflected
one out."""
import math

import numpy as np
import pytest

from tsph.models.shallow_water import G, ShallowWater, incident_left, plane_beach, regular_waves


def thacker(x, t, a=1.0, h0=0.5, b=0.5, centre=2.0):
    """Thacker (1981), the 1-D planar surface in a parabolic bowl z = h0 ((x - c)^2 / a^2 - 1):
    u = B sin(w t) everywhere wet, the surface the plane -(B w / g) cos(w t) (x - c) - B^2 / (4 g)
    cos(2 w t), w = sqrt(2 g h0) / a.  Returns (h, u, z, w)."""
    w = math.sqrt(2.0 * G * h0) / a
    surface = -(b * w / G) * math.cos(w * t) * (x - centre) - b * b / (4.0 * G) * math.cos(2.0 * w * t)
    z = h0 * ((x - centre) ** 2 / a**2 - 1.0)
    return np.maximum(surface - z, 0.0), b * math.sin(w * t), z, w


def test_thacker_basin_one_period_first_order():
    errors = []
    for dx in (0.02, 0.01):
        x = (np.arange(int(round(4.0 / dx))) + 0.5) * dx
        h, _, z, w = thacker(x, 0.0)
        model = ShallowWater(z, dx)
        model.h = h.copy()
        mass = model.h.sum()
        period = 2.0 * math.pi / w
        while model.t < period - 1e-12:
            model.step(None, dt_max=period - model.t)
        exact, u, _, _ = thacker(x, model.t)
        errors.append(np.abs(model.h - exact).sum() / exact.sum())
        assert model.h.sum() == pytest.approx(mass, rel=1e-12)  # conservative, walls closed
        wet, wet_exact = np.nonzero(model.h > 1e-3)[0], np.nonzero(exact > 1e-3)[0]
        assert abs(x[wet[0]] - x[wet_exact[0]]) <= 2 * dx and abs(x[wet[-1]] - x[wet_exact[-1]]) <= 2 * dx
    assert errors[0] < 0.015 and errors[1] < 0.6 * errors[0]  # 1.1 %, then 0.53 %: first order


def test_still_water_on_a_slope_stays_still():
    x, z = plane_beach(depth=2.0, slope=0.1, top=1.0, toe_distance=4.0, dx=0.05)
    model = ShallowWater(z, 0.05)
    for _ in range(200):
        model.step(incident_left(2.0, lambda t: 0.0)(model.t))
    assert np.max(np.abs(model.velocity())) < 1e-10
    assert np.max(np.abs(model.h + np.minimum(z, 0.0))) < 1e-10


def test_offshore_boundary_makes_the_wave_and_lets_the_reflection_out():
    """A small long wave (H/d = 0.01, kd = 0.2) into a flat channel two wavelengths long, closed
    by a wall.  Near the boundary, before the reflection returns, its height is H.  At the wall
    the standing wave is 2H less the first-order scheme's damping over its path (6 % here, dx =
    L / 300), and with the reflection let out at the boundary it stays so: a boundary that
    reflected would pump the channel up period after period."""
    depth, height, period, dx = 1.0, 0.01, 10.0, 0.1
    c = math.sqrt(G * depth)
    length = 2.0 * c * period
    x = (np.arange(int(length / dx)) + 0.5) * dx
    model = ShallowWater(np.full_like(x, -depth), dx)
    boundary = incident_left(depth, regular_waves(height, period))
    gauge = int(1.0 / dx)  # 1 m from the boundary
    times, at_gauge, wall = [], [], []
    while model.t < 10 * period:
        model.step(boundary(model.t))
        times.append(model.t)
        at_gauge.append(model.h[gauge] - depth)
        wall.append(model.h[-1] - depth)
    times, at_gauge, wall = np.array(times), np.array(at_gauge), np.array(wall)
    before = (times > period + x[gauge] / c) & (times < (2 * length - x[gauge]) / c)
    assert np.ptp(at_gauge[before]) == pytest.approx(height, rel=0.01)
    late, later = (times > 5 * period) & (times < 7 * period), times > 8 * period
    assert np.ptp(wall[late]) == pytest.approx(2 * height, rel=0.08)
    assert np.ptp(wall[later]) == pytest.approx(np.ptp(wall[late]), rel=0.01)


def test_the_run_up_gauge_reads_the_still_level_in_still_water():
    """As the SPH `edge` gauge: the bed where the water is wet_depth deep, plus wet_depth, so
    still water reads 0 (the still level) to within a cell's rise, whatever wet_depth."""
    slope, dx = 0.1, 0.02
    _, z = plane_beach(2.0, slope, 1.0, 4.0, dx)
    model = ShallowWater(z, dx)
    for wet_depth in (0.01, 0.05, 0.2):
        assert abs(model.shoreline(wet_depth)) <= slope * dx

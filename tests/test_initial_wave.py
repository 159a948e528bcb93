"""A wave laid from theory at t = 0 (tsph.solitary, tsph.layout.initial_wave) and the propagation
benchmark's measure of it (tsph.analysis.propagation)."""
import math

import numpy as np
import pytest

from tsph.case.sections import CaseError, load_case
from tsph.layout.geometry import build_particles
from tsph.observe.probes import make_probes
from tsph.solitary import SolitaryWave, keulegan_height
from tsph.sph.particles import FLUID

COARSE = ["numerics.dp=0.02"]  # d/10


def test_the_solitary_wave_is_a_steady_solution_of_its_own_equations():
    wave = SolitaryWave(0.06, 0.2, crest=1.0)
    x = np.linspace(-4.0, 6.0, 20001)
    eta = wave.eta(x)
    assert eta.max() == pytest.approx(0.06, rel=1e-6)
    assert np.trapezoid(eta, x) == pytest.approx(wave.volume, rel=1e-6)  # 2 A / kappa
    # a steady wave carries its water: (d + eta) (c - u) = c d everywhere
    assert np.allclose((0.2 + eta) * (wave.celerity - wave.u(x)), wave.celerity * 0.2)
    # half height where the theory says
    above = x[eta >= 0.03]
    assert above[-1] - above[0] == pytest.approx(wave.half_height_width, abs=2 * (x[1] - x[0]))
    # the pressure is zero at the surface, hydrostatic far from the wave, below it under the crest
    assert wave.pressure(1.0, 0.26, 1000.0) == pytest.approx(0.0, abs=1e-6)
    assert wave.pressure(-3.0, 0.0, 1000.0) == pytest.approx(1000 * 9.81 * 0.2, rel=1e-6)
    assert wave.pressure(1.0, 0.0, 1000.0) < 1000 * 9.81 * 0.26
    # w = -z du/dx: upward ahead of the crest, downward behind it, zero on the bed
    assert wave.velocity(1.2, 0.1)[1] > 0 > wave.velocity(0.8, 0.1)[1]
    assert wave.velocity(1.2, 0.0)[1] == 0.0
    left = SolitaryWave(0.06, 0.2, crest=1.0, direction=-1)
    assert left.u(1.0) == pytest.approx(-wave.u(1.0)) and left.eta(0.5, t=1.0) == pytest.approx(wave.eta(1.5, t=1.0))


def test_keulegan_damping_is_small_and_grows_with_distance():
    assert keulegan_height(0.06, 0.2, 0.0) == pytest.approx(0.06)
    heights = [keulegan_height(0.06, 0.2, x) for x in (2.0, 4.0, 8.0)]
    assert 0.06 > heights[0] > heights[1] > heights[2] > 0.95 * 0.06  # ~2 % over 40 d at lab scale
    assert keulegan_height(0.06, 0.2, 8.0, width=0.4) < heights[2]  # side walls damp too


def test_the_wave_is_laid_on_the_lattice_with_its_velocities_and_the_gauges_zeroed_on_still_water():
    case = load_case("solitary_flat_bed", COARSE)
    p = build_particles(case)
    wave = SolitaryWave(0.06, 0.2, crest=1.6)
    raised = p.wave
    assert raised.sum() * 0.02**2 == pytest.approx(wave.volume, rel=0.10)  # whole nodes under the surface
    assert np.all(p.pos[raised, 1] > 0.2) and np.all(p.kind[raised] == FLUID)
    fluid = p.kind == FLUID
    assert p.vel[fluid, 0].max() == pytest.approx(wave.celerity * 0.06 / 0.26, rel=0.02)
    assert np.all(p.vel[~fluid] == 0.0)
    rest = p.at_rest()
    assert len(rest["pos"]) == p.n - raised.sum()
    gauges = {g.spec.name: g for g in make_probes(case, rest=rest)}
    snap = {"pos": p.pos, "kind": p.kind}
    assert gauges["G00"].measure(snap)[0] == pytest.approx(0.06, abs=0.02)  # the crest, to a node
    assert gauges["G40"].measure(snap)[0] == pytest.approx(0.0, abs=1e-9)  # still water far ahead


@pytest.mark.parametrize("overrides, expected", [
    (["initial_wave.height=0.2"], "initial_wave.height = 0.2: a solitary wave in d = 0.2 m must be <= 0.156 m"),
    (["initial_wave.crest=13"], "initial_wave.crest = 13: must lie over the water, in (0, 12) m"),
    (["numerics.settle=0.5"], "numerics.settle = 0.5: must be 0 with an initial wave"),
    (["initial_wave.travels=up"], "initial_wave.travels = 'up': must be one of '+x', '-x'"),
])
def test_a_bad_initial_wave_is_one_line_naming_the_field(overrides, expected):
    with pytest.raises(CaseError) as info:
        load_case("solitary_flat_bed", overrides)
    assert expected in str(info.value) and "\n" not in str(info.value)


def test_the_wave_travels_at_its_celerity_and_the_benchmark_reads_it(tmp_path):
    """To 1.5 s at d/10 (H/dp = 3): the crest passes the gauges 5 and 10 d out at the theory's
    celerity within 5 % (sqrt(g d), a wave laid without its velocities' speed, is 12 % below;
    over 5 d at this dp the crest's time is known to +-0.03 s: the benchmark's 1 % is over 35 d at
    H/dp >= 6), still within 20-25 % of its height, and the report reads it."""
    from tsph.simulation import Simulation
    from tsph.analysis.propagation import propagation

    case = load_case("solitary_flat_bed", [*COARSE, "end_time=1.5", "output.snapshot_interval=0.75"])
    sim = Simulation(case, threads=2, out_dir=tmp_path / "run", render=False)
    sim.run()
    r = propagation(tmp_path / "run")
    g5, g10 = (next(g for g in r["gauges"] if g["name"] == n) for n in ("G05", "G10"))
    assert 0.8 < g5["crest_over_H"] < 1.05 and 0.75 < g10["crest_over_H"] < 1.05
    assert abs(r["celerity_error"]) < 0.05, r["celerity_m_s"]
    assert math.isfinite(g5["half_height_s"])
    assert len(r["snapshots"]) == 3 and abs(r["energy_laid_vs_theory"]) < 0.1
    # tsph validate's report of it: its section, its row, its plot
    from tsph.studies.validate import benchmark_of, compare, write_report

    assert benchmark_of(tmp_path / "run") == "propagation_H0.3"
    row = compare("propagation_H0.3", tmp_path / "run")
    assert row["defaults"] and row["crest_error"] == r["crest_error"]
    report = write_report(tmp_path, [row]).read_text()
    assert "Propagation: a solitary wave H/d = 0.3" in report and "Keulegan" in report
    assert (tmp_path / "propagation_H0.3.png").is_file()
    assert "crest height / initial" in (tmp_path / "report.csv").read_text()


def test_a_wave_below_half_a_particle_is_said_to_be_laid_as_its_velocities_alone():
    """Synolakis' 5.6 mm wave at d/20 (dp = 15 mm): no node under its crest, so no raised particle;
    the case says so before the run, and names the dp that lays its surface."""
    from tsph.case.sections import ignored_fields

    coarse = load_case("synolakis_solitary", ["numerics.dp=0.015"])
    assert build_particles(coarse).wave.sum() == 0
    assert any("no lattice node lies under its crest" in line and "numerics.dp < 0.0111" in line
               for line in ignored_fields(coarse))
    assert not any("no lattice node" in line for line in ignored_fields(load_case("synolakis_solitary")))

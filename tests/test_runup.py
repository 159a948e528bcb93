"""Run-up cases: references, gauges, the seven case files and the moving paddle."""
import math

import numpy as np
import pytest

from tsph.case.sections import CaseError, case_from_dict, load_case
from tsph.layout.geometry import build_particles
from tsph.sph.particles import FLUID, PISTON
from tsph.observe.probes import RunupGauge, wave_height
from tsph.analysis.runup import hunt, iribarren, references, runup_summary, slope_travel_time, spm, travel_time, wave_maxima
from tsph.simulation import Simulation
from tsph.wavemaker import make_motion

PAPER_CASES = [(1, 4, 10, 0.5, 2), (2, 8, 10, 1.0, 2), (3, 8, 5, 1.0, 2), (4, 8, 3, 1.0, 2),
               (5, 10, 10, 2.0, 4), (6, 10, 5, 2.0, 4), (7, 10, 3, 2.0, 4)]


def test_hunt_and_spm_formulas():
    # case 2: L0 = 9.81 * 64 / 2 pi = 99.92 m, xi = 0.1 / sqrt(1 / 99.92) = 0.9996, R = xi H
    assert iribarren(1.0, 8.0, 0.1) == pytest.approx(0.9996, abs=1e-4)
    assert hunt(0.5, 8.0, 0.1) == pytest.approx(0.5 * 0.1 / math.sqrt(0.5 / 99.92), rel=1e-4)  # 0.7068 m
    assert spm(1.0, 8.0, 2.0, 0.1) == pytest.approx(1.002 * iribarren(1.0, 8.0, 0.1))  # plunging branch
    # the blend is continuous at xi = 2 and xi = 3.5 (vary H on a 1:3 slope)
    for xi_edge in (2.0, 3.5):
        h = (1 / 3 / xi_edge) ** 2 * 9.81 * 64 / (2 * math.pi)
        below, above = spm(h * 1.0001, 8.0, 2.0, 1 / 3), spm(h * 0.9999, 8.0, 2.0, 1 / 3)
        assert below == pytest.approx(above, rel=1e-3)


def test_wave_height_of_a_sampled_sine():
    t = np.linspace(0, 40, 4001)
    eta = 0.25 * np.sin(2 * np.pi * t / 4.0) + 0.01
    assert wave_height(t, eta, t_from=8.0) == pytest.approx(0.5, rel=1e-3)


def _beach_case(dp):
    return {"name": "beach", "end_time": 1.0, "numerics": {"dp": dp},
            "geometry": {"walls": [{"name": "beach", "points": [[0.0, 0.0], [10.0, 2.0]]}],
                         "water": [{"box": [0.0, 0.0, 5.0, 1.0], "clip": True}]}}


def _beach_gauge(method, dp=0.02):
    case = case_from_dict({**_beach_case(dp), "output": {"probes": [
        {"kind": "runup", "wall": "beach", "layer": 2.0, "method": method, "wet_depth": 2 * dp}]}})
    return RunupGauge(case.output.probes[0], case, None)


def _on_slope(x_from, x_to, layers, dp, slope=0.2):
    """Particle layers (1.02 dp apart normal-ish, as DBC holds them) on the 1:5 slope."""
    return [(x, slope * x + (k + 0.5) * dp * 1.02) for x in np.arange(x_from, x_to, dp) for k in range(layers)]


@pytest.mark.parametrize("method", ["edge", "top_particle"])
def test_runup_gauge_finds_the_edge_and_ignores_a_splash(method):
    dp, slope = 0.02, 0.2
    probe = _beach_gauge(method, dp)
    # water on the slope up to y = 1.3: a tongue of three particle layers above the surface
    pos = np.array([p for p in _on_slope(0.0, 6.5, 3, dp) if p[1] <= 1.3 + 1e-9])
    splash = np.array([[7.5, slope * 7.5 + 0.5 * dp]])  # a lone particle higher up, on the surface
    snap = {"pos": np.vstack([pos, splash]), "kind": np.zeros(len(pos) + 1, int)}
    r = probe.measure(snap)[0]
    top = pos[(pos[:, 1] - slope * pos[:, 0]) < 2 * dp * 1.02, 1].max()  # highest in the layer
    assert r == pytest.approx(top + 0.5 * dp - 1.0, abs=2 * dp)
    assert r < splash[0, 1] - 1.0 - 0.1


def test_edge_gauge_ignores_the_backwash_sheet_the_top_particle_gauge_reads():
    """Still water up to y = 1.0 (the still level, shoreline x = 5) and, above it, a sheet one
    particle thick up to x = 6.5 (y = 1.3), as backwash leaves on a slope: the edge gauge reads
    the water's edge (R ~ 0), the top-particle gauge the sheet's top (R ~ 0.3).  Then a tongue
    over it with gaps, a void at the bed under the water, and a jet in flight beyond it."""
    dp = 0.02
    body = [(x, y) for x in np.arange(0.5 * dp, 5.0, dp) for y in np.arange(0.5 * dp, 1.0, dp) if y > 0.2 * x + dp]
    sheet = [p for p in _on_slope(5.0, 6.5, 1, dp)]
    pos = np.array(body + sheet)
    snap = {"pos": pos, "kind": np.zeros(len(pos), int)}
    assert _beach_gauge("edge", dp).measure(snap)[0] == pytest.approx(0.0, abs=3 * dp)
    assert _beach_gauge("top_particle", dp).measure(snap)[0] == pytest.approx(0.3, abs=2 * dp)
    # a one-bin gap in the body is bridged; a longer dry stretch ends the water
    # a tongue of three layers beyond the shoreline counts; a one-bin gap in it (2 dp along the
    # slope) is bridged, a longer dry stretch ends the water
    tongue = _on_slope(4.5, 6.5, 3, dp)  # over the still wedge's thin end, as an uprush covers it
    along = lambda p: (p[0] + 0.2 * p[1]) / np.hypot(1.0, 0.2)  # noqa: E731  arc length of p's foot
    for cut, x_end in ((0.0, 6.5), (1.8 * dp, 6.5), (0.2, 5.6)):
        pos = np.array(body + [p for p in tongue if not 5.6 <= along(p) < 5.6 + cut])
        r = _beach_gauge("edge", dp).measure({"pos": pos, "kind": np.zeros(len(pos), int)})[0]
        assert r == pytest.approx(0.2 * x_end + 3 * dp - 1.0, abs=2 * dp), cut
    # a void on the slope under deep water (a cavity a breaker traps) is passed, not the edge;
    # a jet in flight beyond the tongue, which touches no bin, is not the edge either
    dist = lambda p: (p[1] - 0.2 * p[0]) / np.hypot(1.0, 0.2)  # noqa: E731  height above the slope
    cavity = [p for p in body + tongue if not (2.0 <= along(p) < 2.4 and dist(p) < 8 * dp)]
    jet = [(x, y + 10 * dp) for x, y in _on_slope(6.5, 7.5, 3, dp)]
    for pos in (cavity, cavity + jet):
        pos = np.array(pos)
        r = _beach_gauge("edge", dp).measure({"pos": pos, "kind": np.zeros(len(pos), int)})[0]
        assert r == pytest.approx(0.2 * 6.5 + 3 * dp - 1.0, abs=2 * dp)


def test_edge_gauge_measures_the_sheet_beyond_the_edge():
    """Still water up to the still level (shoreline x = 5) and a sheet one particle thick on to
    x = 6.5, as in the test above: the wire at 2 dp reads R ~ 0 and reports the sheet beyond it,
    its tip at the sheet's end (y = 1.3), long from where still water is 2 dp deep, one row thick
    (~dp), and its mass rho0 x length x thickness; a wire at dp / 2 reads the sheet's end and
    no sheet beyond it.  Columns: t, runup, tip, sheet_length, sheet_thickness, sheet_mass."""
    dp = 0.02
    body = [(x, y) for x in np.arange(0.5 * dp, 5.0, dp) for y in np.arange(0.5 * dp, 1.0, dp) if y > 0.2 * x + dp]
    pos = np.array(body + _on_slope(4.9, 6.5, 1, dp))  # on from where the body's lowest row ends
    snap = {"pos": pos, "kind": np.zeros(len(pos), int)}
    gauge = _beach_gauge("edge", dp)
    assert gauge.columns == ("t", "runup", "tip", "sheet_length", "sheet_thickness", "sheet_mass")
    runup, tip, length, thickness, mass = gauge.measure(snap)
    assert runup == pytest.approx(0.0, abs=3 * dp)
    assert tip == pytest.approx(0.3, abs=2 * dp)
    x_edge = (1.0 - 2 * dp * np.hypot(1.0, 0.2)) / 0.2  # still water 2 dp deep ends there
    assert length == pytest.approx((6.5 - x_edge) * np.hypot(1.0, 0.2), abs=3 * dp)
    assert thickness == pytest.approx(dp, rel=0.25)
    assert mass == pytest.approx(1000.0 * length * thickness, rel=1e-9)
    thin = case_from_dict({**_beach_case(dp), "output": {"probes": [
        {"kind": "runup", "wall": "beach", "method": "edge", "wet_depth": 0.5 * dp}]}})
    runup, tip, length, thickness, mass = RunupGauge(thin.output.probes[0], thin, None).measure(snap)
    assert runup == pytest.approx(0.3, abs=2 * dp) and tip == pytest.approx(0.3, abs=2 * dp)
    assert length < 2 * dp and mass < 1000.0 * 2 * dp * dp
    # no water on the slope: NaN run-up, no sheet
    assert np.isnan(gauge.measure({"pos": np.array([[1.0, 5.0]]), "kind": np.zeros(1, int)})[0])


@pytest.mark.parametrize("n, T, s, H, d", PAPER_CASES)
def test_paper_case_files_load_and_build(n, T, s, H, d):
    case = load_case(f"runup_case{n}")
    wm = case.wavemaker
    assert (wm.period, wm.wave_height, case.depth) == (T, H, d)
    beach = [w for w in case.geometry.walls if w.name == "beach"][0]
    (x0, y0), (x1, y1) = beach.points
    assert (y1 - y0) / (x1 - x0) == pytest.approx(1.0 / s)
    # the ramp wave and four developed waves reach the shoreline, and not much more is run
    first = (wm.ramp_periods * T + travel_time(wm.x0, x0, T, d) + slope_travel_time(x0, x0 + d * s, d))
    assert first + 4.3 * T <= case.end_time <= first + 5 * T
    motion = make_motion(wm, case.depth, 9.81, case.end_time)
    p = build_particles(case, motion.stroke_range)
    fluid = p.pos[p.kind == FLUID]
    beach_y = np.where(fluid[:, 0] > x0, (fluid[:, 0] - x0) / s, -np.inf)
    assert np.all(fluid[:, 1] > beach_y) and fluid[:, 1].max() < d  # none under the beach, none above d
    assert fluid[:, 0].min() > 0 and np.sum(p.kind == PISTON) > 0
    assert p.domain_lo[0] < -motion.stroke_range[0]  # room for the back stroke
    assert load_case(f"runup_case{n}", ["numerics.dp=0.02"]).numerics.dp == 0.02  # paper's resolution


@pytest.mark.parametrize("absorption", [False, True])
def test_paddle_particles_follow_the_motion_exactly(absorption):
    """The paddle's particles sit at rest + x_p(t) and move at u_p(t); with absorption u_p
    changes at the end of each step, after they moved, so only their position is checked."""
    case = load_case("runup_case1", ["numerics.dp=0.1", "end_time=0.6", "output.interval=0.3",
                                     f"wavemaker.absorption={str(absorption).lower()}"])
    sim = Simulation(case, threads=2, out_dir=False)
    rest = sim.particles.pos[sim.particles.kind == PISTON]
    summary = sim.run()
    assert summary.status == "ok"
    snap = sim.solver.snapshot()
    moved = snap["pos"][snap["kind"] == PISTON]
    xp, up = sim.motion.position(sim.t), sim.motion.velocity(sim.t)
    assert xp > 0 and up > 0  # pushing, early in the ramp
    np.testing.assert_allclose(moved[:, 0] - rest[:, 0], xp, atol=1e-6)
    np.testing.assert_allclose(moved[:, 1], rest[:, 1], atol=0)
    if not absorption:
        np.testing.assert_allclose(snap["vel"][snap["kind"] == PISTON][:, 0], up, rtol=1e-5)


def test_csv_paddle_motion_and_a_bad_series(tmp_path):
    good = tmp_path / "motion.csv"
    good.write_text("t,x\n0,0\n1,0.1\n2,0.1\n")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,0\n0,1\n")
    case_file = tmp_path / "flume.toml"
    case_file.write_text(
        'end_time = 1.0\n[numerics]\ndp = 0.05\n[wavemaker]\nkind = "csv"\ncsv = "motion.csv"\nheight = 1.0\n'
        '[[geometry.walls]]\npoints = [[-1.0, 0.0], [3.0, 0.0]]\n[[geometry.water]]\nbox = [0.0, 0.0, 2.0, 0.5]\n')
    case = load_case(case_file)
    motion = make_motion(case.wavemaker, case.depth, 9.81, case.end_time)
    path = [motion.position(t) for t in np.linspace(0.0, 2.0, 201)]
    assert motion.position(1.0) == pytest.approx(0.1) and 0.0 < motion.position(0.5) < 0.1
    assert np.all(np.diff(path) >= -1e-12) and max(path) <= 0.1 + 1e-12  # forward only, never past the record
    assert motion.stroke_range == pytest.approx((0.0, 0.1))
    from tsph.case.sections import CaseError
    with pytest.raises(CaseError, match="wavemaker.csv = .*bad.csv.*not a 't, x' time series"):
        make_motion(load_case(case_file, [f"wavemaker.csv={bad}"]).wavemaker, 0.5, 9.81, 1.0)
    with pytest.raises(CaseError, match="wavemaker.csv = .*: no such file"):
        load_case(case_file, ["wavemaker.csv=/nonexistent.csv"])


def test_runup_table_and_fit_statistics():
    from tsph.studies.sweep import fit_stats, runup_table
    s = fit_stats([1.1, 2.2, 3.3], [1.0, 2.0, 3.0])
    assert s["r2"] == pytest.approx(1.0) and s["rmse"] == pytest.approx(math.sqrt((0.01 + 0.04 + 0.09) / 3))
    rows = [{"case": f"c{i}", "param": "friction.method", "value": v, "R": R, "R_hunt": 1.0 * i, "R_spm": 1.1 * i,
             "error_hunt": R / i - 1, "error_spm": R / (1.1 * i) - 1}
            for i in (1, 2, 3) for v, R in (("none", 1.6 * i), ("smoothed", 1.05 * i))]
    table = runup_table(rows)
    assert table[0][:3] == ["case", "R_hunt", "R_spm"] and len(table) == 1 + 3 + 4
    rmse_hunt = table[5]
    assert rmse_hunt[0] == "rmse vs hunt" and float(rmse_hunt[3]) > float(rmse_hunt[6])  # friction closer
    assert runup_table([{"case": "x", "R": None}]) == []
    rows[0]["status"] = "failed"  # a stopped run's partial R is left out of the table
    assert runup_table(rows)[1][3] == ""


@pytest.mark.slow
def test_regular_wave_flume_makes_the_target_height():
    """0.4 m deep flume, T = 1.84 s (kd = 0.75, as paper case 1), H = 0.1 m, dp = 0.02 m: the wave
    height at a gauge three depths from the paddle, measured after the ramp-in and the travel and
    before the beach's reflection returns, is within 10 % of the target."""
    raw = {"name": "flume", "end_time": 7.7, "numerics": {"dp": 0.02},
           "wavemaker": {"kind": "regular", "height": 0.6, "wave_height": 0.1, "period": 1.84, "ramp_periods": 1.0},
           "geometry": {"walls": [{"name": "bed", "points": [[-0.3, 0.0], [5.0, 0.0]]},
                                  {"name": "beach", "points": [[5.0, 0.0], [7.4, 0.8]]}],
                        "water": [{"box": [0.0, 0.0, 6.2, 0.4], "clip": True}]},
           "output": {"interval": 0.02, "probes": [{"kind": "wave_gauge", "name": "g3d", "x": 1.2},
                                                   {"kind": "wave_gauge", "name": "ga", "x": 0.86},
                                                   {"kind": "wave_gauge", "name": "gb", "x": 1.6},
                                                   {"kind": "wave_gauge", "name": "on_beach", "x": 5.3}]}}
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    summary = sim.run()
    assert summary.status == "ok"
    gauge = summary.validation.wave_height["g3d"]
    assert 4.0 < gauge.from_t < 5.0
    assert gauge.H_measured == pytest.approx(0.1, rel=0.10)
    # the three gauges over the flat bed (not the one on the beach) separate the waves, before
    # the beach's reflection is back: incident height as the gauge's, little reflected
    sep = summary.validation.reflection
    assert sep.gauges_x == [1.2, 0.86, 1.6] and sep.periods == 1 and sep.conditioning > 3.0
    assert sep.H_incident == pytest.approx(gauge.H_measured, rel=0.10) and sep.K_r < 0.15


def test_wet_depth_is_in_metres_and_old_min_depth_loads_as_the_same_depth():
    """A run folder's case.json from before wet_depth says min_depth [dp]: it loads as the same
    threshold in metres, so old runs re-measure as they were; edge without a wave maker to take
    the default from asks for wet_depth."""
    raw = {"name": "beach", "end_time": 1.0, "numerics": {"dp": 0.05},
           "geometry": {"walls": [{"name": "beach", "points": [[0.0, 0.0], [10.0, 2.0]]}],
                        "water": [{"box": [0.0, 0.0, 5.0, 1.0], "clip": True}]},
           "output": {"probes": [{"kind": "runup", "wall": "beach", "method": "edge", "min_depth": 2.0}]}}
    case = case_from_dict(raw)
    assert case.output.probes[0].wet_depth == pytest.approx(0.1)
    del raw["output"]["probes"][0]["min_depth"]
    with pytest.raises(CaseError, match="wet_depth"):
        RunupGauge(case_from_dict(raw).output.probes[0], case_from_dict(raw), None)
    runup = [p.name for p in load_case("runup_case2").output.probes].index("runup")
    wavy = load_case("runup_case2", [f"output.probes.{runup}.wet_depth=0.2"])
    assert wavy.output.probes[runup].wet_depth == 0.2 and load_case("runup_case2").output.probes[runup].wet_depth == 0.05


# (T, H, d, tan beta) of the seven cases and their references computed by hand (linear shoaling
# Ks = sqrt(c_g0 / c_g), H0 = H / Ks, xi0 = tan beta / sqrt(H0 / L0), Hunt R = xi0 H0, Miche's
# non-breaking limit sqrt(pi / (2 beta)) H), independently of tsph.analysis.runup
SEVEN = {1: ((4, 0.5, 2, 0.1), 0.9547, 0.691, 0.3617, 1.9850, "hunt"),
         2: ((8, 1.0, 2, 0.1), 1.2256, 1.107, 0.9029, 3.9699, "hunt"),
         3: ((8, 1.0, 2, 0.2), 1.2256, 2.213, 1.8059, 2.8209, "hunt"),
         4: ((8, 1.0, 2, 1 / 3), 1.2256, 3.689, 3.0098, 2.2095, "nonbreaking"),
         5: ((10, 2.0, 4, 0.1), 1.1626, 0.953, 1.6389, 7.9398, "hunt"),
         6: ((10, 2.0, 4, 0.2), 1.1626, 1.905, 3.2778, 5.6418, "hunt"),
         7: ((10, 2.0, 4, 1 / 3), 1.1626, 3.176, 5.4630, 4.4191, "nonbreaking")}


@pytest.mark.parametrize("case", sorted(SEVEN))
def test_references_on_the_deep_water_height(case):
    """Hunt on H0 (not on the height at depth d), valid below xi0 = 2.3; beyond it (cases 4 and
    7) the non-breaking limit is the reference; the bundled case files carry these waves."""
    (period, height, depth, slope), ks, xi0, r_hunt, r_nb, valid = SEVEN[case]
    ref = references(height, period, depth, slope)
    assert ref["Ks"] == pytest.approx(ks, abs=1e-4) and ref["H0"] == pytest.approx(height / ks, rel=1e-4)
    assert ref["xi0"] == pytest.approx(xi0, abs=1e-3)
    assert ref["R_hunt"] == pytest.approx(r_hunt, abs=1e-4) and ref["R_nonbreaking"] == pytest.approx(r_nb, abs=1e-4)
    assert ref["reference"] == valid
    assert ref["R_reference"] == ref["R_hunt" if valid == "hunt" else "R_nonbreaking"]
    assert ref["R_hunt_on_H"] == pytest.approx(r_hunt * ks**0.5, rel=1e-3)  # R = tan(beta) sqrt(H L0)
    c = load_case(f"runup_case{case}")
    beach = next(w for w in c.geometry.walls if w.name == "beach").points
    assert (c.wavemaker.period, c.wavemaker.wave_height, c.paddle_depth) == (period, height, depth)
    assert (beach[1][1] - beach[0][1]) / (beach[1][0] - beach[0][0]) == pytest.approx(slope)


def test_run_up_is_read_per_wave_from_the_records_maxima():
    """A synthetic record, T = 8 s: a ramp wave (0.7 m at 17 s), four developed waves 2 s later
    each period than linear celerity would say (1.0, 1.1, 0.9, 1.0 m), each with a backwash
    shoulder and a second surge in the trough after it, and a rise cut by the record's end: the
    ramp wave is left out, each developed wave's maximum counts once, the surges and the rise do
    not; R is their mean and the spread is reported."""
    t = np.arange(0.0, 58.0, 0.05)
    peaks = [(17.0, 0.7), (27.0, 1.0), (35.0, 1.1), (43.0, 0.9), (51.0, 1.0)]
    r = np.full_like(t, -0.2)
    for tp, height in peaks:
        r = np.maximum(r, height * np.exp(-((t - tp) / 1.2) ** 2))
        r = np.maximum(r, 0.4 * height * np.exp(-((t - tp - 2.5) / 0.6) ** 2))  # the backwash shoulder
        r = np.maximum(r, 0.7 * height * np.exp(-((t - tp - 4.0) / 0.5) ** 2))  # a second surge, in the trough
    r = np.maximum(r, 1.3 * np.clip((t - 57.0) / 1.0, 0, None))  # still rising at the end
    r[(t > 30) & (t < 30.2)] = np.nan  # a gap in the record
    assert [(round(tp, 2), round(h, 3)) for tp, h in wave_maxima(t, r, 8.0)] == peaks
    out = runup_summary(t, r, 1.0, 8.0, 2.0, 0.1, ramp_waves=1)
    assert out["ramp_waves"] == [0.7] and out["per_wave"] == [1.0, 1.1, 0.9, 1.0] and out["waves"] == 4
    assert out["R"] == pytest.approx(1.0) and out["spread"] == pytest.approx(0.2)
    assert out["error_reference"] == pytest.approx(1.0 / out["R_hunt"] - 1.0) and out["reference"] == "hunt"
    assert runup_summary(t[:300], r[:300], 1.0, 8.0, 2.0, 0.1, ramp_waves=1)["R"] is None  # the ramp wave only


def test_a_bump_on_the_backwash_sheet_is_no_wave():
    """One crest (1 m at 10 s), then the sheet it leaves at 0.3 m with a 3 cm bump at 17 s (the
    largest sample within 0.4 T of it, 0.9 T after the crest) before the rundown: the bump rises
    3 cm out of its dips, not the tenth of its height above the floor that a wave's maximum does."""
    t = np.arange(0.0, 30.0, 0.05)
    r = np.where((t > 11.0) & (t < 22.0), 0.3, -0.2)
    r = np.maximum(r, np.exp(-((t - 10.0) / 1.2) ** 2))
    r = np.maximum(r, 0.33 - 2.0 * np.abs(t - 17.0) * ((t > 16.5) & (t < 17.5)) - 9 * ((t <= 16.5) | (t >= 17.5)))
    assert [(round(tp, 2), round(h, 3)) for tp, h in wave_maxima(t, r, 8.0)] == [(10.0, 1.0)]


def test_run_up_is_also_given_above_the_mean_level_at_the_toe_gauge():
    """Case 2's records made up: the three flat-bed gauges carry the target wave about a mean
    level 0.12 m below the still water (a closed flume's beach holds that water), a gauge on the
    slope carries another level, and the run-up gauge four 0.9 m waves after a ramp wave: R is
    0.9 m from the still level and 1.02 m from the toe gauge's mean level, the array's gauge
    nearest the beach; each gauge's own mean level is in its wave-height block."""
    from types import SimpleNamespace

    from tsph.analysis.validation import validate

    case = load_case("runup_case2")
    t = np.arange(0.0, case.end_time, 0.05)
    omega = 2.0 * math.pi / case.wavemaker.period
    gauges = [p for p in case.output.probes if p.kind == "wave_gauge"]

    def probe(spec, values, points=None):
        return SimpleNamespace(spec=spec, name=spec.name, points=points, diagnostics=(),
                               table=lambda: np.column_stack([t, values]))

    probes = [probe(p, -0.12 + 0.5 * np.cos(omega * t - 0.18 * p.x)) for p in gauges]
    probes.append(probe(SimpleNamespace(kind="wave_gauge", name="on_slope", x=30.0), 0.3 + 0.0 * t))
    first = 20.0
    run = np.full_like(t, -0.3)
    for k in range(5):
        run = np.maximum(run, (0.6 if k == 0 else 0.9) * np.exp(-((t - first - 8.0 * k) / 1.0) ** 2))
    beach = next(w for w in case.geometry.walls if w.name == "beach").points
    spec = next(p for p in case.output.probes if p.name == "runup")
    probes.append(probe(spec, run, points=beach))
    v = validate(case, probes)
    r = v.runup["runup"]
    assert r.per_wave == pytest.approx([0.9] * 4, abs=1e-3) and r.R == pytest.approx(0.9, abs=1e-3)
    # the first wave against the reference on the target height (Hunt on H0 for H = 1 m, T = 8 s: 0.903 m)
    assert r.R_first == pytest.approx(0.6, abs=1e-3) and r.on_target.R_reference == pytest.approx(0.903, abs=1e-3)
    assert r.error_first_on_target == pytest.approx(0.6 / r.on_target.R_reference - 1.0, abs=2e-3)
    assert r.mean_level_toe == pytest.approx(-0.12, abs=2e-3)
    assert r.R_above_mean_level == pytest.approx(1.02, abs=3e-3)
    assert r.error_reference_above_mean_level == pytest.approx(r.R_above_mean_level / r.R_reference - 1.0)
    assert all(v.wave_height[p.name].mean_level == pytest.approx(-0.12, abs=2e-3) for p in gauges)
    assert v.wave_height["on_slope"].mean_level == pytest.approx(0.3)
    assert v.reflection.conditioning > 3.5  # the array spans 0.25 L (Mansard & Funke: L/6 - L/3)


@pytest.mark.slow
def test_still_water_gauges_read_zero_whatever_the_depth_and_dp(tmp_path):
    """0.3 m of water at dp = 0.04 m (7.5 rows, no whole number) against a 1:3.33 beach.  Zeroed
    on the water as laid, every gauge reads 0 at t = 0, but the water next to the beach moves:
    the edge has crept up the slope by over a quarter dp at 0.5 s.  Settled for 4 s first
    (numerics.settle; at h/dp 1.7 the lattice rearranges for about that long, 2 s left the edge a
    row up) and zeroed on the settled water, the wave gauges stay within 1 mm and both run-up
    gauges within 0.1 dp over the 0.5 s after it.  A wet depth below dp is warned of."""
    from tsph.case.sections import case_from_dict, ignored_fields
    from tsph.simulation import Simulation

    dp = 0.04
    raw = {"name": "still", "end_time": 0.5, "numerics": {"dp": dp},
           "physics": {"boundary": "mdbc", "wall_viscosity": False},
           "geometry": {"walls": [{"name": "bed", "points": [[0.0, 0.9], [0.0, 0.0], [1.2, 0.0]]},
                                  {"name": "beach", "points": [[1.2, 0.0], [4.2, 0.9]]}],
                        "water": [{"box": [0.0, 0.0, 2.4, 0.3], "clip": True}]},
           "output": {"interval": 0.05, "probes": [
               {"kind": "wave_gauge", "name": "g1", "x": 0.5}, {"kind": "wave_gauge", "name": "g2", "x": 0.93},
               {"kind": "runup", "name": "edge", "wall": "beach", "method": "edge", "wet_depth": 0.04},
               {"kind": "runup", "name": "top", "wall": "beach"}]},
           "render": {"enabled": False}}
    readings = {}
    for settle in (0.0, 4.0):
        sim = Simulation(case_from_dict(raw, [f"numerics.settle={settle}"]), out_dir=tmp_path / f"s{settle}", render=False)
        result = sim.run()
        readings[settle] = {p.name: p.table()[:, 1] for p in sim.probes}
        assert all(abs(r[0]) < 1e-6 for r in readings[settle].values()), readings[settle]
    assert result.settled["time_s"] == 4.0 and result.settled["steps"] > 1000 and result.simulated_time_s >= 0.5
    assert np.nanmax(readings[0.0]["edge"]) > 0.25 * dp  # unsettled: the edge creeps up the slope
    settled = readings[4.0]
    assert max(np.nanmax(np.abs(settled[g])) for g in ("g1", "g2")) <= 0.001, settled
    assert max(np.nanmax(np.abs(settled[g])) for g in ("edge", "top")) <= 0.1 * dp, settled
    shallow = case_from_dict(raw, ["output.probes.2.wet_depth=0.0025"])
    assert any("wet_depth = 0.0025 m is below dp" in line for line in ignored_fields(shallow))
    # a settled run continued from its checkpoint keeps the settled zeros: the same records
    short = tmp_path / "short"
    Simulation(case_from_dict(raw, ["numerics.settle=4", "end_time=0.25"]), out_dir=short, render=False,
               checkpoint_every=0.25).run()
    continued = Simulation.resume(short, overrides=["end_time=0.5"], render=False)
    continued.run()
    assert all(np.array_equal(p.table()[:, 1], settled[p.name]) for p in continued.probes)
    assert continued.settled is None  # settled once, before t = 0


def test_the_reference_band_takes_both_branches_near_the_breaking_switch():
    from tsph.analysis.runup import HUNT_XI0_MAX, band_error, reference_band

    breaking = reference_band(1.0, 8.0, 2.0, 0.1)  # case 2: xi0 = 1.11
    assert set(breaking["candidates"]) == {"ACES (SPM 1984)", "Hunt on H0", "Hunt on H"}
    near = reference_band(1.0, 8.0, 2.0, 0.2)  # case 3: xi0 = 2.21, 4 % below the switch
    assert abs(near["xi0"] / HUNT_XI0_MAX - 1) < 0.1 and {"Hunt on H0", "Miche on H"} <= set(near["candidates"])
    assert near["hi"] == pytest.approx(math.sqrt(math.pi / (2 * math.atan(0.2))) * 1.0)  # Miche on H, the top
    steep = reference_band(1.0, 8.0, 2.0, 1 / 3)  # case 4: xi0 = 3.69
    assert "Hunt on H0" not in steep["candidates"] and steep["lo"] < steep["hi"]
    assert band_error(0.5 * (steep["lo"] + steep["hi"]), steep) == 0.0
    assert band_error(0.9 * steep["lo"], steep) == pytest.approx(-0.1)
    assert band_error(1.2 * steep["hi"], steep) == pytest.approx(0.2)

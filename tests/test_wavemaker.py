"""Piston wave maker: dispersion, Biesel transfer function, smooth and exact paddle motion."""
import math

import numpy as np
import pytest

from tsph.analysis.benchmarks import first_peak
from tsph.case.sections import CaseError, case_from_dict, ignored_fields
from tsph.simulation import Simulation
from tsph.solitary import SolitaryWave
from tsph.sph.particles import FLUID
from tsph.studies import absorption as absorption_flume
from tsph.wavemaker import (AbsorbingMotion, RegularMotion, TabulatedMotion, biesel_height_to_stroke, gauge_motion,
                           make_motion, read_record, solitary_motion, wavenumber)


# a small flume with an absorbing paddle: 2 m of water 0.3 m deep against a wall, dp = 0.03 m
ABSORBING_FLUME = {"name": "flume", "end_time": 3.0, "numerics": {"dp": 0.03},
                   "wavemaker": {"kind": "regular", "height": 0.6, "wave_height": 0.06, "period": 2.5,
                                 "ramp_periods": 0.5},
                   "geometry": {"walls": [{"name": "tank", "points": [[-0.4, 0.0], [2.0, 0.0], [2.0, 0.6]]}],
                                "water": [{"box": [0.0, 0.0, 2.0, 0.3]}]}}


@pytest.mark.parametrize("period, depth", [(4.0, 2.0), (8.0, 2.0), (10.0, 4.0), (1.0, 5.0)])
def test_dispersion_relation(period, depth):
    omega = 2 * math.pi / period
    k = wavenumber(omega, depth)
    assert omega**2 == pytest.approx(9.81 * k * math.tanh(k * depth), rel=1e-12)


def d_over_l(d_over_l0):
    depth = 1.0
    period = math.sqrt(depth / d_over_l0 * 2 * math.pi / 9.81)
    return depth * wavenumber(2 * math.pi / period, depth) / (2 * math.pi)


def test_dispersion_limits_and_a_tabulated_value():
    assert d_over_l(0.05) == pytest.approx(0.09416, abs=2e-5)  # SPM (1984) Table C-1
    assert d_over_l(1e-4) == pytest.approx(math.sqrt(1e-4 / (2 * math.pi)), rel=1e-3)  # shallow: L = T sqrt(gd)
    assert d_over_l(2.0) == pytest.approx(2.0, rel=1e-6)  # deep: L = L0


def test_biesel_limits_and_value():
    assert biesel_height_to_stroke(1e-3) == pytest.approx(1e-3, rel=1e-3)  # shallow: H/S -> kd
    assert biesel_height_to_stroke(20.0) == pytest.approx(2.0, rel=1e-6)  # deep: H/S -> 2
    assert biesel_height_to_stroke(1.0) == pytest.approx(0.9818, abs=1e-4)
    kd = np.linspace(0.01, 5, 200)
    assert np.all(np.diff([biesel_height_to_stroke(x) for x in kd]) > 0)


def test_regular_paddle_starts_smoothly_and_reaches_its_stroke():
    m = RegularMotion(height=0.5, period=4.0, depth=2.0, ramp_periods=2.0)
    kd = m.k * 2.0
    assert m.stroke == pytest.approx(0.5 / biesel_height_to_stroke(kd))
    t = np.linspace(0.0, 20.0, 20001)
    x = np.array([m.position(s) for s in t])
    u = np.array([m.velocity(s) for s in t])
    assert x[0] == 0.0 and u[0] == 0.0
    np.testing.assert_allclose(np.gradient(x, t)[5:-5], u[5:-5], atol=1e-4 * m.stroke)  # u = dx/dt
    assert np.max(np.abs(np.diff(u))) < 1e-3  # continuous velocity (no jump at the ramp's end)
    assert np.max(np.abs(x[t > 8.0])) == pytest.approx(0.5 * m.stroke, rel=1e-4)
    assert m.position(13.0) == m.position(13.0)  # evaluated from t: no drift


def test_solitary_and_tabulated_motions():
    m = solitary_motion(height=0.2, depth=1.0, duration=10.0)
    x = m.x
    assert np.all(np.diff(x) >= -1e-12)  # the paddle only pushes
    K = math.sqrt(3 * 0.2 / 4.0)
    assert x[-1] - x[0] == pytest.approx(2 * 0.2 / (K * 1.0), rel=0.02)  # Goring's stroke 2H/(Kd)
    tab = TabulatedMotion(np.array([0.0, 1.0, 2.0]), np.array([0.0, 0.5, 0.5]))
    assert tab.position(1.0) == 0.5 and tab.velocity(0.0) == pytest.approx(0.5)  # through the samples
    for t in (0.3, 0.999999, 1.0, 1.000001, 1.7):  # the velocity is the position's derivative, continuous
        assert tab.velocity(t) == pytest.approx((tab.position(t + 1e-7) - tab.position(t - 1e-7)) / 2e-7, abs=1e-5)
    assert tab.velocity(3.0) == 0.0 and tab.position(3.0) == 0.5  # at rest after the record
    with pytest.raises(ValueError):
        TabulatedMotion(np.array([0.0, 0.0]), np.array([0.0, 1.0]))


def test_solitary_paddle_starts_at_rest_and_only_moves_forward():
    """Goring's path from the rest position: x(0) = 0, u(0) ~ 0 (the crest is far away), then
    forward only, by the stroke 2H/(Kd), never behind the rest position."""
    m = solitary_motion(height=0.3, depth=1.0, duration=12.0)
    assert m.position(0.0) == 0.0 and abs(m.velocity(0.0)) < 0.01 * math.sqrt(9.81 * 1.3) * 0.3
    assert np.all(np.diff(m.x) >= -1e-12) and m.x.min() == 0.0
    assert m.stroke_range[0] == 0.0 and m.stroke_range[1] == pytest.approx(2 * 0.3 / (math.sqrt(3 * 0.3 / 4.0) * 1.0), rel=0.02)


@pytest.mark.slow
def test_a_solitary_wave_two_depths_from_the_paddle_has_its_height_and_one_crest():
    """d = 0.2 m, H/d = 0.3, dp = d/20: the gauge two depths ahead of the paddle's rest position
    sees one crest within 3 % of H and no trough deeper than 3 % of H before it (the old path
    opened a gap at t = 0: eta = -0.24 H there, and a bore with two crests followed); the summary
    reports the gauge's height and the largest run-up on a 1:5 beach, R/H."""
    d, H = 0.2, 0.06
    raw = {"name": "solitary", "end_time": 3.5, "numerics": {"dp": d / 20},
           "wavemaker": {"kind": "solitary", "height": 2 * d, "wave_height": H},
           "geometry": {"walls": [{"name": "bed", "points": [[-0.05, 0.0], [2.0, 0.0]]},
                                  {"name": "beach", "points": [[2.0, 0.0], [4.0, 0.4]]}],
                        "water": [{"box": [0.0, 0.0, 4.0, d], "clip": True}]},
           "output": {"interval": 0.01, "probes": [{"kind": "wave_gauge", "name": "g2d", "x": 2 * d},
                                                   {"kind": "runup", "name": "runup", "wall": "beach",
                                                    "method": "edge"}]}}
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    summary = sim.run()
    assert summary.status == "ok"
    t, eta = sim.probes[0].table().T
    gauge, runup = summary.validation.wave_height["g2d"], summary.validation.runup["runup"]
    assert gauge.H_measured == pytest.approx(eta.max()) and gauge.H_target == H
    assert H < runup.R < 4 * H and runup.R_over_H == pytest.approx(runup.R / H)
    peak = int(np.argmax(eta))
    assert eta[peak] == pytest.approx(H, rel=0.03)
    assert eta[:peak].min() > -0.03 * H
    crests = np.flatnonzero((eta[1:-1] > eta[:-2]) & (eta[1:-1] >= eta[2:]) & (eta[1:-1] > 0.3 * H))
    assert len(crests) == 1, t[crests + 1]


def _solitary_record(path, height: float, depth: float, crest_time: float, duration: float, step: float = 0.05):
    """A gauge's record of a solitary wave passing it at crest_time, sampled as the laboratory's (0.05 s)."""
    wave = SolitaryWave(height, depth, crest=-crest_time * SolitaryWave(height, depth).celerity)
    t = np.arange(0.0, duration + 1e-9, step)
    np.savetxt(path, np.column_stack([t, wave.eta(0.0, t)]), delimiter=",", header="t [s],eta [m]", comments="")
    return wave


def test_a_gauge_record_drives_the_paddle_at_the_long_wave_velocity_and_then_absorbs(tmp_path):
    """u_p = eta sqrt(g / (d + eta)) at the record's samples, the path its integral; still before
    the pulse and after pulse_end; from pulse_end on the paddle answers the surface it reads, less
    its still-water reading taken before the pulse."""
    d, H = 0.2, 0.06
    wave = _solitary_record(tmp_path / "g.csv", H, d, 1.5, 6.0)
    t, eta = read_record(tmp_path / "g.csv")
    m = gauge_motion(t, eta, d, 9.81, pulse_end=4.0)
    for tt in (1.0, 1.5, 2.0):  # the face makes the wave the gauge saw x_p / c before
        e = wave.eta(0.0, tt - m.position(tt) / math.sqrt(9.81 * (d + H)))
        assert m.velocity(tt) == pytest.approx(e * math.sqrt(9.81 / (d + e)), rel=3e-3)  # the record: samples
        assert m.velocity(tt) == pytest.approx((m.position(tt + 1e-4) - m.position(tt - 1e-4)) / 2e-4, rel=1e-3)
    assert 0.0 < m.rest_until < 1.0 and m.position(0.0) == 0.0
    forward = m.base.position(4.0)
    assert 0.93 * wave.volume / d < forward < wave.volume / d  # below the volume's: sqrt(g (d + eta)) < c
    for tt in np.arange(0.005, 0.5, 0.005):  # the still level read 1 mm low: the zero
        m.absorb(tt, -0.001)
    m.absorb(3.99, 0.02)
    assert m.velocity(3.99) == pytest.approx(m.base.velocity(3.99))  # not yet absorbing
    m.absorb(5.0, 0.009)  # the wave come back: the paddle withdraws
    assert m.velocity(5.0) < 0.0 and m.base.velocity(5.0) == 0.0
    assert m.state[2] == pytest.approx(-math.sqrt(9.81 / d) * (1.0 - math.exp(-1.01 / m.smooth_time)) * 0.010)
    still = gauge_motion(t, eta, d, 9.81, pulse_end=4.0, absorption=False)
    assert not hasattr(still, "absorb") and still.position(5.0) == pytest.approx(forward)


def test_a_gauge_forced_case_checks_its_record_before_anything_runs(tmp_path):
    _solitary_record(tmp_path / "g.csv", 0.06, 0.2, 1.5, 6.0)
    base = {"name": "gauge", "end_time": 1.0, "numerics": {"dp": 0.02},
            "wavemaker": {"kind": "gauge", "csv": str(tmp_path / "g.csv")},
            "geometry": {"walls": [{"name": "bed", "points": [[-0.5, 0.0], [2.0, 0.0]]}],
                         "water": [{"box": [0.0, 0.0, 2.0, 0.2]}]}}
    for field, value, says in (("start", 7.0, "wavemaker.start = 7"), ("pulse_end", -1.0, "wavemaker.pulse_end = -1"),
                               ("offset", 0.5, "wavemaker.offset = 0.5")):
        raw = {**base, "wavemaker": {**base["wavemaker"], field: value}}
        with pytest.raises(CaseError, match=says):
            make_motion(case_from_dict(raw).wavemaker, 0.2, 9.81, 1.0)
    raw = {**base, "wavemaker": {**base["wavemaker"], "wave_height": 0.3}}
    assert any("wavemaker.wave_height" in line for line in ignored_fields(case_from_dict(raw)))
    csv_kind = {**base, "wavemaker": {**base["wavemaker"], "kind": "csv", "offset": 0.01}}
    assert any("wavemaker.offset" in line for line in ignored_fields(case_from_dict(csv_kind)))


@pytest.mark.slow
def test_a_solitary_wave_forced_from_its_record_arrives_one_metre_on_as_recorded(tmp_path):
    """The prescribed forcing of NTHMP benchmark 5 checked on its own: the record of a solitary
    wave H/d = 0.3 (d = 0.2 m, sampled every 0.05 s as the laboratory's) drives the paddle; a gauge
    1 m (5 d) into the flume reads its crest within 5 % of the record's and arriving within 0.05 s
    of the record's crest time plus 1 m / c, c = sqrt(g (d + H)); default numerics at d/20
    (7 286 particles: measured -0.8 % and -0.005 s; with eta read at the gauge's own time instead of
    where the face has moved to, -5.8 % in a 4 m flume)."""
    d, H = 0.2, 0.06
    wave = _solitary_record(tmp_path / "g.csv", H, d, 1.25, 4.0)
    raw = {"name": "gauge_forced", "end_time": 2.2, "numerics": {"dp": d / 20},
           "physics": {"boundary": "mdbc", "wall_viscosity": False},
           "wavemaker": {"kind": "gauge", "csv": str(tmp_path / "g.csv"), "height": 2 * d, "pulse_end": 3.5},
           "geometry": {"walls": [{"name": "flume", "points": [[-0.4, 0.0], [3.0, 0.0], [3.0, 0.4]]}],
                        "water": [{"box": [0.0, 0.0, 3.0, d]}]},
           "output": {"interval": 0.01, "probes": [{"kind": "wave_gauge", "name": "g1m", "x": 1.0}]}}
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    assert sim.run().status == "ok"
    t, eta = sim.probes[0].table().T
    arrival, crest = first_peak(t, eta)
    assert crest == pytest.approx(H, rel=0.05)
    assert arrival == pytest.approx(1.25 + 1.0 / wave.celerity, abs=0.05)


def _wall_flume(absorption: bool):
    """The absorber's check flume (tsph.studies.absorption: a regular wave train against a
    vertical wall 4 m from the paddle): the incident and reflected waves at its three gauges in
    windows of two periods from 3.5 s and from 9 s."""
    raw = absorption_flume.wall_flume_dict(14.0, absorption, dp=absorption_flume.DEPTH / 12)
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    assert sim.run().status == "ok"
    return [absorption_flume.incident_and_reflected(sim, a) for a in (3.5, 9.0)]


@pytest.mark.slow
def test_absorption_lets_the_wave_reflected_by_a_wall_leave_at_the_paddle():
    """The wall reflects the wave (K_r ~ 0.83 at the gauges); back at the paddle, a rigid paddle
    reflects it again and the incident wave grows (measured 0.062 -> 0.080 m, +30 %); the
    absorbing paddle lets it out and steers its wave to the target: 0.056 m in the first window,
    where the absorber has not yet acted, 0.060 m in the last (the target 0.06).  So the paddle's
    own reflection coefficient, at most |dH_I| / H_R (0.08 here, the steering included), is
    below 0.1.  Measured at d/12; the study's flume, d/15, read K_r 0.86 and 0.063 -> 0.088 m rigid."""
    early, late = _wall_flume(absorption=True)
    assert late["K_r"] > 0.7
    assert late["H_incident"] == pytest.approx(0.06, rel=0.05)
    assert abs(late["H_incident"] - early["H_incident"]) / late["H_reflected"] < 0.1
    early0, late0 = _wall_flume(absorption=False)
    assert late0["H_incident"] / early0["H_incident"] - 1 > 0.25


def test_an_absorbing_run_restored_from_its_state_continues_bitwise():
    """The absorber's correction carries from step to step, so the solver's state (and so a
    checkpoint) holds it."""
    first = Simulation(case_from_dict(ABSORBING_FLUME), threads=2, out_dir=False)
    for _ in range(400):
        first.solver.step()
    state = first.solver.state()
    assert state["absorber"][0] == first.solver.time and state["absorber"][2] != 0.0
    for _ in range(300):
        first.solver.step()
    a = first.solver.snapshot()
    again = Simulation(case_from_dict(ABSORBING_FLUME), threads=2, out_dir=False)
    again.solver.load_state(state)
    for _ in range(300):
        again.solver.step()
    b = again.solver.snapshot()
    for key in ("pos", "vel", "drho"):
        assert a[key].tobytes() == b[key].tobytes(), key


def test_the_paddle_gauge_read_from_the_grid_is_the_highest_water_in_its_window():
    """The absorber's surface gauge scans only the grid cells within the drift since the last
    build; it reads what a maximum over every fluid particle reads, for windows along the flume."""
    sim = Simulation(case_from_dict(ABSORBING_FLUME), threads=2, out_dir=False)
    s, drifted = sim.solver, 0
    for _ in range(6):
        for _ in range(37):
            s.step()
        drifted += float(s.neighbours.moved2[None]) > 0.0
        snap = s.snapshot()
        water = snap["pos"][snap["kind"] == FLUID]
        for x in np.linspace(0.05, 1.95, 9):
            inside = water[(water[:, 0] >= x - s.dp) & (water[:, 0] < x + s.dp), 1]
            assert s.highest_water(x - s.dp, x + s.dp) == inside.max()
    assert drifted >= 5  # read between builds, not only right after one


def _absorb_reflection(k_r: float, offset: float = 0.0) -> tuple[AbsorbingMotion, np.ndarray]:
    """Case 4's paddle (d = 2 m, T = 8 s, H = 1 m) fed, every 5 ms for 12 periods, the elevation
    of its target wave plus a wave of k_r times its height coming back from the second period and
    a mean level `offset` from the third (open loop: the measured surface does not answer the
    paddle).  Returns the paddle and its record: t, the correction's displacement and velocity,
    and the velocity that would absorb the returning wave exactly, -sqrt(g / d) eta_R."""
    d, period, height = 2.0, 8.0, 1.0
    paddle = AbsorbingMotion.regular(RegularMotion(height, period, d, ramp_periods=1.0), height, period, d)
    rows = []
    for t in np.arange(0.005, 12 * period, 0.005):
        back = 0.5 * k_r * height * paddle.base.ramp(t - 2 * period)[0] * math.cos(2.0 * math.pi / period * t + 1.0)
        paddle.absorb(t, paddle.eta_target(t) + back + offset * paddle.base.ramp(t - 3 * period)[0])
        rows.append((t, paddle.state[1], paddle.state[2], -paddle.gain * back))
    return paddle, np.array(rows).T


def test_the_absorbers_correction_matches_the_returning_wave():
    """Its filters (the smoothing's lag, the drift control's lead) leave the correction velocity
    within 10 % (rms) of the one that absorbs a returning wave exactly; with the drift control
    over 4 periods it was 22 % (a 13 degree lag)."""
    paddle, (t, _, u_c, exact) = _absorb_reflection(1.0)
    late = t > 8 * 8.0
    assert np.sqrt(np.mean((u_c[late] - exact[late]) ** 2) / np.mean(exact[late] ** 2)) < 0.1


def test_a_mean_level_error_does_not_walk_the_paddle_away():
    """The surface at the paddle's gauge standing 5 cm above its target's mean (wave set-up, a
    gauge reading particles) is taken off as a mean error; the paddle's drift it causes stays
    below 0.4 m, and one period's mean is back within 2 cm of 0 after 9 periods (0.30 m at most,
    0.003 m at the end; with the drift control over 4 periods it walked back 1.3 m, 0.75 of the
    limit, and was still 0.97 m back after 12 periods)."""
    _, (t, x_c, _, _) = _absorb_reflection(0.0, offset=0.05)
    period = 8.0
    means = [x_c[(t >= k * period) & (t < (k + 1) * period)].mean() for k in range(12)]
    assert max(np.abs(means)) < 0.4
    assert abs(means[-1]) < 0.02


def test_the_absorber_has_room_for_a_full_reflection_and_reports_when_it_runs_out():
    """A reflection as large as the wave itself (a steep beach's K_r ~ 1) needs a correction of
    about one half stroke; the limit leaves room for it.  One half again as large is held at the
    limit, and the report says for how long."""
    full = _absorb_reflection(1.0)[0].report()
    assert 0.7 < full["largest_correction_m"] / full["correction_limit_m"] < 1.0
    assert full["time_at_limit_s"] == 0.0
    over = _absorb_reflection(1.6)[0]
    report = over.report()
    assert report["time_at_limit_s"] > 5.0
    assert report["largest_correction_m"] <= report["correction_limit_m"] * 1.01
    assert abs(over.position(80.0) - over.base.position(80.0)) <= report["correction_limit_m"] * 1.01


@pytest.mark.parametrize("rows", [11, 16, 22])
def test_the_paddle_and_the_water_stand_dp_apart_whatever_dp(rows):
    """Composite beach C's record starts the face at x = -0.2027 m: laid on the line between two
    lattice columns nearest it, its first column and the water's stand dp/2 either side of it."""
    from tsph.case.sections import load_case
    from tsph.layout.geometry import build_particles, piston_particles

    case = load_case("composite_beach_C_flume", [f"numerics.dp={0.218 / rows}"])
    dp, face = case.numerics.dp, case.paddle_face
    assert abs(face - (-0.2027)) <= 0.5 * dp + 1e-4
    paddle = piston_particles(case)
    p = build_particles(case)
    water = p.pos[p.kind == FLUID]
    assert np.unique(np.round(paddle[:, 0], 9)).size == case.wavemaker.layers
    assert paddle[:, 0].max() == pytest.approx(face - 0.5 * dp)
    assert water[water[:, 1] < 0.1, 0].min() == pytest.approx(face + 0.5 * dp)

"""The laboratory benchmarks: the metrics on records with a known answer, the composite-beach
comparison on the laboratory clock, the paddle record read as the case asks, and `tsph validate`
end to end at --quick."""
import json
import math

import numpy as np
import pytest

from tsph.analysis import benchmarks as bm
from tsph.case.sections import CaseError, load_case
from tsph.layout.geometry import build_particles
from tsph.sph.particles import FLUID, PISTON
from tsph.wavemaker import motion_for


def _solitary(t, t0, height, width=0.3):
    return height / np.cosh((t - t0) / width) ** 2


def test_a_shifted_and_scaled_copy_of_a_measurement_gives_back_the_shift_and_the_scale():
    t, eta = bm.composite_gauges("B")["G7"]
    step = t[1] - t[0]
    shift, scale = 6 * step, 1.2  # whole samples: the copy's samples are the record's, moved
    got = bm.compare_record(t + shift, scale * eta, t, eta)
    assert got["arrival_error_s"] == pytest.approx(shift, abs=1e-9)
    assert got["peak_error"] == pytest.approx(scale - 1.0, abs=1e-9)
    assert got["nrmse"] > 0.05  # the copy differs from the record


def test_first_peak_between_samples_and_before_a_higher_reflection():
    t = np.arange(0.0, 10.0, 0.05)
    eta = _solitary(t, 2.123, 0.05) + _solitary(t, 7.0, 0.08)  # the reflection comes back higher
    when, height = bm.first_peak(t, eta)
    assert when == pytest.approx(2.123, abs=0.005) and height == pytest.approx(0.05, rel=0.01)
    assert math.isnan(bm.first_peak(t, -eta)[0])  # no positive excursion: no peak


def test_normalised_rms_of_an_offset_is_the_offset_over_the_range():
    t = np.arange(0.0, 10.0, 0.05)
    eta = _solitary(t, 4.0, 0.1)
    assert bm.normalised_rms(t, eta, t, eta) == pytest.approx(0.0, abs=1e-12)
    span = eta.max() - eta.min()
    assert bm.normalised_rms(t, eta + 0.01, t, eta) == pytest.approx(0.01 / span, rel=1e-9)
    assert math.isnan(bm.normalised_rms(t + 100.0, eta, t, eta))  # no shared time


def test_synolakis_law_and_the_measured_runup():
    assert bm.synolakis_law(0.0185) == pytest.approx(0.0861, abs=5e-5)
    assert 0.5 * bm.synolakis_law(0.0185) < bm.synolakis_measured(0.0185) < 1.5 * bm.synolakis_law(0.0185)


def _fake_composite_run(folder, which, start, runup, kind="csv", still_until=0.0):
    """A run folder whose gauges read exactly the measurements (on the run's own clock, t - start,
    plus a still-water offset the comparison must take off; still water before `still_until` on
    the laboratory clock) and whose wall run-up is `runup`."""
    folder.mkdir()
    (folder / "case.json").write_text(json.dumps({"name": f"composite_beach_{which}", "numerics": {"dp": 0.01},
                                                  "wavemaker": {"kind": kind, "start": start}, "end_time": 18.0,
                                                  "validation": {"reference": f"composite_beach_bp5_{which}"}}))
    measured = bm.composite_gauges(which)
    for name in bm.COMPOSITE_GAUGES:
        t_lab, eta = measured[name]
        t_run = np.concatenate([[0.0], t_lab - start])  # one sample at rest, before the paddle moves
        eta_run = np.concatenate([[0.0], np.where(t_lab < still_until, 0.0, eta)]) + 0.003
        rows = "\n".join(f"{a:.6f},{b:.7f}" for a, b in zip(t_run, eta_run))
        (folder / f"{name}.csv").write_text(f"# wave_gauge {name!r}\nt [s],eta [m]\n{rows}\n")
    (folder / "runup.csv").write_text(f"# runup\nt [s],runup [m]\n0,0\n15,{runup}\n16,nan\n")
    return folder


@pytest.mark.parametrize("kind, start", [("csv", 260.0), ("gauge", 265.5)])
def test_composite_beach_compares_on_the_laboratory_clock(tmp_path, kind, start):
    """From the paddle or forced at G4: the gauges zeroed before the forcing leaves rest (the
    paddle's record moves at 260.45 s, B's G4 rises at 269.1 s), then compared unshifted."""
    r = bm.composite_beach(_fake_composite_run(tmp_path / "run", "B", start, 1.05 * bm.COMPOSITE_RUNUP["B"], kind, 269.2))
    assert r["which"] == "B" and r["forcing"] == kind
    assert r["runup_error"] == pytest.approx(0.05, abs=1e-6) and r["runup_time_s"] == pytest.approx(start + 15.0)
    assert r["paddle_moves_s"] == pytest.approx(260.45 if kind == "csv" else 269.1, abs=0.06)
    for name, g in r["gauges"].items():
        assert g["zero_m"] == pytest.approx(0.003, abs=1e-9), name
        assert g["arrival_error_s"] == pytest.approx(0.0, abs=1e-6) and g["nrmse"] < 0.01, name  # the still part only
    assert r["targets"]["all"]
    assert r["gauges"]["G10"]["clipped_m"] == bm.COMPOSITE_CLIPPED[("B", "G10")]  # B's G10: the gauge's range
    assert r["targets"]["peak_heights"] == "5/5" and r["targets"]["arrivals"] == "6/6"


def test_the_composite_beach_is_forced_at_gauge_4_by_its_record_less_its_offset():
    """NTHMP benchmark 5 as prescribed: the domain from G4, the paddle's face there, still until
    C's pulse (after the 1.524 mm offset is taken off, the record reads 0), then pushing at the
    long-wave velocity of the record; the water starts at the face and ends at the wall."""
    case = load_case("composite_beach_C", ["numerics.dp=0.04"])
    assert case.wavemaker.kind == "gauge" and abs(case.paddle_face - 14.40) <= 0.02
    motion = motion_for(case)
    assert motion.position(1.0) == 0.0 and 2.5 < motion.rest_until < 3.0  # G4 still to 268.3 s
    t, eta = bm.composite_gauges("C")["G4"]
    h = eta.max() - 0.001524
    fastest = max(motion.velocity(tt) for tt in np.arange(2.5, 5.0, 0.01))
    assert fastest == pytest.approx(h * math.sqrt(9.81 / (0.218 + h)), rel=0.01)
    p = build_particles(case, motion.stroke_range)
    fluid = p.pos[p.kind == FLUID]
    assert case.paddle_face < fluid[:, 0].min() < case.paddle_face + case.numerics.dp and fluid[:, 0].max() < 23.23


def test_the_composite_beach_paddle_starts_where_the_record_has_it():
    case = load_case("composite_beach_C_flume", ["numerics.dp=0.04"])
    names, data = bm.read_table(bm.data_text("composite_beach_bp5", "paddle_abc.csv"))
    t, x = data[:, 0], data[:, names.index("case_C")]
    start = case.wavemaker.start
    dp = case.numerics.dp  # on the line between two lattice columns nearest the record's position
    assert abs(case.paddle_face - np.interp(start, t, x)) <= 0.5 * dp and case.paddle_face / dp == pytest.approx(round(case.paddle_face / dp))
    motion = motion_for(case)
    assert motion.position(0.0) == 0.0
    assert motion.position(1.2) == pytest.approx(np.interp(start + 1.2, t, x) - np.interp(start, t, x))
    p = build_particles(case, motion.stroke_range)
    paddle, fluid = p.pos[p.kind == PISTON], p.pos[p.kind == FLUID]
    assert paddle[:, 0].max() < case.paddle_face < fluid[:, 0].min() < case.paddle_face + case.numerics.dp
    assert fluid[:, 0].max() < 23.23  # none behind the wall


def test_a_paddle_record_column_that_is_not_there_is_one_line():
    case = load_case("composite_beach_B_flume", ["wavemaker.column=case_D"])
    with pytest.raises(CaseError, match=r"wavemaker.csv = .*no column 'case_D' \(columns: t, case_A, case_B, case_C\)"):
        motion_for(case)
    with pytest.raises(CaseError, match=r"wavemaker.start = 300: must be before the record's last sample"):
        motion_for(load_case("composite_beach_B_flume", ["wavemaker.start=300"]))


def test_validate_quick_writes_the_report_and_the_dam_break_front_is_near_the_data(tmp_path):
    from tsph.studies.validate import run_validation

    folder = run_validation(["dambreak"], quick=True, out=tmp_path / "v", workers=1, threads=1)
    for name in ("report.md", "report.json", "report.csv"):
        assert (folder / name).is_file()
    result = json.loads((folder / "report.json").read_text())["results"][0]
    assert result["front_points"] >= 5
    assert result["front_rms_a"] < 0.3  # column widths, at a/20 over 0.4 s (the default a/60 reads ~0.07)
    assert "surge front RMS" in (folder / "report.md").read_text()
    assert not (folder / ".partial").exists()  # the staging folder goes once the runs have left it
    import csv

    row = next(csv.DictReader(open(folder / "report.csv")))
    assert row["measured"] == "" and float(row["error"]) == pytest.approx(result["front_rms_a"], rel=1e-4)  # a distance
    again = run_validation([], reuse=[folder / "dambreak"], out=tmp_path / "again")  # compared, not run again
    assert json.loads((again / "report.json").read_text())["results"][0]["front_rms_a"] == result["front_rms_a"]


def test_validate_refuses_an_unknown_benchmark_before_writing(tmp_path):
    from tsph.studies.validate import run_validation

    with pytest.raises(CaseError, match="benchmark 'nope': no such benchmark"):
        run_validation(["nope"], out=tmp_path / "v")
    assert not (tmp_path / "v").exists()


def test_synolakis_profiles_are_read_on_the_profiles_clock(tmp_path):
    """Gauges that read the measured profiles exactly at t0 + (t/T) T (and something else at
    every other time) compare with an RMS of zero: the clock is the paddle's (solitary_clock)."""
    depth, height, g = 0.30, 0.00555, 9.81
    period, t0 = math.sqrt(depth / g), bm.solitary_clock(height, depth, bm.SYNOLAKIS_CREST, 0.0, g)
    names, data = bm.read_table(bm.data_text("synolakis_1987", "profiles_Hd0.0185.csv"))
    times = np.unique(data[:, 0])
    for k in range(21):
        t = np.sort(np.concatenate([t0 + times * period, t0 + times * period + 0.05]))
        eta = []
        for tt in t:
            hit = np.isclose(tt, t0 + times * period)
            if hit.any():
                prof = data[data[:, 0] == times[hit][0]]
                order = np.argsort(prof[:, 1])
                eta.append(depth * np.interp(k, prof[order, 1], prof[order, 2]))
            else:
                eta.append(1.0)
        rows = "\n".join(f"{a:.9f},{b:.9f}" for a, b in zip(t, eta))
        (tmp_path / f"p{k:02d}.csv").write_text(f"# wave_gauge\nt [s],eta [m]\n{rows}\n")
    profiles = bm.synolakis_profiles(tmp_path, depth, height, t0, g)
    assert [p["t_over_T"] for p in profiles] == list(times)
    assert max(p["rms_over_H"] for p in profiles) < 1e-6


def test_a_run_that_ends_before_the_wave_has_no_first_peak_to_compare():
    t, eta = bm.composite_gauges("A")["G10"]  # the wave reaches G10 at about 280 s
    early = t < 276.0
    got = bm.compare_record(t[early], eta[early], t, eta)
    assert math.isnan(got["measured_peak_m"]) and math.isnan(got["peak_error"])


def test_synolakis_starts_from_the_benchmarks_initial_wave_on_the_profiles_clock():
    """NTHMP benchmark 4 as prescribed: the solitary wave laid at t = 0 with its crest L before the
    toe, where the toe sees 5 % of the crest; the profiles' t = 0 is then the run's, and a crest
    laid further back reaches that place (x/c) later."""
    case = load_case("synolakis_solitary", ["numerics.dp=0.03"])
    assert case.wavemaker.kind == "none" and case.initial_wave.kind == "solitary"
    from tsph.solitary import SolitaryWave

    wave = SolitaryWave(case.initial_wave.height, case.initial_wave.depth, crest=case.initial_wave.crest)
    assert wave.eta(6.148) / wave.height == pytest.approx(0.05, rel=0.05)  # the SGN wave: 5.2 %
    raw = json.loads(json.dumps({"initial_wave": {"kind": "solitary", "height": 0.00555, "crest": 0.6, "depth": 0.3},
                                 "physics": {"gravity": 9.81}}))
    assert bm.synolakis_wave(raw)[2] == 0.0 and bm.synolakis_wave(raw)[3] == "initial wave"
    raw["initial_wave"]["crest"] = 0.3
    assert bm.synolakis_wave(raw)[2] == pytest.approx(0.3 / math.sqrt(9.81 * 0.30555))


def test_a_composite_run_is_read_as_the_benchmark_its_forcing_makes_it(tmp_path):
    """A gauge-forced run is the prescribed benchmark, a run from the paddle its _flume variant,
    whichever name the run's case had (the runs from the paddle made before the rename)."""
    from tsph.studies.validate import benchmark_of

    for name, kind, benchmark in (("composite_beach_C", "gauge", "composite_beach_C"),
                                  ("composite_beach_C", "csv", "composite_beach_C_flume"),
                                  ("composite_beach_B_flume", "csv", "composite_beach_B_flume")):
        folder = tmp_path / f"{name}_{kind}"
        folder.mkdir()
        (folder / "case.json").write_text(json.dumps({"name": name, "wavemaker": {"kind": kind}}))
        assert benchmark_of(folder) == benchmark

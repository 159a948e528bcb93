"""Case files: loading, overrides, and one clear line for every kind of bad input."""
import math

import pytest

from tsph.case.sections import CaseError, bundled_cases, case_from_dict, load_case
from tsph.layout.geometry import build_particles, check_capacity, memory_bytes
from tsph.sph.particles import list_capacity

from conftest import tank_case


def error_of(raw, overrides=()):
    with pytest.raises(CaseError) as info:
        case = case_from_dict(raw, overrides)
        build_particles(case)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_bundled_dambreak_loads_with_paper_defaults():
    case = load_case("dambreak")
    assert "dambreak" in bundled_cases()
    assert case.physics.gamma == 7.0 and case.numerics.cfl == 0.2 and case.numerics.integrator == "verlet"
    assert case.physics.alpha == 0.1  # the dam break's choice; the schema default is the paper's 0.01
    assert case_from_dict(tank_case()).physics.alpha == 0.01
    assert case.c0 == pytest.approx(10 * math.sqrt(9.81 * 0.292))
    assert case.h == pytest.approx(1.7 * case.numerics.dp)


def test_overrides_reach_every_field_and_are_typed():
    case = load_case("dambreak", ["numerics.dp=0.005", "physics.density_diffusion=false",
                                  "numerics.integrator=symplectic", "geometry.water.0.box=[0, 0, 0.1, 0.2]"])
    assert case.numerics.dp == 0.005
    assert case.physics.density_diffusion is False
    assert case.numerics.integrator == "symplectic"
    assert case.geometry.water[0].box == (0.0, 0.0, 0.1, 0.2)


@pytest.mark.parametrize("overrides, expected", [
    (["numerics.dp=-0.01"], "numerics.dp = -0.01: must be in [1e-05, 10]"),
    (["numerics.cfl=0"], "numerics.cfl = 0: must be in (0, 1]"),
    (["physics.alpha=5"], "physics.alpha = 5: must be in [0, 2]"),
    (["numerics.dp=fine"], "numerics.dp = 'fine': must be a number"),
    (["numerics.verlet_euler_every=2.5"], "numerics.verlet_euler_every = 2.5: must be an integer"),
    (["physics.density_diffusion=1"], "physics.density_diffusion = 1: must be true or false"),
    (["numerics.integrator=rk4"], "numerics.integrator = 'rk4': must be one of 'verlet', 'symplectic'"),
    (["numerics.precision=f16"], "numerics.precision = 'f16': must be one of 'f32', 'f64'"),
    (["physics.viscosity=0.1"], "physics.viscosity: unknown key"),
    (["end_time=nan"], "end_time = nan: must be in (0, 100000]"),
    (["output.interval=5"], "output.interval = 5: must be <= end_time"),
    (["physics.boundary=mdbc", "physics.wall_relaxation=100"],
     "physics.wall_relaxation = 100: only with physics.boundary = 'dbc' (here 'mdbc')"),
    (["geometry.walls.3.points=[]"], "--set geometry.walls.3.points: geometry.walls.3 does not exist"),
    (["numerics"], "--set 'numerics': expected KEY=VALUE"),
    (["geometry.water.0.box=[0.5, 0, 0.9, 0.2]"], "geometry.water[0].box = [0.5, 0.0, 0.9, 0.2]: water lies outside the tank"),
    (["geometry.water.0.box=[0.2, 0, 0.1, 0.2]"], "needs x1 > x0 and y1 > y0"),
    (["geometry.walls.0.points=[[0, 1]]"], "geometry.walls[0].points: needs at least two points"),
    (["numerics.dp=0.00002"], "more than this machine can hold"),
])
def test_bad_input_gives_one_line_naming_the_field(overrides, expected):
    assert expected in error_of(tank_case(), overrides)


def test_missing_required_and_wrong_table():
    raw = tank_case()
    del raw["numerics"]["dp"]
    assert "numerics.dp: required field is missing" in error_of(raw)
    raw = tank_case()
    raw["physics"] = 3
    assert error_of(raw) == "physics: must be a table"


def test_capacity_limit_names_dp_and_the_limit():
    case = case_from_dict(tank_case(dp=0.001))
    n = check_capacity(case, limit_bytes=1 << 40)
    assert n > 80000
    per = memory_bytes(case) / n
    with pytest.raises(CaseError, match=r"numerics.dp = 0.001: .*\(at most ~2,621 particles\)"):
        check_capacity(case, limit_bytes=int(2621.5 * per))


def test_memory_estimate_holds_the_neighbour_lists():
    """A list row per particle (`list_capacity` i32: 96 at h/dp = 1.7, skin 0.2 h), and on mDBC
    walls one more per wall particle: the estimate grows by those bytes over the state's, for the
    particles the geometry actually lays (within the estimate's 10 %)."""
    raw = tank_case(dp=0.01)
    rows = case_from_dict(dict(raw, numerics=dict(raw["numerics"], neighbour_list=False)))
    listed = case_from_dict(raw)
    mdbc = case_from_dict(dict(raw, physics=dict(raw.get("physics", {}), boundary="mdbc")))
    laid = build_particles(mdbc)
    row = list_capacity(2.2 * listed.h, listed.numerics.dp) * 4
    assert row == 96 * 4
    assert memory_bytes(listed) - memory_bytes(rows) == pytest.approx(laid.n * row, rel=0.1)
    assert memory_bytes(mdbc) - memory_bytes(listed) == pytest.approx(laid.n_boundary * row, rel=0.1)


def test_unknown_case_and_bad_toml(tmp_path):
    with pytest.raises(CaseError, match="no such file or bundled case"):
        load_case("no_such_case")
    bad = tmp_path / "bad.toml"
    bad.write_text("end_time = = 1\n")
    with pytest.raises(CaseError, match="bad.toml: not valid TOML"):
        load_case(bad)


def test_a_field_the_mode_does_not_read_is_named():
    from tsph.case.sections import ignored_fields

    assert ignored_fields(load_case("runup_case2")) == []
    lines = ignored_fields(load_case("runup_case2", ["wavemaker.kind=solitary", "wavemaker.wave_height=0.3"]))
    assert lines == ["wavemaker.period = 8.0 is not used with wavemaker.kind = 'solitary'",
                     "wavemaker.ramp_periods = 1.0 is not used with wavemaker.kind = 'solitary'"]
    assert ignored_fields(load_case("dambreak", ["friction.f=0.1"])) == [
        "friction.f = 0.1 is not used with friction.method = 'none' (no bed friction)"]
    assert ignored_fields(load_case("dambreak", ["friction.method=column"])) == [
        "friction.method = 'column' with friction.f = 0 is no bed friction"]


def test_a_folder_named_like_a_bundled_case_does_not_hide_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dambreak").mkdir()
    assert load_case("dambreak").name == "dambreak"


def test_a_bad_line_of_a_paddle_record_is_named_by_its_line(tmp_path):
    from tsph.wavemaker import read_record

    path = tmp_path / "paddle.csv"
    path.write_text("# a record\nt [s],x [m]\n0,0\n1,x\n")
    with pytest.raises(ValueError, match=r"line 4: '1,x' is not a row of numbers"):
        read_record(path)


def test_a_case_file_extends_a_base_and_its_own_tables_win(tmp_path):
    """`extends`: the bundled base by name or a file beside the case; tables merged key by key,
    arrays replaced whole; a missing base or a loop is one line naming `extends`."""
    from tsph.case.sections import merged

    assert merged({"a": {"x": 1, "y": 2}, "l": [1, 2]}, {"a": {"y": 3}, "l": [9]}) == {"a": {"x": 1, "y": 3}, "l": [9]}
    own = tmp_path / "flume.toml"
    own.write_text('''extends = "runup_flume"
name = "my_flume"
end_time = 5.0
[numerics]
dp = 0.1
[wavemaker]
height = 2
wave_height = 0.2
period = 3
[[geometry.walls]]
name = "bed"
points = [[-1.0, 0.0], [6, 0.0], [6, 2.0]]
[[geometry.water]]
box = [0.0, 0.0, 6, 1]
''')
    case = load_case(own)
    assert case.physics.boundary == "mdbc" and case.numerics.cfl == 0.2 and case.numerics.dp == 0.1  # base, own
    assert case.output.interval == 0.05 and case.output.probes == () and case.name == "my_flume"
    local = tmp_path / "local_base.toml"
    local.write_text('extends = "runup_flume"\n[numerics]\ncfl = 0.1\n')
    own.write_text(own.read_text().replace('extends = "runup_flume"', 'extends = "local_base.toml"'))
    assert load_case(own).numerics.cfl == 0.1 and load_case(own).physics.boundary == "mdbc"  # two deep
    for bad, says in (('"nowhere.toml"', "neither a bundled base"), ("3", "must name a TOML file")):
        own.write_text(own.read_text().replace('extends = "local_base.toml"', f"extends = {bad}"))
        with pytest.raises(CaseError, match=says):
            load_case(own)
        own.write_text(own.read_text().replace(f"extends = {bad}", 'extends = "local_base.toml"'))
    local.write_text('extends = "flume.toml"\n')  # a loop
    with pytest.raises(CaseError, match="at most 4 deep"):
        load_case(own)


def test_a_resolution_that_cannot_tell_the_wave_is_warned_of_with_the_dp_that_would():
    """H/dp under TRUSTED_PER_HEIGHT and an edge gauge's wet_depth under dp each give a line that
    names the dp that would do; the bundled case at its own dp gives none."""
    from tsph.case.sections import resolution_warnings

    assert resolution_warnings(load_case("runup_case2")) == []
    lines = resolution_warnings(load_case("runup_case2", ["numerics.dp=0.25"]))
    assert any("wave_height / numerics.dp = 4" in ln and "numerics.dp <= 0.2 m" in ln for ln in lines), lines
    assert any("wet_depth = 0.05 m is below dp" in ln and "numerics.dp <= 0.05 m" in ln for ln in lines), lines

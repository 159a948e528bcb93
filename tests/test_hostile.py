"""Hostile input: every kind of bad case, file or folder gives one clear line (exit 2) before any
heavy work, and a fuzzed case loader never raises anything but CaseError."""
import dataclasses
import os
import shutil
import subprocess
import sys
import typing
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import tsph
from conftest import tank_case
from tsph.case.sections import Case, CaseError, case_from_dict, load_case
from tsph.cli import main
from tsph.layout.geometry import build_particles
from tsph.wavemaker import motion_for

TANK = ("name = 'x'\nend_time = 0.1\n[numerics]\ndp = 0.02\n[[geometry.walls]]\n"
        "points = [[0, 1], [0, 0], [1, 0], [1, 1]]\n")


def _file(tmp_path, name, text):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(path)


@pytest.mark.parametrize("name, text, expected", [
    ("broken.toml", "name = 'x'\nend_time = [1\n", "broken.toml: not valid TOML"),
    ("binary.toml", b"\xff\xfe\x00bad", "binary.toml: not a text (UTF-8) file"),
    ("type.toml", TANK.replace("dp = 0.02", "dp = 'fine'"), "numerics.dp = 'fine': must be a number"),
    ("nan.toml", TANK.replace("end_time = 0.1", "end_time = nan"), "end_time = nan: must be in (0, 100000]"),
    ("inf.toml", TANK.replace("dp = 0.02", "dp = inf"), "numerics.dp = inf: must be in [1e-05, 10]"),
    ("negative.toml", TANK.replace("dp = 0.02", "dp = -0.02"), "numerics.dp = -0.02: must be in [1e-05, 10]"),
    ("huge.toml", TANK + "[[geometry.water]]\nbox = [0, 0, 1, 0.5]\n[physics]\ngamma = 1e9\n",
     "physics.gamma = 1000000000.0: must be in [1, 10]"),
    ("nowater.toml", TANK, "geometry.water: a case needs at least one water block"),
    ("overlap.toml", TANK + "[[geometry.water]]\nbox = [-0.5, 0, 0.5, 0.5]\n", "water lies outside the tank"),
    ("flat.toml", TANK + "[[geometry.water]]\nbox = [0, 0.5, 1, 0.5]\n", "needs x1 > x0 and y1 > y0"),
    ("unknown.toml", TANK + "[numerics2]\n", "numerics2: unknown key"),
    ("nocsv.toml", TANK + "[[geometry.water]]\nbox = [0.2, 0, 1, 0.5]\n[wavemaker]\nkind = 'csv'\nx0 = 0.1\ncsv = 'gone.csv'\n",
     "wavemaker.csv = "),
])
def test_bad_case_files_give_one_line(tmp_path, capsys, name, text, expected):
    assert main(["run", _file(tmp_path, name, text), "--quiet", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err and expected in err, err
    assert not (tmp_path / "out").exists()  # rejected before the output folder was made


def test_a_broken_motion_file_is_named(tmp_path):
    _file(tmp_path, "motion.csv", "t,x\n0,0\n1,abc\n")
    path = _file(tmp_path, "m.toml", TANK + "[[geometry.water]]\nbox = [0.2, 0, 1, 0.5]\n"
                 "[wavemaker]\nkind = 'csv'\nx0 = 0.1\ncsv = 'motion.csv'\n")
    with pytest.raises(CaseError, match=r"wavemaker.csv = .*motion.csv.*not a 't, x' time series"):
        case = load_case(path)
        motion_for(case)


@pytest.mark.parametrize("overrides, expected", [
    (["wavemaker.wave_height=3"], "Miche's breaking limit"),
    (["wavemaker.wave_height=0.55", "wavemaker.period=12"], "the paddle's back stroke reaches"),
    (["geometry.water.0.box=[0, 0, 0.3, 2]", "wavemaker.wave_height=0.5"], "the paddle's forward stroke reaches"),
])
def test_a_paddle_stroke_that_does_not_fit_the_flume_is_refused(overrides, expected, capsys):
    assert main(["run", "runup_case1", "--quiet", "--no-render", "--set", "end_time=0.1"]
                + [f"--set={o}" for o in overrides]) == 2
    assert expected in capsys.readouterr().err


def test_an_output_folder_that_cannot_be_written(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["run", "--quiet", "--set", "end_time=0.01", "--out", str(blocker / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"tsph: error: output folder {blocker / 'run'}: cannot be written") and "\n" not in err


def test_a_probe_that_names_no_wall_is_refused_before_any_folder_or_taichi(tmp_path, capsys):
    import taichi as ti

    ti.reset()  # no runtime from an earlier test
    out = tmp_path / "run"
    assert main(["run", "runup_case1", "--quiet", "--no-render", "--set", "output.probes.3.wall=nowhere",
                 "--out", str(out)]) == 2
    assert "runup probe 'runup': wall = 'nowhere' is not a wall" in capsys.readouterr().err
    assert not out.exists() and not ti.lang.impl.get_runtime().prog  # no folder, no Taichi runtime


# ----------------------------------------------------------------------------- fuzzing
def _field_paths(cls, prefix="") -> list[tuple[str, typing.Any]]:
    """Every dotted path of the case schema with its type (lists of tables: their first item)."""
    out = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp, path = hints[f.name], f"{prefix}{f.name}"
        out.append((path, tp))
        inner = [a for a in typing.get_args(tp) if a is not type(None) and a is not Ellipsis]
        if dataclasses.is_dataclass(tp):
            out += _field_paths(tp, path + ".")
        elif typing.get_origin(tp) is tuple and inner and dataclasses.is_dataclass(inner[0]):
            out += _field_paths(inner[0], path + ".0.")
    return out


PATHS = [p for p, _ in _field_paths(Case)]
VALUES = st.recursive(
    st.one_of(st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
              st.text(max_size=6), st.sampled_from(["verlet", "smoothed", "regular", "csv", "none", "f64"])),
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.sampled_from(["a", "kind", "x"]), inner, max_size=2)),
    max_leaves=8)


def _set(raw: dict, path: str, value) -> None:
    parts = path.split(".")
    node = raw
    for key in parts[:-1]:
        if key.isdigit():
            key = int(key)
            if not isinstance(node, list) or len(node) <= key:
                return
            node = node[key]
        else:
            if not isinstance(node, dict):
                return
            node = node.setdefault(key, {})
    if isinstance(node, dict):
        node[parts[-1]] = value


def _load_and_build(raw: dict) -> None:
    """The loader and everything before the solver: only CaseError may come out."""
    try:
        case = case_from_dict(raw)
        motion = motion_for(case)
        if case.numerics.dp >= 0.004:  # keeps each example small; capacity is checked first anyway
            build_particles(case, motion.stroke_range if motion else (0.0, 0.0))
    except CaseError as err:
        assert str(err) and "\n" not in str(err)


@settings(max_examples=300, deadline=None, derandomize=True,  # CI: the same examples each run
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(PATHS), VALUES), min_size=1, max_size=3))
@example([("physics.gravity", 0)])  # found by this test: the dispersion relation divided by g = 0
@example([("physics.gravity", 1e-300)])
def test_fuzzed_case_fields_never_crash_the_loader(mutations):
    raw = tank_case(dp=0.02, end_time=0.1)
    raw["wavemaker"] = {"kind": "regular", "x0": 0.05, "height": 0.3, "wave_height": 0.02, "period": 1.0}
    raw["geometry"]["water"][0]["box"] = [0.1, 0.0, 0.4, 0.2]
    raw["output"]["probes"] = [{"kind": "runup", "wall": "tank"}]
    for path, value in mutations:
        _set(raw, path, value)
    _load_and_build(raw)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(max_size=200))
def test_fuzzed_toml_text_never_crashes_the_loader(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "case.toml"
    path.write_text(text)
    try:
        load_case(path)
    except CaseError as err:
        assert str(err) and "\n" not in str(err)


# ----------------------------------------------------------------------------- runs are never lost
def test_out_onto_a_finished_run_is_refused_unless_overwrite_which_clears_it(tmp_path, capsys):
    out = tmp_path / "run"
    small = ["--quiet", "--no-render", "--threads", "2", "--set", "end_time=0.02", "--set", "numerics.dp=0.0146",
             "--set", "output.snapshot_interval=0.01", "--out", str(out)]
    assert main(["run", "dambreak", *small]) == 0
    first = (out / "summary.json").read_text()
    (out / "snapshots" / "old.npz").write_text("")  # a file the new run would not write
    capsys.readouterr()
    assert main(["run", "dambreak", *small]) == 2
    err = capsys.readouterr().err.strip()
    assert "the folder is not empty" in err and "--overwrite" in err and "\n" not in err
    assert (out / "summary.json").read_text() == first and (out / "snapshots" / "old.npz").exists()
    assert main(["run", "dambreak", *small, "--overwrite"]) == 0
    assert not (out / "snapshots" / "old.npz").exists() and (out / "summary.json").is_file()
    # a folder that is not a run's is never cleared
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    assert main(["run", "dambreak", *small[:-1], str(other), "--overwrite"]) == 2
    assert "not a tsph run folder" in capsys.readouterr().err and (other / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("args", [["--threads", "0"],
                                  pytest.param(["--arch", "cuda"], marks=pytest.mark.skipif(
                                      shutil.which("nvidia-smi") is not None, reason="this machine has CUDA"))])
def test_argument_errors_leave_no_folder(args, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "dambreak", "--quiet", "--no-render", "--set", "end_time=0.01", *args]) == 2
    assert capsys.readouterr().err.startswith("tsph: error:")
    assert not (tmp_path / "renders").exists()


def test_a_closed_pipe_ends_the_listing_quietly():
    """`tsph cases | head -1`: the reader has gone, so the listing stops, without a traceback."""
    read, write = os.pipe()
    os.close(read)  # gone before the first line
    proc = subprocess.run([sys.executable, "-m", "tsph.cli", "cases"], stdout=write, stderr=subprocess.PIPE,
                          text=True, timeout=120)
    os.close(write)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr


def test_the_bundled_cases_are_package_data():
    """An installed wheel carries the cases: they live inside the package and pyproject.toml
    declares them (and the reference data) as package data."""
    import tomllib

    from tsph.case.sections import CASES_DIR, bundled_cases

    package = Path(tsph.__file__).resolve().parent
    assert CASES_DIR.parent == package and len(bundled_cases()) == 17
    globs = tomllib.loads((package.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["tsph"]
    shipped = {p for g in globs for p in package.glob(g)}
    assert set(bundled_cases().values()) <= shipped
    assert set((package / "data").rglob("*.csv")) <= shipped  # the benchmarks' data in their folders too
    assert set((package / "cases" / "base").glob("*.toml")) <= shipped  # the bases the cases extend

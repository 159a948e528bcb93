"""The off-screen renderer: pixels of a synthetic particle set, the colour bar, a real run's MP4,
poster and plots, and the stacked comparison view (all on arch=cpu, no Vulkan, no display)."""
import json

import imageio.v2 as imageio
import numpy as np
import pytest
import taichi as ti

from tsph.arch import init_taichi
from tsph.case.sections import load_case
from tsph.cli import main
from tsph.sph.particles import FLUID, PISTON, WALL
from tsph.output.drawing import compose, layout, legend
from tsph.output.render import PADDLE_GREY, WALL_GREY, Raster, colormap
from tsph.output.plots import plot_run
from tsph.simulation import Simulation

SMALL = ["numerics.dp=0.0073", "end_time=0.05", "output.interval=0.01", "render.interval=0.01",
         "output.probes.2.time=0.03", "output.probes.2.x=0.1"]  # a velocity profile inside the short run


class _Particles:
    """Just the fields a Raster reads (a solver's `fields`)."""

    def __init__(self, pos, vel, kind):
        self.n = len(kind)
        self.pos, self.vel = ti.Vector.field(2, float, self.n), ti.Vector.field(2, float, self.n)
        self.kind = ti.field(ti.i32, self.n)
        self.pos.from_numpy(np.asarray(pos, np.float32))
        self.vel.from_numpy(np.asarray(vel, np.float32))
        self.kind.from_numpy(np.asarray(kind, np.int32))


def luminance(rgb):
    return rgb[..., :3].astype(float) @ [0.2126, 0.7152, 0.0722]


def test_a_particle_lights_its_pixels_with_the_colour_of_its_speed():
    init_taichi("cpu", 2)
    lut = colormap("viridis")
    # view 1 m x 0.5 m at 100 px/m: (x, y) -> row (0.5 - y) * 100, column x * 100
    parts = _Particles(pos=[[0.305, 0.205], [0.705, 0.405], [0.105, 0.105], [0.105, 0.105], [0.905, 0.055]],
                       vel=[[1.0, 0.0], [0.0, 0.0], [0.0, 0.5], [2.0, 0.0], [0.0, 0.0]],
                       kind=[FLUID, WALL, FLUID, FLUID, PISTON])
    raster = Raster((0.0, 0.0, 1.0, 0.5), 100.0, dp=0.02, speed_max=2.0, lut=lut)
    img = raster.draw(parts)
    assert img.shape == (50, 100, 3) and img.dtype == np.uint8
    assert tuple(img[29, 30]) == tuple(lut[127])  # speed 1 of 2 m/s: the middle of the map
    assert tuple(img[9, 70]) == WALL_GREY
    assert tuple(img[44, 90]) == PADDLE_GREY
    assert tuple(img[39, 10]) == tuple(lut[255])  # two particles on one pixel: the faster wins
    assert tuple(img[29, 33]) == (255, 255, 255)  # beyond the disk (radius 1.5 px): background
    lit = np.argwhere(np.all(img == lut[127], axis=2))
    assert lit[:, 0].min() >= 28 and lit[:, 0].max() <= 31 and lit[:, 1].min() >= 29 and lit[:, 1].max() <= 32
    assert raster.draw(parts).tobytes() == img.tobytes()  # same state, same frame


def test_colour_bar_is_monotonic_and_frames_fit_the_encoder():
    lut = colormap("viridis")
    assert np.all(np.diff(luminance(lut)) > -1.0) and luminance(lut[-1]) > luminance(lut[0]) + 150  # brighter with speed
    strip = legend(640, 32, lut, 2.5, "case  t = 0.1 s")
    row = strip[8 + 8 // 2 - 1]  # the bar's middle row (bar at y = pad .. pad + height / 4)
    bar = row[np.any(row != 255, axis=1) & (np.ptp(row.astype(int), axis=1) > 10)]
    assert len(bar) > 100 and np.all(np.diff(luminance(bar)) >= -1.0)
    frame = compose([[np.zeros((37, 500, 3), np.uint8)], [np.zeros((20, 300, 3), np.uint8)]], strip)
    assert frame.shape[0] % 16 == 0 and frame.shape[1] % 16 == 0 and frame.shape[0] >= 37 + 2 + 20 + 32
    assert layout([(0, 0, 10, 1)], 2, 1280, 720) == ([128.0], False)  # a flume: stacked
    scales, side = layout([(0, 0, 0.6, 0.8)], 2, 1280, 720)  # a tall tank: side by side
    assert side and scales[0] == pytest.approx(720 / 0.8)
    scales, side = layout([(0, 0, 10, 1), (4, 0, 6, 0.5)], 1, 1280, 720)  # a zoom is magnified
    assert scales[1] == pytest.approx(5 * scales[0]) and 1 * scales[0] + 0.5 * scales[1] <= 720 - 2


def test_a_run_writes_a_playable_mp4_a_poster_and_its_plots(tmp_path):
    out = tmp_path / "run"
    sim = Simulation(load_case("dambreak", SMALL), threads=2, out_dir=out)
    summary = sim.run()
    assert not list(out.glob("*.png")) or list(out.glob("*.png")) == [out / "poster.png"]  # the run draws no plot
    plots, errors = plot_run(sim.case, sim.probes, summary, out)
    assert errors == []
    render = summary.render
    assert summary.status == "ok" and render["error"] is None
    assert render["frames"] == 6  # t = 0, 0.01, ..., 0.05
    reader = imageio.get_reader(out / "animation.mp4")
    frames = [f for f in reader]
    assert len(frames) == 6 and frames[0].shape == (render["size"][1], render["size"][0], 3)
    assert reader.get_meta_data()["codec"] == "h264"
    poster = imageio.imread(out / "poster.png")
    assert poster.shape == frames[0].shape
    assert np.mean(np.abs(poster.astype(int) - frames[-1].astype(int))) < 8  # the last frame, lossy
    for name in ("front.png", "water_height.png", "velocity_profile.png"):
        assert (out / name).stat().st_size > 1000 and name in plots
    assert json.loads((out / "summary.json").read_text())["render"]["frames"] == 6


def test_no_render_and_bad_render_options(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "dambreak", "--quiet", "--no-render", "--out", str(out)] + [f"--set={s}" for s in SMALL]) == 0
    assert not (out / "animation.mp4").exists() and (out / "front.png").exists()
    assert main(["run", "--width", "10"]) == 2
    assert capsys.readouterr().err.strip().endswith("--width 10: must be in [64, 7680]")
    assert main(["run", "--set", "render.view=[1, 0, 0, 1]", "--set", "end_time=0.01"]) == 2
    assert "render.view = [1.0, 0.0, 0.0, 1.0]: must be [x0, y0, x1, y1]" in capsys.readouterr().err


def test_compare_stacks_the_variants_in_one_animation(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["compare", "dambreak", "--values", "none,smoothed", "--set", "friction.f=0.5", "--zoom", "0,0,0.3,0.15",
            "--quiet", "--threads", "2"] + [f"--set={s}" for s in SMALL]
    assert main(argv) == 0
    folder = next(tmp_path.glob("renders/dambreak/compare-*"))
    info = json.loads((folder / "compare.json").read_text())
    assert [v["status"] for v in info["variants"]] == ["ok", "ok"] and info["render"]["frames"] == 6
    frames = [f for f in imageio.get_reader(folder / "comparison.mp4")]  # (list() asks len(): inf)
    assert len(frames) == 6
    single = load_case("dambreak", SMALL).render
    assert frames[0].shape[0] <= single.height and frames[0].shape[1] <= single.width
    for value in ("none", "smoothed"):
        assert (folder / f"friction.method={value}" / "summary.json").is_file()
    assert (folder / "poster.png").is_file() and (folder / "velocity_profiles.png").is_file()
    assert "comparison in" in capsys.readouterr().out


def test_a_failing_encoder_never_stops_or_blocks_the_run(tmp_path, monkeypatch):
    def no_ffmpeg(*args, **kwargs):
        raise RuntimeError("no ffmpeg here")

    monkeypatch.setattr(imageio, "get_writer", no_ffmpeg)
    summary = Simulation(load_case("dambreak", SMALL + ["render.interval=0.001"]), threads=2, out_dir=tmp_path).run()
    assert summary.status == "ok" and summary.render["error"] == "MP4 not written: no ffmpeg here"
    assert not (tmp_path / "animation.mp4").exists() and (tmp_path / "poster.png").is_file()
    assert (tmp_path / "front.csv").is_file() and (tmp_path / "summary.json").is_file()


def test_window_without_a_display_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["run", "--window", "--quiet", "--out", str(tmp_path / "run")] + [f"--set={s}" for s in SMALL]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("tsph: error: --window: no display here") and "\n" not in err


def test_run_up_frames_zoom_into_the_swash_at_two_pixels_a_particle_or_more():
    from tsph.case.sections import load_case
    from tsph.layout.geometry import build_particles
    from tsph.output.drawing import layout
    from tsph.output.render import scene_view, swash_view
    from tsph.wavemaker import motion_for

    case = load_case("runup_case2")
    x0, y0, x1, y1 = swash_view(case)
    shoreline = 14 + 10 * case.still_level  # the 1:10 beach from x = 14 m
    assert x0 < shoreline - 10 * case.wavemaker.wave_height and x1 > shoreline + 20 * case.wavemaker.wave_height
    assert y0 < case.still_level - case.wavemaker.wave_height and y1 > case.still_level + 2 * case.wavemaker.wave_height
    views = [scene_view(case, build_particles(case, motion_for(case).stroke_range)), (x0, y0, x1, y1)]
    scales, _ = layout(views, 1, case.render.width, case.render.height)
    assert (case.render.width, case.render.height) == (1920, 1080)
    assert scales[1] * case.numerics.dp >= 2.0 and scales[1] > scales[0]  # the zoom magnifies
    assert swash_view(load_case("composite_beach_B")) == load_case("composite_beach_B").render.zoom
    assert swash_view(load_case("dambreak")) is None


def test_frames_carry_axes_in_metres_and_the_run_up_marks():
    """A 10 m x 5 m view at 40 px/m: a tick every 2 m on the panel's edges (about six fit along
    x, four up its 200 px); the still level and the highest run-up so far as lines at their
    elevations, one outside the view left out."""
    from tsph.output.drawing import RUNUP_RED, STILL_BLUE, axes, levels, round_step

    assert [round_step(s) for s in (10.0, 5.0, 0.3, 45.0)] == [2.0, 1.0, 0.05, 10.0]
    view, px = (10.0, 0.0, 20.0, 5.0), 40.0
    panel = axes(np.full((200, 400, 3), 255, np.uint8), view, px)
    ink = np.all(panel == 0, axis=2)
    assert ink[199, 80] and ink[199, 160] and not ink[199, 120]  # x = 12 and 14 m ticked, 13 m not
    assert ink[120, 0] and ink[40, 1] and not ink[160, 0]        # y = 2 and 4 m ticked, 1 m not
    marked = levels(panel, view, px, [(2.0, STILL_BLUE, "still"), (2.5, RUNUP_RED, "R"), (9.0, RUNUP_RED, "off")])
    rows = lambda colour: set(np.nonzero(np.all(marked == colour, axis=2).sum(axis=1) > 50)[0])  # noqa: E731
    assert rows(STILL_BLUE) == {120} and rows(RUNUP_RED) == {100}

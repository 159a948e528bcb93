"""Off-screen renderer: particles coloured by speed, rasterised by a Taichi kernel on the
solver's own arch, composed into labelled frames and encoded to H.264 MP4 beside the run.

    frames = FrameRenderer(case, [(solver, "", gauge)], out_dir, views)  # a panel per (source, view)
    frames.capture(t)                                        # draw + queue one frame
    frames.close()                                           # MP4 + poster.png

Only the finished panel images leave the device (one `to_numpy` of a u8 image per panel);
the particle arrays never do.  Per pixel the fastest fluid particle wins (an atomic max on
a colour code), so a frame does not depend on the order threads draw particles in.
No Vulkan and no display are needed (tsph.output.video encodes; its `LiveWindow` shows frames in GGUI
where both exist); tsph.output.drawing draws the axes, marks and legend and composes the frame.
"""

import math
import time
from pathlib import Path

import numpy as np
import taichi as ti

from ..errors import CaseError
from .drawing import BACKGROUND, RUNUP_RED, STILL_BLUE, axes, compose, label, layout, legend, levels
from ..sph.particles import EXCLUDED, FLUID, PISTON
from .video import LiveWindow, VideoSink

WALL_GREY = (150, 150, 150)
PADDLE_GREY = (90, 90, 90)
_WALL_CODE, _PADDLE_CODE, _FLUID_CODE = 1, 2, 1000  # fluid: 1000 + colormap index


def colormap(name: str = "viridis") -> np.ndarray:
    """(256, 3) uint8 table of a perceptual matplotlib colormap (low speed first)."""
    from matplotlib import colormaps

    return (colormaps[name](np.linspace(0.0, 1.0, 256))[:, :3] * 255.0 + 0.5).astype(np.uint8)


def default_speed_max(case) -> float:
    """Top of the colour scale when the case leaves it out: sqrt(g d), the long-wave speed of
    the still depth (a dam-break column's height, a flume's depth)."""
    return math.sqrt(case.physics.gravity * max(case.depth, 1e-6))


def frame_interval(case) -> float:
    """Simulated seconds between frames: [render] interval, else end_time / 150."""
    return case.render.interval if case.render.interval > 0 else case.end_time / 150.0


def scene_view(case, particles) -> tuple[float, float, float, float]:
    """What a run shows: [render] view, else the bounding box of every particle at the start
    (walls, paddle, water), two particle spacings wider."""
    if case.render.view:
        return check_view("render.view", case.render.view)
    lo, hi = particles.pos.min(axis=0), particles.pos.max(axis=0)
    pad = 2.0 * case.numerics.dp
    return float(lo[0] - pad), float(lo[1] - pad), float(hi[0] + pad), float(hi[1] + pad)


SWASH_BELOW, SWASH_ABOVE = 1.5, 2.5  # the swash window: from this many wave heights below the still level
                                    # (the rundown) to this many above (run-up of the steepest slopes here)


def swash_view(case) -> tuple[float, float, float, float] | None:
    """The window a run-up case's frames zoom into: [render] zoom, else (a regular or solitary
    wave maker and a run-up gauge) the first run-up gauge's slope from SWASH_BELOW H under the
    still level to SWASH_ABOVE H over it, where its swash tongue runs; None otherwise."""
    if case.render.zoom:
        return check_view("render.zoom", case.render.zoom)
    probe = next((p for p in case.output.probes if p.kind == "runup"), None)
    if probe is None or case.wavemaker.kind not in ("regular", "solitary"):
        return None
    wall = next(w for w in case.geometry.walls if w.name == probe.wall)
    pts = np.asarray(wall.points, dtype=float)
    height, level = case.wavemaker.wave_height, case.still_level
    lo, hi = level - SWASH_BELOW * height, level + SWASH_ABOVE * height
    xs = []
    for (xa, ya), (xb, yb) in zip(pts[:-1], pts[1:]):  # where the slope crosses lo and hi
        for y in (lo, hi):
            if min(ya, yb) <= y <= max(ya, yb) and yb != ya:
                xs.append(xa + (y - ya) * (xb - xa) / (yb - ya))
    if len(xs) < 2:
        return None
    pad = 4.0 * case.numerics.dp
    return float(min(xs) - pad), float(lo - pad), float(max(xs) + pad), float(hi + pad)


def check_view(path: str, view) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = (float(v) for v in view)
    if not (x1 > x0 and y1 > y0):
        raise CaseError(f"{path} = {list(view)}: must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0")
    return x0, y0, x1, y1


@ti.data_oriented
class Raster:
    """One panel: a view box [x0, y0, x1, y1] of the scene at `scale` pixels per metre.
    `draw` fills `image` (rows top-down, RGB u8)."""

    def __init__(self, view, scale: float, dp: float, speed_max: float, lut: np.ndarray):
        self.view = view
        x0, y0, x1, y1 = view
        self.scale = scale
        self.width = max(int(round((x1 - x0) * scale)), 8)
        self.height = max(int(round((y1 - y0) * scale)), 8)
        # disks a little wider than a particle, so water and walls read as a continuum
        self.radius = max(0.75 * dp * self.scale, 0.75)  # > dp / sqrt 2: the lattice leaves no holes
        self.inv_speed_max = 1.0 / speed_max
        self.code = ti.field(ti.i32, (self.height, self.width))
        self.image = ti.field(ti.u8, (self.height, self.width, 3))
        self.lut = ti.field(ti.u8, (256, 3))
        self.lut.from_numpy(lut)

    @ti.kernel
    def _rasterise(self, pos: ti.template(), vel: ti.template(), kind: ti.template(), n: ti.i32,
                   x0: float, y1: float, scale: float, radius: float, inv_vmax: float):
        for r, c in self.code:
            self.code[r, c] = 0
        for p in range(n):  # one colour code per particle, splatted as a disk
            k = kind[p]
            code = _WALL_CODE
            if k == EXCLUDED:
                code = 0  # out of the simulation: not drawn
            elif k == PISTON:
                code = _PADDLE_CODE
            elif k == FLUID:
                level = ti.min(vel[p].norm() * inv_vmax, 1.0)
                code = _FLUID_CODE + ti.cast(level * 255.0, ti.i32)
            cx, cy = (pos[p][0] - x0) * scale, (y1 - pos[p][1]) * scale
            for r in range(ti.cast(ti.floor(cy - radius), ti.i32), ti.cast(ti.floor(cy + radius), ti.i32) + 1):
                for c in range(ti.cast(ti.floor(cx - radius), ti.i32), ti.cast(ti.floor(cx + radius), ti.i32) + 1):
                    if r >= 0 and r < self.code.shape[0] and c >= 0 and c < self.code.shape[1]:
                        dx, dy = c + 0.5 - cx, r + 0.5 - cy
                        own = r == ti.cast(ti.floor(cy), ti.i32) and c == ti.cast(ti.floor(cx), ti.i32)
                        if own or dx * dx + dy * dy <= radius * radius:
                            ti.atomic_max(self.code[r, c], code)
        for r, c in self.code:
            code = self.code[r, c]
            for ch in ti.static(range(3)):
                value = ti.u8(BACKGROUND[ch])
                if code == _WALL_CODE:
                    value = ti.u8(WALL_GREY[ch])
                elif code == _PADDLE_CODE:
                    value = ti.u8(PADDLE_GREY[ch])
                elif code >= _FLUID_CODE:
                    value = self.lut[code - _FLUID_CODE, ch]
                self.image[r, c, ch] = value

    def draw(self, fields) -> np.ndarray:
        """Rasterise the live particle fields (a solver's `fields`: pos, vel, kind, n); returns
        the (height, width, 3) uint8 panel."""
        x0, _, _, y1 = self.view
        self._rasterise(fields.pos, fields.vel, fields.kind, fields.n, x0, y1, self.scale, self.radius,
                        self.inv_speed_max)
        return self.image.to_numpy()


class FrameRenderer:
    """Frames of one or more live solvers ("sources": (solver, label, run-up gauge or None)) in
    one or more views: the panels are every view of every source, stacked, each with axes in
    metres and, where it has a run-up gauge, the still level and the highest run-up so far;
    one colour scale and one legend."""

    def __init__(self, case, sources: list[tuple], out_dir: Path, views: list,
                 width: int | None = None, height: int | None = None, interval: float | None = None,
                 png_frames: bool | None = None, window: bool = False, title: str | None = None, video: str = "animation.mp4"):
        rc = case.render
        self.case = case
        self.speed_max = rc.speed_max if rc.speed_max > 0 else default_speed_max(case)
        self.interval = interval if interval is not None else frame_interval(case)
        self.lut = colormap(rc.colormap)
        width, height = width or rc.width, height or rc.height
        width, height = max(width // 16 * 16, 16), max(height // 16 * 16, 16)  # compose pads to 16: stay within
        self.strip_height = max(min(width, height) // 24, 28)
        scales, self.side_by_side = layout(views, len(sources), width, height - self.strip_height)
        self.sources = sources
        self.rasters = [Raster(v, k, case.numerics.dp, self.speed_max, self.lut) for v, k in zip(views, scales)]
        self.title = title or case.name
        self.next_time, self.last_t = 0.0, -math.inf
        self.capture_s = 0.0
        self.window = None
        per_row = len(sources) if self.side_by_side else 1
        self.frame_width = max(max(r.width for r in self.rasters) * per_row, 320)
        if window:  # before the encoder thread starts: a missing display is bad input
            size = self._compose([np.zeros((r.height, r.width, 3), np.uint8) for r in self.rasters for _ in sources],
                                 0.0).shape
            self.window = LiveWindow(size[1], size[0], self.title)
        self.sink = VideoSink(out_dir, rc.fps, rc.png_frames if png_frames is None else png_frames, video)

    def due(self, t: float) -> bool:
        return t >= self.next_time - 1e-12

    def frame(self, t: float) -> np.ndarray:
        return self._compose([label(levels(axes(r.draw(solver.fields), r.view, r.scale), r.view, r.scale, self._marks(gauge)), name)
                              for r in self.rasters for solver, name, gauge in self.sources], t)

    def _marks(self, gauge) -> list[tuple[float, tuple, str]]:
        """The still level and the highest run-up its gauge has read so far."""
        if gauge is None:
            return []
        marks = [(gauge.elevation(0.0), STILL_BLUE, "still water level (R = 0)")]
        if math.isfinite(highest := gauge.highest()):
            marks.append((gauge.elevation(highest), RUNUP_RED, f"highest run-up so far R = {highest:.3g} m ({gauge.name})"))
        return marks

    def _compose(self, panels: list[np.ndarray], t: float) -> np.ndarray:
        """Panels in (view, source) order -> the frame: a row per view with the sources side
        by side, or one panel per row."""
        n = len(self.sources)
        grid = [panels[k:k + n] for k in range(0, len(panels), n)] if self.side_by_side else [[p] for p in panels]
        strip = legend(self.frame_width, self.strip_height, self.lut, self.speed_max, f"{self.title}    t = {t:.3f} s")
        return compose(grid, strip)

    def capture(self, t: float) -> None:
        """Draw and queue the frame for simulated time t; the next one is due an interval on."""
        start = time.perf_counter()
        frame = self.frame(t)
        self.sink.put(frame)
        if self.window is not None:
            self.window.show(frame)
        while self.next_time <= t + 1e-12:
            self.next_time += self.interval
        self.last_t = t
        self.capture_s += time.perf_counter() - start

    def close(self) -> dict:
        """Finish the MP4 and the poster; returns what the summary records."""
        written = self.sink.close()
        return {"files": written, "frames": self.sink.frames, "fps": self.sink.fps, "interval_s": self.interval,
                "speed_max_m_s": self.speed_max, "size": list(self.sink.last.shape[1::-1]) if self.sink.last is not None else None,
                "capture_s": self.capture_s, "encode_s": self.sink.encode_s, "error": self.sink.error}

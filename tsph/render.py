"""Off-screen renderer: particles coloured by speed, rasterised by a Taichi kernel on the
solver's own arch, composed into labelled frames and encoded to H.264 MP4 beside the run.

    frames = FrameRenderer(case, [(solver, "")], out_dir)   # one panel per (source, view)
    frames.capture(t)                                        # draw + queue one frame
    frames.close()                                           # MP4 + poster.png

Only the finished panel images leave the device (one `to_numpy` of a u8 image per panel);
the particle arrays never do.  Per pixel the fastest fluid particle wins (an atomic max on
a colour code), so a frame does not depend on the order threads draw particles in.
No Vulkan and no display are needed; `LiveWindow` shows frames in GGUI where both exist.
"""

import math
import os
import queue
import threading
import time
from pathlib import Path

import numpy as np
import taichi as ti

from .case import CaseError
from .particles import EXCLUDED, FLUID, PISTON

BACKGROUND = (255, 255, 255)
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

    def draw(self, solver) -> np.ndarray:
        """Rasterise the solver's live fields; returns the (height, width, 3) uint8 panel."""
        x0, _, _, y1 = self.view
        self._rasterise(solver.pos, solver.vel, solver.kind, solver.n, x0, y1, self.scale, self.radius,
                        self.inv_speed_max)
        return self.image.to_numpy()


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: fixed-size bitmap font
        return ImageFont.load_default()


def legend(width: int, height: int, lut: np.ndarray, speed_max: float, text: str) -> np.ndarray:
    """The strip under the panels: `text` on the left, the colour bar with its m/s scale on
    the right.  Returns (height, width, 3) uint8."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(img)
    font = _font(max(height // 3, 10))
    pad = max(height // 6, 2)
    draw.text((pad, height // 2), text, fill=(0, 0, 0), font=font, anchor="lm")
    bar_w, bar_h = max(width // 4, 64), max(height // 4, 4)
    bar_x, bar_y = width - bar_w - 3 * pad - font.getlength("m/s"), pad
    ramp = lut[np.linspace(0, 255, bar_w).round().astype(int)]
    img.paste(Image.fromarray(np.repeat(ramp[None], bar_h, axis=0)), (int(bar_x), bar_y))
    for frac in (0.0, 0.5, 1.0):
        x = bar_x + frac * (bar_w - 1)
        draw.line([(x, bar_y + bar_h), (x, bar_y + bar_h + pad)], fill=(0, 0, 0))
        draw.text((x, bar_y + bar_h + pad), f"{frac * speed_max:.3g}", fill=(0, 0, 0), font=font, anchor="ma")
    draw.text((bar_x + bar_w + pad, bar_y + bar_h // 2), "m/s", fill=(0, 0, 0), font=font, anchor="lm")
    return np.asarray(img)


def scale_bar(panel: np.ndarray, px_per_m: float) -> np.ndarray:
    """A bar of a round length (1, 2 or 5 x 10^k m, about a sixth of the panel's width) with its
    length written over it, in the panel's bottom-right corner: the frame in metres."""
    from PIL import Image, ImageDraw

    h, w = panel.shape[:2]
    target = w / 6.0 / px_per_m
    power = 10.0 ** math.floor(math.log10(target))
    metres = max((m * power for m in (1, 2, 5, 10) if m * power <= target), default=power)
    length = max(int(round(metres * px_per_m)), 2)
    img = Image.fromarray(panel)
    draw = ImageDraw.Draw(img)
    size = int(np.clip(h // 14, 9, 16))
    x1, y = w - 8, h - 8
    draw.rectangle([x1 - length, y - 3, x1, y], fill=(0, 0, 0))
    draw.text((x1 - length // 2, y - 5), f"{metres:g} m", fill=(0, 0, 0), font=_font(size), anchor="mb")
    return np.asarray(img)


def label(panel: np.ndarray, text: str) -> np.ndarray:
    """`text` written in the panel's top-left corner."""
    if not text:
        return panel
    from PIL import Image, ImageDraw

    img = Image.fromarray(panel)
    size = int(np.clip(min(panel.shape[0] // 5, panel.shape[1] // (0.6 * max(len(text), 1))), 9, 20))
    ImageDraw.Draw(img).text((4, 3), text, fill=(0, 0, 0), font=_font(size))
    return np.asarray(img)


def _hstack(panels: list[np.ndarray]) -> np.ndarray:
    height = max(p.shape[0] for p in panels)
    parts = []
    for k, p in enumerate(panels):
        if k:
            parts.append(np.full((height, 2, 3), 200, np.uint8))
        parts.append(np.pad(p, ((0, height - p.shape[0]), (0, 0), (0, 0)), constant_values=255))
    return np.concatenate(parts, axis=1)


def compose(grid: list[list[np.ndarray]], strip: np.ndarray) -> np.ndarray:
    """Rows of panels (side by side within a row, rows centred one under another, thin grey
    separators), the legend strip under them, padded to multiples of 16 pixels (what H.264 /
    yuv420p encoders want)."""
    rows = [_hstack(r) for r in grid]
    width = max([r.shape[1] for r in rows] + [strip.shape[1]])
    parts = []
    for k, r in enumerate(rows):
        if k:
            parts.append(np.full((2, width, 3), 200, np.uint8))
        left = (width - r.shape[1]) // 2
        parts.append(np.pad(r, ((0, 0), (left, width - r.shape[1] - left), (0, 0)), constant_values=255))
    strip = np.pad(strip, ((0, 0), (0, width - strip.shape[1]), (0, 0)), constant_values=255)
    frame = np.concatenate(parts + [strip], axis=0)
    h, w = frame.shape[:2]
    H, W = -(-h // 16) * 16, -(-w // 16) * 16
    if (H, W) != (h, w):
        frame = np.pad(frame, ((0, H - h), (0, W - w), (0, 0)), constant_values=255)
    return frame


def layout(views: list, n_sources: int, width: int, height: int) -> tuple[list[float], bool]:
    """(pixels per metre of each view, side_by_side) for every source in every view within
    width x height.  Each view fills the panel width (a zoomed window is magnified), all
    shrunk together if the panels would be too tall.  Either all panels are stacked, or the
    sources sit side by side in one row per view - whichever draws the scene larger (wide
    flumes stack, tall tanks sit side by side)."""
    best = None
    for side in ((False, True) if n_sources > 1 else (False,)):
        columns, rows = (n_sources, 1) if side else (1, n_sources)
        panel_w = (width - 2 * (columns - 1)) / columns
        scales = [panel_w / (v[2] - v[0]) for v in views]
        tall = rows * sum((v[3] - v[1]) * k for v, k in zip(views, scales))
        room = height - 2 * (rows * len(views) - 1)
        if tall > room:
            scales = [k * room / tall for k in scales]
        if best is None or scales[0] > best[0][0]:
            best = (scales, side)
    return best


class VideoSink:
    """Encodes frames on a worker thread (ffmpeg itself runs as a subprocess of
    imageio-ffmpeg), optionally writes each as PNG, and the last one as poster.png.  A failing
    encoder is reported in `error`; it never stops the simulation."""

    def __init__(self, out_dir: Path, fps: int, png_frames: bool, name: str = "animation.mp4"):
        self.out_dir = Path(out_dir)
        self.path = self.out_dir / name
        self.fps, self.png_frames = fps, png_frames
        self.frames, self.error = 0, None
        self.last: np.ndarray | None = None
        self.encode_s = 0.0
        self._queue: queue.Queue = queue.Queue(maxsize=8)
        self._thread = threading.Thread(target=self._work, name="tsph-encoder", daemon=True)
        self._thread.start()

    def put(self, frame: np.ndarray) -> None:
        self.last = frame
        if self.error is None:
            self._queue.put(frame)

    def _work(self) -> None:
        """Consume the queue until its end marker, whatever fails (the producer must never
        block on a dead consumer)."""
        writer = None
        while True:
            frame = self._queue.get()
            if frame is None:
                break
            if self.error is not None:
                continue
            start = time.perf_counter()
            try:
                import imageio.v2 as imageio

                if writer is None:
                    writer = imageio.get_writer(self.path, fps=self.fps, codec="libx264", pixelformat="yuv420p",
                                                quality=7, macro_block_size=16, ffmpeg_log_level="error",
                                                output_params=["-preset", "veryfast"])  # ~1/3 less CPU
                writer.append_data(frame)
                if self.png_frames:
                    (self.out_dir / "frames").mkdir(exist_ok=True)
                    imageio.imwrite(self.out_dir / "frames" / f"frame_{self.frames:05d}.png", frame)
                self.frames += 1
            except Exception as err:  # ffmpeg missing, disk full, ...: keep the run going
                text = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
                self.error = f"MP4 not written: {text}"
            self.encode_s += time.perf_counter() - start
        if writer is not None:
            try:
                writer.close()
            except Exception as err:
                self.error = self.error or f"MP4 not finalised: {err}"

    def close(self) -> list[str]:
        """Flush and finalise the MP4 and write the poster; returns the files written."""
        import imageio.v2 as imageio

        self._queue.put(None)
        self._thread.join()
        written = [self.path.name] if self.frames and self.error is None else []
        if self.png_frames and self.frames:
            written.append("frames/")
        if self.last is not None:
            imageio.imwrite(self.out_dir / "poster.png", self.last)
            written.append("poster.png")
        return written


class LiveWindow:
    """Frames shown as they are made in a Taichi GGUI window (needs Vulkan and a display)."""

    def __init__(self, width: int, height: int, title: str):
        from .arch import _missing_driver

        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise CaseError("--window: no display here (DISPLAY is not set); the MP4 is written without it")
        if (missing := _missing_driver(ti.vulkan)) is not None:
            raise CaseError(f"--window: GGUI needs Vulkan, which is missing here ({missing})")
        self.window = ti.ui.Window(title, (width, height), show_window=True)
        self.canvas = self.window.get_canvas()
        self.buffer = ti.Vector.field(3, ti.f32, (width, height))

    def show(self, frame: np.ndarray) -> None:
        if not self.window.running:
            return
        self.buffer.from_numpy(np.ascontiguousarray(frame[::-1].transpose(1, 0, 2), dtype=np.float32) / 255.0)
        self.canvas.set_image(self.buffer)
        self.window.show()


class FrameRenderer:
    """Frames of one or more live solvers ("sources": (solver, label)) in one or more views:
    the panels are every view of every source, stacked; one colour scale and one legend."""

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
        return self._compose([label(scale_bar(r.draw(solver), r.scale), name)
                              for r in self.rasters for solver, name in self.sources], t)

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

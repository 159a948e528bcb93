"""Where frames go: an H.264 MP4 encoded on a worker thread (and PNGs, and the poster), or a
live GGUI window where Vulkan and a display exist."""
import os
import queue
import threading
import time
from pathlib import Path

import numpy as np
import taichi as ti

from ..errors import DisplayError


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
        if written and self.path.name.startswith(PART_PREFIX):  # a resumed run: one animation, not parts
            written = [join_parts(self.out_dir) or self.path.name]
        if self.png_frames and self.frames:
            written.append("frames/")
        if self.last is not None:
            imageio.imwrite(self.out_dir / "poster.png", self.last)
            written.append("poster.png")
        return written


ANIMATION = "animation.mp4"
PART_PREFIX = "animation-"  # animation-2.mp4, ...: what a run resumed from a checkpoint renders


def join_parts(folder: Path) -> str | None:
    """animation.mp4 and the parts resumed runs added after it (animation-2.mp4, ...) joined into
    animation.mp4 by ffmpeg's concat demuxer, streams copied (the parts share size, fps and codec);
    the parts removed.  Returns the joined file's name, or None (and the parts kept) if ffmpeg
    could not join them."""
    import subprocess

    import imageio_ffmpeg

    def order(path: Path) -> int:
        stem = path.stem[len(PART_PREFIX):]
        return int(stem) if stem.isdigit() else 0

    parts = sorted([folder / ANIMATION] + list(folder.glob(f"{PART_PREFIX}*.mp4")), key=order)
    parts = [p for p in parts if p.is_file()]
    if len(parts) < 2:
        return None
    listing, joined = folder / ".animation-parts.txt", folder / ".animation-joined.mp4"
    listing.write_text("".join(f"file '{p.name}'\n" for p in parts))
    try:
        done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-f", "concat", "-safe", "0",
                               "-i", listing.name, "-c", "copy", joined.name], cwd=folder, capture_output=True, timeout=600)
    except (OSError, subprocess.SubprocessError):
        return None
    finally:
        listing.unlink(missing_ok=True)
    if done.returncode != 0 or not joined.is_file():
        joined.unlink(missing_ok=True)
        return None
    os.replace(joined, folder / ANIMATION)
    for p in parts[1:]:
        p.unlink()
    return ANIMATION


class LiveWindow:
    """Frames shown as they are made in a Taichi GGUI window (needs Vulkan and a display)."""

    def __init__(self, width: int, height: int, title: str):
        from ..arch import missing_driver

        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise DisplayError("--window: no display here (DISPLAY is not set); the MP4 is written without it")
        if (missing := missing_driver(ti.vulkan)) is not None:
            raise DisplayError(f"--window: GGUI needs Vulkan, which is missing here ({missing})")
        self.window = ti.ui.Window(title, (width, height), show_window=True)
        self.canvas = self.window.get_canvas()
        self.buffer = ti.Vector.field(3, ti.f32, (width, height))

    def show(self, frame: np.ndarray) -> None:
        if not self.window.running:
            return
        self.buffer.from_numpy(np.ascontiguousarray(frame[::-1].transpose(1, 0, 2), dtype=np.float32) / 255.0)
        self.canvas.set_image(self.buffer)
        self.window.show()

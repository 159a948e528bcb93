"""Progress of a run while it goes: a live bar on a terminal, plain lines on stderr in a log."""
from __future__ import annotations

import math
import sys
import time

PROGRESS_EVERY_S = 30.0  # a log's progress line at least this often (wall seconds) ...
PROGRESS_EVERY_FRACTION = 0.05  # ... or each time the run has gone this much further


def progress_for(end: float, n: int, every_s: float = PROGRESS_EVERY_S):
    """A live bar on a terminal; plain lines on stderr for a log (a file, nohup, a batch job's
    output, a sweep's or a Dask worker's child), which a bar's carriage returns would leave empty
    until the run ends."""
    return Bar(end, n) if sys.stdout.isatty() and sys.stderr.isatty() else LogLines(end, n, every_s)


class LogLines:
    """Progress as lines on stderr, every `every_s` wall seconds or PROGRESS_EVERY_FRACTION of the
    run: simulated time, steps/s, particle-steps/s (over the last interval) and the ETA."""

    def __init__(self, end: float, n: int, every_s: float = PROGRESS_EVERY_S):
        self.end, self.n, self.every_s = end, n, every_s
        self.last = (time.perf_counter(), 0.0, 0, 0.0)  # wall clock, t, steps, run wall time at the last line
        self.next_fraction = PROGRESS_EVERY_FRACTION

    def update(self, t: float, steps: int, wall: float) -> None:
        now = time.perf_counter()
        clock, t0, steps0, wall0 = self.last
        if now - clock < self.every_s and t < self.next_fraction * self.end and t < self.end - 1e-12:
            return
        dwall = max(wall - wall0, 1e-9)
        rate, sim_rate = (steps - steps0) / dwall, (t - t0) / dwall
        eta = (self.end - t) / sim_rate if sim_rate > 0 else float("nan")
        print(f"tsph: t = {t:.4g} / {self.end:.4g} s ({100 * t / self.end:.0f} %), {rate:,.0f} steps/s, "
              f"{rate * self.n / 1e6:.2f} M particle-steps/s, ETA {_clock(eta)}", file=sys.stderr, flush=True)
        self.last = (now, t, steps, wall)
        while self.next_fraction * self.end <= t:
            self.next_fraction += PROGRESS_EVERY_FRACTION

    def close(self) -> None:
        pass


def _clock(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "unknown"
    s = int(round(seconds))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class Bar:
    """A rich progress bar over simulated time: t, steps/s and ETA."""

    def __init__(self, end: float, n: int):
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        self.n = n
        self.progress = Progress(
            TextColumn("[bold]t = {task.completed:.3f} / {task.total:.3f} s"), BarColumn(),
            TextColumn("{task.fields[rate]}"), TextColumn("ETA"), TimeRemainingColumn(), transient=False)
        self.task = self.progress.add_task("run", total=end, rate="")
        self.progress.start()

    def update(self, t: float, steps: int, wall: float) -> None:
        rate = f"{steps / wall:,.0f} steps/s, {steps * self.n / wall / 1e6:.2f} M particle-steps/s" if wall > 0 else ""
        self.progress.update(self.task, completed=t, rate=rate)

    def close(self) -> None:
        self.progress.stop()

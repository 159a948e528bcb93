"""A run: validated case -> particles -> solver step loop -> observers -> outputs.

    sim = Simulation(load_case("dambreak"), arch="cpu")
    summary = sim.run()            # writes renders/dambreak/<run>/summary.json + probe CSVs
    plot_run(sim.case, sim.probes, summary, sim.out_dir)   # tsph.output.plots: the PNGs
"""
from __future__ import annotations

import json
import math
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np

from .version import __version__
from .arch import CPU_ARCHS, cpu_threads, current_arch, init_taichi
from .case.sections import Case, case_from_dict, case_to_dict, resolution_warnings
from .errors import CaseError
from .case.schema import parse_override
from .layout.geometry import build_particles
from .sph.particles import EXCLUDED
from .folders import new_folder
from .errors import BlowUp
from .observe.guard import check_state
from .observe.probes import make_probes, primary_runup
from .output.progress import PROGRESS_EVERY_S, progress_for
from .result import AbsorberReport, Excluded, ParticleCounts, RunResult, Validation
from .observe.snapshots import SnapshotWriter
from .analysis.validation import validate
from .wavemaker import motion_for

RENDERS = Path("renders")


def writable_dir(path: Path | None, case_name: str, overwrite: bool = False, reuse: bool = False) -> Path:
    """The run's output folder, created and tested for writing before any heavy work; a
    folder that cannot be written is bad input (one line), not a traceback.  A folder that
    already holds files is refused: no run is overwritten silently.  `overwrite` clears it first
    when it is a run's folder (it has a case.json); `reuse` takes it as it is (--resume)."""
    if path is not None and not reuse and path.is_dir() and any(path.iterdir()):
        if not overwrite:
            raise CaseError(f"--out {path}: the folder is not empty (a finished run?); choose another, "
                            "or give --overwrite to replace the run in it")
        if not (path / "case.json").is_file():
            raise CaseError(f"--out {path} --overwrite: not a tsph run folder (no case.json), so it is not cleared; "
                            "choose an empty folder")
        for item in path.iterdir():
            shutil.rmtree(item) if item.is_dir() and not item.is_symlink() else item.unlink()
    try:
        path = new_folder(RENDERS / case_name) if path is None else path
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".tsph-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise CaseError(f"output folder {str(path) if path else RENDERS / case_name}: cannot be written "
                        f"({err.strerror or err})") from None
    return path


class Simulation:
    """Owns one run.  `out_dir=None` writes under renders/<case>/<timestamp>/; `out_dir=False`
    writes nothing (tests, benchmarks)."""

    def __init__(self, case: Case, arch: str | None = "cpu", threads: int | None = None,
                 allow_fallback: bool = False, out_dir: Path | None | bool = None,
                 render: bool | dict = True, checkpoint_every: float | None = None,
                 overwrite: bool = False, _checkpoint: dict | None = None):
        """`arch=None` keeps the Taichi runtime already initialised (several runs side by side,
        as `tsph compare` does).  `render`: False for none, True for the case's [render]
        settings, or a dict of FrameRenderer options (width, interval, png_frames, window).
        `checkpoint_every` [simulated s]: write checkpoint.npz that often (and on Ctrl-C /
        SIGTERM, always); `Simulation.resume(folder)` continues such a run.  An `out_dir` that
        already holds files is refused unless `overwrite` (a run's folder is then cleared)."""
        if checkpoint_every is not None and not checkpoint_every > 0:
            raise CaseError(f"--checkpoint-every {checkpoint_every:g}: must be > 0 (simulated seconds)")
        from .sph.solver import Solver  # after the case is valid; imports Taichi kernels

        self.case = case
        # everything that can reject the input comes before the output folder and Taichi
        self.motion = motion_for(case)
        self.particles = build_particles(case, self.motion.stroke_range if self.motion else (0.0, 0.0))
        self.probes = make_probes(case, rest=self.particles.at_rest())
        self.arch_requested = arch  # the arch and threads are checked before the folder exists
        self.arch = current_arch() if arch is None else init_taichi(arch, threads, case.numerics.precision, allow_fallback)
        self.out_dir = None if out_dir is False else writable_dir(Path(out_dir) if out_dir else None, case.name,
                                                                  overwrite, reuse=_checkpoint is not None)
        self.threads = cpu_threads() if self.arch in CPU_ARCHS else None
        self.solver = Solver(case, self.particles, self.motion)
        self.settled = None  # settling (numerics.settle) is the first `advance`'s work, not the constructor's
        self._settle_due = _checkpoint is None and case.numerics.settle > 0
        for probe in self.probes if self.out_dir else ():
            probe.open(self.out_dir)
        self.wall_time = 0.0
        self.status = "not run"
        self.error: str | None = None
        self._last_good: dict | None = None
        self._next_out = 0.0
        self.checkpoint_every = checkpoint_every
        self._next_checkpoint = checkpoint_every or math.inf
        self._stop_signal: str | None = None
        self.watchers: list = []  # more observers: f(t, snapshot) at every output
        self.snapshots = None
        self.excluded = np.zeros((0, 4))  # fluid particles taken out (tsph.observe.guard): id, t, x, y (as seen)
        if _checkpoint is not None:
            try:
                self._restore(_checkpoint)
            except KeyError as err:
                raise CaseError(f"--resume {out_dir}: its checkpoint lacks {err} (written by another tsph "
                                "version?); run the case again") from None
        elif self.out_dir:
            (self.out_dir / "case.json").write_text(json.dumps(case_to_dict(case), indent=2) + "\n")
        if self.out_dir and case.output.snapshot_interval > 0:
            s = self.solver
            self.snapshots = SnapshotWriter(self.out_dir, case.output.snapshot_interval, self.t,
                                            eos=(s.rho0, s.b_coef, s.gamma))
        self.vtu = None
        if self.out_dir and case.output.vtu_interval > 0:
            from .output.paraview import VtuWriter

            self.vtu = VtuWriter(self.out_dir, case.output.vtu_interval, case, self.t)
        self.renderer = None
        if render and self.out_dir and case.render.enabled:
            from .output.render import FrameRenderer, scene_view, swash_view

            options = render if isinstance(render, dict) else {}
            part = len(list(self.out_dir.glob("animation*.mp4"))) if _checkpoint is not None else 0
            self.renderer = FrameRenderer(case, [(self.solver, "", primary_runup(self.probes))], self.out_dir,
                                          [scene_view(case, self.particles), *filter(None, [swash_view(case)])],
                                          video=f"animation-{part + 1}.mp4" if part else "animation.mp4", **options)
            if _checkpoint is not None:
                self.renderer.next_time = float(_checkpoint["next_frame"])

    def _settle(self, duration: float) -> None:
        """The water settles before t = 0 (`Solver.settle`); the gauges are zeroed on it (their
        files' first lines, which say the zero, written again)."""
        start = time.perf_counter()
        steps = self.solver.settle(duration)
        self._settle_due = False
        rest = self.solver.snapshot()
        for probe in self.probes:
            probe.calibrate(rest)
            probe.restore(probe.table())
        self.settled = {"time_s": duration, "steps": steps, "wall_time_s": time.perf_counter() - start}

    RATE_STEPS = 200  # steps `measure_rate` times (after one that compiles the kernels) ...
    RATE_SECONDS = 3.0  # ... or fewer (10 at least), where they would take longer than this

    def measure_rate(self, steps: int = RATE_STEPS) -> float:
        """This machine's particle-steps/s on this very run: up to `steps` steps (RATE_SECONDS at
        most) taken, timed and undone (the state restored as a checkpoint restores it, so the run
        goes on bit for bit as if none had been taken; step and rebuild counts and stage times as
        they were)."""
        s = self.solver
        state, stages, rebuilds = s.state(), dict(s.stage_time), s.neighbours.rebuilds
        try:
            s.step()  # compiles what the first step needs
            start, taken = time.perf_counter(), 0
            while taken < steps and (taken < 10 or time.perf_counter() - start < self.RATE_SECONDS):
                s.step()
                taken += 1
            return taken * self.particles.n / max(time.perf_counter() - start, 1e-9)
        finally:
            s.load_state(state)
            s.stage_time, s.neighbours.rebuilds = stages, rebuilds

    # ---------------------------------------------------------------- checkpoints
    CHECKPOINT = "checkpoint.npz"

    def checkpoint(self) -> Path | None:
        """Write the full state atomically (a temporary file renamed over the old one, so a
        kill at any moment leaves the previous checkpoint or the new one, never half of one)."""
        if not self.out_dir:
            return None
        path = self.out_dir / self.CHECKPOINT
        tmp = path.with_name(path.name + ".tmp")
        extra = {f"probe_{i}": p.table() for i, p in enumerate(self.probes)}
        extra["probe_zeros"] = np.array([p.zero_reading() for p in self.probes], dtype=float)
        extra["excluded"] = self.excluded
        with open(tmp, "wb") as fh:
            np.savez(fh, **self.solver.state(), **extra, next_out=np.float64(self._next_out),
                     next_checkpoint=np.float64(self._next_checkpoint), wall_time=np.float64(self.wall_time),
                     checkpoint_every=np.float64(self.checkpoint_every or 0.0),
                     next_frame=np.float64(self.renderer.next_time if self.renderer else 0.0),
                     rendering=np.bool_(self.renderer is not None),
                     **{f"stage_{k}": np.float64(v) for k, v in self.solver.stage_time.items()})
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        return path

    def _restore(self, ck: dict) -> None:
        self.solver.load_state(ck)
        for i, probe in enumerate(self.probes):
            probe.restore(ck[f"probe_{i}"])
            probe.set_zero_reading(float(ck["probe_zeros"][i]))  # where the run settled its water
        self._next_out = float(ck["next_out"])
        self.excluded = ck["excluded"].reshape(-1, 4)
        self.wall_time = float(ck["wall_time"])
        self.solver.stage_time.update({k: float(ck[f"stage_{k}"]) for k in self.solver.stage_time})
        if self.checkpoint_every is not None:  # on the old schedule where it had one
            nxt = float(ck["next_checkpoint"])
            self._next_checkpoint = nxt if math.isfinite(nxt) else self.t + self.checkpoint_every

    EXTENDABLE = ("end_time", "output.snapshot_interval", "output.vtu_interval")  # what --resume may change

    @classmethod
    def resume(cls, folder: Path, arch: str | None = "cpu", threads: int | None = None,
               allow_fallback: bool = False, render: bool | dict | None = None,
               checkpoint_every: float | None = None, overrides: list[str] | tuple[str, ...] = ()) -> "Simulation":
        """The run in `folder` (its case.json and checkpoint.npz), ready to continue: stopped, or
        finished and extended with `overrides` such as "end_time=60" (only the EXTENDABLE fields,
        which do not change what was computed so far).  A run that finished writes its final
        checkpoint when it was started with `checkpoint_every`; the continued run keeps that
        interval unless given another.  `render` None: as the run was started (with or without
        its animation)."""
        folder = Path(folder)
        for text in overrides:
            key = ".".join(str(k) for k in parse_override(text)[0])
            if key not in cls.EXTENDABLE:
                raise CaseError(f"--resume --set {text}: only {', '.join(cls.EXTENDABLE)} may change when a run "
                                "is continued (anything else would change what it has computed so far)")
        try:
            raw = json.loads((folder / "case.json").read_text())
            with np.load(folder / cls.CHECKPOINT) as data:
                ck = {k: data[k] for k in data.files}
        except (OSError, ValueError, KeyError) as err:
            raise CaseError(f"--resume {folder}: not a run folder with a checkpoint ({err}); a finished run has "
                            "one when it was started with --checkpoint-every") from None
        try:
            case = case_from_dict(raw)
        except CaseError as err:
            raise CaseError(f"--resume {folder}: its case.json is not valid here ({err})") from None
        case = case_from_dict(raw, overrides)  # a bad value is the override's one line
        if float(ck["time"]) >= case.end_time - 1e-12:
            raise CaseError(f"--resume {folder}: that run already reached its end time ({case.end_time:g} s); "
                            f"extend it with --set end_time=<later>")
        if render is None:
            render = bool(ck["rendering"]) if "rendering" in ck else True
        if checkpoint_every is None and float(ck.get("checkpoint_every", 0.0)) > 0:
            checkpoint_every = float(ck["checkpoint_every"])
        sim = cls(case, arch, threads, allow_fallback, folder, render, checkpoint_every, _checkpoint=ck)
        if overrides:
            (folder / "case.json").write_text(json.dumps(case_to_dict(case), indent=2) + "\n")
        return sim

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self.solver.time

    # ---------------------------------------------------------------- observers
    def observe(self) -> dict:
        """Guard + probes at the current time; returns the snapshot (checked good)."""
        snap = self.solver.snapshot()
        n_out = check_state(snap, self.solver.rho0, self.case.numerics.density_band,
                            self.particles.domain_lo, self.particles.domain_hi, self.case.numerics.max_excluded)
        if n_out > len(self.excluded):
            self._note_excluded(snap)
        for probe in self.probes:
            probe.record(self.t, snap)
        for watch in self.watchers:
            watch(self.t, snap)
        if self.snapshots:
            self.snapshots(self.t, snap, self.solver.steps)
        if self.vtu:
            self.vtu(self.t, snap, self.solver.steps)
        self._last_good = {**snap, "t": self.t, "step": self.solver.steps}
        return snap

    def _note_excluded(self, snap: dict) -> None:
        """Record the particles excluded since the last output (id, when first seen, where)."""
        ids = np.setdiff1d(np.nonzero(snap["kind"] == EXCLUDED)[0], self.excluded[:, 0].astype(int))
        rows = np.column_stack([ids, np.full(len(ids), self.t), snap["pos"][ids]])
        self.excluded = np.vstack([self.excluded, rows])

    # ---------------------------------------------------------------- the loop
    def advance(self, end: float, bar=None, observe_end: bool = False) -> None:
        """Step until t >= end, observing every output interval (and at `end` when
        `observe_end`) and rendering every frame interval.  Raises BlowUp (the guard) or
        KeyboardInterrupt; the wall time is counted either way."""
        interval = self.case.output.interval
        if self._settle_due:
            self._settle(self.case.numerics.settle)
        start = time.perf_counter()
        try:
            while True:
                at_end = self.t >= end - 1e-12
                if self.t >= self._next_out - 1e-12 or (at_end and (observe_end or end >= self.case.end_time)):
                    self.observe()
                    while self._next_out <= self.t + 1e-12:
                        self._next_out += interval
                    if bar:
                        bar.update(self.t, self.solver.steps, self.wall_time + time.perf_counter() - start)
                if self.renderer is not None and (self.renderer.due(self.t) or (
                        observe_end and at_end and self.renderer.last_t < self.t)):
                    self.renderer.capture(self.t)  # and the final state, for the poster
                if self.t >= self._next_checkpoint - 1e-12:
                    self.checkpoint()
                    while self._next_checkpoint <= self.t + 1e-12:
                        self._next_checkpoint += self.checkpoint_every
                if at_end:
                    break
                if self._stop_signal:  # Ctrl-C / SIGTERM take effect between two steps
                    raise KeyboardInterrupt
                self.solver.step()
        finally:
            self.wall_time += time.perf_counter() - start

    def run(self, end_time: float | None = None, progress: bool = False, verbose: bool = False,
            progress_every: float = PROGRESS_EVERY_S) -> RunResult:
        """Run to `end_time` (default the case's), then write the outputs; returns the result
        (its `out_dir` is the run's folder).  `progress`: a bar on a terminal, lines on stderr in a
        log (`progress_for`).  `verbose`: print how it ended and where."""
        end = self.case.end_time if end_time is None else end_time
        bar = progress_for(end, self.particles.n, progress_every) if progress else None
        handlers = self._catch_signals()
        try:
            self.advance(end, bar, observe_end=True)
            self.status = "ok"
        except BlowUp as err:
            self.fail(err)
        except KeyboardInterrupt:
            self.status = "interrupted"
            self.error = f"interrupted ({self._stop_signal or 'SIGINT'}) at step {self.solver.steps}, t = {self.t:.6g} s"
            if self._stop_signal and self.checkpoint():  # a step boundary: the state is whole
                self.error += f"; checkpoint written, continue with: tsph run --resume {self.out_dir}"
        finally:
            for sig, old in handlers.items():
                signal.signal(sig, old)
            self._stop_signal = None
            if bar:
                bar.close()
        result = self.finish()
        if verbose:
            print(f"tsph: {result.status} at t = {self.t:.4g} s in {self.wall_time:.1f} s"
                  + (f"; outputs in {self.out_dir}/" if self.out_dir else "") + (f" ({self.error})" if self.error else ""))
        return result

    def _catch_signals(self) -> dict:
        """SIGINT / SIGTERM ask the loop to stop at the next step boundary (a second one stops
        at once).  Only the main thread can own signal handlers."""
        if threading.current_thread() is not threading.main_thread():
            return {}

        def stop(signum, frame):
            if self._stop_signal:
                raise KeyboardInterrupt
            self._stop_signal = signal.Signals(signum).name

        return {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}

    def fail(self, err: BlowUp) -> None:
        self.status = "failed"
        self.error = f"blow-up at step {self.solver.steps}, t = {self.t:.6g} s: {err}"

    def finish(self) -> RunResult:
        """Close the probes and the animation, write summary.json.  The plots are drawn from the
        records by the caller (`tsph.output.plots.plot_run`), not here."""
        for probe in self.probes:
            probe.close()
        if self.checkpoint_every is not None and self.status == "ok":
            self.checkpoint()  # the final state, for a later extension of the run
        render = None
        if self.renderer is not None:  # a run continued after this is not rendered further
            render, self.renderer = self.renderer.close(), None
        summary = self.summary()
        if render is not None:
            summary.render = render
            summary.outputs += render["files"]
        self._write_outputs(summary)
        return summary

    # ---------------------------------------------------------------- outputs
    def validation(self) -> Validation:
        return validate(self.case, self.probes)

    def summary(self) -> RunResult:
        s, p = self.solver, self.particles
        stages = dict(s.stage_time)
        stages["other"] = max(self.wall_time - sum(stages.values()), 0.0)
        total = sum(stages.values()) or 1.0
        return RunResult(
            tsph_version=__version__, case=self.case.name, description=self.case.description,
            status=self.status, error=self.error, arch=self.arch, arch_requested=self.arch_requested,
            cpu_threads=self.threads, precision=self.case.numerics.precision,
            integrator=self.case.numerics.integrator,
            particles=ParticleCounts(total=p.n, fluid=p.n_fluid, boundary=p.n_boundary),
            dp=self.case.numerics.dp, h=self.case.h, c0=self.case.c0,
            friction={"default": {"method": self.case.friction.method, "f": self.case.friction.f},
                      "walls": {w.name: dict(zip(("method", "f"), self.case.wall_friction(w)))
                                for w in self.case.geometry.walls}},
            excluded=Excluded(count=len(self.excluded), allowed_fraction=self.case.numerics.max_excluded,
                              first=[{"particle": int(i), "t": t, "x": x, "y": y} for i, t, x, y in self.excluded[:10]]),
            steps=s.steps, grid_rebuilds=s.neighbours.rebuilds, simulated_time_s=self.t, wall_time_s=self.wall_time,
            time_per_stage_s=stages, stage_fraction={k: v / total for k, v in stages.items()},
            particle_steps_per_s=s.particle_steps / self.wall_time if self.wall_time > 0 else None,
            validation=self.validation(), out_dir=str(self.out_dir) if self.out_dir else None,
            outputs=[p.path.name for p in self.probes if p.path] + (["run.pvd"] if self.vtu else []),
            absorber=AbsorberReport(**self.motion.report()) if hasattr(self.motion, "report") else None,
            settled=self.settled, warnings=resolution_warnings(self.case))

    def _write_outputs(self, summary: RunResult) -> None:
        if not self.out_dir:
            return
        last_good = self.out_dir / "last_good_state.npz"
        if self.status != "ok" and self._last_good is not None:
            np.savez_compressed(last_good, **self._last_good)
            summary.outputs.append(last_good.name)
        elif self.status == "ok":
            last_good.unlink(missing_ok=True)  # an earlier failed try's: this run got past it
        (self.out_dir / "summary.json").write_text(json.dumps(summary.to_dict(), indent=2) + "\n")

"""What a run returns, as typed records: `RunResult` (summary.json is its `to_dict()`), the
`Validation` blocks inside it, and `Reanalysis` (`tsph reanalyse`).  The run builds them; the CLI,
the plots and the studies read attributes.  `from_dict` reads a summary.json back, ignoring keys
it does not know (a file written by another version); `strict=True` refuses them, which is how
the measuring code builds a record from its dicts, so every key it writes is declared here."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

Number = float | None


def _plain(value: Any) -> Any:
    """JSON-ready: records as dicts (a record leaves out its `_omit_empty` fields while None or
    empty), lists and dicts walked."""
    if isinstance(value, Record):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not (f.name in value._omit_empty and getattr(value, f.name) in (None, {}, []))}
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class Record:
    """A dataclass read from and written to plain dicts.  `_nested` names the fields that hold
    records: field -> the record class, or ("dict", class) for a dict of them by name."""
    _nested: ClassVar[dict] = {}
    _omit_empty: ClassVar[tuple[str, ...]] = ()

    def to_dict(self) -> dict:
        return _plain(self)

    @classmethod
    def from_dict(cls, data: dict, strict: bool = False):
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if strict and unknown:
            raise KeyError(f"{cls.__name__} has no field {sorted(unknown)}")
        kwargs = {}
        for key in names & set(data):
            value, nested = data[key], cls._nested.get(key)
            if isinstance(nested, tuple):
                value = {k: nested[1].from_dict(v, strict) for k, v in (value or {}).items()}
            elif nested is not None and isinstance(value, dict):
                value = nested.from_dict(value, strict)
            kwargs[key] = value
        return cls(**kwargs)


# ---------------------------------------------------------------------------- validation blocks
@dataclass
class FrontFit(Record):
    """The surge front against the data with one time shift (tsph.analysis.validation)."""
    rms_Z: Number = None
    points: int = 0
    shift_T: float = 0.0
    max_abs_Z: Number = None


@dataclass
class FrontError(Record):
    reference: str = ""
    unit: str = ""
    column_width_m: float = 0.0
    no_shift: FrontFit = field(default_factory=FrontFit)
    gate_shift: FrontFit = field(default_factory=FrontFit)
    _nested: ClassVar[dict] = {"no_shift": FrontFit, "gate_shift": FrontFit}


@dataclass
class WaveHeight(Record):
    """One gauge's measured wave height (NaN: no complete wave) and the target (None: none)."""
    H_measured: float = float("nan")
    H_target: Number = None
    from_t: float = 0.0
    mean_level: Number = None  # the mean surface elevation over the same whole periods [m]
    t_crest: Number = None  # a single wave's crest


@dataclass
class Reflection(Record):
    """Incident and reflected waves from the gauge array (tsph.analysis.reflection.separate)."""
    periods: int = 0
    H_incident: float = float("nan")
    H_reflected: float = float("nan")
    K_r: float = float("nan")
    from_t: Number = None
    phase_incident: Number = None
    phase_reflected: Number = None
    H_incident_harmonics: list[float] | None = None
    conditioning: Number = None
    gauges_x: list[float] | None = None
    H_target: Number = None


@dataclass
class References(Record):
    """The reference run-ups of one wave height (tsph.analysis.runup.references); `reference` names the
    valid one ("hunt" or "nonbreaking"; a solitary wave's "synolakis")."""
    H: Number = None
    T: Number = None
    d: Number = None
    slope: Number = None
    Ks: Number = None
    H0: Number = None
    xi0: Number = None
    xi: Number = None
    R_hunt: Number = None
    R_hunt_on_H: Number = None
    R_spm: Number = None
    R_nonbreaking: Number = None
    R_synolakis: Number = None  # a solitary wave's (Synolakis 1987), valid where it does not break
    reference: str | None = None
    R_reference: Number = None


@dataclass
class Runup(References):
    """One run-up gauge: the references on the height used (`height_from`), the developed waves'
    maxima and their mean R (None: no wave reached the gauge), the errors; R is measured from the
    still water level, R_above_mean_level from the mean level at the gauge array's gauge nearest
    the beach (`mean_level_toe`, below the still level in a closed flume); one wave (solitary,
    time series): R at t_max, no reference.  The first wave's R and its error on the target's
    reference are what the paper's Figs 6-8 compare."""
    R: Number = None
    R_max: Number = None
    R_over_H: Number = None
    waves: int = 0
    per_wave: list[float] | None = None
    wave_times: list[float] | None = None
    ramp_waves: list[float] | None = None
    ramp_wave_times: list[float] | None = None
    from_t: Number = None
    spread: Number = None
    error_hunt: Number = None
    error_spm: Number = None
    error_reference: Number = None
    mean_level_toe: Number = None
    R_above_mean_level: Number = None
    error_reference_above_mean_level: Number = None
    height_from: str | None = None
    on_target: References | None = None
    error_on_target: Number = None  # R against the reference on the target height
    R_first: Number = None  # the first wave's maximum (the first ramp wave's: on a dry beach, no reflection yet)
    error_first_on_target: Number = None  # ... against the reference on the target height (the paper's Figs 6-8)
    t_max: Number = None
    max_at_end: bool = False  # one wave: its maximum is the record's last sample (perhaps still rising)
    wire_depth: Number = None  # an `edge` gauge's wet_depth: the run-up wire's height above the bed
    # an `edge` gauge: the sheet beyond the wire at each developed wave's maximum (one wave: at t_max),
    # tsph.observe.swash: its tip's elevation, length along the slope, mean thickness and mass per metre
    sheet_tip: list[float] | None = None
    sheet_length: list[float] | None = None
    sheet_thickness: list[float] | None = None
    sheet_mass: list[float] | None = None
    dp: Number = None  # the run's particle spacing: a sheet dp thick is one particle row
    _nested: ClassVar[dict] = {"on_target": References}


@dataclass
class Validation(Record):
    """What the records say against the references the case names.  `front_error` is a
    FrontError, or a line saying why there is none."""
    front_error: FrontError | str | None = None
    wave_height: dict[str, WaveHeight] = field(default_factory=dict)
    reflection: Reflection | None = None
    runup: dict[str, Runup] = field(default_factory=dict)
    _nested: ClassVar[dict] = {"front_error": FrontError, "wave_height": ("dict", WaveHeight),
                               "reflection": Reflection, "runup": ("dict", Runup)}
    _omit_empty: ClassVar[tuple[str, ...]] = ("front_error", "wave_height", "reflection", "runup")

    @property
    def first_runup(self) -> Runup | None:
        """The first run-up gauge's block (a case's main gauge), if any."""
        return next(iter(self.runup.values()), None)


# ---------------------------------------------------------------------------- the run
@dataclass
class ParticleCounts(Record):
    total: int = 0
    fluid: int = 0
    boundary: int = 0


@dataclass
class Excluded(Record):
    """Fluid particles taken out (tsph.observe.guard): how many, the allowed fraction, the first ten."""
    count: int = 0
    allowed_fraction: float = 0.0
    first: list[dict] = field(default_factory=list)


@dataclass
class AbsorberReport(Record):
    """How hard the absorbing paddle worked (tsph.wavemaker.AbsorbingMotion.report)."""
    correction_limit_m: float = 0.0
    largest_correction_m: float = 0.0
    time_at_limit_s: float = 0.0


UNITS = {"dp, h, and every length (R*, H*, x, y, *_m)": "m", "c0": "m/s", "T, t*, *_s": "s",
         "particle_steps_per_s": "1/s", "error_*, spread, K_r, stage_fraction": "fraction (0.1 = 10 %)",
         "front_error rms_Z, max_abs_Z": "column widths a (front_error.column_width_m)",
         "front_error shift_T": "T = t sqrt(2 g / a)", "xi0, xi, Ks, R_over_H": "1"}


@dataclass
class RunResult(Record):
    """One run: what ran, how it ended, what it cost and what it measured (summary.json)."""
    tsph_version: str = ""
    case: str = ""
    description: str = ""
    status: str = "not run"  # ok, failed, interrupted
    error: str | None = None
    arch: str | None = None
    arch_requested: str | None = None
    cpu_threads: int | None = None
    precision: str = ""
    integrator: str = ""
    particles: ParticleCounts = field(default_factory=ParticleCounts)
    dp: float = 0.0
    h: float = 0.0
    c0: float = 0.0
    friction: dict = field(default_factory=dict)  # "default": {method, f}, "walls": {name: {method, f}}
    excluded: Excluded = field(default_factory=Excluded)
    steps: int = 0
    grid_rebuilds: int = 0  # neighbour grid builds in this process (numerics.neighbour_skin)
    simulated_time_s: float = 0.0
    wall_time_s: float = 0.0
    time_per_stage_s: dict[str, float] = field(default_factory=dict)
    stage_fraction: dict[str, float] = field(default_factory=dict)
    particle_steps_per_s: Number = None
    validation: Validation = field(default_factory=Validation)
    out_dir: str | None = None  # the run's folder (None: it wrote nothing)
    outputs: list[str] = field(default_factory=list)
    absorber: AbsorberReport | None = None
    settled: dict | None = None  # numerics.settle before t = 0: time_s, steps, wall_time_s (not in the above)
    render: dict | None = None  # tsph.output.render.FrameRenderer.close: files, frames, size, fps, ...
    warnings: list[str] = field(default_factory=list)  # what the resolution cannot tell (case.sections.resolution_warnings)
    units: dict[str, str] = field(default_factory=lambda: dict(UNITS))  # what the numbers above are in
    _nested: ClassVar[dict] = {"particles": ParticleCounts, "excluded": Excluded, "validation": Validation,
                               "absorber": AbsorberReport}
    _omit_empty: ClassVar[tuple[str, ...]] = ("absorber", "settled", "render")


@dataclass
class Reanalysis(Record):
    """A finished run's probes run again over its snapshots (tsph.analysis.reanalysis.reanalyse)."""
    case: str = ""
    run: str = ""
    out_dir: str = ""  # where this reanalysis was written
    snapshots: int = 0
    overrides: list[str] = field(default_factory=list)
    validation: Validation = field(default_factory=Validation)
    outputs: list[str] = field(default_factory=list)
    plot_errors: list[str] = field(default_factory=list)  # a plot that failed (the records are complete)
    _nested: ClassVar[dict] = {"validation": Validation}

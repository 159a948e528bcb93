"""Case files: TOML on disk -> one validated, typed, immutable `Case`.

Every field of a case is declared once, below, as a dataclass field with its default and its
allowed range; the generic builder of `tsph.case.schema` walks a TOML table against those
declarations, so unknown keys, wrong types and out-of-range values all give the same kind of
one-line error naming the dotted field path (`numerics.dp = -1: must be > 0`).  Cross-field checks (water inside the
tank, the machine's memory) live in `tsph.layout.geometry`, which is where they can be answered.
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..errors import CaseError
from .schema import Point, copy_tables, option, apply_override, build, parse_override
from .schema import case_to_dict  # noqa: F401  (part of this module's interface: a case as tables)



# ----------------------------------------------------------------------------- sections
@dataclass(frozen=True)
class Physics:
    rho0: float = option(1000.0, lo=1.0, hi=1e5, doc="reference density [kg/m^3]")
    gravity: float = option(9.81, lo=0.0, lo_open=True, hi=100.0, doc="gravitational acceleration [m/s^2], acts along -y")
    coefsound: float = option(10.0, lo=1.0, hi=200.0,
                            doc="c0 = coefsound * sqrt(g * depth), depth = deepest water (Monaghan 1994)")
    c0: Optional[float] = option(None, lo=0.0, lo_open=True, hi=1e4,
                               doc="speed of sound [m/s]; overrides coefsound when given")
    gamma: float = option(7.0, lo=1.0, hi=10.0, doc="Tait exponent")
    alpha: float = option(0.01, lo=0.0, hi=2.0, doc="Monaghan artificial viscosity coefficient")
    wall_viscosity: bool = option(True, doc="artificial viscosity also between fluid and walls (as DualSPHysics); "
                                          "false: walls drag only through the bed friction model")
    boundary: str = option("dbc", choices=("dbc", "adami", "mdbc"),
                         doc="wall particles' pressure: 'dbc' by the continuity equation (Crespo et al. 2007), "
                             "'adami' from the fluid around them each step (Adami et al. 2012), 'mdbc' "
                             "extrapolated from the fluid at a ghost node mirrored across the wall (English et al. 2022)")
    wall_relaxation: float = option(0.0, lo=0.0, hi=1e6,
                                  doc="dbc: time scale, in units of h/c0, over which a wall particle's density "
                                      "relaxes toward the pressure of the fluid around it (Adami's value), so a "
                                      "slope the water has left loses its pressure; 0: pure DBC")
    density_diffusion: bool = option(True, doc="delta-SPH density diffusion (Fourtakas et al. 2019)")
    delta: float = option(0.1, lo=0.0, hi=1.0, doc="density diffusion coefficient")


@dataclass(frozen=True)
class Numerics:
    dp: float = option(lo=1e-5, hi=10.0, doc="initial particle spacing [m]")
    h_over_dp: float = option(1.7, lo=0.8, hi=2.5,
                            doc="smoothing length h / dp; 1.7 (DualSPHysics' coefh 1.2 in 2-D): a solitary wave keeps "
                                "its height over 40 d at H/dp 6, which sqrt 2 loses 16 % of (docs/results/propagation)")
    cfl: float = option(0.2, lo=0.0, lo_open=True, hi=1.0, doc="CFL number of the variable time step")
    integrator: str = option("verlet", choices=("verlet", "symplectic"), doc="time integration: Verlet (the paper's) or symplectic")
    verlet_euler_every: int = option(40, lo=1, hi=10000, doc="Verlet: one Euler step every N steps")
    neighbour_skin: float = option(0.2, lo=0.0, hi=1.0,
                                 doc="cell margin for reusing the neighbour grid, in units of h: the grid is "
                                     "rebuilt only when a particle has moved 0.45 skin h since the last build "
                                     "(0: rebuilt every step)")
    packing: bool = option(True, doc="relax the water next to sloped walls to an even arrangement before t = 0 "
                                   "(tsph.layout.packing): the water at rest stays at rest")
    settle: float = option(0.0, lo=0.0, hi=1e3,
                         doc="let the water settle this many simulated seconds before t = 0, the paddle held "
                             "and the velocities damped (tsph.sph.solver.Solver.settle); the gauges are zeroed "
                             "on the settled water, so still water reads 0 whatever the lattice")
    cells_per_support: int = option(2, lo=1, hi=2,
                                  doc="neighbour-grid cells across the search radius 2h + skin: 1 (3 x 3 cells "
                                      "scanned) or 2 (5 x 5 half-size cells: fewer candidates per particle)")
    neighbour_list: bool = option(True, doc="the force pass reads each particle's neighbours within 2h + skin from a "
                                          "list built with the grid (false: every candidate of the cells around it, "
                                          "padded row ranges; docs/results/neighbour_list)")
    shifting: str = option("none", choices=("none", "fickian", "fickian_surface"),
                         doc="particle shifting: each fluid particle moved down its concentration gradient every "
                             "step so the particles stay evenly spread (Lind et al. 2012; tsph.sph.shifting); "
                             "'fickian' faded out toward the free surface, 'fickian_surface' only along it there; "
                             "'none': they follow the flow")
    precision: str = option("f32", choices=("f32", "f64"), doc="floating-point precision of the particle fields")
    density_band: float = option(0.3, lo=0.0, lo_open=True, hi=10.0,
                               doc="|rho/rho0 - 1| above this takes a fluid particle out (counted) and stops the "
                                   "run for a wall particle (0.3: DualSPHysics' valid range 700-1300 kg/m^3)")
    max_excluded: float = option(0.01, lo=0.0, hi=1.0,
                               doc="fraction of the fluid particles that may leave the domain or the density "
                                   "band (they are taken out and counted); more stops the run (DualSPHysics PartsOutMax)")


FRICTION_METHODS = ("none", "stepped", "smoothed", "column")


@dataclass(frozen=True)
class Friction:
    """Case-wide bed friction default (Kobayashi & Wurjanto 1992, docs/method.md): tau = 1/2 rho f |u_t| u_t."""
    method: str = option("none", choices=FRICTION_METHODS,
                       doc="stepped / smoothed: the paper's, tau from the near-bed particles' velocity; "
                           "column: tau from the column's mean velocity, shared over its depth (tsph.sph.friction)")
    f: float = option(0.0, lo=0.0, hi=10.0, doc="bed friction coefficient")


@dataclass(frozen=True)
class WallFriction:
    """Per-wall friction; a field left out takes the case-wide [friction] value."""
    method: Optional[str] = option(None, choices=FRICTION_METHODS, doc="this wall's method; default: [friction] method")
    f: Optional[float] = option(None, lo=0.0, hi=10.0, doc="this wall's coefficient; default: [friction] f")


@dataclass(frozen=True)
class Wall:
    """A solid boundary along a polyline; the fluid lies to the LEFT of the travel direction.
    Open ends are capped square, so polylines meeting at a vertex close the corner."""
    points: tuple[Point, ...] = option(doc="polyline vertices [[x, y], ...], at least two")
    name: str = option("wall", doc="what probes call it (a runup probe's `wall`)")
    layers: int = option(3, lo=1, hi=10, doc="boundary particle layers behind the line")
    friction: WallFriction = option(factory=WallFriction, doc="this wall's bed friction")


@dataclass(frozen=True)
class Water:
    """A rectangular block of still water, filled on the dp lattice, hydrostatic at rest."""
    box: tuple[float, float, float, float] = option(doc="[x0, y0, x1, y1]")
    clip: bool = option(False, doc="drop the part of the box behind walls (e.g. under a beach) instead of failing")


@dataclass(frozen=True)
class Wavemaker:
    """A vertical piston paddle at x0 whose face follows x0 + x_p(t) (tsph.wavemaker)."""
    kind: str = option("none", choices=("none", "regular", "solitary", "csv", "gauge"),
                    doc="regular waves (Biesel), a solitary wave (Goring), a tabulated path, the path that "
                        "makes a measured surface record at the face, or no paddle")
    x0: float = option(0.0, doc="rest position of the paddle face [m] (laid on the nearest line between two "
                                "lattice columns, a multiple of dp: within dp/2)")
    bed_y: float = option(0.0, doc="elevation of the paddle's foot (the bed) [m]")
    height: float = option(1.0, lo=0.0, lo_open=True, hi=1e3, doc="paddle height above bed_y [m]")
    layers: int = option(3, lo=1, hi=10, doc="paddle particle layers behind its face")
    wave_height: float = option(0.1, lo=0.0, lo_open=True, hi=100.0, doc="H [m] (regular, solitary)")
    period: float = option(1.0, lo=0.0, lo_open=True, hi=1e3, doc="T [s] (regular)")
    ramp_periods: float = option(2.0, lo=0.0, hi=100.0, doc="periods over which the motion ramps in")
    absorption: bool = option(True, doc="regular, gauge: active wave absorption at the paddle (Schaffer & Klopman "
                                      "2000): a wave coming back leaves the flume instead of reflecting; the "
                                      "paddle may then travel up to 2.25 times its half stroke each way (regular) "
                                      "or 1.25 times its forward stroke back (gauge, after pulse_end)")
    depth: Optional[float] = option(None, lo=0.0, lo_open=True, doc="still depth at the paddle [m] for the transfer "
                                                                 "function (regular), Goring's path (solitary) or "
                                                                 "the long-wave velocity (gauge); default: the case depth")
    csv: str = option("", doc="csv: path of a 't, x' time series (relative to the case file): the face's "
                            "displacement from x0 [m], positive down the flume; gauge: a 't, eta' surface "
                            "record [s, m] the paddle makes at its face")
    column: str = option("", doc="csv, gauge: the record's column, by its header name (a file of several); "
                               "default: the second column")
    start: Optional[float] = option(None, doc="csv, gauge: the record's time at simulation t = 0 [s] (a laboratory "
                                            "clock); default: its first sample.  A csv paddle starts where the "
                                            "record has it then, the water at its face")
    offset: float = option(0.0, lo=-100.0, hi=100.0, doc="gauge: subtracted from the record [m]: its reading "
                                                         "in still water (a gauge not calibrated to zero)")
    pulse_end: Optional[float] = option(None, doc="gauge: the record's time [s] (its clock, as start) where the "
                                                "incident pulse ends: the paddle follows the record up to it, "
                                                "then stands and absorbs; default: the record's last sample")


@dataclass(frozen=True)
class InitialWave:
    """A wave laid on the still water at t = 0, its surface and velocities from theory
    (tsph.solitary: the Serre-Green-Naghdi solitary wave): what NTHMP benchmark 4 prescribes and the
    propagation benchmark starts from; no paddle needed."""
    kind: str = option("none", choices=("none", "solitary"), doc="'solitary': one solitary wave; 'none': still water")
    height: float = option(0.1, lo=0.0, lo_open=True, hi=100.0, doc="A [m], its crest above the still level")
    crest: float = option(0.0, doc="x of its crest at t = 0 [m]")
    travels: str = option("+x", choices=("+x", "-x"), doc="the direction it travels")
    depth: Optional[float] = option(None, lo=0.0, lo_open=True, doc="the still depth under it [m]; default: the case depth")


@dataclass(frozen=True)
class Geometry:
    walls: tuple[Wall, ...] = option(factory=tuple, doc="the solid boundaries: [[geometry.walls]]")
    water: tuple[Water, ...] = option(factory=tuple, doc="the water at t = 0: [[geometry.water]]")


@dataclass(frozen=True)
class Domain:
    """Where particles may be; leaving it is a failure.  Default: the walls' bounding box
    grown by `margin` on every side and by `headroom` (x its height) above."""
    min: Optional[Point] = option(None, doc="lower left corner [x, y] [m]; default: from the walls")
    max: Optional[Point] = option(None, doc="upper right corner [x, y] [m]; default: from the walls")
    margin: float = option(0.05, lo=0.0, hi=10.0, doc="fraction of the box size added on each side")
    headroom: float = option(0.5, lo=0.0, hi=10.0, doc="fraction of the box height added on top")


@dataclass(frozen=True)
class Probe:
    kind: str = option(choices=("surge_front", "water_height", "velocity_profile", "wave_gauge", "runup"),
                    doc="what it measures; each writes <name>.csv (docs/usage.md)")
    name: str = option("", doc="its file name; default: its kind")
    x: float = option(0.0, doc="wave_gauge, water_height, velocity_profile: station x [m]")
    bed_y: float = option(0.0, doc="surge_front, velocity_profile: bed elevation [m]")
    time: float = option(0.0, lo=0.0, doc="velocity_profile: when to sample [s] (first output at or after)")
    layer: float = option(3.0, lo=0.5, hi=50.0, doc="thickness of the sampled layer [dp]")
    still_level: Optional[float] = option(None, doc="wave_gauge, runup: still water level [m]; default: the top of the water")
    wall: str = option("", doc="runup: name of the wall (the slope) the water runs up")
    method: str = option("top_particle", choices=("top_particle", "edge"),
                       doc="runup: 'top_particle' the highest attached particle near the slope; "
                           "'edge' the up-slope end of the water at least wet_depth deep")
    wet_depth: Optional[float] = option(None, lo=0.0, lo_open=True, hi=1e3,
                                      doc="runup edge: water shallower than this [m], normal to the slope, is "
                                          "not counted (a run-up wire's height above the bed); default: 5 % of "
                                          "the wave maker's wave height (or the [initial_wave]'s)")
    min_neighbours: int = option(3, lo=0, hi=100, doc="runup top_particle: fluid neighbours within 2h a particle needs")


@dataclass(frozen=True)
class Output:
    interval: float = option(0.01, lo=0.0, lo_open=True, hi=1e4, doc="probe/guard interval [s]")
    snapshot_interval: float = option(0.0, lo=0.0, hi=1e4, doc="save the particles every this many simulated "
                                    "seconds (snapshots/, for tsph reanalyse); 0: never")
    vtu_interval: float = option(0.0, lo=0.0, hi=1e4, doc="write the particles for ParaView every this many "
                               "simulated seconds (vtu/*.vtu and run.pvd, tsph.output.paraview); 0: never")
    probes: tuple[Probe, ...] = option(factory=tuple, doc="the gauges: [[output.probes]]")


@dataclass(frozen=True)
class Render:
    """The run's animation (tsph.output.render): fluid coloured by speed, walls and paddle grey."""
    enabled: bool = option(True, doc="write animation.mp4 and poster.png of the run")
    width: int = option(1920, lo=64, hi=7680, doc="largest frame width [px] (rounded up to 16): 1080p players' 1920")
    height: int = option(1080, lo=64, hi=4320, doc="largest frame height [px]; the views keep their aspect")
    interval: float = option(0.0, lo=0.0, hi=1e4, doc="simulated seconds between frames; 0: end_time / 150")
    fps: int = option(25, lo=1, hi=240, doc="frames per second of the MP4")
    speed_max: float = option(0.0, lo=0.0, hi=1e4, doc="top of the colour scale [m/s]; 0: sqrt(g * depth)")
    colormap: str = option("viridis", choices=("viridis", "turbo"), doc="colours of the speed scale")
    view: Optional[tuple[float, float, float, float]] = option(None, doc="[x0, y0, x1, y1] shown; default: every particle")
    zoom: Optional[tuple[float, float, float, float]] = option(None, doc="a zoomed window [x0, y0, x1, y1] drawn under the whole "
                                                              "scene; default for run-up cases: the swash zone (tsph.output.render.swash_view)")
    png_frames: bool = option(False, doc="also write every frame as PNG under frames/")


@dataclass(frozen=True)
class Validation:
    reference: str = option("none", choices=("none", "martin_moyce_1952", "composite_beach_bp5_A", "composite_beach_bp5_B",
                                           "composite_beach_bp5_C", "synolakis_1987"),
                         doc="laboratory data the run is compared with (the dam break's surge front)")
    column_width: float = option(0.146, lo=0.0, lo_open=True, doc="dam-break column width a [m]")
    gate_shift: float = option(0.175, lo=0.0, hi=2.0, doc="customary time shift of the data, in T")


@dataclass(frozen=True)
class Case:
    name: str = option(doc="the case's name: renders/<name>/ and the plots' titles")
    end_time: float = option(lo=0.0, lo_open=True, hi=1e5, doc="simulated time [s]")
    numerics: Numerics = option(doc="[numerics]")
    geometry: Geometry = option(doc="[geometry]: walls and water")
    description: str = option("", doc="free text, shown by `tsph cases`")
    physics: Physics = option(factory=Physics, doc="[physics]")
    friction: Friction = option(factory=Friction, doc="[friction]")
    wavemaker: Wavemaker = option(factory=Wavemaker, doc="[wavemaker]")
    initial_wave: InitialWave = option(factory=InitialWave, doc="[initial_wave]")
    domain: Domain = option(factory=Domain, doc="[domain]")
    output: Output = option(factory=Output, doc="[output]")
    render: Render = option(factory=Render, doc="[render]")
    validation: Validation = option(factory=Validation, doc="[validation]")

    # Derived quantities used by every later stage.
    @property
    def h(self) -> float:
        return self.numerics.h_over_dp * self.numerics.dp

    @property
    def depth(self) -> float:
        """Deepest still water: the height of the tallest water block."""
        return max((w.box[3] - w.box[1] for w in self.geometry.water), default=0.0)

    @property
    def paddle_depth(self) -> float:
        """Still depth at the wave maker, for its transfer function: [wavemaker] depth, else `depth`."""
        return self.wavemaker.depth if self.wavemaker.depth is not None else self.depth

    @property
    def paddle_face(self) -> float:
        """Where the paddle's face stands at t = 0: x0, plus a csv record's displacement at its
        start, rounded to the nearest line between two lattice columns (a multiple of dp), so the
        paddle's first column and the water's stand dp apart, each dp/2 from the face, as on a
        fixed wall (a face between columns left a column empty or the water 0.3 dp from it).  The
        face starts at most dp/2 from where the record has it; the paddle then moves as recorded."""
        from ..wavemaker import start_displacement

        dp = self.numerics.dp
        return round((self.wavemaker.x0 + start_displacement(self.wavemaker)) / dp) * dp

    @property
    def initial_wave_depth(self) -> float:
        """The still depth under an [initial_wave]: its own `depth`, else `depth`."""
        return self.initial_wave.depth if self.initial_wave.depth is not None else self.depth

    @property
    def still_level(self) -> float:
        """Elevation of the still water surface: the highest water block top."""
        return max((w.box[3] for w in self.geometry.water), default=0.0)

    def wall_friction(self, wall: Wall) -> tuple[str, float]:
        """(method, f) of a wall: its own settings, else the case-wide default; f = 0 for none."""
        method = wall.friction.method if wall.friction.method is not None else self.friction.method
        f = wall.friction.f if wall.friction.f is not None else self.friction.f
        return method, (f if method != "none" else 0.0)

    @property
    def c0(self) -> float:
        if self.physics.c0 is not None:
            return self.physics.c0
        return self.physics.coefsound * math.sqrt(max(self.physics.gravity * self.depth, 1e-12))


# ----------------------------------------------------------------------------- entry points
CASES_DIR = Path(__file__).resolve().parents[1] / "cases"  # package data: installed with tsph (pyproject.toml)


def bundled_cases() -> dict[str, Path]:
    """Name -> path of the case files shipped in the package's tsph/cases/ folder."""
    return {p.stem: p for p in sorted(CASES_DIR.glob("*.toml"))}


def bundled_bases() -> list[str]:
    """The names of the shipped bases a case file may extend (tsph/cases/base/)."""
    return sorted(p.stem for p in (CASES_DIR / "base").glob("*.toml"))


def resolve_case_path(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.is_file() or (p.exists() and str(name_or_path) not in bundled_cases()):
        if not p.exists():
            raise CaseError(f"case file {str(p)!r} does not exist")
        return p
    cases = bundled_cases()
    if str(name_or_path) in cases:
        return cases[str(name_or_path)]
    raise CaseError(f"case {str(name_or_path)!r}: no such file or bundled case (bundled: {', '.join(cases) or 'none'})")


# the wave maker's fields each kind does not read
GAUGE_ONLY = ("offset", "pulse_end")
UNUSED_BY_KIND = {"none": ("x0", "bed_y", "height", "layers", "wave_height", "period", "ramp_periods", "absorption",
                           "depth", "csv", "column", "start", *GAUGE_ONLY),
                  "regular": ("csv", "column", "start", *GAUGE_ONLY),
                  "solitary": ("period", "ramp_periods", "absorption", "csv", "column", "start", *GAUGE_ONLY),
                  "csv": ("wave_height", "period", "ramp_periods", "absorption", "depth", *GAUGE_ONLY),
                  "gauge": ("wave_height", "period", "ramp_periods")}


def ignored_fields(case: Case) -> list[str]:
    """A line for each field set away from its default that the chosen mode does not read
    (a value the user may believe is in effect)."""
    lines = []
    wm, defaults = case.wavemaker, Wavemaker()
    for name in UNUSED_BY_KIND[wm.kind]:
        if getattr(wm, name) != getattr(defaults, name):
            lines.append(f"wavemaker.{name} = {getattr(wm, name)!r} is not used with wavemaker.kind = {wm.kind!r}")
    fr = case.friction
    if fr.method == "none" and fr.f > 0:
        lines.append(f"friction.f = {fr.f:g} is not used with friction.method = 'none' (no bed friction)")
    elif fr.method != "none" and fr.f == 0:
        lines.append(f"friction.method = {fr.method!r} with friction.f = 0 is no bed friction")
    return lines + resolution_warnings(case)


TRUSTED_PER_HEIGHT = 5  # particles over the target wave's height below which no run here is trusted
                        # (tsph.estimate's preview floor: its run-ups moved 30-75 % between dp there)


def resolution_warnings(case: Case) -> list[str]:
    """A line for each thing the resolution cannot tell: a wave fewer than TRUSTED_PER_HEIGHT
    particles high, an edge gauge's wet_depth below one particle row; each says what dp would.
    The console prints them before a run, the summary keeps them."""
    lines, dp, wm, iw = [], case.numerics.dp, case.wavemaker, case.initial_wave
    waves = ([("wavemaker.wave_height", wm.wave_height)] if wm.kind in ("regular", "solitary") else []) + \
        ([("initial_wave.height", iw.height)] if iw.kind != "none" else [])
    for field, height in waves:
        if height / dp < TRUSTED_PER_HEIGHT:
            lines.append(f"{field} / numerics.dp = {height / dp:.3g}: a wave fewer than {TRUSTED_PER_HEIGHT} "
                         f"particles high is not resolved, its run-up not to be trusted; "
                         f"numerics.dp <= {height / TRUSTED_PER_HEIGHT:.4g} m would resolve it")
    if iw.kind != "none" and iw.height < 0.5 * dp:
        lines.append(f"initial_wave.height = {iw.height:g} m is below dp / 2 = {0.5 * dp:g} m: no lattice node lies "
                     f"under its crest, so the wave is laid as its velocities alone (half its energy, none of its "
                     f"surface); numerics.dp < {2 * iw.height:.4g} m lays its surface")
    for i, probe in enumerate(case.output.probes):
        if probe.kind == "runup" and probe.method == "edge" and probe.wet_depth is not None and probe.wet_depth < dp:
            lines.append(f"output.probes[{i}].wet_depth = {probe.wet_depth:g} m is below dp = {dp:g} m: one particle "
                         f"row is dp deep, so the edge cannot tell that depth; choose wet_depth >= {dp:g} m, "
                         f"or numerics.dp <= {probe.wet_depth:.4g} m")
    return lines


def _read_tables(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path.name}: not valid TOML: {err}") from None
    except UnicodeDecodeError:
        raise CaseError(f"{path.name}: not a text (UTF-8) file") from None
    except OSError as err:
        raise CaseError(f"case file {str(path)!r}: cannot be read ({err.strerror or err})") from None


EXTENDS_DEPTH = 4  # a case may extend a base that extends another, this deep at most


def merged(base: dict, own: dict) -> dict:
    """`own` over `base`: tables merged key by key, any other value (an array of tables too)
    replaced whole."""
    out = dict(base)
    for key, value in own.items():
        out[key] = merged(base[key], value) if isinstance(value, dict) and isinstance(base.get(key), dict) else value
    return out


def _with_base(raw: dict, path: Path, depth: int = 0) -> dict:
    """The tables of a file that says `extends = BASE` (a bundled base's name, `runup_flume`, or a
    TOML path relative to the file): its own over its base's (`merged`)."""
    base = raw.pop("extends", None)
    if base is None:
        return raw
    if not isinstance(base, str) or depth >= EXTENDS_DEPTH:
        raise CaseError(f"{path.name}: extends = {base!r}: must name a TOML file, at most {EXTENDS_DEPTH} deep")
    bundled = CASES_DIR / "base" / f"{base}.toml"
    base_path = bundled if bundled.is_file() else (path.parent / base).resolve()
    if not base_path.is_file():
        raise CaseError(f"{path.name}: extends = {base!r}: neither a bundled base ({', '.join(bundled_bases())}) "
                        f"nor a file beside it ({base_path})")
    return merged(_with_base(_read_tables(base_path), base_path, depth + 1), raw)


def load_case(name_or_path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Load, override and validate a case: a bundled name (`dambreak`) or a TOML path.  A file
    may extend a base file (`extends`): its tables over the base's."""
    path = resolve_case_path(name_or_path)
    raw = _with_base(_read_tables(path), path)
    wm = raw.get("wavemaker")
    if isinstance(wm, dict) and isinstance(wm.get("csv"), str) and wm["csv"] and not Path(wm["csv"]).is_absolute():
        wm["csv"] = str((path.parent / wm["csv"]).resolve())  # a motion file lives beside its case file
    return case_from_dict(raw, overrides, default_name=path.stem)


def _upgrade(raw: dict) -> None:
    """Fields of earlier versions, so their case files and run folders (case.json) still load:
    a run-up probe's `min_depth` [dp] is the same threshold as wet_depth = min_depth * dp [m]."""
    dp = raw.get("numerics", {}).get("dp") if isinstance(raw.get("numerics"), dict) else None
    probes = raw.get("output", {}).get("probes", []) if isinstance(raw.get("output"), dict) else []
    for probe in probes if isinstance(probes, list) else []:
        if isinstance(probe, dict) and "min_depth" in probe and isinstance(dp, (int, float)):
            depth = probe.pop("min_depth")
            if probe.get("wet_depth") is None and isinstance(depth, (int, float)):
                probe["wet_depth"] = depth * dp


def _check_initial_wave(case: Case) -> None:
    """An initial wave exists (below the breaking limit), lies in the water, and starts a run
    that neither settles first (settling would damp it) nor is zeroed on it."""
    from ..solitary import BREAKING

    iw = case.initial_wave
    if iw.kind == "none":
        return
    depth = case.initial_wave_depth
    if iw.height > BREAKING * depth:
        raise CaseError(f"initial_wave.height = {iw.height:g}: a solitary wave in d = {depth:g} m must be "
                        f"<= {BREAKING * depth:.3g} m (H/d <= {BREAKING}, the breaking limit)")
    lo, hi = min(w.box[0] for w in case.geometry.water), max(w.box[2] for w in case.geometry.water)
    if not lo < iw.crest < hi:
        raise CaseError(f"initial_wave.crest = {iw.crest:g}: must lie over the water, in ({lo:g}, {hi:g}) m")
    if case.numerics.settle > 0:
        raise CaseError(f"numerics.settle = {case.numerics.settle:g}: must be 0 with an initial wave "
                        "(settling would damp the wave before t = 0)")


def case_from_dict(raw: dict, overrides: list[str] | tuple[str, ...] = (), default_name: str = "case") -> Case:
    raw = copy_tables(raw)
    raw.setdefault("name", default_name)
    for text in overrides:
        apply_override(raw, *parse_override(text))
    _upgrade(raw)
    case = build(Case, raw)
    if case.output.interval > case.end_time:
        raise CaseError(f"output.interval = {case.output.interval:g}: must be <= end_time ({case.end_time:g})")
    for key in ("snapshot_interval", "vtu_interval"):
        every = getattr(case.output, key)
        if 0 < every < case.output.interval - 1e-12:
            raise CaseError(f"output.{key} = {every:g}: must be 0 or >= output.interval "
                            f"({case.output.interval:g}); the particles are saved at outputs")
    physics = case.physics
    if physics.wall_relaxation > 0 and physics.boundary != "dbc":
        raise CaseError(f"physics.wall_relaxation = {physics.wall_relaxation:g}: only with physics.boundary = 'dbc' "
                        f"(here {physics.boundary!r}); set it to 0")
    _check_initial_wave(case)
    wm = case.wavemaker
    if wm.kind in ("csv", "gauge") and not Path(wm.csv).is_file():
        raise CaseError(f"wavemaker.csv = {wm.csv!r}: no such file")
    if not case.geometry.water:
        raise CaseError("geometry.water: a case needs at least one water block")
    for i, w in enumerate(case.geometry.water):
        x0, y0, x1, y1 = w.box
        if not (x1 > x0 and y1 > y0):
            raise CaseError(f"geometry.water[{i}].box = {list(w.box)}: needs x1 > x0 and y1 > y0")
    for name in ("view", "zoom"):
        box = getattr(case.render, name)
        if box is not None and not (box[2] > box[0] and box[3] > box[1]):
            raise CaseError(f"render.{name} = {list(box)}: must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0")
    return case

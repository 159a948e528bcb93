"""Piston wave maker: the prescribed paddle motion x_p(t) and its velocity u_p(t).

* regular: first-order waves of height H and period T.  k from the linear dispersion relation
  omega^2 = g k tanh(k d); stroke S from the Biesel transfer function for a piston,
  H/S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd); x_p = (S/2) sin(omega t), ramped in over
  `ramp_periods` periods with r(t) = (1 - cos(pi t / t_r)) / 2, so x_p, u_p and a_p all start at 0.
* solitary: Goring's (1978) method: dx_p/dt = c eta(x_p, t) / (d + eta), eta the solitary wave
  H sech^2(K (c t - x_p - x_0)), K = sqrt(3H / 4d^3), c = sqrt(g (d + H)), started at rest at the
  rest position, 3.8/K + S/2 ahead of the crest (eta/H < 0.002), the stroke S = 2H / (K d) forward.
* csv: any motion from a time series (t [s], x [m]; a column of several by name), from the time
  `start` of its clock on: the monotone cubic through its samples.
* gauge: the paddle that makes a measured surface record eta(t) at its face, NTHMP benchmark 5's
  prescribed forcing (Synolakis et al. 2007, its eq. 2): u_p = eta sqrt(g / (d + eta)), eta the
  record less its calibration `offset`, read where the face has moved to, up to `pulse_end`;
  from then on the paddle absorbs what comes back (AbsorbingMotion with no target wave), so the
  flume's far end seems open.

Positions are evaluated from t, never accumulated, so the paddle does not drift; the absorbing
paddle (AbsorbingMotion) adds a correction that follows the measured surface.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np


def wavenumber(omega: float, depth: float, g: float = 9.81) -> float:
    """k solving omega^2 = g k tanh(k d) (Newton from Fenton & McKee's explicit estimate)."""
    if omega <= 0 or depth <= 0:
        raise ValueError("omega and depth must be positive")
    k0 = omega * omega / g
    k = k0 / math.tanh((k0 * depth) ** 0.75) ** (2.0 / 3.0)
    for _ in range(50):
        t = math.tanh(k * depth)
        f = g * k * t - omega * omega
        df = g * t + g * k * depth * (1.0 - t * t)
        step = f / df
        k -= step
        if abs(step) < 1e-14 * k:
            break
    return k


def biesel_height_to_stroke(kd: float) -> float:
    """H/S of a piston wave maker (Biesel & Suquet 1951): 2 (cosh 2kd - 1) / (sinh 2kd + 2kd)."""
    return 2.0 * (math.cosh(2.0 * kd) - 1.0) / (math.sinh(2.0 * kd) + 2.0 * kd)


def monotone_slopes(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Slopes at the samples for a monotone cubic Hermite interpolant: zero where the secants on
    either side differ in sign (an extremum stays at the sample), else their weighted harmonic
    mean; the secant at each end."""
    dt, secant = np.diff(t), np.diff(x) / np.diff(t)
    u = np.zeros_like(x)
    u[0], u[-1] = secant[0], secant[-1]
    same = secant[:-1] * secant[1:] > 0.0
    w1, w2 = 2.0 * dt[1:] + dt[:-1], dt[1:] + 2.0 * dt[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = (w1 + w2) / (w1 / secant[:-1] + w2 / secant[1:])
    u[1:-1] = np.where(same, mean, 0.0)
    return u


ACCELERATION_STEP = 1e-3  # [s] of the paddle's acceleration's difference: well under any record's sampling


class PistonMotion:
    """x_p(t), u_p(t) of the paddle face relative to its rest position."""

    def position(self, t: float) -> float:
        raise NotImplementedError

    def velocity(self, t: float) -> float:
        raise NotImplementedError

    def acceleration(self, t: float) -> float:
        """du_p/dt, by a central difference of the velocity over ACCELERATION_STEP."""
        return (self.velocity(t + ACCELERATION_STEP) - self.velocity(max(t - ACCELERATION_STEP, 0.0))) / \
            (t + ACCELERATION_STEP - max(t - ACCELERATION_STEP, 0.0))

    @property
    def stroke_range(self) -> tuple[float, float]:
        """How far the paddle goes behind and ahead of its rest position over the run (both >= 0),
        for the domain and the flume's checks."""
        raise NotImplementedError


class RegularMotion(PistonMotion):
    def __init__(self, height: float, period: float, depth: float, g: float = 9.81, ramp_periods: float = 2.0):
        self.omega = 2.0 * math.pi / period
        self.k = wavenumber(self.omega, depth, g)
        self.stroke = height / biesel_height_to_stroke(self.k * depth)
        self.t_ramp = ramp_periods * period

    def ramp(self, t: float) -> tuple[float, float]:
        """The stroke's ramp-in factor r(t) (0 -> 1 over t_ramp, a half cosine) and dr/dt."""
        if self.t_ramp <= 0 or t >= self.t_ramp:
            return 1.0, 0.0
        if t <= 0:
            return 0.0, 0.0
        a = math.pi / self.t_ramp
        return 0.5 * (1.0 - math.cos(a * t)), 0.5 * a * math.sin(a * t)

    def position(self, t: float) -> float:
        r, _ = self.ramp(t)
        return 0.5 * self.stroke * math.sin(self.omega * t) * r

    def velocity(self, t: float) -> float:
        r, dr = self.ramp(t)
        s = 0.5 * self.stroke
        return s * (self.omega * math.cos(self.omega * t) * r + math.sin(self.omega * t) * dr)

    @property
    def stroke_range(self) -> tuple[float, float]:
        return 0.5 * self.stroke, 0.5 * self.stroke


DRIFT_PERIODS = 1.0  # the absorbing correction's displacement returns to 0 over this many periods, and the
                     # mean error is taken over as many: each is a high-pass that leads the wave by
                     # atan(1 / (2 pi DRIFT_PERIODS)) = 9 degrees, and the two cancel the smoothing's lag,
                     # atan(2 pi SMOOTH_PERIODS) = 17 degrees.  Over 4 periods the correction lagged the
                     # returning wave by 13 degrees (22 % of it not absorbed), and a 5 cm mean error
                     # walked the paddle 1.3 m back (tests/test_wavemaker.py, docs/waves.md)
SMOOTH_PERIODS = 0.05  # ... and the measured elevation is smoothed over this fraction of a period
GAUGE_DEPTHS = 0.5  # the surface is read this many depths ahead of the face (the evanescent modes have
                    # decayed to exp(-pi / 2) = 0.2 there)
CORRECTION_LIMIT = 1.25  # ... and held within this fraction of the target's half stroke.  Absorbing a
                         # reflection K_r takes about K_r of it: case 4's frictionless 1:3 beach (K_r 0.97)
                         # peaked at 1.0, and a limit of 0.75 let its waves grow period by period
                         # (docs/waves.md)


class AbsorbingMotion(PistonMotion):
    """A paddle with active absorption: the linear shallow-water absorption of Schaffer & Klopman
    (2000, J. Waterway Port Coastal Ocean Eng. 126(2)), as DualSPHysics' AWAS applies it (Altomare
    et al. 2017, Coastal Eng. 127).  To its base motion's velocity the paddle adds

        u_c = -sqrt(g / d) (eta - eta_0 - eta_T),

    eta the surface elevation measured (`absorb`, after each step) a = GAUGE_DEPTHS d ahead of
    its face, where the evanescent modes have decayed, eta_T the target wave's there, and eta_0
    the gauge's still-water reading (its mean while the base motion is still at rest, before
    `rest_until`; 0 when that is 0), so a wave that comes back to the paddle leaves the flume as
    through an endless one instead of being reflected.  The error is smoothed over `smooth_time`
    (it is read from particles) and its mean over `drift_time` taken off (a mean error would walk
    the paddle away); the correction's own displacement x_c is drawn back to 0 over `drift_time`
    (math.inf: neither) and held within `limit`.  Before `from_time` the paddle follows its base
    motion alone.  Between two calls the correction moves at constant velocity, so the paddle's
    path stays continuous; `state` is what a checkpoint keeps."""

    STATE = 9  # t_c, x_c(t_c), u_c, the smoothed error, its slow mean, the largest |x_c| so far, the
               # time spent at the limit, the still-water readings' sum and count

    def __init__(self, base: PistonMotion, target, depth: float, g: float, smooth_time: float, drift_time: float,
                 limit: float, from_time: float = 0.0, rest_until: float = 0.0):
        self.base, self.eta_target = base, target
        self.gain = math.sqrt(g / depth)
        self.gauge_distance = GAUGE_DEPTHS * depth
        self.smooth_time, self.drift_time, self.limit = smooth_time, drift_time, limit
        self.from_time, self.rest_until = from_time, rest_until
        self.state = np.zeros(self.STATE)

    @classmethod
    def regular(cls, base: RegularMotion, height: float, period: float, depth: float, g: float = 9.81) -> "AbsorbingMotion":
        """Regular waves absorbed from the start: eta_T = (H / 2) r(t) cos(omega t - k a) (the
        progressive mode of Biesel's solution is in phase with the paddle's velocity), smoothed
        over SMOOTH_PERIODS T, the mean and the drift over DRIFT_PERIODS T, held within
        CORRECTION_LIMIT of the half stroke."""
        omega, a = 2.0 * math.pi / period, GAUGE_DEPTHS * depth

        def target(t: float) -> float:
            return 0.5 * height * base.ramp(t)[0] * math.cos(omega * t - base.k * a)

        return cls(base, target, depth, g, SMOOTH_PERIODS * period, DRIFT_PERIODS * period,
                   CORRECTION_LIMIT * 0.5 * base.stroke)

    def _correction(self, t: float) -> float:
        t_c, x_c, u_c = self.state[:3]
        return x_c + u_c * (t - t_c)

    def position(self, t: float) -> float:
        return self.base.position(t) + self._correction(t)

    def velocity(self, t: float) -> float:
        return self.base.velocity(t) + self.state[2]

    def absorb(self, t: float, eta: float) -> None:
        """Take the elevation eta measured at the paddle's gauge at time t (NaN: no water there)."""
        t_c, _, u_c, err, mean, peak, at_limit, rest_sum, rest_n = np.pad(self.state, (0, self.STATE - len(self.state)))
        if t < self.rest_until and math.isfinite(eta):
            rest_sum, rest_n = rest_sum + eta, rest_n + 1
        if t < self.from_time:
            self.state = np.array([t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rest_sum, rest_n])
            return
        x_c = self._correction(t)
        dt = max(t - t_c, 0.0)
        if math.isfinite(eta):
            zero = rest_sum / rest_n if rest_n else 0.0
            err += (1.0 - math.exp(-dt / self.smooth_time)) * (eta - zero - self.eta_target(t) - err)
            mean += (1.0 - math.exp(-dt / self.drift_time)) * (err - mean)
            u_c = -self.gain * (err - mean) - x_c / self.drift_time
        if abs(x_c) >= self.limit and u_c * x_c > 0.0:  # at the limit: no further out
            u_c = 0.0
            at_limit += dt
        self.state = np.array([t, x_c, u_c, err, mean, max(peak, abs(x_c)), at_limit, rest_sum, rest_n])

    def report(self) -> dict:
        """How hard the absorber worked: its largest correction against the limit, and how long it
        was held there (a reflection it could not absorb)."""
        return {"correction_limit_m": self.limit, "largest_correction_m": float(self.state[5]),
                "time_at_limit_s": float(self.state[6])}

    @property
    def stroke_range(self) -> tuple[float, float]:
        behind, ahead = self.base.stroke_range
        return behind + self.limit, ahead + self.limit


class MonotoneCubic:
    """The monotone cubic Hermite interpolant through samples (t_i, x_i) (Fritsch & Carlson 1980,
    with the weighted harmonic mean slopes of Fritsch & Butland 1984): continuous with its
    derivative, and never past the samples (an extremum stays at a sample); constant before the
    first sample and after the last."""

    def __init__(self, t: np.ndarray, x: np.ndarray):
        self.t, self.x = np.asarray(t, float), np.asarray(x, float)
        if len(self.t) < 2 or np.any(np.diff(self.t) <= 0):
            raise ValueError("time series needs at least two samples with increasing t")
        self.u = monotone_slopes(self.t, self.x)

    def _segment(self, t: float) -> tuple[int, float, float] | None:
        """(k, s, dt): t in [t_k, t_k+1] at s in [0, 1]; None outside the record."""
        if not self.t[0] <= t <= self.t[-1]:
            return None
        k = min(int(np.searchsorted(self.t, t, side="right")) - 1, len(self.t) - 2)
        dt = self.t[k + 1] - self.t[k]
        return k, (t - self.t[k]) / dt, dt

    def __call__(self, t: float) -> float:
        seg = self._segment(t)
        if seg is None:
            return float(self.x[0] if t < self.t[0] else self.x[-1])
        k, s, dt = seg
        s2, s3 = s * s, s * s * s
        return float((2 * s3 - 3 * s2 + 1) * self.x[k] + (s3 - 2 * s2 + s) * dt * self.u[k]
                     + (3 * s2 - 2 * s3) * self.x[k + 1] + (s3 - s2) * dt * self.u[k + 1])

    def derivative(self, t: float) -> float:
        seg = self._segment(t)
        if seg is None:
            return 0.0
        k, s, dt = seg
        s2 = s * s
        return float(6 * (s2 - s) * (self.x[k] - self.x[k + 1]) / dt + (3 * s2 - 4 * s + 1) * self.u[k]
                     + (3 * s2 - 2 * s) * self.u[k + 1])


class TabulatedMotion(PistonMotion):
    """A motion given as samples (t_i, x_i): their monotone cubic (MonotoneCubic), so the
    paddle's velocity is the derivative of its position and continuous, and the paddle never goes
    past the samples (a record that only pushes, only pushes; the stroke is the samples'); at rest
    before the first sample and after the last."""

    def __init__(self, t: np.ndarray, x: np.ndarray):
        self.curve = MonotoneCubic(t, x)
        self.t, self.x = self.curve.t, self.curve.x

    def position(self, t: float) -> float:
        return self.curve(t)

    def velocity(self, t: float) -> float:
        return self.curve.derivative(t)

    @property
    def stroke_range(self) -> tuple[float, float]:
        return max(0.0, -float(self.x.min())), max(0.0, float(self.x.max()))

    @classmethod
    def from_csv(cls, path: str | Path, column: str = "", start: float | None = None) -> "TabulatedMotion":
        """The record's `column` (default: its second) from time `start` (default: its first
        sample) on, as a motion from t = 0 relative to where the record has the paddle then
        (`start_displacement`): the solver moves the paddle's particles from where they are laid."""
        t, x = read_record(path, column)
        start = float(t[0]) if start is None else start
        return cls(t - start, x - float(np.interp(start, t, x)))


def read_record(path: str | Path, column: str = "") -> tuple[np.ndarray, np.ndarray]:
    """(t, x) of a paddle record: the first column and `column` by its header name (default:
    the second).  Lines starting with '#' are comments; a header line of names is optional."""
    skip, header = _header(path)
    rows = []
    with open(path) as fh:
        for number, line in enumerate(fh, start=1):
            if number <= skip or not line.strip() or line.startswith("#"):
                continue
            try:
                rows.append([float(v) for v in line.split(",")])
            except ValueError:
                raise ValueError(f"line {number}: {line.strip()!r} is not a row of numbers") from None
    if not rows or len({len(r) for r in rows}) != 1:
        raise ValueError("needs rows of the same number of columns" if rows else "no data rows")
    data = np.array(rows, dtype=float)
    if column:
        names = [h.split("[")[0].strip() for h in header]
        if column not in names and column not in header:
            raise ValueError(f"no column {column!r} (columns: {', '.join(names) or 'no header'})")
        j = names.index(column) if column in names else header.index(column)
    else:
        j = 1
    return data[:, 0], data[:, j]


def _header(path) -> tuple[int, list[str]]:
    """(lines before the data, the column names): the first line that is no comment holds the
    names unless it holds numbers."""
    with open(path) as fh:
        for n, line in enumerate(fh):
            if not line.startswith("#"):
                break
        else:
            return 0, []
    cells = [c.strip() for c in line.split(",")]
    try:
        float(cells[0])
        return n, []
    except ValueError:
        return n + 1, cells


def start_displacement(spec) -> float:
    """Where a csv record has the paddle at its start, relative to x0 (0 for every other kind):
    the paddle and the water are laid there."""
    return _record_at(spec.csv, spec.column, spec.start) if spec.kind == "csv" else 0.0


@functools.lru_cache(maxsize=16)
def _record_at(path: str, column: str, start: float | None) -> float:
    try:
        t, x = read_record(path, column)
    except (OSError, ValueError, IndexError):
        return 0.0  # make_motion reports the bad record
    return float(np.interp(t[0] if start is None else start, t, x))


def solitary_motion(height: float, depth: float, duration: float, g: float = 9.81, samples: int = 20001) -> TabulatedMotion:
    """Goring's solitary-wave paddle path, integrated with RK4 and tabulated."""
    K = math.sqrt(3.0 * height / (4.0 * depth**3))
    c = math.sqrt(g * (depth + height))
    stroke = 2.0 * height / (K * depth)
    x0 = 0.5 * stroke + 3.8 / K  # wave crest passes the paddle's mid-stroke at t = x0 / c

    def rate(t, x):
        eta = height / math.cosh(K * (c * t - x - x0)) ** 2
        return c * eta / (depth + eta)

    t = np.linspace(0.0, duration, samples)
    return TabulatedMotion(t, integrate_path(rate, t))  # from the rest position forward: the water never sees a gap open


def integrate_path(rate, t: np.ndarray) -> np.ndarray:
    """x(t_i) of dx/dt = rate(t, x), x(t_0) = 0, by RK4 from sample to sample."""
    x = np.empty_like(t)
    x[0] = 0.0
    for i in range(1, len(t)):
        h, ti, xi = t[i] - t[i - 1], t[i - 1], x[i - 1]
        k1 = rate(ti, xi)
        k2 = rate(ti + h / 2, xi + h / 2 * k1)
        k3 = rate(ti + h / 2, xi + h / 2 * k2)
        k4 = rate(ti + h, xi + h * k3)
        x[i] = xi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


FORCING_STEP = 1e-3  # [s] a gauge record's velocity is integrated to the paddle's path at this step
PULSE_SMOOTH_DEPTHS = 1.0  # a gauge-forced paddle's absorber smooths its error over this many sqrt(d/g)
                           # (0.15 s in the composite beach's 0.218 m: its pulses last 1-3 s)
REST_FRACTION = 0.01  # ... and reads the still level at its gauge while the record is below this share
                      # of its peak, before the pulse (the water's compression lowers it by ~d/200)


def gauge_motion(t: np.ndarray, eta: np.ndarray, depth: float, g: float, pulse_end: float,
                 absorption: bool = True) -> PistonMotion:
    """The piston that makes, at its face, the surface record eta(t) of a gauge at its rest
    position (t from the run's start, eta from the still level), as NTHMP benchmark 5 prescribes
    the forcing (Synolakis et al. 2007, its eq. 2): the long-wave velocity of a wave travelling
    down the flume, u_p = eta_f sqrt(g / (d + eta_f)).  The face has moved x_p down the flume, so
    the wave it makes is the one the gauge saw x_p / c earlier, eta_f(t) = eta(t - x_p / c), c =
    sqrt(g (d + max eta)) the pulse's celerity (without it the face makes the wave too short:
    the path 80 % of a solitary wave's volume / d at H/d = 0.3, 64 % at 0.7, instead of 95 % and
    91 %).  eta is the monotone cubic through the samples; the path is integrated with RK4 every
    FORCING_STEP up to pulse_end, at rest after.  With `absorption` the paddle absorbs from
    pulse_end on (no target wave: all that comes back leaves), its correction held within
    CORRECTION_LIMIT of the forward stroke."""
    curve = MonotoneCubic(t, eta)  # no overshoot between the samples
    peak = float(np.max(np.abs(eta)))
    celerity = math.sqrt(g * (depth + float(np.max(eta))))

    def rate(tt: float, x: float) -> float:
        level = curve(tt - x / celerity)
        return level * math.sqrt(g / (depth + level))

    fine = np.arange(0.0, pulse_end + 0.5 * FORCING_STEP, FORCING_STEP)
    base = TabulatedMotion(fine, integrate_path(rate, fine))
    if not absorption:
        return base
    rising = np.nonzero(np.abs(eta) > REST_FRACTION * peak)[0]
    rest_until = max(0.0, float(t[rising[0]])) if len(rising) else 0.0
    limit = CORRECTION_LIMIT * max(base.stroke_range)
    return AbsorbingMotion(base, lambda _t: 0.0, depth, g, PULSE_SMOOTH_DEPTHS * math.sqrt(depth / g), math.inf,
                           limit, from_time=pulse_end, rest_until=rest_until)


def motion_for(case) -> PistonMotion | None:
    """The paddle motion of a validated case (its wave maker, the still depth at the paddle)."""
    return make_motion(case.wavemaker, case.paddle_depth, case.physics.gravity, case.end_time)


def make_motion(spec, depth: float, g: float, end_time: float) -> PistonMotion | None:
    """The motion a case's [wavemaker] section asks for (None when there is no wave maker)."""
    from .errors import CaseError

    try:
        return _make_motion(spec, depth, g, end_time)
    except (ZeroDivisionError, OverflowError, FloatingPointError) as err:  # extreme but in-range values
        raise CaseError(f"wavemaker: no {spec.kind} wave for H = {spec.wave_height:g} m, T = {spec.period:g} s, "
                        f"d = {depth:g} m, g = {g:g} m/s^2 ({err})") from None


def _make_motion(spec, depth: float, g: float, end_time: float) -> PistonMotion | None:
    from .errors import CaseError

    if spec.kind == "none":
        return None
    if spec.kind == "regular":
        k = wavenumber(2.0 * math.pi / spec.period, depth, g)
        limit = 0.142 * (2.0 * math.pi / k) * math.tanh(k * depth)  # Miche (1944): H/L <= 0.142 tanh kd
        if spec.wave_height > limit:
            raise CaseError(f"wavemaker.wave_height = {spec.wave_height:g}: no such regular wave at T = {spec.period:g} s "
                            f"in d = {depth:g} m; it must be <= {limit:.3g} m (Miche's breaking limit)")
        motion = RegularMotion(spec.wave_height, spec.period, depth, g, spec.ramp_periods)
        return AbsorbingMotion.regular(motion, spec.wave_height, spec.period, depth, g) if spec.absorption else motion
    if spec.kind == "solitary":
        if spec.wave_height > 0.78 * depth:
            raise CaseError(f"wavemaker.wave_height = {spec.wave_height:g}: a solitary wave in d = {depth:g} m "
                            f"must be <= {0.78 * depth:.3g} m (H/d <= 0.78, the breaking limit)")
        return solitary_motion(spec.wave_height, depth, end_time, g)
    if spec.kind == "gauge":
        return _gauge(spec, depth, g, end_time)
    try:
        motion = TabulatedMotion.from_csv(spec.csv, spec.column, spec.start)
    except (OSError, ValueError, IndexError) as err:
        raise CaseError(f"wavemaker.csv = {spec.csv!r}: not a 't, x' time series ({err})") from None
    if motion.t[-1] <= 0.0:
        raise CaseError(f"wavemaker.start = {spec.start:g}: must be before the record's last sample "
                        f"({motion.t[-1] + spec.start:g} s)")
    return motion


def _gauge(spec, depth: float, g: float, end_time: float) -> PistonMotion:
    """A [wavemaker] kind = "gauge" section's motion, its record checked."""
    from .errors import CaseError

    try:
        t, eta = read_record(spec.csv, spec.column)
        if len(t) < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("needs at least two samples with increasing t")
    except (OSError, ValueError, IndexError) as err:
        raise CaseError(f"wavemaker.csv = {spec.csv!r}: not a 't, eta' surface record ({err})") from None
    start = float(t[0]) if spec.start is None else spec.start
    end = float(t[-1]) if spec.pulse_end is None else spec.pulse_end
    if not t[0] <= start < t[-1]:
        raise CaseError(f"wavemaker.start = {start:g}: must lie in the record, [{t[0]:g}, {t[-1]:g}) s")
    if not start < end <= t[-1]:
        raise CaseError(f"wavemaker.pulse_end = {end:g}: must lie after wavemaker.start ({start:g} s) and within "
                        f"the record (to {t[-1]:g} s)")
    eta = eta - spec.offset
    if np.min(eta) <= -depth:
        raise CaseError(f"wavemaker.offset = {spec.offset:g}: the record less it falls to {np.min(eta):g} m, below "
                        f"the bed (the still depth is {depth:g} m); it must stay > -{depth:g} m")
    return gauge_motion(t - start, eta, depth, g, end - start, spec.absorption)

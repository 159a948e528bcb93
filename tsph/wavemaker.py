"""Piston wave maker: the prescribed paddle motion x_p(t) and its velocity u_p(t).

* regular: first-order waves of height H and period T.  k from the linear dispersion relation
  omega^2 = g k tanh(k d); stroke S from the Biesel transfer function for a piston,
  H/S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd); x_p = (S/2) sin(omega t), ramped in over
  `ramp_periods` periods with r(t) = (1 - cos(pi t / t_r)) / 2, so x_p, u_p and a_p all start at 0.
* solitary: Goring's (1978) method: dx_p/dt = c eta(x_p, t) / (d + eta), eta the solitary wave
  H sech^2(K (c t - x_p - x_0)), K = sqrt(3H / 4d^3), c = sqrt(g (d + H)), started at rest at the
  rest position, 3.8/K + S/2 ahead of the crest (eta/H < 0.002), the stroke S = 2H / (K d) forward.
* csv: any motion from a time series (t [s], x [m]; a column of several by name), from the time
  `start` of its clock on; velocity by central differences.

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
    """A regular-wave paddle with active absorption: the linear shallow-water absorption of
    Schaffer & Klopman (2000, J. Waterway Port Coastal Ocean Eng. 126(2)), as DualSPHysics' AWAS
    applies it (Altomare et al. 2017, Coastal Eng. 127).  To its target velocity the paddle adds

        u_c = -sqrt(g / d) (eta - eta_T),   eta_T = (H / 2) r(t) cos(omega t - k a),

    eta the surface elevation measured (`absorb`, after each step) a = GAUGE_DEPTHS d ahead of
    its face, where the evanescent modes have decayed, and eta_T the target wave's there (the
    progressive mode of Biesel's solution is in phase with the paddle's velocity), so a wave that
    comes back to the paddle leaves the flume as through an endless one instead of being
    reflected.  The error is smoothed over SMOOTH_PERIODS T (it is read from particles) and its
    mean over DRIFT_PERIODS T taken off (a mean error would walk the paddle away); the
    correction's own displacement x_c is drawn back to 0 over DRIFT_PERIODS T and held within
    CORRECTION_LIMIT of the target's half stroke.  Between two calls the correction moves at
    constant velocity, so the paddle's path stays continuous; `state` is what a checkpoint keeps."""

    def __init__(self, base: RegularMotion, height: float, period: float, depth: float, g: float = 9.81):
        self.base = base
        self.gain = math.sqrt(g / depth)
        self.gauge_distance = GAUGE_DEPTHS * depth
        self.half_height, self.omega = 0.5 * height, 2.0 * math.pi / period
        self.drift_time, self.smooth_time = DRIFT_PERIODS * period, SMOOTH_PERIODS * period
        self.limit = CORRECTION_LIMIT * 0.5 * base.stroke
        self.state = np.zeros(7)  # t_c, x_c(t_c), u_c, the smoothed error, its slow mean,
                                  # the largest |x_c| so far, the time spent at the limit

    def eta_target(self, t: float) -> float:
        """The target wave at `gauge_distance` from the face: (H/2) r(t) cos(omega t - k a)."""
        return self.half_height * self.base.ramp(t)[0] * math.cos(self.omega * t - self.base.k * self.gauge_distance)

    def _correction(self, t: float) -> float:
        t_c, x_c, u_c = self.state[:3]
        return x_c + u_c * (t - t_c)

    def position(self, t: float) -> float:
        return self.base.position(t) + self._correction(t)

    def velocity(self, t: float) -> float:
        return self.base.velocity(t) + self.state[2]

    def absorb(self, t: float, eta: float) -> None:
        """Take the elevation eta measured at the paddle's gauge at time t (NaN: no water there)."""
        t_c, _, u_c, err, mean, peak, at_limit = np.pad(self.state, (0, 7 - len(self.state)))  # 5: older checkpoints
        x_c = self._correction(t)
        dt = max(t - t_c, 0.0)
        if math.isfinite(eta):
            err += (1.0 - math.exp(-dt / self.smooth_time)) * (eta - self.eta_target(t) - err)
            mean += (1.0 - math.exp(-dt / self.drift_time)) * (err - mean)
            u_c = -self.gain * (err - mean) - x_c / self.drift_time
        if abs(x_c) >= self.limit and u_c * x_c > 0.0:  # at the limit: no further out
            u_c = 0.0
            at_limit += dt
        self.state = np.array([t, x_c, u_c, err, mean, max(peak, abs(x_c)), at_limit])

    def report(self) -> dict:
        """How hard the absorber worked: its largest correction against the limit, and how long it
        was held there (a reflection it could not absorb)."""
        return {"correction_limit_m": self.limit, "largest_correction_m": float(self.state[5]),
                "time_at_limit_s": float(self.state[6])}

    @property
    def stroke_range(self) -> tuple[float, float]:
        return 0.5 * self.base.stroke + self.limit, 0.5 * self.base.stroke + self.limit


class TabulatedMotion(PistonMotion):
    """A motion given as samples (t_i, x_i): the monotone cubic Hermite interpolant through them
    (Fritsch & Carlson 1980, with the weighted harmonic mean slopes of Fritsch & Butland 1984),
    so the paddle's velocity is the derivative of its position and continuous, and the paddle
    never goes past the samples (a record that only pushes, only pushes; the stroke is the
    samples'); at rest before the first sample and after the last."""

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

    def position(self, t: float) -> float:
        seg = self._segment(t)
        if seg is None:
            return float(self.x[0] if t < self.t[0] else self.x[-1])
        k, s, dt = seg
        s2, s3 = s * s, s * s * s
        return float((2 * s3 - 3 * s2 + 1) * self.x[k] + (s3 - 2 * s2 + s) * dt * self.u[k]
                     + (3 * s2 - 2 * s3) * self.x[k + 1] + (s3 - s2) * dt * self.u[k + 1])

    def velocity(self, t: float) -> float:
        seg = self._segment(t)
        if seg is None:
            return 0.0
        k, s, dt = seg
        s2 = s * s
        return float(6 * (s2 - s) * (self.x[k] - self.x[k + 1]) / dt + (3 * s2 - 4 * s + 1) * self.u[k]
                     + (3 * s2 - 2 * s) * self.u[k + 1])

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
    x = np.empty_like(t)
    x[0] = 0.0
    for i in range(1, samples):
        h, ti, xi = t[i] - t[i - 1], t[i - 1], x[i - 1]
        k1 = rate(ti, xi)
        k2 = rate(ti + h / 2, xi + h / 2 * k1)
        k3 = rate(ti + h / 2, xi + h / 2 * k2)
        k4 = rate(ti + h, xi + h * k3)
        x[i] = xi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return TabulatedMotion(t, x)  # from the rest position forward: the water never sees a gap open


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
        return AbsorbingMotion(motion, spec.wave_height, spec.period, depth, g) if spec.absorption else motion
    if spec.kind == "solitary":
        if spec.wave_height > 0.78 * depth:
            raise CaseError(f"wavemaker.wave_height = {spec.wave_height:g}: a solitary wave in d = {depth:g} m "
                            f"must be <= {0.78 * depth:.3g} m (H/d <= 0.78, the breaking limit)")
        return solitary_motion(spec.wave_height, depth, end_time, g)
    try:
        motion = TabulatedMotion.from_csv(spec.csv, spec.column, spec.start)
    except (OSError, ValueError, IndexError) as err:
        raise CaseError(f"wavemaker.csv = {spec.csv!r}: not a 't, x' time series ({err})") from None
    if motion.t[-1] <= 0.0:
        raise CaseError(f"wavemaker.start = {spec.start:g}: must be before the record's last sample "
                        f"({motion.t[-1] + spec.start:g} s)")
    return motion

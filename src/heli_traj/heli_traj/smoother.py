"""The paper's "smoothing function": waypoints with speeds to a smooth commanded path.

Geometry: a C2 cubic spline through the waypoints (NED), parameterised by chord
length, with its end tangents clamped to the first and last chords. Timing: the
path is re-parameterised by arc length and flown with a speed that changes with a
C1 smoothstep between the waypoint speeds, so that position, velocity and
acceleration are continuous in time. Heading is along track. Before t = 0 and after
the end the path continues straight along its end tangents at the end speeds.

A single waypoint is a hover hold at that point with the given heading.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.integrate import cumulative_simpson
from scipy.interpolate import CubicSpline


@dataclass(frozen=True)
class PathSample:
    """Commanded path at one time: t [s]; p [m; NED]; v [m/s; NED]; a [m/s^2; NED];
    psi: heading [rad] (along track, or the hold heading in hover)."""

    t: float
    p: tuple[float, float, float]
    v: tuple[float, float, float]
    a: tuple[float, float, float]
    psi: float


def _smooth(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s)


class Path:
    """A smooth commanded path through waypoints.

    waypoints_N: (k, 3) positions [m; NED]; speeds: (k,) [m/s], all > 0 when k > 1;
    hold_heading: heading of a single-waypoint (hover) path [rad].
    """

    def __init__(self, waypoints_N: Sequence[Sequence[float]], speeds: Sequence[float],
                 hold_heading: float = 0.0, samples_per_metre: float = 2.0):
        W = np.asarray(waypoints_N, dtype=float)
        V = np.asarray(speeds, dtype=float)
        if W.ndim != 2 or W.shape[1] != 3 or W.shape[0] < 1:
            raise ValueError(f'waypoints must be (k, 3), got shape {W.shape}')
        if V.shape != (W.shape[0],):
            raise ValueError(f'need one speed per waypoint, got {V.shape} for {W.shape[0]}')
        if not (np.all(np.isfinite(W)) and np.all(np.isfinite(V))):
            raise ValueError('waypoints and speeds must be finite')
        self.hold_heading = float(hold_heading)
        self.waypoints = W
        self.speeds = V
        if W.shape[0] == 1:
            self.duration = 0.0
            self._static = True
            return
        self._static = False
        if np.any(V <= 0.0):
            raise ValueError('speeds must be > 0 on a path with more than one waypoint')
        chords = np.linalg.norm(np.diff(W, axis=0), axis=1)
        if np.any(chords < 1e-6):
            raise ValueError('consecutive waypoints must be distinct')
        lam = np.concatenate(([0.0], np.cumsum(chords)))
        d0 = (W[1] - W[0]) / chords[0]
        d1 = (W[-1] - W[-2]) / chords[-1]
        self._spline = CubicSpline(lam, W, bc_type=((1, d0), (1, d1)))
        self._d1 = self._spline.derivative(1)
        self._d2 = self._spline.derivative(2)
        n = max(200, int(lam[-1] * samples_per_metre) + 1)
        n += (n + 1) % 2  # odd count: Simpson's rule
        lg = np.linspace(0.0, lam[-1], n)
        speed_lam = np.linalg.norm(self._d1(lg), axis=1)
        sg = cumulative_simpson(speed_lam, x=lg, initial=0.0)
        self._lam_of_s = CubicSpline(sg, lg)
        self.length = float(sg[-1])
        self._s_knots = np.interp(lam, lg, sg)
        self._s_knots[0], self._s_knots[-1] = 0.0, self.length
        inv_v = 1.0 / self._speed(sg)[0]
        tg = cumulative_simpson(inv_v, x=sg, initial=0.0)
        self._s_of_t = CubicSpline(tg, sg)
        self.duration = float(tg[-1])

    def _speed(self, s):
        """Speed [m/s] and dV/ds [1/s] at arc length s [m]."""
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(self._s_knots, s, side='right') - 1, 0, len(self._s_knots) - 2)
        s0, s1 = self._s_knots[i], self._s_knots[i + 1]
        h, dh = _smooth((s - s0) / (s1 - s0))
        dv = self.speeds[i + 1] - self.speeds[i]
        return self.speeds[i] + dv * h, dv * dh / (s1 - s0)

    def sample_many(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The commanded path at many times [s]: (p (n,3) [m; NED], v (n,3) [m/s; NED],
        a (n,3) [m/s^2; NED], psi (n,) [rad])."""
        t = np.atleast_1d(np.asarray(times, dtype=float))
        n = t.size
        if self._static:
            p = np.tile(self.waypoints[0], (n, 1))
            z = np.zeros((n, 3))
            return p, z, z.copy(), np.full(n, self.hold_heading)
        tc = np.clip(t, 0.0, self.duration)
        s = np.clip(self._s_of_t(tc), 0.0, self.length)
        lam = self._lam_of_s(s)
        p = self._spline(lam)
        d1 = self._d1(lam)
        d2 = self._d2(lam)
        n1 = np.linalg.norm(d1, axis=1)
        T = d1 / n1[:, None]
        kappa = (d2 - np.sum(d2 * T, axis=1)[:, None] * T) / (n1 * n1)[:, None]
        speed, dvds = self._speed(s)
        v = speed[:, None] * T
        a = (speed * dvds)[:, None] * T + (speed * speed)[:, None] * kappa
        outside = (t < 0.0) | (t > self.duration)
        if np.any(outside):
            # straight continuation along the end tangent at the end speed
            p = p + v * (t - tc)[:, None]
            a = np.where(outside[:, None], 0.0, a)
        psi = np.arctan2(v[:, 1], v[:, 0])
        return p, v, a, psi

    def sample(self, t: float) -> PathSample:
        """The commanded path at time t [s]."""
        p, v, a, psi = self.sample_many([t])
        return PathSample(float(t), tuple(map(float, p[0])), tuple(map(float, v[0])),
                          tuple(map(float, a[0])), float(psi[0]))


@dataclass(frozen=True)
class Horizon:
    """A short run of future path samples, published by the trajectory tick at stamp t0.

    times [s]; p (n,3) [m; NED]; v (n,3) [m/s; NED]; a (n,3) [m/s^2; NED]; psi (n,) [rad].
    """

    times: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    psi: np.ndarray


def make_horizon(path: Path, t0: float, n: int, dt: float) -> Horizon:
    """Sample the path at t0 + k dt, k = 0..n-1 [s]."""
    times = t0 + dt * np.arange(n)
    p, v, a, psi = path.sample_many(times)
    return Horizon(times, p, v, a, np.unwrap(psi))


def interpolate(h: Horizon, t: float) -> PathSample:
    """The commanded path at t [s] from a horizon: exact at sample times, quintic Hermite
    (position, velocity, acceleration matched at both ends) between them; heading linear.
    Raises ValueError outside the horizon (a stale horizon must be noticed)."""
    times = h.times
    if not times[0] - 1e-12 <= t <= times[-1] + 1e-12:
        raise ValueError(f't = {t} s is outside the horizon [{times[0]}, {times[-1]}] s')
    j = int(np.searchsorted(times, t, side='right')) - 1
    j = min(max(j, 0), len(times) - 1)
    if abs(t - times[j]) <= 1e-12 or j == len(times) - 1:
        return PathSample(t, tuple(h.p[j]), tuple(h.v[j]), tuple(h.a[j]), float(h.psi[j]))
    T = times[j + 1] - times[j]
    s = (t - times[j]) / T
    # quintic Hermite basis (value, first and second derivative, in s)
    s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
    H = np.array([
        [1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5, 0.5 * (s2 - 3 * s3 + 3 * s4 - s5),
         10 * s3 - 15 * s4 + 6 * s5, -4 * s3 + 7 * s4 - 3 * s5, 0.5 * (s3 - 2 * s4 + s5)],
        [-30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4, s - 4.5 * s2 + 6 * s3 - 2.5 * s4,
         30 * s2 - 60 * s3 + 30 * s4, -12 * s2 + 28 * s3 - 15 * s4, 1.5 * s2 - 4 * s3 + 2.5 * s4],
        [-60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3, 1 - 9 * s + 18 * s2 - 10 * s3,
         60 * s - 180 * s2 + 120 * s3, -24 * s + 84 * s2 - 60 * s3, 3 * s - 12 * s2 + 10 * s3],
    ])
    Y = np.vstack((h.p[j], T * h.v[j], T * T * h.a[j], h.p[j + 1], T * h.v[j + 1], T * T * h.a[j + 1]))
    P = H @ Y
    psi = float(h.psi[j] + s * (h.psi[j + 1] - h.psi[j]))
    return PathSample(t, tuple(P[0]), tuple(P[1] / T), tuple(P[2] / (T * T)), psi)

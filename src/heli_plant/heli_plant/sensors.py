"""The flight-control computer's sensors simulated from the plant's true state: an IMU
(rate gyros and accelerometers), a GNSS receiver, a barometer and a magnetometer, each
with its noise, biases and (GNSS) latency, seeded and reproducible. numpy, and numba for
the IMU's arithmetic (heli_common.jit). Their figures, schedule and samples:
heli_common.sensors.

IMU samples are interval means over the plant step that ends at their stamp, as a
delta-angle / delta-velocity IMU gives them: the rate ``(w(t - dt) + w(t)) / 2`` and the
specific force ``L_BI_mid ((v(t) - v(t - dt)) / dt - g)`` at the cg (the mean inertial
acceleration over the step, exact whatever the plant model; the attitude the mean of the
two ends), moved to the IMU's lever arm r: ``+ alpha x r + w x (w x r)`` with alpha the
step's mean angular acceleration. Then, per axis, ``(1 + s) * true + b + n``: s a scale
factor error drawn once, b a turn-on bias drawn once plus a random walk (density K =
bias instability / sqrt(100 s)), n white noise of the noise density N (sigma N /
sqrt(dt) for a mean over dt). The GNSS position and velocity errors are white, per axis;
the barometer's pressure and the magnetometer's field errors too.
"""
from __future__ import annotations

import math

import numpy as np
from numba import types

from heli_common.geodesy import isa_pressure
from heli_common.jit import F64, as_floats, compiled, floats
from heli_common.rotations import L_BI
from heli_common.scenario import Fault
from heli_common.sensors import GnssFix, ImuSample, Readings, Schedule, SensorSpec
from heli_common.state import ATT, RATES, VEL, D

_NAN3 = (math.nan, math.nan, math.nan)
_V3 = floats(3)
_P, _V, _A = RATES.start, VEL.start, ATT.start  # where the rates, velocity, attitude start
assert (_V, _A, _P) == (3, 6, 9)  # (_imu_truth takes them as one block, x[3:12])
#: IMU noise draws made at a time (the stream is the same whatever the block)
_BLOCK = 2048


@compiled(_V3(F64, F64, F64, F64, F64, F64))
def _to_body(phi: float, theta: float, psi: float, a0: float, a1: float,
             a2: float) -> tuple[float, float, float]:
    """L_BI(phi, theta, psi) @ (a0, a1, a2): NED components to FRD (plain floats)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    h = cp * a0 + sp * a1  # along the heading
    c = -sp * a0 + cp * a1  # across it
    z = st * h + ct * a2
    return ct * h - st * a2, cf * c + sf * z, -sf * c + cf * z


@compiled(_V3(_V3, _V3))
def _cross(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@compiled(types.Tuple((_V3, _V3))(floats(9), floats(9), F64, F64, _V3))
def _imu_truth(y_prev, y, dt, g, r):
    """SensorSuite.imu_truth's arithmetic, compiled (heli_common.jit): y_prev and y the
    states' velocity [m/s; NED], Euler angles [rad] and rates [rad/s; FRD] (x[3:12]) at the
    step's start and end, dt [s], g [m/s^2], r the lever arm [m; FRD]."""
    V, A, P, Q, R = 0, 3, 6, 7, 8
    inv = 1.0 / dt
    w = (0.5 * (y_prev[P] + y[P]), 0.5 * (y_prev[Q] + y[Q]), 0.5 * (y_prev[R] + y[R]))
    alpha = ((y[P] - y_prev[P]) * inv, (y[Q] - y_prev[Q]) * inv, (y[R] - y_prev[R]) * inv)
    a = ((y[V] - y_prev[V]) * inv, (y[V + 1] - y_prev[V + 1]) * inv,
         (y[V + 2] - y_prev[V + 2]) * inv - g)
    f0 = _to_body(y_prev[A], y_prev[A + 1], y_prev[A + 2], a[0], a[1], a[2])
    f1 = _to_body(y[A], y[A + 1], y[A + 2], a[0], a[1], a[2])
    t1, t2 = _cross(alpha, r), _cross(w, _cross(w, r))
    f = (0.5 * (f0[0] + f1[0]) + t1[0] + t2[0], 0.5 * (f0[1] + f1[1]) + t1[1] + t2[1],
         0.5 * (f0[2] + f1[2]) + t1[2] + t2[2])
    return w, f


class SensorSuite:
    """The simulated sensors of one flight. ``sample(t_ns, x_prev, x)`` after each plant
    step (x_prev the state at t_ns - dt; at t_ns = 0 pass x_prev = x: steady flight)
    returns the Readings due at t_ns. Steps may be skipped (a real-time plant that fell
    behind): what would have been sampled in them is not (a fix measured there is not
    reported). faults: the scenario's (heli_common.scenario.Fault);
    gravity [m/s^2]; seed: the spec's unless given. Each sensor draws from a random stream
    of its own (numpy SeedSequence(seed).spawn), so a fault or a change of one sensor's
    rate leaves the others' noise as it was."""

    def __init__(self, spec: SensorSpec, plant_ns: int, gravity: float,
                 faults: tuple[Fault, ...] = (), seed: int | None = None):
        self.spec, self.schedule = spec, Schedule(spec, plant_ns)
        self.dt = plant_ns * 1e-9
        self.g = float(gravity)
        streams = np.random.SeedSequence(spec.seed if seed is None else seed).spawn(4)
        self.rng_imu, self.rng_gnss, self.rng_baro, self.rng_mag = (
            np.random.default_rng(q) for q in streams)
        imu = spec.imu
        draw = self.rng_imu.standard_normal(12)
        self.gyro_bias = (draw[0:3] * imu.gyro_turn_on_bias).tolist()
        self.accel_bias = (draw[3:6] * imu.accel_turn_on_bias).tolist()
        self.gyro_scale = (1.0 + draw[6:9] * imu.gyro_scale_factor).tolist()
        self.accel_scale = (1.0 + draw[9:12] * imu.accel_scale_factor).tolist()
        self.r = tuple(float(v) for v in imu.lever_arm)
        sq = math.sqrt(self.dt)
        self._scale = np.array([imu.gyro_noise_density / sq] * 3
                               + [imu.accel_noise_density / sq] * 3
                               + [imu.gyro_bias_rw * sq] * 3 + [imu.accel_bias_rw * sq] * 3)
        self._noise: list = []
        self._pending: list[GnssFix] = []  # measured, not yet reported
        self._last_fix: GnssFix | None = None
        self._faults = {k: [f for f in faults if f.kind == k] for k in {f.kind for f in faults}}

    def _on(self, kind: str, t_ns: int) -> bool:
        """Whether a fault of this kind is on at t_ns [ns]."""
        faults = self._faults.get(kind)
        if not faults:
            return False
        t = t_ns * 1e-9
        return any(f.active(t) for f in faults)

    def imu_truth(self, x_prev, x) -> tuple[tuple, tuple]:
        """(mean body rate [rad/s; FRD], mean specific force at the IMU [m/s^2; FRD]) over
        the step from x_prev to x."""
        return _imu_truth(as_floats(x_prev[_V:_P + 3]), as_floats(x[_V:_P + 3]), self.dt,
                          self.g, self.r)

    def sample(self, t_ns: int, x_prev, x) -> Readings:
        """The readings due at t_ns [ns] from the true states x_prev (t_ns - dt) and x
        (t_ns) [state layout of heli_common.state]."""
        sched = self.schedule
        w, f = self.imu_truth(x_prev, x)
        if not self._noise:  # white noise, then the bias walks: 12 numbers a step
            self._noise = (self.rng_imu.standard_normal((_BLOCK, 12)) * self._scale).tolist()
            self._noise.reverse()
        n0, n1, n2, n3, n4, n5, n6, n7, n8, n9, n10, n11 = self._noise.pop()
        gb, ab, gs, as_ = self.gyro_bias, self.accel_bias, self.gyro_scale, self.accel_scale
        gb[0], gb[1], gb[2] = gb[0] + n6, gb[1] + n7, gb[2] + n8
        ab[0], ab[1], ab[2] = ab[0] + n9, ab[1] + n10, ab[2] + n11
        gyro = (gs[0] * w[0] + gb[0] + n0, gs[1] * w[1] + gb[1] + n1, gs[2] * w[2] + gb[2] + n2)
        accel = (as_[0] * f[0] + ab[0] + n3, as_[1] * f[1] + ab[1] + n4,
                 as_[2] * f[2] + ab[2] + n5)
        imu = ImuSample(t_ns, _NAN3, _NAN3, False) if self._on('imu_outage', t_ns) else \
            ImuSample(t_ns, gyro, accel)
        if t_ns % sched.gnss_ns == 0:
            self._pending.append(self._measure_fix(t_ns, x))
        fix = None
        t_fix = sched.gnss_at(t_ns)
        if t_fix is not None:  # (none when its measurement fell in steps the plant skipped:
            # a real-time plant that fell behind; the receiver missed that fix)
            fix = next((m for m in self._pending if m.t_ns == t_fix), None)
            self._pending = [m for m in self._pending if m.t_ns > t_fix]
        pressure = field = None
        if sched.baro_at(t_ns):
            alt = self.spec.origin.h0 - float(x[D])
            pressure = isa_pressure(alt) + self.spec.baro_noise_pa * float(
                self.rng_baro.standard_normal())
        if sched.mag_at(t_ns):
            m = L_BI(*x[ATT]).dot(np.asarray(self.spec.mag_field_ned)) \
                + self.spec.mag_noise_t * self.rng_mag.standard_normal(3)
            field = tuple(m.tolist())
        return Readings(t_ns, imu, fix, pressure, field)

    def _measure_fix(self, t_ns: int, x) -> GnssFix:
        """The receiver's fix of the state at t_ns (noise drawn whatever the faults)."""
        g = self.spec.gnss
        n = self.rng_gnss.standard_normal(6)
        p = np.asarray(x[:3], float) + n[:3] * np.array([g.sigma_h, g.sigma_h, g.sigma_v])
        v = np.asarray(x[VEL], float) + n[3:] * g.sigma_vel
        if self._on('gnss_outage', t_ns):
            return GnssFix(t_ns, math.nan, math.nan, math.nan, _NAN3, fix=False)
        if self._on('gnss_nan', t_ns):
            return GnssFix(t_ns, math.nan, math.nan, math.nan, _NAN3)
        if self._on('gnss_frozen', t_ns) and self._last_fix is not None:
            last = self._last_fix
            return GnssFix(t_ns, last.latitude_deg, last.longitude_deg, last.height_m,
                           last.velocity_ned)
        lat, lon, h = self.spec.origin.ned_to_lla(p)
        fix = GnssFix(t_ns, math.degrees(lat), math.degrees(lon), h, tuple(v.tolist()))
        self._last_fix = fix
        return fix

"""Error-state Kalman filter (ESKF): strapdown INS mechanisation driven by the IMU, corrected by
GNSS position and velocity, barometric altitude and the magnetometer. ROS-free: numpy, and
numba for the mechanisation's scalar arithmetic (heli_common.jit, bit for bit as interpreted).

Conventions
-----------
Frames NED (inertial, flat non-rotating earth, gravity (0, 0, +G)) and FRD (body); 3-2-1 Euler
angles; SI units, radians; times in integer nanoseconds.

Nominal state: position p [m; NED] and velocity v [m/s; NED] of the centre of gravity, the
attitude as a unit Hamilton quaternion q = (w, x, y, z) that takes body (FRD) components to NED
components (its matrix R = L_IB = L_BI.T), gyro bias b_g [rad/s; FRD] and accelerometer bias
b_a [m/s^2; FRD] (random walks).

Error state (15), in this order: dp [m; NED], dv [m/s; NED], dtheta [rad; NED], db_g [rad/s;
FRD], db_a [m/s^2; FRD], each the true value minus the estimate. dtheta is a global (NED)
small rotation: R_true = Exp(dtheta) R. Its dynamics do not depend on the body rate.

Mechanisation. IMU samples are interval means over (t_prev, t] (delta angle w dt and delta
velocity f dt). The delta angle gets the two-sample coning correction,
phi = w dt + (w_prev dt_prev) x (w dt) / 12 (zero for a rate of fixed direction); the attitude
rotates by Exp(phi), and the mean body-to-NED matrix over the interval is M = R_prev J(phi),
J the left Jacobian of SO(3) (the exact mean for a constant rate; the mid-interval attitude to
second order). The velocity integrates v += (M f_cg + g) dt, the position is the trapezoid of
v. f_cg, the mean specific force at the cg, is the IMU's (bias corrected) minus the mean of the
lever-arm terms alpha x r + w x (w x r) over the interval, taken in the exact telescoping form
J(phi)^-1 (Exp(phi) (w_end x r) - w_start x r) / dt (J^-1 to second order in phi): in NED,
the change of R (w x r), the velocity of the IMU about the cg, over the interval, divided by
dt. w_start and w_end are the rates at the interval's ends, extrapolated from the last two
means (the first sample: its mean). This is the discrete
equivalent of using the angular acceleration: the 2nd-order-low-passed angular acceleration
of the outputs lags by ~11 ms, and in the mechanisation that lag rectifies into a velocity
drift (~4 mm/s per s in a 30 deg roll weave at 0.25 Hz); the telescoping form has no drift.
The outputs (rates, angular acceleration, f_cg) share one 2nd-order Butterworth low-pass.
The covariance uses the Jacobian of this discrete map (first order in dt, with the dt^2 terms
of the position rows) and the discrete process noise of interval-mean white noise. The lever
arm terms' dependence on the gyro bias (about 2 |w| |r| |db_g| < 1e-4 m/s^2) is left out of F.

Delayed measurements (GNSS latency). A ring buffer holds the nominal p, v, q of the last
``HISTORY`` propagate steps. An update stamped in the past takes its innovation from the
buffered nominal state nearest its stamp, and H and P of the current time ('delayed-state'
approximation: the error state is taken as constant over the latency; the neglected error
propagation over 50 ms is some mm in position and < 1e-3 m/s in velocity). Every correction
is also applied to the buffered states, so a later delayed sample does not count it twice.

Update and reset. Measurements are whitened by their (diagonal) noise, gated on the NIS
against the chi-square quantile of ``FilterParams.gate_probability``, applied in Joseph form
and injected into the nominal state; the covariance then takes the ESKF reset Jacobian
G = blockdiag(I, I, I + [dtheta/2]x, I, I) (the global-error form) and is symmetrised.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import types

from heli_common.jit import F64, compiled, floats
from heli_common.lowpass import LowPass2
from heli_common.rotations import L_BI, euler_from_elements, wrap_pi
from heli_common.state import ATT, POS, RATES, RIGID_BODY_SIZE, VEL

G = 9.80665  #: standard gravity [m/s^2]
ERROR_SIZE = 15
DP, DV, DTHETA, DBG, DBA = (slice(3 * i, 3 * i + 3) for i in range(5))  #: error-state blocks
HISTORY = 128  #: propagate steps of nominal state kept for delayed updates (0.64 s at 200 Hz)
STAMP_TOLERANCE_NS = 10_000_000  #: the buffered state must lie this close to a stamp [ns]
GATE_DOFS = (1, 3, 6)  #: the update sizes (baro, magnetometer, GNSS)

_I3 = np.eye(3)
#: state12 writes the rigid-body state in this order
assert (POS, VEL, ATT, RATES) == tuple(slice(3 * i, 3 * i + 3) for i in range(4))
assert RIGID_BODY_SIZE == 12
_I15 = np.eye(ERROR_SIZE)
_V3, _Q4 = floats(3), floats(4)  # the compiled functions' vectors and quaternions


@dataclass(frozen=True)
class FilterParams:
    """The noise model the filter assumes (continuous densities) and its gates."""

    gyro_noise_density: float  #: [rad/s/sqrt(Hz)] angle random walk
    gyro_bias_rw: float  #: [rad/s^2/sqrt(Hz)] gyro bias random walk
    accel_noise_density: float  #: [m/s^2/sqrt(Hz)] velocity random walk
    accel_bias_rw: float  #: [m/s^3/sqrt(Hz)] accelerometer bias random walk
    gyro_bias_sigma0: float  #: [rad/s] initial gyro bias uncertainty (1 sigma)
    accel_bias_sigma0: float  #: [m/s^2] initial accelerometer bias uncertainty
    pos_sigma0: float  #: [m] initial position uncertainty per axis
    vel_sigma0: float  #: [m/s] initial velocity uncertainty per axis
    att_sigma0: float  #: [rad] initial attitude uncertainty per axis of dtheta (NED)
    gnss_pos_sigma_h: float  #: [m] GNSS horizontal position noise per axis (N, E)
    gnss_pos_sigma_v: float  #: [m] GNSS vertical position noise (D)
    gnss_vel_sigma: float  #: [m/s] GNSS velocity noise per axis
    baro_alt_sigma: float  #: [m] barometric altitude noise
    mag_sigma: float  #: [T] magnetometer noise per axis
    mag_field_ned: tuple[float, float, float]  #: [T; NED] the reference field
    lever_arm: tuple[float, float, float]  #: [m; FRD] the IMU from the cg
    gate_probability: float = 0.9999  #: reject an update whose NIS exceeds this chi2 quantile
    accel_filter_hz: float = 20.0  #: [Hz] cut-off of the output low-pass (2nd-order Butterworth)


@dataclass(frozen=True)
class Update:
    """What one aiding update did."""

    accepted: bool
    nis: float  #: normalised innovation squared (nan if the sample was not used)
    dof: int
    reason: str  #: '' when accepted, else why not


def gamma_p(a: float, x: float) -> float:
    """Regularised lower incomplete gamma function P(a, x) [-] for a > 0, x >= 0 [-], by its
    power series (accurate to ~1e-15 for x up to a few hundred)."""
    if x <= 0.0:
        return 0.0
    term = total = 1.0 / a
    n = a
    while term > 1e-17 * total:
        n += 1.0
        term *= x / n
        total += term
    return total * math.exp(a * math.log(x) - x - math.lgamma(a))


def chi2_quantile(probability: float, dof: int) -> float:
    """The chi-square quantile [-] of a probability in (0, 1) [-] for dof degrees of freedom, by
    bisection on P(dof/2, x/2) (to 1e-12 relative)."""
    lo, hi = 0.0, float(dof)
    while gamma_p(0.5 * dof, 0.5 * hi) < probability:
        lo, hi = hi, 2.0 * hi
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        if gamma_p(0.5 * dof, 0.5 * mid) < probability:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def euler_covariance(P_att: np.ndarray, euler) -> np.ndarray:
    """The (3, 3) covariance [rad^2] of the Euler angles (phi, theta, psi) given the (3, 3)
    covariance P_att [rad^2; NED] of the global small rotation dtheta, at the attitude euler
    (phi, theta, psi) [rad].

    First order: d(euler) = E^-1 L_BI dtheta, E^-1 the body-rate-to-Euler-rate matrix (Eq. 3),
    since a global rotation dtheta is the body rotation L_BI dtheta. Singular at theta = +/- pi/2.
    """
    phi, theta, psi = euler
    sf, cf, tt, ct = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    e_inv = np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
    jac = e_inv @ L_BI(phi, theta, psi)
    return jac @ P_att @ jac.T


def estimation_error(p_true, v_true, euler_true, p, v, euler) -> np.ndarray:
    """(9,) errors, truth minus estimate, in the filter's error-state convention: position
    [m; NED], velocity [m/s; NED] and the global attitude error rotation dtheta [rad; NED]
    with R_true = Exp(dtheta) R_est; p, v [m; NED, m/s; NED], euler (phi, theta, psi)
    [rad] of the truth and of the estimate."""
    # (the angles as floats: L_BI on an array's unpacked elements costs more)
    L_true = L_BI(*np.asarray(euler_true, dtype=float).tolist())
    L_est = L_BI(*np.asarray(euler, dtype=float).tolist())
    return np.concatenate((np.subtract(p_true, p, dtype=float),
                           np.subtract(v_true, v, dtype=float), _log_so3(L_true.T.dot(L_est))))


def nees(filt: NavFilter, p_true, v_true, euler_true) -> float:
    """Normalised estimation error squared [-] (9 dof) of the filter's position, velocity and
    attitude against the truth: p_true [m; NED], v_true [m/s; NED], euler_true [rad]
    (:func:`estimation_error`)."""
    err = estimation_error(p_true, v_true, euler_true, filt.position, filt.velocity,
                           filt.euler)
    return float(err @ np.linalg.solve(filt.covariance[:9, :9], err))


class NavFilter:
    """The ESKF (see the module docstring for its conventions)."""

    def __init__(self, params: FilterParams, t_ns: int, p, v, euler,
                 gyro_bias=(0.0, 0.0, 0.0), accel_bias=(0.0, 0.0, 0.0)):
        """Start at time t_ns [ns] with p [m; NED], v [m/s; NED], euler (phi, theta, psi)
        [rad], gyro_bias [rad/s; FRD], accel_bias [m/s^2; FRD] and the diagonal initial
        covariance of params."""
        self.params = params
        self._t_ns = int(t_ns)
        # position [m; NED] and velocity [m/s; NED] (floats: the mechanisation's arithmetic)
        self._pv = [float(c) for c in np.concatenate((np.asarray(p, dtype=float),
                                                      np.asarray(v, dtype=float)))]
        self._set_attitude(_quat_from_euler(*euler))
        self._biases = np.concatenate((np.asarray(gyro_bias, dtype=float),
                                       np.asarray(accel_bias, dtype=float)))
        self._bg, self._ba = self._biases[0:3], self._biases[3:6]  # views, updated in place
        self._gyro = (0.0, 0.0, 0.0)  # the last gyro sample [rad/s; FRD]
        self._gyro_end = None  # the rate at t_ns extrapolated from the gyro means [rad/s; FRD]
        self._d_theta = (0.0, 0.0, 0.0)  # the last bias-corrected delta angle [rad; FRD]
        self._lever = tuple(float(c) for c in params.lever_arm)
        self._mag_ned = np.array(params.mag_field_ned, dtype=float)
        self._mag_skew = _skew(params.mag_field_ned)  # [m]x of update_mag's H
        sigma0 = np.repeat([params.pos_sigma0, params.vel_sigma0, params.att_sigma0,
                            params.gyro_bias_sigma0, params.accel_bias_sigma0], 3)
        self._P = np.diag(sigma0 ** 2)
        self._F = F = np.eye(ERROR_SIZE)
        self._F_T = F.T  # (a view: F only ever changes in place)
        # F's blocks that change at every step (propagate), as views
        self._F_th, self._F_v_ba = F[0:6, DTHETA], F[DV, DBA]
        self._F_p_ba, self._F_th_bg = F[DP, DBA], F[DTHETA, DBG]
        self._Q = np.zeros((ERROR_SIZE, ERROR_SIZE))
        self._dt = 0.0
        self._lp = LowPass2(params.accel_filter_hz, 6)  # rates [rad/s], f_cg [m/s^2]
        self._gates = {dof: chi2_quantile(params.gate_probability, dof) for dof in GATE_DOFS}
        self._gnss_sigma = np.array([params.gnss_pos_sigma_h] * 2 + [params.gnss_pos_sigma_v]
                                    + [params.gnss_vel_sigma] * 3)
        self._H_gnss = np.eye(6, ERROR_SIZE) / self._gnss_sigma[:, None]
        self._H_baro = np.zeros((1, ERROR_SIZE))
        self._H_baro[0, 2] = 1.0 / params.baro_alt_sigma
        self._hist_t = np.full(HISTORY, -2 ** 62, dtype=np.int64)
        self._hist_pv = np.zeros((HISTORY, 6))
        self._hist_q = np.zeros((HISTORY, 4))
        self._head = 0
        self._push()

    # --- outputs -------------------------------------------------------------------------

    @property
    def t_ns(self) -> int:
        """Time of the estimate [ns]."""
        return self._t_ns

    @property
    def position(self) -> np.ndarray:
        """(3,) position of the cg [m; NED]."""
        return np.array(self._pv[0:3])

    @property
    def velocity(self) -> np.ndarray:
        """(3,) velocity of the cg [m/s; NED]."""
        return np.array(self._pv[3:6])

    @property
    def euler(self) -> np.ndarray:
        """(3,) 3-2-1 Euler angles (phi, theta, psi) [rad], psi in (-pi, pi]."""
        phi, theta, psi = self._euler()
        return np.array([phi, theta, wrap_pi(psi)])

    def _euler(self) -> tuple[float, float, float]:
        """(phi, theta, psi) [rad] of the attitude: euler_from_L_BI(R.T) on R's elements."""
        r = self._R_rows
        return euler_from_elements(r[0], r[3], r[6], r[7], r[8])

    @property
    def rates(self) -> np.ndarray:
        """(3,) the last gyro sample minus the gyro bias estimate [rad/s; FRD]."""
        return np.array(self._gyro) - self._bg

    @property
    def gyro_bias(self) -> np.ndarray:
        """(3,) gyro bias estimate [rad/s; FRD]."""
        return self._bg.copy()

    @property
    def accel_bias(self) -> np.ndarray:
        """(3,) accelerometer bias estimate [m/s^2; FRD]."""
        return self._ba.copy()

    @property
    def covariance(self) -> np.ndarray:
        """(15, 15) copy of the error-state covariance, order dp [m; NED], dv [m/s; NED],
        dtheta [rad; NED], db_g [rad/s; FRD], db_a [m/s^2; FRD]."""
        return self._P.copy()

    @property
    def angular_accel(self) -> np.ndarray:
        """(3,) derivative of the low-passed bias-corrected body rate [rad/s^2; FRD]."""
        return self._lp.z[1, 0:3].copy()

    @property
    def specific_force(self) -> np.ndarray:
        """(3,) low-passed specific force at the cg, lever arm and bias compensated
        [m/s^2; FRD]."""
        return self._lp.z[0, 3:6].copy()

    @property
    def gate_thresholds(self) -> dict[int, float]:
        """{dof: NIS threshold [-]} of the chi-square gates."""
        return dict(self._gates)

    def state12(self) -> np.ndarray:
        """(12,) the rigid-body state n, e, d [m; NED], vn, ve, vd [m/s; NED], phi, theta, psi
        [rad], p, q, r [rad/s; FRD] (the layout of heli_common.state)."""
        phi, theta, psi = self._euler()
        bx, by, bz = self._bg.tolist()
        gx, gy, gz = self._gyro
        return np.array(self._pv + [phi, theta, wrap_pi(psi), gx - bx, gy - by, gz - bz])

    def attitude_sigma(self) -> np.ndarray:
        """(3,) 1-sigma [rad] of the roll, pitch and yaw errors: the dtheta covariance mapped
        to the Euler angles by the first-order Jacobian of ``euler_covariance``."""
        return np.sqrt(np.diag(euler_covariance(self._P[DTHETA, DTHETA], self.euler)))

    # --- propagation ---------------------------------------------------------------------

    def propagate(self, t_ns: int, gyro, accel) -> None:
        """IMU sample stamped t_ns [ns] (> the last one): gyro [rad/s; FRD] and accel
        [m/s^2; FRD], the interval means over (t_last, t_ns]. Mechanises the nominal state and
        propagates P with F and Q of the interval."""
        dt = (t_ns - self._t_ns) * 1e-9
        if dt <= 0.0:
            raise ValueError(f'IMU stamp {t_ns} ns is not after {self._t_ns} ns')
        if dt != self._dt:
            self._set_step(dt)
        gx, gy, gz = float(gyro[0]), float(gyro[1]), float(gyro[2])
        if self._gyro_end is None:  # the first sample: no rate history, take its mean
            self._gyro = self._gyro_end = (gx, gy, gz)
        u, gyro_end, d_theta, dq, J = _strapdown(
            dt, (gx, gy, gz), (float(accel[0]), float(accel[1]), float(accel[2])),
            tuple(self._biases.tolist()), self._gyro, self._gyro_end, self._d_theta,
            self._lever)
        u = np.array(u)  # rates, f_cg
        self._lp.step(u)
        # (ndarray.dot: the BLAS product @ calls, with less overhead at these sizes)
        M = self._R.dot(_matrix3(*J))
        ax, ay, az = M.dot(u[3:6]).tolist()  # mean NED specific force at the cg
        px, py, pz, vx, vy, vz = self._pv
        dvx, dvy, dvz = ax * dt, ay * dt, (az + G) * dt
        h = 0.5 * dt
        self._pv = [px + (vx + 0.5 * dvx) * dt, py + (vy + 0.5 * dvy) * dt,
                    pz + (vz + 0.5 * dvz) * dt, vx + dvx, vy + dvy, vz + dvz]
        self._set_attitude(_quat_mul(self._q, dq))
        self._gyro, self._gyro_end, self._d_theta = (gx, gy, gz), gyro_end, d_theta
        # F: d(dv)/d(dtheta) = -[a]x dt, d(dv)/d(db_a) = d(dtheta)/d(db_g) = -M dt, and the
        # position rows' dt^2 / 2 terms of the trapezoid
        ax, ay, az = ax * dt, ay * dt, az * dt
        self._F_th.flat = (0.0, h * az, -h * ay, -h * az, 0.0, h * ax,  # (row by row)
                           h * ay, -h * ax, 0.0, 0.0, az, -ay, -az, 0.0, ax, ay, -ax, 0.0)
        M_dt = M * -dt
        self._F_v_ba[...] = M_dt
        self._F_p_ba[...] = M_dt * h
        self._F_th_bg[...] = M_dt
        F = self._F
        P = F.dot(self._P).dot(self._F_T)
        P = P + P.T  # (not in place: P.T overlaps P, numpy would copy it first)
        P *= 0.5
        P += self._Q
        self._P = P
        self._t_ns = int(t_ns)
        self._push()

    def _set_step(self, dt: float) -> None:
        """F's constant blocks, Q and the output low-passes for an IMU interval dt [s]."""
        prm = self.params
        self._dt = dt
        self._F[DP, DV] = dt * _I3
        qa = prm.accel_noise_density ** 2 * dt
        Q = np.zeros((ERROR_SIZE, ERROR_SIZE))
        Q[DP, DP] = 0.25 * qa * dt * dt * _I3
        Q[DP, DV] = Q[DV, DP] = 0.5 * qa * dt * _I3
        Q[DV, DV] = qa * _I3
        Q[DTHETA, DTHETA] = prm.gyro_noise_density ** 2 * dt * _I3
        Q[DBG, DBG] = prm.gyro_bias_rw ** 2 * dt * _I3
        Q[DBA, DBA] = prm.accel_bias_rw ** 2 * dt * _I3
        self._Q = Q
        self._lp.set_step(dt)

    def _push(self) -> None:
        """Store the nominal state of the current time in the ring buffer."""
        self._head = k = (self._head + 1) % HISTORY
        self._hist_t[k] = self._t_ns
        self._hist_pv[k] = self._pv
        self._hist_q[k] = self._q

    def _past(self, t_ns: int) -> int | None:
        """Index of the buffered nominal state nearest t_ns [ns], or None if none lies within
        STAMP_TOLERANCE_NS."""
        if t_ns == self._t_ns:  # the current state (the barometer, the magnetometer)
            return self._head
        if self._dt > 0.0:  # on the IMU's grid: the slot that many steps back
            k = (self._head - round((self._t_ns - t_ns) * 1e-9 / self._dt)) % HISTORY
            if abs(int(self._hist_t[k]) - t_ns) <= STAMP_TOLERANCE_NS:
                return k
        k = int(np.abs(self._hist_t - t_ns).argmin())
        return k if abs(int(self._hist_t[k]) - t_ns) <= STAMP_TOLERANCE_NS else None

    # --- updates -------------------------------------------------------------------------

    def update_gnss(self, t_meas_ns: int, p_meas, v_meas) -> Update:
        """GNSS position p_meas [m; NED] and velocity v_meas [m/s; NED] of the cg, valid at
        t_meas_ns [ns] (up to 0.6 s in the past): the innovation from the buffered nominal
        state at t_meas_ns, H and P of now (module docstring), the correction applied now."""
        z = np.concatenate((np.asarray(p_meas, dtype=float), np.asarray(v_meas, dtype=float)))
        if not np.isfinite(z).all():
            return Update(False, math.nan, 6, 'not finite')
        k = self._past(t_meas_ns)
        if k is None:
            return self._no_state(t_meas_ns, 6)
        y = z - self._hist_pv[k]
        return self._correct(y / self._gnss_sigma, self._H_gnss)

    def update_altitude(self, t_meas_ns: int, down_m: float) -> Update:
        """Barometric altitude as the NED down coordinate down_m [m; NED] of the cg, valid at
        t_meas_ns [ns] (converted from pressure by the caller)."""
        if not math.isfinite(down_m):
            return Update(False, math.nan, 1, 'not finite')
        k = self._past(t_meas_ns)
        if k is None:
            return self._no_state(t_meas_ns, 1)
        y = np.array([(down_m - self._hist_pv[k, 2]) / self.params.baro_alt_sigma])
        return self._correct(y, self._H_baro)

    def update_mag(self, t_meas_ns: int, field_frd) -> Update:
        """Magnetometer field field_frd [T; FRD] valid at t_meas_ns [ns]; the model
        h = R_BI mag_field_ned (no hard or soft iron)."""
        z = np.asarray(field_frd, dtype=float)
        if not all(map(math.isfinite, z.tolist())):
            return Update(False, math.nan, 3, 'not finite')
        k = self._past(t_meas_ns)
        if k is None:
            return self._no_state(t_meas_ns, 3)
        m = self._mag_ned
        sigma = self.params.mag_sigma
        y = (z - _quat_to_dcm(self._hist_q[k].tolist()).T.dot(m)) / sigma
        H = np.zeros((3, ERROR_SIZE))
        # h(Exp(dtheta) R) = R.T Exp(-dtheta) m = R.T m + R.T [m]x dtheta
        H[:, DTHETA] = self._R.T.dot(self._mag_skew) / sigma
        return self._correct(y, H)

    def add_uncertainty(self, pos_var: float, vel_var: float, att_var: float) -> None:
        """Widen the covariance by what the IMU's model does not cover (samples held over
        an IMU fault): pos_var [m^2], vel_var [m^2/s^2], att_var [rad^2] added to each axis
        of the position, velocity and attitude blocks."""
        for block, var in ((DP, pos_var), (DV, vel_var), (DTHETA, att_var)):
            i = np.arange(block.start, block.stop)
            self._P[i, i] += var

    def reset_to_fix(self, t_meas_ns: int, p_meas, v_meas) -> bool:
        """Put position and velocity on a GNSS fix (p_meas [m; NED], v_meas [m/s; NED] valid
        at t_meas_ns [ns]): the nominal state moved by the fix's innovation (the buffer too),
        their covariance the fix's own and uncorrelated with the rest. For an estimate the
        gates have locked out; False (nothing done) when the buffer does not cover the stamp."""
        k = self._past(t_meas_ns)
        if k is None:
            return False
        z = np.concatenate((np.asarray(p_meas, dtype=float), np.asarray(v_meas, dtype=float)))
        d = z - self._hist_pv[k]
        self._pv = [a + b for a, b in zip(self._pv, d.tolist())]
        self._hist_pv += d
        P = self._P
        P[0:6, :] = 0.0
        P[:, 0:6] = 0.0
        P[range(6), range(6)] = self._gnss_sigma ** 2
        return True

    def _no_state(self, t_meas_ns: int, dof: int) -> Update:
        """The rejection of a sample whose stamp t_meas_ns [ns] the buffer does not cover."""
        age = (self._t_ns - t_meas_ns) * 1e-9
        return Update(False, math.nan, dof, f'no buffered state at the stamp ({age:.3f} s old)')

    def _correct(self, y: np.ndarray, H: np.ndarray) -> Update:
        """Gate and apply a whitened innovation y [-] (m,) with whitened H [-] (m, 15)."""
        dof = y.shape[0]
        P = self._P
        # (ndarray.dot throughout: the BLAS product @ calls, with less overhead)
        PHt = P.dot(H.T)
        S = H.dot(PHt)
        S.flat[::dof + 1] += 1.0  # + the whitened noise, I
        S_inv = _inverse(S)
        Sy = S_inv.dot(y)
        nis = float(y.dot(Sy))
        gate = self._gates[dof]
        if not nis <= gate:
            return Update(False, nis, dof, f'gate (NIS {nis:.1f} > {gate:.1f})')
        K = PHt.dot(S_inv)
        A = _I15 - K.dot(H)
        self._inject(PHt.dot(Sy), A.dot(P).dot(A.T) + K.dot(K.T))  # Joseph form
        return Update(True, nis, dof, '')

    def _inject(self, dx: np.ndarray, P: np.ndarray) -> None:
        """Add the error estimate dx (15,) to the nominal state (and the buffer), reset the
        error state and store the covariance P (15, 15) after the reset."""
        self._pv = [a + b for a, b in zip(self._pv, dx[0:6].tolist())]
        self._biases += dx[9:15]
        tx, ty, tz = dx[DTHETA].tolist()
        dq = _quat_exp(tx, ty, tz)
        self._set_attitude(_quat_mul(dq, self._q))
        self._hist_pv += dx[0:6]
        self._hist_q = self._hist_q.dot(_quat_left_matrix(dq).T)
        hx, hy, hz = 0.5 * tx, 0.5 * ty, 0.5 * tz
        G_th = _matrix3(1.0, -hz, hy, hz, 1.0, -hx, -hy, hx, 1.0)  # I + [dtheta/2]x
        P[DTHETA, :] = G_th.dot(P[DTHETA, :])
        P[:, DTHETA] = P[:, DTHETA].dot(G_th.T)
        P = P + P.T
        P *= 0.5
        self._P = P

    def _set_attitude(self, q) -> None:
        """Store the quaternion q (w, x, y, z) [-; FRD -> NED], normalised, and its matrix."""
        w, x, y, z = q
        n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
        self._q = (w * n, x * n, y * n, z * n)
        self._R_rows = _dcm_rows(self._q)  # (its elements row by row, as floats)
        self._R = _matrix3(*self._R_rows)


def _inverse(S: np.ndarray) -> np.ndarray:
    """The inverse of a whitened innovation covariance S = H P H^T + I (symmetric, >= I, so
    well conditioned: the closed form is accurate to about 1e-15 there, not for an
    ill-conditioned matrix in general): closed form for 1 x 1 and 3 x 3 (numpy's inverse
    costs several microseconds of overhead at that size), numpy's otherwise."""
    n = S.shape[0]
    if n == 1:
        return np.array([[1.0 / S[0, 0]]])
    if n == 3:
        (a, b, c), (_, e, f), (_, _, i) = S.tolist()  # symmetric: the upper triangle
        A, B, C = e * i - f * f, c * f - b * i, b * f - c * e
        det = a * A + b * B + c * C
        E, F, I = a * i - c * c, b * c - a * f, a * e - b * b
        return np.array([[A, B, C], [B, E, F], [C, F, I]]) / det
    return np.linalg.inv(S)


@compiled(_V3(_V3, _V3))
def _cross(a, b) -> tuple[float, float, float]:
    """a x b of two 3-vectors of floats."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


@compiled(_V3(_V3, _V3, F64))
def _add(a, b, k: float) -> tuple[float, float, float]:
    """a + k b of two 3-vectors of floats."""
    return (a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2])


@compiled(_V3(_Q4, _V3))
def _rotate(q, v) -> tuple[float, float, float]:
    """The 3-vector v rotated by the unit quaternion q (w, x, y, z): q v q*."""
    w, x, y, z = q
    t = _cross((x, y, z), v)
    t = (2.0 * t[0], 2.0 * t[1], 2.0 * t[2])
    return _add(_add(v, t, w), _cross((x, y, z), t), 1.0)


def _skew(a) -> np.ndarray:
    """[a]x, the (3, 3) matrix with [a]x b = a x b."""
    a0, a1, a2 = a
    return np.array([[0.0, -a2, a1], [a2, 0.0, -a0], [-a1, a0, 0.0]])


@compiled(_Q4(F64, F64, F64))
def _quat_exp(rx: float, ry: float, rz: float):
    """The unit quaternion (w, x, y, z) of a rotation vector r [rad]."""
    th2 = rx * rx + ry * ry + rz * rz
    th = math.sqrt(th2)
    h = 0.5 - th2 / 48.0 if th < 1e-4 else math.sin(0.5 * th) / th  # truncation < 1e-18
    return (math.cos(0.5 * th), h * rx, h * ry, h * rz)


@compiled(types.Tuple((_Q4, floats(9)))(F64, F64, F64))
def _increment(rx: float, ry: float, rz: float):
    """(quaternion Exp(r) as (w, x, y, z), left Jacobian J(r) = int_0^1 Exp(s r) ds, its nine
    elements row by row) of a rotation vector r [rad]."""
    th2 = rx * rx + ry * ry + rz * rz
    if th2 < 1e-4:  # Taylor series, truncation < 1e-17
        a = 0.5 - th2 / 24.0 + th2 * th2 / 720.0
        b = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0
    else:
        th = math.sqrt(th2)
        a = (1.0 - math.cos(th)) / th2
        b = (th - math.sin(th)) / (th2 * th)
    c = 1.0 - b * th2
    J = (c + b * rx * rx, b * rx * ry - a * rz, b * rx * rz + a * ry,
         b * rx * ry + a * rz, c + b * ry * ry, b * ry * rz - a * rx,
         b * rx * rz - a * ry, b * ry * rz + a * rx, c + b * rz * rz)
    return _quat_exp(rx, ry, rz), J


@compiled(types.Tuple((floats(6), _V3, _V3, _Q4, floats(9)))(
    F64, _V3, _V3, floats(6), _V3, _V3, _V3, _V3))
def _strapdown(dt, gyro, accel, biases, gyro_prev, gyro_end_prev, d_theta_prev, lever):
    """The scalar part of propagate's mechanisation (module docstring), compiled
    (heli_common.jit). dt [s]; gyro [rad/s; FRD] and accel [m/s^2; FRD]: the sample's
    interval means; biases: b_g [rad/s] then b_a [m/s^2; FRD]; gyro_prev [rad/s; FRD]: the
    last sample's mean; gyro_end_prev [rad/s; FRD]: the rate extrapolated to its end;
    d_theta_prev [rad; FRD]: its bias-corrected delta angle; lever [m; FRD]: the IMU's
    position from the cg. Returns (u: the bias-corrected rates [rad/s] and f_cg [m/s^2],
    FRD; the rate extrapolated to this sample's end [rad/s]; its delta angle [rad];
    Exp(phi) (w, x, y, z); J(phi), row by row)."""
    gx, gy, gz = gyro
    bx, by, bz, bax, bay, baz = biases
    g0, g1, g2 = gyro_prev
    e0, e1, e2 = gyro_end_prev
    w = (gx - bx, gy - by, gz - bz)
    gyro_end = (1.5 * gx - 0.5 * g0, 1.5 * gy - 0.5 * g1, 1.5 * gz - 0.5 * g2)  # extrapolated
    d_theta = (w[0] * dt, w[1] * dt, w[2] * dt)
    phi = _add(d_theta, _cross(d_theta_prev, d_theta), 1.0 / 12.0)  # coning corrected
    dq, J = _increment(phi[0], phi[1], phi[2])
    # lever arm: the interval mean of alpha x r + w x (w x r) in body axes,
    # J^-1 (Exp(phi) (w_end x r) - w_start x r) / dt
    r = lever
    w_end = (gyro_end[0] - bx, gyro_end[1] - by, gyro_end[2] - bz)
    d = _add(_rotate(dq, _cross(w_end, r)), _cross((e0 - bx, e1 - by, e2 - bz), r), -1.0)
    c = _add(_add(d, _cross(phi, d), -0.5), _cross(phi, _cross(phi, d)), 1.0 / 12.0)
    fx, fy, fz = accel[0] - bax, accel[1] - bay, accel[2] - baz
    k = 1.0 / dt
    return ((w[0], w[1], w[2], fx - k * c[0], fy - k * c[1], fz - k * c[2]), gyro_end, d_theta,
            dq, J)


def _quat_mul(a, b):
    """Hamilton product a b of quaternions (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def _quat_left_matrix(a) -> np.ndarray:
    """(4, 4) matrix L(a) with L(a) b = a b (Hamilton product) for quaternions (w, x, y, z)."""
    w, x, y, z = a
    return np.array([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


def _quat_to_dcm(q) -> np.ndarray:
    """(3, 3) rotation matrix of a unit quaternion (w, x, y, z) [-; FRD -> NED]."""
    return _matrix3(*_dcm_rows(q))


def _dcm_rows(q) -> tuple[float, ...]:
    """The nine elements, row by row, of :func:`_quat_to_dcm` (floats)."""
    w, x, y, z = q
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


def _matrix3(*rows: float) -> np.ndarray:
    """The (3, 3) matrix of nine floats given row by row (numpy builds it from a flat
    sequence faster than from nested rows)."""
    return np.array(rows).reshape(3, 3)


def _quat_from_euler(phi: float, theta: float, psi: float):
    """Unit quaternion (w, x, y, z) [-; FRD -> NED] of 3-2-1 Euler angles [rad]."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp)


def _log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a rotation matrix R (angle < pi)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    v = np.array((0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)))
    s = math.sqrt(v.dot(v))  # = np.linalg.norm(v), which sums v.dot(v)
    if s < 1e-300:
        return v
    return v * (math.atan2(s, 0.5 * (r00 + r11 + r22 - 1.0)) / s)

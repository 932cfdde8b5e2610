"""The navigation ESKF (heli_nav.filter) against a synthetic truth: level coordinated flight
(straight, turning or weaving) from closed-form kinematics, sampled by an interval-mean IMU
(Simpson means over each 5 ms interval, 20 sub-intervals) at the lever arm, a 10 Hz GNSS with
50 ms latency, a 25 Hz barometer and a 25 Hz magnetometer, with the project's noise figures
(a tactical-grade MEMS IMU and an SBAS GNSS)."""
import math
import re
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.stats import chi2

from heli_common import state
from heli_common.rotations import L_BI
from heli_nav.filter import (
    DP,
    DTHETA,
    FilterParams,
    G,
    NavFilter,
    euler_covariance,
    nees,
)

pytestmark = pytest.mark.unit

RATE_HZ = 200.0  # IMU
DT_NS = 5_000_000
DT = 1.0 / RATE_HZ
SUB = 20  # Simpson sub-intervals per IMU interval
GNSS_EVERY, GNSS_LAG = 20, 10  # 10 Hz, valid 50 ms before delivery [ticks]
BARO_EVERY = 8  # 25 Hz; the magnetometer at the same rate, half a period later [ticks]
LEVER = (0.5, 0.1, -0.3)  # [m; FRD]
MAG_NED = (2.0e-5, 0.1e-5, 4.4e-5)  # [T; NED]
P0_NED = (0.0, 0.0, -100.0)  # [m; NED]
PARAMS = FilterParams(
    gyro_noise_density=2.9e-5, gyro_bias_rw=1e-6, accel_noise_density=5e-4,
    accel_bias_rw=1e-4, gyro_bias_sigma0=1e-4, accel_bias_sigma0=0.01, pos_sigma0=1.0,
    vel_sigma0=0.2, att_sigma0=0.01, gnss_pos_sigma_h=0.6, gnss_pos_sigma_v=1.0,
    gnss_vel_sigma=0.05, baro_alt_sigma=0.5, mag_sigma=1e-7, mag_field_ned=MAG_NED,
    lever_arm=LEVER)
BANK = math.radians(20.0)
TURN = dict(speed=30.0, rate=G * math.tan(BANK) / 30.0)  # coordinated turn, 0.119 rad/s
CRUISE = dict(speed=20.0)  # straight and level, north


# --- truth -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Level:
    """Coordinated level flight (theta = 0, no lateral specific force) at a constant speed
    [m/s]: heading rate psi_dot(t) = rate + weave sin(2 pi weave_hz t) [rad/s], bank
    atan(speed psi_dot / G)."""

    speed: float
    rate: float = 0.0
    weave: float = 0.0
    weave_hz: float = 0.25
    psi0: float = 0.0

    def kinematics(self, t: np.ndarray):
        """At the times t (n,) [s]: v [m/s; NED], a [m/s^2; NED], euler [rad], body rate w
        [rad/s; FRD] and its derivative [rad/s^2; FRD], each (n, 3)."""
        V, ww = self.speed, 2.0 * math.pi * self.weave_hz
        s, c = np.sin(ww * t), np.cos(ww * t)
        psi = self.psi0 + self.rate * t + self.weave * (1.0 - c) / ww
        psi_d = self.rate + self.weave * s
        psi_dd = self.weave * ww * c
        u, u_d, u_dd = V * psi_d / G, V * psi_dd / G, -V * self.weave * ww * ww * s / G
        phi = np.arctan(u)
        phi_d = u_d / (1.0 + u * u)
        phi_dd = u_dd / (1.0 + u * u) - 2.0 * u * u_d * u_d / (1.0 + u * u) ** 2
        sp, cp, sf, cf = np.sin(psi), np.cos(psi), np.sin(phi), np.cos(phi)
        zero = np.zeros_like(t)
        v = V * np.stack((cp, sp, zero), axis=1)
        a = V * psi_d[:, None] * np.stack((-sp, cp, zero), axis=1)
        w = np.stack((phi_d, psi_d * sf, psi_d * cf), axis=1)
        w_d = np.stack((phi_dd, psi_dd * sf + psi_d * cf * phi_d,
                        psi_dd * cf - psi_d * sf * phi_d), axis=1)
        return v, a, np.stack((phi, zero, psi), axis=1), w, w_d


def l_bi(e: np.ndarray) -> np.ndarray:
    """(n, 3, 3) L_BI of Euler angles e (n, 3) [rad] (heli_common.rotations.L_BI, vectorised)."""
    cf, sf = np.cos(e[:, 0]), np.sin(e[:, 0])
    ct, st = np.cos(e[:, 1]), np.sin(e[:, 1])
    cp, sp = np.cos(e[:, 2]), np.sin(e[:, 2])
    return np.stack((np.stack((ct * cp, ct * sp, -st), axis=1),
                     np.stack((sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct), axis=1),
                     np.stack((cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct), axis=1)),
                    axis=1)


@dataclass
class Truth:
    """Tick k at t_ns[k] (k = 0..n): p, v, euler, w (n+1, 3); the clean IMU interval means
    gyro, accel (n, 3), row k-1 over (t[k-1], t[k]]."""

    t_ns: list
    p: np.ndarray
    v: np.ndarray
    euler: np.ndarray
    w: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray


def fly_truth(traj: Level, duration_s: float, lever=LEVER) -> Truth:
    """The truth over duration_s [s] and the IMU at the lever arm [m; FRD]."""
    n = round(duration_s / DT)
    t = np.arange(n * SUB + 1) * (DT / SUB)
    v, a, e, w, w_d = traj.kinematics(t)
    r = np.asarray(lever, dtype=float)
    f = (np.einsum('nij,nj->ni', l_bi(e), a - [0.0, 0.0, G])
         + np.cross(w_d, r) + np.cross(w, np.cross(w, r)))
    weights = np.ones(SUB + 1)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    weights /= 3.0 * SUB
    rows = SUB * np.arange(n)[:, None] + np.arange(SUB + 1)

    def mean(x):
        return np.einsum('nsj,s->nj', x[rows], weights)

    ticks = slice(None, None, SUB)
    p = np.vstack((np.zeros(3), np.cumsum(mean(v) * DT, axis=0))) + P0_NED
    return Truth((np.arange(n + 1) * DT_NS).tolist(), p, v[ticks], e[ticks], w[ticks],
                 mean(w), mean(f))


@dataclass
class Sensors:
    """What the sensors read at each tick (rows as in Truth) and the true biases."""

    gyro: np.ndarray
    accel: np.ndarray
    gnss_p: np.ndarray
    gnss_v: np.ndarray
    baro: np.ndarray
    mag: np.ndarray
    b_g: np.ndarray
    b_a: np.ndarray


def measure(truth: Truth, rng=None, b_g0=None, b_a0=None, walk=True) -> Sensors:
    """Noisy sensors at the project's figures (rng given) or clean ones (rng None). The
    turn-on biases b_g0 [rad/s], b_a0 [m/s^2] (FRD) are drawn from the filter's sigma0 unless
    given; walk: add the bias random walks."""
    n = len(truth.t_ns) - 1
    if rng is None:
        mag = np.einsum('nij,j->ni', l_bi(truth.euler), MAG_NED)
        zero = np.zeros((n, 3))
        return Sensors(truth.gyro, truth.accel, truth.p, truth.v, truth.p[:, 2], mag,
                       zero, zero)
    prm = PARAMS
    b_g0 = rng.normal(0.0, prm.gyro_bias_sigma0, 3) if b_g0 is None else b_g0
    b_a0 = rng.normal(0.0, prm.accel_bias_sigma0, 3) if b_a0 is None else b_a0
    steps = math.sqrt(DT) * rng.standard_normal((2, n, 3)) * walk
    b_g = b_g0 + np.cumsum(prm.gyro_bias_rw * steps[0], axis=0)
    b_a = b_a0 + np.cumsum(prm.accel_bias_rw * steps[1], axis=0)
    root_rate = math.sqrt(RATE_HZ)
    gyro = truth.gyro + b_g + prm.gyro_noise_density * root_rate * rng.standard_normal((n, 3))
    accel = (truth.accel + b_a
             + prm.accel_noise_density * root_rate * rng.standard_normal((n, 3)))
    sig_p = [prm.gnss_pos_sigma_h, prm.gnss_pos_sigma_h, prm.gnss_pos_sigma_v]
    gnss_p = truth.p + sig_p * rng.standard_normal((n + 1, 3))
    gnss_v = truth.v + prm.gnss_vel_sigma * rng.standard_normal((n + 1, 3))
    baro = truth.p[:, 2] + prm.baro_alt_sigma * rng.standard_normal(n + 1)
    mag = (np.einsum('nij,j->ni', l_bi(truth.euler), MAG_NED)
           + prm.mag_sigma * rng.standard_normal((n + 1, 3)))
    return Sensors(gyro, accel, gnss_p, gnss_v, baro, mag, b_g, b_a)


# --- running the filter ------------------------------------------------------------------

def start(truth: Truth, params=PARAMS, rng=None) -> NavFilter:
    """A filter at the truth of tick 0, or (rng given) off it by an error drawn from P0."""
    p, v, e = truth.p[0], truth.v[0], truth.euler[0]
    if rng is not None:
        p = p - rng.normal(0.0, params.pos_sigma0, 3)
        v = v - rng.normal(0.0, params.vel_sigma0, 3)
        dtheta = rng.normal(0.0, params.att_sigma0, 3)  # R_true = Exp(dtheta) R_est
        e = _euler_of(_exp_so3(-dtheta) @ L_BI(*e).T)
    return NavFilter(params, truth.t_ns[0], p, v, e)


def _exp_so3(r: np.ndarray) -> np.ndarray:
    th = np.linalg.norm(r)
    K = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]) / th
    return np.eye(3) + math.sin(th) * K + (1.0 - math.cos(th)) * K @ K


def _euler_of(L_IB: np.ndarray) -> np.ndarray:
    L = L_IB.T
    return np.array([math.atan2(L[1, 2], L[2, 2]), -math.asin(L[0, 2]),
                     math.atan2(L[0, 1], L[0, 0])])


@dataclass
class Log:
    """Samples every `every` ticks: tick k, p, v, euler, position sigma (3) and NEES; and
    the GNSS updates."""

    k: list
    p: list
    v: list
    euler: list
    sigma_p: list
    nees: list
    gnss: list

    def errors(self, truth: Truth):
        """(position [m], velocity [m/s], attitude [rad] (Euler, psi wrapped)) errors (m, 3)."""
        k = np.array(self.k)
        de = np.array(self.euler) - truth.euler[k]
        de[:, 2] = (de[:, 2] + math.pi) % (2.0 * math.pi) - math.pi
        return np.array(self.p) - truth.p[k], np.array(self.v) - truth.v[k], de


def fly(filt: NavFilter, truth: Truth, sens: Sensors, aid=True, every=200,
        gnss_gap=(math.inf, math.inf)) -> Log:
    """Run the filter through the truth; aid: GNSS (valid stamps outside gnss_gap [s]), baro
    and magnetometer."""
    log = Log([], [], [], [], [], [], [])
    t = truth.t_ns
    for k in range(1, len(t)):
        filt.propagate(t[k], sens.gyro[k - 1], sens.accel[k - 1])
        j = k - GNSS_LAG
        if aid:
            if j > 0 and j % GNSS_EVERY == 0 and not gnss_gap[0] <= j / RATE_HZ < gnss_gap[1]:
                log.gnss.append(filt.update_gnss(t[j], sens.gnss_p[j], sens.gnss_v[j]))
            if k % BARO_EVERY == 0:
                filt.update_altitude(t[k], float(sens.baro[k]))
            elif k % BARO_EVERY == BARO_EVERY // 2:
                filt.update_mag(t[k], sens.mag[k])
        if k % every == 0:
            log.k.append(k)
            log.p.append(filt.position)
            log.v.append(filt.velocity)
            log.euler.append(filt.euler)
            log.sigma_p.append(np.sqrt(np.diag(filt.covariance)[DP]))
            log.nees.append(nees(filt, truth.p[k], truth.v[k], truth.euler[k]))
    return log


def chi2_band(dof: int, runs: int, p=0.95):
    """Two-sided band of the mean over `runs` of a chi-square(dof) variable."""
    return (chi2.ppf((1 - p) / 2, dof * runs) / runs, chi2.ppf((1 + p) / 2, dof * runs) / runs)


def _max_abs(*arrays):
    return [float(np.abs(a).max()) for a in arrays]


# --- 1, 2: mechanisation -----------------------------------------------------------------

def test_constant_velocity_mechanisation_is_exact():
    truth = fly_truth(Level(**CRUISE), 10.0)
    log = fly(start(truth), truth, measure(truth), aid=False, every=20)
    dp, dv, de = _max_abs(*log.errors(truth))
    assert dp < 1e-6 and dv < 1e-9 and de < 1e-12
    assert truth.p[-1, 0] == pytest.approx(200.0, abs=1e-9)


def test_coordinated_turn_mechanisation_and_aiding():
    """Clean sensors, IMU at the lever arm. For a constant body rate and a constant body
    specific force the attitude (Exp(w dt)) and velocity (the exact mean attitude) steps are
    exact; the position trapezoid errs by dt^3/12 |dv/dt^2| = V W^2 dt^3 / 12 a step, at most
    V W^2 dt^2 T / 12 = 9e-6 m over T = 10 s (W the turn rate): the bound is 2e-5 m."""
    traj = Level(**TURN)
    truth = fly_truth(traj, 10.0)
    sens = measure(truth)
    free = fly(start(truth), truth, sens, aid=False, every=20)
    dp, dv, de = _max_abs(*free.errors(truth))
    assert dp < 2e-5 and dv < 1e-8 and de < 1e-10
    assert truth.euler[-1, 2] == pytest.approx(10.0 * traj.rate)
    aided = fly(start(truth), truth, sens, every=20)
    dp, dv, de = _max_abs(*aided.errors(truth))
    assert dp < 2e-5 and dv < 1e-6 and de < 1e-8
    assert all(u.accepted for u in aided.gnss) and len(aided.gnss) == 99


# --- 3, 4: bias observability and consistency --------------------------------------------

def test_biases_converge_in_a_turn():
    """Constant biases at 1.5-2 of their prior sigma, 90 s of turning with noisy sensors."""
    truth = fly_truth(Level(**TURN), 90.0)
    b_g, b_a = np.array([1.5e-4, -1.0e-4, 1.2e-4]), np.array([0.015, -0.01, 0.02])
    sens = measure(truth, np.random.default_rng(3), b_g, b_a, walk=False)
    filt = start(truth)
    fly(filt, truth, sens, every=1000)
    sigma = np.sqrt(np.diag(filt.covariance))
    err_g, err_a = filt.gyro_bias - b_g, filt.accel_bias - b_a
    assert np.all(np.abs(err_g) < 3 * sigma[9:12]) and np.all(np.abs(err_a) < 3 * sigma[12:15])
    assert np.all(np.abs(err_g) < 1e-5)  # 10 % of the turn-on sigma
    assert np.all(sigma[9:12] < 0.1 * PARAMS.gyro_bias_sigma0)
    assert np.all(sigma[12:15] < 0.2 * PARAMS.accel_bias_sigma0)


@pytest.mark.parametrize('traj, runs', [(Level(**TURN), 12), (Level(**CRUISE), 10)],
                         ids=['turn', 'cruise'])
def test_nees_and_nis_are_consistent(traj, runs):
    """Monte Carlo over seeded runs of 30 s (50 closed-loop runs per scenario: heli eval
    navigation) with every sensor noisy and the filter started off
    the truth by an error drawn from P0: the run-averaged NEES (9 dof) at each second, and the
    run-averaged GNSS NIS (6 dof) at each epoch, lie in their two-sided 95 % bands at >= 90 %
    of the times (5 % fall outside by chance), and their time means lie inside."""
    truth = fly_truth(traj, 30.0)
    nees_runs, nis_runs = [], []
    for seed in range(runs):
        rng = np.random.default_rng(100 + seed)
        log = fly(start(truth, rng=rng), truth, measure(truth, rng))
        nees_runs.append(log.nees)
        nis_runs.append([u.nis for u in log.gnss])
        assert np.mean([u.accepted for u in log.gnss]) > 0.995
    for values, dof in ((np.mean(nees_runs, axis=0), 9), (np.mean(nis_runs, axis=0), 6)):
        lo, hi = chi2_band(dof, runs)
        inside = np.mean((lo < values) & (values < hi))
        assert inside >= 0.9, (dof, inside, values.min(), values.max())
        assert lo < values.mean() < hi, (dof, values.mean(), lo, hi)


# --- 5: lever arm ------------------------------------------------------------------------

def test_lever_arm_compensation():
    """A weave (roll reversals: bank +/- 30 deg at 0.25 Hz, roll acceleration up to
    1.5 rad/s^2) with clean sensors, unaided: with the lever arm the velocity error stays below
    1 mm/s (what is left: the first interval's mean rate stands for the rate at t = 0), without
    it it is the IMU's velocity about the cg, |w x r|, up to 0.6 m/s."""
    truth = fly_truth(Level(speed=30.0, weave=0.2), 8.0)
    sens = measure(truth)
    assert np.abs(np.diff(truth.w[:, 0]) / DT).max() > 1.0
    errors = []
    for lever in (LEVER, (0.0, 0.0, 0.0)):
        log = fly(start(truth, replace(PARAMS, lever_arm=lever)), truth, sens, aid=False,
                  every=5)
        errors.append(np.linalg.norm(log.errors(truth)[1], axis=1).max())
    assert errors[0] < 1e-3
    assert errors[1] > 0.5 and errors[1] > 500 * errors[0]


# --- 6, 7: gates and outage --------------------------------------------------------------

def test_gates_reject_outliers_nans_and_a_frozen_receiver():
    truth = fly_truth(Level(**CRUISE), 30.0)
    sens = measure(truth, np.random.default_rng(6))
    filt = start(truth)
    log = fly(filt, truth, sens, every=1000)
    assert np.mean([u.accepted for u in log.gnss]) > 0.99
    gate = filt.gate_thresholds[6]
    j = len(truth.t_ns) - 1 - GNSS_LAG
    t_j, p_j, v_j = truth.t_ns[j], sens.gnss_p[j], sens.gnss_v[j]
    before = (filt.position, filt.velocity, filt.euler, filt.covariance)

    off = filt.update_gnss(t_j, p_j + [50.0, 0.0, 0.0], v_j)
    assert not off.accepted and off.dof == 6 and off.nis > gate
    assert off.reason == f'gate (NIS {off.nis:.1f} > {gate:.1f})'
    assert re.fullmatch(r'gate \(NIS \d+\.\d > 27\.9\)', off.reason)

    bad = filt.update_gnss(t_j, [math.nan, p_j[1], p_j[2]], v_j)
    assert (bad.accepted, math.isnan(bad.nis), bad.dof, bad.reason) == (False, True, 6,
                                                                        'not finite')
    assert filt.update_altitude(t_j, math.inf).reason == 'not finite'
    for a, b in zip(before, (filt.position, filt.velocity, filt.euler, filt.covariance)):
        np.testing.assert_array_equal(a, b)
    assert filt.update_gnss(t_j, p_j, v_j).accepted

    # frozen: the fix of t_j repeated for 5 s while the truth flies on at 20 m/s
    frozen = []
    t = truth.t_ns
    k0 = len(t) - 1
    for k in range(1, 1001):
        filt.propagate(t[k0] + k * DT_NS, sens.gyro[k0 - 1000 + k - 1],
                       sens.accel[k0 - 1000 + k - 1])  # a straight leg: the same IMU data
        if k % GNSS_EVERY == 0:
            frozen.append(filt.update_gnss(t[k0] + (k - GNSS_LAG) * DT_NS, p_j, v_j))
    accepted = [u.accepted for u in frozen]
    assert len(frozen) == 50 and not any(accepted[2:]), accepted[:5]
    assert all(u.reason.startswith('gate (NIS') for u in frozen[2:])
    p_true = truth.p[k0] + [100.0, 0.0, 0.0]
    assert np.linalg.norm(filt.position[:2] - p_true[:2]) < 1.0  # 5 s on the IMU alone


def test_outage_sigma_grows_and_bounds_the_error():
    """Turning, GNSS lost from 60 s to 90 s (IMU, baro and magnetometer go on): the horizontal
    position sigma grows at every second and bounds the horizontal error at 3 sigma (the
    vertical stays on the barometer)."""
    truth = fly_truth(Level(**TURN), 95.0)
    log = fly(start(truth), truth, measure(truth, np.random.default_rng(7)),
              gnss_gap=(60.0, 90.0))
    t = np.array(log.k) / RATE_HZ
    sigma = np.array(log.sigma_p)
    err = log.errors(truth)[0]
    out = (t >= 60.0) & (t <= 90.0)
    assert np.all(np.diff(sigma[out, :2], axis=0) > 0.0)
    assert np.all(np.abs(err[out, :2]) < 3.0 * sigma[out, :2])
    s60, s90 = sigma[t == 60.0][0, :2], sigma[t == 90.0][0, :2]
    assert np.all(s90 > 1.5 * s60)
    assert np.all(sigma[t == 92.0][0, :2] < 0.5 * s90)


# --- 8, 9: outputs and gates -------------------------------------------------------------

def test_outputs_at_hover_and_for_a_sinusoidal_rate():
    hover = fly_truth(Level(speed=0.0), 1.0)
    filt = start(hover)
    fly(filt, hover, measure(hover), aid=False)
    np.testing.assert_allclose(filt.specific_force, [0.0, 0.0, -G], atol=1e-9)
    np.testing.assert_allclose(filt.angular_accel, 0.0, atol=1e-9)

    # roll rate A sin(2 pi t): its interval means; d/dt = 2 pi A cos(2 pi t)
    amp, n = 0.2, 1000
    t = np.arange(n + 1) * DT
    p_mean = amp * (np.cos(2 * np.pi * t[:-1]) - np.cos(2 * np.pi * t[1:])) / (2 * np.pi * DT)
    filt = start(hover)
    alpha = []
    for k in range(1, n + 1):
        filt.propagate(k * DT_NS, (p_mean[k - 1], 0.0, 0.0), (0.0, 0.0, -G))
        alpha.append(filt.angular_accel)
    last = slice(n - 400, n)  # two whole periods, after the start transient
    tt = t[1:][last]
    basis = np.stack((np.cos(2 * np.pi * tt), np.sin(2 * np.pi * tt)), axis=1)
    (c, s), *_ = np.linalg.lstsq(basis, np.array(alpha)[last, 0], rcond=None)
    assert math.hypot(c, s) == pytest.approx(2 * np.pi * amp, rel=0.1)
    # lag: the Butterworth's phase at 1 Hz (f/fc = 0.05); the held interval means add none
    x = 1.0 / PARAMS.accel_filter_hz
    lag = math.atan2(math.sqrt(2) * x, 1 - x * x)
    assert math.atan2(s, c) == pytest.approx(lag, abs=0.01)
    np.testing.assert_allclose(np.array(alpha)[:, 1:], 0.0, atol=1e-12)

    x12 = filt.state12()
    assert x12.shape == (state.RIGID_BODY_SIZE,)
    np.testing.assert_array_equal(x12[state.POS], filt.position)
    np.testing.assert_array_equal(x12[state.VEL], filt.velocity)
    np.testing.assert_array_equal(x12[state.ATT], filt.euler)
    np.testing.assert_array_equal(x12[state.RATES], filt.rates)
    assert x12[state.P] == pytest.approx(p_mean[-1]) and x12[state.PHI] == filt.euler[0]


def test_gate_thresholds_are_the_chi_square_quantiles():
    for prob in (PARAMS.gate_probability, 0.99, 0.999999):
        filt = NavFilter(replace(PARAMS, gate_probability=prob), 0, P0_NED, (0, 0, 0),
                         (0, 0, 0))
        for dof, threshold in filt.gate_thresholds.items():
            assert threshold == pytest.approx(chi2.ppf(prob, dof), abs=1e-3)
    assert sorted(filt.gate_thresholds) == [1, 3, 6]


def test_euler_covariance_and_attitude_sigma():
    """A small global rotation d moves the Euler angles by J d: a rank-one P_att = d d^T maps
    to (J d)(J d)^T; at a level attitude heading east a global north rotation is a pitch."""
    e = np.array([0.3, -0.4, 2.0])
    d = np.array([1e-6, -2e-6, 1.5e-6])
    de = _euler_of(_exp_so3(d) @ L_BI(*e).T) - e
    np.testing.assert_allclose(euler_covariance(np.outer(d, d), e), np.outer(de, de),
                               rtol=1e-4, atol=1e-22)
    filt = NavFilter(PARAMS, 0, P0_NED, (0, 0, 0), (0.0, 0.0, math.pi / 2))
    filt._P[DTHETA, DTHETA] = np.diag([1e-4, 4e-4, 9e-4])
    np.testing.assert_allclose(filt.attitude_sigma(), [0.02, 0.01, 0.03], rtol=1e-12)


def test_update_reports():
    truth = fly_truth(Level(**CRUISE), 0.5)
    filt = start(truth)
    fly(filt, truth, measure(truth), aid=False)
    t = truth.t_ns[-1]
    ok = filt.update_altitude(t, float(truth.p[-1, 2]))
    assert (ok.accepted, ok.dof, ok.reason) == (True, 1, '') and ok.nis < 1e-20
    mag = filt.update_mag(t, L_BI(*truth.euler[-1]) @ MAG_NED)
    assert mag.accepted and mag.dof == 3
    old = filt.update_gnss(t - 2 * 10 ** 9, truth.p[-1], truth.v[-1])
    assert not old.accepted and old.reason.startswith('no buffered state')


def test_the_compiled_mechanisation_is_the_interpreted_one_bit_for_bit():
    """heli_common.jit compiles with Python's float semantics: each compiled piece of the
    mechanisation equals its source interpreted (py_func) exactly, on random samples at
    small and large delta angles (both branches of the Jacobian's series)."""
    from heli_nav import filter as nf
    rng = np.random.default_rng(3)

    def v3(scale):
        return tuple(rng.normal(0.0, scale, 3).tolist())

    for k in range(200):
        scale = 0.05 if k % 2 else 5.0  # delta angles below and above the series' 1e-2
        a, b, c = v3(1.0), v3(1.0), float(rng.normal())
        q = tuple((np.array(rng.normal(0.0, 1.0, 4)) / 2.0).tolist())
        phi = v3(scale * DT)
        for f, args in ((nf._cross, (a, b)), (nf._add, (a, b, c)), (nf._rotate, (q, a)),
                        (nf._quat_exp, phi), (nf._increment, phi)):
            assert f(*args) == f.py_func(*args), f.__name__
        args = (DT, v3(scale), (*v3(2.0)[:2], -G), tuple(rng.normal(0.0, 0.01, 6).tolist()),
                v3(scale), v3(scale), v3(scale * DT), LEVER)
        assert nf._strapdown(*args) == nf._strapdown.py_func(*args)

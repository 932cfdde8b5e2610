"""Stability margins at the actuators (``heli eval margins``).

The full loop is linearised about a trim of straight, level flight and broken at each
control input in turn (the actuator command, between the fast loop and the servos), the
other three loops closed:

    u_cmd --[input delay]--> servos --> plant --> y (the 13-state the controllers read)
    y --> slow loop (position PID, inverse kinematics, collective law; integral states)
      --[slow hold]--> fast loop (attitude PD, moment inversion) --> u_cmd

* plant ``rotor`` (heli_plant.rotor): the rigid body with the attitude as Euler angles
  (the quaternion's three degrees of freedom), the tip-path-plane flapping a1, b1, the
  main- and tail-rotor inflow, and the second-order servos (their travel and rate limits
  are not in a linear model); plant ``tman``: the TMAN model with its engine lag and
  instantaneous actuators;
* sampled-data effects as delays (the continuous approximation of a zero-order hold, half
  its period): the input delay is the plant's transport delay plus half the fast period,
  the slow loop's command reaches the fast loop half a slow period late. Every delay is a
  Pade approximant (PADE_ORDER), accurate in phase well beyond the crossovers;
* the controllers' laws are linearised numerically at the trim (central differences), on
  a straight path at the trim's velocity with no feed-forward (the path acceleration and
  the attitude rates are zero there) and the priority limits inactive; the estimate is
  taken as the true state;
* the incremental inversion (``inversion: indi``, heli_common.indi) adds what it reads:
  the navigation filter's 2nd-order low-pass of the body rates (its derivative is the
  measured angular acceleration) and of the plant's specific force, and the
  synchronisation filter of the servo positions (the cyclic's flapping lag, the
  collective's and the pedal's inflow leads, then the same low-pass); the servo positions
  and the specific force are then outputs of the plant too (measured after the transport
  delay, as /heli/actuators has them).

Per loop (python-control): gain margin [dB] and its phase-crossover frequency, phase
margin [deg] and its gain-crossover frequency, the delay margin (the smallest phase margin
over its crossover frequency, over all crossovers) and the balanced (skew 0) disk margin;
for the four loops together the multi-loop (MIMO) disk margin at the plant input, the
simultaneous independent gain and phase variation all four loops tolerate.
Requirement: MIL-F-9490D / SAE AS94900, gain margin >= 6 dB and phase margin >= 45 deg.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable, Sequence

import numpy as np

from heli_common.rotations import euler_rates
from heli_common.state import COL, CONTROL_NAMES, CONTROL_SIZE, POS, STATE_SIZE
from heli_common.tman import derivatives as tman_derivatives
from heli_common.tman import trim_level
from heli_common.units import KT_TO_MPS
from heli_fast_ctrl.law import fast_control
from heli_plant import rotor as rt
from heli_slow_ctrl.law import slow_control

from .settings import Settings

#: Order of the Pade approximants of the delays.
PADE_ORDER = 3
#: Flight conditions of the study [kt].
MARGIN_SPEEDS_KT = (0.0, 60.0, 100.0, 150.0)
#: The requirement (MIL-F-9490D / SAE AS94900): gain margin [dB], phase margin [deg].
REQUIRED_GM_DB, REQUIRED_PM_DEG = 6.0, 45.0
#: Frequencies of the disk margins and of the plots [rad/s].
OMEGA = np.logspace(-2, 3, 2000)
#: Central-difference step of the linearisation.
STEP = 1e-6


def _control():
    import control
    return control


def jacobians(f: Callable[[np.ndarray, np.ndarray], np.ndarray], x0: np.ndarray,
              u0: np.ndarray, h: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians (df/dx, df/du) of f(x, u) at (x0, u0)."""
    A, B = _jacobian_of(f, (x0, u0), h)
    return A, B


def pade_delay(delay_s: float, channels: int, order: int = PADE_ORDER):
    """A delay of delay_s [s] on each of ``channels`` signals (Pade approximant; the
    identity for a zero delay) as a python-control StateSpace."""
    ct = _control()
    if delay_s <= 0.0:
        return ct.ss([], [], [], np.eye(channels))
    num, den = ct.pade(delay_s, order)
    one = ct.ss(ct.tf(num, den))
    return ct.append(*([one] * channels))


@dataclasses.dataclass(frozen=True)
class Trim:
    """Linearisation point: speed [m/s], the controllers' 13-state y0 (heli_common.state),
    the plant's own state (rotor: the 16 Euler-angle states; tman: the 13-state) and its
    trim controls u0 [rad]."""

    speed_mps: float
    y0: np.ndarray
    xp0: np.ndarray
    u0: np.ndarray


def _rotor_x16(x_ext: Sequence[float]) -> np.ndarray:
    phi, theta, psi = rt.euler_from_quaternion(*x_ext[rt.Q0:rt.Q3 + 1])
    return np.r_[x_ext[rt.N:rt.VD + 1], phi, theta, psi, x_ext[rt.P:rt.LAMT + 1]]


def _rotor_ext(x16: np.ndarray) -> list[float]:
    q = rt.quaternion_from_euler(x16[6], x16[7], x16[8])
    return [*x16[0:6], *q, *x16[9:16]]


def _specific_force(xd: Sequence[float], euler: Sequence[float], g: float) -> np.ndarray:
    """The specific force [m/s^2; FRD] from the NED acceleration xd[3:6] [m/s^2] at the
    Euler attitude [rad]: what an accelerometer at the cg reads, L_BI (a - g)."""
    from heli_common.rotations import L_BI
    return L_BI(*euler) @ (np.asarray(xd[3:6], dtype=float) - np.array([0.0, 0.0, g]))


def rotor_plant(s: Settings, speed_mps: float, measured: bool = False):
    """The rotor plant from the servo commands [rad] to the 13-state y, linearised about
    its trim: (StateSpace with the servo states, Trim). States: the 16 rigid-body and
    rotor states (Euler attitude), then the four servo positions and rates. measured:
    also the servo positions [rad] and the specific force [m/s^2; FRD] as outputs 13-16
    and 17-19 (what the incremental inversion reads)."""
    ct = _control()
    rp = s.rotor
    x_ext, u0 = rt.trim(rp, speed_mps)
    x16 = _rotor_x16(x_ext)

    def f(x, u):
        xd = rt.derivatives(0.0, _rotor_ext(x), u, rp)
        rates = euler_rates(x[6], x[7], x[9], x[10], x[11])
        return np.r_[xd[0:6], rates, xd[rt.P:rt.LAMT + 1]]
    A16, B16 = jacobians(f, x16, np.asarray(u0, dtype=float))
    n, m = 16, CONTROL_SIZE
    wn, z = rp.servo_wn, rp.servo_zeta
    A = np.zeros((n + 2 * m, n + 2 * m))
    B = np.zeros((n + 2 * m, m))
    A[:n, :n] = A16
    A[:n, n:n + m] = B16                       # the plant sees the servo positions
    A[n:n + m, n + m:] = np.eye(m)              # position' = rate
    A[n + m:, n:n + m] = -wn * wn * np.eye(m)   # rate' = wn^2 (cmd - pos) - 2 zeta wn rate
    A[n + m:, n + m:] = -2.0 * z * wn * np.eye(m)
    B[n + m:, :] = wn * wn * np.eye(m)
    C = np.zeros((STATE_SIZE, n + 2 * m))
    C[:12, :12] = np.eye(12)
    C[12, n + COL] = 1.0                        # dc_eff: the collective servo's position
    if measured:
        Ca = np.zeros((m, n + 2 * m))
        Ca[:, n:n + m] = np.eye(m)
        Fx, Fu = jacobians(lambda x, u: _specific_force(rt.derivatives(0.0, _rotor_ext(x), u,
                                                                        rp), x[6:9], rp.g),
                           x16, np.asarray(u0, dtype=float))
        Cf = np.zeros((3, n + 2 * m))
        Cf[:, :n], Cf[:, n:n + m] = Fx, Fu      # the servo positions are states here
        C = np.vstack([C, Ca, Cf])
    y0 = np.asarray(rt.state13(x_ext, u0), dtype=float)
    return ct.ss(A, B, C, np.zeros((C.shape[0], m))), Trim(speed_mps, y0, x16, np.asarray(u0))


def tman_plant(s: Settings, speed_mps: float, measured: bool = False):
    """The TMAN plant (its engine lag; actuators instantaneous) linearised about its trim:
    (StateSpace from the control positions to the 13-state, Trim); measured: also the
    control positions and the specific force as outputs (see rotor_plant)."""
    ct = _control()
    x0, u0 = trim_level(s.plant, speed_mps, 0.0, (0.0, 0.0, -100.0))
    A, B = jacobians(lambda x, u: np.asarray(tman_derivatives(0.0, x, u, s.plant)), x0, u0)
    C, D = np.eye(STATE_SIZE), np.zeros((STATE_SIZE, CONTROL_SIZE))
    if measured:
        Fx, Fu = jacobians(lambda x, u: _specific_force(tman_derivatives(0.0, x, u, s.plant),
                                                        x[6:9], s.plant.g), x0, u0)
        C = np.vstack([C, np.zeros((CONTROL_SIZE, STATE_SIZE)), Fx])
        D = np.vstack([D, np.eye(CONTROL_SIZE), Fu])
    return ct.ss(A, B, C, D), Trim(speed_mps, x0, x0, u0)


def controller(s: Settings, trim: Trim):
    """The controllers linearised at the trim: (slow, fast_y, fast_s) with slow the
    StateSpace from y (13) to the slow command s = (phi_c, theta_c, psi_c, collective_c)
    with the position-error integrals as states (none without integral action), and the
    fast loop's gains u_cmd = fast_y y + fast_s s (4x13, 4x4)."""
    ct = _control()
    y0 = trim.y0
    p_c, v_c = y0[POS].copy(), y0[3:6].copy()
    psi_c = float(y0[8])
    nz = 3 if s.slow_gains.ki > 0.0 else 0

    def slow(y, z):
        cmd = slow_control(y, p_c, v_c, (0.0, 0.0, 0.0), psi_c, s.slow_gains, s.mapping,
                           integral=z if nz else (0.0, 0.0, 0.0))
        return np.r_[cmd.attitude, cmd.collective]
    z0 = np.zeros(3)
    s0 = slow(y0, z0)
    Dy, Cz = jacobians(slow, y0, z0)
    By = np.zeros((3, STATE_SIZE))
    By[:, POS] = -np.eye(3)                     # z' = p_c - p
    if nz:
        slow_ss = ct.ss(np.zeros((3, 3)), By, Cz, Dy)
    else:
        slow_ss = ct.ss([], [], [], Dy)

    def fast(y, sc):
        return np.asarray(fast_control(y, sc[:3], sc[3], s.fast_gains, s.mapping))
    Fy, Fs = jacobians(fast, y0, s0)
    return slow_ss, Fy, Fs


def _jacobian_of(fn: Callable[..., np.ndarray], args: Sequence[np.ndarray],
                 h: float = STEP) -> list[np.ndarray]:
    """Central-difference Jacobians of fn(*args) with respect to each argument vector."""
    args = [np.asarray(a, dtype=float) for a in args]
    out = []
    for k, a in enumerate(args):
        cols = []
        for i in range(a.size):
            e = np.zeros(a.size)
            e[i] = h * max(1.0, abs(a[i]))
            hi = [b + e if j == k else b for j, b in enumerate(args)]
            lo = [b - e if j == k else b for j, b in enumerate(args)]
            cols.append((np.asarray(fn(*hi)) - np.asarray(fn(*lo))) / (2.0 * e[i]))
        out.append(np.column_stack(cols) if cols else
                   np.zeros((np.asarray(fn(*args)).size, 0)))
    return out


def _low_pass(cutoff_hz: float, channels: int, derivative: bool = False):
    """The navigation filter's 2nd-order Butterworth (heli_common.lowpass) on each channel,
    its output or (derivative) the output's rate."""
    ct = _control()
    wn = 2.0 * math.pi * cutoff_hz
    I, Z = np.eye(channels), np.zeros((channels, channels))
    A = np.block([[Z, I], [-wn * wn * I, -math.sqrt(2.0) * wn * I]])
    B = np.vstack([Z, wn * wn * I])
    C = np.hstack([Z, I]) if derivative else np.hstack([I, Z])
    return ct.ss(A, B, C, np.zeros((channels, channels)))


def _sync_filter(s: Settings):
    """heli_common.indi.SyncFilter: the servo positions (4) through the cyclic's
    first-order flapping lag and the collective's and the pedal's inflow leads, then the
    low-pass."""
    from heli_common.indi import sync_leads
    ct = _control()
    tau = s.fast_gains.cyclic_lag_s
    leads = sync_leads(s.slow_gains, s.fast_gains)
    blocks = []
    for ch in range(CONTROL_SIZE):
        if ch < 2 and tau > 0.0:
            blocks.append(ct.ss(-1.0 / tau, 1.0 / tau, 1.0, 0.0))
        elif ch in leads and leads[ch][1] > 0.0 and leads[ch][0] != 1.0:
            r, t = leads[ch]  # (1 + r t s) / (1 + t s) = r + (1 - r) / (1 + t s)
            blocks.append(ct.ss(-1.0 / t, 1.0 / t, 1.0 - r, r))
        else:
            blocks.append(ct.ss([], [], [], [[1.0]]))
    return _low_pass(s.nav.accel_filter_hz, CONTROL_SIZE) * ct.append(*blocks)


def indi_controller(s: Settings, trim: Trim):
    """The incremental controllers linearised at the trim: a StateSpace from the plant's
    measured outputs w = (y (13), servo positions (4), specific force (3)) to u_cmd (4),
    with the filters' states and the integrals; the slow command reaches the fast loop
    half a slow period late (Pade)."""
    from heli_common.indi import Measured
    ct = _control()
    y0 = trim.y0
    p_c, v_c = y0[POS].copy(), y0[3:6].copy()
    psi_c = float(y0[8])
    nz = 3 if s.slow_gains.ki > 0.0 else 0
    a0 = np.asarray(trim.u0, dtype=float)
    f0 = _trim_specific_force(s, trim)
    w0 = np.zeros(3)

    def meas(w, f, uf):
        return Measured(tuple(w), tuple(f), tuple(uf))

    def slow(y, z, f, uf):
        cmd = slow_control(y, p_c, v_c, (0.0, 0.0, 0.0), psi_c, s.slow_gains, s.mapping,
                           integral=z if nz else (0.0, 0.0, 0.0),
                           measured=meas(w0, f, uf) if s.slow_gains.incremental else None)
        return np.r_[cmd.attitude, cmd.collective]
    z0 = np.zeros(3)
    Sy, Sz, Sf, Su = _jacobian_of(slow, (y0, z0, f0, a0))
    s0 = slow(y0, z0, f0, a0)

    def fast(y, sc, w, uf):
        return np.asarray(fast_control(y, sc[:3], sc[3], s.fast_gains, s.mapping,
                                       measured=meas(w, f0, uf)
                                       if s.fast_gains.incremental else None))
    Fy, Fs, Fw, Fu = _jacobian_of(fast, (y0, s0, w0, a0))
    n_y, m = STATE_SIZE, CONTROL_SIZE
    nw = n_y + m + 3
    sel = {'y': np.eye(nw)[:n_y], 'a': np.eye(nw)[n_y:n_y + m], 'f': np.eye(nw)[n_y + m:]}
    rates = np.eye(n_y)[9:12]                               # p, q, r of the 13-state

    def static(M):
        return ct.ss([], [], [], M)
    w_dot = _low_pass(s.nav.accel_filter_hz, 3, derivative=True) * static(rates @ sel['y'])
    f_meas = _low_pass(s.nav.accel_filter_hz, 3) * static(sel['f'])
    u_f = _sync_filter(s) * static(sel['a'])
    By = np.zeros((3, n_y))
    By[:, POS] = -np.eye(3)                                 # z' = p_c - p
    slow_direct = static(Sy @ sel['y']) + static(Sf) * f_meas + static(Su) * u_f
    if nz:
        slow_ss = slow_direct + ct.ss(np.zeros((3, 3)), By @ sel['y'], Sz, np.zeros((4, nw)))
    else:
        slow_ss = slow_direct
    return (static(Fy @ sel['y']) + static(Fs) * pade_delay(0.5 * s.rates.slow_ns * 1e-9, 4)
            * slow_ss + static(Fw) * w_dot + static(Fu) * u_f)


def _trim_specific_force(s: Settings, trim: Trim) -> np.ndarray:
    """The specific force at the trim [m/s^2; FRD]: gravity's, as the trim is
    unaccelerated."""
    from heli_common.rotations import L_BI
    return L_BI(*trim.y0[6:9]) @ np.array([0.0, 0.0, -s.plant.g])


@dataclasses.dataclass(frozen=True)
class Loops:
    """The loop at the plant input in the negative-feedback convention, L = -K G (4x4,
    CONTROL_NAMES order), and whether the loop with all four closed is stable (and its
    least stable eigenvalue's real part [1/s])."""

    L: object
    stable: bool
    max_real: float


def input_loop(s: Settings, speed_mps: float, plant: str = 'rotor') -> Loops:
    """The full loop broken at the four actuator commands at a trim speed [m/s]."""
    ct = _control()
    fast_s = s.rates.fast_ns * 1e-9
    slow_s = s.rates.slow_ns * 1e-9
    incremental = s.fast_gains.incremental or s.slow_gains.incremental
    if plant == 'rotor':
        if s.rotor is None:
            raise ValueError('plant rotor needs a vehicle file with model: rotor')
        G, trim = rotor_plant(s, speed_mps, incremental)
        in_delay = s.rotor.delay_s + 0.5 * fast_s
    elif plant == 'tman':
        G, trim = tman_plant(s, speed_mps, incremental)
        in_delay = 0.5 * fast_s
    else:
        raise ValueError(f'unknown plant {plant!r} (rotor, tman)')
    G = G * pade_delay(in_delay, CONTROL_SIZE)
    if incremental:
        K = indi_controller(s, trim)
    else:
        slow_ss, Fy, Fs = controller(s, trim)
        K = ct.ss([], [], [], Fy) + ct.ss([], [], [], Fs) * pade_delay(0.5 * slow_s, 4) \
            * slow_ss
    L = -(K * G)
    A, B, C, D = (np.asarray(M) for M in (L.A, L.B, L.C, L.D))
    if np.max(np.abs(D)) > 1e-12:
        raise RuntimeError('the loop at the plant input is not strictly proper')
    ev = np.linalg.eigvals(A - B @ C)
    return Loops(L, bool(np.max(ev.real) < 0.0), float(np.max(ev.real)))


def loop_at(loops: Loops, i: int):
    """The SISO loop of control i with the other three closed (negative feedback)."""
    ct = _control()
    A, B, C = (np.asarray(M) for M in (loops.L.A, loops.L.B, loops.L.C))
    others = [j for j in range(B.shape[1]) if j != i]
    Ai = A - B[:, others] @ C[others, :]
    return ct.ss(Ai, B[:, [i]], C[[i], :], np.zeros((1, 1)))


def frequency_response(L, omega: np.ndarray) -> np.ndarray:
    """L(j omega) of a StateSpace at the frequencies omega [rad/s], (len(omega), outputs,
    inputs), or (len(omega),) for a SISO system (direct solves: no transfer-function
    polynomials, which lose every digit at the loop's order)."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    n = A.shape[0]
    out = np.empty((omega.size, *D.shape), dtype=complex)
    eye = np.eye(n)
    for k, w in enumerate(omega):
        out[k] = (C @ np.linalg.solve(1j * w * eye - A, B) if n else 0.0) + D
    return out[:, 0, 0] if D.shape == (1, 1) else out


def mu_upper_bound(M: np.ndarray) -> float:
    """An upper bound of the structured singular value of the square complex matrix M for
    a diagonal complex perturbation (one scalar per loop): min over positive diagonal D of
    the largest singular value of D M D^-1 (convex in log D), from the Perron scaling of
    |M|. Every D gives an upper bound, so the bound is safe even where the search stops
    early."""
    from scipy.optimize import minimize
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0]))
    vals, vecs = np.linalg.eig(np.abs(M) + 1e-12)
    v = np.abs(vecs[:, np.argmax(vals.real)]) + 1e-12
    w_vals, w_vecs = np.linalg.eig((np.abs(M) + 1e-12).T)
    w = np.abs(w_vecs[:, np.argmax(w_vals.real)]) + 1e-12
    d0 = 0.5 * np.log(w / v)  # Perron scaling D = sqrt(w / v)

    def sv(logd):
        d = np.exp(np.r_[0.0, logd])
        return float(np.linalg.norm(d[:, None] * M / d[None, :], 2))
    start = d0[1:] - d0[0]
    best = min(sv(start), sv(np.zeros(n - 1)))
    res = minimize(sv, start, method='Nelder-Mead',
                   options={'xatol': 1e-6, 'fatol': 1e-9, 'maxiter': 400})
    return min(best, float(res.fun))


def multiloop_disk_margin(L, omega: np.ndarray = OMEGA) -> dict:
    """The balanced (skew 0) multi-loop disk margin at the plant input: the largest alpha
    such that every loop may change by an independent complex factor in the disk of
    radius alpha (gains in [(1 - alpha/2)/(1 + alpha/2), (1 + alpha/2)/(1 - alpha/2)],
    phases up to 2 atan(alpha/2)) at once, alpha = 1 / max over omega of mu(S - I/2), with
    mu's upper bound (so alpha is a guaranteed lower bound at every frequency evaluated:
    every fourth of omega, refined between grid points about the worst; a peak narrower
    than the grid could be missed). Returns disk_margin,
    disk_gm_db [dB], disk_pm_deg [deg], w_disk [rad/s] (the worst frequency)."""
    eye = np.eye(L.ninputs)

    def mus(om):
        return np.array([mu_upper_bound(np.linalg.inv(eye + Lw) - 0.5 * eye)
                         for Lw in frequency_response(L, om)])
    w, mu = _peak(mus, omega[::4])
    alpha = 1.0 / mu
    return {'disk_margin': float(alpha), **_disk_gain_phase(alpha), 'w_disk': float(w)}


def _peak(fn, omega: np.ndarray) -> tuple[float, float]:
    """(frequency, value) of the largest fn (vectorised over frequencies [rad/s]) on omega,
    refined on 41 points between the peak's neighbours."""
    v = fn(omega)
    k = int(np.argmax(v))
    lo, hi = omega[max(k - 1, 0)], omega[min(k + 1, omega.size - 1)]
    fine = np.logspace(np.log10(lo), np.log10(hi), 41)
    vf = fn(fine)
    j = int(np.argmax(vf))
    return (float(fine[j]), float(vf[j])) if vf[j] >= v[k] else (float(omega[k]), float(v[k]))


def _disk_gain_phase(alpha: float) -> dict:
    """Gain [dB] and phase [deg] variations of a balanced disk of radius alpha."""
    gm = math.inf if alpha >= 2.0 else 20.0 * math.log10((1 + alpha / 2) / (1 - alpha / 2))
    return {'disk_gm_db': gm, 'disk_pm_deg': math.degrees(2.0 * math.atan(alpha / 2.0))}


def _crossings(omega: np.ndarray, g: np.ndarray, fn) -> list[float]:
    """Frequencies where g (sampled on omega) changes sign, refined by bisection on fn."""
    out = []
    for k in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0.0)[0]:
        lo, hi = omega[k], omega[k + 1]
        flo = fn(lo)
        for _ in range(60):
            mid = math.sqrt(lo * hi)
            fm = fn(mid)
            if (fm < 0.0) == (flo < 0.0):
                lo, flo = mid, fm
            else:
                hi = mid
        out.append(math.sqrt(lo * hi))
    return out


def loop_margins(L, omega: np.ndarray = OMEGA) -> dict:
    """Margins of a SISO loop L (negative feedback) over omega [rad/s]: gm_db [dB] the
    smallest gain change, up or down, to a phase crossover's critical point (inf: no phase
    crossover) at w_gm [rad/s]; pm_deg [deg] the smallest phase margin over the gain
    crossovers at w_pm [rad/s] (inf: no crossover), 180 deg less the magnitude of the
    phase (principal value; the closed loop's stability is judged on its eigenvalues);
    delay_margin_s [s] the smallest pure delay that reaches -180 deg at a gain crossover,
    (phase + 180 mod 360) over its frequency (inf: no crossover);
    disk_margin (balanced alpha,
    1 / max |S - 1/2|, the peak refined between grid points), disk_gm_db [dB],
    disk_pm_deg [deg]."""

    def at(w):
        return frequency_response(L, np.array([w]))[0]
    resp = frequency_response(L, omega)
    gains = _crossings(omega, np.abs(resp) - 1.0, lambda w: abs(at(w)) - 1.0)
    phases = [w for w in _crossings(omega, resp.imag, lambda w: at(w).imag) if at(w).real < 0.0]
    phases_deg = [(math.degrees(np.angle(at(w))), w) for w in gains]
    pms = [(180.0 - abs(ph), w) for ph, w in phases_deg]
    gms = [(abs(20.0 * math.log10(abs(at(w)))), w) for w in phases]
    pm, w_pm = min(pms) if pms else (math.inf, math.nan)
    gm, w_gm = min(gms) if gms else (math.inf, math.nan)
    # a delay only adds lag: at a crossover of phase ph it takes (ph + 180) mod 360 deg
    dms = [math.radians((ph + 180.0) % 360.0) / w for ph, w in phases_deg]
    alpha = 1.0 / _peak(lambda om: np.abs(1.0 / (1.0 + frequency_response(L, om)) - 0.5),
                        omega)[1]
    return {'gm_db': gm, 'w_gm': w_gm, 'pm_deg': pm, 'w_pm': w_pm,
            'delay_margin_s': max(0.0, min(dms)) if dms else math.inf,
            'disk_margin': alpha, **_disk_gain_phase(alpha)}


def margins_at(s: Settings, speed_kt: float, plant: str = 'rotor',
               multiloop: bool = True) -> dict:
    """Every loop's margins and (unless not multiloop) the multi-loop disk margin at a
    trim speed [kt]."""
    loops = input_loop(s, speed_kt * KT_TO_MPS, plant)
    rows = {name: loop_margins(loop_at(loops, i)) for i, name in enumerate(CONTROL_NAMES)}
    return {'speed_kt': speed_kt, 'plant': plant, 'stable': loops.stable,
            'max_real': loops.max_real, 'loops': rows,
            'multiloop': multiloop_disk_margin(loops.L) if multiloop else None}


def meets(row: dict) -> bool:
    """The requirement for one loop's margins."""
    return row['gm_db'] >= REQUIRED_GM_DB and row['pm_deg'] >= REQUIRED_PM_DEG


#: The vehicle the study flies by default (the higher-fidelity plant), relative to config/.
MARGIN_VEHICLE = 'vehicles/bo105_rotor.yaml'


def study_margins(preset: str, vehicle_file: str | None = None) -> tuple[dict, str, dict]:
    """``heli eval margins``: every loop's margins at MARGIN_SPEEDS_KT on the rotor plant
    and, for comparison, on the TMAN design model the controllers invert (its own trim
    schedule, instantaneous actuators, no rotor); (data, markdown, figures)."""
    from heli_common.config import config_dir

    from .settings import load_settings
    vehicle_file = vehicle_file or str(config_dir() / MARGIN_VEHICLE)
    # (estimated sensing: the incremental inversion needs it; the linear loop takes the
    # estimate as the truth either way)
    s = load_settings('slalom', preset, vehicle_file=vehicle_file, sensing='estimated')
    design = dataclasses.replace(s, plant=s.mapping, rotor=None)
    data = {'preset': preset, 'vehicle_file': str(vehicle_file),
            'required': {'gm_db': REQUIRED_GM_DB, 'pm_deg': REQUIRED_PM_DEG},
            'rotor': [margins_at(s, kt, 'rotor') for kt in MARGIN_SPEEDS_KT],
            'tman': [margins_at(design, kt, 'tman') for kt in MARGIN_SPEEDS_KT]}
    rows = [r for part in ('rotor', 'tman') for r in data[part]]
    data['meets'] = {part: all(meets(m) and r['stable'] for r in data[part]
                               for m in r['loops'].values()) for part in ('rotor', 'tman')}
    md = [f'# Stability margins at the actuators ({preset} preset)', '',
          f'Plant: the rotor model of `{vehicle_file}` (flapping, inflow, servos '
          f'{s.rotor.servo_wn:g} rad/s zeta {s.rotor.servo_zeta:g}, transport delay '
          f'{1e3 * s.rotor.delay_s:g} ms), and the TMAN design model of the same file for '
          'comparison. The loop is broken at each actuator command in turn, the other three '
          'closed; sampled-data holds as half-period delays (fast '
          f'{0.5e-6 * s.rates.fast_ns:g} ms, slow {0.5e-6 * s.rates.slow_ns:g} ms), Pade '
          f'order {PADE_ORDER}. Requirement (MIL-F-9490D / SAE AS94900): GM >= '
          f'{REQUIRED_GM_DB:g} dB, PM >= {REQUIRED_PM_DEG:g} deg. GM is the smaller gain '
          'change, up or down, to instability; the disk margins are balanced (skew 0); the '
          'multi-loop disk margin is a guaranteed lower bound (upper bound of mu).', '',
          '| plant | speed [kt] | loop | GM [dB] | at [rad/s] | PM [deg] | at [rad/s] | '
          'delay margin [ms] | disk GM [dB] | disk PM [deg] | meets |',
          '|---|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        for name, m in r['loops'].items():
            ok = ('**no** (the closed loop is unstable: no margin means anything)'
                  if not r['stable'] else 'yes' if meets(m) else '**no**')
            md.append(f"| {r['plant']} | {r['speed_kt']:g} | {name} | {m['gm_db']:.1f} | "
                      f"{m['w_gm']:.2f} | {m['pm_deg']:.1f} | {m['w_pm']:.2f} | "
                      f"{1e3 * m['delay_margin_s']:.0f} | {m['disk_gm_db']:.1f} | "
                      f"{m['disk_pm_deg']:.1f} | {ok} |")
    md += ['', '| plant | speed [kt] | closed loop stable (max real part [1/s]) | '
           'multi-loop disk margin alpha | disk GM [dB] | disk PM [deg] | at [rad/s] |',
           '|---|---|---|---|---|---|---|']
    for r in rows:
        ml = r['multiloop']
        if not r['stable']:
            md.append(f"| {r['plant']} | {r['speed_kt']:g} | **unstable** ({r['max_real']:.3f}) "
                      '| - | - | - | - |')
            continue
        md.append(f"| {r['plant']} | {r['speed_kt']:g} | {r['stable']} ({r['max_real']:.3f}) | "
                  f"{ml['disk_margin']:.3f} | {ml['disk_gm_db']:.1f} | {ml['disk_pm_deg']:.1f} "
                  f"| {ml['w_disk']:.2f} |")
    verdict = {True: 'meets', False: '**misses**'}
    md += ['', 'The requirement at every loop and every speed: rotor plant '
               f"{verdict[data['meets']['rotor']]} it, design model "
               f"{verdict[data['meets']['tman']]} it."]
    return data, '\n'.join(md), {'margins_bode.png': bode_figure(s)}


def bode_figure(s: Settings, speeds_kt: Sequence[float] = MARGIN_SPEEDS_KT):
    """Bode plots of the four loops (broken at the actuator, the others closed) at each
    speed, rotor plant."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    omega = np.logspace(-1, 2, 600)
    fig, axes = plt.subplots(2, len(speeds_kt), figsize=(4.2 * len(speeds_kt), 6.5),
                             sharex=True, squeeze=False)
    for j, kt in enumerate(speeds_kt):
        loops = input_loop(s, kt * KT_TO_MPS, 'rotor')
        for i, name in enumerate(CONTROL_NAMES):
            resp = frequency_response(loop_at(loops, i), omega)
            axes[0, j].semilogx(omega, 20.0 * np.log10(np.abs(resp)), label=name)
            ph = np.degrees(np.unwrap(np.angle(resp)))
            ph -= 360.0 * np.ceil(ph[0] / 360.0)  # start in (-360, 0]: -180 is the critical line
            axes[1, j].semilogx(omega, ph, label=name)
        axes[0, j].axhline(0.0, color='k', lw=0.6)
        axes[1, j].axhline(-180.0, color='k', lw=0.6)
        axes[0, j].set_title(f'{kt:g} kt')
        axes[1, j].set_xlabel('frequency [rad/s]')
        for ax in axes[:, j]:
            ax.grid(True, which='both', lw=0.3)
    axes[0, 0].set_ylabel('|L| [dB]')
    axes[1, 0].set_ylabel('phase of L [deg]')
    axes[0, 0].legend(fontsize=7)
    fig.suptitle('Loop at each actuator, the other three closed (rotor plant)')
    fig.tight_layout()
    return fig

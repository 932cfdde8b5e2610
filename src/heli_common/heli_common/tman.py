"""The TMAN-like model (the design model the controllers invert, and the plant of the
``paper`` preset): rigid body (Eqs. 1-4), quasi-static linear aerodynamics (Eqs. 26, 28).

Forces per unit mass in body axes (Eq. 26), with the derivatives scheduled on the
airspeed V = |v| (atmosphere at rest)::

    Fx/m = Xu u
    Fy/m = Yv v
    Fz/m = Zddot_trim + Zw w + Z_delta_c dc_eff,   Zddot_trim = -Zw w_trim - g cos(theta_trim)

and angular accelerations (Eq. 28; TMAN form, per unit inertia, Ixz = 0 so Eq. 4
reduces to them)::

    p_dot = Lp p + Lv v + L_delta_a lat
    q_dot = Mq q + Mu u + M_delta_e lon
    r_dot = Nr r + Nv v + Np p + N_delta_r ped

The closed-form trim of straight and level flight at airspeed V follows from these
(``trim_pitch``): tan(theta_trim) = Xu V / g, w_trim = V sin(theta_trim); the trim
collective deviation is then zero at every speed and the trim longitudinal cyclic is
-Mu u_trim / M_delta_e. ``dc_eff`` is the collective after the engine's first-order lag.

With a trim schedule in the vehicle data (``VehicleParams.trim``: pitch theta_t, roll
phi_t and the controls at each airspeed, from the helicopter's own trim) the same
derivatives act about that trim instead (``trim_offsets``)::

    Fx/m = g sin(theta_t)               + Xu (u - u_t)
    Fy/m = -g sin(phi_t) cos(theta_t)   + Yv (v - v_t)
    Fz/m = -g cos(phi_t) cos(theta_t)   + Zw (w - w_t) + Z_delta_c (dc_eff - col_t)
    p_dot = Lp p + Lv (v - v_t) + L_delta_a (lat - lat_t)
    q_dot = Mq q + Mu (u - u_t) + M_delta_e (lon - lon_t)
    r_dot = Nr r + Nv (v - v_t) + Np p + N_delta_r (ped - ped_t)

with (u_t, v_t, w_t) = V (cos theta_t, sin phi_t sin theta_t, cos phi_t sin theta_t) the
body components of the trim airspeed. In trim every derivative of the state is zero; the
literal model is the case theta_t = atan(Xu V / g), phi_t = 0, zero trim controls but
lon_t = -Mu u_t / M_delta_e (kept in its own code path, bit for bit). The schedule is of
forward flight, as the derivatives are: both are looked up on the airspeed alone.

All functions take and return plain sequences of floats in the layout of
:mod:`heli_common.state`; numpy arrays are accepted.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .state import (
    COL,
    CONTROL_SIZE,
    DC_EFF,
    LAT,
    LON,
    PED,
    PHI,
    POS,
    PSI,
    STATE_SIZE,
    THETA,
    VE,
    VN,
)
from .vehicle import MDE, MU, XU, YV, ZDC, ZW, VehicleParams


def trim_pitch(params: VehicleParams, speed_mps: float,
               derivs: Sequence[float] | None = None) -> float:
    """Trim pitch [rad] of straight, level flight at an airspeed [m/s]: atan(Xu V / g)."""
    d = params.derivatives_at(speed_mps) if derivs is None else derivs
    return math.atan(d[XU] * speed_mps / params.g)


def z_trim_accel(params: VehicleParams, speed_mps: float, derivs: Sequence[float]) -> float:
    """Zddot_trim = -Zw w_trim - g cos(theta_trim) [m/s^2; FRD] at an airspeed [m/s] (Eq. 26)."""
    theta_t = math.atan(derivs[XU] * speed_mps / params.g)
    return -derivs[ZW] * speed_mps * math.sin(theta_t) - params.g * math.cos(theta_t)


def trim_offsets(params: VehicleParams, speed_mps: float,
                 derivs: Sequence[float]) -> tuple[float, ...] | None:
    """The constant terms (X0, Y0, Z0 [m/s^2; FRD], L0, M0, N0 [rad/s^2; FRD]) of the
    expansion about the vehicle's trim schedule at an airspeed [m/s], such that
    Fx/m = X0 + Xu u, ..., Fz/m = Z0 + Zw w + Z_delta_c dc, p_dot = L0 + Lp p + Lv v +
    L_delta_a lat, ... (module docstring); None without a schedule (the literal model)."""
    sched = params.trim
    if sched is None:
        return None
    th, ph, lat, lon, col, ped = sched.at(speed_mps)
    g, ct, st, cf, sf = params.g, math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
    u_t, v_t, w_t = speed_mps * ct, speed_mps * sf * st, speed_mps * cf * st
    (xu, yv, zw, zdc, _, lv, lda, _, mu, mde, _, nv, _, ndr) = derivs  # DERIVATIVES order
    lde, mda = params.coupling_at(speed_mps) or (0.0, 0.0)
    return (g * st - xu * u_t, -g * sf * ct - yv * v_t, -g * cf * ct - zw * w_t - zdc * col,
            -lv * v_t - lda * lat - lde * lon, -mu * u_t - mde * lon - mda * lat,
            -nv * v_t - ndr * ped)


def specific_force(params: VehicleParams, u: float, v: float, w: float, collective: float,
                   speed_mps: float, derivs: Sequence[float],
                   offsets: Sequence[float] | None = None) -> tuple[float, float, float]:
    """Aerodynamic force per unit mass (Eq. 26) [m/s^2; FRD].

    u, v, w: body velocity [m/s; FRD]; collective: effective collective deviation [rad];
    speed_mps: airspeed the derivatives are scheduled on [m/s]; derivs: derivatives_at(speed);
    offsets: trim_offsets(params, speed, derivs) (None: the literal model's trim).
    """
    if offsets is None:
        zt = z_trim_accel(params, speed_mps, derivs)
        return derivs[XU] * u, derivs[YV] * v, zt + derivs[ZW] * w + derivs[ZDC] * collective
    return (offsets[0] + derivs[XU] * u, offsets[1] + derivs[YV] * v,
            offsets[2] + derivs[ZW] * w + derivs[ZDC] * collective)


def collective_for(params: VehicleParams, fz: float, w: float, speed_mps: float,
                   derivs: Sequence[float], offsets: Sequence[float] | None = None) -> float:
    """The effective collective deviation [rad] that gives the body Fz/m fz [m/s^2; FRD]
    at body velocity w [m/s; FRD] (Eq. 27): the inverse of specific_force's Z part."""
    if offsets is None:
        return (fz - z_trim_accel(params, speed_mps, derivs) - derivs[ZW] * w) / derivs[ZDC]
    return (fz - offsets[2] - derivs[ZW] * w) / derivs[ZDC]


def angular_accel(derivs: Sequence[float], p: float, q: float, r: float, u: float, v: float,
                  lat: float, lon: float, ped: float,
                  offsets: Sequence[float] | None = None,
                  coupling: Sequence[float] | None = None) -> tuple[float, float, float]:
    """Body angular acceleration (Eq. 28) [rad/s^2; FRD].

    p, q, r [rad/s; FRD]; u, v [m/s; FRD]; lat, lon, ped: cyclic and pedal deviations [rad];
    offsets: trim_offsets (None: the literal model); coupling: (L_delta_e, M_delta_a)
    [rad/s^2/rad], VehicleParams.coupling_at (None: none).
    """
    (_, _, _, _, lp, lv, lda, mq, mu, mde, nr, nv, n_p, ndr) = derivs  # DERIVATIVES order
    if coupling is not None:
        lde, mda = coupling
        o = offsets or (0.0,) * 6
        return (o[3] + lp * p + lv * v + lda * lat + lde * lon,
                o[4] + mq * q + mu * u + mde * lon + mda * lat,
                o[5] + nr * r + nv * v + n_p * p + ndr * ped)
    if offsets is None:
        return (lp * p + lv * v + lda * lat,
                mq * q + mu * u + mde * lon,
                nr * r + nv * v + n_p * p + ndr * ped)
    return (offsets[3] + lp * p + lv * v + lda * lat,
            offsets[4] + mq * q + mu * u + mde * lon,
            offsets[5] + nr * r + nv * v + n_p * p + ndr * ped)


def moments_for(derivs: Sequence[float], p_dot: float, q_dot: float, r_dot: float,
                p: float, q: float, r: float, u: float, v: float,
                offsets: Sequence[float] | None = None,
                coupling: Sequence[float] | None = None) -> tuple[float, float, float]:
    """(lat, lon, ped) [rad] that give the body angular acceleration (p_dot, q_dot,
    r_dot) [rad/s^2; FRD] at rates p, q, r [rad/s] and body velocity u, v [m/s] (Eq. 29):
    the inverse of angular_accel (with coupling, of its 2x2 cyclic block)."""
    (_, _, _, _, lp, lv, lda, mq, mu, mde, nr, nv, n_p, ndr) = derivs  # DERIVATIVES order
    if coupling is not None:
        lde, mda = coupling
        o = offsets or (0.0,) * 6
        r1 = p_dot - o[3] - lp * p - lv * v
        r2 = q_dot - o[4] - mq * q - mu * u
        det = lda * mde - lde * mda
        return ((mde * r1 - lde * r2) / det, (lda * r2 - mda * r1) / det,
                (r_dot - o[5] - nr * r - nv * v - n_p * p) / ndr)
    if offsets is None:
        return ((p_dot - lp * p - lv * v) / lda, (q_dot - mq * q - mu * u) / mde,
                (r_dot - nr * r - nv * v - n_p * p) / ndr)
    return ((p_dot - offsets[3] - lp * p - lv * v) / lda,
            (q_dot - offsets[4] - mq * q - mu * u) / mde,
            (r_dot - offsets[5] - nr * r - nv * v - n_p * p) / ndr)


def derivatives(t: float, x: Sequence[float], u: Sequence[float], params: VehicleParams,
                wind: Sequence[float] = (0.0, 0.0, 0.0)) -> list[float]:
    """State derivative xdot of the plant (Eqs. 1-4, 26, 28, engine lag).

    t [s] (unused: time-invariant); x: state (heli_common.state layout);
    u: actual control positions [rad] (CONTROL_NAMES order); wind: the air's velocity
    [m/s; NED] (the aerodynamics see the air-relative velocity v - wind, and the
    derivatives are scheduled on the airspeed |v - wind|). Returns xdot (list of
    STATE_SIZE, the state's order).
    """
    (_, _, _, vgn, vge, vgd, phi, theta, psi, p, q, r, dc_eff) = x[:STATE_SIZE]
    vn, ve, vd = vgn - wind[0], vge - wind[1], vgd - wind[2]
    lat, lon, col, ped = u[:CONTROL_SIZE]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    # L_BI rows (3-2-1)
    l00, l01, l02 = ct * cp, ct * sp, -st
    l10, l11, l12 = sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct
    l20, l21, l22 = cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct
    ub = l00 * vn + l01 * ve + l02 * vd
    vb = l10 * vn + l11 * ve + l12 * vd
    wb = l20 * vn + l21 * ve + l22 * vd
    speed = math.sqrt(vn * vn + ve * ve + vd * vd)
    d = params.derivatives_at(speed)
    tau = params.engine_tau_s
    if tau > 0.0:
        c_thrust = dc_eff
        dc_dot = (col - dc_eff) / tau
    else:
        c_thrust = col
        dc_dot = 0.0
    off = trim_offsets(params, speed, d)
    cpl = params.coupling_at(speed)
    fx, fy, fz = specific_force(params, ub, vb, wb, c_thrust, speed, d, off)
    if params.mass_scale != 1.0:  # study: the same aerodynamic forces on another mass
        fx, fy, fz = fx / params.mass_scale, fy / params.mass_scale, fz / params.mass_scale
    kz = params.z_force_scale
    if kz != 1.0:  # study: scale the total body Z force, gravity's component included
        g_bz = params.g * l22
        fz = kz * (fz + g_bz) - g_bz
    # Eq. 2: vdot = L_IB f + [0, 0, g]
    an = l00 * fx + l10 * fy + l20 * fz
    ae = l01 * fx + l11 * fy + l21 * fz
    ad = l02 * fx + l12 * fy + l22 * fz + params.g
    # Eq. 3
    tt = st / ct
    theta_dot = q * cf - r * sf
    phi_dot = p + (q * sf + r * cf) * tt
    psi_dot = (q * sf + r * cf) / ct
    # Eq. 28 (= Eq. 4 with Ixz = 0)
    p_dot, q_dot, r_dot = angular_accel(d, p, q, r, ub, vb, lat, lon, ped, off, cpl)
    p_dot *= params.roll_moment_scale
    return [vgn, vge, vgd, an, ae, ad, phi_dot, theta_dot, psi_dot, p_dot, q_dot, r_dot, dc_dot]


def trim_level(params: VehicleParams, speed_mps: float, heading: float = 0.0,
               position_N: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form trim of straight, level, steady flight (the TMAN "simplified trim").

    speed_mps: airspeed [m/s]; heading: track and heading [rad]; position_N [m; NED].
    Returns (x, u): the state (zero rates, wings level, zero sideslip) and the trim
    controls [rad]. The state derivative there is zero (tested to 1e-9). With a
    ``mass_scale`` ms != 1 the same forces act on another mass: tan(theta) = Xu V / (ms g)
    and the collective makes up the thrust, (-ms g cos(theta) - Zddot_trim - Zw w) / Z_delta_c.
    With a trim schedule (``params.trim``) it is the schedule's trim at that speed (roll
    and controls included); the mass study is not defined on a schedule (ValueError).
    """
    if speed_mps < 0.0 or not math.isfinite(speed_mps):
        raise ValueError(f'trim speed must be finite and >= 0, got {speed_mps}')
    if params.trim is not None:
        return _scheduled_trim(params, speed_mps, heading, position_N)
    d = params.derivatives_at(speed_mps)
    ms = params.mass_scale
    theta = math.atan(d[XU] * speed_mps / (ms * params.g))
    u_body = speed_mps * math.cos(theta)
    w_body = speed_mps * math.sin(theta)
    collective = 0.0
    if ms != 1.0:
        collective = (-ms * params.g * math.cos(theta) - z_trim_accel(params, speed_mps, d)
                      - d[ZW] * w_body) / d[ZDC]
    x = np.zeros(STATE_SIZE)
    x[POS] = position_N
    x[VN] = speed_mps * math.cos(heading)
    x[VE] = speed_mps * math.sin(heading)
    x[THETA] = theta
    x[PSI] = heading
    x[DC_EFF] = collective
    u = np.zeros(CONTROL_SIZE)
    u[LON] = -d[MU] * u_body / d[MDE]
    cpl = params.coupling_at(speed_mps)
    if cpl is not None:  # the cyclics that null both moments together
        u[LAT], u[LON], _ = moments_for(d, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, u_body, 0.0, None, cpl)
    u[COL] = collective
    return x, u


def _scheduled_trim(params: VehicleParams, speed_mps: float, heading: float,
                    position_N: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """trim_level on a vehicle with a trim schedule (module docstring)."""
    if params.mass_scale != 1.0:
        raise ValueError('the mass study (mass_scale) is not defined on a trim schedule')
    th, ph, lat, lon, col, ped = params.trim.at(speed_mps)
    x = np.zeros(STATE_SIZE)
    x[POS] = position_N
    x[VN] = speed_mps * math.cos(heading)
    x[VE] = speed_mps * math.sin(heading)
    x[PHI], x[THETA], x[PSI] = ph, th, heading
    x[DC_EFF] = col
    u = np.zeros(CONTROL_SIZE)
    u[LAT], u[LON], u[COL], u[PED] = lat, lon, col, ped
    return x, u

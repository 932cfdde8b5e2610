"""Slow time-scale controller: position PD (Eq. 24), inverse kinematics (Eqs. 18-23),
collective law (Eqs. 15, 27).

The slow loop asks for the inertial acceleration U = (U1, U2, U3) and turns it into a
commanded attitude and collective following the paper step by step:

1. body forces Fx/m = Xu u, Fy/m = Yv v from the mapping's model at the *current*
   state ("found from the aerodynamic model", Eq. 26);
2. Fz/m from the magnitude condition ||F/m|| = ||Ubar|| (Eqs. 14-15), Ubar = (U1, U2,
   U3 - g), with the sign of U3bar; the collective from Eq. 27 with the current w;
3. the reference axes, at heading psi_R and pitch theta_R: in the paper the wind axes of
   the commanded velocity, psi_W and theta_W (Eq. 22), zero sideslip; here turned about
   the vertical by the commanded sideslip beta and pitched as the rule below says (the
   paper's axes from the track speed on), and the two remaining angles from Eqs. 20-21:
   with Ubar' = L_2(theta_R) L_3(psi_R) Ubar = (a, b, c), Eq. 21 is a rotation of (b, c)
   onto (Fy/m, z_W) and Eq. 20 a rotation of (Fx/m, Fz/m) onto (a, z_W),
   z_W = +/- sqrt(b^2 + c^2 - (Fy/m)^2). The paper iterates these transcendental
   equations; their exact solutions are two atan2 differences:
   phi_W = atan2(c, b) - atan2(z_W, Fy/m), alpha = atan2(Fz/m, Fx/m) - atan2(z_W, a);
4. L_BI = L_BW(alpha) L_1(phi_W) L_2(theta_R) L_3(psi_R) (Eq. 23), and its Euler angles.

Then L_IB(commanded) F/m(current state, commanded collective) = Ubar exactly (Eq. 13),
whatever the reference axes and so whatever the sideslip: the forces are those of the
current state (at sideslip its body v, with the mapping's Yv v, and its u, with Xu u).
A request with ||Ubar||^2 < (Fx/m)^2 + (Fy/m)^2 has no solution (Eq. 15): Fz is then
set to zero, the rotation is the nearest one, and the command is flagged infeasible.

With ``SlowGains.incremental`` (not in the paper; preset ``indi``) steps 1-2 take the
measured specific force instead of the model (heli_common.indi): Fx/m, Fy/m as measured,
the collective as the measured (synchronised) one plus the increment that closes the gap
in Fz/m with the mapping's Z_delta_c.

Sideslip (not in the paper: it flies zero sideslip, the nose on the track): the body
holds the commanded heading psi_c where the sideslip envelope allows it. With V_h the
commanded air-relative horizontal speed, chi its track, V_free and V_track the
parameters ``sideslip.free_speed_mps`` and ``sideslip.track_speed_mps``::

    k        = smoothstep((V_h - V_free) / (V_track - V_free))
    beta     = clamp(wrap(chi - psi_c), -pi (1 - k), pi (1 - k))   (air from the right > 0)
    psi_R    = chi - beta
    theta_R  = k theta_W + (1 - k) theta_0

where theta_0 is the pitch that makes Eq. 20's alpha zero (Eq. 20's rotation, onto
(Fx/m, Fz/m) directly: theta_0 = atan2(z_0, Fx/m) - atan2(c0, a0) with
(a0, ., c0) = L_3(psi_R) Ubar, z_0 = +/- sqrt(a0^2 + c0^2 - (Fx/m)^2)). So below V_free
any sideslip is flown (sideward and rearward flight, and hover, where the track is
undefined) and the body's x axis is on psi_R = psi_c: the commanded heading is psi_c
exactly; the allowed |beta| shrinks (C1 in V_h) to zero at V_track, and at and above it
the paper's zero-sideslip wind axes are flown unchanged (k = 1, theta_0 not used). The
commanded attitude is continuous in the commanded velocity and heading (flying
backwards, through hover, in a vertical climb) except where no rule can be: a heading
asked exactly opposite the track between V_free and V_track, where the envelope turns
the nose to one side (wrap gives +pi, so beta = +pi (1 - k)) and a small change of the
track to the other. A rule continuous there too cannot exist: at V_free the commanded
heading goes once round as psi_c does, at V_track not at all.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from heli_common.horizon import Horizon, interpolate
from heli_common.indi import Measured, incremental_collective
from heli_common.rotations import L_BI, euler_from_L_BI, wrap_pi
from heli_common.schema import pd_gains
from heli_common.state import ATT, PHI, POS, PSI, THETA, VEL
from heli_common.tman import collective_for, specific_force, trim_offsets
from heli_common.vehicle import VehicleParams


@dataclass(frozen=True)
class SlowGains:
    """Gains of the slow loop.

    kp [1/s^2], kd [1/s]: s^2 + kd s + kp per inertial axis (Eq. 24).
    accel_feedforward: add the commanded acceleration to U (not in the paper).
    sideslip_free_speed, sideslip_track_speed: the sideslip envelope [m/s] on the commanded
    air-relative horizontal speed: any sideslip below the first, none from the second
    (module docstring).
    attitude_feedforward: also give the fast loop the commanded attitude's rates and
    accelerations, those of the path's own attitude (:func:`attitude_feedforward`; not in
    the paper; needs accel_feedforward).
    ki [1/s^3]: integral of the position error (not in the paper; 0: none), ki_limit
    [m/s^2]: bound of ki * integral per axis; ki_band [m] and ki_band_rate [m/s]: an
    axis integrates while its position error or its velocity error is within its band
    (see :func:`integrate`).
    max_vertical_fb, max_total_fb: priority limits of the feedback part of U, max_accel:
    of the whole of U, feed-forward included [m/s^2] (:func:`pseudo_control`; None:
    unlimited, as in the paper); max_accel_longitudinal, max_accel_lateral: of the
    horizontal part of U along and across the heading [m/s^2] (the tilt each cyclic axis
    reverses in time; None: max_accel); braking: the deceleration the horizontal position
    feedback counts on [m/s^2] (:func:`braking_velocity`; None: the linear law).
    """

    kp: float
    kd: float
    accel_feedforward: bool
    sideslip_free_speed: float
    sideslip_track_speed: float
    attitude_feedforward: bool = False
    max_vertical_fb: float | None = None
    max_total_fb: float | None = None
    max_accel: float | None = None
    ki: float = 0.0
    ki_limit: float = 0.0
    ki_band: float = 0.0
    ki_band_rate: float = 0.0
    #: invert the forces incrementally (INDI, heli_common.indi) instead of by the model
    incremental: bool = False
    #: the factor on the mapping's Z_delta_c the collective increment is computed with
    effectiveness_scale: float = 1.0
    max_accel_longitudinal: float | None = None
    max_accel_lateral: float | None = None
    braking: float | None = None
    #: the collective's vertical-force lead over its quasi-static value while the inflow
    #: settles, (ratio [-], time constant [s]), that the synchronisation models
    #: (heli_common.indi.SyncFilter; (1, 0): none)
    collective_lead: tuple[float, float] = (1.0, 0.0)

    @classmethod
    def from_parameters(cls, values: dict) -> 'SlowGains':
        """From the heli_slow_ctrl parameter values, checked by heli_common.schema (where
        every range and rule is written: positive gains, the sideslip envelope, the integral
        and priority rules, attitude feed-forward only with acceleration feed-forward)."""
        kp, kd = pd_gains(values, 'heli_slow_ctrl')
        on = values['priority.enabled']
        return cls(kp, kd, values['accel_feedforward'], values['sideslip.free_speed_mps'],
                   values['sideslip.track_speed_mps'], values['attitude_feedforward'],
                   values['priority.feedback_vertical_mps2'] if on else None,
                   values['priority.feedback_total_mps2'] if on else None,
                   values['priority.total_mps2'] if on else None,
                   values['integral.ki'], values['integral.limit_mps2'],
                   values['integral.band_m'], values['integral.band_mps'],
                   values['inversion'] == 'indi', values['indi.effectiveness_scale'],
                   values['priority.longitudinal_mps2'] if on else None,
                   values['priority.lateral_mps2'] if on else None,
                   values['priority.braking_mps2'] if on else None,
                   (values['indi.collective_lead_ratio'],
                    values['indi.collective_lead_time_s']))


@dataclass(frozen=True)
class SlowCommand:
    """Output of one slow-loop evaluation.

    attitude: commanded (phi, theta, psi) [rad]; collective: commanded deviation [rad];
    U: pseudo-control (U1, U2, U3) [m/s^2; NED]; infeasible: Eq. 15 (or Eq. 21) had no
    real solution, the command is the nearest one (see module docstring);
    attitude_rate [rad/s], attitude_accel [rad/s^2]: the commanded Euler angles' rates and
    accelerations for the fast loop (zero unless ``attitude_feedforward``);
    integral: the position-error integral for the next tick [m s; NED] (zero unless ki);
    limited: the feedback was cut by the priority limits at this tick.
    """

    attitude: tuple[float, float, float]
    collective: float
    U: tuple[float, float, float]
    infeasible: bool
    attitude_rate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attitude_accel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    integral: tuple[float, float, float] = (0.0, 0.0, 0.0)
    limited: bool = False


def smoothstep(s: float) -> float:
    """C1 step: 0 for s <= 0, 1 for s >= 1, 3 s^2 - 2 s^3 between."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 1.0
    return s * s * (3.0 - 2.0 * s)


def wind_angles(v_c: Sequence[float], psi_c: float,
                gains: SlowGains) -> tuple[float, float, float, float]:
    """(psi_W, theta_W, beta, free): the wind-axis heading and flight-path angle [rad] of
    the commanded air-relative velocity v_c [m/s; NED] (Eq. 22; at zero horizontal speed
    the heading is 0 and the flight-path angle that of the vertical speed), the commanded
    sideslip beta [rad] that holds the commanded heading psi_c [rad] within the sideslip
    envelope, and free = 1 - k [-], how free the sideslip is (module docstring): the
    arguments of :func:`invert`."""
    vn, ve, vd = float(v_c[0]), float(v_c[1]), float(v_c[2])
    vh = math.hypot(vn, ve)
    lo, hi = gains.sideslip_free_speed, gains.sideslip_track_speed
    k = smoothstep((vh - lo) / (hi - lo))
    chi = math.atan2(ve, vn)
    allowed = math.pi * (1.0 - k)
    beta = min(max(wrap_pi(chi - psi_c), -allowed), allowed)
    return chi, math.atan2(-vd, vh), beta, 1.0 - k


def braking_velocity(distance: float, k: float, decel: float) -> float:
    """The closing speed [m/s] toward a point distance [m] (>= 0) away from which the
    deceleration decel [m/s^2] stops on it (the square-root controller of ArduPilot's
    AC_PosControl): k distance (k [1/s]) up to distance decel / k^2, then
    sqrt(2 decel (distance - decel / (2 k^2))), the same value and slope there (C1).
    Closing at the speed it gives decelerates at k^2 distance <= decel on the linear part
    and at exactly decel beyond."""
    linear = decel / (k * k)
    if distance <= linear:
        return k * distance
    return math.sqrt(2.0 * decel * (distance - 0.5 * linear))


def braking_error(e0: float, e1: float, e2: float,
                  gains: SlowGains) -> tuple[float, float, float]:
    """The position error [m; NED], components e0, e1, e2 as floats, that the proportional
    term acts on: the error itself, except that with ``gains.braking`` the horizontal
    part's velocity demand (kp / kd) e of the cascaded form kp e + kd e_dot = kd ((kp / kd)
    e + e_dot) is the braking-aware one, :func:`braking_velocity` with k = kp / kd and the
    deceleration gains.braking, along e's horizontal direction. Equal to the error while
    the horizontal error is within braking kd^2 / kp^2 (the linear region: small-signal
    analyses unchanged)."""
    if gains.braking is None:
        return e0, e1, e2
    h = math.hypot(e0, e1)
    k = gains.kp / gains.kd
    if h <= gains.braking / (k * k):
        return e0, e1, e2
    f = braking_velocity(h, k, gains.braking) / (k * h)
    return e0 * f, e1 * f, e2


def pseudo_control(p_N: Sequence[float], v_N: Sequence[float], p_c: Sequence[float],
                   v_c: Sequence[float], a_c: Sequence[float], gains: SlowGains,
                   integral: Sequence[float] = (0.0, 0.0, 0.0),
                   psi: float = 0.0) -> tuple[np.ndarray, bool]:
    """U = Kp (p_c - p) + Kd (v_c - v) [+ Ki z] [+ a_c], the closed loop of Eq. 24
    (the integral z [m s; NED] not in the paper) [m/s^2; NED], and whether a priority
    limit cut it.

    p_N, p_c [m; NED]; v_N, v_c [m/s; NED]; a_c [m/s^2; NED]; psi: the heading the
    longitudinal and lateral limits are taken in [rad]. Ki z is bounded to
    +/- ki_limit per axis. With ``gains.braking`` (not in the paper) the horizontal
    position error is first made braking-aware (:func:`braking_error`: the closing speed
    it asks is one the deceleration gains.braking stops from; linear for small errors).
    With priority limits (not in the paper; height before horizontal, as PX4 does it)
    the feedback part is limited before the feed-forward is added: its down component to
    +/- max_vertical_fb, then its horizontal part to the magnitude that the total limit
    leaves, sqrt(max_total_fb^2 - U_d^2), keeping its direction (:func:`_priority`). A
    large position error then asks for a bounded attitude change, and height is held
    first. The sum with the feed-forward is limited the same way to max_accel, its down
    component to max_vertical_fb plus the path's own (the feed-forward follows the path;
    a path that asks for more than the aircraft should fly is flown at that limit).
    Both horizontal limits are also bounded along and across the heading psi, by
    max_accel_longitudinal and max_accel_lateral (:func:`_priority`'s ellipse).
    """
    # (per component on floats: the same operations, in the same order, as on arrays)
    e = braking_error(float(p_c[0]) - float(p_N[0]), float(p_c[1]) - float(p_N[1]),
                      float(p_c[2]) - float(p_N[2]), gains)
    kp, kd = gains.kp, gains.kd
    u0, u1, u2 = (kp * e[i] + kd * (float(v_c[i]) - float(v_N[i])) for i in range(3))
    if gains.ki > 0.0:
        ki, lo, hi = gains.ki, -gains.ki_limit, gains.ki_limit
        u0 = u0 + _clip(ki * float(integral[0]), lo, hi)
        u1 = u1 + _clip(ki * float(integral[1]), lo, hi)
        u2 = u2 + _clip(ki * float(integral[2]), lo, hi)
    cut = False
    if gains.max_total_fb is not None:
        u0, u1, u2, cut = _priority(u0, u1, u2, gains.max_vertical_fb, gains.max_total_fb,
                                    psi, gains)
    if gains.accel_feedforward:
        u0, u1, u2 = u0 + float(a_c[0]), u1 + float(a_c[1]), u2 + float(a_c[2])
        if gains.max_total_fb is not None:
            u0, u1, u2, cut2 = _priority(u0, u1, u2, _vertical_room(a_c, gains),
                                         gains.max_accel, psi, gains)
            cut = cut or cut2
    return np.array((u0, u1, u2)), cut


def _clip(v: float, lo: float, hi: float) -> float:
    """np.clip(v, lo, hi) of one float (the same result: a NaN passes, a tie keeps the
    bound), lo <= hi not NaN."""
    if v == v:
        v = v if v > lo else lo
        v = v if v < hi else hi
    return v


def _vertical_room(a_c: Sequence[float], gains: SlowGains) -> float:
    """The bound of the vertical part of feedback plus feed-forward [m/s^2]: the feedback's
    own bound on top of the path's vertical acceleration a_c[2] (the feed-forward follows
    the path; only the feedback is limited), at most max_accel."""
    return min(gains.max_vertical_fb + abs(float(a_c[2])), gains.max_accel)


def _priority(u0: float, u1: float, u2: float, vertical: float, total: float, psi: float,
              gains: SlowGains | None) -> tuple[float, float, float, bool]:
    """U = (u0, u1, u2) [m/s^2; NED] as floats with |U_d| <= vertical, then U_h within the
    ellipse whose semi-axes along and across the heading psi [rad] are room = sqrt(total^2
    - U_d^2), each at most gains.max_accel_longitudinal and gains.max_accel_lateral (the
    circle of radius room without them), scaled onto it keeping its direction: (u0, u1,
    u2, whether that changed it)."""
    cut = abs(u2) > vertical
    u2 = min(max(u2, -vertical), vertical)
    room = math.sqrt(total * total - u2 * u2)
    if room <= 0.0:  # the vertical part takes all of it: no horizontal room at all
        return 0.0, 0.0, u2, cut or bool(u0 != 0.0 or u1 != 0.0)
    lon = lat = room
    if gains is not None and gains.max_accel_longitudinal is not None:
        lon = min(room, gains.max_accel_longitudinal)
    if gains is not None and gains.max_accel_lateral is not None:
        lat = min(room, gains.max_accel_lateral)
    c, s = math.cos(psi), math.sin(psi)
    scale = math.hypot((c * u0 + s * u1) / lon, (c * u1 - s * u0) / lat)
    if scale > 1.0:
        return u0 / scale, u1 / scale, u2, True
    return u0, u1, u2, cut


# (row by row: numpy builds a matrix from a flat sequence faster than from nested rows)
def _rot2(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array((c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)).reshape(3, 3)


def _rot1(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array((1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)).reshape(3, 3)


def _rot3(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array((c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)).reshape(3, 3)


def air_data(x: Sequence[float], mapping: VehicleParams,
             wind: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple:
    """What :func:`invert` takes from the state besides its attitude: (v_N, speed, der,
    off), the air-relative velocity of state x in the wind [m/s; NED] (an array), the
    airspeed |v_N| [m/s] and the mapping's derivatives and trim offsets there."""
    v_N = np.asarray(x[VEL], dtype=float) - np.asarray(wind, dtype=float)
    speed = math.sqrt(v_N.dot(v_N))  # = np.linalg.norm(v_N), which is sqrt(v_N.dot(v_N))
    der = mapping.derivatives_at(speed)
    return v_N, speed, der, trim_offsets(mapping, speed, der)


def invert(U: Sequence[float], x: Sequence[float], psi_w: float, theta_w: float,
           mapping: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0),
           measured: Measured | None = None, effectiveness_scale: float = 1.0,
           beta: float = 0.0, free: float = 0.0, air: tuple | None = None,
           ) -> tuple[tuple[float, float, float], float, bool]:
    """Collective law and inverse kinematics (Eqs. 13-15, 18-23, 27).

    U: pseudo-control [m/s^2; NED]; x: plant state (its air-relative body velocities
    give the forces); psi_w, theta_w: wind-axis heading and flight-path angle [rad]
    (Eq. 22); beta [rad], free [-]: the commanded sideslip and how free it is
    (:func:`wind_angles`; 0, 0: the paper): the reference axes are the wind axes turned by
    -beta about the vertical and pitched by (1 - free) theta_w + free theta_0 (module
    docstring), and the commanded body y axis is normal to their x axis (beta = 0: zero
    sideslip; free = 1: alpha = 0, the body x axis on the reference heading, so the
    commanded heading is psi_w - beta exactly); mapping: the controller's own
    vehicle model; wind: the controller's estimate of the air's velocity [m/s; NED];
    measured: the filtered specific force and actuator positions: given, Fx/m and Fy/m
    are the measured ones and the collective
    the incremental one (heli_common.indi, with Z_delta_c times effectiveness_scale),
    instead of Eqs. 26-27. air: :func:`air_data` of (x, mapping, wind) when the caller
    has it (None: taken here).
    Returns (commanded attitude [rad], collective [rad], infeasible).
    """
    g = mapping.g
    Ubar = np.array([U[0], U[1], U[2] - g], dtype=float)
    v_N, speed, der, off = air_data(x, mapping, wind) if air is None else air
    # (ndarray.dot: the BLAS product @ calls, with less overhead at these sizes; floats
    # out of the products from here on)
    ub, vb, wb = L_BI(x[PHI], x[THETA], x[PSI]).dot(v_N).tolist()
    if measured is None:
        fx, fy, _ = specific_force(mapping, ub, vb, wb, 0.0, speed, der, off)  # Eq. 26
    else:
        fx, fy = measured.specific_force[0], measured.specific_force[1]
    sgn = 1.0 if Ubar[2] > 0.0 else -1.0                           # sign of U3bar
    r2 = float(Ubar.dot(Ubar)) - fx * fx - fy * fy
    infeasible = r2 < 0.0
    fz = sgn * math.sqrt(max(r2, 0.0))                             # Eq. 15
    if measured is None:
        collective = collective_for(mapping, fz, wb, speed, der, off)  # Eq. 27
    else:
        collective = incremental_collective(fz, measured, mapping, speed,
                                            effectiveness_scale)
    L_head = _rot3(psi_w - beta)
    theta_r = theta_w
    if free > 0.0:  # the pitch with alpha = 0 (Eq. 20 solved for it), weighted by free
        a0, _, c0 = L_head.dot(Ubar).tolist()
        z0 = sgn * math.sqrt(max(a0 * a0 + c0 * c0 - fx * fx, 0.0))
        theta_0 = wrap_pi(math.atan2(z0, fx) - math.atan2(c0, a0))
        theta_r = (1.0 - free) * theta_w + free * theta_0
    L_pre = _rot2(theta_r).dot(L_head)
    a, b, c = L_pre.dot(Ubar).tolist()                             # Eq. 18 before the bank
    zw2 = b * b + c * c - fy * fy
    infeasible = infeasible or zw2 < 0.0
    z_w = sgn * math.sqrt(max(zw2, 0.0))
    phi_w = math.atan2(c, b) - math.atan2(z_w, fy)                 # Eq. 21
    alpha = math.atan2(fz, fx) - math.atan2(z_w, a)                # Eq. 20
    L = _rot2(alpha).dot(_rot1(phi_w)).dot(L_pre)                  # Eq. 23
    return euler_from_L_BI(L), collective, infeasible


def slow_control(x: Sequence[float], p_c: Sequence[float], v_c: Sequence[float],
                 a_c: Sequence[float], psi_c: float, gains: SlowGains,
                 mapping: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0),
                 steady_wind: Sequence[float] | None = None,
                 integral: Sequence[float] = (0.0, 0.0, 0.0),
                 measured: Measured | None = None) -> SlowCommand:
    """One evaluation of the slow loop (integral: the position-error integral [m s; NED]).

    x: plant state (heli_common.state layout); p_c [m; NED], v_c [m/s; NED],
    a_c [m/s^2; NED], psi_c [rad]: the commanded path at this tick; wind: the
    controller's wind estimate [m/s; NED] (air data: gusts included): the forces of
    Eqs. 26-27 come from the air-relative state; steady_wind [m/s; NED] (None: wind):
    the wind axes of Eq. 22 are those of the commanded air-relative velocity
    v_c - steady_wind (a path-level frame: gusts must not swing the commanded heading);
    measured: the filtered specific force and actuator positions (needed with
    ``gains.incremental``: a ValueError without them).
    """
    if gains.incremental and measured is None:
        raise ValueError('the incremental slow loop needs the measured specific force and '
                         'actuator positions')
    U, cut = pseudo_control(x[POS], x[VEL], p_c, v_c, a_c, gains, integral, psi_c)
    aw = wind if steady_wind is None else steady_wind
    axes = wind_angles([float(v_c[i]) - float(aw[i]) for i in range(3)], psi_c, gains)
    attitude, collective, infeasible = invert(U, x, axes[0], axes[1], mapping, wind,
                                              measured if gains.incremental else None,
                                              gains.effectiveness_scale, *axes[2:])
    return SlowCommand(attitude, collective, (float(U[0]), float(U[1]), float(U[2])), infeasible,
                       integral=tuple(float(v) for v in integral), limited=cut)


#: Difference step of the attitude feed-forward [s] (see attitude_feedforward).
FF_STEP_S = 0.05


def path_attitude(x: Sequence[float], ref, att0: Sequence[float], gains: SlowGains,
                  mapping: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """The attitude [rad] that flies the path sample ``ref`` (PathSample) with no tracking
    error: the inverse kinematics of U = a_c (within the priority limits) at position p_c
    and velocity v_c, the forces
    from that attitude's own body velocity (two fixed-point passes from att0 [rad]), in
    the steady wind [m/s; NED] (the path attitude does not follow the gusts)."""
    xr = [float(v) for v in x]
    xr[POS], xr[VEL], xr[ATT] = ref.p, ref.v, att0
    psi_w, theta_w, beta, free = wind_angles(
        [float(ref.v[i]) - float(wind[i]) for i in range(3)], ref.psi, gains)
    a_c = tuple(float(v) for v in ref.a)
    if gains.max_accel is not None:  # the path as the limited loop flies it
        a_c = _priority(*a_c, _vertical_room(a_c, gains), gains.max_accel, ref.psi, gains)[:3]
    air = air_data(xr, mapping, wind)  # (the same for both passes: only the attitude moves)
    for _ in range(2):
        att, _, _ = invert(a_c, xr, psi_w, theta_w, mapping, wind, beta=beta, free=free,
                           air=air)
        xr[ATT] = att
    return np.array(xr[ATT])


def attitude_feedforward(t: float, x: Sequence[float], horizon: Horizon, att0: Sequence[float],
                         gains: SlowGains, mapping: VehicleParams,
                         wind: Sequence[float] = (0.0, 0.0, 0.0), ref=None):
    """Rates [rad/s] and accelerations [rad/s^2] of the commanded Euler angles at t [s].

    The commanded attitude is the path attitude (:func:`path_attitude`) plus a feedback
    part that is small and slow when the loop tracks; its derivatives are taken as the path
    attitude's, by second-order one-sided differences over h = FF_STEP_S on the horizon's
    quintic interpolation: rate = (-3 a0 + 4 a1 - a2) / (2 h), accel = (a0 - 2 a1 + a2) / h^2
    (yaw unwrapped). h is short so that a kink of the path's acceleration (the start of a
    manoeuvre) spoils at most the ticks within 2 h before it. The derivatives do not depend
    on the state, so they leave the loop's eigenvalues as designed. ref: the horizon's
    sample at t (``interpolate(horizon, t)``) when the caller has it (None: taken here).
    """
    h = FF_STEP_S
    t2 = min(t + 2.0 * h, float(horizon.times[-1]))
    h = 0.5 * (t2 - t)
    if h <= 0.0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    refs = [interpolate(horizon, t) if ref is None else ref,
            interpolate(horizon, t + h), interpolate(horizon, t + 2 * h)]
    a0, a1, a2 = (path_attitude(x, r, att0, gains, mapping, wind).tolist() for r in refs)
    a1[2] = a0[2] + wrap_pi(a1[2] - a0[2])
    a2[2] = a1[2] + wrap_pi(a2[2] - a1[2])
    h2, hh = 2.0 * h, h * h
    return (tuple((-3.0 * a0[i] + 4.0 * a1[i] - a2[i]) / h2 for i in range(3)),
            tuple((a0[i] - 2.0 * a1[i] + a2[i]) / hh for i in range(3)))


def integrate(cmd: SlowCommand, x: Sequence[float], p_c: Sequence[float], v_c: Sequence[float],
              gains: SlowGains, dt: float) -> tuple[float, float, float]:
    """The position-error integral for the next tick [m s; NED]: z + (p_c - p) dt over
    the slow period dt [s], with conditional integration as anti-windup: frozen while a
    priority limit cuts the feedback; per axis, frozen while both the position error is
    outside +/- ki_band [m] and the velocity error |v_c - v| outside +/- ki_band_rate
    [m/s] (a large transient is the proportional and derivative parts' job: integrating
    it only makes overshoot; a small error, or a steady offset however large, which has
    no velocity error, is integrated), and while Ki z sits at ki_limit and the error
    would push it further."""
    if gains.ki <= 0.0 or cmd.limited:
        return cmd.integral
    ki, limit, band, band_rate = gains.ki, gains.ki_limit, gains.ki_band, gains.ki_band_rate
    p, v = x[POS], x[VEL]
    out = []
    for i in range(3):  # (per axis on floats)
        z = float(cmd.integral[i])
        e = float(p_c[i]) - float(p[i])
        ev = float(v_c[i]) - float(v[i])
        frozen = ((abs(ki * z) >= limit and _sign(e) == _sign(z))
                  or (abs(e) > band and abs(ev) > band_rate))
        out.append(z if frozen else z + e * dt)
    return tuple(out)


def _sign(v: float) -> float:
    """np.sign of a float: -1.0, 0.0 or 1.0 (NaN for NaN)."""
    return 1.0 if v > 0.0 else -1.0 if v < 0.0 else 0.0 if v == 0.0 else v


def slow_tick(t: float, x: Sequence[float], horizon: Horizon, gains: SlowGains,
              mapping: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0),
              steady_wind: Sequence[float] | None = None,
              integral: Sequence[float] = (0.0, 0.0, 0.0), dt: float = 0.0,
              measured: Measured | None = None) -> SlowCommand:
    """The slow loop's tick at time t [s]: the commanded path interpolated from the last
    trajectory horizon, then :func:`slow_control` on the integral of the ticks before
    (and, with ``attitude_feedforward``, the attitude rates and accelerations). The
    command's ``integral`` is the one for the next tick, dt [s] later (:func:`integrate`).
    Used by the batch simulator and the node."""
    ref = interpolate(horizon, t)
    cmd = slow_control(x, ref.p, ref.v, ref.a, ref.psi, gains, mapping, wind, steady_wind,
                       integral, measured)
    extra = {'integral': integrate(cmd, x, ref.p, ref.v, gains, dt)}
    if gains.attitude_feedforward:
        extra['attitude_rate'], extra['attitude_accel'] = attitude_feedforward(
            t, x, horizon, cmd.attitude, gains, mapping,
            wind if steady_wind is None else steady_wind, ref)
    return dataclasses.replace(cmd, **extra)

"""Slow time-scale controller: position PD (Eq. 24), inverse kinematics (Eqs. 18-23),
collective law (Eqs. 15, 27).

The slow loop asks for the inertial acceleration U = (U1, U2, U3) and turns it into a
commanded attitude and collective such that, at that attitude (the fast states having
"already reached their steady-state values"),

    L_IB F/m = (U1, U2, U3 - g) = Ubar          (Eq. 13)

with the body forces of the mapping's own model (Eq. 26) evaluated at the actual
air-relative velocity seen in the commanded body axes. The paper reduces Eqs. 20-21 to
transcendental equations in alpha and phi_W and iterates; with the TMAN force model
the same conditions have a closed-form solution, used here:

* zero sideslip: the body y axis is normal to the wind-axis direction d (Eq. 22),
* Eq. 21 (side force): (L_BI Ubar)_y = Yv v  <=>  e_y . (Ubar - Yv v_N) = 0,
* Eq. 20 (axial force): (L_BI Ubar)_x = Xu u  <=>  e_x . (Ubar - Xu v_N) = 0,

so e_y is along d x (Ubar - Yv v_N), e_x along (Ubar - Xu v_N) x e_y, e_z = e_x x e_y
(rows of L_BI = L_BW L_WI, Eq. 23). The collective then gives the remaining body Z
force (Eqs. 15 and 27; the magnitude condition Eq. 14 holds by construction, and the
sign of Fz is the sign of U3bar as in the paper).

Hover: the wind angles of Eq. 22 are undefined at zero commanded speed. The direction
d blends, with a C1 smoothstep weight on the commanded *horizontal* speed, from the
commanded heading (level, at and below ``blend_speed_low``) to the commanded velocity
direction (at and above ``blend_speed_high``)::

    w      = smoothstep((V_h - V_lo) / (V_hi - V_lo))
    psi_d  = psi_c + w * wrap(atan2(Ve_c, Vn_c) - psi_c)
    gam_d  = w * atan2(-Vd_c, V_h)
    d      = (cos gam_d cos psi_d, cos gam_d sin psi_d, -sin gam_d)

so the commanded attitude is finite at zero speed, in a pure vertical climb, and
continuous in the commanded velocity (except when the commanded heading is opposite
the velocity above V_lo, i.e. flying backwards, where wrap() jumps).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from heli_plant.model import z_trim_accel
from heli_plant.rotations import euler_from_L_BI, wrap_pi
from heli_plant.vehicle import VehicleParams


@dataclass(frozen=True)
class SlowGains:
    """Gains of the slow loop.

    kp [1/s^2], kd [1/s]: s^2 + kd s + kp per inertial axis (Eq. 24).
    accel_feedforward: add the commanded acceleration to U (not in the paper).
    blend_speed_low, blend_speed_high: hover blend band on commanded horizontal speed [m/s].
    """

    kp: float
    kd: float
    accel_feedforward: bool
    blend_speed_low: float
    blend_speed_high: float

    def __post_init__(self):
        if not (self.kp > 0.0 and self.kd > 0.0):
            raise ValueError(f'slow gains must be positive, got kp={self.kp}, kd={self.kd}')
        if not 0.0 <= self.blend_speed_low < self.blend_speed_high:
            raise ValueError('need 0 <= blend_speed_low < blend_speed_high, got '
                             f'{self.blend_speed_low}, {self.blend_speed_high}')


@dataclass(frozen=True)
class SlowCommand:
    """Output of one slow-loop evaluation.

    attitude: commanded (phi, theta, psi) [rad]; collective: commanded deviation [rad];
    U: pseudo-control (U1, U2, U3) [m/s^2; NED]; degenerate: the inverse kinematics had
    no unique solution (the command is then wings-level at the commanded heading with
    the body Z force along Ubar's vertical component).
    """

    attitude: tuple[float, float, float]
    collective: float
    U: tuple[float, float, float]
    degenerate: bool


def smoothstep(s: float) -> float:
    """C1 step: 0 for s <= 0, 1 for s >= 1, 3 s^2 - 2 s^3 between."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 1.0
    return s * s * (3.0 - 2.0 * s)


def wind_direction(v_c: Sequence[float], psi_c: float, gains: SlowGains) -> np.ndarray:
    """Unit wind-axis direction d [-; NED] from the commanded velocity [m/s; NED] (Eq. 22),
    blended to the commanded heading psi_c [rad] near hover (see module docstring)."""
    vn, ve, vd = float(v_c[0]), float(v_c[1]), float(v_c[2])
    vh = math.hypot(vn, ve)
    w = smoothstep((vh - gains.blend_speed_low) / (gains.blend_speed_high - gains.blend_speed_low))
    if w > 0.0:
        psi_d = psi_c + w * wrap_pi(math.atan2(ve, vn) - psi_c)
        gam_d = w * math.atan2(-vd, vh)
    else:
        psi_d, gam_d = psi_c, 0.0
    cg = math.cos(gam_d)
    return np.array([cg * math.cos(psi_d), cg * math.sin(psi_d), -math.sin(gam_d)])


def pseudo_control(p_N: Sequence[float], v_N: Sequence[float], p_c: Sequence[float],
                   v_c: Sequence[float], a_c: Sequence[float], gains: SlowGains) -> np.ndarray:
    """U = Kp (p_c - p) + Kd (v_c - v) [+ a_c], the closed loop of Eq. 24 [m/s^2; NED].

    p_N, p_c [m; NED]; v_N, v_c [m/s; NED]; a_c [m/s^2; NED].
    """
    U = gains.kp * (np.asarray(p_c, float) - np.asarray(p_N, float)) \
        + gains.kd * (np.asarray(v_c, float) - np.asarray(v_N, float))
    if gains.accel_feedforward:
        U = U + np.asarray(a_c, float)
    return U


def invert(U: Sequence[float], v_N: Sequence[float], d: Sequence[float], psi_c: float,
           mapping: VehicleParams) -> tuple[tuple[float, float, float], float, bool]:
    """Inverse kinematics and collective (Eqs. 13-15, 18-23, 27).

    U: pseudo-control [m/s^2; NED]; v_N: air-relative velocity [m/s; NED];
    d: wind-axis direction [-; NED] (unit); psi_c: heading used if degenerate [rad];
    mapping: the controller's own vehicle model. Returns (attitude [rad], collective [rad],
    degenerate).
    """
    g = mapping.g
    Ubar = np.array([U[0], U[1], U[2] - g], dtype=float)
    v = np.asarray(v_N, dtype=float)
    speed = float(np.linalg.norm(v))
    der = mapping.derivatives_at(speed)
    xu, yv, zw, zdc = der[0], der[1], der[2], der[3]
    sgn = 1.0 if Ubar[2] > 0.0 else -1.0   # sign of Fz is the sign of U3bar (Eq. 15)
    A = Ubar - xu * v
    B = Ubar - yv * v
    ey = np.cross(d, B)
    ny = float(np.linalg.norm(ey))
    scale = float(np.linalg.norm(Ubar)) + 1e-12
    degenerate = ny < 1e-9 * scale
    if not degenerate:
        ey *= -sgn / ny
        ex = np.cross(A, ey)
        nx = float(np.linalg.norm(ex))
        degenerate = nx < 1e-9 * scale
    if degenerate:
        c, s = math.cos(psi_c), math.sin(psi_c)
        L = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        attitude = (0.0, 0.0, wrap_pi(psi_c))
    else:
        ex *= -sgn / nx
        ez = np.cross(ex, ey)
        L = np.vstack((ex, ey, ez))
        attitude = euler_from_L_BI(L)
    fz = float(L[2] @ Ubar)
    w_body = float(L[2] @ v)
    collective = (fz - z_trim_accel(mapping, speed, der) - zw * w_body) / zdc   # Eq. 27
    return attitude, collective, degenerate


def slow_control(x: Sequence[float], p_c: Sequence[float], v_c: Sequence[float],
                 a_c: Sequence[float], psi_c: float, gains: SlowGains,
                 mapping: VehicleParams) -> SlowCommand:
    """One evaluation of the slow loop.

    x: plant state (heli_plant.state layout); p_c [m; NED], v_c [m/s; NED],
    a_c [m/s^2; NED], psi_c [rad]: the commanded path at this tick.
    """
    x = np.asarray(x, dtype=float)
    U = pseudo_control(x[0:3], x[3:6], p_c, v_c, a_c, gains)
    d = wind_direction(v_c, psi_c, gains)
    attitude, collective, degenerate = invert(U, x[3:6], d, psi_c, mapping)
    return SlowCommand(attitude, collective, (float(U[0]), float(U[1]), float(U[2])), degenerate)

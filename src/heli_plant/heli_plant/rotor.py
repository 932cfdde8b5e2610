"""A higher-fidelity plant the controllers do not know: rigid body with the full inertia,
attitude as a quaternion, a hingeless main rotor (blade-element thrust, Glauert inflow
with a dynamic-inflow lag, first-order tip-path-plane flapping, flap-spring hub moments),
a tail rotor, fuselage drag, tailplane and fin, second-order servos and a transport delay.

ROS-free (numpy, scipy and numba). The hot path (``derivatives``, ``rk4_step``,
``servo_step``, ``Delay.push``) works on plain floats and builds no dataclasses; the
constants it needs are derived once per RotorParams (``hot``, a tuple of floats). The
forces and moments (``_evaluate``), the RK4 step (``_rk4``) and the servos are compiled
(:mod:`heli_common.jit`: at import, cached, with Python's floating-point semantics): the
compiled step is the interpreted one bit for bit (tested against ``_evaluate.py_func``),
at about a fifth of its cost.

Frames and signs (as :mod:`heli_common.state`): NED inertial (N), FRD body (B); the
attitude quaternion ``q = (q0, q1, q2, q3)`` is scalar first and rotates body
components into NED (``v_N = R_NB(q) v_B``; ``R_NB = L_BI^T``). Shaft axes (S) are the body
axes pitched nose-down about y by the forward shaft tilt ``gamma_s``. The main rotor turns
counter-clockwise seen from above (BO-105), so its torque reaction yaws the fuselage
nose-right and the tail rotor thrust points to starboard (+y_B).

Extended state ``x`` (``EXT_SIZE`` = 17; the index constants below)::

    0..2   n, e, d          position of the cg                       [m; NED]
    3..5   vn, ve, vd       inertial velocity                        [m/s; NED]
    6..9   q0, q1, q2, q3   attitude quaternion body -> NED          [-]
    10..12 p, q, r          body rates                               [rad/s; FRD]
    13     a1               longitudinal TPP flapping, aft tilt +    [rad; shaft]
    14     b1               lateral TPP flapping, starboard tilt +   [rad; shaft]
    15     lam0             main-rotor uniform induced inflow        [-] (over Omega R)
    16     lamT             tail-rotor uniform induced inflow        [-] (over Omega_T R_T)

Controls ``u`` are the actual servo positions, deviations from the vehicle file's hover
trim blade angles [rad], in the CONTROL_NAMES order (the same as the TMAN model's):
collective root pitch ``theta_0 = theta_0,ref + collective``; lateral cyclic ``A1 =
lateral`` and longitudinal cyclic ``B1 = -longitudinal`` in ``theta = theta_0 + theta_tw r
- A1 cos(psi) - B1 sin(psi)`` (psi the blade azimuth from the tail, in the direction of
rotation); tail-rotor pitch ``theta_T = theta_T,ref - pedal`` (positive pedal yaws nose-right).

Model (references as in the module's docstrings):

* Blade element, linear lift, uniform inflow, no reverse-flow, tip-loss, stall or
  compressibility corrections; flap equation of a centre-spring equivalent blade
  (Padfield, Helicopter Flight Dynamics, 2nd ed., Sec. 3.2.1: flap frequency ratio
  ``nu^2 = 1 + K_beta / (I_beta Omega^2)``, Lock number ``gamma = rho a c R^4 / I_beta``),
  harmonic balance of the first harmonic, quasi-static coning. The closed forms were
  derived symbolically; they reduce to the classical hover and forward-flight a1, b1
  (e.g. a1 = 2 mu (4/3 theta_0 + theta_tw - lam) / (1 - mu^2 / 2) - ... for nu = 1), and
  the unit tests check C_T, the coning and the flapping against a numerical quadrature
  of the blade element. The hub angular accelerations and the blade weight are left out
  of the flap equation.
* Tip-path plane: ``tau_f d(a1)/dt = a1_qs - a1`` (and b1), ``tau_f = 16 / (gamma Omega)``
  (the regressing-flap / TPP mode of Padfield Sec. 3.2.1 and Chen, NASA TM-80060, 1979;
  the first-order TPP form of Tischler & Remple, Aircraft and Rotorcraft System
  Identification, 2nd ed., 2012); ``a1_qs, b1_qs`` the quasi-steady harmonic-balance
  flapping, driven by the cyclic, the coning, the inflow, the advance ratio and the body
  rates (aerodynamic damping and gyroscopic terms).
* Inflow: Glauert's momentum theory ``C_T = 2 lam0 sqrt(mu^2 + lam^2)`` reached through
  the uniform Pitt-Peters dynamic-inflow lag ``(8 / 3 pi) d(lam0)/d(Omega t) = C_T - 2 lam0
  V_T`` (Pitt & Peters, Vertica 5, 1981; hover time constant 0.849 / (4 lam0 Omega),
  Padfield Sec. 3.2.2). Its fixed point is Glauert's inflow exactly; near it the lag is
  the Pitt-Peters mass-flow time constant. Why a state and not a Newton solve: the
  derivative stays a pure function of (t, x, u) (no warm start carried between calls), it
  costs no iteration, and the physical inflow lag (0.1 s in hover) is in the plant.
* Rotor force along the TPP normal (magnitude T), plus the profile H force ``sigma delta
  mu / 4``; hub moment ``(Nb / 2) K_beta (b1, a1)`` in shaft axes plus the thrust vector's
  moment arm (hub ``hub_height`` above and ``hub_forward`` ahead of the cg); torque ``C_Q
  = C_T lam_TPP + sigma delta (1 + 3 mu^2) / 8``, ``delta = d0 + d2 C_T^2``.
* Tail rotor: blade element and Glauert inflow (own lag), no flapping, no twist.
* Fuselage: drag ``-1/2 rho f |V| V`` (equivalent flat-plate area f, isotropic, no
  aerodynamic moments, no rotor download); tailplane and fin: linear lift, clipped at
  ``tail_surface_cl_max``, no rotor downwash, no sidewash.
* The air's velocity (wind [m/s; NED]) enters through the air-relative velocity, as in
  :func:`heli_common.tman.derivatives`. Sea-level air density (a parameter).
* Not modelled: tip loss, non-uniform (Coleman/Drees) inflow, ground effect, vortex ring,
  rotor-speed and engine dynamics (Omega constant), blade lag and torsion, stall,
  reverse flow, compressibility, fuselage aerodynamic moments and download, the main
  rotor's wash on the tail surfaces, tail-rotor flapping, a power limit (the model trims
  wherever the equations have a solution: at 200 kt it asks 1.1 MW and 25.6 deg of
  collective, beyond the BO-105's engines and collective travel).

Stiffness: the fastest mode is the tail-rotor inflow (-111 1/s in hover, -227 at 140 kt,
-305 at 200 kt), so RK4 (stable to |lambda| dt = 2.78) is fine at 200 Hz over the
whole envelope and at 100 Hz up to about 150 kt.
"""
from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field, fields
from typing import Sequence

import numpy as np
from numba import types
from scipy.optimize import least_squares

from heli_common.config import ConfigError, Section, ros_parameters
from heli_common.jit import BOOL, F64, as_floats, compiled, floats
from heli_common.state import COL, CONTROL_NAMES, LAT, LON, PED
from heli_common.vehicle import (
    DERIVATIVE_NAMES,
    VehicleParams,
    load_vehicle,
)

# --------------------------------------------------------------------------- layout
N, E, D, VN, VE, VD, Q0, Q1, Q2, Q3, P, Q, R, A1, B1, LAM0, LAMT = range(17)
EXT_SIZE = 17
EXT_NAMES = ('n', 'e', 'd', 'vn', 've', 'vd', 'q0', 'q1', 'q2', 'q3', 'p', 'q', 'r',
             'a1', 'b1', 'lam0', 'lamT')
EXT_UNITS = ('m', 'm', 'm', 'm/s', 'm/s', 'm/s', '-', '-', '-', '-', 'rad/s', 'rad/s',
             'rad/s', 'rad', 'rad', '-', '-')
#: Pitt-Peters apparent-mass coefficient of the uniform inflow mode, 8 / (3 pi) [-].
M11 = 8.0 / (3.0 * math.pi)

# --------------------------------------------------------------------------- compiled core
_Q4, _B4 = floats(4), types.UniTuple(BOOL, 4)
_HOT = types.Array(F64, 1, 'C', readonly=True)  # RotorParams.hot_array
_EVAL_SIG = types.Tuple((floats(EXT_SIZE), floats(18)))(
    _HOT, floats(EXT_SIZE), _Q4, floats(3), floats(EXT_SIZE), F64, BOOL)
_SERVO_SIG = types.Tuple((F64, F64, BOOL, BOOL))(floats(6), F64, F64, F64, F64, F64, F64, F64)
_SERVOS_SIG = types.Tuple((_Q4, _Q4, _B4, _B4))(floats(6), _Q4, _Q4, _Q4, _Q4, _Q4, _Q4, F64)
_STEP_SIG = F64[::1](_HOT, floats(EXT_SIZE), _Q4, floats(3), F64)


# --------------------------------------------------------------------------- params
@dataclass(frozen=True)
class RotorParams:
    """Physical data of the rotor plant (SI, radians), as read from the ``rotor`` section.

    mass_kg [kg]; ixx, iyy, izz, ixz: inertia about the cg [kg m^2; FRD] (ixz the product
    of inertia with the sign of Eq. 4: ``Ix p_dot - Ixz r_dot = ...``); g [m/s^2];
    rho: air density [kg/m^3].
    Main rotor: radius_m [m]; omega [rad/s]; blades [-]; chord_m [m]; lift_slope [1/rad];
    lock [-] (Lock number); nu [-] (flap frequency ratio, per rev); twist [rad] (linear,
    root to tip); shaft_tilt [rad] (forward); hub_height_m (above the cg) [m]; hub_forward_m
    (ahead of the cg) [m]; d0 [-], d2 [-] (profile drag delta = d0 + d2 C_T^2);
    theta0_ref [rad] (root collective at zero collective deviation).
    Tail rotor: tr_radius_m [m]; tr_omega [rad/s]; tr_solidity [-]; tr_lift_slope [1/rad];
    tr_drag [-]; tr_arm_m (aft of the cg) [m]; tr_height_m (above the cg) [m];
    thetaT_ref [rad] (tail-rotor pitch at zero pedal deviation).
    Airframe: flat_plate_m2 [m^2]; tp_area_m2, tp_lift_slope [1/rad], tp_arm_m (aft) [m],
    tp_incidence [rad]; fin_area_m2, fin_lift_slope [1/rad], fin_arm_m (aft) [m],
    fin_height_m (above) [m]; cl_max [-] (both tail surfaces).
    Actuators: servo_wn [rad/s], servo_zeta [-]; delay_s [s] (transport delay).
    Ground: skid_height_m [m] (skid bottom below the cg, body z).
    hot_array: the constants of the hot path, a read-only array (what the compiled
    functions take; ``hot``, the same as a tuple of floats); evaluate: the hot-path
    evaluator with them bound (both derived in __post_init__: do not pass them).
    """

    mass_kg: float
    ixx: float
    iyy: float
    izz: float
    ixz: float
    g: float
    rho: float
    radius_m: float
    omega: float
    blades: int
    chord_m: float
    lift_slope: float
    lock: float
    nu: float
    twist: float
    shaft_tilt: float
    hub_height_m: float
    hub_forward_m: float
    d0: float
    d2: float
    theta0_ref: float
    tr_radius_m: float
    tr_omega: float
    tr_solidity: float
    tr_lift_slope: float
    tr_drag: float
    tr_arm_m: float
    tr_height_m: float
    thetaT_ref: float
    flat_plate_m2: float
    tp_area_m2: float
    tp_lift_slope: float
    tp_arm_m: float
    tp_incidence: float
    fin_area_m2: float
    fin_lift_slope: float
    fin_arm_m: float
    fin_height_m: float
    cl_max: float
    servo_wn: float
    servo_zeta: float
    delay_s: float
    skid_height_m: float
    hot_array: np.ndarray = field(init=False, repr=False, compare=False)
    evaluate: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        hot = np.array(_hot_constants(self))
        hot.flags.writeable = False
        object.__setattr__(self, 'hot_array', hot)
        object.__setattr__(self, 'evaluate', _make_evaluator(hot))

    @property
    def hot(self) -> tuple[float, ...]:
        """The hot path's constants as a tuple of floats (hot_array's)."""
        return tuple(self.hot_array.tolist())

    def __reduce__(self):  # pickle (process pools) without the closure: rebuilt on load
        return (self.__class__, tuple(getattr(self, f.name) for f in fields(self) if f.init))

    # derived quantities (reports, tests) ------------------------------------------
    @property
    def solidity(self) -> float:
        """Main-rotor solidity Nb c / (pi R) [-]."""
        return self.blades * self.chord_m / (math.pi * self.radius_m)

    @property
    def flap_inertia(self) -> float:
        """Blade flap inertia I_beta = rho a c R^4 / gamma [kg m^2]."""
        return self.rho * self.lift_slope * self.chord_m * self.radius_m ** 4 / self.lock

    @property
    def flap_stiffness(self) -> float:
        """Centre-spring stiffness K_beta = (nu^2 - 1) I_beta Omega^2 [N m/rad]."""
        return (self.nu ** 2 - 1.0) * self.flap_inertia * self.omega ** 2

    @property
    def flap_tau_s(self) -> float:
        """Tip-path-plane time constant 16 / (gamma Omega) [s]."""
        return 16.0 / (self.lock * self.omega)


def _hot_constants(rp: RotorParams) -> tuple:
    """The hot path's constants, in the order ``_evaluate`` unpacks them."""
    vt = rp.omega * rp.radius_m
    area = math.pi * rp.radius_m ** 2
    sigma = rp.blades * rp.chord_m / (math.pi * rp.radius_m)
    ib = rp.rho * rp.lift_slope * rp.chord_m * rp.radius_m ** 4 / rp.lock
    kbeta = (rp.nu ** 2 - 1.0) * ib * rp.omega ** 2
    gam_ = rp.ixx * rp.izz - rp.ixz ** 2
    vt_t = rp.tr_omega * rp.tr_radius_m
    area_t = math.pi * rp.tr_radius_m ** 2
    hot = (
        1.0 / rp.mass_kg, rp.g,
        rp.ixx, rp.iyy, rp.izz, rp.ixz, rp.izz / gam_, rp.ixz / gam_, rp.ixx / gam_,
        1.0 / rp.iyy,
        rp.omega, 1.0 / vt, 1.0 / rp.omega,
        rp.rho * area * vt * vt,                      # thrust per C_T [N]
        rp.rho * area * vt * vt * rp.radius_m,        # torque per C_Q [N m]
        math.cos(rp.shaft_tilt), math.sin(rp.shaft_tilt),
        rp.lock, rp.nu ** 2, rp.lock * rp.omega / 16.0,   # 1 / tau_f
        rp.lock / 16.0, rp.lock / 8.0, rp.lock / 6.0, rp.lock / rp.nu ** 2,
        1.0 - rp.nu ** 2,
        sigma, 0.5 * sigma * rp.lift_slope, rp.twist, rp.theta0_ref,
        rp.hub_forward_m, -rp.hub_height_m, 0.5 * rp.blades * kbeta,
        rp.d0, rp.d2, rp.rho * area * vt * sigma / 4.0,   # profile H force per (m/s)/delta
        rp.omega / M11,
        rp.tr_omega / M11, 1.0 / vt_t, rp.rho * area_t * vt_t * vt_t,
        rp.rho * area_t * vt_t ** 3,
        0.5 * rp.tr_solidity * rp.tr_lift_slope, rp.tr_solidity * rp.tr_drag / 8.0,
        rp.thetaT_ref, rp.tr_arm_m, rp.tr_height_m,
        0.5 * rp.rho * rp.flat_plate_m2,
        0.5 * rp.rho * rp.tp_area_m2, rp.tp_lift_slope, rp.tp_arm_m, rp.tp_incidence,
        0.5 * rp.rho * rp.fin_area_m2, rp.fin_lift_slope, rp.fin_arm_m, rp.fin_height_m,
        rp.cl_max,
    )
    return as_floats(hot)


# --------------------------------------------------------------------------- attitude
def quaternion_from_euler(phi: float, theta: float,
                          psi: float) -> tuple[float, float, float, float]:
    """Unit quaternion (q0, q1, q2, q3) [-] body -> NED of 3-2-1 Euler angles [rad]."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp)


def euler_from_quaternion(q0: float, q1: float, q2: float,
                          q3: float) -> tuple[float, float, float]:
    """3-2-1 Euler angles (phi, theta, psi) [rad] of a quaternion body -> NED (normalised
    here): theta in [-pi/2, pi/2], phi and psi wrapped to (-pi, pi]."""
    n = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 * n, q1 * n, q2 * n, q3 * n
    s = 2.0 * (q0 * q2 - q3 * q1)
    theta = math.asin(-1.0 if s < -1.0 else 1.0 if s > 1.0 else s)
    phi = math.atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    psi = math.atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
    return phi, theta, psi


def R_NB(q0: float, q1: float, q2: float, q3: float) -> np.ndarray:
    """Body-to-NED rotation matrix (3, 3) [-; FRD -> NED] of a unit quaternion
    (= heli_common.rotations.L_BI(phi, theta, psi).T)."""
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)],
    ])


def normalize_attitude(x: list) -> list:
    """Renormalise the quaternion block of an extended state in place (and return it)."""
    n = 1.0 / math.sqrt(x[Q0] * x[Q0] + x[Q1] * x[Q1] + x[Q2] * x[Q2] + x[Q3] * x[Q3])
    x[Q0] *= n
    x[Q1] *= n
    x[Q2] *= n
    x[Q3] *= n
    return x


def state13(x: Sequence[float], u_act: Sequence[float]) -> list[float]:
    """The 13-state of :mod:`heli_common.state` from an extended state.

    x: extended state (this module's layout); u_act: servo positions [rad] (the collective
    the rotor sees is the state's dc_eff). Returns [n, e, d [m; NED], vn, ve, vd [m/s; NED],
    phi, theta, psi [rad] (3-2-1, wrapped), p, q, r [rad/s; FRD], dc_eff [rad]].
    """
    phi, theta, psi = euler_from_quaternion(x[Q0], x[Q1], x[Q2], x[Q3])
    return [float(x[N]), float(x[E]), float(x[D]), float(x[VN]), float(x[VE]), float(x[VD]),
            phi, theta, psi, float(x[P]), float(x[Q]), float(x[R]), float(u_act[COL])]


# --------------------------------------------------------------------------- dynamics
def derivatives(t: float, x: Sequence[float], u: Sequence[float], params: RotorParams,
                wind: Sequence[float] = (0.0, 0.0, 0.0)) -> list[float]:
    """State derivative of the rotor plant (rigid body Eqs. 1-4 with Ixz, quaternion
    kinematics, rotor, tail rotor, airframe).

    t [s] (unused: time-invariant); x: extended state (module layout); u: servo positions
    [rad] (CONTROL_NAMES order, deviations from the hover-trim blade angles); params:
    RotorParams; wind: the air's velocity [m/s; NED]. Returns xdot (list of EXT_SIZE).
    """
    return params.evaluate(x, u, wind, False)


#: the scalar outputs of _evaluate, in its order (then specific_force_B, moment_B,
#: airspeed_mps)
OUTPUT_NAMES = ('thrust_N', 'ct', 'coning_rad', 'a1_qs_rad', 'b1_qs_rad', 'mu', 'lambda',
                'torque_Nm', 'power_main_W', 'tail_thrust_N', 'power_tail_W')


def _make_evaluator(k: tuple):
    """RotorParams.evaluate: ev(x, u, wind, full) -> xdot (a list of EXT_SIZE), or (xdot,
    outputs dict) with full; the compiled _evaluate with the constants k
    (RotorParams.hot_array) bound."""

    def ev(x, u, wind, full):
        xs = as_floats(x)
        xdot, o = _evaluate(k, xs, as_floats(u), as_floats(wind), xs, 0.0, False)
        if not full:
            return list(xdot)
        out = dict(zip(OUTPUT_NAMES, o))
        out.update(specific_force_B=o[11:14], moment_B=o[14:17], airspeed_mps=o[17])
        return list(xdot), out

    return ev


@compiled(_EVAL_SIG)
def _evaluate(k, x, u, wind, dx, h, staged):
    """The hot-path evaluator, compiled (heli_common.jit): the constants k
    (RotorParams.hot_array), the extended state x (a tuple of EXT_SIZE floats), the servo
    positions u (4 floats [rad]), the wind (3 floats [m/s; NED]); with staged, at the state
    x + h dx (an RK4 stage, its elements formed as they are read; the positions, which it
    does not read, left out). Returns (xdot, outputs): xdot a tuple of EXT_SIZE, outputs
    the tuple of OUTPUT_NAMES. One source: ``_evaluate.py_func`` is the same code
    interpreted (the tests compare the two)."""
    (minv, g, ix, iy, iz, ixz, gz, gxz, gx, iyinv,
     om, inv_vt, inv_om, t_per_ct, q_per_cq, cs, ss,
     gam, nu2, inv_tauf, g16, g8, g6, gam_nu2, one_nu2, sigma, sa2, thtw, th0ref,
     xh, zh, khub, d0, d2, kh_prof, om_m11,
     omt_m11, inv_vtt, tt_per_ct, pt_per_cq, sa2t, prof_t, thtref, lt, ht,
     kfus, ktp, atp, ltp, itp, kfn, afn, lfn, hfn, clmax) = k
    (_, _, _, vgn, vge, vgd, e0, e1, e2, e3, p, q, r, a1, b1, lam0, lamt) = x
    if staged:  # at x + h dx
        (_, _, _, dvn, dve, dvd, de0, de1, de2, de3, dp, dq, dr, da1, db1, dl0,
         dlt) = dx
        vgn, vge, vgd = vgn + h * dvn, vge + h * dve, vgd + h * dvd
        e0, e1, e2, e3 = e0 + h * de0, e1 + h * de1, e2 + h * de2, e3 + h * de3
        p, q, r = p + h * dp, q + h * dq, r + h * dr
        a1, b1, lam0, lamt = a1 + h * da1, b1 + h * db1, lam0 + h * dl0, lamt + h * dlt
    lat, lon, col, ped = u[0], u[1], u[2], u[3]
    # attitude: R_NB (body -> NED)
    r00 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    r01 = 2.0 * (e1 * e2 - e0 * e3)
    r02 = 2.0 * (e1 * e3 + e0 * e2)
    r10 = 2.0 * (e1 * e2 + e0 * e3)
    r11 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    r12 = 2.0 * (e2 * e3 - e0 * e1)
    r20 = 2.0 * (e1 * e3 - e0 * e2)
    r21 = 2.0 * (e2 * e3 + e0 * e1)
    r22 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    an, ae, ad = vgn - wind[0], vge - wind[1], vgd - wind[2]
    ub = r00 * an + r10 * ae + r20 * ad          # air-relative velocity [m/s; FRD]
    vb = r01 * an + r11 * ae + r21 * ad
    wb = r02 * an + r12 * ae + r22 * ad

    # ---- main rotor: hub velocity in shaft axes, nondimensional
    uh = ub + q * zh
    vh = vb + r * xh - p * zh
    wh = wb - q * xh
    us = cs * uh + ss * wh
    ws = cs * wh - ss * uh
    mux = us * inv_vt
    muy = vh * inv_vt
    lam = lam0 - ws * inv_vt                      # total inflow through the shaft plane
    wx = -(cs * p + ss * r) * inv_om              # hub rates, aft-right-up hub axes, per Omega
    wy = q * inv_om
    th0 = th0ref + col
    ca1 = lat                                     # A1 (lateral cyclic)
    cb1 = -lon                                    # B1 (longitudinal cyclic)
    mx2, my2, mxy = mux * mux, muy * muy, mux * muy
    m2 = mx2 + my2
    cyc = ca1 * muy + cb1 * mux
    rat = mux * wx - muy * wy
    # thrust coefficient (blade element, harmonic average)
    ct = sa2 * (th0 * (0.5 * m2 + 0.3333333333333333) + thtw * 0.25 * (m2 + 1.0)
                - 0.5 * (cyc + lam) - 0.25 * rat)
    # quasi-static coning
    a0 = gam_nu2 * (th0 * 0.125 * (1.0 + m2) + thtw * (0.1 + m2 * 0.08333333333333333)
                    - (lam + cyc) * 0.16666666666666666 - rat * 0.08333333333333333)
    # quasi-steady first-harmonic flapping: c11 a1 + c12 b1 = -fc, c21 a1 + c22 b1 = -fs
    d2m = my2 - mx2
    g8m = g8 * mxy
    c11 = one_nu2 - g8m
    c12 = g16 * (d2m - 2.0)
    c21 = g16 * (d2m + 2.0)
    c22 = one_nu2 + g8m
    th_f = gam * (th0 * 0.3333333333333333 + 0.25 * (thtw - lam))
    ga0 = g6 * a0
    fc = (g16 * ca1 * (m2 + 2.0 * my2 + 2.0) + g8m * cb1 + ga0 * mux
          - th_f * muy - g8 * wy + 2.0 * wx)
    fs = (g8m * ca1 + g16 * cb1 * (m2 + 2.0 * mx2 + 2.0) - ga0 * muy
          - th_f * mux + g8 * wx + 2.0 * wy)
    det = 1.0 / (c11 * c22 - c12 * c21)
    a1_qs = (c12 * fs - c22 * fc) * det
    b1_qs = (c21 * fc - c11 * fs) * det
    # inflow (Glauert through the Pitt-Peters lag)
    vtot = math.sqrt(m2 + lam * lam)
    lam0_dot = om_m11 * (ct - 2.0 * lam0 * vtot)
    thrust = ct * t_per_ct
    delta = d0 + d2 * ct * ct
    hp = kh_prof * delta
    nrm = 1.0 / math.sqrt(1.0 + a1 * a1 + b1 * b1)
    fsx = -thrust * a1 * nrm - hp * us
    fsy = thrust * b1 * nrm - hp * vh
    fsz = -thrust * nrm
    cq = ct * (lam - mux * a1 + muy * b1) + 0.125 * sigma * delta * (1.0 + 3.0 * m2)
    torque = cq * q_per_cq
    msx = khub * b1
    msy = khub * a1
    fx = cs * fsx - ss * fsz
    fy = fsy
    fz = ss * fsx + cs * fsz
    mx = cs * msx - ss * torque - zh * fy
    my = msy + zh * fx - xh * fz
    mz = ss * msx + cs * torque + xh * fy

    # ---- tail rotor at (-lt, 0, -ht), thrust along +y
    utr = ub - q * ht
    vtr = vb - r * lt + p * ht
    wtr = wb + q * lt
    mut2 = (utr * utr + wtr * wtr) * inv_vtt * inv_vtt
    lamt_tot = lamt + vtr * inv_vtt
    ctt = sa2t * ((thtref - ped) * (0.3333333333333333 + 0.5 * mut2) - 0.5 * lamt_tot)
    lamt_dot = omt_m11 * (ctt - 2.0 * lamt * math.sqrt(mut2 + lamt_tot * lamt_tot))
    ttr = ctt * tt_per_ct
    fy += ttr
    mx += ht * ttr
    mz -= lt * ttr

    # ---- fuselage drag (isotropic flat plate)
    vair = math.sqrt(ub * ub + vb * vb + wb * wb)
    kf = kfus * vair
    fx -= kf * ub
    fy -= kf * vb
    fz -= kf * wb
    # ---- tailplane at (-ltp, 0, 0): lift in the x-z plane
    wtp = wb + q * ltp
    v2 = ub * ub + wtp * wtp
    if v2 > 1e-6:
        vt_ = math.sqrt(v2)
        cl = atp * (wtp / vt_ + itp)
        cl = clmax if cl > clmax else -clmax if cl < -clmax else cl
        lift = ktp * v2 * cl
        ftx, ftz = lift * wtp / vt_, -lift * ub / vt_
        fx += ftx
        fz += ftz
        my += ltp * ftz
    # ---- fin at (-lfn, 0, -hfn): side force
    ufn = ub - q * hfn
    vfn = vb - r * lfn + p * hfn
    v2 = ufn * ufn + vfn * vfn
    if v2 > 1e-6:
        vt_ = math.sqrt(v2)
        cy = -afn * vfn / vt_
        cy = clmax if cy > clmax else -clmax if cy < -clmax else cy
        ffy = kfn * v2 * cy
        fy += ffy
        mx += hfn * ffy
        mz -= lfn * ffy

    # ---- rigid body (Eq. 2 with the quaternion; Eq. 4 with Ixz)
    fx *= minv
    fy *= minv
    fz *= minv
    vn_dot = r00 * fx + r01 * fy + r02 * fz
    ve_dot = r10 * fx + r11 * fy + r12 * fz
    vd_dot = r20 * fx + r21 * fy + r22 * fz + g
    lb = mx + ixz * p * q - (iz - iy) * q * r
    nb = mz - ixz * q * r - (iy - ix) * p * q
    p_dot = gz * lb + gxz * nb
    r_dot = gxz * lb + gx * nb
    q_dot = (my - (ix - iz) * p * r - ixz * (p * p - r * r)) * iyinv
    xdot = (vgn, vge, vgd, vn_dot, ve_dot, vd_dot,
            -0.5 * (e1 * p + e2 * q + e3 * r), 0.5 * (e0 * p + e2 * r - e3 * q),
            0.5 * (e0 * q - e1 * r + e3 * p), 0.5 * (e0 * r + e1 * q - e2 * p),
            p_dot, q_dot, r_dot,
            (a1_qs - a1) * inv_tauf, (b1_qs - b1) * inv_tauf, lam0_dot, lamt_dot)
    return xdot, (thrust, ct, a0, a1_qs, b1_qs, math.sqrt(m2), lam, torque, torque * om, ttr,
                  (ctt * lamt_tot + prof_t * (1.0 + 3.0 * mut2)) * pt_per_cq,
                  fx, fy, fz, mx, my, mz, vair)


def outputs(x: Sequence[float], u: Sequence[float], params: RotorParams,
            wind: Sequence[float] = (0.0, 0.0, 0.0)) -> dict:
    """Quantities for reports at a state: thrust_N [N], ct [-], coning_rad [rad],
    a1_qs_rad, b1_qs_rad [rad] (quasi-steady flapping), mu [-], lambda [-], torque_Nm [N m],
    power_main_W, power_tail_W, power_W [W], tail_thrust_N [N], specific_force_B
    (aerodynamic force per unit mass [m/s^2; FRD]), moment_B [N m; FRD], airspeed_mps."""
    _, out = params.evaluate(x, u, wind, True)
    out['power_W'] = out['power_main_W'] + out['power_tail_W']
    return out


def rk4_step(t: float, x: Sequence[float], u: Sequence[float], dt: float, params: RotorParams,
             wind: Sequence[float] = (0.0, 0.0, 0.0)) -> list[float]:
    """One fixed RK4 step of length dt [s], controls u [rad] and wind [m/s; NED] held;
    the quaternion is renormalised at the end. Returns the extended state at t + dt."""
    return _rk4(params.hot_array, as_floats(x), as_floats(u), as_floats(wind), float(dt)).tolist()


@compiled(_STEP_SIG)
def _rk4(k, x, u, wind, dt):
    """rk4_step's arithmetic, compiled: k (RotorParams.hot_array), x (EXT_SIZE floats), u (4
    [rad]), wind (3 [m/s; NED]), dt [s]. Returns the state at t + dt (an array)."""
    k1, _ = _evaluate(k, x, u, wind, x, 0.0, False)
    h = 0.5 * dt
    k2, _ = _evaluate(k, x, u, wind, k1, h, True)  # at x + h k1
    k3, _ = _evaluate(k, x, u, wind, k2, h, True)
    k4, _ = _evaluate(k, x, u, wind, k3, dt, True)
    s = dt / 6.0
    out = np.empty(EXT_SIZE)
    for i in range(EXT_SIZE):
        out[i] = x[i] + s * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    e0, e1, e2, e3 = out[6], out[7], out[8], out[9]
    n = 1.0 / math.sqrt(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)
    out[6], out[7], out[8], out[9] = e0 * n, e1 * n, e2 * n, e3 * n
    return out


# --------------------------------------------------------------------------- actuators
@functools.lru_cache(maxsize=64)
def servo_transition(wn: float, zeta: float, dt: float) -> tuple[float, ...]:
    """Exact zero-order-hold discretisation of the servo x'' = wn^2 (c - x) - 2 zeta wn x'.

    wn [rad/s] > 0, zeta [-] > 0, dt [s] > 0. Returns (f00, f01, f10, f11, g0, g1): the step
    (x, v) -> (f00 x + f01 v + g0 c, f10 x + f11 v + g1 c) [rad, rad/s] with c held.
    """
    from scipy.linalg import expm
    a = np.array([[0.0, 1.0, 0.0], [-wn * wn, -2.0 * zeta * wn, wn * wn], [0.0, 0.0, 0.0]])
    m = expm(a * dt)
    return (float(m[0, 0]), float(m[0, 1]), float(m[1, 0]), float(m[1, 1]),
            float(m[0, 2]), float(m[1, 2]))


def servo_step(pos: Sequence[float], rate: Sequence[float], cmd: Sequence[float], dt: float,
               vehicle: VehicleParams, params: RotorParams) -> tuple[tuple, tuple, tuple, tuple]:
    """Advance the four second-order servos over dt [s] with the command held.

    pos [rad], rate [rad/s]: servo positions and rates (CONTROL_NAMES order, deviations
    from hover trim); cmd [rad]: the (delayed) command. Semantics of
    :func:`heli_plant.model.actuate`: the command is clipped to the travel
    (vehicle.u_min, u_max); the servo (params.servo_wn, servo_zeta) moves toward it; its
    rate state is clipped to +/- vehicle.u_rate_max and its move over the step to
    rate_max dt; the position stops at the travel (rate zeroed there). Returns (pos, rate,
    travel, rate_limited): new positions [rad] and rates [rad/s], and per control whether
    the travel (command or position) or the rate limit clipped. A non-finite command is a
    ValueError.
    """
    check_command(cmd)
    return _servos(servo_transition(params.servo_wn, params.servo_zeta, dt), as_floats(pos),
                   as_floats(rate), as_floats(cmd), as_floats(vehicle.u_min),
                   as_floats(vehicle.u_max), as_floats(vehicle.u_rate_max), float(dt))


def check_command(cmd: Sequence[float]) -> None:
    """A ValueError naming the first non-finite control of cmd [rad] (CONTROL_NAMES
    order), if any."""
    if not math.isfinite(sum(cmd)):  # (a finite sum: every command finite)
        for i in range(len(cmd)):
            if not math.isfinite(cmd[i]):
                raise ValueError(f'control command {CONTROL_NAMES[i]!r} is not finite: '
                                 f'{cmd[i]}')


@compiled(_SERVO_SIG)
def _servo(f, c, x0, v0, lo, hi, rmax, dt):
    """One servo over dt [s], compiled: f the transition (servo_transition), c the
    command [rad], x0 [rad] and v0 [rad/s] its state, lo, hi [rad] the travel, rmax
    [rad/s] the rate limit. Returns (position [rad], rate [rad/s], travel clipped, rate
    limited)."""
    f00, f01, f10, f11, g0, g1 = f
    cc = lo if c < lo else hi if c > hi else c
    x1 = f00 * x0 + f01 * v0 + g0 * cc
    v1 = f10 * x0 + f11 * v0 + g1 * cc
    step = rmax * dt
    move = x1 - x0
    rl = False
    if move > step or move < -step:
        move = step if move > 0.0 else -step
        rl = True
    if v1 > rmax or v1 < -rmax:
        v1 = rmax if v1 > 0.0 else -rmax
        rl = True
    x1 = x0 + move
    tv = cc != c
    if x1 > hi or x1 < lo:
        x1 = hi if x1 > hi else lo
        v1 = 0.0
        tv = True
    return x1, v1, tv, rl


@compiled(_SERVOS_SIG)
def _servos(f, pos, rate, cmd, lo, hi, rmax, dt):
    """servo_step's four servos, compiled (their arguments as servo_step's, as tuples)."""
    a = _servo(f, cmd[0], pos[0], rate[0], lo[0], hi[0], rmax[0], dt)
    b = _servo(f, cmd[1], pos[1], rate[1], lo[1], hi[1], rmax[1], dt)
    c = _servo(f, cmd[2], pos[2], rate[2], lo[2], hi[2], rmax[2], dt)
    d = _servo(f, cmd[3], pos[3], rate[3], lo[3], hi[3], rmax[3], dt)
    return ((a[0], b[0], c[0], d[0]), (a[1], b[1], c[1], d[1]), (a[2], b[2], c[2], d[2]),
            (a[3], b[3], c[3], d[3]))


class Delay:
    """Pure transport delay of the control path: a ring buffer of commands at the plant step.

    steps: the delay in whole plant steps (>= 0); initial: the command [rad] the buffer
    is filled with (the trim). ``push(cmd)`` stores the command of this step and returns
    the one of ``steps`` steps earlier (with steps = 0, the command itself).
    """

    __slots__ = ('steps', '_buf', '_i')

    def __init__(self, steps: int, initial: Sequence[float]):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise ValueError(f'delay steps must be an integer >= 0, got {steps!r}')
        self.steps = steps
        first = tuple(float(v) for v in initial)
        self._buf = [first] * steps
        self._i = 0

    @classmethod
    def from_seconds(cls, delay_s: float, dt: float, initial: Sequence[float]) -> 'Delay':
        """A delay of delay_s [s] at the plant step dt [s]; it must be a whole number of
        steps (within 1e-9 of one): a fraction is a ValueError, not rounded away."""
        n = round(delay_s / dt)
        if abs(n * dt - delay_s) > 1e-9 * max(1.0, delay_s) or n < 0:
            raise ValueError(f'transport delay {delay_s} s is not a whole number of plant '
                             f'steps of {dt} s')
        return cls(int(n), initial)

    def push(self, cmd: Sequence[float]) -> tuple[float, ...]:
        """Store this step's command [rad]; return the command of ``steps`` steps ago."""
        c = tuple(cmd)
        if self.steps == 0:
            return c
        out = self._buf[self._i]
        self._buf[self._i] = c
        self._i = (self._i + 1) % self.steps
        return out


def plant_step(t: float, x: Sequence[float], servo_pos: Sequence[float],
               servo_rate: Sequence[float], u_cmd: Sequence[float], delay: Delay, dt: float,
               vehicle: VehicleParams, params: RotorParams,
               wind: Sequence[float] = (0.0, 0.0, 0.0)):
    """One plant sample: delay, servos, then RK4 over dt [s] with the servo positions held.

    t [s]; x: extended state at t; servo_pos [rad], servo_rate [rad/s]: servo states at t;
    u_cmd [rad]: the controller's command of this step; delay: the Delay (mutated);
    wind [m/s; NED] held over the step. Returns (x at t + dt, servo_pos, servo_rate,
    travel, rate_limited): the servos after the step, which the RK4 flew over it.
    """
    pos, rate, travel, limited = servo_step(servo_pos, servo_rate, delay.push(u_cmd), dt,
                                            vehicle, params)
    return rk4_step(t, x, pos, dt, params, wind), pos, rate, travel, limited


# --------------------------------------------------------------------------- ground
def ground_contact(x: Sequence[float], ground_alt_m: float, params: RotorParams) -> bool:
    """True when the skids (params.skid_height_m below the cg along body z) are at or below
    the ground level ground_alt_m [m, up]. x: extended state or 13-state (by length)."""
    if len(x) >= EXT_SIZE:
        e0, e1, e2, e3 = x[Q0], x[Q1], x[Q2], x[Q3]
        r22 = (1.0 - 2.0 * (e1 * e1 + e2 * e2)) / (e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)
    else:
        r22 = math.cos(x[6]) * math.cos(x[7])
    return bool(-x[D] - params.skid_height_m * r22 <= ground_alt_m)


# --------------------------------------------------------------------------- trim
def _state_from(pos_N, v_air_N, wind_N, phi, theta, psi, a1, b1, lam0, lamt) -> list[float]:
    q = quaternion_from_euler(phi, theta, psi)
    return [float(pos_N[0]), float(pos_N[1]), float(pos_N[2]),
            v_air_N[0] + wind_N[0], v_air_N[1] + wind_N[1], v_air_N[2] + wind_N[2],
            q[0], q[1], q[2], q[3], 0.0, 0.0, 0.0, a1, b1, lam0, lamt]


def _trim_residual(z, params, speed, heading, wind):
    phi, theta, col, lat, lon, ped, a1, b1, lam0, lamt = z
    v = (speed * math.cos(heading), speed * math.sin(heading), 0.0)
    x = _state_from((0.0, 0.0, 0.0), v, wind, phi, theta, heading, a1, b1, lam0, lamt)
    xd = params.evaluate(x, (lat, lon, col, ped), wind, False)
    # accelerations [m/s^2], angular accelerations [rad/s^2], rotor states: their rates
    return [xd[VN], xd[VE], xd[VD], xd[P], xd[Q], xd[R],
            xd[A1] * params.flap_tau_s * 10.0, xd[B1] * params.flap_tau_s * 10.0,
            xd[LAM0], xd[LAMT]]


def _trim_guess(params: RotorParams, speed: float) -> list[float]:
    w = params.mass_kg * params.g
    vt = params.omega * params.radius_m
    ct = w / (params.rho * math.pi * params.radius_m ** 2 * vt * vt)
    mu = speed / vt
    lam_i = ct / (2.0 * math.sqrt(mu * mu + ct / 2.0))
    drag = 0.5 * params.rho * params.flat_plate_m2 * speed * speed
    theta = params.shaft_tilt - math.atan2(drag, w)
    lam = lam_i + mu * math.tan(math.atan2(drag, w))
    s, a = params.solidity, params.lift_slope
    th0 = ((2.0 * ct / (s * a) + 0.5 * lam - params.twist * 0.25 * (1 + mu * mu))
           / (1.0 / 3.0 + 0.5 * mu * mu))
    torque = ((ct * lam + s * params.d0 / 8.0) * params.rho * math.pi * params.radius_m ** 2
              * vt * vt * params.radius_m)
    tt = torque / params.tr_arm_m
    vtt = params.tr_omega * params.tr_radius_m
    ctt = tt / (params.rho * math.pi * params.tr_radius_m ** 2 * vtt * vtt)
    lamt = ctt / (2.0 * math.sqrt((speed / vtt) ** 2 + abs(ctt) / 2.0 + 1e-6))
    tht = (2.0 * ctt / (params.tr_solidity * params.tr_lift_slope) + 0.5 * lamt) / (1.0 / 3.0)
    return [0.0, theta, th0 - params.theta0_ref, 0.0, 0.0, params.thetaT_ref - tht,
            0.0, 0.0, lam_i, lamt]


def trim(params: RotorParams, speed_mps: float, heading: float = 0.0,
         position_N: Sequence[float] = (0.0, 0.0, 0.0),
         wind_N: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Numerical trim of straight, level, steady flight (hover at 0).

    speed_mps: airspeed [m/s] along the heading (zero sideslip, level: the air-relative
    velocity is horizontal); heading [rad]; position_N [m; NED]; wind_N: the air's
    velocity [m/s; NED] (the ground velocity is air + wind). Solves pitch, roll, collective,
    cyclics, pedal and the flapping and inflow states (scipy least_squares, then Newton
    polish) so that every derivative but the position's is zero (|xdot| < 1e-9).
    Returns (x_ext, u): the extended state and the servo positions [rad] (deviations).
    Raises RuntimeError if no trim is found (e.g. beyond the power-free envelope).
    """
    if speed_mps < 0.0 or not math.isfinite(speed_mps):
        raise ValueError(f'trim speed must be finite and >= 0, got {speed_mps}')
    wind = tuple(float(w) for w in wind_N)
    z = np.array(_trim_guess(params, 0.0))
    # continuation in speed from hover: the guess of each step is the trim of the last
    n_steps = max(1, int(math.ceil(speed_mps / 10.0)))
    for i in range(1, n_steps + 1):
        v = speed_mps * i / n_steps
        z = _solve_trim(params, v, heading, wind, z)
    res = np.asarray(_trim_residual(z, params, speed_mps, heading, wind))
    if not np.all(np.abs(res) < 1e-9):
        raise RuntimeError(f'no trim at {speed_mps} m/s: residual {np.max(np.abs(res)):.3g}')
    phi, theta, col, lat, lon, ped, a1, b1, lam0, lamt = z
    v = (speed_mps * math.cos(heading), speed_mps * math.sin(heading), 0.0)
    x = _state_from(position_N, v, wind, phi, theta, heading, a1, b1, lam0, lamt)
    return np.array(x), np.array([lat, lon, col, ped])


def _solve_trim(params, speed, heading, wind, z0):
    sol = least_squares(_trim_residual, z0, args=(params, speed, heading, wind),
                        method='lm', xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    z = sol.x
    for _ in range(4):  # Newton polish with a central-difference Jacobian
        f = np.asarray(_trim_residual(z, params, speed, heading, wind))
        if np.max(np.abs(f)) < 1e-13:
            break
        jac = np.empty((10, 10))
        for j in range(10):
            h = 1e-7 * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            jac[:, j] = (np.asarray(_trim_residual(zp, params, speed, heading, wind))
                         - np.asarray(_trim_residual(zm, params, speed, heading, wind))) / (2 * h)
        z = z - np.linalg.solve(jac, f)
    return z


def trim_report(params: RotorParams, speed_mps: float, heading: float = 0.0) -> dict:
    """A trim's numbers for tables: pitch_deg, roll_deg, the servo positions as blade
    angles collective_deg (root), lateral_deg (A1), longitudinal_deg (the control, = -B1),
    pedal_deg (deviation) and tail_pitch_deg, the deviations u_rad, a1_deg, b1_deg,
    power_kW [kW], thrust_N, mu."""
    x, u = trim(params, speed_mps, heading)
    phi, theta, _ = euler_from_quaternion(*x[Q0:Q3 + 1])
    o = outputs(x, u, params)
    return {'speed_mps': speed_mps, 'pitch_deg': math.degrees(theta),
            'roll_deg': math.degrees(phi),
            'collective_deg': math.degrees(params.theta0_ref + u[COL]),
            'lateral_deg': math.degrees(u[LAT]), 'longitudinal_deg': math.degrees(u[LON]),
            'pedal_deg': math.degrees(u[PED]),
            'tail_pitch_deg': math.degrees(params.thetaT_ref - u[PED]),
            'a1_deg': math.degrees(x[A1]), 'b1_deg': math.degrees(x[B1]),
            'power_kW': o['power_W'] / 1e3, 'thrust_N': o['thrust_N'], 'mu': o['mu'],
            'u_rad': u.tolist()}


# --------------------------------------------------------------------------- linearisation
#: The rigid-body inputs of the TMAN form: body velocities [m/s; FRD], rates [rad/s; FRD].
_RB = ('u', 'v', 'w', 'p', 'q', 'r')
_ROTOR_STATES = (A1, B1, LAM0, LAMT)


def _body_response(y, ctrl, att, params, wind):
    """(Fx/m, Fy/m, Fz/m [m/s^2; FRD], p_dot, q_dot, r_dot [rad/s^2], rotor-state rates) at
    body velocity and rates y = (u, v, w, p, q, r) [air-relative], rotor states, attitude."""
    ub, vb, wb, p, q, r, a1, b1, lam0, lamt = y
    e0, e1, e2, e3 = att
    rot = R_NB(e0, e1, e2, e3)
    v_n = rot @ np.array([ub, vb, wb]) + np.asarray(wind)
    x = [0.0, 0.0, 0.0, v_n[0], v_n[1], v_n[2], e0, e1, e2, e3, p, q, r, a1, b1, lam0, lamt]
    xd, out = params.evaluate(x, ctrl, wind, True)
    fx, fy, fz = out['specific_force_B']
    return np.array([fx, fy, fz, xd[P], xd[Q], xd[R], xd[A1], xd[B1], xd[LAM0], xd[LAMT]])


def _response_jacobians(params: RotorParams, x: Sequence[float], u: Sequence[float],
                        wind: Sequence[float], rel_step: float) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians (10 x 10, 10 x 4) of the body response and the rotor
    states' derivatives (rows: Fx/m, Fy/m, Fz/m, p_dot, q_dot, r_dot, a1', b1', lam0',
    lamT') with respect to (u, v, w, p, q, r, a1, b1, lam0, lamT) and the four controls."""
    x = np.asarray(x, dtype=float)
    att = tuple(x[Q0:Q3 + 1])
    rot = R_NB(*att)
    v_b = rot.T @ (x[VN:VD + 1] - np.asarray(wind))
    y0 = np.concatenate([v_b, x[P:R + 1], x[[A1, B1, LAM0, LAMT]]])
    c0 = np.asarray(u, dtype=float)

    def f(y, c):
        return _body_response(y, c, att, params, wind)

    jy = np.empty((10, 10))
    for j in range(10):
        h = rel_step * max(1.0, abs(y0[j])) if j < 6 else rel_step * max(1e-2, abs(y0[j]))
        yp, ym = y0.copy(), y0.copy()
        yp[j] += h
        ym[j] -= h
        jy[:, j] = (f(yp, c0) - f(ym, c0)) / (2 * h)
    ju = np.empty((10, 4))
    for j in range(4):
        h = rel_step
        cp, cm = c0.copy(), c0.copy()
        cp[j] += h
        cm[j] -= h
        ju[:, j] = (f(y0, cp) - f(y0, cm)) / (2 * h)
    return jy, ju


def linearize(params: RotorParams, x: Sequence[float], u: Sequence[float],
              wind: Sequence[float] = (0.0, 0.0, 0.0), quasi_static: bool = True,
              rel_step: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians of the body response about (x, u).

    Outputs (rows): Fx/m, Fy/m, Fz/m [m/s^2; FRD], p_dot, q_dot, r_dot [rad/s^2; FRD];
    inputs: columns of A: u, v, w [m/s; FRD air-relative], p, q, r [rad/s]; of B: the four
    controls [rad]. quasi_static: the rotor states (flapping, both inflows) are eliminated
    by residualisation (their derivatives set to zero: the limit of vanishing flapping and
    inflow time constants); else they are held at their trim values (instantaneous).
    Returns (A (6, 6), B (6, 4)).
    """
    jy, ju = _response_jacobians(params, x, u, wind, rel_step)
    a, b = jy[:6, :6], ju[:6]
    if quasi_static:
        a_rs, a_sr, a_ss, b_s = jy[:6, 6:], jy[6:, :6], jy[6:, 6:], ju[6:]
        sol_r = np.linalg.solve(a_ss, a_sr)
        sol_u = np.linalg.solve(a_ss, b_s)
        a = a - a_rs @ sol_r
        b = b - a_rs @ sol_u
    return a, b


def stability_derivatives(params: RotorParams, speed_mps: float,
                          quasi_static: bool = True) -> dict[str, float]:
    """The TMAN-form derivatives (DERIVATIVE_NAMES, units of heli_common.vehicle) of the
    rotor model linearised about its trim at an airspeed [m/s]: forces per unit mass and
    angular accelerations (Ixz coupling included) per body velocity, rate and control."""
    x, u = trim(params, speed_mps)
    a, b = linearize(params, x, u, quasi_static=quasi_static)
    iu, iv, iw, ip, iq, ir = range(6)
    out = {
        'Xu': a[0, iu], 'Yv': a[1, iv], 'Zw': a[2, iw], 'Z_delta_c': b[2, COL],
        'Lp': a[3, ip], 'Lv': a[3, iv], 'L_delta_a': b[3, LAT],
        'Mq': a[4, iq], 'Mu': a[4, iu], 'M_delta_e': b[4, LON],
        'Nr': a[5, ir], 'Nv': a[5, iv], 'Np': a[5, ip], 'N_delta_r': b[5, PED],
    }
    assert tuple(out) == DERIVATIVE_NAMES
    return {k: float(v) for k, v in out.items()}


def inflow_leads(params: RotorParams, speed_mps: float) -> dict[str, tuple[float, float]]:
    """How the collective's vertical force and the pedal's yaw moment lead their
    quasi-static values while the inflows settle, at the trim of an airspeed [m/s]:
    ``{'collective': (ratio, time_s), 'pedal': (ratio, time_s)}``, each the first-order
    lead-lag (1 + ratio tau s) / (1 + tau s) from the servo position to the response over
    its quasi-static derivative: ratio [-] the response with the inflow frozen over the
    settled one (1 + a sigma / (16 lambda) in hover), tau [s] the inflow mode's time
    constant (the main rotor's with the flapping residualised; the tail rotor's own). Exact
    for the linearised rotor: one inflow state per channel."""
    x, u = trim(params, speed_mps)
    jy, ju = _response_jacobians(params, x, u, (0.0, 0.0, 0.0), 1e-6)
    flap, out = [6, 7], {}
    for name, row, ctrl, lam in (('collective', 2, COL, 8), ('pedal', 5, PED, 9)):
        # flapping residualised (collective), the inflow frozen: the leading response
        lead, a_ll = ju[row, ctrl], jy[lam, lam]
        if name == 'collective':
            sol = np.linalg.solve(jy[np.ix_(flap, flap)],
                                  np.column_stack([ju[flap, ctrl], jy[flap, lam]]))
            lead -= jy[row, flap] @ sol[:, 0]
            a_ll -= jy[lam, flap] @ sol[:, 1]
        fast = [6, 7, 8, 9]
        settled = ju[row, ctrl] - jy[row, fast] @ np.linalg.solve(jy[np.ix_(fast, fast)],
                                                                  ju[fast, ctrl])
        if not a_ll < 0.0:
            raise ValueError(f'inflow_leads: the {name} channel\'s inflow mode is not stable '
                             f'at {speed_mps:g} m/s ({a_ll:g} 1/s)')
        out[name] = (float(lead / settled), float(-1.0 / a_ll))
    return out


# --------------------------------------------------------------------------- loading
#: The rotor section: key, lower bound, bound open (value must exceed it), RotorParams
#: field, conversion to SI (deg -> rad where the key says deg). Every key is a mapping
#: ``{value: <number>, source: "<where it comes from>"}``.
ROTOR_KEYS = (
    ('mass_kg', 0.0, True, 'mass_kg', 1.0),
    ('ixx_kgm2', 0.0, True, 'ixx', 1.0),
    ('iyy_kgm2', 0.0, True, 'iyy', 1.0),
    ('izz_kgm2', 0.0, True, 'izz', 1.0),
    ('ixz_kgm2', None, False, 'ixz', 1.0),
    ('air_density_kgpm3', 0.0, True, 'rho', 1.0),
    ('radius_m', 0.0, True, 'radius_m', 1.0),
    ('rotor_speed_radps', 0.0, True, 'omega', 1.0),
    ('blade_count', 1, False, 'blades', None),
    ('chord_m', 0.0, True, 'chord_m', 1.0),
    ('lift_slope_per_rad', 0.0, True, 'lift_slope', 1.0),
    ('lock_number', 0.0, True, 'lock', 1.0),
    ('flap_frequency_ratio', 1.0, False, 'nu', 1.0),
    ('twist_deg', None, False, 'twist', math.pi / 180.0),
    ('shaft_tilt_deg', None, False, 'shaft_tilt', math.pi / 180.0),
    ('hub_height_m', 0.0, False, 'hub_height_m', 1.0),
    ('hub_forward_m', None, False, 'hub_forward_m', 1.0),
    ('profile_drag_d0', 0.0, True, 'd0', 1.0),
    ('profile_drag_d2', 0.0, False, 'd2', 1.0),
    ('tail_rotor_radius_m', 0.0, True, 'tr_radius_m', 1.0),
    ('tail_rotor_speed_radps', 0.0, True, 'tr_omega', 1.0),
    ('tail_rotor_solidity', 0.0, True, 'tr_solidity', 1.0),
    ('tail_rotor_lift_slope_per_rad', 0.0, True, 'tr_lift_slope', 1.0),
    ('tail_rotor_profile_drag', 0.0, False, 'tr_drag', 1.0),
    ('tail_rotor_arm_m', 0.0, True, 'tr_arm_m', 1.0),
    ('tail_rotor_height_m', None, False, 'tr_height_m', 1.0),
    ('flat_plate_area_m2', 0.0, True, 'flat_plate_m2', 1.0),
    ('tailplane_area_m2', 0.0, False, 'tp_area_m2', 1.0),
    ('tailplane_lift_slope_per_rad', 0.0, False, 'tp_lift_slope', 1.0),
    ('tailplane_arm_m', 0.0, False, 'tp_arm_m', 1.0),
    ('tailplane_incidence_deg', None, False, 'tp_incidence', math.pi / 180.0),
    ('fin_area_m2', 0.0, False, 'fin_area_m2', 1.0),
    ('fin_lift_slope_per_rad', 0.0, False, 'fin_lift_slope', 1.0),
    ('fin_arm_m', 0.0, False, 'fin_arm_m', 1.0),
    ('fin_height_m', None, False, 'fin_height_m', 1.0),
    ('tail_surface_cl_max', 0.0, True, 'cl_max', 1.0),
    ('servo_natural_frequency_radps', 0.0, True, 'servo_wn', 1.0),
    ('servo_damping', 0.0, True, 'servo_zeta', 1.0),
    ('transport_delay_s', 0.0, False, 'delay_s', 1.0),
    ('skid_height_m', 0.0, False, 'skid_height_m', 1.0),
)


def rotor_from_section(sec: Section, vehicle: VehicleParams) -> RotorParams:
    """RotorParams from the ``rotor`` section (strict: every key of ROTOR_KEYS, each a
    ``{value, source}`` mapping, nothing else); g and the reference blade angles (the
    collective's and the pedal's trim_deg) come from the vehicle."""
    vals = {}
    for key, lo, lo_open, name, scale in ROTOR_KEYS:
        entry = sec.section(key)
        if scale is None:
            vals[name] = entry.integer('value', lo=int(lo))
        else:
            vals[name] = entry.number('value', lo=lo, lo_open=lo_open) * scale
        entry.text('source')
        entry.done()
    sec.done()
    if vals['ixx'] * vals['izz'] <= vals['ixz'] ** 2:
        raise sec.error('ixz_kgm2', 'the inertia must be positive definite (Ixx Izz > Ixz^2)')
    if vals['chord_m'] * vals['blades'] >= math.pi * vals['radius_m']:
        raise sec.error('chord_m', 'solidity must be below 1')
    return RotorParams(g=vehicle.g, theta0_ref=vehicle.u_trim_ref[COL],
                       thetaT_ref=vehicle.u_trim_ref[PED], **vals)


def load_rotor_vehicle(path: str | os.PathLike) -> tuple[VehicleParams, RotorParams]:
    """Load a rotor vehicle file (``heli_plant: ros__parameters: vehicle: ...`` with the TMAN
    keys, ``model: rotor`` and a ``rotor`` section). The TMAN part is read with
    :func:`heli_common.vehicle.load_vehicle`; every error is a ConfigError naming
    the file and the dotted key."""
    vsec = ros_parameters(path, 'heli_plant').section('vehicle')
    vsec.text('model', choices=('rotor',))
    vehicle = load_vehicle(path)  # the TMAN part (it checks that the rotor section is there)
    rsec = vsec.section('rotor')
    return vehicle, rotor_from_section(rsec, vehicle)


__all__ = ['RotorParams', 'EXT_SIZE', 'EXT_NAMES', 'derivatives', 'rk4_step', 'outputs',
           'servo_step', 'servo_transition', 'Delay', 'plant_step', 'ground_contact',
           'trim', 'trim_report', 'linearize', 'stability_derivatives', 'inflow_leads',
           'state13', 'quaternion_from_euler', 'euler_from_quaternion', 'R_NB',
           'load_rotor_vehicle', 'rotor_from_section', 'ConfigError']

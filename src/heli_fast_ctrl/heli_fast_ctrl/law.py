"""Fast time-scale controller: attitude PD on the error states (Eq. 12), pseudo-controls
U4 = phi_ddot, U5 = theta_ddot, U6 = psi_ddot (Eq. 16), inverted through the Euler
kinematics (Eq. 17) and the TMAN moment model (Eqs. 28-29) into lateral cyclic,
longitudinal cyclic and pedal.

With ``FastGains.incremental`` (not in the paper; preset ``indi``) the moments are inverted
incrementally instead, from the measured angular acceleration and actuator positions
(heli_common.indi): the mapping gives only the control effectiveness.

In the paper the commanded attitude is constant in the fast time scale, so the error
rates are the Euler rates themselves. ``FastGains.rate_feedforward`` (not in the paper)
instead uses the commanded attitude rates and accelerations when the caller gives them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from heli_common.commands import carried_command
from heli_common.indi import (
    EffectivenessEstimator,
    Measured,
    effectiveness_rows,
    incremental_moments,
)
from heli_common.rotations import euler_rates, wrap_pi
from heli_common.schema import pd_gains
from heli_common.state import PHI, PSI, THETA, VD, VE, VN, P, Q, R
from heli_common.tman import moments_for, trim_offsets
from heli_common.vehicle import VehicleParams


@dataclass(frozen=True)
class FastGains:
    """kp [1/s^2], kd [1/s]: s^2 + kd s + kp on each Euler error (Eq. 25); or, with
    kp_axes and kd_axes (roll, pitch, yaw) [1/s^2, 1/s], a pair per axis (not in the
    paper: the roll axis has far more natural damping than the others, and a shared kd
    below the mapping's |Lp| makes the inversion a positive rate feedback at the
    actuator, see ``heli eval margins``)."""

    kp: float
    kd: float
    kp_axes: tuple[float, float, float] | None = None
    kd_axes: tuple[float, float, float] | None = None
    #: invert the moments incrementally (INDI, heli_common.indi) instead of by the model
    incremental: bool = False
    #: the rotor's moment lag behind the cyclic that the synchronisation models [s]
    cyclic_lag_s: float = 0.0
    #: the factors [roll, pitch, yaw] on the mapping's control effectiveness the
    #: increments are computed with (heli_common.indi.incremental_moments)
    effectiveness_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    #: the NLMS step of the effectiveness estimate (0: none, the scale fixed)
    adaptation_gain: float = 0.0
    #: the pedal's yaw-moment lead over its quasi-static value while the tail rotor's
    #: inflow settles, (ratio [-], time constant [s]), that the synchronisation models
    #: (heli_common.indi.SyncFilter; (1, 0): none)
    pedal_lead: tuple[float, float] = (1.0, 0.0)

    @classmethod
    def from_parameters(cls, values: dict) -> 'FastGains':
        """From the heli_fast_ctrl parameter values, checked by heli_common.schema (where
        every range and rule is written)."""
        kp, kd = pd_gains(values, 'heli_fast_ctrl')
        indi = {'incremental': values['inversion'] == 'indi',
                'cyclic_lag_s': values['indi.cyclic_lag_s'],
                'effectiveness_scale': tuple(values['indi.effectiveness_scale']),
                'adaptation_gain': values['indi.adaptation_gain'],
                'pedal_lead': (values['indi.pedal_lead_ratio'],
                               values['indi.pedal_lead_time_s'])}
        if values['axes.enabled']:
            return cls(kp, kd, tuple(values['axes.kp']), tuple(values['axes.kd']), **indi)
        return cls(kp, kd, **indi)


def pseudo_controls(x: Sequence[float], att_c: Sequence[float], gains: FastGains,
                    att_rate_c: Sequence[float] = (0.0, 0.0, 0.0),
                    att_acc_c: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[float, float, float]:
    """(U4, U5, U6) = commanded (phi_ddot, theta_ddot, psi_ddot) [rad/s^2] (Eqs. 12, 16, 25).

    x: plant state; att_c: commanded (phi, theta, psi) [rad]; att_rate_c [rad/s] and
    att_acc_c [rad/s^2]: commanded Euler rates and accelerations (zero in the paper).
    The yaw error is wrapped to (-pi, pi].
    """
    phi, theta, psi, p, q, r = x[PHI], x[THETA], x[PSI], x[P], x[Q], x[R]
    phi_dot, theta_dot, psi_dot = euler_rates(phi, theta, p, q, r)
    if gains.kp_axes is not None:
        (k1, k2, k3), (d1, d2, d3) = gains.kp_axes, gains.kd_axes
        return (att_acc_c[0] - k1 * (phi - att_c[0]) - d1 * (phi_dot - att_rate_c[0]),
                att_acc_c[1] - k2 * (theta - att_c[1]) - d2 * (theta_dot - att_rate_c[1]),
                att_acc_c[2] - k3 * wrap_pi(psi - att_c[2]) - d3 * (psi_dot - att_rate_c[2]))
    kp, kd = gains.kp, gains.kd
    u4 = att_acc_c[0] - kp * (phi - att_c[0]) - kd * (phi_dot - att_rate_c[0])
    u5 = att_acc_c[1] - kp * (theta - att_c[1]) - kd * (theta_dot - att_rate_c[1])
    u6 = att_acc_c[2] - kp * wrap_pi(psi - att_c[2]) - kd * (psi_dot - att_rate_c[2])
    return u4, u5, u6


def body_accel_for(x: Sequence[float], U4: float, U5: float,
                   U6: float) -> tuple[float, float, float]:
    """Body angular acceleration (p_dot, q_dot, r_dot) [rad/s^2; FRD] that gives the Euler
    accelerations (U4, U5, U6) = (phi_ddot, theta_ddot, psi_ddot) at state x (Eq. 17)."""
    phi, theta, p, q, r = x[PHI], x[THETA], x[P], x[Q], x[R]
    phi_dot, theta_dot, psi_dot = euler_rates(phi, theta, p, q, r)
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    p_dot = U4 - U6 * st - psi_dot * theta_dot * ct
    q_dot = (U5 * cf - theta_dot * phi_dot * sf + U6 * sf * ct
             + psi_dot * phi_dot * cf * ct - psi_dot * theta_dot * sf * st)
    r_dot = (-U5 * sf - theta_dot * phi_dot * cf + U6 * cf * ct
             - psi_dot * phi_dot * sf * ct - psi_dot * theta_dot * cf * st)
    return p_dot, q_dot, r_dot


def invert_moments(x: Sequence[float], p_dot: float, q_dot: float, r_dot: float,
                   mapping: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0),
                   ) -> tuple[float, float, float]:
    """(lateral cyclic, longitudinal cyclic, pedal) [rad] giving the body angular
    acceleration (p_dot, q_dot, r_dot) [rad/s^2; FRD] in the mapping's model (Eq. 29),
    on the air-relative velocity (wind: the controller's estimate [m/s; NED])."""
    vn, ve, vd = x[VN] - wind[0], x[VE] - wind[1], x[VD] - wind[2]
    phi, theta, psi, p, q, r = x[PHI], x[THETA], x[PSI], x[P], x[Q], x[R]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    u_b = ct * cp * vn + ct * sp * ve - st * vd
    v_b = (sf * st * cp - cf * sp) * vn + (sf * st * sp + cf * cp) * ve + sf * ct * vd
    speed = airspeed(x, wind)
    der = mapping.derivatives_at(speed)
    return moments_for(der, p_dot, q_dot, r_dot, p, q, r, u_b, v_b,
                       trim_offsets(mapping, speed, der), mapping.coupling_at(speed))


def fast_control(x: Sequence[float], att_c: Sequence[float], collective_c: float,
                 gains: FastGains, mapping: VehicleParams,
                 att_rate_c: Sequence[float] = (0.0, 0.0, 0.0),
                 att_acc_c: Sequence[float] = (0.0, 0.0, 0.0),
                 wind: Sequence[float] = (0.0, 0.0, 0.0),
                 measured: Measured | None = None,
                 estimator: EffectivenessEstimator | None = None,
                 ) -> tuple[float, float, float, float]:
    """One evaluation of the fast loop.

    x: plant state; att_c: commanded attitude [rad]; collective_c: the slow loop's
    collective [rad], passed through; wind: the controller's wind estimate [m/s; NED];
    measured: the filtered angular acceleration and actuator positions (needed with
    ``gains.incremental``: a ValueError without them); estimator: the effectiveness
    estimate, updated with these measurements, whose scale then replaces
    ``gains.effectiveness_scale`` (None: the fixed scale).
    Returns the control command (lateral_cyclic, longitudinal_cyclic, collective,
    pedal) [rad].
    """
    u4, u5, u6 = pseudo_controls(x, att_c, gains, att_rate_c, att_acc_c)
    nu = body_accel_for(x, u4, u5, u6)
    if gains.incremental:
        if measured is None:
            raise ValueError('the incremental fast loop needs the measured angular '
                             'acceleration and actuator positions')
        G = effectiveness_rows(mapping, airspeed(x, wind))  # (heli_common.indi, as floats)
        if estimator is not None:
            estimator.update(measured, G)
        scale = gains.effectiveness_scale if estimator is None else estimator.scale
        G = [[g * k for g in row] for row, k in zip(G, scale)]  # each row times its scale
        lat, lon, ped = incremental_moments(nu, measured, G)
    else:
        lat, lon, ped = invert_moments(x, *nu, mapping, wind)
    return lat, lon, float(collective_c), ped


def effectiveness_estimator(gains: FastGains) -> EffectivenessEstimator | None:
    """A new effectiveness estimate for a flight with these gains (incremental, with an
    adaptation_gain > 0), else None: the one the batch simulator and the node keep."""
    if gains.incremental and gains.adaptation_gain > 0.0:
        return EffectivenessEstimator(gains.effectiveness_scale, gains.adaptation_gain)
    return None


def airspeed(x: Sequence[float], wind: Sequence[float] = (0.0, 0.0, 0.0)) -> float:
    """|v - wind| [m/s]: the airspeed the mapping's derivatives are looked up on."""
    vn, ve, vd = x[VN] - wind[0], x[VE] - wind[1], x[VD] - wind[2]
    return math.sqrt(vn * vn + ve * ve + vd * vd)


def fast_tick(t: float, x: Sequence[float], cmd_t: float, att_c: Sequence[float],
              collective_c: float, gains: FastGains, mapping: VehicleParams,
              att_rate_c: Sequence[float] = (0.0, 0.0, 0.0),
              att_acc_c: Sequence[float] = (0.0, 0.0, 0.0),
              wind: Sequence[float] = (0.0, 0.0, 0.0),
              measured: Measured | None = None,
              estimator: EffectivenessEstimator | None = None,
              ) -> tuple[float, float, float, float]:
    """The fast loop's tick at t [s] on the slow command stamped cmd_t [s]: the commanded
    attitude carried forward (:func:`carried_command`), then :func:`fast_control` (which
    updates the effectiveness estimate, given one). Used by the batch simulator and the
    node."""
    att, rate = carried_command(t - cmd_t, att_c, att_rate_c, att_acc_c)
    return fast_control(x, att, collective_c, gains, mapping, rate, att_acc_c, wind, measured,
                        estimator)

"""Incremental nonlinear dynamic inversion (INDI): the measured-acceleration form of the
fast loop's moment inversion and of the slow loop's force inversion. ROS-free, numpy only.

The model-based inversion (Eq. 29) asks the mapping for everything: the command is the one
whose *modelled* angular acceleration f(x) + G u equals the wanted one, nu. INDI asks it
only for the control effectiveness G = d(angular acceleration)/d(controls): with the
measured angular acceleration w_dot_f and the actuator positions u_f of the same instant,

    u = u_f + G^-1 (nu - w_dot_f)                                   (Sieberling et al. 2010)

the increment that closes the gap between the wanted and the measured acceleration. Where
the mapping's f(x) is wrong (damping, speed derivatives, trim, cross-couplings it lacks,
gusts) the measurement carries the truth; where G is off by a factor k, the loop's
bandwidth changes by about 1/k instead of the command by k. With exact measurements of the
mapping's own model the two give the same command (tested): u_f + G^-1 (nu - f - G u_f) =
G^-1 (nu - f).

Synchronisation. The measured angular acceleration and specific force are low-passed by
the navigation filter (heli_nav, a 2nd-order Butterworth of cut-off ``accel_filter_hz``),
which delays them by about 11 ms at 20 Hz. The actuator positions go through the same
low-pass (:class:`SyncFilter`), so that u_f is the input that produced w_dot_f (Smeur, de
Croon and Chu 2016: "synchronise the filtered inputs"). The positions are the plant's
measured ones (/heli/actuators: after the servos, the transport delay and the rate and
travel clips), fed at every plant step. The rotor's own lag between the servo position
and the moment (flapping: a first-order lag of 16 / (gamma Omega), 0.071 s on the BO-105)
is modelled on the cyclic channels before the low-pass (``cyclic_lag_s``): without it the
increments overshoot what the rotor delivers a moment later, and on the rotor plant the
fast loop falls into a 2.75 Hz limit cycle with the cyclic and pedal rate-saturated 90 %
of the time (measured; with a lag of 0.05-0.10 s it flies the slalom within 0.37 m,
before the effectiveness scales below: 0.42 m with them).

The inflows make the collective's thrust and the pedal's yaw moment lead their
quasi-static values: with the inflow frozen a blade-pitch step gives 1 + a sigma / (16
lambda) times the settled response, which then settles with the inflow's time constant
(heli_plant.rotor.inflow_leads; BO-105 hover: the tail rotor 1.745x over 9.1 ms, the main
rotor 1.541x over 62.7 ms). The synchronisation can model each as a lead-lag (1 + r tau
s) / (1 + tau s) before the low-pass (``pedal_lead``, ``collective_lead``): without it the
increments see the fast response as effectiveness, and a scale that covers it (1.25 x
1.745 on the yaw) leaves them only half the quasi-static effectiveness, a positive
feedback of half the filtered pedal (the pedal's phase margin at the actuator 23 deg in
hover; 46 deg with the lead, measured on the linearised rotor plant). The preset models
the pedal's; not the collective's: the TMAN plant, which flies the same preset, lags its
thrust behind the collective (the engine, 0.1 s) where the rotor leads it, and a lead
modelled on a lagging plant is a positive feedback there (measured: the collective
rate-saturated 74 % of a hover reposition).

The slow loop's force inversion (cascaded INDI, Smeur, de Croon and Chu 2018, there on the
thrust of a multirotor): the in-plane specific forces Fx/m, Fy/m of Eq. 26 are taken as
measured instead of modelled, and the collective is the measured (synchronised) one plus
the increment that closes the gap in Fz/m with the mapping's collective effectiveness
Z_delta_c:

    collective = collective_f + (Fz/m wanted - Fz/m measured) / Z_delta_c

so that a mass or a Z_delta_c that the mapping has wrong, and the trim thrust, cost no
steady height error.

Effectiveness margin. With the plant's effectiveness k times the one the increments use,
u = (1 - k) u_f + G^-1 (nu - ...): through the actuators' and filters' lags the increments'
loop diverges for k > 2 (|1 - k| < 1 is needed), and is slow for small k. The loops take a
factor per axis on the mapping's effectiveness (``effectiveness_scale``) to centre the
range of k they must fly on; the rotor's response to the servos is faster than its
quasi-static derivative (inflow: 1.75x on the BO-105's tail rotor, 1.54x on its main rotor
in hover), which the factor must cover too.

Adaptation (``adaptation_gain`` > 0, :class:`EffectivenessEstimator`). The margin above
buys a factor of two of the control power's error at a price: where the plant has less
than the increments assume, the inner loop is slow (at half the control power 0.4 of its
design; the slalom's roll error 14 deg). The fast loop can instead estimate each axis'
effectiveness from what it measures, a normalised least-mean-squares step per tick on the
changes of the filtered angular acceleration and actuator positions (Smeur, de Croon and
Chu 2016 estimate the whole matrix so): g += mu e du / (du^2 + eps), e = dw - g du, with a
dead band below 1 mrad of change, per axis, bounded to 0.25-4 times the mapping's; the
increments then use EFFECTIVENESS_MARGIN times the estimate. It starts from the preset's
scale over the margin. The cyclic cross-coupling keeps the mapping's values.

Frames: angular accelerations and specific forces in FRD body axes, controls as the
deviations from hover trim of heli_common.state.CONTROL_NAMES.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .lowpass import LowPass2
from .state import COL, CONTROL_SIZE, PED
from .vehicle import VehicleParams

#: DERIVATIVES indices of the control derivatives (heli_common.vehicle)
_ZDC, _LDA, _MDE, _NDR = 3, 6, 9, 13
#: the increments use this times the estimated effectiveness (EffectivenessEstimator): a
#: plant with up to 2 / 1.25 = 1.6 times the estimate stays inside the increments' bound
EFFECTIVENESS_MARGIN = 1.25
#: the estimator's bounds on its ratio to the mapping's effectiveness, and its dead band
#: [rad^2] (changes of the filtered actuator position below about 1 mrad per tick teach
#: little beyond the noise)
RATIO_BOUNDS = (0.25, 4.0)
DEAD_BAND_RAD2 = 1e-6


@dataclass(frozen=True)
class Measured:
    """What the incremental laws take from the sensors at a tick: angular_accel [rad/s^2;
    FRD] and specific_force [m/s^2; FRD] at the cg, low-passed (the navigation filter's
    outputs), and u_f, the actuator positions through the same low-pass [rad] (CONTROL_NAMES
    order, deviations from hover trim)."""

    angular_accel: tuple[float, float, float]
    specific_force: tuple[float, float, float]
    u_f: tuple[float, float, float, float]


class SyncFilter:
    """The actuator positions through the navigation filter's output low-pass, at the plant
    step: ``feed`` each step's positions (those held over the step, as the plant publishes
    them on /heli/actuators, stamped at the step's end) in time order; ``u_f`` is then the
    filtered position that goes with the angular acceleration measured at that stamp."""

    def __init__(self, cutoff_hz: float, dt: float, cyclic_lag_s: float = 0.0,
                 leads: dict[int, tuple[float, float]] | None = None):
        """cutoff_hz: the navigation filter's accel_filter_hz [Hz]; dt: plant step [s];
        cyclic_lag_s: the rotor's moment lag behind the cyclic [s] (0: none), a first-order
        lag on the two cyclic channels; leads: {channel (CONTROL_NAMES index): (ratio [-],
        tau [s])}, the response's lead over its quasi-static value while an inflow settles,
        (1 + ratio tau s) / (1 + tau s) = ratio + (1 - ratio) / (1 + tau s) on that channel
        (the collective's and the pedal's: heli_plant.rotor.inflow_leads; a ratio of 1 or a
        tau of 0: none). Each lag is discretised exactly for the held positions."""
        self._lp = LowPass2(cutoff_hz, CONTROL_SIZE)
        self._lp.set_step(dt)
        self._a = math.exp(-dt / cyclic_lag_s) if cyclic_lag_s > 0.0 else 0.0
        self._lagged: list[float] | None = None
        #: (channel, ratio, exp(-dt / tau)) of each lead in force
        self._leads = [(int(ch), float(r), math.exp(-dt / tau))
                       for ch, (r, tau) in sorted((leads or {}).items())
                       if tau > 0.0 and r != 1.0]
        self._lead_state: list[float] | None = None
        self.fed = 0  #: positions fed so far

    def feed(self, u_act: Sequence[float]) -> None:
        """One plant step's actuator positions [rad]."""
        u = list(map(float, u_act))
        if self._a:
            if self._lagged is None:  # at rest on the first one
                self._lagged = u[:2]
            a, y = self._a, self._lagged
            y[0] = a * y[0] + (1.0 - a) * u[0]
            y[1] = a * y[1] + (1.0 - a) * u[1]
            u[0], u[1] = y
        if self._leads:
            if self._lead_state is None:  # at rest on the first one
                self._lead_state = [u[ch] for ch, _, _ in self._leads]
            z = self._lead_state
            for i, (ch, r, a) in enumerate(self._leads):
                z[i] = a * z[i] + (1.0 - a) * u[ch]
                u[ch] = r * u[ch] + (1.0 - r) * z[i]
        self._lp.step(np.asarray(u))
        self.fed += 1

    @property
    def u_f(self) -> tuple[float, float, float, float]:
        """The filtered positions [rad] (the first fed before any: it starts at rest)."""
        if not self.fed:
            raise RuntimeError('SyncFilter: no actuator position fed yet')
        return tuple(self._lp.z[0].tolist())


def sync_leads(slow_gains, fast_gains) -> dict[int, tuple[float, float]]:
    """The leads the synchronisation models (:class:`SyncFilter`'s ``leads``): the
    collective's of the slow loop's gains (heli_slow_ctrl.law.SlowGains.collective_lead)
    and the pedal's of the fast loop's (heli_fast_ctrl.law.FastGains.pedal_lead)."""
    return {COL: tuple(slow_gains.collective_lead), PED: tuple(fast_gains.pedal_lead)}


def moment_effectiveness(mapping: VehicleParams, speed_mps: float) -> np.ndarray:
    """G (3, 3) [rad/s^2 per rad]: d(p_dot, q_dot, r_dot) / d(lateral cyclic, longitudinal
    cyclic, pedal) of the mapping at the airspeed [m/s] (Eq. 28 with the cyclic
    cross-coupling L_delta_e, M_delta_a where the mapping has it)."""
    return np.array(effectiveness_rows(mapping, speed_mps))


def effectiveness_rows(mapping: VehicleParams, speed_mps: float) -> tuple[tuple, tuple, tuple]:
    """The rows of :func:`moment_effectiveness` as tuples of floats (no array: what the
    fast loop computes with)."""
    der = mapping.derivatives_at(speed_mps)
    lde, mda = mapping.coupling_at(speed_mps) or (0.0, 0.0)
    return (der[_LDA], lde, 0.0), (mda, der[_MDE], 0.0), (0.0, 0.0, der[_NDR])


def incremental_moments(nu: Sequence[float], measured: Measured, G: np.ndarray,
                        ) -> tuple[float, float, float]:
    """(lateral cyclic, longitudinal cyclic, pedal) [rad]: u_f + G^-1 (nu - w_dot_f).

    nu: the wanted body angular acceleration [rad/s^2; FRD]; measured: the filtered
    angular acceleration and actuator positions (:class:`Measured`); G: the moment
    effectiveness (:func:`moment_effectiveness`; or its rows of floats,
    :func:`effectiveness_rows`). The cyclic 2 x 2 block is solved in closed form, the pedal
    alone (G has no pedal coupling in the TMAN form). Plain floats out (the plant
    integrates them: numpy scalars would cost it several times the arithmetic)."""
    (a, b, _), (c, d, _), (_, _, n) = _rows(G)
    e0 = nu[0] - measured.angular_accel[0]
    e1 = nu[1] - measured.angular_accel[1]
    e2 = nu[2] - measured.angular_accel[2]
    det = a * d - b * c
    u = measured.u_f
    return (u[0] + (d * e0 - b * e1) / det, u[1] + (a * e1 - c * e0) / det, u[3] + e2 / n)


def incremental_collective(fz_wanted: float, measured: Measured, mapping: VehicleParams,
                           speed_mps: float, effectiveness_scale: float = 1.0) -> float:
    """The collective [rad] that closes the gap between the wanted Fz/m [m/s^2; FRD z] and
    the measured one with the mapping's Z_delta_c at the airspeed [m/s], times
    effectiveness_scale: collective_f + (Fz/m wanted - Fz/m measured) / (scale Z_delta_c)."""
    zdc = mapping.derivatives_at(speed_mps)[_ZDC] * effectiveness_scale
    return measured.u_f[2] + (fz_wanted - measured.specific_force[2]) / zdc


class EffectivenessEstimator:
    """The fast loop's estimate of each axis' control effectiveness (roll from the lateral
    cyclic, pitch from the longitudinal, yaw from the pedal), as a ratio to the mapping's
    diagonal at the current airspeed. ``update`` at every fast tick with that tick's
    measurements; ``scale`` is then the factor on the mapping's effectiveness the
    increments use (EFFECTIVENESS_MARGIN times the ratio)."""

    def __init__(self, initial_scale: Sequence[float], gain: float):
        """initial_scale: the preset's effectiveness_scale [-] (the ratio starts at it over
        the margin); gain: the NLMS step mu [-], in (0, 1]."""
        self.ratio = [float(v) / EFFECTIVENESS_MARGIN for v in initial_scale]
        self.gain = float(gain)
        self._prev: tuple | None = None

    @property
    def scale(self) -> tuple[float, float, float]:
        m = EFFECTIVENESS_MARGIN
        return (m * self.ratio[0], m * self.ratio[1], m * self.ratio[2])

    def update(self, measured: Measured, G: np.ndarray) -> None:
        """One tick: measured (the filtered angular acceleration [rad/s^2; FRD] and actuator
        positions [rad]); G the mapping's moment effectiveness at the airspeed
        (:func:`moment_effectiveness`, or its rows of floats), whose diagonal the ratio is
        to."""
        w = measured.angular_accel
        u = (measured.u_f[0], measured.u_f[1], measured.u_f[3])
        if self._prev is not None:
            w0, u0 = self._prev
            lo, hi = RATIO_BOUNDS
            rows = _rows(G)
            for i in range(3):
                g0 = rows[i][i]
                du = u[i] - u0[i]
                g = self.ratio[i] * g0
                e = (w[i] - w0[i]) - g * du
                du2 = du * du
                g += self.gain * e * du / (du2 + DEAD_BAND_RAD2) * min(1.0, du2 / DEAD_BAND_RAD2)
                self.ratio[i] = min(max(g / g0, lo), hi)
        self._prev = (tuple(w), u)


def _rows(G) -> Sequence[Sequence[float]]:
    """A moment effectiveness' rows of floats: an array's (as floats), else G itself
    (rows of floats already, :func:`effectiveness_rows`)."""
    return np.asarray(G, dtype=float).tolist() if isinstance(G, np.ndarray) else G

"""Gains from the vehicle's own data: ``heli design VEHICLE_FILE [--out PRESET]``.

The procedure places the loops from what the vehicle file says (a ``model: rotor`` file:
its TMAN part is the controllers' mapping, its rotor section the bandwidths), by rules
whose constants are stated here, then checks the result (:func:`check`). Nothing is tuned
by search: a vehicle whose loops cannot be placed within its limits is refused with the
rule that fails.

1. **Attitude-loop frequency from the lags.** The attitude path's lags add to
   T = tau_flap + 2 zeta_s / wn_s + delay + T_fast / 2 (the flapping 16 / (Lock number x
   rotor speed), the servo, the transport delay and the fast loop's hold). The attitude
   loop's natural frequency is PHASE_BUDGET_RAD / T: the lags cost that much phase there.
   PHASE_BUDGET_RAD is the default design's on the BO-105 (0.5797 rad = 33 deg: 4.8646
   rad/s times its 119.2 ms; the loop whose actuator margins were measured >= 6 dB / 45
   deg, issue 11), so the BO-105 comes out at the default's attitude frequency by
   construction; the rule carries that budget to another vehicle.
2. **Composite placement, the default's separation.** The five poles of the horizontal
   chain (``config/presets/default.yaml``: zeta 0.8 at 0.9 rad/s, zeta 0.9 at 3.2 rad/s,
   -0.6 rad/s, found by the separation and design sweeps of issue 6) scale with the
   attitude frequency over the default's; the gains kd_f, kp_f, kd_s, kp_s, ki_s follow
   from the chain polynomial s^5 + kd_f s^4 + kp_f s^3 + kp_f kd_s s^2 + kp_f kp_s s +
   kp_f ki_s.
3. **Per axis** (as issue 11 found on the BO-105): roll zeta 1.0 with kd at least
   ROLL_KD_OVER_LP x the mapping's |Lp| at hover (below it the inversion is a positive
   rate feedback at the lateral cyclic) and its frequency at least the attitude loop's;
   pitch at PITCH_OVER_ATTITUDE of the attitude frequency, zeta 0.81 (the pitch loop
   crosses over higher for its frequency: less damping); yaw
   the composite pair.
4. **Limits from the collective.** The whole acceleration (feedback plus path): the tilt
   the collective's headroom holds in a level turn, acos(g / (g + |Z_delta_c| x
   headroom)), at most MAX_TILT_DEG; the feedback's: the base preset's, within that; the
   vertical feedback at most a third of the headroom.
5. **Limits from the cyclic.** A tilt the aircraft takes it must also take back: braking
   from it reverses it. Per cyclic axis, the reversal of a tilt theta to -theta at the
   cyclic's full travel both ways (angular accelerations a+ and a-: the mapping's hover
   M_delta_e or L_delta_a times the travel from trim, the rotation sped up on one side
   and stopped on the other) takes sqrt(4 theta (1 / a+ + 1 / a-)); the acceleration
   along (pitch) and across (roll) the heading is limited to g tan(theta) of the tilt
   that reverses in REVERSAL_BUDGET_S, within rule 4's (the feedback's too). The budget
   is the default design's on the BO-105: its 50 deg on its 10 deg of cyclic each way at
   M_delta_e 49 rad/s^2/rad, 0.9035 s (the loop whose aggressive reposition overshoots
   1 %), so the BO-105 keeps rule 4's limits by construction. And the position feedback
   counts on the deceleration of the tilt step the attitude loop takes without
   saturating the cyclic (the least over roll and pitch and both directions of the
   travel x control derivative / the axis' kp), g tan of it: the closing speed it asks
   from a large position error is one that deceleration stops from (square root,
   heli_slow_ctrl.law.braking_velocity; linear below braking (kd / kp)^2, so every
   small-signal analysis is unchanged). The OH-6A, with 5.7 deg of aft cyclic, pitches
   up at a third of the BO-105's rate: its 50 deg tilt takes 1.32 s to reverse, and in
   the aggressive reposition (path: 25 m/s^2) it flew at 55 deg nose down, reversed in
   1.5 s with the aft cyclic saturated, reached the path's end 3.3 m short at 14.4 m/s,
   and the feedback's 5.2 m/s^2 of braking stopped it 17 m beyond (57 % overshoot). Its
   pitch is limited to 23 deg (4.2 m/s^2), its braking to 9.5 deg (1.6 m/s^2). Either
   alone is not enough: the tilt limit alone leaves a linear feedback that asks for
   closing speeds it cannot stop from (12.7 % overshoot, re-accelerating after stopping
   short), the braking-aware feedback alone cannot undo a 55 deg tilt in time (56.8 %);
   both: 0.8 %. (A tilt limit in every direction, tried first: the slalom's 6.7 m/s^2 of
   bank needs the roll it would cut, 17-24 m, degraded.)
6. **The incremental inversion's numbers** (``--inversion indi``): the cyclic's flapping lag
   tau_flap and the pedal's inflow lead in hover (heli_plant.rotor.inflow_leads: the tail
   rotor's thrust with its inflow frozen over the settled one, 1 + a sigma / (16 lambda_T),
   and the inflow's time constant), which the synchronisation models; each axis'
   effectiveness scale EFFECTIVENESS_MARGIN x the rotor model's quasi-static control
   derivative over the mapping's (roll, pitch, yaw); the collective's EFFECTIVENESS_MARGIN
   x the main rotor's thrust before its inflow settles over its quasi-static value (its
   lead is not modelled: the TMAN mapping, flown with the same preset, lags its thrust
   behind the collective with the engine where the rotor leads it, and a modelled lead
   there rate-saturates the collective), and the effectiveness estimate's step
   ADAPTATION_GAIN (heli_common.indi; the preset indi's).

7. **The margins, the one search** (:func:`meet_margins`, ``heli design`` runs it after
   rules 1-6; model-based inversion only). Rules 1 and 3 carry the BO-105's phase budget,
   which stands for the lags but not for a rotor whose pitch or roll dynamics cost more
   phase at crossover. The actuator margins on the rotor plant (heli_analysis.margins,
   6 dB / 45 deg at each trim speed) are measured; each attitude axis whose actuator loop
   misses them (roll at the lateral cyclic, pitch at the longitudinal, yaw at the pedal)
   has its pair's frequency lowered by MARGIN_STEP at its damping (roll's kd kept at
   least ROLL_KD_OVER_LP |Lp|), the margins measured again, until every loop meets them
   or the axis reaches MARGIN_FLOOR of rule 3's frequency (then the check says which is
   missed). A vehicle that meets them at rule 3's is not changed, so the BO-105 keeps
   the default. The OH-6A: its longitudinal cyclic's phase margin 37.1-45.1 deg at rule
   3's 4.21 rad/s pitch (its articulated rotor's pitch response), met after 2 steps,
   3.80 rad/s. Not for ``--inversion indi``: broken at an actuator the incremental law is a
   unity positive feedback of the actuator's own filtered position plus the attitude
   loop; its margins are not monotone in the attitude gains (the BO-105 indi preset's
   lateral cyclic at hover: 6.5 dB / 18.4 deg, 3.3 / 8.6 at 0.8 of its frequencies, 7.9 /
   28.1 at 1.2, 2.4 / 15.1 at 1.7), so lowering an axis does not find them.

Everything else (feed-forward, integral bounds and bands) is the base preset's (the
sideslip envelope is heli.yaml's).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heli_common.config import ConfigError
from heli_common.indi import EFFECTIVENESS_MARGIN
from heli_common.state import COL, LAT, LON

#: the phase the attitude path's lags may cost at the attitude loop's frequency [rad]
PHASE_BUDGET_RAD = 0.5797
#: the default design's attitude frequency [rad/s] and its chain poles, (zeta, wn) pairs
#: and a real pole [rad/s], which the design scales
REF_ATTITUDE_RADPS = 4.86460687
REF_PAIRS = ((0.8, 0.9), (0.9, 3.2))
REF_REAL = -0.6
ROLL_KD_OVER_LP = 1.2
ROLL_ZETA = 1.0
PITCH_OVER_ATTITUDE = 4.0 / REF_ATTITUDE_RADPS
PITCH_ZETA = 0.81
MAX_TILT_DEG = 50.0
#: the time a tilt may take to reverse at the cyclic's full travel [s]: the BO-105
#: default's 50 deg, sqrt(4 x 0.8727 rad x 2 / (49.0 rad/s^2/rad x 0.1745 rad))
REVERSAL_BUDGET_S = 0.90351
#: the incremental fast loop's effectiveness estimate's step (indi.adaptation_gain)
ADAPTATION_GAIN = 0.02
#: below these the loops cannot be placed: the attitude frequency [rad/s] (a slower loop
#: leaves the position loop under a tenth of a rad/s), the tilt the collective holds [deg]
MIN_ATTITUDE_RADPS = 1.5
MIN_TILT_DEG = 10.0
#: rule 7: the factor on an axis' frequency per step, and the least fraction of rule 3's
#: frequency it goes to (below it the position loops' separation from the attitude loop
#: is no longer the separation study's)
MARGIN_STEP = 0.95
MARGIN_FLOOR = 0.6
#: rule 7: the actuator loops of the three attitude axes (CONTROL_NAMES) in axes order
AXIS_LOOPS = ('lateral_cyclic', 'longitudinal_cyclic', 'pedal')


@dataclass(frozen=True)
class Design:
    """The designed numbers and how they were found (``why``: rule -> text)."""

    attitude_radps: float
    lag_s: float
    fast_kp: float
    fast_kd: float
    slow_kp: float
    slow_kd: float
    slow_ki: float
    axes_kp: tuple[float, float, float]
    axes_kd: tuple[float, float, float]
    feedback_vertical_mps2: float
    feedback_total_mps2: float
    total_mps2: float
    longitudinal_mps2: float
    lateral_mps2: float
    braking_mps2: float
    cyclic_lag_s: float
    effectiveness_scale: tuple[float, float, float]
    collective_scale: float
    collective_lead: tuple[float, float]
    pedal_lead: tuple[float, float]
    why: dict


def chain_gains(wn_att: float) -> tuple[float, float, float, float, float]:
    """(kd_f, kp_f, kd_s, kp_s, ki_s) of the composite chain with the default's poles scaled
    by wn_att / REF_ATTITUDE_RADPS [rad/s]."""
    k = wn_att / REF_ATTITUDE_RADPS
    poly = np.poly1d([1.0, -REF_REAL * k])
    for zeta, wn in REF_PAIRS:
        w = wn * k
        poly = poly * np.poly1d([1.0, 2.0 * zeta * w, w * w])
    _, c4, c3, c2, c1, c0 = poly.coeffs
    return float(c4), float(c3), float(c2 / c3), float(c1 / c3), float(c0 / c3)


def design(vehicle_file: str | Path, fast_hz: float, base_limits: dict | None = None) -> Design:
    """The design for a ``model: rotor`` vehicle file; a ConfigError names what is missing
    or which rule cannot be met. base_limits: the base preset's heli_slow_ctrl values
    (the feedback limits; default: the default preset's)."""
    if base_limits is None:
        from heli_common.schema import load_node_parameters
        base_limits = load_node_parameters('heli_slow_ctrl', 'default')
    from heli_plant.model import load_plant_vehicle
    from heli_plant.rotor import inflow_leads, stability_derivatives
    v, rp = load_plant_vehicle(vehicle_file)
    if rp is None:
        raise ConfigError(f'{vehicle_file}: heli design needs the rotor data (model: rotor): '
                          'the flapping lag, the servo bandwidth and the transport delay set '
                          'the attitude loop, and this file has none')
    tau = rp.flap_tau_s
    lag = tau + 2.0 * rp.servo_zeta / rp.servo_wn + rp.delay_s + 0.5 / fast_hz
    wn = PHASE_BUDGET_RAD / lag
    why = {'attitude': f'lags {lag * 1e3:.1f} ms (flapping {tau * 1e3:.1f}, servo '
                       f'{2e3 * rp.servo_zeta / rp.servo_wn:.1f}, delay {rp.delay_s * 1e3:.1f}, '
                       f'hold {500.0 / fast_hz:.1f}): {PHASE_BUDGET_RAD} rad / lag = '
                       f'{wn:.3f} rad/s'}
    if wn < MIN_ATTITUDE_RADPS:
        raise ConfigError(f'{vehicle_file}: the attitude loop cannot be placed: its lags '
                          f'({lag * 1e3:.0f} ms) allow {wn:.2f} rad/s, below '
                          f'{MIN_ATTITUDE_RADPS} rad/s')
    kd_f, kp_f, kd_s, kp_s, ki_s = chain_gains(wn)
    der = v.derivatives_at(0.0)
    lp, lda, mde, ndr, zdc = der[4], der[6], der[9], der[13], der[3]
    kd_roll = max(2.0 * ROLL_ZETA * wn, ROLL_KD_OVER_LP * abs(lp))
    kp_roll = (kd_roll / (2.0 * ROLL_ZETA)) ** 2
    w_pitch = PITCH_OVER_ATTITUDE * wn
    kp_pitch, kd_pitch = w_pitch * w_pitch, 2.0 * PITCH_ZETA * w_pitch
    why['axes'] = (f'roll kd max(2 zeta wn {2.0 * ROLL_ZETA * wn:.3f}, {ROLL_KD_OVER_LP} x '
                   f'|Lp| {abs(lp):.3f}), zeta {ROLL_ZETA}; pitch {w_pitch:.3f} rad/s, zeta '
                   f'{PITCH_ZETA}; yaw the chain')
    g = v.g
    headroom = abs(zdc) * v.u_max[COL]  # more thrust: collective up from trim
    tilt_all = min(math.radians(MAX_TILT_DEG), math.acos(g / (g + headroom)))
    if math.degrees(tilt_all) < MIN_TILT_DEG:
        raise ConfigError(f'{vehicle_file}: the accelerations cannot be placed: the '
                          f'collective\'s headroom ({headroom:.2f} m/s^2 above the hover '
                          f'trim) holds only {math.degrees(tilt_all):.1f} deg of tilt in a '
                          f'level turn (below {MIN_TILT_DEG:g} deg)')
    base_fb = base_limits['priority.feedback_total_mps2']
    fb_total = min(base_fb, g * math.tan(tilt_all))
    fb_vertical = min(base_limits['priority.feedback_vertical_mps2'], headroom / 3.0, fb_total)
    why['limits'] = (f'whole tilt {math.degrees(tilt_all):.1f} deg (the least of '
                     f'{MAX_TILT_DEG:g} and what the collective headroom {headroom:.2f} m/s^2 '
                     f'holds); feedback {fb_total:.2f} m/s^2 (the base preset\'s, within it); '
                     f'vertical feedback {fb_vertical:.2f} m/s^2 (at most a third of the '
                     'headroom)')
    axes, steps = [], []
    for i, deriv, kp_axis in ((LON, mde, kp_pitch), (LAT, lda, kp_roll)):  # pitch, roll
        up, down = abs(deriv) * v.u_max[i], abs(deriv) * abs(v.u_min[i])  # [rad/s^2]
        axes.append(min(tilt_all, REVERSAL_BUDGET_S ** 2 / (4.0 * (1.0 / up + 1.0 / down))))
        steps.append(min(up, down) / kp_axis)
    lon_all, lat_all = (g * math.tan(a) for a in axes)
    braking = g * math.tan(min(steps))
    why['cyclic'] = (f'the tilt that reverses in {REVERSAL_BUDGET_S} s: pitch '
                     f'{math.degrees(axes[0]):.1f} deg ({lon_all:.2f} m/s^2), roll '
                     f'{math.degrees(axes[1]):.1f} deg ({lat_all:.2f} m/s^2); braking: the '
                     f'tilt step without cyclic saturation, {math.degrees(min(steps)):.1f} deg '
                     f'({braking:.2f} m/s^2)')
    sd = stability_derivatives(rp, 0.0)
    leads = inflow_leads(rp, 0.0)
    m = EFFECTIVENESS_MARGIN
    ratios = (sd['L_delta_a'] / lda, sd['M_delta_e'] / mde, sd['N_delta_r'] / ndr)
    scale = tuple(float(m * r) for r in ratios)
    (rc, tc), (rp_, tp) = leads['collective'], leads['pedal']
    why['indi'] = (f'cyclic lag {tau:.3f} s; pedal lead {rp_:.3f} over {tp * 1e3:.2f} ms; '
                   f'effectiveness {m} x (rotor over mapping, quasi-static: roll '
                   f'{ratios[0]:.3f}, pitch {ratios[1]:.3f}, yaw {ratios[2]:.3f}; collective: '
                   f'the thrust before the inflow settles over the quasi-static, {rc:.3f}, its '
                   f'lead over {tc * 1e3:.1f} ms not modelled); N_delta_r {ndr:.2f} rad/s^2/rad')
    return Design(wn, lag, kp_f, kd_f, kp_s, kd_s, ki_s, (kp_roll, kp_pitch, kp_f),
                  (kd_roll, kd_pitch, kd_f), fb_vertical, fb_total, g * math.tan(tilt_all),
                  lon_all, lat_all, braking, tau, scale, float(m * rc),
                  (1.0, 0.0), (float(rp_), float(tp)), why)


def _actuator_margins(d: Design, base: dict, vehicle_file: str) -> dict:
    """{speed [kt]: {loop: margins}} of the design d's model-based preset on the rotor
    plant (heli_analysis.margins, estimated sensing as the check flies it)."""
    import copy
    return _margins_of(preset_text(d, copy.deepcopy(base), vehicle_file, 'ndi'), vehicle_file)


@functools.lru_cache(maxsize=16)
def _margins_of(text: str, vehicle_file: str) -> dict:
    """The margins of a preset's text on a vehicle file (the same text, the same numbers:
    kept, as the design and its callers ask for the same ones again)."""
    import tempfile

    from .margins import MARGIN_SPEEDS_KT, margins_at
    from .settings import load_settings
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / 'trial.yaml'
        f.write_text(text)
        s = load_settings('slalom', str(f), vehicle_file, sensing='estimated')
    return {kt: margins_at(s, kt, 'rotor', multiloop=False)['loops'] for kt in MARGIN_SPEEDS_KT}


def meet_margins(d: Design, base: dict, vehicle_file: str | Path, inversion: str = 'ndi',
                 ) -> tuple[Design, list[str]]:
    """Rule 7: the design with each attitude axis whose actuator loop misses 6 dB / 45 deg
    at a trim speed lowered in MARGIN_STEP steps (at most to MARGIN_FLOOR of rule 3's
    frequency), and a line per step; base: the base preset's file contents (both nodes).
    d unchanged where it meets them, and for inversion 'indi' (not run: why says so)."""
    if inversion == 'indi':
        return dataclasses.replace(d, why={**d.why, 'margins': (
            'not run for inversion indi (its actuator margins are not monotone in the '
            'attitude gains: lowering them lowers the cyclic\'s, the increments\' positive '
            'feedback of the filtered positions then dominating)')}), []
    from .margins import meets
    vehicle_file = str(vehicle_file)
    from heli_plant.model import load_plant_vehicle
    lp = abs(load_plant_vehicle(vehicle_file)[0].derivatives_at(0.0)[4])
    w0 = [math.sqrt(k) for k in d.axes_kp]
    zeta = [kd / (2.0 * w) for kd, w in zip(d.axes_kd, w0)]
    factor = [1.0, 1.0, 1.0]
    steps = []
    while True:
        rows = _actuator_margins(d, base, vehicle_file)
        short = [i for i, name in enumerate(AXIS_LOOPS)
                 if any(not meets(r[name]) for r in rows.values())]
        worst = {AXIS_LOOPS[i]: min((r[AXIS_LOOPS[i]]['pm_deg'], r[AXIS_LOOPS[i]]['gm_db'])
                                    for r in rows.values()) for i in short}
        movable = [i for i in short if factor[i] * MARGIN_STEP >= MARGIN_FLOOR - 1e-12]
        if not movable:
            break
        for i in movable:
            factor[i] *= MARGIN_STEP
        steps.append(', '.join(f'{AXIS_LOOPS[i]} (least PM {worst[AXIS_LOOPS[i]][0]:.1f} '
                               f'deg)' for i in movable))
        kp, kd = list(d.axes_kp), list(d.axes_kd)
        for i in movable:
            w = w0[i] * factor[i]
            kp[i], kd[i] = w * w, 2.0 * zeta[i] * w
        kd[0] = max(kd[0], ROLL_KD_OVER_LP * lp)
        d = dataclasses.replace(d, axes_kp=tuple(kp), axes_kd=tuple(kd))
    names = ('roll', 'pitch', 'yaw')
    lowered = [f'{names[i]} {w0[i] * factor[i]:.3f} rad/s ({factor[i]:.4f} x rule 3\'s)'
               for i in range(3) if factor[i] < 1.0]
    if short:
        why = (f'{len(steps)} steps of {MARGIN_STEP}; still missed at the floor '
               f'{MARGIN_FLOOR}: ' + ', '.join(AXIS_LOOPS[i] for i in short))
    elif lowered:
        why = (f'actuator margins met after {len(steps)} steps of {MARGIN_STEP}: '
               + ', '.join(lowered))
    else:
        why = 'actuator margins met at rules 1-3 (nothing lowered)'
    why_all = dict(d.why)
    why_all['margins'] = why
    return dataclasses.replace(d, why=why_all), steps


def _pair_forms(kp: float, kd: float) -> dict:
    """The three stored forms of s^2 + kd s + kp (gains, poles, damping), kept equal."""
    return {'kp': round(kp, 6), 'kd': round(kd, 6),
            'poles': [round(-kd / 2.0, 6), round(math.sqrt(max(kp - kd * kd / 4.0, 0.0)), 9)],
            'zeta': round(kd / (2.0 * math.sqrt(kp)), 9), 'omega_n': round(math.sqrt(kp), 9)}


def preset_text(d: Design, base: dict, vehicle_file: str, inversion: str) -> str:
    """The preset file: the base preset's values with the designed ones, and a header that
    says where each came from."""
    import yaml
    slow = base['heli_slow_ctrl']['ros__parameters']
    fast = base['heli_fast_ctrl']['ros__parameters']
    slow['gains'] = {'mode': 'gains', **_pair_forms(d.slow_kp, d.slow_kd)}
    slow['integral']['ki'] = round(d.slow_ki, 6)
    slow['priority'].update({'enabled': True,
                             'feedback_vertical_mps2': round(d.feedback_vertical_mps2, 3),
                             'feedback_total_mps2': round(d.feedback_total_mps2, 3),
                             'total_mps2': round(d.total_mps2, 3),
                             'longitudinal_mps2': round(d.longitudinal_mps2, 3),
                             'lateral_mps2': round(d.lateral_mps2, 3),
                             'braking_mps2': round(d.braking_mps2, 3)})
    slow['inversion'] = inversion
    slow['indi'] = {'effectiveness_scale': round(d.collective_scale, 3),
                    'collective_lead_ratio': round(d.collective_lead[0], 4),
                    'collective_lead_time_s': round(d.collective_lead[1], 5)}
    fast['gains'] = {'mode': 'gains', **_pair_forms(d.fast_kp, d.fast_kd)}
    fast['axes'] = {'enabled': True, 'kp': [round(v, 4) for v in d.axes_kp],
                    'kd': [round(v, 4) for v in d.axes_kd]}
    fast['inversion'] = inversion
    fast['indi'] = {'cyclic_lag_s': round(d.cyclic_lag_s, 4),
                    'effectiveness_scale': [round(v, 3) for v in d.effectiveness_scale],
                    'adaptation_gain': ADAPTATION_GAIN if inversion == 'indi' else 0.0,
                    'pedal_lead_ratio': round(d.pedal_lead[0], 4),
                    'pedal_lead_time_s': round(d.pedal_lead[1], 5)}
    flag = ' --inversion indi' if inversion == 'indi' else ''
    head = [f'# Designed by `heli design {vehicle_file}{flag}` (heli_analysis.gain_design): every',
            '# number below from the vehicle file by the rules of that module.']
    head += [f'#   {k}: {v}' for k, v in d.why.items()]
    return '\n'.join(head) + '\n' + yaml.safe_dump(base, sort_keys=False)


def check(preset_file: str, vehicle_file: str) -> list[tuple[str, str, bool]]:
    """The designed preset checked (rows of what, the number, met): the full loop's least
    damping at hover, 60, 100, 150 kt on the mapping (the default design's goal: zeta >=
    0.5, real parts < -0.3 1/s; the model-based loop, which the incremental one equals on
    the exact model), the
    actuator margins on the rotor plant (6 dB / 45 deg; the speeds the rotor model trims
    at), and the slalom and aggressive reposition on the rotor plant with estimated
    sensing (verdict ok, slalom position <= 1 m, roll <= 5 deg, reposition overshoot
    <= 10 %)."""
    from heli_common.state import N
    from heli_common.units import KT_TO_MPS

    from . import linear
    from .design import step_metrics
    from .margins import MARGIN_SPEEDS_KT, REQUIRED_GM_DB, REQUIRED_PM_DEG, margins_at
    from .runs import run_batch
    from .settings import load_settings
    rows = []
    s = load_settings('slalom', preset_file, vehicle_file, sensing='estimated')
    # the full loop on the exact mapping: the incremental laws equal the model-based ones
    # there (heli_common.indi), so the model-based loop stands for both
    sg = dataclasses.replace(s.slow_gains, incremental=False)
    fg = dataclasses.replace(s.fast_gains, incremental=False)
    for kt in MARGIN_SPEEDS_KT:
        op = linear.operating_point(s.mapping, kt * KT_TO_MPS)
        ev = np.linalg.eigvals(linear.full_loop(op, sg, fg, s.mapping, s.mapping))
        z, _ = linear.least_damped(ev)
        rows.append((f'full loop at {kt:g} kt (mapping): least damping, max real part',
                     f'{z:.3f}, {ev.real.max():+.3f} 1/s', z >= 0.5 and ev.real.max() < -0.3))
        try:
            mg = margins_at(s, kt, 'rotor', multiloop=False)
        except RuntimeError as exc:
            rows.append((f'margins at {kt:g} kt (rotor plant)', f'no trim: {exc}', False))
            continue
        worst_gm = min(m['gm_db'] for m in mg['loops'].values())
        worst_pm = min(m['pm_deg'] for m in mg['loops'].values())
        rows.append((f'margins at {kt:g} kt (rotor plant): smallest GM, PM',
                     f'{worst_gm:.1f} dB, {worst_pm:.1f} deg', mg['stable'] and
                     worst_gm >= REQUIRED_GM_DB and worst_pm >= REQUIRED_PM_DEG))
    _, m = run_batch(s)
    rows.append(('slalom (rotor plant, estimated sensing): position, roll error, verdict',
                 f'{m["pos_err_max_m"]:.3f} m, {m["roll_err_max_deg"]:.2f} deg, {m["status"]}',
                 m['status'] == 'ok' and m['pos_err_max_m'] <= 1.0
                 and m['roll_err_max_deg'] <= 5.0))
    a = load_settings('hover_reposition_aggressive', preset_file, vehicle_file,
                      sensing='estimated')
    r, ma = run_batch(a)
    move = a.scenario.manoeuvre
    sm = step_metrics(r.t, r.x[:, N], 0.0, move.move_N[0], move.start_s)
    rows.append(('aggressive reposition: overshoot, settling (5 %), verdict',
                 f'{sm["overshoot_pct"]:.1f} %, {sm["settle_5pct_s"]:.2f} s, {ma["status"]}',
                 sm['overshoot_pct'] <= 10.0 and ma['status'] == 'ok'))
    return rows

"""Every flight's verdict: ``ok``, ``degraded``, ``landed``, ``lost_control``,
``ground_contact`` or ``diverged``, with the time and the reason, from the flight's own
histories (the batch simulator's and the graph's alike:
:func:`heli_analysis.metrics.compute_metrics` calls :func:`assess`).

The bounds are written once, as data (``LOSS_OF_CONTROL``, ``DEGRADED``), and drive both
the verdict and the report's table. Loss of control is judged against what the user
asked for (the commanded path), never against the controller's own internal command:

- attitude: bank beyond 90 deg (knife edge, inverted) or pitch beyond 80 deg (the
  shipped aggressive reposition pitches to 57 deg and recovers);
- body rate beyond 200 deg/s (about twice the roll rate of an aggressive BO-105 manoeuvre);
- position error beyond 50 m, or speed error beyond 20 m/s (39 kt), after the settling
  time: an order of magnitude beyond the adequate bounds of any ADS-33E task element;
- the ground: the skids (the TMAN plant: the centre of gravity) at or below the
  scenario's ground level (the flight ends there: ``ground_contact``; the metrics stop
  there too, whatever the verdict, :func:`ground_contact_time`);
- a non-finite state (``diverged``, from the simulator).

``landed``: the flight ended at the ground, on a landing the path asked for (at the
touchdown it is a vertical descent, ``LANDING_ASKED``, as the planner's land command
flies) and gently (``LANDING``: sink rate, drift, bank and pitch at the touchdown). No
gear is modelled: what the touchdown would lead to is not flown. A touchdown the path
did not ask for, or beyond those bounds (a hard landing), is ``ground_contact``.

``degraded``: flown without a loss of control, but with the controls saturated more
than 10 % of the run, or a position error beyond 5 m after the settling time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heli_common.state import ATT, POS, RATES, VEL

STATUSES = ('ok', 'degraded', 'landed', 'lost_control', 'ground_contact', 'diverged')
#: Statuses a flight may end with and still exit 0 (`heli sim`, `heli fly`).
ACCEPTED = ('ok', 'degraded', 'landed')
#: Exit status of `heli sim` / `heli fly` per verdict (2 stays the configuration error).
EXIT_CODES = {'ok': 0, 'degraded': 0, 'landed': 0, 'lost_control': 3, 'ground_contact': 4,
              'diverged': 1}


@dataclass(frozen=True)
class Bound:
    """One limit: ``name``, what it measures (``quantity``), the ``limit`` [SI, unit in
    ``unit``], from the settling time on (``after_settle``) or from the start."""

    name: str
    quantity: str
    limit: float
    unit: str
    after_settle: bool


LOSS_OF_CONTROL = (
    Bound('bank', '|roll|', math.radians(90.0), 'rad', False),
    Bound('pitch', '|pitch|', math.radians(80.0), 'rad', False),
    Bound('body rate', '|(p, q, r)|', math.radians(200.0), 'rad/s', False),
    Bound('position error', '|p - p_c|', 50.0, 'm', True),
    Bound('speed error', '| |v| - |v_c| |', 20.0, 'm/s', True),
)
DEGRADED = (
    Bound('saturation', 'fraction of plant steps with a control clipped', 0.10, '-', False),
    Bound('position error', '|p - p_c|', 5.0, 'm', True),
)
#: A touchdown is a landing (``landed``) within these, at the touchdown: the sink rate
#: twice the planner's landing.sink_mps (a skid gear's limit sink speed is several times
#: it), the drift a walking pace's fraction (no sliding is modelled), the attitudes those
#: of a level spot.
LANDING = (
    Bound('sink rate', 'down speed', 1.0, 'm/s', False),
    Bound('drift', 'horizontal ground speed', 0.5, 'm/s', False),
    Bound('bank', '|roll|', math.radians(10.0), 'rad', False),
    Bound('pitch', '|pitch|', math.radians(10.0), 'rad', False),
)
#: The path asks for a landing when, at the touchdown, it descends (any down speed: the
#: planner's landing.sink_mps may be small), nearly vertically (horizontal speed at most
#: the first [m/s]), with the centre of gravity commanded at most the second above its
#: touchdown height [m]. From the path alone, so that the batch simulator, the graph
#: and a bag's report judge alike (a scenario path that descends so is refused at the
#: start unless it is a land command's: heli_analysis.runs.check_path).
LANDING_ASKED = (0.5, 2.0)


@dataclass(frozen=True)
class Verdict:
    """status (STATUSES); time_s: when it was decided [s] (None for ok); reason: text."""

    status: str
    time_s: float | None
    reason: str

    def as_metrics(self) -> dict:
        return {'status': self.status, 'status_time_s': self.time_s,
                'status_reason': self.reason}


def note_state_gaps(metrics: dict, gaps: int, max_gap_s: float) -> dict:
    """A real-time flight's state gaps (the plant fell behind the wall clock and skipped
    ahead, the state held over each gap, or states were lost) into its metrics
    (``state_gaps``, ``max_state_gap_s`` [s]); with any, the verdict's reason says so: the
    flight's errors are then partly the host's, not the controllers'. Returns metrics."""
    metrics['state_gaps'], metrics['max_state_gap_s'] = int(gaps), float(max_gap_s)
    if gaps:
        metrics['status_reason'] = (f"{metrics['status_reason']} (real time: {gaps} state "
                                    f'gaps, up to {max_gap_s:.3f} s: the plant fell behind '
                                    'the wall clock, so the errors are partly the host\'s)')
    return metrics


def _first(mask: np.ndarray) -> int | None:
    idx = np.flatnonzero(mask)
    return int(idx[0]) if idx.size else None


def ground_contact_time(t: np.ndarray, x: np.ndarray, ground_alt_m: float | None,
                        ground_clearance_m: float = 0.0, ended: str | None = None,
                        ended_at_s: float | None = None) -> float | None:
    """When the flight touched the ground [s] (None: never): the first sample with the
    skids, ground_clearance_m cos(phi) cos(theta) below the cg, at or below ground_alt_m
    [m, up], or ended_at_s when the simulator ended the flight there (ended
    'ground_contact')."""
    times = []
    if ground_alt_m is not None:
        att = x[:, ATT]
        clearance = ground_clearance_m * np.cos(att[:, 0]) * np.cos(att[:, 1])
        k = _first(-x[:, POS][:, 2] - clearance <= ground_alt_m)
        if k is not None:
            times.append(float(t[k]))
    if ended == 'ground_contact':
        times.append(float(ended_at_s))
    return min(times) if times else None


def assess(t: np.ndarray, x: np.ndarray, p_c: np.ndarray, v_c: np.ndarray,
           saturated: np.ndarray, settle_time_s: float, ground_alt_m: float | None = 0.0,
           ended: str | None = None, ended_at_s: float | None = None,
           ground_clearance_m: float = 0.0) -> Verdict:
    """The verdict of a flight.

    t (n,) [s]; x (n, >= 12) states [SI; NED/FRD]; p_c, v_c (n, 3) the commanded path at
    t [m, m/s; NED]; saturated (n, 4) bool; settle_time_s [s]; ground_alt_m: the ground
    level, altitude up [m] (None: no ground), touched when the cg is within
    ground_clearance_m cos(phi) cos(theta) of it (the skids); ended: 'diverged' or
    'ground_contact' when the simulator ended the flight early, at ended_at_s [s].
    """
    if ended == 'diverged':
        return Verdict('diverged', ended_at_s, 'the state went non-finite')
    att, rates = x[:, ATT], x[:, RATES]
    settled = t >= settle_time_s
    pos_err = np.linalg.norm(x[:, POS] - p_c, axis=1)
    spd_err = np.abs(np.linalg.norm(x[:, VEL], axis=1) - np.linalg.norm(v_c, axis=1))
    quantities = {'bank': np.abs(att[:, 0]), 'pitch': np.abs(att[:, 1]),
                  'body rate': np.linalg.norm(rates, axis=1),
                  'position error': pos_err, 'speed error': spd_err}
    events = []
    for b in LOSS_OF_CONTROL:
        q = quantities[b.name]
        k = _first((q > b.limit) & (settled if b.after_settle else True))
        if k is not None:
            shown = math.degrees(q[k]) if b.unit.startswith('rad') else q[k]
            lim = math.degrees(b.limit) if b.unit.startswith('rad') else b.limit
            unit = b.unit.replace('rad', 'deg')
            events.append((t[k], 'lost_control', f'{b.name} {shown:.4g} {unit} beyond '
                           f'{lim:.3g} {unit} at t = {t[k]:.3f} s'))
    t_ground = ground_contact_time(t, x, ground_alt_m, ground_clearance_m, ended, ended_at_s)
    if t_ground is not None:
        events.append((t_ground, *_touchdown(t, x, p_c, v_c, t_ground, ground_alt_m,
                                             ground_clearance_m)))
    if events:
        t_ev, status, reason = min(events, key=lambda e: e[0])
        return Verdict(status, float(t_ev), reason)
    sat = float(np.mean(np.any(saturated, axis=1))) if len(saturated) else 0.0
    reasons = []
    if sat > DEGRADED[0].limit:
        reasons.append(f'controls saturated {100 * sat:.1f} % of the run (above '
                       f'{100 * DEGRADED[0].limit:.0f} %)')
    k = _first((pos_err > DEGRADED[1].limit) & settled)
    if k is not None:
        reasons.append(f'position error {pos_err[k]:.4g} m beyond {DEGRADED[1].limit:g} m at '
                       f't = {t[k]:.3f} s')
    if reasons:
        return Verdict('degraded', None if k is None else float(t[k]), '; '.join(reasons))
    return Verdict('ok', None, 'within every bound')


def _touchdown(t, x, p_c, v_c, t_ground: float, ground_alt_m: float,
               ground_clearance_m: float) -> tuple[str, str]:
    """(status, reason) of a touchdown at t_ground [s]: 'landed' on an asked-for, gentle
    landing (LANDING_ASKED, LANDING), else 'ground_contact'."""
    where = f'at the ground ({ground_alt_m:g} m) at t = {t_ground:.3f} s'
    k = min(int(np.searchsorted(t, t_ground - 1e-9)), len(t) - 1)
    horiz, above = LANDING_ASKED
    asked = (v_c[k, 2] > 0.0 and math.hypot(v_c[k, 0], v_c[k, 1]) <= horiz
             and -p_c[k, 2] <= ground_alt_m + ground_clearance_m + above)
    if not asked:
        return 'ground_contact', where + ' (no landing was asked for)'
    values = {'sink rate': x[k, VEL][2], 'drift': math.hypot(*x[k, VEL][:2]),
              'bank': abs(x[k, ATT][0]), 'pitch': abs(x[k, ATT][1])}
    shown = []
    for b in LANDING:
        v = values[b.name]
        conv = math.degrees if b.unit == 'rad' else float
        unit = 'deg' if b.unit == 'rad' else b.unit
        shown.append(f'{b.name} {conv(v):.3g} {unit}')
        if v > b.limit:
            return 'ground_contact', (f'a hard landing {where}: {b.name} {conv(v):.3g} {unit} '
                                      f'beyond {conv(b.limit):g} {unit}')
    return 'landed', f'landed {where}: ' + ', '.join(shown)


def bounds_table() -> str:
    """The bounds as a markdown table (README and reports)."""
    rows = ['| verdict | bound | quantity | limit | from |', '|---|---|---|---|---|']
    for status, bounds in (('lost_control', LOSS_OF_CONTROL), ('degraded', DEGRADED),
                           ('landed', LANDING)):
        for b in bounds:
            lim = (f'{math.degrees(b.limit):g} {b.unit.replace("rad", "deg")}'
                   if b.unit.startswith('rad') else f'{b.limit:g} {b.unit}')
            when = ('the touchdown (at most)' if status == 'landed' else
                    'the settling time' if b.after_settle else 'the start')
            rows.append(f'| {status} | {b.name} | {b.quantity} | {lim} | {when} |')
    return '\n'.join(rows) + '\n'


# ------------------------------------------------------------------ ADS-33E task elements
@dataclass(frozen=True)
class MteBound:
    """One performance standard of an ADS-33E mission task element: ``name``, the
    ``quantity`` measured, its ``desired`` and ``adequate`` limits [SI, ``unit``], and
    whether the limit is an upper bound (``upper``) or a lower one."""

    name: str
    quantity: str
    desired: float
    adequate: float
    unit: str
    upper: bool = True


FT = 0.3048
KT = 1852.0 / 3600.0
#: The performance standards, from the settling time on, per task element (scenario key
#: ``mte``). ADS-33E-PRF (2000), Scout/Attack, good visual environment, AS RECALLED (not
#: re-read from the document for this table: check before relying on a digit): hover
#: 3.11.1 (the stabilised-hover part; the deceleration into it is not flown here),
#: hover turn 3.11.2, pirouette 3.11.3, vertical manoeuvre (bob-up and down) 3.11.4,
#: sidestep 3.11.6, acceleration-deceleration 3.11.7, slalom 3.11.9 (the gates' lateral
#: standard needs the course geometry and is not checked). 'quickstop' is not an ADS-33E
#: element by that name: forward flight decelerated to a hover on a hold, graded with
#: the acceleration-deceleration's track, height and heading standards. The errors are
#: against the commanded path (its heading frame for longitudinal and lateral); 'final
#: heading' is over the last 2 s against the path's last heading; 'time to complete'
#: from the settling time (the manoeuvre's start) until the heading stays within the
#: final heading's desired band. Turn to target and landing are recalled least surely
#: (check every digit): turn to target as a hover turn of 180 deg onto a point (the
#: planner's look_at), the final heading on the point within 2 / 4 deg; landing (3.11.x,
#: 'Landing'): the touchdown within 1 / 3 ft of the point along and across the heading,
#: the heading within 5 / 10 deg, the landing done within 10 / 15 s of the skids
#: passing 10 ft; the sink rate at the touchdown is ours (ADS-33E asks for 'a gentle
#: landing'), 2 ft/s desired and the verdict's landed bound adequate, and a flight that
#: ends with the skids more than 0.1 m up did not touch down (inadequate).
MTE_STANDARDS = {
    'hover': (MteBound('horizontal position', 'max(|longitudinal|, |lateral|) error in the '
                       'heading frame', 3 * FT, 6 * FT, 'm'),
              MteBound('altitude', '|altitude error|', 2 * FT, 4 * FT, 'm'),
              MteBound('heading', '|heading error|', math.radians(5.0), math.radians(10.0),
                       'rad')),
    'hover_turn': (MteBound('horizontal position', 'max(|longitudinal|, |lateral|) error',
                            3 * FT, 6 * FT, 'm'),
                   MteBound('altitude', '|altitude error|', 3 * FT, 6 * FT, 'm'),
                   MteBound('final heading', '|heading - final heading|, last 2 s',
                            math.radians(3.0), math.radians(6.0), 'rad'),
                   MteBound('time to complete', 'until the heading stays in the final band',
                            10.0, 15.0, 's')),
    'pirouette': (MteBound('horizontal position', 'max(|longitudinal|, |lateral|) error',
                           10 * FT, 15 * FT, 'm'),
                  MteBound('altitude', '|altitude error|', 3 * FT, 10 * FT, 'm'),
                  MteBound('heading', '|heading error| (the nose on the centre)',
                           math.radians(10.0), math.radians(15.0), 'rad')),
    'vertical': (MteBound('horizontal position', 'max(|longitudinal|, |lateral|) error',
                          3 * FT, 6 * FT, 'm'),
                 MteBound('altitude', '|altitude error|', 2 * FT, 4 * FT, 'm'),
                 MteBound('heading', '|heading error|', math.radians(5.0), math.radians(10.0),
                          'rad')),
    'sidestep': (MteBound('longitudinal position', '|longitudinal error|', 10 * FT, 20 * FT,
                          'm'),
                 MteBound('altitude', '|altitude error|', 10 * FT, 15 * FT, 'm'),
                 MteBound('heading', '|heading error|', math.radians(10.0), math.radians(15.0),
                          'rad'),
                 MteBound('peak speed', 'largest ground speed', 45 * KT, 35 * KT, 'm/s',
                          upper=False)),
    'accel_decel': (MteBound('lateral position', '|lateral error|', 10 * FT, 20 * FT, 'm'),
                    MteBound('altitude', '|altitude error|', 10 * FT, 20 * FT, 'm'),
                    MteBound('heading', '|heading error|', math.radians(10.0),
                             math.radians(20.0), 'rad'),
                    MteBound('peak speed', 'largest ground speed', 50 * KT, 40 * KT, 'm/s',
                             upper=False)),
    'quickstop': (MteBound('lateral position', '|lateral error|', 10 * FT, 20 * FT, 'm'),
                  MteBound('altitude', '|altitude error|', 10 * FT, 20 * FT, 'm'),
                  MteBound('heading', '|heading error|', math.radians(10.0), math.radians(20.0),
                           'rad')),
    'slalom': (MteBound('airspeed', 'airspeed', 60 * KT, 40 * KT, 'm/s', upper=False),
               MteBound('altitude', 'altitude above the ground', 100 * FT, 100 * FT, 'm')),
    'turn_to_target': (MteBound('horizontal position', 'max(|longitudinal|, |lateral|) error',
                                3 * FT, 6 * FT, 'm'),
                       MteBound('altitude', '|altitude error|', 3 * FT, 6 * FT, 'm'),
                       MteBound('final heading', '|heading - final heading|, last 2 s',
                                math.radians(2.0), math.radians(4.0), 'rad'),
                       MteBound('time to complete', 'until the heading stays in the final '
                                'band', 10.0, 15.0, 's')),
    'landing': (MteBound('touchdown height', "the skids' height at the end", 0.1, 0.1, 'm'),
                MteBound('touchdown position', 'max(|longitudinal|, |lateral|) error at the '
                         'touchdown', 1 * FT, 3 * FT, 'm'),
                MteBound('touchdown heading', '|heading error| at the touchdown',
                         math.radians(5.0), math.radians(10.0), 'rad'),
                MteBound('time below 10 ft', 'from the skids passing 10 ft to the touchdown',
                         10.0, 15.0, 's'),
                MteBound('sink rate', 'down speed at the touchdown', 2 * FT, 1.0, 'm/s up')),
}
MTE_GRADES = ('desired', 'adequate', 'inadequate')
#: How each unit of MTE_STANDARDS is shown: ADS-33E's units ('m/s up' a vertical speed).
_SHOWN = {'rad': ('deg', math.degrees), 'm/s': ('kt', lambda q: q / KT),
          'm/s up': ('ft/s', lambda q: q / FT), 'm': ('ft', lambda q: q / FT),
          's': ('s', lambda q: q)}


def mte_performance(kind: str, t: np.ndarray, x: np.ndarray, p_c: np.ndarray,
                    psi_c: np.ndarray, settle_time_s: float, ground_alt_m: float = 0.0,
                    wind_N=(0.0, 0.0, 0.0), ground_clearance_m: float = 0.0) -> dict:
    """The ADS-33E grade of a flown task element ``kind`` (MTE_STANDARDS): t (n,) [s]; x
    (n, >= 12) [SI; NED/FRD] (up to the touchdown, a landing's last sample); p_c (n, 3)
    the commanded path [m; NED]; psi_c (n,) its heading [rad]; settle_time_s [s];
    ground_alt_m [m, up]; wind_N the steady wind [m/s; NED] (airspeed = |v - wind|);
    ground_clearance_m: the skids below the cg [m]. Returns {'mte', 'mte_performance' (MTE_GRADES),
    'mte_detail': each bound's measured worst value against its limits}."""
    if kind not in MTE_STANDARDS:
        raise ValueError(f'unknown task element {kind!r} (known: {sorted(MTE_STANDARDS)})')
    k = t >= settle_time_s
    x, p_c, psi_c = x[k], p_c[k], psi_c[k]
    err = x[:, POS] - p_c
    c, s = np.cos(psi_c), np.sin(psi_c)
    lon, lat = c * err[:, 0] + s * err[:, 1], -s * err[:, 0] + c * err[:, 1]
    def wrapped(d):
        return np.abs(np.pi - np.mod(np.pi - d, 2.0 * np.pi))
    heading_err = wrapped(x[:, ATT][:, 2] - psi_c)
    to_final = wrapped(x[:, ATT][:, 2] - psi_c[-1])
    tk = t[k]
    values = {'horizontal position': float(np.max(np.maximum(np.abs(lon), np.abs(lat)))),
              'longitudinal position': float(np.max(np.abs(lon))),
              'lateral position': float(np.max(np.abs(lat))),
              'altitude': float(np.max(np.abs(err[:, 2]))),
              'heading': float(np.max(heading_err)),
              'final heading': float(np.max(to_final[tk >= tk[-1] - 2.0])),
              'airspeed': float(np.min(np.linalg.norm(x[:, VEL] - np.asarray(wind_N), axis=1))),
              'peak speed': float(np.max(np.linalg.norm(x[:, VEL], axis=1)))}
    band = {b.name: b.desired for b in MTE_STANDARDS[kind]}.get('final heading')
    if band is not None:  # until the heading stays within the final band
        out = np.flatnonzero(to_final > band)
        values['time to complete'] = (float(tk[out[-1] + 1] - settle_time_s)
                                      if len(out) and out[-1] + 1 < len(tk) else
                                      math.inf if len(out) else 0.0)
    if kind == 'slalom':
        values['altitude'] = float(np.max(-x[:, POS][:, 2] - ground_alt_m))
    if kind == 'landing':
        att = x[:, ATT]
        skids = (-x[:, POS][:, 2] - ground_clearance_m * np.cos(att[:, 0]) * np.cos(att[:, 1])
                 - ground_alt_m)
        high = np.flatnonzero(skids > 10 * FT)
        values.update({'touchdown height': float(skids[-1]),
                       'touchdown position': float(max(abs(lon[-1]), abs(lat[-1]))),
                       'touchdown heading': float(heading_err[-1]),
                       'time below 10 ft': float(tk[-1] - tk[high[-1]]) if len(high)
                       else math.inf,
                       'sink rate': float(x[-1, VEL][2])})
    grade, detail = 0, []
    for b in MTE_STANDARDS[kind]:
        v = values[b.name]
        ok_d = v <= b.desired if b.upper else v >= b.desired
        ok_a = v <= b.adequate if b.upper else v >= b.adequate
        g = 0 if ok_d else 1 if ok_a else 2
        grade = max(grade, g)
        unit, conv = _SHOWN[b.unit]
        detail.append(f'{b.name} {conv(v):.4g} {unit} ({MTE_GRADES[g]}; '
                      f'{"<=" if b.upper else ">="} {conv(b.desired):g} / '
                      f'{conv(b.adequate):g} {unit})')
    return {'mte': kind, 'mte_performance': MTE_GRADES[grade], 'mte_detail': '; '.join(detail)}

"""Verdicts of constructed flights: each loss of control, the ground, divergence,
degradation, and a clean flight."""
import math

import numpy as np
import pytest

from heli_analysis.verdict import (
    ACCEPTED,
    DEGRADED,
    EXIT_CODES,
    LOSS_OF_CONTROL,
    STATUSES,
    assess,
    bounds_table,
    note_state_gaps,
)
from heli_common.state import PHI, STATE_SIZE, THETA, VN, Q

N = 1001
T = np.linspace(0.0, 10.0, N)


def _flight():
    """Hover at 30 m on the commanded point: x, p_c, v_c, saturated."""
    x = np.zeros((N, STATE_SIZE))
    x[:, 2] = -30.0
    p_c = x[:, 0:3].copy()
    return x, p_c, np.zeros((N, 3)), np.zeros((N, 4), dtype=bool)


def test_a_clean_flight_is_ok():
    v = assess(T, *_flight(), settle_time_s=1.0)
    assert (v.status, v.time_s) == ('ok', None)


@pytest.mark.parametrize('edit, at, what', [
    (lambda x, p, v: x.__setitem__((slice(500, None), PHI), math.radians(95.0)), 5.0, 'bank'),
    (lambda x, p, v: x.__setitem__((slice(300, None), THETA), -math.radians(85.0)), 3.0,
     'pitch'),
    (lambda x, p, v: x.__setitem__((slice(700, None), Q), math.radians(250.0)), 7.0,
     'body rate'),
    (lambda x, p, v: x.__setitem__((slice(400, None), 0), 60.0), 4.0, 'position error'),
    (lambda x, p, v: x.__setitem__((slice(600, None), VN), 25.0), 6.0, 'speed error'),
])
def test_each_loss_of_control_is_named_with_its_time(edit, at, what):
    x, p_c, v_c, sat = _flight()
    edit(x, p_c, v_c)
    v = assess(T, x, p_c, v_c, sat, settle_time_s=1.0)
    assert v.status == 'lost_control' and v.time_s == pytest.approx(at) and what in v.reason


def test_the_earliest_event_decides_and_errors_before_settling_do_not_count():
    x, p_c, v_c, sat = _flight()
    x[:50, 0] = 100.0            # before the settling time: not a loss of control
    x[800:, PHI] = math.radians(120.0)
    x[850:, 2] = 1.0             # then below the ground
    v = assess(T, x, p_c, v_c, sat, settle_time_s=1.0)
    assert v.status == 'lost_control' and v.time_s == pytest.approx(8.0)


def test_ground_contact_and_divergence():
    x, p_c, v_c, sat = _flight()
    x[900:, 2] = 0.0
    v = assess(T, x, p_c, v_c, sat, settle_time_s=1.0)
    assert v.status == 'ground_contact' and v.time_s == pytest.approx(9.0)
    assert assess(T, x, p_c, v_c, sat, 1.0, ground_alt_m=None).status == 'degraded'  # 30 m off
    v = assess(T, *_flight(), settle_time_s=1.0, ended='diverged', ended_at_s=3.2)
    assert (v.status, v.time_s) == ('diverged', 3.2)


def test_degraded_by_saturation_or_a_large_error():
    x, p_c, v_c, sat = _flight()
    sat[:150, 1] = True
    v = assess(T, x, p_c, v_c, sat, settle_time_s=1.0)
    assert v.status == 'degraded' and 'saturated 15.0 %' in v.reason
    x, p_c, v_c, sat = _flight()
    x[500:, 1] = 6.0
    v = assess(T, x, p_c, v_c, sat, settle_time_s=1.0)
    assert v.status == 'degraded' and v.time_s == pytest.approx(5.0)


def test_bounds_are_data_and_the_exit_codes_cover_every_status():
    assert set(EXIT_CODES) == set(STATUSES) and set(ACCEPTED) <= set(STATUSES)
    assert all(EXIT_CODES[s] == 0 for s in ACCEPTED)
    assert all(EXIT_CODES[s] not in (0, 2) for s in STATUSES if s not in ACCEPTED)
    table = bounds_table()
    for b in LOSS_OF_CONTROL + DEGRADED:
        assert f'| {b.name} |' in table


# ------------------------------------------------------------------ ADS-33E grades
def _hover_run(offset_m, alt_m=0.0, heading_deg=0.0, psi_c_deg=30.0):
    """A constructed hover history: the aircraft steady at offset_m along the commanded
    heading's lateral axis, alt_m above the point, heading_deg off the commanded heading."""
    from heli_common.state import PSI, D, E, N
    t = np.arange(0.0, 20.0, 0.1)
    psi_c = np.full(t.size, np.radians(psi_c_deg))
    p_c = np.tile([10.0, -5.0, -30.0], (t.size, 1))
    x = np.zeros((t.size, 12))
    x[:, N] = p_c[:, 0] - np.sin(psi_c) * offset_m
    x[:, E] = p_c[:, 1] + np.cos(psi_c) * offset_m
    x[:, D] = p_c[:, 2] - alt_m
    x[:, PSI] = psi_c + np.radians(heading_deg)
    return t, x, p_c, psi_c


@pytest.mark.parametrize('offset_ft, alt_ft, heading_deg, grade', [
    (2.9, 1.9, 4.9, 'desired'),
    (3.1, 0.0, 0.0, 'adequate'),
    (0.0, 3.9, 0.0, 'adequate'),
    (0.0, 0.0, 9.0, 'adequate'),
    (6.1, 0.0, 0.0, 'inadequate'),
    (0.0, -4.1, 0.0, 'inadequate'),
    (0.0, 0.0, -10.5, 'inadequate'),
])
def test_ads33e_hover_grades(offset_ft, alt_ft, heading_deg, grade):
    """Hover: +/-3 ft (6) horizontal, +/-2 ft (4) altitude, +/-5 deg (10) heading; the
    position in the commanded heading's frame."""
    from heli_analysis.verdict import mte_performance
    t, x, p_c, psi_c = _hover_run(offset_ft * 0.3048, alt_ft * 0.3048, heading_deg)
    m = mte_performance('hover', t, x, p_c, psi_c, 5.0)
    assert m['mte'] == 'hover' and m['mte_performance'] == grade, m['mte_detail']


@pytest.mark.parametrize('speed_kt, alt_ft, grade', [
    (61.0, 95.0, 'desired'), (59.0, 95.0, 'adequate'), (39.0, 95.0, 'inadequate'),
    (61.0, 101.0, 'inadequate')])
def test_ads33e_slalom_grades(speed_kt, alt_ft, grade):
    """Slalom: airspeed at least 60 kt (40), below 100 ft above the ground; airspeed against
    the steady wind."""
    from heli_analysis.verdict import mte_performance
    from heli_common.state import VN, D
    t = np.arange(0.0, 20.0, 0.1)
    x = np.zeros((t.size, 12))
    wind = (-3.0, 0.0, 0.0)
    x[:, VN] = speed_kt * 1852.0 / 3600.0 + wind[0]
    x[:, D] = -(alt_ft * 0.3048 + 2.0)
    p_c, psi_c = x[:, 0:3].copy(), np.zeros(t.size)
    m = mte_performance('slalom', t, x, p_c, psi_c, 5.0, ground_alt_m=2.0, wind_N=wind)
    assert m['mte_performance'] == grade, m['mte_detail']


def test_mte_kinds_are_the_standards():
    from heli_analysis.verdict import MTE_STANDARDS, mte_performance
    from heli_common.scenario import MTE_KINDS
    assert set(MTE_KINDS) == set(MTE_STANDARDS)
    with pytest.raises(ValueError, match='unknown task element'):
        mte_performance('autorotation', np.zeros(1), np.zeros((1, 12)), np.zeros((1, 3)),
                        np.zeros(1), 0.0)


# ------------------------------------------------------------------ landing
def _touchdown_run(sink=0.5, drift=0.0, bank_deg=0.0, asked=True):
    """A constructed descent at `sink` [m/s] from 5 m to the ground at t = 10 s, the path
    a vertical descent ahead of it (asked) or a hover at 5 m (not asked)."""
    from heli_common.state import PHI, VD, VN, D
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    x = np.zeros((t.size, 12))
    x[:, D] = -5.0 + sink * t  # at the ground at t = 10 s (sink 0.5)
    x[:, VD], x[:, VN], x[:, PHI] = sink, drift, math.radians(bank_deg)
    p_c, v_c = np.zeros((t.size, 3)), np.zeros((t.size, 3))
    if asked:
        p_c[:, 2], v_c[:, 2] = x[:, D] + 0.1, sink
    else:
        p_c[:, 2] = -5.0
    return t, x, p_c, v_c


def test_a_gentle_touchdown_on_an_asked_landing_is_landed_and_exits_0():
    t, x, p_c, v_c = _touchdown_run()
    v = assess(t, x, p_c, v_c, np.zeros((t.size, 4), bool), 1.0, 0.0)
    assert v.status == 'landed' and v.time_s == pytest.approx(10.0, abs=0.011), v
    assert 'sink rate 0.5 m/s' in v.reason
    assert EXIT_CODES['landed'] == 0 and 'landed' in ACCEPTED


@pytest.mark.parametrize('edit, why', [({'sink': 1.5}, 'sink rate 1.5'),
                                       ({'drift': 0.8}, 'drift 0.8'),
                                       ({'bank_deg': 15.0}, 'bank 15'),
                                       ({'asked': False}, 'no landing was asked for')])
def test_a_hard_or_unasked_touchdown_is_ground_contact_with_its_reason(edit, why):
    t, x, p_c, v_c = _touchdown_run(**edit)
    v = assess(t, x, p_c, v_c, np.zeros((t.size, 4), bool), 1.0, 0.0)
    assert v.status == 'ground_contact' and why in v.reason, v


def test_the_landing_grade_at_the_touchdown():
    from heli_analysis.verdict import mte_performance
    from heli_common.state import E
    t, x, p_c, _ = _touchdown_run()
    keep = t < 10.0 - 1e-9  # the metrics stop at the touchdown (the sample at it cut)
    t, x, p_c = t[keep], x[keep], p_c[keep]
    x[:, E] = 0.2  # 0.66 ft across the heading (north): desired
    m = mte_performance('landing', t, x, p_c, np.zeros(t.size), 1.0)
    assert m['mte_performance'] == 'desired', m
    assert 'touchdown position 0.6562 ft (desired' in m['mte_detail']
    assert 'sink rate 1.64 ft/s (desired' in m['mte_detail']
    # below 10 ft (3.048 m) from t = (5 - 3.048) / 0.5 = 3.9 s to the touchdown
    assert 'time below 10 ft 6.09 s' in m['mte_detail']
    x[:, E] = 0.6  # 1.97 ft: adequate
    assert mte_performance('landing', t, x, p_c, np.zeros(t.size), 1.0)['mte_performance'] \
        == 'adequate'
    up = x.copy()
    up[:, 2] -= 1.0  # ended a metre up: no touchdown
    assert mte_performance('landing', t, up, p_c, np.zeros(t.size), 1.0)['mte_performance'] \
        == 'inadequate'


def test_a_real_time_flight_with_state_gaps_says_so_in_its_reason():
    """The gaps into the metrics; with any, the reason names their count and the largest
    (the errors are partly the host's); without, the reason is left as it was."""
    m = note_state_gaps({'status': 'degraded', 'status_reason': 'position error 5.5 m'},
                        16, 0.165)
    assert (m['state_gaps'], m['max_state_gap_s']) == (16, 0.165)
    assert m['status_reason'] == ("position error 5.5 m (real time: 16 state gaps, up to "
                                  "0.165 s: the plant fell behind the wall clock, so the "
                                  "errors are partly the host's)")
    clean = note_state_gaps({'status': 'ok', 'status_reason': ''}, 0, 0.0)
    assert clean['status_reason'] == '' and clean['state_gaps'] == 0

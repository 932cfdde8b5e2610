"""The TMAN model expanded about a trim schedule (heli_common.tman, VehicleParams.trim):
trim is an equilibrium, the laws' inversions are exact inverses of it, the literal model
is untouched, the shipped schedule is the rotor model's trim, and bad schedules give one
error naming the file and the key."""
import dataclasses
import math

import numpy as np
import pytest
import yaml

from heli_analysis.trim import trim_rows
from heli_common import tman
from heli_common.config import ConfigError
from heli_common.state import POS, STATE_SIZE
from heli_common.units import KT_TO_MPS
from heli_common.vehicle import TRIM_KEYS, load_vehicle

SPEEDS_KT = (0.0, 5.0, 33.0, 60.0, 95.0, 140.0, 180.0)


@pytest.fixture(scope='module')
def rotor_file(cdir):
    return cdir / 'vehicles' / 'bo105_rotor.yaml'


@pytest.fixture(scope='module')
def trimmed(rotor_file):
    return load_vehicle(rotor_file)


@pytest.mark.parametrize('speed_kt', SPEEDS_KT)
@pytest.mark.parametrize('heading_deg', (0.0, 130.0))
def test_scheduled_trim_is_an_equilibrium(trimmed, speed_kt, heading_deg):
    """At the schedule's trim (breakpoints and between them, and beyond the last, where it
    is held) every derivative but the position's is zero."""
    v = speed_kt * KT_TO_MPS
    x, u = tman.trim_level(trimmed, v, math.radians(heading_deg), (1.0, 2.0, -50.0))
    xdot = np.asarray(tman.derivatives(0.0, x, u, trimmed))
    assert np.max(np.abs(xdot[3:])) < 1e-12
    assert xdot[0] == pytest.approx(v * math.cos(math.radians(heading_deg)), abs=1e-12)


def test_scheduled_trim_reads_the_table(trimmed):
    """Attitude and controls at a breakpoint are the table's."""
    x, u = tman.trim_level(trimmed, 100.0 * KT_TO_MPS)
    row = trimmed.trim.at(100.0 * KT_TO_MPS)
    assert math.degrees(x[7]) == pytest.approx(-2.96, abs=1e-12)
    assert (x[6], x[7]) == (row[1], row[0])
    assert tuple(u) == row[2:]


def test_schedule_needs_the_mass_study_off(trimmed):
    with pytest.raises(ValueError, match='mass_scale'):
        tman.trim_level(dataclasses.replace(trimmed, mass_scale=1.1), 10.0)


@pytest.mark.parametrize('speed_kt', SPEEDS_KT)
def test_inversions_are_exact_inverses_of_the_expanded_model(trimmed, speed_kt):
    """collective_for inverts specific_force's Z, moments_for inverts angular_accel, at
    states away from trim (what the slow and fast laws rely on)."""
    v = speed_kt * KT_TO_MPS
    d = trimmed.derivatives_at(v)
    off = tman.trim_offsets(trimmed, v, d)
    u, vb, w, c = 30.0, -3.0, 2.5, 0.04
    fz = tman.specific_force(trimmed, u, vb, w, c, v, d, off)[2]
    assert tman.collective_for(trimmed, fz, w, v, d, off) == pytest.approx(c, abs=1e-13)
    rates, ctrl = (0.3, -0.2, 0.1), (0.02, -0.03, 0.05)
    for cpl in (None, trimmed.coupling_at(v)):
        acc = tman.angular_accel(d, *rates, u, vb, *ctrl, off, cpl)
        back = tman.moments_for(d, *acc, *rates, u, vb, off, cpl)
        assert back == pytest.approx(ctrl, abs=1e-13)
    lone = tman.angular_accel(d, *rates, u, vb, ctrl[0], 0.0, 0.0, off, trimmed.coupling_at(v))
    base = tman.angular_accel(d, *rates, u, vb, 0.0, 0.0, 0.0, off, trimmed.coupling_at(v))
    assert lone[1] - base[1] == pytest.approx(trimmed.coupling_at(v)[1] * ctrl[0])


def test_literal_model_has_no_offsets_and_its_own_trim(bo105):
    """Without a schedule: no offsets, and the closed-form TMAN trim (theta = atan(Xu V/g),
    zero collective) as before."""
    v = 100.0 * KT_TO_MPS
    d = bo105.derivatives_at(v)
    assert tman.trim_offsets(bo105, v, d) is None
    x, u = tman.trim_level(bo105, v)
    assert math.degrees(x[7]) == pytest.approx(-12.4, abs=0.05)
    assert u[2] == 0.0


def test_literal_is_the_schedule_of_its_own_trim(bo105):
    """The expansion about the literal model's own trim (theta_t = atan(Xu V / g), zero
    roll, lon_t = -Mu u_t / M_delta_e), tabulated every 0.25 kt, is the literal model away
    from trim (to the table's interpolation)."""
    from heli_common.vehicle import TrimSchedule
    speeds = tuple(k * 0.25 * KT_TO_MPS for k in range(801))
    rows = [[], [], [], [], [], []]
    for v in speeds:
        x, u = tman.trim_level(bo105, v)
        for k, val in enumerate((x[7], x[6], *u)):
            rows[k].append(val)
    sched = dataclasses.replace(bo105, trim=TrimSchedule(speeds, tuple(map(tuple, rows)), 'test'))
    rng = np.random.default_rng(3)
    for v in (0.0, 20.0, 51.0, 77.0):
        x, u = tman.trim_level(bo105, v)
        x = x + rng.normal(0.0, 0.05, STATE_SIZE)
        x[POS] = 0.0
        u = u + rng.normal(0.0, 0.02, 4)
        a = tman.derivatives(0.0, x, u, bo105)
        b = tman.derivatives(0.0, x, u, sched)
        assert b == pytest.approx(a, abs=1e-5)  # theta_t interpolated over 0.25 kt


def test_shipped_schedule_is_the_rotor_models_trim(rotor_file, trimmed):
    """bo105_rotor.yaml's trim section is `heli trim` of its own rotor model, rounded to
    0.01 deg (regenerate it with `heli trim vehicles/bo105_rotor.yaml --yaml`)."""
    speeds_kt = [v / KT_TO_MPS for v in trimmed.trim.speeds_mps]
    rows = trim_rows(rotor_file, speeds_kt)
    for k, (key, _) in enumerate(TRIM_KEYS):
        table = np.degrees(trimmed.trim.table[k])
        assert table == pytest.approx([r[key] for r in rows], abs=0.005 + 1e-9), key


def _edited(rotor_file, tmp_path, edit, section='trim'):
    """The rotor file with edit applied to one section of its vehicle, in tmp_path."""
    data = yaml.safe_load(rotor_file.read_text())
    edit(data['heli_plant']['ros__parameters']['vehicle'][section])
    p = tmp_path / 'veh.yaml'
    p.write_text(yaml.safe_dump(data))
    return p


def _one_line_error(p, key):
    with pytest.raises(ConfigError) as err:
        load_vehicle(p)
    msg = str(err.value)
    assert str(p) in msg and key in msg and '\n' not in msg


@pytest.mark.parametrize('edit, key', [
    (lambda t: t['speeds_kt'].__setitem__(0, 5.0), 'trim.speeds_kt'),
    (lambda t: t['speeds_kt'].__setitem__(2, 0.0), 'trim.speeds_kt'),
    (lambda t: t['pitch_deg'].pop(), 'trim.pitch_deg'),
    (lambda t: t['roll_deg'].__setitem__(1, 95.0), 'trim.roll_deg'),
    (lambda t: t['collective_deg'].__setitem__(3, 30.0), 'trim.collective_deg'),
    (lambda t: t.pop('pedal_deg'), 'trim.pedal_deg'),
    (lambda t: t.pop('source'), 'trim.source'),
    (lambda t: t.__setitem__('yaw_deg', [0.0]), 'yaw_deg'),
])
def test_bad_schedules_name_the_file_and_the_key(rotor_file, tmp_path, edit, key):
    _one_line_error(_edited(rotor_file, tmp_path, edit), key)


def test_shipped_coupling_is_the_rotor_models_quasi_static_derivative(rotor_file, trimmed):
    """L_delta_e and M_delta_a of bo105_rotor.yaml are its rotor model's quasi-static
    cross-control derivatives at the schedule speeds, rounded to 0.1."""
    from heli_plant import rotor as rt
    rp = rt.load_rotor_vehicle(rotor_file)[1]
    for i, v in enumerate(trimmed.speeds_mps):
        x, u = rt.trim(rp, v)
        _, b = rt.linearize(rp, x, u, quasi_static=True)
        assert trimmed.coupling[0][i] == pytest.approx(b[3, 1], abs=0.05 + 1e-9)
        assert trimmed.coupling[1][i] == pytest.approx(b[4, 0], abs=0.05 + 1e-9)


def test_literal_trim_with_coupling_nulls_both_cyclic_moments(bo105):
    """Without a schedule but with coupling, the TMAN trim's cyclics solve the 2x2 block:
    still an equilibrium."""
    veh = dataclasses.replace(bo105, coupling=((-50.0, -50.0, -50.0), (15.0, 15.0, 15.0)))
    for kt in (0.0, 60.0, 150.0):
        x, u = tman.trim_level(veh, kt * KT_TO_MPS)
        xdot = np.asarray(tman.derivatives(0.0, x, u, veh))
        assert np.max(np.abs(xdot[3:])) < 1e-12
        assert u[0] != 0.0 or kt == 0.0


@pytest.mark.parametrize('edit, key', [
    (lambda d: d.pop('M_delta_a'), 'derivatives.M_delta_a'),
    (lambda d: d['L_delta_e'].__setitem__('values', [400.0, -64.5, -61.1]),
     'derivatives.L_delta_e'),
    (lambda d: d['M_delta_a'].__setitem__('unit', '1/s'), 'derivatives.M_delta_a.unit'),
])
def test_bad_coupling_names_the_file_and_the_key(rotor_file, tmp_path, edit, key):
    _one_line_error(_edited(rotor_file, tmp_path, edit, 'derivatives'), key)


def test_heli_trim_prints_the_table_and_flags_what_is_beyond_travel(rotor_file, capsys):
    from heli_bringup.cli import main
    assert main(['trim', str(rotor_file), '--speeds-kt', '0', '200']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2].startswith('| 0 | 2.63 | -2.63 |') and out[2].endswith('| yes |')
    assert out[3].endswith('| no: longitudinal_cyclic, collective |')
    assert main(['trim', str(rotor_file), '--speeds-kt', '-1']) == 2
    assert '--speeds-kt must be within 0 to 250 kt' in capsys.readouterr().err


def test_heli_trim_yaml_is_the_shipped_section(rotor_file, capsys, trimmed):
    """`heli trim FILE --yaml` prints a trim section that loads as the file's own."""
    from heli_bringup.cli import main
    assert main(['trim', str(rotor_file), '--yaml']) == 0
    section = yaml.safe_load(capsys.readouterr().out)['trim']
    assert section['speeds_kt'] == pytest.approx(
        [v / KT_TO_MPS for v in trimmed.trim.speeds_mps])
    for k, (key, _) in enumerate(TRIM_KEYS):
        assert section[key] == pytest.approx(np.degrees(trimmed.trim.table[k]), abs=1e-9)

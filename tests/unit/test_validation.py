"""Input validation (issue 16, item 4): YAML as ROS reads it, one-line errors for bad
files, control effectiveness over the whole schedule, loops stable as sampled, bounded
scenarios."""
import math

import numpy as np
import pytest
import yaml

from heli_common import schema
from heli_common.config import MAX_FILE_BYTES, ConfigError, load_yaml
from heli_common.scenario import load_scenario
from heli_common.vehicle import load_vehicle


def _one_line(fn, *args, match=None):
    with pytest.raises(ConfigError) as err:
        fn(*args)
    msg = str(err.value)
    assert '\n' not in msg, msg
    if match is not None:
        assert match in msg, msg
    return msg


def test_exponent_numbers_are_floats_as_in_yaml_1_2(tmp_path):
    p = tmp_path / 'n.yaml'
    p.write_text('a: 1e3\nb: -2.5E-3\nc: .5e1\nd: 10\ne: 1.5\nf: 1e\ng: "1e3"\n')
    assert load_yaml(p) == {'a': 1000.0, 'b': -0.0025, 'c': 5.0, 'd': 10, 'e': 1.5,
                            'f': '1e', 'g': '1e3'}
    assert isinstance(load_yaml(p)['d'], int)


def test_duplicate_keys_are_refused_with_their_lines(tmp_path):
    p = tmp_path / 'd.yaml'
    p.write_text('a:\n  b: 1\n  c: 2\n  b: 3\n')
    msg = _one_line(load_yaml, p, match="key 'b' given twice (first on line 2)")
    assert msg.startswith(f'{p}:4:')


@pytest.mark.parametrize('content, what', [
    ('a: [1, 2\nb: 3\n', "not valid YAML: expected ',' or ']'"),
    ('a: b: c\n', 'not valid YAML: mapping values are not allowed here'),
    ('\ta: 1\n', 'not valid YAML'),
])
def test_syntax_errors_are_one_line_with_line_and_column(tmp_path, content, what):
    p = tmp_path / 's.yaml'
    p.write_text(content)
    msg = _one_line(load_yaml, p, match=what)
    assert msg.startswith(f'{p}:')


def test_bad_files_are_one_line(tmp_path):
    _one_line(load_yaml, tmp_path, match='a directory, not a YAML file')
    bad = tmp_path / 'latin1.yaml'
    bad.write_bytes('name: "Kölner"\n'.encode('latin-1'))
    _one_line(load_yaml, bad, match='not UTF-8 text')
    big = tmp_path / 'big.yaml'
    big.write_text('a: ' + 'x' * MAX_FILE_BYTES + '\n')
    _one_line(load_yaml, big, match='above the')
    _one_line(load_yaml, tmp_path / 'none.yaml', match='file not found')


def _vehicle(cdir, tmp_path, edit, name='bo105_rotor.yaml'):
    data = yaml.safe_load((cdir / 'vehicles' / name).read_text())
    edit(data['heli_plant']['ros__parameters']['vehicle']['derivatives'])
    p = tmp_path / 'v.yaml'
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.parametrize('name', ['Z_delta_c', 'L_delta_a', 'M_delta_e', 'N_delta_r'])
def test_control_power_may_not_change_sign_over_the_schedule(cdir, tmp_path, name):
    """A control derivative whose breakpoints change sign passes through zero between
    them (the fast law divided by it: ZeroDivisionError, or a stall in the graph)."""
    def edit(d):
        d[name]['values'][1] = -d[name]['values'][1]
    _one_line(load_vehicle, _vehicle(cdir, tmp_path, edit, 'bo105.yaml'),
              match=f'derivatives.{name}: control derivative changes sign over the schedule')


def test_coupling_checked_between_the_breakpoints(cdir, tmp_path):
    """A coupling that keeps the cyclic's control power at the breakpoints but loses it in
    between (the determinant is quadratic along a segment) is refused."""
    def edit(d):
        d['L_delta_a']['values'] = [133.0, 133.0, 140.0]
        d['M_delta_e']['values'] = [49.0, 49.0, 52.0]
        d['L_delta_e']['values'] = [300.0, -60.0, -61.1]  # L_de M_da = -18000 at 0 and
        d['M_delta_a']['values'] = [-60.0, 300.0, 19.6]   # 100 kt, +14400 at 50 kt
    msg = _one_line(load_vehicle, _vehicle(cdir, tmp_path, edit),
                    match='derivatives.L_delta_e: at ')
    kt = float(msg.split(' at ')[1].split(' kt')[0])
    assert 0.0 < kt < 100.0  # inside the first segment, not at a breakpoint


def test_sampled_radius_tends_to_the_continuous_poles():
    """At a small period the discrete poles are exp(s T) of s^2 + kd s + kp (+ ki / s),
    to O(T^2) (the feedback is held over the period)."""
    T = 1e-4
    for kp, kd, ki in ((23.66, 7.8, 0.0), (0.84, 1.31, 0.21), (30.0, 11.0, 0.0)):
        coeffs = [1.0, kd, kp, ki] if ki else [1.0, kd, kp]
        s = np.roots(coeffs)
        assert schema.sampled_radius(kp, kd, ki, T) == pytest.approx(
            max(abs(np.exp(s * T))), abs=1e-6)


def test_sampled_radius_boundary_of_a_pure_derivative_loop():
    """kp -> 0: the rate loop is e_dot' = (1 - kd T) e_dot: stable for kd T < 2."""
    assert schema.sampled_radius(1e-9, 1.9, 0.0, 1.0) < 1.0
    assert schema.sampled_radius(1e-9, 2.1, 0.0, 1.0) > 1.0


@pytest.mark.parametrize('node, edits, key', [
    ('heli_fast_ctrl', {'axes.enabled': False, 'gains.kd': 250.0}, 'gains.kd'),
    ('heli_fast_ctrl', {'axes.enabled': False, 'gains.mode': 'damping', 'gains.zeta': 9.0,
                        'gains.omega_n': 20.0}, 'gains.zeta'),
    ('heli_fast_ctrl', {'axes.kd': (11.0, 250.0, 7.8)}, 'axes.kd[1] (pitch)'),
    ('heli_slow_ctrl', {'gains.kd': 60.0}, 'gains.kd'),
])
def test_gains_unstable_once_sampled_are_refused(node, edits, key):
    values = dict(schema.load_node_parameters(node, 'default'))
    values.update(edits)
    _one_line(schema.validate, node, values, 'test', match=f'test: {key}: the loop kp')


def test_the_presets_are_stable_sampled():
    for preset in ('default', 'paper'):
        for node in ('heli_slow_ctrl', 'heli_fast_ctrl'):
            schema.validate(node, dict(schema.load_node_parameters(node, preset)), 'test')


def _scenario(cdir, tmp_path, **edits):
    data = yaml.safe_load((cdir / 'scenarios' / 'slalom.yaml').read_text())
    sc = data['heli_traj']['ros__parameters']['scenario']
    for k, v in edits.items():
        if k == 'wind':
            sc['wind'] = {'steady_ned_mps': v, 'turbulence': 'none', 'seed': 1,
                          'min_speed_mps': 5.0}
        else:
            sc[k] = v
    p = tmp_path / 'sc.yaml'
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.parametrize('edits, key', [
    ({'duration_s': 1e9}, 'scenario.duration_s'),
    ({'wind': [1e6, 0.0, 0.0]}, 'wind.steady_ned_mps[0]'),
    ({'waypoints_n_m': [0.0, 1e10] + [2e10 + k for k in range(8)]}, 'waypoints_n_m[1]'),
    ({'speeds_kt': [1e4] * 10}, 'speeds_kt[0]'),
    ({'initial_offset_ned_m': [0.0, 0.0, math.inf]}, 'initial_offset_ned_m[2]'),
])
def test_scenario_bounds(cdir, tmp_path, edits, key):
    p = _scenario(cdir, tmp_path, **edits)
    _one_line(load_scenario, p, match=key)


@pytest.mark.parametrize('duration', ['inf', 'nan', '1e9', '-1', '0'])
def test_cli_duration_bounds(duration, capsys):
    from heli_bringup.cli import main
    assert main(['sim', 'hover', '--duration', duration]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and '--duration' in err and 'Traceback' not in err


def test_merge_keys_load_and_may_be_overridden(tmp_path):
    p = tmp_path / 'm.yaml'
    p.write_text('base: &b {x: 1, y: 2}\nuse: {<<: *b, x: 3}\n')
    assert load_yaml(p) == {'base': {'x': 1, 'y': 2}, 'use': {'x': 3, 'y': 2}}


def test_unhashable_keys_and_unreadable_names_are_one_line(tmp_path):
    p = tmp_path / 'u.yaml'
    p.write_text('[a, b]: 1\n')
    _one_line(load_yaml, p, match='found unhashable key')
    _one_line(load_yaml, tmp_path / ('x' * 300 + '.yaml'), match='cannot be read')

"""The incremental inversion (preset indi) in closed loop on the rotor plant with estimated
sensing: the controllers' model has the control power wrong by a factor of two either way;
and the CLI's configuration errors."""
import dataclasses

import pytest

from heli_analysis import inversion_study
from heli_analysis.runs import run_batch
from heli_analysis.settings import load_settings
from heli_bringup.cli import main
from heli_common.config import ConfigError

ROTOR = 'vehicles/bo105_rotor.yaml'


def _with_control_power(s, k):
    """The settings with the plant k times the control power the controllers think: the
    mapping's control derivatives and cross-coupling divided by k (the inversion study's
    perturbation with every other factor 1)."""
    factors = inversion_study.nominal_factors()
    factors['control_power'] = k
    return inversion_study.perturbed(s, factors)


@pytest.fixture(scope='module')
def slaloms(cdir):
    out = {}
    for preset in ('default', 'indi'):
        s = load_settings('slalom', preset, str(cdir / ROTOR), sensing='estimated')
        for k in (0.5, 1.0, 2.0):
            out[preset, k] = run_batch(_with_control_power(s, k))[1]
    return out


def test_indi_flies_the_slalom_with_the_control_power_off_by_two(slaloms):
    """INDI: every flight ok, nothing saturated for long, and its worst position error over
    the three is less than half the model-based law's worst (measured: INDI 0.39-0.72 m,
    NDI 0.46-2.98 m, the worst both at k = 0.5, the mapping's control power doubled)."""
    for k in (0.5, 1.0, 2.0):
        m = slaloms['indi', k]
        assert m['status'] == 'ok', (k, m['status_reason'])
        assert m['saturated_fraction'] < 0.02, k
    worst = {p: max(slaloms[p, k]['pos_err_max_m'] for k in (0.5, 1.0, 2.0))
             for p in ('default', 'indi')}
    assert worst['indi'] < 0.5 * worst['default']
    # the spread over the three: INDI's smaller
    spread = {p: worst[p] / min(slaloms[p, k]['pos_err_max_m'] for k in (0.5, 1.0, 2.0))
              for p in ('default', 'indi')}
    assert spread['indi'] < spread['default']


def test_adaptive_indi_keeps_the_slalom_within_twice_its_nominal(slaloms):
    """With the effectiveness estimate (the preset's adaptation_gain) the worst of the three
    slaloms is within 2x the nominal one (measured 0.72 against 0.39 m; with the scale
    fixed it was 1.15 against 0.42 m)."""
    worst = max(slaloms['indi', k]['pos_err_max_m'] for k in (0.5, 2.0))
    assert worst <= 2.0 * slaloms['indi', 1.0]['pos_err_max_m']


def test_indi_nominal_slalom_against_ndi(slaloms):
    """On the rotor plant with the mapping as given, INDI's slalom position error is
    within that of the model-based law (measured 0.39 against 0.46 m)."""
    assert slaloms['indi', 1.0]['pos_err_max_m'] <= slaloms['default', 1.0]['pos_err_max_m']


def test_indi_without_estimated_sensing_is_refused(cdir, capsys):
    """heli sim --preset indi with heli.yaml's ideal sensing: one line, exit 2; the
    settings refuse the combination however they are made."""
    assert main(['sim', 'hover', '--preset', 'indi']) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and 'inversion: indi needs sensing: estimated' in err[0]
    assert captured.out == ''
    s = load_settings('hover', 'indi', sensing='estimated')
    with pytest.raises(ConfigError, match='inversion: indi needs sensing: estimated'):
        dataclasses.replace(s, sensing='ideal')


def test_params_of_the_indi_preset_need_its_sensing(capsys):
    """heli params NODE --preset indi says how to ask (one line, exit 2); with --sensing
    estimated it prints the incremental parameters."""
    assert main(['params', 'heli_fast_ctrl', '--preset', 'indi']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '--sensing estimated' in err[0]
    assert main(['params', 'heli_fast_ctrl', '--preset', 'indi', '--sensing', 'estimated']) == 0
    out = capsys.readouterr().out
    assert 'inversion: indi' in out and 'cyclic_lag_s: 0.071' in out


def test_a_study_on_ideal_sensing_refuses_the_indi_preset_in_one_line(tmp_path, capsys):
    """heli eval design --preset indi: the study flies heli.yaml's ideal sensing; one line
    saying so (which studies take the preset), exit 2, nothing written."""
    assert main(['eval', 'design', '--preset', 'indi', '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'heli eval margins' in err[0]
    assert not (tmp_path / 'design').exists()

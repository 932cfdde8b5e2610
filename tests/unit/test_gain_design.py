"""heli design (heli_analysis.gain_design): the rules give the shipped default for the
BO-105 (whose numbers they were written from), other numbers for another vehicle, and a
vehicle file that lacks what the design needs, or whose loops cannot be placed, is one
line and exit 2 with nothing written."""
import math
import shutil

import pytest
import yaml

from heli_analysis.gain_design import (
    MARGIN_STEP,
    _actuator_margins,
    chain_gains,
    design,
    meet_margins,
    preset_text,
)
from heli_analysis.margins import meets
from heli_bringup.cli import main
from heli_common.config import load_yaml
from heli_common.schema import load_node_parameters, preset_file


def test_the_chain_of_the_default_poles_is_the_default_preset(cdir):
    """The default's five poles give its composite gains (config/presets/default.yaml)."""
    fast = load_node_parameters('heli_fast_ctrl', 'default', cdir)
    slow = load_node_parameters('heli_slow_ctrl', 'default', cdir)
    kd_f, kp_f, kd_s, kp_s, ki_s = chain_gains(fast['gains.omega_n'])
    assert (kd_f, kp_f) == pytest.approx((fast['gains.kd'], fast['gains.kp']), rel=1e-6)
    assert (kd_s, kp_s, ki_s) == pytest.approx(
        (slow['gains.kd'], slow['gains.kp'], slow['integral.ki']), rel=1e-5)


def test_the_bo105_design_is_the_default_preset(cdir):
    """Within 3 % of every shipped number of the default design (0.3 % for the composite
    chain) and 1 % of the indi preset's synchronisation and effectiveness numbers."""
    d = design(cdir / 'vehicles' / 'bo105_rotor.yaml', 100.0)
    fast = load_node_parameters('heli_fast_ctrl', 'indi', cdir, {'sensing': 'estimated'})
    slow = load_node_parameters('heli_slow_ctrl', 'indi', cdir, {'sensing': 'estimated'})
    assert d.attitude_radps == pytest.approx(fast['gains.omega_n'], rel=1e-3)
    assert (d.fast_kd, d.fast_kp) == pytest.approx((fast['gains.kd'], fast['gains.kp']),
                                                   rel=2e-3)
    assert (d.slow_kd, d.slow_kp, d.slow_ki) == pytest.approx(
        (slow['gains.kd'], slow['gains.kp'], slow['integral.ki']), rel=3e-3)
    assert d.axes_kp == pytest.approx(fast['axes.kp'], rel=0.03)
    assert d.axes_kd == pytest.approx(fast['axes.kd'], rel=0.01)
    assert d.total_mps2 == pytest.approx(slow['priority.total_mps2'], rel=5e-3)
    assert d.feedback_vertical_mps2 == pytest.approx(slow['priority.feedback_vertical_mps2'])
    assert d.feedback_total_mps2 == pytest.approx(slow['priority.feedback_total_mps2'])
    assert d.longitudinal_mps2 == pytest.approx(slow['priority.longitudinal_mps2'], rel=5e-3)
    assert d.lateral_mps2 == pytest.approx(slow['priority.lateral_mps2'], rel=5e-3)
    assert d.braking_mps2 == pytest.approx(slow['priority.braking_mps2'], rel=5e-3)
    assert d.cyclic_lag_s == pytest.approx(fast['indi.cyclic_lag_s'], rel=5e-3)
    assert d.effectiveness_scale == pytest.approx(fast['indi.effectiveness_scale'], rel=1e-2)
    assert d.collective_scale == pytest.approx(slow['indi.effectiveness_scale'], rel=5e-3)
    assert d.pedal_lead == pytest.approx((fast['indi.pedal_lead_ratio'],
                                          fast['indi.pedal_lead_time_s']), rel=1e-3)
    assert d.collective_lead == (slow['indi.collective_lead_ratio'],
                                 slow['indi.collective_lead_time_s']) == (1.0, 0.0)


def test_the_oh6a_design_follows_its_own_data(cdir):
    """The OH-6A: faster flapping, so a faster attitude loop; half the roll damping, so the
    roll loop's frequency is the attitude loop's (not 1.2 |Lp|); its rotor has less control
    power than its mapping says (effectiveness below 1); the collective holds 50 deg."""
    bo = design(cdir / 'vehicles' / 'bo105_rotor.yaml', 100.0)
    d = design(cdir / 'vehicles' / 'oh6a_rotor.yaml', 100.0)
    assert d.cyclic_lag_s < bo.cyclic_lag_s and d.attitude_radps > bo.attitude_radps
    assert d.axes_kd[0] == pytest.approx(2.0 * d.attitude_radps)
    assert d.effectiveness_scale[0] < 1.0 and d.effectiveness_scale[1] < 1.0
    assert d.total_mps2 == pytest.approx(bo.total_mps2)


def test_the_cyclic_limits_carry_the_bo105_reversal_to_the_oh6a(cdir):
    """Rule 5: the BO-105's 50 deg reverse in the budget (its limits stay rule 4's); the
    OH-6A's 5.7 deg of aft cyclic reverse 23.4 deg of pitch in that time and its roll 42.8
    deg; its feedback counts on the 9.5 deg pitch step that leaves the aft cyclic
    unsaturated (travel x M_delta_e / kp_pitch)."""
    import math

    from heli_common.state import LON
    from heli_common.vehicle import MDE
    from heli_plant.model import load_plant_vehicle
    bo = design(cdir / 'vehicles' / 'bo105_rotor.yaml', 100.0)
    assert bo.longitudinal_mps2 == bo.lateral_mps2 == bo.total_mps2
    d = design(cdir / 'vehicles' / 'oh6a_rotor.yaml', 100.0)
    g = 9.80665
    assert math.degrees(math.atan(d.longitudinal_mps2 / g)) == pytest.approx(23.4, abs=0.05)
    assert math.degrees(math.atan(d.lateral_mps2 / g)) == pytest.approx(42.8, abs=0.05)
    v, _ = load_plant_vehicle(cdir / 'vehicles' / 'oh6a_rotor.yaml')
    step = v.derivatives_at(0.0)[MDE] * v.u_max[LON] / d.axes_kp[1]
    assert d.braking_mps2 == pytest.approx(g * math.tan(step))
    assert math.degrees(step) == pytest.approx(9.45, abs=0.05)
    assert d.braking_mps2 < d.longitudinal_mps2 < d.lateral_mps2 < d.total_mps2


def test_the_preset_text_passes_the_schema(tmp_path, cdir):
    d = design(cdir / 'vehicles' / 'oh6a_rotor.yaml', 100.0)
    for inversion in ('ndi', 'indi'):
        f = tmp_path / f'p_{inversion}.yaml'
        f.write_text(preset_text(d, load_yaml(preset_file('default', cdir)), 'oh6a_rotor.yaml',
                                 inversion))
        fast = load_node_parameters('heli_fast_ctrl', str(f), cdir, {'sensing': 'estimated'})
        assert fast['inversion'] == inversion
        assert fast['axes.kp'] == pytest.approx(d.axes_kp, rel=1e-4)
        assert f.read_text().startswith('# Designed by `heli design')


@pytest.mark.parametrize('case', ['tman', 'slow_lags'])
def test_a_vehicle_the_design_cannot_serve_is_refused_and_nothing_written(tmp_path, cdir,
                                                                         capsys, case):
    """A TMAN file (no rotor data): it says what it needs; a rotor whose lags (0.4 s of
    transport delay) allow no attitude loop above 1.5 rad/s: it says which rule. One line,
    exit 2, no preset."""
    if case == 'tman':
        veh = cdir / 'vehicles' / 'bo105.yaml'
        want = 'needs the rotor data (model: rotor)'
    else:
        veh = tmp_path / 'slow.yaml'
        shutil.copy(cdir / 'vehicles' / 'bo105_rotor.yaml', veh)
        data = yaml.safe_load(veh.read_text())
        rotor = data['heli_plant']['ros__parameters']['vehicle']['rotor']
        rotor['transport_delay_s']['value'] = 0.4
        veh.write_text(yaml.safe_dump(data))
        want = 'the attitude loop cannot be placed'
    out = tmp_path / 'designed.yaml'
    assert main(['design', str(veh), '--out', str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and want in err[0]
    assert not out.exists() and not list(tmp_path.glob('.*unchecked*'))


def test_design_writes_a_preset_that_flies(tmp_path, cdir, capsys):
    """heli design --no-check writes the preset; heli sim flies it; an existing file is not
    replaced without --force."""
    out = tmp_path / 'oh6a.yaml'
    veh = str(cdir / 'vehicles' / 'oh6a_rotor.yaml')
    assert main(['design', veh, '--out', str(out), '--no-check']) == 0
    assert out.exists() and 'preset written' in capsys.readouterr().out
    assert main(['design', veh, '--out', str(out), '--no-check']) == 2
    assert 'exists' in capsys.readouterr().err
    assert main(['sim', 'hover', '--preset', str(out), '--vehicle', veh, '--duration',
                 '12']) == 0


def test_the_shipped_oh6a_preset_is_the_designs(cdir):
    """config/presets/oh6a.yaml is what `heli design config/vehicles/oh6a_rotor.yaml` writes
    (regenerate it with --force after a change of the rules). Rule 7 on the way: rule 3's
    pitch loop (4.21 rad/s) misses the phase margin at the longitudinal cyclic (37.1 deg
    at 150 kt), so the pitch pair alone is lowered, at its damping, until every actuator
    loop meets 6 dB / 45 deg at every trim speed."""
    base = load_node_parameters('heli_slow_ctrl', 'default', cdir)
    veh = cdir / 'vehicles' / 'oh6a_rotor.yaml'
    d0 = design(veh, load_node_parameters('heli_fast_ctrl', 'default', cdir)['rates.fast_hz'],
                base)
    base_file = load_yaml(preset_file('default', cdir))
    d, steps = meet_margins(d0, base_file, veh)
    assert steps and all(s.startswith('longitudinal_cyclic') for s in steps)
    assert d.axes_kp[0] == d0.axes_kp[0] and d.axes_kp[2] == d0.axes_kp[2]
    assert d.axes_kp[1] == pytest.approx(d0.axes_kp[1] * MARGIN_STEP ** (2 * len(steps)))
    zeta = [kd / (2.0 * math.sqrt(kp)) for kp, kd in zip(d.axes_kp, d.axes_kd)]
    assert zeta[1] == pytest.approx(d0.axes_kd[1] / (2.0 * math.sqrt(d0.axes_kp[1])))
    assert d.why['margins'].startswith('actuator margins met after')
    rows = _actuator_margins(d, base_file, str(veh))
    assert all(meets(r) for loops in rows.values() for r in loops.values())
    want = preset_text(d, base_file, 'config/vehicles/oh6a_rotor.yaml', 'ndi')
    assert (cdir / 'presets' / 'oh6a.yaml').read_text() == want


def test_the_shipped_oh6a_indi_preset_is_the_designs(cdir):
    """config/presets/oh6a_indi.yaml is what `heli design config/vehicles/oh6a_rotor.yaml
    --inversion indi` writes: rule 7 is not run for the incremental inversion (its header
    says why), so its attitude pairs are rule 3's."""
    base = load_node_parameters('heli_slow_ctrl', 'default', cdir)
    veh = cdir / 'vehicles' / 'oh6a_rotor.yaml'
    d0 = design(veh, load_node_parameters('heli_fast_ctrl', 'default', cdir)['rates.fast_hz'],
                base)
    base_file = load_yaml(preset_file('default', cdir))
    d, steps = meet_margins(d0, base_file, veh, 'indi')
    assert not steps and d.axes_kp == d0.axes_kp and 'not run' in d.why['margins']
    want = preset_text(d, base_file, 'config/vehicles/oh6a_rotor.yaml', 'indi')
    assert (cdir / 'presets' / 'oh6a_indi.yaml').read_text() == want
    assert want.startswith('# Designed by `heli design config/vehicles/oh6a_rotor.yaml '
                           '--inversion indi`')

"""The incremental inversion through the node graph: the controllers take the navigation
node's /heli/nav/accel and the plant's /heli/actuators, and the lockstep graph equals the
batch simulator (which feeds the same synchronisation filter), in one process and with
every node a process of its own (the start barrier: no reader misses the first sample)."""
import numpy as np
import pytest

pytest.importorskip('rclpy')

from domains import fresh_domain  # noqa: E402

from heli_analysis.runs import run_batch  # noqa: E402
from heli_analysis.settings import load_settings  # noqa: E402
from heli_bringup.graph import run_graph  # noqa: E402
from heli_common.config import ConfigError  # noqa: E402

DURATION = 12.0


@pytest.fixture(scope='module')
def batch():
    s = load_settings('hover_reposition', 'indi', sensing='estimated').with_duration(DURATION)
    return run_batch(s)


@pytest.mark.parametrize('processes', [False, True], ids=['one_process', 'processes'])
def test_indi_graph_equals_the_batch_simulator(batch, processes):
    b, mb = batch
    res, m, s = run_graph('hover_reposition', 'indi', domain_id=fresh_domain(),
                          duration_s=DURATION, sensing='estimated', processes=processes)
    assert s.fast_gains.incremental and s.slow_gains.incremental
    assert np.abs(res.x - b.x[:, :12]).max() < 1e-9
    assert np.abs(res.u_cmd - b.u_cmd).max() < 1e-9
    for k in ('pos_err_max_m', 'roll_err_max_deg', 'saturated_fraction'):
        assert m[k] == pytest.approx(mb[k], abs=1e-9), k
    assert m['status'] == mb['status'] == 'ok'


def test_the_incremental_flight_is_not_the_model_based_one(batch):
    """(So that the equality above is the incremental law's: the model-based law on the same
    flight commands other controls.)"""
    b, _ = batch
    ndi, _ = run_batch(load_settings('hover_reposition', 'default', sensing='estimated')
                       .with_duration(DURATION))
    assert np.abs(ndi.u_cmd - b.u_cmd).max() > 1e-3


def test_indi_graph_refuses_ideal_sensing():
    with pytest.raises(ConfigError, match='inversion: indi needs sensing: estimated'):
        run_graph('hover', 'indi', domain_id=fresh_domain(), sensing='ideal')


def test_an_incremental_flight_replays_exactly(tmp_path):
    """heli replay-controllers on an indi bag: fresh controllers fed the recorded state,
    path, air data, accelerations and actuator positions (the flight's sensing) command
    what was recorded, exactly."""
    from heli_bringup.replay import replay_controllers
    bag = tmp_path / 'bag'
    run_graph('hover_reposition', 'indi', domain_id=fresh_domain(), duration_s=11.0,
              sensing='estimated', bag_dir=bag)
    r = replay_controllers(bag, domain_id=fresh_domain())
    assert r['ticks'] == {'attitude_cmd': 220, 'controls': 1100}
    assert max(r['attitude_cmd'].values()) == 0.0 and max(r['controls'].values()) == 0.0


#: real-time flights tried until one keeps real time (test_indi_flies_in_real_time)
REAL_TIME_TRIES = 3


def test_indi_flies_in_real_time():
    """Real time: the accelerations and the actuator positions paired by the
    accelerations' stamp (whatever arrived first); the flight ends within its bounds and
    close to the lockstep one (same sensors seed, wall-clock jitter aside).

    The bounds hold for a flight in which the plant kept the wall clock (no state gap). A
    host that stalls the graph's one process (here: two busy processes beside it) makes the
    plant fall behind and skip ahead, 10-30 gaps of up to 0.25 s in 12 s, and then any law
    flies degraded (the default preset too: 5-20 m off; measured), and the verdict's reason
    says so (heli_analysis.verdict.note_state_gaps). So a flight with gaps is flown again,
    up to REAL_TIME_TRIES flights; a host on which none keeps real time fails the test with
    the gaps it had."""
    b, mb = run_batch(load_settings('hover_reposition', 'indi', sensing='estimated')
                      .with_duration(12.0))
    gaps = []
    for _ in range(REAL_TIME_TRIES):
        res, m, _ = run_graph('hover_reposition', 'indi', domain_id=fresh_domain(),
                              duration_s=12.0, sensing='estimated', realtime=True)
        if m['state_gaps'] == 0:
            break
        assert 'state gaps' in m['status_reason']
        gaps.append((m['state_gaps'], m['max_state_gap_s']))
    else:
        pytest.fail(f'the plant fell behind real time in each of {REAL_TIME_TRIES} flights '
                    f'(state gaps, largest [s]: {gaps})')
    assert m['status'] == 'ok', m['status_reason']
    assert m['pos_err_max_m'] < 1.5 * mb['pos_err_max_m']
    assert m['saturated_fraction'] < 0.02

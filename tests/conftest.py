from pathlib import Path

import pytest

from heli_analysis.settings import config_dir, load_settings
from heli_common.vehicle import load_vehicle


@pytest.fixture(scope='session')
def cdir():
    return config_dir()


@pytest.fixture(scope='session')
def bo105(cdir):
    return load_vehicle(cdir / 'vehicles' / 'bo105.yaml')


@pytest.fixture(scope='session')
def settings_for():
    cache = {}

    def get(scenario, preset='default'):
        key = (scenario, preset)
        if key not in cache:
            cache[key] = load_settings(scenario, preset)
        return cache[key]
    return get


_LEVELS = ('unit', 'closed_loop', 'ros')
#: the tests that fly on the wall clock or wait for other processes to discover a node
#: within a timeout: what they measure changes when another test loads the cores, so
#: `make test` runs them one at a time after the rest (which runs on two pytest-xdist
#: workers). Whole modules, and in the others every test whose name says real time or
#: that flies the graph as four processes (its monitor drains on the wall clock).
ALONE_MODULES = ('test_realtime_graph.py', 'test_ros2cli.py', 'test_process_faults.py',
                 'test_fuzz_inputs.py', 'test_commander.py', 'test_lockstep_qos.py')
ALONE_TESTS = ('test_heli_fly_view_serves_the_flight',
               'test_gnss_outage_and_imu_fault_are_said_on_diagnostics',
               'test_play_republishes_with_clock',
               'test_four_processes_give_the_in_process_result')


def _alone(item) -> bool:
    name = getattr(item, 'originalname', item.name)  # (without its parameters)
    return (Path(item.fspath).name in ALONE_MODULES or name in ALONE_TESTS
            or 'real_time' in name or 'realtime' in name or '[processes]' in item.name)


def pytest_collection_modifyitems(config, items):
    """Each test carries the marker of its folder (``pytest -m unit`` runs the math alone),
    and ``alone`` where it must not share the cores (ALONE_MODULES)."""
    root = Path(__file__).parent
    for item in items:
        level = Path(item.fspath).relative_to(root).parts[0]
        assert level in _LEVELS, f'{item.nodeid}: tests live in one of {_LEVELS}'
        item.add_marker(getattr(pytest.mark, level))
        if _alone(item):
            item.add_marker(pytest.mark.alone)

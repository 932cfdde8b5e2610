import pytest

from heli_bringup.settings import config_dir, load_settings
from heli_plant.vehicle import load_vehicle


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

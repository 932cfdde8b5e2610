"""Finding and loading the project configuration (``config/``) into frozen settings."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from heli_fast_ctrl.law import FastGains
from heli_plant.config import ConfigError, pd_gains, ros_parameters
from heli_plant.vehicle import VehicleParams, load_vehicle
from heli_slow_ctrl.law import SlowGains
from heli_traj.scenario import Scenario, load_scenario

CONFIG_ENV = 'HELI_CONFIG_DIR'
PRESETS = ('paper', 'default')


def config_dir() -> Path:
    """The configuration directory.

    Order: ``$HELI_CONFIG_DIR``; else the first ancestor of this file holding either an
    installed ``share/heli_bringup/config`` (pip or colcon install) or the source
    checkout's ``config/`` beside ``src/heli_bringup``. No directory found is an error.
    """
    env = os.environ.get(CONFIG_ENV)
    if env:
        p = Path(env)
        if not (p / 'heli.yaml').is_file():
            raise ConfigError(f'${CONFIG_ENV}={env}: no heli.yaml there')
        return p
    here = Path(__file__).resolve()
    for a in here.parents:
        installed = a / 'share' / 'heli_bringup' / 'config'
        if (installed / 'heli.yaml').is_file():
            return installed
        if (a / 'config' / 'heli.yaml').is_file() and (a / 'src' / 'heli_bringup').is_dir():
            return a / 'config'
    raise ConfigError(f'no configuration directory found above {here}; set ${CONFIG_ENV}')


@dataclass(frozen=True)
class Rates:
    """Loop periods as integer nanoseconds (exact scheduling): traj, slow, fast, plant."""

    traj_ns: int
    slow_ns: int
    fast_ns: int
    plant_ns: int

    @property
    def plant_dt(self) -> float:
        return self.plant_ns * 1e-9


@dataclass(frozen=True)
class Settings:
    """Everything one simulated flight needs.

    plant: the simulated vehicle; mapping: the controllers' model of it (defaults to
    the plant's; the uncertainty studies make them differ).
    """

    rates: Rates
    horizon_points: int
    horizon_step_s: float
    slow_gains: SlowGains
    fast_gains: FastGains
    plant: VehicleParams
    mapping: VehicleParams
    scenario: Scenario
    preset: str


def _period_ns(sec, key: str) -> int:
    hz = sec.number(key, lo=0.0, lo_open=True, hi=100000.0)
    ns = round(1e9 / hz)
    if abs(ns - 1e9 / hz) > 1e-6:
        raise sec.error(key, f'{hz} Hz is not a whole number of nanoseconds per period')
    return ns


def scenario_path(name_or_file: str, cdir: Path | None = None) -> Path:
    """A scenario given by name (``config/scenarios/NAME.yaml``) or by file path."""
    cdir = config_dir() if cdir is None else cdir
    p = Path(name_or_file)
    if p.suffix in ('.yaml', '.yml'):
        if not p.is_file():
            raise ConfigError(f'{p}: scenario file not found')
        return p
    candidate = cdir / 'scenarios' / f'{name_or_file}.yaml'
    if not candidate.is_file():
        known = sorted(q.stem for q in (cdir / 'scenarios').glob('*.yaml'))
        raise ConfigError(f'unknown scenario {name_or_file!r}; known: {", ".join(known)}')
    return candidate


def load_settings(scenario: str, preset: str = 'default', vehicle_file: str | None = None,
                  mapping_file: str | None = None, cdir: Path | None = None) -> Settings:
    """Load config/heli.yaml, a preset, a vehicle and a scenario into Settings."""
    cdir = config_dir() if cdir is None else Path(cdir)
    if preset not in PRESETS and not preset.endswith('.yaml'):
        raise ConfigError(f'unknown preset {preset!r}; known: {", ".join(PRESETS)} (or a .yaml file)')
    main = cdir / 'heli.yaml'
    tr = ros_parameters(main, 'heli_traj')
    sl = ros_parameters(main, 'heli_slow_ctrl')
    fa = ros_parameters(main, 'heli_fast_ctrl')
    pl = ros_parameters(main, 'heli_plant')
    rates = Rates(_period_ns(tr, 'rate_hz'), _period_ns(sl, 'rate_hz'),
                  _period_ns(fa, 'rate_hz'), _period_ns(pl, 'rate_hz'))
    for key, sec, ns in (('rate_hz', tr, rates.traj_ns), ('rate_hz', sl, rates.slow_ns),
                         ('rate_hz', fa, rates.fast_ns)):
        if ns % rates.plant_ns:
            raise sec.error(key, 'period must be a whole number of plant periods')
    n_h = tr.integer('horizon_points', lo=2, hi=1000)
    h_dt = tr.number('horizon_step_s', lo=0.0, lo_open=True)
    if (n_h - 1) * h_dt < rates.traj_ns * 1e-9:
        raise tr.error('horizon_points', 'the horizon must span at least one trajectory period')
    blend_lo = sl.number('blend_speed_low_mps', lo=0.0)
    blend_hi = sl.number('blend_speed_high_mps', lo=0.0)
    if blend_hi <= blend_lo:
        raise sl.error('blend_speed_high_mps', 'must be above blend_speed_low_mps')
    configured_vehicle = cdir / pl.text('vehicle_file')
    veh = vehicle_file or str(configured_vehicle)
    for sec in (tr, sl, fa, pl):
        sec.done()
    plant = load_vehicle(veh)
    mapping = load_vehicle(mapping_file) if mapping_file else plant

    pfile = Path(preset) if preset.endswith('.yaml') else cdir / 'presets' / f'{preset}.yaml'
    ps = ros_parameters(pfile, 'heli_slow_ctrl')
    kp_s, kd_s = pd_gains(ps.section('gains'))
    slow = SlowGains(kp_s, kd_s, ps.flag('accel_feedforward'), blend_lo, blend_hi)
    ps.done()
    pf = ros_parameters(pfile, 'heli_fast_ctrl')
    kp_f, kd_f = pd_gains(pf.section('gains'))
    pf.done()
    return Settings(rates, n_h, h_dt, slow, FastGains(kp_f, kd_f), plant, mapping,
                    load_scenario(scenario_path(scenario, cdir)), Path(pfile).stem)

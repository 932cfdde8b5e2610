"""The nodes' parameters, each declared once: name, type, unit, range, description, and
the rules that tie several together. The same declarations drive

- the YAML loader of the batch simulator (:func:`load_node_parameters`),
- the ROS parameter descriptors and the run-time checks of the nodes
  (``heli_ros.params``: a node declares each parameter with its default from
  ``config/``, so ``--ros-args -p`` and a user's ``--params-file`` override it, as ROS
  does it),
- the parameter tables of the README (:func:`markdown_tables`, tested against it).

Where a default lives: the ``/**`` block of ``config/heli.yaml`` (what every node must
agree on), the node's own block of ``heli.yaml``, or the node's block of a preset file
(``config/presets/*.yaml``: the controllers' gains). Every declared parameter has a value
in those files (``ros2 param dump`` shows them all); a key that is not declared is an
error naming the file and the key.

Values are ROS parameter values: ``double`` is a Python float (an integer is refused, as
ROS refuses it: write ``2.0``), ``int``, ``bool``, ``string``, ``double_array`` a list of
floats. Everything is SI; the unit is in the name where it is not obvious.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

from .config import ConfigError, check_top_level, config_dir, load_yaml, named_file

KINDS = ('double', 'int', 'bool', 'string', 'double_array')
#: What the controllers know of the air: ``measured`` (an ideal air-data system: the
#: wind the plant flew through over the step before each sample, /heli/air_data) or
#: ``steady_wind`` (only the scenario's steady wind; the gusts unknown).
AIR_DATA_MODES = ('measured', 'steady_wind')
GAIN_MODES = ('gains', 'poles', 'damping')
#: How a controller inverts its model: ``ndi`` by the mapping (the paper's dynamic
#: inversion), ``indi`` incrementally from the measured accelerations (heli_common.indi).
INVERSIONS = ('ndi', 'indi')
#: What the controllers fly on: ``ideal`` the plant's true state (/heli/state from the
#: plant), ``estimated`` the navigation filter's estimate from the simulated sensors
#: (/heli/state from heli_nav; the truth on /heli/truth).
SENSING_MODES = ('ideal', 'estimated')
#: The flight's nodes, and every node with parameters here (the live view too: heli_view
#: watches the flight and changes nothing in it).
FLIGHT_NODES = ('heli_traj', 'heli_slow_ctrl', 'heli_fast_ctrl', 'heli_plant', 'heli_nav')
NODES = FLIGHT_NODES + ('heli_view',)
CONTROLLERS = ('heli_slow_ctrl', 'heli_fast_ctrl')
#: Where a default is written: the shared block or the node's block of heli.yaml, or
#: the node's block of the preset.
SHARED, NODE, PRESET = 'heli.yaml /**', 'heli.yaml', 'preset'


@dataclass(frozen=True)
class Param:
    """One parameter: ``name`` (dotted, as ROS flattens YAML groups), ``kind`` (KINDS),
    ``unit`` ('-' for none), ``description``, range ``lo``..``hi`` (``lo_open``: lo
    itself excluded), ``choices`` (strings), ``length`` (arrays), ``read_only`` (a change
    needs a restart), ``nodes`` that declare it and ``home``, where its default lives."""

    name: str
    kind: str
    unit: str
    description: str
    nodes: tuple[str, ...]
    home: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple[str, ...] | None = None
    length: int | None = None
    read_only: bool = False

    def __post_init__(self):
        assert self.kind in KINDS, self.kind

    def range_text(self) -> str:
        """The range as the README and the ROS descriptor text show it."""
        if self.choices:
            return ', '.join(self.choices)
        if self.lo is None and self.hi is None:
            return f'{self.length} numbers' if self.length else ''
        lo = '-inf' if self.lo is None else f'{self.lo:g}'
        hi = 'inf' if self.hi is None else f'{self.hi:g}'
        return f'{"(" if self.lo_open else "["}{lo}, {hi}]'

    def check(self, value: Any, where: str) -> Any:
        """The value, checked against the type and range; a ConfigError names
        ``where: name``. Arrays come back as tuples of floats."""
        def fail(msg):
            return ConfigError(f'{where}: {self.name}: {msg}')
        if self.kind == 'double':
            if isinstance(value, bool) or not isinstance(value, float):
                if isinstance(value, int) and not isinstance(value, bool):
                    raise fail(f'expected a double, got the integer {value!r} (write '
                               f'{float(value)!r})')
                raise fail(f'expected a double, got {value!r}')
            self._check_number(value, fail)
        elif self.kind == 'int':
            if isinstance(value, bool) or not isinstance(value, int):
                raise fail(f'expected an integer, got {value!r}')
            self._check_number(value, fail)
        elif self.kind == 'bool':
            if not isinstance(value, bool):
                raise fail(f'expected true or false, got {value!r}')
        elif self.kind == 'string':
            if not isinstance(value, str):
                raise fail(f'expected a string, got {value!r}')
            if self.choices is not None and value not in self.choices:
                raise fail(f'expected one of {list(self.choices)}, got {value!r}')
        else:
            try:
                items = list(value)
            except TypeError:
                raise fail(f'expected a list of numbers, got {value!r}') from None
            if isinstance(value, (str, bytes)) or not items or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
                raise fail(f'expected a non-empty list of numbers, got {value!r}')
            if self.length is not None and len(items) != self.length:
                raise fail(f'expected {self.length} numbers, got {len(items)}')
            value = tuple(float(v) for v in items)
            for v in value:
                self._check_number(v, fail)
        return value

    def _check_number(self, v: float, fail: Callable[[str], ConfigError]) -> None:
        if not math.isfinite(v):
            raise fail(f'expected a finite number, got {v!r}')
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            raise fail(f'must be {">" if self.lo_open else ">="} {self.lo:g}, got {v!r}')
        if self.hi is not None and v > self.hi:
            raise fail(f'must be <= {self.hi:g}, got {v!r}')


_ALL = FLIGHT_NODES
_VEHICLE_USERS = ('heli_plant',) + CONTROLLERS


def _rate(key: str, what: str) -> Param:
    return Param(f'rates.{key}', 'double', 'Hz', what, _ALL, SHARED, lo=0.0, lo_open=True,
                 hi=1e5, read_only=True)


def _gains(node: str, loop: str) -> list[Param]:
    """The PD gains of a loop, s^2 + kd s + kp, in one of three forms (Eqs. 24-25)."""
    n = (node,)
    return [
        Param('gains.mode', 'string', '-', f'form in force of the {loop} gains: kp/kd '
              '(gains), a pole pair (poles) or damping and natural frequency (damping)', n,
              PRESET, choices=GAIN_MODES),
        Param('gains.kp', 'double', '1/s^2', f'{loop} proportional gain (mode gains)', n,
              PRESET, lo=0.0, lo_open=True, hi=1e4),
        Param('gains.kd', 'double', '1/s', f'{loop} derivative gain (mode gains)', n, PRESET,
              lo=0.0, lo_open=True, hi=1e3),
        Param('gains.poles', 'double_array', 'rad/s', f'{loop} closed-loop pole pair '
              '[re, im], re < 0 (mode poles)', n, PRESET, length=2, lo=-1e3, hi=1e3),
        Param('gains.zeta', 'double', '-', f'{loop} damping ratio (mode damping)', n, PRESET,
              lo=0.0, lo_open=True, hi=10.0),
        Param('gains.omega_n', 'double', 'rad/s', f'{loop} natural frequency (mode damping)',
              n, PRESET, lo=0.0, lo_open=True, hi=1e3),
    ]


def _traj_commands() -> list[Param]:
    """The trajectory's run-time commands (heli_traj.planner): transitions, followed paths,
    and the envelope a command is checked against."""
    t = ('heli_traj',)

    def p(name, unit, what, lo=0.0, hi=1e4, **kw):
        return Param(name, 'double', unit, what, t, NODE, lo=lo, lo_open=True, hi=hi,
                     read_only=True, **kw)
    return [
        p('commands.speed_kt', 'kt', 'horizontal speed of goto, hold and join transitions',
          hi=250.0),
        p('commands.follow_speed_kt', 'kt', 'speed along a followed path (nav_msgs/Path)',
          hi=250.0),
        Param('commands.heading', 'string', '-', 'goto heading: the one the goal gives '
              '(pose: the PoseStamped yaw, a scenario command its heading_deg; none given: '
              'kept), the commanded one kept (keep), or towards the goal (bearing)', t, NODE,
              choices=('pose', 'keep', 'bearing'), read_only=True),
        p('commands.heading_free_kt', 'kt', "below this horizontal speed a transition's "
          'heading is the one commanded (sideways and backwards too)', hi=250.0),
        p('commands.heading_track_kt', 'kt', "above this horizontal speed a transition's "
          'heading is along its track (between: a septic blend)', hi=250.0),
        p('limits.accel_h_mps2', 'm/s^2', 'horizontal acceleration of transitions'),
        p('limits.jerk_h_mps3', 'm/s^3', 'horizontal jerk of transitions'),
        p('limits.speed_v_mps', 'm/s', 'vertical speed of transitions'),
        p('limits.accel_v_mps2', 'm/s^2', 'vertical acceleration of transitions'),
        p('limits.jerk_v_mps3', 'm/s^3', 'vertical jerk of transitions'),
        p('limits.yaw_rate_deg_s', 'deg/s', 'heading rate of transitions'),
        p('limits.yaw_accel_deg_s2', 'deg/s^2', 'heading acceleration of transitions'),
        p('limits.yaw_jerk_deg_s3', 'deg/s^3', 'heading jerk of transitions'),
        p('envelope.max_speed_kt', 'kt', 'a command whose plan is faster (horizontal) is '
          'rejected', hi=250.0),
        p('envelope.max_accel_mps2', 'm/s^2', 'a command whose plan accelerates more is '
          'rejected', hi=100.0),
        p('envelope.min_height_m', 'm', "a command whose plan goes lower above the scenario's "
          'ground is rejected (a landing descends below it on purpose)', hi=1e4),
        p('landing.flare_height_m', 'm', "a landing's constant-sink final descent starts this "
          "high above the scenario's ground (the centre of gravity)", hi=100.0),
        p('landing.sink_mps', 'm/s', "a landing's sink rate in its final descent, on to the "
          'touchdown', hi=5.0),
    ]


_SLOW = ('heli_slow_ctrl',)
PARAMS: tuple[Param, ...] = tuple([
    _rate('traj_hz', 'trajectory ticks (horizons published)'),
    _rate('slow_hz', 'slow (position) loop'),
    _rate('fast_hz', 'fast (attitude) loop'),
    _rate('plant_hz', 'plant integration (RK4)'),
    Param('lockstep', 'bool', '-', 'true: deterministic lockstep on sim time (/clock from '
          'the plant); false: real time', _ALL, SHARED, read_only=True),
    Param('air_data', 'string', '-', 'what the controllers know of the air: /heli/air_data '
          "(measured) or only the scenario's steady wind (steady_wind)", _ALL, SHARED,
          choices=AIR_DATA_MODES, read_only=True),
    Param('sensing', 'string', '-', "what the controllers fly on: the plant's true state "
          "(ideal) or the navigation filter's estimate from the simulated sensors "
          '(estimated: heli_nav runs, the truth goes to /heli/truth)', _ALL, SHARED,
          choices=SENSING_MODES, read_only=True),
    Param('sensors_file', 'string', 'path', "the sensors' figures (simulated by the plant, "
          'assumed by the filter), relative to config/', ('heli_plant', 'heli_nav'), SHARED,
          read_only=True),
    Param('accel_filter_hz', 'double', 'Hz', 'cut-off of the low-pass (2nd order) of the '
          'angular acceleration and specific force that heli_nav publishes; the incremental '
          'inversion (inversion: indi) filters the actuator positions with the same one',
          ('heli_nav',) + CONTROLLERS, SHARED, lo=0.1, hi=1000.0, read_only=True),
    Param('input_timeout_s', 'double', 's', 'inputs older than this put a node in its safe '
          'mode', _ALL, SHARED, lo=0.0, lo_open=True, hi=3600.0),
    Param('lockstep_grace_s', 'double', 's', 'wall time a lockstep tick waits for an input '
          'before going on without it', _ALL, SHARED, lo=0.0, lo_open=True, hi=3600.0),
    Param('scenario', 'string', '-', 'scenario flown: a name in config/scenarios or a '
          '.yaml file (the trajectory flies its path, the plant starts trimmed on it, the '
          'controllers know its steady wind; the live view draws its gates)',
          _ALL + ('heli_view',), SHARED, read_only=True),
    Param('vehicle_file', 'string', 'path', 'vehicle of the simulated plant (and the '
          "controllers' mapping unless mapping_vehicle_file), relative to config/",
          _VEHICLE_USERS, SHARED, read_only=True),
    Param('mapping_vehicle_file', 'string', 'path', "the controllers' model of the vehicle; "
          'empty: vehicle_file', CONTROLLERS, SHARED, read_only=True),
    Param('horizon_points', 'int', '-', 'samples in each published horizon', ('heli_traj',),
          NODE, lo=2, hi=1000, read_only=True),
    Param('horizon_step_s', 'double', 's', 'spacing of the horizon samples', ('heli_traj',),
          NODE, lo=0.0, lo_open=True, hi=10.0, read_only=True),
    *_traj_commands(),
    # The sideslip envelope (heli_slow_ctrl.law): below the free speed the body holds the
    # commanded heading whatever the track (hover, sideward and rearward flight); above the
    # track speed the paper's zero-sideslip wind axes (Eq. 22); the allowed sideslip
    # shrinks smoothly between. Both > 0: the track is undefined in hover.
    Param('sideslip.free_speed_mps', 'double', 'm/s', 'sideslip envelope: below this '
          'commanded air-relative horizontal speed any sideslip is flown (the commanded '
          'heading held)', _SLOW, NODE, lo=0.0, lo_open=True, hi=100.0),
    Param('sideslip.track_speed_mps', 'double', 'm/s', 'sideslip envelope: at and above, '
          'zero sideslip (the wind axes of Eq. 22, the nose on the track); the allowed '
          'sideslip shrinks from 180 deg to 0 between the two (> free_speed_mps)', _SLOW, NODE,
          lo=0.0, lo_open=True, hi=100.0),
    Param('duration_s', 'double', 's', "stop after this much sim time; 0: the scenario's "
          'duration', ('heli_plant',), NODE, lo=0.0, hi=1e7, read_only=True),
    Param('wait_subscribers', 'int', '-', 'start once this many readers are matched to '
          'the state (lockstep and real time; real time, 0: start at once, without '
          'waiting for the graph)', ('heli_plant',), NODE, lo=0, hi=100, read_only=True),
    Param('start_delay_s', 'double', 's', 'real time: the flight starts this long after the '
          'graph is ready (published on /heli/start, so that the path starts with it)',
          ('heli_plant',), NODE, lo=0.0, hi=60.0, read_only=True),
    Param('gate_probability', 'double', '-', "the innovation gate: an aiding sample whose "
          'normalised innovation squared exceeds the chi-square quantile of this probability '
          'is rejected', ('heli_nav',), NODE, lo=0.9, hi=0.999999999, read_only=True),
    Param('port', 'int', '-', 'TCP port of the Foxglove WebSocket server (0: any free port, '
          'logged)', ('heli_view',), NODE, lo=0, hi=65535, read_only=True),
    Param('host', 'string', '-', 'address the server listens on (127.0.0.1: this machine '
          'only; 0.0.0.0: every interface)', ('heli_view',), NODE, read_only=True),
    Param('relay_hz', 'double', 'Hz', 'the live view relays the latest message of each topic '
          'this often (a viewer needs no more, and a view that takes every message of a '
          'lockstep graph takes a core from it); 0: every message, as published',
          ('heli_view',), NODE, lo=0.0, hi=10000.0, read_only=True),
    Param('scene_hz', 'double', 'Hz', "the helicopter model's updates in the scene markers "
          '(the transforms follow every state; the tracks every second)', ('heli_view',), NODE,
          lo=0.1, hi=1000.0, read_only=True),
    *_gains('heli_slow_ctrl', 'slow (position) loop'),
    Param('inversion', 'string', '-', 'the force inversion: by the mapping (ndi, Eqs. 26-27) '
          'or incremental, from the measured specific force and actuator positions (indi: '
          'needs sensing estimated)', _SLOW, PRESET, choices=INVERSIONS, read_only=True),
    Param('indi.effectiveness_scale', 'double', '-', "inversion indi: factor on the mapping's "
          'Z_delta_c in the collective increment (see the fast loop\'s)', _SLOW, PRESET,
          lo=0.1, hi=10.0, read_only=True),
    Param('indi.collective_lead_ratio', 'double', '-', "inversion indi: the collective's "
          'vertical force with the inflow frozen over the settled one (1 + a sigma / (16 '
          'lambda) in hover, heli_plant.rotor.inflow_leads), modelled in the synchronisation '
          'of the actuator positions: (1 + ratio tau s) / (1 + tau s); 1: none', _SLOW, PRESET,
          lo=0.1, hi=10.0, read_only=True),
    Param('indi.collective_lead_time_s', 'double', 's', "inversion indi: that lead's tau, "
          "the main rotor's inflow time constant; 0: none", _SLOW, PRESET, lo=0.0, hi=1.0,
          read_only=True),
    Param('accel_feedforward', 'bool', '-', 'feed the path acceleration forward into U',
          _SLOW, PRESET),
    Param('attitude_feedforward', 'bool', '-', "give the fast loop the path attitude's "
          'rates and accelerations (needs accel_feedforward)', _SLOW, PRESET),
    Param('integral.ki', 'double', '1/s^3', 'integral gain on the position error (0: none)',
          _SLOW, PRESET, lo=0.0, hi=100.0),
    Param('integral.limit_mps2', 'double', 'm/s^2', 'bound of ki * integral per axis (> 0 '
          'when ki > 0)', _SLOW, PRESET, lo=0.0, hi=100.0),
    Param('integral.band_m', 'double', 'm', 'an axis integrates while its position error '
          'is within this ... (> 0 when ki > 0)', _SLOW, PRESET, lo=0.0, hi=1000.0),
    Param('integral.band_mps', 'double', 'm/s', '... or its velocity error within this (> 0 '
          'when ki > 0)', _SLOW, PRESET, lo=0.0, hi=1000.0),
    Param('priority.enabled', 'bool', '-', 'limit the acceleration, height before '
          'horizontal (as PX4)', _SLOW, PRESET),
    Param('priority.feedback_vertical_mps2', 'double', 'm/s^2', 'limit of the vertical '
          'feedback', _SLOW, PRESET, lo=0.0, lo_open=True, hi=100.0),
    Param('priority.feedback_total_mps2', 'double', 'm/s^2', 'limit of the whole feedback '
          '(>= the vertical limit)', _SLOW, PRESET, lo=0.0, lo_open=True, hi=100.0),
    Param('priority.total_mps2', 'double', 'm/s^2', 'limit of feedback plus feed-forward '
          '(>= the feedback limit)', _SLOW, PRESET, lo=0.0, lo_open=True, hi=100.0),
    Param('priority.longitudinal_mps2', 'double', 'm/s^2', 'limit of the horizontal part of '
          'the feedback and of feedback plus feed-forward along the heading (the tilt the '
          'longitudinal cyclic reverses in time; <= total_mps2)', _SLOW, PRESET, lo=0.0,
          lo_open=True, hi=100.0),
    Param('priority.lateral_mps2', 'double', 'm/s^2', '... and across it (the lateral '
          'cyclic; <= total_mps2)', _SLOW, PRESET, lo=0.0, lo_open=True, hi=100.0),
    Param('priority.braking_mps2', 'double', 'm/s^2', 'the deceleration the horizontal '
          'position feedback counts on: the closing speed it asks from a position error '
          'beyond braking_mps2 (kd / kp)^2 is the one this deceleration stops from (linear '
          'within)', _SLOW, PRESET, lo=0.0, lo_open=True, hi=100.0),
    *_gains('heli_fast_ctrl', 'fast (attitude) loop'),
    Param('inversion', 'string', '-', 'the moment inversion: by the mapping (ndi, Eq. 29) or '
          'incremental, from the measured angular acceleration and actuator positions (indi: '
          'needs sensing estimated)', ('heli_fast_ctrl',), PRESET, choices=INVERSIONS,
          read_only=True),
    Param('indi.cyclic_lag_s', 'double', 's', "inversion indi: the rotor's moment lag "
          'behind the cyclic (flapping, 16 / (Lock number x rotor speed)), modelled in the '
          "synchronisation of the actuator positions with the measured acceleration; 0: none",
          ('heli_fast_ctrl',), PRESET, lo=0.0, hi=1.0, read_only=True),
    Param('indi.pedal_lead_ratio', 'double', '-', "inversion indi: the pedal's yaw moment "
          "with the tail rotor's inflow frozen over the settled one, modelled in the "
          "synchronisation as the collective's (heli_slow_ctrl); 1: none",
          ('heli_fast_ctrl',), PRESET, lo=0.1, hi=10.0, read_only=True),
    Param('indi.pedal_lead_time_s', 'double', 's', "inversion indi: that lead's tau, the "
          "tail rotor's inflow time constant; 0: none", ('heli_fast_ctrl',), PRESET, lo=0.0,
          hi=1.0, read_only=True),
    Param('indi.effectiveness_scale', 'double_array', '-', 'inversion indi: factors [roll, '
          "pitch, yaw] on the mapping's control effectiveness in the increments: the "
          'increments loop through the actuators diverges where the plant has more than twice '
          'the effectiveness used (> 1: room for a mapping that underestimates it, at the '
          'price of a slower inner loop where it does not)', ('heli_fast_ctrl',), PRESET,
          length=3, lo=0.1, hi=10.0, read_only=True),
    Param('indi.adaptation_gain', 'double', '-', 'inversion indi: the step of the per-axis '
          'estimate of the control effectiveness from the measurements (normalised LMS, '
          'heli_common.indi); 0: none, the effectiveness_scale fixed; > 0: it starts there',
          ('heli_fast_ctrl',), PRESET, lo=0.0, hi=1.0, read_only=True),
    Param('axes.enabled', 'bool', '-', 'per-axis attitude gains: roll, pitch and yaw pairs of '
          'their own (axes.kp, axes.kd) instead of gains.*', ('heli_fast_ctrl',), PRESET),
    Param('axes.kp', 'double_array', '1/s^2', 'per-axis proportional gains [roll, pitch, '
          'yaw] (axes.enabled)', ('heli_fast_ctrl',), PRESET, length=3, lo=0.0, lo_open=True,
          hi=1e4),
    Param('axes.kd', 'double_array', '1/s', 'per-axis derivative gains [roll, pitch, yaw] '
          '(axes.enabled)', ('heli_fast_ctrl',), PRESET, length=3, lo=0.0, lo_open=True,
          hi=1e3),
])


def params_of(node: str) -> dict[str, Param]:
    """The parameters a node declares, by name."""
    if node not in NODES:
        raise KeyError(f'unknown node {node!r}; known: {NODES}')
    return {p.name: p for p in PARAMS if node in p.nodes}


# -- rules that tie several parameters together ------------------------------------------
def _period_ns(values: dict, key: str, where: str) -> int:
    hz = values[key]
    ns = round(1e9 / hz)
    if abs(ns - 1e9 / hz) > 1e-6:
        raise ConfigError(f'{where}: {key}: {hz} Hz is not a whole number of nanoseconds '
                          'per period')
    return ns


def _rule_rates(values: dict, where: str) -> None:
    plant = _period_ns(values, 'rates.plant_hz', where)
    for key in ('rates.traj_hz', 'rates.slow_hz', 'rates.fast_hz'):
        if _period_ns(values, key, where) % plant:
            raise ConfigError(f'{where}: {key}: period must be a whole number of plant '
                              'periods')


def _rule_horizon(values: dict, where: str) -> None:
    span = (values['horizon_points'] - 1) * values['horizon_step_s']
    if span < 1.0 / values['rates.traj_hz'] - 1e-12:
        raise ConfigError(f'{where}: horizon_points: the horizon ({span:g} s) must span at '
                          'least one trajectory period')


def _rule_commands(values: dict, where: str) -> None:
    """A transition's speed must be within the envelope, as must its acceleration limits
    (their vector sum: the horizontal and vertical limits at once)."""
    for key in ('commands.speed_kt', 'commands.follow_speed_kt'):
        if values[key] > values['envelope.max_speed_kt']:
            raise ConfigError(f'{where}: {key}: {values[key]:g} kt is beyond '
                              f'envelope.max_speed_kt ({values["envelope.max_speed_kt"]:g} kt)')
    if values['commands.heading_track_kt'] <= values['commands.heading_free_kt']:
        raise ConfigError(f'{where}: commands.heading_track_kt: must be above '
                          'commands.heading_free_kt')
    a = math.hypot(values['limits.accel_h_mps2'], values['limits.accel_v_mps2'])
    if a > values['envelope.max_accel_mps2']:
        raise ConfigError(f'{where}: limits.accel_h_mps2: with limits.accel_v_mps2 it asks '
                          f'for {a:.2f} m/s^2, beyond envelope.max_accel_mps2 '
                          f'({values["envelope.max_accel_mps2"]:g} m/s^2)')


def _rule_sideslip(values: dict, where: str) -> None:
    if values['sideslip.track_speed_mps'] <= values['sideslip.free_speed_mps']:
        raise ConfigError(f'{where}: sideslip.track_speed_mps: must be above '
                          'sideslip.free_speed_mps')


def _rule_feedforward(values: dict, where: str) -> None:
    if values['attitude_feedforward'] and not values['accel_feedforward']:
        raise ConfigError(f'{where}: attitude_feedforward: needs accel_feedforward (the path '
                          'attitude is the one that flies the path acceleration)')


def _rule_integral(values: dict, where: str) -> None:
    """With the integral on (ki > 0) its bound and bands must be > 0; with ki = 0 they are
    not used (kept, so that the integral can be switched off and on with ki alone, one
    `ros2 param set` at a time)."""
    ki = values['integral.ki']
    for key in ('integral.limit_mps2', 'integral.band_m', 'integral.band_mps'):
        if ki > 0.0 and not values[key] > 0.0:
            raise ConfigError(f'{where}: {key}: must be > 0 when ki > 0 (integral on), got '
                              f'{values[key]} with ki = {ki}')


def _rule_priority(values: dict, where: str) -> None:
    if values['priority.enabled'] and not (
            values['priority.feedback_vertical_mps2'] <= values['priority.feedback_total_mps2']
            <= values['priority.total_mps2']):
        raise ConfigError(f'{where}: priority.feedback_vertical_mps2: need '
                          'feedback_vertical_mps2 <= feedback_total_mps2 <= total_mps2')
    for key in ('priority.longitudinal_mps2', 'priority.lateral_mps2'):
        if values['priority.enabled'] and values[key] > values['priority.total_mps2']:
            raise ConfigError(f'{where}: {key}: need <= total_mps2 '
                              f"({values['priority.total_mps2']}), got {values[key]}")


def _rule_gains(values: dict, where: str) -> None:
    """Every stored form must be a stable loop (the one in force, and the ones a change
    of gains.mode would take): kp, kd, zeta, omega_n > 0 by their ranges, and here the
    pole pair's real part < 0."""
    re = values['gains.poles'][0]
    if re >= 0.0:
        raise ConfigError(f'{where}: gains.poles: real part must be negative, got {re}')


def sampled_radius(kp: float, kd: float, ki: float, period_s: float) -> float:
    """Spectral radius of the loop s^2 + kd s + kp (+ ki / s) on a double integrator
    sampled with a zero-order hold at period_s [s]: the error e and its rate under the
    held acceleration u = -kp e - kd e_dot - ki z, with z += e period_s as the slow law
    integrates. Below 1: the sampled loop is stable (a necessary condition: the real loop
    has the rest of the plant and the other loop in it)."""
    import numpy as np
    T = period_s
    A = np.array([[1.0, T], [0.0, 1.0]])
    B = np.array([[0.5 * T * T], [T]])
    if ki > 0.0:
        A = np.block([[A, np.zeros((2, 1))], [np.array([[T, 0.0, 1.0]])]])
        B = np.vstack([B, [[0.0]]])
        K = np.array([[kp, kd, ki]])
    else:
        K = np.array([[kp, kd]])
    return float(max(abs(np.linalg.eigvals(A - B @ K))))


def _rule_sampled(values: dict, where: str) -> None:
    """Every stored loop must be stable as sampled at its node's rate, as _rule_gains has
    it for the continuous loop: the one in force and the ones a change of gains.mode (or,
    for the fast loop, of axes.enabled) would take; the slow loop with its integral."""
    slow = 'integral.ki' in values
    period = 1.0 / values['rates.slow_hz' if slow else 'rates.fast_hz']
    form = {'gains': 'gains.kd', 'poles': 'gains.poles', 'damping': 'gains.zeta'}
    pairs = [(key, *pd_gains(dict(values, **{'gains.mode': mode})))
             for mode, key in form.items()]
    if not slow:
        pairs += [(f'axes.kd[{i}] ({axis})', a, b) for i, (axis, a, b) in enumerate(
            zip(('roll', 'pitch', 'yaw'), values['axes.kp'], values['axes.kd']))]
    ki = values['integral.ki'] if slow else 0.0
    in_force = form[values['gains.mode']]
    if not slow and values['axes.enabled']:
        in_force = 'axes.kd'
    for key, a, b in pairs:
        r = sampled_radius(a, b, ki, period)
        if not r < 1.0:
            stored = '' if key.startswith(in_force) else (
                ' (a stored form, not the one in force: a change of gains.mode or '
                'axes.enabled would take it)')
            raise ConfigError(f'{where}: {key}: the loop kp {a:g}, kd {b:g}'
                              f'{f", ki {ki:g}" if ki else ""} is unstable sampled at '
                              f'{1.0 / period:g} Hz (discrete pole radius {r:.3g} >= 1)'
                              + stored)


def _rule_nav(values: dict, where: str) -> None:
    """The output low-pass must sit below the IMU's Nyquist frequency (half the plant
    rate: the IMU samples at it)."""
    nyquist = 0.5 * values['rates.plant_hz']
    if not values['accel_filter_hz'] < nyquist:
        raise ConfigError(f'{where}: accel_filter_hz: must be below half the IMU rate '
                          f'({nyquist:g} Hz), got {values["accel_filter_hz"]:g}')


class NeedsEstimatedSensing(ConfigError):
    """inversion: indi with sensing other than estimated (a command that can give the
    sensing says how)."""


def _rule_inversion(values: dict, where: str) -> None:
    """The incremental inversion flies on measured accelerations: only the navigation node
    publishes them (/heli/nav/accel)."""
    if values['inversion'] == 'indi' and values['sensing'] != 'estimated':
        raise NeedsEstimatedSensing(
            f'{where}: inversion: indi needs sensing: estimated (the measured angular '
            'acceleration and specific force of /heli/nav/accel come from the navigation '
            f'filter), got sensing {values["sensing"]!r}')


RULES: dict[str, tuple[Callable[[dict, str], None], ...]] = {
    'heli_traj': (_rule_rates, _rule_horizon, _rule_commands),
    'heli_plant': (_rule_rates,),
    'heli_nav': (_rule_rates, _rule_nav),
    'heli_slow_ctrl': (_rule_rates, _rule_nav, _rule_sideslip, _rule_feedforward, _rule_integral,
                       _rule_priority, _rule_gains, _rule_sampled, _rule_inversion),
    'heli_fast_ctrl': (_rule_rates, _rule_nav, _rule_gains, _rule_sampled, _rule_inversion),
    'heli_view': (),
}


def pd_gains(values: dict, where: str = 'parameters') -> tuple[float, float]:
    """(kp [1/s^2], kd [1/s]) of ``s^2 + kd s + kp`` from the ``gains.*`` values of the
    form ``gains.mode`` selects (Eqs. 24-25): ``gains`` kp, kd; ``poles`` the pair
    re +/- j im, re < 0; ``damping`` zeta, omega_n. The other forms' values are kept,
    not used. The values must have been checked (:func:`validate`: the stable-loop rule is
    written there)."""
    mode = values['gains.mode']
    if mode == 'gains':
        return values['gains.kp'], values['gains.kd']
    if mode == 'poles':
        re, im = values['gains.poles']
        return re * re + im * im, -2.0 * re
    zeta, wn = values['gains.zeta'], values['gains.omega_n']
    return wn * wn, 2.0 * zeta * wn


def validate(node: str, values: dict, where: str) -> dict:
    """Check a full set of a node's parameter values: each against its declaration, then
    the node's rules. Returns the values (arrays as tuples). A missing or unknown key,
    a wrong type or range, or a broken rule is one ConfigError naming ``where`` and
    the key."""
    decl = params_of(node)
    unknown = sorted(set(values) - set(decl))
    if unknown:
        raise ConfigError(f'{where}: {unknown[0]}: unknown parameter of {node} (misspelled?)')
    missing = [n for n in decl if n not in values]
    if missing:
        raise ConfigError(f'{where}: {missing[0]}: missing (every parameter of {node} needs '
                          'a value)')
    out = {n: decl[n].check(values[n], where) for n in decl}
    for rule in RULES[node]:
        rule(out, where)
    return out


# -- reading the files --------------------------------------------------------------------
def flatten(block: dict, prefix: str = '') -> dict:
    """A ``ros__parameters`` mapping as ROS flattens it: nested groups to dotted names."""
    out = {}
    for k, v in block.items():
        name = f'{prefix}{k}'
        if isinstance(v, dict):
            out.update(flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def _block(data: Any, path: str, node: str, required: bool = True) -> dict:
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: expected "NODE: ros__parameters: ..." mappings')
    check_top_level(path, data)
    if node not in data:
        if required:
            raise ConfigError(f'{path}: missing top-level key {node!r} (expected '
                              f'"{node}: ros__parameters: ...")')
        return {}
    b = data[node]
    if not isinstance(b, dict) or set(b) != {'ros__parameters'} or \
            not isinstance(b['ros__parameters'], dict):
        raise ConfigError(f'{path}: {node}: expected exactly "ros__parameters:" holding a '
                          'mapping')
    return flatten(b['ros__parameters'])


def preset_file(preset: str, cdir: Path | None = None) -> Path:
    """A preset given by name (``config/presets/NAME.yaml``) or as a .yaml file."""
    return named_file('preset', preset, cdir)


def load_node_parameters(node: str, preset: str | os.PathLike = 'default',
                         cdir: Path | None = None, overrides: dict | None = None) -> dict:
    """The parameter values of a node as its files give them: the ``/**`` and node blocks
    of ``heli.yaml``, and for a controller its block of the preset, checked (see
    :func:`validate`). These are the declared defaults of the node. overrides: values that
    replace the files' before the rules are checked (a command line's ``--sensing``), for
    the parameters the node declares."""
    cdir = config_dir() if cdir is None else Path(cdir)
    main = cdir / 'heli.yaml'
    data = load_yaml(main)
    shared = _block(data, str(main), '/**')
    decl = params_of(node)
    values, origin = {}, {}
    for name, v in shared.items():
        p = next((q for q in PARAMS if q.name == name), None)
        if p is None or p.home != SHARED:
            raise ConfigError(f'{main}: /**.{name}: unknown shared parameter (misspelled, or '
                              'it belongs in a node block?)')
        if node in p.nodes:
            values[name] = v
            origin[name] = f'{main}: /**'
    sources = [(main, _block(data, str(main), node, required=False), NODE)]
    pf = None
    if node in CONTROLLERS:
        pf = preset_file(os.fspath(preset), cdir)
        sources.append((pf, _block(load_yaml(pf), str(pf), node), PRESET))
    for path, block, home in sources:
        for name, v in block.items():
            if name not in decl or decl[name].home != home:
                raise ConfigError(f'{path}: {node}.{name}: unknown parameter of {node} here '
                                  '(misspelled, or it belongs in another file?)')
            values[name] = v
            origin[name] = f'{path}: {node}'
    for name in decl:
        if name not in values:
            home = {SHARED: f'{main}: /**', NODE: f'{main}: {node}',
                    PRESET: f'{pf}: {node}'}[decl[name].home]
            raise ConfigError(f'{home}: {name}: missing (every parameter of {node} needs a '
                              'value)')
    for name, v in (overrides or {}).items():
        if name in decl:
            values[name] = v
            origin[name] = 'the command line'
    for name, v in values.items():  # type and range, naming the file the value came from
        decl[name].check(v, origin[name])
    return validate(node, values, f'{main} + {pf}' if pf else str(main))


# -- the README's tables --------------------------------------------------------------------
def markdown_tables() -> str:
    """One table per file block: parameter, type, unit, range, nodes, description."""
    out = []
    groups: Iterable[tuple[str, Callable[[Param], bool]]] = (
        ('`config/heli.yaml`, `/**` (every node that declares them)',
         lambda p: p.home == SHARED),
        ('`config/heli.yaml`, the node blocks', lambda p: p.home == NODE),
        ('`config/presets/*.yaml` (`heli_slow_ctrl`, `heli_fast_ctrl`)',
         lambda p: p.home == PRESET),
    )
    short = {'heli_traj': 'traj', 'heli_slow_ctrl': 'slow', 'heli_fast_ctrl': 'fast',
             'heli_plant': 'plant', 'heli_nav': 'nav', 'heli_view': 'view'}
    for title, keep in groups:
        out += [f'{title}:', '', '| parameter | type | unit | range | nodes | description |',
                '|---|---|---|---|---|---|']
        for p in PARAMS:
            if keep(p):
                rest = [short[n] for n in p.nodes if n not in FLIGHT_NODES]
                nodes = ', '.join(['all'] + rest) if set(FLIGHT_NODES) <= set(p.nodes) \
                    else ', '.join(short[n] for n in p.nodes)
                ro = ' (read-only)' if p.read_only else ''
                out.append(f'| `{p.name}` | {p.kind} | {p.unit} | {p.range_text()} | '
                           f'{nodes} | {p.description}{ro} |')
        out.append('')
    return '\n'.join(out).rstrip('\n') + '\n'

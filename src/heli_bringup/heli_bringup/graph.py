"""Running the ROS 2 graph: the four nodes in one process (an executor) or as four OS
processes over DDS on localhost, with a monitor node that collects what they publish
and turns it into the same time histories and metrics as the batch simulator."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heli_analysis.metrics import attitude_in_effect, compute_metrics
from heli_analysis.navigation import rms_errors_from
from heli_analysis.runs import check_duration, check_path, commanded_path
from heli_analysis.settings import Settings, load_settings
from heli_analysis.verdict import note_state_gaps
from heli_common.config import ConfigError, config_dir
from heli_common.horizon import Horizon, HorizonPath
from heli_common.schema import AIR_DATA_MODES, SENSING_MODES
from heli_ros import convert, topics
from heli_view.node import SCENE_TOPICS, SceneEncoder

from .bag import BagWriteError

#: Set by a signal handler (heli fly): the spin loops stop at the next turn, outside any
#: callback, and the bag is closed. Raising from a handler inside rclpy's C++ is unsafe.
STOP = threading.Event()
#: the signal that set STOP (the exit status is 128 + it)
STOPPED_BY = [0]

NODE_EXECUTABLES = (('heli_traj', 'traj_node'), ('heli_slow_ctrl', 'slow_node'),
                    ('heli_fast_ctrl', 'fast_node'), ('heli_plant', 'plant_node'))
#: estimated sensing: the navigation node too (between the controllers and the plant)
NAV_EXECUTABLE = ('heli_nav', 'nav_node')


def node_executables(estimated: bool) -> tuple:
    """The graph's (package, executable) pairs, the plant last."""
    if not estimated:
        return NODE_EXECUTABLES
    return NODE_EXECUTABLES[:3] + (NAV_EXECUTABLE,) + NODE_EXECUTABLES[3:]


@dataclass(frozen=True)
class GraphResult:
    """What the monitor saw, aligned like the batch SimResult (n = steps).

    t (n,) [s]; x (n, 12) rigid-body states at t; att_cmd (n, 3) [rad] the commanded
    attitude in effect at t (metrics.attitude_in_effect); saturated (n, 4); x_final (12,)
    at t_final; wall_time_s [s]; counts: messages received per topic; x_est (n, 12) the
    navigation estimate at t (estimated sensing, lockstep; else None); horizons: the
    published horizons' first traj period (heli_common.horizon.Horizon, times as t);
    runtime_requests: commands the trajectory node received at run time (its status)."""

    t: np.ndarray
    x: np.ndarray
    att_cmd: np.ndarray
    u_cmd: np.ndarray
    saturated: np.ndarray
    x_final: np.ndarray
    t_final: float
    wall_time_s: float
    counts: dict
    x_est: np.ndarray | None = None
    horizons: list = dataclasses.field(default_factory=list)
    runtime_requests: int = 0
    commands_rejected: int = 0


def _type_name(typ) -> str:
    """'pkg/msg/Type' of an rclpy message class."""
    return f'{typ.__module__.split(".")[0]}/msg/{typ.__name__}'


def ros_args(settings_files: list[str], scenario: str, vehicle: str | None,
             mapping: str | None) -> list[str]:
    args = ['--ros-args']
    for f in settings_files:
        args += ['--params-file', f]
    args += ['-p', f'scenario:={scenario}']
    if vehicle:
        args += ['-p', f'vehicle_file:={Path(vehicle).resolve()}']
    if mapping:
        args += ['-p', f'mapping_vehicle_file:={Path(mapping).resolve()}']
    return args


#: What the graph runner's monitor waits for before it listens to /heli/state (and so
#: before the plant can start): a matched publisher on each other topic, /diagnostics from
#: the four nodes.
RUN_PUBLISHERS = {topics.PATH_TOPIC: 1, topics.ATTITUDE_CMD_TOPIC: 1, topics.CONTROLS_TOPIC: 1,
                  topics.ACTUATORS_TOPIC: 1, topics.AIR_DATA_TOPIC: 1, topics.CLOCK_TOPIC: 1,
                  topics.DIAGNOSTICS_TOPIC: 4}


def _run_publishers(realtime: bool, estimated: bool = False) -> dict:
    """RUN_PUBLISHERS; real time: no /clock (its own start, /heli/start, instead);
    estimated sensing: the sensors', the estimate's (/heli/state, from the navigation
    node) and /heli/nav/accel's publishers too, and /diagnostics from five nodes (the truth,
    /heli/truth, is then the topic the monitor listens to last)."""
    out = dict(RUN_PUBLISHERS)
    if realtime:
        del out[topics.CLOCK_TOPIC]
    if estimated:
        out.update({t: 1 for t in topics.SENSOR_TOPICS + (topics.STATE_TOPIC,
                                                           topics.NAV_ACCEL_TOPIC)})
        out[topics.DIAGNOSTICS_TOPIC] = 5
    return out


def plant_waits(observers: int = 0) -> list[str]:
    """The runner's plant starts once the slow loop, the fast loop, the monitor and
    ``observers`` more readers (a live view started for the flight) listen to its state."""
    return ['-p', f'heli_plant:wait_subscribers:={3 + observers}']


class _Monitor:
    """A node that takes every topic of the graph as published (raw CDR, reliable,
    keep-all), keeps what the metrics need (given the settings of the flight; decoded by
    run_decoder into preallocated grids) and, given a BagWriter, records everything.
    Without settings it only records (bounded memory).

    With ``wait_for`` ({topic: publishers}) it is the graph runner's monitor: it listens to
    /heli/state only once every other subscription is matched with that many publishers
    (``poll()``, called while spinning). The plant starts once its state has
    ``wait_subscribers`` matched readers, so it cannot start before the monitor listens to
    every topic (the topics are volatile: what is published before a reader is matched
    is not its). A topic goes into the bag with the QoS its publishers offer, as the
    graph reports them (what ``ros2 bag record`` records), when the monitor first sees a
    publisher or a message on it."""

    def __init__(self, context, bag=None, settings: Settings | None = None,
                 wait_for: dict | None = None, realtime: bool = False):
        from rclpy.node import Node
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.serialization import deserialize_message
        from rosidl_runtime_py.utilities import get_message

        from . import run_decoder as rd
        self.deserialize = deserialize_message
        self.bag = bag
        self.node = Node('heli_monitor', context=context)
        self.end_ns = None
        self.last_clock_ns = None
        self.grids = {}
        self.realtime = realtime
        self.start_ns = None  # real time: from /heli/start
        self.newest: dict[str, int] = {}  # real time: the newest state and actuator stamps
        #: time.perf_counter() when the first state came (the flight's wall time from it)
        self.first_state_wall = None
        self.rows = {}
        #: the published horizons (their first traj period) and the run-time requests the
        #: trajectory node reports (the path the metrics compare with, when it changed)
        self.keep_path = settings is not None
        self.horizons: list = []
        self.runtime_requests = self.commands_rejected = 0
        if settings is not None:
            step = settings.horizon_step_s
            self.horizon_keep = min(settings.horizon_points,
                                    int(math.ceil(settings.rates.traj_ns * 1e-9 / step)) + 2)
        estimated = settings is not None and settings.sensing == 'estimated'
        #: the true states' topic (/heli/truth with estimated sensing): the one listened to
        #: last (wait_for)
        self.truth_topic = topics.TRUTH_TOPIC if estimated else topics.STATE_TOPIC
        states = rd.states_kind(estimated)
        #: estimated sensing: the navigation node's topics, complete once stamped at the end
        self.ends = (topics.STATE_TOPIC, topics.NAV_ACCEL_TOPIC) if estimated else ()
        if settings is not None and realtime:  # stamps on no schedule: rows as they come
            r = settings.rates
            self.run_ns = r.steps(settings.scenario.duration_s) * r.plant_ns
            n = r.steps(settings.scenario.duration_s) + 1
            self.rows = {k.topic: rd.Rows(k, n * r.plant_ns // p) for k, p in
                         ((states, r.plant_ns), (rd.ATTITUDE_COMMANDS, r.slow_ns),
                          (rd.CONTROLS, r.fast_ns), (rd.ACTUATOR_SAMPLES, r.plant_ns))}
        elif settings is not None:
            r = settings.rates
            n = r.steps(settings.scenario.duration_s)
            self.end_ns = n * r.plant_ns
            # states at 0..end, actuator samples after each step, attitude commands and
            # controls at each slow and fast tick before the end
            if estimated:  # the estimate the controllers flew on, for its errors
                self.grids['estimates'] = rd.Grid(rd.ESTIMATES, n + 1, r.plant_ns)
            for grid in (rd.Grid(states, n + 1, r.plant_ns),
                         rd.Grid(rd.ACTUATOR_SAMPLES, n, r.plant_ns, first_ns=r.plant_ns),
                         rd.Grid(rd.ATTITUDE_COMMANDS, -(-self.end_ns // r.slow_ns), r.slow_ns),
                         rd.Grid(rd.CONTROLS, -(-self.end_ns // r.fast_ns), r.fast_ns)):
                self.grids[grid.kind.name] = grid
        self._keep = {g.kind.topic: g for g in self.grids.values()} or self.rows
        self._offered = {t: (get_message(n), q) for t, (n, q) in topics.GRAPH_TOPICS.items()}
        self._qos = lambda offered: QoSProfile(  # takes all a matched writer sends
            history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
            durability=offered.durability)
        self.subs = {}
        self.failure = None  # a BagWriteError met in a callback
        self.wait_for = dict(wait_for or {})
        #: the 3D scene written into the bag (heli_view): drawn from the true states
        self.scene = None if bag is None else SceneEncoder(
            settings.scenario if settings is not None else None)
        if self.scene is not None:
            self.scene.drawn_topic = self.truth_topic
        if settings is not None and not realtime:
            del self._offered[topics.START_TOPIC]  # a lockstep flight has none
        if settings is not None and not estimated:  # an ideal flight has no sensors
            for t in (topics.TRUTH_TOPIC, topics.NAV_ACCEL_TOPIC) + topics.SENSOR_TOPICS:
                del self._offered[t]
        for topic in self._offered:
            if topic != self.truth_topic or not self.wait_for:
                self._subscribe(topic)

    def _subscribe(self, topic: str) -> None:
        typ, offered = self._offered[topic]
        self.subs[topic] = self.node.create_subscription(
            typ, topic, self._raw(topic, typ, self._keep.get(topic)), self._qos(offered), raw=True)

    @property
    def listening(self) -> bool:
        """Whether the monitor listens to every topic (the true states' included)."""
        return self.truth_topic in self.subs

    def poll(self) -> bool:
        """Register topics whose publishers are matched into the bag, and (the runner's
        monitor) subscribe to /heli/state once every other topic has its publishers.
        Returns ``listening``. Raises the BagWriteError of a recording that failed."""
        if self.failure is not None:
            raise self.failure
        if not self.listening and all(self.subs[t].get_publisher_count() >= n
                                      for t, n in self.wait_for.items()):
            for t in self.subs:
                self._register(t)
            self._subscribe(self.truth_topic)
            self._register(self.truth_topic)
        if self.bag is not None and self.listening and len(self.bag.topics) < len(self.subs):
            for t, sub in self.subs.items():
                if sub.get_publisher_count() >= 1:
                    self._register(t)
        return self.listening

    def _register(self, topic: str) -> None:
        """The topic into the bag with its publishers' offered QoS (one profile each, as
        the graph reports them; the declared profile if none is listed yet)."""
        if self.bag is None or topic in self.bag.topics:
            return
        typ, offered = self._offered[topic]
        listed = [i.qos_profile for i in self.node.get_publishers_info_by_topic(topic)]
        self.bag.add_topic(topic, _type_name(typ), listed or [offered])

    def _raw(self, topic, typ, grid):
        def cb(data: bytes):
            m = self.deserialize(data, typ)
            t = convert.from_stamp(m.clock if topic == topics.CLOCK_TOPIC else
                                   m.stamp if topic == topics.START_TOPIC else m.header.stamp)
            if topic == topics.CLOCK_TOPIC:
                self.last_clock_ns = t if self.last_clock_ns is None else \
                    max(t, self.last_clock_ns)
            elif topic == topics.START_TOPIC and self.start_ns is None:
                self.start_ns = t
            elif topic in (self.truth_topic, topics.ACTUATORS_TOPIC) or topic in self.ends:
                self.newest[topic] = max(t, self.newest.get(topic, t))
            if topic == self.truth_topic and self.first_state_wall is None:
                self.first_state_wall = time.perf_counter()
            if self.bag is not None and self.failure is None:
                try:  # (raised from a callback, rclpy would log a FATAL and a traceback)
                    if topic not in self.bag.topics:
                        self._register(topic)
                    self.bag.write(topic, t, data)
                except BagWriteError as exc:
                    self.failure = exc  # raised by poll(), outside the executor
            if grid is not None:
                grid.take(m)
            if self.keep_path and topic == topics.PATH_TOPIC:
                self._keep_horizon(m)
            elif topic == topics.TRAJ_STATUS_TOPIC:
                kv = convert.status_values(m)
                self.runtime_requests = max(self.runtime_requests,
                                            int(kv.get('runtime_requests') or 0))
                self.commands_rejected = max(self.commands_rejected,
                                             int(kv.get('rejected') or 0))
            if self.scene is not None and self.failure is None and topic in (
                    topics.TRUTH_TOPIC, topics.STATE_TOPIC, topics.PATH_TOPIC):
                self._draw(topic, t, m)
        return cb

    def _keep_horizon(self, m) -> None:
        """A horizon's first traj period (what the slow loop reads of it before the next),
        its times from the flight's start."""
        epoch = (self.start_ns or 0) if self.realtime else 0
        try:
            _, times, p, v, a, psi = convert.msg_to_horizon_arrays(m, epoch)
        except convert.MessageError:
            return  # (the slow loop rejects it too; the nodes' diagnostics say so)
        k = self.horizon_keep
        self.horizons.append(Horizon(times[:k], p[:k], v[:k], a[:k], psi[:k]))

    def _draw(self, topic: str, t: int, m) -> None:
        """The scene's messages of a state or path into the bag (SceneEncoder.on_message:
        the true states draw the aircraft)."""
        try:
            for topic_out, t_out, data in self.scene.on_message(topic, t, m):
                if topic_out not in self.bag.topics:
                    typ, qos = SCENE_TOPICS[topic_out]
                    self.bag.add_topic(topic_out, typ, qos)
                self.bag.write(topic_out, t_out, data)
        except BagWriteError as exc:
            self.failure = exc

    @property
    def state_count(self) -> int:
        """States received so far (a stalled graph's measure of progress)."""
        return self.rows[self.truth_topic].n if self.realtime else self.grids['states'].count

    def missing(self) -> dict[str, list[int]]:
        """Stamps [ns] not (yet) received, per kind, of every sample the metrics need."""
        return {what: g.missing() for what, g in self.grids.items() if not g.full()}

    def complete(self) -> bool:
        """Every sample the metrics need, and the final /clock tick, have arrived (the
        processes' topics come by different paths: the last state can arrive before the
        last controls). Real time: the state and the actuator sample stamped at the end
        have arrived (the controls and commands of the last ticks do not decide the
        metrics: the state's last step is paired with that actuator sample)."""
        if self.realtime:
            end = None if self.start_ns is None else self.start_ns + self.run_ns
            return end is not None and all(self.newest.get(t, -1) >= end for t in (
                self.truth_topic, topics.ACTUATORS_TOPIC) + self.ends)
        return (self.last_clock_ns is not None and self.last_clock_ns >= self.end_ns
                and all(g.full() for g in self.grids.values())
                and all(self.newest.get(t, -1) >= self.end_ns for t in self.ends))

    def result(self, settings: Settings, wall: float) -> GraphResult:
        from . import run_decoder as rd
        if self.realtime:
            return self._result_real_time(settings, wall)
        r = settings.rates
        n = r.steps(settings.scenario.duration_s)
        for what, g in self.grids.items():
            if g.off_grid:
                raise RuntimeError(f'the monitor got {g.off_grid} {what} stamped off their '
                                   'rate grid: the lockstep schedule is broken')
        for what, gone in self.missing().items():
            raise RuntimeError(f'the monitor missed {len(gone)} {what} (first at '
                               f'{gone[0] * 1e-9:.3f} s): the metrics would be wrong')
        t_ns = np.arange(n, dtype=np.int64) * r.plant_ns
        g = self.grids
        c = g['attitude commands'].values
        att = attitude_in_effect(t_ns, r.fast_ns, np.arange(len(c), dtype=np.int64) * r.slow_ns,
                                 c[:, rd.ATTITUDE], c[:, rd.ATTITUDE_RATE],
                                 c[:, rd.ATTITUDE_ACCEL])
        ucmd = g['controls'].values[t_ns // r.fast_ns]
        saturated = g['actuator samples'].values[:, rd.SATURATED] > 0.5
        counts = {'state': g['states'].count, 'attitude_cmd': g['attitude commands'].count,
                  'controls': g['controls'].count, 'actuators': g['actuator samples'].count}
        x_est = g['estimates'].values[:n, :12].copy() if 'estimates' in g else None
        return GraphResult(t_ns * 1e-9, g['states'].values[:n].copy(), att.copy(), ucmd.copy(),
                           saturated, g['states'].values[n].copy(), n * r.plant_dt, wall, counts,
                           x_est, self.horizons, self.runtime_requests,
                           self.commands_rejected)


    def _result_real_time(self, settings: Settings, wall: float) -> GraphResult:
        from . import run_decoder as rd
        if self.start_ns is None:
            raise RuntimeError('the monitor got no /heli/start: the plant never started')
        r = settings.rates
        run = rd.assemble_real_time(self.rows, self.start_ns, self.start_ns + self.run_ns,
                                    r.plant_ns)
        counts = {'state': self.rows[self.truth_topic].n,
                  'attitude_cmd': self.rows[topics.ATTITUDE_CMD_TOPIC].n,
                  'controls': self.rows[topics.CONTROLS_TOPIC].n,
                  'actuators': self.rows[topics.ACTUATORS_TOPIC].n,
                  'state_gaps': run.gaps, 'max_state_gap_s': run.max_gap_ns * 1e-9,
                  'unpaired_states': run.unpaired}
        c_t, c = self.rows[topics.CONTROLS_TOPIC].sorted()
        ucmd = c[np.maximum(np.searchsorted(c_t, run.t_ns, side='right') - 1, 0)] \
            if len(c_t) else np.full((len(run.t_ns), 4), np.nan)
        return GraphResult((run.t_ns - self.start_ns) * 1e-9, run.x, run.att, ucmd,
                           run.saturated, run.x_final, (run.t_final_ns - self.start_ns) * 1e-9,
                           wall, counts, None, self.horizons, self.runtime_requests,
                           self.commands_rejected)


def init_context(domain_id: int, args: list[str]):
    """A fresh rclpy context on a domain, discovery kept on this machine."""
    import rclpy
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=args, domain_id=domain_id)
    return ctx


def teardown(executor, nodes, ctx) -> None:
    """Executor, nodes and context down, in that order (the Jazzy demos' finally)."""
    import rclpy
    if executor is not None:
        executor.shutdown()
    for n in nodes:
        n.destroy_node()
    rclpy.try_shutdown(context=ctx)


def run_graph(scenario: str, preset: str = 'default', vehicle: str | None = None,
              mapping: str | None = None, processes: bool = False, domain_id: int | None = None,
              executor: str = 'events', timeout_s: float = 60.0,
              duration_s: float | None = None, bag_dir: Path | None = None,
              air_data: str | None = None, realtime: bool = False,
              stagger_s: float = 0.0, sensing: str | None = None,
              observers: int = 0) -> tuple[GraphResult, dict, Settings]:
    """Fly a scenario through the node graph in lockstep (or, realtime, on wall clocks:
    the plant starts once the graph is ready, heli_plant.node) for its duration (or
    duration_s [s]); returns (result, metrics, settings). Real time adds to the
    result's counts the state gaps (the plant fell behind, or states were lost). With
    bag_dir, every topic is recorded there as a rosbag2 (MCAP) bag, closed even when the
    flight is interrupted. The run fails when no new state arrives for timeout_s [s] of
    wall time (a stalled graph). air_data: 'measured' or 'steady_wind' instead of the
    configured mode. stagger_s (processes): start the nodes one by one, plant first and
    trajectory last, that far apart [s]. sensing: 'ideal' or 'estimated' instead of the
    configured mode (estimated: the navigation node joins the graph). observers: readers
    of the state besides the runner's (a live view started for the flight) the plant waits
    for, so that they get the flight from its start."""
    if sensing is not None and sensing not in SENSING_MODES:
        raise ConfigError(f'sensing: expected one of {list(SENSING_MODES)}, got {sensing!r}')
    settings = load_settings(scenario, preset, vehicle, mapping, sensing=sensing)
    settings = settings.with_duration(duration_s)
    if air_data is not None:
        if air_data not in AIR_DATA_MODES:
            raise ConfigError(f'air_data: expected one of {list(AIR_DATA_MODES)}, '
                              f'got {air_data!r}')
        settings = dataclasses.replace(settings, air_data=air_data)
    check_duration(settings)  # before flying: a flight shorter than the settling time,
    check_path(settings)      # a path into the ground
    from heli_plant.model import SimulatedPlant  # ... and a start it cannot fly (on the
    SimulatedPlant(settings.scenario, settings.plant, settings.rotor,  # ground, no trim)
                   settings.rates.plant_dt)
    cdir = config_dir()
    pfile = preset if preset.endswith('.yaml') else str(cdir / 'presets' / f'{preset}.yaml')
    args = ros_args([str(cdir / 'heli.yaml'), pfile], scenario, vehicle, mapping)
    args += ['-p', f'heli_plant:duration_s:={settings.scenario.duration_s}',
             '-p', f'air_data:={settings.air_data}', '-p', f'sensing:={settings.sensing}']
    if realtime:
        args += ['-p', 'lockstep:=false']
    if domain_id is None:
        domain_id = int(os.environ.get('ROS_DOMAIN_ID', '0'))
    from .bag import BagWriter
    bag = BagWriter(bag_dir) if bag_dir is not None else None
    if bag is not None:
        sc = settings.scenario
        bag.set_run_info({
            'scenario': sc.name, 'scenario_file': str(sc.source),
            'settle_time_s': repr(sc.settle_time_s),
            'ground_alt_m': repr(sc.ground_alt_m),
            'ground_clearance_m': repr(ground_clearance(settings)),
            'mte': sc.mte or '', 'steady_wind_ned_mps': json.dumps(list(sc.wind.steady_N)),
            'preset': settings.preset, 'vehicle': settings.plant.name,
            # the files the controllers' mapping came from (replay-controllers needs them;
            # empty: heli.yaml's)
            'vehicle_file': str(Path(vehicle).resolve()) if vehicle else '',
            'mapping_vehicle_file': str(Path(mapping).resolve()) if mapping else '',
            'plant_model': 'rotor' if settings.rotor is not None else 'tman',
            'mapping_vehicle': settings.mapping.name, 'air_data': settings.air_data,
            'sensing': settings.sensing,
            'sensors': settings.sensors.name if settings.sensing == 'estimated' else '',
            'control_limits_rad': json.dumps([list(settings.plant.u_min),
                                              list(settings.plant.u_max)]),
            'run': 'four processes' if processes else f'one process, {executor} executor',
            'clock': 'real time' if realtime else 'lockstep'})
    try:
        if processes:
            res = _run_processes(settings, args, domain_id, timeout_s, bag=bag,
                                 realtime=realtime, stagger_s=stagger_s, observers=observers)
        else:
            res = _run_in_process(settings, args, domain_id, executor, timeout_s, bag=bag,
                                  realtime=realtime, observers=observers)
        if bag is not None and bag.failed:  # failed in the last messages
            raise BagWriteError(bag.failed)
        if bag is not None:
            bag.custom_data['wall_time_s'] = repr(res.wall_time_s)
    finally:
        if bag is not None:
            bag.close()
    return res, graph_metrics(res, settings, realtime), settings


def graph_metrics(res: GraphResult, settings: Settings, realtime: bool = False) -> dict:
    """The metrics of a graph run against the scenario's path (real time: from the
    plant's start, with the state gaps)."""
    sc = settings.scenario
    # the path the user asked for: the scenario's (its commands scheduled), or, when the
    # trajectory node took commands at run time, the horizons it published
    path = HorizonPath(res.horizons) if res.runtime_requests and res.horizons else \
        commanded_path(settings)
    metrics = compute_metrics(res.t, res.x, res.att_cmd, res.saturated, path,
                              sc.settle_time_s, res.t_final, res.wall_time_s, sc.ground_alt_m,
                              ground_clearance(settings), None,
                              None if isinstance(path, HorizonPath) else sc.mte,
                              sc.wind.steady_N)
    if res.x_est is not None:  # estimated sensing: the estimate's errors (the counts of
        # rejected samples and the NEES are the batch simulator's: heli sim --sensing)
        metrics.update(rms_errors_from(res.t, res.x, res.x_est, sc.settle_time_s))
    metrics['path_source'] = ('published horizons (run-time requests: '
                              f'{res.runtime_requests})' if isinstance(path, HorizonPath)
                              else 'scenario')
    if isinstance(path, HorizonPath) and sc.mte:  # the task element is no longer flown
        metrics['mte'] = f'{sc.mte}: not graded (the path changed at run time)'
    metrics['commands_rejected'] = res.commands_rejected
    if realtime:  # what real time adds: the plant fell behind, or states were lost
        note_state_gaps(metrics, res.counts['state_gaps'], res.counts['max_state_gap_s'])
    return metrics


def ground_clearance(settings) -> float:
    """The plant's cg height above its skids [m] (heli_plant.model.SimulatedPlant)."""
    return 0.0 if settings.rotor is None else settings.rotor.skid_height_m


def _spin_until(executor, done, timeout_s: float, what: str, progress):
    """Spin until done(); fail when progress() (the monitor's state count) has not moved
    for timeout_s of wall time: a stalled graph, however long the flight."""
    last, t_last = progress(), time.monotonic()
    while not done():
        if STOP.is_set():
            raise KeyboardInterrupt
        executor.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if progress() != last:
            last, t_last = progress(), now
        elif now - t_last > timeout_s:
            raise TimeoutError(f'{what} made no progress for {timeout_s} s of wall time '
                               f'(stuck after {last} states)')


def _run_in_process(settings, args, domain_id, executor_kind, timeout_s, bag=None,
                    realtime=False, observers: int = 0) -> GraphResult:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor

    from heli_fast_ctrl.node import FastNode
    from heli_plant.node import PlantNode
    from heli_slow_ctrl.node import SlowNode
    from heli_traj.node import TrajNode
    ctx = init_context(domain_id, list(args) + plant_waits(observers))
    nodes = []
    ex = None
    try:
        estimated = settings.sensing == 'estimated'
        monitor = _Monitor(ctx, bag, settings, wait_for=_run_publishers(realtime, estimated),
                           realtime=realtime)
        nodes.append(monitor.node)
        for cls in (TrajNode, SlowNode, FastNode):
            nodes.append(cls(context=ctx))
        if estimated:
            from heli_nav.node import NavNode
            nodes.append(NavNode(context=ctx))
        plant = PlantNode(context=ctx)
        nodes.append(plant)
        ex = (EventsExecutor if executor_kind == 'events' else SingleThreadedExecutor)(context=ctx)
        for n in nodes:
            ex.add_node(n)
        wall0 = time.perf_counter()
        # (one process: the monitor's subscriptions are matched at once, at the first poll)
        _spin_until(ex, lambda: monitor.poll() and (plant.finished or plant.failed), timeout_s,
                    'the graph', lambda: monitor.state_count)
        wall = time.perf_counter() - (monitor.first_state_wall or wall0)
        if plant.failed:
            raise RuntimeError(f'the plant stopped: {plant.failed}')
        # let the monitor take the last messages
        t_last = time.monotonic()
        while not monitor.complete() and time.monotonic() - t_last < DRAIN_S:
            ex.spin_once(timeout_sec=0.01)
        return monitor.result(settings, wall)
    finally:
        teardown(ex, nodes, ctx)


#: wall time [s] the runner waits, after the plant has finished, for its last samples
DRAIN_S = 5.0


def _missing_text(monitor) -> str:
    if monitor.realtime:
        newest = monitor.newest.get(monitor.truth_topic, 0)
        return (f'the last state is stamped {newest * 1e-9:.3f} s, the run ends at '
                f'{((monitor.start_ns or 0) + monitor.run_ns) * 1e-9:.3f} s')
    return '; '.join(f'{len(gone)} {what}' for what, gone in monitor.missing().items()) or \
        'the last /clock tick'


def _tail(path: Path, lines: int = 15) -> str:
    try:
        return '\n'.join(path.read_text(errors='replace').splitlines()[-lines:])
    except OSError:
        return ''


def _run_processes(settings, args, domain_id, timeout_s, log_dir: Path | None = None,
                   bag=None, realtime=False, stagger_s: float = 0.0,
                   observers: int = 0) -> GraphResult:
    """The four nodes as processes; stagger_s > 0: started one by one in reverse order
    (plant first, trajectory last), stagger_s [s] of wall time apart."""
    import tempfile

    from rclpy.executors import SingleThreadedExecutor

    from heli_ros.loop_node import PARENT_ENV
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1', **{PARENT_ENV: str(os.getpid())})
    bindir = Path(sys.executable).parent
    log_dir = Path(tempfile.mkdtemp(prefix='heli-graph-')) if log_dir is None else log_dir
    log_dir.mkdir(parents=True, exist_ok=True)
    procs, logs = [], []
    ctx = init_context(domain_id, args)
    monitor = None
    ex = None
    try:
        estimated = settings.sensing == 'estimated'
        monitor = _Monitor(ctx, bag, settings, wait_for=_run_publishers(realtime, estimated),
                           realtime=realtime)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(monitor.node)
        plant_args = list(args) + plant_waits(observers)
        order = node_executables(estimated)
        order = order if stagger_s <= 0 else order[::-1]
        for k, (pkg, exe) in enumerate(order):
            if k and stagger_s > 0:  # one by one, as a user with `ros2 run` would
                t_next = time.monotonic() + stagger_s
                while time.monotonic() < t_next:
                    ex.spin_once(timeout_sec=0.02)
                    monitor.poll()
            cmd = [str(bindir / exe)] + (plant_args if pkg == 'heli_plant' else args)
            logs.append(log_dir / f'{pkg}.log')
            with open(logs[-1], 'w') as log:  # a file, never an undrained pipe
                procs.append(subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT))
        wall0 = time.perf_counter()
        finished = [None]  # when the plant process exited, done

        def done():
            monitor.poll()
            if monitor.complete():
                return True
            for p, log in zip(procs, logs):
                if p.poll() is None:
                    continue
                if log.stem == 'heli_plant' and p.returncode == 0:
                    # finished: its last samples may still be on the way to the monitor
                    finished[0] = finished[0] or time.monotonic()
                    if time.monotonic() - finished[0] < DRAIN_S:
                        continue
                    raise RuntimeError(f'the plant finished, but {DRAIN_S} s later the '
                                       f'monitor still misses samples: '
                                       f'{_missing_text(monitor)}; node logs in {log_dir}')
                raise RuntimeError(f'{log.stem} exited early ({p.returncode}); its log '
                                   f'{log}:\n{_tail(log)}')
            return False
        try:
            _spin_until(ex, done, timeout_s, 'the graph (processes)',
                        lambda: monitor.state_count)
        except TimeoutError as exc:
            raise TimeoutError(f'{exc}; node logs in {log_dir}:\n' + '\n'.join(
                f'--- {log.stem}\n{_tail(log, 5)}' for log in logs)) from None
        wall = time.perf_counter() - (monitor.first_state_wall or wall0)
        return monitor.result(settings, wall)
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        teardown(ex, [monitor.node] if monitor is not None else [], ctx)


def record(bag_dir: Path, domain_id: int | None = None, duration_s: float | None = None) -> dict:
    """A standalone recorder (like ``ros2 bag record``): join whatever graph runs on the
    domain, lockstep or real time, and record its topics into a new bag until SIGINT /
    SIGTERM (``STOP``) or ``duration_s`` of wall time. Returns the counts per topic.

    The topics are volatile: it records everything a writer publishes once it has matched
    the recorder, from the current sample on. Started before a lockstep graph, it is
    matched before the start by every node that has discovered it by then (the nodes'
    start barrier waits for every reader the graph lists, but never for an observer
    alone; heli_ros.start); a participant that joins a running one may take up to 3 s to
    discover it, so the bag may begin a little after sim time 0."""
    from rclpy.executors import SingleThreadedExecutor

    from .bag import BagWriter
    domain_id = int(os.environ.get('ROS_DOMAIN_ID', '0')) if domain_id is None else domain_id
    bag = BagWriter(bag_dir)
    bag.set_run_info({'recorder': 'heli record', 'domain_id': str(domain_id)})
    ctx = init_context(domain_id, ['--ros-args'])
    monitor = _Monitor(ctx, bag)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(monitor.node)
    t0 = time.monotonic()
    try:
        while not STOP.is_set() and (duration_s is None or time.monotonic() - t0 < duration_s):
            ex.spin_once(timeout_sec=0.05)
            monitor.poll()
    finally:
        teardown(ex, [monitor.node], ctx)
        bag.close()
    return {t: c['count'] for t, c in bag.topics.items()}

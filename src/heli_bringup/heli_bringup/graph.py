"""Running the ROS 2 graph: the four nodes in one process (an executor) or as four OS
processes over DDS on localhost, with a monitor node that collects what they publish
and turns it into the same time histories and metrics as the batch simulator."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from heli_plant.config import config_dir

from .metrics import compute_metrics
from .settings import Settings, load_settings

#: Set by a signal handler (heli fly): the spin loops stop at the next turn, outside any
#: callback, and the bag is closed. Raising from a handler inside rclpy's C++ is unsafe.
STOP = threading.Event()

NODE_EXECUTABLES = (('heli_traj', 'traj_node'), ('heli_slow_ctrl', 'slow_node'),
                    ('heli_fast_ctrl', 'fast_node'), ('heli_plant', 'plant_node'))


@dataclass(frozen=True)
class GraphResult:
    """What the monitor saw, aligned like the batch SimResult (n = steps).

    t (n,) [s]; x (n, 12) rigid-body states at t; att_cmd (n, 3) [rad] the slow
    command held at t; saturated (n, 4); x_final (12,) at t_final; wall_time_s [s];
    counts: messages received per topic."""

    t: np.ndarray
    x: np.ndarray
    att_cmd: np.ndarray
    u_cmd: np.ndarray
    saturated: np.ndarray
    x_final: np.ndarray
    t_final: float
    wall_time_s: float
    counts: dict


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


class _Monitor:
    """A node that takes every topic of the graph as published (raw CDR, reliable,
    keep-all), keeps what the metrics need and, given a BagWriter, records everything."""

    def __init__(self, context, bag=None, keep_arrays: bool = True):
        from rclpy.node import Node
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.serialization import deserialize_message
        from rosgraph_msgs.msg import Clock as ClockMsg

        from heli_plant import ros_io
        self.ros_io = ros_io
        self.deserialize = deserialize_message
        self.bag = bag
        self.keep_arrays = keep_arrays  # False for a pure recorder: memory stays bounded
        self.node = Node('heli_monitor', context=context)
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.states, self.cmds, self.acts, self.controls = {}, {}, {}, {}
        self.clocks: set[int] = set()
        topics = [
            (ros_io.STATE_TOPIC, ros_io.Odometry, ros_io.LOCKSTEP_QOS, self._state),
            (ros_io.PATH_TOPIC, ros_io.MultiDOFJointTrajectory, ros_io.LOCKSTEP_QOS, None),
            (ros_io.ATTITUDE_CMD_TOPIC, ros_io.JointState, ros_io.LOCKSTEP_QOS, self._cmd),
            (ros_io.CONTROLS_TOPIC, ros_io.JointState, ros_io.LOCKSTEP_QOS, self._ctl),
            ('/heli/actuators', ros_io.JointState, ros_io.LOCKSTEP_QOS, self._act),
            (ros_io.DIAGNOSTICS_TOPIC, ros_io.DiagnosticArray, ros_io.DIAGNOSTICS_QOS, None),
            ('/clock', ClockMsg, ros_io.CLOCK_QOS, None),
        ]
        for topic, typ, offered, keep in topics:
            if bag is not None:
                bag.add_topic(topic, _type_name(typ), offered)
            sub_qos = qos if offered.durability == DurabilityPolicy.TRANSIENT_LOCAL else \
                QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
            self.node.create_subscription(typ, topic, self._raw(topic, typ, keep), sub_qos, raw=True)

    def _raw(self, topic, typ, keep):
        def cb(data: bytes):
            m = self.deserialize(data, typ)
            t = self.ros_io.from_stamp(m.clock if topic == '/clock' else m.header.stamp)
            if topic == '/clock':
                self.clocks.add(t)
            if self.bag is not None:
                self.bag.write(topic, t, data)
            if keep is not None and self.keep_arrays:
                keep(m)
        return cb

    def _state(self, m):
        t, x = self.ros_io.msg_to_state(m)
        self.states[t] = x

    def _cmd(self, m):
        t, v = self.ros_io.named_values(m, self.ros_io.ATTITUDE_CMD_NAMES)
        self.cmds[t] = v

    def _act(self, m):
        self.acts[self.ros_io.from_stamp(m.header.stamp)] = [e > 0.5 for e in m.effort]

    def _ctl(self, m):
        t, u = self.ros_io.msg_to_controls(m)
        self.controls[t] = u

    def missing(self, settings: Settings) -> dict[str, list[int]]:
        """Stamps [ns] not (yet) received, per kind, of every sample the metrics need:
        states at 0..end, actuator samples after each step, attitude commands and controls
        at each slow and fast tick before the end."""
        r = settings.rates
        end = r.steps(settings.scenario.duration_s) * r.plant_ns
        expect = (('states', self.states, range(0, end + 1, r.plant_ns)),
                  ('actuator samples', self.acts, range(r.plant_ns, end + 1, r.plant_ns)),
                  ('attitude commands', self.cmds, range(0, end, r.slow_ns)),
                  ('controls', self.controls, range(0, end, r.fast_ns)))
        out = {}
        for what, have, stamps in expect:
            gone = [t for t in stamps if t not in have]
            if gone:
                out[what] = gone
        return out

    def complete(self, settings: Settings) -> bool:
        """Every sample the metrics need, and the final /clock tick, have arrived (the
        processes' topics come by different paths: the last state can arrive before the
        last controls)."""
        r = settings.rates
        end = r.steps(settings.scenario.duration_s) * r.plant_ns
        return end in self.clocks and not self.missing(settings)

    def result(self, settings: Settings, wall: float) -> GraphResult:
        r = settings.rates
        n = r.steps(settings.scenario.duration_s)
        t_ns = np.arange(n) * r.plant_ns
        for what, gone in self.missing(settings).items():
            raise RuntimeError(f'the monitor missed {len(gone)} {what} (first at '
                               f'{gone[0] * 1e-9:.3f} s): the metrics would be wrong')
        cmd_t = np.array(sorted(self.cmds))
        ctl_t = np.array(sorted(self.controls))
        att, ucmd, sat = [], [], []
        for t in t_ns:
            att.append(self.cmds[int(cmd_t[np.searchsorted(cmd_t, t, side='right') - 1])][0:3])
            ucmd.append(self.controls[int(ctl_t[np.searchsorted(ctl_t, t, side='right') - 1])])
            sat.append(self.acts[int(t + r.plant_ns)])
        counts = {'state': len(self.states), 'attitude_cmd': len(self.cmds),
                  'controls': len(self.controls), 'actuators': len(self.acts)}
        return GraphResult(t_ns * 1e-9, np.array([self.states[int(t)] for t in t_ns]),
                           np.array(att), np.array(ucmd), np.array(sat, dtype=bool),
                           self.states[n * r.plant_ns], n * r.plant_dt, wall, counts)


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
              executor: str = 'events', timeout_s: float = 600.0,
              duration_s: float | None = None,
              bag_dir: Path | None = None) -> tuple[GraphResult, dict, Settings]:
    """Fly a scenario through the node graph in lockstep for its duration (or duration_s
    [s]); returns (result, metrics, settings). With bag_dir, every topic is recorded
    there as a rosbag2 (MCAP) bag, closed even when the flight is interrupted."""
    settings = load_settings(scenario, preset, vehicle, mapping)
    if duration_s is not None:
        settings = replace(settings, scenario=replace(settings.scenario, duration_s=float(duration_s)))
    cdir = config_dir()
    pfile = preset if preset.endswith('.yaml') else str(cdir / 'presets' / f'{preset}.yaml')
    args = ros_args([str(cdir / 'heli.yaml'), pfile], scenario, vehicle, mapping)
    args += ['-p', f'heli_plant:duration_s:={settings.scenario.duration_s}']
    if domain_id is None:
        domain_id = int(os.environ.get('ROS_DOMAIN_ID', '0'))
    from .bag import BagWriter
    bag = BagWriter(bag_dir) if bag_dir is not None else None
    if bag is not None:
        sc = settings.scenario
        bag.set_run_info({
            'scenario': sc.name, 'scenario_file': str(sc.source), 'settle_time_s': repr(sc.settle_time_s),
            'preset': settings.preset, 'vehicle': settings.plant.name,
            'mapping_vehicle': settings.mapping.name,
            'control_limits_rad': json.dumps([list(settings.plant.u_min), list(settings.plant.u_max)]),
            'run': 'four processes' if processes else f'one process, {executor} executor'})
    try:
        if processes:
            res = _run_processes(settings, args, domain_id, timeout_s, bag=bag)
        else:
            res = _run_in_process(settings, args, domain_id, executor, timeout_s, bag=bag)
        if bag is not None:
            bag.custom_data['wall_time_s'] = repr(res.wall_time_s)
    finally:
        if bag is not None:
            bag.close()
    sc = settings.scenario
    metrics = compute_metrics(res.t, res.x, res.att_cmd, res.saturated, sc.path(),
                              sc.settle_time_s, res.t_final, res.wall_time_s)
    return res, metrics, settings


def _spin_until(executor, done, timeout_s: float, what: str):
    t0 = time.monotonic()
    while not done():
        if STOP.is_set():
            raise KeyboardInterrupt
        executor.spin_once(timeout_sec=0.05)
        if time.monotonic() - t0 > timeout_s:
            raise TimeoutError(f'{what} did not finish within {timeout_s} s of wall time')


def _run_in_process(settings, args, domain_id, executor_kind, timeout_s, bag=None) -> GraphResult:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor

    from heli_fast_ctrl.node import FastNode
    from heli_plant.node import PlantNode
    from heli_slow_ctrl.node import SlowNode
    from heli_traj.node import TrajNode
    ctx = init_context(domain_id, args)
    nodes = []
    ex = None
    try:
        monitor = _Monitor(ctx, bag)
        nodes.append(monitor.node)
        for cls in (TrajNode, SlowNode, FastNode):
            nodes.append(cls(context=ctx))
        plant = PlantNode(context=ctx)
        nodes.append(plant)
        ex = (EventsExecutor if executor_kind == 'events' else SingleThreadedExecutor)(context=ctx)
        for n in nodes:
            ex.add_node(n)
        wall0 = time.perf_counter()
        _spin_until(ex, lambda: plant.finished or plant.failed, timeout_s, 'the graph')
        wall = time.perf_counter() - wall0
        if plant.failed:
            raise RuntimeError(f'the plant stopped: {plant.failed}')
        # let the monitor take the last messages
        t_last = time.monotonic()
        while not monitor.complete(settings) and time.monotonic() - t_last < 5.0:
            ex.spin_once(timeout_sec=0.01)
        return monitor.result(settings, wall)
    finally:
        teardown(ex, nodes, ctx)


def _tail(path: Path, lines: int = 15) -> str:
    try:
        return '\n'.join(path.read_text(errors='replace').splitlines()[-lines:])
    except OSError:
        return ''


def _run_processes(settings, args, domain_id, timeout_s, log_dir: Path | None = None,
                   bag=None) -> GraphResult:
    import tempfile

    from rclpy.executors import SingleThreadedExecutor
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    bindir = Path(sys.executable).parent
    log_dir = Path(tempfile.mkdtemp(prefix='heli-graph-')) if log_dir is None else log_dir
    log_dir.mkdir(parents=True, exist_ok=True)
    procs, logs = [], []
    ctx = init_context(domain_id, args)
    monitor = None
    ex = None
    try:
        monitor = _Monitor(ctx, bag)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(monitor.node)
        plant_args = list(args) + ['-p', 'heli_plant:wait_subscribers:=3']
        for pkg, exe in NODE_EXECUTABLES:
            cmd = [str(bindir / exe)] + (plant_args if pkg == 'heli_plant' else args)
            logs.append(log_dir / f'{pkg}.log')
            with open(logs[-1], 'w') as log:  # a file, never an undrained pipe
                procs.append(subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT))
        wall0 = time.perf_counter()
        first = [None]

        def done():
            if first[0] is None and monitor.states:
                first[0] = time.perf_counter()
            for p, log in zip(procs, logs):
                if p.poll() is not None and not monitor.complete(settings):
                    raise RuntimeError(f'{log.stem} exited early ({p.returncode}); its log '
                                       f'{log}:\n{_tail(log)}')
            return monitor.complete(settings)
        try:
            _spin_until(ex, done, timeout_s, 'the graph (processes)')
        except TimeoutError as exc:
            raise TimeoutError(f'{exc}; node logs in {log_dir}:\n' + '\n'.join(
                f'--- {log.stem}\n{_tail(log, 5)}' for log in logs)) from None
        wall = time.perf_counter() - (first[0] or wall0)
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
    SIGTERM (``STOP``) or ``duration_s`` of wall time. Returns the counts per topic."""
    from rclpy.executors import SingleThreadedExecutor

    from .bag import BagWriter
    domain_id = int(os.environ.get('ROS_DOMAIN_ID', '0')) if domain_id is None else domain_id
    bag = BagWriter(bag_dir)
    bag.set_run_info({'recorder': 'heli record', 'domain_id': str(domain_id)})
    ctx = init_context(domain_id, ['--ros-args'])
    monitor = _Monitor(ctx, bag, keep_arrays=False)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(monitor.node)
    t0 = time.monotonic()
    try:
        while not STOP.is_set() and (duration_s is None or time.monotonic() - t0 < duration_s):
            ex.spin_once(timeout_sec=0.05)
    finally:
        teardown(ex, [monitor.node], ctx)
        bag.close()
    return {t: c['count'] for t, c in bag.topics.items()}

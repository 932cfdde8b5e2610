"""Lockstep QoS and the start barrier: a reader that joins a running or paused lockstep
graph late, with the QoS ``ros2 topic echo`` chooses, sees the current sample first (the
node topics are volatile, /clock keeps only its latest tick); a node's first publication
waits until its publisher is matched; the runner's monitor listens to /heli/state only
once its other subscriptions are matched."""
import os
import time

import pytest

rclpy = pytest.importorskip('rclpy')
from domains import fresh_domain, node_context  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy as Durability  # noqa: E402
from rclpy.qos import HistoryPolicy, QoSProfile  # noqa: E402
from rclpy.qos import ReliabilityPolicy as Reliability  # noqa: E402
from rosgraph_msgs.msg import Clock as ClockMsg  # noqa: E402
from trajectory_msgs.msg import MultiDOFJointTrajectory  # noqa: E402

from heli_fast_ctrl.node import FastNode  # noqa: E402
from heli_plant.node import PlantNode  # noqa: E402
from heli_ros import convert, topics  # noqa: E402
from heli_slow_ctrl.node import SlowNode  # noqa: E402
from heli_traj.node import TrajNode  # noqa: E402

MS = 1_000_000
STEP = 5 * MS  # the plant's sample period
_DOMAIN, _DOMAIN_PROCESSES = fresh_domain(), fresh_domain()


def _context(cdir, *overrides):
    return node_context(cdir, _DOMAIN, *overrides)


def echo_qos(node, topic: str, depth: int = 5) -> QoSProfile:
    """The QoS ``ros2 topic echo`` (Jazzy, ros2topic 0.32) subscribes with by default: the
    sensor-data profile (keep last 5), reliable if every publisher is, transient-local if
    every publisher is."""
    infos = node.get_publishers_info_by_topic(topic)
    assert infos, f'no publisher on {topic} yet'
    reliable = all(i.qos_profile.reliability == Reliability.RELIABLE for i in infos)
    latched = all(i.qos_profile.durability == Durability.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=Reliability.RELIABLE if reliable else Reliability.BEST_EFFORT,
                      durability=Durability.TRANSIENT_LOCAL if latched else Durability.VOLATILE)


class _Graph:
    """The four nodes in lockstep in one process, on a long flight; the test spins it."""

    def __init__(self, cdir):
        self.ctx = _context(cdir, 'heli_plant:duration_s:=600.0', 'heli_plant:wait_subscribers:=2')
        self.nodes = [cls(context=self.ctx) for cls in (TrajNode, SlowNode, FastNode)]
        self.plant = PlantNode(context=self.ctx)
        self.nodes.append(self.plant)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        for n in self.nodes:
            self.ex.add_node(n)

    def spin_until(self, cond, timeout=30.0):
        t0 = time.monotonic()
        while not cond():
            self.ex.spin_once(timeout_sec=0.01)
            assert time.monotonic() - t0 < timeout, 'the graph did not get there'

    def close(self):
        self.ex.shutdown()
        for n in self.nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


class _LateReader:
    """Another participant (as ``ros2 topic echo`` is another process) that subscribes
    late with echo's QoS; it records the stamps it gets, in order."""

    def __init__(self):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=_DOMAIN)
        self.node = rclpy.create_node('late_echo', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.got = {}

    def wait_for_publisher(self, topic, timeout=15.0):
        t0 = time.monotonic()
        while not self.node.get_publishers_info_by_topic(topic):
            self.ex.spin_once(timeout_sec=0.02)
            assert time.monotonic() - t0 < timeout, f'no publisher of {topic} discovered'

    def subscribe(self, topic, typ, stamp):
        self.wait_for_publisher(topic)
        self.got[topic] = []
        return self.node.create_subscription(
            typ, topic, lambda m: self.got[topic].append(stamp(m)), echo_qos(self.node, topic))

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def _header_stamp(m):
    return convert.from_stamp(m.header.stamp)


def _clock_stamp(m):
    return convert.from_stamp(m.clock)


@pytest.fixture
def graph(cdir):
    g = _Graph(cdir)
    late = None
    try:
        g.spin_until(lambda: g.plant.t >= 500 * MS)
        late = _LateReader()
        yield g, late
    finally:
        if late is not None:
            late.close()
        g.close()


def test_late_echo_on_a_paused_graph_gets_the_current_clock_then_the_next_state(graph):
    g, late = graph
    t0 = g.plant.t  # the stamp of the latest state and /clock tick: the graph now stands still
    state_sub = late.subscribe(topics.STATE_TOPIC, Odometry, _header_stamp)
    late.subscribe(topics.CLOCK_TOPIC, ClockMsg, _clock_stamp)
    deadline = time.monotonic() + 15.0
    while not (late.got[topics.CLOCK_TOPIC] and state_sub.get_publisher_count() >= 1
               and g.plant.state_pub.get_subscription_count() >= 3):  # slow, fast, late echo
        late.ex.spin_once(timeout_sec=0.02)
        assert time.monotonic() - deadline < 0, 'the late reader did not match'
    for _ in range(20):
        late.ex.spin_once(timeout_sec=0.01)
    # /clock: the current sim time at once (transient-local, latest tick only), not the
    # oldest kept tick; the state: nothing old (volatile)
    assert late.got[topics.CLOCK_TOPIC] == [t0]
    assert late.got[topics.STATE_TOPIC] == []
    assert echo_qos(late.node, topics.STATE_TOPIC).durability == Durability.VOLATILE
    assert echo_qos(late.node, topics.CLOCK_TOPIC).durability == Durability.TRANSIENT_LOCAL
    g.ex.spin_once(timeout_sec=0.01)  # the graph goes on
    while not late.got[topics.STATE_TOPIC]:
        g.ex.spin_once(timeout_sec=0.01)
        late.ex.spin_once(timeout_sec=0.01)
        assert time.monotonic() - deadline < 0
    assert late.got[topics.STATE_TOPIC][0] == t0 + STEP  # the next sample, the first it gets
    assert g.plant.t - t0 < 2000 * MS


def test_late_echo_on_a_running_graph_gets_the_current_state_first(graph):
    g, late = graph
    t0 = time.monotonic()
    while not late.node.get_publishers_info_by_topic(topics.STATE_TOPIC):  # discovery ...
        g.ex.spin_once(timeout_sec=0.01)  # ... while the graph flies
        late.ex.spin_once(timeout_sec=0)
        assert time.monotonic() - t0 < 15.0
    t_created = g.plant.t
    late.subscribe(topics.STATE_TOPIC, Odometry, _header_stamp)
    before = after = None  # the latest stamp published before / after the match was seen
    deadline = time.monotonic() + 15.0
    while not late.got[topics.STATE_TOPIC]:
        g.ex.spin_once(timeout_sec=0.01)  # the graph keeps flying meanwhile
        if after is None:
            if g.plant.state_pub.get_subscription_count() >= 3:
                after = g.plant.t
            else:
                before = g.plant.t
        late.ex.spin_once(timeout_sec=0)
        assert time.monotonic() < deadline, 'the late reader got nothing'
    first = late.got[topics.STATE_TOPIC][0]
    # what it gets first was published once it was matched (nothing from the history):
    # within a couple of samples of the latest state at that moment
    assert first > (before if before is not None else t_created)
    assert first <= after + 2 * STEP, (first, before, after)


def test_a_node_holds_its_first_publication_until_a_consumer_is_matched(cdir):
    """The trajectory node gets /clock before its consumer listens to /heli/path: its
    first horizons are held (a volatile topic would lose them), an observer that listens
    (a recorder, the monitor: ``heli_monitor``) does not release them, a consumer does,
    and both get them."""
    ctx = _context(cdir)
    nodes = []
    try:
        traj = TrajNode(context=ctx)
        probe = rclpy.create_node('probe', context=ctx)
        recorder = rclpy.create_node('heli_monitor', context=ctx)
        nodes += [traj, probe, recorder]
        ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        probe.create_publisher(ClockMsg, topics.CLOCK_TOPIC, topics.CLOCK_QOS).publish(
            ClockMsg(clock=convert.to_stamp(150 * MS)))
        recorded, got = [], []
        recorder.create_subscription(MultiDOFJointTrajectory, topics.PATH_TOPIC,
                                     lambda m: recorded.append(_header_stamp(m)),
                                     topics.LOCKSTEP_QOS)
        for _ in range(30):
            ex.spin_once(timeout_sec=0.01)
        assert traj.next_tick == 200 * MS  # horizons 0 and 100 ms computed ...
        assert not traj.pub.is_open and not recorded  # ... and held: no consumer listens
        probe.create_subscription(MultiDOFJointTrajectory, topics.PATH_TOPIC,
                                  lambda m: got.append(_header_stamp(m)), topics.LOCKSTEP_QOS)
        t0 = time.monotonic()
        while len(got) < 2 or len(recorded) < 2:
            ex.spin_once(timeout_sec=0.01)
            assert time.monotonic() - t0 < 5.0
        assert got == recorded == [0, 100 * MS] and traj.pub.is_open
        ex.shutdown()
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_in_real_time_nothing_is_held(cdir):
    ctx = _context(cdir, 'lockstep:=false')
    try:
        traj = TrajNode(context=ctx)
        assert not hasattr(traj.pub, 'is_open')  # the plain publisher
        traj.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_the_runner_monitor_listens_to_the_state_only_once_the_rest_is_matched():
    from sensor_msgs.msg import JointState

    from heli_bringup.graph import _Monitor
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=_DOMAIN)
    try:
        mon = _Monitor(ctx, wait_for={topics.CONTROLS_TOPIC: 1})
        assert not mon.poll() and topics.STATE_TOPIC not in mon.subs
        other = rclpy.create_node('fast_stand_in', context=ctx)
        other.create_publisher(JointState, topics.CONTROLS_TOPIC, topics.LOCKSTEP_QOS)
        assert mon.poll() and topics.STATE_TOPIC in mon.subs  # one process: matched at once
        other.destroy_node()
        mon.node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_one_process_matches_endpoints_at_once():
    """What the in-process tests' probes and replay-controllers' feeder rely on: in one
    rclpy context (one DDS participant) a publisher and a subscription are matched as
    soon as both exist, on both sides, and a message published right away arrives."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=_DOMAIN)
    try:
        a = rclpy.create_node('a', context=ctx)
        b = rclpy.create_node('b', context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(b)
        for k in range(20):
            got = []
            sub = b.create_subscription(Odometry, f'/sync{k}', got.append, topics.LOCKSTEP_QOS)
            pub = a.create_publisher(Odometry, f'/sync{k}', topics.LOCKSTEP_QOS)
            assert pub.get_subscription_count() == 1 and sub.get_publisher_count() == 1
            pub.publish(convert.state_to_msg(k, [0.0] * 12))
            t0 = time.monotonic()
            while not got:
                ex.spin_once(timeout_sec=0.01)
                assert time.monotonic() - t0 < 2.0
        ex.shutdown()
        a.destroy_node()
        b.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_a_recorder_started_before_a_lockstep_graph_neither_blocks_it_nor_misses_samples(
        tmp_path):
    """`heli record` in its own process, then the four nodes as processes (as a user
    starts them): the recorder is an observer, so it does not stand in for a node's
    consumer at the start (the flight completes), and from the moment a writer has
    matched it, it gets every sample of that topic, to the end. (When that moment is
    depends on discovery: a participant that joins a running one may take up to 3 s to
    match it, so the bag may start after 0.)"""
    import signal
    import subprocess
    import sys
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    domain = _DOMAIN_PROCESSES
    end = 12000 * MS
    bindir = Path(sys.executable).parent
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rec = subprocess.Popen([str(bindir / 'heli'), 'record', str(tmp_path / 'bag')], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    procs = []
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        look = rclpy.create_node('look', context=ctx)
        t0 = time.monotonic()
        while not any(i.node_name == 'heli_monitor'
                      for i in look.get_subscriptions_info_by_topic(topics.STATE_TOPIC)):
            time.sleep(0.05)
            assert time.monotonic() - t0 < 30 and rec.poll() is None
        look.destroy_node()
        args = ['--ros-args', '-p', 'scenario:=heading_step']
        for exe in ('plant_node', 'fast_node', 'traj_node', 'slow_node'):
            extra = ['-p', f'duration_s:={end * 1e-9}'] if exe == 'plant_node' else []
            procs.append(subprocess.Popen([str(bindir / exe)] + args + extra, env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        assert procs[0].wait(timeout=90) == 0  # the plant flew to the end and exited
        time.sleep(0.5)
    finally:
        rclpy.try_shutdown(context=ctx)
        for p in procs[1:] + [rec]:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in procs + [rec]:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
    assert rec.returncode == 0, rec.stdout.read()
    stamps = {}
    with AnyReader([tmp_path / 'bag'], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        for c, t, _ in r.messages():
            stamps.setdefault(c.topic, []).append(t)
    # no gap from the first sample to the end (the plant exits right after its last
    # state, so that state and the loops' ticks on it, stamped at the end, may not all
    # get out of the processes)
    for topic, period in ((topics.STATE_TOPIC, STEP), (topics.ACTUATORS_TOPIC, STEP),
                          (topics.ATTITUDE_CMD_TOPIC, 50 * MS), (topics.CONTROLS_TOPIC, 10 * MS),
                          (topics.PATH_TOPIC, 100 * MS)):
        got = stamps[topic]
        assert got == list(range(got[0], got[-1] + 1, period)), topic
        assert got[0] < end - 3000 * MS and got[-1] >= end - period, topic

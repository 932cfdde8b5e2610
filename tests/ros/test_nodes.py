"""ROS 2 nodes with in-process executors: each node alone (the test drives time and
inputs), the four together against the batch simulator, timeouts, bad parameters,
non-finite inputs, four processes, and the colcon install layout."""
import math
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from domains import fresh_domain, node_context  # noqa: E402
from geometry_msgs.msg import Vector3Stamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock as ClockMsg  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Header  # noqa: E402
from trajectory_msgs.msg import MultiDOFJointTrajectory  # noqa: E402

from heli_analysis.runs import run_batch  # noqa: E402
from heli_analysis.sim import simulate  # noqa: E402
from heli_bringup.graph import run_graph  # noqa: E402
from heli_common.config import ConfigError  # noqa: E402
from heli_common.horizon import Horizon  # noqa: E402
from heli_common.schema import load_node_parameters  # noqa: E402
from heli_common.state import CONTROL_NAMES  # noqa: E402
from heli_fast_ctrl.law import fast_control  # noqa: E402
from heli_fast_ctrl.node import FastNode  # noqa: E402
from heli_plant.model import initial_state, plant_step  # noqa: E402
from heli_plant.node import PlantNode  # noqa: E402
from heli_ros import convert, inputs, topics  # noqa: E402
from heli_slow_ctrl.law import slow_control, slow_tick  # noqa: E402
from heli_slow_ctrl.node import SlowNode  # noqa: E402
from heli_traj.node import TrajNode  # noqa: E402
from heli_traj.smoother import make_horizon, path_of  # noqa: E402

MS = 1_000_000
#: how long a freshly installed node may take to come up [s] (its first start compiles)
STARTUP_S = 60.0


@pytest.fixture
def ros(cdir):
    """A fresh context per test, on a domain of this test run, with the project's
    parameter files; nodes and executor are torn down in finally."""
    made = []
    domain = fresh_domain()

    def start(*overrides):
        ctx = node_context(cdir, domain, *overrides)
        ex = SingleThreadedExecutor(context=ctx)
        made.append((ctx, ex, []))
        return ctx, ex, made[-1][2]
    try:
        yield start
    finally:
        for ctx, ex, nodes in made:
            ex.shutdown()
            for n in nodes:
                n.destroy_node()
            rclpy.try_shutdown(context=ctx)


class Probe:
    """The test's own node: publishes inputs, records outputs by stamp."""

    def __init__(self, ctx, ex, nodes):
        self.node = rclpy.create_node('probe', context=ctx)
        nodes.append(self.node)
        ex.add_node(self.node)
        self.ex = ex
        self.got = {}
        self.pubs = {}

    def listen(self, topic, typ, key=lambda m: convert.from_stamp(m.header.stamp)):
        self.got[topic] = {}
        qos = {topics.DIAGNOSTICS_TOPIC: topics.DIAGNOSTICS_QOS,
               '/clock': topics.DIAGNOSTICS_QOS}.get(topic, topics.LOCKSTEP_QOS)
        self.node.create_subscription(typ, topic,
                                      lambda m: self.got[topic].__setitem__(key(m), m), qos)

    def publish(self, topic, typ, msg):
        if topic not in self.pubs:
            qos = topics.LOCKSTEP_QOS if topic != '/clock' else topics.CLOCK_QOS
            self.pubs[topic] = self.node.create_publisher(typ, topic, qos)
        self.pubs[topic].publish(msg)

    def keep_publishing(self, topic, typ, make_msg, period_s=0.01):
        """Publish ``make_msg()`` on ``topic`` from a timer, as a running node does (not
        once per spin: under load one callback per spin_once lets a per-spin publisher's
        backlog crowd out the probe's own subscriptions)."""
        self.publish(topic, typ, make_msg())
        return self.node.create_timer(period_s,
                                      lambda: self.publish(topic, typ, make_msg()))

    def spin_until(self, cond, timeout=10.0):
        t0 = time.monotonic()
        while not cond():
            self.ex.spin_once(timeout_sec=0.02)
            if time.monotonic() - t0 > timeout:
                raise AssertionError('timed out waiting')

    def diag_messages(self):
        return [m.status[0] for m in self.got[topics.DIAGNOSTICS_TOPIC].values()]


def _add(ex, nodes, node):
    nodes.append(node)
    ex.add_node(node)
    return node


def _trim_x(settings_for):
    s = settings_for('slalom')
    x, u = initial_state(s.scenario, s.plant)
    return s, x, u


def test_traj_node_publishes_horizons_on_sim_time(ros, settings_for):
    ctx, ex, nodes = ros()
    _add(ex, nodes, TrajNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.PATH_TOPIC, MultiDOFJointTrajectory)
    probe.publish('/clock', ClockMsg, ClockMsg(clock=convert.to_stamp(250 * MS)))
    probe.spin_until(lambda: len(probe.got[topics.PATH_TOPIC]) == 3)
    assert sorted(probe.got[topics.PATH_TOPIC]) == [0, 100 * MS, 200 * MS]
    s = settings_for('slalom')
    m = probe.got[topics.PATH_TOPIC][100 * MS]
    assert m.header.frame_id == 'map_ned' and m.joint_names == ['base_link_frd']
    t0, times, p, v, a, psi = convert.msg_to_horizon_arrays(m)
    assert len(times) == s.horizon_points
    np.testing.assert_allclose(times, 0.1 + 0.05 * np.arange(21), atol=1e-12)
    ref = make_horizon(path_of(s.scenario), 0.1, 21, 0.05)
    np.testing.assert_allclose(p, ref.p, atol=1e-12)
    np.testing.assert_allclose(v, ref.v, atol=1e-12)
    np.testing.assert_allclose(a, ref.a, atol=1e-12)
    np.testing.assert_allclose(psi, ref.psi, atol=1e-12)


def test_slow_node_computes_its_tick_from_inputs_stamped_for_it(ros, settings_for):
    s, x, _ = _trim_x(settings_for)
    x = x.copy()
    x[0:3] += (1.0, -2.0, 0.5)
    ctx, ex, nodes = ros()
    _add(ex, nodes, SlowNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.ATTITUDE_CMD_TOPIC, JointState)
    h = make_horizon(path_of(s.scenario), 0.0, 21, 0.05)
    state_msg = convert.state_to_msg(0, x)
    probe.publish(topics.STATE_TOPIC, Odometry, state_msg)
    # the tick waits for the path stamped for it
    probe.spin_until(lambda: True)
    for _ in range(10):
        ex.spin_once(timeout_sec=0.01)
    assert not probe.got[topics.ATTITUDE_CMD_TOPIC]
    probe.publish(topics.PATH_TOPIC, MultiDOFJointTrajectory,
                  convert.horizon_to_msg(0, 50 * MS, h.p, h.v, h.a, h.psi))
    probe.spin_until(lambda: 0 in probe.got[topics.ATTITUDE_CMD_TOPIC])
    m = probe.got[topics.ATTITUDE_CMD_TOPIC][0]
    assert list(m.name) == ['roll', 'pitch', 'yaw', 'collective']
    _, xs = convert.msg_to_state(state_msg)
    expect = slow_tick(0.0, xs, h, s.slow_gains, s.mapping)
    np.testing.assert_allclose(m.position, (*expect.attitude, expect.collective), atol=1e-12)


def test_fast_node_computes_controls(ros, settings_for):
    s, x, _ = _trim_x(settings_for)
    ctx, ex, nodes = ros()
    _add(ex, nodes, FastNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.CONTROLS_TOPIC, JointState)
    cmd = (0.05, -0.02, 0.1, 0.01)
    probe.publish(topics.ATTITUDE_CMD_TOPIC, JointState,
                  convert.joint_state(0, topics.ATTITUDE_CMD_NAMES, cmd))
    for k in range(3):  # 0, 10 ms, 20 ms: all use the slow command stamped 0
        probe.publish(topics.STATE_TOPIC, Odometry, convert.state_to_msg(k * 10 * MS, x))
    probe.spin_until(lambda: len(probe.got[topics.CONTROLS_TOPIC]) == 3)
    m = probe.got[topics.CONTROLS_TOPIC][20 * MS]
    assert list(m.name) == list(CONTROL_NAMES)  # one order, the core's, on the wire
    _, xs = convert.msg_to_state(convert.state_to_msg(0, x))
    u = fast_control(xs, cmd[0:3], cmd[3], s.fast_gains, s.mapping)
    np.testing.assert_allclose(m.position, u, atol=1e-12)


def test_plant_node_waits_for_the_control_stamped_for_each_fast_tick(ros, settings_for):
    s, x0, u0 = _trim_x(settings_for)
    ctx, ex, nodes = ros('heli_plant:wait_subscribers:=1')
    plant = _add(ex, nodes, PlantNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.STATE_TOPIC, Odometry)
    probe.listen('/clock', ClockMsg, key=lambda m: convert.from_stamp(m.clock))
    probe.listen(topics.AIR_DATA_TOPIC, Vector3Stamped)  # air_data measured: it waits for one
    probe.publish(topics.CONTROLS_TOPIC, JointState, convert.controls_to_msg(10 * MS, u0))
    probe.spin_until(lambda: 0 in probe.got[topics.STATE_TOPIC])
    for _ in range(20):
        ex.spin_once(timeout_sec=0.01)
    assert sorted(probe.got[topics.STATE_TOPIC]) == [0]  # no control stamped 0 yet
    u = (0.01, -0.02, 0.005, 0.0)
    probe.publish(topics.CONTROLS_TOPIC, JointState, convert.controls_to_msg(0, u))
    probe.spin_until(lambda: 15 * MS in probe.got[topics.STATE_TOPIC])
    assert sorted(probe.got[topics.STATE_TOPIC]) == [0, 5 * MS, 10 * MS, 15 * MS]
    assert 10 * MS in probe.got['/clock']
    x, ua = list(x0), tuple(u0)
    for k, cmd in enumerate((u, u, u0)):
        x, act = plant_step(k * 0.005, x, ua, cmd, 0.005, s.plant)
        ua = act.u
    _, got = convert.msg_to_state(probe.got[topics.STATE_TOPIC][15 * MS])
    np.testing.assert_allclose(got, x[:12], atol=1e-12)
    assert plant.t == 20 * MS  # and it waits for the control stamped 20 ms


def test_four_nodes_in_lockstep_equal_the_batch_simulator(settings_for):
    res, m, s = run_graph('heading_step', 'default', domain_id=fresh_domain())
    b, mb = run_batch(s)
    assert np.abs(res.x_final - b.x_final[:12]).max() < 1e-9
    assert np.abs(res.x - b.x[:, :12]).max() < 1e-9
    for k in m:
        if k not in ('wall_time_s', 'real_time_factor'):
            assert m[k] == (pytest.approx(mb[k], abs=1e-9) if isinstance(m[k], float)
                            else mb[k]), k
    assert res.counts['controls'] == 3700 and res.counts['attitude_cmd'] == 740


def test_paper_preset_through_the_graph_too(settings_for):
    res, m, s = run_graph('heading_step', 'paper', domain_id=fresh_domain(), duration_s=8.0)
    b = simulate(s, 8.0)
    assert np.abs(res.x_final - b.x_final[:12]).max() < 1e-9


@pytest.mark.parametrize('air_data', ['measured', 'steady_wind'])
def test_graph_in_turbulence_equals_the_batch_simulator(air_data):
    """Wind, seeded gusts and the air data on /heli/air_data: the graph flies what the
    batch simulator flies, with either air-data mode (the measured wind, or the steady
    wind only)."""
    import dataclasses
    res, m, s = run_graph('hover_turbulence', 'default', domain_id=fresh_domain(),
                          duration_s=6.0, air_data=air_data)
    assert s.air_data == air_data
    b = simulate(s, 6.0)
    assert np.abs(res.x - b.x[:, :12]).max() < 1e-9
    assert np.abs(res.x_final - b.x_final[:12]).max() < 1e-9
    other = simulate(dataclasses.replace(s, air_data='steady_wind' if air_data == 'measured'
                                         else 'measured'), 6.0)
    assert np.abs(other.x_final - b.x_final).max() > 1e-6  # the mode matters


def test_fast_loop_holds_level_attitude_when_the_command_stops(ros, settings_for):
    s, x, _ = _trim_x(settings_for)
    x = x.copy()
    x[6:9] = (0.2, -0.1, 0.3)
    ctx, ex, nodes = ros('lockstep_grace_s:=0.2', 'input_timeout_s:=0.1')
    _add(ex, nodes, FastNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.CONTROLS_TOPIC, JointState)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray)
    probe.publish(topics.ATTITUDE_CMD_TOPIC, JointState,
                  convert.joint_state(0, topics.ATTITUDE_CMD_NAMES, (0.1, 0.0, 0.0, 0.02)))
    for k in range(0, 30):  # the slow loop never sends the command stamped 50 ms
        probe.publish(topics.STATE_TOPIC, Odometry, convert.state_to_msg(k * 10 * MS, x))
    probe.spin_until(lambda: 290 * MS in probe.got[topics.CONTROLS_TOPIC])
    _, xs = convert.msg_to_state(convert.state_to_msg(0, x))
    fresh = probe.got[topics.CONTROLS_TOPIC][40 * MS]
    u = fast_control(xs, (0.1, 0.0, 0.0), 0.02, s.fast_gains, s.mapping)
    np.testing.assert_allclose(fresh.position, u, atol=1e-12)
    held = probe.got[topics.CONTROLS_TOPIC][290 * MS]
    u = fast_control(xs, (0.0, 0.0, xs[8]), 0.02, s.fast_gains, s.mapping)
    np.testing.assert_allclose(held.position, u, atol=1e-12)
    probe.spin_until(lambda: any(st.level == convert.ERROR for st in probe.diag_messages()))
    err = [st for st in probe.diag_messages() if st.level == convert.ERROR][0]
    assert 'holding level attitude' in err.message and err.name == 'heli_fast_ctrl'


def test_slow_loop_holds_position_when_the_path_stops(ros, settings_for):
    s, x, _ = _trim_x(settings_for)
    ctx, ex, nodes = ros('lockstep_grace_s:=0.2', 'input_timeout_s:=0.5')
    _add(ex, nodes, SlowNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.ATTITUDE_CMD_TOPIC, JointState)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray)
    h = make_horizon(path_of(s.scenario), 0.0, 21, 0.05)
    probe.publish(topics.PATH_TOPIC, MultiDOFJointTrajectory,
                  convert.horizon_to_msg(0, 50 * MS, h.p, h.v, h.a, h.psi))
    for k in range(15):  # states every 50 ms up to 0.7 s, the path only at 0
        xk = x.copy()
        xk[0:3] += xk[3:6] * 0.05 * k
        probe.publish(topics.STATE_TOPIC, Odometry, convert.state_to_msg(k * 50 * MS, xk))
    probe.spin_until(lambda: 700 * MS in probe.got[topics.ATTITUDE_CMD_TOPIC])
    # 0.5 s: the path (stamped 0) is exactly input_timeout_s old: still tracked (the
    # position-error integral carried from tick to tick, as the node does)
    horizon = Horizon(h.times, h.p, h.v, h.a, h.psi)
    integral = (0.0, 0.0, 0.0)
    for k in range(11):
        _, xk = convert.msg_to_state(
            convert.state_to_msg(0, x + np.r_[x[3:6] * 0.05 * k, np.zeros(10)]))
        expect = slow_tick(0.05 * k, xk, horizon, s.slow_gains, s.mapping, integral=integral,
                           dt=0.05)
        integral = expect.integral
    np.testing.assert_allclose(probe.got[topics.ATTITUDE_CMD_TOPIC][500 * MS].position[0:3],
                               expect.attitude, atol=1e-9)
    # 0.55 s: stale: hold the position and heading of that tick (the integral held)
    _, x11 = convert.msg_to_state(convert.state_to_msg(0, x + np.r_[x[3:6] * 0.55, np.zeros(10)]))
    _, x14 = convert.msg_to_state(convert.state_to_msg(0, x + np.r_[x[3:6] * 0.7, np.zeros(10)]))
    hold = slow_control(x14, x11[0:3], (0, 0, 0), (0, 0, 0), x11[8], s.slow_gains, s.mapping,
                        integral=integral)
    np.testing.assert_allclose(probe.got[topics.ATTITUDE_CMD_TOPIC][700 * MS].position,
                               (*hold.attitude, hold.collective), atol=1e-9)
    probe.spin_until(lambda: any(st.level == convert.ERROR for st in probe.diag_messages()))
    err = [st for st in probe.diag_messages() if st.level == convert.ERROR][0]
    assert 'holding position' in err.message and err.name == 'heli_slow_ctrl'


def test_bad_parameters_are_rejected_with_a_reason(ros):
    ctx, ex, nodes = ros()
    slow = _add(ex, nodes, SlowNode(context=ctx))
    r = slow.set_parameters_atomically([
        Parameter('gains.mode', Parameter.Type.STRING, 'poles'),
        Parameter('gains.poles', Parameter.Type.DOUBLE_ARRAY, [1.0, 1.0])])
    assert not r.successful and 'real part must be negative' in r.reason
    r = slow.set_parameters([Parameter('sideslip.track_speed_mps', Parameter.Type.DOUBLE, 10.0)])
    assert not r[0].successful and 'sideslip.track_speed_mps' in r[0].reason
    r = slow.set_parameters([Parameter('input_timeout_s', Parameter.Type.DOUBLE, -1.0)])
    assert not r[0].successful
    r = slow.set_parameters([Parameter('rates.slow_hz', Parameter.Type.DOUBLE, 50.0)])
    assert not r[0].successful and 'read-only' in r[0].reason
    gains_before = slow.gains
    r = slow.set_parameters_atomically([
        Parameter('gains.kp', Parameter.Type.DOUBLE, 1.5),
        Parameter('gains.kd', Parameter.Type.DOUBLE, 2.5)])
    assert r.successful
    assert (slow.gains.kp, slow.gains.kd) == (1.5, 2.5) and gains_before.kp != 1.5


def test_array_parameters_and_a_mode_change_at_run_time(ros):
    """gains.poles is settable at run time (rclpy hands arrays over as array('d')); a
    change of gains.mode takes the other form's stored values, equal in the presets."""
    ctx, ex, nodes = ros()
    slow = _add(ex, nodes, SlowNode(context=ctx))
    before = (slow.gains.kp, slow.gains.kd)
    r = slow.set_parameters([Parameter('gains.mode', Parameter.Type.STRING, 'poles')])
    assert r[0].successful
    assert (slow.gains.kp, slow.gains.kd) == pytest.approx(before, rel=1e-6)
    r = slow.set_parameters([Parameter('gains.poles', Parameter.Type.DOUBLE_ARRAY, [-2.0, 1.0])])
    assert r[0].successful, r[0].reason
    assert (slow.gains.kp, slow.gains.kd) == pytest.approx((5.0, 4.0))
    assert list(slow.get_parameter('gains.poles').value) == [-2.0, 1.0]


def test_the_integral_is_switched_off_and_on_one_parameter_at_a_time(ros):
    """ros2 param set applies one parameter per call: ki alone turns the integral off and
    on (its bound and bands are kept while it is off)."""
    ctx, ex, nodes = ros()
    slow = _add(ex, nodes, SlowNode(context=ctx))
    ki = slow.gains.ki
    r = slow.set_parameters([Parameter('integral.ki', Parameter.Type.DOUBLE, 0.0)])
    assert r[0].successful, r[0].reason
    assert slow.gains.ki == 0.0 and slow.gains.ki_band > 0.0
    r = slow.set_parameters([Parameter('integral.ki', Parameter.Type.DOUBLE, ki)])
    assert r[0].successful and slow.gains.ki == ki
    r = slow.set_parameters([Parameter('integral.band_m', Parameter.Type.DOUBLE, 0.0)])
    assert not r[0].successful and 'must be > 0 when ki > 0' in r[0].reason


def _bare_context(*args):
    """A context with only the given --ros-args (no parameter file at all)."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['--ros-args', *args], domain_id=fresh_domain())
    return ctx


@pytest.mark.parametrize('cls', [TrajNode, SlowNode, FastNode, PlantNode])
def test_every_parameter_has_its_config_default_without_a_parameter_file(cls):
    """What `ros2 param dump` shows: every declared parameter has a value, and it is the
    value of config/ (heli.yaml, the default preset for the controllers)."""
    ctx = _bare_context()
    node = cls(context=ctx)
    try:
        expect = load_node_parameters(node.kind, 'default')
        names = node.list_parameters([], 0).names
        assert set(expect) <= set(names)
        for name, value in expect.items():
            got = node.get_parameter(name)
            assert got.type_ != Parameter.Type.NOT_SET, name
            v = got.value
            assert (tuple(v) if isinstance(v, (list, tuple)) or hasattr(v, 'tolist') else v) \
                == value, name
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize('cls, key, value, attr', [
    (SlowNode, 'gains.kp', 1.25, lambda n: n.gains.kp),
    (SlowNode, 'integral.ki', 0.125, lambda n: n.gains.ki),
    (SlowNode, 'sideslip.track_speed_mps', 30.5, lambda n: n.gains.sideslip_track_speed),
    (FastNode, 'gains.kd', 6.5, lambda n: n.gains.kd),
    (TrajNode, 'horizon_points', 31, lambda n: n.n),
    (PlantNode, 'duration_s', 7.0, lambda n: n.t_end * 1e-9),
    (PlantNode, 'wait_subscribers', 4, lambda n: n.params['wait_subscribers']),
])
def test_command_line_overrides_of_node_specific_keys_take_effect(cls, key, value, attr):
    """--ros-args -p KEY:=VALUE beats the config default for every key (the defaults are
    declared defaults, not a node-specific parameter file that would beat -p)."""
    ctx = _bare_context('-p', f'{key}:={value}')
    node = cls(context=ctx)
    try:
        assert node.get_parameter(key).value == value
        assert attr(node) == pytest.approx(value)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize('override, match', [
    ('integral.band_m:=0.0', 'integral.band_m: must be > 0 when ki > 0'),  # a rule
    ('gains.kp:=-1.0', r'gains.kp: out of its range \(0, 10000\]'),  # the descriptor's range
    ('gains.kp:=1', 'gains.kp: expected a double .a double needs a decimal point'),
    ('gains.poles:=[1.0]', 'gains.poles: expected 2 numbers'),
    ('gains.mode:=pid', "gains.mode: expected one of \\['gains', 'poles', 'damping'\\]"),
])
def test_a_bad_override_is_one_error_naming_the_key(override, match):
    ctx = _bare_context('-p', override)
    try:
        with pytest.raises(ConfigError, match=match):
            SlowNode(context=ctx)
    finally:
        rclpy.try_shutdown(context=ctx)


def test_non_finite_state_is_rejected_without_a_crash(ros, settings_for):
    s, x, _ = _trim_x(settings_for)
    ctx, ex, nodes = ros()
    _add(ex, nodes, FastNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.CONTROLS_TOPIC, JointState)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray)
    probe.publish(topics.ATTITUDE_CMD_TOPIC, JointState,
                  convert.joint_state(0, topics.ATTITUDE_CMD_NAMES, (0.0, 0.0, 0.0, 0.0)))
    bad = convert.state_to_msg(0, x)
    bad.twist.twist.angular.y = math.nan
    probe.publish(topics.STATE_TOPIC, Odometry, bad)
    probe.spin_until(lambda: any(st.level == convert.ERROR for st in probe.diag_messages()))
    assert 'non-finite state' in probe.diag_messages()[0].message
    assert not probe.got[topics.CONTROLS_TOPIC]
    probe.publish(topics.STATE_TOPIC, Odometry, convert.state_to_msg(10 * MS, x))
    probe.spin_until(lambda: 10 * MS in probe.got[topics.CONTROLS_TOPIC])


def test_four_processes_give_the_in_process_result():
    a, ma, _ = run_graph('heading_step', 'default', domain_id=fresh_domain(), duration_s=8.0)
    b, mb, _ = run_graph('heading_step', 'default', domain_id=fresh_domain(), duration_s=8.0,
                         processes=True)
    assert np.abs(a.x_final - b.x_final).max() < 1e-9
    assert ma['pos_err_max_m'] == pytest.approx(mb['pos_err_max_m'], abs=1e-9)


def test_quaternion_conversion_round_trip_and_matches_L_BI():
    from heli_common.rotations import L_BI
    rng = np.random.default_rng(3)
    for _ in range(200):
        att = (rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3))
        q = convert.quaternion_from_euler(*att)
        w, x, y, z = q.w, q.x, q.y, q.z
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(R, L_BI(*att).T, atol=1e-12)  # body -> NED
        np.testing.assert_allclose(L_BI(*convert.euler_from_quaternion(q)), L_BI(*att), atol=1e-12)


def test_state_message_round_trip_and_frames(settings_for):
    s, x, _ = _trim_x(settings_for)
    x = x.copy()
    x[3:12] = (20.0, -3.0, 1.0, 0.2, -0.1, 2.0, 0.05, -0.02, 0.3)
    m = convert.state_to_msg(123_456_789, x)
    assert m.header.frame_id == 'map_ned' and m.child_frame_id == 'base_link_frd'
    t, back = convert.msg_to_state(m)
    assert t == 123_456_789
    np.testing.assert_allclose(back, x[:12], atol=1e-12)
    u = (0.1, -0.2, 0.3, -0.4)
    assert convert.msg_to_controls(convert.controls_to_msg(5, u)) == (5, u)


@pytest.mark.skipif(not (Path(sys.executable).parent / 'colcon').exists(),
                    reason='colcon not installed')
def test_colcon_build_installs_each_executable_under_lib_pkg(tmp_path):
    """What `ros2 run <pkg> <exe>` needs: install/<pkg>/lib/<pkg>/<exe>, and it starts."""
    repo = Path(__file__).resolve().parents[2]
    colcon = Path(sys.executable).parent / 'colcon'
    out = subprocess.run([str(colcon), '--log-base', str(tmp_path / 'log'), 'build',
                          '--base-paths', str(repo / 'src'),
                          '--build-base', str(tmp_path / 'build'),
                          '--install-base', str(tmp_path / 'install')],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    inst = tmp_path / 'install'
    for pkg, exe in [('heli_plant', 'plant_node'), ('heli_traj', 'traj_node'),
                     ('heli_slow_ctrl', 'slow_node'), ('heli_fast_ctrl', 'fast_node'),
                     ('heli_bringup', 'heli')]:
        assert (inst / pkg / 'lib' / pkg / exe).is_file(), (pkg, exe)
    assert (inst / 'heli_common' / 'share' / 'heli_common' / 'config' / 'heli.yaml').is_file()
    assert (inst / 'heli_bringup' / 'share' / 'heli_bringup' / 'launch'
            / 'heli.launch.xml').is_file()
    env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain()), AMENT_PREFIX_PATH=os.pathsep.join(
        str(p) for p in inst.iterdir() if (p / 'share').is_dir()),
        PYTHONPATH=os.pathsep.join(str(p) for p in inst.glob('*/lib/python3*/site-packages')))
    env.pop('HELI_CONFIG_DIR', None)
    for pkg, exe in [('heli_plant', 'plant_node'), ('heli_fast_ctrl', 'fast_node')]:
        p = subprocess.Popen([str(inst / pkg / 'lib' / pkg / exe)], env=env, cwd=tmp_path,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # up once it says where its defaults came from; the first start of a fresh
        # install compiles the plant's and the filter's hot arithmetic first (numba,
        # heli_common.jit: some seconds, then cached in the install)
        lines = queue.Queue()
        reader = threading.Thread(target=lambda: [lines.put(ln) for ln in p.stdout], daemon=True)
        reader.start()
        seen, deadline = [], time.monotonic() + STARTUP_S
        while not any('parameter defaults from' in ln for ln in seen):
            try:
                seen.append(lines.get(timeout=max(deadline - time.monotonic(), 0.0)))
            except queue.Empty:
                p.kill()
                pytest.fail(f'{exe} not up within {STARTUP_S} s: {"".join(seen)}')
        p.send_signal(signal.SIGINT)
        rc = p.wait(timeout=10)
        reader.join(timeout=10)  # (it ends with the output)
        while not lines.empty():
            seen.append(lines.get())
        text = ''.join(seen)  # (all of it: what the node said after the SIGINT too)
        assert rc == 0, text
        assert 'parameter defaults from' in text and str(inst) in text, text


def test_real_time_mode_nothing_waits_and_stale_inputs_are_reported(ros, settings_for):
    """Without lockstep the fast loop runs on its wall timer with the latest inputs: with a
    fresh state but no attitude command it still publishes (level hold) and reports the stale
    input."""
    s, x, _ = _trim_x(settings_for)
    ctx, ex, nodes = ros('lockstep:=false', 'input_timeout_s:=0.1')
    fast = _add(ex, nodes, FastNode(context=ctx))
    assert not fast.get_parameter('use_sim_time').value
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.CONTROLS_TOPIC, JointState)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray)

    probe.keep_publishing(topics.STATE_TOPIC, Odometry,  # a real-time plant at 100 Hz
                          lambda: convert.state_to_msg(fast.get_clock().now().nanoseconds, x))
    probe.spin_until(lambda: len(probe.got[topics.CONTROLS_TOPIC]) >= 20)
    stamps = sorted(probe.got[topics.CONTROLS_TOPIC])
    assert np.median(np.diff(stamps)) == pytest.approx(10 * MS, rel=0.3)  # 100 Hz wall timer
    assert any('stale' in st.message and st.level == convert.ERROR for st in probe.diag_messages())


def test_real_time_graph_flies(ros, settings_for):
    """The four nodes with lockstep off, on wall clocks: the plant integrates at its rate
    and the loops keep the aircraft on the path for a couple of seconds."""
    ctx, ex, nodes = ros('lockstep:=false')
    for cls in (TrajNode, SlowNode, FastNode):
        _add(ex, nodes, cls(context=ctx))
    plant = _add(ex, nodes, PlantNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.STATE_TOPIC, Odometry)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.5:
        ex.spin_once(timeout_sec=0.001)
    states = probe.got[topics.STATE_TOPIC]
    assert len(states) > 100 and plant.failed is None
    _, x_last = convert.msg_to_state(states[max(states)])
    assert np.all(np.isfinite(x_last))
    assert abs(x_last[2] - (-30.0)) < 1.0 and abs(x_last[1]) < 1.0  # still on the slalom lead-in


def test_stamp_buffer_accepts_new_and_repeated_samples_and_flags_conflicts():
    b = inputs.StampBuffer(keep=3)
    assert b.put(10, [1.0, 2.0]) is True
    assert b.put(10, [1.0, 2.0]) is True          # the same sample delivered twice
    assert b.put(10, [1.0, 2.5]) is False         # another publisher: flagged, first kept
    assert b.get(10) == [1.0, 2.0]
    for t in (20, 30, 40):
        assert b.put(t, [0.0]) is True
    assert b.get(10) is None and b.latest() == (40, [0.0]) and b.latest(35) == (30, [0.0])


def test_standalone_recorder_joins_a_real_time_graph(ros, tmp_path):
    """`heli record` in its own process records a real-time graph like `ros2 bag record`."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    ctx, ex, nodes = ros('lockstep:=false')
    domain = ctx.get_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    heli = Path(sys.executable).parent / 'heli'
    rec = subprocess.Popen([str(heli), 'record', str(tmp_path / 'bag'), '--duration', '8'],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    probe = Probe(ctx, ex, nodes)  # the graph starts once the recorder listens
    probe.spin_until(lambda: probe.node.count_subscribers(topics.STATE_TOPIC) >= 1, timeout=30.0)
    for cls in (TrajNode, SlowNode, FastNode):
        _add(ex, nodes, cls(context=ctx))
    _add(ex, nodes, PlantNode(context=ctx))
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.0:
        ex.spin_once(timeout_sec=0.001)
    out, _ = rec.communicate(timeout=30)
    assert rec.returncode == 0, out
    with AnyReader([tmp_path / 'bag'], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        counts = {c.topic: c.msgcount for c in r.connections}
        n = sum(1 for c, t, raw in r.messages() if r.deserialize(raw, c.msgtype) is not None)
    assert (counts['/heli/state'] > 100 and counts['/heli/controls'] > 50
            and counts['/heli/path'] > 5)
    assert n == sum(counts.values())


@pytest.mark.parametrize('cls', [TrajNode, SlowNode, FastNode, PlantNode])
def test_descriptors_are_the_schema(cls):
    """Type, range, read-only and the unit in the description: from the one declaration."""
    from heli_common.schema import params_of
    from heli_ros.params import _TYPES
    ctx = _bare_context()
    node = cls(context=ctx)
    try:
        decl = params_of(node.kind)
        for d in node.describe_parameters(list(decl)):
            p = decl[d.name]
            assert d.type == _TYPES[p.kind].value and d.read_only == p.read_only, d.name
            assert f'[{p.unit}]' in d.description, d.name
            if p.kind == 'double':
                r = d.floating_point_range[0]
                assert (r.from_value, r.to_value) == (p.lo, p.hi), d.name
            elif p.kind == 'int':
                r = d.integer_range[0]
                assert (r.from_value, r.to_value) == (p.lo, p.hi), d.name
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _diag_until(probe, text, timeout=6.0):
    probe.spin_until(lambda: any(text in s.message for s in probe.diag_messages()), timeout)
    return [s for s in probe.diag_messages() if text in s.message]


def _stand_in_graph(ctx, ex, nodes, without=()):
    """Nodes named like the graph's that hold its endpoints (and publish nothing): two
    readers of the state and the air data, writers of the path, attitude command and
    controls (less the topics in ``without``): what a real-time plant waits for before
    it starts. Returns {topic: publisher} (the readers are kept by their nodes)."""
    for name in ('heli_slow_ctrl', 'heli_fast_ctrl'):
        n = _add(ex, nodes, rclpy.create_node(name, context=ctx))
        n.create_subscription(Odometry, topics.STATE_TOPIC, lambda m: None, topics.LOCKSTEP_QOS)
        n.create_subscription(Vector3Stamped, topics.AIR_DATA_TOPIC, lambda m: None,
                              topics.LOCKSTEP_QOS)
    n = _add(ex, nodes, rclpy.create_node('stand_in_writers', context=ctx))
    return {topic: n.create_publisher(typ, topic, topics.LOCKSTEP_QOS)
            for topic, typ in ((topics.PATH_TOPIC, MultiDOFJointTrajectory),
                               (topics.ATTITUDE_CMD_TOPIC, JointState),
                               (topics.CONTROLS_TOPIC, JointState)) if topic not in without}


def test_real_time_plant_starts_when_the_graph_is_ready_and_says_when(ros, settings_for):
    """Real time: the plant publishes nothing but WARNs naming what is missing until the
    graph is complete, then the start time (start_delay_s ahead, latched on /heli/start),
    and its first state is stamped then, at the scenario's initial state."""
    ctx, ex, nodes = ros('lockstep:=false', 'heli_plant:start_delay_s:=0.3')
    plant = _add(ex, nodes, PlantNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray, key=lambda m: len(probe.got[
        topics.DIAGNOSTICS_TOPIC]))
    probe.listen(topics.STATE_TOPIC, Odometry)
    got = _diag_until(probe, 'waiting for the graph')
    assert got[0].level == convert.WARN and 'a publisher on /heli/path' in got[0].message
    held = _stand_in_graph(ctx, ex, nodes, without=(topics.PATH_TOPIC,))
    t_end = time.monotonic() + 1.0
    while time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.01)
    assert plant.start_ns is None and not probe.got[topics.STATE_TOPIC]  # no path yet
    assert 'a publisher on /heli/path' in probe.diag_messages()[-1].message
    held['path'] = nodes[-1].create_publisher(MultiDOFJointTrajectory, topics.PATH_TOPIC,
                                              topics.LOCKSTEP_QOS)
    starts = []
    probe.node.create_subscription(Header, topics.START_TOPIC, starts.append, topics.START_QOS)
    probe.spin_until(lambda: probe.got[topics.STATE_TOPIC])
    (t_first, m), = probe.got[topics.STATE_TOPIC].items()
    ready = [d for d in probe.diag_messages() if d.message.startswith('graph ready')]
    assert starts and convert.msg_to_start(starts[0]) == (t_first,) == (plant.start_ns,)
    assert len(ready) == 1 and f'{t_first * 1e-9:.3f}' in ready[0].message
    _, x0, _ = _trim_x(settings_for)
    np.testing.assert_allclose(convert.msg_to_state(m)[1], x0[:12], atol=1e-9)


def test_real_time_path_starts_at_the_plants_start(ros, settings_for):
    """Real time: the trajectory node publishes nothing before /heli/start (WARN), then
    horizons whose path time is the stamp minus the start; a second start is an ERROR
    and changes nothing."""
    ctx, ex, nodes = ros('lockstep:=false')
    traj = _add(ex, nodes, TrajNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.PATH_TOPIC, MultiDOFJointTrajectory)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray, key=lambda m: len(probe.got[
        topics.DIAGNOSTICS_TOPIC]))
    got = _diag_until(probe, "waiting for the plant's start")
    assert got[0].level == convert.WARN and not probe.got[topics.PATH_TOPIC]
    start = traj.now_ns() + 2_000_000_000  # in the future: the path's own extension first
    pub = probe.node.create_publisher(Header, topics.START_TOPIC, topics.START_QOS)
    pub.publish(convert.start_to_msg(start))
    probe.spin_until(lambda: len(probe.got[topics.PATH_TOPIC]) >= 3)
    s = settings_for('slalom')
    for t0, m in probe.got[topics.PATH_TOPIC].items():
        _, times, p, v, _, _ = convert.msg_to_horizon_arrays(m, start)
        assert times[0] == pytest.approx((t0 - start) * 1e-9, abs=1e-12)
        ref = make_horizon(path_of(s.scenario), times[0], len(times), times[1] - times[0])
        np.testing.assert_allclose(p, ref.p, atol=1e-6)
    pub.publish(convert.start_to_msg(start + 10**9))
    got = _diag_until(probe, 'a second start')
    assert got[0].level == convert.ERROR and traj.origin_ns == start


def test_real_time_plant_reports_missing_and_stale_controls(ros, settings_for):
    """Real time: the plant says ERROR while no control comes after its start (holding
    the last command), and again when the controls stop."""
    ctx, ex, nodes = ros('lockstep:=false', 'input_timeout_s:=0.2',
                         'heli_plant:start_delay_s:=0.0')
    _add(ex, nodes, PlantNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray, key=lambda m: len(probe.got[
        topics.DIAGNOSTICS_TOPIC]))
    controls = _stand_in_graph(ctx, ex, nodes)[topics.CONTROLS_TOPIC]
    got = _diag_until(probe, 'no control received yet: holding the last command')
    assert got[0].level == convert.ERROR
    _, _, u0 = _trim_x(settings_for)
    now = nodes[0].get_clock().now().nanoseconds
    controls.publish(convert.controls_to_msg(now, u0))
    got = _diag_until(probe, 'controls stale: holding the last command')
    # stale means older than the timeout; the age is printed to the millisecond
    assert got[0].level == convert.ERROR and float(got[0].values[0].value) >= 0.2


def test_real_time_controller_reports_a_stale_state_and_a_second_plant(ros, settings_for):
    """Real time: the fast loop stops ticking with an ERROR when the state stops, and
    reports two publishers on /heli/state (a rogue plant) as an ERROR."""
    ctx, ex, nodes = ros('lockstep:=false', 'input_timeout_s:=0.2')
    fast = _add(ex, nodes, FastNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray, key=lambda m: len(probe.got[
        topics.DIAGNOSTICS_TOPIC]))
    _, x0, _ = _trim_x(settings_for)
    probe.publish(topics.STATE_TOPIC, Odometry,
                  convert.state_to_msg(fast.get_clock().now().nanoseconds, x0))
    got = _diag_until(probe, 'state stale: not ticking')
    assert got[0].level == convert.ERROR
    now_msg = lambda: convert.state_to_msg(fast.get_clock().now().nanoseconds, x0)  # noqa: E731
    probe.keep_publishing(topics.STATE_TOPIC, Odometry, now_msg)  # the plant at 100 Hz
    t_end = time.monotonic() + 1.5  # its checks settle: one publisher seen
    while time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.01)
    rogue = rclpy.create_node('rogue_plant', context=ctx)
    nodes.append(rogue)
    ex.add_node(rogue)
    pub = rogue.create_publisher(Odometry, topics.STATE_TOPIC, topics.LOCKSTEP_QOS)
    t_rogue = time.monotonic()
    rogue.create_timer(0.01, lambda: pub.publish(now_msg()))  # the node's timer watches
    got = _diag_until(probe, '2 publishers on /heli/state')
    assert got[0].level == convert.ERROR
    latency = time.monotonic() - t_rogue
    print(f'rogue plant reported after {latency:.3f} s')
    assert latency <= 2.0  # checked once a second: within two checks


def test_real_time_losses_are_counted_per_input_and_reported(ros, settings_for):
    """Real time: 30 % of the controls lost (every 3rd, 6th and 9th of ten): the plant
    counts what came and what did not, reports a WARN with the largest gap, and every
    status after carries the totals."""
    ctx, ex, nodes = ros('lockstep:=false')
    plant = _add(ex, nodes, PlantNode(context=ctx))
    probe = Probe(ctx, ex, nodes)
    probe.listen(topics.DIAGNOSTICS_TOPIC, DiagnosticArray, key=lambda m: len(probe.got[
        topics.DIAGNOSTICS_TOPIC]))
    _, _, u0 = _trim_x(settings_for)
    base = plant.now_ns()
    for k in range(100):
        if k % 10 not in (3, 6, 9):
            plant.on_controls(convert.controls_to_msg(base + k * 10 * MS, u0))
    link = plant.links['controls']
    assert link['received'] == 70 and link['lost'] == 29  # the last one lost: not yet seen
    assert link['max_gap_ns'] == 20 * MS
    got = _diag_until(probe, 'messages lost since the last report')
    assert got[0].level == convert.WARN and 'controls: ' in got[0].message
    assert 'largest gap 20 ms, expected every 10 ms' in got[0].message

    def totals():
        return [{v.key: v.value for v in d.values} for d in probe.diag_messages()
                if any(v.key == 'controls_received' and v.value == '70' for v in d.values)]
    probe.spin_until(totals)  # the plant's next status (waiting for the graph, once a second)
    assert totals()[0]['controls_lost'] == '29'

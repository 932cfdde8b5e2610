"""No message can kill a node (issue 16, item 1): property-based fuzzing of every message
the nodes subscribe to, fed straight into the subscription callbacks of in-process nodes.
Every malformed message is rejected and counted (``LoopNode.rejected``), never raised; a
well-formed one still goes through after any number of bad ones."""
import pytest

rclpy = pytest.importorskip('rclpy')
from domains import fresh_domain, node_context  # noqa: E402
from geometry_msgs.msg import Transform, Twist, Vector3Stamped  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import (  # noqa: E402
    MultiDOFJointTrajectory,
    MultiDOFJointTrajectoryPoint,
)

from heli_fast_ctrl.node import FastNode  # noqa: E402
from heli_plant.node import PlantNode  # noqa: E402
from heli_ros import convert, topics  # noqa: E402
from heli_slow_ctrl.node import SlowNode  # noqa: E402

EXAMPLES = 1000
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=list(HealthCheck))
floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.floats(-10.0, 10.0), st.just(0.0))
frames = st.sampled_from(['map_ned', 'base_link_frd', '', 'map', 'base_link', 'x' * 300])
stamps = st.tuples(st.integers(-5, 2**31 - 1), st.integers(0, 999_999_999))


def _header(draw, msg):
    """msg with a fuzzed stamp and frame id."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = draw(stamps)
    msg.header.frame_id = draw(frames)
    return msg


def _vec(draw, v):
    v.x, v.y, v.z = draw(floats), draw(floats), draw(floats)


def _quat(draw, q):
    q.x, q.y, q.z, q.w = (draw(st.one_of(floats, st.just(1.0))) for _ in range(4))


@st.composite
def joint_states(draw, names):
    pool = list(names) + ['roll', 'lateral_cyclic', 'bogus', '']
    m = _header(draw, JointState())
    n = draw(st.integers(0, 8))
    m.name = draw(st.one_of(st.just(list(names)), st.lists(st.sampled_from(pool), max_size=n)))
    k = len(m.name)
    for field in ('position', 'velocity', 'effort'):
        size = draw(st.one_of(st.just(k), st.integers(0, 9)))
        setattr(m, field, [draw(floats) for _ in range(size)])
    return m


@st.composite
def odometries(draw):
    m = _header(draw, Odometry())
    m.child_frame_id = draw(frames)
    _vec(draw, m.pose.pose.position)
    _quat(draw, m.pose.pose.orientation)
    _vec(draw, m.twist.twist.linear)
    _vec(draw, m.twist.twist.angular)
    return m


@st.composite
def paths(draw):
    m = _header(draw, MultiDOFJointTrajectory())
    m.joint_names = draw(st.lists(frames, max_size=2))
    for _ in range(draw(st.integers(0, 5))):
        pt = MultiDOFJointTrajectoryPoint()
        for field, typ in (('transforms', Transform), ('velocities', Twist),
                           ('accelerations', Twist)):
            items = []
            for _ in range(draw(st.integers(0, 2))):
                item = typ()
                _vec(draw, item.translation if typ is Transform else item.linear)
                if typ is Transform:
                    _quat(draw, item.rotation)
                items.append(item)
            setattr(pt, field, items)
        pt.time_from_start.sec = draw(st.integers(-3, 5))
        pt.time_from_start.nanosec = draw(st.integers(0, 999_999_999))
        m.points.append(pt)
    return m


@st.composite
def air_data(draw):
    m = _header(draw, Vector3Stamped())
    _vec(draw, m.vector)
    return m


@pytest.fixture(scope='module')
def nodes(cdir):
    ctx = node_context(cdir, fresh_domain())
    made = {'plant': PlantNode(context=ctx), 'slow': SlowNode(context=ctx),
            'fast': FastNode(context=ctx)}
    try:
        yield made
    finally:
        for n in made.values():
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _feeds(node, what, callback, msg, reader):
    """Feed msg; it must be accepted (the reader takes it and the count stays) or rejected
    (counted), never raise."""
    before = node.rejected.get(what, 0)
    try:
        reader(msg)
        valid = True
    except convert.MessageError:
        valid = False
    callback(msg)
    after = node.rejected.get(what, 0)
    if not valid:
        assert after == before + 1
    return after - before


CASES = {
    'controls': ('plant', 'on_controls', lambda: joint_states(topics.CONTROLS_NAMES),
                 convert.msg_to_controls),
    'state (slow)': ('slow', 'on_state', odometries, convert.msg_to_state),
    'path': ('slow', 'on_upstream', paths, convert.msg_to_horizon_arrays),
    'air data': ('slow', 'on_air_data', air_data, convert.msg_to_air_data),
    'state (fast)': ('fast', 'on_state', odometries, convert.msg_to_state),
    'attitude command': ('fast', 'on_upstream',
                         lambda: joint_states(topics.ATTITUDE_CMD_NAMES),
                         lambda m: convert.named_fields(m, topics.ATTITUDE_CMD_NAMES)),
}
KIND = {'controls': 'controls', 'state (slow)': 'state', 'path': 'path',
        'air data': 'air data', 'state (fast)': 'state', 'attitude command': 'attitude command'}


@pytest.mark.parametrize('case', list(CASES))
def test_no_message_kills_a_node(nodes, case):
    who, cb, strategy, reader = CASES[case]
    node = nodes[who]
    what = KIND[case]
    seen = {'rejected': 0, 'n': 0}

    @FUZZ
    @given(strategy())
    def feed(msg):
        seen['rejected'] += _feeds(node, what, getattr(node, cb), msg, reader)
        seen['n'] += 1
    feed()
    assert seen['n'] >= EXAMPLES
    assert seen['rejected'] > EXAMPLES // 2  # most fuzzed messages are malformed
    assert node.rejected[what] >= seen['rejected']


def test_a_good_message_still_goes_through(nodes):
    """After the fuzzing, well-formed messages stamped after the newest accepted one are
    taken (air data on the slow node, an attitude command on the fast node)."""
    slow, fast = nodes['slow'], nodes['fast']
    t = slow._last_stamp.get('air data', 0) + 1_000_000
    before = slow.rejected.get('air data', 0)
    slow.on_air_data(convert.air_data_to_msg(t, (1.0, 2.0, 3.0)))
    assert slow.rejected.get('air data', 0) == before
    assert slow.air.get(t) == (1.0, 2.0, 3.0)
    t = fast._last_stamp.get('attitude command', 0) + 50_000_000
    before = fast.rejected.get('attitude command', 0)
    fast.on_upstream(convert.joint_state(t, topics.ATTITUDE_CMD_NAMES, (0.1, 0.0, 0.2, 0.01)))
    assert fast.rejected.get('attitude command', 0) == before
    assert fast.inputs.get(t)[0] == [0.1, 0.0, 0.2, 0.01]


def test_stamp_window(nodes):
    """The window W = max(input_timeout_s, 1 s) per input: without a time of its own (0,
    as in a replay) a node takes any stamp; a stream going back by more than W is refused;
    a stamp more than W after the node's time is refused; when the node's own time goes
    back (a restarted plant) the input's history is forgotten."""
    slow, plant = nodes['slow'], nodes['plant']
    s = 1_000_000_000

    def air(t):
        before = slow.rejected.get('air data', 0)
        slow.on_air_data(convert.air_data_to_msg(t, (0.0, 0.0, 0.0)))
        return slow.rejected.get('air data', 0) == before  # taken

    assert slow.now_ns() == 0  # no /clock in this test: sim time 0
    base = slow._last_stamp.get('air data', 0)
    assert air(base + 40 * s)  # far ahead of time 0: a replay of a later flight
    assert air(base + 39 * s + 500_000_000)  # back within W
    assert not air(base + 38 * s)  # back by 2 s > W
    u = convert.controls_to_msg

    def control(t):
        before = plant.rejected.get('controls', 0)
        plant.on_controls(u(t, (0.0, 0.0, 0.0, 0.0)))
        return plant.rejected.get('controls', 0) == before

    t_plant = plant.t
    plant.t = 100 * s  # the plant's own (lockstep) time
    plant._last_stamp['controls'] = 100 * s
    assert not control(106 * s)  # > W after the plant's own time
    assert control(100 * s + 500_000_000)
    plant.t = 2 * s  # the plant's time went back (restarted): the history is forgotten
    assert control(2 * s)
    plant.t = t_plant


# -- on a running graph ------------------------------------------------------------------
RUNNING = 1000  # malformed messages per topic sent into the running graph


@st.composite
def starts(draw):
    from std_msgs.msg import Header
    m = Header()
    m.stamp.sec, m.stamp.nanosec = draw(stamps)
    m.frame_id = draw(frames)
    return m


def _malformed(strategy, reader, n):
    """n messages of the strategy that the reader refuses (drawn by hypothesis)."""
    got = []

    @settings(max_examples=3 * n // 2, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(strategy())
    def draw(msg):
        if len(got) < n:
            try:
                reader(msg)
            except Exception:  # noqa: BLE001 (what the node's receive() refuses)
                got.append(msg)
    draw()
    assert len(got) == n, f'only {len(got)} malformed messages drawn'
    return got


def test_fuzzing_a_running_graph_kills_no_node_and_counts_every_rejection(cdir):
    """The four nodes flying in real time in one executor; a fuzzer node sends RUNNING
    malformed messages (hypothesis) on each of the six subscribed topics while they fly.
    No callback raises (the executor would re-raise it here), every node keeps running
    (the plant flies to its end), and each subscriber counts each message it refused (of
    /heli/start, latched with depth 1, a reader that is busy keeps only the latest of
    those that came meanwhile: fewer are delivered than sent)."""
    from std_msgs.msg import Header

    from heli_traj.node import TrajNode
    streams = {  # topic: (type, messages, [(node, what it calls the input)])
        topics.STATE_TOPIC: (Odometry, _malformed(odometries, convert.msg_to_state, RUNNING),
                             [('slow', 'state'), ('fast', 'state')]),
        topics.PATH_TOPIC: (MultiDOFJointTrajectory, _malformed(
            paths, convert.msg_to_horizon_arrays, RUNNING), [('slow', 'path')]),
        topics.ATTITUDE_CMD_TOPIC: (JointState, _malformed(
            lambda: joint_states(topics.ATTITUDE_CMD_NAMES),
            lambda m: convert.named_fields(m, topics.ATTITUDE_CMD_NAMES), RUNNING),
            [('fast', 'attitude command')]),
        topics.CONTROLS_TOPIC: (JointState, _malformed(
            lambda: joint_states(topics.CONTROLS_NAMES), convert.msg_to_controls, RUNNING),
            [('plant', 'controls')]),
        topics.AIR_DATA_TOPIC: (Vector3Stamped, _malformed(
            air_data, convert.msg_to_air_data, RUNNING),
            [('slow', 'air data'), ('fast', 'air data')]),
        topics.START_TOPIC: (Header, _malformed(starts, convert.msg_to_start, RUNNING),
                             [('traj', 'start')]),
    }
    from rclpy.executors import SingleThreadedExecutor
    ctx = node_context(cdir, fresh_domain(), 'lockstep:=false', 'heli_plant:duration_s:=15.0',
                       'heli_plant:start_delay_s:=0.2')
    graph = {'traj': TrajNode(context=ctx), 'slow': SlowNode(context=ctx),
             'fast': FastNode(context=ctx), 'plant': PlantNode(context=ctx)}
    fuzzer = rclpy.create_node('fuzzer', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    try:
        for n in (*graph.values(), fuzzer):
            ex.add_node(n)
        pubs = {t: fuzzer.create_publisher(typ, t, topics.START_QOS if t == topics.START_TOPIC
                                           else topics.LOCKSTEP_QOS)
                for t, (typ, _, _) in streams.items()}
        sent = {t: 0 for t in streams}

        def send():  # one message per topic every 10 ms: 10 s of fuzzing
            if not graph['plant'].started:
                return
            for t, (_, msgs, _) in streams.items():
                if sent[t] < len(msgs):
                    pubs[t].publish(msgs[sent[t]])
                    sent[t] += 1
        fuzzer.create_timer(0.01, send)
        import time
        t_end = time.monotonic() + 60.0
        while not graph['plant'].finished and time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.01)
        for _ in range(100):  # the last messages delivered
            ex.spin_once(timeout_sec=0.01)
        assert graph['plant'].finished and graph['plant'].failed is None
        assert all(n == RUNNING for n in sent.values()), sent
        for t, (_, _, subscribers) in streams.items():
            for who, what in subscribers:
                n = graph[who].rejected.get(what, 0)
                if t == topics.START_TOPIC:  # kept depth 1 (START_QOS): some coalesced
                    assert RUNNING // 2 < n <= RUNNING, (t, who, n)
                else:
                    assert n == RUNNING, (t, who, what, n)
    finally:
        ex.shutdown()
        for n in (*graph.values(), fuzzer):
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)

"""The live view (heli_view): a Foxglove WebSocket client (the ``websockets`` package) on a
running in-process graph receives every topic with schemas that decode to the values the
graph published; the view never changes a lockstep flight; its scene messages; a port in
use and a client that goes away mid-flight; a bag served with ``heli play --view``."""
import math
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('rclpy')
pytest.importorskip('websockets')

from domains import fresh_domain  # noqa: E402
from mcap.records import Schema  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from heli_ros import convert, topics  # noqa: E402
from heli_view.node import SCENE_TOPICS, SceneEncoder, leading_stamp  # noqa: E402

BIN = Path(sys.executable).parent
#: the watched flight's end [ns]
END_NS = 11_000_000_000


def Client(port: int, stop_after: int | None = None):
    """A client of the view on this machine that keeps what it receives."""
    from heli_bringup.view import Subscriber
    return Subscriber('127.0.0.1', port, keep=True, stop_after=stop_after)


def decoded(c, topic: str) -> list:
    """Every message of topic a client received, decoded with the schema the server
    advertised for it."""
    (ch,) = [ch for ch in c.channels.values() if ch['topic'] == topic]
    assert ch['encoding'] == 'cdr' and ch['schemaEncoding'] == 'ros2msg'
    decode = DecoderFactory().decoder_for('cdr', Schema(
        id=0, name=ch['schemaName'], encoding='ros2msg', data=ch['schema'].encode()))
    return [(t, decode(data)) for t, data in c.messages[topic]]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class View:
    """The view node in its own rclpy context, spun in a thread of this process."""

    def __init__(self, domain: int, *overrides: str):
        from rclpy.executors import SingleThreadedExecutor

        from heli_bringup.graph import init_context
        from heli_view.node import ViewNode
        args = ['--ros-args', '-p', 'port:=0']
        for o in overrides:
            args += ['-p', o]
        self.ctx = init_context(domain, args)
        self.node = ViewNode(context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        from heli_view.node import spin
        spin(self.node, self.ex, self.stop.is_set)  # (as the node's main runs it)

    def close(self):
        from heli_bringup.graph import teardown
        self.stop.set()
        self.thread.join(10)
        teardown(self.ex, [self.node], self.ctx)


def _bag_messages(bag: Path) -> dict:
    """{topic: {log time ns: decoded message}} of a bag (/diagnostics: {log time: [every
    node's message]}, several nodes reporting at one time)."""
    from mcap.reader import make_reader
    out = {}
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, ch, msg, dec in reader.iter_decoded_messages():
            if ch.topic == topics.DIAGNOSTICS_TOPIC:
                out.setdefault(ch.topic, {}).setdefault(msg.log_time, []).append(dec)
            else:
                out.setdefault(ch.topic, {})[msg.log_time] = dec
    return out


def _values(m):
    """A decoded message's fields as nested plain values (for equality)."""
    if isinstance(m, (list, tuple)):
        return [_values(v) for v in m]
    if hasattr(m, '__slots__'):
        return {k: _values(getattr(m, k)) for k in m.__slots__}
    if isinstance(m, float) and math.isnan(m):
        return 'nan'
    return m


@pytest.fixture(scope='module')
def watched(tmp_path_factory):
    """An estimated hover on the rotor plant through the graph with the view attached
    (relaying every message: relay_hz 0) and two clients: one stays, one leaves after 300
    messages; the flight recorded."""
    from heli_bringup.graph import run_graph
    from heli_common.config import config_dir
    dom = fresh_domain()
    view = View(dom, 'scenario:=hover', 'relay_hz:=0.0')
    stays = Client(view.node.relay.port)
    leaves = Client(view.node.relay.port, stop_after=300)
    time.sleep(1.0)  # the clients have the channels and are subscribed
    bag = tmp_path_factory.mktemp('watched') / 'bag'
    vehicle = str(config_dir() / 'vehicles' / 'bo105_rotor.yaml')
    try:
        res, metrics, _ = run_graph('hover', vehicle=vehicle, duration_s=11.0, domain_id=dom,
                                    bag_dir=bag, sensing='estimated', observers=1)
        time.sleep(1.0)  # the last messages to the clients
    finally:
        stays.close()
        leaves.close()
        counts = dict(view.node.relay.counts)
        view.close()
    return {'res': res, 'metrics': metrics, 'bag': bag, 'client': stays, 'left': leaves,
            'counts': counts, 'vehicle': vehicle}


def test_a_client_receives_every_topic_with_schemas_that_decode_to_what_was_published(watched):
    c = watched['client']
    assert c.error is None
    recorded = _bag_messages(watched['bag'])
    graph_topics = set(recorded) - set(SCENE_TOPICS)
    assert topics.TRUTH_TOPIC in graph_topics and topics.IMU_TOPIC in graph_topics
    missing = (graph_topics | set(SCENE_TOPICS)) - set(c.messages)
    assert not missing, f'the client got nothing on {sorted(missing)}'
    for topic in sorted(graph_topics):
        got = decoded(c, topic)
        rec = recorded[topic]
        # every message relayed is one the graph published, stamped as it was, with its
        # values; and (lockstep, a reader with a 100-sample history) all of them arrived
        if topic == topics.DIAGNOSTICS_TOPIC:  # several nodes report at one time: by node
            got = [((t, m.status[0].name), m) for t, m in got]
            rec = {(t, m.status[0].name): m for t, ms in rec.items() for m in ms}
        got = dict(got)
        assert len(got) == len(c.messages[topic]), f'{topic}: a message twice'
        # every message the graph published reached the client, stamped as published,
        # with its values (lockstep, a reader with a 100-sample history loses none) ...
        for key, m in rec.items():
            assert key in got, f'{topic}: the client missed the message of {key}'
            assert _values(got[key]) == _values(m), topic
        # ... and nothing else: but what the nodes publish at the flight's end, which the
        # runner stops recording at once it has its metrics' samples
        extra = {k for k in set(got) - set(rec)
                 if (k[0] if isinstance(k, tuple) else k) < END_NS}
        assert not extra, (topic, sorted(extra)[:5])
    # the scene: the client's /tf is the bag's (the view and the recorder draw the same)
    tf = dict(decoded(c, topics.TF_TOPIC))
    assert len(tf) == len(recorded[topics.TF_TOPIC])
    for t, m in list(recorded[topics.TF_TOPIC].items())[::50]:
        assert _values(tf[t]) == _values(m)
    # the server's time is the sim time: /clock's, up to the flight's end
    assert c.times and max(c.times) == END_NS
    assert all(b >= a for a, b in zip(c.times, c.times[1:]))


def test_a_client_that_leaves_mid_flight_changes_nothing(watched):
    assert watched['left'].error is None and watched['left'].received == 300
    assert watched['metrics']['status'] == 'ok'
    # the view went on relaying after it left
    assert watched['counts'][topics.TRUTH_TOPIC] == watched['res'].counts['state']


def test_the_view_does_not_change_the_flight(watched):
    """The same lockstep flight without the view: the same states, bit for bit."""
    from heli_bringup.graph import run_graph
    res, metrics, _ = run_graph('hover', vehicle=watched['vehicle'], duration_s=11.0,
                                domain_id=fresh_domain(), sensing='estimated')
    np.testing.assert_array_equal(res.x, watched['res'].x)
    np.testing.assert_array_equal(res.x_est, watched['res'].x_est)
    assert metrics['pos_err_max_m'] == watched['metrics']['pos_err_max_m']


def test_a_sampling_view_does_not_change_a_lockstep_flight_and_its_time_runs_forward():
    """The default view (relay_hz 50: best-effort readers of depth 1, one message per topic
    and period) with a client, on a lockstep flight: the same states as without it, the
    server's time never going back, at most about one state per period relayed."""
    from heli_bringup.graph import run_graph
    dom = fresh_domain()
    view = View(dom, 'scenario:=hover_reposition')
    client = Client(view.node.relay.port)
    time.sleep(1.0)
    try:
        t0 = time.monotonic()
        res, _, _ = run_graph('hover_reposition', duration_s=4.0, domain_id=dom, observers=1)
        wall = time.monotonic() - t0
        time.sleep(1.0)
    finally:
        client.close()
        view.close()
    alone, _, _ = run_graph('hover_reposition', duration_s=4.0, domain_id=fresh_domain())
    np.testing.assert_array_equal(res.x, alone.x)
    assert client.times and all(b >= a for a, b in zip(client.times, client.times[1:]))
    states = client.counts[topics.STATE_TOPIC]
    assert 0 < states <= 50 * (wall + 2.0) < 801, (states, wall)  # 801 states were flown


def test_the_scene_messages_hold_the_aircraft_in_ros_frames(watched):
    """/tf's map -> base_link is the truth's pose converted (REP 103), the markers are in
    map, the helicopter where /tf puts the aircraft."""
    from heli_common.rotations import enu_flu_pose
    recorded = _bag_messages(watched['bag'])
    truth = recorded[topics.TRUTH_TOPIC]
    for t, m in list(recorded[topics.TF_TOPIC].items())[::100]:
        (tr,) = m.transforms
        assert (tr.header.frame_id, tr.child_frame_id) == ('map', 'base_link')
        s = truth[t]
        q = s.pose.pose.orientation
        phi, theta, psi = convert.euler_from_quaternion(q)
        p = s.pose.pose.position
        pos, rot = enu_flu_pose([p.x, p.y, p.z], phi, theta, psi)
        got = tr.transform
        np.testing.assert_allclose([got.translation.x, got.translation.y, got.translation.z],
                                   pos, atol=1e-12)
        np.testing.assert_allclose([got.rotation.x, got.rotation.y, got.rotation.z,
                                    got.rotation.w], rot, atol=1e-9)
    statics = recorded[topics.TF_STATIC_TOPIC]
    assert sorted(statics) == [k * 1_000_000_000 for k in range(12)]  # 0, 1, .., 11 s
    for static in statics.values():
        assert {(s.header.frame_id, s.child_frame_id) for s in static.transforms} == {
            ('map', 'map_ned'), ('base_link', 'base_link_frd')}
    arrays = list(recorded[topics.SCENE_TOPIC].values())
    namespaces = {mk.ns for a in arrays for mk in a.markers}
    assert namespaces == {'helicopter', 'commanded', 'horizon', 'flown'}  # no gates: hover
    assert all(mk.header.frame_id == 'map' for a in arrays for mk in a.markers)
    last = {mk.ns: mk for a in arrays for mk in a.markers}
    assert len(last['flown'].points) > 40  # 11 s at a point every 0.2 s


def test_leading_stamp_reads_the_stamp_of_every_stamped_graph_message():
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Header
    t = 1_797_000_123_456_789_012
    x = np.zeros(12)
    for m in (convert.state_to_msg(t, x), convert.joint_state(t, topics.ATTITUDE_CMD_NAMES,
                                                              [0.0] * 4),
              Clock(clock=convert.to_stamp(t)), Header(stamp=convert.to_stamp(t)),
              convert.diagnostics(t, 'heli_plant', convert.OK, 'ok')):
        assert leading_stamp(serialize_message(m)) == t, type(m)


def test_the_scene_encoder_writes_messages_rclpy_and_rosbags_decode():
    from rclpy.serialization import deserialize_message
    from rosbags.typesys import Stores, get_typestore
    from visualization_msgs.msg import MarkerArray
    enc = SceneEncoder(scene_hz=10.0)
    x = np.zeros(12)
    x[0:3] = (10.0, 20.0, -30.0)
    out = enc.on_state(0, x)
    assert [o[0] for o in out] == [topics.TF_TOPIC, topics.SCENE_TOPIC]
    store = get_typestore(Stores.ROS2_JAZZY)
    tf = store.deserialize_cdr(out[0][2], 'tf2_msgs/msg/TFMessage')
    v = tf.transforms[0].transform.translation
    assert (v.x, v.y, v.z) == (20.0, 10.0, 30.0)
    markers = deserialize_message(out[1][2], MarkerArray).markers
    assert [mk.ns for mk in markers] == ['helicopter'] * 5  # no tracks yet: one point
    # the helicopter again after 0.1 s (10 Hz), the tracks once a second
    assert [o[0] for o in enc.on_state(50_000_000, x)] == [topics.TF_TOPIC]
    assert [o[0] for o in enc.on_state(100_000_000, x)] == [topics.TF_TOPIC, topics.SCENE_TOPIC]
    x[0] = 20.0
    late = enc.on_state(1_000_000_000, x)
    kinds = {mk.ns: mk.type for mk in deserialize_message(late[1][2], MarkerArray).markers}
    assert kinds['flown'] == 4 and kinds['helicopter'] in (1, 2, 3)  # LINE_STRIP; shapes
    with pytest.raises(ValueError, match='scene_hz'):
        SceneEncoder(scene_hz=0.0)


def test_a_port_in_use_is_one_clear_line():
    from heli_common.config import ConfigError
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(ConfigError, match=f'cannot listen on 127.0.0.1:{port}.*in use'):
            View(fresh_domain(), f'port:={port}')
        out = subprocess.run([str(BIN / 'view_node'), '--ros-args', '-p', f'port:={port}'],
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 2
        assert out.stderr.strip().splitlines()[-1].startswith(
            f'heli_view: configuration error: the live view cannot listen on 127.0.0.1:{port}')


def test_heli_fly_view_with_its_port_in_use_flies_without_it(tmp_path):
    import os
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain()))
        out = subprocess.run([str(BIN / 'heli'), 'fly', 'hover_reposition', '--duration', '3',
                              '--view', '--view-port', str(port)], capture_output=True,
                             text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr
    said = [ln for ln in out.stderr.splitlines() if 'live view' in ln]
    assert len(said) == 1 and f'127.0.0.1:{port} is in use' in said[0], out.stderr
    assert 'ROS 2 graph' in out.stdout


def test_heli_fly_view_serves_the_flight(tmp_path):
    """The view as its own process around a real-time flight (as a user runs it): a
    client that connects while it flies gets the state, sampled."""
    import os
    port = free_port()
    env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain()))
    proc = subprocess.Popen([str(BIN / 'heli'), 'fly', 'hover', '--realtime', '--duration',
                             '11', '--view', '--view-port', str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        t_end = time.monotonic() + 60
        client = None
        while client is None and time.monotonic() < t_end and proc.poll() is None:
            try:
                client = Client(port)
            except ConnectionError:
                time.sleep(0.2)
        assert client is not None, 'the view never listened'
        out, err = proc.communicate(timeout=90)
        client.close()
        states = decoded(client, topics.STATE_TOPIC)
        assert states[0][1].header.frame_id == 'map_ned'
        # sampled at relay_hz (50 Hz by default) of the 200 Hz states, in their order
        assert 0 < len(states) <= 1.3 * 50 * 11.5, len(states)
        assert all(b[0] > a[0] for a, b in zip(states, states[1:]))
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert f'live view on ws://127.0.0.1:{port}' in err


def test_heli_play_view_serves_a_bag_with_its_time(watched):
    from heli_bringup.view import serve_bag
    got = {}

    def ready(relay):
        got['client'] = Client(relay.port)
        time.sleep(0.5)
    counts = serve_bag(watched['bag'], rate=20.0, port=0, ready=ready)
    c = got['client']
    n, t_end = -1, time.monotonic() + 20
    while c.received != n and time.monotonic() < t_end:  # until the client has it all
        n = c.received
        time.sleep(0.5)
    c.close()
    recorded = _bag_messages(watched['bag'])
    assert counts == {t: sum(map(len, v.values())) if t == topics.DIAGNOSTICS_TOPIC else len(v)
                      for t, v in recorded.items()}
    assert set(c.messages) == set(recorded)
    assert max(c.times) == max(recorded[topics.TRUTH_TOPIC])

"""The live view: a Foxglove WebSocket server that relays the running graph, and its scene.

``ros2 run heli_view view_node`` (or ``heli view``, ``heli fly --view``) joins the graph on
``$ROS_DOMAIN_ID``, lockstep or real time, and serves it at ``ws://host:port`` (parameters
``host``, ``port``; Foxglove: Open connection > Foxglove WebSocket):

- every topic the graph has, discovered as it appears (once a second), is relayed: the
  CDR bytes unchanged, on a channel whose schema is the type's ``ros2msg`` definition
  (what a bag holds), stamped with the message's header stamp; sampled (below);
- the samples' time is broadcast as the server's time: /clock's in lockstep (sim time),
  the true states' stamps in real time (a client's plots and playback follow the flight);
- the 3D scene (heli_view.scene) from the true state (/heli/truth when the graph has it,
  else /heli/state) and the commanded path: /tf (map -> base_link, at every state),
  /tf_static (map -> map_ned, base_link -> base_link_frd; sent again with every whole
  scene, since a WebSocket client that subscribes late gets no history),
  /heli/scene/markers (the
  helicopter at ``scene_hz``, the whole scene every second, of the states' time). The
  markers go onto the ROS graph too (RViz: fixed frame ``map``; transient-local, the
  latest message kept: a late joiner gets the helicopter at once and the tracks within a
  second); /tf cannot (tf2_msgs is not on PyPI: heli_ros.interfaces). The scene is drawn
  from the states the view takes: with sampling, /tf and the helicopter move at about
  relay_hz of wall time.

It never feeds the flight: a start-barrier observer (heli_ros.start) that publishes
nothing the nodes read. It samples: every 1/``relay_hz`` it relays the latest message of
each topic (best-effort readers of depth 1: a sample the view does not take is replaced by
the next one, and no writer waits for the view). Taking every message of a lockstep graph
(``relay_hz`` 0: reliable readers keeping the last 100) costs about a core in rclpy's
executor, which a 2-core machine takes from the flight (heli bench --view). A port
already in use is one line and exit status 2; a client that goes away is the server's
business, the relay goes on.

:class:`SceneEncoder` writes the same scene messages into bags (heli_bringup.graph).
"""
from __future__ import annotations

import struct

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from heli_common.config import ConfigError
from heli_common.scenario import load_scenario, scenario_path
from heli_common.state import ATT, POS
from heli_ros import convert, params, topics
from heli_ros.interfaces import InterfaceError, message_definition
from heli_ros.loop_node import spin_node

from .scene import STATIC_TRANSFORMS, Scene, Shape, Transform

MARKER_ARRAY = 'visualization_msgs/msg/MarkerArray'
#: /tf as tf2's broadcaster offers it (reliable, volatile, depth 100); /tf_static as its
#: static broadcaster (transient-local, the one message); the markers transient-local with
#: the latest message kept (a viewer or ``ros2 topic echo`` that joins late, or after the
#: flight, gets the scene as it last was)
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: {topic: (type, QoS offered)} of the scene's messages
SCENE_TOPICS = {topics.TF_TOPIC: (topics.TF_TYPE, TF_QOS),
                topics.TF_STATIC_TOPIC: (topics.TF_TYPE, LATCHED_QOS),
                topics.SCENE_TOPIC: (MARKER_ARRAY, LATCHED_QOS)}
#: how often the whole scene (the tracks, the path ahead) and the static transforms are
#: sent again [s, of the states' time: sim time in lockstep]
LINES_PERIOD_S = 1.0
#: visualization_msgs/Marker types
_MARKER_TYPE = {'cube': 1, 'sphere': 2, 'cylinder': 3, 'line_strip': 4}
#: relay_hz 0 (every message): the relay's readers keep the last samples per topic (a slow
#: relay loses its own)
RELAY_DEPTH = 100
#: topics relayed reliably whatever relay_hz (transient-local: the latest sample is
#: what a late reader needs)
_LATCHED = (topics.CLOCK_TOPIC, topics.START_TOPIC)


def _stamp(t_ns: int) -> dict:
    return {'sec': int(t_ns // 1_000_000_000), 'nanosec': int(t_ns % 1_000_000_000)}


def _xyz(v) -> dict:
    return {'x': float(v[0]), 'y': float(v[1]), 'z': float(v[2])}


def _quat(q) -> dict:
    return {'x': float(q[0]), 'y': float(q[1]), 'z': float(q[2]), 'w': float(q[3])}


def _encoder(type_name: str):
    """A function plain values -> CDR of type_name, written from its definition (so also
    for tf2_msgs/msg/TFMessage, which has no Python class here)."""
    from mcap_ros2._dynamic import serialize_dynamic
    return serialize_dynamic(type_name, message_definition(type_name))[type_name]


class SceneEncoder:
    """The scene as ROS 2 messages: feed it the true states and the commanded paths, as
    messages' values; each call returns what to send, [(topic, t_ns, CDR bytes)].

    scenario: for its gates (None: none); scene_hz [Hz]: the helicopter's updates."""

    def __init__(self, scenario=None, scene_hz: float = 20.0):
        if not scene_hz > 0:
            raise ValueError(f'scene_hz must be > 0, got {scene_hz!r}')
        self.scene = Scene(scenario, track_period_s=0.2, max_points=1500)
        self.tf = _encoder(topics.TF_TYPE)
        self.markers = _encoder(MARKER_ARRAY)
        self.model_period_ns = round(1e9 / scene_hz)
        self.lines_period_ns = round(LINES_PERIOD_S * 1e9)
        self.next_model_ns = None
        self.next_lines_ns = None
        #: the topic whose states draw the aircraft (on_message)
        self.drawn_topic = topics.STATE_TOPIC

    def _tf(self, t_ns: int, transforms) -> bytes:
        return self.tf({'transforms': [
            {'header': {'stamp': _stamp(t_ns), 'frame_id': tr.parent},
             'child_frame_id': tr.child,
             'transform': {'translation': _xyz(tr.translation), 'rotation': _quat(tr.rotation)}}
            for tr in transforms]})

    def _marker_array(self, t_ns: int, shapes: list[Shape]) -> bytes:
        return self.markers({'markers': [
            {'header': {'stamp': _stamp(t_ns), 'frame_id': topics.ENU_FRAME}, 'ns': s.ns,
             'id': s.id, 'type': _MARKER_TYPE[s.kind], 'action': 0,
             'pose': {'position': _xyz(s.position), 'orientation': _quat(s.orientation)},
             'scale': _xyz(s.scale),
             'color': dict(zip('rgba', map(float, s.color))),
             'points': [] if s.points is None else [_xyz(p) for p in s.points]}
            for s in shapes]})

    def static(self, t_ns: int) -> list:
        """The fixed transforms (/tf_static)."""
        return [(topics.TF_STATIC_TOPIC, t_ns, self._tf(t_ns, STATIC_TRANSFORMS))]

    def on_state(self, t_ns: int, x) -> list:
        """A true state x [SI; NED/FRD, heli_common.state order] at t_ns [ns]: /tf, and the
        markers when due: the helicopter at scene_hz, the whole scene every
        LINES_PERIOD_S."""
        tr: Transform = self.scene.add_state(t_ns, x[POS], *x[ATT])
        out = [(topics.TF_TOPIC, t_ns, self._tf(t_ns, [tr]))]
        shapes = []
        if self.next_lines_ns is None or t_ns >= self.next_lines_ns:
            # the whole scene (so the latest message always has the helicopter)
            self.next_lines_ns = t_ns + self.lines_period_ns
            self.next_model_ns = t_ns + self.model_period_ns
            shapes = self.scene.shapes()
        elif t_ns >= self.next_model_ns:
            self.next_model_ns = t_ns + self.model_period_ns
            shapes = self.scene.helicopter()
        if shapes:
            out.append((topics.SCENE_TOPIC, t_ns, self._marker_array(t_ns, shapes)))
        return out

    def on_path(self, t_ns: int, p_N) -> None:
        """A commanded path at t_ns [ns]: its points [m; NED] (k, 3)."""
        self.scene.add_path(t_ns, p_N)

    def on_message(self, topic: str, t_ns: int, msg) -> list:
        """The one driver of the scene from the graph's messages (the view, the recorder,
        a served bag): msg, decoded, of topic at t_ns [ns]. The true state draws the
        aircraft: /heli/truth once one has come (estimated sensing), else /heli/state; the
        path feeds the commanded tracks; /tf_static goes with the first state drawn and
        again with every whole scene (a viewer that joins late gets it). A malformed
        message is skipped (its consumers report it). Returns what to send, as on_state."""
        if topic == topics.TRUTH_TOPIC:
            self.drawn_topic = topic
        try:
            if topic == topics.PATH_TOPIC:
                self.on_path(t_ns, convert.msg_to_horizon_arrays(msg)[2])
                return []
            if topic != self.drawn_topic:
                return []
            x = convert.msg_to_state(msg)[1]
        except convert.MessageError:
            return []
        whole = self.next_lines_ns is None or t_ns >= self.next_lines_ns
        out = self.on_state(t_ns, x)
        return out + self.static(t_ns) if whole else out


class Relay:
    """A Foxglove WebSocket server with one channel per topic: ROS 2 CDR passed through,
    the schema the type's ros2msg definition. ``port`` 0: any free port (``self.port``).
    A port that cannot be bound is a ConfigError naming it."""

    def __init__(self, host: str, port: int, name: str = 'heli-fc'):
        import foxglove
        self._foxglove = foxglove
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name=name, host=host, port=port, context=self.context,
                capabilities=[foxglove.Capability.Time])
        except RuntimeError as exc:
            raise ConfigError(f'the live view cannot listen on {host}:{port}: {exc} (another '
                              'view or foxglove_bridge running? -p port:=N, 0 for any free '
                              'port)') from None
        self.port = self.server.port
        self.channels: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def url(self, host: str) -> str:
        return f'ws://{host}:{self.port}'

    def add(self, topic: str, type_name: str) -> None:
        """A channel for topic, of type 'pkg/msg/Type' (once)."""
        if topic in self.channels:
            return
        schema = self._foxglove.Schema(name=type_name, encoding='ros2msg',
                                       data=message_definition(type_name).encode())
        self.channels[topic] = self._foxglove.Channel(topic, schema=schema,
                                                      message_encoding='cdr',
                                                      context=self.context)
        self.counts[topic] = 0

    def log(self, topic: str, t_ns: int, data: bytes) -> None:
        """One message (CDR) at t_ns [ns], to the clients subscribed to its topic."""
        self.channels[topic].log(bytes(data), log_time=int(t_ns))
        self.counts[topic] += 1

    def time(self, t_ns: int) -> None:
        """The server's time [ns] (sim time in lockstep)."""
        self.server.broadcast_time(int(t_ns))

    def close(self) -> None:
        for ch in self.channels.values():
            ch.close()
        self.server.stop()


def leading_stamp(data: bytes) -> int:
    """The stamp [ns] of a CDR message whose first field is a std_msgs/Header or a
    builtin_interfaces/Time (sec int32, nanosec uint32 after the 4-byte encapsulation
    header; its second byte says the byte order), read without decoding the rest."""
    order = '<' if data[1] & 1 else '>'
    sec, nanosec = struct.unpack_from(order + 'iI', data, 4)
    return sec * 1_000_000_000 + nanosec


class ViewNode(Node):
    """The live view (module docstring). ``self.relay.port`` is the port served."""

    def __init__(self, **kwargs):
        super().__init__('heli_view', **kwargs)
        from heli_common import schema
        defaults = schema.load_node_parameters('heli_view', 'default')
        self.params = params.declare(self, 'heli_view', defaults, lambda values: None)
        from rosidl_runtime_py.utilities import get_message
        self._get_message = get_message
        from rclpy.serialization import deserialize_message
        self._deserialize = deserialize_message
        scenario = load_scenario(scenario_path(self.params['scenario']))
        self.scene = SceneEncoder(scenario, self.params['scene_hz'])
        self.relay = Relay(self.params['host'], self.params['port'])
        for topic, (typ, _) in SCENE_TOPICS.items():
            self.relay.add(topic, typ)
        from visualization_msgs.msg import MarkerArray
        self._markers_pub = self.create_publisher(MarkerArray, topics.SCENE_TOPIC,
                                                  SCENE_TOPICS[topics.SCENE_TOPIC][1])
        self.subs: dict[str, object] = {}
        self.skipped: dict[str, str] = {}  # topics not relayed, and why
        self._time_ns = -1  # the server's time broadcast last [ns]
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.get_logger().info(f'live view on {self.relay.url(self.params["host"])} (scenario '
                               f'{scenario.name}): Foxglove > Open connection > Foxglove '
                               'WebSocket')
        self.discover()
        self.create_timer(1.0, self.discover)

    def discover(self) -> None:
        """Subscribe to the graph's topics (heli_ros.topics.GRAPH_TOPICS, at once: a view
        started before a flight whose plant waits for it, heli fly --view, gets the flight
        from its start) and to every other topic the graph lists with a publisher."""
        own = set(SCENE_TOPICS)
        for topic, (type_name, offered) in topics.GRAPH_TOPICS.items():
            if topic not in self.subs:
                self._subscribe(topic, type_name, offered)
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in own or topic in self.skipped:
                continue
            info = self.get_publishers_info_by_topic(topic)
            if info:  # (only readers so far: later)
                self._subscribe(topic, types[0], info[0].qos_profile)
        if self.count_publishers(topics.TRUTH_TOPIC):  # the truth draws the aircraft
            self.scene.drawn_topic = topics.TRUTH_TOPIC

    def _subscribe(self, topic: str, type_name: str, offered: QoSProfile) -> None:
        """Relay topic (sampled: best-effort readers of depth 1, /clock and /heli/start
        reliable and transient-local of depth 1; relay_hz 0: its publishers' reliability
        and durability, the last RELAY_DEPTH samples kept); a type without a Python class
        or a definition here is skipped, said once."""
        try:
            typ = self._get_message(type_name)
            self.relay.add(topic, type_name)
        except (AttributeError, ModuleNotFoundError, ValueError, InterfaceError) as exc:
            self.skipped[topic] = f'{type_name}: {exc}'
            self.get_logger().warning(f'{topic} not relayed: {self.skipped[topic]}')
            return
        if self.params['relay_hz'] <= 0:
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RELAY_DEPTH,
                             reliability=offered.reliability, durability=offered.durability)
        elif topic in _LATCHED:
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=offered.reliability, durability=offered.durability)
        else:
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE)
        self.subs[topic] = self.create_subscription(typ, topic, self._callback(topic, typ), qos,
                                                    raw=True)

    def _callback(self, topic: str, typ):
        leading = next(iter(typ.get_fields_and_field_types().values()), '')
        stamped = leading in ('std_msgs/Header', 'builtin_interfaces/Time')
        hz = self.params['relay_hz']
        period_ns = round(1e9 / hz) if hz > 0 else 0
        wall = self._wall
        next_ns = [0]  # the wall time [ns] this topic is relayed again (sampled)

        def cb(data: bytes) -> None:
            t = leading_stamp(data) if stamped else self.get_clock().now().nanoseconds
            if topic == topics.TRUTH_TOPIC:
                self.scene.drawn_topic = topic
            if topic in (topics.PATH_TOPIC, self.scene.drawn_topic):
                self._scene(topic, t, self._deserialize(data, typ))  # (every one it gets)
            if period_ns:  # at most one message per period and topic
                now = wall.now().nanoseconds
                if now < next_ns[0]:
                    return
                next_ns[0] = now + period_ns
            if (topic == topics.CLOCK_TOPIC or topic == self.scene.drawn_topic) and \
                    t > self._time_ns:  # the server's time, never backwards (real time has
                self._time_ns = t      # no /clock: the states' stamps)
                self.relay.time(t)
            self.relay.log(topic, t, data)
        return cb

    def _scene(self, topic: str, t: int, m) -> None:
        for topic_out, t_out, data in self.scene.on_message(topic, t, m):
            self.relay.log(topic_out, t_out, data)
            if topic_out == topics.SCENE_TOPIC:
                self._markers_pub.publish(data)  # (rclpy publishes serialized bytes)

    def destroy_node(self):
        self.relay.close()
        super().destroy_node()


def relay_step(node, spin_once) -> None:
    """One turn of the view: every 1/relay_hz take what is ready (each reader's latest
    message, the timers: spin_once(0) as many times), then sleep to the next period;
    relay_hz 0: spin_once(0.1), as messages come. spin_once(timeout_s) runs the node's
    executor once."""
    import time
    hz = node.params['relay_hz']
    if hz <= 0:
        spin_once(0.1)
        return
    t_next = time.monotonic() + 1.0 / hz
    for _ in range(len(node.subs) + 4):
        spin_once(0.0)
    time.sleep(max(0.0, t_next - time.monotonic()))


def spin(node, executor, stop=lambda: False) -> None:
    """Run the view on executor until stop() or its context shuts down."""
    import rclpy
    while rclpy.ok(context=node.context) and not stop():
        relay_step(node, lambda timeout_s: executor.spin_once(timeout_sec=timeout_s))


def main(args=None):
    import rclpy
    spin_node(ViewNode, args, 'heli_view', step=lambda node: relay_step(
        node, lambda timeout_s: rclpy.spin_once(node, timeout_sec=timeout_s)))

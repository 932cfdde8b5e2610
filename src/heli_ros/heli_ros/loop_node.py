"""Base class of the graph's nodes: shared parameters, lockstep tick handling, staleness,
diagnostics. ROS-dependent; the computation itself stays in each package's core.

Lockstep (``lockstep: true``): a node's tick t is computed only from inputs stamped for
t, or the last upstream tick before t (``convert.last_tick``). A tick whose input has not
arrived waits; after ``lockstep_grace_s`` of wall time without it the input is declared
stale, the node computes with what it has (or its safe behaviour) and stops waiting for
that input until a fresh one arrives. Real time (``lockstep: false``): a controller ticks
on the states as they arrive, at those stamped on its rate's grid (tick_on_state), on
the inputs stamped at or before them (the newest if none is); nothing waits; inputs
older than ``input_timeout_s`` are stale; wall-clock timers run the watchdogs. The
plant starts when the graph is ready (heli_plant.node).
"""
from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from heli_common import schema
from heli_common.config import ConfigError, config_dir

from . import convert, inputs, params, topics


def resolve_config_path(name: str) -> str:
    """A file named relative to the configuration directory (or absolute)."""
    from pathlib import Path
    p = Path(name)
    return str(p if p.is_absolute() else config_dir() / p)


class LoopNode(Node):
    """A graph node with the shared parameters and the lockstep bookkeeping."""

    #: The node that publishes /clock keeps its own time; every other one runs on
    #: use_sim_time in lockstep.
    owns_clock = False

    def __init__(self, kind: str, **kwargs):
        """kind: the node's entry in heli_common.schema (its default name too)."""
        super().__init__(kind, **kwargs)
        self.kind = kind
        cdir = config_dir()
        defaults = schema.load_node_parameters(kind, 'default', cdir)
        self.params = params.declare(self, kind, defaults, self._changed)
        self.get_logger().info(f'parameter defaults from {cdir} (heli.yaml'
                               + (', presets/default.yaml' if kind in schema.CONTROLLERS
                                  else '') + '); -p and --params-file override them')
        self.lockstep = bool(self.params['lockstep'])
        if self.lockstep and not self.owns_clock and not self.get_parameter('use_sim_time').value:
            self.set_parameters([Parameter('use_sim_time', Parameter.Type.BOOL, True)])
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS_TOPIC,
                                              topics.DIAGNOSTICS_QOS)
        self._last_diag = (None, None, -math.inf)
        self._waiting_since: dict[str, float] = {}
        self.stale: dict[str, bool] = {}
        self._seen: set[str] = set()  # inputs that have arrived at least once
        self._last_stamp: dict[str, int] = {}  # the newest accepted stamp per input [ns]
        #: messages rejected per input (receive)
        self.rejected: dict[str, int] = {}
        self._rejection_said: dict[str, int] = {}  # when a rejection was last reported
        #: the period each input is expected at [ns] (the loss count; real time: lockstep
        #: waits for every sample) and the counts per input (_count_link)
        self.expected_period_ns: dict[str, int] = {}
        self.links: dict[str, dict] = {}
        self._loss_said: dict[str, int] = {}
        self._single: list = []  # (subscription, topic) that must have one publisher
        self._publishers_checked = -math.inf
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

    # -- parameters ------------------------------------------------------------------
    def _changed(self, values: dict) -> None:
        """A checked change at run time (the schema's ranges and rules held)."""
        self.params = values
        self.rebuild()

    def rebuild(self) -> None:
        """Take new parameter values (gains etc.); nodes with run-time parameters say how."""

    def period_ns(self, key: str) -> int:
        return round(1e9 / self.params[key])

    def sensors_spec(self):
        """The sensors file of ``sensors_file`` (heli_common.sensors.SensorSpec); a
        ConfigError names the parameter."""
        from heli_common.sensors import load_sensors
        try:
            return load_sensors(resolve_config_path(self.params['sensors_file']))
        except ConfigError as exc:
            raise ConfigError(f'sensors_file: {exc}') from None

    # -- lockstep waiting ------------------------------------------------------------
    def input_ready(self, key: str, available: bool, required: bool = True) -> bool:
        """Whether a tick may proceed on input ``key``: it has arrived, or it is stale
        (waited longer than the grace, or declared stale before and still missing). A
        required input that has never arrived is waited for without end (and said so once
        per grace period): at start-up the other nodes may still be loading, and going on
        without them would make the run depend on who started first. An optional one (the
        air data) goes stale after the grace like any other."""
        if available:
            self._waiting_since.pop(key, None)
            self._seen.add(key)
            if self.stale.get(key):
                self.stale[key] = False
            return True
        if self.stale.get(key):
            return True
        now = time.monotonic()
        since = self._waiting_since.setdefault(key, now)
        if required and key not in self._seen:
            if now - since > self.params['lockstep_grace_s']:
                self.get_logger().warning(f'{key}: still waiting for the first one '
                                          f'({now - since:.1f} s of wall time)')
                self._waiting_since[key] = now
            return False
        if now - since > self.params['lockstep_grace_s']:
            self.stale[key] = True
            self._waiting_since.pop(key, None)
            self.get_logger().warning(f'{key}: nothing arrived for '
                                      f'{self.params["lockstep_grace_s"]} s of wall time; '
                                      'going on without it')
            return True
        return False

    def grace_timer(self, callback, period_s: float = 0.05):
        """A wall-clock timer (it runs while sim time stands still)."""
        return self.create_timer(period_s, callback, clock=self.wall)

    # -- diagnostics -----------------------------------------------------------------
    def now_ns(self) -> int:
        """The node's time [ns]: its clock (sim time in lockstep, wall time in real time)."""
        return self.get_clock().now().nanoseconds

    def receive(self, what: str, parse, msg):
        """parse(msg) (a heli_ros.convert reader: (stamp_ns, ...)), or None when the message
        is rejected: whatever the reader raises on what a message can contain (a
        MessageError names it), or a stamp outside the window W = ``max(input_timeout_s,
        1 s)`` of this input: more than W before the newest accepted (a stream going back:
        a replay, a second publisher with an old clock) or, once the node has a time (> 0),
        more than W after it (a clock of its own). When the node's own time goes back by
        more than W (a restarted plant, a wall clock stepped back) the input's history is
        forgotten. Each rejection is counted (``rejected``) and reported as an ERROR with
        the count (at most once a second per input); the node keeps its last good input."""
        window = int(max(self.params['input_timeout_s'], 1.0) * 1e9)
        now = self.now_ns()
        last = self._last_stamp.get(what)
        if last is not None and 0 < now < last - window:  # the node's time went back
            last = None
        try:
            out = parse(msg)
        except (convert.MessageError, ValueError, IndexError, TypeError, AttributeError,
                OverflowError, ZeroDivisionError) as exc:
            return self._reject(what, str(exc) or type(exc).__name__, last)
        t = out[0]
        if t < 0 or (last is not None and t < last - window) or (now > 0 and t > now + window):
            return self._reject(what, f'stamp {t * 1e-9:.3f} s outside the window (newest '
                                f'accepted {(last or 0) * 1e-9:.3f} s, node time '
                                f'{now * 1e-9:.3f} s, +/- {window * 1e-9:g} s)', last)
        self._last_stamp[what] = t if last is None else max(t, last)
        self._count_link(what, t, last)
        return out

    def _count_link(self, what: str, t: int, last: int | None) -> None:
        """Per input with an expected period (``expected_period_ns``): received, lost (a
        gap of g periods, g >= 1.75, counts round(g - 0.75) lost: timer jitter of half a
        period is not a loss) and the largest gap; a WARN, at most once a second of wall
        time, when some were lost since the last one. The totals ride on every status the
        node publishes (link_values)."""
        period = self.expected_period_ns.get(what)
        if not period:
            return
        link = self.links.setdefault(what, {'received': 0, 'lost': 0, 'max_gap_ns': 0,
                                            'window_lost': 0, 'window_gap_ns': 0})
        link['received'] += 1
        if last is None or t <= last:
            return
        gap = t - last
        lost = int(gap / period + 0.25) - 1
        link['max_gap_ns'] = max(link['max_gap_ns'], gap)
        if lost > 0:
            link['lost'] += lost
            link['window_lost'] += lost
            link['window_gap_ns'] = max(link['window_gap_ns'], gap)
        if link['window_lost'] and self._once_a_second(self._loss_said, what):
            self.report(t, convert.WARN, f'{what}: {link["window_lost"]} messages lost since '
                        f'the last report (largest gap {link["window_gap_ns"] * 1e-6:.0f} ms, '
                        f'expected every {period * 1e-6:.0f} ms)', every_ns=0)
            link['window_lost'] = link['window_gap_ns'] = 0

    def link_values(self) -> dict:
        """The inputs' totals as diagnostics key-values: received, lost, largest gap [s]."""
        out = {}
        for what, link in self.links.items():
            key = what.replace(' ', '_')
            out[f'{key}_received'] = link['received']
            out[f'{key}_lost'] = link['lost']
            out[f'{key}_max_gap_s'] = f'{link["max_gap_ns"] * 1e-9:.3f}'
        return out

    def one_publisher(self, subscription, topic: str) -> None:
        """Watch that ``topic`` keeps a single publisher (watch_publishers)."""
        self._single.append((subscription, topic))

    def watch_publishers(self, t_ns: int) -> bool:
        """At most once per second of node time: an ERROR for every watched topic with more
        than one publisher (a second plant, a bag played into a running graph). True while
        one has."""
        if t_ns - self._publishers_checked < 1_000_000_000:
            return self._crowded
        self._publishers_checked = t_ns
        crowded = [(topic, sub.get_publisher_count()) for sub, topic in self._single
                   if sub.get_publisher_count() > 1]
        self._crowded = bool(crowded)
        for topic, n in crowded:
            self.report(t_ns, convert.ERROR, f'{n} publishers on {topic}: another node '
                        'publishes it (a second plant? a bag played into the graph?)',
                        every_ns=0)
        return self._crowded

    _crowded = False

    def _once_a_second(self, said: dict, what: str) -> bool:
        """Whether ``what`` may be said again: True at most once a second of wall time per
        key of ``said`` (which keeps when it was last said)."""
        wall = self.wall.now().nanoseconds
        if wall - said.get(what, -math.inf) < 1_000_000_000:
            return False
        said[what] = wall
        return True

    def _reject(self, what: str, reason: str, last: int | None) -> None:
        n = self.rejected.get(what, 0) + 1
        self.rejected[what] = n
        if self._once_a_second(self._rejection_said, what):
            self.report(last or 0, convert.ERROR, f'{what} rejected ({n} so far): {reason}',
                        {'rejected': n}, every_ns=0)
        return None

    def report(self, t_ns: int, level: bytes, message: str, values: dict | None = None,
               every_ns: int = 1_000_000_000) -> None:
        """Publish the node's status on a change of level or message, else once per
        ``every_ns`` of (sim) time."""
        last_level, last_msg, last_t = self._last_diag
        if level == last_level and message == last_msg and t_ns - last_t < every_ns:
            return
        self._last_diag = (level, message, t_ns)
        if self.links:
            values = {**(values or {}), **self.link_values()}
        self.diag_pub.publish(convert.diagnostics(t_ns, self.get_name(), level, message, values))
        if level != last_level and level == convert.ERROR:
            self.get_logger().error(message)  # (rclpy fixes one severity per call site)
        elif level != last_level and level == convert.WARN:
            self.get_logger().warning(message)


#: Set by a runner that starts the nodes as its children (heli fly --processes) to its
#: pid: a node whose parent is no longer that process (killed, even by SIGKILL) exits
#: within 0.1 s instead of flying on as an orphan.
PARENT_ENV = 'HELI_PARENT_PID'


def spin_node(node_factory, args=None, node_name='', step=None) -> None:
    """main() of a node: rclpy init, spin, tidy up (the Jazzy demos' pattern). The node's
    parameters default to config/ (see heli_ros.params); a bad value is one line on
    stderr and exit status 2. step(node): one turn of the loop (default: rclpy.spin_once
    with a 0.1 s timeout)."""
    import os
    import sys

    import rclpy
    from rclpy.executors import ExternalShutdownException
    rclpy.init(args=args)
    node = None
    parent = os.environ.get(PARENT_ENV)  # started by heli fly --processes: die with it
    try:
        node = node_factory()
        while rclpy.ok() and not getattr(node, 'finished', False):
            if step is None:
                rclpy.spin_once(node, timeout_sec=0.1)
            else:
                step(node)
            if parent and os.getppid() != int(parent):
                node.get_logger().error(f'the process that started this node ({parent}) is '
                                        'gone: exiting')
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:
        print(f'{node_name}: configuration error: {exc}', file=sys.stderr)
        raise SystemExit(2) from None
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


class ControllerNode(LoopNode):
    """A loop that ticks on the plant state and one upstream input (the slow loop on the
    path, the fast loop on the attitude command).

    Subclasses give ``parse_upstream(msg) -> (stamp_ns, value)`` (a checked reader: it
    raises heli_ros.convert.MessageError on a message it cannot use),
    ``tick(t_ns, x, realtime)`` (x None: a state its publisher does not vouch for,
    convert.state_is_valid: hold the loop's command) and ``rebuild()`` (gains etc. from
    ``self.params``)."""

    def __init__(self, kind: str, rate_key: str, upstream_rate_key: str,
                 upstream: tuple[str, type, str], **kwargs):
        super().__init__(kind, **kwargs)
        from heli_common.scenario import load_scenario, scenario_path
        #: the scenario's steady wind [m/s; NED]: the wind estimate without air data
        self.steady_wind = load_scenario(scenario_path(self.params['scenario'])).wind.steady_N
        self.air = inputs.StampBuffer(keep=50) if self.params['air_data'] == 'measured' else None
        self.rebuild()
        self.period = self.period_ns(rate_key)
        self.upstream_period = self.period_ns(upstream_rate_key)
        topic, typ, self.upstream_name = upstream
        if not self.lockstep:  # lockstep waits for every sample: nothing is lost
            plant = self.period_ns('rates.plant_hz')
            self.expected_period_ns.update({'state': plant, 'air data': plant,
                                            self.upstream_name: self.upstream_period})
        self.inputs = inputs.StampBuffer(keep=50)
        self.pending: dict[int, object] = {}
        #: the origin of the controllers' float times [ns]: 0 in lockstep (sim time, as
        #: in the batch simulator); in real time the whole second the node started in, so
        #: that wall-clock stamps (1.8e9 s: 0.24 us steps as doubles) do not lose the
        #: precision the attitude feed-forward's second differences need
        self.epoch_ns = 0 if self.lockstep else (self.now_ns() // 1_000_000_000) * 1_000_000_000
        self.last_state = None
        self.last_tick_ns = None  # real time: the state stamp of the last tick [ns]
        self.first_state_ns = None
        self.hold = None
        self.sync = None  # the incremental inversion's measured inputs (inversion: indi)
        if self.params['inversion'] == 'indi':
            self._measured_inputs()
        # the state last: discovery announces the inputs before the one the plant's start
        # counts (heli_ros.start)
        self.one_publisher(self.create_subscription(typ, topic, self.on_upstream,
                                                    topics.LOCKSTEP_QOS), topic)
        if self.air is not None:
            self.one_publisher(self.create_subscription(
                Vector3Stamped, topics.AIR_DATA_TOPIC, self.on_air_data, topics.LOCKSTEP_QOS),
                topics.AIR_DATA_TOPIC)
        self.one_publisher(self.create_subscription(Odometry, topics.STATE_TOPIC, self.on_state,
                                                    topics.LOCKSTEP_QOS), topics.STATE_TOPIC)
        if self.lockstep:
            self.grace_timer(self.process)
        else:
            self.create_timer(self.period * 1e-9, self.on_timer)

    def _measured_inputs(self) -> None:
        """inversion: indi: /heli/nav/accel (the navigation filter's filtered angular
        acceleration and specific force) and /heli/actuators (every plant step's positions,
        fed to the synchronisation filter in stamp order, heli_common.indi.SyncFilter).
        Lockstep waits for both at each tick's stamp, as for the state."""
        from geometry_msgs.msg import AccelWithCovarianceStamped
        from sensor_msgs.msg import JointState

        from heli_common.indi import SyncFilter
        from heli_common.state import COL, PED
        self._plant_ns = plant_ns = self.period_ns('rates.plant_hz')
        # each loop models the lags of the channels it reads: the fast loop the cyclic's
        # flapping and the pedal's inflow, the slow loop the collective's inflow
        p = self.params
        if 'indi.cyclic_lag_s' in p:
            lag, leads = p['indi.cyclic_lag_s'], {PED: (p['indi.pedal_lead_ratio'],
                                                         p['indi.pedal_lead_time_s'])}
        else:
            lag, leads = 0.0, {COL: (p['indi.collective_lead_ratio'],
                                     p['indi.collective_lead_time_s'])}
        self.sync = SyncFilter(p['accel_filter_hz'], plant_ns * 1e-9, lag, leads)
        self.nav_accel = inputs.StampBuffer(keep=50)
        self.actuators = inputs.StampBuffer(keep=400)
        self._fed_ns = -1  # the newest actuator stamp fed to the filter [ns]
        self._last_u = None  # its positions [rad]
        self.measured_problem = None  # why measured_at has nothing (None: it has)
        if not self.lockstep:
            self.expected_period_ns.update({'navigation acceleration': plant_ns,
                                            'actuators': plant_ns})
        self.one_publisher(self.create_subscription(
            AccelWithCovarianceStamped, topics.NAV_ACCEL_TOPIC,
            lambda m: self._on_measured('navigation acceleration', convert.msg_to_nav_accel,
                                        self.nav_accel, m), topics.LOCKSTEP_QOS),
            topics.NAV_ACCEL_TOPIC)
        self.one_publisher(self.create_subscription(
            JointState, topics.ACTUATORS_TOPIC,
            lambda m: self._on_measured('actuators', convert.msg_to_controls, self.actuators,
                                        m), topics.LOCKSTEP_QOS), topics.ACTUATORS_TOPIC)

    def _on_measured(self, what: str, parse, buffer, msg) -> None:
        got = self.receive(what, parse, msg)
        if got is None:
            return
        t, *value = got
        self._put(what, buffer, t, value if len(value) > 1 else value[0])
        if self.lockstep:
            self.process()

    def measured_at(self, t: int, realtime: bool):
        """The incremental inversion's measurements for a tick at t [ns]
        (heli_common.indi.Measured), or None (``measured_problem`` then says why; also None
        without ``inversion: indi``).

        The filtered accelerations are those stamped t (lockstep waited for them; real
        time: the newest at or before t, else the newest). The actuator positions that go
        with them are fed to the synchronisation filter up to the accelerations' own stamp,
        in order, each once, so that both are of the same instant whatever arrived first; a
        plant step whose message is missing (real time) is fed the last position again.
        Accelerations or positions older than ``input_timeout_s`` are stale: None."""
        if self.sync is None:
            return None
        from heli_common.indi import Measured
        stamp, acc = self.nav_accel.latest(t)
        if acc is None and realtime:
            stamp, acc = self.nav_accel.latest()
        timeout = self.params['input_timeout_s'] * 1e9
        if acc is None:
            self.measured_problem = f'no {topics.NAV_ACCEL_TOPIC} yet'
            return None
        if t - stamp > timeout:
            self.measured_problem = f'{topics.NAV_ACCEL_TOPIC} stale ({(t - stamp) * 1e-9:.3g} s)'
            return None
        step = self._plant_ns
        for k in sorted(k for k in self.actuators.keys() if self._fed_ns < k <= stamp):
            u = self.actuators.get(k)
            if self._last_u is not None:  # lost steps: the last position held
                for _ in range(min((k - self._fed_ns) // step - 1, int(timeout // step))):
                    self.sync.feed(self._last_u)
            self.sync.feed(u)
            self._fed_ns, self._last_u = k, u
        if not self.sync.fed:
            self.measured_problem = f'no {topics.ACTUATORS_TOPIC} yet'
            return None
        if stamp - self._fed_ns > timeout:
            self.measured_problem = (f'{topics.ACTUATORS_TOPIC} stale '
                                     f'({(stamp - self._fed_ns) * 1e-9:.3g} s)')
            return None
        self.measured_problem = None
        return Measured(tuple(float(v) for v in acc[0]), tuple(float(v) for v in acc[1]),
                        self.sync.u_f)

    def seconds(self, t_ns: int) -> float:
        """A stamp [ns] as the controllers' float time [s] (since epoch_ns)."""
        return (t_ns - self.epoch_ns) * 1e-9

    def upstream_at(self, t: int, realtime: bool):
        """(stamp [ns], value) of the upstream input for a tick at t [ns]: the latest
        stamped at or before t (lockstep: the tick waited for it); in real time, where t is
        the state's stamp and an input computed after it may be there already, the newest
        if none is that old. (None, None) before any."""
        got = self.inputs.latest(t)
        return self.inputs.latest() if realtime and got[0] is None else got

    def on_state(self, msg) -> None:
        import numpy as np
        got = self.receive('state', convert.msg_to_state, msg)
        if got is None:
            return
        t, x = got
        if not convert.state_is_valid(msg):
            x = None  # no valid state: the tick holds the loop's command (tick's safe branch)
        if self.last_state is None:
            self.check_state_source(t)
        self.last_state = (t, x)
        if not self.lockstep:
            self.tick_on_state(t, x)
        elif t % self.period == 0:
            if t in self.pending and not np.array_equal(self.pending[t], x):
                self.report(t, convert.ERROR, f'two different states stamped {t * 1e-9:.3f} s: '
                            'another publisher on the topic? kept the first', every_ns=0)
                return
            self.pending[t] = x
            self.process()

    def check_state_source(self, t: int) -> None:
        """At the first state: a WARN when it does not come from the node the sensing mode
        says (heli_plant with ideal sensing, heli_nav with estimated): nodes started with
        different -p sensing (the graph's node names; a renamed node is warned about too)."""
        want = 'heli_nav' if self.params['sensing'] == 'estimated' else 'heli_plant'
        names = sorted({i.node_name for i in
                        self.get_publishers_info_by_topic(topics.STATE_TOPIC)})
        if names and want not in names:
            text = (f"sensing is {self.params['sensing']!r} but {topics.STATE_TOPIC} comes "
                    f"from {', '.join(names)}, not {want}: start every node with the same "
                    '-p sensing')
            self.get_logger().warning(text)
            self.report(t, convert.WARN, text, every_ns=0)

    def on_upstream(self, msg) -> None:
        got = self.receive(self.upstream_name, self.parse_upstream, msg)
        if got is None:
            return
        t, value = got
        self._put(self.upstream_name, self.inputs, t, value)
        if self.lockstep:
            self.process()

    def _put(self, what: str, buffer, t: int, value) -> None:
        """Keep an input by its stamp; a different one with the same stamp is an ERROR
        (another publisher on the topic), the first kept."""
        if not buffer.put(t, value):
            self.report(t, convert.ERROR, f'two different {what} messages stamped '
                        f'{t * 1e-9:.3f} s: another publisher on the topic? kept the first',
                        every_ns=0)

    def on_air_data(self, msg) -> None:
        got = self.receive('air data', convert.msg_to_air_data, msg)
        if got is None:
            return
        t, w = got
        self.air.put(t, w)
        if self.lockstep:
            self.process()

    def wind_at(self, t: int, realtime: bool = False):
        """The wind estimate [m/s; NED] for a tick at t [ns]: the latest air data stamped
        at or before t (lockstep: the tick waited for the one stamped t, up to the grace;
        real time: t is the state's stamp, and the newest if none is that old), or, before
        any has arrived, the steady wind (and a WARN)."""
        if self.air is None:
            return self.steady_wind
        w = self.air.latest(t)[1]
        if w is None and realtime:
            w = self.air.latest()[1]
        if w is None:
            self.report(t or 0, convert.WARN, 'no air data: using the steady wind')
            return self.steady_wind
        return w

    def process(self) -> None:
        """Run the pending ticks, in order, whose upstream input (stamped at the last
        upstream tick) and air data (stamped at the tick, when measured) are there or stale."""
        while self.pending:
            t = min(self.pending)
            have = self.inputs.get(convert.last_tick(t, self.upstream_period)) is not None
            if not self.input_ready(self.upstream_name, have):
                return
            if self.air is not None and not self.input_ready(
                    'air data', self.air.get(t) is not None, required=False):
                return
            if self.sync is not None and not (
                    self.input_ready('navigation acceleration', self.nav_accel.get(t) is not None)
                    and self.input_ready('actuators', self.actuators.get(t) is not None)):
                return
            self.tick(t, self.pending.pop(t), False)

    def tick_on_state(self, t: int, x) -> None:
        """Real time: tick on a state as it arrives, at its own stamp (the path interpolated
        and the attitude command carried forward to the time the state was sampled), when
        its stamp reaches a new period of this loop (``t // period`` grows): the schedule
        of lockstep, ticks at the states stamped on the loop's grid, without waiting for
        any input, and no timer's jitter in it (a timer that ticked on the latest state
        skipped ticks when it fired late: 20 ms gaps in the controls). A state stamped off
        the grid (a plant that skipped ahead) ticks at once. Until the upstream input has
        arrived once, wait for it up to input_timeout_s after the first state (start-up
        order), then tick anyway (the safe behaviour). Not while a second publisher is on
        an input (watch_publishers)."""
        if self.last_tick_ns is not None and t // self.period <= self.last_tick_ns // self.period:
            return
        now = self.now_ns()
        if self.first_state_ns is None:
            self.first_state_ns = now
        if self._crowded:
            return  # the ERROR stays up while a second publisher is there
        if self.inputs.latest()[0] is None and \
                now - self.first_state_ns < self.params['input_timeout_s'] * 1e9:
            self.report(now, convert.WARN, f'waiting for the first {self.upstream_name}')
            return
        self.last_tick_ns = t
        self.tick(t, x, True)

    def on_timer(self) -> None:
        """Real time, at the loop's rate: the watchdogs (the loop ticks on the states,
        tick_on_state): before the plant's first state a WARN, a state older than
        input_timeout_s an ERROR (no tick comes then), a second publisher on an input an
        ERROR."""
        now = self.now_ns()
        if self.last_state is None:
            self.report(now, convert.WARN, "waiting for the plant's state (it starts when "
                        'the graph is ready)')
            return
        if self.watch_publishers(now):
            return  # the ERROR stays up while a second publisher is there
        age = now - self.last_state[0]
        if age > self.params['input_timeout_s'] * 1e9:
            self.report(now, convert.ERROR, 'state stale: not ticking (is the plant running?)',
                        {'age_s': f'{age * 1e-9:.3f}'})

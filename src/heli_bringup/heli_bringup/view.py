"""The live view from the command line (heli_view does the work).

- ``heli view``: the view node in this process, on ``$ROS_DOMAIN_ID``, until SIGINT/SIGTERM.
- ``heli fly --view``: the view node as a process of its own (as ``ros2 run heli_view
  view_node`` would be), started and listening before the flight so that it relays it
  from the start; a view that cannot start (its port in use) is one line on stderr and the
  flight goes on without it.
- ``heli play BAG --view``: a recording served straight to Foxglove (no ROS graph), at its
  recorded pace times ``rate``, the recorded time broadcast as the server's time; a bag
  recorded before the scene existed gets its scene drawn from its states.
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from heli_common.config import ConfigError

from .bag import BagError

#: wall time [s] a started view process has to open its port
VIEW_START_S = 20.0
#: wall time [s] a served bag's server stays up after its last message (the clients take
#: what is still queued for them)
SERVE_DRAIN_S = 2.0


def view_args(port: int | None = None, host: str | None = None,
              scenario: str | None = None) -> list[str]:
    """The view node's --ros-args for the options given."""
    args = ['--ros-args']
    for key, value in (('port', port), ('host', host), ('scenario', scenario)):
        if value is not None:
            args += ['-p', f'{key}:={value}']
    return args


def serve(domain_id: int | None = None, port: int | None = None, host: str | None = None,
          scenario: str | None = None) -> dict:
    """``heli view``: relay the graph on the domain until STOP (heli_bringup.graph);
    returns the messages relayed per topic."""
    from rclpy.executors import SingleThreadedExecutor

    from heli_view.node import ViewNode, spin

    from .graph import STOP, init_context, teardown
    domain_id = int(os.environ.get('ROS_DOMAIN_ID', '0')) if domain_id is None else domain_id
    ctx = init_context(domain_id, view_args(port, host, scenario))
    node, ex = None, None
    try:
        node = ViewNode(context=ctx)
        print(f'live view of domain {domain_id} on {node.relay.url(node.params["host"])} '
              '(Foxglove: Open connection > Foxglove WebSocket); Ctrl-C stops it', flush=True)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        spin(node, ex, STOP.is_set)
        return dict(node.relay.counts)
    finally:
        teardown(ex, [node] if node is not None else [], ctx)


def _listening(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.2):
            return True
    except OSError:
        return False


@contextmanager
def view_process(domain_id: int, port: int, host: str, scenario: str):
    """``heli fly --view``: the view node as a process on the domain, listening on
    host:port before the body runs; yields the process, or None when it could not start
    (said in one line on stderr: the flight goes on without the view)."""
    import tempfile
    exe = Path(sys.executable).parent / 'view_node'
    from heli_ros.loop_node import PARENT_ENV
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
               **{PARENT_ENV: str(os.getpid())})  # (it exits when this process is gone)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')  # (as the graph's)
    if _listening(host, port):
        print(f'heli: the live view cannot start: {host}:{port} is in use (another view or '
              'foxglove_bridge? --view-port N); flying without it', file=sys.stderr)
        yield None
        return
    log = tempfile.TemporaryFile(mode='w+')  # its stderr: read if it fails to start
    try:
        proc = subprocess.Popen([str(exe)] + view_args(port, host, scenario), env=env,
                                stdout=subprocess.DEVNULL, stderr=log, text=True)
    except OSError as exc:
        print(f'heli: the live view did not start ({exe}: {exc.strerror or exc}); flying '
              'without it', file=sys.stderr)
        log.close()
        yield None
        return
    try:
        t_end = time.monotonic() + VIEW_START_S
        while not _listening(host, port):
            if proc.poll() is not None or time.monotonic() > t_end:
                log.seek(0)
                err = log.read().strip()
                last = err.splitlines()[-1] if err and proc.poll() is not None else \
                    f'not listening after {VIEW_START_S} s'
                print(f'heli: the live view did not start ({last}); flying without it',
                      file=sys.stderr)
                yield None
                return
            time.sleep(0.05)
        print(f'live view on ws://{host}:{port} (Foxglove: Open connection > Foxglove '
              'WebSocket)', file=sys.stderr, flush=True)
        time.sleep(1.0)  # its subscriptions discovered by the graph's participants
        yield proc
    finally:
        if proc.poll() is None:
            proc.send_signal(2)  # SIGINT: the node stops its server and exits
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        log.close()


def serve_bag(bag: Path, rate: float = 1.0, topics=None, start_s: float = 0.0,
              loop: bool = False, host: str | None = None, port: int | None = None,
              max_loops: int | None = None, ready=None) -> dict:
    """``heli play BAG --view``: serve a bag's messages to Foxglove at the recorded pace
    times rate (from start_s [s], again and again with loop, at most max_loops) until done
    or STOP; returns messages served per topic. ready(relay), if given, is called once the
    server listens (tests connect then)."""
    from heli_common.schema import load_node_parameters
    from heli_ros import topics as tp
    from heli_view.node import LINES_PERIOD_S, SCENE_TOPICS, Relay

    from .graph import STOP
    from .replay import paced, read_raw
    if not (rate > 0 and rate < float('inf')):
        raise BagError(f'rate must be a positive number, got {rate}')
    defaults = load_node_parameters('heli_view', 'default')
    host = defaults['host'] if host is None else host
    port = defaults['port'] if port is None else port
    raw, types, custom = read_raw(bag, set(topics) if topics else None)
    if topics and set(topics) - set(raw):
        raise BagError(f'{bag}: no topics {sorted(set(topics) - set(raw))} in the bag '
                       f'(it has {sorted(types)})')
    events = sorted((t, topic, b) for topic, msgs in raw.items() for t, b in msgs
                    if t >= start_s * 1e9)
    if not events:
        raise BagError(f'{bag}: nothing to serve after {start_s} s')
    if tp.TF_TOPIC not in types and topics is None:  # recorded before the scene existed
        events = _with_scene(events, types, custom)
        types.update({t: typ for t, (typ, _) in SCENE_TOPICS.items()})
    try:
        relay = Relay(host, port)
    except ConfigError as exc:
        raise BagError(str(exc)) from None
    counts: dict[str, int] = {}
    try:
        for topic in {topic for _, topic, _ in events}:
            relay.add(topic, types[topic])
        print(f'serving {bag} on {relay.url(host)} (Foxglove: Open connection > Foxglove '
              'WebSocket); Ctrl-C stops it', flush=True)
        if ready is not None:
            ready(relay)
        # the static transforms, sent again every second (a client that joins later needs
        # them), from wherever they are in the bag (before --start too), or drawn here
        static = raw[tp.TF_STATIC_TOPIC][-1][1] if raw.get(tp.TF_STATIC_TOPIC) else next(
            (b for _, topic, b in events if topic == tp.TF_STATIC_TOPIC), None)
        if static is not None:
            relay.add(tp.TF_STATIC_TOPIC, tp.TF_TYPE)
        said = {'t': None, 'static': 0.0}  # the last time broadcast, the static's due

        def send(t, topic, b):
            if static is not None and time.monotonic() >= said['static']:
                relay.log(tp.TF_STATIC_TOPIC, t, static)
                said['static'] = time.monotonic() + LINES_PERIOD_S
            if t != said['t']:
                relay.time(t)
                said['t'] = t
            relay.log(topic, t, b)
            counts[topic] = counts.get(topic, 0) + 1
        paced(events, rate, send, time.sleep, loop, max_loops, STOP.is_set)
        t_end = time.monotonic() + SERVE_DRAIN_S
        while not STOP.is_set() and time.monotonic() < t_end:
            time.sleep(0.05)  # the clients take what the server still has queued
    finally:
        relay.close()
    return counts


def _with_scene(events: list, types: dict, custom: dict) -> list:
    """The events with the scene drawn from the recorded states (the true ones: /heli/truth
    where the bag has it) and paths, for a bag recorded before the scene was."""
    from rclpy.serialization import deserialize_message
    from rosidl_runtime_py.utilities import get_message

    from heli_common.scenario import load_scenario
    from heli_ros import topics as tp
    from heli_view.node import SceneEncoder
    scenario = None
    if custom.get('scenario_file') and Path(custom['scenario_file']).is_file():
        scenario = load_scenario(custom['scenario_file'])
    enc = SceneEncoder(scenario)
    enc.drawn_topic = tp.TRUTH_TOPIC if tp.TRUTH_TOPIC in types else tp.STATE_TOPIC
    out = []
    for t, topic, b in events:
        out.append((t, topic, b))
        if topic in (enc.drawn_topic, tp.PATH_TOPIC):
            m = deserialize_message(b, get_message(types[topic]))
            out += [(ts, topic_out, data) for topic_out, ts, data in enc.on_message(topic, t, m)]
    return out


class Subscriber:
    """A Foxglove WebSocket client in a thread: subscribes to every channel the server
    advertises and counts what it receives ({topic: messages}); with ``keep`` it keeps the
    messages too ({topic: [(log time ns, CDR payload)]}) and the server's times; after
    ``stop_after`` messages it disconnects (a client that goes away). For the benchmark (a
    view with a client attached does its full work) and the tests."""

    def __init__(self, host: str, port: int, keep: bool = False,
                 stop_after: int | None = None, timeout_s: float = 10.0):
        import threading
        self.url = f'ws://{host}:{port}'
        self.keep, self.stop_after = keep, stop_after
        self.counts: dict[str, int] = {}
        self.channels: dict[int, dict] = {}  # the advertised channels by id
        self.messages: dict[str, list] = {}
        self.times: list[int] = []
        self.received = 0
        self.error: Exception | None = None
        self._ready = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._main, daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout_s) or self.error is not None:
            raise ConnectionError(f'no connection to the live view at {self.url}: '
                                  f'{self.error}')

    def _main(self) -> None:
        import asyncio
        asyncio.run(self._run())

    async def _run(self) -> None:
        import asyncio
        import json

        import websockets
        try:
            async with websockets.connect(self.url, subprotocols=['foxglove.sdk.v1'],
                                          max_size=None) as ws:
                self._ready.set()
                subscribed: dict[int, str] = {}  # subscription id -> topic
                while not self._stop.is_set():
                    try:
                        m = await asyncio.wait_for(ws.recv(), 0.2)
                    except asyncio.TimeoutError:
                        continue
                    if isinstance(m, str):
                        d = json.loads(m)
                        if d['op'] == 'advertise':
                            subs = []
                            for c in d['channels']:
                                self.channels[c['id']] = c
                                subscribed[len(subscribed) + 1] = c['topic']
                                subs.append({'id': len(subscribed), 'channelId': c['id']})
                            await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
                    elif m[0] == 1:  # message data: subscription, log time, payload
                        topic = subscribed[int.from_bytes(m[1:5], 'little')]
                        self.counts[topic] = self.counts.get(topic, 0) + 1
                        if self.keep:
                            self.messages.setdefault(topic, []).append(
                                (int.from_bytes(m[5:13], 'little'), bytes(m[13:])))
                        self.received += 1
                        if self.stop_after is not None and self.received >= self.stop_after:
                            return  # away
                    elif m[0] == 2 and self.keep:  # the server's time
                        self.times.append(int.from_bytes(m[1:9], 'little'))
        except Exception as exc:  # (the connection failed or broke: said by the caller)
            self.error = exc
            self._ready.set()

    def close(self) -> dict:
        """Disconnect; returns the counts per topic."""
        self._stop.set()
        self._thread.join(10)
        return dict(self.counts)

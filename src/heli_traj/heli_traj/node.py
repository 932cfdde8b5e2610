"""Trajectory node: publishes horizons of the commanded path on /heli/path.

Lockstep: one horizon per trajectory tick of sim time (from /clock, catching up on
every tick up to the clock, since /clock may be coalesced); the path starts at sim time
0. Real time: a wall timer; the path starts at the plant's start (/heli/start, latched:
a trajectory node started, or restarted, at any time takes it) and nothing is published
before the start time is known (WARN on /diagnostics).
"""
from __future__ import annotations

from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heli_common.scenario import load_scenario, scenario_path
from heli_ros import convert, start, topics
from heli_ros.loop_node import LoopNode, spin_node

from .smoother import make_horizon, path_of


class TrajNode(LoopNode):
    def __init__(self, **kwargs):
        super().__init__('heli_traj', **kwargs)
        self.scenario = load_scenario(scenario_path(self.params['scenario']))
        self.path = path_of(self.scenario)
        self.period = self.period_ns('rates.traj_hz')
        self.n = int(self.params['horizon_points'])
        self.step_ns = round(self.params['horizon_step_s'] * 1e9)
        self.pub = start.hold_first(self, self.create_publisher(  # until the slow loop listens
            MultiDOFJointTrajectory, topics.PATH_TOPIC, topics.LOCKSTEP_QOS))
        self.next_tick = 0
        self.origin_ns = 0 if self.lockstep else None
        self.conflict = None  # real time: a second start seen (the ERROR text)
        if self.lockstep:
            self.create_subscription(ClockMsg, '/clock', self.on_clock, topics.CLOCK_QOS)
        else:
            self.create_subscription(Header, topics.START_TOPIC, self.on_start, topics.START_QOS)
            self.create_timer(self.period * 1e-9, self.on_timer)

    def publish_at(self, t_ns: int) -> None:
        """Publish the horizon stamped t_ns; the path's own time is t_ns minus the origin
        (sim time 0 in lockstep, the plant's start in real time: before it, the path's
        own extension, constant velocity)."""
        h = make_horizon(self.path, (t_ns - self.origin_ns) * 1e-9, self.n, self.step_ns * 1e-9)
        self.pub.publish(convert.horizon_to_msg(t_ns, self.step_ns, h.p, h.v, h.a, h.psi))
        if self.conflict:  # stays up: the plant and the path no longer agree
            self.report(t_ns, convert.ERROR, self.conflict)
        else:
            self.report(t_ns, convert.OK, f'path {self.scenario.name}: horizon published',
                        {'stamp_s': t_ns * 1e-9})

    def on_clock(self, msg: ClockMsg) -> None:
        now = convert.from_stamp(msg.clock)
        while self.next_tick <= now:
            self.publish_at(self.next_tick)
            self.next_tick += self.period

    def on_start(self, msg: Header) -> None:
        """Real time: the plant's start time; the first horizon at once (the slow loop
        needs one for its first tick)."""
        try:
            (t0,) = convert.msg_to_start(msg)
        except convert.MessageError as exc:
            self._reject('start', str(exc), None)
            return
        if self.origin_ns is not None and t0 != self.origin_ns:
            self.conflict = (f'a second start ({t0 * 1e-9:.3f} s, the path started at '
                             f'{self.origin_ns * 1e-9:.3f} s): a second or restarted plant? '
                             'the path goes on from the first')
            self.report(self.now_ns(), convert.ERROR, self.conflict, every_ns=0)
            return
        self.origin_ns = t0
        self.on_timer()

    def on_timer(self) -> None:
        now = self.now_ns()
        if self.origin_ns is None:
            self.report(now, convert.WARN,
                        f"waiting for the plant's start ({topics.START_TOPIC})")
            return
        self.publish_at(now)


def main(args=None):
    spin_node(TrajNode, args, 'heli_traj')

"""Fast controller node: state + attitude command -> cyclic, pedal (and collective).

Subscribes /heli/state and /heli/attitude_cmd; publishes /heli/controls (JointState
lateral_cyclic, longitudinal_cyclic, pedal, collective [rad]). Safe behaviour: when the
attitude command is stale the loop holds wings level and the heading it had, with the
last collective.
"""
from __future__ import annotations

import math

import numpy as np

from heli_plant import ros_io
from heli_plant.config import ConfigError
from heli_plant.loop_node import LoopNode, resolve_config_path, spin_node
from heli_plant.vehicle import load_vehicle

from .law import FastGains, fast_control

SPECS = [
    ('vehicle_file', 'string', "plant vehicle file (the mapping's default) [path]", None),
    ('mapping_vehicle_file', 'string', "the mapping's vehicle file; empty: vehicle_file", None),
] + ros_io.GAIN_SPECS


def make_gains(values: dict) -> FastGains:
    kp, kd = ros_io.gains_from(values, 'heli_fast_ctrl parameters')
    return FastGains(kp, kd)


class FastNode(LoopNode):
    def __init__(self, **kwargs):
        super().__init__('heli_fast_ctrl', SPECS, **kwargs)
        self.gains = make_gains(self.params)
        self.mapping = load_vehicle(resolve_config_path(
            self.params['mapping_vehicle_file'] or self.params['vehicle_file']))
        self.add_post_set_parameters_callback(self._apply)
        self.period = self.period_ns('rates.fast_hz')
        self.slow_period = self.period_ns('rates.slow_hz')
        self.pub = self.create_publisher(ros_io.JointState, ros_io.CONTROLS_TOPIC,
                                         ros_io.LOCKSTEP_QOS)
        self.create_subscription(ros_io.Odometry, ros_io.STATE_TOPIC, self.on_state,
                                 ros_io.LOCKSTEP_QOS)
        self.create_subscription(ros_io.JointState, ros_io.ATTITUDE_CMD_TOPIC, self.on_cmd,
                                 ros_io.LOCKSTEP_QOS)
        self.cmds = ros_io.StampBuffer(keep=50)
        self.pending: dict[int, np.ndarray] = {}
        self.last_state = None
        self.hold = None
        if self.lockstep:
            self.grace_timer(self.process)
        else:
            self.create_timer(self.period * 1e-9, self.on_timer)

    def validate(self, values):
        make_gains(values)

    def _apply(self, params):
        self.params = ros_io.current_values(self, [s[0] for s in self._specs])
        self.gains = make_gains(self.params)

    def on_state(self, msg):
        t, x = ros_io.msg_to_state(msg)
        if not np.all(np.isfinite(x)):
            self.report(t, ros_io.ERROR, 'non-finite state received: ignored')
            return
        self.last_state = (t, x)
        if self.lockstep and t % self.period == 0:
            self.pending[t] = x
            self.process()

    def on_cmd(self, msg):
        t, vals = ros_io.named_values(msg, ros_io.ATTITUDE_CMD_NAMES)
        if not all(math.isfinite(v) for v in vals):
            self.report(t, ros_io.ERROR, 'non-finite attitude command received: ignored')
            return
        self.cmds.put(t, vals)
        if self.lockstep:
            self.process()

    def process(self):
        while self.pending:
            t = min(self.pending)
            c = self.cmds.get(ros_io.last_tick(t, self.slow_period))
            if not self.input_ready('attitude_cmd', c is not None):
                return
            self.tick(t, self.pending.pop(t))

    def on_timer(self):
        if self.last_state is not None:
            self.tick(self.get_clock().now().nanoseconds, self.last_state[1], realtime=True)

    def tick(self, t: int, x: np.ndarray, realtime: bool = False):
        c_stamp, c = self.cmds.latest(None if realtime else t)
        fresh = c is not None and t - c_stamp <= self.params['input_timeout_s'] * 1e9
        if fresh:
            self.hold = None
            u = fast_control(x, c[0:3], c[3], self.gains, self.mapping)
            level, text = ros_io.OK, 'tracking the attitude command'
        else:
            if self.hold is None:
                self.hold = (float(x[8]), c[3] if c is not None else 0.0)
            u = fast_control(x, (0.0, 0.0, self.hold[0]), self.hold[1], self.gains, self.mapping)
            age = math.inf if c is None else (t - c_stamp) * 1e-9
            level, text = ros_io.ERROR, f'attitude command stale ({age:.3g} s): holding level attitude'
        self.pub.publish(ros_io.controls_to_msg(t, u))
        self.report(t, level, text)


def main(args=None):
    spin_node(FastNode, args, 'heli_fast_ctrl', with_preset=True)

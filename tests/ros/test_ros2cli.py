"""The nodes as a ROS user meets them, with the real Jazzy `ros2` command line (installed
into the venv by ../shared/tools/ros2cli/install; these tests skip without it): a colcon
workspace, `ros2 pkg executables`, `ros2 run` with `-p` overrides of node-specific keys,
`ros2 param list/get/set/dump`, `ros2 topic echo --once` showing the current sample and
`ros2 topic hz`."""
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from domains import fresh_domain

from heli_common.schema import flatten, load_node_parameters

BIN = Path(sys.executable).parent
ROS2 = BIN / 'ros2'
pytestmark = pytest.mark.skipif(not ROS2.exists() or not (BIN / 'colcon').exists(),
                                reason='the ros2 command line (../shared/tools/ros2cli) or '
                                       'colcon is not installed')
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def ws(tmp_path_factory):
    """A colcon workspace of src/, and the environment `source install/local_setup.bash`
    gives, plus the venv's message packages on AMENT_PREFIX_PATH (ROS-NOTES)."""
    tmp = tmp_path_factory.mktemp('ws')
    out = subprocess.run([str(BIN / 'colcon'), '--log-base', str(tmp / 'log'), 'build',
                          '--base-paths', str(REPO / 'src'), '--build-base', str(tmp / 'build'),
                          '--install-base', str(tmp / 'install')],
                         capture_output=True, text=True, cwd=tmp, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    inst = tmp / 'install'
    domain = fresh_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1',
               AMENT_PREFIX_PATH=os.pathsep.join(
                   [str(p) for p in sorted(inst.iterdir()) if (p / 'share').is_dir()]
                   + [sys.prefix]),
               PYTHONPATH=os.pathsep.join(
                   str(p) for p in inst.glob('*/lib/python3*/site-packages')),
               PATH=f'{BIN}{os.pathsep}{os.environ["PATH"]}')
    env.pop('HELI_CONFIG_DIR', None)
    # the first import from a fresh install compiles the hot arithmetic (numba,
    # heli_common.jit; some seconds, then cached in the install): done once here, as a
    # user's first start would, so that the discovery timeouts below time discovery
    warm = subprocess.run([sys.executable, '-c', 'import heli_plant.rotor, heli_plant.sensors, '
                           'heli_nav.filter'], env=env, capture_output=True, text=True,
                          timeout=300)
    assert warm.returncode == 0, warm.stdout + warm.stderr
    yield env, tmp
    subprocess.run([str(ROS2), 'daemon', 'stop'], env=env, capture_output=True, timeout=30)


def ros2(env, *args, timeout=60):
    out = subprocess.run([str(ROS2), *args], env=env, capture_output=True, text=True,
                         timeout=timeout)
    return out.returncode, out.stdout + out.stderr


class Running:
    """`ros2 run PKG EXE ARGS...` in the background, stopped with SIGINT."""

    def __init__(self, env, cwd, pkg, exe, *args):
        self.p = subprocess.Popen([str(ROS2), 'run', pkg, exe, *args], env=env, cwd=cwd,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  start_new_session=True)

    def stop(self):
        if self.p.poll() is None:
            os.killpg(self.p.pid, signal.SIGINT)
        text, _ = self.p.communicate(timeout=15)
        return self.p.returncode, text


def _wait_for_node(env, name, timeout=20.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        code, out = ros2(env, 'param', 'list', name, timeout=30)
        if code == 0 and 'scenario' in out:
            return
        time.sleep(0.5)
    raise AssertionError(f'{name} did not come up: {out}')


def test_pkg_executables_list_every_node(ws):
    env, _ = ws
    code, out = ros2(env, 'pkg', 'executables')
    assert code == 0, out
    for pkg, exe in (('heli_plant', 'plant_node'), ('heli_traj', 'traj_node'),
                     ('heli_slow_ctrl', 'slow_node'), ('heli_fast_ctrl', 'fast_node'),
                     ('heli_nav', 'nav_node'), ('heli_view', 'view_node'),
                     ('heli_bringup', 'heli')):
        assert f'{pkg} {exe}' in out, out


def test_param_dump_of_every_node_gives_every_parameter(ws):
    """The four nodes started by hand (lockstep: they wait for each other, and answer
    parameter requests meanwhile), the navigation node (it needs sensing estimated) and
    the live view: `ros2 param dump` of each has all its parameters with the values of
    config/ (and the overrides); the view puts the scene's markers on the graph."""
    env, tmp = ws
    started = [Running(env, tmp, pkg, exe) for pkg, exe in (
        ('heli_traj', 'traj_node'), ('heli_slow_ctrl', 'slow_node'),
        ('heli_fast_ctrl', 'fast_node'))]
    # a long flight: still flying when the view joins
    started.append(Running(env, tmp, 'heli_plant', 'plant_node', '--ros-args', '-p',
                           'duration_s:=600.0'))
    started.append(Running(env, tmp, 'heli_nav', 'nav_node', '--ros-args', '-p',
                           'sensing:=estimated'))
    try:
        for node in ('heli_traj', 'heli_slow_ctrl', 'heli_fast_ctrl', 'heli_plant', 'heli_nav',
                     'heli_view'):
            if node == 'heli_view':  # the view joins the running graph
                started.append(Running(env, tmp, 'heli_view', 'view_node', '--ros-args', '-p',
                                       'port:=0'))
            _wait_for_node(env, f'/{node}')
            code, out = ros2(env, 'param', 'dump', f'/{node}')
            assert code == 0, out
            dumped = {k: tuple(v) if isinstance(v, list) else v for k, v in flatten(
                yaml.safe_load(out)[f'/{node}']['ros__parameters']).items()}
            expect = load_node_parameters(node, 'default')
            if node == 'heli_nav':
                expect['sensing'] = 'estimated'
            if node == 'heli_view':
                expect['port'] = 0
            if node == 'heli_plant':
                expect['duration_s'] = 600.0
            assert {k: dumped[k] for k in expect} == expect, node
            assert set(dumped) - set(expect) <= {'use_sim_time', 'start_type_description_service'}
        code, out = ros2(env, 'topic', 'echo', '--once', '/heli/scene/markers',
                         'visualization_msgs/msg/MarkerArray', timeout=60)
        assert code == 0 and 'frame_id: map' in out and 'ns: helicopter' in out, out
    finally:
        for r in started:
            r.stop()


def test_param_get_set_and_command_line_overrides(ws):
    env, tmp = ws
    node = Running(env, tmp, 'heli_slow_ctrl', 'slow_node', '--ros-args', '-p', 'gains.kp:=1.25',
                   '-p', 'integral.ki:=0.125')
    try:
        _wait_for_node(env, '/heli_slow_ctrl')
        code, out = ros2(env, 'param', 'get', '/heli_slow_ctrl', 'gains.kp')
        assert code == 0 and '1.25' in out, out
        code, out = ros2(env, 'param', 'get', '/heli_slow_ctrl', 'integral.ki')
        assert code == 0 and '0.125' in out, out
        code, out = ros2(env, 'param', 'set', '/heli_slow_ctrl', 'gains.poles', '[-2.0, 1.0]')
        assert code == 0 and 'Set parameter successful' in out, out
        code, out = ros2(env, 'param', 'set', '/heli_slow_ctrl', 'gains.poles', '[2.0, 1.0]')
        assert 'real part must be negative' in out, out
        code, out = ros2(env, 'param', 'set', '/heli_slow_ctrl', 'rates.slow_hz', '50.0')
        assert 'read-only' in out or 'read only' in out, out
        code, out = ros2(env, 'param', 'describe', '/heli_slow_ctrl', 'gains.kd')
        assert code == 0 and '1/s' in out and 'Min value: 0.0' in out, out
    finally:
        code, text = node.stop()
    assert code in (0, -signal.SIGINT), text


def test_topic_echo_once_shows_the_current_sample_and_hz_the_rate(ws):
    """A plant alone in real time (wait_subscribers 0: it starts without the graph and
    holds its trim controls): echo --once prints a state stamped within a few samples of
    the newest, and hz measures about 200 Hz."""
    env, tmp = ws
    node = Running(env, tmp, 'heli_plant', 'plant_node', '--ros-args', '-p', 'lockstep:=false',
                   '-p', 'scenario:=hover', '-p', 'duration_s:=60.0',
                   '-p', 'wait_subscribers:=0')
    try:
        _wait_for_node(env, '/heli_plant')  # (up: its start-up, numba's import included)
        time.sleep(4.0)  # the plant has published about 800 states
        t_call = time.time()
        code, out = ros2(env, 'topic', 'echo', '/heli/state', '--once', '--field', 'header.stamp')
        assert code == 0, out
        sec = int(re.search(r'sec: (\d+)', out).group(1))
        nsec = int(re.search(r'nanosec: (\d+)', out).group(1))
        stamp = sec + nsec * 1e-9
        # real time: the stamp is wall-clock time; the current sample, not one from the start
        assert t_call - 1.0 < stamp < time.time() + 0.1, (stamp, t_call)
        p = subprocess.Popen([str(ROS2), 'topic', 'hz', '/heli/state'], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        time.sleep(5.0)
        os.killpg(p.pid, signal.SIGINT)
        out, _ = p.communicate(timeout=15)
        rates = [float(r) for r in re.findall(r'average rate: ([\d.]+)', out)]
        assert rates and 150.0 < rates[-1] < 250.0, out
    finally:
        node.stop()

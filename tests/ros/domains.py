"""One allocator of DDS domains for every ROS test of a run: no two tests of the run share
a domain (a node a test left behind, a transient-local sample, a recorder, cannot reach
another test), and runs in different processes start in different blocks."""
import os

_BLOCK = 70
_BASE = 1 + (os.getpid() % 3) * _BLOCK  # domains 1..210 (Fast DDS takes up to 232)
_COUNT = [0]


def fresh_domain() -> int:
    """The next domain of this run's block."""
    _COUNT[0] += 1
    return _BASE + _COUNT[0] % _BLOCK


def node_context(cdir, domain: int, *overrides: str):
    """A fresh rclpy context on ``domain`` whose nodes read the project's parameter files
    (heli.yaml, the default preset, the slalom) and the ``-p name:=value`` overrides."""
    import rclpy
    args = ['--ros-args', '--params-file', str(cdir / 'heli.yaml'),
            '--params-file', str(cdir / 'presets' / 'default.yaml'), '-p', 'scenario:=slalom']
    for o in overrides:
        args += ['-p', o]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=args, domain_id=domain)
    return ctx

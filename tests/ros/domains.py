"""One allocator of DDS domains for every ROS test of a run: no two tests of the run share
a domain (a node a test left behind, a transient-local sample, a recorder, cannot reach
another test). The pytest-xdist workers of one run take disjoint blocks (by worker
number); runs in different processes otherwise start in different blocks (by pid)."""
import os

_DOMAINS = 210  # domains 1..210 (Fast DDS takes up to 232)


def _block() -> tuple[int, int]:
    """(first domain, size) of this process's block: _DOMAINS split into one block per
    xdist worker, else into 3 picked by the pid."""
    worker = os.environ.get('PYTEST_XDIST_WORKER', '')  # gw0, gw1, ... under xdist
    if worker.startswith('gw'):
        count = max(int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')), 1)
        index = int(worker[2:]) % count
    else:
        count, index = 3, os.getpid() % 3
    size = _DOMAINS // count
    if size < 8:
        raise RuntimeError(f'{count} xdist workers leave {size} DDS domains each: use fewer')
    return 1 + index * size, size


_BASE, _BLOCK = _block()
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

"""What the operating system does to a run: a hard kill of `heli fly --processes` leaves no
node running; a hard kill of a recording loses at most about bag.FLUSH_PERIOD_S of the
flight, and `heli bag recover` restores the rest; a disk that fills up (here a file-size
limit, which a root user cannot escape either) stops the flight with one line and a bag
that `bag recover` restores."""
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip('rclpy')

from domains import fresh_domain  # noqa: E402

from heli_bringup.bag import FLUSH_PERIOD_S  # noqa: E402
from heli_bringup.report import read_run  # noqa: E402

HELI = Path(sys.executable).parent / 'heli'


def _children(pid: int) -> list[int]:
    """The processes whose parent is pid (from /proc)."""
    out = []
    for d in Path('/proc').iterdir():
        if d.name.isdigit():
            try:
                stat = (d / 'stat').read_text()
            except OSError:
                continue
            if int(stat.rsplit(')', 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'


def _heli(args, tmp_path, **kw):
    env = dict(os.environ, ROS_DOMAIN_ID=str(fresh_domain()))
    log = open(tmp_path / 'heli.log', 'w')
    return subprocess.Popen([str(HELI), *args], env=env, stdout=log, stderr=subprocess.STDOUT,
                            text=True, **kw), tmp_path / 'heli.log'


def test_sigkill_of_fly_processes_leaves_no_node_running(tmp_path):
    p, log = _heli(['fly', 'slalom', '--processes', '--duration', '40'], tmp_path)
    t0 = time.monotonic()
    while len(_children(p.pid)) < 4:  # the four node processes
        time.sleep(0.1)
        assert time.monotonic() - t0 < 30 and p.poll() is None, log.read_text()
    time.sleep(3.0)  # the graph flies
    nodes = _children(p.pid)
    p.kill()
    p.wait()
    t_end = time.monotonic() + 5.0
    while any(_alive(n) for n in nodes) and time.monotonic() < t_end:
        time.sleep(0.05)
    left = [n for n in nodes if _alive(n)]
    for n in left:
        os.kill(n, signal.SIGKILL)
    assert not left, f'node processes still running 5 s after the runner was killed: {left}'


def test_sigkill_of_a_real_time_recording_loses_at_most_the_flush_period(tmp_path):
    """Real time, so that the flight's time is the wall clock: the recovered bag ends
    within FLUSH_PERIOD_S (and a little discovery and scheduling) of the kill."""
    run = tmp_path / 'run'
    p, log = _heli(['fly', 'slalom', '--realtime', '--out', str(run)], tmp_path)
    mcap = run / 'bag' / 'bag_0.mcap'
    t0 = time.monotonic()
    while not mcap.exists() or mcap.stat().st_size < 200_000:
        time.sleep(0.05)
        assert time.monotonic() - t0 < 60 and p.poll() is None, log.read_text()
    time.sleep(1.5)
    killed_at = time.time()
    p.kill()
    p.wait()
    assert not (run / 'bag' / 'metadata.yaml').exists()  # hard-killed: not finished
    r = subprocess.run([str(HELI), 'bag', 'recover', str(run / 'bag'), str(tmp_path / 'new')],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rec = read_run(tmp_path / 'new')
    last_state_s = (rec.start_ns * 1e-9) + rec.t[-1]  # wall-clock stamps in real time
    lost = killed_at - last_state_s
    assert 0.0 <= lost <= FLUSH_PERIOD_S + 0.5, lost


def _file_size_limit(nbytes: int):
    def limit():  # in the child: writes past nbytes fail with EFBIG, the signal ignored
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return limit


def test_a_full_disk_stops_the_flight_with_one_line_and_a_recoverable_bag(tmp_path):
    run = tmp_path / 'run'
    p, log = _heli(['fly', 'hover', '--out', str(run)], tmp_path,
                   preexec_fn=_file_size_limit(300_000))
    assert p.wait(timeout=120) == 1, log.read_text()
    lines = log.read_text().splitlines()
    text = log.read_text()
    assert 'Traceback' not in text and '  File "' not in text and '[FATAL]' not in text
    assert lines[-1].startswith('heli: recording failed, the run stopped: ')
    assert 'File too large' in lines[-1] and 'heli bag recover' in lines[-1]
    r = subprocess.run([str(HELI), 'bag', 'recover', str(run / 'bag'), str(tmp_path / 'new')],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rec = read_run(tmp_path / 'new')
    assert rec.t[-1] > 1.0  # some seconds of the flight were kept

"""``heli report DIR_OR_BAG``: the metrics of a recorded run from its bag alone, a
``report.md`` and PNG plots (the paper's Fig. 3 panels and the controls with limits).

The bag is read with the independent ``rosbags`` reader. The commanded path is rebuilt
from the recorded horizons with the slow loop's own interpolation (exact at the 50 ms
samples, quintic Hermite between them), so the position, altitude and airspeed errors
agree with the flight's to about 1e-6; the attitude errors and saturation use the
recorded commands and flags and agree exactly. The scenario's settling time and the
vehicle's travel limits come from the bag's ``custom_data``, written by ``heli fly``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heli_analysis.metrics import attitude_in_effect, compute_metrics
from heli_common.horizon import Horizon, interpolate
from heli_ros import convert, topics

from . import run_decoder as rd
from .bag import BagError


@dataclass
class RecordedRun:
    """Arrays of a recorded run (n plant steps), as the monitor builds them."""

    t: np.ndarray
    dt_s: float
    x: np.ndarray
    att_cmd: np.ndarray
    u_act: np.ndarray
    saturated: np.ndarray
    horizons: dict
    custom: dict
    counts: dict


def find_bag(path: Path) -> Path:
    """A bag directory given itself or a run directory holding ``bag/``."""
    path = Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such file or directory')
    if (path / 'metadata.yaml').is_file():
        return path
    if (path / 'bag' / 'metadata.yaml').is_file():
        return path / 'bag'
    raise BagError(f'{path}: not a bag directory (no metadata.yaml) nor a run directory with bag/')


def read_run(path: Path) -> RecordedRun:
    """Read a bag written by ``heli fly`` into arrays; clear errors for anything else."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    bag = find_bag(path)
    horizons = {}
    try:
        import yaml
        info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        custom = dict(info.get('custom_data') or {})
    except Exception as exc:
        raise BagError(f'{bag}/metadata.yaml: not a rosbag2 metadata file: {exc}') from None
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
            present = {c.topic for c in r.connections}
            need = {topics.STATE_TOPIC, topics.ATTITUDE_CMD_TOPIC, topics.PATH_TOPIC,
                    topics.ACTUATORS_TOPIC}
            if not need <= present:
                raise BagError(f'{bag}: not a heli-fc run: missing topics '
                               f'{sorted(need - present)}')
            conns = [c for c in r.connections if c.topic in need | {topics.CONTROLS_TOPIC}]
            counts = {c.topic: c.msgcount for c in r.connections}
            rows = {k.topic: rd.Rows(k, counts.get(k.topic, 0)) for k in rd.KINDS}
            for c, _, raw in r.messages(connections=conns):
                m = r.deserialize(raw, c.msgtype)
                if c.topic in rows:
                    rows[c.topic].take(m)
                else:
                    t0, times, p, v, a, psi = convert.msg_to_horizon_arrays(m)
                    horizons[t0] = Horizon(times, p, v, a, psi)
            states, cmds = rows[topics.STATE_TOPIC], rows[topics.ATTITUDE_CMD_TOPIC]
            acts, ctl = rows[topics.ACTUATORS_TOPIC], rows[topics.CONTROLS_TOPIC]
    except BagError:
        raise
    except Exception as exc:  # rosbags' own errors: truncated, foreign, corrupt
        raise BagError(f'{bag}: cannot read the bag: {type(exc).__name__}: {exc}') from None
    if not states.n or not cmds.n or not horizons:
        raise BagError(f'{bag}: the bag holds no flight (states {states.n}, commands '
                       f'{cmds.n}, horizons {len(horizons)})')
    s_t, s_x = states.sorted()
    c_t, c = cmds.sorted()
    a_t, a = acts.sorted()
    ts = s_t[:-1]  # the last state closes the run
    dt = int(ts[1] - ts[0]) if len(ts) > 1 else 0
    complete = np.isin(ts + dt, a_t) & (ts >= c_t[0])
    if not np.all(complete):  # a recovered (cut) recording: keep the complete steps
        first_gap = int(np.argmin(complete))
        if np.any(complete[first_gap:]):
            raise BagError(f'{bag}: samples missing in the middle of the run (at '
                           f'{ts[first_gap] * 1e-9:.3f} s)')
        ts = ts[:first_gap]
        custom['truncated_at_s'] = repr(float(ts[-1]) * 1e-9 if len(ts) else 0.0)
    ctl_t = ctl.sorted()[0]
    if len(ctl_t) < 2:
        raise BagError(f'{bag}: fewer than two controls messages: no fast-loop period')
    fast_ns = int(np.min(np.diff(ctl_t)))
    att = attitude_in_effect(ts, fast_ns, c_t, c[:, rd.ATTITUDE], c[:, rd.ATTITUDE_RATE],
                             c[:, rd.ATTITUDE_ACCEL]) if len(ts) else np.zeros((0, 3))
    k = np.searchsorted(a_t, ts + dt)
    return RecordedRun(ts * 1e-9, dt * 1e-9, s_x[:len(ts)], att, a[k][:, rd.ACTUATOR_POSITION],
                       a[k][:, rd.SATURATED] > 0.5, horizons, custom, counts)


class _RecordedPath:
    """The commanded path as the slow loop saw it: the latest horizon, interpolated."""

    def __init__(self, horizons: dict):
        self.stamps = np.array(sorted(horizons))
        self.h = horizons

    def sample_many(self, times):
        times = np.atleast_1d(times)
        p, v, a = (np.empty((len(times), 3)) for _ in range(3))
        psi = np.empty(len(times))
        for i, t in enumerate(times):
            k = int(self.stamps[np.searchsorted(self.stamps, round(t * 1e9), side='right') - 1])
            s = interpolate(self.h[k], float(t))
            p[i], v[i], a[i], psi[i] = s.p, s.v, s.a, s.psi
        return p, v, a, psi


def report(path: Path, out_dir: Path | None = None) -> dict:
    """Write report.md and the plots for a run; returns its metrics."""
    from heli_analysis import plots
    run = read_run(path)
    bag = find_bag(path)
    out = Path(out_dir) if out_dir is not None else bag.parent
    out.mkdir(parents=True, exist_ok=True)
    settle = float(run.custom.get('settle_time_s', 0.0))
    sim_time = len(run.t) * run.dt_s  # as the batch simulator counts it
    wall = float(run.custom.get('wall_time_s', 'nan'))
    rp = _RecordedPath(run.horizons)
    if run.t[-1] < settle:
        raise BagError(f'{bag}: the run ends at {run.t[-1]:.2f} s, before the settling time '
                       f'{settle} s: no metrics')
    m = compute_metrics(run.t, run.x, run.att_cmd, run.saturated, rp, settle, sim_time,
                        wall if wall == wall else 1.0,
                        float(run.custom.get('ground_alt_m', 0.0)),
                        float(run.custom.get('ground_clearance_m', 0.0)), None,
                        run.custom.get('mte') or None,
                        json.loads(run.custom.get('steady_wind_ned_mps', '[0, 0, 0]')))
    if wall != wall:  # not recorded (a recovered bag): no wall time, no real-time factor
        del m['wall_time_s'], m['real_time_factor']
    p_c, v_c, _, _ = rp.sample_many(run.t)
    fig = plots.tracking_figure(run.t, run.x, run.att_cmd, p_c, v_c)
    fig.savefig(out / 'tracking.png', dpi=110)
    limits = (json.loads(run.custom['control_limits_rad'])
              if 'control_limits_rad' in run.custom else None)
    fig2 = plots.controls_figure(run.t, run.u_act, *(limits if limits else (None, None)))
    fig2.savefig(out / 'controls.png', dpi=110)
    plots.pyplot().close('all')
    lines = [f'# Run report: {run.custom.get("scenario", "?")} '
             f'({run.custom.get("preset", "?")} preset, '
             f'vehicle {run.custom.get("vehicle", "?")}, '
             f'{run.custom.get("plant_model", "tman")} plant)', '',
             f'From the bag `{bag}` alone. Metrics after {settle} s'
             + (f' (recording cut at {float(run.custom["truncated_at_s"]):.3f} s)'
                if 'truncated_at_s' in run.custom else '')
             + ':', '',
             '| metric | value |', '|---|---|',
             *[f'| {k} | {v:.6g} |' if isinstance(v, float) else f'| {k} | {v} |'
               for k, v in m.items()], '',
             'Messages: ' + ', '.join(f'{k} {v}' for k, v in sorted(run.counts.items())), '',
             '![tracking](tracking.png)', '', '![controls](controls.png)', '']
    (out / 'report.md').write_text('\n'.join(lines))
    return m

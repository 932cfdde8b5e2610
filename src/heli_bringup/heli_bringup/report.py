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
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heli_analysis.metrics import attitude_in_effect, compute_metrics
from heli_analysis.verdict import MTE_STANDARDS, note_state_gaps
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
    start_ns: int = 0  # the run's time 0 in the stamps' time [ns] (real time: /heli/start)
    #: real time: the state gaps and the longest [s] (rd.RealTimeRun); None in lockstep
    gaps: tuple[int, float] | None = None
    #: estimated sensing (lockstep): the estimate (n, 12) and its 1-sigma (n, 9) at t
    x_est: np.ndarray | None = None
    sigma_est: np.ndarray | None = None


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


def read_metadata(bag: Path) -> dict:
    """The ``rosbag2_bagfile_information`` of a bag directory's metadata.yaml (its
    ``topics_with_message_count`` a list, its ``custom_data`` a dict, empty when absent);
    one-line BagError when it is not one."""
    import yaml
    try:
        info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        if not isinstance(info, dict):
            raise TypeError(f'a {type(info).__name__}, not a mapping')
        info['topics_with_message_count'] = list(info.get('topics_with_message_count') or [])
        info['custom_data'] = dict(info.get('custom_data') or {})
        return info
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f':{mark.line + 1}:{mark.column + 1}' if mark is not None else ''
        raise BagError(f'{bag}/metadata.yaml{where}: not valid YAML: '
                       f'{getattr(exc, "problem", None) or type(exc).__name__}') from None
    except (OSError, UnicodeDecodeError, KeyError, TypeError, ValueError) as exc:
        raise BagError(f'{bag}/metadata.yaml: not a rosbag2 metadata file '
                       f'({type(exc).__name__}: {" ".join(str(exc).split())})') from None


def _custom_number(bag: Path, custom: dict, key: str, default: float) -> float:
    """A number of the bag's custom_data (written by heli fly); BagError naming it."""
    try:
        return float(custom.get(key, default))
    except (TypeError, ValueError):
        raise BagError(f'{bag}/metadata.yaml: custom_data.{key}: not a number: '
                       f'{custom.get(key)!r}') from None


def _custom_json(bag: Path, custom: dict, key: str, default, shape: tuple):
    """A JSON array of numbers in the bag's custom_data, of the given shape; BagError
    naming it."""
    try:
        v = np.asarray(json.loads(custom[key]) if key in custom else default, dtype=float)
        if v.shape != shape or not np.all(np.isfinite(v)):
            raise ValueError(f'shape {v.shape}, expected {shape}, finite')
        return v.tolist()
    except (TypeError, ValueError) as exc:
        raise BagError(f'{bag}/metadata.yaml: custom_data.{key}: not a JSON array of '
                       f'numbers as heli fly writes it ({exc})') from None


def recorded_in_real_time(custom: dict, has_start: bool) -> bool:
    """Whether a bag is of a real-time run: it holds /heli/start, or heli fly wrote
    ``clock: real time`` into its custom_data."""
    return has_start or custom.get('clock') == 'real time'


def read_run(path: Path) -> RecordedRun:
    """Read a bag written by ``heli fly`` into arrays; clear errors for anything else."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    bag = find_bag(path)
    horizons = {}
    custom = read_metadata(bag)['custom_data']
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
            present = {c.topic for c in r.connections}
            need = {topics.STATE_TOPIC, topics.ATTITUDE_CMD_TOPIC, topics.PATH_TOPIC,
                    topics.ACTUATORS_TOPIC}
            if not need <= present:
                raise BagError(f'{bag}: not a heli-fc run: missing topics '
                               f'{sorted(need - present)}')
            estimated = topics.TRUTH_TOPIC in present
            conns = [c for c in r.connections if c.topic in need | {
                topics.CONTROLS_TOPIC, topics.TRUTH_TOPIC}]
            counts = {c.topic: c.msgcount for c in r.connections}
            start_ns = None  # real time: the run's time 0, first (one message)
            start = [c for c in r.connections if c.topic == topics.START_TOPIC]
            if start:
                for c, _, raw in r.messages(connections=start):
                    start_ns = convert.msg_to_start(r.deserialize(raw, c.msgtype))[0]
                    break
            kinds = rd.KINDS if not estimated else (
                rd.TRUE_STATES, rd.ESTIMATES) + rd.KINDS[1:]
            rows = {k.topic: rd.Rows(k, counts.get(k.topic, 0)) for k in kinds}
            for c, _, raw in r.messages(connections=conns):
                m = r.deserialize(raw, c.msgtype)
                if c.topic in rows:
                    rows[c.topic].take(m)
                else:  # the horizons' times from the run's start (real time: wall-clock
                    # stamps as doubles would lose the interpolation's precision)
                    t0, times, p, v, a, psi = convert.msg_to_horizon_arrays(m, start_ns or 0)
                    horizons[t0] = Horizon(times, p, v, a, psi)
            states, cmds = rd.true_states(rows), rows[topics.ATTITUDE_CMD_TOPIC]
            acts, ctl = rows[topics.ACTUATORS_TOPIC], rows[topics.CONTROLS_TOPIC]
    except BagError:
        raise
    except Exception as exc:  # rosbags' own errors: truncated, foreign, corrupt
        raise BagError(f'{bag}: cannot read the bag: {type(exc).__name__}: {exc}') from None
    if not states.n or not cmds.n or not horizons:
        raise BagError(f'{bag}: the bag holds no flight (states {states.n}, commands '
                       f'{cmds.n}, horizons {len(horizons)})')
    if recorded_in_real_time(custom, start_ns is not None):
        return _real_time_run(bag, rows, start_ns, horizons, custom, counts)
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
    x_est = sigma = None
    if estimated:  # the estimate at each state's stamp (NaN where there was none)
        e_t, e = rows[topics.STATE_TOPIC].sorted()
        j = np.searchsorted(e_t, ts)
        ok = (j < len(e_t)) & (e_t[np.minimum(j, len(e_t) - 1)] == ts)
        full = np.full((len(ts), e.shape[1]), np.nan)
        full[ok] = e[j[ok]]
        x_est, sigma = full[:, :12], full[:, 12:]
    return RecordedRun(ts * 1e-9, dt * 1e-9, s_x[:len(ts)], att, a[k][:, rd.ACTUATOR_POSITION],
                       a[k][:, rd.SATURATED] > 0.5, horizons, custom, counts,
                       x_est=x_est, sigma_est=sigma)


def _real_time_run(bag, rows, start_ns, horizons, custom, counts) -> RecordedRun:
    """A run recorded in real time: from the plant's start (/heli/start), the states as
    they came (rd.assemble_real_time: gaps counted, not an error)."""
    if start_ns is None:
        raise BagError(f'{bag}: a real-time run without /heli/start: the run\'s time 0 is '
                       'unknown (was the recording started after the flight?)')
    try:
        run = rd.assemble_real_time(rows, start_ns)
    except ValueError as exc:
        raise BagError(f'{bag}: {exc}') from None
    if not len(run.t_ns):
        raise BagError(f'{bag}: no state with its step\'s actuator sample after the start: '
                       'no run to measure')
    return RecordedRun((run.t_ns - start_ns) * 1e-9, run.dt_ns * 1e-9, run.x, run.att,
                       run.u_act, run.saturated, horizons, custom, counts, start_ns,
                       (run.gaps, run.max_gap_ns * 1e-9))


class _RecordedPath:
    """The commanded path as the slow loop saw it: the latest horizon (stamps [ns] in the
    stamps' time, times [s] since start_ns), interpolated, at the run's time t [s]."""

    def __init__(self, horizons: dict, start_ns: int = 0):
        self.stamps = np.array(sorted(horizons))
        self.h = horizons
        self.start_ns = start_ns

    def sample_many(self, times):
        times = np.atleast_1d(times)
        p, v, a = (np.empty((len(times), 3)) for _ in range(3))
        psi = np.empty(len(times))
        for i, t in enumerate(times):
            j = np.searchsorted(self.stamps, round(t * 1e9) + self.start_ns, side='right') - 1
            k = int(self.stamps[max(j, 0)])
            s = interpolate(self.h[k], float(t))
            p[i], v[i], a[i], psi[i] = s.p, s.v, s.a, s.psi
        return p, v, a, psi


def report(path: Path, out_dir: Path | None = None) -> dict:
    """Write report.md and the plots for a run (into out_dir, default beside the bag);
    returns its metrics. A directory that cannot be written is one BagError."""
    run = read_run(path)
    bag = find_bag(path)
    out = Path(out_dir) if out_dir is not None else bag.parent
    try:
        return _report(run, bag, out)
    except OSError as exc:
        raise BagError(f'{out}: cannot write the report: {exc.strerror or exc}'
                       + ('' if out_dir is not None else ' (give --out DIR)')) from None


def _report(run: RecordedRun, bag: Path, out: Path) -> dict:
    from heli_analysis import plots
    out.mkdir(parents=True, exist_ok=True)
    settle = _custom_number(bag, run.custom, 'settle_time_s', 0.0)
    if run.start_ns:  # real time: from the start to the end of the last step, in ns
        sim_time = (int(round(run.t[-1] * 1e9)) + int(round(run.dt_s * 1e9))) * 1e-9
    else:
        sim_time = len(run.t) * run.dt_s  # as the batch simulator counts it
    wall = _custom_number(bag, run.custom, 'wall_time_s', math.nan)
    rp = _RecordedPath(run.horizons, run.start_ns)
    mte = run.custom.get('mte') or None
    if mte is not None and (not isinstance(mte, str) or mte not in MTE_STANDARDS):
        raise BagError(f'{bag}/metadata.yaml: custom_data.mte: unknown task element {mte!r} '
                       f'(known: {", ".join(MTE_STANDARDS)})')
    if run.t[-1] < settle:
        raise BagError(f'{bag}: the run ends at {run.t[-1]:.2f} s, before the settling time '
                       f'{settle} s: no metrics')
    m = compute_metrics(run.t, run.x, run.att_cmd, run.saturated, rp, settle, sim_time,
                        wall if wall == wall else 1.0,
                        _custom_number(bag, run.custom, 'ground_alt_m', 0.0),
                        _custom_number(bag, run.custom, 'ground_clearance_m', 0.0), None,
                        mte, _custom_json(bag, run.custom, 'steady_wind_ned_mps', [0, 0, 0],
                                          (3,)))
    if wall != wall:  # not recorded (a recovered bag): no wall time, no real-time factor
        del m['wall_time_s'], m['real_time_factor']
    if run.gaps is not None:  # real time, as heli fly --realtime reports it
        note_state_gaps(m, *run.gaps)
    p_c, v_c, _, _ = rp.sample_many(run.t)
    fig = plots.tracking_figure(run.t, run.x, run.att_cmd, p_c, v_c)
    fig.savefig(out / 'tracking.png', dpi=110)
    limits = (_custom_json(bag, run.custom, 'control_limits_rad', None, (2, 4))
              if 'control_limits_rad' in run.custom else None)
    fig2 = plots.controls_figure(run.t, run.u_act, *(limits if limits else (None, None)))
    fig2.savefig(out / 'controls.png', dpi=110)
    figures = ['![tracking](tracking.png)', '', '![controls](controls.png)', '']
    if run.x_est is not None:  # estimated sensing: the estimate against the truth
        from heli_analysis.navigation import errors, rms_errors_from
        m.update(rms_errors_from(run.t, run.x, run.x_est, settle))
        plots.estimate_figure(run.t, errors(run.x, run.x_est), run.sigma_est).savefig(
            out / 'estimate.png', dpi=110)
        figures += ['![estimate](estimate.png)', '']
    if _scene_figure(bag, out, run.custom):
        figures += ['![scene](scene.png)', '']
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
             *figures]
    (out / 'report.md').write_text('\n'.join(lines))
    return m


def _scene_figure(bag: Path, out: Path, custom: dict) -> bool:
    """scene.png: the recorded 3D scene (/heli/scene/markers, as a viewer shows it) at the
    end, and a close-up of the helicopter when it banked most. False (no figure) for a bag
    recorded before the scene was."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from heli_analysis import plots
    from heli_view.scene import Shape
    kinds = {1: 'cube', 2: 'sphere', 3: 'cylinder', 4: 'line_strip'}
    latest: dict[tuple, Shape] = {}  # (ns, id) -> the last shape
    banked, worst = None, -1.0  # the helicopter's parts when it banked most, the bank
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        conns = [c for c in r.connections if c.topic == topics.SCENE_TOPIC]
        if not conns:
            return False
        for c, _, raw in r.messages(connections=conns):
            parts = []
            for mk in r.deserialize(raw, c.msgtype).markers:
                o, p, sc, col = mk.pose.orientation, mk.pose.position, mk.scale, mk.color
                s = Shape(mk.ns, mk.id, kinds[mk.type], np.array([p.x, p.y, p.z]),
                          np.array([o.x, o.y, o.z, o.w]), (sc.x, sc.y, sc.z),
                          (col.r, col.g, col.b, col.a),
                          np.array([[q.x, q.y, q.z] for q in mk.points]) if mk.points else None)
                latest[(mk.ns, mk.id)] = s
                if mk.ns == 'helicopter':
                    parts.append(s)
            if parts:  # the fuselage (part 0): its ROS roll
                x, y, z, w = parts[0].orientation
                bank = abs(math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
                if bank > worst:
                    banked, worst = parts, bank
    if banked is None:
        return False
    lo, hi = plots.close_up_box(banked)
    close = list(banked)
    for s in latest.values():
        if s.kind == 'line_strip':
            inside = np.all((s.points >= lo) & (s.points <= hi), axis=1)
            if inside.sum() >= 2:
                close.append(Shape(s.ns, s.id, s.kind, s.position, s.orientation, s.scale,
                                   s.color, s.points[inside]))
    title = (f'{custom.get("scenario", "?")}: the recorded scene (ENU map); close-up at the '
             f'largest bank, {math.degrees(worst):.1f} deg')
    plots.scene_figure(list(latest.values()), close, title).savefig(out / 'scene.png', dpi=110)
    return True

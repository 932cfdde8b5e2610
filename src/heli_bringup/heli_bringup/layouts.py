"""Foxglove layouts of the graph's topics, generated from the topic, joint and frame names
of heli_ros.topics and the vehicle's travel limits (foxglove-sdk's ``foxglove.layouts``),
so that a renamed topic, a reordered joint or a new vehicle cannot leave a hand-written
layout behind. tests/ros/test_layout.py checks every path and label on a recorded flight.

Files (write_layouts, committed in config/foxglove for heli.yaml's vehicle): one per kind
and sensing mode, because what a panel must read differs between them:

==========================  ======  =========  ============================================
file                        kind    sensing    for
==========================  ======  =========  ============================================
heli_live.json              live    ideal      a running graph (``heli fly``, the live view)
heli_bag.json               bag     ideal      a recording (``runs/*/bag``)
heli_live_estimated.json    live    estimated  ``--sensing estimated``: /heli/state is
heli_bag_estimated.json     bag     estimated  the estimate, /heli/truth the true state
==========================  ======  =========  ============================================

Structure: on the left the 3D scene (fixed frame ENU ``map``, following the FLU body
``base_link``; the scene markers and the transform frames) above the diagnostics (the
plant's status in detail, every node's in a summary); on the right tabs:

- Tracking: north, east, altitude [m], speed [m/s], roll, pitch, yaw [deg], commanded
  (/heli/path's first point, /heli/attitude_cmd) against actual (/heli/state, or
  /heli/truth with estimated sensing: the aircraft, not what the controllers believe),
  and the ground track (north against east [m]).
- Controls: each control [deg, deviation from hover trim], commanded (/heli/controls)
  and actual (/heli/actuators), with its travel limits as two constant dashed series
  (FoxQL ``.@mul(0).@add(limit)`` on the actuator position: a Plot panel has no
  reference lines, and fixed y-axis bounds at the limits would hide a command beyond
  them, which the fast loop does not clip); below them the saturation flags
  (/heli/actuators effort, 1.0 where travel or rate clipped the command).
- Estimate (estimated sensing): north, east, altitude [m] and roll, pitch, yaw [deg] of
  the estimate (/heli/state) against the truth (/heli/truth).

Attitudes are FoxQL's ``.@rpy`` of the state quaternion: the 3-2-1 angles of the body
(FRD) relative to map_ned (tested), in [deg] with ``.@degrees``.

Live against bag, only where it matters: a live plot shows a sliding window of the last
LIVE_WINDOW_S seconds, a bag's plots the whole recording. Both time each sample by its
header stamp (the sample's own time): the live view broadcasts the samples' time as the
server's (sim time in lockstep, heli_view.node), so the window follows the flight.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from foxglove import layouts as fl

from heli_analysis.settings import load_settings
from heli_common.schema import SENSING_MODES
from heli_ros import topics

KINDS = ('live', 'bag')
#: [s] the live plots' sliding window
LIVE_WINDOW_S = 30.0
#: FoxQL's ``.@rpy`` fields, named as the attitude command's joints are
EULER_AXES = ('roll', 'pitch', 'yaw')
#: NED position on the wire as plotted: (quantity, Point field, FoxQL suffix); altitude is
#: minus down
POSITION_AXES = (('north', 'x', ''), ('east', 'y', ''), ('altitude', 'z', '.@negative'))
#: The status the detail panel opens on: the plant's (heli_ros.convert.diagnostics names
#: each node's status after the node, under hardware_id 'heli'); the test finds it in a
#: recorded /diagnostics.
DIAGNOSTICS_HARDWARE_ID = 'heli'
DIAGNOSTICS_NODE = 'heli_plant'
#: Transform frames drawn in the scene: the ENU world and the FLU body. The NED and FRD
#: frames of the messages are fixed rotations at the same origins: listed, not drawn.
SHOWN_FRAMES = (topics.ENU_FRAME, topics.FLU_FRAME)
HIDDEN_FRAMES = (topics.WORLD_FRAME, topics.BODY_FRAME)
#: the travel limits and a clipped command; a free one
ALARM_COLOR = '#d9534f'
FREE_COLOR = '#5cb85c'
#: (u_min, u_max): per control, CONTROL_NAMES order
Limits = tuple[Sequence[float], Sequence[float]]


def layout_file(kind: str, sensing: str) -> str:
    """The file name of a layout: heli_<kind>.json, heli_<kind>_estimated.json."""
    return f'heli_{kind}.json' if sensing == 'ideal' else f'heli_{kind}_{sensing}.json'


def default_control_limits_rad(vehicle_file: str | None = None) -> Limits:
    """(u_min, u_max) [rad; deviations from hover trim, CONTROL_NAMES order] of heli.yaml's
    vehicle, or of vehicle_file (any scenario: the vehicle is the configuration's)."""
    plant = load_settings('slalom', vehicle_file=vehicle_file).plant
    return plant.u_min, plant.u_max


@dataclass(frozen=True)
class _View:
    """What a kind of layout changes in every time-based panel: the time window."""

    kind: str
    #: the time a point is plotted at: the sample's own
    timing = 'headerStamp'

    def series(self, path: str, label: str, **style) -> fl.PlotSeries:
        return fl.PlotSeries(value=path, label=label, enabled=True,
                             timestamp_method=self.timing, **style)

    def plot(self, title: str, unit: str, series: list[fl.PlotSeries]) -> fl.PlotPanel:
        """A time plot of series in unit (the y-axis label)."""
        if self.kind == 'live':
            window = dict(time_window_mode='sliding', following_view_width=LIVE_WINDOW_S,
                          playback_bar_position='right')
        else:
            window = dict(time_window_mode='automatic')  # a recording: its whole range
        return fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=series, x_axis_val='timestamp', is_synced=True, y_axis_label=unit,
            show_legend=True, legend_display='top', **window))

    def states(self, title: str, series: list[fl.StateTransitionsSeries]
               ) -> fl.StateTransitionsPanel:
        """A state-transitions panel of series, over the same window as the plots."""
        if self.kind == 'live':
            window = dict(time_window_mode='sliding', x_axis_range=LIVE_WINDOW_S,
                          playback_bar_position='right')
        else:
            window = dict(time_window_mode='automatic')
        return fl.StateTransitionsPanel(title=title, config=fl.StateTransitionsConfig(
            paths=series, is_synced=True, show_legend=True, **window))


def _words(name: str) -> str:
    """A joint name as a label starts: 'lateral_cyclic' -> 'lateral cyclic'."""
    return name.replace('_', ' ')


def _split(direction: str, *contents) -> fl.SplitContainer:
    """Contents side by side (row) or one above the other (column), in equal parts."""
    return fl.SplitContainer(direction=direction,
                             items=[fl.SplitItem(content=c) for c in contents])


def _grid(panels: list) -> fl.SplitContainer:
    """Panels in two columns, the first half on the left."""
    half = (len(panels) + 1) // 2
    return _split('row', _split('column', *panels[:half]), _split('column', *panels[half:]))


def _odom_position(topic: str, field: str, suffix: str) -> str:
    """[m] a component of an Odometry's position (map_ned)."""
    return f'{topic}.pose.pose.position.{field}{suffix}'


def _odom_attitude_deg(topic: str, axis: str) -> str:
    """[deg] a 3-2-1 angle of an Odometry's orientation (body FRD relative to map_ned)."""
    return f'{topic}.pose.pose.orientation.@rpy.{axis}.@degrees'


def _path_position(field: str, suffix: str) -> str:
    """[m] a component of the commanded position now (the horizon's first point, map_ned)."""
    return f'{topics.PATH_TOPIC}.points[0].transforms[0].translation.{field}{suffix}'


def _against(view: _View, title: str, unit: str, reference: tuple[str, str],
             other: tuple[str, str]) -> fl.PlotPanel:
    """A plot of one quantity from two sources, each (path, label)."""
    return view.plot(title, unit, [view.series(*reference), view.series(*other)])


def _tracking(view: _View, actual: str) -> fl.SplitContainer:
    """Commanded against actual (topic ``actual``): position, speed, attitude; ground track."""
    left = [_against(view, f'{q.capitalize()} [m]: commanded and actual', 'm',
                     (_path_position(f, s), f'{q} commanded'),
                     (_odom_position(actual, f, s), f'{q} actual'))
            for q, f, s in POSITION_AXES]
    left.append(_against(
        view, 'Speed [m/s]: commanded and actual (body velocity norm; airspeed in still air)',
        'm/s', (f'{topics.PATH_TOPIC}.points[0].velocities[0].linear.@norm', 'speed commanded'),
        (f'{actual}.twist.twist.linear.@norm', 'speed actual')))
    right = [_against(view, f'{a.capitalize()} [deg]: slow-loop command and actual', 'deg',
                      (f'{topics.ATTITUDE_CMD_TOPIC}.position'
                       f'[{topics.ATTITUDE_CMD_NAMES.index(a)}].@degrees', f'{a} commanded'),
                      (_odom_attitude_deg(actual, a), f'{a} actual'))
             for a in EULER_AXES]
    track = fl.PlotConfig(
        paths=[fl.PlotSeries(value=_path_position('x', ''), x_value_path=_path_position('y', ''),
                             label='path commanded', enabled=True),  # x north, y east
               fl.PlotSeries(value=_odom_position(actual, 'x', ''),
                             x_value_path=_odom_position(actual, 'y', ''),
                             label='path actual', enabled=True)],
        x_axis_val='custom', time_range='all', axis_scales_mode='lockedScales',
        x_axis_label='east [m]', y_axis_label='north [m]', show_legend=True,
        legend_display='top')
    right.append(fl.PlotPanel(title='Ground track: north [m] against east [m]', config=track))
    return _grid(left + right)


def _controls(view: _View, limits_deg: Limits) -> fl.SplitContainer:
    """Each control commanded and actual with its travel limits [deg]; the saturation flags."""
    panels = []
    for i, joint in enumerate(topics.CONTROLS_NAMES):  # /heli/controls and /heli/actuators
        actual = f'{topics.ACTUATORS_TOPIC}.position[{i}]'
        lo, hi = limits_deg[0][i], limits_deg[1][i]
        limits = [view.series(f'{actual}.@mul(0).@add({v:g})',
                              f'{_words(joint)} {end} {v:g} deg', line_style='dashed',
                              color=ALARM_COLOR)
                  for end, v in (('min', lo), ('max', hi))]
        panels.append(view.plot(
            f'{_words(joint).capitalize()} [deg from hover trim]: commanded, actual, travel '
            f'{lo:g} to {hi:g}', 'deg',
            [view.series(f'{topics.CONTROLS_TOPIC}.position[{i}].@degrees',
                         f'{_words(joint)} commanded'),
             view.series(f'{actual}.@degrees', f'{_words(joint)} actual'), *limits]))
    clipped = fl.StateTransitionsRangeCustomStates(
        states=[fl.StateTransitionsRangeCustomState(value=0.5, operator='>=', label='clipped',
                                                    color=ALARM_COLOR)],
        otherwise=fl.StateTransitionsBaseCustomState(label='free', color=FREE_COLOR))
    saturation = view.states(
        'Saturation: the command clipped by travel or rate (actuator effort 1.0)',
        [fl.StateTransitionsSeries(value=f'{topics.ACTUATORS_TOPIC}.effort[{i}]',
                                   label=_words(joint), enabled=True,
                                   timestamp_method=view.timing, custom_states=clipped)
         for i, joint in enumerate(topics.CONTROLS_NAMES)])
    return _split('column', _grid(panels), saturation)


def _estimate(view: _View) -> fl.SplitContainer:
    """The navigation estimate (/heli/state) against the truth (/heli/truth)."""
    est, truth = topics.STATE_TOPIC, topics.TRUTH_TOPIC
    position = [_against(view, f'{q.capitalize()} [m]: estimate and truth', 'm',
                         (_odom_position(truth, f, s), f'{q} truth'),
                         (_odom_position(est, f, s), f'{q} estimate'))
                for q, f, s in POSITION_AXES]
    attitude = [_against(view, f'{a.capitalize()} [deg]: estimate and truth', 'deg',
                         (_odom_attitude_deg(truth, a), f'{a} truth'),
                         (_odom_attitude_deg(est, a), f'{a} estimate'))
                for a in EULER_AXES]
    return _grid(position + attitude)


def _scene() -> fl.ThreeDeePanel:
    """The 3D scene: fixed ENU ``map`` (the grid is its ground plane, altitude 0), the
    camera following the body ``base_link``'s position, the scene markers and frames."""
    config = fl.ThreeDeeConfig(
        fixed_frame=topics.ENU_FRAME, follow_tf=topics.FLU_FRAME, follow_mode='follow-position',
        enu_frame_id=topics.ENU_FRAME,
        camera_state=fl.ThreeDeeCameraState(distance=60.0, phi=60.0, theta_offset=45.0,
                                            perspective=True),
        scene=fl.BaseRendererSceneSettings(transforms=fl.BaseRendererTransforms(
            visible=True, show_label=True, axis_size=3.0)),
        transforms={f'frame:{f}': fl.BaseRendererLayerSettingsTransform(visible=f in SHOWN_FRAMES)
                    for f in SHOWN_FRAMES + HIDDEN_FRAMES},
        topics={topics.SCENE_TOPIC: fl.BaseRendererRosMarkerTopicSettings(visible=True)},
        layers={'grid': fl.BaseRendererGridLayerSettings(
            instance_id='grid', label='Ground (10 m)', visible=True, frame_id=topics.ENU_FRAME,
            size=1000.0, divisions=100.0)})
    return fl.ThreeDeePanel(title='Scene: map (ENU), following base_link', config=config)


def _diagnostics() -> fl.SplitContainer:
    """The plant's status in detail; every node's in a summary, the plant's pinned."""
    detail = fl.DiagnosticsDetailPanel(
        title=f'Diagnostics: {DIAGNOSTICS_NODE}', config=fl.DiagnosticsDetailConfig(
            topic_to_render=topics.DIAGNOSTICS_TOPIC,
            selected_hardware_id=DIAGNOSTICS_HARDWARE_ID, selected_name=DIAGNOSTICS_NODE))
    summary = fl.DiagnosticsSummaryPanel(
        title='Diagnostics: every node', config=fl.DiagnosticsSummaryConfig(
            topic_to_render=topics.DIAGNOSTICS_TOPIC, sort_by_level=True,
            pinned_ids=[f'|{DIAGNOSTICS_HARDWARE_ID}|{DIAGNOSTICS_NODE}|']))
    return _split('row', detail, summary)


def layout(kind: str, sensing: str, control_limits_rad: Limits) -> dict:
    """The layout (Foxglove's layout JSON, as a dict) for kind 'live' or 'bag' and sensing
    'ideal' or 'estimated'. control_limits_rad: (u_min, u_max) [rad; deviations from hover
    trim, CONTROL_NAMES order], the plant vehicle's travel."""
    if kind not in KINDS:
        raise ValueError(f'layout kind must be one of {KINDS}, got {kind!r}')
    if sensing not in SENSING_MODES:
        raise ValueError(f'sensing must be one of {SENSING_MODES}, got {sensing!r}')
    view = _View(kind)
    estimated = sensing == 'estimated'
    limits_deg = tuple(tuple(round(math.degrees(v), 3) for v in side)
                       for side in control_limits_rad)
    tabs = [fl.TabItem(title='Tracking', content=_tracking(
                view, topics.TRUTH_TOPIC if estimated else topics.STATE_TOPIC)),
            fl.TabItem(title='Controls', content=_controls(view, limits_deg))]
    if estimated:
        tabs.append(fl.TabItem(title='Estimate', content=_estimate(view)))
    content = fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction='column', items=[
            fl.SplitItem(proportion=3, content=_scene()),
            fl.SplitItem(proportion=2, content=_diagnostics())])),
        fl.SplitItem(proportion=3, content=fl.TabContainer(tabs=tabs))])
    return json.loads(fl.Layout(content=content).to_json())


def write_layouts(out_dir, control_limits_rad: Limits | None = None) -> list[Path]:
    """Write every layout (each kind and sensing mode, layout_file names) into out_dir;
    control_limits_rad as layout() takes it, by default heli.yaml's vehicle's. Returns the
    files written."""
    limits = default_control_limits_rad() if control_limits_rad is None else control_limits_rad
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for sensing in SENSING_MODES:
        for kind in KINDS:
            path = out / layout_file(kind, sensing)
            path.write_text(json.dumps(layout(kind, sensing, limits), indent=2) + '\n')
            written.append(path)
    return written

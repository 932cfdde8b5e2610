"""The Foxglove layouts in config/foxglove (heli_bringup.layouts), checked on what the graph
actually publishes: one short flight per sensing mode, recorded and read back from the bag.

- The committed files are what the generator writes (they cannot drift from the code).
- Every message path names a recorded topic and walks, field by field and function by
  function, to a finite number on every recorded message of it.
- Every label of a series reading joint i of a JointState names joint i of that topic as
  the bag has it (the old check built the messages in code and missed swapped labels;
  a second test swaps two labels and sees the check fail).
- The diagnostics panels select a status the nodes publish.
- Every panel sits in the layout tree with its title where Foxglove reads it.
- The 3D scene names the scene topics and frames of heli_ros.topics, and, once the graph
  records them, they are in the bag with those frames.
"""
import math
import operator
import re
from pathlib import Path

import numpy as np
import pytest

from heli_common.config import config_dir
from heli_common.schema import SENSING_MODES

pytest.importorskip('rclpy')
from domains import fresh_domain  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from heli_bringup import layouts  # noqa: E402
from heli_bringup.graph import run_graph  # noqa: E402
from heli_ros import convert, topics  # noqa: E402

#: the committed layouts: the checkout's, whichever configuration directory is in use
COMMITTED = Path(__file__).resolve().parents[2] / 'config' / 'foxglove'
REGENERATE = '.venv/bin/heli layout --out config/foxglove'
#: the panel types these tests know how to check (a new one must be taught to them)
PANEL_TYPES = {'Plot', 'StateTransitions', 'ThreeDee', 'DiagnosticsDetail', 'DiagnosticsSummary'}
SERIES_PANELS = ('Plot', 'StateTransitions')
#: (parent, child) transforms each scene topic carries; the markers' frame
SCENE_FRAMES = {topics.TF_TOPIC: {(topics.ENU_FRAME, topics.FLU_FRAME)},
                topics.TF_STATIC_TOPIC: {(topics.ENU_FRAME, topics.WORLD_FRAME),
                                         (topics.FLU_FRAME, topics.BODY_FRAME)}}
LIMITS_RAD = layouts.default_control_limits_rad()
MARKER_ADD = 0  # visualization_msgs/msg/Marker action ADD


@pytest.fixture(scope='module', params=SENSING_MODES)
def recorded(request, tmp_path_factory):
    """(sensing, {topic: decoded messages}) of a 2 s flight through the graph, from its bag."""
    sensing = request.param
    bag = tmp_path_factory.mktemp(f'layout_{sensing}') / 'bag'
    run_graph('hover_reposition', duration_s=2.0, bag_dir=bag, sensing=sensing,
              vehicle=str(config_dir() / 'vehicles' / 'bo105_rotor.yaml'),
              domain_id=fresh_domain())
    msgs = {}
    with open(bag / 'bag_0.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages():
            msgs.setdefault(channel.topic, []).append(decoded)
    return sensing, msgs


def _layouts(sensing):
    """The layout of each kind for a sensing mode, for heli.yaml's vehicle."""
    return {kind: layouts.layout(kind, sensing, LIMITS_RAD) for kind in layouts.KINDS}


def _panels(node):
    """Every panel of a layout's content tree, depth first."""
    kind = node['type']
    if kind == 'panel':
        yield node
    elif kind == 'split':
        for item in node['items']:
            yield from _panels(item['content'])
    elif kind == 'tabs':
        for tab in node['tabs']:
            yield from _panels(tab['content'])
    elif kind == 'stack':
        for item in node['panels']:
            yield from _panels(item['panel'])
    else:
        raise AssertionError(f'unknown content type {kind!r}')


def _tabs(lay) -> dict:
    """{tab title: content} of the layout's tab container."""
    (tabs,) = [item['content']['tabs'] for item in lay['content']['items']
               if item['content']['type'] == 'tabs']
    return {t['title']: t['content'] for t in tabs}


def _series(node):
    """(panel title, series) of every Plot and State Transitions series under a node."""
    for p in _panels(node):
        if p['panelType'] in SERIES_PANELS:
            for s in p['config']['paths']:
                yield p['title'], s


def _expressions(node):
    """(panel title, FoxQL expression) of every series' y and x values under a node."""
    for title, s in _series(node):
        yield title, s['value']
        if 'xValuePath' in s:
            yield title, s['xValuePath']


# -- FoxQL, as much of it as the layouts use ---------------------------------------------
#: one step: a function (.@fn, .@fn(number)) or a field with an optional index (.f, .f[i])
_TOKEN = re.compile(r'\.(?:@(?P<fn>\w+)(?:\((?P<arg>[^)]*)\))?'
                    r'|(?P<field>\w+)(?:\[(?P<index>\d+)\])?)')


def _rpy(q) -> dict:
    """FoxQL's .@rpy: the ZYX (3-2-1) angles [rad] of an x, y, z, w quaternion."""
    return {'roll': math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x ** 2 + q.y ** 2)),
            'pitch': math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x)))),
            'yaw': math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))}


FUNCTIONS = {'negative': operator.neg, 'degrees': math.degrees, 'rpy': _rpy,
             'norm': lambda v: math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2)}
OPERAND_FUNCTIONS = {'add': operator.add, 'mul': operator.mul}


def _resolve(msg, path: str):
    """Walk a FoxQL path after its topic ('.a.b[0].c.@fn', '.@mul(0)') on a message."""
    value, pos = msg, 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        assert m, f'cannot parse {path[pos:]!r} of {path!r}'
        pos = m.end()
        if m['field']:
            try:
                value = (value[m['field']] if isinstance(value, dict)
                         else getattr(value, m['field']))
                if m['index'] is not None:
                    value = value[int(m['index'])]
            except (AttributeError, IndexError, KeyError) as exc:
                raise AssertionError(f'{path!r}: {m[0]!r} does not resolve ({exc!r})') from None
        elif m['arg'] is None:
            assert m['fn'] in FUNCTIONS, f'unknown function @{m["fn"]} in {path!r}'
            value = FUNCTIONS[m['fn']](value)
        else:
            assert m['fn'] in OPERAND_FUNCTIONS, f'unknown function @{m["fn"]}() in {path!r}'
            value = OPERAND_FUNCTIONS[m['fn']](value, float(m['arg']))
    return value


def _number(msgs, expr: str) -> list[float]:
    """An expression's values on every recorded message of its topic."""
    topic, dot, rest = expr.partition('.')
    assert topic in msgs, f'{expr}: {topic} is not in the bag ({sorted(msgs)})'
    values = [_resolve(m, dot + rest) for m in msgs[topic]]
    for v in values:
        assert isinstance(v, (int, float)) and math.isfinite(v), f'{expr} gives {v!r}'
    return values


# -- the files -----------------------------------------------------------------------------
def test_the_committed_layouts_are_what_the_generator_writes(tmp_path):
    """What ``heli layout`` writes (the command line, as a user regenerates them)."""
    from heli_bringup.cli import main
    assert main(['layout', '--out', str(tmp_path)]) == 0
    written = sorted(tmp_path.glob('*.json'))
    hint = f'regenerate them from the repository root: {REGENERATE}'
    assert sorted(p.name for p in COMMITTED.glob('*.json')) == sorted(p.name for p in written), \
        f'config/foxglove holds other layouts than the generator writes; {hint}'
    for p in written:
        assert (COMMITTED / p.name).read_text() == p.read_text(), \
            f'config/foxglove/{p.name} is not what heli_bringup.layouts writes; {hint}'


def test_every_panel_sits_in_the_tree_with_its_title_where_foxglove_reads_it():
    """The SDK's format nests each panel's config in the tree (no configById to disagree
    with a layout tree): each panel is of a type these tests check, with its title on the
    panel (where Foxglove reads it), not in its config, and no two alike."""
    for sensing in SENSING_MODES:
        for kind, lay in _layouts(sensing).items():
            assert lay['version'] == 1 and 'configById' not in lay
            panels = list(_panels(lay['content']))
            for p in panels:
                assert p['panelType'] in PANEL_TYPES, p['panelType']
                assert p.get('title') and 'title' not in p['config'], p
            titles = [p['title'] for p in panels]
            assert len(set(titles)) == len(titles), (kind, sensing, titles)
            assert list(_tabs(lay)) == (['Tracking', 'Controls']
                                        + ['Estimate'] * (sensing == 'estimated'))


def test_the_tracking_plots_read_the_aircraft_not_the_estimate():
    """With estimated sensing /heli/state is what the controllers believe: the tracking
    tab compares the command with the truth; with ideal sensing there is no truth topic."""
    for sensing in SENSING_MODES:
        actual, other = ((topics.TRUTH_TOPIC, topics.STATE_TOPIC) if sensing == 'estimated'
                         else (topics.STATE_TOPIC, topics.TRUTH_TOPIC))
        for lay in _layouts(sensing).values():
            read = {e.partition('.')[0] for _, e in _expressions(_tabs(lay)['Tracking'])}
            assert actual in read and other not in read, (sensing, read)


def test_the_scene_names_the_scene_topics_and_frames():
    for sensing in SENSING_MODES:
        for lay in _layouts(sensing).values():
            (scene,) = [p for p in _panels(lay['content']) if p['panelType'] == 'ThreeDee']
            cfg = scene['config']
            assert cfg['fixedFrame'] == cfg['enuFrameId'] == topics.ENU_FRAME
            assert cfg['followTf'] == topics.FLU_FRAME
            assert set(cfg['topics']) == {topics.SCENE_TOPIC}
            assert cfg['topics'][topics.SCENE_TOPIC]['visible'] and cfg['scene']['transforms'][
                'visible']
            frames = {topics.ENU_FRAME, topics.FLU_FRAME, topics.WORLD_FRAME, topics.BODY_FRAME}
            assert set(cfg['transforms']) == {f'frame:{f}' for f in frames}
            assert cfg['layers']['grid']['frameId'] == topics.ENU_FRAME


def test_viewer_roll_pitch_yaw_of_the_state_quaternion_are_the_3_2_1_angles():
    """Foxglove's .@rpy (the ZYX formula, as _rpy implements it) on our state message gives
    back the 3-2-1 Euler angles of the body (FRD) relative to NED, so the attitude panels
    need no conversion."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = np.zeros(12)
        x[6:9] = rng.uniform(-1.5, 1.5), rng.uniform(-1.4, 1.4), rng.uniform(-3.1, 3.1)
        rpy = _rpy(convert.state_to_msg(0, x).pose.pose.orientation)
        assert np.allclose([rpy[a] for a in ('roll', 'pitch', 'yaw')], x[6:9], atol=1e-12)


# -- on the recorded flight ----------------------------------------------------------------
def test_every_message_path_resolves_on_the_recorded_messages(recorded):
    sensing, msgs = recorded
    exprs = {e for lay in _layouts(sensing).values() for _, e in _expressions(lay['content'])}
    for expr in sorted(exprs):
        _number(msgs, expr)
    read = {e.partition('.')[0] for e in exprs}
    assert read == {topics.STATE_TOPIC, topics.PATH_TOPIC, topics.ATTITUDE_CMD_TOPIC,
                    topics.CONTROLS_TOPIC, topics.ACTUATORS_TOPIC} | (
        {topics.TRUTH_TOPIC} if sensing == 'estimated' else set())


_JOINT_SERIES = re.compile(r'(?P<topic>/[\w/]+)\.(?:position|velocity|effort)\[(?P<i>\d+)\]')


def _label_mismatches(lay, msgs) -> tuple[list, set]:
    """(series whose label does not start with the name of the joint its path reads, on
    the wire; the (topic, joint index) pairs checked)."""
    bad, checked = [], set()
    for title, s in _series(lay['content']):
        m = _JOINT_SERIES.match(s['value'])
        if m is None:
            continue
        topic, i = m['topic'], int(m['i'])
        names = {tuple(x.name)[i] for x in msgs[topic]}
        assert len(names) == 1, f'{topic}: joint {i} is named {names} on different messages'
        joint = names.pop().replace('_', ' ')
        if s['label'] != joint and not s['label'].startswith(joint + ' '):
            bad.append((title, s['value'], s['label'], joint))
        checked.add((topic, i))
    return bad, checked


def test_every_joint_label_names_the_joint_its_path_reads_on_the_wire(recorded):
    sensing, msgs = recorded
    controls = range(len(topics.CONTROLS_NAMES))
    for lay in _layouts(sensing).values():
        bad, checked = _label_mismatches(lay, msgs)
        assert not bad, bad
        assert checked == ({(topics.ATTITUDE_CMD_TOPIC, topics.ATTITUDE_CMD_NAMES.index(a))
                            for a in ('roll', 'pitch', 'yaw')}
                           | {(topics.CONTROLS_TOPIC, i) for i in controls}
                           | {(topics.ACTUATORS_TOPIC, i) for i in controls})


def test_the_label_check_catches_swapped_labels(recorded):
    """The defect of the hand-written layout: collective and pedal labels swapped."""
    sensing, msgs = recorded
    lay = layouts.layout('bag', sensing, LIMITS_RAD)
    by_path = {s['value']: s for _, s in _series(lay['content'])}
    a, b = (by_path[f'{topics.ACTUATORS_TOPIC}.position[{topics.CONTROLS_NAMES.index(j)}]'
                    '.@degrees'] for j in ('collective', 'pedal'))
    a['label'], b['label'] = b['label'], a['label']
    bad, _ = _label_mismatches(lay, msgs)
    assert sorted(joint for *_, joint in bad) == ['collective', 'pedal']


def test_the_controls_show_the_vehicles_travel(recorded):
    """The constant series of each control are its travel limits [deg] (heli.yaml's
    vehicle by default; a layout for other limits shows those)."""
    sensing, msgs = recorded
    controls = range(len(topics.CONTROLS_NAMES))
    other = (tuple(-0.1 - 0.01 * i for i in controls), tuple(0.2 + 0.01 * i for i in controls))
    for limits in (LIMITS_RAD, other):
        values = {}
        for _, s in _series(layouts.layout('bag', sensing, limits)['content']):
            m = re.fullmatch(rf'{topics.ACTUATORS_TOPIC}\.position\[(\d)\]\.@mul\(0\)\..*',
                             s['value'])
            if m:
                values.setdefault(int(m[1]), set()).update(_number(msgs, s['value']))
        for i in controls:
            assert sorted(values[i]) == pytest.approx(
                [math.degrees(limits[0][i]), math.degrees(limits[1][i])], abs=1e-3)


def test_the_diagnostics_panels_select_a_recorded_status(recorded):
    sensing, msgs = recorded
    statuses = {(st.hardware_id, st.name) for arr in msgs[topics.DIAGNOSTICS_TOPIC]
                for st in arr.status}
    for lay in _layouts(sensing).values():
        panels = [p for p in _panels(lay['content']) if p['panelType'].startswith('Diagnostics')]
        assert {p['panelType'] for p in panels} == {'DiagnosticsDetail', 'DiagnosticsSummary'}
        for p in panels:
            cfg = p['config']
            assert cfg['topicToRender'] == topics.DIAGNOSTICS_TOPIC
            if p['panelType'] == 'DiagnosticsDetail':
                selected = [(cfg['selectedHardwareId'], cfg['selectedName'])]
            else:
                selected = [tuple(i.strip('|').split('|')) for i in cfg['pinnedIds']]
            assert selected and set(selected) <= statuses, (selected, statuses)


@pytest.mark.parametrize('topic', sorted(SCENE_FRAMES) + [topics.SCENE_TOPIC])
def test_the_scene_topics_are_recorded_in_the_scenes_frames(recorded, topic):
    _, msgs = recorded
    assert msgs.get(topic), f'{topic} is not in the bag'
    if topic == topics.SCENE_TOPIC:
        frames = {mk.header.frame_id for m in msgs[topic] for mk in m.markers
                  if mk.action == MARKER_ADD}
        assert frames == {topics.ENU_FRAME}
    else:
        pairs = {(tf.header.frame_id, tf.child_frame_id) for m in msgs[topic]
                 for tf in m.transforms}
        assert SCENE_FRAMES[topic] <= pairs, pairs

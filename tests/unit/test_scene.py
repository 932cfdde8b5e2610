"""The 3D scene in ROS's conventions: the one conversion NED/FRD -> ENU/FLU (REP 103)
against hand-worked poses and in angles, the transform tree consistent with the messages'
own frames, the scene's shapes and tracks, and the message definitions and type hashes
(the installed ones reproduced, the one held here against an independent implementation)."""
import dataclasses
import glob
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from heli_common.rotations import (
    R_ENU_NED,
    R_FRD_FLU,
    enu_flu_pose,
    quaternion_from_matrix,
    wrap_pi,
)
from heli_common.rotations import matrix_from_quaternion as matrix
from heli_common.scenario import load_scenario, scenario_path
from heli_view.scene import HELICOPTER, STATIC_TRANSFORMS, Scene, gates_of

pytest.importorskip('rclpy')
from heli_ros.convert import quaternion_from_euler  # noqa: E402

S = math.sin
C = math.cos


def ros_rpy(q) -> tuple[float, float, float]:
    """ZYX roll, pitch, yaw of a quaternion (tf2's getRPY, Foxglove's .@rpy)."""
    x, y, z, w = q
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


@pytest.mark.parametrize('euler_deg, q', [
    # nose north, level: FLU x (north) is ENU y: +90 deg about up
    ((0, 0, 0), (0, 0, S(math.pi / 4), C(math.pi / 4))),
    # nose east, level: the frames coincide
    ((0, 0, 90), (0, 0, 0, 1)),
    # nose east, pitched up 10 deg: FRD pitch up is FLU's negative rotation about y (left)
    ((0, 10, 90), (0, -S(math.radians(5)), 0, C(math.radians(5)))),
    # nose east, right wing down 30 deg: a positive rotation about x (forward) in both
    ((30, 0, 90), (S(math.radians(15)), 0, 0, C(math.radians(15)))),
    # nose south: -90 deg about up
    ((0, 0, 180), (0, 0, -S(math.pi / 4), C(math.pi / 4))),
])
def test_enu_flu_pose_of_hand_worked_attitudes(euler_deg, q):
    p, got = enu_flu_pose([1.0, 2.0, 3.0], *np.radians(euler_deg))
    np.testing.assert_allclose(p, [2.0, 1.0, -3.0])  # north 1, east 2, 3 m below
    np.testing.assert_allclose(got, q, atol=1e-12)


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_ros_angles_are_roll_minus_pitch_and_ninety_minus_heading(phi, theta, psi):
    _, q = enu_flu_pose(np.zeros(3), phi, theta, psi)
    roll, pitch, yaw = ros_rpy(q)
    assert abs(wrap_pi(roll - phi)) < 1e-9
    assert pitch == pytest.approx(-theta, abs=1e-9)
    assert abs(wrap_pi(yaw - (math.pi / 2 - psi))) < 1e-9


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_the_tree_puts_the_messages_pose_where_the_ros_pose_is(phi, theta, psi):
    """map -> map_ned (static), then the Odometry's pose (FRD in NED), then base_link_frd
    -> base_link (the static base_link -> base_link_frd inverted): the same rotation as
    map -> base_link, so a viewer draws the NED messages and the ENU transforms together."""
    (map_ned, base_frd) = STATIC_TRANSFORMS
    assert (map_ned.parent, map_ned.child, base_frd.parent, base_frd.child) == (
        'map', 'map_ned', 'base_link', 'base_link_frd')
    _, q = enu_flu_pose(np.zeros(3), phi, theta, psi)
    o = quaternion_from_euler(phi, theta, psi)  # the Odometry's orientation, as published
    chain = matrix(map_ned.rotation) @ matrix((o.x, o.y, o.z, o.w)) @ \
        matrix(base_frd.rotation).T
    np.testing.assert_allclose(chain, matrix(q), atol=1e-12)
    np.testing.assert_allclose(matrix(map_ned.rotation), R_ENU_NED, atol=1e-15)
    np.testing.assert_allclose(matrix(base_frd.rotation), R_FRD_FLU, atol=1e-15)


def test_quaternion_from_matrix_round_trips_through_every_branch():
    rng = np.random.default_rng(7)
    qs = list(rng.normal(size=(500, 4)))
    qs += [np.array(v, dtype=float) for v in
           ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1), (1, 1, 0, 0), (0, 1, 1, 1e-9))]
    for q in qs:
        q = q / np.linalg.norm(q)
        q = q if q[3] >= 0 else -q
        got = quaternion_from_matrix(matrix(q))
        assert got[3] >= 0
        # q and -q are the same rotation (w = 0 leaves the sign open)
        assert min(np.abs(got - q).max(), np.abs(got + q).max()) < 1e-12


def test_the_helicopter_turns_and_moves_with_the_body():
    scene = Scene()
    with pytest.raises(RuntimeError, match='no state yet'):
        scene.transform()
    tr = scene.add_state(0, [100.0, 50.0, -30.0], 0.0, math.radians(10), math.radians(90))
    np.testing.assert_allclose(tr.translation, [50.0, 100.0, 30.0])
    heli = [s for s in scene.shapes() if s.ns == 'helicopter']
    assert len(heli) == len(HELICOPTER)
    rotor = heli[3]  # the main rotor's disc, 1.35 m above the cg in the body
    # nose east, pitched up 10 deg: the disc leans back (west) and sits higher
    np.testing.assert_allclose(rotor.position - tr.translation,
                               1.35 * np.array([-S(math.radians(10)), 0.0, C(math.radians(10))]),
                               atol=1e-12)
    boom = heli[1]  # the tail boom behind the cg: west of it, nose east
    assert boom.position[0] < tr.translation[0] - 3.0
    np.testing.assert_allclose(boom.orientation, tr.rotation, atol=1e-12)


def test_tracks_are_in_enu_and_bounded_and_evenly_coarser():
    scene = Scene(track_period_s=0.1, max_points=100)
    for k in range(1001):  # 100 s at 10 Hz: halved past 100 points, half as often on
        scene.add_state(k * 100_000_000, [k * 1.0, 0.0, -10.0], 0.0, 0.0, 0.0)
        scene.add_path(k * 100_000_000, np.array([[k * 1.0, 2.0, -10.0], [k + 1.0, 2.0, -10.0]]))
    shapes = {s.ns: s for s in scene.shapes()}
    flown = shapes['flown'].points
    assert 50 <= len(flown) <= 100
    np.testing.assert_allclose(flown[0], [0.0, 0.0, 10.0])  # the whole flight, coarser ...
    gaps = np.diff(flown[:, 1])
    assert gaps.max() <= 2 * gaps.min()  # ... evenly: the start no coarser than the end
    assert np.all(flown[:, 1] >= 0) and np.all(np.diff(flown[:, 1]) > 0)  # north is y
    np.testing.assert_allclose(shapes['commanded'].points[:, 0], 2.0)  # east is x
    np.testing.assert_allclose(shapes['horizon'].points,
                               [[2.0, 1000.0, 10.0], [2.0, 1001.0, 10.0]])
    # closer than the period: not kept
    n = len(scene.flown.points)
    scene.add_state(100_000_000_050, [2000.0, 0.0, 0.0], 0.0, 0.0, 0.0)
    assert len(scene.flown.points) == n
    with pytest.raises(ValueError, match='track_period_s'):
        Scene(track_period_s=0.0)


def test_the_slaloms_gates_are_its_four_turn_points_on_the_ground():
    slalom = load_scenario(scenario_path('slalom'))
    g = gates_of(slalom)
    np.testing.assert_allclose(g[:, 1], [15.24, -15.24, 15.24, -15.24])
    np.testing.assert_allclose(g[:, 0], [152.4, 304.8, 457.2, 609.6])
    assert len(gates_of(load_scenario(scenario_path('hover')))) == 0
    # the same course flown east: the same four gates, turned
    c, s_ = 0.0, 1.0
    east = dataclasses.replace(slalom, waypoints_N=tuple(
        (c * n - s_ * e, s_ * n + c * e, d) for n, e, d in slalom.waypoints_N))
    np.testing.assert_allclose(gates_of(east)[:, 0], [-15.24, 15.24, -15.24, 15.24], atol=1e-9)
    assert len(gates_of(None)) == 0
    pylons = [s for s in Scene(slalom).shapes() if s.ns == 'gates']
    assert len(pylons) == 4
    for s in pylons:  # from the ground (0 m) to 5 m above the 30 m path
        assert s.position[2] - s.scale[2] / 2 == pytest.approx(0.0)
        assert s.position[2] + s.scale[2] / 2 == pytest.approx(35.0)


def test_the_type_hash_algorithm_reproduces_every_installed_hash():
    from heli_ros.interfaces import rihs01
    files = glob.glob(str(Path(sys.prefix) / 'share' / '*' / 'msg' / '*.json'))
    assert len(files) > 100
    for f in files:
        data = json.loads(Path(f).read_text())
        assert rihs01(data['type_description_msg']) == data['type_hashes'][0]['hash_string'], f


def test_the_held_tf_message_matches_an_independent_implementation():
    """tf2_msgs/msg/TFMessage is not on PyPI: its definition and hash are held and computed
    here; rosbags' typestore (its own copy of Jazzy's types, its own hash code) agrees."""
    from rosbags.typesys import Stores, get_typestore

    from heli_ros.interfaces import message_definition, type_hash
    store = get_typestore(Stores.ROS2_JAZZY)
    assert type_hash('tf2_msgs/msg/TFMessage') == store.hash_rihs01('tf2_msgs/msg/TFMessage')
    assert type_hash('visualization_msgs/msg/MarkerArray') == store.hash_rihs01(
        'visualization_msgs/msg/MarkerArray')
    text = message_definition('tf2_msgs/msg/TFMessage')
    assert text.startswith('geometry_msgs/TransformStamped[] transforms\n' + '=' * 80)
    for dep in ('geometry_msgs/TransformStamped', 'std_msgs/Header', 'builtin_interfaces/Time',
                'geometry_msgs/Transform', 'geometry_msgs/Vector3', 'geometry_msgs/Quaternion'):
        assert f'\nMSG: {dep}\n' in text

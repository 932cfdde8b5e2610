"""The 3D scene of a flight in ROS's conventions (REP 103/105), as plain data.

Frames: ``map`` (ENU, the world of every ROS viewer) with ``map_ned`` (the NED frame the
graph's messages use) fixed under it, and ``base_link`` (FLU, the body) moving in ``map``
with ``base_link_frd`` (the FRD body of the messages) fixed under it. So a viewer shows the
recorded Odometry (in map_ned / base_link_frd) where the transforms put the aircraft, and
the one conversion NED/FRD -> ENU/FLU is :func:`heli_common.rotations.enu_flu_pose`.

The scene's shapes are all in ``map`` with explicit poses (none frame-locked to the body),
so a viewer that has the markers but no transforms (RViz on the ROS graph, where /tf
cannot be published from PyPI: heli_ros.interfaces) still draws them in place:

- ``helicopter``: a simple model sized like the BO-105 (main rotor 9.84 m diameter,
  fuselage about 8.8 m long with the boom; recalled figures, for the picture only),
- ``commanded``: the commanded position (the first point of each /heli/path) so far,
- ``horizon``: the commanded path ahead (the current /heli/path),
- ``flown``: the aircraft's track so far (the true state),
- ``gates``: the ADS-33E gates of a scenario that has them (the slalom's turn points:
  its waypoints off the centreline, as pylons from the ground to 5 m above the path).

Tracks keep a point every ``track_period_s`` of the flight's time; past ``max_points`` every
other point is dropped and the period doubled (the whole flight kept, evenly coarser), so
a long real-time flight stays bounded.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from heli_common.rotations import (
    R_ENU_NED,
    R_FRD_FLU,
    enu_flu_pose,
    ned_to_enu,
    quaternion_from_matrix,
)
from heli_common.scenario import Scenario

ENU, FLU, NED, FRD = 'map', 'base_link', 'map_ned', 'base_link_frd'
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Transform:
    """The pose of ``child`` in ``parent``: translation [m; parent axes], rotation (x, y, z,
    w) taking child components to parent components."""

    parent: str
    child: str
    translation: np.ndarray
    rotation: np.ndarray


#: map -> map_ned and base_link -> base_link_frd (fixed; /tf_static)
STATIC_TRANSFORMS = (Transform(ENU, NED, np.zeros(3), quaternion_from_matrix(R_ENU_NED)),
                     Transform(FLU, FRD, np.zeros(3), quaternion_from_matrix(R_FRD_FLU)))


@dataclass(frozen=True)
class Shape:
    """One marker in ``map``: ``kind`` 'sphere', 'cube', 'cylinder' (pose, scale [m]) or
    'line_strip' (points (k, 3) [m; ENU], scale[0] the line width [m]); color (r, g, b, a)
    in 0..1; ``ns`` and ``id`` name it (a viewer replaces a shape with the same pair)."""

    ns: str
    id: int
    kind: str
    position: np.ndarray
    orientation: np.ndarray
    scale: tuple[float, float, float]
    color: tuple[float, float, float, float]
    points: np.ndarray | None = None


#: The helicopter's parts in the body (FLU) [m]: (kind, centre, scale, rotation of the
#: part in the body, colour). A cylinder's axis is its z axis.
_QX90 = np.array([np.sin(np.pi / 4), 0.0, 0.0, np.cos(np.pi / 4)])  # z axis onto -y
HELICOPTER = (
    ('sphere', (0.4, 0.0, 0.0), (4.2, 1.6, 1.9), IDENTITY, (0.95, 0.75, 0.1, 1.0)),
    ('cube', (-3.6, 0.0, 0.35), (4.6, 0.35, 0.4), IDENTITY, (0.95, 0.75, 0.1, 1.0)),
    ('cube', (-5.9, 0.0, 0.9), (0.7, 0.1, 1.3), IDENTITY, (0.95, 0.75, 0.1, 1.0)),
    ('cylinder', (0.0, 0.0, 1.35), (9.84, 9.84, 0.06), IDENTITY, (0.3, 0.3, 0.3, 0.45)),
    ('cylinder', (-5.9, 0.25, 0.95), (1.9, 1.9, 0.05), _QX90, (0.3, 0.3, 0.3, 0.6)),
)
COLORS = {'commanded': (0.2, 0.45, 1.0, 1.0), 'horizon': (0.3, 0.9, 1.0, 1.0),
          'flown': (1.0, 0.35, 0.1, 1.0), 'gates': (0.1, 0.8, 0.2, 1.0)}
#: line width [m] of the tracks and the horizon
LINE_WIDTH_M = 0.4


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of (x, y, z, w) quaternions (b's rotation first)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def _rotate(q: np.ndarray, v) -> np.ndarray:
    """v rotated by the unit quaternion q (x, y, z, w)."""
    u, w = q[:3], q[3]
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def gates_of(scenario: Scenario | None) -> np.ndarray:
    """The gates of a scenario [m; NED] (k, 3), k = 0 when it has none: the slalom's
    waypoints more than 1 m off its centreline, the line from its first to its last
    waypoint (ADS-33E 3.11.9: the turn points, 15.24 m either side), whatever its heading."""
    if scenario is None or scenario.mte != 'slalom':
        return np.zeros((0, 3))
    w = np.asarray(scenario.waypoints_N, dtype=float)
    axis = w[-1, :2] - w[0, :2]
    axis = axis / np.linalg.norm(axis)
    rel = w[:, :2] - w[0, :2]
    off = np.abs(rel[:, 0] * axis[1] - rel[:, 1] * axis[0])
    return w[off > 1.0]


class _Track:
    """Points [m; ENU] kept at least ``period_ns`` apart in time, at most ``max_points``
    (then every other one dropped)."""

    def __init__(self, period_ns: int, max_points: int):
        self.period_ns, self.max_points = period_ns, max_points
        self.points: list[np.ndarray] = []
        self.t_last = None

    def add(self, t_ns: int, p_E: np.ndarray) -> None:
        if self.t_last is not None and t_ns - self.t_last < self.period_ns:
            return
        self.t_last = t_ns
        self.points.append(p_E)
        if len(self.points) > self.max_points:  # every other point, and half as often on:
            self.points = self.points[::2]       # the whole flight, evenly coarser
            self.period_ns *= 2

    def array(self) -> np.ndarray:
        return np.array(self.points) if self.points else np.zeros((0, 3))


class Scene:
    """What a flight looks like so far: feed it the true states and the commanded paths as
    they come; ``transform()`` and ``shapes()`` give the scene now.

    scenario: for its gates (None: none); ground_alt_m [m, up]: where the gates stand;
    track_period_s [s], max_points: the tracks' resolution and bound."""

    def __init__(self, scenario: Scenario | None = None, track_period_s: float = 0.1,
                 max_points: int = 5000):
        if not track_period_s > 0 or max_points < 2:
            raise ValueError(f'track_period_s must be > 0 and max_points >= 2, got '
                             f'{track_period_s!r}, {max_points!r}')
        period_ns = round(track_period_s * 1e9)
        self.flown = _Track(period_ns, max_points)
        self.commanded = _Track(period_ns, max_points)
        self.horizon = np.zeros((0, 3))
        self.pose: tuple[np.ndarray, np.ndarray] | None = None
        self.t_ns = None
        ground = 0.0 if scenario is None else scenario.ground_alt_m
        self.gates = [(ned_to_enu(g), ground) for g in gates_of(scenario)]

    def add_state(self, t_ns: int, p_N, phi: float, theta: float, psi: float) -> Transform:
        """A true state at t_ns [ns]: position [m; NED], 3-2-1 Euler angles [rad]. Returns
        the transform map -> base_link it puts the aircraft at."""
        self.pose = enu_flu_pose(p_N, phi, theta, psi)
        self.t_ns = t_ns
        self.flown.add(t_ns, self.pose[0])
        return self.transform()

    def add_path(self, t_ns: int, p_N: np.ndarray) -> None:
        """A commanded path at t_ns [ns]: its points [m; NED] (k, 3), the first one now."""
        p_E = np.asarray(p_N, dtype=float) @ R_ENU_NED.T
        self.commanded.add(t_ns, p_E[0])
        self.horizon = p_E

    def transform(self) -> Transform:
        """map -> base_link now (the last state's pose)."""
        if self.pose is None:
            raise RuntimeError('the scene has no state yet')
        return Transform(ENU, FLU, *self.pose)

    def helicopter(self) -> list[Shape]:
        """The helicopter's parts now (none before a state)."""
        if self.pose is None:
            return []
        p, q = self.pose
        return [Shape('helicopter', k, kind, p + _rotate(q, centre), _quat_mul(q, rot), scale,
                      color) for k, (kind, centre, scale, rot, color) in enumerate(HELICOPTER)]

    def shapes(self) -> list[Shape]:
        """Every shape of the scene now (the helicopter once there is a state)."""
        out = self.helicopter()
        for ns, pts in (('commanded', self.commanded.array()), ('horizon', self.horizon),
                        ('flown', self.flown.array())):
            if len(pts) >= 2:
                out.append(Shape(ns, 0, 'line_strip', np.zeros(3), IDENTITY,
                                 (LINE_WIDTH_M, 0.0, 0.0), COLORS[ns], pts))
        for k, (g, ground) in enumerate(self.gates):
            height = g[2] - ground + 5.0
            out.append(Shape('gates', k, 'cylinder', np.array([g[0], g[1], ground + height / 2]),
                             IDENTITY, (1.0, 1.0, height), COLORS['gates']))
        return out

"""Figures shared by the evaluation and the run report (matplotlib, no display)."""
from __future__ import annotations

import numpy as np

from heli_common.state import CONTROL_NAMES, VEL, D, E, N, euler
from heli_common.units import KT_TO_MPS


def pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def tracking_figure(t, x, att_cmd, p_c, v_c, waypoints=None):
    """The paper's Fig. 3 panels: ground track, altitude, airspeed (commanded and actual),
    pitch, roll, yaw against the slow loop's commanded attitude.

    t (n,) [s]; x (n, >= 12) states (heli_common.state); att_cmd (n, 3) [rad]; p_c (n, 3)
    [m; NED]; v_c (n, 3) [m/s; NED]; waypoints (k, 3) [m; NED] or None."""
    plt = pyplot()
    fig, ax = plt.subplots(3, 2, figsize=(11, 10))
    a = ax[0, 0]
    a.plot(p_c[:, 1], p_c[:, 0], label='commanded')
    a.plot(x[:, E], x[:, N], '--', label='actual')
    if waypoints is not None:
        a.plot(waypoints[:, 1], waypoints[:, 0], 'k^', label='waypoints')
    a.set_xlabel('east [m]'), a.set_ylabel('north [m]'), a.set_title('a) ground track'), a.legend()
    ax[0, 1].plot(t, -p_c[:, 2], t, -x[:, D], '--')
    ax[0, 1].set_title('b) altitude [m]')
    ax[1, 0].plot(t, np.linalg.norm(v_c, axis=1) / KT_TO_MPS, t,
                  np.linalg.norm(x[:, VEL], axis=1) / KT_TO_MPS, '--')
    ax[1, 0].set_title('c) airspeed [kt]')
    for a, i, title in ((ax[1, 1], 1, 'd) pitch [deg]'), (ax[2, 0], 0, 'e) roll [deg]'),
                        (ax[2, 1], 2, 'f) yaw [deg]')):
        a.plot(t, np.degrees(np.unwrap(att_cmd[:, i])), label='slow-loop command')
        a.plot(t, np.degrees(np.unwrap(euler(x)[:, i])), '--', label='actual')
        a.set_title(title)
    ax[2, 1].legend()
    for a in ax.flat:
        a.grid(True)
    for a in ax[1:, :].flat:
        a.set_xlabel('time [s]')
    fig.tight_layout()
    return fig


def controls_figure(t, u_act, u_min=None, u_max=None):
    """Actuator positions [deg, deviations from hover trim] with their travel limits."""
    plt = pyplot()
    fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    for i, a in enumerate(ax):
        a.plot(t, np.degrees(u_act[:, i]))
        if u_min is not None:
            a.axhline(np.degrees(u_min[i]), color='r', ls=':')
            a.axhline(np.degrees(u_max[i]), color='r', ls=':')
        a.set_ylabel(f'{CONTROL_NAMES[i]}\n[deg]', fontsize=8)
        a.grid(True)
    ax[-1].set_xlabel('time [s]')
    ax[0].set_title('actuator positions (dotted: travel limits)')
    fig.tight_layout()
    return fig


def estimate_figure(t, err, sigma):
    """The navigation estimate against the truth: the errors (truth minus estimate) of
    position [m; NED], velocity [m/s; NED] and attitude [deg; roll, pitch, yaw] with the
    filter's own 3-sigma bounds. t (n,) [s]; err (n, 9) [m, m/s, rad]; sigma (n, 9) the
    filter's 1-sigma [m, m/s, rad] (NaN where there was no estimate)."""
    plt = pyplot()
    fig, ax = plt.subplots(3, 3, figsize=(12, 8), sharex=True)
    names = ('north [m]', 'east [m]', 'down [m]', 'v north [m/s]', 'v east [m/s]',
             'v down [m/s]', 'roll [deg]', 'pitch [deg]', 'yaw [deg]')
    for i, a in enumerate(ax.flat):
        k = np.degrees(1.0) if i >= 6 else 1.0
        a.fill_between(t, -3 * k * sigma[:, i], 3 * k * sigma[:, i], color='0.85',
                       label='+/- 3 sigma (filter)')
        a.plot(t, k * err[:, i], lw=0.8, label='truth - estimate')
        a.set_title(names[i], fontsize=9)
        a.grid(True)
    ax[0, 0].legend(fontsize=7)
    for a in ax[-1]:
        a.set_xlabel('time [s]')
    fig.suptitle('navigation estimate against the truth')
    fig.tight_layout()
    return fig


def _draw_shape(ax, s) -> None:
    """One scene shape (heli_view.scene.Shape, in ENU) on 3D axes: line strips as lines,
    spheres as ellipsoid surfaces, cubes as boxes, cylinders as discs (their top face)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from heli_common.rotations import matrix_from_quaternion
    if s.kind == 'line_strip':
        p = np.asarray(s.points)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=s.color[:3], lw=1.4, label=s.ns)
        return
    R, c, half = matrix_from_quaternion(s.orientation), np.asarray(s.position), \
        np.asarray(s.scale) / 2
    if s.kind == 'sphere':
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 16), np.linspace(0, np.pi, 9))
        unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
        pts = (unit * half) @ R.T + c
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color=s.color[:3],
                        alpha=s.color[3], linewidth=0, shade=True)
        return
    if s.kind == 'cube':
        corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
        faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4],
                 [1, 3, 7, 5]]
        pts = (corners * half) @ R.T + c
        polys = [pts[f] for f in faces]
    else:  # cylinder: a disc of its diameter at its top
        a = np.linspace(0, 2 * np.pi, 40)
        ring = np.stack([np.cos(a) * half[0], np.sin(a) * half[1], np.full_like(a, half[2])], 1)
        polys = [ring @ R.T + c]
    ax.add_collection3d(Poly3DCollection(polys, facecolor=s.color[:3], alpha=s.color[3],
                                         edgecolor=(0.2, 0.2, 0.2, 0.4), linewidths=0.3))


#: half the side of the close-up's cube [m]
CLOSE_UP_HALF_M = 9.0


def close_up_box(shapes: list) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) [m; ENU] of the close-up: a cube around the helicopter's parts."""
    centre = np.mean([s.position for s in shapes if s.ns == 'helicopter'], axis=0)
    return centre - CLOSE_UP_HALF_M, centre + CLOSE_UP_HALF_M


def scene_figure(overview: list, close_up: list, title: str = ''):
    """The 3D scene as a viewer shows it (ENU: east, north, up [m]): on the left the whole
    course (the tracks, the gates, the helicopter where it ended), on the right a close-up
    of the helicopter at one instant with the tracks around it. overview, close_up: lists
    of heli_view.scene.Shape (the close-up's lines already cut to close_up_box); a gate is
    drawn as its pylon (a line)."""
    plt = pyplot()
    fig = plt.figure(figsize=(13, 6))
    for k, (shapes, sub) in enumerate(((overview, 'the course'), (close_up, 'close-up'))):
        ax = fig.add_subplot(1, 2, k + 1, projection='3d')
        pts = []
        for s in shapes:
            if s.ns == 'gates':  # a pylon from the ground up
                c, h = np.asarray(s.position), s.scale[2] / 2
                ax.plot([c[0]] * 2, [c[1]] * 2, [c[2] - h, c[2] + h], color=s.color[:3], lw=3)
                pts.append(c)
                continue
            _draw_shape(ax, s)
            pts += list(np.asarray(s.points)) if s.kind == 'line_strip' else [s.position]
        if k == 1:  # the close-up: a cube around the helicopter, true proportions
            lo, hi = close_up_box(shapes)
            ax.set_box_aspect((1, 1, 1))
        else:  # the course: its extent from the ground up, stretched to be seen
            p = np.array(pts)
            lo, hi = p.min(axis=0) - 5.0, p.max(axis=0) + 5.0
            lo[2] = 0.0
            ax.set_box_aspect((1.0, 2.5, 0.8))
            ax.view_init(elev=50, azim=-30)  # from above and behind the start
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_zlim(lo[2], hi[2])
        ax.set_xlabel('east [m]'), ax.set_ylabel('north [m]'), ax.set_zlabel('up [m]')
        ax.set_title(sub)
        if k == 0:
            handles, labels = ax.get_legend_handles_labels()
            ax.legend(handles, labels, loc='upper left')
    fig.suptitle(title)
    fig.tight_layout()
    return fig

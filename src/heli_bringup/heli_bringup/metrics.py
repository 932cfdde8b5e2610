"""Metrics of a simulated flight (the keys of ``heli sim``), after the settling time."""
from __future__ import annotations

import numpy as np

from heli_plant.state import MPS_TO_KT
from heli_traj.smoother import Path

METRIC_KEYS = ('pos_err_max_m', 'alt_err_max_m', 'airspeed_err_max_kt', 'roll_err_max_deg',
               'pitch_err_max_deg', 'yaw_err_max_deg', 'saturated_fraction', 'sim_time_s',
               'wall_time_s', 'real_time_factor')


def wrap_pi_array(a: np.ndarray) -> np.ndarray:
    """Angles [rad] wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def compute_metrics(t: np.ndarray, x: np.ndarray, att_cmd: np.ndarray, saturated: np.ndarray,
                    path: Path, settle_time_s: float, sim_time_s: float,
                    wall_time_s: float) -> dict[str, float]:
    """The metrics of a run.

    t (n,) [s]; x (n, 13) states; att_cmd (n, 3) the slow loop's commanded attitude
    held at t [rad]; saturated (n, 4) bool; path: the commanded path; settle_time_s [s].
    Position, altitude and airspeed errors are against the path at the same time;
    attitude errors against the slow loop's command (the paper's Fig. 3 measure).
    saturated_fraction counts plant steps with any control clipped, over the whole run.
    """
    keep = t >= settle_time_s
    if not np.any(keep):
        raise ValueError(f'no samples after the settling time {settle_time_s} s')
    tk, xk = t[keep], x[keep]
    p_c, v_c, _, _ = path.sample_many(tk)
    pos_err = np.linalg.norm(xk[:, 0:3] - p_c, axis=1)
    alt_err = np.abs(xk[:, 2] - p_c[:, 2])
    spd_err = np.abs(np.linalg.norm(xk[:, 3:6], axis=1) - np.linalg.norm(v_c, axis=1))
    att_err = np.abs(wrap_pi_array(xk[:, 6:9] - att_cmd[keep]))
    att_max = np.degrees(att_err.max(axis=0))
    return {
        'pos_err_max_m': float(pos_err.max()),
        'alt_err_max_m': float(alt_err.max()),
        'airspeed_err_max_kt': float(spd_err.max() * MPS_TO_KT),
        'roll_err_max_deg': float(att_max[0]),
        'pitch_err_max_deg': float(att_max[1]),
        'yaw_err_max_deg': float(att_max[2]),
        'saturated_fraction': float(np.mean(np.any(saturated, axis=1))),
        'sim_time_s': float(sim_time_s),
        'wall_time_s': float(wall_time_s),
        'real_time_factor': float(sim_time_s / wall_time_s) if wall_time_s > 0 else float('inf'),
    }

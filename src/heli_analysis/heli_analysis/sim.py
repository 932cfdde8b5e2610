"""Multirate batch simulator: trajectory, slow loop, fast loop and plant at their own
rates, each with sample-and-hold, on an exact integer-nanosecond schedule.

At each plant tick t (in this order, as the lockstep ROS graph runs them):

1. trajectory tick (if t is a multiple of its period): a horizon stamped t;
2. slow tick: the state at t and the latest horizon (stamped <= t);
3. fast tick: the state at t and the latest slow command (stamped <= t), carried
   forward with its attitude rates and accelerations (zero: sample-and-hold);
4. plant: actuators move toward the latest fast command, the wind (steady plus Dryden
   gusts) is drawn for the step, RK4 from t to t + dt. With ``air_data: measured`` the
   controllers' wind at t + dt is the wind of that step (what /heli/air_data carries);
   else the scenario's steady wind;
5. the ground: the flight ends after the step that touches it (the scenario's ground
   level; ``SimResult.ended`` 'ground_contact', ``t_final`` the time of contact).

With ``sensing: estimated`` the controllers read the navigation filter's estimate instead
of the true state: at each plant tick t, before the trajectory tick, the sensors sample
the true states at t - dt and t (heli_plant.sensors) and the navigator takes the
readings (heli_nav.navigator), as the plant and navigation nodes do; where its estimate
is not valid (an IMU fault) the loops hold: the slow loop its attitude command where it
had got to, with zero rates (heli_common.commands.held_command), the fast loop its
controls, as the controller nodes do. A state still finite whose IMU reading is not (it
overflowed) is a divergence too: NonFiniteStateError naming the largest state; so is a
valid estimate that is not finite (the filter diverged on readings it could not hold),
NonFiniteStateError naming the estimate's first such state.

With the incremental inversion (preset ``indi``: estimated sensing only) the loops also
take the navigator's filtered angular acceleration and specific force at t and the
actuator positions the plant held over the step before t through the same low-pass
(heli_common.indi.SyncFilter, fed at every plant step), as the controller nodes take them
from /heli/nav/accel and /heli/actuators.

Plain Python; the turbulence is seeded: the same settings give the same result bit
for bit.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from heli_common.commands import carried_command, held_command
from heli_common.indi import Measured, SyncFilter, sync_leads
from heli_common.state import CONTROL_SIZE
from heli_fast_ctrl.law import effectiveness_estimator, fast_tick
from heli_nav.navigator import Navigator
from heli_plant.atmosphere import Atmosphere
from heli_plant.model import NonFiniteStateError, SimulatedPlant, check_finite
from heli_plant.sensors import SensorSuite
from heli_slow_ctrl.law import slow_tick
from heli_traj.planner import planner_of
from heli_traj.smoother import make_horizon

from .settings import Settings


@dataclass(frozen=True)
class SimResult:
    """Time histories at the plant rate (n samples) and the run's wall time.

    t (n,) [s]; x (n, 13) state at t; u_cmd (n, 4) fast-loop command held over
    [t, t+dt) [rad]; u_act (n, 4) actuator positions over [t, t+dt) [rad];
    att_cmd (n, 3) the commanded attitude the fast loop tracks at t (the slow command
    carried forward to the last fast tick; held, in the paper's design) [rad]; collective_cmd (n,)
    [rad]; U (n, 3) slow pseudo-control [m/s^2; NED]; saturated (n, 4) travel or rate
    clip per control; infeasible (n,) inverse kinematics infeasible; x_final (13,) state
    at t_end; wall_time_s [s] of the loop; ended: 'ground_contact' when the flight ended
    at the ground (at t_final), else None; ground_clearance_m: the plant's cg height above
    its skids [m] (what the verdict's ground check needs). Estimated sensing: x_est (n, 12)
    the navigation estimate at t (the controllers read it where valid), nav_P (n, 9, 9) its
    position, velocity and attitude error covariance [m, m/s, rad; NED, NED, the filter's
    dtheta], nav_level (n,) the navigator's status (0 OK, 1 WARN, 2 ERROR), nav_counts the
    accepted and rejected samples per sensor; None with ideal sensing. commands: the
    outcomes of the scenario's time-tagged commands (heli_traj.planner.Outcome).
    """

    t: np.ndarray
    x: np.ndarray
    u_cmd: np.ndarray
    u_act: np.ndarray
    att_cmd: np.ndarray
    collective_cmd: np.ndarray
    U: np.ndarray
    saturated: np.ndarray
    infeasible: np.ndarray
    x_final: np.ndarray
    t_final: float
    wall_time_s: float
    ended: str | None = None
    ground_clearance_m: float = 0.0
    x_est: np.ndarray | None = None
    nav_P: np.ndarray | None = None
    nav_level: np.ndarray | None = None
    nav_counts: dict | None = None
    commands: tuple = ()


def simulate(settings: Settings, duration_s: float | None = None) -> SimResult:
    """Fly the scenario of ``settings`` for its duration (or ``duration_s``) [s]."""
    r = settings.rates
    path = planner_of(settings.scenario, settings.traj)  # the path and its commands
    dur = settings.scenario.duration_s if duration_s is None else duration_s
    n_steps = r.steps(dur)
    dt = r.plant_dt
    plant = SimulatedPlant(settings.scenario, settings.plant, settings.rotor, dt)
    x, u_act = plant.x, plant.u_act
    u_cmd = u_act
    mapping = settings.mapping
    sg, fg = settings.slow_gains, settings.fast_gains
    n_h, h_dt = settings.horizon_points, settings.horizon_step_s
    atmosphere = Atmosphere(settings.scenario.wind, dt)
    measured = settings.air_data == 'measured'
    steady = settings.scenario.wind.steady_N
    wind_est = steady  # what the controllers know of the air
    horizon = cmd = None
    cmd_t = 0.0  # the last slow tick [s]
    integral = (0.0, 0.0, 0.0)
    slow_dt = r.slow_ns * 1e-9
    ground = settings.scenario.ground_alt_m
    ended, t_final = None, n_steps * dt
    T, X, UC, UA, AC, CC, UU, TRAVEL, RATE, DEG = ([] for _ in range(10))
    estimated = settings.sensing == 'estimated'
    if estimated:
        sensors = SensorSuite(settings.sensors, r.plant_ns, settings.plant.g,
                              settings.scenario.faults, settings.sensor_seed)
        nav = Navigator(settings.sensors, r.plant_ns, settings.nav)
        XE, PN, NL = [], [], []
    incremental = sg.incremental or fg.incremental
    estimator = effectiveness_estimator(fg)
    sync = None
    if incremental:
        sync = SyncFilter(settings.nav.accel_filter_hz, dt, fg.cyclic_lag_s,
                          sync_leads(sg, fg))
        sync.feed(u_act)  # what /heli/actuators carries at 0: the trim
    indi_meas = None  # what the incremental laws read at this tick (heli_common.indi)
    x_prev = x
    plant_ns, traj_ns, slow_ns, fast_ns = r.plant_ns, r.traj_ns, r.slow_ns, r.fast_ns
    isfinite = math.isfinite
    wall0 = time.perf_counter()
    for k in range(n_steps):
        t_ns = k * plant_ns
        t = t_ns * 1e-9
        xc = x  # what the controllers read (None: no valid estimate, they hold)
        if estimated:
            readings = sensors.sample(t_ns, x_prev, x)
            imu = readings.imu
            # (a finite sum: every value finite; else each is looked at)
            if imu.valid and not isfinite(sum(imu.gyro) + sum(imu.accel)) and \
                    not all(map(isfinite, imu.gyro + imu.accel)):
                # a finite state whose IMU reading overflows: the flight has diverged
                i = int(np.argmax(np.abs(np.asarray(x[:12], dtype=float))))
                raise NonFiniteStateError(t, i, float(x[i]))
            out = nav.step(readings)
            xc = out.x.tolist() if out.valid else None  # (the laws run on floats)
            if xc is not None:  # a diverged filter (a plant beyond what its IMU holds)
                check_finite(t, xc, 'navigation estimate')
            if sync is not None:
                indi_meas = Measured(tuple(out.angular_accel.tolist()),
                                    tuple(out.specific_force.tolist()), sync.u_f)
            XE.append(out.x)
            PN.append(out.covariance[:9, :9])
            NL.append(nav.level)
        if t_ns % traj_ns == 0:
            path.tick(t)  # the scenario's commands due (heli_traj.planner)
            horizon = make_horizon(path, t, n_h, h_dt)
        if t_ns % slow_ns == 0:
            if xc is not None:
                cmd = slow_tick(t, xc, horizon, sg, mapping, wind_est, steady, integral,
                                slow_dt, indi_meas)
                integral = cmd.integral
            else:  # the safe behaviour: the command held where it had got to
                att, rate, acc = held_command(t - cmd_t, cmd.attitude, cmd.attitude_rate,
                                              cmd.attitude_accel)
                cmd = dataclasses.replace(cmd, attitude=tuple(att), attitude_rate=tuple(rate),
                                          attitude_accel=tuple(acc))
            cmd_t = t
        if t_ns % fast_ns == 0:
            if xc is not None:
                u_cmd = fast_tick(t, xc, cmd_t, cmd.attitude, cmd.collective, fg, mapping,
                                  cmd.attitude_rate, cmd.attitude_accel, wind_est, indi_meas,
                                  estimator)
            att_eff = carried_command(t - cmd_t, cmd.attitude, cmd.attitude_rate,
                                      cmd.attitude_accel)[0]
        T.append(t)
        X.append(x)
        UC.append(u_cmd)
        AC.append(att_eff)
        CC.append(cmd.collective)
        UU.append(cmd.U)
        DEG.append(cmd.infeasible)
        wind = atmosphere.step(x)
        act = plant.step(t, u_cmd, wind)
        x_prev, x = x, plant.x
        if measured:  # the air data at t + dt: the wind of the step just flown
            wind_est = wind
        u_act = act.u
        if sync is not None:
            sync.feed(u_act)
        UA.append(u_act)
        TRAVEL.append(act.travel)
        RATE.append(act.rate)
        if plant.on_ground(ground):
            ended, t_final = 'ground_contact', (k + 1) * dt
            break
    wall = time.perf_counter() - wall0
    nav_out = (np.array(XE), np.array(PN), np.array(NL, dtype=int),
               {s: dict(c) for s, c in nav.counts.items()}) if estimated else (None,) * 4
    return SimResult(np.array(T), np.array(X), np.array(UC).reshape(-1, CONTROL_SIZE),
                     np.array(UA).reshape(-1, CONTROL_SIZE), np.array(AC), np.array(CC),
                     np.array(UU), _saturated(TRAVEL, RATE),
                     np.array(DEG, dtype=bool), np.array(x), t_final, wall, ended,
                     plant.ground_clearance_m, *nav_out, commands=tuple(path.outcomes))


def _saturated(travel: list, rate: list) -> np.ndarray:
    """(n, 4) per step and control: clipped by the travel or by the rate limit."""
    return (np.array(travel, dtype=bool).reshape(-1, CONTROL_SIZE)
            | np.array(rate, dtype=bool).reshape(-1, CONTROL_SIZE))

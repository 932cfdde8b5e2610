"""The simulated plant: actuators, RK4 integration of the vehicle model, the start of a
scenario. The TMAN-like model itself (Eqs. 1-4, 26, 28) is :mod:`heli_common.tman`.

All functions take and return plain sequences of floats in the layout of
:mod:`heli_common.state`; numpy arrays are accepted.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from heli_common.config import ConfigError
from heli_common.scenario import Scenario
from heli_common.state import COL, CONTROL_NAMES, CONTROL_SIZE, DC_EFF, POS, STATE_NAMES, VEL, D
from heli_common.tman import derivatives, trim_level
from heli_common.vehicle import VehicleParams, load_vehicle, vehicle_model
from heli_traj.smoother import path_of

from . import rotor
from .rotor import RotorParams, load_rotor_vehicle


class NonFiniteStateError(RuntimeError):
    """The simulated state (or what: the navigation estimate of it) became NaN or
    infinite."""

    def __init__(self, t: float, index: int, value: float, what: str = 'state'):
        self.t, self.index, self.value = t, index, value
        super().__init__(f'{what} {STATE_NAMES[index]!r} (index {index}) became {value} '
                         f'at t = {t:.6f} s')


def rk4_step(t: float, x: Sequence[float], u: Sequence[float], dt: float,
             params: VehicleParams, wind: Sequence[float] = (0.0, 0.0, 0.0)) -> list[float]:
    """One fixed RK4 step of length dt [s] with the controls u and the wind [m/s; NED]
    held (zero-order hold)."""
    x = list(x)
    k1 = derivatives(t, x, u, params, wind)
    h = 0.5 * dt
    k2 = derivatives(t + h, [a + h * b for a, b in zip(x, k1)], u, params, wind)
    k3 = derivatives(t + h, [a + h * b for a, b in zip(x, k2)], u, params, wind)
    k4 = derivatives(t + dt, [a + dt * b for a, b in zip(x, k3)], u, params, wind)
    s = dt / 6.0
    out = [a + s * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
    if params.engine_tau_s <= 0.0:
        out[DC_EFF] = float(u[COL])  # quasi-static: the thrust sees the collective directly
    return out


def check_finite(t: float, x: Sequence[float], what: str = 'state') -> None:
    """Raise NonFiniteStateError naming the first non-finite state at time t [s] (a NaN or
    an infinity anywhere makes the plain sum non-finite; so does a state beyond 1e308);
    what: whose state it is (NonFiniteStateError's)."""
    if not math.isfinite(sum(x)):
        for i, v in enumerate(x):
            if not math.isfinite(v):
                raise NonFiniteStateError(t, i, v, what)
        raise NonFiniteStateError(t, int(np.argmax(np.abs(x))), math.inf, what)


@dataclass(frozen=True)
class ActuatorResult:
    """Actual control positions after one actuator update.

    u: positions [rad]; travel: which commands were clipped by the travel limits;
    rate: which moves were clipped by the rate limits (CONTROL_NAMES order).
    """

    u: tuple[float, ...]
    travel: tuple[bool, ...]
    rate: tuple[bool, ...]

    @property
    def saturated(self) -> bool:
        return any(self.travel) or any(self.rate)


def actuate(u_prev: Sequence[float], u_cmd: Sequence[float], dt: float,
            params: VehicleParams) -> ActuatorResult:
    """Move the actuators from u_prev toward u_cmd over dt [s]: travel clip, then rate clip.

    A non-finite command is an error (the plant never flies NaN).
    """
    u_out, travel, rate = [], [], []
    for i in range(CONTROL_SIZE):
        c = float(u_cmd[i])
        if not math.isfinite(c):
            raise ValueError(f'control command {CONTROL_NAMES[i]!r} is not finite: {c}')
        lo, hi = params.u_min[i], params.u_max[i]
        cc = lo if c < lo else hi if c > hi else c
        step = params.u_rate_max[i] * dt
        move = cc - u_prev[i]
        mc = -step if move < -step else step if move > step else move
        u_out.append(u_prev[i] + mc)
        travel.append(cc != c)
        rate.append(mc != move)
    return ActuatorResult(tuple(u_out), tuple(travel), tuple(rate))


def plant_step(t: float, x: Sequence[float], u_prev: Sequence[float], u_cmd: Sequence[float],
               dt: float, params: VehicleParams,
               wind: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[list[float], ActuatorResult]:
    """One plant sample: actuators move toward the held command, then RK4 over dt [s].

    t [s]; x: state at t (must be finite); u_prev: actuator positions before this step [rad];
    u_cmd: control command held over [t, t + dt) [rad]; wind: the air's velocity held over
    the step [m/s; NED]. Returns (state at t + dt, actuator result). Raises
    NonFiniteStateError if the new state is not finite.
    """
    check_finite(t, x)
    act = actuate(u_prev, u_cmd, dt, params)
    try:
        x_next = rk4_step(t, x, act.u, dt, params, wind)
    except (ValueError, OverflowError):  # math.cos(inf) and the like inside a stage
        raise NonFiniteStateError(t + dt, int(np.argmax(np.abs(np.asarray(x)))),
                                  math.inf) from None
    check_finite(t + dt, x_next)
    return x_next, act


def path_start(scenario: Scenario):
    """Where a scenario's flight starts: (s0, airspeed [m/s], heading [rad]), s0 the path's
    sample at t = 0; in the air the airspeed and heading of the path's initial velocity
    relative to the steady wind, in hover the path's heading."""
    s0 = path_of(scenario).sample(0.0)
    v_air = np.asarray(s0.v) - np.asarray(scenario.wind.steady_N)
    speed = float(np.linalg.norm(v_air))
    heading = math.atan2(v_air[1], v_air[0]) if np.linalg.norm(s0.v) > 0.0 else s0.psi
    return s0, speed, heading


def initial_state(scenario: Scenario, vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """(x0, u0) of a scenario for the TMAN-like model: trimmed level flight at the path's
    start (:func:`path_start`) [SI], displaced by the scenario's initial_offset_N [m; NED],
    with the trim controls [rad]."""
    s0, speed, heading = path_start(scenario)
    x0, u0 = trim_level(vehicle, speed, heading, s0.p)
    x0[VEL] = s0.v  # over the ground
    x0[POS] += np.asarray(scenario.initial_offset_N)
    return x0, u0


# -- the plant the simulator and the plant node carry ------------------------------------
def load_plant_vehicle(path: str | os.PathLike) -> tuple[VehicleParams, RotorParams | None]:
    """A vehicle file for the simulated plant: ``model: rotor`` (the higher-fidelity model
    of :mod:`heli_plant.rotor`, with its TMAN data beside it) gives (vehicle, rotor); a
    TMAN file gives (vehicle, None)."""
    if vehicle_model(path) == 'rotor':
        return load_rotor_vehicle(path)
    return load_vehicle(path), None


class SimulatedPlant:
    """The plant of one flight as the batch simulator and the plant node both carry it:
    the TMAN-like model (``rotor`` None: :func:`plant_step`, bit for bit as before) or the
    rotor model (its extended state, servo positions and rates, the control delay).

    ``x``: the state in the layout of :mod:`heli_common.state` (13) [SI; NED/FRD];
    ``u_act``: actuator positions [rad]. ``step(t, u_cmd, wind)`` flies one plant period
    dt [s] with the command held and returns the ActuatorResult.
    """

    def __init__(self, scenario: Scenario, vehicle: VehicleParams, rotor_params, dt: float):
        self.vehicle, self.rotor, self.dt = vehicle, rotor_params, dt
        if rotor_params is None:
            x0, u0 = initial_state(scenario, vehicle)
            self.x = x0.tolist()
            self.u_act = tuple(u0.tolist())
            self._check_start(scenario)
            return
        s0, speed, heading = path_start(scenario)
        wind = np.asarray(scenario.wind.steady_N, dtype=float)
        p0 = np.asarray(s0.p) + np.asarray(scenario.initial_offset_N)
        try:
            x_ext, u0 = rotor.trim(rotor_params, speed, heading, p0, wind)
        except RuntimeError as exc:
            raise ConfigError(f'scenario {scenario.name}: the rotor plant has no trim at its '
                              f'start ({speed:.1f} m/s): {exc}') from None
        for i, name in enumerate(CONTROL_NAMES):
            if not vehicle.u_min[i] <= u0[i] <= vehicle.u_max[i]:
                raise ConfigError(
                    f'scenario {scenario.name}: the rotor plant trims at {speed:.1f} m/s with '
                    f'{name} {math.degrees(u0[i]):+.1f} deg from the hover trim, outside its '
                    f'travel [{math.degrees(vehicle.u_min[i]):+.1f}, '
                    f'{math.degrees(vehicle.u_max[i]):+.1f}] deg: not a flight it can start')
        self.x_ext = x_ext.tolist()
        self.u_act = tuple(u0.tolist())
        self.servo_rate = (0.0,) * len(self.u_act)
        self.delay = rotor.Delay.from_seconds(rotor_params.delay_s, dt, self.u_act)
        self.x = rotor.state13(self.x_ext, self.u_act)
        self._check_start(scenario)

    def _check_start(self, scenario: Scenario) -> None:
        if self.on_ground(scenario.ground_alt_m):
            raise ConfigError(
                f'{scenario.source}: scenario.initial_offset_ned_m: the aircraft starts at '
                f'{-self.x[D]:.2f} m, touching the ground (ground_alt_m '
                f'{scenario.ground_alt_m:g} m, cg {self.ground_clearance_m:g} m above the '
                'skids)')

    @property
    def ground_clearance_m(self) -> float:
        """Height of the cg above the skids in level attitude [m] (the rotor model's skid
        height; 0 for the TMAN model: its cg touches)."""
        return 0.0 if self.rotor is None else self.rotor.skid_height_m

    def on_ground(self, ground_alt_m: float) -> bool:
        """True when the aircraft touches the ground at ground_alt_m [m, up]: the skids
        (ground_clearance_m below the cg along body z) at or below it."""
        if self.rotor is None:
            return bool(-self.x[D] <= ground_alt_m)
        return rotor.ground_contact(self.x_ext, ground_alt_m, self.rotor)

    def step(self, t: float, u_cmd, wind=(0.0, 0.0, 0.0)) -> ActuatorResult:
        """One plant period from t [s]: the command u_cmd [rad] held, the wind [m/s; NED]
        held; raises NonFiniteStateError if the state goes non-finite."""
        if self.rotor is None:
            self.x, act = plant_step(t, self.x, self.u_act, u_cmd, self.dt, self.vehicle, wind)
            self.u_act = act.u
            return act
        check_finite(t, self.x_ext)
        rotor.check_command(u_cmd)  # (a ValueError here, not the divergence below)
        try:
            x_ext, pos, rate, travel, limited = rotor.plant_step(
                t, self.x_ext, self.u_act, self.servo_rate, u_cmd, self.delay, self.dt,
                self.vehicle, self.rotor, wind)
        except (ValueError, OverflowError):
            raise NonFiniteStateError(t + self.dt, 0, math.inf) from None
        check_finite(t + self.dt, x_ext)
        self.x_ext, self.u_act, self.servo_rate = x_ext, pos, rate
        self.x = rotor.state13(self.x_ext, pos)
        return ActuatorResult(tuple(pos), tuple(travel), tuple(limited))

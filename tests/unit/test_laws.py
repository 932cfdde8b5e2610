"""Inversion round trips of the two laws, and the hover blend of the wind angles."""
import dataclasses
import math

import numpy as np
import pytest

from heli_common.rotations import L_BI, euler_accels
from heli_common.state import ATT, DC_EFF, PHI, POS, PSI, RATES, STATE_SIZE, THETA, VEL, VN
from heli_common.tman import derivatives, specific_force
from heli_fast_ctrl.law import (
    FastGains,
    body_accel_for,
    fast_control,
    invert_moments,
    pseudo_controls,
)
from heli_slow_ctrl.law import SlowGains, invert, slow_control, smoothstep, wind_angles

RNG = np.random.default_rng(20261214)
GAINS = SlowGains(2.0, 2.0, False, 1.0, 5.0)


def _random_state(rng, max_speed=110.0):
    x = np.zeros(STATE_SIZE)
    x[POS] = rng.uniform(-100, 100, 3)
    direction = rng.normal(size=3)
    x[VEL] = rng.uniform(0, max_speed) * direction / np.linalg.norm(direction)
    x[PHI] = rng.uniform(-0.8, 0.8)
    x[THETA] = rng.uniform(-0.8, 0.8)
    x[PSI] = rng.uniform(-math.pi, math.pi)
    x[RATES] = rng.uniform(-1.0, 1.0, 3)
    x[DC_EFF] = rng.uniform(-0.1, 0.1)
    return x


@pytest.mark.parametrize('seed', range(200))
def test_fast_law_round_trip(bo105, seed):
    """Cyclic and pedal from Eqs. 17 and 29, applied to the model (Eq. 28), give back the
    commanded Euler accelerations (Eq. 5) to 1e-9."""
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    U = rng.uniform(-3.0, 3.0, 3)
    pd, qd, rd = body_accel_for(x, *U)
    lat, lon, ped = invert_moments(x, pd, qd, rd, bo105)
    xdot = derivatives(0.0, x, (lat, lon, 0.0, ped), bo105)
    got = euler_accels(x[PHI], x[THETA], *x[RATES], *xdot[RATES])
    np.testing.assert_allclose(got, U, atol=1e-9)


@pytest.mark.parametrize('seed', range(50))
def test_fast_control_tracks_its_pseudo_controls(bo105, seed):
    rng = np.random.default_rng(1000 + seed)
    x = _random_state(rng)
    att_c = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0))
    gains = FastGains(8.0, 4.0)
    lat, lon, col, ped = fast_control(x, att_c, 0.123, gains, bo105)
    assert col == 0.123
    xdot = derivatives(0.0, x, (lat, lon, col, ped), bo105)
    got = euler_accels(x[PHI], x[THETA], *x[RATES], *xdot[RATES])
    np.testing.assert_allclose(got, pseudo_controls(x, att_c, gains), atol=1e-9)


def test_fast_yaw_error_is_wrapped(bo105):
    x = np.zeros(STATE_SIZE)
    x[PSI] = math.radians(179.0)
    u4, u5, u6 = pseudo_controls(x, (0.0, 0.0, math.radians(-179.0)), FastGains(8.0, 4.0))
    # the short way round: the error is -2 deg, so the commanded yaw acceleration is positive
    assert u6 == pytest.approx(8.0 * math.radians(2.0))


@pytest.mark.parametrize('seed', range(300))
def test_slow_law_round_trip(bo105, seed):
    """L_IB(commanded attitude) F/m(state, commanded collective) = (U1, U2, U3 - g) to 1e-9
    whenever the request is feasible (Eq. 13)."""
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    U = rng.uniform(-6.0, 6.0, 3)
    v_c = x[VEL] + rng.normal(0.0, 2.0, 3)
    psi_w, theta_w = wind_angles(v_c, rng.uniform(-3, 3), GAINS)
    att, col, infeasible = invert(U, x, psi_w, theta_w, bo105)
    if infeasible:
        pytest.skip('request not feasible for this draw')
    quasi = dataclasses.replace(bo105, engine_tau_s=0.0)
    vb = L_BI(*x[ATT]) @ x[VEL]
    V = float(np.linalg.norm(x[VEL]))
    f = np.array(specific_force(quasi, *vb, col, V, quasi.derivatives_at(V)))
    np.testing.assert_allclose(L_BI(*att).T @ f, [U[0], U[1], U[2] - bo105.g], atol=1e-9)
    # zero sideslip about the wind axes: the commanded body y axis is normal to the wind x axis
    wind_x = np.array([math.cos(theta_w) * math.cos(psi_w), math.cos(theta_w) * math.sin(psi_w),
                       -math.sin(theta_w)])
    assert abs(L_BI(*att)[1] @ wind_x) < 1e-9


def test_slow_law_round_trip_is_mostly_feasible(bo105):
    """Guard against the round trip above skipping its way to green."""
    feasible = 0
    for seed in range(300):
        rng = np.random.default_rng(seed)
        x = _random_state(rng)
        U = rng.uniform(-6.0, 6.0, 3)
        v_c = x[VEL] + rng.normal(0.0, 2.0, 3)
        psi_w, theta_w = wind_angles(v_c, rng.uniform(-3, 3), GAINS)
        feasible += not invert(U, x, psi_w, theta_w, bo105)[2]
    assert feasible >= 200  # measured: 236 of 300 (the rest ask for less force than the drag)


def test_slow_law_infeasible_request_is_flagged(bo105):
    """Free fall commanded at 200 kt: drag cannot be balanced, Eq. 15 has no real root."""
    x = np.zeros(STATE_SIZE)
    x[VN] = 102.9
    cmd = slow_control(x, x[POS], x[VEL], (0, 0, 0), 0.0,
                       SlowGains(2.0, 2.0, False, 1.0, 5.0), bo105)
    assert not cmd.infeasible
    U = (0.0, 0.0, bo105.g)
    att, col, infeasible = invert(U, x, 0.0, 0.0, bo105)
    assert infeasible and all(math.isfinite(a) for a in att) and math.isfinite(col)


def test_hover_command_is_finite_at_zero_speed(bo105):
    x = np.zeros(STATE_SIZE)
    for v_c in [(0.0, 0.0, 0.0), (0.0, 0.0, -5.0), (0.0, 0.0, 5.0), (1e-12, 0.0, 0.0)]:
        cmd = slow_control(x, (1.0, -2.0, 0.5), v_c, (0, 0, 0), 0.7, GAINS, bo105)
        assert all(math.isfinite(a) for a in cmd.attitude) and math.isfinite(cmd.collective)
    level = slow_control(x, x[POS], (0, 0, 0), (0, 0, 0), 0.7, GAINS, bo105)
    assert level.attitude == pytest.approx((0.0, 0.0, 0.7), abs=1e-12)
    assert level.collective == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize('track_deg', [0.0, 90.0, -135.0])
def test_no_jump_in_commanded_attitude_across_the_blend(bo105, track_deg):
    """Sweep the commanded speed from 0 through the blend band: the commanded attitude moves
    continuously (no step larger than the sweep's resolution allows), and the blend really
    turns the wind axes from the commanded heading to the track."""
    x = np.zeros(STATE_SIZE)
    x[VEL] = (0.3, -0.2, 0.1)
    x[ATT] = (0.05, -0.02, 0.4)
    psi_c = 0.4
    track = math.radians(track_deg)
    speeds = np.linspace(0.0, 8.0, 8001)
    atts = []
    for V in speeds:
        v_c = (V * math.cos(track), V * math.sin(track), 0.0)
        cmd = slow_control(x, (2.0, 1.0, -0.5), v_c, (0, 0, 0), psi_c, GAINS, bo105)
        atts.append(cmd.attitude)
    atts = np.unwrap(np.array(atts), axis=0)
    steps = np.abs(np.diff(atts, axis=0)).max()
    assert np.all(np.isfinite(atts))
    assert steps < 2e-3
    psi_w_end, _ = wind_angles((8.0 * math.cos(track), 8.0 * math.sin(track), 0.0), psi_c, GAINS)
    assert math.isclose(math.cos(psi_w_end - track), 1.0, abs_tol=1e-12)


def test_smoothstep_is_c1():
    s = np.linspace(-0.5, 1.5, 20001)
    h = np.array([smoothstep(v) for v in s])
    assert h[0] == 0.0 and h[-1] == 1.0
    assert np.abs(np.diff(h)).max() < 2e-4
    assert np.abs(np.diff(np.diff(h))).max() < 1e-7  # slope continuous: second difference O(ds^2)


def test_vertical_climb_uses_commanded_heading(bo105):
    x = np.zeros(STATE_SIZE)
    psi_w, theta_w = wind_angles((0.0, 0.0, -5.0), 1.2, GAINS)
    assert (psi_w, theta_w) == (1.2, 0.0)
    cmd = slow_control(x, (0.0, 0.0, -1.0), (0.0, 0.0, -5.0), (0, 0, 0), 1.2, GAINS, bo105)
    assert cmd.attitude[2] == pytest.approx(1.2) and abs(cmd.attitude[0]) < 1e-12


@pytest.mark.parametrize('seed', range(20))
def test_per_axis_gains_act_on_their_own_axis(seed):
    """With per-axis gains each Euler acceleration uses its axis's pair; equal pairs give
    the shared law exactly."""
    rng = np.random.default_rng(4000 + seed)
    x = _random_state(rng)
    att_c = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0))
    rate_c, acc_c = tuple(rng.normal(0, 0.2, 3)), tuple(rng.normal(0, 0.5, 3))
    shared = pseudo_controls(x, att_c, FastGains(20.0, 7.0), rate_c, acc_c)
    same = pseudo_controls(x, att_c, FastGains(1.0, 1.0, (20.0,) * 3, (7.0,) * 3), rate_c, acc_c)
    assert same == shared
    kp, kd = (30.0, 14.0, 23.0), (11.0, 6.0, 7.8)
    mixed = pseudo_controls(x, att_c, FastGains(20.0, 7.0, kp, kd), rate_c, acc_c)
    for i in range(3):
        alone = pseudo_controls(x, att_c, FastGains(kp[i], kd[i]), rate_c, acc_c)
        assert mixed[i] == alone[i]


def test_per_axis_gains_from_parameters():
    from heli_common.schema import load_node_parameters
    values = dict(load_node_parameters('heli_fast_ctrl', 'default'))
    values.update({'axes.enabled': True, 'axes.kp': (30.0, 14.0, 23.0),
                   'axes.kd': (11.0, 6.0, 7.8)})
    g = FastGains.from_parameters(values)
    assert g.kp_axes == (30.0, 14.0, 23.0) and g.kd_axes == (11.0, 6.0, 7.8)
    values['axes.enabled'] = False
    assert FastGains.from_parameters(values).kp_axes is None

"""Inversion round trips of the two laws, and the sideslip envelope of the wind angles."""
import dataclasses
import math

import numpy as np
import pytest

from heli_common.rotations import L_BI, euler_accels, wrap_pi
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
#: the sideslip envelope of config/heli.yaml: any sideslip below 18 m/s, none from 28 m/s
V_FREE, V_TRACK = 18.0, 28.0
GAINS = SlowGains(2.0, 2.0, False, V_FREE, V_TRACK)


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
    whenever the request is feasible (Eq. 13), at whatever sideslip the envelope gives."""
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    U = rng.uniform(-6.0, 6.0, 3)
    v_c = x[VEL] + rng.normal(0.0, 2.0, 3)
    psi_w, theta_w, beta, free = wind_angles(v_c, rng.uniform(-3, 3), GAINS)
    att, col, infeasible = invert(U, x, psi_w, theta_w, bo105, beta=beta, free=free)
    if infeasible:
        pytest.skip('request not feasible for this draw')
    _assert_round_trip(bo105, x, U, att, col)
    if free == 0.0:  # zero sideslip: the commanded body y axis is normal to the wind x axis
        assert beta == 0.0
        assert abs(L_BI(*att)[1] @ _reference_x(psi_w, theta_w)) < 1e-9


def _assert_round_trip(bo105, x, U, att, col):
    """L_IB(att) F/m(x, col) = (U1, U2, U3 - g) to 1e-9 (Eq. 13), the forces of the state's
    own body velocities (at sideslip: Yv v and Xu u of a sideward or rearward v_B)."""
    quasi = dataclasses.replace(bo105, engine_tau_s=0.0)
    vb = L_BI(*x[ATT]) @ x[VEL]
    V = float(np.linalg.norm(x[VEL]))
    f = np.array(specific_force(quasi, *vb, col, V, quasi.derivatives_at(V)))
    np.testing.assert_allclose(L_BI(*att).T @ f, [U[0], U[1], U[2] - bo105.g], atol=1e-9)


def _reference_x(psi, theta):
    return np.array([math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi),
                     -math.sin(theta)])


def _sideslip_state(rng, psi_c, beta, speed):
    """Flying at speed [m/s] along the track psi_c + beta [rad] (sideward at +/-90 deg,
    rearward at 180 deg: the body velocity's v, or -u, is the speed, and the mapping's
    forces are Yv v and Xu u there), nose near psi_c."""
    track = psi_c + beta
    x = np.zeros(STATE_SIZE)
    x[VEL] = (speed * math.cos(track), speed * math.sin(track), rng.uniform(-1.0, 1.0))
    x[ATT] = (rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), psi_c + rng.normal(0.0, 0.05))
    x[RATES] = rng.uniform(-0.3, 0.3, 3)
    return x


SIDESLIPS_DEG = [0.0, 30.0, -30.0, 90.0, -90.0, 135.0, -135.0, 180.0]


@pytest.mark.parametrize('beta_deg', SIDESLIPS_DEG)
@pytest.mark.parametrize('seed', range(12))
def test_slow_law_round_trip_at_sideslip(bo105, beta_deg, seed):
    """Below V_free, at any sideslip: the envelope gives the commanded heading as the
    reference heading, the round trip is exact, and the commanded heading is psi_c exactly
    (alpha = 0: the body x axis on the reference heading; the body y axis normal to it)."""
    rng = np.random.default_rng(7000 + seed)
    psi_c = rng.uniform(-math.pi, math.pi)
    x = _sideslip_state(rng, psi_c, math.radians(beta_deg), rng.uniform(2.0, V_FREE))
    U = rng.uniform(-4.0, 4.0, 3)
    psi_w, theta_w, beta, free = wind_angles(x[VEL] + rng.normal(0.0, 0.1, 3), psi_c, GAINS)
    assert free == 1.0 and math.cos(psi_w - beta - psi_c) == pytest.approx(1.0, abs=1e-12)
    att, col, infeasible = invert(U, x, psi_w, theta_w, bo105, beta=beta, free=free)
    assert not infeasible
    _assert_round_trip(bo105, x, U, att, col)
    assert wrap_pi(att[2] - psi_c) == pytest.approx(0.0, abs=1e-9)
    assert abs(L_BI(*att)[1] @ _reference_x(psi_c, att[1])) < 1e-9


@pytest.mark.parametrize('beta_deg', SIDESLIPS_DEG)
@pytest.mark.parametrize('free', [0.0, 0.3, 0.7])
def test_slow_law_round_trip_at_sideslip_with_any_reference_pitch(bo105, beta_deg, free):
    """The round trip stays exact for any reference axes: a sideslip with the flight-path
    angle's weight 1 - free (between V_free and V_track) or with a level reference
    (free = 0, theta_w = 0: the body y axis normal to the horizontal reference x axis,
    and the heading off it by atan(sin(theta) tan(phi)) exactly: roll times pitch)."""
    rng = np.random.default_rng(int(100 * free + beta_deg) + 9000)
    for _ in range(10):
        psi_c = rng.uniform(-math.pi, math.pi)
        beta = math.radians(beta_deg)
        x = _sideslip_state(rng, psi_c, beta, rng.uniform(2.0, V_TRACK))
        U = rng.uniform(-4.0, 4.0, 3)
        theta_w = 0.0 if free == 0.0 else rng.uniform(-0.3, 0.3)
        att, col, infeasible = invert(U, x, psi_c + beta, theta_w, bo105, beta=beta, free=free)
        assert not infeasible
        _assert_round_trip(bo105, x, U, att, col)
        if free == 0.0:
            phi, theta, psi = att
            assert abs(L_BI(*att)[1] @ _reference_x(psi_c, 0.0)) < 1e-9
            assert wrap_pi(psi - psi_c) == pytest.approx(
                math.atan(math.sin(theta) * math.tan(phi)), abs=1e-9)


def test_slow_law_round_trip_is_mostly_feasible(bo105):
    """Guard against the round trip above skipping its way to green."""
    feasible = 0
    for seed in range(300):
        rng = np.random.default_rng(seed)
        x = _random_state(rng)
        U = rng.uniform(-6.0, 6.0, 3)
        v_c = x[VEL] + rng.normal(0.0, 2.0, 3)
        psi_w, theta_w, beta, free = wind_angles(v_c, rng.uniform(-3, 3), GAINS)
        feasible += not invert(U, x, psi_w, theta_w, bo105, beta=beta, free=free)[2]
    assert feasible >= 200  # measured: 236 of 300 (the rest ask for less force than the drag)


def test_slow_law_infeasible_request_is_flagged(bo105):
    """Free fall commanded at 200 kt: drag cannot be balanced, Eq. 15 has no real root."""
    x = np.zeros(STATE_SIZE)
    x[VN] = 102.9
    cmd = slow_control(x, x[POS], x[VEL], (0, 0, 0), 0.0, GAINS, bo105)
    assert not cmd.infeasible
    U = (0.0, 0.0, bo105.g)
    att, col, infeasible = invert(U, x, 0.0, 0.0, bo105)
    assert infeasible and all(math.isfinite(a) for a in att) and math.isfinite(col)


def test_hover_command_is_finite_at_zero_speed(bo105):
    x = np.zeros(STATE_SIZE)
    for v_c in [(0.0, 0.0, 0.0), (0.0, 0.0, -5.0), (0.0, 0.0, 5.0), (1e-12, 0.0, 0.0)]:
        cmd = slow_control(x, (1.0, -2.0, 0.5), v_c, (0, 0, 0), 0.7, GAINS, bo105)
        assert all(math.isfinite(a) for a in cmd.attitude) and math.isfinite(cmd.collective)
        assert cmd.attitude[2] == pytest.approx(0.7, abs=1e-12)
    level = slow_control(x, x[POS], (0, 0, 0), (0, 0, 0), 0.7, GAINS, bo105)
    assert level.attitude == pytest.approx((0.0, 0.0, 0.7), abs=1e-12)
    assert level.collective == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize('track_deg', [0.0, 90.0, -135.0, 180.0 + math.degrees(0.4)])
def test_no_jump_in_commanded_attitude_across_the_sideslip_envelope(bo105, track_deg):
    """Sweep the commanded speed from 0 through the envelope (sideward at 90 deg, rearward
    at 180 deg off the commanded heading 0.4 rad), flying it: the commanded attitude moves
    continuously (no step larger than the sweep's resolution allows; the heading psi_c
    exactly up to V_free), and the envelope really turns the reference axes from the
    commanded heading to the track."""
    x = np.zeros(STATE_SIZE)
    x[ATT] = (0.05, -0.02, 0.4)
    psi_c = 0.4
    track = math.radians(track_deg)
    speeds = np.linspace(0.0, V_TRACK + 4.0, 16001)
    atts = []
    for V in speeds:
        v_c = (V * math.cos(track), V * math.sin(track), 0.0)
        x[VEL] = np.add(v_c, (0.3, -0.2, 0.1))  # flying it: the forces of that speed
        cmd = slow_control(x, (2.0, 1.0, -0.5), v_c, (0, 0, 0), psi_c, GAINS, bo105)
        atts.append(cmd.attitude)
    atts = np.unwrap(np.array(atts), axis=0)
    assert np.all(np.isfinite(atts))
    assert np.abs(np.diff(atts, axis=0)).max() < 2e-3
    free = speeds <= V_FREE
    np.testing.assert_allclose(np.cos(atts[free, 2] - psi_c), 1.0, atol=1e-12)
    v_end = (speeds[-1] * math.cos(track), speeds[-1] * math.sin(track), 0.0)
    psi_w, theta_w, beta, k_free = wind_angles(v_end, psi_c, GAINS)
    assert beta == 0.0 and theta_w == 0.0 and k_free == 0.0
    assert math.isclose(math.cos(psi_w - track), 1.0, abs_tol=1e-12)


@pytest.mark.parametrize('speed_mps', [0.0, 0.5, 5.0, 10.29, V_FREE])
def test_heading_is_held_whatever_the_track_below_the_free_speed(bo105, speed_mps):
    """Below V_free the commanded heading is psi_c for every track (sideward, rearward: no
    wrap jump flying backwards), and the commanded attitude is continuous as the track goes
    twice round."""
    x = np.zeros(STATE_SIZE)
    x[ATT] = (0.02, 0.03, -2.0)
    psi_c = -2.0
    tracks = np.linspace(-math.pi, 3.0 * math.pi, 4001)
    atts = []
    for chi in tracks:
        v_c = (speed_mps * math.cos(chi), speed_mps * math.sin(chi), -0.5)
        psi_w, theta_w, beta, free = wind_angles(v_c, psi_c, GAINS)
        assert free == 1.0 and math.cos(psi_w - beta - psi_c) == pytest.approx(1.0, abs=1e-12)
        x[VEL] = v_c
        cmd = slow_control(x, (1.0, 2.0, 0.0), v_c, (0, 0, 0), psi_c, GAINS, bo105)
        atts.append(cmd.attitude)
    atts = np.unwrap(np.array(atts), axis=0)
    assert np.abs(np.diff(atts, axis=0)).max() < 5e-3
    np.testing.assert_allclose(atts[:, 2], psi_c, atol=1e-9)


def test_sideslip_envelope_shrinks_from_free_to_track_speed():
    """The allowed |beta| (a heading asked opposite the track): all of it below V_free,
    smoothly (C1 in speed) less between, none from V_track, where the reference axes are
    the paper's wind axes exactly; a heading asked 170 deg off is held until the envelope
    is narrower, then follows its edge (continuous)."""
    speeds = np.linspace(0.0, 40.0, 4001)
    edge = np.array([wind_angles((V, 0.0, -1.0), math.pi, GAINS)[2] for V in speeds])
    assert np.all(edge[speeds <= V_FREE] == math.pi)
    assert np.all(edge[speeds >= V_TRACK] == 0.0)
    assert np.all(np.diff(edge) <= 0.0)
    assert np.abs(np.diff(edge, 2)).max() < 1e-4  # slope continuous: no kink
    off = np.array([wind_angles((V, 0.0, -1.0), math.radians(-170.0), GAINS)[2] for V in speeds])
    np.testing.assert_allclose(off, np.minimum(math.radians(170.0), edge), atol=1e-12)
    for V, vd in [(V_TRACK, -3.0), (40.0, 2.0), (100.0, 0.0)]:
        assert wind_angles((0.0, V, vd), 2.0, GAINS) == (math.pi / 2.0, math.atan2(-vd, V),
                                                         0.0, 0.0)


def test_rearward_between_free_and_track_speed_turns_to_one_side():
    """The one place the rule cannot be continuous (module docstring): a heading asked
    exactly opposite the track between V_free and V_track. Sweeping the track at 23 m/s
    through the commanded heading's opposite, the reference heading jumps there, from one
    edge of the envelope to the other, and nowhere else."""
    V, psi_c = 0.5 * (V_FREE + V_TRACK), 0.3
    tracks = psi_c + np.linspace(-math.pi + 1.0, math.pi + 1.0, 2001)
    axes = [wind_angles((V * math.cos(c), V * math.sin(c), 0.0), psi_c, GAINS) for c in tracks]
    ref = np.unwrap([psi_w - beta for psi_w, _, beta, _ in axes])
    step = np.abs(np.diff(ref))
    jump = int(np.argmax(step))
    assert math.cos(tracks[jump] - psi_c) == pytest.approx(-1.0, abs=1e-5)
    allowed = math.pi * (1.0 - smoothstep((V - V_FREE) / (V_TRACK - V_FREE)))
    assert step[jump] == pytest.approx(2.0 * allowed, abs=0.01)
    assert np.delete(step, jump).max() < 0.01


def test_smoothstep_is_c1():
    s = np.linspace(-0.5, 1.5, 20001)
    h = np.array([smoothstep(v) for v in s])
    assert h[0] == 0.0 and h[-1] == 1.0
    assert np.abs(np.diff(h)).max() < 2e-4
    assert np.abs(np.diff(np.diff(h))).max() < 1e-7  # slope continuous: second difference O(ds^2)


def test_vertical_climb_uses_commanded_heading(bo105):
    x = np.zeros(STATE_SIZE)
    psi_w, theta_w, beta, free = wind_angles((0.0, 0.0, -5.0), 1.2, GAINS)
    assert free == 1.0 and psi_w - beta == pytest.approx(1.2, abs=1e-12)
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


def test_the_vertical_feed_forward_follows_the_path_only_the_feedback_is_limited():
    """Issue 14: the path's vertical acceleration passes the priority rule (a 20 m climb
    in 4 s lagged 9.9 m when the whole vertical part was clipped at the feedback's 3
    m/s^2); the feedback's own vertical part is still bounded, and the sum at max_accel."""
    from heli_common.schema import load_node_parameters
    from heli_slow_ctrl.law import pseudo_control
    g = SlowGains.from_parameters(load_node_parameters('heli_slow_ctrl'))
    zero = (0.0, 0.0, 0.0)
    U, cut = pseudo_control(zero, zero, zero, zero, (0.0, 0.0, -6.0), g)
    assert U[2] == pytest.approx(-6.0) and not cut  # the path's own, above 3 m/s^2
    U, cut = pseudo_control(zero, zero, (0.0, 0.0, -50.0), zero, (0.0, 0.0, -6.0), g)
    assert U[2] == pytest.approx(-6.0 - g.max_vertical_fb) and cut  # the feedback bounded
    U, cut = pseudo_control(zero, zero, zero, zero, (0.0, 0.0, -30.0), g)
    assert U[2] == pytest.approx(-g.max_accel) and cut  # the sum at max_accel


def test_a_vertical_part_at_max_accel_leaves_no_horizontal_room():
    """The priority rule with the vertical part at max_accel: the horizontal ellipse has
    zero semi-axes; the horizontal part is then zero (cut where it was not), not 0/0."""
    import warnings

    from heli_common.schema import load_node_parameters
    from heli_slow_ctrl.law import _priority
    g = SlowGains.from_parameters(load_node_parameters('heli_slow_ctrl'))
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        *U, cut = _priority(0.0, 0.0, -g.max_accel, g.max_accel, g.max_accel, 0.3, g)
        assert U == [0.0, 0.0, -g.max_accel] and not cut
        *U, cut = _priority(1.0, 0.0, -g.max_accel, g.max_accel, g.max_accel, 0.3, g)
        assert U == [0.0, 0.0, -g.max_accel] and cut

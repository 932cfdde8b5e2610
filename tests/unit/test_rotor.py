"""The rotor plant (heli_plant.rotor): quasi-static control power against the TMAN
estimates, trim shape and numbers, the blade-element coefficients against quadrature,
flapping, servo, delay, quaternion attitude, trim residual, ground contact, strict loading.
"""
import copy
import dataclasses
import math

import numpy as np
import pytest
import yaml

from heli_common.config import ConfigError
from heli_common.rotations import L_BI, euler_rates
from heli_common.state import COL, LAT, LON, PED, PHI, PSI, STATE_SIZE, THETA
from heli_common.units import KT_TO_MPS
from heli_common.vehicle import DERIVATIVE_NAMES
from heli_plant import rotor as rt

KT = KT_TO_MPS
TRIM_SPEEDS_KT = (0, 20, 40, 60, 80, 100, 120, 140)


@pytest.fixture(scope='module')
def loaded(cdir):
    return rt.load_rotor_vehicle(cdir / 'vehicles' / 'bo105_rotor.yaml')


@pytest.fixture(scope='module')
def rp(loaded):
    return loaded[1]


@pytest.fixture(scope='module')
def veh(loaded):
    return loaded[0]


@pytest.fixture(scope='module')
def trim_table(rp):
    return {kt: rt.trim_report(rp, kt * KT) for kt in TRIM_SPEEDS_KT}


# ---------------------------------------------------------------- data and loading
def test_tman_part_is_bo105_yaml(cdir, loaded, bo105):
    """The rotor file carries an identical copy of bo105.yaml's TMAN vehicle, plus the trim
    schedule its mapping is expanded about and the cyclic cross-coupling (bo105.yaml has
    neither: the literal TMAN)."""
    assert bo105.trim is None and loaded[0].trim is not None
    assert bo105.coupling is None and loaded[0].coupling is not None
    assert dataclasses.replace(loaded[0], trim=None, coupling=None) == bo105


def test_derived_rotor_numbers(rp):
    """Solidity, flap inertia and stiffness from the file agree with Padfield's table
    (0.07, 231.7 kg m^2, 113 330 N m/rad) within the table's rounding."""
    assert rp.solidity == pytest.approx(0.070, abs=5e-4)
    assert rp.flap_inertia == pytest.approx(231.7, rel=0.005)
    assert rp.flap_stiffness == pytest.approx(113330.0, rel=0.005)
    assert rp.flap_tau_s == pytest.approx(16.0 / (5.087 * 44.4))


def _rotor_file(cdir, tmp_path, edit):
    data = yaml.safe_load((cdir / 'vehicles' / 'bo105_rotor.yaml').read_text())
    data = copy.deepcopy(data)
    edit(data['heli_plant']['ros__parameters']['vehicle'])
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _set(key, value):
    def edit(v):
        v['rotor'][key]['value'] = value
    return edit


def _drop(key):
    def edit(v):
        del v['rotor'][key]
    return edit


def _add_unknown(v):
    v['rotor']['lock_numbr'] = {'value': 5.0, 'source': 'typo'}


def _model(v):
    v['model'] = 'tman'


def _no_source(v):
    del v['rotor']['mass_kg']['source']


@pytest.mark.parametrize('edit, key', [
    (_set('lock_number', 0.0), 'heli_plant.vehicle.rotor.lock_number.value'),
    (_set('servo_natural_frequency_radps', 0.0),
     'heli_plant.vehicle.rotor.servo_natural_frequency_radps.value'),
    (_set('servo_natural_frequency_radps', -50.0),
     'heli_plant.vehicle.rotor.servo_natural_frequency_radps.value'),
    (_set('servo_damping', -0.7), 'heli_plant.vehicle.rotor.servo_damping.value'),
    (_set('transport_delay_s', -0.01), 'heli_plant.vehicle.rotor.transport_delay_s.value'),
    (_set('flat_plate_area_m2', 0.0), 'heli_plant.vehicle.rotor.flat_plate_area_m2.value'),
    (_set('profile_drag_d0', -0.01), 'heli_plant.vehicle.rotor.profile_drag_d0.value'),
    (_set('flap_frequency_ratio', 0.9), 'heli_plant.vehicle.rotor.flap_frequency_ratio.value'),
    (_set('blade_count', 4.0), 'heli_plant.vehicle.rotor.blade_count.value'),
    (_set('radius_m', 'big'), 'heli_plant.vehicle.rotor.radius_m.value'),
    (_set('ixz_kgm2', 3000.0), 'heli_plant.vehicle.rotor.ixz_kgm2'),
    (_drop('lock_number'), 'heli_plant.vehicle.rotor.lock_number'),
    (_drop('skid_height_m'), 'heli_plant.vehicle.rotor.skid_height_m'),
    (_add_unknown, 'heli_plant.vehicle.rotor.lock_numbr'),
    (_no_source, 'heli_plant.vehicle.rotor.mass_kg.source'),
    (_model, 'heli_plant.vehicle.model'),
], ids=lambda v: v.split('.', 2)[-1] if isinstance(v, str) else '')
def test_bad_parameters_name_the_file_and_the_key(cdir, tmp_path, edit, key):
    path = _rotor_file(cdir, tmp_path, edit)
    with pytest.raises(ConfigError) as exc:
        rt.load_rotor_vehicle(path)
    msg = str(exc.value)
    assert msg.startswith(f'{path}: {key}'), msg


def test_tman_errors_keep_their_dotted_key(cdir, tmp_path):
    def edit(v):
        del v['derivatives']['Zw']['unit']
    path = _rotor_file(cdir, tmp_path, edit)
    with pytest.raises(ConfigError, match=r'bad.yaml: heli_plant\.vehicle\.derivatives\.Zw\.unit'):
        rt.load_rotor_vehicle(path)


def test_params_pickle_and_replace(rp):
    import pickle
    back = pickle.loads(pickle.dumps(rp))
    assert back == rp and back.hot == rp.hot
    other = dataclasses.replace(rp, lock=6.0)
    assert other.flap_tau_s == pytest.approx(16.0 / (6.0 * rp.omega))
    assert other.hot != rp.hot


# ---------------------------------------------------------------- signs
def test_control_signs_follow_the_state_layout(rp):
    """Positive lateral -> roll right, longitudinal -> nose up, collective -> climb,
    pedal -> nose right (heli_common.state), with the rotor states at their new
    quasi-static values (residualised response)."""
    x, u = rt.trim(rp, 0.0)
    _, b = rt.linearize(rp, x, u)
    assert b[3, LAT] > 0 and b[4, LON] > 0 and b[2, COL] < 0 and b[5, PED] > 0


def test_thrust_is_up_and_torque_yaws_nose_right(rp):
    x, u = rt.trim(rp, 0.0)
    o = rt.outputs(x, u, rp)
    assert o['thrust_N'] > 0 and o['torque_Nm'] > 0 and o['tail_thrust_N'] > 0
    # the tail rotor balances the torque: thrust times arm close to the torque
    assert o['tail_thrust_N'] * rp.tr_arm_m == pytest.approx(o['torque_Nm'], rel=0.02)


def test_wind_enters_through_the_air_relative_velocity(rp):
    """Same air-relative state, different wind: same accelerations and rotor rates; only
    the position rate (ground velocity) differs."""
    x, u = rt.trim(rp, 50 * KT, 0.4)
    wind = (7.0, -3.0, 1.5)
    xw = x.copy()
    xw[rt.VN:rt.VD + 1] += wind
    a = np.array(rt.derivatives(0.0, x, u, rp))
    b = np.array(rt.derivatives(0.0, xw, u, rp, wind))
    np.testing.assert_allclose(b[3:], a[3:], atol=1e-12)
    np.testing.assert_allclose(b[:3] - a[:3], wind, atol=1e-12)


# ---------------------------------------------------------------- blade element
def test_coefficients_against_quadrature(rp):
    """C_T, coning and the quasi-steady flapping of the closed-form harmonic balance
    against a direct numerical quadrature of the blade element over radius and azimuth
    (shaft untilted, hub at the cg, so the nondimensional inputs are plain)."""
    p0 = dataclasses.replace(rp, shaft_tilt=0.0, hub_height_m=0.0, hub_forward_m=0.0)
    vt, om = p0.omega * p0.radius_m, p0.omega
    ub, vb, wb, p, q, r = 40.0, -6.0, 3.0, 0.2, -0.15, 0.1
    a1, b1, lam0 = 0.02, -0.01, 0.03
    u = (0.03, -0.05, 0.02, 0.0)
    x = [0.0] * rt.EXT_SIZE
    x[rt.VN:rt.VD + 1] = [ub, vb, wb]
    x[rt.Q0] = 1.0
    x[rt.P:rt.R + 1] = [p, q, r]
    x[rt.A1], x[rt.B1], x[rt.LAM0] = a1, b1, lam0
    o = rt.outputs(x, u, p0)
    mux, muy, lam = ub / vt, vb / vt, lam0 - wb / vt
    wx, wy = -p / om, q / om
    th0, thtw = p0.theta0_ref + u[COL], p0.twist
    A1c, B1c = u[LAT], -u[LON]
    gam, nu2 = p0.lock, p0.nu ** 2
    rr = (np.arange(400) + 0.5) / 400
    ps = (np.arange(360) + 0.5) / 360 * 2 * np.pi
    R_, PS = np.meshgrid(rr, ps, indexing='ij')

    def blade(a0_, a1_, b1_):
        c, s = np.cos(PS), np.sin(PS)
        th = th0 + thtw * R_ - A1c * c - B1c * s
        beta = a0_ - a1_ * c - b1_ * s
        dbeta = a1_ * s - b1_ * c
        ut = R_ + mux * s + muy * c
        up = lam + R_ * dbeta + R_ * (wx * s - wy * c) + beta * (mux * c - muy * s)
        return ut * ut * th - up * ut, beta, c, s

    f, _, _, _ = blade(0.0, 0.0, 0.0)
    ct = p0.solidity * p0.lift_slope / 2 * f.mean()
    assert o['ct'] == pytest.approx(ct, rel=1e-4)
    # the flap equation's harmonics vanish at the model's (a0, a1_qs, b1_qs)
    f, beta, c, s = blade(o['coning_rad'], o['a1_qs_rad'], o['b1_qs_rad'])
    mflap = (f * R_).mean(axis=0)  # (1/N) sum over r ~ integral over r of r F dr
    beta_psi, c1, s1 = beta[0], c[0], s[0]
    ddbeta = o['a1_qs_rad'] * c1 + o['b1_qs_rad'] * s1
    res = ddbeta + nu2 * beta_psi + 2 * (wx * c1 + wy * s1) - gam / 2 * mflap
    for w in (np.ones_like(c1), c1, s1):
        assert abs((res * w).mean()) < 1e-4 * gam


# ---------------------------------------------------------------- quasi-static vs TMAN
@pytest.fixture(scope='module')
def hover_lin(rp):
    x, u = rt.trim(rp, 0.0)
    return rt.linearize(rp, x, u)


def test_quasi_static_collective_power_matches_tman(rp, veh, hover_lin):
    """Z_delta_c: both are momentum + blade-element results for the same geometry;
    the rotor gives -92.67 at hover against TMAN's -92.6 and -126.6 against -126.0 at 100
    kt. Tolerance 5 %: what tip loss or a twist-weighted inflow would change."""
    _, b = hover_lin
    assert b[2, COL] == pytest.approx(veh.derivative('Z_delta_c', 0.0), rel=0.05)
    d100 = rt.stability_derivatives(rp, 100 * KT)
    assert d100['Z_delta_c'] == pytest.approx(veh.derivative('Z_delta_c', 100 * KT), rel=0.05)


def test_quasi_static_pitch_control_power_matches_tman(veh, hover_lin):
    """M_delta_e: rotor 45.0 against TMAN 49.0 rad/s^2/rad (-8 %), tolerance 12 %. The hub
    moment per radian is the same physics; the 8 % is the pitch inertia (TMAN's number
    implies Iyy ~ 4580 kg m^2 for this rotor's hub moment, Padfield's is 4973)."""
    _, b = hover_lin
    assert b[4, LON] == pytest.approx(veh.derivative('M_delta_e', 0.0), rel=0.12)


def test_quasi_static_roll_control_power_disagrees_with_tman_as_documented(rp, veh,
                                                                          hover_lin):
    """L_delta_a: rotor 169.6 against TMAN 133 rad/s^2/rad, +28 %: NOT bent to agree.
    The rotor's hub moment per radian of cyclic is the same in roll and pitch (a
    symmetric rotor in hover, checked here to 1 %), so TMAN's L/M ratio 133/49 = 2.71 is
    an inertia ratio Iyy/Ixx its estimate used; Padfield's is 3.47. 8 % of the 28 % is the
    Ixz coupling (p_dot = (Iz L + Ixz N) / (Ix Iz - Ixz^2)), which TMAN's form drops."""
    _, b = hover_lin
    ratio = b[3, LAT] / veh.derivative('L_delta_a', 0.0)
    assert 1.23 < ratio < 1.33
    roll_moment = rp.ixx * b[3, LAT] - rp.ixz * b[5, LAT]   # L per rad of A1 [N m/rad]
    pitch_moment = rp.iyy * b[4, LON]                       # M per rad of -B1
    assert roll_moment == pytest.approx(pitch_moment, rel=0.01)
    assert (rp.ixx * rp.izz - rp.ixz ** 2) / rp.izz / rp.ixx == pytest.approx(1 / 1.08, rel=0.01)


def test_inflow_leads_are_the_frozen_inflow_response_over_the_settled_one(rp):
    """In hover the collective's lead is momentum theory's 1 + a sigma / (16 lambda_0), the
    thrust with the inflow frozen over the settled one, and the pedal's the tail rotor's
    1 + a_T sigma_T / (16 lambda_T), to 1 % (the blade element's twist and the flapping
    differ); the leads shrink with speed and the inflows settle faster (more mass flow
    through the disc)."""
    x, _ = rt.trim(rp, 0.0)
    hover = rt.inflow_leads(rp, 0.0)
    assert hover['collective'][0] == pytest.approx(
        1.0 + rp.lift_slope * rp.solidity / (16.0 * x[rt.LAM0]), rel=0.01)
    assert hover['pedal'][0] == pytest.approx(
        1.0 + rp.tr_lift_slope * rp.tr_solidity / (16.0 * x[rt.LAMT]), rel=0.01)
    fast = rt.inflow_leads(rp, 120 * KT)
    for ch in ('collective', 'pedal'):
        (r0, t0), (r1, t1) = hover[ch], fast[ch]
        assert 1.0 < r1 < r0 and 0.0 < t1 < t0


def test_residualisation_equals_retrimmed_rotor_states(rp):
    """The quasi-static derivative (rotor states eliminated) equals the finite difference
    of the body response with the rotor states solved to equilibrium at each control."""
    from scipy.optimize import fsolve
    x, u = rt.trim(rp, 60 * KT)
    _, b = rt.linearize(rp, x, u)
    idx = [rt.A1, rt.B1, rt.LAM0, rt.LAMT]

    def settled_p_dot(uu):
        def res(z):
            xx = x.copy()
            xx[idx] = z
            d = rt.derivatives(0.0, xx, uu, rp)
            return [d[i] for i in idx]
        z = fsolve(res, x[idx], xtol=1e-13)
        xx = x.copy()
        xx[idx] = z
        d = rt.derivatives(0.0, xx, uu, rp)
        return np.array([d[rt.P], d[rt.Q], d[rt.R]])

    for j in (LAT, LON, PED):
        h = 1e-5
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        fd = (settled_p_dot(up) - settled_p_dot(um)) / (2 * h)
        np.testing.assert_allclose(fd, b[3:6, j], rtol=1e-4, atol=1e-3)


def test_stability_derivatives_have_the_tman_names(rp):
    d = rt.stability_derivatives(rp, 0.0)
    assert tuple(d) == DERIVATIVE_NAMES
    # damping derivatives are damping
    assert d['Xu'] < 0 and d['Yv'] < 0 and d['Zw'] < 0
    assert d['Lp'] < 0 and d['Mq'] < 0 and d['Nr'] < 0
    assert d['Mu'] > 0  # speed instability of the hovering rotor (flap-back)


# ---------------------------------------------------------------- trim
@pytest.mark.parametrize('speed_kt, heading, wind', [
    (0.0, 0.0, (0.0, 0.0, 0.0)), (60.0, 1.0, (0.0, 0.0, 0.0)),
    (100.0, -2.5, (0.0, 0.0, 0.0)), (140.0, 0.3, (0.0, 0.0, 0.0)),
    (40.0, 0.7, (6.0, -4.0, 0.0)), (0.0, 2.0, (5.0, 5.0, 0.0)),
])
def test_trim_derivative_is_zero(rp, speed_kt, heading, wind):
    pos = (100.0, -20.0, -300.0)
    x, u = rt.trim(rp, speed_kt * KT, heading, pos, wind)
    xd = np.array(rt.derivatives(0.0, x, u, rp, wind))
    np.testing.assert_allclose(xd[:3], x[rt.VN:rt.VD + 1], atol=1e-12)  # moves with v
    np.testing.assert_allclose(xd[3:], 0.0, atol=1e-8)
    np.testing.assert_allclose(x[:3], pos)
    np.testing.assert_allclose(x[rt.VN:rt.VD + 1] - np.asarray(wind),
                               [speed_kt * KT * math.cos(heading),
                                speed_kt * KT * math.sin(heading), 0.0], atol=1e-12)
    phi, theta, psi = rt.euler_from_quaternion(*x[rt.Q0:rt.Q3 + 1])
    assert psi == pytest.approx(math.remainder(heading, 2 * math.pi), abs=1e-12)
    assert all(lo <= v <= hi for v, lo, hi in zip(u, rp_travel(rp)[0], rp_travel(rp)[1]))


def rp_travel(rp):  # the vehicle file's travel, as deviations [rad]
    return ((math.radians(-10.0), math.radians(-10.0), math.radians(-14.32),
             math.radians(-15.0)),
            (math.radians(10.0), math.radians(10.0), math.radians(5.68), math.radians(15.0)))


def test_trim_collective_has_a_bucket_near_the_minimum_power_speed(trim_table):
    col = {kt: r['collective_deg'] for kt, r in trim_table.items()}
    power = {kt: r['power_kW'] for kt, r in trim_table.items()}
    kt_min_col = min(col, key=col.get)
    kt_min_pow = min(power, key=power.get)
    assert 50 <= kt_min_col <= 80 and 50 <= kt_min_pow <= 80
    assert col[0] > col[kt_min_col] + 1.5 and col[140] > col[kt_min_col] + 3.0
    assert 0.45 < power[kt_min_pow] / power[0] < 0.75   # bucket depth of a light helicopter


def test_trim_pitch_goes_nose_down_with_speed(trim_table):
    pitch = [trim_table[kt]['pitch_deg'] for kt in TRIM_SPEEDS_KT]
    assert all(b < a for a, b in zip(pitch, pitch[1:]))
    assert -5.0 < trim_table[100]['pitch_deg'] < -1.5        # a few degrees nose-down
    lon = [trim_table[kt]['longitudinal_deg'] for kt in TRIM_SPEEDS_KT[1:]]
    assert all(b < a for a, b in zip(lon, lon[1:]))          # more forward stick


def test_hover_trim_against_nasa_cr_3144(trim_table):
    """NASA CR-3144 case 29 (the vehicle file's hover-trim blade angles): collective
    14.32 deg, tail-rotor pitch 10.17 deg. The rotor gives 14.17 and 8.24. Tolerances:
    1 deg on the collective (uniform inflow, no tip loss: the induced inflow is low by
    ~10 %, ~0.8 deg); 2.5 deg on the tail-rotor pitch (the main-rotor torque it balances is
    low by the same induced-power factor, no fin blockage, no tail-rotor twist)."""
    h = trim_table[0]
    assert h['collective_deg'] == pytest.approx(14.32, abs=1.0)
    assert h['tail_pitch_deg'] == pytest.approx(10.17, abs=2.5)
    assert -4.0 < h['roll_deg'] < 0.0  # left side low: the tail rotor pushes to starboard


# ---------------------------------------------------------------- flapping, servo, delay
def test_flapping_step_is_first_order_with_tau_16_over_gamma_omega(rp):
    """A lateral-cyclic step in hover with the body held: a1 and b1 go first order to their
    quasi-steady values, which are the centre-spring hover solution
    b1 = g^2 A1 / (g^2 + k^2), a1 = k g A1 / (g^2 + k^2), g = gamma / 8, k = nu^2 - 1."""
    x0, u0 = rt.trim(rp, 0.0)
    step = math.radians(1.0)
    u = u0.copy()
    u[LAT] += step
    o0, o1 = rt.outputs(x0, u0, rp), rt.outputs(x0, u, rp)
    g, k = rp.lock / 8.0, rp.nu ** 2 - 1.0
    db1, da1 = o1['b1_qs_rad'] - o0['b1_qs_rad'], o1['a1_qs_rad'] - o0['a1_qs_rad']
    assert db1 == pytest.approx(g * g / (g * g + k * k) * step, rel=1e-9)
    assert da1 == pytest.approx(k * g / (g * g + k * k) * step, rel=1e-9)
    tau, dt = rp.flap_tau_s, 1e-3
    ab = np.array([x0[rt.A1], x0[rt.B1]])

    def f(ab_):
        xx = x0.copy()
        xx[rt.A1], xx[rt.B1] = ab_
        d = rt.derivatives(0.0, xx, u, rp)
        return np.array([d[rt.A1], d[rt.B1]])
    for n in range(1, 301):  # RK4 of the flap states only (body and inflow held)
        k1 = f(ab)
        k2 = f(ab + dt / 2 * k1)
        k3 = f(ab + dt / 2 * k2)
        k4 = f(ab + dt * k3)
        ab = ab + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        decay = 1.0 - math.exp(-n * dt / tau)
        assert ab[0] == pytest.approx(x0[rt.A1] + da1 * decay, abs=1e-10)
        assert ab[1] == pytest.approx(x0[rt.B1] + db1 * decay, abs=1e-10)


def test_servo_step_follows_the_second_order_response(veh, rp):
    wn, zeta, dt = rp.servo_wn, rp.servo_zeta, 0.005
    wd = wn * math.sqrt(1 - zeta ** 2)
    pos, rate = (0.0,) * 4, (0.0,) * 4
    c = 1e-3  # small: no rate limit
    for n in range(1, 101):
        pos, rate, travel, limited = rt.servo_step(pos, rate, (c, -c, c, -c), dt, veh, rp)
        t = n * dt
        zs = zeta / math.sqrt(1 - zeta ** 2)
        ex = c * (1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zs * math.sin(wd * t)))
        exr = c * math.exp(-zeta * wn * t) * wn / math.sqrt(1 - zeta ** 2) * math.sin(wd * t)
        assert pos[0] == pytest.approx(ex, abs=1e-15) and pos[1] == pytest.approx(-ex, abs=1e-15)
        assert rate[0] == pytest.approx(exr, abs=1e-12)
        assert not any(travel) and not any(limited)


def test_servo_limits_keep_actuate_semantics(veh, rp):
    dt = 0.005
    pos, rate = (0.0,) * 4, (0.0,) * 4
    big = (1.0, -1.0, 1.0, -1.0)  # beyond every travel
    seen = []
    for _ in range(400):
        new, rate, travel, limited = rt.servo_step(pos, rate, big, dt, veh, rp)
        for i in range(4):
            assert abs(new[i] - pos[i]) <= veh.u_rate_max[i] * dt + 1e-15
            assert abs(rate[i]) <= veh.u_rate_max[i] + 1e-15
            assert veh.u_min[i] <= new[i] <= veh.u_max[i]
        assert all(travel)
        seen.append(limited)
        pos = new
    assert all(seen[0])  # a 1 rad step is rate limited at once
    np.testing.assert_allclose(pos, [veh.u_max[0], veh.u_min[1], veh.u_max[2], veh.u_min[3]],
                               atol=1e-9)
    with pytest.raises(ValueError, match='lateral_cyclic'):
        rt.servo_step(pos, rate, (math.nan, 0, 0, 0), dt, veh, rp)


def test_delay_is_exact_to_a_step():
    d = rt.Delay.from_seconds(0.02, 0.005, (0.0, 0.0, 0.0, 0.0))
    assert d.steps == 4
    out = [d.push((float(k), 0.0, 0.0, -float(k)))[0] for k in range(1, 20)]
    assert out == [0.0] * 4 + [float(k) for k in range(1, 16)]
    z = rt.Delay(0, (1.0, 2.0, 3.0, 4.0))
    assert z.push((5.0, 6.0, 7.0, 8.0)) == (5.0, 6.0, 7.0, 8.0)
    with pytest.raises(ValueError, match='whole number'):
        rt.Delay.from_seconds(0.0125, 0.005, (0.0,) * 4)
    with pytest.raises(ValueError):
        rt.Delay(-1, (0.0,) * 4)


# ---------------------------------------------------------------- attitude
def _attitude_history(rp, q0, rates_of_t, t_end, dt):
    """RK4 of the model's quaternion kinematics with prescribed body rates [rad/s]."""
    x = [0.0] * rt.EXT_SIZE
    x[rt.Q0:rt.Q3 + 1] = q0
    x[rt.LAM0] = 0.05
    u = (0.0,) * 4

    def qdot(t, q):
        xx = list(x)
        xx[rt.Q0:rt.Q3 + 1] = q
        xx[rt.P:rt.R + 1] = rates_of_t(t)
        return np.array(rt.derivatives(t, xx, u, rp)[rt.Q0:rt.Q3 + 1])
    q, t = np.array(q0, dtype=float), 0.0
    for _ in range(int(round(t_end / dt))):
        k1 = qdot(t, q)
        k2 = qdot(t + dt / 2, q + dt / 2 * k1)
        k3 = qdot(t + dt / 2, q + dt / 2 * k2)
        k4 = qdot(t + dt, q + dt * k3)
        q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        q = q / np.linalg.norm(q)
        t += dt
    return q


def test_quaternion_attitude_matches_euler_integration_away_from_the_singularity(rp):
    def rates(t):
        return (0.3 * math.cos(2 * t), 0.2 * math.sin(t), -0.25 + 0.1 * t)
    e0 = (0.2, -0.1, 2.0)
    q = _attitude_history(rp, rt.quaternion_from_euler(*e0), rates, 3.0, 1e-3)
    e, t, dt = np.array(e0), 0.0, 1e-3

    def edot(t, e):
        return np.array(euler_rates(e[0], e[1], *rates(t)))
    for _ in range(3000):
        k1 = edot(t, e)
        k2 = edot(t + dt / 2, e + dt / 2 * k1)
        k3 = edot(t + dt / 2, e + dt / 2 * k2)
        k4 = edot(t + dt, e + dt * k3)
        e = e + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
    got = np.array(rt.euler_from_quaternion(*q))
    wrapped = np.array([math.remainder(a, 2 * math.pi) for a in e])
    np.testing.assert_allclose(got, wrapped, atol=1e-9)
    np.testing.assert_allclose(rt.R_NB(*q), L_BI(*got).T, atol=1e-12)


def test_quaternion_attitude_passes_through_pitch_90_deg(rp):
    """Steady body rates (mostly pitch, 1 rad/s for 3 s from level): a loop through
    theta = 90 deg, where Eq. 3 divides by cos(theta). With constant body rates the exact
    attitude is R_NB(t) = R_NB(0) expm(t [w]x); at the plant step (5 ms) the quaternion
    follows it to 1e-9, the Euler-angle integration (Eq. 3) of the same rates misses it by
    more than 1e-3 (a small roll rate makes phi_dot = p + ... tan(theta) huge near 90 deg)."""
    from scipy.linalg import expm
    w = np.array([1e-3, 1.0, 0.0])
    q = _attitude_history(rp, (1.0, 0.0, 0.0, 0.0), lambda t: tuple(w), 3.0, 5e-3)
    skew = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    exact = expm(3.0 * skew)
    np.testing.assert_allclose(rt.R_NB(*q), exact, atol=1e-9)
    phi, theta, psi = rt.euler_from_quaternion(*q)
    np.testing.assert_allclose(L_BI(phi, theta, psi).T, exact, atol=1e-9)
    assert abs(theta) <= math.pi / 2
    # pure pitch: theta = pi - 3 with phi = psi = pi (the wrapped equivalent of 3 rad)
    q = _attitude_history(rp, (1.0, 0.0, 0.0, 0.0), lambda t: (0.0, 1.0, 0.0), 3.0, 1e-3)
    phi, theta, psi = rt.euler_from_quaternion(*q)
    assert theta == pytest.approx(math.pi - 3.0, abs=1e-9)
    assert abs(abs(phi) - math.pi) < 1e-9 and abs(abs(psi) - math.pi) < 1e-9
    # Euler-angle RK4 with the same rates and step: lost at the singularity
    e, dt = np.array([0.0, 0.0, 0.0]), 5e-3

    def edot(e):
        return np.array(euler_rates(e[0], e[1], *w))
    with np.errstate(all='ignore'):
        for _ in range(600):
            k1 = edot(e)
            k2 = edot(e + dt / 2 * k1)
            k3 = edot(e + dt / 2 * k2)
            k4 = edot(e + dt * k3)
            e = e + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    err = np.abs(L_BI(*e).T - exact).max() if np.all(np.isfinite(e)) else math.inf
    assert err > 1e-3


def test_quaternion_euler_round_trip():
    for e in [(0.1, -0.2, 3.0), (-3.0, 1.2, -1.0), (0.0, -1.5, 0.5)]:
        got = rt.euler_from_quaternion(*rt.quaternion_from_euler(*e))
        np.testing.assert_allclose(got, e, atol=1e-12)
        np.testing.assert_allclose(rt.R_NB(*rt.quaternion_from_euler(*e)), L_BI(*e).T,
                                   atol=1e-14)


def test_rk4_keeps_the_quaternion_unit_and_state13_reads_it(rp):
    x, u = rt.trim(rp, 80 * KT, 0.5)
    x = x.tolist()
    x[rt.P] = 0.4
    for _ in range(200):
        x = rt.rk4_step(0.0, x, u, 0.005, rp)
    assert math.fsum(v * v for v in x[rt.Q0:rt.Q3 + 1]) == pytest.approx(1.0, abs=1e-15)
    s13 = rt.state13(x, u)
    assert len(s13) == STATE_SIZE and s13[12] == u[COL]
    assert (s13[PHI], s13[THETA], s13[PSI]) == rt.euler_from_quaternion(*x[rt.Q0:rt.Q3 + 1])
    assert -math.pi < s13[PSI] <= math.pi


def test_plant_step_runs_trim_steady(veh, rp):
    """Delay, servos and RK4 together: the trim stays put (residual motion < 1e-6)."""
    x, u = rt.trim(rp, 100 * KT)
    xs, pos, rate = x.tolist(), tuple(u), (0.0,) * 4
    delay = rt.Delay.from_seconds(rp.delay_s, 0.005, u)
    for k in range(400):
        xs, pos, rate, travel, limited = rt.plant_step(k * 0.005, xs, pos, rate, u, delay,
                                                       0.005, veh, rp)
    assert not any(travel) and not any(limited)
    np.testing.assert_allclose(xs[3:], x[3:], atol=1e-6)


# ---------------------------------------------------------------- ground
def test_ground_contact(rp):
    x, u = rt.trim(rp, 0.0, 0.0, (0.0, 0.0, -10.0))
    h = rp.skid_height_m
    x_level = rt.trim(rp, 0.0)[0]
    phi, theta, _ = rt.euler_from_quaternion(*x_level[rt.Q0:rt.Q3 + 1])
    drop = h * math.cos(phi) * math.cos(theta)
    for alt, hit in [(10.0 - drop - 0.01, False), (10.0 - drop + 0.01, True), (12.0, True),
                     (0.0, False)]:
        assert rt.ground_contact(x, alt, rp) is hit
        assert rt.ground_contact(rt.state13(x, u), alt, rp) is hit
    banked = x.copy()
    banked[rt.Q0:rt.Q3 + 1] = rt.quaternion_from_euler(math.radians(60.0), 0.0, 0.0)
    assert not rt.ground_contact(banked, 10.0 - 0.6 * h, rp)  # skids 0.5 h below the cg
    assert rt.ground_contact(banked, 10.0 - 0.4 * h, rp)


# ---------------------------------------------------------------- the compiled core
def _states(rp, rng, n):
    """n states about trims at 0-140 kt with rates, flapping and inflow disturbed, and a
    wind [m/s; NED] and servo positions [rad] for each."""
    out = []
    for k in range(n):
        x, u = rt.trim(rp, TRIM_SPEEDS_KT[k % len(TRIM_SPEEDS_KT)] * KT, rng.uniform(-3, 3))
        x = np.asarray(x, dtype=float) + rng.normal(0.0, 0.05, rt.EXT_SIZE)
        x[rt.Q0:rt.Q3 + 1] /= np.linalg.norm(x[rt.Q0:rt.Q3 + 1])
        out.append((tuple(x.tolist()), tuple((np.asarray(u) + rng.normal(0.0, 0.02, 4))
                                            .tolist()), tuple(rng.normal(0.0, 5.0, 3).tolist())))
    return out


def test_the_compiled_evaluator_is_the_interpreted_one_bit_for_bit(rp):
    """numba compiles _evaluate with Python's float semantics (no fast-math, no fused
    multiply-adds): its derivatives and outputs equal the interpreted source's exactly, at
    a state and at an RK4 stage."""
    rng = np.random.default_rng(7)
    py = rt._evaluate.py_func
    for x, u, wind in _states(rp, rng, 24):
        dx = tuple(rng.normal(0.0, 1.0, rt.EXT_SIZE).tolist())
        for args in ((x, u, wind, x, 0.0, False), (x, u, wind, dx, 0.0025, True)):
            assert rt._evaluate(rp.hot_array, *args) == py(rp.hot, *args)


def test_the_compiled_rk4_step_is_the_interpreted_one_bit_for_bit(rp):
    """400 steps of rk4_step (compiled) against the same RK4 on the interpreted evaluator:
    equal to the last bit, the quaternion renormalised the same way."""
    py = rt._evaluate.py_func
    dt = 0.005

    def step(x, u, wind):
        k1, _ = py(rp.hot, x, u, wind, x, 0.0, False)
        k2, _ = py(rp.hot, x, u, wind, k1, 0.5 * dt, True)
        k3, _ = py(rp.hot, x, u, wind, k2, 0.5 * dt, True)
        k4, _ = py(rp.hot, x, u, wind, k3, dt, True)
        s = dt / 6.0
        out = [a + s * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
        n = 1.0 / math.sqrt(sum(v * v for v in out[rt.Q0:rt.Q3 + 1]))
        out[rt.Q0:rt.Q3 + 1] = [v * n for v in out[rt.Q0:rt.Q3 + 1]]
        return tuple(out)

    x, u = rt.trim(rp, 60 * KT)
    x, u = tuple(x.tolist()), tuple(u)
    xc, xp = list(x), x
    for k in range(400):
        uk = tuple(c + 0.02 * math.sin(0.05 * k + i) for i, c in enumerate(u))
        wind = (3.0 * math.sin(0.01 * k), 1.0, 0.0)
        xc = rt.rk4_step(k * dt, xc, uk, dt, rp, wind)
        xp = step(xp, uk, wind)
        assert tuple(xc) == xp, k


def test_evaluate_takes_any_float_sequence_and_refuses_a_wrong_length(rp):
    """The wrappers hand numba one type whatever the caller has (ints, numpy scalars,
    arrays); a state of the wrong length is a TypeError, not a silent misreading."""
    x, u = rt.trim(rp, 0.0)
    ref = rt.derivatives(0.0, x.tolist(), tuple(u), rp)
    assert rt.derivatives(0.0, x, np.asarray(u), rp, [0, 0, 0]) == ref
    with pytest.raises(TypeError):
        rt.derivatives(0.0, x[:-1], u, rp)

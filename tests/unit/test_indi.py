"""The incremental inversion (heli_common.indi): with exact measurements of the mapping's
own model it gives the model-based command; the increment is the effectiveness's inverse;
the synchronisation filter's steady state, lag and order; the parameter rules."""
import dataclasses
import math

import numpy as np
import pytest

from heli_common.config import ConfigError
from heli_common.indi import (
    Measured,
    SyncFilter,
    incremental_collective,
    incremental_moments,
    moment_effectiveness,
)
from heli_common.lowpass import LowPass2
from heli_common.rotations import L_BI
from heli_common.schema import load_node_parameters
from heli_common.state import ATT, DC_EFF, PHI, POS, PSI, RATES, STATE_SIZE, THETA, VEL
from heli_common.tman import derivatives, specific_force, trim_offsets
from heli_common.vehicle import load_vehicle
from heli_fast_ctrl.law import FastGains, fast_control
from heli_slow_ctrl.law import SlowGains, invert, wind_angles

GAINS = SlowGains(2.0, 2.0, False, 18.0, 28.0)  # the sideslip envelope of heli.yaml


@pytest.fixture(scope='module', params=['bo105.yaml', 'bo105_rotor.yaml'])
def mapping(request, cdir):
    """The TMAN mapping as given (bo105) and with a trim schedule and the cyclic
    cross-coupling (the rotor vehicle's mapping), quasi-static collective (the model's
    specific force is then a function of the collective itself)."""
    return dataclasses.replace(load_vehicle(cdir / 'vehicles' / request.param), engine_tau_s=0.0)


def _state(rng, max_speed=80.0):
    x = np.zeros(STATE_SIZE)
    x[POS] = rng.uniform(-100, 100, 3)
    d = rng.normal(size=3)
    x[VEL] = rng.uniform(0.0, max_speed) * d / np.linalg.norm(d)
    x[PHI], x[THETA] = rng.uniform(-0.6, 0.6, 2)
    x[PSI] = rng.uniform(-math.pi, math.pi)
    x[RATES] = rng.uniform(-1.0, 1.0, 3)
    return x


def _measured_from_model(x, u_f, mapping):
    """What ideal sensors would measure on the mapping's own model at state x with the
    actuators at u_f: its angular acceleration (Eq. 28) and specific force (Eq. 26)."""
    x = np.array(x, dtype=float)
    x[DC_EFF] = u_f[2]
    xdot = derivatives(0.0, x, u_f, mapping)
    vb = L_BI(*x[ATT]) @ x[VEL]
    V = float(np.linalg.norm(x[VEL]))
    der = mapping.derivatives_at(V)
    f = specific_force(mapping, *vb, u_f[2], V, der, trim_offsets(mapping, V, der))
    return x, Measured(tuple(xdot[RATES]), tuple(f), tuple(u_f))


@pytest.mark.parametrize('seed', range(40))
def test_fast_indi_equals_ndi_where_the_model_is_exact(mapping, seed):
    """u_f + G^-1 (nu - f(x) - G u_f) = G^-1 (nu - f(x)): the same cyclic and pedal as the
    model-based inversion, whatever the actuators' positions."""
    rng = np.random.default_rng(seed)
    x = _state(rng)
    u_f = tuple(rng.uniform(-0.15, 0.15, 4))
    x, meas = _measured_from_model(x, u_f, mapping)
    att_c = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0))
    ndi = fast_control(x, att_c, 0.05, FastGains(20.0, 7.0), mapping)
    indi = fast_control(x, att_c, 0.05, FastGains(20.0, 7.0, incremental=True), mapping,
                        measured=meas)
    np.testing.assert_allclose(indi, ndi, atol=1e-10)


@pytest.mark.parametrize('seed', range(40))
def test_slow_indi_equals_ndi_where_the_model_is_exact(mapping, seed):
    """Measured Fx/m, Fy/m equal the model's and the collective increment from the measured
    Fz/m lands on Eq. 27's collective: the same attitude and collective."""
    rng = np.random.default_rng(100 + seed)
    x = _state(rng)
    u_f = tuple(rng.uniform(-0.15, 0.15, 4))
    x, meas = _measured_from_model(x, u_f, mapping)
    U = rng.uniform(-5.0, 5.0, 3)
    axes = wind_angles(x[VEL] + rng.normal(0.0, 2.0, 3), rng.uniform(-3, 3), GAINS)
    att, col, inf = invert(U, x, *axes[:2], mapping, beta=axes[2], free=axes[3])
    att_i, col_i, inf_i = invert(U, x, *axes[:2], mapping, measured=meas, beta=axes[2],
                                 free=axes[3])
    np.testing.assert_allclose(att_i, att, atol=1e-10)
    assert col_i == pytest.approx(col, abs=1e-12) and inf_i == inf


@pytest.mark.parametrize('seed', range(20))
def test_increment_inverts_the_effectiveness(mapping, seed):
    """A gap nu - w_dot_f = G du gives back u_f + du, cross-coupling included; the
    collective's gap Z_delta_c dc gives u_f + dc; with the effectiveness scaled the
    increment closes the gap of the scaled one (the collective's: divided by the scale)."""
    rng = np.random.default_rng(200 + seed)
    V = rng.uniform(0.0, 80.0)
    G = moment_effectiveness(mapping, V)
    du = rng.uniform(-0.05, 0.05, 3)
    acc = rng.uniform(-2.0, 2.0, 3)
    u_f = tuple(rng.uniform(-0.1, 0.1, 4))
    meas = Measured(tuple(acc), (0.0, 0.0, -9.8), u_f)
    got = incremental_moments(acc + G @ du, meas, G)
    np.testing.assert_allclose(got, np.array(u_f)[[0, 1, 3]] + du, atol=1e-12)
    s = np.array([1.6, 1.15, 2.2])  # per axis: the rows of G scaled
    got = incremental_moments(acc + G @ du, meas, G * s[:, None])
    np.testing.assert_allclose(np.diag(s) @ G @ (got - np.array(u_f)[[0, 1, 3]]), G @ du,
                               atol=1e-12)
    zdc = mapping.derivatives_at(V)[3]
    dc = rng.uniform(-0.05, 0.05)
    assert incremental_collective(-9.8 + zdc * dc, meas, mapping, V) == \
        pytest.approx(u_f[2] + dc, abs=1e-12)
    assert incremental_collective(-9.8 + zdc * dc, meas, mapping, V, 2.0) == \
        pytest.approx(u_f[2] + dc / 2.0, abs=1e-12)
    if mapping.coupling is not None:
        assert G[0, 1] != 0.0 and G[1, 0] != 0.0  # the rotor mapping's cross-coupling is in G


def test_incremental_law_needs_its_measurements(bo105):
    x = np.zeros(STATE_SIZE)
    with pytest.raises(ValueError, match='measured angular acceleration'):
        fast_control(x, (0.0, 0.0, 0.0), 0.0, FastGains(8.0, 4.0, incremental=True), bo105)


def test_sync_filter_is_the_navigation_low_pass_with_the_rotor_lag():
    """Without a lag the filter is the navigation filter's low-pass, bit for bit; with one,
    only the cyclic channels lag: after a step the cyclic is at 1 - exp(-t / tau) minus
    the low-pass's own ~11 ms; a constant input is a fixed point."""
    dt, rng = 0.005, np.random.default_rng(7)
    sf, lp = SyncFilter(20.0, dt), LowPass2(20.0, 4)
    lp.set_step(dt)
    for _ in range(50):
        u = rng.uniform(-0.1, 0.1, 4)
        sf.feed(u)
        lp.step(u)
        assert sf.u_f == tuple(lp.z[0])
    lagged = SyncFilter(20.0, dt, cyclic_lag_s=0.071)
    lagged.feed((0.0, 0.0, 0.0, 0.0))
    for _ in range(int(round(0.071 / dt))):
        lagged.feed((1.0, 1.0, 1.0, 1.0))
    lat, lon, col, ped = lagged.u_f
    assert lat == lon
    assert 0.5 < lat < 1.0 - math.exp(-1.0) + 0.02  # ~0.63 less the low-pass's delay
    assert col == ped and col > 0.99  # no lag: the low-pass alone has settled
    for _ in range(400):
        lagged.feed((0.2, -0.1, 0.05, 0.01))
    np.testing.assert_allclose(lagged.u_f, (0.2, -0.1, 0.05, 0.01), atol=1e-9)
    with pytest.raises(RuntimeError):
        _ = SyncFilter(20.0, dt).u_f


def test_sync_filter_lead_is_the_exact_lead_lag_of_held_positions():
    """An inflow lead (ratio r, tau) on the pedal: after a unit step from rest the pedal
    enters the low-pass as the step response of (1 + r tau s) / (1 + tau s) at each step's
    end, 1 + (r - 1) exp(-t / tau) (exact for held positions); the other channels enter as
    they are; a ratio of 1 or a tau of 0 is no lead, bit for bit; a constant is a fixed
    point."""
    dt, r, tau = 0.005, 1.745, 0.00909
    sf, lp = SyncFilter(20.0, dt, leads={3: (r, tau)}), LowPass2(20.0, 4)
    lp.set_step(dt)
    sf.feed((0.0, 0.0, 0.0, 0.0))
    lp.step(np.zeros(4))
    for k in range(1, 30):
        sf.feed((1.0, 1.0, 1.0, 1.0))
        lp.step(np.array([1.0, 1.0, 1.0, 1.0 + (r - 1.0) * math.exp(-k * dt / tau)]))
        assert sf.u_f == pytest.approx(tuple(lp.z[0]), abs=1e-12)
    rng = np.random.default_rng(3)
    plain = SyncFilter(20.0, dt, 0.071)
    off = (SyncFilter(20.0, dt, 0.071, {2: (1.0, 0.06), 3: (1.7, 0.0)}),
           SyncFilter(20.0, dt, 0.071, {}))
    for _ in range(50):
        u = rng.uniform(-0.1, 0.1, 4)
        for f in (plain, *off):
            f.feed(u)
        assert off[0].u_f == plain.u_f == off[1].u_f
    for _ in range(400):
        sf.feed((0.2, -0.1, 0.05, 0.01))
    np.testing.assert_allclose(sf.u_f, (0.2, -0.1, 0.05, 0.01), atol=1e-9)


def test_indi_needs_estimated_sensing(cdir):
    """inversion: indi with ideal sensing is a ConfigError naming the key; with the
    command line's sensing estimated the preset loads, its gains incremental."""
    with pytest.raises(ConfigError, match='inversion: indi needs sensing: estimated'):
        load_node_parameters('heli_fast_ctrl', 'indi', cdir, {'sensing': 'ideal'})
    for node, cls in (('heli_fast_ctrl', FastGains), ('heli_slow_ctrl', SlowGains)):
        values = load_node_parameters(node, 'indi', cdir, {'sensing': 'estimated'})
        assert cls.from_parameters(values).incremental
    assert not FastGains.from_parameters(load_node_parameters('heli_fast_ctrl', 'default',
                                                              cdir)).incremental


def test_effectiveness_estimator_learns_a_constant_effectiveness():
    """Synthetic measurements dw = g du + noise (du 4 mrad, noise 0.005 rad/s^2 per tick),
    per axis: the ratio converges to g over the mapping's diagonal within 3 %, from the
    preset's scale over the margin; no change teaches nothing (the dead band); the bounds
    hold against a wild measurement."""
    from heli_common.indi import EFFECTIVENESS_MARGIN, RATIO_BOUNDS, EffectivenessEstimator
    rng = np.random.default_rng(3)
    G = np.diag([133.0, 49.0, 15.2])
    true = np.array([0.64, 2.3, 1.1])  # plant over mapping, per axis
    est = EffectivenessEstimator((1.6, 1.15, 2.2), 0.02)
    assert est.ratio == pytest.approx([1.6 / EFFECTIVENESS_MARGIN, 1.15 / EFFECTIVENESS_MARGIN,
                                       2.2 / EFFECTIVENESS_MARGIN])
    u, w = np.zeros(3), np.zeros(3)
    for _ in range(4000):
        du = rng.normal(0.0, 0.004, 3)
        u, w = u + du, w + true * np.diag(G) * du + rng.normal(0.0, 0.005, 3)
        est.update(Measured(tuple(w), (0.0, 0.0, -9.8), (u[0], u[1], 0.0, u[2])), G)
    np.testing.assert_allclose(est.ratio, true, rtol=0.03)
    assert est.scale == pytest.approx(tuple(EFFECTIVENESS_MARGIN * true), rel=0.03)
    before = list(est.ratio)
    for _ in range(100):  # the actuators still: a moving acceleration teaches nothing
        w = w + rng.normal(0.0, 1.0, 3)
        est.update(Measured(tuple(w), (0.0, 0.0, -9.8), (u[0], u[1], 0.0, u[2])), G)
    assert est.ratio == before
    for sign in (1.0, -1.0):
        u, w = u + 0.01, w + sign * 1e4
        est.update(Measured(tuple(w), (0.0, 0.0, -9.8), (u[0], u[1], 0.0, u[2])), G)
        assert all(RATIO_BOUNDS[0] <= r <= RATIO_BOUNDS[1] for r in est.ratio)


def test_fast_tick_updates_the_estimate_and_flies_its_scale(bo105):
    """fast_tick with an estimator: the command is fast_control's with the estimate's scale
    (the update first); without incremental gains it is left alone."""
    from heli_common.indi import EffectivenessEstimator
    from heli_fast_ctrl.law import fast_tick
    gains = FastGains(20.0, 7.0, incremental=True, effectiveness_scale=(1.6, 1.15, 2.2),
                      adaptation_gain=0.02)
    est = EffectivenessEstimator(gains.effectiveness_scale, gains.adaptation_gain)
    rng = np.random.default_rng(11)
    x = _state(rng)
    for k in range(3):
        meas = Measured(tuple(rng.normal(0, 1, 3)), (0.0, 0.0, -9.8),
                        tuple(rng.uniform(-0.1, 0.1, 4)))
        got = fast_tick(0.01 * k, x, 0.0, (0.1, 0.0, 0.3), 0.02, gains, bo105, measured=meas,
                        estimator=est)
        want = fast_control(x, (0.1, 0.0, 0.3), 0.02, dataclasses.replace(
            gains, effectiveness_scale=est.scale), bo105, measured=meas)
        assert got == pytest.approx(want, abs=1e-12)
    assert est.scale != pytest.approx((1.6, 1.15, 2.2))  # it moved

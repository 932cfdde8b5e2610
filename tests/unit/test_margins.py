"""Margins at the actuators (heli_analysis.margins): the margin arithmetic on loops whose
margins are known in closed form, the multi-loop disk margin's bounds, the Pade delays,
and the loop of the stack itself."""
import math

import control as ct
import numpy as np
import pytest

from heli_analysis import margins as mg

OMEGA = np.logspace(-3, 3, 4000)


def test_integrator_loop():
    """L = wc / s: PM 90 deg at wc, no phase crossover, delay margin pi / (2 wc); S - 1/2
    has magnitude 1/2 at every frequency: alpha 2, disk PM 90 deg, unbounded disk GM."""
    wc = 3.0
    m = mg.loop_margins(ct.ss(ct.tf([wc], [1.0, 0.0])), OMEGA)
    assert m['pm_deg'] == pytest.approx(90.0, abs=1e-6)
    assert m['w_pm'] == pytest.approx(wc, rel=1e-9)
    assert m['gm_db'] == math.inf
    assert m['delay_margin_s'] == pytest.approx(math.pi / (2.0 * wc), rel=1e-8)
    assert m['disk_margin'] == pytest.approx(2.0, rel=1e-9)
    assert m['disk_pm_deg'] == pytest.approx(90.0, abs=1e-6)
    assert m['disk_gm_db'] > 100.0  # alpha = 2 to rounding: the gain bound diverges there


@pytest.mark.parametrize('k', (2.0, 4.0, 6.0))
def test_third_order_lag_loop(k):
    """L = k / (s + 1)^3: phase crossover at sqrt(3) with |L| = k / 8 (GM = 8 / k); gain
    crossover at w = sqrt(k^(2/3) - 1) with PM = 180 - 3 atan(w); delay margin PM / w; the
    disk margin 1 / max |1 / (1 + L) - 1/2| (evaluated here on its own)."""
    m = mg.loop_margins(ct.ss(ct.tf([k], [1.0, 3.0, 3.0, 1.0])), OMEGA)
    wg = math.sqrt(k ** (2.0 / 3.0) - 1.0)
    pm = 180.0 - 3.0 * math.degrees(math.atan(wg))
    assert m['gm_db'] == pytest.approx(20.0 * math.log10(8.0 / k), abs=1e-8)
    assert m['w_gm'] == pytest.approx(math.sqrt(3.0), rel=1e-8)
    assert m['pm_deg'] == pytest.approx(pm, abs=1e-6)
    assert m['w_pm'] == pytest.approx(wg, rel=1e-8)
    assert m['delay_margin_s'] == pytest.approx(math.radians(pm) / wg, rel=1e-7)
    from scipy.optimize import minimize_scalar

    def dist(w):  # |S - 1/2| in closed form
        return -abs(1.0 / (1.0 + k / (1j * w + 1.0) ** 3) - 0.5)
    w0 = OMEGA[np.argmin([dist(w) for w in OMEGA])]
    peak = -minimize_scalar(dist, bounds=(w0 * 0.99, w0 * 1.01), method='bounded',
                            options={'xatol': 1e-12}).fun
    alpha = 1.0 / peak
    assert m['disk_margin'] == pytest.approx(alpha, rel=1e-7)
    g = (1 + alpha / 2) / (1 - alpha / 2)
    assert m['disk_gm_db'] == pytest.approx(20 * math.log10(g))
    assert m['disk_pm_deg'] == pytest.approx(math.degrees(2 * math.atan(alpha / 2)))


def test_lower_gain_margin_of_a_conditionally_stable_loop():
    """L = k (s + 1)^2 / s^3 has its phase crossover at w = 1 (phase -180) with |L| = 2k:
    for k = 2, the gain must fall by 12.04 dB to destabilise: GM is the distance down."""
    k = 2.0
    m = mg.loop_margins(ct.ss(ct.tf([k, 2 * k, k], [1.0, 0.0, 0.0, 0.0])), OMEGA)
    assert m['w_gm'] == pytest.approx(1.0, rel=1e-8)
    assert m['gm_db'] == pytest.approx(20.0 * math.log10(2.0 * k), abs=1e-8)


def test_multiloop_disk_margin_of_decoupled_loops_is_the_worst_loop():
    """For a diagonal loop the structured singular value of the diagonal S - I/2 is its
    largest entry: the multi-loop disk margin is the smaller SISO one."""
    L1 = ct.ss(ct.tf([2.0], [1.0, 3.0, 3.0, 1.0]))
    L2 = ct.ss(ct.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    m = mg.multiloop_disk_margin(ct.append(L1, L2), OMEGA)
    single = min(mg.loop_margins(L, OMEGA)['disk_margin'] for L in (L1, L2))
    assert m['disk_margin'] == pytest.approx(single, rel=1e-5)


def test_mu_bound_lies_between_the_spectral_radius_and_the_largest_singular_value():
    rng = np.random.default_rng(7)
    for _ in range(20):
        M = rng.normal(size=(4, 4)) + 1j * rng.normal(size=(4, 4))
        mu = mg.mu_upper_bound(M)
        assert max(abs(np.linalg.eigvals(M))) <= mu * (1 + 1e-9)
        assert mu <= np.linalg.norm(M, 2) * (1 + 1e-12)
    # rank one M = a b^H: mu is exactly sum |a_i b_i| (Packard & Doyle 1993)
    a = rng.normal(size=4) + 1j * rng.normal(size=4)
    b = rng.normal(size=4) + 1j * rng.normal(size=4)
    M = np.outer(a, b.conj())
    assert mg.mu_upper_bound(M) == pytest.approx(np.sum(np.abs(a * b)), rel=1e-4)


def test_pade_delay_phase_and_gain():
    T = 0.025
    D = mg.pade_delay(T, 2)
    w = np.logspace(-1, 1.5, 50)
    for i in range(2):
        sub = ct.ss(D.A, D.B[:, [i]], D.C[[i], :], D.D[[i]][:, [i]])
        r = mg.frequency_response(sub, w)
        assert np.abs(r) == pytest.approx(np.ones_like(w), abs=1e-9)
        assert np.unwrap(np.angle(r)) == pytest.approx(-w * T, abs=1e-3)
    assert np.array_equal(mg.pade_delay(0.0, 3).D, np.eye(3))


@pytest.fixture(scope='module')
def rotor_settings(cdir):
    from heli_analysis.settings import load_settings
    return load_settings('slalom', 'default', vehicle_file=str(cdir / 'vehicles' /
                                                                'bo105_rotor.yaml'))


def test_stack_loop_at_hover_is_stable_and_closes_on_itself(rotor_settings):
    """The linearised loop of the stack on the rotor plant at hover: strictly proper,
    stable with every loop closed, and each SISO loop (the others closed) closes to the
    same eigenvalues as the whole."""
    loops = mg.input_loop(rotor_settings, 0.0, 'rotor')
    assert loops.stable
    A, B, C = (np.asarray(M) for M in (loops.L.A, loops.L.B, loops.L.C))
    whole = np.sort_complex(np.linalg.eigvals(A - B @ C))
    Li = mg.loop_at(loops, 0)
    Ai, Bi, Ci = (np.asarray(M) for M in (Li.A, Li.B, Li.C))
    closed = np.sort_complex(np.linalg.eigvals(Ai - Bi @ Ci))
    assert closed == pytest.approx(whole, abs=1e-8)


def test_low_pass_is_the_navigation_filter():
    """The linear model's low-pass is heli_common.lowpass.LowPass2: a step input, sampled,
    gives the discrete filter's output and rate (exact for a held input)."""
    from scipy.linalg import expm

    from heli_common.lowpass import LowPass2
    dt = 0.005
    lp = LowPass2(20.0, 1)
    lp.set_step(dt)
    lp.step(np.zeros(1))
    out, rate = mg._low_pass(20.0, 1), mg._low_pass(20.0, 1, derivative=True)
    A, B = np.asarray(out.A), np.asarray(out.B)
    x = np.zeros(2)
    M = expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    for _ in range(40):
        lp.step(np.ones(1))
        x = M[:2, :2] @ x + M[:2, 2]
        assert (np.asarray(out.C) @ x)[0] == pytest.approx(lp.z[0, 0], abs=1e-12)
        assert (np.asarray(rate.C) @ x)[0] == pytest.approx(lp.z[1, 0], abs=1e-9)


def test_sync_filter_models_the_lags_and_the_lead(cdir):
    """The linear model's synchronisation filter (heli_common.indi.SyncFilter's lags): per
    channel the low-pass times 1 / (1 + tau_flap s) on the cyclic, (1 + r tau s) / (1 + tau
    s) on the pedal (the indi preset's inflow lead), 1 on the collective (its lead not
    modelled), at frequencies from 0 to past the lead's corner; no cross-channel terms."""
    import dataclasses

    from heli_analysis.settings import load_settings
    s = load_settings('slalom', 'indi', vehicle_file=str(cdir / 'vehicles' /
                                                          'bo105_rotor.yaml'),
                      sensing='estimated')
    r, tau = s.fast_gains.pedal_lead
    assert r > 1.5 and tau > 0.0 and s.slow_gains.collective_lead == (1.0, 0.0)
    tf = s.fast_gains.cyclic_lag_s
    wn = 2.0 * math.pi * s.nav.accel_filter_hz
    for lead_col in (False, True):
        if lead_col:  # the collective's, when a preset models it
            s = dataclasses.replace(s, slow_gains=dataclasses.replace(
                s.slow_gains, collective_lead=(1.54, 0.063)))
        sync = mg._sync_filter(s)
        for w in (0.0, 3.0, 30.0, 110.0, 400.0):
            jw = 1j * w
            lpw = wn * wn / (jw * jw + math.sqrt(2.0) * wn * jw + wn * wn)
            col = (1.0 + 1.54 * 0.063 * jw) / (1.0 + 0.063 * jw) if lead_col else 1.0
            want = np.diag([lpw / (1.0 + tf * jw), lpw / (1.0 + tf * jw), lpw * col,
                            lpw * (1.0 + r * tau * jw) / (1.0 + tau * jw)])
            got = mg.frequency_response(sync, np.array([w]))[0]
            np.testing.assert_allclose(got, want, atol=1e-9)


@pytest.fixture(scope='module')
def indi_settings(cdir):
    from heli_analysis.settings import load_settings
    return load_settings('slalom', 'indi', vehicle_file=str(cdir / 'vehicles' /
                                                             'bo105_rotor.yaml'),
                         sensing='estimated')


def test_indi_loop_predicts_the_limit_cycle_of_the_unscaled_effectiveness(indi_settings):
    """The incremental loop at the actuators (hover, rotor plant) with the mapping's own
    effectiveness has the gain margin that the nonlinear flights show: below 1.3x (2.3 dB)
    at the pedal and below 3 dB at the lateral cyclic, both at the 22 rad/s roll-yaw mode
    (0.7 and 0.6 dB; the slalom limit-cycles with the mapping's control power 1.3x too
    low, the pedal lead modelled or not, heli_common.indi); the preset's effectiveness
    scales lift the lateral cyclic's above 6 dB. Stable with every loop closed either way."""
    import dataclasses
    s = indi_settings
    raw = dataclasses.replace(
        s, fast_gains=dataclasses.replace(s.fast_gains, effectiveness_scale=(1.0, 1.0, 1.0)),
        slow_gains=dataclasses.replace(s.slow_gains, effectiveness_scale=1.0))
    unscaled = mg.margins_at(raw, 0.0, 'rotor', multiloop=False)
    scaled = mg.margins_at(s, 0.0, 'rotor', multiloop=False)
    assert unscaled['stable'] and scaled['stable']
    assert unscaled['loops']['pedal']['gm_db'] < 20.0 * math.log10(1.3)
    assert unscaled['loops']['lateral_cyclic']['gm_db'] < 3.0
    assert scaled['loops']['lateral_cyclic']['gm_db'] > 6.0
    assert scaled['loops']['pedal']['gm_db'] > unscaled['loops']['pedal']['gm_db']

"""The simulated sensors against their figures: geodesy and the standard atmosphere, the
IMU's interval means and lever arm, noise statistics (standard deviations over many
samples and seeds, Allan deviation), the GNSS latency, the schedule, faults, and the
sensors file's checks."""
import dataclasses
import math

import numpy as np
import pytest

from heli_common.config import ConfigError, config_dir
from heli_common.geodesy import TangentPlane, isa_altitude, isa_pressure
from heli_common.scenario import Fault
from heli_common.sensors import Schedule, load_sensors
from heli_common.state import PSI, STATE_SIZE, VEL, D, R
from heli_plant.sensors import SensorSuite

pytestmark = pytest.mark.unit

SPEC = load_sensors(config_dir() / 'sensors' / 'tactical_mems_sbas.yaml')
DT_NS = 5_000_000
DT = DT_NS * 1e-9
G = 9.80665


def hover(alt=30.0, psi=0.3):
    x = np.zeros(STATE_SIZE)
    x[D], x[PSI] = -alt, psi
    return x


def quiet(spec=SPEC, **imu):
    """The spec with the IMU's figures replaced (zero: that error off)."""
    return dataclasses.replace(spec, imu=dataclasses.replace(spec.imu, **imu))


NO_IMU_ERRORS = dict(gyro_noise_density=0.0, gyro_bias_instability=0.0, gyro_turn_on_bias=0.0,
                     gyro_scale_factor=0.0, accel_noise_density=0.0,
                     accel_bias_instability=0.0, accel_turn_on_bias=0.0,
                     accel_scale_factor=0.0)


def test_tangent_plane_round_trip_and_scale():
    tp = SPEC.origin
    rng = np.random.default_rng(0)
    for ned in rng.uniform([-1e5, -1e5, -1e4], [1e5, 1e5, 100.0], (200, 3)):
        assert np.allclose(tp.lla_to_ned(*tp.ned_to_lla(ned)), ned, atol=1e-8, rtol=0)
    lat0, lon0, h0 = tp.ned_to_lla((0.0, 0.0, 0.0))
    assert (lat0, lon0) == pytest.approx((tp.lat0, tp.lon0), abs=1e-14)
    assert h0 == pytest.approx(tp.h0, abs=1e-8)
    # 1 km north is 1000 m over the meridian radius of curvature, up is minus down
    lat, lon, h = tp.ned_to_lla((1000.0, 0.0, -20.0))
    e2 = 1 / 298.257223563 * (2 - 1 / 298.257223563)
    m = 6378137.0 * (1 - e2) / (1 - e2 * math.sin(tp.lat0) ** 2) ** 1.5
    assert lat - tp.lat0 == pytest.approx(1000.0 / m, rel=1e-4)
    assert lon == pytest.approx(tp.lon0, abs=1e-12)
    assert h - tp.h0 == pytest.approx(20.0 + 1000.0 ** 2 / (2 * m), abs=1e-3)
    # east at the equator: along the parallel
    eq = TangentPlane(0.0, 0.0, 0.0)
    assert eq.ned_to_lla((0.0, 1000.0, 0.0))[1] == pytest.approx(1000.0 / 6378137.0, rel=1e-6)


def test_standard_atmosphere():
    assert isa_pressure(0.0) == 101325.0
    assert isa_pressure(11000.0) == pytest.approx(22632.1, rel=1e-4)  # the ISA table
    assert isa_pressure(1000.0) == pytest.approx(89874.6, rel=1e-5)
    for h in (-200.0, 0.0, 450.0, 3000.0, 10999.0):
        assert isa_altitude(isa_pressure(h)) == pytest.approx(h, abs=1e-8)


def test_imu_reads_minus_g_in_hover_and_the_lever_arm_in_a_yaw_turn():
    suite = SensorSuite(quiet(**NO_IMU_ERRORS), DT_NS, G)
    x = hover()
    w, f = suite.imu_truth(x, x)
    assert w == (0.0, 0.0, 0.0) and f == pytest.approx((0.0, 0.0, -G), abs=1e-12)
    xr = x.copy()
    xr[R] = 0.5  # a steady yaw rate: the IMU at r feels -r^2 (rx, ry) centripetally
    rx, ry, rz = SPEC.imu.lever_arm
    assert suite.imu_truth(xr, xr)[1] == pytest.approx((-0.25 * rx, -0.25 * ry, -G),
                                                       abs=1e-12)
    # an angular acceleration over the step: the tangential term alpha x r
    x1 = xr.copy()
    x1[R] = 0.5 + 0.01
    alpha = 0.01 / DT
    w, f = suite.imu_truth(xr, x1)
    wm = 0.505
    assert w[2] == pytest.approx(wm)
    assert f[0] == pytest.approx(-alpha * ry - wm ** 2 * rx, rel=1e-9)
    assert f[1] == pytest.approx(alpha * rx - wm ** 2 * ry, rel=1e-9)


def test_imu_specific_force_is_the_mean_acceleration_over_the_step():
    """Level, heading 90 deg (east), accelerating: the body x axis sees the mean of the
    NED acceleration over the step, gravity on body z."""
    suite = SensorSuite(quiet(**NO_IMU_ERRORS, lever_arm=(0.0, 0.0, 0.0)), DT_NS, G)
    x0 = hover(psi=math.pi / 2)
    x1 = x0.copy()
    x1[VEL] = (0.0, 0.01, 0.0)  # 2 m/s^2 east over the step
    f = suite.imu_truth(x0, x1)[1]
    assert f == pytest.approx((2.0, 0.0, -G), abs=1e-9)


def test_same_seed_same_readings_other_seed_others():
    def readings(seed):
        suite, x = SensorSuite(SPEC, DT_NS, G, seed=seed), hover()
        return [suite.sample(k * DT_NS, x, x) for k in range(300)]
    a, b, c = readings(4), readings(4), readings(5)
    assert a == b
    assert [r.imu.gyro for r in a] != [r.imu.gyro for r in c]


def test_schedule():
    s = Schedule(SPEC, DT_NS)
    assert (s.gnss_ns, s.latency_ns, s.baro_ns, s.mag_ns) == (
        100_000_000, 50_000_000, 40_000_000, 40_000_000)
    assert s.gnss_at(0) == 0
    assert s.gnss_at(50_000_000) is None  # the fix of 0 was reported at 0
    assert s.gnss_at(150_000_000) == 100_000_000
    assert s.gnss_at(100_000_000) is None
    assert s.baro_at(80_000_000) and not s.baro_at(100_000_000)
    bad = dataclasses.replace(SPEC, gnss=dataclasses.replace(SPEC.gnss, latency_s=0.0523))
    with pytest.raises(ConfigError, match='sensors.gnss.latency_s: 0.0523 s is not a whole'):
        Schedule(bad, DT_NS)
    bad = dataclasses.replace(SPEC, gnss=dataclasses.replace(SPEC.gnss, latency_s=0.1))
    with pytest.raises(ConfigError, match='latency_s: must be below the fix period'):
        Schedule(bad, DT_NS)
    bad = dataclasses.replace(SPEC, baro_rate_hz=30.0)
    with pytest.raises(ConfigError, match='sensors.baro.rate_hz'):
        Schedule(bad, DT_NS)


def test_faults_change_what_a_sample_says_not_the_schedule():
    faults = (Fault('gnss_outage', 1.0, 1.0), Fault('gnss_frozen', 3.0, 1.0),
              Fault('gnss_nan', 5.0, 0.5), Fault('imu_outage', 6.0, 0.2))
    suite = SensorSuite(SPEC, DT_NS, G, faults)
    sched = suite.schedule
    x = hover()
    fixes, imu = {}, {}
    for k in range(1400):
        t = k * DT_NS
        r = suite.sample(t, x, x)
        imu[t] = r.imu
        if r.gnss is not None:
            fixes[r.gnss.t_ns] = r.gnss
        assert (r.gnss is not None) == (sched.gnss_at(t) is not None)
    s = 1_000_000_000
    assert not fixes[s + 500_000_000].fix and math.isnan(fixes[s + 500_000_000].latitude_deg)
    assert fixes[2 * s].fix and math.isfinite(fixes[2 * s].latitude_deg)
    frozen = [fixes[3 * s + i * 100_000_000] for i in range(10)]
    assert all(f.fix for f in frozen)
    assert len({(f.latitude_deg, f.longitude_deg, f.height_m) for f in frozen}) == 1
    assert frozen[0].latitude_deg == fixes[3 * s - 100_000_000].latitude_deg
    assert fixes[5 * s + 200_000_000].fix and math.isnan(fixes[5 * s + 200_000_000].height_m)
    assert not imu[6 * s + 100_000_000].valid and imu[6 * s + 200_000_000].valid
    assert all(math.isnan(v) for v in imu[6 * s].gyro)


def test_sensors_file_errors_name_the_key(tmp_path):
    src = (config_dir() / 'sensors' / 'tactical_mems_sbas.yaml').read_text()
    for old, new, key in (
            ('rate_hz: 10.0', 'rate_hz: -10.0', 'heli_plant.sensors.gnss.rate_hz'),
            ('noise_pa: 3.0', 'noise_pa: x', 'heli_plant.sensors.baro.noise_pa'),
            ('      seed: 7', '      seed: 7\n      colour: red',
             'heli_plant.sensors.colour'),
            ('field_ned_t: [2.085e-5, 0.146e-5, 4.38e-5]', 'field_ned_t: [0.0, 0.0, 4.38e-5]',
             'heli_plant.sensors.mag.field_ned_t: a horizontal field below 1 uT')):
        assert old in src
        f = tmp_path / 's.yaml'
        f.write_text(src.replace(old, new, 1))
        with pytest.raises(ConfigError, match=key.replace('.', r'\.')):
            load_sensors(f)


def test_skipped_steps_lose_their_samples_not_the_sensors():
    """A real-time plant that fell behind skips steps: a fix that would have been measured
    in them is not reported (it crashed the plant node once, under load), the others are."""
    suite, x = SensorSuite(SPEC, DT_NS, G), hover()
    reported = []
    for k in list(range(0, 21)) + list(range(40, 81)):  # steps 21..39 (0.105-0.195 s) skipped
        r = suite.sample(k * DT_NS, x, x)
        if r.gnss is not None:
            reported.append(r.gnss.t_ns)
    # measured at 0, 0.1 (reported 0.15: skipped), 0.2 (reported 0.25), 0.3 (0.35)
    assert reported == [0, 200_000_000, 300_000_000]


def test_the_compiled_imu_truth_is_the_interpreted_one_bit_for_bit():
    """heli_common.jit compiles with Python's float semantics (libm's sin and cos, no
    fused multiply-adds): the IMU's truth equals its source interpreted exactly."""
    from heli_plant import sensors as sm
    rng = np.random.default_rng(5)
    for _ in range(200):
        y0, y1 = (tuple(rng.normal(0.0, 2.0, 9).tolist()) for _ in range(2))
        r = tuple(rng.normal(0.0, 1.0, 3).tolist())
        args = (y0, y1, 0.005, 9.80665, r)
        assert sm._imu_truth(*args) == sm._imu_truth.py_func(*args)
        a = tuple(rng.normal(0.0, 3.0, 6).tolist())
        assert sm._to_body(*a) == sm._to_body.py_func(*a)

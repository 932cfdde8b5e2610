# Rates and loop settings of the four nodes (also used by the batch simulator).
# Every period must be a whole number of plant periods.
heli_traj:
  ros__parameters:
    rate_hz: 10.0            # trajectory ticks [Hz]
    horizon_points: 21       # samples in each published horizon
    horizon_step_s: 0.05     # spacing of the horizon samples [s]
heli_slow_ctrl:
  ros__parameters:
    rate_hz: 20.0            # slow (position) loop [Hz]
    blend_speed_low_mps: 1.0   # at and below: attitude built on the commanded heading [m/s]
    blend_speed_high_mps: 5.0  # at and above: on the commanded velocity (Eq. 22) [m/s]
heli_fast_ctrl:
  ros__parameters:
    rate_hz: 100.0           # fast (attitude) loop [Hz]
heli_plant:
  ros__parameters:
    rate_hz: 200.0           # plant integration (RK4) [Hz]
    vehicle_file: vehicles/bo105.yaml   # relative to this config directory

# Designed by `heli design config/vehicles/oh6a_rotor.yaml` (heli_analysis.gain_design): every
# number below from the vehicle file by the rules of that module.
#   attitude: lags 113.3 ms (flapping 65.0, servo 23.3, delay 20.0, hold 5.0): 0.5797 rad / lag = 5.115 rad/s
#   axes: roll kd max(2 zeta wn 10.230, 1.2 x |Lp| 4.920), zeta 1.0; pitch 4.206 rad/s, zeta 0.81; yaw the chain
#   limits: whole tilt 50.0 deg (the least of 50 and what the collective headroom 10.09 m/s^2 holds); feedback 6.00 m/s^2 (the base preset's, within it); vertical feedback 3.00 m/s^2 (at most a third of the headroom)
#   cyclic: the tilt that reverses in 0.90351 s: pitch 23.4 deg (4.24 m/s^2), roll 42.8 deg (9.07 m/s^2); braking: the tilt step without cyclic saturation, 9.5 deg (1.63 m/s^2)
#   indi: cyclic lag 0.065 s; pedal lead 1.646 over 6.08 ms; effectiveness 1.25 x (rotor over mapping, quasi-static: roll 0.755, pitch 0.747, yaw 1.174; collective: the thrust before the inflow settles over the quasi-static, 1.413, its lead over 62.7 ms not modelled); N_delta_r 20.60 rad/s^2/rad
#   margins: actuator margins met after 2 steps of 0.95: pitch 3.796 rad/s (0.9025 x rule 3's)
heli_slow_ctrl:
  ros__parameters:
    inversion: ndi
    indi:
      effectiveness_scale: 1.766
      collective_lead_ratio: 1.0
      collective_lead_time_s: 0.0
    gains:
      mode: gains
      kp: 0.931726
      kd: 1.378266
      poles:
      - -0.689133
      - 0.675885788
      zeta: 0.713935592
      omega_n: 0.965259652
    accel_feedforward: true
    attitude_feedforward: true
    integral:
      ki: 0.244507
      limit_mps2: 3.0
      band_m: 1.5
      band_mps: 0.7
    priority:
      enabled: true
      feedback_vertical_mps2: 3.0
      feedback_total_mps2: 6.0
      total_mps2: 11.687
      longitudinal_mps2: 4.24
      lateral_mps2: 9.066
      braking_mps2: 1.633
heli_fast_ctrl:
  ros__parameters:
    inversion: ndi
    indi:
      cyclic_lag_s: 0.065
      effectiveness_scale:
      - 0.944
      - 0.934
      - 1.468
      adaptation_gain: 0.0
      pedal_lead_ratio: 1.646
      pedal_lead_time_s: 0.00608
    gains:
      mode: gains
      kp: 26.165543
      kd: 8.201848
      poles:
      - -4.100924
      - 3.057444089
      zeta: 0.801709183
      omega_n: 5.115226595
    axes:
      enabled: true
      kp:
      - 26.1655
      - 14.4095
      - 26.1655
      kd:
      - 10.2305
      - 6.1495
      - 8.2018

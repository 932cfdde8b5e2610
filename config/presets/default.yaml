# The default design (issue 6): composite pole placement of the combined chain with
# integral action, plus feed-forward of the path acceleration (slow loop) and of the
# path attitude's rates and accelerations (fast loop, carried forward between slow
# updates), and acceleration limits with height before horizontal.
#
# With the attitude loop kp_f/(s^2 + kd_f s + kp_f) inside the position PID
# (kd_s s + kp_s + ki_s / s), the idealised horizontal chain per axis is
#   s^5 + kd_f s^4 + kp_f s^3 + kp_f kd_s s^2 + kp_f kp_s s + kp_f ki_s = 0.
# Its five poles are placed at (zeta 0.8, wn 0.9 rad/s), (zeta 0.9, wn 3.2 rad/s) and
# -0.6 rad/s:
#   kd_f = 7.8, kp_f = 23.6644 (attitude loop wn 4.86 rad/s),
#   kd_s = 1.310738, kp_s = 0.842663, ki_s = 0.210301.
# (The paper's gains put the four-pole chain at +/-2j and -2, -2: undamped.) Chosen by a
# sweep of the five design numbers against the full closed loop at hover, 60, 100, 150
# and 200 kt and the Monte Carlo plant errors (see `heli eval design`, `robustness`).
#
# Issue 11 retuned the attitude loop per axis (axes: below; gains: stays the shared pair
# of the composite design, whose values the yaw axis repeats: a copy, edit both) from the
# margins at the actuators on the rotor plant (`heli eval margins`): with the shared
# kd = 7.8 below the mapping's roll damping |Lp| = 9.24, the inversion is a positive rate feedback at the lateral cyclic
# (PM 35-40 deg); the pitch loop crossed over at 5-7 rad/s, into the flapping, servo and
# delay lags (PM 22-40 deg). Roll (kp 30, kd 11: zeta 1.0, 5.5 rad/s) and pitch (kp 16,
# kd 6.5: zeta 0.81, 4.0 rad/s), with the rotor vehicle's cyclic cross-coupling in the
# mapping, give >= 45 deg and >= 6 dB at every actuator at 0, 60, 100 and 150 kt (the
# longitudinal loop at 150 kt binds: 48 deg there).
heli_slow_ctrl:
  ros__parameters:
    inversion: ndi               # forces by the mapping (Eqs. 26-27); indi: incremental
    indi:
      effectiveness_scale: 1.0   # (inversion: indi only)
      collective_lead_ratio: 1.0  # (inversion: indi only; 1: no inflow lead)
      collective_lead_time_s: 0.0
    gains:                       # mode selects the form in force; the others are the
      mode: gains                # same gains in their forms (kept equal, tested)
      kp: 0.842663
      kd: 1.310738
      poles: [-0.655369, 0.642770934]
      zeta: 0.713935425
      omega_n: 0.917966775
    accel_feedforward: true
    attitude_feedforward: true
    integral:                    # on the position error, against model errors
      ki: 0.210301
      limit_mps2: 3.0            # bound of ki * integral per axis
      band_m: 1.5                # an axis integrates while its position error is within
      band_mps: 0.7              # this, or its velocity error within this
    priority:                    # acceleration limits, height before horizontal (as PX4)
      enabled: true
      feedback_vertical_mps2: 3.0  # about 0.3 g up or down from the feedback
      feedback_total_mps2: 6.0     # about 31 deg of tilt from the feedback alone
      total_mps2: 11.7             # feedback plus path: 50 deg of tilt in hover
      longitudinal_mps2: 11.7      # along the heading: the tilt the cyclic reverses in 0.9 s
      lateral_mps2: 11.7           # across it (heli_analysis.gain_design rule 5)
      braking_mps2: 5.8            # the feedback's closing speed stops at this (31 deg: the
                                   # pitch step without cyclic saturation); linear below 14 m
heli_fast_ctrl:
  ros__parameters:
    inversion: ndi               # moments by the mapping (Eq. 29); indi: incremental
    indi:
      cyclic_lag_s: 0.071        # rotor moment lag behind the cyclic [s] (inversion: indi only)
      effectiveness_scale: [1.0, 1.0, 1.0]   # (inversion: indi only)
      adaptation_gain: 0.0       # (inversion: indi only)
      pedal_lead_ratio: 1.0      # (inversion: indi only; 1: no inflow lead)
      pedal_lead_time_s: 0.0
    gains:
      mode: gains
      kp: 23.6644
      kd: 7.8
      poles: [-3.9, 2.9076451]
      zeta: 0.801709183
      omega_n: 4.86460687
    axes:                        # per-axis attitude gains [roll, pitch, yaw], in force
      enabled: true
      kp: [30.0, 16.0, 23.6644]
      kd: [11.0, 6.5, 7.8]

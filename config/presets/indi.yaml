# Incremental nonlinear dynamic inversion (issue 13): the default design's gains, path
# feed-forward, integral and priority limits, with both inversions incremental
# (heli_common.indi): the fast loop's moments from the measured angular acceleration and
# the slow loop's forces from the measured specific force, each with the actuator
# positions through the navigation filter's low-pass. The mapping gives only the control
# effectiveness (L_delta_a, M_delta_e, N_delta_r, the cyclic cross-coupling, Z_delta_c),
# which the fast loop then estimates per axis from the measurements (adaptation_gain).
# Needs sensing: estimated (heli sim SCENARIO --preset indi --sensing estimated).
heli_slow_ctrl:
  ros__parameters:
    inversion: indi              # forces from the measured specific force
    indi:
      # 1.25 x the main rotor's thrust response before its inflow settles (0.1 s in hover)
      # over the quasi-static Z_delta_c: 1 + a sigma / (16 lambda_0) = 1.54 in hover (see
      # heli_fast_ctrl's effectiveness_scale below for the rule). Measured on the rotor
      # plant: with 1.0, the hover with the mapping's control power halved rate-saturates
      # the collective 47 % of the time.
      effectiveness_scale: 1.93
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
    inversion: indi              # moments from the measured angular acceleration
    indi:
      cyclic_lag_s: 0.071        # rotor moment lag behind the cyclic [s]: the BO-105 flapping,
                                 # 16 / (Lock number 5.087 x rotor speed 44.4 rad/s)
      # The increments' loop through the actuators diverges where the plant has more than
      # twice the control effectiveness the increments use (u = (1 - k) u_f + ...: |1 - k| < 1
      # is needed). Each axis' factor puts a mapping error of 0.5x-2x at 0.4-1.6x of it:
      # 1.25 x the plant's own effectiveness over the mapping's at the loop's frequencies:
      # roll 1.28 (the rotor model's L_delta_a 169.6 against the mapping's 133), pitch 0.92
      # (45.0 against 49.0), yaw 1.75 (the tail rotor's thrust response before its inflow
      # settles, about 9 ms, over the quasi-static N_delta_r: 1 + a sigma / (16 lambda_T),
      # a 5.7, sigma 0.12, lambda_T 0.057 in hover).
      # Measured on the rotor plant (slalom, estimated sensing): with [1, 1, 1] the mapping's
      # control power halved (k = 2) puts the pedal into a limit cycle, rate-saturated 74 %
      # of the time from k = 1.3.
      effectiveness_scale: [1.6, 1.15, 2.2]
      # the per-axis effectiveness estimate (heli_common.indi): it starts at the scale
      # above over the margin 1.25 and follows the plant (measured: the slalom with half
      # the control power 0.72 m against 1.15 m fixed; the step: 0.05 drifted the pitch
      # estimate below the truth at half the control power)
      adaptation_gain: 0.02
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

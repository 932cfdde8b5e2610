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
      # 1.25 x the main rotor's thrust response before its inflow settles (62.7 ms in
      # hover) over the quasi-static Z_delta_c: 1 + a sigma / (16 lambda_0) = 1.54 in hover
      # (heli_plant.rotor.inflow_leads). Measured on the rotor plant: with 1.0, the hover
      # with the mapping's control power halved rate-saturates the collective 47 % of the
      # time. The lead itself is not modelled (ratio 1): it gives the rotor plant's
      # collective loop 46 deg of phase margin in hover instead of 29, but the TMAN plant,
      # which this preset flies too, lags its thrust behind the collective (the engine,
      # 0.1 s) where the rotor leads it, and there the modelled lead (with the scale 1.25)
      # rate-saturates the collective 74 % of the hover reposition (measured).
      effectiveness_scale: 1.93
      collective_lead_ratio: 1.0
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
    inversion: indi              # moments from the measured angular acceleration
    indi:
      cyclic_lag_s: 0.071        # rotor moment lag behind the cyclic [s]: the BO-105 flapping,
                                 # 16 / (Lock number 5.087 x rotor speed 44.4 rad/s)
      # The increments' loop through the actuators diverges where the plant has more than
      # twice the control effectiveness the increments use (u = (1 - k) u_f + ...: |1 - k| < 1
      # is needed). Each axis' factor puts a mapping error of 0.5x-2x at 0.4-1.6x of it:
      # 1.25 x the rotor model's quasi-static effectiveness over the mapping's: roll 1.28
      # (the rotor model's L_delta_a 169.6 against the mapping's 133), pitch 0.92 (45.0
      # against 49.0), yaw 1.005 (N_delta_r 15.27 against 15.2). The tail rotor's faster
      # thrust response before its inflow settles (1 + a sigma / (16 lambda_T) = 1.745,
      # 9.1 ms in hover) is in the pedal lead below; the yaw scale was 2.2 before it.
      # Measured on the rotor plant (slalom, estimated sensing): with [1, 1, 1] the mapping's
      # control power halved (k = 2) puts the pedal into a limit cycle, rate-saturated 74 %
      # of the time from k = 1.3 (69 % with the pedal lead below: the roll-yaw mode).
      effectiveness_scale: [1.6, 1.15, 1.256]
      # the per-axis effectiveness estimate (heli_common.indi): it starts at the scale
      # above over the margin 1.25 and follows the plant (measured: the slalom with half
      # the control power 0.72 m against 1.15 m fixed; the step: 0.05 drifted the pitch
      # estimate below the truth at half the control power)
      adaptation_gain: 0.02
      pedal_lead_ratio: 1.7452
      pedal_lead_time_s: 0.00909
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

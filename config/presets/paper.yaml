# The paper's design exactly: slow poles -1 +/- 1i (Kp = Kd = 2), fast poles -2 +/- 2i
# (Kp = 8, Kd = 4), velocity feed-forward only (Eq. 24), no attitude-rate feed-forward.
heli_slow_ctrl:
  ros__parameters:
    inversion: ndi               # forces by the mapping (Eqs. 26-27); indi: incremental
    indi:
      effectiveness_scale: 1.0   # (inversion: indi only)
      collective_lead_ratio: 1.0  # (inversion: indi only; 1: no inflow lead)
      collective_lead_time_s: 0.0
    gains:                       # mode selects the form in force; the others are the
      mode: poles                # same gains in their forms (kept equal, tested)
      poles: [-1.0, 1.0]
      kp: 2.0
      kd: 2.0
      zeta: 0.707106781
      omega_n: 1.41421356
    accel_feedforward: false
    attitude_feedforward: false
    integral:                    # not in the paper: off
      ki: 0.0
      limit_mps2: 0.0
      band_m: 0.0
      band_mps: 0.0
    priority:                    # not in the paper: off
      enabled: false
      feedback_vertical_mps2: 3.0
      feedback_total_mps2: 6.0
      total_mps2: 11.7
      longitudinal_mps2: 11.7
      lateral_mps2: 11.7
      braking_mps2: 5.8
heli_fast_ctrl:
  ros__parameters:
    inversion: ndi               # moments by the mapping (Eq. 29); indi: incremental
    indi:
      cyclic_lag_s: 0.0        # rotor moment lag behind the cyclic [s] (inversion: indi only)
      effectiveness_scale: [1.0, 1.0, 1.0]   # (inversion: indi only)
      adaptation_gain: 0.0       # (inversion: indi only)
      pedal_lead_ratio: 1.0      # (inversion: indi only; 1: no inflow lead)
      pedal_lead_time_s: 0.0
    gains:
      mode: poles
      poles: [-2.0, 2.0]
      kp: 8.0
      kd: 4.0
      zeta: 0.707106781
      omega_n: 2.82842712
    axes:                        # per-axis attitude gains (not in the paper): off
      enabled: false
      kp: [8.0, 8.0, 8.0]
      kd: [4.0, 4.0, 4.0]

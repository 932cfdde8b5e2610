# Hover in moderate turbulence: hold a point at 30 m, heading north, nose into a 5 kt
# steady wind from the north, Dryden turbulence at the moderate level (W20 = 30 kt: at
# 30 m sigma_u = sigma_v = 2.65 m/s, sigma_w = 1.54 m/s). The design goal (issue 6):
# position within 0.9 m (the ADS-33E hover desired band, 3 ft) and heading within 5 deg.
heli_traj:
  ros__parameters:
    scenario:
      name: hover_turbulence
      description: "Hover at 30 m in moderate Dryden turbulence and a 5 kt headwind"
      duration_s: 60.0
      settle_time_s: 5.0
      waypoints_n_m: [0.0]
      waypoints_e_m: [0.0]
      waypoints_alt_m: [30.0]
      speeds_kt: [0.0]
      hold_heading_deg: 0.0
      initial_offset_ned_m: [0.0, 0.0, 0.0]
      mte: hover                # ADS-33E hover (its stabilised-hover part)
      wind:
        steady_ned_mps: [-2.572, 0.0, 0.0]
        turbulence: moderate
        seed: 1
        min_speed_mps: 5.0

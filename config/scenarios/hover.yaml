# Hover: hold a point at 30 m altitude, heading north, starting displaced from it
# (3 m north, 2 m west, 1 m low) so that the hold is actually exercised.
heli_traj:
  ros__parameters:
    scenario:
      name: hover
      description: "Hold a point in hover at 30 m, starting 3 m north, 2 m west, 1 m low"
      duration_s: 30.0
      settle_time_s: 10.0
      waypoints_n_m: [0.0]
      waypoints_e_m: [0.0]
      waypoints_alt_m: [30.0]
      speeds_kt: [0.0]
      hold_heading_deg: 0.0
      initial_offset_ned_m: [3.0, -2.0, 1.0]
      mte: hover                # ADS-33E hover (its stabilised-hover part)

# Straight and level flight north at 200 kt, 100 m altitude, from trim 2 m below the path.
heli_traj:
  ros__parameters:
    scenario:
      name: level_200kt
      description: "Straight and level at 200 kt, 100 m, heading north"
      duration_s: 60.0
      settle_time_s: 10.0
      waypoints_n_m: [0.0, 8000.0]
      waypoints_e_m: [0.0, 0.0]
      waypoints_alt_m: [100.0, 100.0]
      speeds_kt: [200.0, 200.0]
      hold_heading_deg: 0.0
      initial_offset_ned_m: [0.0, 0.0, 2.0]

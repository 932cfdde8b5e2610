# ADS-33E slalom at 60 kt, constant altitude 30 m: gates every 152.4 m (500 ft),
# alternating 15.24 m (50 ft) either side of the centreline (east), two on each side,
# with 304.8 m of straight lead-in and exit on the centreline.
heli_traj:
  ros__parameters:
    scenario:
      name: slalom
      description: "ADS-33E slalom, 60 kt, gates 152.4 m apart, 15.24 m either side, 30 m altitude"
      duration_s: 45.0
      settle_time_s: 5.0
      waypoints_n_m: [-304.8, -152.4, 0.0, 152.4, 304.8, 457.2, 609.6, 762.0, 914.4, 1066.8]
      waypoints_e_m: [0.0, 0.0, 0.0, 15.24, -15.24, 15.24, -15.24, 0.0, 0.0, 0.0]
      waypoints_alt_m: [30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0]
      speeds_kt: [60.0, 60.0, 60.0, 60.0, 60.0, 60.0, 60.0, 60.0, 60.0, 60.0]
      hold_heading_deg: 0.0
      initial_offset_ned_m: [0.0, 0.0, 0.0]
      mte: slalom               # ADS-33E slalom

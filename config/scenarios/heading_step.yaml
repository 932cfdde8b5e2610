# Step change of heading in forward flight (the paper's Fig. 4 case): north at 60 kt,
# then a 90 deg turn to the east, flown as the smoother rounds the corner (about 7.7 s
# from 5 to 85 deg of track; the C2 spline overshoots the track by about 9 deg on each
# side of the corner and the overshoot dies out along the legs).
heli_traj:
  ros__parameters:
    scenario:
      name: heading_step
      description: "90 deg heading change at 60 kt, 30 m altitude"
      duration_s: 37.0
      settle_time_s: 5.0
      waypoints_n_m: [-600.0, -300.0, -80.0, 0.0, 0.0, 0.0]
      waypoints_e_m: [0.0, 0.0, 0.0, 80.0, 300.0, 600.0]
      waypoints_alt_m: [30.0, 30.0, 30.0, 30.0, 30.0, 30.0]
      speeds_kt: [60.0, 60.0, 60.0, 60.0, 60.0, 60.0]
      hold_heading_deg: 0.0
      initial_offset_ned_m: [0.0, 0.0, 0.0]

# MBB BO-105C in the TMAN form of Eqs. 26 and 28 (forces per unit mass, moments per
# unit inertia), NED/FRD signs, control derivatives per radian of blade angle.
# Hover column: Heffley et al., "A Compilation and Analysis of Helicopter Handling
# Qualities Data", NASA CR-3144 (1979), Table III-3, case 29, as read from a
# third-party transcription (not yet checked against the report itself).
# 100 kt and 200 kt columns and all control derivatives: ESTIMATES from first-order
# rotor theory (momentum + blade element, hingeless-rotor flap stiffness, BO-105
# geometry); they reproduce the published hover Zw, Lp, Mq, Nr within 3-6 %.
# 200 kt is beyond the BO-105's envelope: a generic high-speed helicopter.
# Controls are deviations from the hover-trim blade angles (trim_deg).
heli_plant:
  ros__parameters:
    vehicle:
      name: bo105
      gravity_mps2: 9.80665
      schedule_speeds_kt: [0.0, 100.0, 200.0]
      derivatives:
        Xu:
          values: [-0.0166, -0.042, -0.084]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Yv:
          values: [-0.0320, -0.10, -0.20]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Zw:
          values: [-0.3317, -0.80, -0.87]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Z_delta_c:
          values: [-92.6, -126.0, -170.0]
          unit: m/s^2/rad
          source: "estimate at all speeds (first-order rotor theory)"
        Lp:
          values: [-9.2439, -9.2, -9.2]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Lv:
          values: [-0.2075, -0.25, -0.30]
          unit: rad/(m s)
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        L_delta_a:
          values: [133.0, 133.0, 140.0]
          unit: rad/s^2/rad
          source: "estimate at all speeds (first-order rotor theory)"
        Mq:
          values: [-3.3972, -3.94, -4.47]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Mu:
          values: [0.0663, 0.066, 0.066]
          unit: rad/(m s)
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        M_delta_e:
          values: [49.0, 49.0, 52.0]
          unit: rad/s^2/rad
          source: "estimate at all speeds (first-order rotor theory)"
        Nr:
          values: [-0.3270, -0.78, -0.91]
          unit: 1/s
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Nv:
          values: [0.0325, 0.13, 0.15]
          unit: rad/(m s)
          source: "hover: NASA CR-3144 Tab. III-3 case 29 (transcription); 100/200 kt: estimate"
        Np:
          values: [0.0, 0.0, 0.0]
          unit: 1/s
          source: "~0 in the data set (Ixz = 0), all speeds"
        N_delta_r:
          values: [15.2, 20.9, 29.6]
          unit: rad/s^2/rad
          source: "estimate at all speeds (first-order rotor theory)"
      engine_time_constant_s: 0.1
      engine_source: "assumed (TMAN has a first-order engine; its constant is not public)"
      controls:
        lateral_cyclic:
          trim_deg: 0.0
          min_deg: -10.0
          max_deg: 10.0
          rate_max_dps: 100.0
          source: "travel and rate: estimate (shared/data), gearing not yet read from the report"
        longitudinal_cyclic:
          trim_deg: 0.0
          min_deg: -10.0
          max_deg: 10.0
          rate_max_dps: 100.0
          source: "travel and rate: estimate (shared/data), gearing not yet read from the report"
        collective:
          trim_deg: 14.32
          min_deg: 0.0
          max_deg: 20.0
          rate_max_dps: 40.0
          source: "trim: NASA CR-3144 case 29; travel and rate: estimate (shared/data)"
        pedal:
          trim_deg: 10.17
          min_deg: -4.83
          max_deg: 25.17
          rate_max_dps: 100.0
          source: "trim: NASA CR-3144 case 29; travel +/-15 deg about trim and rate: estimate"

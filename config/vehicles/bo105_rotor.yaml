# MBB BO-105C for the rotor plant (heli_plant.rotor): the TMAN vehicle of bo105.yaml
# (an identical copy of its `vehicle:` keys: the controllers' mapping, the travel and rate
# limits and the hover-trim blade angles the controls are deviations from), a `trim:`
# schedule for that mapping, plus `model: rotor` and the physical data of the rotor model
# in `rotor:`.
# Every rotor entry is {value, source}. "Padfield Tab. 4A.1" is the Bo105 configuration
# table of Padfield, Helicopter Flight Dynamics (2nd ed., 2007, Appendix 4A), AS RECALLED
# (not re-read from the book for this file: check before relying on a digit); the
# inertias agree with a public compilation citing it. "estimate" says how it was made.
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
        # Cyclic cross-coupling (not in bo105.yaml, optional in a vehicle file): the rotor
        # model's quasi-static derivatives (heli_plant.rotor.linearize about its trim,
        # rotor states residualised), rounded to 0.1.
        L_delta_e:
          values: [-66.1, -64.5, -61.1]
          unit: rad/s^2/rad
          source: "the rotor section's quasi-static derivative at 0, 100, 200 kt (its flapping lags the cyclic by less than 90 deg)"
        M_delta_a:
          values: [17.5, 18.1, 19.6]
          unit: rad/s^2/rad
          source: "the rotor section's quasi-static derivative at 0, 100, 200 kt"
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
      # The trim the controllers' TMAN mapping is expanded about (heli_common.tman): the
      # helicopter's trim as a flight-control design would take it from its simulation
      # model; the derivatives above stay bo105.yaml's, so the mapping still differs from
      # the plant in every derivative, in the rotor, servo and delay dynamics.
      trim:
        speeds_kt: [0, 10, 20, 30, 40, 50, 60, 80, 100, 120, 140, 150, 160]
        pitch_deg: [2.63, 2.53, 2.32, 2, 1.57, 1.03, 0.39, -1.15, -2.96, -4.92, -6.91, -7.87, -8.80]
        roll_deg: [-2.63, -2.52, -2.24, -1.93, -1.71, -1.60, -1.57, -1.73, -2.14, -2.81, -3.76, -4.33, -4.97]
        lateral_deg: [-0.21, -0.26, -0.28, -0.30, -0.32, -0.37, -0.42, -0.59, -0.84, -1.18, -1.63, -1.89, -2.18]
        longitudinal_deg: [0.51, 0.13, -0.22, -0.53, -0.81, -1.10, -1.41, -2.17, -3.24, -4.72, -6.70, -7.89, -9.19]
        collective_deg: [-0.15, -0.38, -0.97, -1.60, -2.05, -2.27, -2.31, -1.92, -0.95, 0.58, 2.65, 3.88, 5.21]
        pedal_deg: [1.93, 2.39, 3.61, 5.07, 6.15, 6.77, 7.08, 7.13, 6.67, 5.79, 4.50, 3.68, 2.76]
        source: "the rotor model's own trim (this file's rotor section), rounded to 0.01 deg: heli trim vehicles/bo105_rotor.yaml --yaml"
      model: rotor
      rotor:
        mass_kg: {value: 2200.0, source: "Padfield Tab. 4A.1 (Bo105 mass)"}
        ixx_kgm2: {value: 1433.0, source: "Padfield Tab. 4A.1; same in the compilation getStatInertiaMoments.m (cites Padfield 1996)"}
        iyy_kgm2: {value: 4973.0, source: "Padfield Tab. 4A.1; same in the compilation getStatInertiaMoments.m"}
        izz_kgm2: {value: 4099.0, source: "Padfield Tab. 4A.1; same in the compilation getStatInertiaMoments.m"}
        ixz_kgm2: {value: 660.0, source: "Padfield Tab. 4A.1 (sign as in Eq. 4: Ix p_dot - Ixz r_dot = ...)"}
        air_density_kgpm3: {value: 1.225, source: "ISA sea level"}
        radius_m: {value: 4.91, source: "Padfield Tab. 4A.1; NASA CR-3144 (same radius per the compilation)"}
        rotor_speed_radps: {value: 44.4, source: "Padfield Tab. 4A.1 (424 rpm; tip speed 218 m/s)"}
        blade_count: {value: 4, source: "Padfield Tab. 4A.1 (four-bladed hingeless rotor)"}
        chord_m: {value: 0.27, source: "Padfield Tab. 4A.1 (solidity 0.07)"}
        lift_slope_per_rad: {value: 6.113, source: "Padfield Tab. 4A.1 (a0)"}
        lock_number: {value: 5.087, source: "Padfield Tab. 4A.1 (gamma); gives I_beta = rho a c R^4 / gamma = 231 kg m^2 (table: 231.7)"}
        flap_frequency_ratio: {value: 1.1171, source: "Padfield Tab. 4A.1: lambda_beta^2 = 1.248 (K_beta = 113 330 N m/rad with I_beta 231.7); sqrt taken here"}
        twist_deg: {value: -8.0, source: "BO-105 blade linear twist -8 deg over the radius (DLR/ONERA HART literature, whose 40 %-scale rotor models the BO-105 blade)"}
        shaft_tilt_deg: {value: 3.0, source: "Padfield Tab. 4A.1 (gamma_s = 0.0524 rad forward)"}
        hub_height_m: {value: 1.48, source: "Padfield Tab. 4A.1 (h_R, hub above the cg)"}
        hub_forward_m: {value: 0.0, source: "estimate: cg under the hub (Padfield's x_cg = 0 as recalled)"}
        profile_drag_d0: {value: 0.0074, source: "Padfield Tab. 4A.1 (delta_0)"}
        profile_drag_d2: {value: 38.66, source: "Padfield Tab. 4A.1 (delta_2, delta = d0 + d2 C_T^2)"}
        tail_rotor_radius_m: {value: 0.95, source: "Padfield Tab. 4A.1 (R_T; 1.90 m diameter)"}
        tail_rotor_speed_radps: {value: 233.1, source: "Padfield Tab. 4A.1 (Omega_T; tip speed 221 m/s)"}
        tail_rotor_solidity: {value: 0.12, source: "Padfield Tab. 4A.1 (s_T)"}
        tail_rotor_lift_slope_per_rad: {value: 5.7, source: "Padfield Tab. 4A.1 (a0_T)"}
        tail_rotor_profile_drag: {value: 0.008, source: "Padfield Tab. 4A.1 (delta_T)"}
        tail_rotor_arm_m: {value: 6.0, source: "Padfield Tab. 4A.1 (l_T, hub aft of the cg)"}
        tail_rotor_height_m: {value: 1.72, source: "Padfield Tab. 4A.1 (h_T, above the cg) as recalled; estimate otherwise (top of the fin)"}
        flat_plate_area_m2: {value: 1.3, source: "estimate: typical of a light twin (1.0-1.6 m^2); gives ~2.1 kN of drag at 100 kt and ~3.1 deg of trim nose-down pitch there"}
        tailplane_area_m2: {value: 0.803, source: "Padfield Tab. 4A.1 (S_tp) as recalled; estimate"}
        tailplane_lift_slope_per_rad: {value: 4.0, source: "estimate: low-aspect-ratio surface with end plates (about 2 pi A / (A + 2), A ~ 4)"}
        tailplane_arm_m: {value: 4.56, source: "Padfield Tab. 4A.1 (l_tp) as recalled; estimate"}
        tailplane_incidence_deg: {value: 0.0, source: "estimate: no published incidence found; zero"}
        fin_area_m2: {value: 0.805, source: "Padfield Tab. 4A.1 (S_fn) as recalled; estimate"}
        fin_lift_slope_per_rad: {value: 3.0, source: "estimate: low-aspect-ratio fin, partly blanked by the tail rotor"}
        fin_arm_m: {value: 5.42, source: "Padfield Tab. 4A.1 (l_fn) as recalled; estimate"}
        fin_height_m: {value: 1.0, source: "estimate: fin centre of pressure about 1 m above the cg"}
        tail_surface_cl_max: {value: 1.0, source: "estimate: stall of a low-aspect-ratio surface"}
        servo_natural_frequency_radps: {value: 60.0, source: "estimate: hydraulic main-rotor actuators of about 10 Hz bandwidth (no BO-105 actuator data found)"}
        servo_damping: {value: 0.7, source: "estimate: a well-damped second-order servo"}
        transport_delay_s: {value: 0.02, source: "estimate: control-path (computing and data-link) delay; 4 steps at 200 Hz, 2 at 100 Hz"}
        skid_height_m: {value: 1.3, source: "estimate: overall height about 3.0 m (manufacturer data) less ~0.2 m above the hub less the hub height 1.48 m above the cg"}

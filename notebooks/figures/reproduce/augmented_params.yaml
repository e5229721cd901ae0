# VELOCE parameter file for veloce_pin. Units in the key names; source after '#'.
# ASSUMED = not published in Saied et al. (IROS 2018); replace with your robot's values.
geometry:
  base_radius_m: 0.2  # [m] ASSUMED: not published
  actuator_azimuth_deg: [0.0, 90.0, 180.0, 270.0]  # [deg] ASSUMED: not published
  rear_arm_length_m: 0.3  # [m] ASSUMED: not published
  forearm_length_m: 0.7  # [m] ASSUMED: not published
  forearm_spacing_m: 0.06  # [m] ASSUMED: not published
  plate_radius_m: 0.06  # [m] ASSUMED: not published
  plate_half_offset_m: 0.02  # [m] ASSUMED: not published
  screw_lead_m: 0.05  # [m/turn] ASSUMED: not published
  tool_length_m: 0.05  # [m] ASSUMED: not published
  lower_half_chains: [2, 4]  # [-] ASSUMED: not published (Par4/Heli4-class choice)
inertia:
  rear_arm_mass_kg: 0.28  # [kg] ASSUMED: consistent with the published 0.0085 kg m^2
  rear_arm_com_m: 0.15  # [m] ASSUMED: not published
  rear_arm_inertia_kgm2: 0.0085  # [kg m^2] published: Sec. V-A
  forearm_rod_mass_kg: 0.05  # [kg] ASSUMED: not published
  plate_upper_mass_kg: 0.2  # [kg] ASSUMED: not published
  plate_lower_mass_kg: 0.2  # [kg] ASSUMED: not published
  tool_mass_kg: 0.05  # [kg] ASSUMED: not published
  tool_inertia_kgm2: 0.0001  # [kg m^2] ASSUMED: not published
  payload_kg: 0.0  # [kg] published: scenario 2 uses 0.2 kg (Sec. V-D); 0 by default
  gravity_m_s2: 9.81  # [m/s^2] published: Sec. II-C
actuator:
  rotor_inertia_kgm2: 0.0041  # [kg m^2] published: Sec. V-A
  total_inertia_as_published_kgm2: 0.0126  # [kg m^2] published: Sec. V-A (rotor + rear arm)
  damping_Nms_rad: 0.0024  # [N m s/rad] published: Sec. V-A
  peak_torque_Nm: 127.0  # [N m] published: Sec. V
  max_speed_rpm: 550.0  # [rpm] published: Sec. V
  encoder_pulses_per_rev: 5000  # [pulses/rev] published: Sec. V
friction:
  coulomb_Nm: [0.3021437522023852, 0.8873965301714618, 0.05824122215369054, 0.7063869341407422]  # [N m] published: Table I
  viscous_Nms_rad: [0.12055669496941734, 0.22741413996747747, 0.23307206866645208, 0.32750962599536465]  # [N m s/rad] published: Table I, except joint III: ASSUMED +0.2354 (Table I's -0.2354 is non-physical)
  offset_Nm: [0.18081698156457754, -0.5821408695541198, 0.31865124985806886, -0.5867634006305041]  # [N m] published: Table I
  coulomb_smoothing_rad_s: 0.0  # [rad/s] ASSUMED: exact sign by default
  stribeck_extra_Nm: [0.0, 0.0, 0.0, 0.0]  # [N m] ASSUMED: 0 (not in eq. (10)); set by diagnosis
  stribeck_velocity_rad_s: [0.1, 0.1, 0.1, 0.1]  # [rad/s] ASSUMED: not published
model_terms:
  arm_inertia_extra_kgm2: [0.0, 0.0, 0.0, 0.0]  # [kg m^2] ASSUMED: 0; set by identification / diagnosis
  arm_first_moment_extra_kgm: [0.0, 0.0, 0.0, 0.0]  # [kg m] ASSUMED: 0; set by identification / diagnosis
  torque_gain: [1.0, 1.0, 1.0, 1.0]  # [-] ASSUMED: 1 (ideal drive); set by diagnosis
  ripple_amplitude_Nm: [0.0, 0.0, 0.0, 0.0]  # [N m] ASSUMED: 0; set by diagnosis
  ripple_period_rad: [0.12566370614359174, 0.12566370614359174, 0.12566370614359174, 0.12566370614359174]  # [rad] ASSUMED: 2 pi / 50
control:
  kp_Nm_rad: 4000.0  # [N m/rad] published: Sec. V
  kv_Nms_rad: 6.0  # [N m s/rad] published: Sec. V
  period_s: 0.001  # [s] ASSUMED: not published

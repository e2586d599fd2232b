# joint_estimator node (softinduct_ros/nodes/joint_estimator.py): -> /joint_states, /joint_estimate.
# ros2 run softinduct_ros joint_estimator --ros-args --params-file config/joint_estimator.yaml
# Bellows mode needs the models.* parameters written by:
#   softinduct calibrate BAG --preset bellows-orientation -o FILE.yaml (pass both params files).
joint_estimator:
  ros__parameters:
    mode: revolute              # revolute | continuum | continuum_inductance | bellows
    joint_names: []             # [] -> [position] (bellows: [u, v])
    input_names: []             # [] -> [muscle_1, muscle_2] (bellows: [L_1a, L_2a, L_3b, L_4b])
    pressure_timeout_s: 0.5     # revolute: older /pressures are not used [s]
    # Input filter (Ch V: 3rd-order 10 Hz Butterworth on inductance)
    butterworth: false
    butterworth_order: 3
    butterworth_cutoff_hz: 10.0
    sample_rate_hz: 1000.0      # nominal input rate the filter is designed for [Hz]
    # Rates: moving_average (5 samples, Ch V), regression (10 samples, Ch VI) or kalman
    rate_method: moving_average
    rate_window: 5
    kalman_measurement_std_rad: 0.008727   # 0.5 deg
    kalman_acceleration_psd: 10.0          # [(rad/s^2)^2/Hz]
    # Redundant-sensor fault detection (seed 7.2; revolute and continuum)
    fault_detection: true
    fault_threshold_rad: 0.08727           # 5 deg
    fault_persistence_s: 0.1
    fault_recovery_s: 1.0
    fault_min_pressure_pa: 80000.0         # revolute: judge only with both muscles pressurised (taut cables)
    # Revolute joint (Tables 5.1, 5.2; r = 25.4 mm)
    neutral_length_m: [0.236179, 0.241642]
    compliance_m_per_n: [5.47e-05, 0.00011]
    pulley_radius_m: 0.0254
    compensate: true
    extended_length_m: [0.29, 0.29]
    force_p00_n: [-24.312, -37.934]
    force_p10_n_per_pa: [0.00051876, 0.00078898]
    force_p01_n: [-33.769, -200.03]
    force_p11_n_per_pa: [-0.0014295, -0.0025037]
    force_p02_n: [-285.66, 494.79]
    # Continuum manipulator (Eq 5.10 geometry; Eq 5.11 = Table 5.5 in rad/H, rad)
    spine_length_m: 0.29
    actuator_diameters_m: [0.02, 0.02]
    continuum_coefficients: [557283.63, -787318.03, 1.3453]
    continuum_min_inductance_h: [2.9e-06, 2.9e-06]
    continuum_max_inductance_h: [6.9e-06, 6.9e-06]
    # Bellows joint
    cable_length_m: 0.197
    range_margin_fraction: 0.05
    # header-stamp freshness (node clock; /clock under use_sim_time): older or future input is rejected
    max_stamp_age_s: 0.5            # oldest accepted input stamp [s] (0: no age check)
    max_future_stamp_s: 0.05        # most a stamp may be ahead of the node clock [s] (0: no check)

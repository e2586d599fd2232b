# controller node. Structural parameters are read-only; gains and limits can be changed at
# runtime (softinduct param set /controller revolute.kp 20.0): an invalid value is refused with
# the control core's reason and nothing changes.
controller:
  ros__parameters:
    mode: revolute_joint              # revolute_pid | revolute_joint | continuum_rate | continuum_feedforward | bellows_rate
    feedback: estimate                # estimate | ground_truth (/sim/ground_truth, used as an encoder)
    estimate_message: joint_estimate  # /joint_estimate (JointEstimate) | joint_state (/joint_states)
    actuator_names: []                # empty: muscle_1, muscle_2 (bellows: bellows_1..4)
    joint_names: []                   # reference and estimate joints; empty: the first position(s) of each message
    ground_truth_names: []            # feedback ground_truth: the instrument (alpha_encoder; u_imu, v_imu); empty: joint_names
    lengths_topic: /actuator_lengths
    rate_hz: 250.0                    # 0: one cycle per feedback message
    stale_after_s: 0.1
    on_stale: fallback                # fallback (invalid_input policy) | silence (pneumatics watchdog)
    invalid_input: hold               # hold | neutral | vent
    invalid_hold_limit_s: 1.0         # hold at most this long [s], then the neutral command (1e9: hold for good)
    diagnostics_period_s: 0.5
    # Revolute joint, Table 5.3: Smart Braid feedback (revolute.k*) and encoder feedback (revolute.encoder_k*)
    revolute.kp: 18.15
    revolute.ki: 52.27
    revolute.kd: 4.16
    revolute.encoder_kp: 19.8
    revolute.encoder_ki: 74.05
    revolute.encoder_kd: 3.4
    revolute.joint_gain_scale: 0.7    # revolute_joint: factor on those gains (tuned; 1.0 limit-cycles in simulation)
    revolute.integral_limit_n: 50.0
    revolute.max_force_n: 500.0
    revolute.preload_n: 10.0
    revolute.preload_ki: 2.0
    revolute.preload_integral_limit_n: 20.0
    revolute.neutral_length_m: [0.23618, 0.24164]
    revolute.pulley_radius_m: 0.0254
    revolute.compliance_m_per_n: [0.0000547, 0.000110]
    revolute.derivative_window: 5
    revolute.max_pressure_pa: 310000.0
    # Eq 5.5 per muscle, inverted for the pressures: the joint_estimator's names and values
    # (Table 5.2 here; a fitted calibration sets both nodes, e.g. config/experiments/revolute.yaml)
    extended_length_m: [0.29, 0.29]
    force_p00_n: [-24.312, -37.934]
    force_p10_n_per_pa: [0.00051876, 0.00078898]
    force_p01_n: [-33.769, -200.03]
    force_p11_n_per_pa: [-0.0014295, -0.0025037]
    force_p02_n: [-285.66, 494.79]
    # Continuum manipulator, §5.3 / Table 5.4
    continuum.rate_gain_per_s: 5.0
    continuum.angle_per_pressure_rad_per_pa: 1.0419616e-05   # 597 deg/MPa
    continuum.angle_offset_rad: 0.0602139                    # 3.45 deg
    continuum.base_pressure_pa: 50000.0
    continuum.max_pressure_pa: 200000.0
    # Bellows joint, §6.4.3 (kd 0.1 for the 9 kg load)
    bellows.pressure_per_angle_pa_per_rad: 84000.0
    bellows.kp_per_s: 2.0
    bellows.kd: 0.0
    bellows.derivative_window: 10
    bellows.base_pressure_pa: 200000.0
    bellows.max_pressure_pa: 410000.0
    # header-stamp freshness of the feedback (node clock; /clock under use_sim_time): older or future
    # feedback is rejected, and a controller whose feedback stopped keeps stamping its set-points
    # with the last feedback stamp, so the pneumatics rejects them after its own max_stamp_age_s
    max_stamp_age_s: 0.5            # oldest accepted feedback stamp [s] (0: no age check)
    max_future_stamp_s: 0.05        # most a stamp may be ahead of the node clock [s] (0: no check)

# controller node. Structural parameters are read-only; gains and limits can be changed at
# runtime (softinduct param set /controller revolute.kp 20.0): an invalid value is refused with
# the control core's reason and nothing changes.
controller:
  ros__parameters:
    mode: revolute_joint              # revolute_pid | revolute_joint | continuum_rate | continuum_feedforward | bellows_rate
    feedback: estimate                # estimate | ground_truth (/sim/ground_truth, used as an encoder)
    estimate_message: joint_estimate  # /joint_estimate (JointEstimate) | joint_state (/joint_states)
    actuator_names: []                # empty: muscle_1, muscle_2 (bellows: bellows_1..4)
    joint_names: []                   # empty: the first position(s) of each message
    lengths_topic: /actuator_lengths
    rate_hz: 250.0                    # 0: one cycle per feedback message
    stale_after_s: 0.1
    on_stale: fallback                # fallback (invalid_input policy) | silence (pneumatics watchdog)
    invalid_input: hold               # hold | neutral | vent
    diagnostics_period_s: 0.5
    # Revolute joint, Table 5.3 (Smart Braid feedback); encoder: kp 19.80, ki 74.05, kd 3.4
    revolute.kp: 18.15
    revolute.ki: 52.27
    revolute.kd: 4.16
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

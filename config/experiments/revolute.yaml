# softinduct simulate revolute --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 0.000737897
# verification angle_rms_rad: 0.00896855
# verification force_rms_n: 2.37926
# revolute gains are not set here: the loop uses Table 5.3 by feedback type (Smart Braid kp 18.15, ki 52.27, kd 4.16; encoder 19.80, 74.05, 3.4) and JOINT_GAIN_SCALE x those for revolute_joint; add revolute.kp/ki/kd to override
joint_estimator:
  ros__parameters:
    joint_names: []
    butterworth: true
    sample_rate_hz: 1000.0
    rate_method: moving_average
    rate_window: 5
    mode: revolute
    neutral_length_m:
    - 0.2602360456432129
    - 0.26036016125360295
    compliance_m_per_n:
    - 3.097140289207162e-05
    - 8.985828582311983e-05
    pulley_radius_m: 0.0254
    extended_length_m:
    - 0.29
    - 0.29
    force_p00_n:
    - -30.772943039953155
    - -46.61139582149957
    force_p10_n_per_pa:
    - 0.000569349784357577
    - 0.0007989252968490678
    force_p01_n:
    - 23.780900982175215
    - 90.25142053921765
    force_p11_n_per_pa:
    - -0.002348428663024039
    - -0.003669648082854665
    force_p02_n:
    - 532.3651708355859
    - 700.4826699085961
controller:
  ros__parameters:
    mode: revolute_pid
    rate_hz: 250.0
    revolute:
      integral_limit_n: 50.0
      preload_n: 10.0
      preload_ki: 2.0
      preload_integral_limit_n: 20.0
      neutral_length_m:
      - 0.2602360456432129
      - 0.26036016125360295
      compliance_m_per_n:
      - 3.097140289207162e-05
      - 8.985828582311983e-05
pneumatics:
  ros__parameters:
    actuator_names:
    - muscle_1
    - muscle_2
    max_pressure_pa:
    - 310000.0
    - 310000.0
    rate_hz: 250.0
calibration:
  ros__parameters:
    channel_names:
    - muscle_1
    - muscle_2
    actuator_names:
    - muscle_1
    - muscle_2
    slope_m_per_h:
    - -16953.955701629246
    - -16954.93434419309
    offset_m:
    - 0.34876595402333754
    - 0.3487517092409192
    min_inductance_h:
    - 3.2563260543566643e-06
    - 3.1696252902590732e-06
    max_inductance_h:
    - 7.662002803097624e-06
    - 7.3999232712315385e-06
    range_margin_fraction: 0.02

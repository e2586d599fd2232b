# softinduct simulate revolute --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 0.000524833
# verification angle_rms_rad: 0.00858862
# verification force_rms_n: 2.37926
# revolute gains are not set here: the loop uses Table 5.3 by feedback type (Smart Braid kp 18.15, ki 52.27, kd 4.16; encoder 19.80, 74.05, 3.4) and JOINT_GAIN_SCALE x those for revolute_joint; add revolute.kp/ki/kd to override
joint_estimator:
  ros__parameters:
    butterworth: true
    compliance_m_per_n:
    - 3.01208270295799e-05
    - 9.074234869686373e-05
    extended_length_m:
    - 0.29
    - 0.29
    force_p00_n:
    - -30.783780511906357
    - -46.730180189218025
    force_p01_n:
    - 23.175637024707907
    - 88.72752844958968
    force_p02_n:
    - 527.1214084746036
    - 705.869640383994
    force_p10_n_per_pa:
    - 0.000570431161196201
    - 0.0008038054746902329
    force_p11_n_per_pa:
    - -0.00233683410604792
    - -0.003683731532604898
    joint_names: []
    mode: revolute
    neutral_length_m:
    - 0.2599316414754931
    - 0.26013266800734347
    pulley_radius_m: 0.0254
    rate_method: moving_average
    rate_window: 5
    sample_rate_hz: 1000.0
controller:
  ros__parameters:
    extended_length_m:
    - 0.29
    - 0.29
    force_p00_n:
    - -30.783780511906357
    - -46.730180189218025
    force_p01_n:
    - 23.175637024707907
    - 88.72752844958968
    force_p02_n:
    - 527.1214084746036
    - 705.869640383994
    force_p10_n_per_pa:
    - 0.000570431161196201
    - 0.0008038054746902329
    force_p11_n_per_pa:
    - -0.00233683410604792
    - -0.003683731532604898
    mode: revolute_pid
    rate_hz: 250.0
    revolute:
      compliance_m_per_n:
      - 3.01208270295799e-05
      - 9.074234869686373e-05
      integral_limit_n: 50.0
      neutral_length_m:
      - 0.2599316414754931
      - 0.26013266800734347
      preload_integral_limit_n: 20.0
      preload_ki: 2.0
      preload_n: 10.0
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
    actuator_names:
    - muscle_1
    - muscle_2
    channel_names:
    - muscle_1
    - muscle_2
    max_inductance_h:
    - 7.662002803097624e-06
    - 7.3999232712315385e-06
    min_inductance_h:
    - 3.2563260543566643e-06
    - 3.1696252902590732e-06
    offset_m:
    - 0.3489233318697268
    - 0.34814290311622664
    range_margin_fraction: 0.02
    slope_m_per_h:
    - -17038.075325202182
    - -16890.11312588729

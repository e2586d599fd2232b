# softinduct simulate continuum --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 8.03405e-05
# verification angle_rms_rad: 0.000401855
# continuum: seed k_c; a_cp, b_cp fitted (Eq 5.13)
joint_estimator:
  ros__parameters:
    joint_names: []
    sample_rate_hz: 250.0
    mode: continuum_inductance
    input_names:
    - muscle_1
    - muscle_2
    continuum_coefficients:
    - 1099985.2647036796
    - -1173130.1724892666
    - 0.25866487198846766
    continuum_min_inductance_h:
    - 3.0735793382566564e-06
    - 3.203414257754922e-06
    continuum_max_inductance_h:
    - 3.875056905678622e-06
    - 4.013353928899695e-06
controller:
  ros__parameters:
    mode: continuum_rate
    rate_hz: 250.0
    continuum:
      rate_gain_per_s: 5.0
      angle_per_pressure_rad_per_pa: 1.0102238309177753e-05
      angle_offset_rad: -0.06806743580261172
pneumatics:
  ros__parameters:
    actuator_names:
    - muscle_1
    - muscle_2
    max_pressure_pa:
    - 200000.0
    - 200000.0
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
    - -19136.596762332447
    - -18941.344123648138
    offset_m:
    - 0.35770539587919403
    - 0.3570123882486067
    min_inductance_h:
    - 3.0735793382566564e-06
    - 3.203414257754922e-06
    max_inductance_h:
    - 3.875056905678622e-06
    - 4.013353928899695e-06
    range_margin_fraction: 0.02

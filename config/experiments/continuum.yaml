# softinduct simulate continuum --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 5.68843e-05
# verification angle_rms_rad: 0.000434253
# continuum: seed k_c; a_cp, b_cp fitted (Eq 5.13)
joint_estimator:
  ros__parameters:
    continuum_coefficients:
    - 793064.529240546
    - -1022930.0900080913
    - 0.7015290262891082
    continuum_max_inductance_h:
    - 3.4691016191711464e-06
    - 3.634685430951108e-06
    continuum_min_inductance_h:
    - 2.455642949499674e-06
    - 2.6289262999175215e-06
    input_names:
    - muscle_1
    - muscle_2
    joint_names: []
    mode: continuum_inductance
    sample_rate_hz: 250.0
controller:
  ros__parameters:
    continuum:
      angle_offset_rad: -0.06806743580261172
      angle_per_pressure_rad_per_pa: 1.0102238309177753e-05
      rate_gain_per_s: 5.0
    mode: continuum_rate
    rate_hz: 250.0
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
    actuator_names:
    - muscle_1
    - muscle_2
    channel_names:
    - muscle_1
    - muscle_2
    max_inductance_h:
    - 3.4691016191711464e-06
    - 3.634685430951108e-06
    min_inductance_h:
    - 2.455642949499674e-06
    - 2.6289262999175215e-06
    offset_m:
    - 0.3361933822766286
    - 0.3365398960685793
    range_margin_fraction: 0.02
    slope_m_per_h:
    - -15145.3208604654
    - -15256.852071511486

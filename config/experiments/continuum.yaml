# softinduct simulate continuum --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 5.81579e-05
# verification angle_rms_rad: 0.000500766
# continuum: seed k_c; a_cp, b_cp fitted (Eq 5.13)
joint_estimator:
  ros__parameters:
    continuum_coefficients:
    - 780226.6171828655
    - -1036245.4157495728
    - 0.7813164681843986
    continuum_max_inductance_h:
    - 3.437256926175869e-06
    - 3.6132998670434145e-06
    continuum_min_inductance_h:
    - 2.478209266934167e-06
    - 2.661910073014734e-06
    input_names:
    - muscle_1
    - muscle_2
    joint_names: []
    mode: continuum_inductance
    sample_rate_hz: 250.0
controller:
  ros__parameters:
    continuum:
      angle_offset_rad: -0.11239508146894252
      angle_per_pressure_rad_per_pa: 1.0403286384560011e-05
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
    - 3.437256926175869e-06
    - 3.6132998670434145e-06
    min_inductance_h:
    - 2.478209266934167e-06
    - 2.661910073014734e-06
    offset_m:
    - 0.33618952223307647
    - 0.33655804949668516
    range_margin_fraction: 0.02
    slope_m_per_h:
    - -15144.632340712362
    - -15263.186896157928

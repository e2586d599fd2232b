# softinduct simulate revolute --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification length_rms_m: 0.00028831
# verification angle_rms_rad: 0.00641484
# verification force_rms_n: 2.36601
# revolute gains are not set here: the loop uses Table 5.3 by feedback type (Smart Braid kp 18.15, ki 52.27, kd 4.16; encoder 19.80, 74.05, 3.4) and JOINT_GAIN_SCALE x those for revolute_joint; add revolute.kp/ki/kd to override
joint_estimator:
  ros__parameters:
    butterworth: true
    compliance_m_per_n:
    - 4.0780886120879e-05
    - 9.836593545470759e-05
    extended_length_m:
    - 0.29
    - 0.29
    force_p00_n:
    - -31.79004539652728
    - -48.34378046455395
    force_p01_n:
    - 36.353496066152644
    - 107.31063559083368
    force_p02_n:
    - 490.72757044112325
    - 659.9447180269935
    force_p10_n_per_pa:
    - 0.0005751069190242068
    - 0.000812245548589421
    force_p11_n_per_pa:
    - -0.0023731779716856484
    - -0.0037431995379389777
    joint_names: []
    mode: revolute
    neutral_length_m:
    - 0.26041957344172606
    - 0.2605093030014813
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
    - -31.79004539652728
    - -48.34378046455395
    force_p01_n:
    - 36.353496066152644
    - 107.31063559083368
    force_p02_n:
    - 490.72757044112325
    - 659.9447180269935
    force_p10_n_per_pa:
    - 0.0005751069190242068
    - 0.000812245548589421
    force_p11_n_per_pa:
    - -0.0023731779716856484
    - -0.0037431995379389777
    mode: revolute_pid
    rate_hz: 250.0
    revolute:
      compliance_m_per_n:
      - 4.0780886120879e-05
      - 9.836593545470759e-05
      integral_limit_n: 50.0
      neutral_length_m:
      - 0.26041957344172606
      - 0.2605093030014813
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
    - 7.706762802887103e-06
    - 7.423050298266466e-06
    min_inductance_h:
    - 2.6980964277713365e-06
    - 2.5841485524786303e-06
    offset_m:
    - 0.3356426663171377
    - 0.3352935208942922
    range_margin_fraction: 0.02
    slope_m_per_h:
    - -15088.28082225113
    - -15020.464800527137

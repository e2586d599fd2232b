# softinduct simulate bellows --calibrate-to (seed 0): fitted on the simulated calibration sweep, verified on the verification sweep (seed 1).
# verification tip_orientation_rms_rad: 0.00133308
# verification invalid_fraction: 5.55864e-05
# bellows: seed a_p, k_p; k_d is 0 (0 kg) or 0.1 (9 kg) by load case unless bellows.kd is set
joint_estimator:
  ros__parameters:
    cable_length_m: 0.197
    input_names:
    - L_1a
    - L_2a
    - L_3b
    - L_4b
    joint_names:
    - u
    - v
    mode: bellows
    models:
      u_a:
        coefficients:
        - -0.22771114664063108
        - -0.6191713898787949
        - 0.011000734425478269
        - 0.1955075407690032
        - 0.002916089232707634
        - 0.010444806028213353
        - -0.06626070294301219
        - -0.0008293366810091418
        - 0.004085351036967292
        - -0.010224099830104734
        - 0.02336503316911522
        - 0.00018905048168944762
        - -1.9424937792343867e-05
        - -0.003276565719812799
        - 0.0049654626641570995
        input_max:
        - 1.5080003629823031e-05
        - 1.5084197769284956e-05
        input_min:
        - 9.64639568697086e-06
        - 9.645849441033217e-06
        input_names:
        - L_2a
        - L_1a
        input_offset:
        - 1.2363199658396946e-05
        - 1.2365023605159087e-05
        input_scale:
        - 2.7168039714260856e-06
        - 2.719174164125869e-06
        input_units:
        - H
        - H
        kind: poly4_2d
        n_samples: 65990
        r_squared: 0.9999690993406355
        residual_rms: 0.002194172839488553
        target_name: u_a
        target_unit: rad
      u_b:
        coefficients:
        - 0.18293253926944014
        - 0.5686489825785082
        - -0.007866576529025785
        - -0.16094046306432624
        - -0.0018791831834723373
        - -0.009500119916635711
        - 0.04792138680486129
        - 0.0006417478679204774
        - -0.0031724302354963255
        - 0.007332875996788589
        - -0.01474425306212948
        - -4.57138183531562e-05
        - 0.00011520054898153965
        - 0.0019870924189748437
        - -0.003032861345955201
        input_max:
        - 1.4548170690273189e-05
        - 1.454828451240343e-05
        input_min:
        - 9.788429450303554e-06
        - 9.78767187636868e-06
        input_names:
        - L_4b
        - L_3b
        input_offset:
        - 1.2168300070288371e-05
        - 1.2167978194386054e-05
        input_scale:
        - 2.3798706199848174e-06
        - 2.3803063180173753e-06
        input_units:
        - H
        - H
        kind: poly4_2d
        n_samples: 65990
        r_squared: 0.9999648623245885
        residual_rms: 0.0021173308499514002
        target_name: u_b
        target_unit: rad
      v_a:
        coefficients:
        - 0.22817048569685938
        - 0.6194341518737896
        - -0.011025910229936368
        - -0.1957222148927768
        - -0.0029529558563180847
        - -0.01059555710976823
        - 0.06649411231530582
        - 0.0008690657717818714
        - -0.004186462306451697
        - 0.010207688418125162
        - -0.023324331116601524
        - -5.466062056532333e-05
        - -0.0002681918963814178
        - 0.0032933481167322473
        - -0.004871377565552412
        input_max:
        - 1.5084197769284956e-05
        - 1.5080003629823031e-05
        input_min:
        - 9.645849441033217e-06
        - 9.64639568697086e-06
        input_names:
        - L_1a
        - L_2a
        input_offset:
        - 1.2365023605159087e-05
        - 1.2363199658396946e-05
        input_scale:
        - 2.719174164125869e-06
        - 2.7168039714260856e-06
        input_units:
        - H
        - H
        kind: poly4_2d
        n_samples: 65990
        r_squared: 0.9999691076024301
        residual_rms: 0.002177046775268359
        target_name: v_a
        target_unit: rad
      v_b:
        coefficients:
        - -0.18289766521074347
        - -0.5687049413202969
        - 0.00794027674720771
        - 0.1612744091802333
        - 0.0019132347267535362
        - 0.009382165218211874
        - -0.048108894501126355
        - -0.0005546591714346025
        - 0.0031883422786567928
        - -0.007457859091230289
        - 0.014418324734484261
        - 8.773464625831509e-05
        - 2.7614952991808667e-05
        - -0.002098142254679652
        - 0.0032689418477689323
        input_max:
        - 1.454828451240343e-05
        - 1.4548170690273189e-05
        input_min:
        - 9.78767187636868e-06
        - 9.788429450303554e-06
        input_names:
        - L_3b
        - L_4b
        input_offset:
        - 1.2167978194386054e-05
        - 1.2168300070288371e-05
        input_scale:
        - 2.3803063180173753e-06
        - 2.3798706199848174e-06
        input_units:
        - H
        - H
        kind: poly4_2d
        n_samples: 65990
        r_squared: 0.999964371823931
        residual_rms: 0.002115412973889837
        target_name: v_b
        target_unit: rad
    range_margin_fraction: 0.05
    rate_method: regression
    rate_window: 10
    sample_rate_hz: 250.0
controller:
  ros__parameters:
    actuator_names:
    - bellows_1
    - bellows_2
    - bellows_3
    - bellows_4
    bellows:
      kp_per_s: 2.0
      pressure_per_angle_pa_per_rad: 84000.0
    mode: bellows_rate
    rate_hz: 66.66666666666667
pneumatics:
  ros__parameters:
    actuator_names:
    - bellows_1
    - bellows_2
    - bellows_3
    - bellows_4
    max_pressure_pa:
    - 410000.0
    - 410000.0
    - 410000.0
    - 410000.0
    rate_hz: 250.0

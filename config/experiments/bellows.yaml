# softinduct simulate bellows: fitted on the simulated calibration sweep (seed 0, all five masses, 66000 samples).
# NOT yet verified on the verification sweep (ran out of time); re-run: softinduct simulate bellows --calibrate-to FILE
# bellows: seed a_p, k_p; k_d is 0 (0 kg) or 0.1 (9 kg) by load case unless bellows.kd is set (fitted a_p on the 0 kg data: 0.0901 MPa/rad)
joint_estimator:
  ros__parameters:
    joint_names:
    - u
    - v
    sample_rate_hz: 250.0
    rate_method: regression
    rate_window: 10
    mode: bellows
    input_names:
    - L_1a
    - L_2a
    - L_3b
    - L_4b
    cable_length_m: 0.197
    range_margin_fraction: 0.05
    models:
      u_a:
        kind: poly4_2d
        coefficients:
        - -0.2140657042272342
        - -0.5860262793977458
        - 0.00964153565013487
        - 0.16935682879855238
        - -0.00022152236972206347
        - 0.008408563043451155
        - -0.06903846847137246
        - 0.000410170022696915
        - 0.0019286215388333457
        - -0.00950973872896196
        - 0.036807763119633574
        - 0.0008594864157542871
        - 0.004107703918483763
        - -0.00019397226333641652
        - 0.0040605559673255
        input_names:
        - L_2a
        - L_1a
        target_name: u_a
        input_units:
        - H
        - H
        target_unit: rad
        input_min:
        - 9.64639568697086e-06
        - 9.645849441033217e-06
        input_max:
        - 1.5080003629823031e-05
        - 1.5084197769284956e-05
        input_offset:
        - 1.2363199658396946e-05
        - 1.2365023605159087e-05
        input_scale:
        - 2.7168039714260856e-06
        - 2.719174164125869e-06
        r_squared: 0.9993036992871869
        residual_rms: 0.00991636366979964
        n_samples: 65990
      v_a:
        kind: poly4_2d
        coefficients:
        - 0.2145105733186409
        - 0.5862715688802853
        - -0.009629098458936983
        - -0.16979313297792487
        - 0.00017973163756997208
        - -0.00857255123409858
        - 0.06897548381297283
        - -6.771663898665261e-05
        - -0.0017756098660593274
        - 0.009246442801913553
        - -0.0365514643697839
        - -0.0007691817344065976
        - -0.004190671232062296
        - -9.577175085328809e-06
        - -0.0037118467151921624
        input_names:
        - L_1a
        - L_2a
        target_name: v_a
        input_units:
        - H
        - H
        target_unit: rad
        input_min:
        - 9.645849441033217e-06
        - 9.64639568697086e-06
        input_max:
        - 1.5084197769284956e-05
        - 1.5080003629823031e-05
        input_offset:
        - 1.2365023605159087e-05
        - 1.2363199658396946e-05
        input_scale:
        - 2.719174164125869e-06
        - 2.7168039714260856e-06
        r_squared: 0.9993000237065068
        residual_rms: 0.009865673703533428
        n_samples: 65990
      u_b:
        kind: poly4_2d
        coefficients:
        - 0.19759705723984056
        - 0.6057193293752987
        - -0.009258796648830432
        - -0.20347462960699522
        - -0.00830273433572171
        - -0.011243902070840783
        - 0.03789941547183771
        - 0.0022116084246899567
        - -0.007966550445547968
        - 0.007812440930754173
        - 0.015113227551658805
        - 0.002091763311966636
        - 0.0066124988639554285
        - 0.00841752254866365
        - -0.005942920792339773
        input_names:
        - L_4b
        - L_3b
        target_name: u_b
        input_units:
        - H
        - H
        target_unit: rad
        input_min:
        - 9.788429450303554e-06
        - 9.78767187636868e-06
        input_max:
        - 1.4548170690273189e-05
        - 1.454828451240343e-05
        input_offset:
        - 1.2168300070288371e-05
        - 1.2167978194386054e-05
        input_scale:
        - 2.3798706199848174e-06
        - 2.3803063180173753e-06
        r_squared: 0.999229073391959
        residual_rms: 0.01043423331030134
        n_samples: 65990
      v_b:
        kind: poly4_2d
        coefficients:
        - -0.1975971218794299
        - -0.605690161597503
        - 0.009327472001536219
        - 0.20347646380496814
        - 0.00877430591967887
        - 0.01116511699549507
        - -0.038163530023635234
        - -0.00244968078439477
        - 0.008055456135810091
        - -0.007884870112635278
        - -0.014757291957355827
        - -0.002468383599613276
        - -0.007543080042347405
        - -0.007985986394146393
        - 0.006098689602325699
        input_names:
        - L_3b
        - L_4b
        target_name: v_b
        input_units:
        - H
        - H
        target_unit: rad
        input_min:
        - 9.78767187636868e-06
        - 9.788429450303554e-06
        input_max:
        - 1.454828451240343e-05
        - 1.4548170690273189e-05
        input_offset:
        - 1.2167978194386054e-05
        - 1.2168300070288371e-05
        input_scale:
        - 2.3803063180173753e-06
        - 2.3798706199848174e-06
        r_squared: 0.9992247717580143
        residual_rms: 0.01038245062920246
        n_samples: 65990
controller:
  ros__parameters:
    mode: bellows_rate
    rate_hz: 66.66666666666667
    actuator_names:
    - bellows_1
    - bellows_2
    - bellows_3
    - bellows_4
    bellows:
      pressure_per_angle_pa_per_rad: 84000.0
      kp_per_s: 2.0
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

# plant_sim: simulated test bed of the seed (revolute | continuum | bellows).
# ros2 run softinduct_ros plant_sim --ros-args --params-file config/plant_sim.yaml
plant_sim:
  ros__parameters:
    model: revolute                 # revolute (Ch V §5.2) | continuum (§5.3) | bellows (Ch VI)
    seed: 0
    integration_rate_hz: 1000.0     # fixed integration steps per simulated second (>= 1 kHz)
    publish_rate_hz: 1000.0         # /sim/coil_inductance, /pressures, /sim/ground_truth, /sim/actuator_lengths
    real_time_factor: 1.0
    publish_clock: false            # publish /clock (use_sim_time in the other nodes)
    max_catch_up_steps: 50
    command_timeout_s: 0.5          # vent when /valve_command goes silent
    # header-stamp freshness (node clock; /clock under use_sim_time): older or future input is rejected
    max_stamp_age_s: 0.5                     # oldest accepted /valve_command stamp [s] (0: no age check)
    max_future_stamp_s: 0.05                 # most a stamp may be ahead of the node clock [s] (0: no check)
    max_pressure_pa: 0.0            # 0: the bed's seed limit (0.31 / 0.20 / 0.41 MPa)
    transducer_noise_rms_pa: 200.0  # WIKA A-10, 0.41 MPa range
    sonic_conductance_m3_per_s_pa: 0.0   # 0: the bed's default valve
    # revolute joint (§5.2): I ~ 2e-3 kg m^2, b ~ 1.2e-3 N m s, load torque 0 / +-0.65 N m
    inertia_kg_m2: 0.002
    damping_n_m_s: 0.0012
    load_torque_n_m: 0.0
    # continuum manipulator (§5.3): friction behind the Fig 5.15 hysteresis
    friction_coefficient: 0.2
    # bellows joint (Ch VI): end mass 0-9 kg on the 38 cm arm, §6.4.2 lateral force
    end_mass_kg: 0.0
    lateral_force_n: 0.0
    table_grid_points: 41

# Bellows joint in simulation (launch/bellows_sim.launch.yaml): the settings that differ from each
# node's own config file (config/<node>.yaml, which lists every parameter with its unit). The
# orientation calibration (Table 6.3 fits) comes from the launch argument `calibration` (default
# config/experiments/bellows.yaml), loaded before this file.
#
# Channel names: plant_sim publishes /sim/coil_inductance under the circuits' names L_1a, L_2a,
# L_3b, L_4b (circuit i is on bellows i, §6.2), which the reader, the estimator's default inputs
# and the fitted models use; valves and pressures keep the actuator names bellows_1..4.
plant_sim:
  ros__parameters:
    model: bellows                  # Ch VI: Pneubotics joint, four bellows, cable h = 19.7 cm
    publish_rate_hz: 250.0          # coil inductances, pressures, ground truth [Hz] (= sensing rate)
ldc1614_reader:
  ros__parameters:
    backend: sim                    # emulated chip fed by plant_sim's /sim/coil_inductance
    channel_names: [L_1a, L_2a, L_3b, L_4b]   # §6.2, §6.4.1: circuit i on bellows i
    sample_rate_hz: 250.0           # [Hz]; the controller runs every 15 ms (§6.4.3)
    tank_capacitance_f: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-10]     # §6.2: 100 pF NP0 per circuit [F]
    inductance_min_h: [6.5e-6, 6.5e-6, 6.5e-6, 6.5e-6]           # simulated circuits: 6.9-18.3 uH over the range [H]
    inductance_max_h: [1.9e-5, 1.9e-5, 1.9e-5, 1.9e-5]           # [H]
    sim_series_resistance_ohm: 2.0  # tinsel wire, 538 ohm/km (§6.2) [ohm]
    sim_inductance_h: [1.15e-5, 1.15e-5, 1.15e-5, 1.15e-5]      # until plant_sim's first message: the joint at rest [H]
joint_estimator:
  ros__parameters:
    mode: bellows                   # Eq 6.2 + Table 6.3: (u, v) of the tip from the four circuits
    joint_names: [u, v]             # rotation-vector components [rad]
    sample_rate_hz: 250.0           # [Hz]
    rate_method: regression         # §6.4.3: e-dot by regression over 10 samples
    rate_window: 10
controller:
  ros__parameters:
    mode: bellows_rate              # Eqs 6.14-6.16: dP/dt = a_p (k_p e + k_d e-dot) on (u, v)
    feedback: estimate              # estimate (inductance) | ground_truth (/sim/ground_truth, read as ground_truth_names)
    ground_truth_names: [u_imu, v_imu]   # with feedback ground_truth: the IMU, as the seed's Ch VI baseline
    joint_names: [u, v]
    actuator_names: [bellows_1, bellows_2, bellows_3, bellows_4]
    rate_hz: 66.66666666666667      # §6.4.3: 15 ms loop [Hz]
pneumatics:
  ros__parameters:
    backend: sim                    # /valve_command to plant_sim only
    actuator_names: [bellows_1, bellows_2, bellows_3, bellows_4]
    publish_on_setpoint: true       # no sampling delay between controller and valves
    max_pressure_pa: [410000.0, 410000.0, 410000.0, 410000.0]   # §6.2: bellows kept below 0.41 MPa [Pa]
reference:
  ros__parameters:
    sequence: bellows_0kg           # §6.4.3: ten (u, v) steps (overridden by the launch argument)
    joint_names: [u, v]
    wait_for_subscribers: 1         # start once the controller listens
    start_delay_s: 3.0              # then let the loop settle at (0, 0) before the first step [s]

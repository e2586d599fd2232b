# Bellows joint on real hardware (launch/bellows_hw.launch.yaml): the seed's values (Ch VI) as
# documented starting points, and the hardware backends. Each node's own file
# (config/<node>.yaml) lists every parameter with its unit. The orientation calibration
# (joint_estimator models.*) is not here: the seed gives no Table 6.3 coefficients; the launch
# argument `calibration` (required) brings YOUR fit.
ldc1614_reader:
  ros__parameters:
    backend: i2c                    # real chip on /dev/i2c-N (N: launch argument i2c_bus)
    i2c_address: 42                 # 0x2A with ADDR low (43 = 0x2B with ADDR high)
    channel_names: [L_1a, L_2a, L_3b, L_4b]  # §6.2: two circuits per half, circuit i on bellows i
    tank_capacitance_f: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-10]   # §6.2: 100 pF NP0 in parallel [F]
    # Not in the seed: softinduct's model of the §6.2 circuits (12 minor diameters, 2 turns)
    # gives 6.9-18.3 uH over the joint's range (softinduct design bellows); check yours.
    inductance_min_h: [6.5e-6, 6.5e-6, 6.5e-6, 6.5e-6]   # [H]
    inductance_max_h: [1.9e-5, 1.9e-5, 1.9e-5, 1.9e-5]   # [H]
    sample_rate_hz: 250.0           # [Hz]; the controller runs every 15 ms (§6.4.3)
joint_estimator:
  ros__parameters:
    mode: bellows                   # Eq 6.2 + Table 6.3 two-sensor 4th-order fits (1.11 deg RMSE)
    joint_names: [u, v]             # rotation-vector components [rad]
    input_names: [L_1a, L_2a, L_3b, L_4b]
    sample_rate_hz: 250.0           # [Hz]
    rate_method: regression         # §6.4.3: e-dot by regression over 10 samples
    rate_window: 10
    cable_length_m: 0.197           # §6.2: h = 19.7 cm [m]
controller:
  ros__parameters:
    mode: bellows_rate              # Eqs 6.14-6.16 on (u, v)
    feedback: estimate              # the inductance estimate (the seed's IMU is not a topic here)
    joint_names: [u, v]
    actuator_names: [bellows_1, bellows_2, bellows_3, bellows_4]
    rate_hz: 66.66666666666667      # §6.4.3: 15 ms loop [Hz]
    bellows.pressure_per_angle_pa_per_rad: 84000.0   # §6.4.3: a_p = 0.084 MPa/rad [Pa/rad]
    bellows.kp_per_s: 2.0           # §6.4.3: k_p = 2 s^-1 [1/s]
    bellows.kd: 0.0                 # §6.4.3: 0 (0 kg), 0.1 (9 kg); the launch argument kd sets it
    bellows.derivative_window: 10   # §6.4.3: 10-sample regression
    bellows.base_pressure_pa: 200000.0   # §6.4.3: P_base = 0.2 MPa [Pa]
    bellows.max_pressure_pa: 410000.0    # §6.2: below 0.41 MPa [Pa]
pneumatics:
  ros__parameters:
    backend: mcp4728                # MCP4728 DAC (4 channels) -> electronic pressure regulators
    actuator_names: [bellows_1, bellows_2, bellows_3, bellows_4]
    max_pressure_pa: [410000.0, 410000.0, 410000.0, 410000.0]   # §6.2: 0.41 MPa [Pa]
    rate_hz: 66.66666666666667      # one command per 15 ms controller cycle (§6.4.3) [Hz]
    publish_on_setpoint: true       # forward each set-point at once (no sampling delay)
    dac_address: 96                 # 0x60, the MCP4728 factory address
    # valve_full_scale_* / valve_zero_voltage_v: not in the seed (Enfield TR regulators, §6.2);
    # set them from YOUR regulator's datasheet (node defaults: 0.9 MPa at 4.096 V, 0 Pa at 0 V).
    pressure_backend: none          # the regulators close their own pressure loop (§6.2)
reference:
  ros__parameters:
    sequence: bellows_0kg           # §6.4.3: ten (u, v) steps (launch argument `sequence`)
    joint_names: [u, v]
    wait_for_subscribers: 1
    start_delay_s: 5.0              # let the bellows reach P_base before the first step [s]

# Continuum manipulator on real hardware (launch/continuum_hw.launch.yaml): the seed's values
# (Ch IV, Ch V §5.3) as documented starting points, and the hardware backends. Each node's own
# file (config/<node>.yaml) lists every parameter with its unit. Replace the calibration values
# with YOUR fit (softinduct calibrate, launch argument `calibration`).
ldc1614_reader:
  ros__parameters:
    backend: i2c                    # real chip on /dev/i2c-N (N: launch argument i2c_bus)
    i2c_address: 42                 # 0x2A with ADDR low (43 = 0x2B with ADDR high)
    channel_names: [muscle_1, muscle_2]
    tank_capacitance_f: [3.9e-10, 3.9e-10]   # Ch IV: 390 pF tank per braid [F]
    inductance_min_h: [2.5e-6, 2.5e-6]       # Table 5.5 calibrated range 2.9-6.9 uH, with margin [H]
    inductance_max_h: [7.5e-6, 7.5e-6]       # [H]
    sample_rate_hz: 250.0           # §5.3.4: 250 Hz loop [Hz]
calibration:
  ros__parameters:
    channel_names: [muscle_1, muscle_2]
    actuator_names: [muscle_1, muscle_2]
    slope_m_per_h: [-14680.0, -14680.0]      # Eq 4.2 (the Ch IV braid): a [m/H]
    offset_m: [0.333628, 0.333628]           # Eq 4.2: b [m]
    min_inductance_h: [2.96e-06, 2.96e-06]   # Ch IV calibrated range [H]
    max_inductance_h: [6.88e-06, 6.88e-06]   # [H]
joint_estimator:
  ros__parameters:
    mode: continuum_inductance      # Eq 5.11: tip angle from both inductances (the seed's feedback)
    joint_names: [alpha]
    input_names: [muscle_1, muscle_2]
    sample_rate_hz: 250.0           # [Hz]
    continuum_coefficients: [557283.63, -787318.03, 1.3453]   # Table 5.5: 31.93, -45.11 deg/uH, 77.08 deg [rad/H, rad/H, rad]
    continuum_min_inductance_h: [2.9e-06, 2.9e-06]            # range of the Table 5.5 fit [H]
    continuum_max_inductance_h: [6.9e-06, 6.9e-06]            # [H]
controller:
  ros__parameters:
    mode: continuum_rate            # Eqs 5.12-5.16 (continuum_feedforward: Eq 5.13 open loop)
    feedback: estimate
    joint_names: [alpha]
    actuator_names: [muscle_1, muscle_2]
    rate_hz: 250.0                  # §5.3.4 [Hz]
    continuum.rate_gain_per_s: 5.0  # §5.3.4: k_c = 5 s^-1 [1/s]
    continuum.angle_per_pressure_rad_per_pa: 1.0419616e-05   # Table 5.4: a_cp = 597 deg/MPa [rad/Pa]
    continuum.angle_offset_rad: 0.0602139                    # Table 5.4: b_cp = 3.45 deg [rad]
    continuum.base_pressure_pa: 50000.0                      # §5.3.2: P_base = 0.05 MPa [Pa]
    continuum.max_pressure_pa: 200000.0                      # §5.3.4: 0.20 MPa [Pa]
pneumatics:
  ros__parameters:
    backend: mcp4728                # MCP4728 DAC -> analog pressure regulators
    actuator_names: [muscle_1, muscle_2]
    max_pressure_pa: [200000.0, 200000.0]    # §5.3.4: 0.20 MPa [Pa]
    rate_hz: 250.0                  # [Hz]
    dac_address: 96                 # 0x60, the MCP4728 factory address
    # valve_full_scale_* / valve_zero_voltage_v: not in the seed; set them from YOUR regulator's
    # datasheet (node defaults: 0.9 MPa at 4.096 V, 0 Pa at 0 V).
    pressure_backend: ads1115       # ADS1115 <- pressure transducers, publishes /pressures (recorded)
    adc_address: 72                 # 0x48 (ADDR to GND)
    adc_channels: [0, 1]
    sensor_full_scale_pressure_pa: 410000.0  # §5.2.5 test stand: WIKA A-10, 0.41 MPa range [Pa]
reference:
  ros__parameters:
    sequence: revolute_protocol     # the seed's 21 pseudo-random steps in +-30 deg
    joint_names: [alpha]
    wait_for_subscribers: 1
    start_delay_s: 3.0              # [s]

# Revolute joint on real hardware (launch/revolute_hw.launch.yaml): the seed's values (Ch IV-V)
# as documented starting points, and the hardware backends. Each node's own file
# (config/<node>.yaml) lists every parameter with its unit; this file holds what the hardware
# changes and restates the seed's calibration and gains so they can be edited in one place.
# Replace the calibration sections with YOUR fit (softinduct calibrate, launch argument
# `calibration`): the seed's numbers belong to the seed's muscles and cables.
ldc1614_reader:
  ros__parameters:
    backend: i2c                    # real chip on /dev/i2c-N (N: launch argument i2c_bus)
    i2c_address: 42                 # 0x2A with ADDR low (43 = 0x2B with ADDR high)
    channel_names: [muscle_1, muscle_2]      # ch0 = actuator 1, ch1 = actuator 2
    tank_capacitance_f: [3.9e-10, 3.9e-10]   # Ch IV prototype: 390 pF tank per braid [F]
    inductance_min_h: [2.5e-6, 2.5e-6]       # Eq 4.2 range 2.96-6.88 uH over the 57 mm stroke, with margin [H]
    inductance_max_h: [7.5e-6, 7.5e-6]       # [H]
    sample_rate_hz: 1000.0          # §5.2.5: inductance sensed at 1 kHz [Hz]
calibration:
  ros__parameters:
    channel_names: [muscle_1, muscle_2]
    actuator_names: [muscle_1, muscle_2]
    slope_m_per_h: [-14680.0, -14680.0]      # Eq 4.2: l = -14.68e6 L + 333.628 mm -> a [m/H]
    offset_m: [0.333628, 0.333628]           # Eq 4.2: b [m]
    min_inductance_h: [2.96e-06, 2.96e-06]   # Ch IV: calibrated range 2.96-6.88 uH [H]
    max_inductance_h: [6.88e-06, 6.88e-06]   # [H]
joint_estimator:
  ros__parameters:
    mode: revolute                  # Eqs 5.1-5.5: angle from lengths, compliance-compensated
    joint_names: [alpha]
    input_names: [muscle_1, muscle_2]
    butterworth: true               # §5.2.5: 3rd-order 10 Hz low-pass on the inductance
    butterworth_order: 3
    butterworth_cutoff_hz: 10.0     # [Hz]
    sample_rate_hz: 1000.0          # [Hz]
    rate_method: moving_average     # §5.2.5: e-dot by a five-point moving average
    rate_window: 5
    # The redundancy check (seed §7.2) flags both muscles while the cables are slack (vented
    # muscles disagree by ~130 deg) and the controller then holds 0 Pa: off until it has a
    # pressure gate (as in config/revolute_sim.yaml).
    fault_detection: false
    neutral_length_m: [0.236179, 0.241642]   # Table 5.1 zero points (b_r) through Eq 4.2 [m]
    compliance_m_per_n: [5.47e-05, 0.00011]  # Table 5.1: 1/k = 0.0547, 0.110 mm/N [m/N]
    pulley_radius_m: 0.0254         # §5.2.1: r = 25.4 mm [m]
    compensate: true                # Eq 5.3 (needs /pressures: pneumatics pressure_backend ads1115)
    extended_length_m: [0.29, 0.29] # Eq 5.4 l_e: the 29 cm muscles (Ch IV) [m]
    force_p00_n: [-24.312, -37.934]          # Table 5.2 p00 [N]
    force_p10_n_per_pa: [0.00051876, 0.00078898]   # Table 5.2 p10 = 518.76, 788.98 N/MPa [N/Pa]
    force_p01_n: [-33.769, -200.03]          # Table 5.2 p01 [N]
    force_p11_n_per_pa: [-0.0014295, -0.0025037]   # Table 5.2 p11 = -1429.5, -2503.7 N/MPa [N/Pa]
    force_p02_n: [-285.66, 494.79]           # Table 5.2 p02 [N]
controller:
  ros__parameters:
    mode: revolute_pid              # §5.2.3: one PID per muscle (Eqs 5.6-5.8)
    feedback: estimate              # the Smart Braid estimate (no encoder topic on hardware)
    joint_names: [alpha]
    actuator_names: [muscle_1, muscle_2]
    rate_hz: 250.0                  # §5.2.5: 250 Hz pressure loop [Hz]
    revolute.kp: 18.15              # Table 5.3, Smart Braids [N/rad] (encoder: 19.80)
    revolute.ki: 52.27              # Table 5.3 [N/(rad s)] (encoder: 74.05)
    revolute.kd: 4.16               # Table 5.3 [N s/rad] (encoder: 3.4)
    revolute.integral_limit_n: 50.0 # §5.2.5: |ki * integral| <= 50 N [N]
    revolute.preload_n: 10.0        # F_pre; the seed tested 5-20 N [N]
    revolute.neutral_length_m: [0.23618, 0.24164]   # as the estimator's neutral_length_m [m]
    revolute.pulley_radius_m: 0.0254                 # [m]
    revolute.compliance_m_per_n: [5.47e-05, 0.00011] # Table 5.1 [m/N]
    revolute.derivative_window: 5   # §5.2.5: five-point moving average
    revolute.max_pressure_pa: 310000.0   # §5.2.5: system pressure limited to 0.31 MPa [Pa]
pneumatics:
  ros__parameters:
    backend: mcp4728                # MCP4728 DAC -> analog pressure regulators (one channel per muscle)
    actuator_names: [muscle_1, muscle_2]
    max_pressure_pa: [310000.0, 310000.0]    # §5.2.5: 0.31 MPa [Pa]
    rate_hz: 250.0                  # §5.2.5: 250 Hz valve loop [Hz]
    dac_address: 96                 # 0x60, the MCP4728 factory address
    # valve_full_scale_pressure_pa / _voltage_v / valve_zero_voltage_v: not in the seed (it drove
    # Enfield LS-V05s flow valves with its own pressure loop); set them from YOUR regulator's
    # datasheet (node defaults: 0.9 MPa at 4.096 V, 0 Pa at 0 V).
    pressure_backend: ads1115       # ADS1115 <- pressure transducers, publishes /pressures for Eq 5.3
    adc_address: 72                 # 0x48 (ADDR to GND)
    adc_channels: [0, 1]            # AIN0 = muscle_1, AIN1 = muscle_2
    sensor_full_scale_pressure_pa: 410000.0  # §5.2.5: WIKA A-10 transducers, 0.41 MPa range [Pa]
    # sensor_full_scale_voltage_v / sensor_zero_voltage_v: node defaults 4.5 V / 0.5 V (the A-10's
    # 0.5-4.5 V output option); check your transducer's output signal.
reference:
  ros__parameters:
    sequence: revolute_protocol     # §5.2.4: 21 pseudo-random steps in +-30 deg, 10 s each
    joint_names: [alpha]
    wait_for_subscribers: 1         # start once the controller listens
    start_delay_s: 5.0              # then let the preload settle before the first step [s]

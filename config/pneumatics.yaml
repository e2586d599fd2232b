# pneumatics node: safety limits between the controller and the valves (all read-only).
# Seed limits (gauge): 0.31 MPa revolute joint (Ch V §5.2), 0.20 MPa continuum (§5.3),
# 0.41 MPa bellows (Ch VI). This file is set up for the revolute joint.
pneumatics:
  ros__parameters:
    backend: sim                      # sim: /valve_command only | mcp4728: also the I2C DAC
    actuator_names: [muscle_1, muscle_2]
    max_pressure_pa: [310000.0, 310000.0]
    rate_hz: 250.0                    # valve command rate (seed: 250 Hz pressure loop)
    slew_rate_pa_per_s: 2.0e6
    command_timeout_s: 0.5            # watchdog (ros2_controllers' default)
    safe_state: vent                  # vent | hold | base
    base_pressure_pa: [0.0]
    over_limit: reject                # reject | clip
    publish_on_setpoint: false        # true: publish at once on each set-point (no sampling delay), in place of the next timer cycle
    autostart: true
    diagnostics_period_s: 0.2
    hardware_retry_s: 1.0
    # header-stamp freshness (node clock; /clock under use_sim_time): older or future input is rejected
    max_stamp_age_s: 0.5              # stale set-points are never applied (count as no command) [s] (0: off)
    max_future_stamp_s: 0.05                 # most a stamp may be ahead of the node clock [s] (0: no check)
    # MCP4728 DAC -> analog proportional regulators (backend: mcp4728)
    i2c_bus: 1
    dac_address: 0x60
    dac_reference: internal           # internal 2.048 V (x gain) | vdd
    dac_gain: 2
    dac_vdd_v: 5.0
    valve_full_scale_pressure_pa: 900000.0
    valve_full_scale_voltage_v: 4.096
    valve_zero_voltage_v: 0.0
    # ADS1115 ADC <- pressure transducers, publishes /pressures (pressure_backend: ads1115)
    pressure_backend: none            # none | ads1115
    adc_address: 0x48
    adc_channels: [0, 1]
    adc_full_scale_range_v: 6.144
    sensor_full_scale_pressure_pa: 1.0e6
    sensor_full_scale_voltage_v: 4.5
    sensor_zero_voltage_v: 0.5
    pressure_rate_hz: 50.0

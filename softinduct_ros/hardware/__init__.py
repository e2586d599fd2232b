"""Pneumatic hardware behind small interfaces (no rclpy): valve outputs and pressure inputs.

- :mod:`valves`: the :class:`~softinduct_ros.hardware.valves.ValveOutput` protocol, the
  MCP4728 I2C DAC driving analog pressure regulators, and the topic output used in simulation.
- :mod:`pressure_sensors`: the :class:`~softinduct_ros.hardware.pressure_sensors.PressureInput`
  protocol and the ADS1115 I2C ADC reading analog pressure transducers.
- :mod:`scaling`: the linear pressure <-> voltage map shared by both.
- :mod:`errors`: exceptions.
"""

__all__: list[str] = []

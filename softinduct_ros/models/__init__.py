"""Physics and sensor models of the seed (pure numpy/scipy, no rclpy).

- :mod:`free`: FREE / McKibben braid kinematics (Ch II).
- :mod:`mckibben`: actuator force, empirical (Eq 5.5) and physical.
- :mod:`filaments`, :mod:`braid`: Smart Braid inductance, resistance and Q (Ch III-IV).
- :mod:`coils`, :mod:`bellows`: bellows coil circuits under bending (Ch VI).
"""

# Actuator lengths estimated from inductance (or true lengths from a simulator). Parallel arrays.

# stamp = acquisition time of the inductance scan the lengths were computed from.
std_msgs/Header header

# Actuator names, e.g. "muscle_1".
string[] names

# Actuator length in m.
float64[] length_m

# Length rate in m/s (NaN when not estimated).
float64[] velocity_m_per_s

# False when the value must not be used: sensor error flags, input outside the calibrated range,
# non-finite result. An invalid entry's length_m is NaN.
bool[] valid

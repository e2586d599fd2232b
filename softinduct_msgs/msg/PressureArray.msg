# Pressures of a set of pneumatic actuators (setpoints, valve commands or measurements).
# Parallel arrays.

# stamp = for setpoints and commands: acquisition time of the sensor scan they were computed
# from; for measurements: sampling time.
std_msgs/Header header

# Actuator names, e.g. "muscle_1".
string[] names

# Gauge pressure in Pa (relative to atmosphere).
float64[] pressure_pa

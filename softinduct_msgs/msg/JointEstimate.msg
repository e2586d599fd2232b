# Joint state estimated from the actuators' inductance sensors, with intermediate quantities.

# stamp = acquisition time of the inductance scan the estimate was computed from.
std_msgs/Header header

# Estimator mode: "revolute", "continuum" or "bellows".
string mode

# Joint names and fused estimates. Units: rad for angles, m for displacements.
string[] joint_names
float64[] position
# Rates: rad/s or m/s.
float64[] velocity
bool[] valid

# Per-actuator quantities (parallel to actuator_names).
string[] actuator_names
# Joint position implied by each actuator alone (rad; revolute: one estimate per muscle).
float64[] actuator_position
# Estimated actuator force in N (revolute: Eq 5.5), NaN where not estimated.
float64[] actuator_force_n
# Connection stretch removed by compliance compensation in m (Eq 5.3), NaN where not used.
float64[] connection_stretch_m
# False for an actuator whose sensor is flagged as faulty (error flags, out of calibrated range,
# or disagreement with its redundant partners).
bool[] actuator_healthy

# Bellows joint (Ch VI): bending components of the two halves (rad), tip orientation and
# lateral displacement of the end plate (m). NaN where not estimated.
float64 u_a
float64 v_a
float64 u_b
float64 v_b
float64 lateral_offset_x_m
float64 lateral_offset_y_m

# Free-text reason when something is invalid or faulty (empty when all is well).
string status_message

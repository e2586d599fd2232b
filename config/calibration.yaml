# calibration node (softinduct_ros/nodes/calibration.py): /inductance -> /actuator_lengths.
# ros2 run softinduct_ros calibration --ros-args --params-file config/calibration.yaml
# Replace with the file written by: softinduct calibrate BAG --preset muscle-length -o FILE.yaml
# Defaults: the seed's Eq 4.2 (l = -14.68e6 L + 333.628 mm) over its 2.96-6.88 uH range, per muscle.
calibration:
  ros__parameters:
    channel_names: [muscle_1, muscle_2]      # InductanceArray channel of each actuator
    actuator_names: [muscle_1, muscle_2]     # ActuatorLengthArray name of each actuator
    slope_m_per_h: [-14680.0, -14680.0]      # a of l = a L + b [m/H]
    offset_m: [0.333628, 0.333628]           # b [m]
    min_inductance_h: [2.96e-06, 2.96e-06]   # calibrated range, lower end [H]
    max_inductance_h: [6.88e-06, 6.88e-06]   # calibrated range, upper end [H]
    range_margin_fraction: 0.02              # accepted overshoot of the range, fraction of its span
    diagnostics_period_s: 1.0                # /diagnostics period [s]
    # header-stamp freshness (node clock; /clock under use_sim_time): older or future input is rejected
    max_stamp_age_s: 0.5                     # oldest accepted scan stamp [s] (0: no age check)
    max_future_stamp_s: 0.05                 # most a stamp may be ahead of the node clock [s] (0: no check)
